//! The target windows of a recording's fit: the strides chained between the anchors nearest
//! to each target's ends, each stride prepared once however many targets chain it, and how much
//! independent evidence overlapping windows hold, and which targets add none (other targets tile
//! their windows).

use nalgebra::UnitQuaternion;

use super::targets::check_target;
use super::{ANCHOR_SEARCH_S, Gait, GaitPlan, Horizontal, Method, StrideModel, WindowTarget};
use crate::error::{Error, Fixed, Result};
use crate::segment::StillPeriod;
use crate::strapdown3d::{Displacement3, heading_rad};

/// How much independent evidence the targets hold: the windows (sample ranges `[start, end)`)
/// cut the recording into stretches at their ends, and no set of windows tells more
/// independent errors of a component than the stretches they cover. Returns the stretches
/// covered and the known components counted: per component (dx, dz) the fewer of its targets
/// and its stretches. Windows that share no stride give their own numbers back.
pub(super) fn independent_evidence(
    windows: &[[usize; 2]],
    targets: &[WindowTarget],
) -> (usize, usize) {
    let mut cuts: Vec<usize> = windows.iter().flatten().copied().collect();
    cuts.sort_unstable();
    cuts.dedup();
    type Keep = fn(&WindowTarget) -> bool;
    // Coverage by a sweep over the cuts: +1 where a window starts, −1 where it ends.
    let covered_by = |keep: Keep| {
        let mut depth = vec![0i64; cuts.len()];
        for (w, _) in windows.iter().zip(targets).filter(|(_, t)| keep(t)) {
            let at = |x: usize| cuts.binary_search(&x).unwrap_or_default();
            depth[at(w[0])] += 1;
            depth[at(w[1])] -= 1;
        }
        let mut open = 0;
        depth
            .iter()
            .filter(|d| {
                open += **d;
                open > 0
            })
            .count()
    };
    let count = |keep: Keep| targets.iter().filter(|t| keep(t)).count();
    let (dx, dz): (Keep, Keep) = (|t| t.dx_m.is_some(), |t| t.dz_m.is_some());
    let stretches = covered_by(|_| true);
    let evidence = count(dx).min(covered_by(dx)) + count(dz).min(covered_by(dz));
    (stretches, evidence)
}

/// For each target whose window other targets tile exactly, end to end, for every component
/// it knows, those targets; None for the others. The windows' ends are taken as
/// [`Gait::windows_by_stance`] gives them: two ends in one stance are one place. Such a target's error is theirs summed (a total
/// distance over strides that are each a target), so it adds no evidence of its own: counted,
/// it would narrow the interval of S by the square root of its weight (4× for a walk's total
/// over its 22 strides) and pull S towards itself. Longer windows are tried first, so that the
/// total is the one left out, never the strides; of two targets with one window, the later.
pub(super) fn redundant_targets(
    windows: &[[usize; 2]],
    targets: &[WindowTarget],
) -> Vec<Option<Vec<usize>>> {
    let n = targets.len();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by_key(|&j| {
        (
            std::cmp::Reverse(windows[j][1] - windows[j][0]),
            std::cmp::Reverse(j),
        )
    });
    let mut out: Vec<Option<Vec<usize>>> = vec![None; n];
    for &j in &order {
        let [a, b] = windows[j];
        // The targets (kept so far, knowing the component) that tile [a, b): a walk over the
        // windows in order of their starts, each reached end remembering the tile to it.
        let tiles = |knows: fn(&WindowTarget) -> bool, out: &[Option<Vec<usize>>]| {
            let mut inside: Vec<usize> = (0..n)
                .filter(|&k| {
                    let [c, d] = windows[k];
                    k != j && out[k].is_none() && knows(&targets[k]) && a <= c && c < d && d <= b
                })
                .collect();
            inside.sort_by_key(|&k| windows[k][0]);
            let mut reached = std::collections::BTreeMap::from([(a, None)]);
            for &k in &inside {
                if reached.contains_key(&windows[k][0]) {
                    reached.entry(windows[k][1]).or_insert(Some(k));
                }
            }
            let mut chain = Vec::new();
            let mut at = b;
            while let Some(Some(k)) = reached.get(&at).copied() {
                chain.push(k);
                at = windows[k][0];
            }
            (at == a && !chain.is_empty()).then_some(chain)
        };
        let t = &targets[j];
        let mut all = Vec::new();
        let mut tiled = b > a;
        for (known, knows) in [
            (
                t.dx_m.is_some(),
                (|t| t.dx_m.is_some()) as fn(&WindowTarget) -> bool,
            ),
            (t.dz_m.is_some(), |t| t.dz_m.is_some()),
        ] {
            if known && tiled {
                match tiles(knows, &out) {
                    Some(chain) => all.extend(chain),
                    None => tiled = false,
                }
            }
        }
        if tiled {
            out[j] = Some(all);
        }
    }
    // Named by the targets kept: a tile left out itself (a longer window tried before it) is
    // its own tiles, shortest windows expanded first.
    for &j in order.iter().rev() {
        if let Some(tiles) = out[j].take() {
            let mut kept: Vec<usize> = tiles
                .iter()
                .flat_map(|&k| out[k].clone().unwrap_or_else(|| vec![k]))
                .collect();
            kept.sort_unstable();
            kept.dedup();
            out[j] = Some(kept);
        }
    }
    out
}

