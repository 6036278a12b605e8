//! Closed-loop benchmarks (docs/benchmarks.md): one control tick of the paper's controller and
//! one RK4 substep of the plant on the two-link arm, UR5 and Panda, one closed-loop tick, the
//! whole 10 s wall scenario and a 10 s Panda contact run (CSV and JSON included, figures
//! excluded).

use std::path::Path;

use divan::{black_box, Bencher};
use mrimp::scenario::{self, ScenarioFile};
use mrimp::setup;
use mrimp_control::{Controller, ImpedanceController, Measurement};
use mrimp_sim::{Plant, PlantState, Rk4, Simulator};

fn main() {
    divan::main();
}

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// A scenario file and its robot.
fn load(scenario: &str, robot: &str) -> (ScenarioFile, mrimp_dynamics::Model) {
    let f =
        scenario::load(&root().join("scenarios").join(scenario)).unwrap_or_else(|e| panic!("{e}"));
    let robot = mrimp_urdf::load_robot(
        &root().join("robots").join(robot),
        None,
        mrimp_urdf::DriveRequirement::Required,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    (f, robot.model)
}

fn wall() -> (ScenarioFile, mrimp_dynamics::Model) {
    load("wall.yaml", "two_link.urdf")
}

/// The arms of the per-robot benchmarks and the contact scenario each one runs.
const ARMS: [&str; 3] = ["two_link", "ur5", "panda"];

fn arm(name: &str) -> (ScenarioFile, mrimp_dynamics::Model) {
    match name {
        "two_link" => wall(),
        "ur5" => load("ur5_tilted_plane.yaml", "ur5.urdf"),
        "panda" => load("panda_tilted_plane.yaml", "panda.urdf"),
        _ => panic!("unknown arm {name}"),
    }
}

/// A joint-space state near the scenario's start: q(0) + δ, q̇ and I_a of a moving arm.
fn state_near(q0: &[f64], k: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = q0.len();
    let wave = |i: usize, a: f64| a * ((i + k) as f64 * 0.7).sin();
    let q = (0..n).map(|i| q0[i] + wave(i, 0.01)).collect();
    let qd = (0..n).map(|i| wave(i + 1, 0.3)).collect();
    let current = (0..n).map(|i| wave(i + 2, 2.0)).collect();
    (q, qd, current)
}

/// One tick of the paper's controller (its `paper` or `consistent` variant as the scenario
/// says: two-link arm `wall.yaml`, m = n = 2; UR5 and Panda `*_tilted_plane.yaml`, position and
/// orientation, the Panda with its null-space posture term), measurement times advancing by T.
#[divan::bench(args = ARMS)]
fn controller_update(b: Bencher, arm_name: &str) {
    let (f, model) = arm(arm_name);
    let s = setup::build(&f, &model).unwrap_or_else(|e| panic!("{e}"));
    let mut ctrl = setup::control_law(
        &f,
        &s.model,
        s.controller,
        s.posture,
        s.manipulability_threshold,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let (q, qd, current) = state_near(&s.q0, 0);
    let mut v = vec![0.0; q.len()];
    let mut k = 0u64;
    let period = f.control_period;
    b.bench_local(|| {
        let m = Measurement {
            time: k as f64 * period,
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

/// One RK4 substep of the plant (four derivative evaluations: RNEA bias, D(q), Cholesky,
/// contact, armature circuits) with the voltage held, cycling through 64 states near q(0);
/// the contact scenarios' shapes are present but not touched at these states.
#[divan::bench(args = ARMS)]
fn plant_substep(b: Bencher, arm_name: &str) {
    let (f, model) = arm(arm_name);
    let s = setup::build(&f, &model).unwrap_or_else(|e| panic!("{e}"));
    let n = s.q0.len();
    let plant = Plant::new(s.model, s.environment, s.tool_frame, s.tool, s.disturbances)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut ws = plant.workspace();
    let states: Vec<Vec<f64>> = (0..64)
        .map(|k| {
            let (q, qd, current) = state_near(&s.q0, k);
            [q, qd, current].concat()
        })
        .collect();
    let voltage = vec![3.0; n];
    let h = f.control_period / f.substeps as f64;
    let mut rk4 = Rk4::new(3 * n);
    let mut z = vec![0.0; 3 * n];
    let mut k = 0usize;
    b.bench_local(|| {
        z.copy_from_slice(&states[k % states.len()]);
        k += 1;
        rk4.step(0.0, h, &mut z, |_, t, z, dz| {
            plant.derivative_into(&mut ws, t, z, &voltage, dz)
        })
        .unwrap_or_else(|e| panic!("{e}"));
        black_box(z[0])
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
    run_and_write(b, &f, &model, "wall");
}

/// A 10 s contact run of the 7-joint Panda: `scenarios/panda_tilted_plane.yaml` (5 kHz, one
/// RK4 step per tick, position + orientation task with the posture term, pressing on a
/// tilted plane) with its duration set to 10 s; CSV and JSON written, figures excluded.
#[divan::bench(sample_count = 3, sample_size = 1)]
fn panda_contact_10s(b: Bencher) {
    let (mut f, model) = arm("panda");
    f.duration = 10.0;
    run_and_write(b, &f, &model, "panda");
}

/// Runs `f` and writes its CSV and JSON into a temporary directory, per iteration, recording
/// what `mrimp run --no-plots` records (no fuzzy rule parameters unless the CSV takes them).
fn run_and_write(b: Bencher, f: &ScenarioFile, model: &mrimp_dynamics::Model, tag: &str) {
    let dir = std::env::temp_dir().join(format!("mrimp-bench-{tag}-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    b.bench_local(|| {
        let recording = mrimp::run::Recording {
            fuzzy_rules: f.record_fuzzy_rules,
        };
        let r = mrimp::run::execute_observed(f, model, &[], recording, |_| {}, |_| {})
            .unwrap_or_else(|e| panic!("{e}"));
        assert!(r.summary.status.finished, "{:?}", r.summary.status);
        let mut csv = std::io::BufWriter::new(
            std::fs::File::create(dir.join("timeseries.csv")).unwrap_or_else(|e| panic!("{e}")),
        );
        r.record
            .write_csv_where(
                &mut csv,
                mrimp::record::csv_column_filter(f.record_fuzzy_rules),
            )
            .unwrap_or_else(|e| panic!("{e}"));
        let json = serde_json::to_string(&r.summary).unwrap_or_else(|e| panic!("{e}"));
        std::fs::write(dir.join("summary.json"), json).unwrap_or_else(|e| panic!("{e}"));
        black_box(r.summary.steps)
    });
    let _ = std::fs::remove_dir_all(&dir);
}

/// One plant derivative evaluation on the Panda with its 7 links' collision shapes against a
/// floor and two balls (one touching the forearm, one clear): link contacts off, on, on with a
/// box in place of the touching ball, and on without the broad phase (docs/benchmarks.md,
/// "Link contacts").
#[divan::bench(args = ["off", "on", "on_box", "on_no_broad_phase"])]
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
    // A ball (closed form) or, for `on_box`, a box of the same half size (GJK/EPA against the
    // forearm's cylinder), centred 0.155 m from the forearm's axis point.
    let centre = fore + Vector3::new(0.0, 0.155, 0.0);
    let obstacle = if mode == "on_box" {
        EnvShape::cuboid(
            Vector3::repeat(0.1),
            nalgebra::Isometry3::translation(centre.x, centre.y, centre.z),
        )
    } else {
        EnvShape::ball(0.1, Point3::from(centre))
    };
    env.push(shape(obstacle), law(5e3));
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
        "on" | "on_box" => plant.with_link_contacts(links),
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
            "the forearm should touch its obstacle"
        );
    }
    b.bench_local(|| {
        plant
            .derivative_into(&mut ws, 0.0, black_box(&z), &volts, &mut dz)
            .unwrap_or_else(|e| panic!("{e}"));
        black_box(dz[n])
    });
}
