//! Pre-run check of the RK4 substep against the plant's fast modes (see
//! [`crate::integrator`] for the analysis). Returns warnings; never prints.
//!
//! Both rates are evaluated at one configuration (the initial one when called through
//! [`crate::Simulator::preflight`]); the effective masses change with the configuration, so
//! this is an estimate, not a guarantee. Each warning carries `h·|λ|`, the product of the
//! substep and the mode's rate, and whether it exceeds RK4's stability limit.

use std::fmt;

use mrimp_dynamics::crba::mass_matrix;
use mrimp_dynamics::jacobian::frame_jacobian_from_kinematics;
use mrimp_dynamics::kinematics::frame_placement;
use mrimp_dynamics::Data;
use nalgebra::{DMatrix, Matrix3, Vector3};
use serde::Serialize;

use crate::integrator::{ACCURACY_LIMIT, RK4_IMAGINARY_AXIS_LIMIT, RK4_REAL_AXIS_LIMIT};
use crate::plant::Plant;

/// A mode the substep resolves poorly (`h·|λ| > ACCURACY_LIMIT`) or not at all (`unstable`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub enum StepWarning {
    /// The armature circuit of one joint (coupled to the link through the back-EMF).
    Drive {
        joint: usize,
        joint_name: String,
        /// L/R (s).
        electrical_time_constant: f64,
        /// Fastest root |λ| (1/s) of `(L s + R)(m s + c) + K_m K_b/r² = 0`.
        rate: f64,
        /// Effective link inertia m of the joint used for `rate` (kg·m² or kg).
        effective_inertia: f64,
        substep: f64,
        /// substep · rate.
        h_rate: f64,
        /// `h_rate` exceeds RK4's real-axis stability limit.
        unstable: bool,
    },
    /// A contact law against the smallest effective mass at the tool point.
    Contact {
        shape: usize,
        /// K_e (N/m).
        stiffness: f64,
        /// B_e (N·s/m).
        damping: f64,
        /// Smallest effective mass at the tool point over all directions (kg).
        min_effective_mass: f64,
        /// max(√(K_e/m), B_e/m) (1/s).
        rate: f64,
        substep: f64,
        h_rate: f64,
        /// `h_rate` exceeds RK4's stability limit on the imaginary axis.
        unstable: bool,
    },
}

impl fmt::Display for StepWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let verdict = |unstable: bool| {
            if unstable {
                "beyond RK4's stability limit: the run will blow up"
            } else {
                "RK4 is stable but resolves this mode inaccurately"
            }
        };
        match self {
            StepWarning::Drive {
                joint_name,
                electrical_time_constant,
                rate,
                substep,
                h_rate,
                unstable,
                ..
            } => write!(
                f,
                "substep {substep:.3e} s is coarse for the drive of joint '{joint_name}' \
                 (L/R = {electrical_time_constant:.3e} s, fastest rate {rate:.1} 1/s, \
                 h·rate = {h_rate:.3} > {ACCURACY_LIMIT}): {}; the armature needs a substep \
                 h < {:.3e} s (stable below {:.3e} s): use more substeps per tick",
                verdict(*unstable),
                ACCURACY_LIMIT / rate,
                RK4_REAL_AXIS_LIMIT / rate
            ),
            StepWarning::Contact {
                shape,
                stiffness,
                min_effective_mass,
                rate,
                substep,
                h_rate,
                unstable,
                ..
            } => write!(
                f,
                "substep {substep:.3e} s is coarse for contact with shape {shape} \
                 (K_e = {stiffness:.3e} N/m against {min_effective_mass:.3} kg, rate {rate:.1} \
                 1/s, h·rate = {h_rate:.3} > {ACCURACY_LIMIT}): {}; step too coarse for the \
                 contact stiffness: the contact frequency needs a substep h < {:.3e} s (stable \
                 below {:.3e} s): use more substeps per tick",
                verdict(*unstable),
                ACCURACY_LIMIT / rate,
                RK4_IMAGINARY_AXIS_LIMIT / rate
            ),
        }
    }
}

/// Rates of the fast modes at one configuration.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FastModes {
    /// Per joint: fastest root |λ| of the drive (1/s) and the effective inertia used.
    pub drive_rates: Vec<f64>,
    pub effective_inertias: Vec<f64>,
    /// Smallest effective mass at the tool point over all selected directions (kg);
    /// `+inf` if the tool point cannot move.
    pub min_effective_mass: f64,
    /// Per environment shape: max(√(K_e/m_min), B_e/m_min) (1/s).
    pub contact_rates: Vec<f64>,
}