/// A warning naming the targets with an end outside every stance the detector found: such an
/// end falls on the quietest sample within [`ANCHOR_SEARCH_S`] of the target's time
/// ([`Gait::anchor_near`]) where the foot may not be still, so the zero velocity the stride is
/// integrated to there is assumed, not detected, and the strides the fit integrates are not
/// those of the stride report.
pub(super) fn off_stance_warning(gait: &GaitPlan, windows: &[[usize; 2]]) -> Option<String> {
    // The stances are in order and apart: the one that may hold sample i is the first that
    // ends after it.
    let in_stance = |i: usize| {
        let k = gait.stances.partition_point(|p| p.end <= i);
        gait.stances.get(k).is_some_and(|p| p.start <= i)
    };
    let off: Vec<usize> = (0..windows.len())
        .filter(|&j| windows[j].iter().any(|&i| !in_stance(i)))
        .collect();
    (!off.is_empty()).then(|| {
        format!(
            "{} of the {} targets have an end outside every stance the detector found (targets \
             {}): each such end is taken at the quietest sample within {ANCHOR_SEARCH_S} s, \
             where the foot may not be still, and the zero velocity there is assumed; the \
             recording's strides between its {} stances are the ones detected. Check the \
             targets' times, or the stance detector's options",
            off.len(),
            windows.len(),
            numbered(&off),
            gait.anchors.len(),
        )
    })
}

/// Target numbers (from 0) as a reader counts them (from 1), runs joined: "1–22", "2, 5–7".
pub(super) fn numbered(indices: &[usize]) -> String {
    let mut runs: Vec<[usize; 2]> = Vec::new();
    for &k in indices {
        match runs.last_mut() {
            Some(run) if run[1] + 1 == k => run[1] = k,
            _ => runs.push([k, k]),
        }
    }
    runs.iter()
        .map(|&[a, b]| match b - a {
            0 => format!("{}", a + 1),
            1 => format!("{}, {}", a + 1, b + 1),
            _ => format!("{}–{}", a + 1, b + 1),
        })
        .collect::<Vec<_>>()
        .join(", ")
}

impl GaitPlan {
    /// Windows with each end in a stance moved to the stance's first sample: the foot does not
    /// move between two samples of one stance, so windows that end anywhere in it end at one
    /// place (a whole-recording target ends at the last stance's anchor, a last stride's target
    /// where its footfall was timed, later in the same stance).
    pub(super) fn windows_by_stance(&self, windows: &[[usize; 2]]) -> Vec<[usize; 2]> {
        let place = |i: usize| {
            let k = self.stances.partition_point(|p| p.end <= i);
            match self.stances.get(k) {
                Some(p) if p.start <= i => p.start,
                _ => i,
            }
        };
        windows.iter().map(|w| w.map(place)).collect()
    }
}

