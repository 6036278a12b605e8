//! Contact of pairs in which one shape is a capsule, or both are boxes, without parry's
//! GJK/EPA penetration solver (parry's dispatcher allocates a new EPA on every penetrating
//! query); and of a box obstacle against a link cylinder, the one pair that needs EPA, with its
//! buffers reused per thread ([`cuboid_cylinder`]).
//!
//! A capsule is its axis segment (the *core*) swept by its radius. For a pair with total radius
//! `R = r₁ + r₂ > 0` (box and cylinder cores have radius 0), the shapes penetrate exactly when
//! their cores are closer than `R`, and then
//!
//! - the normal is the unit vector from the environment core's closest point to the link
//!   core's closest point,
//! - the depth is `R − d`, `d` the distance between the cores,
//! - the link's deepest point is its core's closest point moved `r_link` against the normal.
//!
//! This is the exact penetration of the rounded shapes as long as the cores themselves stay
//! apart, i.e. for any depth below `R`. The closest points of two segments are closed-form;
//! for a segment against a box or a cylinder they come from parry's GJK distance query, which
//! keeps its simplex on the stack. A contact so deep that the cores overlap (more than a
//! radius, thousands of newtons at the paper's `K_e`) is reported as
//! [`ContactError::CoresOverlap`] instead of a guess.
//!
//! Two boxes go through parry's separating-axis routine `contact_cuboid_cuboid`, which is
//! closed-form and allocation-free (parry's own dispatcher does not route boxes to it).

use nalgebra::{Isometry3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query::closest_points::{
    closest_points_segment_segment, closest_points_support_map_support_map,
};
use parry3d_f64::query::contact::contact_cuboid_cuboid;
use parry3d_f64::query::ClosestPoints;
use parry3d_f64::shape::{Cuboid, Cylinder, Segment};

use crate::convert::{point_from_parry, pose_to_parry, unit_from_parry, vector_to_parry};
use crate::error::ContactError;
use crate::link::LinkContact;

/// The convex part of a shape that its radius sweeps (in the shape's local frame, which for
/// a cylinder is parry's: axis along local y).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Core {
    /// A capsule's axis segment, from `(0, 0, −h)` to `(0, 0, h)`.
    Segment(Segment),
    /// A box, centred.
    Cuboid(Cuboid),
    /// A cylinder, centred, axis along parry's local y.
    Cylinder(Cylinder),
}

impl Core {
    /// The axis segment of a capsule of half height `half_height` along local z.
    pub(crate) fn capsule_axis(half_height: f64) -> Self {
        Core::Segment(Segment::new(
            Vector::new(0.0, 0.0, -half_height),
            Vector::new(0.0, 0.0, half_height),
        ))
    }

    /// A box with these half extents.
    pub(crate) fn cuboid(half_extents: &Vector3<f64>) -> Self {
        Core::Cuboid(Cuboid::new(vector_to_parry(half_extents)))
    }

    /// A cylinder of parry's convention (axis along local y).
    pub(crate) fn cylinder_y(half_height: f64, radius: f64) -> Self {
        Core::Cylinder(Cylinder::new(half_height, radius))
    }
}

/// One side of a pair: its core, the core's world pose and the radius that sweeps it.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Rounded {
    pub(crate) core: Core,
    pub(crate) pose: Isometry3<f64>,
    pub(crate) radius: f64,
}

/// Cores closer than this (m) count as overlapping: their closest-point direction is no
/// longer defined to working precision.
const OVERLAP_DISTANCE: f64 = 1e-12;

