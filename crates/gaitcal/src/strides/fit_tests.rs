//! The recording fit's own tests: the bracket's scan, an unreachable total.
use super::*;
use crate::simulate::{WalkConfig, simulate_walk};
use crate::strides::{GaitOptions, StanceConfig};

#[test]
fn the_scan_finds_every_minimum_and_searches_the_lowest() {
    // Two basins: (s − 0.9)² (s − 1.1)² with a tilt, the lower at 1.1.
    let errors = |s: f64| vec![(s - 0.9) * (s - 1.1) * 10.0, 0.01 * (1.1 - s)];
    let scan = scan_bracket((0.8, 1.2), &errors);
    assert_eq!(scan.minima.len(), 2, "{:?}", scan.minima);
    assert!(scan.basin.0 < 1.1 && 1.1 < scan.basin.1, "{:?}", scan.basin);
    assert!(scan.reachable && scan.interior);
    // A target every S misses on one side.
    let scan = scan_bracket((0.8, 1.2), &|s: f64| vec![1.0 + 0.1 * s]);
    assert!(!scan.reachable);
}

#[test]
fn a_distance_no_s_reaches_is_unreachable_not_converged() {
    let walk = simulate_walk(&WalkConfig::default(), 3).unwrap();
    let options = GaitOptions {
        scaled_axes: ScaledAxes::All,
        stance: StanceConfig {
            gyro_dps: 2.0,
            ..StanceConfig::GYRO
        },
        ..GaitOptions::default()
    };
    let gait = Gait::new(&walk.recording, &options).unwrap();
    let true_path: f64 = walk.strides.iter().filter_map(|t| t.dx_m).sum();
    // Half as far again as walked: no sensitivity within ±20 % gets there.
    let target = whole_recording_target(&gait, Some(1.5 * true_path), None);
    let fit = fit_recording(&gait, &[target], Method::Spatial, (0.8, 1.2)).unwrap();
    assert_eq!(fit.status, FitStatus::Unreachable);
    assert!(!fit.converged && fit.ensure_converged().is_err());
    assert!(
        fit.warnings[0].contains("unreachable"),
        "{:?}",
        fit.warnings
    );
    // The distance walked is reached, and found.
    let target = whole_recording_target(&gait, Some(true_path), None);
    let fit = fit_recording(&gait, &[target], Method::Spatial, (0.8, 1.2)).unwrap();
    assert!(
        fit.converged && (fit.sensitivity - 1.0).abs() < 0.01,
        "{}",
        fit.sensitivity
    );
}
