//! Physics of the plant: energy, power balance between eq. (2) and eq. (3), steady speed of a
//! driven joint, resting contact, the sign of the disturbance, voltage clipping.

mod support;

use mrimp_contact::{paper, Environment, ToolShape};
use mrimp_dynamics::energy::mechanical_energy;
use mrimp_dynamics::{Data, Drive, JointLimits};
use mrimp_sim::{Disturbance, Plant, PlantOptions, PlantState, Rk4, Simulator};
use nalgebra::Vector3;
use support::*;

/// Mechanical part alone: with K_b = B_m = 0, zero voltage and I_a(0) = 0, eq. (3) gives
/// İ_a = 0, so the currents stay exactly 0 and the arm (with its reflected rotor inertia) is a
/// free conservative system. Over 3 s at h = 1e-4 s (RK4, local error ~h⁵) the mechanical
/// energy must stay constant to 1e-9 relative, without and with gravity (then including the
/// potential energy).
#[test]
fn mechanical_energy_is_conserved_without_drive_losses() {
    let free = Drive {
        back_emf_constant: 0.0,
        rotor_damping: 0.0,
        ..table2_drive()
    };
    for gravity in [Vector3::zeros(), Vector3::new(0.0, -G, 0.0)] {
        let model = two_link_with(free, gravity, JointLimits::UNLIMITED);
        let ee = model.frame_index("ee").unwrap();
        let plant = Plant::new(
            model.clone(),
            Environment::new(),
            ee,
            ToolShape::point(),
            vec![],
        )
        .unwrap();
        let initial = PlantState {
            q: vec![0.3, 1.2],
            qd: vec![1.5, -2.0],
            current: vec![0.0, 0.0],
        };
        let mut data = Data::new(&model);
        let e0 = mechanical_energy(&model, &mut data, &initial.q, &initial.qd);
        let mut sim = Simulator::new(plant, initial, 10).unwrap();
        let mut controller = constant(vec![0.0, 0.0], 1e-3);
        let mut worst: f64 = 0.0;
        let mut max_current: f64 = 0.0;
        sim.run(&mut controller, 3.0, |r| {
            let e = mechanical_energy(&model, &mut data, r.q, r.qd);
            worst = worst.max((e - e0).abs() / e0.abs());
            max_current = max_current.max(r.current[0].abs()).max(r.current[1].abs());
        })
        .unwrap();
        assert_eq!(max_current, 0.0, "currents must stay exactly zero");
        assert!(
            worst < 1e-9,
            "gravity {gravity:?}: relative energy drift {worst:e}"
        );
    }
}

