//! Composite rigid body algorithm: the joint-space inertia matrix D(q).

use crate::data::Data;
use crate::kinematics::forward_kinematics;
use crate::model::Model;

/// D(q) (n×n) into `data.mass_matrix`, both triangles filled (symmetric by construction).
/// Rotor inertia is not included; see [`crate::aba::forward_dynamics`] and
/// [`Model::armature`]. Overwrites the kinematics fields.
pub fn mass_matrix<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d nalgebra::DMatrix<f64> {
    forward_kinematics(model, data, q);
    mass_matrix_from_kinematics(model, data);
    &data.mass_matrix
}

/// As [`mass_matrix`], for kinematics already computed at the current `q`.
pub fn mass_matrix_from_kinematics(model: &Model, data: &mut Data) {
    let n = model.nv();
    // Entries between bodies on different branches stay zero.
    data.mass_matrix.fill(0.0);
    data.composite.copy_from_slice(model.inertias());
    for i in (0..n).rev() {
        if let Some(p) = model.joint(i).parent {
            let moved = data.parent_x_body[i].act_inertia(&data.composite[i]);
            data.composite[p] += moved;
        }
    }
    for i in 0..n {
        let s_i = model.joint(i).motion_subspace();
        let mut f = data.composite[i].mul_motion(&s_i);
        data.mass_matrix[(i, i)] = s_i.dot(&f);
        let mut j = i;
        while let Some(p) = model.joint(j).parent {
            f = data.parent_x_body[j].act_force(&f);
            j = p;
            let dij = model.joint(j).motion_subspace().dot(&f);
            data.mass_matrix[(i, j)] = dij;
            data.mass_matrix[(j, i)] = dij;
        }
    }
}
