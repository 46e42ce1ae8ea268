//! The fit report `gaitcal.fit.v1`: per trial, per rate (the paper's Table 2) and the whole.

use crate::hint::Hint;
use serde::Serialize;

use super::objective::Target;
use crate::error::{Error, Num, Result};
use crate::optimize::{Solution, Status};
use crate::sensitivity::FitStatus;
use crate::sensitivity::{
    MIN_INFORMATION_M, MIN_INFORMATION_MPS, central_slope, information_warning,
};
use crate::stats::{mean_sd, t975};
use crate::strapdown::{Displacement, Kernel, Strapdown};
use crate::trial::PreparedTrial;

/// The end point of a reconstruction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DisplacementReport {
    /// Horizontal (m).
    pub dx_m: f64,
    /// Vertical (m).
    pub dz_m: f64,
}

/// One trial's result at one rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialFit {
    /// The trial (its path when read from a file).
    pub path: String,
    /// The sensitivity found for this trial.
    pub sensitivity: f64,
    /// How the search ended (`converged`, `on_boundary`, `stopped_early`, ...).
    pub status: FitStatus,
    /// True when the search converged inside the bracket (or stopped early by request).
    pub converged: bool,
    /// Strapdown passes the search used.
    pub evaluations: usize,
    /// Estimated − true displacement (m) at the rate's mean sensitivity: the vertical one for
    /// height targets (Table 2), the horizontal one for a distance target; null for zero
    /// velocity.
    pub error_m: Option<f64>,
    /// Vertical error at the mean sensitivity (m), with a height target.
    pub error_dz_m: Option<f64>,
    /// Horizontal error at the mean sensitivity (m), with a distance target.
    pub error_dx_m: Option<f64>,
    /// The residual at this trial's own sensitivity: m for displacements, m/s for zero velocity
    /// (the Euclidean norm for two-component objectives).
    pub residual: f64,
    /// d(displacement)/dS at the solution (m per sensitivity unit): signed for one target, the
    /// norm of (d dz/dS, d dx/dS) for height + distance; null for zero velocity.
    pub slope_m_per_unit: Option<f64>,
    /// |d v_end/dS| at the solution ((m/s) per unit), for zero velocity.
    pub slope_mps_per_unit: Option<f64>,
    /// The change of S that moves the target by 1 cm (or 1 cm/s): the implied uncertainty of S
    /// per centimetre of displacement error.
    pub sensitivity_per_cm: Option<f64>,
    /// The reconstructed displacement at this trial's sensitivity.
    pub displacement: DisplacementReport,
    /// The initial pitch from gravity (deg).
    pub theta0_deg: f64,
    /// The integration window (s from the trial's start).
    pub motion_s: [f64; 2],
    /// Anything to know about this trial.
    pub warnings: Vec<String>,
}

/// All trials at one rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RateFit {
    /// The processing rate (Hz).
    pub rate_hz: f64,
    /// The decimation factor from the trials' native rate.
    pub decimation: usize,
    /// Trials fitted.
    pub n_trials: usize,
    /// Trials whose search converged (these make the statistics).
    pub n_converged: usize,
    /// Mean sensitivity over converged trials; null when none converged.
    pub sensitivity: Option<f64>,
    /// Sample SD of the sensitivities (n − 1); null for fewer than two.
    pub sensitivity_sd: Option<f64>,
    /// 95 % confidence interval of the mean (Student t, n − 1 degrees of freedom).
    pub sensitivity_ci95: Option<[f64; 2]>,
    /// The SD of S that the trial-to-trial error scatter implies through the mean slope,
    /// `error_sd_m / |slope|`: compare it with `sensitivity_sd`.
    pub sensitivity_sd_implied: Option<f64>,
    /// Mean estimation error at the mean sensitivity (m), the paper's Table 2.
    pub error_mean_m: Option<f64>,
    /// SD of the estimation error at the mean sensitivity (m).
    pub error_sd_m: Option<f64>,
    /// Mean horizontal error (m), for height + distance.
    pub error_dx_mean_m: Option<f64>,
    /// SD of the horizontal error (m), for height + distance.
    pub error_dx_sd_m: Option<f64>,
    /// True when the paper's early stop ended the searches.
    pub stopped_early: bool,
    /// Per-trial results.
    pub trials: Vec<TrialFit>,
    /// Anything to know about this rate.
    pub warnings: Vec<String>,
    /// Displacement against S for each trial, when [`FitOptions::curve_points`](super::FitOptions::curve_points) asks for it.
    #[serde(skip)]
    pub curves: Vec<SensitivityCurve>,
}

