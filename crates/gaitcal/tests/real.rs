//! The real recordings of `fixtures/real` (gaitmap, imucal; MIT): stairs, a level walk with
//! motion capture, and a lab calibration session. The figures they print are docs/accuracy.md's
//! (`cargo test -p gaitcal --test real -- --nocapture`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::PathBuf;

use gaitcal::lab::{calibrate_turn_window, read_sections};
use gaitcal::recording::{ColumnMap, Foot, Format, Recording, read_recording};
use gaitcal::strides::{
    Gait, GaitOptions, Horizontal, Method, ScaledAxes, WindowTarget, fit_recording, read_targets,
    whole_recording_target,
};

const CLIMB_M: f64 = 4.205;

fn real(p: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/real")
        .join(p)
}

fn stairs(foot: Foot) -> Recording {
    read_recording(
        &real("gaitmap/stair_up_instep.csv"),
        &ColumnMap::of(Format::Gaitmap(foot)),
        None,
    )
    .unwrap()
}

fn walk(foot: Foot) -> Recording {
    read_recording(
        &real("gaitmap/level_walk_lateral.csv"),
        &ColumnMap::of(Format::Gaitmap(foot)),
        Some(204.8),
    )
    .unwrap()
}

fn walk_targets(foot: &str) -> Vec<WindowTarget> {
    read_targets(&real(&format!("gaitmap/level_walk_targets_{foot}.csv"))).unwrap()
}

/// Each level-walk stride's height change from the motion capture (the targets file's
/// `dz_mocap_m` column), as height-only targets.
fn walk_heights(foot: &str) -> Vec<WindowTarget> {
    let text =
        std::fs::read_to_string(real(&format!("gaitmap/level_walk_targets_{foot}.csv"))).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("start_s"))
        .map(|l| {
            let c: Vec<f64> = l.split(',').take(4).map(|v| v.parse().unwrap()).collect();
            WindowTarget {
                start_s: c[0],
                end_s: c[1],
                dx_m: None,
                dz_m: Some(c[3]),
                horizontal: Horizontal::Net,
            }
        })
        .collect()
}

/// The climb and the climbing strides (two risers each) of one reconstruction.
fn climb(g: &Gait) -> (f64, f64, f64, Vec<f64>) {
    let r = g.reconstruct(1.0).unwrap();
    let climbing: Vec<f64> = r
        .strides
        .iter()
        .map(|s| s.spatial.dz_m)
        .filter(|dz| *dz > 0.2)
        .collect();
    let mean = climbing.iter().sum::<f64>() / climbing.len() as f64;
    (r.spatial.vertical_m, r.sagittal.vertical_m, mean, climbing)
}

#[test]
fn left_foot_climb_in_3d_and_its_29_cm_strides() {
    let g = Gait::new(&stairs(Foot::Left), &GaitOptions::default()).unwrap();
    assert!(
        g.gravity_check().warning.is_none(),
        "the left accelerometer is fine"
    );
    let (v3, v2, mean, climbing) = climb(&g);
    let ramp_only = GaitOptions {
        impact_step: false,
        ..GaitOptions::default()
    };
    let (v3_ramp, _, mean_ramp, _) = climb(&Gait::new(&stairs(Foot::Left), &ramp_only).unwrap());
    let no_tilt = GaitOptions {
        tilt_correction: false,
        ..GaitOptions::default()
    };
    let (v3_no_tilt, _, _, _) = climb(&Gait::new(&stairs(Foot::Left), &no_tilt).unwrap());
    let err = |v: f64| (v / CLIMB_M - 1.0) * 100.0;
    eprintln!(
        "stairs left: 3-D climb {v3:.3} m ({:+.1} %), 2-D {v2:.3} m ({:+.1} %); ramp only: 3-D {v3_ramp:.3} m ({:+.1} %); no tilt correction: {v3_no_tilt:.3} m ({:+.1} %)",
        err(v3),
        err(v2),
        err(v3_ramp),
        err(v3_no_tilt),
    );
    eprintln!(
        "stairs left: {} climbing strides, dz {mean:.3} m on average (ramp only {mean_ramp:.3}): {:?}",
        climbing.len(),
        climbing
            .iter()
            .map(|v| (v * 1000.0).round() / 1000.0)
            .collect::<Vec<_>>()
    );
    // The default is within 3 % (+0.1 %; +4.2 % with the gyro detector, whose stances are
    // their own rests: docs/accuracy.md, "Stance detection"), and so are the ramp alone and the
    // impact step without the tilt correction (two flights' errors cancelling).
    assert!(err(v3_ramp).abs() < 3.0, "{v3_ramp}");
    assert!(err(v3_no_tilt).abs() < 3.0, "{v3_no_tilt}");
    assert!(
        err(v3).abs() < 3.0 && err(v3).abs() < err(v2).abs(),
        "{v3} {v2}"
    );
    assert!(
        climbing.len() >= 12 && (mean - 0.29).abs() < 0.01 && (mean_ramp - 0.29).abs() < 0.01,
        "{mean} {mean_ramp}"
    );
}

