//! Per-row tables as pandas DataFrames (pandas is an optional extra: `pip install
//! gaitcal[pandas]`): the rows are the report's JSON objects, nested keys joined by `_`
//! (`pandas.json_normalize`), so a frame holds exactly what `--json` prints, its columns in the
//! report's order with the row's key first. The rows travel as JSON text, which keeps the
//! order of the report's fields (a `serde_json::Map` would sort them).

use pyo3::exceptions::{PyImportError, PyValueError};
use pyo3::prelude::*;

/// A DataFrame with one row per JSON object in `rows` (each one object's text), without the
/// columns `drop` is true of.
pub(crate) fn frame<'py>(
    py: Python<'py>,
    rows: &[String],
    drop: impl Fn(&str) -> bool,
) -> PyResult<Bound<'py, PyAny>> {
    let pandas = py.import("pandas").map_err(|_| {
        PyImportError::new_err(
            "this table is a pandas DataFrame: install pandas (pip install gaitcal[pandas]), \
             or read the same rows from to_dict()",
        )
    })?;
    let text = format!("[{}]", rows.join(","));
    let rows = py
        .import("json")?
        .call_method1("loads", (crate::errors::render_json(&text),))?;
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("sep", "_")?;
    let table = pandas.call_method("json_normalize", (rows,), Some(&kwargs))?;
    let columns: Vec<String> = table
        .getattr("columns")?
        .call_method0("tolist")?
        .extract()?;
    let dropped: Vec<&String> = columns.iter().filter(|c| drop(c)).collect();
    if dropped.is_empty() {
        return Ok(table);
    }
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("columns", dropped)?;
    table.call_method("drop", (), Some(&kwargs))
}

/// Keeps every column.
pub(crate) fn keep_all(_: &str) -> bool {
    false
}

/// `value`'s JSON object with `key` first, then `extra` fields last.
pub(crate) fn with_key<T: serde::Serialize>(
    key: &str,
    k: serde_json::Value,
    value: &T,
    extra: &[(&str, f64)],
) -> PyResult<String> {
    let body = serde_json::to_string(value).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let fields = body
        .strip_prefix('{')
        .and_then(|b| b.strip_suffix('}'))
        .ok_or_else(|| PyValueError::new_err("a table's row is a JSON object"))?;
    let mut row = format!("{{{}:{k}", serde_json::Value::from(key));
    if !fields.is_empty() {
        row.push(',');
        row.push_str(fields);
    }
    for (name, v) in extra {
        row.push_str(&format!(
            ",{}:{}",
            serde_json::Value::from(*name),
            serde_json::Value::from(*v)
        ));
    }
    row.push('}');
    Ok(row)
}
