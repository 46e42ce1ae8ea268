//! Sagittal-plane strapdown integration (paper §2 and §3.2).
//!
//! With the pitch θ (angle from world X to sensor x, positive toe-up), the specific force
//! `f = (fx, fz)` in the sensor frame and gravity `g₀`:
//!
//! ```text
//! θ(t)  = θ₀ + ∫ ω dt                      ω = (gyro − offset) / S
//! a_X   = cos θ·fx − sin θ·fz
//! a_Z   = sin θ·fx + cos θ·fz − g₀
//! v(t)  = ∫ a dt   − drift correction     (linear: v = 0 at both ends of the window)
//! p(t)  = ∫ v dt
//! ```
//!
//! Every integral is the cumulative trapezoid `y_k = y_{k−1} + Δt·(x_{k−1} + x_k)/2`, as
//! `scipy.integrate.cumulative_trapezoid(x, dx=Δt, initial=0)`, which the paper names as one
//! source of its small systematic error (§4).
//!
//! [`Strapdown`] does the S-independent work once and then offers two passes:
//!
//! * [`Strapdown::trajectory`], the reference: θ, v and p sample by sample, each integral the
//!   cumulative trapezoid above (checked against numpy/scipy in the tests). It runs in blocks
//!   of 256 samples: a block's θ, sine, cosine and world acceleration first, in one vectorised
//!   pass, then the trapezoids in sample order. The linear de-drift needs the end velocity
//!   before the first corrected sample can be written, so a velocity-only pass comes first
//!   (the same sums, so the same bits) and each output sample is then written once, into the
//!   caller's buffers if it gives them ([`Strapdown::trajectory_into`], [`strapdown_into`]:
//!   the Python binding hands numpy's arrays).
//! * [`Strapdown::displacement`], the pass the sensitivity search calls: the end point only, in
//!   one fused, allocation-free, vectorised loop.
//!
//! The fused pass uses that every step after θ is *linear* in the acceleration: the end
//! velocity and the end position of the chained trapezoids (and of the linear de-drift) are
//! fixed weighted sums `v_end = Σ u_k a_k`, `p_end = Σ w_k a_k`, with weights that depend only
//! on the number of samples and Δt, in closed form (a line in k but for the two ends), so the
//! pass reads Φ, fx and fz and nothing else. Each pass is one sine and cosine and six
//! multiply-adds per sample, with no serial dependency between samples, so it vectorises
//! (AVX-512, AVX2 or NEON, chosen at run time). It is the same number as the reference's end
//! point up to rounding (≤ 1e-12 m, `tests/properties.rs`), and the fitted sensitivities of
//! both agree to 1e-9 (`tests/simulator.rs`).
//!
//! Both passes use the same fast sine and cosine (`fused::sin_cos`, within 4e-16 of libm's for
//! |θ| < 50 rad, and libm's own beyond 1e6 rad).

use crate::error::{Error, Num, Result, ensure_finite, ensure_positive};

mod fused;
mod reference;

use crate::units::STANDARD_GRAVITY;
use fused::{Weights, end_point_with_libm, fused_end_point, fused_end_position};
pub use reference::TrajectoryBuffers;
use reference::Window;

/// How the velocity drift is handled before integrating to position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Drift {
    /// No correction: `p = ∫ v`, with `v` straight from the integrated acceleration.
    None,
    /// Subtract the ramp `v_end·(t − t₀)/(t_end − t₀)` so that v = 0 at both ends of the
    /// window, because the foot is at rest there (the default).
    #[default]
    Linear,
}

impl std::str::FromStr for Drift {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "none" => Ok(Self::None),
            "linear" => Ok(Self::Linear),
            other => Err(Error::invalid(format!(
                "unknown drift handling '{other}': expected 'none' or 'linear'"
            ))),
        }
    }
}

impl std::fmt::Display for Drift {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::None => "none",
            Self::Linear => "linear",
        })
    }
}

/// `scipy.integrate.cumulative_trapezoid(y, dx=dx, initial=0)`: the running trapezoidal
/// integral, same length as `y`, starting at 0, with scipy's operation order `dx·(a + b)/2`.
pub fn cumulative_trapezoid(y: &[f64], dx: f64) -> Vec<f64> {
    let mut out = vec![0.0; y.len()];
    cumulative_trapezoid_into(y, dx, &mut out);
    out
}

