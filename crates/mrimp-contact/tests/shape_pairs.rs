//! Hand-computed contacts for every tool/environment shape pair.
//!
//! Tolerances (absolute, SI): `EXACT` = 1e-15 m for results that are one or
//! two roundings of coordinates of size ~1 (ulp(1) ≈ 2.2e-16); `ROTATED` =
//! 1e-14 m where a quaternion rotation is involved (≈ 20 roundings). Normals
//! are compared component-wise with the same tolerances, except where a
//! normal is the direction of a ~1 cm offset between coordinates of ~1 m:
//! the inputs themselves carry ulp(1) ≈ 2.2e-16 m of rounding, so the
//! direction is only defined to ≈ 2.2e-16/0.01 ≈ 2e-14 and `OFFSET_NORMAL`
//! = 1e-13 is used. Forces are compared relatively at 1e-12.

use approx::assert_relative_eq;
use mrimp_contact::{contact, paper, Contact, ContactError, ContactLaw, EnvShape, ToolShape};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use std::f64::consts::FRAC_PI_2;

const EXACT: f64 = 1e-15;
const ROTATED: f64 = 1e-14;
const OFFSET_NORMAL: f64 = 1e-13;

fn at(x: f64, y: f64, z: f64) -> Isometry3<f64> {
    Isometry3::translation(x, y, z)
}

fn still() -> Vector3<f64> {
    Vector3::zeros()
}

fn hit(env: &EnvShape, tool: &ToolShape, pose: &Isometry3<f64>, v: &Vector3<f64>) -> Contact {
    match contact(env, tool, pose, v) {
        Ok(Some(c)) => c,
        other => panic!("expected a contact, got {other:?}"),
    }
}

fn miss(env: &EnvShape, tool: &ToolShape, pose: &Isometry3<f64>) {
    match contact(env, tool, pose, &still()) {
        Ok(None) => {}
        other => panic!("expected no contact, got {other:?}"),
    }
}

fn ball_tool(r: f64) -> ToolShape {
    ToolShape::ball(r, Isometry3::identity()).expect("valid tool ball")
}

fn assert_vec(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) {
    assert!((a - b).amax() <= tol, "{a:?} vs {b:?} (tol {tol:e})");
}

fn assert_point(a: &Point3<f64>, b: &Point3<f64>, tol: f64) {
    assert_vec(&a.coords, &b.coords, tol);
}

// ---------------------------------------------------------------- half-space

/// Point tool 1 mm inside the paper's wall (x_e = 1.29 m, normal −x):
/// depth 1e-3 m, normal exactly −x, point = tool point, force −100 N along x.
#[test]
fn point_in_paper_wall() {
    let wall = paper::wall();
    let v = Vector3::new(0.02, -0.3, 0.0);
    let c = hit(&wall, &ToolShape::point(), &at(1.291, 1.259, 0.0), &v);
    assert!((c.depth - 1.0e-3).abs() <= EXACT, "depth {}", c.depth);
    assert_eq!(c.normal.into_inner(), -Vector3::x());
    assert_point(&c.point, &Point3::new(1.291, 1.259, 0.0), EXACT);
    assert_point(&c.surface_point(), &Point3::new(1.29, 1.259, 0.0), EXACT);
    // Moving into the wall at 2 cm/s: normal velocity −0.02, rate +0.02.
    assert_eq!(c.normal_velocity, -0.02);
    assert_eq!(c.penetration_rate(), 0.02);
    let f = paper::law().force(&c);
    assert_relative_eq!(
        f.force,
        Vector3::new(-100.0, 0.0, 0.0),
        max_relative = 1e-12
    );
}

/// Just outside the wall (1 nm short), and exactly on it (touching), there
/// is no contact.
#[test]
fn point_just_outside_paper_wall() {
    let wall = paper::wall();
    miss(&wall, &ToolShape::point(), &at(1.29 - 1e-9, 0.0, 0.0));
    miss(&wall, &ToolShape::point(), &at(1.29, 0.3, -0.2));
    miss(&wall, &ToolShape::point(), &at(-0.059, 1.259, 0.0));
}

