//! Bracketed one-dimensional optimisation (docs/method.md).
//!
//! * [`fminbound`]: bounded minimisation by Brent's method (golden section plus parabolic
//!   interpolation), a line-by-line port of scipy's `_minimize_scalar_bounded`
//!   (`scipy.optimize.fminbound`, `minimize_scalar(method="bounded")`), itself after Forsythe,
//!   Malcolm & Moler's `fmin`.
//! * [`brentq`]: Brent's root finder, a port of scipy's `brentq.c` (Charles Harris).
//!
//! Both ports are from SciPy, BSD-3-Clause: Copyright (c) 2001-2002 Enthought, Inc. and
//! 2003- SciPy Developers. The golden tests (`tests/golden.rs`) check them against scipy on
//! several functions.
//!
//! Both solvers are also offered as ask/tell state machines ([`BoundedMinimizer`],
//! [`RootFinder`]) so that the in-use calibration can advance the searches of all trials in
//! lockstep and stop them together (the paper's early stop, §3.2).
//!
//! A solution on the edge of the bracket means the bracket did not hold the optimum: it is
//! reported as [`Status::OnBoundary`], never as [`Status::Converged`].

use crate::error::{Error, Num, Result};

/// How a search ended. Serialised as [`Status::as_str`] (`converged`, `on_boundary`, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// The tolerance was met inside the bracket.
    Converged,
    /// The solution sits on (or within a few tolerances of) the bracket's edge: the optimum is
    /// probably outside.
    OnBoundary,
    /// The evaluation budget ran out first.
    MaxEvaluations,
    /// The function returned NaN.
    #[serde(rename = "nan")]
    NotANumber,
    /// For a root: f has the same sign at both ends of the bracket.
    NoSignChange,
    /// The caller stopped the search early (the paper's averaged-error criterion).
    StoppedEarly,
}

impl Status {
    /// True only for [`Status::Converged`] and [`Status::StoppedEarly`].
    pub fn is_success(self) -> bool {
        matches!(self, Self::Converged | Self::StoppedEarly)
    }

    /// A short machine-friendly name.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Converged => "converged",
            Self::OnBoundary => "on_boundary",
            Self::MaxEvaluations => "max_evaluations",
            Self::NotANumber => "nan",
            Self::NoSignChange => "no_sign_change",
            Self::StoppedEarly => "stopped_early",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// The result of a search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// The best abscissa found.
    pub x: f64,
    /// The function there.
    pub fx: f64,
    /// Function evaluations used.
    pub evaluations: usize,
    /// How the search ended.
    pub status: Status,
}

/// What a state machine wants next.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ask {
    /// Evaluate the function here and `tell` the value.
    Evaluate(f64),
    /// The search is over.
    Done(Solution),
}

/// A one-dimensional search driven from outside, as argmin's `Solver` is: the solver keeps its
/// state, asks for the function at a point ([`Ask::Evaluate`]), is told the value, and asks
/// again until it is [`Ask::Done`]. Brent's bounded minimiser and his root finder are both one,
/// so a caller (a fit advancing many searches in lockstep) drives either the same way.
pub trait Solver1d {
    /// What to do first.
    fn start(&self) -> Ask;
    /// Gives the function's value at the last point asked; returns what to do next.
    fn tell(&mut self, value: f64) -> Ask;
    /// The best point so far and the function there.
    fn best(&self) -> (f64, f64);
    /// Ends the search now with the best point so far, as [`Status::StoppedEarly`].
    fn stop(&mut self) -> Solution;
}

/// Drives `solver` on `f` to the end.
pub fn solve(solver: &mut impl Solver1d, mut f: impl FnMut(f64) -> f64) -> Solution {
    let mut ask = solver.start();
    loop {
        match ask {
            Ask::Evaluate(x) => ask = solver.tell(f(x)),
            Ask::Done(s) => return s,
        }
    }
}

/// Options of [`fminbound`], with scipy's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FminboundOptions {
    /// Absolute tolerance on x (`xatol`, scipy default 1e-5).
    pub xatol: f64,
    /// Maximum number of function evaluations (`maxiter`, scipy default 500).
    pub max_evaluations: usize,
}

impl Default for FminboundOptions {
    fn default() -> Self {
        Self {
            xatol: 1e-5,
            max_evaluations: 500,
        }
    }
}

/// Options of [`brentq`], with scipy's defaults.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BrentqOptions {
    /// Absolute tolerance (`xtol`, scipy default 2e-12).
    pub xtol: f64,
    /// Relative tolerance (`rtol`, scipy default 4·ε).
    pub rtol: f64,
    /// Maximum iterations (`maxiter`, scipy default 100).
    pub max_iterations: usize,
}