/// Contact between the environment side `env` and the link side `link` of a pair with
/// `env.radius + link.radius > 0` (see the module's documentation).
pub(crate) fn rounded_contact(
    env: &Rounded,
    link: &Rounded,
) -> Result<Option<LinkContact>, ContactError> {
    let total = env.radius + link.radius;
    let env_pos = pose_to_parry(&env.pose);
    let link_pos = pose_to_parry(&link.pose);
    let pos12 = env_pos.inverse() * link_pos;
    // Closest points in each core's local frame, or None when farther apart than `total`.
    let closest = match (&env.core, &link.core) {
        (Core::Segment(a), Core::Segment(b)) => closest_points_segment_segment(&pos12, a, b, total),
        (Core::Segment(a), Core::Cuboid(b)) => closest_support(&pos12, a, b, total),
        (Core::Segment(a), Core::Cylinder(b)) => closest_support(&pos12, a, b, total),
        (Core::Cuboid(a), Core::Segment(b)) => closest_support(&pos12, a, b, total),
        (Core::Cylinder(a), Core::Segment(b)) => closest_support(&pos12, a, b, total),
        _ => return Err(ContactError::Unsupported),
    };
    let (p_env, p_link) = match closest {
        ClosestPoints::Disjoint => return Ok(None),
        ClosestPoints::Intersecting => return Err(ContactError::CoresOverlap),
        ClosestPoints::WithinMargin(a, b) => (env_pos * a, link_pos * b),
    };
    let between = point_from_parry(p_link) - point_from_parry(p_env);
    let distance = between.norm();
    if !distance.is_finite() {
        return Err(ContactError::NonFinite {
            what: "closest points of the shapes' cores",
        });
    }
    if distance >= total {
        return Ok(None);
    }
    if distance <= OVERLAP_DISTANCE {
        return Err(ContactError::CoresOverlap);
    }
    let normal = nalgebra::Unit::new_unchecked(between / distance);
    Ok(Some(LinkContact {
        point: point_from_parry(p_link) - link.radius * normal.into_inner(),
        normal,
        depth: total - distance,
    }))
}

fn closest_support<G1, G2>(pos12: &Pose, g1: &G1, g2: &G2, margin: f64) -> ClosestPoints
where
    G1: parry3d_f64::shape::SupportMap,
    G2: parry3d_f64::shape::SupportMap,
{
    closest_points_support_map_support_map(pos12, g1, g2, margin)
}

/// Contact between an environment box and a link box (parry's separating-axis routine): the
/// normal is the axis of least penetration, the point the link's support point along it.
pub(crate) fn cuboid_cuboid(
    env_half_extents: &Vector3<f64>,
    env_pose: &Isometry3<f64>,
    link_half_extents: &Vector3<f64>,
    link_pose: &Isometry3<f64>,
) -> Result<Option<LinkContact>, ContactError> {
    let env_pos = pose_to_parry(env_pose);
    let link_pos = pose_to_parry(link_pose);
    let pos12 = env_pos.inverse() * link_pos;
    let env_box = Cuboid::new(vector_to_parry(env_half_extents));
    let link_box = Cuboid::new(vector_to_parry(link_half_extents));
    let Some(c) = contact_cuboid_cuboid(&pos12, &env_box, &link_box, 0.0) else {
        return Ok(None);
    };
    let depth = -c.dist;
    if !depth.is_finite() {
        return Err(ContactError::NonFinite {
            what: "box-box contact depth",
        });
    }
    if depth <= 0.0 {
        return Ok(None);
    }
    let normal = unit_from_parry(env_pos.rotation * c.normal1).ok_or(ContactError::NonFinite {
        what: "box-box contact normal",
    })?;
    let point = point_from_parry(link_pos * c.point2);
    if !point.coords.iter().all(|x| x.is_finite()) {
        return Err(ContactError::NonFinite {
            what: "box-box contact point",
        });
    }
    Ok(Some(LinkContact {
        point,
        normal,
        depth,
    }))
}

thread_local! {
    /// One EPA per thread, reused: its vertex, face and heap buffers keep their capacity between
    /// queries (parry's own dispatcher makes a new EPA, i.e. allocates, on every penetrating
    /// query). The buffers are grown when the thread first uses them ([`prepare_thread`]), by
    /// deep box–cylinder overlaps that run EPA to its iteration cap, so that the queries of a
    /// run find them large enough.
    static EPA_BUFFERS: std::cell::RefCell<parry3d_f64::query::epa::EPA> =
        std::cell::RefCell::new(grown_epa());
}

/// An EPA whose buffers have held the polytopes of box–cylinder overlaps from shallow to
/// deep over a spread of proportions: 1 000 pseudo-random pairs (a fixed sequence), boxes and
/// cylinders from 1 cm to 60 cm, centres up to 1.5 half extents from the box's, each query run
/// to EPA's cap of 100 iterations or to convergence.
fn grown_epa() -> parry3d_f64::query::epa::EPA {
    let mut epa = parry3d_f64::query::epa::EPA::new();
    // a fixed low-discrepancy sequence (golden-ratio steps) for the sizes and poses
    let mut u = 0.5_f64;
    let mut next = move |lo: f64, hi: f64| {
        u = (u + 0.618_033_988_749_894_9).fract();
        lo + (hi - lo) * u
    };
    for _ in 0..1000 {
        let h = Vector::new(next(0.01, 0.6), next(0.01, 0.6), next(0.01, 0.6));
        let env_box = Cuboid::new(h);
        let cylinder = Cylinder::new(next(0.01, 0.5), next(0.01, 0.3));
        let rotation = nalgebra::UnitQuaternion::from_euler_angles(
            next(-3.2, 3.2),
            next(-1.6, 1.6),
            next(-3.2, 3.2),
        );
        let centre = Vector3::new(
            h.x * next(-1.5, 1.5),
            h.y * next(-1.5, 1.5),
            h.z * next(-1.5, 1.5),
        );
        let pos12 = pose_to_parry(&Isometry3::from_parts(centre.into(), rotation));
        let _ = penetration(&mut epa, &pos12, &env_box, &cylinder);
    }
    epa
}

