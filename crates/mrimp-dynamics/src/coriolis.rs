//! The Coriolis matrix C(q, q̇) of the Slotine-Li factorisation.
//!
//! Column k of C is the Slotine-Li pass with q̇_r = e_k, q̈_r = 0 and no gravity, so C is exactly
//! the matrix that [`crate::rnea::slotine_li`] applies to q̇_r. With this C, Ḋ = C + Cᵀ, hence
//! Ḋ − 2C is skew symmetric (Property 2); the test suite checks it by finite differences.

use crate::data::Data;
use crate::model::Model;
use crate::rnea::{backward_torques, body_velocities, slotine_li_forces, Target};

/// C(q, q̇) (n×n) into `data.coriolis`; overwrites kinematics, `v`, `v_r`, `a`, `f`.
pub fn coriolis_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> &'d nalgebra::DMatrix<f64> {
    body_velocities(model, data, q, qd);
    for k in 0..model.nv() {
        slotine_li_forces(
            model,
            data,
            |i| if i == k { 1.0 } else { 0.0 },
            |_| 0.0,
            false,
        );
        backward_torques(model, data, Target::Scratch);
        data.coriolis.set_column(k, &data.scratch);
    }
    &data.coriolis
}
