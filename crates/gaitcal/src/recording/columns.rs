//! Which column of a recording holds which quantity, in which unit, with which sign or scale.

use crate::hint::Hint;
use std::str::FromStr;

use crate::error::{Error, Location, Result};
use crate::units::Unit;

/// A quantity a column can hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Time (s), or a sample counter.
    Time,
    /// Gyroscope about sensor x, y, z.
    Gyro(usize),
    /// Accelerometer along sensor x, y, z.
    Acc(usize),
}

impl FromStr for Quantity {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "time" | "time_s" => Self::Time,
            "gyro_x" => Self::Gyro(0),
            "gyro_y" => Self::Gyro(1),
            "gyro_z" => Self::Gyro(2),
            "acc_x" => Self::Acc(0),
            "acc_y" => Self::Acc(1),
            "acc_z" => Self::Acc(2),
            other => {
                return Err(Error::invalid(format!(
                    "unknown quantity '{other}': expected time, gyro_x, gyro_y, gyro_z, acc_x, acc_y or acc_z"
                )));
            }
        })
    }
}

impl std::fmt::Display for Quantity {
    /// In the user's words: `time`, `gyroscope x`, `accelerometer z`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let axis = |i: usize| ["x", "y", "z"].get(i).copied().unwrap_or("?");
        match self {
            Self::Time => write!(f, "time"),
            Self::Gyro(i) => write!(f, "gyroscope {}", axis(*i)),
            Self::Acc(i) => write!(f, "accelerometer {}", axis(*i)),
        }
    }
}

/// How time is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TimeUnit {
    /// Seconds.
    Seconds,
    /// A sample counter: the rate must be given.
    Samples,
    /// Seconds, unless the values count samples (0, 1, 2, ...): then the rate must be given.
    Auto,
}

/// Where one quantity comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnSource {
    /// The column: its header name (`a/b` for two header rows) or `#N` for the N-th column
    /// (0-based).
    pub column: String,
    /// Its unit (None for time).
    pub unit: Option<Unit>,
    /// For time, the unit of the time column.
    pub time_unit: TimeUnit,
    /// A factor applied to the values (−1 flips a sign).
    pub scale: f64,
}

/// Which columns hold the six axes and time.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnMap {
    /// Header rows (gaitmap has two).
    pub header_rows: usize,
    /// The sources; gyroscope and accelerometer x, y, z are required.
    pub entries: Vec<(Quantity, ColumnSource)>,
}

/// A built-in column layout; by default the project's schema.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// The project's schema: `time_s`, `gyro_<axis>_<unit>`, `acc_<axis>_<unit>`.
    #[default]
    Gaitcal,
    /// gaitmap's CSV: two header rows, `<foot>_sensor` then `acc_x` ... `gyr_z`, the index first;
    /// acc in m/s², gyr in deg/s.
    Gaitmap(Foot),
    /// imucal's session CSV: `n_samples`, `gyr_x` ... `acc_z` (deg/s, m/s²); no time column.
    Imucal,
    /// PyShoe's trials (a MicroStrain 3DM-GX3-25): `timestamp_s` (host time stamps),
    /// `acc_x` ... `acc_z` (m/s²), `gyro_x` ... `gyro_z` (rad/s) in the IMU's frame x forward,
    /// y right, z down, turned here into x forward, y left, z up (y and z negated).
    Pyshoe,
}

/// Which foot of a two-foot recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Foot {
    /// `left_sensor`.
    Left,
    /// `right_sensor`.
    Right,
}

impl FromStr for Foot {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "left" => Ok(Self::Left),
            "right" => Ok(Self::Right),
            other => Err(Error::invalid(format!(
                "unknown foot '{other}': expected left or right"
            ))),
        }
    }
}

impl FromStr for Format {
    type Err = Error;
    /// `six-axis` (the project's schema), `gaitmap-left`, `gaitmap-right`, `imucal`.
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "six-axis" | "gaitcal" => Ok(Self::Gaitcal),
            "gaitmap-left" | "gaitmap" => Ok(Self::Gaitmap(Foot::Left)),
            "gaitmap-right" => Ok(Self::Gaitmap(Foot::Right)),
            "imucal" => Ok(Self::Imucal),
            "pyshoe" => Ok(Self::Pyshoe),
            other => Err(Error::invalid(format!(
                "unknown format '{other}': expected six-axis, gaitmap-left, gaitmap-right, imucal \
                 or pyshoe"
            ))),
        }
    }
}

