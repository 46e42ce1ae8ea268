//! One trial's trajectory at a given sensitivity (the paper's Fig. 3): the report
//! `gaitcal.track.v1` and the sample-by-sample CSV over the motion window.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::schema;
use crate::sensor::SensorFile;
use crate::strapdown::{Drift, Trajectory};

use super::{PrepareOptions, PreparedTrial, Trial};

/// A horizontal and vertical displacement (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlanarDisplacement {
    /// Horizontal (m).
    pub dx_m: f64,
    /// Vertical (m).
    pub dz_m: f64,
}

/// A window in time (s from the trial's start).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeWindow {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
}

/// `gaitcal.track.v1`: the displacement, the motion window and the pitch at both ends.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackReport {
    /// Always [`schema::TRACK`](crate::schema::TRACK).
    pub schema: &'static str,
    /// The trial.
    pub path: String,
    /// The sensitivity used, in the sensor's unit.
    pub sensitivity: f64,
    /// The processing rate (Hz).
    pub rate_hz: f64,
    /// The end point.
    pub displacement: PlanarDisplacement,
    /// The integration window.
    pub motion: TimeWindow,
    /// The initial pitch from gravity (deg).
    pub theta0_deg: f64,
    /// The pitch at the end of the window (deg).
    pub final_pitch_deg: f64,
    /// Anything to know about the trial.
    pub warnings: Vec<String>,
}

/// A trial tracked at one sensitivity: the report and the trajectory it comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// The report.
    pub report: TrackReport,
    /// θ, v and p sample by sample over the motion window (time from its start).
    pub trajectory: Trajectory,
}

impl Track {
    /// `time_s,theta_deg,vx_mps,vz_mps,x_m,z_m` over the motion window, time from the trial's
    /// start.
    pub fn to_csv(&self) -> String {
        let (tr, t0) = (&self.trajectory, self.report.motion.start_s);
        let mut text = String::from("time_s,theta_deg,vx_mps,vz_mps,x_m,z_m\n");
        for i in 0..tr.time_s.len() {
            text += &format!(
                "{},{},{},{},{},{}\n",
                t0 + tr.time_s[i],
                tr.theta_rad[i].to_degrees(),
                tr.vx_mps[i],
                tr.vz_mps[i],
                tr.x_m[i],
                tr.z_m[i]
            );
        }
        text
    }

    /// The report as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&self.report).unwrap_or_default()
    }
}

/// The farthest one trial's movement may go (m): a trial is one movement between two rests
/// (the paper's step-up, a stride), and twice a sprinter's stride (4–5 m) is beyond any. A
/// whole walk given as one trial integrates to hundreds of metres.
pub const MAX_MOVEMENT_M: f64 = 10.0;

/// Tracks a trial at `sensitivity` (in the sensor's unit), processed at `decimate_to` Hz (the
/// trial's own rate when None). A movement beyond `MAX_MOVEMENT_M` (10 m) is refused.
pub fn track(
    trial: &Trial,
    sensor: &SensorFile,
    sensitivity: f64,
    decimate_to: Option<f64>,
    options: &PrepareOptions,
    drift: Drift,
) -> Result<Track> {
    if !(sensitivity.is_finite() && sensitivity > 0.0) {
        return Err(Error::invalid(format!(
            "the sensitivity must be > 0, got {sensitivity}"
        )));
    }
    let p = PreparedTrial::new(trial, sensor, decimate_to, options)?;
    let sd = p.strapdown(drift, options.g0)?;
    let trajectory = sd.trajectory(sensitivity);
    let (dx, dz) = (trajectory.displacement.dx_m, trajectory.displacement.dz_m);
    let moved = dx.hypot(dz);
    if moved.is_nan() || moved > MAX_MOVEMENT_M {
        return Err(Error::invalid(format!(
            "{}: the trial moves dx {dx:.1} m, dz {dz:.1} m between its rests at S = \
             {sensitivity}: not one movement (a trial is a step-up or a stride). A walk is \
             reconstructed stride by stride (a six-axis recording's strides); else the \
             sensitivity or the units are wrong",
            p.name
        )));
    }
    let report = TrackReport {
        schema: schema::TRACK,
        path: p.name.clone(),
        sensitivity,
        rate_hz: p.rate_hz,
        displacement: PlanarDisplacement {
            dx_m: trajectory.displacement.dx_m,
            dz_m: trajectory.displacement.dz_m,
        },
        motion: TimeWindow {
            start_s: p.time_s(p.motion.window.start),
            end_s: p.time_s(p.motion.window.end - 1),
        },
        theta0_deg: p.theta0_rad.to_degrees(),
        final_pitch_deg: sd.final_pitch_rad(sensitivity).to_degrees(),
        warnings: p.warnings.clone(),
    };
    Ok(Track { report, trajectory })
}
