//! Still periods, the gyroscope offset, the initial pitch and the motion window (paper §3.2).
//!
//! A sample is *still* when, over a centred window of `window_s`:
//!
//! * the standard deviation of the gyroscope (in deg/s, at the nominal sensitivity) is below
//!   `gyro_sd_dps`,
//! * the standard deviation of each accelerometer axis is below `accel_sd_mps2`, and
//! * the mean specific-force magnitude is within `accel_norm_tol_mps2` of g₀.
//!
//! Runs of still samples that last at least `min_duration_s` are still periods. The windowed
//! standard deviation needs no offset, so it works on raw, uncalibrated output; the magnitude
//! test stops a slow steady rotation from counting as rest.
//!
//! From the still periods: the gyroscope offset is the mean output in the first one (the
//! paper: "estimated when the subject stood still before stepping"), the initial pitch is
//! `θ₀ = atan2(f̄x, f̄z)` over it (docs/method.md: instep sensors sit 15–55° pitched, so θ₀ is
//! never assumed 0), and the motion window runs from the last sample of the first still period
//! to the first sample of the last one. A trial with no still period at its start, or none at
//! its end, is an error, never a guess.

use std::ops::Range;

use super::stats::mean;
use crate::error::{Error, Result, ensure_finite, ensure_positive};

/// Thresholds of the still-period detector. The defaults suit a foot at rest on the floor with
/// a consumer or analog IMU; they are not tuned to any one data set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StillConfig {
    /// Length of the centred window for the standard deviations (s). Default 0.1 s.
    pub window_s: f64,
    /// Largest gyroscope standard deviation that counts as still (deg/s). Default 2 deg/s,
    /// about ten times the filtered noise of the paper's ENC-03J.
    pub gyro_sd_dps: f64,
    /// Largest standard deviation of each accelerometer axis (m/s²). Default 0.15 m/s².
    pub accel_sd_mps2: f64,
    /// Largest deviation of |f| from g₀ (m/s²). Default 0.6 m/s² (6 %), loose enough for an
    /// accelerometer that is a few per cent off, which the in-use check reports separately.
    pub accel_norm_tol_mps2: f64,
    /// Shortest run that counts as a still period (s). Default 0.3 s.
    pub min_duration_s: f64,
    /// The first still period must begin within this time of the trial's start, and the last
    /// must end within it of the trial's end (s). Default 0.5 s.
    pub edge_slack_s: f64,
}

impl Default for StillConfig {
    fn default() -> Self {
        Self {
            window_s: 0.1,
            gyro_sd_dps: 2.0,
            accel_sd_mps2: 0.15,
            accel_norm_tol_mps2: 0.6,
            min_duration_s: 0.3,
            edge_slack_s: 0.5,
        }
    }
}

impl StillConfig {
    fn validate(&self) -> Result<()> {
        ensure_positive("still window (s)", self.window_s)?;
        ensure_positive("gyroscope SD threshold (deg/s)", self.gyro_sd_dps)?;
        ensure_positive("accelerometer SD threshold (m/s²)", self.accel_sd_mps2)?;
        ensure_positive("gravity tolerance (m/s²)", self.accel_norm_tol_mps2)?;
        ensure_positive("minimum still duration (s)", self.min_duration_s)?;
        if !(self.edge_slack_s.is_finite() && self.edge_slack_s >= 0.0) {
            return Err(Error::invalid("edge slack must be finite and >= 0"));
        }
        Ok(())
    }
}

/// A run of still samples, `start..end` (end exclusive).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StillPeriod {
    /// First still sample.
    pub start: usize,
    /// One past the last still sample.
    pub end: usize,
}

