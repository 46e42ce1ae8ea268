//! The figures of every shared real recording, per recording and pooled, with one set of
//! options: what the defaults are chosen on (`docs/accuracy.md`). Run from the repository root:
//! `cargo run --release -p gaitcal --example real_figures [-- --detector gyro --stance-dps 30]`
//! (options apply in the order given). `--pyshoe-dir DIR` reads PyShoe's trials from DIR, for
//! the variants that `scripts/pyshoe_variants.py` writes.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use gaitcal::recording::{ColumnMap, Foot, Format, Recording, read_recording};
use gaitcal::strides::{
    Gait, GaitOptions, Horizontal, Method, WindowTarget, evaluate_targets, fit_recording,
    read_targets, whole_recording_target,
};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A PyShoe trial's footfalls: (sample, x, y).
fn footfalls(path: &Path) -> Vec<(usize, f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[0].parse().unwrap(),
                c[2].parse().unwrap(),
                c[3].parse().unwrap(),
            )
        })
        .collect()
}

fn method_from_args() -> Method {
    let args: Vec<String> = std::env::args().collect();
    args.windows(2)
        .find(|w| w[0] == "--method")
        .map_or(Method::Spatial, |w| w[1].parse().unwrap())
}

fn options_from_args() -> GaitOptions {
    let mut o = GaitOptions::default();
    let args: Vec<String> = std::env::args().collect();
    for w in args.windows(2) {
        match w[0].as_str() {
            "--detector" => o.stance = w[1].parse().unwrap(),
            "--stance-dps" => o.stance.gyro_dps = w[1].parse().unwrap(),
            "--axes" => o.scaled_axes = w[1].parse().unwrap(),
            "--impact" => o.impact_step = w[1] == "on",
            "--impact-power" => o.impact_power = w[1].parse().unwrap(),
            "--gamma" => {
                o.stance.detector = gaitcal::strides::Detector::Shoe {
                    acc_sd_mps2: 0.01,
                    gyro_sd_dps: 0.1,
                    threshold: w[1].parse().unwrap(),
                }
            }
            "--min-stance-s" => o.stance.min_duration_s = w[1].parse().unwrap(),
            "--window" => o.stance.window_s = w[1].parse().unwrap(),
            "--min-swing-dps" => o.stance.min_swing_dps = w[1].parse().unwrap(),
            "--rhythm" => o.stance.rhythm = w[1] == "on",
            "--gravity-s" => o.gravity_s = w[1].parse().unwrap(),
            "--acc-noise" => o.zupt.acc_noise = w[1].parse().unwrap(),
            "--kappa" => o.zupt.acc_error_per_mps2 = w[1].parse().unwrap(),
            "--gyro-noise" => o.zupt.gyro_noise = w[1].parse::<f64>().unwrap().to_radians(),
            "--zupt-noise" => o.zupt.zupt_noise_mps = w[1].parse().unwrap(),
            "--tilt-sd" => o.zupt.tilt_sd_rad = w[1].parse::<f64>().unwrap().to_radians(),
            "--tilt" => o.tilt_correction = w[1] == "on",
            "--offset" => {
                o.gyro_offset = match w[1].as_str() {
                    "first" => gaitcal::strides::GyroOffset::FirstStance,
                    "none" => gaitcal::strides::GyroOffset::None,
                    _ => gaitcal::strides::GyroOffset::Stillness,
                }
            }
            _ => {}
        }
    }
    o
}

/// Each footfall's stance (the one within ±0.15 s, as a target's anchor search), or None; and
/// whether every stance holds exactly one footfall.
fn stances_at(gait: &Gait, ff: &[(usize, f64, f64)], rate: f64) -> (Vec<Option<usize>>, bool) {
    let tol = (0.15 * rate).round() as usize;
    let near = |p: &gaitcal::segment::StillPeriod, s: usize| {
        p.start <= s + tol && s.saturating_sub(tol) < p.end
    };
    let at = ff
        .iter()
        .map(|&(s, _, _)| gait.stances().iter().position(|p| near(p, s)))
        .collect();
    let one = gait
        .stances()
        .iter()
        .all(|p| ff.iter().filter(|&&(s, _, _)| near(p, s)).count() == 1);
    (at, one)
}

