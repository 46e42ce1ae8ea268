//! The gyroscope offset of a recording, from all the stillness there is.
//!
//! The paper takes the offset as the mean output while the subject stands before stepping
//! (§3.2). On real recordings that standing period can be short and fidgety, and a mean over it
//! subtracts motion as offset from every stride. gaitcal takes, in every standing period (a stance
//! of at least 0.5 s: the start, the end, any pause), its stillest 0.3 s: the window where the
//! gyroscope stays closest to its median over the period, which an offset moves with the samples,
//! so that any offset is found in full. It keeps the still periods (those whose stillest 0.3 s
//! scatters by at most 1.5 times the stillest one's, or 1 deg/s RMS: a pause in a turn is a
//! standing period that still rotates), and per axis takes the median of their windows' means.
//! Walking stances are left out: their stillest part still holds the foot's roll, a rotation that a
//! median over them would take for offset (on the shared recordings it made the strides worse,
//! `docs/accuracy.md`).

use std::ops::Range;

use serde::Serialize;

use crate::segment::StillPeriod;
use crate::stats::{mean, median_midpoint};

/// How the gyroscope offset is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum GyroOffset {
    /// The median over the still standing periods of each one's stillest 0.3 s (the default).
    #[default]
    Stillness,
    /// The mean over the first stance less 0.1 s at each edge, when that leaves 0.3 s (the
    /// paper's).
    FirstStance,
    /// None: the gyroscope is taken as it is.
    None,
}

/// The length of the stillest window of a stance (s).
const STILLEST_S: f64 = 0.3;

/// The shortest stance that is a standing period (s): walking stances are shorter, and their
/// stillest part still holds the foot's roll, which is not offset.
const STANDING_S: f64 = 0.5;

/// The first standing period moves when its gyroscope scatters about its mean by more than
/// this, RMS (deg/s): a still MEMS gyroscope's noise is a few tenths of a deg/s at 100–200 Hz.
const FIDGET_DPS: f64 = 1.0;

/// A standing period is still when its stillest 0.3 s moves by at most this many times the
/// stillest one's, or by [`FIDGET_DPS`]: a pause in a turn or a side-step is long enough to be a
/// standing period and still rotates by a few deg/s, and the sensor's own noise sets the scale
/// of what is still.
const STILL_RATIO: f64 = 1.5;

/// Each sample's distance |ωᵢ − m| from the gyroscope's per-axis median m over a period, from
/// which [`Deviations::stillest`] finds the period's stillest windows (one median for all of
/// them).
pub(crate) struct Deviations {
    start: usize,
    of: Vec<f64>,
}

impl Deviations {
    pub(crate) fn new(gyro: &[Vec<f64>; 3], p: &StillPeriod) -> Self {
        let r = p.range();
        let m = [0, 1, 2].map(|k| median_midpoint(gyro[k][r.clone()].to_vec()));
        let [gx, gy, gz] = [0, 1, 2].map(|k| &gyro[k][r.clone()]);
        // Zipped slices, not indices, so that the pass vectorises.
        let of = gx
            .iter()
            .zip(gy)
            .zip(gz)
            .map(|((gx, gy), gz)| {
                let [x, y, z] = [gx - m[0], gy - m[1], gz - m[2]];
                (x * x + y * y + z * z).sqrt()
            })
            .collect();
        Self { start: p.start, of }
    }

    /// The window of `len` samples where the gyroscope stays closest to its own median over the
    /// period: the smallest Σᵢ |ωᵢ − m| (the whole period when it is shorter). An offset moves ω
    /// and m alike and leaves the window where it is; the window of least |ω| (the choice
    /// before) is where the foot's motion happens to cancel the offset, and its mean is not the
    /// offset there is. The median, not the mean, so that a fidget or the period's edges do not
    /// set the reference.
    pub(crate) fn stillest(&self, len: usize) -> Range<usize> {
        let d = &self.of;
        if d.len() <= len {
            return self.start..self.start + d.len();
        }
        let mut sum: f64 = d[..len].iter().sum();
        let (mut best, mut best_sum) = (0, sum);
        for s in 1..=d.len() - len {
            sum += d[s + len - 1] - d[s - 1];
            if sum < best_sum {
                (best, best_sum) = (s, sum);
            }
        }
        self.start + best..self.start + best + len
    }
}

/// What one rest tells of the gyroscope offset: the statistics [`combine_offsets`] needs, so
/// that a recording read in parts keeps these and not its samples ([`super::stream_strides`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct RestOffset {
    /// The mean over its stillest 0.3 s, when it is a standing period (rad/s).
    standing: Option<[f64; 3]>,
    /// The mean over it less 0.1 s at each edge, when that leaves 0.3 s (the paper's).
    trimmed: Option<[f64; 3]>,
    /// The RMS scatter about the mean in its stillest 0.3 s (deg/s).
    motion_dps: f64,
}

