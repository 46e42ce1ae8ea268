//! `gaitcal calibrate accel|gyro|temperature`: the paper's standard (lab) calibrations.
//! Each prints what it found and, with --sensor FILE, creates or updates that sensor file.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use gaitcal::segment::StillConfig;
use gaitcal::sensor::{
    GyroCalibration, SensorFile, Unit, calibrate_poses, calibrate_turn, calibrate_turn_window,
    fit_temperature, read_sections,
};
use gaitcal::trial::{read_channel, read_temperature_log};

use crate::Failure;
use crate::util::{check_output, write};

/// The paper's standard calibrations (§3.1).
#[derive(Debug, Subcommand)]
pub enum CalibrateCommand {
    Accel(AccelArgs),
    Gyro(GyroArgs),
    Temperature(TemperatureArgs),
}

/// Accelerometer offset and sensitivity from the ±1 g two-point method.
#[derive(Debug, Args)]
#[command(after_help = "Example:\n  \
    gaitcal calibrate accel --up fixtures/lab/accel_x_up.csv --down fixtures/lab/accel_x_down.csv \\\n      \
    --axis x --sensor sensor.json")]
pub struct AccelArgs {
    /// Recording with the axis pointing up (+1 g).
    #[arg(long, value_name = "FILE")]
    up: PathBuf,
    /// Recording with the axis pointing down (−1 g).
    #[arg(long, value_name = "FILE")]
    down: PathBuf,
    /// The axis (its column acc_<axis>_<unit>).
    #[arg(long, value_parser = ["x", "y", "z"])]
    axis: String,
    /// Sensor file to create or update.
    #[arg(long, value_name = "FILE")]
    sensor: Option<PathBuf>,
    /// Sampling rate (Hz) for files without time_s.
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
}

/// Gyroscope sensitivity from a known rotation: still, turn, still.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal calibrate gyro fixtures/lab/gyro_turn_90.csv --angle 90 --sensor sensor.json\n  \
    gaitcal calibrate gyro fixtures/real/imucal/ferraris_session.csv --format imucal --rate 102.4 \\\n      \
    --axis x --sections fixtures/real/imucal/ferraris_sections.json --turn x_rot --angle -360")]
pub struct GyroArgs {
    /// The recording.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// The known angle (deg), signed: positive when the toe would rise.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    angle: f64,
    /// Sensor file to create or update.
    #[arg(long, value_name = "FILE")]
    sensor: Option<PathBuf>,
    /// Sampling rate (Hz) for files without time_s.
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// A six-axis recording (six-axis, gaitmap-left, gaitmap-right, imucal): calibrate one of its axes.
    #[arg(long, value_name = "FORMAT")]
    format: Option<String>,
    /// The gyroscope axis of a six-axis recording.
    #[arg(long, value_parser = ["x", "y", "z"], requires = "format")]
    axis: Option<String>,
    /// Sections of a calibration session (imucal's ferraris_sections.json): the turn is
    /// --turn NAME, the still sections (names without `_rot`) give the offset.
    #[arg(long, value_name = "FILE", requires = "turn")]
    sections: Option<PathBuf>,
    /// The turn's name in --sections (x_rot, y_rot, z_rot).
    #[arg(long, value_name = "NAME")]
    turn: Option<String>,
}

/// Gyroscope offset against temperature: V = β₁·T + β₀ by least squares.
#[derive(Debug, Args)]
#[command(after_help = "Example:\n  \
    gaitcal calibrate temperature fixtures/lab/temperature.csv --sensor sensor.json")]
pub struct TemperatureArgs {
    /// A CSV with temp_C and one gyro_<unit> column, the gyroscope at rest.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Sensor file to create or update (its gyroscope sensitivity converts β₁ to (deg/s)/°C).
    #[arg(long, value_name = "FILE")]
    sensor: Option<PathBuf>,
}

pub fn run(c: CalibrateCommand) -> Result<(), Failure> {
    match c {
        CalibrateCommand::Accel(a) => accel(a),
        CalibrateCommand::Gyro(a) => gyro(a),
        CalibrateCommand::Temperature(a) => temperature(a),
    }
}

/// The sensor file to update: the existing one, or a new one.
fn load(path: Option<&Path>) -> Result<SensorFile, Failure> {
    match path {
        Some(p) if p.exists() => Ok(SensorFile::read(p)?),
        _ => Ok(SensorFile::default()),
    }
}

