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
    check_within(c, TOL, TOL, depth, normal, point);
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

/// Every link geometry is supported against every environment shape, and shapes far apart
/// report no contact.
#[test]
fn every_pair_is_supported_and_far_pairs_do_not_touch() {
    let cube = EnvShape::cuboid(Vector3::repeat(0.5), Isometry3::identity()).expect("box");
    let cap = EnvShape::capsule(0.2, 0.1, Isometry3::identity()).expect("capsule");
    // Above the floor (z > 0) and clear of every obstacle.
    let far = pose([3.0, 0.0, 3.0], UnitQuaternion::identity());
    for g in [
        LinkGeometry::Cuboid {
            half_extents: Vector3::repeat(0.1),
        },
        LinkGeometry::Cylinder {
            half_height: 0.1,
            radius: 0.1,
        },
        LinkGeometry::Ball { radius: 0.1 },
        LinkGeometry::Capsule {
            half_height: 0.1,
            radius: 0.1,
        },
    ] {
        let s = shape(g);
        for env in [&cube, &cap, &floor(), &ball_env(0.1)] {
            assert_eq!(link_contact(env, &s, &far), Ok(None), "{g:?}");
        }
    }
}

// ---------------------------------------------------------------- box and capsule obstacles
//
// Pairs with a capsule are its axis segment swept by the radius; the closest points of the
// cores come from closed-form segment–segment code or parry's GJK distance. GJK_TOL = 1e-9 m
// (absolute) where GJK is involved: it stops on a relative tolerance, exact for polytopes up
// to rounding, so the tests below with a box core should and do meet TOL; the cylinder core is
// curved and GJK's stop is what limits it. On a curved core the point's position *along* the
// surface converges only as the square root of the distance error (the distance is stationary
// there): CURVED_POINT_TOL = 1e-7 m, which at 300 N moves the torque by 3e-5 N·m.

const GJK_TOL: f64 = 1e-9;

/// Uniform draws in [0, 1) from a xorshift64 state (deterministic, no dependency).
fn uniform_from(seed: u64) -> impl FnMut() -> f64 {
    let mut state = seed;
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    }
}
const CURVED_POINT_TOL: f64 = 1e-7;

fn check_within(
    c: &LinkContact,
    tol: f64,
    point_tol: f64,
    depth: f64,
    normal: Vector3<f64>,
    point: Point3<f64>,
) {
    assert!(
        (c.depth - depth).abs() <= tol,
        "depth {} vs {depth}",
        c.depth
    );
    assert!(
        (c.normal.into_inner() - normal).amax() <= tol,
        "normal {} vs {normal}",
        c.normal.into_inner()
    );
    assert!(
        (c.point - point).amax() <= point_tol,
        "point {} vs {point}",
        c.point
    );
}

/// Two capsules with skew axes: an obstacle along z at the origin (r = 0.1) and a link
/// capsule along x through (0.05, d, 0.02): the closest points of the axes are (0, 0, 0.02)
/// and (0, d, 0.02), so the depth is 0.1 + 0.04 − d, the normal +y and the link's deepest
/// point (0, d − 0.04, 0.02).
#[test]
fn capsule_against_a_capsule_obstacle() {
    let cap = EnvShape::capsule(0.3, 0.1, Isometry3::identity()).expect("capsule");
    let s = shape(LinkGeometry::Capsule {
        half_height: 0.2,
        radius: 0.04,
    });
    let d = 0.137;
    let along_x = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2);
    let got = hit(&cap, &s, &pose([0.05, d, 0.02], along_x));
    check(
        &got,
        0.14 - d,
        Vector3::y(),
        Point3::new(0.0, d - 0.04, 0.02),
    );
    // Moved out to d = 0.141: clear.
    assert_eq!(
        link_contact(&cap, &s, &pose([0.05, 0.141, 0.02], along_x)),
        Ok(None)
    );
}

