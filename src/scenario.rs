//! Scenario files: the typed schema (`deny_unknown_fields` everywhere) and its validation.
//!
//! Every field is documented in `docs/scenario.md`; a validation error names the file and the
//! field path (`controller.k1: 3 entries for 2 task coordinates`).

use std::fmt;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// A scenario error: file, field path, what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioError {
    pub file: PathBuf,
    pub field: String,
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.field.is_empty() {
            write!(f, "{}: {}", self.file.display(), self.message)
        } else {
            write!(
                f,
                "{}: {}: {}",
                self.file.display(),
                self.field,
                self.message
            )
        }
    }
}

impl std::error::Error for ScenarioError {}

/// A task-space coordinate of the tool frame's world position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// The root of a scenario file.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name of the run; the default output directory is `out/<name>/`.
    pub name: String,
    #[serde(default)]
    pub description: String,
    /// Simulated time (s).
    pub duration: f64,
    /// Controller period T (s).
    pub control_period: f64,
    /// Plant integration substeps per control period (≥ 1).
    #[serde(default = "one")]
    pub substeps: usize,
    /// Period of the recorded time series (s), a multiple of the control period.
    pub record_period: f64,
    /// Also write every fuzzy parameter ψ̂_i,l (n × 27 columns `psi_<i>[<l>]`) to
    /// `timeseries.csv`; the norms ‖ψ̂_i‖ are always written and the figure of all of them is
    /// always drawn.
    #[serde(default)]
    pub record_fuzzy_rules: bool,
    /// World gravity vector (m/s²); default (0, 0, −9.81).
    #[serde(default)]
    pub gravity: Option<[f64; 3]>,
    pub task: TaskFile,
    pub initial: InitialFile,
    /// x_d, one entry per task axis.
    pub trajectory: Vec<TrajectoryFile>,
    #[serde(default)]
    pub environment: Vec<ShapeFile>,
    #[serde(default)]
    pub tool: ToolFile,
    /// Contact on links other than the tool (their URDF `<collision>` primitives against the
    /// environment): `none` (default), `all`, or a list of link names.
    #[serde(default)]
    pub link_contacts: LinkContactsFile,
    /// φ(t) per joint (empty: none).
    #[serde(default)]
    pub disturbance: Vec<DisturbanceFile>,
    pub controller: ControllerFile,
    #[serde(default)]
    pub sweep: Option<SweepFile>,
    /// Measurement noise on the controller's inputs (none by default).
    #[serde(default)]
    pub sensor_noise: Option<SensorNoiseFile>,
}

fn one() -> usize {
    1
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TaskFile {
    /// Tool frame name (a URDF link).
    pub frame: String,
    /// Controlled world position coordinates, e.g. `[x, y]` for a planar arm.
    #[serde(default)]
    pub axes: Vec<Axis>,
    /// Also control the frame's orientation: three coordinates (world rotation vector of R
    /// relative to the orientation at t = 0) after the position axes.
    #[serde(default)]
    pub orientation: bool,
    /// Joint coordinates appended to the task (augmented task rows), by joint name.
    #[serde(default)]
    pub joints: Vec<String>,
}

impl TaskFile {
    /// m: position axes, three orientation coordinates if any, joint coordinates.
    pub fn dimension(&self) -> usize {
        self.axes.len() + if self.orientation { 3 } else { 0 } + self.joints.len()
    }

    /// Names of the m task coordinates in order: `x`, `y`, `z`, `rx`, `ry`, `rz`, `q:<joint>`.
    pub fn coordinate_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .axes
            .iter()
            .map(|a| format!("{a:?}").to_lowercase())
            .collect();
        if self.orientation {
            names.extend(["rx", "ry", "rz"].map(String::from));
        }
        names.extend(self.joints.iter().map(|j| format!("q:{j}")));
        names
    }
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct InitialFile {
    /// q(0) in model order (rad, m). Exclusive with `tool_position`.
    #[serde(default)]
    pub joint_positions: Option<Vec<f64>>,
    /// Initial task coordinates of the tool (m), solved by inverse kinematics.
    #[serde(default)]
    pub tool_position: Option<Vec<f64>>,
    /// Start of the inverse-kinematics iteration (selects the branch); default: zeros.
    #[serde(default)]
    pub ik_seed: Option<Vec<f64>>,
}

/// One axis of x_d(t).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum TrajectoryFile {
    Constant {
        value: f64,
    },
    CosineBlend {
        from: f64,
        to: f64,
        start: f64,
        duration: f64,
    },
    Linear {
        knots: Vec<[f64; 2]>,
    },
    Sine {
        #[serde(default)]
        offset: f64,
        amplitude: f64,
        frequency_hz: f64,
        #[serde(default)]
        phase: f64,
    },
}

