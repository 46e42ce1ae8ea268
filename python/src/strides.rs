//! The stride pipeline of six-axis recordings: `reconstruct_strides` and `fit_recording`, each
//! one core call ([`gaitcal::stairs::climb_recording`], [`gaitcal::strides::calibrate_recording`]),
//! and their reports, `StairsReport` and `RecordingFitReport`.

use std::path::PathBuf;

use gaitcal::stairs::{RecordingStairsReport, StairGeometry, climb_recording};
use gaitcal::strides::{
    RecordingFit, RecordingFitOptions, WindowTarget, calibrate_recording, read_targets,
    target_of_fields,
};
use gaitcal::study::ImuFile;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::to_dict;
use crate::errors::{IntoPy, ParameterError, fit_failed, warn_all};
use crate::keywords::{Keywords, OptionsClass};
use crate::options::{PyFitOptions, PyGaitOptions, PyRecordingSource, PyStreamOptions};
use crate::recording::PyRecording;

/// What a `sensor=` file (gaitcal.imu6.v1 or v2) makes of a recording: the recording through
/// its Ferraris part, and the sensitivity and axes to reconstruct at (its in-use S, else the
/// ones given, else 1 on the pitch axis).
struct InUse {
    recording: gaitcal::recording::Recording,
    sensitivity: f64,
    axes: gaitcal::strides::ScaledAxes,
    source: Option<String>,
}

impl InUse {
    fn of(
        py: Python<'_>,
        recording: &PyRecording,
        sensor: Option<PathBuf>,
        sensitivity: Option<f64>,
        axes: Option<gaitcal::strides::ScaledAxes>,
    ) -> PyResult<Self> {
        let rec = &recording.inner;
        py.detach(|| -> gaitcal::Result<Self> {
            let file = sensor.map(|p| ImuFile::read(&p)).transpose()?;
            let (sensitivity, axes) = ImuFile::sensitivity(file.as_ref(), sensitivity, axes)?;
            let recording = match &file {
                Some(f) => f.apply(rec, recording.columns.as_deref())?,
                None => rec.clone(),
            };
            Ok(Self {
                recording,
                sensitivity,
                axes,
                source: file.and_then(|f| f.in_use).map(|u| u.source()),
            })
        })
        .py(py)
    }
}

