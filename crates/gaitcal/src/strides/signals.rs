//! What a recording's signals say about how it was read: its units, its axes and its range.
//! None of it changes a result; each is a warning (or part of an error) that names the option
//! that fixes it, for a recording read wrong still gives stances and strides, all of them wrong.

use crate::error::Num;
use crate::hint::Hint;
use std::ops::Range;

use super::options::ScaledAxes;

/// A walking foot turns at hundreds of deg/s in every swing, a shank or a thigh at 150 or more:
/// a recording whose gyroscope never turns faster than this (deg/s) was most likely read in the
/// wrong unit (rad/s read as deg/s is 57 times too slow).
const SLOWEST_WALKING_PEAK_DPS: f64 = 50.0;

/// A warning when the fastest the gyroscope turns, `peak_radps` (its largest norm), is too slow
/// for a walk ([`SLOWEST_WALKING_PEAK_DPS`]).
pub(crate) fn slow_gyroscope_warning(peak_radps: f64) -> Option<String> {
    let peak = peak_radps.to_degrees();
    (peak < SLOWEST_WALKING_PEAK_DPS).then(|| {
        format!(
            "the gyroscope never turns faster than {peak:.1} deg/s, where a walking foot turns at \
             hundreds of deg/s in every swing: check its unit and scale (rad/s read as deg/s is \
             57 times too slow: {}, and y and z the same)",
            Hint::Map.with("gyro_x=COLUMN:radps")
        )
    })
}

/// How much faster than the pitch axis (y) another gyroscope axis may turn, RMS over the
/// recording, before y is taken not to be the foot's pitch axis. On the shared recordings the
/// faster of x and z turns at 0.39–1.01 times y (the side-steps the most); an IMU whose pitch
/// axis is x or z, read as y, turns at over twice y.
const PITCH_AXIS_RATIO: f64 = 1.5;

/// The gyroscope's sum of squares per axis and the accelerometer's summed norm over a
/// recording, accumulated in sample order (the same bits whether the recording is read whole or
/// in chunks), and each gyroscope axis's runs of one value, for the warnings about axes, units
/// and range.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SignalSums {
    sum_sq: [f64; 3],
    acc_norm: f64,
    n: usize,
    flat: [FlatRuns; 3],
    shortest_clip: usize,
    rate_hz: f64,
}

/// A gyroscope axis's runs of one value at its largest magnitude: a sensor at the end of its
/// range gives the same value in every swing that reaches it, while a swing's peak, however
/// coarsely quantized, differs from swing to swing.
#[derive(Debug, Clone, Copy, Default)]
struct FlatRuns {
    last: f64,
    run: usize,
    /// The largest |value| of all.
    max: f64,
    /// The largest |value| of the runs of at least the shortest clip, how many runs reach it,
    /// their samples and the longest.
    value: f64,
    runs: usize,
    samples: usize,
    longest: usize,
}

/// The slowest rate (deg/s) at which runs of one value are taken for clipping: a foot's swing
/// turns faster, and no gyroscope's range is below it.
const CLIP_MIN_DPS: f64 = 150.0;

/// The shortest run of one value (s) that counts, and how many runs must reach the axis's
/// largest value: one swing's peak may repeat a coarse sensor's value for a few samples (seen:
/// 30 ms at 164 deg/s, quantized to 1 deg/s), the peaks of three swings do not share it.
const CLIP_MIN_S: f64 = 0.01;
const CLIP_MIN_RUNS: usize = 3;

impl FlatRuns {
    fn push(&mut self, v: f64, shortest: usize) {
        self.max = self.max.max(v.abs());
        if v == self.last {
            self.run += 1;
        } else {
            if self.run >= shortest {
                self.close();
            }
            (self.last, self.run) = (v, 1);
        }
    }
    /// Counts the run that ends (one of at least the shortest clip).
    fn close(&mut self) {
        let a = self.last.abs();
        if a > self.value {
            (self.value, self.runs, self.samples, self.longest) = (a, 0, 0, 0);
        }
        if a == self.value {
            self.runs += 1;
            self.samples += self.run;
            self.longest = self.longest.max(self.run);
        }
    }
    /// Whether the long runs sit at the axis's largest value, often enough and fast enough.
    fn clips(&self) -> bool {
        self.runs >= CLIP_MIN_RUNS
            && self.value == self.max
            && self.value >= CLIP_MIN_DPS.to_radians()
    }
}

impl SignalSums {
    /// Sums for a recording sampled at `rate_hz`.
    pub(crate) fn new(rate_hz: f64) -> Self {
        Self {
            sum_sq: [0.0; 3],
            acc_norm: 0.0,
            n: 0,
            flat: [FlatRuns::default(); 3],
            shortest_clip: ((CLIP_MIN_S * rate_hz).ceil() as usize).max(2),
            rate_hz,
        }
    }

    /// Adds the samples `range` of `gyro` (rad/s) and `acc` (m/s²).
    pub(crate) fn add(&mut self, gyro: &[Vec<f64>; 3], acc: &[Vec<f64>; 3], range: Range<usize>) {
        self.add_gyro(gyro, range.clone());
        self.add_acc(acc, range);
    }

