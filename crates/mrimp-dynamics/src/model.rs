//! The immutable kinematic tree: joints, bodies, frames, gravity and drives.
//!
//! Body `i` is the rigid body moved by joint `i` (fixed joints are merged away before a model is
//! built). Bodies are numbered so that a parent always precedes its children, which is what
//! lets every algorithm run as one forward and one backward sweep.

use std::fmt;

use nalgebra::{Matrix3, Vector3};

use crate::drive::Drive;
use crate::planar::PlanarJoint;
use crate::spatial::{rotation_axis_angle, Inertia, Motion, Transform, PARAMS_PER_BODY};
use crate::structure::{AxisKind, Structure};

/// One-degree-of-freedom joint types. URDF `continuous` is a revolute joint without limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    Prismatic,
}

/// Position, velocity and effort limits of a joint, as read from URDF `<limit>`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limit (rad or m); `-inf` when unlimited.
    pub lower: f64,
    /// Upper position limit (rad or m); `+inf` when unlimited.
    pub upper: f64,
    /// Velocity limit (rad/s or m/s); `+inf` when not given.
    pub velocity: f64,
    /// Effort limit (N·m or N); `+inf` when not given.
    pub effort: f64,
}

impl JointLimits {
    pub const UNLIMITED: JointLimits = JointLimits {
        lower: f64::NEG_INFINITY,
        upper: f64::INFINITY,
        velocity: f64::INFINITY,
        effort: f64::INFINITY,
    };
}

/// A moving joint and the body it carries.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: String,
    /// Name of the (first) link of the body this joint moves.
    pub body_name: String,
    pub kind: JointKind,
    /// Unit axis in the body (joint) frame.
    pub axis: Vector3<f64>,
    /// Parent body, `None` for the fixed base.
    pub parent: Option<usize>,
    /// `parent_X_joint` at q = 0: pose of this body's frame in the parent body's frame.
    pub placement: Transform,
    pub limits: JointLimits,
    /// Viscous damping coefficient from URDF `<dynamics damping>` (N·m·s/rad or N·s/m).
    pub damping: f64,
    /// Coulomb friction from URDF `<dynamics friction>` (N·m or N).
    pub friction: f64,
}

impl Joint {
    /// Motion subspace S (the joint's unit twist in the body frame).
    #[inline]
    pub fn motion_subspace(&self) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(self.axis, Vector3::zeros()),
            JointKind::Prismatic => Motion::new(Vector3::zeros(), self.axis),
        }
    }

    /// `parent_X_body` at joint position `q`.
    #[inline]
    pub fn transform(&self, q: f64) -> Transform {
        match self.kind {
            JointKind::Revolute => Transform {
                rot: self.placement.rot * rotation_axis_angle(&self.axis, q),
                trans: self.placement.trans,
            },
            JointKind::Prismatic => Transform {
                rot: self.placement.rot,
                trans: self.placement.trans + self.placement.rot * (self.axis * q),
            },
        }
    }
}

/// A named frame rigidly attached to a body (or to the fixed base when `body` is `None`).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    pub name: String,
    pub body: Option<usize>,
    /// `body_X_frame`.
    pub placement: Transform,
}

/// Errors of [`ModelBuilder::build`] and [`Model::with_drives`].
#[derive(Debug, Clone, PartialEq)]
pub enum ModelError {
    /// The model has no moving joint.
    NoJoints,
    /// A joint refers to a parent body that does not precede it.
    BadParent { joint: String, parent: usize },
    /// A joint axis is zero or not finite.
    BadAxis { joint: String },
    /// A number that must be finite is not.
    NotFinite { what: String },
    /// A name is used twice.
    DuplicateName { name: String },
    /// A moving joint whose subtree carries no mass and no inertia about its axis.
    MasslessSubtree { joint: String },
    /// Drive data count differs from the joint count.
    DriveCount { expected: usize, got: usize },
    /// A drive has an invalid value.
    BadDrive {
        joint: String,
        field: &'static str,
        value: f64,
    },
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::NoJoints => write!(f, "the model has no moving joint"),
            ModelError::BadParent { joint, parent } => write!(
                f,
                "joint '{joint}': parent body {parent} does not exist or does not precede it"
            ),
            ModelError::BadAxis { joint } => {
                write!(f, "joint '{joint}': axis is zero or not finite")
            }
            ModelError::NotFinite { what } => write!(f, "{what} is not finite"),
            ModelError::DuplicateName { name } => write!(f, "name '{name}' is used twice"),
            ModelError::MasslessSubtree { joint } => write!(
                f,
                "joint '{joint}' moves no mass and no inertia: its subtree is massless, so the \
                 mass matrix would be singular"
            ),
            ModelError::DriveCount { expected, got } => {
                write!(f, "expected drive data for {expected} joints, got {got}")
            }
            ModelError::BadDrive {
                joint,
                field,
                value,
            } => {
                write!(
                    f,
                    "joint '{joint}': drive field '{field}' = {value} is invalid"
                )
            }
        }
    }
}

