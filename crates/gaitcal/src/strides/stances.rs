//! Stances (zero velocity) of a foot IMU.

use crate::hint::Hint;
use std::ops::Range;

use crate::segment::{StillPeriod, runs_of_at_least};

use super::GaitOptions;
use super::rhythm::Rhythm;
use super::shoe::shoe_statistic;

/// Which zero-velocity test a sample passes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Detector {
    /// The largest gyroscope norm over the window is below `gyro_dps` (the angular-rate
    /// detector of foot-mounted navigation).
    GyroNorm,
    /// SHOE, the stance hypothesis optimal detector (Skog, Händel, Nilsson and Rantakokko,
    /// "Zero-velocity detection — an algorithm evaluation", IEEE TBME 2010): the generalised
    /// likelihood ratio over the window of the accelerometer (about gravity's direction) and
    /// the gyroscope, `T = (1/W)·Σ (|f − g₀·f̄/|f̄||²/σ_a² + |ω|²/σ_ω²) < γ`.
    Shoe {
        /// σ_a (m/s²).
        acc_sd_mps2: f64,
        /// σ_ω (deg/s).
        gyro_sd_dps: f64,
        /// γ.
        threshold: f64,
    },
}

impl std::fmt::Display for Detector {
    /// The name [`StanceConfig`]'s `FromStr` takes: `shoe` or `gyro`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(match self {
            Self::GyroNorm => "gyro",
            Self::Shoe { .. } => "shoe",
        })
    }
}

impl StanceConfig {
    /// The default: SHOE with OpenShoe's noise figures (σ_a = 0.01 m/s², σ_ω = 0.1 deg/s),
    /// PyShoe's window (5 samples at 200 Hz: 0.025 s) and γ = 10⁵, stances of at least 0.05 s,
    /// its rests the samples within each stance whose gyroscope norm stays below 30 deg/s over
    /// the window (`rests_within`). γ, the window and the shortest stance are the best of a
    /// grid on the pooled figures of every shared recording (`docs/accuracy.md`): a fast
    /// walk's short stances need the 0.05 s, shorter ones admit stances that are not still.
    /// Stances with no swing between them are one ([`StanceConfig::min_swing_dps`]).
    pub const SHOE: StanceConfig = StanceConfig {
        window_s: 0.025,
        gyro_dps: 30.0,
        min_duration_s: 0.05,
        min_swing_dps: MIN_SWING_DPS,
        rhythm: true,
        detector: Detector::Shoe {
            acc_sd_mps2: 0.01,
            gyro_sd_dps: 0.1,
            threshold: 1e5,
        },
    };

    /// The angular-rate detector of foot-mounted navigation: the gyroscope norm below
    /// 30 deg/s (≈ 0.5 rad/s) over a 0.05 s window, for at least 0.06 s. Its stances are
    /// their own rests.
    pub const GYRO: StanceConfig = StanceConfig {
        window_s: 0.05,
        gyro_dps: 30.0,
        min_duration_s: 0.06,
        min_swing_dps: MIN_SWING_DPS,
        rhythm: true,
        detector: Detector::GyroNorm,
    };
}

impl StanceConfig {
    /// This detector with the gyroscope threshold given, if any (a rest's within SHOE's
    /// stances, a stance's for the angular-rate test), and with the rhythm's brief stances
    /// only when both it and the caller take them: the one rule by which every front end's
    /// stance options become a detector.
    pub fn with(self, gyro_dps: Option<f64>, rhythm: bool) -> Self {
        Self {
            gyro_dps: gyro_dps.unwrap_or(self.gyro_dps),
            rhythm: self.rhythm && rhythm,
            ..self
        }
    }
}

