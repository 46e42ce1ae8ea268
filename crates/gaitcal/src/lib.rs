//! # gaitcal
//!
//! In-use calibration of body-mounted gyroscopes, after Scapellato, Cavallo, Martelloni and
//! Sabatini, *In-use calibration of body-mounted gyroscopes for applications in gait
//! analysis*, Sensors and Actuators A 123–124 (2005) 418–422.
//!
//! A foot IMU's gyroscope sensitivity drifts; the subject cannot put the foot on a turntable.
//! The subject steps onto a step of known height (or climbs stairs, or walks a known distance);
//! gaitcal integrates the motion and searches the sensitivity S at which the reconstructed
//! displacement matches the known one. The method and its departures from the paper are in
//! `docs/method.md`, the file formats in `docs/formats.md`.
//!
//! ## The map
//!
//! Two wings over shared numerics. The paper's **trials** (one sagittal gyroscope, two
//! accelerometer axes; rest, one movement, rest) flow
//!
//! ```text
//! trial (CSV, Trial) → trial::prepare (filter, decimate, still periods, θ₀) → strapdown → fit
//!                                                                                       ↘ stairs
//! ```
//!
//! and the **six-axis recordings** (long walks and climbs, many strides) flow
//!
//! ```text
//! recording (CSV + ColumnMap) → strides (stances, per-stride strapdown / strapdown3d) → strides::fit
//!                                                                                    ↘ stairs
//! ```
//!
//! | module | what it holds |
//! |---|---|
//! | [`trial`] | the trial CSV, [`trial::Trial`], the S-independent preparation, `track` |
//! | [`fit`] | the in-use fit of trials: objectives, the search, the report (Table 2) |
//! | [`recording`] | six-axis recordings and their column maps (gaitmap, imucal, any CSV) |
//! | [`strides`] | stance detection, strides, the accelerometer check, targets, the recording fit |
//! | [`stairs`] | stair climbs stride by stride, from a trial or a recording |
//! | [`compare`] | a recording's strides against a reference's footfalls (motion capture), and the targets they give |
//! | [`trajectory`] | a recording's path in plan and side view, strides chained by heading, against a reference path |
//! | [`study`] | a study of recordings: one S, cross-validated, saved with the IMU's calibration |
//! | [`lab`] | the lab calibrations: ±1 g poses, a known turn, offset against temperature |
//! | [`sensor`] | the sensor file `gaitcal.sensor.v1` |
//! | [`simulate`] | simulators with known truth (step-ups, stairs, lab recordings, walks; the default feature `simulate`) |
//! | [`filter`], [`segment`], [`strapdown`], [`strapdown3d`], [`zupt`], [`optimize`], [`sensitivity`] | the shared numerics (`zupt`: the ZUPT-aided Kalman smoother; `sensitivity`: S as a parameter, its bracket, slope and information) |
//! | [`units`], [`write_atomic`], [`schema`], [`error`], [`hint`] | units and gravity; atomic writes (inputs never overwritten: [`check_output_apart`]); schema tags; the one error enum; the options a message points to, rendered by each front end |
//!
//! ```
//! use gaitcal::{fit, simulate};
//! // Six simulated step-ups of 20.2 cm with a gyroscope that drifted to 0.62 mV/(deg/s).
//! let truth = simulate::SimSensor { gyro_sensitivity_mv_per_dps: 0.62, ..Default::default() };
//! let sims = simulate::simulate_stepups(&Default::default(), &truth, 6, 1).unwrap();
//! let trials: Vec<_> = sims.into_iter().map(|s| s.trial).collect();
//! let sensor = simulate::lab_sensor_file(&truth, 0.68, 99).unwrap();
//! let options = fit::FitOptions {
//!     target: Some(fit::Target::HeightDistance(0.202, 0.30)),
//!     ..Default::default()
//! };
//! let report = fit::fit(&trials, &sensor, &options).unwrap();
//! let s = report.rates[0].sensitivity.unwrap();
//! assert!((s / 0.62 - 1.0).abs() < 0.01);
//! ```
//!
//! This page is the contract: what each module holds and how it is called. What gaitcal
//! measures on real recordings (per recording and pooled) is in the repository's
//! `docs/accuracy.md`, and its speed in `docs/performance.md`.

pub mod compare;
pub mod error;
pub mod fit;
pub mod hint;
mod io;
pub use io::{check_output_apart, map_large_inputs, write_atomic, write_atomic_with};
pub mod lab;
mod numerics;
pub mod recording;
pub mod schema;
pub mod sensor;
#[cfg(feature = "simulate")]
pub mod simulate;
pub mod stairs;
pub mod strides;
pub mod study;
pub mod trajectory;
pub mod trial;
pub mod units;

pub use error::{Error, Location, Result};
pub use hint::Hint;
pub(crate) use numerics::stats;
pub use numerics::{filter, optimize, segment, sensitivity, strapdown, strapdown3d, zupt};
