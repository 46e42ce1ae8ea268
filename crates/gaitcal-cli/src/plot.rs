//! Figures (plotters, as SVG): displacement against sensitivity, and sagittal paths in the style
//! of the paper's Fig. 3 and Fig. 4; written as SVG, or as PNG (the SVG rendered by resvg).

use gaitcal::compare::Footfall;
use gaitcal::fit::FitReport;
use gaitcal::stairs::StairGeometry;
use gaitcal::strides::{RecordingFit, RecordingRates};
use gaitcal::trajectory::Trajectory3d;
use plotters::prelude::*;

use crate::Failure;

/// The file type of a `--plot` path, from its extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlotFormat {
    Svg,
    Png,
}

impl PlotFormat {
    /// `.svg` or `.png`; anything else is refused before any work (exit 2).
    pub fn of(path: &std::path::Path) -> Result<Self, Failure> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("svg") => Ok(Self::Svg),
            Some("png") => Ok(Self::Png),
            _ => Err(Failure::Usage(format!(
                "{}: --plot writes SVG (a path ending in .svg) or PNG (.png)",
                path.display()
            ))),
        }
    }
}

/// The figure's bytes in the path's format. PNG text uses the system's sans-serif font (DejaVu
/// Sans, Liberation Sans, Arial or Helvetica, else any font there is); with no font at all the
/// PNG has no text, and a warning says so.
pub fn encode(svg: &str, format: PlotFormat) -> Result<Vec<u8>, Failure> {
    if format == PlotFormat::Svg {
        return Ok(svg.as_bytes().to_vec());
    }
    use resvg::{tiny_skia, usvg};
    let mut options = usvg::Options::default();
    let fonts = options.fontdb_mut();
    fonts.load_system_fonts();
    let families: Vec<String> = fonts
        .faces()
        .flat_map(|f| f.families.iter().map(|(name, _)| name.clone()))
        .collect();
    let sans = ["DejaVu Sans", "Liberation Sans", "Arial", "Helvetica"]
        .iter()
        .map(|s| s.to_string())
        .find(|s| families.contains(s))
        .or_else(|| families.first().cloned());
    match sans {
        Some(family) => fonts.set_sans_serif_family(family),
        None => crate::say("gaitcal: warning: no font found on this system: the PNG has no text"),
    }
    let failed = |what: &str| Failure::Usage(format!("the PNG could not be {what}"));
    let tree = usvg::Tree::from_str(svg, &options).map_err(|_| failed("drawn"))?;
    let size = tree.size().to_int_size();
    let mut pixmap =
        tiny_skia::Pixmap::new(size.width(), size.height()).ok_or_else(|| failed("allocated"))?;
    resvg::render(&tree, tiny_skia::Transform::default(), &mut pixmap.as_mut());
    pixmap.encode_png().map_err(|_| failed("encoded"))
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-3);
    (lo - pad, hi + pad)
}

/// Displacement against S for every trial of the first rate, with the target (dashed) and each
/// trial's solution (a dot).
pub fn fit_curves(report: &FitReport) -> String {
    let mut svg = String::new();
    let Some(rate) = report.rates.first() else {
        return svg;
    };
    let n = rate.curves.len().max(1);
    let cols = n.min(3);
    let rows = n.div_ceil(cols);
    {
        let root = SVGBackend::with_string(&mut svg, (360 * cols as u32, 280 * rows as u32))
            .into_drawing_area();
        let _ = root.fill(&WHITE);
        let panels = root.split_evenly((rows, cols));
        for ((curve, trial), panel) in rate.curves.iter().zip(&rate.trials).zip(panels) {
            let mut series: Vec<(&str, &Vec<f64>, Option<f64>, RGBColor)> = Vec::new();
            if report.target.height_m().is_some() {
                series.push(("dz (m)", &curve.dz_m, report.target.height_m(), BLUE));
            }
            if report.target.distance_m().is_some() {
                series.push(("dx (m)", &curve.dx_m, report.target.distance_m(), RED));
            }
            if report.target.zero_velocity() {
                series.push(("|v_end| (m/s)", &curve.v_end_mps, Some(0.0), BLUE));
            }
            let (ylo, yhi) = range(
                series
                    .iter()
                    .flat_map(|(_, v, t, _)| v.iter().copied().chain(*t)),
            );
            let (xlo, xhi) = (report.bracket[0], report.bracket[1]);
            let name = std::path::Path::new(&curve.path)
                .file_name()
                .map_or(curve.path.clone(), |f| f.to_string_lossy().into_owned());
            let Ok(mut chart) = ChartBuilder::on(&panel)
                .caption(
                    format!("{name} ({} Hz): S = {:.4}", rate.rate_hz, trial.sensitivity),
                    ("sans-serif", 14),
                )
                .margin(8)
                .x_label_area_size(30)
                .y_label_area_size(50)
                .build_cartesian_2d(xlo..xhi, ylo..yhi)
            else {
                continue;
            };
            let _ = chart
                .configure_mesh()
                .x_desc(format!("S ({})", report.sensitivity_unit))
                .x_labels(5)
                .y_labels(6)
                .draw();
            for (label, values, target, color) in series {
                let points: Vec<(f64, f64)> = curve
                    .sensitivity
                    .iter()
                    .copied()
                    .zip(values.iter().copied())
                    .collect();
                if let Ok(s) = chart.draw_series(LineSeries::new(points, color.stroke_width(2))) {
                    s.label(label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 15, y)], color));
                }
                if let Some(t) = target {
                    let _ = chart.draw_series(DashedLineSeries::new(
                        vec![(xlo, t), (xhi, t)],
                        5,
                        4,
                        color.mix(0.6).into(),
                    ));
                    let at = interpolate(&curve.sensitivity, values, trial.sensitivity);
                    let _ = chart.draw_series(std::iter::once(Circle::new(
                        (trial.sensitivity, at),
                        4,
                        color.filled(),
                    )));
                }
            }
            let _ = chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.8))
                .draw();
        }
        let _ = root.present();
    }
    svg
}

