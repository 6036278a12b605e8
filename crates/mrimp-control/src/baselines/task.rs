//! Task coordinates of the tool frame shared by the torque-level baselines: x, J, J̇ of the
//! selected world position coordinates (eq. 4), without allocation.

use mrimp_dynamics::jacobian::frame_jacobian_time_derivative;
use mrimp_dynamics::kinematics::frame_placement;
use mrimp_dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector};

use crate::TaskSpace;

pub(super) struct TaskState {
    pub x: DVector<f64>,
    pub xdot: DVector<f64>,
    pub jac: DMatrix<f64>,
    pub jac_dot: DMatrix<f64>,
    qd: DVector<f64>,
}

impl TaskState {
    pub fn new(m: usize, n: usize) -> Self {
        Self {
            x: DVector::zeros(m),
            xdot: DVector::zeros(m),
            jac: DMatrix::zeros(m, n),
            jac_dot: DMatrix::zeros(m, n),
            qd: DVector::zeros(n),
        }
    }

    /// x, ẋ = J q̇, J and J̇ at (q, q̇).
    pub fn update(
        &mut self,
        model: &Model,
        data: &mut Data,
        task: &TaskSpace,
        q: &[f64],
        qd: &[f64],
    ) {
        frame_jacobian_time_derivative(model, data, q, qd, task.frame);
        let placement = frame_placement(model, data, task.frame);
        for (r, &axis) in task.axes.iter().enumerate() {
            self.x[r] = placement.trans[axis];
            for c in 0..model.nv() {
                self.jac[(r, c)] = data.jacobian[(3 + axis, c)];
                self.jac_dot[(r, c)] = data.jacobian_dot[(3 + axis, c)];
            }
        }
        self.qd.copy_from_slice(qd);
        self.jac.mul_to(&self.qd, &mut self.xdot);
    }
}

/// Checks the task space against the model.
pub(super) fn check_task(model: &Model, task: &TaskSpace) -> Result<(), crate::ConfigError> {
    let (n, m) = (model.nv(), task.axes.len());
    if !model.has_drives() {
        return Err(crate::ConfigError(
            "the controller's model needs drive data".into(),
        ));
    }
    if task.frame >= model.frames().len() {
        return Err(crate::ConfigError(format!(
            "task frame index {} does not exist",
            task.frame
        )));
    }
    if m == 0 || m > n {
        return Err(crate::ConfigError(format!(
            "task space has {m} coordinates for {n} joints: need 1 ≤ m ≤ n"
        )));
    }
    if let Some(&a) = task.axes.iter().find(|&&a| a > 2) {
        return Err(crate::ConfigError(format!(
            "task axis {a} is not 0 (x), 1 (y) or 2 (z)"
        )));
    }
    Ok(())
}
