//! A whole simulated session as files: the recordings, the sensor file its lab calibration
//! would give, and the truth (`gaitcal.truth.v1`). `gaitcal simulate` writes it; the shipped
//! fixtures are such sessions (`fixtures/generate.sh`).

use serde_json::json;

use crate::error::{Error, Result};
use crate::schema;

use super::{
    SimSensor, StairsConfig, StepUpConfig, lab_sensor_file, simulate_stairs, simulate_static_pose,
    simulate_stepup, simulate_temperature_log, simulate_turn,
};

/// What a session holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SessionKind {
    /// `trials` step-ups.
    StepUps {
        /// How many.
        trials: usize,
        /// Their geometry and rate.
        config: StepUpConfig,
    },
    /// One stair climb.
    Stairs(StairsConfig),
    /// The lab calibration recordings: ±1 g poses of the x and z accelerometer axes (2 s at
    /// 100 Hz each), a +90° turn at 200 Hz, 13 h of the gyroscope at rest against temperature
    /// (0.05 Hz, 22–24 °C).
    Lab,
}

/// The most step-ups one simulated session holds. Each is handed to the writer as it is made
/// (some 0.2 MB of CSV at 1 kHz), so memory holds one; a thousand are 200 MB of files, and a
/// typo of 1e8 trials (20 TB) is refused at once.
pub const MAX_SESSION_TRIALS: usize = 1000;

/// Simulates a session of `kind` with the sensor `sensor`, seeded by `seed` (the recordings
/// take consecutive seeds from it); the sensor file says the gyroscope reads
/// `lab_sensitivity`. Each file is handed to `write` (its name, its contents) as soon as it is
/// made, the recordings first, then `sensor.json` and `truth.json`; returns how many are
/// recordings.
pub fn simulate_session(
    kind: SessionKind,
    sensor: &SimSensor,
    lab_sensitivity: f64,
    seed: u64,
    mut write: impl FnMut(&str, String) -> Result<()>,
) -> Result<usize> {
    let lab_file = lab_sensor_file(sensor, lab_sensitivity, seed.wrapping_add(1_000_000))?;
    // The recordings' names, in the order written.
    let mut names: Vec<String> = Vec::new();
    let mut put = |names: &mut Vec<String>, name: String, contents: String| -> Result<()> {
        write(&name, contents)?;
        names.push(name);
        Ok(())
    };
    let truth = match kind {
        SessionKind::Lab => {
            for axis in ['x', 'z'] {
                for up in [true, false] {
                    let seed = seed.wrapping_add(names.len() as u64);
                    let trial = simulate_static_pose(sensor, axis, up, 2.0, 100.0, seed)?;
                    let name = format!("accel_{axis}_{}.csv", if up { "up" } else { "down" });
                    put(&mut names, name, trial.to_csv())?;
                }
            }
            let turn = simulate_turn(sensor, 90.0, 200.0, seed.wrapping_add(10))?;
            put(&mut names, "gyro_turn_90.csv".into(), turn.trial.to_csv())?;
            let log_rate = 0.05;
            let log = simulate_temperature_log(
                sensor,
                13.0,
                log_rate,
                22.0,
                24.0,
                seed.wrapping_add(11),
            )?;
            put(&mut names, "temperature.csv".into(), log.to_csv(log_rate))?;
            json!({
                "schema": schema::TRUTH,
                "kind": "lab",
                "seed": seed,
                "sensor": sensor,
                "turn_angle_deg": 90.0,
                "files": names,
            })
        }
        SessionKind::Stairs(config) => {
            let sim = simulate_stairs(&config, sensor, seed)?;
            put(&mut names, "stairs.csv".into(), sim.trial.to_csv())?;
            json!({
                "schema": schema::TRUTH,
                "kind": "stairs",
                "seed": seed,
                "sensor": sensor,
                "steps": config.steps, "rise_m": config.rise_m, "run_m": config.run_m,
                "trials": [{"file": "stairs.csv", "truth": sim.truth}],
            })
        }
        SessionKind::StepUps { trials, config } => {
            if trials == 0 {
                return Err(Error::invalid("a session needs at least one trial"));
            }
            if trials > MAX_SESSION_TRIALS {
                return Err(Error::invalid(format!(
                    "{trials} trials: a session holds at most {MAX_SESSION_TRIALS}; simulate \
                     several sessions with other seeds"
                )));
            }
            let mut truths = Vec::new();
            for i in 0..trials {
                let seed = seed.wrapping_add(i as u64);
                let sim = simulate_stepup(&config, sensor, seed)?;
                let name = format!("trial_{:02}.csv", i + 1);
                truths.push(json!({"file": name, "seed": seed, "truth": sim.truth}));
                put(&mut names, name, sim.trial.to_csv())?;
            }
            json!({
                "schema": schema::TRUTH,
                "kind": "stepup",
                "seed": seed,
                "sensor": sensor,
                "height_m": config.height_m, "distance_m": config.distance_m,
                "trials": truths,
            })
        }
    };
    write("sensor.json", lab_file.to_json() + "\n")?;
    write(
        "truth.json",
        serde_json::to_string_pretty(&truth).unwrap_or_default() + "\n",
    )?;
    Ok(names.len())
}
