//! Zero-phase low-pass filtering and integer decimation (docs/method.md, paper §2).
//!
//! The paper filters every channel with a second-order Butterworth low-pass (15 Hz), run
//! forward and backward (Matlab's `filtfilt`), and then decimates by keeping every q-th
//! sample. This module reproduces `scipy.signal.filtfilt(*scipy.signal.butter(2, fc, fs=fs), x)`
//! to better than 1e-12 relative to max|x| (see `tests/golden.rs`), and Matlab's shorter pad as
//! an option.
//!
//! # Why the coefficients are not `biquad`'s cookbook formula
//! `biquad::Coefficients::from_params(Type::LowPass, ..)` uses the Audio-EQ-Cookbook formula
//! `b0 = (1 − cos ω)/2/a0`. That subtraction cancels for low cut-offs: at 1 Hz and 1 kHz its
//! `b` coefficients are 7e-13 (relative) away from scipy's, and the DC gain of a biquad at
//! that cut-off amplifies a one-ulp change of `a1` to 6.5e-12 in the filtered signal. So the
//! coefficients here follow scipy's own route (analog prototype, pre-warping, bilinear
//! transform, zpk → tf), which reproduces scipy's `butter` bit for bit except where numpy's
//! vectorised `tan` differs from libm's by one ulp (only at high cut-offs, where the filter
//! is well conditioned). The filter itself runs in `biquad`'s `DirectForm2Transposed`, whose
//! update order is exactly that of scipy's `lfilter`.

use biquad::{Biquad, Coefficients, DirectForm2Transposed};

use crate::error::{Error, Num, Result, ensure_finite, ensure_positive};

/// The cut-off the paper uses (§2): 15 Hz.
pub const PAPER_CUTOFF_HZ: f64 = 15.0;

/// How `filtfilt` extends the signal at both ends before filtering.
///
/// Both extend by odd reflection (`2·x[0] − x[k]`) and start each pass from the filter's
/// steady state for the first sample (`lfilter_zi`); they differ only in the pad length.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Padding {
    /// scipy's default: `padlen = 3·max(len(a), len(b)) = 9` for a biquad.
    #[default]
    Scipy,
    /// Matlab's `filtfilt` (the paper's tool): `3·(nfilt − 1) = 6` for a biquad.
    Matlab,
}

impl Padding {
    /// The number of samples added at each end.
    pub fn pad_len(self) -> usize {
        match self {
            Self::Scipy => 9,
            Self::Matlab => 6,
        }
    }
}

impl std::str::FromStr for Padding {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "scipy" | "odd" => Ok(Self::Scipy),
            "matlab" => Ok(Self::Matlab),
            other => Err(Error::invalid(format!(
                "unknown padding '{other}': expected 'scipy' or 'matlab'"
            ))),
        }
    }
}

/// The lowest cut-off as a fraction of the Nyquist frequency (0.05 Hz at 1 kHz).
pub const MIN_NORMALIZED_CUTOFF: f64 = 1e-4;

