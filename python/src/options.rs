//! The options classes, each a frozen object over one of the core's options structs:
//! `gaitcal.GaitOptions` (the stride pipeline), `gaitcal.RecordingSource` (how a file's columns
//! and rate are read), `gaitcal.FitOptions` (a recording's fit) and `gaitcal.StreamOptions`
//! (a recording read in chunks). A function takes each as one keyword argument (`options=`,
//! `source=`, `fit_options=`, `stream_options=`) and its fields as keyword arguments over it.
//!
//! Every default is the core's ([`GaitOptions::default`], [`RecordingSource::default`],
//! [`RecordingFitOptions::default`], [`StreamOptions::default`]): a keyword not given keeps the
//! object's value, and the object keeps the core's.

use gaitcal::recording::{ColumnMap, Format, RecordingSource};
use gaitcal::strapdown::Drift;
use gaitcal::strides::{
    GaitOptions, Method, RecordingFitOptions, ScaledAxes, StanceConfig, StreamOptions,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPy;
use crate::keywords::{Keywords, OptionsClass, options_class};

/// The stride pipeline's options (`reconstruct_strides`, `fit_recording`, `stream_strides`,
/// `stream_fit`, `fit_study`, `compare` and `gaitcal.dask` take them as `options=`, or field by
/// field as keyword arguments): frozen, compared by value, and picklable, so that one object
/// travels to a cluster's workers.
#[pyclass(module = "gaitcal", name = "GaitOptions", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyGaitOptions {
    cutoff_hz: Option<f64>,
    stance_dps: Option<f64>,
    detector: StanceConfig,
    /// None: a `sensor=` file's axes, else the pitch axis.
    axes: Option<ScaledAxes>,
    tilt_correction: bool,
    impact_step: bool,
    drift: Drift,
    rhythm: bool,
    allow_missed_stances: bool,
    g0: f64,
}

impl Default for PyGaitOptions {
    fn default() -> Self {
        let core = GaitOptions::default();
        Self {
            cutoff_hz: core.cutoff_hz,
            stance_dps: None,
            detector: core.stance,
            axes: None,
            tilt_correction: core.tilt_correction,
            impact_step: core.impact_step,
            drift: core.drift,
            rhythm: core.stance.rhythm,
            allow_missed_stances: core.allow_missed_stances,
            g0: core.g0,
        }
    }
}

impl OptionsClass for PyGaitOptions {
    const NAME: &'static str = "GaitOptions";
    const ARGUMENT: &'static str = "options";
    const KEYWORDS: &'static [&'static str] = Self::FIELDS;

    fn set(&mut self, py: Python<'_>, kw: &Keywords<'_>) -> PyResult<()> {
        // The optional fields: given, even as None, they replace the base's.
        if kw.has("cutoff_hz")? {
            self.cutoff_hz = kw.get("cutoff_hz")?;
        }
        if kw.has("stance_dps")? {
            self.stance_dps = kw.get("stance_dps")?;
        }
        if kw.has("axes")? {
            self.axes = kw.named(py, "axes")?;
        }
        if let Some(v) = kw.named(py, "detector")? {
            self.detector = v;
        }
        if let Some(v) = kw.named(py, "drift")? {
            self.drift = v;
        }
        for (key, field) in [
            ("tilt_correction", &mut self.tilt_correction),
            ("impact_step", &mut self.impact_step),
            ("rhythm", &mut self.rhythm),
            ("allow_missed_stances", &mut self.allow_missed_stances),
        ] {
            if let Some(v) = kw.get(key)? {
                *field = v;
            }
        }
        if let Some(v) = kw.get("g0")? {
            self.g0 = v;
        }
        self.core().validate().py(py)
    }

    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("cutoff_hz", self.cutoff_hz)?;
        d.set_item("stance_dps", self.stance_dps)?;
        d.set_item("detector", self.detector.detector.to_string())?;
        d.set_item("axes", self.axes.map(|a| a.to_string()))?;
        d.set_item("tilt_correction", self.tilt_correction)?;
        d.set_item("impact_step", self.impact_step)?;
        d.set_item("drift", self.drift.to_string())?;
        d.set_item("rhythm", self.rhythm)?;
        d.set_item("allow_missed_stances", self.allow_missed_stances)?;
        d.set_item("g0", self.g0)?;
        Ok(d)
    }
}

impl PyGaitOptions {
    /// The core's options: the one rule by which these fields become the pipeline's.
    pub(crate) fn core(&self) -> GaitOptions {
        GaitOptions {
            cutoff_hz: self.cutoff_hz,
            stance: self.detector.with(self.stance_dps, self.rhythm),
            allow_missed_stances: self.allow_missed_stances,
            scaled_axes: self.axes.unwrap_or_default(),
            tilt_correction: self.tilt_correction,
            impact_step: self.impact_step,
            drift: self.drift,
            g0: self.g0,
            ..GaitOptions::default()
        }
    }

    /// The axes given, None when left to a sensor file (or the pitch axis).
    pub(crate) fn axes_given(&self) -> Option<ScaledAxes> {
        self.axes
    }
}

options_class!(PyGaitOptions: cutoff_hz, stance_dps, detector, axes, tilt_correction,
    impact_step, drift, rhythm, allow_missed_stances, g0);

/// How a six-axis recording's file is read (`read_recording`, `stream_strides`, `stream_fit`
/// and `fit_study` take it as `source=`, or field by field): `format` (None: the project's
/// schema; for a study, each row's own), `map` entries (QUANTITY=COLUMN[:UNIT[:SCALE]]) over
/// the format's, `header_rows` (None: the format's) and `rate_hz`, which replaces the time
/// column.
#[pyclass(module = "gaitcal", name = "RecordingSource", frozen, eq)]
#[derive(Clone, PartialEq, Default)]
pub(crate) struct PyRecordingSource {
    format: Option<Format>,
    map: Vec<String>,
    header_rows: Option<usize>,
    rate_hz: Option<f64>,
}

