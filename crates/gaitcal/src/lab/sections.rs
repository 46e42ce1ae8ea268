//! Named sample ranges of a calibration session (imucal's `ferraris_sections.json`).

use std::ops::Range;
use std::path::Path;

use crate::error::{Error, Location, Result};
use crate::io::{MAX_SIDE_INPUT_BYTES, read_input_at_most, text_of};

/// A JSON object's entries in file order, a key given twice kept twice (a map would keep the
/// last silently).
struct Entries(Vec<(String, serde_json::Value)>);

impl<'de> serde::Deserialize<'de> for Entries {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Entries;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("an object of named sections")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> std::result::Result<Entries, A::Error> {
                let mut out = Vec::new();
                while let Some(entry) = map.next_entry::<String, serde_json::Value>()? {
                    out.push(entry);
                }
                Ok(Entries(out))
            }
        }
        d.deserialize_map(Visit)
    }
}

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
    let Entries(value) = serde_json::from_str(&text)
        .map_err(|e| Error::parse(loc(&e), format!("not a JSON object of sections: {e}")))?;
    for (i, (name, _)) in value.iter().enumerate() {
        if value[..i].iter().any(|(n, _)| n == name) {
            return Err(Error::parse(
                Location::file(path),
                format!("section '{name}' is given twice: give each section once"),
            ));
        }
    }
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
