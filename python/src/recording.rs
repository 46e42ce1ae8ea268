//! `gaitcal.Recording` and `read_recording`: six-axis recordings; `stream_strides`: the strides
//! of one too long to read whole ([`gaitcal::strides::stream_strides`]).

use std::path::PathBuf;

use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::arrays::{array3, columns3, owned_floats};
use crate::errors::{IntoPy, ParameterError};
use crate::keywords::{Keywords, OptionsClass};
use crate::options::{PyGaitOptions, PyRecordingSource, PyStreamOptions};
use crate::trial::PyTrial;

/// A six-axis recording in SI units (gyroscope rad/s, accelerometer m/s²), sensor frame x
/// forward, y left, z up.
#[pyclass(module = "gaitcal", name = "Recording", frozen)]
pub(crate) struct PyRecording {
    pub(crate) inner: gaitcal::recording::Recording,
    /// The columns it was read through ([`gaitcal::recording::ColumnMap::describe`]), for an
    /// in-use sensitivity's check; None for arrays and frames.
    pub(crate) columns: Option<String>,
}

#[pymethods]
impl PyRecording {
    /// A recording from arrays: `gyro_radps` and `acc_mps2` of shape (n, 3), one row per
    /// sample (x, y, z), in rad/s and m/s²; its first sample at `start_s` (s), the clock its
    /// targets are given in (a logger's time column rarely starts at 0).
    #[staticmethod]
    #[pyo3(signature = (gyro_radps, acc_mps2, rate_hz, name = "array", *, start_s = 0.0))]
    fn from_arrays(
        py: Python<'_>,
        gyro_radps: &Bound<'_, PyAny>,
        acc_mps2: &Bound<'_, PyAny>,
        rate_hz: f64,
        name: &str,
        start_s: f64,
    ) -> PyResult<Self> {
        let inner = gaitcal::recording::Recording::new(
            name,
            rate_hz,
            columns3(gyro_radps, "gyro_radps")?,
            columns3(acc_mps2, "acc_mps2")?,
        )
        .and_then(|r| r.with_start(start_s))
        .py(py)?;
        Ok(Self {
            inner,
            columns: None,
        })
    }

    /// A recording from a pandas DataFrame with one row per sample, in gaitmap's habit by
    /// default: `columns` names the gyroscope x, y, z then the accelerometer x, y, z columns
    /// (default `gyr_x`, `gyr_y`, `gyr_z`, `acc_x`, `acc_y`, `acc_z`), the gyroscope in
    /// `gyro_unit` ("dps", gaitmap's, or "radps") and the accelerometer in m/s²; its first
    /// sample at `start_s` (s), the clock its targets are given in.
    #[staticmethod]
    #[pyo3(signature = (df, rate_hz, columns = None, *, gyro_unit = "dps", name = "dataframe", start_s = 0.0))]
    fn from_dataframe(
        py: Python<'_>,
        df: &Bound<'_, PyAny>,
        rate_hz: f64,
        columns: Option<Vec<String>>,
        gyro_unit: &str,
        name: &str,
        start_s: f64,
    ) -> PyResult<Self> {
        let names = columns.unwrap_or_else(|| {
            ["gyr_x", "gyr_y", "gyr_z", "acc_x", "acc_y", "acc_z"]
                .map(String::from)
                .to_vec()
        });
        let [gx, gy, gz, ax, ay, az] = names.as_slice() else {
            return Err(ParameterError::new_err(format!(
                "columns must name six columns (gyroscope x, y, z, accelerometer x, y, z), got {}",
                names.len()
            )));
        };
        let k = match gyro_unit {
            "dps" => std::f64::consts::PI / 180.0,
            "radps" => 1.0,
            other => {
                return Err(ParameterError::new_err(format!(
                    "gyro_unit must be dps or radps, not '{other}'"
                )));
            }
        };
        let available: Vec<String> = df
            .getattr("columns")?
            .call_method0("tolist")?
            .extract()
            .unwrap_or_default();
        let column = |c: &String| -> PyResult<Vec<f64>> {
            if !available.contains(c) {
                return Err(ParameterError::new_err(format!(
                    "the DataFrame has no column '{c}' (it has {}): name yours with columns=[...]",
                    available.join(", ")
                )));
            }
            owned_floats(&df.get_item(c)?.call_method1("to_numpy", ("float64",))?, c)
        };
        let scaled = |c: &String| -> PyResult<Vec<f64>> {
            Ok(column(c)?.into_iter().map(|v| v * k).collect())
        };
        let inner = gaitcal::recording::Recording::new(
            name,
            rate_hz,
            [scaled(gx)?, scaled(gy)?, scaled(gz)?],
            [column(ax)?, column(ay)?, column(az)?],
        )
        .and_then(|r| r.with_start(start_s))
        .py(py)?;
        Ok(Self {
            inner,
            columns: None,
        })
    }

