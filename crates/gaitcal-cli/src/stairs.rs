//! `gaitcal stairs`: a stair climb, stride by stride.

use std::path::PathBuf;

use clap::Args;
use gaitcal::recording::ColumnMap;
use gaitcal::stairs::{
    Direction, StairGeometry, climb_at_rates, climb_recording, reconstruct_stairs,
};
use gaitcal::strides::Method;
use gaitcal::trial::PreparedTrial;

use crate::util::{
    PipelineArgs, Rates, check_plot, inputs, parse_rates, print_json, refuse, write_plot,
};
use crate::{Failure, plot};

/// Reconstruct a stair climb stride by stride (the paper's Fig. 4): the total rise and run,
/// the inclination and, with the stair's geometry, the error against it.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal stairs fixtures/stairs/stairs.csv --sensitivity 0.68 --sensor fixtures/stairs/sensor.json \\\n      \
    --steps 5 --rise 0.16 --run 0.30 --plot stairs.svg\n  \
    gaitcal stairs fixtures/real/gaitmap/stair_up_instep.csv --format gaitmap-left --rise 0.145 --risers 29")]
pub struct StairsArgs {
    /// A sagittal trial (CSV), or a six-axis recording with --format or --map.
    #[arg(value_name = "FILE")]
    file: PathBuf,
    /// Gyroscope sensitivity, in the sensor's unit (six-axis recordings: recorded/true rate,
    /// default 1, or the in-use S of a --sensor file from `fit --study --write-sensor`).
    #[arg(long, value_name = "S")]
    sensitivity: Option<f64>,
    /// Six-axis: apply the in-use accelerometer correction (|f| = g in every stance).
    #[arg(long)]
    correct_accel: bool,
    /// Six-axis: the 3-D strides' reconstruction, 3d (the velocity error as a ramp and a step)
    /// or ekf (the ZUPT-aided error-state Kalman smoother); the sagittal strides are beside
    /// them in every report.
    #[arg(long, value_name = "METHOD", value_parser = crate::util::parse::<Method>)]
    method: Option<Method>,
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
    /// Process at this rate (Hz), by decimation (a recording: after a zero-phase low-pass at
    /// 0.4 × that rate, as an IMU at that rate would have recorded it).
    #[arg(long, value_name = "HZ")]
    decimate_to: Option<f64>,
    /// Six-axis: the climb at each of these rates (Hz), as --decimate-to makes them, with the
    /// time per rate: what a lower rate costs.
    #[arg(long, value_name = "HZ,...", value_parser = parse_rates, conflicts_with = "decimate_to")]
    rates: Option<Rates>,
    /// Print the gaitcal.stairs.v1 JSON report.
    #[arg(long)]
    json: bool,
    /// Draw the climb in the sagittal plane, with the real steps.
    #[arg(long, value_name = "OUT.svg|png")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

pub fn run(a: StairsArgs) -> Result<(), Failure> {
    if let Some(p) = &a.plot {
        check_plot(p, &inputs(&[a.file.as_path()], &a.pipeline, &[]))?;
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
    if let Some(map) = a.pipeline.recording_map()? {
        refuse(
            &a.pipeline.trial_flags(),
            "a six-axis recording",
            "it is read in the units its --format or --map gives, and not low-passed unless \
             --cutoff",
        )?;
        return recording(&a, &map, geometry.as_ref());
    }
    let mut flags = a.pipeline.recording_flags();
    flags.push(("--correct-accel", a.correct_accel));
    flags.push(("--method", a.method.is_some()));
    flags.push(("--rates", a.rates.is_some()));
    refuse(
        &flags,
        "a trial",
        "they are for six-axis recordings, given with --format or --map",
    )?;
    // Read first: a six-axis file given without --format gets the format to give.
    let trial = a.pipeline.read(&a.file)?;
    let sensitivity = a
        .sensitivity
        .ok_or_else(|| Failure::Usage("--sensitivity S is required for a trial".into()))?;
    let sensor = a.pipeline.sensor_file()?;
    let p = PreparedTrial::new(
        &trial,
        &sensor,
        a.decimate_to,
        &a.pipeline.prepare_options(),
    )?;
    let r = reconstruct_stairs(
        &p,
        sensitivity,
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
        write_plot(
            out,
            &plot::sagittal_path(&r.path, &x, &z, geometry.as_ref()),
        )?;
    }
    Ok(())
}

/// A six-axis recording: stride by stride in 3-D and in the sagittal plane.
fn recording(
    a: &StairsArgs,
    map: &ColumnMap,
    geometry: Option<&StairGeometry>,
) -> Result<(), Failure> {
    let setup = a.pipeline.six_axis(a.sensitivity)?;
    let sensitivity = setup.sensitivity;
    let mut rec = a.pipeline.read_recording(&a.file, map, &setup)?;
    if let Some(rates) = &a.rates {
        if a.plot.is_some() {
            return Err(Failure::Usage(
                "--plot draws one climb; with --rates give --decimate-to HZ for the rate to draw"
                    .into(),
            ));
        }
        let all = climb_at_rates(
            &rec,
            &setup.gait,
            sensitivity,
            geometry,
            a.correct_accel,
            a.method.unwrap_or_default(),
            &rates.0,
        )?;
        if a.json {
            print_json(&serde_json::to_string_pretty(&all).unwrap_or_default());
        } else {
            println!(
                "{}: the climb at {} rates, S = {sensitivity}",
                rec.name(),
                all.len()
            );
            println!(
                "  {:>9} {:>3} {:>8} {:>13} {:>15} {:>9}",
                "rate (Hz)", "q", "strides", "vertical (m)", "against ref.", "time (ms)"
            );
            for c in &all {
                println!(
                    "  {:>9.1} {:>3} {:>8} {:>13.3} {:>15} {:>9.0}",
                    c.rate_hz,
                    c.decimation,
                    c.report.spatial.strides.len(),
                    c.report.spatial.vertical_m,
                    c.report
                        .spatial
                        .error
                        .as_ref()
                        .map_or("–".into(), |e| format!("{:+.1} %", e.vertical_pct)),
                    c.time_ms
                );
            }
        }
        return Ok(());
    }
    if let Some(r) = a.decimate_to {
        rec = rec.decimated(r)?;
    }
    let method = a.method.unwrap_or_default();
    let mut r = climb_recording(
        &rec,
        &setup.gait,
        sensitivity,
        geometry,
        a.correct_accel,
        method,
    )?;
    r.sensitivity_source = setup.source.clone();
    if a.json {
        print_json(&r.to_json());
    } else {
        let s = match &r.sensitivity_source {
            Some(_) => format!("{sensitivity:.4}"),
            None => sensitivity.to_string(),
        };
        let three_d = match r.method {
            Method::Smoothed => "3-D by the ZUPT smoother (ekf)".to_string(),
            _ => format!("3-D velocity error {}", r.velocity_error),
        };
        println!(
            "{}: {} strides at S = {s} (six-axis, {} stances; {three_d})",
            r.path,
            r.spatial.strides.len(),
            r.stances,
        );
        if let Some(source) = &r.sensitivity_source {
            println!(
                "  in-use S {source}, on {}",
                setup.gait.scaled_axes.describe()
            );
        }
        println!("  {}", r.gait);
        println!(
            "  {:>6} {:>9} {:>9} {:>12} {:>9} {:>12} {:>9}",
            "stride", "start (s)", "end (s)", "3-D dx (m)", "dz (m)", "2-D dx (m)", "dz (m)"
        );
        for (i, (s3, s2)) in r
            .spatial
            .strides
            .iter()
            .zip(&r.sagittal.strides)
            .enumerate()
        {
            println!(
                "  {:>6} {:>9.3} {:>9.3} {:>12.3} {:>9.3} {:>12.3} {:>9.3}",
                i + 1,
                s3.start_s,
                s3.end_s,
                s3.dx_m,
                s3.dz_m,
                s2.dx_m,
                s2.dz_m
            );
        }
        for (label, c) in [("3-D", &r.spatial), ("2-D (sagittal)", &r.sagittal)] {
            let mut line = format!(
                "  {label}: vertical {:.3} m, horizontal {:.3} m, inclination {:.2}°",
                c.vertical_m, c.horizontal_m, c.inclination_deg
            );
            if let Some(e) = &c.error {
                let way = match e.direction {
                    Direction::Ascent => "",
                    Direction::Descent => "a descent: its magnitude ",
                };
                line += &format!(
                    " ({way}vertical {:+.1} % against the reference)",
                    e.vertical_pct
                );
            }
            println!("{line}");
        }
        if let Some(reference) = &r.reference {
            println!("  reference: vertical {:.3} m", reference.vertical_m);
        }
        println!(
            "  accelerometer at rest: {:.3} m/s² ({:+.1} % from g)",
            r.gravity.median_mps2, r.gravity.error_pct
        );
        if let Some(c) = &r.accel_correction {
            println!(
                "  corrected: {} model, gain {:.4} {:.4} {:.4}, offset {:.3} {:.3} {:.3} m/s²",
                c.model,
                c.gain[0],
                c.gain[1],
                c.gain[2],
                c.offset_mps2[0],
                c.offset_mps2[1],
                c.offset_mps2[2]
            );
        }
        for w in &r.warnings {
            println!("  warning: {w}");
        }
    }
    if let Some(out) = &a.plot {
        let (mut x, mut z) = (vec![0.0], vec![0.0]);
        for s in &r.spatial.strides {
            x.push(x[x.len() - 1] + s.dx_m);
            z.push(z[z.len() - 1] + s.dz_m);
        }
        write_plot(out, &plot::sagittal_path(&r.path, &x, &z, geometry))?;
    }
    Ok(())
}
