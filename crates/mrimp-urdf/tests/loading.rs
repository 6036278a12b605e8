//! `load_urdf` / `load_robot` on files: sidecar discovery, explicit paths, requirements.

mod common;

use std::path::{Path, PathBuf};

use approx::assert_relative_eq;
use common::{assert_mentions, robots_dir, TWO_LINK, TWO_LINK_MOTORS};
use mrimp_urdf::{load_robot, load_urdf, sidecar_path_for, DriveRequirement};

/// A fresh directory for one test.
fn scratch(test: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("mrimp-urdf-{test}"));
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {e}", dir.display());
    }
    dir
}

fn write(path: &Path, text: &str) {
    if let Err(e) = std::fs::write(path, text) {
        panic!("cannot write {}: {e}", path.display());
    }
}

#[test]
fn two_link_file_with_its_sidecar() {
    let urdf = robots_dir().join("two_link.urdf");
    let robot = match load_robot(&urdf, None, DriveRequirement::Required) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(robot.urdf_path, urdf);
    assert_eq!(
        robot.motors_path,
        Some(robots_dir().join("two_link.motors.yaml"))
    );
    assert!(robot.warnings.is_empty(), "{:?}", robot.warnings);
    // Reflected rotor inertia J_m / r² = 0.0002 / 0.02² = 0.5 kg·m² per joint.
    for a in robot.model.armature() {
        assert_relative_eq!(*a, 0.5, epsilon = 1e-12);
    }
    let plain = match load_urdf(&urdf) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(!plain.model.has_drives());
    assert_eq!(plain.motors_path, None);
}

#[test]
fn missing_sidecar_if_present_means_no_drives() {
    let dir = scratch("if-present");
    let urdf = dir.join("arm.urdf");
    write(&urdf, TWO_LINK);
    let robot = match load_robot(&urdf, None, DriveRequirement::IfPresent) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(!robot.model.has_drives());
    assert_eq!(robot.motors_path, None);
    // With the sidecar next to it, IfPresent reads it.
    write(&sidecar_path_for(&urdf), TWO_LINK_MOTORS);
    let robot = match load_robot(&urdf, None, DriveRequirement::IfPresent) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert!(robot.model.has_drives());
    assert_eq!(robot.motors_path, Some(dir.join("arm.motors.yaml")));
}

#[test]
fn missing_sidecar_required_is_an_error_naming_it() {
    let dir = scratch("required");
    let urdf = dir.join("arm.urdf");
    write(&urdf, TWO_LINK);
    let msg = match load_robot(&urdf, None, DriveRequirement::Required) {
        Ok(_) => panic!("a required sidecar is missing"),
        Err(e) => e.to_string(),
    };
    let sidecar = dir.join("arm.motors.yaml").display().to_string();
    assert_mentions(&msg, &sidecar, &["cannot read the motor sidecar"]);
}

#[test]
fn explicit_sidecar_path_overrides_and_must_exist() {
    let dir = scratch("explicit");
    let urdf = dir.join("arm.urdf");
    write(&urdf, TWO_LINK);
    // A broken default sidecar is not read when another one is given.
    write(&sidecar_path_for(&urdf), "joints: [broken\n");
    let other = dir.join("bench_motors.yaml");
    write(
        &other,
        &TWO_LINK_MOTORS.replace("voltage_limit: 40.0", "voltage_limit: 24.0"),
    );
    let robot = match load_robot(&urdf, Some(&other), DriveRequirement::Required) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(robot.motors_path.as_deref(), Some(other.as_path()));
    assert_eq!(robot.model.drives()[0].voltage_limit, 24.0);
    // The default one's error names its file.
    let msg = match load_robot(&urdf, None, DriveRequirement::IfPresent) {
        Ok(_) => panic!("the broken sidecar must be reported"),
        Err(e) => e.to_string(),
    };
    assert_mentions(
        &msg,
        &sidecar_path_for(&urdf).display().to_string(),
        &["line 1"],
    );
    // An explicit path must exist even when drives are only used if present.
    let missing = dir.join("nope.yaml");
    let msg = match load_robot(&urdf, Some(&missing), DriveRequirement::IfPresent) {
        Ok(_) => panic!("an explicit sidecar is missing"),
        Err(e) => e.to_string(),
    };
    assert_mentions(
        &msg,
        &missing.display().to_string(),
        &["cannot read the motor sidecar"],
    );
}

#[test]
fn urdf_errors_name_the_file_on_disk() {
    let dir = scratch("urdf-error");
    let urdf = dir.join("bad.urdf");
    write(
        &urdf,
        &TWO_LINK.replace(r#"<child link="link2"/>"#, r#"<child link="link9"/>"#),
    );
    let msg = match load_urdf(&urdf) {
        Ok(_) => panic!("link9 does not exist"),
        Err(e) => e.to_string(),
    };
    assert_eq!(
        msg,
        format!(
            "{}: joint 'elbow': child link 'link9' does not exist",
            urdf.display()
        )
    );
}
