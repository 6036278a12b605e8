//! The electrically driven arm in contact with a static environment: the right-hand side of
//! eqs. (1)–(3), i.e. eq. (6) `ż = f(z) + b v − b φ(t)`.
//!
//! For joint i with drive i (R, L, K_b, K_m, J_m, B_m, r):
//!
//! ```text
//! L İ_a = v_applied − R I_a − K_b r⁻¹ q̇ − φ(t)                                   (3)
//! (D(q) + J_m/r²) q̈ + C(q, q̇) q̇ + G(q) = K_m r⁻¹ I_a − B_m r⁻² q̇
//!                                         − b q̇ − f_c tanh(q̇/v_ε) + Jᵀ w_tool      (1)+(2)
//! ```
//!
//! The second line is eq. (7) divided by r (eq. (2) solved for τ_r and inserted into eq. (1)).
//! `b` and `f_c` are the URDF `<dynamics damping friction>` of the joint, used only when enabled
//! in [`PlantOptions`] (Coulomb friction regularised with `tanh`, width `v_ε`). The contact
//! term: `w_tool = [torque; force]` is the wrench the environment exerts **on** the tool, torque
//! about the tool frame's origin, and `J` the tool frame's world-aligned Jacobian (rows angular
//! then linear), so `Jᵀ w_tool = −Jᵀ F_e` with eq. (1)'s `F_e` the force on the environment.
//!
//! # Evaluation
//!
//! One derivative evaluation is: one forward-kinematics sweep for the world placements only
//! ([`mrimp_dynamics::kinematics::world_placements`]); the contact
//! at the tool pose from those placements; the torque `K_m r⁻¹ I_a − B_m r⁻² q̇ + Jᵀ w_tool`;
//! and the articulated-body algorithm on the same placements
//! ([`mrimp_dynamics::aba::forward_dynamics_from_kinematics`], world coordinates, `J_m/r²`
//! added to each joint's pivot d_i, eq. (7)), which takes the bias `C q̇ + G` into its
//! recursion and returns q̈ without forming D(q). On the Panda this is about 7 100 instructions
//! against 9 500 for the RNEA bias + CRBA D(q) + Cholesky solve it replaced (one kinematics
//! sweep either way, but no n×n matrix, no factorisation); the two agree to rounding (tested on
//! random trees, `tests/plant.rs`, and on the shipped arms, `tests/robots_physics.rs`).
//!
//! A planar model (every joint about ±z, like the paper's arm) takes one fused pass instead,
//! [`mrimp_dynamics::planar_pass::bias_and_inertia`]: classical Newton–Euler in world axes
//! relative to the joint origins gives `C q̇ + G` and `D + diag(J_m/r²)` together with one
//! `sin_cos` per joint, and the tool point, its velocity and `Jᵀ w_tool` come from the same
//! pass's world placements (about half the instructions of the former general path, RNEA +
//! CRBA + Cholesky, on the two-link arm; tested against the general path on random planar
//! trees, contact and link contacts included). World placements in [`Data::world_x_body`] are
//! written only when link contacts read them.
//!
//! A planar **chain** of up to seven joints (the paper's arm) takes that pass with its joint
//! count a constant, dispatched once per evaluation (`Plant::mechanics_chain` with
//! [`mrimp_dynamics::planar_pass::bias_and_inertia_chain`]): body i's parent is i − 1, so the
//! loops unroll with constant indices, the forward sweep keeps each body's state in registers
//! and stores only the placements, and the torque and the Cholesky solve run on arrays. The
//! arithmetic is the run-time-length pass's in the same order, so the results are the same
//! bits (tested on random chains of 1–7 joints): on the two-link wall scenario 650 instead
//! of 945 instructions per evaluation. Eq. (3) (`Plant::electrical`) is likewise inlined
//! with a constant joint count for every arm of 1–7 joints.
//!
//! When that chain carries a point tool at its frame's origin against half-spaces only and
//! has no link shapes (the paper's arm at the wall), its evaluations run in locals: the
//! pass hands the placements back instead of storing them in [`Data`], the contact (for a
//! point tool without the zero ball offset and the zero moment arm), `Jᵀ w_tool`, the
//! torque and the solve for q̈ of eqs. (1)–(2) with (7) stay in registers, and the
//! workspace is written once at the end (`Plant::exact_chain_local`, the tick's and each
//! substep's first evaluation) or not at all (`Plant::near_stage_chain`, RK4 stages 1–3
//! with the armature drive of eq. (3) held, which give only the stage slope). The same
//! operations in the same order, so the same bits (tested against the workspace path).
//!
//! The contact query ([`Environment::wrench`]) runs only when the tool ball may touch a shape:
//! each shape has a conservative distance bound precomputed in world coordinates (exact for a
//! half-space and a capsule, the bounding ball for a box), and when every bound exceeds the
//! tool radius by 1 nm the contact is zero without a query. An environment of half-spaces only
//! (the paper's wall) is evaluated in closed form instead (`plane_wrench`). The tool Jacobian
//! is computed only in contact (for `Jᵀ w_tool`), or whenever a law has damping (for the tool
//! velocity).
//!
//! `v_applied` is the commanded voltage clipped to `±u_max` ([`Plant::clip_voltages`]).

use mrimp_contact::{
    ContactError, ContactLaw, ContactSummary, EnvGeometry, Environment, ToolShape, Wrench,
};
use mrimp_dynamics::aba::forward_dynamics_from_kinematics;
use mrimp_dynamics::energy::mechanical_energy;
use mrimp_dynamics::jacobian::frame_jacobian_from_kinematics;
use mrimp_dynamics::kinematics::{forward_kinematics, frame_placement, world_placements};
use mrimp_dynamics::planar_pass;
use mrimp_dynamics::{Data, JointKind, Model, Transform};
use nalgebra::{
    Isometry3, Matrix3, Matrix6xX, Point3, Rotation3, Translation3, UnitQuaternion, Vector3,
};

use crate::bounds::{cholesky_solve, cholesky_solve_fixed, ShapeBound, BOUND_MARGIN};
use crate::disturbance::Disturbance;
use crate::error::SimError;
use crate::link_contact::{LinkContacts, LinkWorkspace};
use crate::state::PlantState;

/// Optional terms of the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantOptions {
    /// Add the URDF joint damping `−b q̇` (default `false`; the paper has none).
    pub joint_damping: bool,
    /// Add the URDF Coulomb friction `−f_c tanh(q̇/v_ε)` (default `false`).
    pub joint_friction: bool,
    /// Regularisation velocity `v_ε` of the Coulomb friction (rad/s or m/s), default 1e-3.
    /// It adds a stiff rate `f_c/(v_ε m)` near `q̇ = 0`, which the pre-run check includes.
    pub friction_velocity: f64,
}

impl Default for PlantOptions {
    fn default() -> Self {
        Self {
            joint_damping: false,
            joint_friction: false,
            friction_velocity: 1e-3,
        }
    }
}

/// Per-joint constants of eq. (3) and the link side of eq. (7), precomputed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct DriveTerms {
    pub inv_inductance: f64,
    pub resistance: f64,
    pub inductance: f64,
    /// K_b / r (V per link rad/s).
    pub emf_per_speed: f64,
    /// K_m / r (link N·m per A).
    pub torque_per_amp: f64,
    /// B_m / r² (+ URDF damping when enabled) (N·m·s/rad).
    pub damping: f64,
    /// URDF Coulomb friction when enabled, else 0 (N·m).
    pub friction: f64,
    /// u_max (V).
    pub voltage_limit: f64,
}

/// The contact state at one plant state, world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSample {
    /// World position of the tool point (the origin of the tool shape's offset frame; the tool
    /// frame's origin for the default point tool) (m).
    pub tool_position: Vector3<f64>,
    /// World velocity of the tool point (m/s).
    pub tool_velocity: Vector3<f64>,
    /// Total wrench of the environment **on** the tool, torque about the tool frame's origin.
    pub wrench_on_tool: Wrench,
    /// Number of shapes in contact.
    pub count: usize,
    /// Deepest penetration (m), 0 without contact.
    pub max_depth: f64,
}

impl ContactSample {
    /// Eq. (1)/(80)'s F_e: the force the tool exerts **on** the environment (N),
    /// `= −wrench_on_tool.force`. This is what [`mrimp_control::Measurement::contact_force`]
    /// carries.
    #[inline]
    pub fn force_on_environment(&self) -> Vector3<f64> {
        -self.wrench_on_tool.force
    }

    /// Whether any shape is penetrated.
    #[inline]
    pub fn in_contact(&self) -> bool {
        self.count > 0
    }
}

/// The time derivative of a [`PlantState`].
#[derive(Clone, Debug, PartialEq)]
pub struct StateDerivative {
    /// dq/dt = q̇.
    pub qd: Vec<f64>,
    /// q̈.
    pub qdd: Vec<f64>,
    /// İ_a (A/s).
    pub current_rate: Vec<f64>,
}

/// Preallocated scratch space for one [`Plant`]: the dynamics [`Data`], torque buffers and the
/// last contact evaluation. Make it with [`Plant::workspace`] and use it only with that plant.
#[derive(Clone, Debug)]
pub struct Workspace {
    data: Data,
    /// Total joint torque on the right-hand side, then q̈ after the solve.
    tau: Vec<f64>,
    tau_contact: Vec<f64>,
    /// `tau_contact` is known to be all zeros (saves refilling it at every free-space stage).
    tau_contact_zero: bool,
    zeros: Vec<f64>,
    summary: ContactSummary,
    tool_point: Point3<f64>,
    tool_velocity: Vector3<f64>,
    jacobian_valid: bool,
    links: LinkWorkspace,
    /// `D + diag(J_m/r²)` of the last [`Plant::mechanics_chain`], column by column.
    chain_inertia: [f64; MAX_CHAIN * MAX_CHAIN],
    /// World angles with their sines and cosines of the last exact [`Plant::mechanics_chain`],
    /// which the nearby RK4 stage evaluations of [`Plant::mechanics_n`] start from.
    chain_angles: [planar_pass::AngleReference; MAX_CHAIN],
}

impl Workspace {
    /// The dynamics workspace: kinematics and Jacobian of the last evaluation on the general
    /// path (there only the world placements `world_x_body`; `parent_x_body` is written by
    /// [`Plant::evaluate_contact`] alone) and of [`Plant::evaluate_contact`]. A derivative of
    /// a planar plant leaves its placements in the state of [`planar_pass`] instead (in
    /// `world_x_body` only with link contacts) and writes no Jacobian; on a planar chain of up
    /// to seven joints it does not write `tau` and `mass_matrix` either.
    pub fn data(&self) -> &Data {
        &self.data
    }

    /// Joint torques `Jᵀ w_tool` of the last contact evaluation (N·m or N).
    pub fn contact_torque(&self) -> &[f64] {
        &self.tau_contact
    }

    /// Contact summary of the last contact evaluation.
    pub fn contact_summary(&self) -> &ContactSummary {
        &self.summary
    }

    /// Link contacts of the last derivative evaluation (see [`crate::link_contact`]).
    pub fn link_contacts(&self) -> &LinkWorkspace {
        &self.links
    }
}

