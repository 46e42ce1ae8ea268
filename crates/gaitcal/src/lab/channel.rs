//! One channel of a lab recording (a ±1 g pose, a turn), with its sampling rate.

use crate::hint::Hint;
use std::path::Path;

use crate::error::{Error, Location, Result, ensure_positive};
use crate::io::csv::{read_columns, unit_of};
use crate::io::read_input;
use crate::io::time::time_base;
use crate::trial::Channel;
use crate::units::Unit;

/// One channel of a CSV file (its column `<prefix><unit>`), with the sampling rate from
/// `time_s` (or `rate_hz` when given).
pub fn read_channel(path: &Path, prefix: &str, rate_hz: Option<f64>) -> Result<(Channel, f64)> {
    let bytes = read_input(path)?;
    let accept: fn(Unit) -> bool = if prefix.starts_with("gyro") {
        Unit::is_gyro_unit
    } else {
        Unit::is_accel_unit
    };
    let (mut columns, unit) = read_columns(&bytes, path, |names, loc| {
        let mut found = None;
        for (i, n) in names.iter().enumerate() {
            let at = loc.clone().at_named_column(i + 1, n.clone());
            // `gyro_` must not pick up `gyro_y_dps` of a 6-axis file.
            let rest = n.strip_prefix(prefix).unwrap_or("");
            if n.starts_with(prefix)
                && !rest.contains('_')
                && let Some(u) = unit_of(n, prefix, &at, accept)?
            {
                if found.is_some() {
                    return Err(Error::parse(
                        at,
                        format!("more than one {prefix}<unit> column"),
                    ));
                }
                found = Some((i, n.clone(), u));
            }
        }
        let (i, name, unit) = found
            .ok_or_else(|| Error::parse(loc.clone(), format!("missing column: {prefix}<unit>")))?;
        let mut picked = vec![(i, name)];
        if rate_hz.is_none() {
            let t = names.iter().position(|n| n == "time_s").ok_or_else(|| {
                Error::parse(
                    loc.clone(),
                    format!(
                        "missing column 'time_s': give the sampling rate ({})",
                        Hint::Rate
                    ),
                )
            })?;
            picked.push((t, "time_s".to_string()));
        }
        Ok((picked, unit))
    })?;
    let rate = match rate_hz {
        Some(r) => {
            ensure_positive("sampling rate (Hz)", r)?;
            r
        }
        None => {
            let time = columns.values.pop().unwrap_or_default();
            if time.len() < 2 {
                return Err(Error::parse(
                    columns.header,
                    "need at least two rows to infer the rate",
                ));
            }
            time_base(&time, &columns.lines, &Location::file(path))?.rate_hz
        }
    };
    Ok((
        Channel::new(unit, columns.values.pop().unwrap_or_default()),
        rate,
    ))
}
