//! The subcommands, one module each, and what they share: loading the robot and writing the
//! output.

/// `println!` for the human summaries on the terminal, which never fails: the results are in
/// files, so a closed stdout (`mrimp run … | head`) must not abort a run before they are moved
/// into place.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stdout(), $($arg)*);
    }};
}

pub mod compare;
pub mod dynamics;
pub mod inspect;
pub mod report;
pub mod run;
pub mod sweep;

use std::io::Write;
use std::path::Path;

use mrimp_urdf::{load_robot, DriveRequirement, Robot};
use nalgebra::{Dim, Matrix, RawStorage};
use serde::Serialize;

use crate::cli::Command;
use crate::error::Error;

/// Runs one subcommand.
pub fn dispatch(command: Command) -> Result<(), Error> {
    match command {
        Command::Inspect(args) => inspect::run(&args),
        Command::Dynamics(args) => dynamics::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Compare(args) => compare::run(&args),
        Command::Report(args) => report::run(&args),
    }
}

/// Loads the URDF and its motor sidecar (`motors`, else `NAME.motors.yaml` next to the URDF).
pub fn load(urdf: &Path, motors: Option<&Path>, drives: DriveRequirement) -> Result<Robot, Error> {
    Ok(load_robot(urdf, motors, drives)?)
}

/// Writes `text` to standard output. A closed pipe (`mrimp … | head`) ends quietly.
pub fn write_stdout(text: &str) -> Result<(), Error> {
    let mut out = std::io::stdout().lock();
    let result = out.write_all(text.as_bytes()).and_then(|()| out.flush());
    match result {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(Error::Output(e)),
    }
}

/// Writes `value` as pretty-printed JSON (numbers at full, round-trip precision) and a newline.
pub fn write_json<T: Serialize>(value: &T) -> Result<(), Error> {
    let mut text = serde_json::to_string_pretty(value)?;
    text.push('\n');
    write_stdout(&text)
}

/// A matrix as an array of rows.
pub fn rows<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Vec<Vec<f64>> {
    (0..m.nrows())
        .map(|i| (0..m.ncols()).map(|j| m[(i, j)]).collect())
        .collect()
}

/// A vector (or any matrix, column by column) as a flat array.
pub fn flat<R: Dim, C: Dim, S: RawStorage<f64, R, C>>(m: &Matrix<f64, R, C, S>) -> Vec<f64> {
    m.iter().copied().collect()
}