/// An environment shape with its contact law (eq. 21 with M_e = 0).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ShapeFile {
    /// The solid is on the side opposite to `normal`; `normal` points into free space.
    HalfSpace {
        point: [f64; 3],
        normal: [f64; 3],
        stiffness: f64,
        #[serde(default)]
        damping: f64,
    },
    Box {
        center: [f64; 3],
        half_extents: [f64; 3],
        #[serde(default)]
        rpy: [f64; 3],
        stiffness: f64,
        #[serde(default)]
        damping: f64,
    },
    Ball {
        center: [f64; 3],
        radius: f64,
        stiffness: f64,
        #[serde(default)]
        damping: f64,
    },
    /// Axis along the capsule's local z, from −half_height to +half_height.
    Capsule {
        center: [f64; 3],
        #[serde(default)]
        rpy: [f64; 3],
        half_height: f64,
        radius: f64,
        stiffness: f64,
        #[serde(default)]
        damping: f64,
    },
}

/// The tool shape on the task frame.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum ToolFile {
    #[default]
    Point,
    Ball {
        radius: f64,
    },
}

/// Which links' collision primitives touch the environment (`docs/scenario.md`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub enum LinkContactsFile {
    /// No link contacts: only the tool touches the environment.
    #[default]
    None,
    /// Every link with collision primitives, except those on the tool frame's body (the tool
    /// shape stands for that end of the arm) and on the fixed base.
    All,
    /// These links (URDF link names).
    Links(Vec<String>),
}

impl Serialize for LinkContactsFile {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            LinkContactsFile::None => s.serialize_str("none"),
            LinkContactsFile::All => s.serialize_str("all"),
            LinkContactsFile::Links(names) => names.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for LinkContactsFile {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = LinkContactsFile;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("`none`, `all` or a list of link names")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    "none" => Ok(LinkContactsFile::None),
                    "all" => Ok(LinkContactsFile::All),
                    other => Err(E::custom(format!(
                        "link_contacts: expected `none`, `all` or a list of link names, got '{other}'"
                    ))),
                }
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<Self::Value, A::Error> {
                let mut names = Vec::new();
                while let Some(n) = seq.next_element::<String>()? {
                    names.push(n);
                }
                Ok(LinkContactsFile::Links(names))
            }
        }
        d.deserialize_any(V)
    }
}

/// φ(t) of one joint (V), entering eq. (3) with its printed sign.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum DisturbanceFile {
    None,
    Step {
        amplitude: f64,
        start: f64,
    },
    Sine {
        amplitude: f64,
        frequency_hz: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        start: f64,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum VariantFile {
    Paper,
    Consistent,
}

#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceFile {
    /// M_R per task axis (N·s²/m).
    pub mass: Vec<f64>,
    /// B_R per task axis (N·s/m).
    pub damping: Vec<f64>,
    /// K_R per task axis (N/m).
    pub stiffness: Vec<f64>,
}

#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LeakageFile {
    #[serde(default)]
    pub parameters: f64,
    #[serde(default)]
    pub fuzzy: f64,
    #[serde(default)]
    pub eta: f64,
}

#[derive(Debug, Clone, Copy, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ProjectionFile {
    pub lower: f64,
    pub upper: f64,
}

/// Which parameters the controller adapts.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ParametersFile {
    /// Drop base parameters that are zero in the nominal model (default true).
    #[serde(default = "yes")]
    pub drop_nominal_zeros: bool,
    /// Random regressor samples used to find the base parameters.
    #[serde(default = "default_samples")]
    pub samples: usize,
    #[serde(default)]
    pub seed: u64,
}

impl Default for ParametersFile {
    fn default() -> Self {
        Self {
            drop_nominal_zeros: true,
            samples: default_samples(),
            seed: 0,
        }
    }
}

fn yes() -> bool {
    true
}

fn default_samples() -> usize {
    40
}

