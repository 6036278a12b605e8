//! Contact on any link, not only the tool: the links' collision primitives against the
//! environment, each contact force applied at its contact point through that body's point
//! Jacobian.
//!
//! For a link contact of force `F` (world, on the link) at the world point `p` of body `b`,
//! the generalised force is `τ += J_pᵀ F` with `J_p` the point Jacobian of `p` on `b`: column
//! `j` (for every joint `j` that moves `b`) is `a_j × (p − o_j)` for a revolute joint (world
//! axis `a_j` through the joint origin `o_j`) and `a_j` for a prismatic one, so
//!
//! ```text
//! τ_j += a_j · ((p − o_j) × F)     (revolute)        τ_j += a_j · F     (prismatic)
//! ```
//!
//! which is the generalised force of eq. (1)'s contact term for a force at a point other than
//! the tool's. Written without forming `J_p` (no 6×n matrix is filled); for a pure spring law
//! it is minus the gradient of the contact potential `½ K_e depth²` (tests/link_contact.rs).
//!
//! # What the controller sees
//!
//! Nothing of this. The measured contact force ([`mrimp_control::Measurement::contact_force`])
//! stays the tool's, as a wrist force/torque sensor would report it: a link touching an
//! obstacle is a disturbance to the controller, seen only through its effect on the motion.
//!
//! # Broad phase
//!
//! Per body, a ball (in the body frame) containing all of its shapes, and per shape the ball
//! about its offset origin ([`LinkShape::bounding_radius`]); each environment shape has the
//! plant's conservative distance bound (`bounds::ShapeBound`). A (body, environment
//! shape) pair whose bound exceeds the body ball's radius by `BOUND_MARGIN` is skipped
//! (one point transform and a dot product or a norm), then each shape of a body that passed is
//! tested the same way before parry is called. The bounds are conservative, so pruning never
//! changes the result: a skipped pair would have given no contact (tested against
//! [`LinkContacts::with_broad_phase`]`(false)` on random states).
//!
//! Shapes on the fixed base are not taken (they move nothing); the setup drops them.

use mrimp_contact::{link_contact, ContactError, Environment, LinkShape};
use mrimp_dynamics::{Data, JointKind, Model};
use nalgebra::{Isometry3, Rotation3, Translation3, UnitQuaternion, Vector3};

use crate::bounds::{ShapeBound, BOUND_MARGIN};
use crate::error::SimError;

/// A link collision primitive on a moving body.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkShapeOnBody {
    /// The URDF link it came from (reported per link).
    pub link: String,
    /// The body it moves with (joint index of the model).
    pub body: usize,
    /// The shape, its offset in the body frame.
    pub shape: LinkShape,
}

#[derive(Clone, Debug)]
struct Entry {
    /// Index into [`LinkContacts::links`].
    link: usize,
    shape: LinkShape,
    /// Offset origin in the body frame, and the shape's bounding radius about it.
    center: Vector3<f64>,
    radius: f64,
}

#[derive(Clone, Debug)]
struct BodyBall {
    body: usize,
    center: Vector3<f64>,
    radius: f64,
    /// `entries[start..end]` are this body's shapes.
    start: usize,
    end: usize,
}

/// The link shapes a plant tests against its environment (immutable; empty by default).
#[derive(Clone, Debug, Default)]
pub struct LinkContacts {
    links: Vec<String>,
    entries: Vec<Entry>,
    bodies: Vec<BodyBall>,
    broad_phase: bool,
    /// The environment shapes' distance bounds, set by [`LinkContacts::check`].
    bounds: Vec<ShapeBound>,
}

impl LinkContacts {
    /// No link contacts (the plant then behaves exactly as without this module).
    pub fn none() -> Self {
        Self::default()
    }

