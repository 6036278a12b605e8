//! Articulated body algorithm: forward dynamics with reflected rotor inertia.
//!
//! Solves `(D(q) + diag(J_m / r²)) q̈ = τ − C(q, q̇) q̇ − G(q)`, the mechanical part of eq. (7)
//! written on the link side (divide eq. (7) by r). The armature term enters ABA exactly as in
//! Featherstone's formulation, `d_i = S_iᵀ U_i + J_m,i / r_i²`.

use nalgebra::{Matrix3, Matrix6, Vector6};

use crate::data::Data;
use crate::kinematics::forward_kinematics;
use crate::model::Model;
use crate::rnea::base_acceleration;
use crate::spatial::{Force, Inertia, Motion, Transform};

#[inline]
fn to6(m: &Motion) -> Vector6<f64> {
    Vector6::new(m.ang.x, m.ang.y, m.ang.z, m.lin.x, m.lin.y, m.lin.z)
}

#[inline]
fn force6(f: &Force) -> Vector6<f64> {
    Vector6::new(f.ang.x, f.ang.y, f.ang.z, f.lin.x, f.lin.y, f.lin.z)
}

#[inline]
fn skew(v: &nalgebra::Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

fn inertia_matrix(i: &Inertia) -> Matrix6<f64> {
    let hx = skew(&i.first_moment);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&i.rot_inertia);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(Matrix3::identity() * i.mass));
    m
}

/// 6×6 force transform `a_X_b*` of a placement `a_X_b`.
fn force_transform(x: &Transform) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&x.rot);
    m.fixed_view_mut::<3, 3>(0, 3)
        .copy_from(&(skew(&x.trans) * x.rot));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&x.rot);
    m
}

/// Joint accelerations q̈ for torques `tau` (length n) into `data.qdd` (also returned).
/// Includes gravity and the model's reflected rotor inertia; rotor damping, joint friction and
/// contact torques are the caller's to put into `tau`. Overwrites kinematics, `v`, `a`.
pub fn forward_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> &'d nalgebra::DVector<f64> {
    let n = model.nv();
    assert_eq!(qd.len(), n, "qd has the wrong length");
    assert_eq!(tau.len(), n, "tau has the wrong length");
    forward_kinematics(model, data, q);
    for (i, joint) in model.joints().iter().enumerate() {
        let vj = joint.motion_subspace().scale(qd[i]);
        let v_parent = joint.parent.map_or(Motion::ZERO, |p| data.v[p]);
        let v = data.parent_x_body[i].inv_act_motion(&v_parent) + vj;
        data.v[i] = v;
        // velocity-product acceleration c_i, kept in data.a until pass 3
        data.a[i] = v.cross_motion(&vj);
        let inertia = model.inertia(i);
        data.ab_inertia[i] = inertia_matrix(inertia);
        data.ab_bias[i] = force6(&v.cross_force(&inertia.mul_motion(&v)));
    }
    for i in (0..n).rev() {
        let joint = model.joint(i);
        let s = to6(&joint.motion_subspace());
        let u_vec = data.ab_inertia[i] * s;
        let d = s.dot(&u_vec) + model.armature()[i];
        let u = tau[i] - s.dot(&data.ab_bias[i]);
        data.ab_u[i] = u_vec;
        data.ab_d[i] = d;
        data.ab_uu[i] = u;
        if let Some(p) = joint.parent {
            let ia = data.ab_inertia[i] - u_vec * u_vec.transpose() / d;
            let pa = data.ab_bias[i] + ia * to6(&data.a[i]) + u_vec * (u / d);
            let xf = force_transform(&data.parent_x_body[i]);
            data.ab_inertia[p] += xf * ia * xf.transpose();
            data.ab_bias[p] += xf * pa;
        }
    }
    let a0 = base_acceleration(model, true);
    for (i, joint) in model.joints().iter().enumerate() {
        let a_parent = joint.parent.map_or(a0, |p| data.a[p]);
        let s = joint.motion_subspace();
        let a = data.parent_x_body[i].inv_act_motion(&a_parent) + data.a[i];
        let qdd_i = (data.ab_uu[i] - data.ab_u[i].dot(&to6(&a))) / data.ab_d[i];
        data.qdd[i] = qdd_i;
        data.a[i] = a + s.scale(qdd_i);
    }
    &data.qdd
}
