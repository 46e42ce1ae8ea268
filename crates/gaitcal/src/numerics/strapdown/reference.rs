//! The reference integration, block by block, and the trajectory it writes (module docs of
//! `strapdown`: the cumulative trapezoids in scipy's order, θ and the world acceleration of a
//! block computed ahead in one vectorised pass).

use super::fused::sin_cos;
use super::{
    Displacement, Drift, Trajectory, WindowConstants, fast_sine_holds, ramp_cumulative, ramp_from,
    trapezoid,
};
use crate::error::{Error, Result};

/// A window's samples, borrowed: the reference integration and the trajectory.
pub(super) struct Window<'a> {
    /// Samples in the window.
    pub(super) n: usize,
    /// Φ, or empty where the caller gives it in the θ buffer ([`Window::trajectory_into`]).
    pub(super) phi: &'a [f64],
    pub(super) fx: &'a [f64],
    pub(super) fz: &'a [f64],
    pub(super) c: WindowConstants,
    pub(super) max_abs_phi: f64,
}

/// Samples per block of the reference integration: θ and the world acceleration of a block
/// are computed in one vectorised pass, then integrated in order.
const BLOCK: usize = 256;

/// One block's θ, world acceleration and ramp values, computed ahead of the trapezoids.
struct Block {
    theta: [f64; BLOCK],
    ax: [f64; BLOCK],
    az: [f64; BLOCK],
    /// The unit ramp `i/L` and its integral `Δt·i²/(2L)` (the linear de-drift).
    ramp: [f64; BLOCK],
    ramp_cum: [f64; BLOCK],
}

impl Default for Block {
    fn default() -> Self {
        Self {
            theta: [0.0; BLOCK],
            ax: [0.0; BLOCK],
            az: [0.0; BLOCK],
            ramp: [0.0; BLOCK],
            ramp_cum: [0.0; BLOCK],
        }
    }
}

/// The chained trapezoids' state: `v_k = v_{k−1} + Δt·(a_{k−1} + a_k)/2` and the same from v
/// to p, in sample order (scipy's operation order).
#[derive(Debug, Clone, Copy, Default)]
struct Chain {
    a_prev: [f64; 2],
    v: [f64; 2],
    p: [f64; 2],
}

impl Chain {
    #[inline(always)]
    fn step<const POSITION: bool>(&mut self, dt: f64, ax: f64, az: f64) {
        let v_new = [
            self.v[0] + trapezoid(dt, self.a_prev[0], ax),
            self.v[1] + trapezoid(dt, self.a_prev[1], az),
        ];
        if POSITION {
            self.p = [
                self.p[0] + trapezoid(dt, self.v[0], v_new[0]),
                self.p[1] + trapezoid(dt, self.v[1], v_new[1]),
            ];
        }
        self.v = v_new;
        self.a_prev = [ax, az];
    }
}

