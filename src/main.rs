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
    if let Err(message) = cpu_supports_build() {
        eprintln!("mrimp: error: {message}");
        return ExitCode::from(EXIT_INTERNAL);
    }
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

/// The instruction sets this binary was compiled for (`.cargo/config.toml` asks for x86-64-v3)
/// against the CPU's, checked before any of the program's numerics run: a message in place of
/// a crash on an illegal instruction.
fn cpu_supports_build() -> Result<(), String> {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx2"))]
    {
        use std::arch::is_x86_feature_detected as has;
        let v3 = [
            ("avx2", has!("avx2")),
            ("fma", has!("fma")),
            ("bmi1", has!("bmi1")),
            ("bmi2", has!("bmi2")),
            ("lzcnt", has!("lzcnt")),
            ("movbe", has!("movbe")),
            ("f16c", has!("f16c")),
        ];
        let missing: Vec<&str> = v3.iter().filter(|f| !f.1).map(|f| f.0).collect();
        if !missing.is_empty() {
            return Err(format!(
                "this build uses x86-64-v3 instructions (set in .cargo/config.toml) and this \
                 CPU lacks {}; rebuild with RUSTFLAGS=\"\" cargo build --release",
                missing.join(", ")
            ));
        }
    }
    Ok(())
}
