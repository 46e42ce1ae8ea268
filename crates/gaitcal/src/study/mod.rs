//! The paper's in-use calibration over a study of six-axis recordings (paper §3.2 and Table 2):
//! each recording fitted on its own, then one sensitivity for the IMU, cross-validated, saved
//! with its calibration ([`in_use`]) and carried to the IMU's later recordings.
//!
//! A study is a CSV file, one row per recording ([`read_study`]): `recording`, and optionally
//! `format`, `targets` (a targets file), `total_distance_m`, `total_height_m` and `group` (the
//! day or the subject). Paths are relative to the study file.
//!
//! The fit runs in two passes over the rows ([`fit_study`]):
//!
//! 1. **Each recording's fit**, exactly as `fit` of one recording ([`fit_row`]). A row that
//!    cannot be read or fitted is a failed row with its message; the others go on.
//! 2. **Each recording's errors at the study's sensitivities** ([`evaluate_row`]): at S = 1 (the
//!    recorded rate), at the mean S̄ of all converged recordings (in sample), at the mean of
//!    the others (leave one recording out) and at the mean of the other groups' recordings
//!    (leave a group out). The sensitivities each row needs come from the first pass alone
//!    ([`plan`]), so the passes can run anywhere (a Dask cluster) and give the same report.
//!
//! The study's S is the paper's: the mean over the converged recordings, with its SD and
//! Student-t 95 % interval over recordings. Beside it comes the inverse-variance weighted S,
//! `S_w = Σ wᵢSᵢ / Σ wᵢ` with `wᵢ = 1/SEᵢ²` (each recording's evidence, from the scatter of
//! its targets), and Higgins' I² = (Q − (k − 1))/Q, `Q = Σ wᵢ(Sᵢ − S_w)²`: the share of the
//! recordings' spread their own intervals do not explain. A large I² means the recordings
//! differ (the day, the shoe, the mounting), so the weighted S's interval is too narrow and the
//! mean's interval over recordings is the one to quote.
//!
//! Cross-validation is the honest measure of what the calibration buys: a recording left out
//! is reconstructed at the S of the others, and its targets' error is set beside the error at
//! S = 1, per recording and pooled over all targets.

use std::path::{Path, PathBuf};

use rayon::prelude::*;

use crate::error::{Error, Location, Result};
use crate::recording::{ColumnMap, Format, Recording, read_recording};
use crate::strides::{
    Gait, RecordingFitOptions, WindowTarget, evaluate_targets, fit_recording, read_targets,
    recording_targets,
};

pub mod in_use;
mod report;

pub use in_use::{ImuFile, InUseSensitivity, today_utc};
pub use report::{
    CrossValidation, PooledError, RecordingRow, RowErrors, StudyAtRate, StudyFit, StudySummary,
    TargetErrors, WeightedSensitivity, assemble,
};

/// One recording of a study, as its row gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyRow {
    /// The recording as written in the study.
    pub recording: String,
    /// Its path (relative to the study file's folder).
    pub path: PathBuf,
    /// Its layout, when the row names one (else the study's).
    pub format: Option<String>,
    /// Its targets file.
    pub targets: Option<PathBuf>,
    /// The known distance walked (m).
    pub total_distance_m: Option<f64>,
    /// The known height climbed, first stance to last (m).
    pub total_height_m: Option<f64>,
    /// Its group (the day, the subject), for leave-a-group-out.
    pub group: Option<String>,
    /// Its line in the study file.
    pub line: u64,
}

/// The columns of a study file (and the keys of a study row from Python).
pub const STUDY_COLUMNS: [&str; 6] = [
    "recording",
    "format",
    "targets",
    "total_distance_m",
    "total_height_m",
    "group",
];

