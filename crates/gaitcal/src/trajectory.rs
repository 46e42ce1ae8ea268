//! The foot's path over a whole recording, in plan and side view: every stride's path (the
//! 3-D strapdown's or the ZUPT smoother's, sample by sample) chained across the stances by
//! its heading, and its agreement with a reference path (motion capture) after a rigid 2-D
//! alignment.
//!
//! Stride k is integrated in its own world frame `F_k`: Z up, X where gravity leaves the
//! heading at its start anchor. At the stance between strides k and k + 1 the foot is one body
//! at one instant, whose attitude is `q_end(k)` in `F_k` and `q0(k + 1)` in `F_{k+1}`: the
//! frames differ by the rotation `q_end(k)·q0(k + 1)⁻¹`, whose heading ψ_k turns every later
//! stride (the same link as the targets' net distance, `strides::windows`). With Ψ₀ = 0 and
//! `P₀ = 0`,
//!
//! ```text
//! p(i) = P_k + R_z(Ψ_k)·p_k(i),    P_{k+1} = P_k + R_z(Ψ_k)·d_k,    Ψ_{k+1} = Ψ_k + ψ_k
//! ```
//!
//! so that the path's world frame is the first stance's. Before the first anchor and after the
//! last the foot stands: its position is held.
//!
//! The reference is aligned by the rigid motion (rotation and translation, Kabsch's least
//! squares in 2-D) that brings the path closest to it over the samples both cover, mirrored or
//! not, whichever fits better (a motion-capture frame may be left-handed against Z up, as
//! PyShoe's VICON frame is). The RMS horizontal error and the final position's error are
//! taken after that one alignment.

use serde::Serialize;

use crate::compare::Footfall;
use crate::error::{Error, Result};
use crate::recording::Recording;
use crate::schema;
use crate::strapdown3d::heading_rad;
use crate::strides::{Gait, GaitOptions, Method};

/// The foot's path over a recording (`gaitcal trajectory`), sample by sample.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Trajectory3d {
    /// `gaitcal.trajectory.v1`.
    pub schema: &'static str,
    /// The recording.
    pub path: String,
    /// The 3-D method (`3d` or `ekf`).
    pub method: Method,
    /// The sensitivity the strides were integrated at.
    pub sensitivity: f64,
    /// The strides chained.
    pub strides: usize,
    /// Time of each sample (s).
    pub time_s: Vec<f64>,
    /// Position per sample, in the first stance's frame (m): X forward at the first stance,
    /// Y left, Z up.
    pub x_m: Vec<f64>,
    /// See [`Trajectory3d::x_m`].
    pub y_m: Vec<f64>,
    /// See [`Trajectory3d::x_m`].
    pub z_m: Vec<f64>,
    /// The heading of the IMU's x axis per sample (deg, from X toward Y, unwrapped).
    pub heading_deg: Vec<f64>,
    /// The last position (m).
    pub final_m: [f64; 3],
    /// The horizontal path length, summed over the strides' net displacements (m).
    pub horizontal_path_m: f64,
    /// The agreement with a reference path, when one was given.
    pub reference: Option<PathAgreement>,
    /// What the preparation found worth knowing.
    pub warnings: Vec<String>,
}

/// A path against a reference path after a rigid 2-D alignment.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PathAgreement {
    /// The reference samples within the path's time span, each paired with the path
    /// interpolated at its time.
    pub samples: usize,
    /// Whether the reference is mirrored against the path (a left-handed frame).
    pub mirrored: bool,
    /// The rotation that aligns the path to the reference (deg).
    pub rotation_deg: f64,
    /// The translation after it (m).
    pub translation_m: [f64; 2],
    /// The RMS horizontal distance between the aligned path and the reference (m).
    pub rms_m: f64,
    /// The largest of those distances (m).
    pub max_m: f64,
    /// The distance at the last paired sample (m): the final position's error.
    pub final_m: f64,
    /// The reference's own horizontal path length over the paired samples (m).
    pub reference_path_m: f64,
}

