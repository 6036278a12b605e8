//! Planar fast path: every joint revolute about ±z and every placement a rotation about z (any
//! translation), like the paper's two-link arm.
//!
//! Such a mechanism moves in the x-y plane, and only four parameters per body are visible in
//! τ: m, m·c_x, m·c_y and I_zz (about the body origin). Out-of-plane gravity and the products
//! of inertia only load the joint bearings (force along z, moments about x and y), never the
//! joint torques. So D, Y and Y_SL follow from 3-DOF algebra on (ω_z, v_x, v_y): the same
//! recursions as the general code with every spatial product reduced to its in-plane part,
//! and the other six regressor columns of each body exactly zero.
//!
//! Detected at [`crate::ModelBuilder::build`] (exact zeros required, so no model is treated as
//! planar that is not); the public functions dispatch here themselves and write the same
//! outputs, kinematics included. `tests` compares every planar result with the general path.

use nalgebra::{Matrix3, Vector3};

use crate::data::Data;
use crate::model::{Joint, JointKind, Model};
use crate::spatial::{Transform, PARAMS_PER_BODY};
use crate::trig::sin_cos;

/// Constants of one joint of a planar model: placement rotation (cos, sin) about z and its
/// angle, placement translation, the axis sign (axis = sign·e_z) and the parent body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PlanarJoint {
    c: f64,
    s: f64,
    /// `atan2(s, c)`: [`crate::planar_pass`] sums angles down the tree instead of multiplying
    /// rotations.
    pub(crate) angle: f64,
    pub(crate) trans: Vector3<f64>,
    pub(crate) sign: f64,
    pub(crate) parent: Option<usize>,
    /// World z of the body origin: constant, the sum of the placements' z offsets (set by
    /// [`crate::structure::Structure::new`]).
    pub(crate) height: f64,
}

impl PlanarJoint {
    /// `Some` for a revolute joint about ±z whose placement rotates about z only.
    pub(crate) fn of(joint: &Joint) -> Option<Self> {
        let r = &joint.placement.rot;
        let a = &joint.axis;
        let planar = joint.kind == JointKind::Revolute
            && a.x == 0.0
            && a.y == 0.0
            && a.z.abs() == 1.0
            && r[(0, 2)] == 0.0
            && r[(1, 2)] == 0.0
            && r[(2, 0)] == 0.0
            && r[(2, 1)] == 0.0
            && r[(2, 2)] == 1.0;
        planar.then(|| PlanarJoint {
            c: r[(0, 0)],
            s: r[(1, 0)],
            angle: r[(1, 0)].atan2(r[(0, 0)]),
            trans: joint.placement.trans,
            sign: a.z,
            parent: joint.parent,
            height: 0.0,
        })
    }
}

/// Per-body scratch of the planar recursions.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PlanarBody {
    /// Velocity, reference velocity and reference acceleration (ω_z, v_x, v_y), body coords.
    v: [f64; 3],
    v_r: [f64; 3],
    a_r: [f64; 3],
    /// Body force (n_z, f_x, f_y), body coordinates, accumulated over the subtree in the
    /// backward pass of [`inverse_dynamics`].
    f: [f64; 3],
    /// World composite inertia (m, h_x, h_y, I_zz about the world z axis).
    composite: [f64; 4],
    /// Compact placements of [`fixed_kinematics`]: (cos, sin, x, y) of the joint frame
    /// relative to the parent body and to the world, and its world z.
    local: [f64; 4],
    world: [f64; 4],
    height: f64,
}