/// An immutable electrically driven arm (model with drives), its environment, its tool and the
/// per-joint voltage disturbances. All evaluations write into a caller-owned [`Workspace`].
#[derive(Clone, Debug)]
pub struct Plant {
    model: Model,
    environment: Environment,
    tool_frame: usize,
    /// The body the tool frame is fixed to (None: the base) and the frame's origin on it.
    tool_body: Option<usize>,
    tool_translation: Vector3<f64>,
    tool: ToolShape,
    disturbances: Vec<Disturbance>,
    options: PlantOptions,
    terms: Vec<DriveTerms>,
    /// Some contact law has damping, so each stage needs the tool velocity.
    needs_velocity: bool,
    /// The tool point is the tool frame's origin, so the frame rotation is irrelevant.
    point_at_origin: bool,
    /// Moreover the tool is a point (radius 0), for [`point_plane_wrench`].
    point_tool: bool,
    /// Conservative world-frame bounds of the shapes, to skip the contact query when the tool
    /// is certainly clear of every shape.
    bounds: Vec<ShapeBound>,
    /// Collision shapes of links other than the tool (none by default).
    links: LinkContacts,
    /// Every shape as a closed-form half-space, when every shape is one (the paper's wall):
    /// the contact without a parry query per stage.
    planes: Option<Vec<Plane>>,
    /// n for a planar chain of 1 to [`MAX_CHAIN`] joints, whose derivative takes
    /// [`Plant::mechanics_chain`] with n a constant; 0 for every other model.
    chain_len: usize,
    /// For such a chain, its constants in arrays of constant length, so that
    /// [`Plant::mechanics_chain`] reads them without the length and `None` checks of the
    /// model's slices (zeros for every other model).
    chain: planar_pass::ChainConstants<MAX_CHAIN>,
    /// The first `min(n, MAX_CHAIN)` of `terms` (any model, zeros beyond n), likewise for the
    /// chain's evaluations and for eq. (3) in [`Plant::electrical_driven`].
    chain_terms: [DriveTerms; MAX_CHAIN],
    /// Some joint has Coulomb friction (`friction > 0`), so the chain's torque needs the
    /// per-joint friction term; without, its loop skips the test.
    chain_friction: bool,
    /// n when the chain's local evaluations take their plainest form (see
    /// [`plain_chain_len`]), else 0: one test per evaluation instead of one per flag.
    plain_len: usize,
    /// [`Disturbance::held_thresholds`] of the first [`MAX_CHAIN`] joints, for
    /// [`Plant::held_drive`] (any model).
    held: [[f64; 3]; MAX_CHAIN],
}

/// What [`Plant::local_chain_rest_at`] computes: the tool point (the tool frame's origin) and
/// its velocity, the contact summary, `Jᵀ w_tool` and q̈.
#[derive(Clone, Copy, Debug)]
struct LocalChain<const N: usize> {
    origin: Vector3<f64>,
    velocity: Vector3<f64>,
    summary: ContactSummary,
    contact: [f64; N],
    qdd: [f64; N],
}

/// The inputs of [`Plant::local_chain_rest_at`].
type LocalChainArgs<'a, const N: usize> = (
    &'a [Plane],
    planar_pass::ChainPlacements<N>,
    &'a [f64; N],
    &'a [f64; N],
    [f64; N],
    [[f64; N]; N],
    bool,
);

/// The longest planar chain with a derivative of constant size ([`Plant::mechanics_chain`]).
const MAX_CHAIN: usize = 7;

/// A half-space of the environment in world coordinates with its law, for
/// [`plane_wrench`] with a tool ball of a given radius r.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Plane {
    point: Vector3<f64>,
    normal: Vector3<f64>,
    /// `n r`: the offset of the ball's deepest point from its centre, in the distance and (as
    /// `c − n r`, which is `c + n (−r)` to the bit) the contact point. It depends only on the
    /// plane and the tool, so it is computed once instead of at every evaluation.
    deepest_offset: Vector3<f64>,
    law: ContactLaw,
}

impl Plane {
    /// The half-space `id` of `env` in world coordinates, for a tool ball of radius `radius`;
    /// None for another shape.
    fn of(env: &Environment, id: usize, radius: f64) -> Option<Self> {
        let (shape, law) = env.get(id)?;
        let EnvGeometry::HalfSpace { outward_normal } = *shape.geometry() else {
            return None;
        };
        let pose = shape.pose();
        let normal = pose.rotation * outward_normal.into_inner();
        Some(Self {
            point: pose.translation.vector,
            normal,
            deepest_offset: normal * radius,
            law: *law,
        })
    }
}

/// [`Environment::wrench`] for an environment of half-spaces only, in closed form: the same
/// signed distance `n·((c − p₀) − r n)` of the tool ball's deepest point that the general
/// query evaluates, the force `max(0, K_e depth − B_e v·n)·n` at that point and its moment
/// about the tool frame's origin `reference`, written into `out` (r is the radius the planes
/// were made for, [`Plane::of`]). False, with `out` unspecified, when a result may not be
/// finite, so that the general query decides (and reports the error). Writing into the
/// workspace's summary instead of returning one saves building it on the stack and copying.
#[inline(always)]
fn plane_wrench(
    planes: &[Plane],
    center: &Vector3<f64>,
    reference: &Vector3<f64>,
    velocity: &Vector3<f64>,
    out: &mut ContactSummary,
) -> bool {
    let mut force = Vector3::zeros();
    let mut torque = Vector3::zeros();
    let mut count = 0;
    let mut max_depth = 0.0f64;
    for plane in planes {
        let n = &plane.normal;
        let deepest = (center - plane.point) - plane.deepest_offset;
        let depth = -n.dot(&deepest);
        if !depth.is_finite() {
            return false;
        }
        if depth <= 0.0 {
            continue;
        }
        let point = center - plane.deepest_offset;
        let normal_velocity = velocity.dot(n);
        // one test for all four: the sum is finite only if each term is (or, rarely, a
        // finite sum overflows, which only sends the case to the general query)
        if !(normal_velocity + point.x + point.y + point.z).is_finite() {
            return false;
        }
        let magnitude = plane.law.normal_force(depth, -normal_velocity);
        let f = n * magnitude;
        force += f;
        // A point tool at its frame's origin has no arm: its moment is exactly zero.
        let arm = point - reference;
        if arm != Vector3::zeros() {
            torque += arm.cross(&f);
        }
        // depth is finite and positive here: no NaN case for `f64::max` to handle
        if depth > max_depth {
            max_depth = depth;
        }
        count += 1;
    }
    *out = ContactSummary {
        wrench: Wrench {
            force,
            torque,
            reference: Point3::from(*reference),
        },
        count,
        max_depth,
    };
    true
}

/// [`plane_wrench`] for a point tool at the tool frame's origin (`center` is also the
/// moment's reference), with the same results to the bit: the planes were made for radius
/// 0, so each `deepest_offset` is `n·0`, whose components are zeros. Subtracting a zero
/// changes at most the sign of a zero difference, which changes neither a non-zero
/// distance (nor its test when it is zero), nor the finiteness test, and the moment arm
/// `(c − n·0) − c` is a zero vector, so the torque stays exactly zero: the offset, the
/// contact point and the moment are left out.
///
/// One half-space (the paper's wall) takes the loop with its trip count a constant, so that
/// it is straight-line code without the loop's pointer and counter (the same operations).
#[inline(always)]
fn point_plane_wrench(
    planes: &[Plane],
    center: &Vector3<f64>,
    velocity: &Vector3<f64>,
    out: &mut ContactSummary,
) -> bool {
    match planes {
        [plane] => point_plane_wrench_each(std::slice::from_ref(plane), center, velocity, out),
        _ => point_plane_wrench_each(planes, center, velocity, out),
    }
}

/// [`point_plane_wrench`] for any number of planes.
#[inline(always)]
fn point_plane_wrench_each(
    planes: &[Plane],
    center: &Vector3<f64>,
    velocity: &Vector3<f64>,
    out: &mut ContactSummary,
) -> bool {
    let mut force = Vector3::zeros();
    let mut count = 0;
    let mut max_depth = 0.0f64;
    for plane in planes {
        let n = &plane.normal;
        let depth = -n.dot(&(center - plane.point));
        if !depth.is_finite() {
            return false;
        }
        if depth <= 0.0 {
            continue;
        }
        let normal_velocity = velocity.dot(n);
        if !(normal_velocity + center.x + center.y + center.z).is_finite() {
            return false;
        }
        let magnitude = plane.law.normal_force(depth, -normal_velocity);
        force += n * magnitude;
        if depth > max_depth {
            max_depth = depth;
        }
        count += 1;
    }
    *out = ContactSummary {
        wrench: Wrench {
            force,
            torque: Vector3::zeros(),
            reference: Point3::from(*center),
        },
        count,
        max_depth,
    };
    true
}

impl Plant {
    /// A plant from a model **with drives** (one per joint), an environment, the index of the
    /// tool frame in `model.frames()`, the tool shape on it, and one disturbance per joint
    /// (or an empty vector for none).
    pub fn new(
        model: Model,
        environment: Environment,
        tool_frame: usize,
        tool: ToolShape,
        disturbances: Vec<Disturbance>,
    ) -> Result<Self, SimError> {
        let n = model.nv();
        if !model.has_drives() {
            return Err(SimError::setup(format!(
                "model '{}' has no drives: the electrically driven plant needs a motor per joint",
                model.name()
            )));
        }
        if tool_frame >= model.frames().len() {
            return Err(SimError::setup(format!(
                "tool frame index {tool_frame} is out of range: model '{}' has {} frames",
                model.name(),
                model.frames().len()
            )));
        }
        let disturbances = if disturbances.is_empty() {
            vec![Disturbance::None; n]
        } else {
            disturbances
        };
        if disturbances.len() != n {
            return Err(SimError::setup(format!(
                "{} disturbances given for {n} joints",
                disturbances.len()
            )));
        }
        for (joint, d) in model.joints().iter().zip(&disturbances) {
            d.validate().map_err(|e| {
                SimError::setup(format!("disturbance of joint '{}': {e}", joint.name))
            })?;
        }
        let needs_velocity = (0..environment.len())
            .filter_map(|id| environment.get(id))
            .any(|(_, law)| law.damping() > 0.0);
        let point_at_origin = tool.offset().translation.vector == Vector3::zeros();
        let bounds = (0..environment.len())
            .filter_map(|id| environment.get(id))
            .map(|(shape, _)| ShapeBound::new(shape))
            .collect();
        let planes = (0..environment.len())
            .map(|id| Plane::of(&environment, id, tool.radius()))
            .collect::<Option<Vec<_>>>();
        let point_tool = point_at_origin && tool.radius() == 0.0;
        let options = PlantOptions::default();
        let terms = drive_terms(&model, &options);
        let tool_body = model.frame(tool_frame).body;
        let tool_translation = model.frame(tool_frame).placement.trans;
        let chain = planar_pass::ChainConstants::new(&model).unwrap_or_default();
        let (chain_terms, chain_friction) = chain_terms(&terms);
        // no link shapes yet
        let plain_len = plain_chain_len(
            chain.len(),
            planes.is_some(),
            tool_body,
            point_tool,
            needs_velocity,
            chain_friction,
        );
        let mut held = [Disturbance::None.held_thresholds(); MAX_CHAIN];
        for (h, d) in held.iter_mut().zip(&disturbances) {
            *h = d.held_thresholds();
        }
        Ok(Self {
            held,
            planes,
            chain_len: chain.len(),
            chain,
            chain_terms,
            chain_friction,
            plain_len,
            tool_body,
            tool_translation,
            model,
            environment,
            tool_frame,
            tool,
            disturbances,
            options,
            terms,
            needs_velocity,
            point_at_origin,
            point_tool,
            bounds,
            links: LinkContacts::none(),
        })
    }

