//! Robustness of the URDF loader and the motor-sidecar reader against mutated input
//! (docs/reliability.md): property-based mutations of the shipped robots (truncation, flipped
//! bytes, NaN/±inf/enormous/negative/zero numbers, duplicated elements and keys, unknown
//! elements) and hand-built hostile files (1000-joint chains and stars, deep nesting, an XML
//! entity bomb, a YAML alias bomb, a 100 MB file).
//!
//! Every input must give, within a bounded time and without a panic, either a model that is
//! physically valid (finite, positive-definite mass matrix at q = 0) or an error whose message
//! names the file and the element or field concerned.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::LazyLock;
use std::time::{Duration, Instant};

use mrimp_dynamics::crba::mass_matrix;
use mrimp_dynamics::{Data, Model};
use mrimp_urdf::{load_urdf, parse_motors_str, parse_urdf_str};
use proptest::prelude::*;
use proptest::test_runner::Config;

/// Upper bound on the time one mutated input may take (generous for a loaded 2-core machine;
/// the largest seed, the Panda, loads in about a millisecond).
const TIME_BOUND: Duration = Duration::from_secs(2);

fn robots() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

struct Seed {
    name: &'static str,
    urdf: String,
    motors: String,
    model: Model,
}

const NAMES: [&str; 5] = ["two_link", "three_link", "prismatic_branch", "ur5", "panda"];

static SEEDS: LazyLock<Vec<Seed>> = LazyLock::new(|| {
    NAMES
        .iter()
        .map(|name| {
            let read = |ext: &str| {
                std::fs::read_to_string(robots().join(format!("{name}.{ext}")))
                    .unwrap_or_else(|e| panic!("seed {name}.{ext}: {e}"))
            };
            let urdf = read("urdf");
            let model = match parse_urdf_str(&urdf, name) {
                Ok((m, _)) => m,
                Err(e) => panic!("seed {name} does not load: {e}"),
            };
            Seed {
                name,
                urdf,
                motors: read("motors.yaml"),
                model,
            }
        })
        .collect()
});

// ---- mutations ----------------------------------------------------------------------------

mod mutate;
use mutate::{apply, mutation, numbers, Mutation, URDF_VALUES, YAML_VALUES};

// ---- oracles ------------------------------------------------------------------------------

/// Runs `f` and fails the property on a panic or when it takes longer than [`TIME_BOUND`].
fn guarded<T>(what: &str, f: impl FnOnce() -> T) -> Result<T, TestCaseError> {
    let start = Instant::now();
    let out = catch_unwind(AssertUnwindSafe(f))
        .map_err(|_| TestCaseError::fail(format!("{what}: the loader panicked")))?;
    let took = start.elapsed();
    prop_assert!(took < TIME_BOUND, "{what}: took {took:?}");
    Ok(out)
}

/// An accepted model must be physically valid: finite inertias and placements, and a finite,
/// symmetric positive-definite mass matrix at q = 0.
fn check_model(model: &Model) -> Result<(), TestCaseError> {
    for (i, inertia) in model.inertias().iter().enumerate() {
        let finite = inertia.mass.is_finite()
            && inertia.first_moment.iter().all(|x| x.is_finite())
            && inertia.rot_inertia.iter().all(|x| x.is_finite());
        prop_assert!(finite, "body {i}: non-finite inertia accepted: {inertia:?}");
    }
    for j in model.joints() {
        let p = &j.placement;
        let finite = p.rot.iter().chain(p.trans.iter()).all(|x| x.is_finite())
            && j.axis.iter().all(|x| x.is_finite());
        prop_assert!(finite, "joint '{}': non-finite placement accepted", j.name);
    }
    let mut data = Data::new(model);
    let q = vec![0.0; model.nv()];
    let m = mass_matrix(model, &mut data, &q).clone();
    prop_assert!(
        m.iter().all(|x| x.is_finite()),
        "non-finite mass matrix accepted"
    );
    prop_assert!(
        m.clone().cholesky().is_some(),
        "mass matrix accepted that is not positive definite: {m}"
    );
    Ok(())
}