#[inline(always)]
fn rot_z(c: f64, s: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Forward kinematics into `data.parent_x_body`, `data.world_x_body` (the same placements as
/// [`crate::kinematics::forward_kinematics`], built from in-plane rotations).
pub(crate) fn kinematics(model: &Model, joints: &[PlanarJoint], data: &mut Data, q: &[f64]) {
    assert_eq!(q.len(), model.nv(), "q has the wrong length");
    for (i, pj) in joints.iter().enumerate() {
        let (s, c) = sin_cos(q[i]);
        let s = pj.sign * s;
        let (lc, ls) = (pj.c * c - pj.s * s, pj.s * c + pj.c * s);
        let (wc, ws, wt) = match model.joint(i).parent {
            Some(p) => {
                let parent = &data.world_x_body[p];
                let (pc, ps) = (parent.rot[(0, 0)], parent.rot[(1, 0)]);
                let t = &pj.trans;
                (
                    pc * lc - ps * ls,
                    ps * lc + pc * ls,
                    Vector3::new(
                        parent.trans.x + pc * t.x - ps * t.y,
                        parent.trans.y + ps * t.x + pc * t.y,
                        parent.trans.z + t.z,
                    ),
                )
            }
            None => (lc, ls, pj.trans),
        };
        let local = &mut data.parent_x_body[i];
        local.rot = rot_z(lc, ls);
        local.trans = pj.trans;
        let world = &mut data.world_x_body[i];
        world.rot = rot_z(wc, ws);
        world.trans = wt;
    }
}

/// D(q) from planar kinematics in `data.world_x_body`: with the world composite (M, H, J) of
/// body i and world joint origins p, `D_ij = σ_i σ_j [J − H·(p_i + p_j) + M p_i·p_j]`.
pub(crate) fn mass_matrix_from_kinematics(model: &Model, joints: &[PlanarJoint], data: &mut Data) {
    let n = model.nv();
    for i in 0..n {
        let x = &data.world_x_body[i];
        let (c, s, px, py) = (x.rot[(0, 0)], x.rot[(1, 0)], x.trans.x, x.trans.y);
        let inertia = model.inertia(i);
        let (m, h) = (inertia.mass, &inertia.first_moment);
        let (rhx, rhy) = (c * h.x - s * h.y, s * h.x + c * h.y);
        data.planar[i].composite = [
            m,
            rhx + m * px,
            rhy + m * py,
            inertia.rot_inertia[(2, 2)] + 2.0 * (px * rhx + py * rhy) + m * (px * px + py * py),
        ];
    }
    let d = data.mass_matrix.as_mut_slice();
    if !model.is_chain() {
        d.fill(0.0);
    }
    for i in (0..n).rev() {
        let [m, hx, hy, j_zz] = data.planar[i].composite;
        let pi = &data.world_x_body[i].trans;
        for &j in model.ancestors(i) {
            let pj = &data.world_x_body[j].trans;
            let dij = joints[i].sign
                * joints[j].sign
                * (j_zz - hx * (pi.x + pj.x) - hy * (pi.y + pj.y)
                    + m * (pi.x * pj.x + pi.y * pj.y));
            d[i * n + j] = dij;
            d[j * n + i] = dij;
        }
        if let Some(p) = model.joint(i).parent {
            let child = data.planar[i].composite;
            for (a, b) in data.planar[p].composite.iter_mut().zip(child) {
                *a += b;
            }
        }
    }
}

/// `iXλ m` for a planar motion (ω, v_x, v_y) and the local placement `x = λ_X_i` as
/// (cos, sin, x, y) ([`Placements::local`]).
#[inline(always)]
fn inv_act(x: [f64; 4], m: &[f64; 3]) -> [f64; 3] {
    let [c, s, tx, ty] = x;
    let lx = m[1] - m[0] * ty;
    let ly = m[2] + m[0] * tx;
    [m[0], c * lx + s * ly, c * ly - s * lx]
}

/// (cos, sin, x, y) of an in-plane transform: rotation entries (0, 0), (1, 0), translation.
#[inline(always)]
fn compact(x: &Transform) -> [f64; 4] {
    [x.rot[(0, 0)], x.rot[(1, 0)], x.trans.x, x.trans.y]
}

/// The in-plane placements that the planar recursions read, per body i: its joint frame
/// relative to the parent body (`local`, λ_X_i) and to the world (`world`), each as
/// (cos, sin, x, y). Either the 3×3 transforms of [`Data`] ([`kinematics`]) or the compact
/// ones of [`fixed_kinematics`] in the bodies' scratch (passed as `bodies`): the same
/// numbers, so the recursions give the same values on both.
pub(crate) trait Placements {
    fn local(&self, bodies: &[PlanarBody], i: usize) -> [f64; 4];
    fn world(&self, bodies: &[PlanarBody], i: usize) -> [f64; 4];
}

/// [`Placements`] from `data.parent_x_body` and `data.world_x_body`.
struct TransformPlacements<'a> {
    parent: &'a [Transform],
    world: &'a [Transform],
}

impl Placements for TransformPlacements<'_> {
    #[inline(always)]
    fn local(&self, _: &[PlanarBody], i: usize) -> [f64; 4] {
        compact(&self.parent[i])
    }
    #[inline(always)]
    fn world(&self, _: &[PlanarBody], i: usize) -> [f64; 4] {
        compact(&self.world[i])
    }
}

