//! The plant state `z = (q, q̇, I_a)` of eqs. (6)–(8).
//!
//! The simulator integrates a flat vector of length 3n laid out as
//! `z = [q_0 … q_{n−1}, q̇_0 … q̇_{n−1}, I_0 … I_{n−1}]` (eq. (8)'s `z = [z₁; z₂; z₃]`);
//! [`PlantState`] is its owned, named form.

use crate::error::SimError;
use crate::ik::{solve_position, IkOptions};
use crate::plant::Plant;

/// Joint positions, joint velocities and armature currents of an n-joint arm.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    /// Joint positions q (rad or m), model order.
    pub q: Vec<f64>,
    /// Joint velocities q̇ (rad/s or m/s).
    pub qd: Vec<f64>,
    /// Armature currents I_a (A).
    pub current: Vec<f64>,
}

impl PlantState {
    /// `q` with `q̇ = 0` and `I_a = 0`: the paper's initial condition.
    pub fn at_rest(q: Vec<f64>) -> Self {
        let n = q.len();
        Self {
            q,
            qd: vec![0.0; n],
            current: vec![0.0; n],
        }
    }

    /// Number of joints n.
    pub fn num_joints(&self) -> usize {
        self.q.len()
    }

    /// Reads a flat state `[q, q̇, I_a]` of length 3n.
    pub fn from_flat(z: &[f64]) -> Self {
        assert_eq!(z.len() % 3, 0, "flat state length must be 3n");
        let n = z.len() / 3;
        Self {
            q: z[..n].to_vec(),
            qd: z[n..2 * n].to_vec(),
            current: z[2 * n..].to_vec(),
        }
    }

    /// Writes the flat state `[q, q̇, I_a]` into `z` (length 3n).
    pub fn write_flat(&self, z: &mut [f64]) {
        let n = self.q.len();
        assert_eq!(z.len(), 3 * n, "flat state length must be 3n");
        z[..n].copy_from_slice(&self.q);
        z[n..2 * n].copy_from_slice(&self.qd);
        z[2 * n..].copy_from_slice(&self.current);
    }

    /// Checks the lengths against n and that every entry is finite.
    pub fn validate(&self, n: usize) -> Result<(), SimError> {
        for (name, v) in [("q", &self.q), ("qd", &self.qd), ("current", &self.current)] {
            if v.len() != n {
                return Err(SimError::setup(format!(
                    "initial state: {name} has length {}, the model has {n} joints",
                    v.len()
                )));
            }
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(SimError::setup(format!(
                    "initial state: {name}[{i}] = {} is not finite",
                    v[i]
                )));
            }
        }
        Ok(())
    }
}

/// How the initial configuration is given; q̇(0) = 0 and I_a(0) = 0 either way.
#[derive(Clone, Debug, PartialEq)]
pub enum InitialCondition {
    /// q(0) directly.
    Joints(Vec<f64>),
    /// q(0) by inverse kinematics ([`crate::ik::solve_position`]) of the plant's tool point
    /// (its tool frame, and the tool shape's offset, which overrides `options.point`) to
    /// `target` (world, m) in `options.coordinates`, starting from `seed`.
    ToolPosition {
        target: [f64; 3],
        seed: Vec<f64>,
        options: IkOptions,
    },
}

impl InitialCondition {
    /// The initial state at rest for `plant`.
    pub fn resolve(&self, plant: &Plant) -> Result<PlantState, SimError> {
        let state = match self {
            InitialCondition::Joints(q) => PlantState::at_rest(q.clone()),
            InitialCondition::ToolPosition {
                target,
                seed,
                options,
            } => {
                let options = IkOptions {
                    point: plant.tool().offset().translation.vector.into(),
                    ..*options
                };
                let q = solve_position(plant.model(), plant.tool_frame(), *target, seed, &options)?;
                PlantState::at_rest(q)
            }
        };
        state.validate(plant.num_joints())?;
        Ok(state)
    }
}
