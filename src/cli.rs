//! Command-line definitions (clap derive). One variant of [`Command`] per subcommand, one
//! `…Args` struct per variant; the code of each lives in `src/commands/<name>.rs`.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use nalgebra::Vector3;

const AFTER_HELP: &str = "\
Units are SI throughout: m, kg, s, rad, N, N·m, V, A, Ω, H; angles in radians.
Joint order is the model order: depth first from the root link, children in file order;
fixed joints are merged into their parent body and are not joints of the model.

Exit codes: 0 ok, 1 internal failure, 2 usage error, 3 input error (bad URDF, motor sidecar,
scenario or states file), 4 `run`: the simulation stopped early (`sweep`: a run stopped
early or failed), 130 `sweep`: interrupted by Ctrl-C. Errors are printed on stderr
as `mrimp: error: <message>`. docs/cli.md lists every command and option.";

/// Model-reference impedance control of electrically driven robot manipulators.
#[derive(Debug, Parser)]
#[command(name = "mrimp", version, about, after_help = AFTER_HELP)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands; the code of each is in `src/commands/<name>.rs`.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the model of a robot: joints, bodies, frames, collision shapes, parameter counts, drives,
    /// warnings.
    #[command(after_help = AFTER_HELP)]
    Inspect(InspectArgs),
    /// Evaluate the rigid-body dynamics at given states and print them as JSON.
    #[command(after_help = DYNAMICS_AFTER_HELP)]
    Dynamics(DynamicsArgs),
    /// Simulate a scenario: the electrically driven arm under the impedance controller.
    #[command(after_help = RUN_AFTER_HELP)]
    Run(RunArgs),
    /// Run every case of a scenario's `sweep:` block in parallel; one row per run in sweep.csv.
    #[command(after_help = SWEEP_AFTER_HELP)]
    Sweep(SweepArgs),
    /// Run a scenario under several controllers on the same plant and tabulate them.
    #[command(after_help = COMPARE_AFTER_HELP)]
    Compare(CompareArgs),
    /// Write OUT_DIR/report.html: tables, figures and scenario of an output directory, in one
    /// self-contained file.
    Report(ReportArgs),
}

const SWEEP_AFTER_HELP: &str = "\
The sweep block (docs/sweeps.md) gives grid axes (`grid: [{parameter, values}]`, or the short
form `parameter` + `values`) and seeded random draws (`random: {runs, seed, draws}`); run i is
grid point i / R, replicate i % R. Writes sweep.csv (one row per run: run, replicate, the
swept values, every summary figure), sweep.json (which runs the directory holds) and, for at
most 16 runs, the overlays sweep_contact_force.png and sweep_position.png (Figs. 12–13).
Results do not depend on --threads or --shard. Ctrl-C stops starting new runs and writes the
finished ones (exit 130); a second Ctrl-C quits at once.

Exit codes: 0 ok, 1 internal failure, 2 usage error, 3 input error, 4 a run stopped early or
failed (its row says why), 130 interrupted.";

const COMPARE_AFTER_HELP: &str = "\
Controllers (controller.kind): paper, paper_no_fuzzy, voltage_no_adaptation, slotine_li,
pd_gravity (docs/controller.md, Baselines). Writes compare.csv (peak and final contact force,
RMS and max error against the target impedance in free motion and in contact, motor energy
drawn, peak voltage, time at the voltage limit), compare.json (the full summaries) and the
overlays compare_contact_force.png, compare_position.png.

Exit codes: 0 ok (also when a controller's run stops early: its row and compare.json say
so), 1 internal failure, 2 usage error (an unknown or repeated controller), 3 input error.";

/// `mrimp sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The robot's URDF file (its motor sidecar NAME.motors.yaml is required).
    #[arg(value_name = "ROBOT.urdf", required_unless_present = "merge")]
    pub urdf: Option<PathBuf>,

    /// The scenario with a `sweep:` block (YAML, docs/sweeps.md).
    #[arg(value_name = "SCENARIO.yaml", required_unless_present = "merge")]
    pub scenario: Option<PathBuf>,

    /// Output directory. Default: out/<scenario name>-sweep/ (or -2, -3, … when it exists);
    /// with --merge, out/merged.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Motor sidecar; default ROBOT.motors.yaml next to the URDF.
    #[arg(long, value_name = "FILE")]
    pub motors: Option<PathBuf>,

    /// Worker threads; default: one per core.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,

    /// Run only the K-th of N disjoint slices (runs with index ≡ K−1 mod N), e.g. 3/8.
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    pub shard: Option<String>,

    /// Join the outputs of shards (directories with sweep.csv and sweep.json) into --out, with
    /// the band figures drawn from their sweep_traces.json.
    #[arg(long, value_name = "DIRS", num_args = 1.., conflicts_with_all = ["urdf", "scenario"])]
    pub merge: Vec<PathBuf>,

    /// Keep every run's time series: runs/NNNNN/{timeseries.csv, summary.json, scenario.json}.
    #[arg(long)]
    pub timeseries: bool,

    /// Do not draw the figures (nor write sweep_traces.json).
    #[arg(long)]
    pub no_plots: bool,

    /// Also write report.html (see `mrimp report`).
    #[arg(long)]
    pub report: bool,

    /// No progress bar and no terminal summary.
    #[arg(long)]
    pub quiet: bool,
}

