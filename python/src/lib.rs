//! `gaitcal._gaitcal`: the Python binding. A thin layer: it converts arguments, releases the
//! GIL around the computation (`py.detach`), and maps the core's one error enum onto the
//! `GaitcalError(ValueError)` hierarchy.

use std::path::PathBuf;

use gaitcal::calibrate::{FitOptions, FitReport, Target};
use gaitcal::filter::{self, Padding};
use gaitcal::prepare::PrepareOptions;
use gaitcal::segment::StillConfig;
use gaitcal::sensor::{self, SensorFile, Unit};
use gaitcal::simulate::{
    SimSensor, StepUpConfig, WalkConfig, lab_sensor_file, simulate_stepup as simulate_stepup_core,
    simulate_walk as simulate_walk_core,
};
use gaitcal::strapdown::{Drift, STANDARD_GRAVITY, StrapdownOptions, Trajectory};
use gaitcal::trial::{Channel, ReadOptions, Trial};
use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::create_exception;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

create_exception!(
    gaitcal,
    GaitcalError,
    PyValueError,
    "Base class of every error gaitcal raises (a ValueError)."
);
create_exception!(
    gaitcal,
    FileError,
    GaitcalError,
    "A file could not be opened, read or written."
);
create_exception!(
    gaitcal,
    ParseError,
    GaitcalError,
    "A malformed input file; `path`, `line`, `column` and `column_name` say where."
);
create_exception!(
    gaitcal,
    SensorFileError,
    GaitcalError,
    "A sensor file that is invalid or does not fit the trial."
);
create_exception!(
    gaitcal,
    SignalError,
    GaitcalError,
    "A signal that is too short, of the wrong length, or not finite."
);
create_exception!(
    gaitcal,
    ParameterError,
    GaitcalError,
    "A parameter outside its domain."
);
create_exception!(
    gaitcal,
    SegmentationError,
    GaitcalError,
    "No still period at the start or the end of a trial."
);
create_exception!(
    gaitcal,
    FitError,
    GaitcalError,
    "The in-use calibration did not converge."
);

/// The core's error as a Python exception of the matching class, with the file location as
/// attributes (`path`, `line`, `column`, `column_name`; None where unknown).
fn py_err(py: Python<'_>, e: gaitcal::Error) -> PyErr {
    use gaitcal::Error as E;
    let message = e.to_string();
    let err = match &e {
        E::Io { .. } => FileError::new_err(message),
        E::Parse { .. } => ParseError::new_err(message),
        E::Sensor { .. } => SensorFileError::new_err(message),
        E::TooShort { .. } | E::LengthMismatch { .. } | E::NonFinite { .. } => {
            SignalError::new_err(message)
        }
        E::Segmentation { .. } => SegmentationError::new_err(message),
        E::FitFailed(_) => FitError::new_err(message),
        _ => ParameterError::new_err(message),
    };
    let value = err.value(py);
    let location = e.location().cloned().unwrap_or_default();
    let path = match &e {
        E::Io { path, .. } => Some(path.display().to_string()),
        _ => location.path.as_ref().map(|p| p.display().to_string()),
    };
    let _ = value.setattr("path", path);
    let _ = value.setattr("line", location.line);
    let _ = value.setattr("column", location.column);
    let _ = value.setattr("column_name", location.column_name);
    err
}

trait IntoPy<T> {
    fn py(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPy<T> for gaitcal::Result<T> {
    fn py(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| py_err(py, e))
    }
}

/// Copies an array-like (any numeric dtype, list or strided view) into a Vec<f64>, so that the
/// computation can run without the GIL on memory Python cannot change meanwhile. Anything that
/// is not a 1-D array of numbers is a TypeError naming the argument.
fn floats(x: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    match x.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
        Ok(a) => Ok(a.as_array().iter().copied().collect()),
        Err(e) => Err(PyTypeError::new_err(format!(
            "{name} must be a 1-D array of numbers ({})",
            e.value(x.py())
        ))),
    }
}

/// A float64 numpy array.
type Array<'py> = Bound<'py, PyArray1<f64>>;

fn array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

fn parse<T: std::str::FromStr<Err = gaitcal::Error>>(py: Python<'_>, s: &str) -> PyResult<T> {
    s.parse::<T>().map_err(|e| py_err(py, e))
}

/// A sensor file: `gaitcal.sensor.v1`.
#[pyclass(module = "gaitcal", name = "Sensor", frozen, from_py_object)]
#[derive(Clone)]
struct PySensor {
    inner: SensorFile,
}

#[pymethods]
impl PySensor {
    /// Reads and validates a sensor file.
    #[staticmethod]
    fn read(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        Ok(Self {
            inner: py.detach(|| SensorFile::read(&path)).py(py)?,
        })
    }

