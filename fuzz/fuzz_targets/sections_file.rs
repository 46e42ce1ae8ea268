//! A Ferraris sections file (imucal's JSON) on arbitrary bytes, read and then used on the
//! shipped imucal session (read once). A file is refused or gives ordered ranges; a
//! calibration that comes out is finite; nothing panics or hangs.
#![no_main]

use std::path::Path;
use std::sync::OnceLock;

use gaitcal::lab::{calibrate_ferraris, parse_sections};
use gaitcal::recording::{ColumnMap, Format, Recording, parse_recording};
use gaitcal::units::STANDARD_GRAVITY;
use libfuzzer_sys::fuzz_target;

const SESSION: &[u8] = include_bytes!("../../fixtures/real/imucal/ferraris_session.csv");

fn session() -> &'static Recording {
    static REC: OnceLock<Recording> = OnceLock::new();
    REC.get_or_init(|| {
        parse_recording(SESSION, Path::new("session.csv"), &ColumnMap::of(Format::Imucal), Some(102.4))
            .expect("the fixture reads")
    })
}

fuzz_target!(|data: &[u8]| {
    let Ok(sections) = parse_sections(data, Path::new("sections.json")) else {
        return;
    };
    for (_, r) in &sections {
        assert!(r.start < r.end);
    }
    if let Ok(report) = calibrate_ferraris(session(), &sections, -360.0, STANDARD_GRAVITY) {
        let c = &report.calibration;
        let json = c.to_json();
        assert!(!json.contains("null") && !json.contains("NaN"), "{json}");
        assert!(report.pose_error_pct.is_finite());
    }
});