    /// Adds the samples `range` of `gyro` (rad/s) alone: the accelerometer is wanted only when
    /// too few stances are found ([`SignalSums::unit_hint`]), and [`SignalSums::add_acc`] can
    /// add it then, in the same order.
    pub(crate) fn add_gyro(&mut self, gyro: &[Vec<f64>; 3], range: Range<usize>) {
        // The three axes' sums in one pass: three chains of additions that overlap, each in
        // sample order.
        let [x, y, z] = [0, 1, 2].map(|k| &gyro[k][range.clone()]);
        let mut s = self.sum_sq;
        for ((a, b), c) in x.iter().zip(y).zip(z) {
            s = [s[0] + a * a, s[1] + b * b, s[2] + c * c];
        }
        self.sum_sq = s;
        for (f, axis) in self.flat.iter_mut().zip(gyro) {
            axis[range.clone()]
                .iter()
                .for_each(|&v| f.push(v, self.shortest_clip));
        }
        self.n += range.len();
    }

    /// Adds the samples `range` of `acc` (m/s²).
    pub(crate) fn add_acc(&mut self, acc: &[Vec<f64>; 3], range: Range<usize>) {
        self.acc_norm = range.fold(self.acc_norm, |s, i| {
            s + (acc[0][i].powi(2) + acc[1][i].powi(2) + acc[2][i].powi(2)).sqrt()
        });
    }

    /// What the units may have got wrong, for the error of a recording with too few stances:
    /// a foot's specific force averages 1.1–1.7 g over the shared recordings (the swings and
    /// the impacts add to g), so a mean under g/2 or over 3g is an accelerometer in another
    /// unit than the one read (in g read as m/s², 1.1–1.7 m/s²).
    pub(crate) fn unit_hint(&self, g0: f64) -> Option<String> {
        let mean = self.acc_norm / self.n.max(1) as f64;
        (!(0.5 * g0..=3.0 * g0).contains(&mean)).then(|| {
            // Under g/2 it reads as if in g and taken for m/s²; over 3 g the other way round.
            let (unit, fix) = if mean < 0.5 * g0 {
                ("in g", "acc_x=COLUMN:g")
            } else {
                ("in m/s² (read as g, or scaled)", "acc_x=COLUMN:mps2")
            };
            format!(
                "the accelerometer averages {mean:.3} m/s², where a foot's averages 1–2 g (g = \
                 {g0} m/s²): is it {unit}? ({}, and y and z the same)",
                Hint::Map.with(fix),
                g0 = Num(g0)
            )
        })
    }

    /// The samples added.
    pub(crate) fn samples(&self) -> usize {
        self.n
    }

    /// A warning when x or z turns more than [`PITCH_AXIS_RATIO`] times as fast as y and the
    /// pitch axis is scaled (`--axes pitch`): the sagittal strides integrate −gyro_y, and
    /// `--axes pitch` scales gyro_y alone, so both assume y is the foot's pitch axis (x forward,
    /// y left, z up).
    pub(crate) fn pitch_axis_warning(&self, scaled: ScaledAxes) -> Option<String> {
        if scaled != ScaledAxes::Pitch {
            return None;
        }
        let rms = self
            .sum_sq
            .map(|s| (s / self.n.max(1) as f64).sqrt().to_degrees());
        let (name, fastest) = if rms[0] >= rms[2] {
            ("x", rms[0])
        } else {
            ("z", rms[2])
        };
        (fastest > PITCH_AXIS_RATIO * rms[1]).then(|| {
            format!(
                "the gyroscope turns most about its {name} axis ({fastest:.0} deg/s RMS, y \
                 {:.0}): gaitcal takes y as the foot's pitch axis (x forward, y left, z up), the \
                 axis the sagittal strides integrate and {} scales; map the columns so that y is \
                 the pitch axis ({}, {}), or fit with {}",
                rms[1],
                Hint::Axes.with("pitch"),
                Hint::Format,
                Hint::Map.with("gyro_y=COLUMN"),
                Hint::Axes.with("all"),
            )
        })
    }

    /// A warning for each gyroscope axis that clips: [`CLIP_MIN_RUNS`] runs or more of
    /// [`CLIP_MIN_S`] at its largest value, over [`CLIP_MIN_DPS`] (the axis at the end of its
    /// range). The swings through them turn too little, and their strides are wrong.
    pub(crate) fn clipping_warnings(&self) -> Vec<String> {
        ["x", "y", "z"]
            .iter()
            .zip(self.flat)
            .filter_map(|(name, mut f)| {
                if f.run >= self.shortest_clip {
                    f.close();
                }
                f.clips().then(|| {
                    format!(
                        "the gyroscope {name} reads ±{:.1} deg/s in {} runs of up to {:.0} ms \
                         ({} samples): it clips at the end of its range, and the strides through \
                         those swings turn too little; a foot wants a range of ±1000 deg/s or more",
                        f.value.to_degrees(),
                        f.runs,
                        f.longest as f64 / self.rate_hz * 1e3,
                        f.samples
                    )
                })
            })
            .collect()
    }
}
