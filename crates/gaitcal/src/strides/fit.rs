//! The in-use fit of a recording over its targets.

use crate::hint::Hint;
use serde::Serialize;

use super::targets::whole_recording_target;
use super::windows::{
    TargetWindows, independent_evidence, numbered, off_stance_warning, redundant_targets,
    target_windows,
};
use super::{Gait, GaitOptions, GaitPlan, Method, ScaledAxes, VelocityError, WindowTarget};
use crate::error::{Error, Num, Result};
use crate::optimize::{FminboundOptions, Status, fminbound};
use crate::recording::Recording;
use crate::schema;
use crate::sensitivity::FitStatus;
use crate::sensitivity::{MIN_INFORMATION_M, central_slope, check_bracket, information_warning};
use crate::stats::{mean_abs, mean_sd, t975};

/// One target's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TargetResult {
    /// The target.
    pub target: WindowTarget,
    /// The anchors used (s).
    pub window_s: [f64; 2],
    /// Strides chained.
    pub strides: usize,
    /// Estimated horizontal displacement at the fitted S (m).
    pub dx_m: f64,
    /// Estimated vertical displacement at the fitted S (m).
    pub dz_m: f64,
    /// Estimated − known horizontal (m).
    pub error_dx_m: Option<f64>,
    /// Estimated − known vertical (m).
    pub error_dz_m: Option<f64>,
}

/// The in-use fit of one recording over its targets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingFit {
    /// The schema tag.
    pub schema: &'static str,
    /// The recording.
    pub path: String,
    /// The method.
    pub method: Method,
    /// The axes a 3-D sensitivity scales.
    pub scaled_axes: ScaledAxes,
    /// The 3-D velocity error removed ([`GaitPlan::velocity_error`]).
    pub velocity_error: VelocityError,
    /// The bracket searched.
    pub bracket: [f64; 2],
    /// The sensitivity (recorded/true rate) that minimises the summed squared error.
    pub sensitivity: f64,
    /// The search status.
    pub status: FitStatus,
    /// True when converged inside the bracket.
    pub converged: bool,
    /// The standard error of S from the scatter of the targets (linearised least squares);
    /// None with a single known component.
    pub sensitivity_se: Option<f64>,
    /// The Student-t 95 % interval of S from that standard error.
    pub sensitivity_ci95: Option<[f64; 2]>,
    /// The stretches of recording the target windows cover, cut at every window's ends: as
    /// many as the targets when no two windows share a stride.
    pub independent_stretches: usize,
    /// The known components the interval counts: per component (dx, dz), the fewer of its
    /// targets and the stretches they cover (the known components when no windows overlap).
    pub independent_components: usize,
    /// d(Σ known components of the displacement)/dS at the solution (m per unit).
    pub slope_m_per_unit: f64,
    /// The RMS error over all known components at the solution (m).
    pub rms_error_m: f64,
    /// Mean and SD of the horizontal errors (m), and their mean absolute value.
    pub error_dx_mean_m: Option<f64>,
    /// SD of the horizontal errors (m).
    pub error_dx_sd_m: Option<f64>,
    /// Mean absolute horizontal error (m).
    pub error_dx_mae_m: Option<f64>,
    /// Mean vertical error (m).
    pub error_dz_mean_m: Option<f64>,
    /// SD of the vertical errors (m).
    pub error_dz_sd_m: Option<f64>,
    /// Per-target results.
    pub targets: Vec<TargetResult>,
    /// The coarse scan of the bracket before the search: [S, RMS error (m)] at 21 points.
    pub scan: Vec<[f64; 2]>,
    /// The targets at an in-use sensitivity saved earlier, when one was given
    /// ([`RecordingFitOptions::in_use_sensitivity`]).
    pub in_use: Option<InUseCheck>,
    /// Anything to know.
    pub warnings: Vec<String>,
}

