//! `mrimp dynamics ROBOT.urdf --states STATES.json [--frame NAME] [--gravity X,Y,Z]
//! [--motors FILE]`: the rigid-body dynamics at each state, as JSON.
//!
//! For each state: τ (RNEA), τ_SL (Slotine-Li with q̇_r, q̈_r), D(q), C(q, q̇), G(q), the
//! regressor Y(q, q̇, q̈) with π such that Y·π = τ, and a frame's world pose and world-aligned
//! Jacobian. With drives also the voltage-level regressor Y_v(q, q̇, q̇_r, q̈_r), P and Y_v·P.
//!
//! The default frame is [`default_frame`]: of the frames on the last body (the end of the last
//! branch), the one farthest from the body origin (`ee` on two_link, `tool0` on ur5,
//! `panda_hand_tcp` on panda). "The last frame of the model" would not do: on ur5 it is `base`,
//! a frame of the fixed base listed after the arm, and on panda a finger.

use mrimp_dynamics::regressor::{
    inertial_parameter_names, inertial_parameters, regressor, voltage_parameter_names,
    voltage_parameters, voltage_regressor,
};
use mrimp_dynamics::{coriolis, crba, jacobian, kinematics, rnea, Data, Model};
use mrimp_urdf::DriveRequirement;
use serde::Serialize;

use super::{flat, load, rows, write_json};
use crate::cli::DynamicsArgs;
use crate::error::Error;
use crate::states::{read_states, Location, State, StatesError};

