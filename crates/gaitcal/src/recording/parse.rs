//! A six-axis recording's columns read into a [`Recording`]: which columns the map picks
//! ([`plan_columns`]), and what their values become ([`assemble`]), for CSV text and for the
//! columnar files alike.

use crate::hint::Hint;
use std::path::Path;

use super::{
    ColumnMap, ColumnSource, MAX_ACC_MPS2, MAX_GYRO_RADPS, MAX_RATE_HZ, MIN_RATE_HZ, Quantity,
    Recording, TimeUnit,
};
use crate::error::{Error, Location, Num, Result, ensure_positive};
use crate::io::csv::{read_columns_with_header, with_line_ends_checked, without_cut_off_line};
use crate::io::time::time_base;
use crate::units::{STANDARD_GRAVITY, Unit};

/// Parses a six-axis recording from CSV text; `path` names it in messages.
pub fn parse_recording(
    bytes: &[u8],
    path: &Path,
    map: &ColumnMap,
    rate_hz: Option<f64>,
) -> Result<Recording> {
    let bytes = with_line_ends_checked(bytes, path)?;
    let (bytes, cut_off) = without_cut_off_line(&bytes, path);
    let mut recording = parse_complete(bytes, path, map, rate_hz)?;
    recording.read_warning = cut_off;
    Ok(recording)
}

fn parse_complete(
    bytes: &[u8],
    path: &Path,
    map: &ColumnMap,
    rate_hz: Option<f64>,
) -> Result<Recording> {
    at_rate(rate_hz, path, |rate| parse_columns(bytes, path, map, rate))
}

/// A recording read by `parse` (with a rate, or by its time column with None) at the rate
/// given, if any. A time column in seconds must agree with the rate given, and the samples
/// read with it are the recording's at that rate (the file is parsed once); one that cannot
/// be read (or counts samples) is replaced by the rate, as asked.
pub(crate) fn at_rate(
    rate_hz: Option<f64>,
    path: &Path,
    parse: impl Fn(Option<f64>) -> Result<Recording>,
) -> Result<Recording> {
    if let Some(r) = rate_hz {
        ensure_positive("sampling rate (Hz)", r)?;
        if let Ok(by_time) = parse(None) {
            check_rate_agrees(path, by_time.rate_hz, r)?;
            return Ok(Recording {
                rate_hz: r,
                start_s: 0.0,
                time_base: None,
                ..by_time
            });
        }
    }
    parse(rate_hz)
}

/// An error unless the rate of a time column agrees with the rate given within 1 %.
pub(crate) fn check_rate_agrees(path: &Path, by_time_hz: f64, given_hz: f64) -> Result<()> {
    if (by_time_hz / given_hz - 1.0).abs() > 0.01 {
        return Err(Error::invalid_in(
            path,
            format!(
                "the time column says {by_time_hz:.4} Hz but the rate given ({rate}) says \
             {given_hz} Hz: drop the rate to read the time column as it comes, or check which is \
             right",
                rate = Hint::Rate,
                given_hz = Num(given_hz)
            ),
        ));
    }
    Ok(())
}

pub(crate) fn parse_columns(
    bytes: &[u8],
    path: &Path,
    map: &ColumnMap,
    rate_hz: Option<f64>,
) -> Result<Recording> {
    let (columns, plan) = read_columns_with_header(bytes, path, map.header_rows, |names, loc| {
        let plan = plan_columns(names, loc, map, rate_hz)?;
        Ok((plan.picked.clone(), plan))
    })?;
    assemble(
        path,
        rate_hz,
        plan,
        columns.values,
        &columns.lines,
        columns.header,
    )
}

/// Which of a file's columns hold which quantity.
pub(crate) struct ColumnPlan {
    /// Each column read: its index and name.
    pub(crate) picked: Vec<(usize, String)>,
    /// What each column read holds, in the same order.
    pub(crate) sources: Vec<(Quantity, ColumnSource)>,
}

