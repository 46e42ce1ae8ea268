//! The sensor file `gaitcal.sensor.v1`: what the lab calibrations found (paper §3.1), read by
//! every command that converts raw channels.
//!
//! * Accelerometer, per axis: `V = offset + K·f/g₀` ([`AxisCalibration`]).
//! * Gyroscope: `V = V₀ + k_T·(T − T_ref) + S·ω` with ω in deg/s ([`GyroCalibration`]).
//!
//! The calibrations that fill it are in [`crate::lab`].

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Location, Num, Result};
use crate::io::read_text;
use crate::schema::SENSOR as SENSOR_SCHEMA;
use crate::units::Unit;

/// One accelerometer axis: `V = offset + K·f/g₀`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisCalibration {
    /// The raw unit of offset and sensitivity.
    pub unit: Unit,
    /// Output at 0 g, in `unit`.
    pub offset: f64,
    /// Output change per g, in `unit`/g.
    pub sensitivity_per_g: f64,
}

impl AxisCalibration {
    /// The ±1 g two-point calibration (paper §3.1): the axis pointing up reads `v_up` (+1 g),
    /// pointing down `v_down` (−1 g).
    pub fn from_two_point(v_up: f64, v_down: f64, unit: Unit) -> Result<Self> {
        if !(v_up.is_finite() && v_down.is_finite()) {
            return Err(Error::invalid(
                "two-point calibration needs finite readings",
            ));
        }
        if !unit.is_raw() {
            return Err(Error::invalid(format!(
                "two-point calibration is for raw units (mV, V, counts), not {unit}"
            )));
        }
        let sensitivity_per_g = (v_up - v_down) / 2.0;
        if sensitivity_per_g <= 0.0 {
            return Err(Error::invalid(format!(
                "the +1 g reading ({v_up} {unit}) is not above the -1 g reading ({v_down} {unit}): \
                 were the files or the axis swapped?"
            )));
        }
        Ok(Self {
            unit,
            offset: (v_up + v_down) / 2.0,
            sensitivity_per_g,
        })
    }

    /// The specific force in g for a raw reading.
    pub fn to_g(&self, v: f64) -> f64 {
        (v - self.offset) / self.sensitivity_per_g
    }

    fn validate(&self, axis: &str) -> std::result::Result<(), String> {
        if !self.unit.is_raw() {
            return Err(format!(
                "accel.{axis}.unit must be mV, V or counts, not {}",
                self.unit
            ));
        }
        if !self.offset.is_finite() {
            return Err(format!("accel.{axis}.offset must be finite"));
        }
        if !(self.sensitivity_per_g.is_finite() && self.sensitivity_per_g > 0.0) {
            return Err(format!(
                "accel.{axis}.sensitivity_per_g must be > 0, got {}",
                self.sensitivity_per_g
            ));
        }
        Ok(())
    }
}

/// The accelerometer axes of a sensor file.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccelCalibration {
    /// The forward axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<AxisCalibration>,
    /// The lateral axis (3-D data only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<AxisCalibration>,
    /// The normal axis.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<AxisCalibration>,
}

/// The gyroscope section of a sensor file.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GyroCalibration {
    /// The raw unit of the channel (`mV`, `V`, `counts`, or `dps`/`radps` for calibrated data).
    pub unit: Unit,
    /// The lab sensitivity, `unit`/(deg/s) (dimensionless for dps/radps input).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sensitivity_per_dps: Option<f64>,
    /// The datasheet's nominal sensitivity: the centre of the default search bracket.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub nominal_per_dps: Option<f64>,
    /// The datasheet's relative tolerance: the half-width of the default bracket (0.2 = ±20 %).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance: Option<f64>,
    /// Offset drift with temperature, `unit`/°C (β₁ of the temperature model).
    #[serde(
        rename = "temp_coeff_per_C",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub temp_coeff_per_c: Option<f64>,
    /// The temperature at which the offset was measured (°C).
    #[serde(
        rename = "temp_ref_C",
        default,
        skip_serializing_if = "Option::is_none"
    )]
    pub temp_ref_c: Option<f64>,
    /// The still offset found in the lab, `unit` (informational: trials use their own still
    /// period).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub offset: Option<f64>,
}

impl GyroCalibration {
    /// A gyroscope section with only a unit.
    pub fn with_unit(unit: Unit) -> Self {
        Self {
            unit,
            sensitivity_per_dps: None,
            nominal_per_dps: None,
            tolerance: None,
            temp_coeff_per_c: None,
            temp_ref_c: None,
            offset: None,
        }
    }

    /// The nominal sensitivity: `nominal_per_dps`, else the lab `sensitivity_per_dps`, else the
    /// unit's default.
    pub fn nominal(&self) -> Option<f64> {
        self.nominal_per_dps
            .or(self.sensitivity_per_dps)
            .or_else(|| self.unit.default_gyro_nominal())
    }

