//! Initial configuration by inverse kinematics: eqs. (78)–(79), branches, limits, 3-D chains,
//! failure on an unreachable target.

mod support;

use mrimp_dynamics::kinematics::{forward_kinematics, frame_placement};
use mrimp_dynamics::random::{random_model, random_state, rng, RandomModelSpec};
use mrimp_dynamics::{Data, JointLimits};
use mrimp_sim::ik::{solve_position, IkOptions, XY, XYZ};
use mrimp_sim::SimError;
use nalgebra::Vector3;
use support::*;

/// The paper's initial tool position (x₀, y₀) = (−0.059, 1.259) m from a seed with q₂ > 0:
/// q(0) = (0.728627, 1.777995) rad as printed (1e-6, the printed rounding), and the closed
/// form (78)–(79) to 1e-10.
#[test]
fn paper_initial_position_matches_eqs_78_79() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let q = solve_position(
        &model,
        ee,
        [-0.059, 1.259, 0.0],
        &[0.5, 1.0],
        &IkOptions::with_coordinates(XY),
    )
    .unwrap();
    assert!((q[0] - 0.728627).abs() < 1e-6, "q1 = {}", q[0]);
    assert!((q[1] - 1.777995).abs() < 1e-6, "q2 = {}", q[1]);
    let closed = closed_form_ik(-0.059, 1.259, 1.0);
    assert!((q[0] - closed[0]).abs() < 1e-10 && (q[1] - closed[1]).abs() < 1e-10);
}

/// A seed with q₂ < 0 selects the other branch (elbow sign flipped in eqs. (78)–(79)).
#[test]
fn seed_selects_the_branch() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let q = solve_position(
        &model,
        ee,
        [-0.059, 1.259, 0.0],
        &[2.0, -1.0],
        &IkOptions::with_coordinates(XY),
    )
    .unwrap();
    let closed = closed_form_ik(-0.059, 1.259, -1.0);
    assert!(q[1] < 0.0);
    assert!(
        (q[0] - closed[0]).abs() < 1e-10 && (q[1] - closed[1]).abs() < 1e-10,
        "{q:?} vs {closed:?}"
    );
}

/// Joint limits are respected: with the elbow limited to [0.1, 3] rad a seed on the q₂ < 0
/// side (clamped to 0.1) still ends on the admissible elbow-up solution; limits that exclude
/// both solutions (|q₂| = 1.778 > 1) make it fail.
#[test]
fn joint_limits_are_respected() {
    let limited = |lower, upper| {
        two_link_with(
            table2_drive(),
            Vector3::new(0.0, -G, 0.0),
            JointLimits {
                lower,
                upper,
                ..JointLimits::UNLIMITED
            },
        )
    };
    let model = limited(0.1, 3.0);
    let ee = model.frame_index("ee").unwrap();
    let options = IkOptions::with_coordinates(XY);
    let q = solve_position(&model, ee, [-0.059, 1.259, 0.0], &[0.5, -1.0], &options).unwrap();
    let closed = closed_form_ik(-0.059, 1.259, 1.0);
    assert!(
        (q[0] - closed[0]).abs() < 1e-10 && (q[1] - closed[1]).abs() < 1e-10,
        "{q:?}"
    );

    let model = limited(-1.0, 1.0);
    let err = solve_position(&model, ee, [-0.059, 1.259, 0.0], &[0.5, 0.5], &options).unwrap_err();
    assert!(matches!(err, SimError::IkNotConverged { .. }), "{err}");
}

/// Out of reach (|x| = 3 m > l₁ + l₂): a typed error naming the frame and the target.
#[test]
fn unreachable_target_is_an_error_naming_it() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let err = solve_position(
        &model,
        ee,
        [3.0, 0.0, 0.0],
        &[0.5, 1.0],
        &IkOptions::with_coordinates(XY),
    )
    .unwrap_err();
    match &err {
        SimError::IkNotConverged {
            frame,
            target,
            residual,
            ..
        } => {
            assert_eq!(frame, "ee");
            assert_eq!(target, &[3.0, 0.0, 0.0]);
            // Best reachable point is 2 m out: residual ≈ 1 m.
            assert!((residual - 1.0).abs() < 1e-3, "{residual}");
        }
        other => panic!("unexpected {other}"),
    }
    let text = err.to_string();
    assert!(
        text.contains("'ee'") && text.contains("x = 3, y = 0"),
        "{text}"
    );
}

