//! The statistics every report uses, written once: mean, sample SD, median, mean absolute value,
//! the Student-t quantile of a 95 % interval, and the Euclidean norm.

use statrs::distribution::{ContinuousCDF, StudentsT};

/// The arithmetic mean; NaN for an empty slice.
pub fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// The sample standard deviation (n − 1 in the denominator) about `m`; None below two values.
pub fn sd_about(x: &[f64], m: f64) -> Option<f64> {
    (x.len() > 1)
        .then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt())
}

/// The mean and the sample SD; (None, None) for an empty slice, SD None for one value.
pub fn mean_sd(x: &[f64]) -> (Option<f64>, Option<f64>) {
    if x.is_empty() {
        return (None, None);
    }
    let m = mean(x);
    (Some(m), sd_about(x, m))
}

/// The mean absolute value; None for an empty slice.
pub fn mean_abs(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().map(|v| v.abs()).sum::<f64>() / x.len() as f64)
}

/// The median (the upper middle of an even count) of a non-empty list; NaN for an empty one.
/// By selection (`select_nth_unstable`, O(n)), not a sort: the same element a sort puts there.
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let middle = v.len() / 2;
    *v.select_nth_unstable_by(middle, f64::total_cmp).1
}

/// The median with an even count's two middle values averaged (the textbook median); NaN for
/// an empty list. By selection: the lower middle is the largest of the elements selected
/// before the upper one.
pub fn median_midpoint(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let n = v.len();
    let (below, upper, _) = v.select_nth_unstable_by(n / 2, f64::total_cmp);
    let upper = *upper;
    if n % 2 == 1 {
        upper
    } else {
        let lower = below
            .iter()
            .copied()
            .max_by(f64::total_cmp)
            .unwrap_or(upper);
        (lower + upper) / 2.0
    }
}

/// The two-sided 95 % Student-t quantile for `dof` degrees of freedom (None for 0).
pub fn t975(dof: usize) -> Option<f64> {
    StudentsT::new(0.0, 1.0, dof as f64)
        .ok()
        .map(|t| t.inverse_cdf(0.975))
}

/// The Euclidean norm of a 3-vector.
pub fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn sample_statistics_match_their_textbook_values() {
        let x = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        let (m, sd) = mean_sd(&x);
        assert_eq!(m, Some(5.0));
        // Σ(x − 5)² = 32 over n − 1 = 7.
        assert!((sd.unwrap() - (32.0f64 / 7.0).sqrt()).abs() < 1e-15);
        let (m, sd) = mean_sd(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m, Some(2.5));
        assert!((sd.unwrap() - 1.290_994_448_735_805_6).abs() < 1e-15);
        assert_eq!(mean_sd(&[3.0]), (Some(3.0), None));
        assert_eq!(mean_sd(&[]), (None, None));
        assert_eq!(median(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(vec![4.0, 1.0, 3.0, 2.0]), 3.0);
        assert_eq!(median_midpoint(vec![4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median_midpoint(vec![3.0, 1.0, 2.0]), 2.0);
        assert_eq!(mean_abs(&[-1.0, 3.0]), Some(2.0));
        assert_eq!(norm3([2.0, 3.0, 6.0]), 7.0);
    }

    #[test]
    fn the_t_quantile_is_the_tables() {
        // Student t, two-sided 95 %: 12.706 (1 dof), 2.571 (5), 1.960 (∞).
        assert!((t975(1).unwrap() - 12.706_204_736_174_7).abs() < 1e-7);
        assert!((t975(5).unwrap() - 2.570_581_835_636_314).abs() < 1e-9);
        assert!((t975(100_000).unwrap() - 1.95998).abs() < 1e-4);
        assert!(t975(0).is_none());
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..Default::default() })]

        /// The medians by selection are the sorted list's middle elements, bit for bit (ties,
        /// repeated values and signed zeros included).
        #[test]
        fn medians_by_selection_are_the_sorted_middles(v in proptest::collection::vec(prop_oneof![-5i32..5, -1000i32..1000], 1..200)) {
            let v: Vec<f64> = v.iter().map(|&k| f64::from(k) * 0.25).collect();
            let mut sorted = v.clone();
            sorted.sort_by(f64::total_cmp);
            let n = sorted.len();
            prop_assert_eq!(median(v.clone()).to_bits(), sorted[n / 2].to_bits());
            let textbook = if n % 2 == 1 { sorted[n / 2] } else { (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0 };
            prop_assert_eq!(median_midpoint(v).to_bits(), textbook.to_bits());
        }
    }
}
