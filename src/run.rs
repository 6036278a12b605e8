//! One simulation run: plant + controller from a scenario, the recorded time series and the
//! summary figures.

use std::time::Instant;

use mrimp_control::reference_model::ReferenceAxis;
use mrimp_control::trajectory::{AxisTrajectory, TrajectorySampler};
use mrimp_control::Controller;
use mrimp_dynamics::Model;
use mrimp_sim::{Plant, PlantState, Simulator, TickRecord};
use serde::Serialize;

use crate::record::Record;
use crate::scenario::ScenarioFile;
use crate::setup::{self, RunSetup, SetupError};
use mrimp_urdf::CollisionShape;

/// Why a run did not produce a complete result.
#[derive(Debug)]
pub enum RunError {
    /// The scenario does not fit the robot.
    Setup(SetupError),
    /// The plant or controller could not be built.
    Build(String),
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Setup(e) => write!(f, "{e}"),
            RunError::Build(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for RunError {}

/// How a run ended.
#[derive(Clone, Debug, Serialize)]
pub struct Status {
    /// True when the whole duration was simulated.
    pub finished: bool,
    /// The error that stopped the run early, naming the time and the quantity.
    pub stopped_because: Option<String>,
    /// Time of the last good state (s).
    pub last_good_time_s: f64,
}

/// The summary figures (`summary.json`), names with units as in the paper's discussion.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub scenario: String,
    pub robot: String,
    pub joints: Vec<String>,
    pub task_axes: Vec<String>,
    pub status: Status,
    pub contact_onset_s: Option<f64>,
    pub peak_contact_force_n: f64,
    pub peak_contact_time_s: Option<f64>,
    /// ‖F_e‖ at the end of the run.
    pub final_contact_force_n: f64,
    /// max |e| per task axis over t ≥ 1 s (eq. 34).
    pub reference_error_max_abs_m: Vec<f64>,
    /// x_d − x_m per task axis at the end (the reference model's deviation, Fig. 8).
    pub final_xd_minus_xm_m: Vec<f64>,
    pub max_abs_voltage_v: Vec<f64>,
    pub time_at_voltage_limit_s: Vec<f64>,
    pub max_abs_current_a: Vec<f64>,
    pub contact_events: Vec<(String, f64)>,
    pub adapted_parameters: Vec<String>,
    pub initial_parameter_estimates: Vec<f64>,
    pub final_parameter_estimates: Vec<f64>,
    pub final_eta_hat: f64,
    pub sim_time_s: f64,
    pub steps: u64,
    pub ticks: u64,
    pub control_period_s: f64,
    pub substep_s: f64,
    pub wall_time_s: f64,
    pub warnings: Vec<String>,
    /// Smallest manipulability w = √det(J Jᵀ) of the task Jacobian over the run, its time,
    /// and w at t = 0 (`docs/controller.md` §7).
    pub min_manipulability: Option<f64>,
    pub min_manipulability_time_s: Option<f64>,
    pub initial_manipulability: Option<f64>,
    /// `controller.kind`.
    pub controller: String,
    /// RMS and max of x − x_m per task axis over t ≥ 1 s out of contact, with x the tool and
    /// x_m the target impedance (eq. 26) driven by the true F_e (the same for every law).
    pub target_error_rms_free_m: Vec<f64>,
    pub target_error_max_free_m: Vec<f64>,
    /// The same in contact.
    pub target_error_rms_contact_m: Vec<f64>,
    pub target_error_max_contact_m: Vec<f64>,
    /// max over time of the error vector's norm ‖x − x_m‖ over the position rows, out of
    /// contact and in contact (m): the `max` that goes with the RMS of the norm in `compare`.
    pub target_error_max_norm_free_m: f64,
    pub target_error_max_norm_contact_m: f64,
    /// ∫ Σ max(0, v_i I_i) dt: electrical energy drawn by the motors, none recovered (J).
    pub motor_energy_drawn_j: f64,
    /// ∫ Σ v_i I_i dt (J).
    pub motor_energy_net_j: f64,
    /// Per link that touched the environment (`link_contacts`), at tick resolution: a
    /// disturbance to the controller, not part of F_e above.
    pub link_contacts: Vec<LinkContactSummary>,
}

/// One link's contact with the environment over a run.
#[derive(Clone, Debug, Serialize)]
pub struct LinkContactSummary {
    pub link: String,
    /// First tick at which it touched (s).
    pub first_contact_s: f64,
    /// Largest total normal force on it (N), and when.
    pub peak_normal_force_n: f64,
    pub peak_time_s: f64,
}

/// The target impedance of one position row (eq. 26 driven by the true F_e), and the sums
/// for the RMS and max of its error x − x_m, split by contact (index 1: in contact).
struct Target {
    /// Task row and world axis.
    row: usize,
    axis: usize,
    model: ReferenceAxis,
    sampler: TrajectorySampler,
    trajectory: AxisTrajectory,
    sum2: [f64; 2],
    max: [f64; 2],
}

/// The per-row sums of the [`Target`]s that are per tick: the sample count and the largest
/// Σ e² over the position rows, split by contact.
struct ErrorStats {
    count: [u64; 2],
    /// The largest ‖x − x_m‖² so far: √ is monotonic (and correctly rounded), so the √ of
    /// the largest square is the largest √, taken once at the end instead of once per tick.
    max_norm2: [f64; 2],
}

impl ErrorStats {
    /// Per task row (NaN-free: 0 when there was no such sample).
    fn rms(&self, targets: &[Target], m: usize, contact: bool) -> Vec<f64> {
        let c = usize::from(contact);
        let k = self.count[c].max(1) as f64;
        let mut out = vec![0.0; m];
        for t in targets {
            out[t.row] = (t.sum2[c] / k).sqrt();
        }
        out
    }

