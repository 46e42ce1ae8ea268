//! Arguments in, results out: array-likes to `Vec<f64>`, numpy arrays, option strings through
//! the core's `FromStr`, reports to dicts through their serde form (the CLI's JSON).

use numpy::{AllowTypeChange, PyArray1, PyArrayLike1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::errors::py_err;

/// Copies an array-like (any numeric dtype, list or strided view) into a Vec<f64>, so that the
/// computation can run without the GIL on memory Python cannot change meanwhile. Anything that
/// is not a 1-D array of numbers is a TypeError naming the argument.
pub(crate) fn floats(x: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    match x.extract::<PyArrayLike1<'_, f64, AllowTypeChange>>() {
        Ok(a) => Ok(a.as_array().iter().copied().collect()),
        Err(e) => Err(PyTypeError::new_err(format!(
            "{name} must be a 1-D array of numbers ({})",
            e.value(x.py())
        ))),
    }
}

/// A float64 numpy array.
pub(crate) type Array<'py> = Bound<'py, PyArray1<f64>>;

pub(crate) fn array<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

pub(crate) fn parse<T: std::str::FromStr<Err = gaitcal::Error>>(
    py: Python<'_>,
    s: &str,
) -> PyResult<T> {
    s.parse::<T>().map_err(|e| py_err(py, e))
}

pub(crate) fn to_dict<'py, T: serde::Serialize>(
    py: Python<'py>,
    value: &T,
) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}
