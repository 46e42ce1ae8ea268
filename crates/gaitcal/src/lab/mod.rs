//! The lab calibrations that precede the in-use one (paper §3.1). Each fills part of the sensor
//! file ([`crate::sensor::SensorFile`]):
//!
//! | calibration | module | finds |
//! |---|---|---|
//! | ±1 g two-point, per accelerometer axis | `poses` | offset, sensitivity |
//! | known-angle turn (turntable, or a turn of a session) | `turn` | gyroscope sensitivity, offset |
//! | offset against temperature (paper Eq. 1) | `temperature` | β₁, the reference temperature |
//! | six poses and three turns of a six-axis IMU (Ferraris 1995) | `ferraris` | both sensors' offsets and 3×3 matrices |
//!
//! [`update`] holds the user-level operations the CLI and Python call: each reads its
//! recordings, calibrates, and returns the updated sensor file with what it found.

mod channel;
mod ferraris;
mod poses;
mod sections;
mod temperature;
mod turn;
pub mod update;

pub use channel::read_channel;
pub use ferraris::{FerrarisReport, ImuCalibration, calibrate_ferraris};
pub use poses::{PoseCalibration, calibrate_poses};
pub use sections::{parse_sections, read_sections};
pub use temperature::{TemperatureFit, TemperatureLog, fit_temperature, read_temperature_log};
pub use turn::{TurnCalibration, calibrate_turn, calibrate_turn_window, sensitivity_from_turn};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turn_recovers_sensitivity() {
        // 90° over 1 s at S = 0.68 mV/(deg/s) with a 1310 mV offset: a triangle of rate.
        let fs = 1000.0;
        let v: Vec<f64> = (0..=1000)
            .map(|i| {
                let t = i as f64 / fs;
                let w = 180.0 * (1.0 - (2.0 * t - 1.0).abs()); // ∫ = 90°
                1310.0 + 0.68 * w
            })
            .collect();
        let cal = sensitivity_from_turn(&v, fs, 1310.0, 90.0).unwrap();
        assert!(
            (cal.sensitivity_per_dps - 0.68).abs() < 1e-9,
            "{}",
            cal.sensitivity_per_dps
        );
        assert!((cal.angle_at(0.68) - 90.0).abs() < 1e-6);
        assert!(sensitivity_from_turn(&v, fs, 1310.0, -90.0).is_err());
        assert!(sensitivity_from_turn(&v, fs, 1310.0, 0.0).is_err());
        assert!(sensitivity_from_turn(&[1.0], fs, 0.0, 90.0).is_err());
    }

    #[test]
    fn temperature_fit_recovers_a_line() {
        let t: Vec<f64> = (0..100).map(|i| 22.0 + 2.0 * i as f64 / 99.0).collect();
        let v: Vec<f64> = t
            .iter()
            .enumerate()
            .map(|(i, t)| 0.208 * t + 1305.0 + if i % 2 == 0 { 0.01 } else { -0.01 })
            .collect();
        let f = fit_temperature(&t, &v).unwrap();
        assert!((f.beta1_per_c - 0.208).abs() < 1e-3);
        assert!((f.beta0 - 1305.0).abs() < 0.05);
        assert!(f.residual_sd > 0.009 && f.residual_sd < 0.011);
        assert!(f.r_squared > 0.99);
        assert!((f.max_drift() - 0.416).abs() < 2e-3);
        assert!((f.beta1_dps_per_c(0.68) - 0.306).abs() < 2e-3);
        assert!(fit_temperature(&[23.0; 5], &[1.0; 5]).is_err());
        assert!(fit_temperature(&[23.0; 2], &[1.0; 2]).is_err());
        assert!(fit_temperature(&[23.0; 5], &[1.0; 4]).is_err());
    }
}