/// A rejected input must be named: the message starts with the file and then says which
/// element, field or position (line/column) is wrong.
fn check_error(message: &str, source: &str) -> Result<(), TestCaseError> {
    let rest = message.strip_prefix(&format!("{source}: "));
    prop_assert!(
        rest.is_some(),
        "error does not start with the file: {message}"
    );
    let rest = rest.unwrap_or_default();
    let named = [
        "link '",
        "joint '",
        "joints:",
        "defaults:",
        "line ",
        "<",
        "field",
        "element",
        "attribute",
        "the URDF",
        "several root links",
        "cycle",
        "cannot read",
        "bytes",
    ]
    .iter()
    .any(|k| rest.contains(k));
    prop_assert!(named, "error names no element or position: {message}");
    Ok(())
}

fn check_urdf(text: &str, source: &str) -> Result<(), TestCaseError> {
    match guarded(source, || parse_urdf_str(text, source))? {
        Ok((model, _)) => check_model(&model),
        Err(e) => check_error(&e.to_string(), source),
    }
}

fn check_motors(text: &str, source: &str, model: &Model) -> Result<(), TestCaseError> {
    match guarded(source, || parse_motors_str(text, source, model))? {
        Ok(drives) => {
            prop_assert_eq!(drives.len(), model.nv());
            for d in &drives {
                prop_assert_eq!(d.validate(), Ok(()));
            }
            // What the simulator derives from the drives (reflected rotor inertia J_m/r², …)
            // must be finite too.
            match model.clone().with_drives(drives) {
                Ok(m) => {
                    prop_assert!(
                        m.armature()
                            .iter()
                            .chain(m.rotor_damping())
                            .all(|x| x.is_finite()),
                        "non-finite reflected rotor inertia or damping accepted"
                    );
                    Ok(())
                }
                Err(e) => Err(TestCaseError::fail(format!(
                    "accepted drives the model rejects: {e}"
                ))),
            }
        }
        Err(e) => check_error(&e.to_string(), source),
    }
}

const CASES: u32 = 400;

proptest! {
    #![proptest_config(Config { cases: CASES, failure_persistence: None, ..Config::default() })]

    #[test]
    fn mutated_urdfs_load_or_fail_with_a_named_error(
        seed in 0..NAMES.len(),
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let s = &SEEDS[seed];
        let mut text = s.urdf.clone();
        for m in &mutations {
            text = apply(&text, m, &URDF_VALUES, "<gadget size=\"-1\"><widget/></gadget>");
        }
        check_urdf(&text, &format!("robots/{}.urdf", s.name))?;
    }

    #[test]
    fn every_number_of_every_urdf_replaced(seed in 0..NAMES.len(), k in any::<usize>(), v in 0..URDF_VALUES.len()) {
        let s = &SEEDS[seed];
        let text = apply(&s.urdf, &Mutation::Number(k, v), &URDF_VALUES, "");
        check_urdf(&text, "x.urdf")?;
    }

    #[test]
    fn mutated_sidecars_load_or_fail_with_a_named_error(
        seed in 0..NAMES.len(),
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let s = &SEEDS[seed];
        let mut text = s.motors.clone();
        for m in &mutations {
            text = apply(&text, m, &YAML_VALUES, "  gizmo: 3");
        }
        check_motors(&text, &format!("robots/{}.motors.yaml", s.name), &s.model)?;
    }

    #[test]
    fn every_number_of_every_sidecar_replaced(seed in 0..NAMES.len(), k in any::<usize>(), v in 0..YAML_VALUES.len()) {
        let s = &SEEDS[seed];
        let text = apply(&s.motors, &Mutation::Number(k, v), &YAML_VALUES, "");
        check_motors(&text, "x.motors.yaml", &s.model)?;
    }
}

// ---- exhaustive numeric replacement -------------------------------------------------------