impl Default for BrentqOptions {
    fn default() -> Self {
        Self {
            xtol: 2e-12,
            rtol: 4.0 * f64::EPSILON,
            max_iterations: 100,
        }
    }
}

pub(crate) fn check_bracket(lo: f64, hi: f64) -> Result<()> {
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(Error::invalid(format!(
            "bracket bounds must be finite, got [{lo}, {hi}]",
            lo = Num(lo),
            hi = Num(hi)
        )));
    }
    if lo >= hi {
        return Err(Error::invalid(format!(
            "bracket lower bound {lo} must be below the upper bound {hi}"
        )));
    }
    Ok(())
}

/// scipy's `np.sign(v) + (v == 0)`: the sign, with 0 counted as +1.
fn sign_or_one(v: f64) -> f64 {
    if v < 0.0 { -1.0 } else { 1.0 }
}

/// scipy's `golden_mean = 0.5 * (3.0 - sqrt(5.0))`, computed the same way.
fn golden_mean() -> f64 {
    0.5 * (3.0 - 5.0_f64.sqrt())
}

/// Brent's bounded minimiser as an ask/tell state machine (see the module docs for credits).
#[derive(Debug, Clone)]
pub struct BoundedMinimizer {
    lo: f64,
    hi: f64,
    xatol: f64,
    max_evaluations: usize,
    sqrt_eps: f64,
    a: f64,
    b: f64,
    fulc: f64,
    ffulc: f64,
    nfc: f64,
    fnfc: f64,
    xf: f64,
    fx: f64,
    x: f64,
    fu: f64,
    rat: f64,
    e: f64,
    tol1: f64,
    evaluations: usize,
    started: bool,
    done: Option<Solution>,
}

impl BoundedMinimizer {
    /// Starts a search on `[lo, hi]`; the first [`Ask`] is [`Solver1d::start`]'s.
    pub fn new(lo: f64, hi: f64, options: FminboundOptions) -> Result<Self> {
        check_bracket(lo, hi)?;
        if !(options.xatol.is_finite() && options.xatol > 0.0) {
            return Err(Error::invalid("xatol must be finite and > 0"));
        }
        let fulc = lo + golden_mean() * (hi - lo);
        Ok(Self {
            lo,
            hi,
            xatol: options.xatol,
            max_evaluations: options.max_evaluations.max(1),
            sqrt_eps: 2.2e-16_f64.sqrt(),
            a: lo,
            b: hi,
            fulc,
            ffulc: f64::NAN,
            nfc: fulc,
            fnfc: f64::NAN,
            xf: fulc,
            fx: f64::NAN,
            x: fulc,
            fu: f64::INFINITY,
            rat: 0.0,
            e: 0.0,
            tol1: 0.0,
            evaluations: 0,
            started: false,
            done: None,
        })
    }

    fn loop_continues(&self) -> bool {
        let xm = 0.5 * (self.a + self.b);
        let tol2 = 2.0 * self.tol1;
        (self.xf - xm).abs() > (tol2 - 0.5 * (self.b - self.a))
    }

    fn finish(&mut self, max_reached: bool) -> Ask {
        let mut status = if max_reached {
            Status::MaxEvaluations
        } else {
            Status::Converged
        };
        if self.xf.is_nan() || self.fx.is_nan() || self.fu.is_nan() {
            status = Status::NotANumber;
        } else if status == Status::Converged {
            // scipy never evaluates the bounds; converging within a few tolerances of one
            // means the minimum lies on or beyond it.
            let margin = 3.0 * self.tol1;
            if self.xf - self.lo <= margin || self.hi - self.xf <= margin {
                status = Status::OnBoundary;
            }
        }
        let s = Solution {
            x: self.xf,
            fx: self.fx,
            evaluations: self.evaluations,
            status,
        };
        self.done = Some(s);
        Ask::Done(s)
    }

    /// Computes the next trial point (the body of scipy's loop up to `fu = func(x)`).
    fn propose(&mut self) -> f64 {
        let xm = 0.5 * (self.a + self.b);
        let tol1 = self.tol1;
        let tol2 = 2.0 * tol1;
        let mut golden = true;
        if self.e.abs() > tol1 {
            golden = false;
            let mut r = (self.xf - self.nfc) * (self.fx - self.ffulc);
            let mut q = (self.xf - self.fulc) * (self.fx - self.fnfc);
            let mut p = (self.xf - self.fulc) * q - (self.xf - self.nfc) * r;
            q = 2.0 * (q - r);
            if q > 0.0 {
                p = -p;
            }
            q = q.abs();
            r = self.e;
            self.e = self.rat;
            if p.abs() < (0.5 * q * r).abs()
                && p > q * (self.a - self.xf)
                && p < q * (self.b - self.xf)
            {
                self.rat = (p + 0.0) / q;
                let x = self.xf + self.rat;
                if (x - self.a) < tol2 || (self.b - x) < tol2 {
                    let d = xm - self.xf;
                    self.rat = tol1 * sign_or_one(d);
                }
            } else {
                golden = true;
            }
        }
        if golden {
            self.e = if self.xf >= xm {
                self.a - self.xf
            } else {
                self.b - self.xf
            };
            self.rat = golden_mean() * self.e;
        }
        let si = sign_or_one(self.rat);
        self.x = self.xf + si * self.rat.abs().max(tol1);
        self.x
    }