/// `mrimp compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The robot's URDF file (its motor sidecar NAME.motors.yaml is required).
    #[arg(value_name = "ROBOT.urdf")]
    pub urdf: PathBuf,

    /// The scenario (YAML, docs/scenario.md); its sweep block, if any, is ignored.
    #[arg(value_name = "SCENARIO.yaml")]
    pub scenario: PathBuf,

    /// Comma-separated controller kinds; default all five.
    #[arg(long, value_name = "A,B,C")]
    pub controllers: Option<String>,

    /// Output directory. Default: out/<scenario name>-compare/ (or -2, -3, …).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Motor sidecar; default ROBOT.motors.yaml next to the URDF.
    #[arg(long, value_name = "FILE")]
    pub motors: Option<PathBuf>,

    /// Worker threads; default: one per core.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,

    /// Do not draw the overlay figures.
    #[arg(long)]
    pub no_plots: bool,

    /// Also write report.html.
    #[arg(long)]
    pub report: bool,

    /// No progress bar and no terminal table.
    #[arg(long)]
    pub quiet: bool,
}

/// `mrimp report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// An output directory of `run`, `sweep` or `compare`.
    #[arg(value_name = "OUT_DIR")]
    pub dir: PathBuf,
}

const RUN_AFTER_HELP: &str = "\
Writes into the output directory: timeseries.csv (one row per record_period, header
`name [unit]`), summary.json (contact onset, peak and final contact force, reference errors,
voltages, final estimates, status) and figures/*.png like the paper's Figs. 4–11. A scenario
with a `sweep:` block runs once per value into sub-directories and adds
sweep_summary.json and the overlays of Figs. 12–13. Every scenario field is documented in
docs/scenario.md.

Outputs are written into a hidden staging directory next to the output directory
(.NAME.partial-PID) and moved into place when complete, so a killed run never leaves a
complete-looking summary.json; summary.json's status says whether the run finished or
stopped early, and why. Everything in it is deterministic except wall_time_s.

Exit codes: 0 ok, 1 internal failure, 2 usage error (also a non-empty --out DIR without
the --overwrite flag), 3 input error (bad URDF, motor sidecar or scenario, or a scenario that does not
fit the robot), 4 the simulation stopped early (the record up to then is written, and
summary.json says why).";

/// `mrimp run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The robot's URDF file (its motor sidecar NAME.motors.yaml is required).
    #[arg(value_name = "ROBOT.urdf")]
    pub urdf: PathBuf,

    /// The scenario (YAML, docs/scenario.md).
    #[arg(value_name = "SCENARIO.yaml")]
    pub scenario: PathBuf,

    /// Output directory. Default: out/<scenario name>/, or out/<name>-2/, -3/, … when that
    /// exists already. A DIR named here that exists and is not empty is refused (exit 2)
    /// unless --overwrite is given: an earlier run is never replaced silently.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Replace the --out directory if it exists (only once the new run's outputs are complete).
    #[arg(long, requires = "out")]
    pub overwrite: bool,

    /// Motor sidecar; default ROBOT.motors.yaml next to the URDF.
    #[arg(long, value_name = "FILE")]
    pub motors: Option<PathBuf>,

    /// Do not draw the figures.
    #[arg(long)]
    pub no_plots: bool,

    /// No progress bar and no terminal summary.
    #[arg(long)]
    pub quiet: bool,

    /// Also write report.html (see `mrimp report`).
    #[arg(long)]
    pub report: bool,
}

/// `mrimp inspect`.
#[derive(Debug, Args)]
pub struct InspectArgs {
    /// The robot's URDF file.
    #[arg(value_name = "ROBOT.urdf")]
    pub urdf: PathBuf,

    /// Motor sidecar (YAML, docs/motor-sidecar.md) with R [Ω], L [H], K_b [V·s/rad],
    /// K_m [N·m/A], J_m [kg·m²], B_m [N·m·s/rad], r [link speed/motor speed], u_max [V] per
    /// joint. Default: ROBOT.motors.yaml next to the URDF, if it exists (inspect works without
    /// drives); a file given here must exist.
    #[arg(long, value_name = "FILE")]
    pub motors: Option<PathBuf>,

    /// Gravity acceleration in world (root link) coordinates [m/s²], as X,Y,Z, for the
    /// base-parameter counts (which parameters gravity makes identifiable). Default 0,0,-9.81;
    /// the two-link arm of the paper uses 0,-9.81,0.
    #[arg(
        long,
        value_name = "X,Y,Z",
        value_parser = parse_gravity,
        allow_hyphen_values = true
    )]
    pub gravity: Option<Vector3<f64>>,

    /// Print one JSON object instead of tables (numbers at full precision, SI units;
    /// unlimited joint limits are null).
    #[arg(long)]
    pub json: bool,
}

const DYNAMICS_AFTER_HELP: &str = "\
STATES.json is an array of states, or one state object. Each state has the fields
  q     joint positions [rad or m]
  qd    joint velocities [rad/s or m/s]
  qdd   joint accelerations [rad/s² or m/s²]
  qd_r  reference velocities for the Slotine-Li torque [rad/s or m/s]; default qd
  qdd_r reference accelerations [rad/s² or m/s²]; default qdd
each either an array in model order or an object keyed by joint name (every joint required).
Example: [{\"q\": {\"shoulder\": 0.3, \"elbow\": -0.5}, \"qd\": [0.1, 0.2], \"qdd\": [0, 0]}]

Output: a JSON array, one object per state, with `joints` (names in model order), the state
`q`, `qd`, `qdd`, `qd_r`, `qdd_r` in model order (references after defaulting),
`gravity_acceleration` [m/s²], `tau` = D(q) qdd + C(q, qd) qd + G(q) [N·m or N], `tau_sl` = D qdd_r + C qd_r + G,
`mass_matrix` D [kg·m²] and `coriolis_matrix` C (n×n, arrays of rows), `gravity` G,
`regressor` Y (n × 10n, rows = joints) and `parameters` π (10 per body:
m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz about the body origin) with Y·π = tau,
`parameter_names`, and for the frame: `frame`, `position` [m] and `rotation` (3×3 rows) of
the frame in the world (root link) frame, `jacobian_linear` and `jacobian_angular` (3×n each,
world-aligned). The torques are the rigid-body terms only: no rotor inertia, no joint damping
or friction. With drives (a motor sidecar), also `voltage_regressor` Y_v (n × (10n + 2 per
drive group)), `voltage_parameters` P, `voltage_parameter_names` and `voltage` = Y_v·P [V]
(the model part of the control law, eq. 53; docs/regressor.md).

Units are SI throughout; angles in radians. Exit codes: 0 ok, 1 internal failure, 2 usage
error (including an unknown --frame), 3 input error (bad URDF, motor sidecar or states file).";

/// `mrimp dynamics`.
#[derive(Debug, Args)]
pub struct DynamicsArgs {
    /// The robot's URDF file.
    #[arg(value_name = "ROBOT.urdf")]
    pub urdf: PathBuf,

    /// JSON file with the states (see below); `-` reads standard input.
    #[arg(long, value_name = "STATES.json")]
    pub states: PathBuf,

    /// Frame (a link name of the URDF) whose pose [m] and Jacobian are printed. Default: the
    /// tip of the last body in model order (the end of the last branch), i.e. of the links on
    /// that body the one farthest from its origin, the later one on a tie (`ee` on two_link,
    /// `tool0` on ur5, `panda_hand_tcp` on panda).
    #[arg(long, value_name = "NAME")]
    pub frame: Option<String>,

    /// Gravity acceleration in world (root link) coordinates [m/s²], as X,Y,Z.
    /// Default 0,0,-9.81; the two-link arm of the paper uses 0,-9.81,0.
    #[arg(
        long,
        value_name = "X,Y,Z",
        value_parser = parse_gravity,
        allow_hyphen_values = true
    )]
    pub gravity: Option<Vector3<f64>>,

    /// Motor sidecar (YAML, docs/motor-sidecar.md); adds the voltage-level regressor to the
    /// output. Default: ROBOT.motors.yaml next to the URDF, if it exists; a file given here
    /// must exist.
    #[arg(long, value_name = "FILE")]
    pub motors: Option<PathBuf>,
}

/// Parses `X,Y,Z` (three finite numbers separated by commas, spaces allowed) in m/s².
pub fn parse_gravity(text: &str) -> Result<Vector3<f64>, String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err("expected three numbers X,Y,Z separated by commas (m/s²)".to_owned());
    }
    let mut g = [0.0; 3];
    for (slot, (part, axis)) in g.iter_mut().zip(parts.iter().zip(["X", "Y", "Z"])) {
        let value: f64 = part
            .parse()
            .map_err(|_| format!("{axis} = '{part}' is not a number"))?;
        if !value.is_finite() {
            return Err(format!("{axis} = '{part}' is not finite"));
        }
        *slot = value;
    }
    Ok(Vector3::new(g[0], g[1], g[2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gravity_parses_three_numbers() {
        assert_eq!(
            parse_gravity("0,-9.81,0"),
            Ok(Vector3::new(0.0, -9.81, 0.0))
        );
        assert_eq!(
            parse_gravity(" 1 , 2e0, -3 "),
            Ok(Vector3::new(1.0, 2.0, -3.0))
        );
    }

    #[test]
    fn bad_gravity_is_rejected() {
        for bad in ["", "0,0", "0,0,0,0", "0,x,0", "0,inf,0", "0,NaN,0", "0;0;0"] {
            assert!(parse_gravity(bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn cli_is_consistent() {
        use clap::CommandFactory;
        Cli::command().debug_assert();
    }
}
