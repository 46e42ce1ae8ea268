//! `gaitcal simulate`: trials with known truth, in the project's CSV schema.

use std::path::{Path, PathBuf};

use clap::Args;
use gaitcal::simulate::{
    SimSensor, StairsConfig, StepUpConfig, lab_sensor_file, simulate_stairs, simulate_static_pose,
    simulate_stepups, simulate_temperature_log, simulate_turn,
};
use serde_json::json;

use crate::Failure;
use crate::util::write;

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

fn file(dir: &Path, name: &str) -> PathBuf {
    dir.join(name)
}

pub fn run(a: SimulateArgs) -> Result<(), Failure> {
    std::fs::create_dir_all(&a.out).map_err(|source| gaitcal::Error::Io {
        path: a.out.clone(),
        source,
    })?;
    if !(a.sensitivity.is_finite() && a.sensitivity > 0.0) {
        return Err(Failure::Usage(format!(
            "--sensitivity must be > 0, got {}",
            a.sensitivity
        )));
    }
    let sensor = SimSensor {
        gyro_sensitivity_mv_per_dps: a.sensitivity,
        ..SimSensor::default()
    };
    let lab_file = lab_sensor_file(&sensor, a.lab_sensitivity, a.seed.wrapping_add(1_000_000))?;
    let mut written = Vec::new();
    let truth = if a.lab {
        let pose_rate = 100.0;
        for axis in ['x', 'z'] {
            for up in [true, false] {
                let trial = simulate_static_pose(
                    &sensor,
                    axis,
                    up,
                    2.0,
                    pose_rate,
                    a.seed.wrapping_add(written.len() as u64),
                )?;
                let name = format!("accel_{axis}_{}.csv", if up { "up" } else { "down" });
                trial.write_csv(&file(&a.out, &name))?;
                written.push(name);
            }
        }
        let turn = simulate_turn(&sensor, 90.0, 200.0, a.seed.wrapping_add(10))?;
        turn.trial.write_csv(&file(&a.out, "gyro_turn_90.csv"))?;
        written.push("gyro_turn_90.csv".into());
        let log_rate = 0.05;
        let log =
            simulate_temperature_log(&sensor, 13.0, log_rate, 22.0, 24.0, a.seed.wrapping_add(11))?;
        write(&file(&a.out, "temperature.csv"), &log.to_csv(log_rate))?;
        written.push("temperature.csv".into());
        json!({
            "schema": "gaitcal.truth.v1",
            "kind": "lab",
            "seed": a.seed,
            "sensor": sensor,
            "turn_angle_deg": 90.0,
            "files": written,
        })
    } else if let Some(steps) = a.stairs {
        let config = StairsConfig {
            rate_hz: a.rate,
            steps,
            rise_m: a.rise,
            run_m: a.run,
            ..StairsConfig::default()
        };
        let sim = simulate_stairs(&config, &sensor, a.seed)?;
        sim.trial.write_csv(&file(&a.out, "stairs.csv"))?;
        written.push("stairs.csv".to_string());
        json!({
            "schema": "gaitcal.truth.v1",
            "kind": "stairs",
            "seed": a.seed,
            "sensor": sensor,
            "steps": steps, "rise_m": a.rise, "run_m": a.run,
            "trials": [{"file": "stairs.csv", "truth": sim.truth}],
        })
    } else {
        if a.trials == 0 {
            return Err(Failure::Usage("--trials must be at least 1".into()));
        }
        let config = StepUpConfig {
            rate_hz: a.rate,
            height_m: a.height,
            distance_m: a.distance,
            ..StepUpConfig::default()
        };
        let sims = simulate_stepups(&config, &sensor, a.trials, a.seed)?;
        let mut trials = Vec::new();
        for (i, sim) in sims.iter().enumerate() {
            let name = format!("trial_{:02}.csv", i + 1);
            sim.trial.write_csv(&file(&a.out, &name))?;
            trials.push(
                json!({"file": name, "seed": a.seed.wrapping_add(i as u64), "truth": sim.truth}),
            );
            written.push(name);
        }
        json!({
            "schema": "gaitcal.truth.v1",
            "kind": "stepup",
            "seed": a.seed,
            "sensor": sensor,
            "height_m": a.height, "distance_m": a.distance,
            "trials": trials,
        })
    };
    write(&file(&a.out, "sensor.json"), &(lab_file.to_json() + "\n"))?;
    write(
        &file(&a.out, "truth.json"),
        &(serde_json::to_string_pretty(&truth).unwrap_or_default() + "\n"),
    )?;
    println!(
        "wrote {} files, sensor.json and truth.json to {} (true S = {} mV/(deg/s))",
        written.len(),
        a.out.display(),
        a.sensitivity
    );
    Ok(())
}
