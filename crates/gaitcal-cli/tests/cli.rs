//! End-to-end runs of every command on the shipped fixtures, asserting on the figures, the
//! exit codes and the messages.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod common;
use common::{fixture, root};

use std::path::{Path, PathBuf};

use assert_cmd::Command;
use serde_json::Value;

fn gaitcal() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gaitcal"));
    c.current_dir(root());
    c
}

fn stepup_files() -> Vec<String> {
    (1..=6)
        .map(|i| fixture(&format!("stepup/trial_{i:02}.csv")))
        .collect()
}

/// The fixture's true sensitivity, from its truth.json.
fn true_sensitivity() -> f64 {
    let t: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("stepup/truth.json")).unwrap())
            .unwrap();
    t["sensor"]["gyro_sensitivity_mv_per_dps"].as_f64().unwrap()
}

fn fit_json(args: &[&str]) -> Value {
    let out = gaitcal()
        .arg("fit")
        .args(args)
        .args([
            "--json",
            "--rates",
            "1000,500,200,100",
            "--sensor",
            &fixture("stepup/sensor.json"),
        ])
        .args(stepup_files())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs a command that must succeed; returns its JSON report.
fn json_of<S: AsRef<std::ffi::OsStr>>(args: &[S]) -> Value {
    let out = gaitcal().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

/// Runs a command that must fail; returns (exit code, stderr).
fn fails(args: &[&str]) -> (i32, String) {
    let out = gaitcal().args(args).output().unwrap();
    assert!(!out.status.success(), "expected failure: {args:?}");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(
        !stderr.contains("panicked") && !stderr.contains("RUST_BACKTRACE"),
        "{stderr}"
    );
    (out.status.code().unwrap(), stderr)
}

#[test]
fn fit_recovers_the_fixtures_sensitivity_within_the_core_bounds() {
    let s_true = true_sensitivity();
    assert!(
        (s_true - 0.68).abs() > 0.02,
        "the fixture must not use the paper's 0.68"
    );

    let both = fit_json(&["--height", "0.202", "--distance", "0.30"]);
    assert_eq!(both["schema"], "gaitcal.fit.v1");
    assert_eq!(both["sensitivity_unit"], "mV/(deg/s)");
    let rates = both["rates"].as_array().unwrap();
    assert_eq!(rates.len(), 4);
    for r in rates {
        let s = r["sensitivity"].as_f64().unwrap();
        assert!((s / s_true - 1.0).abs() < 0.01, "{}: {s}", r["rate_hz"]);
        for key in [
            "sensitivity_sd",
            "sensitivity_ci95",
            "error_mean_m",
            "error_sd_m",
            "trials",
        ] {
            assert!(!r[key].is_null(), "{key}");
        }
        for t in r["trials"].as_array().unwrap() {
            for key in [
                "path",
                "sensitivity",
                "error_m",
                "slope_m_per_unit",
                "converged",
                "warnings",
            ] {
                assert!(t.get(key).is_some(), "{key}");
            }
            assert_eq!(t["converged"], true);
        }
    }

    let height = fit_json(&["--height", "0.202"]);
    for r in height["rates"].as_array().unwrap() {
        let ci = r["sensitivity_ci95"].as_array().unwrap();
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(
            lo <= s_true && s_true <= hi,
            "{}: [{lo}, {hi}]",
            r["rate_hz"]
        );
    }

    let zv = fit_json(&["--zero-velocity"]);
    for r in zv["rates"].as_array().unwrap() {
        let s = r["sensitivity"].as_f64().unwrap();
        assert!((s / s_true - 1.0).abs() < 0.02, "{}: {s}", r["rate_hz"]);
    }
}

#[test]
fn fit_table_shows_table_2_then_trials_then_warnings() {
    let out = gaitcal()
        .args([
            "fit",
            "--height",
            "0.202",
            "--sensor",
            &fixture("stepup/sensor.json"),
        ])
        .args(stepup_files())
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let (table, trials, warnings) = (
        text.find("CI95").unwrap(),
        text.find("Trials at 1000 Hz").unwrap(),
        text.find("Warnings:").unwrap(),
    );
    assert!(table < trials && trials < warnings, "{text}");
    assert!(
        text.contains("too little information"),
        "the height-only fit must warn: {text}"
    );
    assert!(text.contains("6/6"));
}

#[test]
fn fit_plot_is_an_svg_with_one_panel_per_trial() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("fit.svg");
    gaitcal()
        .args([
            "fit",
            "--height",
            "0.202",
            "--distance",
            "0.3",
            "--sensor",
            &fixture("stepup/sensor.json"),
        ])
        .arg("--plot")
        .arg(&svg)
        .args(stepup_files())
        .assert()
        .success();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"));
    assert_eq!(text.matches("trial_0").count(), 6, "one caption per trial");
}

#[test]
fn track_writes_the_trajectory_and_reports_the_displacement() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("path.csv");
    let svg = dir.path().join("path.svg");
    let out = gaitcal()
        .args(["track", &fixture("stepup/trial_01.csv"), "--sensitivity"])
        .arg(true_sensitivity().to_string())
        .args([
            "--sensor",
            &fixture("stepup/sensor.json"),
            "--json",
            "--csv",
        ])
        .arg(&csv)
        .arg("--plot")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    let truth: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("stepup/truth.json")).unwrap())
            .unwrap();
    let t = &truth["trials"][0]["truth"];
    let (dx, dz) = (
        j["displacement"]["dx_m"].as_f64().unwrap(),
        j["displacement"]["dz_m"].as_f64().unwrap(),
    );
    assert!((dx - t["dx_m"].as_f64().unwrap()).abs() < 0.01, "{dx}");
    assert!((dz - t["dz_m"].as_f64().unwrap()).abs() < 0.005, "{dz}");
    assert!(j["motion"]["start_s"].as_f64().unwrap() < j["motion"]["end_s"].as_f64().unwrap());
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_s,theta_deg,vx_mps,vz_mps,x_m,z_m"
    );
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((last[4] - dx).abs() < 1e-12 && (last[5] - dz).abs() < 1e-12);
    assert!(
        last[2].abs() < 1e-9 && last[3].abs() < 1e-9,
        "velocity is zero at rest after de-drift"
    );
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
}