/// A stair descent from the climb played backwards: ω(t) → −ω(T − t), f(t) → f(T − t) is the
/// same path walked from its end to its start, top to bottom (the impacts then come before each
/// swing instead of after it). Both feet descend 4.205 m within 3 % with the defaults, and the
/// total drop, as a target, gives S within 2 % of the recorded sensitivity, as the climb does.
#[test]
fn the_climb_played_backwards_is_a_descent_of_the_same_height() {
    for foot in [Foot::Left, Foot::Right] {
        let up = stairs(foot);
        let reversed = |c: &[Vec<f64>; 3], sign: f64| {
            [0, 1, 2].map(|k| c[k].iter().rev().map(|v| sign * v).collect())
        };
        let down = Recording::new(
            "stairs played backwards",
            up.rate_hz(),
            reversed(up.gyro(), -1.0),
            reversed(up.acc(), 1.0),
        )
        .unwrap();
        let descent = Gait::new(&down, &GaitOptions::default()).unwrap();
        let drop = descent.reconstruct(1.0).unwrap().spatial.vertical_m;
        let options = GaitOptions {
            scaled_axes: ScaledAxes::All,
            ..GaitOptions::default()
        };
        let s = |r: &Recording, rise: f64| {
            let g = Gait::new(r, &options).unwrap();
            let target = whole_recording_target(&g, None, Some(rise));
            fit_recording(&g, &[target], Method::Spatial, (0.8, 1.25))
                .unwrap()
                .sensitivity
        };
        let (s_up, s_down) = (s(&up, CLIMB_M), s(&down, -CLIMB_M));
        eprintln!(
            "stairs {foot:?} played backwards: {drop:.3} m ({:+.1} % of the drop); S {s_down:.4} (climb {s_up:.4})",
            (-drop / CLIMB_M - 1.0) * 100.0
        );
        assert!((-drop / CLIMB_M - 1.0).abs() < 0.03, "{foot:?}: {drop}");
        assert!(
            (s_down - 1.0).abs() < 0.02 && (s_up - 1.0).abs() < 0.02,
            "{foot:?}: {s_down} {s_up}"
        );
    }
}

