//! The fuzzy uncertainty estimator of eqs. (12)–(20), one per joint.
//!
//! Inputs: armature current I_a,i, joint velocity q̇_i and the delayed voltage v_i(t − ε), each
//! with three Gaussian sets N, Z, P (eqs. 13–15, centres −1, 0, 1, width σ_f); 27 rules with
//! product inference and centre-average defuzzification give `μ̂_i = Y_im ψ̂_i` (eqs. 17–18),
//! `Y_im,l` the normalised firing strength of rule l (eq. 19).
//!
//! The firing strength of rule (a, b, c) is a product of one membership per input, so its
//! normalisation factorises: `Y_l = softmax_a · softmax_b · softmax_c` of the log-memberships,
//! nine normalised memberships instead of 27 normalised products. Computing each factor
//! relative to its largest membership keeps the result exact where the raw Gaussians
//! underflow (|I_a| ≈ 10 A or |v| ≈ 20 V are 15–35 σ_f away from every centre); one
//! exponential per input suffices ([`FuzzySets`]).

/// Number of rules per joint, 3³.
pub const RULES: usize = 27;

/// Centres of the sets N, Z, P (eqs. 13–15).
pub const CENTRES: [f64; 3] = [-1.0, 0.0, 1.0];

/// Above this k = 1/(2σ_f²) (σ_f < 0.041) the one-exponential form is not used: e^{±k} and the
/// products below would leave the normal range.
const PRODUCT_FORM_MAX_K: f64 = 300.0;
/// Largest exponent 2k|x| of the one-exponential form: u = e^{−2k|x|} ≥ e^{−345} ≈ 1e−150, so
/// u² stays normal.
const PRODUCT_FORM_MAX_EXPONENT: f64 = 345.0;

/// The three Gaussian sets N, Z, P of one σ_f (eqs. 13–15), with the constants of their
/// normalised memberships precomputed.
///
/// With k = 1/(2σ_f²) the log-memberships differ by terms linear in x, so one exponential
/// u = e^{−2k|x|} gives all three ratios to the largest membership: for |x| ≥ ½ (the set on
/// x's side largest) the middle set is e^{k}u and the far one u²; for |x| < ½ (Z largest) the
/// near set is e^{−k}/u and the far one e^{−k}u. Each ratio is ≤ 1 and normal, so, like a
/// softmax of the log-memberships, the result stays exact where the raw Gaussians underflow.
/// Inputs beyond 2k|x| = 345 and very narrow sets (σ_f < 0.041) take the log-space softmax
/// with two exponentials instead.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FuzzySets {
    k: f64,
    /// 2k, the factor of |x| in the exponent (`2.0 * k * |x|` evaluates `(2.0 * k) * |x|`).
    two_k: f64,
    exp_k: f64,
    exp_minus_k: f64,
    product_form: bool,
}

impl FuzzySets {
    /// The sets of width `sigma_f` (> 0).
    pub fn new(sigma_f: f64) -> Self {
        let k = 1.0 / (2.0 * sigma_f * sigma_f);
        Self {
            k,
            two_k: 2.0 * k,
            exp_k: k.exp(),
            exp_minus_k: (-k).exp(),
            product_form: k <= PRODUCT_FORM_MAX_K,
        }
    }

    /// Normalised memberships of one input to N, Z, P.
    #[inline(always)]
    pub fn memberships(&self, x: f64) -> [f64; 3] {
        let ax = x.abs();
        let exponent = self.two_k * ax;
        if !(self.product_form && exponent <= PRODUCT_FORM_MAX_EXPONENT) {
            return log_space_memberships(x, self.k);
        }
        // −exponent ∈ [−345, 0]: the inline exp (within 1 ulp of libm) in place of a libm call
        let u = crate::exp::exp(-exponent);
        // (far, middle, near) relative to the largest, for x ≥ 0 (near = P)
        let (far, mid, near) = if ax >= 0.5 {
            (u * u, self.exp_k * u, 1.0)
        } else {
            (self.exp_minus_k * u, 1.0, self.exp_minus_k / u)
        };
        let inv = 1.0 / (far + mid + near);
        let (far, mid, near) = (far * inv, mid * inv, near * inv);
        if x >= 0.0 {
            [far, mid, near]
        } else {
            [near, mid, far]
        }
    }