/// Which control law runs (`docs/controller.md`, "Baselines").
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// The paper's law (Section 5) with the switches of this block.
    #[default]
    Paper,
    /// The paper's law with the fuzzy estimator off (μ̂ = 0).
    PaperNoFuzzy,
    /// Voltage-based impedance control without adaptation: P̂ = P̂(0), no μ̂, no η̂.
    VoltageNoAdaptation,
    /// Torque-level Slotine-Li adaptive impedance control through an ideal current loop.
    SlotineLi,
    /// Task-space PD with gravity compensation through an ideal current loop.
    PdGravity,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 5] = [
        ControllerKind::Paper,
        ControllerKind::PaperNoFuzzy,
        ControllerKind::VoltageNoAdaptation,
        ControllerKind::SlotineLi,
        ControllerKind::PdGravity,
    ];

    /// The name used in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::Paper => "paper",
            ControllerKind::PaperNoFuzzy => "paper_no_fuzzy",
            ControllerKind::VoltageNoAdaptation => "voltage_no_adaptation",
            ControllerKind::SlotineLi => "slotine_li",
            ControllerKind::PdGravity => "pd_gravity",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Gains of the torque-level baselines (`slotine_li`, `pd_gravity`); defaults from the
/// impedance block so that every law aims at the same stiffness and damping.
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BaselineFile {
    /// K_p per task axis (N/m) of `pd_gravity`; default K_R.
    #[serde(default)]
    pub kp: Option<Vec<f64>>,
    /// K_d per task axis (N·s/m): of `pd_gravity` and on s of `slotine_li`; default B_R.
    #[serde(default)]
    pub kd: Option<Vec<f64>>,
    /// γ of Γ = γ I in the Slotine-Li adaptation law; default 0.05.
    #[serde(default)]
    pub gamma: Option<f64>,
    /// k_c of the current loop (V/A); default L/(2T) per joint.
    #[serde(default)]
    pub current_gain: Option<f64>,
}

/// The paper's controller (Section 5) and its options.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerFile {
    /// The law; default `paper`.
    #[serde(default)]
    pub kind: ControllerKind,
    #[serde(default)]
    pub baseline: BaselineFile,
    pub variant: VariantFile,
    pub impedance: ImpedanceFile,
    pub k1: Vec<f64>,
    pub k2: Vec<f64>,
    /// Γ diagonal, one entry per adapted parameter (`mrimp inspect` lists them).
    pub gamma: Vec<f64>,
    pub gamma_eta: f64,
    pub sigma: f64,
    pub delta: f64,
    /// ε (s), a multiple of the control period.
    pub epsilon: f64,
    pub gamma_f: f64,
    pub sigma_f: f64,
    /// P̂(0) = scale · P.
    pub initial_parameter_scale: f64,
    /// Per adapted parameter: P̂_k(0) = s_k · P_k, replacing the common scale (one entry per
    /// adapted parameter; the target of Monte Carlo draws on P̂(0)).
    #[serde(default)]
    pub initial_parameter_scales: Option<Vec<f64>>,
    #[serde(default)]
    pub parameters: ParametersFile,
    #[serde(default)]
    pub jacobian_damping: f64,
    /// Clip commands to ±u_max (default true).
    #[serde(default = "yes")]
    pub saturate: bool,
    #[serde(default = "yes")]
    pub fuzzy: bool,
    #[serde(default = "yes")]
    pub adaptation: bool,
    #[serde(default = "yes")]
    pub robust: bool,
    #[serde(default)]
    pub leakage: LeakageFile,
    #[serde(default)]
    pub projection: Option<ProjectionFile>,
    /// Null-space posture term for a redundant task (m < n), `docs/controller.md` §6.
    #[serde(default)]
    pub posture: Option<PostureFile>,
    /// w₀ of the manipulability-scheduled damping λ = λ₀(1 − w/w₀)² below w₀ (0: constant λ₀).
    #[serde(default)]
    pub manipulability_threshold: f64,
}

/// `controller.posture`: q̇_r += (1 − J⁺J)(−gain (q − joint_positions)).
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PostureFile {
    /// k_p (1/s).
    pub gain: f64,
    /// q_p in model order; default: q(0).
    #[serde(default)]
    pub joint_positions: Option<Vec<f64>>,
}

/// A sweep (`docs/sweeps.md`). Paths are dotted with `[k]` (or `.k`) indices into the
/// scenario's fields, e.g. `environment[0].half_space.stiffness`.
///
/// The short form `parameter` + `values` is one grid axis (what `mrimp run` accepts); `grid`
/// gives several axes (their Cartesian product) and `random` adds seeded random draws, one set
/// per replicate, repeated at every grid point (common random numbers).
#[derive(Debug, Clone, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    #[serde(default)]
    pub parameter: String,
    #[serde(default)]
    pub values: Vec<f64>,
    #[serde(default)]
    pub grid: Vec<GridAxisFile>,
    #[serde(default)]
    pub random: Option<RandomFile>,
}

