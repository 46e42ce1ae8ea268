//! The Ferraris calibration of a six-axis IMU from one session (Ferraris, Grimaldi and Parvis,
//! "Procedure for effortless in-field calibration of three-axial rate gyro and
//! accelerometers", Sensors and Materials 1995; what imucal's `FerrarisCalibration` does):
//! six static poses, each axis up and down, and three turns of a known angle, one about each
//! axis.
//!
//! The model of each sensor is a reading `u = M·x + b`: `x` the true specific force (m/s²) or
//! rate (rad/s) in the accelerometer's frame, `M` a 3×3 matrix of gains (its diagonal) and
//! misalignments (off the diagonal), `b` the offset. Calibrated values are `x = M⁻¹(u − b)`.
//!
//! * **Accelerometer.** In pose `i±` the true specific force is `±g·eᵢ`, so the six pose means
//!   are `u_{i±} = ±g·M·eᵢ + b`. Their least-squares solution is `b = (1/6)·Σ u` and
//!   `M·eᵢ = (u_{i+} − u_{i−})/(2g)` (Ferraris Eq. 21–23).
//! * **Gyroscope.** The offset `b_g` is the mean over the six still poses; a turn of angle θ
//!   about axis `i` integrates to `∫(u − b_g) dt = θ·M_g·eᵢ`, one column of `M_g` per turn
//!   (Ferraris Eq. 26–27). imucal also fits the gyroscope's sensitivity to acceleration;
//!   gaitcal does not (it is below the noise of a foot IMU's turns).

use std::ops::Range;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Location, Num, Result};
use crate::recording::Recording;
use crate::schema;
use crate::stats::{mean, norm3};

/// The largest condition number of a calibration's gain-and-misalignment matrix. A MEMS
/// sensor's gains lie within ±20 % of nominal (condition ≤ 1.2/0.8 = 1.5) and its axes within a
/// few degrees of square; 3 leaves room for both. A matrix beyond it inverts a turn that did not
/// turn, or a pose given as a turn, into a gain of thousands on one axis.
pub const MAX_MATRIX_CONDITION: f64 = 3.0;

/// A six-axis IMU's calibration, `gaitcal.imu6.v1`: `x = M⁻¹(u − b)` for both sensors, in the
/// units a recording is read in (m/s², rad/s), matrices row by row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuCalibration {
    /// Always [`schema::IMU6`].
    pub schema: String,
    /// Accelerometer offset `b_a` (m/s²).
    pub acc_offset_mps2: [f64; 3],
    /// Accelerometer gain-and-misalignment matrix `M_a` (reading per true value).
    pub acc_matrix: [[f64; 3]; 3],
    /// Gyroscope offset `b_g` (rad/s).
    pub gyro_offset_radps: [f64; 3],
    /// Gyroscope gain-and-misalignment matrix `M_g`.
    pub gyro_matrix: [[f64; 3]; 3],
    /// Gravity used for the poses (m/s²).
    pub g0: f64,
}

/// What the calibration found, and how well it explains its own session.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FerrarisReport {
    /// The calibration.
    pub calibration: ImuCalibration,
    /// |f| of each calibrated static pose (x+, x−, y+, y−, z+, z−), m/s².
    pub pose_norms_mps2: [f64; 6],
    /// The largest |f|/g − 1 over the poses (%).
    pub pose_error_pct: f64,
    /// Each calibrated turn integrated about its own axis (deg).
    pub turn_angles_deg: [f64; 3],
    /// Each calibrated turn's largest angle about the other two axes (deg).
    pub turn_cross_deg: [f64; 3],
    /// Anything to know.
    pub warnings: Vec<String>,
}

const POSES: [&str; 6] = ["x_p", "x_a", "y_p", "y_a", "z_p", "z_a"];
const TURNS: [&str; 3] = ["x_rot", "y_rot", "z_rot"];

fn matrix(m: &[[f64; 3]; 3]) -> Matrix3<f64> {
    Matrix3::from_fn(|r, c| m[r][c])
}

fn rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|r| [0, 1, 2].map(|c| m[(r, c)]))
}

/// The condition number of a 3×3 matrix (its largest singular value over its smallest);
/// infinite when singular or not finite.
fn condition(m: &Matrix3<f64>) -> f64 {
    if !m.iter().all(|v| v.is_finite()) {
        return f64::INFINITY;
    }
    let sv = m.singular_values();
    let (hi, lo) = (sv.max(), sv.min());
    if lo > 0.0 { hi / lo } else { f64::INFINITY }
}

