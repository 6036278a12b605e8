//! The simulation loop: a discrete-time controller at its period, the voltage held between
//! ticks (zero-order hold), the plant integrated by RK4 in `k` fixed substeps per tick.
//!
//! One tick k, at `t_k = k·T` (T = [`Controller::period`]):
//!
//! 1. evaluate tool pose, tool velocity, contact and q̈ at `z(t_k)`;
//! 2. call [`Controller::update`] once with the [`Measurement`] `(t_k, q, q̇, I_a, F_e)`,
//!    giving the commanded voltages; clip them to `±u_max` (the applied voltages);
//! 3. deliver the [`TickRecord`] of `t_k` to the caller;
//! 4. integrate `k` RK4 substeps of `h = T/k` with the applied voltage held, checking after each
//!    substep that the state is finite and below the [`RunawayBounds`].
//!
//! Nothing in a tick allocates: every buffer is made in [`Simulator::new`]. Step 1 is the
//! voltage-independent part of the first RK stage (bias, contact, inertia, q̈), which the first
//! substep reuses, so a tick costs `4k` derivative evaluations (see [`crate::plant`]) including
//! `4k` contact queries.

use mrimp_control::{Controller, Measurement};
use mrimp_dynamics::Model;

use crate::error::{Quantity, SimError};
use crate::integrator::{all_finite_len, step_array, Rk4};
use crate::plant::{ContactSample, Plane, Plant, Workspace};
use crate::record::{ContactEvent, ContactEventKind, TickRecord};
use crate::stability::{check_substep, StepWarning};
use crate::state::PlantState;
use crate::summary::{RunSummary, Statistics};

/// Default number of contact events kept (further events are counted, not stored).
pub const DEFAULT_EVENT_CAPACITY: usize = 1024;

/// The number of substeps per tick for a control `period` and an RK4 `substep` (both s);
/// an error unless `period` is an integer multiple (≥ 1) of `substep` to 1e-9 relative.
pub fn substeps_for(period: f64, substep: f64) -> Result<usize, SimError> {
    if !(period.is_finite() && period > 0.0 && substep.is_finite() && substep > 0.0) {
        return Err(SimError::setup(format!(
            "control period {period} s and substep {substep} s must be finite and > 0"
        )));
    }
    let k = (period / substep).round();
    if k < 1.0 || (k * substep - period).abs() > 1e-9 * period {
        return Err(SimError::setup(format!(
            "control period {period} s is not an integer multiple of the substep {substep} s"
        )));
    }
    Ok(k as usize)
}

/// Per-joint bounds beyond which a run is stopped as a runaway.
#[derive(Clone, Debug, PartialEq)]
pub struct RunawayBounds {
    /// |I_a| bound per joint (A).
    pub current: Vec<f64>,
    /// |q̇| bound per joint (rad/s or m/s).
    pub velocity: Vec<f64>,
}

impl RunawayBounds {
    /// Default multiple of the stall current and of the no-load speed.
    pub const DEFAULT_FACTOR: f64 = 10.0;

    /// 10× the stall current `u_max/R` and 10× the no-load speed `u_max r / K_b` of each drive
    /// (no velocity bound when `K_b = 0`). Neither can be exceeded by a clipped voltage alone
    /// (short of external torques or disturbances), so crossing them means something diverged.
    pub fn for_model(model: &Model) -> Self {
        Self::scaled(model, Self::DEFAULT_FACTOR, Self::DEFAULT_FACTOR)
    }

    /// `current_factor × u_max/R` and `velocity_factor × u_max r/K_b` per joint.
    pub fn scaled(model: &Model, current_factor: f64, velocity_factor: f64) -> Self {
        let drives = model.drives();
        Self {
            current: drives
                .iter()
                .map(|d| current_factor * d.voltage_limit / d.resistance)
                .collect(),
            velocity: drives
                .iter()
                .map(|d| velocity_factor * d.no_load_speed())
                .collect(),
        }
    }

