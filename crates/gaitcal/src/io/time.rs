//! The sampling time base of a recording, from its time column.
//!
//! Host time stamps jitter: a logger stamps each sample when the host receives it, so the steps
//! scatter (by milliseconds at 200 Hz: `docs/method.md`, "Time stamps") while the samples are
//! regular. The rate is therefore the slope of the least-squares line of time against sample index,
//! `t_i ≈ t₀ + i/f`, over the whole column, and the samples are integrated on that regular
//! grid; the jitter (the residuals' RMS and largest value) is reported. Refused, with the
//! line and the option that overrides the column (the rate given), is only what a regular grid
//! cannot explain: time that does not increase, samples lost (a step of more than
//! [`MAX_GAP_PERIODS`] sampling periods after which the stamps stay behind the grid by
//! [`MAX_GRID_SHIFT_PERIODS`] or more), and a rate that drifts by more than
//! [`MAX_RATE_DRIFT`] between the first and the second half of the recording. A long step
//! after which the stamps catch up is a stamp the host delivered late, not a gap: the samples
//! came in a burst behind it.

use crate::hint::Hint;
use serde::Serialize;

use crate::error::{Error, Fixed, Location, Num, Result};

/// The longest step between two time stamps, in median steps, that is jitter whatever follows
/// it: one lost sample makes a step of 2, a stamp late by most of a period next to an early one
/// about 1.8. After a longer step the stamps must catch up with the grid
/// ([`MAX_GRID_SHIFT_PERIODS`]).
pub const MAX_GAP_PERIODS: f64 = 2.5;

/// How far (sampling periods) the stamps after a long step may lag the grid they kept before
/// it: a late stamp followed by a burst catches up (0), one sample lost leaves 1, two 2.
pub const MAX_GRID_SHIFT_PERIODS: f64 = 1.5;

/// The stamps on each side of a long step whose median offset from the grid is compared.
const SHIFT_WINDOW: usize = 50;

/// The largest relative difference between the rates of the two halves of a time column.
pub const MAX_RATE_DRIFT: f64 = 0.01;

/// A regular sampling grid fitted to a time column.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeBase {
    /// The sampling rate (Hz): the inverse slope of the fitted line.
    pub rate_hz: f64,
    /// The time of the first sample on the grid (s).
    pub start_s: f64,
    /// RMS of the time stamps about the grid (s).
    pub jitter_rms_s: f64,
    /// The largest |time stamp − grid| (s).
    pub jitter_max_s: f64,
}

impl TimeBase {
    /// A warning when the stamps jitter by more than a tenth of a period (RMS), or one is two
    /// periods or more off the grid (a stamp delivered late): the recording is integrated on the
    /// regular grid, and the user should know it was not one.
    pub fn jitter_warning(&self) -> Option<String> {
        let period = 1.0 / self.rate_hz;
        (self.jitter_rms_s > 0.1 * period || self.jitter_max_s >= 2.0 * period).then(|| {
            format!(
                "the time stamps jitter by {:.2} ms RMS (at most {:.2} ms) about a regular {:.3} Hz: \
                 the samples are integrated on that grid",
                self.jitter_rms_s * 1e3,
                self.jitter_max_s * 1e3,
                self.rate_hz
            )
        })
    }
}

