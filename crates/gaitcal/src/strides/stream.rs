//! Recordings longer than memory (a week of a foot IMU at 200 Hz is 120 M samples): the strides
//! of a six-axis file read chunk by chunk, in memory bounded by the chunk, not the recording.
//!
//! The preparation of a recording ([`super::Gait::new`]) needs two things of the whole recording: the
//! gyroscope offset (the median over every standing period, [`super::offset`]) and the gravity of
//! the rests (the median over every rest). Both are medians of one small figure a rest, and every
//! stance's verdict depends only on samples within the detector's window of it. So the file is
//! read twice:
//!
//! 1. **Stances.** Chunk by chunk, the stances that lie a guard (the detector's window and 1 s)
//!    away from the chunk's ends are kept with their rests and their offset, gravity and
//!    accelerometer-check figures; the next chunk starts a guard before the first stance not
//!    yet kept, so every stance is found once, in a chunk that holds it whole with its context:
//!    the same stances as the whole recording's. The anchors, the offset and the gravity follow
//!    from what is kept, and so does the quietest sample near each target's ends.
//! 2. **Strides.** Chunk by chunk again, each stride asked for (every one between consecutive
//!    anchors for [`stream_strides`], those the targets chain for [`stream_fit`]) is made from
//!    its samples (less the offset) with the gravity window around its start, exactly as in
//!    memory ([`Gait::window`]), the strides that a chunk completes in parallel
//!    (`chunked::prepare_strides`).
//!
//! In both passes the next chunk is read while the last one is worked on (`rayon::join`), so
//! that on two threads the reading and the work overlap; the memory holds one chunk more.
//!
//! The strides and the fit are therefore the in-memory path's, bit for bit (`tests/stream.rs`),
//! with the rate given; without it the rate is the first chunk's time column's. A low-pass
//! (`cutoff_hz`) is refused: a zero-phase filter runs over the whole recording. A stance, or a
//! stretch between two stances, longer than a chunk grows the buffer until it ends: the memory
//! is bounded by the chunk and by the longest such stretch, not by the recording.

use crate::hint::Hint;
use std::path::Path;

use std::ops::Range;

use super::chunked::{ReadAgain, Samples, in_parallel, prepare_strides};
use super::fit::{check_fit, fit_windows};
use super::offset::{
    RestOffset, StanceStill, combine_offsets, rest_means, rest_offset, stance_still,
};
use super::rhythm::{PeriodEstimator, Rhythm, completes, gaps};
use super::signals::SignalSums;
use super::stances::{Detection, detect, foot_flat, rhythm_of, stillness, too_few_stances};
use super::windows::{
    TargetWindows, prepare_chains, refuse_missed_stances, refuse_outside, target_chains,
};
use super::{
    ANCHOR_SEARCH_S, GaitOptions, GaitPlan, RecordingFit, RecordingFitOptions, WindowTarget,
    anchors_of, check_rest_gravity, implausible_warning, missed_stance_warning, missed_stances,
    rest_gravity_of, stride_is_plausible,
};
use crate::error::{Error, Result, ensure_positive};
use crate::recording::{ColumnMap, FileStamp, RecordingChunks};
use crate::schema;
use crate::segment::StillPeriod;
use crate::stats::{mean, norm3};

pub use super::streamed::StreamedStrides;

/// The samples read at a time by default: 2¹⁹ (44 min at 200 Hz, 25 MB of samples).
pub const DEFAULT_CHUNK_SAMPLES: usize = 1 << 19;

/// What pass 1 keeps of a stance and its rest.
struct KeptStance {
    stance: StillPeriod,
    rest: StillPeriod,
    offset: RestOffset,
    still: StanceStill,
    /// f̄ over the stance's foot-flat middle half (m/s²).
    foot_flat: [f64; 3],
    /// |f̄| over the rest (m/s²).
    gravity_mps2: f64,
}

impl KeptStance {
    /// The figures of the stance `p` with its rest `r`, both indexed in `buffer`.
    fn new(buffer: &Samples, p: &StillPeriod, r: &StillPeriod, rate_hz: f64) -> Self {
        let mean_of = |q: Range<usize>| [0, 1, 2].map(|k| mean(&buffer.acc[k][q.clone()]));
        let shift = |q: &StillPeriod| StillPeriod {
            start: q.start + buffer.base,
            end: q.end + buffer.base,
        };
        Self {
            stance: shift(p),
            rest: shift(r),
            offset: rest_offset(&buffer.gyro, r, rate_hz),
            still: stance_still(&buffer.acc, &buffer.gyro, p, rate_hz),
            foot_flat: mean_of(foot_flat(p)),
            gravity_mps2: norm3(mean_of(r.range())),
        }
    }
}

