//! The stance detector on the simulator, where the truth is known: walks from 40 to 180
//! steps a minute and runs whose stances last 60 ms, with the sensor ringing after the impact
//! (so that SHOE's fixed test finds none of them and only the gait's rhythm does), give one
//! stance per footfall with the defaults, and the run's distance at S = 1 comes back within 3 %.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use gaitcal::simulate::{SimulatedWalk, WalkConfig, simulate_walk};
use gaitcal::strides::{Gait, GaitOptions, StanceConfig};

/// Whether every true stance (the middle of each, the strides' ends) lies within ±0.15 s of a
/// stance found, with one stance found per true one.
fn one_stance_per_footfall(walk: &SimulatedWalk, gait: &Gait) -> bool {
    let rate = walk.recording.rate_hz();
    let truth: Vec<f64> = walk
        .strides
        .iter()
        .map(|t| t.start_s)
        .chain(walk.strides.last().map(|t| t.end_s))
        .collect();
    let tol = (0.15 * rate).round() as usize;
    gait.stances().len() == truth.len()
        && gait.stances().iter().zip(&truth).all(|(p, &t)| {
            let i = (t * rate).round() as usize;
            p.start <= i + tol && i.saturating_sub(tol) < p.end
        })
}

#[test]
fn walks_of_every_cadence_give_one_stance_per_footfall() {
    for cadence in [40.0, 60.0, 90.0, 120.0, 150.0, 180.0] {
        // Steps a minute are two per stride; the foot is on the ground 60 % of the cycle.
        let cycle_s = 120.0 / cadence;
        let config = WalkConfig {
            strides: 10,
            stride_m: 0.6 + 0.005 * cadence,
            stance_s: 0.6 * cycle_s,
            swing_s: 0.4 * cycle_s,
            turn_deg: 10.0,
            gyro_noise_dps: 0.1,
            acc_noise_mps2: 0.02,
            ..WalkConfig::default()
        };
        let walk = simulate_walk(&config, 7).unwrap();
        let gait = Gait::new(&walk.recording, &GaitOptions::default()).unwrap();
        eprintln!(
            "{cadence} steps/min: {} stances of {}, period {:?} s (cycle {cycle_s:.3})",
            gait.stances().len(),
            config.strides + 1,
            gait.period_s()
        );
        assert!(one_stance_per_footfall(&walk, &gait), "{cadence} steps/min");
    }
}

#[test]
fn runs_with_brief_ringing_stances_give_one_stance_per_footfall_and_their_distance() {
    for (cadence, stride_m) in [(150.0, 2.0), (165.0, 2.3), (180.0, 2.6)] {
        let cycle_s = 120.0 / cadence;
        let config = WalkConfig {
            strides: 12,
            stride_m,
            lift_m: 0.15,
            pitch_rad: 0.8,
            stance_s: 0.06,
            standing_s: Some(1.0),
            swing_s: cycle_s - 0.06,
            stance_rattle_dps: 80.0,
            gyro_noise_dps: 0.1,
            acc_noise_mps2: 0.02,
            ..WalkConfig::default()
        };
        let walk = simulate_walk(&config, 11).unwrap();
        let gait = Gait::new(&walk.recording, &GaitOptions::default()).unwrap();
        let strides = gait.reconstruct(1.0).unwrap().strides;
        let own: f64 = strides.iter().map(|s| s.spatial.horizontal_m).sum();
        let truth: f64 = walk.strides.iter().map(|t| t.dx_m.unwrap()).sum();
        eprintln!(
            "run at {cadence} steps/min: {} stances of {} ({} brief), period {:?} s, distance {:+.2} %",
            gait.stances().len(),
            config.strides + 1,
            gait.brief_stances(),
            gait.period_s(),
            (own / truth - 1.0) * 100.0
        );
        assert!(one_stance_per_footfall(&walk, &gait), "{cadence}");
        // The stances between the standing ones all ring too much for SHOE's γ.
        assert_eq!(gait.brief_stances(), config.strides - 1, "{cadence}");
        assert!(
            (own / truth - 1.0).abs() < 0.03,
            "{cadence}: {own} vs {truth}"
        );
        // The fixed test alone sees only the standing at both ends.
        let fixed = GaitOptions {
            stance: StanceConfig {
                rhythm: false,
                ..StanceConfig::SHOE
            },
            ..GaitOptions::default()
        };
        assert_eq!(
            Gait::new(&walk.recording, &fixed).unwrap().stances().len(),
            2
        );
    }
}
