//! A recording's strides checked against a reference: the footfalls of motion capture or of
//! floor markers, each a time and a position. What every gait lab validates a foot IMU with.
//!
//! A reference stride is a pair of consecutive footfalls `(t_j, t_j+1)`, its length the
//! horizontal distance between their positions. gaitcal's strides run between stance anchors,
//! each in a stance the detector found; a footfall falls in the stance of its foot's landing
//! (a standing period's footfall anywhere in it: the shared PyShoe trials' last is the trial's
//! end). So a stride is paired with a reference stride when each footfall lies in the stance of
//! the stride's end it stands for, or within [`PAIRING_FRACTION`] of the reference's median
//! stride time of it (the footfall's instant and the stance's edges differ by a few samples to a
//! few tens of ms); of several, the one whose anchors are nearest the footfalls. Each is paired
//! once; the reference strides left are *missed*, gaitcal's left *extra*. Of the pairs, the errors (estimated − reference) give the MAE, the bias and
//! Bland and Altman's 95 % limits of agreement, bias ± 1.96 SD (Bland & Altman, Lancet 1986).

use std::path::Path;

use serde::Serialize;

use crate::error::{Error, Location, Result};
use crate::io::{MAX_SIDE_INPUT_BYTES, read_input_at_most};
use crate::recording::Recording;
use crate::stairs::climb_recording;
use crate::stats::{mean_abs, mean_sd, median};
use crate::strides::{GaitOptions, Horizontal, Method, WindowTarget};

/// A pair's ends may each lie this fraction of the reference's median stride time from the
/// footfalls': a stance (the time from footfall to the rest's middle) is under a third of a
/// stride in walking and running, and under half keeps every pairing unique.
pub const PAIRING_FRACTION: f64 = 0.3;

/// One footfall of the reference: its time (s, in the recording's clock) and where the foot
/// was (m; z NaN when the reference has none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Footfall {
    /// Time (s).
    pub time_s: f64,
    /// Position x, y, z (m).
    pub position_m: [f64; 3],
}

/// The columns of a footfalls file: `timestamp_s`, `x_m`, `y_m` and an optional `z_m` unless
/// named otherwise; a position column not found by its name is the one column whose name ends
/// with `_` and it (`vicon_x_m`).
#[derive(Debug, Clone, PartialEq)]
pub struct FootfallColumns {
    /// The time column (s).
    pub time: String,
    /// The position columns (m): x, y, and z when there is one.
    pub position: [String; 3],
}

impl Default for FootfallColumns {
    fn default() -> Self {
        Self {
            time: "timestamp_s".into(),
            position: ["x_m".into(), "y_m".into(), "z_m".into()],
        }
    }
}

impl FootfallColumns {
    /// The default columns with `QUANTITY=COLUMN` entries over them (`time`, `x`, `y`, `z`):
    /// PyShoe's footfalls are `x=vicon_x_m`, `y=vicon_y_m`.
    pub fn with_maps(maps: &[String]) -> Result<Self> {
        let mut c = Self::default();
        for m in maps {
            let (q, column) = m
                .split_once('=')
                .filter(|(_, col)| !col.is_empty())
                .ok_or_else(|| {
                    Error::invalid(format!(
                        "footfall column '{m}': expected QUANTITY=COLUMN (time, x, y or z)"
                    ))
                })?;
            let slot = match q {
                "time" => &mut c.time,
                "x" => &mut c.position[0],
                "y" => &mut c.position[1],
                "z" => &mut c.position[2],
                other => {
                    return Err(Error::invalid(format!(
                        "footfall column '{m}': '{other}' is not time, x, y or z"
                    )));
                }
            };
            *slot = column.to_string();
        }
        Ok(c)
    }
}

