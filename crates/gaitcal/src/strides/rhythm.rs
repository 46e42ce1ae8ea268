//! The gait's own rhythm, and the brief stances a fixed test misses.
//!
//! A stance detector with one fixed threshold (SHOE's γ, a gyroscope gate) finds the long,
//! quiet stances of walking, and misses the brief ones of brisk walking and running, where the
//! foot is still for a few tens of milliseconds and its gyroscope never drops under 30 deg/s.
//! A missed stance joins two strides into one of twice the length. But the swing is
//! unmistakable at every speed, and the gait is periodic, so the rule here adapts to the
//! recording instead of a threshold:
//!
//! 1. **The stride period** `P` is the lag of the autocorrelation peak of the gyroscope norm
//!    between [`FASTEST_STRIDE_S`] and [`SLOWEST_STRIDE_S`] ([`PeriodEstimator`]).
//! 2. **A swing longer than [`MISSED_GAP_PERIODS`] periods hides a stance.** The foot is on
//!    the ground for part of every stride cycle, so no swing outlasts a whole period; a missed
//!    stance leaves two periods less one stance between the stances found (at least 1.4 P
//!    even when stances fill 60 % of the cycle, as in slow walking).
//! 3. **The hidden stance is the stillest stretch of that swing:** the minimum of the
//!    detector's statistic at least [`EDGE_MARGIN_PERIODS`] periods from the stances around it,
//!    with a swing (the gyroscope norm above [`super::stances::MIN_SWING_DPS`]) on both sides.
//!    Each half left is searched again, so a run of missed stances is found whole.
//!
//! A brief stance is that one sample, and its own rest: a foot still for a few tens of
//! milliseconds is at zero velocity only about its stillest instant; taking the samples around
//! it whose statistic is near the minimum as the stance shortens the strides (the figures on
//! the shared recordings are in `docs/accuracy.md`).

use crate::segment::StillPeriod;

/// The shortest stride cycle searched (s): 300 steps a minute, beyond a sprinter's cadence.
pub(crate) const FASTEST_STRIDE_S: f64 = 0.4;
/// The longest stride cycle searched (s): 40 steps a minute, a very slow walk.
pub(crate) const SLOWEST_STRIDE_S: f64 = 3.0;
/// The rate (Hz) the gyroscope norm is averaged down to for the period: its harmonics that
/// matter lie under 5 Hz, and the period is then known to 20 ms.
const PERIOD_RATE_HZ: f64 = 50.0;
/// The autocorrelation a rhythm needs at its peak: below it the recording has no steady gait
/// (standing, a handful of steps) and no stance is added.
const MIN_RHYTHM_CORRELATION: f64 = 0.2;
/// Of the autocorrelation's peaks, the first within this fraction of the highest is the
/// period (the peaks at twice and three times the period are nearly as high).
const PEAK_FRACTION: f64 = 0.8;
/// A gap between stances longer than this many stride periods hides a stance (module docs).
pub(crate) const MISSED_GAP_PERIODS: f64 = 1.25;
/// A hidden stance lies at least this many periods from the stances around it: a swing lasts
/// 40 % of the cycle when walking and more when running.
pub(crate) const EDGE_MARGIN_PERIODS: f64 = 0.25;

/// The stride period from the autocorrelation of the gyroscope norm, fed one sample at a time
/// in order, so that a recording read whole and one read in chunks give the same bits.
#[derive(Debug, Clone)]
pub(crate) struct PeriodEstimator {
    block: usize,
    rate_hz: f64,
    partial: f64,
    in_block: usize,
    /// The last `max_lag + 1` reduced samples, newest first, as one contiguous slice
    /// `recent[head..head + max_lag + 1]`: each is written twice, `max_lag + 1` apart, so that
    /// the window never wraps and the per-lag sums below run as one vectorised pass.
    recent: Vec<f64>,
    head: usize,
    max_lag: usize,
    /// Σ x_i·x_{i+l} and Σ x_{i+l} per lag l. The pairs' count is `n − l`, and Σ x_i over them
    /// is the running total after `n − l` samples, whose bits `totals` keeps as `recent` keeps
    /// the samples: the newest first, each written twice.
    sxy: Vec<f64>,
    sy: Vec<f64>,
    totals: Vec<f64>,
    sum: f64,
    sum2: f64,
    n: f64,
}

