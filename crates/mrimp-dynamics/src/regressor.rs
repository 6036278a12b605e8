//! Regressors linear in the inertial and drive parameters.
//!
//! * classical `Y(q, q̇, q̈)·π = τ` ([`regressor`]);
//! * Slotine-Li `Y(q, q̇, q̇_r, q̈_r)·π = τ_SL` ([`slotine_li_regressor`]);
//! * voltage level `Y_v(q, q̇, q̇_r, q̈_r)·P`, the left side of the control law (53)
//!   ([`voltage_regressor`]), derived for n joints in `docs/regressor.md`.
//!
//! π stacks 10 parameters per body in the order of [`crate::spatial::Inertia`]:
//! `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`, inertia about the body frame origin.

mod body;

use nalgebra::DVector;

use crate::data::Data;
use crate::kinematics::forward_kinematics;
use crate::model::Model;
use crate::planar;
use crate::rnea::base_acceleration;
use crate::spatial::{Inertia, Motion, PARAMS_PER_BODY};
use body::BodyRegressor;

/// Classical regressor into `data.regressor` (n × 10n): `Y·π = τ` of [`crate::rnea::rnea`].
pub fn regressor<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> &'d nalgebra::DMatrix<f64> {
    assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
    assert_eq!(qdd.len(), model.nv(), "qdd has the wrong length");
    dispatch(model, data, q, qd, None, qdd);
    &data.regressor
}

/// Slotine-Li regressor into `data.regressor` (n × 10n): `Y·π = τ_SL` of
/// [`crate::rnea::slotine_li`], with the skew-symmetric factorisation of C.
pub fn slotine_li_regressor<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> &'d nalgebra::DMatrix<f64> {
    assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
    assert_eq!(qd_r.len(), model.nv(), "qd_r has the wrong length");
    assert_eq!(qdd_r.len(), model.nv(), "qdd_r has the wrong length");
    dispatch(model, data, q, qd, Some(qd_r), qdd_r);
    &data.regressor
}

/// [`slotine_li_regressor`] for kinematics (`data.parent_x_body`, `data.world_x_body`) already
/// at the current q, e.g. from [`crate::jacobian::frame_jacobian_time_derivative`] at the same
/// q: a controller that needs J, J̇ and Y_SL at one configuration computes the placements once.
pub fn slotine_li_regressor_from_kinematics<'d>(
    model: &Model,
    data: &'d mut Data,
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> &'d nalgebra::DMatrix<f64> {
    assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
    assert_eq!(qd_r.len(), model.nv(), "qd_r has the wrong length");
    assert_eq!(qdd_r.len(), model.nv(), "qdd_r has the wrong length");
    match model.planar_joints() {
        Some(joints) => planar::regressor(model, joints, data, qd, Some(qd_r), qdd_r),
        None => assemble(model, data, qd, Some(qd_r), qdd_r),
    }
    &data.regressor
}

/// Offsets, in a body's block of π, of the only parameters a planar model's τ depends on (see
/// `planar.rs`): m, m·c_x, m·c_y, I_zz. Every other column of its regressors is exactly zero.
pub const PLANAR_PARAMETERS: [usize; 4] = planar::VISIBLE;

/// For a planar model, the columns [`PLANAR_PARAMETERS`] of [`slotine_li_regressor_from_kinematics`]
/// (the only ones that can be nonzero) into `data.planar_regressor` (n × 4n: body i's
/// parameter `PLANAR_PARAMETERS[k]` in column 4i + k), the same numbers, from kinematics already
/// at the current q; `None` (nothing written) for any other model. A controller that needs a few
/// columns of Y_SL reads them here: 4 of 10 columns per body are computed and zeroed.
pub fn planar_slotine_li_regressor_from_kinematics<'d>(
    model: &Model,
    data: &'d mut Data,
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> Option<&'d nalgebra::DMatrix<f64>> {
    let joints = model.planar_joints()?;
    assert_eq!(qd.len(), model.nv(), "qd has the wrong length");
    assert_eq!(qd_r.len(), model.nv(), "qd_r has the wrong length");
    assert_eq!(qdd_r.len(), model.nv(), "qdd_r has the wrong length");
    planar::visible_regressor(model, joints, data, qd, Some(qd_r), qdd_r);
    Some(&data.planar_regressor)
}

