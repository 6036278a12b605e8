//! The controller on the 3-, 6- and 7-joint arms (`robots/three_link`, `ur5`, `panda`) through
//! the shipped scenarios: free-space tracking of a 3D reference, pressing on a tilted plane and on
//! a ball, both controller variants, and a reference that runs into a singularity.
//!
//! Physics checked: in steady contact the reference model obeys K_R(x_d − x_m) = F_e and the
//! force magnitude matches the analytic series spring of K_R and K_e; in free motion the
//! reference error e = x − x_m stays small; voltages stay within ±u_max.

use std::path::Path;

use mrimp::run::{execute, RunResult};
use mrimp::scenario::{self, ScenarioFile, ShapeFile, TrajectoryFile, VariantFile};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn robot(name: &str) -> mrimp_dynamics::Model {
    let urdf = root().join("robots").join(format!("{name}.urdf"));
    match mrimp_urdf::load_robot(&urdf, None, mrimp_urdf::DriveRequirement::Required) {
        Ok(r) => r.model,
        Err(e) => panic!("{e}"),
    }
}

fn scenario(name: &str) -> ScenarioFile {
    match scenario::load(&root().join("scenarios").join(format!("{name}.yaml"))) {
        Ok(f) => f,
        Err(e) => panic!("{e}"),
    }
}

fn run(robot_name: &str, f: &ScenarioFile) -> RunResult {
    let model = robot(robot_name);
    match execute(f, &model, |_| {}) {
        Ok(r) => {
            assert!(
                r.summary.status.finished,
                "{}: {:?}",
                f.name, r.summary.status
            );
            r
        }
        Err(e) => panic!("{}: {e}", f.name),
    }
}

fn last(r: &RunResult, column: &str) -> f64 {
    match r.record.column(column) {
        Some(c) => c.last().copied().unwrap_or(f64::NAN),
        None => panic!("no column {column}"),
    }
}

/// Voltages within ±u_max of each drive (the command is clipped, the applied voltage is the
/// command plus φ = 0 here).
fn assert_voltages_within_limits(robot_name: &str, r: &RunResult) {
    let model = robot(robot_name);
    for (i, (v, d)) in r
        .summary
        .max_abs_voltage_v
        .iter()
        .zip(model.drives())
        .enumerate()
    {
        assert!(
            v.is_finite() && *v <= d.voltage_limit * (1.0 + 1e-12),
            "{}: joint {i}: |v| = {v} V > u_max = {} V",
            r.summary.scenario,
            d.voltage_limit
        );
    }
}

fn final_value(t: &TrajectoryFile) -> f64 {
    match t {
        TrajectoryFile::Constant { value } => *value,
        TrajectoryFile::CosineBlend { to, .. } => *to,
        other => panic!("unexpected trajectory {other:?}"),
    }
}

fn free(robot_name: &str, position_bound: f64, orientation_bound: f64) {
    let f = scenario(&format!("{robot_name}_free"));
    let r = run(robot_name, &f);
    let s = &r.summary;
    assert!(s.contact_onset_s.is_none(), "free motion touched something");
    for (k, (name, e)) in s
        .task_axes
        .iter()
        .zip(&s.reference_error_max_abs_m)
        .enumerate()
    {
        let bound = if k < 3 {
            position_bound
        } else {
            orientation_bound
        };
        assert!(
            e.is_finite() && *e < bound,
            "{name}: max |e| = {e} ≥ {bound}"
        );
    }
    // the desired path is followed in free motion: x_m = x_d exactly (F_e = 0), so the tool
    // ends at x_d within the error bound
    for (k, axis) in ["tool_x", "tool_y", "tool_z"].iter().enumerate() {
        let target = final_value(&f.trajectory[k]);
        let x = last(&r, axis);
        assert!(
            (x - target).abs() < position_bound,
            "{axis}: {x} vs x_d = {target}"
        );
    }
    assert_voltages_within_limits(robot_name, &r);
}

