//! `gaitcal.Trial` and `read_trial`: the paper's sagittal trials.

use std::path::PathBuf;

use gaitcal::sensor::SensorFile;
use gaitcal::trial::{Channel, PrepareOptions, ReadOptions, Trial, read_trial as read_trial_file};
use gaitcal::units::Unit;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array, owned_floats, to_dict};
use crate::errors::IntoPy;
use crate::keywords::Keywords;
use crate::sensor::{PySensor, sensor_arg};

/// One recording: the sagittal gyroscope, two accelerometer axes, optionally the temperature.
#[pyclass(module = "gaitcal", name = "Trial", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct PyTrial {
    pub(crate) inner: Trial,
    pub(crate) sensor: Option<SensorFile>,
}

#[pymethods]
impl PyTrial {
    /// Builds a trial from arrays (any numeric dtype; copied to float64).
    ///
    /// gyro: the sagittal gyroscope (toe-up positive) in `gyro_unit` (mV, V, counts, dps, radps);
    /// acc_x, acc_z: the accelerometer in `acc_unit` (mV, V, counts, g, mps2); rate_hz: the
    /// sampling rate (Hz); temp_c: optional temperature (°C); sensor: a sensor file for raw units.
    #[staticmethod]
    /// Keywords: `gyro_unit` and `acc_unit` (default mV), `temp_c`, `name`, `sensor`.
    #[pyo3(signature = (gyro, acc_x, acc_z, rate_hz, **kwargs))]
    fn from_arrays(
        py: Python<'_>,
        gyro: &Bound<'_, PyAny>,
        acc_x: &Bound<'_, PyAny>,
        acc_z: &Bound<'_, PyAny>,
        rate_hz: f64,
        kwargs: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        const KEYWORDS: &[&str] = &["gyro_unit", "acc_unit", "temp_c", "name", "sensor"];
        let kw = Keywords::new("from_arrays", kwargs, &[KEYWORDS])?;
        let unit =
            |key: &str| -> PyResult<Unit> { Ok(kw.named(py, key)?.unwrap_or(Unit::MilliVolt)) };
        let (gu, au) = (unit("gyro_unit")?, unit("acc_unit")?);
        let temp_c = kw.value("temp_c")?;
        let name: Option<String> = kw.get("name")?;
        let name = name.as_deref().unwrap_or("array");
        let trial = Trial::new(
            name,
            rate_hz,
            Channel::new(gu, owned_floats(gyro, "gyro")?),
            Channel::new(au, owned_floats(acc_x, "acc_x")?),
            Channel::new(au, owned_floats(acc_z, "acc_z")?),
            temp_c.map(|t| owned_floats(&t, "temp_c")).transpose()?,
        )
        .py(py)?;
        Ok(Self {
            inner: trial,
            sensor: sensor_arg(py, kw.value("sensor")?.as_ref())?,
        })
    }

    /// The trial's name (its path when read from a file).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }

    /// The sampling rate (Hz).
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.inner.rate_hz()
    }

    /// Time of each sample (s).
    #[getter]
    fn time_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let (t0, fs) = (self.inner.start_s(), self.inner.rate_hz());
        let t: Vec<f64> = (0..self.inner.len()).map(|i| t0 + i as f64 / fs).collect();
        array(py, &t)
    }

    /// The sagittal gyroscope, in `gyro_unit`.
    #[getter]
    fn gyro<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.gyro().values)
    }

    /// The forward accelerometer axis, in `acc_x_unit`.
    #[getter]
    fn acc_x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.acc_x().values)
    }

    /// The normal accelerometer axis, in `acc_z_unit`.
    #[getter]
    fn acc_z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.acc_z().values)
    }

    /// The temperature (°C), or None.
    #[getter]
    fn temp_c<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.inner.temp_c().map(|t| array(py, t))
    }

    /// The gyroscope's unit.
    #[getter]
    fn gyro_unit(&self) -> &'static str {
        self.inner.gyro().unit.suffix()
    }

    /// The forward accelerometer's unit.
    #[getter]
    fn acc_x_unit(&self) -> &'static str {
        self.inner.acc_x().unit.suffix()
    }

    /// The normal accelerometer's unit.
    #[getter]
    fn acc_z_unit(&self) -> &'static str {
        self.inner.acc_z().unit.suffix()
    }

    /// The sensor file attached to the trial, or None.
    #[getter]
    fn sensor(&self) -> Option<PySensor> {
        self.sensor.clone().map(|inner| PySensor { inner })
    }

    /// Writes the trial as CSV in the project's schema (atomically).
    fn to_csv(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| self.inner.write_csv(&path)).py(py)
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Trial('{}', {} samples at {} Hz, gyro in {})",
            self.inner.name(),
            self.inner.len(),
            self.inner.rate_hz(),
            self.inner.gyro().unit
        )
    }
}

