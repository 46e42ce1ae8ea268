//! Units of recorded channels, and gravity.
//!
//! A CSV column names its unit in a suffix (`gyro_mV`, `acc_x_mps2`); [`Unit`] parses and
//! writes those suffixes and converts calibrated units to SI. Raw units (mV, V, ADC counts)
//! need a lab calibration ([`crate::sensor`]) before they mean anything physical.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Standard gravity (m/s²), the default `g₀`.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// The nominal sensitivity of the paper's gyroscope, Murata ENC-03J: 0.67 mV/(deg/s) ± 20 %.
pub const ENC03J_NOMINAL_MV_PER_DPS: f64 = 0.67;

/// The largest rate a body-worn gyroscope reads (rad/s): 100 rad/s ≈ 5700 deg/s, beyond the
/// ±2000 deg/s of a foot IMU's widest range.
pub const MAX_GYRO_RADPS: f64 = 100.0;
/// The largest specific force a body-worn accelerometer reads (m/s²): about 200 g.
pub const MAX_ACC_MPS2: f64 = 2000.0;

/// The temperatures a body-worn sensor logs (°C): beyond the −40 to 125 °C of an
/// industrial-grade chip by 20–25 °C, so that a cell outside is corrupt, never a reading.
pub const TEMPERATURE_RANGE_C: (f64, f64) = (-60.0, 150.0);

/// The datasheet tolerance of the ENC-03J sensitivity (±20 %).
pub const ENC03J_TOLERANCE: f64 = 0.2;

/// A unit of a recorded channel, as written in a CSV column suffix (`gyro_mV`, `acc_x_mps2`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Unit {
    /// Millivolts (`mV`).
    MilliVolt,
    /// Volts (`V`).
    Volt,
    /// ADC counts (`counts`).
    Counts,
    /// Degrees per second (`dps`), a calibrated gyroscope.
    DegPerSec,
    /// Radians per second (`radps`), a calibrated gyroscope.
    RadPerSec,
    /// Standard gravities (`g`), a calibrated accelerometer.
    G,
    /// Metres per second squared (`mps2`), a calibrated accelerometer.
    MetersPerSec2,
}

impl Unit {
    /// Every unit, in the order of the docs.
    pub const ALL: [Unit; 7] = [
        Unit::MilliVolt,
        Unit::Volt,
        Unit::Counts,
        Unit::DegPerSec,
        Unit::RadPerSec,
        Unit::G,
        Unit::MetersPerSec2,
    ];

    /// The column suffix (`mV`, `V`, `counts`, `dps`, `radps`, `g`, `mps2`).
    pub fn suffix(self) -> &'static str {
        match self {
            Self::MilliVolt => "mV",
            Self::Volt => "V",
            Self::Counts => "counts",
            Self::DegPerSec => "dps",
            Self::RadPerSec => "radps",
            Self::G => "g",
            Self::MetersPerSec2 => "mps2",
        }
    }

    /// Raw units (voltage, counts) need a calibration to become physical.
    pub fn is_raw(self) -> bool {
        matches!(self, Self::MilliVolt | Self::Volt | Self::Counts)
    }

    /// Units a gyroscope column may have.
    pub fn is_gyro_unit(self) -> bool {
        self.is_raw() || matches!(self, Self::DegPerSec | Self::RadPerSec)
    }

    /// Units an accelerometer column may have.
    pub fn is_accel_unit(self) -> bool {
        self.is_raw() || matches!(self, Self::G | Self::MetersPerSec2)
    }

    /// The unit of a gyroscope sensitivity for a channel in this unit: `mV/(deg/s)`, or `1`
    /// (recorded rate / true rate) for a channel already in physical units.
    pub fn sensitivity_unit(self) -> &'static str {
        match self {
            Self::MilliVolt => "mV/(deg/s)",
            Self::Volt => "V/(deg/s)",
            Self::Counts => "counts/(deg/s)",
            _ => "1",
        }
    }

    /// The factor that turns `(channel − offset)/S` into rad/s.
    pub fn gyro_to_radps(self) -> f64 {
        match self {
            Self::RadPerSec => 1.0,
            _ => std::f64::consts::PI / 180.0,
        }
    }

    /// The largest magnitude a cell in this unit can hold from a body-worn sensor: ±100 V of a
    /// voltage (an analog IMU's output spans a few volts), 2³² ADC counts, and the six-axis
    /// ranges ([`MAX_GYRO_RADPS`], [`MAX_ACC_MPS2`]). Beyond it a cell is corrupt or in
    /// another unit, never data.
    pub fn max_abs(self) -> f64 {
        match self {
            Self::MilliVolt => 1e5,
            Self::Volt => 100.0,
            Self::Counts => 4_294_967_296.0,
            Self::DegPerSec => MAX_GYRO_RADPS.to_degrees(),
            Self::RadPerSec => MAX_GYRO_RADPS,
            Self::G => MAX_ACC_MPS2 / STANDARD_GRAVITY,
            Self::MetersPerSec2 => MAX_ACC_MPS2,
        }
    }

    /// A default nominal gyroscope sensitivity when no sensor file gives one: the ENC-03J's
    /// 0.67 mV/(deg/s) for voltages, and 1 for physical units. Counts have no default.
    pub fn default_gyro_nominal(self) -> Option<f64> {
        match self {
            Self::MilliVolt => Some(ENC03J_NOMINAL_MV_PER_DPS),
            Self::Volt => Some(ENC03J_NOMINAL_MV_PER_DPS / 1000.0),
            Self::DegPerSec | Self::RadPerSec => Some(1.0),
            _ => None,
        }
    }
}

impl fmt::Display for Unit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.suffix())
    }
}

impl FromStr for Unit {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Unit::ALL
            .into_iter()
            .find(|u| u.suffix() == s)
            .ok_or_else(|| {
                let known: Vec<&str> = Unit::ALL.iter().map(|u| u.suffix()).collect();
                Error::invalid(format!(
                    "unknown unit '{s}': expected one of {}",
                    known.join(", ")
                ))
            })
    }
}

impl Serialize for Unit {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.suffix())
    }
}

impl<'de> Deserialize<'de> for Unit {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse()
            .map_err(|e: Error| serde::de::Error::custom(e.to_string()))
    }
}
