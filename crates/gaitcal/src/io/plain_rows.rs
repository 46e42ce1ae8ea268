//! The rows of a plain CSV (no quote: what a recorder writes) read in one pass over the bytes,
//! outside the csv crate's general reader, with each number read where it stands by
//! fast-float2. The values, the lines and the errors are the general reader's: the proptest
//! `the_fast_path_reads_what_the_general_reader_reads` (io/csv.rs) checks it bit for bit.

use crate::error::{Error, Location, Result};

use super::csv::cell;

/// A whole cell read by [`scan_decimal`]: the double `str::parse` gives, or None for the
/// general parser (and its message).
pub(crate) fn parse_simple_decimal(s: &[u8]) -> Option<f64> {
    match scan_decimal(s, 0) {
        (Some(v), end) if end == s.len() => Some(v),
        _ => None,
    }
}

/// Each picked column's values, and each row's line.
pub(super) type Rows = (Vec<Vec<f64>>, Vec<u64>);

/// The data rows of a plain CSV (no quotes; what a recorder writes) read without the general
/// reader: lines split at `\n` (the file's line ends are `\n` by now), blank and `#` lines
/// skipped as the reader skips them, fields split at commas, and each picked cell read by
/// [`cell`]. `data` is the file after its header, whose first line is `first_line`. None when
/// a quote makes the file more than plain, for the general reader; otherwise the values and
/// each row's line, or the first error, named at the row's own line (the general reader names
/// a row after a blank or comment line at that line).
///
/// One pass over the bytes: a picked cell's digits are read as they are met
/// ([`scan_decimal`]), an unpicked cell is skipped with memchr, and no row is split into a
/// vector of cells. A row where anything fails is read again by [`row_error`], which names
/// the error the general reader names: a wrong field count before a bad cell, and the picked
/// cells in the order picked.
pub(super) fn simple_rows(
    data: &[u8],
    first_line: u64,
    fields: usize,
    picked: &[(usize, String)],
    file: &Location,
    empty_as_nan: bool,
) -> Option<Result<Rows>> {
    if memchr::memchr(b'"', data).is_some() {
        return None;
    }
    // Which picked column each field fills (a field picked twice fills the first, and is
    // copied after).
    let mut slot = vec![usize::MAX; fields];
    let mut copies = Vec::new();
    for (k, (index, _)) in picked.iter().enumerate() {
        match slot.get(*index) {
            Some(&usize::MAX) => slot[*index] = k,
            Some(&first) => copies.push((k, first)),
            None => {
                return Some(Err(row_error(
                    data,
                    first_line,
                    fields,
                    picked,
                    file,
                    empty_as_nan,
                )));
            }
        }
    }
    let first_row = memchr::memchr(b'\n', data).unwrap_or(data.len()).max(1);
    let rows_guess = data.len() / first_row + 2;
    let mut values = vec![Vec::with_capacity(rows_guess); picked.len()];
    let mut lines = Vec::with_capacity(rows_guess);
    let (mut pos, mut line) = (0, first_line);
    while pos < data.len() {
        let row_start = pos;
        if data[pos] == b'\n' || data[pos] == b'#' {
            pos = memchr::memchr(b'\n', &data[pos..]).map_or(data.len(), |k| pos + k + 1);
            line += 1;
            continue;
        }
        let mut field = 0;
        let mut failed = false;
        loop {
            let target = slot.get(field).copied().unwrap_or(usize::MAX);
            let end = if target == usize::MAX {
                memchr::memchr2(b',', b'\n', &data[pos..]).map_or(data.len(), |k| pos + k)
            } else {
                match scan_decimal(data, pos) {
                    (Some(v), end) => {
                        values[target].push(v);
                        end
                    }
                    (None, _) => {
                        let end = memchr::memchr2(b',', b'\n', &data[pos..])
                            .map_or(data.len(), |k| pos + k);
                        match cell(Some(&data[pos..end]), field, "", file, line, empty_as_nan) {
                            Ok(v) => values[target].push(v),
                            Err(_) => failed = true,
                        }
                        end
                    }
                }
            };
            field += 1;
            pos = end + 1;
            if end >= data.len() || data[end] == b'\n' {
                break;
            }
        }
        if failed || field != fields {
            let row_end = pos.min(data.len());
            return Some(Err(row_error(
                &data[row_start..row_end],
                line,
                fields,
                picked,
                file,
                empty_as_nan,
            )));
        }
        lines.push(line);
        line += 1;
    }
    for (k, first) in copies {
        values[k] = values[first].clone();
    }
    Some(Ok((values, lines)))
}

/// The error of the first failing row of `rows` (the first at line `line`), as the general
/// reader orders them: the row's field count, then its picked cells in the order picked.
fn row_error(
    rows: &[u8],
    line: u64,
    fields: usize,
    picked: &[(usize, String)],
    file: &Location,
    empty_as_nan: bool,
) -> Error {
    for (line, row) in (line..).zip(rows.split(|&b| b == b'\n')) {
        if row.is_empty() || row[0] == b'#' {
            continue;
        }
        let cells: Vec<&[u8]> = row.split(|&b| b == b',').collect();
        if cells.len() != fields {
            return Error::parse(
                file.clone().at_line(line),
                format!(
                    "this row has {} fields but the header has {fields}",
                    cells.len()
                ),
            );
        }
        for (index, name) in picked {
            if let Err(e) = cell(
                cells.get(*index).copied(),
                *index,
                name,
                file,
                line,
                empty_as_nan,
            ) {
                return e;
            }
        }
    }
    Error::parse(file.clone().at_line(line), "this row cannot be read")
}

/// The number that starts at `data[at]`, read in place by fast-float2 (Lemire's algorithm,
/// correctly rounded, so the double `str::parse` gives), and where it ends: None unless it is
/// finite and ends at a comma, a line end or the data's end (an exponent cut short, a space,
/// `inf`), for [`cell`] to read or name.
#[inline]
fn scan_decimal(data: &[u8], at: usize) -> (Option<f64>, usize) {
    match fast_float2::parse_partial::<f64, _>(&data[at..]) {
        Ok((v, n)) if v.is_finite() && matches!(data.get(at + n), None | Some(b',' | b'\n')) => {
            (Some(v), at + n)
        }
        _ => (None, at),
    }
}
