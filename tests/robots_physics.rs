//! The rigid-body identities on every robot shipped in `robots/` (the random-model versions are
//! in crates/mrimp-dynamics/tests). Tolerances: algebraic identities to 1e-10 relative to the
//! magnitudes involved, central finite differences (step 1e-5) to 1e-6, energy over 0.5 s of RK4
//! at 1e-4 s to 1e-9 relative.

use std::path::Path;

use mrimp_dynamics::aba::forward_dynamics;
use mrimp_dynamics::coriolis::coriolis_matrix;
use mrimp_dynamics::crba::mass_matrix;
use mrimp_dynamics::energy::mechanical_energy;
use mrimp_dynamics::jacobian::{frame_jacobian, frame_jacobian_time_derivative};
use mrimp_dynamics::kinematics::{forward_kinematics, frame_placement};
use mrimp_dynamics::random::{random_state, rng};
use mrimp_dynamics::regressor::{
    inertial_parameters, regressor, slotine_li_regressor, voltage_parameters, voltage_regressor,
};
use mrimp_dynamics::rnea::{gravity, rnea, slotine_li};
use mrimp_dynamics::{Data, Model};
use nalgebra::{DMatrix, DVector};

const ALGEBRAIC: f64 = 1e-10;
const FD_STEP: f64 = 1e-5;
const FD_TOL: f64 = 1e-6;

fn robots() -> Vec<Model> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots");
    let mut out = Vec::new();
    let mut entries: Vec<_> = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(Result::ok).map(|e| e.path()).collect())
        .unwrap_or_default();
    entries.sort();
    for path in entries {
        if path.extension().and_then(|e| e.to_str()) == Some("urdf") {
            match mrimp_urdf::load_robot(&path, None, mrimp_urdf::DriveRequirement::Required) {
                Ok(r) => out.push(r.model),
                Err(e) => panic!("{e}"),
            }
        }
    }
    assert!(
        out.len() >= 4,
        "expected the shipped robots, found {}",
        out.len()
    );
    out
}

fn rel(a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    (a - b).amax() / (1.0 + a.amax().max(b.amax()))
}

fn relm(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).amax() / (1.0 + a.amax().max(b.amax()))
}

fn shifted(q: &[f64], d: &[f64], h: f64) -> Vec<f64> {
    q.iter().zip(d).map(|(a, b)| a + h * b).collect()
}

fn tip(model: &Model) -> usize {
    // the frame on the last body farthest from its origin (the tool)
    let last = model.nv() - 1;
    let mut best = 0;
    let mut dist = -1.0;
    for (k, f) in model.frames().iter().enumerate() {
        if f.body == Some(last) && f.placement.trans.norm() >= dist {
            dist = f.placement.trans.norm();
            best = k;
        }
    }
    best
}