impl std::error::Error for ModelError {}

/// Builds a [`Model`] joint by joint (parents before children).
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    name: String,
    base_name: String,
    joints: Vec<Joint>,
    inertias: Vec<Inertia>,
    frames: Vec<Frame>,
    gravity: Option<Vector3<f64>>,
}

impl ModelBuilder {
    pub fn new(name: impl Into<String>, base_name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            base_name: base_name.into(),
            ..Self::default()
        }
    }

    /// Adds a joint with its body's spatial inertia (in the body frame); returns the body index.
    pub fn add_joint(&mut self, joint: Joint, inertia: Inertia) -> usize {
        self.joints.push(joint);
        self.inertias.push(inertia);
        self.joints.len() - 1
    }

    pub fn add_frame(&mut self, frame: Frame) {
        self.frames.push(frame);
    }

    pub fn gravity(&mut self, g: Vector3<f64>) -> &mut Self {
        self.gravity = Some(g);
        self
    }

    /// Number of joints added so far.
    pub fn len(&self) -> usize {
        self.joints.len()
    }

    pub fn is_empty(&self) -> bool {
        self.joints.is_empty()
    }

    pub fn build(self) -> Result<Model, ModelError> {
        let n = self.joints.len();
        if n == 0 {
            return Err(ModelError::NoJoints);
        }
        let mut names = std::collections::HashSet::new();
        for (i, j) in self.joints.iter().enumerate() {
            if let Some(p) = j.parent {
                if p >= i {
                    return Err(ModelError::BadParent {
                        joint: j.name.clone(),
                        parent: p,
                    });
                }
            }
            let norm = j.axis.norm();
            if !norm.is_finite() || norm < 1e-12 {
                return Err(ModelError::BadAxis {
                    joint: j.name.clone(),
                });
            }
            if !names.insert(j.name.clone()) {
                return Err(ModelError::DuplicateName {
                    name: j.name.clone(),
                });
            }
            let finite = j.placement.rot.iter().all(|x| x.is_finite())
                && j.placement.trans.iter().all(|x| x.is_finite());
            if !finite {
                return Err(ModelError::NotFinite {
                    what: format!("joint '{}' origin", j.name),
                });
            }
        }
        for (j, inertia) in self.joints.iter().zip(&self.inertias) {
            let ok = inertia.mass.is_finite()
                && inertia.first_moment.iter().all(|x| x.is_finite())
                && inertia.rot_inertia.iter().all(|x| x.is_finite());
            if !ok {
                return Err(ModelError::NotFinite {
                    what: format!("inertia of the body moved by joint '{}'", j.name),
                });
            }
        }
        let mut frame_names = std::collections::HashSet::new();
        for f in &self.frames {
            if !frame_names.insert(f.name.clone()) {
                return Err(ModelError::DuplicateName {
                    name: f.name.clone(),
                });
            }
            if let Some(b) = f.body {
                if b >= n {
                    return Err(ModelError::BadParent {
                        joint: f.name.clone(),
                        parent: b,
                    });
                }
            }
        }
        let mut joints = self.joints;
        for j in &mut joints {
            j.axis = j.axis.normalize();
        }
        let mut children = vec![Vec::new(); n];
        for (i, j) in joints.iter().enumerate() {
            if let Some(p) = j.parent {
                children[p].push(i);
            }
        }
        // A moving joint must see mass or inertia about its own axis in its subtree, otherwise
        // D(q) is singular for every q.
        let mut subtree: Vec<Inertia> = self.inertias.clone();
        for i in (0..n).rev() {
            if let Some(p) = joints[i].parent {
                let moved = joints[i].transform(0.0).act_inertia(&subtree[i]);
                subtree[p] += moved;
            }
        }
        for (i, j) in joints.iter().enumerate() {
            let s = j.motion_subspace();
            let apparent = s.dot(&subtree[i].mul_motion(&s));
            // written so that NaN also fails
            if apparent.is_nan() || apparent <= 1e-12 * (1.0 + subtree[i].mass) {
                return Err(ModelError::MasslessSubtree {
                    joint: j.name.clone(),
                });
            }
        }
        let mut ancestors = Vec::with_capacity(n);
        for i in 0..n {
            let mut chain = Vec::new();
            let mut k = Some(i);
            while let Some(b) = k {
                chain.push(b);
                k = joints[b].parent;
            }
            ancestors.push(chain);
        }
        let rotation_terms = joints.iter().map(RotationTerms::new).collect();
        let structure = Structure::new(&joints);
        Ok(Model {
            name: self.name,
            base_name: self.base_name,
            joints,
            inertias: self.inertias,
            frames: self.frames,
            gravity: self.gravity.unwrap_or(Vector3::new(0.0, 0.0, -9.81)),
            children,
            ancestors,
            rotation_terms,
            structure,
            drives: Vec::new(),
            armature: vec![0.0; n],
            rotor_damping: vec![0.0; n],
        })
    }
}