impl SweepFile {
    /// True for the one-parameter short form only (no `grid`, no `random`).
    pub fn is_single_parameter(&self) -> bool {
        !self.parameter.is_empty() && self.grid.is_empty() && self.random.is_none()
    }

    /// The grid axes: the short form first, then `grid`.
    pub fn axes(&self) -> Vec<GridAxisFile> {
        let mut axes = Vec::new();
        if !self.parameter.is_empty() {
            axes.push(GridAxisFile {
                parameter: self.parameter.clone(),
                values: self.values.clone(),
            });
        }
        axes.extend(self.grid.iter().cloned());
        axes
    }
}

/// One grid axis: the field at `parameter` takes each of `values`.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GridAxisFile {
    pub parameter: String,
    pub values: Vec<f64>,
}

/// Seeded random draws: `runs` replicates, replicate r drawing from a generator seeded by
/// (`seed`, r) only, so the numbers do not depend on threads, shards or the grid.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RandomFile {
    pub runs: usize,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub draws: Vec<DrawFile>,
}

/// One random draw: exactly one of `uniform: [low, high]` or `normal: [mean, std]`. With
/// `relative: true` the draw multiplies the field's value in the scenario (e.g. a ±10 % error
/// of a parameter: `uniform: [0.9, 1.1]`); otherwise it replaces it.
#[derive(Debug, Clone, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DrawFile {
    pub parameter: String,
    #[serde(default)]
    pub uniform: Option<[f64; 2]>,
    #[serde(default)]
    pub normal: Option<[f64; 2]>,
    #[serde(default)]
    pub relative: bool,
}

/// Zero-mean Gaussian measurement noise added to what the controller sees (standard deviations;
/// 0 = none). The plant and the recorded signals stay exact.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct SensorNoiseFile {
    /// On q (rad or m).
    #[serde(default)]
    pub q: f64,
    /// On q̇ (rad/s or m/s).
    #[serde(default)]
    pub qd: f64,
    /// On I_a (A).
    #[serde(default)]
    pub current: f64,
    /// On each world component of F_e (N).
    #[serde(default)]
    pub force: f64,
    #[serde(default)]
    pub seed: u64,
}

/// Reads and validates a scenario file.
pub fn load(path: &Path) -> Result<ScenarioFile, ScenarioError> {
    // At most mrimp_urdf::MAX_FILE_BYTES: a wrong path (a log, /dev/zero) is not read whole.
    let text = mrimp_urdf::read_limited(path, "scenario").map_err(|e| ScenarioError {
        file: path.to_path_buf(),
        field: String::new(),
        message: e.kind().to_string(),
    })?;
    parse(&text, path)
}

/// Parses and validates scenario text; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<ScenarioFile, ScenarioError> {
    let file: ScenarioFile = mrimp_urdf::yaml::from_str(text, &path.display().to_string())
        .map_err(|e| ScenarioError {
            file: path.to_path_buf(),
            field: String::new(),
            message: e.message,
        })?;
    validate(&file).map_err(|(field, message)| ScenarioError {
        file: path.to_path_buf(),
        field,
        message,
    })?;
    Ok(file)
}

/// A copy of `base` with the number at `parameter` (a dotted path with `[k]` indices into the
/// scenario's fields, e.g. `environment[0].half_space.stiffness`) set to `value` and the sweep
/// block removed, validated again.
pub fn with_sweep_value(
    base: &ScenarioFile,
    path: &Path,
    parameter: &str,
    value: f64,
) -> Result<ScenarioFile, ScenarioError> {
    with_values(base, path, &[(parameter.to_string(), value)])
}

/// A copy of `base` with each `(parameter, value)` set (paths as in [`with_sweep_value`]) and
/// the sweep block removed, validated again. An error names the parameter.
pub fn with_values(
    base: &ScenarioFile,
    path: &Path,
    values: &[(String, f64)],
) -> Result<ScenarioFile, ScenarioError> {
    let err = |field: &str, message: String| ScenarioError {
        file: path.to_path_buf(),
        field: field.to_string(),
        message,
    };
    let mut tree = serde_json::to_value(base).map_err(|e| err("", e.to_string()))?;
    if let Some(obj) = tree.as_object_mut() {
        obj.remove("sweep");
    }
    for (parameter, value) in values {
        let value = *value;
        let field = "sweep.parameter";
        let slot = lookup_mut(&mut tree, parameter).ok_or_else(|| {
            err(
                field,
                format!("'{parameter}' is not a field of this scenario"),
            )
        })?;
        if !slot.is_number() {
            return Err(err(field, format!("'{parameter}' is not a number")));
        }
        // integer fields (substeps, seeds) take integral values as integers
        *slot = if slot.is_u64() || slot.is_i64() {
            if value.fract() != 0.0 || value.abs() >= 9.0e15 {
                return Err(err(
                    field,
                    format!("'{parameter}' is an integer field, got {value}"),
                ));
            }
            serde_json::json!(value as i64)
        } else {
            serde_json::json!(value)
        };
    }
    let file: ScenarioFile =
        serde_json::from_value(tree).map_err(|e| err("sweep.parameter", e.to_string()))?;
    validate(&file).map_err(|(f, m)| err(&f, m))?;
    Ok(file)
}

