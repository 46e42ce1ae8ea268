//! NumPy's `.npy` arrays (format versions 1–3, as `numpy.lib.format` writes them) as tables:
//! a structured array's fields are its columns by name (`np.save` of a record array), a 2-D
//! array's columns are `0`, `1`, ... (and `#0`, `#1`, ... by position), in C or Fortran order.
//! Numbers are little- or big-endian floats (2, 4, 8 bytes) or integers (1–8 bytes), read
//! exactly as doubles (64-bit integers to the nearest). An `.npz` (a zip of `.npy` members,
//! as `np.savez` and `np.savez_compressed` write) is read whole; each 1-D member is a column
//! named by its key (`np.savez("rec.npz", gyro_x=..., ...)`).

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use crate::error::{Error, Location, Result};

/// The rows read at a time from a `.npy` file.
const BLOCK_ROWS: usize = 1 << 16;

/// The most columns a 2-D array may have: a recording has tens (a larger count is a corrupt
/// header, refused before a name is made for each).
const MAX_COLUMNS: usize = 1 << 16;

/// One number type.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Dtype {
    kind: u8,
    size: usize,
    big_endian: bool,
}

impl Dtype {
    /// A type string such as `<f8`, `>i4`, `|u1`; None for what no recording holds.
    fn parse(s: &str) -> Option<Self> {
        let b = s.as_bytes();
        let (order, kind, size) = match b {
            [o @ (b'<' | b'>' | b'|' | b'='), k, rest @ ..] => (*o, *k, rest),
            [k, rest @ ..] => (b'=', *k, rest),
            [] => return None,
        };
        let size: usize = std::str::from_utf8(size).ok()?.parse().ok()?;
        let ok = match kind {
            b'f' => matches!(size, 2 | 4 | 8),
            b'i' | b'u' => matches!(size, 1 | 2 | 4 | 8),
            _ => false,
        };
        ok.then_some(Self {
            kind,
            size,
            big_endian: order == b'>',
        })
    }

    /// The value of the bytes `b` (exactly `size` of them).
    fn read(self, b: &[u8]) -> f64 {
        let mut raw = [0u8; 8];
        raw[..self.size].copy_from_slice(&b[..self.size]);
        if self.big_endian {
            raw[..self.size].reverse();
        }
        let bits = u64::from_le_bytes(raw);
        match (self.kind, self.size) {
            (b'f', 8) => f64::from_bits(bits),
            (b'f', 4) => f64::from(f32::from_bits(bits as u32)),
            (b'f', _) => half_to_f64(bits as u16),
            (b'i', n) => {
                let shift = 64 - 8 * n as u32;
                (((bits << shift) as i64) >> shift) as f64
            }
            _ => bits as f64,
        }
    }
}

/// An IEEE half-precision number's value (exact in a double).
fn half_to_f64(h: u16) -> f64 {
    let sign = if h >> 15 == 1 { -1.0 } else { 1.0 };
    let exp = i32::from((h >> 10) & 0x1f);
    let frac = f64::from(h & 0x3ff);
    sign * match exp {
        0 => frac * 2f64.powi(-24),
        31 if frac == 0.0 => f64::INFINITY,
        31 => f64::NAN,
        _ => (1.0 + frac / 1024.0) * 2f64.powi(exp - 15),
    }
}

/// Where a column's numbers are.
#[derive(Clone, Debug)]
struct Field {
    dtype: Dtype,
    /// Byte offset in a row (C order), or of the column's first value (Fortran order).
    offset: usize,
}

/// A `.npy` or `.npz` file as a table.
pub(crate) struct NpyTable {
    path: PathBuf,
    names: Vec<String>,
    fields: Vec<Field>,
    rows: usize,
    /// Bytes a row (C order); 0 for Fortran order.
    row_bytes: usize,
    /// Where the data start in the file.
    data_at: u64,
    /// An `.npz`'s columns, read whole.
    whole: Option<Vec<Vec<f64>>>,
}

