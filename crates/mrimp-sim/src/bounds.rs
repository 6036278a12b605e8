//! Small numerical helpers of the plant: conservative shape bounds for the contact quick exit,
//! and an in-place Cholesky solve.

use mrimp_contact::{EnvGeometry, EnvShape};
use nalgebra::{DMatrix, Point3, Vector3};

/// A shape's conservative stand-in for a quick lower bound on its distance to a point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum ShapeBound {
    /// Half-space: signed distance `n·p − offset` (exact).
    Plane { normal: Vector3<f64>, offset: f64 },
    /// Ball, or the bounding ball of a box.
    Sphere { center: Vector3<f64>, radius: f64 },
    /// Capsule: a segment with a radius (exact).
    Segment {
        a: Vector3<f64>,
        b: Vector3<f64>,
        radius: f64,
    },
}

/// Below this bound (m) the real query decides; covers rounding of the bound itself.
pub(crate) const BOUND_MARGIN: f64 = 1e-9;

impl ShapeBound {
    pub(crate) fn new(shape: &EnvShape) -> Self {
        let pose = shape.pose();
        let origin = pose.translation.vector;
        match *shape.geometry() {
            EnvGeometry::HalfSpace { outward_normal } => {
                let normal = pose.rotation * outward_normal.into_inner();
                ShapeBound::Plane {
                    normal,
                    offset: normal.dot(&origin),
                }
            }
            EnvGeometry::Ball { radius } => ShapeBound::Sphere {
                center: origin,
                radius,
            },
            EnvGeometry::Cuboid { half_extents } => ShapeBound::Sphere {
                center: origin,
                radius: half_extents.norm(),
            },
            EnvGeometry::Capsule {
                half_height,
                radius,
            } => ShapeBound::Segment {
                a: (pose * Point3::new(0.0, 0.0, -half_height)).coords,
                b: (pose * Point3::new(0.0, 0.0, half_height)).coords,
                radius,
            },
        }
    }

