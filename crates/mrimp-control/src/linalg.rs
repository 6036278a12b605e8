//! Small allocation-free dense solvers for the controller's m×m systems.

// Index loops over slices cut to their m×m / m×n extent, as the equations are written; at
// the controller's sizes they compile to less than iterator chains.
#![allow(clippy::needless_range_loop)]

use crate::sizes::by_size;
use nalgebra::{DMatrix, DVector};

/// Solves `A x = b` in place for symmetric positive definite `A` (m×m) by Cholesky; `A` is
/// overwritten by its factor and `b` by x. Returns false when A is not positive definite
/// (a singular Jacobian without damping).
pub fn solve_spd_in_place(a: &mut DMatrix<f64>, b: &mut DVector<f64>) -> bool {
    let m = a.nrows();
    for j in 0..m {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return false;
        }
        let l = d.sqrt();
        a[(j, j)] = l;
        for i in j + 1..m {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / l;
        }
    }
    for i in 0..m {
        let mut s = b[i];
        for k in 0..i {
            s -= a[(i, k)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    for i in (0..m).rev() {
        let mut s = b[i];
        for k in i + 1..m {
            s -= a[(k, i)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    true
}

/// Damped right inverse: `out = Jᵀ (J Jᵀ + λ² 1)⁻¹ rhs` for J (m×n), m ≤ n; for λ = 0 and a
/// square non-singular J this is J⁻¹ rhs. `jjt` (m×m) and `y` (m) are scratch.
pub fn damped_right_inverse_apply(
    j: &DMatrix<f64>,
    rhs: &DVector<f64>,
    lambda: f64,
    jjt: &mut DMatrix<f64>,
    y: &mut DVector<f64>,
    out: &mut DVector<f64>,
) -> bool {
    let (m, n) = j.shape();
    for r in 0..m {
        for c in 0..m {
            let mut s = 0.0;
            for k in 0..n {
                s += j[(r, k)] * j[(c, k)];
            }
            jjt[(r, c)] = s + if r == c { lambda * lambda } else { 0.0 };
        }
    }
    y.copy_from(rhs);
    if !solve_spd_in_place(jjt, y) {
        return false;
    }
    j.tr_mul_to(y, out);
    true
}

/// Yoshikawa's manipulability w = √det(J Jᵀ) of J (m×n, m ≤ n), by Cholesky of J Jᵀ into the
/// scratch `jjt` (m×m); 0 when J Jᵀ is singular to rounding.
pub fn manipulability(j: &DMatrix<f64>, jjt: &mut DMatrix<f64>) -> f64 {
    let (m, n) = j.shape();
    for r in 0..m {
        for c in 0..=r {
            let mut s = 0.0;
            for k in 0..n {
                s += j[(r, k)] * j[(c, k)];
            }
            jjt[(r, c)] = s;
        }
    }
    let mut w = 1.0;
    for c in 0..m {
        let mut d = jjt[(c, c)];
        for k in 0..c {
            d -= jjt[(c, k)] * jjt[(c, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return 0.0;
        }
        let l = d.sqrt();
        w *= l;
        jjt[(c, c)] = l;
        for r in c + 1..m {
            let mut s = jjt[(r, c)];
            for k in 0..c {
                s -= jjt[(r, k)] * jjt[(c, k)];
            }
            jjt[(r, c)] = s / l;
        }
    }
    w
}

/// Lower triangle of `J Jᵀ` for J (m×n, column-major slice), into `out` (m×m): entry (r, c)
/// the sum of `J[r, k] J[c, k]` over the columns k in order, from 0.
#[inline]
fn gram_lower(j: &[f64], m: usize, out: &mut [f64]) {
    by_size!(m, gram_lower_sized(j, m, out))
}

/// [`gram_lower`] for m = M (M > 0) or the run-time m (M = 0).
#[inline(always)]
fn gram_lower_sized<const M: usize>(j: &[f64], m: usize, out: &mut [f64]) {
    let m = if M == 0 { m } else { M };
    let n = j.len() / m;
    let j = &j[..m * n];
    let out = &mut out[..m * m];
    if M == 0 {
        for c in 0..m {
            for r in c..m {
                let mut s = 0.0;
                for col in j.chunks_exact(m) {
                    s += col[r] * col[c];
                }
                out[r + c * m] = s;
            }
        }
        return;
    }
    // one pass over J's columns with the triangle's sums in place (the same order per entry
    // as entry by entry): J is read once, not once per entry
    let mut acc = [[0.0; M]; M];
    for col in j.chunks_exact(M) {
        for c in 0..M {
            for r in c..M {
                acc[c][r] += col[r] * col[c];
            }
        }
    }
    for c in 0..M {
        out[c * M + c..(c + 1) * M].copy_from_slice(&acc[c][c..]);
    }
}

/// Lower triangle of `G + λ² 1` for the lower triangle of G (m×m, column-major), into `out`:
/// `G + 0` off the diagonal, so that λ = 0 gives the same numbers as the damped case's
/// formula.
#[inline]
fn add_damping(gram: &[f64], m: usize, lambda: f64, out: &mut [f64]) {
    by_size!(m, add_damping_sized(gram, m, lambda, out))
}

/// [`add_damping`] for m = M (M > 0) or the run-time m (M = 0).
#[inline(always)]
fn add_damping_sized<const M: usize>(gram: &[f64], m: usize, lambda: f64, out: &mut [f64]) {
    let m = if M == 0 { m } else { M };
    let (gram, out) = (&gram[..m * m], &mut out[..m * m]);
    for c in 0..m {
        for r in c..m {
            out[r + c * m] = gram[r + c * m] + if r == c { lambda * lambda } else { 0.0 };
        }
    }
}

/// In-place Cholesky of the lower triangle of `a` (m×m, column-major). Returns (whether every
/// pivot was positive and finite, the product of the pivots' square roots — 0 as soon as a
/// pivot is not positive).
///
/// For m = 2 (the planar arm's x–y task) the "factor" is the matrix itself with 1/det in the
/// upper triangle's free entry `a[2]`, and [`solve_factor_sized`] applies the explicit
/// inverse: the tick's q̇_r and q̈_r then wait for one division each instead of four, and the
/// factorisation for one division instead of two square roots and a division (the wall run's
/// CPU time 73.6 → 71.8 ms, `docs/benchmarks.md`). Cramer's rule is forward stable for 2 × 2
/// systems (Higham, Accuracy and Stability of Numerical Algorithms, §1.10.1); a₀₀ > 0 with
/// det > 0 is positive definiteness of a symmetric 2 × 2 matrix, and w = √det.
#[inline]
fn cholesky_lower(a: &mut [f64], m: usize) -> (bool, f64) {
    by_size!(m, cholesky_lower_sized(a, m))
}

/// [`cholesky_lower`] for m = M (M > 0) or the run-time m (M = 0).
#[inline(always)]
fn cholesky_lower_sized<const M: usize>(a: &mut [f64], m: usize) -> (bool, f64) {
    let m = if M == 0 { m } else { M };
    let a = &mut a[..m * m];
    if m == 2 {
        let (g00, g10, g11) = (a[0], a[1], a[3]);
        let det = g00 * g11 - g10 * g10;
        if !(g00 > 0.0 && det > 0.0) {
            return (false, 0.0);
        }
        a[2] = 1.0 / det;
        return (g00.is_finite() && det.is_finite(), det.sqrt());
    }
    let mut ok = true;
    let mut w = 1.0;
    for c in 0..m {
        let mut d = a[c + c * m];
        for k in 0..c {
            d -= a[c + k * m] * a[c + k * m];
        }
        if d.is_nan() || d <= 0.0 {
            return (false, 0.0);
        }
        ok &= d.is_finite();
        let l = d.sqrt();
        w *= l;
        a[c + c * m] = l;
        for r in c + 1..m {
            let mut s = a[r + c * m];
            for k in 0..c {
                s -= a[r + k * m] * a[c + k * m];
            }
            a[r + c * m] = s / l;
        }
    }
    (ok, w)
}

/// `out = Jᵀ (L Lᵀ)⁻¹ rhs` for the factor of [`cholesky_lower`] in `a` (m×m, column-major;
/// for m = 2 the explicit inverse), J (m×n, column-major); `y` (m) is scratch.
#[inline]
fn apply_factor(a: &[f64], j: &[f64], m: usize, rhs: &[f64], y: &mut [f64], out: &mut [f64]) {
    by_size!(m, apply_factor_sized(a, j, m, rhs, y, out))
}

/// [`apply_factor`] for m = M (M > 0) or the run-time m (M = 0).
#[inline(always)]
fn apply_factor_sized<const M: usize>(
    a: &[f64],
    j: &[f64],
    m: usize,
    rhs: &[f64],
    y: &mut [f64],
    out: &mut [f64],
) {
    let m = if M == 0 { m } else { M };
    let n = j.len() / m;
    solve_factor_sized::<M>(a, m, rhs, y);
    let y = &y[..m];
    for (o, col) in out[..n].iter_mut().zip(j[..m * n].chunks_exact(m)) {
        let mut s = 0.0;
        for r in 0..m {
            s += col[r] * y[r];
        }
        *o = s;
    }
}

/// [`apply_factor`] for a square J (M × M, M > 0): the same solves and sums, the loop over
/// J's columns at the fixed count M as well, and y = (J Jᵀ)⁻¹ rhs in a local array (registers)
/// rather than the factor's buffer, stored and read back.
#[inline(always)]
fn apply_factor_square<const M: usize>(a: &[f64], j: &[f64], rhs: &[f64], out: &mut [f64]) {
    let mut y = [0.0; M];
    solve_factor_sized::<M>(a, M, rhs, &mut y);
    let (j, out) = (&j[..M * M], &mut out[..M]);
    for c in 0..M {
        let mut s = 0.0;
        for r in 0..M {
            s += j[r + c * M] * y[r];
        }
        out[c] = s;
    }
}

/// `y = (L Lᵀ)⁻¹ rhs` for the Cholesky factor L in the lower triangle of `a` (m×m,
/// column-major), m = M (M > 0) or the run-time m (M = 0); for m = 2 the explicit inverse of
/// the matrix [`cholesky_lower_sized`] left with 1/det in `a[2]`.
#[inline(always)]
fn solve_factor_sized<const M: usize>(a: &[f64], m: usize, rhs: &[f64], y: &mut [f64]) {
    let m = if M == 0 { m } else { M };
    let a = &a[..m * m];
    let y = &mut y[..m];
    let rhs = &rhs[..m];
    if m == 2 {
        let (r0, r1) = (rhs[0], rhs[1]);
        y[0] = (a[3] * r0 - a[1] * r1) * a[2];
        y[1] = (a[0] * r1 - a[1] * r0) * a[2];
        return;
    }
    for i in 0..m {
        let mut s = rhs[i];
        for k in 0..i {
            s -= a[i + k * m] * y[k];
        }
        y[i] = s / a[i + i * m];
    }
    for i in (0..m).rev() {
        let mut s = y[i];
        for k in i + 1..m {
            s -= a[k + i * m] * y[k];
        }
        y[i] = s / a[i + i * m];
    }
}

/// `out = A x` for A (`rows` × x.len(), column-major slice `a`); out has `rows` entries, each
/// the sum over the columns in order, from 0.
#[inline]
pub fn mat_vec(a: &[f64], rows: usize, x: &[f64], out: &mut [f64]) {
    by_size!(rows, mat_vec_sized(a, rows, x, out))
}

/// [`mat_vec`] at a size the caller fixed once per tick: for R > 0 the fixed-size loop, inlined
/// into the caller without [`mat_vec`]'s dispatch and call; for R = 0 [`mat_vec`] itself. The
/// same numbers either way (`tests::fixed_sizes_are_the_general_path`).
#[inline(always)]
pub(crate) fn mat_vec_n<const R: usize>(a: &[f64], rows: usize, x: &[f64], out: &mut [f64]) {
    if R == 0 {
        mat_vec(a, rows, x, out)
    } else {
        debug_assert_eq!(rows, R);
        mat_vec_sized::<R>(a, R, x, out)
    }
}

/// [`mat_vec`] for a square A (N × N) at a size the caller fixed once per tick: for N > 0 both
/// loops at the fixed count (the column loop too, unlike [`mat_vec_n`]); for N = 0 [`mat_vec`]
/// itself. The same sums in the same order either way
/// (`tests::square_products_are_the_general_path`).
#[inline(always)]
pub(crate) fn square_mat_vec_n<const N: usize>(a: &[f64], rows: usize, x: &[f64], out: &mut [f64]) {
    if N == 0 {
        return mat_vec(a, rows, x, out);
    }
    debug_assert!(rows == N && x.len() == N);
    let (a, x, out) = (&a[..N * N], &x[..N], &mut out[..N]);
    let mut acc = [0.0; N];
    for c in 0..N {
        for r in 0..N {
            acc[r] += a[r + c * N] * x[c];
        }
    }
    out.copy_from_slice(&acc);
}

/// [`mat_tr_vec`] for a square A (N × N), as [`square_mat_vec_n`].
#[inline(always)]
pub(crate) fn square_mat_tr_vec_n<const N: usize>(
    a: &[f64],
    rows: usize,
    x: &[f64],
    out: &mut [f64],
) {
    if N == 0 {
        return mat_tr_vec(a, rows, x, out);
    }
    debug_assert!(rows == N && out.len() == N);
    let (a, x, out) = (&a[..N * N], &x[..N], &mut out[..N]);
    for c in 0..N {
        let mut s = 0.0;
        for r in 0..N {
            s += a[r + c * N] * x[r];
        }
        out[c] = s;
    }
}

/// [`mat_vec`] for rows = R (R > 0) or the run-time rows (R = 0).
#[inline(always)]
fn mat_vec_sized<const R: usize>(a: &[f64], rows: usize, x: &[f64], out: &mut [f64]) {
    let rows = if R == 0 { rows } else { R };
    let out = &mut out[..rows];
    let a = &a[..rows * x.len()];
    if R == 0 {
        out.fill(0.0);
        if rows == 0 {
            return;
        }
        for (col, &xc) in a.chunks_exact(rows).zip(x) {
            for r in 0..rows {
                out[r] += col[r] * xc;
            }
        }
        return;
    }
    // R sums in registers, a column at a time (the same order as row by row)
    let mut acc = [0.0; R];
    for (col, &xc) in a.chunks_exact(R).zip(x) {
        for r in 0..R {
            acc[r] += col[r] * xc;
        }
    }
    out.copy_from_slice(&acc[..rows]);
}

/// `out = Aᵀ x` for A (`rows` × out.len(), column-major slice `a`), x of `rows` entries: out_c
/// is column c's dot product with x, summed over the rows in order, from 0.
#[inline]
pub fn mat_tr_vec(a: &[f64], rows: usize, x: &[f64], out: &mut [f64]) {
    by_size!(rows, mat_tr_vec_sized(a, rows, x, out))
}

/// [`mat_tr_vec`] for rows = R (R > 0) or the run-time rows (R = 0).
#[inline(always)]
fn mat_tr_vec_sized<const R: usize>(a: &[f64], rows: usize, x: &[f64], out: &mut [f64]) {
    let rows = if R == 0 { rows } else { R };
    let x = &x[..rows];
    let a = &a[..rows * out.len()];
    if rows == 0 {
        out.fill(0.0);
        return;
    }
    for (col, o) in a.chunks_exact(rows).zip(out.iter_mut()) {
        let col = &col[..rows];
        let mut s = 0.0;
        for r in 0..rows {
            s += col[r] * x[r];
        }
        *o = s;
    }
}

/// One tick's factorisation of the task Jacobian's Gram matrix, shared by the manipulability
/// and every damped inverse of the tick (q̇_r, q̈_r and the null-space terms all use the same
/// `J Jᵀ + λ²`): [`manipulability`] and [`damped_right_inverse_apply`] without re-forming or
/// re-factoring it per call.
#[derive(Clone, Debug)]
pub struct GramFactor {
    m: usize,
    /// J Jᵀ (lower triangle) of the last [`GramFactor::factor_plain`].
    gram: Vec<f64>,
    /// Factor of J Jᵀ from [`cholesky_lower`]: the Cholesky factor in the lower triangle, or
    /// for m = 2 the matrix with 1/det in `[2]`.
    plain: Vec<f64>,
    /// The same factor of J Jᵀ + λ², when λ > 0.
    damped: Vec<f64>,
    damped_in_use: bool,
    ok: bool,
    y: Vec<f64>,
}

impl GramFactor {
    /// Buffers for m task rows.
    pub fn new(m: usize) -> Self {
        Self {
            m,
            gram: vec![0.0; m * m],
            plain: vec![0.0; m * m],
            damped: vec![0.0; m * m],
            damped_in_use: false,
            ok: false,
            y: vec![0.0; m],
        }
    }

    /// Factors `J Jᵀ` and returns Yoshikawa's w = √det(J Jᵀ) (0 when singular to rounding),
    /// as [`manipulability`] does.
    pub fn factor_plain(&mut self, j: &DMatrix<f64>) -> f64 {
        self.factor_plain_n::<0>(j)
    }

    /// [`GramFactor::factor_plain`] at a size the caller fixed once per tick: M > 0 (a square
    /// J, M × M) runs the fixed-size sums and factorisation inlined, M = 0 dispatches on m at
    /// run time; the same numbers either way.
    #[inline(always)]
    pub(crate) fn factor_plain_n<const M: usize>(&mut self, j: &DMatrix<f64>) -> f64 {
        let m = if M == 0 { j.nrows() } else { M };
        debug_assert_eq!(j.nrows(), m);
        debug_assert_eq!(m, self.m);
        if M == 0 {
            gram_lower(j.as_slice(), m, &mut self.gram);
        } else {
            // J is M × M here: cut to that length, its column count is the constant M and the
            // pass over the columns unrolls (at J's run-time length it stayed a loop)
            debug_assert_eq!(j.ncols(), M);
            gram_lower_sized::<M>(&j.as_slice()[..M * M], M, &mut self.gram);
        }
        // `add_damping(gram, m, 0.0, plain)` is a copy: every entry of J Jᵀ is a sum started
        // from +0.0, so never −0.0, and x + 0.0 = x for every other x (NaN and ±∞ included)
        let (ok, w) = if M == 0 {
            self.plain.copy_from_slice(&self.gram);
            cholesky_lower(&mut self.plain, m)
        } else {
            self.plain[..M * M].copy_from_slice(&self.gram[..M * M]);
            cholesky_lower_sized::<M>(&mut self.plain, M)
        };
        self.ok = ok;
        self.damped_in_use = false;
        w
    }

    /// Chooses the damping λ of this tick's inverses: for λ = 0 the factor of
    /// [`GramFactor::factor_plain`] is reused, otherwise `J Jᵀ + λ²` is factored, J Jᵀ that of
    /// the last [`GramFactor::factor_plain`] (J is not read again). Returns false when the
    /// matrix to invert is not positive definite.
    #[inline]
    pub fn set_damping(&mut self, lambda: f64) -> bool {
        if lambda == 0.0 {
            self.damped_in_use = false;
            return self.ok;
        }
        self.factor_damped(lambda)
    }

    /// [`GramFactor::set_damping`] for λ ≠ 0 (a call of its own: the undamped case, the
    /// common one, is a flag and no call).
    #[inline(never)]
    fn factor_damped(&mut self, lambda: f64) -> bool {
        let m = self.m;
        add_damping(&self.gram, m, lambda, &mut self.damped);
        let (ok, _) = cholesky_lower(&mut self.damped, m);
        self.damped_in_use = true;
        self.ok = ok;
        ok
    }

    /// `out = Jᵀ (J Jᵀ + λ² 1)⁻¹ rhs` with the factor of [`GramFactor::set_damping`] (which must
    /// have returned true).
    pub fn apply(&mut self, j: &DMatrix<f64>, rhs: &[f64], out: &mut [f64]) {
        self.apply_n::<0>(j, rhs, out)
    }

    /// [`GramFactor::apply`] at a size the caller fixed once per tick: for M > 0 a square J
    /// (M × M) with every loop at the fixed size, for M = 0 the run-time sizes; the same numbers
    /// either way.
    #[inline(always)]
    pub(crate) fn apply_n<const M: usize>(
        &mut self,
        j: &DMatrix<f64>,
        rhs: &[f64],
        out: &mut [f64],
    ) {
        let a = if self.damped_in_use {
            &self.damped
        } else {
            &self.plain
        };
        if M == 0 {
            apply_factor(a, j.as_slice(), j.nrows(), rhs, &mut self.y, out);
        } else {
            debug_assert!(j.nrows() == M && j.ncols() == M);
            apply_factor_square::<M>(a, j.as_slice(), rhs, out);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fixed-size products and Gram sums give the run-time size's numbers bit for bit,
    /// for every size the dispatch fixes and one beyond.
    #[test]
    fn fixed_sizes_are_the_general_path() {
        let mut next = crate::sizes::tests::uniform(0x9e37_79b9_7f4a_7c15u64);
        for rows in 1..=8 {
            for cols in 1..=9 {
                let a: Vec<f64> = (0..rows * cols).map(|_| next()).collect();
                let x: Vec<f64> = (0..cols).map(|_| next()).collect();
                let y: Vec<f64> = (0..rows).map(|_| next()).collect();
                let (mut fast, mut general) = (vec![0.0; rows], vec![0.0; rows]);
                mat_vec(&a, rows, &x, &mut fast);
                mat_vec_sized::<0>(&a, rows, &x, &mut general);
                assert_eq!(fast, general, "A x, {rows} × {cols}");
                let (mut fast, mut general) = (vec![0.0; cols], vec![0.0; cols]);
                mat_tr_vec(&a, rows, &y, &mut fast);
                mat_tr_vec_sized::<0>(&a, rows, &y, &mut general);
                assert_eq!(fast, general, "Aᵀ y, {rows} × {cols}");
                let (mut fast, mut general) = (vec![0.0; rows * rows], vec![0.0; rows * rows]);
                gram_lower(&a, rows, &mut fast);
                gram_lower_sized::<0>(&a, rows, &mut general);
                assert_eq!(fast, general, "J Jᵀ, {rows} × {cols}");
                let lambda = 0.1 * next();
                let (mut damped, mut general_damped) = (fast.clone(), general.clone());
                add_damping(&fast, rows, lambda, &mut damped);
                add_damping_sized::<0>(&general, rows, lambda, &mut general_damped);
                assert_eq!(damped, general_damped, "J Jᵀ + λ², {rows} × {cols}");
            }
        }
    }

    /// The products, the Gram sums and the damped right inverse against nalgebra's own
    /// (an independent implementation; the bit-for-bit tests above compare sizes of ours
    /// only): every entry within 8 ulp of the sum of its terms' magnitudes, and the inverse
    /// through the residual (J Jᵀ + λ²) y = rhs with y = (J Jᵀ + λ²)⁻¹ rhs read from
    /// nalgebra's Cholesky.
    #[test]
    fn products_and_inverse_match_nalgebra() {
        let mut next = crate::sizes::tests::uniform(0x5bd1_e995_1234_5678u64);
        let close = |a: f64, b: f64, scale: f64, what: &str| {
            assert!(
                (a - b).abs() <= 8.0 * f64::EPSILON * scale,
                "{what}: {a} vs {b} (scale {scale})"
            );
        };
        for rows in 1..=8 {
            for cols in rows..=9 {
                let a = DMatrix::from_fn(rows, cols, |_, _| next());
                let x = DVector::from_fn(cols, |_, _| next());
                let y = DVector::from_fn(rows, |_, _| next());
                let abs = a.abs();
                let mut out = vec![0.0; rows];
                mat_vec(a.as_slice(), rows, x.as_slice(), &mut out);
                let (reference, scale) = (&a * &x, &abs * x.abs());
                for r in 0..rows {
                    close(out[r], reference[r], scale[r], "A x");
                }
                let mut out = vec![0.0; cols];
                mat_tr_vec(a.as_slice(), rows, y.as_slice(), &mut out);
                let (reference, scale) = (a.tr_mul(&y), abs.tr_mul(&y.abs()));
                for c in 0..cols {
                    close(out[c], reference[c], scale[c], "Aᵀ y");
                }
                let mut gram = vec![0.0; rows * rows];
                gram_lower(a.as_slice(), rows, &mut gram);
                let (reference, scale) = (&a * a.transpose(), &abs * abs.transpose());
                for c in 0..rows {
                    for r in c..rows {
                        close(gram[r + c * rows], reference[(r, c)], scale[(r, c)], "J Jᵀ");
                    }
                }
                let lambda = 0.1 + 0.05 * next();
                let damped = &reference + DMatrix::identity(rows, rows) * (lambda * lambda);
                let Some(cholesky) = damped.clone().cholesky() else {
                    panic!("J Jᵀ + λ² is positive definite");
                };
                let rhs = DVector::from_fn(rows, |_, _| next());
                let mut factor = GramFactor::new(rows);
                factor.factor_plain(&a);
                assert!(factor.set_damping(lambda));
                let mut out = vec![0.0; cols];
                factor.apply(&a, rhs.as_slice(), &mut out);
                // out = Jᵀ y: y from nalgebra, compared through Jᵀ with the condition number
                // of the damped matrix as the error's scale
                let y_ref = cholesky.solve(&rhs);
                let reference = a.tr_mul(&y_ref);
                let eigen = damped.symmetric_eigenvalues();
                let condition = eigen.max() / eigen.min();
                let scale = abs.tr_mul(&y_ref.abs());
                for c in 0..cols {
                    close(
                        out[c],
                        reference[c],
                        condition * scale[c].max(1e-300) * 16.0,
                        "J⁺ rhs",
                    );
                }
            }
        }
    }

    /// The square fixed-size products and the square inverse give the run-time sizes' numbers
    /// bit for bit, for every size the tick fixes (1–7).
    #[test]
    fn square_products_are_the_general_path() {
        let mut next = crate::sizes::tests::uniform(0x0123_4567_89ab_cdefu64);
        fn check<const N: usize>(next: &mut impl FnMut() -> f64) {
            for trial in 0..20 {
                let a: Vec<f64> = (0..N * N).map(|_| next()).collect();
                let x: Vec<f64> = (0..N).map(|_| next()).collect();
                let (mut fast, mut general) = (vec![0.0; N], vec![0.0; N]);
                square_mat_vec_n::<N>(&a, N, &x, &mut fast);
                mat_vec_sized::<0>(&a, N, &x, &mut general);
                assert_eq!(fast, general, "A x, N = {N}");
                square_mat_tr_vec_n::<N>(&a, N, &x, &mut fast);
                mat_tr_vec_sized::<0>(&a, N, &x, &mut general);
                assert_eq!(fast, general, "Aᵀ x, N = {N}");
                let j = DMatrix::from_column_slice(N, N, &a);
                let (mut f_fast, mut f_general) = (GramFactor::new(N), GramFactor::new(N));
                let w = f_fast.factor_plain_n::<N>(&j);
                assert_eq!(
                    w.to_bits(),
                    f_general.factor_plain(&j).to_bits(),
                    "w, N = {N}"
                );
                let lambda = if trial % 2 == 0 {
                    0.0
                } else {
                    0.1 * next().abs()
                };
                let ok = f_fast.set_damping(lambda);
                assert_eq!(ok, f_general.set_damping(lambda));
                if !ok {
                    continue;
                }
                f_fast.apply_n::<N>(&j, &x, &mut fast);
                f_general.apply(&j, &x, &mut general);
                assert_eq!(fast, general, "Jᵀ (J Jᵀ + λ²)⁻¹ x, N = {N}");
            }
        }
        check::<1>(&mut next);
        check::<2>(&mut next);
        check::<3>(&mut next);
        check::<4>(&mut next);
        check::<5>(&mut next);
        check::<6>(&mut next);
        check::<7>(&mut next);
    }

    #[test]
    fn right_inverse_of_a_square_matrix_is_the_inverse() {
        let j = DMatrix::from_row_slice(2, 2, &[0.3, -1.2, 0.8, 0.5]);
        let rhs = DVector::from_vec(vec![0.7, -0.1]);
        let (mut jjt, mut y, mut out) =
            (DMatrix::zeros(2, 2), DVector::zeros(2), DVector::zeros(2));
        assert!(damped_right_inverse_apply(
            &j, &rhs, 0.0, &mut jjt, &mut y, &mut out
        ));
        let back = &j * &out;
        assert!((back - rhs).amax() < 1e-14);
    }

    #[test]
    fn singular_without_damping_is_reported() {
        let j = DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 2.0, 4.0]);
        let rhs = DVector::from_vec(vec![1.0, 0.0]);
        let (mut jjt, mut y, mut out) =
            (DMatrix::zeros(2, 2), DVector::zeros(2), DVector::zeros(2));
        assert!(!damped_right_inverse_apply(
            &j, &rhs, 0.0, &mut jjt, &mut y, &mut out
        ));
        assert!(damped_right_inverse_apply(
            &j, &rhs, 0.1, &mut jjt, &mut y, &mut out
        ));
        assert!(out.iter().all(|x| x.is_finite()));
    }

    #[test]
    fn manipulability_is_the_product_of_singular_values() {
        // J = U diag(3, 0.5) Vᵀ restricted: rows scaled and rotated keep √det(JJᵀ) = σ₁σ₂
        let (c, s) = (0.6f64, 0.8f64);
        let j = DMatrix::from_row_slice(2, 3, &[3.0 * c, 3.0 * s, 0.0, -0.5 * s, 0.5 * c, 0.0]);
        let mut jjt = DMatrix::zeros(2, 2);
        assert!((manipulability(&j, &mut jjt) - 1.5).abs() < 1e-14);
        let singular = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 0.0, 2.0, 4.0, 0.0]);
        assert!(manipulability(&singular, &mut jjt) < 1e-7);
    }

    /// The shared factorisation against the per-call functions on random J, with and without
    /// damping, m ≤ n.
    #[test]
    fn gram_factor_matches_the_per_call_inverse_and_manipulability() {
        let mut next = crate::sizes::tests::uniform(0x2545_f491_4f6c_dd1du64);
        for trial in 0..200 {
            let n = 1 + trial % 7;
            let m = 1 + (trial / 7) % n;
            let j = DMatrix::from_fn(m, n, |_, _| next());
            let rhs = DVector::from_fn(m, |_, _| next());
            let lambda = if trial % 3 == 0 {
                0.0
            } else {
                0.05 * (1.0 + next())
            };
            let mut f = GramFactor::new(m);
            let w = f.factor_plain(&j);
            let mut jjt = DMatrix::zeros(m, m);
            let w_ref = manipulability(&j, &mut jjt);
            assert!(
                (w - w_ref).abs() <= 1e-14 * w_ref.max(1e-300),
                "{w} vs {w_ref}"
            );
            let ok = f.set_damping(lambda);
            let (mut y, mut out_ref) = (DVector::zeros(m), DVector::zeros(n));
            let ok_ref =
                damped_right_inverse_apply(&j, &rhs, lambda, &mut jjt, &mut y, &mut out_ref);
            assert_eq!(ok, ok_ref);
            if !ok {
                continue;
            }
            let mut out = vec![0.0; n];
            f.apply(&j, rhs.as_slice(), &mut out);
            let scale = out_ref.amax().max(1.0);
            for c in 0..n {
                assert!(
                    (out[c] - out_ref[c]).abs() <= 1e-12 * scale,
                    "trial {trial}: {} vs {}",
                    out[c],
                    out_ref[c]
                );
            }
        }
    }
}