/// Power balance of the whole electromechanical plant in contact with the paper's wall:
///
/// ∫ (v − φ)·I dt = ∫ R I² dt + ∫ (B_m/r²) q̇² dt + Δ[½ L I² + E_mech + ½ K_e d²]
///
/// which holds because K_b = K_m (Table 2): the back-EMF power K_b r⁻¹ q̇ I of eq. (3) equals
/// the mechanical power K_m r⁻¹ I q̇ of eq. (2). A sign error between eqs. (2) and (3), in the
/// disturbance, in the rotor damping or in Jᵀ F_e breaks it by O(1). The integrals are carried
/// as extra RK4 states next to the plant's own, so the balance holds to the integrator's
/// accuracy (measured: 1.8e-7 relative at h = 0.1 ms, 2.0e-9 at h = 0.05 ms, i.e. RK4
/// truncation): 1e-8 of the input energy over 3 s with a PD voltage law (ZOH at 1 ms, h = 50 µs)
/// that presses the tool into the wall, a sine and a step disturbance, gravity, and clipping.
#[test]
fn power_balance_between_eq2_and_eq3() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let disturbances = vec![
        Disturbance::Sine {
            amplitude: 3.0,
            frequency_hz: 2.0,
            phase: 0.3,
            start: 0.2,
        },
        Disturbance::Step {
            amplitude: -2.0,
            start: 0.5,
        },
    ];
    let plant = Plant::new(
        model.clone(),
        paper_wall(),
        ee,
        ToolShape::point(),
        disturbances,
    )
    .unwrap();
    let mut ws = plant.workspace();
    let n = 2;
    let q0 = closed_form_ik(-0.059, 1.259, 1.0);
    let q_goal = closed_form_ik(1.30, 1.2, 1.0); // 1 cm behind the wall
    let d = table2_drive();
    let storage = |ws: &mut mrimp_sim::Workspace, y: &[f64]| -> f64 {
        let sample = plant.evaluate_contact(ws, &y[..n], &y[n..2 * n]).unwrap();
        let magnetic: f64 = y[2 * n..3 * n]
            .iter()
            .map(|i| 0.5 * d.inductance * i * i)
            .sum();
        let wall = 0.5 * paper::STIFFNESS * sample.max_depth * sample.max_depth;
        magnetic + plant.mechanical_energy(ws, &y[..n], &y[n..2 * n]) + wall
    };
    // y = [q, q̇, I, E_in, E_R, E_B]
    let mut y = vec![0.0; 3 * n + 3];
    y[..n].copy_from_slice(&q0);
    let e_store0 = storage(&mut ws, &y);
    let mut rk = Rk4::new(y.len());
    let (period, k) = (1e-3, 20);
    let h = period / k as f64;
    let mut commanded = [0.0; 2];
    let mut applied = [0.0; 2];
    let mut phi = [0.0; 2];
    let mut worst: f64 = 0.0;
    let mut peak_depth: f64 = 0.0;
    for tick in 0..3000 {
        let t_k = tick as f64 * period;
        for i in 0..n {
            commanded[i] = 300.0 * (q_goal[i] - y[i]) - 30.0 * y[n + i];
        }
        plant.clip_voltages(&commanded, &mut applied);
        for j in 0..k {
            let t = t_k + j as f64 * h;
            rk.step(t, h, &mut y, |_, t, s, ds| {
                plant.derivative_into(&mut ws, t, &s[..3 * n], &applied, &mut ds[..3 * n])?;
                plant.disturbance_values(t, &mut phi);
                let (qd, cur) = (&s[n..2 * n], &s[2 * n..3 * n]);
                ds[3 * n] = (0..n).map(|i| (applied[i] - phi[i]) * cur[i]).sum();
                ds[3 * n + 1] = (0..n).map(|i| d.resistance * cur[i] * cur[i]).sum();
                ds[3 * n + 2] = (0..n).map(|i| d.reflected_damping() * qd[i] * qd[i]).sum();
                Ok::<(), mrimp_contact::ContactError>(())
            })
            .unwrap();
        }
        let sample = plant
            .evaluate_contact(&mut ws, &y[..n], &y[n..2 * n])
            .unwrap();
        peak_depth = peak_depth.max(sample.max_depth);
        let residual = y[3 * n] - y[3 * n + 1] - y[3 * n + 2] - (storage(&mut ws, &y) - e_store0);
        worst = worst.max(residual.abs());
    }
    let e_in = y[3 * n];
    assert!(
        peak_depth > 1e-4,
        "the tool must press into the wall, depth {peak_depth}"
    );
    assert!(e_in > 100.0, "input energy {e_in} J");
    assert!(
        worst < 1e-8 * e_in,
        "power balance residual {worst:e} J vs input {e_in} J"
    );
}

/// One motor-driven joint, no gravity, constant V. In steady state q̈ = 0 and İ = 0, so
/// eq. (3): R I = V − K_b r⁻¹ q̇ and the link side: K_m r⁻¹ I = B_m r⁻² q̇. Eliminating I:
/// K_m r⁻¹ (V − K_b r⁻¹ q̇)/R = B_m r⁻² q̇, i.e.
///   q̇_ss = (K_m r⁻¹ V / R) / (B_m r⁻² + K_m K_b r⁻² / R),   I_ss = B_m q̇_ss / (r K_m).
/// With Table 2 and V = 10 V: q̇_ss = 81.25 / 108.125 = 0.751445 rad/s, I_ss = 0.14451 A.
/// The mechanical time constant is (1 + 0.5) kg·m² / 108.125 N·m·s ≈ 14 ms, so after 1 s the
/// transient is e^{-72}: both must match to 1e-10 relative.
#[test]
fn constant_voltage_reaches_the_predicted_steady_speed_and_current() {
    let d = table2_drive();
    let model = one_link(d, 1.0);
    let plant = Plant::new(model, Environment::new(), 0, ToolShape::point(), vec![]).unwrap();
    let mut sim = Simulator::new(plant, PlantState::at_rest(vec![0.0]), 4).unwrap();
    let v = 10.0;
    let mut controller = constant(vec![v], 1e-3);
    sim.run(&mut controller, 1.0, |_| {}).unwrap();
    let r = d.gear_ratio;
    let qd_ss = (d.torque_constant / r * v / d.resistance)
        / (d.rotor_damping / (r * r)
            + d.torque_constant * d.back_emf_constant / (r * r * d.resistance));
    let i_ss = d.rotor_damping * qd_ss / (r * d.torque_constant);
    assert!((qd_ss - 0.751445).abs() < 1e-6);
    let (qd, i) = (sim.qd()[0], sim.current()[0]);
    assert!(
        (qd - qd_ss).abs() < 1e-10 * qd_ss,
        "q̇ = {qd}, predicted {qd_ss}"
    );
    assert!((i - i_ss).abs() < 1e-10 * i_ss, "I = {i}, predicted {i_ss}");
    // Same current from eq. (3) directly.
    let i_eq3 = (v - d.back_emf_constant / r * qd_ss) / d.resistance;
    assert!((i_eq3 - i_ss).abs() < 1e-12);
}

