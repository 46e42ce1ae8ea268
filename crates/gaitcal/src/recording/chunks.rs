//! A six-axis recording read chunk by chunk, for recordings longer than memory: each chunk is
//! parsed by the same reader as a whole file ([`super::parse_recording`]), so that every check
//! (units, plausible cells, a time column that agrees with the rate) holds chunk by chunk, with
//! errors naming the file's own line.

use crate::hint::Hint;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use super::columnar::{Columnar, ColumnarCursor};
use super::{ColumnMap, Recording, check_rate_agrees, parse_columns};
use crate::error::{Error, Location, Result};
use crate::io::csv::{MAX_LINE_BYTES, cut_off_warning, line_too_long};

/// What a file was when it was opened: its length and modification time. A recording read in
/// chunks is read more than once (the stances, then the strides); a file whose stamp changes
/// between the passes, or while one reads it, is refused, since its samples are no longer
/// the ones the first pass counted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FileStamp {
    len: u64,
    modified: Option<SystemTime>,
}

impl FileStamp {
    fn of(file: &std::fs::File) -> std::io::Result<Self> {
        let meta = file.metadata()?;
        Ok(Self {
            len: meta.len(),
            modified: meta.modified().ok(),
        })
    }
}

/// The error for a file whose [`FileStamp`] changed.
pub(crate) fn changed_while_reading(path: &Path) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(
            "the file changed while it was read (its size or modification time is not what it \
             was when it was first opened): a recording read in chunks is read twice, so it \
             must not change meanwhile; wait until it is complete, or copy it first",
        ),
    }
}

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
    /// The file when it was opened, checked again at its end.
    stamp: FileStamp,
    /// The header (and any comment lines before it), prefixed to every chunk.
    header: Vec<u8>,
    header_lines: u64,
    /// The previous chunk's last data line: prefixed to the next chunk, so that a chunk of one
    /// new row still parses (a recording has two), and dropped from it.
    last_row: Option<(Vec<u8>, u64)>,
    /// The file's line number of the last line read.
    line: u64,
    line_buf: Vec<u8>,
    /// The chunk's text (the header, the carried row and the new rows), kept from chunk to
    /// chunk so that its pages are written once, not mapped afresh for every chunk.
    text: Vec<u8>,
    eof: bool,
    /// A Parquet or NumPy file's rows, read by block (not by line).
    columnar: Option<ColumnarCursor>,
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
            stamp: FileStamp::of(&file).map_err(io)?,
            reader: BufReader::with_capacity(1 << 20, file),
            header: Vec::new(),
            header_lines: 0,
            last_row: None,
            line: 0,
            line_buf: Vec::new(),
            text: Vec::new(),
            eof: false,
            columnar: match Columnar::of_file(path) {
                Some(kind) => Some(ColumnarCursor::open(path, kind, map, rate_hz)?),
                None => None,
            },
        };
        if chunks.columnar.is_some() {
            return Ok(chunks);
        }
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

    /// The header's lines as read.
    pub(crate) fn header(&self) -> &[u8] {
        &self.header
    }

    /// [`RecordingChunks::open`] for a further pass over a file: refused unless the file is
    /// what it was (`stamp`) when the first pass opened it.
    pub fn open_again(
        path: &Path,
        map: &ColumnMap,
        rate_hz: Option<f64>,
        stamp: FileStamp,
    ) -> Result<Self> {
        let chunks = Self::open(path, map, rate_hz)?;
        if chunks.stamp != stamp {
            return Err(changed_while_reading(path));
        }
        Ok(chunks)
    }

    /// The file as it was when opened.
    pub fn stamp(&self) -> FileStamp {
        self.stamp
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
                // The end of the file: it must be the file that was opened.
                if FileStamp::of(self.reader.get_ref()).map_err(io)? != self.stamp {
                    return Err(changed_while_reading(&self.path));
                }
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

    /// The whole lines at the start of the reader's buffer that [`Self::read_line`] would
    /// pass on unchanged, appended to `text` at once: each ended by `\n`, with no `\r` or NUL
    /// and no longer than a line may be, up to `rows` rows in all (`new_rows` counts them;
    /// `last` is where the last is in `text`, and its line). False when the buffer starts with
    /// a line that needs [`Self::read_line`]: one that runs past the buffer, the file's end,
    /// or a line end or byte it must look at.
    fn plain_lines(
        &mut self,
        text: &mut Vec<u8>,
        rows: usize,
        new_rows: &mut usize,
        last: &mut Option<(usize, usize, u64)>,
    ) -> Result<bool> {
        let buf = self.reader.fill_buf().map_err(|source| Error::Io {
            path: self.path.clone(),
            source,
        })?;
        // Only the bytes before the first `\r` or NUL are plain.
        let plain = &buf[..memchr::memchr2(b'\r', 0, buf).unwrap_or(buf.len())];
        let (mut start, base) = (0, text.len());
        for end in memchr::memchr_iter(b'\n', plain) {
            if *new_rows >= rows || end - start > MAX_LINE_BYTES {
                break;
            }
            let row = &plain[start..=end];
            self.line += 1;
            if !is_skipped(row) {
                *new_rows += 1;
                *last = Some((base + start, base + end + 1, self.line));
            }
            start = end + 1;
        }
        text.extend_from_slice(&plain[..start]);
        self.reader.consume(start);
        Ok(start > 0)
    }

    /// Reads a chunk with `parse` (by its time column with None, or at a rate) as
    /// [`super::read_recording`] would, once: the first chunk sets the rate (when not given),
    /// its start time and whether the time column reads. `first_line` is the chunk's first
    /// line, where a change of rate is named.
    fn parse_with(
        &mut self,
        first_line: u64,
        parse: &dyn Fn(Option<f64>) -> Result<Recording>,
    ) -> Result<Recording> {
        let path = &self.path;
        let Some(rate) = self.rate_hz else {
            let r = parse(None)?;
            self.rate_hz = Some(r.rate_hz());
            self.start_s = r.start_s();
            self.jitter_warning = r.time_base().and_then(|t| t.jitter_warning());
            self.time_column = Some(true);
            return Ok(r);
        };
        if self.time_column == Some(false) {
            return parse(Some(rate));
        }
        match parse(None) {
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
                        Location::file(path).at_line(first_line),
                        format!(
                            "the time column reads {:.4} Hz in the chunk from this line but \
                             {rate:.4} Hz in the first: the sampling rate changes (dropped or \
                             doubled samples?); give the rate ({}) to override the time column",
                            r.rate_hz(),
                            Hint::Rate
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
                parse(Some(rate))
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
        if let Some(mut cursor) = self.columnar.take() {
            let chunk = self.next_columnar_chunk(&mut cursor, rows);
            self.columnar = Some(cursor);
            return chunk;
        }
        let mut text = std::mem::take(&mut self.text);
        text.clear();
        text.extend_from_slice(&self.header);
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
        while new_rows < rows.max(1) {
            if self.plain_lines(&mut text, rows.max(1), &mut new_rows, &mut last)? {
                continue;
            }
            if !self.read_line()? {
                break;
            }
            if !is_skipped(&self.line_buf) {
                new_rows += 1;
                last = Some((text.len(), text.len() + self.line_buf.len(), self.line));
            }
            text.extend_from_slice(&self.line_buf);
        }
        let Some((from, to, line)) = last else {
            self.text = text;
            return Ok(None);
        };
        self.last_row = Some((text[from..to].to_vec(), line));
        let shift = first_line - self.header_lines - 1;
        let (path, map) = (self.path.clone(), self.map.clone());
        let recording = self
            .parse_with(self.header_lines + 1, &|rate| {
                parse_columns(&text, &path, &map, rate)
            })
            .map_err(|e| e.with_lines_shifted(shift));
        self.text = text;
        let recording = recording?;
        Ok(Some(match carried {
            Some(_) => recording.without_first_sample(),
            None => recording,
        }))
    }
}

impl RecordingChunks {
    /// [`RecordingChunks::next_chunk`] of a columnar file.
    fn next_columnar_chunk(
        &mut self,
        cursor: &mut ColumnarCursor,
        rows: usize,
    ) -> Result<Option<Recording>> {
        let Some((chunk, carried)) = cursor.next_rows(rows)? else {
            self.eof = true;
            // The end of the file: it must be the file that was opened.
            let io = |source| Error::Io {
                path: self.path.clone(),
                source,
            };
            if FileStamp::of(self.reader.get_ref()).map_err(io)? != self.stamp {
                return Err(changed_while_reading(&self.path));
            }
            return Ok(None);
        };
        let recording = self.parse_with(chunk.first_line(), &|rate| cursor.parse(&chunk, rate))?;
        Ok(Some(if carried {
            recording.without_first_sample()
        } else {
            recording
        }))
    }
}

/// A line the CSV reader skips: blank or a `#` comment.
fn is_skipped(line: &[u8]) -> bool {
    let t = line.trim_ascii();
    t.is_empty() || t.starts_with(b"#")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::Format;

    /// A file that grows while a pass reads it is refused at the pass's end, and one changed
    /// after a pass is refused when it is opened again.
    #[test]
    fn a_file_that_changes_while_it_is_read_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.csv");
        let mut text =
            "time_s,gyro_x_dps,gyro_y_dps,gyro_z_dps,acc_x_g,acc_y_g,acc_z_g\n".to_string();
        for i in 0..3000 {
            text += &format!("{},1,2,3,0,0,1\n", f64::from(i) * 0.01);
        }
        std::fs::write(&path, &text).unwrap();
        let map = ColumnMap::of(Format::Gaitcal);
        let read_all = |chunks: &mut RecordingChunks| -> Result<usize> {
            let mut n = 0;
            while let Some(c) = chunks.next_chunk(1024)? {
                n += c.len();
            }
            Ok(n)
        };
        let mut first = RecordingChunks::open(&path, &map, None).unwrap();
        assert_eq!(read_all(&mut first).unwrap(), 3000);
        let stamp = first.stamp();
        let mut again = RecordingChunks::open_again(&path, &map, Some(100.0), stamp).unwrap();
        assert_eq!(read_all(&mut again).unwrap(), 3000);

        let mut during = RecordingChunks::open(&path, &map, None).unwrap();
        assert!(during.next_chunk(1024).unwrap().is_some());
        std::fs::write(&path, text.clone() + "30,1,2,3,0,0,1\n").unwrap();
        let e = read_all(&mut during).unwrap_err().to_string();
        assert!(
            e.contains("r.csv: the file changed while it was read"),
            "{e}"
        );
        let Err(e) = RecordingChunks::open_again(&path, &map, None, stamp) else {
            panic!("a changed file opened again");
        };
        assert!(e.to_string().contains("changed while it was read"), "{e}");
    }
}
