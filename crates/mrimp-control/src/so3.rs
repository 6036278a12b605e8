//! Rotation-vector calculus on SO(3) for the orientation task coordinates: exp/log maps, the
//! left Jacobian J_l and its inverse and time derivative, all in world (spatial) form:
//! for `R(t) = exp(θ(t)) R₀`, `Ṙ Rᵀ = [J_l(θ) θ̇]×`.
//!
//! Near φ = ‖θ‖ = 0 the closed forms cancel catastrophically; below `SERIES` their Taylor
//! series (truncated after the φ⁸ term, so the first omitted term is below 1e-16 there) are used
//! instead; above it the closed forms lose at most ~1e-13 to cancellation.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// Angle below which the Taylor series replace the closed forms.
const SERIES: f64 = 0.1;

/// \[θ\]×, the cross-product matrix.
#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// (sin φ/φ, (1 − cos φ)/φ², (φ − sin φ)/φ³).
#[inline]
fn coefficients(phi: f64) -> (f64, f64, f64) {
    if phi < SERIES {
        let p2 = phi * phi;
        let p4 = p2 * p2;
        let p6 = p4 * p2;
        let p8 = p4 * p4;
        (
            1.0 - p2 / 6.0 + p4 / 120.0 - p6 / 5040.0 + p8 / 362_880.0,
            0.5 - p2 / 24.0 + p4 / 720.0 - p6 / 40_320.0 + p8 / 3_628_800.0,
            1.0 / 6.0 - p2 / 120.0 + p4 / 5040.0 - p6 / 362_880.0 + p8 / 39_916_800.0,
        )
    } else {
        let (s, c) = phi.sin_cos();
        (
            s / phi,
            (1.0 - c) / (phi * phi),
            (phi - s) / (phi * phi * phi),
        )
    }
}

/// exp(\[θ\]×) by Rodrigues' formula.
pub fn exp(theta: &Vector3<f64>) -> Matrix3<f64> {
    let (a, b, _) = coefficients(theta.norm());
    let k = skew(theta);
    Matrix3::identity() + k * a + k * k * b
}

/// log(R): the rotation vector θ with |θ| ≤ π and exp(θ) = R, through the unit quaternion
/// (robust near 0 and π, unlike the antisymmetric part of R). `r` must be a rotation.
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let rot = nalgebra::Rotation3::from_matrix_unchecked(*r);
    let q = UnitQuaternion::from_rotation_matrix(&rot);
    let (w, v) = if q.w >= 0.0 {
        (q.w, q.imag())
    } else {
        (-q.w, -q.imag())
    };
    let s = v.norm();
    if s < 1e-12 {
        // θ = 2 asin(s) v/s ≈ 2 v / w to rounding
        return v * (2.0 / w.max(1e-300));
    }
    v * (2.0 * s.atan2(w) / s)
}

/// Left Jacobian J_l(θ) = 1 + a\[θ\]× + b\[θ\]×², a = (1 − cos φ)/φ², b = (φ − sin φ)/φ³.
pub fn left_jacobian(theta: &Vector3<f64>) -> Matrix3<f64> {
    let (_, a, b) = coefficients(theta.norm());
    let k = skew(theta);
    Matrix3::identity() + k * a + k * k * b
}

/// J_l(θ)⁻¹ = 1 − ½\[θ\]× + c\[θ\]×², c = 1/φ² − (1 + cos φ)/(2 φ sin φ); valid for φ < π.
pub fn left_jacobian_inverse(theta: &Vector3<f64>) -> Matrix3<f64> {
    let phi = theta.norm();
    let c = if phi < SERIES {
        let p2 = phi * phi;
        1.0 / 12.0 + p2 / 720.0 + p2 * p2 / 30_240.0 + p2 * p2 * p2 / 1_209_600.0
    } else {
        let (s, co) = phi.sin_cos();
        1.0 / (phi * phi) - (1.0 + co) / (2.0 * phi * s)
    };
    let k = skew(theta);
    Matrix3::identity() - k * 0.5 + k * k * c
}

/// d/dt J_l(θ(t)) for the rate θ̇.
pub fn left_jacobian_rate(theta: &Vector3<f64>, theta_dot: &Vector3<f64>) -> Matrix3<f64> {
    let LeftJacobianTerms { a, b, da, db, .. } = left_jacobian_terms(theta);
    let rate = theta.dot(theta_dot);
    let k = skew(theta);
    let kd = skew(theta_dot);
    k * (da * rate) + kd * a + k * k * (db * rate) + (kd * k + k * kd) * b
}

/// The scalar coefficients of exp(θ), J_l(θ) and d/dt J_l at one θ, from one angle φ = ‖θ‖
/// and one `sin_cos`: `exp = 1 + sinc [θ]× + a [θ]×²`, `J_l = 1 + a [θ]× + b [θ]×²`,
/// `d/dt J_l = (da θ·θ̇) [θ]× + a [θ̇]× + (db θ·θ̇) [θ]×² + b ([θ̇]×[θ]× + [θ]×[θ̇]×)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LeftJacobianTerms {
    /// sin φ/φ.
    pub sinc: f64,
    /// (1 − cos φ)/φ².
    pub a: f64,
    /// (φ − sin φ)/φ³.
    pub b: f64,
    /// a'(φ)/φ, so that ȧ = da θ·θ̇ without dividing by φ.
    pub da: f64,
    /// b'(φ)/φ.
    pub db: f64,
}