impl StillPeriod {
    /// The sample range.
    pub fn range(&self) -> Range<usize> {
        self.start..self.end
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// True when the period has no samples.
    pub fn is_empty(&self) -> bool {
        self.end <= self.start
    }
}

/// The still periods of a recording.
///
/// `gyro_dps` is the gyroscope in deg/s, or raw output divided by the nominal sensitivity (the
/// offset does not matter). `accel`, when given, is `(fx, fz)` in m/s²; without it (a gyroscope
/// alone on a turntable) only the gyroscope test applies.
pub fn still_periods(
    gyro_dps: &[f64],
    accel: Option<(&[f64], &[f64])>,
    rate_hz: f64,
    g0: f64,
    config: &StillConfig,
) -> Result<Vec<StillPeriod>> {
    still_periods_scaled(gyro_dps, 1.0, accel, rate_hz, g0, config)
}

/// [`still_periods`] of `gyro · to_dps` without materialising the product.
pub(crate) fn still_periods_scaled(
    gyro: &[f64],
    to_dps: f64,
    accel: Option<(&[f64], &[f64])>,
    rate_hz: f64,
    g0: f64,
    config: &StillConfig,
) -> Result<Vec<StillPeriod>> {
    config.validate()?;
    ensure_positive("sampling rate (Hz)", rate_hz)?;
    ensure_positive("g0", g0)?;
    if gyro.is_empty() {
        return Err(Error::TooShort {
            what: "gyroscope signal".into(),
            len: 0,
            min: 1,
        });
    }
    ensure_finite("gyroscope", gyro)?;
    let n = gyro.len();
    if let Some((fx, fz)) = accel {
        for (what, v) in [("fx", fx), ("fz", fz)] {
            if v.len() != n {
                return Err(Error::LengthMismatch {
                    what: what.into(),
                    expected: n,
                    found: v.len(),
                });
            }
            ensure_finite(what, v)?;
        }
    }
    // A window longer than the signal is the whole signal (and keeps the sums in range).
    let w = ((config.window_s * rate_hz).round() as usize).clamp(3, 2 * n + 1) | 1;
    let half = w / 2;
    // Running sums of x and x² for the gyroscope and both axes, and of |f|, over the sliding
    // window [i − half, i + half]. Sums are taken about each signal's first value, so that a
    // large constant (a 1.3 V offset) costs no precision; no per-sample array is allocated.
    let reference = [
        gyro[0],
        accel.map_or(0.0, |a| a.0[0]),
        accel.map_or(0.0, |a| a.1[0]),
    ];
    let terms = |i: usize| -> [f64; 7] {
        let g = (gyro[i] - reference[0]) * to_dps;
        match accel {
            Some((fx, fz)) => {
                let (x, z) = (fx[i] - reference[1], fz[i] - reference[2]);
                [
                    g,
                    g * g,
                    x,
                    x * x,
                    z,
                    z * z,
                    (fx[i] * fx[i] + fz[i] * fz[i]).sqrt(),
                ]
            }
            None => [g, g * g, 0.0, 0.0, 0.0, 0.0, 0.0],
        }
    };
    let mut sums = [0.0_f64; 7];
    let mut hi = 0usize;
    // var < t² ⇔ m·Σx² − (Σx)² < t²·m²: no division or square root per sample.
    let below = |s: &[f64; 7], k: usize, m: f64, t: f64| m * s[k + 1] - s[k] * s[k] < t * t * m * m;
    let mut still = Vec::with_capacity(n);
    for i in 0..n {
        // The window [i − half, i + half]: the sample leaving it is removed before the one
        // entering is added, its terms computed again (the same bits as when it was added).
        let lo = i.saturating_sub(half);
        if i > half {
            let t = terms(i - half - 1);
            sums.iter_mut().zip(t).for_each(|(a, b)| *a -= b);
        }
        while hi < (i + half + 1).min(n) {
            let t = terms(hi);
            sums.iter_mut().zip(t).for_each(|(a, b)| *a += b);
            hi += 1;
        }
        let m = (hi - lo) as f64;
        still.push(
            below(&sums, 0, m, config.gyro_sd_dps)
                && (accel.is_none()
                    || (below(&sums, 2, m, config.accel_sd_mps2)
                        && below(&sums, 4, m, config.accel_sd_mps2)
                        && (sums[6] - g0 * m).abs() < config.accel_norm_tol_mps2 * m)),
        );
    }
    Ok(runs_of_at_least(
        still.iter().copied(),
        config.min_duration_s,
        rate_hz,
    ))
}

/// The rest–motion–rest structure of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionWindow {
    /// The first still period (the offset and θ₀ come from it).
    pub initial: StillPeriod,
    /// The last still period.
    pub last: StillPeriod,
    /// The integration window: from the last sample of `initial` to the first of `last`,
    /// inclusive of both.
    pub window: Range<usize>,
}

/// Finds the motion window of a trial from its still periods. `what` names the trial in errors.
pub fn motion_window(
    periods: &[StillPeriod],
    n: usize,
    rate_hz: f64,
    config: &StillConfig,
    what: &str,
) -> Result<MotionWindow> {
    let slack = (config.edge_slack_s * rate_hz).round() as usize;
    let thresholds = format!(
        "(thresholds: gyroscope SD < {} deg/s, accelerometer SD < {} m/s², ||f| - g| < {} m/s², \
         for at least {} s)",
        config.gyro_sd_dps, config.accel_sd_mps2, config.accel_norm_tol_mps2, config.min_duration_s
    );
    let initial = match periods.first() {
        Some(p) if p.start <= slack => *p,
        _ => {
            return Err(Error::Segmentation {
                what: what.to_string(),
                message: format!(
                    "no still period at the start: the foot must stand still before it moves, \
                     for the gyroscope offset and the initial pitch {thresholds}"
                ),
            });
        }
    };
    let last = match periods.last() {
        Some(p) if p.end.saturating_add(slack) >= n && p.start >= initial.end => *p,
        _ => {
            return Err(Error::Segmentation {
                what: what.to_string(),
                message: format!(
                    "no still period at the end: the motion never stops, so the velocity drift \
                     cannot be removed {thresholds}"
                ),
            });
        }
    };
    Ok(MotionWindow {
        initial,
        last,
        window: (initial.end - 1)..(last.start + 1),
    })
}

/// The mean of `x` over a still period: the gyroscope offset, or the mean specific force.
pub fn period_mean(x: &[f64], period: StillPeriod) -> f64 {
    mean(&x[period.range()])
}

