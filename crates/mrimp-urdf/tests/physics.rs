//! The loaded model has the right physics: hand-computed body inertias, rotated inertial frames,
//! fixed-joint merging that conserves mass and first moment, frame placements, tree order.

mod common;

use approx::assert_relative_eq;
use common::{robot, robots_dir, URDF};
use mrimp_dynamics::{Inertia, JointKind, Model, Transform};
use mrimp_urdf::{load_urdf, parse_urdf_str};
use nalgebra::{Matrix3, Vector3};

fn parse(xml: &str) -> (Model, Vec<String>) {
    match parse_urdf_str(xml, URDF) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

fn two_link() -> Model {
    match load_urdf(&robots_dir().join("two_link.urdf")) {
        Ok(r) => r.model,
        Err(e) => panic!("{e}"),
    }
}

fn rx(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}
fn ry(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}
fn rz(a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Parallel axis theorem by hand: inertia about the origin from the one about the COM c.
fn about_origin(i_com: Matrix3<f64>, m: f64, c: Vector3<f64>) -> Matrix3<f64> {
    i_com + (Matrix3::identity() * c.dot(&c) - c * c.transpose()) * m
}

#[test]
fn two_link_body_inertias_match_hand_computation() {
    let model = two_link();
    assert_eq!(model.nv(), 2);
    assert_eq!(
        model.joint_names().collect::<Vec<_>>(),
        ["shoulder", "elbow"]
    );
    assert_eq!(model.base_name(), "base_link");
    // (m, lc, I about the COM about z, ixx) from the paper's Table 1 and the file.
    for (i, (m, lc, i_zz, i_xx)) in [(15.0, 0.5, 5.0, 0.1), (6.0, 0.5, 2.0, 0.04)]
        .into_iter()
        .enumerate()
    {
        let b = model.inertia(i);
        assert_relative_eq!(b.mass, m, epsilon = 1e-12);
        assert_relative_eq!(
            b.first_moment,
            Vector3::new(m * lc, 0.0, 0.0),
            epsilon = 1e-12
        );
        let expected =
            Matrix3::from_diagonal(&Vector3::new(i_xx, i_zz + m * lc * lc, i_zz + m * lc * lc));
        assert_relative_eq!(b.rot_inertia, expected, epsilon = 1e-12);
    }
    // I about the joint axis: 5 + 15·0.25 = 8.75 and 2 + 6·0.25 = 3.5 kg·m².
    assert_relative_eq!(model.inertia(0).rot_inertia[(2, 2)], 8.75, epsilon = 1e-12);
    assert_relative_eq!(model.inertia(1).rot_inertia[(2, 2)], 3.5, epsilon = 1e-12);
}

#[test]
fn two_link_joints_and_limits() {
    let model = two_link();
    let (j0, j1) = (model.joint(0), model.joint(1));
    assert_eq!((j0.parent, j1.parent), (None, Some(0)));
    assert_eq!(
        (j0.kind, j1.kind),
        (JointKind::Revolute, JointKind::Revolute)
    );
    assert_relative_eq!(j0.axis, Vector3::z(), epsilon = 1e-15);
    assert_relative_eq!(
        j1.placement.trans,
        Vector3::new(1.0, 0.0, 0.0),
        epsilon = 1e-15
    );
    assert_relative_eq!(j1.placement.rot, Matrix3::identity(), epsilon = 1e-15);
    // The file writes π to 8 decimals.
    assert_relative_eq!(j0.limits.lower, -std::f64::consts::PI, epsilon = 1e-8);
    assert_relative_eq!(j0.limits.upper, std::f64::consts::PI, epsilon = 1e-8);
    assert_eq!(j0.limits.effort, 325.0);
    assert_eq!(j0.limits.velocity, 10.0);
    assert_eq!(j1.body_name, "link2");
}

#[test]
fn two_link_ee_frame_is_at_the_tip() {
    let model = two_link();
    let ee = match model.frame_index("ee") {
        Some(i) => model.frame(i).clone(),
        None => panic!("no ee frame"),
    };
    assert_eq!(ee.body, Some(1));
    assert_relative_eq!(
        ee.placement.trans,
        Vector3::new(1.0, 0.0, 0.0),
        epsilon = 1e-15
    );
    assert_relative_eq!(ee.placement.rot, Matrix3::identity(), epsilon = 1e-15);
    // Forward kinematics through the frame: the planar elbow arm's tip.
    let (q1, q2) = (0.7_f64, -1.9_f64);
    let world_x_ee = model
        .joint(0)
        .transform(q1)
        .compose(&model.joint(1).transform(q2))
        .compose(&ee.placement);
    let tip = Vector3::new(q1.cos() + (q1 + q2).cos(), q1.sin() + (q1 + q2).sin(), 0.0);
    assert_relative_eq!(world_x_ee.trans, tip, epsilon = 1e-12);
    // Every link is a frame on its body.
    let frame = |n: &str| model.frame_index(n).map(|i| model.frame(i).body);
    assert_eq!(frame("base_link"), Some(None));
    assert_eq!(frame("link1"), Some(Some(0)));
    assert_eq!(frame("link2"), Some(Some(1)));
}

#[test]
fn quarter_turn_inertial_frame_swaps_the_moments() {
    // Principal moments (1, 2, 3) in a frame turned +90° about z: in the link frame the x and
    // y moments swap, and the COM is placed at xyz.
    let xml = robot(
        r#"<link name="base"/>
        <link name="a"><inertial><origin xyz="0.1 0.2 0.3" rpy="0 0 1.5707963267948966"/>
          <mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="2" iyz="0" izz="3"/></inertial></link>
        <joint name="j" type="continuous"><parent link="base"/><child link="a"/></joint>"#,
    );
    let (model, _) = parse(&xml);
    let b = model.inertia(0);
    assert_relative_eq!(
        b.com().unwrap_or_default(),
        Vector3::new(0.1, 0.2, 0.3),
        epsilon = 1e-14
    );
    assert_relative_eq!(
        b.inertia_about_com(),
        Matrix3::from_diagonal(&Vector3::new(2.0, 1.0, 3.0)),
        epsilon = 1e-12
    );
}

#[test]
fn general_rpy_inertial_frame_gives_the_rotated_tensor() {
    let (roll, pitch, yaw) = (0.3, -0.5, 1.1);
    let xml = robot(&format!(
        r#"<link name="base"/>
        <link name="a"><inertial><origin xyz="0.05 -0.02 0.4" rpy="{roll} {pitch} {yaw}"/>
          <mass value="3"/>
          <inertia ixx="0.5" ixy="0.01" ixz="-0.02" iyy="0.4" iyz="0.03" izz="0.3"/></inertial></link>
        <joint name="j" type="revolute"><parent link="base"/><child link="a"/>
          <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#
    ));
    let (model, _) = parse(&xml);
    // URDF rpy: fixed axes x, y, z, i.e. R = Rz(yaw) Ry(pitch) Rx(roll).
    let r = rz(yaw) * ry(pitch) * rx(roll);
    let tensor = Matrix3::new(0.5, 0.01, -0.02, 0.01, 0.4, 0.03, -0.02, 0.03, 0.3);
    let i_com = r * tensor * r.transpose();
    let c = Vector3::new(0.05, -0.02, 0.4);
    let b = model.inertia(0);
    assert_relative_eq!(b.mass, 3.0, epsilon = 1e-14);
    assert_relative_eq!(b.first_moment, c * 3.0, epsilon = 1e-14);
    assert_relative_eq!(b.inertia_about_com(), i_com, epsilon = 1e-12);
    assert_relative_eq!(b.rot_inertia, about_origin(i_com, 3.0, c), epsilon = 1e-12);
    // The trace (sum of principal moments) does not depend on the frame.
    assert_relative_eq!(b.inertia_about_com().trace(), 1.2, epsilon = 1e-12);
}

/// A carriage on a slide, a rotated massive counterweight welded on, a palm with two fingers
/// (a branch), tool frames on each finger and a chain of two fixed joints on the palm.
const BRANCH: &str = r#"<?xml version="1.0"?>
<robot name="branch">
  <link name="base"><inertial><mass value="50"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="pedestal_mount" type="fixed"><parent link="base"/><child link="pedestal"/>
    <origin xyz="0 0 0.5"/></joint>
  <link name="pedestal"><inertial><mass value="20"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
  <joint name="slide" type="prismatic"><parent link="pedestal"/><child link="carriage"/>
    <origin xyz="0 0 0.05"/><axis xyz="2 0 0"/>
    <limit lower="-0.3" upper="0.3" effort="200" velocity="0.5"/>
    <dynamics damping="3.5" friction="1.25"/></joint>
  <link name="carriage"><inertial><origin xyz="0.01 0 0.02"/><mass value="2"/>
    <inertia ixx="0.0013" ixy="0" ixz="0" iyy="0.0019" iyz="0" izz="0.0027"/></inertial></link>
  <joint name="counterweight_mount" type="fixed"><parent link="carriage"/><child link="counterweight"/>
    <origin xyz="-0.06 0 0.01" rpy="0 0 0.7853981633974483"/></joint>
  <link name="counterweight"><inertial><origin xyz="0 0.005 0" rpy="0.4 0 0"/><mass value="0.5"/>
    <inertia ixx="0.000054" ixy="0" ixz="0" iyy="0.000104" iyz="0" izz="0.000083"/></inertial></link>
  <joint name="spin" type="continuous"><parent link="carriage"/><child link="palm"/>
    <origin xyz="0 0 0.04"/><axis xyz="0 0 1"/><limit effort="20" velocity="6"/></joint>
  <link name="palm"><inertial><origin xyz="0.005 0.003 0.015"/><mass value="0.8"/>
    <inertia ixx="0.00038" ixy="0" ixz="0" iyy="0.00038" iyz="0" izz="0.00064"/></inertial></link>
  <joint name="finger_left_joint" type="revolute"><parent link="palm"/><child link="finger_left"/>
    <origin xyz="0 0.025 0.03"/><axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="1.2" effort="5" velocity="4"/></joint>
  <link name="finger_left"><inertial><origin xyz="0 0 0.03"/><mass value="0.1"/>
    <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.000004"/></inertial></link>
  <joint name="finger_left_tip_joint" type="fixed"><parent link="finger_left"/><child link="finger_left_tip"/>
    <origin xyz="0 0 0.06"/></joint>
  <link name="finger_left_tip"/>
  <joint name="camera_mount" type="fixed"><parent link="palm"/><child link="camera_bracket"/>
    <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/></joint>
  <link name="camera_bracket"/>
  <joint name="camera_optical" type="fixed"><parent link="camera_bracket"/><child link="camera"/>
    <origin xyz="0.2 0 0"/></joint>
  <link name="camera"/>
  <joint name="finger_right_joint" type="revolute"><parent link="palm"/><child link="finger_right"/>
    <origin xyz="0 -0.025 0.03"/><axis xyz="-1 0 0"/>
    <limit lower="-0.5" upper="1.2" effort="5" velocity="4"/>
    <mimic joint="finger_left_joint" multiplier="1"/></joint>
  <link name="finger_right"><inertial><origin xyz="0 0 0.03"/><mass value="0.1"/>
    <inertia ixx="0.00003" ixy="0" ixz="0" iyy="0.00003" iyz="0" izz="0.000004"/></inertial></link>
  <joint name="finger_right_tip_joint" type="fixed"><parent link="finger_right"/><child link="finger_right_tip"/>
    <origin xyz="0 0 0.06"/></joint>
  <link name="finger_right_tip"/>
</robot>"#;

#[test]
fn branched_tree_order_parents_and_kinds() {
    let (model, warnings) = parse(BRANCH);
    assert_eq!(
        model.joint_names().collect::<Vec<_>>(),
        ["slide", "spin", "finger_left_joint", "finger_right_joint"]
    );
    let parents: Vec<_> = model.joints().iter().map(|j| j.parent).collect();
    assert_eq!(parents, [None, Some(0), Some(1), Some(1)]);
    assert_eq!(model.children(1), [2, 3]);
    let slide = model.joint(0);
    assert_eq!(slide.kind, JointKind::Prismatic);
    assert_relative_eq!(slide.axis, Vector3::x(), epsilon = 1e-15); // normalised from (2, 0, 0)
    assert_eq!((slide.damping, slide.friction), (3.5, 1.25));
    // The slide sits behind a fixed joint on the base: placements compose.
    assert_relative_eq!(
        slide.placement.trans,
        Vector3::new(0.0, 0.0, 0.55),
        epsilon = 1e-15
    );
    let spin = model.joint(1);
    assert_eq!(spin.kind, JointKind::Revolute);
    assert_eq!(spin.limits.lower, f64::NEG_INFINITY);
    assert_eq!(spin.limits.upper, f64::INFINITY);
    assert_eq!((spin.limits.effort, spin.limits.velocity), (20.0, 6.0));
    assert_relative_eq!(model.joint(3).axis, -Vector3::x(), epsilon = 1e-15);
    // The mimic joint is independent, with a warning naming it.
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(warnings[0].contains("finger_right_joint"), "{warnings:?}");
    assert!(warnings[0].contains("finger_left_joint"), "{warnings:?}");
}

#[test]
fn fixed_joint_merging_matches_hand_computation() {
    let (model, _) = parse(BRANCH);
    let carriage = model.inertia(0);
    // Counterweight COM in the carriage frame: mount origin + Rz(45°)·(0, 0.005, 0).
    let r_mount = rz(std::f64::consts::FRAC_PI_4);
    let c_cw = Vector3::new(-0.06, 0.0, 0.01) + r_mount * Vector3::new(0.0, 0.005, 0.0);
    let c_car = Vector3::new(0.01, 0.0, 0.02);
    assert_relative_eq!(carriage.mass, 2.5, epsilon = 1e-14);
    assert_relative_eq!(
        carriage.first_moment,
        c_car * 2.0 + c_cw * 0.5,
        epsilon = 1e-14
    );
    // Inertia: each part's COM tensor rotated into the carriage frame, then shifted.
    let i_car = Matrix3::from_diagonal(&Vector3::new(0.0013, 0.0019, 0.0027));
    let r_cw = r_mount * rx(0.4);
    let i_cw = r_cw
        * Matrix3::from_diagonal(&Vector3::new(0.000054, 0.000104, 0.000083))
        * r_cw.transpose();
    let expected = about_origin(i_car, 2.0, c_car) + about_origin(i_cw, 0.5, c_cw);
    assert_relative_eq!(carriage.rot_inertia, expected, epsilon = 1e-15);
    // The merged body's centre of mass is the mass-weighted mean.
    assert_relative_eq!(
        carriage.com().unwrap_or_default(),
        (c_car * 2.0 + c_cw * 0.5) / 2.5,
        epsilon = 1e-14
    );
}

#[test]
fn merging_conserves_total_mass_and_first_moment() {
    let (model, _) = parse(BRANCH);
    // Moving links only: the base (50 kg) and the pedestal (20 kg, welded to it) are the fixed
    // base and carry no dynamics.
    let total: f64 = model.inertias().iter().map(|b| b.mass).sum();
    assert_relative_eq!(total, 2.0 + 0.5 + 0.8 + 0.1 + 0.1, epsilon = 1e-14);
    // Total first moment in the world frame at q = 0, by hand from the link COMs.
    let world = world_poses(&model);
    let h: Vector3<f64> = (0..model.nv())
        .map(|i| world[i].act_inertia(model.inertia(i)).first_moment)
        .sum();
    let carriage = Vector3::new(0.0, 0.0, 0.55);
    let c_cw = carriage
        + Vector3::new(-0.06, 0.0, 0.01)
        + rz(std::f64::consts::FRAC_PI_4) * Vector3::new(0.0, 0.005, 0.0);
    let palm = carriage + Vector3::new(0.0, 0.0, 0.04);
    let expected = (carriage + Vector3::new(0.01, 0.0, 0.02)) * 2.0
        + c_cw * 0.5
        + (palm + Vector3::new(0.005, 0.003, 0.015)) * 0.8
        + (palm + Vector3::new(0.0, 0.025, 0.06)) * 0.1
        + (palm + Vector3::new(0.0, -0.025, 0.06)) * 0.1;
    assert_relative_eq!(h, expected, epsilon = 1e-14);
}

#[test]
fn frames_of_fixed_chains_and_the_base() {
    let (model, _) = parse(BRANCH);
    let frame = |n: &str| match model.frame_index(n) {
        Some(i) => model.frame(i).clone(),
        None => panic!("no frame {n}"),
    };
    // Links welded to the root are base frames.
    assert_eq!(frame("base").body, None);
    let pedestal = frame("pedestal");
    assert_eq!(pedestal.body, None);
    assert_relative_eq!(
        pedestal.placement.trans,
        Vector3::new(0.0, 0.0, 0.5),
        epsilon = 1e-15
    );
    // Tool frames on each finger of the branch.
    for (tip, body) in [("finger_left_tip", 2), ("finger_right_tip", 3)] {
        let f = frame(tip);
        assert_eq!(f.body, Some(body));
        assert_relative_eq!(
            f.placement.trans,
            Vector3::new(0.0, 0.0, 0.06),
            epsilon = 1e-15
        );
    }
    // Two fixed joints in a row: (0, 0, 0.1) then Rz(90°)·(0.2, 0, 0) = (0, 0.2, 0.1).
    let camera = frame("camera");
    assert_eq!(camera.body, Some(1));
    assert_relative_eq!(
        camera.placement.trans,
        Vector3::new(0.0, 0.2, 0.1),
        epsilon = 1e-15
    );
    assert_relative_eq!(
        camera.placement.rot,
        rz(std::f64::consts::FRAC_PI_2),
        epsilon = 1e-15
    );
    // The welded counterweight is a frame of the carriage body.
    let cw = frame("counterweight");
    assert_eq!(cw.body, Some(0));
    assert_relative_eq!(
        cw.placement.rot,
        rz(std::f64::consts::FRAC_PI_4),
        epsilon = 1e-15
    );
    // One frame per link, in tree order (depth first, children in file order), the root first.
    let names: Vec<&str> = model.frames().iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "base",
            "pedestal",
            "carriage",
            "counterweight",
            "palm",
            "finger_left",
            "finger_left_tip",
            "camera_bracket",
            "camera",
            "finger_right",
            "finger_right_tip",
        ]
    );
}

