//! Run statistics, accumulated without allocation while stepping, and the serialisable
//! [`RunSummary`] built from them.

use serde::Serialize;

use crate::record::ContactEvent;
use crate::stability::StepWarning;

/// Totals and extremes of a simulation, from the simulator's creation to now.
///
/// Contact quantities are sampled at every substep boundary (the state at the start of each RK4
/// substep, which includes every tick), voltages at every tick, currents at every substep
/// boundary.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunSummary {
    /// Control ticks completed.
    pub ticks: u64,
    /// RK4 substeps completed (= ticks × substeps per tick).
    pub steps: u64,
    /// Simulated time reached (s).
    pub simulated_time: f64,
    /// Control period T (s); `NaN` before the first tick.
    pub period: f64,
    /// RK4 substep h = T/k (s); `NaN` before the first tick.
    pub substep: f64,
    /// Time of the first contact onset (s), if any.
    pub contact_onset_time: Option<f64>,
    /// Largest |F_e| seen (N), 0 without contact.
    pub peak_contact_force: f64,
    /// When it occurred (s).
    pub peak_contact_force_time: Option<f64>,
    /// F_e at the final state (force on the environment, world, N).
    pub final_contact_force: [f64; 3],
    /// Whether the final state is in contact.
    pub final_in_contact: bool,
    /// max |v_applied| per joint (V).
    pub max_abs_applied_voltage: Vec<f64>,
    /// Time spent at the supply limit |v_applied| = u_max, per joint (s).
    pub time_at_voltage_limit: Vec<f64>,
    /// Smallest and largest I_a per joint (A).
    pub min_current: Vec<f64>,
    pub max_current: Vec<f64>,
    /// Contact onsets and losses, oldest first (at most the simulator's event capacity).
    pub contact_events: Vec<ContactEvent>,
    /// Events not kept because the capacity was full.
    pub events_dropped: u64,
    /// Warnings of the pre-run substep check of the last [`crate::Simulator::run`].
    pub warnings: Vec<StepWarning>,
}

/// Preallocated accumulators behind [`RunSummary`].
#[derive(Clone, Debug)]
pub(crate) struct Statistics {
    pub contact_onset_time: Option<f64>,
    pub peak_contact_force: f64,
    pub peak_contact_force_time: Option<f64>,
    pub max_abs_applied_voltage: Vec<f64>,
    pub ticks_at_voltage_limit: Vec<u64>,
    pub min_current: Vec<f64>,
    pub max_current: Vec<f64>,
}

impl Statistics {
    pub fn new(n: usize) -> Self {
        Self {
            contact_onset_time: None,
            peak_contact_force: 0.0,
            peak_contact_force_time: None,
            max_abs_applied_voltage: vec![0.0; n],
            ticks_at_voltage_limit: vec![0; n],
            min_current: vec![f64::INFINITY; n],
            max_current: vec![f64::NEG_INFINITY; n],
        }
    }

    #[inline]
    pub fn currents(&mut self, current: &[f64]) {
        for ((lo, hi), &i) in self
            .min_current
            .iter_mut()
            .zip(self.max_current.iter_mut())
            .zip(current)
        {
            *lo = lo.min(i);
            *hi = hi.max(i);
        }
    }

    #[inline]
    pub fn voltages(&mut self, applied: &[f64], limits: impl Iterator<Item = f64>) {
        for (((m, at), &v), u_max) in self
            .max_abs_applied_voltage
            .iter_mut()
            .zip(self.ticks_at_voltage_limit.iter_mut())
            .zip(applied)
            .zip(limits)
        {
            *m = m.max(v.abs());
            if v.abs() >= u_max {
                *at += 1;
            }
        }
    }

    #[inline]
    pub fn contact_force(&mut self, time: f64, norm: f64) {
        if norm > self.peak_contact_force {
            self.peak_contact_force = norm;
            self.peak_contact_force_time = Some(time);
        }
    }
}