/// Depth near x_e = 1.29 m is resolved far below 1e-12 m: for penetrations
/// of 1e-12 m and 1e-13..1e-12 m in steps, |depth − intended| ≤ 1e-15 m,
/// and depth is bit-for-bit `x − 1.29` (one exact Sterbenz subtraction).
#[test]
fn depth_near_paper_wall_resolves_below_1e_12() {
    let wall = paper::wall();
    let law = paper::law();
    for k in 1..=10 {
        let intended = k as f64 * 1.0e-13;
        let x = 1.29 + intended;
        let c = hit(&wall, &ToolShape::point(), &at(x, 0.5, 0.0), &still());
        assert!(
            (c.depth - intended).abs() <= EXACT,
            "k = {k}: depth {:e} vs {intended:e}",
            c.depth
        );
        assert_eq!(c.depth, x - 1.29);
        // 1e5 N/m · k·1e-13 m = k·1e-8 N.
        let f = law.force(&c);
        assert!((f.force.x + 1.0e5 * intended).abs() <= 1.0e5 * EXACT);
    }
    // Depths differing by 1e-13 m are distinguished and ordered.
    let d = |x: f64| hit(&wall, &ToolShape::point(), &at(x, 0.0, 0.0), &still()).depth;
    assert!(d(1.29 + 2e-13) > d(1.29 + 1e-13));
}

/// Ball tool r = 1 cm centred at x = 1.285: penetration 1.285 + 0.01 − 1.29
/// = 5 mm; the deepest point is the ball's +x pole (1.295, …).
#[test]
fn small_ball_in_paper_wall() {
    let wall = paper::wall();
    let c = hit(&wall, &ball_tool(0.01), &at(1.285, 1.0, 0.2), &still());
    assert!((c.depth - 5.0e-3).abs() <= EXACT, "depth {}", c.depth);
    assert_eq!(c.normal.into_inner(), -Vector3::x());
    assert_point(&c.point, &Point3::new(1.295, 1.0, 0.2), EXACT);
    assert_point(&c.surface_point(), &Point3::new(1.29, 1.0, 0.2), EXACT);
    let f = paper::law().force(&c);
    assert_relative_eq!(f.force.x, -500.0, max_relative = 1e-12);
    // The ball's near side 0.1 mm short of the wall: no contact.
    miss(&wall, &ball_tool(0.01), &at(1.2799, 1.0, 0.2));
    // Ball at 1.28 + 1e-12: penetration 1e-12 ± 1e-15 m.
    let c = hit(
        &wall,
        &ball_tool(0.01),
        &at(1.28 + 1e-12, 0.0, 0.0),
        &still(),
    );
    assert!((c.depth - 1e-12).abs() <= EXACT, "depth {:e}", c.depth);
}

