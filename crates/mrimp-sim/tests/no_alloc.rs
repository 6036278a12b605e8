//! A control tick does not allocate.
//!
//! The workspace's counting global allocator (`tests/support/counting_alloc.rs`: it counts
//! the measuring thread only, so the test harness's own threads do not interfere) checks that 10 000 calls of `Simulator::step_tick` (and of `step_tick_with` with a
//! recording callback) perform zero heap allocations, in and out of contact with the paper's
//! wall, for a point tool and for an offset ball tool (which takes the rotation path), with a
//! step and a sine disturbance active.

#[path = "../../../tests/support/counting_alloc.rs"]
mod counting_alloc;
mod support;

use counting_alloc::count;
use mrimp_contact::{ContactLaw, ToolShape};
use mrimp_control::Measurement;
use mrimp_sim::{Disturbance, Plant, PlantState, Simulator};
use nalgebra::Isometry3;
use support::*;

#[test]
fn step_tick_does_not_allocate() {
    let tools = [
        ToolShape::point(),
        ToolShape::ball(0.02, Isometry3::translation(0.03, 0.01, 0.0)).unwrap(),
    ];
    for tool in tools {
        let model = two_link();
        let ee = model.frame_index("ee").unwrap();
        // A damped wall, so every stage also evaluates the tool velocity.
        let mut env = paper_wall();
        env.push(
            mrimp_contact::EnvShape::ball(0.2, nalgebra::Point3::new(1.5, 2.0, 0.0)).unwrap(),
            ContactLaw::new(1e4, 50.0).unwrap(),
        );
        let disturbances = vec![
            Disturbance::Step {
                amplitude: 4.0,
                start: 0.3,
            },
            Disturbance::Sine {
                amplitude: 1.0,
                frequency_hz: 3.0,
                phase: 0.0,
                start: 0.1,
            },
        ];
        let plant = Plant::new(model, env, ee, tool, disturbances).unwrap();
        let q0 = closed_form_ik(-0.059, 1.259, 1.0).to_vec();
        let mut sim = Simulator::new(plant, PlantState::at_rest(q0), 2).unwrap();
        let q_goal = closed_form_ik(1.30, 1.2, 1.0);
        let mut controller =
            FnController::new(2, 1e-4, move |m: &Measurement<'_>, v: &mut [f64]| {
                for i in 0..2 {
                    v[i] = 300.0 * (q_goal[i] - m.q[i]) - 30.0 * m.qd[i];
                }
            });
        let mut forces = vec![0.0; 10_000];
        let allocations = count(|| {
            for _ in 0..10_000 {
                sim.step_tick(&mut controller).unwrap();
            }
            for _ in 0..10_000 {
                sim.step_tick_with(&mut controller, |r| {
                    forces[r.tick as usize - 10_000] = r.contact_force[0];
                })
                .unwrap();
            }
        });
        assert_eq!(allocations, 0, "a tick allocated");
        // Self-check: the counter does see an allocation on this thread.
        assert!(count(|| drop(std::hint::black_box(Box::new(1u64)))) > 0);
        // The run really did touch the wall.
        assert!(!sim.events().is_empty(), "no contact event");
        assert!(forces.iter().any(|&f| f > 10.0), "no contact force");
    }
}
