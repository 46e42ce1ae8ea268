//! The CSV framing every gaitcal input shares: an optional UTF-8 BOM, `#` comments, one or
//! more header rows, comma-separated fields, numeric cells with their line and column in every
//! error, and the sampling rate from a time column.

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Error, Location, Result};
use crate::units::Unit;

pub(crate) use super::line_ends::{MAX_LINE_BYTES, line_too_long, with_line_ends_checked};
pub(crate) use super::plain_rows::parse_simple_decimal;
use super::plain_rows::simple_rows;

pub(crate) fn unit_of(
    name: &str,
    prefix: &str,
    loc: &Location,
    accept: fn(Unit) -> bool,
) -> Result<Option<Unit>> {
    let Some(suffix) = name.strip_prefix(prefix) else {
        return Ok(None);
    };
    match suffix.parse::<Unit>() {
        Ok(u) if accept(u) => Ok(Some(u)),
        _ => {
            let valid: Vec<&str> = Unit::ALL
                .iter()
                .filter(|u| accept(**u))
                .map(|u| u.suffix())
                .collect();
            Err(Error::parse(
                loc.clone(),
                format!(
                    "unknown unit suffix '{suffix}' in column '{name}': expected {prefix}<{}>",
                    valid.join("|")
                ),
            ))
        }
    }
}

/// One numeric cell. The location is only built for an error: this runs for every cell.
pub(super) fn cell(
    raw: Option<&[u8]>,
    index: usize,
    name: &str,
    file: &Location,
    line: u64,
    empty_as_nan: bool,
) -> Result<f64> {
    let at = || {
        file.clone()
            .at_line(line)
            .at_named_column(index + 1, name.to_string())
    };
    let raw = raw
        .ok_or_else(|| Error::parse(at(), "missing cell"))?
        .trim_ascii();
    if let Some(v) = parse_simple_decimal(raw) {
        return Ok(v);
    }
    let text = std::str::from_utf8(raw)
        .map_err(|_| Error::parse(at(), "the cell is not valid UTF-8 text"))?;
    if text.is_empty() && empty_as_nan {
        return Ok(f64::NAN);
    }
    if text.is_empty() {
        return Err(Error::parse(at(), "empty cell"));
    }
    let v: f64 = text
        .parse()
        .map_err(|_| Error::parse(at(), format!("cannot read '{text}' as a number")))?;
    if !v.is_finite() {
        return Err(Error::parse(
            at(),
            format!("'{text}' is not a finite number"),
        ));
    }
    Ok(v)
}

/// Numeric columns picked out of a CSV file, with the file line of every row.
pub(crate) struct Columns {
    pub(crate) values: Vec<Vec<f64>>,
    pub(crate) lines: Vec<u64>,
    pub(crate) header: Location,
}

/// An error naming the first cell of `values` (read from `column` of `file`, one per line of
/// `lines`) outside `range`: a corrupt cell or a wrong unit, never data.
pub(crate) fn check_cells(
    values: &[f64],
    lines: &[u64],
    file: &Location,
    column: &str,
    range: (f64, f64),
    unit: &str,
) -> Result<()> {
    if let Some(k) = values.iter().position(|v| !(range.0..=range.1).contains(v)) {
        return Err(Error::parse(
            file.clone().at_line(lines.get(k).copied().unwrap_or(0)),
            format!(
                "the column '{column}' reads {:.4e} {unit}, outside what any sensor gives ({} to \
                 {} {unit}): a corrupt cell, or the wrong unit for this column",
                values[k], range.0, range.1
            ),
        ));
    }
    Ok(())
}

/// The fields of one CSV line (its commas and one; the numeric tables gaitcal reads quote no
/// comma).
pub(crate) fn fields_of(line: &[u8]) -> usize {
    line.iter().filter(|&&b| b == b',').count() + 1
}

/// A warning for a last line cut off while it was written: no line end, and fewer fields than
/// `header` (a logger stopped mid-row). `line` is its line number.
pub(crate) fn cut_off_warning(
    path: &Path,
    line: u64,
    last: &[u8],
    header: &[u8],
) -> Option<String> {
    let (have, want) = (fields_of(last), fields_of(header));
    (have < want).then(|| {
        format!(
            "{}:{line}: the last line is cut off ({have} of {want} fields, no line end): the \
             recording stopped while it was written; that sample is left out",
            path.display()
        )
    })
}