/// [`cumulative_trapezoid`] into `out` (of y's length).
fn cumulative_trapezoid_into(y: &[f64], dx: f64, out: &mut [f64]) {
    let mut acc = 0.0;
    if let (Some(&first), Some(o)) = (y.first(), out.first_mut()) {
        *o = 0.0;
        let mut prev = first;
        for (&v, o) in y[1..].iter().zip(&mut out[1..]) {
            acc += trapezoid(dx, prev, v);
            *o = acc;
            prev = v;
        }
    }
}

#[inline(always)]
pub(crate) fn trapezoid(dt: f64, a: f64, b: f64) -> f64 {
    dt * (a + b) / 2.0
}

/// Which pass computes an end point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Kernel {
    /// [`Strapdown::displacement`]: fused, vectorised (the default).
    #[default]
    Fused,
    /// [`Strapdown::displacement_reference`]: sample by sample, as the trajectory.
    Reference,
}

/// The end point of a strapdown pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Displacement {
    /// Horizontal displacement X (m), forward positive.
    pub dx_m: f64,
    /// Vertical displacement Z (m), up positive.
    pub dz_m: f64,
    /// Terminal horizontal velocity before any drift correction (m/s).
    pub vx_end_mps: f64,
    /// Terminal vertical velocity before any drift correction (m/s).
    pub vz_end_mps: f64,
}

/// A full sagittal trajectory, sample by sample, from the start of the integration window.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Time from the start of the window (s).
    pub time_s: Vec<f64>,
    /// Pitch θ (rad), toe-up positive.
    pub theta_rad: Vec<f64>,
    /// Horizontal velocity after drift handling (m/s).
    pub vx_mps: Vec<f64>,
    /// Vertical velocity after drift handling (m/s).
    pub vz_mps: Vec<f64>,
    /// Horizontal position (m).
    pub x_m: Vec<f64>,
    /// Vertical position (m).
    pub z_m: Vec<f64>,
    /// The end point (equal to the last samples above).
    pub displacement: Displacement,
}

/// Options of a strapdown pass that do not depend on the data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrapdownOptions {
    /// Gravity g₀ (m/s²).
    pub g0: f64,
    /// Velocity drift handling.
    pub drift: Drift,
}

impl Default for StrapdownOptions {
    fn default() -> Self {
        Self {
            g0: STANDARD_GRAVITY,
            drift: Drift::Linear,
        }
    }
}

/// A strapdown integrator prepared for a repeated search over the gyroscope sensitivity S.
///
/// Construction integrates the raw rate once (`Φ = ∫ rate dt`), because `θ = θ₀ + Φ/S` is
/// linear in 1/S; each pass then needs one sine and cosine per sample. It keeps Φ, fx and fz
/// (24 bytes a sample) and the closed-form weights of the fused pass.
#[derive(Debug, Clone)]
pub struct Strapdown {
    phi: Vec<f64>,
    fx: Vec<f64>,
    fz: Vec<f64>,
    window: WindowConstants,
    weights: Weights,
}

/// What a window's integration needs besides its samples.
#[derive(Debug, Clone, Copy)]
pub(super) struct WindowConstants {
    pub(super) dt: f64,
    pub(super) theta0: f64,
    pub(super) options: StrapdownOptions,
}

/// The sampling rates the strapdown integrates (Hz): outside them a step `1/rate` is no
/// sampling period of a body-worn IMU, and the integration overflows or is meaningless.
pub const MIN_STRAPDOWN_RATE_HZ: f64 = 1.0;
/// See [`MIN_STRAPDOWN_RATE_HZ`].
pub const MAX_STRAPDOWN_RATE_HZ: f64 = 1e6;

/// The checks every window passes: at least two samples, equal lengths, finite values, a
/// plausible rate, finite g₀ and θ₀.
fn check_window(
    rate: &[f64],
    fx: &[f64],
    fz: &[f64],
    rate_hz: f64,
    theta0_rad: f64,
    options: StrapdownOptions,
) -> Result<()> {
    check_window_shape(rate, fx, fz, rate_hz, theta0_rad, options)?;
    ensure_finite("gyroscope rate", rate)?;
    ensure_finite("fx", fx)?;
    ensure_finite("fz", fz)?;
    Ok(())
}