/// Each lag's sums of a new sample `y` with the samples before it (`window`, the newest
/// first): `sxy[l] += x_l·y`, `sy[l] += y`, in the same order as one sample at a time would
/// add them. Every lag is its own sum, so the lags run as vector lanes; `multiversion` compiles
/// the loop for AVX-512, AVX2 and NEON (the same bits: no operation is fused or reordered).
#[allow(unsafe_code)] // only inside the multiversion expansion (target-feature dispatch)
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn add_lagged(window: &[f64], sxy: &mut [f64], sy: &mut [f64], y: f64) {
    for ((x, sxy), sy) in window.iter().zip(sxy).zip(sy) {
        *sxy += x * y;
        *sy += y;
    }
}

impl PeriodEstimator {
    pub(crate) fn new(rate_hz: f64) -> Self {
        let block = ((rate_hz / PERIOD_RATE_HZ).round() as usize).max(1);
        let reduced = rate_hz / block as f64;
        // The reduced rate is about 50 Hz, below 75 Hz unless the rate is beyond any block
        // (over 50 × usize::MAX Hz), which the bound keeps from an absurd allocation.
        let max_lag = ((SLOWEST_STRIDE_S * reduced).ceil().min(1000.0) as usize) + 1;
        Self {
            block,
            rate_hz: reduced,
            partial: 0.0,
            in_block: 0,
            recent: vec![0.0; 2 * (max_lag + 1)],
            head: 0,
            max_lag,
            sxy: vec![0.0; max_lag + 1],
            sy: vec![0.0; max_lag + 1],
            totals: vec![0.0; 2 * (max_lag + 1)],
            sum: 0.0,
            sum2: 0.0,
            n: 0.0,
        }
    }

    /// Adds the next samples of the gyroscope norm.
    pub(crate) fn extend(&mut self, norm: &[f64]) {
        for &v in norm {
            self.partial += v;
            self.in_block += 1;
            if self.in_block == self.block {
                let y = self.partial / self.block as f64;
                (self.partial, self.in_block) = (0.0, 0);
                self.push(y);
            }
        }
    }

    fn push(&mut self, y: f64) {
        let m = self.max_lag + 1;
        self.head = (self.head + m - 1) % m;
        (self.recent[self.head], self.recent[self.head + m]) = (y, y);
        // The samples seen so far, the newest first (the count is exact in f64).
        let seen = (self.n as usize + 1).min(m);
        let window = &self.recent[self.head..self.head + seen];
        add_lagged(window, &mut self.sxy, &mut self.sy, y);
        self.sum += y;
        (self.totals[self.head], self.totals[self.head + m]) = (self.sum, self.sum);
        self.sum2 += y * y;
        self.n += 1.0;
    }

    /// The stride period (s), or None when the recording shows no steady rhythm.
    pub(crate) fn period_s(&self) -> Option<f64> {
        let mean = self.sum / self.n;
        let var = self.sum2 / self.n - mean * mean;
        // A constant norm leaves only rounding in the variance.
        if var.is_nan() || var <= 1e-12 * mean * mean {
            return None;
        }
        let r: Vec<f64> = (0..=self.max_lag)
            .map(|l| {
                let c = (self.n - l as f64).max(0.0);
                if c < 2.0 {
                    return f64::NAN;
                }
                let sx = self.totals[self.head + l];
                (self.sxy[l] / c - (sx / c) * (self.sy[l] / c)) / var
            })
            .collect();
        let lo = ((FASTEST_STRIDE_S * self.rate_hz).floor() as usize).max(1);
        let hi = ((SLOWEST_STRIDE_S * self.rate_hz).ceil() as usize).min(self.max_lag - 1);
        let peaks: Vec<usize> = (lo..=hi)
            .filter(|&l| r[l] >= r[l - 1] && r[l] > r[l + 1])
            .collect();
        let best = peaks.iter().map(|&l| r[l]).fold(f64::NAN, f64::max);
        if best.is_nan() || best < MIN_RHYTHM_CORRELATION {
            return None;
        }
        let l = *peaks.iter().find(|&&l| r[l] >= PEAK_FRACTION * best)?;
        // The vertex of the parabola through the peak and its neighbours.
        let (a, b, c) = (r[l - 1], r[l], r[l + 1]);
        let d = a - 2.0 * b + c;
        let shift = if d < 0.0 { 0.5 * (a - c) / d } else { 0.0 };
        Some((l as f64 + shift) / self.rate_hz)
    }
}

