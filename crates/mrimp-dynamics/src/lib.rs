//! Rigid-body core of mrimp: spatial algebra, an immutable [`Model`] of a fixed-base tree with
//! per-joint [`Drive`]s, a preallocated [`Data`] workspace, and one module per algorithm, each a
//! free function `(&Model, &mut Data, inputs)` that allocates nothing and writes a documented
//! field of [`Data`].
//!
//! Conventions (see `docs/conventions.md`): SI units; joint order = model order (URDF tree
//! order); spatial vectors `(ang, lin)`; Jacobians world-aligned, rows angular then linear;
//! inertial parameters 10 per body `[m, m·c, I about the body origin]`.

pub mod aba;
pub mod base_parameters;
pub mod coriolis;
pub mod crba;
pub mod data;
pub mod drive;
pub mod energy;
pub mod jacobian;
pub mod kinematics;
pub mod model;
mod planar;
pub mod regressor;
pub mod rnea;
pub mod spatial;
mod structure;
mod trig;

pub mod random;

pub use data::Data;
pub use drive::Drive;
pub use model::{Frame, Joint, JointKind, JointLimits, Model, ModelBuilder, ModelError};
pub use spatial::{Force, Inertia, Motion, Transform};
