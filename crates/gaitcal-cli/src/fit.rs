//! `gaitcal fit`: the in-use calibration of a set of trials.

use std::path::PathBuf;

use clap::Args;
use std::io::IsTerminal;

use gaitcal::fit::{FitOptions, FitReport, Target, fit_with_progress};
use gaitcal::recording::ColumnMap;
use gaitcal::strides::{
    DEFAULT_RECORDING_BRACKET, Method, RecordingFit, RecordingFitOptions, RecordingRates,
    ScaledAxes, calibrate_recording, fit_at_rates, read_targets, stream_fit,
};
use gaitcal::trial::{CsvFiles, ReadOptions};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use crate::util::{
    PipelineArgs, Rates, check_plot, inputs, parse, parse_pair, parse_rates, plural, print_json,
    refuse, write_plot,
};
use crate::{Failure, plot};

/// Find the gyroscope sensitivity at which the reconstructed motion matches what is known.
///
/// Each trial (a CSV file: rest, one movement, rest) is filtered, decimated to each rate,
/// segmented and integrated; the sensitivity S is searched in a bracket (nominal ± 20 % by
/// default) so that the displacement matches the target. The table gives, per rate, the
/// paper's Table 2: the mean S ± SD, its 95 % CI, and the error at the mean S.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal fit --height 0.202 --sensor fixtures/stepup/sensor.json fixtures/stepup/*.csv\n  \
    gaitcal fit --height 0.202 --distance 0.30 --rates 1000,500,200,100 \\\n      \
    --sensor fixtures/stepup/sensor.json --plot fit.svg fixtures/stepup/*.csv\n  \
    gaitcal fit --zero-velocity --json --sensor fixtures/stepup/sensor.json fixtures/stepup/*.csv")]
pub struct FitArgs {
    /// Known vertical displacement of every trial (m): the step height.
    #[arg(long, value_name = "M")]
    height: Option<f64>,
    /// Known horizontal displacement of every trial (m).
    #[arg(long, value_name = "M")]
    distance: Option<f64>,
    /// No known displacement: require zero terminal velocity (confounded with accelerometer bias).
    #[arg(long)]
    zero_velocity: bool,
    /// Rates to fit at (Hz), each by decimation of the trials' own rate; on a recording, a
    /// decimation study (S, the targets' error and the time at each rate, the rates reached by
    /// a whole factor within 5 %).
    #[arg(long, value_name = "HZ,...", value_parser = parse_rates)]
    rates: Option<Rates>,
    /// `stairs` and `track` reconstruct at one rate by decimation; `fit` fits at each of
    /// --rates: taken only to say so, rather than clap's nearest flag.
    #[arg(long, value_name = "HZ", hide = true)]
    decimate_to: Option<f64>,
    /// Search bracket for S, in the sensor's unit (default: nominal ± tolerance).
    #[arg(long, value_name = "LO,HI", value_parser = parse_pair)]
    bracket: Option<(f64, f64)>,
    /// The paper's early stop: end the search once the mean |error| is below M (2 cm in the paper).
    #[arg(long, value_name = "M")]
    stop_at_error: Option<f64>,
    /// Print the gaitcal.fit.v1 JSON report instead of the table.
    #[arg(long)]
    json: bool,
    /// Draw displacement against S for every trial (first rate), with target and solution; for
    /// a recording, the RMS target error against S and every target's estimate against the
    /// known value. SVG, or PNG when the path ends in .png.
    #[arg(long, value_name = "OUT.svg|png")]
    plot: Option<PathBuf>,
    /// Worker threads (default: all cores). Trials are read as they are processed.
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Memory kept between the search and the errors at the mean S (MiB, default 32); trials
    /// beyond it are read again, so memory stays bounded however many files there are.
    #[arg(long, value_name = "MIB")]
    memory_mib: Option<usize>,
    /// The fewest trials that must converge at every rate (default: all); fewer exits 1.
    #[arg(long, value_name = "N")]
    min_converged: Option<usize>,
    /// Six-axis recording: the known total vertical displacement from its first stance to its
    /// last, through every stance between (a staircase's rise), in m; negative for a descent.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    total_height: Option<f64>,
    /// Six-axis recording: the known distance walked, in m: the strides' horizontal distances
    /// summed (a 20 m walkway walked there and back is 40 m).
    #[arg(long, value_name = "M")]
    total_distance: Option<f64>,
    /// Six-axis recording: a targets file (CSV: start_s, end_s, dx_m and/or dz_m per row, e.g.
    /// from motion capture); each row's strides are chained between the stances nearest its
    /// ends. dx_m is the straight-line horizontal distance between the window's ends.
    #[arg(long, value_name = "FILE")]
    targets: Option<PathBuf>,
    /// Six-axis recording: the stride reconstruction: 3d (the velocity error as a ramp and a
    /// step), ekf (a ZUPT-aided error-state Kalman smoother) or 2d (the paper's sagittal method).
    #[arg(long, value_name = "METHOD", value_parser = parse::<Method>)]
    method: Option<Method>,
    /// Six-axis recording: read it in chunks (any length, bounded memory; the same fit as read
    /// whole), keeping only the strides the --targets cover.
    #[arg(long)]
    stream: bool,
    /// With --stream: the samples read at a time.
    #[arg(long, value_name = "N", requires = "stream", default_value_t = gaitcal::strides::DEFAULT_CHUNK_SAMPLES)]
    chunk_samples: usize,
    /// A study of six-axis recordings (CSV: recording, and format, targets, total_distance_m,
    /// total_height_m, group as known; paths relative to the file): each recording fitted,
    /// then the mean S with its SD and interval, the S weighted by evidence, and the
    /// leave-one-recording-out and leave-a-group-out errors.
    #[arg(long, value_name = "FILE", conflicts_with = "files")]
    study: Option<PathBuf>,
    /// With --study: save the study's S with its interval, axes, rate and columns into this
    /// six-axis calibration file (gaitcal.imu6.v2, created or updated), for --sensor of
    /// stairs, strides and fit.
    #[arg(long, value_name = "FILE", requires = "study")]
    write_sensor: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
    /// Trial CSV files (or one six-axis recording, with --format or --map).
    #[arg(required_unless_present = "study", value_name = "FILES")]
    files: Vec<PathBuf>,
}

impl FitArgs {
    /// The options of the paper's trials alone, which a recording and a study refuse.
    fn trial_only_flags(&self) -> Vec<(&'static str, bool)> {
        let mut flags = self.pipeline.trial_flags();
        flags.extend([
            ("--height", self.height.is_some()),
            ("--distance", self.distance.is_some()),
            ("--zero-velocity", self.zero_velocity),
            ("--stop-at-error", self.stop_at_error.is_some()),
            ("--jobs", self.jobs.is_some()),
            ("--memory-mib", self.memory_mib.is_some()),
        ]);
        flags
    }
}

pub fn run(a: FitArgs) -> Result<(), Failure> {
    if let Some(hz) = a.decimate_to {
        return Err(Failure::Usage(format!(
            "fit decimates with --rates: --rates {hz} fits at {hz} Hz (--rates HZ,HZ,... at \
             several); --decimate-to is stairs' and track's"
        )));
    }
    if let Some(study) = &a.study {
        let mut flags = a.trial_only_flags();
        flags.extend([
            ("--total-height", a.total_height.is_some()),
            ("--total-distance", a.total_distance.is_some()),
            ("--targets", a.targets.is_some()),
            ("--stream", a.stream),
            ("--plot", a.plot.is_some()),
        ]);
        refuse(
            &flags,
            "a study",
            "each row gives its recording's targets, total_distance_m or total_height_m; the \
             study takes the stride options, --rates, --min-converged and --write-sensor",
        )?;
        return crate::study::run(crate::study::StudyArgs {
            study,
            pipeline: &a.pipeline,
            method: a.method,
            bracket: a.bracket,
            rates: a.rates.clone().map(|r| r.0).unwrap_or_default(),
            min_converged: a.min_converged,
            write_sensor: a.write_sensor.as_deref(),
            json: a.json,
        });
    }
    if let Some(map) = a.pipeline.recording_map()? {
        let mut flags = a.trial_only_flags();
        flags.push(("--min-converged", a.min_converged.is_some()));
        refuse(
            &flags,
            "a six-axis recording",
            "its fit takes --targets FILE, --total-height M or --total-distance M, the stride \
             options (--method, --axes, --detector, --stance-dps, --bracket) and --rates",
        )?;
        return recording(&a, &map);
    }
    let mut flags = a.pipeline.recording_flags();
    flags.extend([
        ("--total-height", a.total_height.is_some()),
        ("--total-distance", a.total_distance.is_some()),
        ("--targets", a.targets.is_some()),
        ("--method", a.method.is_some()),
        ("--stream", a.stream),
    ]);
    refuse(
        &flags,
        "the paper's trials",
        "they are fitted with --height, --distance or --zero-velocity (for a six-axis \
         recording give its --format or --map)",
    )?;
    if a.height.is_none() && a.distance.is_none() && !a.zero_velocity {
        return Err(Failure::Usage(
            "give at least one objective: --height M, --distance M or --zero-velocity".into(),
        ));
    }
    let files: Vec<&std::path::Path> = a.files.iter().map(PathBuf::as_path).collect();
    if let Some(p) = &a.plot {
        check_plot(p, &inputs(&files, &a.pipeline, &[]))?;
    }
    let sensor = a.pipeline.sensor_file()?;
    let source = CsvFiles {
        paths: a.files.clone(),
        options: ReadOptions {
            rate_hz: a.pipeline.rate,
        },
    };
    let defaults = FitOptions::default();
    let options = FitOptions {
        target: Some(Target::new(a.height, a.distance, a.zero_velocity)?),
        rates_hz: a.rates.clone().map(|r| r.0).unwrap_or_default(),
        bracket: a.bracket,
        stop_at_error_m: a.stop_at_error,
        min_converged: a.min_converged,
        drift: a.pipeline.drift,
        prepare: a.pipeline.prepare_options(),
        curve_points: if a.plot.is_some() { 41 } else { 0 },
        jobs: a.jobs,
        memory_budget_bytes: a.memory_mib.map_or(defaults.memory_budget_bytes, |mib| {
            mib.saturating_mul(1 << 20)
        }),
        ..defaults
    };
    // A progress bar for long batches, on stderr, only when it is a terminal, never with --json.
    let bar = (!a.json && a.files.len() >= 50 && std::io::stderr().is_terminal()).then(|| {
        let bar = ProgressBar::with_draw_target(
            Some(2 * a.files.len() as u64),
            ProgressDrawTarget::stderr(),
        );
        if let Ok(style) =
            ProgressStyle::with_template("{bar:40} {pos}/{len} trial passes ({eta} left)")
        {
            bar.set_style(style);
        }
        bar
    });
    let report = fit_with_progress(&source, &sensor, &options, &|done, _| {
        if let Some(b) = &bar {
            b.set_position(done as u64);
        }
    });
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let report = report?;
    if a.json {
        print_json(&report.to_json());
    } else {
        print!("{}", table(&report));
    }
    if let Some(p) = &a.plot {
        write_plot(p, &plot::fit_curves(&report))?;
    }
    report.ensure_converged()?;
    Ok(())
}

fn opt(v: Option<f64>, scale: f64, digits: usize) -> String {
    v.map_or("–".into(), |v| format!("{:.*}", digits, v * scale))
}

/// The readable report: Table 2 per rate, then per-trial rows, then warnings.
pub fn table(r: &FitReport) -> String {
    let mut out = String::new();
    let unit = r.sensitivity_unit;
    let target = [
        r.target.height_m().map(|h| format!("height {h} m")),
        r.target.distance_m().map(|d| format!("distance {d} m")),
        r.target
            .zero_velocity()
            .then(|| "zero terminal velocity".to_string()),
    ]
    .into_iter()
    .flatten()
    .collect::<Vec<_>>()
    .join(" + ");
    let n = r.rates.first().map_or(0, |x| x.n_trials);
    out += &format!(
        "gaitcal fit: {n} {}, target {target}, bracket [{:.4}, {:.4}] {unit}\n\n",
        plural(n, "trial", "trials"),
        r.bracket[0],
        r.bracket[1]
    );
    out += &format!(
        "{:>8}  {:>20}  {:>19}  {:>16}  {:>9}\n",
        "fs (Hz)",
        format!("S ({unit})"),
        "CI95",
        "error (cm)",
        "converged"
    );
    for rate in &r.rates {
        let s = match (rate.sensitivity, rate.sensitivity_sd) {
            (Some(m), Some(sd)) => format!("{m:.4} ± {sd:.4}"),
            (Some(m), None) => format!("{m:.4}"),
            _ => "–".into(),
        };
        let ci = rate
            .sensitivity_ci95
            .map_or("–".into(), |c| format!("[{:.4}, {:.4}]", c[0], c[1]));
        let err = match (rate.error_mean_m, rate.error_sd_m) {
            (Some(m), Some(sd)) => format!("{:.2} ± {:.2}", m * 100.0, sd * 100.0),
            (Some(m), None) => format!("{:.2}", m * 100.0),
            _ => "–".into(),
        };
        out += &format!(
            "{:>8}  {s:>20}  {ci:>19}  {err:>16}  {:>9}\n",
            rate.rate_hz,
            format!("{}/{}", rate.n_converged, rate.n_trials)
        );
    }
    for rate in &r.rates {
        out += &format!("\nTrials at {} Hz:\n", rate.rate_hz);
        out += &format!(
            "  {:<40} {:>9} {:>14} {:>11} {:>13} {:>10}\n",
            "trial", "S", "status", "error (cm)", "slope (m/u)", "ΔS per cm"
        );
        for t in &rate.trials {
            let slope = t.slope_m_per_unit.or(t.slope_mps_per_unit);
            out += &format!(
                "  {:<40} {:>9.4} {:>14} {:>11} {:>13} {:>10}\n",
                t.path,
                t.sensitivity,
                t.status,
                opt(t.error_m, 100.0, 2),
                opt(slope, 1.0, 4),
                opt(t.sensitivity_per_cm, 1.0, 4)
            );
        }
    }
    let warnings = r.warning_lines();
    if !warnings.is_empty() {
        out += "\nWarnings:\n";
        for w in warnings {
            out += &format!("  - {w}\n");
        }
    }
    out
}

/// The in-use fit of one six-axis recording over its targets.
fn recording(a: &FitArgs, map: &ColumnMap) -> Result<(), Failure> {
    let [file] = a.files.as_slice() else {
        return Err(Failure::Usage("give one six-axis recording to fit".into()));
    };
    if a.targets.is_none() && a.total_height.is_none() && a.total_distance.is_none() {
        return Err(Failure::Usage(
            "a six-axis recording needs --targets FILE, --total-height M or --total-distance M"
                .into(),
        ));
    }
    if let Some(p) = &a.plot {
        check_plot(
            p,
            &inputs(&[file.as_path()], &a.pipeline, &[a.targets.as_deref()]),
        )?;
    }
    if a.stream {
        refuse(
            &[
                ("--rates", a.rates.is_some()),
                ("--sensor", a.pipeline.sensor.is_some()),
                ("--total-height", a.total_height.is_some()),
                ("--total-distance", a.total_distance.is_some()),
            ],
            "a recording read in chunks (--stream)",
            "it is fitted over --targets at its own rate, as recorded",
        )?;
    }
    let targets = match &a.targets {
        Some(p) => read_targets(p)?,
        None => Vec::new(),
    };
    let setup = a.pipeline.six_axis(None)?;
    let options = RecordingFitOptions {
        gait: setup.gait,
        method: a.method.unwrap_or_default(),
        bracket: a.bracket.unwrap_or(DEFAULT_RECORDING_BRACKET),
        total_height_m: a.total_height,
        total_distance_m: a.total_distance,
        in_use_sensitivity: setup.in_use,
    };
    if a.stream {
        let r = stream_fit(
            file,
            map,
            a.pipeline.rate,
            &targets,
            &options,
            a.chunk_samples,
        )?;
        return report_recording_fit(a, &r);
    }
    let rec = a.pipeline.read_recording(file, map, &setup)?;
    if let Some(rates) = &a.rates {
        let r = fit_at_rates(&rec, &targets, &options, &rates.0)?;
        if a.json {
            print_json(&serde_json::to_string_pretty(&r).unwrap_or_default());
        } else {
            print!("{}", rates_table(&r));
        }
        if let Some(p) = &a.plot {
            write_plot(p, &plot::recording_rates(&r))?;
        }
        return Ok(r.ensure_converged()?);
    }
    let mut r = calibrate_recording(&rec, &targets, &options)?;
    if let Some(c) = &mut r.in_use {
        c.source = setup.source;
    }
    report_recording_fit(a, &r)
}

/// Prints a recording's fit (table or JSON) and draws it; exit 1 unless it converged.
fn report_recording_fit(a: &FitArgs, r: &RecordingFit) -> Result<(), Failure> {
    if a.json {
        print_json(&serde_json::to_string_pretty(r).unwrap_or_default());
    } else {
        print!("{}", recording_table(r));
    }
    if let Some(p) = &a.plot {
        write_plot(p, &plot::recording_fit(r))?;
    }
    Ok(r.ensure_converged()?)
}

/// The readable report of a decimation study.
fn rates_table(r: &RecordingRates) -> String {
    let mut out = format!(
        "gaitcal fit: {} at {} {} ({}; lower rates: {})\n",
        r.path,
        r.rates.len(),
        plural(r.rates.len(), "rate", "rates"),
        match r.method {
            Method::Spatial => "3-D strapdown",
            Method::Sagittal => "2-D sagittal strapdown",
            Method::Smoothed => "3-D, ZUPT-aided Kalman smoother",
        },
        r.decimation
    );
    out += &format!(
        "  {:>9} {:>3} {:>8} {:>17} {:>12} {:>9} {:>12} {:>9}\n",
        "rate (Hz)", "q", "S", "95 % CI", "status", "RMS (cm)", "dx MAE (cm)", "time (ms)"
    );
    for x in &r.rates {
        out += &format!(
            "  {:>9.1} {:>3} {:>8.4} {:>17} {:>12} {:>9.2} {:>12} {:>9.0}\n",
            x.rate_hz,
            x.decimation,
            x.sensitivity,
            x.sensitivity_ci95
                .map_or("–".into(), |[lo, hi]| format!("{lo:.4}–{hi:.4}")),
            x.status.to_string(),
            x.rms_error_m * 100.0,
            x.error_dx_mae_m
                .map_or("–".into(), |v| format!("{:.2}", v * 100.0)),
            x.time_ms
        );
    }
    for x in &r.rates {
        for w in &x.warnings {
            out += &format!("  warning at {:.1} Hz: {w}\n", x.rate_hz);
        }
    }
    out
}

/// The readable report of a recording fit.
fn recording_table(r: &RecordingFit) -> String {
    let mut out = String::new();
    let method = match r.method {
        Method::Spatial => format!("3-D strapdown, velocity error {}", r.velocity_error),
        Method::Sagittal => "2-D sagittal strapdown".to_string(),
        Method::Smoothed => "3-D strapdown, ZUPT-aided Kalman smoother".to_string(),
    };
    let axes = match r.method {
        Method::Sagittal => ScaledAxes::Pitch.describe(),
        _ => r.scaled_axes.describe(),
    };
    let count = |n: usize, one: &str| format!("{n} {one}{}", plural(n, "", "s"));
    out += &format!(
        "gaitcal fit: {} ({method}, S on {axes}), {}, bracket [{}, {}]\n",
        r.path,
        count(r.targets.len(), "target"),
        r.bracket[0],
        r.bracket[1]
    );
    let known = r
        .targets
        .iter()
        .map(|t| usize::from(t.target.dx_m.is_some()) + usize::from(t.target.dz_m.is_some()))
        .sum::<usize>();
    let basis = if r.independent_components < known {
        format!(
            ", from {} independent of {known} known components: the windows overlap",
            r.independent_components
        )
    } else {
        String::new()
    };
    let ci = r
        .sensitivity_ci95
        .map(|[lo, hi]| format!(" (95 % CI {lo:.4}–{hi:.4}{basis})"))
        .unwrap_or_default();
    out += &format!(
        "  S = {:.4}{ci} (recorded/true rate), {}; slope {:.4} m per unit; RMS error {:.2} cm\n",
        r.sensitivity,
        r.status,
        r.slope_m_per_unit,
        r.rms_error_m * 100.0
    );
    if let (Some(m), Some(sd), Some(mae)) = (r.error_dx_mean_m, r.error_dx_sd_m, r.error_dx_mae_m) {
        out += &format!(
            "  horizontal error {:+.2} ± {:.2} cm, mean absolute {:.2} cm\n",
            m * 100.0,
            sd * 100.0,
            mae * 100.0
        );
    }
    for t in &r.targets {
        let known = [
            t.target.dx_m.map(|v| format!("dx {v:.3}")),
            t.target.dz_m.map(|v| format!("dz {v:.3}")),
        ]
        .into_iter()
        .flatten()
        .collect::<Vec<_>>()
        .join(", ");
        out += &format!(
            "  {:>8.3}–{:<8.3} s  {:<10}  known {known}  estimated dx {:.3}, dz {:.3} m\n",
            t.window_s[0],
            t.window_s[1],
            count(t.strides, "stride"),
            t.dx_m,
            t.dz_m
        );
    }
    if let Some(c) = &r.in_use {
        out += &format!(
            "  in-use S = {:.4}: RMS error {:.2} cm there, {:.2} cm at S = 1; this recording's S \
             is {:+.2} % from it\n",
            c.sensitivity,
            c.rms_error_m * 100.0,
            c.rms_error_at_one_m * 100.0,
            c.drift * 100.0
        );
        if let Some(source) = &c.source {
            out += &format!("    {source}\n");
        }
    }
    for w in &r.warnings {
        out += &format!("  warning: {w}\n");
    }
    out
}
