//! The plant's derivative against independent references: q̈ against the articulated-body
//! algorithm on random trees, and the contact evaluation (with its quick-exit bounds) against
//! the contact crate's own query for every shape kind.

mod support;

use mrimp_contact::{ContactLaw, EnvShape, Environment, ToolShape};
use mrimp_dynamics::aba::forward_dynamics;
use mrimp_dynamics::random::{random_model, random_state, rng, RandomModelSpec};
use mrimp_dynamics::{
    Data, Frame, Inertia, Joint, JointKind, JointLimits, ModelBuilder, Transform,
};
use mrimp_sim::{Plant, PlantState};
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3};
use support::*;

/// Without contact, q̈ of the plant (RNEA bias + CRBA + Cholesky) equals ABA's for the torque
/// K_m r⁻¹ I − B_m r⁻² q̇, on random chains and trees of 1–12 joints with prismatic joints and
/// distinct drives, to 1e-9 relative; İ follows eq. (3) exactly.
#[test]
fn joint_accelerations_match_the_articulated_body_algorithm() {
    for (n, seed) in [(1, 1u64), (2, 2), (3, 3), (5, 4), (7, 5), (12, 6)] {
        let spec = RandomModelSpec {
            joints: n,
            branching: 0.3,
            prismatic: 0.2,
            distinct_drives: true,
        };
        let model = random_model(spec, seed);
        let tool = model.frame_index("tool").unwrap();
        let plant = Plant::new(
            model.clone(),
            Environment::new(),
            tool,
            ToolShape::point(),
            vec![],
        )
        .unwrap();
        let mut ws = plant.workspace();
        let mut data = Data::new(&model);
        let mut r = rng(seed);
        for _ in 0..5 {
            let (q, qd, current) = random_state(&model, &mut r);
            let v: Vec<f64> = current.iter().map(|c| 3.0 * c).collect();
            let state = PlantState {
                q: q.clone(),
                qd: qd.clone(),
                current: current.clone(),
            };
            let dz = plant.derivative(&mut ws, 0.0, &state, &v).unwrap();
            let tau: Vec<f64> = (0..n)
                .map(|i| {
                    let d = &model.drives()[i];
                    d.torque_per_amp() * current[i] - d.reflected_damping() * qd[i]
                })
                .collect();
            let qdd = forward_dynamics(&model, &mut data, &q, &qd, &tau);
            let scale = 1.0 + qdd.amax();
            for i in 0..n {
                assert!(
                    (dz.qdd[i] - qdd[i]).abs() < 1e-9 * scale,
                    "{}: q̈[{i}] {} vs ABA {}",
                    model.name(),
                    dz.qdd[i],
                    qdd[i]
                );
                let d = &model.drives()[i];
                let di =
                    (v[i] - d.resistance * current[i] - d.back_emf_constant / d.gear_ratio * qd[i])
                        / d.inductance;
                assert!((dz.current_rate[i] - di).abs() < 1e-12 * (1.0 + di.abs()));
                assert_eq!(dz.qd[i], qd[i]);
            }
        }
    }
}

/// A Cartesian x–y–z gantry (three prismatic joints) whose tool point is at q: lets the test
/// put the tool anywhere.
fn gantry() -> mrimp_dynamics::Model {
    let mut b = ModelBuilder::new("gantry", "base");
    for (i, axis) in [Vector3::x(), Vector3::y(), Vector3::z()]
        .into_iter()
        .enumerate()
    {
        b.add_joint(
            Joint {
                name: format!("p{i}"),
                body_name: format!("b{i}"),
                kind: JointKind::Prismatic,
                axis,
                parent: if i == 0 { None } else { Some(i - 1) },
                placement: Transform::IDENTITY,
                limits: JointLimits::UNLIMITED,
                damping: 0.0,
                friction: 0.0,
            },
            Inertia::from_com(1.0, Vector3::zeros(), Matrix3::identity() * 0.01),
        );
    }
    b.add_frame(Frame {
        name: "tool".into(),
        body: Some(2),
        placement: Transform::IDENTITY,
    });
    b.gravity(Vector3::zeros());
    b.build()
        .and_then(|m| m.with_drives(vec![table2_drive(); 3]))
        .unwrap()
}

/// The plant's contact evaluation equals `Environment::wrench` bit for bit (force, torque,
/// count, depth) on a 41³ grid around a wall, a rotated box, a ball and a rotated capsule
/// (damped laws, so velocities matter), for a point tool and an offset ball tool: the
/// quick-exit bounds never skip a contact.
#[test]
fn contact_evaluation_equals_the_environment_query_everywhere() {
    let rot = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7);
    let law = ContactLaw::new(1e4, 30.0).unwrap();
    let mut env = Environment::new();
    env.push(
        EnvShape::half_space(Point3::new(0.5, 0.0, 0.0), Vector3::new(-1.0, 0.2, 0.1)).unwrap(),
        law,
    );
    env.push(
        EnvShape::cuboid(
            Vector3::new(0.2, 0.1, 0.05),
            Isometry3::from_parts(Translation3::new(-0.3, 0.2, 0.1), rot),
        )
        .unwrap(),
        law,
    );
    env.push(
        EnvShape::ball(0.15, Point3::new(0.1, -0.3, -0.2)).unwrap(),
        law,
    );
    env.push(
        EnvShape::capsule(
            0.2,
            0.05,
            Isometry3::from_parts(Translation3::new(0.0, 0.3, -0.3), rot),
        )
        .unwrap(),
        law,
    );
    let tools = [
        ToolShape::point(),
        ToolShape::ball(0.03, Isometry3::translation(0.02, -0.01, 0.03)).unwrap(),
    ];
    let model = gantry();
    for tool in tools {
        let plant = Plant::new(model.clone(), env.clone(), 0, tool, vec![]).unwrap();
        let mut ws = plant.workspace();
        let qd = [0.1, -0.2, 0.3];
        let mut contacts = 0;
        for i in 0..41 {
            for j in 0..41 {
                for k in 0..41 {
                    let p = Vector3::new(
                        -0.6 + 1.3 * i as f64 / 40.0,
                        -0.6 + 1.2 * j as f64 / 40.0,
                        -0.6 + 0.9 * k as f64 / 40.0,
                    );
                    let sample = plant.evaluate_contact(&mut ws, p.as_slice(), &qd).unwrap();
                    let pose = Isometry3::translation(p.x, p.y, p.z);
                    let direct = env.wrench(&tool, &pose, &Vector3::from(qd)).unwrap();
                    assert_eq!(sample.count, direct.count, "at {p}");
                    assert_eq!(sample.wrench_on_tool.force, direct.wrench.force, "at {p}");
                    assert_eq!(sample.wrench_on_tool.torque, direct.wrench.torque, "at {p}");
                    assert_eq!(sample.max_depth, direct.max_depth, "at {p}");
                    // The stage path (velocity only when needed) agrees too.
                    let state = PlantState {
                        q: p.as_slice().to_vec(),
                        qd: qd.to_vec(),
                        current: vec![0.0; 3],
                    };
                    plant.derivative(&mut ws, 0.0, &state, &[0.0; 3]).unwrap();
                    assert_eq!(ws.contact_summary().count, direct.count);
                    assert_eq!(ws.contact_summary().wrench.force, direct.wrench.force);
                    contacts += usize::from(direct.count > 0);
                }
            }
        }
        assert!(contacts > 1000, "only {contacts} contacts");
    }
}
