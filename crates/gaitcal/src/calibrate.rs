//! In-use gyroscope calibration (paper §3.2, DESIGN.md §6–§7).
//!
//! For each trial and each rate, the sensitivity S is searched in a bracket so that the
//! reconstructed motion matches what is known of it:
//!
//! | objective | residual r(S) | solver |
//! |---|---|---|
//! | `height` (the paper's) | `dz(S) − h` | `brentq` when r changes sign over the bracket, else `fminbound` on r² |
//! | `distance` | `dx(S) − d` | as above |
//! | `height + distance` | `(dz − h, dx − d)` | `fminbound` on \|r\|² |
//! | `zero-velocity` | `v_end(S)` before drift correction | `fminbound` on \|v_end\|² |
//!
//! The zero-velocity objective needs no known displacement: the foot is at rest at both ends,
//! so the integrated velocity must return to zero. **It is confounded with accelerometer
//! bias.** A constant specific-force error `b` adds `b·T` to `v_end` over a window of `T`
//! seconds, and a pitch error from a wrong S leaks gravity into the horizontal axis by about
//! `g₀·δθ`; the search trades one for the other, so a biased accelerometer biases S. Use it
//! only with well-calibrated accelerometers, and prefer a displacement target when one is known.
//!
//! Over the trials of one rate the report gives what the paper's Table 2 gives: the mean S,
//! its SD and 95 % confidence interval (Student t), and the estimation error (estimated − true
//! displacement) at the mean S as mean ± SD. Per trial it gives S, the error, the slope of the
//! displacement against S at the solution, the change of S that moves the displacement by
//! 1 cm, the search status and warnings. A trial where a 1 % change of S moves the target by
//! less than 1 mm carries too little information to calibrate, and says so (§7: a step-up's
//! height barely depends on S).
//!
//! The paper stopped its search once the averaged error fell below 2 cm "to avoid
//! over-fitting"; [`FitOptions::stop_at_error_m`] offers this: the searches of all trials of a
//! rate advance in lockstep and stop together once the mean |error| at their current best
//! points is below the tolerance.

use std::borrow::Cow;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;
use serde::Serialize;
use statrs::distribution::{ContinuousCDF, StudentsT};

use crate::error::{Error, Result};
use crate::optimize::{
    Ask, BoundedMinimizer, BrentqOptions, FminboundOptions, RootFinder, Solution, Status,
};
use crate::prepare::{FilteredTrial, PrepareOptions, PreparedTrial};
use crate::sensor::{ENC03J_TOLERANCE, SensorFile, Unit};
use crate::strapdown::{Displacement, Drift, EndPosition, Kernel, Strapdown};
use crate::trial::Trial;

/// The schema tag of the fit report.
pub const FIT_SCHEMA: &str = "gaitcal.fit.v1";

/// The largest step height accepted as a target (m): anything above is a typo, not a step.
pub const MAX_HEIGHT_M: f64 = 1.0;
/// The largest horizontal distance accepted as a target for one trial (m).
pub const MAX_DISTANCE_M: f64 = 50.0;
/// A 1 % change of S must move the target by at least this much (m), or the trial is flagged
/// as carrying too little information.
pub const MIN_INFORMATION_M: f64 = 0.001;
/// The same threshold for the zero-velocity objective (m/s).
pub const MIN_INFORMATION_MPS: f64 = 0.001;

/// What is known of each trial's motion.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Target {
    /// The known vertical displacement (m): the step height.
    pub height_m: Option<f64>,
    /// The known horizontal displacement (m).
    pub distance_m: Option<f64>,
    /// Require zero terminal velocity instead of a known displacement.
    pub zero_velocity: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Objective {
    Height(f64),
    Distance(f64),
    HeightDistance(f64, f64),
    ZeroVelocity,
}

