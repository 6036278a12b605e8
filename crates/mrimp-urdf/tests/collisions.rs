//! `<collision>` primitives: geometry and placement in the body frame (also through fixed
//! joints), meshes skipped with a warning and never opened, bad sizes rejected with the link
//! and the field named.

mod common;

use common::{joint, link, robot, URDF};
use mrimp_urdf::{load_urdf, parse_urdf_with_collisions, CollisionGeometry, ParsedUrdf};
use nalgebra::Vector3;

fn parse(xml: &str) -> ParsedUrdf {
    match parse_urdf_with_collisions(xml, URDF) {
        Ok(p) => p,
        Err(e) => panic!("expected to load: {e}\n{xml}"),
    }
}

fn error(xml: &str) -> String {
    match parse_urdf_with_collisions(xml, URDF) {
        Ok(_) => panic!("expected an error for\n{xml}"),
        Err(e) => e.to_string(),
    }
}

/// A link with an inertial and the given `<collision>` elements.
fn link_with(name: &str, collisions: &str) -> String {
    let l = link(name, 1.0, "0.1 0 0");
    l.replace("</link>", &format!("{collisions}</link>"))
}

fn collision(origin: &str, geometry: &str) -> String {
    format!("<collision><origin {origin}/><geometry>{geometry}</geometry></collision>")
}

const AXIS_Z: &str = r#"<origin xyz="0 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="2"/>"#;