/// Reads a trial CSV (docs/formats.md). `sensor` (a path, dict or Sensor) is attached to the trial
/// and used by `fit` when it is given none; `rate_hz` replaces a missing time_s column.
#[pyfunction]
#[pyo3(signature = (path, sensor = None, rate_hz = None))]
pub(crate) fn read_trial(
    py: Python<'_>,
    path: PathBuf,
    sensor: Option<&Bound<'_, PyAny>>,
    rate_hz: Option<f64>,
) -> PyResult<PyTrial> {
    let sensor = sensor_arg(py, sensor)?;
    let inner = py
        .detach(|| read_trial_file(&path, &ReadOptions { rate_hz }))
        .py(py)?;
    Ok(PyTrial { inner, sensor })
}

/// One trial's sagittal trajectory at `sensitivity` (the paper's Fig. 3): the dict of
/// `gaitcal track --json` (`gaitcal.track.v1`). `trial` is a path or a Trial; `sensor` (path,
/// dict or Sensor) overrides the trial's own; with `csv=PATH` the trajectory
/// (`time_s,theta_deg,vx_mps,vz_mps,x_m,z_m`) is written there too, atomically.
#[pyfunction]
#[pyo3(signature = (trial, sensitivity, sensor = None, **kwargs))]
pub(crate) fn track<'py>(
    py: Python<'py>,
    trial: &Bound<'py, PyAny>,
    sensitivity: f64,
    sensor: Option<&Bound<'py, PyAny>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    const KEYWORDS: &[&str] = &[
        "decimate_to",
        "cutoff_hz",
        "padding",
        "drift",
        "g0",
        "rate_hz",
        "csv",
    ];
    let kw = Keywords::new("track", kwargs, &[KEYWORDS])?;
    let rate_hz: Option<f64> = kw.get("rate_hz")?;
    let csv: Option<PathBuf> = kw.get("csv")?;
    let (inner, attached) = if let Ok(t) = trial.cast::<PyTrial>() {
        let t = t.get();
        (t.inner.clone(), t.sensor.clone())
    } else if let Ok(path) = trial.extract::<PathBuf>() {
        let t = py
            .detach(|| read_trial_file(&path, &ReadOptions { rate_hz }))
            .py(py)?;
        (t, None)
    } else {
        return Err(pyo3::exceptions::PyTypeError::new_err(
            "trial must be a path or a gaitcal.Trial",
        ));
    };
    if let Some(out) = &csv {
        let trial_path = trial.extract::<PathBuf>().ok();
        let sensor_path = sensor.and_then(|s| s.extract::<PathBuf>().ok());
        let inputs: Vec<&std::path::Path> = trial_path
            .iter()
            .chain(&sensor_path)
            .map(PathBuf::as_path)
            .collect();
        gaitcal::check_output_apart(out, &inputs).py(py)?;
    }
    let sensor = sensor_arg(py, sensor)?.or(attached).unwrap_or_default();
    let options = prepare_options(py, &kw)?;
    let drift = kw.named(py, "drift")?.unwrap_or_default();
    let decimate_to: Option<f64> = kw.get("decimate_to")?;
    let t = py
        .detach(|| -> gaitcal::Result<_> {
            let t =
                gaitcal::trial::track(&inner, &sensor, sensitivity, decimate_to, &options, drift)?;
            if let Some(path) = &csv {
                gaitcal::write_atomic(path, t.to_csv().as_bytes())?;
            }
            Ok(t)
        })
        .py(py)?;
    to_dict(py, &t.report)
}

/// A trial's preparation from a call's `cutoff_hz`, `padding` and `g0`, each the core's default
/// when not given.
pub(crate) fn prepare_options(py: Python<'_>, kw: &Keywords<'_>) -> PyResult<PrepareOptions> {
    let defaults = PrepareOptions::default();
    Ok(PrepareOptions {
        cutoff_hz: kw.get("cutoff_hz")?.unwrap_or(defaults.cutoff_hz),
        padding: kw.named(py, "padding")?.unwrap_or(defaults.padding),
        g0: kw.get("g0")?.unwrap_or(defaults.g0),
        ..defaults
    })
}
