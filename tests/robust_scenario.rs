//! Robustness of the scenario reader (docs/reliability.md): property-based mutations of the
//! shipped scenarios (truncation, flipped bytes, NaN/±inf/enormous/negative/zero numbers,
//! duplicated and deleted lines, unknown keys), a YAML alias bomb, deep nesting and a 100 MB
//! file. Every input must give, within a bounded time and without a panic, either a scenario
//! that passes validation and sets up on the two-link arm (or fails setup with the field
//! named), or an error naming the file and the field or position.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::LazyLock;
use std::time::{Duration, Instant};

use mrimp::scenario;
use mrimp_dynamics::Model;
use proptest::prelude::*;
use proptest::test_runner::Config;

#[path = "../crates/mrimp-urdf/tests/mutate/mod.rs"]
mod mutate;
use mutate::{apply, mutation, numbers, Mutation, YAML_VALUES};

const TIME_BOUND: Duration = Duration::from_secs(3);

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

const NAMES: [&str; 3] = ["wall", "wall_robust", "stiffness_sweep"];

static SEEDS: LazyLock<Vec<String>> = LazyLock::new(|| {
    NAMES
        .iter()
        .map(|n| {
            std::fs::read_to_string(root().join(format!("scenarios/{n}.yaml")))
                .unwrap_or_else(|e| panic!("seed {n}: {e}"))
        })
        .collect()
});

static ROBOT: LazyLock<Model> = LazyLock::new(|| {
    match mrimp_urdf::load_robot(
        &root().join("robots/two_link.urdf"),
        None,
        mrimp_urdf::DriveRequirement::Required,
    ) {
        Ok(r) => r.model,
        Err(e) => panic!("{e}"),
    }
});

fn check_scenario(text: &str) -> Result<(), TestCaseError> {
    let path = PathBuf::from("scenarios/x.yaml");
    let start = Instant::now();
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        scenario::parse(text, &path).map(|f| {
            let sweep = f.sweep.clone().map(|s| {
                s.values
                    .iter()
                    .map(|v| scenario::with_sweep_value(&f, &path, &s.parameter, *v).map(|_| ()))
                    .collect::<Result<Vec<()>, _>>()
            });
            let setup = mrimp::setup::build(&f, &ROBOT).map(|_| ());
            (sweep, setup)
        })
    }))
    .map_err(|_| TestCaseError::fail("the scenario reader panicked"))?;
    let took = start.elapsed();
    prop_assert!(took < TIME_BOUND, "took {took:?}");
    match outcome {
        Err(e) => {
            let msg = e.to_string();
            prop_assert!(msg.starts_with("scenarios/x.yaml: "), "{msg}");
            // A field path, or the reader's line/column.
            prop_assert!(
                !e.field.is_empty() || msg.contains("line "),
                "unnamed error: {msg}"
            );
        }
        Ok((sweep, setup)) => {
            if let Some(Err(e)) = sweep {
                prop_assert!(!e.field.is_empty(), "unnamed sweep error: {e}");
            }
            if let Err(e) = setup {
                let msg = e.to_string();
                prop_assert!(!msg.is_empty(), "empty setup error");
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 300, failure_persistence: None, ..Config::default() })]

    #[test]
    fn mutated_scenarios_load_or_fail_with_a_named_error(
        seed in 0..NAMES.len(),
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let mut text = SEEDS[seed].clone();
        for m in &mutations {
            text = apply(&text, m, &YAML_VALUES, "  gizmo: 3");
        }
        check_scenario(&text)?;
    }
}

/// Every number of the wall scenario replaced by every special value (all of them).
#[test]
fn each_number_each_special_value() {
    let text = &SEEDS[0];
    let mut count = 0;
    for k in 0..numbers(text).len() {
        for (v, value) in YAML_VALUES.iter().enumerate() {
            let t = apply(text, &Mutation::Number(k, v), &YAML_VALUES, "");
            if let Err(e) = check_scenario(&t) {
                panic!("number {k} := {value:?}: {e}");
            }
            count += 1;
        }
    }
    assert!(count > 500, "only {count} inputs");
}

fn error_of(text: &str) -> String {
    scenario::parse(text, Path::new("s.yaml"))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default()
}

#[test]
fn a_name_that_leaves_the_output_directory_is_refused() {
    for name in ["..", ".", ".hidden", "../x"] {
        let text = SEEDS[0].replace("name: wall", &format!("name: \"{name}\""));
        let msg = error_of(&text);
        assert!(msg.starts_with("s.yaml: name: "), "{name}: {msg}");
    }
}

#[test]
fn sizes_that_would_exhaust_memory_or_time_are_refused() {
    for (from, to, field) in [
        ("substeps: 1 ", "substeps: 1000000000000 ", "substeps"),
        ("duration: 10.0", "duration: 1.0e5", "record_period"),
        (
            "drop_nominal_zeros: true",
            "drop_nominal_zeros: true\n    samples: 1000000000000",
            "controller.parameters.samples",
        ),
    ] {
        assert!(SEEDS[0].contains(from), "{from}");
        let msg = error_of(&SEEDS[0].replace(from, to));
        assert!(
            msg.starts_with(&format!("s.yaml: {field}: ")),
            "{to}: {msg}"
        );
    }
}

#[test]
fn a_yaml_alias_bomb_and_deep_nesting_are_refused_quickly() {
    let mut bomb = String::from("a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n");
    for k in 1..12 {
        let refs = vec![format!("*a{}", k - 1); 10].join(", ");
        bomb.push_str(&format!("a{k}: &a{k} [{refs}]\n"));
    }
    let deep = format!("name: {}{}\n", "[".repeat(100_000), "]".repeat(100_000));
    for text in [bomb, deep] {
        let start = Instant::now();
        let msg = error_of(&text);
        assert!(start.elapsed() < TIME_BOUND, "took {:?}", start.elapsed());
        assert!(
            msg.starts_with("s.yaml: ") && msg.contains("line "),
            "{}",
            &msg[..msg.len().min(300)]
        );
    }
}

#[test]
fn a_100_mb_scenario_is_refused_before_it_is_parsed() {
    let path = std::env::temp_dir().join(format!("mrimp-robust-{}-big.yaml", std::process::id()));
    let mut bytes = b"# ".to_vec();
    bytes.resize(100 << 20, b'x');
    let _ = std::fs::write(&path, &bytes);
    let start = Instant::now();
    let msg = scenario::load(&path)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    let _ = std::fs::remove_file(&path);
    assert!(start.elapsed() < TIME_BOUND, "took {:?}", start.elapsed());
    assert!(msg.contains("larger than 33554432 bytes"), "{msg}");
}
