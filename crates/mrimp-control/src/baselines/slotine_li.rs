//! Torque-level adaptive impedance control after Slotine & Li (1987, "On the adaptive control
//! of robot manipulators", IJRR 6(3)), with the paper's reference model as the target:
//!
//! ```text
//! e = x − x_m,  ẋ_r = ẋ_m − k₁ e,  ẍ_r = ẍ_m − k₁ ė          (33), (44), (45) of the paper
//! q̇_r = J⁻¹ ẋ_r,  q̈_r = J⁻¹ (ẍ_r − J̇ q̇_r),  s = q̇ − q̇_r     (49), (50)
//! τ* = Y(q, q̇, q̇_r, q̈_r) θ̂ + Jᵀ F_e − Jᵀ K_D J s
//! θ̂̇ = −Γ Yᵀ s
//! ```
//!
//! Y is the Slotine-Li regressor of the rigid body (`Y θ = D q̈_r + C q̇_r + G`, 10 inertial
//! parameters per body), θ̂(0) = scale·θ(nominal), Γ = γ I; F_e is the measured contact force
//! (eq. 1). The torque goes to the motors through the [`CurrentLoop`]; rotor inertia and
//! damping are compensated there with nominal data, not adapted. Unlike the paper's law, the
//! motor electrics are outside the adaptation (the current loop is assumed ideal).

use mrimp_dynamics::regressor::{
    inertial_parameter_names, inertial_parameters, slotine_li_regressor,
};
use mrimp_dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector};

use super::task::{check_task, TaskState};
use super::{non_negative, per_axis, positive, CurrentLoop};
use crate::linalg::damped_right_inverse_apply;
use crate::reference_model::ReferenceAxis;
use crate::{
    AxisTrajectory, ConfigError, ControlError, Controller, Estimates, ImpedanceGains, Measurement,
    Signals, TaskSpace,
};

/// Settings of [`SlotineLiController`] (m task coordinates).
#[derive(Clone, Debug)]
pub struct SlotineLiConfig {
    pub period: f64,
    pub task: TaskSpace,
    pub trajectory: Vec<AxisTrajectory>,
    /// M_R, B_R, K_R of the reference model (eq. 25).
    pub impedance: Vec<ImpedanceGains>,
    /// k₁ (1/s), eq. (33).
    pub k1: Vec<f64>,
    /// K_D per task axis (N·s/m).
    pub kd: Vec<f64>,
    /// γ of Γ = γ I.
    pub gamma: f64,
    /// θ̂(0) = scale·θ(nominal).
    pub initial_parameter_scale: f64,
    pub jacobian_damping: f64,
    /// k_c of the current loop (V/A); None = L/(2T).
    pub current_gain: Option<f64>,
    pub saturate: bool,
}

/// See the module docs.
pub struct SlotineLiController {
    model: Model,
    data: Data,
    cfg: SlotineLiConfig,
    reference: Vec<ReferenceAxis>,
    task: TaskState,
    current_loop: CurrentLoop,
    theta: DVector<f64>,
    names: Vec<String>,
    e: DVector<f64>,
    xr_dot: DVector<f64>,
    xr_ddot: DVector<f64>,
    task_tmp: DVector<f64>,
    qd_r: DVector<f64>,
    qdd_r: DVector<f64>,
    s: DVector<f64>,
    tau: DVector<f64>,
    joint_tmp: DVector<f64>,
    rate: DVector<f64>,
    jjt: DMatrix<f64>,
    solve_tmp: DVector<f64>,
    signals: Signals,
    idx: [usize; 5],
}

impl SlotineLiController {
    pub fn new(model: Model, cfg: SlotineLiConfig) -> Result<Self, ConfigError> {
        check_task(&model, &cfg.task)?;
        let (n, m) = (model.nv(), cfg.task.axes.len());
        per_axis("k1", &cfg.k1, m)?;
        per_axis("kd", &cfg.kd, m)?;
        positive("period", cfg.period)?;
        non_negative("gamma", cfg.gamma)?;
        positive("initial_parameter_scale", cfg.initial_parameter_scale)?;
        non_negative("jacobian_damping", cfg.jacobian_damping)?;
        for (name, len) in [
            ("trajectory", cfg.trajectory.len()),
            ("impedance", cfg.impedance.len()),
        ] {
            if len != m {
                return Err(ConfigError(format!(
                    "{name} has {len} entries for {m} task coordinates"
                )));
            }
        }
        for (k, t) in cfg.trajectory.iter().enumerate() {
            t.validate()
                .map_err(|e| ConfigError(format!("trajectory[{k}]: {e}")))?;
        }
        for (k, g) in cfg.impedance.iter().enumerate() {
            positive(&format!("impedance[{k}].mass"), g.mass)?;
        }
        if let Some(g) = cfg.current_gain {
            non_negative("current_gain", g)?;
        }
        let theta = inertial_parameters(&model) * cfg.initial_parameter_scale;
        let p = theta.len();
        let reference = cfg
            .trajectory
            .iter()
            .zip(&cfg.impedance)
            .map(|(t, g)| ReferenceAxis::new(*g, t, 0.0))
            .collect();
        let mut signals = Signals::new();
        let idx = [
            signals.add_vector("x", m, "m"),
            signals.add_vector("x_d", m, "m"),
            signals.add_vector("x_m", m, "m"),
            signals.add_vector("e", m, "m"),
            signals.add_vector("tau_cmd", n, "N·m"),
        ];
        Ok(Self {
            data: Data::new(&model),
            names: inertial_parameter_names(&model),
            current_loop: CurrentLoop::new(&model, cfg.period, cfg.current_gain, cfg.saturate),
            task: TaskState::new(m, n),
            theta,
            e: DVector::zeros(m),
            xr_dot: DVector::zeros(m),
            xr_ddot: DVector::zeros(m),
            task_tmp: DVector::zeros(m),
            qd_r: DVector::zeros(n),
            qdd_r: DVector::zeros(n),
            s: DVector::zeros(n),
            tau: DVector::zeros(n),
            joint_tmp: DVector::zeros(n),
            rate: DVector::zeros(p),
            jjt: DMatrix::zeros(m, m),
            solve_tmp: DVector::zeros(m),
            reference,
            model,
            cfg,
            signals,
            idx,
        })
    }