impl std::str::FromStr for StanceConfig {
    type Err = crate::Error;
    /// `shoe` (the default, [`StanceConfig::SHOE`]) or `gyro` ([`StanceConfig::GYRO`]).
    fn from_str(s: &str) -> crate::Result<Self> {
        match s.trim() {
            "gyro" => Ok(Self::GYRO),
            "shoe" => Ok(Self::SHOE),
            other => Err(crate::Error::invalid(format!(
                "the stance detector must be gyro or shoe, not '{other}'"
            ))),
        }
    }
}

/// The stance (zero-velocity) detector.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StanceConfig {
    /// Centred window (s): of the largest gyroscope norm, or of SHOE's sum.
    pub window_s: f64,
    /// Largest gyroscope norm in the window (deg/s): the stances of [`Detector::GyroNorm`], the
    /// rests within the stances of [`Detector::Shoe`].
    pub gyro_dps: f64,
    /// Shortest stance (s).
    pub min_duration_s: f64,
    /// Two stances at most 0.2 s apart whose gyroscope norm stays below this (deg/s) between
    /// them are one: the foot did not swing (`docs/method.md`, "Stances and strides"); 0 joins
    /// none.
    pub min_swing_dps: f64,
    /// Whether the brief stances that the gait's rhythm reveals in a swing too long for one
    /// stride are added to the test's (`strides::rhythm`, docs/method.md): the stances of brisk walking and
    /// running, still for a few tens of milliseconds.
    pub rhythm: bool,
    /// The test.
    pub detector: Detector,
}

impl Default for StanceConfig {
    fn default() -> Self {
        Self::SHOE
    }
}

/// Stances by SHOE: its statistic below γ, for long enough.
pub(crate) fn shoe_stances(
    statistic: &[f64],
    rate_hz: f64,
    config: &StanceConfig,
) -> Vec<StillPeriod> {
    let Detector::Shoe { threshold, .. } = config.detector else {
        return Vec::new();
    };
    runs_of_at_least(
        statistic.iter().map(|&t| t < threshold),
        config.min_duration_s,
        rate_hz,
    )
}

/// Stances from the gyroscope norm (rad/s): the largest value over a centred window below the
/// threshold, for long enough.
pub(crate) fn detect_stances(
    norm: &[f64],
    rate_hz: f64,
    config: &StanceConfig,
) -> Vec<StillPeriod> {
    let n = norm.len();
    let half = ((config.window_s * rate_hz / 2.0).round() as usize).min(n);
    let threshold = config.gyro_dps.to_radians();
    // Samples above the threshold spoil every window that contains them.
    let mut spoiled = vec![false; n];
    for (i, &v) in norm.iter().enumerate() {
        if v >= threshold {
            let (lo, hi) = (i.saturating_sub(half), (i + half + 1).min(n));
            spoiled[lo..hi].iter_mut().for_each(|s| *s = true);
        }
    }
    runs_of_at_least(
        spoiled.iter().map(|bad| !bad),
        config.min_duration_s,
        rate_hz,
    )
}

/// What stance detection finds in a stretch of samples (the gyroscope before its offset is
/// removed): the gyroscope norm (rad/s), the detector's statistic, the stances of its fixed
/// test and each one's rest. Every sample's verdict depends only on the samples within the
/// detector's window of it, so a stretch of a longer recording finds the same stances away from
/// its ends ([`super::stream_strides`]). The brief stances that the gait's rhythm reveals
/// ([`super::rhythm`]) are added once the whole recording's period is known.
pub(crate) struct Detection {
    pub(crate) norm: Vec<f64>,
    pub(crate) stat: Vec<f64>,
    pub(crate) stances: Vec<StillPeriod>,
    pub(crate) rests: Vec<StillPeriod>,
}

