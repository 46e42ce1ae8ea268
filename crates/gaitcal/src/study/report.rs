//! The study's report (`gaitcal.study-fit.v1`): one row per recording and one for the study,
//! at every rate (module docs of [`super`]).

use serde::{Deserialize, Serialize};

use super::{InUseSensitivity, StudyOptions, StudyRow, in_use::RATE_TOLERANCE, today_utc};
use crate::error::{Error, Num, Result};
use crate::schema;
use crate::stats::{mean, mean_abs, mean_sd, t975};
use crate::strides::{Method, RecordingFit, ScaledAxes};

/// Higgins' I² above which the recordings are said to differ beyond their own intervals
/// (Higgins et al., BMJ 2003: 50 % is "substantial" heterogeneity).
pub const SUBSTANTIAL_I2_PCT: f64 = 50.0;

/// A recording's targets' errors at one sensitivity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TargetErrors {
    /// The sensitivity (recorded/true rate).
    pub sensitivity: f64,
    /// The RMS error over every known component (m).
    pub rms_error_m: f64,
    /// The mean absolute horizontal error (m), with horizontal targets.
    pub error_dx_mae_m: Option<f64>,
    /// Estimated − known horizontal displacement per target (m).
    pub errors_dx_m: Vec<f64>,
    /// Estimated − known vertical displacement per target (m).
    pub errors_dz_m: Vec<f64>,
}

impl TargetErrors {
    /// The errors at `sensitivity`, with their summaries.
    pub fn new(sensitivity: f64, errors_dx_m: Vec<f64>, errors_dz_m: Vec<f64>) -> Self {
        let all: Vec<f64> = errors_dx_m.iter().chain(&errors_dz_m).copied().collect();
        Self {
            sensitivity,
            rms_error_m: rms(&all),
            error_dx_mae_m: mean_abs(&errors_dx_m),
            errors_dx_m,
            errors_dz_m,
        }
    }
}

fn rms(x: &[f64]) -> f64 {
    (x.iter().map(|e| e * e).sum::<f64>() / x.len().max(1) as f64).sqrt()
}

/// A recording's errors at the study's sensitivities (the second pass).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RowErrors {
    /// At S = 1, the recorded rate.
    pub at_one: TargetErrors,
    /// At the study's mean S (in sample: the recording is one of those it comes from).
    pub at_mean: Option<TargetErrors>,
    /// At the mean S of the other recordings.
    pub leave_one_out: Option<TargetErrors>,
    /// At the mean S of the other groups' recordings.
    pub leave_group_out: Option<TargetErrors>,
}

/// One recording of the study.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingRow {
    /// The recording as the study names it.
    pub recording: String,
    /// Its line in the study file.
    pub line: u64,
    /// Its group.
    pub group: Option<String>,
    /// Its rate as fitted (Hz).
    pub rate_hz: Option<f64>,
    /// Its columns ([`crate::recording::ColumnMap::describe`]).
    pub columns: Option<String>,
    /// Its targets (with a whole-recording total, that one too).
    pub targets: usize,
    /// Its own fitted S.
    pub sensitivity: Option<f64>,
    /// The standard error of that S, from its targets' scatter.
    pub sensitivity_se: Option<f64>,
    /// Its Student-t 95 % interval.
    pub sensitivity_ci95: Option<[f64; 2]>,
    /// The search status.
    pub status: Option<String>,
    /// True when its fit converged inside the bracket.
    pub converged: bool,
    /// The RMS error over its known components at its own S (m).
    pub rms_error_m: Option<f64>,
    /// Its errors at the study's sensitivities.
    pub errors: Option<RowErrors>,
    /// Why the row failed, when it did.
    pub error: Option<String>,
    /// Its fit's warnings.
    pub warnings: Vec<String>,
}

impl RecordingRow {
    pub(super) fn new(row: &StudyRow) -> Self {
        Self {
            recording: row.recording.clone(),
            line: row.line,
            group: row.group.clone(),
            rate_hz: None,
            columns: None,
            targets: 0,
            sensitivity: None,
            sensitivity_se: None,
            sensitivity_ci95: None,
            status: None,
            converged: false,
            rms_error_m: None,
            errors: None,
            error: None,
            warnings: Vec::new(),
        }
    }

    pub(super) fn set_fit(&mut self, fit: &RecordingFit) {
        self.targets = fit.targets.len();
        self.sensitivity = Some(fit.sensitivity);
        self.sensitivity_se = fit.sensitivity_se;
        self.sensitivity_ci95 = fit.sensitivity_ci95;
        self.status = Some(fit.status.to_string());
        self.converged = fit.converged;
        self.rms_error_m = Some(fit.rms_error_m);
        self.warnings = fit.warnings.clone();
    }
}

