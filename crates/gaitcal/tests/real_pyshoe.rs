//! PyShoe's six VICON trials (`fixtures/real/pyshoe`, MIT): another IMU (a MicroStrain
//! 3DM-GX3-25), another lab, other gaits, read as recorded, with their jittered host time
//! stamps. The figures they print are docs/accuracy.md's (`cargo test -p gaitcal --release
//! --test real_pyshoe -- --nocapture`); the bounds are regression bounds on them.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use gaitcal::recording::{ColumnMap, Format, Recording, read_recording};
use gaitcal::strides::{
    Gait, GaitOptions, Horizontal, Method, ScaledAxes, WindowTarget, evaluate_targets,
    fit_recording,
};

const TRIALS: [&str; 6] = [
    "2017-11-22-11-22-03",
    "2017-11-22-11-26-46",
    "2017-11-22-11-28-39",
    "2017-11-22-11-30-14",
    "2017-11-22-11-40-44",
    "2017-11-22-11-48-35",
];

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/real/pyshoe")
}

fn recording(trial: &str) -> Recording {
    read_recording(
        &dir().join(format!("{trial}.csv")),
        &ColumnMap::of(Format::Pyshoe),
        None,
    )
    .unwrap()
}

/// (sample, VICON x, y) of every footfall.
fn footfalls(trial: &str) -> Vec<(usize, f64, f64)> {
    std::fs::read_to_string(dir().join(format!("{trial}_footfalls.csv")))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let c: Vec<&str> = l.split(',').collect();
            (
                c[0].parse().unwrap(),
                c[2].parse().unwrap(),
                c[3].parse().unwrap(),
            )
        })
        .collect()
}

/// One target per stride: consecutive footfalls, the VICON distance between them.
fn stride_targets(rec: &Recording, ff: &[(usize, f64, f64)]) -> Vec<WindowTarget> {
    ff.windows(2)
        .map(|w| WindowTarget {
            start_s: rec.time_s(w[0].0),
            end_s: rec.time_s(w[1].0),
            dx_m: Some((w[1].1 - w[0].1).hypot(w[1].2 - w[0].2)),
            dz_m: None,
            horizontal: Horizontal::Net,
        })
        .collect()
}

#[test]
fn jittered_time_stamps_are_read_as_a_regular_200_hz() {
    for trial in TRIALS {
        let rec = recording(trial);
        let tb = rec.time_base().unwrap();
        // The host stamps scatter (steps of 3–7 ms) about a regular 200 Hz.
        assert!(
            (rec.rate_hz() / 200.0 - 1.0).abs() < 1e-4,
            "{trial}: {}",
            rec.rate_hz()
        );
        assert!(
            tb.jitter_max_s > 3e-4 && tb.jitter_max_s < 2e-3,
            "{trial}: {tb:?}"
        );
    }
}