/// A link capsule tilted by α about y over a box's top face (z = 0.5): its lower axis end
/// `c − h·(sin α, 0, cos α)` is the closest point of the axis to the face, so the depth is
/// `r − (z_end − 0.5)`, the normal +z and the point that end moved down by r.
#[test]
fn capsule_against_a_box_obstacle() {
    let cube = EnvShape::cuboid(Vector3::repeat(0.5), Isometry3::identity()).expect("box");
    let (r, h, alpha): (f64, f64, f64) = (0.03, 0.1, 0.6);
    let s = shape(LinkGeometry::Capsule {
        half_height: h,
        radius: r,
    });
    let depth = 0.0025;
    let axis = Vector3::new(alpha.sin(), 0.0, alpha.cos());
    let c = [0.1, -0.2, 0.5 + h * alpha.cos() + r - depth];
    let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), alpha);
    let got = hit(&cube, &s, &pose(c, rot));
    let end = Vector3::from(c) - axis * h;
    check_within(
        &got,
        TOL,
        TOL,
        depth,
        Vector3::z(),
        Point3::from(end - Vector3::z() * r),
    );
}

/// A link box under a capsule obstacle lying along y (r = 0.1, axis centre at z = 1) and
/// tilted by β about x so that its +y axis end is the lowest: the box's top face is closest to
/// that end, 4 mm into the capsule; normal −z, point the end's foot on the face.
#[test]
fn box_against_a_capsule_obstacle() {
    let (h, r, beta): (f64, f64, f64) = (0.3, 0.1, 0.2);
    // Axis along y, tilted so that its +y end goes down: direction (0, cos β, −sin β).
    let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2 - beta);
    let cap = EnvShape::capsule(
        h,
        r,
        Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.0), rot),
    )
    .expect("capsule");
    let dir = rot * Vector3::z();
    assert!((dir - Vector3::new(0.0, beta.cos(), -beta.sin())).amax() < 1e-15);
    let end = Vector3::new(0.0, 0.0, 1.0) + dir * h;
    // Link box (half extents 0.4) whose top face lies under that end, 4 mm into the capsule.
    let half = 0.4;
    let depth = 0.004;
    let top = end.z - r + depth;
    let c = [0.05, end.y - 0.1, top - half];
    let s = shape(LinkGeometry::Cuboid {
        half_extents: Vector3::repeat(half),
    });
    let got = hit(&cap, &s, &pose(c, UnitQuaternion::identity()));
    check_within(
        &got,
        TOL,
        TOL,
        depth,
        -Vector3::z(),
        Point3::new(end.x, end.y, top),
    );
}

/// A link cylinder lying along y (its top generator a line along y at z_c + ρ) under a
/// capsule obstacle along x at z = 1 (r = 0.1): closest points (0, 0, 1) and (0, 0, z_c + ρ),
/// depth `0.1 − (1 − z_c − ρ)`, normal −z.
#[test]
fn cylinder_against_a_capsule_obstacle() {
    let along_x = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2);
    let cap = EnvShape::capsule(
        0.3,
        0.1,
        Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.0), along_x),
    )
    .expect("capsule");
    let rho = 0.05;
    let s = shape(LinkGeometry::Cylinder {
        half_height: 0.2,
        radius: rho,
    });
    let depth = 0.003;
    let z_c = 1.0 - 0.1 - rho + depth;
    let along_y = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2);
    let got = hit(&cap, &s, &pose([0.0, 0.0, z_c], along_y));
    check_within(
        &got,
        GJK_TOL,
        CURVED_POINT_TOL,
        depth,
        -Vector3::z(),
        Point3::new(0.0, 0.0, z_c + rho),
    );
}

/// A tilted link box on a box obstacle's top face (z = 0.5): its lowest vertex (enumerated)
/// is the point, 4 mm below the face, normal +z.
#[test]
fn box_on_a_box_obstacle() {
    let cube = EnvShape::cuboid(Vector3::repeat(0.5), Isometry3::identity()).expect("box");
    let h = Vector3::new(0.1, 0.05, 0.08);
    let rot = UnitQuaternion::from_euler_angles(0.3, 0.2, 0.1);
    let mut lowest = Vector3::zeros();
    for k in 0..8 {
        let sign = |b: usize| if k & (1 << b) == 0 { -1.0 } else { 1.0 };
        let v = rot * Vector3::new(sign(0) * h.x, sign(1) * h.y, sign(2) * h.z);
        if v.z < lowest.z {
            lowest = v;
        }
    }
    let c = [0.1, 0.2, 0.5 - lowest.z - 0.004];
    let s = shape(LinkGeometry::Cuboid { half_extents: h });
    let got = hit(&cube, &s, &pose(c, rot));
    let expected = Point3::new(c[0] + lowest.x, c[1] + lowest.y, c[2] + lowest.z);
    check(&got, 0.004, Vector3::z(), expected);
}

