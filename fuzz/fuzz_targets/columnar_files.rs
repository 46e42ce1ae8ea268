//! Arbitrary bytes as a columnar recording: the first byte picks Parquet, `.npy` or `.npz`,
//! whose magic is put before the rest (so that the readers, not the format sniffing, get the
//! bytes), written to a file and read whole and in chunks as PyShoe's columns and by position.
//! Every read may refuse the file; none may panic, and an accepted recording has two or more
//! finite samples at a finite rate, and (at a rate given) as many read whole as in chunks.
#![no_main]

use std::io::Write;

use gaitcal::recording::{ColumnMap, Format, RecordingChunks, read_recording};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&kind, rest)) = data.split_first() else {
        return;
    };
    let magic: &[u8] = match kind % 3 {
        0 => b"PAR1",
        1 => b"\x93NUMPY",
        _ => b"PK\x03\x04",
    };
    let Ok(mut file) = tempfile::NamedTempFile::new() else {
        return;
    };
    if file.write_all(magic).and_then(|()| file.write_all(rest)).is_err() {
        return;
    }
    let mut by_position = ColumnMap::of(Format::Pyshoe);
    for (k, (_, source)) in by_position.entries.iter_mut().enumerate() {
        source.column = format!("#{k}");
    }
    for map in [ColumnMap::of(Format::Pyshoe), by_position] {
        for rate in [None, Some(200.0)] {
            let whole = read_recording(file.path(), &map, rate);
            if let Ok(r) = &whole {
                assert!(r.len() >= 2 && r.rate_hz().is_finite() && r.start_s().is_finite());
                assert!(r.gyro().iter().chain(r.acc()).flatten().all(|v| v.is_finite()));
            }
            let Ok(mut chunks) = RecordingChunks::open(file.path(), &map, rate) else {
                continue;
            };
            let mut n = 0;
            let complete = loop {
                match chunks.next_chunk(1024) {
                    Ok(Some(c)) => n += c.len(),
                    Ok(None) => break true,
                    Err(_) => break false,
                }
            };
            // At a rate given, a file read to its end in chunks has the samples read whole.
            if let (Ok(r), true, true) = (&whole, complete, rate.is_some()) {
                assert_eq!(n, r.len());
            }
        }
    }
});
