//! Writing files so that a failed run leaves nothing half-written.

use crate::hint::Hint;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::{Error, Result};

static COUNTER: AtomicU64 = AtomicU64::new(0);

fn io_error(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Refuses an output path that is one of the inputs (gaitcal never overwrites its input; the
/// paths are compared as the file system resolves them) or an existing special file.
pub fn check_output_apart(output: &Path, inputs: &[&Path]) -> Result<()> {
    check_writable(output)?;
    let out = std::fs::canonicalize(output).ok();
    for input in inputs {
        let same = match (&out, std::fs::canonicalize(input).ok()) {
            (Some(a), Some(b)) => *a == b,
            _ => output == *input,
        };
        if same {
            return Err(Error::invalid(format!(
                "{}: the output would overwrite an input file; choose another path",
                output.display()
            )));
        }
    }
    Ok(())
}

/// An error unless `path` can take an output: a new path or a regular file (gaitcal never
/// replaces a device, a FIFO, a socket or a folder with its output) in an existing folder
/// where a file can be created. Called before any work, so that a wrong output path fails
/// before the report, and again at writing.
pub fn check_writable(path: &Path) -> Result<()> {
    if let Ok(m) = std::fs::metadata(path)
        && !m.is_file()
    {
        return Err(Error::invalid(format!(
            "{}: not a regular file (a device, FIFO, socket or folder): gaitcal writes its \
             outputs to new paths or regular files only ({})",
            path.display(),
            Hint::Json
        )));
    }
    // The temporary file write_atomic would make, made and removed at once: the folder's
    // existence and permission, as the write will find them.
    let tmp = temporary_beside(path)?;
    std::fs::File::create_new(&tmp).map_err(|e| io_error(path, e))?;
    let _ = std::fs::remove_file(&tmp);
    Ok(())
}

/// A new temporary path in `path`'s folder; an error when that folder does not exist.
fn temporary_beside(path: &Path) -> Result<PathBuf> {
    let file_name = path
        .file_name()
        .ok_or_else(|| Error::invalid(format!("{}: not a file path", path.display())))?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !dir.is_dir() {
        return Err(io_error(
            path,
            std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "the output folder does not exist",
            ),
        ));
    }
    Ok(dir.join(format!(
        ".{}.tmp-{}-{}",
        file_name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )))
}

/// Writes `contents` to `path` through a temporary file in the same folder, renamed into place
/// only once it is complete: readers see the old file or the new one, never a part. A path
/// that exists and is not a regular file is refused.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<()> {
    write_atomic_with(path, |w| w.write_all(contents))
}

/// [`write_atomic`] of what `write` writes (buffered), for contents too large to hold in memory
/// at once.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<()> {
    check_writable(path)?;
    let tmp = temporary_beside(path)?;
    let result = (|| {
        let mut f = std::io::BufWriter::new(std::fs::File::create_new(&tmp)?);
        write(&mut f)?;
        f.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(io_error(path, e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_files_and_leaves_no_temporaries() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_missing_folder_is_an_io_error_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("nope").join("a.txt");
        let e = write_atomic(&p, b"x").unwrap_err();
        assert!(matches!(e, Error::Io { .. }));
        assert!(e.to_string().contains("a.txt"));
    }

    #[test]
    fn a_path_that_cannot_be_written_is_refused_before_any_work_and_left_alone() {
        let dir = tempfile::tempdir().unwrap();
        assert!(check_writable(&dir.path().join("new.svg")).is_ok());
        let e = check_writable(&dir.path().join("nope").join("a.svg")).unwrap_err();
        assert!(
            e.to_string().contains("the output folder does not exist"),
            "{e}"
        );
        // The probe leaves nothing behind, and an existing file is not touched.
        let p = dir.path().join("old.svg");
        std::fs::write(&p, b"old").unwrap();
        assert!(check_writable(&p).is_ok());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn special_files_are_never_replaced() {
        let e = write_atomic(Path::new("/dev/null"), b"x").unwrap_err();
        assert!(e.to_string().contains("not a regular file"), "{e}");
        assert!(!std::fs::metadata("/dev/null").unwrap().is_file());
        assert!(write_atomic(&std::env::temp_dir(), b"x").is_err());
    }
}
