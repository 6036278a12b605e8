//! URDF text → [`Model`]: parse with urdf-rs, validate, merge fixed joints, build.

use mrimp_dynamics::{
    Frame, Inertia, Joint, JointKind, JointLimits, Model, ModelBuilder, ModelError, Transform,
};
use nalgebra::Vector3;
use urdf_rs::JointType;

use crate::collision::{link_collisions, CollisionShape};
use crate::error::{ErrorKind, LoadError};
use crate::inertia::{check_finite, in_range, link_inertia};
use crate::tree::Tree;

/// Largest |length| accepted in an `<origin xyz>` (m).
pub const MAX_LENGTH: f64 = 1e3;
/// Largest |angle| accepted in an `<origin rpy>` (rad).
pub const MAX_ANGLE: f64 = 1e3;
/// Largest mass accepted (kg).
pub const MAX_MASS: f64 = 1e6;
/// Largest |entry| of an inertia tensor accepted (kg·m²).
pub const MAX_MOMENT: f64 = 1e6;
/// Largest `<dynamics>` damping (N·m·s/rad) or friction (N·m) accepted.
pub const MAX_COEFFICIENT: f64 = 1e9;

/// Parses URDF text into a [`Model`] (without drives) and the loader's warnings.
///
/// `source` names the file in error messages. Bodies are numbered in URDF tree order (see the
/// crate documentation), fixed joints are merged into their parent body, and every link becomes
/// a frame named after it.
pub fn parse_urdf_str(xml: &str, source: &str) -> Result<(Model, Vec<String>), LoadError> {
    parse_urdf_with_collisions(xml, source).map(|p| (p.model, p.warnings))
}

/// What [`parse_urdf_with_collisions`] returns.
#[derive(Clone, Debug)]
pub struct ParsedUrdf {
    pub model: Model,
    pub warnings: Vec<String>,
    /// The `<collision>` primitives of every link, in tree order (root first), each in its
    /// body's frame (see [`CollisionShape`]).
    pub collisions: Vec<CollisionShape>,
}

/// [`parse_urdf_str`] that also returns the links' `<collision>` primitives. Meshes are skipped
/// with a warning (never opened); a zero, negative or non-finite size is an error naming the
/// link and the field.
pub fn parse_urdf_with_collisions(xml: &str, source: &str) -> Result<ParsedUrdf, LoadError> {
    let err = |kind| LoadError::new(source, kind);
    let element_warnings = crate::xmlcheck::check(xml).map_err(err)?;
    let robot = urdf_rs::read_from_string(xml).map_err(|e| {
        let message = e.to_string();
        let message = message
            .strip_prefix("custom: ")
            .map(str::to_owned)
            .unwrap_or(message);
        let message = if message == "No elements found" {
            format!("{message} (the XML is not well-formed or has no root element)")
        } else {
            message
        };
        err(ErrorKind::Xml { message })
    })?;
    // the element warnings carry a line number, which needs the file's name to be found
    let element_warnings: Vec<String> = element_warnings
        .into_iter()
        .map(|w| format!("{source}: {w}"))
        .collect();
    match build(&robot) {
        Ok(mut parsed) => {
            parsed.warnings.splice(0..0, element_warnings);
            Ok(parsed)
        }
        // an ignored element is often the cause (a misspelt <inertial> leaves a massless link)
        Err(kind) => Err(err(kind).with_notes(element_warnings)),
    }
}

