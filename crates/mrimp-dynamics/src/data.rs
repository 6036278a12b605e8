//! Preallocated workspace for the algorithms; one per model, reused across calls.
//!
//! Every algorithm writes its result into a documented field here and allocates nothing.

use nalgebra::{DMatrix, DVector, Matrix6xX};

use crate::aba::AbaBody;

use crate::model::Model;
use crate::planar::PlanarBody;
use crate::planar_pass::PassBody;
use crate::regressor::VoltageLayout;
use crate::spatial::{Force, Inertia, Motion, Transform, PARAMS_PER_BODY};

/// Workspace of one [`Model`]. Create with [`Data::new`]; sizes never change afterwards.
#[derive(Clone, Debug)]
pub struct Data {
    /// `parent_X_i` at the last configuration (per body).
    pub parent_x_body: Vec<Transform>,
    /// `world_X_i` at the last configuration (per body), written by forward kinematics.
    pub world_x_body: Vec<Transform>,
    /// Body spatial velocities in body coordinates.
    pub v: Vec<Motion>,
    /// Body spatial accelerations (or reference accelerations) in body coordinates.
    pub a: Vec<Motion>,
    /// Reference velocities v_r in body coordinates (Slotine-Li passes).
    pub v_r: Vec<Motion>,
    /// Body forces in body coordinates.
    pub f: Vec<Force>,
    /// Joint torques τ from [`crate::rnea::rnea`] (n).
    pub tau: DVector<f64>,
    /// Slotine-Li torques τ_SL from [`crate::rnea::slotine_li`] (n).
    pub tau_sl: DVector<f64>,
    /// Generalised gravity G(q) from [`crate::rnea::gravity`] (n).
    pub gravity: DVector<f64>,
    /// Joint accelerations q̈ from [`crate::aba::forward_dynamics`] (n).
    pub qdd: DVector<f64>,
    /// Mass matrix D(q) (n×n, full and symmetric) from [`crate::crba::mass_matrix`].
    pub mass_matrix: DMatrix<f64>,
    /// Coriolis matrix C(q, q̇) (n×n) from [`crate::coriolis::coriolis_matrix`].
    pub coriolis: DMatrix<f64>,
    /// Composite inertias (CRBA) in world coordinates.
    pub(crate) composite: Vec<Inertia>,
    /// Per-body state of the articulated-body algorithm ([`crate::aba`]).
    pub(crate) aba: Vec<AbaBody>,
    /// Frame Jacobian (6×n, rows: angular then linear, world-aligned) from
    /// [`crate::jacobian::frame_jacobian`].
    pub jacobian: Matrix6xX<f64>,
    /// Its time derivative J̇ (6×n) from [`crate::jacobian::frame_jacobian_time_derivative`].
    pub jacobian_dot: Matrix6xX<f64>,
    /// Joint motion subspaces in world coordinates.
    pub(crate) world_subspace: Vec<Motion>,
    /// Inertial regressor Y (n × 10n) from [`crate::regressor`]; rows = joints.
    pub regressor: DMatrix<f64>,
    /// The visible columns of a planar model's Y_SL (n × 4n, body i's m, m·c_x, m·c_y, I_zz at
    /// 4i..4i + 4) from [`crate::regressor::planar_slotine_li_regressor_from_kinematics`].
    pub planar_regressor: DMatrix<f64>,
    /// Voltage-level regressor Y_v (n × layout.num_parameters()) from
    /// [`crate::regressor::voltage_regressor`]; empty for a model without drives.
    pub voltage_regressor: DMatrix<f64>,
    /// Parameter layout of [`Data::voltage_regressor`].
    pub voltage_layout: VoltageLayout,
    /// Scratch vector of length n.
    pub(crate) scratch: DVector<f64>,
    /// Per-body scratch of the planar fast path ([`crate::planar`]).
    pub(crate) planar: Vec<PlanarBody>,
    /// Per-body state of [`crate::planar_pass`] (world placements and velocities).
    pub(crate) pass: Vec<PassBody>,
}

impl Data {
    pub fn new(model: &Model) -> Self {
        let n = model.nv();
        let layout = VoltageLayout::new(model);
        Self {
            parent_x_body: vec![Transform::IDENTITY; n],
            world_x_body: vec![Transform::IDENTITY; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            v_r: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            tau: DVector::zeros(n),
            tau_sl: DVector::zeros(n),
            gravity: DVector::zeros(n),
            qdd: DVector::zeros(n),
            mass_matrix: DMatrix::zeros(n, n),
            coriolis: DMatrix::zeros(n, n),
            composite: vec![Inertia::ZERO; n],
            aba: vec![AbaBody::default(); n],
            jacobian: Matrix6xX::zeros(n),
            jacobian_dot: Matrix6xX::zeros(n),
            world_subspace: vec![Motion::ZERO; n],
            regressor: DMatrix::zeros(n, PARAMS_PER_BODY * n),
            planar_regressor: DMatrix::zeros(n, crate::planar::VISIBLE.len() * n),
            voltage_regressor: DMatrix::zeros(n, layout.num_parameters()),
            voltage_layout: layout,
            scratch: DVector::zeros(n),
            planar: vec![PlanarBody::default(); n],
            pass: vec![PassBody::default(); n],
        }
    }
}
