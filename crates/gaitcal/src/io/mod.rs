//! Files in and out. Every input goes through [`read_input`], whatever it is (a recording, a
//! trial, a targets, sections or sensor file): it is read whole, and never past
//! [`MAX_INPUT_BYTES`], so that a wrong path (`/dev/zero`, a disk image) fails fast instead of
//! filling memory. Every output goes through [`write_atomic`].

pub mod csv;
mod line_ends;
pub(crate) mod npy;
pub(crate) mod parquet;
mod plain_rows;
pub mod time;

mod atomic;

use crate::hint::Hint;
use std::io::Read;
use std::path::Path;

pub use atomic::{check_output_apart, write_atomic, write_atomic_with};

use crate::error::{Error, Result};

/// The largest input file read (bytes): a file is read whole, and its samples take about as
/// much memory again, so this bounds a run's memory near 1.5 GiB. An hour of a six-axis IMU at
/// 200 Hz is some 200 MB of CSV.
pub const MAX_INPUT_BYTES: u64 = 512 << 20;

/// How much of an input is read before it is taken as text (bytes).
const BINARY_PROBE_BYTES: u64 = 64 << 10;

/// A whole input file, refused when it is over [`MAX_INPUT_BYTES`] or holds a NUL byte in its
/// first 64 KiB: a regular file before it is
/// read (from its size), anything else (a pipe, a device) once that much has been read.
pub fn read_input(path: &Path) -> Result<Vec<u8>> {
    read_input_at_most(path, MAX_INPUT_BYTES)
}

/// The smallest regular file [`read_input_mapped`] maps rather than reads (bytes).
const MIN_MAPPED_BYTES: u64 = 1 << 20;

/// An input's bytes: read into memory, or mapped from its file.
pub enum Input {
    /// Read whole (a small file, a pipe, a device).
    Read(Vec<u8>),
    /// Mapped, read-only and private, from a regular file.
    Mapped(memmap2::Mmap),
}

impl std::ops::Deref for Input {
    type Target = [u8];

    fn deref(&self) -> &[u8] {
        match self {
            Self::Read(bytes) => bytes,
            Self::Mapped(map) => map,
        }
    }
}

/// Whether [`read_input_mapped`] maps large inputs (see [`map_large_inputs`]).
static MAP_LARGE_INPUTS: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(true);

/// Whether a CSV recording over 1 MiB is mapped from here on (the default) or read. A mapped
/// file that another program truncates while it is read raises SIGBUS. A library loaded into
/// a process it does not own, whose SIGBUS it cannot handle (the Python module, in an
/// interpreter), reads such files: one truncated while it is read is then an error (a cut-off
/// file), not the end of the process.
pub fn map_large_inputs(map: bool) {
    MAP_LARGE_INPUTS.store(map, std::sync::atomic::Ordering::Relaxed);
}

/// [`read_input`] of a large input (a six-axis recording), whose regular file of over 1 MiB
/// is mapped instead of read: its bytes are then the page cache's own, not a copy into fresh
/// memory, whose pages (some 33,000 for 1 M samples of CSV) each cost a fault to zero and map.
/// The same files are refused, with the same messages, as by [`read_input`].
///
/// A file truncated by another program while it is mapped raises SIGBUS when the lost bytes
/// are read, as it does for any program that maps its inputs (ripgrep, polars), which ends
/// the process unless it handles the signal (the CLI does: a message and exit code 2). A
/// process that cannot handle it turns the mapping off ([`map_large_inputs`]).
pub fn read_input_mapped(path: &Path) -> Result<Input> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if !MAP_LARGE_INPUTS.load(std::sync::atomic::Ordering::Relaxed)
        || !meta.is_file()
        || meta.len() < MIN_MAPPED_BYTES
        || meta.len() > MAX_INPUT_BYTES
    {
        return read_input(path).map(Input::Read);
    }
    let map = mapped(&file).map_err(io)?;
    if map[..BINARY_PROBE_BYTES as usize].contains(&0) {
        return Err(io(not_text()));
    }
    #[cfg(debug_assertions)]
    truncate_for_test("GAITCAL_TEST_TRUNCATE_AFTER_MAP", path);
    Ok(Input::Mapped(map))
}

/// A hook for tests of a file that changes while gaitcal reads it, in debug builds only (the
/// CLI's robustness cases run the debug binary): with `var=BYTES` in the environment, the file
/// at `path` is truncated to BYTES. `GAITCAL_TEST_TRUNCATE_AFTER_MAP` cuts a mapped CSV short
/// once it is mapped; `GAITCAL_TEST_TRUNCATE_AFTER_PASS_ONE` a recording read in chunks
/// between its two passes.
#[cfg(debug_assertions)]
pub(crate) fn truncate_for_test(var: &str, path: &Path) {
    let Some(bytes) = std::env::var(var).ok().and_then(|b| b.parse::<u64>().ok()) else {
        return;
    };
    if let Ok(file) = std::fs::OpenOptions::new().write(true).open(path) {
        let _ = file.set_len(bytes);
    }
}

/// `file` mapped read-only.
#[allow(unsafe_code)]
fn mapped(file: &std::fs::File) -> std::io::Result<memmap2::Mmap> {
    // SAFETY: the map is private and read-only, so gaitcal never writes through it; its bytes
    // are only read as bytes. Another program that rewrites the file meanwhile changes what
    // is read (as it would for `read`), and one that truncates it raises SIGBUS
    // (`read_input_mapped` says what follows).
    let map = unsafe { memmap2::MmapOptions::new().map(file)? };
    // The pages are read once, in order: read ahead (a hint, which may be refused).
    #[cfg(unix)]
    let _ = map.advise(memmap2::Advice::Sequential);
    Ok(map)
}