/// [`planar_slotine_li_regressor_from_kinematics`] on the compact placements that
/// [`crate::jacobian::planar_frame_rates`] left in `data` (at the current q; `_rates` is its
/// result, the proof that it ran on this model at N joints) instead of the transforms: the
/// same recursion on the same numbers, so the same matrix (n × 4n) bit for bit, into
/// `data.planar_regressor`, with the joint loop at the fixed N. The controller's tick computes
/// J, J̇ and these columns of Y_SL (the body columns of Y in eq. 51) from one set of placements
/// that never becomes 3×3.
#[inline(always)]
pub fn planar_slotine_li_regressor_from_rates<'d, const N: usize>(
    model: &Model,
    data: &'d mut Data,
    _rates: &crate::jacobian::PlanarFrameRates<N>,
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> &'d nalgebra::DMatrix<f64> {
    let joints = model
        .planar_joints()
        .expect("the rates come from a planar model");
    assert!(
        qd.len() == N && qd_r.len() == N && qdd_r.len() == N,
        "qd, qd_r or qdd_r has the wrong length"
    );
    planar::visible_regressor_fixed::<N>(model, joints, data, (qd, qd_r, qdd_r));
    &data.planar_regressor
}

/// Kinematics and assembly, planar or general.
fn dispatch(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qd_r: Option<&[f64]>,
    qdd_r: &[f64],
) {
    match model.planar_joints() {
        Some(joints) => {
            planar::kinematics(model, joints, data, q);
            planar::regressor(model, joints, data, qd, qd_r, qdd_r);
        }
        None => {
            forward_kinematics(model, data, q);
            assemble(model, data, qd, qd_r, qdd_r);
        }
    }
}

/// One forward sweep on kinematics already at q: the Slotine-Li recursion
/// `v_i = iXλ v_λ + S_i q̇_i`, `v_r,i = iXλ v_r,λ + S_i q̇_r,i`,
/// `a_r,i = iXλ a_r,λ + S_i q̈_r,i + v_i × S_i q̇_r,i` (`qd_r = None`: the classical case,
/// v_r = v), then body i's block `A_i` and its rows `u_jᵀ A_i` for every ancestor j, with
/// u_j = S_j in body-i coordinates. Writes `data.v`, `data.v_r`, `data.a`, `data.world_subspace`.
///
/// Block i of Y (columns 10i..10i+10) is contiguous in the column-major matrix; it is zeroed
/// and filled while it sits in L1, and entries of non-ancestor rows stay zero.
fn assemble(model: &Model, data: &mut Data, qd: &[f64], qd_r: Option<&[f64]>, qdd_r: &[f64]) {
    let n = model.nv();
    let a0 = base_acceleration(model, true);
    let y = data.regressor.as_mut_slice();
    for (i, joint) in model.joints().iter().enumerate() {
        let s = joint.motion_subspace();
        let x = &data.parent_x_body[i];
        let (v_p, vr_p, a_p) = match joint.parent {
            Some(p) => (data.v[p], data.v_r[p], data.a[p]),
            None => (Motion::ZERO, Motion::ZERO, a0),
        };
        let v = x.inv_act_motion(&v_p) + s.scale(qd[i]);
        let (v_r, vrj) = match qd_r {
            Some(qd_r) => {
                let vrj = s.scale(qd_r[i]);
                (x.inv_act_motion(&vr_p) + vrj, vrj)
            }
            None => (v, s.scale(qd[i])),
        };
        let a_r = x.inv_act_motion(&a_p) + s.scale(qdd_r[i]) + v.cross_motion(&vrj);
        data.v[i] = v;
        data.v_r[i] = v_r;
        data.a[i] = a_r;
        let world_x_i = data.world_x_body[i];
        data.world_subspace[i] = model.subspace_in(i, &world_x_i);

        let block = BodyRegressor::new(&v, &v_r, &a_r);
        let cols = &mut y[PARAMS_PER_BODY * n * i..PARAMS_PER_BODY * n * (i + 1)];
        // one fill of the whole block: per-run fills of only the non-ancestor rows cost more
        // in call overhead than they save
        cols.fill(0.0);
        for &j in model.ancestors(i) {
            let u = if j == i {
                s
            } else {
                world_x_i.inv_act_motion(&data.world_subspace[j])
            };
            for (k, value) in block.row(&u).into_iter().enumerate() {
                cols[k * n + j] = value;
            }
        }
    }
}

