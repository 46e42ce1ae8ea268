//! Golden vectors from scipy (`fixtures/golden/make_golden.py`): Butterworth coefficients,
//! `filtfilt` (≤ 1e-12 relative to max|x|), `cumulative_trapezoid`, `fminbound`/`minimize_scalar`
//! (bounded) and `brentq` (x within 1e-9).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use gaitcal::filter::{Padding, butter_lowpass, filtfilt};
use gaitcal::optimize::{BrentqOptions, FminboundOptions, Status, brentq, fminbound};
use gaitcal::strapdown::cumulative_trapezoid;
use serde_json::Value;

fn golden(name: &str) -> Vec<Value> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/golden")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let v: Value = serde_json::from_str(&text).unwrap();
    v["cases"].as_array().unwrap().clone()
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(f).collect()
}

/// The generator of make_golden.py, operation for operation.
fn splitmix64_uniform(seed: u64, n: usize) -> Vec<f64> {
    let mut state = seed;
    (0..n)
        .map(|_| {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
        })
        .collect()
}

fn signal(case: &Value, n: usize) -> Vec<f64> {
    let u = splitmix64_uniform(case["seed"].as_u64().unwrap(), n);
    let (offset, amplitude, noise) = (f(&case["offset"]), f(&case["amplitude"]), f(&case["noise"]));
    let period = case["period"].as_u64().unwrap() as usize;
    (0..n)
        .map(|i| offset + amplitude * ((i % period) as f64 / period as f64) + noise * (u[i] - 0.5))
        .collect()
}

#[test]
fn butterworth_coefficients_match_scipy() {
    let cases = golden("butter.json");
    assert!(cases.len() > 50);
    let mut exact = 0;
    for c in &cases {
        let got = butter_lowpass(f(&c["fc"]), f(&c["fs"])).unwrap();
        let (b, a) = (floats(&c["b"]), floats(&c["a"]));
        let ours = [got.b0, got.b1, got.b2, 1.0, got.a1, got.a2];
        let theirs = [b[0], b[1], b[2], a[0], a[1], a[2]];
        for (o, t) in ours.iter().zip(&theirs) {
            assert!(
                (o - t).abs() <= 4.0 * f64::EPSILON * t.abs().max(1e-300),
                "{c}: {o} vs {t}"
            );
        }
        exact += usize::from(ours == theirs);
    }
    // Bit-identical except where numpy's SIMD tan differs from libm's by an ulp.
    assert!(
        exact * 10 >= cases.len() * 8,
        "only {exact} of {} bit-identical",
        cases.len()
    );
}

#[test]
fn filtfilt_matches_scipy_to_1e12_relative() {
    let cases = golden("filtfilt.json");
    let mut worst: f64 = 0.0;
    for c in &cases {
        let n = c["n"].as_u64().unwrap() as usize;
        let x = signal(c, n);
        let max_abs = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        assert_eq!(
            max_abs,
            f(&c["max_abs_x"]),
            "input regenerated differently: {}",
            c["seed"]
        );
        let padding = if c["padding"] == "matlab" {
            Padding::Matlab
        } else {
            Padding::Scipy
        };
        let coeffs = butter_lowpass(f(&c["fc"]), f(&c["fs"])).unwrap();
        let y = filtfilt(&x, &coeffs, padding).unwrap();
        assert_eq!(y.len(), n);
        for (i, want) in c["indices"]
            .as_array()
            .unwrap()
            .iter()
            .zip(c["y"].as_array().unwrap())
        {
            let rel = (y[i.as_u64().unwrap() as usize] - f(want)).abs() / max_abs;
            worst = worst.max(rel);
            assert!(
                rel <= 1e-12,
                "n={n} fs={} fc={} {padding:?}: relative error {rel:e}",
                c["fs"],
                c["fc"]
            );
        }
    }
    eprintln!(
        "filtfilt: worst relative error {worst:e} over {} cases",
        cases.len()
    );
}

#[test]
fn cumulative_trapezoid_matches_scipy() {
    for c in golden("cumtrapz.json") {
        let n = c["n"].as_u64().unwrap() as usize;
        let y = cumulative_trapezoid(&signal(&c, n), f(&c["dx"]));
        for (i, want) in c["indices"]
            .as_array()
            .unwrap()
            .iter()
            .zip(c["y"].as_array().unwrap())
        {
            let (got, want) = (y[i.as_u64().unwrap() as usize], f(want));
            assert!(
                (got - want).abs() <= 1e-14 * want.abs().max(1.0),
                "n={n}: {got} vs {want}"
            );
        }
    }
}

fn fmin_function(name: &str) -> fn(f64) -> f64 {
    match name {
        "quadratic" => |x| (x - 0.7_f64).powi(2),
        "quartic" => |x| x.powi(4) - 3.0 * x.powi(3) + 2.0,
        "cosine" => f64::cos,
        "abs_kink" => |x| (x - 0.3_f64).abs() + 0.1 * x * x,
        "exp_plus_x" => |x| x.exp() - 2.0 * x,
        "sensitivity_like" => {
            |x| (0.2 + 0.05 * (x / 0.6_f64).ln()).powi(2) * 1e4 + (x - 0.61_f64).powi(2)
        }
        other => panic!("unknown function {other}"),
    }
}

fn root_function(name: &str) -> fn(f64) -> f64 {
    match name {
        "cubic" => |x| x.powi(3) - 2.0 * x - 5.0,
        "cos_minus_x" => |x| x.cos() - x,
        "exp_minus_2" => |x| x.exp() - 2.0,
        "tanh_shift" => |x| (3.0 * (x - 0.4_f64)).tanh(),
        "log_height" => |x| 0.202 + 0.01 * (x / 0.63_f64).ln() - 0.2025,
        "steep" => |x| (x - 1.1_f64).powi(5),
        other => panic!("unknown function {other}"),
    }
}

#[test]
fn fminbound_matches_scipy() {
    let cases = golden("optimize.json");
    let cases = cases[0]["fminbound"].as_array().unwrap();
    assert!(cases.len() >= 10);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let o = FminboundOptions {
            xatol: f(&c["xatol"]),
            ..Default::default()
        };
        let s = fminbound(fmin_function(name), f(&c["lo"]), f(&c["hi"]), o).unwrap();
        assert!(
            (s.x - f(&c["x"])).abs() <= 1e-9,
            "{name}: {} vs {}",
            s.x,
            c["x"]
        );
        assert_eq!(
            s.evaluations as u64,
            c["nfev"].as_u64().unwrap(),
            "{name}: evaluations"
        );
        assert_ne!(s.status, Status::MaxEvaluations);
    }
}

#[test]
fn brentq_matches_scipy() {
    let cases = golden("optimize.json");
    let cases = cases[0]["brentq"].as_array().unwrap();
    assert!(cases.len() >= 5);
    for c in cases {
        let name = c["name"].as_str().unwrap();
        let s = brentq(
            root_function(name),
            f(&c["lo"]),
            f(&c["hi"]),
            BrentqOptions::default(),
        )
        .unwrap();
        assert_eq!(s.status, Status::Converged, "{name}");
        assert!(
            (s.x - f(&c["x"])).abs() <= 1e-9,
            "{name}: {} vs {}",
            s.x,
            c["x"]
        );
        assert_eq!(
            s.evaluations as u64,
            c["function_calls"].as_u64().unwrap(),
            "{name}: calls"
        );
    }
}
