//! The voltage-based model-reference impedance controller with an adaptive fuzzy uncertainty
//! estimator (Sections 3–5), for n joints and m task coordinates of a tool frame.
//!
//! Per tick, with the measurement at t and the controller's own nominal model:
//! 1. x, J, J̇ of the selected task coordinates; ẋ = J q̇ (eq. 4);
//! 2. reference model state (x_m, ẋ_m) and ẍ_m from eq. (26) with the measured F_e;
//! 3. e = x − x_m (34), Ξ = ė + k₁e (33), ẋ_r = ẋ_m − k₁e (44), ẍ_r = ẍ_m − k₁ė (45);
//! 4. q̇_r = J⁻¹ẋ_r (49), q̈_r = J⁻¹(ẍ_r − J̇q̇_r) (50);
//! 5. voltage-level regressor Y(q, q̇, q̇_r, q̈_r) reduced to the adapted parameters (51);
//! 6. fuzzy estimate μ̂ (18) from I_a, q̇ and v(t − ε);
//! 7. robustifying term v₁ (59) and the control law (53);
//! 8. adaptation laws (63)–(65) and the reference model advanced to t + T.
//!
//! [`Variant::Paper`] implements 7–8 as printed, feeding the task-space Ξ into joint-space
//! voltages and adaptation laws. [`Variant::Consistent`] uses the joint-space sliding variable
//! s = q̇ − q̇_r, for which the Lyapunov argument of `docs/controller.md` holds.

// Index loops here mirror the equations' subscripts (row i, rule l) over several arrays.
#![allow(clippy::needless_range_loop)]

use mrimp_dynamics::base_parameters::BaseParameters;
use mrimp_dynamics::jacobian::{
    frame_jacobian_time_derivative_and_origin, planar_frame_rates, PlanarFrameRates,
};
use mrimp_dynamics::kinematics::frame_placement;
use mrimp_dynamics::regressor::{
    planar_slotine_li_regressor_from_kinematics, planar_slotine_li_regressor_from_rates,
    slotine_li_regressor_from_kinematics, voltage_parameters,
};
use mrimp_dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

use crate::adapted::AdaptedColumns;
use crate::fuzzy::{self, FuzzySets, RULES};
use crate::linalg::{self, GramFactor};
use crate::reference_model::{ImpedanceGains, ReferenceAxis, ReferenceOrientation};
use crate::so3;
use crate::trajectory::{AxisTrajectory, TrajectorySampler};
use crate::{ControlError, Controller, Measurement, Signals};

/// Which form of the stability argument the law follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variant {
    /// Eqs. (53), (59), (63)–(65) as printed (requires m = n).
    Paper,
    /// Joint-space sliding variable s = q̇ − q̇_r with the task gains mapped through J
    /// (`docs/controller.md`).
    Consistent,
}

/// σ-modification (leakage) rates; zero disables each.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Leakage {
    /// Pulls P̂ towards P̂(0): `Ṗ̂ −= Γ σ_P (P̂ − P̂(0))`.
    pub parameters: f64,
    /// Pulls ψ̂ towards 0: `ψ̂̇ −= γ_f σ_ψ ψ̂`.
    pub fuzzy: f64,
    /// Pulls η̂ towards 0: `η̂̇ −= γ_η σ_η η̂`.
    pub eta: f64,
}

/// Projection of P̂ onto a box, relative to P̂(0): each entry stays between
/// `lower·|P̂₀|` and `upper·|P̂₀|` around its sign (e.g. 0.5 and 2.0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    pub lower: f64,
    pub upper: f64,
}

/// Codes of the task coordinates in [`TaskSpace::axes`].
pub mod axis {
    /// World position of the tool frame origin: x, y, z.
    pub const X: usize = 0;
    pub const Y: usize = 1;
    pub const Z: usize = 2;
    /// Orientation of the tool frame: the world-frame rotation vector θ of R relative to
    /// R_ref, components [`ORIENTATION`], `ORIENTATION + 1`, `ORIENTATION + 2` (all three,
    /// consecutive, in this order); errors use the log map (`docs/controller.md` §5).
    pub const ORIENTATION: usize = 3;
    /// `JOINT + j`: joint j's own coordinate q_j (an augmented task row e_jᵀ, e.g. the
    /// elbow of a redundant arm, so that m = n for the `paper` variant).
    pub const JOINT: usize = 6;
}

/// Which task coordinates of the tool frame are controlled.
#[derive(Clone, Debug, PartialEq)]
pub struct TaskSpace {
    /// Frame index in the controller's model.
    pub frame: usize,
    /// Task coordinates, m of them, coded as in [`axis`]: 0–2 world position, 3–5 the
    /// orientation block, 6 + j joint j.
    pub axes: Vec<usize>,
}

/// Null-space posture term for a redundant task (m < n), `docs/controller.md` §6:
/// `q̇_r += (1 − J⁺J) z`, `z = −k_p (q − q_p)`, `q̈_r += (1 − J⁺J) ż`, `ż = −k_p q̇`.
#[derive(Clone, Debug, PartialEq)]
pub struct Posture {
    /// q_p (n).
    pub joint_positions: Vec<f64>,
    /// k_p (1/s), ≥ 0.
    pub gain: f64,
}

/// Every setting of the controller; sizes: m = `task.axes.len()`, n joints, p adapted
/// parameters.
#[derive(Clone, Debug)]
pub struct ImpedanceConfig {
    pub variant: Variant,
    /// Control period T (s).
    pub period: f64,
    pub task: TaskSpace,
    /// x_d per task axis (m).
    pub trajectory: Vec<AxisTrajectory>,
    /// M_R, B_R, K_R per task axis (m), eq. (25).
    pub impedance: Vec<ImpedanceGains>,
    /// k₁ (m), eq. (33).
    pub k1: Vec<f64>,
    /// k₂ (m), eq. (53).
    pub k2: Vec<f64>,
    /// Γ diagonal (p), eq. (63).
    pub gamma: Vec<f64>,
    /// γ_η, eq. (65).
    pub gamma_eta: f64,
    /// σ and δ of v₁, eq. (59).
    pub sigma: f64,
    pub delta: f64,
    /// Delay ε of the fuzzy input v(t − ε) (s), a multiple of the period.
    pub epsilon: f64,
    /// γ_f, eq. (64).
    pub gamma_f: f64,
    /// σ_f of the membership functions, eqs. (13)–(15).
    pub sigma_f: f64,
    /// P̂(0) = scale·P(nominal), the paper's 1.1.
    pub initial_parameter_scale: f64,
    /// Per adapted parameter, P̂_k(0) = s_k·P_k instead of the common scale (Monte Carlo
    /// errors on P̂(0)); empty = every s_k is `initial_parameter_scale`.
    pub initial_parameter_scales: Vec<f64>,
    /// Regrouped parameters to adapt (from the nominal model), e.g.
    /// `BaseParameters::voltage_regrouped(..).retain_nonzero(..)`.
    pub parameters: BaseParameters,
    /// Damping λ of the right inverse `Jᵀ(JJᵀ + λ²)⁻¹`; 0 = exact inverse.
    pub jacobian_damping: f64,
    /// Clip the commanded voltage to ±u_max of the nominal drives (Assumption 3).
    pub saturate: bool,
    pub fuzzy_enabled: bool,
    pub adaptation_enabled: bool,
    pub robust_enabled: bool,
    pub leakage: Leakage,
    pub projection: Option<Projection>,
}

/// A configuration error, naming the setting.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError(pub String);

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ConfigError {}

struct SignalIndex {
    x: usize,
    x_d: usize,
    x_m: usize,
    e: usize,
    xi: usize,
    mu_hat: usize,
    eta_hat: usize,
    psi_norm: usize,
    psi: usize,
    p_hat: usize,
    v1: usize,
    qd_r: usize,
    manipulability: usize,
    damping: usize,
}

/// State of the orientation block: R_ref (taken from the first measurement unless given) and
/// the rotational reference model.
struct OrientationState {
    /// First task row of the block.
    row: usize,
    reference: Option<Matrix3<f64>>,
    model: Option<ReferenceOrientation>,
    /// log(R_m R_refᵀ) at the last tick, for the signals.
    x_m: Vector3<f64>,
}

/// δ e^{−σt} of v₁ (eq. 59) on the tick grid, by the exact identity
/// e^{−σ(t+T)} = e^{−σt}·e^{−σT}: one product per tick instead of an exponential. It is
/// re-anchored with `exp` on the first call, whenever t is not one period T after the last call
/// (within a few ulp of t: a restart, a caller on another grid) and every [`Decay::REANCHOR`]
/// ticks, so the products' rounding stays below REANCHOR·3·2⁻⁵³ ≈ 3.4e-13 relative
/// (`tests::decay_follows_the_exponential`); the rounding of the grid time k·T itself does not
/// accumulate, each product stands for the exact t_anchor + jT.
#[derive(Clone, Copy, Debug)]
struct Decay {
    delta: f64,
    sigma: f64,
    period: f64,
    /// e^{−σT}.
    step: f64,
    /// t and δ e^{−σt} of the last call; products since the last exponential.
    time: f64,
    value: f64,
    run: u32,
}

impl Decay {
    const REANCHOR: u32 = 1024;