#[test]
fn footfalls_strides_and_the_fidgety_start() {
    let (mut errors, mut heights, mut missed, mut total) = (Vec::new(), Vec::new(), 0, 0);
    for trial in TRIALS {
        let rec = recording(trial);
        let gait = Gait::new(&rec, &GaitOptions::default()).unwrap();
        let ff = footfalls(trial);
        // A footfall is found when a stance lies within ±0.15 s of it (a target's anchor search).
        let tol = (0.15 * rec.rate_hz()).round() as usize;
        missed += ff
            .iter()
            .filter(|(s, _, _)| {
                !gait
                    .stances()
                    .iter()
                    .any(|p| p.start <= s + tol && s.saturating_sub(tol) < p.end)
            })
            .count();
        total += ff.len();
        // One stance per footfall: a stance that SHOE splits where the foot settles is joined
        // (no swing between its pieces); before, three trials had one or two "strides" of a few
        // millimetres in 0.1-0.5 s (25, 27, 30, 37, 37, 16 stances).
        let near = |p: &gaitcal::segment::StillPeriod| {
            ff.iter()
                .filter(|(s, _, _)| p.start <= s + tol && s.saturating_sub(tol) < p.end)
                .count()
        };
        assert_eq!(gait.stances().len(), ff.len(), "{trial}");
        assert!(gait.stances().iter().all(|p| near(p) == 1), "{trial}");
        let r = evaluate_targets(&gait, &stride_targets(&rec, &ff), Method::Spatial, 1.0).unwrap();
        let e: Vec<f64> = r.iter().map(|t| t.error_dx_m.unwrap()).collect();
        eprintln!(
            "{trial}: stride MAE {:.2} cm at S = 1; warnings {:?}",
            mean_abs(&e).unwrap() * 100.0,
            gait.warnings()
        );
        // The 0.8 s start of this trial fidgets: it must not set the offset, and says so.
        // The check reads the standing periods, which read g within 0.1 % (the stances' middle
        // halves of the fast walk read +1.6 %, a false warning).
        let check = gait.gravity_check();
        assert!(
            check.warning.is_none() && check.error_pct.abs() < 0.2,
            "{trial}: {check:?}"
        );
        assert_eq!(
            check.read_from,
            gaitcal::strides::RestSamples::StandingPeriods
        );
        // The paper's first-stance offset: 5.66 cm there.
        if trial == "2017-11-22-11-40-44" {
            assert!(
                gait.warnings().iter().any(|w| w.contains("not still")),
                "{trial}"
            );
            assert!(mean_abs(&e).unwrap() < 0.03, "{trial}");
        }
        errors.extend(e);
        heights.extend(r.iter().map(|t| t.dz_m));
    }
    let mae = mean_abs(&errors).unwrap();
    let level = mean_abs(&heights).unwrap();
    eprintln!(
        "pooled: {} strides, MAE {:.2} cm, mean |dz| {:.2} cm; {missed} of {total} footfalls missed",
        errors.len(),
        mae * 100.0,
        level * 100.0
    );
    // 2.59 cm (2.58 with the split stances, 2.71 with the offset's windows of least |ω| and the pauses in turns taken as
    // still, 2.91 with the paper's first-stance offset, 2.79 with the impact step at the single
    // largest |f|; PyShoe's own EKF: 2.68 cm); SHOE finds every footfall of 167 (with stances of
    // 0.06 s it missed one of the fast walk), the gyro detector misses seven (below).
    assert!(mae < 0.0265, "{mae}");
    assert_eq!(missed, 0);
    // The floor is flat: 1.63 cm (3.61 with the step at the single largest |f|, which put it at
    // the push-off in about half the strides).
    assert!(level < 0.02, "{level}");
}

#[test]
fn a_known_gyroscope_scale_is_recovered_from_the_vicon_strides() {
    let options = GaitOptions {
        scaled_axes: ScaledAxes::All,
        ..GaitOptions::default()
    };
    let mut fits = Vec::new();
    for trial in TRIALS {
        let rec = recording(trial);
        let targets = stride_targets(&rec, &footfalls(trial));
        let s = |r: &Recording| {
            let gait = Gait::new(r, &options).unwrap();
            fit_recording(&gait, &targets, Method::Spatial, (0.5, 2.0))
                .unwrap()
                .sensitivity
        };
        let base = s(&rec);
        fits.push(base);
        for k in [0.93, 1.06] {
            let ratio = s(&rec.with_gyro_scaled([k; 3])) / base;
            eprintln!("{trial}: S {base:.4}; ×{k}: ratio {ratio:.4}");
            // Within 1 % on every trial (the gyro detector, missing 7 of the fast walk's 36
            // footfalls, is 1.5 % off there at ×1.06: docs/accuracy.md).
            assert!((ratio / k - 1.0).abs() < 0.01, "{trial} ×{k}: {ratio}");
        }
    }
    // One IMU, one sensitivity: the six fits agree (SD 0.021). With the pauses of the side-step
    // trial taken as still (before), its offset was 2 deg/s off, its S 0.872 and the SD 0.036.
    let (m, sd) = mean_sd(&fits);
    let (m, sd) = (m.unwrap(), sd.unwrap());
    eprintln!("S over the six trials: {m:.4} ± {sd:.4}");
    assert!(sd < 0.025, "{fits:?}");
}