/// π: the model's inertial parameters, 10 per body, matching [`regressor`]'s columns.
pub fn inertial_parameters(model: &Model) -> DVector<f64> {
    let mut pi = DVector::zeros(model.num_inertial_parameters());
    for (i, inertia) in model.inertias().iter().enumerate() {
        let p = inertia.to_parameters();
        pi.rows_mut(PARAMS_PER_BODY * i, PARAMS_PER_BODY)
            .copy_from_slice(&p);
    }
    pi
}

/// Names of π's entries, `"<body>.<param>"`, e.g. `"link2.Izz"`.
pub fn inertial_parameter_names(model: &Model) -> Vec<String> {
    model
        .joints()
        .iter()
        .flat_map(|j| {
            Inertia::PARAMETER_NAMES
                .iter()
                .map(move |p| format!("{}.{}", j.body_name, p))
        })
        .collect()
}

/// Column layout of the voltage-level regressor.
///
/// Row i of eq. (53)'s model term, for joint i with drive (R, L, K_b, K_m, J_m, B_m, r):
/// `c_i τ_SL,i + (R J_m / (K_m r))_i q̈_r,i + (R B_m / (K_m r) + K_b / r)_i q̇_r,i`
/// with `c_i = R_i r_i / K_m,i`. All constants sit in P, as in Appendix A: the body block of P
/// is `κ π` with `κ = c` of the first joint, and row i of the body block of Y_v is scaled by the
/// known ratio `c_i / κ` (exactly 1 when every motor is the same, as in the paper). Joints whose
/// drives are identical share the two drive parameters (one "drive group"), which is how the
/// paper's Y₁₁/Y₂₁ and Y₁₆/Y₂₆ columns arise.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct VoltageLayout {
    /// κ (V/(N·m)).
    pub kappa: f64,
    /// `c_i / κ` per joint.
    pub row_scale: Vec<f64>,
    /// Drive group of each joint.
    pub group_of_joint: Vec<usize>,
    /// Number of drive groups.
    pub num_groups: usize,
    num_bodies: usize,
}

impl VoltageLayout {
    /// Layout for `model`'s drives; empty (zero parameters) for a model without drives.
    pub fn new(model: &Model) -> Self {
        let drives = model.drives();
        if drives.is_empty() {
            return Self::default();
        }
        let kappa = drives[0].volts_per_link_torque();
        let row_scale = drives
            .iter()
            .map(|d| d.volts_per_link_torque() / kappa)
            .collect();
        let mut representatives: Vec<usize> = Vec::new();
        let mut group_of_joint = Vec::with_capacity(drives.len());
        for (i, d) in drives.iter().enumerate() {
            match representatives.iter().position(|&r| drives[r].same_as(d)) {
                Some(g) => group_of_joint.push(g),
                None => {
                    representatives.push(i);
                    group_of_joint.push(representatives.len() - 1);
                }
            }
        }
        Self {
            kappa,
            row_scale,
            group_of_joint,
            num_groups: representatives.len(),
            num_bodies: model.nv(),
        }
    }

    /// Total number of columns: 10 per body plus 2 per drive group (0 without drives).
    pub fn num_parameters(&self) -> usize {
        if self.row_scale.is_empty() {
            0
        } else {
            PARAMS_PER_BODY * self.num_bodies + 2 * self.num_groups
        }
    }

    /// Column of group g's rotor-inertia parameter `R J_m / (K_m r)`.
    pub fn inertia_column(&self, group: usize) -> usize {
        PARAMS_PER_BODY * self.num_bodies + group
    }