/// Every shared recording's stances against its footfalls, and the strides between gaitcal's
/// own stances (no targets) against the reference's and the peer's (PyShoe's EKF).
fn own_stances(options: &GaitOptions, pyshoe: &Path) {
    println!(
        "Stances and own-stance strides at S = 1 ({:?})",
        options.stance
    );
    println!(
        "{:<22} {:>9} {:>8} {:>6} {:>7} {:>9} {:>9} {:>10} {:>10}",
        "recording",
        "footfalls",
        "stances",
        "brief",
        "period",
        "matched",
        "MAE (cm)",
        "peer (cm)",
        "path (%)"
    );
    let mut dirs: Vec<PathBuf> = vec![
        pyshoe.to_path_buf(),
        root().join("fixtures/real/sensorconnect"),
    ];
    dirs.dedup();
    let (mut all, mut peer_all, mut ff_all, mut one_all, mut matched_all) =
        (Vec::new(), Vec::new(), 0, true, 0);
    for dir in dirs {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| {
                p.extension().is_some_and(|e| e == "csv") && !p.to_string_lossy().contains('_')
                    || p.to_string_lossy().ends_with("_31.csv")
                    || p.to_string_lossy().ends_with("_35.csv")
            })
            .collect();
        files.sort();
        for t in files {
            let stem = t.file_stem().unwrap().to_string_lossy().to_string();
            let rec = read_recording(&t, &ColumnMap::of(Format::Pyshoe), None).unwrap();
            let gait = Gait::new(&rec, options).unwrap();
            let ff = footfalls(&t.with_file_name(format!("{stem}_footfalls.csv")));
            let (at, one) = stances_at(&gait, &ff, rec.rate_hz());
            let r = gait.reconstruct(1.0).unwrap();
            let vicon = !stem.starts_with("Sensor");
            let (mut err, mut peer) = (Vec::new(), Vec::new());
            let text = std::fs::read_to_string(&t).unwrap();
            let rows: Vec<Vec<f64>> = text
                .lines()
                .skip(1)
                .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
                .collect();
            let (px, py) = if vicon { (9, 10) } else { (7, 8) };
            let mut path_ref = 0.0;
            let mut path_own = 0.0;
            for j in 0..ff.len().saturating_sub(1) {
                let truth = (ff[j + 1].1 - ff[j].1).hypot(ff[j + 1].2 - ff[j].2);
                path_ref += truth;
                if let (Some(a), Some(b)) = (at[j], at[j + 1])
                    && b == a + 1
                {
                    let own = r.strides[a].spatial.horizontal_m;
                    path_own += own;
                    err.push(own - truth);
                    let (p, q) = (&rows[ff[j].0], &rows[ff[j + 1].0]);
                    peer.push((q[px] - p[px]).hypot(q[py] - p[py]) - truth);
                }
            }
            let brief = gait.brief_stances();
            println!(
                "{:<22} {:>9} {:>8} {:>6} {:>7} {:>9} {:>9.2} {:>10.2} {:>+10.2}{}",
                stem,
                ff.len(),
                gait.stances().len(),
                brief,
                gait.period_s().map_or("-".into(), |p| format!("{p:.2}")),
                format!("{}/{}", err.len(), ff.len() - 1),
                mean_abs(&err).unwrap_or(f64::NAN) * 100.0,
                mean_abs(&peer).unwrap_or(f64::NAN) * 100.0,
                (path_own / path_ref - 1.0) * 100.0,
                if one && gait.stances().len() == ff.len() {
                    ""
                } else {
                    "  <- not one stance per footfall"
                }
            );
            ff_all += ff.len();
            matched_all += err.len();
            one_all &= one && gait.stances().len() == ff.len();
            if vicon {
                all.extend(err);
                peer_all.extend(peer);
            }
        }
    }
    println!(
        "PyShoe pooled: {} strides matched, MAE {:.2} cm, PyShoe's EKF {:.2} cm; all: {matched_all} strides matched of {ff_all} footfalls; one stance per footfall everywhere: {one_all}\n",
        all.len(),
        mean_abs(&all).unwrap() * 100.0,
        mean_abs(&peer_all).unwrap() * 100.0
    );
}