/// A trial's reconstructed displacement over a grid of sensitivities.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityCurve {
    /// The trial.
    pub path: String,
    /// The sensitivities.
    pub sensitivity: Vec<f64>,
    /// Horizontal displacement at each (m).
    pub dx_m: Vec<f64>,
    /// Vertical displacement at each (m).
    pub dz_m: Vec<f64>,
    /// |terminal velocity| before drift correction at each (m/s).
    pub v_end_mps: Vec<f64>,
}

/// Samples the displacement of one trial at `points` sensitivities spread over `bracket`.
pub fn sensitivity_curve(
    path: &str,
    strapdown: &Strapdown,
    bracket: (f64, f64),
    points: usize,
) -> SensitivityCurve {
    let n = points.max(2);
    let sensitivity: Vec<f64> = (0..n)
        .map(|i| bracket.0 + (bracket.1 - bracket.0) * i as f64 / (n - 1) as f64)
        .collect();
    let d: Vec<Displacement> = sensitivity
        .iter()
        .map(|&s| strapdown.displacement(s))
        .collect();
    SensitivityCurve {
        path: path.to_string(),
        dx_m: d.iter().map(|d| d.dx_m).collect(),
        dz_m: d.iter().map(|d| d.dz_m).collect(),
        v_end_mps: d.iter().map(|d| d.vx_end_mps.hypot(d.vz_end_mps)).collect(),
        sensitivity,
    }
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportOptions {
    /// Low-pass cut-off (Hz).
    pub cutoff_hz: f64,
    /// `scipy` or `matlab`.
    pub padding: String,
    /// `linear` or `none`.
    pub drift: String,
    /// The early-stop tolerance (m), when used.
    pub stop_at_error_m: Option<f64>,
    /// The fewest trials that must converge at every rate; None: all of them.
    pub min_converged: Option<usize>,
    /// Gravity (m/s²).
    pub g0: f64,
}

/// The whole in-use fit: `gaitcal.fit.v1` (docs/formats.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    /// Always [`schema::FIT`](crate::schema::FIT).
    pub schema: &'static str,
    /// The unit of every sensitivity in the report.
    pub sensitivity_unit: &'static str,
    /// The nominal sensitivity (centre of the default bracket).
    pub nominal_sensitivity: f64,
    /// The search bracket.
    pub bracket: [f64; 2],
    /// The target.
    pub target: Target,
    /// The options.
    pub options: ReportOptions,
    /// One entry per rate.
    pub rates: Vec<RateFit>,
    /// Report-wide warnings.
    pub warnings: Vec<String>,
}

