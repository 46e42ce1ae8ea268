//! `gaitcal calibrate accel|gyro|temperature`: the paper's standard (lab) calibrations, and
//! `ferraris`, a six-axis IMU's. Each prints what it found and, with --sensor FILE, creates or
//! updates that sensor file.

use std::path::{Path, PathBuf};

use clap::{Args, Subcommand};
use gaitcal::lab::update::{
    calibrate_accel_axis, calibrate_gyro_turn, calibrate_session_ferraris, calibrate_session_turn,
    calibrate_temperature, sensor_to_update,
};
use gaitcal::recording::Format;
use gaitcal::sensor::SensorFile;
use gaitcal::units::Unit;

use crate::Failure;
use crate::util::{check_output, write};

/// The paper's standard calibrations (§3.1).
#[derive(Debug, Subcommand)]
pub enum CalibrateCommand {
    Accel(AccelArgs),
    Gyro(GyroArgs),
    Temperature(TemperatureArgs),
    Ferraris(FerrarisArgs),
}

/// A six-axis IMU from one session (Ferraris et al. 1995, as imucal): six static poses and
/// three turns give both sensors' offsets and 3×3 gain-and-misalignment matrices.
#[derive(Debug, Args)]
#[command(after_help = "Example:\n  \
    gaitcal calibrate ferraris fixtures/real/imucal/ferraris_session.csv --format imucal --rate 102.4 \\\n      \
    --sections fixtures/real/imucal/ferraris_sections.json --sensor imu.json")]
pub struct FerrarisArgs {
    /// The session recording.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Its format (six-axis, gaitmap-left, gaitmap-right, imucal, pyshoe).
    #[arg(long, value_name = "FORMAT", default_value = "imucal")]
    format: String,
    /// Sampling rate (Hz) for files without a time column.
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// The session's sections (imucal's ferraris_sections.json): x_p, x_a, y_p, y_a, z_p, z_a
    /// (each axis up, then down) and x_rot, y_rot, z_rot (a turn about each axis).
    #[arg(long, value_name = "FILE")]
    sections: PathBuf,
    /// The angle of each turn (deg), signed in the recording's frame.
    #[arg(long, value_name = "DEG", default_value_t = -360.0, allow_negative_numbers = true)]
    angle: f64,
    /// Gravity (m/s²).
    #[arg(long, value_name = "M/S2", default_value_t = gaitcal::units::STANDARD_GRAVITY)]
    g0: f64,
    /// Write the calibration (gaitcal.imu6.v1), for `--sensor` of stairs and fit on this IMU's
    /// recordings.
    #[arg(long, value_name = "OUT.json")]
    sensor: Option<PathBuf>,
    /// Print the calibration and its checks as JSON.
    #[arg(long)]
    json: bool,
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
        CalibrateCommand::Ferraris(a) => ferraris(a),
    }
}