/// The number at `parameter` in `base` (None when the path names no number).
pub fn value_at(base: &ScenarioFile, parameter: &str) -> Option<f64> {
    let mut tree = serde_json::to_value(base).ok()?;
    lookup_mut(&mut tree, parameter)?.as_f64()
}

/// The length of the list of numbers that `parameter` names (`None` for a single number, a
/// missing field or a list of anything else).
pub fn list_len_at(base: &ScenarioFile, parameter: &str) -> Option<usize> {
    let mut tree = serde_json::to_value(base).ok()?;
    let items = lookup_mut(&mut tree, parameter)?.as_array()?;
    items
        .iter()
        .all(serde_json::Value::is_number)
        .then_some(items.len())
}

/// Follows `a.b[2].c` into a JSON tree.
fn lookup_mut<'a>(
    tree: &'a mut serde_json::Value,
    path: &str,
) -> Option<&'a mut serde_json::Value> {
    let mut node = tree;
    for part in path.split('.') {
        let (key, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if !key.is_empty() {
            // `environment.0.x` indexes a list like `environment[0].x`
            node = match (node.is_array(), key.parse::<usize>()) {
                (true, Ok(k)) => node.get_mut(k)?,
                _ => node.get_mut(key)?,
            };
        }
        for idx in indices.split('[').filter(|s| !s.is_empty()) {
            let k: usize = idx.strip_suffix(']')?.parse().ok()?;
            node = node.get_mut(k)?;
        }
    }
    Some(node)
}

type Invalid = (String, String);

/// Most plant substeps per control tick (beyond, a tick costs seconds; use a shorter
/// control_period instead).
pub const MAX_SUBSTEPS: usize = 10_000;
/// Most rows of the recorded time series, duration / record_period (the record is in memory).
pub const MAX_RECORD_ROWS: f64 = 1e6;
/// Most random configurations for the base-parameter identification.
pub const MAX_SAMPLES: usize = 10_000;

fn check(ok: bool, field: &str, message: impl Into<String>) -> Result<(), Invalid> {
    if ok {
        Ok(())
    } else {
        Err((field.to_string(), message.into()))
    }
}

fn positive(field: &str, x: f64) -> Result<(), Invalid> {
    check(
        x.is_finite() && x > 0.0,
        field,
        format!("must be positive and finite, got {x}"),
    )
}

fn non_negative(field: &str, x: f64) -> Result<(), Invalid> {
    check(
        x.is_finite() && x >= 0.0,
        field,
        format!("must be ≥ 0 and finite, got {x}"),
    )
}

fn finite(field: &str, xs: &[f64]) -> Result<(), Invalid> {
    for (k, x) in xs.iter().enumerate() {
        check(
            x.is_finite(),
            &format!("{field}[{k}]"),
            format!("must be finite, got {x}"),
        )?;
    }
    Ok(())
}

fn multiple_of(a: f64, b: f64) -> bool {
    let r = a / b;
    (r - r.round()).abs() < 1e-9 * r.max(1.0) && r.round() >= 1.0
}

