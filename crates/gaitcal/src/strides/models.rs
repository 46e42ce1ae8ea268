//! A stride's models, built from its window of the recording: the sagittal strapdown (the
//! paper's method), the 3-D strapdown and the ZUPT-aided smoother. A stride's row needs only
//! the first two, so only those are built for it.

use super::{Gait, Planar, Spatial, StrideModel, StrideRow};
use crate::error::Result;
use crate::strapdown::{Strapdown, StrapdownOptions};
use crate::strapdown3d::{Strapdown3d, Strapdown3dOptions};
use crate::zupt::{ZuptOptions, ZuptSmoother};

impl Gait {
    /// The three models of the window `i0..=i1`: sagittal, ZUPT-smoothed and 3-D.
    pub(super) fn window(&self, i0: usize, i1: usize) -> Result<StrideModel> {
        let sagittal = self.sagittal_model(i0, i1)?;
        let smoothed = self.smoothed_model(i0, i1)?;
        let spatial = self.spatial_model(i0, i1)?;
        Ok(StrideModel {
            start: i0,
            end: i1,
            sagittal,
            spatial,
            smoothed,
        })
    }

    /// The row of the window `i0..=i1` at sensitivity S, from the two models a row reports
    /// (the smoother is not built).
    pub(super) fn stride_row_between(
        &self,
        i0: usize,
        i1: usize,
        sensitivity: f64,
    ) -> Result<StrideRow> {
        let (sagittal, spatial) = (self.sagittal_model(i0, i1)?, self.spatial_model(i0, i1)?);
        let d2 = sagittal.displacement(sensitivity);
        let d3 = spatial.displacement(self.scale(sensitivity));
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

    /// The window's gyroscope and accelerometer samples.
    fn samples(&self, i0: usize, i1: usize) -> ([&[f64]; 3], [&[f64]; 3]) {
        let w = i0..i1 + 1;
        (
            [0, 1, 2].map(|k| &self.gyro[k][w.clone()]),
            [0, 1, 2].map(|k| &self.acc[k][w.clone()]),
        )
    }

    /// The sagittal strapdown of the window, from θ₀ of the gravity around its start.
    fn sagittal_model(&self, i0: usize, i1: usize) -> Result<Strapdown> {
        let f0 = self.gravity_at(i0);
        let (gyro, acc) = self.samples(i0, i1);
        let pitch_rate: Vec<f64> = gyro[1].iter().map(|v| -v).collect();
        Strapdown::new(
            &pitch_rate,
            acc[0],
            acc[2],
            self.rate_hz,
            f0[0].atan2(f0[2]),
            StrapdownOptions {
                g0: self.options.g0,
                drift: self.options.drift,
            },
        )
    }

    /// The window's rest at each end (samples).
    fn rest_at_ends(&self, i0: usize, i1: usize) -> [usize; 2] {
        [self.rest_after(i0, i1), self.rest_before(i1, i0)]
    }

    /// The ZUPT-aided smoother of the window.
    fn smoothed_model(&self, i0: usize, i1: usize) -> Result<ZuptSmoother> {
        let (gyro, acc) = self.samples(i0, i1);
        ZuptSmoother::new(
            gyro,
            acc,
            self.rate_hz,
            self.gravity_at(i0),
            self.rest_at_ends(i0, i1),
            ZuptOptions {
                g0: self.rest_gravity,
                ..self.options.zupt
            },
        )
    }

    /// The 3-D strapdown of the window.
    fn spatial_model(&self, i0: usize, i1: usize) -> Result<Strapdown3d> {
        let (gyro, acc) = self.samples(i0, i1);
        Strapdown3d::new(
            gyro,
            acc,
            self.rate_hz,
            self.gravity_at(i0),
            self.rest_at_ends(i0, i1),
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
