//! Per-row tables as pandas DataFrames (pandas is an optional extra: `pip install
//! gaitcal[pandas]`): the rows are the report's JSON objects, nested keys joined by `_`
//! (`pandas.json_normalize`), so a frame holds exactly what `--json` prints.

use pyo3::exceptions::{PyImportError, PyValueError};
use pyo3::prelude::*;

/// A DataFrame with one row per JSON object in `rows`.
pub(crate) fn frame<'py>(
    py: Python<'py>,
    rows: &[serde_json::Value],
) -> PyResult<Bound<'py, PyAny>> {
    let pandas = py.import("pandas").map_err(|_| {
        PyImportError::new_err(
            "this table is a pandas DataFrame: install pandas (pip install gaitcal[pandas]), \
             or read the same rows from to_dict()",
        )
    })?;
    let text = serde_json::to_string(rows).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let rows = py.import("json")?.call_method1("loads", (text,))?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("sep", "_")?;
    pandas.call_method("json_normalize", (rows,), Some(&kwargs))
}

/// `value` as a JSON object with `key` first.
pub(crate) fn with_key<T: serde::Serialize>(
    key: &str,
    k: serde_json::Value,
    value: &T,
) -> serde_json::Value {
    let mut row = serde_json::Map::new();
    row.insert(key.to_string(), k);
    if let Ok(serde_json::Value::Object(rest)) = serde_json::to_value(value) {
        row.extend(rest);
    }
    serde_json::Value::Object(row)
}
