//! Known displacements over parts of a recording: the targets file, and the whole-recording target.

use std::path::Path;

use serde::Serialize;

use super::GaitPlan;
use crate::error::{Error, Fixed, Location, Num, Result};
use crate::io::csv::read_columns_allowing_empty;
use crate::io::{MAX_SIDE_INPUT_BYTES, read_input_at_most};

/// What a target's horizontal component measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Horizontal {
    /// The straight-line horizontal distance from the window's start to its end (motion
    /// capture: a stride length, or the net displacement of a turn). A targets file's `dx_m`.
    #[default]
    Net,
    /// The distance walked: the horizontal distances of the strides, summed (a walkway's
    /// length walked there and back). A whole-recording `total_distance`.
    Path,
}

/// A known displacement over part of a recording (a targets-file row).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowTarget {
    /// Start (s): the nearest stance anchor is used.
    pub start_s: f64,
    /// End (s): the nearest stance anchor is used.
    pub end_s: f64,
    /// Known horizontal displacement (m), measured as `horizontal` says.
    pub dx_m: Option<f64>,
    /// Known vertical displacement (m): the sum over the window's strides.
    pub dz_m: Option<f64>,
    /// Net or path horizontal distance.
    pub horizontal: Horizontal,
}

/// Reads a targets file: a CSV with `start_s`, `end_s` and at least one of `dx_m`, `dz_m`
/// (an empty cell: not known for that row), through the CSV reader every input shares.
pub fn read_targets(path: &Path) -> Result<Vec<WindowTarget>> {
    parse_targets(&read_input_at_most(path, MAX_SIDE_INPUT_BYTES)?, path)
}

/// [`read_targets`] of bytes already read from `path` (named in errors).
pub fn parse_targets(bytes: &[u8], path: &Path) -> Result<Vec<WindowTarget>> {
    let (columns, (start_at, end_at, dx, dz)) = read_columns_allowing_empty(
        bytes,
        path,
        |names, header| {
            let col = |n: &str| {
                names
                    .iter()
                    .position(|c| c == n)
                    .map(|i| (i, n.to_string()))
            };
            // A footfalls file (one time a footfall, and where) given as targets.
            let footfalls = names.iter().any(|c| c == "timestamp_s" || c == "time_s")
                && names.iter().any(|c| c.ends_with("x_m"));
            let missing = |n: &str| {
                let mut message = format!("missing column '{n}'");
                if footfalls {
                    message.push_str(
                        "; this looks like a file of footfalls (a time and a position each), \
                         not of targets: a target is a pair of consecutive footfalls, start_s \
                         and end_s their times and dx_m the distance between them (docs/formats.md, \
                         \"Targets\")",
                    );
                }
                Error::parse(header.clone(), message)
            };
            let start = col("start_s").ok_or_else(|| missing("start_s"))?;
            let end = col("end_s").ok_or_else(|| missing("end_s"))?;
            let (dx, dz) = (col("dx_m"), col("dz_m"));
            if dx.is_none() && dz.is_none() {
                return Err(Error::parse(
                    header.clone(),
                    "the targets file needs a dx_m or a dz_m column",
                ));
            }
            let found = (start.0 + 1, end.0 + 1, dx.is_some(), dz.is_some());
            Ok((
                [Some(start), Some(end), dx, dz]
                    .into_iter()
                    .flatten()
                    .collect(),
                found,
            ))
        },
    )?;
    let mut values = columns.values.into_iter();
    let mut next = |present: bool| if present { values.next() } else { None };
    let (start, end) = (
        next(true).unwrap_or_default(),
        next(true).unwrap_or_default(),
    );
    let (dx_col, dz_col) = (next(dx), next(dz));
    let known = |c: &Option<Vec<f64>>, i: usize| c.as_ref().map(|v| v[i]).filter(|v| !v.is_nan());
    let mut out = Vec::with_capacity(columns.lines.len());
    for (i, &line) in columns.lines.iter().enumerate() {
        let at = |column: usize, name: &str| {
            Location::file(path)
                .at_line(line)
                .at_named_column(column, name)
        };
        let (start_s, end_s) = (start[i], end[i]);
        // An empty (NaN) start or end is not ordered: refused with the rest.
        if end_s.partial_cmp(&start_s) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::parse(
                at(end_at, "end_s"),
                "each row needs start_s < end_s",
            ));
        }
        let t = WindowTarget {
            start_s,
            end_s,
            dx_m: known(&dx_col, i),
            dz_m: known(&dz_col, i),
            horizontal: Horizontal::Net,
        };
        if t.dx_m.is_none() && t.dz_m.is_none() {
            return Err(Error::parse(
                at(start_at, "start_s"),
                "the row gives neither dx_m nor dz_m",
            ));
        }
        out.push(t);
    }
    Ok(out)
}