/// Pass 1b: the brief stances hidden between the stances kept ([`super::rhythm`]), found in
/// the samples of each gap that may hide one (with the detector's window on both sides, so
/// that the statistic is the whole recording's), and merged into `kept` in order. The file is
/// read again only when a gap asks for it.
#[allow(clippy::too_many_arguments)]
fn add_brief_stances(
    again: &ReadAgain,
    rate_hz: f64,
    rows: usize,
    samples: usize,
    options: &GaitOptions,
    rhythm: Rhythm,
    kept: Vec<KeptStance>,
) -> Result<(Vec<KeptStance>, Vec<bool>)> {
    let stances: Vec<StillPeriod> = kept.iter().map(|k| k.stance).collect();
    let gaps: Vec<(usize, [usize; 2])> = gaps(&stances, samples)
        .into_iter()
        .enumerate()
        .filter(|(_, [end, start])| completes(&stances) && rhythm.may_hide_a_stance(*end, *start))
        .collect();
    let margin = ((options.stance.window_s * rate_hz).round() as usize).max(1) + 1;
    let mut found: Vec<Vec<KeptStance>> = Vec::with_capacity(gaps.len());
    if !gaps.is_empty() {
        let mut chunks = again.open(Some(rate_hz))?;
        let (mut buffer, mut more) = (Samples::new(), true);
        for &(_, [end, start]) in &gaps {
            let (lo, hi) = (end.saturating_sub(margin), start + margin);
            buffer.drop_before(lo);
            while more && buffer.end() < hi {
                more = buffer.append(&mut chunks, rows, [0.0; 3])?;
            }
            let (l0, l1) = (lo - buffer.base, hi.min(buffer.end()) - buffer.base);
            let slice = |a: &[Vec<f64>; 3]| [0, 1, 2].map(|j| a[j][l0..l1].to_vec());
            let (norm, stat) =
                stillness(&slice(&buffer.gyro), &slice(&buffer.acc), rate_hz, options);
            found.push(
                rhythm
                    .brief_stances(&stat, &norm, end - lo, start - lo)
                    .iter()
                    .map(|b| {
                        let local = StillPeriod {
                            start: b.start + l0,
                            end: b.end + l0,
                        };
                        KeptStance::new(&buffer, &local, &local, rate_hz)
                    })
                    .collect(),
            );
        }
    }
    // Gap k lies before stance k (the last one after every stance).
    let mut merged = Vec::with_capacity(kept.len());
    let mut brief = Vec::with_capacity(kept.len());
    let mut found = gaps.iter().map(|(k, _)| *k).zip(found).peekable();
    let mut kept = kept.into_iter();
    for k in 0..=stances.len() {
        if let Some((_, f)) = found.next_if(|(g, _)| *g == k) {
            brief.extend(std::iter::repeat_n(true, f.len()));
            merged.extend(f);
        }
        if let Some(stance) = kept.next() {
            merged.push(stance);
            brief.push(false);
        }
    }
    Ok((merged, brief))
}

/// What pass 1 finds: everything the preparation of a recording gives but its samples.
struct Prepared {
    /// The recording's plan: stances, rests, anchors (global sample indices), offset,
    /// gravity and the accelerometer check's figures.
    plan: GaitPlan,
    samples: usize,
    chunks: usize,
    /// The file as pass 1 opened it.
    stamp: FileStamp,
    /// The anchor near each time asked ([`Gait::anchor_near`]).
    near: Vec<usize>,
}

/// The fewest samples a chunk may hold: a few strides.
pub const MIN_CHUNK_SAMPLES: usize = 1024;

/// How a recording too long to read whole is read: `chunk_samples` at a time, which bounds the
/// memory the samples take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamOptions {
    /// The samples read at a time (at least 1024, a few strides).
    pub chunk_samples: usize,
}

impl Default for StreamOptions {
    fn default() -> Self {
        Self {
            chunk_samples: DEFAULT_CHUNK_SAMPLES,
        }
    }
}

