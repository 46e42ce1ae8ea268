//! The one error type of the crate.
//!
//! Every public function that can meet bad input returns [`Result`]. Nothing reachable from
//! public input panics. Errors that concern a file carry a [`Location`] (file, line, column),
//! so that the command line can print `trial.csv:12:3 (gyro_mV): ...` and Python can expose the
//! same fields.

use std::fmt;
use std::path::PathBuf;

/// Where in an input file a problem was found. Lines and columns are 1-based, as in editors.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Location {
    /// The file, when the input came from one.
    pub path: Option<PathBuf>,
    /// The 1-based line in the file.
    pub line: Option<u64>,
    /// The 1-based column (a CSV field index, or a character column in JSON).
    pub column: Option<usize>,
    /// The CSV column's header name, when known.
    pub column_name: Option<String>,
}

impl Location {
    /// A location that names only a file.
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Self {
            path: Some(path.into()),
            ..Self::default()
        }
    }

    /// The same location at a given line.
    pub fn at_line(mut self, line: u64) -> Self {
        self.line = Some(line);
        self
    }

    /// The same location at a given 1-based column.
    pub fn at_column(mut self, column: usize) -> Self {
        self.column = Some(column);
        self
    }

    /// The same location at a named CSV column (1-based index and header name).
    pub fn at_named_column(mut self, column: usize, name: impl Into<String>) -> Self {
        self.column = Some(column);
        self.column_name = Some(name.into());
        self
    }
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.path {
            Some(p) => write!(f, "{}", p.display())?,
            None => write!(f, "<input>")?,
        }
        if let Some(line) = self.line {
            write!(f, ":{line}")?;
            if let Some(column) = self.column {
                write!(f, ":{column}")?;
            }
        }
        if let Some(name) = &self.column_name {
            write!(f, " (column '{name}')")?;
        }
        Ok(())
    }
}

/// Every failure gaitcal reports.
///
/// The variants fall into two families, which the command line maps to exit codes:
/// bad input or usage (exit 2) and a fit that failed (exit 1, [`Error::FitFailed`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The operating system's error.
        #[source]
        source: std::io::Error,
    },

    /// A file is malformed (CSV or JSON syntax, a missing or duplicate column, a bad cell).
    #[error("{location}: {message}")]
    Parse {
        /// File, line and column.
        location: Location,
        /// What is wrong.
        message: String,
    },

    /// A sensor file (`gaitcal.sensor.v1`) is missing keys, of the wrong schema, or does not
    /// fit the trial it is applied to.
    #[error("sensor file {location}: {message}")]
    Sensor {
        /// The sensor file.
        location: Location,
        /// What is wrong.
        message: String,
    },

    /// A signal is too short for the operation (for example shorter than the filter's pad).
    #[error("{what} has {len} samples; at least {min} are needed")]
    TooShort {
        /// Which signal.
        what: String,
        /// Its length.
        len: usize,
        /// The smallest length that works.
        min: usize,
    },

    /// Arrays that must have one length do not.
    #[error("length mismatch: {what} has {found} samples, expected {expected}")]
    LengthMismatch {
        /// Which array.
        what: String,
        /// The length it should have.
        expected: usize,
        /// The length it has.
        found: usize,
    },

    /// A NaN or infinite value where finite numbers are required.
    #[error("{what} has a non-finite value ({value}) at sample {index}")]
    NonFinite {
        /// Which array.
        what: String,
        /// The 0-based sample index.
        index: usize,
        /// The value found.
        value: f64,
    },

    /// A parameter is out of its domain (a cut-off at or above Nyquist, a negative rate, a
    /// decimation that does not divide the rate, a bracket with lo >= hi, a target of 5 m...),
    /// or a file's content is (a rate no foot IMU records at, an accelerometer that does not
    /// read gravity at rest): then `location` names the file.
    #[error("{}{message}", located(location.as_ref()))]
    InvalidParameter {
        /// What is wrong, and what would fix it.
        message: String,
        /// The file whose content it concerns, when it concerns one.
        location: Option<Location>,
    },

    /// Segmentation failed: no still period at the start or the end of a trial.
    #[error("{what}: {message}")]
    Segmentation {
        /// The trial (its path, or a description).
        what: String,
        /// What was not found, and the thresholds used.
        message: String,
    },

    /// The in-use calibration could not produce a sensitivity.
    #[error("fit failed: {0}")]
    FitFailed(String),
}

