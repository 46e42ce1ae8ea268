//! Every public function answers bad input (empty, NaN, mismatched lengths, too short,
//! out-of-domain parameters) with a typed error, never a panic.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

use gaitcal::Error;
use gaitcal::filter::{
    Padding, butter_lowpass, butter_lowpass_order, decimate, decimation_factor, filtfilt,
    zero_phase_lowpass,
};
use gaitcal::fit::{FitOptions, Target, fit, fit_prepared};
use gaitcal::lab::{fit_temperature, sensitivity_from_turn};
use gaitcal::optimize::{
    BoundedMinimizer, BrentqOptions, FminboundOptions, RootFinder, brentq, fminbound,
};
use gaitcal::segment::{StillConfig, still_periods};
use gaitcal::sensor::{AxisCalibration, SensorFile, accel_to_mps2};
use gaitcal::simulate::{SimSensor, StepUpConfig, lab_sensor_file, simulate_stepup, simulate_turn};
use gaitcal::stairs::reconstruct_stairs;
use gaitcal::strapdown::{Drift, StrapdownOptions, strapdown};
use gaitcal::trial::{Channel, ReadOptions, Trial, parse_trial, read_trial};
use gaitcal::trial::{PrepareOptions, PreparedTrial};
use gaitcal::units::Unit;

const NAN: f64 = f64::NAN;

fn mv(v: Vec<f64>) -> Channel {
    Channel::new(Unit::MilliVolt, v)
}

