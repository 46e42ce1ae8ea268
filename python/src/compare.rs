//! `compare` and `targets_from_footfalls`: a recording's strides against a reference's
//! footfalls ([`gaitcal::compare::compare_recording`]), and the targets footfalls give.

use std::path::PathBuf;

use gaitcal::compare::{
    FootfallColumns, compare_recording, read_footfalls, targets_from_footfalls as targets_of,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::to_dict;
use crate::errors::{IntoPy, warn_all};
use crate::keywords::{Keywords, OptionsClass};
use crate::options::PyGaitOptions;
use crate::recording::PyRecording;

/// A recording's strides at `sensitivity` (default 1; 3-D, as `reconstruct_strides` gives them)
/// against the footfalls of a reference (a CSV with `timestamp_s`, `x_m`, `y_m` and optionally
/// `z_m`; `reference_map=["x=vicon_x_m", ...]` for other names; a position column not found is
/// the one whose name ends with `_x_m`): each stride paired with the reference stride (two
/// consecutive footfalls) whose ends are nearest its own, within 0.3 of the reference's median
/// stride time. A dict, `gaitcal compare --json`: the pairs with their errors, the reference
/// strides missed, the strides extra, the MAE, bias, SD and Bland–Altman limits of agreement.
/// `method` is "3d" or "ekf" (the 3-D strides' model); the gait options as for
/// `reconstruct_strides` (`options=` or keywords).
#[pyfunction]
#[pyo3(signature = (recording, reference, sensitivity = None, **kwargs))]
pub(crate) fn compare<'py>(
    py: Python<'py>,
    recording: &PyRecording,
    reference: PathBuf,
    sensitivity: Option<f64>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let gait = PyGaitOptions::keywords_except(&["allow_missed_stances"]);
    let kw = Keywords::new("compare", kwargs, &[&["reference_map", "method"], &gait])?;
    let columns = footfall_columns(py, &kw)?;
    let options = PyGaitOptions::of_call(py, &kw)?.core();
    let method = kw.named(py, "method")?.unwrap_or_default();
    let rec = &recording.inner;
    let c = py
        .detach(|| {
            let footfalls = read_footfalls(&reference, &columns)?;
            compare_recording(
                rec,
                &footfalls,
                &options,
                sensitivity.unwrap_or(1.0),
                method,
            )
        })
        .py(py)?;
    warn_all(py, &c.warnings)?;
    to_dict(py, &c)
}

/// The targets of a footfalls file (`gaitcal compare --targets-from`): one a pair of
/// consecutive footfalls, `dx_m` the horizontal distance between them and `dz_m` the height
/// change when there is a z; a list of dicts that `fit_recording` takes as `targets`.
#[pyfunction]
#[pyo3(signature = (path, **kwargs))]
pub(crate) fn targets_from_footfalls<'py>(
    py: Python<'py>,
    path: PathBuf,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let kw = Keywords::new("targets_from_footfalls", kwargs, &[&["reference_map"]])?;
    let columns = footfall_columns(py, &kw)?;
    let targets = py
        .detach(|| read_footfalls(&path, &columns).map(|f| targets_of(&f)))
        .py(py)?;
    to_dict(py, &targets)
}

fn footfall_columns(py: Python<'_>, kw: &Keywords<'_>) -> PyResult<FootfallColumns> {
    let maps: Vec<String> = kw.get("reference_map")?.unwrap_or_default();
    FootfallColumns::with_maps(&maps).py(py)
}