/// Splits off a last line cut off while it was written ([`cut_off_warning`]): the bytes before
/// it and the warning, or the bytes whole.
pub(crate) fn without_cut_off_line<'a>(bytes: &'a [u8], path: &Path) -> (&'a [u8], Option<String>) {
    if bytes.is_empty() || bytes.ends_with(b"\n") {
        return (bytes, None);
    }
    let start = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |k| k + 1);
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let Some(header) = text
        .split(|&b| b == b'\n')
        .find(|l| !l.starts_with(b"#") && !l.iter().all(u8::is_ascii_whitespace))
    else {
        return (bytes, None);
    };
    let line = bytes[..start].iter().filter(|&&b| b == b'\n').count() as u64 + 1;
    let last = &bytes[start..];
    if start == 0 || std::ptr::eq(last.as_ptr(), header.as_ptr()) {
        return (bytes, None);
    }
    match cut_off_warning(path, line, last, header) {
        Some(w) => (&bytes[..start], Some(w)),
        None => (bytes, None),
    }
}

/// Reads the CSV framing shared by every gaitcal input: an optional UTF-8 BOM, `#` comments, a
/// header row, comma-separated fields. `pick` chooses the columns to parse (index, name) from
/// the header; only those cells must be numbers.
pub(crate) fn read_columns<T>(
    bytes: &[u8],
    path: &Path,
    pick: impl FnOnce(&[String], &Location) -> Result<(Vec<(usize, String)>, T)>,
) -> Result<(Columns, T)> {
    read_columns_with_header(bytes, path, 1, pick)
}

/// [`read_columns`] for files whose header spans `header_rows` rows (gaitmap's two): a column's
/// name is its non-empty header cells joined by `/` (`left_sensor/gyr_y`).
pub(crate) fn read_columns_with_header<T>(
    bytes: &[u8],
    path: &Path,
    header_rows: usize,
    pick: impl FnOnce(&[String], &Location) -> Result<(Vec<(usize, String)>, T)>,
) -> Result<(Columns, T)> {
    read_table(bytes, path, header_rows, false, pick)
}

/// [`read_columns`] for tables whose cells may be empty ("not known"): an empty cell reads as
/// NaN, which no written number can be (non-finite cells are refused).
pub(crate) fn read_columns_allowing_empty<T>(
    bytes: &[u8],
    path: &Path,
    pick: impl FnOnce(&[String], &Location) -> Result<(Vec<(usize, String)>, T)>,
) -> Result<(Columns, T)> {
    read_table(bytes, path, 1, true, pick)
}