/// The windows of the targets: chained strides between the anchors nearest to each target's
/// start and end. A stride is prepared once, however many targets chain it: `chains[j]` indexes
/// target j's strides in `strides`, so memory grows with the recording's strides (and two end
/// strides a target), not with the targets' total length.
pub(super) struct TargetWindows {
    /// The method the strides are prepared for.
    pub(super) method: Method,
    pub(super) strides: Vec<StrideModel>,
    pub(super) chains: Vec<Vec<usize>>,
    pub(super) windows: Vec<[usize; 2]>,
}

/// Refuses a target that lies outside the recording (by more than the anchor search, 0.15 s):
/// its window would be clamped to the first or last stance and fitted as if it were there.
/// `span_s` is the recording's first and last sample's time.
pub(super) fn refuse_outside(targets: &[WindowTarget], span_s: [f64; 2]) -> Result<()> {
    let [first, last] = span_s;
    for (j, t) in targets.iter().enumerate() {
        if t.start_s < first - ANCHOR_SEARCH_S || t.end_s > last + ANCHOR_SEARCH_S {
            // Targets in milliseconds fall within the recording once divided by 1000.
            let in_ms = targets.iter().all(|t| {
                t.start_s / 1e3 >= first - ANCHOR_SEARCH_S
                    && t.end_s / 1e3 <= last + ANCHOR_SEARCH_S
            });
            return Err(Error::invalid(format!(
                "the target {} ({}–{} s) lies outside the recording ({first:.3}–{last:.3} \
                 s): targets are in the recording's own clock, its time column's (seconds){}",
                j + 1,
                Fixed(t.start_s, 3),
                Fixed(t.end_s, 3),
                if in_ms {
                    "; divided by 1000 every target falls within it: are they in milliseconds?"
                } else {
                    ""
                }
            )));
        }
    }
    Ok(())
}

pub(super) fn target_windows(
    gait: &Gait,
    targets: &[WindowTarget],
    method: Method,
) -> Result<TargetWindows> {
    refuse_outside(
        targets,
        [gait.start_s, gait.time_s(gait.norm.len().saturating_sub(1))],
    )?;
    let windows: Vec<[usize; 2]> = targets
        .iter()
        .map(|t| [gait.anchor_near(t.start_s), gait.anchor_near(t.end_s)])
        .collect();
    refuse_missed_stances(gait, targets, &windows)?;
    let anchors = target_chains(&gait.rests, gait.rate_hz, targets, &windows)?;
    let (strides, chains) = prepare_chains(&anchors, |a, b| gait.window(a, b, method))?;
    Ok(TargetWindows {
        method,
        strides,
        chains,
        windows,
    })
}

/// Refuses a target whose window holds a stride of the recording that spans a missed stance
/// ([`super::missed_stances`]): its strides would integrate across the stance, and the fit
/// would take two strides' error as one's. `allow_missed_stances` lets them through.
pub(super) fn refuse_missed_stances(
    gait: &GaitPlan,
    targets: &[WindowTarget],
    windows: &[[usize; 2]],
) -> Result<()> {
    if gait.options.allow_missed_stances {
        return Ok(());
    }
    let rows: Vec<[f64; 4]> = gait
        .anchors
        .windows(2)
        .map(|a| [gait.time_s(a[0]), gait.time_s(a[1]), 0.0, 0.0])
        .collect();
    let margin = (ANCHOR_SEARCH_S * gait.rate_hz).round() as usize;
    for (k, ratio) in super::duration_ratios(&rows).into_iter().enumerate() {
        let Some(ratio) = ratio.filter(|&r| r >= super::MISSED_STANCE_DURATION_RATIO) else {
            continue;
        };
        let (a, b) = (gait.anchors[k], gait.anchors[k + 1]);
        if let Some(j) = windows
            .iter()
            .position(|w| w[0] <= a + margin && b <= w[1] + margin)
        {
            return Err(Error::invalid(format!(
                "the target {} ({:.3}–{:.3} s) spans stride {} ({:.2}–{:.2} s), which lasts \
                 {ratio:.1} times its neighbours: a stance was missed there, and the target's \
                 strides would run across it; give targets that leave it out, or allow strides \
                 across missed stances",
                j + 1,
                targets[j].start_s,
                targets[j].end_s,
                k + 1,
                rows[k][0],
                rows[k][1],
            )));
        }
    }
    Ok(())
}

