//! The compliant contact law of the paper's eq. (21)/(80), along the contact
//! normal.
//!
//! Eq. (21) models the environment as `M_e ẍ + B_e ẋ + K_e (x − x_e) = F_e`;
//! Simulation 1 uses its static form eq. (80), `K_e (x − x_e) = F_e`, with
//! `x_e = 1.29 m` and `K_e = diag(1e5, 0) N/m`. Here `x − x_e` is the
//! penetration depth along the normal, the (massless) environment gives
//!
//! ```text
//! F = max(0, K_e · depth + B_e · d(depth)/dt)      (N, along +normal)
//! ```
//!
//! and the force on the tool is `F · normal`, i.e. pointing out of the
//! environment: at the paper's wall (solid at `x ≥ 1.29 m`) it points along
//! −x. The clamp means the environment never pulls the tool, even when it
//! separates faster than `K_e·depth/B_e`.

use nalgebra::{Point3, Vector3};

use crate::error::ContactError;
use crate::query::Contact;
use crate::shapes::check_scalar;

/// Linear spring (and optional damper) acting along the contact normal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactLaw {
    stiffness: f64,
    damping: f64,
}

impl ContactLaw {
    /// Stiffness `K_e` (N/m) and damping `B_e` (N·s/m), both finite, `≥ 0`.
    pub fn new(stiffness: f64, damping: f64) -> Result<Self, ContactError> {
        check_gain(stiffness, "stiffness")?;
        check_gain(damping, "damping")?;
        Ok(Self { stiffness, damping })
    }

    /// A spring with a known-valid constant stiffness.
    pub(crate) const fn spring_const(stiffness: f64) -> Self {
        Self {
            stiffness,
            damping: 0.0,
        }
    }

    /// A pure spring, `B_e = 0` (the paper's eq. (80)).
    pub fn spring(stiffness: f64) -> Result<Self, ContactError> {
        Self::new(stiffness, 0.0)
    }

    /// `K_e` (N/m).
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// `B_e` (N·s/m).
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// Magnitude of the normal force (N, `≥ 0`) for a penetration `depth`
    /// (m) changing at `penetration_rate` (m/s, positive when going deeper).
    /// Zero for `depth ≤ 0`.
    pub fn normal_force(&self, depth: f64, penetration_rate: f64) -> f64 {
        if depth <= 0.0 {
            return 0.0;
        }
        // `max` would also map NaN to 0; inputs from a `Contact` are finite.
        (self.stiffness * depth + self.damping * penetration_rate).max(0.0)
    }

    /// The force the environment exerts on the tool at `contact`.
    pub fn force(&self, contact: &Contact) -> ContactForce {
        let magnitude = self.normal_force(contact.depth, contact.penetration_rate());
        ContactForce {
            force: contact.normal.as_ref() * magnitude,
            point: contact.point,
        }
    }
}

fn check_gain(value: f64, what: &'static str) -> Result<(), ContactError> {
    check_scalar(value, what)?;
    if value < 0.0 {
        return Err(ContactError::NegativeGain { what, value });
    }
    Ok(())
}

/// A force (N, world frame) and the world point (m) it acts at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactForce {
    /// The force on the tool (N).
    pub force: Vector3<f64>,
    /// Where it acts (m).
    pub point: Point3<f64>,
}

impl ContactForce {
    /// Its moment (N·m) about `reference`: `(point − reference) × force`.
    pub fn moment_about(&self, reference: &Point3<f64>) -> Vector3<f64> {
        (self.point - reference).cross(&self.force)
    }
}

/// A wrench in world coordinates: a force (N) and a torque (N·m) about
/// `reference` (m).
///
/// For a geometric Jacobian `J` of the frame whose origin is `reference`
/// (linear rows first), the joint torques are `Jᵀ [force; torque]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Total force (N).
    pub force: Vector3<f64>,
    /// Total torque about `reference` (N·m).
    pub torque: Vector3<f64>,
    /// The point the torque is taken about (m).
    pub reference: Point3<f64>,
}

impl Wrench {
    /// The zero wrench about `reference`.
    pub fn zero(reference: Point3<f64>) -> Self {
        Self {
            force: Vector3::zeros(),
            torque: Vector3::zeros(),
            reference,
        }
    }

    /// Adds a point force.
    pub fn add(&mut self, f: &ContactForce) {
        self.force += f.force;
        self.torque += f.moment_about(&self.reference);
    }

