//! The in-use sensitivity of an IMU, saved with its calibration and carried to its later
//! recordings (paper §3.2: the mean S of the calibration trials "is then used" for the
//! sensor's recordings).
//!
//! The six-axis calibration file `gaitcal.imu6.v2` holds two optional parts: `ferraris`, the
//! lab calibration of `gaitcal calibrate ferraris` (a whole `gaitcal.imu6.v1` document, which
//! is read as a v2 file with that part only), and `in_use`, the sensitivity a study fitted
//! ([`super::fit_study`]). A recording read with the file is first put through the Ferraris
//! matrices, `x = M⁻¹(u − b)`, and then reconstructed at the in-use S on its axes: the very
//! strides a sensitivity given by hand with those axes gives.
//!
//! S depends on the columns (their order, signs and units) and, through the integration, on
//! the rate (docs/accuracy.md, 'Rates'), so the file states both and a recording of other
//! columns or at another rate is refused.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Location, Num, Result};
use crate::lab::ImuCalibration;
use crate::recording::Recording;
use crate::schema;
use crate::strides::{MAX_RECORDING_S, MIN_RECORDING_S, Method, ScaledAxes};

/// A recording's rate may differ from the in-use S's by this fraction (the decimation
/// study's tolerance, [`crate::strides::fit_at_rates`]).
pub const RATE_TOLERANCE: f64 = 0.05;

/// The sensitivity a study found for an IMU, and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InUseSensitivity {
    /// The mean S over the study's converged recordings (recorded/true rate).
    pub sensitivity: f64,
    /// Its SD over the recordings.
    pub sensitivity_sd: Option<f64>,
    /// Its Student-t 95 % interval.
    pub sensitivity_ci95: Option<[f64; 2]>,
    /// The gyroscope axes S scales.
    pub scaled_axes: ScaledAxes,
    /// The stride reconstruction it was fitted with.
    pub method: Method,
    /// The rate it was fitted at (Hz).
    pub rate_hz: f64,
    /// The columns it was fitted on ([`crate::recording::ColumnMap::describe`]).
    pub columns: String,
    /// The study file.
    pub study: String,
    /// The study's recordings, and how many converged.
    pub recordings: usize,
    /// See [`InUseSensitivity::recordings`].
    pub converged: usize,
    /// The date of the fit (UTC, YYYY-MM-DD).
    pub date: String,
}

impl InUseSensitivity {
    /// Where it came from, in words: `from STUDY (N of M recordings converged, DATE)`.
    pub fn source(&self) -> String {
        format!(
            "from {} ({} of {} recordings converged, {})",
            self.study, self.converged, self.recordings, self.date
        )
    }
}

/// A six-axis IMU's calibration file (`gaitcal.imu6.v2`; a v1 file is its `ferraris` part).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuFile {
    /// Always [`schema::IMU6_V2`] when written.
    pub schema: String,
    /// The lab calibration (`gaitcal calibrate ferraris`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ferraris: Option<ImuCalibration>,
    /// The in-use sensitivity of a study.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub in_use: Option<InUseSensitivity>,
}

