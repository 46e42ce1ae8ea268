//! Trials and their CSV form .
//!
//! A trial CSV has a header row, comma separated; lines starting with `#` are comments.
//! Columns are matched by name, in any order; other columns are ignored:
//!
//! | column | meaning |
//! |---|---|
//! | `time_s` | time (s); must increase and be uniform within 1 %; not needed with a given rate |
//! | `gyro_<u>` | the sagittal gyroscope, `u` ∈ `mV V counts dps radps` |
//! | `gyro_y_<u>` | 6-axis files: the lateral gyroscope; the sagittal rate is `−gyro_y` |
//! | `acc_x_<u>`, `acc_z_<u>` | the accelerometer, `u` ∈ `mV V counts g mps2` |
//! | `temp_C` | optional temperature (°C) |
//!
//! Every error names the file, and the line and column where they apply.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result, ensure_finite, ensure_positive};
use crate::io::write_atomic;
use crate::units::Unit;

mod prepare;
mod read;
mod track;

pub use prepare::{FilteredTrial, PrepareOptions, PreparedTrial, SATURATION_RUN, saturated};
pub use read::{ReadOptions, parse_trial, read_trial};
pub use track::{PlanarDisplacement, TimeWindow, Track, TrackReport, track};

/// One recorded channel with its unit.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// The unit of the values.
    pub unit: Unit,
    /// The samples.
    pub values: Vec<f64>,
}

impl Channel {
    /// A channel from its unit and values.
    pub fn new(unit: Unit, values: Vec<f64>) -> Self {
        Self { unit, values }
    }
}

/// One recording of the foot IMU: the sagittal gyroscope, two accelerometer axes and,
/// optionally, the temperature, sampled uniformly.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    name: String,
    rate_hz: f64,
    start_s: f64,
    gyro: Channel,
    acc_x: Channel,
    acc_z: Channel,
    temp_c: Option<Vec<f64>>,
}

impl Trial {
    /// A hash of the trial's rate and samples (not its name): two trials with the same
    /// fingerprint are the same recording given twice (the same path, or a copy).
    pub fn fingerprint(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::hash::DefaultHasher::new();
        self.rate_hz.to_bits().hash(&mut h);
        self.start_s.to_bits().hash(&mut h);
        for c in [&self.gyro, &self.acc_x, &self.acc_z] {
            c.unit.suffix().hash(&mut h);
            c.values.iter().for_each(|v| v.to_bits().hash(&mut h));
        }
        if let Some(t) = &self.temp_c {
            t.iter().for_each(|v| v.to_bits().hash(&mut h));
        }
        h.finish()
    }

    /// Builds a trial, checking units, lengths and values. `name` is used in messages and
    /// reports (the file path for a trial read from disk).
    pub fn new(
        name: impl Into<String>,
        rate_hz: f64,
        gyro: Channel,
        acc_x: Channel,
        acc_z: Channel,
        temp_c: Option<Vec<f64>>,
    ) -> Result<Self> {
        ensure_positive("sampling rate (Hz)", rate_hz)?;
        if !gyro.unit.is_gyro_unit() {
            return Err(Error::invalid(format!(
                "{} is not a gyroscope unit",
                gyro.unit
            )));
        }
        for (axis, c) in [("acc_x", &acc_x), ("acc_z", &acc_z)] {
            if !c.unit.is_accel_unit() {
                return Err(Error::invalid(format!(
                    "{axis}: {} is not an accelerometer unit",
                    c.unit
                )));
            }
        }
        let n = gyro.values.len();
        if n < 2 {
            return Err(Error::TooShort {
                what: "trial".into(),
                len: n,
                min: 2,
            });
        }
        for (what, len) in [
            ("acc_x", acc_x.values.len()),
            ("acc_z", acc_z.values.len()),
            ("temp_C", temp_c.as_ref().map_or(n, Vec::len)),
        ] {
            if len != n {
                return Err(Error::LengthMismatch {
                    what: what.into(),
                    expected: n,
                    found: len,
                });
            }
        }
        ensure_finite("gyroscope", &gyro.values)?;
        ensure_finite("acc_x", &acc_x.values)?;
        ensure_finite("acc_z", &acc_z.values)?;
        if let Some(t) = &temp_c {
            ensure_finite("temp_C", t)?;
        }
        Ok(Self {
            name: name.into(),
            rate_hz,
            start_s: 0.0,
            gyro,
            acc_x,
            acc_z,
            temp_c,
        })
    }

