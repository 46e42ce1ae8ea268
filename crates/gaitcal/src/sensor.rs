//! Sensor models and the lab calibrations that precede the in-use one (paper §3.1, DESIGN.md §4).
//!
//! * Accelerometer, per axis: `V = offset + K·f/g₀`. The ±1 g two-point method gives
//!   `offset = (V₊ + V₋)/2` and `K = (V₊ − V₋)/2` ([`AxisCalibration::from_two_point`]).
//! * Gyroscope: `V = V₀ + k_T·(T − T_ref) + S·ω` with ω in deg/s. A known rotation gives
//!   `S = ∫(V − V₀) dt / angle` ([`sensitivity_from_turn`]).
//! * Offset against temperature: `V = β₁·T + β₀`, least squares ([`fit_temperature`]).
//! * An ADC (bits, range) for the simulator ([`Adc`]).
//!
//! The sensor file `gaitcal.sensor.v1` ([`SensorFile`]) stores what these calibrations find.

use std::fmt;
use std::path::Path;
use std::str::FromStr;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Location, Result, ensure_finite, ensure_positive};
use crate::segment::{StillConfig, motion_window, period_mean, still_periods_scaled};
use crate::strapdown::cumulative_trapezoid;

/// The schema tag of the sensor file.
pub const SENSOR_SCHEMA: &str = "gaitcal.sensor.v1";

/// The nominal sensitivity of the paper's gyroscope, Murata ENC-03J: 0.67 mV/(deg/s) ± 20 %.
pub const ENC03J_NOMINAL_MV_PER_DPS: f64 = 0.67;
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
                return Err(format!("gyro.{key} must be > 0, got {v}"));
            }
        }
        if let Some(t) = self.tolerance
            && !(t.is_finite() && t > 0.0 && t < 1.0)
        {
            return Err(format!("gyro.tolerance must be in (0, 1), got {t}"));
        }
        for (key, v) in [
            ("temp_coeff_per_C", self.temp_coeff_per_c),
            ("temp_ref_C", self.temp_ref_c),
            ("offset", self.offset),
        ] {
            if let Some(v) = v
                && !v.is_finite()
            {
                return Err(format!("gyro.{key} must be finite, got {v}"));
            }
        }
        Ok(())
    }
}

/// The sensor file, `gaitcal.sensor.v1` (DESIGN.md §8).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorFile {
    /// Always [`SENSOR_SCHEMA`].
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
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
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

/// The arithmetic mean; NaN for an empty slice.
pub(crate) fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// What a known-angle gyroscope calibration found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurnCalibration {
    /// S = ∫(V − V₀) dt / angle, in unit/(deg/s).
    pub sensitivity_per_dps: f64,
    /// The offset V₀ subtracted (unit).
    pub offset: f64,
    /// ∫(V − V₀) dt over the turn (unit·s).
    pub integral: f64,
    /// The known angle (deg).
    pub angle_deg: f64,
    /// The mean output in the still period after the turn (unit), when segmented: a drift
    /// check on the offset.
    pub offset_after: Option<f64>,
    /// The integration window (s from the recording's start), when segmented.
    pub window_s: Option<[f64; 2]>,
}

impl TurnCalibration {
    /// The angle the turn integrates to at sensitivity `s` (deg): with the lab's old value
    /// or the nominal, this shows the error the calibration removes.
    pub fn angle_at(&self, sensitivity_per_dps: f64) -> f64 {
        self.integral / sensitivity_per_dps
    }
}

