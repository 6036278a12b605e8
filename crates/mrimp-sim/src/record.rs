//! What the simulator reports: one [`TickRecord`] per control tick and contact events.

use serde::Serialize;

/// Contact onset or loss.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum ContactEventKind {
    /// The tool starts penetrating some shape.
    Onset,
    /// The tool no longer penetrates any shape.
    Loss,
}

/// A change of the contact state, detected at substep resolution: `time` is the first substep
/// boundary (or tick) whose state shows the new contact state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ContactEvent {
    pub kind: ContactEventKind,
    /// Time (s).
    pub time: f64,
}

/// The view delivered to the caller's callback once per control tick k, at time
/// `t_k = k·T`: the state the controller measured, the voltage it commanded for
/// `[t_k, t_{k+1})`, and its signals after that update. Borrowed; copy what you keep.
#[derive(Clone, Copy, Debug)]
pub struct TickRecord<'a> {
    /// Tick index k (0 for the initial state).
    pub tick: u64,
    /// t_k (s).
    pub time: f64,
    /// q(t_k).
    pub q: &'a [f64],
    /// q̇(t_k).
    pub qd: &'a [f64],
    /// I_a(t_k) (A).
    pub current: &'a [f64],
    /// Controller output (V), before the supply limit.
    pub commanded_voltage: &'a [f64],
    /// Voltage held at the motor terminals over the tick (V): commanded clipped to ±u_max.
    pub applied_voltage: &'a [f64],
    /// φ(t_k) (V), eq. (3).
    pub disturbance: &'a [f64],
    /// World position of the tool point (m).
    pub tool_position: [f64; 3],
    /// World velocity of the tool point (m/s).
    pub tool_velocity: [f64; 3],
    /// Force of the tool **on** the environment, world frame (N): eq. (1)/(80)'s F_e, the same
    /// value the controller's measurement carried.
    pub contact_force: [f64; 3],
    /// Whether any shape is penetrated at t_k.
    pub in_contact: bool,
    /// Number of shapes penetrated at t_k.
    pub contact_count: usize,
    /// Deepest penetration at t_k (m), 0 without contact.
    pub max_depth: f64,
    /// Per link with collision shapes ([`crate::LinkContacts::links`] order): the total normal
    /// force on it at t_k (N). Empty without link contacts. Not part of `contact_force`.
    pub link_contact_forces: &'a [f64],
    /// The controller's `signals().values()` after this tick's update. On ticks outside
    /// [`crate::Simulator::with_signal_period`] only the signals marked
    /// [`mrimp_control::Signals::is_every_tick`] are current.
    pub signals: &'a [f64],
    /// Contact events detected in `(t_{k−1}, t_k]` (substep resolution), oldest first.
    pub events: &'a [ContactEvent],
}
