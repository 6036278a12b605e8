//! The adapted columns of the voltage-level regressor Y_v (eq. 51) read straight from the
//! Slotine-Li regressor: the controller needs only `Y_b P̂` (eq. 53) and `Y_bᵀ w` (eq. 63), so
//! the full n × (10n + 2g) Y_v of [`mrimp_dynamics::regressor::voltage_regressor`] — every body
//! column row-scaled by `c_i/κ`, the drive columns filled from q̇_r and q̈_r — is never formed.

// Index loops over slices cut to length n: at the controller's sizes (n of a few joints)
// iterator adaptors cost more than the products.
#![allow(clippy::needless_range_loop)]

use crate::linalg::mat_vec_n;
use crate::sizes::by_size;
use mrimp_dynamics::regressor::{VoltageLayout, PLANAR_PARAMETERS};
use mrimp_dynamics::spatial::PARAMS_PER_BODY;

/// Where one adapted column of Y_v comes from (the layout of
/// [`mrimp_dynamics::regressor::VoltageLayout`]).
#[derive(Clone, Copy, Debug, PartialEq)]
enum Column {
    /// Column c of the loaded Slotine-Li regressor (the full Y_SL, or the visible columns of
    /// a planar model), row i scaled by `c_i/κ`.
    Body(usize),
    /// A body column that a planar model's regressor never fills (exactly zero).
    Zero,
    /// Rotor-inertia parameter of drive group g: q̈_r,i on the rows of the group.
    Inertia(usize),
    /// Damping/back-EMF parameter of drive group g: q̇_r,i on the rows of the group.
    Damping(usize),
}

/// The adapted columns (`BaseParameters::independent`) of Y_v, in order, and this tick's
/// Y_b (n × p) gathered from them.
#[derive(Clone, Debug)]
pub(crate) struct AdaptedColumns {
    /// Joints n: the rows of Y_b.
    n: usize,
    /// Per body column of Y_b: (column k of Y_b, column c of Y_SL); every row i of it is
    /// `c_i/κ · Y_SL[i, c]`.
    body: Vec<(usize, usize)>,
    /// The row scales c_i/κ (n; empty for a model without drives, which has no columns).
    row_scale: Vec<f64>,
    /// Per drive entry on the rows of its group: (index in `y_b`, joint i) for q̈_r,i (rotor
    /// inertia) and q̇_r,i (damping/back-EMF).
    inertia: Vec<(usize, usize)>,
    damping: Vec<(usize, usize)>,
    /// Y_b, column-major: read once per tick ([`AdaptedColumns::load_n`]) for both products.
    /// Entries that no list above names (other groups' rows, a planar model's invisible body
    /// columns) are zero from construction on.
    y_b: Vec<f64>,
}

impl AdaptedColumns {
    /// For the columns `independent` of Y_v of a model with `n` joints and this layout, read
    /// from the full Y_SL (n × 10n) or, with `planar`, from the visible columns of a planar
    /// model (n × 4n, `planar_slotine_li_regressor_from_kinematics`).
    pub(crate) fn new(
        layout: &VoltageLayout,
        independent: &[usize],
        n: usize,
        planar: bool,
    ) -> Self {
        let body_columns = PARAMS_PER_BODY * n;
        let mut columns = Self {
            n,
            body: Vec::new(),
            row_scale: layout.row_scale.clone(),
            inertia: Vec::new(),
            damping: Vec::new(),
            y_b: vec![0.0; n * independent.len()],
        };
        for (k, &c) in independent.iter().enumerate() {
            let kind = if c < body_columns && planar {
                let (b, p) = (c / PARAMS_PER_BODY, c % PARAMS_PER_BODY);
                match PLANAR_PARAMETERS.iter().position(|&v| v == p) {
                    Some(v) => Column::Body(PLANAR_PARAMETERS.len() * b + v),
                    None => Column::Zero,
                }
            } else if c < body_columns {
                Column::Body(c)
            } else if c < body_columns + layout.num_groups {
                Column::Inertia(c - body_columns)
            } else {
                Column::Damping(c - body_columns - layout.num_groups)
            };
            if let Column::Body(src) = kind {
                columns.body.push((k, src));
            }
            for i in 0..n {
                let dst = n * k + i;
                match kind {
                    Column::Inertia(g) if layout.group_of_joint[i] == g => {
                        columns.inertia.push((dst, i))
                    }
                    Column::Damping(g) if layout.group_of_joint[i] == g => {
                        columns.damping.push((dst, i))
                    }
                    _ => {}
                }
            }
        }
        columns
    }

    /// [`AdaptedColumns::load_n`] at the run-time joint count (the tests' reference path).
    #[cfg(test)]
    pub(crate) fn load(&mut self, y_sl: &[f64], qd_r: &[f64], qdd_r: &[f64]) {
        self.load_n::<0>(y_sl, qd_r, qdd_r)
    }

