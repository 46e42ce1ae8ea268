//! `gaitcal.Recording` and `read_recording`: six-axis recordings.

use std::path::PathBuf;

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;

use crate::arrays::{Array, array, floats, parse};
use crate::errors::IntoPy;
use crate::trial::PyTrial;

/// A six-axis recording in SI units (gyroscope rad/s, accelerometer m/s²), sensor frame x
/// forward, y left, z up.
#[pyclass(module = "gaitcal", name = "Recording", frozen)]
pub(crate) struct PyRecording {
    pub(crate) inner: gaitcal::recording::Recording,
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
pub(crate) fn read_recording(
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