/// Ball on a tool-frame offset: frame at (1.2, 0, 0) rotated +90° about y
/// (local z → world +x), ball r = 2 cm at local z = 0.08: centre x = 1.28,
/// penetration 1.28 + 0.02 − 1.29 = 1 cm.
#[test]
fn offset_ball_tool_in_paper_wall() {
    let tool = ToolShape::ball(0.02, at(0.0, 0.0, 0.08)).expect("valid");
    let frame = Isometry3::from_parts(
        Translation3::new(1.2, 0.0, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
    );
    let c = hit(&paper::wall(), &tool, &frame, &still());
    assert!((c.depth - 0.01).abs() <= ROTATED, "depth {}", c.depth);
    assert_point(&c.point, &Point3::new(1.30, 0.0, 0.0), ROTATED);
}

/// Tilted wall through the origin with outward normal (0, 1, 1)/√2: the
/// point (0.3, −0.1, −0.1) has signed distance −0.2/√2, depth 0.2/√2 =
/// 0.14142135623730950 m.
#[test]
fn point_in_tilted_half_space() {
    let wall = EnvShape::half_space(Point3::origin(), Vector3::new(0.0, 1.0, 1.0)).expect("valid");
    let n = Vector3::new(0.0, 1.0, 1.0) / 2f64.sqrt();
    let v = Vector3::new(0.0, 1.0, 0.0);
    let c = hit(&wall, &ToolShape::point(), &at(0.3, -0.1, -0.1), &v);
    assert!((c.depth - 0.2 / 2f64.sqrt()).abs() <= EXACT);
    assert_vec(&c.normal, &n, EXACT);
    // Separating at 1/√2 m/s along the normal.
    assert!((c.normal_velocity - 1.0 / 2f64.sqrt()).abs() <= EXACT);
    miss(&wall, &ToolShape::point(), &at(0.3, 0.1, -0.1 + 1e-9));
}

/// Separating fast from the wall with damping: the contact is still
/// reported (the tool is inside) but the force is exactly zero.
#[test]
fn never_pulls_when_separating_fast() {
    let law = ContactLaw::new(1.0e5, 500.0).expect("valid");
    // depth 1 mm, leaving at 1 m/s: 100 N − 500 N < 0 → 0.
    let v = Vector3::new(-1.0, 0.0, 0.0);
    let c = hit(
        &paper::wall(),
        &ToolShape::point(),
        &at(1.291, 0.0, 0.0),
        &v,
    );
    assert_eq!(c.normal_velocity, 1.0);
    assert_eq!(law.force(&c).force, Vector3::zeros());
    // Entering at 1 m/s: 100 N + 500 N = 600 N along −x.
    let c = hit(
        &paper::wall(),
        &ToolShape::point(),
        &at(1.291, 0.0, 0.0),
        &-v,
    );
    assert_relative_eq!(law.force(&c).force.x, -600.0, max_relative = 1e-12);
}

// ---------------------------------------------------------------------- box

/// Box with half extents (0.2, 0.1, 0.05) centred at (1, 0.5, 0.3).
fn test_box() -> EnvShape {
    EnvShape::cuboid(Vector3::new(0.2, 0.1, 0.05), at(1.0, 0.5, 0.3)).expect("valid box")
}

/// Face region: ball r = 2 cm, centre 1.5 cm beyond the +x face:
/// depth 5 mm, normal +x, deepest point centre − 0.02·x.
#[test]
fn ball_on_box_face() {
    let v = Vector3::new(-0.1, 0.4, 0.0);
    let c = hit(&test_box(), &ball_tool(0.02), &at(1.215, 0.53, 0.3), &v);
    assert!((c.depth - 0.005).abs() <= EXACT, "depth {}", c.depth);
    assert_vec(&c.normal, &Vector3::x(), EXACT);
    assert_point(&c.point, &Point3::new(1.195, 0.53, 0.3), EXACT);
    assert_point(&c.surface_point(), &Point3::new(1.2, 0.53, 0.3), EXACT);
    assert!((c.normal_velocity + 0.1).abs() <= EXACT);
    let f = ContactLaw::spring(2.0e4).expect("valid").force(&c);
    assert_relative_eq!(f.force, Vector3::new(100.0, 0.0, 0.0), max_relative = 1e-12);
}

/// Edge region (+x, +y edge): ball r = 2 cm, centre offset (9, 12, 0) mm
/// from the edge: distance 15 mm, depth 5 mm, normal (0.6, 0.8, 0).
#[test]
fn ball_on_box_edge() {
    let c = hit(
        &test_box(),
        &ball_tool(0.02),
        &at(1.209, 0.612, 0.31),
        &still(),
    );
    assert!((c.depth - 0.005).abs() <= EXACT, "depth {}", c.depth);
    assert_vec(&c.normal, &Vector3::new(0.6, 0.8, 0.0), OFFSET_NORMAL);
    assert_point(&c.surface_point(), &Point3::new(1.2, 0.6, 0.31), EXACT);
    // 20.1 mm from the edge: no contact.
    miss(
        &test_box(),
        &ball_tool(0.02),
        &at(1.2 + 0.01206, 0.6 + 0.01608, 0.31),
    );
}

/// Corner region (+x, +y, +z corner (1.2, 0.6, 0.35)): centre offset
/// (4, 12, 3) mm, distance 13 mm, depth 7 mm, normal (4, 12, 3)/13.
#[test]
fn ball_on_box_corner() {
    let c = hit(
        &test_box(),
        &ball_tool(0.02),
        &at(1.204, 0.612, 0.353),
        &still(),
    );
    assert!((c.depth - 0.007).abs() <= EXACT, "depth {}", c.depth);
    assert_vec(
        &c.normal,
        &(Vector3::new(4.0, 12.0, 3.0) / 13.0),
        OFFSET_NORMAL,
    );
    assert_point(&c.surface_point(), &Point3::new(1.2, 0.6, 0.35), EXACT);
    // 20.1 mm from the corner along the same direction: no contact.
    let out = Vector3::new(4.0, 12.0, 3.0) / 13.0 * 0.0201;
    miss(
        &test_box(),
        &ball_tool(0.02),
        &at(1.2 + out.x, 0.6 + out.y, 0.35 + out.z),
    );
}

/// Point tool inside the box, 1 cm below the +z face and farther from all
/// others: depth 1 cm, normal +z (the nearest face), point = tool point.
#[test]
fn point_inside_box_uses_nearest_face() {
    let c = hit(
        &test_box(),
        &ToolShape::point(),
        &at(1.05, 0.52, 0.34),
        &still(),
    );
    assert!((c.depth - 0.01).abs() <= EXACT, "depth {}", c.depth);
    assert_vec(&c.normal, &Vector3::z(), EXACT);
    assert_point(&c.point, &Point3::new(1.05, 0.52, 0.34), EXACT);
    miss(
        &test_box(),
        &ToolShape::point(),
        &at(1.05, 0.52, 0.35 + 1e-12),
    );
}

/// Ball tool whose centre lies exactly on the +y face: depth = r, normal
/// +y (parry's feature normal, not the undefined projection direction).
#[test]
fn ball_centred_on_box_face() {
    let c = hit(&test_box(), &ball_tool(0.02), &at(1.1, 0.6, 0.3), &still());
    assert!((c.depth - 0.02).abs() <= EXACT);
    assert_vec(&c.normal, &Vector3::y(), EXACT);
}

/// Ball-tool centre exactly on an edge or a corner of a box at the origin
/// (exact coordinates): depth = r, and the normal is the face normal of the
/// lowest axis meeting there (+x), a valid member of the normal cone.
#[test]
fn ball_centred_on_box_edge_or_corner() {
    let bx =
        EnvShape::cuboid(Vector3::new(0.25, 0.125, 0.5), Isometry3::identity()).expect("valid");
    for (y, z) in [(0.125, 0.0), (0.125, 0.5), (-0.125, -0.5)] {
        let c = hit(&bx, &ball_tool(0.02), &at(0.25, y, z), &still());
        assert!((c.depth - 0.02).abs() <= EXACT);
        assert_vec(&c.normal, &Vector3::x(), EXACT);
    }
    // Equidistant inside (exactly 1/16 m below both the +y and +z faces,
    // binary-exact coordinates so the tie is exact): +y.
    let c = hit(&bx, &ToolShape::point(), &at(0.0, 0.0625, 0.4375), &still());
    assert_eq!(c.depth, 0.0625);
    assert_vec(&c.normal, &Vector3::y(), EXACT);
}

/// Box rotated +90° about z (local x → world y): a point 1 cm inside the
/// local +x face, i.e. at world y = 0.5 + 0.19, has depth 1 cm, normal +y.
#[test]
fn point_inside_rotated_box() {
    let pose = Isometry3::from_parts(
        Translation3::new(1.0, 0.5, 0.3),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), FRAC_PI_2),
    );
    let bx = EnvShape::cuboid(Vector3::new(0.2, 0.1, 0.05), pose).expect("valid box");
    let c = hit(&bx, &ToolShape::point(), &at(1.0, 0.69, 0.3), &still());
    assert!((c.depth - 0.01).abs() <= ROTATED, "depth {}", c.depth);
    assert_vec(&c.normal, &Vector3::y(), ROTATED);
    // World x extent is ±0.1 after the rotation: x = 1.1 + 1e-9 is outside.
    miss(&bx, &ToolShape::point(), &at(1.1 + 1e-9, 0.5, 0.3));
}