/// The path of a recording at `sensitivity`, its strides integrated by `method` (3-D) and
/// chained by heading (module docs), with its agreement with a `reference` path when given.
pub fn recording_trajectory(
    recording: &Recording,
    options: &GaitOptions,
    sensitivity: f64,
    method: Method,
    reference: Option<&[Footfall]>,
) -> Result<Trajectory3d> {
    if method == Method::Sagittal {
        return Err(Error::invalid(
            "a path in plan view needs the heading, which the sagittal (2d) method does not \
             know: take 3d or ekf",
        ));
    }
    let gait = Gait::new(recording, options)?;
    let strides = gait.stride_paths(sensitivity, method)?;
    let n = recording.len();
    let mut position = vec![[0.0; 3]; n];
    let mut heading = vec![0.0; n];
    let (mut at, mut psi, mut horizontal) = ([0.0; 3], 0.0_f64, 0.0);
    let mut filled = 0;
    for (k, s) in strides.iter().enumerate() {
        let (sin, cos) = psi.sin_cos();
        let world = |p: [f64; 3]| {
            [
                at[0] + cos * p[0] - sin * p[1],
                at[1] + sin * p[0] + cos * p[1],
                at[2] + p[2],
            ]
        };
        // Before the first stride the foot stands where the first stride starts.
        let first_heading = s.points.first().map_or(0.0, |p| psi + p.heading_rad());
        // (A stride starts where the previous ends: its first sample is overwritten.)
        let before = filled.min(s.start)..s.start;
        heading[before.clone()].fill(first_heading);
        position[before].fill(world([0.0; 3]));
        for (j, p) in s.points.iter().enumerate() {
            position[s.start + j] = world(p.position_m);
            heading[s.start + j] = psi + p.heading_rad();
        }
        filled = s.start + s.points.len();
        let d = s.points.last().map_or([0.0; 3], |p| p.position_m);
        horizontal += d[0].hypot(d[1]);
        at = world(d);
        if let (Some(end), Some(next)) = (s.points.last(), strides.get(k + 1)) {
            psi += heading_rad(&(end.attitude * next.initial_attitude.inverse()));
        }
    }
    let last_heading = heading[..filled].last().copied().unwrap_or(0.0);
    position[filled..].fill(at);
    heading[filled..].fill(last_heading);
    let heading_deg = unwrap_deg(&heading);
    let mut trajectory = Trajectory3d {
        schema: schema::TRAJECTORY,
        path: gait.name().to_string(),
        method,
        sensitivity,
        strides: strides.len(),
        time_s: (0..n).map(|i| gait.time_s(i)).collect(),
        x_m: position.iter().map(|p| p[0]).collect(),
        y_m: position.iter().map(|p| p[1]).collect(),
        z_m: position.iter().map(|p| p[2]).collect(),
        heading_deg,
        final_m: at,
        horizontal_path_m: horizontal,
        reference: None,
        warnings: gait.warnings().to_vec(),
    };
    if let Some(r) = reference {
        trajectory.reference = Some(trajectory.agreement_with(r)?);
    }
    Ok(trajectory)
}

/// Angles (rad) in degrees, unwrapped: no jump of more than 180° between samples.
fn unwrap_deg(rad: &[f64]) -> Vec<f64> {
    let mut out = Vec::with_capacity(rad.len());
    let mut offset = 0.0;
    let mut prev: Option<f64> = None;
    for &a in rad {
        let mut d = a.to_degrees();
        if let Some(p) = prev {
            while d + offset - p > 180.0 {
                offset -= 360.0;
            }
            while d + offset - p < -180.0 {
                offset += 360.0;
            }
        }
        d += offset;
        prev = Some(d);
        out.push(d);
    }
    out
}

impl Trajectory3d {
    /// The position at time `t_s` by linear interpolation, None outside the samples.
    fn at(&self, t_s: f64) -> Option<[f64; 2]> {
        let t = &self.time_s;
        if t.is_empty() || t_s < t[0] || t_s > t[t.len() - 1] {
            return None;
        }
        let i = t.partition_point(|&v| v <= t_s).clamp(1, t.len() - 1);
        let w = (t_s - t[i - 1]) / (t[i] - t[i - 1]);
        let lerp = |v: &[f64]| v[i - 1] + w * (v[i] - v[i - 1]);
        Some([lerp(&self.x_m), lerp(&self.y_m)])
    }