    /// The same plant with contact on links ([`crate::link_contact`]): every shape is tested
    /// against the environment at each evaluation and its force enters `τ` through the body's
    /// point Jacobian. Not part of the measured contact force.
    pub fn with_link_contacts(mut self, mut links: LinkContacts) -> Result<Self, SimError> {
        links.check(&self.model, &self.environment)?;
        self.links = links;
        self.refresh_chain_terms();
        Ok(self)
    }

    /// The link shapes (empty unless [`Plant::with_link_contacts`]).
    pub fn link_contacts(&self) -> &LinkContacts {
        &self.links
    }

    /// The same plant with other [`PlantOptions`].
    pub fn with_options(mut self, options: PlantOptions) -> Result<Self, SimError> {
        if !(options.friction_velocity.is_finite() && options.friction_velocity > 0.0) {
            return Err(SimError::setup(format!(
                "friction_velocity = {} must be finite and > 0",
                options.friction_velocity
            )));
        }
        self.terms = drive_terms(&self.model, &options);
        self.options = options;
        self.refresh_chain_terms();
        Ok(self)
    }

    /// Number of joints n.
    #[inline]
    pub fn num_joints(&self) -> usize {
        self.model.nv()
    }
    pub fn model(&self) -> &Model {
        &self.model
    }
    pub fn environment(&self) -> &Environment {
        &self.environment
    }
    /// Index of the tool frame in `model().frames()`.
    pub fn tool_frame(&self) -> usize {
        self.tool_frame
    }
    pub fn tool(&self) -> &ToolShape {
        &self.tool
    }
    pub fn disturbances(&self) -> &[Disturbance] {
        &self.disturbances
    }
    pub fn options(&self) -> &PlantOptions {
        &self.options
    }
    /// `chain_terms`, `chain_friction` and `plain_len` from `terms` and `links` (after any
    /// change to them).
    fn refresh_chain_terms(&mut self) {
        (self.chain_terms, self.chain_friction) = chain_terms(&self.terms);
        self.plain_len = plain_chain_len(
            self.chain_len,
            self.planes.is_some() && self.links.is_empty(),
            self.tool_body,
            self.point_tool,
            self.needs_velocity,
            self.chain_friction,
        );
    }

    pub(crate) fn terms(&self) -> &[DriveTerms] {
        &self.terms
    }

    /// A fresh workspace for this plant (allocates; reuse it).
    pub fn workspace(&self) -> Workspace {
        let n = self.num_joints();
        Workspace {
            data: Data::new(&self.model),
            tau: vec![0.0; n],
            tau_contact: vec![0.0; n],
            tau_contact_zero: true,
            zeros: vec![0.0; n],
            summary: ContactSummary {
                wrench: Wrench::zero(Point3::origin()),
                count: 0,
                max_depth: 0.0,
            },
            tool_point: Point3::origin(),
            tool_velocity: Vector3::zeros(),
            jacobian_valid: false,
            links: self.links.workspace(n),
            chain_inertia: [0.0; MAX_CHAIN * MAX_CHAIN],
            chain_angles: [planar_pass::AngleReference::default(); MAX_CHAIN],
        }
    }

    /// Supply limit: `applied_i = clamp(commanded_i, −u_max,i, u_max,i)`. NaN stays NaN.
    #[inline]
    pub fn clip_voltages(&self, commanded: &[f64], applied: &mut [f64]) {
        for ((a, &c), d) in applied.iter_mut().zip(commanded).zip(&self.terms) {
            *a = c.clamp(-d.voltage_limit, d.voltage_limit);
        }
    }

    /// φ(t) per joint into `out` (V).
    #[inline]
    pub fn disturbance_values(&self, t: f64, out: &mut [f64]) {
        for (o, d) in out.iter_mut().zip(&self.disturbances) {
            *o = d.value(t);
        }
    }

    /// Mechanical energy `½ q̇ᵀ(D + J_m/r²)q̇ + potential` (J) at (q, q̇).
    pub fn mechanical_energy(&self, ws: &mut Workspace, q: &[f64], qd: &[f64]) -> f64 {
        mechanical_energy(&self.model, &mut ws.data, q, qd)
    }

    /// Tool pose, tool velocity and the contact wrench at (q, q̇) (also leaves `Jᵀ w_tool` in
    /// the workspace, see [`Workspace::contact_torque`]).
    pub fn evaluate_contact(
        &self,
        ws: &mut Workspace,
        q: &[f64],
        qd: &[f64],
    ) -> Result<ContactSample, ContactError> {
        forward_kinematics(&self.model, &mut ws.data, q);
        self.contact_from_kinematics(ws, qd, true)?;
        Ok(self.sample_from_workspace(ws))
    }

    /// `dz = f(z) + b(v − φ(t))` for the flat state `z = [q, q̇, I_a]` (length 3n) and the
    /// **applied** (already clipped) voltages, φ taken as [`Disturbance::value`] (the right
    /// limit at a step; the simulator uses the left limit at the last RK stage). Does not
    /// allocate. A non-finite `z` gives a NaN `dz` (no contact query), so that the caller's
    /// finiteness check names the quantity.
    pub fn derivative_into(
        &self,
        ws: &mut Workspace,
        t: f64,
        z: &[f64],
        applied_voltage: &[f64],
        dz: &mut [f64],
    ) -> Result<(), ContactError> {
        if !z.iter().all(|x| x.is_finite()) {
            dz.fill(f64::NAN);
            return Ok(());
        }
        self.stage(ws, t, false, z, applied_voltage, dz)
    }

    /// [`Plant::derivative_into`] on a [`PlantState`] (allocates the result; for tests and
    /// one-off evaluations).
    pub fn derivative(
        &self,
        ws: &mut Workspace,
        t: f64,
        state: &PlantState,
        applied_voltage: &[f64],
    ) -> Result<StateDerivative, ContactError> {
        let n = self.num_joints();
        let mut z = vec![0.0; 3 * n];
        state.write_flat(&mut z);
        let mut dz = vec![0.0; 3 * n];
        self.derivative_into(ws, t, &z, applied_voltage, &mut dz)?;
        Ok(StateDerivative {
            qd: dz[..n].to_vec(),
            qdd: dz[n..2 * n].to_vec(),
            current_rate: dz[2 * n..].to_vec(),
        })
    }

    /// Contact for the kinematics already in the workspace: writes the summary, the tool point
    /// (and its velocity when a law needs it or `full`) and `Jᵀ w_tool` into the workspace.
    fn contact_from_kinematics(
        &self,
        ws: &mut Workspace,
        qd: &[f64],
        full: bool,
    ) -> Result<(), ContactError> {
        let model = &self.model;
        let frame_pose = if self.point_at_origin {
            // only the origin matters (see `isometry`): skip the frame's rotation product
            tool_origin(model, &ws.data, self.tool_frame)
        } else {
            frame_placement(model, &ws.data, self.tool_frame)
        };
        let offset = &self.tool.offset().translation.vector;
        let center = if self.point_at_origin {
            frame_pose.trans
        } else {
            frame_pose.trans + frame_pose.rot * offset
        };
        ws.tool_point = Point3::from(center);
        ws.tau_contact_zero = false;
        // Quick exit when the tool ball is clear of every shape's conservative bound.
        let radius = self.tool.radius();
        let clear = self
            .bounds
            .iter()
            .all(|b| b.distance_bound(&center) - radius > BOUND_MARGIN);
        ws.jacobian_valid = false;
        if full || (self.needs_velocity && !clear) {
            frame_jacobian_from_kinematics(model, &mut ws.data, self.tool_frame);
            ws.jacobian_valid = true;
            ws.tool_velocity = point_velocity(&ws.data.jacobian, qd, &(center - frame_pose.trans));
        } else {
            ws.tool_velocity = Vector3::zeros();
        }
        if clear {
            ws.summary = ContactSummary {
                wrench: Wrench::zero(Point3::from(frame_pose.trans)),
                count: 0,
                max_depth: 0.0,
            };
            ws.tau_contact.fill(0.0);
            return Ok(());
        }
        let closed_form = match &self.planes {
            Some(planes) => plane_wrench(
                planes,
                &center,
                &frame_pose.trans,
                &ws.tool_velocity,
                &mut ws.summary,
            ),
            None => false,
        };
        let closed_form_point = closed_form && self.point_at_origin && radius == 0.0;
        if !closed_form {
            let iso = self.isometry(&frame_pose);
            ws.summary = self
                .environment
                .wrench(&self.tool, &iso, &ws.tool_velocity)?;
        }
        if ws.summary.count == 0 {
            ws.tau_contact.fill(0.0);
            return Ok(());
        }
        if !ws.jacobian_valid && closed_form_point {
            // A point tool at the frame origin: every force acts at the origin, so the torque
            // is exactly zero and Jᵀ w_tool needs only the linear rows of J.
            linear_rows_transpose_times(
                model,
                &ws.data,
                self.tool_frame,
                &frame_pose.trans,
                &ws.summary.wrench.force,
                &mut ws.tau_contact,
            );
            return Ok(());
        }
        if !ws.jacobian_valid {
            frame_jacobian_from_kinematics(model, &mut ws.data, self.tool_frame);
            ws.jacobian_valid = true;
        }
        let w = &ws.summary.wrench;
        let j = &ws.data.jacobian;
        for (c, tau) in ws.tau_contact.iter_mut().enumerate() {
            let col = j.column(c);
            *tau = col[0] * w.torque.x
                + col[1] * w.torque.y
                + col[2] * w.torque.z
                + col[3] * w.force.x
                + col[4] * w.force.y
                + col[5] * w.force.z;
        }
        Ok(())
    }

    /// [`Plant::contact_from_kinematics`] for the state of [`planar_pass::bias_and_inertia`]:
    /// the same tool point, wrench and `Jᵀ w_tool`, from the pass's world placements (the
    /// tool velocity, when a law or `full` may need it, is a short sum over the tool's
    /// ancestors there). An environment of half-spaces takes [`plane_wrench`] directly: it is
    /// exact, so the bounds' quick exit would only repeat its distance; anything else goes to
    /// [`Plant::planar_general_wrench`], kept out of line so that this hot path stays small.
    ///
    /// `N`: after [`planar_pass::bias_and_inertia_chain`] on a chain of `N` joints, the tool
    /// velocity and `Jᵀ w_tool` by the pass's unrolled chain versions (the same bits); 0 for
    /// any planar model after [`planar_pass::bias_and_inertia`]. Inlined into each caller, so
    /// that the tool point and `Jᵀ w_tool` stay in registers for the torque that reads them.
    #[inline(always)]
    fn planar_contact<const N: usize>(
        &self,
        ws: &mut Workspace,
        qd: &[f64],
        full: bool,
    ) -> Result<(), ContactError> {
        let model = &self.model;
        let data = &ws.data;
        let (origin, center) = if self.point_at_origin {
            let o = match self.tool_body {
                Some(b) if N == 0 => {
                    planar_pass::body_point(model, data, b, &self.tool_translation)
                }
                Some(b) => self.chain.body_point(data, b, &self.tool_translation),
                None => self.tool_translation,
            };
            (o, o)
        } else {
            let x = planar_pass::frame_placement(model, data, self.tool_frame);
            (
                x.trans,
                x.trans + x.rot * self.tool.offset().translation.vector,
            )
        };
        ws.tool_point = Point3::from(center);
        ws.jacobian_valid = false;
        ws.tool_velocity = match self.tool_body {
            Some(b) if full || self.needs_velocity => {
                if N == 0 {
                    planar_pass::point_velocity(model, data, qd, b, &center)
                } else {
                    let qd = qd.first_chunk::<N>().expect("N joints");
                    self.chain.point_velocity::<N>(data, qd, b, &center)
                }
            }
            _ => Vector3::zeros(),
        };
        let closed_form = match &self.planes {
            Some(planes) => {
                plane_wrench(planes, &center, &origin, &ws.tool_velocity, &mut ws.summary)
            }
            None => false,
        };
        if !closed_form {
            ws.summary = self.planar_general_wrench(data, &origin, &center, &ws.tool_velocity)?;
        }
        match self.tool_body {
            Some(b) if ws.summary.count > 0 => {
                let w = &ws.summary.wrench;
                if N == 0 {
                    planar_pass::point_jacobian_transpose_times(
                        model,
                        data,
                        b,
                        &origin,
                        &w.torque,
                        &w.force,
                        &mut ws.tau_contact,
                    );
                } else {
                    let out = ws.tau_contact.first_chunk_mut::<N>().expect("N joints");
                    self.chain.point_jacobian_transpose_times::<N>(
                        data, b, &origin, &w.torque, &w.force, out,
                    );
                }
                ws.tau_contact_zero = false;
            }
            _ if ws.tau_contact_zero => {}
            _ => {
                ws.tau_contact.fill(0.0);
                ws.tau_contact_zero = true;
            }
        }
        Ok(())
    }