    fn new(delta: f64, sigma: f64, period: f64) -> Self {
        Self {
            delta,
            sigma,
            period,
            step: (-sigma * period).exp(),
            time: f64::NAN,
            value: f64::NAN,
            run: 0,
        }
    }

    /// δ e^{−σt}.
    #[inline(always)]
    fn at(&mut self, t: f64) -> f64 {
        let next = (t - (self.time + self.period)).abs() <= 4.0 * f64::EPSILON * t.abs();
        if next && self.run < Self::REANCHOR {
            self.value *= self.step;
            self.run += 1;
        } else {
            self.value = self.delta * (-self.sigma * t).exp();
            self.run = 0;
        }
        self.time = t;
        self.value
    }
}

/// The controller; see the module docs.
pub struct ImpedanceController {
    model: Model,
    data: Data,
    cfg: ImpedanceConfig,
    reference: Vec<ReferenceAxis>,
    p_hat: DVector<f64>,
    p_initial: DVector<f64>,
    p_lower: DVector<f64>,
    p_upper: DVector<f64>,
    /// ψ̂ (n × 27), rule-major: ψ̂_i,l at `n l + i`, so that a rule's step of eq. (64) runs
    /// across the joints in vector lanes; copied into the signals (row-major) when wanted.
    psi: Vec<f64>,
    eta: f64,
    /// Voltage history for v(t − ε), n × d column-major: column k mod d at `n (k mod d)..`.
    history: Vec<f64>,
    delay_ticks: usize,
    /// This tick's column of `history`, k mod d, kept by a compare and reset rather than a
    /// division per tick.
    slot: usize,
    /// 1/row_scale: Λ of the consistent variant.
    lambda: Vec<f64>,
    voltage_limit: Vec<f64>,
    /// |q̇_r,i| beyond which the reference is a runaway ([`REFERENCE_RATE_FACTOR`]).
    qd_r_bound: Vec<f64>,
    /// Manipulability at the first tick, w(0): the scale for "near-singular".
    initial_manipulability: f64,
    // scratch, sized at construction
    x: Vec<f64>,
    xdot: Vec<f64>,
    jac: DMatrix<f64>,
    jac_dot: DMatrix<f64>,
    e: Vec<f64>,
    xi: Vec<f64>,
    xr_dot: Vec<f64>,
    xr_ddot: Vec<f64>,
    qd_r: Vec<f64>,
    qdd_r: Vec<f64>,
    s: Vec<f64>,
    task_tmp: Vec<f64>,
    task_tmp2: Vec<f64>,
    joint_tmp: Vec<f64>,
    joint_tmp2: Vec<f64>,
    /// This tick's factor of J Jᵀ (+ λ²), shared by w and every inverse.
    gram: GramFactor,
    /// (x_d, ẋ_d, ẍ_d) per task row at this tick's t.
    desired: Vec<(f64, f64, f64)>,
    /// Per task row: x_d(t + T) of the last reference-model step, this tick's x_d(t), and the
    /// settled sample of its trajectory.
    samplers: Vec<TrajectorySampler>,
    /// The membership functions of eqs. (13)–(15) for σ_f.
    fuzzy_sets: FuzzySets,
    /// δ e^{−σt} of eq. (59).
    decay: Decay,
    /// ẍ_m per position/joint task row at this tick's t (the reference model's first stage).
    xm_ddot: Vec<f64>,
    /// The adapted columns of Y_v, read from the Slotine-Li regressor.
    adapted: AdaptedColumns,
    mu_hat: Vec<f64>,
    v1: Vec<f64>,
    /// Y_bᵀ w of the adaptation step at the run-time size.
    p_rate: Vec<f64>,
    signals: Signals,
    idx: SignalIndex,
    /// Whether this tick's caller reads every signal ([`Controller::set_signals_wanted`]).
    signals_wanted: bool,
    orientation: Option<OrientationState>,
    posture: Option<Posture>,
    /// w₀ of the manipulability-scheduled damping; 0 = constant damping.
    manipulability_threshold: f64,
    /// w and λ at the last tick; the smallest w seen and when.
    last_manipulability: f64,
    last_damping: f64,
    min_manipulability: (f64, f64),
    null_tmp: Vec<f64>,
}

/// `Ok` for a finite x > 0, else an error naming the setting.
pub(crate) fn positive(name: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(ConfigError(format!(
            "{name} must be positive and finite, got {x}"
        )))
    }
}

/// `Ok` for a finite x ≥ 0, else an error naming the setting.
pub(crate) fn non_negative(name: &str, x: f64) -> Result<(), ConfigError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError(format!(
            "{name} must be ≥ 0 and finite, got {x}"
        )))
    }
}