    fn singular(t: f64) -> ControlError {
        ControlError {
            time: t,
            message: "task Jacobian is singular (set jacobian_damping > 0)".into(),
        }
    }
}

impl Controller for SlotineLiController {
    fn num_joints(&self) -> usize {
        self.model.nv()
    }

    fn period(&self) -> f64 {
        self.cfg.period
    }

    fn update(&mut self, m: &Measurement<'_>, voltages: &mut [f64]) -> Result<(), ControlError> {
        let (t, dt, n) = (m.time, self.cfg.period, self.model.nv());
        self.task
            .update(&self.model, &mut self.data, &self.cfg.task, m.q, m.qd);
        for r in 0..self.e.len() {
            let axis = self.cfg.task.axes[r];
            let reference = &self.reference[r];
            let traj = &self.cfg.trajectory[r];
            let (x_m, xm_dot) = (reference.position, reference.velocity);
            let xm_ddot = reference.acceleration(traj, t, x_m, xm_dot, m.contact_force[axis]);
            let k1 = self.cfg.k1[r];
            let e = self.task.x[r] - x_m;
            let e_dot = self.task.xdot[r] - xm_dot;
            self.e[r] = e;
            self.xr_dot[r] = xm_dot - k1 * e;
            self.xr_ddot[r] = xm_ddot - k1 * e_dot;
        }
        let lambda = self.cfg.jacobian_damping;
        let jac = &self.task.jac;
        if !damped_right_inverse_apply(
            jac,
            &self.xr_dot,
            lambda,
            &mut self.jjt,
            &mut self.solve_tmp,
            &mut self.qd_r,
        ) {
            return Err(Self::singular(t));
        }
        self.task.jac_dot.mul_to(&self.qd_r, &mut self.task_tmp);
        self.task_tmp.neg_mut();
        self.task_tmp += &self.xr_ddot;
        if !damped_right_inverse_apply(
            jac,
            &self.task_tmp,
            lambda,
            &mut self.jjt,
            &mut self.solve_tmp,
            &mut self.qdd_r,
        ) {
            return Err(Self::singular(t));
        }
        for i in 0..n {
            self.s[i] = m.qd[i] - self.qd_r[i];
        }
        let y = slotine_li_regressor(
            &self.model,
            &mut self.data,
            m.q,
            m.qd,
            self.qd_r.as_slice(),
            self.qdd_r.as_slice(),
        );
        y.mul_to(&self.theta, &mut self.tau);
        // adaptation θ̂̇ = −Γ Yᵀ s (explicit Euler over the tick)
        y.tr_mul_to(&self.s, &mut self.rate);
        self.theta.axpy(-dt * self.cfg.gamma, &self.rate, 1.0);
        // + Jᵀ F_e − Jᵀ K_D J s
        let jac = &self.task.jac;
        jac.mul_to(&self.s, &mut self.task_tmp);
        for r in 0..self.task_tmp.len() {
            let axis = self.cfg.task.axes[r];
            self.task_tmp[r] = m.contact_force[axis] - self.cfg.kd[r] * self.task_tmp[r];
        }
        jac.tr_mul_to(&self.task_tmp, &mut self.joint_tmp);
        self.tau += &self.joint_tmp;
        self.current_loop.voltages(
            self.tau.as_slice(),
            m.qd,
            self.qdd_r.as_slice(),
            m.current,
            voltages,
        );
        if let Some(i) = voltages.iter().position(|v| !v.is_finite()) {
            return Err(ControlError {
                time: t,
                message: format!("commanded voltage v[{i}] is not finite"),
            });
        }
        for r in 0..self.e.len() {
            let (x_d, _, _) = self.cfg.trajectory[r].eval(t);
            self.signals.set(self.idx[0] + r, self.task.x[r]);
            self.signals.set(self.idx[1] + r, x_d);
            self.signals
                .set(self.idx[2] + r, self.reference[r].position);
            self.signals.set(self.idx[3] + r, self.e[r]);
        }
        self.signals.set_slice(self.idx[4], self.tau.as_slice());
        for r in 0..self.reference.len() {
            let axis = self.cfg.task.axes[r];
            self.reference[r].advance(&self.cfg.trajectory[r], t, dt, m.contact_force[axis]);
        }
        Ok(())
    }

    fn signals(&self) -> &Signals {
        &self.signals
    }
}

impl Estimates for SlotineLiController {
    fn parameter_names(&self) -> &[String] {
        &self.names
    }
    fn parameter_estimates(&self) -> &[f64] {
        self.theta.as_slice()
    }
}