#[test]
fn filter() {
    assert!(matches!(
        butter_lowpass(NAN, 100.0),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        butter_lowpass(50.0, 100.0),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        butter_lowpass_order(3, 10.0, 100.0),
        Err(Error::InvalidParameter { .. })
    ));
    let c = butter_lowpass(15.0, 1000.0).unwrap();
    assert!(matches!(
        filtfilt(&[], &c, Padding::Scipy),
        Err(Error::TooShort { .. })
    ));
    assert!(matches!(
        filtfilt(&[1.0; 9], &c, Padding::Scipy),
        Err(Error::TooShort { min: 10, .. })
    ));
    assert!(matches!(
        filtfilt(&[NAN; 20], &c, Padding::Scipy),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        zero_phase_lowpass(&[1.0; 20], 100.0, 60.0, Padding::Scipy),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(decimate(&[], 2), Err(Error::TooShort { .. })));
    assert!(matches!(
        decimation_factor(1000.0, 300.0),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        decimation_factor(NAN, 300.0),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn strapdown_and_segment() {
    let o = StrapdownOptions::default();
    assert!(matches!(
        strapdown(&[], &[], &[], 100.0, 0.0, o),
        Err(Error::TooShort { .. })
    ));
    assert!(matches!(
        strapdown(&[0.0; 3], &[0.0; 3], &[0.0; 4], 100.0, 0.0, o),
        Err(Error::LengthMismatch { .. })
    ));
    assert!(matches!(
        strapdown(&[0.0, NAN], &[0.0; 2], &[0.0; 2], 100.0, 0.0, o),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        strapdown(&[0.0; 2], &[0.0; 2], &[0.0; 2], NAN, 0.0, o),
        Err(Error::InvalidParameter { .. })
    ));
    let c = StillConfig::default();
    assert!(matches!(
        still_periods(&[], None, 100.0, 9.8, &c),
        Err(Error::TooShort { .. })
    ));
    assert!(matches!(
        still_periods(&[NAN; 4], None, 100.0, 9.8, &c),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        still_periods(&[0.0; 4], Some((&[0.0; 3], &[0.0; 4])), 100.0, 9.8, &c),
        Err(Error::LengthMismatch { .. })
    ));
}

#[test]
fn sensor() {
    assert!(matches!(
        sensitivity_from_turn(&[], 100.0, 0.0, 90.0),
        Err(Error::TooShort { .. })
    ));
    assert!(matches!(
        sensitivity_from_turn(&[1.0, NAN], 100.0, 0.0, 90.0),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        sensitivity_from_turn(&[1.0; 5], 100.0, 0.0, NAN),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        fit_temperature(&[], &[]),
        Err(Error::TooShort { .. })
    ));
    assert!(matches!(
        fit_temperature(&[1.0; 4], &[1.0; 3]),
        Err(Error::LengthMismatch { .. })
    ));
    assert!(matches!(
        fit_temperature(&[1.0, 2.0, NAN], &[1.0; 3]),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        AxisCalibration::from_two_point(NAN, 1.0, Unit::MilliVolt),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        accel_to_mps2(&[1.0], Unit::MilliVolt, None, 9.8, "acc_x"),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        SensorFile::from_json("", Path::new("s.json")),
        Err(Error::Sensor { .. })
    ));
    assert!(matches!(
        SensorFile::read(Path::new("/nonexistent/sensor.json")),
        Err(Error::Io { .. })
    ));
}

#[test]
fn trial_io() {
    assert!(matches!(
        Trial::new("t", 100.0, mv(vec![]), mv(vec![]), mv(vec![]), None),
        Err(Error::TooShort { .. })
    ));
    assert!(matches!(
        Trial::new(
            "t",
            100.0,
            mv(vec![0.0; 3]),
            mv(vec![0.0; 2]),
            mv(vec![0.0; 3]),
            None
        ),
        Err(Error::LengthMismatch { .. })
    ));
    assert!(matches!(
        Trial::new(
            "t",
            100.0,
            mv(vec![NAN; 3]),
            mv(vec![0.0; 3]),
            mv(vec![0.0; 3]),
            None
        ),
        Err(Error::NonFinite { .. })
    ));
    assert!(matches!(
        parse_trial(b"", Path::new("t.csv"), &ReadOptions::default()),
        Err(Error::Parse { .. })
    ));
    assert!(matches!(
        parse_trial(
            b"a,b\n1,2\n",
            Path::new("t.csv"),
            &ReadOptions { rate_hz: Some(NAN) }
        ),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        read_trial(Path::new("/nonexistent/t.csv"), &ReadOptions::default()),
        Err(Error::Io { .. })
    ));
}

fn stepup() -> (Trial, SensorFile) {
    let s = SimSensor::default();
    (
        simulate_stepup(
            &StepUpConfig {
                rate_hz: 200.0,
                ..Default::default()
            },
            &s,
            1,
        )
        .unwrap()
        .trial,
        lab_sensor_file(&s, 0.68, 1).unwrap(),
    )
}

#[test]
fn prepare_calibrate_and_stairs() {
    let (trial, file) = stepup();
    let height = FitOptions {
        target: Some(Target::Height(0.202)),
        ..Default::default()
    };
    assert!(matches!(
        fit(&Vec::<Trial>::new(), &file, &height),
        Err(Error::InvalidParameter { .. })
    ));
    for target in [
        None,
        Some(Target::Height(NAN)),
        Some(Target::Height(-0.2)),
        Some(Target::Height(0.0)),
        Some(Target::Height(5.0)),
        Some(Target::Distance(f64::INFINITY)),
    ] {
        let o = FitOptions {
            target,
            ..Default::default()
        };
        assert!(
            matches!(
                fit(std::slice::from_ref(&trial), &file, &o),
                Err(Error::InvalidParameter { .. })
            ),
            "{target:?}"
        );
    }
    let o = FitOptions {
        rates_hz: vec![300.0],
        ..height.clone()
    };
    assert!(matches!(
        fit(std::slice::from_ref(&trial), &file, &o),
        Err(Error::InvalidParameter { .. })
    ));
    let o = FitOptions {
        bracket: Some((0.8, 0.5)),
        ..height.clone()
    };
    assert!(matches!(
        fit(std::slice::from_ref(&trial), &file, &o),
        Err(Error::InvalidParameter { .. })
    ));
    let o = FitOptions {
        stop_at_error_m: Some(NAN),
        ..height.clone()
    };
    assert!(matches!(
        fit(std::slice::from_ref(&trial), &file, &o),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        fit_prepared(&[], (0.5, 0.8), &height),
        Err(Error::InvalidParameter { .. })
    ));
    // Raw accelerometer units and no sensor file.
    assert!(matches!(
        fit(
            std::slice::from_ref(&trial),
            &SensorFile::default(),
            &height
        ),
        Err(Error::InvalidParameter { .. })
    ));
    // A trial with no rest at its start: a gyroscope turn that starts moving at once.
    let turn = simulate_turn(&SimSensor::default(), 90.0, 200.0, 1)
        .unwrap()
        .trial;
    let moving = Trial::new(
        "moving",
        200.0,
        mv(turn.gyro().values[420..].to_vec()),
        mv(turn.acc_x().values[420..].to_vec()),
        mv(turn.acc_z().values[420..].to_vec()),
        None,
    )
    .unwrap();
    assert!(matches!(
        PreparedTrial::new(&moving, &file, None, &PrepareOptions::default()),
        Err(Error::Segmentation { .. })
    ));
    let p = PreparedTrial::new(&trial, &file, None, &PrepareOptions::default()).unwrap();
    assert!(matches!(
        reconstruct_stairs(&p, NAN, Drift::Linear, 9.8, None),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        reconstruct_stairs(&p, -0.68, Drift::Linear, 9.8, None),
        Err(Error::InvalidParameter { .. })
    ));
}

#[test]
fn optimize() {
    let o = FminboundOptions::default();
    assert!(matches!(
        fminbound(|x| x, NAN, 1.0, o),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        fminbound(|x| x, 1.0, 0.0, o),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        BoundedMinimizer::new(0.0, 0.0, o),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        brentq(|x| x, 0.0, NAN, BrentqOptions::default()),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        RootFinder::new(1.0, 0.0, 1.0, -1.0, BrentqOptions::default()),
        Err(Error::InvalidParameter { .. })
    ));
}
