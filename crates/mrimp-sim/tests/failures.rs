//! Divergence and setup errors: the run stops with a typed error naming time and quantity;
//! records delivered before stay delivered; the simulator keeps the last good state.

mod support;

use mrimp_contact::{Environment, ToolShape};
use mrimp_control::{ControlError, Controller, Measurement, Signals};
use mrimp_dynamics::{Drive, JointLimits, ModelBuilder};
use mrimp_sim::{
    substeps_for, Disturbance, Plant, PlantState, Quantity, RunawayBounds, SimError, Simulator,
};
use nalgebra::Vector3;
use support::*;

fn two_link_sim(substeps: usize) -> Simulator {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let plant = Plant::new(model, paper_wall(), ee, ToolShape::point(), vec![]).unwrap();
    let q0 = closed_form_ik(-0.059, 1.259, 1.0).to_vec();
    Simulator::new(plant, PlantState::at_rest(q0), substeps).unwrap()
}

/// A controller that outputs NaN on joint 1 from t = 0.05 s: the run stops at the tick of
/// t = 0.05 s with NonFinite(commanded voltage, joint 1); the 50 earlier records were
/// delivered; the state stays the (finite) state of t = 0.05 s.
#[test]
fn nan_controller_output_stops_the_run() {
    let mut sim = two_link_sim(2);
    let mut controller = FnController::new(2, 1e-3, |m: &Measurement<'_>, v: &mut [f64]| {
        v[0] = 1.0;
        v[1] = if m.time >= 0.05 - 1e-12 {
            f64::NAN
        } else {
            1.0
        };
    });
    let mut delivered = 0;
    let err = sim
        .run(&mut controller, 1.0, |_| delivered += 1)
        .unwrap_err();
    match err {
        SimError::NonFinite {
            time,
            last_good_time,
            quantity,
            joint,
            value,
        } => {
            assert_eq!(quantity, Quantity::CommandedVoltage);
            assert_eq!(joint, 1);
            assert!(value.is_nan());
            assert!((time - 0.05).abs() < 1e-12 && (last_good_time - 0.05).abs() < 1e-12);
        }
        ref other => panic!("unexpected {other}"),
    }
    assert_eq!(
        err.to_string(),
        "t = 0.050000 s: commanded voltage v[1] is NaN (last good state at t = 0.050000 s)"
    );
    assert_eq!(delivered, 50);
    assert_eq!(sim.ticks(), 50);
    assert!(sim.state().q.iter().all(|q| q.is_finite()));
    let summary = sim.summary();
    assert_eq!(summary.ticks, 50);
    assert_eq!(summary.steps, 100);
}

/// A plant-side blow-up: with the runaway bounds off, an absurd initial speed (1e300 rad/s)
/// overflows the Coriolis terms in the first substep: NonFinite naming the joint velocity at
/// t = h, last good time 0, and the state is restored to the initial one.
#[test]
fn non_finite_state_names_time_and_quantity() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let plant = Plant::new(model, Environment::new(), ee, ToolShape::point(), vec![]).unwrap();
    let initial = PlantState {
        q: vec![0.3, 1.0],
        qd: vec![1e300, 1e300],
        current: vec![0.0, 0.0],
    };
    let mut sim = Simulator::new(plant, initial.clone(), 4)
        .unwrap()
        .with_runaway_bounds(RunawayBounds::unbounded(2))
        .unwrap();
    let mut controller = constant(vec![0.0, 0.0], 1e-3);
    let err = sim.run(&mut controller, 1.0, |_| {}).unwrap_err();
    let SimError::NonFinite {
        time,
        last_good_time,
        quantity,
        ..
    } = err
    else {
        panic!("unexpected {err}");
    };
    assert_eq!(quantity, Quantity::JointVelocity);
    assert!((time - 2.5e-4).abs() < 1e-15, "{time}");
    assert_eq!(last_good_time, 0.0);
    let text = err.to_string();
    assert!(
        text.starts_with("t = 0.000250 s: joint velocity qd["),
        "{text}"
    );
    assert!(
        text.ends_with("is NaN (last good state at t = 0.000000 s)"),
        "{text}"
    );
    assert_eq!(sim.state(), initial);
    assert_eq!(sim.time(), 0.0);
}

