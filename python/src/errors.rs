//! The core's one error enum as the `GaitcalError(ValueError)` hierarchy, every exception
//! carrying `path`, `line`, `column` and `column_name` (None where they do not apply).

use pyo3::create_exception;
use pyo3::exceptions::{PyUserWarning, PyValueError};
use pyo3::prelude::*;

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

create_exception!(
    gaitcal,
    GaitcalWarning,
    PyUserWarning,
    "What gaitcal found worth knowing about a result (too little information, a bracket edge, \
     jittered time stamps, …): issued through `warnings.warn`, and listed in the report."
);

/// `text` with the options the core's messages point to ([`gaitcal::Hint`]) named as this
/// package's keyword arguments and functions.
pub(crate) fn render(text: &str) -> String {
    render_as(text, false)
}

/// [`render`] inside JSON text, each name escaped as a JSON string's contents.
pub(crate) fn render_json(text: &str) -> String {
    render_as(text, true)
}

fn render_as(text: &str, json: bool) -> String {
    use gaitcal::Hint;
    gaitcal::hint::render(text, |hint, value| {
        let quoted = |key: &str, v: &str| {
            v.split(" or ")
                .map(|v| format!("{key}=\"{v}\""))
                .collect::<Vec<_>>()
                .join(" or ")
        };
        let name = match (hint, value) {
            (Hint::Rate, v) => format!("rate_hz={}", v.unwrap_or("")),
            (Hint::Map, Some(v)) => format!("map=[\"{v}\"]"),
            (Hint::Format, Some(v)) => quoted("format", v),
            (Hint::Axes, Some(v)) => quoted("axes", v),
            (Hint::Cutoff, _) => "cutoff_hz=".into(),
            (Hint::Json, _) => "or take the returned report".into(),
            (Hint::Stream, _) => "stream_strides and stream_fit".into(),
            (h, Some(v)) => format!("{}={v}", h.key()),
            (h, None) => format!("{}=", h.key()),
        };
        if json {
            let quoted = serde_json::Value::String(name).to_string();
            quoted[1..quoted.len() - 1].to_string()
        } else {
            name
        }
    })
    .into_owned()
}

/// Issues every line through `warnings.warn` as a `GaitcalWarning`, pointing at the caller
/// (stack level 1: the Python line that called the native function).
pub(crate) fn warn_all(py: Python<'_>, lines: &[String]) -> PyResult<()> {
    let category = py.get_type::<GaitcalWarning>();
    for line in lines {
        let text = std::ffi::CString::new(render(line).replace('\0', " "))?;
        PyErr::warn(py, &category, &text, 1)?;
    }
    Ok(())
}

/// The core's error as a Python exception of the matching class, with the file location as
/// attributes (`path`, `line`, `column`, `column_name`; None where unknown).
pub(crate) fn py_err(py: Python<'_>, e: gaitcal::Error) -> PyErr {
    use gaitcal::Error as E;
    let message = render(&e.to_string());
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

pub(crate) trait IntoPy<T> {
    fn py(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPy<T> for gaitcal::Result<T> {
    fn py(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| py_err(py, e))
    }
}

/// A fit that did not find what was asked: a `FitError` naming why, with the whole report
/// attached as `report` (a `FitReport` or a dict).
pub(crate) fn fit_failed(py: Python<'_>, error: gaitcal::Error, report: Py<PyAny>) -> PyErr {
    let err = py_err(py, error);
    let _ = err.value(py).setattr("report", report);
    err
}
