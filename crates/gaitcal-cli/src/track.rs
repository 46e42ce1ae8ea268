//! `gaitcal track`: one trial's sagittal trajectory at a given sensitivity.

use std::path::PathBuf;

use clap::Args;
use gaitcal::prepare::PreparedTrial;
use serde::Serialize;

use crate::util::{PipelineArgs, check_output, print_json, write};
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
    #[arg(long, value_name = "OUT.svg")]
    plot: Option<PathBuf>,
    /// Print the displacement and the motion window as JSON.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

#[derive(Serialize)]
struct TrackReport {
    schema: &'static str,
    path: String,
    sensitivity: f64,
    rate_hz: f64,
    displacement: Displacement,
    motion: Window,
    theta0_deg: f64,
    final_pitch_deg: f64,
    warnings: Vec<String>,
}

#[derive(Serialize)]
struct Displacement {
    dx_m: f64,
    dz_m: f64,
}

#[derive(Serialize)]
struct Window {
    start_s: f64,
    end_s: f64,
}

pub fn run(a: TrackArgs) -> Result<(), Failure> {
    for out in a.csv.iter().chain(a.plot.iter()) {
        check_output(out, &[a.file.as_path()])?;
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
    let options = a.pipeline.prepare_options();
    let p = PreparedTrial::new(&trial, &sensor, a.decimate_to, &options)?;
    let sd = p.strapdown(a.pipeline.drift, a.pipeline.g0)?;
    let tr = sd.trajectory(a.sensitivity);
    let t0 = p.time_s(p.motion.window.start);
    let report = TrackReport {
        schema: "gaitcal.track.v1",
        path: p.name.clone(),
        sensitivity: a.sensitivity,
        rate_hz: p.rate_hz,
        displacement: Displacement {
            dx_m: tr.displacement.dx_m,
            dz_m: tr.displacement.dz_m,
        },
        motion: Window {
            start_s: t0,
            end_s: p.time_s(p.motion.window.end - 1),
        },
        theta0_deg: p.theta0_rad.to_degrees(),
        final_pitch_deg: sd.final_pitch_rad(a.sensitivity).to_degrees(),
        warnings: p.warnings.clone(),
    };
    if let Some(out) = &a.csv {
        let mut text = String::from("time_s,theta_deg,vx_mps,vz_mps,x_m,z_m\n");
        for i in 0..tr.time_s.len() {
            text += &format!(
                "{},{},{},{},{},{}\n",
                t0 + tr.time_s[i],
                tr.theta_rad[i].to_degrees(),
                tr.vx_mps[i],
                tr.vz_mps[i],
                tr.x_m[i],
                tr.z_m[i]
            );
        }
        write(out, &text)?;
    }
    if let Some(out) = &a.plot {
        write(
            out,
            &plot::sagittal_path(&report.path, &tr.x_m, &tr.z_m, None),
        )?;
    }
    if a.json {
        print_json(&serde_json::to_string_pretty(&report).unwrap_or_default());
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