/// Second-order Butterworth low-pass coefficients, as `scipy.signal.butter(2, cutoff_hz,
/// fs=rate_hz)` computes them.
///
/// Port of scipy's `buttap` → `lp2lp_zpk` → `bilinear_zpk` → `zpk2tf` (BSD-3-Clause,
/// Copyright (c) 2001-2002 Enthought, Inc. and 2003- SciPy Developers), with the same
/// operation order, including numpy's complex division (Smith's method):
///
/// `p = ω_w·(−e^{∓jπ/4})`, `ω_w = 4·tan(π·fc/fs)`, `p_z = (4 + p)/(4 − p)`,
/// `k = ω_w²·Re(1/∏(4 − p))`, `b = k·[1, 2, 1]`, `a = [1, −2 Re p_z, |p_z|²]`.
///
/// Errors when `cutoff_hz` is not in (0, rate_hz/2), or so low against the rate (below
/// [`MIN_NORMALIZED_CUTOFF`] of the Nyquist frequency) that the filter is numerically void.
pub fn butter_lowpass(cutoff_hz: f64, rate_hz: f64) -> Result<Coefficients<f64>> {
    ensure_positive("sampling rate (Hz)", rate_hz)?;
    ensure_positive("cut-off frequency (Hz)", cutoff_hz)?;
    let nyquist = rate_hz / 2.0;
    if cutoff_hz >= nyquist {
        return Err(Error::invalid(format!(
            "cut-off {cutoff_hz} Hz is at or above the Nyquist frequency {nyquist} Hz of a \
             {rate_hz} Hz signal",
            cutoff_hz = Num(cutoff_hz),
            nyquist = Num(nyquist),
            rate_hz = Num(rate_hz)
        )));
    }
    // scipy normalises to fs = 2 (Wn = 2·fc/fs), pre-warps with fs2 = 2·fs = 4.
    let wn = 2.0 * cutoff_hz / rate_hz;
    if wn < MIN_NORMALIZED_CUTOFF {
        return Err(Error::invalid(format!(
            "cut-off {cutoff_hz} Hz is too low for a {rate_hz} Hz signal: below {} of the \
             Nyquist frequency the filter's poles sit so near 1 that its state loses every digit \
             (scipy returns NaN there); low-pass at a higher cut-off, or not at all",
            MIN_NORMALIZED_CUTOFF,
            cutoff_hz = Num(cutoff_hz),
            rate_hz = Num(rate_hz)
        )));
    }
    let fs = 2.0;
    let warped = 2.0 * fs * (std::f64::consts::PI * wn / fs).tan();
    // buttap(2): p = -exp(1j·π·m/4), m = -1, 1.
    let poles = [-1.0_f64, 1.0].map(|m| {
        let angle = std::f64::consts::PI * m / 4.0;
        Complex::new(-angle.cos(), -angle.sin()).scale(warped)
    });
    let k = warped * warped;
    let fs2 = 2.0 * fs;
    let four = Complex::new(fs2, 0.0);
    let pz = poles.map(|p| (four + p).div(four - p));
    let denominator = (four - poles[0]).mul(four - poles[1]);
    let kz = k * Complex::new(1.0, 0.0).div(denominator).re;
    // np.poly(pz) = convolve([1, -p0], [1, -p1]) = [1, -p1 + -p0, p0·p1].
    let a1 = -pz[1].re + -pz[0].re;
    let a2 = pz[0].mul(pz[1]).re;
    Ok(Coefficients {
        a1,
        a2,
        b0: kz,
        b1: kz * 2.0,
        b2: kz,
    })
}

/// The Butterworth low-pass of any supported order. Only order 2 (the paper's) is supported;
/// other orders are an error rather than a silent substitute.
pub fn butter_lowpass_order(
    order: usize,
    cutoff_hz: f64,
    rate_hz: f64,
) -> Result<Coefficients<f64>> {
    if order != 2 {
        return Err(Error::invalid(format!(
            "Butterworth order {order} is not supported; gaitcal implements the paper's \
             order 2"
        )));
    }
    butter_lowpass(cutoff_hz, rate_hz)
}

/// The steady-state initial conditions of a biquad for a unit step, as `scipy.signal.lfilter_zi`:
/// solve `(I − Aᵀ)·zi = b[1:] − a[1:]·b0` with the 2×2 system solved by LU with partial
/// pivoting in LAPACK's operation order.
pub fn lfilter_zi(c: &Coefficients<f64>) -> [f64; 2] {
    // I - companion(a).T = [[1 + a1, -1], [a2, 1]]
    let mut m = [[1.0 + c.a1, -1.0], [c.a2, 1.0]];
    let mut rhs = [c.b1 - c.a1 * c.b0, c.b2 - c.a2 * c.b0];
    if m[1][0].abs() > m[0][0].abs() {
        m.swap(0, 1);
        rhs.swap(0, 1);
    }
    let l = m[1][0] * (1.0 / m[0][0]);
    let u11 = m[1][1] - l * m[0][1];
    let y1 = rhs[1] - rhs[0] * l;
    let x1 = y1 / u11;
    let x0 = (rhs[0] - x1 * m[0][1]) / m[0][0];
    [x0, x1]
}

