//! The options of the stride pipeline, and the names they have in the shell and in Python.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::strapdown::Drift;
use crate::strapdown3d::IMPACT_POWER;
use crate::units::STANDARD_GRAVITY;
use crate::zupt::ZuptOptions;

use super::{GyroOffset, StanceConfig};

/// Which gyroscope axes a sensitivity applies to in 3-D: `pitch` or `all`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScaledAxes {
    /// The pitch axis only (y), the paper's single gyroscope.
    #[default]
    Pitch,
    /// All three axes (one sensitivity for a triaxial gyroscope).
    All,
}

/// The stride reconstruction: per-stride sagittal (`2d`, the paper's), spatial (`3d`, with the
/// velocity error as a ramp and a step) or spatial with the ZUPT-aided smoother (`ekf`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Method {
    /// The paper's sagittal method.
    #[serde(rename = "2d")]
    Sagittal,
    /// The 3-D strapdown with the velocity error of [`crate::strapdown3d`].
    #[default]
    #[serde(rename = "3d")]
    Spatial,
    /// The 3-D strapdown with the ZUPT-aided error-state Kalman smoother of [`crate::zupt`].
    #[serde(rename = "ekf")]
    Smoothed,
}

/// The velocity error a 3-D stride removes: `ramp+impact` (a step at the impacts, with a ramp
/// in the horizontal axes, where the stride has rests at both ends), `ramp`, or `none`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum VelocityError {
    /// None removed (`--drift none`).
    #[serde(rename = "none")]
    None,
    /// The paper's ramp, v = 0 at both ends.
    #[serde(rename = "ramp")]
    Ramp,
    /// A step at the impacts (push-off and landing), with a ramp in the horizontal axes.
    #[serde(rename = "ramp+impact")]
    RampImpact,
}

/// An option's value from its name, with the error naming the values there are.
fn parse_name<T: Copy>(what: &str, s: &str, names: &[(&str, T)]) -> Result<T> {
    names
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(s.trim()))
        .map(|(_, v)| *v)
        .ok_or_else(|| {
            let valid: Vec<&str> = names.iter().map(|(n, _)| *n).collect();
            Error::invalid(format!("{what} must be {}, not '{s}'", valid.join(" or ")))
        })
}

impl ScaledAxes {
    /// In words: "the pitch axis" or "all three axes".
    pub fn describe(self) -> &'static str {
        match self {
            Self::Pitch => "the pitch axis",
            Self::All => "all three axes",
        }
    }

    const NAMES: [(&'static str, Self); 2] = [("pitch", Self::Pitch), ("all", Self::All)];
}

impl Method {
    const NAMES: [(&'static str, Self); 3] = [
        ("3d", Self::Spatial),
        ("2d", Self::Sagittal),
        ("ekf", Self::Smoothed),
    ];
}

impl VelocityError {
    const NAMES: [(&'static str, Self); 3] = [
        ("ramp+impact", Self::RampImpact),
        ("ramp", Self::Ramp),
        ("none", Self::None),
    ];
}

macro_rules! named_option {
    ($t:ty, $what:literal) => {
        impl std::str::FromStr for $t {
            type Err = Error;
            fn from_str(s: &str) -> Result<Self> {
                parse_name($what, s, &<$t>::NAMES)
            }
        }
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                let name = <$t>::NAMES
                    .iter()
                    .find(|(_, v)| v == self)
                    .map_or("", |(n, _)| *n);
                f.pad(name)
            }
        }
    };
}
named_option!(ScaledAxes, "the scaled axes");
named_option!(Method, "the method");
named_option!(VelocityError, "the velocity error");

/// Refuses a gravity that is not Earth's in m/s² (0, negative, not finite, or far off): with
/// it no stance passes, and the recording would be blamed for it.
pub(crate) fn check_g0(g0: f64) -> Result<()> {
    if g0.is_finite() && (5.0..=20.0).contains(&g0) {
        return Ok(());
    }
    Err(Error::invalid(format!(
        "gravity g0 = {g0:.4e} m/s² is not Earth's: give it in m/s², between 5 and 20 (the \
         standard gravity is {STANDARD_GRAVITY})"
    )))
}

/// Options of the stride pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitOptions {
    /// Optional zero-phase low-pass (Hz) of all six channels; None for none (module docs).
    pub cutoff_hz: Option<f64>,
    /// The stance detector.
    pub stance: StanceConfig,
    /// Half-width of the gravity-reference window around a stride's start (s).
    pub gravity_s: f64,
    /// Gravity (m/s²).
    pub g0: f64,
    /// Velocity drift handling.
    pub drift: Drift,
    /// The 3-D tilt correction ([`crate::strapdown3d`]).
    pub tilt_correction: bool,
    /// Which axes a 3-D sensitivity scales.
    pub scaled_axes: ScaledAxes,
    /// The 3-D velocity error as a step at the impacts, with a ramp in the horizontal axes,
    /// fitted to the stance samples at both ends of a stride ([`crate::strapdown3d`]); the 2-D
    /// method keeps the paper's ramp.
    pub impact_step: bool,
    /// The power p of the impact step's weights ([`crate::strapdown3d::IMPACT_POWER`]).
    pub impact_power: f64,
    /// How the gyroscope offset is estimated.
    pub gyro_offset: GyroOffset,
    /// The noise model of the ZUPT smoother (`ekf`); its g₀ is the stances' gravity.
    pub zupt: ZuptOptions,
    /// Whether a fit takes targets that span a stride across a missed stance
    /// ([`super::MISSED_STANCE_DURATION_RATIO`]); by default it refuses them.
    pub allow_missed_stances: bool,
}

impl GaitOptions {
    /// Refuses options no recording can be prepared with: the one check that the in-memory
    /// and the streamed paths make.
    pub fn validate(&self) -> Result<()> {
        crate::error::ensure_positive("gravity window (s)", self.gravity_s)?;
        check_g0(self.g0)?;
        crate::error::ensure_positive("stance window (s)", self.stance.window_s)?;
        crate::error::ensure_positive("stance threshold (deg/s)", self.stance.gyro_dps)?;
        crate::error::ensure_positive("stance duration (s)", self.stance.min_duration_s)
    }
}

impl Default for GaitOptions {
    fn default() -> Self {
        Self {
            cutoff_hz: None,
            stance: StanceConfig::default(),
            gravity_s: 0.03,
            g0: STANDARD_GRAVITY,
            drift: Drift::Linear,
            tilt_correction: true,
            scaled_axes: ScaledAxes::Pitch,
            impact_step: true,
            impact_power: IMPACT_POWER,
            gyro_offset: GyroOffset::default(),
            zupt: ZuptOptions::default(),
            allow_missed_stances: false,
        }
    }
}
