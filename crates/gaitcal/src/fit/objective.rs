//! What is known of each trial's motion, and the residual the search drives to zero.

use serde::Serialize;

use super::FitOptions;
use crate::error::{Error, Num, Result};
use crate::sensor::SensorFile;
use crate::strapdown::Displacement;
use crate::units::ENC03J_TOLERANCE;

/// The largest step height accepted as a target (m): anything above is a typo, not a step.
pub const MAX_HEIGHT_M: f64 = 1.0;

/// The largest horizontal distance accepted as a target for one trial (m).
pub const MAX_DISTANCE_M: f64 = 50.0;

/// What is known of each trial's motion: one of the combinations a fit can take.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Target {
    /// The known vertical displacement (m): the step height.
    Height(f64),
    /// The known horizontal displacement (m).
    Distance(f64),
    /// Both (m): height, then distance.
    HeightDistance(f64, f64),
    /// Zero terminal velocity, for trials with no known displacement.
    ZeroVelocity,
}

impl Target {
    /// The target of a height, a distance and the zero-velocity switch, as the front ends take
    /// them: an error for none of them, for zero velocity with a displacement, or for a value
    /// out of its domain ([`Target::check`]).
    pub fn new(
        height_m: Option<f64>,
        distance_m: Option<f64>,
        zero_velocity: bool,
    ) -> Result<Self> {
        let target = match (height_m, distance_m, zero_velocity) {
            (None, None, false) => return Err(no_objective()),
            (Some(_), _, true) | (_, Some(_), true) => {
                return Err(Error::invalid(
                    "zero velocity is an objective for trials with no known displacement; give \
                     it alone, not with a height or distance",
                ));
            }
            (Some(h), None, false) => Self::Height(h),
            (None, Some(d), false) => Self::Distance(d),
            (Some(h), Some(d), false) => Self::HeightDistance(h, d),
            (None, None, true) => Self::ZeroVelocity,
        };
        target.check()?;
        Ok(target)
    }

    /// Refuses a height that is not a step's (not finite, ≤ 0 or over [`MAX_HEIGHT_M`]) and a
    /// distance over [`MAX_DISTANCE_M`].
    pub fn check(&self) -> Result<()> {
        if let Some(h) = self.height_m()
            && !(h.is_finite() && h > 0.0 && h <= MAX_HEIGHT_M)
        {
            return Err(Error::invalid(format!(
                "height target {h} m is not a step height: it must be > 0 and at most {MAX_HEIGHT_M} m",
                h = Num(h)
            )));
        }
        if let Some(d) = self.distance_m()
            && !(d.is_finite() && d > 0.0 && d <= MAX_DISTANCE_M)
        {
            return Err(Error::invalid(format!(
                "distance target {d} m must be > 0 and at most {MAX_DISTANCE_M} m",
                d = Num(d)
            )));
        }
        Ok(())
    }

    /// The known height (m), if any.
    pub fn height_m(&self) -> Option<f64> {
        match *self {
            Self::Height(h) | Self::HeightDistance(h, _) => Some(h),
            _ => None,
        }
    }

    /// The known distance (m), if any.
    pub fn distance_m(&self) -> Option<f64> {
        match *self {
            Self::Distance(d) | Self::HeightDistance(_, d) => Some(d),
            _ => None,
        }
    }

    /// Whether the target is zero terminal velocity.
    pub fn zero_velocity(&self) -> bool {
        *self == Self::ZeroVelocity
    }
}

/// The error of a fit given no target.
pub(crate) fn no_objective() -> Error {
    Error::invalid("no objective: give a height, a distance, or zero velocity")
}

/// The report's form of a target, as it always was: `{height_m, distance_m, zero_velocity}`.
impl Serialize for Target {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Target", 3)?;
        st.serialize_field("height_m", &self.height_m())?;
        st.serialize_field("distance_m", &self.distance_m())?;
        st.serialize_field("zero_velocity", &self.zero_velocity())?;
        st.end()
    }
}

impl Target {
    /// The residual vector (second component NaN when one-dimensional).
    pub(crate) fn residual(&self, d: &Displacement) -> [f64; 2] {
        match *self {
            Self::Height(h) => [d.dz_m - h, f64::NAN],
            Self::Distance(x) => [d.dx_m - x, f64::NAN],
            Self::HeightDistance(h, x) => [d.dz_m - h, d.dx_m - x],
            Self::ZeroVelocity => [d.vx_end_mps, d.vz_end_mps],
        }
    }

    pub(crate) fn is_scalar(&self) -> bool {
        matches!(self, Self::Height(_) | Self::Distance(_))
    }

    pub(crate) fn cost(&self, d: &Displacement) -> f64 {
        let r = self.residual(d);
        if self.is_scalar() {
            r[0] * r[0]
        } else {
            r[0] * r[0] + r[1] * r[1]
        }
    }

    /// The quantity whose sensitivity to S is reported: (dx, dz) for displacements, the
    /// terminal velocity for zero velocity.
    pub(crate) fn tracked(&self, d: &Displacement) -> [f64; 2] {
        match self {
            Self::Height(_) => [d.dz_m, 0.0],
            Self::Distance(_) => [d.dx_m, 0.0],
            Self::HeightDistance(..) => [d.dz_m, d.dx_m],
            Self::ZeroVelocity => [d.vx_end_mps, d.vz_end_mps],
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

pub(crate) fn check_stop(options: &FitOptions, objective: Target) -> Result<()> {
    if let Some(tol) = options.stop_at_error_m {
        if !(tol.is_finite() && tol > 0.0) {
            return Err(Error::invalid(format!(
                "the early-stop tolerance must be > 0 m, got {tol}"
            )));
        }
        if objective == Target::ZeroVelocity {
            return Err(Error::invalid(
                "the early stop needs a displacement target, not zero velocity",
            ));
        }
    }
    Ok(())
}
