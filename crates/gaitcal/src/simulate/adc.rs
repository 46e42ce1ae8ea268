//! The analog-to-digital converter of the simulated sensor.

/// A uniform ADC: `bits` over `[lo, hi]` (in the unit of the values), rounding to the nearest
/// code and clipping at the rails.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Adc {
    /// Resolution in bits.
    pub bits: u32,
    /// The input that reads code 0.
    pub lo: f64,
    /// The input that reads the top code.
    pub hi: f64,
}

impl Adc {
    /// The paper's acquisition: 12 bits; here over 0–5000 mV (a 5 V single-supply board).
    pub const PAPER_12BIT_MV: Adc = Adc {
        bits: 12,
        lo: 0.0,
        hi: 5000.0,
    };

    /// The highest code, 2^bits − 1.
    pub fn top_code(&self) -> u32 {
        (1u32 << self.bits.min(31)) - 1
    }

    /// The input step of one code.
    pub fn lsb(&self) -> f64 {
        (self.hi - self.lo) / f64::from(self.top_code())
    }

    /// The code for an input, clipped to the rails.
    pub fn code(&self, v: f64) -> u32 {
        let c = ((v - self.lo) / self.lsb()).round();
        c.clamp(0.0, f64::from(self.top_code())) as u32
    }

    /// The input a code stands for.
    pub fn value(&self, code: u32) -> f64 {
        self.lo + f64::from(code) * self.lsb()
    }

    /// Quantise an input (code, then back to the input's unit).
    pub fn quantize(&self, v: f64) -> f64 {
        self.value(self.code(v))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adc_rounds_and_clips() {
        let adc = Adc::PAPER_12BIT_MV;
        assert_eq!(adc.top_code(), 4095);
        assert_eq!(adc.code(-5.0), 0);
        assert_eq!(adc.code(6000.0), 4095);
        assert!((adc.quantize(1310.0) - 1310.0).abs() <= adc.lsb() / 2.0);
    }
}
