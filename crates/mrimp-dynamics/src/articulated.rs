//! Symmetric 6×6 articulated-body inertia in 21 numbers, for the articulated body algorithm.
//!
//! `I_A = [[A, B], [Bᵀ, C]]` maps a motion `(ω, ν)` to the force `(A ω + B ν, Bᵀ ω + C ν)`,
//! with A and C symmetric. A rigid body's inertia has `B = [h]×` and `C = m 1`; the ABA's
//! rank-1 updates `I_A − U Uᵀ / d` make B and C general, so all 21 distinct entries are kept.
//! Storing them flat keeps the per-body accumulation `I_A,λ += …` a 21-wide add the compiler
//! vectorises, instead of the 36 entries (and 6×6×6 products) of a dense matrix.

use crate::spatial::Inertia;
#[cfg(test)]
use crate::spatial::{Force, Motion};

/// Entries: A as (xx, xy, xz, yy, yz, zz) in 0..6, B row-major in 6..15, C like A in 15..21.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ArticulatedInertia {
    m: [f64; 21],
}

impl Default for ArticulatedInertia {
    fn default() -> Self {
        Self { m: [0.0; 21] }
    }
}

const A: usize = 0;
const B: usize = 6;
const C: usize = 15;

/// `S·x` for a symmetric 3×3 stored as (xx, xy, xz, yy, yz, zz) from `o`.
#[inline(always)]
fn sym_mul(m: &[f64; 21], o: usize, x: [f64; 3]) -> [f64; 3] {
    [
        m[o] * x[0] + m[o + 1] * x[1] + m[o + 2] * x[2],
        m[o + 1] * x[0] + m[o + 3] * x[1] + m[o + 4] * x[2],
        m[o + 2] * x[0] + m[o + 4] * x[1] + m[o + 5] * x[2],
    ]
}

impl ArticulatedInertia {
    /// The rigid-body inertia as a 6×6 matrix.
    #[inline(always)]
    pub(crate) fn from_rigid(inertia: &Inertia) -> Self {
        let i = &inertia.rot_inertia;
        let h = &inertia.first_moment;
        let mass = inertia.mass;
        Self {
            m: [
                i[(0, 0)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 1)],
                i[(1, 2)],
                i[(2, 2)],
                // B = [h]×
                0.0,
                -h.z,
                h.y,
                h.z,
                0.0,
                -h.x,
                -h.y,
                h.x,
                0.0,
                mass,
                0.0,
                0.0,
                mass,
                0.0,
                mass,
            ],
        }
    }

    /// `I_A · x` as a force ([`ArticulatedInertia::mul6`] on the named parts).
    #[cfg(test)]
    pub(crate) fn mul_motion(&self, x: &Motion) -> Force {
        let r = self.mul6(&[x.ang.x, x.ang.y, x.ang.z, x.lin.x, x.lin.y, x.lin.z]);
        Force::new(
            nalgebra::Vector3::new(r[0], r[1], r[2]),
            nalgebra::Vector3::new(r[3], r[4], r[5]),
        )
    }

    /// `I_A · x` for `x = [ω; ν]`, giving the force `[n; f]`.
    #[inline(always)]
    pub(crate) fn mul6(&self, x: &[f64; 6]) -> [f64; 6] {
        let m = &self.m;
        let w = [x[0], x[1], x[2]];
        let v = [x[3], x[4], x[5]];
        let aw = sym_mul(m, A, w);
        let cv = sym_mul(m, C, v);
        let b = |r: usize, c: usize| m[B + 3 * r + c];
        [
            aw[0] + b(0, 0) * v[0] + b(0, 1) * v[1] + b(0, 2) * v[2],
            aw[1] + b(1, 0) * v[0] + b(1, 1) * v[1] + b(1, 2) * v[2],
            aw[2] + b(2, 0) * v[0] + b(2, 1) * v[1] + b(2, 2) * v[2],
            cv[0] + b(0, 0) * w[0] + b(1, 0) * w[1] + b(2, 0) * w[2],
            cv[1] + b(0, 1) * w[0] + b(1, 1) * w[1] + b(2, 1) * w[2],
            cv[2] + b(0, 2) * w[0] + b(1, 2) * w[1] + b(2, 2) * w[2],
        ]
    }

    /// `target += self − U Uᵀ / d` (`inv_d` = 1/d, `u` = `[U_n; U_f]`): the articulated
    /// inertia that body i passes to its parent, both in the same (world) coordinates.
    #[inline(always)]
    pub(crate) fn add_projected_to(&self, u: &[f64; 6], inv_d: f64, target: &mut Self) {
        let un = [u[0], u[1], u[2]];
        let uf = [u[3], u[4], u[5]];
        let (sn, sf) = (un.map(|x| x * inv_d), uf.map(|x| x * inv_d));
        let outer_sym = |p: [f64; 3], s: [f64; 3]| {
            [
                p[0] * s[0],
                p[0] * s[1],
                p[0] * s[2],
                p[1] * s[1],
                p[1] * s[2],
                p[2] * s[2],
            ]
        };
        let mut r = [0.0; 21];
        r[A..B].copy_from_slice(&outer_sym(un, sn));
        for row in 0..3 {
            for col in 0..3 {
                r[B + 3 * row + col] = un[row] * sf[col];
            }
        }
        r[C..].copy_from_slice(&outer_sym(uf, sf));
        for ((t, s), r) in target.m.iter_mut().zip(&self.m).zip(&r) {
            *t += s - r;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Vector3};

    fn sample() -> Inertia {
        Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.3, 0.2),
            Matrix3::new(0.4, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.25),
        )
    }

    fn close(a: &Force, b: &Force) -> bool {
        (a.ang - b.ang).amax() < 1e-13 && (a.lin - b.lin).amax() < 1e-13
    }

    #[test]
    fn rigid_product_matches_inertia() {
        let i = sample();
        let x = Motion::new(Vector3::new(0.5, -1.0, 0.2), Vector3::new(-0.4, 0.8, 1.3));
        assert!(close(
            &ArticulatedInertia::from_rigid(&i).mul_motion(&x),
            &i.mul_motion(&x)
        ));
    }

    #[test]
    fn projection_subtracts_the_outer_product() {
        // (I − U Uᵀ/d) x = I x − U (U·x)/d
        let i = ArticulatedInertia::from_rigid(&sample());
        let u = Force::new(Vector3::new(0.3, -0.2, 0.9), Vector3::new(1.1, 0.4, -0.6));
        let d = 1.7;
        let mut projected = ArticulatedInertia::default();
        let u6 = [u.ang.x, u.ang.y, u.ang.z, u.lin.x, u.lin.y, u.lin.z];
        i.add_projected_to(&u6, 1.0 / d, &mut projected);
        let x = Motion::new(Vector3::new(0.5, -1.0, 0.2), Vector3::new(-0.4, 0.8, 1.3));
        let expected = i.mul_motion(&x) - u.scale(x.dot(&u) / d);
        assert!(close(&projected.mul_motion(&x), &expected));
        // symmetric: y·(P x) = x·(P y)
        let y = Motion::new(Vector3::new(-0.2, 0.7, 0.1), Vector3::new(0.9, -0.3, 0.5));
        let (pxy, pyx) = (
            y.dot(&projected.mul_motion(&x)),
            x.dot(&projected.mul_motion(&y)),
        );
        assert!((pxy - pyx).abs() < 1e-13);
    }
}