impl std::fmt::Display for Format {
    /// The name [`Format::from_str`] reads back.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Gaitcal => "six-axis",
            Self::Gaitmap(Foot::Left) => "gaitmap-left",
            Self::Gaitmap(Foot::Right) => "gaitmap-right",
            Self::Imucal => "imucal",
            Self::Pyshoe => "pyshoe",
        })
    }
}

fn source(column: &str, unit: Unit) -> ColumnSource {
    ColumnSource {
        column: column.to_string(),
        unit: Some(unit),
        time_unit: TimeUnit::Seconds,
        scale: 1.0,
    }
}

impl ColumnMap {
    /// The built-in map of a format (for [`Format::Gaitcal`], the unit suffixes are found in
    /// the header when the file is read).
    pub fn of(format: Format) -> Self {
        let axes = ["x", "y", "z"];
        match format {
            Format::Gaitcal => Self {
                header_rows: 1,
                entries: Vec::new(),
            },
            Format::Gaitmap(foot) => {
                let prefix = match foot {
                    Foot::Left => "left_sensor",
                    Foot::Right => "right_sensor",
                };
                let mut entries = vec![(
                    Quantity::Time,
                    ColumnSource {
                        column: "#0".into(),
                        unit: None,
                        time_unit: TimeUnit::Auto,
                        scale: 1.0,
                    },
                )];
                for (i, a) in axes.iter().enumerate() {
                    entries.push((
                        Quantity::Gyro(i),
                        source(&format!("{prefix}/gyr_{a}"), Unit::DegPerSec),
                    ));
                    entries.push((
                        Quantity::Acc(i),
                        source(&format!("{prefix}/acc_{a}"), Unit::MetersPerSec2),
                    ));
                }
                Self {
                    header_rows: 2,
                    entries,
                }
            }
            Format::Imucal => {
                let mut entries = Vec::new();
                for (i, a) in axes.iter().enumerate() {
                    entries.push((
                        Quantity::Gyro(i),
                        source(&format!("gyr_{a}"), Unit::DegPerSec),
                    ));
                    entries.push((
                        Quantity::Acc(i),
                        source(&format!("acc_{a}"), Unit::MetersPerSec2),
                    ));
                }
                Self {
                    header_rows: 1,
                    entries,
                }
            }
            Format::Pyshoe => {
                let mut entries = vec![(
                    Quantity::Time,
                    ColumnSource {
                        column: "timestamp_s".into(),
                        unit: None,
                        time_unit: TimeUnit::Seconds,
                        scale: 1.0,
                    },
                )];
                // x forward, y right, z down → x forward, y left, z up: a half turn about x.
                for (i, (a, sign)) in axes.iter().zip([1.0, -1.0, -1.0]).enumerate() {
                    entries.push((
                        Quantity::Gyro(i),
                        ColumnSource {
                            scale: sign,
                            ..source(&format!("gyro_{a}"), Unit::RadPerSec)
                        },
                    ));
                    entries.push((
                        Quantity::Acc(i),
                        ColumnSource {
                            scale: sign,
                            ..source(&format!("acc_{a}"), Unit::MetersPerSec2)
                        },
                    ));
                }
                Self {
                    header_rows: 1,
                    entries,
                }
            }
        }
    }

    /// The user's entries over the preset: each replaces the preset's entry for its quantity,
    /// and a quantity given twice is refused (the last would silently win).
    pub fn set_all<S: AsRef<str>>(&mut self, specs: &[S]) -> Result<()> {
        let mut seen: Vec<Quantity> = Vec::new();
        for spec in specs {
            let spec = spec.as_ref();
            let Some((quantity, _)) = spec.split_once('=') else {
                return self.set(spec);
            };
            let quantity: Quantity = quantity.trim().parse()?;
            if seen.contains(&quantity) {
                return Err(Error::invalid(format!(
                    "the {quantity} is mapped twice ({}): give each quantity once",
                    Hint::Map
                )));
            }
            seen.push(quantity);
            self.set(spec)?;
        }
        Ok(())
    }

