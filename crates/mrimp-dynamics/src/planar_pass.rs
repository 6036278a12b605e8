//! One fused pass over a planar model (see `crate::planar`) for a forward-dynamics
//! evaluation: the bias `C(q, q̇) q̇ + G(q)` of eq. (1), the joint-space inertia
//! `D(q) + diag(J_m/r²)` of eq. (1) with eq. (7)'s reflected rotor inertia, and the world
//! placements of the bodies, which a contact query at a tool point needs.
//!
//! [`crate::rnea::rnea`] followed by [`crate::crba::mass_matrix_from_kinematics`] computes the
//! same with spatial algebra in body coordinates: every body's velocity, acceleration and
//! force is rotated into its parent, the kinematics are written as 3×3 transforms, and D needs
//! world inertias on top. In the plane with `q̈ = 0` much of that is zero, and classical
//! Newton–Euler in world axes needs about a third of the operations:
//!
//! * every angular acceleration vanishes, so the acceleration of joint i's origin is
//!   `a_i = a_λ − ω_λ² r_i` (`r_i = p_i − p_λ`, `a_root's parent = −g`, the usual trick that
//!   puts gravity into the inertial forces), and body i's inertial force is
//!   `f_i = m_i a_i − ω_i² h_i` (`h_i` its first moment about its origin, world axes) with
//!   the z-moment `n_i = (h_i × a_i)_z` about its origin; the bias is the z-moment of the
//!   subtree's forces about each joint, summed child to parent with `n_λ += n_i + r_i × f_i`;
//! * with the subtree's mass `M_i`, first moment `H_i` and `J_i = I_zz` about p_i (composites
//!   moved to the parent's origin with the parallel-axis terms), `D_ii = J_i` and
//!   `D_ij = σ_i σ_j (J_i + (p_i − p_j)·H_i)` for an ancestor j;
//! * world rotations come from one `sin_cos` of the summed world angle per joint (rotations
//!   about z compose by adding angles).
//!
//! Everything is relative to joint origins, so no world-origin lever arms cancel. World
//! placements are kept in compact form and written to [`Data::world_x_body`] only on request
//! ([`write_world_placements`]); the other fields of [`Data`] (spatial velocities,
//! accelerations and forces, the Jacobian) are not written. Out-of-plane gravity and inertia
//! products only load the bearings (see `crate::planar`). Tests compare every output with
//! the general spatial code on random planar trees.

use nalgebra::{Matrix3, Vector3};

use crate::data::Data;
use crate::model::Model;
use crate::spatial::Transform;
use crate::trig::{sin_cos, sin_cos_near};

/// Per-body state of the pass, world axes.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PassBody {
    /// World angle θ of the body frame about z and its (cos, sin).
    angle: f64,
    c: f64,
    s: f64,
    /// In-plane world origin of the body frame (its joint's origin); z is constant.
    p: [f64; 2],
    /// `p − p_λ`.
    r: [f64; 2],
    /// Angular velocity ω_z.
    w: f64,
    /// Acceleration of the origin at q̈ = 0, minus gravity.
    a: [f64; 2],
    /// Inertial force and its z-moment about the origin, summed over the subtree in the
    /// backward sweep.
    f: [f64; 2],
    n: f64,
    /// Mass, first moment about the origin and I_zz about the joint axis, summed over the
    /// subtree in the backward sweep.
    m: f64,
    h: [f64; 2],
    j: f64,
}

/// Whether [`bias_and_inertia`] applies to `model` (every joint revolute about ±z and every
/// placement rotated about z only).
pub fn applies(model: &Model) -> bool {
    model.planar_joints().is_some()
}