    /// [`FuzzySets::memberships`] of every `x[j][i]` at once, into `out[set][j][i]` (sets N, Z, P);
    /// the controller passes input j (I_a, q̇, v(t − ε)) of joint i, so that a set's memberships of
    /// one input lie contiguous across the joints. The same numbers as one call per input: in the
    /// one-exponential form every step is element-wise and the choices between the cases are
    /// selects, so the inputs share vector registers, the exponentials included — on the two-link
    /// arm its six inputs cost about a third of six calls. An input outside that form (or NaN)
    /// sends the whole batch through [`FuzzySets::memberships`].
    #[inline(always)]
    pub fn memberships_batch<const N: usize, const K: usize>(
        &self,
        x: &[[f64; N]; K],
        out: &mut [[[f64; N]; K]; 3],
    ) {
        // one flat loop over the K·N lanes: that form the loop vectoriser takes (nested loops
        // over joints and lanes stayed scalar)
        let x = x.as_flattened();
        let [n_out, z_out, p_out] = out;
        let (n_out, z_out, p_out) = (
            n_out.as_flattened_mut(),
            z_out.as_flattened_mut(),
            p_out.as_flattened_mut(),
        );
        let mut one_exponential = self.product_form;
        for &xk in x {
            one_exponential &= self.two_k * xk.abs() <= PRODUCT_FORM_MAX_EXPONENT;
        }
        if !one_exponential {
            for k in 0..x.len() {
                [n_out[k], z_out[k], p_out[k]] = self.memberships(x[k]);
            }
            return;
        }
        for k in 0..x.len() {
            let xk = x[k];
            let ax = xk.abs();
            // −2k|x| ∈ [−345, 0]: `exp::exp` would take this branch-free path
            let u = crate::exp::reduced_exp(-(self.two_k * ax));
            // both cases of `memberships` formed, one selected per lane
            let side = ax >= 0.5;
            let far = if side { u * u } else { self.exp_minus_k * u };
            let mid = if side { self.exp_k * u } else { 1.0 };
            let near = if side { 1.0 } else { self.exp_minus_k / u };
            let inv = 1.0 / (far + mid + near);
            let (far, mid, near) = (far * inv, mid * inv, near * inv);
            let positive = xk >= 0.0;
            n_out[k] = if positive { far } else { near };
            z_out[k] = mid;
            p_out[k] = if positive { near } else { far };
        }
    }

    /// Fills `y` (length 27) with the fuzzy basis Y_im of eq. (19). Inlined into the
    /// controller's tick (its loop over the joints is unrolled there): as a call of its own
    /// it cost about 85 instructions per joint more.
    #[inline(always)]
    pub fn basis(&self, current: f64, velocity: f64, delayed_voltage: f64, y: &mut [f64]) {
        let a = self.memberships(current);
        let b = self.memberships(velocity);
        let c = self.memberships(delayed_voltage);
        let y: &mut [f64; RULES] = y.try_into().expect("27 rules");
        for (ia, wa) in a.iter().enumerate() {
            for (ib, wb) in b.iter().enumerate() {
                let wab = wa * wb;
                for (ic, wc) in c.iter().enumerate() {
                    y[rule_index(ia, ib, ic)] = wab * wc;
                }
            }
        }
    }
}

