//! Every stride of every shared foot-IMU recording against the strides recorded before the
//! six-axis pipeline was made faster (`fixtures/golden/strides.json`, made at commit a5d09eb):
//! the stances, the gyroscope offset and each stride's times and displacements, read whole
//! ([`Gait::reconstruct`]) and in chunks ([`stream_strides`]), to 1e-12. A faster reader,
//! a running statistic or a parallel split that changed one bit beyond that fails here.
//!
//! The file is rewritten with `GAITCAL_BLESS_STRIDES=1 cargo test -p gaitcal --test
//! stride_golden`; only do so for a change meant to alter the strides, and say why in the commit.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, missing_docs)]

use std::path::{Path, PathBuf};

use gaitcal::recording::{ColumnMap, Foot, Format, read_recording};
use gaitcal::strides::{Gait, GaitOptions, StrideRow, stream_strides};
use serde_json::{Value, json};

fn fixture(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(p)
}

/// gaitmap's NilsPod rate (its files count samples).
const GAITMAP_RATE_HZ: f64 = 204.8;

/// The shared recordings whose strides the detector finds by itself, and how each is read.
fn recordings() -> Vec<(&'static str, ColumnMap, Option<f64>)> {
    let pyshoe = || ColumnMap::of(Format::Pyshoe);
    vec![
        ("real/pyshoe/2017-11-22-11-22-03.csv", pyshoe(), None),
        ("real/pyshoe/2017-11-22-11-26-46.csv", pyshoe(), None),
        ("real/pyshoe/2017-11-22-11-28-39.csv", pyshoe(), None),
        ("real/pyshoe/2017-11-22-11-30-14.csv", pyshoe(), None),
        ("real/pyshoe/2017-11-22-11-40-44.csv", pyshoe(), None),
        ("real/pyshoe/2017-11-22-11-48-35.csv", pyshoe(), None),
        ("real/pyshoe/2017-11-27-11-13-10.csv", pyshoe(), None),
        ("real/pyshoe/2017-11-27-11-25-12.csv", pyshoe(), None),
        (
            "real/sensorconnect/SensorConnectData_31.csv",
            pyshoe(),
            None,
        ),
        (
            "real/sensorconnect/SensorConnectData_35.csv",
            pyshoe(),
            None,
        ),
        (
            "real/gaitmap/stair_up_instep.csv",
            ColumnMap::of(Format::Gaitmap(Foot::Left)),
            Some(GAITMAP_RATE_HZ),
        ),
        (
            "real/gaitmap/level_walk_lateral.csv",
            ColumnMap::of(Format::Gaitmap(Foot::Right)),
            Some(GAITMAP_RATE_HZ),
        ),
    ]
}

fn row(r: &StrideRow) -> Value {
    json!([
        r.start_s,
        r.end_s,
        r.sagittal.dx_m,
        r.sagittal.dz_m,
        r.spatial.horizontal_m,
        r.spatial.dz_m,
        r.spatial.tilt_deg[0],
        r.spatial.tilt_deg[1]
    ])
}

/// What each recording gives today, read whole and in chunks of 2,000 samples.
fn observed() -> Value {
    let options = GaitOptions::default();
    let mut out = serde_json::Map::new();
    for (name, map, rate_hz) in recordings() {
        let path = fixture(name);
        let rec = read_recording(&path, &map, rate_hz).unwrap();
        let gait = Gait::new(&rec, &options).unwrap();
        let whole = gait.reconstruct(1.0).unwrap();
        let streamed = stream_strides(&path, &map, rate_hz, &options, 2000).unwrap();
        let stances: Vec<[usize; 2]> = gait.stances().iter().map(|p| [p.start, p.end]).collect();
        out.insert(
            name.to_string(),
            json!({
                "stances": stances,
                "gyro_offset_radps": gait.gyro_offset_radps(),
                "strides": whole.strides.iter().map(row).collect::<Vec<_>>(),
                "streamed_strides": streamed.strides.iter().map(row).collect::<Vec<_>>(),
            }),
        );
    }
    Value::Object(out)
}

/// Equal to 1e-12 (absolute below 1, relative above), with the path to the first difference.
fn assert_close(seen: &Value, want: &Value, at: &str) {
    match (seen, want) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "{at}: {a:e} where the golden strides have {b:e}"
            );
        }
        (Value::Array(a), Value::Array(b)) => {
            assert_eq!(a.len(), b.len(), "{at}: how many");
            for (k, (x, y)) in a.iter().zip(b).enumerate() {
                assert_close(x, y, &format!("{at}[{k}]"));
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            let mut keys: Vec<_> = a.keys().collect();
            keys.sort();
            let mut want_keys: Vec<_> = b.keys().collect();
            want_keys.sort();
            assert_eq!(keys, want_keys, "{at}: which");
            for k in keys {
                assert_close(&a[k], &b[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(seen, want, "{at}"),
    }
}

#[test]
fn every_stride_of_every_shared_recording_is_as_recorded() {
    let golden = fixture("golden/strides.json");
    let seen = observed();
    if std::env::var_os("GAITCAL_BLESS_STRIDES").is_some() {
        let text = serde_json::to_string(&json!({
            "made_at": "a5d09eb",
            "what": "stances [start, end) by sample; per stride start_s, end_s, sagittal dx_m, \
                     dz_m, 3-D horizontal_m, dz_m, tilt_deg x, y; default GaitOptions, S = 1, \
                     the time column's rate (gaitmap: 204.8 Hz given); streamed in chunks of 2000 samples",
            "recordings": seen,
        }))
        .unwrap();
        std::fs::write(&golden, text + "\n").unwrap();
        return;
    }
    let want: Value = serde_json::from_str(&std::fs::read_to_string(&golden).unwrap()).unwrap();
    let strides: usize = seen
        .as_object()
        .unwrap()
        .values()
        .map(|r| r["strides"].as_array().unwrap().len())
        .sum();
    assert!(strides > 300, "{strides} strides in all");
    assert_close(&seen, &want["recordings"], "recordings");
}