    fn max(targets: &[Target], m: usize, contact: bool) -> Vec<f64> {
        let mut out = vec![0.0; m];
        for t in targets {
            out[t.row] = t.max[usize::from(contact)];
        }
        out
    }

    /// max over time of ‖x − x_m‖ (position rows), 0 without samples.
    fn max_norm(&self, contact: bool) -> f64 {
        self.max_norm2[usize::from(contact)].sqrt()
    }
}

/// NaN for the task rows that have no force-driven target (orientation, joint coordinates).
fn position_rows_only(mut values: Vec<f64>, task_axes: &[usize]) -> Vec<f64> {
    for (v, &a) in values.iter_mut().zip(task_axes) {
        if a >= 3 {
            *v = f64::NAN;
        }
    }
    values
}

/// A run is flagged as passing near a singularity when w falls below this fraction of w(0)
/// (or below `controller.manipulability_threshold`, when set): the controller's own
/// "near-singular", where it also stops a runaway q̇_r.
pub const SINGULARITY_FRACTION: f64 = mrimp_control::impedance::NEAR_SINGULAR_FRACTION;

/// Everything a run produced (complete or up to the failure).
pub struct RunResult {
    pub summary: Summary,
    pub record: Record,
    /// The plant model used (for plots: link lengths, frames).
    pub model: Model,
    pub tool_frame: usize,
}

/// Whether the law's reference model (its signals `x_m[r]`) is the run's target model of each
/// position row, bit for bit: the paper's law and its switched-off forms integrate eq. (26)
/// with the scenario's gains and trajectories from x_d(0) at rest, once a control period by
/// the same RK4 arithmetic, driven by the measured F_e, which is the true one unless the
/// scenario puts noise on the force sensor. The baselines have references of their own.
fn law_reference_is_target(scenario: &ScenarioFile) -> bool {
    use crate::scenario::ControllerKind;
    let law = matches!(
        scenario.controller.kind,
        ControllerKind::Paper | ControllerKind::PaperNoFuzzy | ControllerKind::VoltageNoAdaptation
    );
    let exact_force = scenario
        .sensor_noise
        .as_ref()
        .is_none_or(|n| n.force == 0.0);
    law && exact_force
}

/// The law's signals a run records, as maximal runs of consecutive indices: all of them, or
/// all but the fuzzy rule parameters ([`crate::record::is_fuzzy_rule_column`]).
fn recorded_signals(names: &[String], recording: Recording) -> Vec<std::ops::Range<usize>> {
    let mut ranges: Vec<std::ops::Range<usize>> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        if !recording.fuzzy_rules && crate::record::is_fuzzy_rule_column(name) {
            continue;
        }
        match ranges.last_mut() {
            Some(last) if last.end == i => last.end = i + 1,
            _ => ranges.push(i..i + 1),
        }
    }
    ranges
}

