//! Contact between one environment shape and the tool.
//!
//! # How parry is called
//!
//! The tool is always a ball (a point is a ball of radius 0, see below) and
//! the environment shape is always parry's **first** argument, the tool the
//! second. With that order parry's `normal1` points out of the environment
//! towards the tool, which is exactly this crate's contact normal, and
//! `point2` is the tool's deepest point.
//!
//! The order is also the workaround for a bug in parry3d 0.31.1:
//! `query::contact(pos1, ball, pos2, half_space, _)` (half-space second)
//! dispatches to `contact_support_map_halfspace`, which forwards the
//! ball-relative pose `pos12` unchanged to `contact_halfspace_support_map`,
//! which expects the half-space-relative pose (`pos12⁻¹`). A ball 2 m above a
//! plane is then reported 2 m *below* it, i.e. deeply penetrating. With the
//! half-space first the correct routine runs. The regression test
//! `parry_0_31_ball_half_space_argument_order` pins this.
//!
//! # Why a point tool is a ball of radius 0
//!
//! With the environment first, every pair used here reaches a closed-form
//! parry routine, never the iterative GJK/EPA one:
//!
//! * half-space: signed distance `n·(c − p₀) − r` (one subtraction, a dot
//!   product),
//! * ball: `‖c − C‖ − (R + r)`,
//! * box: parry's `contact_convex_polyhedron_ball`, which *is* the point
//!   projection of the tool centre onto the box (clamping, or the nearest
//!   face when inside) followed by `dist − r`,
//! * capsule: the tool centre is projected onto the capsule's axis segment
//!   (a clamp of its local z) and the problem becomes ball–ball.
//!
//! So for `r = 0` the contact query performs exactly the point-projection
//! query one would otherwise write by hand, with the same rounding, while
//! the point and ball tools share one code path (and the same fallback
//! normals on the measure-zero sets where the projection direction is
//! undefined). Depth is exact up to the rounding of the coordinates, i.e.
//! ~1e-16 m near 1.29 m.
//!
//! # Degenerate configurations
//!
//! Where the nearest surface point is not unique the normal is a valid but
//! arbitrary choice, and the depth is still exact:
//!
//! * tool point exactly at a ball's centre: the ball's local +x;
//! * tool point on a capsule's axis: a direction perpendicular to the axis
//!   (the capsule's local +x when exactly on it; the capsule is solved in
//!   its own frame so rounding never tilts the normal towards the axis);
//! * tool point inside a box equidistant from several faces, or ball-tool
//!   centre exactly on a box edge or corner: the normal of the face of the
//!   lowest axis among them (x before y before z).
//!
//! The capsule is not handed to parry as a `Capsule`: for a ball whose
//! centre lies exactly on the capsule's cylindrical surface parry 0.31 falls
//! back to the direction from the capsule's centre (capsules have no
//! `feature_normal_at_point`), which is not the surface normal. Going through
//! the axis projection gives the radial normal there too.

use nalgebra::{Isometry3, Point3, UnitVector3, Vector3};
use parry3d_f64::math::{Pose, Vector};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Cuboid, HalfSpace};

use crate::convert::{
    point_from_parry, point_to_parry, pose_to_parry, unit_from_parry, vector_to_parry,
};
use crate::error::ContactError;
use crate::shapes::{check_pose, check_vector, EnvGeometry, EnvShape, ToolShape};

/// A penetrating contact between the tool and one environment shape, in
/// world coordinates (SI units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// The tool's deepest point inside the environment shape (m): the tool
    /// point itself for a point tool, `centre − r·normal` for a ball tool.
    /// The contact force acts here, along `normal`. The environment's
    /// surface point is [`Contact::surface_point`].
    pub point: Point3<f64>,
    /// Unit normal pointing out of the environment into the free side: the
    /// direction in which the environment pushes the tool.
    pub normal: UnitVector3<f64>,
    /// Penetration depth (m), always `> 0` in a returned contact.
    pub depth: f64,
    /// `v · normal` (m/s), `v` the tool point's world velocity: positive
    /// when separating, negative when penetrating further. For a ball tool
    /// this is also the normal velocity of the ball's material contact point,
    /// whatever its angular velocity (`(ω × r·n)·n = 0`).
    pub normal_velocity: f64,
}

impl Contact {
    /// Rate of penetration `d(depth)/dt = −normal_velocity` (m/s), for a
    /// static environment.
    pub fn penetration_rate(&self) -> f64 {
        -self.normal_velocity
    }

