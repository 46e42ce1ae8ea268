//! The user's surface: every option applies or is refused, statuses that cannot be misread,
//! messages in the user's words, and plots in the format their path names.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod common;
use common::{fixture, gaitcal};

const STAIRS: &str = "fixtures/real/gaitmap/stair_up_instep.csv";
const SENSOR: &str = "fixtures/stepup/sensor.json";

fn trials() -> Vec<String> {
    (1..=6)
        .map(|i| fixture(&format!("stepup/trial_{i:02}.csv")))
        .collect()
}

/// Trial-only options on a recording, and recording-only options on trials, are refused with
/// exit 2, before any output, naming every one of them and what applies instead.
#[test]
fn options_that_do_not_apply_are_refused() {
    let recording = |extra: &[&str]| {
        let mut a = vec![
            "fit",
            STAIRS,
            "--format",
            "gaitmap-left",
            "--total-height",
            "4.205",
        ];
        a.extend(extra);
        gaitcal(&a)
    };
    for flags in [
        vec!["--stop-at-error", "0.02"],
        vec!["--height", "0.2"],
        vec!["--padding", "matlab"],
        vec!["--min-converged", "1"],
    ] {
        let (code, stdout, stderr) = recording(&flags);
        assert_eq!(code, 2, "{flags:?}: {stdout}{stderr}");
        assert!(stdout.is_empty(), "{stdout}");
        assert!(
            stderr.contains(flags[0]) && stderr.contains("does not apply to a six-axis recording"),
            "{stderr}"
        );
    }
    let (code, _, stderr) = recording(&["--stop-at-error", "0.02", "--height", "0.2"]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--height, --stop-at-error do not apply"),
        "{stderr}"
    );

    let t = trials();
    for flags in [
        vec!["--total-height", "4"],
        vec!["--method", "ekf"],
        vec!["--axes", "all"],
        vec!["--detector", "gyro"],
        vec!["--stance-dps", "20"],
    ] {
        let mut a = vec!["fit", "--height", "0.202", "--sensor", SENSOR];
        a.extend(&flags);
        a.push(&t[0]);
        let (code, _, stderr) = gaitcal(&a);
        assert_eq!(code, 2, "{flags:?}");
        assert!(
            stderr.contains(flags[0]) && stderr.contains("the paper's trials"),
            "{stderr}"
        );
    }
    // stairs: --padding on a recording, --correct-accel on a trial.
    let (code, _, stderr) = gaitcal(&[
        "stairs",
        STAIRS,
        "--format",
        "gaitmap-left",
        "--padding",
        "matlab",
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("--padding does not apply"), "{stderr}");
    let (code, _, stderr) = gaitcal(&[
        "stairs",
        "fixtures/stepup/trial_01.csv",
        "--sensitivity",
        "0.64",
        "--sensor",
        SENSOR,
        "--correct-accel",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--correct-accel does not apply"),
        "{stderr}"
    );
    // track reads trials only, and says what reads a recording.
    let (code, _, stderr) = gaitcal(&[
        "track",
        STAIRS,
        "--format",
        "gaitmap-left",
        "--sensitivity",
        "1",
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("gaitcal stairs"), "{stderr}");
    // calibrate gyro of a six-axis session does not pretend to write a sensor file.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.json");
    let (code, _, stderr) = gaitcal(&[
        "calibrate",
        "gyro",
        "fixtures/real/imucal/ferraris_session.csv",
        "--format",
        "imucal",
        "--rate",
        "102.4",
        "--axis",
        "y",
        "--sections",
        "fixtures/real/imucal/ferraris_sections.json",
        "--turn",
        "y_rot",
        "--angle",
        "-360",
        "--sensor",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{stderr}");
    assert!(!out.exists());
}

/// `--plot` writes SVG or PNG by the path's extension (a PNG's magic bytes, not SVG text in a
/// .png), refuses anything else before any work, and recording fits get their figure.
#[test]
fn plots_are_what_their_path_says() {
    let dir = tempfile::tempdir().unwrap();
    let t = trials();
    for (name, magic) in [
        ("fit.png", &b"\x89PNG\r\n\x1a\n"[..]),
        ("fit.svg", &b"<svg"[..]),
    ] {
        let p = dir.path().join(name);
        let (code, _, stderr) = gaitcal(&[
            "fit",
            "--height",
            "0.202",
            "--sensor",
            SENSOR,
            "--plot",
            p.to_str().unwrap(),
            &t[0],
            &t[1],
        ]);
        assert_eq!(code, 0, "{stderr}");
        let bytes = std::fs::read(&p).unwrap();
        assert!(bytes.starts_with(magic), "{name}");
    }
    let pdf = dir.path().join("fit.pdf");
    let (code, stdout, stderr) = gaitcal(&[
        "fit",
        "--height",
        "0.202",
        "--sensor",
        SENSOR,
        "--plot",
        pdf.to_str().unwrap(),
        &t[0],
    ]);
    assert_eq!(code, 2);
    assert!(stdout.is_empty() && stderr.contains(".svg") && stderr.contains(".png"));
    assert!(!pdf.exists());
    let svg = dir.path().join("walk.svg");
    let (code, _, stderr) = gaitcal(&[
        "fit",
        "fixtures/real/gaitmap/level_walk_lateral.csv",
        "--format",
        "gaitmap-left",
        "--rate",
        "204.8",
        "--targets",
        "fixtures/real/gaitmap/level_walk_targets_left.csv",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("RMS target error") && text.contains("estimated against known"));
}

/// Height only in a bracket that holds the optimum of four of the six trials on its edge: the
/// two that converge inside it do not make an answer (exit 1, one line why); with
/// --min-converged 2 the edge trials are still left out and the fit stands.
#[test]
fn a_fit_with_too_few_converged_trials_fails() {
    let t = trials();
    let mut a = vec![
        "fit",
        "--height",
        "0.202",
        "--bracket",
        "0.9,1.0",
        "--sensor",
        SENSOR,
    ];
    a.extend(t.iter().map(String::as_str));
    let (code, stdout, stderr) = gaitcal(&a);
    assert_eq!(code, 1, "{stdout}");
    assert!(
        stderr.contains("2 of 6 trials converged (6 needed") && stderr.contains("--bracket"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    a.extend(["--min-converged", "2"]);
    let (code, _, stderr) = gaitcal(&a);
    assert_eq!(code, 0, "{stderr}");
}

/// The same warning of six trials is one line with the range of its figure, not six.
#[test]
fn repeated_warnings_are_grouped() {
    let t = trials();
    let mut a = vec![
        "fit",
        "--height",
        "0.202",
        "--bracket",
        "0.9,1.0",
        "--min-converged",
        "2",
        "--sensor",
        SENSOR,
    ];
    a.extend(t.iter().map(String::as_str));
    let (_, stdout, _) = gaitcal(&a);
    let info: Vec<&str> = stdout
        .lines()
        .filter(|l| l.contains("too little information"))
        .collect();
    assert_eq!(info.len(), 1, "{stdout}");
    assert!(
        info[0].contains("6 trials at 1000 Hz") && info[0].contains("0.08–0.28 mm"),
        "{}",
        info[0]
    );
    assert!(stdout.contains("gaitcal fit: 6 trials"));
    let (_, stdout, _) = gaitcal(&["fit", "--height", "0.202", "--sensor", SENSOR, &t[0]]);
    assert!(stdout.contains("gaitcal fit: 1 trial,"), "{stdout}");
}

/// A six-axis file given without --format: the error says which --format to give, and
/// internal names stay inside.
#[test]
fn messages_name_the_format_and_the_quantity() {
    for (file, format) in [
        (STAIRS, "--format gaitmap-left or gaitmap-right"),
        (
            "fixtures/real/imucal/ferraris_session.csv",
            "--format imucal",
        ),
        (
            "fixtures/real/pyshoe/2017-11-22-11-22-03.csv",
            "--format pyshoe",
        ),
    ] {
        for cmd in [
            vec!["fit", "--height", "0.2", file],
            vec!["stairs", file],
            vec!["track", file, "--sensitivity", "1"],
        ] {
            let (code, _, stderr) = gaitcal(&cmd);
            assert_eq!(code, 2, "{cmd:?}");
            assert!(stderr.contains(format), "{cmd:?}: {stderr}");
        }
    }
    let (code, _, stderr) = gaitcal(&[
        "fit",
        "fixtures/real/gaitmap/level_walk_lateral.csv",
        "--format",
        "gaitmap-left",
        "--total-distance",
        "30",
        "--map",
        "gyro_x=nothing:dps",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("(the gyroscope x)") && !stderr.contains("Gyro("),
        "{stderr}"
    );
    let (_, _, stderr) = gaitcal(&["calibrate", "gyro", "fixtures/lab/gyro_turn_90.csv"]);
    assert!(!stderr.contains("Gyro("), "{stderr}");
}

/// `calibrate ferraris` writes a six-axis calibration; `--sensor` applies it to a raw
/// recording (another figure than without), and a trial's sensor file there is refused.
#[test]
fn a_ferraris_calibration_applies_to_recordings() {
    let dir = tempfile::tempdir().unwrap();
    let imu = dir.path().join("imu.json");
    let (code, stdout, stderr) = gaitcal(&[
        "calibrate",
        "ferraris",
        "fixtures/real/imucal/ferraris_session.csv",
        "--rate",
        "102.4",
        "--sections",
        "fixtures/real/imucal/ferraris_sections.json",
        "--sensor",
        imu.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("at most 0.15 % from g"), "{stdout}");
    let cal: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&imu).unwrap()).unwrap();
    assert_eq!(cal["schema"], "gaitcal.imu6.v1");
    let climb = |extra: &[&str]| {
        let mut a = vec!["stairs", STAIRS, "--format", "gaitmap-left", "--json"];
        a.extend(extra);
        let (code, stdout, stderr) = gaitcal(&a);
        assert_eq!(code, 0, "{stderr}");
        let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        j["vertical_m"].as_f64().unwrap()
    };
    assert!((climb(&[]) - climb(&["--sensor", imu.to_str().unwrap()])).abs() > 1e-3);
    let (code, _, stderr) = gaitcal(&[
        "stairs",
        STAIRS,
        "--format",
        "gaitmap-left",
        "--sensor",
        SENSOR,
    ]);
    assert_eq!(code, 2);
    assert!(stderr.contains("gaitcal.imu6.v1"), "{stderr}");
}

/// `--rates` on a recording is a decimation study: one row per rate reached by a whole factor,
/// in the table, the JSON and a plot; a rate no factor reaches is refused.
#[test]
fn a_recording_fit_at_several_rates() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("rates.svg");
    let walk = [
        "fit",
        "fixtures/real/gaitmap/level_walk_lateral.csv",
        "--format",
        "gaitmap-left",
        "--rate",
        "204.8",
        "--targets",
        "fixtures/real/gaitmap/level_walk_targets_left.csv",
        "--axes",
        "all",
        "--rates",
    ];
    let mut a = walk.to_vec();
    a.extend(["204.8,102.4,51.2", "--json"]);
    let (code, stdout, stderr) = gaitcal(&a);
    assert_eq!(code, 0, "{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(j["schema"], "gaitcal.recording-rates.v1");
    let rates = j["rates"].as_array().unwrap();
    let q: Vec<u64> = rates
        .iter()
        .map(|r| r["decimation"].as_u64().unwrap())
        .collect();
    assert_eq!(q, [1, 2, 4]);
    // The native rate is the plain fit's S.
    let mut a = walk[..walk.len() - 1].to_vec();
    a.push("--json");
    let (code, stdout, stderr) = gaitcal(&a);
    assert_eq!(code, 0, "{stderr}");
    let plain: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(plain["schema"], "gaitcal.recording-fit.v1");
    assert_eq!(rates[0]["sensitivity"], plain["sensitivity"]);
    let mut a = walk.to_vec();
    a.extend(["204.8,51.2", "--plot", svg.to_str().unwrap()]);
    let (code, stdout, _) = gaitcal(&a);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("at 2 rates") && stdout.contains("dx MAE (cm)"),
        "{stdout}"
    );
    assert!(
        std::fs::read_to_string(&svg)
            .unwrap()
            .contains("S against the rate")
    );
    let mut a = walk.to_vec();
    a.push("130");
    let (code, _, stderr) = gaitcal(&a);
    assert_eq!(code, 2);
    assert!(stderr.contains("130 Hz is not reached"), "{stderr}");
}

/// `stairs --rates` on a recording: the climb per rate; `--decimate-to` gives the same climb as
/// that rate's row; on a trial `--rates` is refused, and with `--plot` too.
#[test]
fn a_recording_climb_at_several_rates() {
    let base = [
        "stairs",
        STAIRS,
        "--format",
        "gaitmap-left",
        "--rise",
        "0.145",
        "--risers",
        "29",
        "--json",
    ];
    let mut a = base.to_vec();
    a.extend(["--rates", "204.8,102.4"]);
    let (code, stdout, stderr) = gaitcal(&a);
    assert_eq!(code, 0, "{stderr}");
    let j: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let rows = j.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[1]["decimation"], 2);
    let mut a = base.to_vec();
    a.extend(["--decimate-to", "102.4"]);
    let (code, stdout, _) = gaitcal(&a);
    assert_eq!(code, 0);
    let one: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(one["vertical_m"], rows[1]["report"]["vertical_m"]);
    assert_ne!(one["vertical_m"], rows[0]["report"]["vertical_m"]);
    let mut a = base.to_vec();
    a.extend(["--rates", "102.4", "--plot", "x.svg"]);
    assert_eq!(gaitcal(&a).0, 2);
    let (code, _, stderr) = gaitcal(&[
        "stairs",
        "fixtures/stepup/trial_01.csv",
        "--sensitivity",
        "0.64",
        "--sensor",
        SENSOR,
        "--rates",
        "500",
    ]);
    assert_eq!(code, 2);
    assert!(
        stderr.contains("--rates does not apply to a trial"),
        "{stderr}"
    );
}

/// The paper's early stop: all six trials stop together and count as converged, with no
/// "not identified" warning for a trial that has a solution.
#[test]
fn the_early_stop_gives_no_false_warning() {
    let t = trials();
    let mut a = vec![
        "fit",
        "--height",
        "0.202",
        "--distance",
        "0.30",
        "--stop-at-error",
        "0.02",
        "--sensor",
        SENSOR,
    ];
    a.extend(t.iter().map(String::as_str));
    let (code, stdout, stderr) = gaitcal(&a);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stdout.contains("6/6") && stdout.contains("stopped_early"),
        "{stdout}"
    );
    assert!(!stdout.contains("not identified"), "{stdout}");
}

/// `gaitcal strides` reads in chunks and gives `stairs`'s strides (the in-memory path) exactly;
/// what does not apply to a chunked read is refused before any output.
#[test]
fn strides_in_chunks_are_the_in_memory_strides() {
    let rec = fixture("real/pyshoe/2017-11-22-11-22-03.csv");
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("strides.csv");
    let csv_arg = csv.display().to_string();
    let common = ["--format", "pyshoe", "--rate", "200.0014"];
    let (code, chunked, err) = gaitcal(
        &[
            &[
                "strides",
                rec.as_str(),
                "--json",
                "--chunk-samples",
                "1024",
                "--csv",
                &csv_arg,
            ][..],
            &common[..],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    let (code, whole, err) =
        gaitcal(&[&["stairs", rec.as_str(), "--json"][..], &common[..]].concat());
    assert_eq!(code, 0, "{err}");
    let chunked: serde_json::Value = serde_json::from_str(&chunked).unwrap();
    let whole: serde_json::Value = serde_json::from_str(&whole).unwrap();
    assert_eq!(chunked["chunks"], 7);
    let (a, b) = (
        chunked["strides"].as_array().unwrap(),
        whole["strides"].as_array().unwrap(),
    );
    assert_eq!(a.len(), b.len());
    for (a, b) in a.iter().zip(b) {
        assert_eq!(a["start_s"], b["start_s"]);
        assert_eq!(a["spatial"]["horizontal_m"], b["dx_m"]);
        assert_eq!(a["spatial"]["dz_m"], b["dz_m"]);
    }
    let table = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(table.lines().count(), a.len() + 1);
    assert!(table.starts_with("start_s,end_s,sagittal_dx_m"), "{table}");
    for (flags, says) in [
        (
            vec!["--cutoff", "5"],
            "--cutoff does not apply to gaitcal strides",
        ),
        // A trial's sensor file is no six-axis calibration (an in-use S file applies:
        // tests/study.rs).
        (
            vec!["--sensor", SENSOR],
            "schema 'gaitcal.sensor.v1' is neither gaitcal.imu6.v1 nor gaitcal.imu6.v2",
        ),
        (vec!["--axes", "all"], "--axes does not apply"),
    ] {
        let (code, out, err) =
            gaitcal(&[&["strides", rec.as_str()][..], &common[..], &flags[..]].concat());
        assert_eq!((code, out.as_str()), (2, ""), "{flags:?}");
        assert!(err.contains(says), "{err}");
    }
    let (code, _, err) = gaitcal(&["strides", rec.as_str()]);
    assert_eq!(code, 2);
    assert!(
        err.contains("give the recording's --format or --map"),
        "{err}"
    );
}

/// `--jobs` beyond the machine's cores is capped with a warning (100,000 threads took over a
/// minute to start), and the fit is the same as with the cores.
#[test]
fn jobs_beyond_the_cores_are_capped() {
    let trial = fixture("stepup/trial_01.csv");
    let args = |jobs: &'static str| {
        vec![
            "fit",
            "--height",
            "0.202",
            "--distance",
            "0.3",
            "--json",
            "--sensor",
            SENSOR,
            "--jobs",
            jobs,
            trial.as_str(),
        ]
    };
    let started = std::time::Instant::now();
    let (code, many, err) = gaitcal(&args("100000"));
    assert!(started.elapsed().as_secs() < 30, "{:?}", started.elapsed());
    assert_eq!(code, 0, "{err}");
    assert!(many.contains("100000 jobs asked"), "{many}");
    let (_, one, _) = gaitcal(&args("1"));
    let s = |text: &str| {
        serde_json::from_str::<serde_json::Value>(text).unwrap()["rates"][0]["sensitivity"].clone()
    };
    assert!(s(&one).is_f64());
    assert_eq!(s(&many), s(&one));
}

/// `gaitcal fit REC --targets T --stream N` is the fit read whole, JSON for JSON; what needs
/// the whole recording is refused with --stream, and --stream is refused on trials.
#[test]
fn a_fit_in_chunks_is_the_fit_read_whole() {
    let rec = fixture("real/pyshoe/2017-11-22-11-30-14.csv");
    let targets = fixture("real/pyshoe/2017-11-22-11-30-14_targets.csv");
    let args = [
        "fit",
        rec.as_str(),
        "--format",
        "pyshoe",
        "--rate",
        "200.0011",
        "--targets",
        targets.as_str(),
        "--axes",
        "all",
        "--json",
    ];
    let (code, whole, err) = gaitcal(&args);
    assert_eq!(code, 0, "{err}");
    let (code, chunked, err) =
        gaitcal(&[&args[..], &["--stream", "--chunk-samples", "1024"]].concat());
    assert_eq!(code, 0, "{err}");
    assert_eq!(chunked, whole);
    for (extra, says) in [
        (
            vec!["--total-distance", "30"],
            "--total-distance does not apply to a recording read in chunks",
        ),
        (
            vec!["--rates", "200,100"],
            "--rates does not apply to a recording read in chunks",
        ),
    ] {
        let (code, out, err) = gaitcal(&[&args[..], &["--stream"], &extra[..]].concat());
        assert_eq!((code, out.as_str()), (2, ""), "{extra:?}");
        assert!(err.contains(says), "{err}");
    }
    let trial = fixture("stepup/trial_01.csv");
    let (code, _, err) = gaitcal(&[
        "fit",
        "--height",
        "0.2",
        "--sensor",
        SENSOR,
        "--stream",
        trial.as_str(),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("--stream does not apply to the paper's trials"),
        "{err}"
    );
}