fn bad(path: &Path, what: impl Into<String>) -> Error {
    Error::parse(Location::file(path), what.into())
}

/// A parsed header: its fields (names, types, offsets), rows, row bytes (0: Fortran order).
type Header = (Vec<String>, Vec<Field>, usize, usize);

/// Reads the magic, version and header dict of an array at the reader's position; the header
/// and the data's offset from the array's start.
fn read_header(r: &mut impl Read, path: &Path) -> Result<(Header, u64)> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut pre = [0u8; 8];
    r.read_exact(&mut pre).map_err(io)?;
    if &pre[..6] != b"\x93NUMPY" {
        return Err(bad(path, "not a NumPy .npy array (no \\x93NUMPY magic)"));
    }
    let (len, at) = match pre[6] {
        1 => {
            let mut l = [0u8; 2];
            r.read_exact(&mut l).map_err(io)?;
            (usize::from(u16::from_le_bytes(l)), 10)
        }
        2 | 3 => {
            let mut l = [0u8; 4];
            r.read_exact(&mut l).map_err(io)?;
            (u32::from_le_bytes(l) as usize, 12)
        }
        v => {
            return Err(bad(
                path,
                format!("NumPy format version {v} is not one gaitcal reads (1–3)"),
            ));
        }
    };
    if len > 1 << 20 {
        return Err(bad(
            path,
            format!("a .npy header of {len} bytes: a corrupt file"),
        ));
    }
    let mut text = vec![0u8; len];
    r.read_exact(&mut text).map_err(io)?;
    let text = String::from_utf8(text).map_err(|_| bad(path, "the .npy header is not text"))?;
    Ok((parse_header(&text, path)?, (at + len) as u64))
}

/// The header dict: `{'descr': ..., 'fortran_order': ..., 'shape': (...), }`.
fn parse_header(text: &str, path: &Path) -> Result<Header> {
    let value_of = |key: &str| -> Result<&str> {
        let k = format!("'{key}':");
        let at = text
            .find(&k)
            .ok_or_else(|| bad(path, format!("the .npy header has no '{key}'")))?;
        Ok(text[at + k.len()..].trim_start())
    };
    let fortran = value_of("fortran_order")?.starts_with("True");
    let shape_text = value_of("shape")?
        .strip_prefix('(')
        .and_then(|t| t.split_once(')'))
        .map(|(inside, _)| inside)
        .ok_or_else(|| bad(path, "the .npy shape is not a tuple"))?;
    let shape: Vec<usize> = shape_text
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| {
            s.parse::<usize>()
                .map_err(|_| bad(path, format!("the .npy shape holds '{s}'")))
        })
        .collect::<Result<_>>()?;
    let descr = value_of("descr")?;
    let unsupported = |what: &str| {
        bad(
            path,
            format!(
                "the array holds {what}: gaitcal reads numbers (float or integer), as a 2-D array \
                 (columns 0, 1, ...) or a structured array with one number a field"
            ),
        )
    };
    if let Some(quoted) = descr.strip_prefix('\'') {
        // A plain array: (rows,) is one column, (rows, columns) a table.
        let s = &quoted[..quoted.find('\'').unwrap_or(0)];
        let dtype = Dtype::parse(s).ok_or_else(|| unsupported(&format!("the type '{s}'")))?;
        let (rows, cols) = match shape.as_slice() {
            [n] => (*n, 1),
            [n, k] => (*n, *k),
            _ => return Err(unsupported(&format!("{} dimensions", shape.len()))),
        };
        if cols > MAX_COLUMNS {
            return Err(bad(
                path,
                format!(
                    "the array has {cols} columns, over {MAX_COLUMNS}: not a recording (or a corrupt header)"
                ),
            ));
        }
        if rows
            .checked_mul(cols)
            .and_then(|v| v.checked_mul(dtype.size))
            .is_none()
        {
            return Err(bad(
                path,
                "the .npy shape is beyond any file's size: a corrupt header",
            ));
        }
        let names = (0..cols).map(|j| j.to_string()).collect();
        let fields = (0..cols)
            .map(|j| Field {
                dtype,
                offset: if fortran {
                    j * rows * dtype.size
                } else {
                    j * dtype.size
                },
            })
            .collect();
        return Ok((
            names,
            fields,
            rows,
            if fortran && cols > 1 {
                0
            } else {
                cols * dtype.size
            },
        ));
    }
    // A structured array: [('name', '<f8'), ...], one dimension.
    let list = descr
        .strip_prefix('[')
        .and_then(|t| t.split_once(']'))
        .map(|(inside, _)| inside)
        .ok_or_else(|| unsupported("a type gaitcal cannot parse"))?;
    let [rows] = shape.as_slice() else {
        return Err(unsupported(&format!(
            "a structured array of {} dimensions",
            shape.len()
        )));
    };
    let (mut names, mut fields, mut offset) = (Vec::new(), Vec::new(), 0);
    for item in list
        .split(')')
        .map(|s| s.trim_start_matches([',', ' ', '(']))
    {
        if item.trim().is_empty() {
            continue;
        }
        let parts: Vec<&str> = item
            .split(',')
            .map(|p| p.trim().trim_matches('\''))
            .collect();
        let (name, ty) = match parts.as_slice() {
            [name, ty] => (*name, *ty),
            _ => return Err(unsupported(&format!("the field ({item})"))),
        };
        let dtype = Dtype::parse(ty)
            .ok_or_else(|| unsupported(&format!("the field '{name}' of type '{ty}'")))?;
        names.push(name.to_string());
        fields.push(Field { dtype, offset });
        offset += dtype.size;
    }
    Ok((names, fields, *rows, offset))
}

