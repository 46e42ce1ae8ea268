//! The stairs report's own tests.
use super::*;

#[test]
fn a_stride_beyond_a_foot_is_flagged_and_named() {
    let ok = Stride::new(1.0, 2.1, 1.4, 0.17);
    let long = Stride::new(2.1, 4.0, 5.2, 0.0);
    let high = Stride::new(4.0, 5.0, 0.5, -1.3);
    let nan = Stride::new(5.0, 6.0, f64::NAN, 0.0);
    assert!(ok.plausible && !long.plausible && !high.plausible && !nan.plausible);
    assert_eq!(implausible_warning("3-D", &[ok, ok]), None);
    let w = implausible_warning("3-D", &[ok, long, ok, high, nan, long]).unwrap();
    assert!(w.starts_with("4 of the 6 3-D strides are beyond"), "{w}");
    assert!(
        w.contains("stride 2 (2.10–4.00 s: dx 5.20 m, dz 0.00 m)"),
        "{w}"
    );
    assert!(
        w.contains("stride 4") && w.contains("stride 5") && w.contains(", …"),
        "{w}"
    );
}

#[test]
fn a_descent_is_compared_by_its_magnitude() {
    let r = StairGeometry::Risers {
        rise_m: 0.145,
        risers: 29,
    }
    .reference()
    .unwrap();
    let down = error_against(&r, -4.1, 12.0, -18.0);
    assert_eq!(down.direction, Direction::Descent);
    assert!((down.vertical_pct - (4.1 / 4.205 - 1.0) * 100.0).abs() < 1e-12);
    let up = error_against(&r, 4.3, 12.0, 18.0);
    assert_eq!(up.direction, Direction::Ascent);
    assert!((up.vertical_pct - (4.3 / 4.205 - 1.0) * 100.0).abs() < 1e-12);
    // A simulated descent of six strides of two risers, on the recording path.
    let walk = crate::simulate::simulate_walk(
        &crate::simulate::WalkConfig {
            stride_m: 0.6,
            rise_m: -0.29,
            lift_m: 0.12,
            ..Default::default()
        },
        2,
    )
    .unwrap();
    let options = GaitOptions {
        stance: crate::strides::StanceConfig {
            gyro_dps: 2.0,
            ..Default::default()
        },
        ..GaitOptions::default()
    };
    let geometry = StairGeometry::Risers {
        rise_m: 0.145,
        risers: 12,
    };
    let report = climb_recording(
        &walk.recording,
        &options,
        1.0,
        Some(&geometry),
        false,
        Method::Spatial,
    )
    .unwrap();
    let e = report.spatial.error.unwrap();
    assert_eq!(e.direction, Direction::Descent);
    assert!(e.vertical_pct.abs() < 2.0, "{}", e.vertical_pct);
}

#[test]
fn geometry_gives_the_reference() {
    let r = StairGeometry::Steps {
        steps: 5,
        rise_m: 0.16,
        run_m: 0.30,
    }
    .reference()
    .unwrap();
    assert!((r.vertical_m - 0.80).abs() < 1e-12);
    assert!((r.horizontal_m.unwrap() - 1.50).abs() < 1e-12);
    assert!((r.inclination_deg.unwrap() - 28.072_486_935_852_954).abs() < 1e-9);
    let r = StairGeometry::Risers {
        rise_m: 0.145,
        risers: 29,
    }
    .reference()
    .unwrap();
    assert!((r.vertical_m - 4.205).abs() < 1e-12);
    assert!(
        StairGeometry::Risers {
            rise_m: 0.145,
            risers: 0
        }
        .reference()
        .is_err()
    );
    assert!(
        StairGeometry::Steps {
            steps: 5,
            rise_m: 1.6,
            run_m: 0.3
        }
        .reference()
        .is_err()
    );
    assert!(
        StairGeometry::Steps {
            steps: 5,
            rise_m: 0.16,
            run_m: f64::NAN
        }
        .reference()
        .is_err()
    );
}