    /// The tool's contact summary from the general query, after the bounds' quick exit, for
    /// [`Plant::planar_contact`] (tool frame origin `origin`, tool point `center`).
    #[cold]
    #[inline(never)]
    fn planar_general_wrench(
        &self,
        data: &Data,
        origin: &Vector3<f64>,
        center: &Vector3<f64>,
        velocity: &Vector3<f64>,
    ) -> Result<ContactSummary, ContactError> {
        let radius = self.tool.radius();
        let clear = self
            .bounds
            .iter()
            .all(|b| b.distance_bound(center) - radius > BOUND_MARGIN);
        if clear {
            return Ok(ContactSummary {
                wrench: Wrench::zero(Point3::from(*origin)),
                count: 0,
                max_depth: 0.0,
            });
        }
        let x = if self.point_at_origin {
            Transform {
                rot: Matrix3::identity(),
                trans: *origin,
            }
        } else {
            planar_pass::frame_placement(&self.model, data, self.tool_frame)
        };
        self.environment
            .wrench(&self.tool, &self.isometry(&x), velocity)
    }

    /// One derivative evaluation at a finite `z`: [`Plant::mechanics`] then
    /// [`Plant::electrical`]. `left_limit`: evaluate φ as its left limit φ(t⁻) (the last RK
    /// stage of a substep).
    #[inline]
    pub(crate) fn stage(
        &self,
        ws: &mut Workspace,
        t: f64,
        left_limit: bool,
        z: &[f64],
        applied_voltage: &[f64],
        dz: &mut [f64],
    ) -> Result<(), ContactError> {
        self.mechanics(ws, z, false)?;
        self.electrical(ws, t, left_limit, z, applied_voltage, dz);
        Ok(())
    }

    /// The voltage-independent part of the derivative at a finite `z`, eqs. (1)–(2) with (7):
    /// forward kinematics, the contact from those kinematics (`full`: also the tool velocity,
    /// and on the general path the Jacobian, for measurements and records), and the
    /// articulated-body algorithm on the same kinematics for q̈ (bias and `J_m/r²` included);
    /// a planar model gets bias, D + `diag(J_m/r²)` and tool kinematics from one
    /// [`planar_pass::bias_and_inertia`] and a Cholesky solve. Leaves q̈ in the workspace for
    /// [`Plant::electrical`].
    ///
    /// A planar chain of up to [`MAX_CHAIN`] joints is sent, once per evaluation, to
    /// [`Plant::mechanics_chain`] with its joint count a constant (the same arithmetic, so the
    /// same bits); every other model takes [`Plant::mechanics_any`].
    #[inline(always)]
    pub(crate) fn mechanics(
        &self,
        ws: &mut Workspace,
        z: &[f64],
        full: bool,
    ) -> Result<(), ContactError> {
        match self.chain_len {
            1 => self.mechanics_chain::<1>(ws, z, full, false),
            2 => self.mechanics_chain::<2>(ws, z, full, false),
            3 => self.mechanics_chain::<3>(ws, z, full, false),
            4 => self.mechanics_chain::<4>(ws, z, full, false),
            5 => self.mechanics_chain::<5>(ws, z, full, false),
            6 => self.mechanics_chain::<6>(ws, z, full, false),
            7 => self.mechanics_chain::<7>(ws, z, full, false),
            _ => self.mechanics_any(ws, z, full),
        }
    }

    /// [`Plant::mechanics`] for a plant of `N` joints (0: any), for a caller that knows `N`
    /// (the simulator's substep): a planar chain of `N` joints goes to
    /// [`Plant::mechanics_chain`] without the dispatch on the length, anything else to
    /// [`Plant::mechanics`].
    ///
    /// `near`: `z` is an RK4 stage point near the last state that took the exact evaluation
    /// (the substep's start), whose joint sines and cosines a planar chain then starts from
    /// ([`planar_pass::bias_and_inertia_chain_near`]; the same results but for the last bits).
    /// Other models ignore it.
    #[inline(always)]
    pub(crate) fn mechanics_n<const N: usize>(
        &self,
        ws: &mut Workspace,
        z: &[f64],
        full: bool,
        near: bool,
    ) -> Result<(), ContactError> {
        if N != 0 && self.chain_len == N {
            self.mechanics_chain::<N>(ws, z, full, near)
        } else {
            self.mechanics(ws, z, full)
        }
    }

    /// [`Plant::mechanics`] for a planar chain of exactly `N` joints: the pass
    /// [`planar_pass::bias_and_inertia_chain`] (as [`planar_pass::ChainConstants::pass_near`]
    /// on the constants copied at construction), the torque and the Cholesky solve on arrays of
    /// constant length (unrolled, no index checks, bias and D never stored in `data`), the
    /// contact as on the run-time-length path. The same arithmetic in the same order as
    /// [`Plant::mechanics_any`], so the same bits (tested).
    ///
    /// `near = false` also records the joints' world angles with their sines and cosines in
    /// the workspace; `near = true` starts from those instead of evaluating `sin_cos`, see
    /// [`Plant::mechanics_n`] (tested against the exact evaluation to 1e-13).
    #[inline(never)]
    fn mechanics_chain<const N: usize>(
        &self,
        ws: &mut Workspace,
        z: &[f64],
        full: bool,
        near: bool,
    ) -> Result<(), ContactError> {
        // one length test, from which the compiler knows that the three chunks exist
        assert!(z.len() >= 3 * N, "z has 3n entries");
        let (q, rest) = z.split_first_chunk::<N>().expect("z has 3n entries");
        let (qd, rest) = rest.split_first_chunk::<N>().expect("z has 3n entries");
        let current = rest.first_chunk::<N>().expect("z has 3n entries");
        if !near {
            if let Some(planes) = self.local_chain_planes::<N>() {
                if self.exact_chain_local::<N>(ws, planes, (q, qd, current), full) {
                    return Ok(());
                }
            }
        }
        // C q̇ + G into `ws.tau` (overwritten by q̈ below) and D + J_m/r² into the workspace,
        // not into locals: stores into the workspace cannot be sunk past the contact's error
        // return, so the backward sweep runs here and the ~20 per-body values of the forward
        // sweep are not kept in spills across the contact (≈ 20 instructions per evaluation
        // on the two-link arm).
        let bias = ws.tau.first_chunk_mut::<N>().expect("n entries");
        let d: &mut [[f64; N]; N] = ws.chain_inertia[..N * N]
            .as_chunks_mut::<N>()
            .0
            .try_into()
            .expect("N columns");
        let angles = ws
            .chain_angles
            .first_chunk_mut::<N>()
            .expect("N ≤ MAX_CHAIN");
        // `chain_len == N`, so `chain` holds the constants of this chain of N joints
        self.chain
            .pass_near(&mut ws.data, q, qd, bias, d, angles, near);
        self.planar_contact::<N>(ws, qd, full)?;
        if !self.links.is_empty() {
            // link contacts read the general kinematics fields
            planar_pass::write_world_placements(&self.model, &mut ws.data);
        }
        let contact = ws.tau_contact.first_chunk::<N>().expect("n entries");
        let bias = ws.tau.first_chunk::<N>().expect("n entries");
        let mut tau = self.chain_torque(current, qd, contact, bias, true);
        // Contact on other links (crate::link_contact): τ += Σ J_pᵀ F; nothing without shapes.
        self.links.add_torques(
            &self.model,
            &self.environment,
            &ws.data,
            qd,
            &mut ws.links,
            &mut tau,
        )?;
        // D(q) + diag(J_m/r²) (eq. (7)) factored in place
        let d: &mut [[f64; N]; N] = ws.chain_inertia[..N * N]
            .as_chunks_mut::<N>()
            .0
            .try_into()
            .expect("N columns");
        cholesky_solve_fixed(d, &mut tau);
        ws.tau[..N].copy_from_slice(&tau);
        Ok(())
    }

    /// [`Plant::mechanics`] for any model: the planar pass of run-time length, or the general
    /// path (world placements, contact, articulated-body algorithm).
    #[inline(never)]
    fn mechanics_any(&self, ws: &mut Workspace, z: &[f64], full: bool) -> Result<(), ContactError> {
        let n = self.num_joints();
        let (q, rest) = z.split_at(n);
        let (qd, current) = rest.split_at(n);
        // Planar: C q̇ + G into data.tau and D + diag(J_m/r²) into data.mass_matrix, solved
        // below. General: only the world placements here; the bias enters the
        // articulated-body recursion below instead of being subtracted here.
        let planar = planar_pass::bias_and_inertia(&self.model, &mut ws.data, q, qd);
        if planar {
            self.planar_contact::<0>(ws, qd, full)?;
            if !self.links.is_empty() {
                // link contacts read the general kinematics fields
                planar_pass::write_world_placements(&self.model, &mut ws.data);
            }
        } else {
            world_placements(&self.model, &mut ws.data, q);
            self.contact_from_kinematics(ws, qd, full)?;
        }
        let v_eps = self.options.friction_velocity;
        // every slice cut to n, so that the loop needs no index checks
        let current = &current[..n];
        let (tau, terms) = (&mut ws.tau[..n], &self.terms[..n]);
        let contact = &ws.tau_contact[..n];
        let bias = if planar {
            &ws.data.tau.as_slice()[..n]
        } else {
            &ws.zeros[..n]
        };
        for i in 0..n {
            let d = &terms[i];
            let mut t = d.torque_per_amp * current[i] - d.damping * qd[i] + contact[i] - bias[i];
            if d.friction > 0.0 {
                t -= d.friction * (qd[i] / v_eps).tanh();
            }
            tau[i] = t;
        }
        // Contact on other links (crate::link_contact): τ += Σ J_pᵀ F; nothing without shapes.
        let links = &mut ws.links;
        self.links.add_torques(
            &self.model,
            &self.environment,
            &ws.data,
            qd,
            links,
            &mut ws.tau,
        )?;
        if planar {
            // D(q) + diag(J_m/r²) (eq. (7)), factored in place (rewritten in full next time).
            cholesky_solve(&mut ws.data.mass_matrix, &mut ws.tau);
        } else {
            // (D(q) + diag(J_m/r²)) q̈ = τ − C q̇ − G (eq. (7) on the link side) by the
            // articulated-body algorithm on the placements above: no D, no factorisation.
            let qdd = forward_dynamics_from_kinematics(&self.model, &mut ws.data, qd, &ws.tau);
            ws.tau.copy_from_slice(qdd.as_slice());
        }
        Ok(())
    }