// --------------------------------------------------------------------- ball

fn test_ball() -> EnvShape {
    EnvShape::ball(0.3, Point3::new(0.5, -0.2, 1.0)).expect("valid ball")
}

fn along_u(s: f64) -> Isometry3<f64> {
    let u = Vector3::new(2.0, 3.0, 6.0) / 7.0;
    at(0.5 + s * u.x, -0.2 + s * u.y, 1.0 + s * u.z)
}

/// Environment ball R = 0.3 at (0.5, −0.2, 1); tool ball r = 5 cm at
/// distance 0.33 along u = (2, 3, 6)/7: depth 0.35 − 0.33 = 2 cm, normal u,
/// deepest point C + 0.28·u.
#[test]
fn ball_on_ball() {
    let u = Vector3::new(2.0, 3.0, 6.0) / 7.0;
    let v = Vector3::new(1.0, 1.0, 1.0);
    let c = hit(&test_ball(), &ball_tool(0.05), &along_u(0.33), &v);
    assert!((c.depth - 0.02).abs() <= EXACT, "depth {}", c.depth);
    assert_vec(&c.normal, &u, EXACT);
    assert_point(&c.point, &(Point3::new(0.5, -0.2, 1.0) + u * 0.28), EXACT);
    assert!((c.normal_velocity - 11.0 / 7.0).abs() <= EXACT);
    miss(&test_ball(), &ball_tool(0.05), &along_u(0.3501));
}

