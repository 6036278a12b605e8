//! Frame Jacobians (world-aligned) and the acceleration bias J̇·q̇.

use nalgebra::Vector3;

use crate::data::Data;
use crate::kinematics::{forward_kinematics, forward_kinematics_bias, frame_placement};
use crate::model::{JointKind, Model};
use crate::{planar, planar_jacobian};

/// Jacobian of frame `frame_id` at `q`, world-aligned: rows 0..3 map q̇ to the frame's angular
/// velocity in world axes, rows 3..6 to the world velocity of the frame origin.
///
/// Writes `data.jacobian` (6×n) and the kinematics fields; returns nothing else.
pub fn frame_jacobian(model: &Model, data: &mut Data, q: &[f64], frame_id: usize) {
    forward_kinematics(model, data, q);
    frame_jacobian_from_kinematics(model, data, frame_id);
}

/// As [`frame_jacobian`], for kinematics already computed at the current `q`.
pub fn frame_jacobian_from_kinematics(model: &Model, data: &mut Data, frame_id: usize) {
    if model.planar_joints().is_some() {
        planar_jacobian::frame_jacobian(model, data, frame_id);
        return;
    }
    data.jacobian.fill(0.0);
    let Some(body) = model.frame(frame_id).body else {
        return;
    };
    let origin = frame_placement(model, data, frame_id).trans;
    for &j in model.ancestors(body) {
        let x = &data.world_x_body[j];
        let axis = x.rot * model.joint(j).axis;
        let (ang, lin) = match model.joint(j).kind {
            JointKind::Revolute => (axis, axis.cross(&(origin - x.trans))),
            JointKind::Prismatic => (Vector3::zeros(), axis),
        };
        data.jacobian.fixed_view_mut::<3, 1>(0, j).copy_from(&ang);
        data.jacobian.fixed_view_mut::<3, 1>(3, j).copy_from(&lin);
    }
}

/// Classical acceleration bias J̇(q, q̇)·q̇ of frame `frame_id`, world-aligned:
/// `(angular, linear)` such that `[ω̇; p̈] = J q̈ + J̇ q̇`.
///
/// Overwrites `data.v` and `data.a`.
pub fn frame_jdot_qdot(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame_id: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    forward_kinematics_bias(model, data, q, qd);
    frame_classical_acceleration(model, data, frame_id)
}

/// Classical (angular, linear) acceleration of a frame origin in world axes from the body
/// velocities and accelerations in `data.v`, `data.a`.
pub fn frame_classical_acceleration(
    model: &Model,
    data: &Data,
    frame_id: usize,
) -> (Vector3<f64>, Vector3<f64>) {
    let frame = model.frame(frame_id);
    let Some(body) = frame.body else {
        return (Vector3::zeros(), Vector3::zeros());
    };
    let v = frame.placement.inv_act_motion(&data.v[body]);
    let a = frame.placement.inv_act_motion(&data.a[body]);
    let rot = data.world_x_body[body].rot * frame.placement.rot;
    (rot * a.ang, rot * (a.lin + v.ang.cross(&v.lin)))
}

/// World-aligned (angular, linear) velocity of a frame origin from `data.v`.
pub fn frame_velocity(model: &Model, data: &Data, frame_id: usize) -> (Vector3<f64>, Vector3<f64>) {
    let frame = model.frame(frame_id);
    let Some(body) = frame.body else {
        return (Vector3::zeros(), Vector3::zeros());
    };
    let v = frame.placement.inv_act_motion(&data.v[body]);
    let rot = data.world_x_body[body].rot * frame.placement.rot;
    (rot * v.ang, rot * v.lin)
}

/// Time derivative J̇(q, q̇) of the world-aligned frame Jacobian, into `data.jacobian_dot`
/// (6×n, same layout as [`frame_jacobian`]); also leaves J(q) in `data.jacobian`.
///
/// Column j of J for a revolute joint is `(a_j, a_j × (p − o_j))` with `a_j` the world axis and
/// `o_j` the joint origin; since `ȧ_j = ω_j × a_j` (ω_j the angular velocity of body j),
/// `d/dt col_j = (ω_j × a_j, (ω_j × a_j) × (p − o_j) + a_j × (ṗ − ȯ_j))`; a prismatic column
/// `(0, a_j)` has derivative `(0, ω_j × a_j)`. Overwrites kinematics and, except for a planar
/// model (whose J̇ needs no body velocities, `planar_jacobian.rs`), `data.v`.
pub fn frame_jacobian_time_derivative(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame_id: usize,
) {
    if let Some(joints) = model.planar_joints() {
        assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
        planar::kinematics(model, joints, data, q);
        planar_jacobian::frame_jacobian_time_derivative(model, data, qd, frame_id);
        return;
    }
    crate::rnea::body_velocities(model, data, q, qd);
    frame_jacobian_from_kinematics(model, data, frame_id);
    data.jacobian_dot.fill(0.0);
    let Some(body) = model.frame(frame_id).body else {
        return;
    };
    let origin = frame_placement(model, data, frame_id).trans;
    let (_, origin_velocity) = frame_velocity(model, data, frame_id);
    for &j in model.ancestors(body) {
        let x = &data.world_x_body[j];
        let axis = x.rot * model.joint(j).axis;
        // world angular velocity of body j and world velocity of its origin
        let omega = x.rot * data.v[j].ang;
        let joint_origin_velocity = x.rot * data.v[j].lin;
        let axis_dot = omega.cross(&axis);
        let (ang, lin) = match model.joint(j).kind {
            JointKind::Revolute => (
                axis_dot,
                axis_dot.cross(&(origin - x.trans))
                    + axis.cross(&(origin_velocity - joint_origin_velocity)),
            ),
            JointKind::Prismatic => (Vector3::zeros(), axis_dot),
        };
        data.jacobian_dot
            .fixed_view_mut::<3, 1>(0, j)
            .copy_from(&ang);
        data.jacobian_dot
            .fixed_view_mut::<3, 1>(3, j)
            .copy_from(&lin);
    }
}
