//! One stance per footfall on every shared foot-IMU recording, with one set of defaults: the
//! PyShoe IMU on two days (walking, side-steps, fast and brisk walking with brief stances) and
//! the LLIO authors' tilted 3DM-GX5-25 walking and running (`fixtures/real/pyshoe`,
//! `fixtures/real/sensorconnect`, MIT). The strides between gaitcal's own stances, with no
//! targets, against the footfalls' reference and against PyShoe's EKF on the same strides. The
//! figures are docs/accuracy.md's (`cargo run --release -p gaitcal --example real_figures`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use gaitcal::recording::{ColumnMap, Foot, Format, read_recording};
use gaitcal::strides::{Gait, GaitOptions, Method, StanceConfig};

fn fixture(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(p)
}

const RECORDINGS: [&str; 10] = [
    "pyshoe/2017-11-22-11-22-03",
    "pyshoe/2017-11-22-11-26-46",
    "pyshoe/2017-11-22-11-28-39",
    "pyshoe/2017-11-22-11-30-14",
    "pyshoe/2017-11-22-11-40-44",
    "pyshoe/2017-11-22-11-48-35",
    "pyshoe/2017-11-27-11-13-10",
    "pyshoe/2017-11-27-11-25-12",
    "sensorconnect/SensorConnectData_31",
    "sensorconnect/SensorConnectData_35",
];

/// The CSV's numeric rows.
fn rows(path: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect()
}

struct Seen {
    /// Footfalls, and those whose stance holds no other footfall.
    footfalls: usize,
    one_to_one: bool,
    /// Own-stance stride errors (m) and PyShoe's EKF's on the same strides.
    errors: Vec<f64>,
    peer: Vec<f64>,
    /// The own strides' path over the reference's, less one.
    path_error: f64,
    brief: usize,
}

fn seen(name: &str, options: &GaitOptions) -> Seen {
    let path = fixture(&format!("{name}.csv"));
    let rec = read_recording(&path, &ColumnMap::of(Format::Pyshoe), None).unwrap();
    let gait = Gait::new(&rec, options).unwrap();
    let ff: Vec<(usize, f64, f64)> = rows(&fixture(&format!("{name}_footfalls.csv")))
        .iter()
        .map(|r| (r[0] as usize, r[2], r[3]))
        .collect();
    let tol = (0.15 * rec.rate_hz()).round() as usize;
    let near = |p: &gaitcal::segment::StillPeriod, s: usize| {
        p.start <= s + tol && s.saturating_sub(tol) < p.end
    };
    let at: Vec<Option<usize>> = ff
        .iter()
        .map(|&(s, _, _)| gait.stances().iter().position(|p| near(p, s)))
        .collect();
    let one_to_one = gait.stances().len() == ff.len()
        && gait
            .stances()
            .iter()
            .all(|p| ff.iter().filter(|&&(s, _, _)| near(p, s)).count() == 1);
    let strides = gait.reconstruct(1.0).unwrap().strides;
    let data = rows(&path);
    // PyShoe's EKF positions: columns 9-10 beside VICON's, 7-8 in the LLIO files.
    let peer_x = if name.starts_with("pyshoe") { 9 } else { 7 };
    let (mut errors, mut peer, mut own_m, mut ref_m) = (Vec::new(), Vec::new(), 0.0, 0.0);
    for (j, w) in ff.windows(2).enumerate() {
        let truth = (w[1].1 - w[0].1).hypot(w[1].2 - w[0].2);
        ref_m += truth;
        if let (Some(a), Some(b)) = (at[j], at[j + 1])
            && b == a + 1
        {
            let own = strides[a].spatial.horizontal_m;
            own_m += own;
            errors.push(own - truth);
            let (p, q) = (&data[w[0].0], &data[w[1].0]);
            peer.push((q[peer_x] - p[peer_x]).hypot(q[peer_x + 1] - p[peer_x + 1]) - truth);
        }
    }
    Seen {
        footfalls: ff.len(),
        one_to_one,
        errors,
        peer,
        path_error: own_m / ref_m - 1.0,
        brief: gait.brief_stances(),
    }
}

