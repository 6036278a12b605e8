//! Fixed-step explicit Runge–Kutta 4 on the flat state `z = (q, q̇, I_a)`, and the stiffness
//! analysis behind the choice of substep.
//!
//! # Why explicit RK4
//!
//! The plant is smooth between contact events, the control voltage is constant within a tick
//! (zero-order hold), and the controller runs at a high rate (the paper's scenario: 10 kHz).
//! Classical RK4 is fourth-order accurate, needs four evaluations of the derivative per substep
//! (each one contact query and one rigid-body dynamics evaluation, see [`crate::plant`]), no
//! Jacobian of the dynamics and no nonlinear solve, and it allocates nothing. Its weakness is stiffness: the substep must resolve
//! the fastest mode of the linearised plant.
//!
//! # Stability limit
//!
//! For `ż = λ z`, RK4 multiplies the state per step by
//! `R(hλ) = 1 + hλ + (hλ)²/2 + (hλ)³/6 + (hλ)⁴/24`. `|R| ≤ 1` holds on the negative real axis for
//! `h|λ| ≤ 2.785` ([`RK4_REAL_AXIS_LIMIT`]) and on the imaginary axis for `h|λ| ≤ 2√2 ≈ 2.828`
//! ([`RK4_IMAGINARY_AXIS_LIMIT`]). Accuracy is lost well before that: at `h|λ| = 0.5` a
//! decaying mode is off by 4·10⁻⁴ (relative) per step and an undamped oscillation loses 10⁻⁴
//! of its amplitude per step (≈ 0.13 % per period); [`ACCURACY_LIMIT`] = 0.5 is where the
//! pre-run check of [`crate::stability`] starts to warn.
//!
//! The fast modes of the electrically driven arm:
//!
//! * **Armature circuit.** Per joint, eq. (3) with the link side of eq. (7) linearised at rest,
//!   `(L s + R)(m s + c) + K_m K_b / r² = 0` with `m` the joint's effective inertia (including
//!   `J_m/r²`) and `c = B_m/r²` (+ URDF damping). Its fast root is ≈ `−R/L`: for Table 2,
//!   `L/R = 1 mH / 1.6 Ω = 0.625 ms`, `|λ| ≈ R/L = 1600 s⁻¹` (1559–1593 s⁻¹ on the two-link
//!   arm, lowered slightly by the back-EMF coupling). RK4 is stable for
//!   `h < 2.785·L/R = 1.74 ms` and accurate (`h|λ| ≤ 0.5`) for `h ≤ 0.31 ms`. The slow root is
//!   the back-EMF braking `≈ (K_m K_b/(R r²) + B_m/r²)/m = (105.6 + 2.5) N·m·s / m`, i.e.
//!   7–40 s⁻¹ for the two-link arm (m = 2.7–15.7 kg·m² including J_m/r² = 0.5 kg·m²).
//! * **Contact.** A spring `K_e` on the tool point against the arm's effective mass at the tool.
//!   The fastest contact mode is `ω = √(K_e · λ_max(J M⁻¹ Jᵀ))` (J the tool point's linear
//!   Jacobian, M = D + diag(J_m/r²)), i.e. `√(K_e/m_min)` with `m_min` the smallest effective
//!   mass over all directions; a damper `B_e` adds a rate `B_e/m_min`. For the paper's arm
//!   `m_min ≈ 3.9–4.0 kg` over the workspace of Simulation 1, so the paper's wall
//!   (`K_e = 10⁵ N/m`) gives `ω ≈ 160 rad/s` (25 Hz), and RK4 stays stable up to
//!   `h = 2.83/ω ≈ 18 ms` (accurate to `h ≈ 3 ms`). Only a wall stiffer than ~10¹⁰ N/m would
//!   make the contact the limiting mode at 10 kHz.
//!
//! So at the paper's 10 kHz control rate a single RK4 substep per tick (`h = 0.1 ms`) gives
//! `h R/L = 0.16` and `h ω ≈ 0.016`: neither mode is stiff for RK4 and no implicit method is
//! needed. A coarser control rate (1 kHz → `h R/L = 1.6`) is still stable but the current
//! transient is inaccurate; use `k > 1` substeps per tick. The check is
//! [`crate::stability::check_substep`], which evaluates both rates at the initial configuration
//! and returns warnings (it never prints).

