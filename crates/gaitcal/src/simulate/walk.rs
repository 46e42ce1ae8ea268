//! Six-axis walks and stair climbs with known truth, for the stride pipeline.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::error::{Error, Result, ensure_positive};
use crate::units::STANDARD_GRAVITY;

/// A six-axis walk or stair climb with known truth, for the stride pipeline
/// ([`crate::strides`]).
///
/// The foot rests, swings and rests again, `strides` times. In each swing the phase u goes
/// from 0 to 1 by minimum jerk over `swing_s`; the foot moves `stride_m` along its heading and
/// `rise_m` up, lifts by `lift_m·sin²(πu)`, pitches by `−pitch_rad·sin(2πu)` about its resting
/// pitch and turns by `turn_deg`. Body rates and specific force come from the analytic path
/// by central differences. The gyroscope is recorded at `sensitivity` (recorded/true rate),
/// with white noise; the accelerometer with white noise, a body-frame bias, and at each
/// landing (85 % of the swing) a one-sample spike that misses `lost_impact_mps` of the foot's
/// deceleration (forward, up), as a clipped impact does.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkConfig {
    /// Sampling rate (Hz).
    pub rate_hz: f64,
    /// Strides.
    pub strides: usize,
    /// Horizontal length of a stride (m).
    pub stride_m: f64,
    /// Vertical displacement of a stride (m): 0 on the level, 0.29 for two risers.
    pub rise_m: f64,
    /// Peak clearance (m).
    pub lift_m: f64,
    /// Pitch amplitude of the swing (rad).
    pub pitch_rad: f64,
    /// Heading change of each stride (deg).
    pub turn_deg: f64,
    /// Stance (s); the first and the last are `standing_s`.
    pub stance_s: f64,
    /// The standing before the first swing and after the last (s); None for twice `stance_s`.
    pub standing_s: Option<f64>,
    /// Swing (s).
    pub swing_s: f64,
    /// Gyroscope recorded/true rate.
    pub sensitivity: f64,
    /// What the accelerometer misses of each landing (m/s, forward and up).
    pub lost_impact_mps: [f64; 2],
    /// Accelerometer bias (m/s², body frame).
    pub acc_bias_mps2: [f64; 3],
    /// Gyroscope white noise (deg/s RMS).
    pub gyro_noise_dps: f64,
    /// Accelerometer white noise (m/s² RMS).
    pub acc_noise_mps2: f64,
    /// A 30 Hz rattle of the gyroscope's y axis (deg/s amplitude) in the stances between
    /// swings, the sensor ringing after a running impact: the foot is still but no fixed
    /// threshold says so, and only its stillest instants read zero.
    pub stance_rattle_dps: f64,
}

impl Default for WalkConfig {
    fn default() -> Self {
        Self {
            rate_hz: 200.0,
            strides: 6,
            stride_m: 1.3,
            rise_m: 0.0,
            lift_m: 0.08,
            pitch_rad: 0.5,
            turn_deg: 0.0,
            stance_s: 0.5,
            standing_s: None,
            swing_s: 0.8,
            sensitivity: 1.0,
            lost_impact_mps: [0.0, 0.0],
            acc_bias_mps2: [0.0; 3],
            gyro_noise_dps: 0.0,
            acc_noise_mps2: 0.0,
            stance_rattle_dps: 0.0,
        }
    }
}

/// A simulated walk: the recording and the truth of each stride, from the middle of one
/// stance to the middle of the next (the stride pipeline's anchors).
#[derive(Debug, Clone)]
pub struct SimulatedWalk {
    /// The six-axis recording.
    pub recording: crate::recording::Recording,
    /// One target per stride: net horizontal and vertical displacement.
    pub strides: Vec<crate::strides::WindowTarget>,
}

