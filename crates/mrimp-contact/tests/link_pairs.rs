//! Hand-computed contacts of link shapes (box, cylinder, ball, capsule) against the
//! environment shapes: depth, normal (out of the environment), point (the link's deepest point)
//! and the force of eq. (21).
//!
//! Tolerance: `TOL` = 1e-14 m (absolute; coordinates ~0.1–1 m, a quaternion rotation and a
//! normalisation are ≈ 20 roundings of ulp(1) ≈ 2.2e-16). Forces relative 1e-12.

use approx::assert_relative_eq;
use mrimp_contact::{
    link_contact, ContactError, ContactLaw, EnvShape, LinkContact, LinkGeometry, LinkShape,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;

const TOL: f64 = 1e-14;

fn floor() -> EnvShape {
    EnvShape::half_space(Point3::origin(), Vector3::z()).expect("valid floor")
}

fn ball_env(radius: f64) -> EnvShape {
    EnvShape::ball(radius, Point3::origin()).expect("valid ball")
}

fn shape(g: LinkGeometry) -> LinkShape {
    LinkShape::new(g, Isometry3::identity()).expect("valid link shape")
}

fn pose(c: [f64; 3], rot: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(c[0], c[1], c[2]), rot)
}

fn hit(env: &EnvShape, s: &LinkShape, p: &Isometry3<f64>) -> LinkContact {
    match link_contact(env, s, p) {
        Ok(Some(c)) => c,
        other => panic!("expected a contact, got {other:?}"),
    }
}

fn check(c: &LinkContact, depth: f64, normal: Vector3<f64>, point: Point3<f64>) {
    assert!(
        (c.depth - depth).abs() <= TOL,
        "depth {} vs {depth}",
        c.depth
    );
    assert!(
        (c.normal.into_inner() - normal).amax() <= TOL,
        "normal {} vs {normal}",
        c.normal.into_inner()
    );
    assert!(
        (c.point - point).amax() <= TOL,
        "point {} vs {point}",
        c.point
    );
}

// ---------------------------------------------------------------- half-space

/// A rotated box 4 mm into the floor: the deepest of its 8 vertices (enumerated here) is the
/// contact point, its height the negative depth, the normal +z.
#[test]
fn box_on_the_floor() {
    let h = Vector3::new(0.1, 0.2, 0.3);
    let rot = UnitQuaternion::from_euler_angles(0.3, 0.2, 0.1);
    let mut lowest = Vector3::zeros();
    for k in 0..8 {
        let sign = |b: usize| if k & (1 << b) == 0 { -1.0 } else { 1.0 };
        let v = rot * Vector3::new(sign(0) * h.x, sign(1) * h.y, sign(2) * h.z);
        if v.z < lowest.z {
            lowest = v;
        }
    }
    let c = [0.5, -0.2, -lowest.z - 0.004];
    let s = shape(LinkGeometry::Cuboid { half_extents: h });
    let got = hit(&floor(), &s, &pose(c, rot));
    let expected = Point3::new(c[0] + lowest.x, c[1] + lowest.y, c[2] + lowest.z);
    check(&got, 0.004, Vector3::z(), expected);
    // K_e·depth along +z.
    let f = ContactLaw::spring(1e4)
        .expect("law")
        .force(&got.with_velocity(&Vector3::zeros()));
    assert_relative_eq!(f.force, Vector3::new(0.0, 0.0, 40.0), max_relative = 1e-12);
}

/// A cylinder (r, half length h) tilted by α about x: its axis is (0, −sin α, cos α) and its
/// lowest point is on the bottom rim, `c − h·axis + r·(0, −cos α, −sin α)`, at height
/// `c_z − h cos α − r sin α`.
#[test]
fn tilted_cylinder_on_the_floor() {
    let (r, h, alpha): (f64, f64, f64) = (0.05, 0.2, 0.4);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
    let depth = 0.003;
    let c = [0.1, 0.2, h * alpha.cos() + r * alpha.sin() - depth];
    let s = shape(LinkGeometry::Cylinder {
        half_height: h,
        radius: r,
    });
    let got = hit(&floor(), &s, &pose(c, rot));
    let axis = Vector3::new(0.0, -alpha.sin(), alpha.cos());
    let p = Vector3::from(c) - axis * h + Vector3::new(0.0, -alpha.cos(), -alpha.sin()) * r;
    check(&got, depth, Vector3::z(), Point3::from(p));
}

/// A ball 3 mm into the floor: point `c − r·ẑ`.
#[test]
fn ball_on_the_floor() {
    let s = shape(LinkGeometry::Ball { radius: 0.05 });
    let got = hit(
        &floor(),
        &s,
        &pose([0.3, 0.4, 0.047], UnitQuaternion::identity()),
    );
    check(&got, 0.003, Vector3::z(), Point3::new(0.3, 0.4, -0.003));
}

