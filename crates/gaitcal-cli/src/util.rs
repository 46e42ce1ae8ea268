//! Helpers shared by the commands: argument pieces, inputs and atomic outputs.

use std::path::{Path, PathBuf};

use clap::Args;
use gaitcal::filter::{PAPER_CUTOFF_HZ, Padding};
use gaitcal::recording::{ColumnMap, Format, Recording, RecordingSource, read_recording};
use gaitcal::sensor::SensorFile;
use gaitcal::strapdown::Drift;
use gaitcal::strides::{GaitOptions, ScaledAxes, StanceConfig};
use gaitcal::study::ImuFile;
use gaitcal::trial::{PrepareOptions, ReadOptions, Trial, read_trial};
use gaitcal::units::STANDARD_GRAVITY;

use crate::Failure;

/// A six-axis recording's setup from `--sensor` ([`PipelineArgs::six_axis`]).
pub struct SixAxis {
    /// The sensor file.
    pub file: Option<ImuFile>,
    /// The stride options, with the axes the sensitivity scales.
    pub gait: GaitOptions,
    /// The sensitivity to reconstruct at.
    pub sensitivity: f64,
    /// The file's in-use sensitivity, when it has one.
    pub in_use: Option<f64>,
    /// Where the in-use sensitivity came from.
    pub source: Option<String>,
}

/// Options of the S-independent pipeline, shared by `fit`, `track` and `stairs`.
#[derive(Debug, Clone, Args)]
pub struct PipelineArgs {
    /// Sensor file: for trials gaitcal.sensor.v1 (the accelerometer calibration, the gyroscope's
    /// unit and nominal sensitivity; without it, accelerometer columns must be in g or mps2);
    /// for six-axis recordings gaitcal.imu6.v1 (`gaitcal calibrate ferraris`), applied to the
    /// raw recording, or gaitcal.imu6.v2 (`fit --study --write-sensor`), whose in-use S the
    /// strides are reconstructed at.
    #[arg(long, value_name = "FILE")]
    pub sensor: Option<PathBuf>,
    /// Low-pass cut-off (Hz) of the zero-phase Butterworth filter: 15 Hz for trials (the
    /// paper's); none by default for six-axis recordings (impacts would be smeared).
    #[arg(long, value_name = "HZ")]
    pub cutoff: Option<f64>,
    /// filtfilt padding: scipy (9 samples) or matlab (6, the paper's tool).
    #[arg(long, value_name = "KIND", value_parser = parse::<Padding>)]
    pub padding: Option<Padding>,
    /// Velocity drift handling: linear (v = 0 at both ends of the motion) or none.
    #[arg(long, value_name = "KIND", default_value = "linear", value_parser = parse::<Drift>)]
    pub drift: Drift,
    /// Sampling rate of the input files (Hz), for files without a time_s column.
    #[arg(long, value_name = "HZ")]
    pub rate: Option<f64>,
    /// Gravity (m/s²).
    #[arg(long, value_name = "M/S2", default_value_t = STANDARD_GRAVITY)]
    pub g0: f64,
    /// Input layout: `trial` (the sagittal CSV schema, default), or a six-axis recording:
    /// `six-axis` (gyro_x_dps ... acc_z_mps2), `gaitmap-left`, `gaitmap-right`, `imucal`,
    /// `pyshoe`.
    #[arg(long, value_name = "FORMAT", default_value = "trial")]
    pub format: String,
    /// A six-axis column mapping, QUANTITY=COLUMN[:UNIT[:SCALE]], e.g. gyro_y=gyr_y:dps:-1
    /// (quantities: time, gyro_x/y/z, acc_x/y/z; `#N` names the N-th column). Repeatable.
    #[arg(long = "map", value_name = "SPEC")]
    pub maps: Vec<String>,
    /// Header rows of the file (names joined by '/'; default: the format's own, 1 for a file
    /// read by its --map alone).
    #[arg(long, value_name = "N")]
    pub header_rows: Option<usize>,
    /// Six-axis: the gyroscope norm (deg/s; default 30) that the samples at rest stay below
    /// over the detector's window: the gyro detector's stances, or the rests within SHOE's.
    #[arg(long, value_name = "DPS")]
    pub stance_dps: Option<f64>,
    /// Six-axis: the stance detector, shoe (SHOE, the accelerometer and gyroscope likelihood
    /// ratio of Skog et al. 2010, resting where the gyroscope norm is under --stance-dps) or
    /// gyro (stances where the gyroscope norm is under --stance-dps over 0.05 s).
    #[arg(long, value_name = "KIND", value_parser = parse::<StanceConfig>)]
    pub detector: Option<StanceConfig>,
    /// Six-axis: the detector's own stances only, without the brief stances that the gait's
    /// rhythm finds in a swing too long for one stride (brisk walking, running).
    #[arg(long)]
    pub no_rhythm: bool,
    /// Six-axis fits: take targets across a stride that lasts about twice its neighbours (a
    /// stance missed there), which are refused otherwise.
    #[arg(long)]
    pub allow_missed_stances: bool,
    /// Six-axis: the gyroscope axes a sensitivity scales, pitch (y, default) or all.
    #[arg(long, value_name = "AXES", value_parser = parse::<ScaledAxes>)]
    pub axes: Option<ScaledAxes>,
    /// Six-axis, 3-D: take the velocity error as the paper's ramp only, without the step at
    /// the impacts (push-off and landing).
    #[arg(long)]
    pub no_impact_step: bool,
    /// Six-axis, 3-D: keep each stride's displacement as integrated, without rotating it back
    /// by the start tilt that its horizontal velocity ramp implies.
    #[arg(long)]
    pub no_tilt_correction: bool,
}

