//! `fit_study`: the in-use fit of a study of six-axis recordings ([`gaitcal::study::fit_study`])
//! and its report; the two passes apart (`_study_*`) for `gaitcal.dask`.

use std::path::PathBuf;

use gaitcal::study::{
    ImuFile, RecordingRow, RowErrors, RowPlan, STUDY_COLUMNS, StudyFit, StudyOptions, StudyRow,
    assemble, evaluate_row, fit_row, fit_study as core_fit_study, plan, prepare, read_study,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::arrays::to_dict;
use crate::errors::{IntoPy, ParameterError, fit_failed, warn_all};
use crate::keywords::{Keywords, OptionsClass};
use crate::options::{PyFitOptions, PyGaitOptions, PyRecordingSource};

/// `fit_study`'s own keyword arguments (and the Dask study's), besides the recordings' source
/// and the gait options.
const OPTIONS: [&str; 3] = ["rates", "min_converged", "sensor"];

fn refuse(message: String) -> PyErr {
    ParameterError::new_err(message)
}

/// The study's options from the keyword arguments, each named when wrong.
fn study_options(py: Python<'_>, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<StudyOptions> {
    let kw = Keywords::new(
        "fit_study",
        kwargs,
        &[
            &OPTIONS,
            &PyRecordingSource::keywords_except(&[]),
            &PyFitOptions::keywords_except(&["total_height", "total_distance"]),
            &PyGaitOptions::keywords_except(&[]),
        ],
    )?;
    let source = PyRecordingSource::of_call(py, &kw)?;
    let sensor: Option<PathBuf> = kw.get("sensor")?;
    Ok(StudyOptions {
        fit: PyFitOptions::of_call(py, &kw)?.over(PyGaitOptions::of_call(py, &kw)?.core()),
        map: source.study_map(py)?,
        rate_hz: source.rate_given(),
        calibration: sensor
            .map(|p| py.detach(|| ImuFile::read(&p)))
            .transpose()
            .py(py)?,
        rates_hz: kw.get("rates")?.unwrap_or_default(),
        min_converged: kw.count("min_converged")?,
    })
}

/// The study's rows: a study file's, or a list of dicts (paths as given).
fn study_rows(py: Python<'_>, study: &Bound<'_, PyAny>) -> PyResult<(String, Vec<StudyRow>)> {
    if let Ok(list) = study.cast::<PyList>() {
        let mut rows = Vec::with_capacity(list.len());
        for (i, item) in list.iter().enumerate() {
            let d = item.cast::<PyDict>().map_err(|_| {
                refuse(format!(
                    "study row {i}: a dict with {}",
                    STUDY_COLUMNS.join(", ")
                ))
            })?;
            for key in d.keys() {
                let key: String = key.extract()?;
                if !STUDY_COLUMNS.contains(&key.as_str()) {
                    return Err(refuse(format!(
                        "study row {i}: unknown key '{key}': a row has {}",
                        STUDY_COLUMNS.join(", ")
                    )));
                }
            }
            let field = |key: &str| -> PyResult<Option<Bound<'_, PyAny>>> {
                Ok(d.get_item(key)?.filter(|v| !v.is_none()))
            };
            let path = |key: &str| -> PyResult<Option<PathBuf>> {
                field(key)?
                    .map(|v| v.extract::<PathBuf>())
                    .transpose()
                    .map_err(|e| refuse(format!("study row {i}, {key}: {e}")))
            };
            let number = |key: &str| -> PyResult<Option<f64>> {
                let v = field(key)?
                    .map(|v| v.extract::<f64>())
                    .transpose()
                    .map_err(|e| refuse(format!("study row {i}, {key}: {e}")))?;
                match v {
                    Some(x) if !x.is_finite() => Err(refuse(format!(
                        "study row {i}, {key}: {x} is not a finite number (m)"
                    ))),
                    other => Ok(other),
                }
            };
            let recording =
                path("recording")?.ok_or_else(|| refuse(format!("study row {i}: no recording")))?;
            let text = |key: &str| -> PyResult<Option<String>> {
                field(key)?
                    .map(|v| v.str().map(|s| s.to_string()))
                    .transpose()
            };
            rows.push(StudyRow {
                recording: recording.display().to_string(),
                path: recording,
                format: text("format")?,
                targets: path("targets")?,
                total_distance_m: number("total_distance_m")?,
                total_height_m: number("total_height_m")?,
                group: text("group")?,
                line: i as u64 + 1,
            });
        }
        return Ok(("rows".to_string(), rows));
    }
    let path: PathBuf = study
        .extract()
        .map_err(|_| refuse("study: a study file's path, or a list of row dicts".into()))?;
    let rows = py.detach(|| read_study(&path)).py(py)?;
    Ok((path.display().to_string(), rows))
}