/// URDF joint damping b and Coulomb friction f_c enter only when enabled in `PlantOptions`:
/// the steady state of the test above becomes K_m r⁻¹ V/R − f_c·tanh(q̇/v_ε) =
/// (B_m r⁻² + K_m K_b r⁻²/R + b) q̇. With b = 5 N·m·s/rad, f_c = 2 N·m (tanh = 1 to 1e-300 at
/// q̇ ≈ 0.7 rad/s, v_ε = 1e-3 rad/s): q̇_ss = (81.25 − 2)/(108.125 + 5) = 0.700552 rad/s, to
/// 1e-10. Disabled (the default), the URDF values are ignored.
#[test]
fn urdf_damping_and_friction_enter_only_when_enabled() {
    let d = table2_drive();
    let model = one_link_with_joint(d, 1.0, 5.0, 2.0);
    let run = |options: PlantOptions| {
        let plant = Plant::new(
            model.clone(),
            Environment::new(),
            0,
            ToolShape::point(),
            vec![],
        )
        .unwrap()
        .with_options(options)
        .unwrap();
        let mut sim = Simulator::new(plant, PlantState::at_rest(vec![0.0]), 4).unwrap();
        let mut controller = constant(vec![10.0], 1e-3);
        let summary = sim.run(&mut controller, 1.0, |_| {}).unwrap();
        assert!(summary.warnings.is_empty(), "{:?}", summary.warnings);
        sim.qd()[0]
    };
    let off = run(PlantOptions::default());
    assert!((off - 81.25 / 108.125).abs() < 1e-10 * off);
    let on = run(PlantOptions {
        joint_damping: true,
        joint_friction: true,
        ..PlantOptions::default()
    });
    let expected = (81.25 - 2.0) / (108.125 + 5.0);
    assert!(
        (on - expected).abs() < 1e-10 * expected,
        "q̇ = {on}, expected {expected}"
    );
}

/// Resting contact, evaluated by the plant: the two-link tool 1 mm inside the paper's wall at
/// rest gives F_e = K_e·depth = 100 N along +x on the environment (eq. (80)), the measured
/// depth is 1 mm, and the joint torques are Jᵀ(−F_e) with the textbook two-link Jacobian
/// (1e-9 N·m; the depth is exact to rounding of 1.291 − 1.29, ~1e-16 m).
#[test]
fn resting_contact_force_is_stiffness_times_depth() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let plant = Plant::new(model, paper_wall(), ee, ToolShape::point(), vec![]).unwrap();
    let mut ws = plant.workspace();
    let q = closed_form_ik(1.291, 1.0, 1.0);
    let sample = plant.evaluate_contact(&mut ws, &q, &[0.0, 0.0]).unwrap();
    assert!((sample.tool_position - Vector3::new(1.291, 1.0, 0.0)).norm() < 1e-12);
    assert_eq!(sample.count, 1);
    assert!(
        (sample.max_depth - 1e-3).abs() < 1e-12,
        "{}",
        sample.max_depth
    );
    let fe = sample.force_on_environment();
    assert!(
        (fe - Vector3::new(100.0, 0.0, 0.0)).norm() < 1e-7,
        "F_e = {fe}"
    );
    let (s1, s12) = (q[0].sin(), (q[0] + q[1]).sin());
    let jx = [-s1 - s12, -s12];
    for (i, &tau) in ws.contact_torque().iter().enumerate() {
        let expected = jx[i] * -100.0;
        assert!(
            (tau - expected).abs() < 1e-7,
            "τ[{i}] = {tau}, expected {expected}"
        );
    }
    // Out of contact: zero force and torque.
    let q_free = closed_form_ik(1.2, 1.0, 1.0);
    let free = plant
        .evaluate_contact(&mut ws, &q_free, &[0.0, 0.0])
        .unwrap();
    assert_eq!(free.count, 0);
    assert_eq!(free.force_on_environment(), Vector3::zeros());
    assert!(ws.contact_torque().iter().all(|&t| t == 0.0));
}

