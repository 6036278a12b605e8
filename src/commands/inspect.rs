//! `mrimp inspect ROBOT.urdf [--motors FILE] [--json]`: what the loader made of a robot.
//!
//! Joints in model order (type, axis, parent body, limits, damping, friction), bodies (mass,
//! centre of mass, inertia about it, and the links merged into each by fixed joints), the
//! fixed base, frames, the parameter counts (10 per body, and the number of base parameters of
//! the inertial and, with drives, the voltage-level regressor), the drive data per joint and
//! the loader's warnings. Tables by default, one JSON object with `--json`.
//!
//! The motor sidecar is optional here ([`DriveRequirement::IfPresent`]).

use mrimp_dynamics::base_parameters::{BaseParameters, RANK_TOLERANCE};
use mrimp_dynamics::regressor::voltage_parameter_names;
use mrimp_dynamics::{Drive, JointKind, Model};
use mrimp_urdf::{CollisionGeometry, CollisionShape, DriveRequirement, Robot};
use nalgebra::{Rotation3, Vector3};
use serde::Serialize;

use super::{load, rows, write_json, write_stdout};
use crate::cli::InspectArgs;
use crate::error::Error;

/// Random states stacked for the base-parameter rank.
pub const BASE_PARAMETER_SAMPLES: usize = 30;
/// Seed of those states (fixed, so the counts are reproducible).
pub const BASE_PARAMETER_SEED: u64 = 1;

pub fn run(args: &InspectArgs) -> Result<(), Error> {
    let mut robot = load(
        &args.urdf,
        args.motors.as_deref(),
        DriveRequirement::IfPresent,
    )?;
    if let Some(g) = args.gravity {
        robot.model = robot.model.with_gravity(g);
    }
    let report = Report::new(&robot);
    if args.json {
        write_json(&report)
    } else {
        write_stdout(&report.to_text())
    }
}

// ---- the report (also the JSON schema) -------------------------------------------------------

#[derive(Debug, Serialize)]
struct Report {
    robot: String,
    urdf: String,
    /// The sidecar read, `null` without drives.
    motors: Option<String>,
    /// The root link; it and every link fixed to it are the immobile base.
    base: String,
    /// Links rigidly attached to the base (the root first); their mass is ignored.
    base_links: Vec<String>,
    /// m/s², world (root link) coordinates: mrimp's default or `--gravity`.
    gravity: [f64; 3],
    joints: Vec<JointInfo>,
    bodies: Vec<BodyInfo>,
    frames: Vec<FrameInfo>,
    /// The URDF's `<collision>` primitives in body frames (meshes are skipped with a warning),
    /// what a scenario's `link_contacts` tests against the environment.
    collisions: Vec<CollisionInfo>,
    parameters: ParameterInfo,
    /// One entry per joint in model order; empty without a sidecar.
    drives: Vec<DriveInfo>,
    warnings: Vec<String>,
}

#[derive(Debug, Serialize)]
struct JointInfo {
    index: usize,
    name: String,
    /// `revolute` or `prismatic` (URDF `continuous` is revolute without position limits).
    #[serde(rename = "type")]
    kind: &'static str,
    /// Unit axis in the joint (body) frame.
    axis: [f64; 3],
    /// Name of the parent body (its first link), or of the base link.
    parent: String,
    /// The joint that moves the parent body, `null` when the parent is the base.
    parent_joint: Option<String>,
    /// The body this joint moves (its first link).
    body: String,
    /// rad or m; `null` when unlimited.
    lower: Option<f64>,
    upper: Option<f64>,
    /// rad/s or m/s; `null` when not given.
    velocity_limit: Option<f64>,
    /// N·m or N; `null` when not given.
    effort_limit: Option<f64>,
    /// N·m·s/rad or N·s/m.
    damping: f64,
    /// N·m or N.
    friction: f64,
}

#[derive(Debug, Serialize)]
struct BodyInfo {
    index: usize,
    /// The body's first link.
    name: String,
    joint: String,
    /// kg.
    mass: f64,
    /// Centre of mass in the body frame (m), `null` for a massless body.
    com: Option<[f64; 3]>,
    /// Rotational inertia about the centre of mass, body axes (kg·m²), rows.
    inertia_about_com: Vec<Vec<f64>>,
    /// Every link of the body: the first, then those merged into it through fixed joints.
    links: Vec<String>,
}

