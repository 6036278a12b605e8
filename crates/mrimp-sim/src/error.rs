//! The error type of the simulator: setup errors and run-time failures.
//!
//! Every run-time failure carries the time `time` at which it was detected and the
//! `last_good_time` of the last plant state that passed every check (finite, below the runaway
//! bounds). Records delivered before the failure stay delivered; the simulator keeps the last
//! good state.

use std::fmt;

use mrimp_contact::ContactError;
use mrimp_control::ControlError;

/// A named quantity of the plant or the controller output, used in [`SimError`] messages.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Quantity {
    /// Joint position q (rad or m).
    JointPosition,
    /// Joint velocity q̇ (rad/s or m/s).
    JointVelocity,
    /// Armature current I_a (A).
    Current,
    /// Voltage commanded by the controller (V), before clipping.
    CommandedVoltage,
}

impl Quantity {
    /// Human-readable name, e.g. `"joint velocity"`.
    pub fn label(self) -> &'static str {
        match self {
            Quantity::JointPosition => "joint position",
            Quantity::JointVelocity => "joint velocity",
            Quantity::Current => "current",
            Quantity::CommandedVoltage => "commanded voltage",
        }
    }

    /// Symbol used in messages, e.g. `"qd"` as in `qd[1]`.
    pub fn symbol(self) -> &'static str {
        match self {
            Quantity::JointPosition => "q",
            Quantity::JointVelocity => "qd",
            Quantity::Current => "I",
            Quantity::CommandedVoltage => "v",
        }
    }
}

/// Everything that can go wrong while setting up or running a simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// Invalid setup: a model without drives, a wrong vector length, a bad disturbance, a
    /// control period that is not a multiple of the substep, …
    Setup(String),
    /// Inverse kinematics of the initial tool position did not converge.
    IkNotConverged {
        /// Name of the frame whose position was solved for.
        frame: String,
        /// Target position (world, m); only the `coordinates` entries were constrained.
        target: [f64; 3],
        /// Which of x, y, z were constrained.
        coordinates: [bool; 3],
        /// Remaining position error (m) over the constrained coordinates.
        residual: f64,
        /// Iterations performed.
        iterations: usize,
    },
    /// A state quantity or a commanded voltage is NaN or infinite.
    NonFinite {
        time: f64,
        last_good_time: f64,
        quantity: Quantity,
        joint: usize,
        value: f64,
    },
    /// |I_a| exceeded the configured bound (see [`crate::RunawayBounds`]).
    CurrentRunaway {
        time: f64,
        last_good_time: f64,
        joint: usize,
        value: f64,
        bound: f64,
    },
    /// |q̇| exceeded the configured bound (see [`crate::RunawayBounds`]).
    VelocityRunaway {
        time: f64,
        last_good_time: f64,
        joint: usize,
        value: f64,
        bound: f64,
    },
    /// The controller's `update` failed.
    Controller {
        time: f64,
        last_good_time: f64,
        source: ControlError,
    },
    /// The contact query failed.
    Contact {
        time: f64,
        last_good_time: f64,
        source: ContactError,
    },
}

impl SimError {
    /// Time (s) at which a run-time failure was detected; `None` for setup and IK errors.
    pub fn time(&self) -> Option<f64> {
        match self {
            SimError::Setup(_) | SimError::IkNotConverged { .. } => None,
            SimError::NonFinite { time, .. }
            | SimError::CurrentRunaway { time, .. }
            | SimError::VelocityRunaway { time, .. }
            | SimError::Controller { time, .. }
            | SimError::Contact { time, .. } => Some(*time),
        }
    }

    /// Time (s) of the last state that passed every check; `None` for setup and IK errors.
    pub fn last_good_time(&self) -> Option<f64> {
        match self {
            SimError::Setup(_) | SimError::IkNotConverged { .. } => None,
            SimError::NonFinite { last_good_time, .. }
            | SimError::CurrentRunaway { last_good_time, .. }
            | SimError::VelocityRunaway { last_good_time, .. }
            | SimError::Controller { last_good_time, .. }
            | SimError::Contact { last_good_time, .. } => Some(*last_good_time),
        }
    }

    pub(crate) fn setup(message: impl Into<String>) -> Self {
        SimError::Setup(message.into())
    }
}

fn describe_non_finite(x: f64) -> &'static str {
    if x.is_nan() {
        "NaN"
    } else if x > 0.0 {
        "+inf"
    } else {
        "-inf"
    }
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Setup(message) => write!(f, "invalid simulation setup: {message}"),
            SimError::IkNotConverged {
                frame,
                target,
                coordinates,
                residual,
                iterations,
            } => {
                write!(
                    f,
                    "inverse kinematics of frame '{frame}' did not converge to the target"
                )?;
                let mut first = true;
                for (k, name) in ["x", "y", "z"].iter().enumerate() {
                    if coordinates[k] {
                        let sep = if first { " " } else { ", " };
                        write!(f, "{sep}{name} = {}", target[k])?;
                        first = false;
                    }
                }
                write!(
                    f,
                    " m (residual {residual:.3e} m after {iterations} iterations; unreachable, \
                     outside the joint limits, or a bad seed)"
                )
            }
            SimError::NonFinite {
                time,
                last_good_time,
                quantity,
                joint,
                value,
            } => write!(
                f,
                "t = {time:.6} s: {} {}[{joint}] is {} (last good state at t = {last_good_time:.6} s)",
                quantity.label(),
                quantity.symbol(),
                describe_non_finite(*value)
            ),
            SimError::CurrentRunaway {
                time,
                last_good_time,
                joint,
                value,
                bound,
            } => write!(
                f,
                "t = {time:.6} s: current I[{joint}] = {value:.6} A exceeds the runaway bound \
                 {bound:.6} A (last good state at t = {last_good_time:.6} s)"
            ),
            SimError::VelocityRunaway {
                time,
                last_good_time,
                joint,
                value,
                bound,
            } => write!(
                f,
                "t = {time:.6} s: joint velocity qd[{joint}] = {value:.6} exceeds the runaway \
                 bound {bound:.6} (last good state at t = {last_good_time:.6} s)"
            ),
            SimError::Controller {
                time,
                last_good_time,
                source,
            } => write!(
                f,
                "t = {time:.6} s: controller failed: {source} (last good state at t = \
                 {last_good_time:.6} s)"
            ),
            SimError::Contact {
                time,
                last_good_time,
                source,
            } => write!(
                f,
                "t = {time:.6} s: contact query failed: {source} (last good state at t = \
                 {last_good_time:.6} s)"
            ),
        }
    }
}

impl std::error::Error for SimError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SimError::Controller { source, .. } => Some(source),
            SimError::Contact { source, .. } => Some(source),
            _ => None,
        }
    }
}
