//! Decimation studies of a recording: the same in-use fit on the recording as an IMU at a
//! lower rate would have given it ([`Recording::decimated`]), to see what 100 or 50 Hz cost in
//! S, in the targets' error and in time before choosing a lower rate for a study.

use std::time::Instant;

use serde::Serialize;

use super::fit::{RecordingFitOptions, calibrate_recording};
use super::{Method, WindowTarget};
use crate::error::{Error, Result};
use crate::recording::Recording;
use crate::schema;
use crate::sensitivity::FitStatus;

/// The fit at one rate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RateResult {
    /// The rate reached (Hz): the recording's divided by `decimation`.
    pub rate_hz: f64,
    /// Every `decimation`-th sample kept.
    pub decimation: usize,
    /// The fitted sensitivity (recorded/true rate).
    pub sensitivity: f64,
    /// Its 95 % interval from the targets' scatter, when there is one.
    pub sensitivity_ci95: Option<[f64; 2]>,
    /// The search status.
    pub status: FitStatus,
    /// True when converged inside the bracket.
    pub converged: bool,
    /// The RMS error over all known components at the fitted S (m).
    pub rms_error_m: f64,
    /// The mean absolute horizontal error at the fitted S (m), with horizontal targets.
    pub error_dx_mae_m: Option<f64>,
    /// The wall time of reading nothing, preparing and fitting at this rate (ms).
    pub time_ms: f64,
    /// The fit's warnings at this rate.
    pub warnings: Vec<String>,
}

/// A decimation study: `gaitcal.recording-rates.v1`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingRates {
    /// Always [`schema::RECORDING_RATES`].
    pub schema: &'static str,
    /// The recording.
    pub path: String,
    /// The stride reconstruction.
    pub method: Method,
    /// How the lower rates were made.
    pub decimation: &'static str,
    /// One entry per rate, in the order asked.
    pub rates: Vec<RateResult>,
}

impl RecordingRates {
    /// An error unless every rate converged: the command line exits with 1 then.
    pub fn ensure_converged(&self) -> Result<()> {
        let failed: Vec<String> = self
            .rates
            .iter()
            .filter(|r| !r.converged)
            .map(|r| format!("at {:.1} Hz the fit is {}", r.rate_hz, r.status))
            .collect();
        if failed.is_empty() {
            Ok(())
        } else {
            Err(Error::FitFailed(failed.join("; ")))
        }
    }
}

/// The in-use fit of `recording` over `targets` at each of `rates_hz` (Hz), each reached by
/// [`Recording::decimated`]; the recording's own rate is one of them when asked.
pub fn fit_at_rates(
    recording: &Recording,
    targets: &[WindowTarget],
    options: &RecordingFitOptions,
    rates_hz: &[f64],
) -> Result<RecordingRates> {
    if rates_hz.is_empty() {
        return Err(Error::invalid("give at least one rate"));
    }
    let rates = rates_hz
        .iter()
        .map(|&r| {
            let t0 = Instant::now();
            let rec = recording.decimated(r)?;
            let fit = calibrate_recording(&rec, targets, options)?;
            Ok(RateResult {
                rate_hz: rec.rate_hz(),
                decimation: (recording.rate_hz() / rec.rate_hz()).round() as usize,
                sensitivity: fit.sensitivity,
                sensitivity_ci95: fit.sensitivity_ci95,
                status: fit.status,
                converged: fit.converged,
                rms_error_m: fit.rms_error_m,
                error_dx_mae_m: fit.error_dx_mae_m,
                time_ms: t0.elapsed().as_secs_f64() * 1e3,
                warnings: fit.warnings,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(RecordingRates {
        schema: schema::RECORDING_RATES,
        path: recording.name().to_string(),
        method: options.method,
        decimation: "zero-phase Butterworth at 0.4 × the new rate, then every q-th sample",
        rates,
    })
}

#[cfg(all(test, feature = "simulate"))]
mod tests {
    use super::*;
    use crate::simulate::{WalkConfig, simulate_walk};
    use crate::strides::{GaitOptions, ScaledAxes, StanceConfig};

    /// The simulated walk at 200, 100 and 50 Hz: the S recovered at each rate is within 1 % of
    /// the truth, and a rate no whole factor reaches is refused.
    #[test]
    fn the_fit_holds_at_lower_rates_and_odd_rates_are_refused() {
        let walk = simulate_walk(
            &WalkConfig {
                sensitivity: 1.05,
                ..WalkConfig::default()
            },
            3,
        )
        .unwrap();
        let options = RecordingFitOptions {
            gait: GaitOptions {
                scaled_axes: ScaledAxes::All,
                stance: StanceConfig {
                    gyro_dps: 2.0,
                    ..StanceConfig::GYRO
                },
                ..GaitOptions::default()
            },
            bracket: (0.7, 1.4),
            ..RecordingFitOptions::default()
        };
        let r = fit_at_rates(
            &walk.recording,
            &walk.strides,
            &options,
            &[200.0, 100.0, 50.0],
        )
        .unwrap();
        assert_eq!(
            r.rates.iter().map(|x| x.decimation).collect::<Vec<_>>(),
            [1, 2, 4]
        );
        for x in &r.rates {
            assert!(
                x.converged && (x.sensitivity / 1.05 - 1.0).abs() < 0.01,
                "{} Hz: {}",
                x.rate_hz,
                x.sensitivity
            );
        }
        assert!(fit_at_rates(&walk.recording, &walk.strides, &options, &[130.0]).is_err());
    }
}
