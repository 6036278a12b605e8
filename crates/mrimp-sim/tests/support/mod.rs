//! Shared test fixtures: the paper's two-link arm (Table 1, Table 2) built by hand, small
//! single-joint models, and trivial controllers.
#![allow(dead_code)]

use mrimp_contact::{paper, Environment};
use mrimp_control::{ControlError, Controller, Measurement, Signals};
use mrimp_dynamics::{
    Drive, Frame, Inertia, Joint, JointKind, JointLimits, Model, ModelBuilder, Transform,
};
use nalgebra::{Matrix3, Vector3};

pub const G: f64 = 9.81;
pub const L1: f64 = 1.0;
pub const M1: f64 = 15.0;
pub const M2: f64 = 6.0;
pub const I1: f64 = 5.0;
pub const I2: f64 = 2.0;

/// Table 2 of the paper.
pub fn table2_drive() -> Drive {
    Drive {
        resistance: 1.6,
        inductance: 0.001,
        back_emf_constant: 0.26,
        torque_constant: 0.26,
        rotor_inertia: 0.0002,
        rotor_damping: 0.001,
        gear_ratio: 0.02,
        voltage_limit: 40.0,
    }
}

/// The two-link elbow arm (copied from mrimp-dynamics/tests/two_link.rs), with a choice of
/// drive, gravity and elbow limits. Tool frame "ee" at the end of link 2.
pub fn two_link_with(drive: Drive, gravity: Vector3<f64>, elbow_limits: JointLimits) -> Model {
    let mut b = ModelBuilder::new("two_link", "base_link");
    let link = |mass: f64, izz: f64| {
        Inertia::from_com(
            mass,
            Vector3::new(0.5, 0.0, 0.0),
            Matrix3::from_diagonal(&Vector3::new(0.1, izz, izz)),
        )
    };
    let joint = |name: &str, body: &str, parent, x: f64, limits| Joint {
        name: name.into(),
        body_name: body.into(),
        kind: JointKind::Revolute,
        axis: Vector3::z(),
        parent,
        placement: Transform::from_translation(Vector3::new(x, 0.0, 0.0)),
        limits,
        damping: 0.0,
        friction: 0.0,
    };
    b.add_joint(
        joint("shoulder", "link1", None, 0.0, JointLimits::UNLIMITED),
        link(M1, I1),
    );
    b.add_joint(
        joint("elbow", "link2", Some(0), L1, elbow_limits),
        link(M2, I2),
    );
    b.add_frame(Frame {
        name: "ee".into(),
        body: Some(1),
        placement: Transform::from_translation(Vector3::new(1.0, 0.0, 0.0)),
    });
    b.gravity(gravity);
    b.build()
        .and_then(|m| m.with_drives(vec![drive; 2]))
        .expect("two-link model is valid")
}

/// The paper's arm: Table 1, Table 2, gravity −y.
pub fn two_link() -> Model {
    two_link_with(
        table2_drive(),
        Vector3::new(0.0, -G, 0.0),
        JointLimits::UNLIMITED,
    )
}

/// The paper's wall (x_e = 1.29 m, K_e = 1e5 N/m).
pub fn paper_wall() -> Environment {
    let mut env = Environment::new();
    env.push(paper::wall(), paper::law());
    env
}

/// One revolute joint about z carrying a body of inertia `izz` about the axis, no gravity.
/// Tool frame "ee" 1 m out along the body's x.
pub fn one_link(drive: Drive, izz: f64) -> Model {
    one_link_with_joint(drive, izz, 0.0, 0.0)
}

