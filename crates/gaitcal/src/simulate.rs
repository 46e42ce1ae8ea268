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

use crate::error::{Error, Result, ensure_positive};
use crate::sensor::{
    AccelCalibration, Adc, AxisCalibration, ENC03J_NOMINAL_MV_PER_DPS, ENC03J_TOLERANCE,
    GyroCalibration, SensorFile, Unit,
};
use crate::strapdown::STANDARD_GRAVITY;
use crate::trial::{Channel, TemperatureLog, Trial};

/// The simulated sensor: the paper's IMU (ENC-03J gyroscope, ADXL210 accelerometers).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SimSensor {
    /// Gyroscope output at rest at `temp_ref_c` (mV). The paper: β₀ ≈ 1.310 V.
    pub gyro_offset_mv: f64,
    /// The true gyroscope sensitivity (mV/(deg/s)).
    pub gyro_sensitivity_mv_per_dps: f64,
    /// Gyroscope white noise (mV RMS, before the ADC).
    pub gyro_noise_mv: f64,
    /// Offset drift with temperature (mV/°C); 0.306 (deg/s)/°C × 0.68 mV/(deg/s) in the paper.
    pub gyro_temp_coeff_mv_per_c: f64,
    /// Reference temperature of the offset (°C).
    pub temp_ref_c: f64,
    /// Accelerometer offsets, x and z (mV): 2.5 V mid-supply plus Table 1's offsets.
    pub accel_offset_mv: [f64; 2],
    /// Accelerometer sensitivities, x and z (mV/g), Table 1.
    pub accel_sensitivity_mv_per_g: [f64; 2],
    /// Accelerometer white noise (mV RMS).
    pub accel_noise_mv: f64,
    /// Axis misalignment of x and z towards each other (deg); unequal values make the pair
    /// non-orthogonal, which no change of θ₀ can absorb.
    pub misalignment_deg: [f64; 2],
    /// The ADC.
    #[serde(skip)]
    pub adc: Adc,
    /// Gravity (m/s²).
    pub g0: f64,
}

impl Default for SimSensor {
    fn default() -> Self {
        Self {
            gyro_offset_mv: 1310.0,
            gyro_sensitivity_mv_per_dps: 0.68,
            gyro_noise_mv: 0.5,
            gyro_temp_coeff_mv_per_c: 0.208,
            temp_ref_c: 23.0,
            accel_offset_mv: [2547.0, 2497.6],
            accel_sensitivity_mv_per_g: [103.4, 100.2],
            accel_noise_mv: 1.0,
            misalignment_deg: [0.3, -0.2],
            adc: Adc::PAPER_12BIT_MV,
            g0: STANDARD_GRAVITY,
        }
    }
}

impl SimSensor {
    /// A noiseless, unquantised, perfectly aligned sensor: for tests of the pipeline's algebra.
    pub fn ideal(sensitivity: f64) -> Self {
        Self {
            gyro_sensitivity_mv_per_dps: sensitivity,
            gyro_noise_mv: 0.0,
            accel_noise_mv: 0.0,
            misalignment_deg: [0.0, 0.0],
            adc: Adc {
                bits: 31,
                lo: -1.0e5,
                hi: 1.0e5,
            },
            ..Self::default()
        }
    }
}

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
type Shape = (f64, f64, f64);