/// Errors pooled over the targets of several recordings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PooledError {
    /// The recordings pooled.
    pub recordings: usize,
    /// The known components pooled.
    pub components: usize,
    /// Their RMS error (m).
    pub rms_error_m: f64,
    /// The mean absolute horizontal error (m).
    pub error_dx_mae_m: Option<f64>,
    /// The mean horizontal error (m): the bias.
    pub error_dx_mean_m: Option<f64>,
    /// The SD of the horizontal errors (m).
    pub error_dx_sd_m: Option<f64>,
}

fn pooled<'a>(errors: impl Iterator<Item = &'a TargetErrors>) -> Option<PooledError> {
    let (mut n, mut dx, mut all) = (0, Vec::new(), Vec::new());
    for e in errors {
        n += 1;
        dx.extend(&e.errors_dx_m);
        all.extend(e.errors_dx_m.iter().chain(&e.errors_dz_m));
    }
    let (m, sd) = mean_sd(&dx);
    (n > 0).then(|| PooledError {
        recordings: n,
        components: all.len(),
        rms_error_m: rms(&all),
        error_dx_mae_m: mean_abs(&dx),
        error_dx_mean_m: m,
        error_dx_sd_m: sd,
    })
}

/// The inverse-variance weighted S over the recordings with a standard error.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WeightedSensitivity {
    /// `Σ wᵢSᵢ / Σ wᵢ`, `wᵢ = 1/SEᵢ²`.
    pub sensitivity: f64,
    /// `1/√Σwᵢ`.
    pub sensitivity_se: f64,
    /// `S_w ± 1.96 SE`.
    pub sensitivity_ci95: [f64; 2],
    /// The recordings weighed.
    pub recordings: usize,
    /// Cochran's Q.
    pub q: f64,
    /// Higgins' I² (%).
    pub i2_pct: f64,
}

/// A cross-validation: each recording (or group) left out, reconstructed at the others' S.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CrossValidation {
    /// Recordings, or groups.
    pub left_out: String,
    /// How many folds (recordings or groups left out in turn).
    pub folds: usize,
    /// The left-out recordings' errors at S = 1.
    pub at_one: PooledError,
    /// Their errors at the others' S.
    pub calibrated: PooledError,
    /// The change of the pooled RMS error the calibration brings (%): negative helps.
    pub rms_change_pct: f64,
}

/// The study's row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudySummary {
    /// Recordings in the study.
    pub recordings: usize,
    /// Recordings whose fit converged.
    pub converged: usize,
    /// Recordings that failed (unread or unfitted).
    pub failed: usize,
    /// The mean S over the converged recordings (the paper's).
    pub sensitivity: Option<f64>,
    /// Its SD over recordings.
    pub sensitivity_sd: Option<f64>,
    /// Its Student-t 95 % interval.
    pub sensitivity_ci95: Option<[f64; 2]>,
    /// The inverse-variance weighted S.
    pub weighted: Option<WeightedSensitivity>,
    /// All recordings' targets at S = 1.
    pub error_at_one: Option<PooledError>,
    /// All recordings' targets at the mean S (in sample).
    pub error_at_mean: Option<PooledError>,
    /// Each recording left out.
    pub leave_one_out: Option<CrossValidation>,
    /// Each group left out.
    pub leave_group_out: Option<CrossValidation>,
    /// Anything to know.
    pub warnings: Vec<String>,
}

/// The study at one rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudyAtRate {
    /// The rate asked (Hz); None: each recording's own.
    pub rate_hz: Option<f64>,
    /// One row per recording, in the study's order.
    pub recordings: Vec<RecordingRow>,
    /// The study's row.
    pub study: StudySummary,
}

/// The in-use fit of a study: `gaitcal.study-fit.v1`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyFit {
    /// Always [`schema::STUDY_FIT`].
    pub schema: &'static str,
    /// The study file.
    pub study: String,
    /// The stride reconstruction.
    pub method: Method,
    /// The axes S scales.
    pub scaled_axes: ScaledAxes,
    /// The bracket searched.
    pub bracket: [f64; 2],
    /// The fewest recordings that must converge.
    pub min_converged: usize,
    /// One entry per rate.
    pub rates: Vec<StudyAtRate>,
}