#[test]
fn stairs_climb_is_within_5_percent_of_0_80_m() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("stairs.svg");
    let out = gaitcal()
        .args(["stairs", &fixture("stairs/stairs.csv"), "--sensitivity"])
        .arg(true_sensitivity().to_string())
        .args([
            "--sensor",
            &fixture("stairs/sensor.json"),
            "--steps",
            "5",
            "--rise",
            "0.16",
            "--run",
            "0.30",
            "--json",
        ])
        .arg("--plot")
        .arg(&svg)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["schema"], "gaitcal.stairs.v1");
    let v = j["vertical_m"].as_f64().unwrap();
    assert!((v - 0.80).abs() < 0.04, "{v}");
    assert!(j["error"]["vertical_pct"].as_f64().unwrap().abs() < 5.0);
    assert!((j["reference"]["inclination_deg"].as_f64().unwrap() - 28.07).abs() < 0.01);
    assert_eq!(j["strides"].as_array().unwrap().len(), 3);
    for key in ["horizontal_m", "inclination_deg"] {
        assert!(j[key].is_number());
    }
    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(svg.contains("real steps"));
}

/// fixtures/generate.sh's three commands, run again: every fixture file comes back byte for byte.
#[test]
fn simulate_regenerates_the_fixtures_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let runs: [(&str, &[&str]); 3] = [
        (
            "stepup",
            &[
                "--trials",
                "6",
                "--height",
                "0.202",
                "--distance",
                "0.30",
                "--sensitivity",
                "0.64",
                "--lab-sensitivity",
                "0.68",
                "--rate",
                "1000",
                "--seed",
                "101",
            ],
        ),
        (
            "stairs",
            &[
                "--stairs",
                "5",
                "--rise",
                "0.16",
                "--run",
                "0.30",
                "--sensitivity",
                "0.64",
                "--lab-sensitivity",
                "0.68",
                "--rate",
                "1000",
                "--seed",
                "202",
            ],
        ),
        ("lab", &["--lab", "--sensitivity", "0.68", "--seed", "303"]),
    ];
    let script = std::fs::read_to_string(root().join("fixtures/generate.sh")).unwrap();
    for (name, args) in runs {
        assert!(
            script.contains(&args.join(" ")),
            "generate.sh no longer runs {name} with {args:?}"
        );
        let out = dir.path().join(name);
        gaitcal()
            .args(["simulate", "--out"])
            .arg(&out)
            .args(args)
            .assert()
            .success();
        let mut files: Vec<_> = std::fs::read_dir(root().join("fixtures").join(name))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        files.sort();
        assert!(files.len() >= 3);
        for f in files {
            let a = std::fs::read(out.join(&f)).unwrap();
            let b = std::fs::read(root().join("fixtures").join(name).join(&f)).unwrap();
            assert!(
                a == b,
                "{name}/{f:?} differs: run bash fixtures/generate.sh"
            );
        }
    }
}