fn read_table<T>(
    bytes: &[u8],
    path: &Path,
    header_rows: usize,
    empty_as_nan: bool,
    pick: impl FnOnce(&[String], &Location) -> Result<(Vec<(usize, String)>, T)>,
) -> Result<(Columns, T)> {
    let file = Location::file(path);
    let bytes = with_line_ends_checked(bytes, path)?;
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(&bytes);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(false)
        .from_reader(bytes);
    let csv_error = |e: csv::Error| -> Error {
        let line = e.position().map(|p| p.line());
        let message = match e.kind() {
            csv::ErrorKind::UnequalLengths {
                expected_len, len, ..
            } => {
                format!("this row has {len} fields but the header has {expected_len}")
            }
            _ => e.to_string(),
        };
        Error::Parse {
            location: Location {
                line,
                ..file.clone()
            },
            message,
        }
    };
    let mut header_record = csv::ByteRecord::new();
    if !reader
        .read_byte_record(&mut header_record)
        .map_err(csv_error)?
    {
        return Err(Error::parse(
            file.clone(),
            "the file is empty: no header row",
        ));
    }
    let header = file
        .clone()
        .at_line(header_record.position().map_or(1, |p| p.line()));
    let mut names: Vec<String> = header_record
        .iter()
        .map(|f| String::from_utf8_lossy(f).trim().to_string())
        .collect();
    for _ in 1..header_rows.max(1) {
        if !reader
            .read_byte_record(&mut header_record)
            .map_err(csv_error)?
        {
            return Err(Error::parse(
                header.clone(),
                format!("the file has fewer than {header_rows} header rows"),
            ));
        }
        for (name, more) in names.iter_mut().zip(header_record.iter()) {
            let more = String::from_utf8_lossy(more).trim().to_string();
            if !more.is_empty() {
                *name = if name.is_empty() {
                    more
                } else {
                    format!("{name}/{more}")
                };
            }
        }
    }
    if names.len() == 1 {
        for (delim, label) in [(';', "';'"), ('\t', "a tab")] {
            if names[0].contains(delim) {
                return Err(Error::parse(
                    header,
                    format!(
                        "the file uses {label} as its delimiter; gaitcal reads comma-separated CSV"
                    ),
                ));
            }
        }
    }
    let mut seen: HashMap<&str, usize> = HashMap::new();
    for (i, name) in names.iter().enumerate() {
        if let Some(first) = seen.insert(name.as_str(), i) {
            return Err(Error::parse(
                header.clone().at_named_column(i + 1, name.clone()),
                format!(
                    "duplicate column '{name}' (columns {} and {})",
                    first + 1,
                    i + 1
                ),
            ));
        }
    }
    let (picked, extra) = pick(&names, &header)?;
    let mut values = vec![Vec::new(); picked.len()];
    let mut lines = Vec::new();
    let position = reader.position().clone();
    let rest = &bytes[(position.byte() as usize).min(bytes.len())..];
    if let Some(rows) = simple_rows(
        rest,
        position.line(),
        names.len(),
        &picked,
        &file,
        empty_as_nan,
    ) {
        (values, lines) = rows?;
    } else {
        // One record, reused for every row.
        let mut record = csv::ByteRecord::new();
        while reader.read_byte_record(&mut record).map_err(csv_error)? {
            let line = record.position().map_or(0, |p| p.line());
            for ((index, name), column) in picked.iter().zip(values.iter_mut()) {
                column.push(cell(
                    record.get(*index),
                    *index,
                    name,
                    &file,
                    line,
                    empty_as_nan,
                )?);
            }
            lines.push(line);
        }
    }
    if lines.is_empty() {
        return Err(Error::parse(
            header,
            "the file has a header but no data rows",
        ));
    }
    Ok((
        Columns {
            values,
            lines,
            header,
        },
        extra,
    ))
}