impl ImuCalibration {
    /// An error unless this is a calibration of a real IMU: finite offsets within a body-worn
    /// IMU's range, gain matrices no worse conditioned than `MAX_MATRIX_CONDITION` (3), and
    /// Earth's gravity.
    pub fn check(&self) -> Result<()> {
        use crate::units::{MAX_ACC_MPS2, MAX_GYRO_RADPS};
        for (what, m) in [
            ("accelerometer", &self.acc_matrix),
            ("gyroscope", &self.gyro_matrix),
        ] {
            let c = condition(&matrix(m));
            if c.is_nan() || c > MAX_MATRIX_CONDITION {
                return Err(Error::invalid(format!(
                    "the {what} matrix is near-singular (condition {c:.3e}, over \
                     {MAX_MATRIX_CONDITION}): no IMU's gains and axes look so; not a calibration"
                )));
            }
        }
        for (what, b, limit, unit) in [
            ("accelerometer", self.acc_offset_mps2, MAX_ACC_MPS2, "m/s²"),
            ("gyroscope", self.gyro_offset_radps, MAX_GYRO_RADPS, "rad/s"),
        ] {
            if let Some(v) = b.iter().find(|v| v.is_nan() || v.abs() > limit) {
                return Err(Error::invalid(format!(
                    "the {what} offset {v:.4e} {unit} is beyond any body-worn IMU's range \
                     (±{limit:.0} {unit}): not a calibration"
                )));
            }
        }
        if !(self.g0.is_finite() && (5.0..=20.0).contains(&self.g0)) {
            return Err(Error::invalid(format!(
                "its gravity g0 = {:.4e} m/s² is not Earth's (5 to 20 m/s²)",
                self.g0
            )));
        }
        Ok(())
    }

    /// `M⁻¹(u − b)` for every sample of both sensors: the recording in true units.
    pub fn apply(&self, rec: &Recording) -> Result<Recording> {
        let invert = |m: &[[f64; 3]; 3], what: &str| {
            matrix(m).try_inverse().ok_or_else(|| {
                Error::invalid(format!(
                    "the {what} matrix of the calibration is singular: not a calibration"
                ))
            })
        };
        let (ia, ig) = (
            invert(&self.acc_matrix, "accelerometer")?,
            invert(&self.gyro_matrix, "gyroscope")?,
        );
        let map = |data: &[Vec<f64>; 3], inv: &Matrix3<f64>, b: [f64; 3]| -> [Vec<f64>; 3] {
            let n = data[0].len();
            let mut out: [Vec<f64>; 3] = [vec![0.0; n], vec![0.0; n], vec![0.0; n]];
            for i in 0..n {
                let u = Vector3::new(data[0][i] - b[0], data[1][i] - b[1], data[2][i] - b[2]);
                let x = inv * u;
                for k in 0..3 {
                    out[k][i] = x[k];
                }
            }
            out
        };
        Ok(rec.with_samples(
            map(rec.gyro(), &ig, self.gyro_offset_radps),
            map(rec.acc(), &ia, self.acc_offset_mps2),
        ))
    }

    /// Reads a calibration file (`gaitcal.imu6.v1`).
    pub fn read(path: &std::path::Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        let cal: Self = serde_json::from_str(&text).map_err(|e| {
            Error::parse(
                Location::file(path)
                    .at_line(e.line() as u64)
                    .at_column(e.column()),
                format!("not a six-axis calibration ({}): {e}", schema::IMU6),
            )
        })?;
        if cal.schema != schema::IMU6 {
            return Err(Error::parse(
                Location::file(path),
                format!(
                    "schema '{}' is not {}: a six-axis calibration comes from \
                     `gaitcal calibrate ferraris`",
                    cal.schema,
                    schema::IMU6
                ),
            ));
        }
        cal.check()
            .map_err(|e| Error::parse(Location::file(path), e.to_string()))?;
        Ok(cal)
    }