/// The time base of a time column (`lines`: each sample's line in the file, for messages).
pub fn time_base(time: &[f64], lines: &[u64], file: &Location) -> Result<TimeBase> {
    let n = time.len();
    if n < 2 {
        return Err(Error::parse(
            file.clone(),
            "need at least two time stamps to find the sampling rate",
        ));
    }
    for i in 1..n {
        if time[i] <= time[i - 1] {
            // The sample before is named relative to this line: a chunk's lines are shifted
            // to the file's once the message is written.
            let before = match lines[i] - lines[i - 1] {
                1 => "on the line before".to_string(),
                k => format!("{k} lines before"),
            };
            return Err(Error::parse(
                file.clone().at_line(lines[i]),
                format!(
                    "time_s does not increase: {} s follows {} s {before}; give the sampling \
                     rate ({}) to ignore the time column",
                    Num(time[i]),
                    Num(time[i - 1]),
                    Hint::Rate,
                ),
            ));
        }
    }
    let (start, period) = match regular_span(time) {
        Some(grid) => grid,
        None => grid_by_median(time, lines, file)?,
    };
    if n >= 20 {
        let mid = n / 2;
        let first = (time[mid] - time[0]) / mid as f64;
        let second = (time[n - 1] - time[mid]) / (n - 1 - mid) as f64;
        if (first / second - 1.0).abs() > MAX_RATE_DRIFT {
            return Err(Error::parse(
                file.clone().at_line(lines[mid]),
                format!(
                    "the sampling rate drifts: {:.3} Hz over the first half, {:.3} Hz over the \
                     second; gaitcal needs one rate (give it, {}, to override the time column)",
                    1.0 / first,
                    1.0 / second,
                    Hint::Rate
                ),
            ));
        }
    }
    let (mut sum2, mut max) = (0.0_f64, 0.0_f64);
    for (i, t) in time.iter().enumerate() {
        let r = t - (start + i as f64 * period);
        sum2 += r * r;
        max = max.max(r.abs());
    }
    Ok(TimeBase {
        rate_hz: rate_of(time, period),
        start_s: start,
        jitter_rms_s: (sum2 / n as f64).sqrt(),
        jitter_max_s: max,
    })
}

/// The grid of stamps `time` whose steps all lie within 1 % of the smallest: the first stamp
/// and the mean step, what [`grid_by_median`] gives them, without its medians (two selections
/// over the whole column). Every step d then lies in [lo, hi] with hi − lo ≤ 0.01·lo, so
/// (Sterbenz: the steps are within a factor 2 of each other, and their differences exact)
/// |d − m| ≤ hi − lo ≤ 0.01·m for the median m, whatever it is: the grid is regular, and no
/// step exceeds [`MAX_GAP_PERIODS`]·m.
fn regular_span(time: &[f64]) -> Option<(f64, f64)> {
    let (lo, hi) = time
        .windows(2)
        .map(|w| w[1] - w[0])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
            (lo.min(d), hi.max(d))
        });
    (hi - lo <= 0.01 * lo).then(|| {
        let n = time.len();
        (time[0], (time[n - 1] - time[0]) / (n - 1) as f64)
    })
}

/// The grid of increasing stamps `time` (at least two): regular already ([`regular_grid`]),
/// or the least-squares line; an error at a step after which samples were lost.
fn grid_by_median(time: &[f64], lines: &[u64], file: &Location) -> Result<(f64, f64)> {
    let n = time.len();
    // Gaps against the median step, which lost samples cannot move (the fitted slope would
    // stretch over them).
    let mut steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
    let middle = steps.len() / 2;
    let median = *steps.select_nth_unstable_by(middle, f64::total_cmp).1;
    let (start, period) = regular_grid(time, &steps, median).unwrap_or_else(|| line_fit(time));
    // The local grid across a step: the median slope over SHIFT_WINDOW steps (a quarter of a
    // short column), which neither a gap (the line fit stretches over it) nor the jitter (the
    // median step) moves. Its slopes take the steps' vector, which is no longer needed.
    let k = SHIFT_WINDOW.min((n - 1) / 4).max(1);
    let mut slopes = steps;
    slopes.clear();
    slopes.extend((0..n - k).map(|j| (time[j + k] - time[j]) / k as f64));
    let middle = slopes.len() / 2;
    let local = *slopes.select_nth_unstable_by(middle, f64::total_cmp).1;
    let offset = |j: usize| time[j] - j as f64 * local;
    for i in 1..n {
        let dt = time[i] - time[i - 1];
        if dt > MAX_GAP_PERIODS * median {
            let before = median_of(i.saturating_sub(SHIFT_WINDOW)..i, offset);
            let after = median_of(i..(i + SHIFT_WINDOW).min(n), offset);
            let lost = (after - before) / local;
            if lost >= MAX_GRID_SHIFT_PERIODS {
                return Err(Error::parse(
                    file.clone().at_line(lines[i]),
                    format!(
                        "non-uniform sampling: a time step of {} s after line {} is {}× \
                         the sampling period {:.6} s, and the stamps after it stay {} \
                         periods behind (dropped samples?); gaitcal integrates on a regular \
                         grid: split the recording at the gap, or give the rate ({}) to ignore \
                         the time column",
                        Fixed(dt, 3),
                        lines[i - 1],
                        Fixed(dt / median, 0),
                        median,
                        Fixed(lost, 0),
                        Hint::Rate
                    ),
                ));
            }
        }
    }
    Ok((start, period))
}