fn ferraris(a: FerrarisArgs) -> Result<(), Failure> {
    if let Some(p) = &a.sensor {
        check_output(p, &[&a.file, &a.sections])?;
    }
    let format: Format = a.format.parse()?;
    let r = calibrate_session_ferraris(&a.file, format, a.rate, &a.sections, a.angle, a.g0)?;
    let c = &r.calibration;
    if a.json {
        crate::util::print_json(&serde_json::to_string_pretty(&r).unwrap_or_default());
    } else {
        let row = |m: &[f64; 3]| format!("[{:>8.5} {:>8.5} {:>8.5}]", m[0], m[1], m[2]);
        println!(
            "{}: Ferraris calibration, reading = M·true + b",
            a.file.display()
        );
        println!(
            "  accelerometer b = {} m/s²  M = {} {} {}",
            row(&c.acc_offset_mps2),
            row(&c.acc_matrix[0]),
            row(&c.acc_matrix[1]),
            row(&c.acc_matrix[2])
        );
        let b_dps = c.gyro_offset_radps.map(f64::to_degrees);
        println!(
            "  gyroscope     b = {} deg/s M = {} {} {}",
            row(&b_dps),
            row(&c.gyro_matrix[0]),
            row(&c.gyro_matrix[1]),
            row(&c.gyro_matrix[2])
        );
        println!(
            "  calibrated: static poses |f| {:.3}–{:.3} m/s² (at most {:.2} % from g); turns {:.1}°, {:.1}°, {:.1}° (about the other axes at most {:.2}°)",
            r.pose_norms_mps2
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min),
            r.pose_norms_mps2
                .iter()
                .copied()
                .fold(f64::NEG_INFINITY, f64::max),
            r.pose_error_pct,
            r.turn_angles_deg[0],
            r.turn_angles_deg[1],
            r.turn_angles_deg[2],
            r.turn_cross_deg.iter().copied().fold(0.0, f64::max)
        );
        for w in &r.warnings {
            println!("  warning: {w}");
        }
    }
    if let Some(p) = &a.sensor {
        write(p, &(c.to_json() + "\n"))?;
        if !a.json {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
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
    let axis = a.axis.chars().next().unwrap_or('x');
    let sensor = sensor_to_update(a.sensor.as_deref())?;
    let r = calibrate_accel_axis(&a.up, &a.down, axis, a.rate, sensor)?;
    let (c, p, u) = (r.pose.calibration, &r.pose, r.unit);
    println!(
        "acc_{}: offset {:.3} {u}, sensitivity {:.3} {u}/g  (+1 g: {:.3} ± {:.3} {u}, n = {}; -1 g: {:.3} ± {:.3} {u}, n = {})",
        a.axis,
        c.offset,
        c.sensitivity_per_g,
        p.up_mean,
        p.up_sd,
        r.samples[0],
        p.down_mean,
        p.down_sd,
        r.samples[1]
    );
    for w in &r.warnings {
        println!("  warning: {w}");
    }
    save(a.sensor.as_deref(), &r.sensor, &[&a.up, &a.down])
}

fn gyro(a: GyroArgs) -> Result<(), Failure> {
    if let Some(format) = &a.format {
        return gyro_axis(&a, format);
    }
    let sensor = sensor_to_update(a.sensor.as_deref())?;
    let r = calibrate_gyro_turn(&a.file, a.angle, a.rate, sensor)?;
    let (cal, nominal) = (&r.turn, r.nominal);
    let su = r.unit.sensitivity_unit();
    println!(
        "gyroscope: sensitivity {:.5} {su}  (offset {:.3} {}, turn of {}° integrated over {:.3}–{:.3} s)",
        cal.sensitivity_per_dps,
        cal.offset,
        r.unit,
        a.angle,
        cal.window_s.map_or(0.0, |w| w[0]),
        cal.window_s.map_or(0.0, |w| w[1]),
    );
    println!(
        "  angle at the nominal {nominal} {su}: {:.2}°",
        cal.angle_at(nominal)
    );
    if let Some(old) = r.previous {
        println!(
            "  angle at the previous {old} {su}: {:.2}°",
            cal.angle_at(old)
        );
    }
    if let Some(after) = cal.offset_after {
        println!(
            "  offset after the turn: {after:.3} {} ({:+.3} deg/s from before)",
            r.unit,
            (after - cal.offset) / cal.sensitivity_per_dps
        );
    }
    save(a.sensor.as_deref(), &r.sensor, &[&a.file])
}

fn temperature(a: TemperatureArgs) -> Result<(), Failure> {
    let sensor = sensor_to_update(a.sensor.as_deref())?;
    let r = calibrate_temperature(&a.file, sensor)?;
    let (fit, unit, sensitivity) = (&r.fit, r.unit, r.sensitivity);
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
        "  β0 = {:.4} {unit}   (offset at {:.2} °C: {:.4} {unit})",
        fit.beta0,
        r.t_mean_c,
        fit.offset_at(r.t_mean_c)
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
    save(a.sensor.as_deref(), &r.sensor, &[&a.file])
}

/// One gyroscope axis of a six-axis session: the known angle over a named turn, the offset from
/// the still sections. The sensitivity is dimensionless (recorded/true rate).
fn gyro_axis(a: &GyroArgs, format: &str) -> Result<(), Failure> {
    if a.sensor.is_some() {
        return Err(Failure::Usage(
            "--sensor writes the paper's one-axis trial sensor file, which has no place for one \
             axis of a six-axis IMU; `gaitcal calibrate ferraris` calibrates the whole IMU from \
             the session and writes a six-axis calibration"
                .into(),
        ));
    }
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
    let format: Format = format.parse()?;
    let r = calibrate_session_turn(&a.file, format, a.rate, axis, path, turn, a.angle)?;
    let cal = &r.turn;
    println!(
        "gyro_{}: sensitivity {:.4} × nominal (recorded/true rate); offset {:.3} deg/s from {} still sections",
        ["x", "y", "z"][axis],
        cal.sensitivity_per_dps,
        cal.offset,
        r.still_sections
    );
    println!(
        "  the turn '{turn}' integrates to {:.1}° at the nominal sensitivity and {:.1}° at the calibrated one (known: {}°)",
        cal.angle_at(1.0),
        cal.angle_at(cal.sensitivity_per_dps),
        a.angle
    );
    Ok(())
}