/// Current runaway: a bang-bang controller reverses +40 V → −40 V at 0.5 s while the joint
/// runs near its no-load speed, so the back-EMF adds to the reversed supply and
/// |I| → (40 + 39)/1.6 ≈ 49 A within a few L/R. With the bound at 1.5× the stall current
/// (37.5 A) the run stops within 2 ms of the reversal, naming I[0]; every delivered record and
/// the kept state are below the bound.
#[test]
fn current_runaway_is_detected() {
    let model = one_link(table2_drive(), 0.2);
    let plant = Plant::new(
        model.clone(),
        Environment::new(),
        0,
        ToolShape::point(),
        vec![],
    )
    .unwrap();
    let mut sim = Simulator::new(plant, PlantState::at_rest(vec![0.0]), 4)
        .unwrap()
        .with_runaway_bounds(RunawayBounds::scaled(&model, 1.5, 10.0))
        .unwrap();
    assert_eq!(sim.runaway_bounds().current, vec![37.5]);
    let mut controller = FnController::new(1, 1e-4, |m: &Measurement<'_>, v: &mut [f64]| {
        v[0] = if m.time < 0.5 - 1e-9 { 40.0 } else { -40.0 };
    });
    let mut worst: f64 = 0.0;
    let err = sim
        .run(&mut controller, 2.0, |r| {
            worst = worst.max(r.current[0].abs())
        })
        .unwrap_err();
    let SimError::CurrentRunaway {
        time,
        joint,
        value,
        bound,
        last_good_time,
    } = err
    else {
        panic!("unexpected {err}");
    };
    assert_eq!(joint, 0);
    assert_eq!(bound, 37.5);
    assert!(value < -37.5);
    assert!(time > 0.5 && time < 0.502, "{time}");
    assert!((time - last_good_time - 2.5e-5).abs() < 1e-12);
    assert!(worst <= 37.5);
    assert!(sim.current()[0].abs() <= 37.5);
    assert!(err.to_string().contains("current I[0]"), "{err}");
}

/// Velocity runaway: without back-EMF and rotor damping nothing brakes the joint; 40 V gives
/// 25 A, 325 N·m on 1.5 kg·m² ≈ 217 rad/s², so a 50 rad/s bound trips at ≈ 0.23 s.
#[test]
fn velocity_runaway_is_detected() {
    let drive = Drive {
        back_emf_constant: 0.0,
        rotor_damping: 0.0,
        ..table2_drive()
    };
    let model = one_link(drive, 1.0);
    assert_eq!(
        RunawayBounds::for_model(&model).velocity,
        vec![f64::INFINITY]
    );
    let plant = Plant::new(model, Environment::new(), 0, ToolShape::point(), vec![]).unwrap();
    let bounds = RunawayBounds {
        current: vec![250.0],
        velocity: vec![50.0],
    };
    let mut sim = Simulator::new(plant, PlantState::at_rest(vec![0.0]), 1)
        .unwrap()
        .with_runaway_bounds(bounds)
        .unwrap();
    let mut controller = constant(vec![40.0], 1e-3);
    let err = sim.run(&mut controller, 5.0, |_| {}).unwrap_err();
    let SimError::VelocityRunaway { time, joint, .. } = err else {
        panic!("unexpected {err}");
    };
    assert_eq!(joint, 0);
    assert!(time > 0.2 && time < 0.26, "{time}");
    assert!(err.to_string().contains("joint velocity qd[0]"), "{err}");
}

struct Failing {
    signals: Signals,
    ticks: usize,
}

impl Controller for Failing {
    fn num_joints(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        1e-3
    }
    fn update(&mut self, m: &Measurement<'_>, v: &mut [f64]) -> Result<(), ControlError> {
        self.ticks += 1;
        if self.ticks > 3 {
            return Err(ControlError {
                time: m.time,
                message: "Jacobian is singular".into(),
            });
        }
        v.fill(0.0);
        Ok(())
    }
    fn signals(&self) -> &Signals {
        &self.signals
    }
}

