//! Stair climbs, stride by stride (paper §3.2 and Fig. 4, `gaitcal.stairs.v1` in docs/formats.md).
//!
//! The foot rests on a tread between strides while the other foot swings. Each stride is
//! integrated on its own, from the last sample of one still period to the first of the next,
//! with the initial pitch from gravity in the stance it starts from and a linear velocity
//! de-drift over the stride (the foot is at rest at both ends). The strides' displacements are
//! chained into the climb; its inclination is `atan2(vertical, horizontal)`.

use serde::Serialize;

use crate::error::{Error, Num, Result, ensure_positive};
use crate::recording::Recording;
use crate::schema;
use crate::segment::{period_mean, pitch_from_gravity};
use crate::strapdown::{Drift, Strapdown, StrapdownOptions};
use crate::strides::{
    AccCorrection, Gait, GaitOptions, GravityCheck, Method, StrideRow, Totals, VelocityError,
};
use crate::trial::PreparedTrial;

/// The known geometry of a staircase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StairGeometry {
    /// `risers` risers of `rise_m` each: only the total rise is known.
    Risers {
        /// Rise of one riser (m).
        rise_m: f64,
        /// Number of risers climbed.
        risers: usize,
    },
    /// `steps` steps of `rise_m` × `run_m`: rise, run and inclination are known.
    Steps {
        /// Number of steps climbed.
        steps: usize,
        /// Rise of one step (m).
        rise_m: f64,
        /// Run (tread depth) of one step (m).
        run_m: f64,
    },
}

/// What the geometry implies.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StairReference {
    /// Total rise (m).
    pub vertical_m: f64,
    /// Total run (m): steps × run, from the first tread the foot stands on to the last.
    pub horizontal_m: Option<f64>,
    /// atan(rise/run) (deg).
    pub inclination_deg: Option<f64>,
}

impl StairGeometry {
    /// Checks the geometry and returns the reference it implies.
    pub fn reference(&self) -> Result<StairReference> {
        let check = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 && v < 1.0 {
                Ok(())
            } else {
                Err(Error::invalid(format!(
                    "stair {what} {v} m must be in (0, 1) m",
                    v = Num(v)
                )))
            }
        };
        match *self {
            Self::Risers { rise_m, risers } => {
                check("rise", rise_m)?;
                if risers == 0 {
                    return Err(Error::invalid("the number of risers must be at least 1"));
                }
                Ok(StairReference {
                    vertical_m: rise_m * risers as f64,
                    horizontal_m: None,
                    inclination_deg: None,
                })
            }
            Self::Steps {
                steps,
                rise_m,
                run_m,
            } => {
                check("rise", rise_m)?;
                check("run", run_m)?;
                if steps == 0 {
                    return Err(Error::invalid("the number of steps must be at least 1"));
                }
                Ok(StairReference {
                    vertical_m: rise_m * steps as f64,
                    horizontal_m: Some(run_m * steps as f64),
                    inclination_deg: Some(rise_m.atan2(run_m).to_degrees()),
                })
            }
        }
    }
}

/// One stride.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stride {
    /// Start (s from the trial's start).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// Horizontal displacement (m).
    pub dx_m: f64,
    /// Vertical displacement (m).
    pub dz_m: f64,
    /// Within what a foot can do in one stride: finite, at most 5 m horizontally and 1 m up or
    /// down (`strides::MAX_STRIDE_DX_M`, `MAX_STRIDE_DZ_M`), and not across a missed stance. A
    /// stride beyond it most often spans a missed stance (two real strides) or a time base
    /// that is wrong.
    pub plausible: bool,
    /// It lasts about twice its neighbours: a stance was missed in it (`strides::missed_stances`).
    pub missed_stance: bool,
    /// Its temporal parameters (six-axis recordings: from its stance to the next).
    #[serde(flatten)]
    pub temporal: Option<crate::strides::Temporal>,
}

impl Stride {
    fn new(start_s: f64, end_s: f64, dx_m: f64, dz_m: f64) -> Self {
        Self {
            start_s,
            end_s,
            dx_m,
            dz_m,
            plausible: crate::strides::stride_is_plausible(dx_m, dz_m),
            missed_stance: false,
            temporal: None,
        }
    }
}

/// The rows (start, end, dx, dz) of the strides.
fn rows_of(strides: &[Stride]) -> Vec<[f64; 4]> {
    strides
        .iter()
        .map(|s| [s.start_s, s.end_s, s.dx_m, s.dz_m])
        .collect()
}

