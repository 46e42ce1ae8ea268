//! `gaitcal strides`: the strides of a long six-axis recording, read in chunks.

use std::path::PathBuf;

use clap::Args;
use gaitcal::strides::{DEFAULT_CHUNK_SAMPLES, stream_strides_at};

use crate::Failure;
use crate::util::{PipelineArgs, check_output, print_json, refuse};

/// Reconstruct every stride of a six-axis recording of any length (a walk, or a day or a week
/// of a foot IMU), in memory bounded by a chunk: the same stances, gyroscope offset and strides
/// as the in-memory path (3-D by --method 3d or ekf, and in the sagittal plane), with the file
/// read twice.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal strides fixtures/real/pyshoe/2017-11-22-11-22-03.csv --format pyshoe\n  \
    gaitcal strides week.csv --format six-axis --rate 200 --csv strides.csv")]
pub struct StridesArgs {
    /// Six-axis recording (CSV, any length).
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Samples read at a time (bounds the memory: about 400 bytes a sample).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_CHUNK_SAMPLES)]
    chunk_samples: usize,
    /// The 3-D strides' reconstruction: 3d (the strapdown, default) or ekf (the ZUPT-aided
    /// smoother), as stairs gives them; the sagittal strides are beside them in every row.
    #[arg(long, value_name = "METHOD", value_parser = crate::util::parse::<gaitcal::strides::Method>)]
    method: Option<gaitcal::strides::Method>,
    /// Write one row a stride (times, sagittal and 3-D displacements) to this CSV file.
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
    /// Print the gaitcal.streamed-strides.v2 JSON report (every stride) instead of the summary.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

pub fn run(a: StridesArgs) -> Result<(), Failure> {
    let map = a.pipeline.six_axis_map("strides", "")?;
    let mut flags = a.pipeline.trial_flags();
    flags.extend([
        ("--cutoff", a.pipeline.cutoff.is_some()),
        ("--axes", a.pipeline.axes.is_some()),
        ("--allow-missed-stances", a.pipeline.allow_missed_stances),
    ]);
    refuse(
        &flags,
        "gaitcal strides",
        "a recording read in chunks is taken as recorded (no zero-phase low-pass over the \
         whole file), at the recorded sensitivity or at the in-use one of a --sensor file",
    )?;
    let setup = a.pipeline.six_axis(None)?;
    if setup.file.as_ref().is_some_and(|f| f.ferraris.is_some()) {
        return Err(Failure::Usage(
            "--sensor holds a Ferraris calibration, which gaitcal strides does not apply to a \
             recording read in chunks; give a sensor file with the in-use sensitivity only, or \
             use gaitcal stairs"
                .into(),
        ));
    }
    if let Some(out) = &a.csv {
        let mut inputs = vec![a.file.as_path()];
        inputs.extend(a.pipeline.sensor.as_deref());
        check_output(out, &inputs)?;
    }
    let mut r = stream_strides_at(
        &a.file,
        &map,
        a.pipeline.rate,
        &setup.gait,
        a.chunk_samples,
        setup.sensitivity,
        a.method.unwrap_or_default(),
    )?;
    if let Some(f) = &setup.file {
        f.check_recording(&r.path, Some(&map.describe()), r.rate_hz)?;
    }
    r.sensitivity_source = setup.source.clone();
    if let Some(out) = &a.csv {
        gaitcal::write_atomic_with(out, |w| r.write_csv(w))?;
    }
    if a.json {
        print_json(&r.to_json());
        return Ok(());
    }
    let total =
        |f: &dyn Fn(&gaitcal::strides::StrideRow) -> f64| r.strides.iter().map(f).sum::<f64>();
    println!(
        "gaitcal strides: {} ({} samples at {:.4} Hz, read in {} chunks of {}), {} stances, {} strides",
        r.path,
        r.samples,
        r.rate_hz,
        r.chunks,
        a.chunk_samples,
        r.stances,
        r.strides.len()
    );
    if let Some(source) = &r.sensitivity_source {
        println!(
            "  in-use S = {:.4} {source}, on {}",
            r.sensitivity,
            setup.gait.scaled_axes.describe()
        );
    }
    println!("  {}", r.gait);
    let o = r.gyro_offset_radps.map(f64::to_degrees);
    println!(
        "  gyroscope offset [{:.3}, {:.3}, {:.3}] deg/s; accelerometer at rest {:.3} m/s² \
         ({:+.1} % from g)",
        o[0], o[1], o[2], r.gravity.median_mps2, r.gravity.error_pct
    );
    let by = match r.method {
        gaitcal::strides::Method::Smoothed => " (ekf)",
        _ => "",
    };
    println!(
        "  3-D{by}: path {:.2} m, height change {:+.3} m; sagittal: forward {:.2} m, up {:+.3} m",
        total(&|s| s.spatial.horizontal_m),
        total(&|s| s.spatial.dz_m),
        total(&|s| s.sagittal.dx_m),
        total(&|s| s.sagittal.dz_m)
    );
    for w in &r.warnings {
        println!("  warning: {w}");
    }
    if let Some(out) = &a.csv {
        println!("  strides written to {}", out.display());
    }
    Ok(())
}
