//! Initial configuration from a tool position: damped least squares (Levenberg–Marquardt) on
//! the world position of a point of a frame.
//!
//! Minimises `½‖S (x_target − x(q))‖²` where `S` keeps the selected world coordinates (x–y for
//! a planar arm). Each iteration solves the damped normal equations in task space,
//!
//! ```text
//! Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e,      J = S J_point(q),  e = S (x_target − x(q)),
//! ```
//!
//! accepts the step if it lowers ‖e‖ (then λ shrinks towards Gauss–Newton, quadratic
//! convergence) and otherwise raises λ (towards a short gradient step). Joint limits are
//! respected by projection: `q ← clamp(q + Δq)`, and a joint at a bound whose step points
//! outward is frozen for that iteration (its Jacobian column removed) so that the other joints
//! take up the motion. Steps are capped at 0.5 (rad or m) per joint. Unlimited revolute joints
//! are returned as the equivalent angle nearest to the seed. The seed picks the branch: for the two-link elbow arm a seed with
//! `q₂ > 0` converges to the elbow-up solution of eqs. (78)–(79), `q₂ < 0` to the other one.
//!
//! Fails with [`SimError::IkNotConverged`] (naming the frame and the target) when the residual
//! does not reach the tolerance: the target is out of reach, excluded by the joint limits, or
//! the seed leads to a local minimum.

use mrimp_dynamics::jacobian::frame_jacobian_from_kinematics;
use mrimp_dynamics::kinematics::{forward_kinematics, frame_placement};
use mrimp_dynamics::{Data, JointKind, Model};
use nalgebra::{Matrix3, Vector3};

use crate::error::SimError;

/// Selected world coordinates x, y, z.
pub type Coordinates = [bool; 3];
/// x and y only (a planar arm in the x–y plane).
pub const XY: Coordinates = [true, true, false];
/// All three coordinates.
pub const XYZ: Coordinates = [true, true, true];

/// Settings of [`solve_position`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkOptions {
    /// Which world coordinates of the target are constrained.
    pub coordinates: Coordinates,
    /// Point on the frame whose position is solved for, in frame coordinates (m); zero for the
    /// frame origin.
    pub point: [f64; 3],
    /// Convergence: ‖e‖ ≤ tolerance (m).
    pub tolerance: f64,
    /// Iteration budget.
    pub max_iterations: usize,
    /// Initial damping λ (m).
    pub initial_damping: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            coordinates: XYZ,
            point: [0.0; 3],
            tolerance: 1e-12,
            max_iterations: 500,
            initial_damping: 1e-2,
        }
    }
}

impl IkOptions {
    /// Defaults with the given coordinates.
    pub fn with_coordinates(coordinates: Coordinates) -> Self {
        Self {
            coordinates,
            ..Self::default()
        }
    }
}

const MIN_DAMPING: f64 = 1e-12;
/// Largest joint change per iteration (rad or m).
const MAX_STEP: f64 = 0.5;
const MAX_DAMPING: f64 = 1e6;

