//! A study of simulated walks whose gyroscope reads 5 % high: the study recovers S, every
//! recording left out is reconstructed better at the others' S than as recorded, and the S
//! saved reconstructs as the same S given by hand.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::fmt::Write as _;
use std::path::Path;

use gaitcal::recording::{ColumnMap, Format};
use gaitcal::simulate::{WalkConfig, simulate_walk};
use gaitcal::strides::{GaitOptions, RecordingFitOptions, ScaledAxes, StanceConfig};
use gaitcal::study::{StudyOptions, fit_study, read_study};

const TRUE_S: f64 = 1.05;

/// A simulated walk as a six-axis CSV and its strides as a targets file.
fn write_walk(dir: &Path, name: &str, seed: u64) {
    let walk = simulate_walk(
        &WalkConfig {
            sensitivity: TRUE_S,
            strides: 6,
            gyro_noise_dps: 0.5,
            acc_noise_mps2: 0.05,
            ..WalkConfig::default()
        },
        seed,
    )
    .unwrap();
    let rec = &walk.recording;
    let mut csv = String::from(
        "time_s,gyro_x_radps,gyro_y_radps,gyro_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2\n",
    );
    for i in 0..rec.len() {
        let (g, a) = (rec.gyro(), rec.acc());
        writeln!(
            csv,
            "{:?},{:?},{:?},{:?},{:?},{:?},{:?}",
            rec.time_s(i),
            g[0][i],
            g[1][i],
            g[2][i],
            a[0][i],
            a[1][i],
            a[2][i]
        )
        .unwrap();
    }
    std::fs::write(dir.join(format!("{name}.csv")), csv).unwrap();
    let mut targets = String::from("start_s,end_s,dx_m,dz_m\n");
    for t in &walk.strides {
        writeln!(
            targets,
            "{:?},{:?},{:?},{:?}",
            t.start_s,
            t.end_s,
            t.dx_m.unwrap(),
            t.dz_m.unwrap()
        )
        .unwrap();
    }
    std::fs::write(dir.join(format!("{name}_targets.csv")), targets).unwrap();
}

#[test]
fn a_study_of_simulated_walks_recovers_the_sensitivity_and_says_what_it_buys() {
    let dir = tempfile::tempdir().unwrap();
    let mut study = String::from("recording,targets,group\n");
    for (i, seed) in [11, 12, 13, 14].into_iter().enumerate() {
        let name = format!("walk{i}");
        write_walk(dir.path(), &name, seed);
        writeln!(study, "{name}.csv,{name}_targets.csv,day{}", i / 2).unwrap();
    }
    let path = dir.path().join("study.csv");
    std::fs::write(&path, study).unwrap();
    let rows = read_study(&path).unwrap();
    let options = StudyOptions {
        fit: RecordingFitOptions {
            gait: GaitOptions {
                scaled_axes: ScaledAxes::All,
                stance: StanceConfig {
                    gyro_dps: 2.0,
                    ..StanceConfig::GYRO
                },
                ..GaitOptions::default()
            },
            ..RecordingFitOptions::default()
        },
        map: Some(ColumnMap::of(Format::Gaitcal)),
        ..StudyOptions::default()
    };
    let report = fit_study("study.csv", &rows, &options).unwrap();
    report.ensure_converged().unwrap();
    let study = &report.rates[0].study;
    let s = study.sensitivity.unwrap();
    assert!((s / TRUE_S - 1.0).abs() < 0.01, "S = {s}");
    // Noise makes each walk's S its own: an interval over walks that holds the truth.
    let [lo, hi] = study.sensitivity_ci95.unwrap();
    assert!(lo < TRUE_S && TRUE_S < hi && hi - lo > 0.0, "{lo}–{hi}");
    // Each recording left out, and each day, is reconstructed much better at the others' S.
    for cv in [&study.leave_one_out, &study.leave_group_out] {
        let cv = cv.as_ref().unwrap();
        assert!(cv.rms_change_pct < -50.0, "{cv:?}");
    }
    assert_eq!(study.leave_group_out.as_ref().unwrap().folds, 2);
    // The in-use S to save: the study's, on the axes it scaled.
    let in_use = report.in_use().unwrap();
    assert_eq!(in_use.sensitivity, s);
    assert_eq!(in_use.scaled_axes, ScaledAxes::All);
    assert!((in_use.rate_hz - 200.0).abs() < 1e-6, "{}", in_use.rate_hz);
    // A row without anything known fails alone.
    let mut rows = rows;
    rows[1].targets = None;
    let report = fit_study("study.csv", &rows, &options).unwrap();
    let failed = &report.rates[0].recordings[1];
    assert!(
        failed.error.as_deref().unwrap().contains("needs targets"),
        "{failed:?}"
    );
    assert_eq!(report.rates[0].study.converged, 3);
    assert!(report.ensure_converged().is_err());
}