impl Target {
    /// Checks the target and returns the objective it defines.
    fn objective(&self) -> Result<Objective> {
        if let Some(h) = self.height_m
            && !(h.is_finite() && h > 0.0 && h <= MAX_HEIGHT_M)
        {
            return Err(Error::invalid(format!(
                "height target {h} m is not a step height: it must be > 0 and at most {MAX_HEIGHT_M} m"
            )));
        }
        if let Some(d) = self.distance_m
            && !(d.is_finite() && d > 0.0 && d <= MAX_DISTANCE_M)
        {
            return Err(Error::invalid(format!(
                "distance target {d} m must be > 0 and at most {MAX_DISTANCE_M} m"
            )));
        }
        match (self.height_m, self.distance_m, self.zero_velocity) {
            (None, None, false) => Err(Error::invalid(
                "no objective: give a height, a distance, or zero velocity",
            )),
            (Some(_), _, true) | (_, Some(_), true) => Err(Error::invalid(
                "zero velocity is an objective for trials with no known displacement; give it \
                 alone, not with a height or distance",
            )),
            (Some(h), None, false) => Ok(Objective::Height(h)),
            (None, Some(d), false) => Ok(Objective::Distance(d)),
            (Some(h), Some(d), false) => Ok(Objective::HeightDistance(h, d)),
            (None, None, true) => Ok(Objective::ZeroVelocity),
        }
    }
}

impl Objective {
    /// The residual vector (second component NaN when one-dimensional).
    fn residual(&self, d: &Displacement) -> [f64; 2] {
        match *self {
            Self::Height(h) => [d.dz_m - h, f64::NAN],
            Self::Distance(x) => [d.dx_m - x, f64::NAN],
            Self::HeightDistance(h, x) => [d.dz_m - h, d.dx_m - x],
            Self::ZeroVelocity => [d.vx_end_mps, d.vz_end_mps],
        }
    }

    fn is_scalar(&self) -> bool {
        matches!(self, Self::Height(_) | Self::Distance(_))
    }

    fn cost(&self, d: &Displacement) -> f64 {
        let r = self.residual(d);
        if self.is_scalar() {
            r[0] * r[0]
        } else {
            r[0] * r[0] + r[1] * r[1]
        }
    }

    /// The quantity whose sensitivity to S is reported: (dx, dz) for displacements, the
    /// terminal velocity for zero velocity.
    fn tracked(&self, d: &Displacement) -> [f64; 2] {
        match self {
            Self::Height(_) => [d.dz_m, 0.0],
            Self::Distance(_) => [d.dx_m, 0.0],
            Self::HeightDistance(..) => [d.dz_m, d.dx_m],
            Self::ZeroVelocity => [d.vx_end_mps, d.vz_end_mps],
        }
    }
}

/// Options of the in-use fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// What is known of the motion.
    pub target: Target,
    /// The rates to fit at (Hz), each reached by decimation; empty means the native rate.
    pub rates_hz: Vec<f64>,
    /// The search bracket for S; default: nominal ± the sensor's tolerance (±20 %).
    pub bracket: Option<(f64, f64)>,
    /// The paper's early stop: end the search once the mean |error| is below this (m).
    pub stop_at_error_m: Option<f64>,
    /// Velocity drift handling in the strapdown.
    pub drift: Drift,
    /// The S-independent pipeline.
    pub prepare: PrepareOptions,
    /// Tolerance on S relative to the nominal sensitivity (scipy's `xatol` = this × nominal).
    pub xatol_relative: f64,
    /// Sample each trial's displacement at this many sensitivities across the bracket, for
    /// plots ([`RateFit::curves`]); 0 for none.
    pub curve_points: usize,
    /// The strapdown pass the search calls: the fused one (default) or the reference one (for
    /// tests and benchmarks: both give the same sensitivities to 1e-9).
    pub kernel: Kernel,
    /// Worker threads: None for all cores, Some(1) for the calling thread only.
    pub jobs: Option<usize>,
    /// Prepared data kept between the search and the errors at the mean sensitivity, at most
    /// (bytes); trials beyond it are prepared again. Default 32 MiB: the end positions of about
    /// a thousand step-ups at 1 kHz (24 bytes a sample of the motion window).
    pub memory_budget_bytes: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            target: Target::default(),
            rates_hz: Vec::new(),
            bracket: None,
            stop_at_error_m: None,
            drift: Drift::Linear,
            prepare: PrepareOptions::default(),
            xatol_relative: 1e-5,
            curve_points: 0,
            kernel: Kernel::Fused,
            jobs: None,
            memory_budget_bytes: 32 << 20,
        }
    }
}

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
    pub status: &'static str,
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
    /// Displacement against S for each trial, when [`FitOptions::curve_points`] asks for it.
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
    /// Gravity (m/s²).
    pub g0: f64,
}

