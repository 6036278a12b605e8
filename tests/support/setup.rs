//! Helpers shared by the tests that build a plant and a law in process: robots and scenarios
//! from the repository, and a simulator started at rest.
//!
//! Included with `#[path = "support/setup.rs"] mod setup;`; each test file uses a subset,
//! hence the `dead_code` allowance.
#![allow(dead_code)]

use std::path::Path;

use mrimp_sim::{Plant, PlantState, Simulator};

/// The repository root (the root package's manifest directory).
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `robots/<name>.urdf` with its motor sidecar (drives required).
pub fn robot(name: &str) -> mrimp_urdf::Robot {
    mrimp_urdf::load_robot(
        &root().join(format!("robots/{name}.urdf")),
        None,
        mrimp_urdf::DriveRequirement::Required,
    )
    .unwrap_or_else(|e| panic!("robots/{name}.urdf: {e}"))
}

/// `scenarios/<name>.yaml`.
pub fn scenario(name: &str) -> mrimp::scenario::ScenarioFile {
    mrimp::scenario::load(&root().join(format!("scenarios/{name}.yaml")))
        .unwrap_or_else(|e| panic!("scenarios/{name}.yaml: {e}"))
}

/// A simulator of `plant` at rest at `q0` (q̇ = 0, I_a = 0), `substeps` plant steps per tick.
pub fn at_rest(plant: Plant, q0: Vec<f64>, substeps: usize) -> Simulator {
    let n = q0.len();
    let initial = PlantState {
        q: q0,
        qd: vec![0.0; n],
        current: vec![0.0; n],
    };
    Simulator::new(plant, initial, substeps).unwrap_or_else(|e| panic!("{e}"))
}