impl FuzzySets {
    /// [`FuzzySets::basis`] into `y` and, with it, the estimate `μ̂_i = Y_im ψ̂_i` of eq. (18)
    /// for the centres `psi`: each Y_l enters the sum as it is formed, in rule order (the
    /// numbers of `basis` followed by the sum over l = 0…26, without reading y back).
    #[inline(always)]
    pub fn basis_and_estimate(
        &self,
        current: f64,
        velocity: f64,
        delayed_voltage: f64,
        y: &mut [f64; RULES],
        psi: &[f64; RULES],
    ) -> f64 {
        let a = self.memberships(current);
        let b = self.memberships(velocity);
        let c = self.memberships(delayed_voltage);
        basis_and_estimate_from((a, b, c), y, psi)
    }
}

/// [`FuzzySets::basis_and_estimate`] from the memberships (a, b, c) of the three inputs.
#[inline(always)]
pub fn basis_and_estimate_from(
    (a, b, c): ([f64; 3], [f64; 3], [f64; 3]),
    y: &mut [f64; RULES],
    psi: &[f64; RULES],
) -> f64 {
    let mut mu = 0.0;
    for (ia, wa) in a.iter().enumerate() {
        for (ib, wb) in b.iter().enumerate() {
            let wab = wa * wb;
            for (ic, wc) in c.iter().enumerate() {
                let l = rule_index(ia, ib, ic);
                let yl = wab * wc;
                y[l] = yl;
                mu += yl * psi[l];
            }
        }
    }
    mu
}

impl FuzzySets {
    /// One tick of joint i's estimator in one pass over the rules: the estimate
    /// `μ̂_i = Y_im ψ̂_i` of eq. (18) with this tick's centres, returned, and the centres then
    /// stepped by eq. (64), `ψ̂_i ← ψ̂_i − rate (w Y_im + σ_f ψ̂_i)` (`rate` = γ_f T, `w` the
    /// error weight of joint i, `leak` = σ_f). The numbers of [`FuzzySets::basis_and_estimate`]
    /// followed by the explicit Euler step of eq. (64) rule by rule, bit for bit, without storing Y_im and reading it back.
    #[inline(always)]
    pub fn estimate_and_step(
        &self,
        (current, velocity, delayed_voltage): (f64, f64, f64),
        psi: &mut [f64; RULES],
        w: f64,
        rate: f64,
        leak: f64,
    ) -> f64 {
        let a = self.memberships(current);
        let b = self.memberships(velocity);
        let c = self.memberships(delayed_voltage);
        estimate_and_step_from((a, b, c), psi, w, rate, leak)
    }
}

/// [`FuzzySets::estimate_and_step`] from the memberships (a, b, c) of the three inputs (e.g.
/// of [`FuzzySets::memberships_batch`]).
#[inline(always)]
pub fn estimate_and_step_from(
    (a, b, c): ([f64; 3], [f64; 3], [f64; 3]),
    psi: &mut [f64; RULES],
    w: f64,
    rate: f64,
    leak: f64,
) -> f64 {
    let mut mu = 0.0;
    // the leak's branch outside the loop (one loop body per case)
    macro_rules! pass {
        ($step:expr) => {
            for (ia, wa) in a.iter().enumerate() {
                for (ib, wb) in b.iter().enumerate() {
                    let wab = wa * wb;
                    for (ic, wc) in c.iter().enumerate() {
                        let l = rule_index(ia, ib, ic);
                        let yl = wab * wc;
                        mu += yl * psi[l];
                        psi[l] = $step(psi[l], yl);
                    }
                }
            }
        };
    }
    if leak == 0.0 {
        pass!(|p: f64, yl: f64| p - rate * (w * yl));
    } else {
        pass!(|p: f64, yl: f64| p - rate * (w * yl + leak * p));
    }
    mu
}

