//! From a validated scenario and a loaded robot to the typed pieces of a run: plant model,
//! environment, tool, disturbances, initial state and controller configuration.

use mrimp_contact::{ContactLaw, EnvShape, Environment, LinkGeometry, LinkShape, ToolShape};
use mrimp_control::baselines::{
    PdGravityConfig, PdGravityController, SlotineLiConfig, SlotineLiController,
};
use mrimp_control::{
    axis as task_axis, AxisTrajectory, ConfigError, ControlLaw, ImpedanceConfig,
    ImpedanceController, ImpedanceGains, Leakage, NoiseConfig, NoisyController, Posture,
    Projection, TaskSpace, Variant,
};
use mrimp_dynamics::base_parameters::BaseParameters;
use mrimp_dynamics::regressor::voltage_parameters;
use mrimp_dynamics::spatial::rotation_rpy;
use mrimp_dynamics::Model;
use mrimp_sim::ik::{solve_position, IkOptions};
use mrimp_sim::{Disturbance, LinkContacts, LinkShapeOnBody};
use mrimp_urdf::{CollisionGeometry, CollisionShape};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use crate::scenario::{
    ControllerKind, DisturbanceFile, LinkContactsFile, ScenarioFile, ShapeFile, ToolFile,
    TrajectoryFile, VariantFile,
};

/// A setup error: the scenario field it concerns and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct SetupError {
    pub field: String,
    pub message: String,
}

impl std::fmt::Display for SetupError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

impl std::error::Error for SetupError {}

fn err(field: &str, message: impl Into<String>) -> SetupError {
    SetupError {
        field: field.to_string(),
        message: message.into(),
    }
}

/// Everything a run needs, built from a scenario and a robot.
pub struct RunSetup {
    /// The plant's model (true parameters, the scenario's gravity).
    pub model: Model,
    pub environment: Environment,
    pub tool_frame: usize,
    pub tool: ToolShape,
    pub disturbances: Vec<Disturbance>,
    pub q0: Vec<f64>,
    pub controller: ImpedanceConfig,
    /// Null-space posture term, if the scenario asks for one (q_p defaults to q(0)).
    pub posture: Option<Posture>,
    /// w₀ of the manipulability-scheduled damping (0: constant).
    pub manipulability_threshold: f64,
    /// The links' collision shapes of `link_contacts` (None for `none`).
    pub link_contacts: Option<LinkContacts>,
}

impl RunSetup {
    /// The controller of this setup, with its posture term and damping schedule.
    pub fn controller(&self) -> Result<ImpedanceController, mrimp_control::ConfigError> {
        let mut c = ImpedanceController::new(self.model.clone(), self.controller.clone())?
            .with_manipulability_threshold(self.manipulability_threshold)?;
        if let Some(p) = &self.posture {
            c = c.with_posture(p.clone())?;
        }
        Ok(c)
    }
}

/// The control crate's trajectory for one scenario entry.
pub fn trajectory(t: &TrajectoryFile) -> AxisTrajectory {
    match t {
        TrajectoryFile::Constant { value } => AxisTrajectory::Constant { value: *value },
        TrajectoryFile::CosineBlend {
            from,
            to,
            start,
            duration,
        } => AxisTrajectory::CosineBlend {
            from: *from,
            to: *to,
            start: *start,
            duration: *duration,
        },
        TrajectoryFile::Linear { knots } => AxisTrajectory::Linear {
            knots: knots.iter().map(|k| (k[0], k[1])).collect(),
        },
        TrajectoryFile::Sine {
            offset,
            amplitude,
            frequency_hz,
            phase,
        } => AxisTrajectory::Sine {
            offset: *offset,
            amplitude: *amplitude,
            frequency_hz: *frequency_hz,
            phase: *phase,
        },
    }
}