    /// The agreement with a reference path: each reference sample within the path's time
    /// span paired with the path at its time, then the rigid 2-D alignment (module docs).
    pub fn agreement_with(&self, reference: &[Footfall]) -> Result<PathAgreement> {
        let (ours, theirs): (Vec<[f64; 2]>, Vec<[f64; 2]>) = reference
            .iter()
            .filter_map(|r| {
                self.at(r.time_s)
                    .map(|p| (p, [r.position_m[0], r.position_m[1]]))
            })
            .unzip();
        if ours.len() < 3 {
            return Err(Error::invalid(format!(
                "the reference has {} samples within the recording's time span ({:.3}–{:.3} \
                 s): a path needs at least 3 to be aligned; is it in the recording's clock?",
                ours.len(),
                self.time_s.first().copied().unwrap_or(0.0),
                self.time_s.last().copied().unwrap_or(0.0)
            )));
        }
        let mirror = |p: &[[f64; 2]]| p.iter().map(|q| [q[0], -q[1]]).collect::<Vec<_>>();
        let proper = Rigid2::fit(&ours, &theirs);
        let mirrored = Rigid2::fit(&mirror(&ours), &theirs);
        let (fit, is_mirrored, from) = match mirrored.rms_m < proper.rms_m {
            true => (mirrored, true, mirror(&ours)),
            false => (proper, false, ours),
        };
        let distances: Vec<f64> = from
            .iter()
            .zip(&theirs)
            .map(|(p, r)| {
                let q = fit.apply(*p);
                (q[0] - r[0]).hypot(q[1] - r[1])
            })
            .collect();
        Ok(PathAgreement {
            samples: theirs.len(),
            mirrored: is_mirrored,
            rotation_deg: fit.angle_rad.to_degrees(),
            translation_m: fit.translation_m,
            rms_m: fit.rms_m,
            max_m: distances.iter().copied().fold(0.0, f64::max),
            final_m: distances.last().copied().unwrap_or(0.0),
            reference_path_m: theirs
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .sum(),
        })
    }

    /// One row a sample: `time_s,x_m,y_m,z_m,heading_deg`.
    pub fn csv(&self) -> String {
        let mut out = String::from("time_s,x_m,y_m,z_m,heading_deg\n");
        for i in 0..self.time_s.len() {
            out.push_str(&format!(
                "{},{},{},{},{}\n",
                self.time_s[i], self.x_m[i], self.y_m[i], self.z_m[i], self.heading_deg[i]
            ));
        }
        out
    }
}

impl PathAgreement {
    /// A point of the path (x, y) in the reference's frame: mirrored if the reference is, then
    /// turned and moved by the alignment.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let p = if self.mirrored { [p[0], -p[1]] } else { p };
        Rigid2 {
            angle_rad: self.rotation_deg.to_radians(),
            translation_m: self.translation_m,
            rms_m: self.rms_m,
        }
        .apply(p)
    }
}

/// A rigid motion of the plane, `q = R(θ)·p + t`, fitted by least squares (Kabsch, Umeyama
/// without scale): θ = atan2(Σ p̃ × r̃, Σ p̃ · r̃) over the centred pairs, t = r̄ − R(θ)·p̄.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Rigid2 {
    angle_rad: f64,
    translation_m: [f64; 2],
    rms_m: f64,
}

impl Rigid2 {
    fn fit(from: &[[f64; 2]], to: &[[f64; 2]]) -> Self {
        let n = from.len() as f64;
        let centroid = |p: &[[f64; 2]]| {
            let s = p.iter().fold([0.0, 0.0], |a, q| [a[0] + q[0], a[1] + q[1]]);
            [s[0] / n, s[1] / n]
        };
        let (a, b) = (centroid(from), centroid(to));
        let (mut cross, mut dot) = (0.0, 0.0);
        for (p, r) in from.iter().zip(to) {
            let (p, r) = ([p[0] - a[0], p[1] - a[1]], [r[0] - b[0], r[1] - b[1]]);
            cross += p[0] * r[1] - p[1] * r[0];
            dot += p[0] * r[0] + p[1] * r[1];
        }
        let angle_rad = cross.atan2(dot);
        let (sin, cos) = angle_rad.sin_cos();
        let translation_m = [
            b[0] - (cos * a[0] - sin * a[1]),
            b[1] - (sin * a[0] + cos * a[1]),
        ];
        let mut fit = Self {
            angle_rad,
            translation_m,
            rms_m: 0.0,
        };
        let ss: f64 = from
            .iter()
            .zip(to)
            .map(|(p, r)| {
                let q = fit.apply(*p);
                (q[0] - r[0]).powi(2) + (q[1] - r[1]).powi(2)
            })
            .sum();
        fit.rms_m = (ss / n).sqrt();
        fit
    }

    fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        let (sin, cos) = self.angle_rad.sin_cos();
        [
            cos * p[0] - sin * p[1] + self.translation_m[0],
            sin * p[0] + cos * p[1] + self.translation_m[1],
        ]
    }
}

#[cfg(test)]
#[path = "trajectory_tests.rs"]
mod tests;
