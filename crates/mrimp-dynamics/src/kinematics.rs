//! Forward kinematics: body and frame placements, velocities and accelerations.

use crate::data::Data;
use crate::model::Model;
use crate::spatial::{Motion, Transform};

/// Placements of every body for joint positions `q` (length n).
///
/// Writes `data.parent_x_body` and `data.world_x_body`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) {
    assert_eq!(q.len(), model.nv(), "q has the wrong length");
    for (i, joint) in model.joints().iter().enumerate() {
        let trans = model.joint_translation(i, q[i]);
        // Field-wise stores: building a `Transform` temporary and copying it made the copy's
        // 16-byte loads straddle the temporary's 8-byte stores (a store-forwarding stall that
        // cost a third of forward kinematics).
        let parent = joint.parent.map(|p| &data.world_x_body[p]);
        let (rot, world_rot) = model.joint_and_world_rotation(i, q[i], parent.map(|x| &x.rot));
        let world_trans = match parent {
            Some(x) => x.rot * trans + x.trans,
            None => trans,
        };
        let local = &mut data.parent_x_body[i];
        local.rot = rot;
        local.trans = trans;
        let world = &mut data.world_x_body[i];
        world.rot = world_rot;
        world.trans = world_trans;
    }
}

/// Forward kinematics plus body velocities and accelerations (body coordinates, no gravity).
///
/// Writes `data.parent_x_body`, `data.world_x_body`, `data.v` and `data.a`.
pub fn forward_kinematics_derivatives(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) {
    assert_eq!(qdd.len(), model.nv(), "qdd has the wrong length");
    propagate(model, data, q, qd, Some(qdd));
}

/// Forward kinematics plus velocities and the velocity-product accelerations (q̈ = 0).
pub(crate) fn forward_kinematics_bias(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) {
    propagate(model, data, q, qd, None);
}

fn propagate(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], qdd: Option<&[f64]>) {
    forward_kinematics(model, data, q);
    assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
    for (i, joint) in model.joints().iter().enumerate() {
        let s = joint.motion_subspace();
        let vj = s.scale(qd[i]);
        let (v_parent, a_parent) = match joint.parent {
            Some(p) => (data.v[p], data.a[p]),
            None => (Motion::ZERO, Motion::ZERO),
        };
        let x = &data.parent_x_body[i];
        let v = x.inv_act_motion(&v_parent) + vj;
        let qdd_i = qdd.map_or(0.0, |a| a[i]);
        data.a[i] = x.inv_act_motion(&a_parent) + s.scale(qdd_i) + v.cross_motion(&vj);
        data.v[i] = v;
    }
}

/// World placement `world_X_frame` of frame `frame_id`; needs [`forward_kinematics`] first.
#[inline]
pub fn frame_placement(model: &Model, data: &Data, frame_id: usize) -> Transform {
    let frame = model.frame(frame_id);
    match frame.body {
        Some(b) => data.world_x_body[b].compose(&frame.placement),
        None => frame.placement,
    }
}

/// World position of the origin of frame `frame_id` (the translation of [`frame_placement`],
/// the same arithmetic, without the rotation product); needs [`forward_kinematics`] first.
#[inline]
pub fn frame_origin(model: &Model, data: &Data, frame_id: usize) -> [f64; 3] {
    let frame = model.frame(frame_id);
    let p = match frame.body {
        Some(b) => {
            let x = &data.world_x_body[b];
            x.rot * frame.placement.trans + x.trans
        }
        None => frame.placement.trans,
    };
    [p.x, p.y, p.z]
}
