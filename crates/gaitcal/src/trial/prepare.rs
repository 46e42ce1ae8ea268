//! Everything about a trial that does not depend on the gyroscope sensitivity S (docs/architecture.md):
//! sensor conversion, the zero-phase low-pass, decimation, still periods, the gyroscope offset,
//! the initial pitch and the motion window. It is computed once per trial and rate; only the
//! strapdown runs inside the search.

use crate::error::{Error, Location, Num, Result};
use crate::filter::{
    PAPER_CUTOFF_HZ, Padding, butter_lowpass, decimate, decimation_factor, filtfilt_many,
};
use crate::segment::{
    MotionWindow, StillConfig, StillPeriod, motion_window, period_mean, pitch_from_gravity,
    still_periods_scaled,
};
use crate::sensor::{SensorFile, accel_to_mps2};
use crate::strapdown::{Drift, Strapdown, StrapdownOptions};
use crate::trial::Trial;
use crate::units::{STANDARD_GRAVITY, Unit};

/// Options of the S-independent pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PrepareOptions {
    /// Low-pass cut-off (Hz), 15 Hz in the paper.
    pub cutoff_hz: f64,
    /// `filtfilt` padding.
    pub padding: Padding,
    /// Still-period detector.
    pub still: StillConfig,
    /// Gravity (m/s²).
    pub g0: f64,
}

impl Default for PrepareOptions {
    fn default() -> Self {
        Self {
            cutoff_hz: PAPER_CUTOFF_HZ,
            padding: Padding::Scipy,
            still: StillConfig::default(),
            g0: STANDARD_GRAVITY,
        }
    }
}

/// A trial converted and low-passed at its own rate, ready to be decimated to any rate that
/// divides it.
#[derive(Debug, Clone)]
pub struct FilteredTrial {
    name: String,
    rate_hz: f64,
    gyro_unit: Unit,
    nominal: f64,
    /// Gyroscope output, temperature-compensated when possible, low-passed (input unit).
    gyro: Vec<f64>,
    fx: Vec<f64>,
    fz: Vec<f64>,
    temperature_compensated: bool,
    /// Saturation found in the raw channels.
    warnings: Vec<String>,
}

impl FilteredTrial {
    /// Converts and filters a trial. `sensor` gives the accelerometer calibration for raw
    /// units and the gyroscope's unit, nominal sensitivity and temperature coefficient.
    pub fn new(trial: &Trial, sensor: &SensorFile, options: &PrepareOptions) -> Result<Self> {
        let gyro_unit = trial.gyro().unit;
        let sensor_err = |message: String| Error::Sensor {
            location: sensor
                .source
                .as_deref()
                .map(Location::file)
                .unwrap_or_default(),
            message,
        };
        if let Some(g) = &sensor.gyro
            && g.unit != gyro_unit
        {
            return Err(sensor_err(format!(
                "its gyroscope unit ({}) does not match the trial's gyro column ({gyro_unit}) in {}",
                g.unit,
                trial.name()
            )));
        }
        let nominal = sensor
            .gyro
            .as_ref()
            .and_then(|g| g.nominal())
            .or_else(|| gyro_unit.default_gyro_nominal())
            .ok_or_else(|| {
                Error::invalid(format!(
                    "{}: the gyroscope is in {gyro_unit}, which has no default sensitivity; give a \
                     sensor file with gyro.nominal_per_dps or a bracket",
                    trial.name()
                ))
            })?;
        let what = |axis: &str| format!("{} {axis}", trial.name());
        let fx = accel_to_mps2(
            &trial.acc_x().values,
            trial.acc_x().unit,
            sensor.accel_axis('x'),
            options.g0,
            &what("acc_x"),
        )?;
        let fz = accel_to_mps2(
            &trial.acc_z().values,
            trial.acc_z().unit,
            sensor.accel_axis('z'),
            options.g0,
            &what("acc_z"),
        )?;
        let coeff = sensor.gyro.as_ref().and_then(|g| g.temp_coeff_per_c);
        let (gyro, temperature_compensated) = match (coeff, trial.temp_c()) {
            // V − k_T·T: the constant part k_T·T_ref goes with the still offset.
            (Some(k), Some(t)) => (
                trial
                    .gyro()
                    .values
                    .iter()
                    .zip(t)
                    .map(|(v, t)| v - k * t)
                    .collect(),
                true,
            ),
            _ => (trial.gyro().values.clone(), false),
        };
        let warnings = [
            ("gyro", trial.gyro()),
            ("acc_x", trial.acc_x()),
            ("acc_z", trial.acc_z()),
        ]
        .into_iter()
        .filter_map(|(what, c)| {
            saturated(&c.values, c.unit).map(|(value, count)| {
                format!(
                    "{what} is held at {value}, a rail of its unit, for {count} samples: \
                     a clipped or saturated channel makes the displacement, and so the fit, wrong",
                    value = Num(value)
                )
            })
        })
        .collect();
        let rate = trial.rate_hz();
        let coefficients = butter_lowpass(options.cutoff_hz, rate)?;
        // Name the trial when it is shorter than the filter's pad.
        let [gyro, fx, fz] = filtfilt_many([&gyro, &fx, &fz], &coefficients, options.padding)
            .map_err(|e| match e {
                Error::TooShort { len, min, .. } => Error::TooShort {
                    what: format!(
                        "{}: the trial (for the zero-phase filter's pad)",
                        trial.name()
                    ),
                    len,
                    min,
                },
                e => e,
            })?;
        Ok(Self {
            name: trial.name().to_string(),
            rate_hz: rate,
            gyro_unit,
            nominal,
            gyro,
            fx,
            fz,
            temperature_compensated,
            warnings,
        })
    }

