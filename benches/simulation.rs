//! Closed-loop benchmarks (docs/benchmarks.md): one control tick of the paper's controller, one
//! plant tick, and the whole 10 s wall scenario (CSV and JSON included, figures excluded).

use std::path::Path;

use divan::{black_box, Bencher};
use mrimp::scenario::{self, ScenarioFile};
use mrimp::setup;
use mrimp_control::{Controller, ImpedanceController, Measurement};
use mrimp_sim::{Plant, PlantState, Simulator};

fn main() {
    divan::main();
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn wall() -> (ScenarioFile, mrimp_dynamics::Model) {
    let f = scenario::load(&root().join("scenarios/wall.yaml")).unwrap_or_else(|e| panic!("{e}"));
    let robot = mrimp_urdf::load_robot(
        &root().join("robots/two_link.urdf"),
        None,
        mrimp_urdf::DriveRequirement::Required,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    (f, robot.model)
}

/// The controller's update alone, at states along a recorded wall run.
#[divan::bench]
fn controller_update(b: Bencher) {
    let (f, model) = wall();
    let s = setup::build(&f, &model).unwrap_or_else(|e| panic!("{e}"));
    let mut ctrl =
        ImpedanceController::new(s.model.clone(), s.controller).unwrap_or_else(|e| panic!("{e}"));
    let q = s.q0.clone();
    let (qd, current) = (vec![0.1, -0.2], vec![5.0, -1.0]);
    let mut v = vec![0.0; 2];
    let mut k = 0u64;
    b.bench_local(|| {
        let m = Measurement {
            time: k as f64 * 1e-4,
            q: &q,
            qd: &qd,
            current: &current,
            contact_force: [0.0; 3],
        };
        k += 1;
        ctrl.update(&m, &mut v).unwrap_or_else(|e| panic!("{e}"));
        black_box(v[0])
    });
}

/// One control tick of the closed loop: controller update + the plant's RK4 step.
#[divan::bench]
fn closed_loop_tick(b: Bencher) {
    let (f, model) = wall();
    let s = setup::build(&f, &model).unwrap_or_else(|e| panic!("{e}"));
    let mut ctrl =
        ImpedanceController::new(s.model.clone(), s.controller).unwrap_or_else(|e| panic!("{e}"));
    let plant = Plant::new(s.model, s.environment, s.tool_frame, s.tool, s.disturbances)
        .unwrap_or_else(|e| panic!("{e}"));
    let initial = PlantState {
        q: s.q0,
        qd: vec![0.0; 2],
        current: vec![0.0; 2],
    };
    let mut sim = Simulator::new(plant, initial, 1).unwrap_or_else(|e| panic!("{e}"));
    b.bench_local(|| {
        sim.step_tick(&mut ctrl).unwrap_or_else(|e| panic!("{e}"));
        black_box(sim.time())
    });
}

/// The reference scenario: 10 s at 10 kHz, recording every millisecond, CSV and JSON written
/// to a temporary directory (figures are timed separately: `mrimp run` prints the total).
#[divan::bench(sample_count = 10, sample_size = 1)]
fn wall_scenario_10s(b: Bencher) {
    let (f, model) = wall();
    let dir = std::env::temp_dir().join(format!("mrimp-bench-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    b.bench_local(|| {
        let r = mrimp::run::execute(&f, &model, |_| {}).unwrap_or_else(|e| panic!("{e}"));
        let mut csv = std::io::BufWriter::new(
            std::fs::File::create(dir.join("timeseries.csv")).unwrap_or_else(|e| panic!("{e}")),
        );
        r.record
            .write_csv(&mut csv)
            .unwrap_or_else(|e| panic!("{e}"));
        let json = serde_json::to_string(&r.summary).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(dir.join("summary.json"), json).unwrap_or_else(|e| panic!("{e}"));
        black_box(r.summary.steps)
    });
    let _ = std::fs::remove_dir_all(&dir);
}

/// One plant derivative evaluation on the Panda with its 7 links' collision shapes against a
/// floor and two balls (one touching the forearm, one clear): link contacts off, on, and on
/// without the broad phase (docs/benchmarks.md, "Link contacts").
#[divan::bench(args = ["off", "on", "on_no_broad_phase"])]
fn panda_derivative_link_contacts(b: Bencher, mode: &str) {
    use mrimp_contact::{ContactLaw, EnvShape, Environment, ToolShape};
    use nalgebra::{Point3, Vector3};
    let robot = mrimp_urdf::load_robot(
        &root().join("robots/panda.urdf"),
        None,
        mrimp_urdf::DriveRequirement::Required,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let model = robot.model;
    let n = model.nv();
    let q0 = [0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8];
    // The forearm cylinder's centre at q0, for placing a ball on it.
    let mut data = mrimp_dynamics::Data::new(&model);
    mrimp_dynamics::kinematics::forward_kinematics(&model, &mut data, &q0);
    let fore = data.world_x_body[4].transform_point(&Vector3::new(0.0, 0.0, -0.13));
    let mut env = Environment::new();
    let law = |k: f64| ContactLaw::new(k, 10.0).unwrap_or_else(|e| panic!("{e}"));
    let shape = |s: Result<EnvShape, _>| s.unwrap_or_else(|e| panic!("{e}"));
    env.push(
        shape(EnvShape::half_space(Point3::origin(), Vector3::z())),
        law(1e4),
    );
    env.push(
        shape(EnvShape::ball(
            0.1,
            Point3::from(fore + Vector3::new(0.0, 0.155, 0.0)),
        )),
        law(5e3),
    );
    env.push(
        shape(EnvShape::ball(0.1, Point3::new(-0.6, 0.6, 0.3))),
        law(5e3),
    );
    let shapes = robot
        .collisions
        .iter()
        .filter_map(|c| setup::link_shape_on_body(c).unwrap_or_else(|e| panic!("{e}")))
        .collect();
    let frame = model
        .frame_index("panda_hand_tcp")
        .unwrap_or_else(|| panic!("tcp"));
    let plant = Plant::new(
        model,
        env,
        frame,
        ToolShape::point(),
        vec![mrimp_sim::Disturbance::None; n],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let links = mrimp_sim::LinkContacts::new(shapes);
    let plant = match mode {
        "off" => Ok(plant),
        "on" => plant.with_link_contacts(links),
        _ => plant.with_link_contacts(links.with_broad_phase(false)),
    }
    .unwrap_or_else(|e| panic!("{e}"));
    let mut ws = plant.workspace();
    let mut z = vec![0.0; 3 * n];
    z[..n].copy_from_slice(&q0);
    z[n..2 * n].fill(0.1);
    let volts = vec![1.0; n];
    let mut dz = vec![0.0; 3 * n];
    plant
        .derivative_into(&mut ws, 0.0, &z, &volts, &mut dz)
        .unwrap_or_else(|e| panic!("{e}"));
    if mode != "off" {
        assert!(
            ws.link_contacts().count() > 0,
            "the forearm should touch its ball"
        );
    }
    b.bench_local(|| {
        plant
            .derivative_into(&mut ws, 0.0, black_box(&z), &volts, &mut dz)
            .unwrap_or_else(|e| panic!("{e}"));
        black_box(dz[n])
    });
}
