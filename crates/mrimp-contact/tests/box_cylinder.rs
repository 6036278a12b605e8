//! A link cylinder against a box obstacle (GJK, then EPA on the curved pair): hand-computed
//! depth, normal and point for the four kinds of contact (side line on a face, cap on a face,
//! rim point on a face, a box edge into the side), and on random shallow overlaps the depth
//! against the support-function definition of the penetration depth:
//! `depth = min over unit n of o(n)`, `o(n) = h_box(n) + h_cyl(−n)`, the overlap of the two
//! shapes along n.
//!
//! Tolerances: EPA refines a polytope inside the Minkowski difference and stops at 100
//! iterations or when a new support point no longer moves the closest face by 100 ε; on a
//! flat contact it is exact to rounding, on the curved side it approximates the circle by the
//! polytope's faces. `FLAT_TOL` = 1e-12 m for the contacts whose deepest feature is flat
//! (line, cap), `CURVED_TOL` = 1e-9 m (depth) for the others: at the arms' K_e = 2000 N/m
//! that is 2 µN.

use mrimp_contact::{link_contact, EnvShape, LinkContact, LinkGeometry, LinkShape};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};

const FLAT_TOL: f64 = 1e-12;
const CURVED_TOL: f64 = 1e-9;
const HALF: f64 = 0.5;
const RADIUS: f64 = 0.05;
const HALF_HEIGHT: f64 = 0.2;

fn cube() -> EnvShape {
    EnvShape::cuboid(Vector3::repeat(HALF), Isometry3::identity()).expect("box")
}

fn cylinder() -> LinkShape {
    LinkShape::new(
        LinkGeometry::Cylinder {
            half_height: HALF_HEIGHT,
            radius: RADIUS,
        },
        Isometry3::identity(),
    )
    .expect("cylinder")
}

fn at(c: Vector3<f64>, rot: UnitQuaternion<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(c), rot)
}

fn hit(p: &Isometry3<f64>) -> LinkContact {
    match link_contact(&cube(), &cylinder(), p) {
        Ok(Some(c)) => c,
        other => panic!("expected a contact, got {other:?}"),
    }
}

fn assert_close(what: &str, got: f64, expected: f64, tol: f64) {
    assert!(
        (got - expected).abs() <= tol,
        "{what}: {got} vs {expected} (tolerance {tol})"
    );
}

/// Lying on the top face (axis along x), 1 mm deep: the bottom generator is the deepest
/// feature, a segment; the point is on it. Depth and normal are those of a flat contact; the
/// point's y, across the generator, lies on the curved side (`CURVED_TOL`).
#[test]
fn side_line_on_a_face() {
    let d = 1e-3;
    let rot = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
    let c = Vector3::new(0.1, -0.05, HALF + RADIUS - d);
    let got = hit(&at(c, rot));
    assert_close("depth", got.depth, d, FLAT_TOL);
    assert!((got.normal.into_inner() - Vector3::z()).amax() <= FLAT_TOL);
    assert_close("point z", got.point.z, HALF - d, FLAT_TOL);
    assert_close("point y", got.point.y, c.y, CURVED_TOL);
    assert!((got.point.x - c.x).abs() <= HALF_HEIGHT + FLAT_TOL);
}

/// Standing on the top face, 2 mm deep: the bottom cap is the deepest feature.
#[test]
fn cap_on_a_face() {
    let d = 2e-3;
    let c = Vector3::new(-0.2, 0.15, HALF + HALF_HEIGHT - d);
    let got = hit(&at(c, UnitQuaternion::identity()));
    assert_close("depth", got.depth, d, FLAT_TOL);
    assert!((got.normal.into_inner() - Vector3::z()).amax() <= FLAT_TOL);
    assert_close("point z", got.point.z, HALF - d, FLAT_TOL);
    let radial = (got.point.coords - c).xy().norm();
    assert!(radial <= RADIUS + FLAT_TOL, "point off the cap: {radial}");
}

/// Tilted by α about x and 3 mm into the top face: the lowest rim point,
/// `c − h·axis + ρ·(0, −cos α, −sin α)`, is the deepest point (as for the floor in
/// link_pairs.rs).
#[test]
fn rim_point_on_a_face() {
    let (alpha, d) = (0.4_f64, 3e-3);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), alpha);
    let c = Vector3::new(
        0.1,
        0.0,
        HALF + HALF_HEIGHT * alpha.cos() + RADIUS * alpha.sin() - d,
    );
    let got = hit(&at(c, rot));
    let axis = Vector3::new(0.0, -alpha.sin(), alpha.cos());
    let lowest = c - axis * HALF_HEIGHT + Vector3::new(0.0, -alpha.cos(), -alpha.sin()) * RADIUS;
    assert_close("depth", got.depth, d, CURVED_TOL);
    assert!((got.normal.into_inner() - Vector3::z()).amax() <= CURVED_TOL);
    assert!(
        (got.point.coords - lowest).amax() <= 1e-6,
        "point {} vs the lowest rim point {lowest}",
        got.point
    );
}

