//! Random chains and trees with valid inertias and drives, for tests and benchmarks.

use nalgebra::{Matrix3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::drive::Drive;
use crate::model::{Joint, JointKind, JointLimits, Model, ModelBuilder};
use crate::spatial::{rotation_rpy, Inertia, Transform};
use crate::Frame;

/// Shape of a random model.
#[derive(Clone, Copy, Debug)]
pub struct RandomModelSpec {
    pub joints: usize,
    /// Probability that a body branches off an earlier body instead of the last one.
    pub branching: f64,
    /// Probability that a joint is prismatic.
    pub prismatic: f64,
    /// Attach a different random drive to every joint (`false`: one shared drive).
    pub distinct_drives: bool,
}

impl RandomModelSpec {
    pub fn chain(joints: usize) -> Self {
        Self {
            joints,
            branching: 0.0,
            prismatic: 0.0,
            distinct_drives: false,
        }
    }
}

fn unit(rng: &mut ChaCha8Rng) -> Vector3<f64> {
    loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let n = v.norm();
        if n > 0.2 && n <= 1.0 {
            return v / n;
        }
    }
}

fn rpy(rng: &mut ChaCha8Rng) -> [f64; 3] {
    [
        rng.random_range(-3.1..3.1),
        rng.random_range(-1.5..1.5),
        rng.random_range(-3.1..3.1),
    ]
}

/// A physically valid rigid-body inertia: random principal moments obeying the triangle
/// inequality, a random principal frame and a random centre of mass.
pub fn random_inertia(rng: &mut ChaCha8Rng) -> Inertia {
    let mass = rng.random_range(0.2..5.0);
    // principal moments from a random ellipsoid of uniform density: always triangle-valid
    let (a, b, c): (f64, f64, f64) = (
        rng.random_range(0.05..0.4),
        rng.random_range(0.05..0.4),
        rng.random_range(0.05..0.4),
    );
    let k = mass / 5.0;
    let principal = Matrix3::from_diagonal(&Vector3::new(
        k * (b * b + c * c),
        k * (a * a + c * c),
        k * (a * a + b * b),
    ));
    let r = rotation_rpy(rpy(rng));
    let com = Vector3::new(
        rng.random_range(-0.3..0.3),
        rng.random_range(-0.3..0.3),
        rng.random_range(-0.3..0.3),
    );
    Inertia::from_com(mass, com, r * principal * r.transpose())
}

fn random_drive(rng: &mut ChaCha8Rng) -> Drive {
    Drive {
        resistance: rng.random_range(0.5..2.0),
        inductance: rng.random_range(5e-4..2e-3),
        back_emf_constant: rng.random_range(0.1..0.3),
        torque_constant: rng.random_range(0.1..0.3),
        rotor_inertia: rng.random_range(1e-5..3e-4),
        rotor_damping: rng.random_range(1e-4..1e-3),
        gear_ratio: rng.random_range(0.01..0.05),
        voltage_limit: 40.0,
    }
}

/// A random model with a tool frame `"tool"` on the last body, drives attached, gravity −z.
pub fn random_model(spec: RandomModelSpec, seed: u64) -> Model {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut builder = ModelBuilder::new(format!("random_{seed}"), "base");
    for i in 0..spec.joints {
        let parent = if i == 0 {
            None
        } else if rng.random_bool(spec.branching) {
            Some(rng.random_range(0..i))
        } else {
            Some(i - 1)
        };
        let kind = if rng.random_bool(spec.prismatic) {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let offset = Vector3::new(
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
        );
        let joint = Joint {
            name: format!("j{i}"),
            body_name: format!("b{i}"),
            kind,
            axis: unit(&mut rng),
            parent,
            placement: Transform::new(rotation_rpy(rpy(&mut rng)), offset),
            limits: JointLimits {
                lower: -3.0,
                upper: 3.0,
                velocity: 5.0,
                effort: 100.0,
            },
            damping: 0.0,
            friction: 0.0,
        };
        let inertia = random_inertia(&mut rng);
        builder.add_joint(joint, inertia);
    }
    builder.add_frame(Frame {
        name: "tool".into(),
        body: Some(spec.joints - 1),
        placement: Transform::new(rotation_rpy(rpy(&mut rng)), Vector3::new(0.1, -0.05, 0.2)),
    });
    let shared = random_drive(&mut rng);
    let drives = (0..spec.joints)
        .map(|_| {
            if spec.distinct_drives {
                random_drive(&mut rng)
            } else {
                shared
            }
        })
        .collect();
    let model = builder
        .build()
        .expect("random models are valid by construction");
    model
        .with_drives(drives)
        .expect("random drives are valid by construction")
}

/// A random planar tree of `joints` revolute joints (the planar fast path of
/// `crate::planar` and [`crate::planar_pass`] applies): axes ±z, placements rotated about z
/// with offsets in x, y and z, full 3-D inertias, gravity with an out-of-plane component,
/// distinct drives, and a tool frame `"tool"` on the last body whose placement rotates about
/// any axis. `branching` as in [`RandomModelSpec`].
pub fn random_planar_model(joints: usize, branching: f64, seed: u64) -> Model {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut builder = random_planar_joints(joints, branching, &mut rng);
    builder.add_frame(Frame {
        name: "tool".into(),
        body: Some(joints - 1),
        placement: Transform::new(rotation_rpy(rpy(&mut rng)), Vector3::new(0.3, -0.1, 0.05)),
    });
    builder.gravity(Vector3::new(1.2, -9.81, 3.0));
    let drives = (0..joints).map(|_| random_drive(&mut rng)).collect();
    builder
        .build()
        .and_then(|m| m.with_drives(drives))
        .expect("random planar models are valid by construction")
}

/// The joints and bodies of [`random_planar_model`] (no frames, default gravity), for tests
/// that add frames of their own.
pub fn random_planar_joints(joints: usize, branching: f64, rng: &mut ChaCha8Rng) -> ModelBuilder {
    let mut builder = ModelBuilder::new("random_planar", "base");
    for i in 0..joints {
        let parent = match i {
            0 => None,
            _ if rng.random_bool(branching) => Some(rng.random_range(0..i)),
            _ => Some(i - 1),
        };
        let yaw = rng.random_range(-3.1..3.1);
        let offset = [
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.2..0.2),
        ];
        let joint = Joint {
            name: format!("j{i}"),
            body_name: format!("b{i}"),
            kind: JointKind::Revolute,
            axis: Vector3::z() * if rng.random_bool(0.5) { 1.0 } else { -1.0 },
            parent,
            placement: Transform::from_xyz_rpy(offset, [0.0, 0.0, yaw]),
            limits: JointLimits {
                lower: -3.0,
                upper: 3.0,
                velocity: 5.0,
                effort: 100.0,
            },
            damping: 0.0,
            friction: 0.0,
        };
        let inertia = random_inertia(rng);
        builder.add_joint(joint, inertia);
    }
    builder
}

