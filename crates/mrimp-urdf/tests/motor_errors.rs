//! Every motor-sidecar error case: the message names the file and the joint or field. Plus the
//! accepted forms (paper symbols, defaults, null entries).

mod common;

use common::{assert_mentions, motors_error, two_link_model, TWO_LINK_MOTORS, YAML};
use mrimp_urdf::{parse_motors_str, ErrorKind, TextPos, ValueOrigin};

const DEFAULTS: &str = "\
defaults:
  resistance: 1.6
  inductance: 0.001
  back_emf_constant: 0.26
  torque_constant: 0.26
  rotor_inertia: 0.0002
  rotor_damping: 0.001
  gear_ratio: 0.02
  voltage_limit: 40.0
";

fn with_defaults(joints: &str) -> String {
    format!("{DEFAULTS}joints:\n{joints}")
}

#[test]
fn the_two_link_sidecar_loads() {
    let model = two_link_model();
    let drives = match parse_motors_str(TWO_LINK_MOTORS, YAML, &model) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(drives.len(), 2);
    assert_eq!(drives[0], drives[1]);
    assert_eq!(drives[0].resistance, 1.6);
    assert_eq!(drives[0].gear_ratio, 0.02);
    assert_eq!(drives[1].voltage_limit, 40.0);
}

#[test]
fn paper_symbols_entries_override_defaults_and_null_entries() {
    let yaml = "\
defaults: {R: 1.0, L: 0.002, K_b: 0.1, K_m: 0.2, J_m: 0.0001, B_m: 0.0, r: 0.01, u_max: 24}
joints:
  elbow:
    resistance: 3.0
    u_max: 12
  shoulder:
";
    let drives = match parse_motors_str(yaml, YAML, &two_link_model()) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    // Model order (shoulder, elbow), not file order.
    assert_eq!(drives[0].resistance, 1.0);
    assert_eq!(drives[0].voltage_limit, 24.0);
    assert_eq!(drives[1].resistance, 3.0);
    assert_eq!(drives[1].voltage_limit, 12.0);
    assert_eq!(drives[1].inductance, 0.002);
    assert_eq!(drives[1].back_emf_constant, 0.1);
    assert_eq!(drives[1].torque_constant, 0.2);
    assert_eq!(drives[1].rotor_inertia, 0.0001);
    assert_eq!(drives[1].rotor_damping, 0.0);
    assert_eq!(drives[1].gear_ratio, 0.01);
}

#[test]
fn entry_for_a_joint_that_does_not_exist() {
    let msg = motors_error(&with_defaults("  shoulder: {}\n  elbow: {}\n  wrist: {}\n"));
    assert_mentions(
        &msg,
        YAML,
        &[
            "joints: entry 'wrist'",
            "line 13, column 3",
            "no moving joint of that name",
            "shoulder, elbow",
        ],
    );
}

#[test]
fn moving_joint_without_drive_data() {
    let msg = motors_error(&with_defaults("  shoulder: {}\n"));
    assert_mentions(&msg, YAML, &["joint 'elbow'", "no drive data"]);
    // No joints: block at all.
    let msg = motors_error(DEFAULTS);
    assert_mentions(&msg, YAML, &["joint 'shoulder'", "no drive data"]);
}

#[test]
fn field_missing_in_entry_and_defaults() {
    let yaml = "\
defaults:
  resistance: 1.6
  inductance: 0.001
  back_emf_constant: 0.26
  rotor_inertia: 0.0002
  rotor_damping: 0.001
  gear_ratio: 0.02
  voltage_limit: 40.0
joints:
  shoulder: {torque_constant: 0.3}
  elbow: {}
";
    let msg = motors_error(yaml);
    assert_mentions(
        &msg,
        YAML,
        &["joint 'elbow'", "field 'torque_constant' (K_m)", "missing"],
    );
}

#[test]
fn unknown_field_in_an_entry() {
    let msg = motors_error(&with_defaults(
        "  shoulder: {}\n  elbow:\n    resistance: 1.0\n    colour: red\n",
    ));
    assert_mentions(
        &msg,
        YAML,
        &["joint 'elbow'", "unknown field `colour`", "line 14"],
    );
}