/// Steady contact: K_R(x_d − x_m) = F_e per axis (the reference model), and
/// ‖F_e‖ = K_e d / (1 + K_e nᵀK_R⁻¹n) with d the desired depth along the normal n — here
/// K_R is isotropic, so the denominator is 1 + K_e/K_R.
fn contact(robot_name: &str, shape: &str) {
    let f = scenario(&format!("{robot_name}_{shape}"));
    let r = run(robot_name, &f);
    let s = &r.summary;
    assert!(s.contact_onset_s.is_some(), "no contact");
    let x_d: Vec<f64> = (0..3).map(|k| final_value(&f.trajectory[k])).collect();
    let (k_e, depth) = match &f.environment[0] {
        ShapeFile::HalfSpace {
            point,
            normal,
            stiffness,
            ..
        } => {
            let norm = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
            let d: f64 = (0..3).map(|k| (point[k] - x_d[k]) * normal[k] / norm).sum();
            (*stiffness, d)
        }
        ShapeFile::Ball {
            center,
            radius,
            stiffness,
            ..
        } => {
            let dist = (0..3)
                .map(|k| (x_d[k] - center[k]).powi(2))
                .sum::<f64>()
                .sqrt();
            (*stiffness, radius - dist)
        }
        other => panic!("unexpected shape {other:?}"),
    };
    let k_r = f.controller.impedance.stiffness[0];
    let expected = k_e * depth / (1.0 + k_e / k_r);
    for (k, axis) in ["F_e_x", "F_e_y", "F_e_z"].iter().enumerate() {
        let f_e = last(&r, axis);
        let spring = k_r * s.final_xd_minus_xm_m[k];
        assert!(
            (spring - f_e).abs() < 0.01 * expected,
            "{axis}: K_R(x_d − x_m) = {spring} N vs F_e = {f_e} N"
        );
    }
    // At rest K_R (x_d − x_m) = F_e and F_e = K_e·depth(x) with x = x_m + e, so
    // F_e = K_e (d − e_n) / (1 + K_e/K_R): the tool's tracking error e (x − x_m, the controller's
    // own error) moves the force off the e = 0 value by exactly K_e e_n / (1 + K_e/K_R).
    // Bound it with ‖e‖ ≥ |e_n| and allow 1 % for what is left of the transient.
    let e_norm = (0..3)
        .map(|k| last(&r, &format!("e[{k}]")).powi(2))
        .sum::<f64>()
        .sqrt();
    let tracking = k_e * e_norm / (1.0 + k_e / k_r);
    let force = s.final_contact_force_n;
    assert!(
        (force - expected).abs() <= tracking + 0.01 * expected,
        "‖F_e‖ = {force} N, analytic {expected} N, tracking allowance {tracking} N (‖e‖ = {e_norm} m)"
    );
    // and the tracking error itself is small: the allowance stays below 5 % of the force
    assert!(
        tracking < 0.05 * expected,
        "‖e‖ = {e_norm} m at the end of the run"
    );
    assert_voltages_within_limits(robot_name, &r);
}

#[test]
fn three_link_free_motion() {
    free("three_link", 2e-3, 0.0);
}

#[test]
fn three_link_tilted_plane() {
    contact("three_link", "tilted_plane");
}

#[test]
fn three_link_ball() {
    contact("three_link", "ball");
}

#[test]
fn ur5_free_motion() {
    free("ur5", 2e-3, 5e-3);
}

#[test]
fn ur5_tilted_plane() {
    contact("ur5", "tilted_plane");
}

#[test]
fn ur5_ball() {
    contact("ur5", "ball");
}

#[test]
fn panda_free_motion() {
    free("panda", 2e-3, 5e-3);
}

#[test]
fn panda_tilted_plane() {
    contact("panda", "tilted_plane");
}

#[test]
fn panda_ball() {
    contact("panda", "ball");
}

/// The shipped arm scenarios integrate the plant with one RK4 step per control tick. Halving that
/// step (two substeps) changes the headline figures of each arm's contact run by far less than
/// the 0.5 % the wall scenario's convergence test allows (measured: ≤ 5e-4 relative on every
/// summary figure against four substeps); the contact onset may move by one substep.
#[test]
fn one_plant_step_per_tick_is_converged_on_every_arm() {
    for robot_name in ["three_link", "ur5", "panda"] {
        let coarse_file = scenario(&format!("{robot_name}_tilted_plane"));
        assert_eq!(
            coarse_file.substeps, 1,
            "{robot_name}: the shipped substeps"
        );
        let mut fine_file = coarse_file.clone();
        fine_file.substeps = 2;
        let (coarse, fine) = (run(robot_name, &coarse_file), run(robot_name, &fine_file));
        let (a, b) = (&coarse.summary, &fine.summary);
        let step = coarse_file.control_period;
        let (onset_a, onset_b) = match (a.contact_onset_s, b.contact_onset_s) {
            (Some(x), Some(y)) => (x, y),
            other => panic!("{robot_name}: no contact in both runs: {other:?}"),
        };
        assert!(
            (onset_a - onset_b).abs() <= step * (1.0 + 1e-9),
            "{robot_name}: contact onset {onset_a} s vs {onset_b} s"
        );
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
        let figures = [
            ("peak force", a.peak_contact_force_n, b.peak_contact_force_n),
            (
                "final force",
                a.final_contact_force_n,
                b.final_contact_force_n,
            ),
            (
                "max ‖x − x_d‖ in contact",
                a.target_error_max_norm_contact_m,
                b.target_error_max_norm_contact_m,
            ),
        ];
        for (name, x, y) in figures {
            assert!(
                rel(x, y) < 0.005,
                "{robot_name} {name}: {x} at one substep vs {y} at two"
            );
        }
        for (i, (x, y)) in a
            .max_abs_voltage_v
            .iter()
            .zip(&b.max_abs_voltage_v)
            .enumerate()
        {
            assert!(rel(*x, *y) < 0.005, "{robot_name} max |v[{i}]|: {x} vs {y}");
        }
    }
}

