//! Environment shapes (static, with a world pose) and tool shapes (attached
//! to the tool frame with an offset pose).
//!
//! All constructors validate their input, so a value of [`EnvShape`] or
//! [`ToolShape`] is always usable by a query: queries only check what they
//! receive at call time (poses and velocities).

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, UnitVector3, Vector3};

use crate::error::ContactError;

/// Largest accepted deviation from 1 of the squared norm of a pose's
/// quaternion or of a half-space's unit normal.
pub const UNIT_NORM_TOLERANCE: f64 = 1e-9;

/// The geometry of an environment shape, in the shape's local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EnvGeometry {
    /// The solid half-space `{ p : n·p ≤ 0 }` of the local frame; `n` is the
    /// outward unit normal, i.e. it points into the *free* side. The local
    /// origin lies on the boundary plane.
    HalfSpace {
        /// Outward unit normal (local frame), from the solid into free space.
        outward_normal: UnitVector3<f64>,
    },
    /// Axis-aligned box of the local frame, centred on its origin.
    Cuboid {
        /// Half extents along local x, y, z (m), all > 0.
        half_extents: Vector3<f64>,
    },
    /// Ball centred on the local origin.
    Ball {
        /// Radius (m), > 0.
        radius: f64,
    },
    /// Capsule whose axis is the local **z** axis: the set of points within
    /// `radius` of the segment from `(0, 0, −half_height)` to
    /// `(0, 0, +half_height)`. Its total length is `2·(half_height + radius)`.
    Capsule {
        /// Half length of the axis segment (m), ≥ 0 (0 gives a ball).
        half_height: f64,
        /// Radius (m), > 0.
        radius: f64,
    },
}

/// A static, validated environment shape with its world pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvShape {
    geometry: EnvGeometry,
    pose: Isometry3<f64>,
}

impl EnvShape {
    /// Builds a shape from its local geometry and its world pose, checking
    /// that every number is finite, sizes are positive and the rotation is a
    /// unit quaternion.
    pub fn new(geometry: EnvGeometry, pose: Isometry3<f64>) -> Result<Self, ContactError> {
        check_pose(&pose, "environment shape pose")?;
        match geometry {
            EnvGeometry::HalfSpace { outward_normal } => {
                check_vector(outward_normal.as_ref(), "half-space normal")?;
                let n2 = outward_normal.norm_squared();
                if (n2 - 1.0).abs() > UNIT_NORM_TOLERANCE {
                    return Err(ContactError::DegenerateShape {
                        what: "half-space",
                        reason: "normal is not unit",
                    });
                }
            }
            EnvGeometry::Cuboid { half_extents } => {
                check_vector(&half_extents, "box half extents")?;
                if half_extents.iter().any(|&h| h <= 0.0) {
                    return Err(ContactError::DegenerateShape {
                        what: "box",
                        reason: "half extents must be > 0",
                    });
                }
            }
            EnvGeometry::Ball { radius } => check_positive(radius, "ball", "radius must be > 0")?,
            EnvGeometry::Capsule {
                half_height,
                radius,
            } => {
                check_scalar(half_height, "capsule half height")?;
                if half_height < 0.0 {
                    return Err(ContactError::DegenerateShape {
                        what: "capsule",
                        reason: "half height must be >= 0",
                    });
                }
                check_positive(radius, "capsule", "radius must be > 0")?;
            }
        }
        Ok(Self { geometry, pose })
    }

    /// A wall: the half-space whose boundary plane passes through `point`
    /// and whose solid side is opposite to `outward_normal` (any non-zero
    /// length; it is normalised). The tool lives on the side
    /// `outward_normal` points to.
    ///
    /// The paper's wall (Simulation 1, eq. (80)) is
    /// `half_space(Point3::new(1.29, 0.0, 0.0), -Vector3::x())`: the robot
    /// works at `x < 1.29 m`, the wall fills `x ≥ 1.29 m`.
    pub fn half_space(
        point: Point3<f64>,
        outward_normal: Vector3<f64>,
    ) -> Result<Self, ContactError> {
        check_vector(&point.coords, "half-space point")?;
        check_vector(&outward_normal, "half-space normal")?;
        let Some(n) = UnitVector3::try_new(outward_normal, f64::MIN_POSITIVE) else {
            return Err(ContactError::DegenerateShape {
                what: "half-space",
                reason: "normal is zero",
            });
        };
        // Identity rotation: the local normal is the world normal, and the
        // signed distance is one exact subtraction plus a dot product.
        Self::new(
            EnvGeometry::HalfSpace { outward_normal: n },
            Isometry3::from_parts(Translation3::from(point.coords), UnitQuaternion::identity()),
        )
    }