fn pose(center: &[f64; 3], rpy: &[f64; 3]) -> Isometry3<f64> {
    let rot = nalgebra::Rotation3::from_matrix_unchecked(rotation_rpy(*rpy));
    Isometry3::from_parts(
        Translation3::new(center[0], center[1], center[2]),
        UnitQuaternion::from_rotation_matrix(&rot),
    )
}

/// The environment of the scenario.
pub fn environment(f: &ScenarioFile) -> Result<Environment, SetupError> {
    let mut env = Environment::with_capacity(f.environment.len());
    for (k, s) in f.environment.iter().enumerate() {
        let field = format!("environment[{k}]");
        let (shape, stiffness, damping) = match s {
            ShapeFile::HalfSpace {
                point,
                normal,
                stiffness,
                damping,
            } => (
                EnvShape::half_space(Point3::from(*point), Vector3::from(*normal)),
                *stiffness,
                *damping,
            ),
            ShapeFile::Box {
                center,
                half_extents,
                rpy,
                stiffness,
                damping,
            } => (
                EnvShape::cuboid(Vector3::from(*half_extents), pose(center, rpy)),
                *stiffness,
                *damping,
            ),
            ShapeFile::Ball {
                center,
                radius,
                stiffness,
                damping,
            } => (
                EnvShape::ball(*radius, Point3::from(*center)),
                *stiffness,
                *damping,
            ),
            ShapeFile::Capsule {
                center,
                rpy,
                half_height,
                radius,
                stiffness,
                damping,
            } => (
                EnvShape::capsule(*half_height, *radius, pose(center, rpy)),
                *stiffness,
                *damping,
            ),
        };
        let shape = shape.map_err(|e| err(&field, e.to_string()))?;
        let law = ContactLaw::new(stiffness, damping).map_err(|e| err(&field, e.to_string()))?;
        env.push(shape, law);
    }
    Ok(env)
}

/// Builds every piece of a run. `robot` must carry drives. Without collision primitives, so a
/// scenario with `link_contacts` other than `none` is an error: use [`build_with_collisions`].
pub fn build(f: &ScenarioFile, robot: &Model) -> Result<RunSetup, SetupError> {
    build_with_collisions(f, robot, &[])
}

