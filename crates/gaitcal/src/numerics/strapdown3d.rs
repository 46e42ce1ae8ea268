//! Three-dimensional strapdown for six-axis recordings, one stride at a time.
//!
//! World frame: Z up, X and Y horizontal with an arbitrary heading (each stride starts with
//! yaw 0; stride lengths are horizontal norms). With the attitude q (body → world, nalgebra
//! `UnitQuaternion`), the specific force f and gravity g₀:
//!
//! ```text
//! q(0)      from gravity: the rotation that takes the stance's mean f̄ onto +Z
//! q_{k+1}   = q_k ⊗ exp(½·(ω_k + ω_{k+1})·Δt)    the trapezoid (average-rate) rule
//! a_k       = q_k·f_k − (0, 0, g₀)
//! v, p      cumulative trapezoids; the velocity error e(t) removed (below), p = ∫(v − e)
//! ```
//!
//! The average-rate rule is second-order accurate, as the trapezoid used for every other
//! integral; it is exact for a rotation about a fixed axis at a linearly varying rate and
//! errs by coning terms of order ω³Δt³ otherwise (a 200 Hz foot: below 1e-5 rad a stride).
//!
//! **The velocity error.** The foot is at rest at both ends of the window, so whatever velocity
//! the integral shows there is error. [`Drift::Linear`] takes it as a ramp, `e(t) = v_end·t/T`
//! (the paper's linear de-drift): right for an accelerometer bias or a tilt error, which leak a
//! constant acceleration. On real strides most of the error enters in jumps, at the impacts
//! (the push-off and the landing, where |f| is far from g₀), and a ramp spreads those jumps
//! over the whole stride. With the **impact step** (`impact_step`: off in
//! `Strapdown3dOptions::default()`, on in the stride pipeline's `GaitOptions`) the error is a
//! step H that rises from 0 to 1 between the two rests in proportion to how far |f| is from
//! gravity, with a ramp in the horizontal axes only:
//!
//! ```text
//! e_x,y(t) = β·t + Δ·H(t)    β, Δ by least squares on the rest samples at both ends
//! e_z(t)   = Δ_z·H(t)        Δ_z the mean vertical velocity over the end's rest
//! H(t_k)   = Σ_{i≤k} w_i / Σ w_i,   w_i = | |f_i| − g₀ |^p over the samples between the rests
//! ```
//!
//! (the rests: at least two samples at each end, else the ramp is used). H is 0 in the first
//! rest and 1 in the last, so β and Δ are fitted as for any step; only where the error enters
//! depends on p ([`IMPACT_POWER`]; as p → ∞, a step at the single largest |f|; the shape and
//! the reason for p are in `numerics::impact`). The rests' sums are gathered in the same pass,
//! so the pass stays allocation-free; H's integral is fixed by the window and made with it.
//! Why the axes differ: a tilt error ε of
//! the start attitude leaks gravity into the horizontal at first order (g₀·ε) and into the
//! vertical at second order only (g₀·ε²/2); the vertical's constant leak is the accelerometer's
//! error along gravity, which every stance of a recording measures, so the caller passes as
//! `g0` the gravity the accelerometer reads in the rests. A vertical slope fitted to one
//! stride's rests would measure the foot's own motion there instead (`docs/method.md`, "The
//! velocity error of a stride", has the evidence).
//!
//! **Tilt correction** (on by default). A tilt error ε of the initial attitude (the foot is
//! never quite still in stance) leaks gravity into the horizontal axes, a velocity ramp of
//! slope `β ≈ −g₀·(ε × Z)` that the de-drift removes; what it leaves is the motion rotated by
//! ε, `p ≈ p_true − ε × p_true`. So ε is estimated from the horizontal ramp,
//! `ε = (β_y, −β_x, 0)/g₀` (with the plain ramp `β = v_end/T`), and the displacement rotated
//! back by it. This attributes all of the horizontal ramp to tilt; an accelerometer bias in
//! the horizontal plane is confounded with it, exactly as for the zero-velocity objective.

use nalgebra::{UnitQuaternion, Vector3};

pub use super::impact::IMPACT_POWER;
use super::impact::step_integral;

use super::strapdown::Drift;
use crate::error::{
    Error, Result, ensure_finite, ensure_positive, ensure_six_axis, ensure_six_axis_shape,
};
use crate::units::STANDARD_GRAVITY;