    /// The trial's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The native rate (Hz).
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// The nominal gyroscope sensitivity used for still detection and the default bracket.
    pub fn nominal_sensitivity(&self) -> f64 {
        self.nominal
    }

    /// The gyroscope unit.
    pub fn gyro_unit(&self) -> Unit {
        self.gyro_unit
    }

    /// Decimates to `rate_hz` (None: the native rate) and segments.
    pub fn at_rate(&self, rate_hz: Option<f64>, options: &PrepareOptions) -> Result<PreparedTrial> {
        let q = match rate_hz {
            Some(r) => decimation_factor(self.rate_hz, r)
                .map_err(|e| Error::invalid(format!("{}: {e}", self.name)))?,
            None => 1,
        };
        let rate = self.rate_hz / q as f64;
        let (gyro, fx, fz) = if q == 1 {
            (self.gyro.clone(), self.fx.clone(), self.fz.clone())
        } else {
            (
                decimate(&self.gyro, q)?,
                decimate(&self.fx, q)?,
                decimate(&self.fz, q)?,
            )
        };
        let to_rad = self.gyro_unit.gyro_to_radps();
        // Still detection at the nominal sensitivity: it must not depend on the S searched.
        let to_dps = to_rad / self.nominal * 180.0 / std::f64::consts::PI;
        let still = still_periods_scaled(
            &gyro,
            to_dps,
            Some((&fx, &fz)),
            rate,
            options.g0,
            &options.still,
        )?;
        let motion = motion_window(&still, gyro.len(), rate, &options.still, &self.name)?;
        let offset = period_mean(&gyro, motion.initial);
        let (fx0, fz0) = (
            period_mean(&fx, motion.initial),
            period_mean(&fz, motion.initial),
        );
        let theta0 = pitch_from_gravity(fx0, fz0);
        let mut warnings = self.warnings.clone();
        let gravity = fx0.hypot(fz0);
        if (gravity / options.g0 - 1.0).abs() > 0.01 {
            warnings.push(format!(
                "the accelerometer reads {gravity:.3} m/s² at rest, {:+.1} % from g = {}: check its \
                 calibration",
                (gravity / options.g0 - 1.0) * 100.0,
                options.g0
            ));
        }
        let gyro_rate = gyro.iter().map(|v| (v - offset) * to_rad).collect();
        Ok(PreparedTrial {
            name: self.name.clone(),
            rate_hz: rate,
            decimation: q,
            gyro_unit: self.gyro_unit,
            nominal_sensitivity: self.nominal,
            gyro_rate,
            fx_mps2: fx,
            fz_mps2: fz,
            still,
            motion,
            gyro_offset: offset,
            theta0_rad: theta0,
            temperature_compensated: self.temperature_compensated,
            warnings,
        })
    }
}

