//! Prints the simulator-recovery table of the crate docs (`ACCURACY.md`):
//! `cargo run --release -p gaitcal --example accuracy`.

use gaitcal::calibrate::{FitOptions, Target, fit};
use gaitcal::simulate::{SimSensor, StepUpConfig, lab_sensor_file, simulate_stepups};

fn main() -> gaitcal::Result<()> {
    let rates = vec![1000.0, 500.0, 200.0, 100.0];
    let objectives = [
        (
            "height",
            Target {
                height_m: Some(0.202),
                ..Default::default()
            },
        ),
        (
            "height + distance",
            Target {
                height_m: Some(0.202),
                distance_m: Some(0.30),
                ..Default::default()
            },
        ),
        (
            "zero-velocity",
            Target {
                zero_velocity: true,
                ..Default::default()
            },
        ),
    ];
    println!(
        "| objective | true S | seed | rate (Hz) | mean S | SD | CI95 | S error | CI covers | error (cm) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (s_true, seed) in [(0.60, 11u64), (0.74, 23), (0.68, 42)] {
        let sensor = SimSensor {
            gyro_sensitivity_mv_per_dps: s_true,
            ..SimSensor::default()
        };
        let sims = simulate_stepups(&StepUpConfig::default(), &sensor, 6, seed)?;
        let trials: Vec<_> = sims.into_iter().map(|s| s.trial).collect();
        let file = lab_sensor_file(&sensor, 0.68, seed + 1000)?;
        for (name, target) in objectives {
            let options = FitOptions {
                target,
                rates_hz: rates.clone(),
                ..FitOptions::default()
            };
            let report = fit(&trials, &file, &options)?;
            for r in &report.rates {
                let s = r.sensitivity.unwrap_or(f64::NAN);
                let (lo, hi) = r
                    .sensitivity_ci95
                    .map_or((f64::NAN, f64::NAN), |c| (c[0], c[1]));
                println!(
                    "| {name} | {s_true:.2} | {seed} | {} | {s:.4} | {:.4} | [{lo:.4}, {hi:.4}] | {:+.2} % | {} | {} |",
                    r.rate_hz,
                    r.sensitivity_sd.unwrap_or(f64::NAN),
                    (s / s_true - 1.0) * 100.0,
                    if lo <= s_true && s_true <= hi {
                        "yes"
                    } else {
                        "no"
                    },
                    r.error_mean_m.map_or("-".to_string(), |e| format!(
                        "{:.2} ± {:.2}",
                        e * 100.0,
                        r.error_sd_m.unwrap_or(f64::NAN) * 100.0
                    )),
                );
                if std::env::var_os("VERBOSE").is_some() {
                    for t in &r.trials {
                        eprintln!(
                            "   {} S={:.4} {} slope={:?} res={:.4} w={:?}",
                            t.path,
                            t.sensitivity,
                            t.status,
                            t.slope_m_per_unit,
                            t.residual,
                            t.warnings
                        );
                    }
                }
            }
        }
    }
    Ok(())
}
