//! SHOE's statistic, sample by sample (Skog, Händel, Nilsson and Rantakokko, "Zero-velocity
//! detection — an algorithm evaluation", IEEE TBME 2010):
//!
//! `T_k = (1/W)·Σ_{i∈W_k} (|f_i − g₀·f̄_k/|f̄_k||²/σ_a² + |ω_i|²/σ_ω²)`,
//!
//! over the window `W_k` of `W` samples centred on `k` (cut at the recording's ends), with
//! `f̄_k` its mean specific force. A window's terms depend on its own mean, so nothing is
//! shared between windows but the gyroscope's term, which is computed once a sample.
//!
//! The windows that lie wholly inside the recording are computed [`LANES`] at a time, one
//! window a lane, so that the divisions and the square root run as vector instructions. Each
//! lane does the scalar window's operations in the scalar's order, so every statistic is the
//! scalar's bit for bit (a proptest holds the two equal); only the recording's ends, where a
//! window is cut, take the scalar path.

use super::stances::{Detector, StanceConfig};

/// Windows computed together: one AVX-512 register of doubles, two AVX2 ones.
const LANES: usize = 8;

/// The samples of one window, and the constants of the statistic.
struct Terms<'a> {
    acc: [&'a [f64]; 3],
    turn: &'a [f64],
    g0: f64,
    /// σ_a² (m²/s⁴).
    va: f64,
}

/// SHOE's statistic at every sample, over a centred window (cut at the ends): what its
/// stances keep below γ, and where [`super::rhythm`] looks for the stillest stretch of a swing.
/// Empty for the gyroscope-norm detector.
pub(crate) fn shoe_statistic(
    gyro: &[Vec<f64>; 3],
    acc: &[Vec<f64>; 3],
    rate_hz: f64,
    config: &StanceConfig,
    g0: f64,
) -> Vec<f64> {
    let Detector::Shoe {
        acc_sd_mps2,
        gyro_sd_dps,
        ..
    } = config.detector
    else {
        return Vec::new();
    };
    let n = gyro[0].len();
    let w = ((config.window_s * rate_hz).round() as usize).clamp(1, n.max(1));
    let half = w / 2;
    let vw = gyro_sd_dps.to_radians().powi(2);
    // The gyroscope's term of each sample does not depend on the window: once a sample.
    let turn: Vec<f64> = gyro[0][..n]
        .iter()
        .zip(&gyro[1][..n])
        .zip(&gyro[2][..n])
        .map(|((x, y), z)| (x * x + y * y + z * z) / vw)
        .collect();
    let terms = Terms {
        acc: [&acc[0][..n], &acc[1][..n], &acc[2][..n]],
        turn: &turn,
        g0,
        va: acc_sd_mps2.powi(2),
    };
    let mut statistic = vec![0.0; n];
    // The windows wholly inside: k − half ≥ 0 and k − half + w ≤ n.
    let whole = if n >= w { half..n + half - w + 1 } else { 0..0 };
    let mut k = whole.start;
    for block in statistic[whole.clone()].chunks_exact_mut(LANES) {
        block.copy_from_slice(&whole_windows(&terms, k - half, w));
        k += LANES;
    }
    for k in (0..whole.start).chain(k..n) {
        let lo = k.saturating_sub(half);
        statistic[k] = window_statistic(&terms, lo, (k + w - half).min(n));
    }
    statistic
}

/// The statistic of the window of samples `lo..hi`: the reference that [`whole_windows`]
/// follows operation by operation.
fn window_statistic(t: &Terms<'_>, lo: usize, hi: usize) -> f64 {
    let [ax, ay, az] = t.acc;
    let len = (hi - lo) as f64;
    let mean = [ax, ay, az].map(|a| a[lo..hi].iter().sum::<f64>() / len);
    let norm = (mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]).sqrt();
    if norm == 0.0 {
        return f64::INFINITY;
    }
    let up = mean.map(|v| t.g0 * v / norm);
    let mut total = -0.0;
    for i in lo..hi {
        let (dx, dy, dz) = (ax[i] - up[0], ay[i] - up[1], az[i] - up[2]);
        total += (dx * dx + dy * dy + dz * dz) / t.va + t.turn[i];
    }
    total / len
}

