//! Wall-clock time of the paper's wall scenario: two-link arm, wall at x = 1.29 m
//! (K_e = 1e5 N/m), +4 V step disturbance at 1.5 s, controller at 10 kHz with one RK4 substep
//! per tick, 10 s = 100 000 ticks, a cheap joint-PD voltage law pressing the tool 1 cm behind
//! the wall, and a callback that keeps one float per tick.
//!
//! `cargo test -p mrimp-sim --release --test timing -- --ignored --nocapture`

mod support;

use std::time::Instant;

use mrimp_contact::ToolShape;
use mrimp_control::Measurement;
use mrimp_sim::{Disturbance, Plant, PlantState, Simulator};
use support::*;

#[test]
#[ignore = "timing; run with --release -- --ignored --nocapture"]
fn paper_wall_scenario_100k_ticks() {
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let model = two_link();
        let ee = model.frame_index("ee").unwrap();
        let step = Disturbance::Step {
            amplitude: 4.0,
            start: 1.5,
        };
        let plant = Plant::new(model, paper_wall(), ee, ToolShape::point(), vec![step; 2]).unwrap();
        let q0 = closed_form_ik(-0.059, 1.259, 1.0).to_vec();
        let mut sim = Simulator::new(plant, PlantState::at_rest(q0), 1).unwrap();
        let q_goal = closed_form_ik(1.30, 1.3, 1.0);
        let mut controller =
            FnController::new(2, 1e-4, move |m: &Measurement<'_>, v: &mut [f64]| {
                for i in 0..2 {
                    v[i] = 300.0 * (q_goal[i] - m.q[i]) - 30.0 * m.qd[i];
                }
            });
        let mut force = Vec::with_capacity(100_000);
        let start = Instant::now();
        let summary = sim
            .run(&mut controller, 10.0, |r| force.push(r.contact_force[0]))
            .unwrap();
        let elapsed = start.elapsed().as_secs_f64();
        best = best.min(elapsed);
        assert_eq!(summary.ticks, 100_000);
        assert!(summary.contact_onset_time.is_some());
        println!(
            "100 000 ticks (400 000 derivative evaluations): {:.1} ms, {:.0} ns/tick; \
             contact at {:.4} s, peak {:.1} N, final {:.1} N",
            elapsed * 1e3,
            elapsed * 1e9 / 1e5,
            summary.contact_onset_time.unwrap(),
            summary.peak_contact_force,
            summary.final_contact_force[0],
        );
    }
    println!("best of 5: {:.1} ms", best * 1e3);
}

#[test]
#[ignore = "timing breakdown"]
fn breakdown() {
    use mrimp_dynamics::aba::forward_dynamics;
    use mrimp_dynamics::jacobian::frame_jacobian_from_kinematics;
    use mrimp_dynamics::kinematics::{forward_kinematics, frame_placement};
    use mrimp_dynamics::Data;
    use nalgebra::{Isometry3, Vector3};
    use std::hint::black_box;
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let env = paper_wall();
    let mut data = Data::new(&model);
    let q = closed_form_ik(1.2, 1.3, 1.0);
    let qd = [0.1, 0.2];
    let tau = [1.0, 2.0];
    let n = 400_000;
    let t = Instant::now();
    for _ in 0..n {
        black_box(forward_dynamics(
            &model,
            &mut data,
            black_box(&q),
            &qd,
            &tau,
        ));
    }
    println!("aba: {:.0} ns", t.elapsed().as_secs_f64() * 1e9 / n as f64);
    let t = Instant::now();
    for _ in 0..n {
        black_box(mrimp_dynamics::rnea::rnea(
            &model,
            &mut data,
            black_box(&q),
            &qd,
            &[0.0, 0.0],
        ));
    }
    println!("rnea: {:.0} ns", t.elapsed().as_secs_f64() * 1e9 / n as f64);
    let t = Instant::now();
    for _ in 0..n {
        mrimp_dynamics::crba::mass_matrix_from_kinematics(&model, &mut data);
        black_box(&data.mass_matrix);
    }
    println!(
        "crba from kinematics: {:.0} ns",
        t.elapsed().as_secs_f64() * 1e9 / n as f64
    );
    let t = Instant::now();
    for _ in 0..n {
        forward_kinematics(&model, &mut data, black_box(&q));
        black_box(frame_placement(&model, &data, ee));
    }
    println!("fk: {:.0} ns", t.elapsed().as_secs_f64() * 1e9 / n as f64);
    let t = Instant::now();
    for _ in 0..n {
        frame_jacobian_from_kinematics(&model, &mut data, black_box(ee));
    }
    println!("jac: {:.0} ns", t.elapsed().as_secs_f64() * 1e9 / n as f64);
    let tool = ToolShape::point();
    let pose = Isometry3::translation(1.2, 1.3, 0.0);
    let t = Instant::now();
    for _ in 0..n {
        black_box(
            env.wrench(&tool, black_box(&pose), &Vector3::zeros())
                .unwrap(),
        );
    }
    println!(
        "wrench: {:.0} ns",
        t.elapsed().as_secs_f64() * 1e9 / n as f64
    );
    let plant = Plant::new(model.clone(), paper_wall(), ee, tool, vec![]).unwrap();
    let mut ws = plant.workspace();
    let z = [q[0], q[1], 0.1, 0.2, 1.0, 2.0];
    let mut dz = [0.0; 6];
    let t = Instant::now();
    for _ in 0..n {
        plant
            .derivative_into(&mut ws, 0.1, black_box(&z), &[1.0, 2.0], &mut dz)
            .unwrap();
    }
    println!(
        "derivative: {:.0} ns",
        t.elapsed().as_secs_f64() * 1e9 / n as f64
    );
}
