//! The samples of a recording read in chunks ([`super::stream`]): a buffer of consecutive
//! samples that grows at its end and is dropped from its start, and a further pass over the
//! file, refused when the file is not what the first pass read.

use std::path::Path;

use crate::error::Result;
use crate::recording::{ColumnMap, FileStamp, RecordingChunks};

/// A buffer of consecutive samples from `base` on.
pub(super) struct Samples {
    pub(super) base: usize,
    pub(super) gyro: [Vec<f64>; 3],
    pub(super) acc: [Vec<f64>; 3],
}

impl Samples {
    pub(super) fn new() -> Self {
        Self {
            base: 0,
            gyro: Default::default(),
            acc: Default::default(),
        }
    }
    /// The samples held, from the recording's sample `base`.
    pub(super) fn span(&self) -> super::SampleSpan<'_> {
        super::SampleSpan {
            base: self.base,
            gyro: [0, 1, 2].map(|k| self.gyro[k].as_slice()),
            acc: [0, 1, 2].map(|k| self.acc[k].as_slice()),
        }
    }
    pub(super) fn len(&self) -> usize {
        self.gyro[0].len()
    }
    /// The global index one past the last sample.
    pub(super) fn end(&self) -> usize {
        self.base + self.len()
    }
    /// Drops the samples before global index `to`.
    pub(super) fn drop_before(&mut self, to: usize) {
        let k = to.saturating_sub(self.base).min(self.len());
        for axis in self.gyro.iter_mut().chain(self.acc.iter_mut()) {
            axis.drain(..k);
        }
        self.base += k;
    }
    /// Appends the next chunk, less `offset` on the gyroscope; false at the end of the file.
    pub(super) fn append(
        &mut self,
        chunks: &mut RecordingChunks,
        rows: usize,
        offset: [f64; 3],
    ) -> Result<bool> {
        let Some(chunk) = chunks.next_chunk(rows)? else {
            return Ok(false);
        };
        let (gyro, acc) = chunk.into_samples();
        for ((axis, new), o) in self.gyro.iter_mut().zip(gyro).zip(offset) {
            axis.extend(new.into_iter().map(|v| v - o));
        }
        for (axis, new) in self.acc.iter_mut().zip(acc) {
            axis.extend(new);
        }
        Ok(true)
    }
}

/// A recording to read again, as it was when pass 1 opened it.
pub(super) struct ReadAgain<'a> {
    pub(super) path: &'a Path,
    pub(super) map: &'a ColumnMap,
    pub(super) stamp: FileStamp,
}

impl ReadAgain<'_> {
    pub(super) fn open(&self, rate_hz: Option<f64>) -> Result<RecordingChunks> {
        RecordingChunks::open_again(self.path, self.map, rate_hz, self.stamp)
    }
}

/// A hook for tests of a file that changes between the passes, in debug builds only:
/// `GAITCAL_TEST_TRUNCATE_AFTER_PASS_ONE=BYTES` truncates the recording to BYTES once pass 1
/// has read it (the CLI's robustness cases run the debug binary).
#[cfg(debug_assertions)]
pub(super) mod test_hook {
    pub(in crate::strides) fn after_pass_one(path: &std::path::Path) {
        let Some(bytes) = std::env::var("GAITCAL_TEST_TRUNCATE_AFTER_PASS_ONE")
            .ok()
            .and_then(|b| b.parse::<u64>().ok())
        else {
            return;
        };
        if let Ok(file) = std::fs::OpenOptions::new().write(true).open(path) {
            let _ = file.set_len(bytes);
        }
    }
}
