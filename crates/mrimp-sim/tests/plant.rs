//! The plant's derivative against independent references: q̈ against a dense solve with RNEA
//! and CRBA on random trees, and the contact evaluation (with its quick-exit bounds) against
//! the contact crate's own query for every shape kind.

mod support;

use mrimp_contact::{ContactLaw, EnvShape, Environment, ToolShape};
use mrimp_dynamics::crba::mass_matrix;
use mrimp_dynamics::kinematics::{forward_kinematics, frame_placement};
use mrimp_dynamics::random::{random_model, random_state, rng, RandomModelSpec};
use mrimp_dynamics::rnea::rnea;
use mrimp_dynamics::{
    Data, Frame, Inertia, Joint, JointKind, JointLimits, Model, ModelBuilder, Transform,
};
use mrimp_sim::{Plant, PlantState};
use nalgebra::{
    DMatrix, DVector, Isometry3, Matrix3, Point3, Translation3, UnitQuaternion, Vector3,
};
use support::*;

/// q̈ of `(D + diag(J_m/r²)) q̈ = τ − (C q̇ + G)` by the plant's former path, kept here as the
/// independent reference: the RNEA bias at q̈ = 0, D from CRBA plus the reflected rotor
/// inertia (eq. (7)) and a dense Cholesky solve.
fn dense_solve(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], tau: &[f64]) -> DVector<f64> {
    let n = model.nv();
    let bias = rnea(model, data, q, qd, &vec![0.0; n]).clone();
    let mut d: DMatrix<f64> = mass_matrix(model, data, q).clone();
    for i in 0..n {
        d[(i, i)] += model.armature()[i];
    }
    let rhs = DVector::from_column_slice(tau) - bias;
    d.cholesky()
        .expect("D + J_m/r² is positive definite")
        .solve(&rhs)
}

