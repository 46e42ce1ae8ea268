//! The whole pipeline on arbitrary bytes: read → filter → segment → strapdown → fit, with the
//! shipped fixtures' sensor file. Every stage may refuse the input; none may panic, and a fit
//! that converges must give a finite sensitivity inside its bracket.
#![no_main]

use std::path::Path;

use gaitcal::fit::{FitOptions, Target, fit};
use gaitcal::sensor::SensorFile;
use gaitcal::trial::{ReadOptions, parse_trial};
use libfuzzer_sys::fuzz_target;

const SENSOR: &str = include_str!("../../fixtures/stepup/sensor.json");

fuzz_target!(|data: &[u8]| {
    let Ok(sensor) = SensorFile::from_json(SENSOR, Path::new("sensor.json")) else {
        return;
    };
    let Ok(trial) = parse_trial(data, Path::new("fuzz.csv"), &ReadOptions::default()) else {
        return;
    };
    let options = FitOptions {
        target: Target {
            height_m: Some(0.202),
            ..Target::default()
        },
        jobs: Some(1),
        ..FitOptions::default()
    };
    if let Ok(report) = fit(&vec![trial], &sensor, &options) {
        for rate in &report.rates {
            for t in rate.trials.iter().filter(|t| t.converged) {
                let s = t.sensitivity;
                assert!(s.is_finite() && s >= report.bracket[0] && s <= report.bracket[1]);
            }
        }
    }
});
