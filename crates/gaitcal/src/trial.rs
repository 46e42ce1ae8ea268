//! Trials and their CSV form (DESIGN.md §8).
//!
//! A trial CSV has a header row, comma separated; lines starting with `#` are comments.
//! Columns are matched by name, in any order; other columns are ignored:
//!
//! | column | meaning |
//! |---|---|
//! | `time_s` | time (s); must increase and be uniform within 1 %; not needed with a given rate |
//! | `gyro_<u>` | the sagittal gyroscope, `u` ∈ `mV V counts dps radps` |
//! | `gyro_y_<u>` | 6-axis files: the lateral gyroscope; the sagittal rate is `−gyro_y` |
//! | `acc_x_<u>`, `acc_z_<u>` | the accelerometer, `u` ∈ `mV V counts g mps2` |
//! | `temp_C` | optional temperature (°C) |
//!
//! Every error names the file, and the line and column where they apply.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use crate::error::{Error, Location, Result, ensure_finite, ensure_positive};
use crate::output::write_atomic;
use crate::sensor::Unit;

/// One recorded channel with its unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// The unit of the values.
    pub unit: Unit,
    /// The samples.
    pub values: Vec<f64>,
}

impl Channel {
    /// A channel from its unit and values.
    pub fn new(unit: Unit, values: Vec<f64>) -> Self {
        Self { unit, values }
    }
}

/// One recording of the foot IMU: the sagittal gyroscope, two accelerometer axes and,
/// optionally, the temperature, sampled uniformly.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    name: String,
    rate_hz: f64,
    start_s: f64,
    gyro: Channel,
    acc_x: Channel,
    acc_z: Channel,
    temp_c: Option<Vec<f64>>,
}

impl Trial {
    /// Builds a trial, checking units, lengths and values. `name` is used in messages and
    /// reports (the file path for a trial read from disk).
    pub fn new(
        name: impl Into<String>,
        rate_hz: f64,
        gyro: Channel,
        acc_x: Channel,
        acc_z: Channel,
        temp_c: Option<Vec<f64>>,
    ) -> Result<Self> {
        ensure_positive("sampling rate (Hz)", rate_hz)?;
        if !gyro.unit.is_gyro_unit() {
            return Err(Error::invalid(format!(
                "{} is not a gyroscope unit",
                gyro.unit
            )));
        }
        for (axis, c) in [("acc_x", &acc_x), ("acc_z", &acc_z)] {
            if !c.unit.is_accel_unit() {
                return Err(Error::invalid(format!(
                    "{axis}: {} is not an accelerometer unit",
                    c.unit
                )));
            }
        }
        let n = gyro.values.len();
        if n < 2 {
            return Err(Error::TooShort {
                what: "trial".into(),
                len: n,
                min: 2,
            });
        }
        for (what, len) in [
            ("acc_x", acc_x.values.len()),
            ("acc_z", acc_z.values.len()),
            ("temp_C", temp_c.as_ref().map_or(n, Vec::len)),
        ] {
            if len != n {
                return Err(Error::LengthMismatch {
                    what: what.into(),
                    expected: n,
                    found: len,
                });
            }
        }
        ensure_finite("gyroscope", &gyro.values)?;
        ensure_finite("acc_x", &acc_x.values)?;
        ensure_finite("acc_z", &acc_z.values)?;
        if let Some(t) = &temp_c {
            ensure_finite("temp_C", t)?;
        }
        Ok(Self {
            name: name.into(),
            rate_hz,
            start_s: 0.0,
            gyro,
            acc_x,
            acc_z,
            temp_c,
        })
    }

    /// The trial's name (its path when read from a file).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The same trial under another name.
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// The time of the first sample (s).
    pub fn start_s(&self) -> f64 {
        self.start_s
    }

    /// The same trial starting at another time (s).
    pub fn with_start_s(mut self, start_s: f64) -> Self {
        self.start_s = start_s;
        self
    }