/// How the brief stances of one recording are searched: its stride period in samples.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rhythm {
    /// Gaps between stances (samples) longer than this hide a stance.
    pub(crate) max_gap: usize,
    /// A hidden stance lies this far (samples) from the stances around it.
    pub(crate) margin: usize,
    /// The swing's gyroscope norm (rad/s).
    pub(crate) swing_radps: f64,
}

impl Rhythm {
    pub(crate) fn new(period_s: f64, rate_hz: f64, swing_dps: f64) -> Self {
        Self {
            max_gap: (MISSED_GAP_PERIODS * period_s * rate_hz).round() as usize,
            margin: (EDGE_MARGIN_PERIODS * period_s * rate_hz).round() as usize,
            swing_radps: swing_dps.to_radians(),
        }
    }

    /// Whether the gap between a stance ending at `end` and the next starting at `start`
    /// may hide a stance.
    pub(crate) fn may_hide_a_stance(&self, end: usize, start: usize) -> bool {
        start.saturating_sub(end) > self.max_gap
    }

    /// The brief stances (one sample each) hidden in the gap `end..start` between two stances
    /// (module docs), in order. `stat` is the detector's statistic and `norm` the gyroscope norm, indexed as the
    /// stances.
    pub(crate) fn brief_stances(
        &self,
        stat: &[f64],
        norm: &[f64],
        end: usize,
        start: usize,
    ) -> Vec<StillPeriod> {
        let mut found = Vec::new();
        self.search(stat, norm, end, start, &mut found);
        found
    }

    fn search(
        &self,
        stat: &[f64],
        norm: &[f64],
        end: usize,
        start: usize,
        out: &mut Vec<StillPeriod>,
    ) {
        if !self.may_hide_a_stance(end, start) {
            return;
        }
        let (lo, hi) = (end + self.margin, start - self.margin);
        if hi <= lo {
            return;
        }
        let Some(k) = (lo..hi).min_by(|&a, &b| stat[a].total_cmp(&stat[b])) else {
            return;
        };
        let swings = |r: std::ops::Range<usize>| norm[r].iter().any(|&v| v >= self.swing_radps);
        if !(stat[k].is_finite() && swings(end..k) && swings(k..start)) {
            return;
        }
        let p = StillPeriod {
            start: k,
            end: k + 1,
        };
        self.search(stat, norm, end, p.start, out);
        out.push(p);
        self.search(stat, norm, p.end, start, out);
    }
}

/// The stances and their rests with the brief stances hidden between them added (module
/// docs), each brief stance its own rest; and which stances are brief.
pub(crate) fn with_brief_stances(
    stances: &[StillPeriod],
    rests: &[StillPeriod],
    stat: &[f64],
    norm: &[f64],
    rhythm: Option<Rhythm>,
) -> (Vec<StillPeriod>, Vec<StillPeriod>, Vec<bool>) {
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    let rhythm = rhythm.filter(|_| completes(stances));
    for (k, [end, start]) in gaps(stances, stat.len()).into_iter().enumerate() {
        for b in rhythm.map_or_else(Vec::new, |r| r.brief_stances(stat, norm, end, start)) {
            out.0.push(b);
            out.1.push(b);
            out.2.push(true);
        }
        if let (Some(p), Some(r)) = (stances.get(k), rests.get(k)) {
            out.0.push(*p);
            out.1.push(*r);
            out.2.push(false);
        }
    }
    out
}

