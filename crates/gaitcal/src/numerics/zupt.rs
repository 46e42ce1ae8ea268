//! A zero-velocity-aided error-state Kalman filter with a Rauch–Tung–Striebel smoother, one
//! stride at a time: the method of OpenShoe and PyShoe (Nilsson, Skog, Händel), smoothed as in
//! Simón Colomar, Nilsson and Händel, "Smoothing for ZUPT-aided INSs" (IPIN 2012), the
//! formulation gaitmap's `RtsKalman` uses.
//!
//! The nominal state (position p, velocity v, attitude q) is integrated through the window
//! exactly as [`crate::strapdown3d`] does (the average-rate rotation, trapezoids), from the
//! attitude gravity gives at the start. Its error `δx = (δp, δv, δθ)`, nominal minus true
//! (`R_nom = exp([δθ]×)·R_true`), evolves linearly:
//!
//! ```text
//! δp_{k+1} = δp_k + δv_k·Δt
//! δv_{k+1} = δv_k − [R_k f_k]× δθ_k·Δt + w_v       Q_v = (σ_a² + (κ·(|f_k| − g₀))²)·Δt
//! δθ_{k+1} = δθ_k + w_θ                              Q_θ = σ_ω²·Δt
//! ```
//!
//! In the rests at both ends of the window (the stance samples) the foot does not move: the
//! nominal velocity is a measurement of δv with noise σ_z. The forward pass runs the filter
//! open loop (the error is estimated, not fed back), the backward pass smooths it, and the
//! smoothed error is taken off the nominal trajectory. Why the noise grows with |f| − g₀
//! (κ): an accelerometer's errors (scale, misalignment, cross-axis, bandwidth at a 10–17 g
//! landing) scale with what it measures, so the smoother puts the velocity error where the
//! foot's acceleration was large, at the push-off and the landing, and not evenly over the
//! stride as a ramp does. Gyroscope and accelerometer biases are not states: over one stride
//! they are not separable from the attitude and velocity errors, and the recording's offset is
//! removed before (`strides::offset`).

use nalgebra::{SMatrix, SVector, UnitQuaternion, Vector3};

use super::strapdown3d::{Displacement3, PathPoint, SixAxisWindow, attitude_from_gravity, vectors};
use crate::error::{Result, ensure_positive, ensure_six_axis};

type M9 = SMatrix<f64, 9, 9>;
type V9 = SVector<f64, 9>;

/// The noise model of the smoother. The defaults were chosen on the pooled figures of every
/// shared recording (PyShoe's six trials, gaitmap's stairs and walk, both feet), over a grid
/// of the accelerometer noise, κ, the zero-velocity noise and the tilt SD (`docs/accuracy.md`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZuptOptions {
    /// Gravity (m/s²), as the accelerometer reads it at rest.
    pub g0: f64,
    /// Accelerometer white noise (m/s²/√Hz).
    pub acc_noise: f64,
    /// The accelerometer error per unit of |f| − g₀ (dimensionless).
    pub acc_error_per_mps2: f64,
    /// Gyroscope white noise (rad/s/√Hz).
    pub gyro_noise: f64,
    /// Zero-velocity measurement noise (m/s).
    pub zupt_noise_mps: f64,
    /// The initial tilt uncertainty (rad), from gravity in the starting stance.
    pub tilt_sd_rad: f64,
}

impl Default for ZuptOptions {
    fn default() -> Self {
        Self {
            g0: crate::units::STANDARD_GRAVITY,
            acc_noise: 0.02,
            acc_error_per_mps2: 0.05,
            gyro_noise: 0.2_f64.to_radians(),
            zupt_noise_mps: 0.03,
            tilt_sd_rad: 3.0_f64.to_radians(),
        }
    }
}

/// One window, prepared for repeated smoothed passes over the gyroscope scale.
#[derive(Debug, Clone)]
pub struct ZuptSmoother {
    gyro: Vec<Vector3<f64>>,
    acc: Vec<Vector3<f64>>,
    dt: f64,
    q0: UnitQuaternion<f64>,
    /// Velocity process noise per step (m²/s²), S-independent.
    q_v: Vec<f64>,
    /// Samples at rest at the start and at the end.
    rest: [usize; 2],
    options: ZuptOptions,
}

