//! Simulated lab calibration recordings: static ±1 g poses, a known turn, a temperature log.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::Distribution;

use super::SimSensor;
use super::trials::{
    FootState, SimulatedTrial, TemperatureProfile, minimum_jerk, normal, record, written,
};
use crate::error::{Error, Num, Result, ensure_positive};
use crate::lab::TemperatureLog;
use crate::trial::{Channel, Trial};
use crate::units::Unit;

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
            "turn angle {angle_deg}° must be within ±720°",
            angle_deg = Num(angle_deg)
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
