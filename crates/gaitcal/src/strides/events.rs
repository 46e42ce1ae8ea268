//! Gait events and temporal parameters: each stance's start and end, per stride the stride,
//! stance and swing times and the cadence, and what gait a recording shows.
//!
//! The times follow gaitmap's definitions (`TemporalParameterCalculation`: stride time
//! `ic − pre_ic`, swing time `ic − tc`, stance time their difference) with gaitcal's stances as
//! the events: a stride runs from its first stance to the next, `pre_ic` is the first stance's
//! start, `tc` its end and `ic` the next stance's start. A stance here is where the foot is
//! still (zero velocity), which is shorter than the ground contact from heel strike to toe-off
//! by the loading and the push-off: the stance times are the foot-flat times, the swing times
//! correspondingly longer, while the stride time and the cadence are those of any event. A
//! brief stance ([`super::rhythm`]) is one sample: its stance time says only that the foot was
//! still an instant.

use serde::Serialize;

use crate::stats::median;

use super::GaitPlan;

/// One stance: where the foot is still.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StanceInterval {
    /// Its first sample (s).
    pub start_s: f64,
    /// One past its last sample (s).
    pub end_s: f64,
    /// A brief stance, found from the gait's rhythm: the stillest sample of its cycle.
    pub brief: bool,
}

/// A stride's temporal parameters (module docs); None where its first stance is the
/// recording's first, which may have begun before the recording.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct Temporal {
    /// From the start of the stride's first stance to the start of the next (s).
    pub stride_time_s: Option<f64>,
    /// The first stance's duration: stride time less swing time (s).
    pub stance_time_s: Option<f64>,
    /// From the end of the first stance to the start of the next (s).
    pub swing_time_s: f64,
    /// Steps a minute: two steps a stride, 120 / stride time.
    pub cadence_spm: Option<f64>,
}

/// What gait a recording shows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct GaitSummary {
    /// Stances found.
    pub stances: usize,
    /// Of them, brief ones (the foot still an instant).
    pub brief_stances: usize,
    /// The share of the stances between the first and the last that have a real rest (not
    /// brief).
    pub rested_share: Option<f64>,
    /// The stride period of the gait's rhythm (s).
    pub period_s: Option<f64>,
    /// The median cadence over the strides (steps a minute).
    pub cadence_spm: Option<f64>,
    /// The median duration of the stances between the first and the last (s).
    pub median_stance_s: Option<f64>,
}

impl std::fmt::Display for GaitSummary {
    /// One line: `gait: 92.3 steps/min (period 1.30 s), 4 stances (0 brief, 100 % rested),
    /// median stance 0.45 s`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let or_dash =
            |v: Option<f64>, digits: usize| v.map_or("–".into(), |v| format!("{v:.digits$}"));
        write!(
            f,
            "gait: {} steps/min (period {} s), {} stances ({} brief, {} % rested), median stance {} s",
            or_dash(self.cadence_spm, 1),
            or_dash(self.period_s, 2),
            self.stances,
            self.brief_stances,
            or_dash(self.rested_share.map(|r| 100.0 * r), 0),
            or_dash(self.median_stance_s, 3),
        )
    }
}

/// Most of the stances between the first and the last are brief: their strides rest on one
/// sample each (module docs).
pub(crate) fn brief_stance_warning(brief: &[bool]) -> Option<String> {
    let inner = brief.get(1..brief.len().saturating_sub(1))?;
    let b = inner.iter().filter(|&&b| b).count();
    (!inner.is_empty() && 2 * b > inner.len()).then(|| {
        format!(
            "{b} of the {} stances between the first and the last are brief (the foot still \
             only an instant: brisk walking or running), found from the gait's rhythm: each \
             rests on its stillest sample, so the strides' zero velocity, and their stance times, \
             are less certain there",
            inner.len()
        )
    })
}

