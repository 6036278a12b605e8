//! Every robot in `robots/` loads with its sidecar, and the loading conserves its mass,
//! first moment and inertia.

mod common;

use std::path::PathBuf;

use approx::assert_relative_eq;
use common::robots_dir;
use mrimp_dynamics::{Inertia, Model, Transform};
use mrimp_urdf::{load_robot, sidecar_path_for, DriveRequirement};
use nalgebra::{Matrix3, Vector3};

fn urdf_files() -> Vec<PathBuf> {
    let dir = robots_dir();
    let entries = match std::fs::read_dir(&dir) {
        Ok(e) => e,
        Err(e) => panic!("cannot list {}: {e}", dir.display()),
    };
    let mut files: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "urdf"))
        .collect();
    files.sort();
    files
}

/// `world_X_body` of every body at q = 0.
fn world_poses(model: &Model) -> Vec<Transform> {
    let mut world: Vec<Transform> = Vec::with_capacity(model.nv());
    for j in model.joints() {
        let parent = j.parent.map(|p| world[p]).unwrap_or(Transform::IDENTITY);
        world.push(parent.compose(&j.transform(0.0)));
    }
    world
}

#[test]
fn every_robot_loads_with_its_sidecar() {
    let files = urdf_files();
    assert!(
        files.len() >= 5,
        "expected the robots of robots/: {files:?}"
    );
    for path in files {
        let robot = match load_robot(&path, None, DriveRequirement::Required) {
            Ok(r) => r,
            Err(e) => panic!("{e}"),
        };
        let name = path.display();
        let model = &robot.model;
        assert_eq!(robot.motors_path, Some(sidecar_path_for(&path)), "{name}");
        assert!(model.has_drives(), "{name}");
        assert!(robot.warnings.is_empty(), "{name}: {:?}", robot.warnings);
        assert_eq!(model.drives().len(), model.nv(), "{name}");

        // Independent reading of the same file with urdf-rs.
        let text = std::fs::read_to_string(&path).unwrap_or_default();
        let urdf = match urdf_rs::read_from_string(&text) {
            Ok(u) => u,
            Err(e) => panic!("{name}: {e}"),
        };
        let moving: Vec<&str> = urdf
            .joints
            .iter()
            .filter(|j| j.joint_type != urdf_rs::JointType::Fixed)
            .map(|j| j.name.as_str())
            .collect();
        assert_eq!(model.nv(), moving.len(), "{name}");
        for j in &moving {
            assert!(model.joint_index(j).is_some(), "{name}: joint {j}");
        }
        for (i, j) in model.joints().iter().enumerate() {
            assert!(j.parent.is_none_or(|p| p < i), "{name}: parents first");
            assert_relative_eq!(j.axis.norm(), 1.0, epsilon = 1e-12);
        }
        assert_eq!(model.frames().len(), urdf.links.len(), "{name}");

        // Conservation: the bodies at q = 0 carry exactly the non-base links' inertia.
        let world = world_poses(model);
        let mut from_links = Inertia::ZERO;
        for link in &urdf.links {
            let f = match model.frame_index(&link.name) {
                Some(f) => model.frame(f),
                None => panic!("{name}: link {} is no frame", link.name),
            };
            let Some(b) = f.body else { continue };
            let i = &link.inertial;
            let t = &i.inertia;
            let tensor = Matrix3::new(
                t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
            );
            let frame = Transform::from_xyz_rpy(*i.origin.xyz, *i.origin.rpy);
            let in_link = Inertia::from_com(
                i.mass.value,
                frame.trans,
                frame.rot * tensor * frame.rot.transpose(),
            );
            from_links += world[b].compose(&f.placement).act_inertia(&in_link);
        }
        let mut from_bodies = Inertia::ZERO;
        for (b, x) in world.iter().enumerate() {
            from_bodies += x.act_inertia(model.inertia(b));
        }
        let scale = 1.0 + from_links.mass;
        assert_relative_eq!(from_bodies.mass, from_links.mass, epsilon = 1e-12 * scale);
        assert_relative_eq!(
            from_bodies.first_moment,
            from_links.first_moment,
            epsilon = 1e-12 * scale
        );
        assert_relative_eq!(
            from_bodies.rot_inertia,
            from_links.rot_inertia,
            epsilon = 1e-12 * scale
        );
        assert!(from_bodies.mass > 0.0, "{name}");
    }
}

#[test]
fn ur5_tool0_coincides_with_wrist_3_link() {
    let path = robots_dir().join("ur5.urdf");
    let model = match load_robot(&path, None, DriveRequirement::Required) {
        Ok(r) => r.model,
        Err(e) => panic!("{e}"),
    };
    let (tool0, wrist) = match (
        model.frame_index("tool0"),
        model.frame_index("wrist_3_link"),
    ) {
        (Some(a), Some(b)) => (model.frame(a).clone(), model.frame(b).clone()),
        _ => panic!("ur5 frames missing"),
    };
    assert_eq!(tool0.body, wrist.body);
    // flange = Rz(-90°)·Ry(-90°), tool0 = flange · Rz(90°)·Rx(90°): the identity.
    assert_relative_eq!(tool0.placement.rot, Matrix3::identity(), epsilon = 1e-12);
    assert_relative_eq!(tool0.placement.trans, Vector3::zeros(), epsilon = 1e-15);
    assert_eq!(model.nv(), 6);
}