impl ImpedanceController {
    /// Builds the controller on its own nominal `model` (which must carry drives).
    pub fn new(model: Model, cfg: ImpedanceConfig) -> Result<Self, ConfigError> {
        let n = model.nv();
        let m = cfg.task.axes.len();
        if !model.has_drives() {
            return Err(ConfigError(
                "the controller's model needs drive data".into(),
            ));
        }
        if cfg.task.frame >= model.frames().len() {
            return Err(ConfigError(format!(
                "task frame index {} does not exist",
                cfg.task.frame
            )));
        }
        if m == 0 || m > n {
            return Err(ConfigError(format!(
                "task space has {m} coordinates for {n} joints: need 1 ≤ m ≤ n"
            )));
        }
        if cfg.variant == Variant::Paper && m != n {
            return Err(ConfigError(format!(
                "variant 'paper' needs as many task coordinates as joints (m = n), got m = {m}, n = {n}"
            )));
        }
        let axes = &cfg.task.axes;
        if let Some(&a) = axes.iter().find(|&&a| a >= axis::JOINT + n) {
            return Err(ConfigError(format!(
                "task axis {a} is not 0–2 (position), 3–5 (orientation) or 6 + joint (< {})",
                axis::JOINT + n
            )));
        }
        if let Some(k) = (0..m).find(|&k| axes[..k].contains(&axes[k])) {
            return Err(ConfigError(format!("task axis {} is repeated", axes[k])));
        }
        let orientation_row = axes.iter().position(|&a| a == axis::ORIENTATION);
        let orientation_count = axes
            .iter()
            .filter(|&&a| (axis::ORIENTATION..axis::ORIENTATION + 3).contains(&a))
            .count();
        let block_ok = match orientation_row {
            Some(r) => {
                r + 2 < m
                    && axes[r + 1] == axis::ORIENTATION + 1
                    && axes[r + 2] == axis::ORIENTATION + 2
            }
            None => orientation_count == 0,
        };
        if !block_ok {
            return Err(ConfigError(
                "orientation task coordinates must be all three, consecutive, in the order 3, 4, 5"
                    .into(),
            ));
        }
        for (name, len) in [
            ("trajectory", cfg.trajectory.len()),
            ("impedance", cfg.impedance.len()),
            ("k1", cfg.k1.len()),
            ("k2", cfg.k2.len()),
        ] {
            if len != m {
                return Err(ConfigError(format!(
                    "{name} has {len} entries for {m} task coordinates"
                )));
            }
        }
        let p = cfg.parameters.rank();
        if cfg.gamma.len() != p {
            return Err(ConfigError(format!(
                "gamma has {} entries for {p} adapted parameters",
                cfg.gamma.len()
            )));
        }
        for (k, t) in cfg.trajectory.iter().enumerate() {
            t.validate()
                .map_err(|e| ConfigError(format!("trajectory[{k}]: {e}")))?;
        }
        for (k, g) in cfg.impedance.iter().enumerate() {
            positive(&format!("impedance[{k}].mass"), g.mass)?;
            non_negative(&format!("impedance[{k}].damping"), g.damping)?;
            non_negative(&format!("impedance[{k}].stiffness"), g.stiffness)?;
        }
        for (k, &v) in cfg.k1.iter().enumerate() {
            positive(&format!("k1[{k}]"), v)?;
        }
        for (k, &v) in cfg.k2.iter().enumerate() {
            positive(&format!("k2[{k}]"), v)?;
        }
        for (k, &v) in cfg.gamma.iter().enumerate() {
            non_negative(&format!("gamma[{k}]"), v)?;
        }
        positive("period", cfg.period)?;
        non_negative("gamma_eta", cfg.gamma_eta)?;
        non_negative("sigma", cfg.sigma)?;
        positive("delta", cfg.delta)?;
        positive("epsilon", cfg.epsilon)?;
        non_negative("gamma_f", cfg.gamma_f)?;
        positive("sigma_f", cfg.sigma_f)?;
        positive("initial_parameter_scale", cfg.initial_parameter_scale)?;
        non_negative("jacobian_damping", cfg.jacobian_damping)?;
        non_negative("leakage.parameters", cfg.leakage.parameters)?;
        non_negative("leakage.fuzzy", cfg.leakage.fuzzy)?;
        non_negative("leakage.eta", cfg.leakage.eta)?;
        let ratio = cfg.epsilon / cfg.period;
        let delay_ticks = ratio.round() as usize;
        if delay_ticks == 0 || (ratio - delay_ticks as f64).abs() > 1e-9 * ratio.max(1.0) {
            return Err(ConfigError(format!(
                "epsilon = {} s must be a positive multiple of the control period {} s",
                cfg.epsilon, cfg.period
            )));
        }
        let p_nominal = cfg.parameters.base_values(&voltage_parameters(&model));
        let scales = initial_scales(&cfg, p_nominal.len())?;
        let p_initial = p_nominal.component_mul(&scales);
        let (p_lower, p_upper) = match cfg.projection {
            Some(Projection { lower, upper }) => {
                if !(lower.is_finite() && upper.is_finite() && 0.0 <= lower && lower < upper) {
                    return Err(ConfigError(format!(
                        "projection bounds must satisfy 0 ≤ lower < upper, got {lower}, {upper}"
                    )));
                }
                let lo = p_initial.map(|v: f64| if v >= 0.0 { lower * v } else { upper * v });
                let hi = p_initial.map(|v: f64| if v >= 0.0 { upper * v } else { lower * v });
                (lo, hi)
            }
            None => (
                DVector::from_element(p, f64::NEG_INFINITY),
                DVector::from_element(p, f64::INFINITY),
            ),
        };
        let data = Data::new(&model);
        let adapted = AdaptedColumns::new(
            &data.voltage_layout,
            &cfg.parameters.independent,
            n,
            model.is_planar(),
        );
        let lambda = data
            .voltage_layout
            .row_scale
            .iter()
            .map(|s| 1.0 / s)
            .collect::<Vec<_>>();
        let voltage_limit = model
            .drives()
            .iter()
            .map(|d| d.voltage_limit)
            .collect::<Vec<_>>();
        let qd_r_bound = model
            .drives()
            .iter()
            .map(|d| REFERENCE_RATE_FACTOR * d.no_load_speed())
            .collect::<Vec<_>>();
        let reference = cfg
            .trajectory
            .iter()
            .zip(&cfg.impedance)
            .map(|(t, g)| ReferenceAxis::new(*g, t, 0.0))
            .collect();

        let mut signals = Signals::new();
        let idx = SignalIndex {
            x: signals.add_vector("x", m, "m"),
            x_d: signals.add_vector("x_d", m, "m"),
            x_m: signals.add_vector("x_m", m, "m"),
            e: signals.add_vector("e", m, "m"),
            xi: signals.add_vector("xi", m, "m/s"),
            mu_hat: signals.add_vector("mu_hat", n, "V"),
            eta_hat: signals.add("eta_hat", "1"),
            psi_norm: signals.add_vector("psi_norm", n, "V"),
            psi: {
                let first = signals.len();
                for i in 0..n {
                    signals.add_vector(&format!("psi_{i}"), RULES, "V");
                }
                first
            },
            p_hat: signals.add_vector("P_hat", p, "1"),
            v1: signals.add_vector("v1", n, "V"),
            qd_r: signals.add_vector("qd_r", n, "rad/s"),
            manipulability: signals.add("manipulability", "1"),
            damping: signals.add("jacobian_damping", "1"),
        };
        // written on every tick: x_d, x_m and e (a run's statistics and final x_d − x_m) and
        // w; the others only on ticks whose signals are wanted
        signals.mark_every_tick(idx.x_d, m);
        signals.mark_every_tick(idx.x_m, m);
        signals.mark_every_tick(idx.e, m);
        signals.mark_every_tick(idx.manipulability, 1);
        Ok(Self {
            data,
            reference,
            p_hat: p_initial.clone(),
            p_initial,
            p_lower,
            p_upper,
            eta: 0.0,
            psi: vec![0.0; RULES * n],
            history: vec![0.0; n * delay_ticks],
            delay_ticks,
            slot: 0,
            lambda,
            voltage_limit,
            qd_r_bound,
            initial_manipulability: f64::NAN,
            x: vec![0.0; m],
            xdot: vec![0.0; m],
            jac: DMatrix::zeros(m, n),
            jac_dot: DMatrix::zeros(m, n),
            e: vec![0.0; m],
            xi: vec![0.0; m],
            xr_dot: vec![0.0; m],
            xr_ddot: vec![0.0; m],
            qd_r: vec![0.0; n],
            qdd_r: vec![0.0; n],
            s: vec![0.0; n],
            task_tmp: vec![0.0; m],
            task_tmp2: vec![0.0; m],
            joint_tmp: vec![0.0; n],
            joint_tmp2: vec![0.0; n],
            gram: GramFactor::new(m),
            desired: vec![(0.0, 0.0, 0.0); m],
            samplers: cfg
                .trajectory
                .iter()
                .map(TrajectorySampler::for_trajectory)
                .collect(),
            fuzzy_sets: FuzzySets::new(cfg.sigma_f),
            decay: Decay::new(cfg.delta, cfg.sigma, cfg.period),
            xm_ddot: vec![0.0; m],
            adapted,
            mu_hat: vec![0.0; n],
            v1: vec![0.0; n],
            p_rate: vec![0.0; p],
            signals,
            idx,
            signals_wanted: true,
            orientation: orientation_row.map(|row| OrientationState {
                row,
                reference: None,
                model: None,
                x_m: Vector3::zeros(),
            }),
            posture: None,
            manipulability_threshold: 0.0,
            last_manipulability: f64::NAN,
            last_damping: 0.0,
            min_manipulability: (f64::INFINITY, 0.0),
            null_tmp: vec![0.0; n],
            model,
            cfg,
        })
    }

    /// Adds the null-space posture term (`docs/controller.md` §6); only meaningful for m < n.
    pub fn with_posture(mut self, posture: Posture) -> Result<Self, ConfigError> {
        let n = self.model.nv();
        if posture.joint_positions.len() != n {
            return Err(ConfigError(format!(
                "posture has {} joint positions for {n} joints",
                posture.joint_positions.len()
            )));
        }
        if let Some(k) = posture.joint_positions.iter().position(|x| !x.is_finite()) {
            return Err(ConfigError(format!(
                "posture joint position {k} is not finite"
            )));
        }
        non_negative("posture gain", posture.gain)?;
        self.posture = Some(posture);
        Ok(self)
    }

    /// Schedules the damping of J's inverse on the manipulability w = √det(J Jᵀ) (Nakamura and
    /// Hanafusa): λ = λ₀ (1 − w/w₀)² for w < w₀, 0 above, with λ₀ = `jacobian_damping`.
    /// `threshold` = 0 keeps λ = λ₀ constant.
    pub fn with_manipulability_threshold(mut self, threshold: f64) -> Result<Self, ConfigError> {
        non_negative("manipulability threshold", threshold)?;
        self.manipulability_threshold = threshold;
        Ok(self)
    }

    /// Sets R_ref of the orientation coordinates (world); default: the tool orientation at the
    /// first tick.
    pub fn with_orientation_reference(
        mut self,
        rotation: Matrix3<f64>,
    ) -> Result<Self, ConfigError> {
        let orthonormal = (rotation.transpose() * rotation - Matrix3::identity()).amax() < 1e-9
            && (rotation.determinant() - 1.0).abs() < 1e-9;
        if !orthonormal {
            return Err(ConfigError(
                "orientation reference is not a rotation".into(),
            ));
        }
        match self.orientation.as_mut() {
            Some(o) => o.reference = Some(rotation),
            None => {
                return Err(ConfigError(
                    "orientation reference given but the task has no orientation coordinates"
                        .into(),
                ))
            }
        }
        Ok(self)
    }

    /// The smallest manipulability w = √det(J Jᵀ) of the task Jacobian seen so far, and its time.
    pub fn minimum_manipulability(&self) -> (f64, f64) {
        self.min_manipulability
    }

    /// P̂ now, in the order of `parameter_names()`.
    pub fn parameter_estimates(&self) -> &DVector<f64> {
        &self.p_hat
    }

    /// Names of the adapted parameters (regrouped base parameters of the nominal model).
    pub fn parameter_names(&self) -> &[String] {
        &self.cfg.parameters.names
    }

    /// P of the nominal model for the adapted parameters (P̂(0) / scale).
    pub fn nominal_parameters(&self) -> DVector<f64> {
        match initial_scales(&self.cfg, self.p_initial.len()) {
            Ok(scales) => self.p_initial.component_div(&scales),
            Err(_) => &self.p_initial / self.cfg.initial_parameter_scale,
        }
    }

    /// η̂ now.
    pub fn eta_estimate(&self) -> f64 {
        self.eta
    }

    /// ψ̂ now (n × 27; allocates).
    pub fn fuzzy_centres(&self) -> DMatrix<f64> {
        let n = self.model.nv();
        DMatrix::from_fn(n, RULES, |i, l| self.psi[n * l + i])
    }

