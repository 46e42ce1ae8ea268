//! End-to-end recovery of a six-axis walk and stair climb on the simulator (known truth,
//! `simulate::simulate_walk`): the in-use fit over the strides' true displacements must find
//! the gyroscope's sensitivity, also when the accelerometer misses part of every landing. The
//! figures are in docs/accuracy.md (`cargo test -p gaitcal --release --test simulator_walk --
//! --nocapture`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use gaitcal::simulate::{WalkConfig, simulate_walk};
use gaitcal::strides::{
    Gait, GaitOptions, Method, ScaledAxes, StanceConfig, fit_recording, whole_recording_target,
};

/// (name, config): a level walk that turns 10° a stride, and a stair climb of two risers.
fn scenarios() -> [(&'static str, WalkConfig); 2] {
    let noisy = WalkConfig {
        gyro_noise_dps: 0.1,
        acc_noise_mps2: 0.02,
        ..WalkConfig::default()
    };
    [
        (
            "level walk",
            WalkConfig {
                turn_deg: 10.0,
                ..noisy
            },
        ),
        (
            "stairs",
            WalkConfig {
                stride_m: 0.6,
                rise_m: 0.29,
                lift_m: 0.12,
                ..noisy
            },
        ),
    ]
}

/// All three axes scaled; a strict stance detector, because the simulated foot creeps out of
/// its stances by minimum jerk and the rests must be still (docs/method.md, "The velocity error of a
/// stride"; `the_default_detector_lets_the_creeping_start_in` shows what 30 deg/s does).
fn strict(impact_step: bool) -> GaitOptions {
    GaitOptions {
        scaled_axes: ScaledAxes::All,
        impact_step,
        stance: StanceConfig {
            gyro_dps: 2.0,
            ..StanceConfig::GYRO
        },
        ..GaitOptions::default()
    }
}

/// The fitted S with and without the impact step.
fn fit(config: &WalkConfig, seed: u64) -> (f64, f64) {
    let walk = simulate_walk(config, seed).unwrap();
    let s = |impact_step: bool| {
        let gait = Gait::new(&walk.recording, &strict(impact_step)).unwrap();
        assert_eq!(gait.stances().len(), config.strides + 1);
        let r = fit_recording(&gait, &walk.strides, Method::Spatial, (0.7, 1.4)).unwrap();
        // The ramp may be misled to the bracket's end; the impact step must converge.
        assert!(r.converged || !impact_step, "{:?}", r.status);
        r.sensitivity
    };
    (s(true), s(false))
}

#[test]
fn the_sensitivity_is_recovered_through_lost_landings() {
    let mut worst_ramp: f64 = 0.0;
    for (name, base) in scenarios() {
        for lost in [[0.0, 0.0], [0.3, 0.2]] {
            for (k, s_true) in [0.93, 1.0, 1.06].into_iter().enumerate() {
                let config = WalkConfig {
                    sensitivity: s_true,
                    lost_impact_mps: lost,
                    ..base
                };
                let (step, ramp) = fit(&config, 40 + k as u64);
                let (e_step, e_ramp) = (step / s_true - 1.0, ramp / s_true - 1.0);
                eprintln!(
                    "{name}, lost {lost:?} m/s, S {s_true}: impact step {step:.4} ({:+.2} %), ramp {ramp:.4} ({:+.2} %)",
                    e_step * 100.0,
                    e_ramp * 100.0
                );
                assert!(e_step.abs() < 0.005, "{name} {lost:?} {s_true}: {step}");
                if lost[0] > 0.0 {
                    worst_ramp = worst_ramp.max(e_ramp.abs());
                }
            }
        }
    }
    // The ramp is misled by the lost landings somewhere on the grid.
    assert!(worst_ramp > 0.01, "{worst_ramp}");
}

/// The simulator's truth is the strapdown's: a noise-free walk, fitted at its own S, leaves
/// every stride within a millimetre; a bad configuration is an error.
#[test]
fn the_simulated_truth_is_consistent_and_bad_configs_are_errors() {
    for (name, config) in scenarios() {
        let config = WalkConfig {
            gyro_noise_dps: 0.0,
            acc_noise_mps2: 0.0,
            sensitivity: 1.04,
            ..config
        };
        let walk = simulate_walk(&config, 1).unwrap();
        assert_eq!(walk.strides.len(), config.strides);
        let gait = Gait::new(&walk.recording, &strict(true)).unwrap();
        let r = fit_recording(
            &gait,
            &walk.strides,
            Method::Spatial,
            (1.04 - 1e-9, 1.04 + 1e-9),
        )
        .unwrap();
        for t in &r.targets {
            let (ex, ez) = (t.error_dx_m.unwrap(), t.error_dz_m.unwrap());
            assert!(ex.abs() < 1e-3 && ez.abs() < 1e-3, "{name}: {t:?}");
        }
    }
    for bad in [
        WalkConfig {
            strides: 0,
            ..WalkConfig::default()
        },
        WalkConfig {
            rate_hz: -1.0,
            ..WalkConfig::default()
        },
        WalkConfig {
            gyro_noise_dps: -1.0,
            ..WalkConfig::default()
        },
    ] {
        assert!(simulate_walk(&bad, 1).is_err(), "{bad:?}");
    }
}

/// What an accelerometer bias does to the in-use S: 15 mg on one body axis (0.147 m/s²),
/// which the stance's gravity reference absorbs as a tilt but which turns with the foot
/// through the swing. docs/accuracy.md's second table.
#[test]
fn an_accelerometer_bias_moves_the_sensitivity_by_a_few_per_cent_at_most() {
    let mg15 = 0.015 * gaitcal::units::STANDARD_GRAVITY;
    let mut largest: f64 = 0.0;
    for (name, base) in scenarios() {
        for (axis, bias) in [
            ("x", [mg15, 0.0, 0.0]),
            ("y", [0.0, mg15, 0.0]),
            ("z", [0.0, 0.0, mg15]),
        ] {
            for lost in [[0.0, 0.0], [0.3, 0.2]] {
                let config = WalkConfig {
                    acc_bias_mps2: bias,
                    lost_impact_mps: lost,
                    ..base
                };
                let (step, _) = fit(&config, 7);
                eprintln!(
                    "{name}, bias 15 mg on {axis}, lost {lost:?} m/s: S {step:.4} ({:+.2} %)",
                    (step - 1.0) * 100.0
                );
                largest = largest.max((step - 1.0).abs());
            }
        }
    }
    // Confounded, as every zero-velocity method is, but bounded.
    assert!(largest > 0.005 && largest < 0.05, "{largest}");
}

/// A staircase's total rise as the only target, through lost landings: the whole recording's
/// window starts and ends in the standing stances, whose anchors sit 0.1 s inside them so that
/// the first and last strides have rests as well (with the anchors at the stances' edges those
/// two strides kept the ramp and the fit came out 11 % low).
#[test]
fn the_total_rise_of_a_climb_gives_the_sensitivity_through_lost_landings() {
    let (_, stairs) = scenarios()[1];
    for s_true in [0.93, 1.06] {
        let config = WalkConfig {
            sensitivity: s_true,
            lost_impact_mps: [0.3, 0.2],
            ..stairs
        };
        let walk = simulate_walk(&config, 7).unwrap();
        let gait = Gait::new(&walk.recording, &strict(true)).unwrap();
        let rise = config.rise_m * config.strides as f64;
        let target = whole_recording_target(&gait, None, Some(rise));
        let r = fit_recording(&gait, &[target], Method::Spatial, (0.7, 1.4)).unwrap();
        eprintln!(
            "stairs, total rise {rise:.2} m, lost landings, S {s_true}: {:.4} ({:+.2} %)",
            r.sensitivity,
            (r.sensitivity / s_true - 1.0) * 100.0
        );
        assert!(
            r.converged && (r.sensitivity / s_true - 1.0).abs() < 0.005,
            "{r:?}"
        );
    }
}

/// The default detector (SHOE, resting where the gyroscope norm stays under 30 deg/s over its
/// 0.025 s window) counts the slow start and end of each minimum-jerk swing as rest: the impact
/// step then takes real motion for error, and S comes out up to 2 % off (the gyro detector's
/// 0.05 s window: up to 1 %).
#[test]
fn the_default_detector_lets_the_creeping_start_in() {
    let mut worst: f64 = 0.0;
    for (name, base) in scenarios() {
        for lost in [[0.0, 0.0], [0.3, 0.2]] {
            let config = WalkConfig {
                sensitivity: 1.05,
                lost_impact_mps: lost,
                ..base
            };
            let walk = simulate_walk(&config, 3).unwrap();
            let options = GaitOptions {
                scaled_axes: ScaledAxes::All,
                ..GaitOptions::default()
            };
            let gait = Gait::new(&walk.recording, &options).unwrap();
            let r = fit_recording(&gait, &walk.strides, Method::Spatial, (0.7, 1.4)).unwrap();
            let e = r.sensitivity / 1.05 - 1.0;
            eprintln!(
                "{name}, lost {lost:?} m/s, default detector: S {:.4} ({:+.2} %)",
                r.sensitivity,
                e * 100.0
            );
            worst = worst.max(e.abs());
        }
    }
    assert!(worst > 0.002 && worst < 0.025, "{worst}");
}

/// The ZUPT-aided smoother (`ekf`) on the simulator: without lost landings it finds S within
/// 0.5 % on the walk and the climb, and the strides at the true S are within 1.5 cm of the
/// truth. With lost landings it is misled (docs/accuracy.md: its noise model spreads a landing
/// the accelerometer missed over the stride's high-acceleration samples, where the impact step
/// puts it at the landing), which this test prints and bounds loosely.
#[test]
fn the_zupt_smoother_recovers_the_sensitivity_and_the_strides() {
    for (name, base) in scenarios() {
        for s_true in [0.93, 1.06] {
            for lost in [[0.0, 0.0], [0.3, 0.2]] {
                let config = WalkConfig {
                    sensitivity: s_true,
                    lost_impact_mps: lost,
                    ..base
                };
                let walk = simulate_walk(&config, 5).unwrap();
                let gait = Gait::new(&walk.recording, &strict(true)).unwrap();
                let fit =
                    fit_recording(&gait, &walk.strides, Method::Smoothed, (0.8, 1.2)).unwrap();
                let err = fit.sensitivity / s_true - 1.0;
                eprintln!(
                    "ekf, {name}, S {s_true}, lost landings {lost:?}: fitted {:.4} ({:+.2} %)",
                    fit.sensitivity,
                    err * 100.0
                );
                if lost[0] > 0.0 {
                    assert!(err.abs() < 0.2, "{name} {s_true}: {}", fit.sensitivity);
                    continue;
                }
                assert!(
                    fit.converged && err.abs() < 0.005,
                    "{name} {s_true}: {}",
                    fit.sensitivity
                );
                let at_truth = gaitcal::strides::evaluate_targets(
                    &gait,
                    &walk.strides,
                    Method::Smoothed,
                    s_true,
                )
                .unwrap();
                for t in &at_truth {
                    for e in [t.error_dx_m, t.error_dz_m].into_iter().flatten() {
                        assert!(e.abs() < 0.015, "{name} {s_true}: {e}");
                    }
                }
            }
        }
    }
}