/// The columns of a file with these `names` (its header at `loc`) that `map` reads (the
/// project's schema from the names when the map is empty), the time column left out when a
/// rate is given; an error naming a column the map names and the file lacks, or a quantity
/// no column holds.
pub(crate) fn plan_columns(
    names: &[String],
    loc: &Location,
    map: &ColumnMap,
    rate_hz: Option<f64>,
) -> Result<ColumnPlan> {
    let entries = if map.entries.is_empty() {
        ColumnMap::gaitcal_from_header(names, loc)?
    } else {
        map.entries.clone()
    };
    let mut picked = Vec::new();
    let mut plan = Vec::new();
    for (quantity, src) in &entries {
        if *quantity == Quantity::Time && rate_hz.is_some() {
            continue;
        }
        let index = match src
            .column
            .strip_prefix('#')
            .and_then(|n| n.parse::<usize>().ok())
        {
            Some(i) if i < names.len() => i,
            Some(i) => {
                return Err(Error::parse(
                    loc.clone(),
                    format!("there is no column #{i}: the file has {}", names.len()),
                ));
            }
            None => names.iter().position(|n| *n == src.column).ok_or_else(|| {
                Error::parse(
                    loc.clone(),
                    format!("missing column '{}' (the {quantity})", src.column),
                )
            })?,
        };
        picked.push((index, src.column.clone()));
        plan.push((*quantity, src.clone()));
    }
    for required in (0..3).map(Quantity::Gyro).chain((0..3).map(Quantity::Acc)) {
        if !plan.iter().any(|(q, _)| *q == required) {
            return Err(Error::parse(
                loc.clone(),
                format!(
                    "no column holds the {required}: name it with a column map ({})",
                    Hint::Map.with(format!(
                        "{}=COLUMN:UNIT",
                        match required {
                            Quantity::Gyro(i) => ["gyro_x", "gyro_y", "gyro_z"][i.min(2)],
                            Quantity::Acc(i) => ["acc_x", "acc_y", "acc_z"][i.min(2)],
                            Quantity::Time => "time",
                        }
                    ))
                ),
            ));
        }
    }
    Ok(ColumnPlan {
        picked,
        sources: plan,
    })
}