/// Point tool 5 cm inside the ball surface: depth 5 cm, normal u.
#[test]
fn point_in_ball() {
    let u = Vector3::new(2.0, 3.0, 6.0) / 7.0;
    let c = hit(&test_ball(), &ToolShape::point(), &along_u(0.25), &still());
    assert!((c.depth - 0.05).abs() <= EXACT, "depth {}", c.depth);
    assert_vec(&c.normal, &u, EXACT);
    assert_point(&c.point, &along_u(0.25).translation.vector.into(), EXACT);
    miss(&test_ball(), &ToolShape::point(), &along_u(0.3 + 1e-9));
}

// ------------------------------------------------------------------ capsule

/// Capsule, half height 0.4, radius 0.1, centred at (0.2, 0.3, 0.5) and
/// rotated +90° about x, so its local z axis is world −y: the axis runs from
/// (0.2, 0.7, 0.5) (local −z) to (0.2, −0.1, 0.5) (local +z).
fn test_capsule() -> EnvShape {
    let pose = Isometry3::from_parts(
        Translation3::new(0.2, 0.3, 0.5),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
    );
    EnvShape::capsule(0.4, 0.1, pose).expect("valid capsule")
}

/// Cylindrical part: ball r = 2 cm, centre 0.11 m from the axis along +x:
/// depth 0.12 − 0.11 = 1 cm, normal +x, deepest point x = 0.29.
#[test]
fn ball_on_capsule_side() {
    let c = hit(
        &test_capsule(),
        &ball_tool(0.02),
        &at(0.31, 0.45, 0.5),
        &still(),
    );
    assert!((c.depth - 0.01).abs() <= ROTATED, "depth {}", c.depth);
    assert_vec(&c.normal, &Vector3::x(), ROTATED);
    assert_point(&c.point, &Point3::new(0.29, 0.45, 0.5), ROTATED);
    miss(&test_capsule(), &ball_tool(0.02), &at(0.3201, 0.45, 0.5));
}

/// Cap at the local +z end (0.2, −0.1, 0.5): ball r = 2 cm, centre 0.105 m
/// from the end along (0.6, −0.8, 0) (beyond the end, axially outward):
/// depth 0.12 − 0.105 = 1.5 cm, normal (0.6, −0.8, 0).
#[test]
fn ball_on_capsule_cap() {
    let n = Vector3::new(0.6, -0.8, 0.0);
    let p = Point3::new(0.2, -0.1, 0.5) + n * 0.105;
    let c = hit(
        &test_capsule(),
        &ball_tool(0.02),
        &at(p.x, p.y, p.z),
        &still(),
    );
    assert!((c.depth - 0.015).abs() <= ROTATED, "depth {}", c.depth);
    assert_vec(&c.normal, &n, ROTATED);
    let q = Point3::new(0.2, -0.1, 0.5) + n * 0.1201;
    miss(&test_capsule(), &ball_tool(0.02), &at(q.x, q.y, q.z));
}

/// Point tool 3 cm inside the cylindrical surface (7 cm from the axis
/// along −z): depth 3 cm, normal −z.
#[test]
fn point_in_capsule() {
    let c = hit(
        &test_capsule(),
        &ToolShape::point(),
        &at(0.2, 0.0, 0.43),
        &still(),
    );
    assert!((c.depth - 0.03).abs() <= ROTATED, "depth {}", c.depth);
    assert_vec(&c.normal, &-Vector3::z(), ROTATED);
    miss(
        &test_capsule(),
        &ToolShape::point(),
        &at(0.2, 0.0, 0.4 - 1e-9),
    );
}

