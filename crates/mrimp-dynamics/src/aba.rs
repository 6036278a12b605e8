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
use crate::rnea::base_acceleration;
use crate::spatial::Motion;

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
    let armature = &model.armature()[..n];
    // Pass 1: world velocities v_i = v_λ + S_i q̇_i, the velocity-product accelerations
    // c_i = v_i × S_i q̇_i = v_λ × S_i q̇_i (Ṡ_i = v_i × S_i in world coordinates; S q̇ × S q̇
    // vanishes, exactly in floating point too, so a root body has c = 0), rigid inertias and
    // the bias forces p_i = v_i ×* I_i v_i.
    for (i, joint) in model.joints().iter().enumerate() {
        let x = &data.world_x_body[i];
        let s = model.subspace_in(i, x);
        let inertia = x.act_inertia(model.inertia(i));
        let vj = s.scale(qd[i]);
        let (v, c) = match joint.parent {
            Some(p) => {
                let vp = data.ab_v[p];
                (vp + vj, vp.cross_motion(&vj))
            }
            None => (vj, Motion::ZERO),
        };
        data.world_subspace[i] = s;
        data.ab_v[i] = v;
        data.ab_c[i] = c;
        data.ab_bias[i] = v.cross_force(&inertia.mul_motion(&v));
        data.ab_inertia[i] = ArticulatedInertia::from_rigid(&inertia);
    }
    // Pass 2 (leaves first): U_i = I_A,i S_i, d_i = S_iᵀ U_i + J_m,i/r_i² (eq. (7)),
    // u_i = τ_i − S_iᵀ p_i, and the parent's I_A,λ += I_A,i − U_i U_iᵀ/d_i,
    // p_λ += p_i + I_A,i c_i + U_i (u_i − U_iᵀ c_i)/d_i. 1/d_i is kept for pass 3.
    for i in (0..n).rev() {
        let s = data.world_subspace[i];
        let (head, tail) = data.ab_inertia.split_at_mut(i);
        let ia = &tail[0];
        let u_vec = ia.mul_motion(&s);
        let inv_d = 1.0 / (s.dot(&u_vec) + armature[i]);
        let u = tau[i] - s.dot(&data.ab_bias[i]);
        data.ab_u[i] = u_vec;
        data.ab_d[i] = inv_d;
        data.ab_uu[i] = u;
        if let Some(p) = model.joint(i).parent {
            let c = data.ab_c[i];
            ia.add_projected_to(&u_vec, inv_d, &mut head[p]);
            let pa = data.ab_bias[i] + ia.mul_motion(&c) + u_vec.scale((u - c.dot(&u_vec)) * inv_d);
            data.ab_bias[p] += pa;
        }
    }
    // Pass 3 (root first): a_i = a_λ + c_i + S_i q̈_i with q̈_i = (u_i − U_iᵀ(a_λ + c_i))/d_i,
    // gravity entering as the base acceleration −g.
    let a0 = base_acceleration(model, true);
    for (i, joint) in model.joints().iter().enumerate() {
        let a_parent = joint.parent.map_or(a0, |p| data.ab_a[p]);
        let a = a_parent + data.ab_c[i];
        let qdd_i = (data.ab_uu[i] - a.dot(&data.ab_u[i])) * data.ab_d[i];
        data.qdd[i] = qdd_i;
        data.ab_a[i] = a + data.world_subspace[i].scale(qdd_i);
    }
    &data.qdd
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