impl StreamOptions {
    /// Refuses a chunk too small to hold a stride.
    pub fn validate(&self) -> Result<()> {
        let n = self.chunk_samples;
        if n < MIN_CHUNK_SAMPLES {
            return Err(Error::invalid(format!(
                "a chunk of {n} samples is too small: give at least {MIN_CHUNK_SAMPLES} ({})",
                Hint::ChunkSamples
            )));
        }
        Ok(())
    }
}

/// The checks [`super::Gait::new`] makes of its options, the refusal of a low-pass and of a chunk
/// too small to hold a stride.
fn check_options(options: &GaitOptions, chunk_samples: usize) -> Result<()> {
    StreamOptions { chunk_samples }.validate()?;
    options.validate()?;
    if options.cutoff_hz.is_some() {
        return Err(Error::invalid(format!(
            "a recording read in chunks takes no low-pass ({}): the zero-phase filter runs over \
             the whole recording; drop it, or read the recording whole",
            Hint::Cutoff
        )));
    }
    Ok(())
}

/// Pass 1: every stance of a recording read chunk by chunk, each kept with its figures, and
/// the quietest sample near each of `times` (s).
fn prepare(
    path: &Path,
    map: &ColumnMap,
    rate_hz: Option<f64>,
    options: &GaitOptions,
    rows: usize,
    times: &[f64],
) -> Result<Prepared> {
    if let Some(r) = rate_hz {
        ensure_positive("sampling rate (Hz)", r)?;
    }
    check_options(options, rows)?;
    let name = path.display().to_string();
    let mut chunks = RecordingChunks::open(path, map, rate_hz)?;
    let mut buffer = Samples::new();
    let first = buffer.append(&mut chunks, rows, [0.0; 3]);
    if !first.map_err(|e| crate::recording::with_format_named(e, chunks.header()))? {
        return Err(Error::invalid_in(path, "no data rows"));
    }
    let (rate_hz, start_s) = (chunks.rate_hz().unwrap_or(1.0), chunks.start_s());
    let guard = ((options.stance.window_s + 1.0) * rate_hz).ceil() as usize;
    let h = (ANCHOR_SEARCH_S * rate_hz).round() as usize;
    // Each time's sample (as Gait::anchor_near rounds it) and, once read, the quietest near it.
    let mut near: Vec<(usize, Option<usize>)> = times
        .iter()
        .map(|t| ((((t - start_s) * rate_hz).round().max(0.0)) as usize, None))
        .collect();
    let mut kept = Vec::<KeptStance>::new();
    // Stances are kept from global index `from` on.
    let (mut from, mut more, mut reads) = (0, true, 1);
    let mut peak_radps = 0.0_f64;
    let mut sums = SignalSums::new(rate_hz);
    let mut period = PeriodEstimator::new(rate_hz);
    loop {
        // Enough samples beyond the guards to make progress, or the end of the file.
        while more && buffer.len() < 2 * guard + rows / 2 {
            more = buffer.append(&mut chunks, rows, [0.0; 3])?;
            reads += usize::from(more);
        }
        let at_end = !more;
        // The next chunk is read while this buffer's stances are found.
        let (detection, next) = rayon::join(
            || {
                let d = detect(&buffer.gyro, &buffer.acc, rate_hz, options);
                // Each sample once, in order: the buffer overlaps the one before by its guard.
                let new = sums.samples().max(buffer.base) - buffer.base..buffer.len();
                period.extend(&d.norm[new.clone()]);
                sums.add(&buffer.gyro, &buffer.acc, new);
                d
            },
            || {
                if at_end {
                    Ok(None)
                } else {
                    chunks.next_chunk(rows)
                }
            },
        );
        let Detection {
            norm,
            stances,
            rests,
            ..
        } = detection;
        peak_radps = norm.iter().fold(peak_radps, |m, &v| m.max(v));
        for (i, quietest) in near.iter_mut().filter(|(_, q)| q.is_none()) {
            if at_end {
                *i = (*i).min(buffer.end() - 1);
            } else if *i + h + 1 > buffer.end() {
                continue;
            }
            // The buffer starts more than h before i: a guard (over 1 s) before the first
            // stance not yet kept, which is before any sample not yet searched.
            let li = *i - buffer.base;
            *quietest = (li.saturating_sub(h)..(li + h + 1).min(buffer.len()))
                .min_by(|&a, &b| norm[a].total_cmp(&norm[b]))
                .map(|q| q + buffer.base);
        }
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
            kept.push(KeptStance::new(&buffer, p, r, rate_hz));
        }
        if at_end {
            break;
        }
        from = next_from;
        buffer.drop_before(from.saturating_sub(guard));
        match next? {
            Some(chunk) => {
                buffer.push(chunk, [0.0; 3]);
                reads += 1;
            }
            None => more = false,
        }
    }
    let period_s = period.period_s();
    let (kept, brief) = match rhythm_of(period_s, rate_hz, options) {
        Some(rhythm) => add_brief_stances(
            &ReadAgain {
                path,
                map,
                stamp: chunks.stamp(),
            },
            rate_hz,
            rows,
            buffer.end(),
            options,
            rhythm,
            kept,
        )?,
        None => {
            let brief = vec![false; kept.len()];
            (kept, brief)
        }
    };
    if kept.len() < 2 {
        return Err(too_few_stances(
            &name,
            kept.len(),
            &options.stance,
            options.g0,
            &sums,
        ));
    }
    let rests: Vec<StillPeriod> = kept.iter().map(|k| k.rest).collect();
    let offsets: Vec<RestOffset> = kept.iter().map(|k| k.offset).collect();
    let (gyro_offset, offset_warning) = combine_offsets(&offsets, options.gyro_offset);
    let rest_gravity = rest_gravity_of(kept.iter().map(|k| k.gravity_mps2), &brief);
    check_rest_gravity(rest_gravity, options).map_err(|m| Error::invalid_in(path, m))?;
    let anchors = anchors_of(&rests, rate_hz);
    let near = near
        .iter()
        .map(|&(i, q)| {
            if anchors.contains(&i) {
                i
            } else {
                q.unwrap_or(i)
            }
        })
        .collect();
    let stills: Vec<StanceStill> = kept.iter().map(|k| k.still).collect();
    let rest_means = rest_means(&stills);
    let warnings = super::preparation_warnings(
        chunks
            .cut_off_warning()
            .into_iter()
            .chain(chunks.jitter_warning())
            .map(String::from),
        peak_radps,
        &sums,
        options,
        offset_warning,
        &brief,
        &rest_means,
    );
    let plan = GaitPlan {
        name,
        rate_hz,
        start_s,
        stances: kept.iter().map(|k| k.stance).collect(),
        brief,
        period_s,
        rests,
        anchors,
        gyro_offset,
        stance_means: kept.iter().map(|k| k.foot_flat).collect(),
        rest_means,
        rest_gravity,
        options: *options,
        warnings,
    };
    Ok(Prepared {
        plan,
        samples: buffer.end(),
        chunks: reads,
        stamp: chunks.stamp(),
        near,
    })
}