impl GaitPlan {
    /// Every stance's start and end (s), and whether it is brief.
    pub fn stance_intervals(&self) -> Vec<StanceInterval> {
        self.stances
            .iter()
            .zip(&self.brief)
            .map(|(p, &brief)| StanceInterval {
                start_s: self.time_s(p.start),
                end_s: self.time_s(p.end),
                brief,
            })
            .collect()
    }

    /// The temporal parameters of each stride, from stance to stance (module docs).
    pub fn temporal(&self) -> Vec<Temporal> {
        let s = self.stance_intervals();
        s.windows(2)
            .enumerate()
            .map(|(k, w)| {
                let swing = w[1].start_s - w[0].end_s;
                let stride = (k > 0).then(|| w[1].start_s - w[0].start_s);
                Temporal {
                    stride_time_s: stride,
                    stance_time_s: stride.map(|t| t - swing),
                    swing_time_s: swing,
                    cadence_spm: stride.map(|t| 120.0 / t),
                }
            })
            .collect()
    }

    /// What gait the recording shows: its stances, how many are brief, its rhythm, cadence
    /// and stance duration.
    pub fn summary(&self) -> GaitSummary {
        let inner = self.stance_intervals();
        let inner = inner.get(1..inner.len().saturating_sub(1)).unwrap_or(&[]);
        let cadences: Vec<f64> = self
            .temporal()
            .iter()
            .filter_map(|t| t.cadence_spm)
            .collect();
        let median_of = |v: Vec<f64>| (!v.is_empty()).then(|| median(v));
        GaitSummary {
            stances: self.stances.len(),
            brief_stances: self.brief_stances(),
            rested_share: (!inner.is_empty())
                .then(|| inner.iter().filter(|s| !s.brief).count() as f64 / inner.len() as f64),
            period_s: self.period_s,
            cadence_spm: median_of(cadences),
            median_stance_s: median_of(inner.iter().map(|s| s.end_s - s.start_s).collect()),
        }
    }
}

#[cfg(all(test, feature = "simulate"))]
mod tests {
    use super::*;

    /// Two strides of 1.3 s with stances of 0.5 s: stride 1.3 s, swing 0.8 s, stance 0.5 s,
    /// 92.3 steps a minute; the first stride's stance is the standing, and has no times.
    #[test]
    fn stance_to_stance_times_follow_gaitmaps_definitions() {
        let config = crate::simulate::WalkConfig {
            strides: 3,
            ..Default::default()
        };
        let walk = crate::simulate::simulate_walk(&config, 1).unwrap();
        let gait = super::super::Gait::new(&walk.recording, &super::super::GaitOptions::default())
            .unwrap();
        let t = gait.temporal();
        assert_eq!(t.len(), 3);
        assert_eq!(t[0].stride_time_s, None);
        for s in &t[1..] {
            let (stride, stance) = (s.stride_time_s.unwrap(), s.stance_time_s.unwrap());
            assert!((stride - 1.3).abs() < 0.011, "{s:?}");
            assert!((stance + s.swing_time_s - stride).abs() < 1e-12, "{s:?}");
            // The detected stance is the 0.5 s and the first and last 50 ms of the swings around
            // it, where the minimum-jerk foot has barely begun to move (0.605 s).
            assert!((0.5..=0.65).contains(&stance), "{s:?}");
            assert!((s.cadence_spm.unwrap() - 120.0 / 1.3).abs() < 1.0, "{s:?}");
        }
        let g = gait.summary();
        assert_eq!(
            (g.stances, g.brief_stances, g.rested_share),
            (4, 0, Some(1.0))
        );
        assert!((g.cadence_spm.unwrap() - 92.3).abs() < 1.0, "{g:?}");
        assert_eq!(brief_stance_warning(&gait.brief), None);
        assert!(brief_stance_warning(&[false, true, true, false, false]).is_some());
        assert_eq!(brief_stance_warning(&[false, true, false, false]), None);
    }
}
