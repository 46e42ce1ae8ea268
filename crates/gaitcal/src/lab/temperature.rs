//! The gyroscope offset against temperature (paper Eq. 1): `V = β₁·T + β₀` by least squares
//! over a log of the gyroscope at rest.

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use crate::error::{Error, Result, ensure_finite};
use crate::io::csv::{check_cells, read_columns, unit_of};
use crate::io::read_input;
use crate::stats::mean;
use crate::trial::Channel;
use crate::units::{TEMPERATURE_RANGE_C, Unit};

/// The fitted offset-vs-temperature model `V = β₁·T + β₀` (paper Eq. 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TemperatureFit {
    /// β₁, in unit/°C.
    pub beta1_per_c: f64,
    /// The standard error of β₁ (unit/°C): residual SD / √Σ(T − T̄)².
    pub beta1_se_per_c: f64,
    /// β₀, in unit (the output extrapolated to 0 °C).
    pub beta0: f64,
    /// The residual standard deviation, √(SSR/(n − 2)), in unit.
    pub residual_sd: f64,
    /// The coefficient of determination.
    pub r_squared: f64,
    /// Number of samples.
    pub n: usize,
    /// Lowest temperature seen (°C).
    pub t_min_c: f64,
    /// Highest temperature seen (°C).
    pub t_max_c: f64,
}

impl TemperatureFit {
    /// β₁ in (deg/s)/°C for a gyroscope of sensitivity `s` unit/(deg/s).
    pub fn beta1_dps_per_c(&self, sensitivity_per_dps: f64) -> f64 {
        self.beta1_per_c / sensitivity_per_dps
    }

    /// The largest offset drift over the temperatures seen, |β₁|·(T_max − T_min), in unit.
    pub fn max_drift(&self) -> f64 {
        self.beta1_per_c.abs() * (self.t_max_c - self.t_min_c)
    }

    /// The model's output at temperature `t` (unit).
    pub fn offset_at(&self, t_c: f64) -> f64 {
        self.beta1_per_c * t_c + self.beta0
    }
}

/// Least-squares fit of `V = β₁·T + β₀` over (T, V) pairs (paper §3.1, Eq. 1), solved with
/// nalgebra's SVD on the design matrix `[T 1]`.
pub fn fit_temperature(temp_c: &[f64], output: &[f64]) -> Result<TemperatureFit> {
    if temp_c.len() != output.len() {
        return Err(Error::LengthMismatch {
            what: "output".into(),
            expected: temp_c.len(),
            found: output.len(),
        });
    }
    if temp_c.len() < 3 {
        return Err(Error::TooShort {
            what: "temperature log".into(),
            len: temp_c.len(),
            min: 3,
        });
    }
    ensure_finite("temperature", temp_c)?;
    ensure_finite("output", output)?;
    let n = temp_c.len();
    let t_min = temp_c.iter().copied().fold(f64::INFINITY, f64::min);
    let t_max = temp_c.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if t_max - t_min <= 1e-9 * t_max.abs().max(1.0) {
        return Err(Error::invalid(format!(
            "the temperature does not vary ({t_min} °C throughout): β₁ cannot be estimated"
        )));
    }
    // Centre T for conditioning; β₀ is shifted back below.
    let t_mean = mean(temp_c);
    let design = DMatrix::from_fn(n, 2, |i, j| if j == 0 { temp_c[i] - t_mean } else { 1.0 });
    let y = DVector::from_column_slice(output);
    let beta = design
        .clone()
        .try_svd(true, true, f64::EPSILON, 1000)
        .ok_or_else(|| Error::invalid("temperature regression failed: no convergence"))?
        .solve(&y, 1e-12)
        .map_err(|e| Error::invalid(format!("temperature regression failed: {e}")))?;
    let (beta1, intercept) = (beta[0], beta[1]);
    let residuals = &y - &design * &beta;
    let ssr = residuals.norm_squared();
    let y_mean = mean(output);
    let sst: f64 = output.iter().map(|v| (v - y_mean).powi(2)).sum();
    let residual_sd = (ssr / (n - 2) as f64).sqrt();
    let stt: f64 = temp_c.iter().map(|t| (t - t_mean).powi(2)).sum();
    Ok(TemperatureFit {
        beta1_per_c: beta1,
        beta1_se_per_c: residual_sd / stt.sqrt(),
        beta0: intercept - beta1 * t_mean,
        residual_sd,
        r_squared: if sst > 0.0 { 1.0 - ssr / sst } else { 1.0 },
        n,
        t_min_c: t_min,
        t_max_c: t_max,
    })
}

/// A gyroscope offset log against temperature (paper §3.1, §4: 13 h at 0.05 Hz).
#[derive(Debug, Clone, PartialEq)]
pub struct TemperatureLog {
    /// Temperature (°C).
    pub temp_c: Vec<f64>,
    /// The gyroscope output at rest.
    pub gyro: Channel,
}

/// Reads a temperature log: a CSV with `temp_C` and one gyroscope column (`gyro_<unit>`);
/// `time_s` and other columns are optional and ignored.
pub fn read_temperature_log(path: &Path) -> Result<TemperatureLog> {
    let bytes = read_input(path)?;
    let (mut columns, unit) = read_columns(&bytes, path, |names, loc| {
        let temp = names
            .iter()
            .position(|n| n == "temp_C")
            .ok_or_else(|| Error::parse(loc.clone(), "missing column 'temp_C'"))?;
        let mut gyro = None;
        for (i, n) in names.iter().enumerate() {
            if let Some(u) = unit_of(
                n,
                "gyro_",
                &loc.clone().at_named_column(i + 1, n.clone()),
                Unit::is_gyro_unit,
            )? {
                if gyro.is_some() {
                    return Err(Error::parse(
                        loc.clone().at_named_column(i + 1, n.clone()),
                        "more than one gyroscope column",
                    ));
                }
                gyro = Some((i, n.clone(), u));
            }
        }
        let (gi, gname, unit) =
            gyro.ok_or_else(|| Error::parse(loc.clone(), "missing column: gyro_<unit>"))?;
        Ok((vec![(temp, "temp_C".to_string()), (gi, gname)], unit))
    })?;
    let gyro = columns.values.pop().unwrap_or_default();
    let temp_c = columns.values.pop().unwrap_or_default();
    let file = crate::error::Location::file(path);
    let m = unit.max_abs();
    check_cells(
        &gyro,
        &columns.lines,
        &file,
        &format!("gyro_{unit}"),
        (-m, m),
        unit.suffix(),
    )?;
    check_cells(
        &temp_c,
        &columns.lines,
        &file,
        "temp_C",
        TEMPERATURE_RANGE_C,
        "°C",
    )?;
    Ok(TemperatureLog {
        temp_c,
        gyro: Channel::new(unit, gyro),
    })
}

impl TemperatureLog {
    /// The log's CSV text (`time_s,temp_C,gyro_<unit>`) at a sampling rate.
    pub fn to_csv(&self, rate_hz: f64) -> String {
        let mut out = format!("time_s,temp_C,gyro_{}\n", self.gyro.unit);
        for (i, (t, v)) in self.temp_c.iter().zip(&self.gyro.values).enumerate() {
            out.push_str(&format!("{},{t},{v}\n", i as f64 / rate_hz));
        }
        out
    }
}