#[test]
fn calibrate_recovers_the_simulated_lab_sensor() {
    let truth: Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("lab/truth.json")).unwrap()).unwrap();
    let s = &truth["sensor"];
    let dir = tempfile::tempdir().unwrap();
    let sensor = dir.path().join("sensor.json");
    let sensor_arg = sensor.display().to_string();
    for (i, axis) in ["x", "z"].iter().enumerate() {
        gaitcal()
            .args([
                "calibrate",
                "accel",
                "--axis",
                axis,
                "--sensor",
                &sensor_arg,
            ])
            .args(["--up", &fixture(&format!("lab/accel_{axis}_up.csv"))])
            .args(["--down", &fixture(&format!("lab/accel_{axis}_down.csv"))])
            .assert()
            .success();
        let file: Value = serde_json::from_str(&std::fs::read_to_string(&sensor).unwrap()).unwrap();
        let cal = &file["accel"][axis];
        let offset = s["accel_offset_mv"][i].as_f64().unwrap();
        let k = s["accel_sensitivity_mv_per_g"][i].as_f64().unwrap();
        assert!(
            (cal["offset"].as_f64().unwrap() - offset).abs() < 1.0,
            "{axis}: {cal}"
        );
        assert!(
            (cal["sensitivity_per_g"].as_f64().unwrap() / k - 1.0).abs() < 0.003,
            "{axis}: {cal}"
        );
    }
    let out = gaitcal()
        .args([
            "calibrate",
            "gyro",
            &fixture("lab/gyro_turn_90.csv"),
            "--angle",
            "90",
            "--sensor",
            &sensor_arg,
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&sensor).unwrap()).unwrap();
    let got = file["gyro"]["sensitivity_per_dps"].as_f64().unwrap();
    let want = s["gyro_sensitivity_mv_per_dps"].as_f64().unwrap();
    assert!((got / want - 1.0).abs() < 0.005, "{got} vs {want}");
    assert!(
        (file["gyro"]["offset"].as_f64().unwrap() - s["gyro_offset_mv"].as_f64().unwrap()).abs()
            < 0.5
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("angle at the nominal"));

    let out = gaitcal()
        .args([
            "calibrate",
            "temperature",
            &fixture("lab/temperature.csv"),
            "--sensor",
            &sensor_arg,
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in ["β1 =", "(deg/s)/°C", "β0 =", "residual SD", "largest drift"] {
        assert!(text.contains(needle), "{needle}: {text}");
    }
    let file: Value = serde_json::from_str(&std::fs::read_to_string(&sensor).unwrap()).unwrap();
    let beta1 = file["gyro"]["temp_coeff_per_C"].as_f64().unwrap();
    let true_beta1 = s["gyro_temp_coeff_mv_per_c"].as_f64().unwrap();
    // The drift over 22–24 °C (0.4 mV) is below one ADC step (1.2 mV): noise dithers it, and
    // the fit's standard error is about 0.018 mV/°C; allow three of them.
    assert!(
        (beta1 - true_beta1).abs() < 0.055,
        "{beta1} vs {true_beta1}"
    );

    // The calibrated file serves the in-use fit.
    let fit = gaitcal()
        .args([
            "fit",
            "--height",
            "0.202",
            "--distance",
            "0.30",
            "--json",
            "--sensor",
            &sensor_arg,
        ])
        .args(stepup_files())
        .output()
        .unwrap();
    let j: Value = serde_json::from_slice(&fit.stdout).unwrap();
    let s_fit = j["rates"][0]["sensitivity"].as_f64().unwrap();
    assert!((s_fit / true_sensitivity() - 1.0).abs() < 0.01, "{s_fit}");
}

#[test]
fn help_has_examples_and_version_is_printed() {
    for cmd in ["fit", "track", "stairs", "simulate"] {
        let out = gaitcal().args([cmd, "--help"]).output().unwrap();
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("Example"),
            "{cmd}"
        );
    }
    for cmd in ["accel", "gyro", "temperature"] {
        let out = gaitcal()
            .args(["calibrate", cmd, "--help"])
            .output()
            .unwrap();
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("Example"),
            "calibrate {cmd}"
        );
    }
    let out = gaitcal().arg("--version").output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains(env!("CARGO_PKG_VERSION")));
}

