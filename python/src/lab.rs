//! The lab calibrations: on arrays (`calibrate_accel`, `calibrate_gyro`, `fit_temperature`) and
//! from files into a sensor file (`update_sensor_accel`, `update_sensor_gyro`,
//! `update_sensor_temperature`, the core's `lab::update`), and a six-axis IMU's Ferraris
//! calibration (`calibrate_ferraris`).

use std::path::PathBuf;

use gaitcal::lab;
use gaitcal::lab::update;
use gaitcal::segment::StillConfig;
use gaitcal::sensor::SensorFile;
use gaitcal::units::Unit;
use pyo3::prelude::*;

use crate::arrays::{floats, parse, to_dict};
use crate::errors::{IntoPy, ParameterError};
use crate::sensor::{PySensor, sensor_arg};

/// The ±1 g two-point calibration of one accelerometer axis (paper §3.1): samples with the axis
/// up and down, in `unit`. Returns offset, sensitivity_per_g and the recordings' mean and SD.
#[pyfunction]
#[pyo3(signature = (up, down, unit = "mV"))]
pub(crate) fn calibrate_accel<'py>(
    py: Python<'py>,
    up: &Bound<'_, PyAny>,
    down: &Bound<'_, PyAny>,
    unit: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let unit: Unit = parse(py, unit)?;
    let pose = lab::calibrate_poses(&floats(up, "up")?, &floats(down, "down")?, unit).py(py)?;
    let d = to_dict(py, &pose.calibration)?;
    for (k, v) in [
        ("up_mean", pose.up_mean),
        ("up_sd", pose.up_sd),
        ("down_mean", pose.down_mean),
        ("down_sd", pose.down_sd),
    ] {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// Gyroscope sensitivity from a known rotation (paper §3.1): a recording of still, one turn of
/// `angle_deg`, still, in `unit` at `rate_hz`. The offset is the mean of the first still
/// period; S = ∫(V − V₀) dt / angle. With `window=(start, end)` (samples) the turn is that range
/// and the offset the mean over the `still` ranges (a Ferraris session's static poses).
#[pyfunction]
#[pyo3(signature = (gyro, rate_hz, angle_deg = 90.0, *, unit = "mV", nominal_per_dps = None, window = None, still = None))]
pub(crate) fn calibrate_gyro<'py>(
    gyro: &Bound<'py, PyAny>,
    rate_hz: f64,
    angle_deg: f64,
    unit: &str,
    nominal_per_dps: Option<f64>,
    window: Option<(usize, usize)>,
    still: Option<Vec<(usize, usize)>>,
) -> PyResult<Bound<'py, PyAny>> {
    let py = gyro.py();
    let unit: Unit = parse(py, unit)?;
    let g = floats(gyro, "gyro")?;
    let g = g.as_slice();
    let cal = if let Some((a, b)) = window {
        let still: Vec<std::ops::Range<usize>> = still
            .unwrap_or_default()
            .into_iter()
            .map(|(a, b)| a..b)
            .collect();
        lab::calibrate_turn_window(g, rate_hz, a..b, &still, angle_deg).py(py)?
    } else {
        let nominal = nominal_per_dps
            .or_else(|| unit.default_gyro_nominal())
            .ok_or_else(|| {
                ParameterError::new_err(format!(
                    "{unit} has no default sensitivity: give nominal_per_dps"
                ))
            })?;
        py.detach(|| {
            lab::calibrate_turn(
                g,
                unit,
                rate_hz,
                nominal,
                angle_deg,
                &StillConfig::default(),
            )
        })
        .py(py)?
    };
    let d = to_dict(py, &cal)?;
    d.set_item(
        "angle_at_nominal_deg",
        nominal_per_dps.map_or(cal.angle_at(1.0), |n| cal.angle_at(n)),
    )?;
    Ok(d)
}

/// Least-squares fit of the offset-vs-temperature model V = β₁·T + β₀ (paper Eq. 1).
#[pyfunction]
pub(crate) fn fit_temperature<'py>(
    py: Python<'py>,
    temp_c: &Bound<'_, PyAny>,
    output: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let fit =
        lab::fit_temperature(&floats(temp_c, "temp_c")?, &floats(output, "output")?).py(py)?;
    let d = to_dict(py, &fit)?;
    d.set_item("max_drift", fit.max_drift())?;
    Ok(d)
}

