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

/// The world placements of [`forward_kinematics`] only (`data.world_x_body`, the same numbers
/// bit for bit), for callers that work in world coordinates, like the plant's contact query
/// and [`crate::aba::forward_dynamics_from_kinematics`]: `data.parent_x_body` is not written,
/// which spares the joint rotations in parent coordinates wherever the world rotation does not
/// need them (a signed-permutation placement about a coordinate axis, see
/// `structure.rs`).
pub fn world_placements(model: &Model, data: &mut Data, q: &[f64]) {
    assert_eq!(q.len(), model.nv(), "q has the wrong length");
    for (i, joint) in model.joints().iter().enumerate() {
        let trans = model.joint_translation(i, q[i]);
        let parent = joint.parent.map(|p| &data.world_x_body[p]);
        let (_, world_rot) = model.joint_and_world_rotation(i, q[i], parent.map(|x| &x.rot));
        let world_trans = match parent {
            Some(x) => x.rot * trans + x.trans,
            None => trans,
        };
        // field-wise stores, as in `forward_kinematics`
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::{random_model, random_state, rng, RandomModelSpec};

    /// `world_placements` writes the world placements of `forward_kinematics` bit for bit, on
    /// random chains and trees with prismatic joints, with and without the fast paths (signed
    /// permutations, coordinate axes), and leaves `parent_x_body` alone.
    #[test]
    fn world_placements_are_those_of_forward_kinematics() {
        for (k, n) in [1usize, 2, 4, 7, 12].into_iter().enumerate() {
            for branching in [0.0, 0.4] {
                let spec = RandomModelSpec {
                    joints: n,
                    branching,
                    prismatic: 0.2,
                    distinct_drives: false,
                };
                let fast = random_model(spec, 40 + k as u64);
                for model in [fast.clone(), fast.without_fast_paths()] {
                    let (mut full, mut world) = (Data::new(&model), Data::new(&model));
                    let mut r = rng(3 + k as u64);
                    for _ in 0..5 {
                        let (q, _, _) = random_state(&model, &mut r);
                        forward_kinematics(&model, &mut full, &q);
                        world_placements(&model, &mut world, &q);
                        assert_eq!(world.world_x_body, full.world_x_body, "n = {n}");
                        assert!(world
                            .parent_x_body
                            .iter()
                            .all(|x| *x == Transform::IDENTITY));
                    }
                }
            }
        }
    }
}