fn interpolate(x: &[f64], y: &[f64], at: f64) -> f64 {
    for i in 1..x.len() {
        if at <= x[i] {
            let w = (at - x[i - 1]) / (x[i] - x[i - 1]);
            return y[i - 1] + w * (y[i] - y[i - 1]);
        }
    }
    y.last().copied().unwrap_or(f64::NAN)
}

/// A path in the sagittal plane (x forward, z up), with the real steps in red when the stair's
/// rise and run are known. Steps are drawn for a foot that starts mid-tread on the floor, one
/// run before the first tread's middle.
pub fn sagittal_path(title: &str, x: &[f64], z: &[f64], stairs: Option<&StairGeometry>) -> String {
    let mut svg = String::new();
    let mut steps: Vec<(f64, f64)> = Vec::new();
    if let Some(StairGeometry::Steps {
        steps: n,
        rise_m,
        run_m,
    }) = stairs
    {
        let (rise, run) = (*rise_m, *run_m);
        steps.push((-0.5 * run, 0.0));
        for k in 0..*n {
            let edge = (k as f64 + 0.5) * run;
            steps.push((edge, k as f64 * rise));
            steps.push((edge, (k + 1) as f64 * rise));
        }
        steps.push(((*n as f64 + 0.5) * run, *n as f64 * rise));
    }
    let (xlo, xhi) = range(x.iter().chain(steps.iter().map(|p| &p.0)).copied());
    let (zlo, zhi) = range(z.iter().chain(steps.iter().map(|p| &p.1)).copied());
    // Equal scales on both axes, as a path should be drawn.
    let width = 900u32;
    let height =
        ((zhi - zlo) / (xhi - xlo) * f64::from(width - 80)).clamp(200.0, 900.0) as u32 + 80;
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        let _ = root.fill(&WHITE);
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(xlo..xhi, zlo..zhi)
        {
            let _ = chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("z (m)")
                .draw();
            if !steps.is_empty()
                && let Ok(s) = chart.draw_series(LineSeries::new(steps, RED.stroke_width(2)))
            {
                s.label("real steps")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 15, y)], RED));
            }
            let points: Vec<(f64, f64)> = x.iter().copied().zip(z.iter().copied()).collect();
            if let Ok(s) = chart.draw_series(LineSeries::new(points, BLUE.stroke_width(2))) {
                s.label("reconstructed instep")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 15, y)], BLUE));
            }
            let _ = chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.8))
                .draw();
        }
        let _ = root.present();
    }
    svg
}