/// Reconstructs a recording stride by stride at `sensitivity` (recorded/true rate, default 1;
/// or the in-use S of a `sensor=` file, gaitcal.imu6.v2, on its axes), in 3-D and in the
/// sagittal plane: a dict with the strides and both totals, the accelerometer check in
/// stance and, with `correct_accel`, the in-use accelerometer correction applied first (the
/// CLI's `gaitcal stairs --json`). `method="ekf"` reconstructs the 3-D strides by the ZUPT
/// smoother instead of the 3-D strapdown (`"3d"`). `impact_step=False` removes each 3-D stride's velocity error
/// as the paper's ramp alone, without the step at the impacts (docs/method.md). Stances come
/// from `detector="shoe"` (SHOE, resting where the gyroscope norm is under `stance_dps`, 30) or
/// `"gyro"` (stances where it is under `stance_dps` over 0.05 s), with the brief stances the
/// gait's rhythm finds in a swing too long for one stride (`rhythm=False`: the detector's own
/// only). The dict holds every stance's interval, each stride's temporal parameters and the
/// `gait` summary. Every warning is also issued through `warnings.warn` as a `GaitcalWarning`.
#[pyfunction]
#[pyo3(signature = (recording, sensitivity = None, **kwargs))]
pub fn reconstruct_strides(
    py: Python<'_>,
    recording: &PyRecording,
    sensitivity: Option<f64>,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyStairsReport> {
    let gait = PyGaitOptions::keywords_except(&["allow_missed_stances"]);
    let own = ["sensor", "rise_m", "risers", "correct_accel", "method"];
    let kw = Keywords::new("reconstruct_strides", kwargs, &[&own, &gait])?;
    let gait = PyGaitOptions::of_call(py, &kw)?;
    let in_use = InUse::of(
        py,
        recording,
        kw.get("sensor")?,
        sensitivity,
        gait.axes_given(),
    )?;
    let mut options = gait.core();
    options.scaled_axes = in_use.axes;
    let sensitivity = in_use.sensitivity;
    let geometry = match (kw.get("rise_m")?, kw.count("risers")?) {
        (Some(rise_m), Some(risers)) => Some(StairGeometry::Risers { rise_m, risers }),
        (None, None) => None,
        _ => return Err(ParameterError::new_err("give rise_m and risers together")),
    };
    let correct_accel = kw.get("correct_accel")?.unwrap_or(false);
    let method = kw.named(py, "method")?.unwrap_or_default();
    let rec = &in_use.recording;
    let mut report = py
        .detach(|| {
            let geometry = geometry.as_ref();
            climb_recording(rec, &options, sensitivity, geometry, correct_accel, method)
        })
        .py(py)?;
    report.sensitivity_source = in_use.source;
    warn_all(py, &report.warnings)?;
    Ok(PyStairsReport { inner: report })
}

/// Targets from a path (a targets file), a list of dicts with start_s, end_s and dx_m and/or
/// dz_m (and, optionally, horizontal), or a pandas DataFrame with those columns.
pub(crate) fn targets_arg(
    py: Python<'_>,
    targets: Option<&Bound<'_, PyAny>>,
) -> PyResult<Vec<WindowTarget>> {
    let Some(t) = targets else {
        return Ok(Vec::new());
    };
    if let Ok(p) = t.extract::<PathBuf>() {
        return py.detach(|| read_targets(&p)).py(py);
    }
    // A DataFrame's rows, as dicts.
    let frame = t.hasattr("columns")? && t.hasattr("to_dict")?;
    let rows = match frame {
        true => t.call_method1("to_dict", ("records",))?,
        false => t.clone(),
    };
    let mut list = Vec::new();
    for (k, row) in rows.try_iter()?.enumerate() {
        let row = row?;
        let d = row.cast::<PyDict>().map_err(|_| {
            PyTypeError::new_err(format!(
                "target {k}: a dict with start_s, end_s and dx_m and/or dz_m, not {}",
                row.get_type()
                    .name()
                    .map(|n| n.to_string())
                    .unwrap_or_default()
            ))
        })?;
        let fields: Vec<String> = d.keys().extract()?;
        let mut numbers = std::collections::HashMap::new();
        for key in ["start_s", "end_s", "dx_m", "dz_m"] {
            if let Some(v) = d.get_item(key)?.filter(|v| !v.is_none()) {
                let x: f64 = v.extract().map_err(|e: PyErr| {
                    PyTypeError::new_err(format!("target {k}, {key}: {}", e.value(py)))
                })?;
                // A DataFrame's empty cell is NaN: not known, as None in a dict.
                if !(frame && x.is_nan() && matches!(key, "dx_m" | "dz_m")) {
                    numbers.insert(key, x);
                }
            }
        }
        let horizontal: Option<String> = match d.get_item("horizontal")? {
            Some(h) if !h.is_none() => Some(h.extract()?),
            _ => None,
        };
        let t = target_of_fields(
            k,
            &fields,
            |key| numbers.get(key).copied(),
            horizontal.as_deref(),
        );
        list.push(t.py(py)?);
    }
    Ok(list)
}

/// The in-use fit of one recording: the sensitivity (recorded/true rate) minimising the squared
/// error of every known displacement. With `sensor=` (a gaitcal.imu6.v2 file from
/// `StudyReport.write_sensor`) the dict's `in_use` gives the targets' error at the saved S. `targets` is a targets-file path or a list of dicts with
/// start_s, end_s and dx_m (the straight-line horizontal distance between the window's ends)
/// and/or dz_m; `total_height` (negative for a descent) / `total_distance` (the distance walked,
/// summed over strides) add one target over the whole recording. `method` is "3d", "2d" or "ekf"; `axes` the gyroscope
/// axes S scales; `bracket` is (lo, hi), by default (0.8, 1.2). The dict has `sensitivity_se` and `sensitivity_ci95` (from the targets'
/// scatter) besides the slope and the errors; `detector`, `stance_dps`, `rhythm` and
/// `impact_step` as for `reconstruct_strides`. A target across a stride that lasts about twice
/// its neighbours (a stance missed there) raises `ParameterError` unless
/// `allow_missed_stances=True`. A fit
/// that did not converge (or whose targets no S reaches) raises `FitError`, the dict attached as
/// `report`; `strict=False` returns the dict instead. Every warning is also issued through
/// `warnings.warn` as a `GaitcalWarning`.
#[pyfunction]
#[pyo3(signature = (recording, targets = None, **kwargs))]
pub fn fit_recording<'py>(
    py: Python<'py>,
    recording: &PyRecording,
    targets: Option<&Bound<'py, PyAny>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<PyRecordingFitReport> {
    let kw = Keywords::new(
        "fit_recording",
        kwargs,
        &[
            FIT_KEYWORDS,
            &PyFitOptions::keywords_except(&[]),
            &PyGaitOptions::keywords_except(&[]),
        ],
    )?;
    let (in_use, options) = recording_fit_setup(py, recording, &kw)?;
    let list = targets_arg(py, targets)?;
    let rec = &in_use.recording;
    let mut fit = py
        .detach(|| calibrate_recording(rec, &list, &options))
        .py(py)?;
    if let Some(c) = &mut fit.in_use {
        c.source = in_use.source;
    }
    fit_report(py, fit, kw.get("strict")?.unwrap_or(true))
}

