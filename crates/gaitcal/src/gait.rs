//! Long six-axis recordings, stride by stride: stance detection, per-stride strapdown in the
//! sagittal plane (the paper's method) and in 3-D, the accelerometer check in stance, and the
//! in-use fit over many strides.
//!
//! * **Stances** (zero velocity): samples where the largest gyroscope norm over a centred
//!   `window_s` window is below `gyro_dps`, in runs of at least `min_duration_s`. The defaults
//!   (0.05 s, 30 deg/s ≈ 0.5 rad/s, 0.06 s) are the usual angular-rate ZUPT detector of
//!   foot-mounted navigation, not tuned to any one data set.
//! * **Strides** run from anchor to anchor, one anchor per stance: its middle sample (the first
//!   stance's last sample and the last stance's first, at the ends of the recording).
//!   Anchoring mid-stance keeps the landing impacts inside the stride; anchoring at the quietest
//!   sample instead, or at the stance's edges, adds 2–15 % to the climb of
//!   `stair_up_instep.csv`. The gravity reference of a stride is the mean specific force over
//!   ±`gravity_s` around its start anchor. The anchors of a target (a targets-file row) are the
//!   quietest samples within ±0.15 s of its start and end times.
//! * The gyroscope offset is the mean over the first stance (paper §3.2), when it is at least
//!   0.5 s long (a subject standing before walking).
//! * No low-pass by default: the recordings come from digital IMUs with their own anti-alias
//!   filters, and a zero-phase low-pass smears landing impacts across the stride ends (on
//!   `stair_up_instep.csv` a 15 Hz filter adds about 5 % to the climb). `cutoff_hz` adds it.
//! * Sagittal strides use −gyro_y, acc_x, acc_z, θ₀ from gravity and the linear de-drift
//!   ([`crate::strapdown`]); 3-D strides use all six axes ([`crate::strapdown3d`]) and take
//!   gravity as the median |f̄| over the whole stances, the rests of their impact step. The
//!   accelerometer check and its correction read the stances' foot-flat middle halves. In 3-D
//!   each stride starts with yaw 0, so horizontal distances are per-stride norms and totals are
//!   sums of them (path length), while vertical displacements add directly.

use std::ops::Range;

use serde::Serialize;

use crate::calibrate::t975;
use crate::error::{Error, Location, Result, ensure_positive};
use crate::filter::{Padding, butter_lowpass, filtfilt_many};
use crate::optimize::{FminboundOptions, Status, fminbound};
use crate::recording::Recording;
use crate::segment::{StillPeriod, runs_of_at_least};
use crate::sensor::mean;
use crate::strapdown::{Drift, STANDARD_GRAVITY, Strapdown, StrapdownOptions};
use crate::strapdown3d::{Displacement3, Strapdown3d, Strapdown3dOptions};

/// The stance (zero-velocity) detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceConfig {
    /// Centred window for the largest gyroscope norm (s).
    pub window_s: f64,
    /// Largest gyroscope norm in the window (deg/s).
    pub gyro_dps: f64,
    /// Shortest stance (s).
    pub min_duration_s: f64,
}

impl Default for StanceConfig {
    fn default() -> Self {
        Self {
            window_s: 0.05,
            gyro_dps: 30.0,
            min_duration_s: 0.06,
        }
    }
}

/// Which gyroscope axes a sensitivity applies to in 3-D.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum ScaledAxes {
    /// The pitch axis only (y), the paper's single gyroscope.
    #[default]
    Pitch,
    /// All three axes (one sensitivity for a triaxial gyroscope).
    All,
}

/// The stride reconstruction: per-stride sagittal (2-D) or spatial (3-D) strapdown.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Method {
    /// The paper's sagittal method.
    Sagittal,
    /// The 3-D strapdown.
    Spatial,
}

/// Options of the stride pipeline.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaitOptions {
    /// Optional zero-phase low-pass (Hz) of all six channels; None for none (module docs).
    pub cutoff_hz: Option<f64>,
    /// The stance detector.
    pub stance: StanceConfig,
    /// Half-width of the gravity-reference window around a stride's start (s).
    pub gravity_s: f64,
    /// Gravity (m/s²).
    pub g0: f64,
    /// Velocity drift handling.
    pub drift: Drift,
    /// The 3-D tilt correction ([`crate::strapdown3d`]).
    pub tilt_correction: bool,
    /// Which axes a 3-D sensitivity scales.
    pub scaled_axes: ScaledAxes,
    /// The 3-D velocity error as a step at the landing impact, with a ramp in the horizontal
    /// axes, fitted to the stance samples at both ends of a stride ([`crate::strapdown3d`]);
    /// the 2-D method keeps the paper's ramp.
    pub impact_step: bool,
}

impl Default for GaitOptions {
    fn default() -> Self {
        Self {
            cutoff_hz: None,
            stance: StanceConfig::default(),
            gravity_s: 0.03,
            g0: STANDARD_GRAVITY,
            drift: Drift::Linear,
            tilt_correction: true,
            scaled_axes: ScaledAxes::Pitch,
            impact_step: true,
        }
    }
}

