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
//! v, p      cumulative trapezoids; v de-drifted linearly to 0 at both ends (the foot is at rest)
//! ```
//!
//! The average-rate rule is second-order accurate, as the trapezoid used for every other
//! integral; it is exact for a rotation about a fixed axis at a linearly varying rate and
//! errs by coning terms of order ω³Δt³ otherwise (a 200 Hz foot: below 1e-5 rad a stride).
//!
//! **Tilt correction** (on by default). A tilt error ε of the initial attitude (the foot is
//! never quite still in stance) leaks gravity into the horizontal axes, a velocity ramp
//! `v_end ≈ −g₀·(ε × Z)·T` that the linear de-drift removes; what it leaves is the motion
//! rotated by ε, `p ≈ p_true − ε × p_true`. So ε is estimated from the terminal horizontal
//! velocity before de-drift, `ε = (v_y, −v_x, 0)/(g₀T)`, and the displacement rotated back by
//! it. This attributes all of the horizontal velocity error to tilt; an accelerometer bias in
//! the horizontal plane is confounded with it, exactly as for the zero-velocity objective.

use nalgebra::{UnitQuaternion, Vector3};

use crate::error::{Error, Result, ensure_finite, ensure_positive, ensure_six_axis};
use crate::strapdown::{Drift, STANDARD_GRAVITY};

/// Options of the 3-D strapdown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Strapdown3dOptions {
    /// Gravity (m/s²).
    pub g0: f64,
    /// Velocity drift handling.
    pub drift: Drift,
    /// Estimate the initial tilt error from the terminal velocity and rotate the displacement
    /// back (module docs).
    pub tilt_correction: bool,
}