fn weighted(rows: &[&RecordingRow]) -> Option<WeightedSensitivity> {
    let pairs: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| Some((r.sensitivity?, r.sensitivity_se?)))
        .filter(|(_, se)| *se > 0.0)
        .map(|(s, se)| (s, 1.0 / (se * se)))
        .collect();
    let sw: f64 = pairs.iter().map(|p| p.1).sum();
    if pairs.is_empty() || !(sw.is_finite() && sw > 0.0) {
        return None;
    }
    let s = pairs.iter().map(|(s, w)| s * w).sum::<f64>() / sw;
    let se = 1.0 / sw.sqrt();
    let q: f64 = pairs.iter().map(|(x, w)| w * (x - s).powi(2)).sum();
    let df = pairs.len() as f64 - 1.0;
    Some(WeightedSensitivity {
        sensitivity: s,
        sensitivity_se: se,
        sensitivity_ci95: [s - 1.96 * se, s + 1.96 * se],
        recordings: pairs.len(),
        q,
        i2_pct: if q > 0.0 {
            (100.0 * (q - df) / q).max(0.0)
        } else {
            0.0
        },
    })
}

fn cross_validation(
    left_out: &str,
    folds: usize,
    rows: &[RecordingRow],
    pick: fn(&RowErrors) -> Option<&TargetErrors>,
) -> Option<CrossValidation> {
    let kept: Vec<&RowErrors> = rows
        .iter()
        .filter_map(|r| r.errors.as_ref())
        .filter(|e| pick(e).is_some())
        .collect();
    let at_one = pooled(kept.iter().map(|e| &e.at_one))?;
    let calibrated = pooled(kept.iter().filter_map(|e| pick(e)))?;
    Some(CrossValidation {
        left_out: left_out.to_string(),
        folds,
        rms_change_pct: 100.0 * (calibrated.rms_error_m / at_one.rms_error_m - 1.0),
        at_one,
        calibrated,
    })
}

fn summarize(rows: &[RecordingRow]) -> StudySummary {
    let converged: Vec<&RecordingRow> = rows.iter().filter(|r| r.converged).collect();
    let s: Vec<f64> = converged.iter().filter_map(|r| r.sensitivity).collect();
    let (m, sd) = mean_sd(&s);
    let ci = m
        .zip(sd)
        .zip(t975(s.len().saturating_sub(1)))
        .map(|((m, sd), t)| {
            let h = t * sd / (s.len() as f64).sqrt();
            [m - h, m + h]
        });
    let failed = rows.iter().filter(|r| r.error.is_some()).count();
    let errors: Vec<&RowErrors> = rows.iter().filter_map(|r| r.errors.as_ref()).collect();
    let groups = rows
        .iter()
        .filter_map(|r| r.group.as_deref())
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    let mut out = StudySummary {
        recordings: rows.len(),
        converged: converged.len(),
        failed,
        sensitivity: m,
        sensitivity_sd: sd,
        sensitivity_ci95: ci,
        weighted: weighted(&converged),
        error_at_one: pooled(errors.iter().map(|e| &e.at_one)),
        error_at_mean: pooled(errors.iter().filter_map(|e| e.at_mean.as_ref())),
        leave_one_out: cross_validation("recording", rows.len(), rows, |e| {
            e.leave_one_out.as_ref()
        }),
        leave_group_out: cross_validation("group", groups, rows, |e| e.leave_group_out.as_ref()),
        warnings: Vec::new(),
    };
    out.warnings = study_warnings(rows, &out);
    out
}

fn study_warnings(rows: &[RecordingRow], s: &StudySummary) -> Vec<String> {
    let mut w = Vec::new();
    for r in rows {
        if let Some(e) = &r.error {
            w.push(format!("{} failed: {e}", r.recording));
        } else if !r.converged {
            w.push(format!(
                "{} did not converge ({}): it is left out of the mean S",
                r.recording,
                r.status.as_deref().unwrap_or("no fit")
            ));
        }
    }
    if s.converged == 1 {
        w.push("one recording converged: the study's S has no SD or interval".into());
    }
    if let (Some(m), Some(x)) = (s.sensitivity, &s.weighted) {
        let outside = s
            .sensitivity_ci95
            .is_some_and(|[lo, hi]| x.sensitivity < lo || x.sensitivity > hi);
        if outside {
            w.push(format!(
                "the weighted S {:.4} lies outside the mean's 95 % interval (mean {m:.4}): a few \
                 recordings with many targets pull it; the mean treats recordings alike",
                x.sensitivity
            ));
        }
        if x.recordings > 1 && x.i2_pct > SUBSTANTIAL_I2_PCT {
            w.push(format!(
                "the recordings' S differ beyond their own intervals (I² = {:.0} %): the \
                 weighted S's interval is too narrow; quote the mean's, over recordings",
                x.i2_pct
            ));
        }
    }
    for cv in [&s.leave_one_out, &s.leave_group_out].into_iter().flatten() {
        if cv.rms_change_pct > 0.0 {
            w.push(format!(
                "left out one {} at a time, the recordings are reconstructed worse at the \
                 others' S than at S = 1 ({:.2} → {:.2} cm RMS): this calibration does not \
                 carry over",
                cv.left_out,
                cv.at_one.rms_error_m * 100.0,
                cv.calibrated.rms_error_m * 100.0
            ));
        }
    }
    w
}