/// Options of the 3-D strapdown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strapdown3dOptions {
    /// Gravity (m/s²). With the impact step: as the accelerometer reads it at rest (module docs).
    pub g0: f64,
    /// Velocity drift handling.
    pub drift: Drift,
    /// Estimate the initial tilt error from the horizontal velocity ramp and rotate the
    /// displacement back (module docs).
    pub tilt_correction: bool,
    /// With [`Drift::Linear`], a step at the impacts (with a ramp in the horizontal axes),
    /// fitted to the rest samples (module docs); the plain ramp when the window has too few.
    pub impact_step: bool,
    /// The power p of the impact step's weights `| |f| − g₀ |^p` (module docs); infinite for
    /// a step at the single largest |f|.
    pub impact_power: f64,
}

impl Default for Strapdown3dOptions {
    fn default() -> Self {
        Self {
            g0: STANDARD_GRAVITY,
            drift: Drift::Linear,
            tilt_correction: true,
            impact_step: false,
            impact_power: IMPACT_POWER,
        }
    }
}

/// The end point of a 3-D pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Displacement3 {
    /// World displacement X, Y, Z (m), after drift handling and tilt correction.
    pub d_m: [f64; 3],
    /// Terminal velocity before drift correction (m/s).
    pub v_end_mps: [f64; 3],
    /// The estimated tilt error (rad), when corrected.
    pub tilt_rad: [f64; 2],
    /// The attitude (body → world) at the window's last sample; with the next window's
    /// [`Strapdown3d::initial_attitude`] it links the two windows' world frames.
    pub attitude_end: UnitQuaternion<f64>,
}

/// One sample of a 3-D pass's path: where the body is and how it is turned, in the window's
/// world frame (Z up, X the heading gravity leaves at the first sample).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Position X, Y, Z (m), as the end point is corrected (drift, tilt).
    pub position_m: [f64; 3],
    /// The attitude (body → world).
    pub attitude: UnitQuaternion<f64>,
}

impl PathPoint {
    /// The heading of the body's x axis in the horizontal plane (rad, from world X toward Y).
    pub fn heading_rad(&self) -> f64 {
        heading_rad(&self.attitude)
    }
}

/// The heading of a rotation: where it turns the x axis in the horizontal plane (rad, from X
/// toward Y). Of `q_end(k)·q0(k + 1)⁻¹`, the rotation between two windows' world frames at the
/// stance they share, it is the heading that turns the later window's frame into the earlier's.
pub fn heading_rad(q: &UnitQuaternion<f64>) -> f64 {
    let x = q * Vector3::x();
    x.y.atan2(x.x)
}

impl Displacement3 {
    /// The horizontal distance (m).
    pub fn horizontal_m(&self) -> f64 {
        self.d_m[0].hypot(self.d_m[1])
    }
}

/// One window of a six-axis recording, prepared for repeated passes over the gyroscope scale.
#[derive(Debug, Clone)]
pub struct Strapdown3d {
    gyro: Vec<Vector3<f64>>,
    acc: Vec<Vector3<f64>>,
    dt: f64,
    q0: UnitQuaternion<f64>,
    options: Strapdown3dOptions,
    /// The velocity-error model, fixed by the window (S changes only β and Δ).
    error_model: ErrorModel,
    /// With the impact step, `∫₀^t_k H dt` at every sample k (the trapezoid); else empty.
    step_integral: Vec<f64>,
}

/// What [`Strapdown3d`] removes as velocity error (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
enum ErrorModel {
    None,
    Ramp,
    /// Samples `0..rest_start` and `n − rest_end..n` are at rest; the step rises between.
    RampAndStep {
        rest_start: usize,
        rest_end: usize,
    },
}

/// The attitude (body → world, heading arbitrary) that takes a stance's mean specific force
/// onto +Z: where every stride starts.
pub fn attitude_from_gravity(gravity_body: [f64; 3]) -> Result<UnitQuaternion<f64>> {
    ensure_finite("gravity reference", &gravity_body)?;
    let up = Vector3::from(gravity_body);
    if up.norm() < 1e-6 {
        return Err(Error::invalid(
            "the gravity reference is zero: the stance reads no specific force",
        ));
    }
    // rotation_between is undefined only for opposite vectors: a sensor upside down.
    Ok(
        UnitQuaternion::rotation_between(&up, &Vector3::z()).unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        }),
    )
}

/// Three axes as one vector per sample.
pub(crate) fn vectors(axes: [&[f64]; 3]) -> Vec<Vector3<f64>> {
    (0..axes[0].len())
        .map(|i| Vector3::new(axes[0][i], axes[1][i], axes[2][i]))
        .collect()
}