/// The record's columns: the plant's, then the law's signals in `signal_ranges`, then the
/// link contact forces.
fn columns(
    model: &Model,
    signals: &mrimp_control::Signals,
    signal_ranges: &[std::ops::Range<usize>],
    link_names: &[String],
) -> Vec<(String, String)> {
    let n = model.nv();
    let mut cols = vec![("t".to_string(), "s".to_string())];
    let joint_unit = |i: usize, rot: &str, lin: &str| {
        if model.joint(i).kind == mrimp_dynamics::JointKind::Revolute {
            rot.to_string()
        } else {
            lin.to_string()
        }
    };
    for i in 0..n {
        cols.push((format!("q[{i}]"), joint_unit(i, "rad", "m")));
    }
    for i in 0..n {
        cols.push((format!("qd[{i}]"), joint_unit(i, "rad/s", "m/s")));
    }
    for (name, unit) in [("current", "A"), ("v_cmd", "V"), ("v", "V"), ("phi", "V")] {
        for i in 0..n {
            cols.push((format!("{name}[{i}]"), unit.to_string()));
        }
    }
    for (name, unit) in [("tool", "m"), ("F_e", "N")] {
        for a in ["x", "y", "z"] {
            cols.push((format!("{name}_{a}"), unit.to_string()));
        }
    }
    cols.push(("in_contact".into(), String::new()));
    cols.push(("depth".into(), "m".into()));
    for range in signal_ranges {
        for (name, unit) in signals.names()[range.clone()]
            .iter()
            .zip(&signals.units()[range.clone()])
        {
            cols.push((name.clone(), unit.to_string()));
        }
    }
    // Last, so that a run without link contacts has exactly the columns it always had.
    for link in link_names {
        cols.push((format!("F_link[{link}]"), "N".into()));
    }
    cols
}

/// Runs `scenario` on `robot` (which must carry drives). `progress` is called now and then with
/// the fraction done. Setup problems are errors; a run that fails midway returns its partial
/// result with `status.finished == false`.
pub fn execute(
    scenario: &ScenarioFile,
    robot: &Model,
    progress: impl FnMut(f64),
) -> Result<RunResult, RunError> {
    execute_observed(
        scenario,
        robot,
        &[],
        Recording::EVERYTHING,
        |_| {},
        progress,
    )
}

/// [`execute`] with the robot's `<collision>` primitives, for scenarios with `link_contacts`.
pub fn execute_with_collisions(
    scenario: &ScenarioFile,
    robot: &Model,
    collisions: &[CollisionShape],
    progress: impl FnMut(f64),
) -> Result<RunResult, RunError> {
    execute_observed(
        scenario,
        robot,
        collisions,
        Recording::EVERYTHING,
        |_| {},
        progress,
    )
}

/// What a run keeps in its [`Record`] beyond what `timeseries.csv` always holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Recording {
    /// Every fuzzy parameter ψ̂_i,l of eq. (64), 27 a joint: read by the ψ̂ figure (Fig. 9)
    /// and written to `timeseries.csv` with the scenario's `record_fuzzy_rules`. Without
    /// them the wall run's record is 48 columns instead of 102 (3.8 MB instead of 8.2 MB,
    /// whose first writes were about 1 800 page faults).
    pub fuzzy_rules: bool,
}

impl Recording {
    /// Every column (figures, comparisons, sweeps).
    pub const EVERYTHING: Recording = Recording { fuzzy_rules: true };
}

