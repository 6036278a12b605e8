//! Energy conservation in free motion and base-parameter consistency on random models.

use mrimp_dynamics::aba::forward_dynamics;
use mrimp_dynamics::base_parameters::BaseParameters;
use mrimp_dynamics::energy::mechanical_energy;
use mrimp_dynamics::random::{random_model, random_state, rng, RandomModelSpec};
use mrimp_dynamics::regressor::{
    inertial_parameters, regressor, voltage_parameters, voltage_regressor,
};
use mrimp_dynamics::{Data, Model};
use nalgebra::DMatrix;

/// One classical RK4 step of the free (τ = 0) dynamics, state (q, q̇).
fn rk4_step(model: &Model, data: &mut Data, q: &mut [f64], qd: &mut [f64], dt: f64) {
    let n = model.nv();
    let zero = vec![0.0; n];
    let acc = |q: &[f64], qd: &[f64], data: &mut Data| -> Vec<f64> {
        forward_dynamics(model, data, q, qd, &zero)
            .as_slice()
            .to_vec()
    };
    let k1v = qd.to_vec();
    let k1a = acc(q, qd, data);
    let mid = |x: &[f64], k: &[f64], h: f64| -> Vec<f64> {
        x.iter().zip(k).map(|(a, b)| a + h * b).collect()
    };
    let q2 = mid(q, &k1v, dt / 2.0);
    let v2 = mid(qd, &k1a, dt / 2.0);
    let k2a = acc(&q2, &v2, data);
    let q3 = mid(q, &v2, dt / 2.0);
    let v3 = mid(qd, &k2a, dt / 2.0);
    let k3a = acc(&q3, &v3, data);
    let q4 = mid(q, &v3, dt);
    let v4 = mid(qd, &k3a, dt);
    let k4a = acc(&q4, &v4, data);
    for i in 0..n {
        q[i] += dt / 6.0 * (k1v[i] + 2.0 * v2[i] + 2.0 * v3[i] + v4[i]);
        qd[i] += dt / 6.0 * (k1a[i] + 2.0 * k2a[i] + 2.0 * k3a[i] + k4a[i]);
    }
}

#[test]
fn energy_is_conserved_in_free_motion_under_gravity() {
    // RK4 at dt = 1e-4 s over 0.5 s: the integrator's own drift is far below the tolerance,
    // so a wrong term in D, C, G, the armature or ABA shows up as a relative change ≫ 1e-9.
    for (n, seed) in [(1, 1u64), (2, 2), (5, 3), (7, 4)] {
        let spec = RandomModelSpec {
            joints: n,
            branching: 0.3,
            prismatic: 0.2,
            distinct_drives: true,
        };
        let model = random_model(spec, seed);
        let mut data = Data::new(&model);
        let (mut q, mut qd, _) = random_state(&model, &mut rng(seed));
        let e0 = mechanical_energy(&model, &mut data, &q, &qd);
        let scale = 1.0 + e0.abs();
        let mut worst: f64 = 0.0;
        for _ in 0..5000 {
            rk4_step(&model, &mut data, &mut q, &mut qd, 1e-4);
            let e = mechanical_energy(&model, &mut data, &q, &qd);
            worst = worst.max((e - e0).abs() / scale);
        }
        assert!(
            worst < 1e-9,
            "{}: relative energy drift {worst}",
            model.name()
        );
    }
}

#[test]
fn base_regressor_reproduces_full_regressor() {
    for (n, seed) in [(1, 11u64), (3, 12), (6, 13), (7, 14), (12, 15)] {
        let spec = RandomModelSpec {
            joints: n,
            branching: 0.3,
            prismatic: 0.2,
            distinct_drives: seed % 2 == 0,
        };
        let model = random_model(spec, seed);
        let mut data = Data::new(&model);
        let inertial = BaseParameters::inertial(&model, 30, seed);
        let voltage = BaseParameters::voltage(&model, 30, seed);
        let regrouped = BaseParameters::voltage_regrouped(&model, 30, seed);
        assert_eq!(
            regrouped.rank(),
            voltage.rank(),
            "{}: rank depends on the method",
            model.name()
        );
        assert!(inertial.rank() < model.num_inertial_parameters());
        let pi = inertial_parameters(&model);
        let p = voltage_parameters(&model);
        let beta = inertial.base_values(&pi);
        let beta_v = voltage.base_values(&p);
        let mut r = rng(seed + 99);
        for _ in 0..5 {
            let (q, qd, qdd) = random_state(&model, &mut r);
            let y = regressor(&model, &mut data, &q, &qd, &qdd).clone();
            let mut yb = DMatrix::zeros(n, inertial.rank());
            inertial.reduce_into(&y, &mut yb);
            let err = (&y * &pi - yb * &beta).amax() / (1.0 + (&y * &pi).amax());
            assert!(
                err < 1e-9,
                "{}: inertial base regressor off by {err}",
                model.name()
            );
            let yv = voltage_regressor(&model, &mut data, &q, &qd, &qd, &qdd).clone();
            let mut yvb = DMatrix::zeros(n, voltage.rank());
            voltage.reduce_into(&yv, &mut yvb);
            let err = (&yv * &p - yvb * &beta_v).amax() / (1.0 + (&yv * &p).amax());
            assert!(
                err < 1e-9,
                "{}: voltage base regressor off by {err}",
                model.name()
            );
            let mut yrb = DMatrix::zeros(n, regrouped.rank());
            regrouped.reduce_into(&yv, &mut yrb);
            let err =
                (&yv * &p - yrb * regrouped.base_values(&p)).amax() / (1.0 + (&yv * &p).amax());
            assert!(
                err < 1e-8,
                "{}: regrouped base regressor off by {err}",
                model.name()
            );
        }
    }
}