impl ImuFile {
    /// Reads a `gaitcal.imu6.v2` file, or a `gaitcal.imu6.v1` one as its `ferraris` part.
    pub fn read(path: &Path) -> Result<Self> {
        let text = crate::io::read_text(path)?;
        let at = |e: &serde_json::Error| {
            Location::file(path)
                .at_line(e.line() as u64)
                .at_column(e.column())
        };
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Error::parse(at(&e), format!("not JSON: {e}")))?;
        let file = match value.get("schema").and_then(|s| s.as_str()) {
            Some(schema::IMU6) => Self {
                schema: schema::IMU6_V2.into(),
                ferraris: Some(ImuCalibration::read(path)?),
                in_use: None,
            },
            Some(schema::IMU6_V2) => serde_json::from_str(&text).map_err(|e| {
                Error::parse(
                    at(&e),
                    format!("not a six-axis calibration ({}): {e}", schema::IMU6_V2),
                )
            })?,
            other => {
                return Err(Error::parse(
                    Location::file(path),
                    format!(
                        "schema {} is neither {} nor {}: a six-axis calibration comes from a \
                         Ferraris session or a study fit",
                        other.map_or("missing".to_string(), |s| format!("'{s}'")),
                        schema::IMU6,
                        schema::IMU6_V2
                    ),
                ));
            }
        };
        file.check()
            .map_err(|e| Error::parse(Location::file(path), e.to_string()))?;
        Ok(file)
    }

    /// An error unless the parts are what their schema says.
    fn check(&self) -> Result<()> {
        if let Some(f) = &self.ferraris {
            if f.schema != schema::IMU6 {
                return Err(Error::invalid(format!(
                    "its ferraris part has schema '{}', not {}",
                    f.schema,
                    schema::IMU6
                )));
            }
            f.check()?;
        }
        if let Some(u) = &self.in_use {
            let s = u.sensitivity;
            if !(s.is_finite() && (MIN_RECORDING_S..=MAX_RECORDING_S).contains(&s)) {
                return Err(Error::invalid(format!(
                    "its in-use sensitivity {s:.4e} is not a recorded/true rate within \
                     [{MIN_RECORDING_S}, {MAX_RECORDING_S}]"
                )));
            }
            if !(u.rate_hz.is_finite() && u.rate_hz > 0.0) {
                return Err(Error::invalid(format!(
                    "its in-use rate {:.4e} Hz is not a rate",
                    u.rate_hz
                )));
            }
        }
        Ok(())
    }

    /// The file as JSON text.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The calibration file at `path` to update, or an empty one when there is none yet: read
    /// before a study is fitted, so that a path that is no calibration fails first.
    pub fn read_or_new(path: &Path) -> Result<Self> {
        if std::fs::metadata(path).is_ok() {
            return Self::read(path);
        }
        Ok(Self {
            schema: schema::IMU6_V2.into(),
            ferraris: None,
            in_use: None,
        })
    }

    /// This file with `in_use` (replacing any earlier one), written to `path` as
    /// `gaitcal.imu6.v2`, atomically; its Ferraris part is kept.
    pub fn save_in_use(mut self, path: &Path, in_use: InUseSensitivity) -> Result<Self> {
        self.schema = schema::IMU6_V2.into();
        self.in_use = Some(in_use);
        crate::io::write_atomic(path, self.to_json().as_bytes())?;
        Ok(self)
    }

    /// `rec` through the Ferraris matrices, after checking that it is a recording the in-use
    /// S applies to ([`ImuFile::check_recording`]); `columns` is the recording's
    /// [`crate::recording::ColumnMap::describe`], None when unknown (a recording made from arrays).
    pub fn apply(&self, rec: &Recording, columns: Option<&str>) -> Result<Recording> {
        self.check_recording(rec.name(), columns, rec.rate_hz())?;
        match &self.ferraris {
            Some(f) => f.apply(rec),
            None => Ok(rec.clone()),
        }
    }

    /// An error unless the in-use S (when the file has one) applies to the recording `name`
    /// read through `columns` ([`crate::recording::ColumnMap::describe`]; None: unknown, not checked) at
    /// `rate_hz`: the same columns, and a rate within [`RATE_TOLERANCE`].
    pub fn check_recording(&self, name: &str, columns: Option<&str>, rate_hz: f64) -> Result<()> {
        let Some(u) = &self.in_use else {
            return Ok(());
        };
        if let Some(columns) = columns
            && columns != u.columns
        {
            return Err(Error::invalid(format!(
                "{name}: the in-use sensitivity was fitted on other columns ({}) than this \
                 recording's ({columns}): a sensitivity holds for one IMU read one way",
                u.columns
            )));
        }
        if (rate_hz / u.rate_hz - 1.0).abs() > RATE_TOLERANCE {
            return Err(Error::invalid(format!(
                "{name}: the in-use sensitivity was fitted at {:.1} Hz and this recording is at \
                 {rate_hz:.1} Hz: S depends on the rate; fit a study at this rate",
                u.rate_hz
            )));
        }
        Ok(())
    }

    /// The sensitivity and axes to reconstruct at: the in-use ones, or those given when the
    /// file has none (defaults: S = 1, the pitch axis). Giving a sensitivity or other axes as
    /// well as an in-use S is an error: the two would be multiplied or one silently dropped.
    pub fn sensitivity(
        file: Option<&Self>,
        given: Option<f64>,
        axes: Option<ScaledAxes>,
    ) -> Result<(f64, ScaledAxes)> {
        let Some(u) = file.and_then(|f| f.in_use.as_ref()) else {
            return Ok((given.unwrap_or(1.0), axes.unwrap_or_default()));
        };
        if let Some(s) = given {
            return Err(Error::invalid(format!(
                "a sensitivity ({s}) was given and the sensor file holds an in-use one (S = \
                 {:.4} from {}): give one of them",
                u.sensitivity,
                u.study,
                s = Num(s)
            )));
        }
        if let Some(a) = axes
            && a != u.scaled_axes
        {
            return Err(Error::invalid(format!(
                "the in-use sensitivity scales the {} axes, not {a}: it was fitted so",
                u.scaled_axes
            )));
        }
        Ok((u.sensitivity, u.scaled_axes))
    }
}

/// Today's date (UTC) as YYYY-MM-DD, from the system clock (Hinnant's civil-from-days).
pub fn today_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    civil_date((secs / 86_400) as i64)
}

/// The date `days` after 1970-01-01, as YYYY-MM-DD.
fn civil_date(days: i64) -> String {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_date_is_the_civil_date() {
        // Python: datetime.date(1970, 1, 1) + datetime.timedelta(days=...).
        assert_eq!(civil_date(0), "1970-01-01");
        assert_eq!(civil_date(11_016), "2000-02-29");
        assert_eq!(civil_date(20_806), "2026-12-19");
        assert_eq!(civil_date(-1), "1969-12-31");
    }

    #[test]
    fn a_sensitivity_given_beside_an_in_use_one_is_refused() {
        let file = ImuFile {
            schema: schema::IMU6_V2.into(),
            ferraris: None,
            in_use: Some(InUseSensitivity {
                sensitivity: 0.95,
                sensitivity_sd: None,
                sensitivity_ci95: None,
                scaled_axes: ScaledAxes::All,
                method: Method::Spatial,
                rate_hz: 200.0,
                columns: "x".into(),
                study: "s.csv".into(),
                recordings: 2,
                converged: 2,
                date: today_utc(),
            }),
        };
        assert_eq!(
            ImuFile::sensitivity(Some(&file), None, None).unwrap(),
            (0.95, ScaledAxes::All)
        );
        assert!(ImuFile::sensitivity(Some(&file), Some(0.9), None).is_err());
        assert!(ImuFile::sensitivity(Some(&file), None, Some(ScaledAxes::Pitch)).is_err());
        assert_eq!(
            ImuFile::sensitivity(None, Some(0.9), None).unwrap(),
            (0.9, ScaledAxes::Pitch)
        );
    }
}
