//! The samples of a recording read in chunks ([`super::stream`]): a buffer of consecutive
//! samples that grows at its end and is dropped from its start, and the further pass over the
//! file that makes the strides (pass 2), refused when the file is not what the first pass read.

use std::path::Path;

use rayon::prelude::*;

use super::{GaitPlan, SampleSpan};
use crate::error::Result;
use crate::recording::{ColumnMap, FileStamp, Recording, RecordingChunks};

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
        self.push(chunk, offset);
        Ok(true)
    }

    /// Appends a chunk read, less `offset` on the gyroscope.
    pub(super) fn push(&mut self, chunk: Recording, offset: [f64; 3]) {
        let (gyro, acc) = chunk.into_samples();
        for ((axis, new), o) in self.gyro.iter_mut().zip(gyro).zip(offset) {
            axis.extend(new.into_iter().map(|v| v - o));
        }
        for (axis, new) in self.acc.iter_mut().zip(acc) {
            axis.extend(new);
        }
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

/// Pass 2: the strides `pairs` (global anchors, sorted), handed to `take` in order, a run of
/// them at a time with the samples read around them, once each stride and the gravity window
/// around its start are in them, to be made as in memory ([`GaitPlan::window`],
/// [`GaitPlan::stride_row_between`]); `take` may make a run's strides in parallel
/// ([`in_parallel`]).
pub(super) fn prepare_strides(
    plan: &GaitPlan,
    stamp: FileStamp,
    path: &Path,
    map: &ColumnMap,
    rows: usize,
    pairs: &[[usize; 2]],
    mut take: impl FnMut(&[[usize; 2]], &SampleSpan<'_>) -> Result<()> + Send,
) -> Result<()> {
    #[cfg(debug_assertions)]
    crate::io::truncate_for_test("GAITCAL_TEST_TRUNCATE_AFTER_PASS_ONE", path);
    let again = ReadAgain { path, map, stamp };
    let mut chunks = again.open(Some(plan.rate_hz))?;
    let h = (plan.options.gravity_s * plan.rate_hz).round() as usize;
    let mut buffer = Samples::new();
    let mut k = 0;
    let mut next = chunks.next_chunk(rows)?;
    while k < pairs.len() {
        let more = match next.take() {
            Some(chunk) => {
                buffer.push(chunk, plan.gyro_offset);
                true
            }
            None => false,
        };
        let end = buffer.end();
        let ready = |i: usize| !more || i + h < end;
        let run = k + pairs[k..].iter().take_while(|p| ready(p[1])).count();
        if let Some(j) = pairs[k..run].iter().position(|p| p[1] >= end) {
            // Fewer samples than pass 1 read (a file that changed without its stamp).
            take(&pairs[k..k + j], &buffer.span())?;
            return Err(crate::recording::changed_while_reading(path));
        }
        if more {
            // The next chunk is read while these strides are made.
            let (taken, read) = rayon::join(
                || take(&pairs[k..run], &buffer.span()),
                || chunks.next_chunk(rows),
            );
            taken?;
            next = read?;
        } else {
            take(&pairs[k..run], &buffer.span())?;
        }
        k = run;
        if let Some(&[a, _]) = pairs.get(k) {
            buffer.drop_before(a.saturating_sub(h));
        }
        if !more {
            break;
        }
    }
    Ok(())
}

/// `make` of each stride of `run`, in parallel (rayon's pool), in order; the first error in
/// order, as one stride after another would meet it.
pub(super) fn in_parallel<T: Send>(
    run: &[[usize; 2]],
    make: impl Fn([usize; 2]) -> Result<T> + Sync,
) -> Result<Vec<T>> {
    let made: Vec<Result<T>> = run.par_iter().map(|&p| make(p)).collect();
    made.into_iter().collect()
}