    /// No bounds (only the finiteness check remains).
    pub fn unbounded(n: usize) -> Self {
        Self {
            current: vec![f64::INFINITY; n],
            velocity: vec![f64::INFINITY; n],
        }
    }
}

/// A plant, its state and the scheduling of a controller. See the module docs.
#[derive(Clone, Debug)]
pub struct Simulator {
    plant: Plant,
    ws: Workspace,
    rk4: Rk4,
    /// Current state `[q, q̇, I_a]`.
    z: Vec<f64>,
    /// The state a substep computes; swapped with `z` once it passed the checks, so that a
    /// failed substep leaves `z` as it was without a copy per substep.
    z_next: Vec<f64>,
    /// Time of `z` (s).
    time: f64,
    substeps: usize,
    period: Option<f64>,
    ticks: u64,
    steps: u64,
    commanded: Vec<f64>,
    applied: Vec<f64>,
    disturbance: Vec<f64>,
    sample: ContactSample,
    bounds: RunawayBounds,
    in_contact: bool,
    events: Vec<ContactEvent>,
    event_capacity: usize,
    events_dropped: u64,
    events_reported: usize,
    stats: Statistics,
    warnings: Vec<StepWarning>,
    /// The controller's signals are wanted on ticks k with k mod `signal_period` = 0.
    signal_period: u64,
    /// The next such tick (kept instead of a division per tick).
    next_signal_tick: u64,
}

impl Simulator {
    /// A simulator at `initial` (t = 0) that integrates `substeps_per_tick ≥ 1` RK4 substeps
    /// per control tick (see [`substeps_for`] to derive it from a substep length). Runaway
    /// bounds default to [`RunawayBounds::for_model`].
    pub fn new(
        plant: Plant,
        initial: PlantState,
        substeps_per_tick: usize,
    ) -> Result<Self, SimError> {
        let n = plant.num_joints();
        initial.validate(n)?;
        if substeps_per_tick == 0 {
            return Err(SimError::setup("substeps per tick must be >= 1"));
        }
        let mut z = vec![0.0; 3 * n];
        initial.write_flat(&mut z);
        let mut ws = plant.workspace();
        let sample = plant
            .evaluate_contact(&mut ws, &initial.q, &initial.qd)
            .map_err(|source| SimError::Contact {
                time: 0.0,
                last_good_time: 0.0,
                source,
            })?;
        let mut stats = Statistics::new(n);
        stats.currents(&initial.current);
        Ok(Self {
            bounds: RunawayBounds::for_model(plant.model()),
            rk4: Rk4::new(3 * n),
            z_next: z.clone(),
            z,
            time: 0.0,
            substeps: substeps_per_tick,
            period: None,
            ticks: 0,
            steps: 0,
            commanded: vec![0.0; n],
            applied: vec![0.0; n],
            disturbance: vec![0.0; n],
            sample,
            in_contact: false,
            events: Vec::with_capacity(DEFAULT_EVENT_CAPACITY),
            event_capacity: DEFAULT_EVENT_CAPACITY,
            events_dropped: 0,
            events_reported: 0,
            stats,
            warnings: Vec::new(),
            signal_period: 1,
            next_signal_tick: 0,
            ws,
            plant,
        })
    }

    /// Replaces the runaway bounds (one entry per joint, each `> 0` or `+inf`).
    pub fn with_runaway_bounds(mut self, bounds: RunawayBounds) -> Result<Self, SimError> {
        let n = self.plant.num_joints();
        if bounds.current.len() != n || bounds.velocity.len() != n {
            return Err(SimError::setup(format!(
                "runaway bounds need {n} entries per quantity"
            )));
        }
        if bounds
            .current
            .iter()
            .chain(&bounds.velocity)
            .any(|b| b.is_nan() || *b <= 0.0)
        {
            return Err(SimError::setup("runaway bounds must be > 0"));
        }
        self.bounds = bounds;
        Ok(self)
    }