    fn validate(&self) -> std::result::Result<(), String> {
        if !self.unit.is_gyro_unit() {
            return Err(format!(
                "gyro.unit must be a gyroscope unit, not {}",
                self.unit
            ));
        }
        for (key, v) in [
            ("sensitivity_per_dps", self.sensitivity_per_dps),
            ("nominal_per_dps", self.nominal_per_dps),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v > 0.0)
            {
                return Err(format!("gyro.{key} must be > 0, got {}", Num(v)));
            }
        }
        if let Some(t) = self.tolerance
            && !(t.is_finite() && t > 0.0 && t < 1.0)
        {
            return Err(format!("gyro.tolerance must be in (0, 1), got {}", Num(t)));
        }
        for (key, v) in [
            ("temp_coeff_per_C", self.temp_coeff_per_c),
            ("temp_ref_C", self.temp_ref_c),
            ("offset", self.offset),
        ] {
            if let Some(v) = v
                && !v.is_finite()
            {
                return Err(format!("gyro.{key} must be finite, got {}", Num(v)));
            }
        }
        Ok(())
    }
}

/// The sensor file, `gaitcal.sensor.v1` (docs/formats.md).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorFile {
    /// Always [`crate::schema::SENSOR`].
    pub schema: String,
    /// Accelerometer axes.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accel: Option<AccelCalibration>,
    /// The gyroscope.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gyro: Option<GyroCalibration>,
    /// The file it was read from, to name in messages (not part of the file, nor of equality).
    #[serde(skip)]
    pub source: Option<std::path::PathBuf>,
}

impl PartialEq for SensorFile {
    fn eq(&self, other: &Self) -> bool {
        (&self.schema, &self.accel, &self.gyro) == (&other.schema, &other.accel, &other.gyro)
    }
}

impl Default for SensorFile {
    fn default() -> Self {
        Self {
            schema: SENSOR_SCHEMA.to_string(),
            accel: None,
            gyro: None,
            source: None,
        }
    }
}

impl SensorFile {
    /// Parses and validates a sensor file's text; `path` is only used in messages.
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        let sensor_err =
            |line: Option<u64>, column: Option<usize>, message: String| Error::Sensor {
                location: Location {
                    path: Some(path.to_path_buf()),
                    line,
                    column,
                    column_name: None,
                },
                message,
            };
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| {
            sensor_err(
                Some(e.line() as u64),
                Some(e.column()),
                format!("not valid JSON: {e}"),
            )
        })?;
        match value.get("schema").and_then(|s| s.as_str()) {
            Some(SENSOR_SCHEMA) => {}
            Some(other) if other.starts_with("gaitcal.sensor.") => {
                return Err(sensor_err(
                    None,
                    None,
                    format!(
                        "unsupported schema version '{other}': this gaitcal reads {SENSOR_SCHEMA}"
                    ),
                ));
            }
            Some(other) => {
                return Err(sensor_err(
                    None,
                    None,
                    format!("schema is '{other}', expected '{SENSOR_SCHEMA}'"),
                ));
            }
            None => {
                return Err(sensor_err(
                    None,
                    None,
                    format!("missing key 'schema' (\"{SENSOR_SCHEMA}\")"),
                ));
            }
        }
        let mut file: SensorFile = serde_json::from_str(text)
            .map_err(|e| sensor_err(Some(e.line() as u64), Some(e.column()), e.to_string()))?;
        file.validate().map_err(|m| sensor_err(None, None, m))?;
        file.source = Some(path.to_path_buf());
        Ok(file)
    }

    /// Reads and validates a sensor file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        Self::from_json(&text, path)
    }

    /// The file as pretty JSON.
    pub fn to_json(&self) -> String {
        // Serialising plain structs of numbers and strings to a String cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks every value's domain.
    pub fn validate(&self) -> std::result::Result<(), String> {
        if self.schema != SENSOR_SCHEMA {
            return Err(format!(
                "schema is '{}', expected '{SENSOR_SCHEMA}'",
                self.schema
            ));
        }
        if let Some(accel) = &self.accel {
            for (axis, cal) in [("x", accel.x), ("y", accel.y), ("z", accel.z)] {
                if let Some(cal) = cal {
                    cal.validate(axis)?;
                }
            }
        }
        if let Some(gyro) = &self.gyro {
            gyro.validate()?;
        }
        Ok(())
    }

    /// The calibration of accelerometer axis `x`, `y` or `z`.
    pub fn accel_axis(&self, axis: char) -> Option<&AxisCalibration> {
        let accel = self.accel.as_ref()?;
        match axis {
            'x' => accel.x.as_ref(),
            'y' => accel.y.as_ref(),
            'z' => accel.z.as_ref(),
            _ => None,
        }
    }

    /// Sets one accelerometer axis.
    pub fn set_accel_axis(&mut self, axis: char, cal: AxisCalibration) -> Result<()> {
        let accel = self.accel.get_or_insert_with(AccelCalibration::default);
        match axis {
            'x' => accel.x = Some(cal),
            'y' => accel.y = Some(cal),
            'z' => accel.z = Some(cal),
            other => {
                return Err(Error::invalid(format!(
                    "unknown accelerometer axis '{other}'"
                )));
            }
        }
        Ok(())
    }
}

