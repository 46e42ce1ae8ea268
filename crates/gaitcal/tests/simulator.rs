//! End-to-end recovery on the simulator (known truth): six step-ups with sensitivities that
//! are not the paper's 0.68, fitted at 1000/500/200/100 Hz. The figures are in docs/accuracy.md.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use gaitcal::fit::{FitOptions, FitReport, Target, fit};
use gaitcal::simulate::{
    SimSensor, StairsConfig, StepUpConfig, lab_sensor_file, simulate_stairs, simulate_stepups,
};
use gaitcal::stairs::{StairGeometry, reconstruct_stairs};
use gaitcal::strapdown::Drift;
use gaitcal::trial::{PrepareOptions, PreparedTrial};
use gaitcal::units::STANDARD_GRAVITY;

const RATES: [f64; 4] = [1000.0, 500.0, 200.0, 100.0];
/// (true sensitivity mV/(deg/s), seed): the cases of docs/accuracy.md.
const CASES: [(f64, u64); 2] = [(0.60, 11), (0.74, 23)];

fn run(s_true: f64, seed: u64, target: Target) -> FitReport {
    let sensor = SimSensor {
        gyro_sensitivity_mv_per_dps: s_true,
        ..SimSensor::default()
    };
    let trials: Vec<_> = simulate_stepups(&StepUpConfig::default(), &sensor, 6, seed)
        .unwrap()
        .into_iter()
        .map(|s| s.trial)
        .collect();
    // The lab's file still says 0.68: the in-use fit must find the drift.
    let file = lab_sensor_file(&sensor, 0.68, seed + 1000).unwrap();
    let options = FitOptions {
        target: Some(target),
        rates_hz: RATES.to_vec(),
        ..FitOptions::default()
    };
    fit(&trials, &file, &options).unwrap()
}

#[test]
fn height_ci95_covers_the_true_sensitivity_at_every_rate() {
    for (s_true, seed) in CASES {
        let r = run(s_true, seed, Target::Height(0.202));
        assert_eq!(r.rates.len(), 4);
        for rate in &r.rates {
            let [lo, hi] = rate.sensitivity_ci95.unwrap();
            assert!(
                lo <= s_true && s_true <= hi,
                "{} Hz: CI [{lo}, {hi}] misses {s_true}",
                rate.rate_hz
            );
            // The paper's Table 2 shape: error mean ± SD at the mean S, well under 2 cm.
            assert!(rate.error_mean_m.unwrap().abs() < 0.02);
            // The height carries little information (DESIGN §7): the warning must say so.
            assert!(rate.trials.iter().any(|t| {
                t.warnings
                    .iter()
                    .any(|w| w.contains("too little information"))
            }));
        }
    }
}

#[test]
fn height_plus_distance_recovers_the_sensitivity_within_1_percent() {
    for (s_true, seed) in CASES {
        let r = run(s_true, seed, Target::HeightDistance(0.202, 0.30));
        for rate in &r.rates {
            let s = rate.sensitivity.unwrap();
            assert!(
                (s / s_true - 1.0).abs() < 0.01,
                "{} Hz: {s} vs {s_true}",
                rate.rate_hz
            );
            assert_eq!(rate.n_converged, 6);
            assert!(rate.trials.iter().all(|t| {
                !t.warnings
                    .iter()
                    .any(|w| w.contains("too little information"))
            }));
        }
    }
}

#[test]
fn zero_velocity_recovers_the_sensitivity_within_2_percent() {
    for (s_true, seed) in CASES {
        let r = run(s_true, seed, Target::ZeroVelocity);
        for rate in &r.rates {
            let s = rate.sensitivity.unwrap();
            assert!(
                (s / s_true - 1.0).abs() < 0.02,
                "{} Hz: {s} vs {s_true}",
                rate.rate_hz
            );
        }
    }
}

#[test]
fn distance_alone_is_well_conditioned() {
    let (s_true, seed) = CASES[1];
    let r = run(s_true, seed, Target::Distance(0.30));
    let rate = &r.rates[0];
    assert!((rate.sensitivity.unwrap() / s_true - 1.0).abs() < 0.01);
    // A 1 % change of S moves the distance by millimetres: the slope says so.
    for t in &rate.trials {
        assert!(
            t.slope_m_per_unit.unwrap().abs() * 0.01 * t.sensitivity > 0.001,
            "{t:?}"
        );
    }
}

#[test]
fn the_papers_early_stop_ends_all_searches_together_under_the_tolerance() {
    let sensor = SimSensor {
        gyro_sensitivity_mv_per_dps: 0.74,
        ..SimSensor::default()
    };
    let trials: Vec<_> = simulate_stepups(&StepUpConfig::default(), &sensor, 6, 5)
        .unwrap()
        .into_iter()
        .map(|s| s.trial)
        .collect();
    let file = lab_sensor_file(&sensor, 0.68, 5).unwrap();
    let target = Target::Height(0.202);
    let full = fit(
        &trials,
        &file,
        &FitOptions {
            target: Some(target),
            ..Default::default()
        },
    )
    .unwrap();
    let early = fit(
        &trials,
        &file,
        &FitOptions {
            target: Some(target),
            stop_at_error_m: Some(0.02),
            ..Default::default()
        },
    )
    .unwrap();
    let (f, e) = (&full.rates[0], &early.rates[0]);
    assert!(e.stopped_early && !f.stopped_early);
    assert!(
        e.trials
            .iter()
            .all(|t| t.status == gaitcal::optimize::Status::StoppedEarly)
    );
    let evals = |r: &gaitcal::fit::RateFit| r.trials.iter().map(|t| t.evaluations).sum::<usize>();
    assert!(evals(e) < evals(f), "{} vs {}", evals(e), evals(f));
    let mean_abs = e.trials.iter().map(|t| t.residual).sum::<f64>() / 6.0;
    assert!(mean_abs < 0.02, "{mean_abs}");
}