    /// Gathers Y_b from the Slotine-Li regressor `y_sl` (column-major, n rows; the layout
    /// given to [`AdaptedColumns::new`]) and q̇_r, q̈_r: body column c row i is
    /// `c_i/κ · Y_SL[i, c]`, the same product that `voltage_regressor` forms; a drive column is
    /// q̈_r,i (rotor inertia) or q̇_r,i (damping/back-EMF) on the rows of its group, else 0.
    /// (A body column is copied whole; the drive columns' two or three entries from flat
    /// lists: at the controller's sizes a loop per drive column cost more in setup.)
    ///
    /// `N`: the joint count the caller fixed once per tick. N = n > 0 gathers with the
    /// fixed-size loops inlined, N = 0 dispatches on n at run time; the same numbers either way.
    #[inline(always)]
    pub(crate) fn load_n<const N: usize>(&mut self, y_sl: &[f64], qd_r: &[f64], qdd_r: &[f64]) {
        let (n, body, scale) = (self.n, &self.body, &self.row_scale);
        if N == 0 {
            by_size!(n, load_body_sized(n, body, scale, y_sl, &mut self.y_b));
        } else {
            debug_assert_eq!(n, N);
            load_body_sized::<N>(N, body, scale, y_sl, &mut self.y_b);
        }
        let y_b = &mut self.y_b;
        for &(dst, i) in &self.inertia {
            y_b[dst] = qdd_r[i];
        }
        for &(dst, i) in &self.damping {
            y_b[dst] = qd_r[i];
        }
    }

    /// [`AdaptedColumns::times_n`] at the run-time joint count (the tests' reference path).
    #[cfg(test)]
    pub(crate) fn times(&self, p: &[f64], out: &mut [f64]) {
        self.times_n::<0>(p, out)
    }

    /// `out = Y_b p` (n), with Y_b of the last [`AdaptedColumns::load_n`], at a joint count N
    /// fixed by the caller (0: run time).
    #[inline(always)]
    pub(crate) fn times_n<const N: usize>(&self, p: &[f64], out: &mut [f64]) {
        mat_vec_n::<N>(&self.y_b, out.len(), p, out)
    }

    /// Y_b of the last [`AdaptedColumns::load_n`]: n × p, column-major.
    #[inline(always)]
    pub(crate) fn columns(&self) -> &[f64] {
        &self.y_b
    }

    /// `out = Y_bᵀ w` (one entry per adapted parameter), with Y_b of the last
    /// [`AdaptedColumns::load_n`]: the tests' reference for the controller's adaptation step,
    /// which forms each entry in place from [`AdaptedColumns::columns`].
    #[cfg(test)]
    pub(crate) fn transpose_times(&self, w: &[f64], out: &mut [f64]) {
        crate::linalg::mat_tr_vec(&self.y_b, w.len(), w, out)
    }
}