/// [`estimate_and_step_from`] for N joints at once (N > 0), rules outer and joints inner, so that
/// each rule's arithmetic runs across the joints in vector lanes: `memberships[set][j][i]` as
/// [`FuzzySets::memberships_batch`] forms them (input j of joint i), `psi` the centres rule-major
/// (ψ̂_i,l at `N l + i`), `w` the error weights; returns μ̂. Joint i's numbers are those of
/// [`estimate_and_step_from`] bit for bit: the same products, and its sum over the rules in the
/// same order.
#[inline(always)]
pub fn estimate_and_step_joints<const N: usize>(
    memberships: &[[[f64; N]; 3]; 3],
    psi: &mut [f64],
    w: &[f64; N],
    rate: f64,
    leak: f64,
) -> [f64; N] {
    let psi = &mut psi[..RULES * N];
    let mut mu = [0.0; N];
    // the leak's branch outside the loop (one loop body per case)
    macro_rules! pass {
        ($step:expr) => {
            for ia in 0..3 {
                for ib in 0..3 {
                    let (wa, wb) = (&memberships[ia][0], &memberships[ib][1]);
                    let mut wab = [0.0; N];
                    for i in 0..N {
                        wab[i] = wa[i] * wb[i];
                    }
                    for ic in 0..3 {
                        let wc = &memberships[ic][2];
                        let l = rule_index(ia, ib, ic);
                        let row = &mut psi[N * l..N * l + N];
                        for i in 0..N {
                            let yl = wab[i] * wc[i];
                            mu[i] += yl * row[i];
                            row[i] = $step(row[i], yl, w[i]);
                        }
                    }
                }
            }
        };
    }
    if leak == 0.0 {
        pass!(|p: f64, yl: f64, w: f64| p - rate * (w * yl));
    } else {
        pass!(|p: f64, yl: f64, w: f64| p - rate * (w * yl + leak * p));
    }
    mu
}

/// [`basis_and_estimate_from`]'s μ̂ for N joints at once, laid out as in
/// [`estimate_and_step_joints`] (Y_im not kept).
// the set indices (a, b, c) of the rule subscript, as in `estimate_and_step_joints`
#[allow(clippy::needless_range_loop)]
#[inline(always)]
pub fn estimate_joints<const N: usize>(memberships: &[[[f64; N]; 3]; 3], psi: &[f64]) -> [f64; N] {
    let psi = &psi[..RULES * N];
    let mut mu = [0.0; N];
    for ia in 0..3 {
        for ib in 0..3 {
            let (wa, wb) = (&memberships[ia][0], &memberships[ib][1]);
            let mut wab = [0.0; N];
            for i in 0..N {
                wab[i] = wa[i] * wb[i];
            }
            for ic in 0..3 {
                let wc = &memberships[ic][2];
                let l = rule_index(ia, ib, ic);
                let row = &psi[N * l..N * l + N];
                for i in 0..N {
                    mu[i] += wab[i] * wc[i] * row[i];
                }
            }
        }
    }
    mu
}

/// Normalised memberships of one input to N, Z, P as a softmax of the log-memberships
/// −k(x − c)² (the general form of [`FuzzySets::memberships`]).
#[inline]
fn log_space_memberships(x: f64, k: f64) -> [f64; 3] {
    let logs = CENTRES.map(|c| -(x - c) * (x - c) * k);
    let max = logs[0].max(logs[1]).max(logs[2]);
    // exp(0) = 1 exactly: the largest membership needs no exp (two per input, not three)
    let w = logs.map(|l| if l == max { 1.0 } else { (l - max).exp() });
    let sum = w[0] + w[1] + w[2];
    w.map(|wi| wi / sum)
}

/// Rule index of (current set a, velocity set b, voltage set c), each in 0..3 for N, Z, P.
#[inline]
pub fn rule_index(a: usize, b: usize, c: usize) -> usize {
    9 * a + 3 * b + c
}

/// Fills `y` (length 27) with the fuzzy basis Y_im of eq. (19) (builds the [`FuzzySets`] of
/// `sigma_f` on every call; a controller keeps one).
pub fn basis(current: f64, velocity: f64, delayed_voltage: f64, sigma_f: f64, y: &mut [f64]) {
    FuzzySets::new(sigma_f).basis(current, velocity, delayed_voltage, y);
}

