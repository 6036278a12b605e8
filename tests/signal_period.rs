//! Signals only on recorded ticks (`Simulator::with_signal_period`): the impedance controller
//! then skips the signals only a record reads, and nothing else may change — the same voltages
//! on every tick, the same every-tick signals (x_d, x_m, e, ψ̂, w) on every tick, and the full
//! signal vector on the ticks that are asked for, bit for bit, for both variants.

use mrimp_control::{Controller, ImpedanceController, Variant};
#[path = "support/setup.rs"]
mod setup;

use mrimp_sim::{Plant, TickRecord};

/// (commanded voltages, signals) of every tick of the wall scenario for `ticks` ticks.
fn run(variant: Variant, period: u64, ticks: usize) -> (Vec<Vec<f64>>, Vec<Vec<f64>>, Vec<bool>) {
    let f = setup::scenario("wall");
    let robot = setup::robot("two_link");
    let s = mrimp::setup::build(&f, &robot.model).unwrap_or_else(|e| panic!("{e}"));
    let mut cfg = s.controller;
    cfg.variant = variant;
    let mut ctrl = ImpedanceController::new(s.model.clone(), cfg).unwrap_or_else(|e| panic!("{e}"));
    let every_tick: Vec<bool> = (0..ctrl.signals().len())
        .map(|i| ctrl.signals().is_every_tick(i))
        .collect();
    let plant = Plant::new(s.model, s.environment, s.tool_frame, s.tool, s.disturbances)
        .unwrap_or_else(|e| panic!("{e}"));
    let mut sim = setup::at_rest(plant, s.q0, 1).with_signal_period(period);
    let (mut voltages, mut signals) = (Vec::new(), Vec::new());
    for _ in 0..ticks {
        sim.step_tick_with(&mut ctrl, |r: &TickRecord<'_>| {
            voltages.push(r.commanded_voltage.to_vec());
            signals.push(r.signals.to_vec());
        })
        .unwrap_or_else(|e| panic!("{e}"));
    }
    (voltages, signals, every_tick)
}

#[test]
fn signals_on_recorded_ticks_only_change_nothing_else() {
    // through the contact onset at ≈ 2.81 s
    let ticks = 29_000;
    for variant in [Variant::Paper, Variant::Consistent] {
        let (v_all, s_all, every_tick) = run(variant, 1, ticks);
        let (v_some, s_some, _) = run(variant, 10, ticks);
        assert!(every_tick.iter().any(|&e| e) && every_tick.iter().any(|&e| !e));
        let mut skipped = 0;
        for k in 0..ticks {
            assert_eq!(v_all[k], v_some[k], "{variant:?}: voltages at tick {k}");
            if k % 10 == 0 {
                assert_eq!(s_all[k], s_some[k], "{variant:?}: signals at tick {k}");
            } else {
                for (i, &e) in every_tick.iter().enumerate() {
                    if e {
                        assert_eq!(
                            s_all[k][i].to_bits(),
                            s_some[k][i].to_bits(),
                            "{variant:?}: every-tick signal {i} at tick {k}"
                        );
                    } else if s_all[k][i] != s_some[k][i] {
                        skipped += 1;
                    }
                }
            }
        }
        // the other signals were indeed left as they were on most unrecorded ticks
        assert!(skipped > ticks, "{variant:?}: {skipped}");
    }
}
