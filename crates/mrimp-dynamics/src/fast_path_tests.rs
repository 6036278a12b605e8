//! Every fast path against the general code: models whose joints turn or slide along ±x, ±y,
//! ±z (the coordinate-axis path), half of them placed by turns of multiples of π/2 (the
//! signed-permutation placement path), give the same results as the same models with the fast
//! paths switched off. (The planar path has its own comparison in `planar.rs`.)

use nalgebra::{DMatrix, DVector, Vector3};
use rand::Rng;

use crate::random::{random_inertia, random_state, rng};
use crate::spatial::rotation_rpy;
use crate::{aba, coriolis, crba, jacobian, kinematics, regressor, rnea};
use crate::{Data, Frame, Joint, JointKind, JointLimits, Model, ModelBuilder, Transform};

/// A random tree with coordinate axes of both signs, some prismatic joints, rotated placements
/// (half of them signed permutations) and rotated inertial frames.
fn coordinate_axis_model(n: usize, seed: u64) -> Model {
    let mut r = rng(seed);
    let mut b = ModelBuilder::new("coordinate_axes", "base");
    for i in 0..n {
        let parent = match i {
            0 => None,
            _ if r.random_bool(0.3) => Some(r.random_range(0..i)),
            _ => Some(i - 1),
        };
        let mut axis = Vector3::zeros();
        axis[r.random_range(0..3)] = if r.random_bool(0.5) { 1.0 } else { -1.0 };
        // half the placements are turns by multiples of π/2 (signed permutations, the
        // placement-permutation path), the others general rotations
        let rpy = if r.random_bool(0.5) {
            [0, 1, 2].map(|_| f64::from(r.random_range(-2i32..=2)) * std::f64::consts::FRAC_PI_2)
        } else {
            [
                r.random_range(-3.0..3.0),
                r.random_range(-1.5..1.5),
                r.random_range(-3.0..3.0),
            ]
        };
        let offset = Vector3::new(
            r.random_range(-0.5..0.5),
            r.random_range(-0.5..0.5),
            r.random_range(-0.5..0.5),
        );
        let joint = Joint {
            name: format!("j{i}"),
            body_name: format!("b{i}"),
            kind: if r.random_bool(0.2) {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            },
            axis,
            parent,
            placement: Transform::new(rotation_rpy(rpy), offset),
            limits: JointLimits {
                lower: -3.0,
                upper: 3.0,
                velocity: 5.0,
                effort: 100.0,
            },
            damping: 0.0,
            friction: 0.0,
        };
        b.add_joint(joint, random_inertia(&mut r));
    }
    b.add_frame(Frame {
        name: "tool".into(),
        body: Some(n - 1),
        placement: Transform::from_xyz_rpy([0.1, 0.0, -0.2], [0.3, 0.2, 0.1]),
    });
    b.build().expect("valid model")
}

fn close(a: &DMatrix<f64>, b: &DMatrix<f64>) -> bool {
    (a - b).amax() <= 1e-12 * (1.0 + a.amax())
}

fn close_v(a: &DVector<f64>, b: &DVector<f64>) -> bool {
    (a - b).amax() <= 1e-12 * (1.0 + a.amax())
}

#[test]
fn coordinate_axis_path_equals_general_path() {
    for (k, n) in [1, 2, 4, 7, 12].into_iter().enumerate() {
        let fast = coordinate_axis_model(n, 70 + k as u64);
        let general = fast.clone().without_fast_paths();
        if n >= 4 {
            assert!(
                fast.placement_permutations() > 0,
                "n = {n}: no permutation placement"
            );
        }
        let tool = fast.frame_index("tool").expect("tool frame");
        let (mut df, mut dg) = (Data::new(&fast), Data::new(&general));
        let mut r = rng(3);
        for _ in 0..3 {
            let (q, qd, qdd) = random_state(&fast, &mut r);
            let (_, qd_r, _) = random_state(&fast, &mut r);

            kinematics::forward_kinematics(&fast, &mut df, &q);
            kinematics::forward_kinematics(&general, &mut dg, &q);
            for i in 0..n {
                let (xf, xg) = (df.world_x_body[i], dg.world_x_body[i]);
                assert!((xf.rot - xg.rot).amax() < 1e-14 && (xf.trans - xg.trans).amax() < 1e-14);
            }
            let pairs = [
                (
                    rnea::rnea(&fast, &mut df, &q, &qd, &qdd).clone(),
                    rnea::rnea(&general, &mut dg, &q, &qd, &qdd).clone(),
                ),
                (
                    rnea::slotine_li(&fast, &mut df, &q, &qd, &qd_r, &qdd).clone(),
                    rnea::slotine_li(&general, &mut dg, &q, &qd, &qd_r, &qdd).clone(),
                ),
                (
                    rnea::gravity(&fast, &mut df, &q).clone(),
                    rnea::gravity(&general, &mut dg, &q).clone(),
                ),
                (
                    aba::forward_dynamics(&fast, &mut df, &q, &qd, &qdd).clone(),
                    aba::forward_dynamics(&general, &mut dg, &q, &qd, &qdd).clone(),
                ),
            ];
            for (a, b) in &pairs {
                assert!(close_v(a, b), "n = {n}");
            }
            let pairs = [
                (
                    crba::mass_matrix(&fast, &mut df, &q).clone(),
                    crba::mass_matrix(&general, &mut dg, &q).clone(),
                ),
                (
                    coriolis::coriolis_matrix(&fast, &mut df, &q, &qd).clone(),
                    coriolis::coriolis_matrix(&general, &mut dg, &q, &qd).clone(),
                ),
                (
                    regressor::regressor(&fast, &mut df, &q, &qd, &qdd).clone(),
                    regressor::regressor(&general, &mut dg, &q, &qd, &qdd).clone(),
                ),
                (
                    regressor::slotine_li_regressor(&fast, &mut df, &q, &qd, &qd_r, &qdd).clone(),
                    regressor::slotine_li_regressor(&general, &mut dg, &q, &qd, &qd_r, &qdd)
                        .clone(),
                ),
            ];
            for (a, b) in &pairs {
                assert!(close(a, b), "n = {n}");
            }
            jacobian::frame_jacobian(&fast, &mut df, &q, tool);
            jacobian::frame_jacobian(&general, &mut dg, &q, tool);
            assert!((&df.jacobian - &dg.jacobian).amax() < 1e-12);
        }
    }
}