/// A window target from its parts, checked as a targets file's row is: finite times with
/// `start_s < end_s`, and at least one known component (`dx_m`, `dz_m`; None or NaN for not
/// known). What Python's list-of-dicts targets go through.
pub fn window_target(
    start_s: f64,
    end_s: f64,
    dx_m: Option<f64>,
    dz_m: Option<f64>,
) -> Result<WindowTarget> {
    if !(start_s.is_finite() && end_s.is_finite() && start_s < end_s) {
        return Err(Error::invalid(format!(
            "a target needs finite start_s < end_s, not {start_s} and {end_s}",
            start_s = Num(start_s),
            end_s = Num(end_s)
        )));
    }
    for (key, v) in [("dx_m", dx_m), ("dz_m", dz_m)] {
        if let Some(v) = v.filter(|v| !v.is_finite()) {
            return Err(Error::invalid(format!(
                "the target {}–{} s has {key} = {v}: give a finite displacement in m, or leave \
                 it out (None) when it is not known",
                Fixed(start_s, 3),
                Fixed(end_s, 3)
            )));
        }
    }
    if dx_m.is_none() && dz_m.is_none() {
        return Err(Error::invalid(format!(
            "the target {}–{} s gives neither dx_m nor dz_m",
            Fixed(start_s, 3),
            Fixed(end_s, 3)
        )));
    }
    Ok(WindowTarget {
        start_s,
        end_s,
        dx_m,
        dz_m,
        horizontal: Horizontal::Net,
    })
}

impl std::str::FromStr for Horizontal {
    type Err = Error;
    /// `net` (the straight line between the window's ends) or `path` (the distance walked).
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "net" => Ok(Self::Net),
            "path" => Ok(Self::Path),
            other => Err(Error::invalid(format!(
                "horizontal is \"net\" or \"path\", not '{other}'"
            ))),
        }
    }
}

/// The fields a target has, as a list of targets names them (Python's dicts, a table's
/// columns): a targets file's columns and, optionally, what `dx_m` measures.
pub const TARGET_FIELDS: [&str; 5] = ["start_s", "end_s", "dx_m", "dz_m", "horizontal"];

/// One target of a list, from its named fields: `fields` the names it gave (each one of
/// [`TARGET_FIELDS`]), `value` each number's (None when not given), and `horizontal` the
/// measure of `dx_m` (`net` unless given). The one rule by which a front end's list of targets
/// becomes [`WindowTarget`]s; `k` numbers the target in messages.
pub fn target_of_fields(
    k: usize,
    fields: &[String],
    value: impl Fn(&str) -> Option<f64>,
    horizontal: Option<&str>,
) -> Result<WindowTarget> {
    if let Some(f) = fields.iter().find(|f| !TARGET_FIELDS.contains(&f.as_str())) {
        return Err(Error::invalid(format!(
            "target {k}: unknown key '{f}' (a target has start_s, end_s, dx_m, dz_m and, \
             optionally, horizontal: \"net\" or \"path\")"
        )));
    }
    let (Some(start_s), Some(end_s)) = (value("start_s"), value("end_s")) else {
        return Err(Error::invalid(format!(
            "target {k} needs start_s and end_s (it has {})",
            fields.join(", ")
        )));
    };
    let mut t = window_target(start_s, end_s, value("dx_m"), value("dz_m"))?;
    if let Some(h) = horizontal {
        t.horizontal = h
            .parse()
            .map_err(|e: Error| Error::invalid(format!("target {k}: {e}")))?;
    }
    Ok(t)
}

