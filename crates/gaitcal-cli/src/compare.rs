//! `gaitcal compare`: a recording's strides against a reference's footfalls, and the targets
//! file footfalls give.

use std::path::PathBuf;

use clap::Args;
use gaitcal::compare::{
    Comparison, FootfallColumns, compare_recording, read_footfalls, targets_csv,
    targets_from_footfalls,
};

use gaitcal::strides::Method;

use crate::Failure;
use crate::util::{
    PipelineArgs, check_output, check_plot, inputs, print_json, refuse, write, write_plot,
};

/// Check a recording's strides against a reference: the footfalls of motion capture or floor
/// markers (a time and a position each). Pairs each stride with the reference stride (two
/// consecutive footfalls) whose ends are nearest its own, and reports the strides matched,
/// missed and extra, each pair's error, the MAE, the bias and the limits of agreement
/// (Bland–Altman). With --targets-from, writes the targets file that `fit --targets` takes.
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    gaitcal compare fixtures/real/pyshoe/2017-11-22-11-22-03.csv --format pyshoe \\\n      \
    --reference fixtures/real/pyshoe/2017-11-22-11-22-03_footfalls.csv\n  \
    gaitcal compare --targets-from fixtures/real/pyshoe/2017-11-22-11-22-03_footfalls.csv --csv targets.csv")]
pub struct CompareArgs {
    /// Six-axis recording.
    #[arg(value_name = "FILE", required_unless_present = "targets_from")]
    file: Option<PathBuf>,
    /// The reference's footfalls: a CSV with a time (timestamp_s, in the recording's clock)
    /// and a position (x_m, y_m and optionally z_m) per footfall.
    #[arg(long, value_name = "FOOTFALLS.csv", conflicts_with = "targets_from")]
    reference: Option<PathBuf>,
    /// A footfalls column by another name, QUANTITY=COLUMN (time, x, y or z), repeated. A
    /// position column not found is the one whose name ends with _x_m (_y_m, _z_m).
    #[arg(long = "reference-map", value_name = "SPEC")]
    reference_maps: Vec<String>,
    /// Write the targets of these footfalls (one a pair of consecutive footfalls, dx_m the
    /// distance between them, dz_m the height change when there is a z), for `fit --targets`;
    /// to --csv OUT, else printed.
    #[arg(long, value_name = "FOOTFALLS.csv")]
    targets_from: Option<PathBuf>,
    /// The 3-D strides' reconstruction: 3d or ekf (as stairs).
    #[arg(long, value_name = "METHOD", value_parser = crate::util::parse::<Method>)]
    method: Option<Method>,
    /// Gyroscope sensitivity (recorded/true rate; default 1, or the in-use S of a --sensor
    /// file).
    #[arg(long, value_name = "S")]
    sensitivity: Option<f64>,
    /// Write the pairs (or, with --targets-from, the targets) to this CSV file.
    #[arg(long, value_name = "OUT.csv")]
    csv: Option<PathBuf>,
    /// Print the gaitcal.compare.v1 JSON report.
    #[arg(long)]
    json: bool,
    /// Draw the Bland–Altman plot (the error against the mean of the two, with the bias and
    /// the limits of agreement) and the estimated lengths against the reference's.
    #[arg(long, value_name = "OUT.svg|png")]
    plot: Option<PathBuf>,
    #[command(flatten)]
    pipeline: PipelineArgs,
}

