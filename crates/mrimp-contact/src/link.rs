//! Contact between a link's collision primitive and one environment shape.
//!
//! A link shape ([`LinkShape`]) is a box, a cylinder, a ball or a capsule attached to a moving
//! body with an offset pose in the body frame; cylinders and capsules have their axis along
//! their local **z** (the URDF convention). The conventions are the crate's: the normal points
//! out of the environment (the direction the environment pushes the link), the depth is `> 0`,
//! and the force of eq. (21) never pulls ([`crate::ContactLaw`]).
//!
//! # Contact model
//!
//! One point per (link shape, environment shape) pair: the link's deepest point, with the
//! penetration depth along the normal. A face resting flat on a plane is thus carried by one of
//! its corners (the support point parry picks), not by a pressure distribution; the normal force
//! is right, the moment about the face centre is off by at most `K_e·depth·(half face size)`.
//!
//! # Pairs
//!
//! | environment \ link | box | cylinder | ball | capsule |
//! |---|---|---|---|---|
//! | half-space | ✓ | ✓ | ✓ | ✓ |
//! | ball | ✓ | ✓ | ✓ | ✓ |
//! | box | ✓ | ✓ | ✓ | ✓ |
//! | capsule | ✓ | ✓ | ✓ | ✓ |
//!
//! Half-space and ball pairs use closed-form parry routines (support point against a plane,
//! point projection for a ball, ball–ball); a pair with a capsule is its axis segment swept by
//! the radius, so it only needs the closest points of the cores (closed-form for two segments,
//! parry's stack-only GJK distance otherwise); two boxes use parry's separating-axis routine
//! (see `cores.rs`). A box obstacle against a cylinder link (two unrounded shapes, one curved)
//! is the one pair that takes parry's GJK/EPA penetration solver: GJK on the stack decides the
//! overlap, and EPA, with buffers reused per thread ([`crate::prepare_thread`]; parry's own
//! dispatcher allocates a new EPA per query), finds depth and normal, to ≈ 1e-9 m on the curved
//! side (`tests/box_cylinder.rs`). Its buffers only grow, by doubling, so a thread allocates a
//! bounded number of times over its life; a simulator grows them when it is set up.
//!
//! As in [`crate::query`], the environment shape is always parry's **first** argument (the
//! workaround for parry 0.31.1's `contact(ball, half_space)` bug). A box or capsule environment
//! against a link ball goes through the tool's code path ([`crate::query`]), which also avoids
//! parry's capsule normal fallback. For a ball environment against a link capsule or cylinder,
//! parry's point projection is used; on the measure-zero set where the ball's centre lies
//! exactly on the link's surface (depth = the ball's radius, far deeper than any realistic
//! contact) parry's normal there falls back to the direction from the shape's centre.

use nalgebra::{Isometry3, Point3, UnitQuaternion, UnitVector3, Vector3};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Capsule, Cuboid, Cylinder, HalfSpace};

use crate::convert::{point_from_parry, pose_to_parry, unit_from_parry, vector_to_parry};
use crate::cores::{self, rounded_contact, Core, Rounded};
use crate::error::ContactError;
use crate::query::{contact_at, Contact};
use crate::shapes::{check_pose, check_scalar, check_vector, EnvGeometry, EnvShape};

/// The geometry of a link's collision primitive, in its own (offset) frame, centred on its
/// origin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinkGeometry {
    /// Box with half extents along local x, y, z (m), all > 0.
    Cuboid {
        /// Half extents (m).
        half_extents: Vector3<f64>,
    },
    /// Cylinder with its axis along local z, from `−half_height` to `+half_height`.
    Cylinder {
        /// Half of the length (m), > 0.
        half_height: f64,
        /// Radius (m), > 0.
        radius: f64,
    },
    /// Ball.
    Ball {
        /// Radius (m), > 0.
        radius: f64,
    },
    /// Points within `radius` of the segment from `(0, 0, −half_height)` to
    /// `(0, 0, +half_height)`.
    Capsule {
        /// Half length of the axis segment (m), ≥ 0.
        half_height: f64,
        /// Radius (m), > 0.
        radius: f64,
    },
}

/// A validated link collision primitive with its offset pose in the body frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkShape {
    geometry: LinkGeometry,
    offset: Isometry3<f64>,
}

/// The link's side of a penetrating contact (world frame); add the velocity of the link's
/// material point at [`LinkContact::point`] with [`LinkContact::with_velocity`] to get the
/// [`Contact`] a [`crate::ContactLaw`] takes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkContact {
    /// The link's deepest point inside the environment shape (m); the force acts here.
    pub point: Point3<f64>,
    /// Unit normal out of the environment: the direction it pushes the link.
    pub normal: UnitVector3<f64>,
    /// Penetration depth (m), `> 0`.
    pub depth: f64,
}