/// The whole in-use fit: `gaitcal.fit.v1` (DESIGN.md §8).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport {
    /// Always [`FIT_SCHEMA`].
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

    /// An error unless every rate produced a sensitivity: the command line exits with 1 then.
    pub fn ensure_converged(&self) -> Result<()> {
        let failed: Vec<String> = self
            .rates
            .iter()
            .filter(|r| r.sensitivity.is_none())
            .map(|r| {
                let reasons: Vec<String> = r
                    .trials
                    .iter()
                    .map(|t| format!("{}: {}", t.path, t.status))
                    .collect();
                format!(
                    "at {} Hz no trial converged ({})",
                    r.rate_hz,
                    reasons.join("; ")
                )
            })
            .collect();
        if failed.is_empty() {
            Ok(())
        } else {
            Err(Error::FitFailed(format!(
                "{}; the optimum may lie outside the bracket [{}, {}]",
                failed.join("; "),
                self.bracket[0],
                self.bracket[1]
            )))
        }
    }
}

/// The search bracket: the given one, or nominal·(1 ± tolerance).
pub fn default_bracket(nominal: f64, sensor: &SensorFile) -> (f64, f64) {
    let tol = sensor
        .gyro
        .as_ref()
        .and_then(|g| g.tolerance)
        .unwrap_or(ENC03J_TOLERANCE);
    (nominal * (1.0 - tol), nominal * (1.0 + tol))
}

fn check_bracket(bracket: (f64, f64)) -> Result<()> {
    let (lo, hi) = bracket;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(Error::invalid(format!(
            "the bracket [{lo}, {hi}] must satisfy 0 < lo < hi (sensitivities are positive)"
        )));
    }
    Ok(())
}

/// Where the trials of a fit come from. A fit reads each trial when it processes it, and reads
/// it again for the errors at the mean sensitivity unless its prepared data fit in
/// [`FitOptions::memory_budget_bytes`]: memory stays bounded however many trials there are.
pub trait TrialSource: Sync {
    /// Number of trials.
    fn len(&self) -> usize;
    /// Trial `index` (0-based).
    fn load(&self, index: usize) -> Result<Cow<'_, Trial>>;
    /// True when there are no trials.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl TrialSource for [Trial] {
    fn len(&self) -> usize {
        <[Trial]>::len(self)
    }
    fn load(&self, index: usize) -> Result<Cow<'_, Trial>> {
        self.get(index)
            .map(Cow::Borrowed)
            .ok_or_else(|| Error::invalid(format!("no trial {index}")))
    }
}

impl TrialSource for Vec<Trial> {
    fn len(&self) -> usize {
        self.as_slice().len()
    }
    fn load(&self, index: usize) -> Result<Cow<'_, Trial>> {
        self.as_slice().load(index)
    }
}

/// The in-use calibration of a set of trials, at every requested rate.
pub fn fit<S: TrialSource + ?Sized>(
    source: &S,
    sensor: &SensorFile,
    options: &FitOptions,
) -> Result<FitReport> {
    fit_with_progress(source, sensor, options, &|_, _| {})
}

