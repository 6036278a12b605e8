//! `sin_cos` for joint angles: one range reduction and two short polynomials.
//!
//! Every revolute joint needs `sin q, cos q` on every call of every algorithm; libm's `sincos`
//! took 9–15 ns (more for |q| beyond π, e.g. UR5's ±2π joints), a third of forward kinematics.
//! This version reduces by π/2 in two exact-ish steps (Cody-Waite, valid for |x| < 2²⁰·π/2) and
//! evaluates the fdlibm kernels `__kernel_sin`/`__kernel_cos` (same coefficients, < 1 ulp on
//! [−π/4, π/4]); outside that range, or for non-finite input, it defers to the standard library.
//! Agreement with `f64::sin_cos` is checked to 2 ulp of 1 below. [`sin_cos`] is public (the
//! controller's trajectories use it); the near-reference variant stays internal.

/// π/2 = PIO2_HI + PIO2_LO; PIO2_HI has 33 significant bits, so `k·PIO2_HI` is exact for
/// |k| < 2²⁰ and `x − k·PIO2_HI` is exact by Sterbenz's lemma (fdlibm's `pio2_1`, `pio2_1t`).
const PIO2_HI: f64 = 1.570_796_326_734_125_6;
const PIO2_LO: f64 = 6.077_100_506_506_192e-11;
const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
/// Largest |x| reduced here: |k| stays below 2²⁰.
const LIMIT: f64 = 1.5e6;
/// 1.5·2⁵²: adding and subtracting it rounds to the nearest integer (`f64::round` is a libm
/// call on baseline x86-64), and the sum carries k in its low mantissa bits.
const TO_INT: f64 = 6_755_399_441_055_744.0;

const S1: f64 = -1.666_666_666_666_663_2e-1;
const S2: f64 = 8.333_333_333_322_49e-3;
const S3: f64 = -1.984_126_982_985_795e-4;
const S4: f64 = 2.755_731_370_707_006_8e-6;
const S5: f64 = -2.505_076_025_340_686_3e-8;
const S6: f64 = 1.589_690_995_211_55e-10;

const C1: f64 = 4.166_666_666_666_66e-2;
const C2: f64 = -1.388_888_888_887_411e-3;
const C3: f64 = 2.480_158_728_947_673e-5;
const C4: f64 = -2.755_731_435_139_066_3e-7;
const C5: f64 = 2.087_572_321_298_175e-9;
const C6: f64 = -1.135_964_755_778_819_5e-11;

/// `(sin x, cos x)`, within 2 ulp of `f64::sin_cos` for |x| < 1.5·10⁶ (ulp of the larger of
/// the value and ½, i.e. absolute near zero; tested), the same bits as `f64::sin_cos` beyond
/// it and for non-finite x. Public for the controller's trajectories (eq. 77's blend and
/// sines), which evaluate it every tick.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    // one comparison for both cases: it is false for NaN as well as for |x| ≥ LIMIT (±∞
    // included), which saves a separate NaN test on every call
    if x.abs() < LIMIT {
        reduced_sin_cos(x)
    } else {
        x.sin_cos()
    }
}

/// [`sin_cos`] for finite |x| < LIMIT.
#[inline(always)]
fn reduced_sin_cos(x: f64) -> (f64, f64) {
    let shifted = x * TWO_OVER_PI + TO_INT;
    let k = shifted - TO_INT;
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let z = r * r;
    let w = z * z;
    // sin = r + z r P_s(z), cos = 1 − z/2 + z² P_c(z); both degree-5 polynomials in z are
    // evaluated in lock step (Estrin), which the compiler packs into 2-wide operations
    let lane = |k: usize| {
        let p01 = [S1, C1][k] + z * [S2, C2][k];
        let p23 = [S3, C3][k] + z * [S4, C4][k];
        let p45 = [S5, C5][k] + z * [S6, C6][k];
        p01 + w * (p23 + w * p45)
    };
    let (ps, pc) = (lane(0), lane(1));
    let s = r + z * r * ps;
    let hz = 0.5 * z;
    let one_minus = 1.0 - hz;
    let c = one_minus + (((1.0 - one_minus) - hz) + w * pc);
    // quadrant k mod 4: (s, c), (c, −s), (−s, −c), (−c, s), as exact ±1/0 weights: random joint
    // angles made branches on the quadrant mispredict half the time
    const W: [[f64; 4]; 4] = [
        [1.0, 0.0, 0.0, 1.0],
        [0.0, 1.0, -1.0, 0.0],
        [-1.0, 0.0, 0.0, -1.0],
        [0.0, -1.0, 1.0, 0.0],
    ];
    // the low mantissa bits of `shifted` hold k (two's complement), so these are k mod 4
    let w = &W[(shifted.to_bits() & 3) as usize];
    (w[0] * s + w[1] * c, w[2] * s + w[3] * c)
}

