//! A simulator with known truth: step-ups, stair climbs and the lab calibration recordings,
//! through the paper's analog sensor model (Table 1, §4) and a 12-bit ADC; and six-axis walks
//! for the stride pipeline ([`simulate_walk`]).
//!
//! The foot (the instep point that carries the IMU) rests, moves, and rests again. Each
//! movement is smooth to the second derivative, so the true acceleration is analytic:
//!
//! ```text
//! x(τ) = x₀ + Δx·m((τ − 0.15)/0.85)                     m = minimum jerk 10u³ − 15u⁴ + 6u⁵
//! z(τ) = z₀ + Δz·m(τ/0.8) + c·b((τ − 0.05)/0.9)          b = 64u³(1 − u)³ (clearance)
//! θ(τ) = θ_rest − A_p·b(τ/0.5) + A_d·b((τ − 0.35)/0.6)   toe-down push-off, toe-up swing
//! ```
//!
//! with τ = (t − t₀)/T. The instep sensor rests pitched nose-down by a random tilt of 10–55°.
//! The specific force `f = R(θ)ᵀ(a − g)` is seen through two accelerometer axes with small
//! non-orthogonal misalignments, turned into volts by `V = offset + K·f/g₀` and
//! `V = V₀ + k_T·(T − T_ref) + S·ω`, given white noise, and quantised by a 12-bit ADC.
//! Everything is seeded (ChaCha8), so a seed always gives the same trial.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::Serialize;

use super::SimSensor;
use crate::error::{Error, Num, Result, ensure_positive};
use crate::trial::{Channel, Trial};
use crate::units::Unit;

/// A range to draw uniformly from.
pub type Range = (f64, f64);

/// The temperature during a recording: `start_c + slope_c_per_s·t`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TemperatureProfile {
    /// At t = 0 (°C).
    pub start_c: f64,
    /// Drift (°C/s).
    pub slope_c_per_s: f64,
}

impl Default for TemperatureProfile {
    /// The paper's calibration session: 23.238 °C, steady.
    fn default() -> Self {
        Self {
            start_c: 23.238,
            slope_c_per_s: 0.0,
        }
    }
}

/// How a simulated foot moves during one movement (drawn per movement).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GaitStyle {
    /// Resting tilt of the instep sensor, nose-down (deg).
    pub tilt_deg: Range,
    /// Duration of one movement (s).
    pub movement_s: Range,
    /// Toe-down pitch at push-off (deg).
    pub plantar_deg: Range,
    /// Toe-up pitch in swing (deg).
    pub dorsi_deg: Range,
    /// Extra lift at mid-swing for clearance (m).
    pub clearance_m: Range,
}

impl Default for GaitStyle {
    fn default() -> Self {
        Self {
            tilt_deg: (10.0, 55.0),
            movement_s: (0.9, 1.4),
            plantar_deg: (20.0, 35.0),
            dorsi_deg: (8.0, 18.0),
            clearance_m: (0.03, 0.06),
        }
    }
}

/// A step-up trial: rest on the floor, step onto a step, rest on it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepUpConfig {
    /// Sampling rate (Hz).
    pub rate_hz: f64,
    /// Step height (m); the paper's is 0.202 m.
    pub height_m: f64,
    /// Horizontal displacement of the foot (m).
    pub distance_m: f64,
    /// Rest before the movement (s).
    pub rest_before_s: Range,
    /// Rest after the movement (s).
    pub rest_after_s: Range,
    /// How the foot moves.
    pub style: GaitStyle,
    /// Temperature during the trial.
    pub temperature: TemperatureProfile,
}

impl Default for StepUpConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            height_m: 0.202,
            distance_m: 0.30,
            rest_before_s: (1.0, 1.6),
            rest_after_s: (1.0, 1.6),
            style: GaitStyle::default(),
            temperature: TemperatureProfile::default(),
        }
    }
}