/// A copy of `values`, checked finite on the way (each chunk is checked, then copied from the
/// cache: one read of the input).
fn copy_finite(what: &str, values: &[f64]) -> Result<Vec<f64>> {
    let mut out = Vec::with_capacity(values.len());
    for chunk in values.chunks(512) {
        ensure_finite(what, chunk).map_err(|e| match e {
            Error::NonFinite { what, index, value } => Error::NonFinite {
                what,
                index: index + out.len(),
                value,
            },
            other => other,
        })?;
        out.extend_from_slice(chunk);
    }
    Ok(out)
}

/// [`check_window`] but for the samples' finiteness.
fn check_window_shape(
    rate: &[f64],
    fx: &[f64],
    fz: &[f64],
    rate_hz: f64,
    theta0_rad: f64,
    options: StrapdownOptions,
) -> Result<()> {
    if rate.len() < 2 {
        return Err(Error::TooShort {
            what: "strapdown window".into(),
            len: rate.len(),
            min: 2,
        });
    }
    for (what, v) in [("fx", fx), ("fz", fz)] {
        if v.len() != rate.len() {
            return Err(Error::LengthMismatch {
                what: what.into(),
                expected: rate.len(),
                found: v.len(),
            });
        }
    }
    ensure_positive("sampling rate (Hz)", rate_hz)?;
    if !(MIN_STRAPDOWN_RATE_HZ..=MAX_STRAPDOWN_RATE_HZ).contains(&rate_hz) {
        return Err(Error::invalid(format!(
            "a sampling rate of {rate_hz} Hz is implausible for a body-worn IMU \
             ({MIN_STRAPDOWN_RATE_HZ}–{MAX_STRAPDOWN_RATE_HZ} Hz): its integration would not \
             be finite",
            rate_hz = Num(rate_hz)
        )));
    }
    ensure_positive("g0", options.g0)?;
    if !theta0_rad.is_finite() {
        return Err(Error::invalid(format!(
            "initial pitch must be finite, got {theta0_rad}"
        )));
    }
    Ok(())
}

/// `∫₀^{t_i}` of the unit ramp `(t − t₀)/(t_end − t₀)` over a window of `last + 1` samples:
/// the chained trapezoids `Σ Δt·((j−1)/L + j/L)/2 = Δt·i²/(2L)`, in closed form, computed as
/// `(i/L)·(i·Δt/2)` from the ramp `i/L` itself (one division a sample; at i = L exactly the
/// ramp's integral `L·Δt/2`).
#[inline(always)]
pub(super) fn ramp_cumulative(dt: f64, i: usize, last: f64) -> f64 {
    ramp_from(i as f64 / last, dt, i)
}

#[inline(always)]
pub(super) fn ramp_from(ramp: f64, dt: f64, i: usize) -> f64 {
    ramp * (i as f64 * (dt / 2.0))
}

impl Strapdown {
    /// Prepares the integration of one window.
    ///
    /// `rate` is the offset-corrected gyroscope signal scaled so that `ω [rad/s] = rate / S`
    /// (for a `_dps` input with S = 1 that is the rate in rad/s); `fx`, `fz` are the specific
    /// force in m/s²; `theta0_rad` is the initial pitch (from gravity in the still period).
    pub fn new(
        rate: &[f64],
        fx: &[f64],
        fz: &[f64],
        rate_hz: f64,
        theta0_rad: f64,
        options: StrapdownOptions,
    ) -> Result<Self> {
        check_window_shape(rate, fx, fz, rate_hz, theta0_rad, options)?;
        let dt = 1.0 / rate_hz;
        let phi = cumulative_trapezoid(rate, dt);
        let max_abs_phi = phi.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        // A non-finite rate makes Φ non-finite from there on, to its last sample (a running
        // sum that meets ±∞ or NaN stays so; `max` would skip a NaN).
        if !phi[phi.len() - 1].is_finite() || !max_abs_phi.is_finite() {
            ensure_finite("gyroscope rate", rate)?;
        }
        let (fx, fz) = (copy_finite("fx", fx)?, copy_finite("fz", fz)?);
        let n = phi.len();
        let ramp_integral = ramp_cumulative(dt, n - 1, (n - 1) as f64);
        Ok(Self {
            weights: Weights::new(n, dt, ramp_integral, options, max_abs_phi),
            phi,
            fx,
            fz,
            window: WindowConstants {
                dt,
                theta0: theta0_rad,
                options,
            },
        })
    }

