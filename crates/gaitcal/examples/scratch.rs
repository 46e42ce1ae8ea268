use gaitcal::calibrate::{FitOptions, Target, fit};
use gaitcal::sensor::*;
use gaitcal::simulate::*;
fn exact_file(s: &SimSensor) -> SensorFile {
    let mut f = lab_sensor_file(s, 0.68, 1).unwrap();
    let acc = f.accel.as_mut().unwrap();
    acc.x = Some(AxisCalibration {
        unit: Unit::MilliVolt,
        offset: s.accel_offset_mv[0],
        sensitivity_per_g: s.accel_sensitivity_mv_per_g[0],
    });
    acc.z = Some(AxisCalibration {
        unit: Unit::MilliVolt,
        offset: s.accel_offset_mv[1],
        sensitivity_per_g: s.accel_sensitivity_mv_per_g[1],
    });
    f.gyro.as_mut().unwrap().temp_coeff_per_c = Some(s.gyro_temp_coeff_mv_per_c);
    f
}
fn main() {
    let s_true = 0.60;
    let variants: Vec<(&str, SimSensor, bool)> = vec![
        ("ideal", SimSensor::ideal(s_true), true),
        (
            "noise only",
            SimSensor {
                misalignment_deg: [0.0, 0.0],
                adc: Adc {
                    bits: 31,
                    lo: -1e5,
                    hi: 1e5,
                },
                gyro_sensitivity_mv_per_dps: s_true,
                ..Default::default()
            },
            true,
        ),
        (
            "adc only",
            SimSensor {
                gyro_noise_mv: 0.0,
                accel_noise_mv: 0.0,
                misalignment_deg: [0.0, 0.0],
                gyro_sensitivity_mv_per_dps: s_true,
                ..Default::default()
            },
            true,
        ),
        (
            "misalign only",
            SimSensor {
                gyro_noise_mv: 0.0,
                accel_noise_mv: 0.0,
                adc: Adc {
                    bits: 31,
                    lo: -1e5,
                    hi: 1e5,
                },
                gyro_sensitivity_mv_per_dps: s_true,
                ..Default::default()
            },
            true,
        ),
        (
            "full exact file",
            SimSensor {
                gyro_sensitivity_mv_per_dps: s_true,
                ..Default::default()
            },
            true,
        ),
        (
            "full lab file",
            SimSensor {
                gyro_sensitivity_mv_per_dps: s_true,
                ..Default::default()
            },
            false,
        ),
    ];
    for (name, sensor, exact) in variants {
        let sims = simulate_stepups(&StepUpConfig::default(), &sensor, 6, 11).unwrap();
        let trials: Vec<_> = sims.iter().map(|s| s.trial.clone()).collect();
        let file = if exact {
            exact_file(&sensor)
        } else {
            lab_sensor_file(&sensor, 0.68, 1011).unwrap()
        };
        for (tn, target) in [
            (
                "2d",
                Target {
                    height_m: Some(0.202),
                    distance_m: Some(0.30),
                    ..Default::default()
                },
            ),
            (
                "dist",
                Target {
                    distance_m: Some(0.30),
                    ..Default::default()
                },
            ),
            (
                "zv",
                Target {
                    zero_velocity: true,
                    ..Default::default()
                },
            ),
        ] {
            let opts = FitOptions {
                target,
                rates_hz: vec![1000.0],
                ..Default::default()
            };
            let r = fit(&trials, &file, &opts).unwrap();
            let rf = &r.rates[0];
            let errs: Vec<String> = rf
                .trials
                .iter()
                .map(|t| format!("{:+.2}", (t.sensitivity / s_true - 1.0) * 100.0))
                .collect();
            println!(
                "{name:16} {tn:5} S err {:+.3}%  per-trial {:?}  err dz {:?} dx {:?}",
                (rf.sensitivity.unwrap() / s_true - 1.0) * 100.0,
                errs,
                rf.error_mean_m,
                rf.error_dx_mean_m
            );
        }
    }
}