    /// A lower bound on the distance from `p` to the shape (negative inside).
    #[inline]
    pub(crate) fn distance_bound(&self, p: &Vector3<f64>) -> f64 {
        match self {
            ShapeBound::Plane { normal, offset } => normal.dot(p) - offset,
            ShapeBound::Sphere { center, radius } => (p - center).norm() - radius,
            ShapeBound::Segment { a, b, radius } => {
                let ab = b - a;
                let len2 = ab.norm_squared();
                let t = if len2 > 0.0 {
                    ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (p - (a + ab * t)).norm() - radius
            }
        }
    }
}

/// Solves `A x = b` for symmetric positive definite `A` in place: `b` is overwritten by `x`,
/// `A` is scratch afterwards (its lower triangle holds the Cholesky factor with reciprocal
/// pivots on the diagonal, except for n = 2, which is solved by the explicit inverse). A
/// matrix that is not positive definite (a singular inertia) gives NaN.
///
/// Up to seven joints the size is a constant in the inlined body, so the loops unroll
/// and the index checks fold away (for two joints the generic loops cost three times the
/// arithmetic); the arithmetic, and so the result, is the same for every size.
#[inline]
pub(crate) fn cholesky_solve(a: &mut DMatrix<f64>, b: &mut [f64]) {
    let n = b.len();
    debug_assert_eq!(a.nrows(), n);
    debug_assert_eq!(a.ncols(), n);
    let a = a.as_mut_slice(); // column-major: (i, j) at i + j·n
    match n {
        1 => cholesky_solve_n(a, b, 1),
        2 => cholesky_solve_n(a, b, 2),
        3 => cholesky_solve_n(a, b, 3),
        4 => cholesky_solve_n(a, b, 4),
        5 => cholesky_solve_n(a, b, 5),
        6 => cholesky_solve_n(a, b, 6),
        7 => cholesky_solve_n(a, b, 7),
        _ => cholesky_solve_n(a, b, n),
    }
}

/// [`cholesky_solve`] on a matrix of constant size `N`, column by column (`a[c][r]`): the
/// same arithmetic on the same column-major layout, so the same bits, for a caller whose
/// matrix is an array (the planar chain's derivative, no `DMatrix` and no length test).
#[inline(always)]
pub(crate) fn cholesky_solve_fixed<const N: usize>(a: &mut [[f64; N]; N], b: &mut [f64; N]) {
    cholesky_solve_n(a.as_flattened_mut(), b, N);
}

#[inline(always)]
fn cholesky_solve_n(a: &mut [f64], b: &mut [f64], n: usize) {
    let (a, b) = (&mut a[..n * n], &mut b[..n]);
    if n == 2 {
        // The two-joint arm's inertia by its explicit inverse: one division on the RK4
        // stage's chain of dependent operations instead of the factor's two square roots
        // and two divisions (the wall run's CPU time 77.3 → 73.6 ms). Cramer's rule is
        // forward stable for 2 × 2 systems (Higham, Accuracy and Stability of Numerical
        // Algorithms, §1.10.1), and for a symmetric matrix a₀₀ > 0 with det > 0 is positive
        // definiteness, so the NaN flag is the same.
        let (a00, a10, a11) = (a[0], a[1], a[3]);
        let det = a00 * a11 - a10 * a10;
        if !(a00 > 0.0 && det > 0.0) {
            b.fill(f64::NAN);
            return;
        }
        let inv = 1.0 / det;
        let (b0, b1) = (b[0], b[1]);
        b[0] = (a11 * b0 - a10 * b1) * inv;
        b[1] = (a00 * b1 - a10 * b0) * inv;
        return;
    }
    for j in 0..n {
        let mut d = a[j + j * n];
        for k in 0..j {
            d -= a[j + k * n] * a[j + k * n];
        }
        if d.is_nan() || d <= 0.0 {
            b.fill(f64::NAN);
            return;
        }
        let inv = 1.0 / d.sqrt();
        a[j + j * n] = inv;
        for i in j + 1..n {
            let mut s = a[i + j * n];
            for k in 0..j {
                s -= a[i + k * n] * a[j + k * n];
            }
            a[i + j * n] = s * inv;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i + k * n] * b[k];
        }
        b[i] = s * a[i + i * n];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k + i * n] * b[k];
        }
        b[i] = s * a[i + i * n];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3×3 SPD system against a hand solution; a singular matrix gives NaN.
    #[test]
    fn cholesky_solves_spd_and_flags_singular() {
        let a = DMatrix::from_row_slice(3, 3, &[4.0, 2.0, 0.4, 2.0, 5.0, 1.0, 0.4, 1.0, 3.0]);
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[(i, j)] * x[j]).sum())
            .collect();
        let mut f = a.clone();
        cholesky_solve(&mut f, &mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14, "{b:?}");
        }
        let mut s = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0]);
        let mut b = vec![1.0, 2.0];
        cholesky_solve(&mut s, &mut b);
        assert!(b.iter().all(|v| v.is_nan()));
    }

    /// The 2 × 2 explicit inverse against nalgebra's Cholesky on random SPD matrices with
    /// condition numbers from 1 to 1e10: the forward error within 8 ε times the condition
    /// number (what a backward stable solve guarantees), and NaN for a matrix with a zero or
    /// negative eigenvalue, or a NaN entry.
    #[test]
    fn two_by_two_inverse_is_as_accurate_as_the_factor() {
        let mut st = 0x9e37_79b9_7f4a_7c15u64;
        let mut r = || {
            st ^= st << 13;
            st ^= st >> 7;
            st ^= st << 17;
            (st >> 11) as f64 / (1u64 << 53) as f64
        };
        for k in 0..2000 {
            let angle = std::f64::consts::PI * r();
            let (c, s) = (angle.cos(), angle.sin());
            let big = 10f64.powf(4.0 * r() - 2.0);
            let condition = 10f64.powf(10.0 * (k as f64 / 2000.0));
            let small = big / condition;
            // A = R diag(big, small) Rᵀ
            let a = DMatrix::from_row_slice(
                2,
                2,
                &[
                    big * c * c + small * s * s,
                    (big - small) * c * s,
                    (big - small) * c * s,
                    big * s * s + small * c * c,
                ],
            );
            let rhs = [2.0 * r() - 1.0, 2.0 * r() - 1.0];
            let expected = a
                .clone()
                .cholesky()
                .expect("SPD by construction")
                .solve(&nalgebra::DVector::from_column_slice(&rhs));
            let mut b = rhs;
            cholesky_solve(&mut a.clone(), &mut b);
            let scale = expected.amax();
            for i in 0..2 {
                assert!(
                    (b[i] - expected[i]).abs() <= 8.0 * f64::EPSILON * condition * scale,
                    "κ = {condition:e}: {b:?} vs {expected}"
                );
            }
        }
        for bad in [
            [1.0, 1.0, 1.0, 1.0],
            [1.0, 2.0, 2.0, 1.0],
            [-1.0, 0.0, 0.0, 1.0],
            [f64::NAN, 0.0, 0.0, 1.0],
        ] {
            let mut b = [1.0, 2.0];
            cholesky_solve(&mut DMatrix::from_row_slice(2, 2, &bad), &mut b);
            assert!(b.iter().all(|v| v.is_nan()), "{bad:?}: {b:?}");
        }
    }

    /// Every size, unrolled (1–7) and generic (8–10), against nalgebra's Cholesky on random
    /// SPD matrices to 1e-12 relative, and the NaN flag for a singular matrix of each size.
    #[test]
    fn cholesky_solve_agrees_with_nalgebra_for_every_size() {
        let mut st = 0x2545_f491_4f6c_dd1du64;
        let mut r = || {
            st ^= st << 13;
            st ^= st >> 7;
            st ^= st << 17;
            (st >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for n in 1..=10 {
            let m = DMatrix::from_fn(n, n, |_, _| r());
            let a = m.transpose() * &m + DMatrix::identity(n, n) * 0.1;
            let rhs: Vec<f64> = (0..n).map(|_| 10.0 * r()).collect();
            let expected = a
                .clone()
                .cholesky()
                .expect("SPD by construction")
                .solve(&nalgebra::DVector::from_column_slice(&rhs));
            let mut f = a.clone();
            let mut b = rhs.clone();
            cholesky_solve(&mut f, &mut b);
            let scale = 1.0 + expected.amax();
            for i in 0..n {
                assert!(
                    (b[i] - expected[i]).abs() <= 1e-12 * scale,
                    "n = {n}: {b:?} vs {expected}"
                );
            }
            let mut singular = DMatrix::from_element(n, n, 1.0);
            singular[(n - 1, n - 1)] = if n == 1 { 0.0 } else { 1.0 };
            let mut b = rhs.clone();
            cholesky_solve(&mut singular, &mut b);
            assert!(b.iter().all(|v| v.is_nan()), "n = {n}: {b:?}");
        }
    }
}
