//! A six-axis recording read chunk by chunk, for recordings longer than memory: each chunk is
//! parsed by the same reader as a whole file ([`super::parse_recording`]), so that every check
//! (units, plausible cells, a time column that agrees with the rate) holds chunk by chunk, with
//! errors naming the file's own line.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

use super::{ColumnMap, Recording, check_rate_agrees, parse_columns};
use crate::error::{Error, Location, Result};
use crate::io::csv::{MAX_LINE_BYTES, cut_off_warning, line_too_long};

/// A recording read `rows` samples at a time.
pub struct RecordingChunks {
    path: PathBuf,
    map: ColumnMap,
    /// The rate given, or found in the first chunk's time column.
    rate_hz: Option<f64>,
    /// True when the rate was given (not found).
    rate_given: bool,
    /// The time of the first sample (s): 0 with a rate given.
    start_s: f64,
    /// The first chunk's time stamps' jitter, when worth saying.
    jitter_warning: Option<String>,
    /// A last line cut off while it was written (left out), once read.
    cut_off_warning: Option<String>,
    /// Whether the time column reads (known after the first chunk): each chunk is then parsed
    /// once, by its time column checked against the rate, or by the rate alone.
    time_column: Option<bool>,
    reader: BufReader<std::fs::File>,
    /// The header (and any comment lines before it), prefixed to every chunk.
    header: Vec<u8>,
    header_lines: u64,
    /// The previous chunk's last data line: prefixed to the next chunk, so that a chunk of one
    /// new row still parses (a recording has two), and dropped from it.
    last_row: Option<(Vec<u8>, u64)>,
    /// The file's line number of the last line read.
    line: u64,
    line_buf: Vec<u8>,
    eof: bool,
}

impl RecordingChunks {
    /// Opens a recording at a sampling rate given, or else the one its first chunk's time
    /// column gives (every later chunk's time column must agree with it within 1 %).
    pub fn open(path: &Path, map: &ColumnMap, rate_hz: Option<f64>) -> Result<Self> {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let file = std::fs::File::open(path).map_err(io)?;
        // Read twice (the stances, then the strides): a pipe or a device cannot be.
        if !file.metadata().map_err(io)?.is_file() {
            return Err(io(std::io::Error::other(
                "not a regular file (a pipe, device or folder): a recording read in chunks is \
                 read twice; save it to a file first",
            )));
        }
        let mut chunks = Self {
            path: path.to_path_buf(),
            map: map.clone(),
            rate_hz,
            rate_given: rate_hz.is_some(),
            start_s: 0.0,
            jitter_warning: None,
            cut_off_warning: None,
            time_column: None,
            reader: BufReader::with_capacity(1 << 20, file),
            header: Vec::new(),
            header_lines: 0,
            last_row: None,
            line: 0,
            line_buf: Vec::new(),
            eof: false,
        };
        let mut rows = 0;
        while rows < map.header_rows.max(1) {
            if !chunks.read_line()? {
                break;
            }
            let text = chunks
                .line_buf
                .strip_prefix(b"\xEF\xBB\xBF")
                .unwrap_or(&chunks.line_buf);
            if !is_skipped(text) {
                rows += 1;
            }
            chunks.header.extend_from_slice(&chunks.line_buf);
        }
        chunks.header_lines = chunks.line;
        Ok(chunks)
    }

    /// The sampling rate (Hz): given, or the first chunk's once read.
    pub fn rate_hz(&self) -> Option<f64> {
        self.rate_hz
    }
    /// The time of the first sample (s), once the first chunk is read.
    pub fn start_s(&self) -> f64 {
        self.start_s
    }
    /// The first chunk's time stamps' jitter, when worth saying.
    pub fn jitter_warning(&self) -> Option<&str> {
        self.jitter_warning.as_deref()
    }
    /// A last line cut off while it was written, which is left out (as a whole file read).
    pub fn cut_off_warning(&self) -> Option<&str> {
        self.cut_off_warning.as_deref()
    }