/// Every primitive keeps its size (box sizes halved) and its origin, on the right body.
#[test]
fn primitives_are_read_with_their_origins() {
    let shapes = [
        collision(
            r#"xyz="0.1 0 0" rpy="0 0 0""#,
            r#"<box size="0.2 0.1 0.05"/>"#,
        ),
        collision(
            r#"xyz="0.2 0 0" rpy="0 1.5707963267948966 0""#,
            r#"<cylinder radius="0.04" length="0.4"/>"#,
        ),
        collision(r#"xyz="0.4 0 0""#, r#"<sphere radius="0.05"/>"#),
        collision(
            r#"xyz="0 0 0.1""#,
            r#"<capsule radius="0.03" length="0.2"/>"#,
        ),
    ]
    .concat();
    let xml = robot(&format!(
        "<link name='base'/>{}{}",
        joint("j1", "revolute", "base", "a", AXIS_Z),
        link_with("a", &shapes)
    ));
    let p = parse(&xml);
    assert!(p.warnings.is_empty(), "{:?}", p.warnings);
    assert_eq!(p.collisions.len(), 4);
    assert!(p
        .collisions
        .iter()
        .all(|c| c.link == "a" && c.body == Some(0)));
    assert_eq!(
        p.collisions[0].geometry,
        CollisionGeometry::Box {
            half_extents: Vector3::new(0.1, 0.05, 0.025)
        }
    );
    assert_eq!(p.collisions[0].placement.trans, Vector3::new(0.1, 0.0, 0.0));
    assert_eq!(
        p.collisions[1].geometry,
        CollisionGeometry::Cylinder {
            radius: 0.04,
            length: 0.4
        }
    );
    // rpy (0, π/2, 0) turns the cylinder's axis (local z) onto the body's x: R_y(π/2)·ẑ = x̂.
    let axis = p.collisions[1].placement.rot * Vector3::z();
    assert!((axis - Vector3::x()).norm() < 1e-15, "{axis}");
    assert_eq!(
        p.collisions[2].geometry,
        CollisionGeometry::Sphere { radius: 0.05 }
    );
    assert_eq!(
        p.collisions[3].geometry,
        CollisionGeometry::Capsule {
            radius: 0.03,
            length: 0.2
        }
    );
    assert_eq!(p.collisions[3].placement.trans, Vector3::new(0.0, 0.0, 0.1));
}

/// A link merged through a fixed joint keeps its shapes, expressed in the parent body's frame:
/// joint origin (0.5, 0, 0) turned 90° about z, collision origin (0.1, 0, 0) in the child link
/// → (0.5, 0.1, 0) in the body. The base link's shapes are on no body.
#[test]
fn merged_links_keep_their_shapes_in_the_body_frame() {
    let xml = robot(&format!(
        "{}{}{}{}{}",
        link_with(
            "base",
            &collision(r#"xyz="0 0 0.05""#, r#"<sphere radius="0.1"/>"#)
        ),
        joint("j1", "revolute", "base", "a", AXIS_Z),
        link("a", 1.0, "0.1 0 0"),
        joint(
            "fix",
            "fixed",
            "a",
            "tip",
            r#"<origin xyz="0.5 0 0" rpy="0 0 1.5707963267948966"/>"#
        ),
        link_with(
            "tip",
            &collision(r#"xyz="0.1 0 0""#, r#"<sphere radius="0.02"/>"#)
        ),
    ));
    let p = parse(&xml);
    assert_eq!(p.collisions.len(), 2);
    assert_eq!(p.collisions[0].link, "base");
    assert_eq!(p.collisions[0].body, None);
    let tip = &p.collisions[1];
    assert_eq!((tip.link.as_str(), tip.body), ("tip", Some(0)));
    let expected = Vector3::new(0.5, 0.1, 0.0);
    assert!(
        (tip.placement.trans - expected).norm() < 1e-15,
        "{}",
        tip.placement.trans
    );
}

/// A mesh is skipped with a warning naming the link; its file (which does not exist here) is
/// never opened, so loading succeeds.
#[test]
fn meshes_are_skipped_with_a_warning_and_never_opened() {
    let dir = std::env::temp_dir().join(format!("mrimp-urdf-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let missing = dir.join("no_such_mesh.stl");
    let xml = robot(&format!(
        "<link name='base'/>{}{}",
        joint("j1", "revolute", "base", "a", AXIS_Z),
        link_with(
            "a",
            &[
                collision(
                    r#"xyz="0 0 0""#,
                    &format!(r#"<mesh filename="{}"/>"#, missing.display())
                ),
                collision(r#"xyz="0 0 0""#, r#"<sphere radius="0.05"/>"#),
            ]
            .concat()
        )
    ));
    let path = dir.join("mesh.urdf");
    std::fs::write(&path, &xml).expect("write the URDF");
    let robot = match load_urdf(&path) {
        Ok(r) => r,
        Err(e) => panic!("a collision mesh must not stop loading: {e}"),
    };
    assert_eq!(robot.collisions.len(), 1, "the sphere is kept");
    assert_eq!(robot.warnings.len(), 1, "{:?}", robot.warnings);
    let w = &robot.warnings[0];
    assert!(
        w.contains("link 'a'") && w.contains("unsupported for contact") && w.contains("mesh"),
        "{w}"
    );
    assert!(!missing.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

/// Zero, negative and NaN sizes are errors naming file, link and field.
#[test]
fn bad_sizes_name_file_link_and_field() {
    let cases = [
        (
            r#"<box size="0.1 0 0.1"/>"#,
            "<collision><geometry><box size>",
            "must be > 0",
        ),
        (
            r#"<cylinder radius="-0.05" length="0.3"/>"#,
            "<collision><geometry><cylinder radius>",
            "-0.05 must be > 0",
        ),
        (
            r#"<cylinder radius="0.05" length="0"/>"#,
            "<collision><geometry><cylinder length>",
            "must be > 0",
        ),
        (
            r#"<sphere radius="NaN"/>"#,
            "<collision><geometry><sphere radius>",
            "not a finite number",
        ),
        (
            r#"<capsule radius="0.02" length="-1"/>"#,
            "<collision><geometry><capsule length>",
            "must be > 0",
        ),
        (
            r#"<box size="0.1 0.1 5000"/>"#,
            "<collision><geometry><box size>",
            "plausible range",
        ),
    ];
    for (geometry, field, problem) in cases {
        let xml = robot(&format!(
            "<link name='base'/>{}{}",
            joint("j1", "revolute", "base", "forearm", AXIS_Z),
            link_with("forearm", &collision(r#"xyz="0 0 0""#, geometry))
        ));
        let msg = error(&xml);
        assert!(
            msg.starts_with(URDF) && msg.contains("link 'forearm'") && msg.contains(field),
            "{geometry}: {msg}"
        );
        assert!(msg.contains(problem), "{geometry}: {msg}");
    }
    // With several collisions the index is named; a bad origin is an error too.
    let xml = robot(&format!(
        "<link name='base'/>{}{}",
        joint("j1", "revolute", "base", "forearm", AXIS_Z),
        link_with(
            "forearm",
            &[
                collision(r#"xyz="0 0 0""#, r#"<sphere radius="0.1"/>"#),
                collision(r#"xyz="0 inf 0""#, r#"<sphere radius="0.1"/>"#),
            ]
            .concat()
        )
    ));
    let msg = error(&xml);
    assert!(
        msg.contains("link 'forearm' <collision>[1]<origin xyz>") && msg.contains("inf"),
        "{msg}"
    );
}