/// Whether the detector's own stances are enough for the rhythm to complete: two at least. The
/// rhythm adds the stances a fixed test misses between, before and after its own; from none it
/// would take the stillest instants of anything periodic for stances (an accelerometer read in
/// the wrong unit, which no stance passes, gave a "walk" of brief stances).
pub(crate) fn completes(stances: &[StillPeriod]) -> bool {
    stances.len() >= 2
}

/// The stretches where brief stances may hide, `[end, start)`: before the first stance (a
/// recording that starts mid-walk), between each two, and after the last, in a recording of
/// `n` samples; one more than the stances.
pub(crate) fn gaps(stances: &[StillPeriod], n: usize) -> Vec<[usize; 2]> {
    (0..=stances.len())
        .map(|k| {
            [
                k.checked_sub(1).map_or(0, |j| stances[j].end),
                stances.get(k).map_or(n, |p| p.start),
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A norm that repeats every 0.9 s (a swing burst of 0.35 s) has a period of 0.9 s,
    /// whatever its harmonics; a constant or a lone burst has none.
    #[test]
    fn the_period_is_the_first_high_autocorrelation_peak() {
        let fs = 200.0;
        let norm = |t: f64| {
            let ph = (t / 0.9).fract();
            if ph < 0.35 {
                6.0 * (std::f64::consts::PI * ph / 0.35).sin().powi(2)
            } else {
                0.1
            }
        };
        let x: Vec<f64> = (0..4000).map(|i| norm(i as f64 / fs)).collect();
        let mut e = PeriodEstimator::new(fs);
        e.extend(&x);
        let p = e.period_s().unwrap();
        assert!((p - 0.9).abs() < 0.01, "{p}");
        // Fed in pieces, the same bits.
        let mut f = PeriodEstimator::new(fs);
        for c in x.chunks(333) {
            f.extend(c);
        }
        assert_eq!(f.period_s().unwrap().to_bits(), p.to_bits());
        let mut still = PeriodEstimator::new(fs);
        still.extend(&vec![0.01; 4000]);
        assert_eq!(still.period_s(), None);
        let mut once = PeriodEstimator::new(fs);
        let lone: Vec<f64> = (0..4000)
            .map(|i| if (1000..1070).contains(&i) { 5.0 } else { 0.0 })
            .collect();
        once.extend(&lone);
        assert_eq!(once.period_s(), None);
    }

    /// Between two stances 2.0 s apart with a period of 1 s, the stillest stretch with a
    /// swing on both sides is a brief stance; three missed in a row are found in order; a gap
    /// of one period hides none, nor one with no swing on one side.
    #[test]
    fn a_swing_too_long_for_one_stride_hides_the_stillest_stretch() {
        let fs = 100.0;
        let r = Rhythm::new(1.0, fs, 100.0);
        let swing = 300_f64.to_radians();
        let mut norm = vec![swing; 500];
        let mut stat = vec![1e7; 500];
        for &c in &[100usize, 200, 300] {
            stat[c - 2..=c + 2].copy_from_slice(&[9e5, 4e5, 2e5, 5e5, 7e5]);
            norm[c - 2..=c + 2].fill(40_f64.to_radians());
        }
        let found = r.brief_stances(&stat, &norm, 20, 380);
        assert_eq!(
            found,
            vec![
                StillPeriod {
                    start: 100,
                    end: 101
                },
                StillPeriod {
                    start: 200,
                    end: 201
                },
                StillPeriod {
                    start: 300,
                    end: 301
                }
            ]
        );
        assert!(r.brief_stances(&stat, &norm, 95, 200).is_empty());
        norm[110..200].fill(10_f64.to_radians());
        norm[20..100].fill(10_f64.to_radians());
        assert_eq!(r.brief_stances(&stat, &norm, 20, 190), vec![]);
    }
}
