//! Stances (zero velocity) of a foot IMU.

use std::ops::Range;

use crate::segment::{StillPeriod, runs_of_at_least};

/// The stance (zero-velocity) detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceConfig {
    /// Centred window for the largest gyroscope norm (s).
    pub window_s: f64,
    /// Largest gyroscope norm in the window (deg/s).
    pub gyro_dps: f64,
    /// Shortest stance (s).
    pub min_duration_s: f64,
}

impl Default for StanceConfig {
    fn default() -> Self {
        Self {
            window_s: 0.05,
            gyro_dps: 30.0,
            min_duration_s: 0.06,
        }
    }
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
