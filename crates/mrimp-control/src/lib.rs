//! Controllers for electrically driven arms: the [`Controller`] interface between the simulator
//! and a control law, and the paper's voltage-based model-reference impedance controller.
//!
//! A controller is a discrete-time system at its own period: each tick it receives a
//! [`Measurement`] and writes the motor voltages that the plant holds until the next tick. It sees
//! only measurements and its own nominal model — never the plant.

mod adapted;
pub mod baselines;
pub mod estimates;
mod exp;
pub mod fuzzy;
pub mod impedance;
pub mod linalg;
pub mod noise;
pub mod reference_model;
pub mod signals;
mod sizes;
pub mod so3;
pub mod trajectory;

pub use estimates::{ControlLaw, Estimates};
pub use impedance::{
    axis, ConfigError, ImpedanceConfig, ImpedanceController, Leakage, Posture, Projection,
    TaskSpace, Variant,
};
pub use noise::{NoiseConfig, NoisyController};
pub use reference_model::ImpedanceGains;
pub use signals::Signals;
pub use trajectory::AxisTrajectory;

use std::fmt;

/// What a controller may see at a control tick.
#[derive(Clone, Copy, Debug)]
pub struct Measurement<'a> {
    /// Time t (s).
    pub time: f64,
    /// Joint positions q (rad or m), model order.
    pub q: &'a [f64],
    /// Joint velocities q̇.
    pub qd: &'a [f64],
    /// Armature currents I_a (A).
    pub current: &'a [f64],
    /// Contact force F_e that the tool exerts on the environment, world coordinates (N):
    /// eq. (1)'s F_e and eq. (80)'s `K_e (x − x_e)`, i.e. minus the force acting on the tool.
    pub contact_force: [f64; 3],
}

/// A failure inside a control law (e.g. a singular Jacobian with no damping left).
#[derive(Clone, Debug, PartialEq)]
pub struct ControlError {
    pub time: f64,
    pub message: String,
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "controller at t = {:.6} s: {}", self.time, self.message)
    }
}

impl std::error::Error for ControlError {}

/// A discrete-time voltage controller.
pub trait Controller {
    /// Number of joints n (length of the voltage vector).
    fn num_joints(&self) -> usize;

    /// Control period (s): the simulator calls [`Controller::update`] every period and holds
    /// the voltages in between (zero-order hold).
    fn period(&self) -> f64;

    /// Computes the commanded voltages for this tick into `voltages` (length n). Must not
    /// allocate.
    fn update(&mut self, m: &Measurement<'_>, voltages: &mut [f64]) -> Result<(), ControlError>;

    /// Internal signals after the last update (reference model, errors, estimates), with a
    /// fixed layout, for recording.
    fn signals(&self) -> &Signals;

    /// Whether the caller will read [`Controller::signals`] after the next update (true until
    /// told otherwise). Told false, a law may skip writing the signals that only a record reads;
    /// those [`Signals::is_every_tick`] marks stay current on every tick. The default ignores it
    /// (every signal is always current).
    fn set_signals_wanted(&mut self, _wanted: bool) {}
}