    /// The rest of the derivative, with q̈ from [`Plant::mechanics`] at the same `z`:
    /// `dz = (q̇, q̈, İ_a)` with eq. (3) for İ_a.
    ///
    /// Inlined into each RK stage with the joint count a constant for arms of 1 to
    /// [`MAX_CHAIN`] joints (any model: eq. (3) does not depend on the arm's geometry), so
    /// that the loop unrolls without length checks and the call and its spills go away; the
    /// same arithmetic for every length, so the same bits.
    #[inline(always)]
    pub(crate) fn electrical(
        &self,
        ws: &Workspace,
        t: f64,
        left_limit: bool,
        z: &[f64],
        applied_voltage: &[f64],
        dz: &mut [f64],
    ) {
        let args = (ws, t, left_limit, z, applied_voltage, dz);
        match self.num_joints() {
            1 => self.electrical_n::<1>(args),
            2 => self.electrical_n::<2>(args),
            3 => self.electrical_n::<3>(args),
            4 => self.electrical_n::<4>(args),
            5 => self.electrical_n::<5>(args),
            6 => self.electrical_n::<6>(args),
            7 => self.electrical_n::<7>(args),
            _ => self.electrical_n::<0>(args),
        }
    }

    /// [`Plant::electrical`] with `N` the joint count (0: any, the model's), for a caller
    /// that knows it (the simulator's substep for an arm of `N` joints).
    #[inline(always)]
    #[allow(clippy::type_complexity)]
    pub(crate) fn electrical_n<const N: usize>(
        &self,
        (ws, t, left_limit, z, applied_voltage, dz): (
            &Workspace,
            f64,
            bool,
            &[f64],
            &[f64],
            &mut [f64],
        ),
    ) {
        let n = if N == 0 { self.num_joints() } else { N };
        // every slice cut to n, so that the one loop needs no index checks (and no `memcpy`
        // calls for the few numbers of q̇ and q̈)
        let (qd, current) = (&z[n..2 * n], &z[2 * n..3 * n]);
        let (dq, rest) = dz[..3 * n].split_at_mut(n);
        let (dqd, dcurrent) = rest.split_at_mut(n);
        let (qdd, applied) = (&ws.tau[..n], &applied_voltage[..n]);
        let (terms, disturbances) = (&self.terms[..n], &self.disturbances[..n]);
        for i in 0..n {
            dq[i] = qd[i];
            dqd[i] = qdd[i];
            let phi = if left_limit {
                disturbances[i].value_before(t)
            } else {
                disturbances[i].value(t)
            };
            let d = &terms[i];
            dcurrent[i] = (applied[i] - phi - d.resistance * current[i] - d.emf_per_speed * qd[i])
                * d.inv_inductance;
        }
    }

    /// `v_applied − φ` per joint for an arm of `N ≥ 1` joints (`N ≤ MAX_CHAIN`) when every φ
    /// is constant over the substep `[t0, t1]` ([`Disturbance::constant_over`], the same
    /// values), for [`Plant::electrical_driven`]; None otherwise, and for `N = 0` (any
    /// length), when each stage evaluates φ at its own time.
    #[inline(always)]
    pub(crate) fn held_drive<const N: usize>(
        &self,
        applied: &[f64],
        t0: f64,
        t1: f64,
    ) -> Option<[f64; N]> {
        let (held, applied) = (self.held.first_chunk::<N>()?, applied.first_chunk::<N>()?);
        // also false when either time is NaN
        let nonempty = t1 > t0;
        if N == 0 || !nonempty {
            return None;
        }
        let mut drive = [0.0; N];
        for i in 0..N {
            let [from, value, zero_until] = held[i];
            let phi = if from <= t0 {
                value
            } else if zero_until >= t1 {
                0.0
            } else {
                return None;
            };
            drive[i] = applied[i] - phi;
        }
        Some(drive)
    }

    /// [`Plant::electrical_n`] for an arm of `N ≥ 1` joints with the armature drive
    /// `drive_i = v_applied,i − φ_i` held over the substep (see
    /// [`Disturbance::constant_over`]): eq. (3) as `((drive − R I_a) − K_b r⁻¹ q̇) / L`, the
    /// same operations in the same order as `electrical_n`, so the same bits.
    #[inline(always)]
    pub(crate) fn electrical_driven<const N: usize>(
        &self,
        ws: &Workspace,
        z: &[f64],
        drive: &[f64; N],
        dz: &mut [f64],
    ) {
        let (qd, current) = (&z[N..2 * N], &z[2 * N..3 * N]);
        let (dq, rest) = dz[..3 * N].split_at_mut(N);
        let (dqd, dcurrent) = rest.split_at_mut(N);
        // `chain_terms` are the first N of `terms` (N ≤ MAX_CHAIN): no length check
        let terms = match self.chain_terms.first_chunk::<N>() {
            Some(t) => t.as_slice(),
            None => &self.terms[..N],
        };
        let qdd = &ws.tau[..N];
        for i in 0..N {
            dq[i] = qd[i];
            dqd[i] = qdd[i];
            let d = &terms[i];
            dcurrent[i] =
                (drive[i] - d.resistance * current[i] - d.emf_per_speed * qd[i]) * d.inv_inductance;
        }
    }

    /// One RK4 stage after the first of a substep for a planar chain of `N` joints (state
    /// length `M = 3N`) with the armature drive held over the substep: `dz = (q̇, q̈, İ_a)`
    /// as [`Plant::mechanics_n`] with `near` followed by [`Plant::electrical_driven`] give it
    /// (eqs. (1)–(3) with (7); the same operations in the same order, so the same bits), but
    /// with the pass's placements, the contact, `Jᵀ w_tool`, the torque and q̈ in locals
    /// instead of the workspace: nothing of a stage 1–3 evaluation is read after it but q̈,
    /// so the stores, the reloads and their length checks are saved (the workspace keeps
    /// the last exact evaluation's contact).
    ///
    /// Only for `planes` from [`Plant::local_chain_planes`] (the caller asks once per
    /// substep); false (with `dz` untouched) when the closed form may not be finite, so that
    /// the caller takes the general evaluation, which repeats this one and reports any error.
    #[inline(always)]
    pub(crate) fn near_stage_chain<const N: usize, const M: usize>(
        &self,
        ws: &Workspace,
        planes: &[Plane],
        z: &[f64; M],
        drive: &[f64; N],
        dz: &mut [f64; M],
    ) -> bool {
        // see `Plant::local_chain_rest_at` for the dispatch on the tool body
        if N > 0 && self.plain_len == N {
            self.near_stage_chain_at::<N, M>(Some(N - 1), true, ws, planes, z, drive, dz)
        } else {
            self.near_stage_chain_other::<N, M>(ws, planes, z, drive, dz)
        }
    }

    /// [`Plant::near_stage_chain`] for a chain that is not plain ([`plain_chain_len`]): out
    /// of line, so that the substep inlines one copy of the stage, the wall's. A tool on the
    /// last body (a damped law, friction) still gets its index as a constant here, at the
    /// price of the call; a tool on another body takes the general code.
    #[cold]
    #[inline(never)]
    fn near_stage_chain_other<const N: usize, const M: usize>(
        &self,
        ws: &Workspace,
        planes: &[Plane],
        z: &[f64; M],
        drive: &[f64; N],
        dz: &mut [f64; M],
    ) -> bool {
        if N > 0 && self.tool_body == Some(N - 1) {
            self.near_stage_chain_at::<N, M>(Some(N - 1), false, ws, planes, z, drive, dz)
        } else {
            self.near_stage_chain_at::<N, M>(self.tool_body, false, ws, planes, z, drive, dz)
        }
    }

