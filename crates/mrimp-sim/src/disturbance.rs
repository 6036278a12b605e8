//! External voltage disturbances φ(t) of eq. (3).
//!
//! Eq. (3) reads `v = R I_a + L İ_a + K_b r⁻¹ q̇ + φ(t)`, so the armature sees `v − φ(t)`:
//! a `+4 V` step *lowers* the effective armature voltage by 4 V (İ_a drops by `4 V / L`
//! at the onset). The paper's Simulation 1 applies a step at `t = 1.5 s` of about 10 % of
//! `u_max = 40 V`.
//!
//! A disturbance is evaluated at every Runge–Kutta stage time. Within a substep `[t, t + h)`
//! the last stage (at `t + h`) takes the left limit [`Disturbance::value_before`], so a step
//! whose `start` lies on a substep boundary (e.g. a multiple of the control period) is
//! integrated exactly: the substep ending at `start` sees 0, the one starting there sees the
//! full step. A step that switches strictly inside a substep is seen by the stages after its
//! onset (a local error in that one substep).

use std::f64::consts::TAU;

/// One joint's disturbance voltage φ_i(t) (V). Zero before `start`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Disturbance {
    /// φ = 0.
    #[default]
    None,
    /// φ = `amplitude` for `t ≥ start`, 0 before.
    Step {
        /// Height (V).
        amplitude: f64,
        /// Onset time (s).
        start: f64,
    },
    /// φ = `amplitude · sin(2π·frequency_hz·(t − start) + phase)` for `t ≥ start`, 0 before.
    Sine {
        /// Amplitude (V).
        amplitude: f64,
        /// Frequency (Hz).
        frequency_hz: f64,
        /// Phase at `t = start` (rad).
        phase: f64,
        /// Onset time (s).
        start: f64,
    },
}

