//! The accelerometer in stance: the check against g₀ and the in-use correction.

use crate::hint::Hint;
use serde::Serialize;

use super::offset::RestMeans;
use super::{GaitOptions, GaitPlan};
use crate::stats::{median, median_midpoint, norm3};

/// The median |f̄| over the rests, the brief ones left out when there are others: a brief
/// stance's one sample reads the foot's acceleration at its stillest instant too (10.9 m/s²
/// over the brisk walk's brief stances, 9.80 over its rested ones).
pub(super) fn rest_gravity_of(gravity: impl Iterator<Item = f64>, brief: &[bool]) -> f64 {
    let all: Vec<(f64, bool)> = gravity.zip(brief.iter().copied()).collect();
    let rested: Vec<f64> = all.iter().filter(|(_, b)| !b).map(|(g, _)| *g).collect();
    if rested.is_empty() {
        median(all.iter().map(|(g, _)| *g).collect())
    } else {
        median(rested)
    }
}

/// What is wrong with a recording whose accelerometer does not read gravity at rest, if it
/// does not; the caller says which recording.
pub(super) fn check_rest_gravity(
    rest_gravity: f64,
    options: &GaitOptions,
) -> std::result::Result<(), String> {
    if rest_gravity.is_nan() || rest_gravity <= 0.1 * options.g0 {
        return Err(format!(
            "the accelerometer reads {rest_gravity:.3} m/s² at rest, not gravity: is it \
             recorded, and mapped to the right columns and unit ({}, {})?",
            Hint::Format,
            Hint::Map
        ));
    }
    Ok(())
}

/// How far from up the sensor's z axis may point at rest before the frame is taken for a
/// z-down one (cos 120°): a foot IMU mounted tilted on the shoe (the shared SensorConnect
/// IMU's 30–50°) stays well inside it, and one whose z reads gravity from below is upside down.
const Z_DOWN_COS: f64 = -0.5;

/// A warning when the accelerometer reads gravity from below at rest (the median over the rests
/// of f̄_z/|f̄| under [`Z_DOWN_COS`]): a z-down frame (x forward, y right, z down, as NED IMUs
/// give it), in which the sagittal strides integrate the wrong sign of pitch and the pitch axis
/// is y negated. Turning it into gaitcal's frame (x forward, y left, z up) is a half turn about
/// x: y and z negated, of both sensors.
pub(super) fn z_down_warning(rest: &RestMeans) -> Option<String> {
    let cos: Vec<f64> = rest
        .means
        .iter()
        .map(|f| f[2] / norm3(*f))
        .filter(|c| c.is_finite())
        .collect();
    if cos.is_empty() {
        return None;
    }
    let c = median(cos);
    (c < Z_DOWN_COS).then(|| {
        format!(
            "the accelerometer reads gravity from below at rest (its z axis {:.0}° from up): a \
             z-down frame (x forward, y right, z down)? gaitcal's is x forward, y left, z up, \
             which the 2-D strides and the pitch axis assume; turn it by negating y and z of \
             both sensors ({}, and gyro_y, gyro_z, acc_y likewise)",
            c.clamp(-1.0, 1.0).acos().to_degrees(),
            Hint::Map.with("acc_z=COLUMN:UNIT:-1"),
        )
    })
}

/// Which samples the accelerometer check reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RestSamples {
    /// The stillest 0.3 s of every standing period (a stance of 0.5 s or more).
    StandingPeriods,
    /// The stillest 0.1 s of every stance, when the recording has no standing period.
    Stances,
}

/// What the accelerometer reads at rest, against g₀ (the in-use check). It reads the stillest
/// samples there are: in fast walking a stance is short and not quite still, and its mean
/// specific force holds the foot's acceleration (PyShoe's fast trial: +1.6 % over the
/// stances' middle halves, against −0.1 % standing).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GravityCheck {
    /// The samples read.
    pub read_from: RestSamples,
    /// |f̄| over each of them (m/s²).
    pub stance_norms_mps2: Vec<f64>,
    /// Their median (m/s²).
    pub median_mps2: f64,
    /// (median − g₀)/g₀, in per cent.
    pub error_pct: f64,
    /// Set when the error exceeds 1 %.
    pub warning: Option<String>,
}

/// The model of an [`AccCorrection`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AccModel {
    /// Offset and gain per axis.
    Full,
    /// One offset along the stances' gravity (gain 1).
    Offset,
}

impl std::fmt::Display for AccModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            Self::Full => "full",
            Self::Offset => "offset",
        })
    }
}

/// The in-use accelerometer correction `f = gain·(f_recorded − offset)`, after Lötters et al.
/// (1998): in every stance |f| = g₀.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AccCorrection {
    /// Per-axis offset (m/s²).
    pub offset_mps2: [f64; 3],
    /// Per-axis gain.
    pub gain: [f64; 3],
    /// `full` (offset and gain per axis) or `offset` (one offset along the stances' gravity:
    /// the postures did not span enough orientations for the full model).
    pub model: AccModel,
    /// Condition number of the full model's normal equations.
    pub condition: f64,
    /// RMS of |f| − g₀ over the stances after the correction (m/s²).
    pub residual_rms_mps2: f64,
}