    /// The recording's name (its path when read from a file).
    #[getter]
    fn name(&self) -> &str {
        self.inner.name()
    }
    /// The time of the first sample (s), in the clock targets are given in.
    #[getter]
    fn start_s(&self) -> f64 {
        self.inner.start_s()
    }
    /// The sampling rate (Hz).
    #[getter]
    fn rate_hz(&self) -> f64 {
        self.inner.rate_hz()
    }
    /// The gyroscope (rad/s), shape (n, 3): one row per sample.
    #[getter]
    fn gyro<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array3(py, self.inner.gyro())
    }
    /// The accelerometer (m/s²), shape (n, 3): one row per sample.
    #[getter]
    fn acc<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        array3(py, self.inner.acc())
    }
    /// The recording in true units through a six-axis calibration: a `gaitcal.imu6.v1` file's
    /// path, or the `calibration` dict of `calibrate_ferraris`.
    fn calibrated(&self, py: Python<'_>, calibration: &Bound<'_, PyAny>) -> PyResult<Self> {
        let cal = match calibration.extract::<PathBuf>() {
            Ok(p) => gaitcal::lab::ImuCalibration::read(&p).py(py)?,
            Err(_) => {
                let text = crate::arrays::json_text(calibration, "calibration")?;
                let cal: gaitcal::lab::ImuCalibration =
                    serde_json::from_str(&text).map_err(|e| {
                        ParameterError::new_err(format!(
                            "not a six-axis calibration: {}",
                            crate::arrays::name_the_key(&text, &e.to_string(), e.column())
                        ))
                    })?;
                cal.check().py(py)?;
                cal
            }
        };
        Ok(Self {
            inner: cal.apply(&self.inner).py(py)?,
            columns: self.columns.clone(),
        })
    }
    /// The sagittal trial of the paper's method (−gyro_y, acc_x, acc_z).
    fn sagittal(&self, py: Python<'_>) -> PyResult<PyTrial> {
        Ok(PyTrial {
            inner: self.inner.sagittal().py(py)?,
            sensor: None,
        })
    }
    /// The same recording with the gyroscope multiplied by `factor` (one number, or one per axis).
    fn with_gyro_scaled(&self, factor: &Bound<'_, PyAny>) -> PyResult<Self> {
        let f = match factor.extract::<f64>() {
            Ok(k) => [k; 3],
            Err(_) => factor.extract::<[f64; 3]>()?,
        };
        if !f.iter().all(|k| k.is_finite() && *k > 0.0) {
            return Err(ParameterError::new_err(format!(
                "the gyroscope scale must be positive and finite, not {f:?}"
            )));
        }
        Ok(Self {
            inner: self.inner.with_gyro_scaled(f),
            columns: None,
        })
    }
    fn __len__(&self) -> usize {
        self.inner.len()
    }
    fn __repr__(&self) -> String {
        format!(
            "Recording('{}', {} samples at {} Hz)",
            self.inner.name(),
            self.inner.len(),
            self.inner.rate_hz()
        )
    }
}

/// Reads a six-axis recording: `format` is "six-axis" (the project's schema, the default),
/// "gaitmap-left", "gaitmap-right", "imucal" or "pyshoe"; `map` entries
/// (QUANTITY=COLUMN[:UNIT[:SCALE]], e.g. "gyro_y=gyr_y:dps:-1") replace or add columns;
/// `rate_hz` replaces the time column; or all of them as one `source=`
/// (a `gaitcal.RecordingSource`), the fields given over it.
#[pyfunction]
#[pyo3(signature = (path, **kwargs))]
pub(crate) fn read_recording(
    py: Python<'_>,
    path: PathBuf,
    kwargs: Option<&Bound<'_, PyDict>>,
) -> PyResult<PyRecording> {
    let accepted = PyRecordingSource::keywords_except(&[]);
    let kw = Keywords::new("read_recording", kwargs, &[&accepted])?;
    let source = PyRecordingSource::of_call(py, &kw)?.core();
    let m = source.column_map().py(py)?;
    let inner = py
        .detach(|| gaitcal::recording::read_recording(&path, &m, source.rate_hz))
        .py(py)?;
    Ok(PyRecording {
        inner,
        columns: Some(m.describe()),
    })
}

/// The strides of a six-axis recording too long to read whole, read `chunk_samples` at a time
/// (524,288 by default; or `stream_options=`, a `gaitcal.StreamOptions`), its file read as
/// `read_recording` reads it (`source=` or its fields), in memory bounded by the chunk: the same stances, gyroscope offset and strides as
/// `reconstruct_strides(read_recording(...))` at S = 1 (bit for bit with `rate_hz` given; else
/// the rate is the first chunk's time column's). A dict (the CLI's `gaitcal strides --json`);
/// every warning is also issued as a `GaitcalWarning`.
#[pyfunction]
#[pyo3(signature = (path, **kwargs))]
pub(crate) fn stream_strides<'py>(
    py: Python<'py>,
    path: PathBuf,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let gait = PyGaitOptions::keywords_except(&["axes", "allow_missed_stances"]);
    let kw = Keywords::new(
        "stream_strides",
        kwargs,
        &[
            &["method"],
            &PyStreamOptions::keywords_except(&[]),
            &PyRecordingSource::keywords_except(&[]),
            &gait,
        ],
    )?;
    let source = PyRecordingSource::of_call(py, &kw)?.core();
    let m = source.column_map().py(py)?;
    let options = PyGaitOptions::of_call(py, &kw)?.core();
    let chunk = PyStreamOptions::of_call(py, &kw)?.chunk();
    let method = kw.named(py, "method")?.unwrap_or_default();
    let report = py
        .detach(|| {
            gaitcal::strides::stream_strides_at(
                &path,
                &m,
                source.rate_hz,
                &options,
                chunk,
                1.0,
                method,
            )
        })
        .py(py)?;
    crate::errors::warn_all(py, &report.warnings)?;
    crate::arrays::to_dict(py, &report)
}