/// A stair climb, step over step: the foot lands on every second tread (the last stride takes
/// one step when the count is odd).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StairsConfig {
    /// Sampling rate (Hz).
    pub rate_hz: f64,
    /// Number of steps (risers); the paper's stair has 5.
    pub steps: usize,
    /// Rise of one step (m); 0.16 m in the paper.
    pub rise_m: f64,
    /// Run (tread depth) of one step (m); 0.30 m in the paper.
    pub run_m: f64,
    /// Rest before the first and after the last stride (s).
    pub rest_s: Range,
    /// Stance between strides, while the other foot swings (s).
    pub stance_s: Range,
    /// How the foot moves.
    pub style: GaitStyle,
    /// Temperature.
    pub temperature: TemperatureProfile,
}

impl Default for StairsConfig {
    fn default() -> Self {
        Self {
            rate_hz: 1000.0,
            steps: 5,
            rise_m: 0.16,
            run_m: 0.30,
            rest_s: (1.2, 1.6),
            stance_s: (0.6, 0.9),
            style: GaitStyle {
                movement_s: (1.0, 1.3),
                clearance_m: (0.04, 0.07),
                ..GaitStyle::default()
            },
            temperature: TemperatureProfile::default(),
        }
    }
}

/// One movement of the foot.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Movement {
    /// Start (s).
    pub start_s: f64,
    /// Duration (s).
    pub duration_s: f64,
    /// Start position (x, z) (m).
    pub from_m: [f64; 2],
    /// Displacement (dx, dz) (m).
    pub delta_m: [f64; 2],
    /// Clearance lift (m).
    pub clearance_m: f64,
    /// Push-off toe-down pitch (rad).
    pub plantar_rad: f64,
    /// Swing toe-up pitch (rad).
    pub dorsi_rad: f64,
}

/// What the simulator knows and the pipeline must recover.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Truth {
    /// The true gyroscope sensitivity (mV/(deg/s)).
    pub sensitivity_mv_per_dps: f64,
    /// The resting tilt, nose-down (deg).
    pub tilt_deg: f64,
    /// Total horizontal displacement (m).
    pub dx_m: f64,
    /// Total vertical displacement (m).
    pub dz_m: f64,
    /// The movements.
    pub movements: Vec<Movement>,
    /// True position, sample by sample (m).
    #[serde(skip)]
    pub x_m: Vec<f64>,
    /// True height, sample by sample (m).
    #[serde(skip)]
    pub z_m: Vec<f64>,
    /// True pitch, sample by sample (rad).
    #[serde(skip)]
    pub theta_rad: Vec<f64>,
}

/// A simulated recording with its truth.
#[derive(Debug, Clone)]
pub struct SimulatedTrial {
    /// The raw recording (mV channels, temperature).
    pub trial: Trial,
    /// The truth.
    pub truth: Truth,
}

/// Value, first and second derivative of a shape function at u (zero derivatives outside
/// [0, 1], so that pieces join smoothly).
pub(crate) type Shape = (f64, f64, f64);

pub(crate) fn minimum_jerk(u: f64) -> Shape {
    if u <= 0.0 {
        (0.0, 0.0, 0.0)
    } else if u >= 1.0 {
        (1.0, 0.0, 0.0)
    } else {
        let (u2, u3) = (u * u, u * u * u);
        (
            10.0 * u3 - 15.0 * u3 * u + 6.0 * u3 * u2,
            30.0 * u2 - 60.0 * u3 + 30.0 * u2 * u2,
            60.0 * u - 180.0 * u2 + 120.0 * u3,
        )
    }
}

pub(crate) fn bump(u: f64) -> Shape {
    if u <= 0.0 || u >= 1.0 {
        return (0.0, 0.0, 0.0);
    }
    let v = 1.0 - u;
    let w = 1.0 - 2.0 * u;
    (
        64.0 * u.powi(3) * v.powi(3),
        192.0 * u * u * v * v * w,
        192.0 * (2.0 * u * v * w * w - 2.0 * u * u * v * v),
    )
}