/// [`RestOffset`] of the rest `p`.
pub(crate) fn rest_offset(gyro: &[Vec<f64>; 3], p: &StillPeriod, rate_hz: f64) -> RestOffset {
    let trim = (0.1 * rate_hz).round() as usize;
    let inner = p.start + trim..p.end.saturating_sub(trim);
    let trimmed = (inner.len() as f64 >= 0.3 * rate_hz)
        .then(|| [0, 1, 2].map(|k| mean(&gyro[k][inner.clone()])));
    let len = ((STILLEST_S * rate_hz).round() as usize).max(1);
    let w = Deviations::new(gyro, p).stillest(len);
    let m = [0, 1, 2].map(|k| mean(&gyro[k][w.clone()]));
    let ss: f64 = w
        .clone()
        .map(|i| (0..3).map(|k| (gyro[k][i] - m[k]).powi(2)).sum::<f64>())
        .sum();
    let standing = (p.len() >= (STANDING_S * rate_hz).round() as usize).then_some(m);
    RestOffset {
        standing,
        trimmed,
        motion_dps: (ss / w.len() as f64).sqrt().to_degrees(),
    }
}

/// The offset (rad/s per axis) from every rest's [`RestOffset`], in recording order, and, when
/// the first standing period moves, a warning that says so.
pub(crate) fn combine_offsets(rests: &[RestOffset], how: GyroOffset) -> ([f64; 3], Option<String>) {
    match how {
        GyroOffset::None => ([0.0; 3], None),
        GyroOffset::FirstStance => (
            rests.first().and_then(|r| r.trimmed).unwrap_or([0.0; 3]),
            None,
        ),
        GyroOffset::Stillness => {
            let standing: Vec<(&[f64; 3], f64)> = rests
                .iter()
                .filter_map(|r| r.standing.as_ref().map(|m| (m, r.motion_dps)))
                .collect();
            let Some(stillest_dps) = standing.iter().map(|s| s.1).min_by(f64::total_cmp) else {
                return (
                    [0.0; 3],
                    Some(format!(
                        "no standing period of {STANDING_S} s: no gyroscope offset is removed"
                    )),
                );
            };
            let is_still = |dps: f64| dps <= FIDGET_DPS.max(STILL_RATIO * stillest_dps);
            let still: Vec<&[f64; 3]> = standing
                .iter()
                .filter(|s| is_still(s.1))
                .map(|s| s.0)
                .collect();
            let offset = [0, 1, 2].map(|k| median_midpoint(still.iter().map(|m| m[k]).collect()));
            // The first standing period (a recording that starts walking has none before its
            // first pause, and needs no word about it).
            let first_dps = standing[0].1;
            let warning = if stillest_dps > FIDGET_DPS {
                Some(format!(
                    "no standing period is still (the stillest moves by {stillest_dps:.1} deg/s \
                     RMS over its stillest {STILLEST_S} s): the gyroscope offset, its mean, may \
                     hold the foot's motion"
                ))
            } else {
                (!is_still(first_dps)).then(|| {
                    format!(
                        "the first standing period is not still (its stillest {STILLEST_S} s \
                         moves by {first_dps:.1} deg/s RMS): the offset comes from the stillest \
                         {STILLEST_S} s of the {} still standing periods of {}",
                        still.len(),
                        standing.len()
                    )
                })
            };
            (offset, warning)
        }
    }
}

/// The offset (rad/s per axis) of a recording from its rests ([`combine_offsets`]).
pub(crate) fn gyro_offset(
    gyro: &[Vec<f64>; 3],
    rests: &[StillPeriod],
    rate_hz: f64,
    how: GyroOffset,
) -> ([f64; 3], Option<String>) {
    if how == GyroOffset::None {
        return ([0.0; 3], None);
    }
    let stats: Vec<RestOffset> = rests
        .iter()
        .map(|p| rest_offset(gyro, p, rate_hz))
        .collect();
    combine_offsets(&stats, how)
}

/// What one stance tells the accelerometer check: f̄ (m/s²) over its stillest 0.3 s when it is
/// a standing period, and over its stillest 0.1 s (the gyroscope's, [`Deviations::stillest`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct StanceStill {
    standing: Option<[f64; 3]>,
    short: [f64; 3],
}

/// [`StanceStill`] of the stance `p`.
pub(crate) fn stance_still(
    acc: &[Vec<f64>; 3],
    gyro: &[Vec<f64>; 3],
    p: &StillPeriod,
    rate_hz: f64,
) -> StanceStill {
    let mean_of = |r: Range<usize>| [0, 1, 2].map(|k| mean(&acc[k][r.clone()]));
    let deviations = Deviations::new(gyro, p);
    let standing = (p.len() >= (STANDING_S * rate_hz).round() as usize).then(|| {
        let len = ((STILLEST_S * rate_hz).round() as usize).max(1);
        mean_of(deviations.stillest(len))
    });
    let short = ((0.1 * rate_hz).round() as usize).max(1);
    StanceStill {
        standing,
        short: mean_of(deviations.stillest(short)),
    }
}

