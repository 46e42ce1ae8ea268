//! The 3-D strapdown's tests: known paths recovered, the impact step, refusals.
use super::*;

/// A window of the test's arrays.
fn window<'a>(
    gyro: [&'a [f64]; 3],
    acc: [&'a [f64]; 3],
    rate_hz: f64,
    gravity_body: [f64; 3],
    rest: [usize; 2],
) -> SixAxisWindow<'a> {
    SixAxisWindow {
        gyro_radps: gyro,
        acc_mps2: acc,
        rate_hz,
        gravity_body,
        rest,
    }
}

/// A rigid body on a known smooth path and attitude: the strapdown must recover its
/// displacement (the specific force and body rate are computed from the truth).
#[test]
fn recovers_a_known_3d_motion() {
    let fs = 200.0;
    let t_total = 1.2;
    let n = (t_total * fs) as usize + 1;
    let path = |t: f64| {
        let u = t / t_total;
        let mj = 10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5);
        let b = 64.0 * u.powi(3) * (1.0 - u).powi(3);
        Vector3::new(1.4 * mj, 0.2 * b, 0.1 * b)
    };
    let attitude = |t: f64| {
        let u = t / t_total;
        let b = 64.0 * u.powi(3) * (1.0 - u).powi(3);
        UnitQuaternion::from_euler_angles(
            0.3 * b,
            -0.8 * (2.0 * std::f64::consts::PI * u).sin() * b,
            0.2 * b,
        ) * UnitQuaternion::from_euler_angles(0.1, -0.7, 0.0)
    };
    let h = 1e-5;
    let g = Vector3::new(0.0, 0.0, STANDARD_GRAVITY);
    let (mut gyro, mut acc): ([Vec<f64>; 3], [Vec<f64>; 3]) = Default::default();
    for i in 0..n {
        let t = i as f64 / fs;
        let a = (path(t + h) - 2.0 * path(t) + path(t - h)) / (h * h);
        let q = attitude(t);
        let f = q.inverse() * (a + g);
        let w = (attitude(t - h).inverse() * attitude(t + h)).scaled_axis() / (2.0 * h);
        for k in 0..3 {
            gyro[k].push(w[k]);
            acc[k].push(f[k]);
        }
    }
    let f0 = [acc[0][0], acc[1][0], acc[2][0]];
    for tilt in [false, true] {
        let sd = Strapdown3d::new(
            &window(
                [&gyro[0], &gyro[1], &gyro[2]],
                [&acc[0], &acc[1], &acc[2]],
                fs,
                f0,
                [0, 0],
            ),
            Strapdown3dOptions {
                tilt_correction: tilt,
                ..Default::default()
            },
        )
        .unwrap();
        let d = sd.displacement([1.0; 3]);
        // The start attitude from gravity has yaw 0; the true one has none either.
        assert!((d.horizontal_m() - 1.4).abs() < 2e-3, "{tilt}: {d:?}");
        assert!(d.d_m[2].abs() < 2e-3, "{tilt}: {d:?}");
        let (p, d2) = sd.trajectory([1.0; 3]);
        assert_eq!(p.len(), n);
        assert_eq!(d, d2);
        // The path corrected as the end point is: its last position is the displacement,
        // tilt-corrected or not, and it starts at the origin in the start attitude.
        let (points, d3) = sd.path([1.0; 3]);
        assert_eq!((points.len(), d3), (n, d));
        let last = points[n - 1].position_m;
        for k in 0..3 {
            assert!((last[k] - d.d_m[k]).abs() < 1e-12, "{tilt}: {last:?} {d:?}");
        }
        assert_eq!(points[0].position_m, [0.0; 3]);
    }
}

/// A rest, a smooth stride of 1.4 m forward and a rest; the recorded specific force loses
/// part of the landing (a 10 g spike at 80 % of the motion, as a clipped impact), and the
/// accelerometer reads `bias` (world frame, constant) on top.
fn stride_with_a_lost_impact(bias: [f64; 3]) -> ([Vec<f64>; 3], [Vec<f64>; 3], [usize; 2]) {
    let fs = 200.0;
    let (rest, motion): (usize, usize) = (40, 200);
    let n = 2 * rest + motion + 1;
    let (mut gyro, mut acc): ([Vec<f64>; 3], [Vec<f64>; 3]) = Default::default();
    let g = Vector3::new(0.0, 0.0, STANDARD_GRAVITY);
    let q = UnitQuaternion::from_euler_angles(0.1, -0.6, 0.0);
    let t_m = motion as f64 / fs;
    for i in 0..n {
        let k = i.saturating_sub(rest).min(motion) as f64;
        let u = k / motion as f64;
        let moving = i > rest && i < rest + motion;
        let ax = if moving {
            1.4 * (60.0 * u - 180.0 * u * u + 120.0 * u * u * u) / (t_m * t_m)
        } else {
            0.0
        };
        let mut f = q.inverse() * (Vector3::new(ax, 0.0, 0.0) + g + Vector3::from(bias));
        if i == rest + motion * 8 / 10 {
            // The clipped landing: the recorded force misses 0.4 m/s of the forward and
            // 0.3 m/s of the vertical deceleration.
            f += q.inverse() * Vector3::new(-0.4 * fs, 0.0, -0.3 * fs);
        }
        for a in 0..3 {
            gyro[a].push(0.0);
            acc[a].push(f[a]);
        }
    }
    (gyro, acc, [rest + 1, rest + 1])
}