impl GaitPlan {
    /// The accelerometer in stance against g₀.
    pub fn gravity_check(&self) -> GravityCheck {
        let RestMeans { means, standing } = &self.rest_means;
        let stance_norms: Vec<f64> = means.iter().map(|m| norm3(*m)).collect();
        let median = median_midpoint(stance_norms.clone());
        let error_pct = (median / self.options.g0 - 1.0) * 100.0;
        let warning = (error_pct.abs() > 1.0).then(|| {
            format!(
                "the accelerometer reads {median:.3} m/s² in stance, {error_pct:+.1} % from g = {}: \
                 check its calibration (or apply the in-use correction)",
                self.options.g0
            )
        });
        GravityCheck {
            read_from: if *standing {
                RestSamples::StandingPeriods
            } else {
                RestSamples::Stances
            },
            stance_norms_mps2: stance_norms,
            median_mps2: median,
            error_pct,
            warning,
        }
    }

    /// The in-use accelerometer correction from the stances (Lötters et al., 1998): offset and
    /// gain per axis by Gauss–Newton least squares on `|gain·(f̄ − offset)| = g₀`, when the
    /// stance postures span enough orientations (condition number below 1e6).
    ///
    /// Otherwise postures that barely differ tell only the error along their gravity, which a
    /// common gain or an offset along the mean stance direction `u` would explain equally well
    /// in stance. gaitcal takes the offset, `f = f_recorded − c·u` with c by least squares on
    /// `|f̄ − c·u| = g₀`: a MEMS accelerometer's zero-g offset drifts with temperature and
    /// mounting by tens of mg, where its sensitivity drifts by hundredths of a per cent per
    /// kelvin, so a few per cent of |f| is far likelier an offset than a gain (`docs/method.md`,
    /// "The accelerometer check").
    pub fn accel_correction(&self) -> AccCorrection {
        let g0 = self.options.g0;
        let means = &self.stance_means;
        let residual = |o: [f64; 3], k: [f64; 3]| {
            (means
                .iter()
                .map(|m| (norm3([0, 1, 2].map(|i| k[i] * (m[i] - o[i]))) - g0).powi(2))
                .sum::<f64>()
                / means.len() as f64)
                .sqrt()
        };
        let common = {
            let (s1, s2) = means.iter().fold((0.0, 0.0), |(a, b), m| {
                (a + norm3(*m), b + norm3(*m).powi(2))
            });
            g0 * s1 / s2
        };
        // Gauss–Newton on p = (offset, gain), from (0, common gain).
        let mut p = nalgebra::SVector::<f64, 6>::from_column_slice(&[
            0.0, 0.0, 0.0, common, common, common,
        ]);
        let mut condition = f64::INFINITY;
        let mut ok = means.len() >= 6;
        for _ in 0..50 {
            if !ok {
                break;
            }
            let mut jtj = nalgebra::SMatrix::<f64, 6, 6>::zeros();
            let mut jtr = nalgebra::SVector::<f64, 6>::zeros();
            for m in means {
                let c = [0, 1, 2].map(|i| p[3 + i] * (m[i] - p[i]));
                let r = norm3(c);
                if r == 0.0 {
                    continue;
                }
                let mut j = nalgebra::SVector::<f64, 6>::zeros();
                for i in 0..3 {
                    j[i] = -c[i] / r * p[3 + i];
                    j[3 + i] = c[i] / r * (m[i] - p[i]);
                }
                jtj += j * j.transpose();
                jtr += j * (r - g0);
            }
            // A bounded SVD: nalgebra's default iterates without end on a NaN matrix (an
            // accelerometer that reads zero gives one).
            let Some(svd) = jtj
                .iter()
                .all(|v| v.is_finite())
                .then(|| jtj.try_svd(false, false, f64::EPSILON, 1000))
                .flatten()
            else {
                ok = false;
                break;
            };
            let (max, min) = (svd.singular_values.max(), svd.singular_values.min());
            condition = if min > 0.0 { max / min } else { f64::INFINITY };
            if condition > 1e6 {
                ok = false;
                break;
            }
            match jtj.lu().solve(&jtr) {
                Some(step) => {
                    p -= step;
                    if step.norm() < 1e-12 {
                        break;
                    }
                }
                None => ok = false,
            }
        }
        let (o, k) = ([p[0], p[1], p[2]], [p[3], p[4], p[5]]);
        if ok && k.iter().all(|v| v.is_finite() && *v > 0.5 && *v < 2.0) {
            AccCorrection {
                offset_mps2: o,
                gain: k,
                model: AccModel::Full,
                condition,
                residual_rms_mps2: residual(o, k),
            }
        } else {
            let o = offset_along_gravity(means, g0);
            AccCorrection {
                offset_mps2: o,
                gain: [1.0; 3],
                model: AccModel::Offset,
                condition,
                residual_rms_mps2: residual(o, [1.0; 3]),
            }
        }
    }
}

/// The offset `c·u` along the mean direction u of the stance means `m_j` that makes
/// `|m_j − c·u| = g₀` in the least-squares sense (Gauss–Newton on c, from `|m̄| − g₀`).
pub(crate) fn offset_along_gravity(means: &[[f64; 3]], g0: f64) -> [f64; 3] {
    let sum = means.iter().fold(nalgebra::Vector3::zeros(), |a, m| {
        a + nalgebra::Vector3::from(*m)
    });
    let Some(u) = sum.try_normalize(1e-12) else {
        return [0.0; 3];
    };
    let mut c = sum.norm() / means.len() as f64 - g0;
    for _ in 0..20 {
        let (mut num, mut den) = (0.0, 0.0);
        for m in means {
            let d = nalgebra::Vector3::from(*m) - u * c;
            let r = d.norm();
            if r == 0.0 {
                continue;
            }
            let j = -d.dot(&u) / r;
            num += j * (r - g0);
            den += j * j;
        }
        if den == 0.0 {
            break;
        }
        let step = num / den;
        c -= step;
        if step.abs() < 1e-12 {
            break;
        }
    }
    let o = u * c;
    [o.x, o.y, o.z]
}