/// The sensor file to update: None for a new one, else a Sensor, a path or a dict.
fn sensor_or_new(py: Python<'_>, sensor: Option<&Bound<'_, PyAny>>) -> PyResult<SensorFile> {
    Ok(sensor_arg(py, sensor)?.unwrap_or_default())
}

/// The ±1 g calibration of one accelerometer axis from its up and down recordings (files with
/// a column `acc_<axis>_<unit>`), set in `sensor` (None: a new sensor file): returns the
/// updated `Sensor` and a dict of what was found (`gaitcal calibrate accel`).
#[pyfunction]
#[pyo3(signature = (up, down, axis, sensor = None, *, rate_hz = None))]
pub(crate) fn update_sensor_accel<'py>(
    py: Python<'py>,
    up: PathBuf,
    down: PathBuf,
    axis: char,
    sensor: Option<&Bound<'py, PyAny>>,
    rate_hz: Option<f64>,
) -> PyResult<(PySensor, Bound<'py, PyAny>)> {
    let sensor = sensor_or_new(py, sensor)?;
    let r = py
        .detach(|| update::calibrate_accel_axis(&up, &down, axis, rate_hz, sensor))
        .py(py)?;
    Ok((
        PySensor {
            inner: r.sensor.clone(),
        },
        to_dict(py, &r)?,
    ))
}

/// The gyroscope sensitivity from a recording of still, a turn of `angle_deg`, still (a file
/// with a column `gyro_<unit>`), set in `sensor`: the updated `Sensor` and a dict
/// (`gaitcal calibrate gyro`).
#[pyfunction]
#[pyo3(signature = (path, angle_deg, sensor = None, *, rate_hz = None))]
pub(crate) fn update_sensor_gyro<'py>(
    py: Python<'py>,
    path: PathBuf,
    angle_deg: f64,
    sensor: Option<&Bound<'py, PyAny>>,
    rate_hz: Option<f64>,
) -> PyResult<(PySensor, Bound<'py, PyAny>)> {
    let sensor = sensor_or_new(py, sensor)?;
    let r = py
        .detach(|| update::calibrate_gyro_turn(&path, angle_deg, rate_hz, sensor))
        .py(py)?;
    Ok((
        PySensor {
            inner: r.sensor.clone(),
        },
        to_dict(py, &r)?,
    ))
}

/// The gyroscope offset against temperature from a log (`temp_C`, `gyro_<unit>`), set in
/// `sensor`: the updated `Sensor` and a dict (`gaitcal calibrate temperature`).
#[pyfunction]
#[pyo3(signature = (path, sensor = None))]
pub(crate) fn update_sensor_temperature<'py>(
    py: Python<'py>,
    path: PathBuf,
    sensor: Option<&Bound<'py, PyAny>>,
) -> PyResult<(PySensor, Bound<'py, PyAny>)> {
    let sensor = sensor_or_new(py, sensor)?;
    let r = py
        .detach(|| update::calibrate_temperature(&path, sensor))
        .py(py)?;
    Ok((
        PySensor {
            inner: r.sensor.clone(),
        },
        to_dict(py, &r)?,
    ))
}

/// The Ferraris calibration of a six-axis IMU from one session file (`gaitcal calibrate
/// ferraris`): six static poses and three turns of `angle_deg`, named in `sections` (imucal's
/// ferraris_sections.json). A dict with `calibration` (gaitcal.imu6.v1: both sensors' offsets
/// and 3×3 matrices, as `Recording.calibrated` takes it) and the checks on the session.
#[pyfunction]
#[pyo3(
    signature = (path, sections, *, format = "imucal", rate_hz = None, angle_deg = -360.0, g0 = None),
    text_signature = "(path, sections, *, format='imucal', rate_hz=None, angle_deg=-360.0, g0=None)"
)]
pub(crate) fn calibrate_ferraris<'py>(
    py: Python<'py>,
    path: PathBuf,
    sections: PathBuf,
    format: &str,
    rate_hz: Option<f64>,
    angle_deg: f64,
    g0: Option<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let format = parse(py, format)?;
    let r = py
        .detach(|| {
            update::calibrate_session_ferraris(
                &path,
                format,
                rate_hz,
                &sections,
                angle_deg,
                g0.unwrap_or(gaitcal::units::STANDARD_GRAVITY),
            )
        })
        .py(py)?;
    crate::errors::warn_all(py, &r.warnings)?;
    to_dict(py, &r)
}
