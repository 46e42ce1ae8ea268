//! Stances (zero velocity) of a foot IMU.

use std::ops::Range;

use crate::segment::{StillPeriod, runs_of_at_least};

/// Which zero-velocity test a sample passes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Detector {
    /// The largest gyroscope norm over the window is below `gyro_dps` (the angular-rate
    /// detector of foot-mounted navigation).
    #[default]
    GyroNorm,
    /// SHOE, the stance hypothesis optimal detector (Skog, Händel, Nilsson and Rantakokko,
    /// "Zero-velocity detection — an algorithm evaluation", IEEE TBME 2010): the generalised
    /// likelihood ratio over the window of the accelerometer (about gravity's direction) and
    /// the gyroscope, `T = (1/W)·Σ (|f − g₀·f̄/|f̄||²/σ_a² + |ω|²/σ_ω²) < γ`.
    Shoe {
        /// σ_a (m/s²).
        acc_sd_mps2: f64,
        /// σ_ω (deg/s).
        gyro_sd_dps: f64,
        /// γ.
        threshold: f64,
    },
}

impl StanceConfig {
    /// SHOE with OpenShoe's noise figures (σ_a = 0.01 m/s², σ_ω = 0.1 deg/s), PyShoe's window
    /// (5 samples at 200 Hz: 0.025 s) and γ = 10⁵, the best of a grid of γ and windows on the
    /// pooled figures of every shared recording (`docs/accuracy.md`).
    pub const SHOE: StanceConfig = StanceConfig {
        window_s: 0.025,
        gyro_dps: 30.0,
        min_duration_s: 0.06,
        detector: Detector::Shoe {
            acc_sd_mps2: 0.01,
            gyro_sd_dps: 0.1,
            threshold: 1e5,
        },
    };
}

impl std::str::FromStr for StanceConfig {
    type Err = crate::Error;
    /// `gyro` (the default detector) or `shoe` ([`StanceConfig::SHOE`]).
    fn from_str(s: &str) -> crate::Result<Self> {
        match s.trim() {
            "gyro" => Ok(Self::default()),
            "shoe" => Ok(Self::SHOE),
            other => Err(crate::Error::invalid(format!(
                "the stance detector must be gyro or shoe, not '{other}'"
            ))),
        }
    }
}

/// The stance (zero-velocity) detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceConfig {
    /// Centred window (s): of the largest gyroscope norm, or of SHOE's sum.
    pub window_s: f64,
    /// Largest gyroscope norm in the window (deg/s), for [`Detector::GyroNorm`].
    pub gyro_dps: f64,
    /// Shortest stance (s).
    pub min_duration_s: f64,
    /// The test.
    pub detector: Detector,
}

impl Default for StanceConfig {
    fn default() -> Self {
        Self {
            window_s: 0.05,
            gyro_dps: 30.0,
            min_duration_s: 0.06,
            detector: Detector::GyroNorm,
        }
    }
}

/// Stances by SHOE: the statistic over a centred window below γ, for long enough.
pub(crate) fn shoe_stances(
    gyro: &[Vec<f64>; 3],
    acc: &[Vec<f64>; 3],
    rate_hz: f64,
    config: &StanceConfig,
    g0: f64,
) -> Vec<StillPeriod> {
    let Detector::Shoe {
        acc_sd_mps2,
        gyro_sd_dps,
        threshold,
    } = config.detector
    else {
        return Vec::new();
    };
    let n = gyro[0].len();
    let w = ((config.window_s * rate_hz).round() as usize).clamp(1, n.max(1));
    let half = w / 2;
    let (va, vw) = (acc_sd_mps2.powi(2), gyro_sd_dps.to_radians().powi(2));
    let still = (0..n).map(|k| {
        let (lo, hi) = (k.saturating_sub(half), (k + w - half).min(n));
        let m = lo..hi;
        let len = m.len() as f64;
        let mean = [0, 1, 2].map(|a| acc[a][m.clone()].iter().sum::<f64>() / len);
        let norm = (mean[0] * mean[0] + mean[1] * mean[1] + mean[2] * mean[2]).sqrt();
        if norm == 0.0 {
            return false;
        }
        let up = mean.map(|v| g0 * v / norm);
        let t: f64 = m
            .map(|i| {
                let da: f64 = (0..3).map(|a| (acc[a][i] - up[a]).powi(2)).sum();
                let dw: f64 = (0..3).map(|a| gyro[a][i].powi(2)).sum();
                da / va + dw / vw
            })
            .sum::<f64>()
            / len;
        t < threshold
    });
    runs_of_at_least(still, config.min_duration_s, rate_hz)
}

/// Stances from the gyroscope norm (rad/s): the largest value over a centred window below the
/// threshold, for long enough.
pub(crate) fn detect_stances(
    norm: &[f64],
    rate_hz: f64,
    config: &StanceConfig,
) -> Vec<StillPeriod> {
    let n = norm.len();
    let half = ((config.window_s * rate_hz / 2.0).round() as usize).min(n);
    let threshold = config.gyro_dps.to_radians();
    // Samples above the threshold spoil every window that contains them.
    let mut spoiled = vec![false; n];
    for (i, &v) in norm.iter().enumerate() {
        if v >= threshold {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
            spoiled[lo..hi].iter_mut().for_each(|s| *s = true);
        }
    }
    runs_of_at_least(
        spoiled.iter().map(|bad| !bad),
        config.min_duration_s,
        rate_hz,
    )
}

/// The middle half of a stance, where the foot is flat: a gyroscope detector's stance also
/// holds the settling after the landing and the roll before the push-off, which would make the
/// accelerometer check read the detector's threshold rather than the accelerometer
/// (`docs/method.md`, "The accelerometer check").
pub(crate) fn foot_flat(p: &StillPeriod) -> Range<usize> {
    let q = p.len() / 4;
    p.start + q..p.end - q
}