/// Reads a study file: a CSV with a `recording` column and optionally `format`, `targets`,
/// `total_distance_m`, `total_height_m` and `group` (every row then has one). Paths are
/// relative to the study file's folder.
pub fn read_study(path: &Path) -> Result<Vec<StudyRow>> {
    let text = crate::io::read_text(path)?;
    let text = crate::io::csv::with_line_ends_checked(text.as_bytes(), path)?;
    let folder = path.parent().unwrap_or(Path::new(""));
    let at = |line: u64| Location::file(path).at_line(line);
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(&*text);
    let header: Vec<String> = reader
        .headers()
        .map_err(|e| Error::parse(at(1), format!("not CSV: {e}")))?
        .iter()
        .map(str::to_string)
        .collect();
    for (i, name) in header.iter().enumerate() {
        if !STUDY_COLUMNS.contains(&name.as_str()) {
            return Err(Error::parse(
                at(1).at_named_column(i + 1, name.clone()),
                format!(
                    "unknown column '{name}': a study has the columns {}",
                    STUDY_COLUMNS.join(", ")
                ),
            ));
        }
        if header[..i].contains(name) {
            return Err(Error::parse(
                at(1).at_named_column(i + 1, name.clone()),
                format!("duplicate column '{name}'"),
            ));
        }
    }
    let col = |n: &str| header.iter().position(|h| h == n);
    let recording =
        col("recording").ok_or_else(|| Error::parse(at(1), "missing column 'recording'"))?;
    if col("targets").is_none()
        && col("total_distance_m").is_none()
        && col("total_height_m").is_none()
    {
        return Err(Error::parse(
            at(1),
            "a study needs what is known of each recording: a targets, total_distance_m or \
             total_height_m column",
        ));
    }
    let mut rows = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| {
            let line = e.position().map_or(0, |p| p.line());
            Error::parse(at(line), format!("not CSV: {e}"))
        })?;
        let line = record.position().map_or(0, |p| p.line());
        let cell = |c: Option<usize>| {
            c.and_then(|i| record.get(i))
                .filter(|v| !v.is_empty())
                .map(str::to_string)
        };
        let number = |name: &str| -> Result<Option<f64>> {
            let Some(i) = col(name) else { return Ok(None) };
            let Some(v) = cell(Some(i)) else {
                return Ok(None);
            };
            v.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .map(Some)
                .ok_or_else(|| {
                    Error::parse(
                        at(line).at_named_column(i + 1, name),
                        format!("'{v}' is not a finite number (m)"),
                    )
                })
        };
        let name = cell(Some(recording)).ok_or_else(|| {
            Error::parse(
                at(line).at_named_column(recording + 1, "recording"),
                "no recording named",
            )
        })?;
        let group = cell(col("group"));
        if let Some(g) = col("group")
            && group.is_none()
        {
            return Err(Error::parse(
                at(line).at_named_column(g + 1, "group"),
                "no group: with a group column every recording has one",
            ));
        }
        rows.push(StudyRow {
            path: folder.join(&name),
            recording: name,
            format: cell(col("format")),
            targets: cell(col("targets")).map(|t| folder.join(t)),
            total_distance_m: number("total_distance_m")?,
            total_height_m: number("total_height_m")?,
            group,
            line,
        });
    }
    if rows.is_empty() {
        return Err(Error::parse(at(1), "the study lists no recording"));
    }
    Ok(rows)
}

/// How a study is fitted.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StudyOptions {
    /// Each recording's fit (the stride pipeline, the method, the bracket); its totals are
    /// the rows'.
    pub fit: RecordingFitOptions,
    /// The layout of the rows that name no format; None: every row must name one.
    pub map: Option<ColumnMap>,
    /// The rate of recordings without a time column (Hz).
    pub rate_hz: Option<f64>,
    /// A lab calibration applied to every recording (its Ferraris part; an in-use S is
    /// refused: a study fits S from the recorded rates).
    pub calibration: Option<ImuFile>,
    /// The rates to fit at, each reached by decimation; empty: the recordings' own.
    pub rates_hz: Vec<f64>,
    /// The fewest recordings that must converge at every rate; None: all of them.
    pub min_converged: Option<usize>,
}

