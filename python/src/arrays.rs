//! Arguments in, results out: array-likes to `Vec<f64>`, numpy arrays, option strings through
//! the core's `FromStr`, reports to dicts through their serde form (the CLI's JSON).

use numpy::{AllowTypeChange, PyArray1, PyArray2, PyArrayLike2, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

use crate::errors::py_err;

/// A 1-D float64 argument: numpy's own array borrowed when it is float64 and contiguous (no
/// copy), else converted once by numpy (`asarray(x, float64)` and, for a strided view,
/// `ascontiguousarray`: vectorised, in numpy's allocator). The slice stays valid for the call,
/// GIL released or not; Python code that writes to the array from another thread meanwhile
/// would change the input, as with any numpy function that releases the GIL.
pub(crate) struct Floats<'py> {
    array: PyReadonlyArray1<'py, f64>,
}

impl Floats<'_> {
    pub(crate) fn as_slice(&self) -> &[f64] {
        // Contiguous by construction (`floats`).
        self.array.as_slice().unwrap_or(&[])
    }
}

impl std::ops::Deref for Floats<'_> {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        self.as_slice()
    }
}

/// Borrows or converts an array-like (any numeric dtype, list or strided view) as [`Floats`].
/// Anything that is not a 1-D array of numbers is a TypeError naming the argument.
pub(crate) fn floats<'py>(x: &Bound<'py, PyAny>, name: &str) -> PyResult<Floats<'py>> {
    let py = x.py();
    let refuse = |detail: String| {
        PyTypeError::new_err(format!("{name} must be a 1-D array of numbers ({detail})"))
    };
    if let Ok(a) = x.cast::<PyArray1<f64>>()
        && let Ok(array) = a.try_readonly()
        && array.as_slice().is_ok()
    {
        return Ok(Floats { array });
    }
    refuse_complex(x, name)?;
    let numpy = py.import("numpy")?;
    let converted = numpy
        .call_method1("asarray", (x, "float64"))
        .map_err(|e| refuse(e.value(py).to_string()))?;
    let contiguous = numpy
        .call_method1("ascontiguousarray", (&converted,))
        .map_err(|e| refuse(e.value(py).to_string()))?;
    let a =
        contiguous
            .cast_into::<PyArray1<f64>>()
            .map_err(|_| match converted.getattr("ndim") {
                Ok(ndim) => refuse(format!("got {ndim} dimensions")),
                Err(e) => refuse(e.value(py).to_string()),
            })?;
    let array = a.try_readonly().map_err(|e| refuse(e.to_string()))?;
    Ok(Floats { array })
}

/// A complex array is a TypeError: numpy would drop its imaginary part with a mere warning.
fn refuse_complex(x: &Bound<'_, PyAny>, name: &str) -> PyResult<()> {
    let numpy = x.py().import("numpy")?;
    let complex = numpy
        .call_method1("iscomplexobj", (x,))
        .and_then(|v| v.extract::<bool>())
        .unwrap_or(false);
    if complex {
        return Err(PyTypeError::new_err(format!(
            "{name} must hold real numbers, not complex ones (their imaginary part would be \
             dropped)"
        )));
    }
    Ok(())
}

/// [`floats`] into an owned vector (one memcpy), for values the result keeps.
pub(crate) fn owned_floats(x: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    Ok(floats(x, name)?.as_slice().to_vec())
}

/// Three columns from an (n, 3) array-like (one row per sample, numpy's and pandas' habit).
/// A (3, n) array is refused with the transpose named, as is any other shape.
pub(crate) fn columns3(x: &Bound<'_, PyAny>, name: &str) -> PyResult<[Vec<f64>; 3]> {
    refuse_complex(x, name)?;
    let a = x
        .extract::<PyArrayLike2<'_, f64, AllowTypeChange>>()
        .map_err(|e| {
            PyTypeError::new_err(format!(
                "{name} must be a 2-D array of numbers of shape (n, 3) ({})",
                e.value(x.py())
            ))
        })?;
    let v = a.as_array();
    match v.shape() {
        [_, 3] => Ok([0, 1, 2].map(|k| v.column(k).to_vec())),
        [3, n] => Err(PyValueError::new_err(format!(
            "{name} has shape (3, {n}); samples are rows: give an (n, 3) array ({name}.T)"
        ))),
        shape => Err(PyValueError::new_err(format!(
            "{name} must have shape (n, 3) (x, y, z per sample), got {shape:?}"
        ))),
    }
}

/// Three columns as one (n, 3) float64 array.
pub(crate) fn array3<'py>(
    py: Python<'py>,
    c: &[Vec<f64>; 3],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = c[0].len();
    let flat: Vec<f64> = (0..n).flat_map(|i| [c[0][i], c[1][i], c[2][i]]).collect();
    PyArray1::from_vec(py, flat).reshape([n, 3])
}

/// A count (an order, a factor, a number of risers or threads): a non-negative integer, a
/// negative one being a `ParameterError` (not the `OverflowError` of a plain `usize`).
pub(crate) fn count(obj: &Bound<'_, PyAny>) -> PyResult<usize> {
    let v: i64 = obj.extract()?;
    usize::try_from(v).map_err(|_| {
        crate::errors::ParameterError::new_err(format!("{v}: a count must be 0 or more"))
    })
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
    py.import("json")?
        .call_method1("loads", (crate::errors::render_json(&text),))
}

/// A dict (or list) as JSON text for the core: numpy arrays and scalars as lists and numbers;
/// anything else JSON cannot hold is a TypeError naming its type.
pub(crate) fn json_text(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<String> {
    let py = obj.py();
    let helper = pyo3::types::PyModule::from_code(
        py,
        c"def default(o):\n    if hasattr(o, 'tolist'):\n        return o.tolist()\n    raise TypeError(f'{type(o).__name__} is not a number, string, list or dict')\n",
        c"gaitcal_json.py",
        c"gaitcal_json",
    )?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("default", helper.getattr("default")?)?;
    py.import("json")?
        .call_method("dumps", (obj,), Some(&kwargs))
        .map_err(|e| PyTypeError::new_err(format!("{what}: {}", e.value(py))))?
        .extract()
}

/// A JSON error's message in the dict's words: the key it concerns (the last key before its
/// column in `text`) instead of "line 1 column N" of a text the user never saw.
pub(crate) fn name_the_key(text: &str, message: &str, column: usize) -> String {
    let head = &text[..column.min(text.len())];
    let key = head.rfind("\":").and_then(|colon| {
        let start = head[..colon].rfind('"')?;
        Some(&head[start + 1..colon])
    });
    let message = message
        .rfind(" at line ")
        .map_or(message, |i| &message[..i]);
    match key {
        Some(k) => format!("the key '{k}': {message}"),
        None => message.to_string(),
    }
}