/// Random joint state (q, q̇, q̈) with q in the limits, q̇ in [−2, 2], q̈ in [−5, 5].
pub fn random_state(model: &Model, rng: &mut ChaCha8Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = model
        .joints()
        .iter()
        .map(|j| {
            let lo = if j.limits.lower.is_finite() {
                j.limits.lower
            } else {
                -std::f64::consts::PI
            };
            let hi = if j.limits.upper.is_finite() {
                j.limits.upper
            } else {
                std::f64::consts::PI
            };
            rng.random_range(lo..=hi)
        })
        .collect();
    let qd = (0..model.nv())
        .map(|_| rng.random_range(-2.0..2.0))
        .collect();
    let qdd = (0..model.nv())
        .map(|_| rng.random_range(-5.0..5.0))
        .collect();
    (q, qd, qdd)
}

/// Seeded generator for [`random_state`].
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A fixed-base humanoid-shaped tree of 44 revolute joints with axis-aligned axes and random
/// valid inertias, shaped like TALOS with its grippers (for benchmarks against Pinocchio's
/// TALOS figures): 2 torso, 2 head, 2 × 7 arm, 2 × 7 gripper (a 3-joint finger chain and two
/// 2-joint fingers on each wrist), 2 × 6 leg joints. Depth ≤ 12.
pub fn humanoid_tree(seed: u64) -> Model {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut builder = ModelBuilder::new("humanoid44", "base");
    let axes = [Vector3::x(), Vector3::y(), Vector3::z()];
    let add =
        |builder: &mut ModelBuilder, rng: &mut ChaCha8Rng, name: String, parent: Option<usize>| {
            let axis = axes[rng.random_range(0..3)];
            let offset = Vector3::new(
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.2..0.2),
                rng.random_range(-0.3..0.0),
            );
            let joint = Joint {
                name: format!("{name}_joint"),
                body_name: name,
                kind: JointKind::Revolute,
                axis,
                parent,
                placement: Transform::from_translation(offset),
                limits: JointLimits {
                    lower: -2.0,
                    upper: 2.0,
                    velocity: 5.0,
                    effort: 100.0,
                },
                damping: 0.0,
                friction: 0.0,
            };
            let inertia = random_inertia(rng);
            builder.add_joint(joint, inertia)
        };
    let chain = |builder: &mut ModelBuilder,
                 rng: &mut ChaCha8Rng,
                 prefix: &str,
                 parent: Option<usize>,
                 len: usize| {
        let mut last = parent;
        for k in 0..len {
            last = Some(add(builder, rng, format!("{prefix}_{k}"), last));
        }
        last
    };
    let torso = chain(&mut builder, &mut rng, "torso", None, 2);
    chain(&mut builder, &mut rng, "head", torso, 2);
    for side in ["left", "right"] {
        let wrist = chain(&mut builder, &mut rng, &format!("{side}_arm"), torso, 7);
        chain(
            &mut builder,
            &mut rng,
            &format!("{side}_finger_a"),
            wrist,
            3,
        );
        chain(
            &mut builder,
            &mut rng,
            &format!("{side}_finger_b"),
            wrist,
            2,
        );
        chain(
            &mut builder,
            &mut rng,
            &format!("{side}_finger_c"),
            wrist,
            2,
        );
    }
    for side in ["left", "right"] {
        chain(&mut builder, &mut rng, &format!("{side}_leg"), None, 6);
    }
    let last = builder.len() - 1;
    builder.add_frame(Frame {
        name: "tool".into(),
        body: Some(last),
        placement: Transform::IDENTITY,
    });
    let n = builder.len();
    let drive = random_drive(&mut rng);
    builder
        .build()
        .and_then(|m| m.with_drives(vec![drive; n]))
        .expect("the humanoid tree is valid by construction")
}