/// [`one_link`] with URDF joint `damping` and Coulomb `friction`.
pub fn one_link_with_joint(drive: Drive, izz: f64, damping: f64, friction: f64) -> Model {
    let mut b = ModelBuilder::new("one_link", "base");
    b.add_joint(
        Joint {
            name: "spin".into(),
            body_name: "rotor".into(),
            kind: JointKind::Revolute,
            axis: Vector3::z(),
            parent: None,
            placement: Transform::IDENTITY,
            limits: JointLimits::UNLIMITED,
            damping,
            friction,
        },
        Inertia::from_com(
            2.0,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(izz, izz, izz)),
        ),
    );
    b.add_frame(Frame {
        name: "ee".into(),
        body: Some(0),
        placement: Transform::from_translation(Vector3::new(1.0, 0.0, 0.0)),
    });
    b.gravity(Vector3::zeros());
    b.build()
        .and_then(|m| m.with_drives(vec![drive]))
        .expect("one-link model is valid")
}

/// One prismatic joint along world x moving a `mass` kg carriage (lead-screw drive, r in
/// m/rad); the tool frame "tip" is the carriage origin, at world (q, 1, 0). Gravity −y (no
/// effect along the axis).
pub fn slider(drive: Drive, mass: f64) -> Model {
    let mut b = ModelBuilder::new("slider", "base");
    b.add_joint(
        Joint {
            name: "slide".into(),
            body_name: "carriage".into(),
            kind: JointKind::Prismatic,
            axis: Vector3::x(),
            parent: None,
            placement: Transform::from_translation(Vector3::new(0.0, 1.0, 0.0)),
            limits: JointLimits::UNLIMITED,
            damping: 0.0,
            friction: 0.0,
        },
        Inertia::from_com(
            mass,
            Vector3::zeros(),
            Matrix3::from_diagonal(&Vector3::new(0.01, 0.01, 0.01)),
        ),
    );
    b.add_frame(Frame {
        name: "tip".into(),
        body: Some(0),
        placement: Transform::IDENTITY,
    });
    b.gravity(Vector3::new(0.0, -G, 0.0));
    b.build()
        .and_then(|m| m.with_drives(vec![drive]))
        .expect("slider model is valid")
}

/// A controller computing its voltages with a closure `f(measurement, voltages)`; counts its
/// calls and remembers their times (preallocated, up to `capacity`).
pub struct FnController<F> {
    pub f: F,
    pub n: usize,
    pub period: f64,
    pub signals: Signals,
    pub calls: usize,
    pub times: Vec<f64>,
}

impl<F: FnMut(&Measurement<'_>, &mut [f64])> FnController<F> {
    pub fn new(n: usize, period: f64, f: F) -> Self {
        let mut signals = Signals::new();
        signals.add("calls", "1");
        Self {
            f,
            n,
            period,
            signals,
            calls: 0,
            times: Vec::with_capacity(100_000),
        }
    }
}

impl<F: FnMut(&Measurement<'_>, &mut [f64])> Controller for FnController<F> {
    fn num_joints(&self) -> usize {
        self.n
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn update(&mut self, m: &Measurement<'_>, voltages: &mut [f64]) -> Result<(), ControlError> {
        self.calls += 1;
        if self.times.len() < self.times.capacity() {
            self.times.push(m.time);
        }
        self.signals.set(0, self.calls as f64);
        (self.f)(m, voltages);
        Ok(())
    }
    fn signals(&self) -> &Signals {
        &self.signals
    }
}

/// Constant voltages.
pub fn constant(
    voltages: Vec<f64>,
    period: f64,
) -> FnController<impl FnMut(&Measurement<'_>, &mut [f64])> {
    let n = voltages.len();
    FnController::new(n, period, move |_, v| v.copy_from_slice(&voltages))
}

/// Eqs. (78)–(79) of the paper (with atan2 for the quadrant), elbow sign `sign`.
pub fn closed_form_ik(x: f64, y: f64, sign: f64) -> [f64; 2] {
    let c2 = (x * x + y * y - 2.0) / 2.0;
    let q2 = sign * c2.acos();
    let q1 = y.atan2(x) - q2.sin().atan2(1.0 + q2.cos());
    [q1, q2]
}