/// Simulates a six-axis walk ([`WalkConfig`]); `seed` draws the noise.
pub fn simulate_walk(config: &WalkConfig, seed: u64) -> Result<SimulatedWalk> {
    use nalgebra::{UnitQuaternion, Vector3};
    ensure_positive("sampling rate (Hz)", config.rate_hz)?;
    ensure_positive("stance (s)", config.stance_s)?;
    ensure_positive("swing (s)", config.swing_s)?;
    ensure_positive("sensitivity", config.sensitivity)?;
    if config.strides == 0 {
        return Err(Error::invalid("a walk needs at least one stride"));
    }
    crate::error::ensure_finite(
        "walk configuration",
        &[
            config.stride_m,
            config.rise_m,
            config.lift_m,
            config.pitch_rad,
            config.turn_deg,
            config.lost_impact_mps[0],
            config.lost_impact_mps[1],
            config.acc_bias_mps2[0],
            config.acc_bias_mps2[1],
            config.acc_bias_mps2[2],
            config.stance_rattle_dps,
        ],
    )?;
    if !(config.gyro_noise_dps >= 0.0 && config.acc_noise_mps2 >= 0.0) {
        return Err(Error::invalid(
            "the noise levels must be finite and not negative",
        ));
    }
    let (fs, stance, swing) = (config.rate_hz, config.stance_s, config.swing_s);
    let standing = config.standing_s.unwrap_or(2.0 * stance);
    ensure_positive("standing (s)", standing)?;
    let n_strides = config.strides;
    // Swing k starts at standing + k·(stance + swing).
    let swing_start = |k: usize| standing + k as f64 * (stance + swing);
    let total = swing_start(n_strides - 1) + swing + standing;
    let minimum_jerk = |u: f64| {
        let u = u.clamp(0.0, 1.0);
        10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5)
    };
    let turn = config.turn_deg.to_radians();
    // (stride index, phase in the stride) at time t: the stride whose swing started last.
    let phase = |t: f64| -> (usize, f64) {
        let k = ((t - standing) / (stance + swing)).floor().max(0.0) as usize;
        let k = k.min(n_strides - 1);
        (k, minimum_jerk((t - swing_start(k)) / swing))
    };
    let heading = |t: f64| {
        let (k, u) = phase(t);
        turn * (k as f64 + u)
    };
    let position = |t: f64| {
        let (k, u) = phase(t);
        // The strides before k, each along the chord of its turn, then this one's share.
        let chord = |j: usize, share: f64| {
            let h = turn * (j as f64 + 0.5 * share);
            Vector3::new(h.cos(), h.sin(), 0.0) * (config.stride_m * share)
        };
        let done = (0..k).fold(Vector3::zeros(), |p, j| p + chord(j, 1.0));
        let lift = config.lift_m * (std::f64::consts::PI * u).sin().powi(2);
        done + chord(k, u) + Vector3::new(0.0, 0.0, config.rise_m * (k as f64 + u) + lift)
    };
    let attitude = |t: f64| {
        let (_, u) = phase(t);
        let pitch = -0.5 - config.pitch_rad * (std::f64::consts::TAU * u).sin();
        UnitQuaternion::from_euler_angles(0.0, 0.0, heading(t))
            * UnitQuaternion::from_euler_angles(0.1, pitch, 0.0)
    };
    let n = (total * fs).round() as usize + 1;
    let landings: Vec<usize> = (0..n_strides)
        .map(|k| ((swing_start(k) + 0.85 * swing) * fs).round() as usize)
        .collect();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let gyro_noise = Normal::new(0.0, config.gyro_noise_dps.to_radians())
        .map_err(|e| Error::invalid(format!("gyroscope noise: {e}")))?;
    let acc_noise = Normal::new(0.0, config.acc_noise_mps2)
        .map_err(|e| Error::invalid(format!("accelerometer noise: {e}")))?;
    let (h, g) = (1e-5, Vector3::new(0.0, 0.0, STANDARD_GRAVITY));
    let bias = Vector3::from(config.acc_bias_mps2);
    let (mut gyro, mut acc): ([Vec<f64>; 3], [Vec<f64>; 3]) = Default::default();
    for i in 0..n {
        let t = i as f64 / fs;
        let a = (position(t + h) - 2.0 * position(t) + position(t - h)) / (h * h);
        let q = attitude(t);
        let mut f = q.inverse() * (a + g) + bias;
        if let Some(k) = landings.iter().position(|&l| l == i) {
            let hd = turn * (k as f64 + 1.0);
            let [fwd, up] = config.lost_impact_mps;
            // The recorded force lacks the deceleration that removed this velocity.
            let lost = Vector3::new(fwd * hd.cos(), fwd * hd.sin(), up);
            f += q.inverse() * lost * fs;
        }
        let mut w = (attitude(t - h).inverse() * attitude(t + h)).scaled_axis() / (2.0 * h);
        // In a stance between two swings: after swing k ends, before swing k + 1 starts.
        let k = ((t - standing) / (stance + swing)).floor();
        let since_landing = t - (swing_start(k.max(0.0) as usize) + swing);
        if k >= 0.0 && (k as usize) + 1 < n_strides && (0.0..stance).contains(&since_landing) {
            w.y += config.stance_rattle_dps.to_radians()
                * (std::f64::consts::TAU * 30.0 * since_landing).sin();
        }
        for k in 0..3 {
            gyro[k].push(w[k] * config.sensitivity + gyro_noise.sample(&mut rng));
            acc[k].push(f[k] + acc_noise.sample(&mut rng));
        }
    }
    let recording = crate::recording::Recording::new(format!("walk (seed {seed})"), fs, gyro, acc)?;
    // Stance middles (the first and last stances are the standing).
    let anchor_before =
        |k: usize| swing_start(k) - if k == 0 { 0.5 * standing } else { 0.5 * stance };
    let anchor_after = |k: usize| {
        swing_start(k)
            + swing
            + if k + 1 == n_strides {
                0.5 * standing
            } else {
                0.5 * stance
            }
    };
    let strides = (0..n_strides)
        .map(|k| {
            let d = position(anchor_after(k)) - position(anchor_before(k));
            crate::strides::WindowTarget {
                start_s: anchor_before(k),
                end_s: anchor_after(k),
                dx_m: Some(d.x.hypot(d.y)),
                dz_m: Some(d.z),
                horizontal: crate::strides::Horizontal::Net,
            }
        })
        .collect();
    Ok(SimulatedWalk { recording, strides })
}