impl FitReport {
    /// The report as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// An error, with a one-line reason, unless at every rate at least `min_converged` trials
    /// (by default all) converged and the mean S is inside the bracket, not on its edge: the
    /// command line exits with 1 then, and Python raises `FitError`. A mean over the few trials
    /// that happened to converge inside a bracket that holds the others' optimum is no answer.
    pub fn ensure_converged(&self) -> Result<()> {
        let [lo, hi] = self.bracket;
        let edge = 1e-3 * (hi - lo);
        let failed: Vec<String> = self
            .rates
            .iter()
            .filter_map(|r| {
                let need = self.options.min_converged.unwrap_or(r.n_trials).max(1);
                match r.sensitivity {
                    None => Some(format!("at {} Hz no trial converged", Num(r.rate_hz))),
                    Some(_) if r.n_converged < need => Some(format!(
                        "at {} Hz {} of {} {} converged ({} needed; {} sets how many)",
                        Num(r.rate_hz),
                        r.n_converged,
                        r.n_trials,
                        plural(r.n_trials, "trial", "trials"),
                        need,
                        Hint::MinConverged
                    )),
                    Some(s) if s - lo < edge || hi - s < edge => Some(format!(
                        "at {} Hz the mean S {s:.4} is on the edge of the bracket",
                        r.rate_hz
                    )),
                    Some(_) => None,
                }
            })
            .collect();
        if failed.is_empty() {
            Ok(())
        } else {
            Err(Error::FitFailed(format!(
                "{}; the optimum may lie outside the bracket [{lo}, {hi}]: widen it ({})",
                failed.join("; "),
                Hint::Bracket,
                lo = Num(lo),
                hi = Num(hi),
            )))
        }
    }

    /// Every warning of the report, one line each, with the same warning of several trials
    /// or rates grouped: "6 trials × 4 rates: too little information: … by only 0.25–0.41 mm
    /// …", the numbers that differ shown as their range.
    pub fn warning_lines(&self) -> Vec<String> {
        let mut lines = self.warnings.clone();
        let mut groups: Vec<WarningGroup> = Vec::new();
        for rate in &self.rates {
            for w in &rate.warnings {
                lines.push(format!("{} Hz: {w}", rate.rate_hz));
            }
            for t in &rate.trials {
                for w in &t.warnings {
                    let (key, numbers) = template(w);
                    match groups.iter_mut().find(|g| g.key == key) {
                        Some(g) => g.add(rate.rate_hz, &t.path, w, numbers),
                        None => {
                            groups.push(WarningGroup::new(key, rate.rate_hz, &t.path, w, numbers))
                        }
                    }
                }
            }
        }
        lines.extend(groups.iter().map(WarningGroup::line));
        lines
    }
}

/// `one` or `many` by the count.
pub(crate) fn plural<'a>(n: usize, one: &'a str, many: &'a str) -> &'a str {
    if n == 1 { one } else { many }
}

/// A warning's text with every number replaced by `#`, and the numbers.
fn template(text: &str) -> (String, Vec<String>) {
    let (mut key, mut numbers, mut current) = (String::new(), Vec::new(), String::new());
    for c in text.chars() {
        if c.is_ascii_digit() || (c == '.' && !current.is_empty()) {
            current.push(c);
            continue;
        }
        if !current.is_empty() {
            key.push('#');
            numbers.push(std::mem::take(&mut current));
        }
        key.push(c);
    }
    if !current.is_empty() {
        key.push('#');
        numbers.push(current);
    }
    (key, numbers)
}

/// One warning over several trials and rates.
struct WarningGroup {
    key: String,
    rates: Vec<f64>,
    paths: Vec<String>,
    first: String,
    numbers: Vec<Vec<String>>,
}

impl WarningGroup {
    fn new(key: String, rate: f64, path: &str, text: &str, numbers: Vec<String>) -> Self {
        Self {
            key,
            rates: vec![rate],
            paths: vec![path.to_string()],
            first: text.to_string(),
            numbers: numbers.into_iter().map(|n| vec![n]).collect(),
        }
    }

    fn add(&mut self, rate: f64, path: &str, _text: &str, numbers: Vec<String>) {
        if !self.rates.contains(&rate) {
            self.rates.push(rate);
        }
        if !self.paths.iter().any(|p| p == path) {
            self.paths.push(path.to_string());
        }
        for (all, n) in self.numbers.iter_mut().zip(numbers) {
            all.push(n);
        }
    }

