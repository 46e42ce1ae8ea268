use super::*;

/// A rigid motion of known angle and translation, applied to an L-shaped path, is found back
/// exactly; mirrored, it is found as mirrored.
#[test]
fn a_known_rigid_motion_is_found_back() {
    let path: Vec<[f64; 2]> = (0..20)
        .map(|i| {
            let t = i as f64 * 0.1;
            if i < 10 { [t, 0.0] } else { [0.9, t - 0.9] }
        })
        .collect();
    let (sin, cos) = 0.7_f64.sin_cos();
    let moved: Vec<[f64; 2]> = path
        .iter()
        .map(|p| [cos * p[0] - sin * p[1] + 2.0, sin * p[0] + cos * p[1] - 1.0])
        .collect();
    let fit = Rigid2::fit(&path, &moved);
    assert!((fit.angle_rad - 0.7).abs() < 1e-12);
    assert!((fit.translation_m[0] - 2.0).abs() < 1e-12);
    assert!((fit.translation_m[1] + 1.0).abs() < 1e-12);
    assert!(fit.rms_m < 1e-12);

    let traj = Trajectory3d {
        schema: schema::TRAJECTORY,
        path: "l".into(),
        method: Method::Spatial,
        sensitivity: 1.0,
        strides: 1,
        time_s: (0..20).map(|i| i as f64).collect(),
        x_m: path.iter().map(|p| p[0]).collect(),
        y_m: path.iter().map(|p| p[1]).collect(),
        z_m: vec![0.0; 20],
        heading_deg: vec![0.0; 20],
        final_m: [0.9, 1.0, 0.0],
        horizontal_path_m: 1.9,
        reference: None,
        warnings: vec![],
    };
    // The reference in a left-handed frame (y negated), sampled half-way between the path's
    // samples on its first leg: interpolation and mirroring both found.
    let reference: Vec<Footfall> = moved
        .iter()
        .enumerate()
        .map(|(i, p)| Footfall {
            time_s: i as f64,
            position_m: [p[0], -p[1], f64::NAN],
        })
        .chain([Footfall {
            time_s: 30.0,
            position_m: [0.0, 0.0, f64::NAN],
        }])
        .collect();
    let a = traj.agreement_with(&reference).unwrap();
    assert!(a.mirrored);
    assert_eq!(
        a.samples, 20,
        "the sample outside the path's span is left out"
    );
    assert!(a.rms_m < 1e-12 && a.final_m < 1e-12 && a.max_m < 1e-12);
    assert!((a.reference_path_m - 1.9).abs() < 1e-12);
    // Off by a known amount: the last reference sample moved 0.3 m; RMS = 0.3/√20.
    let mut off = reference[..20].to_vec();
    off[19].position_m[0] += 0.3;
    let b = traj.agreement_with(&off).unwrap();
    assert!(b.final_m > 0.2 && b.final_m < 0.3, "{b:?}");
    assert!(b.rms_m < 0.3 / 20f64.sqrt() + 1e-9);
    assert!(traj.agreement_with(&reference[..2]).is_err());
}

#[test]
fn headings_are_unwrapped() {
    let rad: Vec<f64> = [170.0, 179.0, -179.0, -170.0, 175.0]
        .iter()
        .map(|d: &f64| d.to_radians())
        .collect();
    let deg = unwrap_deg(&rad);
    let want = [170.0, 179.0, 181.0, 190.0, 175.0];
    for (d, w) in deg.iter().zip(want) {
        assert!((d - w).abs() < 1e-9, "{deg:?}");
    }
}