#[derive(Debug, Serialize)]
struct CollisionInfo {
    link: String,
    /// Body the shape moves with (its first link), `null` for the base.
    body: Option<String>,
    /// `box`, `cylinder`, `sphere` or `capsule`.
    shape: &'static str,
    /// Sizes (m): box half extents x y z; cylinder and capsule radius, length; sphere radius.
    size: Vec<f64>,
    /// Placement in the body frame: translation (m) and roll-pitch-yaw (rad).
    translation: [f64; 3],
    rpy: [f64; 3],
}

fn collision_info(model: &Model, c: &CollisionShape) -> CollisionInfo {
    let (shape, size) = match c.geometry {
        CollisionGeometry::Box { half_extents } => ("box", vec3(&half_extents).to_vec()),
        CollisionGeometry::Cylinder { radius, length } => ("cylinder", vec![radius, length]),
        CollisionGeometry::Sphere { radius } => ("sphere", vec![radius]),
        CollisionGeometry::Capsule { radius, length } => ("capsule", vec![radius, length]),
    };
    let (roll, pitch, yaw) = Rotation3::from_matrix_unchecked(c.placement.rot).euler_angles();
    CollisionInfo {
        link: c.link.clone(),
        body: c.body.map(|b| model.joint(b).body_name.clone()),
        shape,
        size,
        translation: vec3(&c.placement.trans),
        rpy: [roll, pitch, yaw],
    }
}

#[derive(Debug, Serialize)]
struct FrameInfo {
    name: String,
    /// Body the frame is attached to (its first link), `null` for the base.
    body: Option<String>,
    /// The joint moving that body, `null` for the base.
    joint: Option<String>,
    /// Placement in the body frame: translation (m) and rotation (rows), and the same
    /// rotation as URDF roll-pitch-yaw (rad, R = Rz(yaw)·Ry(pitch)·Rx(roll)).
    translation: [f64; 3],
    rotation: Vec<Vec<f64>>,
    rpy: [f64; 3],
}

#[derive(Debug, Serialize)]
struct ParameterInfo {
    /// Inertial parameters, 10 per body.
    count: usize,
    /// Base (identifiable) parameters of the inertial regressor Y(q, q̇, q̈).
    base_inertial: usize,
    base_inertial_names: Vec<String>,
    /// Parameters of the voltage-level regressor (10 per body + 2 per drive group), `null`
    /// without drives.
    voltage_count: Option<usize>,
    /// Base parameters of the voltage-level regressor, `null` without drives.
    base_voltage: Option<usize>,
    base_voltage_names: Option<Vec<String>>,
    /// What the controller adapts, at this gravity, with a scenario's default
    /// `controller.parameters`: the
    /// regrouped voltage-level base parameters, drive parameters tied across identical motors,
    /// those zero in the nominal model dropped; `controller.gamma` needs one entry each.
    /// `null` without drives.
    adapted: Option<usize>,
    adapted_names: Option<Vec<String>>,
    /// How the base-parameter counts were obtained.
    method: String,
    samples: usize,
    seed: u64,
    rank_tolerance: f64,
}

