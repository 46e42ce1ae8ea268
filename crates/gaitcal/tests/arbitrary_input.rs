//! Arbitrary bytes and arbitrary f64 arrays (NaN, ±inf, subnormals, huge values) through the
//! public API: every call returns a value or an error, never panics, and a value it returns is
//! finite (proptest; runs in CI).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

use gaitcal::filter::{Padding, butter_lowpass, decimate, filtfilt};
use gaitcal::recording::{ColumnMap, Foot, Format, Recording, parse_recording};
use gaitcal::segment::{StillConfig, still_periods};
use gaitcal::sensor::SensorFile;
use gaitcal::strapdown::{Strapdown, StrapdownOptions};
use gaitcal::strapdown3d::{SixAxisWindow, Strapdown3d, Strapdown3dOptions};
use gaitcal::strides::{Gait, GaitOptions};
use gaitcal::trial::{ReadOptions, parse_trial};
use gaitcal::units::STANDARD_GRAVITY;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// Any f64, weighted towards the awkward ones.
fn any_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1e4..1e4f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(f64::MIN_POSITIVE / 4.0),
        1 => Just(-5e-324),
        1 => Just(f64::MAX),
        1 => any::<f64>(),
    ]
}

/// CSV-looking text: a plausible header, then cells of any kind, with stray bytes.
fn csv_like() -> impl Strategy<Value = Vec<u8>> {
    let cell = prop_oneof![
        any_f64().prop_map(|v| v.to_string()),
        "[ -~]{0,6}",
        Just(String::new()),
    ];
    let row = prop::collection::vec(cell, 0..7).prop_map(|c| c.join(","));
    let header = prop_oneof![
        Just("time_s,gyro_dps,acc_x_g,acc_z_g".to_string()),
        Just("time_s,gyro_mV,acc_x_mV,acc_z_mV,temp_C".to_string()),
        Just(
            "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_mps2,acc_y_mps2,acc_z_mps2".to_string()
        ),
        "[a-z_,]{0,40}",
    ];
    (
        header,
        prop::collection::vec(row, 0..60),
        prop::collection::vec(any::<u8>(), 0..4),
    )
        .prop_map(|(h, rows, junk)| {
            let mut bytes = format!("{h}\n{}", rows.join("\n")).into_bytes();
            bytes.extend(junk);
            bytes
        })
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 256,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource("regressions"))),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn the_readers_take_any_bytes(bytes in prop_oneof![csv_like(), prop::collection::vec(any::<u8>(), 0..512)]) {
        let path = Path::new("any.csv");
        for rate_hz in [None, Some(100.0)] {
            if let Ok(t) = parse_trial(&bytes, path, &ReadOptions { rate_hz }) {
                prop_assert!(t.rate_hz().is_finite() && t.rate_hz() > 0.0);
                prop_assert!(t.gyro().values.iter().all(|v| v.is_finite()));
            }
        }
        for format in [Format::Gaitcal, Format::Gaitmap(Foot::Right), Format::Imucal] {
            if let Ok(r) = parse_recording(&bytes, path, &ColumnMap::of(format), Some(100.0)) {
                prop_assert!(r.acc().iter().flatten().all(|v| v.is_finite()));
            }
        }
        let _ = SensorFile::from_json(&String::from_utf8_lossy(&bytes), Path::new("any.json"));
    }

    #[test]
    fn the_filter_refuses_non_finite_samples_and_keeps_finite_ones(x in prop::collection::vec(any_f64(), 0..300), fc in any_f64(), fs in any_f64()) {
        match butter_lowpass(fc, fs) {
            Ok(c) => {
                if let Ok(y) = filtfilt(&x, &c, Padding::Scipy) {
                    prop_assert_eq!(y.len(), x.len());
                    // Huge finite inputs may overflow in the filter; that must be an error, not inf.
                    prop_assert!(y.iter().all(|v| v.is_finite()), "{:?}", y);
                } else {
                    prop_assert!(x.len() < 10 || x.iter().any(|v| !v.is_finite() || v.abs() > 1e300));
                }
            }
            // Refused: outside (0, Nyquist), or too low a fraction of it to filter at all.
            Err(_) => prop_assert!(
                !(fc.is_finite() && fs.is_finite() && fc > 0.0 && fc < fs / 2.0)
                    || 2.0 * fc / fs < gaitcal::filter::MIN_NORMALIZED_CUTOFF
            ),
        }
        let _ = decimate(&x, 3);
    }

    #[test]
    fn strapdown_and_segmentation_take_any_arrays(n in 0usize..200, seed in prop::collection::vec(any_f64(), 3..9), theta0 in any_f64(), fs in any_f64()) {
        let series = |k: usize| -> Vec<f64> { (0..n).map(|i| seed[(i * 7 + k) % seed.len()]).collect() };
        let (w, fx, fz) = (series(0), series(1), series(2));
        if let Ok(sd) = Strapdown::new(&w, &fx, &fz, fs, theta0, StrapdownOptions::default()) {
            // Samples of moderate size at a sane rate must give a finite end point.
            let moderate = w.iter().chain(&fx).chain(&fz).all(|v| v.abs() <= 1e4)
                && (1.0..=1e5).contains(&fs);
            for s in [0.5, 1.0, 2.0] {
                let d = sd.displacement(s);
                if moderate {
                    prop_assert!(d.dx_m.is_finite() && d.dz_m.is_finite(), "{:?}", d);
                }
            }
        } else {
            prop_assert!(n < 2 || !(fs.is_finite() && (1.0..=1e6).contains(&fs) && theta0.is_finite())
                || w.iter().chain(&fx).chain(&fz).any(|v| !v.is_finite()));
        }
        let _ = still_periods(&w, Some((&fx, &fz)), fs, STANDARD_GRAVITY, &StillConfig::default());
        if let Ok(r) = Recording::new("any", fs, [w.clone(), fx.clone(), fz.clone()], [fx, fz, w]) {
            let _ = Gait::new(&r, &GaitOptions::default()).map(|g| g.reconstruct(1.0));
        }
    }

    /// The 3-D pass with any rest counts (even past the window) and the impact step on: a
    /// value or an error, and a finite end point for moderate samples.
    #[test]
    fn the_3d_pass_takes_any_rests(n in 0usize..120, seed in prop::collection::vec(-50.0..50.0f64, 6..13), rest in (0usize..130, 0usize..130), g in (-10.0..10.0f64, -10.0..10.0f64, -10.0..10.0f64)) {
        let series = |k: usize| -> Vec<f64> { (0..n).map(|i| seed[(i * 5 + k) % seed.len()] * if k < 3 { 0.1 } else { 1.0 }).collect() };
        let s: Vec<Vec<f64>> = (0..6).map(series).collect();
        let options = Strapdown3dOptions { impact_step: true, ..Strapdown3dOptions::default() };
        let window = SixAxisWindow { gyro_radps: [&s[0], &s[1], &s[2]], acc_mps2: [&s[3], &s[4], &s[5]], rate_hz: 200.0, gravity_body: [g.0, g.1, g.2], rest: [rest.0, rest.1] };
        match Strapdown3d::new(&window, options) {
            Ok(sd) => {
                for scale in [[1.0; 3], [0.9, 1.1, 1.0]] {
                    let (path, d) = sd.trajectory(scale);
                    prop_assert_eq!(path.len(), n);
                    prop_assert!(d.d_m.iter().chain(&d.v_end_mps).all(|v| v.is_finite()), "{:?}", d);
                }
            }
            Err(_) => prop_assert!(n < 2 || (g.0 * g.0 + g.1 * g.1 + g.2 * g.2).sqrt() < 1e-6),
        }
    }
}