/// For a planar model: `data.tau = C(q, q̇) q̇ + G(q)` and
/// `data.mass_matrix = D(q) + diag(model.armature())` (both triangles), the left-hand side of
/// eq. (1) with eq. (7)'s `J_m/r²` added, plus the state that [`frame_placement`],
/// [`frame_origin`], [`body_point`], [`point_velocity`], [`point_jacobian_transpose_times`] and
/// [`write_world_placements`] read. Returns `false` and writes nothing for a model that is not
/// planar ([`applies`]); use [`crate::rnea::rnea`] and [`crate::crba`] then.
///
/// `#[inline]` so that the plant's derivative (another crate) takes it into its own body: that
/// saves the call, the spills around it and the length checks the caller has already made
/// (about 40 of 1 000 instructions per evaluation on the two-link arm), and a non-planar model
/// pays one test of `planar_joints` instead of a call.
#[inline]
pub fn bias_and_inertia(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> bool {
    let Some(joints) = model.planar_joints() else {
        return false;
    };
    let n = model.nv();
    assert_eq!(q.len(), n, "q has the wrong length");
    assert_eq!(qd.len(), n, "qd has the wrong length");
    let g = model.gravity();
    // every per-body slice cut to n, so that the loops need no index checks on i
    let (joints, inertias) = (&joints[..n], &model.inertias()[..n]);
    let bodies = &mut data.pass[..n];
    for i in 0..n {
        let pj = &joints[i];
        // parents precede children, so the parent's state is final here
        let (angle, cp, sp, pp, wp, ap) = match pj.parent {
            Some(p) => {
                let b = &bodies[p];
                (b.angle, b.c, b.s, b.p, b.w, b.a)
            }
            None => (0.0, 1.0, 0.0, [0.0; 2], 0.0, [-g.x, -g.y]),
        };
        let angle = angle + pj.angle + pj.sign * q[i];
        let (s, c) = sin_cos(angle);
        let t = &pj.trans;
        let r = [cp * t.x - sp * t.y, sp * t.x + cp * t.y];
        let w = wp + pj.sign * qd[i];
        let wp2 = wp * wp;
        let a = [ap[0] - wp2 * r[0], ap[1] - wp2 * r[1]];
        let inertia = &inertias[i];
        let (m, hb) = (inertia.mass, &inertia.first_moment);
        let h = [c * hb.x - s * hb.y, s * hb.x + c * hb.y];
        let w2 = w * w;
        bodies[i] = PassBody {
            angle,
            c,
            s,
            p: [pp[0] + r[0], pp[1] + r[1]],
            r,
            w,
            a,
            f: [m * a[0] - w2 * h[0], m * a[1] - w2 * h[1]],
            n: h[0] * a[1] - h[1] * a[0],
            m,
            h,
            // I_zz about the body origin does not change under rotations about z
            j: inertia.rot_inertia[(2, 2)],
        };
    }
    // Backward: when body i is reached every descendant has been added into it.
    let tau = &mut data.tau.as_mut_slice()[..n];
    let d = data.mass_matrix.as_mut_slice();
    // Entries between bodies on different branches are zero; in a chain every entry is
    // written below.
    if !model.is_chain() {
        d.fill(0.0);
    }
    let armature = &model.armature()[..n];
    for i in (0..n).rev() {
        // the fields used below, not a copy of the whole body
        let PassBody {
            p: pi,
            r,
            f,
            n: nz,
            m,
            h,
            j: j_zz,
            ..
        } = bodies[i];
        let sign = joints[i].sign;
        tau[i] = sign * nz;
        d[i * n + i] = j_zz + armature[i];
        for &j in &model.ancestors(i)[1..] {
            let pj = &bodies[j].p;
            let dij =
                sign * joints[j].sign * (j_zz + (pi[0] - pj[0]) * h[0] + (pi[1] - pj[1]) * h[1]);
            d[i * n + j] = dij;
            d[j * n + i] = dij;
        }
        if let Some(p) = joints[i].parent {
            let parent = &mut bodies[p];
            parent.f[0] += f[0];
            parent.f[1] += f[1];
            parent.n += nz + (r[0] * f[1] - r[1] * f[0]);
            parent.j += j_zz + 2.0 * (r[0] * h[0] + r[1] * h[1]) + m * (r[0] * r[0] + r[1] * r[1]);
            parent.h[0] += h[0] + m * r[0];
            parent.h[1] += h[1] + m * r[1];
            parent.m += m;
        }
    }
    true
}

/// Whether [`bias_and_inertia_chain`] applies to `model`: planar ([`applies`]) and an
/// unbranched chain from the base (body i's parent is body i − 1).
pub fn is_planar_chain(model: &Model) -> bool {
    applies(model) && model.is_chain()
}

/// [`bias_and_inertia`] for a planar chain ([`is_planar_chain`]) of exactly `N` joints, with
/// the same arithmetic in the same order, so the same bits: `bias = C(q, q̇) q̇ + G(q)` and
/// `inertia = D(q) + diag(J_m/r²)` of eq. (1) with eq. (7)'s reflected rotor inertia, column
/// by column (`inertia[c][r]`, both triangles), instead of `data.tau` and `data.mass_matrix`.
/// The world placements go into the state that [`frame_placement`], [`frame_origin`],
/// [`body_point`], [`point_velocity`], [`point_jacobian_transpose_times`] and
/// [`write_world_placements`] read, as after [`bias_and_inertia`]. Returns `false` and writes
/// nothing unless `model` is a planar chain of `N` joints.
///
/// Why a second version: with `N` a constant and the parent of body i known to be i − 1, the
/// loops unroll, every index is a constant (no checks), the per-body state of the forward
/// sweep stays in registers instead of round-tripping through `data`, and only the
/// placements (cos, sin, origin) are stored; on the two-link arm that is well under half the
/// instructions of the run-time-length pass. `#[inline(always)]` for the same reason as
/// [`bias_and_inertia`], and because the constant `N` only pays inside the caller's
/// monomorphised body.
#[inline(always)]
pub fn bias_and_inertia_chain<const N: usize>(
    model: &Model,
    data: &mut Data,
    q: &[f64; N],
    qd: &[f64; N],
    bias: &mut [f64; N],
    inertia: &mut [[f64; N]; N],
) -> bool {
    let Some(chain) = ChainConstants::<N>::of_length(model, N) else {
        return false;
    };
    chain_pass(&chain, data, q, qd, bias, inertia, |_, angle| {
        sin_cos(angle)
    });
    true
}

/// The world angle of a body of a planar chain with its sine and cosine, as an exact pass
/// ([`bias_and_inertia_chain_near`] with `near = false`) computed them: the starting point
/// of the angle-addition formula for passes at nearby configurations. The default (angle 0,
/// sine 0, cosine 1) is exact too, so any reference gives correct results, only a far one
/// gives no saving.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AngleReference {
    /// `[angle, sin, cos]`, as [`sin_cos_near`] reads them.
    angle_sin_cos: [f64; 3],
}

impl Default for AngleReference {
    fn default() -> Self {
        Self {
            angle_sin_cos: [0.0, 0.0, 1.0],
        }
    }
}

/// [`bias_and_inertia_chain`] for a sequence of passes at nearby configurations, such as the
/// stages of one RK4 step (angles `q + c h q̇`).
///
/// `near = false`: exactly [`bias_and_inertia_chain`] (the same bits), which also records
/// every body's world angle with its sine and cosine in `reference`. `near = true`: each
/// body's sine and cosine come from its recorded ones by the angle-addition formula with a
/// short series for the small difference (about a quarter of the instructions of a full
/// evaluation; the full one when the difference exceeds 2⁻⁸ rad), and `reference` is kept.
/// The near results differ from the exact pass's in the last bits only (trig within 2 ulp
/// of libm, like the full evaluation; tested).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn bias_and_inertia_chain_near<const N: usize>(
    model: &Model,
    data: &mut Data,
    q: &[f64; N],
    qd: &[f64; N],
    bias: &mut [f64; N],
    inertia: &mut [[f64; N]; N],
    reference: &mut [AngleReference; N],
    near: bool,
) -> bool {
    let Some(chain) = ChainConstants::<N>::of_length(model, N) else {
        return false;
    };
    chain.pass_near(data, q, qd, bias, inertia, reference, near);
    true
}

