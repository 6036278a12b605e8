//! Robustness of the `mrimp dynamics` states reader (docs/reliability.md): property-based
//! mutations of states files for the shipped robots (array and object forms), deep nesting,
//! huge arrays. Every input must give, within a bounded time and without a panic, either states
//! that are finite and of the model's size, or an error naming the file and the state, field,
//! element or position.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::LazyLock;
use std::time::{Duration, Instant};

use mrimp_dynamics::Model;
use proptest::prelude::*;
use proptest::test_runner::Config;

use super::parse_states_str;

#[path = "../../crates/mrimp-urdf/tests/mutate/mod.rs"]
mod mutate;
use mutate::{apply, mutation, numbers, Mutation};

const TIME_BOUND: Duration = Duration::from_secs(2);

/// JSON spellings for a replaced number (JSON has no NaN or infinity: these must be refused).
const JSON_VALUES: [&str; 16] = [
    "NaN",
    "Infinity",
    "-Infinity",
    "1e999",
    "-1e999",
    "-1",
    "0",
    "-0",
    "1e308",
    "1e-400",
    "123456789012345678901234567890",
    "\"1\"",
    "null",
    "[]",
    "{}",
    "",
];

static MODELS: LazyLock<Vec<Model>> = LazyLock::new(|| {
    ["two_link", "three_link", "prismatic_branch", "ur5", "panda"]
        .iter()
        .map(|n| {
            let path = format!("{}/robots/{n}.urdf", env!("CARGO_MANIFEST_DIR"));
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
            match mrimp_urdf::parse_urdf_str(&text, n) {
                Ok((m, _)) => m,
                Err(e) => panic!("{e}"),
            }
        })
        .collect()
});

/// A states file for `model`: one state in array form, one in object form with references.
fn seed(model: &Model) -> String {
    let n = model.nv();
    let arr = |k: f64| {
        let v: Vec<String> = (0..n)
            .map(|i| format!("{}", 0.1 * (i as f64 + k)))
            .collect();
        format!("[{}]", v.join(", "))
    };
    let obj = |k: f64| {
        let v: Vec<String> = model
            .joint_names()
            .enumerate()
            .map(|(i, j)| format!("\"{j}\": {}", -0.2 * (i as f64 + k)))
            .collect();
        format!("{{{}}}", v.join(", "))
    };
    format!(
        "[\n  {{\"q\": {}, \"qd\": {}, \"qdd\": {}}},\n  {{\"q\": {}, \"qd\": {}, \"qdd\": {}, \"qd_r\": {}, \"qdd_r\": {}}}\n]\n",
        arr(1.0),
        arr(2.0),
        arr(3.0),
        obj(1.0),
        obj(2.0),
        obj(3.0),
        arr(4.0),
        obj(5.0)
    )
}

fn check(text: &str, model: &Model) -> Result<(), TestCaseError> {
    let start = Instant::now();
    let out = catch_unwind(AssertUnwindSafe(|| parse_states_str(text, "s.json", model)))
        .map_err(|_| TestCaseError::fail("the states reader panicked"))?;
    prop_assert!(start.elapsed() < TIME_BOUND, "took {:?}", start.elapsed());
    match out {
        Ok(states) => {
            prop_assert!(!states.is_empty());
            for s in &states {
                for v in [&s.q, &s.qd, &s.qdd, &s.qd_r, &s.qdd_r] {
                    prop_assert_eq!(v.len(), model.nv());
                    prop_assert!(v.iter().all(|x| x.is_finite()), "non-finite state accepted");
                }
            }
        }
        Err(e) => {
            let msg = e.to_string();
            let rest = msg.strip_prefix("s.json: ").unwrap_or_default();
            let named = ["state ", "line ", "field '", "no state"]
                .iter()
                .any(|k| rest.starts_with(k));
            prop_assert!(named, "unnamed error: {msg}");
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(Config { cases: 400, failure_persistence: None, ..Config::default() })]

    #[test]
    fn mutated_states_parse_or_fail_with_a_named_error(
        robot in 0..5usize,
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let model = &MODELS[robot];
        let mut text = seed(model);
        for m in &mutations {
            text = apply(&text, m, &JSON_VALUES, "\"gizmo\": 3,");
        }
        check(&text, model)?;
    }
}

#[test]
fn each_number_each_special_value() {
    let mut count = 0;
    for model in MODELS.iter().take(3) {
        let text = seed(model);
        for k in 0..numbers(&text).len() {
            for (v, value) in JSON_VALUES.iter().enumerate() {
                let t = apply(&text, &Mutation::Number(k, v), &JSON_VALUES, "");
                if let Err(e) = check(&t, model) {
                    panic!("number {k} := {value:?}: {e}");
                }
                count += 1;
            }
        }
    }
    assert!(count > 500, "{count}");
}

#[test]
fn deep_nesting_and_huge_arrays_fail_quickly_and_named() {
    let model = &MODELS[0];
    let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
    let huge = format!(
        "[{{\"q\": [{}], \"qd\": [0, 0], \"qdd\": [0, 0]}}]",
        vec!["0"; 1_000_000].join(",")
    );
    for text in [deep, huge] {
        let start = Instant::now();
        let msg = parse_states_str(&text, "s.json", model)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(start.elapsed() < TIME_BOUND, "took {:?}", start.elapsed());
        assert!(
            msg.starts_with("s.json: line 1") || msg.starts_with("s.json: state 0"),
            "{}",
            &msg[..msg.len().min(300)]
        );
    }
}