    /// Steps 1–4: task errors and joint reference velocities/accelerations. Returns the
    /// placements, J and J̇ of a planar model at the fixed size N (without an orientation
    /// block, which reads the placements in `data`), for step 5's regressor.
    #[inline(always)]
    fn references<const N: usize>(
        &mut self,
        m: &Measurement<'_>,
    ) -> Result<Option<PlanarFrameRates<N>>, ControlError> {
        let t = m.time;
        let frame = self.cfg.task.frame;
        // a planar arm at the fixed size: placements, x, J and J̇ in one pass on the stack
        // (about half the instructions of the general call and the row copies below)
        let rates = if N > 0 && self.orientation.is_none() {
            planar_frame_rates::<N>(&self.model, &mut self.data, m.q, m.qd, frame)
        } else {
            None
        };
        // x of the position rows: the frame origin that J's columns are formed from
        let origin = match &rates {
            Some(rates) => rates.origin(),
            None => frame_jacobian_time_derivative_and_origin(
                &self.model,
                &mut self.data,
                m.q,
                m.qd,
                frame,
            ),
        };
        let n = if N == 0 { self.model.nv() } else { N };
        let rows = if N == 0 { self.x.len() } else { N };
        {
            // slices cut to their sizes once: at the tick's fixed size the row copies below
            // need no bounds check per entry
            let jac = &mut self.jac.as_mut_slice()[..rows * n];
            let jac_dot = &mut self.jac_dot.as_mut_slice()[..rows * n];
            let full = &self.data.jacobian.as_slice()[..6 * n];
            let full_dot = &self.data.jacobian_dot.as_slice()[..6 * n];
            for (r, &a) in self.cfg.task.axes[..rows].iter().enumerate() {
                if a < axis::JOINT {
                    // position rows: the linear rows 3 + a; angular rows: ω = J_ω q̇ (world),
                    // x is filled in by the orientation block
                    let src = if a < axis::ORIENTATION {
                        self.x[r] = origin[a];
                        3 + a
                    } else {
                        a - axis::ORIENTATION
                    };
                    if let Some(rates) = &rates {
                        let (row, row_dot) = (rates.jacobian_row(src), rates.jacobian_dot_row(src));
                        for c in 0..N {
                            jac[r + c * rows] = row[c];
                            jac_dot[r + c * rows] = row_dot[c];
                        }
                    } else if N == 0 {
                        for c in 0..n {
                            jac[r + c * rows] = full[src + 6 * c];
                            jac_dot[r + c * rows] = full_dot[src + 6 * c];
                        }
                    } else {
                        // row r of J (column-major, stride m) from row src of the 6 × n frame
                        // J, as strided iterators: at the fixed size without a check per entry
                        // (at the run-time size they cost more than the checks, on the Panda)
                        let row = jac[r..].iter_mut().step_by(rows);
                        for (o, v) in row.zip(full[src..].iter().step_by(6)) {
                            *o = *v;
                        }
                        let row_dot = jac_dot[r..].iter_mut().step_by(rows);
                        for (o, v) in row_dot.zip(full_dot[src..].iter().step_by(6)) {
                            *o = *v;
                        }
                    }
                } else {
                    let j = a - axis::JOINT;
                    self.x[r] = m.q[j];
                    for c in 0..n {
                        jac[r + c * rows] = if c == j { 1.0 } else { 0.0 };
                        jac_dot[r + c * rows] = 0.0;
                    }
                }
            }
        }
        mat_vec::<N>(&self.jac, &m.qd[..n], self.xdot.as_mut_slice());
        let orientation_rows = self
            .orientation
            .as_ref()
            .map_or(usize::MAX..usize::MAX, |o| o.row..o.row + 3);
        {
            // slices cut to m once: the per-row work is a handful of flops, DVector indexing
            // per access cost more
            let (x, xdot) = (&self.x.as_slice()[..rows], &self.xdot.as_slice()[..rows]);
            let (e_out, xi) = (
                &mut self.e.as_mut_slice()[..rows],
                &mut self.xi.as_mut_slice()[..rows],
            );
            let (xr_dot, xr_ddot) = (
                &mut self.xr_dot.as_mut_slice()[..rows],
                &mut self.xr_ddot.as_mut_slice()[..rows],
            );
            let (desired_out, xm_ddot_out) = (&mut self.desired[..rows], &mut self.xm_ddot[..rows]);
            let (samplers, references) = (&self.samplers[..rows], &self.reference[..rows]);
            let (trajectory, axes, k1s) = (
                &self.cfg.trajectory[..rows],
                &self.cfg.task.axes[..rows],
                &self.cfg.k1[..rows],
            );
            for r in 0..rows {
                // x_d(t) once per tick: ẍ_m, the first RK4 stage of the reference model and
                // the signals share it
                let desired = samplers[r].at(&trajectory[r], t);
                desired_out[r] = desired;
                if orientation_rows.contains(&r) {
                    continue;
                }
                let a = axes[r];
                // the contact force acts along the position axes only (a point or ball tool:
                // the force passes through the frame origin, so it exerts no torque about it)
                let force = if a < axis::ORIENTATION {
                    m.contact_force[a]
                } else {
                    0.0
                };
                let reference = &references[r];
                let (x_m, xm_dot) = (reference.position, reference.velocity);
                let xm_ddot = reference.acceleration_at(desired, x_m, xm_dot, force);
                xm_ddot_out[r] = xm_ddot;
                let k1 = k1s[r];
                let e = x[r] - x_m;
                let e_dot = xdot[r] - xm_dot;
                e_out[r] = e;
                xi[r] = e_dot + k1 * e;
                xr_dot[r] = xm_dot - k1 * e;
                xr_ddot[r] = xm_ddot - k1 * e_dot;
            }
        }
        if self.orientation.is_some() {
            let placement = frame_placement(&self.model, &self.data, frame);
            self.orientation_block(t, &placement.rot)?;
        }
        // one factorisation of J Jᵀ serves w and, undamped, every inverse of this tick
        let w = self.gram.factor_plain_n::<N>(&self.jac);
        if w < self.min_manipulability.0 {
            self.min_manipulability = (w, t);
        }
        let lambda = {
            let (l0, w0) = (self.cfg.jacobian_damping, self.manipulability_threshold);
            if w0 > 0.0 {
                if w < w0 {
                    l0 * (1.0 - w / w0).powi(2)
                } else {
                    0.0
                }
            } else {
                l0
            }
        };
        self.last_manipulability = w;
        if self.initial_manipulability.is_nan() {
            self.initial_manipulability = w;
        }
        self.last_damping = lambda;
        if !self.gram.set_damping(lambda) {
            return Err(singular(t));
        }
        self.gram
            .apply_n::<N>(&self.jac, self.xr_dot.as_slice(), self.qd_r.as_mut_slice());
        if let Some(posture) = &self.posture {
            // q̇_r += (1 − J⁺J) z, z = −k_p (q − q_p)
            for i in 0..n {
                self.null_tmp[i] = -posture.gain * (m.q[i] - posture.joint_positions[i]);
            }
            self.add_null_space_projection(false);
        }
        // Near a singularity only: elsewhere a large q̇_r is the law's own transient (the paper
        // variant's hard impacts), which the plant's runaway bounds judge.
        if w < NEAR_SINGULAR_FRACTION * self.initial_manipulability {
            if let Some(i) =
                (0..n).find(|&i| self.qd_r[i].is_nan() || self.qd_r[i].abs() > self.qd_r_bound[i])
            {
                return Err(self.runaway_reference(t, i));
            }
        }
        // q̈_r = J⁺(ẍ_r − J̇ q̇_r)
        mat_vec::<N>(
            &self.jac_dot,
            self.qd_r.as_slice(),
            self.task_tmp.as_mut_slice(),
        );
        for ((o, a), b) in self.task_tmp2[..rows]
            .iter_mut()
            .zip(&self.xr_ddot[..rows])
            .zip(&self.task_tmp[..rows])
        {
            *o = a - b;
        }
        self.gram.apply_n::<N>(
            &self.jac,
            self.task_tmp2.as_slice(),
            self.qdd_r.as_mut_slice(),
        );
        if let Some(posture) = &self.posture {
            // q̈_r += (1 − J⁺J) ż, ż = −k_p q̇
            for i in 0..n {
                self.null_tmp[i] = -posture.gain * m.qd[i];
            }
            self.add_null_space_projection(true);
        }
        for ((s, qd), qd_r) in self.s[..n].iter_mut().zip(&m.qd[..n]).zip(&self.qd_r[..n]) {
            *s = qd - qd_r;
        }
        Ok(rates)
    }

    /// Step 6 for K = n joints (K > 0) or the run-time n (K = 0): μ̂ (eq. 18) from I_a, q̇ and
    /// v(t − ε) (history column `slot`) and, when adapting, ψ̂'s step of eq. (64). At a fixed K
    /// the 3K memberships in one batch and the rules across the joints, both in vector lanes
    /// (the exponentials included); at the run-time size one joint at a time, its 27 centres
    /// gathered from the rule-major ψ̂. The same numbers either way.
    #[inline(always)]
    fn fuzzy_step<const K: usize>(&mut self, m: &Measurement<'_>, slot: usize) {
        let n = if K == 0 { self.model.nv() } else { K };
        let delayed = &self.history[n * slot..n * (slot + 1)];
        let psi = &mut self.psi[..RULES * n];
        let mu_hat = &mut self.mu_hat[..n];
        let (current, qd) = (&m.current[..n], &m.qd[..n]);
        let (rate, leak) = (self.cfg.period * self.cfg.gamma_f, self.cfg.leakage.fuzzy);
        let weight = |i: usize| match self.cfg.variant {
            Variant::Paper => self.xi[i],
            Variant::Consistent => self.lambda[i] * self.s[i],
        };
        if K > 0 {
            // input j of joint i at [j][i]: a set's memberships of one input lie contiguous
            // across the joints
            let mut x = [[0.0; K]; 3];
            for i in 0..K {
                (x[0][i], x[1][i], x[2][i]) = (current[i], qd[i], delayed[i]);
            }
            let mut memberships = [[[0.0; K]; 3]; 3];
            self.fuzzy_sets.memberships_batch(&x, &mut memberships);
            let mu: [f64; K] = if self.cfg.adaptation_enabled {
                // a loop, not `array::from_fn` (which was left as a call per joint)
                let mut w = [0.0; K];
                for i in 0..K {
                    w[i] = weight(i);
                }
                fuzzy::estimate_and_step_joints(&memberships, psi, &w, rate, leak)
            } else {
                fuzzy::estimate_joints(&memberships, psi)
            };
            mu_hat.copy_from_slice(&mu);
            return;
        }
        let sets = &self.fuzzy_sets;
        for i in 0..n {
            let mut psi_i = [0.0; RULES];
            for l in 0..RULES {
                psi_i[l] = psi[n * l + i];
            }
            let memberships = (
                sets.memberships(current[i]),
                sets.memberships(qd[i]),
                sets.memberships(delayed[i]),
            );
            mu_hat[i] = if self.cfg.adaptation_enabled {
                fuzzy::estimate_and_step_from(memberships, &mut psi_i, weight(i), rate, leak)
            } else {
                let mut y = [0.0; RULES];
                fuzzy::basis_and_estimate_from(memberships, &mut y, &psi_i)
            };
            for l in 0..RULES {
                psi[n * l + i] = psi_i[l];
            }
        }
    }

