//! Mechanical energy of the arm, for conservation tests and simulation records.

use crate::data::Data;
use crate::model::Model;
use crate::rnea::body_velocities;

/// Kinetic energy `½ q̇ᵀ (D + diag(J_m/r²)) q̇` (J), computed body by body.
/// Overwrites kinematics and `data.v`.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    body_velocities(model, data, q, qd);
    let bodies: f64 = (0..model.nv())
        .map(|i| 0.5 * data.v[i].dot(&model.inertia(i).mul_motion(&data.v[i])))
        .sum();
    let rotors: f64 = model
        .armature()
        .iter()
        .zip(qd)
        .map(|(j, w)| 0.5 * j * w * w)
        .sum();
    bodies + rotors
}

/// Gravitational potential energy `−Σ m_i g·c_i` (J), zero at the world origin.
/// Needs kinematics at the current q (call after [`kinetic_energy`] or forward kinematics).
pub fn potential_energy_from_kinematics(model: &Model, data: &Data) -> f64 {
    let g = model.gravity();
    (0..model.nv())
        .map(|i| {
            let inertia = model.inertia(i);
            let x = &data.world_x_body[i];
            // m·c in world = R h + m p, so no division by the mass is needed
            let h_world = x.rot * inertia.first_moment + x.trans * inertia.mass;
            -g.dot(&h_world)
        })
        .sum()
}

/// Total mechanical energy at (q, q̇) (J).
pub fn mechanical_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    let t = kinetic_energy(model, data, q, qd);
    t + potential_energy_from_kinematics(model, data)
}