/// A recording prepared for stride-by-stride reconstruction.
#[derive(Debug, Clone)]
pub struct Gait {
    name: String,
    rate_hz: f64,
    start_s: f64,
    gyro: [Vec<f64>; 3],
    acc: [Vec<f64>; 3],
    stances: Vec<StillPeriod>,
    anchors: Vec<usize>,
    /// The gyroscope norm (rad/s), for anchors near a given time.
    norm: Vec<f64>,
    gyro_offset: [f64; 3],
    /// f̄ over the middle half of each stance (m/s²): the foot-flat posture.
    stance_means: Vec<[f64; 3]>,
    /// The median |f̄| over the whole stances (m/s²), the samples the 3-D impact step takes as
    /// rests: the gravity it subtracts ([`Gait::window`]).
    rest_gravity: f64,
    options: GaitOptions,
}

/// How far inside the first and the last stance their anchors are (s): the rest the first and
/// the last stride have for the impact step.
const EDGE_REST_S: f64 = 0.1;

/// How far from a target's time its anchor may be (s).
const ANCHOR_SEARCH_S: f64 = 0.15;

/// What the accelerometer reads in stance, against g₀ (the in-use check).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GravityCheck {
    /// |f̄| over the foot-flat middle half of each stance (m/s²).
    pub stance_norms_mps2: Vec<f64>,
    /// Their median (m/s²).
    pub median_mps2: f64,
    /// (median − g₀)/g₀, in per cent.
    pub error_pct: f64,
    /// Set when the error exceeds 1 %.
    pub warning: Option<String>,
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
    pub model: &'static str,
    /// Condition number of the full model's normal equations.
    pub condition: f64,
    /// RMS of |f| − g₀ over the stances after the correction (m/s²).
    pub residual_rms_mps2: f64,
}

impl Gait {
    /// Prepares a recording: optional low-pass, stance detection, offset, anchors.
    pub fn new(recording: &Recording, options: &GaitOptions) -> Result<Self> {
        ensure_positive("gravity window (s)", options.gravity_s)?;
        ensure_positive("stance window (s)", options.stance.window_s)?;
        ensure_positive("stance threshold (deg/s)", options.stance.gyro_dps)?;
        ensure_positive("stance duration (s)", options.stance.min_duration_s)?;
        let rate = recording.rate_hz();
        let (mut gyro, mut acc) = (recording.gyro().clone(), recording.acc().clone());
        if let Some(fc) = options.cutoff_hz {
            let c = butter_lowpass(fc, rate)?;
            let [gx, gy, gz] = filtfilt_many([&gyro[0], &gyro[1], &gyro[2]], &c, Padding::Scipy)?;
            let [ax, ay, az] = filtfilt_many([&acc[0], &acc[1], &acc[2]], &c, Padding::Scipy)?;
            (gyro, acc) = ([gx, gy, gz], [ax, ay, az]);
        }
        let n = recording.len();
        let norm: Vec<f64> = (0..n)
            .map(|i| (gyro[0][i].powi(2) + gyro[1][i].powi(2) + gyro[2][i].powi(2)).sqrt())
            .collect();
        let stances = detect_stances(&norm, rate, &options.stance);
        if stances.len() < 2 {
            return Err(Error::Segmentation {
                what: recording.name().to_string(),
                message: format!(
                    "found {} stance(s); strides need at least two (stance: gyroscope norm < {} deg/s for {} s)",
                    stances.len(),
                    options.stance.gyro_dps,
                    options.stance.min_duration_s
                ),
            });
        }
        // The offset from the first stance when it is a standing period, less 0.1 s at each
        // edge: the detector's threshold lets the start of the motion into a stance.
        let trim = (0.1 * rate).round() as usize;
        let first = stances[0].start + trim..stances[0].end.saturating_sub(trim);
        let gyro_offset = if first.len() as f64 >= 0.3 * rate {
            [0, 1, 2].map(|k| mean(&gyro[k][first.clone()]))
        } else {
            [0.0; 3]
        };
        for (axis, o) in gyro.iter_mut().zip(gyro_offset) {
            axis.iter_mut().for_each(|v| *v -= o);
        }
        // The first and last stances are where the subject stands: their anchors sit near the
        // motion, EDGE_REST_S inside, so that the first and last strides have rests too.
        let last = stances.len() - 1;
        let edge = (EDGE_REST_S * rate).round() as usize;
        let anchors = stances
            .iter()
            .enumerate()
            .map(|(k, p)| {
                let inset = edge.min((p.len() - 1) / 2);
                match k {
                    0 => p.end - 1 - inset,
                    k if k == last => p.start + inset,
                    _ => (p.start + p.end) / 2,
                }
            })
            .collect();
        let mean_of = |r: Range<usize>| [0, 1, 2].map(|k| mean(&acc[k][r.clone()]));
        let stance_means = stances.iter().map(|p| mean_of(foot_flat(p))).collect();
        let rest_gravity = median(stances.iter().map(|p| norm3(mean_of(p.range()))).collect());
        Ok(Self {
            name: recording.name().to_string(),
            rate_hz: rate,
            start_s: recording.start_s(),
            gyro,
            acc,
            stances,
            anchors,
            norm,
            gyro_offset,
            stance_means,
            rest_gravity,
            options: *options,
        })
    }