/// [`execute_with_collisions`], calling `on_warning` with each warning of the pre-run check
/// (substep against the stiffest modes, [`mrimp_sim::stability`]) before the first tick, so
/// that a user sees it before waiting for a run that will blow up. The same warnings are in
/// the summary.
pub fn execute_observed(
    scenario: &ScenarioFile,
    robot: &Model,
    collisions: &[CollisionShape],
    recording: Recording,
    mut on_warning: impl FnMut(&str),
    mut progress: impl FnMut(f64),
) -> Result<RunResult, RunError> {
    let started = Instant::now();
    let RunSetup {
        model,
        environment,
        tool_frame,
        tool,
        disturbances,
        q0,
        controller,
        posture,
        manipulability_threshold,
        link_contacts,
    } = setup::build_with_collisions(scenario, robot, collisions).map_err(RunError::Setup)?;
    let n = model.nv();
    // The target impedance (eq. 26) driven by the true F_e: every law is judged against it.
    // Position rows only: orientation and joint rows have no force-driven target here, and
    // their target errors are reported as NaN (null in JSON).
    let task_axes = controller.task.axes.clone();
    let mut targets: Vec<Target> = controller
        .trajectory
        .iter()
        .zip(&controller.impedance)
        .zip(&task_axes)
        .enumerate()
        .filter(|(_, (_, &a))| a < 3)
        .map(|(row, ((t, g), &axis))| Target {
            row,
            axis,
            model: ReferenceAxis::new(*g, t, 0.0),
            sampler: TrajectorySampler::for_trajectory(t),
            trajectory: t.clone(),
            sum2: [0.0; 2],
            max: [0.0; 2],
        })
        .collect();
    let mut ctrl = setup::control_law(
        scenario,
        &model,
        controller,
        posture,
        manipulability_threshold,
    )
    .map_err(RunError::Setup)?;
    let initial_estimates = ctrl.parameter_estimates().to_vec();
    let mut plant = Plant::new(model.clone(), environment, tool_frame, tool, disturbances)
        .map_err(|e| RunError::Build(e.to_string()))?;
    if let Some(links) = link_contacts {
        plant = plant
            .with_link_contacts(links)
            .map_err(|e| RunError::Build(e.to_string()))?;
    }
    let link_names = plant.link_contacts().links().to_vec();
    // (first contact, peak force, peak time) per link
    let mut link_stats: Vec<Option<(f64, f64, f64)>> = vec![None; link_names.len()];
    let initial = PlantState {
        q: q0,
        qd: vec![0.0; n],
        current: vec![0.0; n],
    };
    let period = scenario.control_period;
    let decimation = (scenario.record_period / period).round().max(1.0) as u64;
    let m = scenario.task.dimension();
    let e_index = ctrl.signals().index("e[0]");
    let w_index = ctrl.signals().index("manipulability");
    let xm0 = ctrl.signals().index("x_m[0]");
    let xd0 = ctrl.signals().index("x_d[0]");
    // The record keeps every `decimation`-th tick; the statistics below read e and w on every
    // tick and x_d − x_m after the last, so the law's full signals are asked for only on
    // recorded ticks when those are written every tick.
    let every_tick = |i: Option<usize>, count: usize| {
        i.is_none_or(|i| (i..i + count).all(|k| ctrl.signals().is_every_tick(k)))
    };
    let signal_period = if every_tick(e_index, m)
        && every_tick(w_index, 1)
        && every_tick(xm0, m)
        && every_tick(xd0, m)
    {
        decimation
    } else {
        1
    };
    let law_xm = xm0.filter(|_| law_reference_is_target(scenario) && every_tick(xm0, m));
    let mut sim = Simulator::new(plant, initial, scenario.substeps)
        .map_err(|e| RunError::Build(e.to_string()))?
        .with_signal_period(signal_period);
    // A preflight that fails (period, joint count) is reported by `run` below with its error.
    if let Ok(warnings) = sim.preflight(&*ctrl) {
        for w in &warnings {
            on_warning(&w.to_string());
        }
    }

    let total_ticks = (scenario.duration / period - 1e-9).ceil().max(0.0) as u64;
    let rows = (total_ticks / decimation + 2) as usize;
    let signal_ranges = recorded_signals(ctrl.signals().names(), recording);
    let mut record = Record::new(
        columns(&model, ctrl.signals(), &signal_ranges, &link_names),
        rows,
    );
    let mut error_max = vec![0.0f64; m];
    let mut w_first: Option<f64> = None;
    let mut w_min: Option<(f64, f64)> = None;
    let report_every = (total_ticks / 100).max(1);
    let (mut next_record, mut next_report) = (0u64, 0u64);
    let mut errors = ErrorStats {
        count: [0; 2],
        max_norm2: [0.0; 2],
    };
    let mut energy_drawn = 0.0;
    let mut energy_net = 0.0;

    let outcome = sim.run(&mut *ctrl, scenario.duration, |r: &TickRecord<'_>| {
        let power: f64 = r
            .applied_voltage
            .iter()
            .zip(r.current)
            .map(|(v, i)| v * i)
            .sum();
        energy_net += power * period;
        energy_drawn += power.max(0.0) * period;
        for (stat, &f) in link_stats.iter_mut().zip(r.link_contact_forces) {
            if f > 0.0 {
                let s = stat.get_or_insert((r.time, f, r.time));
                if f > s.1 {
                    (s.1, s.2) = (f, r.time);
                }
            }
        }
        if r.time >= 1.0 {
            let c = usize::from(r.in_contact);
            let mut norm2 = 0.0;
            for t in targets.iter_mut() {
                let x_m = match law_xm {
                    Some(xm) if !cfg!(debug_assertions) => r.signals[xm + t.row],
                    _ => t.model.position,
                };
                let e = r.tool_position[t.axis] - x_m;
                norm2 += e * e;
                t.sum2[c] += e * e;
                // `>` rather than `f64::max`: the same maximum, since the maximum starts at 0
                // and a NaN error is passed over either way, without max's NaN handling
                if e.abs() > t.max[c] {
                    t.max[c] = e.abs();
                }
            }
            if !targets.is_empty() {
                errors.count[c] += 1;
                if norm2 > errors.max_norm2[c] {
                    errors.max_norm2[c] = norm2;
                }
            }
            if let Some(e0) = e_index {
                for (em, &e) in error_max.iter_mut().zip(&r.signals[e0..e0 + m]) {
                    if e.abs() > *em {
                        *em = e.abs();
                    }
                }
            }
        }
        // The law's own x_m is the target where it is the same system with the same input (see
        // `law_reference_is_target`); debug builds (the tests) still integrate the target and
        // check that the two agree to the bit on every tick.
        if cfg!(debug_assertions) || law_xm.is_none() {
            for t in targets.iter_mut() {
                if let Some(xm) = law_xm {
                    let law = r.signals[xm + t.row];
                    debug_assert_eq!(
                        law.to_bits(),
                        t.model.position.to_bits(),
                        "x_m[{}] of the law {law} and of the target {} at t = {}",
                        t.row,
                        t.model.position,
                        r.time
                    );
                }
                let force = r.contact_force[t.axis];
                t.model
                    .advance_with(&t.trajectory, &mut t.sampler, r.time, period, force);
            }
        }
        if let Some(wi) = w_index {
            let w = r.signals[wi];
            w_first.get_or_insert(w);
            if w_min.is_none_or(|(m, _)| w < m) {
                w_min = Some((w, r.time));
            }
        }
        // Ticks arrive in order from 0: comparing with the next tick due replaces a
        // division per tick (`tick mod decimation`, and the same for the progress report).
        if r.tick == next_record {
            next_record += decimation;
            let d = &mut record.data;
            d.push(r.time);
            d.extend_from_slice(r.q);
            d.extend_from_slice(r.qd);
            d.extend_from_slice(r.current);
            d.extend_from_slice(r.commanded_voltage);
            d.extend_from_slice(r.applied_voltage);
            d.extend_from_slice(r.disturbance);
            d.extend_from_slice(&r.tool_position);
            d.extend_from_slice(&r.contact_force);
            d.push(if r.in_contact { 1.0 } else { 0.0 });
            d.push(r.max_depth);
            for range in &signal_ranges {
                d.extend_from_slice(&r.signals[range.clone()]);
            }
            d.extend_from_slice(r.link_contact_forces);
        }
        if r.tick == next_report {
            next_report += report_every;
            progress(r.tick as f64 / total_ticks.max(1) as f64);
        }
    });
    progress(1.0);
    let s = sim.summary();
    let status = match &outcome {
        Ok(_) => Status {
            finished: true,
            stopped_because: None,
            last_good_time_s: s.simulated_time,
        },
        Err(e) => Status {
            finished: false,
            stopped_because: Some(e.to_string()),
            last_good_time_s: e.last_good_time().unwrap_or(s.simulated_time),
        },
    };
    let final_dev = match (xm0, xd0) {
        (Some(xm), Some(xd)) => (0..m)
            .map(|k| ctrl.signals().values()[xd + k] - ctrl.signals().values()[xm + k])
            .collect(),
        _ => vec![],
    };
    let final_force = s
        .final_contact_force
        .iter()
        .map(|x| x * x)
        .sum::<f64>()
        .sqrt();
    let mut summary = Summary {
        scenario: scenario.name.clone(),
        robot: model.name().to_string(),
        joints: model.joint_names().map(str::to_string).collect(),
        task_axes: scenario.task.coordinate_names(),
        status,
        contact_onset_s: s.contact_onset_time,
        peak_contact_force_n: s.peak_contact_force,
        peak_contact_time_s: s.peak_contact_force_time,
        final_contact_force_n: final_force,
        reference_error_max_abs_m: error_max,
        final_xd_minus_xm_m: final_dev,
        max_abs_voltage_v: s.max_abs_applied_voltage.clone(),
        time_at_voltage_limit_s: s.time_at_voltage_limit.clone(),
        max_abs_current_a: s
            .min_current
            .iter()
            .zip(&s.max_current)
            .map(|(a, b)| a.abs().max(b.abs()))
            .collect(),
        contact_events: s
            .contact_events
            .iter()
            .map(|e| (format!("{:?}", e.kind).to_lowercase(), e.time))
            .collect(),
        adapted_parameters: ctrl.parameter_names().to_vec(),
        initial_parameter_estimates: initial_estimates,
        final_parameter_estimates: ctrl.parameter_estimates().to_vec(),
        final_eta_hat: ctrl.eta_estimate(),
        sim_time_s: s.simulated_time,
        steps: s.steps,
        ticks: s.ticks,
        control_period_s: s.period,
        substep_s: s.substep,
        wall_time_s: started.elapsed().as_secs_f64(),
        warnings: s.warnings.iter().map(|w| w.to_string()).collect(),
        min_manipulability: w_min.map(|w| w.0),
        min_manipulability_time_s: w_min.map(|w| w.1),
        initial_manipulability: w_first,
        controller: scenario.controller.kind.name().to_string(),
        target_error_rms_free_m: position_rows_only(errors.rms(&targets, m, false), &task_axes),
        target_error_max_free_m: position_rows_only(
            ErrorStats::max(&targets, m, false),
            &task_axes,
        ),
        target_error_rms_contact_m: position_rows_only(errors.rms(&targets, m, true), &task_axes),
        target_error_max_contact_m: position_rows_only(
            ErrorStats::max(&targets, m, true),
            &task_axes,
        ),
        target_error_max_norm_free_m: errors.max_norm(false),
        target_error_max_norm_contact_m: errors.max_norm(true),
        motor_energy_drawn_j: energy_drawn,
        motor_energy_net_j: energy_net,
        link_contacts: link_names
            .iter()
            .zip(&link_stats)
            .filter_map(|(link, s)| {
                s.map(|(first, peak, at)| LinkContactSummary {
                    link: link.clone(),
                    first_contact_s: first,
                    peak_normal_force_n: peak,
                    peak_time_s: at,
                })
            })
            .collect(),
    };
    if let (Some((w, t)), Some(w0)) = (w_min, w_first) {
        let limit = if manipulability_threshold > 0.0 {
            manipulability_threshold
        } else {
            SINGULARITY_FRACTION * w0
        };
        if w < limit {
            summary.warnings.push(format!(
                "the task Jacobian came close to a singularity: manipulability √det(J Jᵀ) fell to {w:.3e} at t = {t:.3} s (w(0) = {w0:.3e}, flagged below {limit:.3e}); the inverse was damped with jacobian_damping = {}{}",
                scenario.controller.jacobian_damping,
                if manipulability_threshold > 0.0 { " scheduled on w" } else { "" }
            ));
        }
    }
    Ok(RunResult {
        summary,
        record,
        model,
        tool_frame,
    })
}