    fn line(&self) -> String {
        let count = self.numbers.first().map_or(1, Vec::len);
        if count == 1 {
            return format!("{} Hz, {}: {}", self.rates[0], self.paths[0], self.first);
        }
        let mut numbers = self.numbers.iter().map(|all| {
            let values: Vec<f64> = all.iter().filter_map(|v| v.parse().ok()).collect();
            let (lo, hi) = values
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                    (l.min(v), h.max(v))
                });
            let text = |v: f64| {
                all.iter()
                    .find(|t| t.parse::<f64>().ok() == Some(v))
                    .cloned()
            };
            match (text(lo), text(hi)) {
                (Some(a), Some(b)) if lo < hi => format!("{a}–{b}"),
                (Some(a), _) => a,
                _ => all[0].clone(),
            }
        });
        let text: String = self
            .key
            .chars()
            .map(|c| {
                if c == '#' {
                    numbers.next().unwrap_or_default()
                } else {
                    c.to_string()
                }
            })
            .collect();
        let who = match (self.paths.len(), self.rates.len()) {
            (1, 1) => format!("{} Hz, {}", self.rates[0], self.paths[0]),
            (1, r) => format!("{} × {r} rates", self.paths[0]),
            (p, 1) => format!("{p} trials at {} Hz", self.rates[0]),
            (p, r) => format!("{p} trials × {r} rates"),
        };
        format!("{who}: {text}")
    }
}

/// The mean sensitivity over the converged trials.
pub(crate) fn mean_sensitivity<'a>(trials: impl Iterator<Item = &'a TrialFit>) -> Option<f64> {
    let used: Vec<f64> = trials
        .filter(|t| t.converged)
        .map(|t| t.sensitivity)
        .collect();
    mean_sd(&used).0
}

/// How the searches of a rate ended together.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Ending {
    /// Each search to its own end.
    Searched,
    /// All stopped together at the paper's averaged-error criterion.
    StoppedEarly,
}

/// The statistics over trials of one rate (Table 2), given each trial's displacement at the
/// mean sensitivity (None when no trial converged).
pub(crate) fn summarize(
    rate_hz: f64,
    decimation: usize,
    objective: Target,
    mut trials: Vec<TrialFit>,
    at_mean: Option<Vec<(f64, f64)>>,
    ending: Ending,
    curves: Vec<SensitivityCurve>,
) -> RateFit {
    let used: Vec<f64> = trials
        .iter()
        .filter(|t| t.converged)
        .map(|t| t.sensitivity)
        .collect();
    let (mean_s, sd_s) = mean_sd(&used);
    let ci95 = match (mean_s, sd_s) {
        (Some(m), Some(sd)) => t975(used.len() - 1).map(|t| {
            let h = t * sd / (used.len() as f64).sqrt();
            [m - h, m + h]
        }),
        _ => None,
    };
    let mut warnings = Vec::new();
    if used.len() < trials.len() {
        warnings.push(format!(
            "{} of {} trials did not converge and are left out of the mean",
            trials.len() - used.len(),
            trials.len()
        ));
    }
    if used.len() == 1 {
        warnings.push("only one trial converged: no SD or confidence interval".into());
    }
    let (mut dz_err, mut dx_err) = (Vec::new(), Vec::new());
    if let Some(at_mean) = at_mean {
        for (t, (dx, dz)) in trials.iter_mut().zip(at_mean) {
            let (ez, ex) = match objective {
                Target::Height(h) => (Some(dz - h), None),
                Target::Distance(x) => (None, Some(dx - x)),
                Target::HeightDistance(h, x) => (Some(dz - h), Some(dx - x)),
                Target::ZeroVelocity => (None, None),
            };
            t.error_dz_m = ez;
            t.error_dx_m = ex;
            t.error_m = ez.or(ex);
            dz_err.extend(ez);
            dx_err.extend(ex);
        }
    }
    let primary = if dz_err.is_empty() { &dx_err } else { &dz_err };
    let (error_mean, error_sd) = mean_sd(primary);
    let (error_dx_mean, error_dx_sd) = if matches!(objective, Target::HeightDistance(..)) {
        mean_sd(&dx_err)
    } else {
        (None, None)
    };
    let slopes: Vec<f64> = trials
        .iter()
        .filter(|t| t.converged)
        .filter_map(|t| t.slope_m_per_unit.map(f64::abs))
        .collect();
    let implied = match (error_sd, mean_sd(&slopes).0) {
        (Some(e), Some(s)) if s > 0.0 && !matches!(objective, Target::HeightDistance(..)) => {
            Some(e / s)
        }
        _ => None,
    };
    RateFit {
        rate_hz,
        decimation,
        n_trials: trials.len(),
        n_converged: used.len(),
        sensitivity: mean_s,
        sensitivity_sd: sd_s,
        sensitivity_ci95: ci95,
        sensitivity_sd_implied: implied,
        error_mean_m: error_mean,
        error_sd_m: error_sd,
        error_dx_mean_m: error_dx_mean,
        error_dx_sd_m: error_dx_sd,
        stopped_early: ending == Ending::StoppedEarly,
        curves,
        trials,
        warnings,
    }
}