    /// The recording's name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// The stances found.
    pub fn stances(&self) -> &[StillPeriod] {
        &self.stances
    }
    /// One anchor sample per stance.
    pub fn anchors(&self) -> &[usize] {
        &self.anchors
    }
    /// The gyroscope offset removed (rad/s).
    pub fn gyro_offset_radps(&self) -> [f64; 3] {
        self.gyro_offset
    }
    /// The 3-D velocity error removed per stride: `ramp+impact` (a step at the landing, with a
    /// ramp in the horizontal axes, where the stride has rests at both ends; the ramp
    /// elsewhere), `ramp`, or `none`.
    pub fn velocity_error(&self) -> &'static str {
        match (self.options.drift, self.options.impact_step) {
            (Drift::None, _) => "none",
            (Drift::Linear, true) => "ramp+impact",
            (Drift::Linear, false) => "ramp",
        }
    }

    /// The time (s) of sample `i`.
    pub fn time_s(&self, i: usize) -> f64 {
        self.start_s + i as f64 / self.rate_hz
    }

    /// The mean specific force over ±`gravity_s` around sample `i`.
    fn gravity_at(&self, i: usize) -> [f64; 3] {
        let h = (self.options.gravity_s * self.rate_hz).round() as usize;
        let n = self.acc[0].len();
        let (lo, hi) = (i.saturating_sub(h), (i + h + 1).min(n));
        [0, 1, 2].map(|k| mean(&self.acc[k][lo..hi]))
    }

    /// The samples at rest from `i` on, `i` included (1 outside a stance), at most to `limit`.
    fn rest_after(&self, i: usize, limit: usize) -> usize {
        self.stance_at(i).map_or(1, |p| p.end.min(limit + 1) - i)
    }

    /// The samples at rest up to `i`, `i` included (1 outside a stance), at least from `limit`.
    fn rest_before(&self, i: usize, limit: usize) -> usize {
        self.stance_at(i).map_or(1, |p| i + 1 - p.start.max(limit))
    }

    fn stance_at(&self, i: usize) -> Option<&StillPeriod> {
        self.stances.iter().find(|p| p.range().contains(&i))
    }

    /// The two models of the window `i0..=i1`.
    fn window(&self, i0: usize, i1: usize) -> Result<(Strapdown, Strapdown3d)> {
        let w = i0..i1 + 1;
        let f0 = self.gravity_at(i0);
        let theta0 = f0[0].atan2(f0[2]);
        let pitch_rate: Vec<f64> = self.gyro[1][w.clone()].iter().map(|v| -v).collect();
        let sagittal = Strapdown::new(
            &pitch_rate,
            &self.acc[0][w.clone()],
            &self.acc[2][w.clone()],
            self.rate_hz,
            theta0,
            StrapdownOptions {
                g0: self.options.g0,
                drift: self.options.drift,
            },
        )?;
        let spatial = Strapdown3d::new(
            [
                &self.gyro[0][w.clone()],
                &self.gyro[1][w.clone()],
                &self.gyro[2][w.clone()],
            ],
            [
                &self.acc[0][w.clone()],
                &self.acc[1][w.clone()],
                &self.acc[2][w],
            ],
            self.rate_hz,
            f0,
            [self.rest_after(i0, i1), self.rest_before(i1, i0)],
            Strapdown3dOptions {
                // Gravity as the stances read it: the impact step has no vertical ramp to take
                // up an accelerometer error along gravity (crate::strapdown3d).
                g0: self.rest_gravity,
                drift: self.options.drift,
                tilt_correction: self.options.tilt_correction,
                impact_step: self.options.impact_step,
            },
        )?;
        Ok((sagittal, spatial))
    }

    /// The per-axis scale of a 3-D pass at sensitivity S.
    fn scale(&self, s: f64) -> [f64; 3] {
        match self.options.scaled_axes {
            ScaledAxes::Pitch => [1.0, s, 1.0],
            ScaledAxes::All => [s; 3],
        }
    }

    /// Every stride between consecutive anchors, prepared.
    pub fn strides(&self) -> Result<Vec<StrideModel>> {
        self.anchors
            .windows(2)
            .map(|a| {
                let (sagittal, spatial) = self.window(a[0], a[1])?;
                Ok(StrideModel {
                    start: a[0],
                    end: a[1],
                    sagittal,
                    spatial,
                })
            })
            .collect()
    }

    /// The stance anchor at a time (s), or else the quietest sample (smallest gyroscope norm)
    /// within ±0.15 s of it: where a target's window starts or ends.
    pub fn anchor_near(&self, t_s: f64) -> usize {
        let n = self.norm.len();
        let i = (((t_s - self.start_s) * self.rate_hz).round().max(0.0) as usize).min(n - 1);
        if self.anchors.contains(&i) {
            return i;
        }
        let h = (ANCHOR_SEARCH_S * self.rate_hz).round() as usize;
        (i.saturating_sub(h)..(i + h + 1).min(n))
            .min_by(|&a, &b| self.norm[a].total_cmp(&self.norm[b]))
            .unwrap_or(i)
    }

    /// The accelerometer in stance against g₀.
    pub fn gravity_check(&self) -> GravityCheck {
        let stance_norms: Vec<f64> = self.stance_means.iter().map(|m| norm3(*m)).collect();
        let median = median(stance_norms.clone());
        let error_pct = (median / self.options.g0 - 1.0) * 100.0;
        let warning = (error_pct.abs() > 1.0).then(|| {
            format!(
                "the accelerometer reads {median:.3} m/s² in stance, {error_pct:+.1} % from g = {}: \
                 check its calibration (or apply the in-use correction)",
                self.options.g0
            )
        });
        GravityCheck {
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
    /// kelvin, so a few per cent of |f| is far likelier an offset than a gain (README:
    /// "Accelerometer check").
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
            let svd = jtj.svd(false, false);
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
                model: "full",
                condition,
                residual_rms_mps2: residual(o, k),
            }
        } else {
            let o = offset_along_gravity(means, g0);
            AccCorrection {
                offset_mps2: o,
                gain: [1.0; 3],
                model: "offset",
                condition,
                residual_rms_mps2: residual(o, [1.0; 3]),
            }
        }
    }

    /// Reconstructs every stride at sensitivity S.
    pub fn reconstruct(&self, sensitivity: f64) -> Result<GaitReconstruction> {
        ensure_positive("sensitivity", sensitivity)?;
        let models = self.strides()?;
        let scale = self.scale(sensitivity);
        let strides: Vec<StrideRow> = models
            .iter()
            .map(|m| {
                let d2 = m.sagittal.displacement(sensitivity);
                let d3 = m.spatial.displacement(scale);
                StrideRow {
                    start_s: self.time_s(m.start),
                    end_s: self.time_s(m.end),
                    sagittal: Planar {
                        dx_m: d2.dx_m,
                        dz_m: d2.dz_m,
                    },
                    spatial: Spatial {
                        horizontal_m: d3.horizontal_m(),
                        dz_m: d3.d_m[2],
                        tilt_deg: d3.tilt_rad.map(f64::to_degrees),
                    },
                }
            })
            .collect();
        let total = |f: &dyn Fn(&StrideRow) -> (f64, f64)| {
            let (h, v) = strides
                .iter()
                .map(f)
                .fold((0.0, 0.0), |(a, b), (h, v)| (a + h, b + v));
            Totals {
                horizontal_m: h,
                vertical_m: v,
                inclination_deg: v.atan2(h).to_degrees(),
            }
        };
        Ok(GaitReconstruction {
            sensitivity,
            sagittal: total(&|s| (s.sagittal.dx_m, s.sagittal.dz_m)),
            spatial: total(&|s| (s.spatial.horizontal_m, s.spatial.dz_m)),
            strides,
        })
    }
}