/// Reads a footfalls file: a CSV with a time, x and y (and optionally z) per footfall, in
/// time order.
pub fn read_footfalls(path: &Path, columns: &FootfallColumns) -> Result<Vec<Footfall>> {
    let bytes = read_input_at_most(path, MAX_SIDE_INPUT_BYTES)?;
    let (table, has_z) =
        crate::io::csv::read_columns_allowing_empty(&bytes, path, |names, header| {
            // The column named, else the one column whose name ends with `_` and it (PyShoe's
            // `vicon_x_m` for `x_m`).
            let col = |n: &str| {
                let suffix = format!("_{n}");
                let ending: Vec<usize> = (0..names.len())
                    .filter(|&i| names[i].ends_with(&suffix))
                    .collect();
                let one_ending = match ending[..] {
                    [i] => Some(i),
                    _ => None,
                };
                names
                    .iter()
                    .position(|c| c == n)
                    .or(one_ending)
                    .map(|i| (i, names[i].clone()))
            };
            let missing = |n: &str| {
                Error::parse(
                    header.clone(),
                    format!(
                        "missing column '{n}' (a footfalls file has a time and a position per \
                         footfall; name other columns with QUANTITY=COLUMN entries)"
                    ),
                )
            };
            let mut picked = vec![col(&columns.time).ok_or_else(|| missing(&columns.time))?];
            for n in &columns.position[..2] {
                picked.push(col(n).ok_or_else(|| missing(n))?);
            }
            let z = col(&columns.position[2]);
            let has_z = z.is_some();
            picked.extend(z);
            Ok((picked, has_z))
        })?;
    let v = &table.values;
    let mut out = Vec::with_capacity(table.lines.len());
    for (i, &line) in table.lines.iter().enumerate() {
        let f = Footfall {
            time_s: v[0][i],
            position_m: [v[1][i], v[2][i], if has_z { v[3][i] } else { f64::NAN }],
        };
        let at = Location::file(path).at_line(line);
        if !(f.time_s.is_finite() && f.position_m[0].is_finite() && f.position_m[1].is_finite()) {
            return Err(Error::parse(at, "a footfall needs a time, x and y"));
        }
        if out.last().is_some_and(|p: &Footfall| f.time_s <= p.time_s) {
            return Err(Error::parse(at, "the footfalls must be in time order"));
        }
        out.push(f);
    }
    if out.len() < 2 {
        return Err(Error::parse(
            table.header,
            "a reference stride needs two footfalls; the file has fewer",
        ));
    }
    Ok(out)
}

/// The targets that footfalls give a fit: one a pair of consecutive footfalls, `dx_m` the
/// horizontal distance between them and `dz_m` the height change when the reference has z.
pub fn targets_from_footfalls(footfalls: &[Footfall]) -> Vec<WindowTarget> {
    footfalls
        .windows(2)
        .map(|p| WindowTarget {
            start_s: p[0].time_s,
            end_s: p[1].time_s,
            dx_m: Some(horizontal(&p[0], &p[1])),
            dz_m: Some(p[1].position_m[2] - p[0].position_m[2]).filter(|z| z.is_finite()),
            horizontal: Horizontal::Net,
        })
        .collect()
}

/// Targets as the targets file `fit` reads: `start_s,end_s,dx_m[,dz_m]`, full precision.
pub fn targets_csv(targets: &[WindowTarget]) -> String {
    let with_z = targets.iter().any(|t| t.dz_m.is_some());
    let mut out = String::from(if with_z {
        "start_s,end_s,dx_m,dz_m\n"
    } else {
        "start_s,end_s,dx_m\n"
    });
    let cell = |v: Option<f64>| v.map(|x| format!("{x:?}")).unwrap_or_default();
    for t in targets {
        out.push_str(&format!("{:?},{:?},{}", t.start_s, t.end_s, cell(t.dx_m)));
        if with_z {
            out.push_str(&format!(",{}", cell(t.dz_m)));
        }
        out.push('\n');
    }
    out
}

fn horizontal(a: &Footfall, b: &Footfall) -> f64 {
    (b.position_m[0] - a.position_m[0]).hypot(b.position_m[1] - a.position_m[1])
}

/// One of gaitcal's strides paired with a reference stride.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairedStride {
    /// The reference stride (its first footfall, from 1).
    pub reference: usize,
    /// gaitcal's stride (from 1).
    pub stride: usize,
    /// The reference's footfall times (s).
    pub reference_s: [f64; 2],
    /// The stride's start and end (s).
    pub stride_s: [f64; 2],
    /// The reference stride's length (m).
    pub reference_m: f64,
    /// gaitcal's (m): the stride's horizontal displacement in 3-D.
    pub estimated_m: f64,
    /// Estimated − reference (m).
    pub error_m: f64,
}