/// The anchors of each target's chain of strides, from its window (the anchors nearest its
/// start and end): S-independent and without samples, so that a recording read in chunks finds
/// the same ([`super::stream_fit`]). Refuses a window with no stride, two targets of the same
/// kind over the same strides, and a known displacement its strides cannot have.
pub(super) fn target_chains(
    rests: &[StillPeriod],
    rate_hz: f64,
    targets: &[WindowTarget],
    windows: &[[usize; 2]],
) -> Result<Vec<Vec<usize>>> {
    let margin = (ANCHOR_SEARCH_S * rate_hz).round() as usize;
    for (t, &[a, b]) in targets.iter().zip(windows) {
        if b <= a {
            return Err(Error::invalid(format!(
                "the target {:.3}–{:.3} s spans no stride between two stances",
                t.start_s, t.end_s
            )));
        }
    }
    // Evidence counted once (and checked before any stride is prepared): two targets of the
    // same kind over the same strides are one.
    for (j, w) in windows.iter().enumerate() {
        if let Some(k) =
            (0..j).find(|&k| windows[k] == *w && targets[k].horizontal == targets[j].horizontal)
        {
            return Err(Error::invalid(format!(
                "targets {} and {} ({:.3}–{:.3} s) span the same strides: the same evidence \
                 would count twice in S's interval; keep one",
                k + 1,
                j + 1,
                targets[j].start_s,
                targets[j].end_s
            )));
        }
    }
    targets
        .iter()
        .zip(windows)
        .map(|(t, &[a, b])| {
            // The rests in between are zero-velocity updates of a multi-stride target, at their
            // middles: the first and last rests' own anchors are at their edges (the foot may
            // already be moving there), which is right only where a recording starts or ends.
            let mut anchors = vec![a];
            anchors.extend(
                rests
                    .iter()
                    .map(|p| (p.start + p.end) / 2)
                    .filter(|&k| k > a + margin && k + margin < b),
            );
            anchors.push(b);
            check_target(t, anchors.len() - 1)?;
            Ok(anchors)
        })
        .collect()
}