    /// The six axes' sources in the mapping's own words, `gyro_x=COLUMN:UNIT:SCALE, ...`
    /// (the project's schema when the header names them): what a calibration of these
    /// columns holds for.
    pub fn describe(&self) -> String {
        let names = ["x", "y", "z"];
        let mut parts: Vec<String> = (0..6)
            .filter_map(|k| {
                let q = if k < 3 {
                    Quantity::Gyro(k)
                } else {
                    Quantity::Acc(k - 3)
                };
                let (_, src) = self.entries.iter().find(|(e, _)| *e == q)?;
                let what = if k < 3 { "gyro" } else { "acc" };
                let unit = src.unit.map_or(String::new(), |u| u.to_string());
                Some(format!(
                    "{what}_{}={}:{unit}:{}",
                    names[k % 3],
                    src.column,
                    src.scale
                ))
            })
            .collect();
        if parts.is_empty() {
            parts.push("the six-axis schema (gyro_<axis>_<unit>, acc_<axis>_<unit>)".into());
        }
        parts.join(", ")
    }

    /// One entry, `QUANTITY=COLUMN[:UNIT[:SCALE]]`, for example `gyro_y=gyr_y:dps:-1` or
    /// `time=t:s` (`samples` for a counter). Replaces an entry for the same quantity.
    pub fn set(&mut self, spec: &str) -> Result<()> {
        let (quantity, rest) = spec.split_once('=').ok_or_else(|| {
            Error::invalid(format!(
                "column mapping '{spec}': expected QUANTITY=COLUMN[:UNIT[:SCALE]]"
            ))
        })?;
        let quantity: Quantity = quantity.trim().parse()?;
        let mut parts = rest.split(':');
        let column = parts.next().unwrap_or("").trim().to_string();
        if column.is_empty() {
            return Err(Error::invalid(format!(
                "column mapping '{spec}': no column named"
            )));
        }
        let unit_text = parts.next().map(str::trim);
        let scale = match parts.next() {
            Some(v) => v
                .trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite() && *v != 0.0)
                .ok_or_else(|| {
                    Error::invalid(format!(
                        "column mapping '{spec}': the scale must be a non-zero number"
                    ))
                })?,
            None => 1.0,
        };
        if parts.next().is_some() {
            return Err(Error::invalid(format!(
                "column mapping '{spec}': too many ':' parts"
            )));
        }
        let src = match quantity {
            Quantity::Time => ColumnSource {
                column,
                unit: None,
                time_unit: match unit_text {
                    None | Some("s") => TimeUnit::Seconds,
                    Some("samples") => TimeUnit::Samples,
                    Some(other) => {
                        return Err(Error::invalid(format!(
                            "time unit '{other}': expected s or samples"
                        )));
                    }
                },
                scale,
            },
            Quantity::Gyro(_) | Quantity::Acc(_) => {
                let unit: Unit = unit_text
                    .ok_or_else(|| {
                        Error::invalid(format!(
                            "column mapping '{spec}': give the unit, e.g. {rest}:dps"
                        ))
                    })?
                    .parse()?;
                let ok = match quantity {
                    Quantity::Gyro(_) => matches!(unit, Unit::DegPerSec | Unit::RadPerSec),
                    _ => matches!(unit, Unit::G | Unit::MetersPerSec2),
                };
                if !ok {
                    return Err(Error::invalid(format!(
                        "column mapping '{spec}': six-axis recordings must be in physical units (dps, radps; mps2, g)"
                    )));
                }
                ColumnSource {
                    column,
                    unit: Some(unit),
                    time_unit: TimeUnit::Seconds,
                    scale,
                }
            }
        };
        self.entries.retain(|(q, _)| *q != quantity);
        self.entries.push((quantity, src));
        Ok(())
    }

    /// The project schema's entries, from a header.
    pub(crate) fn gaitcal_from_header(
        names: &[String],
        loc: &Location,
    ) -> Result<Vec<(Quantity, ColumnSource)>> {
        let mut entries = Vec::new();
        if names.iter().any(|n| n == "time_s") {
            entries.push((
                Quantity::Time,
                ColumnSource {
                    column: "time_s".into(),
                    unit: None,
                    time_unit: TimeUnit::Seconds,
                    scale: 1.0,
                },
            ));
        }
        for (prefix, make) in [
            ("gyro", Quantity::Gyro as fn(usize) -> Quantity),
            ("acc", Quantity::Acc),
        ] {
            for (i, axis) in ["x", "y", "z"].iter().enumerate() {
                let stem = format!("{prefix}_{axis}_");
                let found: Vec<&String> = names.iter().filter(|n| n.starts_with(&stem)).collect();
                let name = match found.as_slice() {
                    [one] => *one,
                    [] => {
                        return Err(Error::parse(
                            loc.clone(),
                            format!("missing column: {stem}<unit>"),
                        ));
                    }
                    _ => {
                        return Err(Error::parse(
                            loc.clone(),
                            format!("more than one {stem}<unit> column"),
                        ));
                    }
                };
                let unit: Unit = name[stem.len()..]
                    .parse()
                    .map_err(|e: Error| Error::parse(loc.clone(), e.to_string()))?;
                entries.push((make(i), source(name, unit)));
            }
        }
        Ok(entries)
    }
}