/// General 3-D use: on random 6-joint chains (revolute and prismatic, joint limits ±3) the
/// position of the tool frame's point (0.05, 0, 0) reaches a reachable target (FK of a random
/// configuration) from a perturbed seed, to 1e-10 m, within the limits.
#[test]
fn random_chains_reach_a_reachable_target_in_3d() {
    for seed in 1..=5u64 {
        let spec = RandomModelSpec {
            joints: 6,
            branching: 0.0,
            prismatic: 0.2,
            distinct_drives: false,
        };
        let model = random_model(spec, seed);
        let tool = model.frame_index("tool").unwrap();
        let mut r = rng(seed + 100);
        let (q_true, _, _) = random_state(&model, &mut r);
        let point = Vector3::new(0.05, 0.0, 0.0);
        let mut data = Data::new(&model);
        let position = |data: &mut Data, q: &[f64]| {
            forward_kinematics(&model, data, q);
            let x = frame_placement(&model, data, tool);
            x.trans + x.rot * point
        };
        let target = position(&mut data, &q_true);
        let seed_q: Vec<f64> = q_true.iter().map(|q| (q + 0.2).clamp(-3.0, 3.0)).collect();
        let options = IkOptions {
            coordinates: XYZ,
            point: point.into(),
            ..IkOptions::default()
        };
        let q = solve_position(&model, tool, target.into(), &seed_q, &options).unwrap();
        assert!(
            (position(&mut data, &q) - target).norm() < 1e-10,
            "seed {seed}"
        );
        assert!(q.iter().all(|q| (-3.0..=3.0).contains(q)));
    }
}

/// `InitialCondition` maps a scenario's initial tool position onto the plant's tool point, at
/// rest; a joint vector is taken as is (and checked).
#[test]
fn initial_condition_from_tool_position() {
    use mrimp_contact::{Environment, ToolShape};
    use mrimp_sim::{InitialCondition, Plant};
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let plant = Plant::new(model, Environment::new(), ee, ToolShape::point(), vec![]).unwrap();
    let initial = InitialCondition::ToolPosition {
        target: [-0.059, 1.259, 0.0],
        seed: vec![0.5, 1.0],
        options: IkOptions::with_coordinates(XY),
    };
    let state = initial.resolve(&plant).unwrap();
    assert!((state.q[0] - 0.728627).abs() < 1e-6 && (state.q[1] - 1.777995).abs() < 1e-6);
    assert_eq!(state.qd, vec![0.0, 0.0]);
    assert_eq!(state.current, vec![0.0, 0.0]);
    let direct = InitialCondition::Joints(vec![0.1, 0.2])
        .resolve(&plant)
        .unwrap();
    assert_eq!(direct.q, vec![0.1, 0.2]);
    assert!(InitialCondition::Joints(vec![0.1]).resolve(&plant).is_err());
}

/// From the singular stretched seed q = 0 (the scenario reader's default) the paper's target
/// is reached on the elbow-up branch of eqs. (78)–(79): at q = 0 only the y row of J is
/// non-zero, so the first damped step moves q₂ to positive values.
#[test]
fn singular_zero_seed_converges() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let q = solve_position(
        &model,
        ee,
        [-0.059, 1.259, 0.0],
        &[0.0, 0.0],
        &IkOptions::with_coordinates(XY),
    )
    .unwrap();
    let up = closed_form_ik(-0.059, 1.259, 1.0);
    assert!(
        (q[0] - up[0]).abs() < 1e-10 && (q[1] - up[1]).abs() < 1e-10,
        "{q:?}"
    );
}
