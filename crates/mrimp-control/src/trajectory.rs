//! Desired task-space trajectories x_d(t): a small typed vocabulary instead of code.

use mrimp_dynamics::trig::sin_cos;
use std::f64::consts::PI;

/// One coordinate of x_d(t) with its first two derivatives.
#[derive(Clone, Debug, PartialEq)]
pub enum AxisTrajectory {
    /// x_d = value.
    Constant { value: f64 },
    /// Half-cosine blend from `from` to `to` over [start, start + duration), constant outside
    /// (right-continuous: at `start` the acceleration already has its blend value):
    /// `x_d = from + (to − from)(1 − cos(π (t − start)/duration))/2`. Eq. (77) is
    /// `CosineBlend { from: 0, to: 1.3, start: 0, duration: 3 }`.
    CosineBlend {
        from: f64,
        to: f64,
        start: f64,
        duration: f64,
    },
    /// Piecewise linear through `(time, value)` knots (times increasing), constant before the
    /// first and after the last; the acceleration is zero between knots.
    Linear { knots: Vec<(f64, f64)> },
    /// `offset + amplitude·sin(2π f t + phase)`.
    Sine {
        offset: f64,
        amplitude: f64,
        frequency_hz: f64,
        phase: f64,
    },
}

impl AxisTrajectory {
    /// (x_d, ẋ_d, ẍ_d) at time t.
    ///
    /// Inlined up to the samples that need no arithmetic (a constant, a blend outside its
    /// interval: most of a run's ticks, sampled several times per tick by the reference
    /// model's RK4 stages); the rest is `AxisTrajectory::eval_moving`, the same numbers.
    #[inline]
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        match self {
            AxisTrajectory::Constant { value } => (*value, 0.0, 0.0),
            AxisTrajectory::CosineBlend {
                from,
                to,
                start,
                duration,
            } => {
                if t < *start {
                    (*from, 0.0, 0.0)
                } else if t >= start + duration {
                    (*to, 0.0, 0.0)
                } else {
                    self.eval_moving(t)
                }
            }
            _ => self.eval_moving(t),
        }
    }

    /// [`AxisTrajectory::eval`] of a blend inside its interval, a piecewise-linear or a sine
    /// trajectory (a call of its own: the trigonometry and the knot search).
    #[inline(never)]
    fn eval_moving(&self, t: f64) -> (f64, f64, f64) {
        match self {
            AxisTrajectory::Constant { value } => (*value, 0.0, 0.0),
            AxisTrajectory::CosineBlend {
                from,
                to,
                start,
                duration,
            } => {
                let w = PI / duration;
                let half = 0.5 * (to - from);
                let phase = w * (t - start);
                // the dynamics' sin_cos (within 2 ulp of libm) instead of libm's sincos
                let (sin, cos) = sin_cos(phase);
                (
                    from + half * (1.0 - cos),
                    half * w * sin,
                    half * w * w * cos,
                )
            }
            AxisTrajectory::Linear { knots } => {
                let Some(first) = knots.first() else {
                    return (0.0, 0.0, 0.0);
                };
                if t <= first.0 {
                    return (first.1, 0.0, 0.0);
                }
                for w in knots.windows(2) {
                    let ((t0, x0), (t1, x1)) = (w[0], w[1]);
                    if t < t1 {
                        let slope = (x1 - x0) / (t1 - t0);
                        return (x0 + slope * (t - t0), slope, 0.0);
                    }
                }
                let last = knots[knots.len() - 1];
                (last.1, 0.0, 0.0)
            }
            AxisTrajectory::Sine {
                offset,
                amplitude,
                frequency_hz,
                phase,
            } => {
                let w = 2.0 * PI * frequency_hz;
                let arg = w * t + phase;
                let (sin, cos) = sin_cos(arg);
                (
                    offset + amplitude * sin,
                    amplitude * w * cos,
                    -amplitude * w * w * sin,
                )
            }
        }
    }

    /// `(t_s, sample)` such that `eval(t)` is `sample` for every t ≥ t_s, the very numbers (a
    /// constant: t_s = −∞; a blend from start + duration, formed as `eval` forms it; a
    /// piecewise-linear trajectory from its last knot); `None` for a sine, which never settles.
    pub fn settled(&self) -> Option<(f64, (f64, f64, f64))> {
        match self {
            AxisTrajectory::Constant { value } => Some((f64::NEG_INFINITY, (*value, 0.0, 0.0))),
            AxisTrajectory::CosineBlend {
                to,
                start,
                duration,
                ..
            } => Some((start + duration, (*to, 0.0, 0.0))),
            AxisTrajectory::Linear { knots } => {
                knots.last().map(|&(time, value)| (time, (value, 0.0, 0.0)))
            }
            AxisTrajectory::Sine { .. } => None,
        }
    }

    /// Whether (x_d, ẋ_d, ẍ_d) are the same numbers at every t: a [`AxisTrajectory::Constant`]
    /// (a blend or a sine that happens not to move still goes through arithmetic on t, and so
    /// through signed zeros).
    pub fn is_constant(&self) -> bool {
        matches!(self, AxisTrajectory::Constant { .. })
    }

    /// Checks the parameters; the message names the problem.
    pub fn validate(&self) -> Result<(), String> {
        let finite = |x: f64, what: &str| {
            if x.is_finite() {
                Ok(())
            } else {
                Err(format!("{what} must be finite, got {x}"))
            }
        };
        match self {
            AxisTrajectory::Constant { value } => finite(*value, "value"),
            AxisTrajectory::CosineBlend {
                from,
                to,
                start,
                duration,
            } => {
                finite(*from, "from")?;
                finite(*to, "to")?;
                finite(*start, "start")?;
                if !(duration.is_finite() && *duration > 0.0) {
                    return Err(format!("duration must be positive, got {duration}"));
                }
                Ok(())
            }
            AxisTrajectory::Linear { knots } => {
                if knots.is_empty() {
                    return Err("knots must not be empty".into());
                }
                for (k, w) in knots.windows(2).enumerate() {
                    if w[1].0.is_nan() || w[1].0 <= w[0].0 {
                        return Err(format!("knot times must increase (knot {})", k + 1));
                    }
                }
                for &(t, x) in knots {
                    finite(t, "knot time")?;
                    finite(x, "knot value")?;
                }
                Ok(())
            }
            AxisTrajectory::Sine {
                offset,
                amplitude,
                frequency_hz,
                phase,
            } => {
                finite(*offset, "offset")?;
                finite(*amplitude, "amplitude")?;
                finite(*phase, "phase")?;
                if !(frequency_hz.is_finite() && *frequency_hz >= 0.0) {
                    return Err(format!("frequency_hz must be ≥ 0, got {frequency_hz}"));
                }
                Ok(())
            }
        }
    }
}

