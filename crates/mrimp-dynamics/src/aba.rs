//! Articulated body algorithm: forward dynamics with reflected rotor inertia.
//!
//! Solves `(D(q) + diag(J_m / r²)) q̈ = τ − C(q, q̇) q̇ − G(q)`, the mechanical part of eq. (7)
//! written on the link side (divide eq. (7) by r). The armature term enters ABA exactly as in
//! Featherstone's formulation, `d_i = S_iᵀ U_i + J_m,i / r_i²`.
//!
//! All three sweeps run in world coordinates (Pinocchio's "world convention"): each body's
//! inertia is moved to the world once (as in CRBA), a child's articulated inertia is added to
//! its parent's without a transform, and velocities and accelerations propagate by plain
//! additions. In body coordinates every child would need `λX_i* I_A iX_λ`, two dense 6×6×6
//! products, which cost more than the rest of the algorithm together.

use crate::articulated::ArticulatedInertia;
use crate::data::Data;
use crate::kinematics::forward_kinematics;
use crate::model::Model;
use crate::spatial::Inertia;

/// Joint accelerations q̈ for torques `tau` (length n) into `data.qdd` (also returned).
/// Includes gravity and the model's reflected rotor inertia; rotor damping, joint friction and
/// contact torques are the caller's to put into `tau`. Overwrites the kinematics fields (left
/// at `q`) and ABA's own scratch; `data.v` and `data.a` are not touched.
pub fn forward_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> &'d nalgebra::DVector<f64> {
    forward_kinematics(model, data, q);
    forward_dynamics_from_kinematics(model, data, qd, tau)
}

/// [`forward_dynamics`] for the world placements already in `data.world_x_body` (from
/// [`forward_kinematics`] at the current q): the plant computes them first for its contact
/// query, whose torques are part of `tau`, and this spares it a second kinematics sweep.
/// Writes `data.qdd` (also returned) and ABA's scratch; the kinematics fields are only read.
pub fn forward_dynamics_from_kinematics<'d>(
    model: &Model,
    data: &'d mut Data,
    qd: &[f64],
    tau: &[f64],
) -> &'d nalgebra::DVector<f64> {
    let n = model.nv();
    assert_eq!(qd.len(), n, "qd has the wrong length");
    assert_eq!(tau.len(), n, "tau has the wrong length");
    // every per-body slice cut to n, so that the loops need no index checks on i
    let (joints, armature) = (&model.joints()[..n], &model.armature()[..n]);
    let (placements, inertias) = (&data.world_x_body[..n], &model.inertias()[..n]);
    let bodies = &mut data.aba[..n];
    // Pass 1: world velocities v_i = v_λ + S_i q̇_i, the velocity-product accelerations
    // c_i = v_i × S_i q̇_i = v_λ × S_i q̇_i (Ṡ_i = v_i × S_i in world coordinates; S q̇ × S q̇
    // vanishes, exactly in floating point too, so a root body has c = 0), rigid inertias and
    // the bias forces p_i = v_i ×* I_i v_i.
    for i in 0..n {
        let x = &placements[i];
        let s = model.subspace_in(i, x);
        let s = [s.ang.x, s.ang.y, s.ang.z, s.lin.x, s.lin.y, s.lin.z];
        let inertia = x.act_inertia(&inertias[i]);
        let vj = s.map(|e| e * qd[i]);
        let (v, c) = match joints[i].parent {
            Some(p) => {
                let vp = &bodies[p].v;
                (add6(vp, &vj), cross_motion(vp, &vj))
            }
            None => (vj, [0.0; 6]),
        };
        let b = &mut bodies[i];
        b.s = s;
        b.v = v;
        b.c = c;
        b.p = cross_force(&v, &rigid_mul(&inertia, &v));
        b.ia = ArticulatedInertia::from_rigid(&inertia);
    }
    // Pass 2 (leaves first): U_i = I_A,i S_i, d_i = S_iᵀ U_i + J_m,i/r_i² (eq. (7)),
    // u_i = τ_i − S_iᵀ p_i, and the parent's I_A,λ += I_A,i − U_i U_iᵀ/d_i,
    // p_λ += p_i + I_A,i c_i + U_i (u_i − U_iᵀ c_i)/d_i. 1/d_i is kept for pass 3.
    for i in (0..n).rev() {
        let (head, tail) = bodies.split_at_mut(i);
        let b = &mut tail[0];
        let u_vec = b.ia.mul6(&b.s);
        let inv_d = 1.0 / (dot6(&b.s, &u_vec) + armature[i]);
        let u = tau[i] - dot6(&b.s, &b.p);
        b.u = u_vec;
        b.inv_d = inv_d;
        b.uu = u;
        if let Some(p) = joints[i].parent {
            let parent = &mut head[p];
            b.ia.add_projected_to(&u_vec, inv_d, &mut parent.ia);
            let ic = b.ia.mul6(&b.c);
            let k = (u - dot6(&b.c, &u_vec)) * inv_d;
            for e in 0..6 {
                parent.p[e] += b.p[e] + ic[e] + u_vec[e] * k;
            }
        }
    }
    // Pass 3 (root first): a_i = a_λ + c_i + S_i q̈_i with q̈_i = (u_i − U_iᵀ(a_λ + c_i))/d_i,
    // gravity entering as the base acceleration −g.
    let g = model.gravity();
    let a0 = [0.0, 0.0, 0.0, -g.x, -g.y, -g.z];
    let qdd = &mut data.qdd.as_mut_slice()[..n];
    for i in 0..n {
        let a_parent = match joints[i].parent {
            Some(p) => bodies[p].a,
            None => a0,
        };
        let b = &mut bodies[i];
        let a = add6(&a_parent, &b.c);
        let qdd_i = (b.uu - dot6(&a, &b.u)) * b.inv_d;
        qdd[i] = qdd_i;
        b.a = std::array::from_fn(|e| a[e] + b.s[e] * qdd_i);
    }
    &data.qdd
}