/// Stride by stride against two risers (0.29 m): the impact step keeps both feet's climbing
/// strides within 1 cm RMS (with a vertical ramp fitted to the rests as well, 2.5 and 1.7 cm);
/// the ramp alone leaves the right foot's 9 cm off.
#[test]
fn climbing_strides_against_two_risers_both_feet() {
    let rms = |foot: Foot, impact_step: bool| {
        let options = GaitOptions {
            impact_step,
            ..GaitOptions::default()
        };
        let (_, _, _, climbing) = climb(&Gait::new(&stairs(foot), &options).unwrap());
        let ss = climbing.iter().map(|dz| (dz - 0.29).powi(2)).sum::<f64>();
        (ss / climbing.len() as f64).sqrt()
    };
    let (left, right) = (rms(Foot::Left, true), rms(Foot::Right, true));
    let (left_ramp, right_ramp) = (rms(Foot::Left, false), rms(Foot::Right, false));
    eprintln!(
        "stairs, climbing strides vs 0.29 m, RMS: left {:.1} cm (ramp {:.1}), right {:.1} cm (ramp {:.1})",
        left * 100.0,
        left_ramp * 100.0,
        right * 100.0,
        right_ramp * 100.0
    );
    assert!(left < 0.01 && right < 0.01, "{left} {right}");
    assert!(right_ramp > 0.05, "{right_ramp}");
}

#[test]
fn right_foot_gravity_warning_fires_and_the_correction_is_reported() {
    let rec = stairs(Foot::Right);
    let g = Gait::new(&rec, &GaitOptions::default()).unwrap();
    let check = g.gravity_check();
    assert!(
        check.error_pct < -1.0 && check.warning.is_some(),
        "{check:?}"
    );
    let before = g.reconstruct(1.0).unwrap().spatial.vertical_m;
    let c = g.accel_correction();
    let corrected = rec.with_acc_corrected(c.offset_mps2, c.gain);
    let g2 = Gait::new(&corrected, &GaitOptions::default()).unwrap();
    let after = g2.reconstruct(1.0).unwrap().spatial.vertical_m;
    let ramp_only = GaitOptions {
        impact_step: false,
        ..GaitOptions::default()
    };
    let ramp = |r: &Recording| {
        let v = Gait::new(r, &ramp_only)
            .unwrap()
            .reconstruct(1.0)
            .unwrap()
            .spatial
            .vertical_m;
        format!("{v:.3} m ({:+.1} %)", (v / CLIMB_M - 1.0) * 100.0)
    };
    eprintln!(
        "stairs right, ramp only: climb {} → {} after the correction",
        ramp(&rec),
        ramp(&corrected)
    );
    eprintln!(
        "stairs right: stance |f| median {:.3} m/s² ({:+.1} %); correction {} offset {:.3?} m/s² (condition {:.1e}); climb {:.3} m ({:+.1} %) → {:.3} m ({:+.1} %)",
        check.median_mps2,
        check.error_pct,
        c.model,
        c.offset_mps2,
        c.condition,
        before,
        (before / CLIMB_M - 1.0) * 100.0,
        after,
        (after / CLIMB_M - 1.0) * 100.0
    );
    // The stance postures of a staircase span a few degrees: only the error along gravity is
    // identified, taken as an offset; it brings |f| in stance to g₀ and shrinks the climb's error.
    assert_eq!(c.model, gaitcal::strides::AccModel::Offset);
    assert!(
        (after / CLIMB_M - 1.0).abs() < (before / CLIMB_M - 1.0).abs(),
        "{before} → {after}"
    );
    assert!(
        (g2.gravity_check().error_pct).abs() < 0.5,
        "{:?}",
        g2.gravity_check()
    );
}

/// The check reads the foot-flat middle of each stance, so its figure is the accelerometer's
/// and not the detector's: over thresholds of 15–50 deg/s the whole stances' median moves by
/// 0.1 m/s² on the left foot (as far as +0.8 % from g). It agrees with the stance gravity that
/// the data set's README gives (9.76 m/s² left, 9.47 right).
#[test]
fn stance_gravity_is_the_accelerometers_not_the_detectors() {
    for (foot, readme) in [(Foot::Left, 9.76), (Foot::Right, 9.47)] {
        let rec = stairs(foot);
        let medians: Vec<f64> = [15.0, 20.0, 30.0, 40.0, 50.0]
            .iter()
            .map(|&gyro_dps| {
                // The gyro detector, whose stances move with the threshold.
                let options = GaitOptions {
                    stance: gaitcal::strides::StanceConfig {
                        gyro_dps,
                        ..gaitcal::strides::StanceConfig::GYRO
                    },
                    ..GaitOptions::default()
                };
                Gait::new(&rec, &options)
                    .unwrap()
                    .gravity_check()
                    .median_mps2
            })
            .collect();
        let spread = medians.iter().copied().fold(f64::MIN, f64::max)
            - medians.iter().copied().fold(f64::MAX, f64::min);
        eprintln!("stairs {foot:?}: stance |f| median over 15–50 deg/s {medians:.3?} m/s²");
        assert!(spread < 0.04, "{medians:?}");
        assert!(
            medians.iter().all(|m| (m - readme).abs() < 0.05),
            "{medians:?}"
        );
    }
}