pub fn run(a: CompareArgs) -> Result<(), Failure> {
    let columns = FootfallColumns::with_maps(&a.reference_maps)?;
    if let Some(footfalls) = &a.targets_from {
        return targets_from(&a, footfalls, &columns);
    }
    let (Some(file), Some(reference)) = (&a.file, &a.reference) else {
        return Err(Failure::Usage(
            "give the recording and its reference: gaitcal compare REC --reference FOOTFALLS.csv"
                .into(),
        ));
    };
    let map = a.pipeline.six_axis_map("compare", "")?;
    let mut flags = a.pipeline.trial_flags();
    flags.push(("--allow-missed-stances", a.pipeline.allow_missed_stances));
    refuse(
        &flags,
        "gaitcal compare",
        "a six-axis recording is read in the units its --format or --map gives, and compare \
         fits nothing",
    )?;
    let all_inputs = inputs(&[file.as_path(), reference.as_path()], &a.pipeline, &[]);
    if let Some(out) = &a.csv {
        check_output(out, &all_inputs)?;
    }
    if let Some(p) = &a.plot {
        check_plot(p, &all_inputs)?;
    }
    let footfalls = read_footfalls(reference, &columns)?;
    let setup = a.pipeline.six_axis(a.sensitivity)?;
    let rec = a.pipeline.read_recording(file, &map, &setup)?;
    let method = a.method.unwrap_or_default();
    let c = compare_recording(&rec, &footfalls, &setup.gait, setup.sensitivity, method)?;
    if let Some(out) = &a.csv {
        write(out, &pairs_csv(&c))?;
    }
    if let Some(p) = &a.plot {
        write_plot(p, &crate::plot::agreement(&c))?;
    }
    if a.json {
        print_json(&serde_json::to_string_pretty(&c).unwrap_or_default());
    } else {
        summary(&c);
    }
    Ok(())
}

/// `--targets-from`: the footfalls' targets, written or printed.
fn targets_from(
    a: &CompareArgs,
    footfalls: &std::path::Path,
    columns: &FootfallColumns,
) -> Result<(), Failure> {
    let flags = [
        ("FILE", a.file.is_some()),
        ("--format", a.pipeline.format != "trial"),
        ("--map", !a.pipeline.maps.is_empty()),
        ("--sensitivity", a.sensitivity.is_some()),
        ("--method", a.method.is_some()),
        ("--json", a.json),
        ("--plot", a.plot.is_some()),
    ];
    refuse(
        &flags,
        "--targets-from",
        "it reads the footfalls alone and writes their targets",
    )?;
    if let Some(out) = &a.csv {
        check_output(out, &[footfalls])?;
    }
    let text = targets_csv(&targets_from_footfalls(&read_footfalls(
        footfalls, columns,
    )?));
    match &a.csv {
        Some(out) => write(out, &text),
        None => {
            print!("{text}");
            Ok(())
        }
    }
}

/// One row a pair.
fn pairs_csv(c: &Comparison) -> String {
    let mut out = String::from(
        "reference,stride,reference_start_s,reference_end_s,start_s,end_s,reference_m,estimated_m,error_m\n",
    );
    for p in &c.matched {
        out.push_str(&format!(
            "{},{},{:?},{:?},{:?},{:?},{:?},{:?},{:?}\n",
            p.reference,
            p.stride,
            p.reference_s[0],
            p.reference_s[1],
            p.stride_s[0],
            p.stride_s[1],
            p.reference_m,
            p.estimated_m,
            p.error_m
        ));
    }
    out
}

fn summary(c: &Comparison) {
    println!(
        "gaitcal compare: {} ({}) at S = {} against {} reference strides (pairs within {:.3} s)",
        c.path, c.method, c.sensitivity, c.reference_strides, c.tolerance_s
    );
    println!(
        "  {} matched, {} missed, {} extra of the recording's {} strides",
        c.matched.len(),
        c.missed.len(),
        c.extra.len(),
        c.strides
    );
    let cm = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{:.2}", x * 100.0));
    println!(
        "  stride length error: MAE {} cm, bias {} cm, SD {} cm, limits of agreement {}",
        cm(c.mae_m),
        cm(c.bias_m),
        cm(c.sd_m),
        c.limits_of_agreement_m
            .map_or("–".to_string(), |[lo, hi]| format!(
                "[{:.2}, {:.2}] cm",
                lo * 100.0,
                hi * 100.0
            ))
    );
    for w in &c.warnings {
        println!("  warning: {w}");
    }
}
