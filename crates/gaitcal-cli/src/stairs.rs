//! `gaitcal stairs`: a stair climb, stride by stride.

use std::path::PathBuf;

use clap::Args;
use gaitcal::prepare::PreparedTrial;
use gaitcal::stairs::{StairGeometry, reconstruct_stairs};

use crate::util::{PipelineArgs, check_output, print_json, write};
use crate::{Failure, plot};

/// Reconstruct a stair climb stride by stride (the paper's Fig. 4): the total rise and run,
/// the inclination and, with the stair's geometry, the error against it.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal stairs fixtures/stairs/stairs.csv --sensitivity 0.68 --sensor fixtures/stairs/sensor.json \\\n      \
    --steps 5 --rise 0.16 --run 0.30 --plot stairs.svg\n  \
    gaitcal stairs climb.csv --sensitivity 1.0 --rise 0.145 --risers 29 --json")]
pub struct StairsArgs {
    /// Trial CSV file.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Gyroscope sensitivity, in the sensor's unit.
    #[arg(long, value_name = "S")]
    sensitivity: f64,
    /// Rise of one step or riser (m).
    #[arg(long, value_name = "M")]
    rise: Option<f64>,
    /// Number of risers climbed (with --rise): the total rise is known.
    #[arg(long, value_name = "N", conflicts_with_all = ["steps", "run"])]
    risers: Option<usize>,
    /// Number of steps climbed (with --rise and --run): rise, run and inclination are known.
    #[arg(long, value_name = "N", requires_all = ["rise", "run"])]
    steps: Option<usize>,
    /// Run (tread depth) of one step (m), with --steps.
    #[arg(long, value_name = "M", requires = "steps")]
    run: Option<f64>,
    /// Process at this rate (Hz), by decimation.
    #[arg(long, value_name = "HZ")]
    decimate_to: Option<f64>,
    /// Print the gaitcal.stairs.v1 JSON report.
    #[arg(long)]
    json: bool,
    /// Draw the climb in the sagittal plane, with the real steps.
    #[arg(long, value_name = "OUT.svg")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

pub fn run(a: StairsArgs) -> Result<(), Failure> {
    if let Some(p) = &a.plot {
        check_output(p, &[a.file.as_path()])?;
    }
    let geometry = match (a.rise, a.risers, a.steps, a.run) {
        (Some(rise_m), Some(risers), None, None) => Some(StairGeometry::Risers { rise_m, risers }),
        (Some(rise_m), None, Some(steps), Some(run_m)) => Some(StairGeometry::Steps {
            steps,
            rise_m,
            run_m,
        }),
        (None, None, None, None) => None,
        _ => {
            return Err(Failure::Usage(
                "give the stair as --rise M --risers N, or --steps N --rise M --run M".into(),
            ));
        }
    };
    let sensor = a.pipeline.sensor_file()?;
    let trial = a.pipeline.read(&a.file)?;
    let p = PreparedTrial::new(
        &trial,
        &sensor,
        a.decimate_to,
        &a.pipeline.prepare_options(),
    )?;
    let r = reconstruct_stairs(
        &p,
        a.sensitivity,
        a.pipeline.drift,
        a.pipeline.g0,
        geometry.as_ref(),
    )?;
    if a.json {
        print_json(&r.to_json());
    } else {
        println!(
            "{}: {} strides at S = {} ({} Hz)",
            r.path,
            r.strides.len(),
            r.sensitivity,
            r.rate_hz
        );
        println!(
            "  {:>6} {:>9} {:>9} {:>9} {:>9}",
            "stride", "start (s)", "end (s)", "dx (m)", "dz (m)"
        );
        for (i, s) in r.strides.iter().enumerate() {
            println!(
                "  {:>6} {:>9.3} {:>9.3} {:>9.3} {:>9.3}",
                i + 1,
                s.start_s,
                s.end_s,
                s.dx_m,
                s.dz_m
            );
        }
        println!(
            "  total: vertical {:.3} m, horizontal {:.3} m, inclination {:.2}°",
            r.vertical_m, r.horizontal_m, r.inclination_deg
        );
        if let (Some(reference), Some(e)) = (&r.reference, &r.error) {
            let mut line = format!(
                "  reference: vertical {:.3} m ({:+.1} %)",
                reference.vertical_m, e.vertical_pct
            );
            if let (Some(h), Some(hp)) = (reference.horizontal_m, e.horizontal_pct) {
                line += &format!(", horizontal {h:.3} m ({hp:+.1} %)");
            }
            if let (Some(i), Some(ip)) = (reference.inclination_deg, e.inclination_pct) {
                line += &format!(", inclination {i:.2}° ({ip:+.1} %)");
            }
            println!("{line}");
        }
        for w in &r.warnings {
            println!("  warning: {w}");
        }
    }
    if let Some(out) = &a.plot {
        let x: Vec<f64> = r.path_xz.iter().map(|p| p[1]).collect();
        let z: Vec<f64> = r.path_xz.iter().map(|p| p[2]).collect();
        write(
            out,
            &plot::sagittal_path(&r.path, &x, &z, geometry.as_ref()),
        )?;
    }
    Ok(())
}
