//! The `mrimp dynamics` states reader on arbitrary text. `src/states.rs` belongs to the binary,
//! so it is compiled into this target by path.
#![no_main]
use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use mrimp_dynamics::Model;

#[allow(dead_code)]
#[path = "../../src/states.rs"]
mod states;

static MODEL: LazyLock<Option<Model>> = LazyLock::new(|| {
    mrimp_urdf::parse_urdf_str(include_str!("../../robots/ur5.urdf"), "ur5")
        .ok()
        .map(|(m, _)| m)
});

fuzz_target!(|data: &[u8]| {
    if let (Ok(text), Some(model)) = (std::str::from_utf8(data), MODEL.as_ref()) {
        if let Ok(states) = states::parse_states_str(text, "fuzz.json", model) {
            for s in &states {
                assert!(s.q.iter().chain(&s.qd).chain(&s.qdd).all(|x| x.is_finite()));
            }
        }
    }
});
