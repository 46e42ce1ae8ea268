//! Long six-axis recordings, stride by stride: stance detection, per-stride strapdown in the
//! sagittal plane (the paper's method) and in 3-D, the accelerometer check in stance, and the
//! in-use fit over many strides.
//!
//! * **Stances** (zero velocity) by SHOE ([`StanceConfig::SHOE`], the default) or the
//!   gyroscope norm ([`StanceConfig::GYRO`]); within each stance the strides rest on its
//!   longest run where the gyroscope norm stays below `gyro_dps` over the window
//!   (`stances::rests_within`): a liberal segmentation that misses no footfall, and quiet
//!   rests for everything that takes the foot as still. The brief stances of brisk walking and
//!   running come from the gait's rhythm (`rhythm`), their events and times from `events`.
//! * **Strides** run from anchor to anchor, one anchor per stance: its rest's middle sample
//!   (the first rest's last sample and the last rest's first, 0.1 s inside, at the ends of the
//!   recording). Anchoring mid-stance keeps the landing impacts inside the stride, whereas the
//!   quietest sample or a stance's edge can fall before the foot has settled. The gravity
//!   reference of a stride is the mean specific force over ±`gravity_s` around its start
//!   anchor. The anchors of a target (a targets-file row) are the quietest samples within
//!   ±0.15 s of its start and end times.
//! * The gyroscope offset is taken from the stillest 0.3 s of every still standing period
//!   ([`GyroOffset::Stillness`]; the paper's first stance is [`GyroOffset::FirstStance`]).
//! * No low-pass by default: the recordings come from digital IMUs with their own anti-alias
//!   filters, and a zero-phase low-pass smears landing impacts across the stride ends, into
//!   the rests that the impact step takes as still. `cutoff_hz` adds it.
//! * Sagittal strides use −gyro_y, acc_x, acc_z, θ₀ from gravity and the linear de-drift
//!   ([`crate::strapdown`]); 3-D strides use all six axes ([`crate::strapdown3d`]) and take
//!   gravity as the median |f̄| over the rests, those of their impact step. The
//!   accelerometer check reads the stillest samples (standing periods first), its correction
//!   the stances' foot-flat middle halves. In 3-D
//!   each stride starts with yaw 0, so horizontal distances are per-stride norms and totals are
//!   sums of them (path length), while vertical displacements add directly.

use std::ops::Range;

use rayon::prelude::*;
use serde::Serialize;

use crate::error::{Result, ensure_positive};
use crate::filter::{Padding, butter_lowpass, filtfilt_many};
use crate::recording::Recording;
use crate::segment::StillPeriod;
use crate::stats::{mean, norm3};
use crate::strapdown::{Drift, Strapdown};
use crate::strapdown3d::Strapdown3d;
use crate::zupt::ZuptSmoother;

mod accel;
mod chunked;
mod events;
mod fit;
mod models;
pub use models::StridePath;
mod offset;
mod options;
mod rates;
mod rhythm;
mod shoe;
mod signals;
mod stances;
mod stream;
mod streamed;
mod targets;
mod windows;

pub use accel::{AccCorrection, AccModel, GravityCheck, RestSamples};
use accel::{check_rest_gravity, rest_gravity_of};
use events::brief_stance_warning;
pub use events::{GaitSummary, StanceInterval, Temporal};
pub use fit::{
    DEFAULT_RECORDING_BRACKET, InUseCheck, MAX_RECORDING_S, MIN_RECORDING_S, RecordingFit,
    RecordingFitOptions, TargetResult, calibrate_recording, evaluate_targets, fit_recording,
    recording_targets,
};
pub use offset::GyroOffset;
use offset::{RestMeans, gyro_offset, rest_means, stance_still};
pub use options::{GaitOptions, Method, ScaledAxes, VelocityError};
pub use rates::{RateResult, RecordingRates, fit_at_rates};
use rhythm::{PeriodEstimator, with_brief_stances};
use signals::{SignalSums, slow_gyroscope_warning};
use stances::{Detection, detect, foot_flat, rhythm_of, too_few_stances};
pub use stances::{Detector, StanceConfig};
pub use stream::{
    DEFAULT_CHUNK_SAMPLES, StreamOptions, StreamedStrides, stream_fit, stream_strides,
    stream_strides_at,
};
pub use targets::MISSED_STANCE_DURATION_RATIO;
pub use targets::{
    Horizontal, MAX_STRIDE_DX_M, MAX_STRIDE_DZ_M, TARGET_FIELDS, WindowTarget, parse_targets,
    read_targets, target_of_fields, whole_recording_target, window_target,
};
pub(crate) use targets::{
    duration_ratios, implausible_warning, missed_stance_warning, missed_stances,
    stride_is_plausible,
};