/// Every number of the two-link URDF and of every shipped sidecar replaced by every special
/// value: not sampled, all of them (about 2500 loads; the larger URDFs are sampled above).
#[test]
fn each_number_each_special_value() {
    let mut count = 0usize;
    for s in SEEDS.iter() {
        let urdf_numbers = if s.name == "two_link" {
            numbers(&s.urdf).len()
        } else {
            0
        };
        for k in 0..urdf_numbers {
            for (v, value) in URDF_VALUES.iter().enumerate() {
                let text = apply(&s.urdf, &Mutation::Number(k, v), &URDF_VALUES, "");
                if let Err(e) = check_urdf(&text, "x.urdf") {
                    panic!("{}: number {k} := {value:?}: {e}", s.name);
                }
                count += 1;
            }
        }
        for k in 0..numbers(&s.motors).len() {
            for (v, value) in YAML_VALUES.iter().enumerate() {
                let text = apply(&s.motors, &Mutation::Number(k, v), &YAML_VALUES, "");
                if let Err(e) = check_motors(&text, "x.motors.yaml", &s.model) {
                    panic!("{}: number {k} := {value:?}: {e}", s.name);
                }
                count += 1;
            }
        }
    }
    assert!(count > 1000, "only {count} inputs");
}

// ---- hand-built hostile inputs ------------------------------------------------------------

fn link_xml(name: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="0.1 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>"#
    )
}

fn joint_xml(name: &str, parent: &str, child: &str) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>"#
    )
}

/// A URDF with `n` moving joints, as a chain (each link the parent of the next) or a star
/// (every link a child of the base).
fn big_tree(n: usize, chain: bool) -> String {
    let mut s = String::from("<robot name=\"big\">");
    s.push_str(&link_xml("l0"));
    for i in 1..=n {
        s.push_str(&link_xml(&format!("l{i}")));
        let parent = if chain {
            format!("l{}", i - 1)
        } else {
            "l0".to_owned()
        };
        s.push_str(&joint_xml(&format!("j{i}"), &parent, &format!("l{i}")));
    }
    s.push_str("</robot>");
    s
}

fn timed<T>(what: &str, bound: Duration, f: impl FnOnce() -> T) -> T {
    let start = Instant::now();
    let out = f();
    let took = start.elapsed();
    assert!(took < bound, "{what} took {took:?} (bound {bound:?})");
    out
}

#[test]
fn a_thousand_joints_deep_or_wide_load_quickly() {
    for chain in [true, false] {
        let text = big_tree(1000, chain);
        let what = if chain {
            "1000-joint chain"
        } else {
            "1000-joint star"
        };
        let model = timed(what, Duration::from_secs(5), || {
            parse_urdf_str(&text, "big.urdf")
        });
        let model = model
            .map(|(m, _)| m)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(model.nv(), 1000);
        let deepest = model.ancestors(999).len();
        assert_eq!(deepest, if chain { 1000 } else { 1 }, "{what}");
    }
}

#[test]
fn a_cycle_through_a_thousand_joints_is_named() {
    // l1 → … → l1000 → l1: no root among them; the base l0 alone is a root.
    let mut text = big_tree(1000, true).replace("</robot>", "");
    text = text.replace(
        r#"<parent link="l0"/><child link="l1"/>"#,
        r#"<parent link="l1000"/><child link="l1"/>"#,
    );
    text.push_str("</robot>");
    let msg = timed("1000-joint cycle", Duration::from_secs(5), || {
        parse_urdf_str(&text, "cycle.urdf")
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    });
    assert!(
        msg.starts_with("cycle.urdf: the joints form a cycle: link 'l1' -> joint 'j2'")
            || msg.contains("cycle"),
        "{}",
        &msg[..msg.len().min(300)]
    );
}

#[test]
fn deep_nesting_is_refused_without_recursion() {
    for depth in [100, 100_000] {
        let mut text = String::from("<robot name=\"r\"><link name=\"a\">");
        text.push_str(&"<visual>".repeat(depth));
        let msg = timed("deep nesting", Duration::from_secs(5), || {
            parse_urdf_str(&text, "deep.urdf")
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        });
        assert!(
            msg.starts_with("deep.urdf: link 'a' <visual>")
                && msg.contains("nested more than 64 levels"),
            "{msg}"
        );
    }
}

