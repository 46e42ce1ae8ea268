//! Helpers shared by the commands: argument pieces, inputs and atomic outputs.

use std::path::{Path, PathBuf};

use clap::Args;
use gaitcal::filter::Padding;
use gaitcal::prepare::PrepareOptions;
use gaitcal::sensor::SensorFile;
use gaitcal::strapdown::{Drift, STANDARD_GRAVITY};
use gaitcal::trial::{ReadOptions, Trial, read_trial};

use crate::Failure;

/// Options of the S-independent pipeline, shared by `fit`, `track` and `stairs`.
#[derive(Debug, Clone, Args)]
pub struct PipelineArgs {
    /// Sensor file (gaitcal.sensor.v1) with the accelerometer calibration and the gyroscope's
    /// unit and nominal sensitivity. Without it, accelerometer columns must be in g or mps2.
    #[arg(long, value_name = "FILE")]
    pub sensor: Option<PathBuf>,
    /// Low-pass cut-off (Hz) of the zero-phase Butterworth filter (the paper: 15 Hz).
    #[arg(long, value_name = "HZ", default_value_t = 15.0)]
    pub cutoff: f64,
    /// filtfilt padding: scipy (9 samples) or matlab (6, the paper's tool).
    #[arg(long, value_name = "KIND", default_value = "scipy", value_parser = parse_padding)]
    pub padding: Padding,
    /// Velocity drift handling: linear (v = 0 at both ends of the motion) or none.
    #[arg(long, value_name = "KIND", default_value = "linear", value_parser = parse_drift)]
    pub drift: Drift,
    /// Sampling rate of the input files (Hz), for files without a time_s column.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Gravity (m/s²).
    #[arg(long, value_name = "M/S2", default_value_t = STANDARD_GRAVITY)]
    pub g0: f64,
}

impl PipelineArgs {
    pub fn prepare_options(&self) -> PrepareOptions {
        PrepareOptions {
            cutoff_hz: self.cutoff,
            padding: self.padding,
            g0: self.g0,
            ..PrepareOptions::default()
        }
    }

    pub fn sensor_file(&self) -> Result<SensorFile, Failure> {
        Ok(match &self.sensor {
            Some(p) => SensorFile::read(p)?,
            None => SensorFile::default(),
        })
    }

    pub fn read(&self, path: &Path) -> Result<Trial, Failure> {
        Ok(read_trial(path, &ReadOptions { rate_hz: self.rate })?)
    }
}

fn parse_padding(s: &str) -> Result<Padding, String> {
    s.parse().map_err(|e: gaitcal::Error| e.to_string())
}

fn parse_drift(s: &str) -> Result<Drift, String> {
    s.parse().map_err(|e: gaitcal::Error| e.to_string())
}

/// A comma-separated list of rates (a newtype, so that clap takes it as one value).
#[derive(Debug, Clone, PartialEq)]
pub struct Rates(pub Vec<f64>);

/// `1000,500,200` → [1000, 500, 200].
pub fn parse_rates(s: &str) -> Result<Rates, String> {
    let rates = s
        .split(',')
        .map(|p| {
            p.trim()
                .parse::<f64>()
                .map_err(|_| format!("'{p}' is not a rate in Hz"))
        })
        .collect::<Result<Vec<_>, _>>()?;
    if rates.iter().any(|r| !(r.is_finite() && *r > 0.0)) {
        return Err("rates must be positive numbers of Hz".into());
    }
    Ok(Rates(rates))
}

/// `LO,HI` → (LO, HI).
pub fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    match parts.as_slice() {
        [lo, hi] => {
            let lo = lo
                .trim()
                .parse::<f64>()
                .map_err(|_| format!("'{lo}' is not a number"))?;
            let hi = hi
                .trim()
                .parse::<f64>()
                .map_err(|_| format!("'{hi}' is not a number"))?;
            Ok((lo, hi))
        }
        _ => Err(format!("expected LO,HI, got '{s}'")),
    }
}

/// Refuses an output path that is one of the inputs: gaitcal never overwrites its input.
pub fn check_output(output: &Path, inputs: &[&Path]) -> Result<(), Failure> {
    let out = std::fs::canonicalize(output).ok();
    for input in inputs {
        let same = match (&out, std::fs::canonicalize(input).ok()) {
            (Some(a), Some(b)) => *a == b,
            _ => output == *input,
        };
        if same {
            return Err(Failure::Usage(format!(
                "{}: the output would overwrite an input file; choose another path",
                output.display()
            )));
        }
    }
    Ok(())
}

/// Writes an output file atomically.
pub fn write(path: &Path, contents: &str) -> Result<(), Failure> {
    Ok(gaitcal::output::write_atomic(path, contents.as_bytes())?)
}

/// Prints JSON to stdout.
pub fn print_json(json: &str) {
    println!("{json}");
}