fn validate_sweep(s: &SweepFile) -> Result<(), Invalid> {
    check(
        s.parameter.is_empty() == s.values.is_empty(),
        "sweep",
        "`parameter` and `values` go together",
    )?;
    if !s.parameter.is_empty() {
        finite("sweep.values", &s.values)?;
    }
    for (k, a) in s.grid.iter().enumerate() {
        let field = format!("sweep.grid[{k}]");
        check(
            !a.parameter.trim().is_empty(),
            &format!("{field}.parameter"),
            "must not be empty",
        )?;
        check(
            !a.values.is_empty(),
            &format!("{field}.values"),
            "must not be empty",
        )?;
        finite(&format!("{field}.values"), &a.values)?;
    }
    if let Some(r) = &s.random {
        check(r.runs >= 1, "sweep.random.runs", "must be ≥ 1")?;
        for (k, d) in r.draws.iter().enumerate() {
            let field = format!("sweep.random.draws[{k}]");
            check(
                !d.parameter.trim().is_empty(),
                &format!("{field}.parameter"),
                "must not be empty",
            )?;
            match (d.uniform, d.normal) {
                (Some([lo, hi]), None) => {
                    finite(&format!("{field}.uniform"), &[lo, hi])?;
                    check(
                        lo <= hi,
                        &format!("{field}.uniform"),
                        format!("low {lo} is above high {hi}"),
                    )?;
                }
                (None, Some([mean, std])) => {
                    finite(&format!("{field}.normal"), &[mean])?;
                    non_negative(&format!("{field}.normal[1]"), std)?;
                }
                _ => {
                    return Err((
                        field,
                        "give exactly one of `uniform: [low, high]` or `normal: [mean, std]`"
                            .into(),
                    ))
                }
            }
        }
    }
    let runs = s.axes().iter().map(|a| a.values.len()).product::<usize>()
        * s.random.as_ref().map_or(1, |r| r.runs);
    check(
        !s.axes().is_empty() || s.random.is_some(),
        "sweep",
        "needs `parameter` + `values`, a `grid` or `random` draws",
    )?;
    check(
        runs <= 10_000_000,
        "sweep",
        format!("{runs} runs is more than 10⁷"),
    )?;
    Ok(())
}

