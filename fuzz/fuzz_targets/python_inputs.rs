//! What the Python binding hands the core, on arbitrary bytes: NumPy arrays (as f64s, or as
//! 16-bit samples scaled into a foot IMU's range), a start time and a rate for
//! `Recording.from_arrays`; a target dict's numbers for `window_target`; a calibration dict's
//! JSON for `Recording.calibrated`; and a gyroscope factor for `with_gyro_scaled`. The core's
//! one validation either refuses them or gives a recording whose every sample is finite and
//! within a file's range at a finite rate and start, targets with finite ordered times, and a
//! calibrated recording that is finite; the stances and strides of any accepted recording are
//! an error or finite; nothing panics.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use gaitcal::lab::ImuCalibration;
use gaitcal::recording::{ColumnMap, Format, Recording, parse_recording};
use gaitcal::strides::{Gait, GaitOptions, Method, evaluate_targets, window_target};
use libfuzzer_sys::fuzz_target;

const RECORDING: &[u8] = include_bytes!("../../fixtures/real/pyshoe/2017-11-22-11-22-03.csv");

/// The first PyShoe trial, read and prepared once: what targets and calibrations apply to.
fn shipped() -> &'static (Recording, Gait) {
    static SHIPPED: OnceLock<(Recording, Gait)> = OnceLock::new();
    SHIPPED.get_or_init(|| {
        let rec = parse_recording(RECORDING, Path::new("pyshoe.csv"), &ColumnMap::of(Format::Pyshoe), None)
            .expect("the fixture reads");
        let gait = Gait::new(&rec, &GaitOptions::default()).expect("the fixture prepares");
        (rec, gait)
    })
}

fn floats(bytes: &[u8]) -> Vec<f64> {
    bytes
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

fn all_finite(axes: &[Vec<f64>; 3]) -> bool {
    axes.iter().flatten().all(|v| v.is_finite())
}

/// `Recording.from_arrays(gyro, acc, rate_hz=, start_s=)`, then its stances and strides.
fn arrays(scaled: bool, bytes: &[u8]) {
    let head = floats(&bytes[..bytes.len().min(16)]);
    let (rate_hz, start_s) = match head.as_slice() {
        [r, s] => (*r, *s),
        _ => return,
    };
    let body = &bytes[16..];
    let values: Vec<f64> = if scaled {
        // 16-bit samples: the gyroscope to ±16 rad/s, the accelerometer to ±32 m/s² about g.
        body.chunks_exact(2)
            .enumerate()
            .map(|(k, c)| {
                let v = f64::from(i16::from_le_bytes([c[0], c[1]])) / 2048.0;
                if k % 6 < 3 { v } else { 2.0 * v + if k % 6 == 5 { 9.81 } else { 0.0 } }
            })
            .collect()
    } else {
        floats(body)
    };
    let n = values.len() / 6;
    let axis = |j: usize| (0..n).map(|i| values[6 * i + j]).collect::<Vec<f64>>();
    let gyro = [axis(0), axis(1), axis(2)];
    let acc = [axis(3), axis(4), axis(5)];
    let Ok(rec) = Recording::new("arrays", rate_hz, gyro, acc).and_then(|r| r.with_start(start_s))
    else {
        return;
    };
    assert!(rec.rate_hz().is_finite() && rec.rate_hz() > 0.0);
    assert!(rec.start_s().is_finite());
    assert!(all_finite(rec.gyro()) && all_finite(rec.acc()));
    assert!(rec.gyro()[0].len() >= 2);
    if let Ok(gait) = Gait::new(&rec, &GaitOptions::default())
        && let Ok(r) = gait.reconstruct(1.0)
    {
        let s = &r.spatial;
        assert!(s.horizontal_m.is_finite() && s.vertical_m.is_finite(), "{s:?}");
    }
}

/// Target dicts: `{start_s, end_s, dx_m, dz_m}` with None where a flag says so.
fn targets(bytes: &[u8]) {
    let Some((&flags, rest)) = bytes.split_first() else {
        return;
    };
    let mut list = Vec::new();
    for (k, t) in floats(rest).chunks_exact(4).take(8).enumerate() {
        let known = |bit: usize, v: f64| (flags >> ((2 * k + bit) % 8) & 1 == 1).then_some(v);
        let Ok(target) = window_target(t[0], t[1], known(0, t[2]), known(1, t[3])) else {
            return;
        };
        assert!(target.start_s.is_finite() && target.end_s.is_finite());
        assert!(target.start_s < target.end_s);
        assert!(target.dx_m.is_some() || target.dz_m.is_some());
        assert!(target.dx_m.into_iter().chain(target.dz_m).all(f64::is_finite));
        list.push(target);
    }
    if let Ok(results) = evaluate_targets(&shipped().1, &list, Method::Spatial, 1.0) {
        assert_eq!(results.len(), list.len());
        assert!(results.iter().all(|r| r.dx_m.is_finite() && r.dz_m.is_finite()));
    }
}

/// A calibration dict (its JSON), checked and applied; or a gyroscope factor.
fn calibration(bytes: &[u8]) {
    let rec = &shipped().0;
    if let [a, b, c] = floats(bytes).as_slice() {
        let scaled = rec.with_gyro_scaled([*a, *b, *c]);
        // A factor is the caller's: the core keeps what it is given, finite or not, and the
        // preparation refuses what is not a recording.
        if let Ok(gait) = Gait::new(&scaled, &GaitOptions::default()) {
            let _ = gait.reconstruct(1.0);
        }
        return;
    }
    let text = String::from_utf8_lossy(bytes);
    let Ok(cal) = serde_json::from_str::<ImuCalibration>(&text) else {
        return;
    };
    if cal.check().is_err() {
        return;
    }
    if let Ok(out) = cal.apply(rec) {
        assert!(all_finite(out.gyro()) && all_finite(out.acc()));
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    match mode % 4 {
        0 => arrays(false, rest),
        1 => arrays(true, rest),
        2 => targets(rest),
        _ => calibration(rest),
    }
});