/// The largest horizontal displacement of one stride taken as possible (m): a sprinter's
/// stride (two steps) is 4–5 m; running strides of 2.6–3.1 m are in the shared run.
pub const MAX_STRIDE_DX_M: f64 = 5.0;

/// A stride lasting this many times the median of its neighbours' durations spans a missed
/// stance: one across a missed stance lasts about twice its neighbours, while cadence varies
/// by a fifth or so from stride to stride (turns, starts and stops).
pub const MISSED_STANCE_DURATION_RATIO: f64 = 1.7;

/// How many strides on each side are a stride's neighbours for [`missed_stances`].
const NEIGHBOURS: usize = 4;

/// Each stride's duration (start s, end s, …) over the median of up to [`NEIGHBOURS`] strides'
/// on each side; None with fewer than two neighbours.
pub(crate) fn duration_ratios(strides: &[[f64; 4]]) -> Vec<Option<f64>> {
    let d: Vec<f64> = strides.iter().map(|s| s[1] - s[0]).collect();
    (0..d.len())
        .map(|k| {
            let around: Vec<f64> = (k.saturating_sub(NEIGHBOURS)
                ..(k + NEIGHBOURS + 1).min(d.len()))
                .filter(|&j| j != k)
                .map(|j| d[j])
                .collect();
            (around.len() >= 2).then(|| d[k] / crate::stats::median(around))
        })
        .collect()
}

/// Whether each stride spans a missed stance: it lasts at least
/// [`MISSED_STANCE_DURATION_RATIO`] times its neighbours' median ([`duration_ratios`]).
pub(crate) fn missed_stances(strides: &[[f64; 4]]) -> Vec<bool> {
    duration_ratios(strides)
        .into_iter()
        .map(|r| r.is_some_and(|r| r >= MISSED_STANCE_DURATION_RATIO))
        .collect()
}

/// A warning naming the strides that span a missed stance (the first three), if any.
pub(crate) fn missed_stance_warning(strides: &[[f64; 4]]) -> Option<String> {
    let missed = missed_stances(strides);
    let bad: Vec<usize> = (0..missed.len()).filter(|&k| missed[k]).collect();
    let first = *bad.first()?;
    let shown: Vec<String> = bad
        .iter()
        .take(3)
        .map(|&i| {
            let s = strides[i];
            format!(
                "stride {} ({:.2}–{:.2} s, {:.2} s)",
                i + 1,
                s[0],
                s[1],
                s[1] - s[0]
            )
        })
        .collect();
    Some(format!(
        "{} of the {} strides last {MISSED_STANCE_DURATION_RATIO} times their neighbours' or \
         more, from stride {}: {}{}: a stance missed here, the stride is two",
        bad.len(),
        strides.len(),
        first + 1,
        shown.join(", "),
        if bad.len() > 3 { ", …" } else { "" }
    ))
}

/// The largest vertical displacement of one stride taken as possible (m): two high risers.
pub const MAX_STRIDE_DZ_M: f64 = 1.0;

/// Within what a foot can do in one stride: finite, at most [`MAX_STRIDE_DX_M`] horizontally
/// and [`MAX_STRIDE_DZ_M`] up or down. A stride beyond it most often spans a missed stance (two
/// real strides) or a time base that is wrong.
pub(crate) fn stride_is_plausible(dx_m: f64, dz_m: f64) -> bool {
    dx_m.is_finite()
        && dz_m.is_finite()
        && dx_m.abs() <= MAX_STRIDE_DX_M
        && dz_m.abs() <= MAX_STRIDE_DZ_M
}