/// In-use calibration on trials the IMU has not been calibrated on: each trial's strides at
/// the mean S of the other five trials' stride fits (`--axes all`), against the recorded
/// sensitivity. One IMU has one sensitivity, so what five trials find must serve the sixth.
#[test]
fn the_sensitivity_of_five_trials_calibrates_the_sixth() {
    let options = GaitOptions {
        scaled_axes: ScaledAxes::All,
        ..GaitOptions::default()
    };
    let prepared: Vec<(Gait, Vec<WindowTarget>)> = TRIALS
        .iter()
        .map(|trial| {
            let rec = recording(trial);
            let targets = stride_targets(&rec, &footfalls(trial));
            (Gait::new(&rec, &options).unwrap(), targets)
        })
        .collect();
    let fitted: Vec<f64> = prepared
        .iter()
        .map(|(g, t)| {
            fit_recording(g, t, Method::Spatial, (0.5, 2.0))
                .unwrap()
                .sensitivity
        })
        .collect();
    let errors_at = |k: usize, s: f64| -> Vec<f64> {
        let (g, t) = &prepared[k];
        evaluate_targets(g, t, Method::Spatial, s)
            .unwrap()
            .iter()
            .map(|r| r.error_dx_m.unwrap())
            .collect()
    };
    let (mut recorded, mut calibrated) = (Vec::new(), Vec::new());
    for (k, trial) in TRIALS.iter().enumerate() {
        let others: Vec<f64> = (0..TRIALS.len())
            .filter(|&j| j != k)
            .map(|j| fitted[j])
            .collect();
        let s = mean_sd(&others).0.unwrap();
        let (before, after) = (errors_at(k, 1.0), errors_at(k, s));
        eprintln!(
            "{trial}: S of the other five {s:.4}; stride MAE {:.2} cm at S = 1, {:.2} cm at it \
             (bias {:.2} -> {:.2} cm)",
            mean_abs(&before).unwrap() * 100.0,
            mean_abs(&after).unwrap() * 100.0,
            mean_sd(&before).0.unwrap() * 100.0,
            mean_sd(&after).0.unwrap() * 100.0,
        );
        recorded.extend(before);
        calibrated.extend(after);
    }
    let (before, after) = (mean_abs(&recorded).unwrap(), mean_abs(&calibrated).unwrap());
    eprintln!(
        "pooled: {:.2} cm at the recorded sensitivity, {:.2} cm calibrated on the other trials",
        before * 100.0,
        after * 100.0
    );
    assert!(after < 0.7 * before, "{after} vs {before}");
}

/// An offset added to the gyroscope is found in full: the still windows are chosen about each
/// standing period's own median, which the offset moves with the samples. (With the windows of
/// least |ω|, the choice before, 0.7 deg/s added came back as 0.28–0.75 deg/s.)
#[test]
fn an_added_gyroscope_offset_is_found_in_full() {
    let added_dps: [f64; 3] = [0.7, -0.4, 0.25];
    for trial in TRIALS {
        let rec = recording(trial);
        let offset_dps = |r: &Recording| {
            let gait = Gait::new(r, &GaitOptions::default()).unwrap();
            gait.gyro_offset_radps().map(f64::to_degrees)
        };
        let shifted = Recording::new(
            trial,
            rec.rate_hz(),
            [0, 1, 2].map(|k| {
                let o = added_dps[k].to_radians();
                rec.gyro()[k].iter().map(|v| v + o).collect()
            }),
            rec.acc().clone(),
        )
        .unwrap();
        let (before, after) = (offset_dps(&rec), offset_dps(&shifted));
        for k in 0..3 {
            let found = after[k] - before[k];
            assert!(
                (found - added_dps[k]).abs() < 0.005,
                "{trial}, axis {k}: {found} deg/s of {}",
                added_dps[k]
            );
        }
    }
}

/// A gyroscope read in the wrong unit (rad/s taken for deg/s, 57 times too slow) still gives
/// stances and strides, all wrong: the recording is said to turn too slowly for a walk. The
/// shared recordings, read right, peak at hundreds of deg/s and are not.
#[test]
fn a_gyroscope_too_slow_for_a_walk_is_warned_about() {
    let warned = |r: &Recording| {
        Gait::new(r, &GaitOptions::default())
            .unwrap()
            .warnings()
            .iter()
            .any(|w| w.contains("never turns faster than"))
    };
    for trial in TRIALS {
        let rec = recording(trial);
        assert!(!warned(&rec), "{trial}");
        let misread = Recording::new(
            trial,
            rec.rate_hz(),
            rec.gyro()
                .clone()
                .map(|c| c.iter().map(|v| v.to_radians()).collect()),
            rec.acc().clone(),
        )
        .unwrap();
        assert!(warned(&misread), "{trial}");
    }
}