/// Flags the strides that span a missed stance (and so are not plausible).
fn flag_missed_stances(strides: &mut [Stride]) {
    let missed = crate::strides::missed_stances(&rows_of(strides));
    for (s, missed) in strides.iter_mut().zip(missed) {
        s.missed_stance = missed;
        s.plausible &= !missed;
    }
}

/// A warning naming the strides beyond what a foot can do (the first three), if any.
fn implausible_warning(method: &str, strides: &[Stride]) -> Option<String> {
    crate::strides::implausible_warning(method, &rows_of(strides))
}

/// Errors against the reference, in per cent of the reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StairError {
    /// Which way the reconstruction went: a staircase's geometry is its rise, walked up or down.
    pub direction: Direction,
    /// (|estimated| − true)/true vertical, %: the magnitude of the climb or the descent against
    /// the staircase's rise.
    pub vertical_pct: f64,
    /// (estimated − true)/true horizontal, %, when the run is known.
    pub horizontal_pct: Option<f64>,
    /// (estimated − true)/true inclination, %, when the run is known.
    pub inclination_pct: Option<f64>,
}

/// A reconstructed stair climb: `gaitcal.stairs.v1`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StairsReport {
    /// Always [`crate::schema::STAIRS`].
    pub schema: &'static str,
    /// The trial.
    pub path: String,
    /// The gyroscope sensitivity used.
    pub sensitivity: f64,
    /// The processing rate (Hz).
    pub rate_hz: f64,
    /// Total vertical displacement (m).
    pub vertical_m: f64,
    /// Total horizontal displacement (m).
    pub horizontal_m: f64,
    /// atan2(vertical, horizontal) (deg).
    pub inclination_deg: f64,
    /// The strides.
    pub strides: Vec<Stride>,
    /// The reference geometry, when given.
    pub reference: Option<StairReference>,
    /// The errors against it.
    pub error: Option<StairError>,
    /// Anything to know.
    pub warnings: Vec<String>,
    /// The chained path (time s, x m, z m), for plots.
    #[serde(skip)]
    pub path_xz: Vec<[f64; 3]>,
}

/// One method's climb of a six-axis recording.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Climb {
    /// Total vertical displacement (m).
    pub vertical_m: f64,
    /// Total horizontal distance (m), summed over strides.
    pub horizontal_m: f64,
    /// atan2(vertical, horizontal) (deg).
    pub inclination_deg: f64,
    /// The strides: `dx_m` is the horizontal distance (the 3-D norm, or the sagittal dx).
    pub strides: Vec<Stride>,
    /// The errors against the reference, when given.
    pub error: Option<StairError>,
}

/// A stair climb of a six-axis recording, both ways: `gaitcal.stairs.v1` with the 3-D figures
/// at the top level, the paper's sagittal ones under `sagittal`, and the accelerometer check.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingStairsReport {
    /// Always [`crate::schema::STAIRS`].
    pub schema: &'static str,
    /// The recording.
    pub path: String,
    /// The method of the top-level (3-D) figures: `3d` or `ekf`.
    pub method: Method,
    /// The 3-D velocity error removed per stride (`ramp+impact`, `ramp` or `none`).
    pub velocity_error: VelocityError,
    /// The gyroscope sensitivity used (recorded/true rate).
    pub sensitivity: f64,
    /// Where that sensitivity came from, when it is an in-use one (a study's).
    pub sensitivity_source: Option<String>,
    /// Stances found.
    pub stances: usize,
    /// What gait the recording shows: cadence, stance duration, brief stances.
    pub gait: crate::strides::GaitSummary,
    /// Every stance's start and end.
    pub stance_intervals: Vec<crate::strides::StanceInterval>,
    /// The strides that span a missed stance ([`Stride::missed_stance`]).
    pub missed_stance_strides: usize,
    /// The 3-D climb, flattened to the top level.
    #[serde(flatten)]
    pub spatial: Climb,
    /// The sagittal (2-D) climb.
    pub sagittal: Climb,
    /// The reference geometry, when given.
    pub reference: Option<StairReference>,
    /// The accelerometer in stance.
    pub gravity: GravityCheck,
    /// The in-use accelerometer correction, when applied.
    pub accel_correction: Option<AccCorrection>,
    /// The accelerometer in stance before the correction, when one was applied.
    pub gravity_uncorrected: Option<GravityCheck>,
    /// Anything to know.
    pub warnings: Vec<String>,
}

impl RecordingStairsReport {
    /// The report as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// The climb of a recording at one of several rates ([`climb_at_rates`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClimbAtRate {
    /// The rate reached (Hz).
    pub rate_hz: f64,
    /// Every `decimation`-th sample kept.
    pub decimation: usize,
    /// The wall time of the decimation and the reconstruction (ms).
    pub time_ms: f64,
    /// The reconstruction at that rate.
    pub report: RecordingStairsReport,
}

