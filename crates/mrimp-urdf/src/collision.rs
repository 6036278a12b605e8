//! `<collision>` primitives of the links, placed in the frame of the body each link belongs to.
//!
//! Box, cylinder, sphere and capsule are read; a mesh is skipped with a warning (meshes are not
//! supported for contact) and its file is never opened. Sizes must be finite and `> 0`, origins
//! finite and plausible, like every other number the loader uses.

use mrimp_dynamics::Transform;
use nalgebra::Vector3;

use crate::error::ErrorKind;
use crate::inertia::in_range;
use crate::urdf::{MAX_ANGLE, MAX_LENGTH};

/// The geometry of one collision primitive, in its own frame (the `<collision><origin>`).
///
/// Cylinders and capsules have their axis along the local **z** axis, centred on the origin,
/// as URDF defines them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CollisionGeometry {
    /// `<box size="x y z">`: half of each size (m).
    Box { half_extents: Vector3<f64> },
    /// `<cylinder radius length>` (m).
    Cylinder { radius: f64, length: f64 },
    /// `<sphere radius>` (m).
    Sphere { radius: f64 },
    /// `<capsule radius length>` (m): `length` is the distance between the centres of the two
    /// end caps (the cylindrical part), so the total length is `length + 2·radius`.
    Capsule { radius: f64, length: f64 },
}

/// One collision primitive of a link, re-expressed in its body's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct CollisionShape {
    /// The URDF link it belongs to (also for links merged through fixed joints).
    pub link: String,
    /// The body (moving joint index) it moves with; `None` on the fixed base.
    pub body: Option<usize>,
    /// `body_X_shape`: the primitive's frame in the body frame (for a link merged through
    /// fixed joints this composes the joint origins with the `<collision><origin>`).
    pub placement: Transform,
    pub geometry: CollisionGeometry,
}

/// The collision primitives of `link` (its `place` being `(body, body_X_link)`), mesh warnings
/// appended to `warnings`.
pub(crate) fn link_collisions(
    link: &urdf_rs::Link,
    place: (Option<usize>, Transform),
    out: &mut Vec<CollisionShape>,
    warnings: &mut Vec<String>,
) -> Result<(), ErrorKind> {
    let many = link.collision.len() > 1;
    for (k, c) in link.collision.iter().enumerate() {
        let tag = if many {
            format!("<collision>[{k}]")
        } else {
            "<collision>".to_owned()
        };
        let element = format!("link '{}'", link.name);
        let not_finite = |field: String, value| ErrorKind::NotFinite {
            element: element.clone(),
            field,
            value,
        };
        for (attr, values, limit, unit) in [
            ("xyz", &c.origin.xyz[..], MAX_LENGTH, "m"),
            ("rpy", &c.origin.rpy[..], MAX_ANGLE, "rad"),
        ] {
            let field = format!("{tag}<origin {attr}>");
            if let Some(&v) = values.iter().find(|v| !v.is_finite()) {
                return Err(not_finite(field, v));
            }
            in_range(&element, &field, values, limit, unit)?;
        }
        let size = |kind: &str, attr: &str, values: &[f64]| -> Result<(), ErrorKind> {
            let field = format!("{tag}<geometry><{kind} {attr}>");
            if let Some(&v) = values.iter().find(|v| !v.is_finite()) {
                return Err(not_finite(field, v));
            }
            if let Some(&value) = values.iter().find(|v| **v <= 0.0) {
                return Err(ErrorKind::NonPositiveSize {
                    link: link.name.clone(),
                    field,
                    value,
                });
            }
            in_range(&element, &field, values, MAX_LENGTH, "m")
        };
        let geometry = match &c.geometry {
            urdf_rs::Geometry::Box { size: s } => {
                size("box", "size", &s[..])?;
                CollisionGeometry::Box {
                    half_extents: Vector3::new(s[0], s[1], s[2]) * 0.5,
                }
            }
            urdf_rs::Geometry::Cylinder { radius, length } => {
                size("cylinder", "radius", &[*radius])?;
                size("cylinder", "length", &[*length])?;
                CollisionGeometry::Cylinder {
                    radius: *radius,
                    length: *length,
                }
            }
            urdf_rs::Geometry::Capsule { radius, length } => {
                size("capsule", "radius", &[*radius])?;
                size("capsule", "length", &[*length])?;
                CollisionGeometry::Capsule {
                    radius: *radius,
                    length: *length,
                }
            }
            urdf_rs::Geometry::Sphere { radius } => {
                size("sphere", "radius", &[*radius])?;
                CollisionGeometry::Sphere { radius: *radius }
            }
            urdf_rs::Geometry::Mesh { filename, .. } => {
                warnings.push(format!(
                    "link '{}' {tag}: mesh '{filename}' skipped: meshes are unsupported for \
                     contact (use box, cylinder, sphere or capsule primitives); the mesh file \
                     is not opened",
                    link.name
                ));
                continue;
            }
        };
        let origin = Transform::from_xyz_rpy(*c.origin.xyz, *c.origin.rpy);
        out.push(CollisionShape {
            link: link.name.clone(),
            body: place.0,
            placement: place.1.compose(&origin),
            geometry,
        });
    }
    Ok(())
}
