//! Task-space PD with gravity compensation (Takegaki & Arimoto, 1981):
//!
//! ```text
//! τ* = Jᵀ (K_p (x_d − x) + K_d (ẋ_d − ẋ)) + G(q)
//! ```
//!
//! with G from the nominal model, fed through the [`CurrentLoop`]. With K_p = K_R and
//! K_d = B_R it is the static part of the target impedance (eq. 25) without inertia shaping,
//! without the force feedback of the reference model and without adaptation.

use mrimp_dynamics::rnea::gravity;
use mrimp_dynamics::{Data, Model};
use nalgebra::DVector;

use super::task::{check_task, TaskState};
use super::{non_negative, per_axis, positive, CurrentLoop};
use crate::{
    AxisTrajectory, ConfigError, ControlError, Controller, Estimates, Measurement, Signals,
    TaskSpace,
};

/// Settings of [`PdGravityController`] (m task coordinates).
#[derive(Clone, Debug)]
pub struct PdGravityConfig {
    pub period: f64,
    pub task: TaskSpace,
    pub trajectory: Vec<AxisTrajectory>,
    /// K_p per task axis (N/m).
    pub kp: Vec<f64>,
    /// K_d per task axis (N·s/m).
    pub kd: Vec<f64>,
    /// k_c of the current loop (V/A); None = L/(2T).
    pub current_gain: Option<f64>,
    pub saturate: bool,
}

/// See the module docs.
pub struct PdGravityController {
    model: Model,
    data: Data,
    cfg: PdGravityConfig,
    task: TaskState,
    current_loop: CurrentLoop,
    force: DVector<f64>,
    tau: DVector<f64>,
    zeros: Vec<f64>,
    signals: Signals,
    idx: (usize, usize, usize),
}

impl PdGravityController {
    pub fn new(model: Model, cfg: PdGravityConfig) -> Result<Self, ConfigError> {
        check_task(&model, &cfg.task)?;
        let (n, m) = (model.nv(), cfg.task.axes.len());
        per_axis("kp", &cfg.kp, m)?;
        per_axis("kd", &cfg.kd, m)?;
        positive("period", cfg.period)?;
        if cfg.trajectory.len() != m {
            return Err(ConfigError(format!(
                "trajectory has {} entries for {m} task coordinates",
                cfg.trajectory.len()
            )));
        }
        for (k, t) in cfg.trajectory.iter().enumerate() {
            t.validate()
                .map_err(|e| ConfigError(format!("trajectory[{k}]: {e}")))?;
        }
        if let Some(g) = cfg.current_gain {
            non_negative("current_gain", g)?;
        }
        let current_loop = CurrentLoop::new(&model, cfg.period, cfg.current_gain, cfg.saturate);
        let mut signals = Signals::new();
        let idx = (
            signals.add_vector("x", m, "m"),
            signals.add_vector("x_d", m, "m"),
            signals.add_vector("tau_cmd", n, "N·m"),
        );
        Ok(Self {
            data: Data::new(&model),
            task: TaskState::new(m, n),
            force: DVector::zeros(m),
            tau: DVector::zeros(n),
            zeros: vec![0.0; n],
            model,
            cfg,
            current_loop,
            signals,
            idx,
        })
    }
}

impl Controller for PdGravityController {
    fn num_joints(&self) -> usize {
        self.model.nv()
    }

    fn period(&self) -> f64 {
        self.cfg.period
    }

    fn update(&mut self, m: &Measurement<'_>, voltages: &mut [f64]) -> Result<(), ControlError> {
        self.task
            .update(&self.model, &mut self.data, &self.cfg.task, m.q, m.qd);
        for r in 0..self.force.len() {
            let (x_d, xd_d, _) = self.cfg.trajectory[r].eval(m.time);
            self.force[r] = self.cfg.kp[r] * (x_d - self.task.x[r])
                + self.cfg.kd[r] * (xd_d - self.task.xdot[r]);
            self.signals.set(self.idx.0 + r, self.task.x[r]);
            self.signals.set(self.idx.1 + r, x_d);
        }
        self.task.jac.tr_mul_to(&self.force, &mut self.tau);
        self.tau += gravity(&self.model, &mut self.data, m.q);
        self.signals.set_slice(self.idx.2, self.tau.as_slice());
        self.current_loop
            .voltages(self.tau.as_slice(), m.qd, &self.zeros, m.current, voltages);
        if let Some(i) = voltages.iter().position(|v| !v.is_finite()) {
            return Err(ControlError {
                time: m.time,
                message: format!("commanded voltage v[{i}] is not finite"),
            });
        }
        Ok(())
    }

    fn signals(&self) -> &Signals {
        &self.signals
    }
}

impl Estimates for PdGravityController {}
