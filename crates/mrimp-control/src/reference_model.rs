//! The impedance reference model, eqs. (24)–(26), one decoupled axis per task coordinate:
//! `M_R (ẍ_d − ẍ_m) + B_R (ẋ_d − ẋ_m) + K_R (x_d − x_m) = F_e`, and its rotational
//! counterpart on SO(3) for the orientation task coordinates ([`ReferenceOrientation`]).

use nalgebra::{Matrix3, Vector3};

use crate::so3;
use crate::trajectory::{AxisTrajectory, TrajectorySampler};

/// Diagonal gains of eq. (25) for one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImpedanceGains {
    /// M_R (N·s²/m).
    pub mass: f64,
    /// B_R (N·s/m).
    pub damping: f64,
    /// K_R (N/m).
    pub stiffness: f64,
}

/// State (x_m, ẋ_m) of the reference model of one axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceAxis {
    pub gains: ImpedanceGains,
    pub position: f64,
    pub velocity: f64,
}

impl ReferenceAxis {
    /// Starts at rest at `x_m(0) = x_d(0)`, the paper's initial condition
    /// (`docs/reproduction.md` explains why not at the robot).
    pub fn new(gains: ImpedanceGains, trajectory: &AxisTrajectory, t0: f64) -> Self {
        Self {
            gains,
            position: trajectory.eval(t0).0,
            velocity: 0.0,
        }
    }

    /// ẍ_m from eq. (26) at time t for the state (x, ẋ) and the force F_e along this axis.
    #[inline]
    pub fn acceleration(
        &self,
        trajectory: &AxisTrajectory,
        t: f64,
        x: f64,
        xd: f64,
        force: f64,
    ) -> f64 {
        self.acceleration_at(trajectory.eval(t), x, xd, force)
    }

    /// [`ReferenceAxis::acceleration`] with the trajectory sample `(x_d, ẋ_d, ẍ_d)` at that
    /// time already evaluated (the controller evaluates x_d once per time instant and shares
    /// it between ẍ_m, the signals and the RK4 stages). M_R⁻¹ multiplies rather than M_R
    /// dividing: inlined into an RK4 step, the reciprocal is formed once and off the chain of
    /// the four dependent stages, which then wait for no division (≤ 1 ulp from the quotient).
    #[inline]
    pub fn acceleration_at(&self, desired: (f64, f64, f64), x: f64, xd: f64, force: f64) -> f64 {
        let (x_d, xd_d, xdd_d) = desired;
        let g = &self.gains;
        xdd_d + (g.damping * (xd_d - xd) + g.stiffness * (x_d - x) - force) * (1.0 / g.mass)
    }

    /// Advances (x_m, ẋ_m) from t to t + dt by classical RK4 with F_e held (zero-order hold,
    /// like the voltages).
    pub fn advance(&mut self, trajectory: &AxisTrajectory, t: f64, dt: f64, force: f64) {
        let a1 = self.acceleration(trajectory, t, self.position, self.velocity, force);
        let mid = trajectory.eval(t + 0.5 * dt);
        let end = trajectory.eval(t + dt);
        self.advance_sampled(a1, mid, end, dt, force);
    }

    /// [`ReferenceAxis::advance`] with the trajectory samples at t and t + dt shared with the
    /// neighbouring steps through `sampler` (the same arithmetic and values, one evaluation
    /// fewer per step on a time grid), and none once the trajectory has settled if `sampler`
    /// was built [`TrajectorySampler::for_trajectory`] (one comparison for the whole step).
    ///
    /// An axis at rest where eq. (26) holds it (`ReferenceAxis::holds_at_rest`: x_m = x_d,
    /// ẋ_m = +0, ẋ_d = ẍ_d = F_e = 0 at every stage, as on a constant axis without contact
    /// force) is left as it is without the arithmetic, which would return the same bits.
    #[inline]
    pub fn advance_with(
        &mut self,
        trajectory: &AxisTrajectory,
        sampler: &mut TrajectorySampler,
        t: f64,
        dt: f64,
        force: f64,
    ) {
        if let Some(settled) = sampler.settled_over(t, dt) {
            // one sample for all stages
            if !self.holds_at_rest([settled; 3], dt, force) {
                let a1 = self.acceleration_at(settled, self.position, self.velocity, force);
                self.advance_sampled(a1, settled, settled, dt, force);
            }
            return;
        }
        let start = sampler.at(trajectory, t);
        let mid = sampler.eval(trajectory, t + 0.5 * dt);
        let end = sampler.ahead(trajectory, t + dt);
        if !self.holds_at_rest([start, mid, end], dt, force) {
            let a1 = self.acceleration_at(start, self.position, self.velocity, force);
            self.advance_sampled(a1, mid, end, dt, force);
        }
    }

