//! Small allocation-free dense solvers for the controller's m×m systems.

use nalgebra::{DMatrix, DVector};

/// Solves `A x = b` in place for symmetric positive definite `A` (m×m) by Cholesky; `A` is
/// overwritten by its factor and `b` by x. Returns false when A is not positive definite
/// (a singular Jacobian without damping).
pub fn solve_spd_in_place(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let m = a.nrows();
    for j in 0..m {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return false;
        }
        let l = d.sqrt();
        a[(j, j)] = l;
        for i in j + 1..m {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / l;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[(i, k)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[(k, i)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    true
}

/// Damped right inverse: `out = Jᵀ (J Jᵀ + λ² 1)⁻¹ rhs` for J (m×n), m ≤ n; for λ = 0 and a
/// square non-singular J this is J⁻¹ rhs. `jjt` (m×m) and `y` (m) are scratch.
pub fn damped_right_inverse_apply(
    j: &DMatrix<f64>,
    rhs: &DVector<f64>,
    lambda: f64,
    jjt: &mut DMatrix<f64>,
    y: &mut DVector<f64>,
    out: &mut DVector<f64>,
) -> bool {
    let (m, n) = j.shape();
    for r in 0..m {
        for c in 0..m {
            let mut s = 0.0;
            for k in 0..n {
                s += j[(r, k)] * j[(c, k)];
            }
            jjt[(r, c)] = s + if r == c { lambda * lambda } else { 0.0 };
        }
    }
    y.copy_from(rhs);
    if !solve_spd_in_place(jjt, y) {
        return false;
    }
    j.tr_mul_to(y, out);
    true
}

/// Yoshikawa's manipulability w = √det(J Jᵀ) of J (m×n, m ≤ n), by Cholesky of J Jᵀ into the
/// scratch `jjt` (m×m); 0 when J Jᵀ is singular to rounding.
pub fn manipulability(j: &DMatrix<f64>, jjt: &mut DMatrix<f64>) -> f64 {
    let (m, n) = j.shape();
    for r in 0..m {
        for c in 0..=r {
            let mut s = 0.0;
            for k in 0..n {
                s += j[(r, k)] * j[(c, k)];
            }
            jjt[(r, c)] = s;
        }
    }
    let mut w = 1.0;
    for c in 0..m {
        let mut d = jjt[(c, c)];
        for k in 0..c {
            d -= jjt[(c, k)] * jjt[(c, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return 0.0;
        }
        let l = d.sqrt();
        w *= l;
        jjt[(c, c)] = l;
        for r in c + 1..m {
            let mut s = jjt[(r, c)];
            for k in 0..c {
                s -= jjt[(r, k)] * jjt[(c, k)];
            }
            jjt[(r, c)] = s / l;
        }
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_inverse_of_a_square_matrix_is_the_inverse() {
        let j = DMatrix::from_row_slice(2, 2, &[0.3, -1.2, 0.8, 0.5]);
        let rhs = DVector::from_vec(vec![0.7, -0.1]);
        let (mut jjt, mut y, mut out) =
            (DMatrix::zeros(2, 2), DVector::zeros(2), DVector::zeros(2));
        assert!(damped_right_inverse_apply(
            &j, &rhs, 0.0, &mut jjt, &mut y, &mut out
        ));
        let back = &j * &out;
        assert!((back - rhs).amax() < 1e-14);
    }

    #[test]
    fn singular_without_damping_is_reported() {
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let rhs = DVector::from_vec(vec![1.0, 0.0]);
        let (mut jjt, mut y, mut out) =
            (DMatrix::zeros(2, 2), DVector::zeros(2), DVector::zeros(2));
        assert!(!damped_right_inverse_apply(
            &j, &rhs, 0.0, &mut jjt, &mut y, &mut out
        ));
        assert!(damped_right_inverse_apply(
            &j, &rhs, 0.1, &mut jjt, &mut y, &mut out
        ));
        assert!(out.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn manipulability_is_the_product_of_singular_values() {
        // J = U diag(3, 0.5) Vᵀ restricted: rows scaled and rotated keep √det(JJᵀ) = σ₁σ₂
        let (c, s) = (0.6f64, 0.8f64);
        let j = DMatrix::from_row_slice(2, 3, &[3.0 * c, 3.0 * s, 0.0, -0.5 * s, 0.5 * c, 0.0]);
        let mut jjt = DMatrix::zeros(2, 2);
        assert!((manipulability(&j, &mut jjt) - 1.5).abs() < 1e-14);
        let singular = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.0, 2.0, 4.0, 0.0]);
        assert!(manipulability(&singular, &mut jjt) < 1e-7);
    }
}