/// Converts an accelerometer channel to m/s². Raw units need the axis calibration, in the same
/// unit; physical units (`g`, `mps2`) need none.
pub fn accel_to_mps2(
    values: &[f64],
    unit: Unit,
    calibration: Option<&AxisCalibration>,
    g0: f64,
    what: &str,
) -> Result<Vec<f64>> {
    match unit {
        Unit::MetersPerSec2 => Ok(values.to_vec()),
        Unit::G => Ok(values.iter().map(|v| v * g0).collect()),
        u if u.is_raw() => {
            let cal = calibration.ok_or_else(|| {
                Error::invalid(format!(
                    "{what} is in {u}: a sensor file with its offset and sensitivity is needed \
                     (gaitcal calibrate accel), or give the column in g or mps2"
                ))
            })?;
            if cal.unit != u {
                return Err(Error::invalid(format!(
                    "{what} is in {u} but its calibration in the sensor file is in {}",
                    cal.unit
                )));
            }
            Ok(values.iter().map(|&v| cal.to_g(v) * g0).collect())
        }
        other => Err(Error::invalid(format!(
            "{what}: {other} is not an accelerometer unit"
        ))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_point_recovers_offset_and_sensitivity() {
        let c = AxisCalibration::from_two_point(2547.0 + 103.4, 2547.0 - 103.4, Unit::MilliVolt)
            .unwrap();
        assert!((c.offset - 2547.0).abs() < 1e-12 && (c.sensitivity_per_g - 103.4).abs() < 1e-12);
        assert!((c.to_g(2547.0 + 103.4) - 1.0).abs() < 1e-12);
        assert!(AxisCalibration::from_two_point(1.0, 2.0, Unit::MilliVolt).is_err());
        assert!(AxisCalibration::from_two_point(2.0, 1.0, Unit::G).is_err());
        assert!(AxisCalibration::from_two_point(f64::NAN, 1.0, Unit::MilliVolt).is_err());
    }

    #[test]
    fn sensor_file_round_trips_and_rejects_bad_files() {
        let p = Path::new("s.json");
        let text = r#"{"schema": "gaitcal.sensor.v1",
 "accel": {"x": {"unit": "mV", "offset": 2547.0, "sensitivity_per_g": 103.4},
           "z": {"unit": "mV", "offset": 2497.6, "sensitivity_per_g": 100.2}},
 "gyro":  {"unit": "mV", "sensitivity_per_dps": 0.68, "nominal_per_dps": 0.67, "tolerance": 0.2,
           "temp_coeff_per_C": 0.208, "temp_ref_C": 23.0}}"#;
        let f = SensorFile::from_json(text, p).unwrap();
        assert_eq!(f.accel_axis('z').unwrap().sensitivity_per_g, 100.2);
        assert_eq!(f.gyro.unwrap().temp_coeff_per_c, Some(0.208));
        assert_eq!(SensorFile::from_json(&f.to_json(), p).unwrap(), f);
        for (bad, needle) in [
            ("{", "not valid JSON"),
            ("[]", "missing key 'schema'"),
            (
                r#"{"schema": "gaitcal.sensor.v2"}"#,
                "unsupported schema version",
            ),
            (r#"{"schema": "other"}"#, "expected 'gaitcal.sensor.v1'"),
            (
                r#"{"schema": "gaitcal.sensor.v1", "gyro": {}}"#,
                "missing field `unit`",
            ),
            (
                r#"{"schema": "gaitcal.sensor.v1", "gyro": {"unit": "furlongs"}}"#,
                "unknown unit",
            ),
            (
                r#"{"schema": "gaitcal.sensor.v1", "gyro": {"unit": "mV", "nominal_per_dps": -1}}"#,
                "must be > 0",
            ),
            (
                r#"{"schema": "gaitcal.sensor.v1", "accel": {"x": {"unit": "g", "offset": 0, "sensitivity_per_g": 1}}}"#,
                "mV, V or counts",
            ),
            (
                r#"{"schema": "gaitcal.sensor.v1", "extra": 1}"#,
                "unknown field",
            ),
        ] {
            let e = SensorFile::from_json(bad, p).unwrap_err();
            assert!(matches!(e, Error::Sensor { .. }), "{bad}: {e:?}");
            assert!(e.to_string().contains(needle), "{bad}: {e}");
        }
    }

    #[test]
    fn accel_conversion_needs_matching_units() {
        let cal = AxisCalibration {
            unit: Unit::MilliVolt,
            offset: 2500.0,
            sensitivity_per_g: 100.0,
        };
        let v = accel_to_mps2(&[2600.0], Unit::MilliVolt, Some(&cal), 9.8, "acc_x").unwrap();
        assert!((v[0] - 9.8).abs() < 1e-12);
        assert!(accel_to_mps2(&[2.6], Unit::Volt, Some(&cal), 9.8, "acc_x").is_err());
        assert!(accel_to_mps2(&[2600.0], Unit::MilliVolt, None, 9.8, "acc_x").is_err());
        assert_eq!(
            accel_to_mps2(&[1.0], Unit::G, None, 9.8, "acc_x").unwrap(),
            vec![9.8]
        );
        assert!(accel_to_mps2(&[1.0], Unit::DegPerSec, None, 9.8, "acc_x").is_err());
    }
}
