//! The gyroscope sensitivity S as the parameter of a fit, whichever wing fits it: the bracket
//! it is searched in, the slope of a result against it, and whether a target carries enough
//! information to identify it.
//!
//! A target identifies S only if S moves it: the paper's step height barely depends on S
//! (paper §3.2 and `docs/method.md`), so every fit reports `d(target)/dS` and warns when a 1 %
//! change of S moves a target by less than [`MIN_INFORMATION_M`], the precision of a
//! measured height or distance.

use super::optimize::Status;
use crate::error::{Error, Num, Result};

/// How a fit of S ended: its search's [`Status`], or the fit's own verdict that no S in the
/// bracket reaches the target (the signed error keeps one sign over the whole bracket; the
/// closest S is reported). A solver cannot say this: only the fit knows what it was asked.
/// Serialised as [`FitStatus::as_str`] (`converged`, `unreachable`, …).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitStatus {
    /// How the search ended.
    Searched(Status),
    /// No S in the bracket reaches the target.
    Unreachable,
}

impl FitStatus {
    /// A short machine-friendly name: the search's, or `unreachable`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Searched(s) => s.as_str(),
            Self::Unreachable => "unreachable",
        }
    }

    /// True only for a search that converged or was stopped early on purpose.
    pub fn is_success(self) -> bool {
        matches!(self, Self::Searched(s) if s.is_success())
    }
}

impl From<Status> for FitStatus {
    fn from(s: Status) -> Self {
        Self::Searched(s)
    }
}

impl PartialEq<Status> for FitStatus {
    fn eq(&self, other: &Status) -> bool {
        *self == Self::Searched(*other)
    }
}

impl std::fmt::Display for FitStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

impl serde::Serialize for FitStatus {
    fn serialize<S: serde::Serializer>(
        &self,
        serializer: S,
    ) -> std::result::Result<S::Ok, S::Error> {
        serializer.serialize_str(self.as_str())
    }
}

/// A 1 % change of S must move a displacement target by at least this much (m), or the fit
/// carries too little information and says so.
pub const MIN_INFORMATION_M: f64 = 0.001;
/// The same threshold for the zero-velocity objective (m/s).
pub const MIN_INFORMATION_MPS: f64 = 0.001;

/// The relative step of [`central_slope`]: 0.1 % of S, small against the curvature of a
/// displacement in S and large against the rounding of a strapdown pass.
pub const SLOPE_STEP: f64 = 1e-3;

/// Checks a search bracket for S: `0 < lo < hi`, both finite (sensitivities are positive).
pub fn check_bracket(bracket: (f64, f64)) -> Result<()> {
    let (lo, hi) = bracket;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(Error::invalid(format!(
            "the bracket [{lo}, {hi}] must satisfy 0 < lo < hi (sensitivities are positive)",
            lo = Num(lo),
            hi = Num(hi)
        )));
    }
    Ok(())
}

/// The derivative of every component of `f` at `s` by central differences,
/// `(f(s + h) − f(s − h)) / 2h` with `h = 10⁻³·s`.
pub fn central_slope(s: f64, f: impl Fn(f64) -> Vec<f64>) -> Vec<f64> {
    let h = SLOPE_STEP * s;
    f(s + h)
        .iter()
        .zip(f(s - h))
        .map(|(up, down)| (up - down) / (2.0 * h))
        .collect()
}

/// The warning of a fit whose target S barely moves: `slope` is |d(target)/dS| at `s`, and a
/// 1 % change of S must move it by `needed` (in `unit`, m or m/s) or more. `what` names the
/// target in the message ("the target", "the 22 targets together").
pub fn information_warning(
    what: &str,
    slope: f64,
    s: f64,
    needed: f64,
    unit: &str,
) -> Option<String> {
    let moved = slope.abs() * 0.01 * s;
    let per_s = unit.strip_prefix('m').unwrap_or("");
    (moved < needed).then(|| {
        format!(
            "too little information: a 1 % change of S moves {what} by only {:.2} mm{per_s}, \
             under the {} mm{per_s} needed to calibrate",
            moved * 1000.0,
            needed * 1000.0,
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brackets_must_be_positive_and_ordered() {
        assert!(check_bracket((0.8, 0.5)).is_err());
        assert!(check_bracket((-0.1, 0.5)).is_err());
        assert!(check_bracket((0.5, f64::INFINITY)).is_err());
        assert!(check_bracket((0.5, 0.8)).is_ok());
    }

    #[test]
    fn the_central_slope_is_exact_for_quadratics() {
        let d = central_slope(2.0, |s| vec![3.0 * s * s + s, -s]);
        assert!((d[0] - 13.0).abs() < 1e-9 && (d[1] + 1.0).abs() < 1e-12);
    }

    #[test]
    fn a_target_that_s_barely_moves_is_flagged() {
        // 25 mm per unit of S at S = 1: 0.25 mm per 1 %, under 1 mm.
        let w = information_warning("the target", 0.025, 1.0, MIN_INFORMATION_M, "m").unwrap();
        assert!(
            w.contains("only 0.25 mm,") && w.contains("1 mm needed"),
            "{w}"
        );
        let w = information_warning("the target", 0.025, 1.0, MIN_INFORMATION_MPS, "m/s").unwrap();
        assert!(
            w.contains("0.25 mm/s") && w.contains("1 mm/s needed"),
            "{w}"
        );
        assert!(information_warning("the target", 0.2, 1.0, MIN_INFORMATION_M, "m").is_none());
    }
}
