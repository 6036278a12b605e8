//! URDF and motor-sidecar loading for mrimp: a URDF file becomes a validated
//! [`mrimp_dynamics::Model`], optionally with one [`mrimp_dynamics::Drive`] per joint read from
//! the YAML sidecar `NAME.motors.yaml` (format: `docs/motor-sidecar.md`).
//!
//! ```no_run
//! use std::path::Path;
//! use mrimp_urdf::{load_robot, DriveRequirement};
//!
//! let robot = load_robot(Path::new("robots/two_link.urdf"), None, DriveRequirement::Required)?;
//! assert_eq!(robot.model.nv(), 2);
//! let ee = robot.model.frame_index("ee");
//! # Ok::<(), mrimp_urdf::LoadError>(())
//! ```
//!
//! # API
//!
//! * [`load_urdf`]: a URDF file → [`Robot`] without drives.
//! * [`load_robot`]: a URDF file and its motor sidecar → [`Robot`] with drives, the sidecar being
//!   [`DriveRequirement::Required`] or used [`DriveRequirement::IfPresent`].
//! * [`parse_urdf_str`], [`parse_motors_str`]: the same from text, `source` naming it in errors.
//! * [`sidecar_path_for`]: `dir/NAME.urdf` → `dir/NAME.motors.yaml`.
//! * [`LoadError`]: the one error type; its `Display` names the file, the element or field and
//!   what is wrong, e.g. `robots/x.urdf: joint 'elbow': child link 'link9' does not exist`.
//!
//! Files are read with `std::fs` and parsed with `urdf_rs::read_from_string`; mesh files and
//! `package://` paths are never opened (ROS need not be installed).
//!
//! # What a URDF becomes
//!
//! * **Joints.** `revolute` → [`JointKind::Revolute`](mrimp_dynamics::JointKind) with the
//!   `<limit>` lower/upper/velocity/effort; `continuous` → revolute with unlimited position
//!   (velocity and effort kept); `prismatic` → [`JointKind::Prismatic`](mrimp_dynamics::JointKind);
//!   `fixed` → merged (below). `<dynamics damping friction>` is kept in the joint. A missing
//!   `<origin>` is the identity, a missing `<axis>` is `1 0 0`, axes are normalised. A joint
//!   without `<limit>` is unlimited (with a warning for revolute and prismatic joints, where URDF
//!   requires one); a `<limit>` without lower/upper gives 0, 0 before URDF 1.2 (warned about) and
//!   unlimited from 1.2 on. Infinite limits mean "unlimited".
//! * **Joint order.** Bodies, and so joints, are numbered in **URDF tree order**: depth first
//!   from the root link, the children of a link in the order their joints appear in the file.
//!   This is the joint order of every output (q, τ, voltages, regressors, the sidecar's drives).
//!   A parent body always precedes its children. Branched trees (e.g. an arm with two fingers)
//!   are supported.
//! * **Inertia.** The `<inertial><origin xyz rpy>` is honoured: the tensor is rotated into the
//!   link frame (`I_link = R I Rᵀ`) and the centre of mass placed at `xyz`. A link without
//!   `<inertial>` is massless (the URDF default).
//! * **Fixed joints** are merged into the parent body: the child's spatial inertia is
//!   transformed into the body frame and added (mass, first moment and inertia are lumped, so
//!   the total mass and centre of mass are conserved), recursively along chains of fixed
//!   joints. A moving joint behind a fixed one gets the composed placement.
//! * **Frames.** Every link becomes a [`Frame`](mrimp_dynamics::Frame) named after it, attached
//!   to the body it belongs to, so `model.frame_index("link2")` and tool frames such as `tool0`
//!   or `ee` (children of fixed joints) work. Frames are added in tree order, the root first.
//! * **The base.** The root link and every link rigidly attached to it (through fixed joints
//!   only) are the fixed base: they become frames with `body: None` and **their mass and inertia
//!   are ignored**, as a fixed base's are in the dynamics.
//! * **Warnings** (returned in [`Robot::warnings`], never printed): `<mimic>` joints (loaded as
//!   independent joints), missing or zero-range `<limit>`s, skipped collision meshes, and child
//!   elements URDF does not define inside `<link>`, `<joint>`, `<inertial>`, `<visual>`,
//!   `<collision>` or `<material>` (a misspelt `<inertail>` would otherwise leave a massless
//!   link without a word), each with the file, line and column.
//! * **Collision primitives** ([`Robot::collisions`], [`parse_urdf_with_collisions`]): each
//!   link's `<collision>` box, cylinder, sphere or capsule with its `<origin>`, re-expressed in
//!   the frame of the body the link belongs to (links merged through fixed joints keep theirs).
//!   A `<mesh>` is skipped with a warning naming the link (meshes are unsupported for contact)
//!   and its file is never opened. A size that is zero, negative or not finite is an error
//!   naming the link and the field, e.g.
//!   `robots/x.urdf: link 'forearm' <collision><geometry><cylinder radius>: -0.05 must be > 0`.
//!
//! # Limitations / ignored URDF fields
//!
//! Ignored (parsed by urdf-rs or skipped, never used): `<visual>` (mesh files are never
//! opened), `<collision>` meshes (warned about), `<material>`, `<transmission>`, `<gazebo>`,
//! `<safety_controller>`, `<calibration>`, the `<limit>` acceleration/deceleration/jerk of URDF
//! 1.2, and the semantics of `<mimic>` (the joint stays independent and a warning names it).
//! Numbers inside ignored elements are not checked. Gravity is not a URDF field: the model has
//! mrimp's default, `(0, 0, −9.81)` m/s².
//!
//! Rejected, each with an error naming the file and the element:
//! unreadable files and files over [`MAX_FILE_BYTES`]; malformed XML (with line and column), a
//! `<!DOCTYPE>` (so no entity is ever expanded), nesting deeper than [`MAX_DEPTH`], a missing
//! required URDF element/attribute or a malformed number (with line, column and the element
//! path, e.g. `link 'a' <inertial><mass>`, checked by a pass over the XML before urdf-rs);
//! numbers beyond the plausibility bounds [`MAX_LENGTH`] (m), [`MAX_ANGLE`] (rad), [`MAX_MASS`]
//! (kg), [`MAX_MOMENT`] (kg·m²), [`MAX_COEFFICIENT`] (`<dynamics>`), which are typing or unit
//! errors that would also wreck the floating-point dynamics; duplicate link
//! or joint names; a joint whose parent or child link does not exist; a link that is the child
//! of two joints; a cycle; several root links, or none; `floating`, `planar` and `spherical`
//! joints; a NaN or infinite number in an origin, axis, mass, inertia or `<dynamics>` (NaN also
//! in `<limit>`); a negative mass; an inertia tensor that is not positive (semi-)definite or
//! whose principal moments violate the triangle inequality (relative tolerance 1e-9; the zero
//! tensor of a massless link passes); a zero axis on a moving joint; `<limit>` lower > upper or a
//! negative velocity/effort; negative damping or friction; a moving joint whose subtree carries
//! no mass and no inertia about its axis (a massless link is fine where a fixed joint merges it
//! into a body that has mass). The sidecar's errors are listed at [`parse_motors_str`].