    /// The trial's name (its path when read from a file).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The same trial under another name.
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.name = name.into();
        self
    }

    /// The time of the first sample (s).
    pub fn start_s(&self) -> f64 {
        self.start_s
    }

    /// The same trial starting at another time (s).
    pub fn with_start_s(mut self, start_s: f64) -> Self {
        self.start_s = start_s;
        self
    }

    /// The sampling rate (Hz).
    pub fn rate_hz(&self) -> f64 {
        self.rate_hz
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.gyro.values.len()
    }

    /// Always false: a trial has at least two samples.
    pub fn is_empty(&self) -> bool {
        self.gyro.values.is_empty()
    }

    /// The duration (s) from the first to the last sample.
    pub fn duration_s(&self) -> f64 {
        (self.len() - 1) as f64 / self.rate_hz
    }

    /// The sagittal gyroscope (toe-up positive).
    pub fn gyro(&self) -> &Channel {
        &self.gyro
    }

    /// The forward accelerometer axis.
    pub fn acc_x(&self) -> &Channel {
        &self.acc_x
    }

    /// The normal accelerometer axis.
    pub fn acc_z(&self) -> &Channel {
        &self.acc_z
    }

    /// The temperature (°C), when recorded.
    pub fn temp_c(&self) -> Option<&[f64]> {
        self.temp_c.as_deref()
    }

    /// The CSV text of the trial in the project's schema.
    pub fn to_csv(&self) -> String {
        let mut header = vec![
            "time_s".to_string(),
            format!("gyro_{}", self.gyro.unit),
            format!("acc_x_{}", self.acc_x.unit),
            format!("acc_z_{}", self.acc_z.unit),
        ];
        if self.temp_c.is_some() {
            header.push("temp_C".into());
        }
        let mut out = header.join(",");
        out.push('\n');
        for i in 0..self.len() {
            let t = self.start_s + i as f64 / self.rate_hz;
            out.push_str(&format!(
                "{t},{},{},{}",
                self.gyro.values[i], self.acc_x.values[i], self.acc_z.values[i]
            ));
            if let Some(temp) = &self.temp_c {
                out.push_str(&format!(",{}", temp[i]));
            }
            out.push('\n');
        }
        out
    }

    /// Writes the trial as CSV, atomically.
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        write_atomic(path, self.to_csv().as_bytes())
    }
}

/// Where the trials of a fit come from. A fit reads each trial when it processes it, and reads
/// it again for the errors at the mean sensitivity unless its prepared data fit in
/// [`FitOptions::memory_budget_bytes`](crate::fit::FitOptions::memory_budget_bytes): memory stays bounded however many trials there are.
pub trait TrialSource: Sync {
    /// Number of trials.
    fn len(&self) -> usize;
    /// Trial `index` (0-based).
    fn load(&self, index: usize) -> Result<Cow<'_, Trial>>;
    /// True when there are no trials.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

impl TrialSource for [Trial] {
    fn len(&self) -> usize {
        <[Trial]>::len(self)
    }
    fn load(&self, index: usize) -> Result<Cow<'_, Trial>> {
        self.get(index)
            .map(Cow::Borrowed)
            .ok_or_else(|| Error::invalid(format!("no trial {index}")))
    }
}

impl TrialSource for Vec<Trial> {
    fn len(&self) -> usize {
        self.as_slice().len()
    }
    fn load(&self, index: usize) -> Result<Cow<'_, Trial>> {
        self.as_slice().load(index)
    }
}

/// Trial CSV files, read one at a time as a fit processes them (see
/// [`TrialSource`]).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CsvFiles {
    /// The files.
    pub paths: Vec<PathBuf>,
    /// How to read them.
    pub options: ReadOptions,
}

impl TrialSource for CsvFiles {
    fn len(&self) -> usize {
        self.paths.len()
    }
    fn load(&self, index: usize) -> Result<Cow<'_, Trial>> {
        let path = self
            .paths
            .get(index)
            .ok_or_else(|| Error::invalid(format!("no trial {index}")))?;
        Ok(Cow::Owned(read_trial(path, &self.options)?))
    }
}