#[test]
fn unknown_field_in_defaults_or_at_top_level() {
    let msg = motors_error("defaults:\n  resistence: 1.0\njoints: {}\n");
    assert_mentions(&msg, YAML, &["defaults:", "unknown field `resistence`"]);
    let msg = motors_error("motors:\n  shoulder: {}\n");
    assert_mentions(&msg, YAML, &["unknown field `motors`", "line 1"]);
}

#[test]
fn non_positive_resistance() {
    let msg = motors_error(&with_defaults(
        "  shoulder: {}\n  elbow: {resistance: -1.6}\n",
    ));
    assert_mentions(
        &msg,
        YAML,
        &[
            "joint 'elbow'",
            "field 'resistance' (R) = -1.6",
            "from the joint's entry (line 12",
            "> 0",
        ],
    );
    let msg = motors_error(&with_defaults("  shoulder: {R: 0}\n  elbow: {}\n"));
    assert_mentions(
        &msg,
        YAML,
        &["joint 'shoulder'", "'resistance' (R) = 0", "> 0"],
    );
}

#[test]
fn non_positive_gear_ratio_from_defaults() {
    let yaml = DEFAULTS.replace("gear_ratio: 0.02", "gear_ratio: 0")
        + "joints:\n  shoulder: {}\n  elbow: {}\n";
    let err = match parse_motors_str(&yaml, YAML, &two_link_model()) {
        Ok(_) => panic!("gear ratio 0 must be rejected"),
        Err(e) => e,
    };
    let msg = err.to_string();
    assert_mentions(
        &msg,
        YAML,
        &[
            "joint 'shoulder'",
            "'gear_ratio' (r) = 0",
            "from defaults: (line 8",
            "> 0",
        ],
    );
    match err.kind() {
        ErrorKind::BadDrive {
            field, origin, pos, ..
        } => {
            assert_eq!(*field, "gear_ratio");
            assert_eq!(*origin, ValueOrigin::Defaults);
            assert_eq!(
                *pos,
                Some(TextPos {
                    line: 8,
                    column: 15
                })
            );
        }
        other => panic!("wrong kind: {other}"),
    }
}

#[test]
fn negative_rotor_inertia_and_non_finite_values() {
    let msg = motors_error(&with_defaults("  shoulder: {J_m: -1e-4}\n  elbow: {}\n"));
    assert_mentions(
        &msg,
        YAML,
        &["joint 'shoulder'", "'rotor_inertia' (J_m) = -0.0001", "≥ 0"],
    );
    for value in [".nan", ".inf", "-.inf"] {
        let msg = motors_error(&with_defaults(&format!(
            "  shoulder: {{}}\n  elbow: {{inductance: {value}}}\n"
        )));
        assert_mentions(&msg, YAML, &["joint 'elbow'", "'inductance' (L)", "finite"]);
    }
}

#[test]
fn malformed_yaml() {
    let msg = motors_error("joints:\n  shoulder: {resistance: 1\n  elbow: {}\n");
    assert_mentions(&msg, YAML, &["line"]);
    let msg = motors_error("joints: [shoulder, elbow]\n");
    assert_mentions(&msg, YAML, &["line 1", "robots/x.motors.yaml:1"]);
}

#[test]
fn wrong_value_type() {
    let msg = motors_error(&with_defaults(
        "  shoulder: {}\n  elbow:\n    resistance: low\n",
    ));
    assert_mentions(
        &msg,
        YAML,
        &["joint 'elbow'", "line 13", "invalid floating point"],
    );
}

#[test]
fn duplicate_entries_and_fields() {
    let msg = motors_error(&with_defaults("  shoulder: {}\n  elbow: {}\n  elbow: {}\n"));
    assert_mentions(&msg, YAML, &["elbow", "line 13"]);
    let msg = motors_error(&with_defaults(
        "  shoulder: {}\n  elbow: {R: 1, resistance: 2}\n",
    ));
    assert_mentions(
        &msg,
        YAML,
        &["joint 'elbow'", "duplicate field `resistance`"],
    );
}
