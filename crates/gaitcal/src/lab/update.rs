//! The lab calibrations as user-level operations: each reads its recordings, calibrates, and
//! returns what it found with the sensor file updated by it. The command line and Python only
//! print the result and write the file.

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Num, Result};
use crate::recording::{ColumnMap, Format, read_recording};
use crate::segment::StillConfig;
use crate::sensor::{GyroCalibration, SensorFile};
use crate::units::Unit;

use super::{
    PoseCalibration, TemperatureFit, TurnCalibration, calibrate_poses, calibrate_turn,
    calibrate_turn_window, fit_temperature, read_channel, read_sections, read_temperature_log,
};

/// A pose recording whose SD exceeds this fraction of 1 g was probably not still.
pub const MAX_POSE_SD_G: f64 = 0.02;

/// The sensor file at `path` when it exists, else a new one: the file a calibration updates.
pub fn sensor_to_update(path: Option<&Path>) -> Result<SensorFile> {
    match path {
        Some(p) if p.exists() => SensorFile::read(p),
        _ => Ok(SensorFile::default()),
    }
}

/// What the ±1 g calibration of one accelerometer axis found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AccelAxisUpdate {
    /// The axis, `x`, `y` or `z`.
    pub axis: char,
    /// The raw unit of both recordings.
    pub unit: Unit,
    /// Offset and sensitivity, with each pose's mean and SD.
    pub pose: PoseCalibration,
    /// Samples in the +1 g and the −1 g recording.
    pub samples: [usize; 2],
    /// A pose that moved.
    pub warnings: Vec<String>,
    /// The sensor file with this axis set.
    #[serde(skip)]
    pub sensor: SensorFile,
}

/// The ±1 g two-point calibration of `axis` from its up and down recordings (column
/// `acc_<axis>_<unit>`), set in `sensor`.
pub fn calibrate_accel_axis(
    up: &Path,
    down: &Path,
    axis: char,
    rate_hz: Option<f64>,
    mut sensor: SensorFile,
) -> Result<AccelAxisUpdate> {
    let prefix = format!("acc_{axis}_");
    let (up_channel, _) = read_channel(up, &prefix, rate_hz)?;
    let (down_channel, _) = read_channel(down, &prefix, rate_hz)?;
    if up_channel.unit != down_channel.unit {
        return Err(Error::invalid(format!(
            "{} is in {} but {} is in {}",
            up.display(),
            up_channel.unit,
            down.display(),
            down_channel.unit
        )));
    }
    let unit = up_channel.unit;
    let pose = calibrate_poses(&up_channel.values, &down_channel.values, unit)?;
    let per_g = pose.calibration.sensitivity_per_g;
    // Pointed up and then down, the axis moves by 2 g: far more than its noise. An axis that
    // barely moves is not the one the poses pointed (a wrong --axis, or the same pose twice).
    let noise = pose.up_sd.max(pose.down_sd);
    if per_g.is_nan() || per_g.abs() <= MIN_POSE_SIGNAL_TO_NOISE * noise {
        return Err(Error::invalid(format!(
            "the {axis} axis moves by only {:.4} {unit} between {} and {} (half the difference, \
             against an SD of {noise:.4} {unit} in each): these are not the {axis} axis pointed \
             up and down; is the axis the one the poses pointed?",
            per_g.abs(),
            up.display(),
            down.display()
        )));
    }
    let warnings = [("+1 g", pose.up_sd), ("-1 g", pose.down_sd)]
        .into_iter()
        .filter(|(_, sd)| *sd > MAX_POSE_SD_G * per_g)
        .map(|(what, sd)| {
            format!(
                "the {what} recording varies by {:.3} g (SD): was it still?",
                sd / per_g
            )
        })
        .collect();
    sensor.set_accel_axis(axis, pose.calibration)?;
    Ok(AccelAxisUpdate {
        axis,
        unit,
        pose,
        samples: [up_channel.values.len(), down_channel.values.len()],
        warnings,
        sensor,
    })
}

/// What a known-angle turn found for the gyroscope.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GyroTurnUpdate {
    /// The recording's gyroscope unit.
    pub unit: Unit,
    /// The calibration.
    pub turn: TurnCalibration,
    /// The nominal sensitivity the still periods were found at.
    pub nominal: f64,
    /// The sensitivity the sensor file held before, if any.
    pub previous: Option<f64>,
    /// The sensor file with the new sensitivity and offset.
    #[serde(skip)]
    pub sensor: SensorFile,
}

