//! The report of a recording's strides read in chunks ([`super::stream_strides`]).

use serde::Serialize;

use super::{
    GaitSummary, GravityCheck, StanceInterval, StrideRow, Temporal, missed_stances,
    stride_is_plausible,
};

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
    /// What gait the recording shows.
    pub gait: GaitSummary,
    /// Every stance's start and end.
    pub stance_intervals: Vec<StanceInterval>,
    /// Each stride's temporal parameters, from its stance to the next.
    pub temporal: Vec<Temporal>,
    /// The gyroscope offset removed (rad/s).
    pub gyro_offset_radps: [f64; 3],
    /// What the accelerometer reads at rest, against g₀: the same check, from the same
    /// samples, as the in-memory report's ([`super::GaitPlan::gravity_check`]).
    pub gravity: GravityCheck,
    /// The 3-D strides' reconstruction (`3d` or `ekf`).
    pub method: super::Method,
    /// The sensitivity the strides are reconstructed at (recorded/true rate; 1: as recorded).
    pub sensitivity: f64,
    /// Where that sensitivity came from, when it is an in-use one (a study's).
    pub sensitivity_source: Option<String>,
    /// Every stride at that sensitivity.
    pub strides: Vec<StrideRow>,
    /// The 3-D strides beyond what a foot can do in one stride (named in the warnings): a
    /// stretch with no stance (a ride, a missed stance) between two anchors.
    pub implausible_strides: usize,
    /// Anything to know.
    pub warnings: Vec<String>,
}

impl StreamedStrides {
    /// The `gaitcal.streamed-strides.v2` JSON document.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// One row a stride: its times, the sagittal method's forward and vertical displacement,
    /// the 3-D strapdown's horizontal and vertical displacement, and whether the 3-D stride is
    /// within what a foot can do.
    pub fn to_csv(&self) -> String {
        let mut out = Vec::new();
        // Writing to memory cannot fail, and every byte written is text.
        let _ = self.write_csv(&mut out);
        String::from_utf8(out).unwrap_or_default()
    }

    /// [`Self::to_csv`] written row by row to `w`: a week's strides are some 50 MB of text,
    /// which need not be held in memory at once.
    pub fn write_csv(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        w.write_all(
            b"start_s,end_s,sagittal_dx_m,sagittal_dz_m,spatial_horizontal_m,spatial_dz_m,\
             stance_start_s,stance_end_s,stride_time_s,stance_time_s,swing_time_s,cadence_spm,\
             plausible\n",
        )?;
        let rows: Vec<[f64; 4]> = self
            .strides
            .iter()
            .map(|r| [r.start_s, r.end_s, r.spatial.horizontal_m, r.spatial.dz_m])
            .collect();
        let cell =
            |v: Option<f64>, digits: usize| v.map_or(String::new(), |v| format!("{v:.digits$}"));
        for (k, (r, missed)) in self.strides.iter().zip(missed_stances(&rows)).enumerate() {
            let (stance, t) = (self.stance_intervals.get(k), self.temporal.get(k));
            writeln!(
                w,
                "{:.4},{:.4},{:.5},{:.5},{:.5},{:.5},{},{},{},{},{},{},{}",
                r.start_s,
                r.end_s,
                r.sagittal.dx_m,
                r.sagittal.dz_m,
                r.spatial.horizontal_m,
                r.spatial.dz_m,
                cell(stance.map(|s| s.start_s), 4),
                cell(stance.map(|s| s.end_s), 4),
                cell(t.and_then(|t| t.stride_time_s), 4),
                cell(t.and_then(|t| t.stance_time_s), 4),
                cell(t.map(|t| t.swing_time_s), 4),
                cell(t.and_then(|t| t.cadence_spm), 2),
                !missed && stride_is_plausible(r.spatial.horizontal_m, r.spatial.dz_m),
            )?;
        }
        Ok(())
    }
}
