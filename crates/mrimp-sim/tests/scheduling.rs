//! Zero-order hold and substeps, the pre-run substep check, records, events and the summary.

mod support;

use mrimp_contact::{ContactLaw, EnvShape, Environment, ToolShape};
use mrimp_control::Measurement;
use mrimp_sim::stability::fast_modes;
use mrimp_sim::{ContactEventKind, Plant, PlantState, SimError, Simulator, StepWarning};
use nalgebra::{Point3, Vector3};
use support::*;

fn paper_plant(env: Environment) -> (Plant, Vec<f64>) {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let plant = Plant::new(model, env, ee, ToolShape::point(), vec![]).unwrap();
    (plant, closed_form_ik(-0.059, 1.259, 1.0).to_vec())
}

/// A voltage that changes every tick (so a missing hold shows).
fn alternating(m: &Measurement<'_>, v: &mut [f64]) {
    let k = (m.time / 1e-3).round() as i64;
    let s = if k % 2 == 0 { 1.0 } else { -1.0 };
    v[0] = 20.0 * s;
    v[1] = -10.0 * s + 5.0;
}

/// The controller is called exactly once per period, at t_k = k·T (bit-exact), one record per
/// tick at the same times, and the plant takes k substeps per tick.
#[test]
fn controller_runs_once_per_period_and_plant_takes_k_substeps() {
    for k in [1usize, 3, 7] {
        let (plant, q0) = paper_plant(Environment::new());
        let mut sim = Simulator::new(plant, PlantState::at_rest(q0), k).unwrap();
        let mut controller = FnController::new(2, 1e-3, alternating);
        let mut record_times = Vec::new();
        let summary = sim
            .run(&mut controller, 0.1, |r| record_times.push(r.time))
            .unwrap();
        assert_eq!(controller.calls, 100);
        let expected: Vec<f64> = (0..100).map(|i| i as f64 * 1e-3).collect();
        assert_eq!(controller.times, expected);
        assert_eq!(record_times, expected);
        assert_eq!(summary.ticks, 100);
        assert_eq!(summary.steps, 100 * k as u64);
        assert_eq!(sim.steps(), 100 * k as u64);
        assert!((summary.simulated_time - 0.1).abs() < 1e-15);
        assert!((summary.substep - 1e-3 / k as f64).abs() < 1e-18);
    }
}

/// Substeps refine the integration of the same held voltage: against k = 64, the error of
/// k = 1, 2, 4, 8, 16 substeps (1 kHz ticks, a voltage switching every tick, 0.3 s) falls by
/// ≥ 12× per halving from k = 2 on (RK4's h⁴; measured 1.1, 3.7e-2, 1.6e-3, 8.7e-5, 5.0e-6,
/// dominated by the current transient after each voltage jump). A plant that did not hold the
/// voltage over all substeps of a tick would not converge.
#[test]
fn substeps_converge_to_the_same_zero_order_hold_trajectory() {
    let run = |k: usize| {
        let (plant, q0) = paper_plant(Environment::new());
        let mut sim = Simulator::new(plant, PlantState::at_rest(q0), k).unwrap();
        let mut controller = FnController::new(2, 1e-3, alternating);
        sim.run(&mut controller, 0.3, |_| {}).unwrap();
        sim.state()
    };
    let fine = run(64);
    let diff = |a: &PlantState| {
        a.q.iter()
            .zip(&fine.q)
            .chain(a.qd.iter().zip(&fine.qd))
            .chain(a.current.iter().zip(&fine.current))
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f64, f64::max)
    };
    let errors: Vec<f64> = [1, 2, 4, 8, 16].iter().map(|&k| diff(&run(k))).collect();
    for pair in errors[1..].windows(2) {
        assert!(pair[0] / pair[1] > 12.0, "errors {errors:?}");
    }
    assert!(errors[4] < 1e-5, "errors {errors:?}");
    assert!(
        fine.current.iter().any(|i| i.abs() > 1.0),
        "currents must be exercised"
    );
}