    /// [`Plant::near_stage_chain`] with the tool on body `tool_body` (`self.tool_body`);
    /// `plain`: `plain_len == N` (see [`plain_chain_len`]).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn near_stage_chain_at<const N: usize, const M: usize>(
        &self,
        tool_body: Option<usize>,
        plain: bool,
        ws: &Workspace,
        planes: &[Plane],
        z: &[f64; M],
        drive: &[f64; N],
        dz: &mut [f64; M],
    ) -> bool {
        const { assert!(M == 3 * N) };
        let (q, rest) = z.split_first_chunk::<N>().expect("3n entries");
        let (qd, rest) = rest.split_first_chunk::<N>().expect("3n entries");
        let current = rest.first_chunk::<N>().expect("3n entries");
        let angles = ws.chain_angles.first_chunk::<N>().expect("N ≤ MAX_CHAIN");
        let mut bias = [0.0; N];
        let mut d = [[0.0; N]; N];
        let placements = self.chain.pass_near_local(q, qd, &mut bias, &mut d, angles);
        let args = (planes, placements, qd, current, bias, d, false);
        let Some(local) = self.local_chain_rest_at(tool_body, plain, args) else {
            return false;
        };
        // eq. (3) as `electrical_driven` (`chain_terms` are the first N of `terms`)
        let terms = &self.chain_terms;
        let (dq, rest) = dz.split_first_chunk_mut::<N>().expect("3n entries");
        let (dqd, rest) = rest.split_first_chunk_mut::<N>().expect("3n entries");
        let dcurrent = rest.first_chunk_mut::<N>().expect("3n entries");
        for i in 0..N {
            dq[i] = qd[i];
            dqd[i] = local.qdd[i];
            let d = &terms[i];
            dcurrent[i] =
                (drive[i] - d.resistance * current[i] - d.emf_per_speed * qd[i]) * d.inv_inductance;
        }
        true
    }

    /// The joint torque of eqs. (1)–(2) with (7) on a planar chain of `N` joints, before the
    /// solve: `K_m r I_a − B q̇ + Jᵀ w_tool − (C q̇ + G)` per joint, then the Coulomb friction
    /// term apart, and only when some joint has friction (the same operations in the same
    /// order per joint, without a test per joint and evaluation on the usual arm without
    /// friction). Shared by [`Plant::mechanics_chain`] and the local chain evaluations;
    /// `may_have_friction` false (a plain chain, [`plain_chain_len`]) skips the flag's test.
    #[inline(always)]
    fn chain_torque<const N: usize>(
        &self,
        current: &[f64; N],
        qd: &[f64; N],
        contact: &[f64; N],
        bias: &[f64; N],
        may_have_friction: bool,
    ) -> [f64; N] {
        let terms = &self.chain_terms;
        let mut tau = [0.0; N];
        for i in 0..N {
            let d = &terms[i];
            tau[i] = d.torque_per_amp * current[i] - d.damping * qd[i] + contact[i] - bias[i];
        }
        if may_have_friction && self.chain_friction {
            let v_eps = self.options.friction_velocity;
            for i in 0..N {
                let d = &terms[i];
                if d.friction > 0.0 {
                    tau[i] -= d.friction * (qd[i] / v_eps).tanh();
                }
            }
        }
        tau
    }

    /// The half-spaces of a plant whose planar chain of `N` joints takes the evaluations in
    /// locals ([`Plant::near_stage_chain`], [`Plant::exact_chain_local`]): a chain of `N ≥ 1`
    /// joints, a tool point at the tool frame's origin, an environment of half-spaces only
    /// (closed form), no link contacts. None for every other plant.
    #[inline(always)]
    pub(crate) fn local_chain_planes<const N: usize>(&self) -> Option<&[Plane]> {
        // `plain_len == N` implies every condition below (one test instead of four)
        if N != 0 && self.plain_len == N {
            return self.planes.as_deref();
        }
        let planes = self.planes.as_deref()?;
        let applies =
            N != 0 && self.chain_len == N && self.point_at_origin && self.links.is_empty();
        applies.then_some(planes)
    }

    /// [`Plant::mechanics_chain`] (not `near`) in locals where [`Plant::local_chain_planes`]
    /// applies: the same bits, written to the workspace once at the end (q̈, the contact, the
    /// tool point and velocity, `Jᵀ w_tool`, the placements and the angle references) rather
    /// than stored and reloaded with length checks along the way. False when the closed form
    /// may not be finite, for the general evaluation to repeat it (and report the error).
    #[inline(always)]
    fn exact_chain_local<const N: usize>(
        &self,
        ws: &mut Workspace,
        planes: &[Plane],
        (q, qd, current): (&[f64; N], &[f64; N], &[f64; N]),
        full: bool,
    ) -> bool {
        // see `Plant::local_chain_rest_at` for the dispatch on the tool body
        if N > 0 && self.tool_body == Some(N - 1) {
            self.exact_chain_local_at::<N>(Some(N - 1), ws, planes, q, qd, current, full)
        } else {
            self.exact_chain_local_other::<N>(ws, planes, q, qd, current, full)
        }
    }

    /// [`Plant::exact_chain_local`] for a tool not on the chain's last body.
    #[cold]
    #[inline(never)]
    fn exact_chain_local_other<const N: usize>(
        &self,
        ws: &mut Workspace,
        planes: &[Plane],
        q: &[f64; N],
        qd: &[f64; N],
        current: &[f64; N],
        full: bool,
    ) -> bool {
        self.exact_chain_local_at::<N>(self.tool_body, ws, planes, q, qd, current, full)
    }

    /// [`Plant::exact_chain_local`] with the tool on body `tool_body` (`self.tool_body`).
    ///
    /// Unlike [`Plant::near_stage_chain`], not specialised for a plain chain
    /// ([`plain_chain_len`]): once per tick, with `full` (the tool velocity) at the tick, the
    /// second inlined copy cost more (≈ 10 instructions per tick) than the flags' tests.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn exact_chain_local_at<const N: usize>(
        &self,
        tool_body: Option<usize>,
        ws: &mut Workspace,
        planes: &[Plane],
        q: &[f64; N],
        qd: &[f64; N],
        current: &[f64; N],
        full: bool,
    ) -> bool {
        let angles = ws
            .chain_angles
            .first_chunk_mut::<N>()
            .expect("N ≤ MAX_CHAIN");
        let mut bias = [0.0; N];
        let mut d = [[0.0; N]; N];
        let placements = self
            .chain
            .pass_exact_local(q, qd, &mut bias, &mut d, angles);
        let args = (planes, placements, qd, current, bias, d, full);
        let Some(local) = self.local_chain_rest_at(tool_body, false, args) else {
            return false;
        };
        placements.write_into(&mut ws.data);
        ws.tool_point = Point3::from(local.origin);
        ws.jacobian_valid = false;
        ws.tool_velocity = local.velocity;
        ws.summary = local.summary;
        if local.summary.count > 0 && tool_body.is_some() {
            ws.tau_contact[..N].copy_from_slice(&local.contact);
            ws.tau_contact_zero = false;
        } else if !ws.tau_contact_zero {
            ws.tau_contact.fill(0.0);
            ws.tau_contact_zero = true;
        }
        ws.tau[..N].copy_from_slice(&local.qdd);
        true
    }

    /// The part of [`Plant::mechanics_chain`] after the pass, for a plant where
    /// [`Plant::local_chain_planes`] gave `planes`, in locals: the contact of
    /// [`Plant::planar_contact`] at the tool point (the velocity when `full` or a law needs
    /// it), `Jᵀ w_tool`, the torque and the solve for q̈, with the same operations in the
    /// same order. None when the closed form may not be finite. `args` are the half-spaces,
    /// the pass's placements, q̇, I_a, the bias, D + diag(J_m/r²) and `full`; `tool_body`
    /// is `self.tool_body`.
    ///
    /// The tool is almost always on the chain's last body: then the callers
    /// ([`Plant::exact_chain_local`], [`Plant::near_stage_chain`]) pass its index as a
    /// constant, so that the placements stay in registers and the ancestor tests fold; a tool
    /// on another body takes the whole evaluation, pass included, out of line (as does, for
    /// the RK stages, a chain that is not plain, [`Plant::near_stage_chain`]). The branch is
    /// taken before the pass rather than here: an out-of-line call after the pass takes the
    /// pass's results through memory, and those stores (≈ 20 per evaluation on the two-link
    /// arm) were made on the inlined path as well.
    #[inline(always)]
    fn local_chain_rest_at<const N: usize>(
        &self,
        tool_body: Option<usize>,
        plain: bool,
        (planes, placements, qd, current, bias, mut d, full): LocalChainArgs<'_, N>,
    ) -> Option<LocalChain<N>> {
        let placements = &placements;
        // the contact of `planar_contact` for a point tool at the frame's origin
        let origin = match tool_body {
            Some(b) => self
                .chain
                .body_point_in(placements, b, &self.tool_translation),
            None => self.tool_translation,
        };
        let velocity = match tool_body {
            Some(b) if full || (!plain && self.needs_velocity) => {
                self.chain.point_velocity_in(placements, qd, b, &origin)
            }
            _ => Vector3::zeros(),
        };
        // built in place rather than by `Wrench::zero` (another crate's call, which would
        // make the local escape): `plane_wrench` overwrites every field
        let mut summary = ContactSummary {
            wrench: Wrench {
                force: Vector3::zeros(),
                torque: Vector3::zeros(),
                reference: Point3::origin(),
            },
            count: 0,
            max_depth: 0.0,
        };
        let finite = if plain || self.point_tool {
            point_plane_wrench(planes, &origin, &velocity, &mut summary)
        } else {
            plane_wrench(planes, &origin, &origin, &velocity, &mut summary)
        };
        if !finite {
            return None;
        }
        let mut contact = [0.0; N];
        if let Some(b) = tool_body {
            if summary.count > 0 {
                let w = &summary.wrench;
                self.chain.point_jacobian_transpose_times_in(
                    placements,
                    b,
                    &origin,
                    &w.torque,
                    &w.force,
                    &mut contact,
                );
            }
        }
        // the torque and solve of `mechanics_chain`
        let mut tau = self.chain_torque(current, qd, &contact, &bias, !plain);
        cholesky_solve_fixed(&mut d, &mut tau);
        Some(LocalChain {
            origin,
            velocity,
            summary,
            contact,
            qdd: tau,
        })
    }

    /// The contact sample left in the workspace by the last [`Plant::mechanics`] with `full`.
    pub(crate) fn sample_from_workspace(&self, ws: &Workspace) -> ContactSample {
        ContactSample {
            tool_position: ws.tool_point.coords,
            tool_velocity: ws.tool_velocity,
            wrench_on_tool: ws.summary.wrench,
            count: ws.summary.count,
            max_depth: ws.summary.max_depth,
        }
    }

    /// World pose of the tool frame as an isometry (identity rotation when the tool point is the
    /// frame origin, where the rotation does not matter).
    #[inline]
    fn isometry(&self, x: &Transform) -> Isometry3<f64> {
        let translation = Translation3::from(x.trans);
        if self.point_at_origin {
            return Isometry3::from_parts(translation, UnitQuaternion::identity());
        }
        let rotation =
            UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(x.rot));
        // Re-normalise: rounding in long kinematic chains must not trip the unit check.
        Isometry3::from_parts(
            translation,
            UnitQuaternion::new_normalize(*rotation.quaternion()),
        )
    }
}

/// `out = J_linᵀ f` for the linear rows of frame `frame_id`'s world-aligned Jacobian at the
/// kinematics in `data`, with `origin` the frame's world origin: the columns of
/// [`frame_jacobian_from_kinematics`] (`a_j × (p − o_j)` revolute, `a_j` prismatic, zero off
/// the frame's ancestors) with the same arithmetic.
#[inline]
fn linear_rows_transpose_times(
    model: &Model,
    data: &Data,
    frame_id: usize,
    origin: &Vector3<f64>,
    force: &Vector3<f64>,
    out: &mut [f64],
) {
    out.fill(0.0);
    let Some(body) = model.frame(frame_id).body else {
        return;
    };
    for &j in model.ancestors(body) {
        let x = &data.world_x_body[j];
        let joint = model.joint(j);
        let axis = x.rot * joint.axis;
        let lin = match joint.kind {
            JointKind::Revolute => axis.cross(&(origin - x.trans)),
            JointKind::Prismatic => axis,
        };
        out[j] = lin.x * force.x + lin.y * force.y + lin.z * force.z;
    }
}

/// The world origin of frame `frame_id` with an identity rotation: the translation of
/// [`frame_placement`], the same arithmetic, without the rotation product.
#[inline]
fn tool_origin(model: &Model, data: &Data, frame_id: usize) -> Transform {
    let frame = model.frame(frame_id);
    let trans = match frame.body {
        Some(b) => {
            let x = &data.world_x_body[b];
            x.rot * frame.placement.trans + x.trans
        }
        None => frame.placement.trans,
    };
    Transform {
        rot: Matrix3::identity(),
        trans,
    }
}

/// World velocity of the point `origin + arm` of the frame whose Jacobian is `j`:
/// `J_lin q̇ + (J_ang q̇) × arm`.
#[inline]
fn point_velocity(j: &Matrix6xX<f64>, qd: &[f64], arm: &Vector3<f64>) -> Vector3<f64> {
    let mut w = Vector3::zeros();
    let mut v = Vector3::zeros();
    for (c, &rate) in qd.iter().enumerate() {
        let col = j.column(c);
        w += Vector3::new(col[0], col[1], col[2]) * rate;
        v += Vector3::new(col[3], col[4], col[5]) * rate;
    }
    v + w.cross(arm)
}

/// The chain length n for `Plant::plain_len` when the local evaluations of a chain of n ≥ 1
/// joints apply (`local`: an environment of half-spaces only and no link shapes; with a
/// point tool, `Plant::local_chain_planes`) and can take their plainest form, the paper's
/// arm at the wall: the tool on the last body, a point tool, no contact law with damping (no
/// tool velocity at RK stages), no Coulomb friction; else 0. With `plain_len == N` the
/// local evaluations are known to apply by one test, and in the RK stages 1–3
/// ([`Plant::near_stage_chain`]) those four are constants in the inlined evaluation instead
/// of four tests of the plant's flags at each evaluation.
fn plain_chain_len(
    chain_len: usize,
    local: bool,
    tool_body: Option<usize>,
    point_tool: bool,
    needs_velocity: bool,
    chain_friction: bool,
) -> usize {
    let plain = chain_len > 0
        && local
        && tool_body == Some(chain_len - 1)
        && point_tool
        && !needs_velocity
        && !chain_friction;
    if plain {
        chain_len
    } else {
        0
    }
}

/// The first [`MAX_CHAIN`] of `terms` (zeros after), for [`Plant::mechanics_chain`], and
/// whether some joint has friction.
fn chain_terms(terms: &[DriveTerms]) -> ([DriveTerms; MAX_CHAIN], bool) {
    let mut out = [DriveTerms::default(); MAX_CHAIN];
    for (o, t) in out.iter_mut().zip(terms) {
        *o = *t;
    }
    (out, terms.iter().any(|t| t.friction > 0.0))
}

