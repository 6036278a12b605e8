//! Compliant contact between a robot tool and a static environment.
//!
//! This crate answers one question for a simulator: *given where the tool
//! is and how fast its tool point moves, what force does the environment
//! exert on it?* It knows nothing about controllers, time or the robot
//! model; it speaks nalgebra `f64` types and uses [parry3d-f64] for the
//! geometry.
//!
//! # Conventions
//!
//! * **Units**: SI throughout — metres, seconds, newtons, N/m, N·s/m, N·m.
//! * **Frames**: everything a query returns is in the world frame. Shapes
//!   carry a world pose ([`nalgebra::Isometry3`]); the tool shape carries an
//!   offset pose relative to the tool frame, whose world pose is passed to
//!   each query.
//! * **Normal**: a unit vector pointing *out of the environment into the
//!   free side*, i.e. the direction in which the environment pushes the
//!   tool. For a half-space it is the given outward normal.
//! * **Depth**: penetration depth, `> 0` in every returned [`Contact`];
//!   touching (depth exactly 0) or separated is `None`. Depth is measured
//!   along the normal, so the tool's deepest point plus `depth·normal` lies
//!   on the environment's surface.
//! * **Normal velocity**: `v·normal` for the tool point's world velocity `v`
//!   — positive when separating. The penetration rate is its negative
//!   (the environment is static).
//! * **Force**: eq. (21)/(80) of the paper along the normal,
//!   `F = max(0, K_e·depth + B_e·penetration_rate)` ([`ContactLaw`]); the
//!   force vector on the tool is `F·normal`, applied at [`Contact::point`].
//!   It never pulls. Sums over several shapes are [`Wrench`]es whose torque
//!   is taken about the tool frame's origin, ready for `Jᵀ`.
//! * **Errors**: only when something cannot be computed — non-finite input,
//!   a non-unit quaternion, a degenerate shape (rejected when it is built),
//!   a too-short buffer. "No contact" is `Ok(None)`.
//!
//! # Shapes
//!
//! Environment ([`EnvShape`]): half-space (a wall), box, ball, and capsule
//! with its axis along its **local z** axis. Tool ([`ToolShape`]): a point
//! (default) or a small ball, with an offset pose on the tool frame.
//!
//! # Link shapes
//!
//! Contact on any link, not only the tool: [`LinkShape`] (box, cylinder, ball,
//! capsule; the primitives of a URDF's `<collision>`) on a body, queried with
//! [`link_contact`] against one environment shape. Same conventions (normal
//! out of the environment, depth `> 0`, force of eq. (21) that never pulls);
//! the supported pairs are listed in the [`link`] module.
//!
//! # The paper's wall
//!
//! Simulation 1 puts a wall at `x_e = 1.29 m` with `K_e = 1e5 N/m`; the
//! robot works at `x < 1.29 m`, so the wall is the half-space `x ≥ 1.29`
//! with outward normal −x and pushes the tool along −x:
//!
//! ```
//! use mrimp_contact::{contact, paper, ToolShape};
//! use nalgebra::{Isometry3, Vector3};
//!
//! let wall = paper::wall();
//! let law = paper::law();
//! let tool = ToolShape::point();
//! // Tool point 1 mm inside the wall, pressing on at 1 cm/s.
//! let pose = Isometry3::translation(1.291, 1.259, 0.0);
//! let c = contact(&wall, &tool, &pose, &Vector3::new(0.01, 0.0, 0.0))?
//!     .expect("1 mm inside the wall");
//! assert!((c.depth - 1.0e-3).abs() < 1e-15);
//! assert_eq!(c.normal.into_inner(), -Vector3::x());
//! let f = law.force(&c);
//! assert!((f.force.x + 100.0).abs() < 1e-9); // K_e·depth = 100 N along −x
//! # Ok::<(), mrimp_contact::ContactError>(())
//! ```
//!
//! For several shapes use an [`Environment`]: [`Environment::wrench`]
//! returns the total wrench, [`Environment::query_into`] also fills a
//! caller-owned buffer with every contact; neither allocates.
//!
//! # parry 0.31 notes
//!
//! The environment shape is always parry's first argument: that is the
//! workaround for parry 0.31.1's wrong `contact(ball, half_space)` result
//! (see the [`query`] module docs for this and for why a point tool is a
//! ball of radius 0).
//!
//! [parry3d-f64]: https://docs.rs/parry3d-f64

mod convert;
mod cores;
pub mod environment;
pub mod error;
pub mod law;
pub mod link;
pub mod query;
pub mod shapes;

pub use cores::prepare_thread;
pub use environment::{ContactSummary, Environment, ShapeContact, ShapeId};
pub use error::ContactError;
pub use law::{ContactForce, ContactLaw, Wrench};
pub use link::{link_contact, LinkContact, LinkGeometry, LinkShape};
pub use query::{contact, Contact};
pub use shapes::{EnvGeometry, EnvShape, ToolGeometry, ToolShape};

/// The environment of the paper's Simulation 1 (eq. (80)).
pub mod paper {
    use crate::{ContactLaw, EnvShape};

    /// `x_e`: the wall's position along world x (m).
    pub const WALL_X: f64 = 1.29;
    /// `K_e` along the wall normal (N/m); the tangential entry is 0.
    pub const STIFFNESS: f64 = 1.0e5;

    /// The wall: the half-space `x ≥ WALL_X`, outward normal −x.
    pub fn wall() -> EnvShape {
        EnvShape::wall_at_x(WALL_X)
    }

    /// The spring `K_e = STIFFNESS`, no damping.
    pub fn law() -> ContactLaw {
        ContactLaw::spring_const(STIFFNESS)
    }
}