#[test]
fn identities_hold_on_every_shipped_robot() {
    for model in robots() {
        let name = model.name().to_string();
        let mut data = Data::new(&model);
        let mut r = rng(5);
        for _ in 0..5 {
            let (q, qd, qdd) = random_state(&model, &mut r);
            let (_, qd_r, qdd_r) = random_state(&model, &mut r);
            let d = mass_matrix(&model, &mut data, &q).clone();
            assert_eq!(d, d.transpose(), "{name}: D not symmetric");
            assert!(
                d.clone().cholesky().is_some(),
                "{name}: D not positive definite"
            );
            let c = coriolis_matrix(&model, &mut data, &q, &qd).clone();
            let g = gravity(&model, &mut data, &q).clone();
            let tau = rnea(&model, &mut data, &q, &qd, &qdd).clone();
            let composed =
                &d * DVector::from_column_slice(&qdd) + &c * DVector::from_column_slice(&qd) + &g;
            assert!(
                rel(&tau, &composed) < ALGEBRAIC,
                "{name}: D q̈ + C q̇ + G ≠ RNEA"
            );
            let dp = mass_matrix(&model, &mut data, &shifted(&q, &qd, FD_STEP)).clone();
            let dm = mass_matrix(&model, &mut data, &shifted(&q, &qd, -FD_STEP)).clone();
            let d_dot = (dp - dm) / (2.0 * FD_STEP);
            assert!(
                relm(&d_dot, &(&c + c.transpose())) < FD_TOL,
                "{name}: Ḋ ≠ C + Cᵀ"
            );
            let pi = inertial_parameters(&model);
            let y = regressor(&model, &mut data, &q, &qd, &qdd).clone();
            assert!(rel(&(y * &pi), &tau) < ALGEBRAIC, "{name}: Y π ≠ τ");
            let tau_sl = slotine_li(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
            let y_sl = slotine_li_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
            assert!(
                rel(&(y_sl * &pi), &tau_sl) < ALGEBRAIC,
                "{name}: Y_SL π ≠ τ_SL"
            );
            let sl = d.clone() * DVector::from_column_slice(&qdd_r)
                + &c * DVector::from_column_slice(&qd_r)
                + &g;
            assert!(
                rel(&tau_sl, &sl) < ALGEBRAIC,
                "{name}: τ_SL ≠ D q̈_r + C q̇_r + G"
            );
            let same = slotine_li(&model, &mut data, &q, &qd, &qd, &qdd).clone();
            assert!(rel(&same, &tau) < ALGEBRAIC, "{name}: τ_SL(q̇, q̈) ≠ τ");
            let yv = voltage_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
            let expected = DVector::from_fn(model.nv(), |i, _| {
                let dr = &model.drives()[i];
                dr.resistance / dr.torque_constant
                    * (dr.gear_ratio * tau_sl[i]
                        + dr.rotor_inertia / dr.gear_ratio * qdd_r[i]
                        + dr.rotor_damping / dr.gear_ratio * qd_r[i])
                    + dr.back_emf_constant / dr.gear_ratio * qd_r[i]
            });
            assert!(
                rel(&(yv * voltage_parameters(&model)), &expected) < ALGEBRAIC,
                "{name}: Y_v P"
            );
            let mut with_rotor = tau.clone();
            for i in 0..model.nv() {
                with_rotor[i] += model.armature()[i] * qdd[i];
            }
            let back = forward_dynamics(&model, &mut data, &q, &qd, with_rotor.as_slice()).clone();
            assert!(
                rel(&back, &DVector::from_column_slice(&qdd)) < 1e-8,
                "{name}: ABA∘RNEA ≠ id"
            );
            // Jacobian and J̇ of the tool frame against finite differences
            let frame = tip(&model);
            frame_jacobian(&model, &mut data, &q, frame);
            let j = DMatrix::from_column_slice(6, model.nv(), data.jacobian.as_slice());
            forward_kinematics(&model, &mut data, &shifted(&q, &qd, FD_STEP));
            let xp = frame_placement(&model, &data, frame);
            forward_kinematics(&model, &mut data, &shifted(&q, &qd, -FD_STEP));
            let xm = frame_placement(&model, &data, frame);
            let lin = (xp.trans - xm.trans) / (2.0 * FD_STEP);
            let dr = xp.rot * xm.rot.transpose();
            let ang = nalgebra::Vector3::new(
                dr[(2, 1)] - dr[(1, 2)],
                dr[(0, 2)] - dr[(2, 0)],
                dr[(1, 0)] - dr[(0, 1)],
            ) * (0.25 / FD_STEP);
            let fd = DVector::from_column_slice(&[ang.x, ang.y, ang.z, lin.x, lin.y, lin.z]);
            assert!(
                rel(&(&j * DVector::from_column_slice(&qd)), &fd) < FD_TOL,
                "{name}: J q̇ vs finite differences"
            );
            frame_jacobian_time_derivative(&model, &mut data, &q, &qd, frame);
            let jdot = DMatrix::from_column_slice(6, model.nv(), data.jacobian_dot.as_slice());
            frame_jacobian(&model, &mut data, &shifted(&q, &qd, FD_STEP), frame);
            let jp = DMatrix::from_column_slice(6, model.nv(), data.jacobian.as_slice());
            frame_jacobian(&model, &mut data, &shifted(&q, &qd, -FD_STEP), frame);
            let jm = DMatrix::from_column_slice(6, model.nv(), data.jacobian.as_slice());
            assert!(
                relm(&jdot, &((jp - jm) / (2.0 * FD_STEP))) < FD_TOL,
                "{name}: J̇ vs finite differences"
            );
        }
    }
}

#[test]
fn energy_is_conserved_in_free_motion_on_every_shipped_robot() {
    for model in robots() {
        let mut data = Data::new(&model);
        let n = model.nv();
        let (mut q, mut qd, _) = random_state(&model, &mut rng(9));
        let zero = vec![0.0; n];
        let e0 = mechanical_energy(&model, &mut data, &q, &qd);
        let dt = 1e-4;
        let mut worst: f64 = 0.0;
        for _ in 0..5000 {
            // classical RK4 on (q, q̇) with τ = 0
            let mut acc = |q: &[f64], qd: &[f64]| {
                forward_dynamics(&model, &mut data, q, qd, &zero)
                    .as_slice()
                    .to_vec()
            };
            let a1 = acc(&q, &qd);
            let (q2, v2) = (shifted(&q, &qd, dt / 2.0), shifted(&qd, &a1, dt / 2.0));
            let a2 = acc(&q2, &v2);
            let (q3, v3) = (shifted(&q, &v2, dt / 2.0), shifted(&qd, &a2, dt / 2.0));
            let a3 = acc(&q3, &v3);
            let (q4, v4) = (shifted(&q, &v3, dt), shifted(&qd, &a3, dt));
            let a4 = acc(&q4, &v4);
            for i in 0..n {
                q[i] += dt / 6.0 * (qd[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
                qd[i] += dt / 6.0 * (a1[i] + 2.0 * a2[i] + 2.0 * a3[i] + a4[i]);
            }
            let e = mechanical_energy(&model, &mut data, &q, &qd);
            worst = worst.max((e - e0).abs() / (1.0 + e0.abs()));
        }
        assert!(
            worst < 1e-9,
            "{}: relative energy drift {worst}",
            model.name()
        );
    }
}

/// The plant's q̈ on every shipped robot (general path: forward kinematics, contact, then the
/// articulated-body algorithm on the same placements; the planar two-link arm: its fused pass)
/// against a dense solve of `(D + diag(J_m/r²)) q̈ = τ − (C q̇ + G)` with D from CRBA and the
/// bias from RNEA (the plant's former path), for `τ = K_m r⁻¹ I − B_m r⁻² q̇ + Jᵀ w_tool`, free
/// and with the tool pressed 5 mm into a damped half-space: to 1e-10 of the largest |q̈|.
#[test]
fn plant_accelerations_match_the_dense_solve_on_every_shipped_robot() {
    use mrimp_contact::{ContactLaw, EnvShape, Environment, ToolShape};
    use mrimp_sim::{Plant, PlantState};
    use nalgebra::{Point3, Vector3};
    for model in robots() {
        let name = model.name().to_string();
        let n = model.nv();
        let tool = tip(&model);
        let mut data = Data::new(&model);
        let mut r = rng(11);
        let mut contacts = 0;
        for trial in 0..20 {
            let (q, qd, current) = random_state(&model, &mut r);
            let mut env = Environment::new();
            if trial % 2 == 1 {
                forward_kinematics(&model, &mut data, &q);
                let p = frame_placement(&model, &data, tool).trans;
                let normal = Vector3::new(q[0].sin(), 0.3, q[0].cos()).normalize();
                let surface = Point3::from(p + normal * 0.005);
                let law = ContactLaw::new(5e3, 20.0).expect("valid law");
                env.push(EnvShape::half_space(surface, normal).expect("plane"), law);
            }
            let plant = Plant::new(model.clone(), env, tool, ToolShape::point(), vec![])
                .expect("plant of a shipped robot");
            let mut ws = plant.workspace();
            let state = PlantState {
                q: q.clone(),
                qd: qd.clone(),
                current: current.clone(),
            };
            let dz = plant
                .derivative(&mut ws, 0.0, &state, &vec![0.0; n])
                .expect("finite derivative");
            contacts += usize::from(ws.contact_summary().count > 0);
            let tau: Vec<f64> = (0..n)
                .map(|i| {
                    let d = &model.drives()[i];
                    d.torque_per_amp() * current[i] - d.reflected_damping() * qd[i]
                        + ws.contact_torque()[i]
                })
                .collect();
            let bias = rnea(&model, &mut data, &q, &qd, &vec![0.0; n]).clone();
            let mut d = mass_matrix(&model, &mut data, &q).clone();
            for i in 0..n {
                d[(i, i)] += model.armature()[i];
            }
            let rhs = DVector::from_column_slice(&tau) - bias;
            let expected = d.cholesky().expect("positive definite").solve(&rhs);
            let got = DVector::from_column_slice(&dz.qdd);
            let err = (&got - &expected).amax() / expected.amax();
            assert!(err <= 1e-10, "{name}, trial {trial}: q̈ error {err:e}");
        }
        assert_eq!(contacts, 10, "{name}: every second state in contact");
    }
}
