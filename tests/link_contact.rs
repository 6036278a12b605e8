//! Contact on links other than the tool, checked against physics:
//!
//! (a) virtual work: with a pure spring law the joint torque of the link contacts is minus the
//!     gradient of the contact potential `U(q) = Σ ½ K_e depth²` (central differences);
//! (b) statics: a one-link arm resting on a plane with a ball at its tip settles where
//!     `K_e·depth·L cos q` balances the gravity moment, i.e. `sin q = m g c / (K_e L²)`;
//! (c) the shipped scenario: the upper arm touches its obstacle, and the tool's recorded force
//!     is exactly the tool's own contact force (the link force is not in F_e);
//! and the broad phase never changes a result (pruning on and off give identical derivatives).

use std::path::Path;

use mrimp::setup::link_shape_on_body;
use mrimp_contact::{link_contact, ContactLaw, EnvShape, Environment, ToolShape};
use mrimp_dynamics::kinematics::forward_kinematics;
use mrimp_dynamics::{Data, Model};
use mrimp_sim::{Disturbance, LinkContacts, LinkShapeOnBody, Plant, PlantState, Rk4};
use mrimp_urdf::{load_robot, DriveRequirement};
use nalgebra::{Isometry3, Point3, Rotation3, Translation3, UnitQuaternion, Vector3};
use rand::Rng;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The Panda with drives and every moving link's collision shapes.
fn panda() -> (Model, Vec<LinkShapeOnBody>) {
    let robot = load_robot(
        &root().join("robots/panda.urdf"),
        None,
        DriveRequirement::Required,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let shapes: Vec<LinkShapeOnBody> = robot
        .collisions
        .iter()
        .filter_map(|c| link_shape_on_body(c).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    assert!(shapes.len() >= 8, "{} shapes", shapes.len());
    (robot.model, shapes)
}

fn body_pose(data: &Data, body: usize) -> Isometry3<f64> {
    let x = &data.world_x_body[body];
    let r = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(x.rot));
    Isometry3::from_parts(
        Translation3::from(x.trans),
        UnitQuaternion::new_normalize(*r.quaternion()),
    )
}

/// `U(q) = Σ ½ K depth²` over every (shape, floor) pair, from the kinematics and the contact
/// query alone (independent of the plant's torque code).
fn potential(
    model: &Model,
    data: &mut Data,
    shapes: &[LinkShapeOnBody],
    floor: &EnvShape,
    k: f64,
    q: &[f64],
) -> f64 {
    forward_kinematics(model, data, q);
    shapes
        .iter()
        .map(|s| {
            let pose = body_pose(data, s.body) * s.shape.offset();
            match link_contact(floor, &s.shape, &pose) {
                Ok(Some(c)) => 0.5 * k * c.depth * c.depth,
                Ok(None) => 0.0,
                Err(e) => panic!("{e}"),
            }
        })
        .sum()
}

fn random_q(model: &Model, rng: &mut rand_chacha::ChaCha8Rng) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| {
            let (lo, hi) = (j.limits.lower.max(-2.5), j.limits.upper.min(2.5));
            rng.random_range(lo..hi)
        })
        .collect()
}