#[cfg(test)]
mod tests {
    use super::*;

    fn raw_basis(i: f64, v: f64, u: f64, s: f64) -> [f64; RULES] {
        let m = |x: f64, c: f64| (-(x - c) * (x - c) / (2.0 * s * s)).exp();
        let mut w = [0.0; RULES];
        for a in 0..3 {
            for b in 0..3 {
                for c in 0..3 {
                    w[rule_index(a, b, c)] = m(i, CENTRES[a]) * m(v, CENTRES[b]) * m(u, CENTRES[c]);
                }
            }
        }
        let sum: f64 = w.iter().sum();
        w.map(|x| x / sum)
    }

    #[test]
    fn matches_eq_19_where_the_gaussians_do_not_underflow() {
        let mut y = [0.0; RULES];
        for (i, v, u) in [(0.3, -0.2, 0.9), (-1.2, 0.0, 2.0), (1.0, 1.0, -1.0)] {
            basis(i, v, u, 0.55, &mut y);
            let raw = raw_basis(i, v, u, 0.55);
            for l in 0..RULES {
                assert!((y[l] - raw[l]).abs() < 1e-14);
            }
        }
    }

    #[test]
    fn stays_exact_where_eq_19_underflows() {
        // Reference: log-sum-exp over all 27 rules at once (not factorised).
        let (i, v, u, s) = (10.0, 3.0, -25.0, 0.55);
        let raw = raw_basis(i, v, u, s);
        assert!(
            raw.iter().any(|x| x.is_nan()),
            "the raw form underflows to 0/0 here"
        );
        let expected = log_space_27(i, v, u, s);
        let mut y = [0.0; RULES];
        basis(i, v, u, s, &mut y);
        for l in 0..RULES {
            assert!(
                (y[l] - expected[l]).abs() < 1e-14,
                "rule {l}: {} vs {}",
                y[l],
                expected[l]
            );
        }
        let total: f64 = y.iter().sum();
        assert!((total - 1.0).abs() < 1e-14);
    }

    /// Eq. (19) as a softmax over all 27 rules at once (not factorised): the reference.
    fn log_space_27(i: f64, v: f64, u: f64, s: f64) -> [f64; RULES] {
        let mut logs = [0.0; RULES];
        for a in 0..3 {
            for b in 0..3 {
                for c in 0..3 {
                    let sq = (i - CENTRES[a]).powi(2)
                        + (v - CENTRES[b]).powi(2)
                        + (u - CENTRES[c]).powi(2);
                    logs[rule_index(a, b, c)] = -sq / (2.0 * s * s);
                }
            }
        }
        let max = logs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let sum: f64 = logs.iter().map(|l| (l - max).exp()).sum();
        logs.map(|l| (l - max).exp() / sum)
    }