/// A trial's S-independent signals at one rate.
#[derive(Debug, Clone)]
pub struct PreparedTrial {
    /// The trial's name.
    pub name: String,
    /// The processing rate (Hz).
    pub rate_hz: f64,
    /// The decimation factor from the native rate.
    pub decimation: usize,
    /// The gyroscope's unit.
    pub gyro_unit: Unit,
    /// The nominal sensitivity (unit/(deg/s)).
    pub nominal_sensitivity: f64,
    /// Offset-corrected gyroscope, scaled so that ω [rad/s] = `gyro_rate / S`.
    pub gyro_rate: Vec<f64>,
    /// Specific force along sensor x (m/s²), low-passed.
    pub fx_mps2: Vec<f64>,
    /// Specific force along sensor z (m/s²), low-passed.
    pub fz_mps2: Vec<f64>,
    /// All still periods.
    pub still: Vec<StillPeriod>,
    /// The rest–motion–rest structure.
    pub motion: MotionWindow,
    /// The gyroscope offset (input unit, after temperature compensation if applied).
    pub gyro_offset: f64,
    /// The initial pitch from gravity (rad).
    pub theta0_rad: f64,
    /// Whether the temperature coefficient of the sensor file was applied.
    pub temperature_compensated: bool,
    /// Anything a user should know about this trial.
    pub warnings: Vec<String>,
}

impl PreparedTrial {
    /// Converts, filters, decimates and segments in one call.
    pub fn new(
        trial: &Trial,
        sensor: &SensorFile,
        rate_hz: Option<f64>,
        options: &PrepareOptions,
    ) -> Result<Self> {
        FilteredTrial::new(trial, sensor, options)?.at_rate(rate_hz, options)
    }

    /// The strapdown integrator over the motion window.
    pub fn strapdown(&self, drift: Drift, g0: f64) -> Result<Strapdown> {
        let w = self.motion.window.clone();
        Strapdown::new(
            &self.gyro_rate[w.clone()],
            &self.fx_mps2[w.clone()],
            &self.fz_mps2[w],
            self.rate_hz,
            self.theta0_rad,
            StrapdownOptions { g0, drift },
        )
    }

    /// The time (s from the trial's first sample) of sample `i`.
    pub fn time_s(&self, i: usize) -> f64 {
        i as f64 / self.rate_hz
    }
}