fn build(robot: &urdf_rs::Robot) -> Result<ParsedUrdf, ErrorKind> {
    for link in &robot.links {
        check_finite(link)?;
    }
    let mut kinds = Vec::with_capacity(robot.joints.len());
    for joint in &robot.joints {
        check_joint_finite(joint)?;
        kinds.push(joint_kind(joint)?);
    }
    let link_names: Vec<&str> = robot.links.iter().map(|l| l.name.as_str()).collect();
    let ends: Vec<(&str, &str, &str)> = robot
        .joints
        .iter()
        .map(|j| {
            (
                j.name.as_str(),
                j.parent.link.as_str(),
                j.child.link.as_str(),
            )
        })
        .collect();
    let tree = Tree::new(&link_names, &ends)?;
    let inertias = robot
        .links
        .iter()
        .map(link_inertia)
        .collect::<Result<Vec<Inertia>, _>>()?;

    let mut warnings = Vec::new();
    // Where each link sits: (body, body_X_link); links rigidly attached to the base have body None.
    let mut place: Vec<(Option<usize>, Transform)> =
        vec![(None, Transform::IDENTITY); robot.links.len()];
    let mut bodies: Vec<(Joint, Inertia)> = Vec::new();
    let mut frames = vec![Frame {
        name: robot.links[tree.root].name.clone(),
        body: None,
        placement: Transform::IDENTITY,
    }];
    for &j in &tree.order {
        let uj = &robot.joints[j];
        let (p, c) = tree.ends[j];
        let (body, body_x_parent) = place[p];
        let origin = Transform::from_xyz_rpy(*uj.origin.xyz, *uj.origin.rpy);
        let body_x_child = body_x_parent.compose(&origin);
        let child_name = robot.links[c].name.clone();
        match kinds[j] {
            None => {
                // Fixed joint: the child is part of the parent's body. On the fixed base its
                // mass never enters the dynamics.
                if let Some(b) = body {
                    bodies[b].1 += body_x_child.act_inertia(&inertias[c]);
                }
                place[c] = (body, body_x_child);
                frames.push(Frame {
                    name: child_name,
                    body,
                    placement: body_x_child,
                });
            }
            Some(kind) => {
                let joint = moving_joint(uj, kind, body, body_x_child, child_name.clone())?;
                if let Some(m) = &uj.mimic {
                    warnings.push(format!(
                        "joint '{}' mimics joint '{}': loaded as an independent joint (the \
                         <mimic> coupling is ignored)",
                        uj.name, m.joint
                    ));
                }
                warnings.extend(limit_warnings(uj, kind));
                let index = bodies.len();
                bodies.push((joint, inertias[c]));
                place[c] = (Some(index), Transform::IDENTITY);
                frames.push(Frame {
                    name: child_name,
                    body: Some(index),
                    placement: Transform::IDENTITY,
                });
            }
        }
    }

    // Collision primitives in tree order: the root, then each joint's child.
    let mut collisions = Vec::new();
    let links = std::iter::once(tree.root).chain(tree.order.iter().map(|&j| tree.ends[j].1));
    for l in links {
        link_collisions(&robot.links[l], place[l], &mut collisions, &mut warnings)?;
    }

    let mut builder = ModelBuilder::new(robot.name.clone(), robot.links[tree.root].name.clone());
    let body_names: Vec<(String, String)> = bodies
        .iter()
        .map(|(j, _)| (j.name.clone(), j.body_name.clone()))
        .collect();
    for (joint, inertia) in bodies {
        builder.add_joint(joint, inertia);
    }
    for frame in frames {
        builder.add_frame(frame);
    }
    let model = builder.build().map_err(|e| match e {
        ModelError::MasslessSubtree { joint } => {
            let link = body_names
                .iter()
                .find(|(j, _)| *j == joint)
                .map(|(_, l)| l.clone())
                .unwrap_or_default();
            ErrorKind::MasslessSubtree { joint, link }
        }
        other => ErrorKind::Model(other),
    })?;
    Ok(ParsedUrdf {
        model,
        warnings,
        collisions,
    })
}

/// `Some(kind)` for a moving joint, `None` for a fixed one, an error for the unsupported types.
fn joint_kind(joint: &urdf_rs::Joint) -> Result<Option<JointKind>, ErrorKind> {
    match joint.joint_type {
        JointType::Revolute | JointType::Continuous => Ok(Some(JointKind::Revolute)),
        JointType::Prismatic => Ok(Some(JointKind::Prismatic)),
        JointType::Fixed => Ok(None),
        JointType::Floating | JointType::Planar | JointType::Spherical => {
            Err(ErrorKind::UnsupportedJoint {
                joint: joint.name.clone(),
                kind: format!("{:?}", joint.joint_type).to_lowercase(),
            })
        }
    }
}