/// The gyroscope norm (rad/s) and the detector's statistic at every sample: SHOE's, or the
/// squared norm for the gyroscope detector.
pub(crate) fn stillness(
    gyro: &[Vec<f64>; 3],
    acc: &[Vec<f64>; 3],
    rate: f64,
    options: &GaitOptions,
) -> (Vec<f64>, Vec<f64>) {
    // Zipped slices, not indices, so that the pass vectorises.
    let norm: Vec<f64> = gyro[0]
        .iter()
        .zip(&gyro[1])
        .zip(&gyro[2])
        .map(|((x, y), z)| (x.powi(2) + y.powi(2) + z.powi(2)).sqrt())
        .collect();
    let stat = match options.stance.detector {
        Detector::GyroNorm => norm.iter().map(|v| v * v).collect(),
        Detector::Shoe { .. } => shoe_statistic(gyro, acc, rate, &options.stance, options.g0),
    };
    (norm, stat)
}

pub(crate) fn detect(
    gyro: &[Vec<f64>; 3],
    acc: &[Vec<f64>; 3],
    rate: f64,
    options: &GaitOptions,
) -> Detection {
    let (norm, stat) = stillness(gyro, acc, rate, options);
    let stances = match options.stance.detector {
        Detector::GyroNorm => detect_stances(&norm, rate, &options.stance),
        Detector::Shoe { .. } => shoe_stances(&stat, rate, &options.stance),
    };
    let stances = join_without_swing(stances, &norm, rate, &options.stance);
    let rests = rests_within(&stances, &norm, rate, &options.stance);
    Detection {
        norm,
        stat,
        stances,
        rests,
    }
}

/// How a recording's brief stances are searched: from its stride period, when the detector
/// asks for them and the gait has a rhythm.
pub(crate) fn rhythm_of(period_s: Option<f64>, rate: f64, options: &GaitOptions) -> Option<Rhythm> {
    period_s
        .filter(|_| options.stance.rhythm)
        .map(|p| Rhythm::new(p, rate, options.stance.min_swing_dps))
}

/// The gyroscope norm (deg/s) a stride's swing exceeds: between two stances that stay below it
/// the foot did not swing. Over the shared recordings the slowest swing turns at 133 deg/s (a
/// side-step; walking at 230) and the pieces of a stance that SHOE splits where the foot
/// settles or shifts its weight at 14–82 deg/s between them (`docs/accuracy.md`).
pub(crate) const MIN_SWING_DPS: f64 = 100.0;

/// The longest gap (s) between two stances that are joined: a swing lasts longer (0.375 s or
/// more over the shared recordings, 0.01–0.14 s between a split stance's pieces), and a gap
/// this short is seen whole by the chunked reader, whose guard is over 1 s.
pub(crate) const MAX_JOINED_GAP_S: f64 = 0.2;

/// Joins consecutive stances with no swing between them: at most [`MAX_JOINED_GAP_S`] apart
/// and the gyroscope norm below `config.min_swing_dps` in between. A stance that SHOE splits
/// (its accelerometer term rises as the foot settles or the weight shifts) would otherwise give
/// a "stride" of 0.1–0.5 s and a few millimetres.
pub(crate) fn join_without_swing(
    stances: Vec<StillPeriod>,
    norm: &[f64],
    rate_hz: f64,
    config: &StanceConfig,
) -> Vec<StillPeriod> {
    let (limit, gap) = (
        config.min_swing_dps.to_radians(),
        (MAX_JOINED_GAP_S * rate_hz).round() as usize,
    );
    let mut joined: Vec<StillPeriod> = Vec::with_capacity(stances.len());
    for p in stances {
        match joined.last_mut() {
            Some(q)
                if p.start - q.end <= gap && norm[q.end..p.start].iter().all(|&v| v < limit) =>
            {
                q.end = p.end;
            }
            _ => joined.push(p),
        }
    }
    joined
}