    /// The same wrench with its torque taken about `reference`.
    pub fn about(&self, reference: Point3<f64>) -> Self {
        Self {
            force: self.force,
            torque: self.torque + (self.reference - reference).cross(&self.force),
            reference,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::UnitVector3;

    fn wall_contact(depth: f64, normal_velocity: f64) -> Contact {
        Contact {
            point: Point3::new(1.29 + depth, 0.2, 0.0),
            normal: UnitVector3::new_unchecked(-Vector3::x()),
            depth,
            normal_velocity,
        }
    }

    /// Eq. (80) with the paper's K_e = 1e5 N/m: 1 mm gives 100 N along −x,
    /// to 1e-12 relative.
    #[test]
    fn paper_spring_one_millimetre_is_one_hundred_newton() {
        let law = ContactLaw::spring(1.0e5).expect("valid");
        let f = law.force(&wall_contact(1.0e-3, 0.0));
        assert_relative_eq!(
            f.force,
            Vector3::new(-100.0, 0.0, 0.0),
            max_relative = 1e-12
        );
        assert_eq!(f.point, Point3::new(1.291, 0.2, 0.0));
    }

    /// F = K·d + B·ḋ: d = 2 mm, going deeper at 0.1 m/s, K = 1e5, B = 300
    /// gives 200 + 30 = 230 N (1e-12 relative).
    #[test]
    fn damping_adds_while_penetrating() {
        let law = ContactLaw::new(1.0e5, 300.0).expect("valid");
        let n = law.normal_force(2.0e-3, 0.1);
        assert_relative_eq!(n, 230.0, max_relative = 1e-12);
        let f = law.force(&wall_contact(2.0e-3, -0.1));
        assert_relative_eq!(f.force.x, -230.0, max_relative = 1e-12);
    }

    /// Separating at 2 m/s with d = 1 mm, K = 1e5, B = 300: K·d + B·ḋ =
    /// 100 − 600 < 0, the law clamps to exactly 0 (never pulls).
    #[test]
    fn never_pulls_when_separating_fast() {
        let law = ContactLaw::new(1.0e5, 300.0).expect("valid");
        assert_eq!(law.normal_force(1.0e-3, -2.0), 0.0);
        let f = law.force(&wall_contact(1.0e-3, 2.0));
        assert_eq!(f.force, Vector3::zeros());
        // Slower separation still pushes: 100 − 30 = 70 N.
        assert_relative_eq!(law.normal_force(1.0e-3, -0.1), 70.0, max_relative = 1e-12);
        // No penetration, no force whatever the rate.
        assert_eq!(law.normal_force(0.0, 10.0), 0.0);
        assert_eq!(law.normal_force(-1.0, 10.0), 0.0);
    }

    #[test]
    fn gains_are_validated() {
        assert!(matches!(
            ContactLaw::new(-1.0, 0.0),
            Err(ContactError::NegativeGain {
                what: "stiffness",
                ..
            })
        ));
        assert!(matches!(
            ContactLaw::new(1.0, -1.0),
            Err(ContactError::NegativeGain {
                what: "damping",
                ..
            })
        ));
        assert!(matches!(
            ContactLaw::new(f64::NAN, 0.0),
            Err(ContactError::NonFinite { .. })
        ));
        assert!(matches!(
            ContactLaw::new(1.0, f64::INFINITY),
            Err(ContactError::NonFinite { .. })
        ));
        // The paper's K_e = diag(1e5, 0) has a zero entry: allowed.
        assert!(ContactLaw::spring(0.0).is_ok());
    }

    /// Force (0, 0, −10) N at (1, 0, 0) about the origin: (1,0,0)×(0,0,−10)
    /// = (0, 10, 0) N·m; moved to (1, 0, 0) the torque vanishes (exact).
    #[test]
    fn wrench_moment_and_shift() {
        let f = ContactForce {
            force: Vector3::new(0.0, 0.0, -10.0),
            point: Point3::new(1.0, 0.0, 0.0),
        };
        let mut w = Wrench::zero(Point3::origin());
        w.add(&f);
        assert_eq!(w.force, Vector3::new(0.0, 0.0, -10.0));
        assert_eq!(w.torque, Vector3::new(0.0, 10.0, 0.0));
        let moved = w.about(Point3::new(1.0, 0.0, 0.0));
        assert_eq!(moved.torque, Vector3::zeros());
        assert_eq!(moved.force, w.force);
    }
}
