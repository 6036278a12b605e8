//! The only place where glam (parry's math types) meets nalgebra (this
//! crate's public API).
//!
//! Every conversion goes through the `From` impls that `glamx`'s `nalgebra`
//! feature provides (which in turn enables nalgebra's `convert-glam033`).
//! They copy components one by one, so they are exact: no rounding is
//! introduced at the boundary.

use nalgebra::{Isometry3, Point3, UnitVector3, Vector3};
use parry3d_f64::math::{Pose, Vector};

/// nalgebra pose → parry pose.
#[inline]
pub(crate) fn pose_to_parry(pose: &Isometry3<f64>) -> Pose {
    Pose::from(*pose)
}

/// nalgebra point → parry vector (parry uses plain vectors for points).
#[inline]
pub(crate) fn point_to_parry(p: &Point3<f64>) -> Vector {
    Vector::from(*p)
}

/// nalgebra vector → parry vector.
#[inline]
pub(crate) fn vector_to_parry(v: &Vector3<f64>) -> Vector {
    Vector::from(*v)
}

/// parry vector (used as a point) → nalgebra point.
#[inline]
pub(crate) fn point_from_parry(p: Vector) -> Point3<f64> {
    Point3::from(p)
}

/// parry vector → nalgebra vector.
#[inline]
pub(crate) fn vector_from_parry(v: Vector) -> Vector3<f64> {
    Vector3::from(v)
}

/// parry vector that parry documents as unit → nalgebra unit vector.
///
/// Renormalises (parry's normals are unit up to rounding) and returns `None`
/// if the vector is zero or not finite.
#[inline]
pub(crate) fn unit_from_parry(v: Vector) -> Option<UnitVector3<f64>> {
    let v = vector_from_parry(v);
    if !v.iter().all(|c| c.is_finite()) {
        return None;
    }
    UnitVector3::try_new(v, f64::MIN_POSITIVE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    /// Round trips are bit-exact (tolerance 0).
    #[test]
    fn round_trips_are_exact() {
        let p = Point3::new(1.29, -0.059, 1.259);
        assert_eq!(point_from_parry(point_to_parry(&p)), p);
        let v = Vector3::new(1.0e-12, -3.5, 7.25);
        assert_eq!(vector_from_parry(vector_to_parry(&v)), v);

        let iso = Isometry3::from_parts(
            Translation3::new(0.1, 0.2, 0.3),
            UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
        );
        let pose = pose_to_parry(&iso);
        let back: Isometry3<f64> = pose.into();
        assert_eq!(back, iso);

        // The parry pose maps points like the nalgebra one (to 1e-15 m).
        let q = Point3::new(-0.4, 0.5, 0.6);
        let a = iso * q;
        let b = point_from_parry(pose * point_to_parry(&q));
        assert!((a - b).norm() < 1e-15, "{a} vs {b}");
    }

    #[test]
    fn unit_from_parry_rejects_zero_and_nan() {
        assert!(unit_from_parry(Vector::ZERO).is_none());
        assert!(unit_from_parry(Vector::new(f64::NAN, 0.0, 1.0)).is_none());
        let n = unit_from_parry(Vector::new(0.0, 0.0, 2.0)).map(|n| n.into_inner());
        assert_eq!(n, Some(Vector3::z()));
    }
}