/// A recording's strides against a reference, `gaitcal.compare.v1`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// Always [`crate::schema::COMPARE`].
    pub schema: &'static str,
    /// The recording.
    pub path: String,
    /// The 3-D strides' method: `3d` or `ekf`.
    pub method: Method,
    /// The sensitivity the strides were reconstructed at (recorded/true rate).
    pub sensitivity: f64,
    /// How far a footfall may lie from the stance of the stride's end it stands for (s):
    /// [`PAIRING_FRACTION`] of the reference's median stride time.
    pub tolerance_s: f64,
    /// The reference's strides and gaitcal's.
    pub reference_strides: usize,
    /// gaitcal's strides.
    pub strides: usize,
    /// The pairs, in time order.
    pub matched: Vec<PairedStride>,
    /// The reference strides no stride of gaitcal's measures: their footfall times (s).
    pub missed: Vec<[f64; 2]>,
    /// gaitcal's strides no reference stride pairs with: their start and end (s).
    pub extra: Vec<[f64; 2]>,
    /// Mean absolute error (m); None without pairs.
    pub mae_m: Option<f64>,
    /// Mean error, estimated − reference (m).
    pub bias_m: Option<f64>,
    /// SD of the errors (m); None below two pairs.
    pub sd_m: Option<f64>,
    /// Bland–Altman's 95 % limits of agreement, bias ± 1.96 SD (m).
    pub limits_of_agreement_m: Option<[f64; 2]>,
    /// Every warning (the recording's, and of a poor pairing).
    pub warnings: Vec<String>,
}

/// Pairs `strides` (start s, end s, horizontal m) with the reference strides of `footfalls`;
/// `stances` (start s, end s, in order) are the stances the strides' ends lie in.
pub fn pair_strides(
    strides: &[[f64; 3]],
    stances: &[[f64; 2]],
    footfalls: &[Footfall],
) -> (f64, Vec<PairedStride>) {
    let durations: Vec<f64> = footfalls
        .windows(2)
        .map(|p| p[1].time_s - p[0].time_s)
        .collect();
    let tolerance_s = PAIRING_FRACTION * median(durations);
    // How far a footfall at t lies from the stance holding the anchor at `anchor_s` (0 inside
    // it); a stride end in no stance given is its anchor alone.
    let from_stance = |anchor_s: f64, t: f64| {
        let k = stances.partition_point(|p| p[1] < anchor_s);
        let [a, b] = stances
            .get(k)
            .filter(|p| p[0] <= anchor_s)
            .copied()
            .unwrap_or([anchor_s, anchor_s]);
        (a - t).max(t - b).max(0.0)
    };
    let mut used = vec![false; strides.len()];
    let mut pairs = Vec::new();
    for (j, p) in footfalls.windows(2).enumerate() {
        let (a, b) = (p[0].time_s, p[1].time_s);
        let best = strides
            .iter()
            .enumerate()
            .filter(|(k, s)| {
                !used[*k]
                    && from_stance(s[0], a) <= tolerance_s
                    && from_stance(s[1], b) <= tolerance_s
            })
            .min_by(|x, y| {
                let d = |s: &[f64; 3]| (s[0] - a).abs() + (s[1] - b).abs();
                d(x.1).total_cmp(&d(y.1))
            });
        if let Some((k, s)) = best {
            used[k] = true;
            let reference_m = horizontal(&p[0], &p[1]);
            pairs.push(PairedStride {
                reference: j + 1,
                stride: k + 1,
                reference_s: [a, b],
                stride_s: [s[0], s[1]],
                reference_m,
                estimated_m: s[2],
                error_m: s[2] - reference_m,
            });
        }
    }
    (tolerance_s, pairs)
}