/// A tilted capsule: lowest point `c − h·axis − r·ẑ`, height `c_z − h cos α − r`.
#[test]
fn tilted_capsule_on_the_floor() {
    let (r, h, alpha): (f64, f64, f64) = (0.03, 0.1, 0.7);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
    let c = [0.0, 0.0, h * alpha.cos() + r - 0.002];
    let s = shape(LinkGeometry::Capsule {
        half_height: h,
        radius: r,
    });
    let got = hit(&floor(), &s, &pose(c, rot));
    let axis = Vector3::new(0.0, -alpha.sin(), alpha.cos());
    let p = Vector3::from(c) - axis * h - Vector3::z() * r;
    check(&got, 0.002, Vector3::z(), Point3::from(p));
}

/// The floor is given with a tilted normal and the link is above it: no contact; exactly
/// touching is no contact either.
#[test]
fn clear_and_touching_are_no_contact() {
    let s = shape(LinkGeometry::Ball { radius: 0.05 });
    let tilted = EnvShape::half_space(Point3::origin(), Vector3::new(0.0, 1.0, 1.0)).expect("hs");
    let far = pose([0.0, 0.1, 0.1], UnitQuaternion::identity());
    assert_eq!(link_contact(&tilted, &s, &far), Ok(None));
    let touching = pose([0.0, 0.0, 0.05], UnitQuaternion::identity());
    assert_eq!(link_contact(&floor(), &s, &touching), Ok(None));
}

// ---------------------------------------------------------------- ball

/// Box 2 cm into a ball of radius 0.3 at the origin, face on: nearest box point (0, 0, 0.28),
/// normal +z (the ball pushes the box away from its centre). Corner on: the corner
/// (0.15, 0.15, 0.15) at 0.15·√3 from the centre, normal (1, 1, 1)/√3.
#[test]
fn box_against_a_ball() {
    let s = shape(LinkGeometry::Cuboid {
        half_extents: Vector3::repeat(0.1),
    });
    let id = UnitQuaternion::identity();
    let got = hit(&ball_env(0.3), &s, &pose([0.0, 0.0, 0.38], id));
    check(&got, 0.02, Vector3::z(), Point3::new(0.0, 0.0, 0.28));
    let got = hit(&ball_env(0.3), &s, &pose([0.25, 0.25, 0.25], id));
    let d = 0.15 * 3f64.sqrt();
    check(
        &got,
        0.3 - d,
        Vector3::repeat(1.0 / 3f64.sqrt()),
        Point3::new(0.15, 0.15, 0.15),
    );
}

/// Cylinder against a ball (radius 0.3 at the origin). Side on: axis along world y through
/// x = 0.33, nearest point (0.28, 0, 0), depth 0.02, normal +x. Rim on: axis z, centre
/// (0.2, 0, 0.3), half length 0.1, radius 0.05: the bottom disc's nearest point to the centre
/// is (0.15, 0, 0.2) at 0.25, depth 0.05, normal (0.6, 0, 0.8).
#[test]
fn cylinder_against_a_ball() {
    let s = shape(LinkGeometry::Cylinder {
        half_height: 0.2,
        radius: 0.05,
    });
    let along_y = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2);
    let got = hit(&ball_env(0.3), &s, &pose([0.33, 0.1, 0.0], along_y));
    check(&got, 0.02, Vector3::x(), Point3::new(0.28, 0.0, 0.0));

    let short = shape(LinkGeometry::Cylinder {
        half_height: 0.1,
        radius: 0.05,
    });
    let got = hit(
        &ball_env(0.3),
        &short,
        &pose([0.2, 0.0, 0.3], UnitQuaternion::identity()),
    );
    check(
        &got,
        0.05,
        Vector3::new(0.6, 0.0, 0.8),
        Point3::new(0.15, 0.0, 0.2),
    );
}

/// Ball against a ball: depth R + r − d along the line of centres.
#[test]
fn ball_against_a_ball() {
    let s = shape(LinkGeometry::Ball { radius: 0.05 });
    let got = hit(
        &ball_env(0.3),
        &s,
        &pose([0.0, 0.32, 0.0], UnitQuaternion::identity()),
    );
    check(&got, 0.03, Vector3::y(), Point3::new(0.0, 0.27, 0.0));
}

