//! In-use gyroscope calibration (paper §3.2, docs/method.md, 'The search' and 'Identifiability').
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

use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::schema;
use crate::sensor::SensorFile;
use crate::strapdown::{Drift, EndPosition, Kernel};
use crate::trial::{FilteredTrial, PrepareOptions, TrialSource};
use crate::units::Unit;

mod objective;
mod report;
mod search;

use crate::sensitivity::check_bracket;
pub use objective::{MAX_DISTANCE_M, MAX_HEIGHT_M, Target, default_bracket};
use objective::{check_stop, no_objective};
pub(crate) use report::plural;
pub use report::{
    DisplacementReport, FitReport, RateFit, ReportOptions, SensitivityCurve, TrialFit,
    sensitivity_curve,
};
use report::{Ending, mean_sensitivity, summarize, trial_fit};
pub use search::fit_prepared;
use search::search_alone;

/// Options of the in-use fit.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// What is known of the motion; a fit without one is refused.
    pub target: Option<Target>,
    /// The rates to fit at (Hz), each reached by decimation; empty means the native rate.
    pub rates_hz: Vec<f64>,
    /// The search bracket for S; default: nominal ± the sensor's tolerance (±20 %).
    pub bracket: Option<(f64, f64)>,
    /// The paper's early stop: end the search once the mean |error| is below this (m).
    pub stop_at_error_m: Option<f64>,
    /// The fewest trials that must converge at every rate for the fit to succeed
    /// ([`FitReport::ensure_converged`]); None: all of them.
    pub min_converged: Option<usize>,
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

impl FitOptions {
    /// The target, checked, with the early stop it allows: what every fit starts from.
    pub(crate) fn objective(&self) -> Result<Target> {
        let target = self.target.ok_or_else(no_objective)?;
        target.check()?;
        check_stop(self, target)?;
        Ok(target)
    }
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            target: None,
            rates_hz: Vec::new(),
            bracket: None,
            stop_at_error_m: None,
            min_converged: None,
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
    let objective = options.objective()?;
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
    let FitParts {
        unit,
        nominal,
        bracket,
        fits,
    } = if options.stop_at_error_m.is_some() {
        fit_lockstep(source, sensor, options, &rates, progress)?
    } else {
        fit_parallel(source, sensor, options, objective, &rates, progress)?
    };
    Ok(FitReport {
        schema: schema::FIT,
        sensitivity_unit: unit.sensitivity_unit(),
        nominal_sensitivity: nominal,
        bracket: [bracket.0, bracket.1],
        target: objective,
        options: ReportOptions {
            cutoff_hz: options.prepare.cutoff_hz,
            padding: format!("{:?}", options.prepare.padding).to_lowercase(),
            drift: options.drift.to_string(),
            stop_at_error_m: options.stop_at_error_m,
            min_converged: options.min_converged,
            g0: options.prepare.g0,
        },
        rates: fits,
        warnings: options
            .jobs
            .filter(|&k| k > max_jobs())
            .map(|k| format!("{k} jobs asked, {} used: the machine's cores", max_jobs()))
            .into_iter()
            .collect(),
    })
}

/// What the searches of every rate give, before the report: the sensor's unit and nominal
/// sensitivity, the bracket searched and each rate's fit.
struct FitParts {
    unit: Unit,
    nominal: f64,
    bracket: (f64, f64),
    fits: Vec<RateFit>,
}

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
    fingerprint: u64,
    unit: Unit,
    nominal: f64,
    rates: Vec<RatePass>,
}

/// Refuses a trial given twice (the same path, or a copy: the same samples): it would count
/// twice in the mean, and the interval over trials would narrow with every copy.
fn refuse_duplicates<'a>(trials: impl Iterator<Item = (&'a str, u64)>) -> Result<()> {
    let mut seen: std::collections::HashMap<u64, &str> = std::collections::HashMap::new();
    for (name, print) in trials {
        if let Some(first) = seen.insert(print, name) {
            let what = if first == name {
                format!("{name} is given twice")
            } else {
                format!("{name} holds the same samples as {first}")
            };
            return Err(Error::invalid(format!(
                "{what}: a trial given twice counts twice in the mean and narrows its interval; \
                 give each trial once"
            )));
        }
    }
    Ok(())
}

/// The most worker threads a fit starts: the machine's cores (more only wait).
pub fn max_jobs() -> usize {
    std::thread::available_parallelism().map_or(1, usize::from)
}

/// Maps `f` over `0..n` on `jobs` threads (None: all cores; at most [`max_jobs`]), keeping the
/// order.
fn par_map<T: Send>(
    jobs: Option<usize>,
    n: usize,
    f: impl Fn(usize) -> T + Sync + Send,
) -> Result<Vec<T>> {
    match jobs {
        Some(1) => Ok((0..n).map(f).collect()),
        Some(k) => {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(k.min(max_jobs()))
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
    objective: Target,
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
        let fingerprint = trial.fingerprint();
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
            fingerprint,
            unit: filtered.gyro_unit(),
            nominal,
            rates: out,
        })
    })?;
    let mut pass1 = first_error(pass1)?;
    refuse_duplicates(pass1.iter().map(|t| (t.name.as_str(), t.fingerprint)))?;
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
            rate_hz,
            decimation,
            objective,
            trials,
            at_mean,
            Ending::Searched,
            curves,
        ));
    }
    Ok(FitParts {
        unit,
        nominal,
        bracket,
        fits,
    })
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
    let mut prints = Vec::with_capacity(n);
    let filtered = (0..n)
        .map(|i| {
            let trial = source.load(i)?;
            prints.push(trial.fingerprint());
            let f = FilteredTrial::new(&trial, sensor, &options.prepare);
            progress(i + 1, 2 * n);
            f
        })
        .collect::<Result<Vec<_>>>()?;
    refuse_duplicates(filtered.iter().map(|f| f.name()).zip(prints))?;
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
    Ok(FitParts {
        unit,
        nominal,
        bracket,
        fits,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn targets_are_checked() {
        let t = Target::new;
        assert!(t(None, None, false).is_err());
        assert!(t(Some(0.0), None, false).is_err());
        assert!(t(Some(-0.2), None, false).is_err());
        assert!(t(Some(5.0), None, false).is_err());
        assert!(t(Some(f64::NAN), None, false).is_err());
        assert!(t(None, Some(0.0), false).is_err());
        assert!(t(Some(0.2), None, true).is_err());
        assert_eq!(t(Some(0.2), None, false).unwrap(), Target::Height(0.2));
        assert_eq!(t(None, None, true).unwrap(), Target::ZeroVelocity);
        assert_eq!(
            t(Some(0.2), Some(0.3), false).unwrap(),
            Target::HeightDistance(0.2, 0.3)
        );
    }
}