fn main() {
    let options = options_from_args();
    let method = method_from_args();
    let args: Vec<String> = std::env::args().collect();
    let pyshoe = args
        .windows(2)
        .find(|w| w[0] == "--pyshoe-dir")
        .map_or_else(
            || root().join("fixtures/real/pyshoe"),
            |w| PathBuf::from(&w[1]),
        );
    let mut trials: Vec<PathBuf> = std::fs::read_dir(&pyshoe)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| {
            p.extension().is_some_and(|e| e == "csv")
                && !p.to_string_lossy().contains("footfalls")
                && !p.to_string_lossy().contains("_targets")
        })
        .collect();
    trials.sort();
    own_stances(&options, &pyshoe);
    if std::env::args().any(|a| a == "--stances-only") {
        return;
    }
    let (mut all_err, mut all_dz, mut missed_total, mut ff_total) = (Vec::new(), Vec::new(), 0, 0);
    let mut all_peer = Vec::new();
    println!("PyShoe VICON trials ({:?})", options.stance);
    println!(
        "{:<22} {:>7} {:>8} {:>10} {:>10} {:>8} {:>9} {:>8} {:>8}",
        "trial",
        "strides",
        "missed",
        "MAE (cm)",
        "bias (cm)",
        "SD (cm)",
        "|dz| (cm)",
        "S fit",
        "peer MAE"
    );
    for t in &trials {
        let rec = read_recording(t, &ColumnMap::of(Format::Pyshoe), None).unwrap();
        let mut gait = Gait::new(&rec, &options).unwrap();
        if std::env::args().any(|a| a == "--correct-accel") {
            let c = gait.accel_correction();
            eprintln!("{:?} {:?} {:?}", c.model, c.offset_mps2, c.gain);
            gait = Gait::new(&rec.with_acc_corrected(c.offset_mps2, c.gain), &options).unwrap();
        }
        let ff = footfalls(&t.with_file_name(format!(
            "{}_footfalls.csv",
            t.file_stem().unwrap().to_string_lossy()
        )));
        // A footfall is found when a stance lies within ±0.15 s of it (the anchor search of a target).
        let tol = (0.15 * rec.rate_hz()).round() as usize;
        let missed = ff
            .iter()
            .filter(|(s, _, _)| {
                !gait
                    .stances()
                    .iter()
                    .any(|p| p.start <= s + tol && s.saturating_sub(tol) < p.end)
            })
            .count();
        let targets: Vec<WindowTarget> = ff
            .windows(2)
            .map(|w| WindowTarget {
                start_s: rec.time_s(w[0].0),
                end_s: rec.time_s(w[1].0),
                dx_m: Some((w[1].1 - w[0].1).hypot(w[1].2 - w[0].2)),
                dz_m: None,
                horizontal: Horizontal::Net,
            })
            .collect();
        let r = evaluate_targets(&gait, &targets, method, 1.0).unwrap();
        let err: Vec<f64> = r.iter().map(|t| t.error_dx_m.unwrap()).collect();
        let dz: Vec<f64> = r.iter().map(|t| t.dz_m.abs()).collect();
        let fit = fit_recording(&gait, &targets, method, (0.8, 1.2)).unwrap();
        // The peer: PyShoe's EKF positions at the same footfalls.
        let peer = peer_errors(t, &ff);
        println!(
            "{:<22} {:>7} {:>8} {:>10.2} {:>10.2} {:>8.2} {:>9.2} {:>8.4} {:>8.2}",
            t.file_stem().unwrap().to_string_lossy(),
            targets.len(),
            format!("{missed}/{}", ff.len()),
            mean_abs(&err).unwrap() * 100.0,
            mean(&err) * 100.0,
            mean_sd(&err).1.unwrap() * 100.0,
            mean(&dz) * 100.0,
            fit.sensitivity,
            mean_abs(&peer).unwrap() * 100.0,
        );
        all_peer.extend(peer);
        all_err.extend(err);
        all_dz.extend(dz);
        missed_total += missed;
        ff_total += ff.len();
    }
    println!(
        "{:<22} {:>7} {:>8} {:>10.2} {:>10.2} {:>8} {:>9.2} {:>8} {:>8.2}",
        "pooled",
        all_err.len(),
        format!("{missed_total}/{ff_total}"),
        mean_abs(&all_err).unwrap() * 100.0,
        mean(&all_err) * 100.0,
        "",
        mean(&all_dz) * 100.0,
        "",
        mean_abs(&all_peer).unwrap() * 100.0
    );
    let (walk_err, walk_dz) = gaitmap(&options, method);
    let level_dz: Vec<f64> = all_dz.iter().chain(&walk_dz).map(|d| d.abs()).collect();
    all_err.extend(walk_err);
    println!(
        "\nall {} strides with motion capture (PyShoe and the level walk): stride MAE {:.2} cm, \
         mean |dz| {:.2} cm",
        all_err.len(),
        mean_abs(&all_err).unwrap() * 100.0,
        mean(&level_dz) * 100.0
    );
}