/// What [`penetration`] found.
enum Penetration {
    /// GJK: the shapes do not overlap.
    Apart,
    /// EPA's closest points (on the box, on the cylinder; in the box's frame) and the normal
    /// out of the box.
    Found(Vector, Vector, Vector),
    /// EPA did not converge.
    Failed,
}

/// GJK from the direction between the centres, then, if the shapes overlap, EPA with `epa`'s
/// buffers.
fn penetration(
    epa: &mut parry3d_f64::query::epa::EPA,
    pos12: &Pose,
    env_box: &Cuboid,
    cylinder: &Cylinder,
) -> Penetration {
    use parry3d_f64::query::gjk::{self, CsoPoint, GJKResult, VoronoiSimplex};
    let dir = pos12.translation.try_normalize().unwrap_or(Vector::X);
    let mut simplex = VoronoiSimplex::new();
    simplex.reset(CsoPoint::from_shapes(pos12, env_box, cylinder, dir));
    if gjk::closest_points(pos12, env_box, cylinder, 0.0, true, &mut simplex)
        != GJKResult::Intersection
    {
        return Penetration::Apart;
    }
    match epa.closest_points(pos12, env_box, cylinder, &simplex) {
        Some((p_env, p_link, n)) => Penetration::Found(p_env, p_link, n),
        None => Penetration::Failed,
    }
}

/// Grows this thread's box–cylinder EPA buffers now (see `EPA_BUFFERS`) rather than at the
/// thread's first box–cylinder contact; a simulator calls it when it is set up.
pub fn prepare_thread() {
    EPA_BUFFERS.with(|_| {});
}

/// Contact between an environment box and a link cylinder (axis along the link's local z):
/// two unrounded convex shapes, one curved, which no closed form here covers. GJK decides
/// whether they overlap (its simplex on the stack); if they do, EPA finds the penetration: the
/// depth and normal of the least translation that separates them, to EPA's tolerance on the
/// curved side (see the tests for the accuracy against hand-computed cases).
pub(crate) fn cuboid_cylinder(
    env_half_extents: &Vector3<f64>,
    env_pose: &Isometry3<f64>,
    half_height: f64,
    radius: f64,
    cylinder_pose_y: &Isometry3<f64>,
) -> Result<Option<LinkContact>, ContactError> {
    let env_pos = pose_to_parry(env_pose);
    let link_pos = pose_to_parry(cylinder_pose_y);
    let pos12 = env_pos.inverse() * link_pos;
    let env_box = Cuboid::new(vector_to_parry(env_half_extents));
    let cylinder = Cylinder::new(half_height, radius);
    let found =
        EPA_BUFFERS.with(|epa| penetration(&mut epa.borrow_mut(), &pos12, &env_box, &cylinder));
    let (p_env, p_link, n) = match found {
        Penetration::Apart => return Ok(None),
        Penetration::Found(p_env, p_link, n) => (p_env, p_link, n),
        Penetration::Failed => {
            return Err(ContactError::NonFinite {
                what: "box-cylinder penetration (EPA did not converge)",
            })
        }
    };
    let depth = (p_env - p_link).dot(n);
    if !depth.is_finite() {
        return Err(ContactError::NonFinite {
            what: "box-cylinder contact depth",
        });
    }
    if depth <= 0.0 {
        return Ok(None);
    }
    let normal = unit_from_parry(env_pos.rotation * n).ok_or(ContactError::NonFinite {
        what: "box-cylinder contact normal",
    })?;
    let point = point_from_parry(env_pos * p_link);
    if !point.coords.iter().all(|x| x.is_finite()) {
        return Err(ContactError::NonFinite {
            what: "box-cylinder contact point",
        });
    }
    Ok(Some(LinkContact {
        point,
        normal,
        depth,
    }))
}
