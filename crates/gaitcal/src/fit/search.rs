//! One trial's search for S: Brent's root finder where the residual changes sign over the bracket, else the bounded minimiser; and the lockstep of many searches for the paper's early stop.

use super::FitOptions;
use super::objective::Target;
use super::report::{Ending, RateFit, mean_sensitivity, sensitivity_curve, summarize, trial_fit};
use crate::error::{Error, Result};
use crate::optimize::{
    Ask, BoundedMinimizer, BrentqOptions, FminboundOptions, RootFinder, Solution, Solver1d,
};
use crate::sensitivity::check_bracket;
use crate::strapdown::{Displacement, Strapdown};
use crate::trial::PreparedTrial;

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
pub(crate) fn search_alone(
    sd: &Strapdown,
    objective: Target,
    bracket: (f64, f64),
    nominal: f64,
    options: &FitOptions,
) -> Result<Solution> {
    let mut search = Search::new(objective, bracket, tolerances(nominal, options))?;
    loop {
        if let Some(s) = search.done() {
            return Ok(s);
        }
        let d = sd.end_point(search.next, options.kernel);
        search.tell(&d)?;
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

/// One trial's search for S: what it searches (constant for the search) and where it stands.
struct Search {
    objective: Target,
    bracket: (f64, f64),
    fmin: FminboundOptions,
    root: BrentqOptions,
    phase: Phase,
    next: f64,
    /// Evaluations spent on the bracket ends before the minimiser took over.
    extra: usize,
    /// |residual| at the current best point, for the early stop.
    best_abs_residual: f64,
}

impl Search {
    fn new(
        objective: Target,
        bracket: (f64, f64),
        (fmin, root): (FminboundOptions, BrentqOptions),
    ) -> Result<Self> {
        let mut search = Self {
            objective,
            bracket,
            fmin,
            root,
            phase: Phase::Lower,
            next: bracket.0,
            extra: 0,
            best_abs_residual: f64::INFINITY,
        };
        if !objective.is_scalar() {
            search.minimise()?;
        }
        Ok(search)
    }

    /// The paper's minimum-error search, from its first point.
    fn minimise(&mut self) -> Result<()> {
        let m = BoundedMinimizer::new(self.bracket.0, self.bracket.1, self.fmin)?;
        let ask = m.start();
        self.phase = Phase::Minimum(m);
        self.follow(ask);
        Ok(())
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

    /// Gives the displacement at the point last asked.
    fn tell(&mut self, d: &Displacement) -> Result<()> {
        let r = self.objective.residual(d)[0];
        let cost = self.objective.cost(d);
        match std::mem::replace(&mut self.phase, Phase::Lower) {
            Phase::Lower => {
                self.phase = Phase::Upper(r);
                self.next = self.bracket.1;
            }
            Phase::Upper(r_lo) => {
                if r_lo.is_finite() && r.is_finite() && r_lo * r <= 0.0 {
                    let (lo, hi) = self.bracket;
                    let finder = RootFinder::new(lo, hi, r_lo, r, self.root)?;
                    let ask = finder.start();
                    self.phase = Phase::Root(finder);
                    self.follow(ask);
                } else {
                    // No sign change: the paper's minimum-error search.
                    self.extra = 2;
                    self.minimise()?;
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
    let objective = options.objective()?;
    let tolerances = tolerances(prepared[0].nominal_sensitivity, options);
    let g0 = options.prepare.g0;
    let strapdowns = prepared
        .iter()
        .map(|p| p.strapdown(options.drift, g0))
        .collect::<Result<Vec<_>>>()?;
    let mut searches = strapdowns
        .iter()
        .map(|_| Search::new(objective, bracket, tolerances))
        .collect::<Result<Vec<_>>>()?;
    let mut ending = Ending::Searched;
    loop {
        let mut active = false;
        for (search, sd) in searches.iter_mut().zip(&strapdowns) {
            if search.done().is_none() {
                active = true;
                let d = sd.end_point(search.next, options.kernel);
                search.tell(&d)?;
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
                ending = Ending::StoppedEarly;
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
        ending,
        curves,
    ))
}
