//! The electrically driven arm of the MRIMP paper as a plant, and the loop that runs a
//! discrete-time voltage controller against it.
//!
//! # Plant (eqs. (1)–(3), (6)–(8))
//!
//! State `z = (q, q̇, I_a)` ([`PlantState`]). Per joint i with drive i:
//!
//! ```text
//! L İ_a = v_applied − R I_a − K_b r⁻¹ q̇ − φ(t)                                     (3)
//! (D + J_m/r²) q̈ + C q̇ + G = K_m r⁻¹ I_a − B_m r⁻² q̇ + Jᵀ w_tool [− URDF damping/friction]
//! ```
//!
//! where `w_tool` is the contact wrench **on** the tool (so `Jᵀ w_tool = −Jᵀ F_e` with eq. (1)'s
//! `F_e` the force on the environment), `v_applied` the commanded voltage clipped to `±u_max`,
//! and `φ(t)` a [`Disturbance`] entering with the sign printed in eq. (3). See [`plant`].
//!
//! Links other than the tool may touch the environment too ([`link_contact`]: the URDF's
//! collision primitives, each force applied through its body's point Jacobian). Those forces
//! are disturbances to the controller: the measured contact force stays the tool's.
//!
//! # Simulation
//!
//! [`Simulator`] calls the [`mrimp_control::Controller`] once per period, holds its voltage
//! (zero-order hold) and integrates `k` fixed RK4 substeps per tick ([`integrator`] documents the
//! stability analysis; [`stability::check_substep`] warns when the substep is too coarse).
//! After every tick the caller's callback gets a [`TickRecord`]; [`RunSummary`] collects totals
//! and extremes; failures are typed [`SimError`]s naming time and quantity.
//!
//! ```no_run
//! # use mrimp_sim::*;
//! # fn demo(model: mrimp_dynamics::Model, env: mrimp_contact::Environment,
//! #         controller: &mut dyn mrimp_control::Controller) -> Result<(), SimError> {
//! let ee = model.frame_index("ee").unwrap();
//! let q0 = ik::solve_position(&model, ee, [-0.059, 1.259, 0.0], &[0.5, 1.0],
//!                             &ik::IkOptions::with_coordinates(ik::XY))?;
//! let step = Disturbance::Step { amplitude: 4.0, start: 1.5 };
//! let plant = Plant::new(model, env, ee, mrimp_contact::ToolShape::point(), vec![step; 2])?;
//! let mut sim = Simulator::new(plant, PlantState::at_rest(q0), 1)?;
//! let summary = sim.run(controller, 10.0, |record| { let _ = record.contact_force; })?;
//! # let _ = summary; Ok(()) }
//! ```
//!
//! Units are SI; joint order is model order; world-frame vectors.

mod bounds;
pub mod disturbance;
pub mod error;
pub mod ik;
pub mod integrator;
pub mod link_contact;
pub mod plant;
pub mod record;
pub mod simulator;
pub mod stability;
pub mod state;
pub mod summary;

pub use disturbance::Disturbance;
pub use error::{Quantity, SimError};
pub use integrator::Rk4;
pub use link_contact::{LinkContacts, LinkShapeOnBody, LinkWorkspace};
pub use plant::{ContactSample, Plant, PlantOptions, StateDerivative, Workspace};
pub use record::{ContactEvent, ContactEventKind, TickRecord};
pub use simulator::{substeps_for, RunawayBounds, Simulator, DEFAULT_EVENT_CAPACITY};
pub use stability::StepWarning;
pub use state::{InitialCondition, PlantState};
pub use summary::RunSummary;
