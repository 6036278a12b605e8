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
                        s.push_str(&format!(" {} {}·{}", if c < 0.0 { "-" } else { "+" }, fmt_coeff(c.abs()), names[dcol]));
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

    /// Base parameters of the classical inertial regressor of `model`.
    pub fn inertial(model: &Model, samples: usize, seed: u64) -> Self {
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
        Self::from_stacked(&w, &inertial_parameter_names(model))
    }

    /// Base parameters of the voltage-level regressor of `model` (which must have drives).
    pub fn voltage(model: &Model, samples: usize, seed: u64) -> Self {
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
        Self::from_stacked(&w, &voltage_parameter_names(model))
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

fn fmt_coeff(c: f64) -> String {
    if (c - c.round()).abs() < 1e-9 {
        format!("{}", c.round())
    } else {
        format!("{c:.6}")
    }
}
