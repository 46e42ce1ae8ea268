//! The fused end-point pass: the weights of the chained trapezoids, and the vectorised loop.

use super::{Drift, StrapdownOptions};

/// The end-point weights of the chained trapezoids (module docs), in closed form so that the
/// pass needs no weight arrays. With `β_i` the weights of `p_end = Σ β_i v_i` and `α_ik` those
/// of `v_i = Σ α_ik a_k`, `w_k = Σ_i β_i α_ik` is, for n samples of step Δt,
///
/// ```text
/// w_0 = Δt²(n−2)/2 + Δt²/4,   w_k = Δt²(n−1−k) (0 < k < n−1),   w_{n−1} = Δt²/4
/// ```
///
/// and the linear de-drift subtracts `R·u_k` (R the ramp's integral, `u_k = Δt`, or Δt/2 at
/// the two ends: the weights of `v_end = Σ u_k a_k`). The interior weights are the line
/// `A − B·k`; the pass uses it at every sample and corrects the two ends afterwards.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Weights {
    /// The line of interior weights `w_k = a − b·k`.
    pub(crate) a: f64,
    pub(crate) b: f64,
    /// `w_0 − a` and `w_{n−1} − (a − b·(n−1))`.
    pub(crate) first: f64,
    pub(crate) last: f64,
    pub(crate) dt: f64,
    /// The gravity terms `g₀·Σ w_k` and `g₀·Σ u_k`.
    pub(crate) gravity_w: f64,
    pub(crate) gravity_u: f64,
    /// max |Φ|: the fused pass's sine and cosine are accurate for |θ| < 1e6.
    pub(crate) max_abs_phi: f64,
}

impl Weights {
    pub(crate) fn new(
        n: usize,
        dt: f64,
        ramp_integral: f64,
        options: StrapdownOptions,
        max_abs_phi: f64,
    ) -> Self {
        let (nf, dt2) = (n as f64, dt * dt);
        let r = if options.drift == Drift::Linear {
            ramp_integral
        } else {
            0.0
        };
        let a = dt2 * (nf - 1.0) - r * dt;
        let b = dt2;
        let w0 = dt2 * (nf - 2.0) / 2.0 + dt2 / 4.0 - r * dt / 2.0;
        let w_last = dt2 / 4.0 - r * dt / 2.0;
        let first = w0 - a;
        let last = w_last - b.mul_add(-(nf - 1.0), a);
        // Σ (a − b·k) over k = 0..n−1, plus the end corrections; Σ u = Δt·(n − 1).
        let sum_w = nf * a - b * (nf * (nf - 1.0) / 2.0) + first + last;
        Self {
            a,
            b,
            first,
            last,
            dt,
            gravity_w: options.g0 * sum_w,
            gravity_u: options.g0 * dt * (nf - 1.0),
            max_abs_phi,
        }
    }
}

/// The fused end-point kernel: for every sample, `θ = θ₀ + Φ/S`, its sine and cosine, the
/// specific force rotated into the world frame, and its weighted sums (the end position) and
/// plain sums (the end velocity). Eight independent lanes keep the loop free of serial
/// dependencies; `multiversion` compiles it for AVX-512, AVX2+FMA and NEON and picks one at run
/// time. Returns `[p_x, p_z, v_x, v_z]` before the gravity terms.
#[allow(unsafe_code)] // only inside the multiversion expansion (target-feature dispatch)
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
pub(crate) fn fused_end_point(
    phi: &[f64],
    fx: &[f64],
    fz: &[f64],
    theta0: f64,
    inv_s: f64,
    w: &Weights,
) -> [f64; 4] {
    fused_body::<true>(phi, fx, fz, theta0, inv_s, w, sin_cos)
}

/// [`fused_end_point`] without the velocity sums: the same bits for the position.
#[allow(unsafe_code)] // only inside the multiversion expansion (target-feature dispatch)
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
pub(crate) fn fused_end_position(
    phi: &[f64],
    fx: &[f64],
    fz: &[f64],
    theta0: f64,
    inv_s: f64,
    w: &Weights,
) -> [f64; 2] {
    let [px, pz, _, _] = fused_body::<false>(phi, fx, fz, theta0, inv_s, w, sin_cos);
    [px, pz]
}

/// The fused sums with libm's sine and cosine, for pitches beyond the fast sine's range
/// (|θ| ≥ 1e6 rad: no foot, but no wrong number either).
pub(crate) fn end_point_with_libm<const VELOCITY: bool>(
    phi: &[f64],
    fx: &[f64],
    fz: &[f64],
    theta0: f64,
    inv_s: f64,
    w: &Weights,
) -> [f64; 4] {
    fused_body::<VELOCITY>(phi, fx, fz, theta0, inv_s, w, f64::sin_cos)
}