    /// Parses and validates sensor-file JSON text.
    #[staticmethod]
    fn from_json(py: Python<'_>, text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: SensorFile::from_json(text, std::path::Path::new("<json>")).py(py)?,
        })
    }

    /// The file as JSON text.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The file as a dict.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.inner.to_json(),))
    }

    fn __repr__(&self) -> String {
        let g = self
            .inner
            .gyro
            .map(|g| format!("gyro in {}", g.unit))
            .unwrap_or_else(|| "no gyro".into());
        let a = self.inner.accel.map(|a| {
            [
                ("x", a.x.is_some()),
                ("y", a.y.is_some()),
                ("z", a.z.is_some()),
            ]
            .iter()
            .filter(|(_, p)| *p)
            .map(|(n, _)| *n)
            .collect::<Vec<_>>()
            .join("")
        });
        format!(
            "Sensor({g}, accel axes: {})",
            a.unwrap_or_else(|| "none".into())
        )
    }

    fn __eq__(&self, other: &Self) -> bool {
        self.inner == other.inner
    }
}

/// Accepts None, a Sensor, a path, or a dict (the JSON object).
fn sensor_arg(py: Python<'_>, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<SensorFile>> {
    let Some(obj) = obj else { return Ok(None) };
    if obj.is_none() {
        return Ok(None);
    }
    if let Ok(s) = obj.extract::<PySensor>() {
        return Ok(Some(s.inner));
    }
    if obj.is_instance_of::<PyDict>() {
        let text: String = py
            .import("json")?
            .call_method1("dumps", (obj,))?
            .extract()?;
        return Ok(Some(
            SensorFile::from_json(&text, std::path::Path::new("<dict>")).py(py)?,
        ));
    }
    if let Ok(path) = obj.extract::<PathBuf>() {
        return Ok(Some(py.detach(|| SensorFile::read(&path)).py(py)?));
    }
    Err(PyTypeError::new_err(
        "sensor must be None, a gaitcal.Sensor, a path or a dict",
    ))
}

/// One recording: the sagittal gyroscope, two accelerometer axes, optionally the temperature.
#[pyclass(module = "gaitcal", name = "Trial", frozen, from_py_object)]
#[derive(Clone)]
struct PyTrial {
    inner: Trial,
    sensor: Option<SensorFile>,
}

#[pymethods]
impl PyTrial {
    /// Builds a trial from arrays (any numeric dtype; copied to float64).
    ///
    /// gyro: the sagittal gyroscope (toe-up positive) in `gyro_unit` (mV, V, counts, dps, radps);
    /// acc_x, acc_z: the accelerometer in `acc_unit` (mV, V, counts, g, mps2); rate_hz: the
    /// sampling rate (Hz); temp_c: optional temperature (°C); sensor: a sensor file for raw units.
    #[staticmethod]
    #[pyo3(signature = (gyro, acc_x, acc_z, rate_hz, *, gyro_unit = "mV", acc_unit = "mV", temp_c = None, name = "array", sensor = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        py: Python<'_>,
        gyro: &Bound<'_, PyAny>,
        acc_x: &Bound<'_, PyAny>,
        acc_z: &Bound<'_, PyAny>,
        rate_hz: f64,
        gyro_unit: &str,
        acc_unit: &str,
        temp_c: Option<&Bound<'_, PyAny>>,
        name: &str,
        sensor: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let (gu, au): (Unit, Unit) = (parse(py, gyro_unit)?, parse(py, acc_unit)?);
        let trial = Trial::new(
            name,
            rate_hz,
            Channel::new(gu, floats(gyro, "gyro")?),
            Channel::new(au, floats(acc_x, "acc_x")?),
            Channel::new(au, floats(acc_z, "acc_z")?),
            temp_c.map(|t| floats(t, "temp_c")).transpose()?,
        )
        .py(py)?;
        Ok(Self {
            inner: trial,
            sensor: sensor_arg(py, sensor)?,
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

/// Reads a trial CSV (DESIGN.md §8). `sensor` (a path, dict or Sensor) is attached to the trial
/// and used by `fit` when it is given none; `rate_hz` replaces a missing time_s column.
#[pyfunction]
#[pyo3(signature = (path, sensor = None, rate_hz = None))]
fn read_trial(
    py: Python<'_>,
    path: PathBuf,
    sensor: Option<&Bound<'_, PyAny>>,
    rate_hz: Option<f64>,
) -> PyResult<PyTrial> {
    let sensor = sensor_arg(py, sensor)?;
    let inner = py
        .detach(|| gaitcal::trial::read_trial(&path, &ReadOptions { rate_hz }))
        .py(py)?;
    Ok(PyTrial { inner, sensor })
}

/// A sagittal trajectory: numpy arrays `time`, `theta` (rad), `vx`, `vz` (m/s), `x`, `z` (m).
#[pyclass(module = "gaitcal", name = "Trajectory", frozen)]
struct PyTrajectory {
    inner: Trajectory,
}

#[pymethods]
impl PyTrajectory {
    /// Time from the start (s).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.time_s)
    }
    /// Pitch θ (rad), toe-up positive.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.theta_rad)
    }
    /// Horizontal velocity (m/s), after drift handling.
    #[getter]
    fn vx<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.vx_mps)
    }
    /// Vertical velocity (m/s), after drift handling.
    #[getter]
    fn vz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.vz_mps)
    }
    /// Horizontal position (m).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.x_m)
    }
    /// Vertical position (m).
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.z_m)
    }
    /// The end point (dx, dz) in m.
    #[getter]
    fn displacement(&self) -> (f64, f64) {
        (self.inner.displacement.dx_m, self.inner.displacement.dz_m)
    }
    /// The terminal velocity before drift correction (vx, vz) in m/s.
    #[getter]
    fn terminal_velocity(&self) -> (f64, f64) {
        (
            self.inner.displacement.vx_end_mps,
            self.inner.displacement.vz_end_mps,
        )
    }
    fn __len__(&self) -> usize {
        self.inner.time_s.len()
    }
    fn __repr__(&self) -> String {
        let d = self.inner.displacement;
        format!(
            "Trajectory({} samples, dx = {:.4} m, dz = {:.4} m)",
            self.inner.time_s.len(),
            d.dx_m,
            d.dz_m
        )
    }
}