    /// Asks the controller for its full signals only on ticks k with k mod `period` = 0 (≥ 1;
    /// default 1, every tick), e.g. the ticks a record keeps: on the others
    /// [`TickRecord::signals`] is current only in the signals the controller marks
    /// [`mrimp_control::Signals::is_every_tick`] ([`Controller::set_signals_wanted`]).
    pub fn with_signal_period(mut self, period: u64) -> Self {
        self.signal_period = period.max(1);
        self.next_signal_tick = self.ticks.next_multiple_of(self.signal_period);
        self
    }

    /// Keeps at most `capacity` contact events (allocated now; later ones are counted only).
    pub fn with_event_capacity(mut self, capacity: usize) -> Self {
        self.events = Vec::with_capacity(capacity);
        self.event_capacity = capacity;
        self
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }
    pub fn runaway_bounds(&self) -> &RunawayBounds {
        &self.bounds
    }
    /// Time of the current state (s). After a failure: the last good time.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// Control ticks completed.
    pub fn ticks(&self) -> u64 {
        self.ticks
    }
    /// RK4 substeps completed.
    pub fn steps(&self) -> u64 {
        self.steps
    }
    pub fn substeps_per_tick(&self) -> usize {
        self.substeps
    }
    /// The controller's period, once the first tick has run or [`Simulator::preflight`] was
    /// called.
    pub fn period(&self) -> Option<f64> {
        self.period
    }
    pub fn q(&self) -> &[f64] {
        &self.z[..self.plant.num_joints()]
    }
    pub fn qd(&self) -> &[f64] {
        let n = self.plant.num_joints();
        &self.z[n..2 * n]
    }
    pub fn current(&self) -> &[f64] {
        &self.z[2 * self.plant.num_joints()..]
    }
    /// The current state (allocates).
    pub fn state(&self) -> PlantState {
        PlantState::from_flat(&self.z)
    }
    /// The last commanded voltages (V), before clipping.
    pub fn commanded_voltage(&self) -> &[f64] {
        &self.commanded
    }
    /// The voltages held at the motors (V).
    pub fn applied_voltage(&self) -> &[f64] {
        &self.applied
    }
    /// The contact evaluation of the last tick (or of the final state after [`Simulator::run`]).
    pub fn last_contact(&self) -> &ContactSample {
        &self.sample
    }
    /// Contact events so far, oldest first.
    pub fn events(&self) -> &[ContactEvent] {
        &self.events
    }

    /// Validates the controller against the plant (joint count, period > 0) and checks the
    /// substep `T/k` against the plant's fast modes at the current configuration
    /// (see [`crate::stability`]). Returns the warnings; allocates.
    pub fn preflight(&mut self, controller: &dyn Controller) -> Result<Vec<StepWarning>, SimError> {
        let period = self.ensure_period(controller)?;
        let n = self.plant.num_joints();
        Ok(check_substep(
            &self.plant,
            &self.z[..n],
            period / self.substeps as f64,
        ))
    }

    /// Runs the ticks that cover `duration` (s) from the current time (`⌈duration/T⌉`, with a
    /// 1e-9 tolerance), calling `on_tick` with every tick's record, then evaluates the contact
    /// at the final state. Returns the summary of everything since the simulator was created.
    /// On failure returns the error at once; records already delivered stay delivered and
    /// [`Simulator::summary`] still describes the run up to the last good state.
    pub fn run(
        &mut self,
        controller: &mut dyn Controller,
        duration: f64,
        mut on_tick: impl FnMut(&TickRecord<'_>),
    ) -> Result<RunSummary, SimError> {
        self.warnings = self.preflight(controller)?;
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(SimError::setup(format!(
                "duration {duration} s must be finite and >= 0"
            )));
        }
        let period = self.period.expect("set by preflight");
        let ticks = (duration / period - 1e-9).ceil().max(0.0) as u64;
        for _ in 0..ticks {
            self.tick(controller, &mut on_tick)?;
        }
        self.refresh_contact()?;
        Ok(self.summary())
    }

