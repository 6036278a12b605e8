//! The error type of this crate.

use thiserror::Error;

/// Why a shape, a law or a query could not be built or computed.
///
/// "No contact" is never an error: queries return `Ok(None)` for it.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum ContactError {
    /// An input (pose, velocity, dimension, gain) contains NaN or ±∞.
    #[error("non-finite {what}")]
    NonFinite {
        /// Which input.
        what: &'static str,
    },
    /// A pose's rotation quaternion is not unit
    /// (`|‖q‖² − 1| >` [`crate::shapes::UNIT_NORM_TOLERANCE`]).
    #[error("rotation of {what} is not a unit quaternion (|q|^2 = {norm_squared})")]
    NonUnitRotation {
        /// Which pose.
        what: &'static str,
        /// The offending squared norm.
        norm_squared: f64,
    },
    /// A shape has a non-positive size, or a half-space a zero normal.
    #[error("degenerate {what}: {reason}")]
    DegenerateShape {
        /// Which shape.
        what: &'static str,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A contact-law gain is negative.
    #[error("invalid contact law: {what} = {value} must be >= 0")]
    NegativeGain {
        /// `"stiffness"` or `"damping"`.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// The caller's contact buffer is shorter than the number of shapes.
    #[error("contact buffer holds {capacity} entries, the environment has {needed} shapes")]
    BufferTooSmall {
        /// Number of shapes in the environment.
        needed: usize,
        /// Length of the buffer passed in.
        capacity: usize,
    },
    /// A capsule's axis (or, against a capsule, a box's or cylinder's solid) is inside the
    /// other shape: the penetration exceeds the swept radius, where the rounded-core contact of
    /// [`crate::link`] is no longer defined.
    #[error(
        "penetration deeper than the capsule's radius (the shapes' cores overlap): the contact \
         force would be far beyond any realistic load; check the obstacle's pose and the gains"
    )]
    CoresOverlap,
    /// parry has no contact routine for the shape pair (not expected for
    /// the shapes this crate builds).
    #[error("parry3d does not support this shape pair")]
    Unsupported,
}