/// A controller error at the 4th tick (t = 3 ms) is passed through with its message.
#[test]
fn controller_error_is_passed_through() {
    let mut sim = two_link_sim(1);
    let mut controller = Failing {
        signals: Signals::new(),
        ticks: 0,
    };
    let err = sim.run(&mut controller, 1.0, |_| {}).unwrap_err();
    let SimError::Controller {
        time, ref source, ..
    } = err
    else {
        panic!("unexpected {err}");
    };
    assert!((time - 0.003).abs() < 1e-15);
    assert_eq!(source.message, "Jacobian is singular");
    assert!(err.to_string().contains("Jacobian is singular"));
    assert!(std::error::Error::source(&err).is_some());
}

/// Setup errors are typed and say what is wrong.
#[test]
fn setup_errors() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let plant = |d: Vec<Disturbance>| {
        Plant::new(model.clone(), Environment::new(), ee, ToolShape::point(), d)
    };
    let msg = |r: Result<Plant, SimError>| r.unwrap_err().to_string();
    assert!(msg(plant(vec![Disturbance::None; 3])).contains("3 disturbances given for 2 joints"));
    let bad = Disturbance::Step {
        amplitude: f64::NAN,
        start: 1.0,
    };
    assert!(msg(plant(vec![bad, Disturbance::None])).contains("joint 'shoulder'"));
    assert!(msg(Plant::new(
        model.clone(),
        Environment::new(),
        7,
        ToolShape::point(),
        vec![]
    ))
    .contains("tool frame index 7"));
    // A model without drives.
    let no_drives = {
        let mut b = ModelBuilder::new("bare", "base");
        for j in model.joints() {
            b.add_joint(j.clone(), *model.inertia(b.len()));
        }
        for f in model.frames() {
            b.add_frame(f.clone());
        }
        b.build().unwrap()
    };
    let e = Plant::new(no_drives, Environment::new(), 0, ToolShape::point(), vec![]);
    assert!(msg(e).contains("has no drives"));
    // Wrong controller size, bad substep multiples, bad initial state.
    let mut sim = two_link_sim(1);
    let mut one = constant(vec![0.0], 1e-3);
    let err = sim.run(&mut one, 0.1, |_| {}).unwrap_err();
    assert!(
        err.to_string()
            .contains("controller drives 1 joints, the plant has 2"),
        "{err}"
    );
    assert_eq!(substeps_for(1e-3, 1e-4).unwrap(), 10);
    assert_eq!(substeps_for(1e-4, 1e-4).unwrap(), 1);
    assert!(substeps_for(1e-3, 3e-4)
        .unwrap_err()
        .to_string()
        .contains("not an integer multiple"));
    assert!(substeps_for(1e-4, 1e-3).is_err());
    let p = plant(vec![]).unwrap();
    assert!(Simulator::new(p.clone(), PlantState::at_rest(vec![0.0]), 1).is_err());
    assert!(Simulator::new(p.clone(), PlantState::at_rest(vec![0.0, f64::NAN]), 1).is_err());
    assert!(Simulator::new(p, PlantState::at_rest(vec![0.0, 0.0]), 0).is_err());
    let _ = (JointLimits::UNLIMITED, Vector3::<f64>::zeros());
}

/// A controller whose period changes between ticks stops the run with a setup error naming
/// both periods; the ticks before ran, and the simulator keeps the period it started with.
#[test]
fn a_changed_controller_period_is_an_error() {
    let mut sim = two_link_sim(1);
    let mut controller = constant(vec![1.0, -1.0], 1e-3);
    for _ in 0..3 {
        sim.step_tick(&mut controller).unwrap();
    }
    controller.period = 2e-3;
    let err = sim.step_tick(&mut controller).unwrap_err();
    assert!(matches!(err, SimError::Setup(_)), "{err}");
    assert!(
        err.to_string()
            .contains("controller period changed from 0.001 s to 0.002 s"),
        "{err}"
    );
    assert_eq!(sim.ticks(), 3);
    assert_eq!(sim.period(), Some(1e-3));
    // the same period again: the run goes on
    controller.period = 1e-3;
    sim.step_tick(&mut controller).unwrap();
    assert_eq!(sim.ticks(), 4);
}