/// [`climb_recording`] of the recording as an IMU at each of `rates_hz` would have given it
/// ([`Recording::decimated`]): what a lower rate costs a climb.
pub fn climb_at_rates(
    recording: &Recording,
    options: &GaitOptions,
    sensitivity: f64,
    geometry: Option<&StairGeometry>,
    correct_accel: bool,
    method: Method,
    rates_hz: &[f64],
) -> Result<Vec<ClimbAtRate>> {
    rates_hz
        .iter()
        .map(|&r| {
            let t0 = std::time::Instant::now();
            let rec = recording.decimated(r)?;
            let report =
                climb_recording(&rec, options, sensitivity, geometry, correct_accel, method)?;
            Ok(ClimbAtRate {
                rate_hz: rec.rate_hz(),
                decimation: (recording.rate_hz() / rec.rate_hz()).round() as usize,
                time_ms: t0.elapsed().as_secs_f64() * 1e3,
                report,
            })
        })
        .collect()
}

/// The stair climb of a six-axis recording at `sensitivity` (recorded/true rate), stride by
/// stride in 3-D (by `method`: the 3-D strapdown, `3d`, or the ZUPT smoother, `ekf`; the
/// sagittal strides are in every report, so `2d` is refused) and in the sagittal plane. With
/// `correct_accel`, the in-use accelerometer
/// correction ([`crate::strides::GaitPlan::accel_correction`]) is estimated from the stances, applied to the
/// recording, and the stances found again on the corrected data; the report carries the
/// correction and the check before it.
pub fn climb_recording(
    recording: &Recording,
    options: &GaitOptions,
    sensitivity: f64,
    geometry: Option<&StairGeometry>,
    correct_accel: bool,
    method: Method,
) -> Result<RecordingStairsReport> {
    if method == Method::Sagittal {
        return Err(Error::invalid(
            "the strides are reconstructed in 3-D by 3d or ekf; the sagittal (2d) strides are \
             in every report, beside them",
        ));
    }
    let gait = Gait::new(recording, options)?;
    if !correct_accel {
        return recording_stairs(&gait, sensitivity, geometry, None, method);
    }
    let (c, before) = (gait.accel_correction(), gait.gravity_check());
    let corrected = Gait::new(
        &recording.with_acc_corrected(c.offset_mps2, c.gain),
        options,
    )?;
    recording_stairs(&corrected, sensitivity, geometry, Some((c, before)), method)
}

/// The stair climb of a prepared six-axis recording, stride by stride, in 3-D and in the
/// sagittal plane.
pub fn recording_stairs(
    gait: &Gait,
    sensitivity: f64,
    geometry: Option<&StairGeometry>,
    correction: Option<(AccCorrection, GravityCheck)>,
    method: Method,
) -> Result<RecordingStairsReport> {
    let reference = geometry.map(StairGeometry::reference).transpose()?;
    let r = gait.reconstruct_with(sensitivity, method)?;
    // The same times for both methods' strides.
    let temporal = gait.temporal();
    let climb = |t: &Totals, pick: &dyn Fn(&StrideRow) -> (f64, f64)| {
        let mut strides: Vec<Stride> = r
            .strides
            .iter()
            .map(|s| {
                let (dx, dz) = pick(s);
                Stride::new(s.start_s, s.end_s, dx, dz)
            })
            .collect();
        flag_missed_stances(&mut strides);
        for (s, t) in strides.iter_mut().zip(&temporal) {
            s.temporal = Some(*t);
        }
        Climb {
            vertical_m: t.vertical_m,
            horizontal_m: t.horizontal_m,
            inclination_deg: t.inclination_deg,
            strides,
            error: reference
                .map(|rf| error_against(&rf, t.vertical_m, t.horizontal_m, t.inclination_deg)),
        }
    };
    let gravity = gait.gravity_check();
    let spatial = climb(&r.spatial, &|s| (s.spatial.horizontal_m, s.spatial.dz_m));
    let sagittal = climb(&r.sagittal, &|s| (s.sagittal.dx_m, s.sagittal.dz_m));
    let implausible = implausible_warning("3-D", &spatial.strides)
        .or_else(|| implausible_warning("sagittal", &sagittal.strides));
    let missed = crate::strides::missed_stance_warning(&rows_of(&spatial.strides));
    let missed_stance_strides = spatial.strides.iter().filter(|s| s.missed_stance).count();
    Ok(RecordingStairsReport {
        schema: schema::STAIRS,
        path: gait.name().to_string(),
        method,
        velocity_error: gait.velocity_error(),
        stances: gait.stances().len(),
        gait: gait.summary(),
        stance_intervals: gait.stance_intervals(),
        missed_stance_strides,
        sensitivity,
        sensitivity_source: None,
        spatial,
        sagittal,
        reference,
        warnings: gait
            .warnings()
            .iter()
            .cloned()
            .chain(correction.as_ref().and_then(|(_, before)| {
                before.warning.as_ref().map(|_| {
                    format!(
                        "before the in-use correction the accelerometer read {:.3} m/s² in \
                             stance ({:+.1} % from g): the figures here are corrected",
                        before.median_mps2, before.error_pct
                    )
                })
            }))
            .chain(gravity.warning.iter().cloned())
            .chain(implausible)
            .chain(missed)
            .collect(),
        gravity,
        accel_correction: correction.as_ref().map(|(c, _)| *c),
        gravity_uncorrected: correction.map(|(_, before)| before),
    })
}