/// The pre-run check: the paper's arm at 10 kHz with one substep has no warning (h·R/L = 0.16);
/// at 1 kHz the drives are flagged as inaccurate (h·rate ≈ 1.6) but stable; at 200 Hz as
/// unstable (h·rate ≈ 8), and such a run does blow up. The drive's fastest rate is ≈ R/L
/// (1569 1/s measured: R/L = 1600 minus the back-EMF coupling).
#[test]
fn substep_check_flags_coarse_substeps_for_the_drives() {
    let (plant, q0) = paper_plant(mrimp_contact::Environment::new());
    let modes = fast_modes(&plant, &q0);
    // R/L = 1600 1/s, lowered slightly by the back-EMF coupling.
    for rate in &modes.drive_rates {
        assert!((rate - 1600.0).abs() < 0.05 * 1600.0, "drive rate {rate}");
    }
    let mut sim = Simulator::new(plant, PlantState::at_rest(q0.clone()), 1).unwrap();
    assert!(sim
        .preflight(&constant(vec![0.0; 2], 1e-4))
        .unwrap()
        .is_empty());

    let (plant, _) = paper_plant(Environment::new());
    let mut sim = Simulator::new(plant, PlantState::at_rest(q0.clone()), 1).unwrap();
    let warnings = sim.preflight(&constant(vec![0.0; 2], 1e-3)).unwrap();
    assert_eq!(warnings.len(), 2);
    for w in &warnings {
        let StepWarning::Drive {
            h_rate,
            unstable,
            electrical_time_constant,
            ..
        } = w
        else {
            panic!("{w}");
        };
        assert!((h_rate - 1.57).abs() < 0.05 && !unstable, "{w}");
        assert!((electrical_time_constant - 6.25e-4).abs() < 1e-15);
        assert!(w.to_string().contains("inaccurately"), "{w}");
    }

    let (plant, _) = paper_plant(Environment::new());
    let mut sim = Simulator::new(plant, PlantState::at_rest(q0), 1).unwrap();
    let mut coarse = constant(vec![0.0; 2], 5e-3);
    let warnings = sim.preflight(&coarse).unwrap();
    assert!(warnings
        .iter()
        .all(|w| matches!(w, StepWarning::Drive { unstable: true, .. })));
    assert!(warnings[0].to_string().contains("stability limit"));
    let err = sim.run(&mut coarse, 2.0, |_| {}).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::CurrentRunaway { .. } | SimError::NonFinite { .. }
        ),
        "{err}"
    );
}

/// Contact: the paper's wall (K_e = 1e5 N/m) is far from stiff at h = 0.1 ms: against the
/// smallest effective mass at the initial configuration (≈ 4 kg) ω ≈ 158 rad/s, h·ω ≈ 0.016.
/// A 1e10 N/m wall (ω ≈ 5e4 rad/s, h·ω ≈ 5) is flagged unstable at the same substep. The warnings are
/// also in the run summary.
#[test]
fn substep_check_flags_a_stiff_wall() {
    let (plant, q0) = paper_plant(paper_wall());
    let modes = fast_modes(&plant, &q0);
    assert!(modes.min_effective_mass > 0.5 && modes.min_effective_mass < 20.0);
    let omega = modes.contact_rates[0];
    assert!(omega > 100.0 && omega < 300.0, "contact rate {omega}");
    let mut env = Environment::new();
    env.push(
        EnvShape::half_space(Point3::new(1.29, 0.0, 0.0), -Vector3::x()).unwrap(),
        ContactLaw::spring(1e10).unwrap(),
    );
    let (plant, q0) = paper_plant(env);
    let mut sim = Simulator::new(plant, PlantState::at_rest(q0), 1).unwrap();
    let mut controller = constant(vec![0.0; 2], 1e-4);
    let summary = sim.run(&mut controller, 1e-3, |_| {}).unwrap();
    assert_eq!(summary.warnings.len(), 1);
    let StepWarning::Contact {
        unstable,
        shape,
        stiffness,
        ..
    } = &summary.warnings[0]
    else {
        panic!("{}", summary.warnings[0]);
    };
    assert!(*unstable && *shape == 0 && *stiffness == 1e10);
}