/// Resting contact, simulated: a lead-screw slider pushed into the wall by a constant V comes
/// to rest where the spring balances the motor: at rest İ = 0 and q̇ = 0, so I = V/R and
/// F_e = K_m r⁻¹ V / R = 0.26·2/(0.02·1.6) = 16.25 N, depth F_e/K_e = 0.1625 mm. The contact is
/// underdamped (ζ ≈ 0.1 from the back-EMF), so after 2 s force and depth match to 1e-9
/// relative.
#[test]
fn slider_pressed_into_the_wall_rests_at_the_predicted_force() {
    let d = table2_drive();
    let model = slider(d, 2.0);
    let tip = model.frame_index("tip").unwrap();
    let plant = Plant::new(model, paper_wall(), tip, ToolShape::point(), vec![]).unwrap();
    let mut sim = Simulator::new(plant, PlantState::at_rest(vec![1.28]), 2).unwrap();
    let v = 2.0;
    let mut controller = constant(vec![v], 1e-3);
    let summary = sim.run(&mut controller, 2.0, |_| {}).unwrap();
    let force = d.torque_constant / d.gear_ratio * v / d.resistance;
    assert!((force - 16.25).abs() < 1e-12);
    let fe = summary.final_contact_force;
    assert!(
        (fe[0] - force).abs() < 1e-9 * force,
        "F_e = {fe:?}, predicted {force}"
    );
    assert!(fe[1].abs() < 1e-12 && fe[2].abs() < 1e-12);
    let depth = sim.last_contact().max_depth;
    assert!((depth - force / paper::STIFFNESS).abs() < 1e-9 * depth);
    assert!((sim.q()[0] - (paper::WALL_X + depth)).abs() < 1e-12);
    assert!(summary.final_in_contact);
    assert!(summary.contact_onset_time.unwrap() > 0.0);
    assert_eq!(
        summary.contact_events[0].kind,
        mrimp_sim::ContactEventKind::Onset
    );
}

/// Eq. (3) with the printed sign: v = R I + L İ + K_b r⁻¹ q̇ + φ, so a +4 V step at 1.5 s
/// (the paper's ~10 % of u_max) gives, at rest with I = 0 and v = 0, İ = −φ/L = −4000 A/s from
/// the onset on, and 0 just before it; with v = 10 V, İ = +6000 A/s.
#[test]
fn step_disturbance_enters_with_the_printed_sign() {
    let model = two_link();
    let ee = model.frame_index("ee").unwrap();
    let step = Disturbance::Step {
        amplitude: 4.0,
        start: 1.5,
    };
    let plant = Plant::new(
        model,
        Environment::new(),
        ee,
        ToolShape::point(),
        vec![step; 2],
    )
    .unwrap();
    let mut ws = plant.workspace();
    let rest = PlantState::at_rest(closed_form_ik(-0.059, 1.259, 1.0).to_vec());
    let before = plant
        .derivative(&mut ws, 1.5 - 1e-9, &rest, &[0.0, 0.0])
        .unwrap();
    assert_eq!(before.current_rate, vec![0.0, 0.0]);
    let after = plant.derivative(&mut ws, 1.5, &rest, &[0.0, 0.0]).unwrap();
    for rate in &after.current_rate {
        assert!((rate + 4000.0).abs() < 1e-9, "İ = {rate}");
    }
    let driven = plant
        .derivative(&mut ws, 1.6, &rest, &[10.0, 10.0])
        .unwrap();
    for rate in &driven.current_rate {
        assert!((rate - 6000.0).abs() < 1e-9, "İ = {rate}");
    }
}

