//! Recordings longer than memory (a week of a foot IMU at 200 Hz is 120 M samples): the strides
//! of a six-axis file read chunk by chunk, in memory bounded by the chunk, not the recording.
//!
//! The preparation of a recording ([`Gait::new`]) needs two things of the whole recording: the
//! gyroscope offset (the median over every standing period, [`super::offset`]) and the gravity of
//! the rests (the median over every rest). Both are medians of one small figure a rest, and every
//! stance's verdict depends only on samples within the detector's window of it. So the file is
//! read twice:
//!
//! 1. **Stances.** Chunk by chunk, the stances that lie a guard (the detector's window and 1 s)
//!    away from the chunk's ends are kept with their rests and their offset and gravity figures;
//!    the next chunk starts a guard before the first stance not yet kept, so every stance is
//!    found once, in a chunk that holds it whole with its context: the same stances as the
//!    whole recording's. The anchors, the offset and the gravity follow from what is kept.
//! 2. **Strides.** Chunk by chunk again, each stride between consecutive anchors is made from
//!    its samples (less the offset) with the gravity window around its start, exactly as in
//!    memory ([`Gait::window`]), and only its displacement row is kept.
//!
//! The strides are therefore the in-memory path's, bit for bit (`tests/stream.rs`). A low-pass
//! (`cutoff_hz`) is refused: a zero-phase filter runs over the whole recording. A stance, or a
//! stretch between two stances, longer than a chunk grows the buffer until it ends: the memory
//! is bounded by the chunk and by the longest such stretch, not by the recording.

use std::path::Path;

use serde::Serialize;

use super::offset::{RestOffset, combine_offsets, rest_offset};
use super::{
    Detection, Gait, GaitOptions, StrideRow, anchors_of, check_rest_gravity, detect,
    too_few_stances,
};
use crate::error::{Error, Result, ensure_positive};
use crate::recording::{ColumnMap, RecordingChunks};
use crate::schema;
use crate::segment::StillPeriod;
use crate::stats::{mean, median, norm3};

/// The samples read at a time by default: 2¹⁹ (44 min at 200 Hz, 25 MB of samples).
pub const DEFAULT_CHUNK_SAMPLES: usize = 1 << 19;

/// The strides of a recording read chunk by chunk ([`stream_strides`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StreamedStrides {
    /// The schema tag.
    pub schema: &'static str,
    /// The recording.
    pub path: String,
    /// The sampling rate (Hz).
    pub rate_hz: f64,
    /// The samples read.
    pub samples: usize,
    /// The chunks each pass read.
    pub chunks: usize,
    /// The stances found.
    pub stances: usize,
    /// The gyroscope offset removed (rad/s).
    pub gyro_offset_radps: [f64; 3],
    /// The median |f̄| over the rests (m/s²), the gravity the 3-D strides subtract.
    pub rest_gravity_mps2: f64,
    /// Every stride at the recorded sensitivity.
    pub strides: Vec<StrideRow>,
    /// Anything to know.
    pub warnings: Vec<String>,
}

impl StreamedStrides {
    /// The `gaitcal.streamed-strides.v1` JSON document.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// One row a stride: its times, the sagittal method's forward and vertical displacement,
    /// and the 3-D strapdown's horizontal and vertical displacement.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "start_s,end_s,sagittal_dx_m,sagittal_dz_m,spatial_horizontal_m,spatial_dz_m\n",
        );
        for r in &self.strides {
            out.push_str(&format!(
                "{:.4},{:.4},{:.5},{:.5},{:.5},{:.5}\n",
                r.start_s,
                r.end_s,
                r.sagittal.dx_m,
                r.sagittal.dz_m,
                r.spatial.horizontal_m,
                r.spatial.dz_m
            ));
        }
        out
    }
}

/// A buffer of consecutive samples from `base` on.
struct Samples {
    base: usize,
    gyro: [Vec<f64>; 3],
    acc: [Vec<f64>; 3],
}