    /// Adds (1 − J⁺J) `null_tmp` to q̇_r (`acceleration` false) or q̈_r (true), J⁺ the damped
    /// right inverse of this tick's factor.
    fn add_null_space_projection(&mut self, acceleration: bool) {
        mat_vec::<0>(
            &self.jac,
            self.null_tmp.as_slice(),
            self.task_tmp.as_mut_slice(),
        );
        self.gram.apply(
            &self.jac,
            self.task_tmp.as_slice(),
            self.joint_tmp.as_mut_slice(),
        );
        let target = if acceleration {
            &mut self.qdd_r
        } else {
            &mut self.qd_r
        };
        for i in 0..target.len() {
            target[i] += self.null_tmp[i] - self.joint_tmp[i];
        }
    }

    /// Errors and references of the orientation rows (`docs/controller.md` §5), with
    /// E = R R_mᵀ, u = E ω_m: e = log E, Ξ = ω − u + k₁e, ω_r = u − k₁e,
    /// ω̇_r = ω × u + E ω̇_m − k₁ J_l(e)⁻¹(ω − u).
    fn orientation_block(&mut self, t: f64, rot: &Matrix3<f64>) -> Result<(), ControlError> {
        let Some(o) = self.orientation.as_mut() else {
            return Ok(());
        };
        let row = o.row;
        let traj = &self.cfg.trajectory[row..row + 3];
        let r_ref = *o.reference.get_or_insert(*rot);
        let gains = [
            self.cfg.impedance[row],
            self.cfg.impedance[row + 1],
            self.cfg.impedance[row + 2],
        ];
        let model = *o
            .model
            .get_or_insert_with(|| ReferenceOrientation::new(gains, traj, &r_ref, t));
        let omega = Vector3::new(self.xdot[row], self.xdot[row + 1], self.xdot[row + 2]);
        let e_mat = rot * model.rotation.transpose();
        let e = so3::log(&e_mat);
        if e.norm() > 3.0 {
            return Err(ControlError {
                time: t,
                message: format!(
                    "orientation error |log(R R_mᵀ)| = {:.3} rad is too close to π for the log map",
                    e.norm()
                ),
            });
        }
        let u = e_mat * model.velocity;
        let wm_dot = model.acceleration(
            traj,
            &r_ref,
            t,
            &model.rotation,
            &model.velocity,
            &Vector3::zeros(),
        );
        let e_dot = so3::left_jacobian_inverse(&e) * (omega - u);
        let feed = omega.cross(&u) + e_mat * wm_dot;
        let x = so3::log(&(rot * r_ref.transpose()));
        o.x_m = so3::log(&(model.rotation * r_ref.transpose()));
        for k in 0..3 {
            let r = row + k;
            let k1 = self.cfg.k1[r];
            self.x[r] = x[k];
            self.e[r] = e[k];
            self.xi[r] = omega[k] - u[k] + k1 * e[k];
            self.xr_dot[r] = u[k] - k1 * e[k];
            self.xr_ddot[r] = feed[k] - k1 * e_dot[k];
        }
        Ok(())
    }
}

/// Near a singularity ([`NEAR_SINGULAR_FRACTION`]), a joint reference rate q̇_r (eq. 49) beyond
/// this multiple of the drive's no-load speed `u_max r / K_b` stops the run: no drive can
/// follow it, and it comes from a task Jacobian inverted with too little damping where it loses
/// rank — a reference that leaves the workspace or crosses a singular configuration. A damped
/// inverse scheduled on the manipulability keeps q̇_r within a few tens of no-load speeds even
/// at w ≈ 0 (`tests/arms.rs`).
pub const REFERENCE_RATE_FACTOR: f64 = 1000.0;

/// "Near-singular": manipulability below this fraction of its value at the first tick (the
/// summary's singularity warning uses the same 5 %).
pub const NEAR_SINGULAR_FRACTION: f64 = 0.05;

impl ImpedanceController {
    fn runaway_reference(&self, t: f64, i: usize) -> ControlError {
        let unit = match self.model.joint(i).kind {
            mrimp_dynamics::JointKind::Prismatic => "m/s",
            mrimp_dynamics::JointKind::Revolute => "rad/s",
        };
        ControlError {
            time: t,
            message: format!(
                "the reference rate q̇_r of joint '{}' = {:.3e} {unit} is beyond \
                 {REFERENCE_RATE_FACTOR}× its drive's no-load speed ({:.3} {unit}): the task \
                 Jacobian is near-singular \
                 (manipulability √det(J Jᵀ) = {:.3e}, {:.1} % of w(0)) and its inverse damped \
                 by λ = {:.3e}, with the tool max|x − x_m| = {:.3e} from the reference model; \
                 likely cause: the arm was driven into a singular configuration, either by the \
                 reference (x_d leaves the workspace or crosses a singular configuration: set \
                 controller.jacobian_damping > 0 with a manipulability_threshold, or move the \
                 reference) or by an unstable loop (a large max|x − x_m| points there: check \
                 the gains k1, k2, gamma)",
                self.model.joint(i).name,
                self.qd_r[i],
                self.qd_r_bound[i] / REFERENCE_RATE_FACTOR,
                self.last_manipulability,
                100.0 * self.last_manipulability / self.initial_manipulability,
                self.last_damping,
                self.e.iter().fold(0.0f64, |a, x| a.max(x.abs()))
            ),
        }
    }
}

/// s_k of P̂_k(0) = s_k·P_k: the per-parameter scales, or the common one; each positive.
fn initial_scales(cfg: &ImpedanceConfig, p: usize) -> Result<DVector<f64>, ConfigError> {
    if cfg.initial_parameter_scales.is_empty() {
        return Ok(DVector::from_element(p, cfg.initial_parameter_scale));
    }
    if cfg.initial_parameter_scales.len() != p {
        return Err(ConfigError(format!(
            "initial_parameter_scales has {} entries, but {p} parameters are adapted",
            cfg.initial_parameter_scales.len()
        )));
    }
    if let Some((k, s)) = cfg
        .initial_parameter_scales
        .iter()
        .enumerate()
        .find(|(_, s)| !(s.is_finite() && **s > 0.0))
    {
        return Err(ConfigError(format!(
            "initial_parameter_scales[{k}] = {s} must be finite and > 0"
        )));
    }
    Ok(DVector::from_column_slice(&cfg.initial_parameter_scales))
}

fn singular(t: f64) -> ControlError {
    ControlError {
        time: t,
        message: "task Jacobian is singular (set jacobian_damping > 0)".into(),
    }
}

/// `out = A x` for A (rows × cols, column-major; J or J̇): [`linalg::mat_vec`], at the tick's
/// fixed size, A then N × N (0: sizes at run time).
#[inline(always)]
fn mat_vec<const N: usize>(a: &DMatrix<f64>, x: &[f64], out: &mut [f64]) {
    linalg::square_mat_vec_n::<N>(a.as_slice(), a.nrows(), x, out);
}

/// `out = Aᵀ x` for A (rows × cols, column-major; J): [`linalg::mat_tr_vec`], at the tick's
/// fixed size, A then N × N (0: sizes at run time).
#[inline(always)]
fn mat_tr_vec<const N: usize>(a: &DMatrix<f64>, x: &[f64], out: &mut [f64]) {
    linalg::square_mat_tr_vec_n::<N>(a.as_slice(), a.nrows(), x, out);
}

/// `$s.$f::<N>(args)` with the constant N = n for a square task (m = n, every `paper` run) of
/// n = 1…7 joints, `$s.$f::<0>` (sizes taken at run time) otherwise: chosen once per tick, so
/// that every loop of the tick over joints or task rows unrolls and loses its bounds checks,
/// and the fixed-size products ([`linalg::mat_vec_n`], [`GramFactor::factor_plain_n`],
/// [`AdaptedColumns::load_n`], ...) inline without a dispatch of their own. Every size runs
/// the same arithmetic in the same order, so the results are the same numbers
/// (`tests::fixed_size_ticks_are_the_general_path`).
macro_rules! by_square_size {
    ($n:expr, $m:expr, $s:ident . $f:ident($($arg:expr),* $(,)?)) => {
        if $n != $m {
            $s.$f::<0>($($arg),*)
        } else {
            crate::sizes::by_size!($n, $s.$f($($arg),*))
        }
    };
}