/// [`fit`], calling `progress(done, total)` as trials are processed (twice each: the search,
/// then the errors at the mean sensitivity), from worker threads.
pub fn fit_with_progress<S: TrialSource + ?Sized>(
    source: &S,
    sensor: &SensorFile,
    options: &FitOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FitReport> {
    let n = source.len();
    if n == 0 {
        return Err(Error::invalid("no trials to fit"));
    }
    let objective = options.target.objective()?;
    check_stop(options, objective)?;
    if let Some(b) = options.bracket {
        check_bracket(b)?;
    }
    if options.jobs == Some(0) {
        return Err(Error::invalid("jobs must be at least 1"));
    }
    let rates: Vec<Option<f64>> = if options.rates_hz.is_empty() {
        vec![None]
    } else {
        options.rates_hz.iter().map(|r| Some(*r)).collect()
    };
    let (unit, nominal, bracket, fits) = if options.stop_at_error_m.is_some() {
        fit_lockstep(source, sensor, options, &rates, progress)?
    } else {
        fit_parallel(source, sensor, options, objective, &rates, progress)?
    };
    Ok(FitReport {
        schema: FIT_SCHEMA,
        sensitivity_unit: unit.sensitivity_unit(),
        nominal_sensitivity: nominal,
        bracket: [bracket.0, bracket.1],
        target: options.target,
        options: ReportOptions {
            cutoff_hz: options.prepare.cutoff_hz,
            padding: format!("{:?}", options.prepare.padding).to_lowercase(),
            drift: options.drift.to_string(),
            stop_at_error_m: options.stop_at_error_m,
            g0: options.prepare.g0,
        },
        rates: fits,
        warnings: Vec::new(),
    })
}

type FitParts = (Unit, f64, (f64, f64), Vec<RateFit>);

/// The searches of one trial at one rate, before the statistics over trials.
struct RatePass {
    fit: TrialFit,
    rate_hz: f64,
    decimation: usize,
    kept: Option<EndPosition>,
    curve: Option<SensitivityCurve>,
}

struct TrialPass {
    name: String,
    unit: Unit,
    nominal: f64,
    rates: Vec<RatePass>,
}

/// Maps `f` over `0..n` on `jobs` threads (None: all cores), keeping the order.
fn par_map<T: Send>(
    jobs: Option<usize>,
    n: usize,
    f: impl Fn(usize) -> T + Sync + Send,
) -> Result<Vec<T>> {
    match jobs {
        Some(1) => Ok((0..n).map(f).collect()),
        Some(k) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(k)
                .build()
                .map_err(|e| Error::invalid(format!("cannot start {k} worker threads: {e}")))?;
            Ok(pool.install(|| (0..n).into_par_iter().map(&f).collect()))
        }
        None => Ok((0..n).into_par_iter().map(f).collect()),
    }
}

/// The first error in trial order, so that a parallel run fails as a serial one would.
fn first_error<T>(results: Vec<Result<T>>) -> Result<Vec<T>> {
    results.into_iter().collect()
}

/// Each trial on its own, in parallel: load, prepare, search; then the errors at the mean.
fn fit_parallel<S: TrialSource + ?Sized>(
    source: &S,
    sensor: &SensorFile,
    options: &FitOptions,
    objective: Objective,
    rates: &[Option<f64>],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FitParts> {
    let n = source.len();
    let done = AtomicUsize::new(0);
    let tick = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, 2 * n);
    let retained = AtomicUsize::new(0);
    let budget = options.memory_budget_bytes;
    let pass1 = par_map(options.jobs, n, |i| -> Result<TrialPass> {
        let trial = source.load(i)?;
        let filtered = FilteredTrial::new(&trial, sensor, &options.prepare)?;
        drop(trial);
        let nominal = filtered.nominal_sensitivity();
        let bracket = options
            .bracket
            .unwrap_or_else(|| default_bracket(nominal, sensor));
        check_bracket(bracket)?;
        let mut out = Vec::with_capacity(rates.len());
        for rate in rates {
            let p = filtered.at_rate(*rate, &options.prepare)?;
            let sd = p.strapdown(options.drift, options.prepare.g0)?;
            let solution = search_alone(&sd, objective, bracket, nominal, options)?;
            let fit = trial_fit(&p, &sd, objective, solution, bracket, options.kernel);
            let curve = (options.curve_points > 0)
                .then(|| sensitivity_curve(&p.name, &sd, bracket, options.curve_points));
            // Keep the end position for the errors at the mean S while the budget lasts.
            let bytes = 3 * sd.len() * std::mem::size_of::<f64>();
            let keep = options.kernel == Kernel::Fused
                && retained.fetch_add(bytes, Ordering::Relaxed) + bytes <= budget;
            if !keep && options.kernel == Kernel::Fused {
                retained.fetch_sub(bytes, Ordering::Relaxed);
            }
            out.push(RatePass {
                fit,
                rate_hz: p.rate_hz,
                decimation: p.decimation,
                kept: keep.then(|| sd.into_end_position()),
                curve,
            });
        }
        tick();
        Ok(TrialPass {
            name: filtered.name().to_string(),
            unit: filtered.gyro_unit(),
            nominal,
            rates: out,
        })
    })?;
    let mut pass1 = first_error(pass1)?;
    let (unit, nominal) = (pass1[0].unit, pass1[0].nominal);
    if let Some(other) = pass1.iter().find(|t| t.unit != unit) {
        return Err(Error::invalid(format!(
            "all trials must share one gyroscope unit: {} is in {} but {} is in {unit}",
            other.name, other.unit, pass1[0].name
        )));
    }
    let bracket = options
        .bracket
        .unwrap_or_else(|| default_bracket(nominal, sensor));
    let means: Vec<Option<f64>> = (0..rates.len())
        .map(|r| mean_sensitivity(pass1.iter().map(|t| &t.rates[r].fit)))
        .collect();
    // The errors at each rate's mean S: from the kept data, or by preparing the trial again.
    let at_mean = par_map(options.jobs, n, |i| -> Result<Vec<Option<(f64, f64)>>> {
        let t = &pass1[i];
        let mut reloaded: Option<FilteredTrial> = None;
        let mut out = Vec::with_capacity(rates.len());
        for (r, rate) in rates.iter().enumerate() {
            let Some(m) = means[r] else {
                out.push(None);
                continue;
            };
            let d = match &t.rates[r].kept {
                Some(kept) => kept.at(m),
                None => {
                    if reloaded.is_none() {
                        reloaded = Some(FilteredTrial::new(
                            &*source.load(i)?,
                            sensor,
                            &options.prepare,
                        )?);
                    }
                    let f = reloaded
                        .as_ref()
                        .ok_or_else(|| Error::invalid("internal: trial not reloaded"))?;
                    let d = f
                        .at_rate(*rate, &options.prepare)?
                        .strapdown(options.drift, options.prepare.g0)?
                        .end_point(m, options.kernel);
                    (d.dx_m, d.dz_m)
                }
            };
            out.push(Some(d));
        }
        tick();
        Ok(out)
    })?;
    let at_mean = first_error(at_mean)?;
    let mut fits = Vec::with_capacity(rates.len());
    for r in 0..rates.len() {
        let (rate_hz, decimation) = (pass1[0].rates[r].rate_hz, pass1[0].rates[r].decimation);
        let mut trials = Vec::with_capacity(n);
        let mut curves = Vec::new();
        let mut displacements = Vec::with_capacity(n);
        for (t, d) in pass1.iter_mut().zip(&at_mean) {
            let pass = &mut t.rates[r];
            trials.push(pass.fit.clone());
            curves.extend(pass.curve.take());
            displacements.extend(d[r]);
        }
        let at_mean = means[r].map(|_| displacements);
        fits.push(summarize(
            rate_hz, decimation, objective, trials, at_mean, false, curves,
        ));
    }
    Ok((unit, nominal, bracket, fits))
}

