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
