//! The keyword arguments that several functions share, made into the core's options.

use gaitcal::strides::{GaitOptions, StanceConfig};
use pyo3::prelude::*;

use crate::arrays::parse;

/// The stride pipeline's options, from the keyword arguments the recording functions share
/// (`reconstruct_strides`, `fit_recording`, `stream_strides`, `stream_fit`, `fit_study`).
#[allow(clippy::too_many_arguments)]
pub(crate) fn gait_options(
    py: Python<'_>,
    cutoff_hz: Option<f64>,
    stance_dps: Option<f64>,
    detector: &str,
    axes: &str,
    tilt_correction: bool,
    impact_step: bool,
    drift: &str,
    rhythm: bool,
    allow_missed_stances: bool,
    g0: Option<f64>,
) -> PyResult<GaitOptions> {
    let detector: StanceConfig = parse(py, detector)?;
    Ok(GaitOptions {
        cutoff_hz,
        stance: detector.with(stance_dps, rhythm),
        allow_missed_stances,
        scaled_axes: parse(py, axes)?,
        tilt_correction,
        impact_step,
        drift: parse(py, drift)?,
        g0: g0.unwrap_or(GaitOptions::default().g0),
        ..GaitOptions::default()
    })
}
