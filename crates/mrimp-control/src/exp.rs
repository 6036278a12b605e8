//! `exp` for the fuzzy memberships: one range reduction and one short rational kernel, inline.
//!
//! [`crate::fuzzy::FuzzySets::memberships`] needs one exponential per input and tick
//! (u = e^{−2k|x|} of eqs. 13–16, exponent in [−345, 0]); libm's `exp` cost about 51
//! instructions per call with its wrapper, a call the compiler cannot see through. This version
//! reduces x = k·ln 2 + r (Cody–Waite, |r| ≤ ln2/2) and evaluates fdlibm's `__ieee754_exp`
//! kernel (same coefficients, error < 1 ulp), then scales by 2^k through the exponent bits.
//! Outside |x| ≤ [`LIMIT`], or for non-finite input, it defers to the standard library.
//! Agreement with `f64::exp` is checked to 1 ulp below.

/// ln 2 = LN2_HI + LN2_LO; LN2_HI has 32 significant bits, so `k·LN2_HI` is exact for
/// |k| < 2²¹ and `x − k·LN2_HI` is exact (Sterbenz) (fdlibm's `ln2HI`, `ln2LO`).
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
const INV_LN2: f64 = std::f64::consts::LOG2_E;
/// Largest |x| evaluated here: k = round(x/ln 2) stays within ±1010, so 2^k and the result
/// (2^k times a factor in [0.7, 1.42]) are normal numbers and the scaling is exact.
pub(crate) const LIMIT: f64 = 700.0;
/// 1.5·2⁵²: adding and subtracting it rounds to the nearest integer (`f64::round` is a libm
/// call on baseline x86-64), and the sum carries k in its low mantissa bits.
const TO_INT: f64 = 6_755_399_441_055_744.0;

/// fdlibm's Remez coefficients of `R(r²) ≈ r·(e^r + 1)/(e^r − 1)` on [0, 0.347] (error < 2⁻⁵⁹).
const P1: f64 = 1.666_666_666_666_660_2e-1;
const P2: f64 = -2.777_777_777_701_559_3e-3;
const P3: f64 = 6.613_756_321_437_934e-5;
const P4: f64 = -1.653_390_220_546_525_2e-6;
const P5: f64 = 4.138_136_797_057_238_5e-8;

/// `e^x`, within 1 ulp of `f64::exp` for |x| ≤ [`LIMIT`] (tested), the same bits as
/// `f64::exp` beyond it and for NaN.
#[inline(always)]
pub(crate) fn exp(x: f64) -> f64 {
    // false for NaN and ±∞ as well as for |x| > LIMIT: one comparison for every fallback
    if x.abs() <= LIMIT {
        reduced_exp(x)
    } else {
        x.exp()
    }
}

/// [`exp`] for finite |x| ≤ LIMIT: branch-free, so a loop of them vectorises.
#[inline(always)]
pub(crate) fn reduced_exp(x: f64) -> f64 {
    let shifted = x * INV_LN2 + TO_INT;
    let k = shifted - TO_INT;
    let hi = x - k * LN2_HI;
    let lo = k * LN2_LO;
    let r = hi - lo;
    let t = r * r;
    // e^r = 1 + 2r/(R(r²) − r) with R(z) = 2 + z·P(z): written as fdlibm does, so that the
    // leading 1 is added last and the low part of the reduction enters uncancelled
    let c = r - t * (P1 + t * (P2 + t * (P3 + t * (P4 + t * P5))));
    let y = 1.0 - ((lo - (r * c) / (2.0 - c)) - hi);
    // the low 12 bits of `shifted` are k (two's complement); k + 1023 ∈ [13, 2033] is the
    // biased exponent of 2^k, and the shift drops everything above it
    let scale = f64::from_bits(shifted.to_bits().wrapping_add(1023) << 52);
    y * scale
}

#[cfg(test)]
mod tests {
    use super::{exp, LIMIT};

    /// |a − b| in units in the last place of b (both positive and normal here).
    fn ulps(a: f64, b: f64) -> u64 {
        a.to_bits().abs_diff(b.to_bits())
    }

    fn worst_over(points: impl IntoIterator<Item = f64>) -> (u64, usize) {
        let mut worst = 0;
        let mut n = 0;
        for x in points {
            let d = ulps(exp(x), x.exp());
            assert!(d <= 1, "exp({x:e}): {:e} vs {:e}", exp(x), x.exp());
            worst = worst.max(d);
            n += 1;
        }
        (worst, n)
    }

    /// 10⁶ evenly spread points of the memberships' range [−345, 0] and 10⁶ of [−LIMIT, LIMIT],
    /// within 1 ulp of libm.
    #[test]
    fn agrees_with_libm_on_a_grid() {
        let n = 1_000_000;
        let (w, _) = worst_over((0..=n).map(|i| -345.0 * i as f64 / n as f64));
        assert!(w <= 1);
        let (w, _) = worst_over((0..=n).map(|i| LIMIT * (2.0 * i as f64 / n as f64 - 1.0)));
        assert!(w <= 1);
    }

    /// The edges (0, ±LIMIT, −345), tiny and subnormal arguments, and arguments on both sides
    /// of every change of k = round(x/ln 2) in [−LIMIT, LIMIT] (x = (j + ½)·ln 2 and its
    /// neighbouring doubles), within 1 ulp.
    #[test]
    fn agrees_with_libm_at_the_edges() {
        let mut points = vec![
            0.0,
            -0.0,
            -345.0,
            LIMIT,
            -LIMIT,
            1e-300,
            -1e-300,
            f64::MIN_POSITIVE,
            -5e-324,
            1e-17,
            -1e-17,
            1e-9,
            -1e-9,
            f64::EPSILON,
            -f64::EPSILON,
        ];
        let ln2 = std::f64::consts::LN_2;
        for j in -1011..=1010 {
            let x = (j as f64 + 0.5) * ln2;
            if x.abs() > LIMIT {
                continue;
            }
            let mut below = x;
            let mut above = x;
            for _ in 0..4 {
                points.push(below);
                points.push(above);
                below = f64::from_bits(below.to_bits() - 1);
                above = f64::from_bits(above.to_bits() + 1);
            }
            points.push(j as f64 * ln2); // r ≈ 0
        }
        let points: Vec<f64> = points.into_iter().filter(|x| x.abs() <= LIMIT).collect();
        let (w, n) = worst_over(points);
        assert!(w <= 1 && n > 16_000);
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(-0.0), 1.0);
    }

    /// Beyond ±LIMIT, for ±∞ and NaN: the standard library's bits.
    #[test]
    fn falls_back_bit_for_bit() {
        for x in [
            f64::from_bits(LIMIT.to_bits() + 1),
            -f64::from_bits(LIMIT.to_bits() + 1),
            700.5,
            -745.0,
            -746.0,
            709.9,
            710.0,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            assert_eq!(exp(x).to_bits(), x.exp().to_bits(), "{x:e}");
        }
    }
}