/// Immutable description of a fixed-base kinematic tree with optional per-joint drives.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    name: String,
    base_name: String,
    joints: Vec<Joint>,
    inertias: Vec<Inertia>,
    frames: Vec<Frame>,
    gravity: Vector3<f64>,
    children: Vec<Vec<usize>>,
    /// `ancestors[i]` = `[i, parent(i), …, root body]`.
    ancestors: Vec<Vec<usize>>,
    /// Precomputed factors of each joint's rotation.
    rotation_terms: Vec<RotationTerms>,
    /// Build-time classification for the fast paths.
    structure: Structure,
    drives: Vec<Drive>,
    /// Reflected rotor inertia J_m / r² per joint (eq. 7), zero without drives.
    armature: Vec<f64>,
    /// Reflected rotor damping B_m / r² per joint (eq. 7), zero without drives.
    rotor_damping: Vec<f64>,
}

/// `m · Rot(±e_k, q)` from `s = ±sin q`, `c = cos q`: two columns of m mixed, one kept.
#[inline(always)]
fn rotate_columns(m: &Matrix3<f64>, k: usize, s: f64, c: f64) -> Matrix3<f64> {
    let col = |j: usize| m.fixed_view::<3, 1>(0, j).into_owned();
    let (c0, c1, c2) = (col(0), col(1), col(2));
    match k {
        0 => Matrix3::from_columns(&[c0, c1 * c + c2 * s, c2 * c - c1 * s]),
        1 => Matrix3::from_columns(&[c0 * c - c2 * s, c1, c2 * c + c0 * s]),
        _ => Matrix3::from_columns(&[c0 * c + c1 * s, c1 * c - c0 * s, c2]),
    }
}

/// `P·Rot(axis, q) = P + sin q·(P K) + (1 − cos q)·(P K²)` with K = [axis]×, so that a joint
/// transform costs two scalar-matrix products instead of building and multiplying a rotation.
#[derive(Clone, Debug, PartialEq)]
struct RotationTerms {
    pk: Matrix3<f64>,
    pk2: Matrix3<f64>,
}

impl RotationTerms {
    fn new(joint: &Joint) -> Self {
        let a = joint.axis;
        let k = Matrix3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0);
        let pk = joint.placement.rot * k;
        Self { pk2: pk * k, pk }
    }
}

