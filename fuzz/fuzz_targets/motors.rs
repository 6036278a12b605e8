//! The motor-sidecar reader on arbitrary text, for the two-link arm and the Panda.
#![no_main]
use std::sync::LazyLock;

use libfuzzer_sys::fuzz_target;
use mrimp_dynamics::Model;

static MODELS: LazyLock<Vec<Model>> = LazyLock::new(|| {
    [
        include_str!("../../robots/two_link.urdf"),
        include_str!("../../robots/panda.urdf"),
    ]
    .iter()
    .filter_map(|t| mrimp_urdf::parse_urdf_str(t, "seed").ok().map(|(m, _)| m))
    .collect()
});

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        for model in MODELS.iter() {
            if let Ok(drives) = mrimp_urdf::parse_motors_str(text, "fuzz.motors.yaml", model) {
                assert!(model.clone().with_drives(drives).is_ok());
            }
        }
    }
});
