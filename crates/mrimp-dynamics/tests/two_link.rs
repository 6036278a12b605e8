//! The paper's two-link elbow arm (Table 1, Table 2): closed-form D, C, G and Appendix A.
//!
//! Tolerance: the closed forms are evaluated in the same floating point as the algorithms, so
//! they agree to `TOL` (a few ulps of the largest entry).

use mrimp_dynamics::base_parameters::BaseParameters;
use mrimp_dynamics::coriolis::coriolis_matrix;
use mrimp_dynamics::crba::mass_matrix;
use mrimp_dynamics::regressor::{voltage_parameters, voltage_regressor};
use mrimp_dynamics::rnea::gravity;
use mrimp_dynamics::{
    Data, Drive, Frame, Inertia, Joint, JointKind, JointLimits, Model, ModelBuilder, Transform,
};
use nalgebra::{DVector, Matrix3, Vector3};

const TOL: f64 = 1e-12;
const G: f64 = 9.81;
const L1: f64 = 1.0;
const LC1: f64 = 0.5;
const LC2: f64 = 0.5;
const M1: f64 = 15.0;
const M2: f64 = 6.0;
const I1: f64 = 5.0;
const I2: f64 = 2.0;

pub fn table2_drive() -> Drive {
    Drive {
        resistance: 1.6,
        inductance: 0.001,
        back_emf_constant: 0.26,
        torque_constant: 0.26,
        rotor_inertia: 0.0002,
        rotor_damping: 0.001,
        gear_ratio: 0.02,
        voltage_limit: 40.0,
    }
}

/// Built by hand (the URDF loader has its own tests against the shipped URDF).
fn two_link() -> Model {
    let mut b = ModelBuilder::new("two_link", "base_link");
    let link = |mass: f64, izz: f64| {
        Inertia::from_com(
            mass,
            Vector3::new(0.5, 0.0, 0.0),
            Matrix3::from_diagonal(&Vector3::new(0.1, izz, izz)),
        )
    };
    let joint = |name: &str, body: &str, parent, x: f64| Joint {
        name: name.into(),
        body_name: body.into(),
        kind: JointKind::Revolute,
        axis: Vector3::z(),
        parent,
        placement: Transform::from_translation(Vector3::new(x, 0.0, 0.0)),
        limits: JointLimits::UNLIMITED,
        damping: 0.0,
        friction: 0.0,
    };
    b.add_joint(joint("shoulder", "link1", None, 0.0), link(M1, I1));
    b.add_joint(joint("elbow", "link2", Some(0), L1), link(M2, I2));
    b.add_frame(Frame {
        name: "ee".into(),
        body: Some(1),
        placement: Transform::from_translation(Vector3::new(1.0, 0.0, 0.0)),
    });
    b.gravity(Vector3::new(0.0, -G, 0.0));
    b.build()
        .and_then(|m| m.with_drives(vec![table2_drive(); 2]))
        .expect("two-link model is valid")
}

/// (q, q̇, q̇_r, q̈_r).
type State = ([f64; 2], [f64; 2], [f64; 2], [f64; 2]);

fn states() -> Vec<State> {
    vec![
        ([0.728627, 1.777995], [0.3, -0.7], [1.1, 0.4], [-0.5, 2.0]),
        ([-1.2, 0.4], [2.0, 1.5], [-0.3, 0.9], [0.7, -1.3]),
        ([3.0, -2.5], [-1.0, 0.2], [0.0, 0.0], [4.0, -5.0]),
    ]
}

#[test]
fn mass_coriolis_gravity_match_closed_form() {
    let model = two_link();
    let mut data = Data::new(&model);
    for (q, qd, _, _) in states() {
        let (c2, s2) = (q[1].cos(), q[1].sin());
        let d11 = M1 * LC1 * LC1 + M2 * (L1 * L1 + LC2 * LC2 + 2.0 * L1 * LC2 * c2) + I1 + I2;
        let d12 = M2 * (LC2 * LC2 + L1 * LC2 * c2) + I2;
        let d22 = M2 * LC2 * LC2 + I2;
        let d = mass_matrix(&model, &mut data, &q).clone();
        assert!((d[(0, 0)] - d11).abs() < TOL * d11);
        assert!((d[(0, 1)] - d12).abs() < TOL * d11);
        assert!((d[(1, 0)] - d12).abs() < TOL * d11);
        assert!((d[(1, 1)] - d22).abs() < TOL * d11);
        // Christoffel-symbol C (Spong, Hutchinson & Vidyasagar), h = −m₂ l₁ l_c2 sin q₂.
        let h = -M2 * L1 * LC2 * s2;
        let c_expected = [[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]];
        let c = coriolis_matrix(&model, &mut data, &q, &qd).clone();
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (c[(i, j)] - c_expected[i][j]).abs() < TOL * d11,
                    "C[{i}{j}] = {} expected {}",
                    c[(i, j)],
                    c_expected[i][j]
                );
            }
        }
        let g1 = (M1 * LC1 + M2 * L1) * G * q[0].cos() + M2 * LC2 * G * (q[0] + q[1]).cos();
        let g2 = M2 * LC2 * G * (q[0] + q[1]).cos();
        let g = gravity(&model, &mut data, &q).clone();
        assert!((g[0] - g1).abs() < TOL * 300.0 && (g[1] - g2).abs() < TOL * 300.0);
    }
}