impl LinkContact {
    /// The [`Contact`] for a link point moving with world velocity `velocity` (m/s).
    pub fn with_velocity(&self, velocity: &Vector3<f64>) -> Contact {
        Contact {
            point: self.point,
            normal: self.normal,
            depth: self.depth,
            normal_velocity: velocity.dot(&self.normal),
        }
    }
}

impl LinkShape {
    /// Builds a shape, checking that every number is finite, sizes are positive (a capsule's
    /// half height may be 0) and the offset's rotation is a unit quaternion.
    pub fn new(geometry: LinkGeometry, offset: Isometry3<f64>) -> Result<Self, ContactError> {
        check_pose(&offset, "link shape offset")?;
        let positive = |x: f64, what: &'static str| -> Result<(), ContactError> {
            check_scalar(x, what)?;
            if x > 0.0 {
                Ok(())
            } else {
                Err(ContactError::DegenerateShape {
                    what,
                    reason: "size must be > 0",
                })
            }
        };
        match geometry {
            LinkGeometry::Cuboid { half_extents } => {
                check_vector(&half_extents, "link box half extents")?;
                for h in half_extents.iter() {
                    positive(*h, "link box half extents")?;
                }
            }
            LinkGeometry::Cylinder {
                half_height,
                radius,
            } => {
                positive(half_height, "link cylinder half height")?;
                positive(radius, "link cylinder radius")?;
            }
            LinkGeometry::Ball { radius } => positive(radius, "link ball radius")?,
            LinkGeometry::Capsule {
                half_height,
                radius,
            } => {
                check_scalar(half_height, "link capsule half height")?;
                if half_height < 0.0 {
                    return Err(ContactError::DegenerateShape {
                        what: "link capsule",
                        reason: "half height must be >= 0",
                    });
                }
                positive(radius, "link capsule radius")?;
            }
        }
        Ok(Self { geometry, offset })
    }

    /// The geometry.
    pub fn geometry(&self) -> &LinkGeometry {
        &self.geometry
    }

    /// The offset pose in the body frame.
    pub fn offset(&self) -> &Isometry3<f64> {
        &self.offset
    }

    /// Radius of a ball about the offset frame's origin that contains the shape (m):
    /// exact for a ball and a capsule, the circumscribed ball for a box and a cylinder.
    pub fn bounding_radius(&self) -> f64 {
        match self.geometry {
            LinkGeometry::Cuboid { half_extents } => half_extents.norm(),
            LinkGeometry::Cylinder {
                half_height,
                radius,
            } => half_height.hypot(radius),
            LinkGeometry::Ball { radius } => radius,
            LinkGeometry::Capsule {
                half_height,
                radius,
            } => half_height + radius,
        }
    }

    /// Whether [`link_contact`] of this shape against `env` goes through EPA (a box obstacle
    /// against a link cylinder), whose per-thread buffers [`crate::prepare_thread`] grows.
    pub fn uses_epa_against(&self, env: &EnvShape) -> bool {
        matches!(
            (env.geometry(), self.geometry),
            (EnvGeometry::Cuboid { .. }, LinkGeometry::Cylinder { .. })
        )
    }

    /// Short name of the geometry, for messages.
    pub fn kind(&self) -> &'static str {
        match self.geometry {
            LinkGeometry::Cuboid { .. } => "box",
            LinkGeometry::Cylinder { .. } => "cylinder",
            LinkGeometry::Ball { .. } => "ball",
            LinkGeometry::Capsule { .. } => "capsule",
        }
    }
}

/// parry's cylinder has its axis along local y; this turns local y onto z.
fn y_to_z() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2)
}