/// The plant's fast modes at configuration `q` (allocates; call once before a run).
pub fn fast_modes(plant: &Plant, q: &[f64]) -> FastModes {
    let model = plant.model();
    let n = model.nv();
    let mut data = Data::new(model);
    let mut m: DMatrix<f64> = mass_matrix(model, &mut data, q).clone();
    for (i, a) in model.armature().iter().enumerate() {
        m[(i, i)] += *a;
    }
    let m_inv = m
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .unwrap_or_else(|| DMatrix::from_element(n, n, f64::INFINITY));
    let options = plant.options();
    let mut drive_rates = Vec::with_capacity(n);
    let mut effective_inertias = Vec::with_capacity(n);
    for (i, d) in plant.terms().iter().enumerate() {
        let m_i = 1.0 / m_inv[(i, i)];
        let mut c = d.damping;
        if d.friction > 0.0 {
            c += d.friction / options.friction_velocity;
        }
        let k2 = d.torque_per_amp * d.emf_per_speed;
        drive_rates.push(fastest_root(
            d.inductance * m_i,
            d.resistance * m_i + d.inductance * c,
            d.resistance * c + k2,
        ));
        effective_inertias.push(m_i);
    }
    // Tool point Jacobian (3×n) and J M⁻¹ Jᵀ.
    frame_jacobian_from_kinematics(model, &mut data, plant.tool_frame());
    let x = frame_placement(model, &data, plant.tool_frame());
    let arm = x.rot * plant.tool().offset().translation.vector;
    let mut jp = DMatrix::zeros(3, n);
    for c in 0..n {
        let col = data.jacobian.column(c);
        let ang = Vector3::new(col[0], col[1], col[2]);
        let lin = Vector3::new(col[3], col[4], col[5]);
        jp.set_column(c, &(lin + ang.cross(&arm)));
    }
    let a = &jp * &m_inv * jp.transpose();
    let a3 = Matrix3::from_fn(|r, c| a[(r, c)]);
    let lambda_max = a3
        .symmetric_eigenvalues()
        .iter()
        .fold(0.0f64, |acc, &l| acc.max(l));
    let min_effective_mass = if lambda_max > 0.0 {
        1.0 / lambda_max
    } else {
        f64::INFINITY
    };
    let env = plant.environment();
    let contact_rates = (0..env.len())
        .filter_map(|id| env.get(id))
        .map(|(_, law)| {
            (law.stiffness() * lambda_max)
                .sqrt()
                .max(law.damping() * lambda_max)
        })
        .collect();
    FastModes {
        drive_rates,
        effective_inertias,
        min_effective_mass,
        contact_rates,
    }
}

/// Largest |root| of `a s² + b s + c = 0` (a > 0).
fn fastest_root(a: f64, b: f64, c: f64) -> f64 {
    let disc = b * b - 4.0 * a * c;
    if disc >= 0.0 {
        (b.abs() + disc.sqrt()) / (2.0 * a)
    } else {
        (c / a).sqrt()
    }
}

/// Warnings for an RK4 substep `substep` (s) at configuration `q`; empty when every fast mode
/// has `h·|λ| ≤ ACCURACY_LIMIT`.
pub fn check_substep(plant: &Plant, q: &[f64], substep: f64) -> Vec<StepWarning> {
    let modes = fast_modes(plant, q);
    let model = plant.model();
    let mut warnings = Vec::new();
    for (i, (&rate, d)) in modes.drive_rates.iter().zip(plant.terms()).enumerate() {
        let h_rate = substep * rate;
        if h_rate > ACCURACY_LIMIT {
            warnings.push(StepWarning::Drive {
                joint: i,
                joint_name: model.joint(i).name.clone(),
                electrical_time_constant: d.inductance / d.resistance,
                rate,
                effective_inertia: modes.effective_inertias[i],
                substep,
                h_rate,
                unstable: h_rate > RK4_REAL_AXIS_LIMIT,
            });
        }
    }
    let env = plant.environment();
    for (id, &rate) in modes.contact_rates.iter().enumerate() {
        let h_rate = substep * rate;
        if h_rate > ACCURACY_LIMIT {
            let (_, law) = env.get(id).expect("shape id in range");
            warnings.push(StepWarning::Contact {
                shape: id,
                stiffness: law.stiffness(),
                damping: law.damping(),
                min_effective_mass: modes.min_effective_mass,
                rate,
                substep,
                h_rate,
                unstable: h_rate > RK4_IMAGINARY_AXIS_LIMIT,
            });
        }
    }
    warnings
}