/// The body of [`bias_and_inertia_chain`] with the sine and cosine of body i's world angle
/// from `trig(i, angle)`, writing the placements into `data`'s pass state.
#[inline(always)]
fn chain_pass<const N: usize, const M: usize>(
    chain: &ChainConstants<M>,
    data: &mut Data,
    q: &[f64; N],
    qd: &[f64; N],
    bias: &mut [f64; N],
    inertia: &mut [[f64; N]; N],
    trig: impl FnMut(usize, f64) -> (f64, f64),
) {
    let pass = &mut data.pass[..N];
    chain_pass_into(chain, q, qd, bias, inertia, trig, |i, c, s, p| {
        let b = &mut pass[i];
        (b.c, b.s, b.p) = (c, s, p);
    });
}

/// [`chain_pass`] with body i's placement (cos, sin, in-plane origin) handed to
/// `store(i, c, s, p)` instead of written into [`Data`]: the same arithmetic in the same
/// order, so the same bits, whichever store.
#[inline(always)]
fn chain_pass_into<const N: usize, const M: usize>(
    chain: &ChainConstants<M>,
    q: &[f64; N],
    qd: &[f64; N],
    bias: &mut [f64; N],
    inertia: &mut [[f64; N]; N],
    mut trig: impl FnMut(usize, f64) -> (f64, f64),
    mut store: impl FnMut(usize, f64, f64, [f64; 2]),
) {
    const { assert!(N <= M) };
    debug_assert_eq!(chain.len, N, "constants of a chain of N joints");
    // the constants in arrays of constant length M ≥ N, so no index below needs a check
    let k = chain;
    // Forward: the parent's state (body i − 1, or the base for i = 0) carried in locals, the
    // backward sweep's inputs in arrays of constant length.
    let (mut angle_p, mut cp, mut sp, mut pp, mut wp, mut ap) =
        (0.0, 1.0, 0.0, [0.0; 2], 0.0, chain.minus_gravity);
    let mut p = [[0.0; 2]; N];
    let mut r = [[0.0; 2]; N];
    let mut f = [[0.0; 2]; N];
    let mut nz = [0.0; N];
    let mut m = [0.0; N];
    let mut h = [[0.0; 2]; N];
    let mut j_zz = [0.0; N];
    for i in 0..N {
        let sign = k.sign[i];
        // Body 0 hangs from the fixed base: its joint offset, origin and acceleration are
        // the constants `ChainConstants::new` computed with these operations on the base's
        // state (the same bits), so only its joint angle and rate are evaluated here.
        let (angle, ri, a, pi) = if i == 0 {
            (k.base.angle + sign * q[i], k.base.r, k.base.a, k.base.p)
        } else {
            let angle = angle_p + k.angle[i] + sign * q[i];
            let ri = rotate(cp, sp, &k.trans[i]);
            let wp2 = wp * wp;
            let a = [ap[0] - wp2 * ri[0], ap[1] - wp2 * ri[1]];
            (angle, ri, a, [pp[0] + ri[0], pp[1] + ri[1]])
        };
        let (s, c) = trig(i, angle);
        let w = wp + sign * qd[i];
        let (mi, hb) = (k.mass[i], &k.first_moment[i]);
        let hi = [c * hb[0] - s * hb[1], s * hb[0] + c * hb[1]];
        let w2 = w * w;
        p[i] = pi;
        r[i] = ri;
        f[i] = [mi * a[0] - w2 * hi[0], mi * a[1] - w2 * hi[1]];
        nz[i] = hi[0] * a[1] - hi[1] * a[0];
        m[i] = mi;
        h[i] = hi;
        // I_zz about the body origin does not change under rotations about z
        j_zz[i] = k.j_zz[i];
        store(i, c, s, pi);
        (angle_p, cp, sp, pp, wp, ap) = (angle, c, s, pi, w, a);
    }
    // Backward: when body i is reached its descendants i + 1 … N − 1 have been added into it.
    // The same sums as `bias_and_inertia` with ancestors i − 1, …, 0; every entry of D is
    // written.
    for i in (0..N).rev() {
        let sign = k.sign[i];
        bias[i] = sign * nz[i];
        inertia[i][i] = j_zz[i] + k.armature[i];
        for j in (0..i).rev() {
            let pj = &p[j];
            let dij = sign
                * k.sign[j]
                * (j_zz[i] + (p[i][0] - pj[0]) * h[i][0] + (p[i][1] - pj[1]) * h[i][1]);
            inertia[i][j] = dij;
            inertia[j][i] = dij;
        }
        if i > 0 {
            let (ri, fi, hi, mi) = (r[i], f[i], h[i], m[i]);
            let l = i - 1;
            f[l][0] += fi[0];
            f[l][1] += fi[1];
            nz[l] += nz[i] + (ri[0] * fi[1] - ri[1] * fi[0]);
            j_zz[l] += j_zz[i]
                + 2.0 * (ri[0] * hi[0] + ri[1] * hi[1])
                + mi * (ri[0] * ri[0] + ri[1] * ri[1]);
            h[l][0] += hi[0] + mi * ri[0];
            h[l][1] += hi[1] + mi * ri[1];
            m[l] += mi;
        }
    }
}

/// `[c t_x − s t_y, s t_x + c t_y]`: `t` rotated by the angle of cosine c and sine s about z.
#[inline(always)]
fn rotate(c: f64, s: f64, t: &[f64; 2]) -> [f64; 2] {
    [c * t[0] - s * t[1], s * t[0] + c * t[1]]
}