impl LeftJacobianTerms {
    /// exp(\[θ\]×) for the θ of these terms: [`exp`]'s formula and coefficients, so the same
    /// matrix bit for bit.
    #[inline]
    pub fn exp(&self, theta: &Vector3<f64>) -> Matrix3<f64> {
        let k = skew(theta);
        Matrix3::identity() + k * self.sinc + k * k * self.a
    }
}

/// [`LeftJacobianTerms`] at θ (below `SERIES`, their Taylor series).
#[inline]
pub fn left_jacobian_terms(theta: &Vector3<f64>) -> LeftJacobianTerms {
    let phi = theta.norm();
    let (sinc, a, b) = coefficients(phi);
    let (da, db) = if phi < SERIES {
        let p2 = phi * phi;
        let p4 = p2 * p2;
        let p6 = p4 * p2;
        (
            -1.0 / 12.0 + p2 / 180.0 - p4 / 6720.0 + p6 / 453_600.0,
            -1.0 / 60.0 + p2 / 1260.0 - p4 / 60_480.0 + p6 / 4_989_600.0,
        )
    } else {
        // the same sin φ, cos φ as in `coefficients`
        let (s, c) = phi.sin_cos();
        let p2 = phi * phi;
        let p4 = p2 * p2;
        (
            (phi * s - 2.0 * (1.0 - c)) / p4,
            (1.0 - c) / p4 - 3.0 * (phi - s) / (p4 * phi),
        )
    };
    LeftJacobianTerms { sinc, a, b, da, db }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn samples() -> Vec<Vector3<f64>> {
        vec![
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1e-9, -2e-9, 5e-10),
            Vector3::new(0.03, -0.05, 0.02),
            Vector3::new(0.07, 0.0, -0.06),
            Vector3::new(0.3, -1.1, 0.4),
            Vector3::new(-2.0, 0.5, 1.2),
            Vector3::new(0.0, 3.1, 0.0),
        ]
    }

    /// exp(0) and J_l(0)⁻¹ are the identity bit for bit, zeros' signs included (the first
    /// stage of `ReferenceOrientation::advance` multiplies by the identity instead).
    #[test]
    fn maps_at_zero_are_exactly_the_identity() {
        let bits = |m: Matrix3<f64>| m.map(f64::to_bits);
        let zero = Vector3::zeros();
        assert_eq!(bits(exp(&zero)), bits(Matrix3::identity()));
        assert_eq!(
            bits(left_jacobian_inverse(&zero)),
            bits(Matrix3::identity())
        );
    }

    #[test]
    fn exp_is_a_rotation_and_log_inverts_it() {
        for th in samples() {
            let r = exp(&th);
            assert!((r.transpose() * r - Matrix3::identity()).amax() < 1e-14);
            assert!((r.determinant() - 1.0).abs() < 1e-14);
            let back = log(&r);
            assert!((back - th).amax() < 1e-12, "{th:?} -> {back:?}");
            // against nalgebra's own exponential
            let reference = nalgebra::Rotation3::new(th);
            assert!((reference.matrix() - r).amax() < 1e-14);
        }
    }

    #[test]
    fn left_jacobian_maps_the_rate_to_the_spatial_angular_velocity() {
        // Ṙ Rᵀ = [J_l θ̇]× checked by central differences of exp along θ + t θ̇
        let rate = Vector3::new(0.4, -0.2, 0.9);
        let h = 1e-6;
        for th in samples() {
            let r = exp(&th);
            let rd = (exp(&(th + rate * h)) - exp(&(th - rate * h))) / (2.0 * h);
            let w = rd * r.transpose();
            let omega = Vector3::new(w[(2, 1)], w[(0, 2)], w[(1, 0)]);
            let expected = left_jacobian(&th) * rate;
            assert!((omega - expected).amax() < 1e-8, "{th:?}");
            let inv = left_jacobian_inverse(&th) * left_jacobian(&th);
            assert!((inv - Matrix3::identity()).amax() < 1e-12, "{th:?}");
            // J_l θ = θ: the error dynamics of the orientation block rely on it
            assert!((left_jacobian(&th) * th - th).amax() < 1e-15);
        }
    }

    #[test]
    fn left_jacobian_rate_matches_finite_differences() {
        let rate = Vector3::new(-0.7, 0.3, 0.5);
        let h = 1e-6;
        for th in samples() {
            let fd =
                (left_jacobian(&(th + rate * h)) - left_jacobian(&(th - rate * h))) / (2.0 * h);
            let an = left_jacobian_rate(&th, &rate);
            assert!((fd - an).amax() < 1e-8, "{th:?}: {}", (fd - an).amax());
        }
        // both sides of the series switch agree
        let below = Vector3::new(0.0, SERIES * (1.0 - 1e-13), 0.0);
        let above = Vector3::new(0.0, SERIES * (1.0 + 1e-13), 0.0);
        assert!(
            (left_jacobian_rate(&below, &rate) - left_jacobian_rate(&above, &rate)).amax() < 1e-12
        );
        assert!((left_jacobian_inverse(&below) - left_jacobian_inverse(&above)).amax() < 1e-12);
    }
}