/// [`Placements`] of [`fixed_kinematics`], kept in the bodies' scratch.
pub(crate) struct CompactPlacements;

impl Placements for CompactPlacements {
    #[inline(always)]
    fn local(&self, bodies: &[PlanarBody], i: usize) -> [f64; 4] {
        bodies[i].local
    }
    #[inline(always)]
    fn world(&self, bodies: &[PlanarBody], i: usize) -> [f64; 4] {
        bodies[i].world
    }
}

/// [`kinematics`] for a model of N joints (N ≥ 1, `q` of length N) in compact form into the
/// bodies' scratch `bodies`: the four numbers per placement that the in-plane recursions read
/// and the world z, not two 3×3 transforms per body (24 stores) in [`Data`]. The same
/// products in the same order, so every number is the corresponding entry of
/// `data.parent_x_body` / `data.world_x_body` bit for bit
/// (`tests::compact_kinematics_are_the_transforms`).
#[inline(always)]
pub(crate) fn fixed_kinematics<const N: usize>(
    joints: &[PlanarJoint],
    bodies: &mut [PlanarBody],
    q: &[f64],
) {
    let (joints, bodies, q) = (&joints[..N], &mut bodies[..N], &q[..N]);
    for i in 0..N {
        let pj = &joints[i];
        let (s, c) = sin_cos(q[i]);
        let s = pj.sign * s;
        let (lc, ls) = (pj.c * c - pj.s * s, pj.s * c + pj.c * s);
        let t = &pj.trans;
        let (world, z) = match pj.parent {
            Some(p) => {
                let [pc, ps, px, py] = bodies[p].world;
                (
                    [
                        pc * lc - ps * ls,
                        ps * lc + pc * ls,
                        px + pc * t.x - ps * t.y,
                        py + ps * t.x + pc * t.y,
                    ],
                    bodies[p].height + t.z,
                )
            }
            None => ([lc, ls, t.x, t.y], t.z),
        };
        let body = &mut bodies[i];
        body.local = [lc, ls, t.x, t.y];
        body.world = world;
        body.height = z;
    }
}

/// The world placement of body i from [`fixed_kinematics`]: (cos, sin, x, y) and z.
#[inline(always)]
pub(crate) fn compact_world(data: &Data, i: usize) -> ([f64; 4], f64) {
    (data.planar[i].world, data.planar[i].height)
}

/// The four parameters of a body that a planar model's τ depends on, as offsets in the body's
/// block of π (`[m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`): m, m·c_x, m·c_y, I_zz.
pub(crate) const VISIBLE: [usize; 4] = [0, 1, 2, 9];