/// The chain pass's values for body 0 that depend only on constants: the base's state
/// (angle 0, cos 1, sin 0, origin 0, rate 0, acceleration −g) taken through the forward
/// sweep's operations for joint 0 at construction, so that a pass gets the same bits
/// without them.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct BaseBody {
    /// `0 + θ_0` (the placement's angle; the joint angle is added per pass).
    angle: f64,
    /// Joint 0's offset, origin and acceleration (minus gravity) in world axes.
    r: [f64; 2],
    p: [f64; 2],
    a: [f64; 2],
}

impl BaseBody {
    /// From the placement angle and translation of joint 0 and `minus_gravity`.
    fn new(angle: f64, trans: &[f64; 2], minus_gravity: [f64; 2]) -> Self {
        let (angle_p, cp, sp, pp, wp, ap) = (0.0, 1.0, 0.0, [0.0; 2], 0.0, minus_gravity);
        let r = rotate(cp, sp, trans);
        let wp2: f64 = wp * wp;
        Self {
            angle: angle_p + angle,
            r,
            p: [pp[0] + r[0], pp[1] + r[1]],
            a: [ap[0] - wp2 * r[0], ap[1] - wp2 * r[1]],
        }
    }
}

/// The constants of a planar chain ([`is_planar_chain`]) of up to `M` joints that the chain
/// pass and the tool kinematics after it read, copied once into arrays of constant length:
/// the model keeps them in slices of run-time length behind an `Option` (and the inertias as
/// 3×3 matrices), which costs a length or `None` check per slice at every evaluation. The
/// same numbers, so [`ChainConstants::pass_near`] and its companions give the same bits as
/// [`bias_and_inertia_chain_near`] and theirs (tested). Entries from the chain's length on
/// are zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainConstants<const M: usize> {
    /// The chain's joint count n ≤ M.
    len: usize,
    /// `[−g_x, −g_y]`: the base's acceleration in the pass, gravity folded in.
    minus_gravity: [f64; 2],
    /// Body 0's constant part of the forward sweep.
    base: BaseBody,
    /// Per joint: the placement's angle about z, the axis sign σ, the placement's in-plane
    /// translation and the body origin's constant world z.
    angle: [f64; M],
    sign: [f64; M],
    trans: [[f64; 2]; M],
    height: [f64; M],
    /// Per body: mass, in-plane first moment about its origin (body axes) and I_zz about it.
    mass: [f64; M],
    first_moment: [[f64; 2]; M],
    j_zz: [f64; M],
    /// Reflected rotor inertia J_m/r² (eq. (7)).
    armature: [f64; M],
}

impl<const M: usize> Default for ChainConstants<M> {
    /// The empty chain (length 0).
    fn default() -> Self {
        Self {
            len: 0,
            minus_gravity: [0.0; 2],
            base: BaseBody::default(),
            angle: [0.0; M],
            sign: [0.0; M],
            trans: [[0.0; 2]; M],
            height: [0.0; M],
            mass: [0.0; M],
            first_moment: [[0.0; 2]; M],
            j_zz: [0.0; M],
            armature: [0.0; M],
        }
    }
}

impl<const M: usize> ChainConstants<M> {
    /// The constants of `model` if it is a planar chain ([`is_planar_chain`]) of at most `M`
    /// joints, else `None`.
    pub fn new(model: &Model) -> Option<Self> {
        let joints = model.planar_joints()?;
        let n = model.nv();
        if !model.is_chain() || n > M {
            return None;
        }
        let g = model.gravity();
        let mut k = Self {
            len: n,
            minus_gravity: [-g.x, -g.y],
            ..Self::default()
        };
        let bodies = joints.iter().zip(model.inertias()).zip(model.armature());
        for (i, ((pj, inertia), &armature)) in bodies.enumerate() {
            k.angle[i] = pj.angle;
            k.sign[i] = pj.sign;
            k.trans[i] = [pj.trans.x, pj.trans.y];
            k.height[i] = pj.height;
            k.mass[i] = inertia.mass;
            k.first_moment[i] = [inertia.first_moment.x, inertia.first_moment.y];
            k.j_zz[i] = inertia.rot_inertia[(2, 2)];
            k.armature[i] = armature;
        }
        if n > 0 {
            k.base = BaseBody::new(k.angle[0], &k.trans[0], k.minus_gravity);
        }
        Some(k)
    }

    /// [`ChainConstants::new`] for a chain of exactly `n` joints, else `None`.
    fn of_length(model: &Model, n: usize) -> Option<Self> {
        Self::new(model).filter(|k| k.len == n)
    }

    /// The chain's joint count.
    pub fn len(&self) -> usize {
        self.len
    }