fn check_joint_finite(joint: &urdf_rs::Joint) -> Result<(), ErrorKind> {
    let l = &joint.limit;
    let d = joint.dynamics.clone().unwrap_or_default();
    let finite: [(&str, &[f64]); 5] = [
        ("<origin xyz>", &joint.origin.xyz[..]),
        ("<origin rpy>", &joint.origin.rpy[..]),
        ("<axis xyz>", &joint.axis.xyz[..]),
        ("<dynamics damping>", &[d.damping]),
        ("<dynamics friction>", &[d.friction]),
    ];
    let not_finite = |field: &str, value| ErrorKind::NotFinite {
        element: format!("joint '{}'", joint.name),
        field: field.to_owned(),
        value,
    };
    for (field, values) in finite {
        if let Some(&v) = values.iter().find(|v| !v.is_finite()) {
            return Err(not_finite(field, v));
        }
    }
    let element = format!("joint '{}'", joint.name);
    let bounds: [(&str, &[f64], f64, &str); 4] = [
        ("<origin xyz>", &joint.origin.xyz[..], MAX_LENGTH, "m"),
        ("<origin rpy>", &joint.origin.rpy[..], MAX_ANGLE, "rad"),
        (
            "<dynamics damping>",
            &[d.damping],
            MAX_COEFFICIENT,
            "N·m·s/rad",
        ),
        ("<dynamics friction>", &[d.friction], MAX_COEFFICIENT, "N·m"),
    ];
    for (field, values, limit, unit) in bounds {
        in_range(&element, field, values, limit, unit)?;
    }
    // Limits may be infinite (unlimited; URDF 1.2 writes omitted limits so), never NaN.
    for (field, v) in [
        ("<limit lower>", l.lower),
        ("<limit upper>", l.upper),
        ("<limit velocity>", l.velocity),
        ("<limit effort>", l.effort),
    ] {
        if v.is_nan() {
            return Err(not_finite(field, v));
        }
    }
    Ok(())
}

/// True when the joint had no `<limit>` element (urdf-rs then reports all zeros).
fn limit_absent(joint: &urdf_rs::Joint) -> bool {
    joint.limit == urdf_rs::JointLimit::default()
}

fn limits(joint: &urdf_rs::Joint) -> Result<JointLimits, ErrorKind> {
    let l = &joint.limit;
    if limit_absent(joint) {
        return Ok(JointLimits::UNLIMITED);
    }
    let bad = |problem: String| ErrorKind::BadLimits {
        joint: joint.name.clone(),
        problem,
    };
    for (name, v) in [("velocity", l.velocity), ("effort", l.effort)] {
        if v < 0.0 {
            return Err(bad(format!("{name} {v} is negative")));
        }
    }
    if joint.joint_type == JointType::Continuous {
        return Ok(JointLimits {
            velocity: l.velocity,
            effort: l.effort,
            ..JointLimits::UNLIMITED
        });
    }
    if l.lower > l.upper {
        return Err(bad(format!(
            "lower {} is greater than upper {}",
            l.lower, l.upper
        )));
    }
    Ok(JointLimits {
        lower: l.lower,
        upper: l.upper,
        velocity: l.velocity,
        effort: l.effort,
    })
}

fn limit_warnings(joint: &urdf_rs::Joint, kind: JointKind) -> Option<String> {
    if joint.joint_type == JointType::Continuous {
        return None;
    }
    let what = match kind {
        JointKind::Revolute => "revolute",
        JointKind::Prismatic => "prismatic",
    };
    if limit_absent(joint) {
        return Some(format!(
            "joint '{}': {what} joint without <limit>: loaded as unlimited",
            joint.name
        ));
    }
    (joint.limit.lower == 0.0 && joint.limit.upper == 0.0).then(|| {
        format!(
            "joint '{}': <limit> lower = upper = 0 (the URDF default when they are omitted): \
             the joint has no range of motion",
            joint.name
        )
    })
}

fn moving_joint(
    joint: &urdf_rs::Joint,
    kind: JointKind,
    parent: Option<usize>,
    placement: Transform,
    body_name: String,
) -> Result<Joint, ErrorKind> {
    let axis = Vector3::from(*joint.axis.xyz);
    // Scaled first: the squares of a large axis would overflow to an infinite norm.
    let scale = axis.amax();
    let axis = if scale > 0.0 { axis / scale } else { axis };
    let norm = if scale > 1e-12 { axis.norm() } else { 0.0 };
    if norm < 1e-12 {
        return Err(ErrorKind::ZeroAxis {
            joint: joint.name.clone(),
        });
    }
    let dynamics = joint.dynamics.clone().unwrap_or_default();
    for (field, value) in [
        ("damping", dynamics.damping),
        ("friction", dynamics.friction),
    ] {
        if value < 0.0 {
            return Err(ErrorKind::NegativeDynamics {
                joint: joint.name.clone(),
                field,
                value,
            });
        }
    }
    Ok(Joint {
        name: joint.name.clone(),
        body_name,
        kind,
        axis: axis / norm,
        parent,
        placement,
        limits: limits(joint)?,
        damping: dynamics.damping,
        friction: dynamics.friction,
    })
}