impl NpyTable {
    /// Opens a `.npy` (its header) or an `.npz` (every member, read whole).
    pub(crate) fn open(path: &Path) -> Result<Self> {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut file = File::open(path).map_err(io)?;
        let mut magic = [0u8; 2];
        file.read_exact(&mut magic).map_err(io)?;
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        if &magic == b"PK" {
            return Self::open_npz(path, file);
        }
        let ((names, fields, rows, row_bytes), data_at) = read_header(&mut file, path)?;
        let table = Self {
            path: path.to_path_buf(),
            names,
            fields,
            rows,
            row_bytes,
            data_at,
            whole: None,
        };
        let need = data_at.saturating_add(table.data_bytes() as u64);
        let have = file.metadata().map_err(io)?.len();
        if have < need {
            return Err(bad(
                path,
                format!("the array needs {need} bytes but the file has {have}: it is cut off"),
            ));
        }
        Ok(table)
    }

    /// The bytes the header says the data take (saturating: a corrupt shape is then more
    /// than any file holds).
    fn data_bytes(&self) -> usize {
        let per_row: usize = self.fields.iter().map(|f| f.dtype.size).sum();
        let row = if self.row_bytes == 0 {
            per_row
        } else {
            self.row_bytes
        };
        row.saturating_mul(self.rows)
    }

