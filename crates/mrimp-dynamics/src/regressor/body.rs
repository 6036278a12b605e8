//! The 6×10 force regressor of one body, `f = A π`, in closed form.
//!
//! Every regressor row is `Y(j, block i) = u_jᵀ A_i` with `u_j` = S_j in body-i coordinates, so
//! building `A_i` once per body leaves one 6×10 vector-matrix product per (body, ancestor) pair.
//! Evaluating `φ(u, ·)` per pair instead (the former scheme) costs two or three bilinear forms
//! and two motion cross products per pair; this is what made the regressors slow on deep trees.
//!
//! Derivation (`docs/regressor.md` §3 for the force): with body velocity `v = (ω, ν)`, reference
//! velocity `v_r = (ω_r, ν_r)` and reference acceleration `a_r = (α, β)`, the Slotine-Li body force
//! `I a_r + ½[v ×* I v_r + v_r ×* I v − I (v × v_r)]` is, per parameter group,
//!
//! * mass:           `(0, m γ)` with `γ = β + ω_r × ν`;
//! * first moment:   `(h × γ, M h)` with `M = [α']× + P − tr(P) 1`, `α' = α − ½ ω × ω_r`,
//!   `P = ½(ω ω_rᵀ + ω_r ωᵀ)`;
//! * rot. inertia:   `(I α' + ½(ω × I ω_r + ω_r × I ω), 0)`.
//!
//! With `v_r = v`, `a_r = a` this is the classical RNEA force `I a + v ×* I v` (then `α' = α`,
//! `P = ω ωᵀ`), so one block serves both regressors.

use crate::spatial::{Motion, PARAMS_PER_BODY};

/// `A` of one body. The moment rows depend on all parameters but the mass (column 0 is zero);
/// the force rows only on m and h (columns 0..4), so only those are stored.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct BodyRegressor {
    /// Rows 0..3 (moment), all 10 columns; column 0 is zero.
    top: [[f64; PARAMS_PER_BODY]; 3],
    /// Rows 3..6 (force), columns 0..4.
    bot: [[f64; 4]; 3],
}

impl BodyRegressor {
    /// Block of the Slotine-Li body force for velocity `v`, reference velocity `v_r` and
    /// reference acceleration `a_r` (all in body coordinates).
    #[inline]
    pub(crate) fn new(v: &Motion, v_r: &Motion, a_r: &Motion) -> Self {
        let (w, nu) = (&v.ang, &v.lin);
        let wr = &v_r.ang;
        let gamma = a_r.lin + wr.cross(nu);
        let al = a_r.ang - w.cross(wr) * 0.5;
        let p11 = w.x * wr.x;
        let p22 = w.y * wr.y;
        let p33 = w.z * wr.z;
        let p12 = 0.5 * (w.x * wr.y + w.y * wr.x);
        let p13 = 0.5 * (w.x * wr.z + w.z * wr.x);
        let p23 = 0.5 * (w.y * wr.z + w.z * wr.y);
        let tr = p11 + p22 + p33;
        let (gx, gy, gz) = (gamma.x, gamma.y, gamma.z);
        let (ax, ay, az) = (al.x, al.y, al.z);
        // columns: m, hx, hy, hz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz
        let top = [
            [
                0.0,
                0.0,
                gz,
                -gy,
                ax,
                ay - p13,
                -p23,
                az + p12,
                p22 - p33,
                p23,
            ],
            [
                0.0,
                -gz,
                0.0,
                gx,
                p13,
                ax + p23,
                ay,
                p33 - p11,
                az - p12,
                -p13,
            ],
            [
                0.0,
                gy,
                -gx,
                0.0,
                -p12,
                p11 - p22,
                p12,
                ax - p23,
                ay + p13,
                az,
            ],
        ];
        let bot = [
            [gx, p11 - tr, p12 - az, p13 + ay],
            [gy, p12 + az, p22 - tr, p23 - ax],
            [gz, p13 - ay, p23 + ax, p33 - tr],
        ];
        Self { top, bot }
    }

    /// `uᵀ A`: the 10 regressor entries a joint with motion subspace `u` (body coordinates)
    /// sees of this body.
    #[inline]
    pub(crate) fn row(&self, u: &Motion) -> [f64; PARAMS_PER_BODY] {
        let (a, l) = (&u.ang, &u.lin);
        let mut r = [0.0; PARAMS_PER_BODY];
        for (k, rk) in r.iter_mut().enumerate() {
            *rk = a.x * self.top[0][k] + a.y * self.top[1][k] + a.z * self.top[2][k];
        }
        for (k, rk) in r.iter_mut().take(4).enumerate() {
            *rk += l.x * self.bot[0][k] + l.y * self.bot[1][k] + l.z * self.bot[2][k];
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spatial::Inertia;
    use nalgebra::{Matrix3, SVector, Vector3};

    fn slotine_li_force(inertia: &Inertia, v: &Motion, v_r: &Motion, a_r: &Motion) -> Motion {
        let f = crate::rnea::slotine_li_body_force(inertia, a_r, v, v_r);
        Motion::new(f.ang, f.lin)
    }

    #[test]
    fn block_times_parameters_is_the_body_force() {
        let inertia = Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.3, 0.2),
            Matrix3::new(0.4, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.25),
        );
        let pi = SVector::<f64, 10>::from(inertia.to_parameters());
        let v = Motion::new(Vector3::new(0.5, -1.0, 0.2), Vector3::new(-0.4, 0.8, 1.3));
        let v_r = Motion::new(Vector3::new(-0.7, 0.3, 1.1), Vector3::new(0.2, -0.6, 0.9));
        let a_r = Motion::new(Vector3::new(1.5, 0.4, -2.0), Vector3::new(0.3, 9.81, -1.2));
        for v_r in [v, v_r] {
            let block = BodyRegressor::new(&v, &v_r, &a_r);
            let f = slotine_li_force(&inertia, &v, &v_r, &a_r);
            for k in 0..6 {
                let mut u = [0.0; 6];
                u[k] = 1.0;
                let u = Motion::new(
                    Vector3::new(u[0], u[1], u[2]),
                    Vector3::new(u[3], u[4], u[5]),
                );
                let row = SVector::<f64, 10>::from(block.row(&u));
                let expected = if k < 3 { f.ang[k] } else { f.lin[k - 3] };
                assert!((row.dot(&pi) - expected).abs() < 1e-12, "row {k}");
            }
        }
    }
}
