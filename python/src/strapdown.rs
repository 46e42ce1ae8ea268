//! The sagittal strapdown: `strapdown`, `Strapdown` and `Trajectory`.

use gaitcal::strapdown::{Drift, StrapdownOptions, Trajectory};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::arrays::{array, floats, parse};
use crate::errors::{IntoPy, ParameterError};

/// A sagittal trajectory: numpy arrays `time`, `theta` (rad), `vx`, `vz` (m/s), `x`, `z` (m).
#[pyclass(module = "gaitcal", name = "Trajectory", frozen)]
pub(crate) struct PyTrajectory {
    pub(crate) inner: Trajectory,
}

#[pymethods]
impl PyTrajectory {
    /// Time from the start (s).
    #[getter]
    fn time<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.time_s)
    }
    /// Pitch θ (rad), toe-up positive.
    #[getter]
    fn theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.theta_rad)
    }
    /// Horizontal velocity (m/s), after drift handling.
    #[getter]
    fn vx<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.vx_mps)
    }
    /// Vertical velocity (m/s), after drift handling.
    #[getter]
    fn vz<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.vz_mps)
    }
    /// Horizontal position (m).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.x_m)
    }
    /// Vertical position (m).
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        array(py, &self.inner.z_m)
    }
    /// The end point (dx, dz) in m.
    #[getter]
    fn displacement(&self) -> (f64, f64) {
        (self.inner.displacement.dx_m, self.inner.displacement.dz_m)
    }
    /// The terminal velocity before drift correction (vx, vz) in m/s.
    #[getter]
    fn terminal_velocity(&self) -> (f64, f64) {
        (
            self.inner.displacement.vx_end_mps,
            self.inner.displacement.vz_end_mps,
        )
    }
    fn __len__(&self) -> usize {
        self.inner.time_s.len()
    }
    fn __repr__(&self) -> String {
        let d = self.inner.displacement;
        format!(
            "Trajectory({} samples, dx = {:.4} m, dz = {:.4} m)",
            self.inner.time_s.len(),
            d.dx_m,
            d.dz_m
        )
    }
}

/// Sagittal strapdown (docs/method.md): θ = θ₀ + ∫ω, a = R(θ)f − g, v = ∫a (drift "linear": v = 0
/// at both ends; or "none"), p = ∫v, every integral the cumulative trapezoid.
///
/// omega_radps: pitch rate (rad/s); fx_mps2, fz_mps2: specific force (m/s²); fs: rate (Hz);
/// theta0: initial pitch (rad); g0: gravity (m/s²).
#[pyfunction]
#[pyo3(signature = (omega_radps, fx_mps2, fz_mps2, fs, theta0 = 0.0, drift = "linear", g0 = 9.80665))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn strapdown(
    py: Python<'_>,
    omega_radps: &Bound<'_, PyAny>,
    fx_mps2: &Bound<'_, PyAny>,
    fz_mps2: &Bound<'_, PyAny>,
    fs: f64,
    theta0: f64,
    drift: &str,
    g0: f64,
) -> PyResult<PyTrajectory> {
    let drift: Drift = parse(py, drift)?;
    let (w, fx, fz) = (
        floats(omega_radps, "omega_radps")?,
        floats(fx_mps2, "fx_mps2")?,
        floats(fz_mps2, "fz_mps2")?,
    );
    let inner = py
        .detach(|| {
            gaitcal::strapdown::strapdown(&w, &fx, &fz, fs, theta0, StrapdownOptions { g0, drift })
        })
        .py(py)?;
    Ok(PyTrajectory { inner })
}

/// A strapdown integrator prepared for repeated evaluation over the gyroscope sensitivity S,
/// as the in-use search uses it: `rate` is the offset-corrected pitch rate scaled so that
/// ω [rad/s] = rate / S (rad/s itself at S = 1); fx_mps2, fz_mps2: specific force (m/s²);
/// fs: rate (Hz); theta0: initial pitch (rad).
#[pyclass(module = "gaitcal", name = "Strapdown", frozen)]
pub(crate) struct PyStrapdown {
    pub(crate) inner: gaitcal::strapdown::Strapdown,
}

#[pymethods]
impl PyStrapdown {
    #[new]
    #[pyo3(signature = (rate, fx_mps2, fz_mps2, fs, theta0 = 0.0, drift = "linear", g0 = 9.80665))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        rate: &Bound<'_, PyAny>,
        fx_mps2: &Bound<'_, PyAny>,
        fz_mps2: &Bound<'_, PyAny>,
        fs: f64,
        theta0: f64,
        drift: &str,
        g0: f64,
    ) -> PyResult<Self> {
        let drift: Drift = parse(py, drift)?;
        let (w, fx, fz) = (
            floats(rate, "rate")?,
            floats(fx_mps2, "fx_mps2")?,
            floats(fz_mps2, "fz_mps2")?,
        );
        let inner = py
            .detach(|| {
                gaitcal::strapdown::Strapdown::new(
                    &w,
                    &fx,
                    &fz,
                    fs,
                    theta0,
                    StrapdownOptions { g0, drift },
                )
            })
            .py(py)?;
        Ok(Self { inner })
    }

    /// The end point (dx, dz) in m at sensitivity S: the fused, allocation-free pass.
    #[pyo3(signature = (sensitivity = 1.0))]
    fn displacement(&self, sensitivity: f64) -> PyResult<(f64, f64)> {
        check_sensitivity(sensitivity)?;
        let d = self.inner.displacement(sensitivity);
        Ok((d.dx_m, d.dz_m))
    }

    /// The whole trajectory at sensitivity S.
    #[pyo3(signature = (sensitivity = 1.0))]
    fn trajectory(&self, py: Python<'_>, sensitivity: f64) -> PyResult<PyTrajectory> {
        check_sensitivity(sensitivity)?;
        Ok(PyTrajectory {
            inner: py.detach(|| self.inner.trajectory(sensitivity)),
        })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }
}

pub(crate) fn check_sensitivity(s: f64) -> PyResult<()> {
    if s.is_finite() && s > 0.0 {
        Ok(())
    } else {
        Err(ParameterError::new_err(format!(
            "sensitivity must be a finite number > 0, got {s}"
        )))
    }
}