/// How an in-use sensitivity saved earlier (a study's) reconstructs this recording's targets,
/// beside the recorded rate (S = 1) and this recording's own fit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InUseCheck {
    /// The in-use sensitivity.
    pub sensitivity: f64,
    /// Where it came from (the study and its date).
    pub source: Option<String>,
    /// The RMS error over all known components at it (m).
    pub rms_error_m: f64,
    /// The RMS error at S = 1 (m).
    pub rms_error_at_one_m: f64,
    /// This recording's fitted S over the in-use one, less 1: how far the gyroscope has moved
    /// since (or how far this recording is from the study's).
    pub drift: f64,
}

/// The bracket of S a recording is fitted in by default: ±20 % of the recorded rate, the
/// tolerance of a MEMS gyroscope's sensitivity (and of the paper's ENC-03J).
pub const DEFAULT_RECORDING_BRACKET: (f64, f64) = (0.8, 1.2);

/// How a recording is calibrated: the stride pipeline, the method, the bracket and the
/// whole-recording targets added to the targets given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordingFitOptions {
    /// The stride pipeline.
    pub gait: GaitOptions,
    /// The stride reconstruction.
    pub method: Method,
    /// The bracket of S.
    pub bracket: (f64, f64),
    /// The known vertical displacement from the first stance to the last (m).
    pub total_height_m: Option<f64>,
    /// The known distance walked, summed over strides (m).
    pub total_distance_m: Option<f64>,
    /// An in-use sensitivity saved earlier, to check on these targets ([`InUseCheck`]).
    pub in_use_sensitivity: Option<f64>,
}

impl Default for RecordingFitOptions {
    fn default() -> Self {
        Self {
            gait: GaitOptions::default(),
            method: Method::Spatial,
            bracket: DEFAULT_RECORDING_BRACKET,
            total_height_m: None,
            total_distance_m: None,
            in_use_sensitivity: None,
        }
    }
}

impl RecordingFitOptions {
    /// Refuses what no recording could be fitted with: a bracket outside 0 < lo < hi (and
    /// within a factor of 10 of 1), a total that is not finite, the gait options' faults.
    pub fn validate(&self) -> Result<()> {
        check_recording_bracket(self.bracket)?;
        for (total, what) in [
            (self.total_distance_m, Hint::TotalDistance),
            (self.total_height_m, Hint::TotalHeight),
        ] {
            if let Some(v) = total.filter(|v| !v.is_finite()) {
                return Err(Error::invalid(format!(
                    "the total ({what}) must be a finite displacement in metres, not {}",
                    Num(v)
                )));
            }
        }
        self.gait.validate()
    }
}

/// The in-use calibration of a six-axis recording: its stances and strides, the targets given
/// plus the whole-recording target of `total_height_m` / `total_distance_m`, and the fit of S
/// over all of them ([`fit_recording`]).
pub fn calibrate_recording(
    recording: &Recording,
    targets: &[WindowTarget],
    options: &RecordingFitOptions,
) -> Result<RecordingFit> {
    let gait = Gait::new(recording, &options.gait)?;
    let targets = recording_targets(
        &gait,
        targets,
        options.total_distance_m,
        options.total_height_m,
    )?;
    let mut fit = fit_recording(&gait, &targets, options.method, options.bracket)?;
    if let Some(s) = options.in_use_sensitivity {
        let rms_at = |s: f64| -> Result<f64> {
            let r = evaluate_targets(&gait, &targets, options.method, s)?;
            let e: Vec<f64> = r
                .iter()
                .flat_map(|t| t.error_dx_m.into_iter().chain(t.error_dz_m))
                .collect();
            Ok((e.iter().map(|v| v * v).sum::<f64>() / e.len().max(1) as f64).sqrt())
        };
        fit.in_use = Some(InUseCheck {
            sensitivity: s,
            source: None,
            rms_error_m: rms_at(s)?,
            rms_error_at_one_m: rms_at(1.0)?,
            drift: fit.sensitivity / s - 1.0,
        });
    }
    Ok(fit)
}

