//! Gyroscope sensitivity from a known rotation (paper §3.1): still, turn, still;
//! `S = ∫(V − V₀) dt / angle`, with the offset V₀ from the still period before the turn (or from
//! named still sections of a session).

use serde::Serialize;

use crate::error::{Error, Num, Result, ensure_finite, ensure_positive};
use crate::segment::{StillConfig, motion_window, period_mean, still_periods_scaled};
use crate::stats::mean;
use crate::strapdown::cumulative_trapezoid;
use crate::units::Unit;

/// What a known-angle gyroscope calibration found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurnCalibration {
    /// S = ∫(V − V₀) dt / angle, in unit/(deg/s).
    pub sensitivity_per_dps: f64,
    /// The offset V₀ subtracted (unit).
    pub offset: f64,
    /// ∫(V − V₀) dt over the turn (unit·s).
    pub integral: f64,
    /// The known angle (deg).
    pub angle_deg: f64,
    /// The mean output in the still period after the turn (unit), when segmented: a drift
    /// check on the offset.
    pub offset_after: Option<f64>,
    /// The integration window (s from the recording's start), when segmented.
    pub window_s: Option<[f64; 2]>,
}

impl TurnCalibration {
    /// The angle the turn integrates to at sensitivity `s` (deg): with the lab's old value
    /// or the nominal, this shows the error the calibration removes.
    pub fn angle_at(&self, sensitivity_per_dps: f64) -> f64 {
        self.integral / sensitivity_per_dps
    }
}

/// Gyroscope sensitivity from a known rotation (paper §3.1): integrate the offset-corrected
/// output over the turn by the trapezoid and divide by the known angle,
/// `S = ∫(V − V₀) dt / angle_deg`.
pub fn sensitivity_from_turn(
    turn: &[f64],
    rate_hz: f64,
    offset: f64,
    angle_deg: f64,
) -> Result<TurnCalibration> {
    if turn.len() < 2 {
        return Err(Error::TooShort {
            what: "gyroscope turn".into(),
            len: turn.len(),
            min: 2,
        });
    }
    ensure_finite("gyroscope turn", turn)?;
    ensure_positive("sampling rate (Hz)", rate_hz)?;
    if !offset.is_finite() {
        return Err(Error::invalid("gyroscope offset must be finite"));
    }
    if !(angle_deg.is_finite() && angle_deg != 0.0) {
        return Err(Error::invalid(format!(
            "the known angle must be finite and non-zero, got {angle_deg}",
            angle_deg = Num(angle_deg)
        )));
    }
    let corrected: Vec<f64> = turn.iter().map(|v| v - offset).collect();
    let integral = cumulative_trapezoid(&corrected, 1.0 / rate_hz)
        .last()
        .copied()
        .unwrap_or(0.0);
    let sensitivity = integral / angle_deg;
    if sensitivity <= 0.0 {
        return Err(Error::invalid(format!(
            "the turn integrates to {integral} unit·s, of the opposite sign to the known angle \
             {angle_deg}°: is the sign of the angle right?",
            integral = Num(integral),
            angle_deg = Num(angle_deg)
        )));
    }
    Ok(TurnCalibration {
        sensitivity_per_dps: sensitivity,
        offset,
        integral,
        angle_deg,
        offset_after: None,
        window_s: None,
    })
}

/// The known-angle calibration of a whole recording: still, one turn, still. The still
/// periods come from the gyroscope alone (at the nominal sensitivity `nominal_per_dps`); the
/// offset is the mean of the first, and the turn is integrated from its end to the start of the
/// last (paper §3.1).
pub fn calibrate_turn(
    gyro: &[f64],
    unit: Unit,
    rate_hz: f64,
    nominal_per_dps: f64,
    angle_deg: f64,
    still: &StillConfig,
) -> Result<TurnCalibration> {
    ensure_positive("nominal sensitivity", nominal_per_dps)?;
    let to_dps = unit.gyro_to_radps().to_degrees() / nominal_per_dps;
    let periods = still_periods_scaled(gyro, to_dps, None, rate_hz, 1.0, still)?;
    let motion = motion_window(&periods, gyro.len(), rate_hz, still, "gyroscope turn")?;
    let offset = period_mean(gyro, motion.initial);
    let mut cal = sensitivity_from_turn(&gyro[motion.window.clone()], rate_hz, offset, angle_deg)?;
    cal.offset_after = Some(period_mean(gyro, motion.last));
    cal.window_s = Some([
        motion.window.start as f64 / rate_hz,
        (motion.window.end - 1) as f64 / rate_hz,
    ]);
    Ok(cal)
}

/// The largest share of a turn's peak rate that its first and last samples may keep. A turn
/// section runs from rest to rest (the imucal session's end at 0.2 % of their peaks); one cut
/// mid-turn starts or ends at a large share of it (30 % for `z_rot` cut to 9300..9400) and
/// misses the angle turned outside it.
pub const TURN_END_FRACTION: f64 = 0.05;

/// An error unless a turn section's rates (|ω − offset| per sample, rad/s) are still at both
/// ends against its peak ([`TURN_END_FRACTION`]); `name` names the section.
pub(crate) fn check_turn_ends(name: &str, rates: &[f64]) -> Result<()> {
    let (Some(&first), Some(&last)) = (rates.first(), rates.last()) else {
        return Ok(());
    };
    if rates.len() < 3 {
        return Err(Error::invalid(format!(
            "the turn section {name} has {} samples: a turn runs from rest to rest",
            rates.len()
        )));
    }
    let peak = rates.iter().copied().fold(0.0, f64::max);
    if first.max(last) > TURN_END_FRACTION * peak {
        let end = if first >= last { "starts" } else { "ends" };
        return Err(Error::invalid(format!(
            "the turn section {name} {end} while turning ({:.1} deg/s at its first sample, \
             {:.1} at its last, {:.1} at its peak): a turn runs from rest to rest, else the \
             angle turned outside the section is missed",
            first.to_degrees(),
            last.to_degrees(),
            peak.to_degrees()
        )));
    }
    Ok(())
}

/// The known-angle calibration of a turn given by its sample range, with the offset from
/// still sample ranges (the static poses of a Ferraris session): `S = ∫(ω − ω̄_still) dt / angle`.
pub fn calibrate_turn_window(
    gyro: &[f64],
    rate_hz: f64,
    turn: std::ops::Range<usize>,
    still: &[std::ops::Range<usize>],
    angle_deg: f64,
) -> Result<TurnCalibration> {
    let n = gyro.len();
    if turn.end > n || still.iter().any(|r| r.end > n || r.start >= r.end) || turn.start >= turn.end
    {
        return Err(Error::invalid(format!(
            "a sample range lies outside the recording of {n} samples"
        )));
    }
    let still_samples: Vec<f64> = still
        .iter()
        .flat_map(|r| gyro[r.clone()].iter().copied())
        .collect();
    let offset = if still_samples.is_empty() {
        0.0
    } else {
        mean(&still_samples)
    };
    let rates: Vec<f64> = gyro[turn.clone()]
        .iter()
        .map(|w| (w - offset).abs())
        .collect();
    check_turn_ends(&format!("{}..{}", turn.start, turn.end), &rates)?;
    let mut cal = sensitivity_from_turn(&gyro[turn.clone()], rate_hz, offset, angle_deg)?;
    cal.window_s = Some([turn.start as f64 / rate_hz, (turn.end - 1) as f64 / rate_hz]);
    Ok(cal)
}
