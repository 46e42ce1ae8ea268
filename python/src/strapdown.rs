//! The sagittal strapdown: `strapdown`, `Strapdown` and `Trajectory`.

use gaitcal::strapdown::{Displacement, Drift, StrapdownOptions, TrajectoryBuffers};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;

use crate::arrays::{floats, parse};
use crate::errors::{IntoPy, ParameterError};

/// A sagittal trajectory: numpy arrays `time`, `theta` (rad), `vx`, `vz` (m/s), `x`, `z` (m),
/// handed to numpy without a copy when the trajectory is made (read-only: the object is
/// immutable).
#[pyclass(module = "gaitcal", name = "Trajectory", frozen)]
pub(crate) struct PyTrajectory {
    time: Py<PyArray1<f64>>,
    theta: Py<PyArray1<f64>>,
    vx: Py<PyArray1<f64>>,
    vz: Py<PyArray1<f64>>,
    x: Py<PyArray1<f64>>,
    z: Py<PyArray1<f64>>,
    displacement: Displacement,
    len: usize,
}

impl PyTrajectory {
    /// A trajectory of n samples, written by `fill` straight into six new numpy arrays
    /// (`numpy.empty`: numpy's allocator, which asks for huge pages for large arrays), with the
    /// GIL released; the arrays are then made read-only.
    fn fill(
        py: Python<'_>,
        n: usize,
        fill: impl Send + FnOnce(TrajectoryBuffers<'_>) -> gaitcal::Result<Displacement>,
    ) -> PyResult<Self> {
        // numpy.empty: every element is written below before Python can see the array.
        let empty = py.import("numpy")?.getattr("empty")?;
        let new = || -> PyResult<Bound<'_, PyArray1<f64>>> {
            Ok(empty.call1((n,))?.cast_into::<PyArray1<f64>>()?)
        };
        let arrays: [Bound<'_, PyArray1<f64>>; 6] =
            [new()?, new()?, new()?, new()?, new()?, new()?];
        let displacement = {
            let mut guards = arrays.each_ref().map(|a| a.readwrite());
            let [t, th, vx, vz, x, z] = guards.each_mut().map(|g| g.as_slice_mut());
            let out = TrajectoryBuffers {
                time_s: t?,
                theta_rad: th?,
                vx_mps: vx?,
                vz_mps: vz?,
                x_m: x?,
                z_m: z?,
            };
            py.detach(|| fill(out)).py(py)?
        };
        let kwargs = pyo3::types::PyDict::new(py);
        kwargs.set_item("write", false)?;
        for a in &arrays {
            a.call_method("setflags", (), Some(&kwargs))?;
        }
        let [time, theta, vx, vz, x, z] = arrays.map(Bound::unbind);
        Ok(Self {
            time,
            theta,
            vx,
            vz,
            x,
            z,
            displacement,
            len: n,
        })
    }
}

#[pymethods]
impl PyTrajectory {
    /// Time from the start (s).
    #[getter]
    fn time(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.time.clone_ref(py)
    }
    /// Pitch θ (rad), toe-up positive.
    #[getter]
    fn theta(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.theta.clone_ref(py)
    }
    /// Horizontal velocity (m/s), after drift handling.
    #[getter]
    fn vx(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.vx.clone_ref(py)
    }
    /// Vertical velocity (m/s), after drift handling.
    #[getter]
    fn vz(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.vz.clone_ref(py)
    }
    /// Horizontal position (m).
    #[getter]
    fn x(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.x.clone_ref(py)
    }
    /// Vertical position (m).
    #[getter]
    fn z(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        self.z.clone_ref(py)
    }
    /// The end point (dx, dz) in m.
    #[getter]
    fn displacement(&self) -> (f64, f64) {
        (self.displacement.dx_m, self.displacement.dz_m)
    }
    /// The terminal velocity before drift correction (vx, vz) in m/s.
    #[getter]
    fn terminal_velocity(&self) -> (f64, f64) {
        (self.displacement.vx_end_mps, self.displacement.vz_end_mps)
    }
    fn __len__(&self) -> usize {
        self.len
    }
    fn __repr__(&self) -> String {
        let d = self.displacement;
        format!(
            "Trajectory({} samples, dx = {:.4} m, dz = {:.4} m)",
            self.len, d.dx_m, d.dz_m
        )
    }
}

/// Sagittal strapdown (docs/method.md): θ = θ₀ + ∫ω, a = R(θ)f − g, v = ∫a (drift "linear": v = 0
/// at both ends; or "none"), p = ∫v, every integral the cumulative trapezoid.
///
/// omega_radps: pitch rate (rad/s); fx_mps2, fz_mps2: specific force (m/s²); fs: rate (Hz);
/// theta0: initial pitch (rad); g0: gravity (m/s²), None for standard gravity.
#[pyfunction]
#[pyo3(signature = (omega_radps, fx_mps2, fz_mps2, fs, theta0 = 0.0, drift = "linear", g0 = None))]
pub(crate) fn strapdown<'py>(
    omega_radps: &Bound<'py, PyAny>,
    fx_mps2: &Bound<'_, PyAny>,
    fz_mps2: &Bound<'_, PyAny>,
    fs: f64,
    theta0: f64,
    drift: &str,
    g0: Option<f64>,
) -> PyResult<PyTrajectory> {
    let py = omega_radps.py();
    let drift: Drift = parse(py, drift)?;
    let (w, fx, fz) = (
        floats(omega_radps, "omega_radps")?,
        floats(fx_mps2, "fx_mps2")?,
        floats(fz_mps2, "fz_mps2")?,
    );
    let (w, fx, fz) = (w.as_slice(), fx.as_slice(), fz.as_slice());
    let options = StrapdownOptions {
        g0: g0.unwrap_or(StrapdownOptions::default().g0),
        drift,
    };
    PyTrajectory::fill(py, w.len(), |out| {
        gaitcal::strapdown::strapdown_into(w, fx, fz, fs, theta0, options, out)
    })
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
    #[pyo3(signature = (rate, fx_mps2, fz_mps2, fs, theta0 = 0.0, drift = "linear", g0 = None))]
    fn new(
        rate: &Bound<'_, PyAny>,
        fx_mps2: &Bound<'_, PyAny>,
        fz_mps2: &Bound<'_, PyAny>,
        fs: f64,
        theta0: f64,
        drift: &str,
        g0: Option<f64>,
    ) -> PyResult<Self> {
        let py = rate.py();
        let drift: Drift = parse(py, drift)?;
        let (w, fx, fz) = (
            floats(rate, "rate")?,
            floats(fx_mps2, "fx_mps2")?,
            floats(fz_mps2, "fz_mps2")?,
        );
        let (w, fx, fz) = (w.as_slice(), fx.as_slice(), fz.as_slice());
        let inner = py
            .detach(|| {
                gaitcal::strapdown::Strapdown::new(
                    w,
                    fx,
                    fz,
                    fs,
                    theta0,
                    StrapdownOptions {
                        g0: g0.unwrap_or(StrapdownOptions::default().g0),
                        drift,
                    },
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
        PyTrajectory::fill(py, self.inner.len(), |out| {
            self.inner.trajectory_into(sensitivity, out)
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
            "sensitivity must be a finite number > 0, got {}",
            gaitcal::error::Num(s)
        )))
    }
}