/// A recording's path: in plan view (y against x, equal scales; with a reference, the path
/// aligned to it by the report's rigid motion, drawn over the reference), and in side view
/// (z against time).
pub fn plan_and_side(t: &Trajectory3d, reference: Option<&[Footfall]>) -> String {
    let mut svg = String::new();
    let aligned = |i: usize| {
        let p = [t.x_m[i], t.y_m[i]];
        t.reference.map_or(p, |r| r.apply(p))
    };
    let path: Vec<(f64, f64)> = (0..t.x_m.len()).map(|i| aligned(i).into()).collect();
    let theirs: Vec<(f64, f64)> = match (reference, &t.reference) {
        (Some(r), Some(_)) => r
            .iter()
            .map(|f| (f.position_m[0], f.position_m[1]))
            .collect(),
        _ => Vec::new(),
    };
    let all = || path.iter().chain(&theirs);
    let (mut xlo, mut xhi) = range(all().map(|p| p.0));
    let (mut ylo, mut yhi) = range(all().map(|p| p.1));
    // Equal scales: the shorter axis widened to the longer one's span.
    let span = (xhi - xlo).max(yhi - ylo);
    let (cx, cy) = ((xlo + xhi) / 2.0, (ylo + yhi) / 2.0);
    (xlo, xhi, ylo, yhi) = (
        cx - span / 2.0,
        cx + span / 2.0,
        cy - span / 2.0,
        cy + span / 2.0,
    );
    {
        let root = SVGBackend::with_string(&mut svg, (1100, 520)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (left, right) = root.split_horizontally(520);
        let title = match &t.reference {
            Some(r) => format!(
                "{} ({}): plan, RMS {:.1} cm against the reference",
                short(&t.path),
                t.method,
                r.rms_m * 100.0
            ),
            None => format!("{} ({}): plan", short(&t.path), t.method),
        };
        if let Ok(mut chart) = ChartBuilder::on(&left)
            .caption(title, ("sans-serif", 14))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(xlo..xhi, ylo..yhi)
        {
            let _ = chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .draw();
            if !theirs.is_empty()
                && let Ok(s) = chart.draw_series(LineSeries::new(theirs, RED.stroke_width(2)))
            {
                s.label("reference")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 15, y)], RED));
            }
            if let Ok(s) = chart.draw_series(LineSeries::new(path, BLUE.stroke_width(1))) {
                s.label("gaitcal")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 15, y)], BLUE));
            }
            let _ = chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE.mix(0.8))
                .draw();
        }
        let (tlo, thi) = range(t.time_s.iter().copied());
        let (zlo, zhi) = range(t.z_m.iter().copied());
        if let Ok(mut chart) = ChartBuilder::on(&right)
            .caption("side: height against time", ("sans-serif", 14))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(tlo..thi, zlo..zhi)
        {
            let _ = chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc("z (m)")
                .draw();
            let side = t.time_s.iter().copied().zip(t.z_m.iter().copied());
            let _ = chart.draw_series(LineSeries::new(side, BLUE.stroke_width(1)));
        }
        let _ = root.present();
    }
    svg
}

/// A recording's fit: the RMS target error against S over the bracket's scan, with the
/// solution; and every target's estimated displacement against the known one (dx red, dz
/// blue), on the line of equality.
pub fn recording_fit(r: &RecordingFit) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 420)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (left, right) = root.split_horizontally(500);
        let cm: Vec<(f64, f64)> = r.scan.iter().map(|p| (p[0], p[1] * 100.0)).collect();
        let (ylo, yhi) = range(cm.iter().map(|p| p.1).chain([r.rms_error_m * 100.0, 0.0]));
        if let Ok(mut chart) = ChartBuilder::on(&left)
            .caption(
                format!(
                    "{}: S = {:.4} ({})",
                    short(&r.path),
                    r.sensitivity,
                    r.status
                ),
                ("sans-serif", 14),
            )
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(r.bracket[0]..r.bracket[1], ylo..yhi)
        {
            let _ = chart
                .configure_mesh()
                .x_desc("S (recorded/true rate)")
                .y_desc("RMS target error (cm)")
                .draw();
            let _ = chart.draw_series(LineSeries::new(cm, BLUE.stroke_width(2)));
            let _ = chart.draw_series(std::iter::once(Circle::new(
                (r.sensitivity, r.rms_error_m * 100.0),
                5,
                RED.filled(),
            )));
        }
        let pairs: Vec<(f64, f64, RGBColor)> = r
            .targets
            .iter()
            .flat_map(|t| {
                [
                    t.target.dx_m.map(|k| (k, t.dx_m, RED)),
                    t.target.dz_m.map(|k| (k, t.dz_m, BLUE)),
                ]
            })
            .flatten()
            .collect();
        against_known(
            &right,
            "targets at S: estimated against known",
            "known (m): dx red, dz blue",
            pairs,
        );
        let _ = root.present();
    }
    svg
}