/// The error for an input with a NUL byte in its first 64 KiB.
fn not_text() -> std::io::Error {
    std::io::Error::other(
        "binary data (NUL bytes), not CSV or JSON text: is this the file you meant?",
    )
}

/// The largest side input read (bytes): a targets, study, sections or calibration file. A
/// targets row is some 40 bytes, so this is some 400,000 targets; a pipe or a wrong path is
/// refused once this much has been read, not at [`MAX_INPUT_BYTES`].
pub const MAX_SIDE_INPUT_BYTES: u64 = 16 << 20;

/// [`read_input`] of a file that may hold at most `max_bytes`.
pub fn read_input_at_most(path: &Path, max_bytes: u64) -> Result<Vec<u8>> {
    let io = |source| Error::Io {
        path: path.to_path_buf(),
        source,
    };
    let too_large = |size| too_large(path, size, max_bytes);
    let file = std::fs::File::open(path).map_err(io)?;
    let meta = file.metadata().map_err(io)?;
    if meta.is_dir() {
        return Err(io(std::io::Error::other(
            "a folder, not a file: give the files in it (for example DIR/*.csv)",
        )));
    }
    if meta.is_file() && meta.len() > max_bytes {
        return Err(too_large(Some(meta.len())));
    }
    // Text has no NUL byte: a device, a disk image or a binary file is refused from its first
    // 64 KiB instead of being read to the limit.
    // A regular file's bytes go into one allocation of its size (no doubling and copying
    // while it is read); a pipe's grow as they come.
    let mut bytes = Vec::with_capacity(if meta.is_file() {
        meta.len() as usize + 1
    } else {
        0
    });
    let mut reader = file.take(max_bytes + 1);
    (&mut reader)
        .take(BINARY_PROBE_BYTES)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.contains(&0) {
        return Err(io(not_text()));
    }
    reader.read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_large(None));
    }
    Ok(bytes)
}

/// The error for a file over `max_bytes` (its size, when known).
fn too_large(path: &Path, size: Option<u64>, max_bytes: u64) -> Error {
    let size = size.map_or(format!("over {} MiB", max_bytes >> 20), |s| {
        format!("{:.1} MiB", s as f64 / f64::from(1u32 << 20))
    });
    let advice = if max_bytes < MAX_INPUT_BYTES {
        "is this the file you meant?".to_string()
    } else {
        format!(
            "split it (a long six-axis recording is read in chunks: {})",
            Hint::Stream
        )
    };
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(format!(
            "the file is {size}, over the {} MiB gaitcal reads whole for it: {advice}",
            max_bytes >> 20
        )),
    }
}

/// An error when the file at `path` is over `max_bytes` (a columnar recording read whole).
pub(crate) fn check_size(path: &Path, max_bytes: u64) -> Result<()> {
    let meta = std::fs::metadata(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if meta.is_file() && meta.len() > max_bytes {
        return Err(too_large(path, Some(meta.len()), max_bytes));
    }
    Ok(())
}

/// A whole side input (a sensor, calibration or study file) as text: at most
/// [`MAX_SIDE_INPUT_BYTES`], then UTF-8 with an optional byte-order mark.
pub fn read_text(path: &Path) -> Result<String> {
    text_of(&read_input_at_most(path, MAX_SIDE_INPUT_BYTES)?, path)
}

/// Bytes read from `path` as text: UTF-8 with an optional byte-order mark.
pub fn text_of(bytes: &[u8], path: &Path) -> Result<String> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    String::from_utf8(bytes.to_vec()).map_err(|e| {
        Error::parse(
            crate::error::Location::file(path),
            format!(
                "the file is not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file over 1 MiB is mapped (unless mapping is turned off), with the bytes `read_input`
    /// reads, and is refused for a NUL byte in its first 64 KiB as `read_input` refuses it; a
    /// small one is read.
    #[test]
    fn a_large_input_is_mapped_with_the_bytes_and_the_refusals_of_a_read() {
        let dir = tempfile::tempdir().unwrap();
        let text: Vec<u8> = (0..(3usize << 19))
            .map(|k| b"0123456789,\n"[k % 12])
            .collect();
        let large = dir.path().join("large.csv");
        std::fs::write(&large, &text).unwrap();
        let mapped = read_input_mapped(&large).unwrap();
        assert!(matches!(mapped, Input::Mapped(_)));
        assert_eq!(&*mapped, &read_input(&large).unwrap()[..]);
        // Turned off (the Python module), the same file is read.
        map_large_inputs(false);
        let read = read_input_mapped(&large);
        map_large_inputs(true);
        assert!(matches!(read, Ok(Input::Read(b)) if b == text));
        let small = dir.path().join("small.csv");
        std::fs::write(&small, b"a,b\n1,2\n").unwrap();
        assert!(matches!(read_input_mapped(&small), Ok(Input::Read(b)) if b == b"a,b\n1,2\n"));
        let mut binary = text.clone();
        binary[60_000] = 0;
        std::fs::write(&large, &binary).unwrap();
        let refused = |r: Result<Input>| r.err().map(|e| e.to_string());
        let read_refused = read_input(&large).err().map(|e| e.to_string());
        assert!(
            read_refused
                .as_deref()
                .unwrap()
                .contains("binary data (NUL bytes)")
        );
        assert_eq!(refused(read_input_mapped(&large)), read_refused);
        assert_eq!(
            refused(read_input_mapped(dir.path())),
            read_input(dir.path()).err().map(|e| e.to_string())
        );
    }
}