/// Sagittal strapdown (DESIGN.md §4): θ = θ₀ + ∫ω, a = R(θ)f − g, v = ∫a (drift "linear": v = 0
/// at both ends; or "none"), p = ∫v, every integral the cumulative trapezoid.
///
/// omega_radps: pitch rate (rad/s); fx_mps2, fz_mps2: specific force (m/s²); fs: rate (Hz);
/// theta0: initial pitch (rad); g0: gravity (m/s²).
#[pyfunction]
#[pyo3(signature = (omega_radps, fx_mps2, fz_mps2, fs, theta0 = 0.0, drift = "linear", g0 = STANDARD_GRAVITY))]
#[allow(clippy::too_many_arguments)]
fn strapdown(
    py: Python<'_>,
    omega_radps: &Bound<'_, PyAny>,
    fx_mps2: &Bound<'_, PyAny>,
    fz_mps2: &Bound<'_, PyAny>,
    fs: f64,
    theta0: f64,
    drift: &str,
    g0: f64,
) -> PyResult<PyTrajectory> {
    let drift: Drift = parse(py, drift)?;
    let (w, fx, fz) = (
        floats(omega_radps, "omega_radps")?,
        floats(fx_mps2, "fx_mps2")?,
        floats(fz_mps2, "fz_mps2")?,
    );
    let inner = py
        .detach(|| {
            gaitcal::strapdown::strapdown(&w, &fx, &fz, fs, theta0, StrapdownOptions { g0, drift })
        })
        .py(py)?;
    Ok(PyTrajectory { inner })
}

/// A strapdown integrator prepared for repeated evaluation over the gyroscope sensitivity S,
/// as the in-use search uses it: `rate` is the offset-corrected pitch rate scaled so that
/// ω [rad/s] = rate / S (rad/s itself at S = 1); fx_mps2, fz_mps2: specific force (m/s²);
/// fs: rate (Hz); theta0: initial pitch (rad).
#[pyclass(module = "gaitcal", name = "Strapdown", frozen)]
struct PyStrapdown {
    inner: gaitcal::strapdown::Strapdown,
}

#[pymethods]
impl PyStrapdown {
    #[new]
    #[pyo3(signature = (rate, fx_mps2, fz_mps2, fs, theta0 = 0.0, drift = "linear", g0 = STANDARD_GRAVITY))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        rate: &Bound<'_, PyAny>,
        fx_mps2: &Bound<'_, PyAny>,
        fz_mps2: &Bound<'_, PyAny>,
        fs: f64,
        theta0: f64,
        drift: &str,
        g0: f64,
    ) -> PyResult<Self> {
        let drift: Drift = parse(py, drift)?;
        let (w, fx, fz) = (
            floats(rate, "rate")?,
            floats(fx_mps2, "fx_mps2")?,
            floats(fz_mps2, "fz_mps2")?,
        );
        let inner = py
            .detach(|| {
                gaitcal::strapdown::Strapdown::new(
                    &w,
                    &fx,
                    &fz,
                    fs,
                    theta0,
                    StrapdownOptions { g0, drift },
                )
            })
            .py(py)?;
        Ok(Self { inner })
    }

    /// The end point (dx, dz) in m at sensitivity S: the fused, allocation-free pass.
    #[pyo3(signature = (sensitivity = 1.0))]
    fn displacement(&self, sensitivity: f64) -> PyResult<(f64, f64)> {
        check_sensitivity(sensitivity)?;
        let d = self.inner.displacement(sensitivity);
        Ok((d.dx_m, d.dz_m))
    }

    /// The whole trajectory at sensitivity S.
    #[pyo3(signature = (sensitivity = 1.0))]
    fn trajectory(&self, py: Python<'_>, sensitivity: f64) -> PyResult<PyTrajectory> {
        check_sensitivity(sensitivity)?;
        Ok(PyTrajectory {
            inner: py.detach(|| self.inner.trajectory(sensitivity)),
        })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

fn check_sensitivity(s: f64) -> PyResult<()> {
    if s.is_finite() && s > 0.0 {
        Ok(())
    } else {
        Err(ParameterError::new_err(format!(
            "sensitivity must be a finite number > 0, got {s}"
        )))
    }
}

/// Butterworth low-pass coefficients (b, a), as scipy.signal.butter(order, cutoff_hz, fs=fs).
/// Only order 2 (the paper's) is supported.
#[pyfunction]
#[pyo3(signature = (cutoff_hz, fs, order = 2))]
fn butter_lowpass<'py>(
    py: Python<'py>,
    cutoff_hz: f64,
    fs: f64,
    order: usize,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let c = filter::butter_lowpass_order(order, cutoff_hz, fs).py(py)?;
    Ok((
        array(py, &[c.b0, c.b1, c.b2]),
        array(py, &[1.0, c.a1, c.a2]),
    ))
}