/// The same step in a run (no gravity, zero voltage, arm at rest): nothing moves before 1.5 s;
/// one 0.1 ms tick after the onset I ≈ −(φ/R)(1 − e^{−T R/L}) = −0.36921 A on both joints
/// (the arm barely moves in 0.1 ms, so the back-EMF changes this by < 1e-3 relative).
#[test]
fn step_disturbance_drives_the_current_negative_in_a_run() {
    let model = two_link_with(table2_drive(), Vector3::zeros(), JointLimits::UNLIMITED);
    let ee = model.frame_index("ee").unwrap();
    let step = Disturbance::Step {
        amplitude: 4.0,
        start: 1.5,
    };
    let plant = Plant::new(
        model,
        Environment::new(),
        ee,
        ToolShape::point(),
        vec![step; 2],
    )
    .unwrap();
    let q0 = closed_form_ik(-0.059, 1.259, 1.0).to_vec();
    let mut sim = Simulator::new(plant, PlantState::at_rest(q0.clone()), 1).unwrap();
    let period = 1e-4;
    let mut controller = constant(vec![0.0, 0.0], period);
    sim.run(&mut controller, 1.5, |_| {}).unwrap();
    assert_eq!(sim.current(), &[0.0, 0.0]);
    assert_eq!(sim.q(), q0.as_slice());
    let mut onset = Vec::new();
    sim.run(&mut controller, period, |r| {
        onset.push(r.disturbance.to_vec())
    })
    .unwrap();
    assert_eq!(onset, vec![vec![4.0, 4.0]], "φ(1.5 s) in the record");
    let d = table2_drive();
    let expected = -(4.0 / d.resistance) * (1.0 - (-period * d.resistance / d.inductance).exp());
    for &i in sim.current() {
        assert!(i < 0.0);
        assert!(
            (i - expected).abs() < 1e-3 * expected.abs(),
            "I = {i}, expected {expected}"
        );
    }
}

/// Voltage clipping at u_max = 40 V: commanding (50, −100) V applies (40, −40) V, so the run is
/// bit-identical to commanding (40, −40) V; the records keep both; the summary counts the
/// whole run at the limit. Within the limit the applied voltage equals the command exactly.
#[test]
fn commanded_voltage_is_clipped_at_the_supply_limit() {
    let make = || {
        let model = two_link();
        let ee = model.frame_index("ee").unwrap();
        let plant = Plant::new(model, Environment::new(), ee, ToolShape::point(), vec![]).unwrap();
        let q0 = closed_form_ik(-0.059, 1.259, 1.0).to_vec();
        Simulator::new(plant, PlantState::at_rest(q0), 2).unwrap()
    };
    let (mut a, mut b) = (make(), make());
    let mut over = constant(vec![50.0, -100.0], 1e-3);
    let mut at = constant(vec![40.0, -40.0], 1e-3);
    let mut seen = Vec::new();
    let sa = a
        .run(&mut over, 0.2, |r| {
            seen.push((r.commanded_voltage.to_vec(), r.applied_voltage.to_vec()))
        })
        .unwrap();
    let sb = b.run(&mut at, 0.2, |_| {}).unwrap();
    assert_eq!(
        a.state(),
        b.state(),
        "clipped command must equal the limit exactly"
    );
    assert_eq!(seen.len(), 200);
    for (commanded, applied) in &seen {
        assert_eq!(commanded, &vec![50.0, -100.0]);
        assert_eq!(applied, &vec![40.0, -40.0]);
    }
    assert_eq!(sa.max_abs_applied_voltage, vec![40.0, 40.0]);
    for t in &sa.time_at_voltage_limit {
        assert!((t - 0.2).abs() < 1e-12, "{t}");
    }
    assert_eq!(sa.time_at_voltage_limit, sb.time_at_voltage_limit);

    let mut c = make();
    let mut inside = constant(vec![10.0, -5.0], 1e-3);
    let sc = c
        .run(&mut inside, 0.01, |r| {
            assert_eq!(r.applied_voltage, r.commanded_voltage);
        })
        .unwrap();
    assert_eq!(sc.time_at_voltage_limit, vec![0.0, 0.0]);
}
