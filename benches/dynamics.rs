//! Rigid-body benchmarks, comparable to Pinocchio's (docs/benchmarks.md): median time per call,
//! cycling through 256 random states within the joint limits (q̇ in [−2, 2], q̈ in [−5, 5]).

use divan::{black_box, Bencher};
use std::path::Path;

use mrimp_dynamics::random::{humanoid_tree, random_model, random_state, rng, RandomModelSpec};
use mrimp_dynamics::{aba, crba, regressor, rnea, Data, Model};

fn main() {
    divan::main();
}

const STATES: usize = 256;

struct Fixture {
    model: Model,
    states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)>,
}

fn fixture(name: &str) -> Fixture {
    let model = match name {
        "chain30" => random_model(RandomModelSpec::chain(30), 30),
        "humanoid44" => humanoid_tree(44),
        robot => {
            let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("robots/{robot}.urdf"));
            match mrimp_urdf::load_robot(&urdf, None, mrimp_urdf::DriveRequirement::IfPresent) {
                Ok(r) => r.model,
                Err(e) => panic!("benchmark robot: {e}"),
            }
        }
    };
    let mut r = rng(1);
    let states = (0..STATES).map(|_| random_state(&model, &mut r)).collect();
    Fixture { model, states }
}

const ROBOTS: &[&str] = &["two_link", "ur5", "panda", "chain30", "humanoid44"];

#[divan::bench(args = ROBOTS)]
fn rnea(b: Bencher, name: &str) {
    let f = fixture(name);
    let mut data = Data::new(&f.model);
    let mut k = 0;
    b.bench_local(|| {
        let (q, qd, qdd) = &f.states[k % STATES];
        k += 1;
        black_box(rnea::rnea(&f.model, &mut data, q, qd, qdd)[0])
    });
}

#[divan::bench(args = ROBOTS)]
fn mass_matrix(b: Bencher, name: &str) {
    let f = fixture(name);
    let mut data = Data::new(&f.model);
    let mut k = 0;
    b.bench_local(|| {
        let (q, _, _) = &f.states[k % STATES];
        k += 1;
        black_box(crba::mass_matrix(&f.model, &mut data, q)[(0, 0)])
    });
}

#[divan::bench(args = ROBOTS)]
fn forward_dynamics(b: Bencher, name: &str) {
    let f = fixture(name);
    let mut data = Data::new(&f.model);
    let mut k = 0;
    b.bench_local(|| {
        let (q, qd, tau) = &f.states[k % STATES];
        k += 1;
        black_box(aba::forward_dynamics(&f.model, &mut data, q, qd, tau)[0])
    });
}

#[divan::bench(args = ROBOTS)]
fn regressor_classical(b: Bencher, name: &str) {
    let f = fixture(name);
    let mut data = Data::new(&f.model);
    let mut k = 0;
    b.bench_local(|| {
        let (q, qd, qdd) = &f.states[k % STATES];
        k += 1;
        black_box(regressor::regressor(&f.model, &mut data, q, qd, qdd)[(0, 0)])
    });
}

#[divan::bench(args = ROBOTS)]
fn slotine_li_torque(b: Bencher, name: &str) {
    let f = fixture(name);
    let mut data = Data::new(&f.model);
    let mut k = 0;
    b.bench_local(|| {
        let (q, qd, qdd) = &f.states[k % STATES];
        let (_, qd_r, _) = &f.states[(k + 1) % STATES];
        k += 1;
        black_box(rnea::slotine_li(&f.model, &mut data, q, qd, qd_r, qdd)[0])
    });
}

#[divan::bench(args = ROBOTS)]
fn slotine_li_regressor(b: Bencher, name: &str) {
    let f = fixture(name);
    let mut data = Data::new(&f.model);
    let mut k = 0;
    b.bench_local(|| {
        let (q, qd, qdd) = &f.states[k % STATES];
        let (_, qd_r, _) = &f.states[(k + 1) % STATES];
        k += 1;
        black_box(regressor::slotine_li_regressor(&f.model, &mut data, q, qd, qd_r, qdd)[(0, 0)])
    });
}

#[divan::bench(args = ROBOTS)]
fn voltage_regressor(b: Bencher, name: &str) {
    let f = fixture(name);
    let mut data = Data::new(&f.model);
    let mut k = 0;
    b.bench_local(|| {
        let (q, qd, qdd) = &f.states[k % STATES];
        let (_, qd_r, _) = &f.states[(k + 1) % STATES];
        k += 1;
        black_box(regressor::voltage_regressor(&f.model, &mut data, q, qd, qd_r, qdd)[(0, 0)])
    });
}