/// The recording of the columns `plan` read from `path` (`values`, one vector a column; row k
/// at file line `lines[k]`, header at `header`): scaled to rad/s and m/s², each cell held to a
/// body-worn IMU's range, its rate from the time column or `rate_hz`.
pub(crate) fn assemble(
    path: &Path,
    rate_hz: Option<f64>,
    plan: ColumnPlan,
    values: Vec<Vec<f64>>,
    lines: &[u64],
    header: Location,
) -> Result<Recording> {
    let file = Location::file(path);
    let (mut gyro, mut acc): ([Vec<f64>; 3], [Vec<f64>; 3]) = Default::default();
    let mut time: Option<(Vec<f64>, TimeUnit)> = None;
    for (((quantity, src), values), (index, name)) in
        plan.sources.into_iter().zip(values).zip(plan.picked)
    {
        // Plausible for a body-worn IMU, after conversion: a cell of 1e300 (or a wrong unit)
        // is a fault named where it is, never a NaN in every total.
        let (limit, unit) = match (quantity, src.unit) {
            (Quantity::Time, _) => (f64::INFINITY, "s"),
            (Quantity::Gyro(_), Some(Unit::DegPerSec)) => (MAX_GYRO_RADPS.to_degrees(), "deg/s"),
            (Quantity::Gyro(_), _) => (MAX_GYRO_RADPS, "rad/s"),
            (Quantity::Acc(_), Some(Unit::G)) => (MAX_ACC_MPS2 / STANDARD_GRAVITY, "g"),
            (Quantity::Acc(_), _) => (MAX_ACC_MPS2, "m/s²"),
        };
        // Then to rad/s and m/s².
        let to_si = match (quantity, src.unit) {
            (Quantity::Gyro(_), Some(Unit::DegPerSec)) => std::f64::consts::PI / 180.0,
            (Quantity::Acc(_), Some(Unit::G)) => STANDARD_GRAVITY,
            _ => 1.0,
        };
        // Checked (a pass that reads only, and vectorises), then scaled and converted in one
        // pass, in place: the column's own vector becomes the recording's. Each cell is
        // (v·scale)·to_si, as two passes gave it. `|x| ≤ bound` is false for NaN and ±∞.
        let mut scaled = values;
        let bound = limit.min(f64::MAX);
        let plausible = |v: f64| (v * src.scale).abs() <= bound;
        let fault = if scaled.iter().fold(true, |ok, &v| ok & plausible(v)) {
            None
        } else {
            scaled
                .iter()
                .position(|&v| !plausible(v))
                .map(|k| (k, scaled[k] * src.scale))
        };
        if (src.scale, to_si) != (1.0, 1.0) {
            scaled.iter_mut().for_each(|v| *v = *v * src.scale * to_si);
        }
        if let Some((k, value)) = fault {
            return Err(Error::parse(
                file.clone()
                    .at_line(lines[k])
                    .at_named_column(index + 1, name),
                format!(
                    "the {quantity} reads {value:.4e} {unit}, beyond any body-worn IMU's range \
                     (±{limit:.0} {unit}): a corrupt cell, or the wrong unit or scale for this \
                     column ({}, {})",
                    Hint::Format,
                    Hint::Map
                ),
            ));
        }
        match quantity {
            Quantity::Time => time = Some((scaled, src.time_unit)),
            Quantity::Gyro(i) => gyro[i] = scaled,
            Quantity::Acc(i) => acc[i] = scaled,
        }
    }
    if lines.len() < 2 {
        return Err(Error::parse(
            header,
            "the file has fewer than two data rows",
        ));
    }
    let (rate, start, time_base) = match (rate_hz, time) {
        (Some(r), _) => (r, 0.0, None),
        (None, Some((t, unit))) => {
            let counts = t.windows(2).all(|w| w[1] - w[0] == 1.0);
            match unit {
                TimeUnit::Samples => {
                    return Err(Error::invalid_in(
                        path,
                        format!(
                            "the time column counts samples: give the sampling rate ({})",
                            Hint::Rate
                        ),
                    ));
                }
                TimeUnit::Auto if counts => {
                    return Err(Error::invalid_in(
                        path,
                        format!(
                            "the index counts samples (0, 1, 2, ...): give the sampling rate ({}; gaitmap's NilsPods record at 204.8 Hz)",
                            Hint::Rate
                        ),
                    ));
                }
                _ => {
                    let tb = time_base(&t, lines, &file)?;
                    (tb.rate_hz, tb.start_s, Some(tb))
                }
            }
        }
        (None, None) => {
            return Err(Error::invalid_in(
                path,
                format!("no time column: give the sampling rate ({})", Hint::Rate),
            ));
        }
    };
    if !(MIN_RATE_HZ..=MAX_RATE_HZ).contains(&rate) {
        return Err(Error::invalid_in(
            path,
            format!(
                "a sampling rate of {rate:.4} Hz is implausible for a foot IMU ({MIN_RATE_HZ}–\
             {MAX_RATE_HZ} Hz): {}",
                if rate_hz.is_some() {
                    format!("check the rate given ({})", Hint::Rate)
                } else {
                    format!(
                        "is the time column in ms? ({}), or give the rate ({})",
                        Hint::Map.with("time=COLUMN:s:0.001"),
                        Hint::Rate
                    )
                }
            ),
        ));
    }
    let mut r = Recording::new(path.display().to_string(), rate, gyro, acc)?;
    r.start_s = start;
    r.time_base = time_base;
    Ok(r)
}