    /// Link contacts for `shapes`, with the broad phase on. Links are reported in the order of
    /// their first shape.
    pub fn new(shapes: Vec<LinkShapeOnBody>) -> Self {
        let mut shapes = shapes;
        // Group by body (stable: a link's shapes keep their order).
        shapes.sort_by_key(|s| s.body);
        let mut links: Vec<String> = Vec::new();
        let mut entries = Vec::with_capacity(shapes.len());
        let mut bodies: Vec<BodyBall> = Vec::new();
        for s in &shapes {
            let link = match links.iter().position(|l| *l == s.link) {
                Some(i) => i,
                None => {
                    links.push(s.link.clone());
                    links.len() - 1
                }
            };
            if bodies.last().is_none_or(|b| b.body != s.body) {
                let k = entries.len();
                bodies.push(BodyBall {
                    body: s.body,
                    center: Vector3::zeros(),
                    radius: 0.0,
                    start: k,
                    end: k,
                });
            }
            entries.push(Entry {
                link,
                shape: s.shape,
                center: s.shape.offset().translation.vector,
                radius: s.shape.bounding_radius(),
            });
            if let Some(b) = bodies.last_mut() {
                b.end = entries.len();
            }
        }
        for b in &mut bodies {
            let shapes = &entries[b.start..b.end];
            let center =
                shapes.iter().map(|e| e.center).sum::<Vector3<f64>>() / shapes.len() as f64;
            b.center = center;
            b.radius = shapes
                .iter()
                .map(|e| (e.center - center).norm() + e.radius)
                .fold(0.0, f64::max);
        }
        Self {
            links,
            entries,
            bodies,
            broad_phase: true,
            bounds: Vec::new(),
        }
    }

    /// The same set with the broad phase on or off (off: every shape pair goes to parry; for
    /// tests and benchmarks of the pruning).
    pub fn with_broad_phase(mut self, on: bool) -> Self {
        self.broad_phase = on;
        self
    }

