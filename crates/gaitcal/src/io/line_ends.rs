//! Lines, before any CSV input is split into fields: no line over [`MAX_LINE_BYTES`], and every
//! line ended by `\n` (the CSV reader counts lines by `\n` alone).

use std::borrow::Cow;
use std::path::Path;

use crate::error::{Error, Location, Result};

/// The longest line a CSV input may hold (bytes): a six-axis row is under 200, and a header
/// of a few hundred columns a few KiB. A line is bounded before it is split into fields, each
/// of which costs memory (a header of nothing but commas would otherwise take some 64 bytes a
/// comma).
pub(crate) const MAX_LINE_BYTES: usize = 1 << 16;

/// `bytes` with every line ending in `\n`, after checking that no line is over
/// [`MAX_LINE_BYTES`]. The CSV reader takes `\r\n` and a lone `\r` (old Mac software) as line
/// ends but counts lines by `\n` alone, and a record after a `\r\n` as starting on the line
/// before: every error would name line 1 in a CR file and the line before in a CRLF one. Such
/// a file is copied with its line ends made `\n` (a file without `\r` is taken as it is).
pub(crate) fn with_line_ends_checked<'a>(bytes: &'a [u8], path: &Path) -> Result<Cow<'a, [u8]>> {
    let (mut line, mut start, mut any_cr) = (1u64, 0usize, false);
    for end in memchr::memchr2_iter(b'\n', b'\r', bytes) {
        if end - start > MAX_LINE_BYTES {
            return Err(line_too_long(path, line));
        }
        if bytes[end] == b'\r' {
            any_cr = true;
            if bytes.get(end + 1) == Some(&b'\n') {
                continue; // the line ends at the \n that follows
            }
        }
        line += 1;
        start = end + 1;
    }
    if bytes.len() - start > MAX_LINE_BYTES {
        return Err(line_too_long(path, line));
    }
    if !any_cr {
        return Ok(Cow::Borrowed(bytes));
    }
    let mut copy = Vec::with_capacity(bytes.len());
    let mut from = 0;
    for k in memchr::memchr_iter(b'\r', bytes) {
        copy.extend_from_slice(&bytes[from..k]);
        if bytes.get(k + 1) != Some(&b'\n') {
            copy.push(b'\n');
        }
        from = k + 1;
    }
    copy.extend_from_slice(&bytes[from..]);
    Ok(Cow::Owned(copy))
}

/// The error for a line over [`MAX_LINE_BYTES`].
pub(crate) fn line_too_long(path: &Path, line: u64) -> Error {
    Error::parse(
        Location::file(path).at_line(line),
        format!(
            "a line over {} KiB: is this a CSV file? (a row of a recording or table is under \
             1 KiB)",
            MAX_LINE_BYTES >> 10
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// CRs and CRLFs become LFs (a LF file is taken as it is), and a line over the bound is
    /// refused at its line, counted with every kind of line end.
    #[test]
    fn lone_carriage_returns_end_lines_and_long_lines_are_refused() {
        let p = Path::new("r.csv");
        let ends = |text: &str| with_line_ends_checked(text.as_bytes(), p).map(Cow::into_owned);
        let lf = b"a\nb\n";
        assert!(matches!(
            with_line_ends_checked(lf, p),
            Ok(Cow::Borrowed(_))
        ));
        assert_eq!(ends("a\rb\r\nc\rd\r").unwrap(), b"a\nb\nc\nd\n");
        let long = "x".repeat(MAX_LINE_BYTES + 1);
        for (text, line) in [
            (format!("a\r{long}\n"), 2),
            (format!("a\r\nb\n{long}"), 3),
            (format!("a\rb\r\nc\r{long}\r"), 4),
        ] {
            let e = ends(&text).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("r.csv:{line}: a line over 64 KiB")),
                "{e}"
            );
        }
        assert!(ends(&"x".repeat(MAX_LINE_BYTES)).is_ok());
    }
}