impl Window<'_> {
    fn n(&self) -> usize {
        self.n
    }

    /// The blocks of the reference integration: each block's θ and world acceleration come
    /// first, in one vectorised pass ([`world_block`]); `each(start, len, block)` then runs the
    /// trapezoids of those samples in order.
    #[inline(always)]
    fn blocks(&self, inv_s: f64, ramps: bool, mut each: impl FnMut(usize, usize, &Block)) {
        let (dt, n) = (self.c.dt, self.n());
        let last = (n - 1) as f64;
        let fast = fast_sine_holds(self.c.theta0, self.max_abs_phi, inv_s);
        let mut b = Block::default();
        for start in (0..n).step_by(BLOCK) {
            let len = BLOCK.min(n - start);
            let range = start..start + len;
            world_block(
                &self.phi[range.clone()],
                &self.fx[range.clone()],
                &self.fz[range],
                (self.c.theta0, inv_s, self.c.options.g0, fast),
                (start, last, dt, ramps),
                &mut b,
            );
            each(start, len, &b);
        }
    }

    /// The chained trapezoids to the end of the window: (v_end, p_end) before any drift
    /// correction; without `POSITION` only v.
    fn integrate<const POSITION: bool>(&self, inv_s: f64) -> ([f64; 2], [f64; 2]) {
        let dt = self.c.dt;
        let mut chain = Chain::default();
        self.blocks(inv_s, false, |start, len, b| {
            let first = usize::from(start == 0);
            if start == 0 {
                chain.a_prev = [b.ax[0], b.az[0]];
            }
            for j in first..len {
                chain.step::<POSITION>(dt, b.ax[j], b.az[j]);
            }
        });
        (chain.v, chain.p)
    }

    fn ramp_integral(&self) -> f64 {
        ramp_cumulative(self.c.dt, self.n() - 1, (self.n() - 1) as f64)
    }

    /// The end point by the reference integration.
    pub(super) fn end_point(&self, sensitivity: f64) -> Displacement {
        let (v_end, p_raw) = self.integrate::<true>(1.0 / sensitivity);
        self.corrected_end(v_end, p_raw)
    }

    pub(super) fn corrected_end(&self, v_end: [f64; 2], p_raw: [f64; 2]) -> Displacement {
        let (dx, dz) = match self.c.options.drift {
            Drift::None => (p_raw[0], p_raw[1]),
            Drift::Linear => {
                let r = self.ramp_integral();
                (p_raw[0] - v_end[0] * r, p_raw[1] - v_end[1] * r)
            }
        };
        Displacement {
            dx_m: dx,
            dz_m: dz,
            vx_end_mps: v_end[0],
            vz_end_mps: v_end[1],
        }
    }

    /// The whole trajectory for sensitivity S into `out`, whose `theta_rad` holds Φ on entry.
    /// The linear de-drift needs the end velocity first: a velocity-only pass gives it (the
    /// same chained sums, so the same bits), and the full pass then writes each corrected
    /// sample once.
    pub(super) fn trajectory_into(
        &self,
        sensitivity: f64,
        out: TrajectoryBuffers<'_>,
    ) -> Displacement {
        let (n, inv_s, dt) = (self.n(), 1.0 / sensitivity, self.c.dt);
        let last = (n - 1) as f64;
        let linear = self.c.options.drift == Drift::Linear;
        let TrajectoryBuffers {
            time_s,
            theta_rad,
            vx_mps,
            vz_mps,
            x_m,
            z_m,
        } = out;
        let phi_window = Window {
            phi: theta_rad,
            ..*self
        };
        let drift = if linear {
            phi_window.integrate::<false>(inv_s).0
        } else {
            [0.0; 2]
        };
        let fast = fast_sine_holds(self.c.theta0, self.max_abs_phi, inv_s);
        let mut b = Block::default();
        let mut phi = [0.0; BLOCK];
        let mut chain = Chain::default();
        for start in (0..n).step_by(BLOCK) {
            let len = BLOCK.min(n - start);
            let range = start..start + len;
            phi[..len].copy_from_slice(&theta_rad[range.clone()]);
            world_block(
                &phi[..len],
                &self.fx[range.clone()],
                &self.fz[range.clone()],
                (self.c.theta0, inv_s, self.c.options.g0, fast),
                (start, last, dt, linear),
                &mut b,
            );
            theta_rad[range.clone()].copy_from_slice(&b.theta[..len]);
            let rows = time_s[range.clone()]
                .iter_mut()
                .zip(&mut vx_mps[range.clone()])
                .zip(&mut vz_mps[range.clone()])
                .zip(&mut x_m[range.clone()])
                .zip(&mut z_m[range]);
            for (j, ((((t, vx), vz), x), z)) in rows.enumerate() {
                if start + j == 0 {
                    chain.a_prev = [b.ax[0], b.az[0]];
                } else {
                    chain.step::<true>(dt, b.ax[j], b.az[j]);
                }
                *t = (start + j) as f64 * dt;
                let Chain { v, p, .. } = chain;
                if linear {
                    *vx = v[0] - drift[0] * b.ramp[j];
                    *vz = v[1] - drift[1] * b.ramp[j];
                    *x = p[0] - drift[0] * b.ramp_cum[j];
                    *z = p[1] - drift[1] * b.ramp_cum[j];
                } else {
                    (*vx, *vz, *x, *z) = (v[0], v[1], p[0], p[1]);
                }
            }
        }
        self.corrected_end(chain.v, chain.p)
    }
}

