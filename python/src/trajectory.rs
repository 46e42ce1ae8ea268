//! `trajectory`: a recording's path in plan and side view
//! ([`gaitcal::trajectory::recording_trajectory`]), and its `Trajectory3d`.

use std::path::PathBuf;

use gaitcal::compare::{FootfallColumns, read_footfalls};
use gaitcal::trajectory::{Trajectory3d, recording_trajectory};
use numpy::PyArray1;
use pyo3::exceptions::PyImportError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::to_dict;
use crate::errors::{IntoPy, warn_all};
use crate::keywords::{Keywords, OptionsClass};
use crate::options::PyGaitOptions;
use crate::recording::PyRecording;

/// The foot's path over a recording at `sensitivity` (default 1): every stride's 3-D path
/// (`method` "3d", the strapdown, or "ekf", the ZUPT-aided smoother) chained across the
/// stances by its heading, in the first stance's frame (x forward, y left, z up). With
/// `reference` (a CSV with `timestamp_s`, `x_m`, `y_m` per sample; `reference_map=["x=vicon_x_m",
/// "y=vicon_y_m"]` for other names) the path is aligned to it by a rigid 2-D motion, mirrored
/// or not, and `Trajectory3d.reference` holds the RMS and final-position errors. The gait
/// options as for `reconstruct_strides` (`options=` or keywords). `gaitcal trajectory`.
#[pyfunction]
#[pyo3(signature = (recording, sensitivity = None, **kwargs))]
pub(crate) fn trajectory<'py>(
    py: Python<'py>,
    recording: &PyRecording,
    sensitivity: Option<f64>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<PyTrajectory3d> {
    let gait = PyGaitOptions::keywords_except(&["allow_missed_stances"]);
    let kw = Keywords::new(
        "trajectory",
        kwargs,
        &[&["reference", "reference_map", "method"], &gait],
    )?;
    let maps: Vec<String> = kw.get("reference_map")?.unwrap_or_default();
    let columns = FootfallColumns::with_maps(&maps).py(py)?;
    let reference: Option<PathBuf> = kw.get("reference")?;
    let options = PyGaitOptions::of_call(py, &kw)?.core();
    let method = kw.named(py, "method")?.unwrap_or_default();
    let rec = &recording.inner;
    let inner = py
        .detach(|| {
            let path = reference
                .as_deref()
                .map(|p| read_footfalls(p, &columns))
                .transpose()?;
            recording_trajectory(
                rec,
                &options,
                sensitivity.unwrap_or(1.0),
                method,
                path.as_deref(),
            )
        })
        .py(py)?;
    warn_all(py, &inner.warnings)?;
    Ok(PyTrajectory3d { inner })
}

/// A recording's path sample by sample, gaitcal.trajectory.v1.
#[pyclass(module = "gaitcal", name = "Trajectory3d", frozen)]
pub(crate) struct PyTrajectory3d {
    inner: Trajectory3d,
}

#[pymethods]
impl PyTrajectory3d {
    /// The report as a dict: equal to `gaitcal trajectory REC --json`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_dict(py, &self.inner)
    }
    /// One row a sample (`time_s`, `x_m`, `y_m`, `z_m`, `heading_deg`) as a pandas DataFrame.
    fn to_dataframe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let pandas = py.import("pandas").map_err(|_| {
            PyImportError::new_err(
                "this table is a pandas DataFrame: install pandas (pip install gaitcal[pandas]), \
                 or read the same columns as arrays",
            )
        })?;
        let columns = PyDict::new(py);
        for (name, v) in self.columns() {
            columns.set_item(name, PyArray1::from_slice(py, v))?;
        }
        pandas.call_method1("DataFrame", (columns,))
    }
    /// Time of each sample (s).
    #[getter]
    fn time_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.time_s)
    }
    /// Positions (n, 3): x, y, z per sample (m).
    #[getter]
    fn position_m<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        let t = &self.inner;
        crate::arrays::array3(py, &[t.x_m.clone(), t.y_m.clone(), t.z_m.clone()])
    }
    /// The heading of the IMU's x axis per sample (deg, unwrapped).
    #[getter]
    fn heading_deg<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.inner.heading_deg)
    }
    /// The last position (m).
    #[getter]
    fn final_m(&self) -> (f64, f64, f64) {
        let [x, y, z] = self.inner.final_m;
        (x, y, z)
    }
    /// The strides chained.
    #[getter]
    fn strides(&self) -> usize {
        self.inner.strides
    }
    /// The agreement with the reference (samples, mirrored, rotation_deg, translation_m,
    /// rms_m, max_m, final_m, reference_path_m), None without one.
    #[getter]
    fn reference<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.inner.reference.map(|r| to_dict(py, &r)).transpose()
    }
    /// Every warning (each also issued through `warnings.warn` as a `GaitcalWarning`).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        let lines = &self.inner.warnings;
        lines.iter().map(|w| crate::errors::render(w)).collect()
    }
    fn __len__(&self) -> usize {
        self.inner.time_s.len()
    }
    fn __repr__(&self) -> String {
        let [x, y, z] = self.inner.final_m;
        format!(
            "Trajectory3d({} samples, {} strides, final ({x:.3}, {y:.3}, {z:.3}) m)",
            self.inner.time_s.len(),
            self.inner.strides
        )
    }
}

impl PyTrajectory3d {
    fn columns(&self) -> [(&'static str, &[f64]); 5] {
        let t = &self.inner;
        [
            ("time_s", &t.time_s),
            ("x_m", &t.x_m),
            ("y_m", &t.y_m),
            ("z_m", &t.z_m),
            ("heading_deg", &t.heading_deg),
        ]
    }
}
