//! Physics identities on random chains and trees of 1 to 30 joints (revolute and prismatic,
//! rotated inertial frames, branching), in the spirit of spatial_v2's one-line tests.
//!
//! Tolerances: algebraic identities (Y·π = τ, M from RNEA columns, FD∘ID = id) hold to
//! `ALGEBRAIC` relative to the magnitude of the quantities; finite-difference checks use central
//! differences with step `FD_STEP` and hold to `FD_TOL` relative.

use mrimp_dynamics::aba::forward_dynamics;
use mrimp_dynamics::coriolis::coriolis_matrix;
use mrimp_dynamics::crba::mass_matrix;
use mrimp_dynamics::jacobian::{frame_jacobian, frame_jdot_qdot};
use mrimp_dynamics::kinematics::{forward_kinematics, frame_placement};
use mrimp_dynamics::random::{random_model, random_state, rng, RandomModelSpec};
use mrimp_dynamics::regressor::{
    inertial_parameters, regressor, slotine_li_regressor, voltage_parameters, voltage_regressor,
};
use mrimp_dynamics::rnea::{gravity, rnea, slotine_li};
use mrimp_dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

const ALGEBRAIC: f64 = 1e-10;
const FD_STEP: f64 = 1e-5;
const FD_TOL: f64 = 1e-6;

const SIZES: [usize; 9] = [1, 2, 3, 4, 6, 7, 12, 20, 30];

/// Every test model: chains, trees and prismatic mixes of every size, drives shared or distinct.
fn models() -> Vec<Model> {
    let mut out = Vec::new();
    for (k, &n) in SIZES.iter().enumerate() {
        let seed = 100 + k as u64;
        out.push(random_model(RandomModelSpec::chain(n), seed));
        out.push(random_model(
            RandomModelSpec {
                joints: n,
                branching: 0.4,
                prismatic: 0.3,
                distinct_drives: true,
            },
            seed + 1000,
        ));
    }
    out
}

fn rel_err(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / (1.0 + a.amax().max(b.amax()))
}

fn rel_err_v(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / (1.0 + a.amax().max(b.amax()))
}

fn add_scaled(q: &[f64], d: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(d).map(|(a, b)| a + h * b).collect()
}

#[test]
fn mass_matrix_is_symmetric_positive_definite() {
    for model in models() {
        let mut data = Data::new(&model);
        let mut r = rng(1);
        for _ in 0..5 {
            let (q, _, _) = random_state(&model, &mut r);
            let d = mass_matrix(&model, &mut data, &q).clone();
            assert_eq!(d, d.transpose(), "{}: D not symmetric", model.name());
            let min_eig = d.symmetric_eigenvalues().min();
            assert!(
                min_eig > 0.0,
                "{}: D not positive definite ({min_eig})",
                model.name()
            );
        }
    }
}

#[test]
fn mass_matrix_columns_equal_rnea_with_unit_accelerations() {
    for model in models() {
        let model = model.with_gravity(Vector3::zeros());
        let mut data = Data::new(&model);
        let n = model.nv();
        let (q, _, _) = random_state(&model, &mut rng(2));
        let d = mass_matrix(&model, &mut data, &q).clone();
        let zero = vec![0.0; n];
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            let col = rnea(&model, &mut data, &q, &zero, &e).clone();
            let err = rel_err_v(&col, &d.column(k).into_owned());
            assert!(
                err < ALGEBRAIC,
                "{}: column {k} differs by {err}",
                model.name()
            );
        }
    }
}

