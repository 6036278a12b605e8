//! The fuzzy uncertainty estimator of eqs. (12)–(20), one per joint.
//!
//! Inputs: armature current I_a,i, joint velocity q̇_i and the delayed voltage v_i(t − ε), each
//! with three Gaussian sets N, Z, P (eqs. 13–15, centres −1, 0, 1, width σ_f); 27 rules with
//! product inference and centre-average defuzzification give `μ̂_i = Y_im ψ̂_i` (eqs. 17–18),
//! `Y_im,l` the normalised firing strength of rule l (eq. 19).
//!
//! The firing strength of rule (a, b, c) is a product of one membership per input, so its
//! normalisation factorises: `Y_l = softmax_a · softmax_b · softmax_c` of the log-memberships.
//! Computing each factor as a softmax keeps the result exact where the raw Gaussians
//! underflow (|I_a| ≈ 10 A or |v| ≈ 20 V are 15–35 σ_f away from every centre).

/// Number of rules per joint, 3³.
pub const RULES: usize = 27;

/// Centres of the sets N, Z, P (eqs. 13–15).
pub const CENTRES: [f64; 3] = [-1.0, 0.0, 1.0];

/// Normalised memberships of one input to N, Z, P, computed in log space.
#[inline]
fn normalised_memberships(x: f64, sigma: f64) -> [f64; 3] {
    let k = 1.0 / (2.0 * sigma * sigma);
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

/// Fills `y` (length 27) with the fuzzy basis Y_im of eq. (19).
pub fn basis(current: f64, velocity: f64, delayed_voltage: f64, sigma_f: f64, y: &mut [f64]) {
    let a = normalised_memberships(current, sigma_f);
    let b = normalised_memberships(velocity, sigma_f);
    let c = normalised_memberships(delayed_voltage, sigma_f);
    for (ia, wa) in a.iter().enumerate() {
        for (ib, wb) in b.iter().enumerate() {
            for (ic, wc) in c.iter().enumerate() {
                y[rule_index(ia, ib, ic)] = wa * wb * wc;
            }
        }
    }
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
        let mut y = [0.0; RULES];
        basis(i, v, u, s, &mut y);
        for l in 0..RULES {
            let expected = (logs[l] - max).exp() / sum;
            assert!(
                (y[l] - expected).abs() < 1e-14,
                "rule {l}: {} vs {expected}",
                y[l]
            );
        }
        let total: f64 = y.iter().sum();
        assert!((total - 1.0).abs() < 1e-14);
    }
}
