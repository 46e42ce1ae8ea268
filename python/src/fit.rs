//! `fit` and `FitReport`: the in-use calibration of trials.

use std::path::PathBuf;

use gaitcal::fit::{FitOptions, FitReport, Target};
use gaitcal::sensor::SensorFile;
use gaitcal::trial::{ReadOptions, Trial};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{IntoPy, SensorFileError, fit_failed, warn_all};
use crate::keywords::Keywords;
use crate::sensor::sensor_arg;
use crate::trial::PyTrial;

/// The in-use calibration report, gaitcal.fit.v1.
#[pyclass(module = "gaitcal", name = "FitReport", frozen)]
pub(crate) struct PyFitReport {
    pub(crate) inner: FitReport,
}

#[pymethods]
impl PyFitReport {
    /// The report as a dict: equal to `gaitcal fit --json` for the same input.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?
            .call_method1("loads", (self.inner.to_json(),))
    }

    /// The report as JSON text.
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    /// The mean sensitivity at the first rate, or None when no trial converged.
    #[getter]
    fn sensitivity(&self) -> Option<f64> {
        self.inner.rates.first().and_then(|r| r.sensitivity)
    }

    /// The unit of the sensitivities.
    #[getter]
    fn sensitivity_unit(&self) -> &'static str {
        self.inner.sensitivity_unit
    }

    /// The rates fitted (Hz).
    #[getter]
    fn rates_hz(&self) -> Vec<f64> {
        self.inner.rates.iter().map(|r| r.rate_hz).collect()
    }

    /// True when the fit found what was asked: at every rate at least `min_converged` trials
    /// (by default all) converged, and the mean S is not on the bracket's edge.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.ensure_converged().is_ok()
    }

    /// Every warning, one line each, the same warning of several trials grouped (as `gaitcal
    /// fit` prints them); each was also issued through `warnings.warn` as a `GaitcalWarning`.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        let lines = self.inner.warning_lines();
        lines.iter().map(|w| crate::errors::render(w)).collect()
    }

    /// One row per trial and rate (`rate_hz` first, then the trial's JSON fields, nested keys
    /// joined by `_`) as a pandas DataFrame.
    fn trials_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self
            .inner
            .rates
            .iter()
            .flat_map(|r| {
                r.trials
                    .iter()
                    .map(|t| crate::frames::with_key("rate_hz", r.rate_hz.into(), t, &[]))
            })
            .collect::<PyResult<Vec<_>>>()?;
        crate::frames::frame(py, &rows, crate::frames::keep_all)
    }

    /// Raises FitError unless `converged`.
    fn raise_for_status(&self, py: Python<'_>) -> PyResult<()> {
        self.inner.ensure_converged().py(py)
    }

    fn __repr__(&self) -> String {
        let rates: Vec<String> = self
            .inner
            .rates
            .iter()
            .map(|r| match (r.sensitivity, r.sensitivity_sd) {
                (Some(s), Some(sd)) => format!("{} Hz: {s:.4} ± {sd:.4}", r.rate_hz),
                (Some(s), None) => format!("{} Hz: {s:.4}", r.rate_hz),
                _ => format!("{} Hz: not converged", r.rate_hz),
            })
            .collect();
        format!(
            "FitReport({} {})",
            rates.join(", "),
            self.inner.sensitivity_unit
        )
    }
}

/// A trial given to `fit`: already loaded, or a path read when the fit reaches it.
pub(crate) enum Item {
    Loaded(Py<PyTrial>),
    Path(PathBuf),
}

pub(crate) struct Items {
    items: Vec<Item>,
    read: ReadOptions,
}

impl gaitcal::trial::TrialSource for Items {
    fn len(&self) -> usize {
        self.items.len()
    }
    fn load(&self, index: usize) -> gaitcal::Result<std::borrow::Cow<'_, Trial>> {
        match self.items.get(index) {
            Some(Item::Loaded(t)) => Ok(std::borrow::Cow::Borrowed(&t.get().inner)),
            Some(Item::Path(p)) => Ok(std::borrow::Cow::Owned(gaitcal::trial::read_trial(
                p, &self.read,
            )?)),
            None => Err(gaitcal::Error::invalid(format!("no trial {index}"))),
        }
    }
}

