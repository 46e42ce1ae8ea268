//! `gaitcal simulate`: trials with known truth, in the project's CSV schema.

use std::path::PathBuf;

use clap::Args;
use gaitcal::simulate::{SessionKind, SimSensor, StairsConfig, StepUpConfig, simulate_session};

use crate::Failure;

/// Write simulated recordings (the paper's analog IMU, 12-bit ADC) with their truth.
///
/// Step-ups by default; --stairs N for a stair climb; --lab for the lab calibration
/// recordings (±1 g poses of each accelerometer axis, a +90° gyroscope turn, a temperature
/// log). Every output also gets sensor.json (what a lab calibration would give, with small
/// errors; its gyroscope sensitivity is --lab-sensitivity) and truth.json.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal simulate --out sim --trials 6 --height 0.202 --sensitivity 0.64 --seed 1\n  \
    gaitcal simulate --out sim-stairs --stairs 5 --rise 0.16 --run 0.30 --seed 3\n  \
    gaitcal simulate --out sim-lab --lab --seed 7")]
pub struct SimulateArgs {
    /// Output folder (created if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Number of step-up trials.
    #[arg(long, default_value_t = 6)]
    trials: usize,
    /// Step height (m).
    #[arg(long, value_name = "M", default_value_t = 0.202)]
    height: f64,
    /// Horizontal displacement of each step-up (m).
    #[arg(long, value_name = "M", default_value_t = 0.30)]
    distance: f64,
    /// The true gyroscope sensitivity (mV/(deg/s)).
    #[arg(long, value_name = "S", default_value_t = 0.68)]
    sensitivity: f64,
    /// The gyroscope sensitivity written to sensor.json (the lab's earlier value).
    #[arg(long, value_name = "S", default_value_t = 0.68)]
    lab_sensitivity: f64,
    /// Sampling rate (Hz).
    #[arg(long, value_name = "HZ", default_value_t = 1000.0)]
    rate: f64,
    /// Seed of the first trial (the others take the next seeds).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Simulate a stair climb of N steps instead of step-ups.
    #[arg(long, value_name = "N")]
    stairs: Option<usize>,
    /// Rise of one stair step (m), with --stairs.
    #[arg(long, value_name = "M", default_value_t = 0.16, requires = "stairs")]
    rise: f64,
    /// Run of one stair step (m), with --stairs.
    #[arg(long, value_name = "M", default_value_t = 0.30, requires = "stairs")]
    run: f64,
    /// Simulate the lab calibration recordings instead.
    #[arg(long, conflicts_with = "stairs")]
    lab: bool,
}

pub fn run(a: SimulateArgs) -> Result<(), Failure> {
    if !(a.sensitivity.is_finite() && a.sensitivity > 0.0) {
        return Err(Failure::Usage(format!(
            "--sensitivity must be > 0, got {}",
            a.sensitivity
        )));
    }
    if a.stairs.is_none() && !a.lab && a.trials == 0 {
        return Err(Failure::Usage("--trials must be at least 1".into()));
    }
    let kind = match (a.lab, a.stairs) {
        (true, _) => SessionKind::Lab,
        (false, Some(steps)) => SessionKind::Stairs(StairsConfig {
            rate_hz: a.rate,
            steps,
            rise_m: a.rise,
            run_m: a.run,
            ..StairsConfig::default()
        }),
        (false, None) => SessionKind::StepUps {
            trials: a.trials,
            config: StepUpConfig {
                rate_hz: a.rate,
                height_m: a.height,
                distance_m: a.distance,
                ..StepUpConfig::default()
            },
        },
    };
    let sensor = SimSensor {
        gyro_sensitivity_mv_per_dps: a.sensitivity,
        ..SimSensor::default()
    };
    std::fs::create_dir_all(&a.out).map_err(|source| gaitcal::Error::Io {
        path: a.out.clone(),
        source,
    })?;
    // Each file is written as it is made: memory holds one trial.
    let recordings = simulate_session(kind, &sensor, a.lab_sensitivity, a.seed, |name, text| {
        gaitcal::write_atomic(&a.out.join(name), text.as_bytes())
    })?;
    println!(
        "wrote {} recordings, sensor.json and truth.json to {} (true S = {} mV/(deg/s))",
        recordings,
        a.out.display(),
        a.sensitivity
    );
    Ok(())
}