/// Joint positions that put the point `options.point` of frame `frame` at `target` (world, m)
/// in the selected coordinates, starting from `seed` (length n) and within the joint limits.
pub fn solve_position(
    model: &Model,
    frame: usize,
    target: [f64; 3],
    seed: &[f64],
    options: &IkOptions,
) -> Result<Vec<f64>, SimError> {
    let n = model.nv();
    if seed.len() != n {
        return Err(SimError::setup(format!(
            "IK seed has length {}, the model has {n} joints",
            seed.len()
        )));
    }
    if frame >= model.frames().len() {
        return Err(SimError::setup(format!(
            "IK frame index {frame} is out of range ({} frames)",
            model.frames().len()
        )));
    }
    if !options.coordinates.iter().any(|&c| c) {
        return Err(SimError::setup("IK: no coordinate selected"));
    }
    let finite = target
        .iter()
        .chain(seed)
        .chain(&options.point)
        .all(|x| x.is_finite());
    if !finite {
        return Err(SimError::setup("IK: target, seed or point is not finite"));
    }
    let mut data = Data::new(model);
    let point = Vector3::from(options.point);
    let target = Vector3::from(target);
    let mask = Vector3::new(
        f64::from(u8::from(options.coordinates[0])),
        f64::from(u8::from(options.coordinates[1])),
        f64::from(u8::from(options.coordinates[2])),
    );
    let residual = |data: &mut Data, q: &[f64]| -> Vector3<f64> {
        forward_kinematics(model, data, q);
        let x = frame_placement(model, data, frame);
        (target - (x.trans + x.rot * point)).component_mul(&mask)
    };
    let clamp = |q: &mut [f64]| {
        for (qi, j) in q.iter_mut().zip(model.joints()) {
            *qi = qi.clamp(j.limits.lower, j.limits.upper);
        }
    };

    let mut q = seed.to_vec();
    clamp(&mut q);
    let mut e = residual(&mut data, &q);
    let mut lambda = options.initial_damping;
    let mut jac = nalgebra::DMatrix::<f64>::zeros(3, n);
    let mut q_try = q.clone();
    let mut frozen = vec![false; n];
    let mut iterations = 0;
    while iterations < options.max_iterations {
        if e.norm() <= options.tolerance {
            wrap_to_seed(model, seed, &mut q);
            return Ok(q);
        }
        iterations += 1;
        // Point Jacobian at q (kinematics are at q after `residual`).
        forward_kinematics(model, &mut data, &q);
        frame_jacobian_from_kinematics(model, &mut data, frame);
        let x = frame_placement(model, &data, frame);
        let arm = x.rot * point;
        for c in 0..n {
            let col = data.jacobian.column(c);
            let ang = Vector3::new(col[0], col[1], col[2]);
            let lin = Vector3::new(col[3], col[4], col[5]);
            let v = (lin + ang.cross(&arm)).component_mul(&mask);
            jac.set_column(c, &v);
        }
        // Damped step, freezing joints at a bound that would be pushed outward.
        frozen.fill(false);
        let dq = loop {
            let mut jf = jac.clone();
            for (c, &f) in frozen.iter().enumerate() {
                if f {
                    jf.column_mut(c).fill(0.0);
                }
            }
            let a: Matrix3<f64> = {
                let jjt = &jf * jf.transpose();
                let mut a = Matrix3::from_fn(|r, c| jjt[(r, c)]);
                for k in 0..3 {
                    a[(k, k)] += if mask[k] > 0.0 { lambda * lambda } else { 1.0 };
                }
                a
            };
            let Some(y) = a.cholesky().map(|ch| ch.solve(&e)) else {
                break None;
            };
            let dq = jf.transpose() * y;
            let mut newly_frozen = false;
            for (c, j) in model.joints().iter().enumerate() {
                let at_lower = q[c] <= j.limits.lower && dq[c] < 0.0;
                let at_upper = q[c] >= j.limits.upper && dq[c] > 0.0;
                if !frozen[c] && (at_lower || at_upper) {
                    frozen[c] = true;
                    newly_frozen = true;
                }
            }
            if !newly_frozen {
                break Some(dq);
            }
        };
        let Some(dq) = dq else {
            break;
        };
        // Trust region: near a singularity the damped step can still be large.
        let scale = (MAX_STEP / dq.amax()).min(1.0);
        for c in 0..n {
            q_try[c] = q[c] + scale * dq[c];
        }
        clamp(&mut q_try);
        let e_try = residual(&mut data, &q_try);
        if e_try.norm() < e.norm() {
            q.copy_from_slice(&q_try);
            e = e_try;
            lambda = (lambda / 10.0).max(MIN_DAMPING);
        } else {
            lambda *= 4.0;
            if lambda > MAX_DAMPING {
                break;
            }
        }
    }
    if e.norm() <= options.tolerance {
        wrap_to_seed(model, seed, &mut q);
        return Ok(q);
    }
    Err(not_converged(
        model,
        frame,
        target,
        options,
        e.norm(),
        iterations,
    ))
}

/// Unlimited revolute joints: the equivalent angle nearest to the seed.
fn wrap_to_seed(model: &Model, seed: &[f64], q: &mut [f64]) {
    use std::f64::consts::{PI, TAU};
    for ((qi, &s), j) in q.iter_mut().zip(seed).zip(model.joints()) {
        let unlimited = j.limits.lower == f64::NEG_INFINITY && j.limits.upper == f64::INFINITY;
        if unlimited && j.kind == JointKind::Revolute {
            let d = *qi - s;
            *qi = s + (d - TAU * ((d + PI) / TAU).floor());
        }
    }
}

fn not_converged(
    model: &Model,
    frame: usize,
    target: Vector3<f64>,
    options: &IkOptions,
    residual: f64,
    iterations: usize,
) -> SimError {
    SimError::IkNotConverged {
        frame: model.frame(frame).name.clone(),
        target: target.into(),
        coordinates: options.coordinates,
        residual,
        iterations,
    }
}