    /// Names of the links with shapes, in report order.
    pub fn links(&self) -> &[String] {
        &self.links
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there is no shape.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// Checks the bodies against `model`, keeps the environment's distance bounds, and grows
    /// this thread's EPA buffers ([`mrimp_contact::prepare_thread`]) when a box obstacle meets
    /// a link cylinder.
    pub(crate) fn check(&mut self, model: &Model, env: &Environment) -> Result<(), SimError> {
        self.bounds = (0..env.len())
            .filter_map(|id| env.get(id))
            .map(|(shape, _)| ShapeBound::new(shape))
            .collect();
        for b in &self.bodies {
            if b.body >= model.nv() {
                return Err(SimError::setup(format!(
                    "link contact shape on body {} but model '{}' has {} bodies",
                    b.body,
                    model.name(),
                    model.nv()
                )));
            }
            for e in &self.entries[b.start..b.end] {
                for id in 0..env.len() {
                    let Some((shape, _)) = env.get(id) else {
                        continue;
                    };
                    // grown here, on the thread that builds the plant, not at the first contact
                    if e.shape.uses_epa_against(shape) {
                        mrimp_contact::prepare_thread();
                    }
                }
            }
        }
        Ok(())
    }

    /// A workspace for `n` joints.
    pub(crate) fn workspace(&self, n: usize) -> LinkWorkspace {
        LinkWorkspace {
            torque: vec![0.0; if self.is_empty() { 0 } else { n }],
            normal_force: vec![0.0; self.links.len()],
            count: 0,
            max_depth: 0.0,
        }
    }

    /// The plant's hook: evaluates every link contact for the kinematics in `data` (joint
    /// velocities `qd` for damped laws) and adds `Σ J_pᵀ F` to `tau`. Does nothing without
    /// shapes; allocates nothing.
    #[inline]
    pub(crate) fn add_torques(
        &self,
        model: &Model,
        env: &Environment,
        data: &Data,
        qd: &[f64],
        ws: &mut LinkWorkspace,
        tau: &mut [f64],
    ) -> Result<(), ContactError> {
        if self.is_empty() {
            return Ok(());
        }
        self.evaluate(model, env, data, qd, ws)?;
        for (t, l) in tau.iter_mut().zip(&ws.torque) {
            *t += l;
        }
        Ok(())
    }

    /// Writes the link contacts' joint torques, per-link normal forces, count and depth.
    fn evaluate(
        &self,
        model: &Model,
        env: &Environment,
        data: &Data,
        qd: &[f64],
        ws: &mut LinkWorkspace,
    ) -> Result<(), ContactError> {
        ws.torque.fill(0.0);
        ws.normal_force.fill(0.0);
        ws.count = 0;
        ws.max_depth = 0.0;
        for b in &self.bodies {
            let x = &data.world_x_body[b.body];
            let center = x.rot * b.center + x.trans;
            let mut body_pose: Option<Isometry3<f64>> = None;
            for (id, bound) in self.bounds.iter().enumerate() {
                if self.broad_phase && bound.distance_bound(&center) - b.radius > BOUND_MARGIN {
                    continue;
                }
                let Some((shape, law)) = env.get(id) else {
                    continue;
                };
                for e in &self.entries[b.start..b.end] {
                    if self.broad_phase {
                        let c = x.rot * e.center + x.trans;
                        if bound.distance_bound(&c) - e.radius > BOUND_MARGIN {
                            continue;
                        }
                    }
                    let pose = *body_pose.get_or_insert_with(|| isometry(&x.rot, &x.trans));
                    let Some(lc) = link_contact(shape, &e.shape, &(pose * e.shape.offset()))?
                    else {
                        continue;
                    };
                    let p = lc.point.coords;
                    let velocity = if law.damping() > 0.0 {
                        point_velocity(model, data, b.body, &p, qd)
                    } else {
                        Vector3::zeros()
                    };
                    let f = law.force(&lc.with_velocity(&velocity)).force;
                    for &j in model.ancestors(b.body) {
                        let xj = &data.world_x_body[j];
                        let axis = xj.rot * model.joint(j).axis;
                        ws.torque[j] += match model.joint(j).kind {
                            JointKind::Revolute => axis.dot(&(p - xj.trans).cross(&f)),
                            JointKind::Prismatic => axis.dot(&f),
                        };
                    }
                    ws.normal_force[e.link] += f.norm();
                    ws.count += 1;
                    ws.max_depth = ws.max_depth.max(lc.depth);
                }
            }
        }
        Ok(())
    }
}

/// The link contacts of the last plant evaluation (in the plant's [`crate::Workspace`]).
#[derive(Clone, Debug, Default)]
pub struct LinkWorkspace {
    torque: Vec<f64>,
    normal_force: Vec<f64>,
    count: usize,
    max_depth: f64,
}

impl LinkWorkspace {
    /// `Σ J_pᵀ F` over the link contacts (N·m or N per joint); empty without link shapes.
    pub fn torque(&self) -> &[f64] {
        &self.torque
    }

    /// Per link (in [`LinkContacts::links`] order): the sum of the magnitudes of its contact
    /// forces (N), 0 when it touches nothing.
    pub fn normal_forces(&self) -> &[f64] {
        &self.normal_force
    }

    /// Number of (link shape, environment shape) pairs in contact.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Deepest link penetration (m), 0 without contact.
    pub fn max_depth(&self) -> f64 {
        self.max_depth
    }
}

/// World velocity of the point `p` of body `body`: `Σ_j J_p,j q̇_j`.
fn point_velocity(
    model: &Model,
    data: &Data,
    body: usize,
    p: &Vector3<f64>,
    qd: &[f64],
) -> Vector3<f64> {
    let mut v = Vector3::zeros();
    for &j in model.ancestors(body) {
        let xj = &data.world_x_body[j];
        let axis = xj.rot * model.joint(j).axis;
        v += match model.joint(j).kind {
            JointKind::Revolute => axis.cross(&(p - xj.trans)),
            JointKind::Prismatic => axis,
        } * qd[j];
    }
    v
}

/// A body's world pose as a unit-quaternion isometry (re-normalised: rounding along a long
/// chain must not trip the unit check).
fn isometry(rot: &nalgebra::Matrix3<f64>, trans: &Vector3<f64>) -> Isometry3<f64> {
    let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*rot));
    Isometry3::from_parts(
        Translation3::from(*trans),
        UnitQuaternion::new_normalize(*r.quaternion()),
    )
}