/// What the preparation of a recording found, apart from its samples: the stances and their
/// rests, an anchor per stance, the gyroscope offset, the rests' gravity and means, the
/// rhythm, the options and the warnings. The in-memory path ([`Gait::new`]) and the streamed
/// one (`stream.rs`, its first pass) make it alike, and every stride is made from it and the
/// samples around the stride (a `SampleSpan`).
#[derive(Debug, Clone)]
pub struct GaitPlan {
    name: String,
    rate_hz: f64,
    start_s: f64,
    stances: Vec<StillPeriod>,
    /// Whether each stance is a brief one, found from the gait's rhythm ([`rhythm`]).
    brief: Vec<bool>,
    /// The stride period (s) from the gait's rhythm, when it has one.
    period_s: Option<f64>,
    /// The part of each stance the strides take as at rest (zero velocity); in time order and
    /// disjoint, as the stances are.
    rests: Vec<StillPeriod>,
    anchors: Vec<usize>,
    gyro_offset: [f64; 3],
    /// f̄ over the middle half of each stance (m/s²): the foot-flat posture.
    stance_means: Vec<[f64; 3]>,
    /// f̄ over the stillest samples of each stance, what the accelerometer check reads.
    rest_means: RestMeans,
    /// The median |f̄| over the rests (m/s²), the samples the 3-D impact step takes as still:
    /// the gravity it subtracts ([`Gait::window`]).
    rest_gravity: f64,
    options: GaitOptions,
    /// What the preparation found worth knowing (jittered time stamps, …).
    warnings: Vec<String>,
}

/// A recording prepared for stride-by-stride reconstruction: its [`GaitPlan`] (to which it
/// dereferences) with its samples, the gyroscope offset removed.
#[derive(Debug, Clone)]
pub struct Gait {
    plan: GaitPlan,
    gyro: [Vec<f64>; 3],
    /// The recording's own when not low-passed (shared, not copied).
    acc: std::sync::Arc<[Vec<f64>; 3]>,
    /// The gyroscope norm (rad/s), for anchors near a given time.
    norm: Vec<f64>,
}

impl std::ops::Deref for Gait {
    type Target = GaitPlan;
    fn deref(&self) -> &GaitPlan {
        &self.plan
    }
}

