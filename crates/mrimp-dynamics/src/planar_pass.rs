//! One fused pass over a planar model (see [`crate::planar`]) for a forward-dynamics
//! evaluation: the bias `C(q, q̇) q̇ + G(q)` of eq. (1), the joint-space inertia
//! `D(q) + diag(J_m/r²)` of eq. (1) with eq. (7)'s reflected rotor inertia, and the world
//! placements and velocities of the bodies, which a contact query at a tool point needs.
//!
//! [`crate::rnea::rnea`] followed by [`crate::crba::mass_matrix_from_kinematics`] computes the
//! same, but in body coordinates: every body's velocity, acceleration and force is rotated
//! into its parent (a 2-D rotation per quantity and body), the kinematics are written as
//! 3×3 transforms, and D needs the bodies' world inertias on top. Here everything is in world
//! coordinates at the world origin, as in Pinocchio's and Featherstone's world-frame
//! recursions: the world inertia of each body is needed for D anyway, and with it the
//! Newton–Euler pass needs no rotations at all: velocities, accelerations and forces of a
//! subtree are plain sums. World rotations come from one `sin_cos` of the summed world angle
//! per joint (a planar chain composes rotations by adding angles), so no rotation products
//! either. The motion subspace of joint i in world coordinates is `S_i = σ_i (1, p_i,y, −p_i,x)`
//! (σ_i the axis sign, p_i the joint's world origin), 3-D algebra on `(ω_z, v_x, v_y)`.
//!
//! World placements are kept in compact form (angle, cos, sin, origin) and written to
//! [`Data::world_x_body`] only on request ([`write_world_placements`]); the other fields of
//! [`Data`] (velocities, accelerations and forces in body coordinates, the Jacobian) are not
//! written. Tests compare every output with the general spatial code on random planar trees.

use nalgebra::{Matrix3, Vector3};

use crate::data::Data;
use crate::model::Model;
use crate::spatial::Transform;
use crate::trig::sin_cos;

/// Per-body state of the pass, world coordinates.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PassBody {
    /// World angle θ of the body frame about z and its (cos, sin).
    angle: f64,
    c: f64,
    s: f64,
    /// World origin of the body frame (its joint's origin).
    p: [f64; 3],
    /// World spatial velocity (ω_z, v_x, v_y), the linear part that of the body-fixed point at
    /// the world origin.
    v: [f64; 3],
    /// Linear part of the bias acceleration (q̈ = 0); the angular part is zero in the plane.
    a: [f64; 2],
    /// Body force (n_z, f_x, f_y) at the world origin, summed over the subtree in the backward
    /// sweep.
    f: [f64; 3],
    /// World inertia (m, h_x, h_y, J_zz about the world z axis), summed over the subtree.
    inertia: [f64; 4],
}

/// Whether [`bias_and_inertia`] applies to `model` (every joint revolute about ±z and every
/// placement rotated about z only).
pub fn applies(model: &Model) -> bool {
    model.planar_joints().is_some()
}

