//! The simulators: `simulate_stepup` and `simulate_walk`.

use gaitcal::simulate::{
    SimSensor, StepUpConfig, WalkConfig, lab_sensor_file, simulate_stepup as simulate_stepup_core,
    simulate_walk as simulate_walk_core,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array, to_dict};
use crate::errors::IntoPy;
use crate::keywords::Keywords;
use crate::recording::PyRecording;
use crate::trial::PyTrial;

/// A simulated step-up with known truth (seeded): the paper's analog sensor (mV channels,
/// 12-bit ADC). Returns (trial, truth); the trial carries the sensor file a lab calibration would
/// give (gyroscope sensitivity `lab_sensitivity`; its small calibration errors drawn from
/// `lab_seed`, so trials of one session share one file). `truth` has dx_m, dz_m, tilt_deg and
/// the true sensitivity, and the true path as arrays x_m, z_m, theta_rad.
/// Keywords (each the core's default when not given): `sensitivity` (mV per deg/s),
/// `lab_sensitivity`, `height_m`, `distance_m`, `rate_hz`, `ideal`, `lab_seed`.
#[pyfunction]
#[pyo3(signature = (seed = 1, **kwargs))]
pub(crate) fn simulate_stepup<'py>(
    py: Python<'py>,
    seed: u64,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(PyTrial, Bound<'py, PyAny>)> {
    const KEYWORDS: &[&str] = &[
        "sensitivity",
        "lab_sensitivity",
        "height_m",
        "distance_m",
        "rate_hz",
        "ideal",
        "lab_seed",
    ];
    let kw = Keywords::new("simulate_stepup", kwargs, &[KEYWORDS])?;
    let default_sensor = SimSensor::default();
    let sensitivity = kw
        .get("sensitivity")?
        .unwrap_or(default_sensor.gyro_sensitivity_mv_per_dps);
    // The lab calibrated the default sensor: a `sensitivity` apart from it is a drift since.
    let lab_sensitivity = kw
        .get("lab_sensitivity")?
        .unwrap_or(default_sensor.gyro_sensitivity_mv_per_dps);
    let lab_seed: u64 = kw.get("lab_seed")?.unwrap_or_default();
    let sensor = if kw.get("ideal")?.unwrap_or(false) {
        SimSensor::ideal(sensitivity)
    } else {
        SimSensor {
            gyro_sensitivity_mv_per_dps: sensitivity,
            ..default_sensor
        }
    };
    let defaults = StepUpConfig::default();
    let config = StepUpConfig {
        rate_hz: kw.get("rate_hz")?.unwrap_or(defaults.rate_hz),
        height_m: kw.get("height_m")?.unwrap_or(defaults.height_m),
        distance_m: kw.get("distance_m")?.unwrap_or(defaults.distance_m),
        ..defaults
    };
    let (sim, file) = py
        .detach(|| -> gaitcal::Result<_> {
            Ok((
                simulate_stepup_core(&config, &sensor, seed)?,
                lab_sensor_file(&sensor, lab_sensitivity, lab_seed)?,
            ))
        })
        .py(py)?;
    let truth = to_dict(py, &sim.truth)?;
    truth.set_item("x_m", array(py, &sim.truth.x_m))?;
    truth.set_item("z_m", array(py, &sim.truth.z_m))?;
    truth.set_item("theta_rad", array(py, &sim.truth.theta_rad))?;
    Ok((
        PyTrial {
            inner: sim.trial,
            sensor: Some(file),
        },
        truth,
    ))
}

/// A simulated six-axis walk or stair climb with known truth (seeded; `simulate_walk` of the
/// core, documented there): the gyroscope recorded at `sensitivity`, and at each landing an
/// accelerometer spike that misses `lost_impact_mps` (forward, up). Returns (recording,
/// strides): one dict per stride with start_s, end_s, dx_m, dz_m, which `fit_recording` takes
/// as targets.
/// Keywords (each the core's default when not given): `strides`, `stride_m`, `rise_m`,
/// `turn_deg`, `sensitivity`, `lost_impact_mps` (forward, up), `acc_bias_mps2` (x, y, z),
/// `gyro_noise_dps`, `acc_noise_mps2`, `rate_hz`.
#[pyfunction]
#[pyo3(signature = (seed = 1, **kwargs))]
pub(crate) fn simulate_walk<'py>(
    py: Python<'py>,
    seed: u64,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(PyRecording, Bound<'py, PyAny>)> {
    const KEYWORDS: &[&str] = &[
        "strides",
        "stride_m",
        "rise_m",
        "turn_deg",
        "sensitivity",
        "lost_impact_mps",
        "acc_bias_mps2",
        "gyro_noise_dps",
        "acc_noise_mps2",
        "rate_hz",
    ];
    let kw = Keywords::new("simulate_walk", kwargs, &[KEYWORDS])?;
    let d = WalkConfig::default();
    let config = WalkConfig {
        rate_hz: kw.get("rate_hz")?.unwrap_or(d.rate_hz),
        strides: kw.count("strides")?.unwrap_or(d.strides),
        stride_m: kw.get("stride_m")?.unwrap_or(d.stride_m),
        rise_m: kw.get("rise_m")?.unwrap_or(d.rise_m),
        turn_deg: kw.get("turn_deg")?.unwrap_or(d.turn_deg),
        sensitivity: kw.get("sensitivity")?.unwrap_or(d.sensitivity),
        lost_impact_mps: kw.get("lost_impact_mps")?.unwrap_or(d.lost_impact_mps),
        acc_bias_mps2: kw.get("acc_bias_mps2")?.unwrap_or(d.acc_bias_mps2),
        gyro_noise_dps: kw.get("gyro_noise_dps")?.unwrap_or(d.gyro_noise_dps),
        acc_noise_mps2: kw.get("acc_noise_mps2")?.unwrap_or(d.acc_noise_mps2),
        ..d
    };
    let walk = py.detach(|| simulate_walk_core(&config, seed)).py(py)?;
    Ok((
        PyRecording {
            inner: walk.recording,
            columns: None,
        },
        to_dict(py, &walk.strides)?,
    ))
}
