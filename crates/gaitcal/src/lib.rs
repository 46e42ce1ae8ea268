//! # gaitcal
//!
//! In-use calibration of body-mounted gyroscopes, after Scapellato, Cavallo, Martelloni and
//! Sabatini, *In-use calibration of body-mounted gyroscopes for applications in gait
//! analysis*, Sensors and Actuators A 123–124 (2005) 418–422.
//!
//! A foot IMU's gyroscope sensitivity drifts; the subject cannot put the foot on a turntable.
//! The subject steps onto a step of known height (or climbs stairs, or walks a known distance);
//! gaitcal integrates the motion in the sagittal plane (strapdown) and searches the
//! sensitivity S at which the reconstructed displacement matches the known one.
//!
//! The pipeline, one module per concept (see `DESIGN.md`):
//!
//! | step | module |
//! |---|---|
//! | trial CSV in/out, units | [`trial`], [`sensor`] |
//! | raw → physical units; lab calibrations (±1 g, known angle, temperature) | [`sensor`] |
//! | zero-phase Butterworth low-pass, decimation | [`filter`] |
//! | still periods, gyroscope offset, θ₀, motion window | [`segment`] |
//! | the S-independent work, once per trial and rate | [`prepare`] |
//! | sagittal strapdown | [`strapdown`] |
//! | bounded Brent minimiser, Brent root finder | [`optimize`] |
//! | the in-use fit and its statistics | [`calibrate`] |
//! | stride-by-stride stair climbs | [`stairs`] |
//! | a simulator with known truth | [`simulate`] |
//!
//! ```
//! use gaitcal::{calibrate, sensor, simulate};
//! // Six simulated step-ups of 20.2 cm with a gyroscope that drifted to 0.62 mV/(deg/s).
//! let truth = simulate::SimSensor { gyro_sensitivity_mv_per_dps: 0.62, ..Default::default() };
//! let sims = simulate::simulate_stepups(&Default::default(), &truth, 6, 1).unwrap();
//! let trials: Vec<_> = sims.into_iter().map(|s| s.trial).collect();
//! let sensor = simulate::lab_sensor_file(&truth, 0.68, 99).unwrap();
//! let options = calibrate::FitOptions {
//!     target: calibrate::Target { height_m: Some(0.202), distance_m: Some(0.30), ..Default::default() },
//!     ..Default::default()
//! };
//! let report = calibrate::fit(&trials, &sensor, &options).unwrap();
//! let s = report.rates[0].sensitivity.unwrap();
//! assert!((s / 0.62 - 1.0).abs() < 0.01);
//! ```
#![doc = include_str!("../ACCURACY.md")]

pub mod calibrate;
pub mod error;
pub mod filter;
pub mod gait;
pub mod optimize;
pub mod output;
pub mod prepare;
pub mod recording;
pub mod segment;
pub mod sensor;
pub mod simulate;
pub mod stairs;
pub mod strapdown;
pub mod strapdown3d;
pub mod trial;

pub use error::{Error, Location, Result};