    /// The one-exponential memberships against the 27-rule log-space softmax to 1e-12
    /// relative, on random inputs in the range of the paper's run (|I_a| to 25 A, |v| to 40 V,
    /// the underflow regime of the raw Gaussians included), at the set boundaries |x| = ½, 0,
    /// and for widths that take the log-space fallback. Entries below 1e-290 (where both
    /// sides are subnormal or zero) are compared absolutely to 1e-300.
    #[test]
    fn one_exponential_basis_matches_the_27_rule_softmax() {
        let mut next = crate::sizes::tests::uniform(0x9e37_79b9_7f4a_7c15u64);
        let mut y = [0.0; RULES];
        let mut worst: f64 = 0.0;
        let mut fallback = 0;
        for &sigma in &[0.55, 0.3, 1.0, 2.5, 0.08, 0.04, 0.03] {
            let sets = FuzzySets::new(sigma);
            // keep k·Σ(|x| + 1)² ≲ 1500 over the three inputs: the reference's exponents are
            // then good to ~3e-13 (beyond, its own rounding exceeds 1e-12)
            // (narrow sets: the non-negligible rules lie within ½ of a centre, so ±1.5 is enough)
            let reach = if sigma < 0.1 {
                1.5
            } else {
                (1500.0 * 2.0 * sigma * sigma / 3.0).sqrt() - 1.0
            };
            let mut cases = vec![
                (10.0, 3.0, -25.0),
                (-10.0, 0.0, 20.0),
                (0.5, -0.5, 0.0),
                (0.499_999_999, 0.500_000_001, -0.5),
                (1.0, -1.0, 0.25),
                (0.0, -0.0, 1e-300),
            ];
            for _ in 0..4000 {
                let scale = [1.0, 5.0, reach][(next().abs() * 2.999) as usize];
                cases.push((scale * next(), scale * next(), scale * next()));
            }
            for (i, v, u) in cases {
                let bound = |x: f64| x.clamp(-reach, reach);
                let (i, v, u) = if sigma == 0.55 {
                    (i, v, u) // the explicit cases are the paper's regime, within reach
                } else {
                    (bound(i), bound(v), bound(u))
                };
                sets.basis(i, v, u, &mut y);
                let reference = log_space_27(i, v, u, sigma);
                if [i, v, u]
                    .iter()
                    .any(|x| 2.0 * sets.k * x.abs() > PRODUCT_FORM_MAX_EXPONENT)
                    || !sets.product_form
                {
                    fallback += 1;
                }
                for l in 0..RULES {
                    let r = reference[l];
                    let err = (y[l] - r).abs();
                    if r >= 1e-290 {
                        worst = worst.max(err / r);
                        assert!(
                            err <= 1e-12 * r,
                            "σ_f {sigma}, ({i}, {v}, {u}) rule {l}: {} vs {r}",
                            y[l]
                        );
                    } else {
                        assert!(err <= 1e-300, "σ_f {sigma}, ({i}, {v}, {u}) rule {l}");
                    }
                }
                let total: f64 = y.iter().sum();
                assert!((total - 1.0).abs() < 1e-14);
            }
        }
        assert!(
            fallback > 1000,
            "the log-space fallback was exercised {fallback} times"
        );
        assert!(worst < 1e-12, "worst relative difference {worst:e}");
        // beyond 2k|x| = 345 the memberships are the log-space softmax itself
        let sets = FuzzySets::new(0.55);
        for x in [104.6f64, -150.0, 1e4, -3e7] {
            assert!(2.0 * sets.k * x.abs() > PRODUCT_FORM_MAX_EXPONENT);
            assert_eq!(sets.memberships(x), log_space_memberships(x, sets.k));
        }
        assert_ne!(
            sets.memberships(104.0),
            log_space_memberships(104.0, sets.k)
        );
    }

    /// One explicit Euler step of eq. (64) for joint i, with its leakage:
    /// `ψ̂_i ← ψ̂_i − rate (w Y_im + σ_f ψ̂_i)` for the basis `y` = Y_im, `rate` = γ_f T, `w` the
    /// error weight (Ξ_i in the paper variant, Λ_ii s_i in the consistent one), `leak` = σ_f. With
    /// a zero leak the term is left out (not added as 0·ψ̂, which an infinite ψ̂ would turn into
    /// NaN). The tests' reference for [`FuzzySets::estimate_and_step`].
    fn adaptation_step(psi: &mut [f64; RULES], y: &[f64; RULES], w: f64, rate: f64, leak: f64) {
        for (p, &yl) in psi.iter_mut().zip(y) {
            *p = if leak == 0.0 {
                *p - rate * (w * yl)
            } else {
                *p - rate * (w * yl + leak * *p)
            };
        }
    }

