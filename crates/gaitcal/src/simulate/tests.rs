//! Tests of the step-up and stair simulator.
use super::trials::*;
use super::*;

#[test]
fn shapes_are_smooth_at_their_ends() {
    for f in [minimum_jerk as fn(f64) -> Shape, bump] {
        let (a, b) = (f(1e-9), f(1.0 - 1e-9));
        assert!(a.1.abs() < 1e-6 && a.2.abs() < 1e-6 && b.1.abs() < 1e-6 && b.2.abs() < 1e-6);
    }
    // Derivatives agree with finite differences.
    for f in [minimum_jerk as fn(f64) -> Shape, bump] {
        for u in [0.2, 0.5, 0.77] {
            let h = 1e-6;
            let d1 = (f(u + h).0 - f(u - h).0) / (2.0 * h);
            let d2 = (f(u + h).1 - f(u - h).1) / (2.0 * h);
            assert!((d1 - f(u).1).abs() < 1e-6 && (d2 - f(u).2).abs() < 1e-5);
        }
    }
    assert!((bump(0.5).0 - 1.0).abs() < 1e-15);
}

#[test]
fn a_seed_always_gives_the_same_trial() {
    let c = StepUpConfig::default();
    let s = SimSensor::default();
    let a = simulate_stepup(&c, &s, 7).unwrap();
    let b = simulate_stepup(&c, &s, 7).unwrap();
    assert_eq!(a.trial, b.trial);
    assert_ne!(a.trial, simulate_stepup(&c, &s, 8).unwrap().trial);
    assert!((a.truth.dz_m - 0.202).abs() < 1e-12 && (a.truth.dx_m - 0.30).abs() < 1e-12);
    assert!((10.0..=55.0).contains(&a.truth.tilt_deg));
}

#[test]
fn stairs_land_on_every_second_tread() {
    let s = simulate_stairs(&StairsConfig::default(), &SimSensor::default(), 1).unwrap();
    assert_eq!(s.truth.movements.len(), 3);
    assert!((s.truth.dz_m - 0.80).abs() < 1e-12 && (s.truth.dx_m - 1.50).abs() < 1e-12);
}

#[test]
fn simulated_acceleration_is_the_second_derivative_of_position() {
    let c = StepUpConfig::default();
    let sim = simulate_stepup(&c, &SimSensor::ideal(0.68), 3).unwrap();
    let m = sim.truth.movements.clone();
    for t in [m[0].start_s + 0.3, m[0].start_s + 0.6] {
        let h = 1e-4;
        let (a, b, c0) = (
            foot_state(&m, [0.0; 2], t + h),
            foot_state(&m, [0.0; 2], t - h),
            foot_state(&m, [0.0; 2], t),
        );
        for k in 0..2 {
            let fd = (a.pos[k] - 2.0 * c0.pos[k] + b.pos[k]) / (h * h);
            assert!((fd - c0.acc[k]).abs() < 1e-3, "{fd} vs {}", c0.acc[k]);
        }
        assert!(((a.pitch - b.pitch) / (2.0 * h) - c0.rate).abs() < 1e-6);
    }
}

#[test]
fn bad_configurations_are_errors() {
    let s = SimSensor::default();
    let bad = StepUpConfig {
        height_m: f64::NAN,
        ..StepUpConfig::default()
    };
    assert!(simulate_stepup(&bad, &s, 1).is_err());
    let bad = StepUpConfig {
        rate_hz: 0.0,
        ..StepUpConfig::default()
    };
    assert!(simulate_stepup(&bad, &s, 1).is_err());
    let bad = StairsConfig {
        steps: 0,
        ..StairsConfig::default()
    };
    assert!(simulate_stairs(&bad, &s, 1).is_err());
    assert!(simulate_static_pose(&s, 'y', true, 1.0, 100.0, 1).is_err());
    assert!(simulate_temperature_log(&s, 1.0, 0.05, 24.0, 22.0, 1).is_err());
    assert!(lab_sensor_file(&s, -1.0, 1).is_err());
}