/// The median of `f` over `range` (not empty).
fn median_of(range: std::ops::Range<usize>, f: impl Fn(usize) -> f64) -> f64 {
    let mut v: Vec<f64> = range.map(f).collect();
    let middle = v.len() / 2;
    *v.select_nth_unstable_by(middle, f64::total_cmp).1
}

/// The rate of a period: for regular stamps `(n − 1)/span` as written, so that a recorder's
/// 1000 Hz stays 1000 Hz to the last bit.
fn rate_of(t: &[f64], period: f64) -> f64 {
    let span_period = (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64;
    if span_period == period {
        (t.len() - 1) as f64 / (t[t.len() - 1] - t[0])
    } else {
        1.0 / period
    }
}

/// The grid of stamps `t` that are regular already (every one of their `steps`, in any order,
/// within 1 % of the `median` step): the first stamp and the mean step, `(n − 1)/span`, which
/// is exact for stamps a recorder wrote as `i/f` (the least-squares slope would differ from it
/// by rounding only).
fn regular_grid(t: &[f64], steps: &[f64], median: f64) -> Option<(f64, f64)> {
    steps
        .iter()
        .all(|dt| (dt - median).abs() <= 0.01 * median)
        .then(|| (t[0], (t[t.len() - 1] - t[0]) / (t.len() - 1) as f64))
}

/// The least-squares line `t_i = a + b·i`: (a, b). Centred sums, so that the slope keeps its
/// precision for long recordings with large time values.
fn line_fit(t: &[f64]) -> (f64, f64) {
    let n = t.len() as f64;
    let i_mean = (n - 1.0) / 2.0;
    let t_mean = t.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, v) in t.iter().enumerate() {
        let di = i as f64 - i_mean;
        sxy += di * (v - t_mean);
        sxx += di * di;
    }
    let b = sxy / sxx;
    (t_mean - b * i_mean, b)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn at(time: &[f64]) -> Result<TimeBase> {
        let lines: Vec<u64> = (2..time.len() as u64 + 2).collect();
        time_base(time, &lines, &Location::file(std::path::Path::new("t.csv")))
    }

    /// Regular samples stamped with a deterministic jitter of up to ±`j` s.
    fn jittered(n: usize, rate: f64, j: f64) -> Vec<f64> {
        (0..n)
            .map(|i| 0.0052 + i as f64 / rate + j * ((i * 7919 % 101) as f64 / 50.0 - 1.0))
            .collect()
    }

    proptest::proptest! {
        /// Stamps whose steps lie within 1 % of the smallest get, without the medians, the
        /// grid the medians give them, bit for bit.
        #[test]
        fn a_regular_column_gets_the_grid_of_the_medians(
            start in -1e4..1e4f64,
            period in 1e-4..1.0f64,
            jitter in prop_oneof![Just(0.0), 0.0..0.006f64],
            n in 2usize..400,
            seed in 0usize..1000,
        ) {
            let t: Vec<f64> = (0..n)
                .map(|i| start + period * (i as f64 + jitter * ((i * 7919 + seed) % 101) as f64 / 50.0))
                .collect();
            proptest::prop_assume!(t.windows(2).all(|w| w[1] > w[0]));
            let lines: Vec<u64> = (2..n as u64 + 2).collect();
            let file = Location::file(std::path::Path::new("t.csv"));
            if let Some((a, b)) = regular_span(&t) {
                let (c, d) = grid_by_median(&t, &lines, &file).unwrap();
                proptest::prop_assert_eq!((a.to_bits(), b.to_bits()), (c.to_bits(), d.to_bits()));
            }
        }
    }

    #[test]
    fn jittered_stamps_give_the_rate_of_the_samples() {
        // PyShoe-like: 200 Hz, stamps ±3.6 ms (steps from 1.6 to 8.4 ms).
        let tb = at(&jittered(6000, 200.0, 0.0018)).unwrap();
        assert!((tb.rate_hz / 200.0 - 1.0).abs() < 1e-5, "{}", tb.rate_hz);
        assert!((tb.start_s - 0.0052).abs() < 2e-4, "{}", tb.start_s);
        assert!(tb.jitter_max_s > 1e-3 && tb.jitter_max_s < 2e-3);
        assert!(tb.jitter_warning().unwrap().contains("jitter"));
        // Regular stamps: the rate exactly, no jitter, no warning.
        let tb = at(&(0..1000).map(|i| i as f64 / 1000.0).collect::<Vec<_>>()).unwrap();
        assert!((tb.rate_hz - 1000.0).abs() < 1e-9 && tb.jitter_rms_s < 1e-12);
        assert!(tb.jitter_warning().is_none());
    }

    /// A host that delivers one sample 20 ms late and the next ones in a burst behind it: the
    /// step is 5 periods, but the stamps catch up with the grid, so no sample was lost.
    #[test]
    fn a_stamp_delivered_late_is_jitter_not_a_gap() {
        let mut t = jittered(2000, 200.0, 0.0015);
        let late = t[1000] + 0.02;
        for (k, v) in t.iter_mut().enumerate().skip(1000) {
            *v = v.max(late + (k - 1000) as f64 * 2e-4);
        }
        assert!(t[1000] - t[999] > 4.0 * 0.005);
        let tb = at(&t).unwrap();
        assert!((tb.rate_hz / 200.0 - 1.0).abs() < 1e-4, "{}", tb.rate_hz);
        assert!(tb.jitter_max_s > 0.015, "{tb:?}");
        assert!(tb.jitter_warning().unwrap().contains("at most"));
        // Two samples lost at the same place are a gap.
        let mut t = jittered(2000, 200.0, 0.0015);
        t.iter_mut().skip(1000).for_each(|v| *v += 0.01);
        assert!(at(&t).unwrap_err().to_string().contains("2 periods behind"));
    }

    #[test]
    fn a_real_gap_time_going_back_and_a_drifting_rate_are_refused() {
        let mut t = jittered(2000, 200.0, 0.0015);
        for v in t.iter_mut().skip(1000) {
            *v += 0.05; // ten samples lost
        }
        let e = at(&t).unwrap_err().to_string();
        assert!(
            e.contains("t.csv:1002")
                && e.contains("dropped samples")
                && e.contains(&Hint::Rate.to_string()),
            "{e}"
        );
        let mut t = jittered(100, 200.0, 0.0);
        t[50] = t[49];
        let e = at(&t).unwrap_err().to_string();
        assert!(
            e.contains("does not increase") && e.contains("t.csv:52"),
            "{e}"
        );
        // 200 Hz for 10 s, then 196 Hz: 2 % apart.
        let t: Vec<f64> = (0..4000)
            .map(|i| {
                if i < 2000 {
                    i as f64 / 200.0
                } else {
                    10.0 + (i - 2000) as f64 / 196.0
                }
            })
            .collect();
        assert!(at(&t).unwrap_err().to_string().contains("drifts"));
    }
}
