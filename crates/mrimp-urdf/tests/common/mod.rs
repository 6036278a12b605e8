//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

use mrimp_dynamics::Model;
use mrimp_urdf::{parse_motors_str, parse_urdf_str};

/// The name the inline URDFs are parsed under.
pub const URDF: &str = "robots/x.urdf";
/// The name the inline sidecars are parsed under.
pub const YAML: &str = "robots/x.motors.yaml";

/// The repository's `robots/` directory.
pub fn robots_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../robots")
}

/// A link with a valid inertial: `mass` kg, COM at `xyz`, a small solid-box-like tensor.
pub fn link(name: &str, mass: f64, xyz: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{xyz}" rpy="0 0 0"/><mass value="{mass}"/>
           <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>"#
    )
}

/// A joint `name` of type `kind` from `parent` to `child`.
pub fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}</joint>"#
    )
}

pub fn robot(body: &str) -> String {
    format!(r#"<?xml version="1.0"?><robot name="x">{body}</robot>"#)
}

/// The paper's two-link arm (same numbers as robots/two_link.urdf).
pub const TWO_LINK: &str = r#"<?xml version="1.0"?>
<robot name="two_link">
  <link name="base_link"/>
  <joint name="shoulder" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="15"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="5" iyz="0" izz="5"/></inertial>
  </link>
  <joint name="elbow" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="1 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="10"/>
  </joint>
  <link name="link2">
    <inertial><origin xyz="0.5 0 0" rpy="0 0 0"/><mass value="6"/>
      <inertia ixx="0.04" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/></inertial>
  </link>
  <joint name="ee_joint" type="fixed">
    <parent link="link2"/><child link="ee"/><origin xyz="1 0 0" rpy="0 0 0"/>
  </joint>
  <link name="ee"/>
</robot>"#;

/// A valid sidecar for [`TWO_LINK`].
pub const TWO_LINK_MOTORS: &str = "\
defaults:
  resistance: 1.6
  inductance: 0.001
  back_emf_constant: 0.26
  torque_constant: 0.26
  rotor_inertia: 0.0002
  rotor_damping: 0.001
  gear_ratio: 0.02
  voltage_limit: 40.0
joints:
  shoulder: {}
  elbow: {}
";

pub fn two_link_model() -> Model {
    match parse_urdf_str(TWO_LINK, URDF) {
        Ok((model, _)) => model,
        Err(e) => panic!("the inline two-link URDF must load: {e}"),
    }
}

/// The error message of parsing `xml`, panicking if it loads.
pub fn urdf_error(xml: &str) -> String {
    match parse_urdf_str(xml, URDF) {
        Ok(_) => panic!("expected an error for\n{xml}"),
        Err(e) => e.to_string(),
    }
}

/// The error message of parsing `yaml` for the two-link model, panicking if it loads.
pub fn motors_error(yaml: &str) -> String {
    match parse_motors_str(yaml, YAML, &two_link_model()) {
        Ok(_) => panic!("expected an error for\n{yaml}"),
        Err(e) => e.to_string(),
    }
}

/// Asserts that `msg` starts with `file: ` and contains every one of `parts`.
pub fn assert_mentions(msg: &str, file: &str, parts: &[&str]) {
    assert!(
        msg.starts_with(&format!("{file}: ")),
        "message does not start with the file name '{file}':\n{msg}"
    );
    for p in parts {
        assert!(msg.contains(p), "message lacks {p:?}:\n{msg}");
    }
}