impl Model {
    /// `parent_X_body` of joint `i` at position `q` (same as [`Joint::transform`], faster).
    #[inline]
    pub fn joint_transform(&self, i: usize, q: f64) -> Transform {
        Transform {
            rot: self.joint_rotation(i, q),
            trans: self.joint_translation(i, q),
        }
    }

    /// Rotation part of [`Model::joint_transform`]: `P·Rot(axis, q)`. About a coordinate axis
    /// e_k this mixes two columns of P (12 products); otherwise Rodrigues' terms (18 + 18).
    #[inline(always)]
    pub(crate) fn joint_rotation(&self, i: usize, q: f64) -> Matrix3<f64> {
        self.joint_and_world_rotation(i, q, None).0
    }

    /// `(P·Rot(axis, q), W_λ·P·Rot(axis, q))` for the parent's world rotation `W_λ` (`None` at
    /// the base, where both are the same). With a signed-permutation P (see
    /// [`crate::structure::SignedPermutation`]) and a coordinate axis, `W_λ P` is a signed
    /// column permutation of `W_λ` and the world rotation costs 12 products instead of 27.
    #[inline(always)]
    pub(crate) fn joint_and_world_rotation(
        &self,
        i: usize,
        q: f64,
        parent: Option<&Matrix3<f64>>,
    ) -> (Matrix3<f64>, Matrix3<f64>) {
        let joint = &self.joints[i];
        let p = &joint.placement.rot;
        let perm = self.structure.placement_perms[i];
        if joint.kind == JointKind::Prismatic {
            let world = match (parent, perm) {
                (None, _) => *p,
                (Some(w), Some(perm)) => perm.right_of(w),
                (Some(w), None) => w * p,
            };
            return (*p, world);
        }
        let (s, c) = crate::trig::sin_cos(q);
        match self.structure.axis_kinds[i] {
            AxisKind::Coordinate { k, sign } => {
                let s = sign * s;
                let local = rotate_columns(p, k, s, c);
                let world = match (parent, perm) {
                    (None, _) => local,
                    (Some(w), Some(perm)) => rotate_columns(&perm.right_of(w), k, s, c),
                    (Some(w), None) => w * local,
                };
                (local, world)
            }
            AxisKind::General => {
                let t = &self.rotation_terms[i];
                let local = p + t.pk * s + t.pk2 * (1.0 - c);
                (local, parent.map_or(local, |w| w * local))
            }
        }
    }

    /// Motion subspace of joint `i` in the coordinates of a frame `x = frame_X_body`
    /// (e.g. the world): `x · S_i`, without the products by the zero half of S.
    #[inline(always)]
    pub(crate) fn subspace_in(&self, i: usize, x: &Transform) -> Motion {
        let joint = &self.joints[i];
        let axis = match self.structure.axis_kinds[i] {
            AxisKind::Coordinate { k, sign } => x.rot.fixed_view::<3, 1>(0, k) * sign,
            AxisKind::General => x.rot * joint.axis,
        };
        match joint.kind {
            JointKind::Revolute => Motion::new(axis, x.trans.cross(&axis)),
            JointKind::Prismatic => Motion::new(Vector3::zeros(), axis),
        }
    }

