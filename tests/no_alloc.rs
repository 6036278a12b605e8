//! No allocation in the closed loop: the paper's controller and the plant over 10 000 control
//! ticks, on the two-link arm (wall scenario) and on the 7-joint Panda, counted by a global
//! allocator.

use mrimp_contact::{ContactLaw, EnvShape, Environment, ToolShape};
use mrimp_control::{
    AxisTrajectory, ImpedanceConfig, ImpedanceController, ImpedanceGains, Leakage, TaskSpace,
    Variant,
};
use mrimp_dynamics::base_parameters::BaseParameters;
#[path = "support/setup.rs"]
mod setup;

use mrimp_sim::{Disturbance, Plant};
use nalgebra::{Point3, Vector3};

#[path = "support/counting_alloc.rs"]
mod counting_alloc;
use counting_alloc::count;

#[test]
fn the_counter_sees_allocations() {
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 64]))) >= 1);
}

#[test]
fn ten_thousand_closed_loop_ticks_of_the_wall_scenario_allocate_nothing() {
    let f = setup::scenario("wall");
    let robot = setup::robot("two_link");
    let s = mrimp::setup::build(&f, &robot.model).unwrap_or_else(|e| panic!("{e}"));
    let mut ctrl =
        ImpedanceController::new(s.model.clone(), s.controller).unwrap_or_else(|e| panic!("{e}"));
    let plant = Plant::new(s.model, s.environment, s.tool_frame, s.tool, s.disturbances)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut sim = setup::at_rest(plant, s.q0, 2);
    // warm up into contact (the wall is reached at ≈ 2.8 s), then count 10 000 ticks
    for _ in 0..28_000 {
        sim.step_tick(&mut ctrl).unwrap_or_else(|e| panic!("{e}"));
    }
    let n = count(|| {
        for _ in 0..10_000 {
            if let Err(e) = sim.step_tick(&mut ctrl) {
                panic!("{e}");
            }
        }
    });
    assert!(
        sim.last_contact().count > 0,
        "the counted ticks should include contact"
    );
    assert_eq!(n, 0, "{n} allocations in 10 000 ticks");
}

#[test]
fn ten_thousand_closed_loop_ticks_on_the_panda_allocate_nothing() {
    let robot = setup::robot("panda");
    let model = robot.model;
    let n = model.nv();
    let frame = model
        .frame_index("panda_hand_tcp")
        .unwrap_or_else(|| panic!("no tcp frame"));
    let q0 = vec![0.0, -0.5, 0.0, -2.0, 0.0, 1.6, 0.8];
    let mut data = mrimp_dynamics::Data::new(&model);
    mrimp_dynamics::kinematics::forward_kinematics(&model, &mut data, &q0);
    let x0 = mrimp_dynamics::kinematics::frame_placement(&model, &data, frame).trans;
    let parameters = BaseParameters::voltage_regrouped(&model, 60, 1);
    let p = parameters.rank();
    let cfg = ImpedanceConfig {
        variant: Variant::Consistent,
        period: 1e-4,
        task: TaskSpace {
            frame,
            axes: vec![0, 1, 2],
        },
        trajectory: (0..3)
            .map(|a| AxisTrajectory::CosineBlend {
                from: x0[a],
                to: x0[a] + if a == 0 { 0.1 } else { 0.0 },
                start: 0.0,
                duration: 1.0,
            })
            .collect(),
        impedance: vec![
            ImpedanceGains {
                mass: 5.4,
                damping: 1500.0,
                stiffness: 500.0
            };
            3
        ],
        k1: vec![50.0; 3],
        k2: vec![2.0; 3],
        gamma: vec![0.001; p],
        gamma_eta: 0.1,
        sigma: 0.2,
        delta: 0.1,
        epsilon: 1e-3,
        gamma_f: 0.8,
        sigma_f: 0.55,
        initial_parameter_scale: 1.0,
        initial_parameter_scales: Vec::new(),
        parameters,
        jacobian_damping: 0.05,
        saturate: true,
        fuzzy_enabled: true,
        adaptation_enabled: true,
        robust_enabled: true,
        leakage: Leakage::default(),
        projection: None,
    };
    let mut ctrl = ImpedanceController::new(model.clone(), cfg).unwrap_or_else(|e| panic!("{e}"));
    let mut env = Environment::new();
    let wall = EnvShape::half_space(
        Point3::new(x0.x + 0.05, 0.0, 0.0),
        Vector3::new(-1.0, 0.0, 0.0),
    )
    .unwrap_or_else(|e| panic!("{e}"));
    env.push(
        wall,
        ContactLaw::spring(1e4).unwrap_or_else(|e| panic!("{e}")),
    );
    let plant = Plant::new(
        model,
        env,
        frame,
        ToolShape::point(),
        vec![Disturbance::None; n],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let mut sim = setup::at_rest(plant, q0, 1);
    for _ in 0..100 {
        sim.step_tick(&mut ctrl).unwrap_or_else(|e| panic!("{e}"));
    }
    let count = count(|| {
        for _ in 0..10_000 {
            if let Err(e) = sim.step_tick(&mut ctrl) {
                panic!("{e}");
            }
        }
    });
    assert_eq!(count, 0, "{count} allocations in 10 000 ticks");
}

/// Link contacts on (the shipped three-link scenario: the upper arm on its obstacle ball, the
/// tool on its own ball): 5 000 ticks in link contact (10 000 substeps) allocate nothing.
#[test]
fn five_thousand_ticks_with_link_contacts_allocate_nothing() {
    let f = setup::scenario("three_link_link_contact");
    let robot = setup::robot("three_link");
    let s = mrimp::setup::build_with_collisions(&f, &robot.model, &robot.collisions)
        .unwrap_or_else(|e| panic!("{e}"));
    let links = s
        .link_contacts
        .unwrap_or_else(|| panic!("link contacts are on"));
    let mut ctrl =
        ImpedanceController::new(s.model.clone(), s.controller).unwrap_or_else(|e| panic!("{e}"));
    let plant = Plant::new(s.model, s.environment, s.tool_frame, s.tool, s.disturbances)
        .and_then(|p| p.with_link_contacts(links))
        .unwrap_or_else(|e| panic!("{e}"));
    let mut sim = setup::at_rest(plant, s.q0, 2);
    // the upper arm meets its obstacle at ≈ 0.83 s (control period 2e-4 s)
    for _ in 0..4_500 {
        sim.step_tick(&mut ctrl).unwrap_or_else(|e| panic!("{e}"));
    }
    let n = count(|| {
        for _ in 0..5_000 {
            if let Err(e) = sim.step_tick(&mut ctrl) {
                panic!("{e}");
            }
        }
    });
    let mut ws = sim.plant().workspace();
    let _ = sim
        .plant()
        .derivative(&mut ws, sim.time(), &sim.state(), &[0.0; 3])
        .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        ws.link_contacts().count() > 0,
        "the counted ticks should end in link contact"
    );
    assert_eq!(n, 0, "{n} allocations in 5 000 ticks with link contacts");
}