/// The decimation study of a recording (the CLI's `gaitcal fit REC --rates …`): the in-use fit
/// at each of `rates` (Hz), each rate reached by a zero-phase low-pass at 0.4 × the rate and
/// keeping every q-th sample (q a whole factor within 5 %), with S, its interval, the targets'
/// error and the time at each: what a lower rate costs. Keywords as for `fit_recording`. A
/// dict (`gaitcal.recording-rates.v1`); a rate whose fit did not converge raises `FitError`
/// with the dict as `report` (`strict=False` returns it).
#[pyfunction]
#[pyo3(signature = (recording, targets, rates, **kwargs))]
pub fn fit_recording_rates<'py>(
    py: Python<'py>,
    recording: &PyRecording,
    targets: Option<&Bound<'py, PyAny>>,
    rates: Vec<f64>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let kw = Keywords::new(
        "fit_recording_rates",
        kwargs,
        &[
            FIT_KEYWORDS,
            &PyFitOptions::keywords_except(&[]),
            &PyGaitOptions::keywords_except(&[]),
        ],
    )?;
    let (in_use, options) = recording_fit_setup(py, recording, &kw)?;
    let list = targets_arg(py, targets)?;
    let rec = &in_use.recording;
    let r = py
        .detach(|| gaitcal::strides::fit_at_rates(rec, &list, &options, &rates))
        .py(py)?;
    for at in &r.rates {
        let lines: Vec<String> = at
            .warnings
            .iter()
            .map(|w| format!("at {:.1} Hz: {w}", at.rate_hz))
            .collect();
        warn_all(py, &lines)?;
    }
    let d = to_dict(py, &r)?;
    if kw.get("strict")?.unwrap_or(true)
        && let Err(e) = r.ensure_converged()
    {
        return Err(fit_failed(py, e, d.unbind()));
    }
    Ok(d)
}

/// The keywords of a recording's fit, besides the fit's and the gait's options.
const FIT_KEYWORDS: &[&str] = &["sensor", "strict"];

/// A recording's fit from a call's keywords: the recording through a `sensor=` file, and the
/// options (gait, method, bracket, totals, the in-use S to check).
fn recording_fit_setup(
    py: Python<'_>,
    recording: &PyRecording,
    kw: &Keywords<'_>,
) -> PyResult<(InUse, RecordingFitOptions)> {
    let gait = PyGaitOptions::of_call(py, kw)?;
    let in_use = InUse::of(py, recording, kw.get("sensor")?, None, gait.axes_given())?;
    let mut options = RecordingFitOptions {
        in_use_sensitivity: in_use.source.is_some().then_some(in_use.sensitivity),
        ..PyFitOptions::of_call(py, kw)?.over(gait.core())
    };
    options.gait.scaled_axes = in_use.axes;
    Ok((in_use, options))
}

/// A recording's fit as its report, its warnings issued; with `strict`, a fit that did not
/// converge raises `FitError` carrying the report.
fn fit_report(py: Python<'_>, fit: RecordingFit, strict: bool) -> PyResult<PyRecordingFitReport> {
    warn_all(py, &fit.warnings)?;
    if strict && let Err(e) = fit.ensure_converged() {
        let report = Py::new(py, PyRecordingFitReport { inner: fit })?.into_any();
        return Err(fit_failed(py, e, report));
    }
    Ok(PyRecordingFitReport { inner: fit })
}

/// The in-use fit of a six-axis recording too long to read whole, read `chunk_samples` at a time
/// (524,288 by default) and fitted over `targets` (a targets file or a list of dicts): the fit
/// of `fit_recording(read_recording(path, ...), targets)`, keeping only the strides the targets
/// cover (the CLI's `gaitcal fit REC --targets T --stream`). Whole-recording totals are refused.
#[pyfunction]
#[pyo3(signature = (path, targets, **kwargs))]
pub fn stream_fit<'py>(
    py: Python<'py>,
    path: PathBuf,
    targets: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<PyRecordingFitReport> {
    let kw = Keywords::new(
        "stream_fit",
        kwargs,
        &[
            &["strict"],
            &PyStreamOptions::keywords_except(&[]),
            &PyRecordingSource::keywords_except(&[]),
            &PyFitOptions::keywords_except(&["total_height", "total_distance"]),
            &PyGaitOptions::keywords_except(&[]),
        ],
    )?;
    let source = PyRecordingSource::of_call(py, &kw)?.core();
    let m = source.column_map().py(py)?;
    let options = PyFitOptions::of_call(py, &kw)?.over(PyGaitOptions::of_call(py, &kw)?.core());
    let list = targets_arg(py, Some(targets))?;
    let chunk = PyStreamOptions::of_call(py, &kw)?.chunk();
    let rate_hz = source.rate_hz;
    let fit = py
        .detach(|| gaitcal::strides::stream_fit(&path, &m, rate_hz, &list, &options, chunk))
        .py(py)?;
    fit_report(py, fit, kw.get("strict")?.unwrap_or(true))
}

