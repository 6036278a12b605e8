//! A link's `<inertial>` → its spatial inertia in the link frame, with physical validity checks.

use mrimp_dynamics::{Inertia, Transform};
use nalgebra::Matrix3;

use crate::error::{num, ErrorKind};
use crate::urdf::{MAX_ANGLE, MAX_LENGTH, MAX_MASS, MAX_MOMENT};

/// Relative tolerance of the checks on the principal moments.
pub const INERTIA_TOLERANCE: f64 = 1e-9;

/// The spatial inertia of `link` about the link frame's origin, in link coordinates.
///
/// The `<inertial><origin>` gives the centre of mass (xyz) and the orientation (rpy) of the
/// frame in which `<inertia>` is written, so the tensor is rotated into the link frame,
/// `I_link = R I R^T`, and shifted from the centre of mass to the link origin. A link without
/// `<inertial>` is massless (the URDF default).
pub(crate) fn link_inertia(link: &urdf_rs::Link) -> Result<Inertia, ErrorKind> {
    let inertial = &link.inertial;
    let mass = inertial.mass.value;
    if mass < 0.0 {
        return Err(ErrorKind::NegativeMass {
            link: link.name.clone(),
            mass,
        });
    }
    let t = &inertial.inertia;
    let tensor = Matrix3::new(
        t.ixx, t.ixy, t.ixz, //
        t.ixy, t.iyy, t.iyz, //
        t.ixz, t.iyz, t.izz,
    );
    check_tensor(&link.name, &tensor)?;
    let frame = Transform::from_xyz_rpy(*inertial.origin.xyz, *inertial.origin.rpy);
    let about_com = frame.rot * tensor * frame.rot.transpose();
    Ok(Inertia::from_com(mass, frame.trans, about_com))
}

/// The tensor must be one a rigid body can have: principal moments non-negative and each at
/// most the sum of the other two (up to [`INERTIA_TOLERANCE`] relative to the largest moment).
/// The zero tensor (massless links, point masses) passes; so does an ideal thin rod (one zero
/// moment, the other two equal).
fn check_tensor(link: &str, tensor: &Matrix3<f64>) -> Result<(), ErrorKind> {
    let eigen = nalgebra::SymmetricEigen::new(*tensor);
    let mut m: Vec<f64> = eigen.eigenvalues.iter().copied().collect();
    m.sort_by(f64::total_cmp);
    let moments = [m[0], m[1], m[2]];
    let scale = moments.iter().fold(0.0_f64, |a, x| a.max(x.abs()));
    let tol = INERTIA_TOLERANCE * scale;
    let bad = |problem: String| ErrorKind::BadInertia {
        link: link.to_owned(),
        problem,
        principal_moments: moments,
    };
    if moments[0] < -tol {
        return Err(bad("the tensor is not positive definite".to_owned()));
    }
    if moments[0] + moments[1] < moments[2] - tol {
        return Err(bad(format!(
            "the principal moments violate the triangle inequality: {} + {} < {}",
            num(moments[0]),
            num(moments[1]),
            num(moments[2])
        )));
    }
    Ok(())
}

/// Every number of a link's `<inertial>` must be finite.
pub(crate) fn check_finite(link: &urdf_rs::Link) -> Result<(), ErrorKind> {
    let i = &link.inertial;
    let t = &i.inertia;
    let fields: [(&str, &[f64]); 4] = [
        ("<inertial><origin xyz>", &i.origin.xyz[..]),
        ("<inertial><origin rpy>", &i.origin.rpy[..]),
        ("<inertial><mass value>", &[i.mass.value]),
        (
            "<inertial><inertia>",
            &[t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
        ),
    ];
    for (field, values) in fields {
        if let Some(&value) = values.iter().find(|v| !v.is_finite()) {
            return Err(ErrorKind::NotFinite {
                element: format!("link '{}'", link.name),
                field: field.to_owned(),
                value,
            });
        }
    }
    let element = format!("link '{}'", link.name);
    let bounds: [(&str, &[f64], f64, &str); 4] = [
        ("<inertial><origin xyz>", &i.origin.xyz[..], MAX_LENGTH, "m"),
        (
            "<inertial><origin rpy>",
            &i.origin.rpy[..],
            MAX_ANGLE,
            "rad",
        ),
        ("<inertial><mass value>", &[i.mass.value], MAX_MASS, "kg"),
        (
            "<inertial><inertia>",
            &[t.ixx, t.ixy, t.ixz, t.iyy, t.iyz, t.izz],
            MAX_MOMENT,
            "kg·m²",
        ),
    ];
    for (field, values, limit, unit) in bounds {
        in_range(&element, field, values, limit, unit)?;
    }
    Ok(())
}

/// Every |value| must be at most `limit` (the plausibility bounds of [`crate::MAX_LENGTH`] …).
pub(crate) fn in_range(
    element: &str,
    field: &str,
    values: &[f64],
    limit: f64,
    unit: &'static str,
) -> Result<(), ErrorKind> {
    match values.iter().find(|v| v.abs() > limit) {
        Some(&value) => Err(ErrorKind::OutOfRange {
            element: element.to_owned(),
            field: field.to_owned(),
            value,
            limit,
            unit,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tensor_ok(t: [f64; 6]) -> bool {
        let m = Matrix3::new(t[0], t[1], t[2], t[1], t[3], t[4], t[2], t[4], t[5]);
        check_tensor("l", &m).is_ok()
    }

    #[test]
    fn physical_tensors_pass() {
        assert!(tensor_ok([0.0; 6]));
        assert!(tensor_ok([1.0, 0.0, 0.0, 1.0, 0.0, 1.0]));
        assert!(tensor_ok([0.0, 0.0, 0.0, 2.0, 0.0, 2.0])); // thin rod along x
        assert!(tensor_ok([1.0, 0.0, 0.0, 1.0, 0.0, 2.0])); // flat plate: equality
        assert!(tensor_ok([1.0, 0.0, 0.0, 1.0, 0.0, 2.0 * (1.0 + 1e-12)]));
    }

    #[test]
    fn unphysical_tensors_fail() {
        assert!(!tensor_ok([-1.0, 0.0, 0.0, 1.0, 0.0, 1.0]));
        assert!(!tensor_ok([1.0, 2.0, 0.0, 1.0, 0.0, 1.0])); // indefinite
        assert!(!tensor_ok([1.0, 0.0, 0.0, 1.0, 0.0, 2.1])); // triangle
    }
}