    /// Reads one line into `line_buf`, ended by `\n`, `\r\n` or a lone `\r` (made a `\n`, as a
    /// whole file read does: [`crate::io::csv::with_line_ends_checked`]); false at the end of
    /// the file.
    fn read_line(&mut self) -> Result<bool> {
        let io = |source| Error::Io {
            path: self.path.clone(),
            source,
        };
        self.line_buf.clear();
        loop {
            let buf = self.reader.fill_buf().map_err(io)?;
            if buf.is_empty() {
                break;
            }
            if self.line_buf.last() == Some(&b'\r') {
                // A `\r` ended the last buffer's bytes: a `\n` may follow it.
                if buf[0] == b'\n' {
                    self.line_buf.push(b'\n');
                    self.reader.consume(1);
                }
                break;
            }
            let Some(k) = memchr::memchr2(b'\n', b'\r', buf) else {
                let n = buf.len();
                self.line_buf.extend_from_slice(buf);
                self.reader.consume(n);
                if self.line_buf.len() > MAX_LINE_BYTES {
                    break;
                }
                continue;
            };
            let (end, next) = (buf[k], buf.get(k + 1).copied());
            self.line_buf.extend_from_slice(&buf[..=k]);
            self.reader.consume(k + 1);
            if end == b'\n' {
                break;
            }
            match next {
                Some(b'\n') => {
                    self.line_buf.push(b'\n');
                    self.reader.consume(1);
                    break;
                }
                Some(_) => break,
                None => {} // the `\r` ended the buffer: look at the next byte
            }
        }
        if self.line_buf.is_empty() {
            self.eof = true;
            return Ok(false);
        }
        self.line += 1;
        let ends = match self.line_buf.as_slice() {
            [.., b'\r', b'\n'] => 2,
            [.., b'\n' | b'\r'] => 1,
            _ => 0,
        };
        if self.line_buf.len() - ends > MAX_LINE_BYTES {
            return Err(line_too_long(&self.path, self.line));
        }
        let at = Location::file(&self.path).at_line(self.line);
        if self.line_buf.contains(&0) {
            return Err(Error::parse(
                at,
                "binary data (NUL bytes), not CSV text: is this the file you meant?",
            ));
        }
        if let Some(end @ b'\r') = self.line_buf.last_mut() {
            *end = b'\n'; // a lone `\r`
        }
        if !self.line_buf.ends_with(b"\n") {
            // The last line: after the header, one with fewer fields is a row cut off.
            let header = self.header.trim_ascii_end().rsplit(|&b| b == b'\n').next();
            if let Some(w) = header
                .filter(|_| self.header_lines > 0)
                .and_then(|h| cut_off_warning(&self.path, self.line, &self.line_buf, h))
            {
                self.cut_off_warning = Some(w);
                self.eof = true;
                return Ok(false);
            }
            self.line_buf.push(b'\n');
        }
        Ok(true)
    }

    /// Parses a chunk's text as [`super::parse_recording`] would, once: the first chunk sets
    /// the rate (when not given), its start time and whether the time column reads.
    fn parse(&mut self, text: &[u8]) -> Result<Recording> {
        let (path, map) = (&self.path, &self.map);
        let Some(rate) = self.rate_hz else {
            let r = parse_columns(text, path, map, None)?;
            self.rate_hz = Some(r.rate_hz());
            self.start_s = r.start_s();
            self.jitter_warning = r.time_base().and_then(|t| t.jitter_warning());
            self.time_column = Some(true);
            return Ok(r);
        };
        if self.time_column == Some(false) {
            return parse_columns(text, path, map, Some(rate));
        }
        match parse_columns(text, path, map, None) {
            Ok(r) if self.rate_given => {
                self.time_column = Some(true);
                check_rate_agrees(path, r.rate_hz(), rate)?;
                Ok(r)
            }
            Ok(r) => {
                // The rate came from the first chunk: a chunk at another rate is a time column
                // whose rate changes, named at the chunk's first line.
                if (r.rate_hz() / rate - 1.0).abs() > 0.01 {
                    return Err(Error::parse(
                        Location::file(path).at_line(self.header_lines + 1),
                        format!(
                            "the time column reads {:.4} Hz in the chunk from this line but \
                             {rate:.4} Hz in the first: the sampling rate changes (dropped or \
                             doubled samples?); give --rate HZ to override the time column",
                            r.rate_hz()
                        ),
                    ));
                }
                Ok(r)
            }
            // With the rate found in the first chunk's time column, the column is the time
            // base: a chunk whose column cannot be read (it goes back, skips or drifts) is
            // refused, as in a whole file read without --rate.
            Err(e) if !self.rate_given => Err(e),
            // With a rate given, one that cannot be read is replaced by it, as asked.
            Err(_) => {
                self.time_column.get_or_insert(false);
                parse_columns(text, path, map, Some(rate))
            }
        }
    }

    /// The next chunk of at most `rows` new samples (at least one), or None at the end of the
    /// file. Its samples follow the previous chunk's; only their values are meant (the rate
    /// and start time are [`RecordingChunks::rate_hz`] and [`RecordingChunks::start_s`]).
    pub fn next_chunk(&mut self, rows: usize) -> Result<Option<Recording>> {
        if self.eof {
            return Ok(None);
        }
        let mut text = self.header.clone();
        let carried = self.last_row.take();
        // The file line of the chunk's first line after the header.
        let first_line = match &carried {
            Some((row, line)) => {
                text.extend_from_slice(row);
                *line
            }
            None => self.line + 1,
        };
        let mut new_rows = 0;
        // Where the last data row is in `text` (start, end) and its file line.
        let mut last = None;
        while new_rows < rows.max(1) && self.read_line()? {
            if !is_skipped(&self.line_buf) {
                new_rows += 1;
                last = Some((text.len(), text.len() + self.line_buf.len(), self.line));
            }
            text.extend_from_slice(&self.line_buf);
        }
        let Some((from, to, line)) = last else {
            return Ok(None);
        };
        self.last_row = Some((text[from..to].to_vec(), line));
        let shift = first_line - self.header_lines - 1;
        let recording = self.parse(&text).map_err(|e| e.with_lines_shifted(shift))?;
        Ok(Some(match carried {
            Some(_) => recording.without_first_sample(),
            None => recording,
        }))
    }
}

/// A line the CSV reader skips: blank or a `#` comment.
fn is_skipped(line: &[u8]) -> bool {
    let t = line.trim_ascii();
    t.is_empty() || t.starts_with(b"#")
}
