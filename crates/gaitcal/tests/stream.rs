//! A recording read in chunks gives the in-memory path's stances, offset and strides, bit for
//! bit, on the shared PyShoe trials and on a long simulated walk written as CSV.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::path::{Path, PathBuf};

use gaitcal::recording::{ColumnMap, Format, read_recording};
use gaitcal::simulate::{WalkConfig, simulate_walk};
use gaitcal::strides::{
    Gait, GaitOptions, Method, RecordingFitOptions, ScaledAxes, StanceConfig, StreamedStrides,
    calibrate_recording, read_targets, stream_fit, stream_strides,
};

fn fixture(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(p)
}

/// The in-memory path and the chunked one agree exactly.
fn assert_streams_as_in_memory(
    path: &Path,
    map: &ColumnMap,
    rate: f64,
    chunk: usize,
) -> StreamedStrides {
    let options = GaitOptions::default();
    let rec = read_recording(path, map, Some(rate)).unwrap();
    let gait = Gait::new(&rec, &options).unwrap();
    let whole = gait.reconstruct(1.0).unwrap();
    let streamed = stream_strides(path, map, Some(rate), &options, chunk).unwrap();
    assert!(streamed.chunks > 2, "{} chunks", streamed.chunks);
    assert_eq!(streamed.samples, rec.len());
    assert_eq!(streamed.stances, gait.stances().len());
    assert_eq!(streamed.gyro_offset_radps, gait.gyro_offset_radps());
    assert_eq!(streamed.warnings, gait.warnings(), "{}", path.display());
    assert_eq!(streamed.strides.len(), whole.strides.len());
    for (k, (a, b)) in streamed.strides.iter().zip(&whole.strides).enumerate() {
        assert_eq!(a, b, "{}: stride {k}", path.display());
    }
    streamed
}

#[test]
fn the_pyshoe_trials_stream_as_read_whole() {
    for trial in [
        "2017-11-22-11-22-03",
        "2017-11-22-11-26-46",
        "2017-11-22-11-28-39",
        "2017-11-22-11-30-14",
        "2017-11-22-11-40-44",
        "2017-11-22-11-48-35",
        // Brisk walks whose stances are mostly brief, found from the gait's rhythm: the
        // gaps that hide them are read again, with the same statistic.
        "2017-11-27-11-13-10",
        "2017-11-27-11-25-12",
        "../sensorconnect/SensorConnectData_35",
    ] {
        let path = fixture(&format!("real/pyshoe/{trial}.csv"));
        // The time column says about 200 Hz (jittered host stamps); the rate is given here, as a
        // chunked read needs it, and the time column is checked against it chunk by chunk.
        let rate = read_recording(&path, &ColumnMap::of(Format::Pyshoe), None)
            .unwrap()
            .rate_hz();
        let s = assert_streams_as_in_memory(&path, &ColumnMap::of(Format::Pyshoe), rate, 1024);
        assert!(
            s.strides.len() >= 15,
            "{trial}: {} strides",
            s.strides.len()
        );
    }
}

/// The warnings that sum over the whole recording (the pitch axis, clipping) are the same read
/// in chunks: a trial whose gyroscope is clamped to ±250 deg/s clips on two axes either way.
#[test]
fn a_clipping_gyroscope_is_said_to_clip_in_chunks_too() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("clipped.csv");
    let text = std::fs::read_to_string(fixture("real/pyshoe/2017-11-22-11-30-14.csv")).unwrap();
    let range = 250.0_f64.to_radians();
    let clamped: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, line)| {
            if i == 0 {
                return line.to_string();
            }
            let mut cells: Vec<String> = line.split(',').map(String::from).collect();
            for cell in &mut cells[4..7] {
                *cell = cell
                    .parse::<f64>()
                    .unwrap()
                    .clamp(-range, range)
                    .to_string();
            }
            cells.join(",")
        })
        .collect();
    std::fs::write(&path, clamped.join("\n")).unwrap();
    let map = ColumnMap::of(Format::Pyshoe);
    let rate = read_recording(&path, &map, None).unwrap().rate_hz();
    let s = assert_streams_as_in_memory(&path, &map, rate, 1024);
    let clips = s.warnings.iter().filter(|w| w.contains("clips")).count();
    assert!(clips >= 2, "{:?}", s.warnings);
}