#[test]
fn a_bracket_without_the_optimum_is_reported_not_converged() {
    let sensor = SimSensor {
        gyro_sensitivity_mv_per_dps: 0.74,
        ..SimSensor::default()
    };
    let trials: Vec<_> = simulate_stepups(&StepUpConfig::default(), &sensor, 3, 5)
        .unwrap()
        .into_iter()
        .map(|s| s.trial)
        .collect();
    let file = lab_sensor_file(&sensor, 0.68, 5).unwrap();
    let options = FitOptions {
        target: Some(Target::HeightDistance(0.202, 0.30)),
        bracket: Some((0.40, 0.55)),
        ..Default::default()
    };
    let r = fit(&trials, &file, &options).unwrap();
    let rate = &r.rates[0];
    assert_eq!(rate.n_converged, 0);
    assert!(rate.sensitivity.is_none());
    assert!(
        rate.trials
            .iter()
            .all(|t| t.status == gaitcal::optimize::Status::OnBoundary && !t.converged)
    );
    let e = r.ensure_converged().unwrap_err();
    assert!(
        e.is_fit_failure() && e.to_string().contains("outside the bracket"),
        "{e}"
    );
}

#[test]
fn the_five_step_stair_is_reconstructed_within_5_percent() {
    let sensor = SimSensor::default();
    let sim = simulate_stairs(&StairsConfig::default(), &sensor, 3).unwrap();
    let file = lab_sensor_file(&sensor, 0.68, 3).unwrap();
    let p = PreparedTrial::new(&sim.trial, &file, None, &PrepareOptions::default()).unwrap();
    let geometry = StairGeometry::Steps {
        steps: 5,
        rise_m: 0.16,
        run_m: 0.30,
    };
    let r = reconstruct_stairs(&p, 0.68, Drift::Linear, STANDARD_GRAVITY, Some(&geometry)).unwrap();
    assert_eq!(r.strides.len(), 3, "{:?}", r.strides);
    assert!(r.error.unwrap().vertical_pct.abs() < 5.0, "{r:?}");
    assert!((r.horizontal_m - 1.5).abs() < 0.075, "{}", r.horizontal_m);
    assert!(r.error.unwrap().inclination_pct.unwrap().abs() < 5.0);
    for (s, m) in r.strides.iter().zip(&sim.truth.movements) {
        assert!(
            (s.dz_m - m.delta_m[1]).abs() < 0.02 && (s.dx_m - m.delta_m[0]).abs() < 0.03,
            "{s:?} vs {m:?}"
        );
    }
}

/// The fused strapdown pass the search uses gives the sensitivities of the reference pass, and
/// the parallel fit, the serial one and the one that prepares trials again (no memory budget)
/// all give the same report.
#[test]
fn fused_pass_threads_and_memory_budget_do_not_change_the_results() {
    use gaitcal::strapdown::Kernel;
    let (s_true, seed) = CASES[0];
    let sensor = SimSensor {
        gyro_sensitivity_mv_per_dps: s_true,
        ..SimSensor::default()
    };
    let trials: Vec<_> = simulate_stepups(&StepUpConfig::default(), &sensor, 6, seed)
        .unwrap()
        .into_iter()
        .map(|s| s.trial)
        .collect();
    let file = lab_sensor_file(&sensor, 0.68, seed + 1000).unwrap();
    for target in [
        Target::Height(0.202),
        Target::HeightDistance(0.202, 0.30),
        Target::ZeroVelocity,
    ] {
        let base = FitOptions {
            target: Some(target),
            rates_hz: RATES.to_vec(),
            ..FitOptions::default()
        };
        let fused = fit(&trials, &file, &base).unwrap();
        let reference = fit(
            &trials,
            &file,
            &FitOptions {
                kernel: Kernel::Reference,
                ..base.clone()
            },
        )
        .unwrap();
        for (a, b) in fused.rates.iter().zip(&reference.rates) {
            for (ta, tb) in a.trials.iter().zip(&b.trials) {
                assert_eq!(ta.status, tb.status);
                assert!(
                    (ta.sensitivity / tb.sensitivity - 1.0).abs() < 1e-9,
                    "{target:?}: {} vs {}",
                    ta.sensitivity,
                    tb.sensitivity
                );
            }
        }
        let serial = fit(
            &trials,
            &file,
            &FitOptions {
                jobs: Some(1),
                ..base.clone()
            },
        )
        .unwrap();
        let reread = fit(
            &trials,
            &file,
            &FitOptions {
                memory_budget_bytes: 0,
                jobs: Some(2),
                ..base.clone()
            },
        )
        .unwrap();
        assert_eq!(fused, serial);
        assert_eq!(fused, reread);
    }
}