#[test]
fn level_walk_stride_lengths_against_motion_capture() {
    for (foot, name) in [(Foot::Left, "left"), (Foot::Right, "right")] {
        let targets = walk_targets(name);
        for method in [Method::Spatial, Method::Sagittal] {
            let g = Gait::new(&walk(foot), &GaitOptions::default()).unwrap();
            // A bracket of one point: the stride lengths at the recorded sensitivity, S = 1.
            let r = fit_recording(&g, &targets, method, (1.0 - 1e-9, 1.0 + 1e-9)).unwrap();
            let straight: Vec<f64> = r
                .targets
                .iter()
                .filter(|t| t.target.dx_m.unwrap() > 1.0)
                .filter_map(|t| t.error_dx_m)
                .collect();
            let mae_straight =
                straight.iter().map(|e| e.abs()).sum::<f64>() / straight.len() as f64;
            eprintln!(
                "level walk {name} {method:?}: {} strides, error {:+.1} ± {:.1} cm, MAE {:.1} cm ({:.1} cm over the {} straight strides)",
                r.targets.len(),
                r.error_dx_mean_m.unwrap() * 100.0,
                r.error_dx_sd_m.unwrap() * 100.0,
                r.error_dx_mae_m.unwrap() * 100.0,
                mae_straight * 100.0,
                straight.len()
            );
            if method == Method::Spatial {
                // The 3 cm, over all strides (the turn included).
                let mae = r.error_dx_mae_m.unwrap();
                assert!(
                    mae <= 0.03 && mae_straight <= 0.03,
                    "{name}: {mae} {mae_straight}"
                );
            }
        }
    }
}

