//! A targets file on arbitrary bytes, read and then evaluated and fitted against a real
//! recording (the first PyShoe trial, prepared once). A file is refused or gives targets with
//! finite, ordered times and a known component; a fit that converges gives a finite S inside
//! its bracket; nothing panics or hangs.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use gaitcal::recording::{ColumnMap, Format, parse_recording};
use gaitcal::strides::{Gait, GaitOptions, Method, evaluate_targets, fit_recording, parse_targets};
use libfuzzer_sys::fuzz_target;

const RECORDING: &[u8] = include_bytes!("../../fixtures/real/pyshoe/2017-11-22-11-22-03.csv");

fn gait() -> &'static Gait {
    static GAIT: OnceLock<Gait> = OnceLock::new();
    GAIT.get_or_init(|| {
        let rec = parse_recording(RECORDING, Path::new("pyshoe.csv"), &ColumnMap::of(Format::Pyshoe), None)
            .expect("the fixture reads");
        Gait::new(&rec, &GaitOptions::default()).expect("the fixture prepares")
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(targets) = parse_targets(data, Path::new("targets.csv")) else {
        return;
    };
    for t in &targets {
        assert!(t.start_s.is_finite() && t.end_s.is_finite() && t.start_s < t.end_s, "{t:?}");
        assert!(t.dx_m.is_some() || t.dz_m.is_some());
    }
    let _ = evaluate_targets(gait(), &targets, Method::Spatial, 1.0);
    if targets.len() <= 4
        && let Ok(fit) = fit_recording(gait(), &targets, Method::Spatial, (0.8, 1.2))
        && fit.converged
    {
        assert!(fit.sensitivity.is_finite() && (0.8..=1.2).contains(&fit.sensitivity));
    }
});