    fn update_tolerance(&mut self) {
        self.tol1 = self.sqrt_eps * self.xf.abs() + self.xatol / 3.0;
    }
}

impl Solver1d for BoundedMinimizer {
    /// Evaluate at the first point.
    fn start(&self) -> Ask {
        Ask::Evaluate(self.x)
    }

    /// The best point so far and f there (NaN before the first evaluation).
    fn best(&self) -> (f64, f64) {
        (self.xf, self.fx)
    }

    /// Ends the search now with the best point so far, as [`Status::StoppedEarly`].
    fn stop(&mut self) -> Solution {
        let s = Solution {
            x: self.xf,
            fx: self.fx,
            evaluations: self.evaluations,
            status: Status::StoppedEarly,
        };
        self.done = Some(s);
        s
    }

    fn tell(&mut self, value: f64) -> Ask {
        if let Some(s) = self.done {
            return Ask::Done(s);
        }
        self.evaluations += 1;
        if !self.started {
            self.started = true;
            self.fx = value;
            self.ffulc = value;
            self.fnfc = value;
            self.update_tolerance();
        } else {
            let (x, fu) = (self.x, value);
            self.fu = fu;
            if fu <= self.fx {
                if x >= self.xf {
                    self.a = self.xf;
                } else {
                    self.b = self.xf;
                }
                (self.fulc, self.ffulc) = (self.nfc, self.fnfc);
                (self.nfc, self.fnfc) = (self.xf, self.fx);
                (self.xf, self.fx) = (x, fu);
            } else {
                if x < self.xf {
                    self.a = x;
                } else {
                    self.b = x;
                }
                if fu <= self.fnfc || self.nfc == self.xf {
                    (self.fulc, self.ffulc) = (self.nfc, self.fnfc);
                    (self.nfc, self.fnfc) = (x, fu);
                } else if fu <= self.ffulc || self.fulc == self.xf || self.fulc == self.nfc {
                    (self.fulc, self.ffulc) = (x, fu);
                }
            }
            self.update_tolerance();
            if self.evaluations >= self.max_evaluations {
                return self.finish(true);
            }
        }
        // scipy's loop condition is false for NaN comparisons, ending the search.
        if self.loop_continues() {
            Ask::Evaluate(self.propose())
        } else {
            self.finish(false)
        }
    }
}

/// Bounded scalar minimisation of `f` on `[lo, hi]`, as `scipy.optimize.fminbound` /
/// `minimize_scalar(f, bounds=(lo, hi), method="bounded")`.
pub fn fminbound(
    f: impl FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    options: FminboundOptions,
) -> Result<Solution> {
    Ok(solve(&mut BoundedMinimizer::new(lo, hi, options)?, f))
}

/// Brent's root finder as an ask/tell state machine (see the module docs for credits).
#[derive(Debug, Clone)]
pub struct RootFinder {
    lo: f64,
    hi: f64,
    options: BrentqOptions,
    xpre: f64,
    xcur: f64,
    xblk: f64,
    fpre: f64,
    fcur: f64,
    fblk: f64,
    spre: f64,
    scur: f64,
    evaluations: usize,
    iterations: usize,
    done: Option<Solution>,
    /// What the values at the bracket's ends ask for first ([`Solver1d::start`]).
    first: Ask,
}

impl RootFinder {
    /// Starts from the function's values at both ends of the bracket (the two evaluations
    /// scipy's `brentq` makes first).
    pub fn new(lo: f64, hi: f64, f_lo: f64, f_hi: f64, options: BrentqOptions) -> Result<Self> {
        check_bracket(lo, hi)?;
        let mut r = Self {
            lo,
            hi,
            options,
            xpre: lo,
            xcur: hi,
            xblk: 0.0,
            fpre: f_lo,
            fcur: f_hi,
            fblk: 0.0,
            spre: 0.0,
            scur: 0.0,
            evaluations: 2,
            iterations: 0,
            done: None,
            first: Ask::Evaluate(f64::NAN),
        };
        r.first = if f_lo.is_nan() || f_hi.is_nan() {
            r.finish(r.xcur, r.fcur, Status::NotANumber)
        } else if f_lo * f_hi > 0.0 {
            r.finish(r.xcur, r.fcur, Status::NoSignChange)
        } else if f_lo == 0.0 {
            r.finish(lo, f_lo, Status::OnBoundary)
        } else if f_hi == 0.0 {
            r.finish(hi, f_hi, Status::OnBoundary)
        } else {
            r.iterate()
        };
        Ok(r)
    }

