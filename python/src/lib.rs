//! `gaitcal._gaitcal`: the Python binding. It only translates: it converts arguments, releases
//! the GIL around the computation (`py.detach`), calls one core function per operation, and maps
//! the core's one error enum onto the `GaitcalError(ValueError)` hierarchy. The modules mirror
//! the core crate's:
//!
//! | module | binds |
//! |---|---|
//! | `errors` | the exception hierarchy |
//! | `arrays` | array-likes in, numpy arrays and dicts out, option strings |
//! | `keywords`, `options` | keyword arguments, and the options classes they go over |
//! | `sensor`, `trial`, `fit` | the paper's trials and their in-use fit |
//! | `recording`, `strides` | six-axis recordings, their strides, stairs and fit |
//! | `compare` | strides against a reference's footfalls, and the targets they give |
//! | `trajectory` | a recording's path in plan and side view, against a reference path |
//! | `study` | a study of recordings: one S, cross-validated, saved |
//! | `frames` | per-row tables as pandas DataFrames (optional) |
//! | `filter`, `strapdown` | the shared numerics |
//! | `lab`, `simulate` | the lab calibrations and the simulators |

use pyo3::prelude::*;
use pyo3::types::PyCFunction;

mod arrays;
mod compare;
mod errors;
mod filter;
mod fit;
mod frames;
mod keywords;
mod lab;
mod options;
mod recording;
mod sensor;
mod simulate;
mod strapdown;
mod strides;
mod study;
mod trajectory;
mod trial;

/// Registers one of the study's internal steps (which `gaitcal.dask` calls) as an attribute,
/// out of the module's `__all__`: `add_function` puts a name in `__all__`, which is the one
/// list of the public names (the package's `__all__` is built from it).
fn internal(m: &Bound<'_, PyModule>, f: Bound<'_, PyCFunction>) -> PyResult<()> {
    m.setattr(f.getattr("__name__")?.extract::<String>()?, f)
}

#[pymodule]
fn _gaitcal(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    // The interpreter is not gaitcal's to end: a recording truncated while it is read must be
    // an exception, not the SIGBUS of a mapped file, so large inputs are read, not mapped.
    gaitcal::map_large_inputs(false);
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GaitcalError", py.get_type::<errors::GaitcalError>())?;
    m.add("FileError", py.get_type::<errors::FileError>())?;
    m.add("ParseError", py.get_type::<errors::ParseError>())?;
    m.add("SensorFileError", py.get_type::<errors::SensorFileError>())?;
    m.add("SignalError", py.get_type::<errors::SignalError>())?;
    m.add("ParameterError", py.get_type::<errors::ParameterError>())?;
    m.add(
        "SegmentationError",
        py.get_type::<errors::SegmentationError>(),
    )?;
    m.add("FitError", py.get_type::<errors::FitError>())?;
    m.add("GaitcalWarning", py.get_type::<errors::GaitcalWarning>())?;
    // Every GaitcalError has path, line, column and column_name, None where they do not apply
    // (class attributes, which an instance's own override).
    let base = py.get_type::<errors::GaitcalError>();
    for attr in ["path", "line", "column", "column_name"] {
        base.setattr(attr, py.None())?;
    }
    m.add_class::<sensor::PySensor>()?;
    m.add_class::<trial::PyTrial>()?;
    m.add_class::<strapdown::PyTrajectory>()?;
    m.add_class::<strapdown::PyStrapdown>()?;
    m.add_class::<recording::PyRecording>()?;
    m.add_class::<options::PyGaitOptions>()?;
    m.add_class::<options::PyRecordingSource>()?;
    m.add_class::<options::PyFitOptions>()?;
    m.add_class::<options::PyStreamOptions>()?;
    m.add_function(wrap_pyfunction!(recording::read_recording, m)?)?;
    m.add_function(wrap_pyfunction!(recording::stream_strides, m)?)?;
    m.add_function(wrap_pyfunction!(strides::reconstruct_strides, m)?)?;
    m.add_function(wrap_pyfunction!(strides::stream_fit, m)?)?;
    m.add_function(wrap_pyfunction!(strides::fit_recording, m)?)?;
    m.add_function(wrap_pyfunction!(strides::fit_recording_rates, m)?)?;
    m.add_function(wrap_pyfunction!(compare::compare, m)?)?;
    m.add_function(wrap_pyfunction!(compare::targets_from_footfalls, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::trajectory, m)?)?;
    m.add_class::<trajectory::PyTrajectory3d>()?;
    m.add_class::<fit::PyFitReport>()?;
    m.add_class::<strides::PyRecordingFitReport>()?;
    m.add_class::<strides::PyStairsReport>()?;
    m.add_class::<study::PyStudyReport>()?;
    m.add_function(wrap_pyfunction!(study::fit_study, m)?)?;
    internal(m, wrap_pyfunction!(study::_study_rows, m)?)?;
    internal(m, wrap_pyfunction!(study::_study_fit_row, m)?)?;
    internal(m, wrap_pyfunction!(study::_study_plan, m)?)?;
    internal(m, wrap_pyfunction!(study::_study_evaluate_row, m)?)?;
    internal(m, wrap_pyfunction!(study::_study_assemble, m)?)?;
    m.add_function(wrap_pyfunction!(trial::read_trial, m)?)?;
    m.add_function(wrap_pyfunction!(trial::track, m)?)?;
    m.add_function(wrap_pyfunction!(strapdown::strapdown, m)?)?;
    m.add_function(wrap_pyfunction!(filter::butter_lowpass, m)?)?;
    m.add_function(wrap_pyfunction!(filter::filtfilt, m)?)?;
    m.add_function(wrap_pyfunction!(filter::decimate, m)?)?;
    m.add_function(wrap_pyfunction!(fit::fit, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_stepup, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate_walk, m)?)?;
    m.add_function(wrap_pyfunction!(lab::calibrate_accel, m)?)?;
    m.add_function(wrap_pyfunction!(lab::calibrate_gyro, m)?)?;
    m.add_function(wrap_pyfunction!(lab::fit_temperature, m)?)?;
    m.add_function(wrap_pyfunction!(lab::update_sensor_accel, m)?)?;
    m.add_function(wrap_pyfunction!(lab::update_sensor_gyro, m)?)?;
    m.add_function(wrap_pyfunction!(lab::update_sensor_temperature, m)?)?;
    m.add_function(wrap_pyfunction!(lab::calibrate_ferraris, m)?)?;
    Ok(())
}