    fn window(&self) -> Window<'_> {
        Window {
            n: self.phi.len(),
            phi: &self.phi,
            fx: &self.fx,
            fz: &self.fz,
            c: self.window,
            max_abs_phi: self.weights.max_abs_phi,
        }
    }

    /// Number of samples in the window.
    pub fn len(&self) -> usize {
        self.phi.len()
    }

    /// Always false: a window has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.phi.is_empty()
    }

    /// The sample interval (s).
    pub fn dt(&self) -> f64 {
        self.window.dt
    }

    /// The initial pitch (rad).
    pub fn theta0_rad(&self) -> f64 {
        self.window.theta0
    }

    /// The pitch at the end of the window for sensitivity S (rad).
    pub fn final_pitch_rad(&self, sensitivity: f64) -> f64 {
        self.window.theta0 + self.phi[self.phi.len() - 1] * (1.0 / sensitivity)
    }

    /// The end point for sensitivity S by the fused pass (module docs): allocation-free, one
    /// loop, vectorised. This is the pass the sensitivity search calls.
    pub fn displacement(&self, sensitivity: f64) -> Displacement {
        let inv_s = 1.0 / sensitivity;
        let (w, theta0) = (&self.weights, self.window.theta0);
        let [px, pz, vx, vz] = if fast_sine_holds(theta0, w.max_abs_phi, inv_s) {
            fused_end_point(&self.phi, &self.fx, &self.fz, theta0, inv_s, w)
        } else {
            end_point_with_libm::<true>(&self.phi, &self.fx, &self.fz, theta0, inv_s, w)
        };
        Displacement {
            dx_m: px,
            dz_m: pz - w.gravity_w,
            vx_end_mps: vx,
            vz_end_mps: vz - w.gravity_u,
        }
    }

    /// Keeps only what the end position needs ([`EndPosition`]).
    pub fn into_end_position(self) -> EndPosition {
        EndPosition {
            phi: self.phi,
            fx: self.fx,
            fz: self.fz,
            theta0: self.window.theta0,
            weights: self.weights,
        }
    }

    /// The end point by the chosen pass.
    pub fn end_point(&self, sensitivity: f64, kernel: Kernel) -> Displacement {
        match kernel {
            Kernel::Fused => self.displacement(sensitivity),
            Kernel::Reference => self.displacement_reference(sensitivity),
        }
    }

    /// The end point by the reference integration, sample by sample, with no allocation: the
    /// same number as [`Strapdown::trajectory`]'s last sample, bit for bit.
    pub fn displacement_reference(&self, sensitivity: f64) -> Displacement {
        self.window().end_point(sensitivity)
    }

    /// The whole trajectory for sensitivity S.
    pub fn trajectory(&self, sensitivity: f64) -> Trajectory {
        Trajectory::filled(self.len(), |out| self.fill(sensitivity, out))
    }

    /// [`Strapdown::trajectory`] into the caller's buffers, one slot per sample in each.
    pub fn trajectory_into(
        &self,
        sensitivity: f64,
        out: TrajectoryBuffers<'_>,
    ) -> Result<Displacement> {
        out.check_len(self.len())?;
        Ok(self.fill(sensitivity, out))
    }

    fn fill(&self, sensitivity: f64, out: TrajectoryBuffers<'_>) -> Displacement {
        out.theta_rad.copy_from_slice(&self.phi);
        self.window().trajectory_into(sensitivity, out)
    }
}

/// Whether the fast sine is accurate for every pitch of a pass: |θ| < 1e6 rad (no foot turns
/// that far; beyond it libm's sine keeps the number right).
pub(super) fn fast_sine_holds(theta0: f64, max_abs_phi: f64, inv_s: f64) -> bool {
    let bound = theta0.abs() + max_abs_phi * inv_s.abs();
    bound < 1e6
}

/// The end position of one window as a function of S, and nothing else: what a fit keeps of
/// a trial to compute its error at the mean sensitivity (Φ, fx and fz: 24 bytes a sample).
#[derive(Debug, Clone)]
pub struct EndPosition {
    phi: Vec<f64>,
    fx: Vec<f64>,
    fz: Vec<f64>,
    theta0: f64,
    weights: Weights,
}