fn skew(v: &Vector3<f64>) -> SMatrix<f64, 3, 3> {
    SMatrix::<f64, 3, 3>::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl ZuptSmoother {
    /// A window ([`SixAxisWindow`]): its rest samples at each end are the smoother's zero
    /// velocity.
    pub fn new(window: &SixAxisWindow<'_>, options: ZuptOptions) -> Result<Self> {
        let SixAxisWindow {
            gyro_radps,
            acc_mps2,
            rate_hz,
            gravity_body,
            rest,
        } = *window;
        ensure_positive("sampling rate (Hz)", rate_hz)?;
        ensure_positive("g0", options.g0)?;
        for (what, v) in [
            ("accelerometer noise", options.acc_noise),
            ("gyroscope noise", options.gyro_noise),
            ("zero-velocity noise", options.zupt_noise_mps),
            ("initial tilt SD", options.tilt_sd_rad),
        ] {
            ensure_positive(what, v)?;
        }
        ensure_six_axis("ZUPT smoother window", gyro_radps, acc_mps2)?;
        let q0 = attitude_from_gravity(gravity_body)?;
        let n = gyro_radps[0].len();
        let dt = 1.0 / rate_hz;
        let acc = vectors(acc_mps2);
        let q_v = acc
            .iter()
            .map(|f| {
                let e = options.acc_error_per_mps2 * (f.norm() - options.g0);
                (options.acc_noise.powi(2) + e * e) * dt
            })
            .collect();
        Ok(Self {
            gyro: vectors(gyro_radps),
            acc,
            dt,
            q0,
            q_v,
            rest: [rest[0].min(n), rest[1].min(n)],
            options,
        })
    }

    /// The attitude (body → world) at the first sample, from the gravity reference.
    pub fn initial_attitude(&self) -> UnitQuaternion<f64> {
        self.q0
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.gyro.len()
    }

    /// True for a window without samples (never: a window has at least two).
    pub fn is_empty(&self) -> bool {
        self.gyro.is_empty()
    }

    /// The smoothed end point with the gyroscope divided by `scale` per axis.
    pub fn displacement(&self, scale: [f64; 3]) -> Displacement3 {
        self.smooth(scale, false).0
    }

    /// The smoothed path sample by sample (the nominal position and attitude less their
    /// smoothed errors, the position's taken relative to the first sample's, so that the last
    /// position is [`Displacement3::d_m`]), and the end point.
    pub fn path(&self, scale: [f64; 3]) -> (Vec<PathPoint>, Displacement3) {
        let (d, points) = self.smooth(scale, true);
        (points, d)
    }

    /// The smoothed pass; with `path`, the smoothed path as well.
    fn smooth(&self, scale: [f64; 3], path: bool) -> (Displacement3, Vec<PathPoint>) {
        let inv = Vector3::new(1.0 / scale[0], 1.0 / scale[1], 1.0 / scale[2]);
        let (dt, n) = (self.dt, self.gyro.len());
        let o = &self.options;
        let gravity = Vector3::new(0.0, 0.0, o.g0);
        let at_rest = |k: usize| k < self.rest[0] || k + self.rest[1] >= n;
        // Forward: the nominal trajectory and the open-loop filter of its error.
        let mut q = self.q0;
        let mut a_prev = q * self.acc[0] - gravity;
        let (mut v, mut p) = (Vector3::zeros(), Vector3::zeros());
        let mut cov = M9::zeros();
        let tilt_var = o.tilt_sd_rad.powi(2);
        cov[(6, 6)] = tilt_var;
        cov[(7, 7)] = tilt_var;
        cov[(8, 8)] = 1e-8;
        cov[(3, 3)] = o.zupt_noise_mps.powi(2);
        cov[(4, 4)] = o.zupt_noise_mps.powi(2);
        cov[(5, 5)] = o.zupt_noise_mps.powi(2);
        let mut err = V9::zeros();
        let mut priors: Vec<(V9, M9)> = Vec::with_capacity(n);
        let mut posts: Vec<(V9, M9)> = Vec::with_capacity(n);
        let mut transitions: Vec<M9> = Vec::with_capacity(n);
        // With `path`, the nominal position and attitude at every sample.
        let mut nominal: Vec<(Vector3<f64>, UnitQuaternion<f64>)> =
            Vec::with_capacity(if path { n } else { 0 });
        if path {
            nominal.push((p, q));
        }
        let r_z = o.zupt_noise_mps.powi(2);
        let q_theta = o.gyro_noise.powi(2) * dt;
        let update = |err: &mut V9, cov: &mut M9, v: &Vector3<f64>| {
            // z = v_nom = δv + noise, one component at a time (H a unit row): no inversion.
            for j in 0..3 {
                let s = cov[(3 + j, 3 + j)] + r_z;
                let gain: V9 = cov.column(3 + j) / s;
                let innovation = v[j] - err[3 + j];
                *err += gain * innovation;
                let row = cov.row(3 + j).into_owned();
                *cov -= gain * row;
            }
            *cov = (*cov + cov.transpose()) * 0.5;
        };
        priors.push((err, cov));
        if at_rest(0) {
            update(&mut err, &mut cov, &v);
        }
        posts.push((err, cov));
        for k in 1..n {
            let w = (self.gyro[k - 1] + self.gyro[k]).component_mul(&inv) * 0.5;
            let rf_prev = q * self.acc[k - 1];
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            let a = q * self.acc[k] - gravity;
            let v_new = v + (a_prev + a) * dt / 2.0;
            p += (v + v_new) * dt / 2.0;
            v = v_new;
            a_prev = a;
            let mut f = M9::identity();
            for j in 0..3 {
                f[(j, 3 + j)] = dt;
            }
            f.fixed_view_mut::<3, 3>(3, 6)
                .copy_from(&(-skew(&rf_prev) * dt));
            err = f * err;
            cov = f * cov * f.transpose();
            for j in 0..3 {
                cov[(j, j)] += 1e-14;
                cov[(3 + j, 3 + j)] += self.q_v[k];
                cov[(6 + j, 6 + j)] += q_theta;
            }
            transitions.push(f);
            if path {
                nominal.push((p, q));
            }
            priors.push((err, cov));
            if at_rest(k) {
                update(&mut err, &mut cov, &v);
            }
            posts.push((err, cov));
        }
        // Backward: Rauch–Tung–Striebel.
        let mut smooth = posts[n - 1];
        let end_error = smooth.0;
        // With `path`, the smoothed error at every sample (where the smoother stops at a
        // singular prior, the earlier samples keep the last one found).
        let mut errors: Vec<V9> = vec![end_error; if path { n } else { 0 }];
        for k in (0..n - 1).rev() {
            let (x_post, p_post) = posts[k];
            let (x_prior, p_prior) = priors[k + 1];
            let Some(inv_prior) = p_prior.try_inverse() else {
                if path {
                    errors[..=k].fill(smooth.0);
                }
                break;
            };
            let c = p_post * transitions[k].transpose() * inv_prior;
            let x = x_post + c * (smooth.0 - x_prior);
            let pk = p_post + c * (smooth.1 - p_prior) * c.transpose();
            smooth = (x, pk);
            if path {
                errors[k] = x;
            }
        }
        let start_error = smooth.0;
        let dp = Vector3::new(end_error[0], end_error[1], end_error[2])
            - Vector3::new(start_error[0], start_error[1], start_error[2]);
        let d = p - dp;
        let dtheta = Vector3::new(end_error[6], end_error[7], end_error[8]);
        let start_p = Vector3::new(start_error[0], start_error[1], start_error[2]);
        let points = nominal
            .iter()
            .zip(&errors)
            .map(|((p, q), e)| {
                let position = p - (Vector3::new(e[0], e[1], e[2]) - start_p);
                PathPoint {
                    position_m: position.into(),
                    attitude: UnitQuaternion::from_scaled_axis(-Vector3::new(e[6], e[7], e[8])) * q,
                }
            })
            .collect();
        (
            Displacement3 {
                d_m: [d.x, d.y, d.z],
                v_end_mps: [v.x, v.y, v.z],
                tilt_rad: [start_error[6], start_error[7]],
                attitude_end: UnitQuaternion::from_scaled_axis(-dtheta) * q,
            },
            points,
        )
    }
}
