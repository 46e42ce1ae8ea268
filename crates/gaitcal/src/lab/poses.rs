//! The ±1 g two-point calibration of one accelerometer axis (paper §3.1):
//! `offset = (V₊ + V₋)/2`, `K = (V₊ − V₋)/2`.

use serde::Serialize;

use crate::error::{Error, Result, ensure_finite};
use crate::sensor::AxisCalibration;
use crate::stats::{mean, sd_about};
use crate::units::Unit;

/// The ±1 g two-point calibration of one accelerometer axis from two recordings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PoseCalibration {
    /// Offset and sensitivity.
    pub calibration: AxisCalibration,
    /// Mean of the +1 g recording (unit).
    pub up_mean: f64,
    /// SD of the +1 g recording (unit).
    pub up_sd: f64,
    /// Mean of the −1 g recording (unit).
    pub down_mean: f64,
    /// SD of the −1 g recording (unit).
    pub down_sd: f64,
}

/// Two-point calibration from the samples of an axis pointing up and pointing down.
pub fn calibrate_poses(up: &[f64], down: &[f64], unit: Unit) -> Result<PoseCalibration> {
    for (what, v) in [("+1 g recording", up), ("-1 g recording", down)] {
        if v.is_empty() {
            return Err(Error::TooShort {
                what: what.into(),
                len: 0,
                min: 1,
            });
        }
        ensure_finite(what, v)?;
    }
    // One sample has no spread to report: 0, not an error.
    let sd = |v: &[f64], m: f64| sd_about(v, m).unwrap_or(0.0);
    let (up_mean, down_mean) = (mean(up), mean(down));
    Ok(PoseCalibration {
        calibration: AxisCalibration::from_two_point(up_mean, down_mean, unit)?,
        up_mean,
        up_sd: sd(up, up_mean),
        down_mean,
        down_sd: sd(down, down_mean),
    })
}