impl EndPosition {
    /// The end position (dx, dz) in m at sensitivity S: the same bits as
    /// [`Strapdown::displacement`] gives for it.
    pub fn at(&self, sensitivity: f64) -> (f64, f64) {
        let inv_s = 1.0 / sensitivity;
        let w = &self.weights;
        let [px, pz] = if fast_sine_holds(self.theta0, w.max_abs_phi, inv_s) {
            fused_end_position(&self.phi, &self.fx, &self.fz, self.theta0, inv_s, w)
        } else {
            let [px, pz, _, _] =
                end_point_with_libm::<false>(&self.phi, &self.fx, &self.fz, self.theta0, inv_s, w);
            [px, pz]
        };
        (px, pz - w.gravity_w)
    }

    /// Heap bytes held.
    pub fn bytes(&self) -> usize {
        (self.phi.len() + self.fx.len() + self.fz.len()) * std::mem::size_of::<f64>()
    }
}

/// One-shot strapdown of a window with the rate already in rad/s (S = 1): the form the Python
/// binding exposes as `gaitcal.strapdown`. It borrows fx and fz rather than copying them.
pub fn strapdown(
    omega_radps: &[f64],
    fx_mps2: &[f64],
    fz_mps2: &[f64],
    rate_hz: f64,
    theta0_rad: f64,
    options: StrapdownOptions,
) -> Result<Trajectory> {
    check_window(omega_radps, fx_mps2, fz_mps2, rate_hz, theta0_rad, options)?;
    Ok(Trajectory::filled(omega_radps.len(), |out| {
        one_shot(
            omega_radps,
            fx_mps2,
            fz_mps2,
            rate_hz,
            theta0_rad,
            options,
            out,
        )
    }))
}

/// [`strapdown`] into the caller's buffers, one slot per sample in each: no allocation.
pub fn strapdown_into(
    omega_radps: &[f64],
    fx_mps2: &[f64],
    fz_mps2: &[f64],
    rate_hz: f64,
    theta0_rad: f64,
    options: StrapdownOptions,
    out: TrajectoryBuffers<'_>,
) -> Result<Displacement> {
    check_window_shape(omega_radps, fx_mps2, fz_mps2, rate_hz, theta0_rad, options)?;
    out.check_len(omega_radps.len())?;
    finite_or_named(
        one_shot(
            omega_radps,
            fx_mps2,
            fz_mps2,
            rate_hz,
            theta0_rad,
            options,
            out,
        ),
        [omega_radps, fx_mps2, fz_mps2],
    )
}

/// A non-finite input makes the end point non-finite (a running sum that meets ±∞ or NaN stays
/// so), so the inputs are searched for it only then, and named in the error: the pass reads
/// each input once instead of twice.
fn finite_or_named(d: Displacement, inputs: [&[f64]; 3]) -> Result<Displacement> {
    if [d.dx_m, d.dz_m, d.vx_end_mps, d.vz_end_mps]
        .iter()
        .all(|v| v.is_finite())
    {
        return Ok(d);
    }
    for (what, v) in ["gyroscope rate", "fx", "fz"].into_iter().zip(inputs) {
        ensure_finite(what, v)?;
    }
    Ok(d)
}

/// The one-shot trajectory of a checked window: Φ goes straight into the θ buffer.
fn one_shot(
    omega_radps: &[f64],
    fx_mps2: &[f64],
    fz_mps2: &[f64],
    rate_hz: f64,
    theta0_rad: f64,
    options: StrapdownOptions,
    out: TrajectoryBuffers<'_>,
) -> Displacement {
    let dt = 1.0 / rate_hz;
    cumulative_trapezoid_into(omega_radps, dt, out.theta_rad);
    let max_abs_phi = out.theta_rad.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    Window {
        n: omega_radps.len(),
        phi: &[],
        fx: fx_mps2,
        fz: fz_mps2,
        c: WindowConstants {
            dt,
            theta0: theta0_rad,
            options,
        },
        max_abs_phi,
    }
    .trajectory_into(1.0, out)
}

#[cfg(test)]
mod tests;