/// What the accelerometer check reads at rest: f̄ over the stillest samples of the stances.
#[derive(Debug, Clone)]
pub(crate) struct RestMeans {
    /// One f̄ (m/s²) a standing period, or else a stance.
    pub(crate) means: Vec<[f64; 3]>,
    /// Whether they are standing periods' (the stillest 0.3 s of each), not stances' (0.1 s).
    pub(crate) standing: bool,
}

/// What is read at rest (the accelerometer check), from every stance's [`StanceStill`]: f̄ over
/// the stillest 0.3 s of every standing period when there are any, else over the stillest
/// 0.1 s of every stance.
pub(crate) fn rest_means(stances: &[StanceStill]) -> RestMeans {
    let standing: Vec<[f64; 3]> = stances.iter().filter_map(|s| s.standing).collect();
    if standing.is_empty() {
        RestMeans {
            means: stances.iter().map(|s| s.short).collect(),
            standing: false,
        }
    } else {
        RestMeans {
            means: standing,
            standing: true,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const RATE: f64 = 200.0;

    /// A gyroscope at `offset` (deg/s) on every axis with white-ish noise, and a fidget: a
    /// 0.2 s excursion of `fidget` deg/s on x starting at `at`.
    fn gyro(n: usize, offset: f64, fidget: f64, at: usize) -> [Vec<f64>; 3] {
        [0.0, 1.0, 2.0].map(|phase: f64| {
            (0..n)
                .map(|i| {
                    let noise = 0.3 * ((i as f64) * 1.7 + phase).sin();
                    let burst = if phase == 0.0 && (at..at + 40).contains(&i) {
                        fidget
                    } else {
                        0.0
                    };
                    (offset + noise + burst).to_radians()
                })
                .collect()
        })
    }

    #[test]
    fn the_stillest_window_avoids_a_fidget_whatever_the_offset() {
        // The fidget of −5 deg/s on x brings |ω| to zero where the offset is +5: the window of
        // least |ω| would sit on it; about the median it does not.
        let g = gyro(200, 5.0, -5.0, 120);
        let p = StillPeriod { start: 0, end: 200 };
        let w = Deviations::new(&g, &p).stillest(60);
        assert!(w.end <= 120 || w.start >= 160, "{w:?}");
        let r = rest_offset(&g, &p, RATE);
        let m = r.standing.unwrap().map(f64::to_degrees);
        assert!(m.iter().all(|v| (v - 5.0).abs() < 0.1), "{m:?}");
        assert!(r.motion_dps < 0.5, "{}", r.motion_dps);
    }

    #[test]
    fn a_standing_period_that_rotates_does_not_set_the_offset() {
        let still = |o: f64| RestOffset {
            standing: Some([o.to_radians(); 3]),
            trimmed: None,
            motion_dps: 0.4,
        };
        let turning = RestOffset {
            standing: Some([3.0_f64.to_radians(); 3]),
            trimmed: None,
            motion_dps: 2.5,
        };
        // Two still periods and two pauses that rotate: the median of the still ones alone.
        let (o, warning) = combine_offsets(
            &[still(0.2), turning, turning, still(0.4)],
            GyroOffset::Stillness,
        );
        assert!(
            o.iter().all(|v| (v.to_degrees() - 0.3).abs() < 1e-12),
            "{o:?}"
        );
        assert!(warning.is_none(), "{warning:?}");
        // A first period that rotates is said to, and the offset comes from the still one.
        let (o, warning) = combine_offsets(&[turning, still(0.2)], GyroOffset::Stillness);
        assert!(o.iter().all(|v| (v.to_degrees() - 0.2).abs() < 1e-12));
        assert!(
            warning
                .unwrap()
                .contains("first standing period is not still")
        );
        // A recording that starts walking: its first rest, a walking stance, is no standing
        // period and is not warned about.
        let walking = RestOffset {
            standing: None,
            trimmed: None,
            motion_dps: 8.0,
        };
        let (_, warning) = combine_offsets(&[walking, still(0.2)], GyroOffset::Stillness);
        assert!(warning.is_none(), "{warning:?}");
        // None still: the stillest one, with a warning that says so.
        let (o, warning) = combine_offsets(&[turning], GyroOffset::Stillness);
        assert!(o.iter().all(|v| (v.to_degrees() - 3.0).abs() < 1e-12));
        assert!(warning.unwrap().contains("no standing period is still"));
    }
}