/// The statistics of the [`LANES`] windows of `w` samples that start at `lo`, `lo + 1`, …:
/// lane `j` is [`window_statistic`]`(lo + j, lo + j + w)`, bit for bit (the sums start from
/// −0.0 as `Iterator::sum` does, and add in the same order).
#[allow(unsafe_code)] // only inside the multiversion expansion (target-feature dispatch)
#[multiversion::multiversion(targets(
    "x86_64+avx512f+avx512vl+fma",
    "x86_64+avx2+fma",
    "aarch64+neon"
))]
fn whole_windows(t: &Terms<'_>, lo: usize, w: usize) -> [f64; LANES] {
    let len = w as f64;
    let lanes = |a: &[f64], i: usize| -> [f64; LANES] {
        let mut v = [0.0; LANES];
        v.copy_from_slice(&a[lo + i..lo + i + LANES]);
        v
    };
    let mut mean = [[-0.0; LANES]; 3];
    for i in 0..w {
        for (m, a) in mean.iter_mut().zip(t.acc) {
            let v = lanes(a, i);
            (0..LANES).for_each(|j| m[j] += v[j]);
        }
    }
    let mut up = [[0.0; LANES]; 3];
    let mut norm = [0.0; LANES];
    for j in 0..LANES {
        let m = [0, 1, 2].map(|c| mean[c][j] / len);
        norm[j] = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
        (0..3).for_each(|c| up[c][j] = t.g0 * m[c] / norm[j]);
    }
    let mut total = [-0.0; LANES];
    for i in 0..w {
        let [x, y, z] = [0, 1, 2].map(|c| lanes(t.acc[c], i));
        let turn = lanes(t.turn, i);
        for j in 0..LANES {
            let (dx, dy, dz) = (x[j] - up[0][j], y[j] - up[1][j], z[j] - up[2][j]);
            total[j] += (dx * dx + dy * dy + dz * dz) / t.va + turn[j];
        }
    }
    std::array::from_fn(|j| {
        if norm[j] == 0.0 {
            f64::INFINITY
        } else {
            total[j] / len
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The scalar window at every sample: what the statistic was before the lanes.
    fn scalar(gyro: &[Vec<f64>; 3], acc: &[Vec<f64>; 3], w: usize, g0: f64) -> Vec<f64> {
        let n = gyro[0].len();
        let Detector::Shoe {
            acc_sd_mps2,
            gyro_sd_dps,
            ..
        } = StanceConfig::SHOE.detector
        else {
            unreachable!("SHOE")
        };
        let vw = gyro_sd_dps.to_radians().powi(2);
        let turn: Vec<f64> = (0..n)
            .map(|i| {
                (gyro[0][i] * gyro[0][i] + gyro[1][i] * gyro[1][i] + gyro[2][i] * gyro[2][i]) / vw
            })
            .collect();
        let t = Terms {
            acc: [&acc[0], &acc[1], &acc[2]],
            turn: &turn,
            g0,
            va: acc_sd_mps2.powi(2),
        };
        let half = w / 2;
        (0..n)
            .map(|k| window_statistic(&t, k.saturating_sub(half), (k + w - half).min(n)))
            .collect()
    }

    proptest! {
        /// The lanes give the scalar windows' statistics bit for bit, at any window length
        /// and recording length (shorter than a window, than a block, and longer), with
        /// zeros among the samples (a window whose mean force is zero is infinite).
        #[test]
        fn the_lanes_are_the_scalar_windows_bit_for_bit(
            samples in prop::collection::vec(
                (prop::array::uniform3(-40.0..40.0f64), prop::array::uniform3(-10.0..10.0f64),
                 any::<bool>()),
                1..70),
            rate_hz in prop::sample::select(vec![50.0, 100.0, 200.0, 400.0, 1000.0]),
        ) {
            let n = samples.len();
            let column = |f: &dyn Fn(usize) -> [f64; 3]| -> [Vec<f64>; 3] {
                std::array::from_fn(|c| (0..n).map(|i| f(i)[c]).collect())
            };
            let acc = column(&|i| if samples[i].2 { [0.0; 3] } else { samples[i].0 });
            let gyro = column(&|i| samples[i].1);
            let config = StanceConfig::SHOE;
            let w = ((config.window_s * rate_hz).round() as usize).clamp(1, n);
            let fast = shoe_statistic(&gyro, &acc, rate_hz, &config, 9.81);
            let slow = scalar(&gyro, &acc, w, 9.81);
            prop_assert_eq!(fast.len(), n);
            for (k, (a, b)) in fast.iter().zip(&slow).enumerate() {
                prop_assert_eq!(a.to_bits(), b.to_bits(), "sample {} of {} (window {})", k, n, w);
            }
        }
    }
}