/// x_d of one axis on a run's time grid. The reference model's RK4 step (eq. 26) samples x_d
/// at t, t + T/2 and t + T, and one step's t + T is the next step's t: the sampler remembers
/// the sample it took ahead and hands it back when asked for exactly that time (the same
/// number — a grid `k·T` need not equal `(k − 1)·T + T`, about 30 % of the steps at
/// T = 10⁻⁴ s, and then it evaluates again): two evaluations per step instead of three on the
/// other steps, with the same values.
///
/// Built [`TrajectorySampler::for_trajectory`], it also knows when its trajectory has settled
/// ([`AxisTrajectory::settled`]; eq. 77's blend after t = 3 s) and from then on hands out the
/// settled sample without evaluating: most of a run's ticks (a constant axis, a blend after its
/// interval) cost one comparison per sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrajectorySampler {
    time: f64,
    sample: (f64, f64, f64),
    /// t_s and the sample from t_s on; NaN (no t compares ≥) when not known.
    settle_time: f64,
    settled: (f64, f64, f64),
}

impl Default for TrajectorySampler {
    fn default() -> Self {
        Self::new()
    }
}

impl TrajectorySampler {
    /// Nothing remembered yet.
    pub fn new() -> Self {
        Self {
            time: f64::NAN,
            sample: (f64::NAN, f64::NAN, f64::NAN),
            settle_time: f64::NAN,
            settled: (f64::NAN, f64::NAN, f64::NAN),
        }
    }