/// Along y over the box's edge x = z = ½, its axis ρ − d from the edge line on the diagonal:
/// the edge is d into the curved side, along (1, 0, 1)/√2 (pushing the cylinder straight up
/// or sideways would take √(ρ² − (ρ − d)²/2) − (ρ − d)/√2 ≈ 1.4 d).
#[test]
fn box_edge_into_the_side() {
    let d = 1e-3;
    let rot = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2);
    let off = (RADIUS - d) / std::f64::consts::SQRT_2;
    let c = Vector3::new(HALF + off, 0.05, HALF + off);
    let got = hit(&at(c, rot));
    let n = Vector3::new(1.0, 0.0, 1.0) / std::f64::consts::SQRT_2;
    assert_close("depth", got.depth, d, CURVED_TOL);
    assert!(
        (got.normal.into_inner() - n).amax() <= 1e-6,
        "normal {}",
        got.normal.into_inner()
    );
    // the cylinder's deepest point: on its surface, d past the edge along −n
    let expected = Vector3::new(HALF, 0.0, HALF) - d * n;
    assert!((got.point.x - expected.x).abs() <= 1e-6 && (got.point.z - expected.z).abs() <= 1e-6);
    assert!((got.point.y - c.y).abs() <= HALF_HEIGHT + 1e-9);
}

/// Separated shapes and exactly touching ones report no contact.
#[test]
fn apart_or_touching_is_no_contact() {
    let c = Vector3::new(0.0, 0.0, HALF + HALF_HEIGHT + 1e-6);
    assert_eq!(
        link_contact(&cube(), &cylinder(), &at(c, UnitQuaternion::identity())),
        Ok(None)
    );
    let far = Vector3::new(2.0, 0.0, 0.0);
    assert_eq!(
        link_contact(&cube(), &cylinder(), &at(far, UnitQuaternion::identity())),
        Ok(None)
    );
}

/// Support functions of the two shapes (world frame).
fn overlap(n: &Vector3<f64>, axis: &Vector3<f64>, centre: &Vector3<f64>) -> f64 {
    let h_box = HALF * (n.x.abs() + n.y.abs() + n.z.abs());
    let along = n.dot(axis);
    let radial = (n - along * axis).norm();
    // h_cyl(−n) = −n·c + h|n·a| + ρ‖n − (n·a)a‖
    let h_cyl_minus = -n.dot(centre) + HALF_HEIGHT * along.abs() + RADIUS * radial;
    h_box + h_cyl_minus
}

/// On 300 random poses that overlap by up to 5 mm: the overlap along the reported normal is
/// the reported depth, and no direction overlaps less (40 000 directions per pose, then a
/// local refinement around the best of them). The depth is thus within the tolerance of the
/// minimum of o(n), the definition of the penetration depth.
#[test]
fn depth_is_the_least_overlap_on_random_poses() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let unit = |rng: &mut rand_chacha::ChaCha8Rng| loop {
        let v = Vector3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let len = v.norm();
        if len > 1e-3 && len <= 1.0 {
            return v / len;
        }
    };
    let directions: Vec<Vector3<f64>> = (0..40_000).map(|_| unit(&mut rng)).collect();
    let mut tested = 0;
    while tested < 300 {
        let rot = UnitQuaternion::from_scaled_axis(unit(&mut rng) * rng.random_range(0.0..3.1));
        let axis = rot * Vector3::z();
        // a centre near the box's surface: a random surface direction, then a random offset
        let dir = unit(&mut rng);
        let centre = dir * rng.random_range(0.45..0.9);
        let p = at(centre, rot);
        let Ok(Some(c)) = link_contact(&cube(), &cylinder(), &p) else {
            continue;
        };
        if c.depth > 5e-3 {
            continue;
        }
        tested += 1;
        let n = c.normal.into_inner();
        let along_normal = overlap(&n, &axis, &centre);
        assert_close(
            "overlap along the normal",
            along_normal,
            c.depth,
            CURVED_TOL,
        );
        let mut best = directions
            .iter()
            .map(|m| (overlap(m, &axis, &centre), *m))
            .fold(
                (f64::INFINITY, Vector3::z()),
                |a, b| if b.0 < a.0 { b } else { a },
            );
        best = best.min_by_key_refined(&axis, &centre);
        assert!(
            best.0 >= c.depth - CURVED_TOL,
            "direction {} overlaps {} < depth {} (pose {p})",
            best.1,
            best.0,
            c.depth
        );
    }
}

trait Refine {
    fn min_by_key_refined(self, axis: &Vector3<f64>, centre: &Vector3<f64>) -> Self;
}

/// Pattern search on the sphere around the best sampled direction: steps halve from 1e-2 rad
/// to 1e-12 rad.
impl Refine for (f64, Vector3<f64>) {
    fn min_by_key_refined(self, axis: &Vector3<f64>, centre: &Vector3<f64>) -> Self {
        let (mut value, mut n) = self;
        let mut step = 1e-2;
        while step > 1e-12 {
            let (u, v) = {
                let t = if n.x.abs() < 0.9 {
                    Vector3::x()
                } else {
                    Vector3::y()
                };
                let u = n.cross(&t).normalize();
                (u, n.cross(&u))
            };
            let mut improved = false;
            for (a, b) in [(1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0)] {
                let m = (n + step * (a * u + b * v)).normalize();
                let o = overlap(&m, axis, centre);
                if o < value {
                    (value, n, improved) = (o, m, true);
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
        (value, n)
    }
}
