//! Frame Jacobians (world-aligned) and the acceleration bias J̇·q̇.

use nalgebra::Vector3;

use crate::data::Data;
use crate::kinematics::{
    forward_kinematics, forward_kinematics_bias, frame_origin, frame_placement,
};
use crate::model::{JointKind, Model};
use crate::spatial::Motion;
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
/// `(0, a_j)` has derivative `(0, ω_j × a_j)`. Overwrites the kinematics fields; `data.v` is
/// not written (the velocities are formed in world coordinates on the frame's chain only).
pub fn frame_jacobian_time_derivative(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame_id: usize,
) {
    frame_jacobian_time_derivative_and_origin(model, data, q, qd, frame_id);
}

/// A planar model's frame origin, J and J̇ at N joints ([`planar_frame_rates`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarFrameRates<const N: usize> {
    origin: [f64; 3],
    /// Rows ω_z, ẋ, ẏ of J (rows 2, 3, 4 of the 6 × N frame Jacobian).
    jacobian: [[f64; N]; 3],
    /// Rows ẍ, ÿ of J̇ (rows 3, 4).
    jacobian_dot: [[f64; N]; 2],
}

impl<const N: usize> PlanarFrameRates<N> {
    /// The frame's world origin p, as [`crate::kinematics::frame_origin`] gives it.
    #[inline(always)]
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    /// Row `row` (0–5, the layout of [`frame_jacobian`]: angular then linear) of J.
    #[inline(always)]
    pub fn jacobian_row(&self, row: usize) -> [f64; N] {
        match row {
            2..=4 => self.jacobian[row - 2],
            _ => [0.0; N],
        }
    }

    /// Row `row` (0–5) of J̇: the rotation axes stay e_z, so only the rows ẍ, ÿ move.
    #[inline(always)]
    pub fn jacobian_dot_row(&self, row: usize) -> [f64; N] {
        match row {
            3 | 4 => self.jacobian_dot[row - 3],
            _ => [0.0; N],
        }
    }
}

/// For a planar model of exactly N joints, [`frame_jacobian_time_derivative_and_origin`] in
/// one pass (the x, J of ẋ = J q̇ (eq. 4) and the J̇ of q̈_r (eq. 50) of a controller's tick): the
/// placements at q in compact form (four numbers per placement in the bodies'
/// scratch of `data`, not two 3×3 transforms), the frame origin, and the rows of J and J̇ that
/// can be nonzero, each the number the general call leaves in `data.jacobian`,
/// `data.jacobian_dot` and returns, bit for bit (`planar_jacobian::tests`). `None` (nothing
/// written) for any other model or joint count. `data.world_x_body`, `data.jacobian` and
/// `data.jacobian_dot` are not written: a controller's tick that needs x, J, J̇ and then Y_SL
/// at one q follows with [`crate::regressor::planar_slotine_li_regressor_from_rates`], which
/// reads the compact placements.
#[inline(always)]
pub fn planar_frame_rates<const N: usize>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame_id: usize,
) -> Option<PlanarFrameRates<N>> {
    let joints = model.planar_joints()?;
    if N == 0 || model.nv() != N {
        return None;
    }
    assert!(
        q.len() == N && qd.len() == N,
        "q or qd has the wrong length"
    );
    planar::fixed_kinematics::<N>(joints, &mut data.planar, q);
    let (origin, jacobian, jacobian_dot) =
        planar_jacobian::frame_rates_fixed(model, data, qd, frame_id);
    Some(PlanarFrameRates {
        origin,
        jacobian,
        jacobian_dot,
    })
}

/// [`frame_jacobian_time_derivative`], returning the frame's world origin p as well: the value
/// of [`crate::kinematics::frame_origin`] at q, bit for bit, which both paths form for J anyway
/// (a caller that needs x = p too, the controller's tick, skips a second product).
pub fn frame_jacobian_time_derivative_and_origin(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    frame_id: usize,
) -> [f64; 3] {
    if let Some(joints) = model.planar_joints() {
        assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
        planar::kinematics(model, joints, data, q);
        return planar_jacobian::frame_jacobian_time_derivative(model, data, qd, frame_id);
    }
    forward_kinematics(model, data, q);
    jacobian_and_derivative_from_kinematics(model, data, qd, frame_id)
}

/// J and J̇ of frame `frame_id` on world placements at the current q, in two passes over the
/// frame body's chain and in world coordinates throughout: root first, the world angular
/// velocity ω_j of each body and the world velocity of its origin,
/// `ω_j = ω_λ + a_j q̇_j` and `ȯ_j = ȯ_λ + ω_λ × (o_j − o_λ)` (+ `a_j q̇_j` for a prismatic
/// joint), with J's columns; then, with the frame origin's velocity known, J̇'s columns.
/// Body velocities in body coordinates (and their rotation to the world per column) are never
/// formed; only the chain's bodies are visited. `data.world_subspace` holds (ω_j, ȯ_j) between
/// the passes. Returns the frame origin p (that of [`crate::kinematics::frame_origin`]).
fn jacobian_and_derivative_from_kinematics(
    model: &Model,
    data: &mut Data,
    qd: &[f64],
    frame_id: usize,
) -> [f64; 3] {
    data.jacobian.fill(0.0);
    data.jacobian_dot.fill(0.0);
    let Some(body) = model.frame(frame_id).body else {
        return frame_origin(model, data, frame_id);
    };
    let origin = frame_placement(model, data, frame_id).trans;
    let chain = model.ancestors(body);
    let (mut omega, mut o_dot, mut o_parent) =
        (Vector3::zeros(), Vector3::zeros(), Vector3::zeros());
    for &j in chain.iter().rev() {
        let x = &data.world_x_body[j];
        let joint = model.joint(j);
        let axis = x.rot * joint.axis;
        o_dot += omega.cross(&(x.trans - o_parent));
        let (ang, lin) = match joint.kind {
            JointKind::Revolute => {
                omega += axis * qd[j];
                (axis, axis.cross(&(origin - x.trans)))
            }
            JointKind::Prismatic => {
                o_dot += axis * qd[j];
                (Vector3::zeros(), axis)
            }
        };
        o_parent = x.trans;
        data.jacobian.fixed_view_mut::<3, 1>(0, j).copy_from(&ang);
        data.jacobian.fixed_view_mut::<3, 1>(3, j).copy_from(&lin);
        data.world_subspace[j] = Motion::new(omega, o_dot);
    }
    let origin_velocity = o_dot + omega.cross(&(origin - o_parent));
    for &j in chain {
        let Motion {
            ang: omega,
            lin: joint_origin_velocity,
        } = data.world_subspace[j];
        let (ang, lin) = match model.joint(j).kind {
            JointKind::Revolute => {
                let axis = data.jacobian.fixed_view::<3, 1>(0, j).into_owned();
                let axis_dot = omega.cross(&axis);
                (
                    axis_dot,
                    axis_dot.cross(&(origin - data.world_x_body[j].trans))
                        + axis.cross(&(origin_velocity - joint_origin_velocity)),
                )
            }
            JointKind::Prismatic => {
                let axis = data.jacobian.fixed_view::<3, 1>(3, j).into_owned();
                (Vector3::zeros(), omega.cross(&axis))
            }
        };
        data.jacobian_dot
            .fixed_view_mut::<3, 1>(0, j)
            .copy_from(&ang);
        data.jacobian_dot
            .fixed_view_mut::<3, 1>(3, j)
            .copy_from(&lin);
    }
    [origin.x, origin.y, origin.z]
}