/// A comparison with a reference: Bland and Altman's plot (each pair's error against the mean
/// of the two lengths, with the bias and the 95 % limits of agreement) beside the estimated
/// lengths against the reference's.
pub fn agreement(c: &gaitcal::compare::Comparison) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 420)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (left, right) = root.split_horizontally(500);
        let ba: Vec<(f64, f64)> = c
            .matched
            .iter()
            .map(|p| ((p.reference_m + p.estimated_m) / 2.0, p.error_m * 100.0))
            .collect();
        let lines: Vec<f64> = c
            .bias_m
            .into_iter()
            .chain(c.limits_of_agreement_m.into_iter().flatten())
            .map(|v| v * 100.0)
            .collect();
        let (xlo, xhi) = range(ba.iter().map(|p| p.0));
        let (ylo, yhi) = range(
            ba.iter()
                .map(|p| p.1)
                .chain(lines.iter().copied())
                .chain([0.0]),
        );
        if let Ok(mut chart) = ChartBuilder::on(&left)
            .caption(
                format!(
                    "{}: {} pairs (Bland–Altman)",
                    short(&c.path),
                    c.matched.len()
                ),
                ("sans-serif", 14),
            )
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(xlo..xhi, ylo..yhi)
        {
            let _ = chart
                .configure_mesh()
                .x_desc("mean of the two lengths (m)")
                .y_desc("estimated − reference (cm)")
                .draw();
            for (k, y) in lines.iter().enumerate() {
                let style = if k == 0 {
                    BLUE.stroke_width(2)
                } else {
                    RED.stroke_width(1)
                };
                let _ = chart.draw_series(LineSeries::new(vec![(xlo, *y), (xhi, *y)], style));
            }
            let _ = chart.draw_series(ba.iter().map(|&p| Circle::new(p, 3, BLACK.filled())));
        }
        let pairs = c
            .matched
            .iter()
            .map(|p| (p.reference_m, p.estimated_m, BLUE))
            .collect();
        against_known(
            &right,
            "stride length: estimated against reference",
            "reference (m)",
            pairs,
        );
        let _ = root.present();
    }
    svg
}

/// Estimated values against known ones (m), each in its colour, on the line of equality.
fn against_known<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    caption: &str,
    x_desc: &str,
    pairs: Vec<(f64, f64, RGBColor)>,
) {
    let (lo, hi) = range(pairs.iter().flat_map(|p| [p.0, p.1]));
    if let Ok(mut chart) = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 14))
        .margin(10)
        .x_label_area_size(35)
        .y_label_area_size(50)
        .build_cartesian_2d(lo..hi, lo..hi)
    {
        let _ = chart
            .configure_mesh()
            .x_desc(x_desc)
            .y_desc("estimated (m)")
            .draw();
        let _ = chart.draw_series(LineSeries::new(vec![(lo, lo), (hi, hi)], BLACK.mix(0.4)));
        let _ = chart.draw_series(
            pairs
                .into_iter()
                .map(|(k, e, c)| Circle::new((k, e), 3, c.filled())),
        );
    }
}

/// A path's file name.
fn short(path: &str) -> String {
    std::path::Path::new(path)
        .file_name()
        .map_or(path.to_string(), |f| f.to_string_lossy().into_owned())
}

/// A decimation study: S with its 95 % interval, and the targets' RMS error, against the rate.
pub fn recording_rates(r: &RecordingRates) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1000, 400)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (left, right) = root.split_horizontally(500);
        let (xlo, xhi) = range(r.rates.iter().map(|x| x.rate_hz).chain([0.0]));
        let (slo, shi) = range(r.rates.iter().flat_map(|x| {
            let ci = x.sensitivity_ci95.unwrap_or([x.sensitivity; 2]);
            [x.sensitivity, ci[0], ci[1]]
        }));
        if let Ok(mut chart) = ChartBuilder::on(&left)
            .caption(
                format!("{}: S against the rate", short(&r.path)),
                ("sans-serif", 14),
            )
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(xlo..xhi, slo..shi)
        {
            let _ = chart
                .configure_mesh()
                .x_desc("rate (Hz)")
                .y_desc("S (recorded/true rate), 95 % CI")
                .draw();
            for x in &r.rates {
                if let Some([lo, hi]) = x.sensitivity_ci95 {
                    let _ = chart.draw_series(LineSeries::new(
                        vec![(x.rate_hz, lo), (x.rate_hz, hi)],
                        BLUE.mix(0.5),
                    ));
                }
            }
            let _ = chart.draw_series(
                r.rates
                    .iter()
                    .map(|x| Circle::new((x.rate_hz, x.sensitivity), 4, BLUE.filled())),
            );
        }
        let (elo, ehi) = range(r.rates.iter().map(|x| x.rms_error_m * 100.0).chain([0.0]));
        if let Ok(mut chart) = ChartBuilder::on(&right)
            .caption("targets' RMS error at the fitted S", ("sans-serif", 14))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(55)
            .build_cartesian_2d(xlo..xhi, elo..ehi)
        {
            let _ = chart
                .configure_mesh()
                .x_desc("rate (Hz)")
                .y_desc("RMS error (cm)")
                .draw();
            let _ = chart.draw_series(
                r.rates
                    .iter()
                    .map(|x| Circle::new((x.rate_hz, x.rms_error_m * 100.0), 4, RED.filled())),
            );
        }
        let _ = root.present();
    }
    svg
}