/// A recording read, prepared and fitted: what the second pass evaluates.
pub struct Prepared {
    gait: Gait,
    targets: Vec<WindowTarget>,
}

/// The first pass over one row at one rate (None: the recording's own): its fit, with the
/// prepared recording for the second pass. A row that fails is a row with its message.
pub fn fit_row(
    row: &StudyRow,
    options: &StudyOptions,
    rate_hz: Option<f64>,
) -> (RecordingRow, Option<Prepared>) {
    let mut out = RecordingRow::new(row);
    let fitted = prepare_row(row, options, rate_hz, &mut out).and_then(|p| {
        let fit = fit_recording(&p.gait, &p.targets, options.fit.method, options.fit.bracket)?;
        Ok((fit, p))
    });
    match fitted {
        Ok((fit, p)) => {
            out.set_fit(&fit);
            (out, Some(p))
        }
        Err(e) => {
            out.error = Some(e.to_string());
            (out, None)
        }
    }
}

/// A row's recording read and prepared, with its targets, for [`evaluate_row`] (the second
/// pass where the first ran elsewhere).
pub fn prepare(row: &StudyRow, options: &StudyOptions, rate_hz: Option<f64>) -> Result<Prepared> {
    prepare_row(row, options, rate_hz, &mut RecordingRow::new(row))
}

fn prepare_row(
    row: &StudyRow,
    options: &StudyOptions,
    rate_hz: Option<f64>,
    out: &mut RecordingRow,
) -> Result<Prepared> {
    let map = match &row.format {
        Some(f) => ColumnMap::of(f.parse::<Format>()?),
        None => options.map.clone().ok_or_else(|| {
            Error::invalid("no format: give the row a format, or the study a format or column map")
        })?,
    };
    let mut rec: Recording = read_recording(&row.path, &map, options.rate_hz)?;
    if let Some(c) = &options.calibration {
        rec = c.apply(&rec, Some(&map.describe()))?;
    }
    if let Some(r) = rate_hz {
        rec = rec.decimated(r)?;
    }
    out.rate_hz = Some(rec.rate_hz());
    out.columns = Some(map.describe());
    let gait = Gait::new(&rec, &options.fit.gait)?;
    let given = match &row.targets {
        Some(p) => read_targets(p)?,
        None => Vec::new(),
    };
    let targets = recording_targets(&gait, &given, row.total_distance_m, row.total_height_m)?;
    Ok(Prepared { gait, targets })
}

/// The sensitivities each row is evaluated at in the second pass, from the first pass's
/// rows: S̄ over all converged recordings, over the others (leave one out) and over the
/// other groups' (leave a group out; None without groups or other converged recordings).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RowPlan {
    /// The study's mean S.
    pub mean: Option<f64>,
    /// The mean S of the other recordings.
    pub leave_one_out: Option<f64>,
    /// The mean S of the other groups' recordings.
    pub leave_group_out: Option<f64>,
}

/// [`RowPlan`] of every row.
pub fn plan(rows: &[RecordingRow]) -> Vec<RowPlan> {
    let fitted: Vec<(usize, f64)> = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.converged)
        .filter_map(|(i, r)| r.sensitivity.map(|s| (i, s)))
        .collect();
    let mean_where = |keep: &dyn Fn(usize) -> bool| {
        let s: Vec<f64> = fitted
            .iter()
            .filter(|(j, _)| keep(*j))
            .map(|&(_, s)| s)
            .collect();
        (!s.is_empty()).then(|| crate::stats::mean(&s))
    };
    let groups = rows
        .iter()
        .filter_map(|r| r.group.as_deref())
        .collect::<std::collections::BTreeSet<_>>();
    rows.iter()
        .enumerate()
        .map(|(i, r)| RowPlan {
            mean: mean_where(&|_| true),
            leave_one_out: mean_where(&|j| j != i),
            leave_group_out: if groups.len() > 1 {
                mean_where(&|j| rows[j].group != r.group)
            } else {
                None
            },
        })
        .collect()
}

