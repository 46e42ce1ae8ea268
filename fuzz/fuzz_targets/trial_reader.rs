//! The CSV readers on arbitrary bytes: the trial schema, with and without a given rate, and the
//! six-axis readers (project schema, gaitmap). Any input must give a trial or an error.
#![no_main]

use std::path::Path;

use gaitcal::recording::{ColumnMap, Foot, Format, parse_recording};
use gaitcal::trial::{ReadOptions, parse_trial};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.csv");
    for rate_hz in [None, Some(1000.0)] {
        if let Ok(trial) = parse_trial(data, path, &ReadOptions { rate_hz }) {
            assert!(trial.len() >= 1);
        }
    }
    for format in [Format::Gaitcal, Format::Gaitmap(Foot::Left)] {
        let _ = parse_recording(data, path, &ColumnMap::of(format), None);
    }
});