/// In-use calibration (paper §3.2) of `trials` (paths or Trials): the gyroscope sensitivity at
/// which the reconstructed displacement matches `height` and/or `distance` (m), or, with
/// `zero_velocity`, at which the foot's terminal velocity vanishes. `rates` (Hz) are reached by
/// decimation; `bracket` is (lo, hi) in the sensor's unit; `stop_at_error` (m) is the paper's
/// early stop; `min_converged` trials (default: all) must converge at every rate. `sensor`
/// (path, dict or Sensor) overrides the trials' own. `jobs` worker threads
/// (None: all cores); the default 1 leaves parallelism to the caller's threads, since the fit
/// releases the GIL. `trials` is one path (str or os.PathLike) or Trial, or a list of them.
/// Every warning is issued through `warnings.warn` as a `GaitcalWarning`. When the fit did not
/// find what was asked (`FitReport.converged` is False) it raises `FitError`, the report
/// attached as `report`; `strict=False` returns the report instead.
#[pyfunction]
#[pyo3(signature = (trials, height = None, distance = None, **kwargs))]
pub(crate) fn fit(
    py: Python<'_>,
    trials: &Bound<'_, PyAny>,
    height: Option<f64>,
    distance: Option<f64>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyFitReport> {
    const KEYWORDS: &[&str] = &[
        "zero_velocity",
        "rates",
        "bracket",
        "sensor",
        "stop_at_error",
        "min_converged",
        "cutoff_hz",
        "padding",
        "drift",
        "rate_hz",
        "jobs",
        "strict",
    ];
    let kw = Keywords::new("fit", kwargs, &[KEYWORDS])?;
    let mut items = Vec::new();
    let mut attached: Option<SensorFile> = None;
    let single = trials.cast::<PyTrial>().is_ok() || trials.extract::<PathBuf>().is_ok();
    let list: Vec<Bound<'_, PyAny>> = if single {
        vec![trials.clone()]
    } else if trials.is_instance_of::<PyList>() || trials.hasattr("__iter__")? {
        trials.try_iter()?.collect::<PyResult<_>>()?
    } else {
        return Err(PyTypeError::new_err(
            "trials must be a list of paths or gaitcal.Trial",
        ));
    };
    for obj in &list {
        if let Ok(t) = obj.cast::<PyTrial>() {
            // A reference, not a copy: the trial is frozen, so the fit can read it without the GIL.
            let t = t.clone().unbind();
            if let Some(s) = &t.get().sensor {
                if attached.as_ref().is_some_and(|a| a != s) {
                    return Err(SensorFileError::new_err(
                        "the trials carry different sensor files: pass one with sensor=",
                    ));
                }
                attached = Some(s.clone());
            }
            items.push(Item::Loaded(t));
        } else if let Ok(p) = obj.extract::<PathBuf>() {
            items.push(Item::Path(p));
        } else {
            return Err(PyTypeError::new_err(format!(
                "trials must be paths or gaitcal.Trial, not {}",
                obj.get_type().name()?
            )));
        }
    }
    let sensor = sensor_arg(py, kw.value("sensor")?.as_ref())?
        .or(attached)
        .unwrap_or_default();
    let defaults = FitOptions::default();
    let options = FitOptions {
        target: Some(
            Target::new(height, distance, kw.get("zero_velocity")?.unwrap_or(false)).py(py)?,
        ),
        rates_hz: kw.get("rates")?.unwrap_or_default(),
        bracket: kw.get("bracket")?,
        stop_at_error_m: kw.get("stop_at_error")?,
        min_converged: kw.count("min_converged")?,
        drift: kw.named(py, "drift")?.unwrap_or(defaults.drift),
        prepare: crate::trial::prepare_options(py, &kw)?,
        // Python callers parallelise across calls, and the fit releases the GIL.
        jobs: match kw.value("jobs")? {
            Some(_) => kw.count("jobs")?,
            None if kw.has("jobs")? => None,
            None => Some(1),
        },
        ..defaults
    };
    let source = Items {
        items,
        read: ReadOptions {
            rate_hz: kw.get("rate_hz")?,
        },
    };
    let strict = kw.get("strict")?.unwrap_or(true);
    let report = py
        .detach(|| gaitcal::fit::fit(&source, &sensor, &options))
        .py(py)?;
    warn_all(py, &report.warning_lines())?;
    if strict && let Err(e) = report.ensure_converged() {
        let report = Py::new(py, PyFitReport { inner: report })?.into_any();
        return Err(fit_failed(py, e, report));
    }
    Ok(PyFitReport { inner: report })
}