/// Every footfall of every shared recording has its own stance, and every stride its own
/// row; the pooled own-stance stride error on the PyShoe trials is under PyShoe's EKF's on the
/// same strides (3.05 against 3.59 cm); the run walks within 3 % of its path and the hallway walk
/// within 2 %.
#[test]
fn every_footfall_of_every_gait_and_imu_has_one_stance() {
    let (mut errors, mut peer, mut brief) = (Vec::new(), Vec::new(), 0);
    for name in RECORDINGS {
        let s = seen(name, &GaitOptions::default());
        eprintln!(
            "{name}: {} footfalls, one to one {}, {} brief stances, {} strides matched, MAE {:.2} cm (PyShoe {:.2}), path {:+.2} %",
            s.footfalls,
            s.one_to_one,
            s.brief,
            s.errors.len(),
            mean_abs(&s.errors).unwrap() * 100.0,
            mean_abs(&s.peer).unwrap() * 100.0,
            s.path_error * 100.0
        );
        assert!(s.one_to_one, "{name}");
        assert_eq!(s.errors.len(), s.footfalls - 1, "{name}");
        brief += s.brief;
        if name.starts_with("pyshoe") {
            errors.extend(s.errors);
            peer.extend(s.peer);
        } else if name.ends_with("_35") {
            assert!(s.path_error.abs() < 0.03, "{name}: {}", s.path_error);
        } else {
            assert!(s.path_error.abs() < 0.02, "{name}: {}", s.path_error);
        }
    }
    let (own, theirs) = (mean_abs(&errors).unwrap(), mean_abs(&peer).unwrap());
    eprintln!(
        "PyShoe pooled: {} strides, own stances {:.2} cm, PyShoe's EKF {:.2} cm; {brief} brief stances",
        errors.len(),
        own * 100.0,
        theirs * 100.0
    );
    assert_eq!(errors.len(), 231);
    assert!(own < theirs, "{own} vs {theirs}");
    assert!(brief >= 40, "{brief}");
}

/// Without the rhythm the fixed test loses most footfalls of the brisk walk and the run
/// (12 of 43 and 13 of 29 found, as the issue measured), so the test above can fail.
#[test]
fn without_the_rhythm_the_brisk_walk_and_the_run_lose_their_footfalls() {
    let options = GaitOptions {
        stance: StanceConfig {
            rhythm: false,
            ..StanceConfig::SHOE
        },
        ..GaitOptions::default()
    };
    for name in [
        "pyshoe/2017-11-27-11-25-12",
        "sensorconnect/SensorConnectData_35",
    ] {
        let s = seen(name, &options);
        assert!(!s.one_to_one && s.errors.len() < s.footfalls / 2, "{name}");
        assert_eq!(s.brief, 0);
    }
}

/// The gaitmap recordings (NilsPod, instep and lateral) have no brief stance: their stances
/// are the fixed test's, as before the rhythm.
#[test]
fn the_gaitmap_stances_are_the_fixed_tests() {
    let g = fixture("gaitmap");
    for foot in [Foot::Left, Foot::Right] {
        for (file, rate) in [
            ("stair_up_instep.csv", None),
            ("level_walk_lateral.csv", Some(204.8)),
        ] {
            let rec =
                read_recording(&g.join(file), &ColumnMap::of(Format::Gaitmap(foot)), rate).unwrap();
            let with = Gait::new(&rec, &GaitOptions::default()).unwrap();
            let options = GaitOptions {
                stance: StanceConfig {
                    rhythm: false,
                    ..StanceConfig::SHOE
                },
                ..GaitOptions::default()
            };
            let without = Gait::new(&rec, &options).unwrap();
            assert_eq!(with.brief_stances(), 0, "{file} {foot:?}");
            assert_eq!(with.stances(), without.stances(), "{file} {foot:?}");
            assert!(with.period_s().is_some(), "{file} {foot:?}");
        }
    }
}

/// A stride across a missed stance is flagged and never plausible: with the fixed test alone,
/// the brisk walk's strides that span two or three footfalls are flagged (and warned about);
/// with the defaults no stride of any shared recording is.
#[test]
fn a_stride_across_a_missed_stance_is_flagged() {
    let report = |name: &str, rhythm: bool| {
        let rec = read_recording(
            &fixture(&format!("{name}.csv")),
            &ColumnMap::of(Format::Pyshoe),
            None,
        )
        .unwrap();
        let options = GaitOptions {
            stance: StanceConfig {
                rhythm,
                ..StanceConfig::SHOE
            },
            ..GaitOptions::default()
        };
        gaitcal::stairs::climb_recording(
            &rec,
            &options,
            1.0,
            None,
            false,
            gaitcal::strides::Method::Spatial,
        )
        .unwrap()
    };
    for name in RECORDINGS {
        let r = report(name, true);
        assert_eq!(r.missed_stance_strides, 0, "{name}");
        assert!(r.spatial.strides.iter().all(|s| s.plausible), "{name}");
        assert!(
            !r.warnings.iter().any(|w| w.contains("stance missed")),
            "{name}"
        );
    }
    let r = report("pyshoe/2017-11-27-11-13-10", false);
    let flagged: Vec<_> = r
        .spatial
        .strides
        .iter()
        .filter(|s| s.missed_stance)
        .collect();
    eprintln!(
        "fixed test alone: {} of {} strides flagged",
        flagged.len(),
        r.spatial.strides.len()
    );
    assert!(!flagged.is_empty() && flagged.iter().all(|s| !s.plausible));
    assert_eq!(flagged.len(), r.missed_stance_strides);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("a stance missed here")),
        "{:?}",
        r.warnings
    );
}