/// The targets given plus the whole-recording target of a known distance walked and height
/// climbed, when known; an error when nothing is known.
pub fn recording_targets(
    gait: &Gait,
    targets: &[WindowTarget],
    total_distance_m: Option<f64>,
    total_height_m: Option<f64>,
) -> Result<Vec<WindowTarget>> {
    let mut targets = targets.to_vec();
    if total_height_m.is_some() || total_distance_m.is_some() {
        targets.push(whole_recording_target(
            gait,
            total_distance_m,
            total_height_m,
        ));
    }
    if targets.is_empty() {
        return Err(Error::invalid(
            "a six-axis recording needs targets (a targets file), a total height or a total \
             distance to fit",
        ));
    }
    Ok(targets)
}

impl RecordingFit {
    /// An error unless the search converged: the command line exits with 1 then.
    pub fn ensure_converged(&self) -> Result<()> {
        if self.converged {
            Ok(())
        } else {
            Err(Error::FitFailed(self.warnings.join("; ")))
        }
    }
}

/// Every target's displacement and error at sensitivity `s`, in target order.
fn target_results(
    gait: &GaitPlan,
    tw: &TargetWindows,
    targets: &[WindowTarget],
    s: f64,
) -> Vec<TargetResult> {
    let at = tw.strides_at(s, gait.scale(s));
    targets
        .iter()
        .zip(&tw.windows)
        .enumerate()
        .map(|(j, (t, w))| {
            let (h, v) = tw.chain_displacement(j, &at, t.horizontal);
            TargetResult {
                target: *t,
                window_s: [gait.time_s(w[0]), gait.time_s(w[1])],
                strides: tw.chains[j].len(),
                dx_m: h,
                dz_m: v,
                error_dx_m: t.dx_m.map(|x| h - x),
                error_dz_m: t.dz_m.map(|z| v - z),
            }
        })
        .collect()
}

/// The targets' displacements and errors at a given sensitivity (recorded/true rate), without
/// a fit: how far the reconstruction is from what is known, at the recorded S (1) or at a
/// calibrated one.
pub fn evaluate_targets(
    gait: &Gait,
    targets: &[WindowTarget],
    method: Method,
    sensitivity: f64,
) -> Result<Vec<TargetResult>> {
    crate::error::ensure_positive("sensitivity", sensitivity)?;
    let tw = target_windows(gait, targets, method)?;
    Ok(target_results(gait, &tw, targets, sensitivity))
}

/// The widest bracket of a recording's S (recorded/true rate).
pub const MIN_RECORDING_S: f64 = 0.1;
/// See [`MIN_RECORDING_S`].
pub const MAX_RECORDING_S: f64 = 10.0;

/// Points of the coarse scan of the bracket before the search.
const SCAN_POINTS: usize = 21;

/// What a coarse scan of the bracket shows.
struct Scan {
    /// The sub-bracket around the scan's lowest point, where the search runs.
    basin: (f64, f64),
    /// True when the lowest point is inside the bracket (not one of its ends).
    interior: bool,
    /// The local minima of the scanned cost (S).
    minima: Vec<f64>,
    /// False when every known component's error keeps one sign over the whole bracket: no S
    /// reaches any target.
    reachable: bool,
    /// [S, RMS error] at every point scanned.
    points: Vec<[f64; 2]>,
}