/// Forward–backward (zero-phase) filtering with a biquad, as `scipy.signal.filtfilt(b, a, x)`
/// (padtype `'odd'`) or Matlab's `filtfilt`.
///
/// The signal is extended at each end by odd reflection, filtered forward from the steady state
/// `zi·x_ext[0]`, reversed, filtered again from `zi·y[-1]`, reversed, and the pads removed.
/// A signal of length ≤ the pad length is an error, never a silent pass-through.
pub fn filtfilt(x: &[f64], coefficients: &Coefficients<f64>, padding: Padding) -> Result<Vec<f64>> {
    let [y] = filtfilt_many([x], coefficients, padding)?;
    Ok(y)
}

/// [`filtfilt`] of `N` signals of one length at once. Each signal gets exactly the operations
/// [`filtfilt`] would give it (so the same bits); running the `N` recursions in lockstep hides
/// the latency of each one's feedback loop.
pub fn filtfilt_many<const N: usize>(
    xs: [&[f64]; N],
    coefficients: &Coefficients<f64>,
    padding: Padding,
) -> Result<[Vec<f64>; N]> {
    let pad = padding.pad_len();
    let n = xs.first().map_or(0, |x| x.len());
    for x in xs {
        if x.len() != n {
            return Err(Error::LengthMismatch {
                what: "signal".into(),
                expected: n,
                found: x.len(),
            });
        }
        ensure_finite("signal", x)?;
    }
    if n <= pad {
        return Err(Error::TooShort {
            what: format!("signal for zero-phase filtering ({padding:?} padding)"),
            len: n,
            min: pad + 1,
        });
    }
    let mut ext: Vec<[f64; N]> = Vec::with_capacity(n + 2 * pad);
    ext.extend((1..=pad).rev().map(|i| xs.map(|x| 2.0 * x[0] - x[i])));
    ext.extend((0..n).map(|i| xs.map(|x| x[i])));
    ext.extend((1..=pad).map(|i| xs.map(|x| 2.0 * x[n - 1] - x[n - 1 - i])));

    let zi = lfilter_zi(coefficients);
    let mut stages = [DirectForm2Transposed::<f64>::new(*coefficients); N];
    let start = ext[0];
    for (stage, x0) in stages.iter_mut().zip(start) {
        stage.s1 = zi[0] * x0;
        stage.s2 = zi[1] * x0;
    }
    for row in ext.iter_mut() {
        for (v, stage) in row.iter_mut().zip(stages.iter_mut()) {
            *v = stage.run(*v);
        }
    }
    let end = ext[ext.len() - 1];
    for (stage, y0) in stages.iter_mut().zip(end) {
        stage.s1 = zi[0] * y0;
        stage.s2 = zi[1] * y0;
    }
    for row in ext.iter_mut().rev() {
        for (v, stage) in row.iter_mut().zip(stages.iter_mut()) {
            *v = stage.run(*v);
        }
    }
    let kept = &ext[pad..pad + n];
    Ok(std::array::from_fn(|c| {
        kept.iter().map(|row| row[c]).collect()
    }))
}

/// The paper's zero-phase low-pass: second-order Butterworth at `cutoff_hz`, forward and
/// backward.
pub fn zero_phase_lowpass(
    x: &[f64],
    rate_hz: f64,
    cutoff_hz: f64,
    padding: Padding,
) -> Result<Vec<f64>> {
    let c = butter_lowpass(cutoff_hz, rate_hz)?;
    filtfilt(x, &c, padding)
}

/// The integer factor q that takes `from_hz` to `to_hz`; an error unless it divides exactly
/// (to 1e-9 relative, so that a rate inferred from printed timestamps still qualifies).
pub fn decimation_factor(from_hz: f64, to_hz: f64) -> Result<usize> {
    ensure_positive("input rate (Hz)", from_hz)?;
    ensure_positive("output rate (Hz)", to_hz)?;
    let ratio = from_hz / to_hz;
    let q = ratio.round();
    if q < 1.0 || (ratio - q).abs() > 1e-9 * ratio {
        return Err(Error::invalid(format!(
            "cannot decimate {from_hz} Hz to {to_hz} Hz: the factor {ratio:.6} is not a whole \
             number",
            from_hz = Num(from_hz),
            to_hz = Num(to_hz)
        )));
    }
    Ok(q as usize)
}