    fn finish(&mut self, x: f64, fx: f64, mut status: Status) -> Ask {
        if status == Status::Converged && (x == self.lo || x == self.hi) && fx != 0.0 {
            status = Status::OnBoundary;
        }
        let s = Solution {
            x,
            fx,
            evaluations: self.evaluations,
            status,
        };
        self.done = Some(s);
        Ask::Done(s)
    }

    /// One pass of scipy's loop up to the next function evaluation.
    fn iterate(&mut self) -> Ask {
        if self.iterations >= self.options.max_iterations {
            return self.finish(self.xcur, self.fcur, Status::MaxEvaluations);
        }
        self.iterations += 1;
        if self.fpre * self.fcur < 0.0 {
            self.xblk = self.xpre;
            self.fblk = self.fpre;
            self.spre = self.xcur - self.xpre;
            self.scur = self.spre;
        }
        if self.fblk.abs() < self.fcur.abs() {
            self.xpre = self.xcur;
            self.xcur = self.xblk;
            self.xblk = self.xpre;
            self.fpre = self.fcur;
            self.fcur = self.fblk;
            self.fblk = self.fpre;
        }
        let delta = (self.options.xtol + self.options.rtol * self.xcur.abs()) / 2.0;
        let sbis = (self.xblk - self.xcur) / 2.0;
        if self.fcur == 0.0 || sbis.abs() < delta {
            return self.finish(self.xcur, self.fcur, Status::Converged);
        }
        if self.spre.abs() > delta && self.fcur.abs() < self.fpre.abs() {
            let stry = if self.xpre == self.xblk {
                // interpolate
                -self.fcur * (self.xcur - self.xpre) / (self.fcur - self.fpre)
            } else {
                // extrapolate
                let dpre = (self.fpre - self.fcur) / (self.xpre - self.xcur);
                let dblk = (self.fblk - self.fcur) / (self.xblk - self.xcur);
                -self.fcur * (self.fblk * dblk - self.fpre * dpre)
                    / (dblk * dpre * (self.fblk - self.fpre))
            };
            if 2.0 * stry.abs() < self.spre.abs().min(3.0 * sbis.abs() - delta) {
                self.spre = self.scur;
                self.scur = stry;
            } else {
                self.spre = sbis;
                self.scur = sbis;
            }
        } else {
            self.spre = sbis;
            self.scur = sbis;
        }
        self.xpre = self.xcur;
        self.fpre = self.fcur;
        if self.scur.abs() > delta {
            self.xcur += self.scur;
        } else {
            self.xcur += if sbis > 0.0 { delta } else { -delta };
        }
        Ask::Evaluate(self.xcur)
    }
}

impl Solver1d for RootFinder {
    /// The ask that the values at the bracket's ends led to.
    fn start(&self) -> Ask {
        self.first
    }

    /// The current best estimate of the root and f there.
    fn best(&self) -> (f64, f64) {
        (self.xcur, self.fcur)
    }

    /// Ends the search now with the current estimate, as [`Status::StoppedEarly`].
    fn stop(&mut self) -> Solution {
        let s = Solution {
            x: self.xcur,
            fx: self.fcur,
            evaluations: self.evaluations,
            status: Status::StoppedEarly,
        };
        self.done = Some(s);
        s
    }

    fn tell(&mut self, value: f64) -> Ask {
        if let Some(s) = self.done {
            return Ask::Done(s);
        }
        self.evaluations += 1;
        self.fcur = value;
        if value.is_nan() {
            return self.finish(self.xcur, value, Status::NotANumber);
        }
        self.iterate()
    }
}

/// A root of `f` in `[lo, hi]` by Brent's method, as `scipy.optimize.brentq`. f must change
/// sign over the bracket; otherwise the solution has [`Status::NoSignChange`].
pub fn brentq(
    mut f: impl FnMut(f64) -> f64,
    lo: f64,
    hi: f64,
    options: BrentqOptions,
) -> Result<Solution> {
    check_bracket(lo, hi)?;
    let (f_lo, f_hi) = (f(lo), f(hi));
    Ok(solve(&mut RootFinder::new(lo, hi, f_lo, f_hi, options)?, f))
}

#[cfg(test)]
mod tests;
