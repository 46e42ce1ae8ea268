//! The six-axis reader with a user's column map, then the stride pipeline: the first line of
//! the input is the `--map` entries (separated by `;`), the rest the CSV; the same bytes are
//! also read as PyShoe's and imucal's formats. Every stage may refuse the input; none may panic
//! or hang, and strides that come out are finite.
#![no_main]

use std::path::Path;

use gaitcal::recording::{ColumnMap, Format, parse_recording};
use gaitcal::strides::{Gait, GaitOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.csv");
    let (first, csv) = match data.iter().position(|&b| b == b'\n') {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let mut maps = vec![ColumnMap::of(Format::Pyshoe), ColumnMap::of(Format::Imucal)];
    if let Ok(specs) = std::str::from_utf8(first) {
        let mut map = ColumnMap::of(Format::Gaitcal);
        let specs: Vec<&str> = specs.split(';').filter(|s| !s.is_empty()).collect();
        if map.set_all(&specs).is_ok() {
            maps.insert(0, map);
        }
    }
    for (k, map) in maps.iter().enumerate() {
        let bytes = if k == 0 && maps.len() == 3 { csv } else { data };
        for rate in [None, Some(200.0)] {
            let Ok(rec) = parse_recording(bytes, path, map, rate) else {
                continue;
            };
            assert!(rec.len() >= 2 && rec.rate_hz().is_finite() && rec.rate_hz() > 0.0);
            let Ok(gait) = Gait::new(&rec, &GaitOptions::default()) else {
                continue;
            };
            if let Ok(r) = gait.reconstruct(1.0) {
                for t in [r.sagittal, r.spatial] {
                    assert!(t.horizontal_m.is_finite() && t.vertical_m.is_finite(), "{t:?}");
                }
                for s in &r.strides {
                    assert!(s.start_s.is_finite() && s.end_s > s.start_s, "{s:?}");
                }
            }
        }
    }
});
