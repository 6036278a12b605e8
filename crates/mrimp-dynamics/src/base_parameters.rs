//! Base (identifiable) parameters: the combinations of π that a regressor can see.
//!
//! Regressor samples at random states are stacked into W (rows = samples × joints) and
//! factorised by column-pivoted QR, `W P = Q R`. The first `rank` pivoted columns are
//! independent; every other column is a fixed combination of them, `W_D = W_I K` with
//! `K = R₁₁⁻¹ R₁₂`. Then `Y π = Y_I (π_I + K π_D)`: the base parameters are
//! `β = π_I + K π_D` and the reduced regressor is the independent columns of Y.

use faer::Mat;
use nalgebra::{DMatrix, DVector};

use crate::data::Data;
use crate::model::Model;
use crate::random::{random_state, rng};
use crate::regressor::{
    inertial_parameter_names, regressor, voltage_parameter_names, voltage_regressor,
};

/// Relative threshold on |R_kk| / |R_00| below which a pivoted column counts as dependent.
pub const RANK_TOLERANCE: f64 = 1e-9;

/// Coefficients with magnitude below this are reported as exact zeros in `K`.
const COEFFICIENT_CLEANUP: f64 = 1e-10;

/// Result of a base-parameter analysis.
#[derive(Clone, Debug)]
pub struct BaseParameters {
    /// Columns of the full regressor kept, in pivot order (one per base parameter).
    pub independent: Vec<usize>,
    /// Columns that are combinations of the independent ones (or structurally zero).
    pub dependent: Vec<usize>,
    /// K (rank × dependent): `W[:, dependent] = W[:, independent]·K`.
    pub combination: DMatrix<f64>,
    /// Human-readable regrouping of each base parameter, e.g. `link1.Izz + 1·link2.m`.
    pub names: Vec<String>,
}

impl BaseParameters {
    /// Analysis of a stacked regressor `w` whose columns are named `names`.
    pub fn from_stacked(w: &DMatrix<f64>, names: &[String]) -> Self {
        let (rows, cols) = w.shape();
        assert_eq!(names.len(), cols, "one name per column");
        let mat = Mat::<f64>::from_fn(rows, cols, |i, j| w[(i, j)]);
        let qr = mat.col_piv_qr();
        let r = qr.R();
        let (perm_fwd, _) = qr.P().arrays();
        let size = rows.min(cols);
        let r00 = if size > 0 { r[(0, 0)].abs() } else { 0.0 };
        let rank = (0..size)
            .take_while(|&k| r00 > 0.0 && r[(k, k)].abs() > RANK_TOLERANCE * r00)
            .count();
        let independent: Vec<usize> = perm_fwd[..rank].to_vec();
        let dependent: Vec<usize> = perm_fwd[rank..].to_vec();
        // K = R11⁻¹ R12 by back substitution on the upper-triangular R11.
        let mut k = DMatrix::zeros(rank, dependent.len());
        for d in 0..dependent.len() {
            for i in (0..rank).rev() {
                let mut s = r[(i, rank + d)];
                for j in i + 1..rank {
                    s -= r[(i, j)] * k[(j, d)];
                }
                k[(i, d)] = s / r[(i, i)];
            }
        }
        Self::finish(independent, dependent, k, names)
    }

    fn finish(
        independent: Vec<usize>,
        dependent: Vec<usize>,
        mut k: DMatrix<f64>,
        names: &[String],
    ) -> Self {
        k.apply(|x| {
            if x.abs() < COEFFICIENT_CLEANUP {
                *x = 0.0
            }
        });
        let names = independent
            .iter()
            .enumerate()
            .map(|(row, &col)| {
                let mut s = names[col].clone();
                for (d, &dcol) in dependent.iter().enumerate() {
                    let c = k[(row, d)];
                    if c != 0.0 {
                        s.push_str(&format!(
                            " {} {}·{}",
                            if c < 0.0 { "-" } else { "+" },
                            fmt_coeff(c.abs()),
                            names[dcol]
                        ));
                    }
                }
                s
            })
            .collect();
        Self {
            independent,
            dependent,
            combination: k,
            names,
        }
    }