/// Scale a real gyroscope by a known factor: the in-use fit on the scaled recording, divided by
/// the fit on the original, must give the factor back within 1 %.
#[test]
fn a_known_gyroscope_scale_is_recovered_within_1_percent() {
    let all = GaitOptions {
        scaled_axes: ScaledAxes::All,
        ..GaitOptions::default()
    };
    // The staircase's total rise.
    let rec = stairs(Foot::Left);
    let ratio = |rec: &Recording,
                 factor: f64,
                 targets: &dyn Fn(&Gait) -> Vec<WindowTarget>,
                 method: Method| {
        let g0 = Gait::new(rec, &all).unwrap();
        let g1 = Gait::new(&rec.with_gyro_scaled([factor; 3]), &all).unwrap();
        let f0 = fit_recording(&g0, &targets(&g0), method, (0.7, 1.4)).unwrap();
        let f1 = fit_recording(&g1, &targets(&g1), method, (0.7, 1.4)).unwrap();
        (
            f0.sensitivity,
            f1.sensitivity,
            f1.sensitivity / f0.sensitivity,
            f0.converged && f1.converged,
        )
    };
    let rise = |g: &Gait| vec![whole_recording_target(g, None, Some(CLIMB_M))];
    for factor in [0.93, 1.06] {
        let (s0, s1, r, ok) = ratio(&rec, factor, &rise, Method::Spatial);
        eprintln!(
            "stairs left, total rise, 3-D: S {s0:.4} → scaled ×{factor}: {s1:.4}, ratio {r:.4}"
        );
        assert!(ok && (r / factor - 1.0).abs() < 0.01, "{r}");
    }
    // The motion-capture stride lengths of the level walk.
    let w = walk(Foot::Left);
    let strides = |_: &Gait| walk_targets("left");
    // They carry little information on S: the interval is wide, and must hold the recorded
    // sensitivity of a calibrated sensor.
    let fit = fit_recording(
        &Gait::new(&w, &all).unwrap(),
        &walk_targets("left"),
        Method::Spatial,
        (0.7, 1.4),
    )
    .unwrap();
    let [lo, hi] = fit.sensitivity_ci95.unwrap();
    eprintln!(
        "level walk left, mocap strides, 3-D: S {:.4}, SE {:.4}, 95 % CI {lo:.4}–{hi:.4}",
        fit.sensitivity,
        fit.sensitivity_se.unwrap()
    );
    assert!(lo < 1.0 && 1.0 < hi && hi - lo < 0.3, "{lo}–{hi}");
    for factor in [0.93, 1.06] {
        let (s0, s1, r, ok) = ratio(&w, factor, &strides, Method::Spatial);
        eprintln!(
            "level walk left, mocap strides, 3-D: S {s0:.4} → scaled ×{factor}: {s1:.4}, ratio {r:.4}"
        );
        assert!(ok && (r / factor - 1.0).abs() < 0.01, "{r}");
    }
    // The height-only objective on the same walk: each stride's mocap height change (±3 mm).
    let heights = walk_heights("left");
    let g0 = Gait::new(&w, &all).unwrap();
    let g1 = Gait::new(&w.with_gyro_scaled([0.93; 3]), &all).unwrap();
    let h0 = fit_recording(&g0, &heights, Method::Spatial, (0.7, 1.4)).unwrap();
    let h1 = fit_recording(&g1, &heights, Method::Spatial, (0.7, 1.4)).unwrap();
    eprintln!(
        "level walk left, height only (mocap dz), 3-D: S {:.4} ({}), scaled ×0.93: {:.4} ({}), ratio {:.4}; slope {:.3} m/unit; warnings {:?}",
        h0.sensitivity,
        h0.status,
        h1.sensitivity,
        h1.status,
        h1.sensitivity / h0.sensitivity,
        h0.slope_m_per_unit,
        h0.warnings
    );
    let r = h1.sensitivity / h0.sensitivity;
    assert!(
        h0.converged && h1.converged && (r / 0.93 - 1.0).abs() < 0.01,
        "{r}"
    );
}

/// The level strides' heights against the motion capture (±3 mm), at the recorded
/// sensitivity: the impact step's vertical (a step, gravity from the stances) against the ramp.
#[test]
fn level_walk_stride_heights_against_motion_capture() {
    for (foot, name) in [(Foot::Left, "left"), (Foot::Right, "right")] {
        let sd = |impact_step: bool| {
            let options = GaitOptions {
                impact_step,
                ..GaitOptions::default()
            };
            let g = Gait::new(&walk(foot), &options).unwrap();
            let r = fit_recording(
                &g,
                &walk_heights(name),
                Method::Spatial,
                (1.0 - 1e-9, 1.0 + 1e-9),
            )
            .unwrap();
            r.error_dz_sd_m.unwrap()
        };
        let (step, ramp) = (sd(true), sd(false));
        eprintln!(
            "level walk {name}, stride heights vs mocap: SD {:.1} cm (ramp {:.1} cm)",
            step * 100.0,
            ramp * 100.0
        );
        assert!(step < 0.035 && ramp > 0.06, "{step} {ramp}");
    }
}