    /// The fused estimate and step against `basis_and_estimate` followed by
    /// `adaptation_step`, bit for bit, with and without leakage, over the ranges of the wall
    /// run and beyond (the log-space memberships of narrow sets included).
    #[test]
    fn estimate_and_step_is_the_estimate_then_the_step() {
        let mut next = crate::sizes::tests::uniform(0x6a09_e667_f3bc_c908u64);
        let mut steps = 0;
        for sigma_f in [0.55, 0.3, 0.03] {
            let sets = FuzzySets::new(sigma_f);
            for k in 0..600 {
                let inputs = (12.0 * next(), 3.0 * next(), 40.0 * next());
                let psi0: [f64; RULES] = std::array::from_fn(|_| 5.0 * next());
                let (w, rate) = (2.0 * next(), 1e-4 * (1.5 + next()));
                let leak = if k % 2 == 0 {
                    0.0
                } else {
                    0.3 * (1.0 + next())
                };
                let mut y = [0.0; RULES];
                let mut psi_ref = psi0;
                let mu_ref = sets.basis_and_estimate(inputs.0, inputs.1, inputs.2, &mut y, &psi0);
                adaptation_step(&mut psi_ref, &y, w, rate, leak);
                let mut psi = psi0;
                let mu = sets.estimate_and_step(inputs, &mut psi, w, rate, leak);
                assert_eq!(mu.to_bits(), mu_ref.to_bits(), "μ̂ at {inputs:?}");
                assert_eq!(
                    psi.map(f64::to_bits),
                    psi_ref.map(f64::to_bits),
                    "ψ̂ at {inputs:?}"
                );
                assert_ne!(psi, psi0, "the step moved ψ̂");
                steps += 1;
            }
        }
        assert_eq!(steps, 1800);
    }

    /// The fused basis and estimate against `basis` followed by the sum over the rules, bit for
    /// bit, on random inputs (both membership forms) and centres.
    #[test]
    fn basis_and_estimate_is_basis_then_the_sum() {
        let mut next = crate::sizes::tests::uniform(0x2545_f491_4f6c_dd1du64);
        for sigma_f in [0.55, 0.3, 0.03] {
            let sets = FuzzySets::new(sigma_f);
            for _ in 0..500 {
                let (i, v, u) = (8.0 * next(), 3.0 * next(), 30.0 * next());
                let psi: [f64; RULES] = std::array::from_fn(|_| 5.0 * next());
                let (mut y, mut y_ref) = ([0.0; RULES], [0.0; RULES]);
                let mu = sets.basis_and_estimate(i, v, u, &mut y, &psi);
                sets.basis(i, v, u, &mut y_ref);
                let mut mu_ref = 0.0;
                for l in 0..RULES {
                    mu_ref += y_ref[l] * psi[l];
                }
                assert_eq!(
                    y.map(f64::to_bits),
                    y_ref.map(f64::to_bits),
                    "{i}, {v}, {u}"
                );
                assert_eq!(mu.to_bits(), mu_ref.to_bits(), "{i}, {v}, {u}");
            }
        }
    }

    /// Memberships are mirror images in x (N ↔ P), and Z is largest exactly on |x| < ½.
    #[test]
    fn memberships_are_symmetric_and_switch_at_one_half() {
        let sets = FuzzySets::new(0.55);
        for x in [0.0, 0.1, 0.4999, 0.5, 0.5001, 3.0, 17.0, 120.0] {
            let p = sets.memberships(x);
            let m = sets.memberships(-x);
            assert_eq!(p, [m[2], m[1], m[0]], "{x}");
            let z_largest = p[1] >= p[2];
            assert_eq!(z_largest, x <= 0.5, "{x}: {p:?}");
        }
    }

