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
//!   cumulative trapezoid above (checked against numpy/scipy in the tests);
//! * [`Strapdown::displacement`], the pass the sensitivity search calls: the end point only, in
//!   one fused, allocation-free, vectorised loop.
//!
//! The fused pass uses that every step after θ is *linear* in the acceleration: the end
//! velocity and the end position of the chained trapezoids (and of the linear de-drift) are
//! fixed weighted sums `v_end = Σ u_k a_k`, `p_end = Σ w_k a_k`, with weights that depend only
//! on the number of samples and Δt. The weights are computed once; each pass is then one sine
//! and cosine and eight multiply-adds per sample, with no serial dependency between samples, so
//! it vectorises (AVX-512, AVX2 or NEON, chosen at run time). It is the same number as the
//! reference's end point up to rounding (≤ 1e-12 m, `tests/properties.rs`), and the fitted
//! sensitivities of both agree to 1e-9 (`tests/simulator.rs`).

use crate::error::{Error, Result, ensure_finite, ensure_positive};

mod fused;

use crate::units::STANDARD_GRAVITY;
use fused::{Weighted, fused_end_point, fused_end_position, weighted_with_libm};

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
    let mut out = Vec::with_capacity(y.len());
    let mut acc = 0.0;
    if let Some(&first) = y.first() {
        out.push(0.0);
        let mut prev = first;
        for &v in &y[1..] {
            acc += trapezoid(dx, prev, v);
            out.push(acc);
            prev = v;
        }
    }
    out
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
/// linear in 1/S; each pass then needs one sine and cosine per sample.
#[derive(Debug, Clone)]
pub struct Strapdown {
    phi: Vec<f64>,
    fx: Vec<f64>,
    fz: Vec<f64>,
    dt: f64,
    theta0: f64,
    options: StrapdownOptions,
    /// ∫ of the unit ramp (t − t₀)/(t_end − t₀) over the window, for the linear drift term.
    ramp_integral: f64,
    /// The fused pass's weighted forces: w·fx, w·fz (end position) and u·fx, u·fz (end
    /// velocity), and the gravity terms g₀·Σw, g₀·Σu.
    weighted: Weighted,
}