/// `|R(hλ)| ≤ 1` on the negative real axis for `h|λ|` up to this value.
pub const RK4_REAL_AXIS_LIMIT: f64 = 2.785_293_563_405_282;
/// `|R(hλ)| ≤ 1` on the imaginary axis for `h|λ|` up to `2√2`.
pub const RK4_IMAGINARY_AXIS_LIMIT: f64 = 2.0 * std::f64::consts::SQRT_2;
/// `h|λ|` above which the pre-run check warns that a mode is resolved inaccurately.
pub const ACCURACY_LIMIT: f64 = 0.5;

/// Preallocated stage buffers of classical RK4 for a state of fixed dimension.
#[derive(Clone, Debug)]
pub struct Rk4 {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    stage: Vec<f64>,
}

impl Rk4 {
    /// Buffers for a state of dimension `dim`.
    pub fn new(dim: usize) -> Self {
        Self {
            k1: vec![0.0; dim],
            k2: vec![0.0; dim],
            k3: vec![0.0; dim],
            k4: vec![0.0; dim],
            stage: vec![0.0; dim],
        }
    }

    /// Dimension of the state.
    pub fn dim(&self) -> usize {
        self.stage.len()
    }

    /// Advances `z` from `t` to `t + h` in place. `f(stage, t_s, z_s, dz)` writes the derivative
    /// at stage `stage ∈ 0..4` (times `t, t+h/2, t+h/2, t+h`); stage 0 is evaluated at the
    /// unchanged `z`. On error `z` is left unchanged.
    #[inline]
    #[allow(clippy::needless_range_loop)] // the formula reads best with one index
    pub fn step<E>(
        &mut self,
        t: f64,
        h: f64,
        z: &mut [f64],
        f: impl FnMut(usize, f64, &[f64], &mut [f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        self.stages::<ANY_LENGTH, E>(t, h, z, f)?;
        let sixth = h / 6.0;
        let (k1, k2, k3, k4) = self.slopes(z.len());
        for i in 0..z.len() {
            z[i] += sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        Ok(())
    }

    /// [`Rk4::step`] from `z` into `out` (the same arithmetic, so the same bits), leaving `z`
    /// as it was: a caller that may reject the new state keeps the old one without copying it
    /// first. On error `out` is unspecified.
    #[inline]
    pub fn step_into<E>(
        &mut self,
        t: f64,
        h: f64,
        z: &[f64],
        out: &mut [f64],
        f: impl FnMut(usize, f64, &[f64], &mut [f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        self.stages::<ANY_LENGTH, E>(t, h, z, f)?;
        let (k1, k2, k3, k4) = self.slopes(z.len());
        by_length!(z.len(), combine(out, z, h / 6.0, k1, k2, k3, k4));
        Ok(())
    }

    /// [`Rk4::step_into`] with the state length a constant `M` (0: any length) for a caller
    /// that has dispatched on it once per step, instead of once per stage kernel: the same
    /// arithmetic, so the same bits. (The simulator's substep takes [`step_array`] for arms
    /// of 1–7 joints and this with `M = 0` for longer ones.)
    #[inline(always)]
    pub fn step_into_len<const M: usize, E>(
        &mut self,
        t: f64,
        h: f64,
        z: &[f64],
        out: &mut [f64],
        f: impl FnMut(usize, f64, &[f64], &mut [f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        self.stages::<M, E>(t, h, z, f)?;
        let (k1, k2, k3, k4) = self.slopes(z.len());
        combine::<M>(out, z, h / 6.0, k1, k2, k3, k4);
        Ok(())
    }

    /// The four slopes `k1 … k4` at `z`, `t`. Every buffer is cut to `z`'s length first, so
    /// the loops compile without index checks. `M`: the length as for [`axpy`], or
    /// [`ANY_LENGTH`] to dispatch on it at each kernel ([`by_length`]).
    #[inline(always)]
    fn stages<const M: usize, E>(
        &mut self,
        t: f64,
        h: f64,
        z: &[f64],
        mut f: impl FnMut(usize, f64, &[f64], &mut [f64]) -> Result<(), E>,
    ) -> Result<(), E> {
        let n = z.len();
        debug_assert_eq!(n, self.stage.len());
        let half = 0.5 * h;
        let stage = &mut self.stage[..n];
        let (k1, k2, k3, k4) = (
            &mut self.k1[..n],
            &mut self.k2[..n],
            &mut self.k3[..n],
            &mut self.k4[..n],
        );
        // the stage point `stage = z + c k`, of length M or dispatched on the length
        let point = |stage: &mut [f64], c: f64, k: &[f64]| {
            if M == ANY_LENGTH {
                by_length!(n, axpy(stage, z, c, k));
            } else {
                axpy::<M>(stage, z, c, k);
            }
        };
        f(0, t, z, k1)?;
        point(stage, half, k1);
        f(1, t + half, stage, k2)?;
        point(stage, half, k2);
        f(2, t + half, stage, k3)?;
        point(stage, h, k3);
        f(3, t + h, stage, k4)
    }

    /// The slopes of the last [`Rk4::stages`], each cut to length `n`.
    #[inline]
    fn slopes(&self, n: usize) -> (&[f64], &[f64], &[f64], &[f64]) {
        (&self.k1[..n], &self.k2[..n], &self.k3[..n], &self.k4[..n])
    }
}

/// [`Rk4::step_into`] for a state of constant length `M` with the four slopes and the stage
/// point in local arrays instead of [`Rk4`]'s buffers: the same arithmetic in the same order,
/// so the same bits (tested), but the compiler knows that none of them overlaps `z`, `out`
/// or another, so the stage points and the update are packed 2-wide without overlap tests
/// or reloads of the buffers' addresses between the stages (the simulator's substep for arms
/// of 1–7 joints).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the formula reads best with one index
pub fn step_array<const M: usize, E>(
    t: f64,
    h: f64,
    z: &[f64; M],
    out: &mut [f64; M],
    mut f: impl FnMut(usize, f64, &[f64; M], &mut [f64; M]) -> Result<(), E>,
) -> Result<(), E> {
    let half = 0.5 * h;
    let (mut k1, mut k2, mut k3, mut k4) = ([0.0; M], [0.0; M], [0.0; M], [0.0; M]);
    let mut stage = [0.0; M];
    let point = |stage: &mut [f64; M], c: f64, k: &[f64; M]| {
        for i in 0..M {
            stage[i] = z[i] + c * k[i];
        }
    };
    f(0, t, z, &mut k1)?;
    point(&mut stage, half, &k1);
    f(1, t + half, &stage, &mut k2)?;
    point(&mut stage, half, &k2);
    f(2, t + half, &stage, &mut k3)?;
    point(&mut stage, h, &k3);
    f(3, t + h, &stage, &mut k4)?;
    let sixth = h / 6.0;
    for i in 0..M {
        out[i] = z[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
    Ok(())
}

/// Calls `$kernel::<N>(args)` with `N` the state dimension `$n` when it is that of an arm of
/// 1 to 7 joints (`3n`), else `$kernel::<0>` (any length). With the length a constant the
/// few-element loops of a stage unroll into packed arithmetic without the length and overlap
/// tests of a loop of unknown length (about half the instructions of a two-link substep's
/// own arithmetic); the arithmetic, and so the result, is the same for every length.
/// The `M` of [`Rk4::stages`] that dispatches on the run-time length at each kernel.
const ANY_LENGTH: usize = usize::MAX;

macro_rules! by_length {
    ($n:expr, $kernel:ident($($arg:expr),* $(,)?)) => {
        match $n {
            3 => $kernel::<3>($($arg),*),
            6 => $kernel::<6>($($arg),*),
            9 => $kernel::<9>($($arg),*),
            12 => $kernel::<12>($($arg),*),
            15 => $kernel::<15>($($arg),*),
            18 => $kernel::<18>($($arg),*),
            21 => $kernel::<21>($($arg),*),
            _ => $kernel::<0>($($arg),*),
        }
    };
}
use by_length;

/// Whether every entry of the state `z` is finite, with the length a constant `M` as for
/// [`axpy`] (0: any length; the simulator's substep dispatches on it once). Any NaN or
/// infinity makes the sum non-finite, and a sum of finite numbers is finite unless it
/// overflows, so a finite sum settles it with one test; only a non-finite sum (a non-finite
/// entry, or rarely an overflow) takes the test entry by entry.
#[inline(always)]
pub(crate) fn all_finite_len<const M: usize>(z: &[f64]) -> bool {
    finite_sum::<M>(z) || z.iter().all(|x| x.is_finite())
}

/// Whether the sum of `z` is finite, with `N` as for [`axpy`].
#[inline(always)]
fn finite_sum<const N: usize>(z: &[f64]) -> bool {
    let n = if N == 0 { z.len() } else { N };
    z[..n].iter().sum::<f64>().is_finite()
}

/// `out = z + c·k`, with `N` the length of all three (0: the length of `z`).
#[inline(always)]
fn axpy<const N: usize>(out: &mut [f64], z: &[f64], c: f64, k: &[f64]) {
    let n = if N == 0 { z.len() } else { N };
    let (out, z, k) = (&mut out[..n], &z[..n], &k[..n]);
    for ((o, &zi), &ki) in out.iter_mut().zip(z).zip(k) {
        *o = zi + c * ki;
    }
}

/// The RK4 update `out = z + sixth·(k1 + 2(k2 + k3) + k4)`, with `N` as for [`axpy`].
#[inline(always)]
#[allow(clippy::needless_range_loop)] // the formula reads best with one index
fn combine<const N: usize>(
    out: &mut [f64],
    z: &[f64],
    sixth: f64,
    k1: &[f64],
    k2: &[f64],
    k3: &[f64],
    k4: &[f64],
) {
    let n = if N == 0 { z.len() } else { N };
    let (out, z) = (&mut out[..n], &z[..n]);
    let (k1, k2, k3, k4) = (&k1[..n], &k2[..n], &k3[..n], &k4[..n]);
    for i in 0..n {
        out[i] = z[i] + sixth * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ż = −z from 1 over 1 s with h = 0.01: RK4 error ≈ h⁴/120·t·e^{−t} ≈ 3e-11.
    #[test]
    fn rk4_is_fourth_order_on_decay() {
        let mut rk = Rk4::new(1);
        let mut z = [1.0];
        for k in 0..100 {
            rk.step(k as f64 * 0.01, 0.01, &mut z, |_, _, z, dz| {
                dz[0] = -z[0];
                Ok::<(), ()>(())
            })
            .unwrap();
        }
        assert!((z[0] - (-1.0f64).exp()).abs() < 1e-10, "{}", z[0]);
    }

    /// `step_into` gives `step`'s bits, on the fixed-length paths (3n, n ≤ 7) and the others,
    /// and leaves its input alone.
    #[test]
    fn step_into_matches_step_for_every_length() {
        for dim in 1..=24 {
            let rhs = |_: usize, t: f64, z: &[f64], dz: &mut [f64]| {
                for (i, (d, x)) in dz.iter_mut().zip(z).enumerate() {
                    *d = -(1.0 + i as f64) * x.sin() + t.cos();
                }
                Ok::<(), ()>(())
            };
            let z0: Vec<f64> = (0..dim).map(|i| 0.3 + 0.1 * i as f64).collect();
            let (mut a, mut b) = (Rk4::new(dim), Rk4::new(dim));
            let mut in_place = z0.clone();
            a.step(0.2, 1e-3, &mut in_place, rhs).unwrap();
            let mut out = vec![0.0; dim];
            b.step_into(0.2, 1e-3, &z0, &mut out, rhs).unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&out), bits(&in_place), "dim {dim}");
            assert_ne!(bits(&out), bits(&z0), "dim {dim}");
        }
    }

    /// `step_array` (slopes on the stack, constant length) gives [`Rk4::step`]'s bits for
    /// the arm state lengths 3n, n = 1 … 7, and passes the same stage times and points.
    #[test]
    fn step_array_matches_step_bit_for_bit() {
        fn check<const M: usize>() {
            let rhs = |_: usize, t: f64, z: &[f64], dz: &mut [f64]| {
                for (i, (d, x)) in dz.iter_mut().zip(z).enumerate() {
                    *d = -(1.0 + i as f64) * x.sin() + t.cos();
                }
                Ok::<(), ()>(())
            };
            let z0: [f64; M] = std::array::from_fn(|i| 0.3 + 0.1 * i as f64);
            let mut in_place = z0.to_vec();
            let mut seen = Vec::new();
            Rk4::new(M)
                .step(0.2, 1e-3, &mut in_place, |s, t, z, dz| {
                    seen.push((s, t.to_bits(), z.to_vec()));
                    rhs(s, t, z, dz)
                })
                .unwrap();
            let mut out = [0.0; M];
            let mut k = 0;
            step_array::<M, ()>(0.2, 1e-3, &z0, &mut out, |s, t, z, dz| {
                assert_eq!(seen[k], (s, t.to_bits(), z.to_vec()), "M = {M}, stage {s}");
                k += 1;
                rhs(s, t, z, dz)
            })
            .unwrap();
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&out), bits(&in_place), "M = {M}");
            assert_ne!(bits(&out), bits(&z0), "M = {M}");
        }
        check::<3>();
        check::<6>();
        check::<9>();
        check::<12>();
        check::<15>();
        check::<18>();
        check::<21>();
    }

    /// The one-sum test agrees with the entry-by-entry one, also when the sum overflows, for
    /// constant lengths and any length.
    #[test]
    fn all_finite_is_exact() {
        fn check<const M: usize>(dim: usize) {
            let mut z = vec![1.0; dim];
            assert!(all_finite_len::<M>(&z));
            for k in [0, dim / 2, dim - 1] {
                for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    z[k] = bad;
                    assert!(!all_finite_len::<M>(&z), "dim {dim}, {bad} at {k}");
                    z[k] = 1.0;
                }
            }
            z.fill(f64::MAX);
            assert!(
                all_finite_len::<M>(&z),
                "dim {dim}: overflowing sum of finite entries"
            );
        }
        for dim in [1, 2, 6, 7, 21, 30] {
            check::<0>(dim);
        }
        check::<3>(3);
        check::<6>(6);
        check::<21>(21);
    }

    /// Just inside and outside the real-axis stability limit.
    #[test]
    fn rk4_real_axis_stability_limit() {
        let r = |x: f64| 1.0 + x + x * x / 2.0 + x.powi(3) / 6.0 + x.powi(4) / 24.0;
        assert!(r(-RK4_REAL_AXIS_LIMIT + 1e-9).abs() < 1.0);
        assert!(r(-RK4_REAL_AXIS_LIMIT - 1e-6).abs() > 1.0);
        // Imaginary axis: |R(iy)|² = (1 − y²/2 + y⁴/24)² + (y − y³/6)².
        let r2 =
            |y: f64| (1.0 - y * y / 2.0 + y.powi(4) / 24.0).powi(2) + (y - y.powi(3) / 6.0).powi(2);
        assert!(r2(RK4_IMAGINARY_AXIS_LIMIT - 1e-6) <= 1.0);
        assert!(r2(RK4_IMAGINARY_AXIS_LIMIT + 1e-6) > 1.0);
    }
}