/// Gyroscope sensitivity from a known rotation (paper §3.1): integrate the offset-corrected
/// output over the turn by the trapezoid and divide by the known angle,
/// `S = ∫(V − V₀) dt / angle_deg`.
pub fn sensitivity_from_turn(
    turn: &[f64],
    rate_hz: f64,
    offset: f64,
    angle_deg: f64,
) -> Result<TurnCalibration> {
    if turn.len() < 2 {
        return Err(Error::TooShort {
            what: "gyroscope turn".into(),
            len: turn.len(),
            min: 2,
        });
    }
    ensure_finite("gyroscope turn", turn)?;
    ensure_positive("sampling rate (Hz)", rate_hz)?;
    if !offset.is_finite() {
        return Err(Error::invalid("gyroscope offset must be finite"));
    }
    if !(angle_deg.is_finite() && angle_deg != 0.0) {
        return Err(Error::invalid(format!(
            "the known angle must be finite and non-zero, got {angle_deg}"
        )));
    }
    let corrected: Vec<f64> = turn.iter().map(|v| v - offset).collect();
    let integral = cumulative_trapezoid(&corrected, 1.0 / rate_hz)
        .last()
        .copied()
        .unwrap_or(0.0);
    let sensitivity = integral / angle_deg;
    if sensitivity <= 0.0 {
        return Err(Error::invalid(format!(
            "the turn integrates to {integral} unit·s, of the opposite sign to the known angle \
             {angle_deg}°: is the sign of the angle right?"
        )));
    }
    Ok(TurnCalibration {
        sensitivity_per_dps: sensitivity,
        offset,
        integral,
        angle_deg,
        offset_after: None,
        window_s: None,
    })
}

/// The known-angle calibration of a whole recording: still, one turn, still. The still
/// periods come from the gyroscope alone (at the nominal sensitivity `nominal_per_dps`); the
/// offset is the mean of the first, and the turn is integrated from its end to the start of the
/// last (paper §3.1).
pub fn calibrate_turn(
    gyro: &[f64],
    unit: Unit,
    rate_hz: f64,
    nominal_per_dps: f64,
    angle_deg: f64,
    still: &StillConfig,
) -> Result<TurnCalibration> {
    ensure_positive("nominal sensitivity", nominal_per_dps)?;
    let to_dps = unit.gyro_to_radps().to_degrees() / nominal_per_dps;
    let periods = still_periods_scaled(gyro, to_dps, None, rate_hz, 1.0, still)?;
    let motion = motion_window(&periods, gyro.len(), rate_hz, still, "gyroscope turn")?;
    let offset = period_mean(gyro, motion.initial);
    let mut cal = sensitivity_from_turn(&gyro[motion.window.clone()], rate_hz, offset, angle_deg)?;
    cal.offset_after = Some(period_mean(gyro, motion.last));
    cal.window_s = Some([
        motion.window.start as f64 / rate_hz,
        (motion.window.end - 1) as f64 / rate_hz,
    ]);
    Ok(cal)
}

/// Named sample ranges of a calibration session, as imucal's `ferraris_sections.json`:
/// `{"x_p": {"start": 540, "end": 1271}, ...}` (end exclusive), in file order.
pub fn read_sections(path: &Path) -> Result<Vec<(String, std::ops::Range<usize>)>> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let loc = |e: &serde_json::Error| {
        Location::file(path)
            .at_line(e.line() as u64)
            .at_column(e.column())
    };
    let value: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&text)
        .map_err(|e| Error::parse(loc(&e), format!("not a JSON object of sections: {e}")))?;
    value
        .into_iter()
        .map(|(name, v)| {
            let get = |k: &str| {
                v.get(k)
                    .and_then(serde_json::Value::as_u64)
                    .map(|x| x as usize)
            };
            match (get("start"), get("end")) {
                (Some(a), Some(b)) if b > a => Ok((name, a..b)),
                _ => Err(Error::parse(
                    Location::file(path),
                    format!("section '{name}' needs integer start < end"),
                )),
            }
        })
        .collect()
}

/// The known-angle calibration of a turn given by its sample range, with the offset from
/// still sample ranges (the static poses of a Ferraris session): `S = ∫(ω − ω̄_still) dt / angle`.
pub fn calibrate_turn_window(
    gyro: &[f64],
    rate_hz: f64,
    turn: std::ops::Range<usize>,
    still: &[std::ops::Range<usize>],
    angle_deg: f64,
) -> Result<TurnCalibration> {
    let n = gyro.len();
    if turn.end > n || still.iter().any(|r| r.end > n || r.start >= r.end) || turn.start >= turn.end
    {
        return Err(Error::invalid(format!(
            "a sample range lies outside the recording of {n} samples"
        )));
    }
    let still_samples: Vec<f64> = still
        .iter()
        .flat_map(|r| gyro[r.clone()].iter().copied())
        .collect();
    let offset = if still_samples.is_empty() {
        0.0
    } else {
        mean(&still_samples)
    };
    let mut cal = sensitivity_from_turn(&gyro[turn.clone()], rate_hz, offset, angle_deg)?;
    cal.window_s = Some([turn.start as f64 / rate_hz, (turn.end - 1) as f64 / rate_hz]);
    Ok(cal)
}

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
    let sd = |v: &[f64], m: f64| {
        if v.len() > 1 {
            (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
        } else {
            0.0
        }
    };
    let (up_mean, down_mean) = (mean(up), mean(down));
    Ok(PoseCalibration {
        calibration: AxisCalibration::from_two_point(up_mean, down_mean, unit)?,
        up_mean,
        up_sd: sd(up, up_mean),
        down_mean,
        down_sd: sd(down, down_mean),
    })
}