/// Where a trajectory is written: one slot per sample in each (see [`Trajectory`]). Callers
/// that own their memory (the Python binding gives numpy's arrays) fill it in place with
/// [`super::Strapdown::trajectory_into`] or [`super::strapdown_into`].
#[derive(Debug)]
pub struct TrajectoryBuffers<'a> {
    /// Time from the start (s).
    pub time_s: &'a mut [f64],
    /// Pitch θ (rad).
    pub theta_rad: &'a mut [f64],
    /// Horizontal velocity (m/s).
    pub vx_mps: &'a mut [f64],
    /// Vertical velocity (m/s).
    pub vz_mps: &'a mut [f64],
    /// Horizontal position (m).
    pub x_m: &'a mut [f64],
    /// Vertical position (m).
    pub z_m: &'a mut [f64],
}

impl TrajectoryBuffers<'_> {
    pub(super) fn check_len(&self, n: usize) -> Result<()> {
        for (what, len) in [
            ("time", self.time_s.len()),
            ("theta", self.theta_rad.len()),
            ("vx", self.vx_mps.len()),
            ("vz", self.vz_mps.len()),
            ("x", self.x_m.len()),
            ("z", self.z_m.len()),
        ] {
            if len != n {
                return Err(Error::LengthMismatch {
                    what: format!("trajectory buffer {what}"),
                    expected: n,
                    found: len,
                });
            }
        }
        Ok(())
    }
}

impl Trajectory {
    /// A trajectory of n samples, its arrays filled by `fill`.
    pub(super) fn filled(
        n: usize,
        fill: impl FnOnce(TrajectoryBuffers<'_>) -> Displacement,
    ) -> Self {
        let [
            mut time_s,
            mut theta_rad,
            mut vx_mps,
            mut vz_mps,
            mut x_m,
            mut z_m,
        ]: [Vec<f64>; 6] = std::array::from_fn(|_| vec![0.0; n]);
        let displacement = fill(TrajectoryBuffers {
            time_s: &mut time_s,
            theta_rad: &mut theta_rad,
            vx_mps: &mut vx_mps,
            vz_mps: &mut vz_mps,
            x_m: &mut x_m,
            z_m: &mut z_m,
        });
        Self {
            time_s,
            theta_rad,
            vx_mps,
            vz_mps,
            x_m,
            z_m,
            displacement,
        }
    }
}

/// θ = θ₀ + Φ·(1/S) and the world acceleration `a = R(θ)f − g` of a block of samples, and the
/// ramp values of the linear de-drift: no dependency between samples, so it vectorises (the
/// fast sine where it holds, else libm's).
#[allow(unsafe_code)] // only inside the multiversion expansion (target-feature dispatch)
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn world_block(
    phi: &[f64],
    fx: &[f64],
    fz: &[f64],
    (theta0, inv_s, g0, fast): (f64, f64, f64, bool),
    (start, last, dt, ramps): (usize, f64, f64, bool),
    b: &mut Block,
) {
    let n = phi.len().min(fx.len()).min(fz.len()).min(BLOCK);
    for i in 0..n {
        let th = theta0 + phi[i] * inv_s;
        let (s, c) = if fast { sin_cos(th) } else { th.sin_cos() };
        b.theta[i] = th;
        b.ax[i] = c * fx[i] - s * fz[i];
        b.az[i] = s * fx[i] + c * fz[i] - g0;
    }
    if ramps {
        for i in 0..n {
            let ramp = (start + i) as f64 / last;
            b.ramp[i] = ramp;
            b.ramp_cum[i] = ramp_from(ramp, dt, start + i);
        }
    }
}