fn minimum_jerk(u: f64) -> Shape {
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

fn bump(u: f64) -> Shape {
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
fn windowed(shape: fn(f64) -> Shape, tau: f64, a: f64, len: f64) -> Shape {
    let (f, d1, d2) = shape((tau - a) / len);
    (f, d1 / len, d2 / (len * len))
}

/// Position (x, z), acceleration, pitch offset from rest and its rate, at time t.
#[derive(Debug, Clone, Copy)]
struct FootState {
    pos: [f64; 2],
    acc: [f64; 2],
    pitch: f64,
    rate: f64,
}

fn foot_state(movements: &[Movement], start: [f64; 2], t: f64) -> FootState {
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

fn draw(rng: &mut ChaCha8Rng, range: Range) -> f64 {
    if range.1 > range.0 {
        rng.random_range(range.0..range.1)
    } else {
        range.0
    }
}

fn check_range(what: &str, r: Range) -> Result<()> {
    if !(r.0.is_finite() && r.1.is_finite() && r.0 <= r.1) {
        return Err(Error::invalid(format!(
            "{what}: range ({}, {}) must be finite and ordered",
            r.0, r.1
        )));
    }
    Ok(())
}

fn check_style(s: &GaitStyle) -> Result<()> {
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

fn draw_movement(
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
fn written(v: f64) -> f64 {
    (v * 1e4).round() / 1e4
}

fn normal(sd: f64) -> Result<Normal<f64>> {
    Normal::new(0.0, sd.max(0.0)).map_err(|e| Error::invalid(format!("noise: {e}")))
}

/// Samples the sensor along a foot path (`path(t)` gives the state relative to rest).
#[allow(clippy::too_many_arguments)]
fn record(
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
            "a simulated recording of {duration_s} s at {rate_hz} Hz is too long (at most 10⁸ samples)"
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
                "simulated {what} {v} m is not a step"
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
                "stair {what} {v} m must be in (0, 1)"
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

/// The IMU lying still with accelerometer axis `axis` ('x' or 'z') pointing up (+1 g) or
/// down (−1 g), for the two-point calibration.
pub fn simulate_static_pose(
    sensor: &SimSensor,
    axis: char,
    up: bool,
    duration_s: f64,
    rate_hz: f64,
    seed: u64,
) -> Result<Trial> {
    // Pitch that points the axis up: x up is θ = +90°, z up is θ = 0; down adds 180°.
    let base = match axis {
        'x' => std::f64::consts::FRAC_PI_2,
        'z' => 0.0,
        other => {
            return Err(Error::invalid(format!(
                "simulated poses exist for axes x and z, not '{other}'"
            )));
        }
    };
    let pitch = if up {
        base
    } else {
        base + std::f64::consts::PI
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let sim = record(
        &format!("pose-{axis}-{}", if up { "up" } else { "down" }),
        sensor,
        rate_hz,
        duration_s,
        pitch,
        &|_| FootState {
            pos: [0.0; 2],
            acc: [0.0; 2],
            pitch: 0.0,
            rate: 0.0,
        },
        Vec::new(),
        &TemperatureProfile::default(),
        &mut rng,
    )?;
    Ok(sim.trial)
}

/// A known rotation about the gyroscope's axis: rest, a smooth turn of `angle_deg`, rest
/// (the paper's +90° lab calibration).
pub fn simulate_turn(
    sensor: &SimSensor,
    angle_deg: f64,
    rate_hz: f64,
    seed: u64,
) -> Result<SimulatedTrial> {
    if !(angle_deg.is_finite() && angle_deg.abs() <= 720.0) {
        return Err(Error::invalid(format!(
            "turn angle {angle_deg}° must be within ±720°"
        )));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (start_s, duration_s) = (2.0, 1.5);
    let angle = angle_deg.to_radians();
    // A minimum-jerk pitch rotation of the IMU on the bench, about the gyroscope's axis.
    let path = |t: f64| {
        let (m, dm, _) = minimum_jerk((t - start_s) / duration_s);
        FootState {
            pos: [0.0; 2],
            acc: [0.0; 2],
            pitch: angle * m,
            rate: angle * dm / duration_s,
        }
    };
    record(
        "turn",
        sensor,
        rate_hz,
        start_s + duration_s + 2.0,
        0.0,
        &path,
        Vec::new(),
        &TemperatureProfile::default(),
        &mut rng,
    )
}

/// A long temperature log of the gyroscope at rest: `hours` at `rate_hz` (0.05 Hz in the
/// paper), the temperature swinging smoothly between `t_lo` and `t_hi` °C.
pub fn simulate_temperature_log(
    sensor: &SimSensor,
    hours: f64,
    rate_hz: f64,
    t_lo: f64,
    t_hi: f64,
    seed: u64,
) -> Result<TemperatureLog> {
    ensure_positive("duration (h)", hours)?;
    ensure_positive("rate (Hz)", rate_hz)?;
    if !(t_lo.is_finite() && t_hi.is_finite() && t_hi > t_lo) {
        return Err(Error::invalid(
            "the temperature range must be finite with lo < hi",
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let samples = hours * 3600.0 * rate_hz;
    if samples > 1e8 {
        return Err(Error::invalid(
            "a temperature log of more than 10⁸ samples is too long",
        ));
    }
    let n = samples.round() as usize + 1;
    let period = hours * 3600.0;
    let (gyro_noise, temp_noise) = (normal(sensor.gyro_noise_mv)?, normal(0.01)?);
    let mid = 0.5 * (t_lo + t_hi);
    let half = 0.5 * (t_hi - t_lo);
    let mut temp_c = Vec::with_capacity(n);
    let mut gyro = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 / rate_hz;
        let temperature = mid - half * (2.0 * std::f64::consts::PI * t / period).cos();
        temp_c.push(((temperature + temp_noise.sample(&mut rng)) * 1000.0).round() / 1000.0);
        gyro.push(written(sensor.adc.quantize(
            sensor.gyro_offset_mv
                + sensor.gyro_temp_coeff_mv_per_c * (temperature - sensor.temp_ref_c)
                + gyro_noise.sample(&mut rng),
        )));
    }
    Ok(TemperatureLog {
        temp_c,
        gyro: Channel::new(Unit::MilliVolt, gyro),
    })
}

/// The sensor file a lab calibration of `sensor` would give: accelerometer offsets within
/// about ±0.3 mV and sensitivities within about ±0.2 %, the temperature coefficient within
/// ±2 %, and the lab's gyroscope sensitivity `lab_sensitivity` (which may differ from the true
/// in-use one: that drift is what the in-use calibration finds).
pub fn lab_sensor_file(sensor: &SimSensor, lab_sensitivity: f64, seed: u64) -> Result<SensorFile> {
    ensure_positive("lab sensitivity", lab_sensitivity)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (offset_err, gain_err, coeff_err) = (normal(0.3)?, normal(0.002)?, normal(0.02)?);
    let axis = |rng: &mut ChaCha8Rng, i: usize| AxisCalibration {
        unit: Unit::MilliVolt,
        offset: sensor.accel_offset_mv[i] + offset_err.sample(rng),
        sensitivity_per_g: sensor.accel_sensitivity_mv_per_g[i] * (1.0 + gain_err.sample(rng)),
    };
    let x = axis(&mut rng, 0);
    let z = axis(&mut rng, 1);
    Ok(SensorFile {
        accel: Some(AccelCalibration {
            x: Some(x),
            y: None,
            z: Some(z),
        }),
        gyro: Some(GyroCalibration {
            sensitivity_per_dps: Some(lab_sensitivity),
            nominal_per_dps: Some(ENC03J_NOMINAL_MV_PER_DPS),
            tolerance: Some(ENC03J_TOLERANCE),
            temp_coeff_per_c: Some(
                sensor.gyro_temp_coeff_mv_per_c * (1.0 + coeff_err.sample(&mut rng)),
            ),
            temp_ref_c: Some(sensor.temp_ref_c),
            ..GyroCalibration::with_unit(Unit::MilliVolt)
        }),
        ..SensorFile::default()
    })
}

/// A six-axis walk or stair climb with known truth, for the stride pipeline
/// ([`crate::gait`]).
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
    /// Stance (s); the first and the last are twice as long.
    pub stance_s: f64,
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
            swing_s: 0.8,
            sensitivity: 1.0,
            lost_impact_mps: [0.0, 0.0],
            acc_bias_mps2: [0.0; 3],
            gyro_noise_dps: 0.0,
            acc_noise_mps2: 0.0,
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
    pub strides: Vec<crate::gait::WindowTarget>,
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
        ],
    )?;
    if !(config.gyro_noise_dps >= 0.0 && config.acc_noise_mps2 >= 0.0) {
        return Err(Error::invalid(
            "the noise levels must be finite and not negative",
        ));
    }
    let (fs, stance, swing) = (config.rate_hz, config.stance_s, config.swing_s);
    let n_strides = config.strides;
    // Swing k starts at 2·stance + k·(stance + swing).
    let swing_start = |k: usize| 2.0 * stance + k as f64 * (stance + swing);
    let total = swing_start(n_strides - 1) + swing + 2.0 * stance;
    let minimum_jerk = |u: f64| {
        let u = u.clamp(0.0, 1.0);
        10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5)
    };
    let turn = config.turn_deg.to_radians();
    // (stride index, phase in the stride) at time t: the stride whose swing started last.
    let phase = |t: f64| -> (usize, f64) {
        let k = ((t - 2.0 * stance) / (stance + swing)).floor().max(0.0) as usize;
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
        let w = (attitude(t - h).inverse() * attitude(t + h)).scaled_axis() / (2.0 * h);
        for k in 0..3 {
            gyro[k].push(w[k] * config.sensitivity + gyro_noise.sample(&mut rng));
            acc[k].push(f[k] + acc_noise.sample(&mut rng));
        }
    }
    let recording = crate::recording::Recording::new(format!("walk (seed {seed})"), fs, gyro, acc)?;
    // Stance middles (the first and last stances are twice as long).
    let anchor_before = |k: usize| swing_start(k) - if k == 0 { stance } else { 0.5 * stance };
    let anchor_after = |k: usize| {
        swing_start(k)
            + swing
            + if k + 1 == n_strides {
                stance
            } else {
                0.5 * stance
            }
    };
    let strides = (0..n_strides)
        .map(|k| {
            let d = position(anchor_after(k)) - position(anchor_before(k));
            crate::gait::WindowTarget {
                start_s: anchor_before(k),
                end_s: anchor_after(k),
                dx_m: Some(d.x.hypot(d.y)),
                dz_m: Some(d.z),
                horizontal: crate::gait::Horizontal::Net,
            }
        })
        .collect();
    Ok(SimulatedWalk { recording, strides })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_are_smooth_at_their_ends() {
        for f in [minimum_jerk as fn(f64) -> Shape, bump] {
            let (a, b) = (f(1e-9), f(1.0 - 1e-9));
            assert!(a.1.abs() < 1e-6 && a.2.abs() < 1e-6 && b.1.abs() < 1e-6 && b.2.abs() < 1e-6);
        }
        // Derivatives agree with finite differences.
        for f in [minimum_jerk as fn(f64) -> Shape, bump] {
            for u in [0.2, 0.5, 0.77] {
                let h = 1e-6;
                let d1 = (f(u + h).0 - f(u - h).0) / (2.0 * h);
                let d2 = (f(u + h).1 - f(u - h).1) / (2.0 * h);
                assert!((d1 - f(u).1).abs() < 1e-6 && (d2 - f(u).2).abs() < 1e-5);
            }
        }
        assert!((bump(0.5).0 - 1.0).abs() < 1e-15);
    }

    #[test]
    fn a_seed_always_gives_the_same_trial() {
        let c = StepUpConfig::default();
        let s = SimSensor::default();
        let a = simulate_stepup(&c, &s, 7).unwrap();
        let b = simulate_stepup(&c, &s, 7).unwrap();
        assert_eq!(a.trial, b.trial);
        assert_ne!(a.trial, simulate_stepup(&c, &s, 8).unwrap().trial);
        assert!((a.truth.dz_m - 0.202).abs() < 1e-12 && (a.truth.dx_m - 0.30).abs() < 1e-12);
        assert!((10.0..=55.0).contains(&a.truth.tilt_deg));
    }

    #[test]
    fn stairs_land_on_every_second_tread() {
        let s = simulate_stairs(&StairsConfig::default(), &SimSensor::default(), 1).unwrap();
        assert_eq!(s.truth.movements.len(), 3);
        assert!((s.truth.dz_m - 0.80).abs() < 1e-12 && (s.truth.dx_m - 1.50).abs() < 1e-12);
    }

    #[test]
    fn simulated_acceleration_is_the_second_derivative_of_position() {
        let c = StepUpConfig::default();
        let sim = simulate_stepup(&c, &SimSensor::ideal(0.68), 3).unwrap();
        let m = sim.truth.movements.clone();
        for t in [m[0].start_s + 0.3, m[0].start_s + 0.6] {
            let h = 1e-4;
            let (a, b, c0) = (
                foot_state(&m, [0.0; 2], t + h),
                foot_state(&m, [0.0; 2], t - h),
                foot_state(&m, [0.0; 2], t),
            );
            for k in 0..2 {
                let fd = (a.pos[k] - 2.0 * c0.pos[k] + b.pos[k]) / (h * h);
                assert!((fd - c0.acc[k]).abs() < 1e-3, "{fd} vs {}", c0.acc[k]);
            }
            assert!(((a.pitch - b.pitch) / (2.0 * h) - c0.rate).abs() < 1e-6);
        }
    }

    #[test]
    fn bad_configurations_are_errors() {
        let s = SimSensor::default();
        let bad = StepUpConfig {
            height_m: f64::NAN,
            ..StepUpConfig::default()
        };
        assert!(simulate_stepup(&bad, &s, 1).is_err());
        let bad = StepUpConfig {
            rate_hz: 0.0,
            ..StepUpConfig::default()
        };
        assert!(simulate_stepup(&bad, &s, 1).is_err());
        let bad = StairsConfig {
            steps: 0,
            ..StairsConfig::default()
        };
        assert!(simulate_stairs(&bad, &s, 1).is_err());
        assert!(simulate_static_pose(&s, 'y', true, 1.0, 100.0, 1).is_err());
        assert!(simulate_temperature_log(&s, 1.0, 0.05, 24.0, 22.0, 1).is_err());
        assert!(lab_sensor_file(&s, -1.0, 1).is_err());
    }
}