/// The strides of a six-axis recording read chunk by chunk, `chunk_samples` at a time: the
/// strides, the stances and the offset of the in-memory path ([`super::Gait::new`],
/// [`super::Gait::reconstruct`] at S = 1) in memory bounded by the chunk. The rate is `rate_hz`, or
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
    stream_strides_at(
        path,
        map,
        rate_hz,
        options,
        chunk_samples,
        1.0,
        super::Method::Spatial,
    )
}

/// [`stream_strides`] at a sensitivity (recorded/true rate) on the axes `options` scale (an
/// in-use one saved by a study, for example; the stances and the offset do not depend on it),
/// the 3-D strides by `method`: the 3-D strapdown or the ZUPT smoother, as in memory. The
/// sagittal strides are in every row, so the sagittal method is refused.
pub fn stream_strides_at(
    path: &Path,
    map: &ColumnMap,
    rate_hz: Option<f64>,
    options: &GaitOptions,
    chunk_samples: usize,
    sensitivity: f64,
    method: super::Method,
) -> Result<StreamedStrides> {
    crate::error::ensure_positive("sensitivity", sensitivity)?;
    if method == super::Method::Sagittal {
        return Err(Error::invalid(
            "the strides are reconstructed in 3-D by 3d or ekf; the sagittal (2d) strides are \
             in every report, beside them",
        ));
    }
    let rows = chunk_samples;
    let prepared = prepare(path, map, rate_hz, options, rows, &[])?;
    let g = &prepared.plan;
    let pairs: Vec<[usize; 2]> = g.anchors.windows(2).map(|w| [w[0], w[1]]).collect();
    let mut strides = Vec::with_capacity(pairs.len());
    prepare_strides(g, prepared.stamp, path, map, rows, &pairs, |run, span| {
        strides.extend(in_parallel(run, |[a, b]| {
            g.stride_row_between(span, a, b, sensitivity, method)
        })?);
        Ok(())
    })?;
    let rows: Vec<[f64; 4]> = strides
        .iter()
        .map(|r| [r.start_s, r.end_s, r.spatial.horizontal_m, r.spatial.dz_m])
        .collect();
    Ok(StreamedStrides {
        schema: schema::STREAMED_STRIDES,
        path: g.name.clone(),
        rate_hz: g.rate_hz,
        samples: prepared.samples,
        chunks: prepared.chunks,
        stances: g.stances.len(),
        gait: g.summary(),
        stance_intervals: g.stance_intervals(),
        temporal: g.temporal(),
        gyro_offset_radps: g.gyro_offset,
        gravity: g.gravity_check(),
        method,
        sensitivity,
        sensitivity_source: None,
        implausible_strides: rows
            .iter()
            .zip(missed_stances(&rows))
            .filter(|(r, missed)| *missed || !stride_is_plausible(r[2], r[3]))
            .count(),
        strides,
        warnings: g
            .warnings
            .iter()
            .cloned()
            .chain(g.gravity_check().warning)
            .chain(implausible_warning("3-D", &rows))
            .chain(missed_stance_warning(&rows))
            .collect(),
    })
}