/// Scans the summed squared error and every component's error at [`SCAN_POINTS`] sensitivities across
/// the bracket. Brent's minimiser finds one local minimum; the summed path length of a
/// whole-recording target can have several in a ±20 % bracket, and a target no S reaches has a
/// minimum that is not a solution.
fn scan_bracket(bracket: (f64, f64), errors: &dyn Fn(f64) -> Vec<f64>) -> Scan {
    let (lo, hi) = bracket;
    let grid: Vec<f64> = (0..SCAN_POINTS)
        .map(|k| lo + (hi - lo) * k as f64 / (SCAN_POINTS - 1) as f64)
        .collect();
    let scanned: Vec<Vec<f64>> = grid.iter().map(|&s| errors(s)).collect();
    let cost: Vec<f64> = scanned
        .iter()
        .map(|e| e.iter().map(|v| v * v).sum::<f64>())
        .collect();
    let n = grid.len();
    let minima: Vec<f64> = (0..n)
        .filter(|&k| (k == 0 || cost[k] < cost[k - 1]) && (k == n - 1 || cost[k] <= cost[k + 1]))
        .map(|k| grid[k])
        .collect();
    let best = (0..n)
        .min_by(|&a, &b| cost[a].total_cmp(&cost[b]))
        .unwrap_or(0);
    // Reachable when some known component's error changes sign over the bracket: a fit of
    // many targets is a compromise, but one that no S moves through zero is no answer.
    let components = scanned.first().map_or(0, Vec::len);
    let reachable = (0..components)
        .any(|c| scanned.iter().any(|e| e[c] >= 0.0) && scanned.iter().any(|e| e[c] <= 0.0));
    Scan {
        basin: (grid[best.saturating_sub(1)], grid[(best + 1).min(n - 1)]),
        interior: best != 0 && best != n - 1,
        minima,
        reachable,
        points: grid
            .iter()
            .zip(&cost)
            .map(|(&s, &c)| [s, (c / components.max(1) as f64).sqrt()])
            .collect(),
    }
}

/// The in-use fit of a recording: the sensitivity S (recorded/true rate) that minimises the
/// summed squared error of every known component of every target (one S for the recording),
/// by bounded Brent minimisation over `bracket`.
pub fn fit_recording(
    gait: &Gait,
    targets: &[WindowTarget],
    method: Method,
    bracket: (f64, f64),
) -> Result<RecordingFit> {
    check_fit(targets, bracket)?;
    let tw = target_windows(gait, targets, method)?;
    fit_windows(gait, &tw, targets, bracket)
}

/// Why a fit to one target has no interval, and what its error does to S: one known value
/// shows no scatter of errors to estimate one from (the strides' own scatter is the walk's,
/// not the errors'), so S is as good as the target, by the slope. Names the span the target
/// covers, which is what the known value must be measured over.
fn one_target_warning(r: &TargetResult, slope: f64) -> String {
    let [t0, t1] = r.window_s;
    let per_cm = 0.01 / slope.abs();
    format!(
        "one target carries the whole fit ({t0:.3}–{t1:.3} s, stance to stance: the known \
         value must be measured over that span), so the recording shows no scatter of errors \
         and S has no interval: S is as good as the target, each cm it is off moving S by \
         {per_cm:.4}; fit more targets (a targets file) for an interval"
    )
}

/// An error unless there are targets and the bracket is one a recording's S can lie in.
pub(super) fn check_fit(targets: &[WindowTarget], bracket: (f64, f64)) -> Result<()> {
    if targets.is_empty() {
        return Err(Error::invalid("no targets to fit"));
    }
    check_recording_bracket(bracket)
}

/// Refuses a bracket of S that is not 0 < lo < hi within [`MIN_RECORDING_S`],
/// [`MAX_RECORDING_S`].
fn check_recording_bracket(bracket: (f64, f64)) -> Result<()> {
    check_bracket(bracket)?;
    let (lo, hi) = bracket;
    // S is recorded/true rate: a gyroscope off by more than a factor of 10 is not one a
    // displacement fit can identify (the slope at the answer is nil), but a wrong unit.
    if lo < MIN_RECORDING_S || hi > MAX_RECORDING_S {
        return Err(Error::invalid(format!(
            "the bracket [{lo}, {hi}] must lie within [{MIN_RECORDING_S}, {MAX_RECORDING_S}]: S \
             is recorded/true rate, near 1 for a gyroscope in its stated unit ({})",
            Hint::Bracket,
            lo = Num(lo),
            hi = Num(hi)
        )));
    }
    Ok(())
}