pub(crate) fn trial_fit(
    p: &PreparedTrial,
    sd: &Strapdown,
    objective: Target,
    solution: Solution,
    bracket: (f64, f64),
    kernel: Kernel,
) -> TrialFit {
    let s = solution.x;
    let d = sd.end_point(s, kernel);
    let r = objective.residual(&d);
    let residual = if objective.is_scalar() {
        r[0].abs()
    } else {
        r[0].hypot(r[1])
    };
    let grad = central_slope(s, |x| objective.tracked(&sd.end_point(x, kernel)).to_vec());
    let magnitude = grad[0].hypot(grad[1]);
    let (slope_m, slope_mps) = match objective {
        Target::Height(_) | Target::Distance(_) => (Some(grad[0]), None),
        Target::HeightDistance(..) => (Some(magnitude), None),
        Target::ZeroVelocity => (None, Some(magnitude)),
    };
    let mut warnings = p.warnings.clone();
    let mut status = FitStatus::from(solution.status);
    match solution.status {
        Status::Converged | Status::StoppedEarly => {}
        Status::OnBoundary => warnings.push(format!(
            "the best sensitivity {s:.6} lies on the edge of the bracket [{}, {}]: the optimum is \
             probably outside it; widen the bracket",
            bracket.0, bracket.1
        )),
        other => warnings.push(format!(
            "the search ended without converging ({})",
            other.as_str()
        )),
    }
    let (threshold, unit) = match objective {
        Target::ZeroVelocity => (MIN_INFORMATION_MPS, "m/s"),
        _ => (MIN_INFORMATION_M, "m"),
    };
    warnings.extend(information_warning(
        "the target",
        magnitude,
        s,
        threshold,
        unit,
    ));
    // A search that ended on an extremum of the displacement with the target not reached:
    // no S in the bracket is the answer (an early stop ends away from the target by design).
    if objective.is_scalar() && status == Status::Converged && residual > 1e-4 {
        status = FitStatus::Unreachable;
        warnings.push(format!(
            "the target is unreachable in the bracket: the closest is {:.1} mm off, at an \
             extremum of the displacement, so no S is identified",
            residual * 1000.0
        ));
    }
    let converged = status.is_success();
    let w = &p.motion.window;
    TrialFit {
        path: p.name.clone(),
        sensitivity: s,
        status,
        converged,
        evaluations: solution.evaluations,
        error_m: None,
        error_dz_m: None,
        error_dx_m: None,
        residual,
        slope_m_per_unit: slope_m,
        slope_mps_per_unit: slope_mps,
        sensitivity_per_cm: (magnitude > 0.0).then(|| 0.01 / magnitude),
        displacement: DisplacementReport {
            dx_m: d.dx_m,
            dz_m: d.dz_m,
        },
        theta0_deg: p.theta0_rad.to_degrees(),
        motion_s: [p.time_s(w.start), p.time_s(w.end - 1)],
        warnings,
    }
}