/// A warning naming the strides beyond what a foot can do (the first three), if any; each
/// stride is (start s, end s, horizontal m, vertical m).
pub(crate) fn implausible_warning(method: &str, strides: &[[f64; 4]]) -> Option<String> {
    let bad: Vec<(usize, &[f64; 4])> = strides
        .iter()
        .enumerate()
        .filter(|(_, s)| !stride_is_plausible(s[2], s[3]))
        .collect();
    let (first, _) = bad.first()?;
    let shown: Vec<String> = bad
        .iter()
        .take(3)
        .map(|(i, s)| {
            format!(
                "stride {} ({:.2}–{:.2} s: dx {:.2} m, dz {:.2} m)",
                i + 1,
                s[0],
                s[1],
                s[2],
                s[3]
            )
        })
        .collect();
    Some(format!(
        "{} of the {} {method} strides are beyond what a foot can do in one stride (over \
         {MAX_STRIDE_DX_M} m forward or {MAX_STRIDE_DZ_M} m up or down), from stride {}: {}{}; \
         a stride across a missed stance, or a wrong rate",
        bad.len(),
        strides.len(),
        first + 1,
        shown.join(", "),
        if bad.len() > 3 { ", …" } else { "" }
    ))
}

/// A target must be finite, a distance must not be negative, and neither may exceed what
/// `strides` strides can do.
pub(crate) fn check_target(t: &WindowTarget, strides: usize) -> Result<()> {
    let window = format!("the target {:.3}–{:.3} s", t.start_s, t.end_s);
    let n = strides as f64;
    let count = format!(
        "{strides} {}",
        crate::fit::plural(strides, "stride", "strides")
    );
    if let Some(dx) = t.dx_m
        && !(dx.is_finite() && dx >= 0.0 && dx <= MAX_STRIDE_DX_M * n)
    {
        return Err(Error::invalid(format!(
            "{window}: dx {dx} m must be a distance, at least 0 and at most {MAX_STRIDE_DX_M} m \
             per stride ({count})",
            dx = Num(dx)
        )));
    }
    if let Some(dz) = t.dz_m
        && !(dz.is_finite() && dz.abs() <= MAX_STRIDE_DZ_M * n)
    {
        return Err(Error::invalid(format!(
            "{window}: dz {dz} m is not a climb: at most {MAX_STRIDE_DZ_M} m per stride up or \
             down ({count})",
            dz = Num(dz)
        )));
    }
    Ok(())
}

/// A single target spanning the whole recording, from the first stance to the last, through
/// every stance between: a staircase's total rise, the distance walked (summed over strides,
/// [`Horizontal::Path`]).
pub fn whole_recording_target(
    gait: &GaitPlan,
    dx_m: Option<f64>,
    dz_m: Option<f64>,
) -> WindowTarget {
    let (a, b) = (gait.anchors[0], gait.anchors[gait.anchors.len() - 1]);
    WindowTarget {
        start_s: gait.time_s(a),
        end_s: gait.time_s(b),
        dx_m,
        dz_m,
        horizontal: Horizontal::Path,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Strides of 1 s with one of 2.1 s (a stance missed in it) and one of 1.3 s (a slow
    /// step): only the first is flagged; so is none of two strides alone.
    #[test]
    fn a_stride_twice_its_neighbours_spans_a_missed_stance() {
        let mut t = 0.0;
        let rows: Vec<[f64; 4]> = [1.0, 1.0, 0.95, 2.1, 1.05, 1.3, 1.0, 1.0]
            .iter()
            .map(|d| {
                t += d;
                [t - d, t, 1.0, 0.0]
            })
            .collect();
        let flags = missed_stances(&rows);
        assert_eq!(
            flags,
            [false, false, false, true, false, false, false, false]
        );
        let w = missed_stance_warning(&rows).unwrap();
        assert!(w.contains("stride 4 (2.95–5.05 s, 2.10 s)"), "{w}");
        assert_eq!(missed_stances(&rows[..2]), [false, false]);
        assert_eq!(missed_stance_warning(&rows[..3]), None);
    }
}
