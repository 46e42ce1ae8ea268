//! Parquet tables (Apache Parquet, read with the arrow-rs `parquet` crate, no Arrow arrays):
//! a column's name is its leaf's path (`gyro_x`, or `imu.gyro_x` inside a group), and its
//! values are read as doubles, row group by row group, so that a long recording is streamed
//! with memory bounded by a row group.
//!
//! Numbers of any width read exactly as doubles (FLOAT, DOUBLE, INT32; INT64 up to 2⁵³ and
//! beyond to the nearest double); a TIMESTAMP or TIME column reads in seconds, so that a
//! pandas `datetime64` column is a time column. A null cell, a text column or a nested list
//! is refused with the row and column it is at: a recording has a value in every cell.

use std::fs::File;
use std::path::{Path, PathBuf};

use parquet::basic::{LogicalType, TimeUnit, Type as PhysicalType};
use parquet::column::reader::ColumnReader;
use parquet::file::reader::{ChunkReader, FileReader, Length, SerializedFileReader};
use rayon::prelude::*;

use crate::error::{Error, Location, Result};

/// How many values a column reader is asked for at a time.
const BATCH_ROWS: usize = 64 * 1024;

/// A Parquet file open for reading its columns.
pub(crate) struct ParquetTable {
    path: PathBuf,
    reader: SerializedFileReader<FileAt>,
    names: Vec<String>,
}

/// A file read at positions (`pread`): its column chunks are read by several threads at
/// once, and the clones of a [`File`] (what the `parquet` crate's own reader of a `File`
/// reads through, seeking) share one offset.
struct FileAt {
    file: File,
    len: u64,
}

impl Length for FileAt {
    fn len(&self) -> u64 {
        self.len
    }
}

impl ChunkReader for FileAt {
    type T = std::io::BufReader<ReadAt>;

    fn get_read(&self, start: u64) -> parquet::errors::Result<Self::T> {
        Ok(std::io::BufReader::new(ReadAt {
            file: self.file.try_clone()?,
            at: start,
        }))
    }

    fn get_bytes(&self, start: u64, length: usize) -> parquet::errors::Result<bytes::Bytes> {
        let mut buffer = vec![0; length];
        std::io::Read::read_exact(
            &mut ReadAt {
                file: self.file.try_clone()?,
                at: start,
            },
            &mut buffer,
        )?;
        Ok(buffer.into())
    }
}

/// A file read onwards from a position, without moving the file's own offset.
struct ReadAt {
    file: File,
    at: u64,
}

impl std::io::Read for ReadAt {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = read_at(&self.file, buf, self.at)?;
        self.at += n as u64;
        Ok(n)
    }
}

/// Up to `buffer.len()` bytes of `file` from `offset`, its offset untouched (Unix's `pread`).
#[cfg(unix)]
fn read_at(file: &File, buffer: &mut [u8], offset: u64) -> std::io::Result<usize> {
    std::os::unix::fs::FileExt::read_at(file, buffer, offset)
}

/// Up to `buffer.len()` bytes of `file` from `offset` (Windows' positioned read).
#[cfg(windows)]
fn read_at(file: &File, buffer: &mut [u8], offset: u64) -> std::io::Result<usize> {
    std::os::windows::fs::FileExt::seek_read(file, buffer, offset)
}

