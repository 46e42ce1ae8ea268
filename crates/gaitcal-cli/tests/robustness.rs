//! Bad input, case by case: the exit code, the message, and that nothing panics, nothing is
//! overwritten and nothing is left half-written. Each case is a row of the table in docs/bad-input.md
//! "Bad input and what gaitcal does", and the test checks that the two lists are the same.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]
mod common;
use common::{fixture, root};

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use assert_cmd::Command;

/// The rows of a clean trial (header first).
fn trial_lines() -> Vec<String> {
    std::fs::read_to_string(fixture("stepup/trial_01.csv"))
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// The trial with cell (row, column) of the data rows replaced.
fn with_cell(row: usize, col: usize, value: &str) -> String {
    let mut l = trial_lines();
    let mut cells: Vec<String> = l[row + 1].split(',').map(str::to_string).collect();
    cells[col] = value.to_string();
    l[row + 1] = cells.join(",");
    l.join("\n") + "\n"
}

fn joined(l: &[String]) -> String {
    l.join("\n") + "\n"
}

/// What a case writes into its folder before it runs.
enum Input {
    Text(&'static str, String),
    Bytes(&'static str, Vec<u8>),
    Sparse(&'static str, u64),
}

struct Case {
    id: &'static str,
    inputs: Vec<Input>,
    /// Arguments; `@name` is a file of the case's folder, `%name` a fixture.
    args: Vec<&'static str>,
    code: i32,
    /// Each must appear in stderr (for code 0, in stdout or stderr).
    says: Vec<&'static str>,
}

fn case(
    id: &'static str,
    inputs: Vec<Input>,
    args: &[&'static str],
    code: i32,
    says: &[&'static str],
) -> Case {
    Case {
        id,
        inputs,
        args: args.to_vec(),
        code,
        says: says.to_vec(),
    }
}

const FIT: [&str; 5] = [
    "fit",
    "--height",
    "0.202",
    "--sensor",
    "%stepup/sensor.json",
];

fn fit(file: &'static str) -> Vec<&'static str> {
    let mut a = FIT.to_vec();
    a.push(file);
    a
}

/// `fit --height 0.2 --sensor SENSOR` on the first step-up trial.
fn with_sensor(sensor: &'static str) -> Vec<&'static str> {
    vec![
        "fit",
        "--height",
        "0.2",
        "--sensor",
        sensor,
        "%stepup/trial_01.csv",
    ]
}

/// `fit ARGS --sensor …` on the first step-up trial, with the fixtures' sensor file.
fn fit_with(args: &[&'static str]) -> Vec<&'static str> {
    let mut a = vec!["fit"];
    a.extend(args);
    a.extend(["--sensor", "%stepup/sensor.json", "%stepup/trial_01.csv"]);
    a
}

/// The imucal session's sections with one section's range replaced.
fn sections_with(name: &str, start: usize, end: usize) -> String {
    let text = std::fs::read_to_string(fixture("real/imucal/ferraris_sections.json")).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v[name] = serde_json::json!({"start": start, "end": end});
    v.to_string()
}

const FERRARIS: [&str; 7] = [
    "calibrate",
    "ferraris",
    "%real/imucal/ferraris_session.csv",
    "--rate",
    "102.4",
    "--sections",
    "@s.json",
];

/// A PyShoe trial with every data row's cells passed through `f` (cells, row index).
fn pyshoe_with(f: impl Fn(&mut Vec<String>, usize)) -> String {
    let text = std::fs::read_to_string(fixture("real/pyshoe/2017-11-22-11-22-03.csv")).unwrap();
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        if i == 0 {
            out.push(line.to_string());
            continue;
        }
        let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
        f(&mut cells, i - 1);
        out.push(cells.join(","));
    }
    out.join("\n") + "\n"
}

/// A PyShoe trial (over 1 MiB) with lone-CR line ends, and a comment line after the header padded so that
/// a CR is the last byte of the chunked reader's first 1 MiB buffer (its next byte, which says
/// whether a LF follows, is only in the next).
/// With `bad_row`, that data row's gyro_y cell is not a number.
fn cr_at_buffer_end(bad_row: Option<usize>) -> String {
    const BUFFER: usize = 1 << 20;
    let text = std::fs::read_to_string(fixture("real/pyshoe/2017-11-22-11-30-14.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if let Some(row) = bad_row {
        let mut cells: Vec<&str> = lines[row + 1].split(',').collect();
        cells[5] = "x";
        lines[row + 1] = cells.join(",");
    }
    let text = lines.join("\r") + "\r";
    let header_end = text.find('\r').unwrap() + 1;
    let (header, rest) = text.split_at(header_end);
    let base = header.len() + "#\r".len();
    let cr = rest
        .match_indices('\r')
        .map(|(k, _)| k)
        .take_while(|k| base + k < BUFFER)
        .last()
        .unwrap();
    let padded = format!("{header}#{}\r{rest}", "x".repeat(BUFFER - 1 - base - cr));
    assert_eq!(padded.as_bytes()[BUFFER - 1], b'\r');
    padded
}

/// A `.npy` file's bytes: its header (padded to 64 bytes) and `data` zero bytes.
fn npy(descr: &str, shape: &str, data: usize) -> Vec<u8> {
    let mut header = format!("{{'descr': {descr}, 'fortran_order': False, 'shape': {shape}, }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.resize(out.len() + data, 0);
    out
}

fn cases() -> Vec<Case> {
    use Input::*;
    let lines = trial_lines();
    let header = lines[0].clone();
    let mut swapped = lines.clone();
    swapped.swap(21, 22);
    let mut repeated = lines.clone();
    let t20 = repeated[21].split(',').next().unwrap().to_string();
    repeated[22] = format!("{t20},{}", repeated[22].split_once(',').unwrap().1);
    let mut dropped = lines.clone();
    dropped.drain(501..521);
    let sensor: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(fixture("stepup/sensor.json")).unwrap())
            .unwrap();
    let edited = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut s = sensor.clone();
        f(&mut s);
        s.to_string()
    };
    let clipped = {
        let mut l = lines.clone();
        for row in l.iter_mut().skip(1) {
            let mut c: Vec<String> = row.split(',').map(str::to_string).collect();
            if c[2].parse::<f64>().unwrap() > 2515.0 {
                c[2] = "4999.0".into();
            }
            *row = c.join(",");
        }
        joined(&l)
    };
    let stairs = "%real/gaitmap/stair_up_instep.csv";
    let walk = "%real/gaitmap/level_walk_lateral.csv";
    let pyshoe = "%real/pyshoe/2017-11-22-11-22-03.csv";
    let mut v = vec![
        case(
            "missing-file",
            vec![],
            &fit("@nosuch.csv"),
            2,
            &["nosuch.csv", "No such file"],
        ),
        case(
            "empty-file",
            vec![Text("t.csv", String::new())],
            &fit("@t.csv"),
            2,
            &["t.csv", "empty"],
        ),
        case(
            "header-only",
            vec![Text("t.csv", format!("{header}\n"))],
            &fit("@t.csv"),
            2,
            &["t.csv:1", "no data rows"],
        ),
        case(
            "utf8-bom",
            vec![Text("t.csv", format!("\u{feff}{}", joined(&lines)))],
            &fit("@t.csv"),
            0,
            &["0.6"],
        ),
        case(
            "crlf",
            vec![Text("t.csv", lines.join("\r\n") + "\r\n")],
            &fit("@t.csv"),
            0,
            &["0.6"],
        ),
        case(
            "semicolon",
            vec![Text(
                "t.csv",
                joined(
                    &lines
                        .iter()
                        .map(|l| l.replace(',', ";"))
                        .collect::<Vec<_>>(),
                ),
            )],
            &fit("@t.csv"),
            2,
            &["t.csv:1", "';' as its delimiter"],
        ),
        case(
            "non-utf8",
            vec![Bytes("t.csv", {
                let mut b = joined(&lines[..100]).into_bytes();
                b.extend(b"0.1,\xff\xfe,1,2,3\n");
                b
            })],
            &fit("@t.csv"),
            2,
            &["t.csv:101:2", "not valid UTF-8"],
        ),
        case(
            "missing-column",
            vec![Text(
                "t.csv",
                joined(
                    &lines
                        .iter()
                        .map(|l| {
                            let c: Vec<&str> = l.split(',').collect();
                            [&c[..1], &c[2..]].concat().join(",")
                        })
                        .collect::<Vec<_>>(),
                ),
            )],
            &fit("@t.csv"),
            2,
            &["t.csv:1", "missing column", "gyro"],
        ),
        case(
            "duplicate-column",
            vec![Text(
                "t.csv",
                joined(
                    &lines
                        .iter()
                        .map(|l| format!("{l},{}", l.split(',').nth(1).unwrap()))
                        .collect::<Vec<_>>(),
                ),
            )],
            &fit("@t.csv"),
            2,
            &["t.csv:1:6", "duplicate column 'gyro_mV'"],
        ),
        case(
            "unknown-unit",
            vec![Text(
                "t.csv",
                joined(&lines).replacen("gyro_mV", "gyro_furlongs", 1),
            )],
            &fit("@t.csv"),
            2,
            &["t.csv:1:2", "unknown unit suffix 'furlongs'"],
        ),
        case(
            "non-numeric",
            vec![Text("t.csv", with_cell(10, 2, "abc"))],
            &fit("@t.csv"),
            2,
            &["t.csv:12:3", "acc_x_mV", "'abc'"],
        ),
        case(
            "nan-cell",
            vec![Text("t.csv", with_cell(10, 2, "NaN"))],
            &fit("@t.csv"),
            2,
            &["t.csv:12:3", "'NaN' is not a finite number"],
        ),
        case(
            "inf-cell",
            vec![Text("t.csv", with_cell(10, 3, "-inf"))],
            &fit("@t.csv"),
            2,
            &["t.csv:12:4", "'-inf' is not a finite number"],
        ),
        case(
            "time-not-increasing",
            vec![Text("t.csv", joined(&swapped))],
            &fit("@t.csv"),
            2,
            &["t.csv:23", "time_s does not increase"],
        ),
        case(
            "time-repeats",
            vec![Text("t.csv", joined(&repeated))],
            &fit("@t.csv"),
            2,
            &["t.csv:23", "does not increase"],
        ),
        case(
            "dropped-packets",
            vec![Text("t.csv", joined(&dropped))],
            &fit("@t.csv"),
            2,
            &["t.csv:502", "non-uniform sampling", "dropped samples"],
        ),
        case(
            "rate-not-divisible",
            vec![],
            &fit_with(&["--height", "0.202", "--rates", "300"]),
            2,
            &["cannot decimate 1000 Hz to 300 Hz"],
        ),
        case(
            "shorter-than-pad",
            vec![Text("t.csv", joined(&lines[..6]))],
            &fit("@t.csv"),
            2,
            &["t.csv", "filter's pad", "at least 10"],
        ),
        case(
            "no-still-start",
            vec![Text(
                "t.csv",
                joined(&[&lines[..1], &lines[1081..]].concat()),
            )],
            &fit("@t.csv"),
            2,
            &["t.csv", "no still period at the start"],
        ),
        case(
            "never-stops",
            vec![Text("t.csv", joined(&lines[..2400]))],
            &fit("@t.csv"),
            2,
            &["t.csv", "the motion never stops"],
        ),
        case(
            "clipped-channel",
            vec![Text("t.csv", clipped)],
            &fit("@t.csv"),
            1,
            &["acc_x is held at 4999, a rail of its unit"],
        ),
        case(
            "sensor-missing",
            vec![],
            &with_sensor("@nosuch.json"),
            2,
            &["nosuch.json", "No such file"],
        ),
        case(
            "sensor-not-json",
            vec![Text("s.json", "{ nope".into())],
            &with_sensor("@s.json"),
            2,
            &["s.json:1:", "not valid JSON"],
        ),
        case(
            "sensor-bom-crlf",
            vec![Text(
                "s.json",
                format!(
                    "\u{feff}{}",
                    std::fs::read_to_string(fixture("stepup/sensor.json"))
                        .unwrap()
                        .replace('\n', "\r\n")
                ),
            )],
            &with_sensor("@s.json"),
            0,
            &["0.5902", "1/1"],
        ),
        case(
            "sensor-wrong-schema",
            vec![Text("s.json", edited(&|s| s["schema"] = "other.v1".into()))],
            &with_sensor("@s.json"),
            2,
            &["s.json", "expected 'gaitcal.sensor.v1'"],
        ),
        case(
            "sensor-wrong-version",
            vec![Text(
                "s.json",
                edited(&|s| s["schema"] = "gaitcal.sensor.v2".into()),
            )],
            &with_sensor("@s.json"),
            2,
            &["s.json", "unsupported schema version"],
        ),
        case(
            "sensor-missing-key",
            vec![Text(
                "s.json",
                edited(&|s| {
                    s["gyro"].as_object_mut().unwrap().remove("unit");
                }),
            )],
            &with_sensor("@s.json"),
            2,
            &["s.json:1:", "missing field `unit`"],
        ),
        case(
            "sensor-unknown-key",
            vec![Text(
                "s.json",
                edited(&|s| s["gyro"]["sensitivity"] = 0.7.into()),
            )],
            &with_sensor("@s.json"),
            2,
            &["s.json:1:", "unknown field `sensitivity`"],
        ),
        case(
            "sensor-unit-mismatch",
            vec![Text(
                "s.json",
                edited(&|s| s["gyro"]["unit"] = "dps".into()),
            )],
            &with_sensor("@s.json"),
            2,
            &[
                "s.json",
                "gyroscope unit (dps) does not match the trial's gyro column (mV)",
            ],
        ),
        case(
            "bracket-without-optimum",
            vec![],
            &fit_with(&["--height", "0.202", "--bracket", "0.3,0.4"]),
            1,
            &["no trial converged", "bracket"],
        ),
        case(
            "target-negative",
            vec![],
            &fit_with(&["--height=-0.2"]),
            2,
            &["height target -0.2 m is not a step height"],
        ),
        case(
            "target-zero",
            vec![],
            &fit_with(&["--distance", "0"]),
            2,
            &["distance target 0 m must be > 0"],
        ),
        case(
            "target-nan",
            vec![],
            &fit_with(&["--height", "NaN"]),
            2,
            &["height target NaN m"],
        ),
        case(
            "target-absurd",
            vec![],
            &fit_with(&["--height", "5"]),
            2,
            &["height target 5 m is not a step height"],
        ),
        case(
            "recording-target-absurd",
            vec![],
            &[
                "fit",
                stairs,
                "--format",
                "gaitmap-left",
                "--total-height",
                "30",
            ],
            2,
            &["dz 30 m is not a climb", "20 strides"],
        ),
        case(
            "targets-duplicated",
            vec![Text(
                "t.csv",
                "start_s,end_s,dx_m\n4.4,5.4,1.3\n4.4,5.4,1.3\n".into(),
            )],
            &[
                "fit",
                stairs,
                "--format",
                "gaitmap-left",
                "--targets",
                "@t.csv",
            ],
            2,
            &["targets 1 and 2", "span the same strides"],
        ),
        case(
            "bracket-absurd",
            vec![],
            &[
                "fit",
                stairs,
                "--format",
                "gaitmap-left",
                "--total-height",
                "4.205",
                "--bracket",
                "1e-9,1e9",
            ],
            2,
            &["must lie within [0.1, 10]"],
        ),
        case(
            "recording-huge-cell",
            vec![Text(
                "r.csv",
                pyshoe_with(|c, i| {
                    if i == 500 {
                        c[4] = "1e300".into()
                    }
                }),
            )],
            &["stairs", "@r.csv", "--format", "pyshoe"],
            2,
            &[
                "r.csv:502:5 (column 'gyro_x')",
                "1.0000e300 rad/s",
                "beyond any body-worn IMU's range",
            ],
        ),
        case(
            "recording-time-in-ms",
            vec![Text(
                "r.csv",
                pyshoe_with(|c, _| c[0] = format!("{}", c[0].parse::<f64>().unwrap() * 1000.0)),
            )],
            &["stairs", "@r.csv", "--format", "pyshoe"],
            2,
            &["0.2000 Hz is implausible", "--map time=COLUMN:s:0.001"],
        ),
        case(
            "recording-cut-off",
            vec![Text("r.csv", {
                // A logger stopped mid-row: the last line has 8 of its 11 fields, no line end.
                let text = pyshoe_with(|_, _| {});
                text.trim_end().rsplitn(4, ',').last().unwrap().to_string()
            })],
            &["stairs", "@r.csv", "--format", "pyshoe"],
            0,
            &[
                "r.csv:6491: the last line is cut off (8 of 11 fields, no line end)",
                "that sample is left out",
                "22 strides",
            ],
        ),
        case(
            "recording-acc-in-g",
            vec![Text(
                "r.csv",
                pyshoe_with(|c, _| {
                    for cell in &mut c[1..4] {
                        *cell = format!("{}", cell.parse::<f64>().unwrap() / 9.80665);
                    }
                }),
            )],
            &["stairs", "@r.csv", "--format", "pyshoe"],
            2,
            &["found 0 stances", "averages 1.3", "--map acc_x=COLUMN:g"],
        ),
        case(
            "recording-rate-disagrees",
            vec![],
            &["stairs", pyshoe, "--format", "pyshoe", "--rate", "100"],
            2,
            &["the time column says 200.0014 Hz but the rate given (--rate HZ) says 100 Hz"],
        ),
        case(
            "recording-rate-absurd",
            vec![],
            &[
                "stairs",
                walk,
                "--format",
                "gaitmap-left",
                "--rate",
                "0.001",
            ],
            2,
            &[
                "0.0010 Hz is implausible",
                "check the rate given (--rate HZ)",
            ],
        ),
        case(
            "map-twice",
            vec![],
            &[
                "stairs",
                stairs,
                "--format",
                "gaitmap-left",
                "--map",
                "gyro_y=left_sensor/gyr_y:dps",
                "--map",
                "gyro_y=left_sensor/gyr_x:dps",
            ],
            2,
            &["the gyroscope y is mapped twice"],
        ),
        case(
            "sections-still-over-turn",
            vec![Text(
                "s.json",
                r#"{"x_p":{"start":6700,"end":7200},"x_rot":{"start":6770,"end":7093}}"#.into(),
            )],
            &[
                "calibrate",
                "gyro",
                "%real/imucal/ferraris_session.csv",
                "--format",
                "imucal",
                "--rate",
                "102.4",
                "--axis",
                "x",
                "--sections",
                "@s.json",
                "--turn",
                "x_rot",
                "--angle",
                "-360",
            ],
            2,
            &[
                "section 'x_p' is not still",
                "deg/s (SD)",
                "check the sections file",
            ],
        ),
        case(
            "sections-no-still",
            vec![Text(
                "s.json",
                r#"{"x_rot":{"start":6770,"end":7093}}"#.into(),
            )],
            &[
                "calibrate",
                "gyro",
                "%real/imucal/ferraris_session.csv",
                "--format",
                "imucal",
                "--rate",
                "102.4",
                "--axis",
                "x",
                "--sections",
                "@s.json",
                "--turn",
                "x_rot",
                "--angle",
                "-360",
            ],
            2,
            &[
                "no still section",
                "the gyroscope offset cannot be measured",
            ],
        ),
        case(
            "stride-implausible",
            vec![],
            &[
                "stairs",
                "%real/pyshoe/2017-11-22-11-30-14.csv",
                "--format",
                "pyshoe",
                "--detector",
                "gyro",
                "--stance-dps",
                "10",
                "--no-rhythm",
            ],
            0,
            &[
                "1 of the 1 3-D strides are beyond what a foot can do in one stride",
                "stride 1 (2.01–42.34 s: dx ",
            ],
        ),
        case(
            "jobs-beyond-cores",
            vec![],
            &[
                "fit",
                "--height",
                "0.202",
                "--sensor",
                "%stepup/sensor.json",
                "--jobs",
                "100000",
                "%stepup/trial_01.csv",
            ],
            0,
            &["100000 jobs asked", "used: the machine's cores"],
        ),
        case(
            "parquet-not-complete",
            vec![Bytes(
                "rec.parquet",
                b"PAR1 a file cut off after its magic".to_vec(),
            )],
            &["strides", "@rec.parquet", "--format", "pyshoe"],
            2,
            &[
                "rec.parquet: cannot read it as Parquet",
                "not a complete Parquet file",
            ],
        ),
        case(
            "npy-cut-off",
            vec![Bytes("rec.npy", npy("'<f8'", "(1000, 7)", 800))],
            &["stairs", "@rec.npy", "--format", "pyshoe"],
            2,
            &["rec.npy: the array needs 56128 bytes but the file has 928: it is cut off"],
        ),
        case(
            "npy-text",
            vec![Bytes("rec.npy", npy("'<U8'", "(10, 7)", 2240))],
            &["stairs", "@rec.npy", "--format", "pyshoe"],
            2,
            &["rec.npy: the array holds the type '<U8': gaitcal reads numbers"],
        ),
        case(
            "recording-device",
            vec![],
            &["stairs", "/dev/zero", "--format", "pyshoe"],
            2,
            &["/dev/zero: binary data (NUL bytes)"],
        ),
        case(
            "stream-stride-implausible",
            vec![],
            &[
                "strides",
                "%real/pyshoe/2017-11-22-11-30-14.csv",
                "--format",
                "pyshoe",
                "--detector",
                "gyro",
                "--stance-dps",
                "10",
                "--no-rhythm",
            ],
            0,
            &[
                "1 of the 1 3-D strides are beyond what a foot can do in one stride",
                "stride 1 (2.01–42.34 s: dx ",
            ],
        ),
        case(
            "stream-device",
            vec![],
            &["strides", "/dev/zero", "--format", "pyshoe"],
            2,
            &["/dev/zero: not a regular file", "read twice"],
        ),
        case(
            "stream-chunk-too-small",
            vec![],
            &[
                "strides",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--chunk-samples",
                "10",
            ],
            2,
            &["a chunk of 10 samples is too small", "--chunk-samples"],
        ),
        case(
            "stream-bad-cell-late",
            vec![Text(
                "r.csv",
                pyshoe_with(|c, i| {
                    if i == 5000 {
                        c[5] = "x".into();
                    }
                }),
            )],
            &[
                "strides",
                "@r.csv",
                "--format",
                "pyshoe",
                "--chunk-samples",
                "1024",
            ],
            2,
            &["r.csv:5002:6", "gyro_y"],
        ),
        case(
            "stream-rate-changes",
            vec![Text(
                "r.csv",
                pyshoe_with(|c, i| {
                    // From sample 4000 on, the stamps step 10 ms, not 5: a second rate.
                    if i >= 4000 {
                        let t: f64 = c[0].parse().unwrap();
                        c[0] = format!("{}", t + (t - 20.0));
                    }
                }),
            )],
            &[
                "strides",
                "@r.csv",
                "--format",
                "pyshoe",
                "--chunk-samples",
                "1024",
            ],
            2,
            &["r.csv:3585", "the sampling rate drifts", "--rate HZ"],
        ),
        case(
            "stream-time-not-increasing",
            vec![Text(
                "r.csv",
                pyshoe_with(|c, i| {
                    if i == 2999 {
                        c[0] = format!("{}", c[0].parse::<f64>().unwrap() - 1.0);
                    }
                }),
            )],
            &[
                "strides",
                "@r.csv",
                "--format",
                "pyshoe",
                "--chunk-samples",
                "2048",
            ],
            2,
            // The file's line, not the chunk's, and the line before named relative to it.
            &["r.csv:3001: time_s does not increase", "on the line before"],
        ),
        case(
            "cr-line-ends",
            vec![Text(
                "r.csv",
                pyshoe_with(|c, i| {
                    if i == 5000 {
                        c[5] = "x".into();
                    }
                })
                .replace('\n', "\r"),
            )],
            &["stairs", "@r.csv", "--format", "pyshoe"],
            2,
            &["r.csv:5002:6", "gyro_y"],
        ),
        case(
            "stream-cr-line-ends",
            vec![Text("r.csv", cr_at_buffer_end(None))],
            &[
                "strides",
                "@r.csv",
                "--format",
                "pyshoe",
                "--chunk-samples",
                "1024",
            ],
            0,
            &[
                "36 stances, 35 strides",
                "path 48.69 m, height change -0.441 m",
            ],
        ),
        case(
            "stream-cr-bad-cell",
            // Data row 8900 is in a chunk after the buffer's end, on file line 8903 (after
            // the header and the comment line).
            vec![Text("r.csv", cr_at_buffer_end(Some(8900)))],
            &[
                "strides",
                "@r.csv",
                "--format",
                "pyshoe",
                "--chunk-samples",
                "1024",
            ],
            2,
            &["r.csv:8903:6", "gyro_y"],
        ),
        case(
            "header-of-commas",
            vec![Text("r.csv", ",".repeat(1 << 20) + "\n1\n")],
            &["stairs", "@r.csv", "--rate", "100"],
            2,
            &["r.csv:1: a line over 64 KiB"],
        ),
        case(
            "targets-line-too-long",
            vec![Text(
                "t.csv",
                format!("start_s,end_s,dx_m\n1,2,0.5\n{}\n", ",".repeat(1 << 17)),
            )],
            &[
                "fit",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--targets",
                "@t.csv",
            ],
            2,
            &["t.csv:3: a line over 64 KiB"],
        ),
        case(
            "redundant-total",
            vec![],
            &[
                "fit",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--targets",
                "%real/pyshoe/2017-11-22-11-22-03_targets.csv",
                "--total-distance",
                "27.339198",
            ],
            0,
            &[
                "target 23 (3.150–29.340 s) spans exactly the strides of targets 1–22",
                "left out of the fit",
            ],
        ),
        case(
            "huge-number",
            vec![],
            &[
                "fit",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--total-distance",
                "1e300",
            ],
            2,
            &["dx 1e300 m must be a distance"],
        ),
        case(
            "tiny-number",
            vec![],
            &[
                "stairs",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--rate",
                "1e-300",
            ],
            2,
            &["the time column says 200.0014 Hz but the rate given (--rate HZ) says 1e-300 Hz"],
        ),
        case(
            "fitted-rate-in-message",
            vec![],
            &[
                "stairs",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--cutoff",
                "150",
            ],
            2,
            &[
                "cut-off 150 Hz is at or above the Nyquist frequency 100.001 Hz of a 200.001 Hz signal",
            ],
        ),
        case(
            "targets-device",
            vec![],
            &[
                "fit",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--targets",
                "/dev/zero",
            ],
            2,
            &["/dev/zero: binary data (NUL bytes)"],
        ),
        case(
            "sections-device",
            vec![],
            &[
                "calibrate",
                "gyro",
                "%real/imucal/ferraris_session.csv",
                "--format",
                "imucal",
                "--rate",
                "102.4",
                "--axis",
                "y",
                "--sections",
                "/dev/zero",
                "--turn",
                "y_rot",
                "--angle",
                "-360",
            ],
            2,
            &["/dev/zero: binary data (NUL bytes)"],
        ),
        case(
            "targets-bom-crlf",
            vec![Text(
                "t.csv",
                format!(
                    "\u{feff}{}",
                    std::fs::read_to_string(fixture("real/pyshoe/2017-11-22-11-22-03_targets.csv"))
                        .unwrap()
                        .replace('\n', "\r\n")
                ),
            )],
            &[
                "fit",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--targets",
                "@t.csv",
            ],
            0,
            &["22 targets", "S = 0.9720"],
        ),
        case(
            "sections-bom",
            vec![Text(
                "s.json",
                format!(
                    "\u{feff}{}",
                    std::fs::read_to_string(fixture("real/imucal/ferraris_sections.json")).unwrap()
                ),
            )],
            &[
                "calibrate",
                "gyro",
                "%real/imucal/ferraris_session.csv",
                "--format",
                "imucal",
                "--rate",
                "102.4",
                "--axis",
                "y",
                "--sections",
                "@s.json",
                "--turn",
                "y_rot",
                "--angle",
                "-360",
            ],
            0,
            &["sensitivity 0.9824", "from 6 still sections"],
        ),
        case(
            "trial-cell-out-of-range",
            vec![Text("t.csv", with_cell(499, 1, "-1e6"))],
            &fit("@t.csv"),
            2,
            &[
                "t.csv:501: the column 'gyro_mV' reads -1.0000e6 mV, outside what any sensor gives (-100000 to 100000 mV)",
            ],
        ),
        case(
            "trial-temperature-out-of-range",
            vec![Text("t.csv", with_cell(499, 4, "1000"))],
            &fit("@t.csv"),
            2,
            &[
                "the column 'temp_C' reads 1.0000e3 °C, outside what any sensor gives (-60 to 150 °C)",
            ],
        ),
        case(
            "temperature-log-out-of-range",
            vec![Text("log.csv", {
                let text = std::fs::read_to_string(fixture("lab/temperature.csv")).unwrap();
                let mut l: Vec<String> = text.lines().map(str::to_string).collect();
                l[5] = "0.005,1e300,1310.1343".into();
                joined(&l)
            })],
            &["calibrate", "temperature", "@log.csv"],
            2,
            &["log.csv:6: the column 'temp_C' reads 1.0000e300 °C"],
        ),
        case(
            "accel-wrong-axis",
            vec![],
            &[
                "calibrate",
                "accel",
                "--up",
                "%lab/accel_x_up.csv",
                "--down",
                "%lab/accel_x_down.csv",
                "--axis",
                "z",
            ],
            2,
            &[
                "the z axis moves by only 0.3736 mV",
                "is the axis the one the poses pointed?",
            ],
        ),
        case(
            "gyro-angle-not-degrees",
            vec![],
            &[
                "calibrate",
                "gyro",
                "%lab/gyro_turn_90.csv",
                "--angle",
                "9000",
            ],
            2,
            &[
                "the turn of 9000° gives a sensitivity of 0.0068 mV/(deg/s)",
                "integrates to 91.4°",
            ],
        ),
        case(
            "sections-duplicate-name",
            vec![Text("s.json", {
                let text =
                    std::fs::read_to_string(fixture("real/imucal/ferraris_sections.json")).unwrap();
                text.replacen('{', "{\"z_rot\": {\"start\": 1, \"end\": 2}, ", 1)
            })],
            &FERRARIS,
            2,
            &["s.json: section 'z_rot' is given twice: give each section once"],
        ),
        case(
            "ferraris-still-over-turn",
            vec![Text("s.json", sections_with("x_p", 9205, 9512))],
            &FERRARIS,
            2,
            &["section 'x_p' is not still", "deg/s (SD)"],
        ),
        case(
            "ferraris-turn-that-does-not-turn",
            vec![Text("s.json", sections_with("z_rot", 9205, 9206))],
            &FERRARIS,
            2,
            &[
                "the gyroscope matrix would be near-singular",
                "the section 'z_rot' turns by only",
            ],
        ),
        case(
            "ferraris-turn-cut-mid-rotation",
            vec![Text("s.json", sections_with("z_rot", 9300, 9400))],
            &FERRARIS,
            2,
            &["the turn section 'z_rot' starts while turning (165.8 deg/s at its first sample"],
        ),
        case(
            "gyro-turn-cut-mid-rotation",
            vec![Text("s.json", sections_with("z_rot", 9300, 9400))],
            &[
                "calibrate",
                "gyro",
                "%real/imucal/ferraris_session.csv",
                "--format",
                "imucal",
                "--rate",
                "102.4",
                "--axis",
                "z",
                "--sections",
                "@s.json",
                "--turn",
                "z_rot",
                "--angle",
                "-360",
            ],
            2,
            &["the turn section 9300..9400 starts while turning"],
        ),
        case(
            "imu6-near-singular",
            vec![Text(
                "imu.json",
                r#"{"schema": "gaitcal.imu6.v1", "acc_offset_mps2": [0, 0, 0],
                "acc_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "gyro_offset_radps": [0, 0, 0],
                "gyro_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1e-6]], "g0": 9.80665}"#
                    .into(),
            )],
            &[
                "stairs",
                pyshoe,
                "--format",
                "pyshoe",
                "--sensor",
                "@imu.json",
            ],
            2,
            &["imu.json: the gyroscope matrix is near-singular (condition 1.000e6, over 3)"],
        ),
        case(
            "imu6-huge-offset",
            vec![Text(
                "imu.json",
                r#"{"schema": "gaitcal.imu6.v1", "acc_offset_mps2": [1e300, 0, 0],
                "acc_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "gyro_offset_radps": [0, 0, 0],
                "gyro_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "g0": 9.80665}"#
                    .into(),
            )],
            &[
                "stairs",
                pyshoe,
                "--format",
                "pyshoe",
                "--sensor",
                "@imu.json",
            ],
            2,
            &["the accelerometer offset 1.0000e300 m/s² is beyond any body-worn IMU's range"],
        ),
        case(
            "imu6-unknown-key",
            vec![Text(
                "imu.json",
                r#"{"schema": "gaitcal.imu6.v1", "acc_offset_mps2": [0, 0, 0],
                "acc_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "gyro_offset_radps": [0, 0, 0],
                "gyro_matrix": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "g0": 9.80665, "gain": 2}"#
                    .into(),
            )],
            &[
                "stairs",
                pyshoe,
                "--format",
                "pyshoe",
                "--sensor",
                "@imu.json",
            ],
            2,
            &["unknown field `gain`"],
        ),
        case(
            "accelerometer-zero",
            vec![Text(
                "r.csv",
                pyshoe_with(|c, _| {
                    c[1..4].iter_mut().for_each(|v| *v = "0".into());
                }),
            )],
            &[
                "stairs",
                "@r.csv",
                "--format",
                "pyshoe",
                "--detector",
                "gyro",
                "--correct-accel",
            ],
            2,
            &["the accelerometer reads 0.000 m/s² at rest, not gravity"],
        ),
        case(
            "output-special-file",
            vec![],
            &[
                "fit",
                "--height",
                "0.202",
                "--sensor",
                "%stepup/sensor.json",
                "--plot",
                "/dev/null",
                "%stepup/trial_01.csv",
            ],
            2,
            &["/dev/null: not a regular file"],
        ),
        case(
            "targets-file-negative",
            vec![Text("t.csv", "start_s,end_s,dx_m\n1,5,-2\n".into())],
            &[
                "fit",
                stairs,
                "--format",
                "gaitmap-left",
                "--targets",
                "@t.csv",
            ],
            2,
            &["dx -2 m must be a distance"],
        ),
        case(
            "huge-file",
            vec![Sparse("t.csv", 1 << 30)],
            &fit("@t.csv"),
            2,
            &["t.csv", "1024.0 MiB", "over the 512 MiB"],
        ),
        case(
            "output-folder-missing",
            vec![],
            &fit_with(&["--height", "0.202", "--plot", "@no/such/folder/fit.svg"]),
            2,
            &["fit.svg", "the output folder does not exist"],
        ),
        case(
            "output-no-permission",
            vec![],
            &fit_with(&["--height", "0.202", "--plot", "/sys/gaitcal-fit.svg"]),
            2,
            &["/sys/gaitcal-fit.svg", "Permission denied"],
        ),
        case(
            "recording-output-folder-missing",
            vec![],
            &[
                "fit",
                "%real/pyshoe/2017-11-22-11-22-03.csv",
                "--format",
                "pyshoe",
                "--targets",
                "%real/pyshoe/2017-11-22-11-22-03_targets.csv",
                "--plot",
                "@no/such/folder/fit.svg",
            ],
            2,
            &["fit.svg", "the output folder does not exist"],
        ),
        case(
            "output-is-targets",
            vec![Text(
                "t.svg",
                std::fs::read_to_string(
                    root().join("fixtures/real/pyshoe/2017-11-22-11-22-03_targets.csv"),
                )
                .unwrap(),
            )],
            &[
                "fit",
                pyshoe,
                "--format",
                "pyshoe",
                "--targets",
                "@t.svg",
                "--plot",
                "@t.svg",
            ],
            2,
            &["t.svg", "would overwrite an input file"],
        ),
        case(
            "targets-outside-recording",
            vec![Text(
                "t.csv",
                "start_s,end_s,dx_m\n3.15,4.35,1.2\n130.0,131.2,1.2\n".into(),
            )],
            &["fit", pyshoe, "--format", "pyshoe", "--targets", "@t.csv"],
            2,
            &["the target 2 (130.000–131.200 s) lies outside the recording (0.005–32.450 s)"],
        ),
        case(
            "huge-targets",
            vec![Sparse("t.csv", 32 << 20)],
            &["fit", pyshoe, "--format", "pyshoe", "--targets", "@t.csv"],
            2,
            &["t.csv", "32.0 MiB", "over the 16 MiB"],
        ),
        case(
            "simulate-too-many-trials",
            vec![],
            &["simulate", "--out", "@sim", "--trials", "100000000"],
            2,
            &["100000000 trials: a session holds at most 1000"],
        ),
        case(
            "duplicate-trial",
            vec![Text("copy.csv", joined(&trial_lines()))],
            &fit_with(&["--height", "0.202", "@copy.csv"]),
            2,
            &["holds the same samples as", "give each trial once"],
        ),
        case(
            "study-unknown-column",
            vec![Text("s.csv", "recording,targetz\na.csv,b.csv\n".into())],
            &["fit", "--study", "@s.csv"],
            2,
            &["s.csv:1:2 (column 'targetz'): unknown column 'targetz'"],
        ),
        case(
            "study-bad-number",
            vec![Text(
                "s.csv",
                "recording,total_distance_m\na.csv,ten\n".into(),
            )],
            &["fit", "--study", "@s.csv"],
            2,
            &["s.csv:2:2 (column 'total_distance_m'): 'ten' is not a finite number (m)"],
        ),
        case(
            "write-sensor-is-study",
            vec![Text("s.csv", "recording,targets\na.csv,b.csv\n".into())],
            &["fit", "--study", "@s.csv", "--write-sensor", "@s.csv"],
            2,
            &["s.csv: the output would overwrite an input file"],
        ),
        case(
            "sensor-other-columns",
            vec![Text(
                "imu.json",
                r#"{"schema": "gaitcal.imu6.v2", "in_use": {"sensitivity": 0.96,
                "sensitivity_sd": null, "sensitivity_ci95": null, "scaled_axes": "pitch",
                "method": "3d", "rate_hz": 200.0, "columns": "gyro_x=gyr_x:dps:1",
                "study": "s.csv", "recordings": 6, "converged": 6, "date": "2026-12-19"}}"#
                    .into(),
            )],
            &[
                "stairs",
                pyshoe,
                "--format",
                "pyshoe",
                "--sensor",
                "@imu.json",
            ],
            2,
            &["the in-use sensitivity was fitted on other columns (gyro_x=gyr_x:dps:1)"],
        ),
        case(
            "recording-g0-zero",
            vec![],
            &["stairs", pyshoe, "--format", "pyshoe", "--g0", "0"],
            2,
            &["gravity g0 = 0.0000e0 m/s² is not Earth's"],
        ),
        case(
            "output-is-input",
            vec![Text("t.csv", joined(&lines))],
            &[
                "track",
                "--sensitivity",
                "0.68",
                "--sensor",
                "%stepup/sensor.json",
                "--csv",
                "@t.csv",
                "@t.csv",
            ],
            2,
            &["t.csv", "would overwrite an input file"],
        ),
        case(
            "unknown-option",
            vec![],
            &["fit", "--hieght", "0.2"],
            2,
            &["--hieght"],
        ),
    ];
    v.sort_by_key(|c| c.id);
    v
}

fn resolve(arg: &str, dir: &Path) -> String {
    if let Some(name) = arg.strip_prefix('@') {
        dir.join(name).display().to_string()
    } else if let Some(name) = arg.strip_prefix('%') {
        fixture(name)
    } else {
        arg.to_string()
    }
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_file() && std::fs::metadata(&p).unwrap().len() < (1 << 20) {
            out.push((p.clone(), std::fs::read(&p).unwrap()));
        } else if p.is_file() {
            out.push((p, Vec::new()));
        }
    }
    out.sort();
    out
}

#[test]
fn every_bad_input_gets_its_exit_code_and_a_message_and_nothing_panics_or_is_lost() {
    let fixtures_before = snapshot(&root().join("fixtures/stepup"));
    for c in cases() {
        let dir = tempfile::tempdir().unwrap();
        for input in &c.inputs {
            match input {
                Input::Text(name, text) => std::fs::write(dir.path().join(name), text).unwrap(),
                Input::Bytes(name, bytes) => std::fs::write(dir.path().join(name), bytes).unwrap(),
                Input::Sparse(name, len) => std::fs::File::create(dir.path().join(name))
                    .unwrap()
                    .set_len(*len)
                    .unwrap(),
            }
        }
        let before = snapshot(dir.path());
        let args: Vec<String> = c.args.iter().map(|a| resolve(a, dir.path())).collect();
        let out = Command::new(env!("CARGO_BIN_EXE_gaitcal"))
            .current_dir(root())
            .env("RUST_BACKTRACE", "1")
            .args(&args)
            .output()
            .unwrap();
        let (stdout, stderr) = (
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr),
        );
        assert_eq!(
            out.status.code(),
            Some(c.code),
            "{}: {args:?}\n{stderr}",
            c.id
        );
        for s in &c.says {
            let text = if c.code == 0 {
                format!("{stdout}{stderr}")
            } else {
                format!("{stderr}{stdout}")
            };
            assert!(text.contains(s), "{}: missing `{s}` in\n{text}", c.id);
        }
        assert!(
            !stderr.contains("panicked")
                && !stderr.contains("RUST_BACKTRACE")
                && !stderr.contains("stack backtrace"),
            "{}: {stderr}",
            c.id
        );
        // Numbers are printed at a sensible precision: no run of a dozen digits (1e300 as 301
        // of them, a fitted rate as 200.00143652398953).
        let longest_digits = stderr
            .split(|c: char| !c.is_ascii_digit())
            .map(str::len)
            .max()
            .unwrap_or(0);
        assert!(longest_digits < 12, "{}: {stderr}", c.id);
        if c.code == 2 {
            assert!(
                stderr.starts_with("gaitcal: error: ") || stderr.starts_with("error: "),
                "{}: {stderr}",
                c.id
            );
            // Bad input is found before any work: no report comes before its error.
            assert!(
                stdout.is_empty(),
                "{}: a report before the error\n{stdout}",
                c.id
            );
        }
        // Inputs are never changed and a failed run leaves no file behind.
        assert_eq!(snapshot(dir.path()), before, "{}", c.id);
    }
    assert_eq!(snapshot(&root().join("fixtures/stepup")), fixtures_before);
}

#[test]
fn the_docs_table_lists_exactly_these_cases() {
    let section = std::fs::read_to_string(root().join("docs/bad-input.md")).unwrap();
    let rows: BTreeSet<&str> = section
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .collect();
    let mut tested: BTreeSet<&str> = cases().iter().map(|c| c.id).collect();
    tested.extend(ENVIRONMENT_CASES);
    assert_eq!(rows, tested);
}

#[test]
fn a_reader_that_stops_reading_ends_the_run_quietly() {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_gaitcal"))
        .current_dir(root())
        .args(["fit", "--height", "0.202", "--sensor"])
        .arg(fixture("stepup/sensor.json"))
        .args((1..=6).map(|i| fixture(&format!("stepup/trial_{i:02}.csv"))))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(
        !stderr.contains("internal error") && !stderr.contains("panicked"),
        "{stderr}"
    );
}

/// The cases of [`clean_exits_where_output_memory_or_the_file_fail`], rows of the table too.
const ENVIRONMENT_CASES: [&str; 7] = [
    "simulate-streams-to-disk",
    "stdout-full",
    "stderr-full",
    "help-to-full-stdout",
    "out-of-memory",
    "cut-short-while-mapped",
    "changed-between-passes",
];

/// `gaitcal ARGS REDIRECT` run by `sh -c` after `before` (a `ulimit`), with `env` set: its
/// exit code and stderr (unless redirected).
fn run_in_shell(
    before: &str,
    args: &[String],
    redirect: &str,
    env: &[(&str, &str)],
) -> (Option<i32>, String) {
    let quoted: Vec<String> = args.iter().map(|a| format!("'{a}'")).collect();
    let script = format!(
        "{before} exec '{}' {} {redirect}",
        env!("CARGO_BIN_EXE_gaitcal"),
        quoted.join(" "),
    );
    let out = std::process::Command::new("sh")
        .args(["-c", &script])
        .current_dir(root())
        .env("RUST_BACKTRACE", "1")
        .envs(env.iter().copied())
        .output()
        .unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// Item 21 of the second hostile-input round: an output that cannot be written, memory that
/// runs out and a recording that changes between the passes of a chunked read are each a
/// clean exit with a message, never "internal error" (exit 3) or SIGABRT.
#[test]
fn clean_exits_where_output_memory_or_the_file_fail() {
    let rec = fixture("real/pyshoe/2017-11-22-11-22-03.csv");
    let stairs = |json: bool| {
        let mut a = vec![
            "stairs".to_string(),
            rec.clone(),
            "--format".into(),
            "pyshoe".into(),
        ];
        if json {
            a.push("--json".into());
        }
        a
    };
    let clean = |id: &str, (code, stderr): (Option<i32>, String), want: i32, says: &[&str]| {
        assert_eq!(code, Some(want), "{id}: {stderr}");
        for s in says {
            assert!(stderr.contains(s), "{id}: missing `{s}` in\n{stderr}");
        }
        for bad in [
            "internal error",
            "panicked",
            "stack backtrace",
            "memory allocation of",
        ] {
            assert!(!stderr.contains(bad), "{id}: {stderr}");
        }
    };
    let full = [
        "could not be written to standard output",
        "No space left on device",
    ];
    // The report, as text or JSON, to a full device.
    for json in [false, true] {
        let run = run_in_shell("", &stairs(json), ">/dev/full", &[]);
        clean("stdout-full", run, 2, &full);
    }
    // A stderr on a full device: nothing can be said, but the exit code is the error's, and a
    // run that succeeds (its warnings on stdout) still succeeds.
    let mut bad_rate = stairs(false);
    bad_rate.extend(["--rate".into(), "-1".into()]);
    let (code, _) = run_in_shell("", &bad_rate, "2>/dev/full", &[]);
    assert_eq!(code, Some(2), "stderr-full");
    let (code, _) = run_in_shell("", &stairs(false), "2>/dev/full >/dev/null", &[]);
    assert_eq!(code, Some(0), "stderr-full");
    let run = run_in_shell("", &["--help".to_string()], ">/dev/full", &[]);
    clean("help-to-full-stdout", run, 2, &full);

    let dir = tempfile::tempdir().unwrap();
    // A 40 MB recording read whole under a 60 MB address space (it takes some 90 MB).
    let big = dir.path().join("big.csv");
    let text = std::fs::read_to_string(&rec).unwrap();
    let (header, rows) = text.split_once('\n').unwrap();
    let mut long = String::with_capacity(45 << 20);
    long.push_str(header);
    long.push('\n');
    let mut n = 0u64;
    while long.len() < 40 << 20 {
        for row in rows.lines() {
            let (_, rest) = row.split_once(',').unwrap();
            n += 1;
            long.push_str(&format!("{:.3},{rest}\n", n as f64 * 0.005));
        }
    }
    std::fs::write(&big, &long).unwrap();
    let mut args = stairs(false);
    args[1] = big.display().to_string();
    let run = run_in_shell("ulimit -v 60000;", &args, ">/dev/null", &[]);
    clean(
        "out-of-memory",
        run,
        2,
        &["out of memory: an allocation of"],
    );

    // `args` run with the debug build's test hook `hook` truncating `file` to `bytes`: exit 2,
    // saying `says`, and the file truncated.
    let cut_short = |id: &str, args: &[String], hook: &str, file: &Path, bytes: u64, says: &str| {
        let run = run_in_shell("", args, ">/dev/null", &[(hook, &bytes.to_string())]);
        clean(id, run, 2, &[says]);
        assert_eq!(std::fs::metadata(file).unwrap().len(), bytes, "{id}");
    };

    // The same recording cut short once it is mapped: the SIGBUS of the bytes it lost is a
    // clean exit, not a core dump.
    let mut args = stairs(false);
    args[1] = big.display().to_string();
    cut_short(
        "cut-short-while-mapped",
        &args,
        "GAITCAL_TEST_TRUNCATE_AFTER_MAP",
        &big,
        100_000,
        "an input file was cut short while it was read (SIGBUS)",
    );

    // A simulated session is written a trial at a time: 200 step-ups (30 MB of CSV, 80 MB
    // when they were all made before the first was written) under a 40 MB address space.
    let sim = dir.path().join("sim");
    let args = [
        "simulate",
        "--out",
        &sim.display().to_string(),
        "--trials",
        "200",
    ]
    .map(String::from);
    let (code, stderr) = run_in_shell("ulimit -v 40000;", &args, ">/dev/null", &[]);
    assert_eq!(code, Some(0), "simulate-streams-to-disk: {stderr}");
    assert_eq!(std::fs::read_dir(&sim).unwrap().count(), 202);

    // A recording truncated once pass 1 of a chunked read has read it: refused, where it
    // panicked on a range.
    let copy = dir.path().join("r.csv");
    std::fs::copy(&rec, &copy).unwrap();
    let args = ["strides", &copy.display().to_string(), "--format", "pyshoe"].map(String::from);
    cut_short(
        "changed-between-passes",
        &args,
        "GAITCAL_TEST_TRUNCATE_AFTER_PASS_ONE",
        &copy,
        400_000,
        "r.csv: the file changed while it was read",
    );
}
