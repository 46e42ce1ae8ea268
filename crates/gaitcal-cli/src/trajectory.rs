//! `gaitcal trajectory`: a recording's path in plan and side view, sample by sample, and its
//! agreement with a reference path.

use std::path::PathBuf;

use clap::Args;
use gaitcal::compare::{FootfallColumns, read_footfalls};
use gaitcal::strides::Method;
use gaitcal::trajectory::{Trajectory3d, recording_trajectory};

use crate::Failure;
use crate::util::{
    PipelineArgs, check_output, check_plot, inputs, print_json, refuse, write, write_plot,
};

/// The foot's path over a six-axis recording: every stride's path (3-D, sample by sample)
/// chained across the stances by its heading, so that the strides lie in plan view as the
/// foot walked them. With --reference, the path is aligned to a reference path (motion
/// capture: a time and x, y per sample) by a rigid 2-D motion, mirrored or not, and the RMS and
/// final-position errors are reported.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal trajectory fixtures/real/pyshoe/2017-11-22-11-22-03.csv --format pyshoe --method ekf\n  \
    gaitcal trajectory fixtures/real/pyshoe/2017-11-22-11-22-03.csv --format pyshoe \\\n      \
    --reference fixtures/real/pyshoe/2017-11-22-11-22-03.csv \\\n      \
    --reference-map x=vicon_x_m --reference-map y=vicon_y_m --plot path.svg")]
pub struct TrajectoryArgs {
    /// Six-axis recording.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// The strides' 3-D reconstruction: 3d (the strapdown, default) or ekf (the ZUPT-aided
    /// smoother).
    #[arg(long, value_name = "METHOD", value_parser = crate::util::parse::<Method>)]
    method: Option<Method>,
    /// Gyroscope sensitivity (recorded/true rate; default 1, or the in-use S of a --sensor
    /// file).
    #[arg(long, value_name = "S")]
    sensitivity: Option<f64>,
    /// A reference path: a CSV with a time (timestamp_s, in the recording's clock) and a
    /// position (x_m, y_m) per row; the recording's own file when it carries one.
    #[arg(long, value_name = "PATH.csv")]
    reference: Option<PathBuf>,
    /// A reference column by another name, QUANTITY=COLUMN (time, x or y), repeated.
    #[arg(long = "reference-map", value_name = "SPEC", requires = "reference")]
    reference_maps: Vec<String>,
    /// Write one row a sample (time_s, x_m, y_m, z_m, heading_deg) to this CSV file.
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
    /// Print the gaitcal.trajectory.v1 JSON report (every sample) instead of the summary.
    #[arg(long)]
    json: bool,
    /// Draw the path in plan view (with the aligned reference) and in side view.
    #[arg(long, value_name = "OUT.svg|png")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

pub fn run(a: TrajectoryArgs) -> Result<(), Failure> {
    let map = a.pipeline.six_axis_map(
        "trajectory",
        " (a trial's sagittal path is gaitcal track's)",
    )?;
    let mut flags = a.pipeline.trial_flags();
    flags.push(("--allow-missed-stances", a.pipeline.allow_missed_stances));
    refuse(
        &flags,
        "gaitcal trajectory",
        "a six-axis recording is read in the units its --format or --map gives, and the \
         trajectory fits nothing",
    )?;
    let method = a.method.unwrap_or_default();
    if method == Method::Sagittal {
        return Err(Failure::Usage(
            "--method 2d has no heading, which a path in plan view needs: give 3d or ekf".into(),
        ));
    }
    let reference_file = a.reference.as_deref();
    let all_inputs = inputs(&[a.file.as_path()], &a.pipeline, &[reference_file]);
    if let Some(out) = &a.csv {
        check_output(out, &all_inputs)?;
    }
    if let Some(p) = &a.plot {
        check_plot(p, &all_inputs)?;
    }
    let reference = match reference_file {
        Some(p) => Some(read_footfalls(
            p,
            &FootfallColumns::with_maps(&a.reference_maps)?,
        )?),
        None => None,
    };
    let setup = a.pipeline.six_axis(a.sensitivity)?;
    let rec = a.pipeline.read_recording(&a.file, &map, &setup)?;
    let t = recording_trajectory(
        &rec,
        &setup.gait,
        setup.sensitivity,
        method,
        reference.as_deref(),
    )?;
    if let Some(out) = &a.csv {
        write(out, &t.csv())?;
    }
    if let Some(p) = &a.plot {
        write_plot(p, &crate::plot::plan_and_side(&t, reference.as_deref()))?;
    }
    if a.json {
        print_json(&serde_json::to_string(&t).unwrap_or_default());
    } else {
        summary(&t);
    }
    Ok(())
}

fn summary(t: &Trajectory3d) {
    println!(
        "gaitcal trajectory: {} ({}) at S = {}: {} strides over {:.2} s",
        t.path,
        t.method,
        t.sensitivity,
        t.strides,
        t.time_s
            .last()
            .zip(t.time_s.first())
            .map_or(0.0, |(b, a)| b - a)
    );
    let [x, y, z] = t.final_m;
    println!(
        "  final position ({x:.3}, {y:.3}, {z:.3}) m; horizontal path {:.2} m; heading turned {:.0}°",
        t.horizontal_path_m,
        t.heading_deg.last().copied().unwrap_or(0.0)
            - t.heading_deg.first().copied().unwrap_or(0.0)
    );
    if let Some(r) = &t.reference {
        println!(
            "  against the reference ({} samples, path {:.2} m{}): RMS {:.2} cm, final {:.2} cm, \
             max {:.2} cm after a rigid 2-D alignment",
            r.samples,
            r.reference_path_m,
            if r.mirrored { ", mirrored" } else { "" },
            r.rms_m * 100.0,
            r.final_m * 100.0,
            r.max_m * 100.0
        );
    }
    for w in &t.warnings {
        println!("  warning: {w}");
    }
}