/// Zero-phase Butterworth low-pass: equals
/// scipy.signal.filtfilt(*scipy.signal.butter(order, cutoff_hz, fs=fs), x) for padding="scipy";
/// padding="matlab" pads 6 samples as Matlab's filtfilt.
#[pyfunction]
#[pyo3(signature = (x, fs, cutoff_hz = 15.0, order = 2, padding = "scipy"))]
fn filtfilt<'py>(
    py: Python<'py>,
    x: &Bound<'_, PyAny>,
    fs: f64,
    cutoff_hz: f64,
    order: usize,
    padding: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let padding: Padding = parse(py, padding)?;
    let c = filter::butter_lowpass_order(order, cutoff_hz, fs).py(py)?;
    let x = floats(x, "x")?;
    let y = py.detach(|| filter::filtfilt(&x, &c, padding)).py(py)?;
    Ok(PyArray1::from_vec(py, y))
}

/// Keeps every q-th sample, from index 0 (low-pass first: the pipeline's 15 Hz filter does).
#[pyfunction]
fn decimate<'py>(
    py: Python<'py>,
    x: &Bound<'_, PyAny>,
    q: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let y = filter::decimate(&floats(x, "x")?, q).py(py)?;
    Ok(PyArray1::from_vec(py, y))
}

/// The in-use calibration report, gaitcal.fit.v1.
#[pyclass(module = "gaitcal", name = "FitReport", frozen)]
struct PyFitReport {
    inner: FitReport,
}

#[pymethods]
impl PyFitReport {
    /// The report as a dict: equal to `gaitcal fit --json` for the same input.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.inner.to_json(),))
    }

    /// The report as JSON text.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The mean sensitivity at the first rate, or None when no trial converged.
    #[getter]
    fn sensitivity(&self) -> Option<f64> {
        self.inner.rates.first().and_then(|r| r.sensitivity)
    }

    /// The unit of the sensitivities.
    #[getter]
    fn sensitivity_unit(&self) -> &'static str {
        self.inner.sensitivity_unit
    }

    /// The rates fitted (Hz).
    #[getter]
    fn rates_hz(&self) -> Vec<f64> {
        self.inner.rates.iter().map(|r| r.rate_hz).collect()
    }

    /// True when every rate produced a sensitivity.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.ensure_converged().is_ok()
    }

    /// Raises FitError unless every rate produced a sensitivity.
    fn raise_for_status(&self, py: Python<'_>) -> PyResult<()> {
        self.inner.ensure_converged().py(py)
    }

    fn __repr__(&self) -> String {
        let rates: Vec<String> = self
            .inner
            .rates
            .iter()
            .map(|r| match (r.sensitivity, r.sensitivity_sd) {
                (Some(s), Some(sd)) => format!("{} Hz: {s:.4} ± {sd:.4}", r.rate_hz),
                (Some(s), None) => format!("{} Hz: {s:.4}", r.rate_hz),
                _ => format!("{} Hz: not converged", r.rate_hz),
            })
            .collect();
        format!(
            "FitReport({} {})",
            rates.join(", "),
            self.inner.sensitivity_unit
        )
    }
}

/// A trial given to `fit`: already loaded, or a path read when the fit reaches it.
enum Item {
    Loaded(Py<PyTrial>),
    Path(PathBuf),
}

struct Items {
    items: Vec<Item>,
    read: ReadOptions,
}