    /// The batch is [`FuzzySets::memberships`] bit for bit, in the one-exponential form and
    /// when one input (far out, NaN) or the width sends it through the general form.
    #[test]
    fn memberships_batch_is_one_call_per_input() {
        fn check<const N: usize>(sets: &FuzzySets, x: [[f64; 4]; N]) {
            let mut out = [[[0.0; 4]; N]; 3];
            sets.memberships_batch(&x, &mut out);
            for i in 0..N {
                for j in 0..4 {
                    let one = sets.memberships(x[i][j]);
                    let batch = [out[0][i][j], out[1][i][j], out[2][i][j]];
                    assert_eq!(
                        one.map(f64::to_bits),
                        batch.map(f64::to_bits),
                        "{}",
                        x[i][j]
                    );
                }
            }
        }
        let mut next = crate::sizes::tests::uniform(0x5eed);
        for sigma_f in [0.55, 0.2, 0.03] {
            let sets = FuzzySets::new(sigma_f);
            for _ in 0..200 {
                let mut x = [[0.0; 4]; 3];
                for lane in x.as_flattened_mut() {
                    *lane = 4.0 * next();
                }
                check(&sets, x);
                check(&sets, [x[0], x[1]]);
                // one input beyond 2k|x| = 345, or NaN: the whole batch in the general form
                x[1][2] = 120.0;
                check(&sets, x);
                x[1][2] = f64::NAN;
                check(&sets, x);
            }
            check(&sets, [[0.0, -0.0, 0.5, -0.5], [0.4999, 0.5001, -1.0, 1.0]]);
        }
    }

    /// The joints-inner kernels give each joint the numbers of the one-joint kernels bit for
    /// bit (rule-major ψ̂ against each joint's 27 centres), for every joint count the controller
    /// fixes, with and without leakage and without adaptation.
    #[test]
    fn joints_kernels_are_the_one_joint_kernels() {
        fn check<const N: usize>(next: &mut impl FnMut() -> f64) {
            let sets = FuzzySets::new(0.55);
            for trial in 0..20 {
                let mut x = [[0.0; N]; 3];
                for input in &mut x {
                    for v in input.iter_mut() {
                        *v = 3.0 * next();
                    }
                }
                let mut memberships = [[[0.0; N]; 3]; 3];
                sets.memberships_batch(&x, &mut memberships);
                let mut psi: Vec<f64> = (0..RULES * N).map(|_| 5.0 * next()).collect();
                let mut w = [0.0; N];
                for v in &mut w {
                    *v = 2.0 * next();
                }
                let (rate, leak) = (1e-3, if trial % 2 == 0 { 0.0 } else { 0.3 });
                let mut psi_joints = psi.clone();
                let mu_joints =
                    estimate_and_step_joints(&memberships, &mut psi_joints, &w, rate, leak);
                let mu_estimate = estimate_joints(&memberships, &psi);
                for i in 0..N {
                    let set = |j: usize| core::array::from_fn(|k| memberships[k][j][i]);
                    let ms = (set(0), set(1), set(2));
                    let mut psi_i: [f64; RULES] = core::array::from_fn(|l| psi[N * l + i]);
                    let mut y = [0.0; RULES];
                    let mu_basis = basis_and_estimate_from(ms, &mut y, &psi_i);
                    assert_eq!(mu_estimate[i].to_bits(), mu_basis.to_bits(), "N = {N}");
                    let mu = estimate_and_step_from(ms, &mut psi_i, w[i], rate, leak);
                    assert_eq!(mu_joints[i].to_bits(), mu.to_bits(), "N = {N}");
                    for l in 0..RULES {
                        assert_eq!(psi_joints[N * l + i].to_bits(), psi_i[l].to_bits());
                    }
                }
                psi.copy_from_slice(&psi_joints);
            }
        }
        let mut next = crate::sizes::tests::uniform(0xf022);
        check::<1>(&mut next);
        check::<2>(&mut next);
        check::<3>(&mut next);
        check::<4>(&mut next);
        check::<5>(&mut next);
        check::<6>(&mut next);
        check::<7>(&mut next);
    }
}