fn peer_errors(trial: &Path, ff: &[(usize, f64, f64)]) -> Vec<f64> {
    let text = std::fs::read_to_string(trial).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|c| c.parse().unwrap()).collect())
        .collect();
    ff.windows(2)
        .map(|w| {
            let (a, b) = (&rows[w[0].0], &rows[w[1].0]);
            let est = (b[9] - a[9]).hypot(b[10] - a[10]);
            est - (w[1].1 - w[0].1).hypot(w[1].2 - w[0].2)
        })
        .collect()
}

/// The gaitmap figures; the level walk's stride errors and heights (m), both feet.
fn gaitmap(options: &GaitOptions, method: Method) -> (Vec<f64>, Vec<f64>) {
    let g = root().join("fixtures/real/gaitmap");
    println!("\ngaitmap");
    let (mut walk_err, mut walk_dz) = (Vec::new(), Vec::new());
    for (foot, name) in [(Foot::Left, "left"), (Foot::Right, "right")] {
        let rec = read_recording(
            &g.join("stair_up_instep.csv"),
            &ColumnMap::of(Format::Gaitmap(foot)),
            None,
        )
        .unwrap();
        let gait = Gait::new(&rec, options).unwrap();
        let climb = evaluate_targets(
            &gait,
            &[whole_recording_target(&gait, None, Some(4.205))],
            method,
            1.0,
        )
        .unwrap()[0]
            .dz_m;
        println!(
            "  stairs {name}: climb {climb:.3} m ({:+.1} %)",
            (climb / 4.205 - 1.0) * 100.0
        );
        let walk: Recording = read_recording(
            &g.join("level_walk_lateral.csv"),
            &ColumnMap::of(Format::Gaitmap(foot)),
            Some(204.8),
        )
        .unwrap();
        let gait = Gait::new(&walk, options).unwrap();
        let targets = read_targets(&g.join(format!("level_walk_targets_{name}.csv"))).unwrap();
        let res = evaluate_targets(&gait, &targets, method, 1.0).unwrap();
        let err: Vec<f64> = res.iter().map(|t| t.error_dx_m.unwrap()).collect();
        let dz: Vec<f64> = res.iter().map(|t| t.dz_m).collect();
        let sd = mean_sd(&dz).1.unwrap();
        println!(
            "  walk {name}: stride MAE {:.2} cm, height SD {:.2} cm",
            mean_abs(&err).unwrap() * 100.0,
            sd * 100.0
        );
        walk_err.extend(err);
        walk_dz.extend(dz);
    }
    (walk_err, walk_dz)
}

/// The mean absolute value (the test's own, apart from the crate's).
fn mean_abs(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().map(|v| v.abs()).sum::<f64>() / x.len() as f64)
}

/// The mean and the sample SD (n − 1).
fn mean_sd(x: &[f64]) -> (Option<f64>, Option<f64>) {
    if x.is_empty() {
        return (None, None);
    }
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let sd = (x.len() > 1)
        .then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt());
    (Some(m), sd)
}

/// The arithmetic mean.
fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}
