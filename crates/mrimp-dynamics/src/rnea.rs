//! Recursive Newton-Euler: inverse dynamics and its Slotine-Li form.
//!
//! τ = D(q) q̈ + C(q, q̇) q̇ + G(q)  (eq. 1 without contact), and
//! τ_SL = D(q) q̈_r + C(q, q̇) q̇_r + G(q) with the factorisation C of [`crate::coriolis`], for
//! which Ḋ − 2C is skew symmetric (the paper's Property 2).

use crate::data::Data;
use crate::kinematics::forward_kinematics;
use crate::model::Model;
use crate::planar::{self, TorqueTarget};
use crate::spatial::{Force, Inertia, Motion};

/// Gravity as the base's spatial acceleration (the usual RNEA trick: a₀ = −g).
#[inline]
pub(crate) fn base_acceleration(model: &Model, with_gravity: bool) -> Motion {
    if with_gravity {
        Motion::new(nalgebra::Vector3::zeros(), -model.gravity())
    } else {
        Motion::ZERO
    }
}

/// Inverse dynamics τ = D q̈ + C q̇ + G for joint positions, velocities and accelerations
/// (each of length n). Result in `data.tau` (also returned); overwrites kinematics, `v`, `a`, and
/// uses `f` as scratch. Planar models take the in-plane path of `crate::planar`.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> &'d nalgebra::DVector<f64> {
    assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
    assert_eq!(qdd.len(), model.nv(), "qdd has the wrong length");
    if let Some(joints) = model.planar_joints() {
        planar::kinematics(model, joints, data, q);
        planar::inverse_dynamics(model, joints, data, qd, None, qdd, TorqueTarget::Tau);
        return &data.tau;
    }
    forward_kinematics(model, data, q);
    let a0 = base_acceleration(model, true);
    for (i, joint) in model.joints().iter().enumerate() {
        let s = joint.motion_subspace();
        let vj = s.scale(qd[i]);
        let (v_parent, a_parent) = match joint.parent {
            Some(p) => (data.v[p], data.a[p]),
            None => (Motion::ZERO, a0),
        };
        let x = &data.parent_x_body[i];
        let v = x.inv_act_motion(&v_parent) + vj;
        let a = x.inv_act_motion(&a_parent) + s.scale(qdd[i]) + v.cross_motion(&vj);
        let inertia = model.inertia(i);
        data.f[i] = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
        data.v[i] = v;
        data.a[i] = a;
    }
    backward_torques(model, data, Target::Tau);
    &data.tau
}

/// Generalised gravity G(q) in `data.tau` is *not* touched: result in `data.gravity`.
pub fn gravity<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d nalgebra::DVector<f64> {
    forward_kinematics(model, data, q);
    let a0 = base_acceleration(model, true);
    for (i, joint) in model.joints().iter().enumerate() {
        let a_parent = match joint.parent {
            Some(p) => data.a[p],
            None => a0,
        };
        let a = data.parent_x_body[i].inv_act_motion(&a_parent);
        data.f[i] = model.inertia(i).mul_motion(&a);
        data.a[i] = a;
    }
    backward_torques(model, data, Target::Gravity);
    &data.gravity
}

/// Slotine-Li torques τ_SL = D(q) q̈_r + C(q, q̇) q̇_r + G(q) by a modified Newton-Euler pass.
/// Result in `data.tau_sl` (also returned). With q̇_r = q̇ and q̈_r = q̈ it equals [`rnea`].
pub fn slotine_li<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> &'d nalgebra::DVector<f64> {
    assert_eq!(qd_r.len(), model.nv(), "qd_r has the wrong length");
    assert_eq!(qdd_r.len(), model.nv(), "qdd_r has the wrong length");
    if let Some(joints) = model.planar_joints() {
        assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
        planar::kinematics(model, joints, data, q);
        let target = TorqueTarget::TauSl;
        planar::inverse_dynamics(model, joints, data, qd, Some(qd_r), qdd_r, target);
        return &data.tau_sl;
    }
    body_velocities(model, data, q, qd);
    slotine_li_forces(model, data, |i| qd_r[i], |i| qdd_r[i], true);
    backward_torques(model, data, Target::TauSl);
    &data.tau_sl
}