/// Capsule (axis z, half 0.1, r 0.03) beside a ball: the axis point nearest the centre is
/// (0.31, 0, 0), so depth 0.3 + 0.03 − 0.31 = 0.02, normal +x, point (0.28, 0, 0).
#[test]
fn capsule_against_a_ball() {
    let s = shape(LinkGeometry::Capsule {
        half_height: 0.1,
        radius: 0.03,
    });
    let got = hit(
        &ball_env(0.3),
        &s,
        &pose([0.31, 0.0, 0.05], UnitQuaternion::identity()),
    );
    check(&got, 0.02, Vector3::x(), Point3::new(0.28, 0.0, 0.0));
}

// ---------------------------------------------------------------- box, capsule

/// Link ball against a box (half 0.5) and a capsule (axis z, half 0.2, r 0.1).
#[test]
fn ball_against_box_and_capsule() {
    let s = shape(LinkGeometry::Ball { radius: 0.05 });
    let id = UnitQuaternion::identity();
    let cube = EnvShape::cuboid(Vector3::repeat(0.5), Isometry3::identity()).expect("box");
    let got = hit(&cube, &s, &pose([0.0, 0.0, 0.53], id));
    check(&got, 0.02, Vector3::z(), Point3::new(0.0, 0.0, 0.48));
    let cap = EnvShape::capsule(0.2, 0.1, Isometry3::identity()).expect("capsule");
    let got = hit(&cap, &s, &pose([0.13, 0.0, 0.1], id));
    check(&got, 0.02, Vector3::x(), Point3::new(0.08, 0.0, 0.1));
}

/// Pairs without a closed form are refused, and `supports` says so ahead of time.
#[test]
fn unsupported_pairs_are_refused() {
    let cube = EnvShape::cuboid(Vector3::repeat(0.5), Isometry3::identity()).expect("box");
    let cap = EnvShape::capsule(0.2, 0.1, Isometry3::identity()).expect("capsule");
    let far = pose([3.0, 0.0, 0.0], UnitQuaternion::identity());
    for g in [
        LinkGeometry::Cuboid {
            half_extents: Vector3::repeat(0.1),
        },
        LinkGeometry::Cylinder {
            half_height: 0.1,
            radius: 0.1,
        },
        LinkGeometry::Capsule {
            half_height: 0.1,
            radius: 0.1,
        },
    ] {
        let s = shape(g);
        for env in [&cube, &cap] {
            assert!(!s.supports(env));
            assert_eq!(link_contact(env, &s, &far), Err(ContactError::Unsupported));
        }
        assert!(s.supports(&floor()) && s.supports(&ball_env(0.1)));
    }
}

// ---------------------------------------------------------------- force, validation

/// Eq. (21) with damping at the link's point: `F = max(0, K·d − B·v·n)` along n.
#[test]
fn force_law_with_damping_never_pulls() {
    let s = shape(LinkGeometry::Ball { radius: 0.05 });
    let c = hit(
        &floor(),
        &s,
        &pose([0.0, 0.0, 0.049], UnitQuaternion::identity()),
    );
    let law = ContactLaw::new(1e4, 50.0).expect("law");
    // Pressing at 0.1 m/s: 1e4·1e-3 + 50·0.1 = 15 N.
    let f = law.force(&c.with_velocity(&Vector3::new(0.3, 0.0, -0.1)));
    assert_relative_eq!(f.force, Vector3::new(0.0, 0.0, 15.0), max_relative = 1e-12);
    assert_eq!(f.point, c.point);
    // Separating at 1 m/s: 10 − 50 < 0, clamped to 0.
    let f = law.force(&c.with_velocity(&Vector3::new(0.0, 0.0, 1.0)));
    assert_eq!(f.force, Vector3::zeros());
}

#[test]
fn degenerate_link_shapes_are_rejected() {
    let id = Isometry3::identity();
    let bad = [
        LinkGeometry::Cuboid {
            half_extents: Vector3::new(0.1, 0.0, 0.1),
        },
        LinkGeometry::Cylinder {
            half_height: -0.1,
            radius: 0.1,
        },
        LinkGeometry::Ball { radius: f64::NAN },
        LinkGeometry::Capsule {
            half_height: 0.1,
            radius: 0.0,
        },
    ];
    for g in bad {
        assert!(LinkShape::new(g, id).is_err(), "{g:?}");
    }
    let bad_pose = Isometry3::translation(f64::INFINITY, 0.0, 0.0);
    let ok = shape(LinkGeometry::Ball { radius: 0.1 });
    assert!(matches!(
        link_contact(&floor(), &ok, &bad_pose),
        Err(ContactError::NonFinite { .. })
    ));
    // Bounding radii about the offset origin.
    let b = shape(LinkGeometry::Cylinder {
        half_height: 0.3,
        radius: 0.4,
    });
    assert!((b.bounding_radius() - 0.5).abs() < 1e-15);
}