/// The in-use fit of a study of six-axis recordings (the CLI's `gaitcal fit --study`): each
/// recording fitted on its own, then the mean S with its SD and Student-t interval over the
/// recordings, the S weighted by each recording's evidence (with Higgins' I²), the targets'
/// error at S = 1 and at the mean S, and the cross-validation: each recording left out and
/// reconstructed at the others' mean S, and each group (a `group` column: the day, the
/// subject) left out likewise. `study` is a study CSV's path or a list of dicts with
/// `recording`, and `format`, `targets`, `total_distance_m`, `total_height_m`, `group` as
/// known. A row that cannot be read or fitted is a failed row with its message. With `strict`,
/// a study where fewer than `min_converged` (default all) recordings converge raises
/// `FitError` carrying the report. Keywords: see the stub.
#[pyfunction]
#[pyo3(signature = (study, *, strict = true, **options))]
pub fn fit_study(
    py: Python<'_>,
    study: &Bound<'_, PyAny>,
    strict: bool,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyStudyReport> {
    let options = study_options(py, options)?;
    let (name, rows) = study_rows(py, study)?;
    let report = py
        .detach(|| core_fit_study(&name, &rows, &options))
        .py(py)?;
    study_report(py, report, strict)
}

fn study_report(py: Python<'_>, report: StudyFit, strict: bool) -> PyResult<PyStudyReport> {
    for at in &report.rates {
        warn_all(py, &at.study.warnings)?;
    }
    if strict && let Err(e) = report.ensure_converged() {
        let r = Py::new(py, PyStudyReport { inner: report })?.into_any();
        return Err(fit_failed(py, e, r));
    }
    Ok(PyStudyReport { inner: report })
}

fn from_json<T: serde::de::DeserializeOwned>(py: Python<'_>, v: &Bound<'_, PyAny>) -> PyResult<T> {
    let text: String = py.import("json")?.call_method1("dumps", (v,))?.extract()?;
    serde_json::from_str(&text).map_err(|e| refuse(format!("not a study pass's result: {e}")))
}

/// The study's rows for the Dask study: `(name, rows as dicts, each row's recording as the
/// study names it, each row's line)`.
#[pyfunction]
pub fn _study_rows<'py>(py: Python<'py>, study: &Bound<'py, PyAny>) -> PyResult<StudyRows<'py>> {
    let (name, rows) = study_rows(py, study)?;
    let dicts = rows
        .iter()
        .map(|r| {
            let d = PyDict::new(py);
            d.set_item("recording", &r.path)?;
            d.set_item("format", &r.format)?;
            d.set_item("targets", &r.targets)?;
            d.set_item("total_distance_m", r.total_distance_m)?;
            d.set_item("total_height_m", r.total_height_m)?;
            d.set_item("group", &r.group)?;
            Ok(d.into_any())
        })
        .collect::<PyResult<Vec<_>>>()?;
    let labels = rows.iter().map(|r| r.recording.clone()).collect();
    let lines = rows.iter().map(|r| r.line).collect();
    Ok((name, dicts, labels, lines))
}

/// What `_study_rows` returns.
type StudyRows<'py> = (String, Vec<Bound<'py, PyAny>>, Vec<String>, Vec<u64>);

fn one_row(py: Python<'_>, row: &Bound<'_, PyDict>, name: &str) -> PyResult<StudyRow> {
    let list = PyList::new(py, [row])?;
    let (_, mut rows) = study_rows(py, list.as_any())?;
    let mut r = rows.remove(0);
    r.recording = name.to_string();
    Ok(r)
}

/// One row's first pass (its fit) for the Dask study: a dict.
#[pyfunction]
#[pyo3(signature = (row, name, line, rate_hz, options))]
pub fn _study_fit_row<'py>(
    py: Python<'py>,
    row: &Bound<'py, PyDict>,
    name: &str,
    line: u64,
    rate_hz: Option<f64>,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    let options = study_options(py, Some(options))?;
    let mut r = one_row(py, row, name)?;
    r.line = line;
    let (fitted, _) = py.detach(|| fit_row(&r, &options, rate_hz));
    to_dict(py, &fitted)
}

/// A row's plan as Python sees it: (mean, leave one out, leave a group out).
type PlanTuple = (Option<f64>, Option<f64>, Option<f64>);

/// The second pass's sensitivities of every row, from the first pass's rows (dicts).
#[pyfunction]
pub fn _study_plan<'py>(py: Python<'py>, rows: Vec<Bound<'py, PyAny>>) -> PyResult<Vec<PlanTuple>> {
    let rows: Vec<RecordingRow> = rows
        .iter()
        .map(|r| from_json(py, r))
        .collect::<PyResult<_>>()?;
    Ok(plan(&rows)
        .iter()
        .map(|p| (p.mean, p.leave_one_out, p.leave_group_out))
        .collect())
}