/// Up or down a staircase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// The reconstruction rises.
    Ascent,
    /// The reconstruction falls: a stair descent, compared by its magnitude.
    Descent,
}

/// The errors against the staircase, by magnitude: a descent of the rise is 0 % off, not −200 %.
fn error_against(
    r: &StairReference,
    vertical: f64,
    horizontal: f64,
    inclination: f64,
) -> StairError {
    let direction = if vertical < 0.0 {
        Direction::Descent
    } else {
        Direction::Ascent
    };
    let (vertical, inclination) = (vertical.abs(), inclination.abs());
    StairError {
        direction,
        vertical_pct: (vertical - r.vertical_m) / r.vertical_m * 100.0,
        horizontal_pct: r.horizontal_m.map(|h| (horizontal - h) / h * 100.0),
        inclination_pct: r.inclination_deg.map(|i| (inclination - i) / i * 100.0),
    }
}

impl StairsReport {
    /// The report as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// Reconstructs a stair climb stride by stride at sensitivity S.
pub fn reconstruct_stairs(
    prepared: &PreparedTrial,
    sensitivity: f64,
    drift: Drift,
    g0: f64,
    geometry: Option<&StairGeometry>,
) -> Result<StairsReport> {
    ensure_positive("sensitivity", sensitivity)?;
    let reference = geometry.map(StairGeometry::reference).transpose()?;
    let periods = &prepared.still;
    let first = periods
        .iter()
        .position(|p| *p == prepared.motion.initial)
        .unwrap_or(0);
    let mut strides = Vec::new();
    let mut path_xz = Vec::new();
    let mut origin = [0.0, 0.0];
    for pair in periods[first..].windows(2) {
        let (stance, next) = (pair[0], pair[1]);
        let w = (stance.end - 1)..(next.start + 1);
        let theta0 = pitch_from_gravity(
            period_mean(&prepared.fx_mps2, stance),
            period_mean(&prepared.fz_mps2, stance),
        );
        let sd = Strapdown::new(
            &prepared.gyro_rate[w.clone()],
            &prepared.fx_mps2[w.clone()],
            &prepared.fz_mps2[w.clone()],
            prepared.rate_hz,
            theta0,
            StrapdownOptions { g0, drift },
        )?;
        let tr = sd.trajectory(sensitivity);
        for k in 0..tr.time_s.len() {
            path_xz.push([
                prepared.time_s(w.start) + tr.time_s[k],
                origin[0] + tr.x_m[k],
                origin[1] + tr.z_m[k],
            ]);
        }
        let d = tr.displacement;
        origin = [origin[0] + d.dx_m, origin[1] + d.dz_m];
        strides.push(Stride::new(
            prepared.time_s(w.start),
            prepared.time_s(w.end - 1),
            d.dx_m,
            d.dz_m,
        ));
    }
    if strides.is_empty() {
        return Err(Error::Segmentation {
            what: prepared.name.clone(),
            message: "no stride found between still periods".into(),
        });
    }
    let (horizontal, vertical) = (origin[0], origin[1]);
    let inclination = vertical.atan2(horizontal).to_degrees();
    let error = reference.map(|r| error_against(&r, vertical, horizontal, inclination));
    Ok(StairsReport {
        schema: schema::STAIRS,
        path: prepared.name.clone(),
        sensitivity,
        rate_hz: prepared.rate_hz,
        vertical_m: vertical,
        horizontal_m: horizontal,
        inclination_deg: inclination,
        reference,
        error,
        warnings: prepared
            .warnings
            .iter()
            .cloned()
            .chain(implausible_warning("sagittal", &strides))
            .collect(),
        strides,
        path_xz,
    })
}

#[cfg(all(test, feature = "simulate"))]
#[path = "stairs_tests.rs"]
mod tests;