/// The strides of the chains (anchors), each prepared once by `prepare(start, end)` however
/// many chains hold it: the strides, and each chain as indices into them.
pub(super) fn prepare_chains(
    anchors: &[Vec<usize>],
    mut prepare: impl FnMut(usize, usize) -> Result<StrideModel>,
) -> Result<(Vec<StrideModel>, Vec<Vec<usize>>)> {
    let mut strides = Vec::new();
    let mut prepared: std::collections::HashMap<[usize; 2], usize> = Default::default();
    let chains = anchors
        .iter()
        .map(|chain| {
            chain
                .windows(2)
                .map(|w| {
                    let key = [w[0], w[1]];
                    if let Some(&k) = prepared.get(&key) {
                        return Ok(k);
                    }
                    strides.push(prepare(w[0], w[1])?);
                    prepared.insert(key, strides.len() - 1);
                    Ok(strides.len() - 1)
                })
                .collect::<Result<Vec<usize>>>()
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((strides, chains))
}

/// A stride's displacement at one S: what chaining it needs.
#[derive(Clone, Copy)]
pub(super) struct StrideAt {
    /// World displacement X, Y, Z (m); the 2-D method's is (forward, 0, up).
    d_m: [f64; 3],
    /// The attitude (body → world) at the stride's end (3-D).
    attitude_end: UnitQuaternion<f64>,
}

impl StrideModel {
    /// The attitude (body → world) at the stride's first sample, from the gravity around it
    /// (the same for the 3-D strapdown and the smoother); the sagittal model has none.
    fn initial_attitude(&self) -> UnitQuaternion<f64> {
        match self {
            Self::Sagittal(_) => UnitQuaternion::identity(),
            Self::Spatial(m) => m.initial_attitude(),
            Self::Smoothed(m) => m.initial_attitude(),
        }
    }
}

impl TargetWindows {
    /// Every prepared stride's displacement at S, once however many targets chain it.
    pub(super) fn strides_at(&self, s: f64, scale: [f64; 3]) -> Vec<StrideAt> {
        let at = |d: Displacement3| StrideAt {
            d_m: d.d_m,
            attitude_end: d.attitude_end,
        };
        self.strides
            .iter()
            .map(|m| match m {
                StrideModel::Sagittal(m) => {
                    let d = m.displacement(s);
                    StrideAt {
                        d_m: [d.dx_m, 0.0, d.dz_m],
                        attitude_end: UnitQuaternion::identity(),
                    }
                }
                StrideModel::Spatial(m) => at(m.displacement(scale)),
                StrideModel::Smoothed(m) => at(m.displacement(scale)),
            })
            .collect()
    }

    /// (horizontal, vertical) of target j's chain of strides, from its strides at S
    /// ([`TargetWindows::strides_at`]). The vertical is the sum over strides. The horizontal
    /// is as the target says ([`Horizontal`]): in 3-D the net distance links the strides'
    /// world frames at each stance, turning stride k + 1 by the heading of
    /// `q_end(k)·q0(k + 1)⁻¹` (both attitudes are the same body at the same instant); the 2-D
    /// method knows no heading, so its strides add along the direction of progression.
    pub(super) fn chain_displacement(
        &self,
        j: usize,
        at: &[StrideAt],
        horizontal: Horizontal,
    ) -> (f64, f64) {
        let chain = &self.chains[j];
        if self.method == Method::Sagittal {
            return chain.iter().fold((0.0, 0.0), |(h, v), &k| {
                (h + at[k].d_m[0], v + at[k].d_m[2])
            });
        }
        let (mut path, mut net, mut dz) = (0.0, [0.0, 0.0], 0.0);
        let mut heading = 0.0_f64;
        for (i, &k) in chain.iter().enumerate() {
            let d = at[k].d_m;
            let (sin, cos) = heading.sin_cos();
            net[0] += cos * d[0] - sin * d[1];
            net[1] += sin * d[0] + cos * d[1];
            path += d[0].hypot(d[1]);
            dz += d[2];
            if let Some(&next) = chain.get(i + 1) {
                heading += heading_rad(
                    &(at[k].attitude_end * self.strides[next].initial_attitude().inverse()),
                );
            }
        }
        match horizontal {
            Horizontal::Net => (net[0].hypot(net[1]), dz),
            Horizontal::Path => (path, dz),
        }
    }
}

#[cfg(all(test, feature = "simulate"))]
mod tests {
    use super::*;
    use crate::simulate::{WalkConfig, simulate_walk};
    use crate::strides::GaitOptions;

    /// A total over strides that are each a target is left out, naming them; windows that
    /// overlap without tiling, a total of a component its strides do not know, and the strides
    /// themselves are kept.
    #[test]
    fn a_target_that_others_tile_is_redundant() {
        let t = |dx: Option<f64>, dz: Option<f64>| WindowTarget {
            start_s: 0.0,
            end_s: 1.0,
            dx_m: dx,
            dz_m: dz,
            horizontal: Horizontal::Path,
        };
        let (x, z, xz) = (
            t(Some(1.0), None),
            t(None, Some(0.2)),
            t(Some(1.0), Some(0.2)),
        );
        // Strides 0–10, 10–20, 20–30, a total 0–30.
        let strides = [[0, 10], [10, 20], [20, 30]];
        let with_total = |total: [usize; 2], kinds: [WindowTarget; 4]| {
            let mut w = strides.to_vec();
            w.push(total);
            redundant_targets(&w, &kinds)
        };
        assert_eq!(
            with_total([0, 30], [x, x, x, x]),
            [None, None, None, Some(vec![0, 1, 2])]
        );
        // Given first, the total is still the one left out.
        let w = [[0, 30], [0, 10], [10, 20], [20, 30]];
        assert_eq!(redundant_targets(&w, &[x, x, x, x])[0], Some(vec![1, 2, 3]));
        // Not tiled: a gap, a window past the total's end, a component the strides lack.
        assert_eq!(with_total([0, 25], [x, x, x, x])[3], None);
        assert_eq!(with_total([0, 30], [x, z, x, x])[3], None);
        assert_eq!(with_total([0, 30], [xz, xz, x, xz])[3], None);
        assert_eq!(
            with_total([0, 30], [xz, xz, xz, xz])[3],
            Some(vec![0, 1, 2])
        );
        // Sliding windows overlap (their evidence is counted by `independent_evidence`) but
        // tile nothing; the middle one is covered, not tiled.
        let sliding = [[0, 20], [10, 30], [20, 40]];
        assert_eq!(redundant_targets(&sliding, &[x, x, x]), [None, None, None]);
        // A total over the strides and a two-stride target over the first two: both are left
        // out, each named by the strides it spans (the total is tiled by the two-stride
        // target and the last stride, itself left out later).
        let w = [[0, 10], [10, 20], [20, 30], [0, 20], [0, 30]];
        let r = redundant_targets(&w, &[x, x, x, x, x]);
        assert_eq!(r, [None, None, None, Some(vec![0, 1]), Some(vec![0, 1, 2])]);
    }

    #[test]
    fn overlapping_targets_share_their_strides_and_chain_as_if_alone() {
        let config = WalkConfig {
            strides: 16,
            turn_deg: 10.0,
            ..WalkConfig::default()
        };
        let walk = simulate_walk(&config, 5).unwrap();
        let gait = Gait::new(&walk.recording, &GaitOptions::default()).unwrap();
        let strides = walk.strides.len();
        // Every window from stance i to stance j > i: n(n − 1)/2 overlapping targets, half of
        // them ending off the stance anchor (its own end stride).
        let times: Vec<f64> = gait.anchors.iter().map(|&k| gait.time_s(k)).collect();
        let targets: Vec<WindowTarget> = (0..times.len())
            .flat_map(|i| (i + 1..times.len()).map(move |j| (i, j)))
            .map(|(i, j)| WindowTarget {
                start_s: times[i],
                end_s: times[j] - 0.1 * ((i + j) % 2) as f64,
                dx_m: Some(1.2 * (j - i) as f64),
                dz_m: Some(0.0),
                horizontal: Horizontal::Net,
            })
            .collect();
        let tw = target_windows(&gait, &targets, Method::Spatial).unwrap();
        // Each stride prepared once: the walk's strides and one end stride a target that ends
        // off its anchor, against the ~800 its windows chain.
        let chained: usize = tw.chains.iter().map(Vec::len).sum();
        let off_anchor = targets.len().div_ceil(2);
        assert!(
            tw.strides.len() <= strides + off_anchor && 5 * tw.strides.len() < chained,
            "{} prepared, {chained} chained, {strides} strides",
            tw.strides.len()
        );
        // And each target's displacement is its own chain's, prepared alone.
        for method in [Method::Sagittal, Method::Spatial, Method::Smoothed] {
            let tw = target_windows(&gait, &targets, method).unwrap();
            let at = tw.strides_at(1.03, gait.scale(1.03));
            for (j, t) in targets.iter().enumerate().step_by(7) {
                let alone = target_windows(&gait, std::slice::from_ref(t), method).unwrap();
                let at_alone = alone.strides_at(1.03, gait.scale(1.03));
                for horizontal in [Horizontal::Net, Horizontal::Path] {
                    assert_eq!(
                        tw.chain_displacement(j, &at, horizontal),
                        alone.chain_displacement(0, &at_alone, horizontal),
                        "target {j}, {method:?}"
                    );
                }
            }
        }
    }
}