    /// A box with the given half extents (m) at `pose` (its centre and axes).
    pub fn cuboid(half_extents: Vector3<f64>, pose: Isometry3<f64>) -> Result<Self, ContactError> {
        Self::new(EnvGeometry::Cuboid { half_extents }, pose)
    }

    /// A ball of `radius` (m) centred at `center`.
    pub fn ball(radius: f64, center: Point3<f64>) -> Result<Self, ContactError> {
        check_vector(&center.coords, "ball centre")?;
        Self::new(
            EnvGeometry::Ball { radius },
            Isometry3::translation(center.x, center.y, center.z),
        )
    }

    /// A capsule with its axis along the local z axis of `pose`
    /// (see [`EnvGeometry::Capsule`]).
    pub fn capsule(
        half_height: f64,
        radius: f64,
        pose: Isometry3<f64>,
    ) -> Result<Self, ContactError> {
        Self::new(
            EnvGeometry::Capsule {
                half_height,
                radius,
            },
            pose,
        )
    }

    /// The paper's wall (Simulation 1): solid at `x ≥ x_e`, free side −x.
    pub(crate) fn wall_at_x(x_e: f64) -> Self {
        Self {
            geometry: EnvGeometry::HalfSpace {
                outward_normal: UnitVector3::new_unchecked(-Vector3::x()),
            },
            pose: Isometry3::translation(x_e, 0.0, 0.0),
        }
    }

    /// The local geometry.
    pub fn geometry(&self) -> &EnvGeometry {
        &self.geometry
    }

    /// The world pose of the local frame.
    pub fn pose(&self) -> &Isometry3<f64> {
        &self.pose
    }
}

/// The geometry of the tool, in its own (offset) frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ToolGeometry {
    /// A point at the origin of the offset frame.
    #[default]
    Point,
    /// A ball centred on the origin of the offset frame.
    Ball {
        /// Radius (m), ≥ 0 (0 behaves exactly like [`ToolGeometry::Point`]).
        radius: f64,
    },
}

/// A validated tool shape rigidly attached to the tool frame.
///
/// The *tool point* is the origin of the offset frame: the point itself, or
/// the ball's centre. Queries take the world velocity of that point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToolShape {
    geometry: ToolGeometry,
    offset: Isometry3<f64>,
}

impl Default for ToolShape {
    /// A point at the tool frame's origin.
    fn default() -> Self {
        Self::point()
    }
}

impl ToolShape {
    /// A point at the tool frame's origin.
    pub fn point() -> Self {
        Self {
            geometry: ToolGeometry::Point,
            offset: Isometry3::identity(),
        }
    }

    /// A point at `offset` relative to the tool frame (only its translation
    /// matters).
    pub fn point_at(offset: Isometry3<f64>) -> Result<Self, ContactError> {
        Self::new(ToolGeometry::Point, offset)
    }

    /// A ball of `radius` (m) centred at `offset` relative to the tool frame.
    pub fn ball(radius: f64, offset: Isometry3<f64>) -> Result<Self, ContactError> {
        Self::new(ToolGeometry::Ball { radius }, offset)
    }

    /// Builds and validates a tool shape.
    pub fn new(geometry: ToolGeometry, offset: Isometry3<f64>) -> Result<Self, ContactError> {
        check_pose(&offset, "tool offset")?;
        if let ToolGeometry::Ball { radius } = geometry {
            check_scalar(radius, "tool ball radius")?;
            if radius < 0.0 {
                return Err(ContactError::DegenerateShape {
                    what: "tool ball",
                    reason: "radius must be >= 0",
                });
            }
        }
        Ok(Self { geometry, offset })
    }

    /// The tool geometry.
    pub fn geometry(&self) -> &ToolGeometry {
        &self.geometry
    }

    /// The offset pose relative to the tool frame.
    pub fn offset(&self) -> &Isometry3<f64> {
        &self.offset
    }

    /// Radius of the tool (0 for a point).
    pub fn radius(&self) -> f64 {
        match self.geometry {
            ToolGeometry::Point => 0.0,
            ToolGeometry::Ball { radius } => radius,
        }
    }

    /// World position of the tool point for a tool frame at `tool_pose`.
    pub fn center(&self, tool_pose: &Isometry3<f64>) -> Point3<f64> {
        tool_pose * Point3::from(self.offset.translation.vector)
    }
}

pub(crate) fn check_scalar(x: f64, what: &'static str) -> Result<(), ContactError> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(ContactError::NonFinite { what })
    }
}

fn check_positive(x: f64, what: &'static str, reason: &'static str) -> Result<(), ContactError> {
    check_scalar(x, what)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(ContactError::DegenerateShape { what, reason })
    }
}