impl PipelineArgs {
    pub fn prepare_options(&self) -> PrepareOptions {
        PrepareOptions {
            cutoff_hz: self.cutoff.unwrap_or(PAPER_CUTOFF_HZ),
            padding: self.padding.unwrap_or_default(),
            g0: self.g0,
            ..PrepareOptions::default()
        }
    }

    /// The column map of a six-axis input, or None for a sagittal trial.
    pub fn recording_map(&self) -> Result<Option<ColumnMap>, Failure> {
        let format = match self.format.as_str() {
            "trial" if self.maps.is_empty() => return Ok(None),
            "trial" => None,
            f => Some(f.parse::<Format>()?),
        };
        let source = RecordingSource {
            format,
            maps: self.maps.clone(),
            header_rows: self.header_rows,
            rate_hz: self.rate,
        };
        Ok(Some(source.column_map()?))
    }

    /// The column map of a command that reads six-axis recordings only (`gaitcal {command}`);
    /// without --format or --map, a usage error that asks for them (`also`: what to use for
    /// a trial, when something does).
    pub fn six_axis_map(&self, command: &str, also: &str) -> Result<ColumnMap, Failure> {
        self.recording_map()?.ok_or_else(|| {
            Failure::Usage(format!(
                "gaitcal {command} reads six-axis recordings: give the recording's --format or \
                 --map{also}"
            ))
        })
    }

    /// What `--sensor` says of a six-axis recording: its lab calibration, and the sensitivity
    /// and axes to reconstruct at (its in-use S, else `sensitivity` and --axes, else 1 on the
    /// pitch axis), with the stride options.
    pub fn six_axis(&self, sensitivity: Option<f64>) -> Result<SixAxis, Failure> {
        let file = self.sensor.as_deref().map(ImuFile::read).transpose()?;
        let (sensitivity, axes) = ImuFile::sensitivity(file.as_ref(), sensitivity, self.axes)?;
        let mut gait = self.gait_options()?;
        gait.scaled_axes = axes;
        Ok(SixAxis {
            source: file
                .as_ref()
                .and_then(|f| f.in_use.as_ref())
                .map(|u| u.source()),
            in_use: file
                .as_ref()
                .and_then(|f| f.in_use.as_ref())
                .map(|u| u.sensitivity),
            file,
            gait,
            sensitivity,
        })
    }

    /// Reads a six-axis recording with `map`, through the lab calibration of `--sensor` when
    /// it has one (after checking that its in-use S applies to this recording).
    pub fn read_recording(
        &self,
        path: &Path,
        map: &ColumnMap,
        setup: &SixAxis,
    ) -> Result<Recording, Failure> {
        let rec = read_recording(path, map, self.rate)?;
        match &setup.file {
            Some(f) => Ok(f.apply(&rec, Some(&map.describe()))?),
            None => Ok(rec),
        }
    }