    /// One control tick without a record (for benchmarks and tests).
    pub fn step_tick(&mut self, controller: &mut dyn Controller) -> Result<(), SimError> {
        self.tick(controller, &mut |_: &TickRecord<'_>| {})
    }

    /// One control tick, delivering its record to `on_tick`.
    pub fn step_tick_with(
        &mut self,
        controller: &mut dyn Controller,
        mut on_tick: impl FnMut(&TickRecord<'_>),
    ) -> Result<(), SimError> {
        self.tick(controller, &mut on_tick)
    }

    /// Re-evaluates the contact at the current state (updates [`Simulator::last_contact`],
    /// contact events and the peak force).
    pub fn refresh_contact(&mut self) -> Result<&ContactSample, SimError> {
        let n = self.plant.num_joints();
        let time = self.time;
        self.sample = self
            .plant
            .evaluate_contact(&mut self.ws, &self.z[..n], &self.z[n..2 * n])
            .map_err(|source| SimError::Contact {
                time,
                last_good_time: time,
                source,
            })?;
        let (count, norm) = (self.sample.count, self.sample.wrench_on_tool.force.norm());
        self.track_contact(time, count > 0, norm);
        Ok(&self.sample)
    }

    /// The summary so far (allocates).
    pub fn summary(&self) -> RunSummary {
        let period = self.period.unwrap_or(f64::NAN);
        let f = self.sample.force_on_environment();
        RunSummary {
            ticks: self.ticks,
            steps: self.steps,
            simulated_time: self.time,
            period,
            substep: period / self.substeps as f64,
            contact_onset_time: self.stats.contact_onset_time,
            peak_contact_force: self.stats.peak_contact_force,
            peak_contact_force_time: self.stats.peak_contact_force_time,
            final_contact_force: [f.x, f.y, f.z],
            final_in_contact: self.sample.in_contact(),
            max_abs_applied_voltage: self.stats.max_abs_applied_voltage.clone(),
            time_at_voltage_limit: self
                .stats
                .ticks_at_voltage_limit
                .iter()
                .map(|&k| k as f64 * period)
                .collect(),
            min_current: self.stats.min_current.clone(),
            max_current: self.stats.max_current.clone(),
            contact_events: self.events.clone(),
            events_dropped: self.events_dropped,
            warnings: self.warnings.clone(),
        }
    }

    /// The controller's period, checked against the plant (first call) or against the
    /// period so far (every tick). Inlined, so that a tick pays the controller's `period()`
    /// and one comparison; the first call and a change go to [`Simulator::set_period`].
    #[inline]
    fn ensure_period(&mut self, controller: &dyn Controller) -> Result<f64, SimError> {
        let period = controller.period();
        match self.period {
            Some(p) if p == period => Ok(p),
            _ => self.set_period(controller, period),
        }
    }

    /// [`Simulator::ensure_period`] on the first call (joint count and period checked) and
    /// when the period changed (an error).
    #[cold]
    #[inline(never)]
    fn set_period(&mut self, controller: &dyn Controller, period: f64) -> Result<f64, SimError> {
        match self.period {
            // an unchanged period never gets here: `ensure_period` returns it itself
            Some(p) => Err(SimError::setup(format!(
                "controller period changed from {p} s to {period} s"
            ))),
            None => {
                let n = self.plant.num_joints();
                if controller.num_joints() != n {
                    return Err(SimError::setup(format!(
                        "controller drives {} joints, the plant has {n}",
                        controller.num_joints()
                    )));
                }
                if !(period.is_finite() && period > 0.0) {
                    return Err(SimError::setup(format!(
                        "controller period {period} s must be finite and > 0"
                    )));
                }
                self.period = Some(period);
                Ok(period)
            }
        }
    }

    fn track_contact(&mut self, time: f64, in_contact: bool, force_norm: f64) {
        if in_contact != self.in_contact {
            self.in_contact = in_contact;
            let kind = if in_contact {
                if self.stats.contact_onset_time.is_none() {
                    self.stats.contact_onset_time = Some(time);
                }
                ContactEventKind::Onset
            } else {
                ContactEventKind::Loss
            };
            if self.events.len() < self.event_capacity {
                self.events.push(ContactEvent { kind, time });
            } else {
                self.events_dropped += 1;
            }
        }
        self.stats.contact_force(time, force_norm);
    }

    fn tick<F: FnMut(&TickRecord<'_>) + ?Sized>(
        &mut self,
        controller: &mut dyn Controller,
        on_tick: &mut F,
    ) -> Result<(), SimError> {
        let period = self.ensure_period(controller)?;
        let n = self.plant.num_joints();
        let t_k = self.ticks as f64 * period;
        self.time = t_k;

        // 1. Contact, tool and q̈ at z(t_k): the voltage-independent part of the first RK stage.
        self.plant
            .mechanics(&mut self.ws, &self.z, true)
            .map_err(|source| SimError::Contact {
                time: t_k,
                last_good_time: t_k,
                source,
            })?;
        self.sample = self.plant.sample_from_workspace(&self.ws);
        let (count, norm) = (self.sample.count, self.sample.wrench_on_tool.force.norm());
        self.track_contact(t_k, count > 0, norm);

        // 2. Controller, supply limit.
        let f = self.sample.force_on_environment();
        let measurement = Measurement {
            time: t_k,
            q: &self.z[..n],
            qd: &self.z[n..2 * n],
            current: &self.z[2 * n..],
            contact_force: [f.x, f.y, f.z],
        };
        controller.set_signals_wanted(self.ticks == self.next_signal_tick);
        controller
            .update(&measurement, &mut self.commanded)
            .map_err(|source| SimError::Controller {
                time: t_k,
                last_good_time: t_k,
                source,
            })?;
        if let Some(i) = self.commanded.iter().position(|v| !v.is_finite()) {
            return Err(SimError::NonFinite {
                time: t_k,
                last_good_time: t_k,
                quantity: Quantity::CommandedVoltage,
                joint: i,
                value: self.commanded[i],
            });
        }
        self.plant.clip_voltages(&self.commanded, &mut self.applied);
        let limits = self.plant.terms().iter().map(|d| d.voltage_limit);
        self.stats.voltages(&self.applied, limits);
        self.plant.disturbance_values(t_k, &mut self.disturbance);

        // 3. Record of t_k.
        let p = self.sample.tool_position;
        let v = self.sample.tool_velocity;
        let record = TickRecord {
            tick: self.ticks,
            time: t_k,
            q: &self.z[..n],
            qd: &self.z[n..2 * n],
            current: &self.z[2 * n..],
            commanded_voltage: &self.commanded,
            applied_voltage: &self.applied,
            disturbance: &self.disturbance,
            tool_position: [p.x, p.y, p.z],
            tool_velocity: [v.x, v.y, v.z],
            contact_force: [f.x, f.y, f.z],
            in_contact: self.sample.in_contact(),
            contact_count: self.sample.count,
            max_depth: self.sample.max_depth,
            link_contact_forces: self.ws.link_contacts().normal_forces(),
            signals: controller.signals().values(),
            events: &self.events[self.events_reported..],
        };
        on_tick(&record);
        self.events_reported = self.events.len();

        // 4. k substeps with the voltage held.
        let h = period / self.substeps as f64;
        for j in 0..self.substeps {
            let t_s = t_k + j as f64 * h;
            self.substep(j == 0, t_s, h)?;
        }
        if self.ticks == self.next_signal_tick {
            self.next_signal_tick += self.signal_period;
        }
        self.ticks += 1;
        self.time = self.ticks as f64 * period;
        Ok(())
    }

    /// One RK4 substep from `t_s`; `reuse_contact` when the workspace already holds q̈ (from
    /// [`Plant::mechanics`]) at the current state, i.e. the first substep of a tick.
    ///
    /// An arm of 1 to 7 joints is sent, once per substep, to [`Simulator::substep_n`] with its
    /// joint count a constant, so that the stage kernels, the derivative's dispatch and the
    /// state checks need no test of the length inside the step. Inlined into the tick (this
    /// is only the dispatch), so that a substep costs one call.
    #[inline]
    fn substep(&mut self, reuse_contact: bool, t_s: f64, h: f64) -> Result<(), SimError> {
        match self.plant.num_joints() {
            1 => self.substep_n::<1, 3>(reuse_contact, t_s, h),
            2 => self.substep_n::<2, 6>(reuse_contact, t_s, h),
            3 => self.substep_n::<3, 9>(reuse_contact, t_s, h),
            4 => self.substep_n::<4, 12>(reuse_contact, t_s, h),
            5 => self.substep_n::<5, 15>(reuse_contact, t_s, h),
            6 => self.substep_n::<6, 18>(reuse_contact, t_s, h),
            7 => self.substep_n::<7, 21>(reuse_contact, t_s, h),
            _ => self.substep_n::<0, 0>(reuse_contact, t_s, h),
        }
    }

    /// [`Simulator::substep`] with `N` the joint count and `M = 3N` the state length (both 0:
    /// any): the same arithmetic for every length, so the same bits.
    #[inline(never)]
    fn substep_n<const N: usize, const M: usize>(
        &mut self,
        reuse_contact: bool,
        t_s: f64,
        h: f64,
    ) -> Result<(), SimError> {
        const { assert!(M == 3 * N) };
        let plant = &self.plant;
        let ws = &mut self.ws;
        let applied = &self.applied;
        let t_end = t_s + h;
        // v − φ once for the four stages when φ is constant over the substep (almost always)
        let held = plant.held_drive::<N>(applied, t_s, t_end);
        let held = held.as_ref();
        // stages 1–3 in locals (`Plant::near_stage_chain`): decided once for the substep
        let near_local = match held {
            Some(drive) if N != 0 => plant.local_chain_planes::<N>().map(|p| (p, drive)),
            _ => None,
        };
        let mut start_contact = None;
        // Inlined into each of the four stages, so that `stage` is a constant there (no reuse
        // test, φ's limit and the finiteness test decided at compile time) and a stage costs
        // no call of its own besides `Plant::mechanics`.
        // the stage closure, written once for both integrators below
        macro_rules! stage_fn {
            () => {
                #[inline(always)]
                |stage, t, z, dz| {
                    let reuse = reuse_contact && stage == 0;
                    let inputs = (applied.as_slice(), held, near_local);
                    stage_derivative::<N, M>(plant, ws, stage, reuse, t, t_s, z, inputs, dz)?;
                    if !reuse && stage == 0 {
                        let s = ws.contact_summary();
                        start_contact = Some((s.count > 0, s.wrench.force.norm()));
                    }
                    Ok(())
                }
            };
        }
        let result = if M != 0 {
            // the slopes and stage points on the stack (see `step_array`)
            let z: &[f64; M] = self.z[..M].try_into().expect("3n entries");
            let out: &mut [f64; M] = (&mut self.z_next[..M]).try_into().expect("3n entries");
            step_array::<M, _>(t_s, h, z, out, stage_fn!())
        } else {
            self.rk4
                .step_into_len::<M, _>(t_s, h, &self.z, &mut self.z_next, stage_fn!())
        };
        if let Err(e) = result.and_then(|()| self.check_state::<N, M>(&self.z_next, t_end, t_s)) {
            // `z` still holds the state at t_s
            self.time = t_s;
            return Err(e);
        }
        std::mem::swap(&mut self.z, &mut self.z_next);
        if let Some((in_contact, norm)) = start_contact {
            self.track_contact(t_s, in_contact, norm);
        }
        self.steps += 1;
        self.time = t_end;
        let n = if N == 0 { self.plant.num_joints() } else { N };
        self.stats.currents(&self.z[2 * n..3 * n]);
        Ok(())
    }

    /// Finiteness (in the order q̇, I_a, q) and runaway bounds (I_a, then q̇) of the state `z`,
    /// with `N`, `M` as for [`Simulator::substep_n`].
    #[inline(always)]
    fn check_state<const N: usize, const M: usize>(
        &self,
        z: &[f64],
        time: f64,
        last_good_time: f64,
    ) -> Result<(), SimError> {
        let n = if N == 0 { self.plant.num_joints() } else { N };
        if !all_finite_len::<M>(z) {
            for (quantity, offset) in [
                (Quantity::JointVelocity, n),
                (Quantity::Current, 2 * n),
                (Quantity::JointPosition, 0),
            ] {
                if let Some(i) = z[offset..offset + n].iter().position(|x| !x.is_finite()) {
                    return Err(SimError::NonFinite {
                        time,
                        last_good_time,
                        quantity,
                        joint: i,
                        value: z[offset + i],
                    });
                }
            }
        }
        let (current, velocity) = (&z[2 * n..3 * n], &z[n..2 * n]);
        let (current_bound, velocity_bound) =
            (&self.bounds.current[..n], &self.bounds.velocity[..n]);
        for (i, (&current, &bound)) in current.iter().zip(current_bound).enumerate() {
            if current.abs() > bound {
                return Err(SimError::CurrentRunaway {
                    time,
                    last_good_time,
                    joint: i,
                    value: current,
                    bound,
                });
            }
        }
        for (i, (&qd, &bound)) in velocity.iter().zip(velocity_bound).enumerate() {
            if qd.abs() > bound {
                return Err(SimError::VelocityRunaway {
                    time,
                    last_good_time,
                    joint: i,
                    value: qd,
                    bound,
                });
            }
        }
        Ok(())
    }
}

/// The derivative `dz` of one RK4 stage at `z` (time `t`, in the substep from `t_s`): NaN
/// when `z` is not finite (the caller's state check then names the quantity), else
/// [`Plant::mechanics`] (skipped when `reuse`: the workspace holds it at this `z` already)
/// and [`Plant::electrical`] with φ's left limit at the last stage, which belongs to
/// `[t_s, t_s + h)`. Stages 1–3 lie within `h q̇` of the substep's start, whose exact
/// evaluation (stage 0, or the tick's) left the joints' sines and cosines in the workspace:
/// a planar chain starts from those ([`Plant::mechanics_n`] with `near`).
///
/// `N`, `M`: the joint count and the state length as for [`Simulator::substep_n`].
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn stage_derivative<const N: usize, const M: usize>(
    plant: &Plant,
    ws: &mut Workspace,
    stage: usize,
    reuse: bool,
    t: f64,
    t_s: f64,
    z: &[f64],
    (applied, held, near_local): (&[f64], Option<&[f64; N]>, NearLocal<'_, N>),
    dz: &mut [f64],
) -> Result<(), SimError> {
    // Stage 0 evaluates the state that passed the last check (or the initial one).
    if stage > 0 && !all_finite_len::<M>(z) {
        dz.fill(f64::NAN);
        return Ok(());
    }
    // Stages 1–3 of a planar chain with the drive held: the whole derivative in locals
    // (the same bits), unless the state needs the general evaluation below.
    if let (true, Some((planes, drive)), Some(z), Some(dz)) = (
        stage > 0,
        near_local,
        z.first_chunk::<M>(),
        dz.first_chunk_mut::<M>(),
    ) {
        if plant.near_stage_chain::<N, M>(ws, planes, z, drive, dz) {
            return Ok(());
        }
    }
    if !reuse {
        plant
            .mechanics_n::<N>(ws, z, false, stage > 0)
            .map_err(|source| SimError::Contact {
                time: t,
                last_good_time: t_s,
                source,
            })?;
    }
    match held {
        Some(drive) => plant.electrical_driven::<N>(ws, z, drive, dz),
        None => plant.electrical_n::<N>((ws, t, stage == 3, z, applied, dz)),
    }
    Ok(())
}

/// The half-spaces and the held drive when a substep's stages 1–3 take
/// [`Plant::near_stage_chain`] ([`Plant::local_chain_planes`] and [`Plant::held_drive`]),
/// else None.
type NearLocal<'a, const N: usize> = Option<(&'a [Plane], &'a [f64; N])>;