    /// Nothing remembered yet, and the settled sample of `trajectory`: every later call must
    /// pass this same trajectory.
    pub fn for_trajectory(trajectory: &AxisTrajectory) -> Self {
        let (settle_time, settled) = trajectory
            .settled()
            .unwrap_or((f64::NAN, (f64::NAN, f64::NAN, f64::NAN)));
        Self {
            settle_time,
            settled,
            ..Self::new()
        }
    }

    /// (x_d, ẋ_d, ẍ_d) at t, settled or evaluated (not remembered).
    #[inline]
    pub fn eval(&self, trajectory: &AxisTrajectory, t: f64) -> (f64, f64, f64) {
        if t >= self.settle_time {
            self.settled
        } else {
            trajectory.eval(t)
        }
    }

    /// (x_d, ẋ_d, ẍ_d) at t: the settled sample, or the remembered one if it was taken at
    /// exactly t.
    #[inline]
    pub fn at(&self, trajectory: &AxisTrajectory, t: f64) -> (f64, f64, f64) {
        if t >= self.settle_time {
            self.settled
        } else if self.time == t {
            self.sample
        } else {
            trajectory.eval(t)
        }
    }

    /// The settled sample if all three sample times of an RK4 step of eq. (26) from t,
    /// `t`, `t + dt/2` and `t + dt`, are at or after settling: with dt ≥ 0 the later two are
    /// not below t (rounding is monotonic), so one comparison answers for the three
    /// [`TrajectorySampler::at`], [`TrajectorySampler::eval`] and [`TrajectorySampler::ahead`]
    /// would make, with their numbers (and nothing to remember).
    #[inline]
    pub fn settled_over(&self, t: f64, dt: f64) -> Option<(f64, f64, f64)> {
        (t >= self.settle_time && dt >= 0.0).then_some(self.settled)
    }