impl Error {
    /// A [`Error::InvalidParameter`] from anything printable.
    pub fn invalid(message: impl Into<String>) -> Self {
        Self::InvalidParameter {
            message: message.into(),
            location: None,
        }
    }

    /// A [`Error::InvalidParameter`] about the content of the file at `path`: printed as
    /// `path: message`, with the path in [`Error::location`].
    pub fn invalid_in(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::InvalidParameter {
            message: message.into(),
            location: Some(Location::file(path)),
        }
    }

    /// The same error, about the file at `path` when it named none: what an operation on a
    /// file does with the errors its parts raise about the file's content, so that every such
    /// error names it (the command line's message, Python's `path`).
    pub fn in_file(self, path: &std::path::Path) -> Self {
        match self {
            Self::InvalidParameter {
                message,
                location: None,
            } => Self::invalid_in(path, message),
            other => other,
        }
    }

    /// A [`Error::Parse`] at a location.
    pub fn parse(location: Location, message: impl Into<String>) -> Self {
        Self::Parse {
            location,
            message: message.into(),
        }
    }

    /// True for a failed fit (exit code 1), false for bad input or usage (exit code 2).
    pub fn is_fit_failure(&self) -> bool {
        matches!(self, Self::FitFailed(_))
    }

    /// The same error with its line moved `by` lines on: a part of a file parsed alone names
    /// the file's own line.
    pub(crate) fn with_lines_shifted(mut self, by: u64) -> Self {
        if let Self::Parse { location, .. } = &mut self
            && let Some(line) = &mut location.line
        {
            *line += by;
        }
        self
    }

    /// The file location, when the error concerns a file.
    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Parse { location, .. } | Self::Sensor { location, .. } => Some(location),
            Self::InvalidParameter { location, .. } => location.as_ref(),
            _ => None,
        }
    }
}

/// `location: ` for an error that has one, nothing for one that has none.
fn located(location: Option<&Location>) -> String {
    location.map(|l| format!("{l}: ")).unwrap_or_default()
}

/// The crate's result type.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that every value is finite, naming the first offender.
pub(crate) fn ensure_finite(what: &str, values: &[f64]) -> Result<()> {
    // A value is finite unless all its exponent bits are set; or-ing that test over a chunk
    // vectorises, and only a chunk that fails is searched for its first bad sample.
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    let all_finite = values.chunks(64).all(|c| {
        !c.iter()
            .fold(false, |bad, v| bad | (v.to_bits() & EXPONENT == EXPONENT))
    });
    if all_finite {
        return Ok(());
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite {
            what: what.to_string(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

/// Checks six-axis samples (gyroscope x, y, z, then accelerometer x, y, z): at least two, all of
/// one length, all finite. `what` names them in the too-short message.
pub(crate) fn ensure_six_axis(what: &str, gyro: [&[f64]; 3], acc: [&[f64]; 3]) -> Result<()> {
    six_axis_checked(what, gyro, acc, true)
}

/// [`ensure_six_axis`] but for the values, known to be finite: two samples or more, six columns
/// of one length.
pub(crate) fn ensure_six_axis_shape(what: &str, gyro: [&[f64]; 3], acc: [&[f64]; 3]) -> Result<()> {
    six_axis_checked(what, gyro, acc, false)
}

/// The checks of [`ensure_six_axis`], column by column (its length, then its values when
/// `finite`), so that the fault named is the first column's.
fn six_axis_checked(what: &str, gyro: [&[f64]; 3], acc: [&[f64]; 3], finite: bool) -> Result<()> {
    let n = gyro[0].len();
    if n < 2 {
        return Err(Error::TooShort {
            what: what.to_string(),
            len: n,
            min: 2,
        });
    }
    let names = ["gyro_x", "gyro_y", "gyro_z", "acc_x", "acc_y", "acc_z"];
    for (name, v) in names.iter().zip(gyro.iter().chain(&acc)) {
        if v.len() != n {
            return Err(Error::LengthMismatch {
                what: name.to_string(),
                expected: n,
                found: v.len(),
            });
        }
        if finite {
            ensure_finite(name, v)?;
        }
    }
    Ok(())
}

/// Checks that a scalar parameter is finite and strictly positive.
/// A number as a message prints it (the front ends use it too): six significant digits, in exponent form beyond 1e6 and
/// below 1e-3. `{}` of an f64 prints every digit (1e300 as 301 of them, a rate fitted to a time
/// column as 200.00143652398953), where a reader needs the magnitude and a few figures.
#[derive(Debug, Clone, Copy)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        let a = x.abs();
        if !x.is_finite() || x == 0.0 {
            return write!(f, "{x}");
        }
        if !(1e-3..1e6).contains(&a) {
            // `{:.5e}` rounds to six significant digits; its trailing zeros are dropped.
            let text = format!("{x:.5e}");
            let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
            let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
            return write!(f, "{mantissa}e{exponent}");
        }
        // Six significant digits: as many decimals as the magnitude leaves.
        let decimals = (5 - a.log10().floor() as i32).max(0) as usize;
        let text = format!("{x:.decimals$}");
        let text = if text.contains('.') {
            text.trim_end_matches('0').trim_end_matches('.')
        } else {
            &text
        };
        write!(f, "{text}")
    }
}

/// A number printed with `.1` decimals (`{:.decimals$}`) while that stays short (under 1e9 in
/// magnitude), and as [`Num`] beyond: a time or a ratio from a corrupt cell (1e300) would
/// otherwise print some 300 digits.
#[derive(Debug, Clone, Copy)]
pub struct Fixed(pub f64, pub usize);

impl std::fmt::Display for Fixed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let Self(x, decimals) = *self;
        if x.is_finite() && x.abs() < 1e9 {
            write!(f, "{x:.decimals$}")
        } else {
            write!(f, "{}", Num(x))
        }
    }
}