/// Kinematics and body velocities v_i (body coordinates) into `data.v`.
pub(crate) fn body_velocities(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) {
    assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
    if let Some(joints) = model.planar_joints() {
        planar::kinematics(model, joints, data, q);
        planar::body_velocities(model, joints, data, qd);
        return;
    }
    forward_kinematics(model, data, q);
    for (i, joint) in model.joints().iter().enumerate() {
        let vj = joint.motion_subspace().scale(qd[i]);
        let v_parent = joint.parent.map_or(Motion::ZERO, |p| data.v[p]);
        data.v[i] = data.parent_x_body[i].inv_act_motion(&v_parent) + vj;
    }
}

/// Body-level Slotine-Li force: `I a_r + B(I, v) v_r` with
/// `B(I, v) w = ½[v ×* (I w) + w ×* (I v) − I (v × w)]`, the factorisation whose sum over the
/// tree makes Ḋ − 2C skew symmetric (Echeandia & Wensing 2021, in Plücker form).
#[inline]
pub(crate) fn slotine_li_body_force(
    inertia: &Inertia,
    a_r: &Motion,
    v: &Motion,
    v_r: &Motion,
) -> Force {
    let iv = inertia.mul_motion(v);
    let ivr = inertia.mul_motion(v_r);
    let coupling =
        v.cross_force(&ivr) + v_r.cross_force(&iv) - inertia.mul_motion(&v.cross_motion(v_r));
    inertia.mul_motion(a_r) + coupling.scale(0.5)
}

/// Forward pass of the Slotine-Li recursion on velocities already in `data.v`:
/// `v_r,i = iXλ v_r,λ + S_i q̇_r,i`, `a_r,i = iXλ a_r,λ + S_i q̈_r,i + v_i × S_i q̇_r,i`,
/// then body forces into `data.f`.
pub(crate) fn slotine_li_forces(
    model: &Model,
    data: &mut Data,
    qd_r: impl Fn(usize) -> f64,
    qdd_r: impl Fn(usize) -> f64,
    with_gravity: bool,
) {
    let a0 = base_acceleration(model, with_gravity);
    for (i, joint) in model.joints().iter().enumerate() {
        let s = joint.motion_subspace();
        let (vr_parent, ar_parent) = match joint.parent {
            Some(p) => (data.v_r[p], data.a[p]),
            None => (Motion::ZERO, a0),
        };
        let x = &data.parent_x_body[i];
        let vrj = s.scale(qd_r(i));
        let v = data.v[i];
        let v_r = x.inv_act_motion(&vr_parent) + vrj;
        let a_r = x.inv_act_motion(&ar_parent) + s.scale(qdd_r(i)) + v.cross_motion(&vrj);
        data.f[i] = slotine_li_body_force(model.inertia(i), &a_r, &v, &v_r);
        data.v_r[i] = v_r;
        data.a[i] = a_r;
    }
}

#[derive(Clone, Copy)]
pub(crate) enum Target {
    Tau,
    TauSl,
    Gravity,
    Scratch,
}

/// Backward pass: τ_i = S_iᵀ f_i, f_λ += λX_i* f_i. Consumes `data.f`.
pub(crate) fn backward_torques(model: &Model, data: &mut Data, target: Target) {
    for i in (0..model.nv()).rev() {
        let joint = model.joint(i);
        let f = data.f[i];
        let tau_i = joint.motion_subspace().dot(&f);
        match target {
            Target::Tau => data.tau[i] = tau_i,
            Target::TauSl => data.tau_sl[i] = tau_i,
            Target::Gravity => data.gravity[i] = tau_i,
            Target::Scratch => data.scratch[i] = tau_i,
        }
        if let Some(p) = joint.parent {
            let fp = data.parent_x_body[i].act_force(&f);
            data.f[p] += fp;
        }
    }
}