fn drive_terms(model: &Model, options: &PlantOptions) -> Vec<DriveTerms> {
    model
        .drives()
        .iter()
        .zip(model.joints())
        .map(|(d, j)| {
            let urdf_damping = if options.joint_damping {
                j.damping
            } else {
                0.0
            };
            DriveTerms {
                inv_inductance: 1.0 / d.inductance,
                resistance: d.resistance,
                inductance: d.inductance,
                emf_per_speed: d.back_emf_constant / d.gear_ratio,
                torque_per_amp: d.torque_per_amp(),
                damping: d.reflected_damping() + urdf_damping,
                friction: if options.joint_friction {
                    j.friction
                } else {
                    0.0
                },
                voltage_limit: d.voltage_limit,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use mrimp_contact::EnvShape;

    /// The bits of a slice, for comparisons that tell −0 from +0 and NaN payloads apart.
    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// Two evaluations of the same state leave the same q̈, `Jᵀ w_tool`, contact summary, tool
    /// point and velocity in their workspaces, bit for bit.
    fn assert_same_evaluation(a: &Workspace, b: &Workspace, what: &str) {
        assert_eq!(bits(&a.tau), bits(&b.tau), "q̈, {what}");
        assert_eq!(bits(&a.tau_contact), bits(&b.tau_contact), "Jᵀw, {what}");
        let (sa, sb) = (&a.summary, &b.summary);
        assert_eq!(sa.count, sb.count, "{what}");
        assert_eq!(sa.max_depth.to_bits(), sb.max_depth.to_bits(), "{what}");
        let (fa, fb) = (&sa.wrench.force, &sb.wrench.force);
        assert_eq!(bits(fa.as_slice()), bits(fb.as_slice()), "force, {what}");
        let (ta, tb) = (&sa.wrench.torque, &sb.wrench.torque);
        assert_eq!(bits(ta.as_slice()), bits(tb.as_slice()), "torque, {what}");
        assert_eq!(sa.wrench.reference, sb.wrench.reference, "{what}");
        assert_eq!(a.tool_point, b.tool_point, "{what}");
        let (va, vb) = (&a.tool_velocity, &b.tool_velocity);
        assert_eq!(
            bits(va.as_slice()),
            bits(vb.as_slice()),
            "tool velocity, {what}"
        );
    }

    /// xorshift in [-1, 1): enough for random poses, no extra dependency.
    fn uniform(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// `J_linᵀ f` against the full Jacobian's `Jᵀ [0; f]` on random trees with prismatic
    /// joints, at random configurations.
    #[test]
    fn linear_rows_match_the_full_jacobian() {
        use mrimp_dynamics::random::{random_model, random_state, rng, RandomModelSpec};
        for seed in 0..20u64 {
            let spec = RandomModelSpec {
                branching: 0.3,
                prismatic: 0.2,
                ..RandomModelSpec::chain(1 + seed as usize % 8)
            };
            let model = random_model(spec, seed);
            let frame = model.frames().len() - 1;
            let mut data = Data::new(&model);
            let mut r = rng(seed);
            let mut st = seed + 1;
            for _ in 0..20 {
                let (q, _, _) = random_state(&model, &mut r);
                forward_kinematics(&model, &mut data, &q);
                frame_jacobian_from_kinematics(&model, &mut data, frame);
                let f = Vector3::new(uniform(&mut st), uniform(&mut st), uniform(&mut st)) * 100.0;
                let origin = frame_placement(&model, &data, frame).trans;
                let mut out = vec![1.0; model.nv()];
                linear_rows_transpose_times(&model, &data, frame, &origin, &f, &mut out);
                for (c, o) in out.iter().enumerate() {
                    let col = data.jacobian.column(c);
                    let full = col[3] * f.x + col[4] * f.y + col[5] * f.z;
                    assert!(
                        (o - full).abs() <= 1e-13 * f.amax(),
                        "seed {seed}: {o} vs {full}"
                    );
                }
            }
        }
    }

    /// One planar chain of `N` joints: [`Plant::mechanics`] (the constant-size chain path)
    /// against [`Plant::mechanics_any`] (the run-time-length planar pass) on the same plant
    /// and state, bit for bit: q̈, the contact summary, `Jᵀ w_tool`, the tool point and
    /// velocity, the link torques and the derivative. Random states, point, offset-point and
    /// offset-ball tools, no environment, half-spaces (closed form) or a ball and a capsule
    /// (general query) placed to touch the tool, with and without a link ball, with Coulomb
    /// friction and extra damping on half the trials, `full` on and off. Returns the number
    /// of trials with the tool in contact.
    fn chain_path_matches<const N: usize>(seed: u64) -> usize {
        use crate::link_contact::LinkShapeOnBody;
        use mrimp_contact::{LinkGeometry, LinkShape};
        use mrimp_dynamics::random::{random_planar_model, random_state, rng};
        let model = random_planar_model(N, 0.0, seed);
        let tool_frame = model.frame_index("tool").unwrap();
        let tools = [
            ToolShape::point(),
            ToolShape::point_at(Isometry3::translation(0.05, -0.02, 0.03)).unwrap(),
            ToolShape::ball(0.02, Isometry3::translation(0.02, 0.03, -0.01)).unwrap(),
        ];
        let mut r = rng(seed);
        let mut st = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let mut in_contact = 0;
        for trial in 0..24 {
            let (q, qd, current) = random_state(&model, &mut r);
            let tool = tools[trial % 3];
            let free =
                Plant::new(model.clone(), Environment::new(), tool_frame, tool, vec![]).unwrap();
            let mut ws = free.workspace();
            let at = free
                .evaluate_contact(&mut ws, &q, &qd)
                .unwrap()
                .tool_position;
            let x0 = ws.data().world_x_body[0];
            let on_link = Vector3::new(0.1, 0.05, 0.0);
            let link = x0.rot * on_link + x0.trans;
            let law = ContactLaw::new(2e4, if trial % 5 == 0 { 0.0 } else { 40.0 }).unwrap();
            let mut env = Environment::new();
            let mut unit = || {
                let v = Vector3::new(uniform(&mut st), uniform(&mut st), uniform(&mut st));
                v / v.norm().max(1e-3)
            };
            match trial % 3 {
                0 => {}
                1 => {
                    let n = unit();
                    let p = Point3::from(at + n * 0.01);
                    env.push(EnvShape::half_space(p, n).unwrap(), law);
                    let n = unit();
                    let p = Point3::from(at - n * 0.05);
                    env.push(EnvShape::half_space(p, n).unwrap(), law);
                }
                _ => {
                    let c = Point3::from(at + unit() * 0.04);
                    env.push(EnvShape::ball(0.05, c).unwrap(), law);
                    let rot = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7);
                    let pose = Isometry3::from_parts(Translation3::from(link + unit() * 0.03), rot);
                    env.push(EnvShape::capsule(0.1, 0.04, pose).unwrap(), law);
                }
            }
            let mut plant = Plant::new(model.clone(), env, tool_frame, tool, vec![]).unwrap();
            if trial % 4 < 2 {
                let shape = LinkShape::new(
                    LinkGeometry::Ball { radius: 0.02 },
                    Isometry3::translation(on_link.x, on_link.y, on_link.z),
                )
                .unwrap();
                let links = LinkContacts::new(vec![LinkShapeOnBody {
                    link: "b0".into(),
                    body: 0,
                    shape,
                }]);
                plant = plant.with_link_contacts(links).unwrap();
            }
            if trial % 2 == 1 {
                for t in &mut plant.terms {
                    t.friction = 0.4;
                    t.damping += 0.3;
                }
                // the chain's copy, as `with_options` refreshes it
                plant.refresh_chain_terms();
            }
            assert_eq!(plant.chain_len, N);
            assert_eq!(plant.chain_friction, trial % 2 == 1);
            let z: Vec<f64> = [q, qd, current.clone()].concat();
            let v: Vec<f64> = current.iter().map(|i| 2.0 * i).collect();
            let (mut wc, mut wr) = (plant.workspace(), plant.workspace());
            for full in [false, true] {
                plant.mechanics(&mut wc, &z, full).unwrap();
                plant.mechanics_any(&mut wr, &z, full).unwrap();
                let what = format!("N = {N}, trial {trial}, full {full}");
                assert_same_evaluation(&wc, &wr, &what);
                assert_eq!(bits(wc.links.torque()), bits(wr.links.torque()), "{what}");
                let (mut dc, mut dr) = (vec![0.0; 3 * N], vec![0.0; 3 * N]);
                plant.electrical(&wc, 0.1, full, &z, &v, &mut dc);
                plant.electrical(&wr, 0.1, full, &z, &v, &mut dr);
                assert_eq!(bits(&dc), bits(&dr), "dz, {what}");
                in_contact += usize::from(wr.summary.count > 0 && !full);
            }
        }
        in_contact
    }

    #[test]
    fn chain_path_is_the_run_time_length_path_bit_for_bit() {
        let contacts = [
            chain_path_matches::<1>(800),
            chain_path_matches::<2>(801),
            chain_path_matches::<3>(802),
            chain_path_matches::<4>(803),
            chain_path_matches::<5>(804),
            chain_path_matches::<6>(805),
            chain_path_matches::<7>(806),
        ];
        // two trials in every three have a shaped environment, built around the tool so that
        // it touches: 16 of the 24
        assert!(contacts.iter().all(|&c| c == 16), "{contacts:?}");
        // a tree, a non-planar chain and a chain longer than MAX_CHAIN take the other path
        use mrimp_dynamics::random::{random_model, random_planar_model, RandomModelSpec};
        let tree = (0..40)
            .map(|seed| random_planar_model(5, 0.6, seed))
            .find(|m| !planar_pass::is_planar_chain(m))
            .expect("a branched planar tree");
        let spatial = random_model(RandomModelSpec::chain(3), 3);
        for model in [tree, spatial, random_planar_model(MAX_CHAIN + 1, 0.0, 9)] {
            let tool = model.frames().len() - 1;
            let plant =
                Plant::new(model, Environment::new(), tool, ToolShape::point(), vec![]).unwrap();
            assert_eq!(plant.chain_len, 0);
        }
    }

    /// [`Plant::electrical_driven`] with `v − φ` held against [`Plant::electrical_n`]
    /// evaluating φ itself (a step on since t = 0.5, at t = 1 from the right and the left),
    /// bit for bit, on random states of random arms of 1–7 joints.
    #[test]
    fn held_drive_is_the_per_stage_disturbance_bit_for_bit() {
        use mrimp_dynamics::random::{random_planar_model, random_state, rng};
        fn check<const N: usize>(seed: u64) {
            let model = random_planar_model(N, 0.0, seed);
            let tool = model.frames().len() - 1;
            let steps: Vec<Disturbance> = (0..N)
                .map(|i| Disturbance::Step {
                    amplitude: 1.5 + i as f64,
                    start: 0.5,
                })
                .collect();
            let plant = Plant::new(
                model.clone(),
                Environment::new(),
                tool,
                ToolShape::point(),
                steps,
            )
            .unwrap();
            let mut ws = plant.workspace();
            let mut r = rng(seed);
            for _ in 0..10 {
                let (q, qd, current) = random_state(&model, &mut r);
                let z: Vec<f64> = [q, qd, current.clone()].concat();
                let applied: Vec<f64> = current.iter().map(|i| 3.0 * i - 1.0).collect();
                plant.mechanics(&mut ws, &z, false).unwrap();
                let drive: [f64; N] = std::array::from_fn(|i| {
                    applied[i] - plant.disturbances()[i].constant_over(0.9, 1.0).unwrap()
                });
                let mut held = vec![0.0; 3 * N];
                plant.electrical_driven::<N>(&ws, &z, &drive, &mut held);
                for left_limit in [false, true] {
                    let mut each = vec![0.0; 3 * N];
                    plant.electrical_n::<N>((&ws, 1.0, left_limit, &z, &applied, &mut each));
                    assert_eq!(bits(&held), bits(&each), "N = {N}");
                }
            }
        }
        check::<1>(900);
        check::<2>(901);
        check::<3>(902);
        check::<5>(903);
        check::<7>(904);
    }

    /// The evaluations of a planar chain in locals against the workspace path they replace,
    /// bit for bit, on a chain of `N` joints (`M = 3N`) with a point tool at a frame origin
    /// on the last body or (N > 1) on body 0 (the out-of-line case), against one or two
    /// half-spaces placed to touch it, with and without contact damping (the tool velocity)
    /// and Coulomb friction:
    ///
    /// * [`Plant::mechanics`] (which takes [`Plant::exact_chain_local`]) against
    ///   [`Plant::mechanics_any`] (the run-time-length pass, the same bits as the chain's
    ///   workspace path by `chain_path_is_the_run_time_length_path_bit_for_bit`): q̈,
    ///   `Jᵀ w_tool`, the summary, the tool point and velocity, and the placements;
    /// * [`Plant::near_stage_chain`] at a nearby stage point against
    ///   [`Plant::mechanics_n`] with `near` and [`Plant::electrical_driven`].
    ///
    /// Returns the number of evaluations in contact.
    fn local_chain_matches<const N: usize, const M: usize>(seed: u64) -> usize {
        use mrimp_dynamics::model::Frame;
        use mrimp_dynamics::random::{
            random_planar_joints, random_planar_model, random_state, rng,
        };
        let reference = random_planar_model(N, 0.0, seed);
        let mut builder = random_planar_joints(N, 0.0, &mut rng(seed));
        for (name, body, at) in [
            ("tool", N - 1, [0.3, -0.1, 0.05]),
            ("mid", 0, [0.1, 0.2, 0.0]),
        ] {
            builder.add_frame(Frame {
                name: name.into(),
                body: Some(body),
                placement: Transform::from_xyz_rpy(at, [0.2, -0.4, 0.9]),
            });
        }
        let model = builder
            .build()
            .and_then(|m| m.with_drives(reference.drives().to_vec()))
            .unwrap();
        let mut r = rng(seed + 1);
        let mut st = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
        let mut in_contact = 0;
        for trial in 0..24 {
            let frame = if N > 1 && trial % 3 == 2 {
                "mid"
            } else {
                "tool"
            };
            let tool_frame = model.frame_index(frame).unwrap();
            let (q, qd, current) = random_state(&model, &mut r);
            let free = Plant::new(
                model.clone(),
                Environment::new(),
                tool_frame,
                ToolShape::point(),
                vec![],
            )
            .unwrap();
            let mut ws = free.workspace();
            let at = free
                .evaluate_contact(&mut ws, &q, &qd)
                .unwrap()
                .tool_position;
            let damping = if trial % 2 == 0 { 0.0 } else { 40.0 };
            let law = ContactLaw::new(2e4, damping).unwrap();
            let mut env = Environment::new();
            for k in 0..1 + trial % 2 {
                let n = Vector3::new(uniform(&mut st), uniform(&mut st), uniform(&mut st));
                let n = n / n.norm().max(1e-3);
                // the first plane 1 cm deep into the tool, the second 5 cm clear of it
                let p = Point3::from(at + n * if k == 0 { 0.01 } else { -0.05 });
                env.push(EnvShape::half_space(p, n).unwrap(), law);
            }
            let mut plant =
                Plant::new(model.clone(), env, tool_frame, ToolShape::point(), vec![]).unwrap();
            if trial % 4 == 1 {
                for t in &mut plant.terms {
                    t.friction = 0.4;
                }
                plant.refresh_chain_terms();
            }
            let planes = plant
                .local_chain_planes::<N>()
                .expect("a local chain plant");
            let z0: Vec<f64> = [q, qd, current].concat();
            let z0: [f64; M] = z0.try_into().unwrap();
            for full in [false, true] {
                let (mut wl, mut wa) = (plant.workspace(), plant.workspace());
                plant.mechanics(&mut wl, &z0, full).unwrap();
                plant.mechanics_any(&mut wa, &z0, full).unwrap();
                let what = format!("N = {N}, trial {trial}, full {full}");
                assert_same_evaluation(&wl, &wa, &what);
                for b in 0..N {
                    let (xl, xa) = (
                        planar_pass::body_placement(&model, &wl.data, b),
                        planar_pass::body_placement(&model, &wa.data, b),
                    );
                    assert_eq!(xl, xa, "placement {b}, {what}");
                }
                in_contact += usize::from(wa.summary.count > 0);
                // a stage point near z0, from z0's angle references
                let mut z1 = z0;
                for i in 0..N {
                    z1[i] += 1e-4 * z0[N + i];
                    z1[N + i] += 1e-3;
                }
                let drive: [f64; N] = std::array::from_fn(|i| 2.0 - i as f64);
                let (mut dl, mut dg) = ([0.0; M], [0.0; M]);
                assert!(plant.near_stage_chain::<N, M>(&wl, planes, &z1, &drive, &mut dl));
                plant.mechanics_n::<N>(&mut wl, &z1, false, true).unwrap();
                plant.electrical_driven::<N>(&wl, &z1, &drive, &mut dg);
                assert_eq!(bits(&dl), bits(&dg), "near stage, {what}");
            }
        }
        in_contact
    }

    #[test]
    fn local_chain_evaluations_are_the_workspace_path_bit_for_bit() {
        let contacts = [
            local_chain_matches::<1, 3>(810),
            local_chain_matches::<2, 6>(811),
            local_chain_matches::<3, 9>(812),
            local_chain_matches::<7, 21>(813),
        ];
        // the first plane is always 1 cm deep into the tool: every evaluation is in contact
        assert!(contacts.iter().all(|&c| c == 48), "{contacts:?}");
    }

    /// [`Plant::held_drive`] against `v − φ` with φ from [`Disturbance::constant_over`] per
    /// joint, bit for bit (None exactly when some joint's φ is not constant): every variant,
    /// onsets before, at, inside and after the substep, empty and NaN substeps.
    #[test]
    fn held_drive_is_v_minus_constant_over() {
        use mrimp_dynamics::random::random_planar_model;
        let (t0, h) = (1.5, 1e-4);
        let t1 = t0 + h;
        let starts = [1.0, t0, t0 + 0.5 * h, t1, 2.0];
        let variants = |start: f64| {
            [
                Disturbance::None,
                Disturbance::Step {
                    amplitude: -4.0,
                    start,
                },
                Disturbance::Sine {
                    amplitude: 2.0,
                    frequency_hz: 3.0,
                    phase: 0.5,
                    start,
                },
            ]
        };
        let model = random_planar_model(2, 0.0, 7);
        let tool = model.frames().len() - 1;
        let applied = [3.25, -1.5];
        let (mut constant, mut total) = (0, 0);
        for &s0 in &starts {
            for &s1 in &starts {
                for d0 in variants(s0) {
                    for d1 in variants(s1) {
                        let plant = Plant::new(
                            model.clone(),
                            Environment::new(),
                            tool,
                            ToolShape::point(),
                            vec![d0, d1],
                        )
                        .unwrap();
                        for (a, b) in [(t0, t1), (t1, t0), (t0, t0), (f64::NAN, t1)] {
                            let expected = [d0, d1]
                                .iter()
                                .zip(&applied)
                                .map(|(d, v)| d.constant_over(a, b).map(|phi| v - phi))
                                .collect::<Option<Vec<f64>>>();
                            let held = plant.held_drive::<2>(&applied, a, b);
                            assert_eq!(
                                held.map(|v| bits(&v)),
                                expected.map(|v| bits(&v)),
                                "{d0:?}, {d1:?} over [{a}, {b}]"
                            );
                            constant += usize::from(held.is_some());
                            total += 1;
                        }
                    }
                }
            }
        }
        // only the nonempty, non-NaN substep (a quarter of the cases) can hold φ; of those,
        // the pairs without a sine started before t1 nor an onset inside the substep
        assert!(
            constant > total / 10 && constant < total / 4,
            "{constant} of {total}"
        );
        assert!(
            Plant::new(model, Environment::new(), tool, ToolShape::point(), vec![])
                .unwrap()
                .held_drive::<0>(&applied, t0, t1)
                .is_none()
        );
    }

    /// The closed-form half-space wrench against the general (parry) query, on random planes,
    /// tool balls, poses and velocities, in and out of contact.
    #[test]
    fn closed_form_half_spaces_match_the_general_query() {
        let mut st = 0x9e37_79b9_7f4a_7c15u64;
        let mut in_contact = 0;
        for trial in 0..2000 {
            let mut r = || uniform(&mut st);
            let mut env = Environment::new();
            for _ in 0..1 + trial % 3 {
                let normal = Vector3::new(r(), r(), r());
                let point = Point3::new(r(), r(), r()) * 0.3;
                let law = ContactLaw::new(1e5 * (1.5 + r()), 50.0 * (1.0 + r())).unwrap();
                env.push(EnvShape::half_space(point, normal).unwrap(), law);
            }
            let radius = if trial % 2 == 0 {
                0.0
            } else {
                0.05 * (1.0 + r())
            };
            let planes: Vec<Plane> = (0..env.len())
                .map(|id| Plane::of(&env, id, radius).unwrap())
                .collect();
            let rotation = UnitQuaternion::from_euler_angles(3.0 * r(), 1.5 * r(), 3.0 * r());
            let offset = Vector3::new(r(), r(), r()) * 0.1 * (trial % 4 / 2) as f64;
            let tool = if radius > 0.0 {
                ToolShape::ball(radius, Isometry3::translation(offset.x, offset.y, offset.z))
            } else {
                ToolShape::point_at(Isometry3::translation(offset.x, offset.y, offset.z))
            }
            .unwrap();
            let pose =
                Isometry3::from_parts(Translation3::new(0.3 * r(), 0.3 * r(), 0.3 * r()), rotation);
            let velocity = Vector3::new(r(), r(), r());
            let reference = pose.translation.vector;
            let center = tool.center(&pose).coords;
            let general = env.wrench(&tool, &pose, &velocity).unwrap();
            let mut fast = ContactSummary {
                wrench: Wrench::zero(Point3::origin()),
                count: 0,
                max_depth: 0.0,
            };
            assert!(plane_wrench(
                &planes, &center, &reference, &velocity, &mut fast
            ));
            assert_eq!(fast.count, general.count, "trial {trial}");
            in_contact += usize::from(fast.count > 0);
            let close = |a: &Vector3<f64>, b: &Vector3<f64>, scale: f64| {
                (a - b).amax() <= 1e-12 * scale.max(1.0)
            };
            let scale = general.wrench.force.amax();
            assert!(
                close(&fast.wrench.force, &general.wrench.force, scale),
                "trial {trial}: {:?} vs {:?}",
                fast.wrench.force,
                general.wrench.force
            );
            assert!(
                close(&fast.wrench.torque, &general.wrench.torque, scale),
                "trial {trial}: {:?} vs {:?}",
                fast.wrench.torque,
                general.wrench.torque
            );
            assert!(
                (fast.max_depth - general.max_depth).abs() <= 1e-15,
                "trial {trial}"
            );
        }
        assert!(in_contact > 500, "{in_contact} trials in contact");
    }
}