/// A channel held at a rail: `(value, samples)` when its largest or smallest value lies at a
/// rail of its unit and is held for runs of at least [`SATURATION_RUN`] samples. The rails
/// (where a sensor's output stops while its input goes on) are the ends of an n-bit ADC
/// (`counts`: 0 and 2ⁿ − 1, n = 8…16), the ends of a 3.3 or 5 V ADC (`mV`, `V`, within 1.5
/// codes of the paper's 12-bit converter), and the common full-scale ranges of calibrated
/// sensors within 1 % (±125 … ±4000 deg/s; ±2 … ±32 g). A smooth peak that merely touches its
/// extreme is not at a rail, which is why the extreme alone is not enough.
pub fn saturated(values: &[f64], unit: Unit) -> Option<(f64, usize)> {
    // Eight independent lanes of compare-and-select, which vectorise (a fold of f64::min
    // does not): this runs on three channels of every trial of every fit.
    let (mut lo8, mut hi8) = ([f64::INFINITY; 8], [f64::NEG_INFINITY; 8]);
    let chunks = values.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for k in 0..8 {
            lo8[k] = if c[k] < lo8[k] { c[k] } else { lo8[k] };
            hi8[k] = if c[k] > hi8[k] { c[k] } else { hi8[k] };
        }
    }
    let (lo, hi) = rest
        .iter()
        .chain(&lo8)
        .chain(&hi8)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
            (lo.min(v), hi.max(v))
        });
    if hi <= lo {
        return None;
    }
    let near = |v: f64, rail: f64, tol: f64| (v - rail).abs() <= tol;
    let at_rail = |v: f64| match unit {
        Unit::Counts => v == 0.0 || (8..=16).any(|n| v == f64::from((1u32 << n) - 1)),
        Unit::MilliVolt | Unit::Volt => {
            let k = if unit == Unit::Volt { 1e-3 } else { 1.0 };
            let tol = 1.5 * 5000.0 / 4096.0 * k;
            [0.0, 3300.0 * k, 5000.0 * k]
                .iter()
                .any(|&r| near(v, r, tol))
        }
        Unit::DegPerSec | Unit::RadPerSec => {
            let dps = if unit == Unit::RadPerSec {
                v.to_degrees()
            } else {
                v
            };
            [125.0, 250.0, 500.0, 1000.0, 2000.0, 4000.0]
                .iter()
                .any(|&r| near(dps.abs(), r, 0.01 * r))
        }
        Unit::G | Unit::MetersPerSec2 => {
            let g = if unit == Unit::MetersPerSec2 {
                v / STANDARD_GRAVITY
            } else {
                v
            };
            [2.0, 4.0, 8.0, 16.0, 32.0]
                .iter()
                .any(|&r| near(g.abs(), r, 0.01 * r))
        }
    };
    [hi, lo]
        .into_iter()
        .filter(|&extreme| at_rail(extreme))
        .map(|extreme| {
            let (mut count, mut run) = (0, 0);
            for &v in values.iter().chain(std::iter::once(&f64::NAN)) {
                if v == extreme {
                    run += 1;
                } else {
                    if run >= SATURATION_RUN {
                        count += run;
                    }
                    run = 0;
                }
            }
            (extreme, count)
        })
        .filter(|&(_, count)| count > 0)
        .max_by_key(|&(_, count)| count)
}

/// The shortest run at a rail that counts as saturation.
pub const SATURATION_RUN: usize = 3;

#[cfg(test)]
mod tests {
    use super::*;

    /// A half sine of `amplitude` around `offset`, optionally clamped at `rail`, quantised to
    /// `lsb`.
    fn pulse(offset: f64, amplitude: f64, rail: Option<f64>, lsb: f64) -> Vec<f64> {
        (0..400)
            .map(|i| {
                let v = offset + amplitude * (std::f64::consts::PI * i as f64 / 399.0).sin();
                let v = rail.map_or(v, |r| v.min(r));
                (v / lsb).round() * lsb
            })
            .collect()
    }

    #[test]
    fn a_channel_held_at_a_rail_is_saturated_and_a_smooth_peak_is_not() {
        // 12-bit counts clamped at 4095: saturated, with the samples held there.
        let (v, n) = saturated(&pulse(2000.0, 3000.0, Some(4095.0), 1.0), Unit::Counts).unwrap();
        assert_eq!(v, 4095.0);
        assert!(n > 100, "{n}");
        // The same pulse below the rail: a quantised peak repeats its top code, but it is no rail.
        assert_eq!(
            saturated(&pulse(2000.0, 1500.0, None, 1.0), Unit::Counts),
            None
        );
        assert_eq!(
            saturated(&pulse(1310.0, 100.0, None, 1.22), Unit::MilliVolt),
            None
        );
        // A ±2000 deg/s gyroscope clipped; a 5 V ADC in mV; a ±16 g accelerometer in m/s².
        assert!(saturated(&pulse(0.0, 2500.0, Some(2000.0), 0.01), Unit::DegPerSec).is_some());
        assert!(saturated(&pulse(2500.0, 3000.0, Some(4999.0), 1.0), Unit::MilliVolt).is_some());
        let g16 = 16.0 * STANDARD_GRAVITY;
        assert!(saturated(&pulse(0.0, 200.0, Some(g16), 1e-3), Unit::MetersPerSec2).is_some());
        // Two samples at the rail are a peak that touched it, not a run.
        let mut touch = pulse(0.0, 1500.0, None, 0.01);
        touch[200] = 2000.0;
        touch[201] = 2000.0;
        assert_eq!(saturated(&touch, Unit::DegPerSec), None);
        assert_eq!(saturated(&[], Unit::Counts), None);
        assert_eq!(saturated(&[4095.0; 10], Unit::Counts), None);
    }
}