    /// Analysis that keeps columns greedily in the order `priority` (a permutation of the
    /// columns): a column is independent when it adds rank to the columns kept before it.
    /// This makes the choice of representatives — and therefore what each base parameter
    /// means and how it is scaled — deterministic and physically readable, unlike pivoting by
    /// column norm.
    pub fn from_stacked_prioritized(
        w: &DMatrix<f64>,
        names: &[String],
        priority: &[usize],
    ) -> Self {
        let (rows, cols) = w.shape();
        assert_eq!(names.len(), cols, "one name per column");
        assert_eq!(priority.len(), cols, "priority must order every column");
        let scale = (0..cols).map(|c| w.column(c).norm()).fold(0.0, f64::max);
        let mut basis: Vec<DVector<f64>> = Vec::new();
        let mut independent = Vec::new();
        let mut dependent = Vec::new();
        for &c in priority {
            let col = w.column(c).into_owned();
            let norm = col.norm();
            if norm <= RANK_TOLERANCE * scale {
                dependent.push(c);
                continue;
            }
            // modified Gram-Schmidt, twice for numerical orthogonality
            let mut r = col;
            for _ in 0..2 {
                for b in &basis {
                    let d = b.dot(&r);
                    r -= b * d;
                }
            }
            let rn = r.norm();
            if rn > RANK_TOLERANCE.sqrt() * norm {
                basis.push(r / rn);
                independent.push(c);
            } else {
                dependent.push(c);
            }
        }
        let rank = independent.len();
        // K from the least-squares solution of W_I K = W_D.
        let wi = Mat::<f64>::from_fn(rows, rank, |i, j| w[(i, independent[j])]);
        let wd = Mat::<f64>::from_fn(rows, dependent.len(), |i, j| w[(i, dependent[j])]);
        let mut k = DMatrix::zeros(rank, dependent.len());
        if rank > 0 && !dependent.is_empty() {
            use faer::linalg::solvers::SolveLstsq;
            let sol = wi.qr().solve_lstsq(&wd);
            for i in 0..rank {
                for j in 0..dependent.len() {
                    k[(i, j)] = sol[(i, j)];
                }
            }
        }
        Self::finish(independent, dependent, k, names)
    }

    /// Base parameters of the classical inertial regressor of `model`.
    pub fn inertial(model: &Model, samples: usize, seed: u64) -> Self {
        let w = stacked_inertial_samples(model, samples, seed);
        Self::from_stacked(&w, &inertial_parameter_names(model))
    }

    /// Base parameters of the voltage-level regressor of `model` (which must have drives).
    pub fn voltage(model: &Model, samples: usize, seed: u64) -> Self {
        let w = stacked_voltage_samples(model, samples, seed);
        Self::from_stacked(&w, &voltage_parameter_names(model))
    }

    /// Regrouped base parameters of the voltage-level regressor, with representatives chosen in
    /// the physical order of [`physical_priority`]: the rotor-inertia terms of each drive group,
    /// the rotational inertias (tip to base), the first moments (tip to base), the masses, then
    /// the damping/back-EMF terms. On the paper's two-link arm this yields Appendix A's P
    /// (after [`BaseParameters::retain_nonzero`] drops the first moments that are zero because
    /// every centre of mass lies on its link's x axis).
    pub fn voltage_regrouped(model: &Model, samples: usize, seed: u64) -> Self {
        let w = stacked_voltage_samples(model, samples, seed);
        let priority = physical_priority(model, true);
        Self::from_stacked_prioritized(&w, &voltage_parameter_names(model), &priority)
    }

    /// As [`BaseParameters::voltage_regrouped`] for the classical inertial regressor.
    pub fn inertial_regrouped(model: &Model, samples: usize, seed: u64) -> Self {
        let w = stacked_inertial_samples(model, samples, seed);
        let priority = physical_priority(model, false);
        Self::from_stacked_prioritized(&w, &inertial_parameter_names(model), &priority)
    }

    /// Drops the base parameters whose value for `full` is zero (|β_k| ≤ `rel_tol`·max|β|):
    /// parameters that vanish in the nominal model by its symmetry (a centre of mass on a link
    /// axis) and that a designer chooses not to adapt. `Y_b β = Y π` still holds for `full`.
    pub fn retain_nonzero(&self, full: &DVector<f64>, rel_tol: f64) -> Self {
        let beta = self.base_values(full);
        let max = beta.amax();
        let keep: Vec<usize> = (0..self.rank())
            .filter(|&k| beta[k].abs() > rel_tol * max)
            .collect();
        let combination = DMatrix::from_fn(keep.len(), self.dependent.len(), |r, c| {
            self.combination[(keep[r], c)]
        });
        Self {
            independent: keep.iter().map(|&k| self.independent[k]).collect(),
            dependent: self.dependent.clone(),
            combination,
            names: keep.iter().map(|&k| self.names[k].clone()).collect(),
        }
    }