impl OptionsClass for PyRecordingSource {
    const NAME: &'static str = "RecordingSource";
    const ARGUMENT: &'static str = "source";
    const KEYWORDS: &'static [&'static str] = Self::FIELDS;

    fn set(&mut self, py: Python<'_>, kw: &Keywords<'_>) -> PyResult<()> {
        if kw.has("format")? {
            self.format = kw.named(py, "format")?;
        }
        if kw.has("map")? {
            self.map = kw.get("map")?.unwrap_or_default();
        }
        if kw.has("header_rows")? {
            self.header_rows = kw.count("header_rows")?;
        }
        if kw.has("rate_hz")? {
            self.rate_hz = kw.get("rate_hz")?;
        }
        self.core().column_map().py(py).map(|_| ())
    }

    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("format", self.format.map(|f| f.to_string()))?;
        d.set_item("map", self.map.clone())?;
        d.set_item("header_rows", self.header_rows)?;
        d.set_item("rate_hz", self.rate_hz)?;
        Ok(d)
    }
}

impl PyRecordingSource {
    /// The core's source: the format given, else the core's default format.
    pub(crate) fn core(&self) -> RecordingSource {
        RecordingSource {
            format: Some(self.format.unwrap_or_default()),
            maps: self.map.clone(),
            header_rows: self.header_rows,
            rate_hz: self.rate_hz,
        }
    }

    /// The column map of a study's rows that name no format, when a format or a map was given.
    pub(crate) fn study_map(&self, py: Python<'_>) -> PyResult<Option<ColumnMap>> {
        match self.format.is_some() || !self.map.is_empty() || self.header_rows.is_some() {
            true => self.core().column_map().py(py).map(Some),
            false => Ok(None),
        }
    }

    /// The rate given, None for the file's time column.
    pub(crate) fn rate_given(&self) -> Option<f64> {
        self.rate_hz
    }
}

options_class!(PyRecordingSource: format, map, header_rows, rate_hz);

/// A recording's fit (`fit_recording`, `fit_recording_rates`, `stream_fit` and `fit_study` take
/// it as `fit_options=`, or field by field): `method` ("3d", "2d" or "ekf"), `bracket` (lo, hi)
/// of S, and the whole-recording targets `total_height` and `total_distance` (m), added to the
/// targets given (a recording read whole only).
#[pyclass(module = "gaitcal", name = "FitOptions", frozen, eq)]
#[derive(Clone, PartialEq)]
pub(crate) struct PyFitOptions {
    method: Method,
    bracket: (f64, f64),
    total_height: Option<f64>,
    total_distance: Option<f64>,
}

impl Default for PyFitOptions {
    fn default() -> Self {
        let core = RecordingFitOptions::default();
        Self {
            method: core.method,
            bracket: core.bracket,
            total_height: core.total_height_m,
            total_distance: core.total_distance_m,
        }
    }
}

impl OptionsClass for PyFitOptions {
    const NAME: &'static str = "FitOptions";
    const ARGUMENT: &'static str = "fit_options";
    const KEYWORDS: &'static [&'static str] = Self::FIELDS;

    fn set(&mut self, py: Python<'_>, kw: &Keywords<'_>) -> PyResult<()> {
        if let Some(v) = kw.named(py, "method")? {
            self.method = v;
        }
        if let Some(v) = kw.get("bracket")? {
            self.bracket = v;
        }
        if kw.has("total_height")? {
            self.total_height = kw.get("total_height")?;
        }
        if kw.has("total_distance")? {
            self.total_distance = kw.get("total_distance")?;
        }
        self.over(GaitOptions::default()).validate().py(py)
    }

    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("method", self.method.to_string())?;
        d.set_item("bracket", self.bracket)?;
        d.set_item("total_height", self.total_height)?;
        d.set_item("total_distance", self.total_distance)?;
        Ok(d)
    }
}

impl PyFitOptions {
    /// The core's options of a fit through the stride pipeline `gait`.
    pub(crate) fn over(&self, gait: GaitOptions) -> RecordingFitOptions {
        RecordingFitOptions {
            gait,
            method: self.method,
            bracket: self.bracket,
            total_height_m: self.total_height,
            total_distance_m: self.total_distance,
            ..RecordingFitOptions::default()
        }
    }
}

options_class!(PyFitOptions: method, bracket, total_height, total_distance);

/// How a recording too long to read whole is read (`stream_strides` and `stream_fit` take it
/// as `stream_options=`, or its field as a keyword): `chunk_samples` at a time.
#[pyclass(module = "gaitcal", name = "StreamOptions", frozen, eq)]
#[derive(Clone, PartialEq, Default)]
pub(crate) struct PyStreamOptions {
    core: StreamOptions,
}

impl OptionsClass for PyStreamOptions {
    const NAME: &'static str = "StreamOptions";
    const ARGUMENT: &'static str = "stream_options";
    const KEYWORDS: &'static [&'static str] = Self::FIELDS;

    fn set(&mut self, py: Python<'_>, kw: &Keywords<'_>) -> PyResult<()> {
        if let Some(v) = kw.count("chunk_samples")? {
            self.core.chunk_samples = v;
        }
        self.core.validate().py(py)
    }

    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("chunk_samples", self.core.chunk_samples)?;
        Ok(d)
    }
}

impl PyStreamOptions {
    /// The samples read at a time.
    pub(crate) fn chunk(&self) -> usize {
        self.core.chunk_samples
    }
}

options_class!(PyStreamOptions: chunk_samples);
