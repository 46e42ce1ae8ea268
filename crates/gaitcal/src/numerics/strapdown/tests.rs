use super::fused::sin_cos;
use super::*;

fn level_at_rest(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (vec![0.0; n], vec![0.0; n], vec![STANDARD_GRAVITY; n])
}

#[test]
fn trapezoid_of_a_constant_is_a_ramp() {
    let y = cumulative_trapezoid(&[2.0; 5], 0.5);
    assert_eq!(y, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
    assert!(cumulative_trapezoid(&[], 1.0).is_empty());
}

#[test]
fn level_foot_at_rest_goes_nowhere() {
    let (w, fx, fz) = level_at_rest(100);
    for drift in [Drift::None, Drift::Linear] {
        let sd = Strapdown::new(
            &w,
            &fx,
            &fz,
            100.0,
            0.0,
            StrapdownOptions {
                drift,
                ..Default::default()
            },
        )
        .unwrap();
        let d = sd.displacement_reference(0.68);
        assert_eq!(
            (d.dx_m, d.dz_m, d.vx_end_mps, d.vz_end_mps),
            (0.0, 0.0, 0.0, 0.0)
        );
        // The fused pass sums g₀ once per sample and subtracts g₀·Σw once: rounding only.
        let d = sd.displacement(0.68);
        assert!(
            d.dx_m.abs() < 1e-15 && d.dz_m.abs() < 1e-13 && d.vz_end_mps.abs() < 1e-13,
            "{d:?}"
        );
    }
}

#[test]
fn free_fall_in_the_sensor_reads_zero_force_and_falls() {
    // f = 0 means the foot is in free fall: z = -g t²/2 (trapezoid is exact for t²? no:
    // exact for linear v, and p of a linear v by trapezoid is exact as well).
    let n = 101;
    let sd = Strapdown::new(
        &vec![0.0; n],
        &vec![0.0; n],
        &vec![0.0; n],
        100.0,
        0.3,
        StrapdownOptions {
            drift: Drift::None,
            ..Default::default()
        },
    )
    .unwrap();
    let d = sd.displacement(1.0);
    let t = 1.0;
    assert!((d.dz_m + STANDARD_GRAVITY * t * t / 2.0).abs() < 1e-12);
    assert!((d.vz_end_mps + STANDARD_GRAVITY * t).abs() < 1e-12);
    assert!(d.dx_m.abs() < 1e-15);
}

#[test]
fn trajectory_end_equals_displacement_bitwise() {
    let n = 500;
    let w: Vec<f64> = (0..n).map(|i| (i as f64 * 0.02).sin() * 3.0).collect();
    let fx: Vec<f64> = (0..n).map(|i| (i as f64 * 0.013).cos() * 2.0).collect();
    let fz: Vec<f64> = (0..n).map(|i| 9.8 + (i as f64 * 0.011).sin()).collect();
    for drift in [Drift::None, Drift::Linear] {
        let sd = Strapdown::new(
            &w,
            &fx,
            &fz,
            1000.0,
            -0.7,
            StrapdownOptions {
                drift,
                ..Default::default()
            },
        )
        .unwrap();
        for s in [0.5, 0.68, 1.3] {
            let d = sd.displacement_reference(s);
            let tr = sd.trajectory(s);
            let fast = sd.displacement(s);
            for (a, b) in [
                (fast.dx_m, d.dx_m),
                (fast.dz_m, d.dz_m),
                (fast.vx_end_mps, d.vx_end_mps),
                (fast.vz_end_mps, d.vz_end_mps),
            ] {
                assert!((a - b).abs() < 1e-12, "{a} vs {b}");
            }
            assert_eq!(tr.x_m[n - 1].to_bits(), d.dx_m.to_bits());
            assert_eq!(tr.z_m[n - 1].to_bits(), d.dz_m.to_bits());
            assert_eq!(tr.displacement, d);
            if drift == Drift::Linear {
                assert!(tr.vx_mps[n - 1].abs() < 1e-15 && tr.vz_mps[n - 1].abs() < 1e-15);
            }
        }
    }
}

#[test]
fn fast_sin_cos_is_accurate() {
    let mut worst: f64 = 0.0;
    for i in 0..200_001 {
        let x = -50.0 + i as f64 * 5e-4;
        let (s, c) = sin_cos(x);
        worst = worst.max((s - x.sin()).abs()).max((c - x.cos()).abs());
    }
    assert!(worst < 4e-16, "{worst:e}");
    for x in [1e5, -3e5, 999_999.0] {
        let (s, c) = sin_cos(x);
        assert!((s - x.sin()).abs() < 1e-12 && (c - x.cos()).abs() < 1e-12);
    }
}

#[test]
fn an_absurd_pitch_is_still_the_right_number() {
    let w = vec![1e9; 10];
    let sd = Strapdown::new(
        &w,
        &[0.5; 10],
        &[9.8; 10],
        100.0,
        0.0,
        StrapdownOptions::default(),
    )
    .unwrap();
    let (fast, reference) = (sd.displacement(1e-3), sd.displacement_reference(1e-3));
    assert!(
        (fast.dx_m - reference.dx_m).abs() < 1e-12 && (fast.dz_m - reference.dz_m).abs() < 1e-12
    );
    assert_eq!(
        sd.clone().into_end_position().at(1e-3),
        (fast.dx_m, fast.dz_m)
    );
}

#[test]
fn the_kept_end_position_is_the_same_number() {
    let n = 777;
    let w: Vec<f64> = (0..n).map(|i| (i as f64 * 0.02).sin() * 3.0).collect();
    let fx: Vec<f64> = (0..n).map(|i| (i as f64 * 0.013).cos() * 2.0).collect();
    let fz: Vec<f64> = (0..n).map(|i| 9.8 + (i as f64 * 0.011).sin()).collect();
    let sd = Strapdown::new(&w, &fx, &fz, 1000.0, -0.7, StrapdownOptions::default()).unwrap();
    let kept = sd.clone().into_end_position();
    assert_eq!(kept.bytes(), 3 * n * 8);
    for s in [0.5, 0.68, 1.3] {
        let d = sd.displacement(s);
        assert_eq!(kept.at(s), (d.dx_m, d.dz_m));
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let o = StrapdownOptions::default();
    assert!(matches!(
        Strapdown::new(&[], &[], &[], 100.0, 0.0, o),
        Err(Error::TooShort { .. })
    ));
    assert!(matches!(
        Strapdown::new(&[0.0; 3], &[0.0; 2], &[0.0; 3], 100.0, 0.0, o),
        Err(Error::LengthMismatch { .. })
    ));
    assert!(matches!(
        Strapdown::new(&[0.0, f64::NAN], &[0.0; 2], &[0.0; 2], 100.0, 0.0, o),
        Err(Error::NonFinite { .. })
    ));
    assert!(Strapdown::new(&[0.0; 2], &[0.0; 2], &[0.0; 2], 0.0, 0.0, o).is_err());
    assert!(Strapdown::new(&[0.0; 2], &[0.0; 2], &[0.0; 2], 100.0, f64::INFINITY, o).is_err());
    assert!("sideways".parse::<Drift>().is_err());
}

#[test]
fn the_trajectory_into_given_buffers_is_the_allocated_one() {
    let n = 1031; // not a multiple of the block
    let w: Vec<f64> = (0..n).map(|i| (i as f64 * 0.03).sin() * 2.0).collect();
    let fx: Vec<f64> = (0..n).map(|i| (i as f64 * 0.017).cos()).collect();
    let fz: Vec<f64> = (0..n).map(|i| 9.8 + (i as f64 * 0.007).sin()).collect();
    let o = StrapdownOptions::default();
    let want = strapdown(&w, &fx, &fz, 400.0, 0.3, o).unwrap();
    let mut bufs: [Vec<f64>; 6] = std::array::from_fn(|_| vec![f64::NAN; n]);
    let [t, th, vx, vz, x, z] = bufs.each_mut().map(|b| b.as_mut_slice());
    let buffers = || TrajectoryBuffers {
        time_s: &mut [],
        theta_rad: &mut [],
        vx_mps: &mut [],
        vz_mps: &mut [],
        x_m: &mut [],
        z_m: &mut [],
    };
    assert!(matches!(
        strapdown_into(&w, &fx, &fz, 400.0, 0.3, o, buffers()),
        Err(Error::LengthMismatch { .. })
    ));
    let d = strapdown_into(
        &w,
        &fx,
        &fz,
        400.0,
        0.3,
        o,
        TrajectoryBuffers {
            time_s: t,
            theta_rad: th,
            vx_mps: vx,
            vz_mps: vz,
            x_m: x,
            z_m: z,
        },
    )
    .unwrap();
    assert_eq!(d, want.displacement);
    assert_eq!(bufs[4], want.x_m);
    assert_eq!(bufs[1], want.theta_rad);
    let sd = Strapdown::new(&w, &fx, &fz, 400.0, 0.3, o).unwrap();
    assert_eq!(sd.trajectory(1.0), want);
    let mut nan = fz.clone();
    nan[700] = f64::NAN;
    let mut bufs: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; n]);
    let [t, th, vx, vz, x, z] = bufs.each_mut().map(|b| b.as_mut_slice());
    let out = TrajectoryBuffers {
        time_s: t,
        theta_rad: th,
        vx_mps: vx,
        vz_mps: vz,
        x_m: x,
        z_m: z,
    };
    assert!(matches!(
        strapdown_into(&w, &fx, &nan, 400.0, 0.3, o, out),
        Err(Error::NonFinite { index: 700, .. })
    ));
}