impl gaitcal::calibrate::TrialSource for Items {
    fn len(&self) -> usize {
        self.items.len()
    }
    fn load(&self, index: usize) -> gaitcal::Result<std::borrow::Cow<'_, Trial>> {
        match self.items.get(index) {
            Some(Item::Loaded(t)) => Ok(std::borrow::Cow::Borrowed(&t.get().inner)),
            Some(Item::Path(p)) => Ok(std::borrow::Cow::Owned(gaitcal::trial::read_trial(
                p, &self.read,
            )?)),
            None => Err(gaitcal::Error::invalid(format!("no trial {index}"))),
        }
    }
}

/// In-use calibration (paper §3.2) of `trials` (paths or Trials): the gyroscope sensitivity at
/// which the reconstructed displacement matches `height` and/or `distance` (m), or, with
/// `zero_velocity`, at which the foot's terminal velocity vanishes. `rates` (Hz) are reached by
/// decimation; `bracket` is (lo, hi) in the sensor's unit; `stop_at_error` (m) is the paper's
/// early stop. `sensor` (path, dict or Sensor) overrides the trials' own. `jobs` worker threads
/// (None: all cores); the default 1 leaves parallelism to the caller's threads, since the fit
/// releases the GIL.
#[pyfunction]
#[pyo3(signature = (trials, height = None, distance = None, zero_velocity = false, rates = None, bracket = None, sensor = None, *, stop_at_error = None, cutoff_hz = 15.0, padding = "scipy", drift = "linear", rate_hz = None, jobs = 1))]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    trials: &Bound<'_, PyAny>,
    height: Option<f64>,
    distance: Option<f64>,
    zero_velocity: bool,
    rates: Option<Vec<f64>>,
    bracket: Option<(f64, f64)>,
    sensor: Option<&Bound<'_, PyAny>>,
    stop_at_error: Option<f64>,
    cutoff_hz: f64,
    padding: &str,
    drift: &str,
    rate_hz: Option<f64>,
    jobs: Option<usize>,
) -> PyResult<PyFitReport> {
    let mut items = Vec::new();
    let mut attached: Option<SensorFile> = None;
    let list: Vec<Bound<'_, PyAny>> =
        if trials.is_instance_of::<PyList>() || trials.hasattr("__iter__")? {
            trials.try_iter()?.collect::<PyResult<_>>()?
        } else {
            return Err(PyTypeError::new_err(
                "trials must be a list of paths or gaitcal.Trial",
            ));
        };
    for obj in &list {
        if let Ok(t) = obj.cast::<PyTrial>() {
            // A reference, not a copy: the trial is frozen, so the fit can read it without the GIL.
            let t = t.clone().unbind();
            if let Some(s) = &t.get().sensor {
                if attached.as_ref().is_some_and(|a| a != s) {
                    return Err(SensorFileError::new_err(
                        "the trials carry different sensor files: pass one with sensor=",
                    ));
                }
                attached = Some(s.clone());
            }
            items.push(Item::Loaded(t));
        } else if let Ok(p) = obj.extract::<PathBuf>() {
            items.push(Item::Path(p));
        } else {
            return Err(PyTypeError::new_err(format!(
                "trials must be paths or gaitcal.Trial, not {}",
                obj.get_type().name()?
            )));
        }
    }
    let sensor = sensor_arg(py, sensor)?.or(attached).unwrap_or_default();
    let options = FitOptions {
        target: Target {
            height_m: height,
            distance_m: distance,
            zero_velocity,
        },
        rates_hz: rates.unwrap_or_default(),
        bracket,
        stop_at_error_m: stop_at_error,
        drift: parse(py, drift)?,
        prepare: PrepareOptions {
            cutoff_hz,
            padding: parse(py, padding)?,
            ..PrepareOptions::default()
        },
        jobs,
        ..FitOptions::default()
    };
    let source = Items {
        items,
        read: ReadOptions { rate_hz },
    };
    let report = py
        .detach(|| gaitcal::calibrate::fit(&source, &sensor, &options))
        .py(py)?;
    Ok(PyFitReport { inner: report })
}

/// A six-axis recording in SI units (gyroscope rad/s, accelerometer m/s²), sensor frame x
/// forward, y left, z up.
#[pyclass(module = "gaitcal", name = "Recording", frozen)]
struct PyRecording {
    inner: gaitcal::recording::Recording,
}