    /// The calibration as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

/// The Ferraris calibration of `rec` from its sections: the six poses `x_p`, `x_a`, `y_p`,
/// `y_a`, `z_p`, `z_a` (axis up, axis down) and the turns `x_rot`, `y_rot`, `z_rot` of
/// `angle_deg` each (imucal's names), with gravity `g0`.
pub fn calibrate_ferraris(
    rec: &Recording,
    sections: &[(String, Range<usize>)],
    angle_deg: f64,
    g0: f64,
) -> Result<FerrarisReport> {
    if !(angle_deg.is_finite() && angle_deg.abs() > 1.0) {
        return Err(Error::invalid(format!(
            "the turns' angle must be a known angle in degrees (e.g. -360), not {angle_deg}",
            angle_deg = Num(angle_deg)
        )));
    }
    let n = rec.len();
    let section = |name: &str| -> Result<Range<usize>> {
        let r = sections
            .iter()
            .find(|(s, _)| s == name)
            .map(|(_, r)| r.clone())
            .ok_or_else(|| {
                Error::invalid(format!(
                    "no section '{name}': a Ferraris session needs {} and {}",
                    POSES.join(", "),
                    TURNS.join(", ")
                ))
            })?;
        if r.end > n {
            return Err(Error::invalid(format!(
                "section '{name}' ends at sample {} but the recording has {n}",
                r.end
            )));
        }
        Ok(r)
    };
    let mean_of =
        |data: &[Vec<f64>; 3], r: &Range<usize>| Vector3::from_fn(|k, _| mean(&data[k][r.clone()]));
    let poses: Vec<Range<usize>> = POSES.iter().map(|p| section(p)).collect::<Result<_>>()?;
    for (name, r) in POSES.iter().zip(&poses) {
        super::update::check_still(rec, name, r)?;
    }
    let acc: Vec<Vector3<f64>> = poses.iter().map(|r| mean_of(rec.acc(), r)).collect();
    let b_a = acc.iter().sum::<Vector3<f64>>() / 6.0;
    let m_a = Matrix3::from_columns(&[0, 1, 2].map(|i| (acc[2 * i] - acc[2 * i + 1]) / (2.0 * g0)));
    let inv_a = m_a.try_inverse().ok_or_else(|| {
        Error::invalid("the six poses do not span three axes: is each section one axis up or down?")
    })?;
    let b_g = poses
        .iter()
        .map(|r| mean_of(rec.gyro(), r))
        .sum::<Vector3<f64>>()
        / 6.0;
    let dt = 1.0 / rec.rate_hz();
    let theta = angle_deg.to_radians();
    let integrals: Vec<Vector3<f64>> = TURNS
        .iter()
        .map(|t| {
            let r = section(t)?;
            let g = rec.gyro();

            Ok(Vector3::from_fn(|k, _| {
                g[k][r.clone()].iter().map(|v| v - b_g[k]).sum::<f64>() * dt
            }))
        })
        .collect::<Result<_>>()?;
    let m_g = Matrix3::from_columns(&[0, 1, 2].map(|i| integrals[i] / theta));
    let c = condition(&m_g);
    if c.is_nan() || c > MAX_MATRIX_CONDITION {
        // The turn whose integral is the smallest is the one that did not turn.
        let weak = (0..3)
            .min_by(|&a, &b| integrals[a].norm().total_cmp(&integrals[b].norm()))
            .unwrap_or(0);
        return Err(Error::invalid(format!(
            "the gyroscope matrix would be near-singular (condition {c:.3e}, over \
             {MAX_MATRIX_CONDITION}): the section '{}' turns by only {:.2}° where {angle_deg}° \
             were given (a section of a few samples, a still pose given as a turn, or a turn \
             cut short): give each turn section from rest to rest",
            TURNS[weak],
            integrals[weak].norm().to_degrees(),
            angle_deg = Num(angle_deg)
        )));
    }
    for t in TURNS {
        let g = rec.gyro();
        let rates: Vec<f64> = section(t)?
            .map(|i| norm3([0, 1, 2].map(|k| g[k][i] - b_g[k])))
            .collect();
        super::turn::check_turn_ends(&format!("'{t}'"), &rates)?;
    }
    let inv_g = m_g.try_inverse().ok_or_else(|| {
        Error::invalid("the three turns do not span three axes: is each one about its own axis?")
    })?;
    let pose_norms_mps2 = [0, 1, 2, 3, 4, 5].map(|k| {
        let x = inv_a * (acc[k] - b_a);
        norm3([x[0], x[1], x[2]])
    });
    let pose_error_pct = pose_norms_mps2
        .iter()
        .map(|v| (v / g0 - 1.0).abs() * 100.0)
        .fold(0.0, f64::max);
    let turned: Vec<Vector3<f64>> = integrals.iter().map(|i| inv_g * i).collect();
    let turn_angles_deg = [0, 1, 2].map(|i| turned[i][i].to_degrees());
    let turn_cross_deg = [0, 1, 2].map(|i| {
        (0..3)
            .filter(|&k| k != i)
            .map(|k| turned[i][k].to_degrees().abs())
            .fold(0.0, f64::max)
    });
    let mut warnings = Vec::new();
    if pose_error_pct > 0.5 {
        warnings.push(format!(
            "a calibrated static pose reads {pose_error_pct:.2} % from g: a pose was not one \
             axis straight up or down, or not still"
        ));
    }
    let motion = poses
        .iter()
        .zip(POSES)
        .map(|(r, name)| {
            let g = mean_of(rec.gyro(), r) - b_g;
            (name, g.norm().to_degrees())
        })
        .filter(|(_, dps)| *dps > 1.0)
        .map(|(name, dps)| format!("{name} ({dps:.1} deg/s)"))
        .collect::<Vec<_>>();
    if !motion.is_empty() {
        warnings.push(format!(
            "still sections that turn: {}; the gyroscope offset averages them",
            motion.join(", ")
        ));
    }
    Ok(FerrarisReport {
        calibration: ImuCalibration {
            schema: schema::IMU6.to_string(),
            acc_offset_mps2: [b_a[0], b_a[1], b_a[2]],
            acc_matrix: rows(&m_a),
            gyro_offset_radps: [b_g[0], b_g[1], b_g[2]],
            gyro_matrix: rows(&m_g),
            g0,
        },
        pose_norms_mps2,
        pose_error_pct,
        turn_angles_deg,
        turn_cross_deg,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A simulated session of an IMU with known matrices and offsets: six still poses and three
    /// 360° turns (a raised cosine of rate), recovered to 1e-3 and applied back to the truth.
    #[test]
    fn a_known_imu_is_recovered() {
        let fs = 100.0;
        let g0 = 9.81;
        let m_a = Matrix3::new(1.02, 0.01, -0.02, -0.015, 0.97, 0.005, 0.02, -0.01, 1.01);
        let b_a = Vector3::new(0.3, -0.2, 0.15);
        let m_g = Matrix3::new(1.05, 0.02, 0.0, -0.01, 0.96, 0.03, 0.015, -0.02, 1.03);
        let b_g = Vector3::new(0.01, -0.02, 0.005);
        let (mut gyro, mut acc): ([Vec<f64>; 3], [Vec<f64>; 3]) = Default::default();
        let mut sections = Vec::new();
        let push = |w: Vector3<f64>,
                    f: Vector3<f64>,
                    gyro: &mut [Vec<f64>; 3],
                    acc: &mut [Vec<f64>; 3]| {
            let (uw, uf) = (m_g * w + b_g, m_a * f + b_a);
            for k in 0..3 {
                gyro[k].push(uw[k]);
                acc[k].push(uf[k]);
            }
        };
        for (i, name) in POSES.iter().enumerate() {
            let mut f = Vector3::zeros();
            f[i / 2] = if i % 2 == 0 { g0 } else { -g0 };
            let start = gyro[0].len();
            for _ in 0..200 {
                push(Vector3::zeros(), f, &mut gyro, &mut acc);
            }
            sections.push((name.to_string(), start..gyro[0].len()));
        }
        let theta = -360_f64.to_radians();
        let steps = 400;
        for (i, name) in TURNS.iter().enumerate() {
            let start = gyro[0].len();
            for k in 0..steps {
                // ∫ rate dt = θ: rate = θ/T·(1 − cos 2πt/T).
                let t = k as f64 / steps as f64;
                let mut w = Vector3::zeros();
                w[i] = theta * fs / steps as f64 * (1.0 - (2.0 * std::f64::consts::PI * t).cos());
                let mut f = Vector3::zeros();
                f[(i + 1) % 3] = g0;
                push(w, f, &mut gyro, &mut acc);
            }
            sections.push((name.to_string(), start..gyro[0].len()));
        }
        let rec = Recording::new("session", fs, gyro, acc).unwrap();
        let r = calibrate_ferraris(&rec, &sections, -360.0, g0).unwrap();
        let c = &r.calibration;
        assert!(
            (matrix(&c.acc_matrix) - m_a).abs().max() < 1e-9,
            "{:?}",
            c.acc_matrix
        );
        assert!(
            (matrix(&c.gyro_matrix) - m_g).abs().max() < 1e-3,
            "{:?}",
            c.gyro_matrix
        );
        assert!((Vector3::from(c.acc_offset_mps2) - b_a).abs().max() < 1e-9);
        assert!((Vector3::from(c.gyro_offset_radps) - b_g).abs().max() < 1e-9);
        assert!(r.pose_error_pct < 1e-6 && r.warnings.is_empty(), "{r:?}");
        assert!(r.turn_angles_deg.iter().all(|a| (a + 360.0).abs() < 1e-6));
        // Applied to the raw session, the poses read ±g along their own axis.
        let fixed = c.apply(&rec).unwrap();
        let k = sections[2].1.start + 10;
        assert!((fixed.acc()[1][k] - g0).abs() < 1e-9 && fixed.acc()[0][k].abs() < 1e-9);
    }

    #[test]
    fn a_session_without_its_sections_is_refused() {
        let rec = Recording::new(
            "s",
            100.0,
            [vec![0.0; 10], vec![0.0; 10], vec![0.0; 10]],
            [vec![0.0; 10], vec![0.0; 10], vec![9.81; 10]],
        )
        .unwrap();
        let e = calibrate_ferraris(&rec, &[], -360.0, 9.81).unwrap_err();
        assert!(e.to_string().contains("no section 'x_p'"), "{e}");
        assert!(calibrate_ferraris(&rec, &[], 0.0, 9.81).is_err());
    }
}