/// Ball tool centred exactly on the capsule's cylindrical surface (axis-
/// aligned capsule so the surface point is exact): depth = r, normal the
/// radial +x — the case where parry's own capsule routine falls back to the
/// direction from the capsule's centre.
#[test]
fn ball_centred_on_capsule_surface() {
    let capsule = EnvShape::capsule(0.5, 0.1, Isometry3::identity()).expect("valid");
    let c = hit(&capsule, &ball_tool(0.02), &at(0.1, 0.0, 0.3), &still());
    assert!((c.depth - 0.02).abs() <= EXACT);
    assert_vec(&c.normal, &Vector3::x(), EXACT);
}

/// Degenerate: point tool at the ball's centre (depth R, normal the ball's
/// local +x) and on the rotated capsule's axis (depth = radius, normal
/// perpendicular to the world-y axis even though rounding moves the tool
/// point ~1e-17 m off the axis in an arbitrary direction).
#[test]
fn point_at_centre_or_on_axis_has_full_depth() {
    let c = hit(&test_ball(), &ToolShape::point(), &along_u(0.0), &still());
    assert!((c.depth - 0.3).abs() <= EXACT);
    assert_vec(&c.normal, &Vector3::x(), EXACT);
    for y in [-0.05, 0.1, 0.3, 0.65] {
        let c = hit(
            &test_capsule(),
            &ToolShape::point(),
            &at(0.2, y, 0.5),
            &still(),
        );
        assert!((c.depth - 0.1).abs() <= ROTATED, "depth {}", c.depth);
        assert!(c.normal.y.abs() <= ROTATED, "normal {:?}", c.normal);
    }
    // Exactly on the axis of an unrotated capsule: local +x.
    let capsule = EnvShape::capsule(0.5, 0.1, at(1.0, 2.0, 3.0)).expect("valid");
    let c = hit(&capsule, &ToolShape::point(), &at(1.0, 2.0, 3.2), &still());
    assert!((c.depth - 0.1).abs() <= EXACT);
    assert_vec(&c.normal, &Vector3::x(), EXACT);
}

// ------------------------------------------------------------------- errors

/// NaN or ±∞ anywhere in the query input is an error, not a contact.
#[test]
fn error_on_nan_input() {
    let wall = paper::wall();
    let tool = ToolShape::point();
    let non_finite =
        |r: Result<Option<Contact>, ContactError>| matches!(r, Err(ContactError::NonFinite { .. }));
    assert!(non_finite(contact(
        &wall,
        &tool,
        &at(f64::NAN, 0.0, 0.0),
        &still()
    )));
    assert!(non_finite(contact(
        &wall,
        &tool,
        &at(1.3, 0.0, f64::INFINITY),
        &still()
    )));
    let v = Vector3::new(0.0, f64::NAN, 0.0);
    assert!(non_finite(contact(&wall, &tool, &at(1.3, 0.0, 0.0), &v)));
    // NaN in the rotation.
    let q = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
    let pose = Isometry3::from_parts(Translation3::new(1.3, 0.0, 0.0), q);
    assert!(non_finite(contact(&wall, &tool, &pose, &still())));
    // A non-unit rotation is rejected too.
    let q = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(1.1, 0.0, 0.0, 0.0));
    let pose = Isometry3::from_parts(Translation3::new(1.3, 0.0, 0.0), q);
    assert!(matches!(
        contact(&wall, &tool, &pose, &still()),
        Err(ContactError::NonUnitRotation { .. })
    ));
    // Every shape kind, with a NaN pose.
    for env in [test_box(), test_ball(), test_capsule()] {
        assert!(non_finite(contact(
            &env,
            &ball_tool(0.01),
            &at(f64::NAN, 0.0, 0.0),
            &still()
        )));
    }
}

/// Huge but finite poses overflow inside the geometry: reported as an
/// error, never as a NaN contact.
#[test]
fn overflowing_result_is_an_error_or_no_contact() {
    let r = contact(
        &test_ball(),
        &ball_tool(0.01),
        &at(1e308, 1e308, 1e308),
        &still(),
    );
    match r {
        Ok(None) | Err(ContactError::NonFinite { .. }) => {}
        other => panic!("unexpected {other:?}"),
    }
}
