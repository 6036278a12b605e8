//! Rigid-body core of mrimp: spatial algebra, an immutable [`Model`] of a fixed-base tree with
//! per-joint [`Drive`]s, a preallocated [`Data`] workspace, and one module per algorithm, each a
//! free function `(&Model, &mut Data, inputs)` that allocates nothing and writes a documented
//! field of [`Data`].
//!
//! Conventions (see `docs/conventions.md`): SI units; joint order = model order (URDF tree
//! order); spatial vectors `(ang, lin)`; Jacobians world-aligned, rows angular then linear;
//! inertial parameters 10 per body `[m, m·c, I about the body origin]`.
//!
//! Fast paths, chosen per model at [`ModelBuilder::build`] and taken inside the same public
//! functions (same outputs, kinematics fields included, to rounding):
//! * joints about/along ±x, ±y, ±z mix two columns of the placement instead of applying a
//!   general rotation, and their world subspace is a column of the world rotation;
//! * a planar model (every joint revolute about ±z, every placement rotated about z only, like
//!   the two-link arm) gets D and the regressors from 3-DOF in-plane algebra (`planar.rs`);
//! * a placement rotated by multiples of π/2 (a signed permutation, within 1e-15) turns the
//!   parent's world rotation by permuting its columns instead of a 3×3 product;
//! * an unbranched chain skips zeroing D (every entry is written).
//!
//! CRBA and ABA work in world coordinates (each body inertia moved to the world once, children
//! added to parents without transforms); ABA keeps articulated inertias as 21 numbers.
//!
//! Joint angles go through a branch-free `sin_cos` ([`trig`], within 2 ulp of libm).
//! Unit tests compare each fast path with the general code on random models.

pub mod aba;
mod articulated;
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
mod planar_jacobian;
pub mod planar_pass;
pub mod regressor;
pub mod rnea;
pub mod spatial;
mod structure;
pub mod trig;

pub mod random;

#[cfg(test)]
mod fast_path_tests;

pub use data::Data;
pub use drive::Drive;
pub use model::{Frame, Joint, JointKind, JointLimits, Model, ModelBuilder, ModelError};
pub use spatial::{Force, Inertia, Motion, Transform};