/// The second pass over one prepared row: its targets' errors at S = 1 and at the plan's
/// sensitivities.
pub fn evaluate_row(
    prepared: &Prepared,
    options: &StudyOptions,
    plan: &RowPlan,
) -> Result<RowErrors> {
    let at = |s: f64| -> Result<TargetErrors> {
        let results = evaluate_targets(&prepared.gait, &prepared.targets, options.fit.method, s)?;
        Ok(TargetErrors::new(
            s,
            results.iter().filter_map(|r| r.error_dx_m).collect(),
            results.iter().filter_map(|r| r.error_dz_m).collect(),
        ))
    };
    Ok(RowErrors {
        at_one: at(1.0)?,
        at_mean: plan.mean.map(at).transpose()?,
        leave_one_out: plan.leave_one_out.map(at).transpose()?,
        leave_group_out: plan.leave_group_out.map(at).transpose()?,
    })
}

/// The in-use fit of a study ([`read_study`]'s rows; `study` names it in the report), at
/// every rate asked: both passes over the rows, in parallel, then [`assemble`].
pub fn fit_study(study: &str, rows: &[StudyRow], options: &StudyOptions) -> Result<StudyFit> {
    if rows.is_empty() {
        return Err(Error::invalid("the study lists no recording"));
    }
    if options.fit.total_distance_m.is_some() || options.fit.total_height_m.is_some() {
        return Err(Error::invalid(
            "a study's totals are its rows' (the total_distance_m and total_height_m columns), \
             one per recording, not one for all",
        ));
    }
    // A recording listed twice would count twice in the mean and narrow its interval.
    let canonical: Vec<PathBuf> = rows
        .iter()
        .map(|r| std::fs::canonicalize(&r.path).unwrap_or_else(|_| r.path.clone()))
        .collect();
    for (i, p) in canonical.iter().enumerate() {
        if let Some(j) = canonical[..i].iter().position(|q| q == p) {
            return Err(Error::invalid(format!(
                "{} (line {}) is {} (line {}) again: a recording listed twice counts twice in \
                 the mean and narrows its interval; list each once",
                rows[i].recording, rows[i].line, rows[j].recording, rows[j].line
            )));
        }
    }
    if let Some(u) = options.calibration.as_ref().and_then(|c| c.in_use.as_ref()) {
        return Err(Error::invalid(format!(
            "the sensor file holds an in-use sensitivity (S = {:.4} {}): a study fits S from \
             the recorded rates, so give it a file with the lab calibration only",
            u.sensitivity,
            u.source()
        )));
    }
    let rates: Vec<Option<f64>> = if options.rates_hz.is_empty() {
        vec![None]
    } else {
        options.rates_hz.iter().map(|&r| Some(r)).collect()
    };
    let mut out = Vec::with_capacity(rates.len());
    for rate in rates {
        let first: Vec<(RecordingRow, Option<Prepared>)> = rows
            .par_iter()
            .map(|row| fit_row(row, options, rate))
            .collect();
        let (mut fitted, prepared): (Vec<RecordingRow>, Vec<Option<Prepared>>) =
            first.into_iter().unzip();
        let plans = plan(&fitted);
        let errors: Vec<Option<Result<RowErrors>>> = prepared
            .par_iter()
            .zip(&plans)
            .map(|(p, plan)| p.as_ref().map(|p| evaluate_row(p, options, plan)))
            .collect();
        for (row, e) in fitted.iter_mut().zip(errors) {
            match e {
                Some(Ok(e)) => row.errors = Some(e),
                Some(Err(e)) => row.error = Some(e.to_string()),
                None => {}
            }
        }
        out.push((rate, fitted));
    }
    Ok(assemble(study, options, out))
}