/// Samples of a recording from sample `base` on (the whole recording, or a streamed
/// recording's buffer), the gyroscope offset removed: what a stride's models are built from.
pub(crate) struct SampleSpan<'a> {
    pub(crate) base: usize,
    pub(crate) gyro: [&'a [f64]; 3],
    pub(crate) acc: [&'a [f64]; 3],
}

/// How far inside the first and the last stance their anchors are (s): the rest the first and
/// the last stride have for the impact step.
pub(crate) const EDGE_REST_S: f64 = 0.1;

/// How far from a target's time its anchor may be (s).
pub(crate) const ANCHOR_SEARCH_S: f64 = 0.15;

/// The anchor of each rest: its middle sample, but the first rest's last sample and the last
/// rest's first, [`EDGE_REST_S`] inside: the first and last stances are where the subject
/// stands, their anchors near the motion, so that the first and last strides have rests too.
fn anchors_of(rests: &[StillPeriod], rate: f64) -> Vec<usize> {
    let last = rests.len().saturating_sub(1);
    let edge = (EDGE_REST_S * rate).round() as usize;
    rests
        .iter()
        .enumerate()
        .map(|(k, p)| {
            let inset = edge.min((p.len() - 1) / 2);
            match k {
                0 => p.end - 1 - inset,
                k if k == last => p.start + inset,
                _ => (p.start + p.end) / 2,
            }
        })
        .collect()
}

/// What the preparation of a recording found worth knowing, in the order every report gives
/// it: what reading the file found (`read`: a last line cut off, jittered time stamps), then
/// what the signals say of the IMU, the offset's and the brief stances' warnings.
fn preparation_warnings(
    read: impl IntoIterator<Item = String>,
    peak_radps: f64,
    sums: &SignalSums,
    options: &GaitOptions,
    offset_warning: Option<String>,
    brief: &[bool],
    rest: &RestMeans,
) -> Vec<String> {
    read.into_iter()
        .chain(slow_gyroscope_warning(peak_radps))
        .chain(accel::z_down_warning(rest))
        .chain(sums.pitch_axis_warning(options.scaled_axes))
        .chain(sums.clipping_warnings())
        .chain(offset_warning)
        .chain(brief_stance_warning(brief))
        .collect()
}

impl Gait {
    /// Prepares a recording: optional low-pass, stance detection, offset, anchors.
    pub fn new(recording: &Recording, options: &GaitOptions) -> Result<Self> {
        options.validate()?;
        let rate = recording.rate_hz();
        let filtered = match options.cutoff_hz {
            Some(fc) => {
                let c = butter_lowpass(fc, rate)?;
                let [g, a] = [recording.gyro(), recording.acc()]
                    .map(|x| filtfilt_many([&x[0], &x[1], &x[2]], &c, Padding::Scipy));
                Some((g?, a?))
            }
            None => None,
        };
        let (gyro, acc) = filtered
            .as_ref()
            .map_or((recording.gyro(), recording.acc()), |(g, a)| (g, a));
        let Detection {
            norm,
            stat,
            stances,
            rests,
        } = detect(gyro, acc, rate, options);
        let mut period = PeriodEstimator::new(rate);
        period.extend(&norm);
        let period_s = period.period_s();
        let (stances, rests, brief) = with_brief_stances(
            &stances,
            &rests,
            &stat,
            &norm,
            rhythm_of(period_s, rate, options),
        );
        // As recorded: a low-pass would round off the plateaus of a gyroscope that clips.
        let mut sums = SignalSums::new(rate);
        sums.add_gyro(recording.gyro(), 0..norm.len());
        if stances.len() < 2 {
            sums.add_acc(recording.acc(), 0..norm.len());
            return Err(too_few_stances(
                recording.name(),
                stances.len(),
                &options.stance,
                options.g0,
                &sums,
            ));
        }
        let peak_radps = norm.iter().fold(0.0_f64, |m, &v| m.max(v));
        let (gyro_offset, offset_warning) = gyro_offset(gyro, &rests, rate, options.gyro_offset);
        // Before the offset is removed, as the chunked path reads them: the same bits.
        let stills: Vec<_> = stances
            .iter()
            .map(|p| stance_still(acc, gyro, p, rate))
            .collect();
        // The samples the strides integrate: the gyroscope less its offset, in one pass.
        let (gyro, acc) = match filtered {
            Some((mut g, a)) => {
                for (axis, o) in g.iter_mut().zip(gyro_offset) {
                    axis.iter_mut().for_each(|v| *v -= o);
                }
                (g, std::sync::Arc::new(a))
            }
            None => (
                std::array::from_fn(|k| gyro[k].iter().map(|v| v - gyro_offset[k]).collect()),
                std::sync::Arc::clone(recording.acc_shared()),
            ),
        };
        let anchors = anchors_of(&rests, rate);
        let mean_of = |r: Range<usize>| [0, 1, 2].map(|k| mean(&acc[k][r.clone()]));
        let stance_means = stances.iter().map(|p| mean_of(foot_flat(p))).collect();
        let rest_means = rest_means(&stills);
        let rest_gravity = rest_gravity_of(rests.iter().map(|p| norm3(mean_of(p.range()))), &brief);
        check_rest_gravity(rest_gravity, options).map_err(|m| recording.content_error(m))?;
        let warnings = preparation_warnings(
            recording
                .read_warning()
                .map(String::from)
                .into_iter()
                .chain(recording.time_base().and_then(|t| t.jitter_warning())),
            peak_radps,
            &sums,
            options,
            offset_warning,
            &brief,
            &rest_means,
        );
        Ok(Self {
            plan: GaitPlan {
                name: recording.name().to_string(),
                rate_hz: rate,
                start_s: recording.start_s(),
                stances,
                brief,
                period_s,
                rests,
                anchors,
                gyro_offset,
                stance_means,
                rest_means,
                rest_gravity,
                options: *options,
                warnings,
            },
            gyro,
            acc,
            norm,
        })
    }

    /// The recording's samples as a span from its first.
    pub(crate) fn span(&self) -> SampleSpan<'_> {
        SampleSpan {
            base: 0,
            gyro: [0, 1, 2].map(|k| self.gyro[k].as_slice()),
            acc: [0, 1, 2].map(|k| self.acc[k].as_slice()),
        }
    }

    /// Every stride between consecutive anchors, prepared for `method`: in parallel (rayon's
    /// pool; `RAYON_NUM_THREADS` sets its size), each stride from its own samples, in order.
    pub fn strides(&self, method: Method) -> Result<Vec<StrideModel>> {
        self.anchors
            .par_windows(2)
            .map(|a| self.window(a[0], a[1], method))
            .collect()
    }

    /// The stance anchor at a time (s), or else the quietest sample (smallest gyroscope norm)
    /// within ±0.15 s of it: where a target's window starts or ends.
    pub fn anchor_near(&self, t_s: f64) -> usize {
        let n = self.norm.len();
        let i = (((t_s - self.start_s) * self.rate_hz).round().max(0.0) as usize).min(n - 1);
        if self.anchors.contains(&i) {
            return i;
        }
        let h = (ANCHOR_SEARCH_S * self.rate_hz).round() as usize;
        (i.saturating_sub(h)..(i + h + 1).min(n))
            .min_by(|&a, &b| self.norm[a].total_cmp(&self.norm[b]))
            .unwrap_or(i)
    }

    /// Reconstructs every stride at sensitivity S (in 3-D by the 3-D strapdown).
    pub fn reconstruct(&self, sensitivity: f64) -> Result<GaitReconstruction> {
        self.reconstruct_with(sensitivity, Method::Spatial)
    }

    /// Reconstructs every stride at sensitivity S, in 3-D by `method`'s model (the 3-D
    /// strapdown, or the ZUPT smoother for [`Method::Smoothed`]) and in the sagittal plane.
    pub fn reconstruct_with(&self, sensitivity: f64, method: Method) -> Result<GaitReconstruction> {
        ensure_positive("sensitivity", sensitivity)?;
        // Each stride prepared and evaluated on its own (in parallel, as in `strides`), so
        // that no more than a stride's models a thread are held.
        let strides: Vec<StrideRow> = self
            .anchors
            .par_windows(2)
            .map(|a| self.stride_row_between(a[0], a[1], sensitivity, method))
            .collect::<Result<_>>()?;
        let total = |f: &dyn Fn(&StrideRow) -> (f64, f64)| {
            let (h, v) = strides
                .iter()
                .map(f)
                .fold((0.0, 0.0), |(a, b), (h, v)| (a + h, b + v));
            Totals {
                horizontal_m: h,
                vertical_m: v,
                inclination_deg: v.atan2(h).to_degrees(),
            }
        };
        Ok(GaitReconstruction {
            sensitivity,
            sagittal: total(&|s| (s.sagittal.dx_m, s.sagittal.dz_m)),
            spatial: total(&|s| (s.spatial.horizontal_m, s.spatial.dz_m)),
            strides,
        })
    }
}

