//! `mrimp inspect`: runs the real binary on every robot in robots/ and on broken input.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use serde_json::Value;

#[path = "support/cli.rs"]
mod cli;
use cli::{mrimp, text};

const EXIT_USAGE: i32 = 2;
const EXIT_INPUT: i32 = 3;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn robot(name: &str) -> PathBuf {
    root().join("robots").join(format!("{name}.urdf"))
}

fn robots() -> Vec<PathBuf> {
    let mut list: Vec<PathBuf> = std::fs::read_dir(root().join("robots"))
        .expect("robots/ is readable")
        .map(|e| e.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "urdf"))
        .collect();
    list.sort();
    assert!(list.len() >= 5, "robots/ has the five robots: {list:?}");
    list
}

fn path_str(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(tag: &str) -> Self {
        static COUNTER: AtomicUsize = AtomicUsize::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!(
            "mrimp-cli-inspect-{}-{tag}-{n}",
            std::process::id()
        ));
        std::fs::create_dir_all(&dir).expect("temp dir");
        TempDir(dir)
    }

    fn write(&self, name: &str, contents: &str) -> PathBuf {
        let p = self.0.join(name);
        std::fs::write(&p, contents).expect("temp file");
        p
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn inspect_json(args: &[&str]) -> Value {
    let mut all = vec!["inspect"];
    all.extend_from_slice(args);
    all.push("--json");
    let out = mrimp(&all);
    assert!(
        out.status.success(),
        "{all:?} failed: {}",
        text(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("inspect --json prints JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn inspect_prints_every_joint_of_every_robot() {
    for urdf in robots() {
        let model = mrimp_urdf::load_urdf(&urdf).expect("robot loads").model;
        let out = mrimp(&["inspect", path_str(&urdf)]);
        assert!(
            out.status.success(),
            "{}: {}",
            urdf.display(),
            text(&out.stderr)
        );
        let stdout = text(&out.stdout);
        for name in model.joint_names() {
            assert!(
                stdout.contains(name),
                "{}: joint {name} missing in\n{stdout}",
                urdf.display()
            );
        }
        for section in [
            "joints",
            "bodies",
            "frames",
            "parameters",
            "drives",
            "warnings",
        ] {
            assert!(stdout.contains(section), "{section} missing in\n{stdout}");
        }
        assert!(stdout.contains("stall torque"), "drive table in\n{stdout}");
    }
}

#[test]
fn inspect_json_of_every_robot_has_joints_parameters_and_drives() {
    for urdf in robots() {
        let model = mrimp_urdf::load_urdf(&urdf).expect("robot loads").model;
        let n = model.nv();
        let j = inspect_json(&[path_str(&urdf)]);
        let joints = j["joints"].as_array().expect("joints");
        assert_eq!(joints.len(), n, "{}", urdf.display());
        let names: Vec<&str> = joints.iter().map(|x| x["name"].as_str().unwrap()).collect();
        assert_eq!(names, model.joint_names().collect::<Vec<_>>());
        for joint in joints {
            assert!(["revolute", "prismatic"].contains(&joint["type"].as_str().unwrap()));
            assert_eq!(joint["axis"].as_array().unwrap().len(), 3);
            assert!(joint["parent"].is_string());
        }
        assert_eq!(j["bodies"].as_array().unwrap().len(), n);
        assert_eq!(j["frames"].as_array().unwrap().len(), model.frames().len());

        let p = &j["parameters"];
        assert_eq!(
            p["count"].as_u64(),
            Some(10 * n as u64),
            "{}",
            urdf.display()
        );
        let base = p["base_inertial"].as_u64().expect("base_inertial");
        assert!(base > 0 && base <= 10 * n as u64, "{base}");
        assert_eq!(
            p["base_inertial_names"].as_array().unwrap().len() as u64,
            base
        );
        // every robot in robots/ has a sidecar
        let vcount = p["voltage_count"].as_u64().expect("voltage_count");
        assert!(vcount >= 10 * n as u64 + 2);
        let vbase = p["base_voltage"].as_u64().expect("base_voltage");
        assert!(
            vbase > base && vbase <= vcount,
            "{vbase} vs {base}, {vcount}"
        );
        assert_eq!(p["samples"].as_u64(), Some(30));
        assert!(p["method"].as_str().unwrap().contains("QR"));

        assert!(j["motors"].is_string());
        let drives = j["drives"].as_array().expect("drives");
        assert_eq!(drives.len(), n);
        for (d, name) in drives.iter().zip(model.joint_names()) {
            assert_eq!(d["joint"], name);
            for key in ["R", "L", "K_b", "K_m", "J_m", "B_m", "r", "u_max"] {
                assert!(d[key].is_number(), "{key} in {d}");
            }
            let stall = f(&d["K_m"]) * f(&d["u_max"]) / (f(&d["R"]) * f(&d["r"]));
            assert!((f(&d["stall_torque"]) - stall).abs() <= 1e-12 * stall);
        }
        assert!(j["warnings"].is_array());
    }
}

#[test]
fn two_link_json_shows_table_1_masses_and_table_2_drives() {
    let j = inspect_json(&[path_str(&robot("two_link"))]);
    assert_eq!(j["robot"], "two_link");
    let bodies = j["bodies"].as_array().unwrap();
    assert_eq!(f(&bodies[0]["mass"]), 15.0);
    assert_eq!(f(&bodies[1]["mass"]), 6.0);
    assert_eq!(bodies[0]["com"][0], 0.5);
    assert_eq!(bodies[1]["links"], serde_json::json!(["link2", "ee"]));
    assert_eq!(j["base_links"], serde_json::json!(["base_link"]));
    assert_eq!(j["gravity"], serde_json::json!([0.0, 0.0, -9.81]));
    for d in j["drives"].as_array().unwrap() {
        assert_eq!(f(&d["R"]), 1.6);
        assert_eq!(f(&d["L"]), 0.001);
        assert_eq!(f(&d["K_b"]), 0.26);
        assert_eq!(f(&d["K_m"]), 0.26);
        assert_eq!(f(&d["J_m"]), 0.0002);
        assert_eq!(f(&d["B_m"]), 0.001);
        assert_eq!(f(&d["r"]), 0.02);
        assert_eq!(f(&d["u_max"]), 40.0);
        assert!((f(&d["stall_torque"]) - 325.0).abs() < 1e-9);
    }
    let joints = j["joints"].as_array().unwrap();
    assert_eq!(joints[0]["parent"], "base_link");
    assert_eq!(joints[0]["parent_joint"], Value::Null);
    assert_eq!(joints[1]["parent"], "link1");
    assert_eq!(joints[1]["parent_joint"], "shoulder");
    // the URDF's upper="3.14159265", read exactly
    assert_eq!(joints[1]["upper"].to_string(), "3.14159265");
    assert_eq!(f(&joints[1]["effort_limit"]), 325.0);

    // Planar arm: with gravity normal to the plane only ZZ1R, ZZ2, MX2, MY2 are identifiable;
    // with gravity in the plane also MX1R and MY1. Voltage level: + J_m and B_m/K_b of the one
    // drive group.
    let p = &j["parameters"];
    assert_eq!(p["count"], 20);
    assert_eq!(p["base_inertial"], 4);
    assert_eq!(p["base_voltage"], 6);
    assert_eq!(p["voltage_count"], 22);
    let j = inspect_json(&[path_str(&robot("two_link")), "--gravity", "0,-9.81,0"]);
    assert_eq!(j["gravity"], serde_json::json!([0.0, -9.81, 0.0]));
    assert_eq!(j["parameters"]["base_inertial"], 6);
    assert_eq!(j["parameters"]["base_voltage"], 8);
}

#[test]
fn merged_links_are_listed_with_their_body() {
    let j = inspect_json(&[path_str(&robot("panda"))]);
    let last = &j["bodies"][6];
    assert_eq!(last["name"], "panda_link7");
    let links: Vec<&str> = last["links"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l.as_str().unwrap())
        .collect();
    assert!(
        links.contains(&"panda_hand") && links.contains(&"panda_link8"),
        "{links:?}"
    );
    assert!((f(&last["mass"]) - 1.495522).abs() < 1e-9);

    let j = inspect_json(&[path_str(&robot("prismatic_branch"))]);
    assert_eq!(j["joints"][0]["type"], "prismatic");
    assert_eq!(
        j["bodies"][0]["links"],
        serde_json::json!(["carriage", "counterweight"])
    );
    // continuous joint: no position limits
    assert_eq!(j["joints"][1]["name"], "spin");
    assert_eq!(j["joints"][1]["lower"], Value::Null);
    assert_eq!(j["joints"][1]["upper"], Value::Null);
}

#[test]
fn sidecar_is_optional_for_inspect() {
    let dir = TempDir::new("nosidecar");
    let urdf_text = std::fs::read_to_string(robot("two_link")).unwrap();
    let urdf = dir.write("two_link.urdf", &urdf_text);
    let j = inspect_json(&[path_str(&urdf)]);
    assert_eq!(j["motors"], Value::Null);
    assert_eq!(j["drives"], serde_json::json!([]));
    assert_eq!(j["parameters"]["base_voltage"], Value::Null);
    assert_eq!(j["parameters"]["base_inertial"], 4);
    let out = mrimp(&["inspect", path_str(&urdf)]);
    assert!(out.status.success());
    assert!(text(&out.stdout).contains("motors: none"));

    // an explicit sidecar is used
    let motors = root().join("robots/two_link.motors.yaml");
    let j = inspect_json(&[path_str(&urdf), "--motors", path_str(&motors)]);
    assert_eq!(j["drives"].as_array().unwrap().len(), 2);
}

#[test]
fn missing_link_exits_3_naming_file_and_joint() {
    let dir = TempDir::new("badurdf");
    let good = std::fs::read_to_string(robot("two_link")).unwrap();
    let bad = good.replace("<child link=\"link2\"/>", "<child link=\"link9\"/>");
    assert_ne!(good, bad);
    let urdf = dir.write("broken.urdf", &bad);
    for json in [false, true] {
        let mut args = vec!["inspect", path_str(&urdf)];
        if json {
            args.push("--json");
        }
        let out = mrimp(&args);
        assert_eq!(out.status.code(), Some(EXIT_INPUT));
        let stderr = text(&out.stderr);
        assert!(stderr.starts_with("mrimp: error: "), "{stderr}");
        assert!(stderr.contains(path_str(&urdf)), "{stderr}");
        assert!(
            stderr.contains("elbow") && stderr.contains("link9"),
            "{stderr}"
        );
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn unreadable_or_invalid_sidecar_exits_3_naming_it() {
    let dir = TempDir::new("badmotors");
    let missing = dir.0.join("missing.motors.yaml");
    let out = mrimp(&[
        "inspect",
        path_str(&robot("two_link")),
        "--motors",
        path_str(&missing),
    ]);
    assert_eq!(out.status.code(), Some(EXIT_INPUT));
    assert!(text(&out.stderr).contains(path_str(&missing)));

    let yaml = std::fs::read_to_string(root().join("robots/two_link.motors.yaml")).unwrap();
    let bad = dir.write("bad.motors.yaml", &yaml.replace("elbow: {}", "wrist: {}"));
    let out = mrimp(&[
        "inspect",
        path_str(&robot("two_link")),
        "--motors",
        path_str(&bad),
    ]);
    assert_eq!(out.status.code(), Some(EXIT_INPUT));
    let stderr = text(&out.stderr);
    assert!(
        stderr.contains(path_str(&bad)) && stderr.contains("wrist"),
        "{stderr}"
    );

    let out = mrimp(&["inspect", path_str(&dir.0.join("nothing.urdf"))]);
    assert_eq!(out.status.code(), Some(EXIT_INPUT));
    assert!(text(&out.stderr).contains("nothing.urdf"));
}

#[test]
fn usage_errors_exit_2() {
    for args in [
        vec!["inspect"],
        vec!["frobnicate"],
        vec!["inspect", "x.urdf", "--colour"],
        vec!["inspect", "x.urdf", "--gravity", "1,2"],
        vec![],
    ] {
        let out = mrimp(&args);
        assert_eq!(out.status.code(), Some(EXIT_USAGE), "{args:?}");
    }
}

#[test]
fn help_describes_every_option_with_units() {
    let out = mrimp(&["--help"]);
    assert!(out.status.success());
    let top = text(&out.stdout);
    assert!(top.contains("inspect") && top.contains("dynamics"), "{top}");
    assert!(top.contains("Exit codes"), "{top}");

    let out = mrimp(&["inspect", "--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    for needle in [
        "--motors",
        "--json",
        "--gravity",
        "m/s²",
        "Ω",
        "V·s/rad",
        "N·m/A",
        "kg·m²",
    ] {
        assert!(help.contains(needle), "{needle} missing in\n{help}");
    }
}

/// A motor too weak for the arm's gravity load is named with the worst configuration; the
/// shipped sidecar (stall 325 N·m against 161.9 N·m) gives no such warning.
#[test]
fn a_motor_that_cannot_hold_the_arm_is_named() {
    let robot = root().join("robots/two_link.urdf");
    let shipped = mrimp(&["inspect", path_str(&robot), "--gravity", "0,-9.81,0"]);
    assert!(shipped.status.success(), "{}", text(&shipped.stderr));
    assert!(!text(&shipped.stdout).contains("cannot hold"));

    // u_max = 10 V: stall 0.26·10/(1.6·0.02) = 81.25 N·m, below the shoulder's 161.9 N·m and
    // above the elbow's 29.4 N·m
    let dir = TempDir::new("weak");
    let sidecar = dir.write(
        "weak.motors.yaml",
        "defaults:\n  resistance: 1.6\n  inductance: 0.001\n  back_emf_constant: 0.26\n  \
         torque_constant: 0.26\n  rotor_inertia: 0.0002\n  rotor_damping: 0.001\n  \
         gear_ratio: 0.02\n  voltage_limit: 10.0\njoints:\n  shoulder: {}\n  elbow: {}\n",
    );
    let o = mrimp(&[
        "inspect",
        path_str(&robot),
        "--motors",
        path_str(&sidecar),
        "--gravity",
        "0,-9.81,0",
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let out = text(&o.stdout);
    let warnings: Vec<&str> = out.lines().filter(|l| l.contains("cannot hold")).collect();
    assert_eq!(warnings.len(), 1, "{out}");
    assert!(warnings[0].contains("joint 'shoulder'"), "{out}");
    assert!(warnings[0].contains("161.86"), "{out}");
    assert!(warnings[0].contains("81.25"), "{out}");
}

#[test]
fn inspect_lists_the_collision_primitives_in_body_frames() {
    let urdf = robot("three_link");
    let j = inspect_json(&[path_str(&urdf)]);
    let shapes = j["collisions"].as_array().cloned().unwrap_or_default();
    let links: Vec<&str> = shapes.iter().filter_map(|c| c["link"].as_str()).collect();
    assert_eq!(links, ["base_link", "turret", "upper_arm", "forearm"]);
    // the forearm's <box size="0.4 0.06 0.05"> as half extents, on the forearm body
    let forearm = &shapes[3];
    assert_eq!(forearm["shape"], "box");
    assert_eq!(forearm["body"], "forearm");
    let size: Vec<f64> = forearm["size"]
        .as_array()
        .map(|v| v.iter().map(f).collect())
        .unwrap_or_default();
    assert_eq!(size, [0.2, 0.03, 0.025]);
    // the base's shape stays on the base
    assert!(shapes[0]["body"].is_null());
    let o = mrimp(&["inspect", path_str(&urdf)]);
    let out = text(&o.stdout);
    assert!(
        out.contains("collision shapes (4, for a scenario's link_contacts)"),
        "{out}"
    );
}

#[test]
fn inspect_counts_what_the_controller_adapts_at_the_scenarios_gravity() {
    // the wall scenario (gravity −y) adapts Appendix A's six: as many as its gamma has
    let wall = std::fs::read_to_string(root().join("scenarios/wall.yaml")).unwrap_or_default();
    let gamma = wall
        .lines()
        .find(|l| l.trim_start().starts_with("gamma:"))
        .map_or(0, |l| l.matches(',').count() + 1);
    assert_eq!(gamma, 6);
    let j = inspect_json(&[path_str(&robot("two_link")), "--gravity", "0,-9.81,0"]);
    assert_eq!(j["parameters"]["adapted"], 6);
    let names = j["parameters"]["adapted_names"]
        .as_array()
        .map_or(0, Vec::len);
    assert_eq!(names, 6);
    // with gravity normal to the arm's plane the gravity parameters are invisible: fewer
    let j = inspect_json(&[path_str(&robot("two_link"))]);
    let adapted = j["parameters"]["adapted"].as_u64().unwrap_or(0);
    assert!(adapted < 6, "{adapted}");
    let o = mrimp(&[
        "inspect",
        path_str(&robot("two_link")),
        "--gravity",
        "0,-9.81,0",
    ]);
    assert!(
        text(&o.stdout).contains("adapted by the controller at this gravity: 6"),
        "{}",
        text(&o.stdout)
    );
}