/// The study's report from both passes' rows at every rate.
pub fn assemble(
    study: &str,
    options: &StudyOptions,
    rates: Vec<(Option<f64>, Vec<RecordingRow>)>,
) -> StudyFit {
    let n = rates.first().map_or(0, |r| r.1.len());
    StudyFit {
        schema: schema::STUDY_FIT,
        study: study.to_string(),
        method: options.fit.method,
        scaled_axes: options.fit.gait.scaled_axes,
        bracket: [options.fit.bracket.0, options.fit.bracket.1],
        min_converged: options.min_converged.unwrap_or(n),
        rates: rates
            .into_iter()
            .map(|(rate_hz, recordings)| StudyAtRate {
                rate_hz,
                study: summarize(&recordings),
                recordings,
            })
            .collect(),
    }
}

impl StudyFit {
    /// An error unless, at every rate, at least `min_converged` recordings converged: the
    /// command line exits with 1 then.
    pub fn ensure_converged(&self) -> Result<()> {
        let short: Vec<String> = self
            .rates
            .iter()
            .filter(|r| r.study.converged < self.min_converged.max(1))
            .map(|r| {
                let at = r
                    .rate_hz
                    .map_or(String::new(), |h| format!(" at {h} Hz", h = Num(h)));
                format!(
                    "{} of {} recordings converged{at}, fewer than the {} required",
                    r.study.converged, r.study.recordings, self.min_converged
                )
            })
            .collect();
        if short.is_empty() {
            Ok(())
        } else {
            Err(Error::FitFailed(short.join("; ")))
        }
    }

    /// The report as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The study's S to save with the IMU's calibration: one rate, every converged recording
    /// read through the same columns at the same rate (within [`RATE_TOLERANCE`]).
    pub fn in_use(&self) -> Result<InUseSensitivity> {
        let [at] = self.rates.as_slice() else {
            return Err(Error::invalid(
                "an in-use sensitivity is saved from a study at one rate, not several",
            ));
        };
        let s = &at.study;
        let sensitivity = s.sensitivity.ok_or_else(|| {
            Error::FitFailed("no recording converged: there is no sensitivity to save".into())
        })?;
        let converged: Vec<&RecordingRow> = at.recordings.iter().filter(|r| r.converged).collect();
        let columns = converged[0].columns.clone().unwrap_or_default();
        if let Some(r) = converged
            .iter()
            .find(|r| r.columns.as_deref() != Some(&columns))
        {
            return Err(Error::invalid(format!(
                "{} is read through other columns than {}: one in-use sensitivity holds for \
                 one IMU read one way",
                r.recording, converged[0].recording
            )));
        }
        let rates: Vec<f64> = converged.iter().filter_map(|r| r.rate_hz).collect();
        let rate_hz = mean(&rates);
        if let Some(r) = converged.iter().find(|r| {
            r.rate_hz
                .is_some_and(|h| (h / rate_hz - 1.0).abs() > RATE_TOLERANCE)
        }) {
            return Err(Error::invalid(format!(
                "{} is at {:.1} Hz, away from the study's {rate_hz:.1} Hz: S depends on the \
                 rate; fit the study at one rate",
                r.recording,
                r.rate_hz.unwrap_or_default()
            )));
        }
        Ok(InUseSensitivity {
            sensitivity,
            sensitivity_sd: s.sensitivity_sd,
            sensitivity_ci95: s.sensitivity_ci95,
            scaled_axes: self.scaled_axes,
            method: self.method,
            rate_hz,
            columns,
            study: self.study.clone(),
            recordings: s.recordings,
            converged: s.converged,
            date: today_utc(),
        })
    }
}
