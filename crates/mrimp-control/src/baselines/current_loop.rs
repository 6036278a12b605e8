//! An ideal current loop for torque-level laws: link torque → armature current → voltage.
//!
//! With the plant of `mrimp_sim::plant` (eqs. 1–3 with the drive of joint i),
//! `(D + J_m/r²) q̈ + C q̇ + G = K_m r⁻¹ I_a − B_m r⁻² q̇ − Jᵀ F_e` and
//! `L İ_a = v − R I_a − K_b r⁻¹ q̇ − φ`, a rigid-body torque τ* is produced by the current
//!
//! ```text
//! I* = r K_m⁻¹ (τ* + J_m r⁻² q̈_ff + B_m r⁻² q̇)
//! ```
//!
//! (rotor inertia and damping compensated with the nominal drive data), and the current is
//! driven to I* by `v = R I* + K_b r⁻¹ q̇ + k_c (I* − I_a)`: the steady-state voltage plus a
//! proportional correction. k_c defaults to L/(2T): half the dead-beat gain L/T of the
//! inductance at the control period, fast (time constant ≈ 2T) without ringing. The loop is
//! "ideal" in that it uses exact nominal drive data and no integrator; it does not reject φ.

use mrimp_dynamics::Model;

/// Per-joint nominal drive data and the current gain.
#[derive(Clone, Debug)]
pub struct CurrentLoop {
    resistance: Vec<f64>,
    back_emf: Vec<f64>,
    torque_constant: Vec<f64>,
    rotor_inertia: Vec<f64>,
    rotor_damping: Vec<f64>,
    gear: Vec<f64>,
    limit: Vec<f64>,
    gain: Vec<f64>,
    saturate: bool,
}

impl CurrentLoop {
    /// From the nominal model's drives; `gain` k_c (V/A) or None for L/(2T) per joint.
    pub fn new(model: &Model, period: f64, gain: Option<f64>, saturate: bool) -> Self {
        let d = model.drives();
        let col = |f: &dyn Fn(&mrimp_dynamics::Drive) -> f64| d.iter().map(f).collect();
        Self {
            resistance: col(&|x| x.resistance),
            back_emf: col(&|x| x.back_emf_constant),
            torque_constant: col(&|x| x.torque_constant),
            rotor_inertia: col(&|x| x.rotor_inertia),
            rotor_damping: col(&|x| x.rotor_damping),
            gear: col(&|x| x.gear_ratio),
            limit: col(&|x| x.voltage_limit),
            gain: col(&|x| gain.unwrap_or(x.inductance / (2.0 * period))),
            saturate,
        }
    }

    /// Voltages for the link torques `tau` (n) at joint velocity `qd`, feed-forward
    /// acceleration `qdd_ff` and measured current `current`.
    pub fn voltages(
        &self,
        tau: &[f64],
        qd: &[f64],
        qdd_ff: &[f64],
        current: &[f64],
        out: &mut [f64],
    ) {
        for i in 0..out.len() {
            let r = self.gear[i];
            let rotor =
                (self.rotor_inertia[i] * qdd_ff[i] + self.rotor_damping[i] * qd[i]) / (r * r);
            let i_ref = r / self.torque_constant[i] * (tau[i] + rotor);
            let mut v = self.resistance[i] * i_ref
                + self.back_emf[i] * qd[i] / r
                + self.gain[i] * (i_ref - current[i]);
            if self.saturate {
                v = v.clamp(-self.limit[i], self.limit[i]);
            }
            out[i] = v;
        }
    }
}