/// The offset `c·u` along the mean direction u of the stance means `m_j` that makes
/// `|m_j − c·u| = g₀` in the least-squares sense (Gauss–Newton on c, from `|m̄| − g₀`).
fn offset_along_gravity(means: &[[f64; 3]], g0: f64) -> [f64; 3] {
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

/// The models of one stride.
#[derive(Debug, Clone)]
pub struct StrideModel {
    /// Start anchor (sample).
    pub start: usize,
    /// End anchor (sample).
    pub end: usize,
    /// The sagittal strapdown.
    pub sagittal: Strapdown,
    /// The 3-D strapdown.
    pub spatial: Strapdown3d,
}

/// Stances from the gyroscope norm (rad/s): the largest value over a centred window below the
/// threshold, for long enough.
fn detect_stances(norm: &[f64], rate_hz: f64, config: &StanceConfig) -> Vec<StillPeriod> {
    let n = norm.len();
    let half = ((config.window_s * rate_hz / 2.0).round() as usize).min(n);
    let threshold = config.gyro_dps.to_radians();
    // Samples above the threshold spoil every window that contains them.
    let mut spoiled = vec![false; n];
    for (i, &v) in norm.iter().enumerate() {
        if v >= threshold {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
            spoiled[lo..hi].iter_mut().for_each(|s| *s = true);
        }
    }
    runs_of_at_least(
        spoiled.iter().map(|bad| !bad),
        config.min_duration_s,
        rate_hz,
    )
}

/// The middle half of a stance, where the foot is flat: a gyroscope detector's stance also
/// holds the settling after the landing and the roll before the push-off, which move |f̄| with
/// the threshold (on `stair_up_instep.csv`, left foot, 9.78–9.88 m/s² over 15–50 deg/s for
/// the whole stance, 9.72–9.76 for its middle half).
fn foot_flat(p: &StillPeriod) -> Range<usize> {
    let q = p.len() / 4;
    p.start + q..p.end - q
}

fn norm3(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// The median (upper middle of an even count) of a non-empty list.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// A stride's sagittal displacement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Planar {
    /// Forward (m).
    pub dx_m: f64,
    /// Up (m).
    pub dz_m: f64,
}

/// A stride's 3-D displacement.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Spatial {
    /// Horizontal distance (m).
    pub horizontal_m: f64,
    /// Up (m).
    pub dz_m: f64,
    /// The tilt correction applied (deg, about world X and Y).
    pub tilt_deg: [f64; 2],
}