/// Regressor (classical with `qd_r = None`, else Slotine-Li) into `data.regressor` (n × 10n)
/// from planar kinematics: the recursion of [`crate::regressor`] in the plane, then per (body
/// i, ancestor j) the four visible entries of `u_jᵀ A_i` (u_j = S_j in body-i coordinates);
/// the other six columns of each body are zero.
pub(crate) fn regressor(
    model: &Model,
    joints: &[PlanarJoint],
    data: &mut Data,
    qd: &[f64],
    qd_r: Option<&[f64]>,
    qdd_r: &[f64],
) {
    let y = data.regressor.as_mut_slice();
    let placements = TransformPlacements {
        parent: &data.parent_x_body,
        world: &data.world_x_body,
    };
    sweep::<0>(
        model,
        joints,
        &mut data.planar,
        &placements,
        (qd, qd_r, qdd_r),
        y,
        PARAMS_PER_BODY,
        VISIBLE,
        true,
    );
}

/// The visible columns only, into `data.planar_regressor` (n × 4n, body i's m, m·c_x, m·c_y,
/// I_zz at columns 4i..4i + 4): the same numbers as those columns of [`regressor`], without
/// writing the six columns per body that are zero anyway. Nothing is zero-filled: only this
/// function writes `data.planar_regressor`, always the same (ancestor) entries of a model, so
/// the others keep the zeros of [`Data::new`].
pub(crate) fn visible_regressor(
    model: &Model,
    joints: &[PlanarJoint],
    data: &mut Data,
    qd: &[f64],
    qd_r: Option<&[f64]>,
    qdd_r: &[f64],
) {
    let y = data.planar_regressor.as_mut_slice();
    let scratch = &mut data.planar;
    let placements = TransformPlacements {
        parent: &data.parent_x_body,
        world: &data.world_x_body,
    };
    // the controller's regressor, once per tick: at a fixed joint count the body loop unrolls
    // and its slices are cut once; the same source for every N, checked against the general
    // Y_SL for n = 1…4, 6 and 9 (`tests::visible_columns_equal_the_general_regressor`)
    macro_rules! at {
        ($n:literal) => {
            sweep::<$n>(
                model,
                joints,
                scratch,
                &placements,
                (qd, qd_r, qdd_r),
                y,
                VISIBLE.len(),
                [0, 1, 2, 3],
                false,
            )
        };
    }
    match model.nv() {
        1 => at!(1),
        2 => at!(2),
        3 => at!(3),
        4 => at!(4),
        5 => at!(5),
        6 => at!(6),
        7 => at!(7),
        _ => at!(0),
    }
}

/// [`visible_regressor`] (Slotine-Li) for a model of N joints on the compact kinematics that
/// [`fixed_kinematics`] left in `data.planar` at the current q instead of the transforms in
/// [`Data`]: the same recursion on the same numbers, so the same values, into
/// `data.planar_regressor`.
#[inline(always)]
pub(crate) fn visible_regressor_fixed<const N: usize>(
    model: &Model,
    joints: &[PlanarJoint],
    data: &mut Data,
    (qd, qd_r, qdd_r): (&[f64], &[f64], &[f64]),
) {
    sweep::<N>(
        model,
        joints,
        &mut data.planar,
        &CompactPlacements,
        (qd, Some(qd_r), qdd_r),
        data.planar_regressor.as_mut_slice(),
        VISIBLE.len(),
        [0, 1, 2, 3],
        false,
    )
}