/// One explicit Euler step of eq. (63) with its leakage, clamped to the projection box:
/// `P̂_k ← clamp(P̂_k − T γ_k ((Y_bᵀ w)_k + σ_P (P̂_k − P̂_k(0))), lower_k, upper_k)`, `p_rate`
/// = Y_bᵀ w. Slices cut to one length and the box as two compares (what `f64::clamp` does
/// after asserting lower ≤ upper, which the constructor guarantees), so the loop packs two
/// parameters per instruction.
#[inline(always)]
fn parameter_step(
    p_hat: &mut [f64],
    p_rate: &[f64],
    p_initial: &[f64],
    gamma: &[f64],
    leak: f64,
    dt: f64,
    (lower, upper): (&[f64], &[f64]),
) {
    let len = p_hat.len();
    let (p_rate, p_initial, gamma) = (&p_rate[..len], &p_initial[..len], &gamma[..len]);
    let (lower, upper) = (&lower[..len], &upper[..len]);
    for k in 0..len {
        p_hat[k] = parameter_update(
            p_hat[k],
            p_rate[k],
            p_initial[k],
            gamma[k],
            leak,
            dt,
            (lower[k], upper[k]),
        );
    }
}

/// [`parameter_step`] for N = n > 0 joints with (Y_bᵀ w)_k formed in place from column k of
/// `y_b` (N × p, column-major) as [`linalg::mat_tr_vec`] forms it (from 0, over the rows in
/// order), not stored and read back. (At the run-time size the stored product is cheaper: its
/// dot products are dispatched to a fixed row count, which a loop here is not.)
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn parameter_step_fused<const N: usize>(
    p_hat: &mut [f64],
    (y_b, w): (&[f64], &[f64]),
    p_initial: &[f64],
    gamma: &[f64],
    leak: f64,
    dt: f64,
    (lower, upper): (&[f64], &[f64]),
) {
    let len = p_hat.len();
    let (y_b, w) = (&y_b[..N * len], &w[..N]);
    let (p_initial, gamma) = (&p_initial[..len], &gamma[..len]);
    let (lower, upper) = (&lower[..len], &upper[..len]);
    for (k, col) in y_b.chunks_exact(N).enumerate().take(len) {
        let mut y_w = 0.0;
        for r in 0..N {
            y_w += col[r] * w[r];
        }
        p_hat[k] = parameter_update(
            p_hat[k],
            y_w,
            p_initial[k],
            gamma[k],
            leak,
            dt,
            (lower[k], upper[k]),
        );
    }
}

/// Entry k of [`parameter_step`]: P̂_k after one step, from (Y_bᵀ w)_k = `y_w`.
#[inline(always)]
fn parameter_update(
    p_hat: f64,
    y_w: f64,
    p_initial: f64,
    gamma: f64,
    leak: f64,
    dt: f64,
    (lower, upper): (f64, f64),
) -> f64 {
    let leak = leak * (p_hat - p_initial);
    let rate = -gamma * (y_w + leak);
    let p = p_hat + dt * rate;
    let p = if p < lower { lower } else { p };
    if p > upper {
        upper
    } else {
        p
    }
}

/// Euclidean norm.
#[inline]
fn norm(x: &[f64]) -> f64 {
    let mut s = 0.0;
    for v in x {
        s += v * v;
    }
    s.sqrt()
}

impl Controller for ImpedanceController {
    fn num_joints(&self) -> usize {
        self.model.nv()
    }

    fn period(&self) -> f64 {
        self.cfg.period
    }

    fn update(&mut self, m: &Measurement<'_>, voltages: &mut [f64]) -> Result<(), ControlError> {
        let (n, rows) = (self.model.nv(), self.x.len());
        by_square_size!(n, rows, self.update_sized(m, voltages))
    }

    fn signals(&self) -> &Signals {
        &self.signals
    }

    fn set_signals_wanted(&mut self, wanted: bool) {
        self.signals_wanted = wanted;
    }
}