/// One row's second pass (its errors at the plan's sensitivities) for the Dask study.
#[pyfunction]
#[pyo3(signature = (row, rate_hz, plan, options))]
pub fn _study_evaluate_row<'py>(
    py: Python<'py>,
    row: &Bound<'py, PyDict>,
    rate_hz: Option<f64>,
    plan: PlanTuple,
    options: &Bound<'py, PyDict>,
) -> PyResult<Bound<'py, PyAny>> {
    let options = study_options(py, Some(options))?;
    let r = one_row(py, row, "")?;
    let plan = RowPlan {
        mean: plan.0,
        leave_one_out: plan.1,
        leave_group_out: plan.2,
    };
    let errors: RowErrors = py
        .detach(|| evaluate_row(&prepare(&r, &options, rate_hz)?, &options, &plan))
        .py(py)?;
    to_dict(py, &errors)
}

/// The study's report from both passes' rows (dicts, with their `errors`), per rate.
#[pyfunction]
#[pyo3(signature = (name, rates, options, strict = true))]
pub fn _study_assemble(
    py: Python<'_>,
    name: &str,
    rates: Vec<(Option<f64>, Vec<Bound<'_, PyAny>>)>,
    options: &Bound<'_, PyDict>,
    strict: bool,
) -> PyResult<PyStudyReport> {
    let options = study_options(py, Some(options))?;
    let rates = rates
        .into_iter()
        .map(|(rate, rows)| {
            let rows = rows
                .iter()
                .map(|r| from_json(py, r))
                .collect::<PyResult<Vec<RecordingRow>>>()?;
            Ok((rate, rows))
        })
        .collect::<PyResult<Vec<_>>>()?;
    study_report(py, assemble(name, &options, rates), strict)
}

/// The in-use fit of a study: gaitcal.study-fit.v1.
#[pyclass(module = "gaitcal", name = "StudyReport", frozen)]
pub(crate) struct PyStudyReport {
    inner: StudyFit,
}

#[pymethods]
impl PyStudyReport {
    /// The report as a dict: equal to `gaitcal fit --study S --json`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_dict(py, &self.inner)
    }
    /// The study's mean S at its first rate (None when no recording converged).
    #[getter]
    fn sensitivity(&self) -> Option<f64> {
        self.inner.rates.first().and_then(|r| r.study.sensitivity)
    }
    /// Its 95 % interval.
    #[getter]
    fn sensitivity_ci95(&self) -> Option<(f64, f64)> {
        self.inner
            .rates
            .first()
            .and_then(|r| r.study.sensitivity_ci95)
            .map(|[a, b]| (a, b))
    }
    /// True when at least `min_converged` recordings converged at every rate.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.ensure_converged().is_ok()
    }
    /// Every study warning.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.inner
            .rates
            .iter()
            .flat_map(|r| r.study.warnings.iter().map(|w| crate::errors::render(w)))
            .collect()
    }
    /// One row per recording and rate (its fit and its errors at S = 1, at the mean S, left
    /// out and with its group left out) as a pandas DataFrame; the study's rows are in
    /// `to_dict()["rates"][k]["study"]`.
    fn to_dataframe<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self
            .inner
            .rates
            .iter()
            .flat_map(|at| {
                let rate = at.rate_hz.map_or(serde_json::Value::Null, Into::into);
                at.recordings
                    .iter()
                    .map(move |r| crate::frames::with_key("rate_asked_hz", rate.clone(), r, &[]))
            })
            .collect::<PyResult<Vec<_>>>()?;
        // The warnings and the per-target error lists stay in to_dict(): one scalar per cell.
        let listed = |c: &str| {
            c == "warnings"
                || (c.starts_with("errors_")
                    && (c.ends_with("_errors_dx_m") || c.ends_with("_errors_dz_m")))
        };
        crate::frames::frame(py, &rows, listed)
    }
    /// Saves the study's S (with its interval, axes, rate, columns, the study and the date)
    /// into the six-axis calibration file `path` (gaitcal.imu6.v2, created or updated), for
    /// `sensor=` of the stride functions; returns the file as a dict.
    fn write_sensor<'py>(&self, py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyAny>> {
        let file = py
            .detach(|| {
                let file = ImuFile::read_or_new(&path)?;
                file.save_in_use(&path, self.inner.in_use()?)
            })
            .py(py)?;
        to_dict(py, &file)
    }
    /// Raises FitError unless `converged`.
    fn raise_for_status(&self, py: Python<'_>) -> PyResult<()> {
        self.inner.ensure_converged().py(py)
    }
    fn __repr__(&self) -> String {
        let at = self.inner.rates.first();
        format!(
            "StudyReport(S = {}, {}/{} converged)",
            at.and_then(|r| r.study.sensitivity)
                .map_or("–".into(), |s| format!("{s:.4}")),
            at.map_or(0, |r| r.study.converged),
            at.map_or(0, |r| r.study.recordings)
        )
    }
}