/// [`fit_recording`] over target windows already prepared; `gait` gives the times, the axes
/// S scales and the recording's warnings.
pub(super) fn fit_windows(
    gait: &GaitPlan,
    tw: &TargetWindows,
    targets: &[WindowTarget],
    bracket: (f64, f64),
) -> Result<RecordingFit> {
    let method = tw.method;
    let (lo, hi) = bracket;
    // A target that others tile adds no evidence: it is left out of the fit (and said).
    let redundant = redundant_targets(&gait.windows_by_stance(&tw.windows), targets);
    let fitted: Vec<usize> = (0..targets.len())
        .filter(|&j| redundant[j].is_none())
        .collect();
    let windows: Vec<[usize; 2]> = fitted.iter().map(|&j| tw.windows[j]).collect();
    let kept: Vec<WindowTarget> = fitted.iter().map(|&j| targets[j]).collect();
    let overlapping = (1..windows.len())
        .filter(|&j| {
            windows[..j]
                .iter()
                .any(|v| v[0] < windows[j][1] && windows[j][0] < v[1])
        })
        .count();
    // Every fitted component at S, in target order, and its error.
    let components = |s: f64| {
        let at = tw.strides_at(s, gait.scale(s));
        let mut out = Vec::with_capacity(2 * fitted.len());
        for &j in &fitted {
            let t = &targets[j];
            let (h, v) = tw.chain_displacement(j, &at, t.horizontal);
            out.extend(t.dx_m.map(|x| (h, x)));
            out.extend(t.dz_m.map(|z| (v, z)));
        }
        out
    };
    let errors = |s: f64| -> Vec<f64> {
        components(s)
            .iter()
            .map(|(got, known)| got - known)
            .collect()
    };
    let cost = |s: f64| errors(s).iter().map(|e| e * e).sum::<f64>();
    let scan = scan_bracket(bracket, &errors);
    let solution = fminbound(
        cost,
        scan.basin.0,
        scan.basin.1,
        FminboundOptions {
            xatol: 1e-6,
            ..FminboundOptions::default()
        },
    )?;
    let s = solution.x;
    // The slope and the standard error.
    let jacobian = central_slope(s, |s| components(s).iter().map(|(got, _)| *got).collect());
    let slope: f64 = jacobian.iter().sum();
    let results = target_results(gait, tw, targets, s);
    let fitted_results = || fitted.iter().map(|&j| &results[j]);
    let ex: Vec<f64> = fitted_results().filter_map(|r| r.error_dx_m).collect();
    let ez: Vec<f64> = fitted_results().filter_map(|r| r.error_dz_m).collect();
    let count = ex.len() + ez.len();
    // One parameter, linearised least squares: SE² = (Σr²/(m − 1)) / ΣJ², m the number of
    // known components. It reflects the scatter of the targets about the model only.
    // Overlapping windows share strides, so their errors are not independent: the evidence is
    // counted at most once per stretch of recording the windows cover (`independent_evidence`),
    // the SE widened by √(m/m_eff) and the t quantile taken at m_eff − 1 degrees of freedom.
    let (independent_stretches, evidence) = independent_evidence(&windows, &kept);
    let jj: f64 = jacobian.iter().map(|j| j * j).sum();
    let sensitivity_se = (evidence > 1 && jj > 0.0)
        .then(|| {
            (solution.fx / (count - 1) as f64 / jj).sqrt() * (count as f64 / evidence as f64).sqrt()
        })
        .filter(|v| v.is_finite());
    let sensitivity_ci95 = sensitivity_se
        .zip(t975(evidence.saturating_sub(1)))
        .map(|(se, t)| [s - t * se, s + t * se]);
    let ((mx, sx), ax) = (mean_sd(&ex), mean_abs(&ex));
    let (mz, sz) = mean_sd(&ez);
    // The bracket's edge is the fit's only when the scan's lowest point is the bracket's end.
    let status = match solution.status {
        _ if !scan.reachable => FitStatus::Unreachable,
        Status::OnBoundary if scan.basin != (lo, hi) && scan.interior => Status::Converged.into(),
        other => other.into(),
    };
    let converged = status == Status::Converged;
    let mut warnings = Vec::new();
    if status == FitStatus::Unreachable {
        warnings.push(format!(
            "the targets are unreachable: no S in [{lo}, {hi}] brings any of their errors to \
             zero (each keeps one sign over the bracket); the closest, S = {s:.4}, leaves {:.2} \
             cm RMS",
            (solution.fx / count.max(1) as f64).sqrt() * 100.0,
            lo = Num(lo),
            hi = Num(hi)
        ));
        // A known height of the wrong sign: a descent given as a rise, or the reverse.
        if let Some(r) = results.iter().find(|r| {
            r.target
                .dz_m
                .is_some_and(|known| known * r.dz_m < 0.0 && r.dz_m.abs() > 0.1 * known.abs())
        }) {
            let known = r.target.dz_m.unwrap_or_default();
            let way = |dz: f64| if dz < 0.0 { "descends" } else { "climbs" };
            let (goes, est, wants, want, [t0, t1]) = (
                way(r.dz_m),
                r.dz_m.abs(),
                way(known),
                known.abs(),
                r.window_s,
            );
            let flipped = -known;
            warnings.push(format!(
                "the recording {goes} by {est:.3} m over {t0:.3}–{t1:.3} s where the target \
                 {wants} by {want:.3} m: a climb's known height is positive, a descent's \
                 negative: if it {goes} by {want:.3} m, give {} (or dz_m in a targets file)",
                Hint::TotalHeight.with(format!("{flipped:.3}"))
            ));
        }
    } else if !converged {
        warnings.push(format!(
            "the search ended {} in [{lo}, {hi}]: widen the bracket",
            status.as_str(),
            lo = Num(lo),
            hi = Num(hi)
        ));
    }
    if scan.minima.len() > 1 {
        warnings.push(format!(
            "the error has {} local minima in the bracket (near S = {}): the lowest is reported",
            scan.minima.len(),
            scan.minima
                .iter()
                .map(|m| format!("{m:.3}"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    let what = match fitted.len() {
        1 => "the target".to_string(),
        n => format!("the {n} targets together"),
    };
    warnings.extend(information_warning(
        &what,
        slope,
        s,
        MIN_INFORMATION_M * fitted.len() as f64,
        "m",
    ));
    if let [j] = fitted[..] {
        warnings.push(one_target_warning(&results[j], slope));
    }
    if overlapping > 0 {
        warnings.push(format!(
            "{overlapping} of the {} targets overlap others: their errors share strides, so \
             the interval of S counts {evidence} independent of the {count} known components",
            fitted.len()
        ));
    }
    for (j, tiles) in redundant.iter().enumerate() {
        if let Some(tiles) = tiles {
            let r = &results[j];
            warnings.push(format!(
                "target {} ({:.3}–{:.3} s) spans exactly the strides of targets {}: its error is \
                 theirs summed, so it adds no evidence of its own and is left out of the fit \
                 and of the interval of S (its error at S is still reported)",
                j + 1,
                r.window_s[0],
                r.window_s[1],
                numbered(tiles)
            ));
        }
    }
    warnings.extend(off_stance_warning(gait, &tw.windows));
    warnings.extend(gait.warnings().iter().cloned());
    warnings.extend(gait.gravity_check().warning);
    Ok(RecordingFit {
        schema: schema::RECORDING_FIT,
        path: gait.name.clone(),
        method,
        scaled_axes: gait.options.scaled_axes,
        velocity_error: gait.velocity_error(),
        bracket: [lo, hi],
        sensitivity: s,
        status,
        converged,
        sensitivity_se,
        sensitivity_ci95,
        independent_stretches,
        independent_components: evidence,
        slope_m_per_unit: slope,
        rms_error_m: (solution.fx / count.max(1) as f64).sqrt(),
        error_dx_mean_m: mx,
        error_dx_sd_m: sx,
        error_dx_mae_m: ax,
        error_dz_mean_m: mz,
        error_dz_sd_m: sz,
        targets: results,
        scan: scan.points,
        in_use: None,
        warnings,
    })
}

#[cfg(all(test, feature = "simulate"))]
#[path = "fit_tests.rs"]
mod tests;