/// A stride's six-axis samples and what a 3-D integration of them starts from: the one input
/// of [`Strapdown3d`] and of [`crate::zupt::ZuptSmoother`].
#[derive(Debug, Clone, Copy)]
pub struct SixAxisWindow<'a> {
    /// Gyroscope (rad/s, offset-corrected): x, y, z.
    pub gyro_radps: [&'a [f64]; 3],
    /// Accelerometer (m/s²): x, y, z.
    pub acc_mps2: [&'a [f64]; 3],
    /// Sampling rate (Hz).
    pub rate_hz: f64,
    /// The mean specific force of the stance the window starts from: the gravity reference.
    pub gravity_body: [f64; 3],
    /// The samples at rest (zero velocity) at the window's start and end, the anchors included.
    pub rest: [usize; 2],
}

/// The fewest rest samples at each end for the impact step (a slope needs two).
const MIN_REST_SAMPLES: usize = 2;

impl Strapdown3d {
    /// A window ([`SixAxisWindow`]): its rest samples at each end are what the impact step
    /// fits.
    pub fn new(window: &SixAxisWindow<'_>, options: Strapdown3dOptions) -> Result<Self> {
        ensure_positive("sampling rate (Hz)", window.rate_hz)?;
        ensure_positive("g0", options.g0)?;
        ensure_six_axis("3-D strapdown window", window.gyro_radps, window.acc_mps2)?;
        Self::of_finite(window, options)
    }

    /// [`Strapdown3d::new`] of a window whose samples are known to be finite (a prepared
    /// gait's, checked when the recording was made): its samples are not scanned again.
    pub(crate) fn of_finite(
        window: &SixAxisWindow<'_>,
        options: Strapdown3dOptions,
    ) -> Result<Self> {
        let SixAxisWindow {
            gyro_radps,
            acc_mps2,
            rate_hz,
            gravity_body,
            rest,
        } = *window;
        ensure_positive("sampling rate (Hz)", rate_hz)?;
        ensure_positive("g0", options.g0)?;
        ensure_six_axis_shape("3-D strapdown window", gyro_radps, acc_mps2)?;
        let n = gyro_radps[0].len();
        let q0 = attitude_from_gravity(gravity_body)?;
        let [rest_start, rest_end] = rest;
        let error_model = match options.drift {
            Drift::None => ErrorModel::None,
            Drift::Linear
                if options.impact_step
                    && rest_start >= MIN_REST_SAMPLES
                    && rest_end >= MIN_REST_SAMPLES
                    && rest_start + rest_end < n =>
            {
                ErrorModel::RampAndStep {
                    rest_start,
                    rest_end,
                }
            }
            Drift::Linear => ErrorModel::Ramp,
        };
        let step_integral = match error_model {
            ErrorModel::RampAndStep {
                rest_start,
                rest_end,
            } => step_integral(
                acc_mps2,
                rest_start..n - rest_end,
                options.g0,
                options.impact_power,
                1.0 / rate_hz,
            ),
            _ => Vec::new(),
        };
        Ok(Self {
            gyro: vectors(gyro_radps),
            acc: vectors(acc_mps2),
            dt: 1.0 / rate_hz,
            q0,
            options,
            error_model,
            step_integral,
        })
    }

    /// The attitude (body → world) at the first sample, from the gravity reference; its
    /// heading is arbitrary.
    pub fn initial_attitude(&self) -> UnitQuaternion<f64> {
        self.q0
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.gyro.len()
    }

    /// Always false: a window has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.gyro.is_empty()
    }

    /// The pass: `scale` divides the gyroscope per axis (ω = recorded / S). With `path`, the
    /// de-drifted positions and the attitudes sample by sample as well (before the tilt
    /// correction).
    fn integrate(
        &self,
        scale: [f64; 3],
        path: bool,
    ) -> (Displacement3, Vec<[f64; 3]>, Vec<UnitQuaternion<f64>>) {
        let inv = Vector3::new(1.0 / scale[0], 1.0 / scale[1], 1.0 / scale[2]);
        let (dt, n) = (self.dt, self.gyro.len());
        let gravity = Vector3::new(0.0, 0.0, self.options.g0);
        let mut q = self.q0;
        let mut a_prev = q * self.acc[0] - gravity;
        let (mut v, mut p) = (Vector3::zeros(), Vector3::zeros());
        let mut raw: Vec<Vector3<f64>> = Vec::with_capacity(if path { n } else { 0 });
        let mut attitudes: Vec<UnitQuaternion<f64>> = Vec::with_capacity(raw.capacity());
        if path {
            raw.push(p);
            attitudes.push(q);
        }
        // Least-squares sums of e(t) = β·t + Δ·H over the rest samples (sample 0, where t = 0
        // and v = 0, tells nothing); the end's (shh, shv) also give the vertical step alone.
        let (rest_start, end_rest_from) = match self.error_model {
            ErrorModel::RampAndStep {
                rest_start,
                rest_end,
            } => (rest_start, n - rest_end),
            _ => (0, n),
        };
        let (mut stt, mut sth, mut shh) = (0.0, 0.0, 0.0);
        let (mut stv, mut shv) = (Vector3::zeros(), Vector3::zeros());
        for i in 1..n {
            let w = (self.gyro[i - 1] + self.gyro[i]).component_mul(&inv) * 0.5;
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            let a = q * self.acc[i] - gravity;
            let v_new = v + (a_prev + a) * dt / 2.0;
            p += (v + v_new) * dt / 2.0;
            v = v_new;
            a_prev = a;
            if i < rest_start || i >= end_rest_from {
                let t = i as f64 * dt;
                stt += t * t;
                stv += v * t;
                if i >= end_rest_from {
                    sth += t;
                    shh += 1.0;
                    shv += v;
                }
            }
            if path {
                raw.push(p);
                attitudes.push(q);
            }
        }
        let v_end = v;
        let t_end = (n - 1) as f64 * dt;
        let ramp = v_end / t_end;
        // (β, Δ) of the error model; its integral at sample k is β·t_k²/2 + Δ·E_k, E_k the
        // step's integral (`step_integral`).
        let (beta, step) = match self.error_model {
            ErrorModel::None => (Vector3::zeros(), Vector3::zeros()),
            ErrorModel::Ramp => (ramp, Vector3::zeros()),
            ErrorModel::RampAndStep { .. } => {
                let det = stt * shh - sth * sth;
                if det > 0.0 && det.is_finite() {
                    let mut beta = (stv * shh - shv * sth) / det;
                    let mut step = (shv * stt - stv * sth) / det;
                    // The vertical has no ramp (module docs).
                    beta.z = 0.0;
                    step.z = shv.z / shh;
                    (beta, step)
                } else {
                    (ramp, Vector3::zeros())
                }
            }
        };
        let error_integral = |k: usize| {
            let t = k as f64 * dt;
            beta * (t * t / 2.0) + step * self.step_integral.get(k).copied().unwrap_or(0.0)
        };
        let mut d = p - error_integral(n - 1);
        let mut tilt = [0.0, 0.0];
        if self.options.tilt_correction && t_end > 0.0 {
            let slope = if self.error_model == ErrorModel::None {
                ramp
            } else {
                beta
            };
            let eps = Vector3::new(slope.y, -slope.x, 0.0) / self.options.g0;
            tilt = [eps.x, eps.y];
            d = UnitQuaternion::from_scaled_axis(eps) * d;
        }
        let positions = raw
            .into_iter()
            .enumerate()
            .map(|(k, p)| {
                let p = p - error_integral(k);
                [p.x, p.y, p.z]
            })
            .collect();
        (
            Displacement3 {
                d_m: [d.x, d.y, d.z],
                v_end_mps: [v_end.x, v_end.y, v_end.z],
                tilt_rad: tilt,
                attitude_end: q,
            },
            positions,
            attitudes,
        )
    }

    /// The end point with the gyroscope divided by `scale` per axis.
    pub fn displacement(&self, scale: [f64; 3]) -> Displacement3 {
        self.integrate(scale, false).0
    }

    /// The path (X, Y, Z per sample, de-drifted, before the tilt correction) and the end
    /// point.
    pub fn trajectory(&self, scale: [f64; 3]) -> (Vec<[f64; 3]>, Displacement3) {
        let (d, path, _) = self.integrate(scale, true);
        (path, d)
    }

    /// The path sample by sample, each position and attitude corrected as the end point is
    /// (the tilt correction turns them all: the last position is [`Displacement3::d_m`]), and
    /// the end point.
    pub fn path(&self, scale: [f64; 3]) -> (Vec<PathPoint>, Displacement3) {
        let (d, positions, attitudes) = self.integrate(scale, true);
        let tilt =
            UnitQuaternion::from_scaled_axis(Vector3::new(d.tilt_rad[0], d.tilt_rad[1], 0.0));
        let points = positions
            .iter()
            .zip(&attitudes)
            .map(|(p, q)| PathPoint {
                position_m: (tilt * Vector3::from(*p)).into(),
                attitude: tilt * q,
            })
            .collect();
        (points, d)
    }
}

#[cfg(test)]
#[path = "strapdown3d_tests.rs"]
mod tests;