    /// No joints (not a planar chain of at most `M` joints).
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// [`bias_and_inertia_chain_near`] for the chain of these constants, which must have
    /// `N` joints (checked in debug builds) and be the model `data` was made for.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn pass_near<const N: usize>(
        &self,
        data: &mut Data,
        q: &[f64; N],
        qd: &[f64; N],
        bias: &mut [f64; N],
        inertia: &mut [[f64; N]; N],
        reference: &mut [AngleReference; N],
        near: bool,
    ) {
        // two copies of the pass, each with one kind of trig, so that each loop stays small
        // enough to unroll
        if near {
            chain_pass(self, data, q, qd, bias, inertia, |i, angle| {
                sin_cos_near(angle, &reference[i].angle_sin_cos)
            })
        } else {
            chain_pass(self, data, q, qd, bias, inertia, |i, angle| {
                let (sin, cos) = sin_cos(angle);
                reference[i].angle_sin_cos = [angle, sin, cos];
                (sin, cos)
            })
        }
    }

    /// [`ChainConstants::pass_near`] with `near = true` for a caller that keeps the
    /// placements itself: the same bits in `bias`, `inertia` and the returned placements
    /// as `pass_near` leaves in `bias`, `inertia` and `data`, with nothing written to a
    /// [`Data`]. For the RK4 stages after the first, whose placements only their own
    /// contact and `Jᵀ w_tool` read ([`ChainConstants::body_point_in`] and the other `_in`
    /// methods): the stores into and reloads from `data` (with their length checks) go away.
    #[inline(always)]
    pub fn pass_near_local<const N: usize>(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        bias: &mut [f64; N],
        inertia: &mut [[f64; N]; N],
        reference: &[AngleReference; N],
    ) -> ChainPlacements<N> {
        let mut out = ChainPlacements {
            c: [0.0; N],
            s: [0.0; N],
            p: [[0.0; 2]; N],
        };
        chain_pass_into(
            self,
            q,
            qd,
            bias,
            inertia,
            |i, angle| sin_cos_near(angle, &reference[i].angle_sin_cos),
            |i, c, s, p| {
                (out.c[i], out.s[i], out.p[i]) = (c, s, p);
            },
        );
        out
    }

    /// [`ChainConstants::pass_near`] with `near = false` for a caller that keeps the
    /// placements itself, as [`ChainConstants::pass_near_local`]: the same bits in `bias`,
    /// `inertia`, `reference` and the returned placements (which
    /// [`ChainPlacements::write_into`] can store where `pass_near` puts them).
    #[inline(always)]
    pub fn pass_exact_local<const N: usize>(
        &self,
        q: &[f64; N],
        qd: &[f64; N],
        bias: &mut [f64; N],
        inertia: &mut [[f64; N]; N],
        reference: &mut [AngleReference; N],
    ) -> ChainPlacements<N> {
        let mut out = ChainPlacements {
            c: [0.0; N],
            s: [0.0; N],
            p: [[0.0; 2]; N],
        };
        chain_pass_into(
            self,
            q,
            qd,
            bias,
            inertia,
            |i, angle| {
                let (sin, cos) = sin_cos(angle);
                reference[i].angle_sin_cos = [angle, sin, cos];
                (sin, cos)
            },
            |i, c, s, p| {
                (out.c[i], out.s[i], out.p[i]) = (c, s, p);
            },
        );
        out
    }

    /// [`body_point`] after [`ChainConstants::pass_near`] (the same bits).
    #[inline(always)]
    pub fn body_point(&self, data: &Data, body: usize, local: &Vector3<f64>) -> Vector3<f64> {
        let b = &data.pass[body];
        self.body_point_from(b.c, b.s, &b.p, body, local)
    }

    /// [`ChainConstants::body_point`] on the placements of
    /// [`ChainConstants::pass_near_local`] (the same bits).
    #[inline(always)]
    pub fn body_point_in<const N: usize>(
        &self,
        placements: &ChainPlacements<N>,
        body: usize,
        local: &Vector3<f64>,
    ) -> Vector3<f64> {
        let (c, s, p) = (placements.c[body], placements.s[body], &placements.p[body]);
        self.body_point_from(c, s, p, body, local)
    }

    #[inline(always)]
    fn body_point_from(
        &self,
        c: f64,
        s: f64,
        p: &[f64; 2],
        body: usize,
        local: &Vector3<f64>,
    ) -> Vector3<f64> {
        let o = Vector3::new(p[0], p[1], self.height[body]);
        Vector3::new(
            o.x + (c * local.x - s * local.y),
            o.y + (s * local.x + c * local.y),
            o.z + local.z,
        )
    }

    /// [`point_velocity`] after [`ChainConstants::pass_near`] on a chain of `N` joints: the
    /// ancestors of `body` are `body, body − 1, …, 0`, so the same terms in the same order
    /// (the same bits), unrolled, with one comparison per joint instead of the ancestor walk.
    #[inline(always)]
    pub fn point_velocity<const N: usize>(
        &self,
        data: &Data,
        qd: &[f64; N],
        body: usize,
        point: &Vector3<f64>,
    ) -> Vector3<f64> {
        let pass = &data.pass[..N];
        self.point_velocity_from::<N>(|j| pass[j].p, qd, body, point)
    }

    /// [`ChainConstants::point_velocity`] on the placements of
    /// [`ChainConstants::pass_near_local`] (the same bits).
    #[inline(always)]
    pub fn point_velocity_in<const N: usize>(
        &self,
        placements: &ChainPlacements<N>,
        qd: &[f64; N],
        body: usize,
        point: &Vector3<f64>,
    ) -> Vector3<f64> {
        self.point_velocity_from::<N>(|j| placements.p[j], qd, body, point)
    }

    /// The sum of [`ChainConstants::point_velocity`] with joint j's origin from `origin(j)`.
    #[inline(always)]
    fn point_velocity_from<const N: usize>(
        &self,
        origin: impl Fn(usize) -> [f64; 2],
        qd: &[f64; N],
        body: usize,
        point: &Vector3<f64>,
    ) -> Vector3<f64> {
        const { assert!(N <= M) };
        let (mut vx, mut vy) = (0.0, 0.0);
        for j in (0..N).rev() {
            if j <= body {
                let p = origin(j);
                let w = self.sign[j] * qd[j];
                vx -= w * (point.y - p[1]);
                vy += w * (point.x - p[0]);
            }
        }
        Vector3::new(vx, vy, 0.0)
    }

    /// [`point_jacobian_transpose_times`] after [`ChainConstants::pass_near`] on a chain of
    /// `N` joints: joint j is an ancestor of `body` exactly when `j ≤ body` (the same bits).
    #[inline(always)]
    pub fn point_jacobian_transpose_times<const N: usize>(
        &self,
        data: &Data,
        body: usize,
        point: &Vector3<f64>,
        torque: &Vector3<f64>,
        force: &Vector3<f64>,
        out: &mut [f64; N],
    ) {
        let pass = &data.pass[..N];
        self.jacobian_transpose_from::<N>(|j| pass[j].p, body, point, torque, force, out);
    }

    /// [`ChainConstants::point_jacobian_transpose_times`] on the placements of
    /// [`ChainConstants::pass_near_local`] (the same bits).
    #[inline(always)]
    pub fn point_jacobian_transpose_times_in<const N: usize>(
        &self,
        placements: &ChainPlacements<N>,
        body: usize,
        point: &Vector3<f64>,
        torque: &Vector3<f64>,
        force: &Vector3<f64>,
        out: &mut [f64; N],
    ) {
        let origin = |j: usize| placements.p[j];
        self.jacobian_transpose_from::<N>(origin, body, point, torque, force, out);
    }

    /// [`ChainConstants::point_jacobian_transpose_times`] with joint j's origin from
    /// `origin(j)`.
    #[inline(always)]
    fn jacobian_transpose_from<const N: usize>(
        &self,
        origin: impl Fn(usize) -> [f64; 2],
        body: usize,
        point: &Vector3<f64>,
        torque: &Vector3<f64>,
        force: &Vector3<f64>,
        out: &mut [f64; N],
    ) {
        const { assert!(N <= M) };
        for (j, out) in out.iter_mut().enumerate() {
            *out = if j <= body {
                let p = origin(j);
                let (dx, dy) = (point.x - p[0], point.y - p[1]);
                self.sign[j] * (torque.z + (dx * force.y - dy * force.x))
            } else {
                0.0
            };
        }
    }
}