/// Keeps every q-th sample, starting at index 0 (docs/method.md). The signal must already be
/// low-passed below the new Nyquist frequency; in the pipeline the 15 Hz filter does this.
pub fn decimate(x: &[f64], q: usize) -> Result<Vec<f64>> {
    if q == 0 {
        return Err(Error::invalid("decimation factor must be at least 1"));
    }
    if x.is_empty() {
        return Err(Error::TooShort {
            what: "signal to decimate".into(),
            len: 0,
            min: 1,
        });
    }
    Ok(x.iter().step_by(q).copied().collect())
}

/// The length of `decimate(x, q)` for `x.len() == n`: ⌈n/q⌉.
pub fn decimated_len(n: usize, q: usize) -> usize {
    n.div_ceil(q.max(1))
}

/// Just enough complex arithmetic for the bilinear transform, with numpy's operation order.
#[derive(Debug, Clone, Copy)]
struct Complex {
    re: f64,
    im: f64,
}

impl Complex {
    fn new(re: f64, im: f64) -> Self {
        Self { re, im }
    }
    fn scale(self, k: f64) -> Self {
        Self::new(self.re * k, self.im * k)
    }
    fn mul(self, o: Self) -> Self {
        Self::new(
            self.re * o.re - self.im * o.im,
            self.re * o.im + self.im * o.re,
        )
    }
    /// numpy's complex division (Smith's algorithm), operation for operation.
    fn div(self, o: Self) -> Self {
        if o.re.abs() >= o.im.abs() {
            let rat = o.im / o.re;
            let scl = 1.0 / (o.re + o.im * rat);
            Self::new(
                (self.re + self.im * rat) * scl,
                (self.im - self.re * rat) * scl,
            )
        } else {
            let rat = o.re / o.im;
            let scl = 1.0 / (o.im + o.re * rat);
            Self::new(
                (self.re * rat + self.im) * scl,
                (self.im * rat - self.re) * scl,
            )
        }
    }
}

impl std::ops::Add for Complex {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.re + o.re, self.im + o.im)
    }
}