#[derive(Debug, Serialize)]
#[allow(non_snake_case)]
struct DriveInfo {
    joint: String,
    /// Armature resistance (Ω).
    R: f64,
    /// Armature inductance (H).
    L: f64,
    /// Back-EMF constant (V·s/rad).
    K_b: f64,
    /// Torque constant (N·m/A).
    K_m: f64,
    /// Rotor inertia, motor side (kg·m²).
    J_m: f64,
    /// Rotor damping, motor side (N·m·s/rad).
    B_m: f64,
    /// Gear ratio, link speed / motor speed.
    r: f64,
    /// Voltage limit (V).
    u_max: f64,
    /// Link-side stall torque K_m·u_max/(R·r) (N·m, N for a prismatic joint).
    stall_torque: f64,
    /// Rotor inertia seen at the link, J_m/r² (kg·m²).
    reflected_inertia: f64,
    /// Rotor damping seen at the link, B_m/r² (N·m·s/rad).
    reflected_damping: f64,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

fn vec3(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

fn kind_name(kind: JointKind) -> &'static str {
    match kind {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    }
}

/// Name of body `b` (its first link), or the base link.
fn body_name(model: &Model, body: Option<usize>) -> String {
    match body {
        Some(b) => model.joint(b).body_name.clone(),
        None => model.base_name().to_owned(),
    }
}

fn method_text(g: &Vector3<f64>) -> String {
    format!(
        "numerical rank of the regressor stacked at {BASE_PARAMETER_SAMPLES} random states \
         (seed {BASE_PARAMETER_SEED}), by column-pivoted QR with relative tolerance \
         {RANK_TOLERANCE:e}, with gravity {} m/s²",
        triple(&vec3(g))
    )
}

impl Report {
    fn new(robot: &Robot) -> Self {
        let model = &robot.model;
        let joints = model
            .joints()
            .iter()
            .enumerate()
            .map(|(index, j)| JointInfo {
                index,
                name: j.name.clone(),
                kind: kind_name(j.kind),
                axis: vec3(&j.axis),
                parent: body_name(model, j.parent),
                parent_joint: j.parent.map(|p| model.joint(p).name.clone()),
                body: j.body_name.clone(),
                lower: finite(j.limits.lower),
                upper: finite(j.limits.upper),
                velocity_limit: finite(j.limits.velocity),
                effort_limit: finite(j.limits.effort),
                damping: j.damping,
                friction: j.friction,
            })
            .collect();
        let links_of = |body: Option<usize>| -> Vec<String> {
            let mut links: Vec<String> = model
                .frames()
                .iter()
                .filter(|f| f.body == body)
                .map(|f| f.name.clone())
                .collect();
            // The body's own link first (frames are in tree order, so it already is).
            let first = body_name(model, body);
            if let Some(k) = links.iter().position(|l| *l == first) {
                let own = links.remove(k);
                links.insert(0, own);
            }
            links
        };
        let bodies = model
            .joints()
            .iter()
            .zip(model.inertias())
            .enumerate()
            .map(|(index, (j, inertia))| BodyInfo {
                index,
                name: j.body_name.clone(),
                joint: j.name.clone(),
                mass: inertia.mass,
                com: inertia.com().map(|c| vec3(&c)),
                inertia_about_com: rows(&inertia.inertia_about_com()),
                links: links_of(Some(index)),
            })
            .collect();
        let frames = model
            .frames()
            .iter()
            .map(|f| {
                let (roll, pitch, yaw) =
                    Rotation3::from_matrix_unchecked(f.placement.rot).euler_angles();
                FrameInfo {
                    name: f.name.clone(),
                    body: f.body.map(|b| model.joint(b).body_name.clone()),
                    joint: f.body.map(|b| model.joint(b).name.clone()),
                    translation: vec3(&f.placement.trans),
                    rotation: rows(&f.placement.rot),
                    rpy: [roll, pitch, yaw],
                }
            })
            .collect();
        let inertial = BaseParameters::inertial(model, BASE_PARAMETER_SAMPLES, BASE_PARAMETER_SEED);
        let voltage = model
            .has_drives()
            .then(|| BaseParameters::voltage(model, BASE_PARAMETER_SAMPLES, BASE_PARAMETER_SEED));
        let adapted = model.has_drives().then(|| {
            mrimp::setup::adapted_parameter_set(model, &mrimp::scenario::ParametersFile::default())
        });
        let parameters = ParameterInfo {
            count: model.num_inertial_parameters(),
            base_inertial: inertial.rank(),
            base_inertial_names: inertial.names.clone(),
            voltage_count: model
                .has_drives()
                .then(|| voltage_parameter_names(model).len()),
            base_voltage: voltage.as_ref().map(BaseParameters::rank),
            base_voltage_names: voltage.map(|v| v.names),
            adapted: adapted.as_ref().map(BaseParameters::rank),
            adapted_names: adapted.map(|a| a.names),
            method: method_text(&model.gravity()),
            samples: BASE_PARAMETER_SAMPLES,
            seed: BASE_PARAMETER_SEED,
            rank_tolerance: RANK_TOLERANCE,
        };
        let drives = model
            .joints()
            .iter()
            .zip(model.drives())
            .map(|(j, d)| drive_info(&j.name, d))
            .collect();
        Report {
            robot: model.name().to_owned(),
            urdf: robot.urdf_path.display().to_string(),
            motors: robot.motors_path.as_ref().map(|p| p.display().to_string()),
            base: model.base_name().to_owned(),
            base_links: links_of(None),
            gravity: vec3(&model.gravity()),
            joints,
            bodies,
            frames,
            collisions: robot
                .collisions
                .iter()
                .map(|c| collision_info(model, c))
                .collect(),
            parameters,
            drives,
            warnings: robot
                .warnings
                .iter()
                .cloned()
                .chain(mrimp::holding::holding_warnings(model))
                .collect(),
        }
    }
}

fn drive_info(joint: &str, d: &Drive) -> DriveInfo {
    DriveInfo {
        joint: joint.to_owned(),
        R: d.resistance,
        L: d.inductance,
        K_b: d.back_emf_constant,
        K_m: d.torque_constant,
        J_m: d.rotor_inertia,
        B_m: d.rotor_damping,
        r: d.gear_ratio,
        u_max: d.voltage_limit,
        stall_torque: d.stall_torque(),
        reflected_inertia: d.reflected_inertia(),
        reflected_damping: d.reflected_damping(),
    }
}

// ---- tables ----------------------------------------------------------------------------------

/// A number for a table: up to 6 significant digits, trailing zeros trimmed; `-` for
/// "unlimited".
fn num(x: f64) -> String {
    if !x.is_finite() {
        return if x.is_nan() { "NaN".into() } else { "-".into() };
    }
    if x == 0.0 {
        return "0".into();
    }
    let mag = x.abs().log10().floor();
    if (-4.0..6.0).contains(&mag) {
        let decimals = (5.0 - mag).max(0.0) as usize;
        let s = format!("{x:.decimals$}");
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_owned()
        } else {
            s
        };
        if s == "-0" {
            "0".into()
        } else {
            s
        }
    } else {
        let s = format!("{x:.5e}");
        match s.split_once('e') {
            Some((mantissa, exp)) if mantissa.contains('.') => format!(
                "{}e{exp}",
                mantissa.trim_end_matches('0').trim_end_matches('.')
            ),
            _ => s,
        }
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or_else(|| "-".to_owned(), num)
}

/// Three numbers; rounding noise below 1e-12 (e.g. cos(π/2)) shows as 0.
fn triple(v: &[f64; 3]) -> String {
    v.iter()
        .map(|&x| num(if x.abs() < 1e-12 { 0.0 } else { x }))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Left-aligned columns separated by two spaces, indented by two.
fn table(header: &[&str], body: &[Vec<String>]) -> String {
    let mut widths: Vec<usize> = header.iter().map(|h| h.chars().count()).collect();
    for row in body {
        for (w, cell) in widths.iter_mut().zip(row) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let line = |cells: Vec<&str>| -> String {
        let mut s = String::from(" ");
        for (cell, w) in cells.iter().zip(&widths) {
            s.push(' ');
            s.push_str(cell);
            s.extend(std::iter::repeat_n(' ', w - cell.chars().count() + 1));
        }
        s.trim_end().to_owned() + "\n"
    };
    let mut out = line(header.to_vec());
    for row in body {
        out += &line(row.iter().map(String::as_str).collect());
    }
    out
}

fn list(items: &[String]) -> String {
    if items.is_empty() {
        "-".into()
    } else {
        items.join(", ")
    }
}

impl Report {
    fn to_text(&self) -> String {
        let mut out = String::new();
        out += &format!("robot '{}' from {}\n", self.robot, self.urdf);
        out += &match &self.motors {
            Some(m) => format!("motors: {m}\n"),
            None => {
                "motors: none (no sidecar; pass --motors FILE or add NAME.motors.yaml)\n".into()
            }
        };
        out += &format!(
            "base: {} (fixed; links {}; their mass is ignored)\n",
            self.base,
            list(&self.base_links)
        );
        out += &format!(
            "gravity: {} m/s² (world; --gravity X,Y,Z)\n",
            triple(&self.gravity)
        );

        out += &format!("\njoints ({}, in model order)\n", self.joints.len());
        let body: Vec<Vec<String>> = self
            .joints
            .iter()
            .map(|j| {
                vec![
                    j.index.to_string(),
                    j.name.clone(),
                    j.kind.to_owned(),
                    triple(&j.axis),
                    j.parent.clone(),
                    opt(j.lower),
                    opt(j.upper),
                    opt(j.velocity_limit),
                    opt(j.effort_limit),
                    num(j.damping),
                    num(j.friction),
                ]
            })
            .collect();
        out += &table(
            &[
                "#",
                "name",
                "type",
                "axis",
                "parent body",
                "lower",
                "upper",
                "velocity",
                "effort",
                "damping",
                "friction",
            ],
            &body,
        );
        out += "  units: lower/upper rad, velocity rad/s, effort N·m, damping N·m·s/rad, friction \
                N·m (prismatic: m, m/s, N, N·s/m, N); axis in the joint frame; - = unlimited\n";

        out += &format!("\nbodies ({})\n", self.bodies.len());
        let body: Vec<Vec<String>> = self
            .bodies
            .iter()
            .map(|b| {
                let i = &b.inertia_about_com;
                vec![
                    b.index.to_string(),
                    b.name.clone(),
                    b.joint.clone(),
                    num(b.mass),
                    b.com.as_ref().map_or_else(|| "-".to_owned(), triple),
                    format!("{} {} {}", num(i[0][0]), num(i[1][1]), num(i[2][2])),
                    list(&b.links[1.min(b.links.len())..]),
                ]
            })
            .collect();
        out += &table(
            &[
                "#",
                "body",
                "joint",
                "mass [kg]",
                "COM [m]",
                "Ixx Iyy Izz about COM [kg·m²]",
                "merged links",
            ],
            &body,
        );
        out += "  COM and inertia in the body frame (the frame of the body's first link)\n";

        out += &format!("\nframes ({}, in tree order)\n", self.frames.len());
        let body: Vec<Vec<String>> = self
            .frames
            .iter()
            .map(|f| {
                vec![
                    f.name.clone(),
                    f.body.clone().unwrap_or_else(|| "(base)".into()),
                    triple(&f.translation),
                    triple(&f.rpy),
                ]
            })
            .collect();
        out += &table(
            &["frame", "body", "xyz in body [m]", "rpy in body [rad]"],
            &body,
        );

        if !self.collisions.is_empty() {
            out += &format!(
                "\ncollision shapes ({}, for a scenario's link_contacts)\n",
                self.collisions.len()
            );
            let body: Vec<Vec<String>> = self
                .collisions
                .iter()
                .map(|c| {
                    vec![
                        c.link.clone(),
                        c.body.clone().unwrap_or_else(|| "(base)".into()),
                        c.shape.to_owned(),
                        c.size.iter().map(|&x| num(x)).collect::<Vec<_>>().join(" "),
                        triple(&c.translation),
                        triple(&c.rpy),
                    ]
                })
                .collect();
            out += &table(
                &[
                    "link",
                    "body",
                    "shape",
                    "size [m] (box: half extents; cylinder, capsule: radius length)",
                    "xyz in body [m]",
                    "rpy in body [rad]",
                ],
                &body,
            );
        }

        let p = &self.parameters;
        out += "\nparameters\n";
        out += &format!(
            "  inertial: {} (10 per body: m, m·c, inertia about the body origin)\n",
            p.count
        );
        out += &format!("  base inertial: {}\n", p.base_inertial);
        match (p.voltage_count, p.base_voltage) {
            (Some(total), Some(base)) => {
                out += &format!(
                    "  voltage level: {total} (10 per body + 2 per drive group), base: {base}\n"
                )
            }
            _ => out += "  voltage level: - (no drives)\n",
        }
        if let Some(adapted) = p.adapted {
            out += &format!(
                "  adapted by the controller at this gravity: {adapted} (regrouped, tied across \
                 identical motors, nominal zeros dropped: controller.gamma needs {adapted} \
                 entries)\n"
            );
        }
        out += &format!("  method: {}\n", p.method);

        out += "\ndrives\n";
        if self.drives.is_empty() {
            out += "  none (no motor sidecar)\n";
        } else {
            let body: Vec<Vec<String>> = self
                .drives
                .iter()
                .map(|d| {
                    vec![
                        d.joint.clone(),
                        num(d.R),
                        num(d.L),
                        num(d.K_b),
                        num(d.K_m),
                        num(d.J_m),
                        num(d.B_m),
                        num(d.r),
                        num(d.u_max),
                        num(d.stall_torque),
                    ]
                })
                .collect();
            out += &table(
                &[
                    "joint",
                    "R [Ω]",
                    "L [H]",
                    "K_b [V·s/rad]",
                    "K_m [N·m/A]",
                    "J_m [kg·m²]",
                    "B_m [N·m·s/rad]",
                    "r",
                    "u_max [V]",
                    "stall torque [N·m]",
                ],
                &body,
            );
            out += "  J_m and B_m on the motor side; r = link speed / motor speed; stall torque \
                    K_m·u_max/(R·r) on the link side (N for a prismatic joint)\n";
        }

        out += "\nwarnings\n";
        if self.warnings.is_empty() {
            out += "  none\n";
        } else {
            for w in &self.warnings {
                out += &format!("  {w}\n");
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::num;

    #[test]
    fn numbers_for_tables() {
        assert_eq!(num(0.0), "0");
        assert_eq!(num(15.0), "15");
        assert_eq!(num(0.0002), "0.0002");
        assert_eq!(num(1.23456789), "1.23457");
        assert_eq!(num(-9.81), "-9.81");
        assert_eq!(num(325.0), "325");
        assert_eq!(num(1e-7), "1e-7");
        assert_eq!(num(f64::INFINITY), "-");
        assert_eq!(num(-1e-12 * 0.0), "0");
    }
}