/// The world placements of the bodies of a planar chain of `N` joints from
/// [`ChainConstants::pass_near_local`], held by the caller: per body the cosine and sine of
/// its world angle and its in-plane world origin, as the pass keeps them in [`Data`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChainPlacements<const N: usize> {
    c: [f64; N],
    s: [f64; N],
    p: [[f64; 2]; N],
}

impl<const N: usize> ChainPlacements<N> {
    /// Stores the placements into `data`'s pass state, as [`ChainConstants::pass_near`]
    /// leaves them, for the readers of [`Data`] after a pass ([`frame_placement`],
    /// [`write_world_placements`], …). `data` is for the chain's model (N bodies).
    #[inline(always)]
    pub fn write_into(&self, data: &mut Data) {
        for (i, b) in data.pass[..N].iter_mut().enumerate() {
            (b.c, b.s, b.p) = (self.c[i], self.s[i], self.p[i]);
        }
    }
}

#[inline(always)]
fn rot_z(c: f64, s: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// World origin of body `i` (x, y from the last pass, z constant).
#[inline(always)]
fn origin(model: &Model, data: &Data, i: usize) -> Vector3<f64> {
    let height = model.planar_joints().map_or(0.0, |j| j[i].height);
    let p = &data.pass[i].p;
    Vector3::new(p[0], p[1], height)
}

/// World placement `world_X_i` of body `i` from the last [`bias_and_inertia`].
#[inline]
pub fn body_placement(model: &Model, data: &Data, i: usize) -> Transform {
    let b = &data.pass[i];
    Transform {
        rot: rot_z(b.c, b.s),
        trans: origin(model, data, i),
    }
}

/// Writes every body's world placement of the last [`bias_and_inertia`] into
/// `data.world_x_body`, for code that reads the general kinematics fields (e.g. contact on
/// link shapes). `data.parent_x_body` is not written.
pub fn write_world_placements(model: &Model, data: &mut Data) {
    for i in 0..model.nv() {
        data.world_x_body[i] = body_placement(model, data, i);
    }
}

/// World position of the point at `local` (body coordinates) of body `body` from the last
/// [`bias_and_inertia`].
#[inline]
pub fn body_point(model: &Model, data: &Data, body: usize, local: &Vector3<f64>) -> Vector3<f64> {
    let b = &data.pass[body];
    let o = origin(model, data, body);
    Vector3::new(
        o.x + (b.c * local.x - b.s * local.y),
        o.y + (b.s * local.x + b.c * local.y),
        o.z + local.z,
    )
}

/// World origin of frame `frame_id` from the last [`bias_and_inertia`]: the translation of
/// [`frame_placement`] without the rotation.
#[inline]
pub fn frame_origin(model: &Model, data: &Data, frame_id: usize) -> Vector3<f64> {
    let frame = model.frame(frame_id);
    match frame.body {
        Some(i) => body_point(model, data, i, &frame.placement.trans),
        None => frame.placement.trans,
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
            // Rot_z(θ) · R: only the first two rows mix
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

/// World velocity `J_p q̇` of the point at world position `point` fixed to body `body`, at the
/// `qd` of the last [`bias_and_inertia`] (`J_p` the point's world Jacobian):
/// `Σ_j σ_j q̇_j ẑ × (point − p_j)` over the body's ancestors j. Its z component is zero.
#[inline]
pub fn point_velocity(
    model: &Model,
    data: &Data,
    qd: &[f64],
    body: usize,
    point: &Vector3<f64>,
) -> Vector3<f64> {
    let Some(joints) = model.planar_joints() else {
        return Vector3::zeros();
    };
    // cut to n, so that one index check on j covers both
    let n = model.nv();
    let (joints, pass) = (&joints[..n], &data.pass[..n]);
    let (mut vx, mut vy) = (0.0, 0.0);
    for &j in model.ancestors(body) {
        let p = &pass[j].p;
        let w = joints[j].sign * qd[j];
        vx -= w * (point.y - p[1]);
        vy += w * (point.x - p[0]);
    }
    Vector3::new(vx, vy, 0.0)
}

/// `out = J_pᵀ [torque; force]` for the world-aligned Jacobian `J_p` (rows angular then linear)
/// of the point at world position `point` fixed to body `body`, from the last
/// [`bias_and_inertia`]: the joint torques of a wrench on the body, `torque` about `point`.
/// Per ancestor j `out_j = σ_j (torque_z + ((point − p_j) × force)_z)`, zero off the
/// ancestors; the out-of-plane components only load the bearings. `out` has one entry per
/// joint.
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
    // cut to n, so that one index check on j covers all three
    let n = model.nv();
    let (joints, pass, out) = (&joints[..n], &data.pass[..n], &mut out[..n]);
    let ancestors = model.ancestors(body);
    if ancestors.len() < n {
        out.fill(0.0);
    }
    for &j in ancestors {
        let p = &pass[j].p;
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
                        let x = body_placement(&fast, &df, i);
                        assert!(x.rot == xf.rot && x.trans == xf.trans);
                    }
                    let xg = crate::kinematics::frame_placement(&general, &dg, tool);
                    let xf = frame_placement(&fast, &df, tool);
                    assert!((xf.rot - xg.rot).amax() <= 1e-13, "frame R, n = {n}");
                    assert!((xf.trans - xg.trans).amax() <= 1e-13, "frame p, n = {n}");
                    assert_eq!(frame_origin(&fast, &df, tool), xf.trans);
                    let local = fast.frame(tool).placement.trans;
                    assert_eq!(body_point(&fast, &df, body, &local), xf.trans);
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
                    let got = point_velocity(&fast, &df, &qd, body, &point);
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
                    assert!(
                        close(&out, &expected),
                        "Jᵀw, n = {n}: {out:?} vs {expected:?}"
                    );
                }
            }
        }
    }

    /// The pass, point velocity and Jᵀ w of constant length `N` on one random planar chain
    /// against the run-time-length ones, bit for bit (the same arithmetic in the same order),
    /// every body as the tool body (the copied constants' point functions too); on a branched
    /// tree of `N` joints and for a wrong `N` the chain pass writes nothing.
    /// Returns whether a tree was found to test (none has fewer than three joints).
    fn chain_matches_run_time_length<const N: usize>(seed: u64) -> bool {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let model = random_planar_model(N, 0.0, seed);
        assert!(is_planar_chain(&model));
        let (mut dc, mut dr) = (Data::new(&model), Data::new(&model));
        let mut r = rng(seed);
        for _ in 0..20 {
            let (q, qd, _) = random_state(&model, &mut r);
            let (qa, qda): ([f64; N], [f64; N]) = (
                q.clone().try_into().unwrap(),
                qd.clone().try_into().unwrap(),
            );
            let mut bias = [f64::NAN; N];
            let mut inertia = [[f64::NAN; N]; N];
            assert!(bias_and_inertia_chain(
                &model,
                &mut dc,
                &qa,
                &qda,
                &mut bias,
                &mut inertia
            ));
            assert!(bias_and_inertia(&model, &mut dr, &q, &qd));
            assert_eq!(bits(&bias), bits(dr.tau.as_slice()), "bias, N = {N}");
            // column-major both
            assert_eq!(
                bits(inertia.as_flattened()),
                bits(dr.mass_matrix.as_slice()),
                "D, N = {N}"
            );
            for i in 0..N {
                let (a, b) = (&dc.pass[i], &dr.pass[i]);
                assert_eq!(
                    bits(&[a.c, a.s, a.p[0], a.p[1]]),
                    bits(&[b.c, b.s, b.p[0], b.p[1]]),
                    "placement {i}, N = {N}"
                );
            }
            let point = Vector3::new(
                r.random_range(-1.0..1.0),
                r.random_range(-1.0..1.0),
                r.random_range(-1.0..1.0),
            );
            let torque = Vector3::new(0.3, -0.7, r.random_range(-5.0..5.0));
            let force = Vector3::new(
                r.random_range(-50.0..50.0),
                r.random_range(-50.0..50.0),
                r.random_range(-50.0..50.0),
            );
            // the copied constants, in arrays longer than the chain as the plant keeps them
            let k = ChainConstants::<7>::new(&model).expect("a planar chain of ≤ 7 joints");
            assert_eq!((k.len(), k.is_empty()), (N, false));
            let mut dk = Data::new(&model);
            let (mut bias_k, mut inertia_k) = ([f64::NAN; N], [[f64::NAN; N]; N]);
            let mut reference = [AngleReference::default(); N];
            k.pass_near(
                &mut dk,
                &qa,
                &qda,
                &mut bias_k,
                &mut inertia_k,
                &mut reference,
                false,
            );
            assert_eq!(bits(&bias_k), bits(&bias), "constants: bias, N = {N}");
            assert_eq!(
                bits(inertia_k.as_flattened()),
                bits(inertia.as_flattened()),
                "constants: D, N = {N}"
            );
            let local = Vector3::new(0.3, -0.2, 0.05);
            for body in 0..N {
                let (pk, pr) = (
                    k.body_point(&dk, body, &local),
                    body_point(&model, &dr, body, &local),
                );
                assert_eq!(bits(pk.as_slice()), bits(pr.as_slice()), "point, N = {N}");
                let vk = k.point_velocity::<N>(&dk, &qda, body, &point);
                let vr = point_velocity(&model, &dr, &qd, body, &point);
                assert_eq!(
                    bits(vk.as_slice()),
                    bits(vr.as_slice()),
                    "constants: v, N = {N}"
                );
                let (mut ok, mut or) = ([f64::NAN; N], vec![f64::NAN; N]);
                k.point_jacobian_transpose_times::<N>(&dk, body, &point, &torque, &force, &mut ok);
                point_jacobian_transpose_times(&model, &dr, body, &point, &torque, &force, &mut or);
                assert_eq!(bits(&ok), bits(&or), "constants: Jᵀw, body {body}, N = {N}");
            }
        }
        // no constants for a chain longer than their arrays
        assert!(ChainConstants::<0>::new(&model).is_none());
        // not a chain of N: nothing written
        let mut bias = [7.0; N];
        let mut inertia = [[7.0; N]; N];
        let (q, qd) = ([0.1; N], [0.2; N]);
        let mut tree_tested = false;
        for seed in 0..40 {
            let tree = random_planar_model(N, 0.6, seed);
            if tree.is_chain() {
                continue;
            }
            assert!(!is_planar_chain(&tree));
            assert!(ChainConstants::<7>::new(&tree).is_none());
            let mut data = Data::new(&tree);
            assert!(!bias_and_inertia_chain(
                &tree,
                &mut data,
                &q,
                &qd,
                &mut bias,
                &mut inertia
            ));
            assert!(bias_and_inertia(&tree, &mut data, &q, &qd));
            tree_tested = true;
            break;
        }
        assert!(bias.iter().chain(inertia.as_flattened()).all(|&x| x == 7.0));
        // a chain of N joints is not one of N + 1
        let mut bias = [7.0; 8];
        let mut inertia = [[7.0; 8]; 8];
        assert!(!bias_and_inertia_chain(
            &model,
            &mut dc,
            &[0.1; 8],
            &[0.2; 8],
            &mut bias,
            &mut inertia
        ));
        assert!(bias.iter().chain(inertia.as_flattened()).all(|&x| x == 7.0));
        tree_tested
    }

    #[test]
    fn chain_pass_is_the_run_time_length_pass_bit_for_bit() {
        assert!(!chain_matches_run_time_length::<1>(700));
        assert!(!chain_matches_run_time_length::<2>(701));
        assert!(chain_matches_run_time_length::<3>(702));
        assert!(chain_matches_run_time_length::<4>(703));
        assert!(chain_matches_run_time_length::<5>(704));
        assert!(chain_matches_run_time_length::<6>(705));
        assert!(chain_matches_run_time_length::<7>(706));
    }

    /// [`bias_and_inertia_chain_near`] on one random planar chain of `N` joints: exact
    /// (`near = false`) it is [`bias_and_inertia`] bit for bit; near, from the angles of an
    /// exact pass at q₀, at RK4-like stage points q₀ + δ (|δ| up to 2⁻⁸ rad per joint, so
    /// world angles up to N·2⁻⁸ away, beyond the series' limit from the second body on) it
    /// agrees with [`bias_and_inertia`] at the same point to 1e-13 relative in bias, D and
    /// placements, and the reference is kept; at δ = 0 it is the exact pass bit for bit.
    fn near_pass_matches_exact<const N: usize>(seed: u64) {
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        let near_close = |a: &[f64], b: &[f64]| {
            let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            a.iter().zip(b).all(|(x, y)| (x - y).abs() <= 1e-13 * scale)
        };
        let model = random_planar_model(N, 0.0, seed);
        let (mut dn, mut dr) = (Data::new(&model), Data::new(&model));
        let mut r = rng(seed);
        let (mut bias, mut inertia) = ([0.0; N], [[0.0; N]; N]);
        for _ in 0..20 {
            let (q0, qd, _) = random_state(&model, &mut r);
            let q0: [f64; N] = q0.try_into().unwrap();
            let qd: [f64; N] = qd.try_into().unwrap();
            let mut reference = [AngleReference::default(); N];
            assert!(bias_and_inertia_chain_near(
                &model,
                &mut dn,
                &q0,
                &qd,
                &mut bias,
                &mut inertia,
                &mut reference,
                false
            ));
            assert!(bias_and_inertia(&model, &mut dr, &q0, &qd));
            assert_eq!(bits(&bias), bits(dr.tau.as_slice()), "exact bias, N = {N}");
            assert_eq!(
                bits(inertia.as_flattened()),
                bits(dr.mass_matrix.as_slice())
            );
            let recorded = reference;
            for scale in [0.0, 1e-6, 1e-4, 1.0 / 256.0] {
                let q: [f64; N] =
                    std::array::from_fn(|i| q0[i] + scale * r.random_range(-1.0..1.0));
                assert!(bias_and_inertia_chain_near(
                    &model,
                    &mut dn,
                    &q,
                    &qd,
                    &mut bias,
                    &mut inertia,
                    &mut reference,
                    true
                ));
                assert_eq!(reference, recorded, "the reference is kept");
                assert!(bias_and_inertia(&model, &mut dr, &q, &qd));
                let placements = |d: &Data| {
                    (0..N)
                        .flat_map(|i| {
                            let b = &d.pass[i];
                            [b.c, b.s, b.p[0], b.p[1]]
                        })
                        .collect::<Vec<_>>()
                };
                let (pn, pr) = (placements(&dn), placements(&dr));
                if scale == 0.0 {
                    assert_eq!(bits(&bias), bits(dr.tau.as_slice()), "δ = 0, N = {N}");
                    assert_eq!(bits(&pn), bits(&pr), "δ = 0, N = {N}");
                }
                assert!(near_close(&bias, dr.tau.as_slice()), "bias, N = {N}");
                let d_exact = dr.mass_matrix.as_slice();
                assert!(near_close(inertia.as_flattened(), d_exact), "D, N = {N}");
                assert!(near_close(&pn, &pr), "placements, N = {N}");
            }
        }
    }

    #[test]
    fn near_pass_agrees_with_the_exact_pass() {
        near_pass_matches_exact::<1>(710);
        near_pass_matches_exact::<2>(711);
        near_pass_matches_exact::<3>(712);
        near_pass_matches_exact::<5>(713);
        near_pass_matches_exact::<7>(714);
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