/// The plant's q̈ (forward kinematics, contact, then the articulated-body algorithm on the
/// same placements) against [`dense_solve`] for the torque
/// `K_m r⁻¹ I − B_m r⁻² q̇ + Jᵀ w_tool`, on random chains and trees of 1–12 joints with
/// prismatic joints, rotated placements and distinct drives, at random states: without an
/// environment, and pressed 5 mm into a damped half-space of random normal through the tool
/// point (so `Jᵀ w_tool` and the tool velocity enter). Agreement to 1e-10 of the largest |q̈|
/// (the two differ by rounding times the condition number of D + J_m/r², below 10⁴ here); İ
/// follows eq. (3) exactly.
#[test]
fn joint_accelerations_match_the_dense_solve() {
    let mut contacts = 0;
    for (n, seed) in [(1, 1u64), (2, 2), (3, 3), (5, 4), (7, 5), (8, 7), (12, 6)] {
        for branching in [0.0, 0.4] {
            let spec = RandomModelSpec {
                joints: n,
                branching,
                prismatic: 0.2,
                distinct_drives: true,
            };
            let model = random_model(spec, seed);
            let tool = model.frame_index("tool").unwrap();
            let mut data = Data::new(&model);
            let mut r = rng(seed);
            for trial in 0..6 {
                let (q, qd, current) = random_state(&model, &mut r);
                let env = if trial % 2 == 0 {
                    Environment::new()
                } else {
                    forward_kinematics(&model, &mut data, &q);
                    let p = frame_placement(&model, &data, tool).trans;
                    let normal = Vector3::new(q[0].cos(), q[0].sin(), 0.5 + 0.1 * trial as f64);
                    let normal = normal.normalize();
                    let mut env = Environment::new();
                    let law = ContactLaw::new(2e4, 40.0).unwrap();
                    let surface = Point3::from(p + normal * 0.005);
                    env.push(EnvShape::half_space(surface, normal).unwrap(), law);
                    env
                };
                let plant =
                    Plant::new(model.clone(), env, tool, ToolShape::point(), vec![]).unwrap();
                let mut ws = plant.workspace();
                let v: Vec<f64> = current.iter().map(|c| 3.0 * c).collect();
                let state = PlantState {
                    q: q.clone(),
                    qd: qd.clone(),
                    current: current.clone(),
                };
                let dz = plant.derivative(&mut ws, 0.0, &state, &v).unwrap();
                let in_contact = ws.contact_summary().count > 0;
                assert_eq!(in_contact, trial % 2 == 1, "{}: contact", model.name());
                contacts += usize::from(in_contact);
                let tau: Vec<f64> = (0..n)
                    .map(|i| {
                        let d = &model.drives()[i];
                        d.torque_per_amp() * current[i] - d.reflected_damping() * qd[i]
                            + ws.contact_torque()[i]
                    })
                    .collect();
                let qdd = dense_solve(&model, &mut data, &q, &qd, &tau);
                let scale = qdd.amax();
                for i in 0..n {
                    let err = (dz.qdd[i] - qdd[i]).abs() / scale;
                    assert!(
                        err <= 1e-10,
                        "{}: q̈[{i}] {} vs dense {} ({err:e})",
                        model.name(),
                        dz.qdd[i],
                        qdd[i]
                    );
                    let d = &model.drives()[i];
                    let di = (v[i]
                        - d.resistance * current[i]
                        - d.back_emf_constant / d.gear_ratio * qd[i])
                        / d.inductance;
                    assert!((dz.current_rate[i] - di).abs() < 1e-12 * (1.0 + di.abs()));
                    assert_eq!(dz.qd[i], qd[i]);
                }
            }
        }
    }
    assert_eq!(contacts, 7 * 2 * 3);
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

/// One plant on the planar fast path (`mrimp_dynamics::planar_pass`) and the same plant on
/// the general spatial path, with the shapes placed around the tool of the state `(q, q̇)`.
struct PlanarCase {
    fast: Plant,
    general: Plant,
}

/// Environments that touch the tool (and a link) at the state whose tool point is `tool` and
/// body 0's link ball is at `link`: `planes` gives half-spaces only (the closed form), else a ball,
/// a box and a capsule (the general query behind the bounds). Damped laws, so the tool
/// velocity enters the force.
fn environment_around(
    tool: &Vector3<f64>,
    link: &Vector3<f64>,
    planes: bool,
    state: &mut u64,
) -> Environment {
    // xorshift in [-1, 1)
    let mut uniform = || {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut unit = || {
        let v = Vector3::new(uniform(), uniform(), uniform());
        v / v.norm().max(1e-3)
    };
    let law = ContactLaw::new(2e4, 40.0).unwrap();
    let mut env = Environment::new();
    if planes {
        // the tool 1 cm inside the first, 5 cm clear of the second; the third under the link
        let n = unit();
        env.push(
            EnvShape::half_space(Point3::from(tool + n * 0.01), n).unwrap(),
            law,
        );
        let n = unit();
        env.push(
            EnvShape::half_space(Point3::from(tool - n * 0.05), n).unwrap(),
            law,
        );
        let n = unit();
        env.push(
            EnvShape::half_space(Point3::from(link + n * 0.01), n).unwrap(),
            law,
        );
    } else {
        env.push(
            EnvShape::ball(0.05, Point3::from(tool + unit() * 0.04)).unwrap(),
            law,
        );
        let rot = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.7);
        let far = tool + unit() * 0.5;
        env.push(
            EnvShape::cuboid(
                Vector3::new(0.1, 0.05, 0.05),
                Isometry3::from_parts(Translation3::from(far), rot),
            )
            .unwrap(),
            law,
        );
        let near = link + unit() * 0.03;
        env.push(
            EnvShape::capsule(
                0.1,
                0.04,
                Isometry3::from_parts(Translation3::from(near), rot),
            )
            .unwrap(),
            law,
        );
    }
    env
}

/// The plant's planar fast path (one fused pass for C q̇ + G and D + J_m/r², contact from its
/// world placements) against the general spatial path of the same plant, on random planar
/// chains and trees with out-of-plane gravity, rotated tool frames and z offsets, for a point
/// tool, an offset point and an offset ball, with half-spaces (closed form) and other shapes
/// (general query), with and without link contacts, at random states in contact:
/// contact summary, `Jᵀ w_tool` and the link torques agree to 1e-12 relative; q̈ of the fast
/// path satisfies the general path's eq. (1)+(7) to 1e-12 of the torque scale (backward
/// error, independent of the conditioning of D) and agrees with its q̈ to 1e-9 relative.
#[test]
fn planar_fast_path_matches_the_general_path() {
    use mrimp_contact::{LinkGeometry, LinkShape};
    use mrimp_dynamics::random::random_planar_model;
    use mrimp_sim::{LinkContacts, LinkShapeOnBody};
    let close = |a: &[f64], b: &[f64], what: &str| {
        let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= 1e-12 * scale, "{what}: {a:?} vs {b:?}");
        }
    };
    let tools = [
        ToolShape::point(),
        ToolShape::point_at(Isometry3::translation(0.05, -0.02, 0.03)).unwrap(),
        ToolShape::ball(0.02, Isometry3::translation(0.02, 0.03, -0.01)).unwrap(),
    ];
    let (mut tool_contacts, mut link_contacts, mut cases) = (0, 0, 0);
    for (k, n) in [1usize, 2, 3, 5, 8].into_iter().enumerate() {
        for branching in [0.0, 0.4] {
            let seed = 500 + 10 * k as u64 + u64::from(branching > 0.0);
            let model = random_planar_model(n, branching, seed);
            let general_model = model.clone().without_fast_paths();
            let tool_frame = model.frame_index("tool").unwrap();
            let mut data = Data::new(&general_model);
            let mut r = rng(seed);
            let mut st = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
            for trial in 0..12 {
                let (q, qd, current) = random_state(&model, &mut r);
                let tool = tools[trial % 3];
                // where the tool and body 0 are at this state
                let free = Plant::new(
                    general_model.clone(),
                    Environment::new(),
                    tool_frame,
                    tool,
                    vec![],
                )
                .unwrap();
                let mut ws = free.workspace();
                let at = free
                    .evaluate_contact(&mut ws, &q, &qd)
                    .unwrap()
                    .tool_position;
                // the link ball sits off joint 0's axis, so its torque is not mere rounding
                let on_link = Vector3::new(0.1, 0.05, 0.0);
                forward_kinematics(&general_model, &mut data, &q);
                let x0 = &data.world_x_body[0];
                let link = x0.rot * on_link + x0.trans;
                let env = environment_around(&at, &link, trial % 2 == 0, &mut st);
                let with_links = trial % 4 < 2;
                let case = |m: &mrimp_dynamics::Model| {
                    let plant =
                        Plant::new(m.clone(), env.clone(), tool_frame, tool, vec![]).unwrap();
                    if !with_links {
                        return plant;
                    }
                    let shape = LinkShape::new(
                        LinkGeometry::Ball { radius: 0.02 },
                        Isometry3::translation(on_link.x, on_link.y, on_link.z),
                    )
                    .unwrap();
                    let links = LinkContacts::new(vec![LinkShapeOnBody {
                        link: "b0".into(),
                        body: 0,
                        shape,
                    }]);
                    plant.with_link_contacts(links).unwrap()
                };
                let c = PlanarCase {
                    fast: case(&model),
                    general: case(&general_model),
                };
                let v: Vec<f64> = current.iter().map(|i| 2.0 * i).collect();
                let z: Vec<f64> = [q.clone(), qd.clone(), current.clone()].concat();
                let (mut wf, mut wg) = (c.fast.workspace(), c.general.workspace());
                let (mut dzf, mut dzg) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
                c.fast
                    .derivative_into(&mut wf, 0.0, &z, &v, &mut dzf)
                    .unwrap();
                c.general
                    .derivative_into(&mut wg, 0.0, &z, &v, &mut dzg)
                    .unwrap();
                let (sf, sg) = (wf.contact_summary(), wg.contact_summary());
                assert_eq!(sf.count, sg.count, "n = {n}, trial {trial}");
                assert!(
                    sg.count > 0,
                    "n = {n}, trial {trial}: the tool is not in contact"
                );
                tool_contacts += sg.count;
                close(
                    sf.wrench.force.as_slice(),
                    sg.wrench.force.as_slice(),
                    "force",
                );
                close(
                    sf.wrench.torque.as_slice(),
                    sg.wrench.torque.as_slice(),
                    "torque",
                );
                assert!((sf.max_depth - sg.max_depth).abs() <= 1e-12);
                close(wf.contact_torque(), wg.contact_torque(), "Jᵀ w_tool");
                let (lf, lg) = (wf.link_contacts(), wg.link_contacts());
                assert_eq!(lf.count(), lg.count());
                link_contacts += lg.count();
                close(lf.torque(), lg.torque(), "link torques");
                // eq. (1)+(7) of the general path at the fast q̈:
                // D q̈ + C q̇ + G + (J_m/r²) q̈ = K_m/r I − B_m/r² q̇ + Jᵀ w + Σ J_pᵀ F
                let qdd = &dzf[n..2 * n];
                let lhs = rnea(&general_model, &mut data, &q, &qd, qdd).clone();
                let mut scale = 1.0f64;
                let residual: Vec<f64> = (0..n)
                    .map(|i| {
                        let d = &model.drives()[i];
                        let link = if with_links { lg.torque()[i] } else { 0.0 };
                        let rhs = d.torque_per_amp() * current[i] - d.reflected_damping() * qd[i]
                            + wg.contact_torque()[i]
                            + link;
                        let lhs = lhs[i] + model.armature()[i] * qdd[i];
                        scale = scale.max(lhs.abs()).max(rhs.abs());
                        lhs - rhs
                    })
                    .collect();
                for (i, e) in residual.iter().enumerate() {
                    assert!(
                        e.abs() <= 1e-12 * scale,
                        "n = {n}, trial {trial}: residual {e} at joint {i} (scale {scale})"
                    );
                }
                let qdd_scale = 1.0 + dzg[n..2 * n].iter().fold(0.0f64, |m, x| m.max(x.abs()));
                for i in 0..3 * n {
                    assert!(
                        (dzf[i] - dzg[i]).abs() <= 1e-9 * qdd_scale,
                        "n = {n}, trial {trial}: dz[{i}] {} vs {}",
                        dzf[i],
                        dzg[i]
                    );
                }
                cases += 1;
            }
        }
    }
    assert_eq!(cases, 120);
    assert!(
        tool_contacts >= 120 && link_contacts > 20,
        "{tool_contacts}, {link_contacts}"
    );
}