    /// The point of the environment's surface paired with [`Contact::point`]:
    /// `point + depth·normal`.
    pub fn surface_point(&self) -> Point3<f64> {
        self.point + self.normal.as_ref() * self.depth
    }
}

/// Contact between the static environment shape `env` and `tool`, attached
/// to a tool frame at world pose `tool_pose` whose tool point (see
/// [`ToolShape`]) moves with world velocity `tool_velocity` (m/s).
///
/// Returns `Ok(None)` when the tool does not penetrate (touching, depth 0,
/// counts as no contact), `Ok(Some(_))` with `depth > 0` otherwise.
///
/// # Errors
/// [`ContactError::NonFinite`] / [`ContactError::NonUnitRotation`] for a
/// bad `tool_pose` or `tool_velocity`, or when the result overflows;
/// [`ContactError::Unsupported`] if parry rejects the pair (not expected).
pub fn contact(
    env: &EnvShape,
    tool: &ToolShape,
    tool_pose: &Isometry3<f64>,
    tool_velocity: &Vector3<f64>,
) -> Result<Option<Contact>, ContactError> {
    check_pose(tool_pose, "tool pose")?;
    check_vector(tool_velocity, "tool velocity")?;
    contact_at(env, tool.radius(), &tool.center(tool_pose), tool_velocity)
}

/// [`contact`] with the tool already reduced to a ball of `radius` centred
/// at `center`; the inputs are assumed validated.
pub(crate) fn contact_at(
    env: &EnvShape,
    radius: f64,
    center: &Point3<f64>,
    velocity: &Vector3<f64>,
) -> Result<Option<Contact>, ContactError> {
    let tool_ball = Ball::new(radius);
    let center_p = point_to_parry(center);
    let tool_pos = Pose::from_translation(center_p);
    let env_pos = pose_to_parry(env.pose());

    // Environment first, tool second: see the module docs.
    let raw = match *env.geometry() {
        EnvGeometry::HalfSpace { outward_normal } => {
            let hs = HalfSpace::new(vector_to_parry(&outward_normal));
            query::contact(&env_pos, &hs, &tool_pos, &tool_ball, 0.0)
        }
        EnvGeometry::Cuboid { half_extents } => {
            let cuboid = Cuboid::new(vector_to_parry(&half_extents));
            query::contact(&env_pos, &cuboid, &tool_pos, &tool_ball, 0.0)
        }
        EnvGeometry::Ball { radius: r } => {
            query::contact(&env_pos, &Ball::new(r), &tool_pos, &tool_ball, 0.0)
        }
        EnvGeometry::Capsule {
            half_height,
            radius: r,
        } => {
            // Solved in the capsule's frame, where the nearest axis point
            // is `(0, 0, clamp(z))`: the offset from the axis then has an
            // exactly zero axial component on the cylindrical part. (parry's
            // `Segment` projection computes `a + t·(b − a)`, whose z is off
            // by rounding, which tilts the normal towards the axis when the
            // tool point is within rounding of the axis.)
            let local = env_pos.inverse_transform_point(center_p);
            let nearest = Vector::new(0.0, 0.0, local.z.clamp(-half_height, half_height));
            query::contact(
                &Pose::from_translation(nearest),
                &Ball::new(r),
                &Pose::from_translation(local),
                &tool_ball,
                0.0,
            )
            .map(|c| {
                c.map(|mut c| {
                    c.transform_by_mut(&env_pos, &env_pos);
                    c
                })
            })
        }
    }
    .map_err(|_| ContactError::Unsupported)?;

    let Some(c) = raw else {
        return Ok(None);
    };
    let depth = -c.dist;
    let point = point_from_parry(c.point2);
    let normal = unit_from_parry(c.normal1);
    let (Some(normal), true, true) = (
        normal,
        depth.is_finite(),
        point.coords.iter().all(|x| x.is_finite()),
    ) else {
        return Err(ContactError::NonFinite {
            what: "contact result",
        });
    };
    if depth <= 0.0 {
        return Ok(None);
    }
    let normal_velocity = velocity.dot(&normal);
    if !normal_velocity.is_finite() {
        return Err(ContactError::NonFinite {
            what: "normal velocity",
        });
    }
    Ok(Some(Contact {
        point,
        normal,
        depth,
        normal_velocity,
    }))
}