/// One stride.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StrideRow {
    /// Start (s).
    pub start_s: f64,
    /// End (s).
    pub end_s: f64,
    /// The sagittal method.
    pub sagittal: Planar,
    /// The 3-D strapdown.
    pub spatial: Spatial,
}

/// Totals over strides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Totals {
    /// Sum of horizontal distances (m).
    pub horizontal_m: f64,
    /// Sum of vertical displacements (m).
    pub vertical_m: f64,
    /// atan2(vertical, horizontal) (deg).
    pub inclination_deg: f64,
}

/// A whole recording reconstructed at one sensitivity.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaitReconstruction {
    /// The sensitivity used (recorded/true rate).
    pub sensitivity: f64,
    /// The strides.
    pub strides: Vec<StrideRow>,
    /// Totals of the sagittal method.
    pub sagittal: Totals,
    /// Totals of the 3-D method.
    pub spatial: Totals,
}

/// What a target's horizontal component measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Horizontal {
    /// The straight-line horizontal distance from the window's start to its end (motion
    /// capture: a stride length, or the net displacement of a turn). A targets file's `dx_m`.
    #[default]
    Net,
    /// The distance walked: the horizontal distances of the strides, summed (a walkway's
    /// length walked there and back). A whole-recording `total_distance`.
    Path,
}

/// A known displacement over part of a recording (a targets-file row).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct WindowTarget {
    /// Start (s): the nearest stance anchor is used.
    pub start_s: f64,
    /// End (s): the nearest stance anchor is used.
    pub end_s: f64,
    /// Known horizontal displacement (m), measured as `horizontal` says.
    pub dx_m: Option<f64>,
    /// Known vertical displacement (m): the sum over the window's strides.
    pub dz_m: Option<f64>,
    /// Net or path horizontal distance.
    pub horizontal: Horizontal,
}

/// Reads a targets file: a CSV with `start_s`, `end_s` and at least one of `dx_m`, `dz_m`
/// (an empty cell: not known for that row).
pub fn read_targets(path: &std::path::Path) -> Result<Vec<WindowTarget>> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let text = String::from_utf8_lossy(&bytes);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (header_line, header) = lines
        .next()
        .ok_or_else(|| Error::parse(Location::file(path), "the targets file is empty"))?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let col = |n: &str| names.iter().position(|c| *c == n);
    let hl = Location::file(path).at_line(header_line as u64 + 1);
    let (s, e) = (
        col("start_s").ok_or_else(|| Error::parse(hl.clone(), "missing column 'start_s'"))?,
        col("end_s").ok_or_else(|| Error::parse(hl.clone(), "missing column 'end_s'"))?,
    );
    let (dx, dz) = (col("dx_m"), col("dz_m"));
    if dx.is_none() && dz.is_none() {
        return Err(Error::parse(
            hl,
            "the targets file needs a dx_m or a dz_m column",
        ));
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let at = |c: usize| {
            Location::file(path)
                .at_line(i as u64 + 1)
                .at_named_column(c + 1, names[c].to_string())
        };
        let num = |c: usize| -> Result<Option<f64>> {
            match cells.get(c).copied().unwrap_or("") {
                "" => Ok(None),
                t => t
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite())
                    .map(Some)
                    .ok_or_else(|| Error::parse(at(c), format!("cannot read '{t}' as a number"))),
            }
        };
        let (start_s, end_s) = match (num(s)?, num(e)?) {
            (Some(a), Some(b)) if b > a => (a, b),
            _ => return Err(Error::parse(at(e), "each row needs start_s < end_s")),
        };
        let t = WindowTarget {
            start_s,
            end_s,
            dx_m: dx.map(num).transpose()?.flatten(),
            dz_m: dz.map(num).transpose()?.flatten(),
            horizontal: Horizontal::Net,
        };
        if t.dx_m.is_none() && t.dz_m.is_none() {
            return Err(Error::parse(at(s), "the row gives neither dx_m nor dz_m"));
        }
        out.push(t);
    }
    if out.is_empty() {
        return Err(Error::parse(
            Location::file(path),
            "the targets file has no rows",
        ));
    }
    Ok(out)
}

/// One target's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TargetResult {
    /// The target.
    pub target: WindowTarget,
    /// The anchors used (s).
    pub window_s: [f64; 2],
    /// Strides chained.
    pub strides: usize,
    /// Estimated horizontal displacement at the fitted S (m).
    pub dx_m: f64,
    /// Estimated vertical displacement at the fitted S (m).
    pub dz_m: f64,
    /// Estimated − known horizontal (m).
    pub error_dx_m: Option<f64>,
    /// Estimated − known vertical (m).
    pub error_dz_m: Option<f64>,
}