/// The rest of each stance: its longest run of samples whose gyroscope norm stays below
/// `gyro_dps` over the centred window (the stance itself when it has none).
///
/// Segmenting and resting ask different things of a detector. A stride must not run across a
/// footfall, so stances are found liberally (SHOE finds the short, not quite still stances of
/// fast walking and descents). But the 3-D strides take their rests as at zero velocity
/// (the impact step, the smoother's updates, gravity and the gyroscope offset), so the rests
/// are only the quiet part of a stance: with SHOE's whole stances as rests, level strides
/// climb and the stairs overshoot (`docs/accuracy.md`, "Stance detection"). A gyroscope
/// detector's stances are already such runs, and are their own rests.
pub(crate) fn rests_within(
    stances: &[StillPeriod],
    norm: &[f64],
    rate_hz: f64,
    config: &StanceConfig,
) -> Vec<StillPeriod> {
    let quiet = detect_stances(
        norm,
        rate_hz,
        &StanceConfig {
            min_duration_s: 0.0,
            ..*config
        },
    );
    // Both are in order and disjoint: the quiet runs that can overlap a stance are those from
    // the first that ends after its start (a scan of them all for each stance was quadratic).
    stances
        .iter()
        .map(|p| {
            let first = quiet.partition_point(|q| q.end <= p.start);
            quiet[first..]
                .iter()
                .take_while(|q| q.start < p.end)
                .map(|q| StillPeriod {
                    start: q.start.max(p.start),
                    end: q.end.min(p.end),
                })
                .filter(|q| q.start < q.end)
                .max_by_key(StillPeriod::len)
                .unwrap_or(*p)
        })
        .collect()
}

/// The error of a recording with fewer than two stances, with what its units may have got
/// wrong ([`super::signals::SignalSums::unit_hint`]).
pub(crate) fn too_few_stances(
    name: &str,
    found: usize,
    config: &StanceConfig,
    g0: f64,
    sums: &super::signals::SignalSums,
) -> crate::Error {
    let test = match config.detector {
        Detector::GyroNorm => format!("gyroscope norm < {} deg/s", config.gyro_dps),
        Detector::Shoe { threshold, .. } => format!("SHOE statistic < {threshold:e}"),
    };
    let hint = sums
        .unit_hint(g0)
        .map_or_else(String::new, |h| format!("; {h}"));
    crate::Error::Segmentation {
        what: name.to_string(),
        message: format!(
            "found {found} stance{}; strides need at least two (stance: {test} for {} s; is the \
             file a foot IMU's, and {} right?){hint}",
            if found == 1 { "" } else { "s" },
            config.min_duration_s,
            Hint::Format
        ),
    }
}