/// A shape on the sub-interval [a, a + len] of τ, with derivatives in τ.
pub(crate) fn windowed(shape: fn(f64) -> Shape, tau: f64, a: f64, len: f64) -> Shape {
    let (f, d1, d2) = shape((tau - a) / len);
    (f, d1 / len, d2 / (len * len))
}

/// Position (x, z), acceleration, pitch offset from rest and its rate, at time t.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FootState {
    pub(crate) pos: [f64; 2],
    pub(crate) acc: [f64; 2],
    pub(crate) pitch: f64,
    pub(crate) rate: f64,
}

pub(crate) fn foot_state(movements: &[Movement], start: [f64; 2], t: f64) -> FootState {
    let mut pos = start;
    for m in movements {
        if t < m.start_s {
            break;
        }
        let tau = (t - m.start_s) / m.duration_s;
        if tau >= 1.0 {
            pos = [m.from_m[0] + m.delta_m[0], m.from_m[1] + m.delta_m[1]];
            continue;
        }
        let k = 1.0 / m.duration_s;
        let mx = windowed(minimum_jerk, tau, 0.15, 0.85);
        let mz = windowed(minimum_jerk, tau, 0.0, 0.8);
        let c = windowed(bump, tau, 0.05, 0.9);
        let p1 = windowed(bump, tau, 0.0, 0.5);
        let p2 = windowed(bump, tau, 0.35, 0.6);
        return FootState {
            pos: [
                m.from_m[0] + m.delta_m[0] * mx.0,
                m.from_m[1] + m.delta_m[1] * mz.0 + m.clearance_m * c.0,
            ],
            acc: [
                m.delta_m[0] * mx.2 * k * k,
                (m.delta_m[1] * mz.2 + m.clearance_m * c.2) * k * k,
            ],
            pitch: -m.plantar_rad * p1.0 + m.dorsi_rad * p2.0,
            rate: (-m.plantar_rad * p1.1 + m.dorsi_rad * p2.1) * k,
        };
    }
    FootState {
        pos,
        acc: [0.0, 0.0],
        pitch: 0.0,
        rate: 0.0,
    }
}

pub(crate) fn draw(rng: &mut ChaCha8Rng, range: Range) -> f64 {
    if range.1 > range.0 {
        rng.random_range(range.0..range.1)
    } else {
        range.0
    }
}

pub(crate) fn check_range(what: &str, r: Range) -> Result<()> {
    if !(r.0.is_finite() && r.1.is_finite() && r.0 <= r.1) {
        return Err(Error::invalid(format!(
            "{what}: range ({}, {}) must be finite and ordered",
            r.0, r.1
        )));
    }
    Ok(())
}

pub(crate) fn check_style(s: &GaitStyle) -> Result<()> {
    check_range("tilt", s.tilt_deg)?;
    check_range("movement duration", s.movement_s)?;
    check_range("plantar flexion", s.plantar_deg)?;
    check_range("dorsiflexion", s.dorsi_deg)?;
    check_range("clearance", s.clearance_m)?;
    if s.movement_s.0 <= 0.1 {
        return Err(Error::invalid("movement duration must exceed 0.1 s"));
    }
    Ok(())
}

pub(crate) fn draw_movement(
    rng: &mut ChaCha8Rng,
    style: &GaitStyle,
    start_s: f64,
    from: [f64; 2],
    delta: [f64; 2],
) -> Movement {
    Movement {
        start_s,
        duration_s: draw(rng, style.movement_s),
        from_m: from,
        delta_m: delta,
        clearance_m: draw(rng, style.clearance_m),
        plantar_rad: draw(rng, style.plantar_deg).to_radians(),
        dorsi_rad: draw(rng, style.dorsi_deg).to_radians(),
    }
}