mod collision;
mod error;
mod inertia;
mod motors;
mod tree;
mod urdf;
mod xmlcheck;
pub mod yaml;

use std::path::{Path, PathBuf};

use mrimp_dynamics::Model;

pub use collision::{CollisionGeometry, CollisionShape};
pub use error::{ErrorKind, LoadError, TextPos, ValueOrigin};
pub use inertia::INERTIA_TOLERANCE;
pub use motors::{parse_motors_str, sidecar_path_for, DRIVE_RANGE};
pub use urdf::{
    parse_urdf_str, parse_urdf_with_collisions, ParsedUrdf, MAX_ANGLE, MAX_COEFFICIENT, MAX_LENGTH,
    MAX_MASS, MAX_MOMENT,
};
pub use xmlcheck::MAX_DEPTH;

/// The largest URDF or motor sidecar the loader reads (bytes). A URDF references its meshes
/// instead of containing them, so real files are far below this; the limit keeps a wrong or
/// hostile path (a log, a disk image, `/dev/zero`) from being read into memory.
pub const MAX_FILE_BYTES: u64 = 32 * 1024 * 1024;

/// A loaded robot: the model (with drives when a sidecar was read) and where it came from.
#[derive(Clone, Debug)]
pub struct Robot {
    pub model: Model,
    pub urdf_path: PathBuf,
    /// The motor sidecar that was read, `None` when the model has no drives.
    pub motors_path: Option<PathBuf>,
    /// Things the loader accepted but that deserve a look (e.g. `<mimic>` joints).
    pub warnings: Vec<String>,
    /// The links' `<collision>` primitives in their bodies' frames (meshes skipped).
    pub collisions: Vec<CollisionShape>,
}

/// Whether [`load_robot`] needs a motor sidecar.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DriveRequirement {
    /// The sidecar must exist; a missing one is an error naming the path tried.
    Required,
    /// Without an explicit path, a missing `NAME.motors.yaml` means a model without drives.
    /// An explicitly given path must exist.
    IfPresent,
}

/// Reads at most [`MAX_FILE_BYTES`] (also from pipes and devices, whose size is unknown).
pub fn read_limited(path: &Path, what: &'static str) -> Result<String, LoadError> {
    use std::io::Read;
    let source = path.display().to_string();
    let io = |error| LoadError::new(&source, ErrorKind::Io { what, error });
    let file = std::fs::File::open(path).map_err(io)?;
    let mut text = String::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(LoadError::new(
            &source,
            ErrorKind::TooLarge {
                what,
                limit: MAX_FILE_BYTES,
            },
        ));
    }
    Ok(text)
}

fn read(path: &Path, what: &'static str) -> Result<String, LoadError> {
    read_limited(path, what)
}

/// Loads a URDF file into a model without drives.
pub fn load_urdf(path: &Path) -> Result<Robot, LoadError> {
    let text = read(path, "URDF file")?;
    let parsed = parse_urdf_with_collisions(&text, &path.display().to_string())?;
    Ok(Robot {
        model: parsed.model,
        urdf_path: path.to_path_buf(),
        motors_path: None,
        warnings: parsed.warnings,
        collisions: parsed.collisions,
    })
}

/// Loads a URDF file and its motor sidecar.
///
/// The sidecar is `motors` when given, else [`sidecar_path_for`]`(urdf)`. With
/// [`DriveRequirement::IfPresent`] and no explicit path, a missing sidecar gives a model without
/// drives (`motors_path: None`).
pub fn load_robot(
    urdf: &Path,
    motors: Option<&Path>,
    drives: DriveRequirement,
) -> Result<Robot, LoadError> {
    let robot = load_urdf(urdf)?;
    let motors_path = match motors {
        Some(p) => p.to_path_buf(),
        None => sidecar_path_for(urdf),
    };
    if motors.is_none() && drives == DriveRequirement::IfPresent && !motors_path.exists() {
        return Ok(robot);
    }
    let source = motors_path.display().to_string();
    let text = read(&motors_path, "motor sidecar")?;
    let list = parse_motors_str(&text, &source, &robot.model)?;
    let model = robot
        .model
        .with_drives(list)
        .map_err(|e| LoadError::new(&source, ErrorKind::Model(e)))?;
    Ok(Robot {
        model,
        motors_path: Some(motors_path),
        ..robot
    })
}