/// The regressor recursion of [`regressor`] into `y` (n × `per_body`·n, column-major), body i's
/// visible parameter k in column `per_body·i + column[k]`; with `zero`, each body's block is
/// zeroed first (entries of non-ancestor rows and invisible columns stay zero). For n = N
/// (N > 0) or the run-time n (N = 0).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn sweep<const N: usize>(
    model: &Model,
    joints: &[PlanarJoint],
    scratch: &mut [PlanarBody],
    placements: &impl Placements,
    (qd, qd_r, qdd_r): (&[f64], Option<&[f64]>, &[f64]),
    y: &mut [f64],
    per_body: usize,
    column: [usize; 4],
    zero: bool,
) {
    let n = if N == 0 { model.nv() } else { N };
    debug_assert_eq!(n, model.nv());
    let g = model.gravity();
    let a0 = [0.0, -g.x, -g.y];
    let (joints, scratch) = (&joints[..n], &mut scratch[..n]);
    let (qd, qdd_r, qd_r) = (&qd[..n], &qdd_r[..n], qd_r.map(|r| &r[..n]));
    let y = &mut y[..per_body * n * n];
    for i in 0..n {
        let pj = &joints[i];
        let x = placements.local(scratch, i);
        // the parent of the planar constants: the model's, copied at construction
        let (v_p, vr_p, a_p) = match pj.parent {
            Some(p) => {
                let b = &scratch[p];
                (b.v, b.v_r, b.a_r)
            }
            None => ([0.0; 3], [0.0; 3], a0),
        };
        let mut v = inv_act(x, &v_p);
        v[0] += pj.sign * qd[i];
        let (v_r, w_rj) = match qd_r {
            Some(qd_r) => {
                let w_rj = pj.sign * qd_r[i];
                let mut v_r = inv_act(x, &vr_p);
                v_r[0] += w_rj;
                (v_r, w_rj)
            }
            None => (v, pj.sign * qd[i]),
        };
        // a_r = iXλ a_r,λ + S q̈_r + v × S q̇_r
        let mut a_r = inv_act(x, &a_p);
        a_r[0] += pj.sign * qdd_r[i];
        a_r[1] += w_rj * v[2];
        a_r[2] -= w_rj * v[1];
        scratch[i].v = v;
        scratch[i].v_r = v_r;
        scratch[i].a_r = a_r;

        // body block: γ = β + ω_r × ν, α_z, P_zz = ω ω_r (see regressor/body.rs)
        let gx = a_r[1] - v_r[0] * v[2];
        let gy = a_r[2] + v_r[0] * v[1];
        let az = a_r[0];
        let pzz = v[0] * v_r[0];
        let [c, s, wx, wy] = placements.world(scratch, i);
        let cols = &mut y[per_body * n * i..per_body * n * (i + 1)];
        if zero {
            cols.fill(0.0);
        }
        let [c_m, c_hx, c_hy, c_izz] = column.map(|k| k * n);
        // (a macro, not a closure: the closure was not inlined)
        macro_rules! entries {
            ($j:expr, ($uw:expr, $ux:expr, $uy:expr)) => {{
                let (j, uw, ux, uy): (usize, f64, f64, f64) = ($j, $uw, $ux, $uy);
                cols[c_m + j] = ux * gx + uy * gy;
                cols[c_hx + j] = uw * gy - ux * pzz + uy * az;
                cols[c_hy + j] = -uw * gx - ux * az - uy * pzz;
                cols[c_izz + j] = uw * az;
            }};
        }
        // ancestors are listed body-first: j = i, whose S_i in its own coordinates is
        // (σ_i, 0, 0) (the same products with those zeros), then the others
        let ancestors = model.ancestors(i);
        debug_assert_eq!(ancestors[0], i);
        entries!(i, (pj.sign, 0.0, 0.0));
        for &j in &ancestors[1..] {
            // S_j in body-i coordinates: σ_j (1, R_iᵀ (d_y, −d_x)) with d = p_j − p_i
            let [_, _, ox, oy] = placements.world(scratch, j);
            let (dy, mdx) = (oy - wy, wx - ox);
            let sj = joints[j].sign;
            entries!(j, (sj, sj * (c * dy + s * mdx), sj * (c * mdx - s * dy)));
        }
    }
}

/// Which torque vector [`inverse_dynamics`] writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum TorqueTarget {
    /// `data.tau`: τ = D q̈ + C q̇ + G ([`crate::rnea::rnea`]).
    Tau,
    /// `data.tau_sl`: τ_SL = D q̈_r + C q̇_r + G ([`crate::rnea::slotine_li`]).
    TauSl,
}