/// The sampling rates the strapdown integrates (Hz): outside them a step `1/rate` is no
/// sampling period of a body-worn IMU, and the integration overflows or is meaningless.
pub const MIN_STRAPDOWN_RATE_HZ: f64 = 1.0;
/// See [`MIN_STRAPDOWN_RATE_HZ`].
pub const MAX_STRAPDOWN_RATE_HZ: f64 = 1e6;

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
        ensure_finite("gyroscope rate", rate)?;
        ensure_finite("fx", fx)?;
        ensure_finite("fz", fz)?;
        ensure_positive("sampling rate (Hz)", rate_hz)?;
        if !(MIN_STRAPDOWN_RATE_HZ..=MAX_STRAPDOWN_RATE_HZ).contains(&rate_hz) {
            return Err(Error::invalid(format!(
                "a sampling rate of {rate_hz} Hz is implausible for a body-worn IMU \
                 ({MIN_STRAPDOWN_RATE_HZ}–{MAX_STRAPDOWN_RATE_HZ} Hz): its integration would not \
                 be finite"
            )));
        }
        ensure_positive("g0", options.g0)?;
        if !theta0_rad.is_finite() {
            return Err(Error::invalid(format!(
                "initial pitch must be finite, got {theta0_rad}"
            )));
        }
        let dt = 1.0 / rate_hz;
        let last = (rate.len() - 1) as f64;
        let mut ramp_integral = 0.0;
        for i in 1..rate.len() {
            ramp_integral += trapezoid(dt, (i - 1) as f64 / last, i as f64 / last);
        }
        let phi = cumulative_trapezoid(rate, dt);
        let weighted = Weighted::new(&phi, fx, fz, dt, ramp_integral, options);
        Ok(Self {
            phi,
            fx: fx.to_vec(),
            fz: fz.to_vec(),
            dt,
            theta0: theta0_rad,
            options,
            ramp_integral,
            weighted,
        })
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
        self.dt
    }

    /// The initial pitch (rad).
    pub fn theta0_rad(&self) -> f64 {
        self.theta0
    }

    /// The pitch at the end of the window for sensitivity S (rad).
    pub fn final_pitch_rad(&self, sensitivity: f64) -> f64 {
        self.theta0 + self.phi[self.phi.len() - 1] * (1.0 / sensitivity)
    }

    /// The reference integration, sample by sample: `sink(i, θ, v_raw, p_raw)` sees every
    /// sample.
    #[inline(always)]
    fn integrate(
        &self,
        sensitivity: f64,
        mut sink: impl FnMut(usize, f64, [f64; 2], [f64; 2]),
    ) -> ([f64; 2], [f64; 2]) {
        let inv_s = 1.0 / sensitivity;
        let (dt, g0) = (self.dt, self.options.g0);
        let world = |i: usize| {
            let theta = self.theta0 + self.phi[i] * inv_s;
            let (s, c) = theta.sin_cos();
            let (fx, fz) = (self.fx[i], self.fz[i]);
            (theta, [c * fx - s * fz, s * fx + c * fz - g0])
        };
        let (theta, mut a_prev) = world(0);
        let mut v = [0.0; 2];
        let mut p = [0.0; 2];
        sink(0, theta, v, p);
        for i in 1..self.phi.len() {
            let (theta, a) = world(i);
            let v_new = [
                v[0] + trapezoid(dt, a_prev[0], a[0]),
                v[1] + trapezoid(dt, a_prev[1], a[1]),
            ];
            p = [
                p[0] + trapezoid(dt, v[0], v_new[0]),
                p[1] + trapezoid(dt, v[1], v_new[1]),
            ];
            v = v_new;
            a_prev = a;
            sink(i, theta, v, p);
        }
        (v, p)
    }

    fn corrected_end(&self, v_end: [f64; 2], p_raw: [f64; 2]) -> Displacement {
        let (dx, dz) = match self.options.drift {
            Drift::None => (p_raw[0], p_raw[1]),
            Drift::Linear => (
                p_raw[0] - v_end[0] * self.ramp_integral,
                p_raw[1] - v_end[1] * self.ramp_integral,
            ),
        };
        Displacement {
            dx_m: dx,
            dz_m: dz,
            vx_end_mps: v_end[0],
            vz_end_mps: v_end[1],
        }
    }

    /// The end point for sensitivity S by the fused pass (module docs): allocation-free, one
    /// loop, vectorised. This is the pass the sensitivity search calls.
    pub fn displacement(&self, sensitivity: f64) -> Displacement {
        let inv_s = 1.0 / sensitivity;
        let w = &self.weighted;
        // Far outside any foot's pitch the fast sine loses accuracy: use libm's.
        let bound = self.theta0.abs() + w.max_abs_phi * inv_s.abs();
        let [px, pz, vx, vz] = if bound.is_nan() || bound >= 1e6 {
            weighted_with_libm::<true>(
                &self.phi,
                self.theta0,
                inv_s,
                &w.wfx,
                &w.wfz,
                &w.ufx,
                &w.ufz,
            )
        } else {
            fused_end_point(
                &self.phi,
                self.theta0,
                inv_s,
                &w.wfx,
                &w.wfz,
                &w.ufx,
                &w.ufz,
            )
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
            wfx: self.weighted.wfx,
            wfz: self.weighted.wfz,
            theta0: self.theta0,
            gravity_w: self.weighted.gravity_w,
            max_abs_phi: self.weighted.max_abs_phi,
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
        let (v_end, p_raw) = self.integrate(sensitivity, |_, _, _, _| {});
        self.corrected_end(v_end, p_raw)
    }

    /// The whole trajectory for sensitivity S.
    pub fn trajectory(&self, sensitivity: f64) -> Trajectory {
        let n = self.phi.len();
        let mut theta = Vec::with_capacity(n);
        let mut v_raw = Vec::with_capacity(n);
        let mut p_raw = Vec::with_capacity(n);
        let (v_end, p_end) = self.integrate(sensitivity, |_, th, v, p| {
            theta.push(th);
            v_raw.push(v);
            p_raw.push(p);
        });
        let displacement = self.corrected_end(v_end, p_end);
        let linear = self.options.drift == Drift::Linear;
        let last = (n - 1) as f64;
        let (mut vx, mut vz, mut x, mut z) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let mut ramp_cum = 0.0;
        for i in 0..n {
            let r = i as f64 / last;
            if i > 0 {
                ramp_cum += trapezoid(self.dt, (i - 1) as f64 / last, r);
            }
            let (v, p) = (v_raw[i], p_raw[i]);
            if linear {
                vx.push(v[0] - v_end[0] * r);
                vz.push(v[1] - v_end[1] * r);
                x.push(p[0] - v_end[0] * ramp_cum);
                z.push(p[1] - v_end[1] * ramp_cum);
            } else {
                vx.push(v[0]);
                vz.push(v[1]);
                x.push(p[0]);
                z.push(p[1]);
            }
        }
        let time_s = (0..n).map(|i| i as f64 * self.dt).collect();
        Trajectory {
            time_s,
            theta_rad: theta,
            vx_mps: vx,
            vz_mps: vz,
            x_m: x,
            z_m: z,
            displacement,
        }
    }
}

/// The end position of one window as a function of S, and nothing else: what a fit keeps of
/// a trial to compute its error at the mean sensitivity (3 numbers per sample, not 7).
#[derive(Debug, Clone)]
pub struct EndPosition {
    phi: Vec<f64>,
    wfx: Vec<f64>,
    wfz: Vec<f64>,
    theta0: f64,
    gravity_w: f64,
    max_abs_phi: f64,
}

impl EndPosition {
    /// The end position (dx, dz) in m at sensitivity S: the same bits as
    /// [`Strapdown::displacement`] gives for it.
    pub fn at(&self, sensitivity: f64) -> (f64, f64) {
        let inv_s = 1.0 / sensitivity;
        let bound = self.theta0.abs() + self.max_abs_phi * inv_s.abs();
        let [px, pz] = if bound.is_nan() || bound >= 1e6 {
            let [px, pz, _, _] = weighted_with_libm::<false>(
                &self.phi,
                self.theta0,
                inv_s,
                &self.wfx,
                &self.wfz,
                &[],
                &[],
            );
            [px, pz]
        } else {
            fused_end_position(&self.phi, self.theta0, inv_s, &self.wfx, &self.wfz)
        };
        (px, pz - self.gravity_w)
    }

    /// Heap bytes held.
    pub fn bytes(&self) -> usize {
        (self.phi.len() + self.wfx.len() + self.wfz.len()) * std::mem::size_of::<f64>()
    }
}

/// One-shot strapdown of a window with the rate already in rad/s (S = 1): the form the Python
/// binding exposes as `gaitcal.strapdown`.
pub fn strapdown(
    omega_radps: &[f64],
    fx_mps2: &[f64],
    fz_mps2: &[f64],
    rate_hz: f64,
    theta0_rad: f64,
    options: StrapdownOptions,
) -> Result<Trajectory> {
    Ok(
        Strapdown::new(omega_radps, fx_mps2, fz_mps2, rate_hz, theta0_rad, options)?
            .trajectory(1.0),
    )
}

#[cfg(test)]
mod tests;