    /// Column of group g's damping/back-EMF parameter `R B_m / (K_m r) + K_b / r`.
    pub fn damping_column(&self, group: usize) -> usize {
        PARAMS_PER_BODY * self.num_bodies + self.num_groups + group
    }
}

/// Voltage-level regressor into `data.voltage_regressor` (n × P): for the parameters of
/// [`voltage_parameters`],
/// `Y_v·P = R K_m⁻¹ [ r (D q̈_r + C q̇_r + G) + J_m r⁻¹ q̈_r + B_m r⁻¹ q̇_r ] + K_b r⁻¹ q̇_r`,
/// the model part of eq. (53) obtained from eqs. (27)–(30), (47) and (51).
///
/// Panics if the model has no drives. Overwrites `data.regressor` too.
pub fn voltage_regressor<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qd_r: &[f64],
    qdd_r: &[f64],
) -> &'d nalgebra::DMatrix<f64> {
    assert!(model.has_drives(), "the voltage regressor needs drive data");
    slotine_li_regressor(model, data, q, qd, qd_r, qdd_r);
    let layout = &data.voltage_layout;
    let n = model.nv();
    let body = PARAMS_PER_BODY * n * n;
    // column-major: scale every column of the body part row-wise, contiguously
    let (yv_body, yv_drive) = data.voltage_regressor.as_mut_slice().split_at_mut(body);
    for (out, col) in yv_body
        .chunks_exact_mut(n)
        .zip(data.regressor.as_slice().chunks_exact(n))
    {
        for ((o, y), s) in out.iter_mut().zip(col).zip(&layout.row_scale) {
            *o = s * y;
        }
    }
    yv_drive.fill(0.0);
    for i in 0..n {
        let g = layout.group_of_joint[i];
        let base = PARAMS_PER_BODY * n;
        yv_drive[(layout.inertia_column(g) - base) * n + i] = qdd_r[i];
        yv_drive[(layout.damping_column(g) - base) * n + i] = qd_r[i];
    }
    &data.voltage_regressor
}

/// P of [`voltage_regressor`]: `[κ π; R J_m/(K_m r) per group; R B_m/(K_m r) + K_b/r per group]`.
pub fn voltage_parameters(model: &Model) -> DVector<f64> {
    let layout = VoltageLayout::new(model);
    let mut p = DVector::zeros(layout.num_parameters());
    if layout.num_parameters() == 0 {
        return p;
    }
    let body_cols = model.num_inertial_parameters();
    p.rows_mut(0, body_cols)
        .copy_from(&(inertial_parameters(model) * layout.kappa));
    for (i, d) in model.drives().iter().enumerate() {
        let g = layout.group_of_joint[i];
        let c = d.resistance / (d.torque_constant * d.gear_ratio);
        p[layout.inertia_column(g)] = c * d.rotor_inertia;
        p[layout.damping_column(g)] = c * d.rotor_damping + d.back_emf_constant / d.gear_ratio;
    }
    p
}

/// Names of P's entries: body parameters prefixed `κ·`, then `drive<g>.Jm` and `drive<g>.Bm_Kb`
/// with the joints of each group.
pub fn voltage_parameter_names(model: &Model) -> Vec<String> {
    let layout = VoltageLayout::new(model);
    if layout.num_parameters() == 0 {
        return Vec::new();
    }
    let mut names: Vec<String> = inertial_parameter_names(model)
        .into_iter()
        .map(|s| format!("kappa*{s}"))
        .collect();
    let members = |g: usize| -> String {
        model
            .joints()
            .iter()
            .zip(&layout.group_of_joint)
            .filter(|(_, &gj)| gj == g)
            .map(|(j, _)| j.name.as_str())
            .collect::<Vec<_>>()
            .join("+")
    };
    for g in 0..layout.num_groups {
        names.push(format!("drive[{}].RJm/(Km r)", members(g)));
    }
    for g in 0..layout.num_groups {
        names.push(format!("drive[{}].RBm/(Km r)+Kb/r", members(g)));
    }
    names
}
