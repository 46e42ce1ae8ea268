//! Each subcommand's help lists what applies to it: every shared pipeline option its help shows
//! is taken by some input it reads, and every one it leaves out is refused (exit 2) by every
//! input. The table the helps are built from (`NOT_APPLICABLE` in main.rs) is held to the runs.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod common;
use common::gaitcal;

use assert_cmd::Command;

/// The shared pipeline options, each with a value it may take (`--sensor` applies to every
/// subcommand, and is checked as shown only).
const PIPELINE: &[(&str, Option<&str>)] = &[
    ("--cutoff", Some("20")),
    ("--padding", Some("scipy")),
    ("--drift", Some("linear")),
    ("--rate", Some("200")),
    ("--g0", Some("9.8")),
    ("--format", Some("pyshoe")),
    ("--map", Some("gyro_x=gyro_x:radps")),
    ("--header-rows", Some("1")),
    ("--stance-dps", Some("30")),
    ("--detector", Some("shoe")),
    ("--no-rhythm", None),
    ("--allow-missed-stances", None),
    ("--axes", Some("pitch")),
    ("--no-impact-step", None),
    ("--no-tilt-correction", None),
];

const TRIAL: &str = "fixtures/stepup/trial_01.csv";
const SENSOR: &str = "fixtures/stepup/sensor.json";
const REC: &str = "fixtures/real/pyshoe/2017-11-22-11-22-03.csv";
const TARGETS: &str = "fixtures/real/pyshoe/2017-11-22-11-22-03_targets.csv";
const FOOTFALLS: &str = "fixtures/real/pyshoe/2017-11-22-11-22-03_footfalls.csv";

/// Each subcommand with the inputs it reads (a trial, a recording, or both).
fn subcommands() -> Vec<(&'static str, Vec<Vec<&'static str>>)> {
    let trial_fit = vec!["fit", TRIAL, "--height", "0.202", "--sensor", SENSOR];
    let recording_fit = vec!["fit", REC, "--format", "pyshoe", "--targets", TARGETS];
    let trial_stairs = vec!["stairs", TRIAL, "--sensitivity", "0.68", "--sensor", SENSOR];
    vec![
        ("fit", vec![trial_fit, recording_fit]),
        (
            "stairs",
            vec![trial_stairs, vec!["stairs", REC, "--format", "pyshoe"]],
        ),
        (
            "track",
            vec![vec![
                "track",
                TRIAL,
                "--sensitivity",
                "0.68",
                "--sensor",
                SENSOR,
            ]],
        ),
        ("strides", vec![vec!["strides", REC, "--format", "pyshoe"]]),
        (
            "compare",
            vec![vec![
                "compare",
                REC,
                "--format",
                "pyshoe",
                "--reference",
                FOOTFALLS,
            ]],
        ),
        (
            "trajectory",
            vec![vec!["trajectory", REC, "--format", "pyshoe"]],
        ),
    ]
}

/// The subcommands with options of their own only (none of the pipeline's), nested ones named
/// with their parent.
const OWN_OPTIONS_ONLY: &[&str] = &[
    "simulate",
    "calibrate accel",
    "calibrate gyro",
    "calibrate temperature",
    "calibrate ferraris",
];

/// The subcommands a help lists.
fn listed(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .map(String::from)
        .collect()
}

fn help_of(path: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_gaitcal"))
        .args(path)
        .arg("--help")
        .output()
        .unwrap();
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Every subcommand is checked: those that take the pipeline's options by the runs below,
/// the others by showing none of them. A new subcommand must join one list or the other.
#[test]
fn every_subcommand_is_covered() {
    let checked: Vec<&str> = subcommands().iter().map(|(n, _)| *n).collect();
    let mut all = Vec::new();
    for top in listed(&help_of(&[])) {
        let nested = listed(&help_of(&[&top]));
        if nested.is_empty() {
            all.push(top);
        } else {
            all.extend(nested.iter().map(|n| format!("{top} {n}")));
        }
    }
    for name in &all {
        if checked.contains(&name.as_str()) {
            continue;
        }
        assert!(
            OWN_OPTIONS_ONLY.contains(&name.as_str()),
            "{name} is in no list"
        );
        let path: Vec<&str> = name.split(' ').collect();
        let help = shown(&help_of(&path));
        for (flag, _) in PIPELINE.iter().filter(|(f, _)| {
            // The lab commands' own --format (a session's layout), --rate and --g0.
            !["--format", "--rate", "--g0"].contains(f)
        }) {
            assert!(!help.iter().any(|f| f == flag), "{name} shows {flag}");
        }
    }
    assert_eq!(all.len(), checked.len() + OWN_OPTIONS_ONLY.len(), "{all:?}");
}

/// The long options a help lists.
fn shown(help: &str) -> Vec<String> {
    help.lines()
        .filter_map(|l| l.trim_start().strip_prefix("--"))
        .map(|l| format!("--{}", l.split([' ', '<']).next().unwrap_or("")))
        .collect()
}

#[test]
fn every_option_in_every_help_applies_and_every_other_is_refused() {
    for (name, inputs) in subcommands() {
        let out = Command::new(env!("CARGO_BIN_EXE_gaitcal"))
            .args([name, "--help"])
            .output()
            .unwrap();
        let help = shown(&String::from_utf8_lossy(&out.stdout));
        assert!(help.iter().any(|f| f == "--sensor"), "{name}: {help:?}");
        for (flag, value) in PIPELINE {
            let runs: Vec<(i32, String)> = inputs
                .iter()
                .filter(|base| !base.contains(flag))
                .map(|base| {
                    let mut args = base.clone();
                    args.push(flag);
                    args.extend(value);
                    let (code, _, err) = gaitcal(&args);
                    (code, err)
                })
                .collect();
            let refused = |(code, err): &(i32, String)| {
                *code == 2
                    && (err.contains("does not apply")
                        || err.contains("do not apply")
                        || err.contains("reconstructs one of the paper's trials"))
            };
            if help.iter().any(|f| f == flag) {
                // Taken by some input (a flag in every input's own arguments is taken).
                assert!(
                    runs.len() < inputs.len() || runs.iter().any(|r| !refused(r)),
                    "{name} shows {flag}, which every input refuses: {runs:?}"
                );
            } else {
                assert!(
                    !runs.is_empty() && runs.iter().all(refused),
                    "{name} hides {flag}, which some input takes: {runs:?}"
                );
            }
        }
    }
}

/// The recording-only subcommands' help does not offer the trial's format or its cut-off.
#[test]
fn a_recording_only_help_says_nothing_of_trials() {
    for name in ["strides", "compare", "trajectory"] {
        let out = Command::new(env!("CARGO_BIN_EXE_gaitcal"))
            .args([name, "--help"])
            .output()
            .unwrap();
        let help = String::from_utf8_lossy(&out.stdout);
        for absent in [
            "[default: trial]",
            "15 Hz",
            "--padding",
            "--allow-missed-stances",
        ] {
            assert!(!help.contains(absent), "{name} --help shows {absent}");
        }
    }
    let out = Command::new(env!("CARGO_BIN_EXE_gaitcal"))
        .args(["track", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    for absent in ["--format", "--map", "Six-axis"] {
        assert!(!help.contains(absent), "track --help shows {absent}");
    }
}
