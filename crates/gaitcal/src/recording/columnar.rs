//! Six-axis recordings in columnar files: Apache Parquet and NumPy's `.npy` / `.npz`. A file
//! is known by its first bytes, whatever its name. Its columns are named as a CSV header's
//! are (a Parquet leaf's path, a structured array's field, an `.npz` member's name; `#0`,
//! `#1`, ... by position), so the same [`ColumnMap`] (`--map`, `--format`) reads it, and its
//! values go through the same checks ([`super::assemble`]). A message's line is the row,
//! counted from 1.
//!
//! A file is read a block of rows at a time (a Parquet row group, 65,536 rows of an array),
//! so that [`ColumnarCursor`] streams it in memory bounded by a block and a chunk.

use std::io::Read;
use std::path::{Path, PathBuf};

use super::{ColumnMap, ColumnPlan, Recording, assemble, plan_columns};
use crate::error::{Error, Location, Result};
use crate::io::npy::NpyTable;
use crate::io::parquet::ParquetTable;

/// A columnar file's kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Columnar {
    /// Apache Parquet (`PAR1` first).
    Parquet,
    /// A NumPy array (`\x93NUMPY`), or a zip of them (`.npz`).
    Npy,
}

impl Columnar {
    /// The columnar kind of the file at `path` by its first bytes; None for text (or a file
    /// that cannot be opened, whose error the text reader names).
    pub(crate) fn of_file(path: &Path) -> Option<Self> {
        let mut file = std::fs::File::open(path).ok()?;
        let mut head = [0u8; 6];
        let n = file.read(&mut head).unwrap_or(0);
        match &head[..n] {
            [b'P', b'A', b'R', b'1', ..] => Some(Self::Parquet),
            [0x93, b'N', b'U', b'M', b'P', b'Y'] | [b'P', b'K', 3, 4, ..] => Some(Self::Npy),
            _ => None,
        }
    }
}

/// A columnar file open for reading, whichever kind.
pub(crate) enum Table {
    Parquet(ParquetTable),
    Npy(NpyTable),
}

impl Table {
    /// Opens `path` as a table of `kind` (its schema or header; no values yet).
    pub(crate) fn open(path: &Path, kind: Columnar) -> Result<Self> {
        Ok(match kind {
            Columnar::Parquet => Self::Parquet(ParquetTable::open(path)?),
            Columnar::Npy => Self::Npy(NpyTable::open(path)?),
        })
    }
    fn names(&self) -> &[String] {
        match self {
            Self::Parquet(t) => t.names(),
            Self::Npy(t) => t.names(),
        }
    }
    fn blocks(&self) -> usize {
        match self {
            Self::Parquet(t) => t.row_groups(),
            Self::Npy(t) => t.blocks(),
        }
    }
    fn rows(&self) -> usize {
        match self {
            Self::Parquet(t) => t.rows(),
            Self::Npy(t) => t.rows(),
        }
    }
    /// Block `block`'s values of the columns `picked`; `first_row` is its first row's index.
    fn read_block(
        &self,
        block: usize,
        picked: &[usize],
        first_row: usize,
    ) -> Result<Vec<Vec<f64>>> {
        match self {
            Self::Parquet(t) => t.read_group(block, picked, first_row),
            Self::Npy(t) => t.read_block(block, picked),
        }
    }
}

/// Reads a whole columnar recording, as [`super::read_recording`] reads a CSV one.
pub(crate) fn read_columnar(
    path: &Path,
    kind: Columnar,
    map: &ColumnMap,
    rate_hz: Option<f64>,
) -> Result<Recording> {
    // Read whole, a columnar file is held to the CSV's bound (a larger one is read in chunks).
    crate::io::check_size(path, crate::io::MAX_INPUT_BYTES)?;
    let table = Table::open(path, kind)?;
    let header = Location::file(path);
    let rows = table.rows();
    super::at_rate(rate_hz, path, |rate| {
        let plan = plan_columns(table.names(), &header, map, rate)?;
        let picked: Vec<usize> = plan.picked.iter().map(|p| p.0).collect();
        let mut values: Vec<Vec<f64>> = Vec::new();
        let mut first_row = 0;
        for block in 0..table.blocks() {
            let got = table.read_block(block, &picked, first_row)?;
            first_row += got.first().map_or(0, Vec::len);
            if values.is_empty() {
                // The first block's vectors become the columns, grown once to the file's rows.
                values = got;
                values
                    .iter_mut()
                    .for_each(|v| v.reserve_exact(rows.saturating_sub(v.len())));
                continue;
            }
            for (all, more) in values.iter_mut().zip(got) {
                all.extend(more);
            }
        }
        values.resize(picked.len(), Vec::new());
        check_rows(path, &values, rows)?;
        let lines: Vec<u64> = (1..=rows as u64).collect();
        assemble(path, rate, plan, values, &lines, header.clone())
    })
}

