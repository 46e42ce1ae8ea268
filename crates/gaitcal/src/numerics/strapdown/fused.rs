//! The fused end-point pass: the weights of the chained trapezoids, and the vectorised loop.

use super::{Drift, StrapdownOptions};

#[derive(Debug, Clone)]
pub(crate) struct Weighted {
    pub(crate) wfx: Vec<f64>,
    pub(crate) wfz: Vec<f64>,
    pub(crate) ufx: Vec<f64>,
    pub(crate) ufz: Vec<f64>,
    pub(crate) gravity_w: f64,
    pub(crate) gravity_u: f64,
    /// max |Φ|: the fused pass's sine and cosine are accurate for |θ| < 1e6.
    pub(crate) max_abs_phi: f64,
}

impl Weighted {
    /// The end-point weights of the chained trapezoids (module docs). With `β_i` the weights of
    /// `p_end = Σ β_i v_i` and `α_ik` those of `v_i = Σ α_ik a_k`, `w_k = Σ_i β_i α_ik`, and the
    /// linear de-drift subtracts `R·u_k` with R the ramp's integral.
    pub(crate) fn new(
        phi: &[f64],
        fx: &[f64],
        fz: &[f64],
        dt: f64,
        ramp_integral: f64,
        options: StrapdownOptions,
    ) -> Self {
        let n = phi.len();
        let half = dt / 2.0;
        let u = |k: usize| if k == 0 || k == n - 1 { half } else { dt };
        let beta = |i: usize| {
            if i == 0 {
                0.0
            } else if i == n - 1 {
                half
            } else {
                dt
            }
        };
        let mut w = vec![0.0; n];
        // suffix = Σ_{i>k} β_i
        let mut suffix = 0.0;
        for k in (1..n).rev() {
            w[k] = beta(k) * half + dt * suffix;
            suffix += beta(k);
        }
        w[0] = half * suffix;
        if options.drift == Drift::Linear {
            for (k, wk) in w.iter_mut().enumerate() {
                *wk -= ramp_integral * u(k);
            }
        }
        let (mut sum_w, mut sum_u) = (0.0, 0.0);
        let (mut wfx, mut wfz, mut ufx, mut ufz) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for k in 0..n {
            sum_w += w[k];
            sum_u += u(k);
            wfx.push(w[k] * fx[k]);
            wfz.push(w[k] * fz[k]);
            ufx.push(u(k) * fx[k]);
            ufz.push(u(k) * fz[k]);
        }
        Self {
            wfx,
            wfz,
            ufx,
            ufz,
            gravity_w: options.g0 * sum_w,
            gravity_u: options.g0 * sum_u,
            max_abs_phi: phi.iter().fold(0.0_f64, |m, v| m.max(v.abs())),
        }
    }
}

/// The fused end-point kernel: for every sample, `θ = θ₀ + Φ/S`, its sine and cosine, and the
/// four weighted sums of the specific force rotated into the world frame. Eight independent
/// lanes keep the loop free of serial dependencies; `multiversion` compiles it for AVX-512,
/// AVX2+FMA and NEON and picks one at run time.
#[allow(unsafe_code)] // only inside the multiversion expansion (target-feature dispatch)
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
pub(crate) fn fused_end_point(
    phi: &[f64],
    theta0: f64,
    inv_s: f64,
    wfx: &[f64],
    wfz: &[f64],
    ufx: &[f64],
    ufz: &[f64],
) -> [f64; 4] {
    fused_body::<true>(phi, theta0, inv_s, wfx, wfz, ufx, ufz)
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
    theta0: f64,
    inv_s: f64,
    wfx: &[f64],
    wfz: &[f64],
) -> [f64; 2] {
    let [px, pz, _, _] = fused_body::<false>(phi, theta0, inv_s, wfx, wfz, wfx, wfz);
    [px, pz]
}

#[inline(always)]
pub(crate) fn fused_body<const VELOCITY: bool>(
    phi: &[f64],
    theta0: f64,
    inv_s: f64,
    wfx: &[f64],
    wfz: &[f64],
    ufx: &[f64],
    ufz: &[f64],
) -> [f64; 4] {
    const LANES: usize = 8;
    let n = phi
        .len()
        .min(wfx.len())
        .min(wfz.len())
        .min(ufx.len())
        .min(ufz.len());
    let (phi, wfx, wfz, ufx, ufz) = (&phi[..n], &wfx[..n], &wfz[..n], &ufx[..n], &ufz[..n]);
    let mut acc = [[0.0_f64; LANES]; 4];
    // Fused multiply-adds throughout: one rounding each, the same on every machine (f64::mul_add
    // is exact fused arithmetic whether or not the CPU has FMA; every target above has it).
    let add =
        |acc: &mut [[f64; LANES]; 4], l: usize, p: f64, wx: f64, wz: f64, ux: f64, uz: f64| {
            let (s, c) = sin_cos(p.mul_add(inv_s, theta0));
            acc[0][l] = (-s).mul_add(wz, c.mul_add(wx, acc[0][l]));
            acc[1][l] = c.mul_add(wz, s.mul_add(wx, acc[1][l]));
            if VELOCITY {
                acc[2][l] = (-s).mul_add(uz, c.mul_add(ux, acc[2][l]));
                acc[3][l] = c.mul_add(uz, s.mul_add(ux, acc[3][l]));
            }
        };
    let (p8, p_rest) = phi.as_chunks::<LANES>();
    let (wx8, wx_rest) = wfx.as_chunks::<LANES>();
    let (wz8, wz_rest) = wfz.as_chunks::<LANES>();
    let (ux8, ux_rest) = ufx.as_chunks::<LANES>();
    let (uz8, uz_rest) = ufz.as_chunks::<LANES>();
    for ((((p, wx), wz), ux), uz) in p8.iter().zip(wx8).zip(wz8).zip(ux8).zip(uz8) {
        for l in 0..LANES {
            add(&mut acc, l, p[l], wx[l], wz[l], ux[l], uz[l]);
        }
    }
    for (l, ((((p, wx), wz), ux), uz)) in p_rest
        .iter()
        .zip(wx_rest)
        .zip(wz_rest)
        .zip(ux_rest)
        .zip(uz_rest)
        .enumerate()
    {
        add(&mut acc, l, *p, *wx, *wz, *ux, *uz);
    }
    acc.map(|a| {
        let (mut s0, mut s1) = (0.0, 0.0);
        for pair in a.chunks_exact(2) {
            s0 += pair[0];
            s1 += pair[1];
        }
        s0 + s1
    })
}

/// The fused pass's weighted sums with libm's sine and cosine, for pitches beyond the fast
/// sine's range (|θ| ≥ 1e6 rad: no foot, but no wrong number either).
pub(crate) fn weighted_with_libm<const VELOCITY: bool>(
    phi: &[f64],
    theta0: f64,
    inv_s: f64,
    wfx: &[f64],
    wfz: &[f64],
    ufx: &[f64],
    ufz: &[f64],
) -> [f64; 4] {
    let mut acc = [0.0; 4];
    for (i, p) in phi.iter().enumerate() {
        let (s, c) = p.mul_add(inv_s, theta0).sin_cos();
        acc[0] = (-s).mul_add(wfz[i], c.mul_add(wfx[i], acc[0]));
        acc[1] = c.mul_add(wfz[i], s.mul_add(wfx[i], acc[1]));
        if VELOCITY {
            acc[2] = (-s).mul_add(ufz[i], c.mul_add(ufx[i], acc[2]));
            acc[3] = c.mul_add(ufz[i], s.mul_add(ufx[i], acc[3]));
        }
    }
    acc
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
