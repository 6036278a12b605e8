//! No allocation in the closed loop of every `controller.kind`, wrapped in sensor noise as a
//! sweep runs them: 5 000 ticks each on the two-link wall task, in contact, counted by a global
//! allocator (the laws built by `mrimp::setup::control_law`).

use std::path::Path;

use mrimp::scenario::{ControllerKind, SensorNoiseFile};
#[path = "support/setup.rs"]
mod setup;

use mrimp_sim::Plant;

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::count;

#[test]
fn every_controller_kind_with_noise_allocates_nothing_per_tick() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(root.join("scenarios/wall.yaml")).unwrap_or_default();
    // the wall where the tool arrives at ≈ 0.6 s, so that the counted ticks are in contact
    let text = text.replace("point: [1.29, 0.0, 0.0]", "point: [0.1, 0.0, 0.0]");
    let mut f =
        mrimp::scenario::parse(&text, Path::new("wall.yaml")).unwrap_or_else(|e| panic!("{e}"));
    f.sensor_noise = Some(SensorNoiseFile {
        q: 1e-5,
        qd: 1e-3,
        current: 1e-2,
        force: 0.5,
        seed: 5,
    });
    let robot = setup::robot("two_link");
    for kind in ControllerKind::ALL {
        f.controller.kind = kind;
        let s = mrimp::setup::build(&f, &robot.model).unwrap_or_else(|e| panic!("{e}"));
        let mut ctrl = mrimp::setup::control_law(
            &f,
            &s.model,
            s.controller,
            s.posture.clone(),
            s.manipulability_threshold,
        )
        .unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
        let plant = Plant::new(s.model, s.environment, s.tool_frame, s.tool, s.disturbances)
            .unwrap_or_else(|e| panic!("{e}"));
        let mut sim = setup::at_rest(plant, s.q0, 1);
        for _ in 0..5_000 {
            sim.step_tick(&mut *ctrl)
                .unwrap_or_else(|e| panic!("{}: {e}", kind.name()));
        }
        let mut contact_ticks = 0u32;
        let n = count(|| {
            for _ in 0..5_000 {
                let tick =
                    sim.step_tick_with(&mut *ctrl, |r| contact_ticks += u32::from(r.in_contact));
                if let Err(e) = tick {
                    panic!("{}: {e}", kind.name());
                }
            }
        });
        assert!(
            contact_ticks > 100,
            "{}: only {contact_ticks} of the counted ticks in contact",
            kind.name()
        );
        assert_eq!(n, 0, "{}: {n} allocations in 5 000 ticks", kind.name());
    }
}