fn save(path: Option<&Path>, file: &SensorFile, inputs: &[&Path]) -> Result<(), Failure> {
    if let Some(p) = path {
        check_output(p, inputs)?;
        write(p, &(file.to_json() + "\n"))?;
        println!("updated {}", p.display());
    }
    Ok(())
}

fn accel(a: AccelArgs) -> Result<(), Failure> {
    let prefix = format!("acc_{}_", a.axis);
    let (up, _) = read_channel(&a.up, &prefix, a.rate)?;
    let (down, _) = read_channel(&a.down, &prefix, a.rate)?;
    if up.unit != down.unit {
        return Err(Failure::Usage(format!(
            "{} is in {} but {} is in {}",
            a.up.display(),
            up.unit,
            a.down.display(),
            down.unit
        )));
    }
    let pose = calibrate_poses(&up.values, &down.values, up.unit)?;
    let c = pose.calibration;
    let u = up.unit;
    println!(
        "acc_{}: offset {:.3} {u}, sensitivity {:.3} {u}/g  (+1 g: {:.3} ± {:.3} {u}, n = {}; -1 g: {:.3} ± {:.3} {u}, n = {})",
        a.axis,
        c.offset,
        c.sensitivity_per_g,
        pose.up_mean,
        pose.up_sd,
        up.values.len(),
        pose.down_mean,
        pose.down_sd,
        down.values.len()
    );
    for (what, sd) in [("+1 g", pose.up_sd), ("-1 g", pose.down_sd)] {
        if sd > 0.02 * c.sensitivity_per_g {
            println!(
                "  warning: the {what} recording varies by {:.3} g (SD): was it still?",
                sd / c.sensitivity_per_g
            );
        }
    }
    let mut file = load(a.sensor.as_deref())?;
    let axis = a.axis.chars().next().unwrap_or('x');
    file.set_accel_axis(axis, c)?;
    save(a.sensor.as_deref(), &file, &[&a.up, &a.down])
}

fn gyro(a: GyroArgs) -> Result<(), Failure> {
    if let Some(format) = &a.format {
        return gyro_axis(&a, format);
    }
    let (channel, rate) = read_channel(&a.file, "gyro_", a.rate)?;
    let mut file = load(a.sensor.as_deref())?;
    let previous = file.gyro;
    if let Some(g) = previous
        && g.unit != channel.unit
    {
        return Err(Failure::Usage(format!(
            "the sensor file's gyroscope is in {} but {} is in {}",
            g.unit,
            a.file.display(),
            channel.unit
        )));
    }
    let mut g = previous.unwrap_or_else(|| GyroCalibration::with_unit(channel.unit));
    let nominal = g.nominal().ok_or_else(|| {
        Failure::Usage(format!(
            "{} has no default sensitivity: give a sensor file with gyro.nominal_per_dps",
            channel.unit
        ))
    })?;
    let cal = calibrate_turn(
        &channel.values,
        channel.unit,
        rate,
        nominal,
        a.angle,
        &StillConfig::default(),
    )?;
    let su = channel.unit.sensitivity_unit();
    println!(
        "gyroscope: sensitivity {:.5} {su}  (offset {:.3} {}, turn of {}° integrated over {:.3}–{:.3} s)",
        cal.sensitivity_per_dps,
        cal.offset,
        channel.unit,
        a.angle,
        cal.window_s.map_or(0.0, |w| w[0]),
        cal.window_s.map_or(0.0, |w| w[1]),
    );
    println!(
        "  angle at the nominal {nominal} {su}: {:.2}°",
        cal.angle_at(nominal)
    );
    if let Some(old) = previous.and_then(|p| p.sensitivity_per_dps) {
        println!(
            "  angle at the previous {old} {su}: {:.2}°",
            cal.angle_at(old)
        );
    }
    if let Some(after) = cal.offset_after {
        println!(
            "  offset after the turn: {after:.3} {} ({:+.3} deg/s from before)",
            channel.unit,
            (after - cal.offset) / cal.sensitivity_per_dps
        );
    }
    g.sensitivity_per_dps = Some(cal.sensitivity_per_dps);
    g.offset = Some(cal.offset);
    if g.nominal_per_dps.is_none() {
        g.nominal_per_dps = channel.unit.default_gyro_nominal();
    }
    file.gyro = Some(g);
    save(a.sensor.as_deref(), &file, &[&a.file])
}

