//! A control tick does not allocate.
//!
//! A counting global allocator (per thread, so the test harness's own threads do not
//! interfere) checks that 10 000 calls of `Simulator::step_tick` (and of `step_tick_with` with a
//! recording callback) perform zero heap allocations, in and out of contact with the paper's
//! wall, for a point tool and for an offset ball tool (which takes the rotation path), with a
//! step and a sine disturbance active.

mod support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use mrimp_contact::{ContactLaw, ToolShape};
use mrimp_control::Measurement;
use mrimp_sim::{Disturbance, Plant, PlantState, Simulator};
use nalgebra::Isometry3;
use support::*;

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

// SAFETY: forwards to `System`; the counter is a const-initialised thread-local `Cell`, which
// does not allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: same contract as the caller's.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        // SAFETY: same contract as the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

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
        let before = allocations();
        for _ in 0..10_000 {
            sim.step_tick(&mut controller).unwrap();
        }
        for _ in 0..10_000 {
            sim.step_tick_with(&mut controller, |r| {
                forces[r.tick as usize - 10_000] = r.contact_force[0];
            })
            .unwrap();
        }
        let after = allocations();
        assert_eq!(after - before, 0, "a tick allocated");
        // Self-check: the counter does see an allocation on this thread.
        let boxed = std::hint::black_box(Box::new(1u64));
        assert!(allocations() > after, "counting allocator is not counting");
        drop(boxed);
        // The run really did touch the wall.
        assert!(!sim.events().is_empty(), "no contact event");
        assert!(forces.iter().any(|&f| f > 10.0), "no contact force");
    }
}