/// For a planar model: `data.tau = C(q, q̇) q̇ + G(q)` and
/// `data.mass_matrix = D(q) + diag(model.armature())` (both triangles), the left-hand side of
/// eq. (1) with eq. (7)'s `J_m/r²` added, plus the state that [`frame_placement`],
/// [`frame_origin`], [`point_velocity`], [`point_jacobian_transpose_times`] and
/// [`write_world_placements`] read. Returns `false` and writes nothing for a model that is not
/// planar ([`applies`]); use [`crate::rnea::rnea`] and [`crate::crba`] then.
///
/// Out-of-plane gravity and inertia products only load the bearings (see [`crate::planar`]).
pub fn bias_and_inertia(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> bool {
    let Some(joints) = model.planar_joints() else {
        return false;
    };
    let n = model.nv();
    assert_eq!(q.len(), n, "q has the wrong length");
    assert_eq!(qd.len(), n, "qd has the wrong length");
    let g = model.gravity();
    let bodies = &mut data.pass[..n];
    // Forward: placement, velocity, bias acceleration (base acceleration −g, the usual
    // Newton–Euler trick) and body force of each body from its parent's.
    for (i, (pj, inertia)) in joints.iter().zip(model.inertias()).enumerate() {
        let (head, tail) = bodies.split_at_mut(i);
        let (angle, cp, sp, pp, vp, ap) = match pj.parent {
            Some(p) => {
                let b = &head[p];
                (b.angle, b.c, b.s, b.p, b.v, b.a)
            }
            None => (0.0, 1.0, 0.0, [0.0; 3], [0.0; 3], [-g.x, -g.y]),
        };
        let angle = angle + pj.angle + pj.sign * q[i];
        let (s, c) = sin_cos(angle);
        let t = &pj.trans;
        let p = [
            pp[0] + (cp * t.x - sp * t.y),
            pp[1] + (sp * t.x + cp * t.y),
            pp[2] + t.z,
        ];
        let w = pj.sign * qd[i];
        // v_i = v_λ + S_i w; a_i = a_λ + v_λ × S_i w, whose linear part is w (u_y, −u_x) with
        // u the parent's velocity at p_i (the angular parts vanish in the plane)
        let u = [vp[1] - vp[0] * p[1], vp[2] + vp[0] * p[0]];
        let v = [vp[0] + w, vp[1] + w * p[1], vp[2] - w * p[0]];
        let a = [ap[0] + w * u[1], ap[1] - w * u[0]];
        // world inertia: the body's (m, h, I_zz) rotated by θ and moved to the world origin
        let (m, h) = (inertia.mass, &inertia.first_moment);
        let (rhx, rhy) = (c * h.x - s * h.y, s * h.x + c * h.y);
        let (hx, hy) = (rhx + m * p[0], rhy + m * p[1]);
        let j_zz = inertia.rot_inertia[(2, 2)]
            + 2.0 * (p[0] * rhx + p[1] * rhy)
            + m * (p[0] * p[0] + p[1] * p[1]);
        // f = I a + v ×* (I v); the linear momentum I v is (m v − ω ẑ × h), and the angular
        // momentum drops out of v ×* in the plane
        let momentum = [m * v[1] - v[0] * hy, m * v[2] + v[0] * hx];
        let f = [
            hx * a[1] - hy * a[0] + v[1] * momentum[1] - v[2] * momentum[0],
            m * a[0] - v[0] * momentum[1],
            m * a[1] + v[0] * momentum[0],
        ];
        tail[0] = PassBody {
            angle,
            c,
            s,
            p,
            v,
            a,
            f,
            inertia: [m, hx, hy, j_zz],
        };
    }
    // Backward: τ_i = S_iᵀ f_i and D_ij = S_jᵀ (I_i^c S_i) with subtree sums; when body i is
    // reached every descendant has been added into it.
    let tau = data.tau.as_mut_slice();
    let d = data.mass_matrix.as_mut_slice();
    // Entries between bodies on different branches are zero; in a chain every entry is
    // written below.
    if !model.is_chain() {
        d.fill(0.0);
    }
    let armature = model.armature();
    for i in (0..n).rev() {
        let (head, tail) = bodies.split_at_mut(i);
        let b = &tail[0];
        let sign = joints[i].sign;
        let [px, py, _] = b.p;
        let f = b.f;
        tau[i] = sign * (f[0] + py * f[1] - px * f[2]);
        let [m, hx, hy, j_zz] = b.inertia;
        let fs = [
            sign * (j_zz - hx * px - hy * py),
            sign * (m * py - hy),
            sign * (hx - m * px),
        ];
        d[i * n + i] = sign * (fs[0] + py * fs[1] - px * fs[2]) + armature[i];
        for &j in &model.ancestors(i)[1..] {
            let [pjx, pjy, _] = head[j].p;
            let dij = joints[j].sign * (fs[0] + pjy * fs[1] - pjx * fs[2]);
            d[i * n + j] = dij;
            d[j * n + i] = dij;
        }
        if let Some(p) = joints[i].parent {
            let inertia = b.inertia;
            let parent = &mut head[p];
            for (a, b) in parent.f.iter_mut().zip(f) {
                *a += b;
            }
            for (a, b) in parent.inertia.iter_mut().zip(inertia) {
                *a += b;
            }
        }
    }
    true
}

#[inline(always)]
fn rot_z(c: f64, s: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// World placement `world_X_i` of body `i` from the last [`bias_and_inertia`].
#[inline]
pub fn body_placement(data: &Data, i: usize) -> Transform {
    let b = &data.pass[i];
    Transform {
        rot: rot_z(b.c, b.s),
        trans: Vector3::new(b.p[0], b.p[1], b.p[2]),
    }
}

/// Writes every body's world placement of the last [`bias_and_inertia`] into
/// `data.world_x_body`, for code that reads the general kinematics fields (e.g. contact on
/// link shapes). `data.parent_x_body` is not written.
pub fn write_world_placements(model: &Model, data: &mut Data) {
    for (x, b) in data.world_x_body[..model.nv()].iter_mut().zip(&data.pass) {
        x.rot = rot_z(b.c, b.s);
        x.trans = Vector3::new(b.p[0], b.p[1], b.p[2]);
    }
}

/// World origin of frame `frame_id` from the last [`bias_and_inertia`]: the translation of
/// [`frame_placement`] without the rotation.
#[inline]
pub fn frame_origin(model: &Model, data: &Data, frame_id: usize) -> Vector3<f64> {
    let frame = model.frame(frame_id);
    let t = &frame.placement.trans;
    match frame.body {
        Some(i) => {
            let b = &data.pass[i];
            Vector3::new(
                b.p[0] + (b.c * t.x - b.s * t.y),
                b.p[1] + (b.s * t.x + b.c * t.y),
                b.p[2] + t.z,
            )
        }
        None => *t,
    }
}

/// World placement `world_X_frame` of frame `frame_id` from the last [`bias_and_inertia`]
/// (the frame's own placement may rotate about any axis).
#[inline]
pub fn frame_placement(model: &Model, data: &Data, frame_id: usize) -> Transform {
    let frame = model.frame(frame_id);
    match frame.body {
        Some(i) => {
            let b = &data.pass[i];
            let r = &frame.placement.rot;
            // rows of Rot_z(θ) · R: only the first two mix
            let mut rot = *r;
            for k in 0..3 {
                rot[(0, k)] = b.c * r[(0, k)] - b.s * r[(1, k)];
                rot[(1, k)] = b.s * r[(0, k)] + b.c * r[(1, k)];
            }
            Transform {
                rot,
                trans: frame_origin(model, data, frame_id),
            }
        }
        None => frame.placement,
    }
}

/// World velocity of the point at world position `point` fixed to body `body`, from the last
/// [`bias_and_inertia`]: `J_p q̇` with `J_p` the point's world Jacobian. Its z component is zero.
#[inline]
pub fn point_velocity(data: &Data, body: usize, point: &Vector3<f64>) -> Vector3<f64> {
    let v = &data.pass[body].v;
    Vector3::new(v[1] - v[0] * point.y, v[2] + v[0] * point.x, 0.0)
}

/// `out = J_pᵀ [torque; force]` for the world-aligned Jacobian `J_p` (rows angular then linear)
/// of the point at world position `point` fixed to body `body`, from the last
/// [`bias_and_inertia`]: the joint torques of a wrench on the body, `torque` about `point`.
/// Per ancestor j `out_j = σ_j (torque_z + ((point − p_j) × force)_z)`, zero off the
/// ancestors; the out-of-plane components only load the bearings.
#[inline]
pub fn point_jacobian_transpose_times(
    model: &Model,
    data: &Data,
    body: usize,
    point: &Vector3<f64>,
    torque: &Vector3<f64>,
    force: &Vector3<f64>,
    out: &mut [f64],
) {
    let Some(joints) = model.planar_joints() else {
        return;
    };
    if !model.is_chain() || body + 1 < model.nv() {
        out.fill(0.0);
    }
    for &j in model.ancestors(body) {
        let p = &data.pass[j].p;
        let (dx, dy) = (point.x - p[0], point.y - p[1]);
        out[j] = joints[j].sign * (torque.z + (dx * force.y - dy * force.x));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jacobian::frame_jacobian;
    use crate::kinematics::forward_kinematics;
    use crate::random::{random_planar_model, random_state, rng};
    use crate::{crba, rnea};
    use nalgebra::DMatrix;
    use rand::Rng;

    /// Relative agreement: `|a − b| ≤ 1e-12 (1 + max|b|)`.
    const TOL: f64 = 1e-12;

    fn close(a: &[f64], b: &[f64]) -> bool {
        let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() <= TOL * scale)
    }

    /// Bias, inertia with armature, placements, point velocities and Jᵀ w against RNEA, CRBA,
    /// forward kinematics and the frame Jacobian of the general spatial code, on random planar
    /// chains and trees (branches, ±z axes, rotated placements with z offsets, full 3-D
    /// inertias, out-of-plane gravity, distinct drives).
    #[test]
    fn pass_equals_the_general_spatial_path() {
        for (k, n) in [1, 2, 3, 4, 6, 9, 12].into_iter().enumerate() {
            for branching in [0.0, 0.4] {
                let seed = 100 + 10 * k as u64 + (branching > 0.0) as u64;
                let fast = random_planar_model(n, branching, seed);
                assert!(applies(&fast));
                let general = fast.clone().without_fast_paths();
                assert!(!applies(&general));
                let (mut df, mut dg) = (Data::new(&fast), Data::new(&general));
                let tool = fast.frame_index("tool").expect("tool frame");
                let body = fast.frame(tool).body.expect("tool on a body");
                let mut r = rng(seed);
                for _ in 0..10 {
                    let (q, qd, _) = random_state(&fast, &mut r);
                    assert!(bias_and_inertia(&fast, &mut df, &q, &qd));
                    let bias = rnea::rnea(&general, &mut dg, &q, &qd, &vec![0.0; n]).clone();
                    assert!(
                        close(df.tau.as_slice(), bias.as_slice()),
                        "bias, n = {n}: {} vs {}",
                        df.tau,
                        bias
                    );
                    let mut d = crba::mass_matrix(&general, &mut dg, &q).clone();
                    for (i, a) in general.armature().iter().enumerate() {
                        d[(i, i)] += a;
                    }
                    assert!(
                        close(df.mass_matrix.as_slice(), d.as_slice()),
                        "D, n = {n}: {} vs {d}",
                        df.mass_matrix
                    );
                    forward_kinematics(&general, &mut dg, &q);
                    write_world_placements(&fast, &mut df);
                    for i in 0..n {
                        let (xf, xg) = (df.world_x_body[i], dg.world_x_body[i]);
                        assert!((xf.rot - xg.rot).amax() <= 1e-13, "R_{i}, n = {n}");
                        assert!((xf.trans - xg.trans).amax() <= 1e-13, "p_{i}, n = {n}");
                        let x = body_placement(&df, i);
                        assert!(x.rot == xf.rot && x.trans == xf.trans);
                    }
                    let xg = crate::kinematics::frame_placement(&general, &dg, tool);
                    let xf = frame_placement(&fast, &df, tool);
                    assert!((xf.rot - xg.rot).amax() <= 1e-13, "frame R, n = {n}");
                    assert!((xf.trans - xg.trans).amax() <= 1e-13, "frame p, n = {n}");
                    assert_eq!(frame_origin(&fast, &df, tool), xf.trans);
                    // a random point of the tool body, a random wrench about it
                    let arm = Vector3::new(
                        r.random_range(-0.3..0.3),
                        r.random_range(-0.3..0.3),
                        r.random_range(-0.3..0.3),
                    );
                    let point = xf.trans + arm;
                    frame_jacobian(&general, &mut dg, &q, tool);
                    let j = DMatrix::from_column_slice(6, n, dg.jacobian.as_slice());
                    let qdv = DMatrix::from_column_slice(n, 1, &qd);
                    let twist = &j * qdv;
                    let w = Vector3::new(twist[0], twist[1], twist[2]);
                    let expected = Vector3::new(twist[3], twist[4], twist[5]) + w.cross(&arm);
                    let got = point_velocity(&df, body, &point);
                    assert!((got - expected).amax() <= TOL * (1.0 + expected.amax()));
                    let torque = Vector3::new(
                        r.random_range(-5.0..5.0),
                        r.random_range(-5.0..5.0),
                        r.random_range(-5.0..5.0),
                    );
                    let force = Vector3::new(
                        r.random_range(-50.0..50.0),
                        r.random_range(-50.0..50.0),
                        r.random_range(-50.0..50.0),
                    );
                    // the same wrench about the frame origin, for the frame Jacobian
                    let about_origin = torque + arm.cross(&force);
                    let wrench = [
                        about_origin.x,
                        about_origin.y,
                        about_origin.z,
                        force.x,
                        force.y,
                        force.z,
                    ];
                    let expected: Vec<f64> = (0..n)
                        .map(|c| (0..6).map(|row| j[(row, c)] * wrench[row]).sum())
                        .collect();
                    let mut out = vec![f64::NAN; n];
                    point_jacobian_transpose_times(
                        &fast, &df, body, &point, &torque, &force, &mut out,
                    );
                    assert!(close(&out, &expected), "Jᵀw, n = {n}: {out:?} vs {expected:?}");
                }
            }
        }
    }

    #[test]
    fn non_planar_models_are_left_alone() {
        let model = crate::random::random_model(crate::random::RandomModelSpec::chain(3), 3);
        let mut data = Data::new(&model);
        data.tau.fill(7.0);
        assert!(!applies(&model));
        assert!(!bias_and_inertia(&model, &mut data, &[0.1; 3], &[0.2; 3]));
        assert!(data.tau.iter().all(|&t| t == 7.0));
    }
}
