//! Seeded measurement noise: a [`Controller`] wrapper that adds zero-mean Gaussian noise to the
//! [`Measurement`] before the wrapped law sees it. The plant, and everything recorded from it,
//! stays exact; only the controller's view is perturbed.
//!
//! The generator is SplitMix64 (Steele, Lea & Flood, OOPSLA 2014) with the Box–Muller
//! transform: a few lines, no allocation, and the same stream on every platform, so a seeded
//! run is reproducible bit for bit.

use crate::{ControlError, Controller, Estimates, Measurement, Signals};

/// Standard deviations of the noise (0 = none) and the seed of the stream.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct NoiseConfig {
    /// On each q_i (rad or m).
    pub q: f64,
    /// On each q̇_i (rad/s or m/s).
    pub qd: f64,
    /// On each armature current I_a,i (A).
    pub current: f64,
    /// On each world component of F_e (N).
    pub force: f64,
    pub seed: u64,
}

/// SplitMix64 with a Box–Muller Gaussian (the second value of each pair is kept).
#[derive(Clone, Debug)]
pub struct Gaussian {
    state: u64,
    spare: Option<f64>,
}

impl Gaussian {
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1]: 53 random bits, never 0 (so ln u is finite).
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal sample.
    pub fn sample(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f64::consts::TAU * u2).sin_cos();
        self.spare = Some(r * s);
        r * c
    }
}

/// `inner` fed with noisy measurements.
pub struct NoisyController<C> {
    inner: C,
    cfg: NoiseConfig,
    rng: Gaussian,
    q: Vec<f64>,
    qd: Vec<f64>,
    current: Vec<f64>,
}

impl<C: Controller> NoisyController<C> {
    pub fn new(inner: C, cfg: NoiseConfig) -> Self {
        let n = inner.num_joints();
        Self {
            inner,
            cfg,
            rng: Gaussian::new(cfg.seed),
            q: vec![0.0; n],
            qd: vec![0.0; n],
            current: vec![0.0; n],
        }
    }

    pub fn inner(&self) -> &C {
        &self.inner
    }
}

fn perturb(rng: &mut Gaussian, std: f64, exact: &[f64], out: &mut [f64]) {
    for (o, x) in out.iter_mut().zip(exact) {
        *o = if std > 0.0 {
            x + std * rng.sample()
        } else {
            *x
        };
    }
}

impl<C: Controller> Controller for NoisyController<C> {
    fn num_joints(&self) -> usize {
        self.inner.num_joints()
    }

    fn period(&self) -> f64 {
        self.inner.period()
    }

    fn update(&mut self, m: &Measurement<'_>, voltages: &mut [f64]) -> Result<(), ControlError> {
        perturb(&mut self.rng, self.cfg.q, m.q, &mut self.q);
        perturb(&mut self.rng, self.cfg.qd, m.qd, &mut self.qd);
        perturb(
            &mut self.rng,
            self.cfg.current,
            m.current,
            &mut self.current,
        );
        let mut force = m.contact_force;
        let exact = m.contact_force;
        perturb(&mut self.rng, self.cfg.force, &exact, &mut force);
        let noisy = Measurement {
            time: m.time,
            q: &self.q,
            qd: &self.qd,
            current: &self.current,
            contact_force: force,
        };
        self.inner.update(&noisy, voltages)
    }

    fn signals(&self) -> &Signals {
        self.inner.signals()
    }

    fn set_signals_wanted(&mut self, wanted: bool) {
        self.inner.set_signals_wanted(wanted)
    }
}

impl<C: Estimates> Estimates for NoisyController<C> {
    fn parameter_names(&self) -> &[String] {
        self.inner.parameter_names()
    }
    fn parameter_estimates(&self) -> &[f64] {
        self.inner.parameter_estimates()
    }
    fn eta_estimate(&self) -> f64 {
        self.inner.eta_estimate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gaussian_has_unit_variance_and_zero_mean() {
        // 2·10⁵ samples: the standard error of the mean is 2.2e-3, of the variance 3.2e-3.
        let mut g = Gaussian::new(7);
        let n = 200_000;
        let (mut sum, mut sum2) = (0.0, 0.0);
        for _ in 0..n {
            let z = g.sample();
            sum += z;
            sum2 += z * z;
        }
        let mean = sum / n as f64;
        let var = sum2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "mean {mean}");
        assert!((var - 1.0).abs() < 0.015, "variance {var}");
    }

    #[test]
    fn the_stream_depends_only_on_the_seed() {
        let a: Vec<f64> = {
            let mut g = Gaussian::new(42);
            (0..5).map(|_| g.sample()).collect()
        };
        let mut g = Gaussian::new(42);
        let b: Vec<f64> = (0..5).map(|_| g.sample()).collect();
        assert_eq!(a, b);
        let mut h = Gaussian::new(43);
        assert_ne!(a[0], h.sample());
    }
}
