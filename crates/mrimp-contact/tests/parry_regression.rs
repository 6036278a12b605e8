//! parry3d-f64 0.31 behaviour this crate works around.
//!
//! The tests named `..._still_present` are canaries: they assert that the
//! parry bug is still there. If one fails after a parry upgrade, parry fixed
//! the bug — keep the workaround (it stays correct), update the canary and
//! the docs in `src/query.rs`.

use mrimp_contact::{contact, EnvShape, ToolShape};
use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Capsule, HalfSpace};

/// parry 0.31.1: `query::contact(ball, half_space)` with the half-space as
/// the *second* argument reports a ball 2 m above the plane z = 0 as
/// penetrating. This crate must report no contact there, and the correct
/// penetration (0.5 m) for a ball that does overlap — with the same shapes,
/// in both configurations.
#[test]
fn parry_0_31_ball_half_space_argument_order() {
    let floor = EnvShape::half_space(Point3::origin(), Vector3::z()).expect("valid");
    let tool = ToolShape::ball(1.0, Isometry3::identity()).expect("valid");
    let v = Vector3::zeros();

    // 1 m of clearance below the ball: no contact.
    let above = Isometry3::translation(0.0, 0.0, 2.0);
    assert_eq!(contact(&floor, &tool, &above, &v), Ok(None));

    // Centre at z = 0.5: penetration 0.5 m, normal +z, deepest point z = −0.5.
    let overlapping = Isometry3::translation(0.3, -0.2, 0.5);
    let c = match contact(&floor, &tool, &overlapping, &v) {
        Ok(Some(c)) => c,
        other => panic!("expected a contact, got {other:?}"),
    };
    assert!((c.depth - 0.5).abs() <= 1e-15, "depth {}", c.depth);
    assert_eq!(c.normal.into_inner(), Vector3::z());
    assert!((c.point - Point3::new(0.3, -0.2, -0.5)).amax() <= 1e-15);

    // The order this crate uses (half-space first) is right in parry too.
    let ball = Ball::new(1.0);
    let plane = HalfSpace::new(Vector::Z);
    let r = query::contact(
        &Pose::IDENTITY,
        &plane,
        &Pose::translation(0.0, 0.0, 2.0),
        &ball,
        0.0,
    );
    assert_eq!(r.ok().map(|c| c.is_none()), Some(true));
}

/// Canary: the wrong answer of parry 0.31.1 with the half-space second.
/// A ball (r = 1) whose centre is 2 m above z = 0 is reported with
/// `dist = −3` (the pose is not inverted, so parry sees it 2 m *below*).
#[test]
fn parry_0_31_ball_half_space_bug_still_present() {
    let ball = Ball::new(1.0);
    let plane = HalfSpace::new(Vector::Z);
    let r = query::contact(
        &Pose::translation(0.0, 0.0, 2.0),
        &ball,
        &Pose::IDENTITY,
        &plane,
        0.0,
    );
    let c = match r {
        Ok(Some(c)) => c,
        other => panic!("parry fixed contact(ball, half_space)? got {other:?}"),
    };
    assert!((c.dist + 3.0).abs() <= 1e-12, "dist {}", c.dist);
}

/// Canary: parry 0.31's own ball–capsule contact, for a ball centred exactly
/// on the capsule's cylindrical surface, falls back to the direction from the
/// capsule's centre (capsules have no `feature_normal_at_point`), not the
/// radial surface normal. This crate goes through the axis projection
/// instead (see `ball_centred_on_capsule_surface` in `shape_pairs.rs`).
#[test]
fn parry_0_31_capsule_surface_normal_fallback_still_present() {
    let capsule = Capsule::new_z(0.5, 0.1);
    let ball = Ball::new(0.02);
    let pos2 = Pose::translation(0.1, 0.0, 0.3);
    let r = query::contact(&Pose::IDENTITY, &capsule, &pos2, &ball, 0.0);
    let c = match r {
        Ok(Some(c)) => c,
        other => panic!("expected a contact, got {other:?}"),
    };
    // Radial normal would be +x; parry gives (0.1, 0, 0.3)/|…|.
    let expected = Vector::new(0.1, 0.0, 0.3).normalize();
    assert!(
        (c.normal1 - expected).abs().max_element() <= 1e-15,
        "{:?}",
        c.normal1
    );
}