#[test]
fn bad_input_exits_2_with_a_one_line_message_naming_file_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.csv");
    std::fs::write(
        &bad,
        "time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n0.001,1,oops,3\n",
    )
    .unwrap();
    let bad = bad.display().to_string();
    let (code, err) = fails(&["fit", "--height", "0.2", &bad]);
    assert_eq!(code, 2);
    assert!(
        err.contains(&format!("{bad}:3:3")) && err.contains("acc_x_mV") && err.contains("oops"),
        "{err}"
    );
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");

    let (code, err) = fails(&["fit", "--height", "0.2", "missing.csv"]);
    assert_eq!(code, 2);
    assert!(err.contains("missing.csv"), "{err}");

    let (code, err) = fails(&["fit", &fixture("stepup/trial_01.csv")]);
    assert_eq!(code, 2);
    assert!(err.contains("objective"), "{err}");

    let (code, err) = fails(&[
        "fit",
        "--height",
        "5",
        "--sensor",
        &fixture("stepup/sensor.json"),
        &fixture("stepup/trial_01.csv"),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("not a step height"), "{err}");

    let (code, err) = fails(&["fit", "--height", "0.2", &fixture("stepup/trial_01.csv")]);
    assert_eq!(code, 2, "raw mV accelerometers and no sensor file");
    assert!(err.contains("sensor file"), "{err}");

    let not_json = dir.path().join("s.json");
    std::fs::write(&not_json, "{ nope").unwrap();
    let (code, err) = fails(&[
        "fit",
        "--height",
        "0.2",
        "--sensor",
        &not_json.display().to_string(),
        &fixture("stepup/trial_01.csv"),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("s.json:1:") && err.contains("not valid JSON"),
        "{err}"
    );

    let (code, _) = fails(&[
        "fit",
        "--height",
        "0.2",
        "--rates",
        "fast",
        &fixture("stepup/trial_01.csv"),
    ]);
    assert_eq!(code, 2, "usage errors exit 2");
    let (code, _) = fails(&["frobnicate"]);
    assert_eq!(code, 2);
}

#[test]
fn a_fit_that_cannot_converge_exits_1_and_says_why() {
    let (code, err) = fails(&[
        "fit",
        "--height",
        "0.202",
        "--distance",
        "0.30",
        "--bracket",
        "0.40,0.50",
        "--sensor",
        &fixture("stepup/sensor.json"),
        &fixture("stepup/trial_01.csv"),
        &fixture("stepup/trial_02.csv"),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("no trial converged") && err.contains("outside the bracket"),
        "{err}"
    );
}

fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.clone(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn outputs_never_overwrite_inputs_and_failed_runs_leave_no_files() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("trial.csv");
    std::fs::copy(fixture("stepup/trial_01.csv"), &input).unwrap();
    let sensor = fixture("stepup/sensor.json");
    let input_s = input.display().to_string();
    let before = snapshot(dir.path());

    let (code, err) = fails(&[
        "track",
        &input_s,
        "--sensitivity",
        "0.64",
        "--sensor",
        &sensor,
        "--csv",
        &input_s,
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("overwrite an input"), "{err}");
    let (code, _) = fails(&[
        "fit", "--height", "0.2", "--sensor", &sensor, "--plot", &input_s, &input_s,
    ]);
    assert_eq!(code, 2);

    // A folder that does not exist: nothing is created anywhere.
    let nowhere = dir
        .path()
        .join("no/such/folder/out.csv")
        .display()
        .to_string();
    let (code, err) = fails(&[
        "track",
        &input_s,
        "--sensitivity",
        "0.64",
        "--sensor",
        &sensor,
        "--csv",
        &nowhere,
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("out.csv") && err.contains("does not exist"),
        "{err}"
    );

    // A run that fails after parsing its arguments leaves no partial output.
    let out = dir.path().join("out.svg").display().to_string();
    let (code, _) = fails(&[
        "fit",
        "--height",
        "0.2",
        "--bracket",
        "0.4,0.5",
        "--distance",
        "0.3",
        "--sensor",
        &sensor,
        "--plot",
        &out,
        "missing.csv",
    ]);
    assert_eq!(code, 2);
    assert_eq!(
        snapshot(dir.path()),
        before,
        "inputs unchanged, no new or temporary files"
    );
}

#[test]
fn a_long_batch_in_parallel_matches_one_thread_and_never_draws_a_progress_bar_when_piped() {
    let dir = tempfile::tempdir().unwrap();
    gaitcal()
        .args(["simulate", "--out"])
        .arg(dir.path())
        .args(["--trials", "60", "--sensitivity", "0.66", "--seed", "9"])
        .assert()
        .success();
    let mut files: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 60);
    let sensor = dir.path().join("sensor.json");
    let run = |extra: &[&str]| {
        let out = gaitcal()
            .args(["fit", "--height", "0.202", "--distance", "0.3", "--sensor"])
            .arg(&sensor)
            .args(extra)
            .args(&files)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(
            out.stderr.is_empty(),
            "nothing on a piped stderr: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    let parallel = run(&["--json"]);
    let serial = run(&["--json", "--jobs", "1"]);
    let reread = run(&["--json", "--jobs", "2", "--memory-mib", "0"]);
    assert_eq!(parallel, serial);
    assert_eq!(parallel, reread);
    let j: Value = serde_json::from_str(&parallel).unwrap();
    assert_eq!(j["rates"][0]["n_trials"], 60);
    assert!((j["rates"][0]["sensitivity"].as_f64().unwrap() / 0.66 - 1.0).abs() < 0.01);
    assert!(!run(&[]).contains("trial passes"));
}

fn real(p: &str) -> String {
    root().join("fixtures/real").join(p).display().to_string()
}

#[test]
fn real_stairs_fit_and_gyro_calibration_from_the_command_line() {
    let stairs = real("gaitmap/stair_up_instep.csv");
    let left_json = |extra: &[&str]| -> Value {
        let out = gaitcal()
            .args([
                "stairs",
                &stairs,
                "--format",
                "gaitmap-left",
                "--rise",
                "0.145",
                "--risers",
                "29",
                "--json",
            ])
            .args(extra)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let j = left_json(&[]);
    assert_eq!(j["schema"], "gaitcal.stairs.v1");
    assert_eq!(j["method"], "3d");
    assert_eq!(j["velocity_error"], "ramp+impact");
    // +0.1 % with the impact step (docs/accuracy.md), +2.3 % with the ramp alone.
    assert!(j["error"]["vertical_pct"].as_f64().unwrap().abs() < 3.0);
    assert!(j["sagittal"]["vertical_m"].as_f64().unwrap() > 4.0);
    assert!(j["strides"].as_array().unwrap().len() > 15);
    let ramp_only = left_json(&["--no-impact-step"]);
    assert_eq!(ramp_only["velocity_error"], "ramp");
    assert!(ramp_only["error"]["vertical_pct"].as_f64().unwrap().abs() < 3.0);
    // Without the tilt correction the climb is within 3 % (docs/accuracy.md).
    let no_tilt = left_json(&["--no-tilt-correction"]);
    assert!(no_tilt["error"]["vertical_pct"].as_f64().unwrap().abs() < 3.0);
    assert_ne!(no_tilt["vertical_m"], j["vertical_m"]);

    let out = gaitcal()
        .args([
            "stairs",
            &stairs,
            "--format",
            "gaitmap-right",
            "--rise",
            "0.145",
            "--risers",
            "29",
            "--correct-accel",
        ])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("warning: before the in-use correction the accelerometer read")
            && !text.contains("check its calibration")
            && text.contains("corrected: offset model"),
        "{text}"
    );

    let out = gaitcal()
        .args([
            "fit",
            "--format",
            "gaitmap-left",
            "--total-height",
            "4.205",
            "--axes",
            "all",
            "--json",
            &stairs,
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let j: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["converged"], true);
    assert!((j["targets"][0]["dz_m"].as_f64().unwrap() - 4.205).abs() < 1e-3);

    let out = gaitcal()
        .args([
            "fit",
            "--format",
            "gaitmap-left",
            "--rate",
            "204.8",
            "--axes",
            "all",
            "--targets",
        ])
        .arg(real("gaitmap/level_walk_targets_left.csv"))
        .arg(real("gaitmap/level_walk_lateral.csv"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("28 targets"));

    // The chunked path says so too when the gyroscope is too slow for a walk (rad/s as deg/s).
    let mut args = vec![
        "strides".to_string(),
        real("pyshoe/2017-11-22-11-22-03.csv"),
    ];
    args.extend(["--format", "six-axis", "--map", "time=timestamp_s"].map(String::from));
    for axis in ["x", "y", "z"] {
        args.extend([
            "--map".to_string(),
            format!("gyro_{axis}=gyro_{axis}:dps"),
            "--map".to_string(),
            format!("acc_{axis}=acc_{axis}:mps2"),
        ]);
    }
    let out = gaitcal().args(&args).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && text.contains("warning: the gyroscope never turns faster than"),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // A known height of the wrong sign (a descent's, on a climb) is unreachable, exits 1 and
    // says which sign the recording has; a negative height parses as one.
    let (code, err) = fails(&[
        "fit",
        "--format",
        "gaitmap-left",
        "--total-height",
        "-4.205",
        &stairs,
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("the recording climbs by") && err.contains("give --total-height 4.205"),
        "{err}"
    );
    let (code, err) = fails(&["fit", "--format", "gaitmap-left", &stairs]);
    assert_eq!(code, 2);
    assert!(err.contains("--total-height"), "{err}");
    let (code, err) = fails(&[
        "fit",
        "--format",
        "gaitmap-left",
        "--total-height",
        "4.2",
        &real("gaitmap/level_walk_lateral.csv"),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("counts samples"), "{err}");

    let out = gaitcal()
        .args([
            "calibrate",
            "gyro",
            &real("imucal/ferraris_session.csv"),
            "--format",
            "imucal",
            "--rate",
            "102.4",
        ])
        .args([
            "--axis",
            "y",
            "--sections",
            &real("imucal/ferraris_sections.json"),
            "--turn",
            "y_rot",
            "--angle",
            "-360",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("gyro_y: sensitivity 0.98")
            && text.contains("-353.7°")
            && text.contains("-360.0°"),
        "{text}"
    );
}

/// PyShoe's jittered host time stamps are read as recorded; a target no S reaches exits 1 as
/// unreachable, with the closest S and its error said as such, never "converged".
#[test]
fn jittered_stamps_are_read_and_an_unreachable_target_exits_1() {
    let trial = root().join("fixtures/real/pyshoe/2017-11-22-11-22-03.csv");
    let ok = gaitcal()
        .args([
            "fit",
            "--format",
            "pyshoe",
            "--axes",
            "all",
            "--total-distance",
            "26.9",
        ])
        .arg(&trial)
        .output()
        .unwrap();
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(String::from_utf8_lossy(&ok.stdout).contains("converged"));
    // The fast walk's summed path has its extremum short of 26.9 m within ±20 %.
    let fast = root().join("fixtures/real/pyshoe/2017-11-22-11-30-14.csv");
    let out = gaitcal()
        .args([
            "fit",
            "--format",
            "pyshoe",
            "--axes",
            "all",
            "--total-distance",
            "26.9",
        ])
        .arg(&fast)
        .output()
        .unwrap();
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr),
    );
    assert_eq!(out.status.code(), Some(1), "{stdout}{stderr}");
    assert!(
        stdout.contains("unreachable") && !stdout.contains(", converged;"),
        "{stdout}"
    );
    assert!(stderr.contains("unreachable"), "{stderr}");
}

/// The default detector is SHOE, and --stance-dps applies to it (its rests): the left climb is
/// within 3 % with the defaults, and a stricter rest gives another climb, not the same one.
#[test]
fn stance_dps_sets_the_rests_of_the_shoe_detector() {
    let stairs = root().join("fixtures/real/gaitmap/stair_up_instep.csv");
    let climb = |extra: &[&str]| -> Value {
        let out = gaitcal()
            .args([
                "stairs",
                "--format",
                "gaitmap-left",
                "--rise",
                "0.145",
                "--risers",
                "29",
            ])
            .args(extra)
            .arg("--json")
            .arg(&stairs)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let default = climb(&[]);
    assert_eq!(default, climb(&["--detector", "shoe"]));
    let pct = |j: &Value| j["error"]["vertical_pct"].as_f64().unwrap();
    assert!(pct(&default).abs() < 3.0, "{}", default["error"]);
    let strict = climb(&["--stance-dps", "10"]);
    assert!(
        (pct(&strict) - pct(&default)).abs() > 0.1,
        "{strict} {default}"
    );
    // The gyro detector: +4.2 % (docs/accuracy.md, "Stance detection").
    assert!(pct(&climb(&["--detector", "gyro"])) > 3.0);
}

/// No output may overwrite any input: not the recording or the trial, and not the `--targets`
/// or `--sensor` file either, in `fit` (whole and in chunks), `stairs` and `track`; each is
/// refused with exit 2 before any work, and every input is left as it was.
#[test]
fn outputs_never_overwrite_the_targets_or_the_sensor_file() {
    let dir = tempfile::tempdir().unwrap();
    let copy = |from: &str, to: &str| {
        let p = dir.path().join(to);
        std::fs::copy(fixture(from), &p).unwrap();
        p.display().to_string()
    };
    let rec = fixture("real/pyshoe/2017-11-22-11-22-03.csv");
    let targets = copy("real/pyshoe/2017-11-22-11-22-03_targets.csv", "t.svg");
    let sensor = copy("stepup/sensor.json", "s.json");
    let trial = fixture("stepup/trial_01.csv");
    let before = snapshot(dir.path());
    let cases: [Vec<&str>; 4] = [
        vec![
            "fit",
            &rec,
            "--format",
            "pyshoe",
            "--targets",
            &targets,
            "--plot",
            &targets,
        ],
        vec![
            "fit",
            &rec,
            "--format",
            "pyshoe",
            "--targets",
            &targets,
            "--stream",
            "--plot",
            &targets,
        ],
        vec![
            "track",
            &trial,
            "--sensitivity",
            "0.64",
            "--sensor",
            &sensor,
            "--csv",
            &sensor,
        ],
        vec![
            "fit", "--height", "0.2", "--sensor", &sensor, "--plot", &sensor, &trial,
        ],
    ];
    for args in &cases {
        let (code, err) = fails(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains("overwrite an input"), "{args:?}: {err}");
    }
    let sensor6 = dir.path().join("imu.svg");
    std::fs::write(&sensor6, "{}").unwrap();
    let s6 = sensor6.display().to_string();
    let (code, err) = fails(&[
        "stairs", &rec, "--format", "pyshoe", "--sensor", &s6, "--plot", &s6,
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("overwrite an input"), "{err}");
    std::fs::remove_file(&sensor6).unwrap();
    assert_eq!(snapshot(dir.path()), before);
}

/// The run's report holds every stance's start and end and each stride's temporal parameters;
/// a fit whose target spans a stride across a missed stance (the fixed test alone, on the
/// brisk walk) is refused with exit 2 naming it, and taken with --allow-missed-stances.
#[test]
fn stance_events_in_the_report_and_targets_across_a_missed_stance_refused() {
    let run = fixture("real/sensorconnect/SensorConnectData_35.csv");
    let out = gaitcal()
        .args(["stairs", &run, "--format", "pyshoe", "--json"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let r: Value = serde_json::from_slice(&out.stdout).unwrap();
    let intervals = r["stance_intervals"].as_array().unwrap();
    assert_eq!(
        (intervals.len(), r["gait"]["brief_stances"].as_u64()),
        (29, Some(16))
    );
    let s = &r["strides"][5];
    let (stride, stance, swing) = (
        s["stride_time_s"].as_f64().unwrap(),
        s["stance_time_s"].as_f64().unwrap(),
        s["swing_time_s"].as_f64().unwrap(),
    );
    assert!(
        (stance + swing - stride).abs() < 1e-12 && (0.6..1.0).contains(&stride),
        "{s}"
    );
    assert_eq!(r["missed_stance_strides"].as_u64(), Some(0));

    let walk = fixture("real/pyshoe/2017-11-27-11-13-10.csv");
    let args = [
        "fit",
        &walk,
        "--format",
        "pyshoe",
        "--total-distance",
        "25",
        "--no-rhythm",
    ];
    let (code, err) = fails(&args);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("spans stride") && err.contains("a stance was missed there"),
        "{err}"
    );
    let out = gaitcal()
        .args(args)
        .arg("--allow-missed-stances")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_ne!(out.status.code(), Some(2), "{err}");
    assert!(!err.contains("a stance was missed there"), "{err}");
}

/// A target outside the recording (here 100 s after it) is refused naming it, in memory and in
/// chunks, instead of being clamped to the last stance and fitted; a gravity that is not
/// Earth's is refused up front, not blamed on the recording ("found 0 stances").
#[test]
fn a_target_outside_the_recording_and_an_absurd_g0_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let rec = fixture("real/pyshoe/2017-11-22-11-22-03.csv");
    let late = dir.path().join("late.csv");
    std::fs::write(
        &late,
        "start_s,end_s,dx_m\n3.15,4.35,1.2\n130.0,131.2,1.2\n",
    )
    .unwrap();
    let late_s = late.display().to_string();
    for stream in [false, true] {
        let mut args = vec!["fit", &rec, "--format", "pyshoe", "--targets", &late_s];
        if stream {
            args.push("--stream");
        }
        let (code, err) = fails(&args);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("the target 2 (130.000–131.200 s) lies outside the recording"),
            "{err}"
        );
    }
    for g0 in ["0", "-9.8", "NaN", "1e300"] {
        let flag = format!("--g0={g0}");
        let (code, err) = fails(&["stairs", &rec, "--format", "pyshoe", &flag]);
        assert_eq!(code, 2, "{g0}: {err}");
        assert!(
            err.contains("is not Earth's") && !err.contains("stances"),
            "{g0}: {err}"
        );
    }
}

/// `strides` (read in chunks) and `stairs` (read whole) report one accelerometer check: the
/// same samples, the same figure, the same warning. On the brisk walk the strides' rests read
/// 10.76 m/s² (their brief stances hold the foot's acceleration); the check reads the standing
/// periods, 9.80. An accelerometer 3 % high is warned about by both.
#[test]
fn strides_and_stairs_report_one_accelerometer_check() {
    let json = |cmd: &str, path: &str| json_of(&[cmd, path, "--format", "pyshoe", "--json"]);
    let dir = tempfile::tempdir().unwrap();
    let high = dir.path().join("high.csv");
    let text = std::fs::read_to_string(fixture("real/pyshoe/2017-11-22-11-22-03.csv")).unwrap();
    let mut lines = text.lines();
    let mut out = format!("{}\n", lines.next().unwrap());
    for line in lines {
        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
        for c in &mut cells[1..4] {
            *c = format!("{}", c.parse::<f64>().unwrap() * 1.03);
        }
        out += &(cells.join(",") + "\n");
    }
    std::fs::write(&high, out).unwrap();
    let high = high.display().to_string();
    for (path, median) in [
        (fixture("real/pyshoe/2017-11-22-11-22-03.csv"), 9.804),
        (fixture("real/pyshoe/2017-11-27-11-25-12.csv"), 9.801),
        (high, 9.804 * 1.03),
    ] {
        let (streamed, whole) = (json("strides", &path), json("stairs", &path));
        assert_eq!(streamed["gravity"], whole["gravity"], "{path}");
        let m = whole["gravity"]["median_mps2"].as_f64().unwrap();
        assert!((m - median).abs() < 2e-3, "{path}: {m}");
        let warned = |r: &Value| {
            r["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|w| w.as_str().unwrap().contains("the accelerometer reads"))
                .count()
        };
        let expected = usize::from(median > 10.0);
        assert_eq!(
            (warned(&streamed), warned(&whole)),
            (expected, expected),
            "{path}"
        );
    }
}

/// A total distance over the strides that are each a target adds no evidence: the fit, its
/// standard error and its evidence are the per-stride fit's, and a warning names the total
/// (counted, it narrowed the SE 4×, 0.00296 → 0.00079, and moved S to 0.9637).
#[test]
fn a_total_over_targeted_strides_counts_once() {
    let fit = |extra: &[&str]| {
        let rec = fixture("real/pyshoe/2017-11-22-11-22-03.csv");
        let targets = fixture("real/pyshoe/2017-11-22-11-22-03_targets.csv");
        let mut args = vec![
            "fit",
            &rec,
            "--format",
            "pyshoe",
            "--targets",
            &targets,
            "--json",
        ];
        args.extend(extra);
        json_of(&args)
    };
    let strides = fit(&[]);
    // The sum of the targets file's 22 dx_m.
    let total = fit(&["--total-distance", "27.339198"]);
    for key in [
        "sensitivity",
        "sensitivity_se",
        "independent_components",
        "rms_error_m",
    ] {
        assert_eq!(total[key], strides[key], "{key}");
    }
    assert!((strides["sensitivity_se"].as_f64().unwrap() - 0.00296).abs() < 1e-5);
    assert_eq!(total["targets"].as_array().unwrap().len(), 23);
    let warnings = total["warnings"].to_string();
    assert!(
        warnings.contains("target 23 (3.150–29.340 s) spans exactly the strides of targets 1–22"),
        "{warnings}"
    );
}
