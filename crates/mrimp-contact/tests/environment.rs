//! Several shapes, each with its own law, summed into one wrench.
//!
//! Tolerances: 1e-15 m on depths of ~1 cm near coordinates ~1; 1e-12
//! relative on forces and torques.

use approx::assert_relative_eq;
use mrimp_contact::{
    paper, ContactError, ContactLaw, EnvShape, Environment, ShapeContact, ToolShape,
};
use nalgebra::{Isometry3, Point3, Vector3};

/// Paper wall (K = 1e5) and a floor z ≤ 0 (K = 2e4, B = 100), plus a ball
/// far away (K = 1e6).
fn scene() -> Environment {
    let mut env = Environment::with_capacity(3);
    env.push(paper::wall(), paper::law());
    let floor = EnvShape::half_space(Point3::origin(), Vector3::z()).expect("valid");
    env.push(floor, ContactLaw::new(2.0e4, 100.0).expect("valid"));
    let ball = EnvShape::ball(0.1, Point3::new(-1.0, -1.0, 1.0)).expect("valid");
    env.push(ball, ContactLaw::spring(1.0e6).expect("valid"));
    env
}

/// Tool frame at (1.28, 0.5, 0.1); ball r = 2 cm at offset (0, 0, −0.09):
/// centre (1.28, 0.5, 0.01). Wall: 1 cm deep → 1000 N along −x at
/// (1.30, 0.5, 0.01). Floor: 1 cm deep, sinking at 0.1 m/s →
/// 2e4·0.01 + 100·0.1 = 210 N along +z at (1.28, 0.5, −0.01).
/// Torque about the frame origin: (0.02, 0, −0.09) × (−1000, 0, 0) +
/// (0, 0, −0.11) × (0, 0, 210) = (0, 90, 0) N·m.
#[test]
fn corner_of_wall_and_floor_sums_both() {
    let env = scene();
    let tool = ToolShape::ball(0.02, Isometry3::translation(0.0, 0.0, -0.09)).expect("valid");
    let pose = Isometry3::translation(1.28, 0.5, 0.1);
    let v = Vector3::new(0.0, 0.3, -0.1);

    let mut buf = vec![ShapeContact::default(); env.len()];
    let s = env.query_into(&tool, &pose, &v, &mut buf).expect("query");
    assert_eq!(s.count, 2);
    assert_eq!((buf[0].shape, buf[1].shape), (0, 1));
    assert!((buf[0].contact.depth - 0.01).abs() <= 1e-15);
    assert!((buf[1].contact.depth - 0.01).abs() <= 1e-15);
    assert!((s.max_depth - 0.01).abs() <= 1e-15);
    assert_relative_eq!(
        buf[0].force.force,
        Vector3::new(-1000.0, 0.0, 0.0),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        buf[1].force.force,
        Vector3::new(0.0, 0.0, 210.0),
        max_relative = 1e-12
    );
    assert!((buf[0].force.point - Point3::new(1.30, 0.5, 0.01)).amax() <= 1e-15);
    assert!((buf[1].force.point - Point3::new(1.28, 0.5, -0.01)).amax() <= 1e-15);

    assert_eq!(s.wrench.reference, Point3::new(1.28, 0.5, 0.1));
    assert_relative_eq!(
        s.wrench.force,
        Vector3::new(-1000.0, 0.0, 210.0),
        max_relative = 1e-12
    );
    assert_relative_eq!(
        s.wrench.torque,
        Vector3::new(0.0, 90.0, 0.0),
        epsilon = 1e-12,
        max_relative = 1e-12
    );

    // The buffer-free query gives the same summary.
    assert_eq!(env.wrench(&tool, &pose, &v), Ok(s));
}

/// Away from every shape: no contact, zero wrench, entries untouched.
#[test]
fn free_space_gives_zero_wrench() {
    let env = scene();
    let pose = Isometry3::translation(0.5, 0.5, 0.5);
    let mut buf = [ShapeContact::default(); 3];
    buf[0].shape = 7;
    let s = env
        .query_into(&ToolShape::point(), &pose, &Vector3::zeros(), &mut buf)
        .expect("query");
    assert_eq!(s.count, 0);
    assert_eq!(s.max_depth, 0.0);
    assert_eq!(s.wrench.force, Vector3::zeros());
    assert_eq!(s.wrench.torque, Vector3::zeros());
    assert_eq!(buf[0].shape, 7);
}

/// A buffer shorter than the environment is an error, before any work.
#[test]
fn short_buffer_is_an_error() {
    let env = scene();
    let mut buf = [ShapeContact::default(); 2];
    let r = env.query_into(
        &ToolShape::point(),
        &Isometry3::identity(),
        &Vector3::zeros(),
        &mut buf,
    );
    assert_eq!(
        r,
        Err(ContactError::BufferTooSmall {
            needed: 3,
            capacity: 2
        })
    );
}

/// NaN input to an environment query is an error.
#[test]
fn error_on_nan_input() {
    let env = scene();
    let r = env.wrench(
        &ToolShape::point(),
        &Isometry3::translation(f64::NAN, 0.0, 0.0),
        &Vector3::zeros(),
    );
    assert!(matches!(r, Err(ContactError::NonFinite { .. })));
    let r = env.wrench(
        &ToolShape::point(),
        &Isometry3::identity(),
        &Vector3::new(0.0, 0.0, f64::NEG_INFINITY),
    );
    assert!(matches!(r, Err(ContactError::NonFinite { .. })));
}

/// Leaving the floor at 5 m/s with B = 100: 2e4·0.01 − 100·5 < 0 → the
/// floor contributes exactly 0 N (never pulls), the wall still pushes.
#[test]
fn separating_fast_never_pulls() {
    let env = scene();
    let pose = Isometry3::translation(1.291, 0.5, -0.01);
    let s = env
        .wrench(&ToolShape::point(), &pose, &Vector3::new(0.0, 0.0, 5.0))
        .expect("query");
    assert_eq!(s.count, 2);
    assert_eq!(s.wrench.force.z, 0.0);
    assert_relative_eq!(s.wrench.force.x, -100.0, max_relative = 1e-9);
}

/// The empty environment and its accessors.
#[test]
fn accessors() {
    let env = Environment::new();
    assert!(env.is_empty());
    let s = env
        .wrench(
            &ToolShape::point(),
            &Isometry3::identity(),
            &Vector3::zeros(),
        )
        .expect("query");
    assert_eq!(s.count, 0);
    let env = scene();
    assert_eq!(env.len(), 3);
    let (shape, law) = env.get(0).expect("shape 0");
    assert_eq!(*shape, paper::wall());
    assert_eq!(law.stiffness(), paper::STIFFNESS);
    assert!(env.get(3).is_none());
}