/// (a) On random Panda states whose links press into a ceiling at z = 0.8 m (K_e = 1e4 N/m,
/// no damping), the plant's link-contact torque equals −∂U/∂q by central differences with
/// step h = 1e-6 rad. Truncation O(h²·U''') and rounding ε·U/h (U up to 12.5 J here:
/// ≈ 2e-16·12.5/1e-6 ≈ 3e-9 N·m per evaluation, times the lever-arm sums) bound the difference;
/// the tolerance is 1e-6 N·m + 1e-6·|τ| (the worst seen is printed: 8.9e-8 N·m over 87
/// states). A support point switching within ±h (box corners, a cylinder's rim) is the only
/// non-smooth place; such a state would show up as a failure, not be masked.
#[test]
fn link_torque_is_minus_the_gradient_of_the_contact_potential() {
    let (model, shapes) = panda();
    let k = 1e4;
    let floor = EnvShape::half_space(Point3::new(0.0, 0.0, 0.8), -Vector3::z()).expect("ceiling");
    let mut env = Environment::new();
    env.push(floor, ContactLaw::spring(k).expect("law"));
    let n = model.nv();
    let plant = Plant::new(
        model.clone(),
        env,
        model.frame_index("panda_hand_tcp").expect("tcp"),
        ToolShape::point(),
        vec![Disturbance::None; n],
    )
    .and_then(|p| p.with_link_contacts(LinkContacts::new(shapes.clone())))
    .unwrap_or_else(|e| panic!("{e}"));
    let mut ws = plant.workspace();
    let mut data = Data::new(&model);
    let mut rng = mrimp_dynamics::random::rng(7);
    let mut z = vec![0.0; 3 * n];
    let mut dz = vec![0.0; 3 * n];
    let volts = vec![0.0; n];
    let h = 1e-6;
    let mut checked = 0;
    let mut worst = 0.0f64;
    for _ in 0..1500 {
        let q = random_q(&model, &mut rng);
        let u = potential(&model, &mut data, &shapes, &floor, k, &q);
        // Some contact, but not absurdly deep (the single-point model's range).
        if u == 0.0 || u > 0.5 * k * 0.05 * 0.05 {
            continue;
        }
        z[..n].copy_from_slice(&q);
        plant
            .derivative_into(&mut ws, 0.0, &z, &volts, &mut dz)
            .unwrap_or_else(|e| panic!("{e}"));
        let tau = ws.link_contacts().torque().to_vec();
        assert!(ws.link_contacts().count() > 0);
        for i in 0..n {
            let mut qp = q.clone();
            let mut qm = q.clone();
            qp[i] += h;
            qm[i] -= h;
            let grad = (potential(&model, &mut data, &shapes, &floor, k, &qp)
                - potential(&model, &mut data, &shapes, &floor, k, &qm))
                / (2.0 * h);
            let err = (tau[i] + grad).abs();
            worst = worst.max(err);
            assert!(
                err <= 1e-6 + 1e-6 * tau[i].abs(),
                "joint {i} at q = {q:?}: τ = {} vs −∂U/∂q = {}",
                tau[i],
                -grad
            );
        }
        checked += 1;
    }
    assert!(checked >= 40, "only {checked} states in contact");
    eprintln!("virtual work: {checked} states, worst |τ + ∂U/∂q| = {worst:.3e} N·m");
}

/// A one-joint arm about y (link along +x, mass m, COM at c, a ball of radius r at x = L)
/// resting on the plane z = −r: the ball centre is at height −L sin q, the depth is `L sin q`,
/// the contact force `K_e L sin q` acts at horizontal distance `L cos q` from the axis, and the
/// gravity moment is `m g c cos q`, so at rest `sin q = m g c / (K_e L²)`.
const ONE_LINK: &str = r#"<?xml version="1.0"?>
<robot name="one_link">
  <link name="base"/>
  <joint name="pitch" type="revolute">
    <parent link="base"/><child link="arm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" effort="100" velocity="10"/>
  </joint>
  <link name="arm">
    <inertial><origin xyz="0.3 0 0" rpy="0 0 0"/><mass value="2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.06"/></inertial>
    <collision><origin xyz="0.5 0 0" rpy="0 0 0"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
</robot>"#;

const ONE_LINK_MOTORS: &str = "\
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
  pitch: {}
";