/// A logger stopped mid-row: the last line, cut off, is left out with a warning, read whole
/// or in chunks alike.
#[test]
fn a_last_line_cut_off_is_left_out_in_chunks_as_read_whole() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cut.csv");
    let text = std::fs::read_to_string(fixture("real/pyshoe/2017-11-22-11-22-03.csv")).unwrap();
    std::fs::write(&path, &text[..text.len() - 40]).unwrap();
    let map = ColumnMap::of(Format::Pyshoe);
    let rec = read_recording(&path, &map, None).unwrap();
    let whole =
        read_recording(&fixture("real/pyshoe/2017-11-22-11-22-03.csv"), &map, None).unwrap();
    assert_eq!(rec.len() + 1, whole.len());
    let s = assert_streams_as_in_memory(&path, &map, rec.rate_hz(), 1024);
    assert!(
        s.warnings[0].contains("cut.csv:6491: the last line is cut off (8 of 11 fields"),
        "{:?}",
        s.warnings
    );
}

#[test]
fn a_long_walk_streams_as_read_whole_whatever_the_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("walk.csv");
    std::fs::write(&path, walk_text(120, false, false, &[])).unwrap();
    let map = ColumnMap::of(Format::Gaitcal);
    for chunk in [1024, 3000, 10_000] {
        let s = assert_streams_as_in_memory(&path, &map, 200.0, chunk);
        assert_eq!(s.strides.len(), 120);
    }
}

#[test]
fn a_fault_in_a_later_chunk_names_the_files_own_line() {
    let path = fixture("real/pyshoe/2017-11-22-11-22-03.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // Line 5001 of the file (a data row in the fifth chunk of 1,024).
    let cells: Vec<&str> = lines[5000].split(',').collect();
    let mut bad = cells.iter().map(|c| c.to_string()).collect::<Vec<_>>();
    bad[4] = "abc".into();
    lines[5000] = bad.join(",");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.csv");
    std::fs::write(&p, lines.join("\n")).unwrap();
    let e = stream_strides(
        &p,
        &ColumnMap::of(Format::Pyshoe),
        Some(200.0),
        &GaitOptions::default(),
        1024,
    )
    .unwrap_err();
    let at = e.location().unwrap();
    assert_eq!((at.line, at.column), (Some(5001), Some(5)), "{e}");
}

#[test]
fn a_fit_in_chunks_is_the_fit_read_whole() {
    let map = ColumnMap::of(Format::Pyshoe);
    for (trial, method, axes) in [
        ("2017-11-22-11-22-03", Method::Spatial, ScaledAxes::Pitch),
        ("2017-11-22-11-30-14", Method::Spatial, ScaledAxes::All),
        ("2017-11-22-11-48-35", Method::Smoothed, ScaledAxes::Pitch),
        ("2017-11-22-11-26-46", Method::Sagittal, ScaledAxes::Pitch),
    ] {
        let path = fixture(&format!("real/pyshoe/{trial}.csv"));
        let targets = read_targets(&fixture(&format!("real/pyshoe/{trial}_targets.csv"))).unwrap();
        let rate = read_recording(&path, &map, None).unwrap().rate_hz();
        let options = RecordingFitOptions {
            method,
            gait: GaitOptions {
                scaled_axes: axes,
                ..GaitOptions::default()
            },
            ..RecordingFitOptions::default()
        };
        let rec = read_recording(&path, &map, Some(rate)).unwrap();
        let whole = calibrate_recording(&rec, &targets, &options).unwrap();
        let chunked = stream_fit(&path, &map, Some(rate), &targets, &options, 1024).unwrap();
        assert_eq!(chunked, whole, "{trial} {method:?}");
        assert!(
            whole.targets.len() >= 15 && whole.sensitivity_ci95.is_some(),
            "{trial}"
        );
    }
    // A whole-recording total needs every stride: refused, saying so.
    let path = fixture("real/pyshoe/2017-11-22-11-22-03.csv");
    let options = RecordingFitOptions {
        total_distance_m: Some(27.0),
        ..RecordingFitOptions::default()
    };
    let e = stream_fit(&path, &map, None, &[], &options, 1024).unwrap_err();
    assert!(
        e.to_string()
            .contains(&format!("over targets ({}) only", gaitcal::Hint::Targets)),
        "{e}"
    );
}

/// A simulated walk's CSV text (with turns and noise), with comment and blank lines, CRLF line
/// ends or a BOM as asked.
fn walk_text(strides: usize, crlf: bool, bom: bool, comments: &[usize]) -> String {
    let walk = simulate_walk(
        &WalkConfig {
            strides,
            turn_deg: 4.0,
            gyro_noise_dps: 0.4,
            acc_noise_mps2: 0.03,
            ..WalkConfig::default()
        },
        7,
    )
    .unwrap();
    let (g, a) = (walk.recording.gyro(), walk.recording.acc());
    let end = if crlf { "\r\n" } else { "\n" };
    let mut out = String::from(if bom { "\u{feff}" } else { "" });
    out += &format!(
        "# a walk{end}gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_mps2,acc_y_mps2,acc_z_mps2{end}"
    );
    for i in 0..walk.recording.len() {
        if comments.contains(&i) {
            out += &format!("# a note{end}{end}");
        }
        let d = |v: f64| v.to_degrees();
        out += &format!(
            "{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}{end}",
            d(g[0][i]),
            d(g[1][i]),
            d(g[2][i]),
            a[0][i],
            a[1][i],
            a[2][i]
        );
    }
    out
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 24, ..Default::default() })]

    /// Whatever the framing (comments, blank lines, CRLF, a BOM), the chunk size and a fault
    /// anywhere, the chunked read gives what the whole read gives: the same strides, or an
    /// error at the same line.
    #[test]
    fn chunks_read_as_the_whole_file(
        chunk in 1024usize..3000,
        crlf in proptest::prelude::any::<bool>(),
        bom in proptest::prelude::any::<bool>(),
        comments in proptest::collection::vec(0usize..5000, 0..4),
        fault in proptest::option::of((0usize..5000, 0usize..6)),
    ) {
        let mut text = walk_text(12, crlf, bom, &comments);
        if let Some((row, col)) = fault {
            let mut lines: Vec<String> = text.split_inclusive('\n').map(String::from).collect();
            let data: Vec<usize> = (0..lines.len())
                .filter(|&k| lines[k].starts_with(|c: char| c == '-' || c.is_ascii_digit()))
                .collect();
            let k = data[row % data.len()];
            let mut cells: Vec<String> = lines[k].split(',').map(String::from).collect();
            cells[col] = "1e400".into();
            lines[k] = cells.join(",");
            if !lines[k].ends_with('\n') {
                lines[k].push('\n');
            }
            text = lines.concat();
        }
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("walk.csv");
        std::fs::write(&path, &text).unwrap();
        let map = ColumnMap::of(Format::Gaitcal);
        let options = GaitOptions::default();
        let whole = read_recording(&path, &map, Some(200.0))
            .and_then(|r| Gait::new(&r, &options)?.reconstruct(1.0));
        let chunked = stream_strides(&path, &map, Some(200.0), &options, chunk);
        match (whole, chunked) {
            (Ok(w), Ok(c)) => proptest::prop_assert_eq!(w.strides, c.strides),
            (Err(w), Err(c)) => proptest::prop_assert_eq!(
                w.location().and_then(|l| l.line),
                c.location().and_then(|l| l.line),
                "{} / {}", w, c
            ),
            (w, c) => proptest::prop_assert!(false, "{:?} / {:?}", w.map(|_| ()), c.map(|_| ())),
        }
    }
}

