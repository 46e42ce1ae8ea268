//! Named sample ranges of a calibration session (imucal's `ferraris_sections.json`).

use std::ops::Range;
use std::path::Path;

use crate::error::{Error, Location, Result};
use crate::io::{MAX_SIDE_INPUT_BYTES, read_input_at_most, text_of};

/// Named sample ranges of a calibration session, as imucal's `ferraris_sections.json`:
/// `{"x_p": {"start": 540, "end": 1271}, ...}` (end exclusive), in file order.
pub fn read_sections(path: &Path) -> Result<Vec<(String, Range<usize>)>> {
    parse_sections(&read_input_at_most(path, MAX_SIDE_INPUT_BYTES)?, path)
}

/// [`read_sections`] of bytes already read from `path` (named in errors).
pub fn parse_sections(bytes: &[u8], path: &Path) -> Result<Vec<(String, Range<usize>)>> {
    let text = text_of(bytes, path)?;
    let loc = |e: &serde_json::Error| {
        Location::file(path)
            .at_line(e.line() as u64)
            .at_column(e.column())
    };
    let value: serde_json::Map<String, serde_json::Value> = serde_json::from_str(&text)
        .map_err(|e| Error::parse(loc(&e), format!("not a JSON object of sections: {e}")))?;
    value
        .into_iter()
        .map(|(name, v)| {
            let get = |k: &str| {
                v.get(k)
                    .and_then(serde_json::Value::as_u64)
                    .map(|x| x as usize)
            };
            match (get("start"), get("end")) {
                (Some(a), Some(b)) if b > a => Ok((name, a..b)),
                _ => Err(Error::parse(
                    Location::file(path),
                    format!("section '{name}' needs integer start < end"),
                )),
            }
        })
        .collect()
}