/// A quantised reading as the recording stores it: to 0.1 µV, far below the ADC's 1.22 mV step.
pub(crate) fn written(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

pub(crate) fn normal(sd: f64) -> Result<Normal<f64>> {
    Normal::new(0.0, sd.max(0.0)).map_err(|e| Error::invalid(format!("noise: {e}")))
}

/// Samples the sensor along a foot path (`path(t)` gives the state relative to rest).
#[allow(clippy::too_many_arguments)]
pub(crate) fn record(
    name: &str,
    sensor: &SimSensor,
    rate_hz: f64,
    duration_s: f64,
    rest_pitch: f64,
    path: &dyn Fn(f64) -> FootState,
    movements: Vec<Movement>,
    temperature: &TemperatureProfile,
    rng: &mut ChaCha8Rng,
) -> Result<SimulatedTrial> {
    ensure_positive("sampling rate (Hz)", rate_hz)?;
    let samples = duration_s * rate_hz;
    if !(samples.is_finite() && samples <= 1e8) {
        return Err(Error::invalid(format!(
            "a simulated recording of {duration_s} s at {rate_hz} Hz is too long (at most 10⁸ samples)",
            duration_s = Num(duration_s),
            rate_hz = Num(rate_hz)
        )));
    }
    let n = samples.round() as usize + 1;
    let (gyro_noise, accel_noise) = (
        normal(sensor.gyro_noise_mv)?,
        normal(sensor.accel_noise_mv)?,
    );
    let [ex, ez] = sensor.misalignment_deg.map(f64::to_radians);
    let g0 = sensor.g0;
    let (mut gyro, mut ax, mut az, mut temp) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let (mut xs, mut zs, mut thetas) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    for i in 0..n {
        let t = i as f64 / rate_hz;
        let s = path(t);
        let theta = rest_pitch + s.pitch;
        let (sin, cos) = theta.sin_cos();
        // f = R(θ)ᵀ (a − g), g = (0, −g₀)
        let (wx, wz) = (s.acc[0], s.acc[1] + g0);
        let (fx, fz) = (cos * wx + sin * wz, -sin * wx + cos * wz);
        let fx_m = ex.cos() * fx + ex.sin() * fz;
        let fz_m = -ez.sin() * fx + ez.cos() * fz;
        let temperature_c = temperature.start_c + temperature.slope_c_per_s * t;
        let v_gyro = sensor.gyro_offset_mv
            + sensor.gyro_temp_coeff_mv_per_c * (temperature_c - sensor.temp_ref_c)
            + sensor.gyro_sensitivity_mv_per_dps * s.rate.to_degrees()
            + gyro_noise.sample(rng);
        let v_ax = sensor.accel_offset_mv[0]
            + sensor.accel_sensitivity_mv_per_g[0] * fx_m / g0
            + accel_noise.sample(rng);
        let v_az = sensor.accel_offset_mv[1]
            + sensor.accel_sensitivity_mv_per_g[1] * fz_m / g0
            + accel_noise.sample(rng);
        gyro.push(written(sensor.adc.quantize(v_gyro)));
        ax.push(written(sensor.adc.quantize(v_ax)));
        az.push(written(sensor.adc.quantize(v_az)));
        temp.push((temperature_c * 1000.0).round() / 1000.0);
        xs.push(s.pos[0]);
        zs.push(s.pos[1]);
        thetas.push(theta);
    }
    let (dx, dz) = (xs[n - 1], zs[n - 1]);
    let trial = Trial::new(
        name,
        rate_hz,
        Channel::new(Unit::MilliVolt, gyro),
        Channel::new(Unit::MilliVolt, ax),
        Channel::new(Unit::MilliVolt, az),
        Some(temp),
    )?;
    Ok(SimulatedTrial {
        trial,
        truth: Truth {
            sensitivity_mv_per_dps: sensor.gyro_sensitivity_mv_per_dps,
            tilt_deg: -rest_pitch.to_degrees(),
            dx_m: dx,
            dz_m: dz,
            movements,
            x_m: xs,
            z_m: zs,
            theta_rad: thetas,
        },
    })
}

/// One simulated step-up (seeded).
pub fn simulate_stepup(
    config: &StepUpConfig,
    sensor: &SimSensor,
    seed: u64,
) -> Result<SimulatedTrial> {
    check_style(&config.style)?;
    check_range("rest before", config.rest_before_s)?;
    check_range("rest after", config.rest_after_s)?;
    for (what, v) in [("height", config.height_m), ("distance", config.distance_m)] {
        if !v.is_finite() || v.abs() > 5.0 {
            return Err(Error::invalid(format!(
                "simulated {what} {v} m is not a step",
                v = Num(v)
            )));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tilt = draw(&mut rng, config.style.tilt_deg);
    let before = draw(&mut rng, config.rest_before_s);
    let m = draw_movement(
        &mut rng,
        &config.style,
        before,
        [0.0, 0.0],
        [config.distance_m, config.height_m],
    );
    let after = draw(&mut rng, config.rest_after_s);
    let duration = before + m.duration_s + after;
    let movements = vec![m];
    let path = |t| foot_state(&movements, [0.0, 0.0], t);
    record(
        &format!("stepup-seed{seed}"),
        sensor,
        config.rate_hz,
        duration,
        -tilt.to_radians(),
        &path,
        movements.clone(),
        &config.temperature,
        &mut rng,
    )
}

/// `n` step-ups with seeds `seed, seed + 1, ...`.
pub fn simulate_stepups(
    config: &StepUpConfig,
    sensor: &SimSensor,
    n: usize,
    seed: u64,
) -> Result<Vec<SimulatedTrial>> {
    (0..n as u64)
        .map(|i| simulate_stepup(config, sensor, seed.wrapping_add(i)))
        .collect()
}

/// A simulated stair climb (seeded): strides from tread 0 (the floor) to tread 2, 4, ... and
/// finally to tread `steps`.
pub fn simulate_stairs(
    config: &StairsConfig,
    sensor: &SimSensor,
    seed: u64,
) -> Result<SimulatedTrial> {
    check_style(&config.style)?;
    check_range("rest", config.rest_s)?;
    check_range("stance", config.stance_s)?;
    if config.steps == 0 || config.steps > 50 {
        return Err(Error::invalid(format!(
            "a stair needs 1 to 50 steps, not {}",
            config.steps
        )));
    }
    for (what, v) in [("rise", config.rise_m), ("run", config.run_m)] {
        if !(v.is_finite() && v > 0.0 && v < 1.0) {
            return Err(Error::invalid(format!(
                "stair {what} {v} m must be in (0, 1)",
                v = Num(v)
            )));
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let tilt = draw(&mut rng, config.style.tilt_deg);
    let mut t = draw(&mut rng, config.rest_s);
    let mut tread = 0;
    let mut movements = Vec::new();
    while tread < config.steps {
        let up = (config.steps - tread).min(2);
        let from = [tread as f64 * config.run_m, tread as f64 * config.rise_m];
        let delta = [up as f64 * config.run_m, up as f64 * config.rise_m];
        let m = draw_movement(&mut rng, &config.style, t, from, delta);
        t += m.duration_s;
        movements.push(m);
        tread += up;
        t += if tread < config.steps {
            draw(&mut rng, config.stance_s)
        } else {
            draw(&mut rng, config.rest_s)
        };
    }
    let path = |time| foot_state(&movements, [0.0, 0.0], time);
    record(
        &format!("stairs-seed{seed}"),
        sensor,
        config.rate_hz,
        t,
        -tilt.to_radians(),
        &path,
        movements.clone(),
        &config.temperature,
        &mut rng,
    )
}