/// The gyroscope sensitivity from a recording of still, a turn of `angle_deg`, still (column
/// `gyro_<unit>`), set in `sensor`.
pub fn calibrate_gyro_turn(
    file: &Path,
    angle_deg: f64,
    rate_hz: Option<f64>,
    mut sensor: SensorFile,
) -> Result<GyroTurnUpdate> {
    let (channel, rate) = read_channel(file, "gyro_", rate_hz)?;
    let previous = sensor.gyro;
    if let Some(g) = previous
        && g.unit != channel.unit
    {
        return Err(Error::invalid(format!(
            "the sensor file's gyroscope is in {} but {} is in {}",
            g.unit,
            file.display(),
            channel.unit
        )));
    }
    let mut g = previous.unwrap_or_else(|| GyroCalibration::with_unit(channel.unit));
    let nominal = g.nominal().ok_or_else(|| {
        Error::invalid(format!(
            "{} has no default sensitivity: give a sensor file with gyro.nominal_per_dps",
            channel.unit
        ))
    })?;
    let turn = calibrate_turn(
        &channel.values,
        channel.unit,
        rate,
        nominal,
        angle_deg,
        &StillConfig::default(),
    )?;
    // A turn's S far outside the datasheet's tolerance is a wrong angle (or a wrong unit), not
    // a sensor that drifted: twice the tolerance is the most a sensitivity moves in use.
    let tolerance = g.tolerance.unwrap_or(crate::units::ENC03J_TOLERANCE);
    let ratio = turn.sensitivity_per_dps / nominal;
    if !((1.0 - 2.0 * tolerance)..=(1.0 + 2.0 * tolerance)).contains(&ratio) {
        return Err(Error::invalid(format!(
            "{}: the turn of {angle_deg}° gives a sensitivity of {:.4} {}/(deg/s), {ratio:.3} × \
             the nominal {nominal} — beyond twice its ±{:.0} % tolerance; at the nominal it \
             integrates to {:.1}°: is the angle the turn's, in degrees?",
            file.display(),
            turn.sensitivity_per_dps,
            channel.unit,
            tolerance * 100.0,
            turn.angle_at(nominal),
            angle_deg = Num(angle_deg),
            nominal = Num(nominal)
        )));
    }
    g.sensitivity_per_dps = Some(turn.sensitivity_per_dps);
    g.offset = Some(turn.offset);
    if g.nominal_per_dps.is_none() {
        g.nominal_per_dps = channel.unit.default_gyro_nominal();
    }
    sensor.gyro = Some(g);
    Ok(GyroTurnUpdate {
        unit: channel.unit,
        turn,
        nominal,
        previous: previous.and_then(|p| p.sensitivity_per_dps),
        sensor,
    })
}

/// What the offset-against-temperature fit found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TemperatureUpdate {
    /// The gyroscope unit of the log.
    pub unit: Unit,
    /// The fit.
    pub fit: TemperatureFit,
    /// The sensitivity that converts β₁ to (deg/s)/°C: the file's, its nominal, or 1.
    pub sensitivity: f64,
    /// The mean temperature of the log (°C), the model's reference.
    pub t_mean_c: f64,
    /// The sensor file with β₁ and the reference temperature.
    #[serde(skip)]
    pub sensor: SensorFile,
}

/// The gyroscope offset against temperature from a log (`temp_C`, `gyro_<unit>`), set in
/// `sensor`.
pub fn calibrate_temperature(file: &Path, mut sensor: SensorFile) -> Result<TemperatureUpdate> {
    let log = read_temperature_log(file)?;
    let fit = fit_temperature(&log.temp_c, &log.gyro.values)?;
    let unit = log.gyro.unit;
    if let Some(g) = &sensor.gyro
        && g.unit != unit
    {
        return Err(Error::invalid(format!(
            "the sensor file's gyroscope is in {} but the log is in {unit}",
            g.unit
        )));
    }
    let mut g = sensor
        .gyro
        .unwrap_or_else(|| GyroCalibration::with_unit(unit));
    let sensitivity = g.sensitivity_per_dps.or_else(|| g.nominal()).unwrap_or(1.0);
    let t_mean_c = crate::stats::mean(&log.temp_c);
    g.temp_coeff_per_c = Some(fit.beta1_per_c);
    g.temp_ref_c = Some(t_mean_c);
    sensor.gyro = Some(g);
    Ok(TemperatureUpdate {
        unit,
        fit,
        sensitivity,
        t_mean_c,
        sensor,
    })
}

/// What a turn of a six-axis calibration session found for one gyroscope axis.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SessionTurn {
    /// The axis, 0 (x), 1 (y) or 2 (z).
    pub axis: usize,
    /// The calibration (dimensionless sensitivity: recorded/true rate; offset in deg/s).
    pub turn: TurnCalibration,
    /// The still sections whose mean gave the offset.
    pub still_sections: usize,
}

/// The least ±1 g signal (half the difference of the poses' means) over the poses' noise (their
/// larger SD): a still accelerometer's noise is some milli-g, so 1 g stands hundreds of SDs
/// above it; an axis under 20 SDs did not turn over between the poses.
pub const MIN_POSE_SIGNAL_TO_NOISE: f64 = 20.0;

/// The most a still section's gyroscope may vary (SD of any axis, deg/s): a resting MEMS
/// gyroscope's noise is a few tenths of a deg/s; the still-period detector's own limit.
pub const MAX_STILL_SD_DPS: f64 = 2.0;