/// [`build`] with the robot's `<collision>` primitives ([`mrimp_urdf::Robot::collisions`]),
/// used when the scenario turns link contacts on.
pub fn build_with_collisions(
    f: &ScenarioFile,
    robot: &Model,
    collisions: &[CollisionShape],
) -> Result<RunSetup, SetupError> {
    let n = robot.nv();
    let gravity = f
        .gravity
        .map(Vector3::from)
        .unwrap_or(Vector3::new(0.0, 0.0, -9.81));
    let model = robot.clone().with_gravity(gravity);
    if !model.has_drives() {
        return Err(err(
            "",
            "the robot has no motor sidecar: a run needs drive data",
        ));
    }
    let tool_frame = model.frame_index(&f.task.frame).ok_or_else(|| {
        let names: Vec<&str> = model.frames().iter().map(|fr| fr.name.as_str()).collect();
        err(
            "task.frame",
            format!(
                "'{}' is not a frame of the robot (frames: {})",
                f.task.frame,
                names.join(", ")
            ),
        )
    })?;
    let position_axes: Vec<usize> = f.task.axes.iter().map(|a| a.index()).collect();
    let mut axes = position_axes.clone();
    if f.task.orientation {
        axes.extend(task_axis::ORIENTATION..task_axis::ORIENTATION + 3);
    }
    for (k, name) in f.task.joints.iter().enumerate() {
        let j = model.joint_index(name).ok_or_else(|| {
            let names: Vec<&str> = model.joint_names().collect();
            err(
                &format!("task.joints[{k}]"),
                format!(
                    "'{name}' is not a moving joint of the robot (joints: {})",
                    names.join(", ")
                ),
            )
        })?;
        axes.push(task_axis::JOINT + j);
    }
    let m = axes.len();
    if m > n {
        return Err(err(
            "task",
            format!("{m} task coordinates for a {n}-joint arm: need m ≤ n"),
        ));
    }
    if f.controller.variant == VariantFile::Paper && m != n {
        return Err(err(
            "controller.variant",
            format!(
                "'paper' needs as many task coordinates as joints (m = n), got m = {m} for n = {n}: use 'consistent' or add joint coordinates (task.joints)"
            ),
        ));
    }
    if let Some(p) = &f.controller.posture {
        if let Some(q) = &p.joint_positions {
            if q.len() != n {
                return Err(err(
                    "controller.posture.joint_positions",
                    format!("has {} entries for {n} joints", q.len()),
                ));
            }
        }
    }
    let tool = match f.tool {
        ToolFile::Point => ToolShape::point(),
        ToolFile::Ball { radius } => ToolShape::ball(radius, Isometry3::identity())
            .map_err(|e| err("tool", e.to_string()))?,
    };
    let disturbances = if f.disturbance.is_empty() {
        vec![Disturbance::None; n]
    } else if f.disturbance.len() == n {
        f.disturbance
            .iter()
            .map(|d| match d {
                DisturbanceFile::None => Disturbance::None,
                DisturbanceFile::Step { amplitude, start } => Disturbance::Step {
                    amplitude: *amplitude,
                    start: *start,
                },
                DisturbanceFile::Sine {
                    amplitude,
                    frequency_hz,
                    phase,
                    start,
                } => Disturbance::Sine {
                    amplitude: *amplitude,
                    frequency_hz: *frequency_hz,
                    phase: *phase,
                    start: *start,
                },
            })
            .collect()
    } else {
        return Err(err(
            "disturbance",
            format!("has {} entries for {n} joints", f.disturbance.len()),
        ));
    };
    let q0 = initial_positions(f, &model, tool_frame, &position_axes)?;
    let environment = environment(f)?;
    let link_contacts = link_contacts(f, &model, tool_frame, collisions)?;
    let controller = controller_config(f, &model, tool_frame, axes)?;
    let posture = f.controller.posture.as_ref().map(|p| Posture {
        joint_positions: p.joint_positions.clone().unwrap_or_else(|| q0.clone()),
        gain: p.gain,
    });
    Ok(RunSetup {
        model,
        environment,
        tool_frame,
        tool,
        disturbances,
        q0,
        controller,
        posture,
        manipulability_threshold: f.controller.manipulability_threshold,
        link_contacts,
    })
}

/// The link shapes `link_contacts` selects from the robot's collision primitives (every link
/// geometry works against every environment shape, `mrimp_contact::link`).
pub fn link_contacts(
    f: &ScenarioFile,
    model: &Model,
    tool_frame: usize,
    collisions: &[CollisionShape],
) -> Result<Option<LinkContacts>, SetupError> {
    let field = "link_contacts";
    let tool_body = model.frame(tool_frame).body;
    let chosen: Vec<&CollisionShape> = match &f.link_contacts {
        LinkContactsFile::None => return Ok(None),
        LinkContactsFile::All => {
            let c: Vec<&CollisionShape> = collisions
                .iter()
                .filter(|c| c.body.is_some() && c.body != tool_body)
                .collect();
            if c.is_empty() {
                return Err(err(
                    field,
                    "all: the robot has no <collision> primitives (box, cylinder, sphere, capsule) on moving links other than the tool frame's body",
                ));
            }
            c
        }
        LinkContactsFile::Links(names) => {
            let mut c = Vec::new();
            for (k, name) in names.iter().enumerate() {
                let field = format!("link_contacts[{k}]");
                let Some(frame) = model.frame_index(name) else {
                    let links: Vec<&str> =
                        model.frames().iter().map(|fr| fr.name.as_str()).collect();
                    return Err(err(
                        &field,
                        format!(
                            "'{name}' is not a link of the robot (links: {})",
                            links.join(", ")
                        ),
                    ));
                };
                if model.frame(frame).body.is_none() {
                    return Err(err(
                        &field,
                        format!("'{name}' is part of the fixed base: its contacts move no joint"),
                    ));
                }
                let before = c.len();
                c.extend(collisions.iter().filter(|s| s.link == *name));
                if c.len() == before {
                    return Err(err(
                        &field,
                        format!(
                            "link '{name}' has no <collision> primitive (box, cylinder, sphere or capsule; meshes are skipped)"
                        ),
                    ));
                }
            }
            c
        }
    };
    let mut shapes = Vec::with_capacity(chosen.len());
    for c in chosen {
        let Some(s) =
            link_shape_on_body(c).map_err(|e| err(field, format!("link '{}': {e}", c.link)))?
        else {
            continue;
        };
        shapes.push(s);
    }
    Ok(Some(LinkContacts::new(shapes)))
}