/// An error unless every column has the file's `rows` values.
fn check_rows(path: &Path, values: &[Vec<f64>], rows: usize) -> Result<()> {
    match values.iter().find(|v| v.len() != rows) {
        Some(v) => Err(Error::parse(
            Location::file(path),
            format!(
                "a column holds {} values where the file says {rows} rows",
                v.len()
            ),
        )),
        None => Ok(()),
    }
}

/// A columnar recording read a chunk of rows at a time (for [`super::RecordingChunks`]).
pub(crate) struct ColumnarCursor {
    path: PathBuf,
    map: ColumnMap,
    table: Table,
    /// The columns read: the map's with the time column when the file has one.
    wide: ColumnPlan,
    /// The next block to read, and the rows of those read but not yet taken.
    block: usize,
    buffered: Vec<Vec<f64>>,
    taken: usize,
    /// The index of the next row to take.
    row: usize,
    /// The last row taken, put first in the next chunk (a chunk of one new row still has two
    /// samples, and its time column a step), then dropped.
    carried: Option<Vec<f64>>,
}

impl ColumnarCursor {
    pub(crate) fn open(
        path: &Path,
        kind: Columnar,
        map: &ColumnMap,
        rate_hz: Option<f64>,
    ) -> Result<Self> {
        let table = Table::open(path, kind)?;
        let header = Location::file(path);
        let wide = match plan_columns(table.names(), &header, map, None) {
            Ok(plan) => plan,
            Err(e) if rate_hz.is_none() => return Err(e),
            Err(_) => plan_columns(table.names(), &header, map, rate_hz)?,
        };
        Ok(Self {
            path: path.to_path_buf(),
            map: map.clone(),
            table,
            wide,
            block: 0,
            buffered: Vec::new(),
            taken: 0,
            row: 0,
            carried: None,
        })
    }

    /// The next at most `rows` new rows (at least one), the carried row first (the caller
    /// drops it from the recording made of them: the bool is whether there is one); None at
    /// the end.
    pub(crate) fn next_rows(&mut self, rows: usize) -> Result<Option<(ChunkRows, bool)>> {
        let picked: Vec<usize> = self.wide.picked.iter().map(|p| p.0).collect();
        let mut columns: Vec<Vec<f64>> = vec![Vec::new(); picked.len()];
        let carried = self.carried.take();
        if let Some(row) = &carried {
            for (c, v) in columns.iter_mut().zip(row) {
                c.push(*v);
            }
        }
        let first_line = self.row as u64 + 1 - u64::from(carried.is_some());
        let mut new_rows = 0;
        while new_rows < rows.max(1) {
            let left = self.buffered.first().map_or(0, Vec::len) - self.taken;
            if left == 0 {
                if self.block == self.table.blocks() {
                    break;
                }
                self.buffered = self.table.read_block(self.block, &picked, self.row)?;
                self.block += 1;
                self.taken = 0;
                continue;
            }
            let n = left.min(rows.max(1) - new_rows);
            for (c, b) in columns.iter_mut().zip(&self.buffered) {
                c.extend_from_slice(&b[self.taken..self.taken + n]);
            }
            (self.taken, self.row, new_rows) = (self.taken + n, self.row + n, new_rows + n);
        }
        if new_rows == 0 {
            return Ok(None);
        }
        self.carried = Some(columns.iter().map(|c| c[c.len() - 1]).collect());
        Ok(Some((
            ChunkRows {
                columns,
                first_line,
                picked,
            },
            carried.is_some(),
        )))
    }

    /// The recording of a chunk's rows, by its time column (`rate_hz` None) or at a rate.
    pub(crate) fn parse(&self, rows: &ChunkRows, rate_hz: Option<f64>) -> Result<Recording> {
        let header = Location::file(&self.path);
        let plan = plan_columns(self.table.names(), &header, &self.map, rate_hz)?;
        let values = plan
            .picked
            .iter()
            .map(|(index, _)| {
                let k = rows.picked.iter().position(|p| p == index).unwrap_or(0);
                rows.columns[k].clone()
            })
            .collect();
        let n = rows.columns.first().map_or(0, Vec::len) as u64;
        let lines: Vec<u64> = (rows.first_line..rows.first_line + n).collect();
        assemble(&self.path, rate_hz, plan, values, &lines, header)
    }
}

/// A chunk's rows of the columns a cursor reads.
pub(crate) struct ChunkRows {
    columns: Vec<Vec<f64>>,
    first_line: u64,
    picked: Vec<usize>,
}

impl ChunkRows {
    /// The chunk's first row (counted from 1).
    pub(crate) fn first_line(&self) -> u64 {
        self.first_line
    }
}