/// Per-body state of [`forward_dynamics_from_kinematics`], world coordinates, spatial vectors
/// as `[angular; linear]`: kept together so that each sweep touches one record per body.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct AbaBody {
    /// Motion subspace S_i.
    s: [f64; 6],
    /// Velocity v_i.
    v: [f64; 6],
    /// Velocity-product acceleration c_i.
    c: [f64; 6],
    /// Bias force p_i, then (children added) the articulated bias force.
    p: [f64; 6],
    /// U_i = I_A,i S_i.
    u: [f64; 6],
    /// Articulated inertia I_A,i.
    ia: ArticulatedInertia,
    /// 1/d_i.
    inv_d: f64,
    /// u_i = τ_i − S_iᵀ p_i.
    uu: f64,
    /// Acceleration a_i.
    a: [f64; 6],
}

#[inline(always)]
fn add6(a: &[f64; 6], b: &[f64; 6]) -> [f64; 6] {
    std::array::from_fn(|k| a[k] + b[k])
}

#[inline(always)]
fn dot6(a: &[f64; 6], b: &[f64; 6]) -> f64 {
    (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) + (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
}

#[inline(always)]
fn cross3(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline(always)]
fn split(x: &[f64; 6]) -> ([f64; 3], [f64; 3]) {
    ([x[0], x[1], x[2]], [x[3], x[4], x[5]])
}

#[inline(always)]
fn join(a: [f64; 3], b: [f64; 3]) -> [f64; 6] {
    [a[0], a[1], a[2], b[0], b[1], b[2]]
}

/// Motion cross product `x × y` (Featherstone's crm).
#[inline(always)]
fn cross_motion(x: &[f64; 6], y: &[f64; 6]) -> [f64; 6] {
    let ((xw, xv), (yw, yv)) = (split(x), split(y));
    let (l1, l2) = (cross3(xw, yv), cross3(xv, yw));
    join(cross3(xw, yw), std::array::from_fn(|k| l1[k] + l2[k]))
}

/// Force cross product `x ×* f` (Featherstone's crf).
#[inline(always)]
fn cross_force(x: &[f64; 6], f: &[f64; 6]) -> [f64; 6] {
    let ((xw, xv), (fn_, ff)) = (split(x), split(f));
    let (a1, a2) = (cross3(xw, fn_), cross3(xv, ff));
    join(std::array::from_fn(|k| a1[k] + a2[k]), cross3(xw, ff))
}

/// Rigid-body inertia times a motion, `(Ī ω + h × ν, m ν − h × ω)`.
#[inline(always)]
fn rigid_mul(inertia: &Inertia, x: &[f64; 6]) -> [f64; 6] {
    let (w, v) = split(x);
    let i = &inertia.rot_inertia;
    let h = [
        inertia.first_moment.x,
        inertia.first_moment.y,
        inertia.first_moment.z,
    ];
    let m = inertia.mass;
    let (hv, hw) = (cross3(h, v), cross3(h, w));
    let iw: [f64; 3] =
        std::array::from_fn(|r| i[(r, 0)] * w[0] + i[(r, 1)] * w[1] + i[(r, 2)] * w[2]);
    join(
        std::array::from_fn(|k| iw[k] + hv[k]),
        std::array::from_fn(|k| m * v[k] - hw[k]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::{random_model, random_state, rng, RandomModelSpec};
    use crate::{crba, rnea};
    use nalgebra::{DMatrix, DVector};

    /// ABA against the dense solve `(D + diag(J_m/r²)) q̈ = τ − (C q̇ + G)` with D from CRBA and
    /// C q̇ + G from RNEA, on random chains and trees with prismatic joints, rotated placements
    /// and rotated inertial frames. The two differ by rounding amplified by the condition
    /// number of D (below 10⁴ on these models), hence 1e-10 relative.
    #[test]
    fn matches_dense_solve_on_random_trees() {
        for (k, &n) in [1usize, 2, 3, 5, 8, 12].iter().enumerate() {
            for branching in [0.0, 0.5] {
                let spec = RandomModelSpec {
                    joints: n,
                    branching,
                    prismatic: 0.3,
                    distinct_drives: true,
                };
                let model = random_model(spec, 500 + k as u64);
                let mut data = Data::new(&model);
                let mut r = rng(17 + k as u64);
                for _ in 0..4 {
                    let (q, qd, tau) = random_state(&model, &mut r);
                    let mut d: DMatrix<f64> = crba::mass_matrix(&model, &mut data, &q).clone();
                    for i in 0..n {
                        d[(i, i)] += model.armature()[i];
                    }
                    let bias = rnea::rnea(&model, &mut data, &q, &qd, &vec![0.0; n]).clone();
                    let rhs = DVector::from_column_slice(&tau) - bias;
                    let expected = d.cholesky().expect("D is positive definite").solve(&rhs);
                    let got = forward_dynamics(&model, &mut data, &q, &qd, &tau).clone();
                    let err = (&got - &expected).amax() / (1.0 + expected.amax());
                    assert!(err < 1e-10, "n = {n}, branching {branching}: error {err}");
                }
            }
        }
    }
}