/// A URDF collision primitive as a link shape on its body (`None` on the fixed base).
pub fn link_shape_on_body(
    c: &CollisionShape,
) -> Result<Option<LinkShapeOnBody>, mrimp_contact::ContactError> {
    let Some(body) = c.body else {
        return Ok(None);
    };
    let geometry = match c.geometry {
        CollisionGeometry::Box { half_extents } => LinkGeometry::Cuboid { half_extents },
        CollisionGeometry::Cylinder { radius, length } => LinkGeometry::Cylinder {
            half_height: 0.5 * length,
            radius,
        },
        CollisionGeometry::Sphere { radius } => LinkGeometry::Ball { radius },
        CollisionGeometry::Capsule { radius, length } => LinkGeometry::Capsule {
            half_height: 0.5 * length,
            radius,
        },
    };
    let x = &c.placement;
    let rot =
        UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(x.rot));
    let offset = Isometry3::from_parts(
        Translation3::from(x.trans),
        UnitQuaternion::new_normalize(*rot.quaternion()),
    );
    Ok(Some(LinkShapeOnBody {
        link: c.link.clone(),
        body,
        shape: LinkShape::new(geometry, offset)?,
    }))
}

fn initial_positions(
    f: &ScenarioFile,
    model: &Model,
    frame: usize,
    axes: &[usize],
) -> Result<Vec<f64>, SetupError> {
    let n = model.nv();
    if let Some(q) = &f.initial.joint_positions {
        if q.len() != n {
            return Err(err(
                "initial.joint_positions",
                format!("has {} entries for {n} joints", q.len()),
            ));
        }
        return Ok(q.clone());
    }
    let Some(x0) = &f.initial.tool_position else {
        return Err(err("initial", "needs joint_positions or tool_position"));
    };
    let seed = f.initial.ik_seed.clone().unwrap_or_else(|| vec![0.0; n]);
    if seed.len() != n {
        return Err(err(
            "initial.ik_seed",
            format!("has {} entries for {n} joints", seed.len()),
        ));
    }
    let mut target = [0.0; 3];
    let mut coordinates = [false; 3];
    for (k, &a) in axes.iter().enumerate() {
        target[a] = x0[k];
        coordinates[a] = true;
    }
    solve_position(
        model,
        frame,
        target,
        &seed,
        &IkOptions::with_coordinates(coordinates),
    )
    .map_err(|e| err("initial.tool_position", e.to_string()))
}

/// The adapted parameters: regrouped voltage-level base parameters of the nominal model
/// (`docs/regressor.md` §5), optionally without those that are zero in it.
pub fn adapted_parameters(f: &ScenarioFile, model: &Model) -> BaseParameters {
    adapted_parameter_set(model, &f.controller.parameters)
}

