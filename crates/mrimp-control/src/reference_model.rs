//! The impedance reference model, eqs. (24)–(26), one decoupled axis per task coordinate:
//! `M_R (ẍ_d − ẍ_m) + B_R (ẋ_d − ẋ_m) + K_R (x_d − x_m) = F_e`.

use crate::trajectory::AxisTrajectory;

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
        let (x_d, xd_d, xdd_d) = trajectory.eval(t);
        let g = &self.gains;
        xdd_d + (g.damping * (xd_d - xd) + g.stiffness * (x_d - x) - force) / g.mass
    }

    /// Advances (x_m, ẋ_m) from t to t + dt by classical RK4 with F_e held (zero-order hold,
    /// like the voltages).
    pub fn advance(&mut self, trajectory: &AxisTrajectory, t: f64, dt: f64, force: f64) {
        let (x, v) = (self.position, self.velocity);
        let a1 = self.acceleration(trajectory, t, x, v, force);
        let (x2, v2) = (x + 0.5 * dt * v, v + 0.5 * dt * a1);
        let a2 = self.acceleration(trajectory, t + 0.5 * dt, x2, v2, force);
        let (x3, v3) = (x + 0.5 * dt * v2, v + 0.5 * dt * a2);
        let a3 = self.acceleration(trajectory, t + 0.5 * dt, x3, v3, force);
        let (x4, v4) = (x + dt * v3, v + dt * a3);
        let a4 = self.acceleration(trajectory, t + dt, x4, v4, force);
        self.position = x + dt / 6.0 * (v + 2.0 * v2 + 2.0 * v3 + v4);
        self.velocity = v + dt / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