    /// Translation part of [`Model::joint_transform`].
    #[inline(always)]
    pub(crate) fn joint_translation(&self, i: usize, q: f64) -> Vector3<f64> {
        let joint = &self.joints[i];
        match joint.kind {
            JointKind::Revolute => joint.placement.trans,
            JointKind::Prismatic => joint.placement.trans + joint.placement.rot * (joint.axis * q),
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    /// Name of the fixed base link.
    pub fn base_name(&self) -> &str {
        &self.base_name
    }
    /// Number of degrees of freedom n (= number of bodies).
    #[inline]
    pub fn nv(&self) -> usize {
        self.joints.len()
    }
    #[inline]
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    #[inline]
    pub fn joint(&self, i: usize) -> &Joint {
        &self.joints[i]
    }
    /// Spatial inertia of body `i` in its own frame.
    #[inline]
    pub fn inertia(&self, i: usize) -> &Inertia {
        &self.inertias[i]
    }
    pub fn inertias(&self) -> &[Inertia] {
        &self.inertias
    }
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    #[inline]
    pub fn frame(&self, id: usize) -> &Frame {
        &self.frames[id]
    }
    /// Gravity acceleration vector in world coordinates (m/s²).
    #[inline]
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }
    pub fn children(&self, i: usize) -> &[usize] {
        &self.children[i]
    }
    /// `[i, parent(i), …]` up to the body attached to the base.
    #[inline]
    pub fn ancestors(&self, i: usize) -> &[usize] {
        &self.ancestors[i]
    }
    /// Per-joint constants of the planar fast path, `None` unless the model is planar.
    #[inline]
    pub(crate) fn planar_joints(&self) -> Option<&[PlanarJoint]> {
        self.structure.planar.as_deref()
    }

    /// Whether the planar fast path applies (every joint revolute about ±z, every placement
    /// rotated about z only; `planar.rs`): then the regressors have only the columns
    /// [`crate::regressor::PLANAR_PARAMETERS`] of each body, and
    /// [`crate::regressor::planar_slotine_li_regressor_from_kinematics`] computes just those.
    pub fn is_planar(&self) -> bool {
        self.structure.planar.is_some()
    }

    /// Number of joints whose placement takes the signed-permutation path.
    #[cfg(test)]
    pub(crate) fn placement_permutations(&self) -> usize {
        self.structure.placement_perms.iter().flatten().count()
    }

    /// The same model with every fast path off (general joint rotations, no planar path), to
    /// test the fast paths against the general code (here and in the crates built on it).
    pub fn without_fast_paths(mut self) -> Self {
        self.structure = self.structure.general();
        self
    }

    /// Every body's parent is the previous body (an unbranched chain from the base).
    #[inline]
    pub(crate) fn is_chain(&self) -> bool {
        self.structure.is_chain
    }

    pub fn drives(&self) -> &[Drive] {
        &self.drives
    }
    pub fn has_drives(&self) -> bool {
        !self.drives.is_empty()
    }
    /// Reflected rotor inertia J_m,i / r_i² per joint, eq. (7).
    #[inline]
    pub fn armature(&self) -> &[f64] {
        &self.armature
    }
    /// Reflected rotor damping B_m,i / r_i² per joint, eq. (7).
    #[inline]
    pub fn rotor_damping(&self) -> &[f64] {
        &self.rotor_damping
    }

    pub fn joint_names(&self) -> impl Iterator<Item = &str> {
        self.joints.iter().map(|j| j.name.as_str())
    }
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
    pub fn frame_index(&self, name: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == name)
    }
    /// Total number of inertial parameters, 10 per body.
    pub fn num_inertial_parameters(&self) -> usize {
        PARAMS_PER_BODY * self.nv()
    }

    /// The same model with another gravity vector (world coordinates, m/s²).
    pub fn with_gravity(mut self, g: Vector3<f64>) -> Self {
        self.gravity = g;
        self
    }

    /// The same model with body inertias replaced (e.g. a nominal model with wrong parameters).
    pub fn with_inertias(mut self, inertias: Vec<Inertia>) -> Result<Self, ModelError> {
        if inertias.len() != self.nv() {
            return Err(ModelError::NotFinite {
                what: format!(
                    "inertia list of length {} for {} bodies",
                    inertias.len(),
                    self.nv()
                ),
            });
        }
        self.inertias = inertias;
        Ok(self)
    }

    /// Attaches one drive per joint, in joint order, validating every field.
    pub fn with_drives(mut self, drives: Vec<Drive>) -> Result<Self, ModelError> {
        if drives.len() != self.nv() {
            return Err(ModelError::DriveCount {
                expected: self.nv(),
                got: drives.len(),
            });
        }
        for (j, d) in self.joints.iter().zip(&drives) {
            if let Err((field, value)) = d.validate() {
                return Err(ModelError::BadDrive {
                    joint: j.name.clone(),
                    field,
                    value,
                });
            }
        }
        self.armature = drives.iter().map(Drive::reflected_inertia).collect();
        self.rotor_damping = drives.iter().map(Drive::reflected_damping).collect();
        self.drives = drives;
        Ok(self)
    }
}