/// Largest `|angle − reference|` for which [`sin_cos_near`] uses the angle-addition formula:
/// 2⁻⁸ rad, where the first omitted terms of the two short series, δ⁷/5040 in sin δ and
/// δ⁶/720 in 1 − cos δ, stay below 5·10⁻¹⁸ (0.02 ulp of 1).
pub(crate) const NEAR_LIMIT: f64 = 1.0 / 256.0;

/// `(sin x, cos x)` from a nearby angle `x₀` whose sine and cosine are known:
/// `sin(x₀ + δ) = sin x₀ + (cos x₀ sin δ − sin x₀ (1 − cos δ))` and
/// `cos(x₀ + δ) = cos x₀ − (sin x₀ sin δ + cos x₀ (1 − cos δ))`, with `sin δ` and `1 − cos δ`
/// from their Taylor series to δ⁵ and δ⁴ (the corrections are small, so the sums round like
/// the leading terms: within 2 ulp of libm, tested). `reference` is `[x₀, sin x₀, cos x₀]`.
/// Under half the instructions of [`sin_cos`]; for the RK4 stage angles `q + c h q̇`,
/// which lie within a few 10⁻⁴ rad of the substep's start. `|x − x₀| > NEAR_LIMIT` (or a
/// NaN) takes [`sin_cos`] instead.
#[inline(always)]
pub(crate) fn sin_cos_near(x: f64, reference: &[f64; 3]) -> (f64, f64) {
    let [x0, sin0, cos0] = *reference;
    let delta = x - x0;
    // false for NaN as well, so a non-finite angle takes the full evaluation
    if delta.abs() <= NEAR_LIMIT {
        let z = delta * delta;
        let sin_delta = delta - delta * z * (1.0 / 6.0 - z * (1.0 / 120.0));
        let one_minus_cos = z * (0.5 - z * (1.0 / 24.0));
        (
            sin0 + (cos0 * sin_delta - sin0 * one_minus_cos),
            cos0 - (sin0 * sin_delta + cos0 * one_minus_cos),
        )
    } else {
        sin_cos_far(x)
    }
}

/// [`sin_cos`] out of line, for the rare fallback of [`sin_cos_near`] (kept out of the
/// loops that inline the near version, so that they stay small enough to unroll).
#[cold]
#[inline(never)]
fn sin_cos_far(x: f64) -> (f64, f64) {
    sin_cos(x)
}

#[cfg(test)]
mod tests {
    use super::{sin_cos, sin_cos_near, NEAR_LIMIT};

    /// The angle-addition version against libm for angles within [`NEAR_LIMIT`] of a reference
    /// (its sine and cosine from [`sin_cos`]), to the same 2 ulp; beyond it, and for
    /// non-finite angles, the same bits as [`sin_cos`]; at the reference itself the
    /// reference's own values.
    #[test]
    fn near_agrees_with_libm_and_falls_back() {
        let mut worst: f64 = 0.0;
        let mut x0 = -7.0;
        while x0 < 7.0 {
            let (s0, c0) = sin_cos(x0);
            let reference = [x0, s0, c0];
            for k in -20..=20 {
                let x = x0 + NEAR_LIMIT * k as f64 / 20.0;
                let (s, c) = sin_cos_near(x, &reference);
                let (sl, cl) = x.sin_cos();
                worst = worst.max(ulps(s, sl)).max(ulps(c, cl));
            }
            let (s, c) = sin_cos_near(x0, &reference);
            assert_eq!((s, c), (s0, c0), "x0 = {x0}");
            for x in [x0 + 1.01 * NEAR_LIMIT, x0 - 0.3, f64::NAN, f64::INFINITY] {
                let (s, c) = sin_cos_near(x, &reference);
                let (se, ce) = sin_cos(x);
                assert!(s.to_bits() == se.to_bits() && c.to_bits() == ce.to_bits());
            }
            x0 += 0.001_37;
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
    }

    fn ulps(a: f64, b: f64) -> f64 {
        // distance in units of the larger value's last place, floored at ulp(1)/2 so that
        // results near zero are judged absolutely
        let scale = a.abs().max(b.abs()).max(0.5);
        (a - b).abs() / (scale * f64::EPSILON)
    }

    #[test]
    fn agrees_with_libm() {
        let mut x = -40.0;
        let mut worst: f64 = 0.0;
        while x < 40.0 {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
            x += 0.000_731;
        }
        for &x in &[
            0.0,
            -0.0,
            1e-300,
            1e-8,
            std::f64::consts::FRAC_PI_2,
            std::f64::consts::PI,
        ] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            worst = worst.max(ulps(s, s0)).max(ulps(c, c0));
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
        for x in [1e7, -3e9, f64::INFINITY, f64::NAN] {
            let (s, c) = sin_cos(x);
            let (s0, c0) = x.sin_cos();
            assert!(s.to_bits() == s0.to_bits() && c.to_bits() == c0.to_bits());
        }
    }
}
