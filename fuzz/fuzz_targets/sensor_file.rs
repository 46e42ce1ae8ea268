//! The sensor-file reader on arbitrary bytes: a validated file or an error, and a file that
//! validates must survive its own JSON.
#![no_main]

use std::path::Path;

use gaitcal::sensor::SensorFile;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(file) = SensorFile::from_json(&text, Path::new("fuzz.json")) {
        let again = SensorFile::from_json(&file.to_json(), Path::new("again.json"));
        assert_eq!(again.ok(), Some(file));
    }
});