impl ParquetTable {
    /// Opens `path` and reads its footer (schema, row groups).
    pub(crate) fn open(path: &Path) -> Result<Self> {
        let file = File::open(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let file_len = file.metadata().map(|m| m.len()).unwrap_or(0);
        let reader = SerializedFileReader::new(FileAt {
            file,
            len: file_len,
        })
        .map_err(|e| failed(path, None, &e))?;
        // Each column chunk must lie inside the file: the parquet crate asserts (panics) on a
        // negative offset or size, which only a corrupt footer holds (found by fuzzing).
        for (g, rg) in reader.metadata().row_groups().iter().enumerate() {
            for (c, col) in rg.columns().iter().enumerate() {
                let start = col
                    .dictionary_page_offset()
                    .unwrap_or(col.data_page_offset());
                let inside = u64::try_from(start)
                    .ok()
                    .zip(u64::try_from(col.compressed_size()).ok())
                    .and_then(|(s, n)| s.checked_add(n))
                    .is_some_and(|end| end <= file_len);
                if !inside {
                    return Err(failed(
                        path,
                        None,
                        &format!(
                            "column chunk {} of row group {} lies outside the file (a corrupt \
                             footer)",
                            c + 1,
                            g + 1
                        ),
                    ));
                }
            }
        }
        let schema = reader.metadata().file_metadata().schema_descr();
        let names = schema.columns().iter().map(|c| c.path().string()).collect();
        Ok(Self {
            path: path.to_path_buf(),
            reader,
            names,
        })
    }

    /// Every leaf column's name, in the file's order.
    pub(crate) fn names(&self) -> &[String] {
        &self.names
    }

    /// The number of rows.
    pub(crate) fn rows(&self) -> usize {
        usize::try_from(self.reader.metadata().file_metadata().num_rows()).unwrap_or(0)
    }

    /// The number of row groups.
    pub(crate) fn row_groups(&self) -> usize {
        self.reader.num_row_groups()
    }

    /// Row group `group`'s values of each column in `picked` (indices into [`Self::names`]),
    /// one vector each; `first_row` (0-based, the row group's first row in the file) names a
    /// null cell's row.
    pub(crate) fn read_group(
        &self,
        group: usize,
        picked: &[usize],
        first_row: usize,
    ) -> Result<Vec<Vec<f64>>> {
        let rows = self
            .reader
            .metadata()
            .row_groups()
            .get(group)
            .map_or(0, |g| usize::try_from(g.num_rows()).unwrap_or(0));
        // The columns in parallel (each decompressed and decoded on its own), the first error
        // in column order.
        let columns: Vec<Result<Vec<f64>>> = picked
            .par_iter()
            .map(|&index| {
                let rg = self
                    .reader
                    .get_row_group(group)
                    .map_err(|e| failed(&self.path, None, &e))?;
                let at = |e: &dyn std::fmt::Display| {
                    failed(&self.path, Some((index, &self.names[index])), e)
                };
                let descr = rg.metadata().schema_descr().column(index);
                if descr.max_rep_level() > 0 {
                    return Err(at(&"a repeated (list) column, not one number a row"));
                }
                let to_seconds = match descr.logical_type_ref() {
                    Some(LogicalType::Timestamp(t) | LogicalType::Time(t)) => match t.unit {
                        TimeUnit::MILLIS => 1e-3,
                        TimeUnit::MICROS => 1e-6,
                        TimeUnit::NANOS => 1e-9,
                    },
                    _ => 1.0,
                };
                let reader = rg.get_column_reader(index).map_err(|e| at(&e))?;
                // The footer's count, trusted only so far (a corrupt one may say 10¹²).
                let mut out = Vec::with_capacity(rows.min(BATCH_ROWS * 16));
                let nullable = descr.max_def_level() > 0;
                let mut levels = Vec::new();
                macro_rules! read_all {
                    ($r:expr, $convert:expr) => {{
                        let mut r = $r;
                        let mut values = Vec::new();
                        loop {
                            values.clear();
                            levels.clear();
                            let (records, _, _) = r
                                .read_records(
                                    BATCH_ROWS,
                                    nullable.then_some(&mut levels),
                                    None,
                                    &mut values,
                                )
                                .map_err(|e| at(&e))?;
                            if records == 0 {
                                break;
                            }
                            if values.len() < records {
                                let k = levels.iter().position(|&l| l < descr.max_def_level());
                                let row = first_row + out.len() + k.unwrap_or(0) + 1;
                                return Err(at(&format!(
                                    "row {row} is null (empty): a recording has a number in \
                                     every cell"
                                )));
                            }
                            out.extend(values.iter().map($convert));
                        }
                    }};
                }
                match reader {
                    ColumnReader::DoubleColumnReader(r) => read_all!(r, |v: &f64| *v * to_seconds),
                    ColumnReader::FloatColumnReader(r) => {
                        read_all!(r, |v: &f32| f64::from(*v) * to_seconds)
                    }
                    ColumnReader::Int32ColumnReader(r) => {
                        read_all!(r, |v: &i32| f64::from(*v) * to_seconds)
                    }
                    ColumnReader::Int64ColumnReader(r) => {
                        read_all!(r, |v: &i64| *v as f64 * to_seconds)
                    }
                    _ => {
                        let kind = match descr.physical_type() {
                            PhysicalType::BYTE_ARRAY | PhysicalType::FIXED_LEN_BYTE_ARRAY => {
                                "text or bytes"
                            }
                            PhysicalType::BOOLEAN => "true/false",
                            _ => "not numbers",
                        };
                        return Err(at(&format!("the column holds {kind}, not numbers")));
                    }
                }
                if out.len() != rows {
                    return Err(at(&format!(
                        "the row group holds {} values of this column for {rows} rows",
                        out.len()
                    )));
                }
                Ok(out)
            })
            .collect();
        columns.into_iter().collect()
    }
}

/// An error reading a Parquet file, at a column when known.
fn failed(path: &Path, column: Option<(usize, &str)>, e: &dyn std::fmt::Display) -> Error {
    let mut at = Location::file(path);
    if let Some((index, name)) = column {
        at = at.at_named_column(index + 1, name.to_string());
    }
    let text = e.to_string();
    let hint = if text.contains("Disabled feature") || text.contains("not supported") {
        ": this build reads Parquet compressed with Snappy, gzip, LZ4 or Zstandard, or not at \
         all"
    } else if text.contains("magic") || text.contains("footer") || text.contains("EOF") {
        ": not a complete Parquet file (is it still being written, or another format?)"
    } else {
        ""
    };
    Error::parse(at, format!("cannot read it as Parquet: {text}{hint}"))
}