/// The fitted offset-vs-temperature model `V = β₁·T + β₀` (paper Eq. 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TemperatureFit {
    /// β₁, in unit/°C.
    pub beta1_per_c: f64,
    /// The standard error of β₁ (unit/°C): residual SD / √Σ(T − T̄)².
    pub beta1_se_per_c: f64,
    /// β₀, in unit (the output extrapolated to 0 °C).
    pub beta0: f64,
    /// The residual standard deviation, √(SSR/(n − 2)), in unit.
    pub residual_sd: f64,
    /// The coefficient of determination.
    pub r_squared: f64,
    /// Number of samples.
    pub n: usize,
    /// Lowest temperature seen (°C).
    pub t_min_c: f64,
    /// Highest temperature seen (°C).
    pub t_max_c: f64,
}

impl TemperatureFit {
    /// β₁ in (deg/s)/°C for a gyroscope of sensitivity `s` unit/(deg/s).
    pub fn beta1_dps_per_c(&self, sensitivity_per_dps: f64) -> f64 {
        self.beta1_per_c / sensitivity_per_dps
    }

    /// The largest offset drift over the temperatures seen, |β₁|·(T_max − T_min), in unit.
    pub fn max_drift(&self) -> f64 {
        self.beta1_per_c.abs() * (self.t_max_c - self.t_min_c)
    }

    /// The model's output at temperature `t` (unit).
    pub fn offset_at(&self, t_c: f64) -> f64 {
        self.beta1_per_c * t_c + self.beta0
    }
}

/// Least-squares fit of `V = β₁·T + β₀` over (T, V) pairs (paper §3.1, Eq. 1), solved with
/// nalgebra's SVD on the design matrix `[T 1]`.
pub fn fit_temperature(temp_c: &[f64], output: &[f64]) -> Result<TemperatureFit> {
    if temp_c.len() != output.len() {
        return Err(Error::LengthMismatch {
            what: "output".into(),
            expected: temp_c.len(),
            found: output.len(),
        });
    }
    if temp_c.len() < 3 {
        return Err(Error::TooShort {
            what: "temperature log".into(),
            len: temp_c.len(),
            min: 3,
        });
    }
    ensure_finite("temperature", temp_c)?;
    ensure_finite("output", output)?;
    let n = temp_c.len();
    let t_min = temp_c.iter().copied().fold(f64::INFINITY, f64::min);
    let t_max = temp_c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if t_max - t_min <= 1e-9 * t_max.abs().max(1.0) {
        return Err(Error::invalid(format!(
            "the temperature does not vary ({t_min} °C throughout): β₁ cannot be estimated"
        )));
    }
    // Centre T for conditioning; β₀ is shifted back below.
    let t_mean = mean(temp_c);
    let design = DMatrix::from_fn(n, 2, |i, j| if j == 0 { temp_c[i] - t_mean } else { 1.0 });
    let y = DVector::from_column_slice(output);
    let beta = design
        .clone()
        .svd(true, true)
        .solve(&y, 1e-12)
        .map_err(|e| Error::invalid(format!("temperature regression failed: {e}")))?;
    let (beta1, intercept) = (beta[0], beta[1]);
    let residuals = &y - &design * &beta;
    let ssr = residuals.norm_squared();
    let y_mean = mean(output);
    let sst: f64 = output.iter().map(|v| (v - y_mean).powi(2)).sum();
    let residual_sd = (ssr / (n - 2) as f64).sqrt();
    let stt: f64 = temp_c.iter().map(|t| (t - t_mean).powi(2)).sum();
    Ok(TemperatureFit {
        beta1_per_c: beta1,
        beta1_se_per_c: residual_sd / stt.sqrt(),
        beta0: intercept - beta1 * t_mean,
        residual_sd,
        r_squared: if sst > 0.0 { 1.0 - ssr / sst } else { 1.0 },
        n,
        t_min_c: t_min,
        t_max_c: t_max,
    })
}