/// Inverse dynamics (classical with `qd_r = None`, else Slotine-Li) from planar kinematics:
/// the forward recursion of [`regressor`], the in-plane body force `(n_z, f_x, f_y)` of each
/// body (the visible columns of its block `A_i` times its parameters m, m·c_x, m·c_y, I_zz),
/// and the backward pass `τ_i = σ_i n_z,i`, `f_λ += λX_i* f_i` in the plane.
///
/// Writes the torque vector of `target` and `data.v` (and `data.v_r`, `data.a` with the
/// reference values), the same as the general path; out-of-plane parts of `data.a` carry the
/// out-of-plane gravity, which loads only the bearings. `data.f` is not written (it is scratch
/// of the general backward pass).
pub(crate) fn inverse_dynamics(
    model: &Model,
    joints: &[PlanarJoint],
    data: &mut Data,
    qd: &[f64],
    qd_r: Option<&[f64]>,
    qdd_r: &[f64],
    target: TorqueTarget,
) {
    let g = model.gravity();
    let a0 = [0.0, -g.x, -g.y];
    for (i, pj) in joints.iter().enumerate() {
        let x = compact(&data.parent_x_body[i]);
        let (v_p, vr_p, a_p) = match model.joint(i).parent {
            Some(p) => {
                let b = &data.planar[p];
                (b.v, b.v_r, b.a_r)
            }
            None => ([0.0; 3], [0.0; 3], a0),
        };
        let mut v = inv_act(x, &v_p);
        v[0] += pj.sign * qd[i];
        let (v_r, w_rj) = match qd_r {
            Some(qd_r) => {
                let w_rj = pj.sign * qd_r[i];
                let mut v_r = inv_act(x, &vr_p);
                v_r[0] += w_rj;
                (v_r, w_rj)
            }
            None => (v, pj.sign * qd[i]),
        };
        let mut a_r = inv_act(x, &a_p);
        a_r[0] += pj.sign * qdd_r[i];
        a_r[1] += w_rj * v[2];
        a_r[2] -= w_rj * v[1];

        // the four visible columns of A_i (see `regressor`) times (m, h_x, h_y, I_zz)
        let gx = a_r[1] - v_r[0] * v[2];
        let gy = a_r[2] + v_r[0] * v[1];
        let az = a_r[0];
        let pzz = v[0] * v_r[0];
        let inertia = model.inertia(i);
        let (m, h) = (inertia.mass, &inertia.first_moment);
        let j_zz = inertia.rot_inertia[(2, 2)];
        let body = &mut data.planar[i];
        body.f = [
            h.x * gy - h.y * gx + j_zz * az,
            m * gx - h.x * pzz - h.y * az,
            m * gy + h.x * az - h.y * pzz,
        ];
        body.v = v;
        body.v_r = v_r;
        body.a_r = a_r;
        data.v[i] = in_plane_motion(&v, 0.0);
        data.v_r[i] = in_plane_motion(&v_r, 0.0);
        data.a[i] = in_plane_motion(&a_r, -g.z);
    }
    let tau = match target {
        TorqueTarget::Tau => &mut data.tau,
        TorqueTarget::TauSl => &mut data.tau_sl,
    };
    for i in (0..model.nv()).rev() {
        let f = data.planar[i].f;
        tau[i] = joints[i].sign * f[0];
        if let Some(p) = model.joint(i).parent {
            // λX_i* f in the plane: rotate the force, add the moment of the offset
            let x = &data.parent_x_body[i];
            let (c, s) = (x.rot[(0, 0)], x.rot[(1, 0)]);
            let fx = c * f[1] - s * f[2];
            let fy = s * f[1] + c * f[2];
            let nz = f[0] + x.trans.x * fy - x.trans.y * fx;
            let parent = &mut data.planar[p].f;
            parent[0] += nz;
            parent[1] += fx;
            parent[2] += fy;
        }
    }
}