/// The in-use fit of a six-axis recording read chunk by chunk over the targets given: the fit
/// of the in-memory path ([`super::calibrate_recording`] with the same targets), with only the target
/// windows' strides kept, so that memory is bounded by the chunk and by the strides the targets
/// cover. A whole-recording total (`total_distance_m`, `total_height_m`) is refused: it covers
/// every stride. The rate is as for [`stream_strides`].
pub fn stream_fit(
    path: &Path,
    map: &ColumnMap,
    rate_hz: Option<f64>,
    targets: &[WindowTarget],
    options: &RecordingFitOptions,
    chunk_samples: usize,
) -> Result<RecordingFit> {
    if options.total_distance_m.is_some() || options.total_height_m.is_some() {
        return Err(Error::invalid(format!(
            "a recording read in chunks is fitted over targets ({}) only: a whole-recording \
             total covers every stride, whose samples would all be kept; read the recording whole \
             for {} or {}",
            Hint::Targets,
            Hint::TotalDistance,
            Hint::TotalHeight
        )));
    }
    check_fit(targets, options.bracket)?;
    let rows = chunk_samples;
    let times: Vec<f64> = targets.iter().flat_map(|t| [t.start_s, t.end_s]).collect();
    let prepared = prepare(path, map, rate_hz, &options.gait, rows, &times)?;
    let g = &prepared.plan;
    let windows: Vec<[usize; 2]> = prepared.near.chunks(2).map(|w| [w[0], w[1]]).collect();
    refuse_outside(
        targets,
        [g.start_s, g.time_s(prepared.samples.saturating_sub(1))],
    )?;
    refuse_missed_stances(g, targets, &windows)?;
    let chains = target_chains(&g.rests, g.rate_hz, targets, &windows)?;
    let mut pairs: Vec<[usize; 2]> = chains
        .iter()
        .flat_map(|c| c.windows(2).map(|w| [w[0], w[1]]))
        .collect();
    pairs.sort_unstable();
    pairs.dedup();
    let mut models = std::collections::HashMap::new();
    prepare_strides(g, prepared.stamp, path, map, rows, &pairs, |run, span| {
        let made = in_parallel(run, |[a, b]| g.window(span, a, b, options.method))?;
        models.extend(run.iter().copied().zip(made));
        Ok(())
    })?;
    let (strides, chains) = prepare_chains(&chains, |a, b| {
        models
            .remove(&[a, b])
            .ok_or_else(|| Error::invalid(format!("{}: the stride {a}–{b} was not read", g.name)))
    })?;
    let tw = TargetWindows {
        method: options.method,
        strides,
        chains,
        windows,
    };
    fit_windows(g, &tw, targets, options.bracket)
}