    /// The sampling rate (Hz).
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.gyro.values.len()
    }

    /// Always false: a trial has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.gyro.values.is_empty()
    }

    /// The duration (s) from the first to the last sample.
    pub fn duration_s(&self) -> f64 {
        (self.len() - 1) as f64 / self.rate_hz
    }

    /// The sagittal gyroscope (toe-up positive).
    pub fn gyro(&self) -> &Channel {
        &self.gyro
    }

    /// The forward accelerometer axis.
    pub fn acc_x(&self) -> &Channel {
        &self.acc_x
    }

    /// The normal accelerometer axis.
    pub fn acc_z(&self) -> &Channel {
        &self.acc_z
    }

    /// The temperature (°C), when recorded.
    pub fn temp_c(&self) -> Option<&[f64]> {
        self.temp_c.as_deref()
    }

    /// The CSV text of the trial in the project's schema.
    pub fn to_csv(&self) -> String {
        let mut header = vec![
            "time_s".to_string(),
            format!("gyro_{}", self.gyro.unit),
            format!("acc_x_{}", self.acc_x.unit),
            format!("acc_z_{}", self.acc_z.unit),
        ];
        if self.temp_c.is_some() {
            header.push("temp_C".into());
        }
        let mut out = header.join(",");
        out.push('\n');
        for i in 0..self.len() {
            let t = self.start_s + i as f64 / self.rate_hz;
            out.push_str(&format!(
                "{t},{},{},{}",
                self.gyro.values[i], self.acc_x.values[i], self.acc_z.values[i]
            ));
            if let Some(temp) = &self.temp_c {
                out.push_str(&format!(",{}", temp[i]));
            }
            out.push('\n');
        }
        out
    }

    /// Writes the trial as CSV, atomically.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        write_atomic(path, self.to_csv().as_bytes())
    }
}

/// Options for reading a trial.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ReadOptions {
    /// The sampling rate (Hz). When given, `time_s` is not needed and is ignored.
    pub rate_hz: Option<f64>,
}

/// The largest relative deviation of a time step from the median step.
pub const MAX_TIME_STEP_DEVIATION: f64 = 0.01;

/// Trial CSV files, read one at a time as a fit processes them (see
/// [`crate::calibrate::TrialSource`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CsvFiles {
    /// The files.
    pub paths: Vec<PathBuf>,
    /// How to read them.
    pub options: ReadOptions,
}

impl crate::calibrate::TrialSource for CsvFiles {
    fn len(&self) -> usize {
        self.paths.len()
    }
    fn load(&self, index: usize) -> Result<Cow<'_, Trial>> {
        let path = self
            .paths
            .get(index)
            .ok_or_else(|| Error::invalid(format!("no trial {index}")))?;
        Ok(Cow::Owned(read_trial(path, &self.options)?))
    }
}

/// The largest input file read (bytes): a file is read whole, and its samples take about as
/// much memory again, so this bounds a run's memory near 1.5 GiB. An hour of a six-axis IMU at
/// 200 Hz is some 200 MB of CSV.
pub const MAX_INPUT_BYTES: u64 = 512 << 20;

/// A whole input file, refused before it is read when it is over [`MAX_INPUT_BYTES`].
pub fn read_input(path: &Path) -> Result<Vec<u8>> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let size = std::fs::metadata(path).map_err(io)?.len();
    if size > MAX_INPUT_BYTES {
        return Err(io(std::io::Error::other(format!(
            "the file is {:.1} MiB, over the {} MiB gaitcal reads (it reads a file whole): split \
             the recording into trials",
            size as f64 / f64::from(1u32 << 20),
            MAX_INPUT_BYTES >> 20
        ))));
    }
    std::fs::read(path).map_err(io)
}