/// Body velocities into `data.v` (and the planar scratch) from planar kinematics, as
/// [`crate::rnea::body_velocities`] writes them.
pub(crate) fn body_velocities(model: &Model, joints: &[PlanarJoint], data: &mut Data, qd: &[f64]) {
    for (i, pj) in joints.iter().enumerate() {
        let v_p = match model.joint(i).parent {
            Some(p) => data.planar[p].v,
            None => [0.0; 3],
        };
        let mut v = inv_act(compact(&data.parent_x_body[i]), &v_p);
        v[0] += pj.sign * qd[i];
        data.planar[i].v = v;
        data.v[i] = in_plane_motion(&v, 0.0);
    }
}

#[inline(always)]
fn in_plane_motion(m: &[f64; 3], lin_z: f64) -> crate::spatial::Motion {
    crate::spatial::Motion::new(
        Vector3::new(0.0, 0.0, m[0]),
        Vector3::new(m[1], m[2], lin_z),
    )
}

#[cfg(test)]
mod tests {
    use crate::random::{random_planar_model, random_state, rng};
    use crate::spatial::PARAMS_PER_BODY;
    use crate::{crba, regressor, rnea, Data};
    use nalgebra::DMatrix;

    fn close(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
        (a - b).amax() <= 1e-12 * (1.0 + a.amax())
    }

    #[test]
    fn planar_models_are_detected() {
        assert!(random_planar_model(3, 0.3, 1).is_planar());
        assert!(
            !crate::random::random_model(crate::random::RandomModelSpec::chain(3), 1).is_planar()
        );
    }

    #[test]
    fn planar_path_equals_general_path() {
        for (k, n) in [1, 2, 3, 5, 8].into_iter().enumerate() {
            let fast = random_planar_model(n, 0.3, 40 + k as u64);
            let general = fast.clone().without_fast_paths();
            assert!(fast.is_planar() && !general.is_planar());
            let (mut df, mut dg) = (Data::new(&fast), Data::new(&general));
            let mut r = rng(7);
            for _ in 0..4 {
                let (q, qd, qdd) = random_state(&fast, &mut r);
                let (_, qd_r, _) = random_state(&fast, &mut r);
                let a = crba::mass_matrix(&fast, &mut df, &q).clone();
                let b = crba::mass_matrix(&general, &mut dg, &q).clone();
                assert!(close(&a, &b), "D, n = {n}");
                for i in 0..n {
                    let (xf, xg) = (df.world_x_body[i], dg.world_x_body[i]);
                    assert!(
                        (xf.rot - xg.rot).amax() < 1e-14 && (xf.trans - xg.trans).amax() < 1e-14
                    );
                    let (xf, xg) = (df.parent_x_body[i], dg.parent_x_body[i]);
                    assert!(
                        (xf.rot - xg.rot).amax() < 1e-14 && (xf.trans - xg.trans).amax() < 1e-14
                    );
                }
                let a = regressor::regressor(&fast, &mut df, &q, &qd, &qdd).clone();
                let b = regressor::regressor(&general, &mut dg, &q, &qd, &qdd).clone();
                assert!(close(&a, &b), "Y, n = {n}");
                let a =
                    regressor::slotine_li_regressor(&fast, &mut df, &q, &qd, &qd_r, &qdd).clone();
                let b = regressor::slotine_li_regressor(&general, &mut dg, &q, &qd, &qd_r, &qdd)
                    .clone();
                assert!(close(&a, &b), "Y_SL, n = {n}");
                let a = DMatrix::from_column_slice(
                    n,
                    1,
                    rnea::rnea(&fast, &mut df, &q, &qd, &qdd).as_slice(),
                );
                let b = DMatrix::from_column_slice(
                    n,
                    1,
                    rnea::rnea(&general, &mut dg, &q, &qd, &qdd).as_slice(),
                );
                assert!(close(&a, &b), "tau, n = {n}");
                for i in 0..n {
                    for (mf, mg) in [(df.v[i], dg.v[i]), (df.a[i], dg.a[i])] {
                        assert!(
                            (mf.ang - mg.ang).amax() < 1e-12 && (mf.lin - mg.lin).amax() < 1e-12
                        );
                    }
                }
                let a = rnea::slotine_li(&fast, &mut df, &q, &qd, &qd_r, &qdd).clone();
                let b = rnea::slotine_li(&general, &mut dg, &q, &qd, &qd_r, &qdd).clone();
                assert!(
                    (&a - &b).amax() <= 1e-12 * (1.0 + a.amax()),
                    "tau_sl, n = {n}"
                );
                let tool = fast.frame_index("tool").expect("tool frame");
                crate::jacobian::frame_jacobian_time_derivative(&fast, &mut df, &q, &qd, tool);
                crate::jacobian::frame_jacobian_time_derivative(&general, &mut dg, &q, &qd, tool);
                assert!(
                    (&df.jacobian_dot - &dg.jacobian_dot).amax() < 1e-12,
                    "J̇, n = {n}"
                );
                assert!((&df.jacobian - &dg.jacobian).amax() < 1e-12, "J, n = {n}");
                for i in 0..n {
                    let (mf, mg) = (df.v_r[i], dg.v_r[i]);
                    assert!((mf.ang - mg.ang).amax() < 1e-12 && (mf.lin - mg.lin).amax() < 1e-12);
                }
            }
        }
    }