#[pymethods]
impl PyRecording {
    /// A recording from arrays: gyro_radps and acc_mps2 of shape (3, n) (or three sequences).
    #[staticmethod]
    #[pyo3(signature = (gyro_radps, acc_mps2, rate_hz, name = "array"))]
    fn from_arrays(
        py: Python<'_>,
        gyro_radps: &Bound<'_, PyAny>,
        acc_mps2: &Bound<'_, PyAny>,
        rate_hz: f64,
        name: &str,
    ) -> PyResult<Self> {
        let three = |obj: &Bound<'_, PyAny>, what: &str| -> PyResult<[Vec<f64>; 3]> {
            let rows: Vec<Bound<'_, PyAny>> = obj.try_iter()?.collect::<PyResult<_>>()?;
            if rows.len() != 3 {
                return Err(PyTypeError::new_err(format!(
                    "{what} must have 3 rows (x, y, z), got {}",
                    rows.len()
                )));
            }
            Ok([
                floats(&rows[0], what)?,
                floats(&rows[1], what)?,
                floats(&rows[2], what)?,
            ])
        };
        let inner = gaitcal::recording::Recording::new(
            name,
            rate_hz,
            three(gyro_radps, "gyro_radps")?,
            three(acc_mps2, "acc_mps2")?,
        )
        .py(py)?;
        Ok(Self { inner })
    }

    /// The recording's name (its path when read from a file).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }
    /// The sampling rate (Hz).
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.inner.rate_hz()
    }
    /// The gyroscope (rad/s), shape (3, n).
    #[getter]
    fn gyro<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows: Vec<Array<'py>> = self.inner.gyro().iter().map(|v| array(py, v)).collect();
        py.import("numpy")?.call_method1("vstack", (rows,))
    }
    /// The accelerometer (m/s²), shape (3, n).
    #[getter]
    fn acc<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows: Vec<Array<'py>> = self.inner.acc().iter().map(|v| array(py, v)).collect();
        py.import("numpy")?.call_method1("vstack", (rows,))
    }
    /// The sagittal trial of the paper's method (−gyro_y, acc_x, acc_z).
    fn sagittal(&self, py: Python<'_>) -> PyResult<PyTrial> {
        Ok(PyTrial {
            inner: self.inner.sagittal().py(py)?,
            sensor: None,
        })
    }
    /// The same recording with the gyroscope multiplied by `factor` (one number, or one per axis).
    fn with_gyro_scaled(&self, factor: &Bound<'_, PyAny>) -> PyResult<Self> {
        let f = match factor.extract::<f64>() {
            Ok(k) => [k; 3],
            Err(_) => factor.extract::<[f64; 3]>()?,
        };
        Ok(Self {
            inner: self.inner.with_gyro_scaled(f),
        })
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "Recording('{}', {} samples at {} Hz)",
            self.inner.name(),
            self.inner.len(),
            self.inner.rate_hz()
        )
    }
}

/// Reads a six-axis recording: `format` is "six-axis" (the project's schema), "gaitmap-left",
/// "gaitmap-right" or "imucal"; `map` entries (QUANTITY=COLUMN[:UNIT[:SCALE]], e.g.
/// "gyro_y=gyr_y:dps:-1") replace or add columns; `rate_hz` replaces the time column.
#[pyfunction]
#[pyo3(signature = (path, format = "six-axis", map = None, rate_hz = None, header_rows = None))]
fn read_recording(
    py: Python<'_>,
    path: PathBuf,
    format: &str,
    map: Option<Vec<String>>,
    rate_hz: Option<f64>,
    header_rows: Option<usize>,
) -> PyResult<PyRecording> {
    let mut m = gaitcal::recording::ColumnMap::of(parse(py, format)?);
    if let Some(h) = header_rows {
        m.header_rows = h;
    }
    for spec in map.unwrap_or_default() {
        m.set(&spec).py(py)?;
    }
    let inner = py
        .detach(|| gaitcal::recording::read_recording(&path, &m, rate_hz))
        .py(py)?;
    Ok(PyRecording { inner })
}

fn gait_options(
    py: Python<'_>,
    cutoff_hz: Option<f64>,
    stance_dps: f64,
    axes: &str,
    tilt_correction: bool,
    impact_step: bool,
) -> PyResult<gaitcal::gait::GaitOptions> {
    let scaled_axes = match axes {
        "pitch" => gaitcal::gait::ScaledAxes::Pitch,
        "all" => gaitcal::gait::ScaledAxes::All,
        other => {
            return Err(ParameterError::new_err(format!(
                "axes must be 'pitch' or 'all', not '{other}'"
            )));
        }
    };
    let _ = py;
    Ok(gaitcal::gait::GaitOptions {
        cutoff_hz,
        stance: gaitcal::gait::StanceConfig {
            gyro_dps: stance_dps,
            ..Default::default()
        },
        scaled_axes,
        tilt_correction,
        impact_step,
        ..Default::default()
    })
}

