//! Invariants that any correct implementation keeps, checked on random input (proptest).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use gaitcal::filter::{Padding, butter_lowpass, decimate, decimated_len, filtfilt};
use gaitcal::optimize::{BrentqOptions, FminboundOptions, Status, brentq, fminbound};
use gaitcal::sensor::{AxisCalibration, SensorFile};
use gaitcal::simulate::{SimSensor, StepUpConfig, simulate_stepup};
use gaitcal::strapdown::{Drift, Strapdown, StrapdownOptions, cumulative_trapezoid};
use gaitcal::trial::{PrepareOptions, PreparedTrial};
use gaitcal::units::STANDARD_GRAVITY;
use gaitcal::units::Unit;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

fn sensor_file_for(s: &SimSensor) -> SensorFile {
    let mut f = SensorFile::default();
    for (i, axis) in ['x', 'z'].into_iter().enumerate() {
        f.set_accel_axis(
            axis,
            AxisCalibration {
                unit: Unit::MilliVolt,
                offset: s.accel_offset_mv[i],
                sensitivity_per_g: s.accel_sensitivity_mv_per_g[i],
            },
        )
        .unwrap();
    }
    f
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: Some(Box::new(FileFailurePersistence::Off)), ..ProptestConfig::default() })]

    #[test]
    fn trapezoid_is_exact_on_linear_signals(a in -100.0..100.0f64, b in -100.0..100.0f64, n in 2usize..400, dx in 1e-4..0.1f64) {
        let y: Vec<f64> = (0..n).map(|i| a + b * i as f64 * dx).collect();
        let got = cumulative_trapezoid(&y, dx);
        for (i, g) in got.iter().enumerate() {
            let t = i as f64 * dx;
            let want = a * t + b * t * t / 2.0;
            prop_assert!((g - want).abs() <= 1e-9 * (1.0 + want.abs()), "{} vs {}", g, want);
        }
    }

    #[test]
    fn filtfilt_of_a_constant_is_that_constant(c in -5000.0..5000.0f64, n in 10usize..3000, fc in 0.5..45.0f64, matlab in any::<bool>()) {
        let coeffs = butter_lowpass(fc, 100.0).unwrap();
        let padding = if matlab { Padding::Matlab } else { Padding::Scipy };
        let y = filtfilt(&vec![c; n], &coeffs, padding).unwrap();
        for v in y {
            prop_assert!((v - c).abs() <= 1e-11 * c.abs().max(1.0), "{} vs {}", v, c);
        }
    }

    #[test]
    fn filtfilt_is_linear(n in 10usize..500, k in -10.0..10.0f64, seed in 0u64..1000) {
        let x: Vec<f64> = (0..n).map(|i| ((i as u64 * 2654435761 + seed) % 1000) as f64 / 100.0).collect();
        let c = butter_lowpass(15.0, 1000.0).unwrap();
        let y = filtfilt(&x, &c, Padding::Scipy).unwrap();
        let xk: Vec<f64> = x.iter().map(|v| v * k).collect();
        let yk = filtfilt(&xk, &c, Padding::Scipy).unwrap();
        for (a, b) in y.iter().zip(&yk) {
            prop_assert!((a * k - b).abs() <= 1e-10 * (1.0 + b.abs()));
        }
    }

    #[test]
    fn decimation_keeps_every_qth_sample(n in 1usize..2000, q in 1usize..20) {
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let d = decimate(&x, q).unwrap();
        prop_assert_eq!(d.len(), decimated_len(n, q));
        prop_assert_eq!(d.len(), n.div_ceil(q));
        for (k, v) in d.iter().enumerate() {
            prop_assert_eq!(*v, (k * q) as f64);
        }
    }

    #[test]
    fn zero_rate_keeps_the_initial_pitch(theta0 in -3.0..3.0f64, n in 2usize..500, s in 0.1..2.0f64) {
        let fx: Vec<f64> = (0..n).map(|i| (i as f64 * 0.1).sin()).collect();
        let sd = Strapdown::new(&vec![0.0; n], &fx, &vec![9.0; n], 200.0, theta0, StrapdownOptions::default()).unwrap();
        prop_assert!(sd.trajectory(s).theta_rad.iter().all(|&t| t == theta0));
    }

    #[test]
    fn a_foot_at_rest_goes_nowhere_at_any_pitch(theta0 in -1.5..1.5f64, n in 2usize..2000, s in 0.1..2.0f64, linear in any::<bool>()) {
        let g = STANDARD_GRAVITY;
        let (fx, fz) = (vec![g * theta0.sin(); n], vec![g * theta0.cos(); n]);
        let drift = if linear { Drift::Linear } else { Drift::None };
        let sd = Strapdown::new(&vec![0.0; n], &fx, &fz, 100.0, theta0, StrapdownOptions { drift, g0: g }).unwrap();
        let d = sd.displacement(s);
        prop_assert!(d.dx_m.abs() < 1e-9 && d.dz_m.abs() < 1e-9, "{:?}", d);
    }

    /// The reference end point is the trajectory's last sample bit for bit; the fused pass the
    /// search uses is the same number up to rounding: within 1e-13 of the natural scale
    /// T²·(max|f| + g₀) of a displacement (a millimetre-scale trial: under a femtometre).
    #[test]
    fn the_fused_pass_is_the_reference_end_point(seed in 0u64..10_000, s in 0.3..1.5f64, n in 2usize..3000, linear in any::<bool>()) {
        let w: Vec<f64> = (0..n).map(|i| ((i as u64).wrapping_mul(seed + 7) % 97) as f64 / 30.0 - 1.6).collect();
        let fx: Vec<f64> = (0..n).map(|i| ((i as u64 * 31 + seed) % 53) as f64 / 5.0 - 5.0).collect();
        let fz: Vec<f64> = (0..n).map(|i| 9.8 + ((i as u64 * 17 + seed) % 41) as f64 / 10.0 - 2.0).collect();
        let drift = if linear { Drift::Linear } else { Drift::None };
        let fs = 500.0;
        let sd = Strapdown::new(&w, &fx, &fz, fs, 0.4, StrapdownOptions { drift, g0: STANDARD_GRAVITY }).unwrap();
        let (reference, tr, fused) = (sd.displacement_reference(s), sd.trajectory(s), sd.displacement(s));
        prop_assert_eq!(reference, tr.displacement);
        prop_assert_eq!(tr.x_m[n - 1].to_bits(), reference.dx_m.to_bits());
        prop_assert_eq!(tr.z_m[n - 1].to_bits(), reference.dz_m.to_bits());
        let t = (n - 1) as f64 / fs;
        let scale = t * t * (7.0 + STANDARD_GRAVITY);
        for (a, b, what) in [
            (fused.dx_m, reference.dx_m, "dx"),
            (fused.dz_m, reference.dz_m, "dz"),
            (fused.vx_end_mps * t, reference.vx_end_mps * t, "vx·T"),
            (fused.vz_end_mps * t, reference.vz_end_mps * t, "vz·T"),
        ] {
            prop_assert!((a - b).abs() <= 1e-13 * scale.max(1e-3), "{}: {} vs {} (scale {})", what, a, b, scale);
        }
    }

    #[test]
    fn fminbound_finds_a_parabola_vertex_or_says_it_is_outside(v in -2.0..3.0f64, k in 0.1..100.0f64) {
        let s = fminbound(|x| k * (x - v) * (x - v), 0.0, 1.0, FminboundOptions::default()).unwrap();
        if (0.01..=0.99).contains(&v) {
            prop_assert_eq!(s.status, Status::Converged);
            prop_assert!((s.x - v).abs() < 1e-4);
        } else if !(-0.01..=1.01).contains(&v) {
            prop_assert_eq!(s.status, Status::OnBoundary);
        }
    }

    #[test]
    fn brentq_finds_roots_of_monotone_cubics(r in 0.05..0.95f64, a in 0.1..10.0f64) {
        let s = brentq(|x| a * (x - r).powi(3) + (x - r), 0.0, 1.0, BrentqOptions::default()).unwrap();
        prop_assert_eq!(s.status, Status::Converged);
        prop_assert!((s.x - r).abs() < 1e-9);
    }

    #[test]
    fn two_point_calibration_inverts_the_model(offset in -3000.0..3000.0f64, k in 1.0..500.0f64) {
        let c = AxisCalibration::from_two_point(offset + k, offset - k, Unit::MilliVolt).unwrap();
        prop_assert!((c.offset - offset).abs() < 1e-9 && (c.sensitivity_per_g - k).abs() < 1e-9);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, failure_persistence: Some(Box::new(FileFailurePersistence::Off)), ..ProptestConfig::default() })]

    /// The recovered displacement does not depend on how the sensor is tilted on the instep:
    /// θ₀ comes from gravity, never assumed 0.
    #[test]
    fn the_instep_tilt_does_not_change_the_recovered_displacement(seed in 0u64..1000, tilt_a in 10.0..55.0f64, tilt_b in 10.0..55.0f64) {
        let sensor = SimSensor::ideal(0.68);
        let file = sensor_file_for(&sensor);
        let recovered = |tilt: f64| {
            let mut c = StepUpConfig { rate_hz: 200.0, ..StepUpConfig::default() };
            c.style.tilt_deg = (tilt, tilt);
            let sim = simulate_stepup(&c, &sensor, seed).unwrap();
            let p = PreparedTrial::new(&sim.trial, &file, None, &PrepareOptions::default()).unwrap();
            (p.strapdown(Drift::Linear, STANDARD_GRAVITY).unwrap().displacement(0.68), p.theta0_rad, sim.truth)
        };
        let (da, th_a, truth) = recovered(tilt_a);
        let (db, th_b, _) = recovered(tilt_b);
        prop_assert!((th_a + tilt_a.to_radians()).abs() < 1e-3 && (th_b + tilt_b.to_radians()).abs() < 1e-3);
        prop_assert!((da.dx_m - db.dx_m).abs() < 1e-3 && (da.dz_m - db.dz_m).abs() < 1e-3, "{:?} vs {:?}", da, db);
        prop_assert!((da.dx_m - truth.dx_m).abs() < 3e-3 && (da.dz_m - truth.dz_m).abs() < 3e-3, "{:?} vs {} {}", da, truth.dx_m, truth.dz_m);
    }
}