impl Default for Strapdown3dOptions {
    fn default() -> Self {
        Self {
            g0: STANDARD_GRAVITY,
            drift: Drift::Linear,
            tilt_correction: true,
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
}

impl Strapdown3d {
    /// A window: gyroscope (rad/s, offset-corrected) and accelerometer (m/s²) samples, and the
    /// mean specific force of the stance it starts from (the gravity reference).
    pub fn new(
        gyro_radps: [&[f64]; 3],
        acc_mps2: [&[f64]; 3],
        rate_hz: f64,
        gravity_body: [f64; 3],
        options: Strapdown3dOptions,
    ) -> Result<Self> {
        ensure_positive("sampling rate (Hz)", rate_hz)?;
        ensure_positive("g0", options.g0)?;
        ensure_six_axis("3-D strapdown window", gyro_radps, acc_mps2)?;
        let n = gyro_radps[0].len();
        ensure_finite("gravity reference", &gravity_body)?;
        let up = Vector3::from(gravity_body);
        if up.norm() < 1e-6 {
            return Err(Error::invalid(
                "the gravity reference is zero: the stance reads no specific force",
            ));
        }
        // rotation_between is undefined only for opposite vectors: a sensor upside down.
        let q0 = UnitQuaternion::rotation_between(&up, &Vector3::z()).unwrap_or_else(|| {
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
        });
        Ok(Self {
            gyro: (0..n)
                .map(|i| Vector3::new(gyro_radps[0][i], gyro_radps[1][i], gyro_radps[2][i]))
                .collect(),
            acc: (0..n)
                .map(|i| Vector3::new(acc_mps2[0][i], acc_mps2[1][i], acc_mps2[2][i]))
                .collect(),
            dt: 1.0 / rate_hz,
            q0,
            options,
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
    /// de-drifted positions sample by sample as well (before the tilt correction).
    fn integrate(&self, scale: [f64; 3], path: bool) -> (Displacement3, Vec<[f64; 3]>) {
        let inv = Vector3::new(1.0 / scale[0], 1.0 / scale[1], 1.0 / scale[2]);
        let (dt, n) = (self.dt, self.gyro.len());
        let gravity = Vector3::new(0.0, 0.0, self.options.g0);
        let last = (n - 1) as f64;
        let mut q = self.q0;
        let mut a_prev = q * self.acc[0] - gravity;
        let (mut v, mut p) = (Vector3::zeros(), Vector3::zeros());
        let mut ramp = 0.0;
        let mut raw: Vec<(Vector3<f64>, Vector3<f64>, f64)> =
            Vec::with_capacity(if path { n } else { 0 });
        if path {
            raw.push((v, p, ramp));
        }
        for i in 1..n {
            let w = (self.gyro[i - 1] + self.gyro[i]).component_mul(&inv) * 0.5;
            q *= UnitQuaternion::from_scaled_axis(w * dt);
            let a = q * self.acc[i] - gravity;
            let v_new = v + (a_prev + a) * dt / 2.0;
            p += (v + v_new) * dt / 2.0;
            ramp += dt * ((i - 1) as f64 / last + i as f64 / last) / 2.0;
            v = v_new;
            a_prev = a;
            if path {
                raw.push((v, p, ramp));
            }
        }
        let v_end = v;
        let linear = self.options.drift == Drift::Linear;
        let mut d = if linear { p - v_end * ramp } else { p };
        let mut tilt = [0.0, 0.0];
        let t = last * dt;
        if self.options.tilt_correction && t > 0.0 {
            let eps = Vector3::new(v_end.y, -v_end.x, 0.0) / (self.options.g0 * t);
            tilt = [eps.x, eps.y];
            d = UnitQuaternion::from_scaled_axis(eps) * d;
        }
        let positions = raw
            .into_iter()
            .map(|(_, p, r)| {
                let p = if linear { p - v_end * r } else { p };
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
        )
    }

    /// The end point with the gyroscope divided by `scale` per axis.
    pub fn displacement(&self, scale: [f64; 3]) -> Displacement3 {
        self.integrate(scale, false).0
    }

    /// The path (X, Y, Z per sample, de-drifted) and the end point.
    pub fn trajectory(&self, scale: [f64; 3]) -> (Vec<[f64; 3]>, Displacement3) {
        let (d, path) = self.integrate(scale, true);
        (path, d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rigid body on a known smooth path and attitude: the strapdown must recover its
    /// displacement (the specific force and body rate are computed from the truth).
    #[test]
    fn recovers_a_known_3d_motion() {
        let fs = 200.0;
        let t_total = 1.2;
        let n = (t_total * fs) as usize + 1;
        let path = |t: f64| {
            let u = t / t_total;
            let mj = 10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5);
            let b = 64.0 * u.powi(3) * (1.0 - u).powi(3);
            Vector3::new(1.4 * mj, 0.2 * b, 0.1 * b)
        };
        let attitude = |t: f64| {
            let u = t / t_total;
            let b = 64.0 * u.powi(3) * (1.0 - u).powi(3);
            UnitQuaternion::from_euler_angles(
                0.3 * b,
                -0.8 * (2.0 * std::f64::consts::PI * u).sin() * b,
                0.2 * b,
            ) * UnitQuaternion::from_euler_angles(0.1, -0.7, 0.0)
        };
        let h = 1e-5;
        let g = Vector3::new(0.0, 0.0, STANDARD_GRAVITY);
        let (mut gyro, mut acc): ([Vec<f64>; 3], [Vec<f64>; 3]) = Default::default();
        for i in 0..n {
            let t = i as f64 / fs;
            let a = (path(t + h) - 2.0 * path(t) + path(t - h)) / (h * h);
            let q = attitude(t);
            let f = q.inverse() * (a + g);
            let w = (attitude(t - h).inverse() * attitude(t + h)).scaled_axis() / (2.0 * h);
            for k in 0..3 {
                gyro[k].push(w[k]);
                acc[k].push(f[k]);
            }
        }
        let f0 = [acc[0][0], acc[1][0], acc[2][0]];
        for tilt in [false, true] {
            let sd = Strapdown3d::new(
                [&gyro[0], &gyro[1], &gyro[2]],
                [&acc[0], &acc[1], &acc[2]],
                fs,
                f0,
                Strapdown3dOptions {
                    tilt_correction: tilt,
                    ..Default::default()
                },
            )
            .unwrap();
            let d = sd.displacement([1.0; 3]);
            // The start attitude from gravity has yaw 0; the true one has none either.
            assert!((d.horizontal_m() - 1.4).abs() < 2e-3, "{tilt}: {d:?}");
            assert!(d.d_m[2].abs() < 2e-3, "{tilt}: {d:?}");
            let (p, d2) = sd.trajectory([1.0; 3]);
            assert_eq!(p.len(), n);
            assert_eq!(d, d2);
        }
    }

    #[test]
    fn at_rest_it_goes_nowhere_and_bad_input_is_an_error() {
        let n = 50;
        let z = vec![0.0; n];
        let f = [vec![1.0; n], vec![0.5; n], vec![9.7; n]];
        let sd = Strapdown3d::new(
            [&z, &z, &z],
            [&f[0], &f[1], &f[2]],
            100.0,
            [1.0, 0.5, 9.7],
            Strapdown3dOptions::default(),
        )
        .unwrap();
        let d = sd.displacement([1.0; 3]);
        assert!(d.d_m.iter().all(|v| v.abs() < 1e-9), "{d:?}");
        assert!(
            Strapdown3d::new(
                [&z, &z, &z[..3]],
                [&f[0], &f[1], &f[2]],
                100.0,
                [0.0, 0.0, 9.8],
                Strapdown3dOptions::default()
            )
            .is_err()
        );
        assert!(
            Strapdown3d::new(
                [&z, &z, &z],
                [&f[0], &f[1], &f[2]],
                100.0,
                [0.0, 0.0, 0.0],
                Strapdown3dOptions::default()
            )
            .is_err()
        );
        assert!(
            Strapdown3d::new(
                [&z[..1], &z[..1], &z[..1]],
                [&z[..1], &z[..1], &z[..1]],
                100.0,
                [0.0, 0.0, 9.8],
                Strapdown3dOptions::default()
            )
            .is_err()
        );
        let upside_down = Strapdown3d::new(
            [&z, &z, &z],
            [&z, &z, &vec![-9.8; n]],
            100.0,
            [0.0, 0.0, -9.8],
            Strapdown3dOptions::default(),
        )
        .unwrap();
        assert!(upside_down.displacement([1.0; 3]).d_m[2].abs() < 1e-9);
    }
}