/// Appendix A: P and the regressor (A.1), exactly as printed.
fn appendix_a(
    q: [f64; 2],
    qd: [f64; 2],
    qd_r: [f64; 2],
    qdd_r: [f64; 2],
) -> (DVector<f64>, [[f64; 6]; 2]) {
    let d = table2_drive();
    let c = d.resistance / d.torque_constant;
    let r = d.gear_ratio;
    let p = DVector::from_vec(vec![
        c * d.rotor_inertia / r,
        c * r * (I2 + M2 * LC2 * LC2),
        c * r * (I1 + M1 * LC1 * LC1 + M2 * L1 * L1),
        c * r * M2 * LC2,
        c * r * (M1 * LC1 + M2 * L1),
        c * d.rotor_damping / r + d.back_emf_constant / r,
    ]);
    let (c1, c12, c2, s2) = (q[0].cos(), (q[0] + q[1]).cos(), q[1].cos(), q[1].sin());
    let y = [
        [
            qdd_r[0],
            qdd_r[0] + qdd_r[1],
            qdd_r[0],
            2.0 * L1 * c2 * qdd_r[0] + L1 * c2 * qdd_r[1]
                - L1 * s2 * qd[1] * qd_r[0]
                - L1 * s2 * (qd[0] + qd[1]) * qd_r[1]
                + G * c12,
            G * c1,
            qd_r[0],
        ],
        [
            qdd_r[1],
            qdd_r[0] + qdd_r[1],
            0.0,
            L1 * c2 * qdd_r[0] + L1 * s2 * qd[0] * qd_r[0] + G * c12,
            0.0,
            qd_r[1],
        ],
    ];
    (p, y)
}

#[test]
fn appendix_a_parameters_have_the_papers_values() {
    let (p, _) = appendix_a([0.0; 2], [0.0; 2], [0.0; 2], [0.0; 2]);
    let printed = [0.061538, 0.430769, 1.815385, 0.369231, 1.661538, 13.307692];
    for (a, b) in p.iter().zip(printed) {
        assert!((a - b).abs() < 5e-7, "{a} vs printed {b}");
    }
}

#[test]
fn voltage_regressor_equals_appendix_a() {
    let model = two_link();
    let mut data = Data::new(&model);
    let p_full = voltage_parameters(&model);
    for (q, qd, qd_r, qdd_r) in states() {
        let (p, y) = appendix_a(q, qd, qd_r, qdd_r);
        let ours = voltage_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone() * &p_full;
        for i in 0..2 {
            let theirs: f64 = (0..6).map(|k| y[i][k] * p[k]).sum();
            assert!(
                (ours[i] - theirs).abs() < 1e-11 * (1.0 + theirs.abs()),
                "row {i}: {} vs {theirs}",
                ours[i]
            );
        }
    }
}

#[test]
fn base_parameters_of_the_two_link_arm() {
    let model = two_link();
    // Planar 2R with in-plane gravity: Izz₁ (regrouped), mx₁, my₁, Izz₂, mx₂, my₂.
    let inertial = BaseParameters::inertial(&model, 40, 7);
    assert_eq!(inertial.rank(), 6, "{:?}", inertial.names);
    // Voltage level: those six plus the tied rotor-inertia and damping/back-EMF columns.
    let voltage = BaseParameters::voltage(&model, 40, 7);
    assert_eq!(voltage.rank(), 8, "{:?}", voltage.names);
    // Y_b β = Y_v P at a fresh state.
    let mut data = Data::new(&model);
    let (q, qd, qd_r, qdd_r) = ([0.3, -1.1], [0.5, 0.2], [-0.4, 1.0], [2.0, -1.0]);
    let y = voltage_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
    let full = &y * voltage_parameters(&model);
    let mut reduced = nalgebra::DMatrix::zeros(2, voltage.rank());
    voltage.reduce_into(&y, &mut reduced);
    let base = reduced * voltage.base_values(&voltage_parameters(&model));
    assert!((full - base).amax() < 1e-10);
}

#[test]
fn regrouped_voltage_parameters_are_appendix_a() {
    // The general generator, not two-link code: physical priority, then drop the first
    // moments that are zero in the nominal model (my₁ = my₂ = 0).
    let model = two_link();
    let full = voltage_parameters(&model);
    let base = BaseParameters::voltage_regrouped(&model, 40, 3).retain_nonzero(&full, 1e-9);
    let values = base.base_values(&full);
    let printed = [0.061538, 0.430769, 1.815385, 0.369231, 1.661538, 13.307692];
    assert_eq!(base.rank(), 6, "{:?}", base.names);
    for (k, (a, b)) in values.iter().zip(printed).enumerate() {
        assert!(
            (a - b).abs() < 5e-7,
            "P[{k}] = {a} ({}) vs printed {b}",
            base.names[k]
        );
    }
    // and the reduced regressor times P reproduces the full voltage-level model term
    let mut data = Data::new(&model);
    let (q, qd, qd_r, qdd_r) = ([0.3, -1.1], [0.5, 0.2], [-0.4, 1.0], [2.0, -1.0]);
    let y = voltage_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r).clone();
    let mut yb = nalgebra::DMatrix::zeros(2, 6);
    base.reduce_into(&y, &mut yb);
    assert!((&y * &full - yb * values).amax() < 1e-10);
}
