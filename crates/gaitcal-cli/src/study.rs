//! `gaitcal fit --study`: one sensitivity from a study of six-axis recordings, cross-validated,
//! and saved with the IMU's calibration (`--write-sensor`).

use std::path::Path;

use gaitcal::strides::{DEFAULT_RECORDING_BRACKET, Method, RecordingFitOptions};
use gaitcal::study::{
    CrossValidation, ImuFile, PooledError, StudyFit, StudyOptions, fit_study, read_study,
};

use crate::Failure;
use crate::util::{PipelineArgs, check_output, plural, print_json};

/// What `fit --study` takes from the command line.
pub struct StudyArgs<'a> {
    pub study: &'a Path,
    pub pipeline: &'a PipelineArgs,
    pub method: Option<Method>,
    pub bracket: Option<(f64, f64)>,
    pub rates: Vec<f64>,
    pub min_converged: Option<usize>,
    pub write_sensor: Option<&'a Path>,
    pub json: bool,
}

pub fn run(a: StudyArgs<'_>) -> Result<(), Failure> {
    if a.write_sensor.is_some() && a.rates.len() > 1 {
        return Err(Failure::Usage(
            "--write-sensor saves the S of one rate: give one --rates HZ (S depends on the rate)"
                .into(),
        ));
    }
    let rows = read_study(a.study)?;
    // The sensor file may be updated in place (that is what it is for), but no recording,
    // targets file or the study itself is ever overwritten; an existing file that is no
    // calibration fails before the fit.
    let existing = match a.write_sensor {
        Some(out) => {
            let mut inputs: Vec<&Path> = vec![a.study];
            inputs.extend(rows.iter().map(|r| r.path.as_path()));
            inputs.extend(rows.iter().filter_map(|r| r.targets.as_deref()));
            check_output(out, &inputs)?;
            Some(ImuFile::read_or_new(out)?)
        }
        None => None,
    };
    let options = StudyOptions {
        fit: RecordingFitOptions {
            gait: a.pipeline.gait_options()?,
            method: a.method.unwrap_or_default(),
            bracket: a.bracket.unwrap_or(DEFAULT_RECORDING_BRACKET),
            ..RecordingFitOptions::default()
        },
        map: a.pipeline.recording_map()?,
        rate_hz: a.pipeline.rate,
        calibration: a
            .pipeline
            .sensor
            .as_deref()
            .map(ImuFile::read)
            .transpose()?,
        rates_hz: a.rates,
        min_converged: a.min_converged,
    };
    let report = fit_study(&a.study.display().to_string(), &rows, &options)?;
    if a.json {
        print_json(&report.to_json());
    } else {
        print!("{}", table(&report));
    }
    report.ensure_converged()?;
    if let (Some(out), Some(file)) = (a.write_sensor, existing) {
        let in_use = report.in_use()?;
        let line = format!(
            "in-use S = {:.4} (on {}) written to {}",
            in_use.sensitivity,
            in_use.scaled_axes.describe(),
            out.display()
        );
        file.save_in_use(out, in_use)?;
        if !a.json {
            println!("{line}");
        }
    }
    Ok(())
}

fn cm(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{:.2}", v * 100.0))
}

fn pooled_line(p: &PooledError) -> String {
    format!(
        "{:.2} cm RMS, dx MAE {} cm",
        p.rms_error_m * 100.0,
        cm(p.error_dx_mae_m)
    )
}

fn cv_line(cv: &CrossValidation) -> String {
    format!(
        "{} {} left out in turn: {} at S = 1 → {} at the others' S ({:+.1} %)",
        cv.folds,
        plural(cv.folds, &cv.left_out, &format!("{}s", cv.left_out)),
        pooled_line(&cv.at_one),
        pooled_line(&cv.calibrated),
        cv.rms_change_pct
    )
}

/// The readable report: per rate, a row per recording, then the study's rows.
pub fn table(r: &StudyFit) -> String {
    let n = r.rates.first().map_or(0, |x| x.recordings.len());
    let mut out = format!(
        "gaitcal fit: study {}, {n} {} ({} method, S on {}), bracket [{}, {}]\n",
        r.study,
        plural(n, "recording", "recordings"),
        r.method,
        r.scaled_axes.describe(),
        r.bracket[0],
        r.bracket[1]
    );
    let width = r
        .rates
        .iter()
        .flat_map(|x| &x.recordings)
        .map(|x| x.recording.chars().count())
        .max()
        .unwrap_or(9)
        .clamp(9, 48);
    for at in &r.rates {
        if let Some(h) = at.rate_hz {
            out += &format!("\nAt {h} Hz:\n");
        }
        out += &format!(
            "\n  {:<width$} {:>10} {:>7} {:>15} {:>9}  {:>10} {:>8} {:>8} {:>8}\n",
            "recording", "group", "S", "95 % CI", "status", "own (cm)", "S=1", "others", "groups"
        );
        for x in &at.recordings {
            let group = x.group.as_deref().unwrap_or("–");
            if let Some(e) = &x.error {
                out += &format!("  {:<width$} {group:>10}  failed: {e}\n", x.recording);
                continue;
            }
            let errors = x.errors.as_ref();
            let at_s = |pick: &dyn Fn(&gaitcal::study::RowErrors) -> Option<f64>| {
                cm(errors.and_then(pick))
            };
            out += &format!(
                "  {:<width$} {group:>10} {:>7} {:>15} {:>9}  {:>10} {:>8} {:>8} {:>8}\n",
                x.recording,
                x.sensitivity.map_or("–".into(), |s| format!("{s:.4}")),
                x.sensitivity_ci95
                    .map_or("–".into(), |[lo, hi]| format!("{lo:.4}–{hi:.4}")),
                x.status.as_deref().unwrap_or("–"),
                cm(x.rms_error_m),
                at_s(&|e| Some(e.at_one.rms_error_m)),
                at_s(&|e| e.leave_one_out.as_ref().map(|t| t.rms_error_m)),
                at_s(&|e| e.leave_group_out.as_ref().map(|t| t.rms_error_m)),
            );
        }
        let s = &at.study;
        out += "\n";
        match (s.sensitivity, s.sensitivity_sd, s.sensitivity_ci95) {
            (Some(m), Some(sd), Some([lo, hi])) => {
                out += &format!(
                    "  study: S = {m:.4} ± {sd:.4} (SD over recordings; 95 % CI {lo:.4}–{hi:.4}), \
                     {}/{} converged\n",
                    s.converged, s.recordings
                );
            }
            (Some(m), _, _) => {
                out += &format!(
                    "  study: S = {m:.4}, {}/{} converged\n",
                    s.converged, s.recordings
                );
            }
            _ => {
                out += &format!(
                    "  study: no S, {}/{} converged\n",
                    s.converged, s.recordings
                )
            }
        }
        if let Some(w) = &s.weighted {
            out += &format!(
                "  weighted by evidence: S = {:.4} ± {:.4} (SE, {} recordings), I² = {:.0} %\n",
                w.sensitivity, w.sensitivity_se, w.recordings, w.i2_pct
            );
        }
        if let (Some(one), Some(mean)) = (&s.error_at_one, &s.error_at_mean) {
            out += &format!(
                "  all {} known components: {} at S = 1, {} at the mean S (in sample)\n",
                one.components,
                pooled_line(one),
                pooled_line(mean)
            );
        }
        for cv in [&s.leave_one_out, &s.leave_group_out].into_iter().flatten() {
            out += &format!("  {}\n", cv_line(cv));
        }
        for w in &s.warnings {
            out += &format!("  warning: {w}\n");
        }
    }
    out
}