/// Checks everything that does not need the robot (joint counts are checked when the robot
/// is known, in [`crate::setup`]).
pub fn validate(f: &ScenarioFile) -> Result<(), Invalid> {
    check(!f.name.trim().is_empty(), "name", "must not be empty")?;
    check(
        f.name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)),
        "name",
        "may contain only letters, digits, '-', '_' and '.' (it names the output directory)",
    )?;
    check(
        !f.name.starts_with('.'),
        "name",
        "must not start with '.' (it names the output directory: '.' and '..' would leave out/)",
    )?;
    positive("duration", f.duration)?;
    positive("control_period", f.control_period)?;
    check(
        (1..=MAX_SUBSTEPS).contains(&f.substeps),
        "substeps",
        format!("must be in 1..={MAX_SUBSTEPS}, got {}", f.substeps),
    )?;
    positive("record_period", f.record_period)?;
    check(
        multiple_of(f.record_period, f.control_period),
        "record_period",
        format!(
            "{} s is not a multiple of control_period {} s",
            f.record_period, f.control_period
        ),
    )?;
    check(
        f.duration / f.control_period <= 1e9,
        "duration",
        "more than 10⁹ control ticks",
    )?;
    check(
        f.duration / f.record_period <= MAX_RECORD_ROWS,
        "record_period",
        format!(
            "{} s over a duration of {} s records more than {MAX_RECORD_ROWS:e} rows (the record \
             is held in memory): choose a longer record_period",
            f.record_period, f.duration
        ),
    )?;
    if let Some(g) = &f.gravity {
        finite("gravity", g)?;
    }
    let m = f.task.dimension();
    check(
        m >= 1,
        "task",
        "needs at least one coordinate (axes, orientation or joints)",
    )?;
    for (i, j) in f.task.joints.iter().enumerate() {
        check(
            !f.task.joints[..i].contains(j),
            &format!("task.joints[{i}]"),
            "is repeated",
        )?;
    }
    for (i, a) in f.task.axes.iter().enumerate() {
        check(
            !f.task.axes[..i].contains(a),
            &format!("task.axes[{i}]"),
            "is repeated",
        )?;
    }
    check(
        f.trajectory.len() == m,
        "trajectory",
        format!("has {} entries for {m} task axes", f.trajectory.len()),
    )?;
    match (&f.initial.joint_positions, &f.initial.tool_position) {
        (Some(q), None) => finite("initial.joint_positions", q)?,
        (None, Some(x)) => {
            check(
                !f.task.orientation && f.task.joints.is_empty(),
                "initial.tool_position",
                "only for a task of position axes: give joint_positions when the task has orientation or joint coordinates",
            )?;
            finite("initial.tool_position", x)?;
            check(
                x.len() == m,
                "initial.tool_position",
                format!("has {} entries for {m} task axes", x.len()),
            )?;
        }
        (Some(_), Some(_)) => {
            return Err((
                "initial".into(),
                "give joint_positions or tool_position, not both".into(),
            ))
        }
        (None, None) => {
            return Err((
                "initial".into(),
                "needs joint_positions or tool_position".into(),
            ))
        }
    }
    if let Some(seed) = &f.initial.ik_seed {
        finite("initial.ik_seed", seed)?;
    }
    if let LinkContactsFile::Links(names) = &f.link_contacts {
        for (k, n) in names.iter().enumerate() {
            let field = format!("link_contacts[{k}]");
            check(!n.trim().is_empty(), &field, "must not be empty")?;
            check(
                !names[..k].contains(n),
                &field,
                format!("'{n}' is repeated"),
            )?;
        }
    }
    for (k, t) in f.trajectory.iter().enumerate() {
        let field = format!("trajectory[{k}]");
        crate::setup::trajectory(t)
            .validate()
            .map_err(|e| (field.clone(), e))?;
    }
    for (k, s) in f.environment.iter().enumerate() {
        let field = format!("environment[{k}]");
        let (stiffness, damping) = match s {
            ShapeFile::HalfSpace {
                point,
                normal,
                stiffness,
                damping,
            } => {
                finite(&format!("{field}.half_space.point"), point)?;
                finite(&format!("{field}.half_space.normal"), normal)?;
                let norm = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
                check(
                    norm > 1e-12,
                    &format!("{field}.half_space.normal"),
                    "must not be zero",
                )?;
                (*stiffness, *damping)
            }
            ShapeFile::Box {
                center,
                half_extents,
                rpy,
                stiffness,
                damping,
            } => {
                finite(&format!("{field}.box.center"), center)?;
                finite(&format!("{field}.box.rpy"), rpy)?;
                for (i, h) in half_extents.iter().enumerate() {
                    positive(&format!("{field}.box.half_extents[{i}]"), *h)?;
                }
                (*stiffness, *damping)
            }
            ShapeFile::Ball {
                center,
                radius,
                stiffness,
                damping,
            } => {
                finite(&format!("{field}.ball.center"), center)?;
                positive(&format!("{field}.ball.radius"), *radius)?;
                (*stiffness, *damping)
            }
            ShapeFile::Capsule {
                center,
                rpy,
                half_height,
                radius,
                stiffness,
                damping,
            } => {
                finite(&format!("{field}.capsule.center"), center)?;
                finite(&format!("{field}.capsule.rpy"), rpy)?;
                non_negative(&format!("{field}.capsule.half_height"), *half_height)?;
                positive(&format!("{field}.capsule.radius"), *radius)?;
                (*stiffness, *damping)
            }
        };
        non_negative(&format!("{field}.stiffness"), stiffness)?;
        non_negative(&format!("{field}.damping"), damping)?;
    }
    if let ToolFile::Ball { radius } = f.tool {
        non_negative("tool.ball.radius", radius)?;
    }
    for (k, d) in f.disturbance.iter().enumerate() {
        let field = format!("disturbance[{k}]");
        match d {
            DisturbanceFile::None => {}
            DisturbanceFile::Step { amplitude, start } => {
                finite(&field, &[*amplitude, *start])?;
            }
            DisturbanceFile::Sine {
                amplitude,
                frequency_hz,
                phase,
                start,
            } => {
                finite(&field, &[*amplitude, *phase, *start])?;
                non_negative(&format!("{field}.sine.frequency_hz"), *frequency_hz)?;
            }
        }
    }
    let c = &f.controller;
    for (name, v) in [
        ("mass", &c.impedance.mass),
        ("damping", &c.impedance.damping),
        ("stiffness", &c.impedance.stiffness),
    ] {
        check(
            v.len() == m,
            &format!("controller.impedance.{name}"),
            format!("has {} entries for {m} task axes", v.len()),
        )?;
    }
    for (k, x) in c.impedance.mass.iter().enumerate() {
        positive(&format!("controller.impedance.mass[{k}]"), *x)?;
    }
    for (k, x) in c.impedance.damping.iter().enumerate() {
        non_negative(&format!("controller.impedance.damping[{k}]"), *x)?;
    }
    for (k, x) in c.impedance.stiffness.iter().enumerate() {
        non_negative(&format!("controller.impedance.stiffness[{k}]"), *x)?;
    }
    for (name, v) in [("k1", &c.k1), ("k2", &c.k2)] {
        check(
            v.len() == m,
            &format!("controller.{name}"),
            format!("has {} entries for {m} task axes", v.len()),
        )?;
        for (k, x) in v.iter().enumerate() {
            positive(&format!("controller.{name}[{k}]"), *x)?;
        }
    }
    for (k, x) in c.gamma.iter().enumerate() {
        non_negative(&format!("controller.gamma[{k}]"), *x)?;
    }
    non_negative("controller.gamma_eta", c.gamma_eta)?;
    non_negative("controller.sigma", c.sigma)?;
    positive("controller.delta", c.delta)?;
    positive("controller.epsilon", c.epsilon)?;
    check(
        multiple_of(c.epsilon, f.control_period),
        "controller.epsilon",
        format!(
            "{} s is not a multiple of control_period {} s",
            c.epsilon, f.control_period
        ),
    )?;
    non_negative("controller.gamma_f", c.gamma_f)?;
    positive("controller.sigma_f", c.sigma_f)?;
    positive(
        "controller.initial_parameter_scale",
        c.initial_parameter_scale,
    )?;
    for (k, s) in c.initial_parameter_scales.iter().flatten().enumerate() {
        positive(&format!("controller.initial_parameter_scales[{k}]"), *s)?;
    }
    check(
        (4..=MAX_SAMPLES).contains(&c.parameters.samples),
        "controller.parameters.samples",
        format!("must be in 4..={MAX_SAMPLES}, got {}", c.parameters.samples),
    )?;
    non_negative("controller.jacobian_damping", c.jacobian_damping)?;
    non_negative("controller.leakage.parameters", c.leakage.parameters)?;
    non_negative("controller.leakage.fuzzy", c.leakage.fuzzy)?;
    non_negative("controller.leakage.eta", c.leakage.eta)?;
    if let Some(p) = c.projection {
        check(
            p.lower.is_finite() && p.upper.is_finite() && 0.0 <= p.lower && p.lower < p.upper,
            "controller.projection",
            format!("needs 0 ≤ lower < upper, got {} and {}", p.lower, p.upper),
        )?;
    }
    non_negative(
        "controller.manipulability_threshold",
        c.manipulability_threshold,
    )?;
    if let Some(p) = &c.posture {
        non_negative("controller.posture.gain", p.gain)?;
        if let Some(q) = &p.joint_positions {
            finite("controller.posture.joint_positions", q)?;
        }
    }
    if let Some(s) = &f.sweep {
        validate_sweep(s)?;
    }
    if let Some(n) = &f.sensor_noise {
        non_negative("sensor_noise.q", n.q)?;
        non_negative("sensor_noise.qd", n.qd)?;
        non_negative("sensor_noise.current", n.current)?;
        non_negative("sensor_noise.force", n.force)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall_text() -> String {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/wall.yaml");
        std::fs::read_to_string(path).unwrap_or_default()
    }

    #[test]
    fn the_wall_scenario_parses() {
        let f = parse(&wall_text(), Path::new("wall.yaml"));
        assert!(f.is_ok(), "{f:?}");
    }

    #[test]
    fn unknown_fields_are_errors_naming_the_field() {
        let text = wall_text().replace("gamma_eta: 0.1", "gamma_eta: 0.1\n  gamma_etta: 0.1");
        let e = parse(&text, Path::new("wall.yaml"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("gamma_etta"), "{e}");
    }

    #[test]
    fn wrong_sizes_name_the_field() {
        let text = wall_text().replace("k1: [125.0, 125.0]", "k1: [125.0, 125.0, 1.0]");
        let e = parse(&text, Path::new("wall.yaml"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("controller.k1") && e.contains("3 entries"),
            "{e}"
        );
    }

    #[test]
    fn out_of_range_values_name_the_field() {
        let text = wall_text().replace("sigma_f: 0.55", "sigma_f: -0.55");
        let e = parse(&text, Path::new("wall.yaml"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("controller.sigma_f"), "{e}");
        let text = wall_text().replace("epsilon: 1.0e-3", "epsilon: 1.5e-4");
        let e = parse(&text, Path::new("wall.yaml"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("controller.epsilon") && e.contains("multiple"),
            "{e}"
        );
    }

    #[test]
    fn missing_fields_are_errors() {
        let text = wall_text().replace("  gamma_f: 0.8\n", "");
        let e = parse(&text, Path::new("wall.yaml"))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("gamma_f"), "{e}");
    }

    #[test]
    fn sweep_values_replace_the_field() {
        let base = parse(&wall_text(), Path::new("wall.yaml")).expect("wall parses");
        let f = with_sweep_value(
            &base,
            Path::new("wall.yaml"),
            "environment[0].half_space.stiffness",
            2.0e4,
        );
        match f.map(|f| f.environment[0].clone()) {
            Ok(ShapeFile::HalfSpace { stiffness, .. }) => assert_eq!(stiffness, 2.0e4),
            other => panic!("{other:?}"),
        }
        let bad = with_sweep_value(
            &base,
            Path::new("wall.yaml"),
            "environment[3].stiffness",
            1.0,
        );
        assert!(bad.err().map(|e| e.field) == Some("sweep.parameter".into()));
    }
}