#[inline(always)]
fn fused_body<const VELOCITY: bool>(
    phi: &[f64],
    fx: &[f64],
    fz: &[f64],
    theta0: f64,
    inv_s: f64,
    w: &Weights,
    sin_cos: impl Fn(f64) -> (f64, f64),
) -> [f64; 4] {
    const LANES: usize = 8;
    let n = phi.len().min(fx.len()).min(fz.len());
    let (phi, fx, fz) = (&phi[..n], &fx[..n], &fz[..n]);
    if n == 0 {
        return [0.0; 4];
    }
    // Fused multiply-adds throughout: one rounding each, the same on every machine (f64::mul_add
    // is exact fused arithmetic whether or not the CPU has FMA; every target above has it).
    let world = |p: f64, fx: f64, fz: f64| {
        let (s, c) = sin_cos(p.mul_add(inv_s, theta0));
        ((-s).mul_add(fz, c * fx), s.mul_add(fx, c * fz))
    };
    let mut acc = [[0.0_f64; LANES]; 4];
    let mut add = |l: usize, k: f64, p: f64, fx: f64, fz: f64| {
        let (ax, az) = world(p, fx, fz);
        let wk = (-w.b).mul_add(k, w.a);
        acc[0][l] = wk.mul_add(ax, acc[0][l]);
        acc[1][l] = wk.mul_add(az, acc[1][l]);
        if VELOCITY {
            acc[2][l] += ax;
            acc[3][l] += az;
        }
    };
    let (p8, p_rest) = phi.as_chunks::<LANES>();
    let (x8, x_rest) = fx.as_chunks::<LANES>();
    let (z8, z_rest) = fz.as_chunks::<LANES>();
    let mut base = 0.0;
    for ((p, x), z) in p8.iter().zip(x8).zip(z8) {
        for l in 0..LANES {
            add(l, base + l as f64, p[l], x[l], z[l]);
        }
        base += LANES as f64;
    }
    for (l, ((p, x), z)) in p_rest.iter().zip(x_rest).zip(z_rest).enumerate() {
        add(l, base + l as f64, *p, *x, *z);
    }
    let [px, pz, vx, vz] = acc.map(|a| {
        let (mut s0, mut s1) = (0.0, 0.0);
        for pair in a.chunks_exact(2) {
            s0 += pair[0];
            s1 += pair[1];
        }
        s0 + s1
    });
    // The two ends: their weights off the line, and u = Δt/2 there.
    let (ax0, az0) = world(phi[0], fx[0], fz[0]);
    let (ax1, az1) = world(phi[n - 1], fx[n - 1], fz[n - 1]);
    let px = w.last.mul_add(ax1, w.first.mul_add(ax0, px));
    let pz = w.last.mul_add(az1, w.first.mul_add(az0, pz));
    let half = w.dt / 2.0;
    let (vx, vz) = if VELOCITY {
        (
            w.dt * vx - half * (ax0 + ax1),
            w.dt * vz - half * (az0 + az1),
        )
    } else {
        (0.0, 0.0)
    };
    [px, pz, vx, vz]
}

/// Sine and cosine together, branch-free so that it vectorises: Cody–Waite reduction by π/2
/// in three parts (fdlibm's constants), then Cephes' minimax polynomials (Horner, fused) on [−π/4, π/4] and a
/// quadrant selection by bit operations. Accurate to about 1 ulp for |x| < 1e6; the caller
/// checks the range.
#[inline(always)]
#[allow(clippy::excessive_precision)] // the constants as fdlibm and Cephes publish them
pub(crate) fn sin_cos(x: f64) -> (f64, f64) {
    const MAGIC: f64 = 6_755_399_441_055_744.0; // 1.5·2⁵²: adding it rounds to an integer
    const PIO2_1: f64 = 1.570_796_326_734_125_614_17e0;
    const PIO2_2: f64 = 6.077_100_506_303_965_976_60e-11;
    const PIO2_2T: f64 = 2.022_266_248_795_950_631_54e-21;
    let t = x.mul_add(std::f64::consts::FRAC_2_PI, MAGIC);
    let quadrant = t.to_bits();
    let k = t - MAGIC;
    let r = (-k).mul_add(PIO2_2T, (-k).mul_add(PIO2_2, (-k).mul_add(PIO2_1, x)));
    let z = r * r;
    let horner = |c: &[f64]| c.iter().rev().fold(0.0_f64, |acc, &ci| acc.mul_add(z, ci));
    const SIN: [f64; 6] = [
        -1.666_666_666_666_663_072_95e-1,
        8.333_333_333_322_118_588_78e-3,
        -1.984_126_982_958_953_859_96e-4,
        2.755_731_362_138_572_452_13e-6,
        -2.505_074_776_285_780_728_66e-8,
        1.589_623_015_765_465_680_60e-10,
    ];
    const COS: [f64; 6] = [
        4.166_666_666_666_659_292_18e-2,
        -1.388_888_888_887_305_641_16e-3,
        2.480_158_728_885_170_453_48e-5,
        -2.755_731_417_929_673_881_12e-7,
        2.087_570_084_197_473_167_78e-9,
        -1.135_853_652_138_768_173_00e-11,
    ];
    let sin_r = (r * z).mul_add(horner(&SIN), r);
    let cos_r = (z * z).mul_add(horner(&COS), (-0.5_f64).mul_add(z, 1.0));
    let swap = 0u64.wrapping_sub(quadrant & 1);
    let (sb, cb) = (sin_r.to_bits(), cos_r.to_bits());
    let s = (sb & !swap) | (cb & swap);
    let c = (cb & !swap) | (sb & swap);
    (
        f64::from_bits(s ^ ((quadrant & 2) << 62)),
        f64::from_bits(c ^ ((quadrant.wrapping_add(1) & 2) << 62)),
    )
}