/// Reconstructs a recording stride by stride at `sensitivity` (recorded/true rate), in 3-D and
/// in the sagittal plane: a dict with the strides and both totals, the accelerometer check in
/// stance and, with `correct_accel`, the in-use accelerometer correction applied first.
/// `impact_step=False` removes each 3-D stride's velocity error as the paper's ramp alone,
/// without the step at the landing (README: "The velocity error of a stride").
#[pyfunction]
#[pyo3(signature = (recording, sensitivity = 1.0, *, rise_m = None, risers = None, correct_accel = false, cutoff_hz = None, stance_dps = 30.0, axes = "pitch", tilt_correction = true, impact_step = true))]
#[allow(clippy::too_many_arguments)]
fn reconstruct_strides<'py>(
    py: Python<'py>,
    recording: &PyRecording,
    sensitivity: f64,
    rise_m: Option<f64>,
    risers: Option<usize>,
    correct_accel: bool,
    cutoff_hz: Option<f64>,
    stance_dps: f64,
    axes: &str,
    tilt_correction: bool,
    impact_step: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let options = gait_options(
        py,
        cutoff_hz,
        stance_dps,
        axes,
        tilt_correction,
        impact_step,
    )?;
    let geometry = match (rise_m, risers) {
        (Some(rise_m), Some(risers)) => {
            Some(gaitcal::stairs::StairGeometry::Risers { rise_m, risers })
        }
        (None, None) => None,
        _ => return Err(ParameterError::new_err("give rise_m and risers together")),
    };
    let rec = &recording.inner;
    let report = py
        .detach(|| -> gaitcal::Result<_> {
            let mut gait = gaitcal::gait::Gait::new(rec, &options)?;
            let mut correction = None;
            if correct_accel {
                let c = gait.accel_correction();
                let before = gait.gravity_check();
                gait = gaitcal::gait::Gait::new(
                    &rec.with_acc_corrected(c.offset_mps2, c.gain),
                    &options,
                )?;
                correction = Some((c, before));
            }
            gaitcal::stairs::recording_stairs(&gait, sensitivity, geometry.as_ref(), correction)
        })
        .py(py)?;
    to_dict(py, &report)
}

/// The in-use fit of one recording: the sensitivity (recorded/true rate) minimising the squared
/// error of every known displacement. `targets` is a targets-file path or a list of dicts with
/// start_s, end_s and dx_m (the straight-line horizontal distance between the window's ends)
/// and/or dz_m; `total_height` / `total_distance` (the distance walked, summed over strides)
/// add one target over the whole recording. `method` is "3d" or "2d"; `axes` the gyroscope
/// axes S scales. The dict has `sensitivity_se` and `sensitivity_ci95` (from the targets'
/// scatter) besides the slope and the errors; `impact_step` as for `reconstruct_strides`.
#[pyfunction]
#[pyo3(signature = (recording, targets = None, *, total_height = None, total_distance = None, method = "3d", axes = "pitch", bracket = (0.8, 1.2), cutoff_hz = None, stance_dps = 30.0, tilt_correction = true, impact_step = true))]
#[allow(clippy::too_many_arguments)]
fn fit_recording<'py>(
    py: Python<'py>,
    recording: &PyRecording,
    targets: Option<&Bound<'py, PyAny>>,
    total_height: Option<f64>,
    total_distance: Option<f64>,
    method: &str,
    axes: &str,
    bracket: (f64, f64),
    cutoff_hz: Option<f64>,
    stance_dps: f64,
    tilt_correction: bool,
    impact_step: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let options = gait_options(
        py,
        cutoff_hz,
        stance_dps,
        axes,
        tilt_correction,
        impact_step,
    )?;
    let method = match method {
        "3d" => gaitcal::gait::Method::Spatial,
        "2d" => gaitcal::gait::Method::Sagittal,
        other => {
            return Err(ParameterError::new_err(format!(
                "method must be '3d' or '2d', not '{other}'"
            )));
        }
    };
    let mut list = Vec::new();
    if let Some(t) = targets {
        if let Ok(p) = t.extract::<PathBuf>() {
            list = gaitcal::gait::read_targets(&p).py(py)?;
        } else {
            for row in t.try_iter()? {
                let row = row?;
                let get = |k: &str| -> PyResult<Option<f64>> {
                    match row.get_item(k) {
                        Ok(v) if !v.is_none() => Ok(Some(v.extract::<f64>()?)),
                        _ => Ok(None),
                    }
                };
                let (Some(start_s), Some(end_s)) = (get("start_s")?, get("end_s")?) else {
                    return Err(PyTypeError::new_err("each target needs start_s and end_s"));
                };
                list.push(gaitcal::gait::WindowTarget {
                    start_s,
                    end_s,
                    dx_m: get("dx_m")?,
                    dz_m: get("dz_m")?,
                    horizontal: gaitcal::gait::Horizontal::Net,
                });
            }
        }
    }
    let rec = &recording.inner;
    let fit = py
        .detach(|| -> gaitcal::Result<_> {
            let gait = gaitcal::gait::Gait::new(rec, &options)?;
            if total_height.is_some() || total_distance.is_some() {
                list.push(gaitcal::gait::whole_recording_target(
                    &gait,
                    total_distance,
                    total_height,
                ));
            }
            gaitcal::gait::fit_recording(&gait, &list, method, bracket)
        })
        .py(py)?;
    to_dict(py, &fit)
}