#[test]
fn coriolis_gravity_and_mass_matrix_reproduce_rnea() {
    for model in models() {
        let mut data = Data::new(&model);
        let (q, qd, qdd) = random_state(&model, &mut rng(3));
        let tau = rnea(&model, &mut data, &q, &qd, &qdd).clone();
        let d = mass_matrix(&model, &mut data, &q).clone();
        let c = coriolis_matrix(&model, &mut data, &q, &qd).clone();
        let g = gravity(&model, &mut data, &q).clone();
        let composed =
            &d * DVector::from_column_slice(&qdd) + &c * DVector::from_column_slice(&qd) + g;
        let err = rel_err_v(&tau, &composed);
        assert!(
            err < ALGEBRAIC,
            "{}: D q̈ + C q̇ + G differs from RNEA by {err}",
            model.name()
        );
    }
}

#[test]
fn mass_matrix_derivative_equals_c_plus_c_transpose() {
    // Property 2: Ḋ − 2C skew symmetric ⟺ Ḋ = C + Cᵀ.
    for model in models() {
        let mut data = Data::new(&model);
        let (q, qd, _) = random_state(&model, &mut rng(4));
        let dp = mass_matrix(&model, &mut data, &add_scaled(&q, &qd, FD_STEP)).clone();
        let dm = mass_matrix(&model, &mut data, &add_scaled(&q, &qd, -FD_STEP)).clone();
        let d_dot = (dp - dm) / (2.0 * FD_STEP);
        let c = coriolis_matrix(&model, &mut data, &q, &qd).clone();
        let err = rel_err(&d_dot, &(&c + c.transpose()));
        assert!(err < FD_TOL, "{}: Ḋ ≠ C + Cᵀ, error {err}", model.name());
        let skew = &d_dot - &c * 2.0;
        let asym = rel_err(&skew, &(-skew.transpose()));
        assert!(
            asym < FD_TOL,
            "{}: Ḋ − 2C not skew, error {asym}",
            model.name()
        );
    }
}

#[test]
fn slotine_li_reduces_to_rnea() {
    for model in models() {
        let mut data = Data::new(&model);
        let (q, qd, qdd) = random_state(&model, &mut rng(5));
        let tau = rnea(&model, &mut data, &q, &qd, &qdd).clone();
        let tau_sl = slotine_li(&model, &mut data, &q, &qd, &qd, &qdd).clone();
        assert!(rel_err_v(&tau, &tau_sl) < ALGEBRAIC, "{}", model.name());
    }
}

