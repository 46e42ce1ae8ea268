//! Everything about a trial that does not depend on the gyroscope sensitivity S (DESIGN.md §2):
//! sensor conversion, the zero-phase low-pass, decimation, still periods, the gyroscope offset,
//! the initial pitch and the motion window. It is computed once per trial and rate; only the
//! strapdown runs inside the search.

use crate::error::{Error, Location, Result};
use crate::filter::{
    PAPER_CUTOFF_HZ, Padding, butter_lowpass, decimate, decimation_factor, filtfilt_many,
};
use crate::segment::{
    MotionWindow, StillConfig, StillPeriod, motion_window, period_mean, pitch_from_gravity,
    still_periods_scaled,
};
use crate::sensor::{SensorFile, Unit, accel_to_mps2};
use crate::strapdown::{Drift, STANDARD_GRAVITY, Strapdown, StrapdownOptions};
use crate::trial::Trial;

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
}

impl FilteredTrial {
    /// Converts and filters a trial. `sensor` gives the accelerometer calibration for raw
    /// units and the gyroscope's unit, nominal sensitivity and temperature coefficient.
    pub fn new(trial: &Trial, sensor: &SensorFile, options: &PrepareOptions) -> Result<Self> {
        let gyro_unit = trial.gyro().unit;
        let sensor_err = |message: String| Error::Sensor {
            location: Location::default(),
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
        let rate = trial.rate_hz();
        let coefficients = butter_lowpass(options.cutoff_hz, rate)?;
        let [gyro, fx, fz] = filtfilt_many([&gyro, &fx, &fz], &coefficients, options.padding)?;
        Ok(Self {
            name: trial.name().to_string(),
            rate_hz: rate,
            gyro_unit,
            nominal,
            gyro,
            fx,
            fz,
            temperature_compensated,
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
        let mut warnings = Vec::new();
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