#[test]
fn imucal_turns_give_the_sensitivity_per_axis() {
    let rec = read_recording(
        &real("imucal/ferraris_session.csv"),
        &ColumnMap::of(Format::Imucal),
        Some(102.4),
    )
    .unwrap();
    let sections = read_sections(&real("imucal/ferraris_sections.json")).unwrap();
    let still: Vec<_> = sections
        .iter()
        .filter(|(n, _)| !n.ends_with("_rot"))
        .map(|(_, r)| r.clone())
        .collect();
    assert_eq!(still.len(), 6);
    for (axis, name) in ["x_rot", "y_rot", "z_rot"].iter().enumerate() {
        let turn = sections.iter().find(|(n, _)| n == name).unwrap().1.clone();
        let dps: Vec<f64> = rec.gyro()[axis].iter().map(|v| v.to_degrees()).collect();
        let cal = calibrate_turn_window(&dps, 102.4, turn, &still, -360.0).unwrap();
        let before = cal.angle_at(1.0);
        eprintln!(
            "imucal {name}: sensitivity {:.4} × nominal; the turn integrates to {before:.1}° at the nominal, {:.1}° after",
            cal.sensitivity_per_dps,
            cal.angle_at(cal.sensitivity_per_dps)
        );
        // The README of the data: about −372°, −355° and −359°.
        assert!(
            (before - [-372.0, -355.0, -359.0][axis]).abs() < 2.0,
            "{before}"
        );
        assert!((cal.angle_at(cal.sensitivity_per_dps) + 360.0).abs() < 1e-9);
    }
}

/// The Ferraris calibration of imucal's session: the calibrated static poses read g within
/// 0.5 %, the turns 360° (by construction, about their own axis; within 1°), and the matrices
/// agree with imucal 2.6.0's own on the same session (`scripts/imucal_reference.py`): the
/// accelerometer's once rescaled to imucal's g = 9.81, the gyroscope's within 5e-4. The
/// gyroscope's diagonal is the single-axis turn calibration's (above).
#[test]
fn ferraris_calibration_of_the_imucal_session() {
    let r = gaitcal::lab::update::calibrate_session_ferraris(
        &real("imucal/ferraris_session.csv"),
        Format::Imucal,
        Some(102.4),
        &real("imucal/ferraris_sections.json"),
        -360.0,
        gaitcal::units::STANDARD_GRAVITY,
    )
    .unwrap();
    let c = &r.calibration;
    eprintln!("imucal session, Ferraris: {r:?}");
    assert!(r.pose_error_pct < 0.5, "{:?}", r.pose_norms_mps2);
    assert!(r.turn_angles_deg.iter().all(|a| (a + 360.0).abs() < 1.0));
    let imucal_acc = [
        [0.99661, -0.01478, -0.00746],
        [0.0086, 1.0024, 0.00185],
        [0.01364, 0.00205, 1.0233],
    ];
    let imucal_gyro = [
        [1.0279, -0.00047, -0.00659],
        [-0.00022, 0.98242, -0.00273],
        [0.0097, 0.00763, 0.99823],
    ];
    let rescale = gaitcal::units::STANDARD_GRAVITY / 9.81;
    for i in 0..3 {
        for k in 0..3 {
            assert!(
                (c.acc_matrix[i][k] * rescale - imucal_acc[i][k]).abs() < 1e-4,
                "{:?}",
                c.acc_matrix
            );
            assert!(
                (c.gyro_matrix[i][k] - imucal_gyro[i][k]).abs() < 5e-4,
                "{:?}",
                c.gyro_matrix
            );
        }
    }
    let diag = [1.0279, 0.9824, 0.9982];
    assert!((0..3).all(|i| (c.gyro_matrix[i][i] - diag[i]).abs() < 1e-3));
    // Applied to the session itself, the x-up pose reads g along x.
    let rec = read_recording(
        &real("imucal/ferraris_session.csv"),
        &ColumnMap::of(Format::Imucal),
        Some(102.4),
    )
    .unwrap();
    let fixed = c.apply(&rec).unwrap();
    let x_up = 540..1271;
    let mean = |k: usize| fixed.acc()[k][x_up.clone()].iter().sum::<f64>() / x_up.len() as f64;
    assert!((mean(0) / gaitcal::units::STANDARD_GRAVITY - 1.0).abs() < 0.005);
    assert!(mean(1).abs() < 0.05 && mean(2).abs() < 0.05);
}