impl Disturbance {
    /// φ(t) (V).
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        match *self {
            Disturbance::None => 0.0,
            Disturbance::Step { amplitude, start } => {
                if t >= start {
                    amplitude
                } else {
                    0.0
                }
            }
            Disturbance::Sine {
                amplitude,
                frequency_hz,
                phase,
                start,
            } => {
                if t >= start {
                    amplitude * (TAU * frequency_hz * (t - start) + phase).sin()
                } else {
                    0.0
                }
            }
        }
    }

    /// The left limit φ(t⁻) (V): as [`Disturbance::value`] except that at `t = start` it is
    /// still the value before the onset (0).
    #[inline]
    pub fn value_before(&self, t: f64) -> f64 {
        match *self {
            Disturbance::Step { start, .. } | Disturbance::Sine { start, .. } if t <= start => 0.0,
            _ => self.value(t),
        }
    }

    /// The one value φ takes at every RK4 stage time of the substep `[t0, t1]` (`value` at
    /// `t0 ≤ t < t1`, `value_before` at `t1`), when it is constant there: always for `None`,
    /// for a step that switched on at or before `t0` or switches at or after `t1`, for a sine
    /// not started before `t1`. None otherwise, and for an empty substep (`t1 ≤ t0`). Lets the
    /// simulator evaluate φ once per substep instead of at each of the four stages.
    #[inline]
    pub fn constant_over(&self, t0: f64, t1: f64) -> Option<f64> {
        // also None when either time is NaN
        let nonempty = t1 > t0;
        match *self {
            _ if !nonempty => None,
            Disturbance::None => Some(0.0),
            Disturbance::Step { amplitude, start } if start <= t0 => Some(amplitude),
            Disturbance::Step { start, .. } | Disturbance::Sine { start, .. } if start >= t1 => {
                Some(0.0)
            }
            _ => None,
        }
    }

    /// [`Disturbance::constant_over`] as three numbers `[from, value, zero_until]`: φ is
    /// `value` over `[t0, t1]` when `from ≤ t0`, else 0 when `zero_until ≥ t1`, else not
    /// constant (always for `t1 ≤ t0`). The same answers as `constant_over`, from
    /// comparisons on numbers instead of a match on the variant, for a caller that holds
    /// them per joint in an array ([`crate::plant::Plant`]'s held drive).
    pub(crate) fn held_thresholds(&self) -> [f64; 3] {
        match *self {
            // `−∞ ≤ t0` for every t0 below some t1
            Disturbance::None => [f64::NEG_INFINITY, 0.0, f64::NEG_INFINITY],
            Disturbance::Step { amplitude, start } => [start, amplitude, start],
            // never constant once started: `+∞ ≤ t0` fails for every t0 below some t1
            Disturbance::Sine { start, .. } => [f64::INFINITY, 0.0, start],
        }
    }

    /// Checks that every parameter is finite and the frequency is `≥ 0`; on failure names it.
    pub fn validate(&self) -> Result<(), String> {
        let fields: &[(&str, f64)] = match self {
            Disturbance::None => &[],
            Disturbance::Step { amplitude, start } => {
                &[("amplitude", *amplitude), ("start", *start)]
            }
            Disturbance::Sine {
                amplitude,
                frequency_hz,
                phase,
                start,
            } => {
                if frequency_hz.is_nan() || *frequency_hz < 0.0 {
                    return Err(format!("frequency_hz = {frequency_hz} must be >= 0"));
                }
                &[
                    ("amplitude", *amplitude),
                    ("frequency_hz", *frequency_hz),
                    ("phase", *phase),
                    ("start", *start),
                ]
            }
        };
        match fields.iter().find(|(_, v)| !v.is_finite()) {
            Some((name, v)) => Err(format!("{name} = {v} is not finite")),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `constant_over` against `value` and `value_before` at stage-like times, for steps and
    /// sines starting before, at, inside, at the end of and after the substep.
    #[test]
    fn constant_over_matches_the_stage_values() {
        let (t0, h) = (1.5, 1e-4);
        let t1 = t0 + h;
        let mut constant = 0;
        for start in [1.0, t0, t0 + 0.5 * h, t0 + 0.7 * h, t1, 2.0] {
            for d in [
                Disturbance::None,
                Disturbance::Step {
                    amplitude: 4.0,
                    start,
                },
                Disturbance::Sine {
                    amplitude: 2.0,
                    frequency_hz: 5.0,
                    phase: 0.5,
                    start,
                },
            ] {
                let stages = [
                    d.value(t0),
                    d.value(t0 + 0.5 * h),
                    d.value(t0 + 0.9 * h),
                    d.value_before(t1),
                ];
                match d.constant_over(t0, t1) {
                    Some(phi) => {
                        constant += 1;
                        assert!(stages.iter().all(|&v| v == phi), "{d:?}: {stages:?}");
                    }
                    None => assert!(
                        stages.iter().any(|&v| v != stages[0])
                            || matches!(d, Disturbance::Sine { .. }),
                        "{d:?} is constant, {stages:?}"
                    ),
                }
            }
        }
        assert_eq!(
            constant,
            6 + 4 + 2,
            "None always, steps out of (t0, t1), late sines"
        );
        assert_eq!(Disturbance::None.constant_over(t0, t0), None);
    }

    #[test]
    fn step_and_sine_values_and_left_limits() {
        let step = Disturbance::Step {
            amplitude: 4.0,
            start: 1.5,
        };
        assert_eq!(step.value(1.4999), 0.0);
        assert_eq!(step.value(1.5), 4.0);
        assert_eq!(step.value_before(1.5), 0.0);
        assert_eq!(step.value_before(1.5001), 4.0);
        let sine = Disturbance::Sine {
            amplitude: 2.0,
            frequency_hz: 5.0,
            phase: 0.5,
            start: 1.0,
        };
        assert_eq!(sine.value(0.99), 0.0);
        assert!((sine.value(1.0) - 2.0 * 0.5f64.sin()).abs() < 1e-15);
        assert_eq!(sine.value_before(1.0), 0.0);
        // A quarter period after the start: 2 sin(π/2 + 0.5).
        let v = sine.value(1.05);
        assert!((v - 2.0 * (std::f64::consts::FRAC_PI_2 + 0.5).sin()).abs() < 1e-12);
        assert_eq!(Disturbance::None.value(10.0), 0.0);
        assert!(Disturbance::Sine {
            amplitude: 1.0,
            frequency_hz: -1.0,
            phase: 0.0,
            start: 0.0
        }
        .validate()
        .is_err());
        assert!(step.validate().is_ok());
    }
}
