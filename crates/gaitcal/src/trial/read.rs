//! Reading a trial CSV.

use crate::hint::Hint;
use std::path::Path;

use super::{Channel, Trial};
use crate::error::{Error, Location, Result, ensure_positive};
use crate::io::csv::{check_cells, read_columns, unit_of};
use crate::io::read_input;
use crate::io::time::time_base;
use crate::units::{TEMPERATURE_RANGE_C, Unit};

/// Options for reading a trial.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReadOptions {
    /// The sampling rate (Hz). When given, `time_s` is not needed and is ignored.
    pub rate_hz: Option<f64>,
}

/// Reads a trial CSV.
pub fn read_trial(path: &Path, options: &ReadOptions) -> Result<Trial> {
    let text = read_input(path)?;
    parse_trial(&text, path, options).map_err(|e| match e {
        // A six-axis recording read as a trial: say which format it looks like.
        Error::Parse { location, message } => {
            let head = String::from_utf8_lossy(&text[..text.len().min(4096)]);
            let message = match crate::io::csv::suggest_format(&head) {
                Some(f) => format!(
                    "{message}; this looks like a six-axis recording: give {}",
                    Hint::Format.with(f)
                ),
                None => message,
            };
            Error::Parse { location, message }
        }
        other => other,
    })
}

#[derive(Debug)]
struct ColumnSpec {
    index: usize,
    name: String,
    unit: Unit,
    sign: f64,
}

struct Header {
    time: Option<(usize, String)>,
    gyro: ColumnSpec,
    acc_x: ColumnSpec,
    acc_z: ColumnSpec,
    temp: Option<(usize, String)>,
}