/// One stride's model: the one its method integrates.
#[derive(Debug, Clone)]
pub enum StrideModel {
    /// The sagittal strapdown (`2d`).
    Sagittal(Strapdown),
    /// The 3-D strapdown (`3d`).
    Spatial(Strapdown3d),
    /// The 3-D strapdown with the ZUPT-aided smoother (`ekf`).
    Smoothed(ZuptSmoother),
}

/// A stride's sagittal displacement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Planar {
    /// Forward (m).
    pub dx_m: f64,
    /// Up (m).
    pub dz_m: f64,
}

/// A stride's 3-D displacement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spatial {
    /// Horizontal distance (m).
    pub horizontal_m: f64,
    /// Up (m).
    pub dz_m: f64,
    /// The tilt correction applied (deg, about world X and Y).
    pub tilt_deg: [f64; 2],
}

/// One stride.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrideRow {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// The sagittal method.
    pub sagittal: Planar,
    /// The 3-D strapdown.
    pub spatial: Spatial,
}

/// Totals over strides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Totals {
    /// Sum of horizontal distances (m).
    pub horizontal_m: f64,
    /// Sum of vertical displacements (m).
    pub vertical_m: f64,
    /// atan2(vertical, horizontal) (deg).
    pub inclination_deg: f64,
}

