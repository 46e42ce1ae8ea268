//! Where a 3-D stride's velocity error enters: the shape H of the impact step
//! ([`crate::strapdown3d`], "The velocity error").
//!
//! The error the integral shows in a stride's last rest came in between the rests, mostly in
//! jumps at the impacts, where the specific force is far from gravity: the push-off and the
//! landing. H rises from 0 (the first rest) to 1 (the last) by the weights
//!
//! ```text
//! w_i = | |f_i| − g₀ |^p,   H(t_k) = Σ_{i≤k} w_i / Σ w_i
//! ```
//!
//! As p → ∞ it is a step at the single largest |f|; at p = 0 a ramp between the rests. The
//! single largest |f| was the model first: right where the landing dominates (the simulator's
//! clipped landings, gaitmap's sensors), but where the push-off and the landing peak alike,
//! the step jumps from one to the other stride by stride, and a jump of Δ over the half second
//! between them moves the stride by Δ·0.5 s (centimetres for the 0.1–0.5 m/s real strides
//! show). A finite p lets impacts of like size share the step by their size, while a dominant
//! spike still takes nearly all of it. [`IMPACT_POWER`] was chosen on every shared recording
//! pooled (`docs/accuracy.md`, "Where the velocity error enters").

use std::ops::Range;

/// The impact step's power p: where between the rests the velocity error enters (module docs).
pub const IMPACT_POWER: f64 = 5.0;

/// `E_k = ∫₀^t_k H dt` (the trapezoid) at every sample of a window of `n` samples, H the
/// impact step's shape (module docs): 0 before `motion`, rising over it by the weights
/// `(| |f| − g₀ | / max)^p`, 1 after it. Scaling by the largest excess keeps every weight
/// in [0, 1] (no overflow at any p), and with p infinite leaves 1 at the largest |f| alone.
pub(crate) fn step_integral(
    acc: [&[f64]; 3],
    motion: Range<usize>,
    g0: f64,
    power: f64,
    dt: f64,
) -> Vec<f64> {
    let n = acc[0].len();
    let excess: Vec<f64> = motion
        .clone()
        .map(|i| ((acc[0][i].powi(2) + acc[1][i].powi(2) + acc[2][i].powi(2)).sqrt() - g0).abs())
        .collect();
    let largest = excess.iter().copied().fold(0.0, f64::max);
    let weights: Vec<f64> = if largest > 0.0 && largest.is_finite() {
        excess.iter().map(|e| (e / largest).powf(power)).collect()
    } else {
        // |f| = g₀ throughout (or not finite): the step at the first moving sample.
        (0..excess.len()).map(|k| f64::from(k == 0)).collect()
    };
    let total: f64 = weights.iter().sum();
    let mut h = vec![0.0; n];
    let mut cumulative = 0.0;
    for (k, w) in motion.clone().zip(&weights) {
        cumulative += w;
        h[k] = cumulative / total;
    }
    h[motion.end..].iter_mut().for_each(|v| *v = 1.0);
    let mut integral = vec![0.0; n];
    for k in 1..n {
        integral[k] = integral[k - 1] + (h[k - 1] + h[k]) * dt / 2.0;
    }
    integral
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f64 = 0.005;

    /// A window of `n` samples at rest (|f| = g₀ on z) but for the given |f| at some samples.
    fn window(n: usize, peaks: &[(usize, f64)]) -> [Vec<f64>; 3] {
        let mut z = vec![9.8; n];
        for &(k, f) in peaks {
            z[k] = f;
        }
        [vec![0.0; n], vec![0.0; n], z]
    }

    fn as_slices(a: &[Vec<f64>; 3]) -> [&[f64]; 3] {
        [&a[0], &a[1], &a[2]]
    }

    #[test]
    fn at_an_infinite_power_it_is_a_step_at_the_largest_force() {
        let acc = window(100, &[(30, 25.0), (70, 30.0), (71, 12.0)]);
        let e = step_integral(as_slices(&acc), 10..90, 9.8, f64::INFINITY, DT);
        for (k, v) in e.iter().enumerate() {
            let step = if k >= 70 {
                DT / 2.0 + (k - 70) as f64 * DT
            } else {
                0.0
            };
            assert!((v - step).abs() < 1e-12, "{k}: {v} against {step}");
        }
    }

    #[test]
    fn two_equal_impacts_share_the_step_at_any_power() {
        let acc = window(100, &[(30, 30.0), (70, 30.0)]);
        for p in [1.0, 5.0, 50.0] {
            let e = step_integral(as_slices(&acc), 10..90, 9.8, p, DT);
            // H is ½ from sample 30 and 1 from 70: E_99 = ½·(69.5 − 29.5)·dt + (99 − 69.5)·dt.
            let expected = 0.5 * 40.0 * DT + 29.5 * DT;
            assert!((e[99] - expected).abs() < 1e-12, "p {p}: {}", e[99]);
        }
    }

    #[test]
    fn a_dominant_spike_takes_nearly_all_of_the_step() {
        // A swing whose |f| is 1 g off gravity throughout, and a 10 g spike at sample 80.
        let mut acc = window(100, &[(80, 98.0)]);
        (10..90).filter(|&k| k != 80).for_each(|k| acc[2][k] = 19.6);
        let e = step_integral(as_slices(&acc), 10..90, 9.8, IMPACT_POWER, DT);
        let at_spike = DT / 2.0 + 19.0 * DT;
        assert!((e[99] - at_spike).abs() < 0.01 * at_spike, "{}", e[99]);
        // At p = 1 the swing's 79 samples outweigh the spike: the step moves far earlier.
        let e1 = step_integral(as_slices(&acc), 10..90, 9.8, 1.0, DT);
        assert!(e1[99] > 2.0 * at_spike, "{}", e1[99]);
    }

    #[test]
    fn any_force_gives_a_finite_step_from_0_to_1() {
        for peaks in [vec![(50, 1e300)], vec![]] {
            let acc = window(100, &peaks);
            let e = step_integral(as_slices(&acc), 10..90, 9.8, IMPACT_POWER, DT);
            assert!(e.iter().all(|v| v.is_finite()), "{peaks:?}");
            // H is 1 over the last rest: E grows by dt a sample there.
            assert!((e[99] - e[98] - DT).abs() < 1e-15);
            assert_eq!(e[..10], [0.0; 10]);
        }
    }
}
