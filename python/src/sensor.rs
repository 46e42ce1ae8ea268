//! `gaitcal.Sensor`: the sensor file.

use std::path::PathBuf;

use gaitcal::sensor::SensorFile;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPy;

/// A sensor file: `gaitcal.sensor.v1`.
#[pyclass(module = "gaitcal", name = "Sensor", frozen, from_py_object)]
#[derive(Clone)]
pub(crate) struct PySensor {
    pub(crate) inner: SensorFile,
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
pub(crate) fn sensor_arg(
    py: Python<'_>,
    obj: Option<&Bound<'_, PyAny>>,
) -> PyResult<Option<SensorFile>> {
    let Some(obj) = obj else { return Ok(None) };
    if obj.is_none() {
        return Ok(None);
    }
    if let Ok(s) = obj.extract::<PySensor>() {
        return Ok(Some(s.inner));
    }
    if obj.is_instance_of::<PyDict>() {
        let text = crate::arrays::json_text(obj, "sensor")?;
        return match SensorFile::from_json(&text, std::path::Path::new("<dict>")) {
            Ok(s) => Ok(Some(s)),
            // In the dict's words: the key, not a column of JSON text the user never saw.
            Err(gaitcal::Error::Sensor { location, message }) if location.column.is_some() => {
                Err(crate::errors::SensorFileError::new_err(format!(
                    "sensor dict: {}",
                    crate::arrays::name_the_key(&text, &message, location.column.unwrap_or(0))
                )))
            }
            Err(e) => Err(e).py(py),
        };
    }
    if let Ok(path) = obj.extract::<PathBuf>() {
        return Ok(Some(py.detach(|| SensorFile::read(&path)).py(py)?));
    }
    Err(PyTypeError::new_err(
        "sensor must be None, a gaitcal.Sensor, a path or a dict",
    ))
}
