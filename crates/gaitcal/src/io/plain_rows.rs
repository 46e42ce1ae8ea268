//! The rows of a plain CSV (no quote: what a recorder writes) read in one pass over the bytes,
//! outside the csv crate's general reader, with each number read where it stands by
//! fast-float2. The values, the lines and the errors are the general reader's: the proptest
//! `the_fast_path_reads_what_the_general_reader_reads` (io/csv.rs) checks it bit for bit.

use crate::error::{Error, Location, Result};

use super::csv::cell;
use rayon::prelude::*;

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
///
/// A large file is read in as many pieces as rayon has threads, each from a line start: the
/// rows are each piece's in turn, their lines shifted by the lines before the piece, so the
/// result is the one-piece read's. A piece that fails sends the whole file to the one-piece
/// read, which names the file's first error.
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
    let table = Table {
        fields,
        picked,
        slot: &slot,
        file,
        empty_as_nan,
    };
    let pieces = line_pieces(data, rayon::current_num_threads(), MIN_PIECE_BYTES);
    Some(table.in_pieces(data, &pieces, first_line).map(|mut piece| {
        for (k, first) in copies {
            piece.values[k] = piece.values[first].clone();
        }
        (piece.values, piece.lines)
    }))
}

/// The smallest piece worth a thread of its own (bytes).
const MIN_PIECE_BYTES: usize = 4 << 20;

/// `data` cut into at most `n` pieces of about equal size, each ending at a line end (but the
/// last) and none smaller than `min_bytes`.
fn line_pieces(data: &[u8], n: usize, min_bytes: usize) -> Vec<&[u8]> {
    let n = n.min(data.len() / min_bytes.max(1)).max(1);
    let mut pieces = Vec::with_capacity(n);
    let mut start = 0;
    for k in 1..n {
        let aim = (data.len() * k / n).max(start);
        let Some(end) = memchr::memchr(b'\n', &data[aim..]).map(|i| aim + i + 1) else {
            break;
        };
        pieces.push(&data[start..end]);
        start = end;
    }
    pieces.push(&data[start..]);
    pieces
}

/// What [`simple_rows`] reads in every piece.
struct Table<'a> {
    fields: usize,
    picked: &'a [(usize, String)],
    /// Which picked column each field fills, or `usize::MAX`.
    slot: &'a [usize],
    file: &'a Location,
    empty_as_nan: bool,
}

/// The rows of a piece of a file: each picked column's values, each row's line, and the line
/// after the piece.
struct Piece {
    values: Vec<Vec<f64>>,
    lines: Vec<u64>,
    end_line: u64,
}

/// The pieces' rows in turn, the lines of each shifted by the lines before it (the pieces were
/// read from line 0; the first is at `first_line`).
fn joined(parts: Vec<Piece>, first_line: u64) -> Piece {
    let rows: usize = parts.iter().map(|p| p.lines.len()).sum();
    let mut parts = parts.into_iter();
    let Some(mut all) = parts.next() else {
        return Piece {
            values: Vec::new(),
            lines: Vec::new(),
            end_line: first_line,
        };
    };
    all.lines.iter_mut().for_each(|l| *l += first_line);
    all.end_line += first_line;
    all.lines.reserve_exact(rows - all.lines.len());
    for column in &mut all.values {
        column.reserve_exact(rows - column.len());
    }
    for part in parts {
        for (column, more) in all.values.iter_mut().zip(&part.values) {
            column.extend_from_slice(more);
        }
        let shift = all.end_line;
        all.lines.extend(part.lines.iter().map(|l| l + shift));
        all.end_line += part.end_line;
    }
    all
}

impl Table<'_> {
    /// The rows of `data` (whose first line is `first_line`), read from `pieces` (`data` cut at
    /// line ends) in parallel: the one-piece read's, whose error is the file's first.
    fn in_pieces(&self, data: &[u8], pieces: &[&[u8]], first_line: u64) -> Result<Piece> {
        if pieces.len() < 2 {
            return self.piece(data, first_line);
        }
        let parts: Vec<Result<Piece>> = pieces.par_iter().map(|p| self.piece(p, 0)).collect();
        parts
            .into_iter()
            .collect::<Result<Vec<Piece>>>()
            .map(|parts| joined(parts, first_line))
            .or_else(|_| self.piece(data, first_line))
    }

    /// The rows of `data`, whose first line is `first_line`: one pass over the bytes.
    fn piece(&self, data: &[u8], first_line: u64) -> Result<Piece> {
        let Self {
            fields,
            picked,
            slot,
            file,
            empty_as_nan,
        } = *self;
        let last_picked = slot.iter().rposition(|&k| k != usize::MAX).unwrap_or(0);
        // Rows at most, as long as none is shorter than the shortest of the first 64: the
        // columns are not grown (and copied) as they fill, and capacity left over is never
        // touched.
        let shortest_row = memchr::memchr_iter(b'\n', data)
            .take(64)
            .scan(0, |start, end| {
                Some(end + 1 - std::mem::replace(start, end + 1))
            })
            .min()
            .unwrap_or(data.len())
            .max(1);
        let rows_guess = data.len() / shortest_row + 2;
        // One vector each (`vec![v; n]` clones, and a clone drops the capacity).
        let mut values: Vec<Vec<f64>> = (0..picked.len())
            .map(|_| Vec::with_capacity(rows_guess))
            .collect();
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
                if field > last_picked {
                    // No cell left to read: the line's end, and its commas counted.
                    let end = memchr::memchr(b'\n', &data[pos..]).map_or(data.len(), |k| pos + k);
                    field += memchr::memchr_iter(b',', &data[pos..end]).count() + 1;
                    pos = end + 1;
                    break;
                }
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
                return Err(row_error(
                    &data[row_start..row_end],
                    line,
                    fields,
                    picked,
                    file,
                    empty_as_nan,
                ));
            }
            lines.push(line);
            line += 1;
        }
        Ok(Piece {
            values,
            lines,
            end_line: line,
        })
    }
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
    if let Some((v, end)) = short_decimal(data, at) {
        return (Some(v), end);
    }
    match fast_float2::parse_partial::<f64, _>(&data[at..]) {
        Ok((v, n)) if v.is_finite() && matches!(data.get(at + n), None | Some(b',' | b'\n')) => {
            (Some(v), at + n)
        }
        _ => (None, at),
    }
}