/// Reads a trial CSV.
pub fn read_trial(path: &Path, options: &ReadOptions) -> Result<Trial> {
    parse_trial(&read_input(path)?, path, options)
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

fn unit_of(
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
                    // DESIGN.md §8: x forward, y left, z up; toe-up is −gyro_y.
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

/// One numeric cell. The location is only built for an error: this runs for every cell.
fn cell(
    record: &csv::ByteRecord,
    index: usize,
    name: &str,
    file: &Location,
    line: u64,
) -> Result<f64> {
    let at = || {
        file.clone()
            .at_line(line)
            .at_named_column(index + 1, name.to_string())
    };
    let raw = record
        .get(index)
        .ok_or_else(|| Error::parse(at(), "missing cell"))?
        .trim_ascii();
    if let Some(v) = parse_simple_decimal(raw) {
        return Ok(v);
    }
    let text = std::str::from_utf8(raw)
        .map_err(|_| Error::parse(at(), "the cell is not valid UTF-8 text"))?;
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

/// Clinger's fast path (1990) for the plain decimals a recorder writes (`-1310.1343`): when
/// the digits form an integer m < 2⁵³ and there are at most 22 decimals, `m / 10^k` is one
/// correctly rounded division of two exact doubles, so it equals the correctly rounded value of
/// the decimal, the same double `str::parse` gives. Anything else returns None and takes the
/// general parser.
fn parse_simple_decimal(s: &[u8]) -> Option<f64> {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    let (negative, digits) = match s.split_first()? {
        (b'-', rest) => (true, rest),
        (b'+', rest) => (false, rest),
        _ => (false, s),
    };
    let mut mantissa: u64 = 0;
    let mut decimals: Option<usize> = None;
    let mut count = 0usize;
    for &b in digits {
        match b {
            b'0'..=b'9' => {
                mantissa = mantissa.checked_mul(10)?.checked_add(u64::from(b - b'0'))?;
                count += 1;
                if let Some(d) = decimals.as_mut() {
                    *d += 1;
                }
            }
            b'.' if decimals.is_none() => decimals = Some(0),
            _ => return None,
        }
    }
    let k = decimals.unwrap_or(0);
    if count == 0 || mantissa >= 1 << 53 || k >= POW10.len() {
        return None;
    }
    let v = mantissa as f64 / POW10[k];
    Some(if negative { -v } else { v })
}

/// Numeric columns picked out of a CSV file, with the file line of every row.
pub(crate) struct Columns {
    pub(crate) values: Vec<Vec<f64>>,
    pub(crate) lines: Vec<u64>,
    pub(crate) header: Location,
}

/// Reads the CSV framing shared by every gaitcal input: an optional UTF-8 BOM, `#` comments, a
/// header row, comma-separated fields. `pick` chooses the columns to parse (index, name) from
/// the header; only those cells must be numbers.
fn read_columns<T>(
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
    let file = Location::file(path);
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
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
    // One record, reused for every row.
    let mut record = csv::ByteRecord::new();
    while reader.read_byte_record(&mut record).map_err(csv_error)? {
        let line = record.position().map_or(0, |p| p.line());
        for ((index, name), column) in picked.iter().zip(values.iter_mut()) {
            column.push(cell(&record, *index, name, &file, line)?);
        }
        lines.push(line);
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

/// Parses trial CSV text. `path` is only used in messages and as the trial's name.
pub fn parse_trial(bytes: &[u8], path: &Path, options: &ReadOptions) -> Result<Trial> {
    if let Some(rate) = options.rate_hz {
        ensure_positive("sampling rate (Hz)", rate)?;
    }
    let (mut columns, (signs, units, has_time, has_temp)) =
        read_columns(bytes, path, |names, loc| {
            let h = parse_header(names, loc)?;
            if h.time.is_none() && options.rate_hz.is_none() {
                return Err(Error::parse(
                    loc.clone(),
                    "missing column 'time_s' (or give the sampling rate)",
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
    let (rate_hz, start_s) = match (&time, options.rate_hz) {
        (Some(t), _) => (rate_from_time(t, &columns.lines, &file)?, t[0]),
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

/// One channel of a CSV file (its column `<prefix><unit>`), with the sampling rate from
/// `time_s` (or `rate_hz` when given).
pub fn read_channel(path: &Path, prefix: &str, rate_hz: Option<f64>) -> Result<(Channel, f64)> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let accept: fn(Unit) -> bool = if prefix.starts_with("gyro") {
        Unit::is_gyro_unit
    } else {
        Unit::is_accel_unit
    };
    let (mut columns, unit) = read_columns(&bytes, path, |names, loc| {
        let mut found = None;
        for (i, n) in names.iter().enumerate() {
            let at = loc.clone().at_named_column(i + 1, n.clone());
            // `gyro_` must not pick up `gyro_y_dps` of a 6-axis file.
            let rest = n.strip_prefix(prefix).unwrap_or("");
            if n.starts_with(prefix)
                && !rest.contains('_')
                && let Some(u) = unit_of(n, prefix, &at, accept)?
            {
                if found.is_some() {
                    return Err(Error::parse(
                        at,
                        format!("more than one {prefix}<unit> column"),
                    ));
                }
                found = Some((i, n.clone(), u));
            }
        }
        let (i, name, unit) = found
            .ok_or_else(|| Error::parse(loc.clone(), format!("missing column: {prefix}<unit>")))?;
        let mut picked = vec![(i, name)];
        if rate_hz.is_none() {
            let t = names.iter().position(|n| n == "time_s").ok_or_else(|| {
                Error::parse(
                    loc.clone(),
                    "missing column 'time_s' (or give the sampling rate)",
                )
            })?;
            picked.push((t, "time_s".to_string()));
        }
        Ok((picked, unit))
    })?;
    let rate = match rate_hz {
        Some(r) => {
            ensure_positive("sampling rate (Hz)", r)?;
            r
        }
        None => {
            let time = columns.values.pop().unwrap_or_default();
            if time.len() < 2 {
                return Err(Error::parse(
                    columns.header,
                    "need at least two rows to infer the rate",
                ));
            }
            rate_from_time(&time, &columns.lines, &Location::file(path))?
        }
    };
    Ok((
        Channel::new(unit, columns.values.pop().unwrap_or_default()),
        rate,
    ))
}

/// A gyroscope offset log against temperature (paper §3.1, §4: 13 h at 0.05 Hz).
#[derive(Debug, Clone, PartialEq)]
pub struct TemperatureLog {
    /// Temperature (°C).
    pub temp_c: Vec<f64>,
    /// The gyroscope output at rest.
    pub gyro: Channel,
}

/// Reads a temperature log: a CSV with `temp_C` and one gyroscope column (`gyro_<unit>`);
/// `time_s` and other columns are optional and ignored.
pub fn read_temperature_log(path: &Path) -> Result<TemperatureLog> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let (mut columns, unit) = read_columns(&bytes, path, |names, loc| {
        let temp = names
            .iter()
            .position(|n| n == "temp_C")
            .ok_or_else(|| Error::parse(loc.clone(), "missing column 'temp_C'"))?;
        let mut gyro = None;
        for (i, n) in names.iter().enumerate() {
            if let Some(u) = unit_of(
                n,
                "gyro_",
                &loc.clone().at_named_column(i + 1, n.clone()),
                Unit::is_gyro_unit,
            )? {
                if gyro.is_some() {
                    return Err(Error::parse(
                        loc.clone().at_named_column(i + 1, n.clone()),
                        "more than one gyroscope column",
                    ));
                }
                gyro = Some((i, n.clone(), u));
            }
        }
        let (gi, gname, unit) =
            gyro.ok_or_else(|| Error::parse(loc.clone(), "missing column: gyro_<unit>"))?;
        Ok((vec![(temp, "temp_C".to_string()), (gi, gname)], unit))
    })?;
    let gyro = columns.values.pop().unwrap_or_default();
    let temp_c = columns.values.pop().unwrap_or_default();
    Ok(TemperatureLog {
        temp_c,
        gyro: Channel::new(unit, gyro),
    })
}

impl TemperatureLog {
    /// The log's CSV text (`time_s,temp_C,gyro_<unit>`) at a sampling rate.
    pub fn to_csv(&self, rate_hz: f64) -> String {
        let mut out = format!("time_s,temp_C,gyro_{}\n", self.gyro.unit);
        for (i, (t, v)) in self.temp_c.iter().zip(&self.gyro.values).enumerate() {
            out.push_str(&format!("{},{t},{v}\n", i as f64 / rate_hz));
        }
        out
    }
}

/// The sampling rate from a time column: it must increase strictly and be uniform within 1 %.
pub(crate) fn rate_from_time(time: &[f64], lines: &[u64], file: &Location) -> Result<f64> {
    let mut steps = Vec::with_capacity(time.len() - 1);
    for i in 1..time.len() {
        let dt = time[i] - time[i - 1];
        if dt <= 0.0 {
            return Err(Error::parse(
                file.clone().at_line(lines[i]),
                format!(
                    "time_s does not increase: {} s follows {} s (line {})",
                    time[i],
                    time[i - 1],
                    lines[i - 1]
                ),
            ));
        }
        steps.push(dt);
    }
    let mut sorted = steps.clone();
    let middle = sorted.len() / 2;
    let median = *sorted.select_nth_unstable_by(middle, f64::total_cmp).1;
    for (i, dt) in steps.iter().enumerate() {
        if (dt - median).abs() > MAX_TIME_STEP_DEVIATION * median {
            return Err(Error::parse(
                file.clone().at_line(lines[i + 1]),
                format!(
                    "non-uniform sampling: a time step of {dt:.6} s after line {} is {:.2}× the median \
                     step {median:.6} s (dropped samples?); gaitcal needs steps uniform within 1 %",
                    lines[i],
                    dt / median
                ),
            ));
        }
    }
    let span = time[time.len() - 1] - time[0];
    Ok((time.len() - 1) as f64 / span)
}

#[cfg(test)]
mod tests {
    use super::*;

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
            "123456789012.3456",
            "-0.0",
            "5.",
        ] {
            assert_eq!(
                parse_simple_decimal(text.as_bytes()).map(f64::to_bits),
                Some(text.parse::<f64>().unwrap().to_bits()),
                "{text}"
            );
        }
        for text in [
            "1e3",
            "nan",
            "inf",
            "",
            "-",
            ".",
            "1.2.3",
            "9007199254740993",
            "0.12345678901234567890123",
            "1,5",
            " 1",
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