#[test]
fn an_entity_expansion_bomb_is_refused_unexpanded() {
    // "Billion laughs": ten levels of ten references each would expand to 10¹⁰ copies.
    let mut dtd = String::from("<!DOCTYPE robot [\n<!ENTITY e0 \"lol\">\n");
    for k in 1..10 {
        let refs = format!("&e{};", k - 1).repeat(10);
        dtd.push_str(&format!("<!ENTITY e{k} \"{refs}\">\n"));
    }
    dtd.push_str("]>\n");
    let text = format!(
        "<?xml version=\"1.0\"?>\n{dtd}<robot name=\"&e9;\">{}</robot>",
        link_xml("a")
    );
    let msg = timed("entity bomb", Duration::from_secs(2), || {
        parse_urdf_str(&text, "bomb.urdf")
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    });
    assert!(
        msg.starts_with("bomb.urdf: malformed XML at line 14") && msg.contains("<!DOCTYPE>"),
        "{msg}"
    );
    assert!(msg.len() < 500, "the error is {} bytes long", msg.len());
}

#[test]
fn a_yaml_alias_bomb_is_refused() {
    let s = &SEEDS[0];
    let mut text = String::from("a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n");
    for k in 1..12 {
        let refs = vec![format!("*a{}", k - 1); 10].join(", ");
        text.push_str(&format!("a{k}: &a{k} [{refs}]\n"));
    }
    text.push_str(&s.motors);
    let msg = timed("alias bomb", Duration::from_secs(2), || {
        parse_motors_str(&text, "bomb.motors.yaml", &s.model)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    });
    assert!(msg.starts_with("bomb.motors.yaml: "), "{msg}");
    assert!(msg.contains("line "), "{msg}");
}

fn temp_file(name: &str, size: usize, fill: u8) -> PathBuf {
    let path = std::env::temp_dir().join(format!("mrimp-robust-{}-{name}", std::process::id()));
    let mut bytes = b"<robot name=\"r\"><!-- ".to_vec();
    bytes.resize(size, fill);
    if let Err(e) = std::fs::write(&path, &bytes) {
        panic!("cannot write {}: {e}", path.display());
    }
    path
}

#[test]
fn a_100_mb_file_is_refused_before_it_is_parsed() {
    let path = temp_file("big.urdf", 100 << 20, b' ');
    let msg = timed("100 MB URDF", Duration::from_secs(5), || {
        load_urdf(&path)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    });
    let _ = std::fs::remove_file(&path);
    assert!(
        msg.starts_with(&format!(
            "{}: the URDF file is larger than 33554432 bytes",
            path.display()
        )),
        "{msg}"
    );
}

#[test]
fn a_file_of_invalid_utf8_is_named() {
    let path = temp_file("latin1.urdf", 100, 0xE9);
    let msg = load_urdf(&path)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    let _ = std::fs::remove_file(&path);
    assert!(
        msg.starts_with(&format!(
            "{}: cannot read the URDF file: stream did not contain valid UTF-8",
            path.display()
        )),
        "{msg}"
    );
}

#[test]
fn mesh_and_package_paths_are_never_opened() {
    // A visual mesh naming a file that would hang if opened (a FIFO) and a package:// path.
    let dir = std::env::temp_dir().join(format!("mrimp-robust-mesh-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let fifo = dir.join("mesh.stl");
    let _ = std::process::Command::new("mkfifo").arg(&fifo).status();
    let text = SEEDS[0].urdf.replacen(
        "<inertial>",
        &format!(
            r#"<visual><geometry><mesh filename="{}"/></geometry></visual><collision><geometry><mesh filename="package://nowhere/meshes/x.dae"/></geometry></collision><inertial>"#,
            fifo.display()
        ),
        2,
    );
    assert!(text.contains("package://"));
    let path = dir.join("robot.urdf");
    let _ = std::fs::write(&path, &text);
    let loaded = timed("URDF with meshes", Duration::from_secs(5), || {
        load_urdf(&path)
    });
    let _ = std::fs::remove_dir_all(&dir);
    assert_eq!(
        loaded.map(|r| r.model.nv()).map_err(|e| e.to_string()),
        Ok(2)
    );
}