    /// [`ReferenceAxis::advance`] from the first stage's ẍ_m = `a1` (at the current state and
    /// time t) and the trajectory samples at `t + dt/2` and `t + dt`; the same arithmetic.
    #[inline]
    pub fn advance_sampled(
        &mut self,
        a1: f64,
        mid: (f64, f64, f64),
        end: (f64, f64, f64),
        dt: f64,
        force: f64,
    ) {
        let (x, v) = (self.position, self.velocity);
        let (x2, v2) = (x + 0.5 * dt * v, v + 0.5 * dt * a1);
        let a2 = self.acceleration_at(mid, x2, v2, force);
        let (x3, v3) = (x + 0.5 * dt * v2, v + 0.5 * dt * a2);
        let a3 = self.acceleration_at(mid, x3, v3, force);
        let (x4, v4) = (x + dt * v3, v + dt * a3);
        let a4 = self.acceleration_at(end, x4, v4, force);
        self.position = x + dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        self.velocity = v + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }

    /// Whether the RK4 step of eq. (26) from the trajectory samples (x_d, ẋ_d, ẍ_d) at t,
    /// t + dt/2 and t + dt ([`ReferenceAxis::advance`]) returns (x_m, ẋ_m) bit for bit. Every
    /// stage has ẍ = ẍ_d + (B_R (ẋ_d − ẋ) + K_R (x_d − x) − F_e)/M_R with every term a zero
    /// when
    /// - ẋ_m is +0, ẋ_d, ẍ_d and F_e are zeros (of either sign) and x_d is x_m (bit for bit),
    /// - B_R, K_R, x_m and dt are finite and M_R is neither zero nor NaN (checked at once: the
    ///   product B_R K_R dt x_m / M_R is finite only then, or is, safely, not on overflow),
    ///
    /// so every stage's ẍ is ±0, its ẋ = +0 + h·(±0) = +0 and its x = x_m + h·(+0) = x_m; the
    /// step ends at x_m + (dt/6)·(+0) = x_m unless x_m is −0 (−0 + +0 = +0: excluded) and at
    /// +0 + (dt/6)·(±0) = +0.
    #[inline]
    fn holds_at_rest(&self, samples: [(f64, f64, f64); 3], dt: f64, force: f64) -> bool {
        if self.velocity.to_bits() != 0 {
            return false;
        }
        let x = self.position;
        let g = &self.gains;
        // in bits, one test: x_d equal to x_m, the rest zeros (the sign bit shifted out)
        let (mut off, mut zeros) = (0, force.to_bits());
        for s in samples {
            off |= s.0.to_bits() ^ x.to_bits();
            zeros |= s.1.to_bits() | s.2.to_bits();
        }
        (off | (zeros << 1)) == 0
            && x.to_bits() != (-0.0f64).to_bits()
            && (g.damping * g.stiffness * dt * x / g.mass).is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `advance_with` is `advance`, bit for bit, on a constant axis held at rest (where it
    /// skips the step) and pushed off it by a force now and then, for either sign of zero.
    #[test]
    fn advance_with_at_rest_is_advance() {
        let gains = ImpedanceGains {
            mass: 5.4,
            damping: 1500.0,
            stiffness: 500.0,
        };
        for value in [1.3, 0.0, -0.0] {
            let traj = AxisTrajectory::Constant { value };
            let mut a = ReferenceAxis::new(gains, &traj, 0.0);
            let (mut b, mut sampler) = (a, TrajectorySampler::for_trajectory(&traj));
            let dt = 1e-4;
            for k in 0..20_000 {
                let t = k as f64 * dt;
                let force = match k {
                    5000..=5010 => 3.0,
                    _ if k % 2 == 0 => 0.0,
                    _ => -0.0,
                };
                a.advance(&traj, t, dt, force);
                b.advance_with(&traj, &mut sampler, t, dt, force);
                assert_eq!(
                    (a.position.to_bits(), a.velocity.to_bits()),
                    (b.position.to_bits(), b.velocity.to_bits()),
                    "{value}: t = {t}"
                );
            }
            // it came back to rest only approximately: the skip was not all it did
            assert!(a.position != value && (a.position - value).abs() < 1e-2);
        }
    }

    /// `advance_with` is `advance`, bit for bit, along a run's time grid.
    #[test]
    fn advance_with_a_sampler_is_advance() {
        let gains = ImpedanceGains {
            mass: 5.4,
            damping: 1500.0,
            stiffness: 500.0,
        };
        let traj = AxisTrajectory::CosineBlend {
            from: 0.0,
            to: 1.3,
            start: 0.0,
            duration: 3.0,
        };
        let (mut a, mut b) = (
            ReferenceAxis::new(gains, &traj, 0.0),
            ReferenceAxis::new(gains, &traj, 0.0),
        );
        let mut sampler = TrajectorySampler::new();
        let (mut c, mut settled) = (a, TrajectorySampler::for_trajectory(&traj));
        let dt = 1e-4;
        for k in 0..35_000 {
            let t = k as f64 * dt;
            let force = if t > 2.8 { 40.0 * (t - 2.8) } else { 0.0 };
            a.advance(&traj, t, dt, force);
            b.advance_with(&traj, &mut sampler, t, dt, force);
            c.advance_with(&traj, &mut settled, t, dt, force);
            assert_eq!(a, b, "t = {t}");
            assert_eq!(a, c, "t = {t}");
        }
    }

    /// Classical RK4 of eq. (26) written out independently of `advance_sampled`, every stage
    /// evaluated.
    fn rk4_written_out(
        axis: &ReferenceAxis,
        samples: [(f64, f64, f64); 3],
        dt: f64,
        force: f64,
    ) -> (f64, f64) {
        let g = axis.gains;
        let acc = |s: (f64, f64, f64), x: f64, v: f64| {
            s.2 + (g.damping * (s.1 - v) + g.stiffness * (s.0 - x) - force) * (1.0 / g.mass)
        };
        let (x, v) = (axis.position, axis.velocity);
        let k1 = (v, acc(samples[0], x, v));
        let k2 = (
            v + 0.5 * dt * k1.1,
            acc(samples[1], x + 0.5 * dt * k1.0, v + 0.5 * dt * k1.1),
        );
        let k3 = (
            v + 0.5 * dt * k2.1,
            acc(samples[1], x + 0.5 * dt * k2.0, v + 0.5 * dt * k2.1),
        );
        let k4 = (v + dt * k3.1, acc(samples[2], x + dt * k3.0, v + dt * k3.1));
        (
            x + dt / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            v + dt / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    }

    /// `advance_sampled` is the written-out RK4 bit for bit, and where `holds_at_rest` says so
    /// (`advance_with` then skips the step) the written-out step returns the state unchanged,
    /// bit for bit: at rest and around it, with signed zeros in the state, the samples and the
    /// force, x_d one ulp off, non-finite and zero gains, steps and positions.
    #[test]
    fn the_step_matches_rk4_written_out_at_and_near_rest() {
        let gains = ImpedanceGains {
            mass: 5.4,
            damping: 1500.0,
            stiffness: 500.0,
        };
        let zeros = [0.0, -0.0];
        let positions = [1.3, -1.3, 0.0, -0.0, 1e300, f64::INFINITY, f64::NAN];
        let dts = [1e-4, -1e-4, 0.0, 1e300, f64::INFINITY];
        let bad_gains = [
            gains,
            ImpedanceGains { mass: 0.0, ..gains },
            ImpedanceGains {
                mass: -0.0,
                ..gains
            },
            ImpedanceGains {
                mass: f64::INFINITY,
                ..gains
            },
            ImpedanceGains {
                mass: f64::NAN,
                ..gains
            },
            ImpedanceGains {
                damping: f64::INFINITY,
                ..gains
            },
            ImpedanceGains {
                stiffness: f64::INFINITY,
                ..gains
            },
            ImpedanceGains {
                stiffness: f64::NAN,
                ..gains
            },
            ImpedanceGains {
                damping: 0.0,
                stiffness: 0.0,
                mass: -2.0,
            },
        ];
        // bits, but any NaN as one (the compiler may commute an addition, and with it which
        // NaN's payload an operation passes on)
        let bit = |x: f64| {
            if x.is_nan() {
                f64::NAN.to_bits()
            } else {
                x.to_bits()
            }
        };
        let bits = |a: (f64, f64)| (bit(a.0), bit(a.1));
        let (mut skipped, mut cases) = (0, 0);
        for g in bad_gains {
            for x in positions {
                for v in [0.0, -0.0, 1e-300] {
                    for x_d in [x, x.next_up(), -x] {
                        for &dt in &dts {
                            for z in zeros {
                                for force in [0.0, -0.0, 1e-300] {
                                    let mut axis = ReferenceAxis {
                                        gains: g,
                                        position: x,
                                        velocity: v,
                                    };
                                    // one sample (or none, odd = 3) one ulp off the others
                                    let odd = cases % 4;
                                    let at = |i: usize| if i == odd { x_d.next_up() } else { x_d };
                                    let start = (at(0), z, -z);
                                    let mid = (at(1), -z, z);
                                    let end = (at(2), z, z);
                                    let expected =
                                        rk4_written_out(&axis, [start, mid, end], dt, force);
                                    let a1 = axis.acceleration_at(start, x, v, force);
                                    let case = format!(
                                        "{g:?} x {x} v {v} x_d {x_d} dt {dt} zero {z} F {force}"
                                    );
                                    if axis.holds_at_rest([start, mid, end], dt, force) {
                                        assert_eq!(bits(expected), bits((x, v)), "{case}");
                                        skipped += 1;
                                    }
                                    axis.advance_sampled(a1, mid, end, dt, force);
                                    assert_eq!(
                                        bits((axis.position, axis.velocity)),
                                        bits(expected),
                                        "{case}"
                                    );
                                    cases += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
        assert!(skipped > 20 && skipped < cases / 20, "{skipped} of {cases}");
    }

    #[test]
    fn constant_force_reaches_the_analytic_offset() {
        // In steady state K_R (x_d − x_m) = F_e.
        let gains = ImpedanceGains {
            mass: 5.4,
            damping: 1500.0,
            stiffness: 500.0,
        };
        let traj = AxisTrajectory::Constant { value: 1.3 };
        let mut axis = ReferenceAxis::new(gains, &traj, 0.0);
        let dt = 1e-4;
        // slow pole ≈ −K_R/B_R = −1/3 s⁻¹: after 60 s the transient is e⁻²⁰ of 8 mm
        for k in 0..600_000 {
            axis.advance(&traj, k as f64 * dt, dt, 4.0);
        }
        assert!(
            (axis.position - (1.3 - 4.0 / 500.0)).abs() < 1e-10,
            "{}",
            axis.position
        );
    }

    #[test]
    fn free_motion_tracks_the_desired_trajectory_exactly_from_rest() {
        let gains = ImpedanceGains {
            mass: 5.4,
            damping: 1500.0,
            stiffness: 500.0,
        };
        let traj = AxisTrajectory::CosineBlend {
            from: 0.0,
            to: 1.3,
            start: 0.0,
            duration: 3.0,
        };
        let mut axis = ReferenceAxis::new(gains, &traj, 0.0);
        let dt = 1e-4;
        // x_m = x_d solves eq. (26) with F_e = 0 and matching initial conditions. RK4 is exact
        // to rounding on the smooth blend (checked to 1e-12 m). The step that straddles the
        // acceleration jump at t = 3 s leaves a velocity error ≈ dt·Δẍ_d/6 ≈ 1.2e-5 m/s, which
        // the fast pole (≈ −B_R/M_R = −278 s⁻¹) turns into a position error below
        // dt·Δẍ_d/(6·278)·e ≈ 1.2e-7 m: checked to 2e-7 m after the blend.
        for k in 0..40_000 {
            axis.advance(&traj, k as f64 * dt, dt, 0.0);
            let t = (k + 1) as f64 * dt;
            let (x_d, _, _) = traj.eval(t);
            let tol = if t < 2.9999 { 1e-12 } else { 2e-7 };
            assert!(
                (axis.position - x_d).abs() < tol,
                "t = {t}: {} vs {x_d}",
                axis.position
            );
        }
    }
}

/// θ_d(t), θ̇_d(t), θ̈_d(t): the three per-component rotation-vector trajectories at `t`.
fn rotation_vector_samples(
    trajectory: &[AxisTrajectory],
    t: f64,
) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let mut th = Vector3::zeros();
    let mut thd = Vector3::zeros();
    let mut thdd = Vector3::zeros();
    for k in 0..3 {
        let (x, v, a) = trajectory[k].eval(t);
        th[k] = x;
        thd[k] = v;
        thdd[k] = a;
    }
    (th, thd, thdd)
}

/// Desired orientation R_d(t) = exp(θ_d(t)) R_ref with θ_d a world-frame rotation vector given
/// per component, and its spatial angular velocity and acceleration:
/// ω_d = J_l(θ_d) θ̇_d, ω̇_d = J_l(θ_d) θ̈_d + J̇_l θ̇_d.
///
/// Evaluated in vector form with the coefficients of exp, J_l and J̇_l from one angle
/// ([`so3::left_jacobian_terms`]): with `J_l = 1 + a[θ]× + b[θ]×²`,
/// `J_l x = x + a θ×x + b θ×(θ×x)` and, since θ̇ × θ̇ = 0,
/// `J̇_l θ̇ = ȧ θ×θ̇ + ḃ θ×(θ×θ̇) + b θ̇×(θ×θ̇)`, instead of the 3×3 matrices of
/// [`so3::left_jacobian`] and [`so3::left_jacobian_rate`] (R_d is the same bit for bit, ω_d and
/// ω̇_d the same to rounding: checked to 1e-12 against the matrix forms).
pub fn desired_orientation(
    trajectory: &[AxisTrajectory],
    reference: &Matrix3<f64>,
    t: f64,
) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
    let (th, thd, thdd) = rotation_vector_samples(trajectory, t);
    let terms = so3::left_jacobian_terms(&th);
    let cross = th.cross(&thd);
    let cross2 = th.cross(&cross);
    let omega = thd + cross * terms.a + cross2 * terms.b;
    let rate = th.dot(&thd);
    let jl_thdd = {
        let c = th.cross(&thdd);
        thdd + c * terms.a + th.cross(&c) * terms.b
    };
    let jl_dot_thd =
        cross * (terms.da * rate) + cross2 * (terms.db * rate) + thd.cross(&cross) * terms.b;
    let alpha = jl_thdd + jl_dot_thd;
    (terms.exp(&th) * reference, omega, alpha)
}

/// One sample of [`desired_orientation`] remembered with its time and R_ref.
#[derive(Clone, Copy, Debug)]
struct DesiredSample {
    time: f64,
    reference: Matrix3<f64>,
    value: (Matrix3<f64>, Vector3<f64>, Vector3<f64>),
}

/// The rotational reference model (`docs/controller.md` §5): eq. (26) with the position
/// difference x_d − x_m replaced by the log-map error of R_m against R_d,
/// `M_o(ω̇_d − ω̇_m) + B_o(ω_d − ω_m) + K_o log(R_d R_mᵀ) = τ_e`, per world axis (diagonal
/// gains). With R_m(0) = R_d(0), ω_m(0) = ω_d(0) and τ_e = 0 its solution is R_m = R_d; a
/// constant τ_e settles at K_o log(R_d R_mᵀ) = τ_e.
///
/// One model follows one trajectory θ_d (the `trajectory` argument of every call): each
/// [`ReferenceOrientation::advance`] remembers R_d, ω_d, ω̇_d at its end time t + dt, which is
/// the next step's (and the controller's next tick's) t, and hands that sample back when asked
/// for exactly that time and R_ref — the same numbers, like
/// [`crate::trajectory::TrajectorySampler`]. Equality compares the state, not that sample.
#[derive(Clone, Copy, Debug)]
pub struct ReferenceOrientation {
    pub gains: [ImpedanceGains; 3],
    /// R_m (world).
    pub rotation: Matrix3<f64>,
    /// ω_m (world).
    pub velocity: Vector3<f64>,
    /// The desired orientation at the end of the last step.
    desired: DesiredSample,
    /// θ_d is constant ([`AxisTrajectory::is_constant`] on all three components): every
    /// sample of it for one R_ref is the same numbers, whatever the time.
    constant: bool,
}

impl PartialEq for ReferenceOrientation {
    fn eq(&self, other: &Self) -> bool {
        self.gains == other.gains
            && self.rotation == other.rotation
            && self.velocity == other.velocity
    }
}

impl ReferenceOrientation {
    /// Starts at rest at R_m = R_d(t0).
    pub fn new(
        gains: [ImpedanceGains; 3],
        trajectory: &[AxisTrajectory],
        reference: &Matrix3<f64>,
        t0: f64,
    ) -> Self {
        let value = desired_orientation(trajectory, reference, t0);
        Self {
            gains,
            rotation: value.0,
            velocity: Vector3::zeros(),
            desired: DesiredSample {
                time: t0,
                reference: *reference,
                value,
            },
            constant: trajectory.iter().all(AxisTrajectory::is_constant),
        }
    }

    /// [`desired_orientation`] at t: the remembered sample if it is of exactly t (or of any
    /// time, for a constant θ_d) and R_ref.
    #[inline]
    fn desired_at(
        &self,
        trajectory: &[AxisTrajectory],
        reference: &Matrix3<f64>,
        t: f64,
    ) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let d = &self.desired;
        if (d.time == t || self.constant) && d.reference == *reference {
            d.value
        } else {
            desired_orientation(trajectory, reference, t)
        }
    }

    /// ω̇_m at t for the state (R, ω) and the torque τ_e (world).
    pub fn acceleration(
        &self,
        trajectory: &[AxisTrajectory],
        reference: &Matrix3<f64>,
        t: f64,
        rotation: &Matrix3<f64>,
        velocity: &Vector3<f64>,
        torque: &Vector3<f64>,
    ) -> Vector3<f64> {
        let desired = self.desired_at(trajectory, reference, t);
        self.acceleration_at(&desired, rotation, velocity, torque)
    }

    /// [`ReferenceOrientation::acceleration`] for the desired sample `(R_d, ω_d, ω̇_d)` at that
    /// time.
    #[inline]
    fn acceleration_at(
        &self,
        desired: &(Matrix3<f64>, Vector3<f64>, Vector3<f64>),
        rotation: &Matrix3<f64>,
        velocity: &Vector3<f64>,
        torque: &Vector3<f64>,
    ) -> Vector3<f64> {
        let (r_d, w_d, a_d) = desired;
        let err = so3::log(&(r_d * rotation.transpose()));
        Vector3::from_fn(|k, _| {
            let g = &self.gains[k];
            a_d[k]
                + (g.damping * (w_d[k] - velocity[k]) + g.stiffness * err[k] - torque[k]) / g.mass
        })
    }

    /// Advances (R_m, ω_m) over [t, t + dt] with τ_e held, by fourth-order Runge–Kutta–Munthe-Kaas:
    /// classical RK4 in the local coordinates ξ of R = exp(ξ) R_m(t), ξ̇ = J_l(ξ)⁻¹ ω, so that
    /// R_m stays a rotation exactly. The desired orientation is evaluated once per distinct
    /// stage time (the two middle stages share t + dt/2) and the one at t + dt is remembered.
    pub fn advance(
        &mut self,
        trajectory: &[AxisTrajectory],
        reference: &Matrix3<f64>,
        t: f64,
        dt: f64,
        torque: &Vector3<f64>,
    ) {
        let r0 = self.rotation;
        let w0 = self.velocity;
        let start = self.desired_at(trajectory, reference, t);
        let (mid, end) = if self.constant {
            (start, start)
        } else {
            (
                desired_orientation(trajectory, reference, t + 0.5 * dt),
                desired_orientation(trajectory, reference, t + dt),
            )
        };
        let stage = |xi: &Vector3<f64>, w: &Vector3<f64>, desired| {
            let r = so3::exp(xi) * r0;
            let xi_dot = so3::left_jacobian_inverse(xi) * w;
            let a = self.acceleration_at(desired, &r, w, torque);
            (xi_dot, a)
        };
        // the first stage at ξ = 0, where exp(ξ) and J_l(ξ)⁻¹ are exactly the identity
        // (`so3::tests::maps_at_zero_are_exactly_the_identity`): the same products with the
        // identity, without evaluating the two maps
        let (d1, a1) = {
            let identity = Matrix3::identity();
            let r = identity * r0;
            (identity * w0, self.acceleration_at(&start, &r, &w0, torque))
        };
        let (xi2, w2) = (d1 * (0.5 * dt), w0 + a1 * (0.5 * dt));
        let (d2, a2) = stage(&xi2, &w2, &mid);
        let (xi3, w3) = (d2 * (0.5 * dt), w0 + a2 * (0.5 * dt));
        let (d3, a3) = stage(&xi3, &w3, &mid);
        let (xi4, w4) = (d3 * dt, w0 + a3 * dt);
        let (d4, a4) = stage(&xi4, &w4, &end);
        let xi = (d1 + d2 * 2.0 + d3 * 2.0 + d4) * (dt / 6.0);
        self.rotation = so3::exp(&xi) * r0;
        self.velocity = w0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0);
        self.desired = DesiredSample {
            time: t + dt,
            reference: *reference,
            value: end,
        };
    }
}

#[cfg(test)]
mod orientation_tests {
    use super::*;

    fn gains() -> [ImpedanceGains; 3] {
        [
            ImpedanceGains {
                mass: 0.5,
                damping: 40.0,
                stiffness: 100.0,
            },
            ImpedanceGains {
                mass: 0.4,
                damping: 30.0,
                stiffness: 80.0,
            },
            ImpedanceGains {
                mass: 0.6,
                damping: 50.0,
                stiffness: 120.0,
            },
        ]
    }

    fn reference() -> Matrix3<f64> {
        so3::exp(&Vector3::new(0.3, -0.8, 1.9))
    }

    #[test]
    fn free_motion_follows_a_tumbling_desired_orientation() {
        // θ_d changes direction (not a fixed-axis rotation), so ω_d needs J_l and J̇_l
        let traj = [
            AxisTrajectory::CosineBlend {
                from: 0.0,
                to: 0.6,
                start: 0.0,
                duration: 1.0,
            },
            AxisTrajectory::Sine {
                offset: 0.0,
                amplitude: 0.0,
                frequency_hz: 0.0,
                phase: 0.0,
            },
            AxisTrajectory::CosineBlend {
                from: 0.0,
                to: -0.9,
                start: 0.2,
                duration: 0.6,
            },
        ];
        let r_ref = reference();
        let mut model = ReferenceOrientation::new(gains(), &traj, &r_ref, 0.0);
        let dt = 1e-3;
        let mut worst: f64 = 0.0;
        // up to t = 0.2 s (the kink of axis 2's blend) the motion is smooth: R_m = R_d to
        // RK4's truncation, O(dt⁴)
        for k in 0..200 {
            let t = k as f64 * dt;
            model.advance(&traj, &r_ref, t, dt, &Vector3::zeros());
            let (r_d, _, _) = desired_orientation(&traj, &r_ref, t + dt);
            worst = worst.max(so3::log(&(r_d * model.rotation.transpose())).norm());
        }
        assert!(worst < 1e-10, "{worst}");
        assert!((model.rotation.transpose() * model.rotation - Matrix3::identity()).amax() < 1e-13);
    }

    /// The former matrix form: J_l and J̇_l as 3×3 matrices, exp(θ) R_ref.
    fn desired_matrix_form(
        trajectory: &[AxisTrajectory],
        reference: &Matrix3<f64>,
        t: f64,
    ) -> (Matrix3<f64>, Vector3<f64>, Vector3<f64>) {
        let (th, thd, thdd) = super::rotation_vector_samples(trajectory, t);
        let jl = so3::left_jacobian(&th);
        let omega = jl * thd;
        let alpha = jl * thdd + so3::left_jacobian_rate(&th, &thd) * thd;
        (so3::exp(&th) * reference, omega, alpha)
    }

    /// Tumbling θ_d(t) through both sides of the series switch (|θ| from 0 to about 2.6 rad).
    fn tumbling() -> [AxisTrajectory; 3] {
        [
            AxisTrajectory::CosineBlend {
                from: 0.0,
                to: 1.6,
                start: 0.0,
                duration: 1.0,
            },
            AxisTrajectory::Sine {
                offset: 0.02,
                amplitude: 0.9,
                frequency_hz: 0.7,
                phase: 0.3,
            },
            AxisTrajectory::CosineBlend {
                from: 0.0,
                to: -1.9,
                start: 0.2,
                duration: 0.6,
            },
        ]
    }

    /// The vector form of `desired_orientation` against the matrix form: R_d bit for bit, ω_d
    /// and ω̇_d to 1e-12 of their size, along a tumbling trajectory and at θ = 0.
    #[test]
    fn desired_orientation_matches_the_matrix_form() {
        let r_ref = reference();
        let zero = [
            AxisTrajectory::Constant { value: 0.0 },
            AxisTrajectory::Constant { value: 0.0 },
            AxisTrajectory::Constant { value: 0.0 },
        ];
        let (mut below, mut above) = (0, 0);
        for traj in [tumbling(), zero] {
            for k in 0..=1200 {
                let t = k as f64 * 1e-3;
                let (r, w, a) = desired_orientation(&traj, &r_ref, t);
                let (r0, w0, a0) = desired_matrix_form(&traj, &r_ref, t);
                assert_eq!(r, r0, "t = {t}");
                assert!(
                    (w - w0).amax() <= 1e-12 * (1.0 + w0.amax()),
                    "t = {t}: {w} vs {w0}"
                );
                assert!(
                    (a - a0).amax() <= 1e-12 * (1.0 + a0.amax()),
                    "t = {t}: {a} vs {a0}"
                );
                let phi = Vector3::from_fn(|i, _| traj[i].eval(t).0).norm();
                below += usize::from(phi < 0.1);
                above += usize::from(phi >= 0.1);
            }
        }
        assert!(
            below > 1200 && above > 900,
            "{below} below, {above} above the switch"
        );
    }

    /// The former `advance`: every stage evaluates the desired orientation afresh.
    fn advance_uncached(
        model: &mut ReferenceOrientation,
        trajectory: &[AxisTrajectory],
        reference: &Matrix3<f64>,
        t: f64,
        dt: f64,
        torque: &Vector3<f64>,
    ) {
        let r0 = model.rotation;
        let w0 = model.velocity;
        let m = *model;
        let stage = |xi: &Vector3<f64>, w: &Vector3<f64>, ts: f64| {
            let r = so3::exp(xi) * r0;
            let xi_dot = so3::left_jacobian_inverse(xi) * w;
            let desired = desired_orientation(trajectory, reference, ts);
            (xi_dot, m.acceleration_at(&desired, &r, w, torque))
        };
        let (d1, a1) = stage(&Vector3::zeros(), &w0, t);
        let (xi2, w2) = (d1 * (0.5 * dt), w0 + a1 * (0.5 * dt));
        let (d2, a2) = stage(&xi2, &w2, t + 0.5 * dt);
        let (xi3, w3) = (d2 * (0.5 * dt), w0 + a2 * (0.5 * dt));
        let (d3, a3) = stage(&xi3, &w3, t + 0.5 * dt);
        let (xi4, w4) = (d3 * dt, w0 + a3 * dt);
        let (d4, a4) = stage(&xi4, &w4, t + dt);
        let xi = (d1 + d2 * 2.0 + d3 * 2.0 + d4) * (dt / 6.0);
        model.rotation = so3::exp(&xi) * r0;
        model.velocity = w0 + (a1 + a2 * 2.0 + a3 * 2.0 + a4) * (dt / 6.0);
    }

    /// `advance` with its remembered desired sample is the uncached step bit for bit along a
    /// controller's time grid k·T (where k·T and (k − 1)·T + T sometimes differ, so both the
    /// remembered and the fresh branch run), under a varying torque; and `acceleration` at
    /// the next tick's t (what the controller asks of a copy) is the fresh evaluation's.
    #[test]
    fn remembered_desired_samples_change_nothing() {
        let traj = tumbling();
        let r_ref = reference();
        let mut a = ReferenceOrientation::new(gains(), &traj, &r_ref, 0.0);
        let mut b = a;
        let dt = 2e-4;
        let mut remembered = 0;
        for k in 0..6000 {
            let t = k as f64 * dt;
            let torque = Vector3::new((3.0 * t).sin(), 0.5, -(2.0 * t).cos()) * 0.8;
            remembered += usize::from(a.desired.time == t);
            let copy = a;
            let fresh = desired_orientation(&traj, &r_ref, t);
            assert_eq!(
                copy.acceleration(&traj, &r_ref, t, &a.rotation, &a.velocity, &torque),
                a.acceleration_at(&fresh, &a.rotation, &a.velocity, &torque),
                "t = {t}"
            );
            a.advance(&traj, &r_ref, t, dt, &torque);
            advance_uncached(&mut b, &traj, &r_ref, t, dt, &torque);
            assert_eq!(a.rotation, b.rotation, "t = {t}");
            assert_eq!(a.velocity, b.velocity, "t = {t}");
        }
        assert!(
            remembered > 1000 && remembered < 6000,
            "{remembered} remembered"
        );
    }

    /// For a constant θ_d (one sample serves every stage and tick) `advance` is the uncached
    /// step bit for bit too, also at R_ref = 1 and θ_d = 0, where exact zeros and their signs
    /// run through every product, and with a torque that is zero on some ticks.
    #[test]
    fn constant_desired_orientation_changes_nothing() {
        let cases = [
            ([0.2, -0.1, 0.4], reference()),
            ([0.0, 0.0, 0.0], Matrix3::identity()),
            ([0.0, -0.0, 0.7], Matrix3::identity()),
        ];
        for (values, r_ref) in cases {
            let traj = values.map(|value| AxisTrajectory::Constant { value });
            let mut a = ReferenceOrientation::new(gains(), &traj, &r_ref, 0.0);
            assert!(a.constant);
            let mut b = a;
            let dt = 2e-4;
            for k in 0..3000 {
                let t = k as f64 * dt;
                let torque = if k % 3 == 0 {
                    Vector3::zeros()
                } else {
                    Vector3::new((3.0 * t).sin(), 0.0, -(2.0 * t).cos()) * 0.8
                };
                let fresh = desired_orientation(&traj, &r_ref, t);
                assert_eq!(
                    a.acceleration(&traj, &r_ref, t, &a.rotation, &a.velocity, &torque),
                    a.acceleration_at(&fresh, &a.rotation, &a.velocity, &torque),
                    "t = {t}"
                );
                a.advance(&traj, &r_ref, t, dt, &torque);
                advance_uncached(&mut b, &traj, &r_ref, t, dt, &torque);
                let bits = |m: Matrix3<f64>| m.map(f64::to_bits);
                assert_eq!(bits(a.rotation), bits(b.rotation), "t = {t}");
                assert_eq!(a.velocity.map(f64::to_bits), b.velocity.map(f64::to_bits));
            }
        }
    }

    #[test]
    fn constant_torque_settles_at_the_stiffness_offset() {
        let traj = [
            AxisTrajectory::Constant { value: 0.2 },
            AxisTrajectory::Constant { value: -0.1 },
            AxisTrajectory::Constant { value: 0.4 },
        ];
        let r_ref = reference();
        let mut model = ReferenceOrientation::new(gains(), &traj, &r_ref, 0.0);
        let torque = Vector3::new(3.0, -2.0, 1.5);
        let dt = 1e-3;
        // slowest pole ≈ −K/B = −2.5 s⁻¹: after 20 s the transient is e⁻⁵⁰
        for k in 0..20_000 {
            model.advance(&traj, &r_ref, k as f64 * dt, dt, &torque);
        }
        let (r_d, _, _) = desired_orientation(&traj, &r_ref, 20.0);
        let err = so3::log(&(r_d * model.rotation.transpose()));
        let g = gains();
        for k in 0..3 {
            assert!(
                (g[k].stiffness * err[k] - torque[k]).abs() < 1e-9,
                "{k}: {err:?}"
            );
        }
    }
}
