//! `gaitcal track`: one trial's sagittal trajectory at a given sensitivity.

use std::path::PathBuf;

use clap::Args;
use gaitcal::trial::track;

use crate::util::{
    PipelineArgs, check_output, check_plot, inputs, print_json, refuse, write, write_plot,
};
use crate::{Failure, plot};

/// Reconstruct one trial's foot trajectory in the sagittal plane (the paper's Fig. 3).
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal track fixtures/stepup/trial_01.csv --sensitivity 0.64 --sensor fixtures/stepup/sensor.json\n  \
    gaitcal track fixtures/stepup/trial_01.csv --sensitivity 0.64 --sensor fixtures/stepup/sensor.json \\\n      \
    --csv path.csv --plot path.svg --json")]
pub struct TrackArgs {
    /// Trial CSV file.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Gyroscope sensitivity, in the sensor's unit (mV/(deg/s) for gyro_mV; 1 = as recorded for gyro_dps).
    #[arg(long, value_name = "S")]
    sensitivity: f64,
    /// Process at this rate (Hz), by decimation.
    #[arg(long, value_name = "HZ")]
    decimate_to: Option<f64>,
    /// Write time_s,theta_deg,vx_mps,vz_mps,x_m,z_m over the motion window.
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
    /// Draw the path in the sagittal plane.
    #[arg(long, value_name = "OUT.svg|png")]
    plot: Option<PathBuf>,
    /// Print the displacement and the motion window as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

pub fn run(a: TrackArgs) -> Result<(), Failure> {
    if a.pipeline.recording_map()?.is_some() {
        return Err(Failure::Usage(
            "track reconstructs one of the paper's trials; a six-axis recording (--format, \
             --map) is reconstructed stride by stride by `gaitcal stairs FILE --format …` \
             (with --json for every stride)"
                .into(),
        ));
    }
    refuse(
        &a.pipeline.recording_flags(),
        "a trial",
        "they are for six-axis recordings (gaitcal stairs, gaitcal fit)",
    )?;
    if let Some(out) = &a.csv {
        check_output(out, &inputs(&[a.file.as_path()], &a.pipeline, &[]))?;
    }
    if let Some(p) = &a.plot {
        check_plot(p, &inputs(&[a.file.as_path()], &a.pipeline, &[]))?;
    }
    if let (Some(c), Some(p)) = (&a.csv, &a.plot)
        && c == p
    {
        return Err(Failure::Usage("--csv and --plot name the same file".into()));
    }
    if !(a.sensitivity.is_finite() && a.sensitivity > 0.0) {
        return Err(Failure::Usage(format!(
            "--sensitivity must be > 0, got {}",
            a.sensitivity
        )));
    }
    let sensor = a.pipeline.sensor_file()?;
    let trial = a.pipeline.read(&a.file)?;
    let t = track(
        &trial,
        &sensor,
        a.sensitivity,
        a.decimate_to,
        &a.pipeline.prepare_options(),
        a.pipeline.drift,
    )?;
    let report = &t.report;
    if let Some(out) = &a.csv {
        write(out, &t.to_csv())?;
    }
    if let Some(out) = &a.plot {
        let tr = &t.trajectory;
        write_plot(
            out,
            &plot::sagittal_path(&report.path, &tr.x_m, &tr.z_m, None),
        )?;
    }
    if a.json {
        print_json(&t.to_json());
    } else {
        println!(
            "{}: dx = {:.4} m, dz = {:.4} m at S = {} ({} Hz); motion {:.3}–{:.3} s; θ0 = {:.1}°, final pitch {:.1}°",
            report.path,
            report.displacement.dx_m,
            report.displacement.dz_m,
            report.sensitivity,
            report.rate_hz,
            report.motion.start_s,
            report.motion.end_s,
            report.theta0_deg,
            report.final_pitch_deg
        );
        for w in &report.warnings {
            println!("  warning: {w}");
        }
    }
    Ok(())
}