/// The pass over [`stride_with_a_lost_impact`] at S = 1, gravity from its first sample,
/// its magnitude as the accelerometer reads it (as the pipeline passes it).
fn lost_impact_pass(
    gyro: &[Vec<f64>; 3],
    acc: &[Vec<f64>; 3],
    rest: [usize; 2],
    options: Strapdown3dOptions,
) -> Displacement3 {
    let f0 = [acc[0][0], acc[1][0], acc[2][0]];
    Strapdown3d::new(
        &window(
            [&gyro[0], &gyro[1], &gyro[2]],
            [&acc[0], &acc[1], &acc[2]],
            200.0,
            f0,
            rest,
        ),
        Strapdown3dOptions {
            g0: Vector3::from(f0).norm(),
            ..options
        },
    )
    .unwrap()
    .displacement([1.0; 3])
}

#[test]
fn the_impact_step_removes_a_velocity_jump_that_the_ramp_misplaces() {
    for bias in [[0.0; 3], [0.05, -0.03, 0.2]] {
        let (gyro, acc, rest) = stride_with_a_lost_impact(bias);
        let d = |impact_step: bool| {
            lost_impact_pass(
                &gyro,
                &acc,
                rest,
                Strapdown3dOptions {
                    impact_step,
                    tilt_correction: false,
                    ..Default::default()
                },
            )
        };
        let (step, ramp) = (d(true), d(false));
        // The bias also tilts the gravity reference; its leak is the ramp either model has.
        let tilt = bias[0].hypot(bias[1]) / STANDARD_GRAVITY * 1.4;
        assert!(
            (step.horizontal_m() - 1.4).abs() < 2e-3 + tilt && step.d_m[2].abs() < 2e-3 + tilt,
            "{bias:?}: {step:?}"
        );
        // The ramp spreads the 0.4 m/s jump over the window: about 0.4·(T/2 − 0.2·T_m) off.
        assert!(
            (ramp.horizontal_m() - 1.4).abs() > 0.05 && ramp.d_m[2].abs() > 0.05,
            "{bias:?}: {ramp:?}"
        );
    }
}

/// The impact step has no vertical ramp: an accelerometer error along gravity goes through
/// `g0` as the accelerometer reads it at rest, and stays in with the nominal g₀.
#[test]
fn the_vertical_takes_its_constant_leak_from_g0() {
    let (gyro, acc, rest) = stride_with_a_lost_impact([0.0, 0.0, 0.2]);
    let options = Strapdown3dOptions {
        impact_step: true,
        tilt_correction: false,
        ..Default::default()
    };
    let as_read = lost_impact_pass(&gyro, &acc, rest, options);
    let nominal = Strapdown3d::new(
        &window(
            [&gyro[0], &gyro[1], &gyro[2]],
            [&acc[0], &acc[1], &acc[2]],
            200.0,
            [acc[0][0], acc[1][0], acc[2][0]],
            rest,
        ),
        options,
    )
    .unwrap()
    .displacement([1.0; 3]);
    assert!(as_read.d_m[2].abs() < 2e-3, "{as_read:?}");
    // 0.2 m/s² over the 1.4 s window is 0.2 m, of which the step takes about half.
    assert!(nominal.d_m[2].abs() > 0.05, "{nominal:?}");
}

#[test]
fn without_rests_the_impact_step_falls_back_to_the_ramp() {
    let (gyro, acc, _) = stride_with_a_lost_impact([0.0; 3]);
    let d = |rest: [usize; 2], impact_step: bool| {
        lost_impact_pass(
            &gyro,
            &acc,
            rest,
            Strapdown3dOptions {
                impact_step,
                ..Default::default()
            },
        )
    };
    let ramp = d([41, 41], false);
    assert_eq!(d([1, 41], true), ramp);
    assert_eq!(d([41, 1], true), ramp);
    assert_eq!(d([200, 200], true), ramp);
    assert_ne!(d([41, 41], true), ramp);
}

#[test]
fn at_rest_it_goes_nowhere_and_bad_input_is_an_error() {
    let n = 50;
    let z = vec![0.0; n];
    let f = [vec![1.0; n], vec![0.5; n], vec![9.7; n]];
    let sd = Strapdown3d::new(
        &window(
            [&z, &z, &z],
            [&f[0], &f[1], &f[2]],
            100.0,
            [1.0, 0.5, 9.7],
            [0, 0],
        ),
        Strapdown3dOptions::default(),
    )
    .unwrap();
    let d = sd.displacement([1.0; 3]);
    assert!(d.d_m.iter().all(|v| v.abs() < 1e-9), "{d:?}");
    assert!(
        Strapdown3d::new(
            &window(
                [&z, &z, &z[..3]],
                [&f[0], &f[1], &f[2]],
                100.0,
                [0.0, 0.0, 9.8],
                [0, 0]
            ),
            Strapdown3dOptions::default()
        )
        .is_err()
    );
    assert!(
        Strapdown3d::new(
            &window(
                [&z, &z, &z],
                [&f[0], &f[1], &f[2]],
                100.0,
                [0.0, 0.0, 0.0],
                [0, 0]
            ),
            Strapdown3dOptions::default()
        )
        .is_err()
    );
    assert!(
        Strapdown3d::new(
            &window(
                [&z[..1], &z[..1], &z[..1]],
                [&z[..1], &z[..1], &z[..1]],
                100.0,
                [0.0, 0.0, 9.8],
                [0, 0]
            ),
            Strapdown3dOptions::default()
        )
        .is_err()
    );
    let upside_down = Strapdown3d::new(
        &window(
            [&z, &z, &z],
            [&z, &z, &vec![-9.8; n]],
            100.0,
            [0.0, 0.0, -9.8],
            [0, 0],
        ),
        Strapdown3dOptions::default(),
    )
    .unwrap();
    assert!(upside_down.displacement([1.0; 3]).d_m[2].abs() < 1e-9);
}