/// An IMU mounted a quarter turn about its z axis (its pitch axis read as x): the 3-D strides
/// are the same to rounding, for nothing in them depends on how the sensor sits on the foot;
/// but the sagittal strides and `--axes pitch` take y as the pitch axis, and the recording says
/// so (but for the side-steps, which pitch no more than they roll). The trials as recorded,
/// side-steps included, are not warned about, nor is the turned one when all three axes are
/// scaled.
#[test]
fn an_imu_whose_pitch_axis_is_not_y_is_warned_about_and_its_3d_strides_do_not_change() {
    let warned = |r: &Recording, scaled_axes| {
        let gait = Gait::new(
            r,
            &GaitOptions {
                scaled_axes,
                ..GaitOptions::default()
            },
        )
        .unwrap();
        let said = gait
            .warnings()
            .iter()
            .any(|w| w.contains("turns most about its x axis"));
        (said, gait.reconstruct(1.0).unwrap())
    };
    for trial in TRIALS {
        let rec = recording(trial);
        // (x, y, z) -> (-y, x, z): the foot's pitch (y) is now the sensor's x.
        let turn = |v: &[Vec<f64>; 3]| {
            [
                v[1].iter().map(|a| -a).collect(),
                v[0].clone(),
                v[2].clone(),
            ]
        };
        let turned =
            Recording::new(trial, rec.rate_hz(), turn(rec.gyro()), turn(rec.acc())).unwrap();
        let (said, as_recorded) = warned(&rec, ScaledAxes::Pitch);
        assert!(!said, "{trial}");
        let (said, mounted) = warned(&turned, ScaledAxes::Pitch);
        // Side-steps turn about all three axes alike (48, 48, 47 deg/s RMS): nothing to see.
        assert_eq!(said, trial != "2017-11-22-11-28-39", "{trial}");
        assert!(!warned(&turned, ScaledAxes::All).0, "{trial}");
        assert_eq!(as_recorded.strides.len(), mounted.strides.len(), "{trial}");
        for (a, b) in as_recorded.strides.iter().zip(&mounted.strides) {
            let (a, b) = (a.spatial, b.spatial);
            assert!(
                (a.horizontal_m - b.horizontal_m).abs() < 1e-9,
                "{trial}: {a:?} {b:?}"
            );
            assert!((a.dz_m - b.dz_m).abs() < 1e-9, "{trial}: {a:?} {b:?}");
        }
    }
}

/// A gyroscope whose range is smaller than the foot's swing clips: ±250 deg/s (a common
/// wearable's range) flattens every pitch peak of these walks, and the recording says so on
/// that axis. As recorded, and quantized to 1 deg/s (a coarse sensor, whose peaks repeat a
/// value for a few samples), nothing clips.
#[test]
fn a_gyroscope_that_clips_is_warned_about_and_a_coarse_one_is_not() {
    let clipping = |r: &Recording| -> Vec<String> {
        Gait::new(r, &GaitOptions::default())
            .unwrap()
            .warnings()
            .iter()
            .filter(|w| w.contains("clips at the end of its range"))
            .cloned()
            .collect()
    };
    let with_gyro = |rec: &Recording, f: &dyn Fn(f64) -> f64| {
        let gyro = rec.gyro().clone().map(|c| c.into_iter().map(f).collect());
        Recording::new("changed", rec.rate_hz(), gyro, rec.acc().clone()).unwrap()
    };
    let range = 250.0_f64.to_radians();
    let lsb = 1.0_f64.to_radians();
    for trial in TRIALS {
        let rec = recording(trial);
        assert!(clipping(&rec).is_empty(), "{trial}: {:?}", clipping(&rec));
        let coarse = with_gyro(&rec, &|v| (v / lsb).round() * lsb);
        assert!(
            clipping(&coarse).is_empty(),
            "{trial}: {:?}",
            clipping(&coarse)
        );
        let clipped = clipping(&with_gyro(&rec, &|v| v.clamp(-range, range)));
        // Every axis whose swings go 20 % past the range, and none that stays within it (the
        // side-steps pitch at 243 deg/s at most, and roll at 459); a peak just past the range
        // (257 deg/s) flattens a sample or two, which is not said.
        for (name, axis) in ["x", "y", "z"].iter().zip(rec.gyro()) {
            let peak = axis.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let said = clipped
                .iter()
                .any(|w| w.contains(&format!("gyroscope {name} reads ±250.0 deg/s in ")));
            if peak > 1.2 * range {
                assert!(said, "{trial} {name}: {clipped:?}");
            } else if peak < range {
                assert!(!said, "{trial} {name}: {clipped:?}");
            }
        }
    }
}