/// The in-use fit of one recording over its targets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingFit {
    /// The schema tag.
    pub schema: &'static str,
    /// The recording.
    pub path: String,
    /// The method.
    pub method: Method,
    /// The axes a 3-D sensitivity scales.
    pub scaled_axes: ScaledAxes,
    /// The 3-D velocity error removed ([`Gait::velocity_error`]).
    pub velocity_error: &'static str,
    /// The bracket searched.
    pub bracket: [f64; 2],
    /// The sensitivity (recorded/true rate) that minimises the summed squared error.
    pub sensitivity: f64,
    /// The search status.
    pub status: &'static str,
    /// True when converged inside the bracket.
    pub converged: bool,
    /// The standard error of S from the scatter of the targets (linearised least squares);
    /// None with a single known component.
    pub sensitivity_se: Option<f64>,
    /// The Student-t 95 % interval of S from that standard error.
    pub sensitivity_ci95: Option<[f64; 2]>,
    /// d(Σ known components of the displacement)/dS at the solution (m per unit).
    pub slope_m_per_unit: f64,
    /// The RMS error over all known components at the solution (m).
    pub rms_error_m: f64,
    /// Mean and SD of the horizontal errors (m), and their mean absolute value.
    pub error_dx_mean_m: Option<f64>,
    /// SD of the horizontal errors (m).
    pub error_dx_sd_m: Option<f64>,
    /// Mean absolute horizontal error (m).
    pub error_dx_mae_m: Option<f64>,
    /// Mean vertical error (m).
    pub error_dz_mean_m: Option<f64>,
    /// SD of the vertical errors (m).
    pub error_dz_sd_m: Option<f64>,
    /// Per-target results.
    pub targets: Vec<TargetResult>,
    /// Anything to know.
    pub warnings: Vec<String>,
}

/// The windows of the targets: chained strides between the anchors nearest to each target's
/// start and end.
struct TargetWindows {
    strides: Vec<Vec<StrideModel>>,
    windows: Vec<[usize; 2]>,
}

