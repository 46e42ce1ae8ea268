//! `gaitcal.GaitOptions`, the stride pipeline's options as one frozen object, and [`Keywords`]:
//! the keyword arguments of the recording functions, each of which takes a `GaitOptions` as
//! `options=` and its fields as keyword arguments (sugar over it, as tokenizers' `Truncation`
//! over `enable_truncation`'s keywords).
//!
//! Every default is the core's ([`gaitcal::strides::GaitOptions::default`]): a keyword not given
//! keeps the `options=` object's value, and that object keeps the core's.

use gaitcal::strapdown::Drift;
use gaitcal::strides::{GaitOptions, ScaledAxes, StanceConfig};
use pyo3::conversion::FromPyObjectOwned;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::parse;
use crate::errors::IntoPy;

/// The keyword arguments one function was called with, each checked against the names it takes.
pub(crate) struct Keywords<'py> {
    function: &'static str,
    given: Option<Bound<'py, PyDict>>,
}

impl<'py> Keywords<'py> {
    /// `function`'s keyword arguments; a name outside `accepted` is refused as Python refuses an
    /// unexpected keyword argument (`TypeError`), with the names there are.
    pub(crate) fn new(
        function: &'static str,
        given: Option<&Bound<'py, PyDict>>,
        accepted: &[&[&str]],
    ) -> PyResult<Self> {
        if let Some(d) = given {
            for key in d.keys() {
                let key: String = key.extract()?;
                if !accepted.iter().any(|names| names.contains(&key.as_str())) {
                    let names: Vec<&str> = accepted.concat();
                    return Err(PyTypeError::new_err(format!(
                        "{function}() got an unexpected keyword argument '{key}': it takes {}",
                        names.join(", ")
                    )));
                }
            }
        }
        Ok(Self {
            function,
            given: given.cloned(),
        })
    }

    /// The value given for `key`, None when it was not given or given as None.
    pub(crate) fn value(&self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        match &self.given {
            Some(d) => Ok(d.get_item(key)?.filter(|v| !v.is_none())),
            None => Ok(None),
        }
    }

    /// The value given for `key` as a `T`; a value of the wrong type names the argument.
    pub(crate) fn get<T: FromPyObjectOwned<'py>>(&self, key: &str) -> PyResult<Option<T>> {
        self.value(key)?
            .map(|v| v.extract::<T>().map_err(|e| self.wrong(key, e.into())))
            .transpose()
    }

    /// Whether `key` was given at all, None included: a field that None sets (`replace`).
    pub(crate) fn has(&self, key: &str) -> PyResult<bool> {
        match &self.given {
            Some(d) => d.contains(key),
            None => Ok(false),
        }
    }

    /// A count (an int, numpy's too), None when not given.
    pub(crate) fn count(&self, key: &str) -> PyResult<Option<usize>> {
        self.value(key)?
            .map(|v| crate::arrays::count(&v).map_err(|e| self.wrong(key, e)))
            .transpose()
    }

    /// A named option's value (`method="ekf"`), parsed by the core's `FromStr`.
    pub(crate) fn named<T: std::str::FromStr<Err = gaitcal::Error>>(
        &self,
        py: Python<'_>,
        key: &str,
    ) -> PyResult<Option<T>> {
        self.get::<String>(key)?.map(|s| parse(py, &s)).transpose()
    }

    /// A value's error naming the argument: a `TypeError` for a value of the wrong type, the
    /// value's own error (a `ParameterError` for a negative count) otherwise.
    fn wrong(&self, key: &str, e: PyErr) -> PyErr {
        Python::attach(|py| {
            if e.is_instance_of::<PyTypeError>(py) {
                PyTypeError::new_err(format!(
                    "{}() argument '{key}': {}",
                    self.function,
                    e.value(py)
                ))
            } else {
                e
            }
        })
    }
}

/// The stride pipeline's options (`reconstruct_strides`, `fit_recording`, `stream_strides`,
/// `stream_fit`, `fit_study` and `gaitcal.dask` take them as `options=`, or field by field as
/// keyword arguments): frozen, compared by value, and picklable, so that one object travels to
/// a cluster's workers.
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