#[test]
fn a_stretch_with_no_stance_is_flagged_as_no_stride_a_foot_can_make() {
    // The gyroscope detector's test at 10 deg/s finds no stance in the fast walk's motion: one
    // "stride" of 40 s and 28 m, from the standing start (its two pieces joined) to the end.
    // The gait's rhythm finds the stances hidden in it.
    let path = fixture("real/pyshoe/2017-11-22-11-30-14.csv");
    let strict = |rhythm| GaitOptions {
        stance: StanceConfig {
            gyro_dps: 10.0,
            rhythm,
            ..StanceConfig::GYRO
        },
        ..GaitOptions::default()
    };
    let found = stream_strides(
        &path,
        &ColumnMap::of(Format::Pyshoe),
        None,
        &strict(true),
        4096,
    )
    .unwrap();
    // One footfall right after the standing start stays hidden (its gap is under 1.25 stride
    // periods), and the first stride, twice its neighbours, is flagged for it.
    assert_eq!((found.stances, found.implausible_strides), (37, 1));
    assert!(
        found
            .warnings
            .iter()
            .any(|w| w.contains("stride 1 (2.01–4.02 s, 2.01 s): a stance missed here")),
        "{:?}",
        found.warnings
    );
    let options = strict(false);
    let s = stream_strides(&path, &ColumnMap::of(Format::Pyshoe), None, &options, 4096).unwrap();
    assert_eq!((s.strides.len(), s.implausible_strides), (1, 1));
    assert!(
        s.warnings
            .iter()
            .any(|w| w.contains("stride 1 (2.01–42.34 s")),
        "{:?}",
        s.warnings
    );
    let csv = s.to_csv();
    assert_eq!(
        csv.lines().filter(|l| l.ends_with(",false")).count(),
        1,
        "{csv}"
    );
    let plain = stream_strides(
        &path,
        &ColumnMap::of(Format::Pyshoe),
        None,
        &GaitOptions::default(),
        4096,
    )
    .unwrap();
    assert_eq!(plain.implausible_strides, 0);
}
