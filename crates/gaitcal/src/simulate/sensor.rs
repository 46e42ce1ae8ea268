//! The simulated sensor: the paper's IMU (ENC-03J gyroscope, ADXL210 accelerometers) through
//! its analog model and a 12-bit ADC, and the sensor file its lab calibration would give.

use serde::Serialize;

use crate::error::Result;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::Distribution;

use super::Adc;
use super::trials::normal;
use crate::error::ensure_positive;
use crate::sensor::{AccelCalibration, AxisCalibration, GyroCalibration, SensorFile};
use crate::units::{ENC03J_NOMINAL_MV_PER_DPS, ENC03J_TOLERANCE, STANDARD_GRAVITY, Unit};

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