#[test]
fn moving_joint_behind_a_fixed_joint_gets_the_composed_placement() {
    let xml = robot(
        r#"<link name="base"/>
        <link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <link name="b"/>
        <link name="c"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="j1" type="continuous"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/></joint>
        <joint name="f" type="fixed"><parent link="a"/><child link="b"/>
          <origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/></joint>
        <joint name="j2" type="continuous"><parent link="b"/><child link="c"/>
          <origin xyz="1 0 0"/><axis xyz="0 1 0"/></joint>"#,
    );
    let (model, _) = parse(&xml);
    let j2 = model.joint(1);
    assert_eq!(j2.parent, Some(0));
    assert_relative_eq!(
        j2.placement.trans,
        Vector3::new(0.0, 1.0, 1.0),
        epsilon = 1e-15
    );
    assert_relative_eq!(
        j2.placement.rot,
        rz(std::f64::consts::FRAC_PI_2),
        epsilon = 1e-15
    );
    // The axis stays in the child (joint) frame.
    assert_relative_eq!(j2.axis, Vector3::y(), epsilon = 1e-15);
}

#[test]
fn urdf_defaults_for_missing_origin_axis_limit_and_inertial() {
    let xml = robot(
        r#"<link name="base"/>
        <link name="a"><inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <link name="tool"/>
        <joint name="j" type="continuous"><parent link="base"/><child link="a"/></joint>
        <joint name="t" type="fixed"><parent link="a"/><child link="tool"/></joint>"#,
    );
    let (model, warnings) = parse(&xml);
    let j = model.joint(0);
    assert_relative_eq!(j.axis, Vector3::x(), epsilon = 1e-15);
    assert_eq!(j.placement, Transform::IDENTITY);
    assert_eq!(j.limits, mrimp_dynamics::JointLimits::UNLIMITED);
    assert_eq!((j.damping, j.friction), (0.0, 0.0));
    assert!(warnings.is_empty(), "{warnings:?}");
    // COM at the link origin, massless tool adds nothing.
    assert_eq!(
        *model.inertia(0),
        Inertia::from_com(2.0, Vector3::zeros(), Matrix3::identity())
    );
}

#[test]
fn revolute_without_limit_is_unlimited_with_a_warning() {
    let xml = robot(
        r#"<link name="base"/>
        <link name="a"><inertial><mass value="2"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="hinge" type="revolute"><parent link="base"/><child link="a"/></joint>"#,
    );
    let (model, warnings) = parse(&xml);
    assert_eq!(
        model.joint(0).limits,
        mrimp_dynamics::JointLimits::UNLIMITED
    );
    assert_eq!(warnings.len(), 1);
    assert!(warnings[0].contains("joint 'hinge'") && warnings[0].contains("<limit>"));
}

/// `world_X_body` of every body at q = 0.
fn world_poses(model: &Model) -> Vec<Transform> {
    let mut world: Vec<Transform> = Vec::with_capacity(model.nv());
    for (i, j) in model.joints().iter().enumerate() {
        let parent = j.parent.map(|p| world[p]).unwrap_or(Transform::IDENTITY);
        world.push(parent.compose(&model.joint(i).transform(0.0)));
    }
    world
}