/// [`adapted_parameters`] for the `controller.parameters` block `p` (its defaults for what a
/// scenario that does not set it adapts: `mrimp inspect` shows those).
pub fn adapted_parameter_set(model: &Model, p: &crate::scenario::ParametersFile) -> BaseParameters {
    let base = BaseParameters::voltage_regrouped(model, p.samples, p.seed);
    if p.drop_nominal_zeros {
        base.retain_nonzero(&voltage_parameters(model), 1e-9)
    } else {
        base
    }
}

fn controller_config(
    f: &ScenarioFile,
    model: &Model,
    frame: usize,
    axes: Vec<usize>,
) -> Result<ImpedanceConfig, SetupError> {
    let c = &f.controller;
    let parameters = adapted_parameters(f, model);
    if c.gamma.len() != parameters.rank() {
        return Err(err(
            "controller.gamma",
            format!(
                "has {} entries, but {} parameters are adapted: {}",
                c.gamma.len(),
                parameters.rank(),
                parameters.names.join("; ")
            ),
        ));
    }
    if let Some(scales) = &c.initial_parameter_scales {
        if scales.len() != parameters.rank() {
            return Err(err(
                "controller.initial_parameter_scales",
                format!(
                    "has {} entries, but {} parameters are adapted: {}",
                    scales.len(),
                    parameters.rank(),
                    parameters.names.join("; ")
                ),
            ));
        }
    }
    let impedance = (0..axes.len())
        .map(|k| ImpedanceGains {
            mass: c.impedance.mass[k],
            damping: c.impedance.damping[k],
            stiffness: c.impedance.stiffness[k],
        })
        .collect();
    Ok(ImpedanceConfig {
        variant: match c.variant {
            VariantFile::Paper => Variant::Paper,
            VariantFile::Consistent => Variant::Consistent,
        },
        period: f.control_period,
        task: TaskSpace { frame, axes },
        trajectory: f.trajectory.iter().map(trajectory).collect(),
        impedance,
        k1: c.k1.clone(),
        k2: c.k2.clone(),
        gamma: c.gamma.clone(),
        gamma_eta: c.gamma_eta,
        sigma: c.sigma,
        delta: c.delta,
        epsilon: c.epsilon,
        gamma_f: c.gamma_f,
        sigma_f: c.sigma_f,
        initial_parameter_scale: c.initial_parameter_scale,
        initial_parameter_scales: c.initial_parameter_scales.clone().unwrap_or_default(),
        parameters,
        jacobian_damping: c.jacobian_damping,
        saturate: c.saturate,
        fuzzy_enabled: c.fuzzy,
        adaptation_enabled: c.adaptation,
        robust_enabled: c.robust,
        leakage: Leakage {
            parameters: c.leakage.parameters,
            fuzzy: c.leakage.fuzzy,
            eta: c.leakage.eta,
        },
        projection: c.projection.map(|p| Projection {
            lower: p.lower,
            upper: p.upper,
        }),
    })
}

/// A per-axis baseline gain: the given list (checked against m) or the default.
fn axis_gains(
    given: &Option<Vec<f64>>,
    default: Vec<f64>,
    field: &str,
    m: usize,
) -> Result<Vec<f64>, SetupError> {
    match given {
        None => Ok(default),
        Some(v) if v.len() == m => {
            for (k, x) in v.iter().enumerate() {
                if !(x.is_finite() && *x >= 0.0) {
                    return Err(err(
                        &format!("{field}[{k}]"),
                        format!("must be ≥ 0 and finite, got {x}"),
                    ));
                }
            }
            Ok(v.clone())
        }
        Some(v) => Err(err(
            field,
            format!("has {} entries for {m} task axes", v.len()),
        )),
    }
}