/// The paper's early stop needs every trial's search alive at once: load and prepare them all,
/// then advance the searches in lockstep ([`fit_prepared`]).
fn fit_lockstep<S: TrialSource + ?Sized>(
    source: &S,
    sensor: &SensorFile,
    options: &FitOptions,
    rates: &[Option<f64>],
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<FitParts> {
    let n = source.len();
    let filtered = (0..n)
        .map(|i| {
            let f = FilteredTrial::new(&*source.load(i)?, sensor, &options.prepare);
            progress(i + 1, 2 * n);
            f
        })
        .collect::<Result<Vec<_>>>()?;
    let unit = filtered[0].gyro_unit();
    let nominal = filtered[0].nominal_sensitivity();
    if let Some(other) = filtered.iter().find(|f| f.gyro_unit() != unit) {
        return Err(Error::invalid(format!(
            "all trials must share one gyroscope unit: {} is in {} but {} is in {unit}",
            other.name(),
            other.gyro_unit(),
            filtered[0].name()
        )));
    }
    let bracket = options
        .bracket
        .unwrap_or_else(|| default_bracket(nominal, sensor));
    let mut fits = Vec::with_capacity(rates.len());
    for rate in rates {
        let prepared = filtered
            .iter()
            .map(|f| f.at_rate(*rate, &options.prepare))
            .collect::<Result<Vec<_>>>()?;
        fits.push(fit_prepared(&prepared, bracket, options)?);
    }
    progress(2 * n, 2 * n);
    Ok((unit, nominal, bracket, fits))
}

fn check_stop(options: &FitOptions, objective: Objective) -> Result<()> {
    if let Some(tol) = options.stop_at_error_m {
        if !(tol.is_finite() && tol > 0.0) {
            return Err(Error::invalid(format!(
                "the early-stop tolerance must be > 0 m, got {tol}"
            )));
        }
        if objective == Objective::ZeroVelocity {
            return Err(Error::invalid(
                "the early stop needs a displacement target, not zero velocity",
            ));
        }
    }
    Ok(())
}

/// The solver tolerances for a nominal sensitivity.
fn tolerances(nominal: f64, options: &FitOptions) -> (FminboundOptions, BrentqOptions) {
    (
        FminboundOptions {
            xatol: options.xatol_relative * nominal,
            ..FminboundOptions::default()
        },
        BrentqOptions {
            xtol: 2e-12 * nominal,
            ..BrentqOptions::default()
        },
    )
}

/// One trial's search to the end.
fn search_alone(
    sd: &Strapdown,
    objective: Objective,
    bracket: (f64, f64),
    nominal: f64,
    options: &FitOptions,
) -> Result<Solution> {
    let (fmin, root) = tolerances(nominal, options);
    let mut search = Search::new(objective, bracket, fmin)?;
    loop {
        if let Some(s) = search.done() {
            return Ok(s);
        }
        let d = sd.end_point(search.next, options.kernel);
        search.tell(objective, &d, bracket, fmin, root)?;
    }
}

/// Where one trial's search stands.
enum Phase {
    /// Evaluating the lower end of the bracket (scalar objectives).
    Lower,
    /// Evaluating the upper end, with the residual at the lower end.
    Upper(f64),
    Root(RootFinder),
    Minimum(BoundedMinimizer),
    Done(Solution),
}

struct Search {
    phase: Phase,
    next: f64,
    /// Evaluations spent on the bracket ends before the minimiser took over.
    extra: usize,
    /// |residual| at the current best point, for the early stop.
    best_abs_residual: f64,
}

impl Search {
    fn new(objective: Objective, bracket: (f64, f64), fmin: FminboundOptions) -> Result<Self> {
        if objective.is_scalar() {
            Ok(Self {
                phase: Phase::Lower,
                next: bracket.0,
                extra: 0,
                best_abs_residual: f64::INFINITY,
            })
        } else {
            let m = BoundedMinimizer::new(bracket.0, bracket.1, fmin)?;
            Ok(Self {
                next: m.first(),
                phase: Phase::Minimum(m),
                extra: 0,
                best_abs_residual: f64::INFINITY,
            })
        }
    }

    fn done(&self) -> Option<Solution> {
        match self.phase {
            Phase::Done(s) => Some(s),
            _ => None,
        }
    }

    fn follow(&mut self, ask: Ask) {
        match ask {
            Ask::Evaluate(x) => self.next = x,
            Ask::Done(s) => {
                self.phase = Phase::Done(Solution {
                    evaluations: s.evaluations + self.extra,
                    ..s
                })
            }
        }
    }

    fn tell(
        &mut self,
        objective: Objective,
        d: &Displacement,
        bracket: (f64, f64),
        fmin: FminboundOptions,
        root: BrentqOptions,
    ) -> Result<()> {
        let r = objective.residual(d)[0];
        let cost = objective.cost(d);
        match std::mem::replace(&mut self.phase, Phase::Lower) {
            Phase::Lower => {
                self.phase = Phase::Upper(r);
                self.next = bracket.1;
            }
            Phase::Upper(r_lo) => {
                if r_lo.is_finite() && r.is_finite() && r_lo * r <= 0.0 {
                    let (finder, ask) = RootFinder::new(bracket.0, bracket.1, r_lo, r, root)?;
                    self.phase = Phase::Root(finder);
                    self.follow(ask);
                } else {
                    // No sign change: the paper's minimum-error search.
                    self.extra = 2;
                    let m = BoundedMinimizer::new(bracket.0, bracket.1, fmin)?;
                    self.next = m.first();
                    self.phase = Phase::Minimum(m);
                }
            }
            Phase::Root(mut finder) => {
                let ask = finder.tell(r);
                self.best_abs_residual = finder.best().1.abs();
                self.phase = Phase::Root(finder);
                self.follow(ask);
            }
            Phase::Minimum(mut m) => {
                let ask = m.tell(cost);
                self.best_abs_residual = m.best().1.sqrt();
                self.phase = Phase::Minimum(m);
                self.follow(ask);
            }
            done @ Phase::Done(_) => self.phase = done,
        }
        Ok(())
    }

    fn stop(&mut self) {
        let s = match &mut self.phase {
            Phase::Root(f) => Some(f.stop()),
            Phase::Minimum(m) => Some(m.stop()),
            _ => None,
        };
        if let Some(s) = s {
            self.phase = Phase::Done(Solution {
                evaluations: s.evaluations + self.extra,
                ..s
            });
        }
    }
}

fn mean_sd(x: &[f64]) -> (Option<f64>, Option<f64>) {
    if x.is_empty() {
        return (None, None);
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let sd =
        (x.len() > 1).then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (Some(m), sd)
}

/// The two-sided 95 % Student-t quantile for `dof` degrees of freedom.
pub(crate) fn t975(dof: usize) -> Option<f64> {
    StudentsT::new(0.0, 1.0, dof as f64)
        .ok()
        .map(|t| t.inverse_cdf(0.975))
}

/// Fits already prepared trials (one rate) in the given bracket, advancing all searches in
/// lockstep: with [`FitOptions::stop_at_error_m`] they stop together once the mean |error| at
/// their current best points is below the tolerance (the paper's early stop, §3.2).
pub fn fit_prepared(
    prepared: &[PreparedTrial],
    bracket: (f64, f64),
    options: &FitOptions,
) -> Result<RateFit> {
    if prepared.is_empty() {
        return Err(Error::invalid("no trials to fit"));
    }
    check_bracket(bracket)?;
    let objective = options.target.objective()?;
    check_stop(options, objective)?;
    let (fmin, root) = tolerances(prepared[0].nominal_sensitivity, options);
    let g0 = options.prepare.g0;
    let strapdowns = prepared
        .iter()
        .map(|p| p.strapdown(options.drift, g0))
        .collect::<Result<Vec<_>>>()?;
    let mut searches = strapdowns
        .iter()
        .map(|_| Search::new(objective, bracket, fmin))
        .collect::<Result<Vec<_>>>()?;
    let mut stopped_early = false;
    loop {
        let mut active = false;
        for (search, sd) in searches.iter_mut().zip(&strapdowns) {
            if search.done().is_none() {
                active = true;
                let d = sd.end_point(search.next, options.kernel);
                search.tell(objective, &d, bracket, fmin, root)?;
            }
        }
        if !active {
            break;
        }
        if let Some(tol) = options.stop_at_error_m {
            let all_have_best = searches.iter().all(|s| s.best_abs_residual.is_finite());
            let mean_abs =
                searches.iter().map(|s| s.best_abs_residual).sum::<f64>() / searches.len() as f64;
            if all_have_best && mean_abs < tol && searches.iter().any(|s| s.done().is_none()) {
                searches.iter_mut().for_each(Search::stop);
                stopped_early = true;
            }
        }
    }
    let mut trials = Vec::with_capacity(prepared.len());
    for ((p, sd), search) in prepared.iter().zip(&strapdowns).zip(&searches) {
        let solution = search
            .done()
            .ok_or_else(|| Error::FitFailed("a search did not finish".into()))?;
        trials.push(trial_fit(
            p,
            sd,
            objective,
            solution,
            bracket,
            options.kernel,
        ));
    }
    let at_mean = mean_sensitivity(trials.iter()).map(|m| {
        strapdowns
            .iter()
            .map(|sd| {
                let d = sd.end_point(m, options.kernel);
                (d.dx_m, d.dz_m)
            })
            .collect()
    });
    let curves = if options.curve_points > 0 {
        prepared
            .iter()
            .zip(&strapdowns)
            .map(|(p, sd)| sensitivity_curve(&p.name, sd, bracket, options.curve_points))
            .collect()
    } else {
        Vec::new()
    };
    Ok(summarize(
        prepared[0].rate_hz,
        prepared[0].decimation,
        objective,
        trials,
        at_mean,
        stopped_early,
        curves,
    ))
}

/// The mean sensitivity over the converged trials.
fn mean_sensitivity<'a>(trials: impl Iterator<Item = &'a TrialFit>) -> Option<f64> {
    let used: Vec<f64> = trials
        .filter(|t| t.converged)
        .map(|t| t.sensitivity)
        .collect();
    mean_sd(&used).0
}

/// The statistics over trials of one rate (Table 2), given each trial's displacement at the
/// mean sensitivity (None when no trial converged).
fn summarize(
    rate_hz: f64,
    decimation: usize,
    objective: Objective,
    mut trials: Vec<TrialFit>,
    at_mean: Option<Vec<(f64, f64)>>,
    stopped_early: bool,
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
                Objective::Height(h) => (Some(dz - h), None),
                Objective::Distance(x) => (None, Some(dx - x)),
                Objective::HeightDistance(h, x) => (Some(dz - h), Some(dx - x)),
                Objective::ZeroVelocity => (None, None),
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
    let (error_dx_mean, error_dx_sd) = if matches!(objective, Objective::HeightDistance(..)) {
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
        (Some(e), Some(s)) if s > 0.0 && !matches!(objective, Objective::HeightDistance(..)) => {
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
        stopped_early,
        curves,
        trials,
        warnings,
    }
}

fn trial_fit(
    p: &PreparedTrial,
    sd: &Strapdown,
    objective: Objective,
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
    let h = 1e-3 * s;
    let (up, down) = (
        objective.tracked(&sd.end_point(s + h, kernel)),
        objective.tracked(&sd.end_point(s - h, kernel)),
    );
    let grad = [(up[0] - down[0]) / (2.0 * h), (up[1] - down[1]) / (2.0 * h)];
    let magnitude = grad[0].hypot(grad[1]);
    let (slope_m, slope_mps) = match objective {
        Objective::Height(_) | Objective::Distance(_) => (Some(grad[0]), None),
        Objective::HeightDistance(..) => (Some(magnitude), None),
        Objective::ZeroVelocity => (None, Some(magnitude)),
    };
    let mut warnings = p.warnings.clone();
    let converged = solution.status.is_success();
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
        Objective::ZeroVelocity => (MIN_INFORMATION_MPS, "m/s"),
        _ => (MIN_INFORMATION_M, "m"),
    };
    if magnitude * 0.01 * s < threshold {
        warnings.push(format!(
            "too little information: a 1 % change of S moves the target by only {:.2} mm{}, \
             under the {} mm{} needed to calibrate",
            magnitude * 0.01 * s * 1000.0,
            if unit == "m" { "" } else { "/s" },
            threshold * 1000.0,
            if unit == "m" { "" } else { "/s" },
        ));
    }
    if objective.is_scalar() && converged && residual > 1e-4 {
        warnings.push(format!(
            "the target is not reached anywhere in the bracket: the closest is {:.1} mm off, at \
             an extremum of the displacement, so this S is not identified",
            residual * 1000.0
        ));
    }
    let w = &p.motion.window;
    TrialFit {
        path: p.name.clone(),
        sensitivity: s,
        status: solution.status.as_str(),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_are_checked() {
        let t = |h, d, z| {
            Target {
                height_m: h,
                distance_m: d,
                zero_velocity: z,
            }
            .objective()
        };
        assert!(t(None, None, false).is_err());
        assert!(t(Some(0.0), None, false).is_err());
        assert!(t(Some(-0.2), None, false).is_err());
        assert!(t(Some(5.0), None, false).is_err());
        assert!(t(Some(f64::NAN), None, false).is_err());
        assert!(t(None, Some(0.0), false).is_err());
        assert!(t(Some(0.2), None, true).is_err());
        assert_eq!(t(Some(0.2), None, false).unwrap(), Objective::Height(0.2));
        assert_eq!(t(None, None, true).unwrap(), Objective::ZeroVelocity);
        assert_eq!(
            t(Some(0.2), Some(0.3), false).unwrap(),
            Objective::HeightDistance(0.2, 0.3)
        );
    }

    #[test]
    fn t_quantile_matches_tables() {
        assert!((t975(5).unwrap() - 2.570_581_835_636_314).abs() < 1e-9);
        assert!((t975(1).unwrap() - 12.706_204_736_174_7).abs() < 1e-7);
    }

    #[test]
    fn mean_and_sample_sd() {
        let (m, sd) = mean_sd(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, Some(2.5));
        assert!((sd.unwrap() - 1.290_994_448_735_805_6).abs() < 1e-15);
        assert_eq!(mean_sd(&[1.0]), (Some(1.0), None));
        assert_eq!(mean_sd(&[]), (None, None));
    }

    #[test]
    fn bad_brackets_are_errors() {
        assert!(check_bracket((0.8, 0.5)).is_err());
        assert!(check_bracket((-0.1, 0.5)).is_err());
        assert!(check_bracket((0.5, f64::INFINITY)).is_err());
        assert!(check_bracket((0.5, 0.8)).is_ok());
    }
}