    fn open_npz(path: &Path, file: File) -> Result<Self> {
        let zip_error = |e: zip::result::ZipError| {
            bad(
                path,
                format!("cannot read it as .npz (a zip of .npy arrays): {e}"),
            )
        };
        let mut archive = zip::ZipArchive::new(file).map_err(zip_error)?;
        let (mut names, mut columns) = (Vec::new(), Vec::new());
        for i in 0..archive.len() {
            let mut member = archive.by_index(i).map_err(zip_error)?;
            let key = member.name().trim_end_matches(".npy").to_string();
            let mut bytes = Vec::new();
            (&mut member)
                .take(crate::io::MAX_INPUT_BYTES + 1)
                .read_to_end(&mut bytes)
                .map_err(|source| Error::Io {
                    path: path.to_path_buf(),
                    source,
                })?;
            let mut cursor = std::io::Cursor::new(&bytes);
            let member_path = path.join(&key);
            let ((fields_names, fields, rows, row_bytes), data_at) =
                read_header(&mut cursor, &member_path)?;
            let table = Self {
                path: member_path.clone(),
                names: fields_names,
                fields,
                rows,
                row_bytes,
                data_at: 0,
                whole: None,
            };
            let data = bytes.get(data_at as usize..).unwrap_or(&[]);
            if data.len() < table.data_bytes() {
                return Err(bad(&member_path, "the member is cut off"));
            }
            let all: Vec<usize> = (0..table.fields.len()).collect();
            for (name, column) in table.names.iter().zip(table.decode(data, 0, rows, &all)) {
                names.push(if table.fields.len() == 1 {
                    key.clone()
                } else {
                    format!("{key}/{name}")
                });
                columns.push(column);
            }
        }
        let rows = columns.first().map_or(0, Vec::len);
        if let Some(k) = columns.iter().position(|c| c.len() != rows) {
            return Err(bad(
                path,
                format!(
                    "the member '{}' has {} rows, the first {rows}: a recording's columns have one length",
                    names[k],
                    columns[k].len()
                ),
            ));
        }
        Ok(Self {
            path: path.to_path_buf(),
            names,
            fields: Vec::new(),
            rows,
            row_bytes: 0,
            data_at: 0,
            whole: Some(columns),
        })
    }

    /// The columns' names.
    pub(crate) fn names(&self) -> &[String] {
        &self.names
    }
    /// The number of rows.
    pub(crate) fn rows(&self) -> usize {
        self.rows
    }
    /// The number of blocks of rows read at a time.
    pub(crate) fn blocks(&self) -> usize {
        self.rows.div_ceil(BLOCK_ROWS)
    }

    /// Rows `from..to` of the columns `picked` from `data`: the rows' bytes in C order, or the
    /// whole array in Fortran order.
    fn decode(&self, data: &[u8], from: usize, to: usize, picked: &[usize]) -> Vec<Vec<f64>> {
        picked
            .iter()
            .map(|&j| {
                let f = &self.fields[j];
                let size = f.dtype.size;
                if self.row_bytes == 0 {
                    let start = f.offset + from * size;
                    data[start..start + (to - from) * size]
                        .chunks_exact(size)
                        .map(|b| f.dtype.read(b))
                        .collect()
                } else {
                    (0..to - from)
                        .map(|r| f.dtype.read(&data[r * self.row_bytes + f.offset..]))
                        .collect()
                }
            })
            .collect()
    }

    /// Block `block`'s values of the columns `picked`.
    pub(crate) fn read_block(&self, block: usize, picked: &[usize]) -> Result<Vec<Vec<f64>>> {
        let (from, to) = (
            block * BLOCK_ROWS,
            ((block + 1) * BLOCK_ROWS).min(self.rows),
        );
        if let Some(whole) = &self.whole {
            return Ok(picked
                .iter()
                .map(|&j| whole[j][from..to].to_vec())
                .collect());
        }
        let io = |source| Error::Io {
            path: self.path.clone(),
            source,
        };
        let mut file = File::open(&self.path).map_err(io)?;
        if self.row_bytes == 0 {
            // Fortran order: each column's rows lie apart.
            let mut out = Vec::with_capacity(picked.len());
            for &j in picked {
                let f = &self.fields[j];
                let mut bytes = vec![0u8; (to - from) * f.dtype.size];
                file.seek(SeekFrom::Start(
                    self.data_at + (f.offset + from * f.dtype.size) as u64,
                ))
                .map_err(io)?;
                file.read_exact(&mut bytes).map_err(io)?;
                out.push(
                    bytes
                        .chunks_exact(f.dtype.size)
                        .map(|b| f.dtype.read(b))
                        .collect(),
                );
            }
            return Ok(out);
        }
        let mut bytes = vec![0u8; (to - from) * self.row_bytes];
        file.seek(SeekFrom::Start(
            self.data_at + (from * self.row_bytes) as u64,
        ))
        .map_err(io)?;
        file.read_exact(&mut bytes).map_err(io)?;
        Ok(self.decode(&bytes, 0, to - from, picked))
    }
}