/// Contact between the static environment shape `env` and `shape`, whose offset frame is at
/// world pose `shape_pose` (the body's pose composed with [`LinkShape::offset`]).
///
/// `Ok(None)` when they do not penetrate (touching counts as no contact).
///
/// # Errors
/// [`ContactError::NonFinite`] / [`ContactError::NonUnitRotation`] for a bad pose or result
/// (also when EPA does not converge on a box–cylinder pair); [`ContactError::CoresOverlap`]
/// for a pair with a capsule whose cores overlap.
pub fn link_contact(
    env: &EnvShape,
    shape: &LinkShape,
    shape_pose: &Isometry3<f64>,
) -> Result<Option<LinkContact>, ContactError> {
    check_pose(shape_pose, "link shape pose")?;
    if let (
        EnvGeometry::Cuboid { .. } | EnvGeometry::Capsule { .. },
        LinkGeometry::Ball { radius },
    ) = (env.geometry(), shape.geometry)
    {
        let center = Point3::from(shape_pose.translation.vector);
        return Ok(
            contact_at(env, radius, &center, &Vector3::zeros())?.map(|c| LinkContact {
                point: c.point,
                normal: c.normal,
                depth: c.depth,
            }),
        );
    }
    let env_pos = pose_to_parry(env.pose());
    let pos = pose_to_parry(shape_pose);
    // Environment first, link second: parry's normal1 is then this crate's normal and point2
    // the link's deepest point.
    let raw = match *env.geometry() {
        EnvGeometry::HalfSpace { outward_normal } => {
            let hs = HalfSpace::new(vector_to_parry(&outward_normal));
            with_link_shape(shape, shape_pose, |p, s| {
                query::contact(&env_pos, &hs, p, s, 0.0)
            })
        }
        EnvGeometry::Ball { radius } => {
            let ball = Ball::new(radius);
            match shape.geometry {
                LinkGeometry::Ball { radius: r } => {
                    query::contact(&env_pos, &ball, &pos, &Ball::new(r), 0.0)
                }
                _ => with_link_shape(shape, shape_pose, |p, s| {
                    query::contact(&env_pos, &ball, p, s, 0.0)
                }),
            }
        }
        EnvGeometry::Cuboid { .. } | EnvGeometry::Capsule { .. } => {
            return cored_contact(env, shape, shape_pose);
        }
    }
    .map_err(|_| ContactError::Unsupported)?;
    let Some(c) = raw else {
        return Ok(None);
    };
    let depth = -c.dist;
    let point = point_from_parry(c.point2);
    let (Some(normal), true, true) = (
        unit_from_parry(c.normal1),
        depth.is_finite(),
        point.coords.iter().all(|x| x.is_finite()),
    ) else {
        return Err(ContactError::NonFinite {
            what: "link contact result",
        });
    };
    if depth <= 0.0 {
        return Ok(None);
    }
    Ok(Some(LinkContact {
        point,
        normal,
        depth,
    }))
}

/// A box or capsule obstacle against a link box, cylinder or capsule (the link ball was
/// handled before): rounded cores, separating axes for two boxes, GJK/EPA for a box against a
/// cylinder (`cores.rs`).
fn cored_contact(
    env: &EnvShape,
    shape: &LinkShape,
    shape_pose: &Isometry3<f64>,
) -> Result<Option<LinkContact>, ContactError> {
    let env_side = match *env.geometry() {
        EnvGeometry::Cuboid { half_extents } => {
            match shape.geometry {
                LinkGeometry::Cuboid { half_extents: link } => {
                    return cores::cuboid_cuboid(&half_extents, env.pose(), &link, shape_pose);
                }
                LinkGeometry::Cylinder {
                    half_height,
                    radius,
                } => {
                    let turned = Isometry3::from_parts(
                        shape_pose.translation,
                        shape_pose.rotation * y_to_z(),
                    );
                    return cores::cuboid_cylinder(
                        &half_extents,
                        env.pose(),
                        half_height,
                        radius,
                        &turned,
                    );
                }
                _ => {}
            }
            Rounded {
                core: Core::cuboid(&half_extents),
                pose: *env.pose(),
                radius: 0.0,
            }
        }
        EnvGeometry::Capsule {
            half_height,
            radius,
        } => Rounded {
            core: Core::capsule_axis(half_height),
            pose: *env.pose(),
            radius,
        },
        EnvGeometry::HalfSpace { .. } | EnvGeometry::Ball { .. } => {
            return Err(ContactError::Unsupported)
        }
    };
    let link_side = match shape.geometry {
        LinkGeometry::Cuboid { half_extents } => Rounded {
            core: Core::cuboid(&half_extents),
            pose: *shape_pose,
            radius: 0.0,
        },
        LinkGeometry::Cylinder {
            half_height,
            radius,
        } => Rounded {
            core: Core::cylinder_y(half_height, radius),
            pose: Isometry3::from_parts(shape_pose.translation, shape_pose.rotation * y_to_z()),
            radius: 0.0,
        },
        LinkGeometry::Capsule {
            half_height,
            radius,
        } => Rounded {
            core: Core::capsule_axis(half_height),
            pose: *shape_pose,
            radius,
        },
        LinkGeometry::Ball { .. } => return Err(ContactError::Unsupported),
    };
    rounded_contact(&env_side, &link_side)
}

/// Calls `f` with the parry pose and shape of `shape` at `shape_pose`.
fn with_link_shape<R>(
    shape: &LinkShape,
    shape_pose: &Isometry3<f64>,
    f: impl FnOnce(&parry3d_f64::math::Pose, &dyn parry3d_f64::shape::Shape) -> R,
) -> R {
    let pos = pose_to_parry(shape_pose);
    match shape.geometry {
        LinkGeometry::Cuboid { half_extents } => {
            f(&pos, &Cuboid::new(vector_to_parry(&half_extents)))
        }
        LinkGeometry::Cylinder {
            half_height,
            radius,
        } => {
            let turned =
                Isometry3::from_parts(shape_pose.translation, shape_pose.rotation * y_to_z());
            f(&pose_to_parry(&turned), &Cylinder::new(half_height, radius))
        }
        LinkGeometry::Ball { radius } => f(&pos, &Ball::new(radius)),
        LinkGeometry::Capsule {
            half_height,
            radius,
        } => f(&pos, &Capsule::new_z(half_height, radius)),
    }
}