impl ImpedanceController {
    /// One tick of [`Controller::update`] for n = m = N joints and task rows (N > 0) or the
    /// run-time sizes (N = 0); see [`by_square_size`].
    #[inline(always)]
    fn update_sized<const N: usize>(
        &mut self,
        m: &Measurement<'_>,
        voltages: &mut [f64],
    ) -> Result<(), ControlError> {
        let n = if N == 0 { self.model.nv() } else { N };
        let rows = if N == 0 { self.x.len() } else { N };
        let t = m.time;
        let dt = self.cfg.period;
        let rates = self.references::<N>(m)?;

        // 5. Y(q, q̇, q̇_r, q̈_r) (eq. 51): its adapted columns, from Y_SL on the placements
        // that step 1 computed at this q; a planar model's Y_SL only in its visible columns
        let (qd_r, qdd_r) = (self.qd_r.as_slice(), self.qdd_r.as_slice());
        let y_sl = if let Some(rates) = &rates {
            planar_slotine_li_regressor_from_rates(
                &self.model,
                &mut self.data,
                rates,
                m.qd,
                qd_r,
                qdd_r,
            )
        } else {
            match planar_slotine_li_regressor_from_kinematics(
                &self.model,
                &mut self.data,
                m.qd,
                qd_r,
                qdd_r,
            ) {
                Some(y) => y,
                None => slotine_li_regressor_from_kinematics(
                    &self.model,
                    &mut self.data,
                    m.qd,
                    qd_r,
                    qdd_r,
                ),
            }
        };
        self.adapted.load_n::<N>(y_sl.as_slice(), qd_r, qdd_r);

        // 6. fuzzy estimate μ̂_i = Y_im ψ̂_i with v_i(t − ε) and, when adapting, the step of
        // eq. (64) in the same pass: its error weight is known already (Ξ_i in the paper
        // variant, Λ_ii s_i in the consistent one), so Y_im is not stored and read back
        let slot = self.slot;
        if self.cfg.fuzzy_enabled {
            // the step depends on n only: at a fixed n also where the task is not square (m < n)
            if N > 0 {
                self.fuzzy_step::<N>(m, slot);
            } else {
                crate::sizes::by_size!(n, self.fuzzy_step(m, slot));
            }
        } else {
            self.mu_hat.fill(0.0);
        }

        // 7. damping term, robustifying term v₁ (59) and control law (53).
        // `w` is the error that drives the law: Ξ (paper) or s (consistent).
        let decay = if self.cfg.robust_enabled {
            self.decay.at(t)
        } else {
            0.0
        };
        // ‖J Ξ‖ (paper) or ‖J s‖ (consistent): v₁ here and η̂ (eq. 65) in step 8
        let weighted_norm = match self.cfg.variant {
            Variant::Paper => {
                // J(q̇ − q̇_r) = Ξ; v₁ = η̂² Jᵀ J Ξ / (η̂ ‖J Ξ‖ + δ e^{−σt})
                mat_vec::<N>(&self.jac, self.xi.as_slice(), self.task_tmp.as_mut_slice());
                let norm = norm(&self.task_tmp[..rows]);
                mat_tr_vec::<N>(
                    &self.jac,
                    self.task_tmp.as_slice(),
                    self.joint_tmp.as_mut_slice(),
                );
                let gain = if self.cfg.robust_enabled {
                    self.eta * self.eta / (self.eta * norm + decay)
                } else {
                    0.0
                };
                let (v1, law) = (&mut self.v1[..n], &mut self.joint_tmp2[..n]);
                let (jt, k2, xi) = (&self.joint_tmp[..n], &self.cfg.k2[..n], &self.xi[..n]);
                for i in 0..n {
                    v1[i] = gain * jt[i];
                    law[i] = k2[i] * xi[i];
                }
                norm
            }
            Variant::Consistent => {
                // Λ⁻¹ Jᵀ k₂ J s  and  v₁ = Λ⁻¹ η̂² Jᵀ J s / (η̂ ‖J s‖ + δ e^{−σt})
                mat_vec::<N>(&self.jac, self.s.as_slice(), self.task_tmp.as_mut_slice());
                let norm = norm(&self.task_tmp[..rows]);
                for r in 0..self.task_tmp.len() {
                    self.task_tmp2[r] = self.cfg.k2[r] * self.task_tmp[r];
                }
                mat_tr_vec::<N>(
                    &self.jac,
                    self.task_tmp2.as_slice(),
                    self.joint_tmp2.as_mut_slice(),
                );
                mat_tr_vec::<N>(
                    &self.jac,
                    self.task_tmp.as_slice(),
                    self.joint_tmp.as_mut_slice(),
                );
                let gain = if self.cfg.robust_enabled {
                    self.eta * self.eta / (self.eta * norm + decay)
                } else {
                    0.0
                };
                for i in 0..n {
                    self.joint_tmp2[i] /= self.lambda[i];
                    self.v1[i] = gain * self.joint_tmp[i] / self.lambda[i];
                }
                norm
            }
        };
        // Y_b P̂
        self.adapted
            .times_n::<N>(self.p_hat.as_slice(), &mut self.joint_tmp[..n]);
        let (model_term, law) = (&self.joint_tmp[..n], &self.joint_tmp2[..n]);
        let (mu_hat, v1, limits) = (&self.mu_hat[..n], &self.v1[..n], &self.voltage_limit[..n]);
        for i in 0..n {
            let mut v = model_term[i] - law[i] + mu_hat[i] - v1[i];
            if self.cfg.saturate {
                let limit = limits[i];
                v = v.clamp(-limit, limit);
            }
            if !v.is_finite() {
                return Err(ControlError {
                    time: t,
                    message: format!("commanded voltage v[{i}] is not finite"),
                });
            }
            voltages[i] = v;
        }

        // 8. adaptation laws (63)–(65), explicit Euler over the tick
        if self.cfg.adaptation_enabled {
            // error weights per joint row: Ξ_i (paper) or Λ_ii s_i (consistent)
            let weights = &mut self.joint_tmp2[..n];
            match self.cfg.variant {
                Variant::Paper => weights.copy_from_slice(&self.xi[..n]),
                Variant::Consistent => {
                    for ((w, l), s) in weights.iter_mut().zip(&self.lambda).zip(&self.s) {
                        *w = l * s;
                    }
                }
            }
            let p_hat = self.p_hat.as_mut_slice();
            let (p_initial, p_lower, p_upper) = (
                self.p_initial.as_slice(),
                self.p_lower.as_slice(),
                self.p_upper.as_slice(),
            );
            let (gamma, leak_p) = (&self.cfg.gamma[..p_hat.len()], self.cfg.leakage.parameters);
            let (y_b, weights) = (self.adapted.columns(), &self.joint_tmp2[..n]);
            if N == 0 {
                linalg::mat_tr_vec(y_b, n, weights, &mut self.p_rate);
                parameter_step(
                    p_hat,
                    &self.p_rate,
                    p_initial,
                    gamma,
                    leak_p,
                    dt,
                    (p_lower, p_upper),
                );
            } else {
                parameter_step_fused::<N>(
                    p_hat,
                    (y_b, weights),
                    p_initial,
                    gamma,
                    leak_p,
                    dt,
                    (p_lower, p_upper),
                );
            }
            if self.cfg.fuzzy_enabled && self.signals_wanted {
                // ψ̂ took its step in step 6: into the signals (row-major), and ‖ψ̂_i‖ from
                // there, in two interleaved partial sums (two lanes)
                let values = self.signals.values_mut();
                let (psi, signal_psi) = (
                    &self.psi[..RULES * n],
                    &mut values[self.idx.psi..self.idx.psi + RULES * n],
                );
                for l in 0..RULES {
                    for i in 0..n {
                        signal_psi[RULES * i + l] = psi[n * l + i];
                    }
                }
                for i in 0..n {
                    let first = self.idx.psi + RULES * i;
                    let psi = &values[first..first + RULES];
                    let (mut even, mut odd) = (0.0, 0.0);
                    for pair in psi.chunks_exact(2) {
                        even += pair[0] * pair[0];
                        odd += pair[1] * pair[1];
                    }
                    for p in psi.chunks_exact(2).remainder() {
                        even += p * p;
                    }
                    values[self.idx.psi_norm + i] = (even + odd).sqrt();
                }
            }
            if self.cfg.robust_enabled {
                // ‖J Ξ‖ (paper, eq. 65) or ‖J s‖ (consistent), from step 7
                self.eta +=
                    dt * self.cfg.gamma_eta * (weighted_norm - self.cfg.leakage.eta * self.eta);
                self.eta = self.eta.max(0.0);
            }
        }

        // voltage history for v(t − ε): slot now holds v(t), read again d ticks later
        self.history[n * slot..n * (slot + 1)].copy_from_slice(&voltages[..n]);
        self.slot = if slot + 1 == self.delay_ticks {
            0
        } else {
            slot + 1
        };

        // signals at t (before the reference model moves on): those marked every-tick
        // always, the rest when wanted
        let idx = &self.idx;
        let values = self.signals.values_mut();
        {
            // x_d, x_m and e in one pass over the rows (a few entries: one loop's setup, not
            // three)
            let (desired, reference, e) = (
                &self.desired[..rows],
                &self.reference[..rows],
                &self.e[..rows],
            );
            for r in 0..rows {
                values[idx.x_d + r] = desired[r].0;
                values[idx.x_m + r] = reference[r].position;
                values[idx.e + r] = e[r];
            }
        }
        if let Some(o) = &self.orientation {
            values[idx.x_m + o.row..idx.x_m + o.row + 3].copy_from_slice(o.x_m.as_slice());
        }
        values[idx.manipulability] = self.last_manipulability;
        if self.signals_wanted {
            values[idx.x..idx.x + rows].copy_from_slice(&self.x[..rows]);
            values[idx.xi..idx.xi + rows].copy_from_slice(&self.xi[..rows]);
            // ψ̂ and ‖ψ̂_i‖ are already in place (step 8; unchanged from ψ̂(0) without fuzzy
            // adaptation)
            values[idx.mu_hat..idx.mu_hat + n].copy_from_slice(&self.mu_hat[..n]);
            values[idx.v1..idx.v1 + n].copy_from_slice(&self.v1[..n]);
            values[idx.qd_r..idx.qd_r + n].copy_from_slice(&self.qd_r[..n]);
            values[idx.eta_hat] = self.eta;
            values[idx.damping] = self.last_damping;
            values[idx.p_hat..idx.p_hat + self.p_hat.len()].copy_from_slice(self.p_hat.as_slice());
        }

        let (axes, trajectories) = (&self.cfg.task.axes[..rows], &self.cfg.trajectory[..rows]);
        let (samplers, references) = (&mut self.samplers[..rows], &mut self.reference[..rows]);
        let xm_ddot = &self.xm_ddot[..rows];
        for r in 0..rows {
            let a = axes[r];
            if (axis::ORIENTATION..axis::JOINT).contains(&a) {
                continue;
            }
            let force = if a < axis::ORIENTATION {
                m.contact_force[a]
            } else {
                0.0
            };
            // the first RK4 stage is this tick's ẍ_m (same state, time and force)
            let traj = &trajectories[r];
            let mid = samplers[r].eval(traj, t + 0.5 * dt);
            let end = samplers[r].ahead(traj, t + dt);
            references[r].advance_sampled(xm_ddot[r], mid, end, dt, force);
        }
        if let Some(o) = self.orientation.as_mut() {
            let row = o.row;
            if let (Some(model), Some(r_ref)) = (o.model.as_mut(), o.reference.as_ref()) {
                let traj = &self.cfg.trajectory[row..row + 3];
                model.advance(traj, r_ref, t, dt, &Vector3::zeros());
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mrimp_dynamics::random::RandomModelSpec;
    use mrimp_dynamics::random::{random_model, random_planar_model, random_state, rng};
    use mrimp_dynamics::regressor::voltage_parameters;
    use rand::Rng;

    /// A controller on `model` with m = n task rows `axes` on the frame "tool", gains and
    /// trajectories from `seed`, every term of the law on.
    fn square_controller(
        model: &Model,
        axes: Vec<usize>,
        variant: Variant,
        seed: u64,
    ) -> ImpedanceController {
        let mut r = rng(seed);
        let m = axes.len();
        let parameters = BaseParameters::voltage_regrouped(model, 30, seed)
            .retain_nonzero(&voltage_parameters(model), 1e-12);
        let p = parameters.rank();
        let cfg = ImpedanceConfig {
            variant,
            period: 1e-4,
            task: TaskSpace {
                frame: model.frame_index("tool").expect("tool frame"),
                axes,
            },
            trajectory: (0..m)
                .map(|k| AxisTrajectory::CosineBlend {
                    from: 0.1 * k as f64,
                    to: 0.1 * k as f64 + r.random_range(-0.2..0.2),
                    start: 0.0,
                    duration: 0.003,
                })
                .collect(),
            impedance: (0..m)
                .map(|_| ImpedanceGains {
                    mass: r.random_range(1.0..6.0),
                    damping: r.random_range(100.0..1500.0),
                    stiffness: r.random_range(100.0..500.0),
                })
                .collect(),
            k1: (0..m).map(|_| r.random_range(5.0..50.0)).collect(),
            k2: (0..m).map(|_| r.random_range(0.5..3.0)).collect(),
            gamma: (0..p).map(|_| r.random_range(0.0..0.01)).collect(),
            gamma_eta: 0.1,
            sigma: 0.2,
            delta: 0.1,
            epsilon: 3e-4,
            gamma_f: 0.8,
            sigma_f: 0.55,
            initial_parameter_scale: 1.1,
            initial_parameter_scales: Vec::new(),
            parameters,
            jacobian_damping: if seed.is_multiple_of(2) { 0.0 } else { 0.05 },
            saturate: !seed.is_multiple_of(3),
            fuzzy_enabled: true,
            adaptation_enabled: true,
            robust_enabled: true,
            leakage: Leakage {
                parameters: if seed.is_multiple_of(2) { 0.0 } else { 0.3 },
                fuzzy: if seed.is_multiple_of(2) { 0.0 } else { 0.2 },
                eta: 0.1,
            },
            projection: (seed % 2 == 1).then_some(Projection {
                lower: 0.5,
                upper: 2.0,
            }),
        };
        let ctrl = ImpedanceController::new(model.clone(), cfg).expect("valid configuration");
        ctrl.with_manipulability_threshold(if seed % 2 == 1 { 0.05 } else { 0.0 })
            .expect("valid threshold")
    }

    /// The tick at the fixed size N = n = m against the same tick at the run-time sizes
    /// (`update_sized::<0>`), bit for bit in the voltages, every signal and the estimates (ψ̂
    /// included), over 40 ticks of random measurements: planar models (the planar J̇ and
    /// regressor) and general chains up to seven joints (one with the orientation block), both
    /// variants.
    #[test]
    fn fixed_size_ticks_are_the_general_path() {
        use axis::{JOINT, ORIENTATION, X, Y, Z};
        let mut cases: Vec<(Model, Vec<usize>)> = Vec::new();
        for n in 1..=4 {
            let model = random_planar_model(n, 0.0, 500 + n as u64);
            let axes = [X, Y]
                .into_iter()
                .chain(JOINT + 2..JOINT + n)
                .take(n)
                .collect();
            cases.push((model, axes));
        }
        for n in 1..=7 {
            let model = random_model(RandomModelSpec::chain(n), 600 + n as u64);
            let axes = if n == 6 {
                vec![X, Y, Z, ORIENTATION, ORIENTATION + 1, ORIENTATION + 2]
            } else {
                [X, Y, Z]
                    .into_iter()
                    .chain(JOINT + 3..JOINT + n)
                    .take(n)
                    .collect()
            };
            cases.push((model, axes));
        }
        let mut ticks = 0;
        for (k, (model, axes)) in cases.iter().enumerate() {
            let n = model.nv();
            assert_eq!(axes.len(), n);
            for variant in [Variant::Paper, Variant::Consistent] {
                let seed = 700 + 2 * k as u64 + (variant == Variant::Consistent) as u64;
                let mut fixed = square_controller(model, axes.clone(), variant, seed);
                let mut general = square_controller(model, axes.clone(), variant, seed);
                let mut r = rng(seed);
                let (mut v_fixed, mut v_general) = (vec![0.0; n], vec![0.0; n]);
                for tick in 0..40 {
                    let (q, qd, _) = random_state(model, &mut r);
                    let current: Vec<f64> = (0..n).map(|_| r.random_range(-3.0..3.0)).collect();
                    let force = [0, 1, 2].map(|_| r.random_range(-20.0..20.0));
                    let meas = Measurement {
                        time: tick as f64 * 1e-4,
                        q: &q,
                        qd: &qd,
                        current: &current,
                        contact_force: force,
                    };
                    fixed.set_signals_wanted(tick % 3 != 1);
                    general.set_signals_wanted(tick % 3 != 1);
                    let a = fixed.update(&meas, &mut v_fixed);
                    let b = general.update_sized::<0>(&meas, &mut v_general);
                    assert_eq!(a, b, "case {k}, {variant:?}, tick {tick}");
                    if a.is_err() {
                        break;
                    }
                    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&v_fixed),
                        bits(&v_general),
                        "case {k}, {variant:?}, tick {tick}"
                    );
                    assert_eq!(
                        bits(fixed.signals().values()),
                        bits(general.signals().values()),
                        "case {k}, {variant:?}, tick {tick}"
                    );
                    assert_eq!(
                        bits(fixed.parameter_estimates().as_slice()),
                        bits(general.parameter_estimates().as_slice())
                    );
                    assert_eq!(
                        fixed.eta_estimate().to_bits(),
                        general.eta_estimate().to_bits()
                    );
                    // ψ̂ is in the signals on wanted ticks only
                    assert_eq!(
                        bits(fixed.fuzzy_centres().as_slice()),
                        bits(general.fuzzy_centres().as_slice()),
                        "case {k}, {variant:?}, tick {tick}"
                    );
                    ticks += 1;
                }
            }
        }
        assert!(ticks > 500, "{ticks} ticks compared");
    }

    /// Step 6 at the run-time size (`fuzzy_step::<0>`, which only more than seven joints
    /// reach, one joint at a time on the gathered centres) against the fixed size n, which
    /// every tick of n ≤ 7 joints takes: μ̂ and ψ̂ bit for bit, on the states of 30 ticks.
    #[test]
    fn fuzzy_step_at_run_time_is_the_fixed_size() {
        use axis::{JOINT, X, Y, Z};
        let mut compared = 0;
        for n in 1..=7 {
            let model = random_model(RandomModelSpec::chain(n), 900 + n as u64);
            let axes: Vec<usize> = [X, Y, Z]
                .into_iter()
                .chain(JOINT + 3..JOINT + n)
                .take(n)
                .collect();
            for variant in [Variant::Paper, Variant::Consistent] {
                let seed = 910 + 2 * n as u64 + (variant == Variant::Consistent) as u64;
                let mut general = square_controller(&model, axes.clone(), variant, seed);
                let mut fixed = square_controller(&model, axes.clone(), variant, seed);
                let mut r = rng(seed);
                let mut v = vec![0.0; n];
                for tick in 0..30 {
                    let (q, qd, _) = random_state(&model, &mut r);
                    let current: Vec<f64> = (0..n).map(|_| r.random_range(-3.0..3.0)).collect();
                    let meas = Measurement {
                        time: tick as f64 * 1e-4,
                        q: &q,
                        qd: &qd,
                        current: &current,
                        contact_force: [0.0; 3],
                    };
                    if general.update(&meas, &mut v).is_err() | fixed.update(&meas, &mut v).is_err()
                    {
                        break;
                    }
                    let slot = general.slot;
                    general.fuzzy_step::<0>(&meas, slot);
                    crate::sizes::by_size!(n, fixed.fuzzy_step(&meas, slot));
                    let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(
                        bits(&general.mu_hat),
                        bits(&fixed.mu_hat),
                        "n = {n}, {tick}"
                    );
                    assert_eq!(bits(&general.psi), bits(&fixed.psi), "n = {n}, {tick}");
                    compared += 1;
                }
            }
        }
        assert!(compared > 300, "{compared} ticks compared");
    }

    /// The adaptation step, with Y_bᵀ w stored and (at the fixed sizes) formed in place, against
    /// `mat_tr_vec` followed by the step of eq. (63) written out, bit for bit, with and without
    /// leakage and with entries clamped to the box.
    #[test]
    fn parameter_step_forms_the_transposed_product_in_place() {
        fn check<const N: usize>(rows: usize, seed: u64) {
            let mut r = rng(seed);
            let p = 1 + (seed as usize) % 9;
            let mut v = |n: usize, lo: f64, hi: f64| -> Vec<f64> {
                (0..n).map(|_| r.random_range(lo..hi)).collect()
            };
            let (y_b, w) = (v(rows * p, -3.0, 3.0), v(rows, -2.0, 2.0));
            let (p0, gamma) = (v(p, -1.0, 1.0), v(p, 0.0, 50.0));
            let p_start = v(p, -1.0, 1.0);
            let lower: Vec<f64> = p_start.iter().map(|x| x - 1e-3).collect();
            let upper: Vec<f64> = p_start.iter().map(|x| x + 1e-3).collect();
            for leak in [0.0, 0.3] {
                let mut want = p_start.clone();
                let mut y_w = vec![0.0; p];
                linalg::mat_tr_vec(&y_b, rows, &w, &mut y_w);
                for k in 0..p {
                    let rate = -gamma[k] * (y_w[k] + leak * (want[k] - p0[k]));
                    want[k] = (want[k] + 1e-4 * rate).clamp(lower[k], upper[k]);
                }
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                let mut stored = p_start.clone();
                parameter_step(&mut stored, &y_w, &p0, &gamma, leak, 1e-4, (&lower, &upper));
                assert_eq!(bits(&stored), bits(&want), "rows = {rows}, p = {p}");
                if N > 0 {
                    let mut fused = p_start.clone();
                    parameter_step_fused::<N>(
                        &mut fused,
                        (&y_b, &w),
                        &p0,
                        &gamma,
                        leak,
                        1e-4,
                        (&lower, &upper),
                    );
                    assert_eq!(bits(&fused), bits(&want), "N = {N}, p = {p}");
                }
            }
        }
        for seed in 0..20 {
            check::<0>(1 + seed as usize % 7, seed);
            check::<1>(1, seed);
            check::<2>(2, seed);
            check::<3>(3, seed);
            check::<7>(7, seed);
        }
    }

    /// The per-tick product against δ e^{−σt} by `exp` over 10⁵ ticks of a run's grid
    /// (t = k·T as the simulator forms it), within 5e-13 relative; off the grid it is `exp`.
    #[test]
    fn decay_follows_the_exponential() {
        for (delta, sigma, period) in [(0.1, 0.2, 1e-4), (2.0, 3.0, 1e-3), (0.5, 0.0, 2.5e-4)] {
            let mut decay = Decay::new(delta, sigma, period);
            let mut worst = 0.0f64;
            for k in 0..100_000u32 {
                let t = f64::from(k) * period;
                let exact = delta * (-sigma * t).exp();
                let got = decay.at(t);
                worst = worst.max((got - exact).abs() / exact);
            }
            assert!(worst <= 5e-13, "σ = {sigma}, T = {period}: {worst:e}");
            // a jump in time is re-anchored exactly
            assert_eq!(decay.at(0.123), delta * (-sigma * 0.123f64).exp());
            assert_eq!(decay.at(0.123), delta * (-sigma * 0.123f64).exp());
        }
    }
}