    /// Number of base parameters.
    pub fn rank(&self) -> usize {
        self.independent.len()
    }

    /// β = π_I + K π_D for a full parameter vector.
    pub fn base_values(&self, full: &DVector<f64>) -> DVector<f64> {
        DVector::from_fn(self.rank(), |row, _| {
            let mut v = full[self.independent[row]];
            for (d, &dcol) in self.dependent.iter().enumerate() {
                v += self.combination[(row, d)] * full[dcol];
            }
            v
        })
    }

    /// Reduced regressor: the independent columns of `full` into `out` (n × rank), no allocation.
    pub fn reduce_into(&self, full: &DMatrix<f64>, out: &mut DMatrix<f64>) {
        assert_eq!(out.ncols(), self.rank(), "output has the wrong width");
        assert_eq!(out.nrows(), full.nrows(), "output has the wrong height");
        for (k, &c) in self.independent.iter().enumerate() {
            out.set_column(k, &full.column(c));
        }
    }
}

/// Classical regressors at `samples` random states, stacked (rows = samples × joints).
pub fn stacked_inertial_samples(model: &Model, samples: usize, seed: u64) -> DMatrix<f64> {
    let mut data = Data::new(model);
    let mut rng = rng(seed);
    let n = model.nv();
    let p = model.num_inertial_parameters();
    let mut w = DMatrix::zeros(samples * n, p);
    for s in 0..samples {
        let (q, qd, qdd) = random_state(model, &mut rng);
        let y = regressor(model, &mut data, &q, &qd, &qdd);
        w.view_mut((s * n, 0), (n, p)).copy_from(y);
    }
    w
}

/// Voltage-level regressors at `samples` random states with independent random q̇_r, q̈_r.
pub fn stacked_voltage_samples(model: &Model, samples: usize, seed: u64) -> DMatrix<f64> {
    let mut data = Data::new(model);
    let mut rng = rng(seed);
    let n = model.nv();
    let p = data.voltage_layout.num_parameters();
    let mut w = DMatrix::zeros(samples * n, p);
    for s in 0..samples {
        let (q, qd, _) = random_state(model, &mut rng);
        let (_, qd_r, qdd_r) = random_state(model, &mut rng);
        let y = voltage_regressor(model, &mut data, &q, &qd, &qd_r, &qdd_r);
        w.view_mut((s * n, 0), (n, p)).copy_from(y);
    }
    w
}

/// Column priority for regrouping: drive rotor-inertia terms, rotational inertias (tip to
/// base; the diagonal entry about the joint axis' dominant direction first, then the other
/// diagonals, then products of inertia), first moments (tip to base), masses (tip to base),
/// drive damping/back-EMF terms. `with_drives` appends the drive columns of the voltage layout.
pub fn physical_priority(model: &Model, with_drives: bool) -> Vec<usize> {
    use crate::spatial::PARAMS_PER_BODY as P;
    let n = model.nv();
    let layout = crate::regressor::VoltageLayout::new(model);
    let mut order = Vec::new();
    if with_drives {
        order.extend((0..layout.num_groups).map(|g| layout.inertia_column(g)));
    }
    const IXX: usize = 4;
    const IXY: usize = 5;
    const IYY: usize = 6;
    const IXZ: usize = 7;
    const IYZ: usize = 8;
    const IZZ: usize = 9;
    for b in (0..n).rev() {
        let a = model.joint(b).axis.abs();
        let diagonals = if a.z >= a.x && a.z >= a.y {
            [IZZ, IXX, IYY]
        } else if a.y >= a.x {
            [IYY, IXX, IZZ]
        } else {
            [IXX, IYY, IZZ]
        };
        order.extend(diagonals.iter().chain(&[IXY, IXZ, IYZ]).map(|k| P * b + k));
    }
    for b in (0..n).rev() {
        order.extend([1, 2, 3].iter().map(|k| P * b + k));
    }
    for b in (0..n).rev() {
        order.push(P * b);
    }
    if with_drives {
        order.extend((0..layout.num_groups).map(|g| layout.damping_column(g)));
    }
    order
}

fn fmt_coeff(c: f64) -> String {
    if (c - c.round()).abs() < 1e-9 {
        format!("{}", c.round())
    } else {
        format!("{c:.6}")
    }
}