    /// (x_d, ẋ_d, ẍ_d) at t, remembered for a later [`TrajectorySampler::at`] of the same t
    /// (a settled sample needs no remembering).
    #[inline]
    pub fn ahead(&mut self, trajectory: &AxisTrajectory, t: f64) -> (f64, f64, f64) {
        if t >= self.settle_time {
            return self.settled;
        }
        let sample = trajectory.eval(t);
        self.time = t;
        self.sample = sample;
        sample
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq_77_cosine_blend() {
        let x = AxisTrajectory::CosineBlend {
            from: 0.0,
            to: 1.3,
            start: 0.0,
            duration: 3.0,
        };
        for t in [0.0, 0.7, 1.5, 2.9, 3.0, 5.0] {
            let expected = if t < 3.0 {
                0.65 - 0.65 * (PI * t / 3.0).cos()
            } else {
                1.3
            };
            assert!((x.eval(t).0 - expected).abs() < 1e-15);
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let cases = [
            AxisTrajectory::CosineBlend {
                from: 0.2,
                to: -1.0,
                start: 0.5,
                duration: 2.0,
            },
            AxisTrajectory::Sine {
                offset: 0.1,
                amplitude: 0.3,
                frequency_hz: 0.7,
                phase: 0.2,
            },
            AxisTrajectory::Linear {
                knots: vec![(0.0, 0.0), (1.0, 2.0), (3.0, 1.0)],
            },
        ];
        let h = 1e-6;
        for traj in cases {
            for t in [0.8, 1.3, 2.2] {
                let (_, v, a) = traj.eval(t);
                let vp = traj.eval(t + h);
                let vm = traj.eval(t - h);
                assert!(
                    ((vp.0 - vm.0) / (2.0 * h) - v).abs() < 1e-7,
                    "{traj:?} at {t}"
                );
                assert!(
                    ((vp.1 - vm.1) / (2.0 * h) - a).abs() < 1e-5,
                    "{traj:?} at {t}"
                );
            }
        }
    }

    /// The sampler returns exactly what `eval` returns, remembered or not: on a grid k·T where
    /// `(k − 1)·T + T` and `k·T` sometimes differ in the last bit, and off the grid.
    #[test]
    fn sampler_returns_the_evaluated_samples() {
        let traj = AxisTrajectory::CosineBlend {
            from: 0.0,
            to: 1.3,
            start: 0.0,
            duration: 3.0,
        };
        let (mut sampler, period) = (TrajectorySampler::new(), 1e-4);
        let (mut reused, mut missed) = (0, 0);
        for k in 0..40_000u32 {
            let t = f64::from(k) * period;
            let expected = traj.eval(t);
            let (remembered, time) = (sampler.sample, sampler.time);
            assert_eq!(sampler.at(&traj, t), expected, "t = {t}");
            if time == t {
                assert_eq!(remembered, expected);
                reused += 1;
            } else {
                missed += 1;
            }
            assert_eq!(sampler.ahead(&traj, t + period), traj.eval(t + period));
        }
        // (on this grid about 30 % of the ticks have k·T ≠ (k − 1)·T + T)
        assert!(
            reused > 20_000 && missed > 0,
            "{reused} reused, {missed} evaluated"
        );
        assert_eq!(sampler.at(&traj, 0.5), traj.eval(0.5));
    }

    /// A sampler that knows the settled sample returns what `eval` returns, bit for bit, at,
    /// just before and after the settling time and on a run's grid through it, for every
    /// kind of trajectory (signed zeros included); a sine never settles.
    #[test]
    fn settled_samples_are_the_evaluated_samples() {
        let cases = [
            AxisTrajectory::Constant { value: -0.0 },
            AxisTrajectory::Constant { value: 1.3 },
            AxisTrajectory::CosineBlend {
                from: 0.0,
                to: 1.3,
                start: 0.0,
                duration: 3.0,
            },
            AxisTrajectory::CosineBlend {
                from: 0.4,
                to: -0.0,
                start: 0.1,
                duration: 0.2,
            },
            AxisTrajectory::Linear {
                knots: vec![(0.0, 0.0), (0.15, 2.0), (0.25, 1.0)],
            },
            AxisTrajectory::Linear {
                knots: vec![(0.2, 0.5)],
            },
            AxisTrajectory::Sine {
                offset: 0.1,
                amplitude: 0.3,
                frequency_hz: 0.7,
                phase: 0.2,
            },
        ];
        let bits = |x: (f64, f64, f64)| [x.0.to_bits(), x.1.to_bits(), x.2.to_bits()];
        for traj in &cases {
            let mut sampler = TrajectorySampler::for_trajectory(traj);
            let mut times: Vec<f64> = (0..4000).map(|k| f64::from(k) * 1e-4).collect();
            if let Some((ts, _)) = traj.settled() {
                if ts.is_finite() {
                    times.extend([ts.next_down(), ts, ts.next_up(), ts + 1.0]);
                }
            }
            times.extend([-1.0, 1e9, f64::INFINITY, f64::NEG_INFINITY]);
            for &t in &times {
                let expected = bits(traj.eval(t));
                assert_eq!(bits(sampler.eval(traj, t)), expected, "{traj:?} at {t}");
                assert_eq!(bits(sampler.at(traj, t)), expected, "{traj:?} at {t}");
                assert_eq!(
                    bits(sampler.ahead(traj, t + 1e-4)),
                    bits(traj.eval(t + 1e-4))
                );
                // one comparison for a whole RK4 step: the numbers of all three samples
                for dt in [1e-4, 0.0, 0.3, -1e-4, f64::NAN] {
                    let settled = sampler.settled_over(t, dt);
                    if let Some(s) = settled {
                        for ts in [t, t + 0.5 * dt, t + dt] {
                            assert_eq!(bits(s), bits(traj.eval(ts)), "{traj:?} at {t}, {dt}");
                        }
                    }
                    let expect_some = traj.settled().is_some_and(|(ts, _)| t >= ts) && dt >= 0.0;
                    assert_eq!(settled.is_some(), expect_some, "{traj:?} at {t}, {dt}");
                }
            }
        }
        assert!(cases[6].settled().is_none());
    }
}