/// Records and summary of a run that presses the tool into the paper's wall with a joint PD
/// voltage law: records carry F_e = K_e·depth along +x, the tool position equals the
/// two-link forward kinematics and its velocity J q̇; the first contact onset lies in the
/// tick interval before the first in-contact record and on a substep boundary; events in the
/// records equal the summary's; the summary's peak force and current range bound every
/// record.
#[test]
fn records_events_and_summary_of_a_wall_contact() {
    let (plant, q0) = paper_plant(paper_wall());
    let k = 4;
    let mut sim = Simulator::new(plant, PlantState::at_rest(q0), k).unwrap();
    let q_goal = closed_form_ik(1.30, 1.2, 1.0);
    let mut controller = FnController::new(2, 1e-3, move |m: &Measurement<'_>, v: &mut [f64]| {
        for i in 0..2 {
            v[i] = 300.0 * (q_goal[i] - m.q[i]) - 30.0 * m.qd[i];
        }
    });
    let mut first_contact_record = None;
    let mut events = Vec::new();
    let mut max_force: f64 = 0.0;
    let (mut i_min, mut i_max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let summary = sim
        .run(&mut controller, 2.0, |r| {
            let (q, qd) = (r.q, r.qd);
            let (c1, s1) = (q[0].cos(), q[0].sin());
            let (c12, s12) = ((q[0] + q[1]).cos(), (q[0] + q[1]).sin());
            let p = [c1 + c12, s1 + s12, 0.0];
            let v = [
                -(s1 + s12) * qd[0] - s12 * qd[1],
                (c1 + c12) * qd[0] + c12 * qd[1],
                0.0,
            ];
            for a in 0..3 {
                assert!((r.tool_position[a] - p[a]).abs() < 1e-12);
                assert!((r.tool_velocity[a] - v[a]).abs() < 1e-11);
            }
            let depth = (p[0] - 1.29).max(0.0);
            assert_eq!(r.in_contact, depth > 0.0);
            assert!((r.contact_force[0] - 1e5 * depth).abs() < 1e-8);
            assert_eq!((r.contact_force[1], r.contact_force[2]), (0.0, 0.0));
            assert!((r.max_depth - depth).abs() < 1e-13);
            if r.in_contact && first_contact_record.is_none() {
                first_contact_record = Some(r.time);
            }
            events.extend_from_slice(r.events);
            max_force = max_force.max(r.contact_force[0]);
            for j in 0..2 {
                i_min[j] = i_min[j].min(r.current[j]);
                i_max[j] = i_max[j].max(r.current[j]);
            }
            assert_eq!(r.signals.len(), 1);
        })
        .unwrap();
    let t_first = first_contact_record.expect("the tool reaches the wall");
    let onset = summary.contact_onset_time.unwrap();
    assert!(
        onset > t_first - 1e-3 - 1e-12 && onset <= t_first + 1e-12,
        "{onset} vs {t_first}"
    );
    let h = 1e-3 / k as f64;
    assert!(((onset / h).round() * h - onset).abs() < 1e-12);
    assert_eq!(summary.contact_events[0].kind, ContactEventKind::Onset);
    assert_eq!(summary.contact_events[0].time, onset);
    // Events after the last record are reported by the final evaluation only.
    assert!(summary.contact_events.starts_with(&events));
    assert!(
        summary.peak_contact_force >= max_force && summary.peak_contact_force < 1.5 * max_force
    );
    assert!(
        summary.peak_contact_force > 50.0,
        "peak {}",
        summary.peak_contact_force
    );
    for j in 0..2 {
        assert!(summary.min_current[j] <= i_min[j] && summary.max_current[j] >= i_max[j]);
    }
    assert!(summary.final_in_contact);
    assert!(summary.final_contact_force[0] > 0.0);
    assert_eq!(summary.events_dropped, 0);
}
