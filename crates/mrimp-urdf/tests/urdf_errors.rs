//! Every URDF error case: the message names the file and the element.

mod common;

use std::path::Path;

use common::{assert_mentions, joint, link, robot, urdf_error, URDF};
use mrimp_urdf::{load_urdf, parse_urdf_str, ErrorKind};

const Z_AXIS: &str = r#"<axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>"#;

#[test]
fn unreadable_file() {
    let path = Path::new("robots/does_not_exist.urdf");
    let msg = match load_urdf(path) {
        Ok(_) => panic!("a missing file must not load"),
        Err(e) => e.to_string(),
    };
    assert_mentions(
        &msg,
        "robots/does_not_exist.urdf",
        &["cannot read the URDF file"],
    );
}

#[test]
fn malformed_xml() {
    let msg = urdf_error(r#"<robot name="x"><link name="a">"#);
    assert_mentions(&msg, URDF, &["malformed XML at line 1, column 32"]);
    let msg = urdf_error("");
    assert_mentions(&msg, URDF, &["malformed XML at line 1"]);
}

#[test]
fn missing_required_element_or_bad_joint_type() {
    let xml = robot(&format!(
        r#"{}<joint name="j" type="fixed"><parent link="a"/></joint>"#,
        link("a", 1.0, "0 0 0")
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &[
            "joint 'j' (line 2",
            "the required element <child> is missing",
        ],
    );
    let xml = robot(&format!(
        "{}{}{}",
        link("a", 1.0, "0 0 0"),
        link("b", 1.0, "0 0 0"),
        joint("j", "hinge", "a", "b", "")
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["joint 'j'", "type 'hinge' is not a URDF joint type"],
    );
}

#[test]
fn unknown_child_link() {
    let xml = robot(&format!(
        "{}{}",
        link("base", 1.0, "0 0 0"),
        joint("elbow", "revolute", "base", "link9", Z_AXIS)
    ));
    assert_eq!(
        urdf_error(&xml),
        "robots/x.urdf: joint 'elbow': child link 'link9' does not exist"
    );
}

#[test]
fn unknown_parent_link() {
    let xml = robot(&format!(
        "{}{}",
        link("a", 1.0, "0 0 0"),
        joint("j", "revolute", "nowhere", "a", Z_AXIS)
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["joint 'j'", "parent link 'nowhere' does not exist"],
    );
}

#[test]
fn cycle() {
    // base -> a -> b -> c -> a: c's joint closes a loop (a has two parents is avoided by
    // making the loop the only parent of a).
    let xml = robot(&format!(
        "{}{}{}{}{}{}{}",
        link("base", 1.0, "0 0 0"),
        link("a", 1.0, "0 0 0"),
        link("b", 1.0, "0 0 0"),
        link("c", 1.0, "0 0 0"),
        joint("ab", "revolute", "a", "b", Z_AXIS),
        joint("bc", "revolute", "b", "c", Z_AXIS),
        joint("ca", "revolute", "c", "a", Z_AXIS),
    ));
    let msg = urdf_error(&xml);
    assert_mentions(
        &msg,
        URDF,
        &[
            "cycle",
            "joint 'ab'",
            "joint 'bc'",
            "joint 'ca'",
            "link 'a'",
        ],
    );
    // A joint from a link to itself is the shortest cycle.
    let xml = robot(&format!(
        "{}{}",
        link("a", 1.0, "0 0 0"),
        joint("self", "revolute", "a", "a", Z_AXIS)
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["cycle: link 'a' -> joint 'self' -> link 'a'"],
    );
}

#[test]
fn several_roots() {
    let xml = robot(&format!(
        "{}{}{}{}",
        link("base", 1.0, "0 0 0"),
        link("a", 1.0, "0 0 0"),
        link("stray", 1.0, "0 0 0"),
        joint("j", "revolute", "base", "a", Z_AXIS)
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["several root links", "'base'", "'stray'"],
    );
}

#[test]
fn no_root_no_links() {
    assert_mentions(&urdf_error(&robot("")), URDF, &["the URDF has no <link>"]);
}

#[test]
fn link_child_of_two_joints() {
    let xml = robot(&format!(
        "{}{}{}{}{}",
        link("base", 1.0, "0 0 0"),
        link("a", 1.0, "0 0 0"),
        link("b", 1.0, "0 0 0"),
        joint("j1", "revolute", "base", "b", Z_AXIS),
        joint("j2", "revolute", "a", "b", Z_AXIS),
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["link 'b' is the child of two joints, 'j1' and 'j2'"],
    );
}

#[test]
fn duplicate_link_and_joint_names() {
    let xml = robot(&format!(
        "{}{}",
        link("a", 1.0, "0 0 0"),
        link("a", 1.0, "0 0 0")
    ));
    assert_mentions(&urdf_error(&xml), URDF, &["link 'a' is defined twice"]);
    let xml = robot(&format!(
        "{}{}{}{}{}",
        link("base", 1.0, "0 0 0"),
        link("a", 1.0, "0 0 0"),
        link("b", 1.0, "0 0 0"),
        joint("j", "revolute", "base", "a", Z_AXIS),
        joint("j", "revolute", "a", "b", Z_AXIS),
    ));
    assert_mentions(&urdf_error(&xml), URDF, &["joint 'j' is defined twice"]);
}

#[test]
fn unsupported_joint_types() {
    for kind in ["floating", "planar", "spherical"] {
        let xml = robot(&format!(
            "{}{}{}",
            link("base", 1.0, "0 0 0"),
            link("a", 1.0, "0 0 0"),
            joint("free", kind, "base", "a", "")
        ));
        assert_mentions(
            &urdf_error(&xml),
            URDF,
            &["joint 'free'", &format!("'{kind}' is not supported")],
        );
    }
}

#[test]
fn negative_mass() {
    let xml = robot(&format!(
        "{}{}{}",
        link("base", 1.0, "0 0 0"),
        link("a", -2.0, "0 0 0"),
        joint("j", "revolute", "base", "a", Z_AXIS)
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["link 'a'", "<mass value>", "mass -2 is negative"],
    );
}

#[test]
fn non_finite_numbers() {
    let good_link = link("base", 1.0, "0 0 0");
    let cases: Vec<(String, &[&str])> = vec![
        (
            format!(
                r#"{good_link}<link name="a"><inertial><mass value="nan"/>
                <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
                {}"#,
                joint("j", "revolute", "base", "a", Z_AXIS)
            ),
            &[
                "link 'a'",
                "<inertial><mass value>",
                "NaN is not a finite number",
            ],
        ),
        (
            format!(
                r#"{good_link}<link name="a"><inertial><mass value="1"/>
                <inertia ixx="inf" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
                {}"#,
                joint("j", "revolute", "base", "a", Z_AXIS)
            ),
            &[
                "link 'a'",
                "<inertial><inertia>",
                "inf is not a finite number",
            ],
        ),
        (
            format!(
                "{good_link}{}{}",
                link("a", 1.0, "0 NaN 0"),
                joint("j", "revolute", "base", "a", Z_AXIS)
            ),
            &["link 'a'", "<inertial><origin xyz>", "not a finite number"],
        ),
        (
            format!(
                "{good_link}{}{}",
                link("a", 1.0, "0 0 0"),
                joint(
                    "j",
                    "revolute",
                    "base",
                    "a",
                    &format!(r#"<origin xyz="1 inf 0"/>{Z_AXIS}"#)
                )
            ),
            &["joint 'j'", "<origin xyz>", "inf is not a finite number"],
        ),
        (
            format!(
                "{good_link}{}{}",
                link("a", 1.0, "0 0 0"),
                joint("j", "fixed", "base", "a", r#"<origin rpy="0 -inf 0"/>"#)
            ),
            &["joint 'j'", "<origin rpy>", "-inf is not a finite number"],
        ),
        (
            format!(
                "{good_link}{}{}",
                link("a", 1.0, "0 0 0"),
                joint("j", "continuous", "base", "a", r#"<axis xyz="0 nan 1"/>"#)
            ),
            &["joint 'j'", "<axis xyz>", "not a finite number"],
        ),
        (
            format!(
                "{good_link}{}{}",
                link("a", 1.0, "0 0 0"),
                joint(
                    "j",
                    "revolute",
                    "base",
                    "a",
                    &format!(r#"{Z_AXIS}<dynamics damping="nan"/>"#)
                )
            ),
            &["joint 'j'", "<dynamics damping>", "not a finite number"],
        ),
        (
            format!(
                "{good_link}{}{}",
                link("a", 1.0, "0 0 0"),
                joint(
                    "j",
                    "revolute",
                    "base",
                    "a",
                    r#"<limit lower="nan" upper="1" effort="1" velocity="1"/>"#
                )
            ),
            &["joint 'j'", "<limit lower>", "not a finite number"],
        ),
    ];
    for (body, parts) in cases {
        assert_mentions(&urdf_error(&robot(&body)), URDF, parts);
    }
}

#[test]
fn massless_subtree() {
    let xml = robot(&format!(
        r#"{}{}<link name="empty"/>{}{}"#,
        link("base", 1.0, "0 0 0"),
        link("a", 1.0, "0 0 0"),
        joint("j1", "revolute", "base", "a", Z_AXIS),
        joint("wrist", "revolute", "a", "empty", Z_AXIS),
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["joint 'wrist'", "child link 'empty'", "moves no mass"],
    );
}

#[test]
fn point_mass_on_the_axis_is_massless_for_a_revolute_joint() {
    // Mass without inertia, on the joint axis: a revolute joint moves nothing.
    let xml = robot(&format!(
        r#"{}<link name="a"><inertial><mass value="2"/>
           <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>{}"#,
        link("base", 1.0, "0 0 0"),
        joint("spin", "revolute", "base", "a", Z_AXIS),
    ));
    assert_mentions(&urdf_error(&xml), URDF, &["joint 'spin'", "moves no mass"]);
}

#[test]
fn massless_link_merged_into_a_massive_body_is_fine() {
    // `a` has no inertial, but the fixed joint merges the massive `b` into a's body.
    let xml = robot(&format!(
        r#"{}<link name="a"/>{}{}{}"#,
        link("base", 1.0, "0 0 0"),
        link("b", 3.0, "0.2 0 0"),
        joint("j", "revolute", "base", "a", Z_AXIS),
        joint("weld", "fixed", "a", "b", r#"<origin xyz="0.5 0 0"/>"#),
    ));
    let (model, _) = match parse_urdf_str(&xml, URDF) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(model.nv(), 1);
    assert!((model.inertia(0).mass - 3.0).abs() < 1e-12);
}

#[test]
fn inertia_not_positive_definite() {
    let xml = robot(&format!(
        r#"{}<link name="a"><inertial><mass value="1"/>
           <inertia ixx="1" ixy="2" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>{}"#,
        link("base", 1.0, "0 0 0"),
        joint("j", "revolute", "base", "a", Z_AXIS),
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["link 'a'", "<inertia>", "not positive definite"],
    );
}

#[test]
fn inertia_violates_triangle_inequality() {
    let xml = robot(&format!(
        r#"{}<link name="a"><inertial><mass value="1"/>
           <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>{}"#,
        link("base", 1.0, "0 0 0"),
        joint("j", "revolute", "base", "a", Z_AXIS),
    ));
    let msg = urdf_error(&xml);
    assert_mentions(
        &msg,
        URDF,
        &["link 'a'", "<inertia>", "triangle inequality"],
    );
    assert!(matches!(
        parse_urdf_str(&xml, URDF).map_err(|e| e.kind().to_string()),
        Err(m) if m.contains("1 + 1 < 3")
    ));
}

#[test]
fn inertia_kind_carries_principal_moments() {
    let xml = robot(&format!(
        r#"{}<link name="a"><inertial><mass value="1"/>
           <inertia ixx="-1" ixy="0" ixz="0" iyy="2" iyz="0" izz="2"/></inertial></link>{}"#,
        link("base", 1.0, "0 0 0"),
        joint("j", "revolute", "base", "a", Z_AXIS),
    ));
    match parse_urdf_str(&xml, URDF) {
        Err(e) => match e.kind() {
            ErrorKind::BadInertia {
                link,
                principal_moments,
                ..
            } => {
                assert_eq!(link, "a");
                assert!((principal_moments[0] + 1.0).abs() < 1e-12);
                assert!((principal_moments[2] - 2.0).abs() < 1e-12);
            }
            other => panic!("wrong error {other}"),
        },
        Ok(_) => panic!("must fail"),
    }
}

#[test]
fn zero_axis() {
    let xml = robot(&format!(
        "{}{}{}",
        link("base", 1.0, "0 0 0"),
        link("a", 1.0, "0 0 0"),
        joint("j", "continuous", "base", "a", r#"<axis xyz="0 0 0"/>"#),
    ));
    assert_mentions(
        &urdf_error(&xml),
        URDF,
        &["joint 'j'", "<axis xyz>", "zero"],
    );
}

#[test]
fn bad_limits() {
    for (limit, what) in [
        (
            r#"<limit lower="1" upper="-1" effort="1" velocity="1"/>"#,
            "lower 1 is greater than upper -1",
        ),
        (
            r#"<limit lower="-1" upper="1" effort="1" velocity="-2"/>"#,
            "velocity -2 is negative",
        ),
        (
            r#"<limit lower="-1" upper="1" effort="-3" velocity="1"/>"#,
            "effort -3 is negative",
        ),
    ] {
        let xml = robot(&format!(
            "{}{}{}",
            link("base", 1.0, "0 0 0"),
            link("a", 1.0, "0 0 0"),
            joint("j", "revolute", "base", "a", limit),
        ));
        assert_mentions(&urdf_error(&xml), URDF, &["joint 'j'", "<limit>", what]);
    }
}

#[test]
fn negative_damping_or_friction() {
    for (dynamics, field) in [
        (r#"<dynamics damping="-0.1"/>"#, "<dynamics damping>"),
        (r#"<dynamics friction="-1"/>"#, "<dynamics friction>"),
    ] {
        let xml = robot(&format!(
            "{}{}{}",
            link("base", 1.0, "0 0 0"),
            link("a", 1.0, "0 0 0"),
            joint("j", "continuous", "base", "a", dynamics),
        ));
        assert_mentions(&urdf_error(&xml), URDF, &["joint 'j'", field, "negative"]);
    }
}

#[test]
fn no_moving_joint() {
    let xml = robot(&format!(
        "{}{}{}",
        link("base", 1.0, "0 0 0"),
        link("a", 1.0, "0 0 0"),
        joint("weld", "fixed", "base", "a", ""),
    ));
    assert_mentions(&urdf_error(&xml), URDF, &["no moving joint"]);
}

/// A misspelt element is dropped by urdf-rs; the loader names it. When the load succeeds it
/// is a warning with the file and line; when the load fails because of it (the link is then
/// massless) the error carries it as a note.
#[test]
fn misspelt_elements_are_named() {
    let typo_joint = robot(&format!(
        "{}{}\n{}",
        link("a", 1.0, "0 0 0"),
        link("b", 1.0, "0.5 0 0"),
        joint(
            "j",
            "revolute",
            "a",
            "b",
            &format!(r#"{Z_AXIS}<dynamcis damping="0.1"/>"#)
        )
    ));
    let robot_loaded = match mrimp_urdf::parse_urdf_with_collisions(&typo_joint, URDF) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    assert_eq!(
        robot_loaded.warnings.len(),
        1,
        "{:?}",
        robot_loaded.warnings
    );
    assert_mentions(
        &robot_loaded.warnings[0],
        URDF,
        &["line 4", "joint 'j'", "<dynamcis>", "<dynamics>", "ignored"],
    );

    let massless = robot(&format!(
        "{}\n<link name=\"b\"><inertail><mass value=\"1\"/></inertail></link>{}",
        link("a", 1.0, "0 0 0"),
        joint("j", "revolute", "a", "b", Z_AXIS)
    ));
    let e = match mrimp_urdf::parse_urdf_with_collisions(&massless, URDF) {
        Ok(_) => panic!("a massless link must not load"),
        Err(e) => e,
    };
    assert_eq!(e.notes().len(), 1, "{e}");
    assert_mentions(
        &e.to_string(),
        URDF,
        &[
            "massless",
            "\n  note: robots/x.urdf: line 3",
            "link 'b'",
            "<inertail>",
        ],
    );
}