/// Capsule against a rotated box obstacle at random poses: the depth from the cores' closest
/// points equals `r − dist(axis, box)` with the distance minimised along the axis by golden
/// section over the exact point–box distance (convex in the axis parameter), to GJK_TOL.
#[test]
fn capsule_box_depth_matches_a_direct_minimisation() {
    let rot = UnitQuaternion::from_euler_angles(0.4, -0.3, 0.9);
    let centre = Vector3::new(0.2, -0.1, 0.3);
    let half = Vector3::new(0.3, 0.2, 0.15);
    let cube = EnvShape::cuboid(half, Isometry3::from_parts(Translation3::from(centre), rot))
        .expect("box");
    let (r, h) = (0.06, 0.12);
    let s = shape(LinkGeometry::Capsule {
        half_height: h,
        radius: r,
    });
    let point_box_distance = |p: Vector3<f64>| {
        let local = rot.inverse() * (p - centre);
        let outside = Vector3::new(
            (local.x.abs() - half.x).max(0.0),
            (local.y.abs() - half.y).max(0.0),
            (local.z.abs() - half.z).max(0.0),
        );
        outside.norm()
    };
    let mut uniform = uniform_from(0x9E37_79B9_7F4A_7C15);
    let mut contacts = 0;
    for _ in 0..400 {
        let q =
            UnitQuaternion::from_euler_angles(6.0 * uniform(), 6.0 * uniform(), 6.0 * uniform());
        // Around the box at 0–8 cm from its surface along a random direction.
        let dir = Vector3::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalize();
        let c = centre
            + rot
                * Vector3::new(
                    dir.x * (half.x + 0.16 * uniform()),
                    dir.y * (half.y + 0.16 * uniform()),
                    dir.z * (half.z + 0.16 * uniform()),
                );
        let axis = q * Vector3::z();
        let at = |t: f64| c + axis * t;
        let (mut lo, mut hi) = (-h, h);
        let g = (5f64.sqrt() - 1.0) / 2.0;
        for _ in 0..200 {
            let (a, b) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if point_box_distance(at(a)) < point_box_distance(at(b)) {
                hi = b;
            } else {
                lo = a;
            }
        }
        let dist = point_box_distance(at(0.5 * (lo + hi)));
        if dist < 1e-6 {
            continue; // the axis touches the box: the cores overlap, not this test's case
        }
        let got = link_contact(&cube, &s, &pose([c.x, c.y, c.z], q)).expect("supported");
        match got {
            Some(contact) => {
                contacts += 1;
                assert!(
                    (contact.depth - (r - dist)).abs() <= GJK_TOL,
                    "depth {} vs {}",
                    contact.depth,
                    r - dist
                );
                // The point lies on the box's surface moved by −depth along the normal.
                let on_box = contact.point.coords + contact.normal.into_inner() * contact.depth;
                assert!(point_box_distance(on_box) <= GJK_TOL);
            }
            None => assert!(dist >= r - GJK_TOL, "missed a contact {dist} < {r}"),
        }
    }
    assert!(contacts > 50, "only {contacts} contacts");
}