/// The in-use fit of one recording, gaitcal.recording_fit.v1.
#[pyclass(module = "gaitcal", name = "RecordingFitReport", frozen)]
pub(crate) struct PyRecordingFitReport {
    inner: RecordingFit,
}

#[pymethods]
impl PyRecordingFitReport {
    /// The report as a dict: equal to `gaitcal fit REC --json`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_dict(py, &self.inner)
    }
    /// The sensitivity (recorded/true rate).
    #[getter]
    fn sensitivity(&self) -> f64 {
        self.inner.sensitivity
    }
    /// The search status: converged, on_boundary, unreachable, ….
    #[getter]
    fn status(&self) -> String {
        self.inner.status.to_string()
    }
    /// True when the fit found what was asked.
    #[getter]
    fn converged(&self) -> bool {
        self.inner.ensure_converged().is_ok()
    }
    /// The standard error of S from the targets' scatter, when there is one.
    #[getter]
    fn sensitivity_se(&self) -> Option<f64> {
        self.inner.sensitivity_se
    }
    /// The 95 % interval of S, when there is one.
    #[getter]
    fn sensitivity_ci95(&self) -> Option<(f64, f64)> {
        self.inner.sensitivity_ci95.map(|[a, b]| (a, b))
    }
    /// d(Σ known displacement)/dS at the solution (m per unit).
    #[getter]
    fn slope_m_per_unit(&self) -> f64 {
        self.inner.slope_m_per_unit
    }
    /// Every warning (each also issued through `warnings.warn` as a `GaitcalWarning`).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        let lines = &self.inner.warnings;
        lines.iter().map(|w| crate::errors::render(w)).collect()
    }
    /// One row per target (`target_index` from 0, then its window, strides, known and estimated
    /// displacements, errors) as a pandas DataFrame.
    fn targets_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self
            .inner
            .targets
            .iter()
            .enumerate()
            .map(|(k, t)| crate::frames::with_key("target_index", k.into(), t, &[]))
            .collect::<PyResult<Vec<_>>>()?;
        crate::frames::frame(py, &rows, crate::frames::keep_all)
    }
    /// Raises FitError unless `converged`.
    fn raise_for_status(&self, py: Python<'_>) -> PyResult<()> {
        self.inner.ensure_converged().py(py)
    }
    fn __repr__(&self) -> String {
        format!(
            "RecordingFitReport(S = {:.4}, {}, {} targets)",
            self.inner.sensitivity,
            self.inner.status,
            self.inner.targets.len()
        )
    }
}

/// A recording reconstructed stride by stride, gaitcal.recording_stairs.v1.
#[pyclass(module = "gaitcal", name = "StairsReport", frozen)]
pub(crate) struct PyStairsReport {
    inner: RecordingStairsReport,
}

#[pymethods]
impl PyStairsReport {
    /// The report as a dict: equal to `gaitcal stairs REC --json`.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_dict(py, &self.inner)
    }
    /// The 3-D vertical displacement over the recording (m).
    #[getter]
    fn vertical_m(&self) -> f64 {
        self.inner.spatial.vertical_m
    }
    /// The 3-D horizontal path (m).
    #[getter]
    fn horizontal_m(&self) -> f64 {
        self.inner.spatial.horizontal_m
    }
    /// The stances found.
    #[getter]
    fn stances(&self) -> usize {
        self.inner.stances
    }
    /// Every warning (each also issued through `warnings.warn` as a `GaitcalWarning`).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        let lines = &self.inner.warnings;
        lines.iter().map(|w| crate::errors::render(w)).collect()
    }
    /// One row per stride (3-D, with the sagittal figures as `sagittal_dx_m`, `sagittal_dz_m`)
    /// as a pandas DataFrame.
    fn strides_frame<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let rows = self
            .inner
            .spatial
            .strides
            .iter()
            .zip(&self.inner.sagittal.strides)
            .enumerate()
            .map(|(k, (s3, s2))| {
                let extra = [("sagittal_dx_m", s2.dx_m), ("sagittal_dz_m", s2.dz_m)];
                crate::frames::with_key("stride", (k + 1).into(), s3, &extra)
            })
            .collect::<PyResult<Vec<_>>>()?;
        crate::frames::frame(py, &rows, crate::frames::keep_all)
    }
    fn __repr__(&self) -> String {
        format!(
            "StairsReport({} strides, vertical {:.3} m, horizontal {:.3} m)",
            self.inner.spatial.strides.len(),
            self.inner.spatial.vertical_m,
            self.inner.spatial.horizontal_m
        )
    }
}
