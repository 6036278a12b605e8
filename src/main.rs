//! `mrimp`: the command line of the model-reference impedance control project.
//!
//! Subcommands (see `mrimp --help`): `inspect` (what the loader made of a URDF and its motor
//! sidecar) and `dynamics` (the rigid-body dynamics at given states, as JSON). Exit codes are
//! listed in [`error`].

mod cli;
mod commands;
mod error;
mod states;

use std::process::ExitCode;

use clap::Parser;

use crate::error::{EXIT_INTERNAL, EXIT_OK};

fn main() -> ExitCode {
    // Usage errors: clap prints them and exits with 2 (0 for --help and --version).
    let cli = cli::Cli::parse();
    // A panic is a bug: the default hook has printed it; exit with the internal-failure code.
    match std::panic::catch_unwind(move || commands::dispatch(cli.command)) {
        Ok(Ok(())) => ExitCode::from(EXIT_OK),
        Ok(Err(e)) => {
            eprintln!("mrimp: error: {e}");
            ExitCode::from(e.exit_code())
        }
        Err(_) => ExitCode::from(EXIT_INTERNAL),
    }
}