#[test]
fn slotine_li_is_d_qddr_plus_c_qdr_plus_g() {
    for model in models() {
        let mut data = Data::new(&model);
        let mut r = rng(6);
        let (q, qd, _) = random_state(&model, &mut r);
        let (_, qd_r, qdd_r) = random_state(&model, &mut r);
        let tau_sl = slotine_li(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
        let d = mass_matrix(&model, &mut data, &q).clone();
        let c = coriolis_matrix(&model, &mut data, &q, &qd).clone();
        let g = gravity(&model, &mut data, &q).clone();
        let composed =
            d * DVector::from_column_slice(&qdd_r) + c * DVector::from_column_slice(&qd_r) + g;
        assert!(
            rel_err_v(&tau_sl, &composed) < ALGEBRAIC,
            "{}",
            model.name()
        );
    }
}

#[test]
fn regressors_times_parameters_equal_torques() {
    for model in models() {
        let mut data = Data::new(&model);
        let pi = inertial_parameters(&model);
        let mut r = rng(7);
        let (q, qd, qdd) = random_state(&model, &mut r);
        let (_, qd_r, qdd_r) = random_state(&model, &mut r);
        let tau = rnea(&model, &mut data, &q, &qd, &qdd).clone();
        let y = regressor(&model, &mut data, &q, &qd, &qdd).clone();
        let err = rel_err_v(&(y * &pi), &tau);
        assert!(err < ALGEBRAIC, "{}: Y·π ≠ τ by {err}", model.name());
        let tau_sl = slotine_li(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
        let y_sl = slotine_li_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
        let err = rel_err_v(&(y_sl * &pi), &tau_sl);
        assert!(err < ALGEBRAIC, "{}: Y_SL·π ≠ τ_SL by {err}", model.name());
    }
}

#[test]
fn voltage_regressor_matches_eq_27_to_30_composition() {
    // Y_v·P = R K_m⁻¹ [ r τ_SL + J_m r⁻¹ q̈_r + B_m r⁻¹ q̇_r ] + K_b r⁻¹ q̇_r, row by row.
    for model in models() {
        let mut data = Data::new(&model);
        let mut r = rng(8);
        let (q, qd, _) = random_state(&model, &mut r);
        let (_, qd_r, qdd_r) = random_state(&model, &mut r);
        let tau_sl = slotine_li(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
        let expected = DVector::from_fn(model.nv(), |i, _| {
            let d = &model.drives()[i];
            d.resistance / d.torque_constant
                * (d.gear_ratio * tau_sl[i]
                    + d.rotor_inertia / d.gear_ratio * qdd_r[i]
                    + d.rotor_damping / d.gear_ratio * qd_r[i])
                + d.back_emf_constant / d.gear_ratio * qd_r[i]
        });
        let y_v = voltage_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
        let err = rel_err_v(&(y_v * voltage_parameters(&model)), &expected);
        assert!(err < ALGEBRAIC, "{}: Y_v·P wrong by {err}", model.name());
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    for model in models() {
        let mut data = Data::new(&model);
        let (q, qd, qdd) = random_state(&model, &mut rng(9));
        let mut tau = rnea(&model, &mut data, &q, &qd, &qdd).clone();
        for i in 0..model.nv() {
            tau[i] += model.armature()[i] * qdd[i];
        }
        let back = forward_dynamics(&model, &mut data, &q, &qd, tau.as_slice()).clone();
        let err = rel_err_v(&back, &DVector::from_column_slice(&qdd));
        assert!(err < 1e-8, "{}: ABA∘RNEA ≠ id by {err}", model.name());
    }
}

/// Rotation vector of a rotation matrix near identity: vee((R − Rᵀ)/2) = sin θ·axis, which is
/// θ·axis to O(θ³) and, unlike an acos-based log, keeps full precision for tiny angles.
fn log_so3(r: &Matrix3<f64>) -> Vector3<f64> {
    Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5
}

#[test]
fn jacobian_matches_finite_differences() {
    for model in models() {
        let mut data = Data::new(&model);
        let tool = model
            .frame_index("tool")
            .expect("random models have a tool frame");
        let mut r = rng(10);
        let (q, dir, _) = random_state(&model, &mut r);
        frame_jacobian(&model, &mut data, &q, tool);
        let j = data.jacobian.clone();
        forward_kinematics(&model, &mut data, &add_scaled(&q, &dir, FD_STEP));
        let xp = frame_placement(&model, &data, tool);
        forward_kinematics(&model, &mut data, &add_scaled(&q, &dir, -FD_STEP));
        let xm = frame_placement(&model, &data, tool);
        let lin = (xp.trans - xm.trans) / (2.0 * FD_STEP);
        let ang = log_so3(&(xp.rot * xm.rot.transpose())) / (2.0 * FD_STEP);
        let predicted = &j * DVector::from_column_slice(&dir);
        let fd = DVector::from_column_slice(&[ang.x, ang.y, ang.z, lin.x, lin.y, lin.z]);
        let err = rel_err_v(&DVector::from_column_slice(predicted.as_slice()), &fd);
        assert!(
            err < FD_TOL,
            "{}: J·δ vs finite differences: {err}",
            model.name()
        );
    }
}

/// The frame velocity read from the body velocities of the forward sweep (`frame_velocity`)
/// is J q̇ with the frame Jacobian, to rounding (J itself is checked against finite
/// differences above), for every frame of every model (the random models' tool frames, on
/// chains, trees and prismatic joints of 1 to 30 joints).
#[test]
fn frame_velocity_is_the_jacobian_times_qdot() {
    use mrimp_dynamics::jacobian::frame_velocity;
    use mrimp_dynamics::kinematics::forward_kinematics_derivatives;
    let mut frames_checked = 0;
    for model in models() {
        let mut data = Data::new(&model);
        let (q, qd, _) = random_state(&model, &mut rng(13));
        for frame in 0..model.frames().len() {
            frame_jacobian(&model, &mut data, &q, frame);
            let predicted = &data.jacobian * DVector::from_column_slice(&qd);
            forward_kinematics_derivatives(&model, &mut data, &q, &qd, &vec![0.0; model.nv()]);
            let (ang, lin) = frame_velocity(&model, &data, frame);
            let read = nalgebra::Vector6::new(ang.x, ang.y, ang.z, lin.x, lin.y, lin.z);
            let err = (read - predicted).amax() / predicted.amax().max(1.0);
            assert!(
                err < 1e-12,
                "{}, frame {frame}: {read} vs J q̇ {predicted}",
                model.name()
            );
            frames_checked += 1;
        }
    }
    // every model has at least its tool frame
    assert!(frames_checked >= models().len(), "{frames_checked} frames");
}

#[test]
fn jdot_qdot_matches_finite_differences() {
    for model in models() {
        let mut data = Data::new(&model);
        let tool = model.frame_index("tool").expect("tool frame");
        let (q, qd, _) = random_state(&model, &mut rng(11));
        let (ang, lin) = frame_jdot_qdot(&model, &mut data, &q, &qd, tool);
        frame_jacobian(&model, &mut data, &add_scaled(&q, &qd, FD_STEP), tool);
        let jp = data.jacobian.clone();
        frame_jacobian(&model, &mut data, &add_scaled(&q, &qd, -FD_STEP), tool);
        let jm = data.jacobian.clone();
        let fd = (jp - jm) / (2.0 * FD_STEP) * DVector::from_column_slice(&qd);
        let analytic = DVector::from_column_slice(&[ang.x, ang.y, ang.z, lin.x, lin.y, lin.z]);
        let err = rel_err_v(&analytic, &DVector::from_column_slice(fd.as_slice()));
        assert!(
            err < FD_TOL,
            "{}: J̇q̇ vs finite differences: {err}",
            model.name()
        );
    }
}

#[test]
fn jacobian_time_derivative_matches_finite_differences() {
    use mrimp_dynamics::jacobian::frame_jacobian_time_derivative;
    for model in models() {
        let mut data = Data::new(&model);
        let tool = model.frame_index("tool").expect("tool frame");
        let (q, qd, _) = random_state(&model, &mut rng(12));
        frame_jacobian_time_derivative(&model, &mut data, &q, &qd, tool);
        let jdot = DMatrix::from_column_slice(6, model.nv(), data.jacobian_dot.as_slice());
        frame_jacobian(&model, &mut data, &add_scaled(&q, &qd, FD_STEP), tool);
        let jp = DMatrix::from_column_slice(6, model.nv(), data.jacobian.as_slice());
        frame_jacobian(&model, &mut data, &add_scaled(&q, &qd, -FD_STEP), tool);
        let jm = DMatrix::from_column_slice(6, model.nv(), data.jacobian.as_slice());
        let fd = (jp - jm) / (2.0 * FD_STEP);
        let err = rel_err(&jdot, &fd);
        assert!(
            err < FD_TOL,
            "{}: J̇ vs finite differences: {err}",
            model.name()
        );
        // and J̇·q̇ agrees with the bias acceleration
        let (ang, lin) = frame_jdot_qdot(&model, &mut data, &q, &qd, tool);
        let jdq = &jdot * DVector::from_column_slice(&qd);
        let bias = DVector::from_column_slice(&[ang.x, ang.y, ang.z, lin.x, lin.y, lin.z]);
        assert!(rel_err_v(&jdq, &bias) < ALGEBRAIC, "{}", model.name());
    }
}
