//! The errors of the `mrimp` binary and the exit codes they map to.
//!
//! # Exit codes
//!
//! | code | meaning |
//! |---|---|
//! | 0 ([`EXIT_OK`]) | success (also `--help` and `--version`) |
//! | 1 ([`EXIT_INTERNAL`]) | internal failure: the output cannot be written, a computation produced a non-finite number from finite input, or a bug (a panic) |
//! | 2 ([`EXIT_USAGE`]) | usage error: clap's parse errors (unknown option, missing argument, malformed `--gravity`), an argument that does not fit the robot (`--frame` naming no frame of the model), and `run --out DIR` naming a non-empty directory without `--overwrite` |
//! | 3 ([`EXIT_INPUT`]) | input error: a URDF, motor sidecar, scenario or states file that cannot be read, is larger than 32 MiB or is invalid, or a scenario that does not fit the robot |
//! | 4 ([`EXIT_DIVERGED`]) | `run`: the simulation stopped early (non-finite or runaway state, controller failure); what was recorded up to then is written and `summary.json` says why; `sweep`: a run stopped early or failed |
//! | 130 ([`EXIT_INTERRUPTED`]) | `sweep`: stopped by Ctrl-C; the finished runs are written |
//!
//! Every error except clap's own is printed on stderr as `mrimp: error: <message>`; the message
//! names the file and the element (joint, link, field, state index) concerned. Clap prints its
//! usage errors itself (`error: …` plus a usage line) and exits with 2. `docs/cli.md` has the
//! same table.

use mrimp_urdf::LoadError;

use crate::states::StatesError;

/// Success.
pub const EXIT_OK: u8 = 0;
/// Internal failure (cannot write the output, a non-finite result, a panic).
pub const EXIT_INTERNAL: u8 = 1;
/// Usage error: the command line is wrong (clap's default code for its own errors).
pub const EXIT_USAGE: u8 = 2;
/// Input error: a URDF, motor sidecar, scenario or states file is unreadable or invalid.
pub const EXIT_INPUT: u8 = 3;
/// The simulation stopped early; partial results were written.
pub const EXIT_DIVERGED: u8 = 4;
/// A sweep was stopped by Ctrl-C; the finished runs were written (128 + SIGINT).
pub const EXIT_INTERRUPTED: u8 = 130;

/// Everything a subcommand can fail with.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The URDF or the motor sidecar (its `Display` names the file and the element).
    #[error(transparent)]
    Load(#[from] LoadError),
    /// The states file of `mrimp dynamics`.
    #[error(transparent)]
    States(#[from] StatesError),
    /// A scenario file that cannot be read or is invalid.
    #[error(transparent)]
    Scenario(#[from] mrimp::scenario::ScenarioError),
    /// A scenario that does not fit the robot.
    #[error("{file}: {source}")]
    Setup {
        file: String,
        source: mrimp::run::RunError,
    },
    /// The simulation stopped early; the message names the time and the quantity.
    #[error("{0}")]
    Diverged(String),
    /// Ctrl-C stopped the work; what was finished is written.
    #[error("{0}")]
    Interrupted(String),
    /// A command-line value that does not fit the robot, e.g. an unknown `--frame`.
    #[error("{0}")]
    Usage(String),
    /// Writing the output failed.
    #[error("cannot write the output: {0}")]
    Output(#[source] std::io::Error),
    /// Something that should not happen with valid input.
    #[error("internal failure: {0}")]
    Internal(String),
}

impl Error {
    /// The process exit code for this error (see the module documentation).
    pub fn exit_code(&self) -> u8 {
        match self {
            Error::Load(_) | Error::States(_) | Error::Scenario(_) | Error::Setup { .. } => {
                EXIT_INPUT
            }
            Error::Diverged(_) => EXIT_DIVERGED,
            Error::Interrupted(_) => EXIT_INTERRUPTED,
            Error::Usage(_) => EXIT_USAGE,
            Error::Output(_) | Error::Internal(_) => EXIT_INTERNAL,
        }
    }
}

impl From<serde_json::Error> for Error {
    /// Serialising our own output can only fail when writing fails.
    fn from(e: serde_json::Error) -> Self {
        match e.io_error_kind() {
            Some(kind) => Error::Output(std::io::Error::new(kind, e)),
            None => Error::Internal(format!("cannot serialise the output: {e}")),
        }
    }
}