impl std::ops::Sub for Complex {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.re - o.re, self.im - o.im)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use biquad::{Q_BUTTERWORTH_F64, ToHertz, Type};

    #[test]
    fn coefficients_match_the_design_note_values() {
        // docs/method.md: butter(2, 15, fs=1000) from scipy.
        let c = butter_lowpass(15.0, 1000.0).unwrap();
        let b = [
            0.0020805671354922925,
            0.004161134270984585,
            0.0020805671354922925,
        ];
        let a = [-1.866892279711715, 0.875214548253684];
        for (got, want) in [c.b0, c.b1, c.b2, c.a1, c.a2]
            .iter()
            .zip(b.iter().chain(a.iter()))
        {
            assert!((got - want).abs() <= 1e-15 * want.abs(), "{got} vs {want}");
        }
    }

    #[test]
    fn biquad_cookbook_agrees_at_15_hz_but_not_bitwise_at_1_hz() {
        // Documents why the coefficients are computed the scipy way (module docs).
        let ours = butter_lowpass(15.0, 1000.0).unwrap();
        let cookbook = Coefficients::<f64>::from_params(
            Type::LowPass,
            1000.0.hz(),
            15.0.hz(),
            Q_BUTTERWORTH_F64,
        )
        .unwrap();
        assert!((ours.b0 - cookbook.b0).abs() < 1e-14 * ours.b0);
        assert!((ours.a1 - cookbook.a1).abs() < 1e-14);
        let ours = butter_lowpass(1.0, 1000.0).unwrap();
        let cookbook = Coefficients::<f64>::from_params(
            Type::LowPass,
            1000.0.hz(),
            1.0.hz(),
            Q_BUTTERWORTH_F64,
        )
        .unwrap();
        assert!((ours.b0 - cookbook.b0).abs() > 1e-14 * ours.b0);
    }

    #[test]
    fn unit_dc_gain() {
        for (fc, fs) in [(15.0, 1000.0), (1.0, 100.0), (40.0, 100.0)] {
            let c = butter_lowpass(fc, fs).unwrap();
            let gain = (c.b0 + c.b1 + c.b2) / (1.0 + c.a1 + c.a2);
            assert!((gain - 1.0).abs() < 1e-11, "{fc} {fs}: {gain}");
        }
    }

    #[test]
    fn zi_is_the_steady_state_of_a_unit_step() {
        let c = butter_lowpass(15.0, 1000.0).unwrap();
        let zi = lfilter_zi(&c);
        let mut f = DirectForm2Transposed::<f64>::new(c);
        f.s1 = zi[0];
        f.s2 = zi[1];
        for _ in 0..100 {
            assert!((f.run(1.0) - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn impossible_parameters_are_errors() {
        assert!(butter_lowpass(50.0, 100.0).is_err());
        assert!(butter_lowpass(60.0, 100.0).is_err());
        assert!(butter_lowpass(0.0, 100.0).is_err());
        assert!(butter_lowpass(f64::NAN, 100.0).is_err());
        assert!(butter_lowpass(10.0, -1.0).is_err());
        assert!(butter_lowpass_order(4, 10.0, 100.0).is_err());
        let c = butter_lowpass(15.0, 1000.0).unwrap();
        assert!(matches!(
            filtfilt(&[1.0; 9], &c, Padding::Scipy),
            Err(Error::TooShort { .. })
        ));
        assert!(filtfilt(&[1.0; 10], &c, Padding::Scipy).is_ok());
        assert!(matches!(
            filtfilt(&[1.0; 6], &c, Padding::Matlab),
            Err(Error::TooShort { .. })
        ));
        assert!(filtfilt(&[1.0; 7], &c, Padding::Matlab).is_ok());
        let mut x = vec![0.0; 50];
        x[20] = f64::NAN;
        assert!(matches!(
            filtfilt(&x, &c, Padding::Scipy),
            Err(Error::NonFinite { index: 20, .. })
        ));
        assert!(decimation_factor(1000.0, 300.0).is_err());
        assert!(decimation_factor(100.0, 200.0).is_err());
        assert_eq!(decimation_factor(1000.0, 200.0).unwrap(), 5);
        assert_eq!(decimation_factor(1000.000000001, 500.0).unwrap(), 2);
        assert!(decimate(&[], 2).is_err());
        assert!(decimate(&[1.0], 0).is_err());
        assert!("nope".parse::<Padding>().is_err());
    }

    #[test]
    fn filtering_together_gives_the_same_bits_as_one_by_one() {
        let c = butter_lowpass(15.0, 1000.0).unwrap();
        let a: Vec<f64> = (0..300).map(|i| (i as f64 * 0.1).sin() + 1310.0).collect();
        let b: Vec<f64> = (0..300).map(|i| (i % 17) as f64).collect();
        let [ya, yb] = filtfilt_many([&a, &b], &c, Padding::Scipy).unwrap();
        assert_eq!(ya, filtfilt(&a, &c, Padding::Scipy).unwrap());
        assert_eq!(yb, filtfilt(&b, &c, Padding::Scipy).unwrap());
        assert!(matches!(
            filtfilt_many([&a[..], &b[..10]], &c, Padding::Scipy),
            Err(Error::LengthMismatch { .. })
        ));
    }

    #[test]
    fn decimate_keeps_every_qth_sample_from_zero() {
        let x: Vec<f64> = (0..10).map(f64::from).collect();
        assert_eq!(decimate(&x, 3).unwrap(), vec![0.0, 3.0, 6.0, 9.0]);
        assert_eq!(decimated_len(10, 3), 4);
    }
}