/// The middle half of a stance, where the foot is flat: a gyroscope detector's stance also
/// holds the settling after the landing and the roll before the push-off, which would make the
/// accelerometer check read the detector's threshold rather than the accelerometer
/// (`docs/method.md`, "The accelerometer check").
pub(crate) fn foot_flat(p: &StillPeriod) -> Range<usize> {
    let q = p.len() / 4;
    p.start + q..p.end - q
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shoe_finds_the_stance_where_the_foot_is_still_and_not_where_it_swings() {
        // 1 s still (gravity along z, sensor noise-free), 0.5 s of swing, 1 s still, at 200 Hz.
        let (fs, n) = (200.0, 500);
        let swing = |i: usize| (200..300).contains(&i);
        let gyro: [Vec<f64>; 3] = [
            vec![0.0; n],
            (0..n).map(|i| if swing(i) { 3.0 } else { 0.0 }).collect(),
            vec![0.0; n],
        ];
        let acc: [Vec<f64>; 3] = [
            (0..n).map(|i| if swing(i) { 4.0 } else { 0.0 }).collect(),
            vec![0.0; n],
            vec![9.81; n],
        ];
        let shoe = |g, a| {
            shoe_stances(
                &shoe_statistic(g, a, fs, &StanceConfig::SHOE, 9.81),
                fs,
                &StanceConfig::SHOE,
            )
        };
        let p = shoe(&gyro, &acc);
        assert_eq!(p.len(), 2, "{p:?}");
        assert!(p[0].start == 0 && (197..=200).contains(&p[0].end), "{p:?}");
        assert!((300..=303).contains(&p[1].start) && p[1].end == n, "{p:?}");
        // A steady turn of 46 deg/s is no stance, whatever the accelerometer reads (γ = 10⁵
        // with σ_ω = 0.1 deg/s lets a pure rotation of up to 32 deg/s pass, as the gyro
        // detector's 30 deg/s).
        let turning = [vec![0.0; n], vec![0.8; n], vec![0.0; n]];
        assert!(shoe(&turning, &acc).is_empty());
        assert_eq!("shoe".parse::<StanceConfig>().unwrap(), StanceConfig::SHOE);
        assert!("hmm".parse::<StanceConfig>().is_err());
    }

    #[test]
    fn stances_need_the_whole_window_quiet() {
        let mut norm = vec![0.0; 100];
        norm[50] = 1.0;
        let c = StanceConfig {
            window_s: 0.1,
            gyro_dps: 30.0,
            min_duration_s: 0.1,
            min_swing_dps: MIN_SWING_DPS,
            rhythm: true,
            detector: Detector::GyroNorm,
        };
        let p = detect_stances(&norm, 100.0, &c);
        assert_eq!(
            p,
            vec![
                StillPeriod { start: 0, end: 45 },
                StillPeriod {
                    start: 56,
                    end: 100
                }
            ]
        );
    }

    #[test]
    fn the_rest_of_a_stance_is_its_longest_quiet_run() {
        // One stance of 100 samples at 100 Hz whose first 30 samples roll at 35 deg/s and
        // whose 60–64 twitch at 40 deg/s: the rest is 68..100 (the twitch spoils ±3 samples
        // of a 0.05 s window), not the stance; a stance with no quiet sample is its own rest.
        let mut norm = vec![0.0_f64; 200];
        norm[..30].iter_mut().for_each(|v| *v = 35_f64.to_radians());
        norm[60..65]
            .iter_mut()
            .for_each(|v| *v = 40_f64.to_radians());
        norm[150..200]
            .iter_mut()
            .for_each(|v| *v = 50_f64.to_radians());
        let stances = [
            StillPeriod { start: 0, end: 100 },
            StillPeriod {
                start: 150,
                end: 200,
            },
        ];
        let rests = rests_within(&stances, &norm, 100.0, &StanceConfig::GYRO);
        assert_eq!(
            rests,
            vec![
                StillPeriod {
                    start: 68,
                    end: 100
                },
                stances[1]
            ]
        );
        // The gyroscope detector's own stances are their rests.
        let own = detect_stances(&norm, 100.0, &StanceConfig::GYRO);
        assert_eq!(rests_within(&own, &norm, 100.0, &StanceConfig::GYRO), own);
    }

    /// Two stances 0.1 s apart are one when the foot turns at 60 deg/s between them, two when
    /// it swings at 300 deg/s, and two when the quiet gap lasts longer than a swing.
    #[test]
    fn stances_with_no_swing_between_them_are_joined() {
        let rate = 100.0;
        let p = |start, end| StillPeriod { start, end };
        let with_gap = |dps: f64, gap: usize| {
            let mut norm = vec![0.1_f64.to_radians(); 200];
            norm[50..50 + gap].fill(dps.to_radians());
            join_without_swing(
                vec![p(0, 50), p(50 + gap, 200)],
                &norm,
                rate,
                &StanceConfig::SHOE,
            )
        };
        assert_eq!(with_gap(60.0, 10), vec![p(0, 200)]);
        assert_eq!(with_gap(300.0, 10), vec![p(0, 50), p(60, 200)]);
        assert_eq!(with_gap(60.0, 30), vec![p(0, 50), p(80, 200)]);
        // 0 joins none.
        let never = StanceConfig {
            min_swing_dps: 0.0,
            ..StanceConfig::SHOE
        };
        let norm = vec![0.0; 200];
        let apart = vec![p(0, 50), p(60, 200)];
        assert_eq!(
            join_without_swing(apart.clone(), &norm, rate, &never),
            apart
        );
    }
}