/// The six-axis format a file's first two lines look like, as the `--format` / `format=` value
/// to give: gaitmap's two-row header, imucal's session export, PyShoe's trials or the
/// project's six-axis schema. None when it looks like none of them.
pub fn suggest_format(head: &str) -> Option<&'static str> {
    let mut lines = head.lines();
    let first = lines.next().unwrap_or("").trim_start_matches('\u{feff}');
    let names: Vec<&str> = first.split(',').map(str::trim).collect();
    let has = |n: &str| names.contains(&n);
    if first.contains("left_sensor") || first.contains("right_sensor") {
        Some("gaitmap-left or gaitmap-right")
    } else if has("n_samples") && has("gyr_x") {
        Some("imucal")
    } else if has("timestamp_s") && has("gyro_x") && has("acc_x") {
        Some("pyshoe")
    } else if names.iter().any(|n| n.starts_with("gyro_x_"))
        && names.iter().any(|n| n.starts_with("acc_y_"))
    {
        Some("six-axis")
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Only a last line with no line end and fewer fields than the header is cut off: a
    /// complete last line without its line end, a header alone, comments and a BOM are not.
    #[test]
    fn only_a_last_row_short_of_fields_and_of_its_line_end_is_cut_off() {
        let p = Path::new("r.csv");
        let cut = |text: &str| {
            let (kept, warning) = without_cut_off_line(text.as_bytes(), p);
            (std::str::from_utf8(kept).unwrap().to_string(), warning)
        };
        let (kept, w) = cut("# note\nt,a,b\n0,1,2\n1,2");
        assert_eq!(kept, "# note\nt,a,b\n0,1,2\n");
        assert!(
            w.unwrap()
                .contains("r.csv:4: the last line is cut off (2 of 3 fields")
        );
        for whole in [
            "t,a,b\n0,1,2\n1,2,3",
            "t,a,b\n0,1,2\n1,2\n",
            "t,a,b",
            "\u{feff}t,a,b\n1,2,3",
        ] {
            assert_eq!(cut(whole), (whole.to_string(), None), "{whole:?}");
        }
        let (kept, w) = cut("\u{feff}t,a,b\r\n0,1,2\r\n1");
        assert_eq!(kept, "\u{feff}t,a,b\r\n0,1,2\r\n");
        assert!(w.unwrap().contains("r.csv:3:"));
    }

    /// The plain-CSV fast path and the general reader give the same values (bit for bit),
    /// lines and errors: each input is read as it is, and with a last comment line holding a
    /// quote, which sends it to the general reader and changes nothing else. (Blank and comment
    /// lines among the rows are left out: the general reader names the row after one at that
    /// line, the fast path at the row's own, as `blank_lines_do_not_shift_the_line_named`
    /// checks.)
    #[test]
    fn the_fast_path_reads_what_the_general_reader_reads() {
        use proptest::prelude::*;
        let cell = prop_oneof![
            (-1e6..1e6f64).prop_map(|v| format!("{v}")),
            (-1000i64..1000).prop_map(|v| format!("{}", v as f64 / 1000.0)),
            Just(String::new()),
            Just(" 1.5 ".to_string()),
            Just("1e-3".to_string()),
            Just("x".to_string()),
            Just("\"2\"".to_string()),
            Just("-0".to_string()),
            Just("+.5".to_string()),
            Just("5.".to_string()),
            Just("0.00000000000000000000123".to_string()),
            Just("12345678901234567890".to_string()),
            Just("18446744073709551617".to_string()),
        ];
        let row = prop_oneof![
            8 => proptest::collection::vec(cell, 3).prop_map(|c| c.join(",")),
            1 => Just("1,2".to_string()),
            1 => Just("1,2,3,4".to_string()),
        ];
        // Picked in the file's order, in reverse, and one column twice.
        let picks = prop_oneof![Just([0, 2]), Just([2, 0]), Just([1, 1])];
        let body = (
            proptest::collection::vec(row, 0..12),
            any::<bool>(),
            any::<bool>(),
            picks,
        );
        let mut runner = proptest::test_runner::TestRunner::new(proptest::test_runner::Config {
            cases: 2000,
            failure_persistence: None,
            ..Default::default()
        });
        let p = Path::new("t.csv");
        let read = |text: &str, picks: [usize; 2]| {
            let pick = |names: &[String], _: &Location| -> Result<(Vec<(usize, String)>, ())> {
                Ok((picks.map(|i| (i, names[i].clone())).to_vec(), ()))
            };
            match read_columns_allowing_empty(text.as_bytes(), p, pick) {
                Ok((c, ())) => Ok((
                    c.values
                        .iter()
                        .map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>())
                        .collect::<Vec<_>>(),
                    c.lines,
                )),
                Err(e) => Err(e.to_string()),
            }
        };
        runner
            .run(&body, |(rows, crlf, comment_first, picks)| {
                let end = if crlf { "\r\n" } else { "\n" };
                let head = if comment_first {
                    format!("# made by hand{end}")
                } else {
                    String::new()
                };
                let text = format!("{head}a,b,c{end}{}", rows.join(end));
                let general = format!("{text}{end}#\"{end}");
                let text = format!("{text}{end}");
                prop_assert_eq!(read(&text, picks), read(&general, picks), "{:?}", text);
                Ok(())
            })
            .unwrap();
    }

    #[test]
    fn blank_lines_do_not_shift_the_line_named() {
        let pick = |names: &[String], _: &Location| -> Result<(Vec<(usize, String)>, ())> {
            Ok((vec![(1, names[1].clone())], ()))
        };
        for text in [
            "a,b,c\n\n0,x,0\n",
            "a,b,c\r\n\r\n0,x,0\r\n",
            "a,b,c\r\n0,0,0\r\n0,x,0\r\n",
        ] {
            let e = read_columns(text.as_bytes(), Path::new("t.csv"), pick)
                .err()
                .unwrap();
            assert!(e.to_string().starts_with("t.csv:3:2 (column 'b')"), "{e}");
        }
        let (c, ()) = read_columns(b"a,b,c\n\n# note\n0,1,0\n", Path::new("t.csv"), pick).unwrap();
        assert_eq!(c.lines, [4]);
    }
}