/// The comparison of `strides` (start s, end s, horizontal m), whose ends lie in `stances`,
/// with `footfalls`.
pub fn compare_strides(
    strides: &[[f64; 3]],
    stances: &[[f64; 2]],
    footfalls: &[Footfall],
) -> Comparison {
    let (tolerance_s, matched) = pair_strides(strides, stances, footfalls);
    let paired_reference: Vec<usize> = matched.iter().map(|p| p.reference).collect();
    let paired_stride: Vec<usize> = matched.iter().map(|p| p.stride).collect();
    let missed: Vec<[f64; 2]> = footfalls
        .windows(2)
        .enumerate()
        .filter(|(j, _)| !paired_reference.contains(&(j + 1)))
        .map(|(_, p)| [p[0].time_s, p[1].time_s])
        .collect();
    let extra: Vec<[f64; 2]> = strides
        .iter()
        .enumerate()
        .filter(|(k, _)| !paired_stride.contains(&(k + 1)))
        .map(|(_, s)| [s[0], s[1]])
        .collect();
    let errors: Vec<f64> = matched.iter().map(|p| p.error_m).collect();
    let (bias_m, sd_m) = mean_sd(&errors);
    let mut warnings = Vec::new();
    let n_reference = footfalls.len() - 1;
    if 2 * matched.len() < n_reference {
        warnings.push(format!(
            "only {} of the {n_reference} reference strides pair with a stride of the \
             recording: are the footfalls in the recording's clock (its time column's, s)?",
            matched.len()
        ));
    }
    Comparison {
        schema: crate::schema::COMPARE,
        path: String::new(),
        method: Method::Spatial,
        sensitivity: 1.0,
        tolerance_s,
        reference_strides: n_reference,
        strides: strides.len(),
        missed,
        extra,
        mae_m: mean_abs(&errors),
        bias_m,
        sd_m,
        limits_of_agreement_m: bias_m.zip(sd_m).map(|(b, s)| [b - 1.96 * s, b + 1.96 * s]),
        matched,
        warnings,
    }
}

