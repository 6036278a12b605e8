//! The `mrimp` package: scenario files, run orchestration, output files and plots. Physics and
//! control live in the crates under `crates/`; this package only wires them together.

pub mod compare;
pub mod holding;
pub mod plots;
pub mod record;
pub mod report;
pub mod run;
pub mod scenario;
pub mod setup;
pub mod sweep;