/// A fit refuses a target across a stride that spans a missed stance, naming both, unless told
/// to allow it: the fixed test alone misses most stances of the 2017-11-27 walk, and the
/// distance walked (one target over every stride) then spans strides two and three footfalls
/// long; with the rhythm's stances the same target fits.
#[test]
fn a_target_across_a_missed_stance_is_refused() {
    let rec = read_recording(
        &fixture("pyshoe/2017-11-27-11-13-10.csv"),
        &ColumnMap::of(Format::Pyshoe),
        None,
    )
    .unwrap();
    let fit = |rhythm: bool, allow: bool| {
        let options = GaitOptions {
            stance: StanceConfig {
                rhythm,
                ..StanceConfig::SHOE
            },
            allow_missed_stances: allow,
            ..GaitOptions::default()
        };
        let gait = Gait::new(&rec, &options).unwrap();
        let target = gaitcal::strides::whole_recording_target(&gait, Some(22.0), None);
        gaitcal::strides::fit_recording(&gait, &[target], Method::Spatial, (0.8, 1.2))
    };
    let e = fit(false, false).unwrap_err().to_string();
    assert!(
        e.contains("spans stride") && e.contains("a stance was missed there"),
        "{e}"
    );
    assert!(fit(false, true).is_ok());
    assert!(fit(true, false).is_ok());
}

/// A recording that starts and ends mid-walk (the brisk walk from 0.3 s after its first
/// footfall to 0.3 s after its last but one): the brief stances before the first stance the
/// fixed test finds, and after its last, are found too, one per footfall; read in chunks, the
/// same stances and strides.
#[test]
fn a_recording_cut_mid_walk_has_a_stance_per_footfall_and_streams_the_same() {
    let name = "pyshoe/2017-11-27-11-25-12";
    let path = fixture(&format!("{name}.csv"));
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let ff: Vec<usize> = rows(&fixture(&format!("{name}_footfalls.csv")))
        .iter()
        .map(|r| r[0] as usize)
        .collect();
    let (from, to) = (ff[0] + 60, ff[ff.len() - 2] + 60);
    let dir = tempfile::tempdir().unwrap();
    let cut = dir.path().join("cut.csv");
    let body: Vec<&str> = lines[1 + from..1 + to].to_vec();
    std::fs::write(&cut, format!("{}\n{}\n", lines[0], body.join("\n"))).unwrap();
    let inside: Vec<usize> = ff
        .iter()
        .filter(|&&s| s > from && s < to)
        .map(|s| s - from)
        .collect();
    let map = ColumnMap::of(Format::Pyshoe);
    // The rate given, as a chunked read needs it (the time column is checked against it).
    let rate = read_recording(&cut, &map, None).unwrap().rate_hz();
    let rec = read_recording(&cut, &map, Some(rate)).unwrap();
    let gait = Gait::new(&rec, &GaitOptions::default()).unwrap();
    let tol = (0.15 * rec.rate_hz()).round() as usize;
    let found = inside
        .iter()
        .filter(|&&s| {
            gait.stances()
                .iter()
                .any(|p| p.start <= s + tol && s.saturating_sub(tol) < p.end)
        })
        .count();
    assert_eq!((gait.stances().len(), found), (inside.len(), inside.len()));
    let streamed = gaitcal::strides::stream_strides(
        &cut,
        &map,
        Some(rec.rate_hz()),
        &GaitOptions::default(),
        1024,
    )
    .unwrap();
    assert_eq!(streamed.stance_intervals, gait.stance_intervals());
    assert_eq!(streamed.strides, gait.reconstruct(1.0).unwrap().strides);
}

/// The mean absolute value (the test's own, apart from the crate's).
fn mean_abs(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().map(|v| v.abs()).sum::<f64>() / x.len() as f64)
}