pub(crate) fn ensure_positive(what: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "{what} must be a finite number > 0, got {}",
            Num(value)
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_have_six_significant_digits() {
        for (x, text) in [
            (1e300, "1e300"),
            (-1e-300, "-1e-300"),
            (4.336839839590623e-18, "4.33684e-18"),
            (200.00143652398953, "200.001"),
            (100.00071826199476, "100.001"),
            (0.1234567891234, "0.123457"),
            (0.2, "0.2"),
            (15.0, "15"),
            (123456.7, "123457"),
            (999999.9, "1000000"),
            (0.001, "0.001"),
            (0.0, "0"),
            (-3.5, "-3.5"),
            (f64::NAN, "NaN"),
        ] {
            assert_eq!(Num(x).to_string(), text, "{x}");
        }
        assert_eq!(Fixed(14.0001756, 3).to_string(), "14.000");
        assert_eq!(Fixed(1e300, 3).to_string(), "1e300");
        assert_eq!(Fixed(-2.5e9, 0).to_string(), "-2.5e9");
    }

    #[test]
    fn location_prints_file_line_column_and_name() {
        let loc = Location::file("t.csv")
            .at_line(12)
            .at_named_column(3, "gyro_mV");
        assert_eq!(loc.to_string(), "t.csv:12:3 (column 'gyro_mV')");
        assert_eq!(Location::file("s.json").to_string(), "s.json");
    }

    #[test]
    fn only_fit_failures_are_fit_failures() {
        assert!(Error::FitFailed("x".into()).is_fit_failure());
        assert!(!Error::invalid("x").is_fit_failure());
    }

    #[test]
    fn ensure_finite_names_the_first_bad_sample() {
        let e = ensure_finite("gyro", &[1.0, f64::NAN, f64::INFINITY]).unwrap_err();
        match e {
            Error::NonFinite { index, .. } => assert_eq!(index, 1),
            other => panic!("unexpected {other:?}"),
        }
        assert!(ensure_positive("rate", 0.0).is_err());
        assert!(ensure_positive("rate", f64::NAN).is_err());
        assert!(ensure_positive("rate", 1.0).is_ok());
    }

    #[test]
    fn an_error_about_a_file_names_it_once() {
        let p = std::path::Path::new("walk.csv");
        let e = Error::invalid("no time column").in_file(p);
        assert_eq!(e.to_string(), "walk.csv: no time column");
        assert_eq!(e.location().and_then(|l| l.path.as_deref()), Some(p));
        // A location already given stays; other errors are left as they are.
        let e = Error::invalid_in("other.csv", "x").in_file(p);
        assert_eq!(e.to_string(), "other.csv: x");
        assert!(Error::FitFailed("y".into()).in_file(p).location().is_none());
        assert_eq!(Error::invalid("z").to_string(), "z");
        assert!(Error::invalid("z").location().is_none());
    }
}