/// The control law of `controller.kind` on the nominal `model`, from the paper controller's
/// configuration `cfg` (built by [`build`]), wrapped in the scenario's sensor noise if any.
pub fn control_law(
    f: &ScenarioFile,
    model: &Model,
    mut cfg: ImpedanceConfig,
    posture: Option<Posture>,
    manipulability_threshold: f64,
) -> Result<Box<dyn ControlLaw>, SetupError> {
    let c = &f.controller;
    let m = cfg.task.axes.len();
    let build_err = |e: ConfigError| err("controller", e.to_string());
    // the paper's law and its switched-off forms, with the posture term and damping schedule
    let impedance = |cfg: ImpedanceConfig| -> Result<Box<dyn ControlLaw>, SetupError> {
        let mut law = ImpedanceController::new(model.clone(), cfg)
            .and_then(|l| l.with_manipulability_threshold(manipulability_threshold))
            .map_err(build_err)?;
        if let Some(p) = &posture {
            law = law.with_posture(p.clone()).map_err(build_err)?;
        }
        Ok(Box::new(law))
    };
    let baseline = matches!(
        c.kind,
        ControllerKind::SlotineLi | ControllerKind::PdGravity
    );
    if baseline && cfg.task.axes.iter().any(|&a| a >= 3) {
        return Err(err(
            "controller.kind",
            format!(
                "the baseline `{}` supports position task coordinates only (task.axes); \
                 remove task.orientation and task.joints or use kind: paper",
                c.kind.name()
            ),
        ));
    }
    let law: Box<dyn ControlLaw> = match c.kind {
        ControllerKind::Paper => impedance(cfg)?,
        ControllerKind::PaperNoFuzzy => {
            cfg.fuzzy_enabled = false;
            impedance(cfg)?
        }
        ControllerKind::VoltageNoAdaptation => {
            cfg.fuzzy_enabled = false;
            cfg.adaptation_enabled = false;
            cfg.robust_enabled = false;
            impedance(cfg)?
        }
        ControllerKind::SlotineLi => {
            if c.initial_parameter_scales.is_some() {
                return Err(err(
                    "controller.initial_parameter_scales",
                    "scales the voltage-level parameters that the paper's law adapts; \
                     slotine_li adapts the inertial parameters (10 per body): use \
                     initial_parameter_scale",
                ));
            }
            let b = &c.baseline;
            let kd = axis_gains(
                &b.kd,
                c.impedance.damping.clone(),
                "controller.baseline.kd",
                m,
            )?;
            Box::new(
                SlotineLiController::new(
                    model.clone(),
                    SlotineLiConfig {
                        period: cfg.period,
                        task: cfg.task,
                        trajectory: cfg.trajectory,
                        impedance: cfg.impedance,
                        k1: cfg.k1,
                        kd,
                        gamma: b.gamma.unwrap_or(0.05),
                        initial_parameter_scale: cfg.initial_parameter_scale,
                        jacobian_damping: cfg.jacobian_damping,
                        current_gain: b.current_gain,
                        saturate: cfg.saturate,
                    },
                )
                .map_err(build_err)?,
            )
        }
        ControllerKind::PdGravity => {
            let b = &c.baseline;
            let kp = axis_gains(
                &b.kp,
                c.impedance.stiffness.clone(),
                "controller.baseline.kp",
                m,
            )?;
            let kd = axis_gains(
                &b.kd,
                c.impedance.damping.clone(),
                "controller.baseline.kd",
                m,
            )?;
            Box::new(
                PdGravityController::new(
                    model.clone(),
                    PdGravityConfig {
                        period: cfg.period,
                        task: cfg.task,
                        trajectory: cfg.trajectory,
                        kp,
                        kd,
                        current_gain: b.current_gain,
                        saturate: cfg.saturate,
                    },
                )
                .map_err(build_err)?,
            )
        }
    };
    Ok(match f.sensor_noise {
        Some(n) if n.q > 0.0 || n.qd > 0.0 || n.current > 0.0 || n.force > 0.0 => {
            Box::new(NoisyController::new(
                law,
                NoiseConfig {
                    q: n.q,
                    qd: n.qd,
                    current: n.current,
                    force: n.force,
                    seed: n.seed,
                },
            ))
        }
        _ => law,
    })
}