/// The body columns of [`AdaptedColumns::load_n`] for n = N (N > 0) or the run-time n (N = 0):
/// `y_b[:, k] = row_scale ⊙ y_sl[:, c]` for every (k, c) of `body`.
#[inline(always)]
fn load_body_sized<const N: usize>(
    n: usize,
    body: &[(usize, usize)],
    row_scale: &[f64],
    y_sl: &[f64],
    y_b: &mut [f64],
) {
    if body.is_empty() {
        return;
    }
    let n = if N == 0 { n } else { N };
    let scale = &row_scale[..n];
    for &(k, c) in body {
        let dst = &mut y_b[n * k..n * k + n];
        let src = &y_sl[n * c..n * c + n];
        for i in 0..n {
            dst[i] = scale[i] * src[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mrimp_dynamics::base_parameters::BaseParameters;
    use mrimp_dynamics::random::{random_model, random_state, rng, RandomModelSpec};
    use mrimp_dynamics::regressor::{slotine_li_regressor, voltage_parameters, voltage_regressor};
    use mrimp_dynamics::Data;
    use nalgebra::DMatrix;

    /// Against the reduced copy of the full Y_v (`voltage_regressor` + `reduce_into`) and its
    /// dense products, on random chains and trees with shared and distinct drives.
    #[test]
    fn adapted_columns_match_the_reduced_voltage_regressor() {
        for seed in 0..12u64 {
            let spec = RandomModelSpec {
                distinct_drives: seed % 2 == 1,
                branching: if seed % 3 == 0 { 0.3 } else { 0.0 },
                ..RandomModelSpec::chain(1 + (seed as usize) % 7)
            };
            let model = random_model(spec, seed);
            let n = model.nv();
            let base = BaseParameters::voltage_regrouped(&model, 30, seed)
                .retain_nonzero(&voltage_parameters(&model), 1e-12);
            let mut data = Data::new(&model);
            let mut cols = AdaptedColumns::new(&data.voltage_layout, &base.independent, n, false);
            let mut r = rng(100 + seed);
            for _ in 0..10 {
                let (q, qd, _) = random_state(&model, &mut r);
                let (_, qd_r, qdd_r) = random_state(&model, &mut r);
                let (w, p, _) = random_state(&model, &mut r);
                let p: Vec<f64> = (0..base.rank()).map(|k| p[k % n] + k as f64).collect();
                voltage_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r);
                let mut reduced = DMatrix::zeros(n, base.rank());
                base.reduce_into(&data.voltage_regressor, &mut reduced);
                let yp_ref = &reduced * nalgebra::DVector::from_column_slice(&p);
                let ytw_ref = reduced.transpose() * nalgebra::DVector::from_column_slice(&w);
                slotine_li_regressor(&model, &mut data, &q, &qd, &qd_r, &qdd_r);
                let y_sl = data.regressor.as_slice();
                cols.load(y_sl, &qd_r, &qdd_r);
                let mut yp = vec![0.0; n];
                cols.times(&p, &mut yp);
                let mut ytw = vec![0.0; base.rank()];
                cols.transpose_times(&w, &mut ytw);
                let scale = reduced.amax().max(1.0) * (p.len() as f64 + 10.0);
                for i in 0..n {
                    assert!((yp[i] - yp_ref[i]).abs() <= 1e-13 * scale, "seed {seed}");
                }
                for k in 0..base.rank() {
                    assert!((ytw[k] - ytw_ref[k]).abs() <= 1e-13 * scale, "seed {seed}");
                }
            }
        }
    }

    /// The planar gather (visible columns of a planar model, on the kinematics the controller's
    /// J̇ call leaves) against the reduced full Y_v of the same model with every fast path off,
    /// on random planar chains and trees.
    #[test]
    fn planar_columns_match_the_general_reduced_voltage_regressor() {
        use mrimp_dynamics::jacobian::frame_jacobian_time_derivative;
        use mrimp_dynamics::random::random_planar_model;
        use mrimp_dynamics::regressor::planar_slotine_li_regressor_from_kinematics;
        let mut checked = 0;
        for seed in 0..12u64 {
            let n = 1 + (seed as usize) % 6;
            let model = random_planar_model(n, if seed % 3 == 0 { 0.4 } else { 0.0 }, 40 + seed);
            let general = model.clone().without_fast_paths();
            assert!(model.is_planar() && !general.is_planar());
            let base = BaseParameters::voltage_regrouped(&model, 30, seed)
                .retain_nonzero(&voltage_parameters(&model), 1e-12);
            let (mut data, mut dg) = (Data::new(&model), Data::new(&general));
            let mut cols = AdaptedColumns::new(&data.voltage_layout, &base.independent, n, true);
            let mut r = rng(200 + seed);
            for _ in 0..10 {
                let (q, qd, _) = random_state(&model, &mut r);
                let (_, qd_r, qdd_r) = random_state(&model, &mut r);
                let (w, p, _) = random_state(&model, &mut r);
                let p: Vec<f64> = (0..base.rank()).map(|k| p[k % n] + k as f64).collect();
                voltage_regressor(&general, &mut dg, &q, &qd, &qd_r, &qdd_r);
                let mut reduced = DMatrix::zeros(n, base.rank());
                base.reduce_into(&dg.voltage_regressor, &mut reduced);
                let yp_ref = &reduced * nalgebra::DVector::from_column_slice(&p);
                let ytw_ref = reduced.transpose() * nalgebra::DVector::from_column_slice(&w);
                frame_jacobian_time_derivative(&model, &mut data, &q, &qd, 0);
                let y = planar_slotine_li_regressor_from_kinematics(
                    &model, &mut data, &qd, &qd_r, &qdd_r,
                )
                .expect("planar");
                cols.load(y.as_slice(), &qd_r, &qdd_r);
                let mut yp = vec![0.0; n];
                cols.times(&p, &mut yp);
                let mut ytw = vec![0.0; base.rank()];
                cols.transpose_times(&w, &mut ytw);
                let scale = reduced.amax().max(1.0) * (p.len() as f64 + 10.0);
                for i in 0..n {
                    assert!((yp[i] - yp_ref[i]).abs() <= 1e-12 * scale, "seed {seed}");
                }
                for k in 0..base.rank() {
                    assert!((ytw[k] - ytw_ref[k]).abs() <= 1e-12 * scale, "seed {seed}");
                    checked += 1;
                }
            }
        }
        assert!(checked > 200, "{checked}");
    }
}