/// The SD of rad/s samples, in deg/s.
fn sd_dps(radps: &[f64]) -> f64 {
    let n = radps.len() as f64;
    let m = radps.iter().sum::<f64>() / n;
    (radps.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n)
        .sqrt()
        .to_degrees()
}

/// An error unless section `name` (`range` of `rec`) is still: each gyroscope axis's SD under
/// [`MAX_STILL_SD_DPS`]. One rule for `calibrate gyro --sections` and `calibrate ferraris`: a
/// still section laid over a turn would put the turn into the offset.
pub(crate) fn check_still(
    rec: &crate::recording::Recording,
    name: &str,
    range: &std::ops::Range<usize>,
) -> Result<()> {
    if let Some((k, sd)) = (0..3)
        .map(|k| (k, sd_dps(&rec.gyro()[k][range.clone()])))
        .find(|(_, sd)| sd.is_nan() || *sd > MAX_STILL_SD_DPS)
    {
        return Err(Error::invalid(format!(
            "section '{name}' is not still: the gyroscope's {} axis varies by {sd:.1} deg/s \
             (SD) in it, over {MAX_STILL_SD_DPS} deg/s; its mean would be a wrong offset: check \
             the sections file",
            ["x", "y", "z"][k]
        )));
    }
    Ok(())
}

/// One gyroscope axis of a six-axis session (imucal's Ferraris sessions): the known angle over
/// the section named `turn`, the offset from the sections whose names do not end in `_rot`.
/// Every still section must be still (each axis's SD under [`MAX_STILL_SD_DPS`]), and there
/// must be one.
pub fn calibrate_session_turn(
    file: &Path,
    format: Format,
    rate_hz: Option<f64>,
    axis: usize,
    sections: &Path,
    turn_name: &str,
    angle_deg: f64,
) -> Result<SessionTurn> {
    if axis > 2 {
        return Err(Error::invalid(format!("no gyroscope axis {axis}")));
    }
    let rec = read_recording(file, &ColumnMap::of(format), rate_hz)?;
    let named = read_sections(sections)?;
    let window = named
        .iter()
        .find(|(n, _)| n == turn_name)
        .map(|(_, r)| r.clone())
        .ok_or_else(|| {
            Error::invalid(format!("{}: no section '{turn_name}'", sections.display()))
        })?;
    let still_named: Vec<_> = named.iter().filter(|(n, _)| !n.ends_with("_rot")).collect();
    if still_named.is_empty() {
        return Err(Error::invalid(format!(
            "{}: no still section (a name without '_rot'): the gyroscope offset cannot be \
             measured, and an offset of 0 would put its whole bias into the sensitivity",
            sections.display()
        )));
    }
    for (name, r) in &still_named {
        if r.end > rec.len() {
            return Err(Error::invalid(format!(
                "{}: section '{name}' ends at sample {} but the recording has {}",
                sections.display(),
                r.end,
                rec.len()
            )));
        }
        check_still(&rec, name, r)
            .map_err(|e| Error::invalid(format!("{}: {e}", sections.display())))?;
    }
    let still: Vec<_> = still_named.iter().map(|(_, r)| r.clone()).collect();
    let dps: Vec<f64> = rec.gyro()[axis].iter().map(|v| v.to_degrees()).collect();
    let turn = calibrate_turn_window(&dps, rec.rate_hz(), window, &still, angle_deg)?;
    // The same bound as a lab turn's: the recorded/true rate of a gyroscope in its stated unit
    // lies within twice the datasheet tolerance of 1.
    let reach = 2.0 * crate::units::ENC03J_TOLERANCE;
    if (turn.sensitivity_per_dps - 1.0).abs() > reach {
        return Err(Error::invalid(format!(
            "{}: the turn '{turn_name}' of {angle_deg}° gives a sensitivity of {:.4} (recorded/true \
             rate), beyond 1 ± {reach}; as recorded it integrates to {:.1}°: is the angle the \
             turn's, in degrees, and the axis its axis?",
            file.display(),
            turn.sensitivity_per_dps,
            turn.angle_at(1.0),
            angle_deg = Num(angle_deg),
            reach = Num(reach),
        )));
    }
    Ok(SessionTurn {
        axis,
        turn,
        still_sections: still.len(),
    })
}

/// The Ferraris calibration of a six-axis session file (`gaitcal calibrate ferraris`): the
/// recording read in `format`, its sections from imucal's `ferraris_sections.json`, turns of
/// `angle_deg` each.
pub fn calibrate_session_ferraris(
    file: &Path,
    format: Format,
    rate_hz: Option<f64>,
    sections: &Path,
    angle_deg: f64,
    g0: f64,
) -> Result<super::FerrarisReport> {
    let rec = read_recording(file, &ColumnMap::of(format), rate_hz)?;
    super::calibrate_ferraris(&rec, &read_sections(sections)?, angle_deg, g0)
}