/// Where a six-axis recording's samples come from, as a user names them: a named format (None:
/// only the columns mapped), the map's entries over it, the header rows (the format's own
/// unless given; one for a file read by its map alone) and the rate that replaces (or supplies)
/// the time column. The one rule by which every front end's `format`, `map` and `header_rows`
/// become a [`ColumnMap`], read with the rate by [`super::read_recording`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RecordingSource {
    /// The named format, or None for a file read by its map alone.
    pub format: Option<Format>,
    /// `QUANTITY=COLUMN[:UNIT[:SCALE]]` entries, each over the format's for its quantity.
    pub maps: Vec<String>,
    /// Header rows, when not the format's own.
    pub header_rows: Option<usize>,
    /// The sampling rate (Hz), which replaces the time column; None: the file's time column.
    pub rate_hz: Option<f64>,
}

impl RecordingSource {
    /// The column map this source names; an error for a malformed entry or a quantity mapped
    /// twice.
    pub fn column_map(&self) -> Result<ColumnMap> {
        let mut map = match self.format {
            Some(f) => ColumnMap::of(f),
            None => ColumnMap {
                header_rows: 1,
                entries: Vec::new(),
            },
        };
        if let Some(h) = self.header_rows {
            map.header_rows = h;
        }
        map.set_all(&self.maps)?;
        Ok(map)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_source_names_its_map_by_one_rule() {
        let gaitmap = RecordingSource {
            format: Some(Format::Gaitmap(Foot::Left)),
            ..Default::default()
        };
        let m = gaitmap.column_map().unwrap();
        assert_eq!(m, ColumnMap::of(Format::Gaitmap(Foot::Left)));
        assert_eq!(m.header_rows, 2);
        let given = RecordingSource {
            header_rows: Some(3),
            maps: vec!["gyro_y=g:dps:-1".into()],
            ..gaitmap.clone()
        };
        let m = given.column_map().unwrap();
        assert_eq!(m.header_rows, 3);
        let (_, y) = m
            .entries
            .iter()
            .find(|(q, _)| *q == Quantity::Gyro(1))
            .unwrap();
        assert_eq!((y.column.as_str(), y.scale), ("g", -1.0));
        let alone = RecordingSource {
            maps: vec!["gyro_x=a:dps".into()],
            ..Default::default()
        };
        let m = alone.column_map().unwrap();
        assert_eq!((m.header_rows, m.entries.len()), (1, 1));
        let twice = RecordingSource {
            maps: vec!["gyro_x=a:dps".into(), "gyro_x=b:dps".into()],
            ..Default::default()
        };
        assert!(twice.column_map().is_err());
    }

    #[test]
    fn a_format_is_read_back_from_its_name() {
        let all = [
            Format::Gaitcal,
            Format::Gaitmap(Foot::Left),
            Format::Gaitmap(Foot::Right),
            Format::Imucal,
            Format::Pyshoe,
        ];
        let names: Vec<String> = all.iter().map(|f| f.to_string()).collect();
        assert_eq!(
            names,
            [
                "six-axis",
                "gaitmap-left",
                "gaitmap-right",
                "imucal",
                "pyshoe"
            ]
        );
        for (f, n) in all.iter().zip(&names) {
            assert_eq!(n.parse::<Format>().unwrap(), *f);
        }
        assert_eq!(Format::default(), Format::Gaitcal);
    }
}