/// A uniform ADC: `bits` over `[lo, hi]` (in the unit of the values), rounding to the nearest
/// code and clipping at the rails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adc {
    /// Resolution in bits.
    pub bits: u32,
    /// The input that reads code 0.
    pub lo: f64,
    /// The input that reads the top code.
    pub hi: f64,
}

impl Adc {
    /// The paper's acquisition: 12 bits; here over 0–5000 mV (a 5 V single-supply board).
    pub const PAPER_12BIT_MV: Adc = Adc {
        bits: 12,
        lo: 0.0,
        hi: 5000.0,
    };

    /// The highest code, 2^bits − 1.
    pub fn top_code(&self) -> u32 {
        (1u32 << self.bits.min(31)) - 1
    }

    /// The input step of one code.
    pub fn lsb(&self) -> f64 {
        (self.hi - self.lo) / f64::from(self.top_code())
    }

    /// The code for an input, clipped to the rails.
    pub fn code(&self, v: f64) -> u32 {
        let c = ((v - self.lo) / self.lsb()).round();
        c.clamp(0.0, f64::from(self.top_code())) as u32
    }

    /// The input a code stands for.
    pub fn value(&self, code: u32) -> f64 {
        self.lo + f64::from(code) * self.lsb()
    }

    /// Quantise an input (code, then back to the input's unit).
    pub fn quantize(&self, v: f64) -> f64 {
        self.value(self.code(v))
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
    fn turn_recovers_sensitivity() {
        // 90° over 1 s at S = 0.68 mV/(deg/s) with a 1310 mV offset: a triangle of rate.
        let fs = 1000.0;
        let v: Vec<f64> = (0..=1000)
            .map(|i| {
                let t = i as f64 / fs;
                let w = 180.0 * (1.0 - (2.0 * t - 1.0).abs()); // ∫ = 90°
                1310.0 + 0.68 * w
            })
            .collect();
        let cal = sensitivity_from_turn(&v, fs, 1310.0, 90.0).unwrap();
        assert!(
            (cal.sensitivity_per_dps - 0.68).abs() < 1e-9,
            "{}",
            cal.sensitivity_per_dps
        );
        assert!((cal.angle_at(0.68) - 90.0).abs() < 1e-6);
        assert!(sensitivity_from_turn(&v, fs, 1310.0, -90.0).is_err());
        assert!(sensitivity_from_turn(&v, fs, 1310.0, 0.0).is_err());
        assert!(sensitivity_from_turn(&[1.0], fs, 0.0, 90.0).is_err());
    }

    #[test]
    fn temperature_fit_recovers_a_line() {
        let t: Vec<f64> = (0..100).map(|i| 22.0 + 2.0 * i as f64 / 99.0).collect();
        let v: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, t)| 0.208 * t + 1305.0 + if i % 2 == 0 { 0.01 } else { -0.01 })
            .collect();
        let f = fit_temperature(&t, &v).unwrap();
        assert!((f.beta1_per_c - 0.208).abs() < 1e-3);
        assert!((f.beta0 - 1305.0).abs() < 0.05);
        assert!(f.residual_sd > 0.009 && f.residual_sd < 0.011);
        assert!(f.r_squared > 0.99);
        assert!((f.max_drift() - 0.416).abs() < 2e-3);
        assert!((f.beta1_dps_per_c(0.68) - 0.306).abs() < 2e-3);
        assert!(fit_temperature(&[23.0; 5], &[1.0; 5]).is_err());
        assert!(fit_temperature(&[23.0; 2], &[1.0; 2]).is_err());
        assert!(fit_temperature(&[23.0; 5], &[1.0; 4]).is_err());
    }

    #[test]
    fn adc_rounds_and_clips() {
        let adc = Adc::PAPER_12BIT_MV;
        assert_eq!(adc.top_code(), 4095);
        assert_eq!(adc.code(-5.0), 0);
        assert_eq!(adc.code(6000.0), 4095);
        assert!((adc.quantize(1310.0) - 1310.0).abs() <= adc.lsb() / 2.0);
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