/// The pitch from gravity, `θ = atan2(f̄x, f̄z)` (docs/method.md): standing level reads
/// f = (0, +g₀), a toe-up pitch θ reads (g₀ sin θ, g₀ cos θ).
pub fn pitch_from_gravity(fx_mean: f64, fz_mean: f64) -> f64 {
    fx_mean.atan2(fz_mean)
}

/// The runs of `true` in `mask` that last at least `min_duration_s` (at least one sample), as
/// periods: the still periods here, the stances of a six-axis recording.
pub(crate) fn runs_of_at_least(
    mask: impl Iterator<Item = bool>,
    min_duration_s: f64,
    rate_hz: f64,
) -> Vec<StillPeriod> {
    let min_len = ((min_duration_s * rate_hz).round() as usize).max(1);
    let mut periods = Vec::new();
    let mut start = None;
    for (i, on) in mask.chain(std::iter::once(false)).enumerate() {
        match (on, start) {
            (true, None) => start = Some(i),
            (false, Some(s)) => {
                if i - s >= min_len {
                    periods.push(StillPeriod { start: s, end: i });
                }
                start = None;
            }
            _ => {}
        }
    }
    periods
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rest_move_rest(fs: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let n = (4.0 * fs) as usize;
        let mut g = vec![0.0; n];
        let mut fx = vec![9.80665 * 0.5_f64.sin(); n];
        let mut fz = vec![9.80665 * 0.5_f64.cos(); n];
        for i in (1.5 * fs) as usize..(2.5 * fs) as usize {
            let t = i as f64 / fs;
            g[i] = 100.0 * (7.0 * t).sin();
            fx[i] += 3.0 * (5.0 * t).sin();
            fz[i] += 2.0 * (9.0 * t).cos();
        }
        (g, fx, fz)
    }

    #[test]
    fn finds_rest_before_and_after() {
        let fs = 200.0;
        let (g, fx, fz) = rest_move_rest(fs);
        let c = StillConfig::default();
        let p = still_periods(&g, Some((&fx, &fz)), fs, 9.80665, &c).unwrap();
        assert_eq!(p.len(), 2, "{p:?}");
        let m = motion_window(&p, g.len(), fs, &c, "t").unwrap();
        assert_eq!(m.initial.start, 0);
        assert!(
            m.window.start < 300 && m.window.start > 280,
            "{:?}",
            m.window
        );
        assert!(m.window.end > 500 && m.window.end < 520, "{:?}", m.window);
        let th = pitch_from_gravity(period_mean(&fx, m.initial), period_mean(&fz, m.initial));
        assert!((th - 0.5).abs() < 1e-12);
    }

    #[test]
    fn a_raw_offset_does_not_matter() {
        let fs = 200.0;
        let (g, fx, fz) = rest_move_rest(fs);
        let shifted: Vec<f64> = g.iter().map(|v| v + 1310.0 / 0.67).collect();
        let c = StillConfig::default();
        assert_eq!(
            still_periods(&g, Some((&fx, &fz)), fs, 9.80665, &c).unwrap(),
            still_periods(&shifted, Some((&fx, &fz)), fs, 9.80665, &c).unwrap()
        );
    }

    #[test]
    fn no_rest_at_start_or_end_is_an_error() {
        let fs = 200.0;
        let (g, fx, fz) = rest_move_rest(fs);
        let c = StillConfig::default();
        let cut = 320;
        let p = still_periods(&g[cut..], Some((&fx[cut..], &fz[cut..])), fs, 9.80665, &c).unwrap();
        let e = motion_window(&p, g.len() - cut, fs, &c, "t.csv").unwrap_err();
        assert!(
            e.to_string().contains("no still period at the start"),
            "{e}"
        );
        let end = 480;
        let p = still_periods(&g[..end], Some((&fx[..end], &fz[..end])), fs, 9.80665, &c).unwrap();
        let e = motion_window(&p, end, fs, &c, "t.csv").unwrap_err();
        assert!(e.to_string().contains("no still period at the end"), "{e}");
        let p = still_periods(&g[..200], Some((&fx[..200], &fz[..200])), fs, 9.80665, &c).unwrap();
        assert!(
            motion_window(&p, 200, fs, &c, "t").is_err(),
            "rest only has no motion to end"
        );
    }

    #[test]
    fn bad_input_is_a_typed_error() {
        let c = StillConfig::default();
        assert!(still_periods(&[], None, 100.0, 9.8, &c).is_err());
        assert!(still_periods(&[0.0, f64::NAN], None, 100.0, 9.8, &c).is_err());
        assert!(still_periods(&[0.0; 3], Some((&[0.0; 2], &[0.0; 3])), 100.0, 9.8, &c).is_err());
        assert!(still_periods(&[0.0; 3], None, 0.0, 9.8, &c).is_err());
        let bad = StillConfig {
            window_s: -1.0,
            ..c
        };
        assert!(still_periods(&[0.0; 3], None, 100.0, 9.8, &bad).is_err());
    }
}
