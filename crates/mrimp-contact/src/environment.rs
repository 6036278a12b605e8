//! A set of static shapes, each with its own contact law, queried against
//! one tool without allocating.

use nalgebra::{Isometry3, Point3, UnitVector3, Vector3};

use crate::error::ContactError;
use crate::law::{ContactForce, ContactLaw, Wrench};
use crate::query::{contact_at, Contact};
use crate::shapes::{check_pose, check_vector, EnvShape, ToolShape};

/// Index of a shape in an [`Environment`], in insertion order.
pub type ShapeId = usize;

/// One shape's contact and the force it produces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeContact {
    /// Which shape.
    pub shape: ShapeId,
    /// The geometric contact.
    pub contact: Contact,
    /// The force on the tool from that shape's law.
    pub force: ContactForce,
}

impl Default for ShapeContact {
    /// A placeholder to preallocate buffers with: shape 0, zero depth and
    /// force at the origin, normal +z. Never returned by a query.
    fn default() -> Self {
        Self {
            shape: 0,
            contact: Contact {
                point: Point3::origin(),
                normal: UnitVector3::new_unchecked(Vector3::z()),
                depth: 0.0,
                normal_velocity: 0.0,
            },
            force: ContactForce {
                force: Vector3::zeros(),
                point: Point3::origin(),
            },
        }
    }
}

/// Fixed-size result of an environment query.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactSummary {
    /// Sum of all contact forces on the tool, torque about the tool frame's
    /// origin (world coordinates).
    pub wrench: Wrench,
    /// Number of shapes in contact.
    pub count: usize,
    /// Largest penetration depth (m), 0 without contact.
    pub max_depth: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Entry {
    shape: EnvShape,
    law: ContactLaw,
}

/// Static shapes with their contact laws.
///
/// Building it allocates; querying it does not.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Environment {
    entries: Vec<Entry>,
}

impl Environment {
    /// An empty environment.
    pub fn new() -> Self {
        Self::default()
    }

    /// An empty environment with room for `capacity` shapes.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            entries: Vec::with_capacity(capacity),
        }
    }

    /// Adds a shape and returns its id (its index).
    pub fn push(&mut self, shape: EnvShape, law: ContactLaw) -> ShapeId {
        self.entries.push(Entry { shape, law });
        self.entries.len() - 1
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there is no shape.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The shape and law with id `id`, if any.
    pub fn get(&self, id: ShapeId) -> Option<(&EnvShape, &ContactLaw)> {
        self.entries.get(id).map(|e| (&e.shape, &e.law))
    }

    /// Queries every shape against `tool` (see [`crate::contact`] for the
    /// arguments), writes the contacts into `out[..count]` in shape order and
    /// returns the summary. `out` must hold at least [`Environment::len`]
    /// entries (e.g. `vec![ShapeContact::default(); env.len()]`, made once);
    /// entries past `count` are left untouched.
    ///
    /// # Errors
    /// [`ContactError::BufferTooSmall`] if `out` is too short, otherwise as
    /// [`crate::contact`]. On error `out` may be partly overwritten.
    pub fn query_into(
        &self,
        tool: &ToolShape,
        tool_pose: &Isometry3<f64>,
        tool_velocity: &Vector3<f64>,
        out: &mut [ShapeContact],
    ) -> Result<ContactSummary, ContactError> {
        if out.len() < self.entries.len() {
            return Err(ContactError::BufferTooSmall {
                needed: self.entries.len(),
                capacity: out.len(),
            });
        }
        self.fold(tool, tool_pose, tool_velocity, |k, sc| out[k] = *sc)
    }

    /// The summary alone (total wrench, count, deepest penetration).
    pub fn wrench(
        &self,
        tool: &ToolShape,
        tool_pose: &Isometry3<f64>,
        tool_velocity: &Vector3<f64>,
    ) -> Result<ContactSummary, ContactError> {
        self.fold(tool, tool_pose, tool_velocity, |_, _| ())
    }

    fn fold(
        &self,
        tool: &ToolShape,
        tool_pose: &Isometry3<f64>,
        tool_velocity: &Vector3<f64>,
        mut sink: impl FnMut(usize, &ShapeContact),
    ) -> Result<ContactSummary, ContactError> {
        check_pose(tool_pose, "tool pose")?;
        check_vector(tool_velocity, "tool velocity")?;
        let center = tool.center(tool_pose);
        let radius = tool.radius();
        let mut summary = ContactSummary {
            wrench: Wrench::zero(Point3::from(tool_pose.translation.vector)),
            count: 0,
            max_depth: 0.0,
        };
        for (id, entry) in self.entries.iter().enumerate() {
            let Some(contact) = contact_at(&entry.shape, radius, &center, tool_velocity)? else {
                continue;
            };
            let force = entry.law.force(&contact);
            summary.wrench.add(&force);
            summary.max_depth = summary.max_depth.max(contact.depth);
            sink(
                summary.count,
                &ShapeContact {
                    shape: id,
                    contact,
                    force,
                },
            );
            summary.count += 1;
        }
        Ok(summary)
    }
}