/// A capsule obstacle whose axis passes through a link box is more than a radius deep:
/// refused with a clear error, not a guessed normal.
#[test]
fn overlapping_cores_are_an_error() {
    let cap = EnvShape::capsule(0.3, 0.1, Isometry3::identity()).expect("capsule");
    let s = shape(LinkGeometry::Cuboid {
        half_extents: Vector3::repeat(0.05),
    });
    let got = link_contact(&cap, &s, &pose([0.0, 0.0, 0.1], UnitQuaternion::identity()));
    assert_eq!(got, Err(ContactError::CoresOverlap));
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

/// The depth's gradient is the contact's normal and point, which is what makes the applied
/// force conservative (virtual work): moving the link rigidly by a small translation δ or
/// rotation θ about its centre changes the depth by −n·(δ + θ × (p − c)). Central differences
/// with h = 1e-6 on random penetrating poses of the pairs without a curved core (box cores are
/// polytopes, where GJK and SAT are exact up to rounding); tolerance 1e-7 on a unit rate
/// (h² truncation ≈ 1e-12/curvature radius, rounding ≈ 1e-16/h).
#[test]
fn the_depth_gradient_is_the_normal_at_the_point() {
    let tilt = UnitQuaternion::from_euler_angles(0.2, -0.4, 0.3);
    let obstacles = [
        EnvShape::cuboid(
            Vector3::new(0.3, 0.2, 0.15),
            Isometry3::from_parts(Translation3::new(0.1, 0.0, 0.0), tilt),
        )
        .expect("box"),
        EnvShape::capsule(
            0.25,
            0.08,
            Isometry3::from_parts(Translation3::new(0.1, 0.0, 0.0), tilt),
        )
        .expect("capsule"),
    ];
    let links = [
        shape(LinkGeometry::Cuboid {
            half_extents: Vector3::new(0.06, 0.05, 0.04),
        }),
        shape(LinkGeometry::Capsule {
            half_height: 0.07,
            radius: 0.03,
        }),
    ];
    let mut uniform = uniform_from(0x2545_F491_4F6C_DD1D);
    let h = 1e-6;
    let mut checked = 0;
    for env in &obstacles {
        for s in &links {
            for _ in 0..300 {
                let q = UnitQuaternion::from_euler_angles(
                    6.0 * uniform(),
                    6.0 * uniform(),
                    6.0 * uniform(),
                );
                let c = Vector3::new(
                    0.1 + 0.8 * (uniform() - 0.5),
                    0.6 * (uniform() - 0.5),
                    0.5 * (uniform() - 0.5),
                );
                let at = |dc: Vector3<f64>, rot: UnitQuaternion<f64>| {
                    let p = Isometry3::from_parts(Translation3::from(c + dc), rot * q);
                    match link_contact(env, s, &p) {
                        Ok(Some(k)) => Some(k),
                        _ => None,
                    }
                };
                let Some(k) = at(Vector3::zeros(), UnitQuaternion::identity()) else {
                    continue;
                };
                if k.depth < 1e-4 {
                    continue; // too close to losing the contact within ±h
                }
                let arm = k.point.coords - c;
                let mut ok = true;
                let mut rates = [(0.0, 0.0); 6];
                for axis in 0..6 {
                    let mut e = Vector3::zeros();
                    e[axis % 3] = 1.0;
                    let (plus, minus, expected) = if axis < 3 {
                        (
                            at(e * h, UnitQuaternion::identity()),
                            at(-e * h, UnitQuaternion::identity()),
                            -k.normal.dot(&e),
                        )
                    } else {
                        let r = |a: f64| UnitQuaternion::from_scaled_axis(e * a);
                        (
                            at(Vector3::zeros(), r(h)),
                            at(Vector3::zeros(), r(-h)),
                            -k.normal.dot(&e.cross(&arm)),
                        )
                    };
                    let (Some(p), Some(m)) = (plus, minus) else {
                        ok = false;
                        break;
                    };
                    rates[axis] = ((p.depth - m.depth) / (2.0 * h), expected);
                }
                if !ok {
                    continue;
                }
                // A support vertex or the least-penetration axis switching within ±h would be a
                // kink and fail here; none of these random poses lands on one.
                checked += 1;
                for (axis, (fd, expected)) in rates.iter().enumerate() {
                    assert!(
                        (fd - expected).abs() <= 1e-7,
                        "{:?} vs {:?}, axis {axis}: finite difference {fd} vs −n·v {expected} (depth {})",
                        env.geometry(),
                        s.geometry(),
                        k.depth
                    );
                }
            }
        }
    }
    assert!(checked >= 100, "only {checked} poses checked");
}
