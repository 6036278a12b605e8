//! Baseline controllers to compare the paper's law against (`docs/controller.md`, §
//! "Baselines"). The two voltage-level baselines — the paper's law without the fuzzy estimator,
//! and without any adaptation — are [`crate::ImpedanceController`] with switches off; the two
//! torque-level ones live here and reach the motors through [`CurrentLoop`]:
//!
//! - [`SlotineLiController`]: adaptive impedance control in the sense of Slotine & Li (1987),
//!   tracking the same reference model x_m as the paper (eq. 26) with the rigid-body regressor;
//! - [`PdGravityController`]: task-space PD with gravity compensation (Takegaki & Arimoto 1981),
//!   i.e. stiffness control with K_R and B_R of the impedance as gains.

mod current_loop;
mod pd;
mod slotine_li;
mod task;

pub use current_loop::CurrentLoop;
pub use pd::{PdGravityConfig, PdGravityController};
pub use slotine_li::{SlotineLiConfig, SlotineLiController};

pub(crate) use crate::impedance::{non_negative, positive};
use crate::ConfigError;

fn per_axis(name: &str, v: &[f64], m: usize) -> Result<(), ConfigError> {
    if v.len() != m {
        return Err(ConfigError(format!(
            "{name} has {} entries for {m} task coordinates",
            v.len()
        )));
    }
    for (k, &x) in v.iter().enumerate() {
        non_negative(&format!("{name}[{k}]"), x)?;
    }
    Ok(())
}
