//! A stride's models, built from its window of the recording: the sagittal strapdown (the
//! paper's method), the 3-D strapdown and the ZUPT-aided smoother. A fit builds the one its
//! method integrates; a stride's row needs the first two, so only those are built for it.

use nalgebra::UnitQuaternion;
use rayon::prelude::*;

use super::{Gait, GaitPlan, Method, Planar, SampleSpan, Spatial, StrideModel, StrideRow};
use crate::error::{Error, Result, ensure_positive};
use crate::strapdown::{Strapdown, StrapdownOptions};
use crate::strapdown3d::{PathPoint, SixAxisWindow, Strapdown3d, Strapdown3dOptions};
use crate::zupt::{ZuptOptions, ZuptSmoother};

impl Gait {
    /// The model `method` integrates of the window `i0..=i1`.
    pub(super) fn window(&self, i0: usize, i1: usize, method: Method) -> Result<StrideModel> {
        self.plan.window(&self.span(), i0, i1, method)
    }

    /// The row of the window `i0..=i1` at sensitivity S ([`GaitPlan::stride_row_between`]).
    pub(super) fn stride_row_between(
        &self,
        i0: usize,
        i1: usize,
        sensitivity: f64,
        method: Method,
    ) -> Result<StrideRow> {
        self.plan
            .stride_row_between(&self.span(), i0, i1, sensitivity, method)
    }
}

/// One stride's path in its own world frame (Z up, the heading gravity leaves at its start).
#[derive(Debug, Clone)]
pub struct StridePath {
    /// The stride's first sample (its start anchor) in the recording.
    pub start: usize,
    /// Its samples, from the start anchor to the end anchor.
    pub points: Vec<PathPoint>,
    /// The attitude its integration starts from: with the previous stride's last attitude, it
    /// links the two strides' frames.
    pub initial_attitude: UnitQuaternion<f64>,
}

impl Gait {
    /// Every stride between consecutive anchors at sensitivity S as a path sample by sample,
    /// in 3-D by `method` (the 3-D strapdown or the ZUPT smoother; the sagittal method has no
    /// heading), in parallel as [`Gait::strides`].
    pub fn stride_paths(&self, sensitivity: f64, method: Method) -> Result<Vec<StridePath>> {
        ensure_positive("sensitivity", sensitivity)?;
        let scale = self.scale(sensitivity);
        self.anchors
            .par_windows(2)
            .map(|a| {
                let (points, q0) = match self.window(a[0], a[1], method)? {
                    StrideModel::Spatial(m) => (m.path(scale).0, m.initial_attitude()),
                    StrideModel::Smoothed(m) => (m.path(scale).0, m.initial_attitude()),
                    StrideModel::Sagittal(_) => {
                        return Err(Error::invalid(
                            "a stride's path needs the heading, which the sagittal (2d) method \
                             does not know: take 3d or ekf",
                        ));
                    }
                };
                Ok(StridePath {
                    start: a[0],
                    points,
                    initial_attitude: q0,
                })
            })
            .collect()
    }
}

impl GaitPlan {
    /// The model `method` integrates of the window `i0..=i1` of the recording, whose samples
    /// `span` holds: the other two are not built.
    pub(super) fn window(
        &self,
        span: &SampleSpan<'_>,
        i0: usize,
        i1: usize,
        method: Method,
    ) -> Result<StrideModel> {
        let w = self.stride_window(span, i0, i1);
        Ok(match method {
            Method::Sagittal => StrideModel::Sagittal(self.sagittal_model(&w)?),
            Method::Spatial => StrideModel::Spatial(self.spatial_model(&w)?),
            Method::Smoothed => StrideModel::Smoothed(self.smoothed_model(&w)?),
        })
    }

    /// The row of the window `i0..=i1` at sensitivity S, from the two models a row reports:
    /// the sagittal one, and the 3-D one of `method` (the 3-D strapdown, or the ZUPT smoother
    /// for [`Method::Smoothed`]); the third is not built.
    pub(super) fn stride_row_between(
        &self,
        span: &SampleSpan<'_>,
        i0: usize,
        i1: usize,
        sensitivity: f64,
        method: Method,
    ) -> Result<StrideRow> {
        let w = self.stride_window(span, i0, i1);
        let d2 = self.sagittal_model(&w)?.displacement(sensitivity);
        let scale = self.scale(sensitivity);
        let d3 = match method {
            Method::Smoothed => self.smoothed_model(&w)?.displacement(scale),
            _ => self.spatial_model(&w)?.displacement(scale),
        };
        Ok(StrideRow {
            start_s: self.time_s(i0),
            end_s: self.time_s(i1),
            sagittal: Planar {
                dx_m: d2.dx_m,
                dz_m: d2.dz_m,
            },
            spatial: Spatial {
                horizontal_m: d3.horizontal_m(),
                dz_m: d3.d_m[2],
                tilt_deg: d3.tilt_rad.map(f64::to_degrees),
            },
        })
    }

    /// What every model of the window `i0..=i1` is built from, found once.
    fn stride_window<'a>(&self, span: &SampleSpan<'a>, i0: usize, i1: usize) -> SixAxisWindow<'a> {
        let w = i0 - span.base..i1 + 1 - span.base;
        SixAxisWindow {
            gyro_radps: [0, 1, 2].map(|k| &span.gyro[k][w.clone()]),
            acc_mps2: [0, 1, 2].map(|k| &span.acc[k][w.clone()]),
            rate_hz: self.rate_hz,
            gravity_body: self.gravity_at(span, i0),
            rest: [self.rest_after(i0, i1), self.rest_before(i1, i0)],
        }
    }

    /// The sagittal strapdown of the window, from θ₀ of the gravity around its start.
    fn sagittal_model(&self, w: &SixAxisWindow<'_>) -> Result<Strapdown> {
        let pitch_rate: Vec<f64> = w.gyro_radps[1].iter().map(|v| -v).collect();
        Strapdown::new(
            &pitch_rate,
            w.acc_mps2[0],
            w.acc_mps2[2],
            self.rate_hz,
            w.gravity_body[0].atan2(w.gravity_body[2]),
            StrapdownOptions {
                g0: self.options.g0,
                drift: self.options.drift,
            },
        )
    }

    /// The ZUPT-aided smoother of the window.
    fn smoothed_model(&self, w: &SixAxisWindow<'_>) -> Result<ZuptSmoother> {
        ZuptSmoother::new(
            w,
            ZuptOptions {
                g0: self.rest_gravity,
                ..self.options.zupt
            },
        )
    }

    /// The 3-D strapdown of the window.
    fn spatial_model(&self, w: &SixAxisWindow<'_>) -> Result<Strapdown3d> {
        Strapdown3d::of_finite(
            w,
            Strapdown3dOptions {
                // Gravity as the stances read it: the impact step has no vertical ramp to take
                // up an accelerometer error along gravity (crate::strapdown3d).
                g0: self.rest_gravity,
                drift: self.options.drift,
                tilt_correction: self.options.tilt_correction,
                impact_step: self.options.impact_step,
                impact_power: self.options.impact_power,
            },
        )
    }
}