fn parse_header(names: &[String], loc: &Location) -> Result<Header> {
    let mut time = None;
    let mut temp = None;
    let mut gyro: Vec<ColumnSpec> = Vec::new();
    let mut gyro_y: Vec<ColumnSpec> = Vec::new();
    let mut acc_x: Vec<ColumnSpec> = Vec::new();
    let mut acc_z: Vec<ColumnSpec> = Vec::new();
    for (index, name) in names.iter().enumerate() {
        let at = loc.clone().at_named_column(index + 1, name.clone());
        let spec = |unit, sign| ColumnSpec {
            index,
            name: name.clone(),
            unit,
            sign,
        };
        match name.as_str() {
            "time_s" => time = Some((index, name.clone())),
            "temp_C" => temp = Some((index, name.clone())),
            n if n.starts_with("gyro_x_") || n.starts_with("gyro_z_") => {
                unit_of(n, &n[..7], &at, Unit::is_gyro_unit)?;
            }
            n if n.starts_with("gyro_y_") => {
                if let Some(u) = unit_of(n, "gyro_y_", &at, Unit::is_gyro_unit)? {
                    // docs/formats.md: x forward, y left, z up; toe-up is −gyro_y.
                    gyro_y.push(spec(u, -1.0));
                }
            }
            n if n.starts_with("gyro_") => {
                if let Some(u) = unit_of(n, "gyro_", &at, Unit::is_gyro_unit)? {
                    gyro.push(spec(u, 1.0));
                }
            }
            n if n.starts_with("acc_x_") => {
                if let Some(u) = unit_of(n, "acc_x_", &at, Unit::is_accel_unit)? {
                    acc_x.push(spec(u, 1.0));
                }
            }
            n if n.starts_with("acc_z_") => {
                if let Some(u) = unit_of(n, "acc_z_", &at, Unit::is_accel_unit)? {
                    acc_z.push(spec(u, 1.0));
                }
            }
            n if n.starts_with("acc_y_") => {
                unit_of(n, "acc_y_", &at, Unit::is_accel_unit)?;
            }
            _ => {}
        }
    }
    let gyro = if gyro.is_empty() { gyro_y } else { gyro };
    let one = |mut v: Vec<ColumnSpec>, what: &str| -> Result<ColumnSpec> {
        match v.len() {
            0 => Err(Error::parse(loc.clone(), format!("missing column: {what}"))),
            1 => Ok(v.remove(0)),
            _ => Err(Error::parse(
                loc.clone()
                    .at_named_column(v[1].index + 1, v[1].name.clone()),
                format!(
                    "more than one column for {what}: {}",
                    v.iter()
                        .map(|c| c.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )),
        }
    };
    Ok(Header {
        time,
        gyro: one(
            gyro,
            "the gyroscope (gyro_<mV|V|counts|dps|radps>, or gyro_y_<unit> in 6-axis files)",
        )?,
        acc_x: one(
            acc_x,
            "the forward accelerometer (acc_x_<mV|V|counts|g|mps2>)",
        )?,
        acc_z: one(
            acc_z,
            "the normal accelerometer (acc_z_<mV|V|counts|g|mps2>)",
        )?,
        temp,
    })
}

/// Parses trial CSV text. `path` is only used in messages and as the trial's name.
pub fn parse_trial(bytes: &[u8], path: &Path, options: &ReadOptions) -> Result<Trial> {
    if let Some(rate) = options.rate_hz {
        ensure_positive("sampling rate (Hz)", rate)?;
    }
    let (mut columns, (signs, units, has_time, has_temp, names)) =
        read_columns(bytes, path, |names, loc| {
            let h = parse_header(names, loc)?;
            if h.time.is_none() && options.rate_hz.is_none() {
                return Err(Error::parse(
                    loc.clone(),
                    format!(
                        "missing column 'time_s': give the sampling rate ({})",
                        Hint::Rate
                    ),
                ));
            }
            let mut picked = vec![
                (h.gyro.index, h.gyro.name.clone()),
                (h.acc_x.index, h.acc_x.name.clone()),
                (h.acc_z.index, h.acc_z.name.clone()),
            ];
            let has_temp = h.temp.is_some();
            picked.extend(h.temp);
            let has_time = options.rate_hz.is_none();
            if has_time {
                picked.extend(h.time);
            }
            Ok((
                picked,
                (
                    h.gyro.sign,
                    [h.gyro.unit, h.acc_x.unit, h.acc_z.unit],
                    has_time,
                    has_temp,
                    [h.gyro.name, h.acc_x.name, h.acc_z.name],
                ),
            ))
        })?;
    if columns.lines.len() < 2 {
        return Err(Error::parse(
            columns.header,
            "the file has only one data row; a trial needs at least two",
        ));
    }
    let time = if has_time { columns.values.pop() } else { None };
    let temp = if has_temp { columns.values.pop() } else { None };
    let file = Location::file(path);
    for ((values, unit), name) in columns.values.iter().zip(units).zip(&names) {
        let m = unit.max_abs();
        check_cells(values, &columns.lines, &file, name, (-m, m), unit.suffix())?;
    }
    if let Some(t) = &temp {
        check_cells(
            t,
            &columns.lines,
            &file,
            "temp_C",
            TEMPERATURE_RANGE_C,
            "°C",
        )?;
    }
    let (rate_hz, start_s) = match (&time, options.rate_hz) {
        (Some(t), _) => {
            let tb = time_base(t, &columns.lines, &file)?;
            (tb.rate_hz, tb.start_s)
        }
        (None, Some(r)) => (r, 0.0),
        (None, None) => return Err(Error::parse(file, "missing column 'time_s'")),
    };
    let mut it = columns.values.into_iter();
    let (Some(mut gyro), Some(acc_x), Some(acc_z)) = (it.next(), it.next(), it.next()) else {
        return Err(Error::parse(file, "missing columns"));
    };
    if signs != 1.0 {
        gyro.iter_mut().for_each(|v| *v *= signs);
    }
    let mut trial = Trial::new(
        path.display().to_string(),
        rate_hz,
        Channel::new(units[0], gyro),
        Channel::new(units[1], acc_x),
        Channel::new(units[2], acc_z),
        temp,
    )?;
    trial.start_s = start_s;
    Ok(trial)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::csv::parse_simple_decimal;

    fn parse(text: &str) -> Result<Trial> {
        parse_trial(text.as_bytes(), Path::new("t.csv"), &ReadOptions::default())
    }

    const GOOD: &str = "# a comment\ntime_s,gyro_mV,acc_x_mV,acc_z_mV,temp_C\n0,1310,2547,2597,23\n0.001,1311,2548,2596,23\n0.002,1312,2549,2595,23\n";

    #[test]
    fn reads_the_schema_and_infers_the_rate() {
        let t = parse(GOOD).unwrap();
        assert_eq!(t.len(), 3);
        assert!((t.rate_hz() - 1000.0).abs() < 1e-9);
        assert_eq!(t.gyro().unit, Unit::MilliVolt);
        assert_eq!(t.gyro().values, vec![1310.0, 1311.0, 1312.0]);
        assert_eq!(t.temp_c().unwrap(), &[23.0, 23.0, 23.0]);
        let again = parse(&t.to_csv()).unwrap();
        assert_eq!(again.gyro(), t.gyro());
        assert_eq!(again.acc_z(), t.acc_z());
    }

    #[test]
    fn columns_in_any_order_bom_crlf_and_extra_columns() {
        let text =
            "\u{feff}acc_z_g,note,gyro_dps,time_s,acc_x_g\r\n1,a,0.5,0,0\r\n1,b,0.6,0.01,0\r\n";
        let t = parse(text).unwrap();
        assert_eq!(t.gyro().values, vec![0.5, 0.6]);
        assert!((t.rate_hz() - 100.0).abs() < 1e-9);
    }

    #[test]
    fn six_axis_files_use_minus_gyro_y() {
        let text = "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_mps2,acc_y_mps2,acc_z_mps2\n0,1,2,3,0,0,9.8\n0.01,1,-4,3,0,0,9.8\n";
        let t = parse(text).unwrap();
        assert_eq!(t.gyro().values, vec![-2.0, 4.0]);
    }

    #[test]
    fn rate_option_replaces_time() {
        let text = "gyro_mV,acc_x_mV,acc_z_mV\n1,2,3\n1,2,3\n";
        assert!(parse(text).is_err());
        let t = parse_trial(
            text.as_bytes(),
            Path::new("t.csv"),
            &ReadOptions {
                rate_hz: Some(500.0),
            },
        )
        .unwrap();
        assert_eq!(t.rate_hz(), 500.0);
    }

    fn err(text: &str) -> String {
        parse(text).unwrap_err().to_string()
    }

    #[test]
    fn bad_files_name_line_and_column() {
        assert!(err("").contains("empty"));
        assert!(err("time_s,gyro_mV,acc_x_mV,acc_z_mV\n").contains("no data rows"));
        assert!(
            err("time_s;gyro_mV;acc_x_mV;acc_z_mV\n0;1;2;3\n").contains("';' as its delimiter")
        );
        let e = err("time_s,gyro_mV,acc_x_mV\n0,1,2\n0.1,1,2\n");
        assert!(e.contains("missing column") && e.contains("acc_z"), "{e}");
        let e = err("time_s,gyro_mV,acc_x_mV,acc_z_mV,gyro_mV\n0,1,2,3,4\n");
        assert!(
            e.contains("t.csv:1:5 (column 'gyro_mV')") && e.contains("duplicate"),
            "{e}"
        );
        let e = err("time_s,gyro_mv,acc_x_mV,acc_z_mV\n0,1,2,3\n");
        assert!(e.contains("unknown unit suffix 'mv'"), "{e}");
        let e = err("time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n0.001,1,x2,3\n");
        assert!(
            e.contains("t.csv:3:3 (column 'acc_x_mV')") && e.contains("'x2'"),
            "{e}"
        );
        let e = err("time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n0.001,NaN,2,3\n");
        assert!(
            e.contains("t.csv:3:2") && e.contains("not a finite number"),
            "{e}"
        );
        let e = err("time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n0.001,1,2\n");
        assert!(e.contains("t.csv:3") && e.contains("3 fields"), "{e}");
        let e = err("time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n0,1,2,3\n");
        assert!(
            e.contains("t.csv:3") && e.contains("does not increase"),
            "{e}"
        );
        let e = err(
            "time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n0.001,1,2,3\n0.002,1,2,3\n0.005,1,2,3\n0.006,1,2,3\n",
        );
        assert!(e.contains("t.csv:5") && e.contains("non-uniform"), "{e}");
        let e = err("time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n");
        assert!(e.contains("only one data row"), "{e}");
        let bytes = b"time_s,gyro_mV,acc_x_mV,acc_z_mV\n0,1,2,3\n0.001,\xff,2,3\n";
        let e = parse_trial(bytes, Path::new("t.csv"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.csv:3:2") && e.contains("UTF-8"), "{e}");
    }

    #[test]
    fn the_fast_decimal_path_gives_the_parsers_double() {
        for text in [
            "0",
            "1310.1343",
            "-2505.4945",
            "+0.001",
            "23.238",
            "0.0048828125",
            "9007199254740991",
            "9007199254740993",
            "18446744073709551617",
            "0.12345678901234567890123",
            "-7.492718317537606",
            "123456789012.3456",
            "-0.0",
            "5.",
            "1e3",
            "-3.17166292e-08",
            "2.2250738585072011e-308",
        ] {
            assert_eq!(
                parse_simple_decimal(text.as_bytes()).map(f64::to_bits),
                Some(text.parse::<f64>().unwrap().to_bits()),
                "{text}"
            );
        }
        for text in [
            "nan", "inf", "-inf", "1e400", "", "-", ".", "e5", "1.2.3", "1e", "1,5", " 1", "1 ",
        ] {
            assert_eq!(parse_simple_decimal(text.as_bytes()), None, "{text}");
        }
        // Every value of a fine grid round-trips through the fast path.
        for i in 0..100_000u64 {
            let v = (i as f64 - 50_000.0) * 0.0137;
            let text = format!("{v}");
            if let Some(fast) = parse_simple_decimal(text.as_bytes()) {
                assert_eq!(
                    fast.to_bits(),
                    text.parse::<f64>().unwrap().to_bits(),
                    "{text}"
                );
            }
        }
    }

    /// Whatever the fast parser reads, `str::parse` reads as the same double: strings of the
    /// characters numbers are made of, and doubles written every way Rust writes them.
    #[test]
    fn the_fast_parser_never_reads_what_str_parse_would_not() {
        use proptest::prelude::*;
        let text = prop_oneof![
            "[0-9.eE+-]{1,30}",
            "[-+]?[0-9]{0,20}[.]?[0-9]{0,25}([eE][-+]?[0-9]{1,4})?",
            "(?i)[-+]?(inf|infinity|nan)",
            any::<f64>().prop_map(|v| format!("{v}")),
            any::<f64>().prop_map(|v| format!("{v:e}")),
            any::<f64>().prop_map(|v| format!("{v:.17e}")),
        ];
        let mut runner = proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
            cases: 20_000,
            failure_persistence: None,
            ..Default::default()
        });
        runner
            .run(&text, |t| {
                let general = t.parse::<f64>().ok().filter(|v| v.is_finite());
                match parse_simple_decimal(t.as_bytes()) {
                    Some(fast) => {
                        prop_assert_eq!(Some(fast.to_bits()), general.map(f64::to_bits), "{}", t)
                    }
                    None => prop_assert!(
                        general.is_none() || !t.bytes().all(|b| b.is_ascii_digit() || b == b'.'),
                        "{}",
                        t
                    ),
                }
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn trial_new_checks_everything() {
        let c = |u, n| Channel::new(u, vec![0.0; n]);
        assert!(
            Trial::new(
                "t",
                100.0,
                c(Unit::MilliVolt, 3),
                c(Unit::MilliVolt, 3),
                c(Unit::MilliVolt, 3),
                None
            )
            .is_ok()
        );
        assert!(
            Trial::new(
                "t",
                100.0,
                c(Unit::G, 3),
                c(Unit::MilliVolt, 3),
                c(Unit::MilliVolt, 3),
                None
            )
            .is_err()
        );
        assert!(
            Trial::new(
                "t",
                100.0,
                c(Unit::MilliVolt, 3),
                c(Unit::DegPerSec, 3),
                c(Unit::MilliVolt, 3),
                None
            )
            .is_err()
        );
        assert!(
            Trial::new(
                "t",
                100.0,
                c(Unit::MilliVolt, 3),
                c(Unit::MilliVolt, 2),
                c(Unit::MilliVolt, 3),
                None
            )
            .is_err()
        );
        assert!(
            Trial::new(
                "t",
                100.0,
                c(Unit::MilliVolt, 1),
                c(Unit::MilliVolt, 1),
                c(Unit::MilliVolt, 1),
                None
            )
            .is_err()
        );
        assert!(
            Trial::new(
                "t",
                -1.0,
                c(Unit::MilliVolt, 3),
                c(Unit::MilliVolt, 3),
                c(Unit::MilliVolt, 3),
                None
            )
            .is_err()
        );
        assert!(
            Trial::new(
                "t",
                100.0,
                c(Unit::MilliVolt, 3),
                c(Unit::MilliVolt, 3),
                c(Unit::MilliVolt, 3),
                Some(vec![1.0])
            )
            .is_err()
        );
        let nan = Channel::new(Unit::MilliVolt, vec![0.0, f64::NAN]);
        assert!(
            Trial::new(
                "t",
                100.0,
                nan,
                c(Unit::MilliVolt, 2),
                c(Unit::MilliVolt, 2),
                None
            )
            .is_err()
        );
    }
}
