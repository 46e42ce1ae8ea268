//! `gaitcal fit --study` on the eight shared PyShoe trials: the paper's Table 2 over
//! recordings, both cross-validations, failed rows, and the in-use S saved and applied.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod common;
use common::{gaitcal, root};

use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let (code, out, err) = gaitcal(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap()
}

const STUDY: &str = "fixtures/real/pyshoe/study.csv";
const PYSHOE: &str = "fixtures/real/pyshoe";

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The study's S is the mean of the recordings' own fits (each equal to `fit` of that
/// recording alone), with the SD and the Student-t interval over recordings; each recording
/// left out is evaluated at the mean of the others, each day at the mean of the other day's.
#[test]
fn a_study_is_the_papers_table_over_recordings_with_both_cross_validations() {
    let r = json(&["fit", "--study", STUDY, "--json"]);
    assert_eq!(r["schema"], "gaitcal.study-fit.v1");
    let at = &r["rates"][0];
    let rows = at["recordings"].as_array().unwrap();
    assert_eq!(rows.len(), 8);
    let s: Vec<f64> = rows.iter().map(|x| f(&x["sensitivity"])).collect();
    for (row, name) in rows
        .iter()
        .zip(["2017-11-22-11-22-03", "2017-11-27-11-25-12"])
        .take(1)
    {
        let alone = json(&[
            "fit",
            &format!("{PYSHOE}/{name}.csv"),
            "--format",
            "pyshoe",
            "--targets",
            &format!("{PYSHOE}/{name}_targets.csv"),
            "--json",
        ]);
        assert_eq!(f(&row["sensitivity"]), f(&alone["sensitivity"]));
    }
    let study = &at["study"];
    assert_eq!(study["converged"], 8);
    let m = mean(&s);
    let sd = (s.iter().map(|x| (x - m).powi(2)).sum::<f64>() / 7.0).sqrt();
    assert!((f(&study["sensitivity"]) - m).abs() < 1e-12);
    assert!((f(&study["sensitivity_sd"]) - sd).abs() < 1e-12);
    // scipy.stats.t.ppf(0.975, 7)
    let h = 2.364_624_251_592_785 * sd / 8f64.sqrt();
    assert!((f(&study["sensitivity_ci95"][0]) - (m - h)).abs() < 1e-9);
    // The weighted S: inverse-variance over the rows' standard errors.
    let w: Vec<f64> = rows
        .iter()
        .map(|x| 1.0 / f(&x["sensitivity_se"]).powi(2))
        .collect();
    let sw = s.iter().zip(&w).map(|(s, w)| s * w).sum::<f64>() / w.iter().sum::<f64>();
    assert!((f(&study["weighted"]["sensitivity"]) - sw).abs() < 1e-12);
    for (i, row) in rows.iter().enumerate() {
        let others: Vec<f64> = (0..8).filter(|&j| j != i).map(|j| s[j]).collect();
        let e = &row["errors"];
        assert!((f(&e["leave_one_out"]["sensitivity"]) - mean(&others)).abs() < 1e-12);
        let day = row["group"].as_str().unwrap();
        let other_day: Vec<f64> = (0..8)
            .filter(|&j| rows[j]["group"].as_str().unwrap() != day)
            .map(|j| s[j])
            .collect();
        assert!((f(&e["leave_group_out"]["sensitivity"]) - mean(&other_day)).abs() < 1e-12);
        assert_eq!(f(&e["at_one"]["sensitivity"]), 1.0);
    }
    let loo = &study["leave_one_out"];
    assert_eq!(
        (loo["folds"].as_u64(), loo["left_out"].as_str()),
        (Some(8), Some("recording"))
    );
    assert_eq!(study["leave_group_out"]["folds"], 2);
    // Pooled over the 231 known components, at S = 1 as the per-row RMS errors pool.
    let pooled_sq: f64 = rows
        .iter()
        .map(|x| {
            let e = &x["errors"]["at_one"];
            let n = (e["errors_dx_m"].as_array().unwrap().len()
                + e["errors_dz_m"].as_array().unwrap().len()) as f64;
            f(&e["rms_error_m"]).powi(2) * n
        })
        .sum();
    let n = f(&loo["at_one"]["components"]);
    assert!((f(&loo["at_one"]["rms_error_m"]) - (pooled_sq / n).sqrt()).abs() < 1e-12);
    // What the shared trials show (docs/accuracy.md): the calibration carried to a recording
    // left out lowers its error.
    assert!(f(&loo["rms_change_pct"]) < 0.0, "{loo}");
    // The table says the same.
    let (code, out, _) = gaitcal(&["fit", "--study", STUDY]);
    assert_eq!(code, 0);
    assert!(out.contains("8 recordings left out in turn"), "{out}");
    assert!(out.contains("2 groups left out in turn"), "{out}");
    assert!(out.contains("8/8 converged"), "{out}");
}

/// A row whose recording is missing is a failed row with its message; the others are fitted.
/// By default every recording must converge (exit 1); `--min-converged` says how many.
#[test]
fn a_failed_row_stands_alone_and_min_converged_decides_the_exit() {
    let dir = tempfile::tempdir().unwrap();
    let src = root().join(PYSHOE);
    for name in ["2017-11-22-11-22-03", "2017-11-22-11-26-46"] {
        for suffix in [".csv", "_targets.csv"] {
            std::fs::copy(
                src.join(format!("{name}{suffix}")),
                dir.path().join(format!("{name}{suffix}")),
            )
            .unwrap();
        }
    }
    let study = dir.path().join("study.csv");
    std::fs::write(
        &study,
        "recording,format,targets\n\
         2017-11-22-11-22-03.csv,pyshoe,2017-11-22-11-22-03_targets.csv\n\
         missing.csv,pyshoe,2017-11-22-11-22-03_targets.csv\n\
         2017-11-22-11-26-46.csv,pyshoe,2017-11-22-11-26-46_targets.csv\n",
    )
    .unwrap();
    let study = study.display().to_string();
    let (code, out, err) = gaitcal(&["fit", "--study", &study]);
    assert_eq!(code, 1, "{out}{err}");
    assert!(
        out.contains("missing.csv") && out.contains("failed:"),
        "{out}"
    );
    assert!(err.contains("2 of 3 recordings converged"), "{err}");
    let r = json(&["fit", "--study", &study, "--min-converged", "2", "--json"]);
    let rows = r["rates"][0]["recordings"].as_array().unwrap();
    assert!(rows[1]["error"].as_str().unwrap().contains("missing.csv"));
    assert_eq!(r["rates"][0]["study"]["failed"], 1);
    assert!(rows[0]["converged"].as_bool().unwrap() && rows[2]["converged"].as_bool().unwrap());
    // A recording listed twice is refused: it would count twice.
    let twice = dir.path().join("twice.csv");
    std::fs::write(
        &twice,
        "recording,format,targets\n\
         2017-11-22-11-22-03.csv,pyshoe,2017-11-22-11-22-03_targets.csv\n\
         ./2017-11-22-11-22-03.csv,pyshoe,2017-11-22-11-22-03_targets.csv\n",
    )
    .unwrap();
    let (code, _, err) = gaitcal(&["fit", "--study", &twice.display().to_string()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("a recording listed twice counts twice"),
        "{err}"
    );
    // A study file with an unknown column is bad input, named where it is.
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, "recording,targetz\na.csv,b.csv\n").unwrap();
    let (code, _, err) = gaitcal(&["fit", "--study", &bad.display().to_string()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("bad.csv:1") && err.contains("unknown column 'targetz'"),
        "{err}"
    );
}

/// The S saved by `--write-sensor` reconstructs every stride as the same S given by hand on the
/// same axes, in `stairs` (to 1e-12) and in `strides`; `fit --sensor` reports the targets at it.
/// A file for other columns or another rate is refused.
#[test]
fn the_saved_sensitivity_is_the_one_given_by_hand() {
    let dir = tempfile::tempdir().unwrap();
    let imu = dir.path().join("imu.json");
    let imu_s = imu.display().to_string();
    let (code, out, err) = gaitcal(&[
        "fit",
        "--study",
        "fixtures/real/pyshoe/study_2017-11-22.csv",
        "--axes",
        "all",
        "--write-sensor",
        &imu_s,
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("written to"), "{out}");
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&imu).unwrap()).unwrap();
    assert_eq!(file["schema"], "gaitcal.imu6.v2");
    let u = &file["in_use"];
    assert_eq!(
        (u["scaled_axes"].as_str(), u["recordings"].as_u64()),
        (Some("all"), Some(6))
    );
    let s = f(&u["sensitivity"]);
    let rec = "fixtures/real/pyshoe/2017-11-27-11-13-10.csv";
    let saved = json(&[
        "stairs", rec, "--format", "pyshoe", "--sensor", &imu_s, "--json",
    ]);
    let by_hand = json(&[
        "stairs",
        rec,
        "--format",
        "pyshoe",
        "--sensitivity",
        &format!("{s:?}"),
        "--axes",
        "all",
        "--json",
    ]);
    assert_eq!(f(&saved["sensitivity"]), s);
    assert!(
        saved["sensitivity_source"]
            .as_str()
            .unwrap()
            .contains("study_2017-11-22.csv")
    );
    let (a, b) = (
        saved["strides"].as_array().unwrap(),
        by_hand["strides"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        for key in ["dx_m", "dz_m"] {
            assert!((f(&x[key]) - f(&y[key])).abs() <= 1e-12, "{key}: {x} {y}");
        }
    }
    let sagittal = |r: &Value| r["sagittal"]["strides"].as_array().unwrap().clone();
    for (x, y) in sagittal(&saved).iter().zip(&sagittal(&by_hand)) {
        assert!((f(&x["dx_m"]) - f(&y["dx_m"])).abs() <= 1e-12);
    }
    let streamed = json(&[
        "strides", rec, "--format", "pyshoe", "--sensor", &imu_s, "--json",
    ]);
    assert_eq!(f(&streamed["sensitivity"]), s);
    let at_one = json(&["strides", rec, "--format", "pyshoe", "--json"]);
    assert_ne!(
        streamed["strides"][0]["spatial"],
        at_one["strides"][0]["spatial"]
    );
    // Given with an in-use S, a sensitivity by hand is refused: one or the other.
    let (code, _, err) = gaitcal(&[
        "stairs",
        rec,
        "--format",
        "pyshoe",
        "--sensor",
        &imu_s,
        "--sensitivity",
        "0.9",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("give one of them"), "{err}");
    // The fit of another day's recording reports its targets at the saved S.
    let fit = json(&[
        "fit",
        rec,
        "--format",
        "pyshoe",
        "--targets",
        "fixtures/real/pyshoe/2017-11-27-11-13-10_targets.csv",
        "--sensor",
        &imu_s,
        "--json",
    ]);
    let check = &fit["in_use"];
    assert_eq!(f(&check["sensitivity"]), s);
    assert!(f(&check["rms_error_m"]) > 0.0 && f(&check["rms_error_at_one_m"]) > 0.0);
    // Another IMU's columns, and another rate, are refused.
    let mut other = file.clone();
    other["in_use"]["columns"] = "gyro_x=gyr_x:dps:1".into();
    let other_path = dir.path().join("other.json");
    std::fs::write(&other_path, other.to_string()).unwrap();
    let (code, _, err) = gaitcal(&[
        "stairs",
        rec,
        "--format",
        "pyshoe",
        "--sensor",
        &other_path.display().to_string(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("other columns"), "{err}");
    let mut other = file.clone();
    other["in_use"]["rate_hz"] = 100.0.into();
    std::fs::write(&other_path, other.to_string()).unwrap();
    let (code, _, err) = gaitcal(&[
        "stairs",
        rec,
        "--format",
        "pyshoe",
        "--sensor",
        &other_path.display().to_string(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("fitted at 100.0 Hz"), "{err}");
    // A study given a sensor file that already holds an in-use S is refused up front.
    let (code, _, err) = gaitcal(&["fit", "--study", STUDY, "--sensor", &imu_s]);
    assert_eq!(code, 2);
    assert!(err.contains("holds an in-use sensitivity"), "{err}");
    // `strides` reads in chunks and applies no Ferraris matrices: a file with them is refused.
    let ferraris = dir.path().join("ferraris.json");
    std::fs::write(
        &ferraris,
        r#"{"schema": "gaitcal.imu6.v1", "acc_offset_mps2": [0, 0, 0],
        "acc_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "gyro_offset_radps": [0, 0, 0],
        "gyro_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "g0": 9.80665}"#,
    )
    .unwrap();
    let (code, _, err) = gaitcal(&[
        "strides",
        rec,
        "--format",
        "pyshoe",
        "--sensor",
        &ferraris.display().to_string(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("holds a Ferraris calibration"), "{err}");
    // One rate's S is saved, never one of several.
    let (code, _, err) = gaitcal(&[
        "fit",
        "--study",
        STUDY,
        "--rates",
        "200,100",
        "--write-sensor",
        &imu_s,
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("saves the S of one rate"), "{err}");
    // Options that do not apply to a study are refused.
    let (code, _, err) = gaitcal(&["fit", "--study", STUDY, "--total-distance", "10"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--total-distance does not apply to a study"),
        "{err}"
    );
}