pub fn run(args: &DynamicsArgs) -> Result<(), Error> {
    let robot = load(
        &args.urdf,
        args.motors.as_deref(),
        DriveRequirement::IfPresent,
    )?;
    let model = match args.gravity {
        Some(g) => robot.model.with_gravity(g),
        None => robot.model,
    };
    let frame = match &args.frame {
        Some(name) => model.frame_index(name).ok_or_else(|| {
            Error::Usage(format!(
                "--frame '{name}': {} has no such frame; its frames are {}",
                args.urdf.display(),
                model
                    .frames()
                    .iter()
                    .map(|f| f.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?,
        None => default_frame(&model).ok_or_else(|| {
            Error::Usage(format!(
                "{} has no frame on a moving body; name one with --frame",
                args.urdf.display()
            ))
        })?,
    };
    let states = read_states(&args.states, &model)?;
    let file = if args.states.as_os_str() == "-" {
        "<stdin>".to_owned()
    } else {
        args.states.display().to_string()
    };
    let mut data = Data::new(&model);
    let mut out = Vec::with_capacity(states.len());
    for (index, state) in states.iter().enumerate() {
        let result = evaluate(&model, &mut data, state, frame);
        if !result.is_finite() {
            let location = Location {
                state: Some(index),
                ..Location::default()
            };
            let message = "the results are not finite (values too large?)";
            return Err(StatesError::invalid(&file, location, message).into());
        }
        out.push(result);
    }
    write_json(&out)
}

/// The default `--frame`: the tip of the last body. Bodies are in tree order, so the last body
/// ends the last branch; of the frames attached to it (its own link and the links fixed to it),
/// the one farthest from the body origin is taken, the later in tree order on a tie. That is
/// `ee` on two_link and three_link, `tool0` on ur5, `panda_hand_tcp` on panda and
/// `finger_right_tip` on prismatic_branch. `None` only when no frame is on a moving body.
pub fn default_frame(model: &Model) -> Option<usize> {
    let last = model.nv().checked_sub(1)?;
    let mut best: Option<(usize, f64)> = None;
    for (k, f) in model.frames().iter().enumerate() {
        if f.body == Some(last) {
            let d = f.placement.trans.norm();
            if best.is_none_or(|(_, bd)| d >= bd) {
                best = Some((k, d));
            }
        }
    }
    best.map(|(k, _)| k)
        .or_else(|| model.frames().iter().rposition(|f| f.body.is_some()))
}

/// The output for one state (the JSON schema of `mrimp dynamics`).
#[derive(Debug, Serialize)]
struct StateOutput {
    /// Joint names in model order; every vector below is in this order.
    joints: Vec<String>,
    /// The state as read, in model order (qd_r, qdd_r after defaulting).
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    qd_r: Vec<f64>,
    qdd_r: Vec<f64>,
    /// Gravity acceleration used (world, m/s²).
    gravity_acceleration: [f64; 3],
    /// τ = D q̈ + C q̇ + G (N·m or N).
    tau: Vec<f64>,
    /// τ_SL = D q̈_r + C q̇_r + G.
    tau_sl: Vec<f64>,
    /// D(q), rows.
    mass_matrix: Vec<Vec<f64>>,
    /// C(q, q̇) (Slotine-Li / Christoffel-consistent), rows.
    coriolis_matrix: Vec<Vec<f64>>,
    /// G(q).
    gravity: Vec<f64>,
    /// Y(q, q̇, q̈), n × 10n, rows = joints.
    regressor: Vec<Vec<f64>>,
    /// π, 10 per body, with Y·π = τ.
    parameters: Vec<f64>,
    parameter_names: Vec<String>,
    frame: String,
    /// World position of the frame origin (m).
    position: [f64; 3],
    /// World rotation of the frame, rows.
    rotation: Vec<Vec<f64>>,
    /// 3×n, world-aligned: q̇ → velocity of the frame origin (m/s).
    jacobian_linear: Vec<Vec<f64>>,
    /// 3×n, world-aligned: q̇ → angular velocity (rad/s).
    jacobian_angular: Vec<Vec<f64>>,
    /// With drives only: Y_v(q, q̇, q̇_r, q̈_r), P and Y_v·P (V).
    #[serde(skip_serializing_if = "Option::is_none")]
    voltage_regressor: Option<Vec<Vec<f64>>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    voltage_parameters: Option<Vec<f64>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    voltage_parameter_names: Option<Vec<String>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    voltage: Option<Vec<f64>>,
}

impl StateOutput {
    fn is_finite(&self) -> bool {
        let v = |x: &[f64]| x.iter().all(|a| a.is_finite());
        let m = |x: &[Vec<f64>]| x.iter().all(|r| v(r));
        v(&self.tau)
            && v(&self.tau_sl)
            && m(&self.mass_matrix)
            && m(&self.coriolis_matrix)
            && v(&self.gravity)
            && m(&self.regressor)
            && v(&self.parameters)
            && v(&self.position)
            && m(&self.rotation)
            && m(&self.jacobian_linear)
            && m(&self.jacobian_angular)
            && self.voltage_regressor.as_deref().is_none_or(m)
            && self.voltage.as_deref().is_none_or(v)
    }
}

fn evaluate(model: &Model, data: &mut Data, s: &State, frame: usize) -> StateOutput {
    let tau = flat(rnea::rnea(model, data, &s.q, &s.qd, &s.qdd));
    let tau_sl = flat(rnea::slotine_li(
        model, data, &s.q, &s.qd, &s.qd_r, &s.qdd_r,
    ));
    let mass_matrix = rows(crba::mass_matrix(model, data, &s.q));
    let coriolis_matrix = rows(coriolis::coriolis_matrix(model, data, &s.q, &s.qd));
    let gravity = flat(rnea::gravity(model, data, &s.q));
    let regressor = rows(regressor(model, data, &s.q, &s.qd, &s.qdd));

    kinematics::forward_kinematics(model, data, &s.q);
    let pose = kinematics::frame_placement(model, data, frame);
    jacobian::frame_jacobian(model, data, &s.q, frame);
    let jacobian_angular = rows(&data.jacobian.rows(0, 3));
    let jacobian_linear = rows(&data.jacobian.rows(3, 3));

    let (voltage_regressor, voltage_parameters, voltage_parameter_names, voltage) =
        if model.has_drives() {
            let y = voltage_regressor(model, data, &s.q, &s.qd, &s.qd_r, &s.qdd_r).clone();
            let p = voltage_parameters(model);
            let u = &y * &p;
            (
                Some(rows(&y)),
                Some(flat(&p)),
                Some(voltage_parameter_names(model)),
                Some(flat(&u)),
            )
        } else {
            (None, None, None, None)
        };

    StateOutput {
        joints: model.joint_names().map(str::to_owned).collect(),
        q: s.q.clone(),
        qd: s.qd.clone(),
        qdd: s.qdd.clone(),
        qd_r: s.qd_r.clone(),
        qdd_r: s.qdd_r.clone(),
        gravity_acceleration: {
            let g = model.gravity();
            [g.x, g.y, g.z]
        },
        tau,
        tau_sl,
        mass_matrix,
        coriolis_matrix,
        gravity,
        regressor,
        parameters: flat(&inertial_parameters(model)),
        parameter_names: inertial_parameter_names(model),
        frame: model.frame(frame).name.clone(),
        position: [pose.trans.x, pose.trans.y, pose.trans.z],
        rotation: rows(&pose.rot),
        jacobian_linear,
        jacobian_angular,
        voltage_regressor,
        voltage_parameters,
        voltage_parameter_names,
        voltage,
    }
}