fn to_dict<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A simulated step-up with known truth (seeded): the paper's analog sensor (mV channels,
/// 12-bit ADC). Returns (trial, truth); the trial carries the sensor file a lab calibration would
/// give (gyroscope sensitivity `lab_sensitivity`; its small calibration errors drawn from
/// `lab_seed`, so trials of one session share one file). `truth` has dx_m, dz_m, tilt_deg and
/// the true sensitivity, and the true path as arrays x_m, z_m, theta_rad.
#[pyfunction]
#[pyo3(signature = (seed = 1, *, sensitivity = 0.68, lab_sensitivity = 0.68, height_m = 0.202, distance_m = 0.30, rate_hz = 1000.0, ideal = false, lab_seed = 0))]
#[allow(clippy::too_many_arguments)]
fn simulate_stepup<'py>(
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
fn simulate_walk<'py>(
    py: Python<'py>,
    seed: u64,
    strides: usize,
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
        },
        to_dict(py, &walk.strides)?,
    ))
}

/// The ±1 g two-point calibration of one accelerometer axis (paper §3.1): samples with the axis
/// up and down, in `unit`. Returns offset, sensitivity_per_g and the recordings' mean and SD.
#[pyfunction]
#[pyo3(signature = (up, down, unit = "mV"))]
fn calibrate_accel<'py>(
    py: Python<'py>,
    up: &Bound<'_, PyAny>,
    down: &Bound<'_, PyAny>,
    unit: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let unit: Unit = parse(py, unit)?;
    let pose = sensor::calibrate_poses(&floats(up, "up")?, &floats(down, "down")?, unit).py(py)?;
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
#[allow(clippy::too_many_arguments)]
fn calibrate_gyro<'py>(
    py: Python<'py>,
    gyro: &Bound<'py, PyAny>,
    rate_hz: f64,
    angle_deg: f64,
    unit: &str,
    nominal_per_dps: Option<f64>,
    window: Option<(usize, usize)>,
    still: Option<Vec<(usize, usize)>>,
) -> PyResult<Bound<'py, PyAny>> {
    let unit: Unit = parse(py, unit)?;
    let g = floats(gyro, "gyro")?;
    let cal = if let Some((a, b)) = window {
        let still: Vec<std::ops::Range<usize>> = still
            .unwrap_or_default()
            .into_iter()
            .map(|(a, b)| a..b)
            .collect();
        sensor::calibrate_turn_window(&g, rate_hz, a..b, &still, angle_deg).py(py)?
    } else {
        let nominal = nominal_per_dps
            .or_else(|| unit.default_gyro_nominal())
            .ok_or_else(|| {
                ParameterError::new_err(format!(
                    "{unit} has no default sensitivity: give nominal_per_dps"
                ))
            })?;
        py.detach(|| {
            sensor::calibrate_turn(
                &g,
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
fn fit_temperature<'py>(
    py: Python<'py>,
    temp_c: &Bound<'_, PyAny>,
    output: &Bound<'_, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let fit =
        sensor::fit_temperature(&floats(temp_c, "temp_c")?, &floats(output, "output")?).py(py)?;
    let d = to_dict(py, &fit)?;
    d.set_item("max_drift", fit.max_drift())?;
    Ok(d)
}

#[pymodule]
fn _gaitcal(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GaitcalError", py.get_type::<GaitcalError>())?;
    m.add("FileError", py.get_type::<FileError>())?;
    m.add("ParseError", py.get_type::<ParseError>())?;
    m.add("SensorFileError", py.get_type::<SensorFileError>())?;
    m.add("SignalError", py.get_type::<SignalError>())?;
    m.add("ParameterError", py.get_type::<ParameterError>())?;
    m.add("SegmentationError", py.get_type::<SegmentationError>())?;
    m.add("FitError", py.get_type::<FitError>())?;
    m.add_class::<PySensor>()?;
    m.add_class::<PyTrial>()?;
    m.add_class::<PyTrajectory>()?;
    m.add_class::<PyStrapdown>()?;
    m.add_class::<PyRecording>()?;
    m.add_function(wrap_pyfunction!(read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(reconstruct_strides, m)?)?;
    m.add_function(wrap_pyfunction!(fit_recording, m)?)?;
    m.add_class::<PyFitReport>()?;
    m.add_function(wrap_pyfunction!(read_trial, m)?)?;
    m.add_function(wrap_pyfunction!(strapdown, m)?)?;
    m.add_function(wrap_pyfunction!(butter_lowpass, m)?)?;
    m.add_function(wrap_pyfunction!(filtfilt, m)?)?;
    m.add_function(wrap_pyfunction!(decimate, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_stepup, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_walk, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate_accel, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate_gyro, m)?)?;
    m.add_function(wrap_pyfunction!(fit_temperature, m)?)?;
    Ok(())
}