impl Samples {
    fn new() -> Self {
        Self {
            base: 0,
            gyro: Default::default(),
            acc: Default::default(),
        }
    }
    fn len(&self) -> usize {
        self.gyro[0].len()
    }
    /// The global index one past the last sample.
    fn end(&self) -> usize {
        self.base + self.len()
    }
    /// Drops the samples before global index `to`.
    fn drop_before(&mut self, to: usize) {
        let k = to.saturating_sub(self.base).min(self.len());
        for axis in self.gyro.iter_mut().chain(self.acc.iter_mut()) {
            axis.drain(..k);
        }
        self.base += k;
    }
    /// Appends the next chunk, less `offset` on the gyroscope; false at the end of the file.
    fn append(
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

/// What pass 1 keeps of a rest.
struct KeptRest {
    rest: StillPeriod,
    offset: RestOffset,
    gravity_mps2: f64,
}

/// Every stance of a recording read chunk by chunk, with each rest's figures (pass 1).
fn stream_stances(
    chunks: &mut RecordingChunks,
    options: &GaitOptions,
    rows: usize,
) -> Result<(Vec<KeptRest>, usize, usize)> {
    let (mut kept, mut buffer, mut reads) = (Vec::<KeptRest>::new(), Samples::new(), 0);
    if !buffer.append(chunks, rows, [0.0; 3])? {
        return Ok((kept, 0, 0));
    }
    let rate_hz = chunks.rate_hz().unwrap_or(1.0);
    let guard = ((options.stance.window_s + 1.0) * rate_hz).ceil() as usize;
    let shift = |p: &StillPeriod, by: usize| StillPeriod {
        start: p.start + by,
        end: p.end + by,
    };
    // Stances are kept from global index `from` on.
    let (mut from, mut more) = (0, true);
    reads += 1;
    loop {
        // Enough samples beyond the guards to make progress, or the end of the file.
        while more && buffer.len() < 2 * guard + rows / 2 {
            more = buffer.append(chunks, rows, [0.0; 3])?;
            reads += usize::from(more);
        }
        let at_end = !more;
        let Detection {
            norm,
            stances,
            rests,
        } = detect(&buffer.gyro, &buffer.acc, rate_hz, options);
        // Stances that end a guard before the buffer's end (or at the file's end) are whole.
        let limit = if at_end {
            usize::MAX
        } else {
            buffer.len() - guard
        };
        let mut next_from = if at_end {
            usize::MAX
        } else {
            buffer.base + limit
        };
        for (p, r) in stances.iter().zip(&rests) {
            if buffer.base + p.start < from {
                continue;
            }
            if p.end >= limit {
                next_from = next_from.min(buffer.base + p.start);
                break;
            }
            let mean_of = |q: &StillPeriod| [0, 1, 2].map(|k| mean(&buffer.acc[k][q.range()]));
            kept.push(KeptRest {
                rest: shift(r, buffer.base),
                offset: rest_offset(&buffer.gyro, &norm, r, rate_hz),
                gravity_mps2: norm3(mean_of(r)),
            });
        }
        if at_end {
            return Ok((kept, buffer.end(), reads));
        }
        from = next_from;
        buffer.drop_before(from.saturating_sub(guard));
        more = buffer.append(chunks, rows, [0.0; 3])?;
        reads += usize::from(more);
    }
}

/// The strides of a six-axis recording read chunk by chunk, `chunk_samples` at a time: the
/// strides, the stances and the offset of the in-memory path ([`Gait::new`],
/// [`Gait::reconstruct`] at S = 1) in memory bounded by the chunk. The rate is `rate_hz`, or
/// else the first chunk's time column's (each later chunk's must agree within 1 %); with a
/// rate given the strides are the in-memory path's bit for bit. Reads the file twice (see the
/// module's documentation).
pub fn stream_strides(
    path: &Path,
    map: &ColumnMap,
    rate_hz: Option<f64>,
    options: &GaitOptions,
    chunk_samples: usize,
) -> Result<StreamedStrides> {
    if let Some(r) = rate_hz {
        ensure_positive("sampling rate (Hz)", r)?;
    }
    ensure_positive("gravity window (s)", options.gravity_s)?;
    ensure_positive("stance window (s)", options.stance.window_s)?;
    ensure_positive("stance threshold (deg/s)", options.stance.gyro_dps)?;
    ensure_positive("stance duration (s)", options.stance.min_duration_s)?;
    if options.cutoff_hz.is_some() {
        return Err(Error::invalid(
            "a recording read in chunks takes no low-pass (--cutoff): the zero-phase filter runs \
             over the whole recording; drop --cutoff, or read the recording whole",
        ));
    }
    let rows = chunk_samples.max(1024);
    let name = path.display().to_string();
    let mut chunks = RecordingChunks::open(path, map, rate_hz)?;
    let (kept, samples, reads) = stream_stances(&mut chunks, options, rows)?;
    let (Some(rate_hz), start_s) = (chunks.rate_hz(), chunks.start_s()) else {
        return Err(Error::invalid(format!("{name}: no data rows")));
    };
    let mut warnings: Vec<String> = chunks
        .jitter_warning()
        .map(String::from)
        .into_iter()
        .collect();
    if kept.len() < 2 {
        return Err(too_few_stances(&name, kept.len(), options));
    }
    let rests: Vec<StillPeriod> = kept.iter().map(|k| k.rest).collect();
    let offsets: Vec<RestOffset> = kept.iter().map(|k| k.offset).collect();
    let (gyro_offset, offset_warning) = combine_offsets(&offsets, options.gyro_offset);
    warnings.extend(offset_warning);
    let rest_gravity = median(kept.iter().map(|k| k.gravity_mps2).collect());
    check_rest_gravity(&name, rest_gravity, options)?;
    let anchors = anchors_of(&rests, rate_hz);

    // Pass 2: the strides, each made once its samples and gravity window are in the buffer.
    let mut chunks = RecordingChunks::open(path, map, Some(rate_hz))?;
    let h = (options.gravity_s * rate_hz).round() as usize;
    let mut buffer = Samples::new();
    let mut strides = Vec::with_capacity(anchors.len().saturating_sub(1));
    let mut k = 0;
    while k + 1 < anchors.len() {
        let more = buffer.append(&mut chunks, rows, gyro_offset)?;
        let (base, end) = (buffer.base, buffer.end());
        let ready = |i: usize| !more || i + h < end;
        let mut gait = Gait {
            name: name.clone(),
            rate_hz,
            start_s,
            gyro: std::mem::take(&mut buffer.gyro),
            acc: std::mem::take(&mut buffer.acc),
            stances: Vec::new(),
            rests: rests
                .iter()
                .filter(|p| p.end > base && p.start < end)
                .map(|p| StillPeriod {
                    start: p.start.saturating_sub(base),
                    end: p.end - base,
                })
                .collect(),
            anchors: Vec::new(),
            norm: Vec::new(),
            gyro_offset,
            stance_means: Vec::new(),
            rest_means: (Vec::new(), false),
            rest_gravity,
            options: *options,
            warnings: Vec::new(),
        };
        while k + 1 < anchors.len() && ready(anchors[k + 1]) {
            let (i0, i1) = (anchors[k] - base, anchors[k + 1] - base);
            let model = gait.window(i0, i1)?;
            let mut row = gait.stride_row(&model, 1.0);
            (row.start_s, row.end_s) = (
                start_s + anchors[k] as f64 / rate_hz,
                start_s + anchors[k + 1] as f64 / rate_hz,
            );
            strides.push(row);
            k += 1;
        }
        buffer.gyro = std::mem::take(&mut gait.gyro);
        buffer.acc = std::mem::take(&mut gait.acc);
        if let Some(&a) = anchors.get(k) {
            buffer.drop_before(a.saturating_sub(h));
        }
        if !more {
            break;
        }
    }
    Ok(StreamedStrides {
        schema: schema::STREAMED_STRIDES,
        path: name,
        rate_hz,
        samples,
        chunks: reads,
        stances: kept.len(),
        gyro_offset_radps: gyro_offset,
        rest_gravity_mps2: rest_gravity,
        strides,
        warnings,
    })
}