/// The scenario's task as the `paper` variant needs it: m = n, on the Panda by adding the
/// elbow joint `panda_joint3` as a task coordinate (held at q(0)).
fn paper_variant(mut f: ScenarioFile, robot_name: &str) -> ScenarioFile {
    f.controller.variant = VariantFile::Paper;
    if robot_name == "panda" {
        let q3 = f.initial.joint_positions.as_ref().map_or(0.0, |q| q[2]);
        f.task.joints.push("panda_joint3".into());
        f.trajectory.push(TrajectoryFile::Constant { value: q3 });
        let c = &mut f.controller;
        c.impedance.mass.push(0.1);
        c.impedance.damping.push(4.0);
        c.impedance.stiffness.push(20.0);
        c.k1.push(50.0);
        c.k2.push(5.0);
        c.posture = None;
    }
    f
}

#[test]
fn both_variants_run_on_every_arm() {
    for robot_name in ["three_link", "ur5", "panda"] {
        let base = scenario(&format!("{robot_name}_free"));
        for f in [base.clone(), paper_variant(base, robot_name)] {
            let mut f = f;
            f.duration = 0.5;
            let r = run(robot_name, &f);
            let s = &r.summary;
            assert_eq!(s.task_axes.len(), f.task.dimension());
            // the regressor and its regrouped parameters come from the general generator
            assert!(!s.adapted_parameters.is_empty());
            let tool_error: f64 = (0..3)
                .map(|k| {
                    let (x_d, _, _) = mrimp::setup::trajectory(&f.trajectory[k]).eval(0.5);
                    (last(&r, ["tool_x", "tool_y", "tool_z"][k]) - x_d).powi(2)
                })
                .sum::<f64>()
                .sqrt();
            eprintln!(
                "{robot_name} {:?}: tool {tool_error} m from x_d at 0.5 s, max |v| {:?}",
                f.controller.variant, s.max_abs_voltage_v
            );
            // The printed law feeds task row i's Ξ_i into joint i (docs/controller.md §2). On
            // three_link the rows (x, y, z) face the joints (yaw, pitch, pitch): Ξ_x drives
            // the yaw motor, the pairing has no physical sense and the run saturates and drifts
            // (0.66 m at 0.5 s, all motors at 24 V); only "runs, bounded, within ±u_max" holds.
            let bound = if f.controller.variant == VariantFile::Paper && robot_name == "three_link"
            {
                f64::INFINITY
            } else {
                5e-3
            };
            assert!(
                tool_error < bound,
                "{robot_name} {:?}: tool {tool_error} m from x_d at 0.5 s",
                f.controller.variant
            );
            assert_voltages_within_limits(robot_name, &r);
        }
    }
}

#[test]
fn a_reference_through_a_singularity_gives_a_warning_not_nan() {
    // three_link stretched: the reference pulls the tool beyond its reach along x, where J
    // loses rank; damping scheduled on the manipulability keeps q̇_r bounded
    let mut f = scenario("three_link_free");
    f.duration = 1.5;
    f.trajectory[0] = TrajectoryFile::CosineBlend {
        from: 0.7015,
        to: 1.2,
        start: 0.0,
        duration: 1.0,
    };
    f.trajectory[1] = TrajectoryFile::Constant { value: 0.0 };
    f.trajectory[2] = TrajectoryFile::Constant { value: 0.2218 };
    f.controller.jacobian_damping = 0.05;
    f.controller.manipulability_threshold = 0.02;
    let r = run("three_link", &f);
    let s = &r.summary;
    let w = s.min_manipulability.unwrap_or(f64::NAN);
    assert!(w.is_finite() && w < 0.02, "min manipulability {w}");
    assert!(
        s.warnings.iter().any(|m| m.contains("singularity")),
        "{:?}",
        s.warnings
    );
    assert!(r.record.data.iter().all(|x| x.is_finite()));
    assert_voltages_within_limits("three_link", &r);
}
