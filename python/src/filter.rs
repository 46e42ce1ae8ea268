//! The zero-phase Butterworth low-pass and decimation, as scipy's.

use gaitcal::filter::{self, Padding};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::arrays::{Array, array, floats, parse};
use crate::errors::IntoPy;

/// Butterworth low-pass coefficients (b, a), as scipy.signal.butter(order, cutoff_hz, fs=fs).
/// Only order 2 (the paper's) is supported.
#[pyfunction]
#[pyo3(signature = (cutoff_hz, fs, order = 2))]
pub(crate) fn butter_lowpass<'py>(
    py: Python<'py>,
    cutoff_hz: f64,
    fs: f64,
    #[pyo3(from_py_with = crate::arrays::count)] order: usize,
) -> PyResult<(Array<'py>, Array<'py>)> {
    let c = filter::butter_lowpass_order(order, cutoff_hz, fs).py(py)?;
    Ok((
        array(py, &[c.b0, c.b1, c.b2]),
        array(py, &[1.0, c.a1, c.a2]),
    ))
}

/// Zero-phase Butterworth low-pass: equals
/// scipy.signal.filtfilt(*scipy.signal.butter(order, cutoff_hz, fs=fs), x) for padding="scipy"
/// (cutoff_hz None: the paper's cut-off, gaitcal's default);
/// padding="matlab" pads 6 samples as Matlab's filtfilt.
#[pyfunction]
#[pyo3(signature = (x, fs, cutoff_hz = None, order = 2, padding = "scipy"))]
pub(crate) fn filtfilt<'py>(
    py: Python<'py>,
    x: &Bound<'_, PyAny>,
    fs: f64,
    cutoff_hz: Option<f64>,
    #[pyo3(from_py_with = crate::arrays::count)] order: usize,
    padding: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let padding: Padding = parse(py, padding)?;
    let c = filter::butter_lowpass_order(order, cutoff_hz.unwrap_or(filter::PAPER_CUTOFF_HZ), fs)
        .py(py)?;
    let x = floats(x, "x")?;
    let x = x.as_slice();
    let y = py.detach(|| filter::filtfilt(x, &c, padding)).py(py)?;
    Ok(PyArray1::from_vec(py, y))
}

/// Keeps every q-th sample, from index 0 (low-pass first: the pipeline's 15 Hz filter does).
#[pyfunction]
pub(crate) fn decimate<'py>(
    py: Python<'py>,
    x: &Bound<'_, PyAny>,
    #[pyo3(from_py_with = crate::arrays::count)] q: usize,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let y = filter::decimate(&floats(x, "x")?, q).py(py)?;
    Ok(PyArray1::from_vec(py, y))
}