pub(crate) fn check_vector(v: &Vector3<f64>, what: &'static str) -> Result<(), ContactError> {
    if v.iter().all(|c| c.is_finite()) {
        Ok(())
    } else {
        Err(ContactError::NonFinite { what })
    }
}

pub(crate) fn check_pose(pose: &Isometry3<f64>, what: &'static str) -> Result<(), ContactError> {
    check_vector(&pose.translation.vector, what)?;
    let q = pose.rotation.quaternion();
    if !q.coords.iter().all(|c| c.is_finite()) {
        return Err(ContactError::NonFinite { what });
    }
    let norm_squared = q.norm_squared();
    if (norm_squared - 1.0).abs() > UNIT_NORM_TOLERANCE {
        return Err(ContactError::NonUnitRotation { what, norm_squared });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Quaternion;

    #[test]
    fn constructors_reject_degenerate_shapes() {
        let id = Isometry3::identity();
        let degenerate = |r: Result<EnvShape, ContactError>| {
            matches!(r, Err(ContactError::DegenerateShape { .. }))
        };
        assert!(degenerate(EnvShape::half_space(
            Point3::origin(),
            Vector3::zeros()
        )));
        assert!(degenerate(EnvShape::cuboid(
            Vector3::new(1.0, 0.0, 1.0),
            id
        )));
        assert!(degenerate(EnvShape::cuboid(
            Vector3::new(1.0, -1.0, 1.0),
            id
        )));
        assert!(degenerate(EnvShape::ball(0.0, Point3::origin())));
        assert!(degenerate(EnvShape::capsule(-0.1, 0.1, id)));
        assert!(degenerate(EnvShape::capsule(0.1, 0.0, id)));
        assert!(matches!(
            ToolShape::ball(-1e-3, id),
            Err(ContactError::DegenerateShape { .. })
        ));
        // A zero half height capsule is a ball, a zero radius tool ball a point.
        assert!(EnvShape::capsule(0.0, 0.1, id).is_ok());
        assert!(ToolShape::ball(0.0, id).is_ok());
    }

    #[test]
    fn constructors_reject_non_finite_input() {
        let id = Isometry3::identity();
        let non_finite =
            |r: Result<EnvShape, ContactError>| matches!(r, Err(ContactError::NonFinite { .. }));
        assert!(non_finite(EnvShape::half_space(
            Point3::new(f64::NAN, 0.0, 0.0),
            Vector3::x()
        )));
        assert!(non_finite(EnvShape::half_space(
            Point3::origin(),
            Vector3::new(0.0, f64::INFINITY, 0.0)
        )));
        assert!(non_finite(EnvShape::ball(f64::NAN, Point3::origin())));
        assert!(non_finite(EnvShape::capsule(f64::INFINITY, 0.1, id)));
        let bad_pose = Isometry3::translation(0.0, f64::NAN, 0.0);
        assert!(non_finite(EnvShape::cuboid(Vector3::repeat(0.1), bad_pose)));
        assert!(matches!(
            ToolShape::point_at(bad_pose),
            Err(ContactError::NonFinite { .. })
        ));
    }

    #[test]
    fn non_unit_quaternion_is_rejected() {
        let q = UnitQuaternion::new_unchecked(Quaternion::new(2.0, 0.0, 0.0, 0.0));
        let pose = Isometry3::from_parts(Translation3::identity(), q);
        assert!(matches!(
            EnvShape::cuboid(Vector3::repeat(0.1), pose),
            Err(ContactError::NonUnitRotation { .. })
        ));
    }

    #[test]
    fn half_space_normal_is_normalised_and_pose_is_the_point() {
        let s = EnvShape::half_space(Point3::new(1.29, 0.0, 0.0), Vector3::new(-3.0, 0.0, 0.0));
        let s = s.expect("valid half-space");
        let EnvGeometry::HalfSpace { outward_normal } = *s.geometry() else {
            panic!("not a half-space");
        };
        assert_eq!(outward_normal.into_inner(), -Vector3::x());
        assert_eq!(s.pose().translation.vector, Vector3::new(1.29, 0.0, 0.0));
    }

    #[test]
    fn tool_center_applies_the_offset() {
        let tool = ToolShape::ball(0.01, Isometry3::translation(0.0, 0.0, 0.1)).expect("valid");
        let frame = Isometry3::from_parts(
            Translation3::new(1.0, 2.0, 3.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
        );
        // Local +z maps to world −y under a +90° rotation about x.
        let c = tool.center(&frame);
        assert!((c - Point3::new(1.0, 1.9, 3.0)).norm() < 1e-15, "{c}");
        assert_eq!(ToolShape::default().radius(), 0.0);
        assert_eq!(tool.radius(), 0.01);
    }
}