impl GaitPlan {
    /// The recording's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The stances found.
    pub fn stances(&self) -> &[StillPeriod] {
        &self.stances
    }
    /// How many stances are brief ones, found from the gait's rhythm (`strides::rhythm`).
    pub fn brief_stances(&self) -> usize {
        self.brief.iter().filter(|&&b| b).count()
    }
    /// The stride period (s) of the gait's rhythm, when it has one.
    pub fn period_s(&self) -> Option<f64> {
        self.period_s
    }
    /// One anchor sample per stance.
    pub fn anchors(&self) -> &[usize] {
        &self.anchors
    }
    /// What the preparation found worth knowing: every report of the recording carries it.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }
    /// The gyroscope offset removed (rad/s).
    pub fn gyro_offset_radps(&self) -> [f64; 3] {
        self.gyro_offset
    }
    /// The 3-D velocity error removed per stride: `ramp+impact` (a step at the impacts, with a
    /// ramp in the horizontal axes, where the stride has rests at both ends; the ramp
    /// elsewhere), `ramp`, or `none`.
    pub fn velocity_error(&self) -> VelocityError {
        match (self.options.drift, self.options.impact_step) {
            (Drift::None, _) => VelocityError::None,
            (Drift::Linear, true) => VelocityError::RampImpact,
            (Drift::Linear, false) => VelocityError::Ramp,
        }
    }

    /// The time (s) of sample `i`.
    pub fn time_s(&self, i: usize) -> f64 {
        self.start_s + i as f64 / self.rate_hz
    }

    /// The mean specific force over ±`gravity_s` around sample `i` of `span` (which holds
    /// them, but at the recording's ends).
    fn gravity_at(&self, span: &SampleSpan<'_>, i: usize) -> [f64; 3] {
        let h = (self.options.gravity_s * self.rate_hz).round() as usize;
        let (i, n) = (i - span.base, span.acc[0].len());
        let (lo, hi) = (i.saturating_sub(h), (i + h + 1).min(n));
        [0, 1, 2].map(|k| mean(&span.acc[k][lo..hi]))
    }

    /// The samples at rest from `i` on, `i` included (1 outside a stance), at most to `limit`.
    fn rest_after(&self, i: usize, limit: usize) -> usize {
        self.stance_at(i).map_or(1, |p| p.end.min(limit + 1) - i)
    }

    /// The samples at rest up to `i`, `i` included (1 outside a stance), at least from `limit`.
    fn rest_before(&self, i: usize, limit: usize) -> usize {
        self.stance_at(i).map_or(1, |p| i + 1 - p.start.max(limit))
    }