fn temperature(a: TemperatureArgs) -> Result<(), Failure> {
    let log = read_temperature_log(&a.file)?;
    let fit = fit_temperature(&log.temp_c, &log.gyro.values)?;
    let mut file = load(a.sensor.as_deref())?;
    let unit = log.gyro.unit;
    if let Some(g) = &file.gyro
        && g.unit != unit
    {
        return Err(Failure::Usage(format!(
            "the sensor file's gyroscope is in {} but the log is in {unit}",
            g.unit
        )));
    }
    let mut g = file
        .gyro
        .unwrap_or_else(|| GyroCalibration::with_unit(unit));
    let sensitivity = g.sensitivity_per_dps.or_else(|| g.nominal()).unwrap_or(1.0);
    let t_mean = log.temp_c.iter().sum::<f64>() / log.temp_c.len() as f64;
    println!(
        "temperature model V = β1·T + β0 over {} samples, {:.3}–{:.3} °C:",
        fit.n, fit.t_min_c, fit.t_max_c
    );
    println!(
        "  β1 = {:.5} ± {:.5} (SE) {unit}/°C = {:.4} ± {:.4} (deg/s)/°C at S = {sensitivity:.5} {}",
        fit.beta1_per_c,
        fit.beta1_se_per_c,
        fit.beta1_dps_per_c(sensitivity),
        fit.beta1_se_per_c / sensitivity,
        unit.sensitivity_unit()
    );
    println!(
        "  β0 = {:.4} {unit}   (offset at {t_mean:.2} °C: {:.4} {unit})",
        fit.beta0,
        fit.offset_at(t_mean)
    );
    println!(
        "  residual SD = {:.4} {unit}, R² = {:.4}",
        fit.residual_sd, fit.r_squared
    );
    println!(
        "  largest drift over the range: {:.4} {unit} = {:.4} deg/s",
        fit.max_drift(),
        fit.max_drift() / sensitivity
    );
    if unit == Unit::DegPerSec || unit == Unit::RadPerSec {
        println!("  (the gyroscope is in {unit}: β1 in {unit}/°C is already physical)");
    }
    g.temp_coeff_per_c = Some(fit.beta1_per_c);
    g.temp_ref_c = Some(t_mean);
    file.gyro = Some(g);
    save(a.sensor.as_deref(), &file, &[&a.file])
}

/// One gyroscope axis of a six-axis session: the known angle over a named turn, the offset from
/// the still sections. The sensitivity is dimensionless (recorded/true rate).
fn gyro_axis(a: &GyroArgs, format: &str) -> Result<(), Failure> {
    let axis = match a.axis.as_deref() {
        Some("x") => 0,
        Some("y") => 1,
        Some("z") => 2,
        _ => {
            return Err(Failure::Usage(
                "give --axis x|y|z for a six-axis recording".into(),
            ));
        }
    };
    let (Some(path), Some(turn)) = (&a.sections, &a.turn) else {
        return Err(Failure::Usage(
            "give --sections FILE --turn NAME for a six-axis session".into(),
        ));
    };
    let map = gaitcal::recording::ColumnMap::of(format.parse::<gaitcal::recording::Format>()?);
    let rec = gaitcal::recording::read_recording(&a.file, &map, a.rate)?;
    let sections = read_sections(path)?;
    let window = sections
        .iter()
        .find(|(n, _)| n == turn)
        .map(|(_, r)| r.clone())
        .ok_or_else(|| Failure::Usage(format!("{}: no section '{turn}'", path.display())))?;
    let still: Vec<_> = sections
        .iter()
        .filter(|(n, _)| !n.ends_with("_rot"))
        .map(|(_, r)| r.clone())
        .collect();
    let dps: Vec<f64> = rec.gyro()[axis].iter().map(|v| v.to_degrees()).collect();
    let cal = calibrate_turn_window(&dps, rec.rate_hz(), window, &still, a.angle)?;
    println!(
        "gyro_{}: sensitivity {:.4} × nominal (recorded/true rate); offset {:.3} deg/s from {} still sections",
        ["x", "y", "z"][axis],
        cal.sensitivity_per_dps,
        cal.offset,
        still.len()
    );
    println!(
        "  the turn '{turn}' integrates to {:.1}° at the nominal sensitivity and {:.1}° at the calibrated one (known: {}°)",
        cal.angle_at(1.0),
        cal.angle_at(cal.sensitivity_per_dps),
        a.angle
    );
    Ok(())
}