/// The gyroscope detector's fixed test (`--detector gyro`) misses 7 of the 167 footfalls, all
/// in the fast walk, whose short stances are not quite still; the gait's rhythm finds three of
/// them (the others sit in gaps shorter than 1.25 stride periods), SHOE's test finds all.
#[test]
fn the_gyro_detector_misses_the_footfalls_of_the_fast_walk() {
    let (without, with) = (gyro_detector_misses(false), gyro_detector_misses(true));
    eprintln!("gyro detector: {without} of 167 footfalls missed, {with} with the rhythm");
    assert!(without >= 5 && with < without, "{without} {with}");
}

fn gyro_detector_misses(rhythm: bool) -> usize {
    let options = GaitOptions {
        stance: gaitcal::strides::StanceConfig {
            rhythm,
            ..gaitcal::strides::StanceConfig::GYRO
        },
        ..GaitOptions::default()
    };
    let mut missed = 0;
    for trial in TRIALS {
        let rec = recording(trial);
        let gait = Gait::new(&rec, &options).unwrap();
        let tol = (0.15 * rec.rate_hz()).round() as usize;
        missed += footfalls(trial)
            .iter()
            .filter(|(s, _, _)| {
                !gait
                    .stances()
                    .iter()
                    .any(|p| p.start <= s + tol && s.saturating_sub(tol) < p.end)
            })
            .count();
    }
    missed
}

/// Targets that overlap share strides: adding every two-stride window to the one-stride
/// targets adds no independent evidence, and the interval must not narrow as if it did
/// (counted as independent, the 21 extra rows narrowed it by about √(43/22), to 0.72). It
/// narrows a little (to 0.81 of the singles' width): a pair's error is less than its two
/// strides' errors added, for the anchor between them moves length from one to the other.
#[test]
fn overlapping_targets_do_not_narrow_the_interval() {
    let trial = TRIALS[0];
    let rec = recording(trial);
    let ff = footfalls(trial);
    let gait = Gait::new(&rec, &GaitOptions::default()).unwrap();
    let singles = stride_targets(&rec, &ff);
    let mut both = singles.clone();
    both.extend(ff.windows(3).map(|w| WindowTarget {
        start_s: rec.time_s(w[0].0),
        end_s: rec.time_s(w[2].0),
        dx_m: Some((w[2].1 - w[0].1).hypot(w[2].2 - w[0].2)),
        dz_m: None,
        horizontal: Horizontal::Net,
    }));
    let one = fit_recording(&gait, &singles, Method::Spatial, (0.8, 1.2)).unwrap();
    let two = fit_recording(&gait, &both, Method::Spatial, (0.8, 1.2)).unwrap();
    assert_eq!(
        (one.independent_stretches, one.independent_components),
        (22, 22)
    );
    assert_eq!(
        (two.independent_stretches, two.independent_components),
        (22, 22)
    );
    let width = |f: &gaitcal::strides::RecordingFit| {
        let [lo, hi] = f.sensitivity_ci95.unwrap();
        hi - lo
    };
    println!(
        "CI width: singles {:.4}, with the overlapping pairs {:.4}",
        width(&one),
        width(&two)
    );
    assert!(
        width(&two) > 0.77 * width(&one),
        "{} vs {}",
        width(&two),
        width(&one)
    );
}

/// The mean absolute value (the test's own, apart from the crate's).
fn mean_abs(x: &[f64]) -> Option<f64> {
    (!x.is_empty()).then(|| x.iter().map(|v| v.abs()).sum::<f64>() / x.len() as f64)
}

/// The mean and the sample SD (n − 1).
fn mean_sd(x: &[f64]) -> (Option<f64>, Option<f64>) {
    if x.is_empty() {
        return (None, None);
    }
    let m = x.iter().sum::<f64>() / x.len() as f64;
    let sd = (x.len() > 1)
        .then(|| (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / (x.len() - 1) as f64).sqrt());
    (Some(m), sd)
}
