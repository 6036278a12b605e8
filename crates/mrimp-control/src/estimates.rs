//! What an adaptive law has learnt, for summaries: the adapted parameters and η̂. A law without
//! adaptation reports none.

use crate::{Controller, ImpedanceController};

/// The estimates of an adaptive controller (empty for a fixed law).
pub trait Estimates {
    /// Names of the adapted parameters.
    fn parameter_names(&self) -> &[String] {
        &[]
    }
    /// Their current estimates, same order.
    fn parameter_estimates(&self) -> &[f64] {
        &[]
    }
    /// η̂ of the robustifying term (eq. 65); 0 without one.
    fn eta_estimate(&self) -> f64 {
        0.0
    }
}

/// A control law the run loop can drive and summarise.
pub trait ControlLaw: Controller + Estimates {}

impl<T: Controller + Estimates> ControlLaw for T {}

impl Estimates for ImpedanceController {
    fn parameter_names(&self) -> &[String] {
        ImpedanceController::parameter_names(self)
    }
    fn parameter_estimates(&self) -> &[f64] {
        ImpedanceController::parameter_estimates(self).as_slice()
    }
    fn eta_estimate(&self) -> f64 {
        ImpedanceController::eta_estimate(self)
    }
}

impl<C: Estimates + ?Sized> Estimates for Box<C> {
    fn parameter_names(&self) -> &[String] {
        (**self).parameter_names()
    }
    fn parameter_estimates(&self) -> &[f64] {
        (**self).parameter_estimates()
    }
    fn eta_estimate(&self) -> f64 {
        (**self).eta_estimate()
    }
}

impl<C: Controller + ?Sized> Controller for Box<C> {
    fn num_joints(&self) -> usize {
        (**self).num_joints()
    }
    fn period(&self) -> f64 {
        (**self).period()
    }
    fn update(
        &mut self,
        m: &crate::Measurement<'_>,
        voltages: &mut [f64],
    ) -> Result<(), crate::ControlError> {
        (**self).update(m, voltages)
    }
    fn signals(&self) -> &crate::Signals {
        (**self).signals()
    }
    fn set_signals_wanted(&mut self, wanted: bool) {
        (**self).set_signals_wanted(wanted)
    }
}