    pub fn gait_options(&self) -> Result<GaitOptions, Failure> {
        Ok(GaitOptions {
            cutoff_hz: self.cutoff,
            stance: self
                .detector
                .unwrap_or_default()
                .with(self.stance_dps, !self.no_rhythm),
            g0: self.g0,
            drift: self.drift,
            scaled_axes: self.axes.unwrap_or_default(),
            impact_step: !self.no_impact_step,
            tilt_correction: !self.no_tilt_correction,
            allow_missed_stances: self.allow_missed_stances,
            ..GaitOptions::default()
        })
    }

    pub fn sensor_file(&self) -> Result<SensorFile, Failure> {
        Ok(match &self.sensor {
            Some(p) => SensorFile::read(p)?,
            None => SensorFile::default(),
        })
    }

    /// The six-axis options given (which a sagittal trial has no use for).
    pub fn recording_flags(&self) -> Vec<(&'static str, bool)> {
        vec![
            ("--stance-dps", self.stance_dps.is_some()),
            ("--detector", self.detector.is_some()),
            ("--no-rhythm", self.no_rhythm),
            ("--allow-missed-stances", self.allow_missed_stances),
            ("--axes", self.axes.is_some()),
            ("--no-impact-step", self.no_impact_step),
            ("--no-tilt-correction", self.no_tilt_correction),
            ("--header-rows", self.header_rows.is_some()),
        ]
    }

    /// The trial options given (which a six-axis recording has no use for: it is read in
    /// physical units through --format or --map, and not low-pass filtered unless --cutoff).
    /// `--sensor` applies to both: a trial's sensor file, or a recording's six-axis calibration.
    pub fn trial_flags(&self) -> Vec<(&'static str, bool)> {
        vec![("--padding", self.padding.is_some())]
    }

    pub fn read(&self, path: &Path) -> Result<Trial, Failure> {
        Ok(read_trial(path, &ReadOptions { rate_hz: self.rate })?)
    }
}

/// An option value through the core's `FromStr`, so that the shell and Python spell it alike.
pub fn parse<T: std::str::FromStr<Err = gaitcal::Error>>(s: &str) -> Result<T, String> {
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

/// Refuses the options given that do not apply to this input (exit 2), naming them all and
/// saying what applies instead.
pub fn refuse(flags: &[(&str, bool)], input: &str, instead: &str) -> Result<(), Failure> {
    let given: Vec<&str> = flags.iter().filter(|f| f.1).map(|f| f.0).collect();
    match given.as_slice() {
        [] => Ok(()),
        [one] => Err(Failure::Usage(format!(
            "{one} does not apply to {input}; {instead}"
        ))),
        many => Err(Failure::Usage(format!(
            "{} do not apply to {input}; {instead}",
            many.join(", ")
        ))),
    }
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

/// Every input of a command: its files, and the `--sensor` file and others (`--targets`) when
/// given, which no output may overwrite.
pub fn inputs<'a>(
    files: &[&'a Path],
    pipeline: &'a PipelineArgs,
    others: &[Option<&'a Path>],
) -> Vec<&'a Path> {
    files
        .iter()
        .copied()
        .chain(pipeline.sensor.as_deref())
        .chain(others.iter().flatten().copied())
        .collect()
}

/// Refuses an output path that is one of the inputs (gaitcal never overwrites its input) or
/// an existing special file, before any work.
pub fn check_output(output: &Path, inputs: &[&Path]) -> Result<(), Failure> {
    gaitcal::check_output_apart(output, inputs).map_err(|e| Failure::Usage(e.to_string()))
}

/// Writes an output file atomically.
pub fn write(path: &Path, contents: &str) -> Result<(), Failure> {
    let contents = crate::render(contents);
    Ok(gaitcal::write_atomic(path, contents.as_bytes())?)
}

/// Checks a `--plot` path before any work: not an input, and .svg or .png.
pub fn check_plot(path: &Path, inputs: &[&Path]) -> Result<(), Failure> {
    check_output(path, inputs)?;
    crate::plot::PlotFormat::of(path).map(|_| ())
}

/// Writes a figure, made as SVG, in the format its path names, atomically.
pub fn write_plot(path: &Path, svg: &str) -> Result<(), Failure> {
    let bytes = crate::plot::encode(svg, crate::plot::PlotFormat::of(path)?)?;
    Ok(gaitcal::write_atomic(path, &bytes)?)
}

/// Prints JSON to stdout.
pub fn print_json(json: &str) {
    println!("{json}");
}

/// `one` for a count of one, else `many`.
pub(crate) fn plural<'a>(n: usize, one: &'a str, many: &'a str) -> &'a str {
    if n == 1 { one } else { many }
}