    /// The rest that holds sample `i`: found by bisection, the rests being in order and
    /// disjoint (a scan of them all for every stride made a long recording's strides quadratic).
    fn stance_at(&self, i: usize) -> Option<&StillPeriod> {
        let k = self.rests.partition_point(|p| p.end <= i);
        self.rests.get(k).filter(|p| p.range().contains(&i))
    }

    /// The per-axis scale of a 3-D pass at sensitivity S.
    fn scale(&self, s: f64) -> [f64; 3] {
        match self.options.scaled_axes {
            ScaledAxes::Pitch => [1.0, s, 1.0],
            ScaledAxes::All => [s; 3],
        }
    }
}

/// A whole recording reconstructed at one sensitivity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaitReconstruction {
    /// The sensitivity used (recorded/true rate).
    pub sensitivity: f64,
    /// The strides.
    pub strides: Vec<StrideRow>,
    /// Totals of the sagittal method.
    pub sagittal: Totals,
    /// Totals of the 3-D method.
    pub spatial: Totals,
}

#[cfg(all(test, feature = "simulate"))]
mod tests {
    use super::accel::offset_along_gravity;
    use super::*;
    use crate::units::STANDARD_GRAVITY;
    use nalgebra::{UnitQuaternion, Vector3};

    /// Two strides of 1 m that turn 90° each (`simulate_walk`): the net distance over both is
    /// √2 m and the path 2 m; only linking the strides' headings at the stance between tells
    /// them apart.
    #[test]
    fn a_turn_between_strides_gives_the_net_distance() {
        let config = crate::simulate::WalkConfig {
            strides: 2,
            stride_m: 1.0,
            turn_deg: 90.0,
            ..Default::default()
        };
        let walk = crate::simulate::simulate_walk(&config, 1).unwrap();
        let gait = Gait::new(&walk.recording, &GaitOptions::default()).unwrap();
        assert_eq!(gait.stances().len(), 3);
        let path_target = WindowTarget {
            start_s: walk.strides[0].start_s,
            end_s: walk.strides[1].end_s,
            dx_m: Some(2.0),
            dz_m: Some(0.0),
            horizontal: Horizontal::Path,
        };
        let net_target = WindowTarget {
            horizontal: Horizontal::Net,
            dx_m: Some(std::f64::consts::SQRT_2),
            ..path_target
        };
        let fit = fit_recording(
            &gait,
            &[path_target, net_target],
            Method::Spatial,
            (1.0 - 1e-9, 1.0 + 1e-9),
        )
        .unwrap();
        let (path_m, net_m) = (fit.targets[0].dx_m, fit.targets[1].dx_m);
        assert!((path_m - 2.0).abs() < 0.01, "path {path_m}");
        assert!(
            (net_m - std::f64::consts::SQRT_2).abs() < 0.01,
            "net {net_m}"
        );
    }

    /// Stances of one posture (within a few degrees) read g₀ plus an offset of 30 mg along the
    /// posture: the offset is found, and brings every stance to g₀.
    #[test]
    fn one_posture_gives_the_offset_along_gravity() {
        let g0 = STANDARD_GRAVITY;
        let u = Vector3::new(-0.7, 0.05, 0.7).normalize();
        let offset = u * (-0.03 * g0);
        let means: Vec<[f64; 3]> = (0..12)
            .map(|k| {
                let tilt =
                    UnitQuaternion::from_euler_angles(0.02 * (k % 3) as f64, 0.01 * k as f64, 0.0);
                let f = tilt * u * g0 + offset;
                [f.x, f.y, f.z]
            })
            .collect();
        let o = Vector3::from(offset_along_gravity(&means, g0));
        assert!((o - offset).norm() < 2e-3 * g0, "{o:?} vs {offset:?}");
        for m in &means {
            let r = (Vector3::from(*m) - o).norm() - g0;
            assert!(r.abs() < 2e-3, "{r}");
        }
        assert_eq!(offset_along_gravity(&[[0.0; 3]], g0), [0.0; 3]);
    }
}
