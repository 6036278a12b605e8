//! Composite rigid body algorithm: the joint-space inertia matrix D(q).

use crate::data::Data;
use crate::kinematics::forward_kinematics;
use crate::model::Model;
use crate::planar;

/// D(q) (n×n) into `data.mass_matrix`, both triangles filled (symmetric by construction).
/// Rotor inertia is not included; see [`crate::aba::forward_dynamics`] and
/// [`Model::armature`]. Overwrites the kinematics fields.
pub fn mass_matrix<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d nalgebra::DMatrix<f64> {
    match model.planar_joints() {
        Some(joints) => {
            planar::kinematics(model, joints, data, q);
            planar::mass_matrix_from_kinematics(model, joints, data);
        }
        None => {
            forward_kinematics(model, data, q);
            mass_matrix_from_kinematics(model, data);
        }
    }
    &data.mass_matrix
}

/// As [`mass_matrix`], for kinematics already computed at the current `q`.
///
/// Works in world coordinates (as Pinocchio does): each body inertia is moved to the world
/// once, composites are plain sums, and `D_ij = S_jᵀ (I_i^c S_i)` needs no transform per pair.
/// One backward sweep: when body i is reached all its descendants have been added into its
/// composite, so its column is final and the composite can be passed on to the parent.
pub fn mass_matrix_from_kinematics(model: &Model, data: &mut Data) {
    if let Some(joints) = model.planar_joints() {
        planar::mass_matrix_from_kinematics(model, joints, data);
        return;
    }
    let n = model.nv();
    for i in 0..n {
        data.composite[i] = data.world_x_body[i].act_inertia(model.inertia(i));
        data.world_subspace[i] = model.subspace_in(i, &data.world_x_body[i]);
    }
    let d = data.mass_matrix.as_mut_slice();
    // Entries between bodies on different branches are zero; in a chain every entry is
    // written below. (Zeroing only those runs costs more in fill calls than it saves.)
    if !model.is_chain() {
        d.fill(0.0);
    }
    for i in (0..n).rev() {
        // parents precede children: body i's composite is final, its parent's is in `head`
        let (head, tail) = data.composite.split_at_mut(i);
        let composite = &tail[0];
        let f = composite.mul_motion(&data.world_subspace[i]);
        for &j in model.ancestors(i) {
            let dij = data.world_subspace[j].dot(&f);
            d[i * n + j] = dij;
            d[j * n + i] = dij;
        }
        if let Some(p) = model.joint(i).parent {
            head[p] += *composite;
        }
    }
}