/// A recording's strides at `sensitivity` (3-D by `method`, as `stairs` reconstructs them)
/// against the footfalls of a reference.
pub fn compare_recording(
    recording: &Recording,
    footfalls: &[Footfall],
    options: &GaitOptions,
    sensitivity: f64,
    method: Method,
) -> Result<Comparison> {
    let report = climb_recording(recording, options, sensitivity, None, false, method)?;
    let strides: Vec<[f64; 3]> = report
        .spatial
        .strides
        .iter()
        .map(|s| [s.start_s, s.end_s, s.dx_m])
        .collect();
    let stances: Vec<[f64; 2]> = report
        .stance_intervals
        .iter()
        .map(|p| [p.start_s, p.end_s])
        .collect();
    let mut c = compare_strides(&strides, &stances, footfalls);
    c.path = report.path;
    c.method = method;
    c.sensitivity = sensitivity;
    c.warnings.extend(report.warnings);
    Ok(c)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn footfall(time_s: f64, x: f64) -> Footfall {
        Footfall {
            time_s,
            position_m: [x, 0.0, f64::NAN],
        }
    }

    /// Four reference strides of 1 s (τ = 0.3 s) and four of gaitcal's: the first two pair
    /// (errors −2 and +5 cm), the last two end 0.6 s from any footfall and are extra, and the
    /// reference's last two are missed. The statistics are the textbook's of (−0.02, 0.05).
    #[test]
    fn strides_pair_within_the_tolerance_and_the_rest_are_named() {
        let feet = [0.0, 1.0, 2.1, 3.0, 4.2]
            .iter()
            .enumerate()
            .map(|(i, &x)| footfall(i as f64, x))
            .collect::<Vec<_>>();
        let strides = [
            [0.1, 1.05, 0.98],
            [1.05, 2.2, 1.15],
            [2.2, 3.6, 1.5],
            [3.6, 4.1, 0.5],
        ];
        let c = compare_strides(&strides, &[], &feet);
        assert_eq!(c.tolerance_s, 0.3);
        let pairs: Vec<(usize, usize)> =
            c.matched.iter().map(|p| (p.reference, p.stride)).collect();
        assert_eq!(pairs, [(1, 1), (2, 2)]);
        assert!((c.matched[0].error_m + 0.02).abs() < 1e-12);
        assert!((c.matched[1].error_m - 0.05).abs() < 1e-12);
        assert_eq!(c.missed, [[2.0, 3.0], [3.0, 4.0]]);
        assert_eq!(c.extra, [[2.2, 3.6], [3.6, 4.1]]);
        assert!((c.mae_m.unwrap() - 0.035).abs() < 1e-12);
        assert!((c.bias_m.unwrap() - 0.015).abs() < 1e-12);
        let sd = (2.0 * 0.035_f64.powi(2)).sqrt();
        assert!((c.sd_m.unwrap() - sd).abs() < 1e-12);
        let [lo, hi] = c.limits_of_agreement_m.unwrap();
        assert!(
            (lo - (0.015 - 1.96 * sd)).abs() < 1e-12 && (hi - (0.015 + 1.96 * sd)).abs() < 1e-12
        );
        assert!(c.warnings.is_empty());
    }

    /// A stride that two reference strides could take goes to the nearer, and only once;
    /// footfalls in another clock pair with nothing, and the comparison says so.
    #[test]
    fn each_stride_pairs_once_and_a_shifted_clock_is_said() {
        let feet: Vec<Footfall> = (0..4).map(|i| footfall(i as f64, 1.2 * i as f64)).collect();
        let strides = [[0.2, 1.2, 1.1], [0.1, 1.1, 1.3], [1.1, 2.0, 1.2]];
        let c = compare_strides(&strides, &[], &feet);
        let pairs: Vec<(usize, usize)> =
            c.matched.iter().map(|p| (p.reference, p.stride)).collect();
        assert_eq!(pairs, [(1, 2), (2, 3)]);
        assert_eq!(c.extra, [[0.2, 1.2]]);
        assert_eq!(c.missed, [[2.0, 3.0]]);
        let late: Vec<Footfall> = feet
            .iter()
            .map(|f| footfall(f.time_s + 100.0, f.position_m[0]))
            .collect();
        let c = compare_strides(&strides, &[], &late);
        assert!(c.matched.is_empty() && c.mae_m.is_none() && c.limits_of_agreement_m.is_none());
        assert!(
            c.warnings[0].contains("only 0 of the 3 reference strides"),
            "{:?}",
            c.warnings
        );
    }

    /// A footfall in the stance a stride ends in pairs however far from its anchor: the last
    /// footfall of a trial that ends standing (at 6.0 s) with the stride that ends in that
    /// standing period (its anchor at 3.1 s, the stance 2.9–6.5 s); without the stance it is
    /// missed, and the stride extra.
    #[test]
    fn a_footfall_pairs_within_its_stance() {
        let feet = [
            footfall(0.0, 0.0),
            footfall(1.0, 1.2),
            footfall(2.0, 2.4),
            footfall(6.0, 3.6),
        ];
        let strides = [[0.05, 1.0, 1.21], [1.0, 2.05, 1.19], [2.05, 3.1, 1.18]];
        let stances = [[-0.2, 0.2], [0.8, 1.2], [1.8, 2.2], [2.9, 6.5]];
        let c = compare_strides(&strides, &stances, &feet);
        assert_eq!(c.matched.len(), 3, "{c:?}");
        assert!(c.missed.is_empty() && c.extra.is_empty());
        let c = compare_strides(&strides, &[], &feet);
        assert_eq!((c.matched.len(), c.missed.len(), c.extra.len()), (2, 1, 1));
    }

    /// Footfalls make one target a pair, which the targets reader reads back bit for bit.
    #[test]
    fn footfalls_make_the_targets_a_fit_reads() {
        let feet = [footfall(3.25, 0.0), footfall(4.5, 1.2), footfall(5.75, 2.5)];
        let t = targets_from_footfalls(&feet);
        assert_eq!(t.len(), 2);
        assert_eq!((t[1].start_s, t[1].end_s, t[1].dz_m), (4.5, 5.75, None));
        assert!((t[1].dx_m.unwrap() - 1.3).abs() < 1e-12);
        let text = targets_csv(&t);
        let back = crate::strides::parse_targets(text.as_bytes(), Path::new("t.csv")).unwrap();
        assert_eq!(back, t);
    }
}