/// Exact powers of ten, 10⁰ to 10²² (each a double exactly).
const POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The number at `data[at]` when it is a plain decimal (a sign, digits, a point, digits; no
/// exponent) of at most 2⁵³ as an integer and at most 22 decimals, ended by a comma, a line
/// end or the data's end, and where it ends. What a recorder writes (`-2.78189194`) reads
/// here in one pass, the rest through fast-float2.
///
/// Clinger's fast path (W. D. Clinger, "How to read floating point numbers accurately", PLDI
/// 1990), the first step of fast-float2's own: the digits m and the power 10ᵏ are both doubles
/// exactly, so the one correctly rounded division m / 10ᵏ is the correctly rounded value of the
/// decimal, the double `str::parse` gives.
#[inline]
fn short_decimal(data: &[u8], at: usize) -> Option<(f64, usize)> {
    let cell = data.get(at..)?;
    let negative = cell.first() == Some(&b'-');
    let mut i = usize::from(matches!(cell.first(), Some(b'-' | b'+')));
    let mut mantissa = 0u64;
    let mut digits = |i: &mut usize| {
        let start = *i;
        while *i < cell.len() && cell[*i].is_ascii_digit() {
            mantissa = mantissa
                .wrapping_mul(10)
                .wrapping_add(u64::from(cell[*i] - b'0'));
            *i += 1;
        }
        *i - start
    };
    let whole = digits(&mut i);
    let decimals = if cell.get(i) == Some(&b'.') {
        i += 1;
        digits(&mut i)
    } else {
        0
    };
    // At most 19 digits, so that the mantissa did not wrap.
    let exact = (1..=19).contains(&(whole + decimals))
        && mantissa <= 1 << 53
        && decimals < POWERS_OF_TEN.len()
        && matches!(cell.get(i), None | Some(b',' | b'\n'));
    if !exact {
        return None;
    }
    let v = mantissa as f64 / POWERS_OF_TEN[decimals];
    Some((if negative { -v } else { v }, at + i))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A row of the generated files: data, blank, a comment, or one the reader refuses.
    fn row() -> impl Strategy<Value = String> {
        prop_oneof![
            6 => prop::array::uniform3(-1e3..1e3f64).prop_map(|v| format!("{},{},{}\n", v[0], v[1], v[2])),
            1 => Just("\n".to_string()),
            1 => Just("# a note\n".to_string()),
            1 => Just("1,2\n".to_string()),
            1 => Just("1,x,3\n".to_string()),
        ]
    }

    proptest! {
        /// Read in pieces, a file gives the one-piece read's values and lines, or its error
        /// (the file's first, at its own line), however it is cut.
        #[test]
        fn pieces_read_what_one_piece_reads(
            rows in prop::collection::vec(row(), 1..60),
            last_newline in any::<bool>(),
            n in 2usize..6,
            min_bytes in 1usize..40,
            first_line in 1u64..5,
        ) {
            let mut text = rows.concat();
            if !last_newline {
                text.pop();
            }
            let data = text.as_bytes();
            let picked = [(0, "a".to_string()), (2, "c".to_string())];
            let file = Location::file(std::path::Path::new("r.csv"));
            let table = Table { fields: 3, picked: &picked, slot: &[0, usize::MAX, 1], file: &file, empty_as_nan: false };
            let pieces = line_pieces(data, n, min_bytes);
            prop_assert_eq!(pieces.concat(), data.to_vec());
            let whole = table.piece(data, first_line);
            let cut = table.in_pieces(data, &pieces, first_line);
            match (whole, cut) {
                (Ok(w), Ok(c)) => {
                    prop_assert_eq!(&w.lines, &c.lines);
                    prop_assert_eq!(w.end_line, c.end_line);
                    prop_assert_eq!(w.values.len(), c.values.len());
                    for (a, b) in w.values.iter().zip(&c.values) {
                        prop_assert_eq!(a.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), b.iter().map(|v| v.to_bits()).collect::<Vec<_>>());
                    }
                }
                (Err(w), Err(c)) => prop_assert_eq!(w.to_string(), c.to_string()),
                (w, c) => prop_assert!(false, "one read failed: {:?} / {:?}", w.err(), c.err()),
            }
        }
    }
}