/// (b) The arm, released at rest touching the plane with zero voltage, settles at
/// `sin q = m g c/(K_e L²)` = 2·9.81·0.3/(1e4·0.25) = 2.3544e-3: checked to 1e-9 rad after 3 s
/// (the contact damping B_e only removes the motion; it has no force at rest).
#[test]
fn a_link_resting_on_a_plane_settles_where_the_spring_carries_the_load() {
    let parsed = mrimp_urdf::parse_urdf_with_collisions(ONE_LINK, "one_link.urdf")
        .unwrap_or_else(|e| panic!("{e}"));
    let drives =
        mrimp_urdf::parse_motors_str(ONE_LINK_MOTORS, "one_link.motors.yaml", &parsed.model)
            .unwrap_or_else(|e| panic!("{e}"));
    let model = parsed
        .model
        .with_drives(drives)
        .unwrap_or_else(|e| panic!("{e}"));
    let shapes: Vec<LinkShapeOnBody> = parsed
        .collisions
        .iter()
        .filter_map(|c| link_shape_on_body(c).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let (m, g, c, l, r, k) = (2.0, 9.81, 0.3, 0.5, 0.03, 1e4);
    let mut env = Environment::new();
    env.push(
        EnvShape::half_space(Point3::new(0.0, 0.0, -r), Vector3::z()).expect("plane"),
        ContactLaw::new(k, 30.0).expect("law"),
    );
    // The tool frame is the arm itself; its point never reaches the plane.
    let frame = model.frame_index("arm").expect("frame");
    let plant = Plant::new(model, env, frame, ToolShape::point(), vec![])
        .and_then(|p| p.with_link_contacts(LinkContacts::new(shapes)))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut ws = plant.workspace();
    let mut z = vec![0.0; 3];
    PlantState::at_rest(vec![0.0]).write_flat(&mut z);
    let volts = [0.0];
    let mut rk4 = Rk4::new(3);
    let h = 1e-4;
    for step in 0..30_000 {
        rk4.step(step as f64 * h, h, &mut z, |_, t, z, dz| {
            plant.derivative_into(&mut ws, t, z, &volts, dz)
        })
        .unwrap_or_else(|e| panic!("{e}"));
    }
    let expected = (m * g * c / (k * l * l)).asin();
    assert!(
        (z[0] - expected).abs() < 1e-9 && z[1].abs() < 1e-7,
        "q = {} (expected {expected}), q̇ = {}",
        z[0],
        z[1]
    );
    // The depth at rest is L sin q (m): 1.1772 mm.
    let mut dz = [0.0; 3];
    plant
        .derivative_into(&mut ws, 0.0, &z, &volts, &mut dz)
        .unwrap_or_else(|e| panic!("{e}"));
    let depth = ws.link_contacts().max_depth();
    assert!((depth - m * g * c / (k * l)).abs() < 1e-9, "depth {depth}");
    assert!((ws.link_contacts().normal_forces()[0] - k * depth).abs() < 1e-6);
}

/// (c) The shipped scenario: the upper arm reports contact with its obstacle, and every
/// recorded F_e is the tool ball's own spring force K·(R − |p − C|)·n at the recorded tool
/// point (to 1e-9 N), so the link's force never enters the measured force.
#[test]
fn the_shipped_scenario_reports_the_link_and_keeps_the_tool_force_clean() {
    let f = mrimp::scenario::load(&root().join("scenarios/three_link_link_contact.yaml"))
        .unwrap_or_else(|e| panic!("{e}"));
    let robot = load_robot(
        &root().join("robots/three_link.urdf"),
        None,
        DriveRequirement::Required,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (r, upper) = run_with_upper_arm_contact(&f, &robot);
    assert!(upper.first_contact_s > 0.0 && upper.first_contact_s < f.duration);
    // The tool's ball: centre (0.55, 0, 0.12), R = 0.05, K = 2000.
    let (center, radius, k) = (Vector3::new(0.55, 0.0, 0.12), 0.05, 2000.0);
    let rec = &r.record;
    let col = |name: &str| {
        rec.column(name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (px, py, pz) = (col("tool_x"), col("tool_y"), col("tool_z"));
    let (fx, fy, fz) = (col("F_e_x"), col("F_e_y"), col("F_e_z"));
    let mut in_contact = 0;
    for i in 0..px.len() {
        let p = Vector3::new(px[i], py[i], pz[i]);
        let d = p - center;
        let depth = radius - d.norm();
        // F_e is the force on the environment: −K·depth·n, n out of the ball.
        let expected = if depth > 0.0 {
            in_contact += 1;
            -d.normalize() * (k * depth)
        } else {
            Vector3::zeros()
        };
        let got = Vector3::new(fx[i], fy[i], fz[i]);
        assert!(
            (got - expected).amax() < 1e-9,
            "row {i}: F_e = {got} vs the tool's own {expected}"
        );
    }
    assert!(in_contact > 10, "the tool should press on its ball too");
    assert!(r.summary.peak_contact_force_n > 1.0);
}

/// The broad phase is conservative: on random Panda states around a ceiling and a ball
/// (spring and damped laws), the derivative with pruning on equals the one with pruning off
/// exactly (every skipped pair would have given no contact; the sums run in the same order).
#[test]
fn pruning_never_changes_the_result() {
    let (model, shapes) = panda();
    let n = model.nv();
    let mut env = Environment::new();
    env.push(
        EnvShape::half_space(Point3::new(0.0, 0.0, 0.8), -Vector3::z()).expect("ceiling"),
        ContactLaw::spring(1e4).expect("law"),
    );
    env.push(
        EnvShape::ball(0.15, Point3::new(0.35, 0.1, 0.55)).expect("ball"),
        ContactLaw::new(5e3, 40.0).expect("law"),
    );
    let make = |broad: bool| {
        Plant::new(
            model.clone(),
            env.clone(),
            model.frame_index("panda_hand_tcp").expect("tcp"),
            ToolShape::point(),
            vec![Disturbance::None; n],
        )
        .and_then(|p| {
            p.with_link_contacts(LinkContacts::new(shapes.clone()).with_broad_phase(broad))
        })
        .unwrap_or_else(|e| panic!("{e}"))
    };
    let (on, off) = (make(true), make(false));
    let (mut ws_on, mut ws_off) = (on.workspace(), off.workspace());
    let mut rng = mrimp_dynamics::random::rng(11);
    let volts = vec![1.0; n];
    let (mut a, mut b) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
    let mut touching = 0;
    for _ in 0..500 {
        let mut z = random_q(&model, &mut rng);
        z.extend((0..2 * n).map(|_| rng.random_range(-1.0..1.0)));
        on.derivative_into(&mut ws_on, 0.0, &z, &volts, &mut a)
            .unwrap_or_else(|e| panic!("{e}"));
        off.derivative_into(&mut ws_off, 0.0, &z, &volts, &mut b)
            .unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(a, b, "at z = {z:?}");
        assert_eq!(
            ws_on.link_contacts().torque(),
            ws_off.link_contacts().torque()
        );
        touching += usize::from(ws_on.link_contacts().count() > 0);
    }
    assert!(
        (50..=450).contains(&touching),
        "{touching} of 500 states touch"
    );
}

/// `link_contacts` values: `none` is the default, `all` and lists parse, anything else is an
/// error naming the field; unknown, base and primitive-less links and unsupported pairs are
/// setup errors naming `link_contacts[k]` or the link and `environment[k]`.
#[test]
fn link_contacts_field_errors_name_the_field() {
    let path = root().join("scenarios/three_link_link_contact.yaml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{e}"));
    let robot = load_robot(
        &root().join("robots/three_link.urdf"),
        None,
        DriveRequirement::Required,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let with = |value: &str| text.replace("link_contacts: all", &format!("link_contacts: {value}"));
    let setup_error = |value: &str| {
        let f = mrimp::scenario::parse(&with(value), &path).unwrap_or_else(|e| panic!("{e}"));
        match mrimp::setup::build_with_collisions(&f, &robot.model, &robot.collisions) {
            Ok(_) => panic!("{value}: expected a setup error"),
            Err(e) => e.to_string(),
        }
    };
    // Default and `none`: no link contacts at all.
    let without = text.replace("link_contacts: all\n", "");
    let f = mrimp::scenario::parse(&without, &path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.link_contacts, mrimp::scenario::LinkContactsFile::None);
    let s = mrimp::setup::build_with_collisions(&f, &robot.model, &robot.collisions)
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(s.link_contacts.is_none());
    // A list selects exactly the named links.
    let f = mrimp::scenario::parse(&with("[upper_arm, forearm]"), &path)
        .unwrap_or_else(|e| panic!("{e}"));
    let s = mrimp::setup::build_with_collisions(&f, &robot.model, &robot.collisions)
        .unwrap_or_else(|e| panic!("{e}"));
    let links = s.link_contacts.unwrap_or_else(|| panic!("on"));
    assert_eq!(links.links(), ["upper_arm", "forearm"]);
    // `all` leaves out the tool's body (forearm) and the base.
    let f = mrimp::scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let s = mrimp::setup::build_with_collisions(&f, &robot.model, &robot.collisions)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        s.link_contacts.map(|l| l.links().to_vec()),
        Some(vec!["turret".to_string(), "upper_arm".to_string()])
    );
    // A wrong keyword is a parse error naming the field.
    let e = mrimp::scenario::parse(&with("some"), &path)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("link_contacts") && e.contains("'some'"), "{e}");
    let e = mrimp::scenario::parse(&with("[upper_arm, upper_arm]"), &path)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("link_contacts[1]") && e.contains("repeated"),
        "{e}"
    );
    let e = setup_error("[upper_arm, elbow]");
    assert!(
        e.contains("link_contacts[1]") && e.contains("'elbow' is not a link"),
        "{e}"
    );
    let e = setup_error("[base_link]");
    assert!(
        e.contains("link_contacts[0]") && e.contains("fixed base"),
        "{e}"
    );
    let e = setup_error("[ee]");
    assert!(
        e.contains("link_contacts[0]") && e.contains("no <collision>"),
        "{e}"
    );
    // Without collision data (plain `build`), `all` is an error, not silently nothing.
    let f = mrimp::scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{e}"));
    let e = mrimp::setup::build(&f, &robot.model)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    assert!(e.contains("link_contacts"), "{e}");
    // A box obstacle in place of the upper arm's ball: against the forearm's box (separating
    // axes) and against the upper arm's cylinder (GJK/EPA) alike, the scenario runs and the
    // upper arm presses on the box.
    let boxed = |links: &str| {
        with(links).replace(
            "  - ball: { center: [0.145, 0, -0.077], radius: 0.040,",
            "  - box: { center: [0.145, 0, -0.077], half_extents: [0.04, 0.04, 0.04],",
        )
    };
    let f = mrimp::scenario::parse(&boxed("[forearm]"), &path).unwrap_or_else(|e| panic!("{e}"));
    mrimp::setup::build_with_collisions(&f, &robot.model, &robot.collisions)
        .unwrap_or_else(|e| panic!("{e}"));
    let f = mrimp::scenario::parse(&boxed("[upper_arm]"), &path).unwrap_or_else(|e| panic!("{e}"));
    run_with_upper_arm_contact(&f, &robot);
}

/// The shipped scenario with its ball obstacle replaced by a bar (a capsule along y through
/// the ball's centre, same radius): the arm moves in the x–z plane, where the bar's section is
/// the ball's, so every recorded upper-arm force must be the ball run's. The ball pair is
/// closed-form point projection; the bar pair goes through the rounded-core GJK distance
/// (capsule axis against the cylinder link), so this checks that path inside the plant.
/// Tolerance 2e-6 N: GJK's stop leaves ≈ 1e-10 m on the depth here (5e-7 N at K_e = 5000 N/m),
/// which the closed loop carries along for 2 s; 3.7e-7 N was seen.
#[test]
fn a_bar_across_the_arm_plane_loads_the_link_as_the_ball_does() {
    let path = root().join("scenarios/three_link_link_contact.yaml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{e}"));
    let ball = "  - ball: { center: [0.145, 0, -0.077], radius: 0.040,";
    assert!(text.contains(ball), "the shipped scenario changed");
    let bar = text.replace(
        ball,
        "  - capsule: { center: [0.145, 0, -0.077], rpy: [1.5707963267948966, 0, 0], \
         half_height: 0.15, radius: 0.040,",
    );
    let robot = load_robot(
        &root().join("robots/three_link.urdf"),
        None,
        DriveRequirement::Required,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let run = |text: &str| {
        let f = mrimp::scenario::parse(text, &path).unwrap_or_else(|e| panic!("{e}"));
        let r = mrimp::run::execute_with_collisions(&f, &robot.model, &robot.collisions, |_| {})
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(r.summary.status.finished, "{:?}", r.summary.status);
        r.record
            .column("F_link[upper_arm]")
            .unwrap_or_else(|| panic!("no F_link[upper_arm] column"))
    };
    let (with_ball, with_bar) = (run(&text), run(&bar));
    assert_eq!(with_ball.len(), with_bar.len());
    let touching = with_ball.iter().filter(|f| **f > 0.0).count();
    assert!(
        touching > 50,
        "the upper arm touches in only {touching} rows"
    );
    let mut worst = 0.0f64;
    for (i, (a, b)) in with_ball.iter().zip(&with_bar).enumerate() {
        assert!((a - b).abs() <= 2e-6, "row {i}: ball {a} N vs bar {b} N");
        worst = worst.max((a - b).abs());
    }
    eprintln!("bar vs ball: {touching} rows in contact, worst |ΔF| = {worst:.3e} N");
}

/// A box whose bottom face is the ceiling z = 0.8 m acts on the Panda's links (cylinders and
/// the hand's box) as the half-space ceiling does: on random states that press links into it,
/// the link-contact torques agree. The half-space pairs are closed-form; the box against a
/// cylinder is GJK/EPA (depth to ≈ 1e-9 m, `crates/mrimp-contact/tests/box_cylinder.rs`), box
/// against box separating axes. States whose deepest link contact is within 1 cm; tolerance
/// 1e-6 N·m + 1e-6·|τ| (the worst seen is printed).
#[test]
fn a_box_face_acts_on_cylinder_links_as_the_plane_does() {
    let (model, shapes) = panda();
    let n = model.nv();
    let law = ContactLaw::spring(1e4).expect("law");
    let mut plane = Environment::new();
    plane.push(
        EnvShape::half_space(Point3::new(0.0, 0.0, 0.8), -Vector3::z()).expect("ceiling"),
        law,
    );
    let mut slab = Environment::new();
    slab.push(
        EnvShape::cuboid(
            Vector3::new(5.0, 5.0, 2.0),
            Isometry3::translation(0.0, 0.0, 2.8),
        )
        .expect("slab"),
        law,
    );
    let make = |env: &Environment| {
        Plant::new(
            model.clone(),
            env.clone(),
            model.frame_index("panda_hand_tcp").expect("tcp"),
            ToolShape::point(),
            vec![Disturbance::None; n],
        )
        .and_then(|p| p.with_link_contacts(LinkContacts::new(shapes.clone())))
        .unwrap_or_else(|e| panic!("{e}"))
    };
    let (a, b) = (make(&plane), make(&slab));
    let (mut ws_a, mut ws_b) = (a.workspace(), b.workspace());
    let mut rng = mrimp_dynamics::random::rng(17);
    let volts = vec![0.0; n];
    let (mut da, mut db) = (vec![0.0; 3 * n], vec![0.0; 3 * n]);
    let (mut touching, mut worst) = (0, 0.0_f64);
    for _ in 0..10_000 {
        let mut z = random_q(&model, &mut rng);
        z.extend((0..2 * n).map(|_| rng.random_range(-1.0..1.0)));
        a.derivative_into(&mut ws_a, 0.0, &z, &volts, &mut da)
            .unwrap_or_else(|e| panic!("{e}"));
        b.derivative_into(&mut ws_b, 0.0, &z, &volts, &mut db)
            .unwrap_or_else(|e| panic!("{e}"));
        // contacts of up to 1 cm (100 N at this K_e); EPA's error on the curved side grows
        // with the depth of the overlap it has to resolve
        let depth = ws_a.link_contacts().max_depth();
        if depth > 0.01 {
            continue;
        }
        let (ta, tb) = (ws_a.link_contacts().torque(), ws_b.link_contacts().torque());
        for (x, y) in ta.iter().zip(tb) {
            let d = (x - y).abs();
            worst = worst.max(d);
            assert!(
                d <= 1e-6 + 1e-6 * x.abs(),
                "τ {ta:?} vs {tb:?} at z = {z:?}"
            );
        }
        touching += usize::from(ws_a.link_contacts().count() > 0);
    }
    println!("worst link-torque difference {worst:e} N·m over {touching} touching states");
    assert!(touching >= 50, "{touching} states touch by at most 1 cm");
}

/// Runs `f` to the end and returns the run with the upper arm's link-contact record, which
/// must show more than 1 N.
fn run_with_upper_arm_contact(
    f: &mrimp::scenario::ScenarioFile,
    robot: &mrimp_urdf::Robot,
) -> (mrimp::run::RunResult, mrimp::run::LinkContactSummary) {
    let r = mrimp::run::execute_with_collisions(f, &robot.model, &robot.collisions, |_| {})
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(r.summary.status.finished, "{:?}", r.summary.status);
    let upper = r
        .summary
        .link_contacts
        .iter()
        .find(|l| l.link == "upper_arm")
        .cloned()
        .unwrap_or_else(|| panic!("no upper_arm contact: {:?}", r.summary.link_contacts));
    assert!(upper.peak_normal_force_n > 1.0, "{upper:?}");
    (r, upper)
}
