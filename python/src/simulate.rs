//! The simulators: `simulate_stepup` and `simulate_walk`.

use gaitcal::simulate::{
    SimSensor, StepUpConfig, WalkConfig, lab_sensor_file, simulate_stepup as simulate_stepup_core,
    simulate_walk as simulate_walk_core,
};
use pyo3::prelude::*;

use crate::arrays::{array, to_dict};
use crate::errors::IntoPy;
use crate::recording::PyRecording;
use crate::trial::PyTrial;

/// A simulated step-up with known truth (seeded): the paper's analog sensor (mV channels,
/// 12-bit ADC). Returns (trial, truth); the trial carries the sensor file a lab calibration would
/// give (gyroscope sensitivity `lab_sensitivity`; its small calibration errors drawn from
/// `lab_seed`, so trials of one session share one file). `truth` has dx_m, dz_m, tilt_deg and
/// the true sensitivity, and the true path as arrays x_m, z_m, theta_rad.
#[pyfunction]
#[pyo3(signature = (seed = 1, *, sensitivity = 0.68, lab_sensitivity = 0.68, height_m = 0.202, distance_m = 0.30, rate_hz = 1000.0, ideal = false, lab_seed = 0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_stepup<'py>(
    py: Python<'py>,
    seed: u64,
    sensitivity: f64,
    lab_sensitivity: f64,
    height_m: f64,
    distance_m: f64,
    rate_hz: f64,
    ideal: bool,
    lab_seed: u64,
) -> PyResult<(PyTrial, Bound<'py, PyAny>)> {
    let sensor = if ideal {
        SimSensor::ideal(sensitivity)
    } else {
        SimSensor {
            gyro_sensitivity_mv_per_dps: sensitivity,
            ..SimSensor::default()
        }
    };
    let config = StepUpConfig {
        rate_hz,
        height_m,
        distance_m,
        ..StepUpConfig::default()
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
#[pyfunction]
#[pyo3(signature = (seed = 1, *, strides = 6, stride_m = 1.3, rise_m = 0.0, turn_deg = 0.0, sensitivity = 1.0, lost_impact_mps = (0.0, 0.0), acc_bias_mps2 = (0.0, 0.0, 0.0), gyro_noise_dps = 0.0, acc_noise_mps2 = 0.0, rate_hz = 200.0))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn simulate_walk<'py>(
    py: Python<'py>,
    seed: u64,
    #[pyo3(from_py_with = crate::arrays::count)] strides: usize,
    stride_m: f64,
    rise_m: f64,
    turn_deg: f64,
    sensitivity: f64,
    lost_impact_mps: (f64, f64),
    acc_bias_mps2: (f64, f64, f64),
    gyro_noise_dps: f64,
    acc_noise_mps2: f64,
    rate_hz: f64,
) -> PyResult<(PyRecording, Bound<'py, PyAny>)> {
    let config = WalkConfig {
        rate_hz,
        strides,
        stride_m,
        rise_m,
        turn_deg,
        sensitivity,
        lost_impact_mps: [lost_impact_mps.0, lost_impact_mps.1],
        acc_bias_mps2: [acc_bias_mps2.0, acc_bias_mps2.1, acc_bias_mps2.2],
        gyro_noise_dps,
        acc_noise_mps2,
        ..WalkConfig::default()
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