    /// The visible-column regressor against the general path's Y_SL (every fast path off) on
    /// random planar trees: its columns equal the general ones to 1e-12 relative, the general
    /// path's other six columns per body are zero to rounding, and it holds exactly the numbers
    /// of the planar full regressor. Also `None` for a model that is not planar.
    #[test]
    fn visible_columns_equal_the_general_regressor() {
        use crate::regressor::{
            planar_slotine_li_regressor_from_kinematics, slotine_li_regressor, PLANAR_PARAMETERS,
        };
        let mut checked = 0;
        for (k, n) in [1, 2, 3, 4, 6, 9].into_iter().enumerate() {
            let fast = random_planar_model(n, if k % 2 == 0 { 0.0 } else { 0.4 }, 500 + k as u64);
            let general = fast.clone().without_fast_paths();
            assert!(fast.is_planar() && !general.is_planar());
            let (mut df, mut dg) = (Data::new(&fast), Data::new(&general));
            let mut r = rng(60 + k as u64);
            for _ in 0..10 {
                let (q, qd, qdd_r) = random_state(&fast, &mut r);
                let (_, qd_r, _) = random_state(&fast, &mut r);
                let full = slotine_li_regressor(&fast, &mut df, &q, &qd, &qd_r, &qdd_r).clone();
                let reference =
                    slotine_li_regressor(&general, &mut dg, &q, &qd, &qd_r, &qdd_r).clone();
                // on the kinematics that the full planar call left at q
                let visible =
                    planar_slotine_li_regressor_from_kinematics(&fast, &mut df, &qd, &qd_r, &qdd_r)
                        .expect("planar")
                        .clone();
                assert_eq!(visible.shape(), (n, 4 * n));
                let scale = 1.0 + reference.amax();
                for body in 0..n {
                    for p in 0..PARAMS_PER_BODY {
                        let col = PARAMS_PER_BODY * body + p;
                        let slot = PLANAR_PARAMETERS.iter().position(|&v| v == p);
                        for row in 0..n {
                            let want = reference[(row, col)];
                            match slot {
                                Some(s) => {
                                    let got = visible[(row, 4 * body + s)];
                                    assert_eq!(got, full[(row, col)]);
                                    assert!(
                                        (got - want).abs() <= 1e-12 * scale,
                                        "n = {n}, body {body}, parameter {p}, row {row}: {got} vs {want}"
                                    );
                                    checked += 1;
                                }
                                None => assert!(want.abs() <= 1e-12 * scale, "{want}"),
                            }
                        }
                    }
                }
            }
        }
        assert!(checked > 3000, "{checked}");
        let other = crate::random::random_model(crate::random::RandomModelSpec::chain(3), 2);
        let mut d = Data::new(&other);
        let z = [0.0; 3];
        assert!(planar_slotine_li_regressor_from_kinematics(&other, &mut d, &z, &z, &z).is_none());
    }
}
