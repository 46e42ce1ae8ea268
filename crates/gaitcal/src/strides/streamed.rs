//! The report of a recording's strides read in chunks ([`super::stream_strides`]).

use serde::Serialize;

use super::{StrideRow, missed_stances, stride_is_plausible};

/// The strides of a recording read chunk by chunk ([`super::stream_strides`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StreamedStrides {
    /// The schema tag.
    pub schema: &'static str,
    /// The recording.
    pub path: String,
    /// The sampling rate (Hz).
    pub rate_hz: f64,
    /// The samples read.
    pub samples: usize,
    /// The chunks each pass read.
    pub chunks: usize,
    /// The stances found.
    pub stances: usize,
    /// The gyroscope offset removed (rad/s).
    pub gyro_offset_radps: [f64; 3],
    /// The median |f̄| over the rests (m/s²), the gravity the 3-D strides subtract.
    pub rest_gravity_mps2: f64,
    /// Every stride at the recorded sensitivity.
    pub strides: Vec<StrideRow>,
    /// The 3-D strides beyond what a foot can do in one stride (named in the warnings): a
    /// stretch with no stance (a ride, a missed stance) between two anchors.
    pub implausible_strides: usize,
    /// Anything to know.
    pub warnings: Vec<String>,
}

impl StreamedStrides {
    /// The `gaitcal.streamed-strides.v1` JSON document.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// One row a stride: its times, the sagittal method's forward and vertical displacement,
    /// the 3-D strapdown's horizontal and vertical displacement, and whether the 3-D stride is
    /// within what a foot can do.
    pub fn to_csv(&self) -> String {
        let mut out = String::from(
            "start_s,end_s,sagittal_dx_m,sagittal_dz_m,spatial_horizontal_m,spatial_dz_m,plausible\n",
        );
        let rows: Vec<[f64; 4]> = self
            .strides
            .iter()
            .map(|r| [r.start_s, r.end_s, r.spatial.horizontal_m, r.spatial.dz_m])
            .collect();
        for (r, missed) in self.strides.iter().zip(missed_stances(&rows)) {
            out.push_str(&format!(
                "{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{}\n",
                r.start_s,
                r.end_s,
                r.sagittal.dx_m,
                r.sagittal.dz_m,
                r.spatial.horizontal_m,
                r.spatial.dz_m,
                !missed && stride_is_plausible(r.spatial.horizontal_m, r.spatial.dz_m)
            ));
        }
        out
    }
}