fn target_windows(gait: &Gait, targets: &[WindowTarget]) -> Result<TargetWindows> {
    let mut strides = Vec::with_capacity(targets.len());
    let mut windows = Vec::with_capacity(targets.len());
    let margin = (ANCHOR_SEARCH_S * gait.rate_hz).round() as usize;
    for t in targets {
        let (a, b) = (gait.anchor_near(t.start_s), gait.anchor_near(t.end_s));
        if b <= a {
            return Err(Error::invalid(format!(
                "the target {:.3}–{:.3} s spans no stride between two stances",
                t.start_s, t.end_s
            )));
        }
        // The stances in between are zero-velocity updates of a multi-stride target, at their
        // middles: the first and last stances' own anchors are at their edges (the foot may
        // already be moving there), which is right only where a recording starts or ends.
        let mut anchors = vec![a];
        anchors.extend(
            gait.stances
                .iter()
                .map(|p| (p.start + p.end) / 2)
                .filter(|&k| k > a + margin && k + margin < b),
        );
        anchors.push(b);
        let chain = anchors
            .windows(2)
            .map(|w| {
                let (sagittal, spatial) = gait.window(w[0], w[1])?;
                Ok(StrideModel {
                    start: w[0],
                    end: w[1],
                    sagittal,
                    spatial,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        check_target(t, chain.len())?;
        strides.push(chain);
        windows.push([a, b]);
    }
    Ok(TargetWindows { strides, windows })
}

/// The largest horizontal displacement of one stride taken as possible (m).
pub const MAX_STRIDE_DX_M: f64 = 3.0;
/// The largest vertical displacement of one stride taken as possible (m): two high risers.
pub const MAX_STRIDE_DZ_M: f64 = 1.0;

/// A target must be finite, a distance must not be negative, and neither may exceed what
/// `strides` strides can do.
fn check_target(t: &WindowTarget, strides: usize) -> Result<()> {
    let window = format!("the target {:.3}–{:.3} s", t.start_s, t.end_s);
    let n = strides as f64;
    if let Some(dx) = t.dx_m
        && !(dx.is_finite() && dx >= 0.0 && dx <= MAX_STRIDE_DX_M * n)
    {
        return Err(Error::invalid(format!(
            "{window}: dx {dx} m must be a distance, at least 0 and at most {MAX_STRIDE_DX_M} m \
             per stride ({strides} strides)"
        )));
    }
    if let Some(dz) = t.dz_m
        && !(dz.is_finite() && dz.abs() <= MAX_STRIDE_DZ_M * n)
    {
        return Err(Error::invalid(format!(
            "{window}: dz {dz} m is not a climb: at most {MAX_STRIDE_DZ_M} m per stride up or \
             down ({strides} strides)"
        )));
    }
    Ok(())
}

/// (horizontal, vertical) of a chain of strides at S. The vertical is the sum over strides.
/// The horizontal is as the target says ([`Horizontal`]): in 3-D the net distance links the
/// strides' world frames at each stance, turning stride k + 1 by the heading of
/// `q_end(k)·q0(k + 1)⁻¹` (both attitudes are the same body at the same instant); the 2-D
/// method knows no heading, so its strides add along the direction of progression.
fn chain_displacement(
    chain: &[StrideModel],
    method: Method,
    s: f64,
    scale: [f64; 3],
    horizontal: Horizontal,
) -> (f64, f64) {
    match method {
        Method::Sagittal => chain.iter().fold((0.0, 0.0), |(h, v), m| {
            let d = m.sagittal.displacement(s);
            (h + d.dx_m, v + d.dz_m)
        }),
        Method::Spatial => {
            let (mut path, mut net, mut dz) = (0.0, [0.0, 0.0], 0.0);
            let mut heading = 0.0_f64;
            for (k, m) in chain.iter().enumerate() {
                let d: Displacement3 = m.spatial.displacement(scale);
                let (sin, cos) = heading.sin_cos();
                net[0] += cos * d.d_m[0] - sin * d.d_m[1];
                net[1] += sin * d.d_m[0] + cos * d.d_m[1];
                path += d.horizontal_m();
                dz += d.d_m[2];
                if let Some(next) = chain.get(k + 1) {
                    let x = (d.attitude_end * next.spatial.initial_attitude().inverse())
                        * nalgebra::Vector3::x();
                    heading += x.y.atan2(x.x);
                }
            }
            match horizontal {
                Horizontal::Net => (net[0].hypot(net[1]), dz),
                Horizontal::Path => (path, dz),
            }
        }
    }
}

/// The in-use fit of a recording: the sensitivity S (recorded/true rate) that minimises the
/// summed squared error of every known component of every target (one S for the recording),
/// by bounded Brent minimisation over `bracket`.
pub fn fit_recording(
    gait: &Gait,
    targets: &[WindowTarget],
    method: Method,
    bracket: (f64, f64),
) -> Result<RecordingFit> {
    if targets.is_empty() {
        return Err(Error::invalid("no targets to fit"));
    }
    let (lo, hi) = bracket;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(Error::invalid(format!(
            "the bracket [{lo}, {hi}] must satisfy 0 < lo < hi"
        )));
    }
    let tw = target_windows(gait, targets)?;
    let cost = |s: f64| {
        let scale = gait.scale(s);
        tw.strides
            .iter()
            .zip(targets)
            .map(|(chain, t)| {
                let (h, v) = chain_displacement(chain, method, s, scale, t.horizontal);
                t.dx_m.map_or(0.0, |x| (h - x).powi(2)) + t.dz_m.map_or(0.0, |z| (v - z).powi(2))
            })
            .sum::<f64>()
    };
    let solution = fminbound(
        cost,
        lo,
        hi,
        FminboundOptions {
            xatol: 1e-6,
            ..FminboundOptions::default()
        },
    )?;
    let s = solution.x;
    // Every known component at S, in target order: the slope and the standard error.
    let components = |s: f64| {
        let scale = gait.scale(s);
        let mut out = Vec::with_capacity(2 * targets.len());
        for (chain, t) in tw.strides.iter().zip(targets) {
            let (h, v) = chain_displacement(chain, method, s, scale, t.horizontal);
            out.extend(t.dx_m.map(|_| h));
            out.extend(t.dz_m.map(|_| v));
        }
        out
    };
    let hstep = 1e-3 * s;
    let jacobian: Vec<f64> = components(s + hstep)
        .iter()
        .zip(components(s - hstep))
        .map(|(a, b)| (a - b) / (2.0 * hstep))
        .collect();
    let slope: f64 = jacobian.iter().sum();
    let scale = gait.scale(s);
    let mut results = Vec::with_capacity(targets.len());
    let (mut ex, mut ez, mut count) = (Vec::new(), Vec::new(), 0usize);
    for ((chain, t), w) in tw.strides.iter().zip(targets).zip(&tw.windows) {
        let (h, v) = chain_displacement(chain, method, s, scale, t.horizontal);
        let (e_x, e_z) = (t.dx_m.map(|x| h - x), t.dz_m.map(|z| v - z));
        ex.extend(e_x);
        ez.extend(e_z);
        count += usize::from(e_x.is_some()) + usize::from(e_z.is_some());
        results.push(TargetResult {
            target: *t,
            window_s: [gait.time_s(w[0]), gait.time_s(w[1])],
            strides: chain.len(),
            dx_m: h,
            dz_m: v,
            error_dx_m: e_x,
            error_dz_m: e_z,
        });
    }
    let stats = |e: &[f64]| -> (Option<f64>, Option<f64>, Option<f64>) {
        if e.is_empty() {
            return (None, None, None);
        }
        let m = mean(e);
        let sd = (e.len() > 1).then(|| {
            (e.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (e.len() - 1) as f64).sqrt()
        });
        (
            Some(m),
            sd,
            Some(e.iter().map(|v| v.abs()).sum::<f64>() / e.len() as f64),
        )
    };
    // One parameter, linearised least squares: SE² = (Σr²/(m − 1)) / ΣJ², m the number of
    // known components. It reflects the scatter of the targets about the model only.
    let jj: f64 = jacobian.iter().map(|j| j * j).sum();
    let sensitivity_se = (count > 1 && jj > 0.0)
        .then(|| (solution.fx / (count - 1) as f64 / jj).sqrt())
        .filter(|v| v.is_finite());
    let sensitivity_ci95 = sensitivity_se
        .zip(t975(count.saturating_sub(1)))
        .map(|(se, t)| [s - t * se, s + t * se]);
    let (mx, sx, ax) = stats(&ex);
    let (mz, sz, _) = stats(&ez);
    let converged = solution.status == Status::Converged;
    let mut warnings = Vec::new();
    if !converged {
        warnings.push(format!(
            "the search ended {} in [{lo}, {hi}]: widen the bracket",
            solution.status.as_str()
        ));
    }
    if slope.abs() * 0.01 * s < 0.001 * targets.len() as f64 {
        warnings.push(format!(
            "too little information: a 1 % change of S moves the targets by {:.2} mm in all",
            slope.abs() * 0.01 * s * 1000.0
        ));
    }
    warnings.extend(gait.gravity_check().warning);
    Ok(RecordingFit {
        schema: "gaitcal.recording-fit.v1",
        path: gait.name.clone(),
        method,
        scaled_axes: gait.options.scaled_axes,
        velocity_error: gait.velocity_error(),
        bracket: [lo, hi],
        sensitivity: s,
        status: solution.status.as_str(),
        converged,
        sensitivity_se,
        sensitivity_ci95,
        slope_m_per_unit: slope,
        rms_error_m: (solution.fx / count.max(1) as f64).sqrt(),
        error_dx_mean_m: mx,
        error_dx_sd_m: sx,
        error_dx_mae_m: ax,
        error_dz_mean_m: mz,
        error_dz_sd_m: sz,
        targets: results,
        warnings,
    })
}

/// A single target spanning the whole recording, from the first stance to the last, through
/// every stance between: a staircase's total rise, the distance walked (summed over strides,
/// [`Horizontal::Path`]).
pub fn whole_recording_target(gait: &Gait, dx_m: Option<f64>, dz_m: Option<f64>) -> WindowTarget {
    let (a, b) = (gait.anchors[0], gait.anchors[gait.anchors.len() - 1]);
    WindowTarget {
        start_s: gait.time_s(a),
        end_s: gait.time_s(b),
        dx_m,
        dz_m,
        horizontal: Horizontal::Path,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{UnitQuaternion, Vector3};

    /// Two strides of 1 m that turn 90° each (`simulate_walk`): the net distance over both is
    /// √2 m and the path 2 m; only linking the strides' headings at the stance between tells
    /// them apart.
    #[test]
    fn a_turn_between_strides_gives_the_net_distance() {
        let config = crate::simulate::WalkConfig {
            strides: 2,
            stride_m: 1.0,
            turn_deg: 90.0,
            ..Default::default()
        };
        let walk = crate::simulate::simulate_walk(&config, 1).unwrap();
        let gait = Gait::new(&walk.recording, &GaitOptions::default()).unwrap();
        assert_eq!(gait.stances().len(), 3);
        let path_target = WindowTarget {
            start_s: walk.strides[0].start_s,
            end_s: walk.strides[1].end_s,
            dx_m: Some(2.0),
            dz_m: Some(0.0),
            horizontal: Horizontal::Path,
        };
        let net_target = WindowTarget {
            horizontal: Horizontal::Net,
            dx_m: Some(std::f64::consts::SQRT_2),
            ..path_target
        };
        let fit = fit_recording(
            &gait,
            &[path_target, net_target],
            Method::Spatial,
            (1.0 - 1e-9, 1.0 + 1e-9),
        )
        .unwrap();
        let (path_m, net_m) = (fit.targets[0].dx_m, fit.targets[1].dx_m);
        assert!((path_m - 2.0).abs() < 0.01, "path {path_m}");
        assert!(
            (net_m - std::f64::consts::SQRT_2).abs() < 0.01,
            "net {net_m}"
        );
    }

    /// Stances of one posture (within a few degrees) read g₀ plus an offset of 30 mg along the
    /// posture: the offset is found, and brings every stance to g₀.
    #[test]
    fn one_posture_gives_the_offset_along_gravity() {
        let g0 = STANDARD_GRAVITY;
        let u = Vector3::new(-0.7, 0.05, 0.7).normalize();
        let offset = u * (-0.03 * g0);
        let means: Vec<[f64; 3]> = (0..12)
            .map(|k| {
                let tilt =
                    UnitQuaternion::from_euler_angles(0.02 * (k % 3) as f64, 0.01 * k as f64, 0.0);
                let f = tilt * u * g0 + offset;
                [f.x, f.y, f.z]
            })
            .collect();
        let o = Vector3::from(offset_along_gravity(&means, g0));
        assert!((o - offset).norm() < 2e-3 * g0, "{o:?} vs {offset:?}");
        for m in &means {
            let r = (Vector3::from(*m) - o).norm() - g0;
            assert!(r.abs() < 2e-3, "{r}");
        }
        assert_eq!(offset_along_gravity(&[[0.0; 3]], g0), [0.0; 3]);
    }

    #[test]
    fn stances_need_the_whole_window_quiet() {
        let mut norm = vec![0.0; 100];
        norm[50] = 1.0;
        let c = StanceConfig {
            window_s: 0.1,
            gyro_dps: 30.0,
            min_duration_s: 0.1,
        };
        let p = detect_stances(&norm, 100.0, &c);
        assert_eq!(
            p,
            vec![
                StillPeriod { start: 0, end: 45 },
                StillPeriod {
                    start: 56,
                    end: 100
                }
            ]
        );
    }
}