impl PyGaitOptions {
    /// The keyword arguments that are this object's fields.
    pub(crate) const KEYWORDS: &'static [&'static str] = &[
        "cutoff_hz",
        "stance_dps",
        "detector",
        "axes",
        "tilt_correction",
        "impact_step",
        "drift",
        "rhythm",
        "allow_missed_stances",
        "g0",
    ];

    /// `options=` (or the defaults) with the fields given as keyword arguments replaced,
    /// checked as the core checks them.
    pub(crate) fn from_keywords(
        py: Python<'_>,
        kw: &Keywords<'_>,
        base: Option<&Self>,
    ) -> PyResult<Self> {
        let mut o = base.cloned().unwrap_or_default();
        // The optional fields: given, even as None, they replace the base's.
        if kw.has("cutoff_hz")? {
            o.cutoff_hz = kw.get("cutoff_hz")?;
        }
        if kw.has("stance_dps")? {
            o.stance_dps = kw.get("stance_dps")?;
        }
        if kw.has("axes")? {
            o.axes = kw.named(py, "axes")?;
        }
        if let Some(v) = kw.named(py, "detector")? {
            o.detector = v;
        }
        if let Some(v) = kw.named(py, "drift")? {
            o.drift = v;
        }
        for (key, field) in [
            ("tilt_correction", &mut o.tilt_correction),
            ("impact_step", &mut o.impact_step),
            ("rhythm", &mut o.rhythm),
            ("allow_missed_stances", &mut o.allow_missed_stances),
        ] {
            if let Some(v) = kw.get(key)? {
                *field = v;
            }
        }
        if let Some(v) = kw.get("g0")? {
            o.g0 = v;
        }
        o.core().validate().py(py)?;
        Ok(o)
    }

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
    pub(crate) fn axes(&self) -> Option<ScaledAxes> {
        self.axes
    }

    /// The gait options of a call: its `options=` (a `GaitOptions`) with the fields given as
    /// keyword arguments over it.
    pub(crate) fn of_call(py: Python<'_>, kw: &Keywords<'_>) -> PyResult<Self> {
        let base = match kw.value("options")? {
            Some(o) => Some(o.cast::<Self>().map(|b| b.get().clone()).map_err(|_| {
                PyTypeError::new_err(format!(
                    "{}() argument 'options': a gaitcal.GaitOptions, not {}",
                    kw.function,
                    o.get_type()
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_default()
                ))
            })?),
            None => None,
        };
        Self::from_keywords(py, kw, base.as_ref())
    }

    /// The gait keywords without those named: what a function takes that some fields do not
    /// apply to.
    pub(crate) fn keywords_except(skip: &[&str]) -> Vec<&'static str> {
        let mut names = vec!["options"];
        names.extend(Self::KEYWORDS.iter().filter(|k| !skip.contains(k)));
        names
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

#[pymethods]
impl PyGaitOptions {
    /// The options, every field keyword-only: `cutoff_hz` (a low-pass of all six channels, Hz;
    /// None for none), `stance_dps` (the detector's gyroscope threshold, deg/s), `detector`
    /// ("shoe" or "gyro"), `axes` ("pitch" or "all"; None: a sensor file's, else the pitch
    /// axis), `tilt_correction`, `impact_step`, `drift` ("linear" or "none"), `rhythm`,
    /// `allow_missed_stances` and `g0` (m/s²). A field not given has the core's default.
    #[new]
    #[pyo3(signature = (**fields))]
    fn new(py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let kw = Keywords::new("GaitOptions", fields, &[Self::KEYWORDS])?;
        Self::from_keywords(py, &kw, None)
    }

    /// The names of the fields (the keyword arguments that the recording functions take for
    /// them).
    #[classattr]
    fn keywords() -> Vec<&'static str> {
        Self::KEYWORDS.to_vec()
    }

    /// A copy with the fields given replaced.
    #[pyo3(signature = (**fields))]
    fn replace(&self, py: Python<'_>, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let kw = Keywords::new("replace", fields, &[Self::KEYWORDS])?;
        Self::from_keywords(py, &kw, Some(self))
    }

    /// The fields as a dict (what `GaitOptions(**d)` takes back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.fields(py)
    }

    #[getter]
    fn cutoff_hz(&self) -> Option<f64> {
        self.cutoff_hz
    }
    #[getter]
    fn stance_dps(&self) -> Option<f64> {
        self.stance_dps
    }
    #[getter]
    fn detector(&self) -> String {
        self.detector.detector.to_string()
    }
    #[getter(axes)]
    fn axes_name(&self) -> Option<String> {
        self.axes.map(|a| a.to_string())
    }
    #[getter]
    fn tilt_correction(&self) -> bool {
        self.tilt_correction
    }
    #[getter]
    fn impact_step(&self) -> bool {
        self.impact_step
    }
    #[getter]
    fn drift(&self) -> String {
        self.drift.to_string()
    }
    #[getter]
    fn rhythm(&self) -> bool {
        self.rhythm
    }
    #[getter]
    fn allow_missed_stances(&self) -> bool {
        self.allow_missed_stances
    }
    #[getter]
    fn g0(&self) -> f64 {
        self.g0
    }

    /// Pickled as its fields: `functools.partial(GaitOptions, **fields)`.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, ())> {
        let partial = py.import("functools")?.getattr("partial")?;
        let cls = py.get_type::<Self>();
        Ok((partial.call((cls,), Some(&self.fields(py)?))?, ()))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let mut parts = Vec::new();
        for (k, v) in self.fields(py)?.iter() {
            parts.push(format!("{}={}", k.str()?, v.repr()?));
        }
        Ok(format!("GaitOptions({})", parts.join(", ")))
    }
}
