//! `mrimp compare`: the same scenario and plant under several control laws (`controller.kind`),
//! the comparison table printed and written (`compare.csv`, `compare.json`) and overlay figures.

use std::io::Write;
use std::path::Path;

use mrimp::run::{execute_with_collisions, RunResult};
use mrimp::scenario::{self, ControllerKind};
use mrimp_urdf::DriveRequirement;
use rayon::prelude::*;

use crate::cli::CompareArgs;
use crate::commands::load;
use crate::commands::sweep::{fresh_directory, progress_bar, write_atomic};
use crate::error::Error;

/// Parses `a,b,c` into controller kinds (every name known, none twice).
pub fn parse_controllers(text: &str) -> Result<Vec<ControllerKind>, String> {
    let mut kinds = Vec::new();
    for name in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let kind = ControllerKind::from_name(name).ok_or_else(|| {
            let all: Vec<&str> = ControllerKind::ALL.iter().map(|k| k.name()).collect();
            format!("unknown controller '{name}' (known: {})", all.join(", "))
        })?;
        if kinds.contains(&kind) {
            return Err(format!("controller '{name}' is given twice"));
        }
        kinds.push(kind);
    }
    if kinds.is_empty() {
        return Err("no controller given".into());
    }
    Ok(kinds)
}

/// Runs the command.
pub fn run(args: &CompareArgs) -> Result<(), Error> {
    let kinds = match &args.controllers {
        Some(text) => {
            parse_controllers(text).map_err(|e| Error::Usage(format!("--controllers: {e}")))?
        }
        None => ControllerKind::ALL.to_vec(),
    };
    let robot = load(
        &args.urdf,
        args.motors.as_deref(),
        DriveRequirement::Required,
    )?;
    for w in &robot.warnings {
        eprintln!("mrimp: warning: {w}");
    }
    let mut base = scenario::load(&args.scenario)?;
    base.sweep = None;
    let out = match &args.out {
        Some(dir) => dir.clone(),
        None => fresh_directory(&Path::new("out").join(format!("{}-compare", base.name))),
    };
    std::fs::create_dir_all(&out).map_err(Error::Output)?;
    let label = args.scenario.display().to_string();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads.map_or(0, usize::from))
        .build()
        .map_err(|e| Error::Internal(format!("cannot start the worker threads: {e}")))?;
    let bar = progress_bar(kinds.len(), "controllers", args.quiet);
    bar.set_message(format!(
        "{} ({} s simulated each)",
        base.name, base.duration
    ));
    let results: Vec<Result<RunResult, Error>> = pool.install(|| {
        kinds
            .par_iter()
            .map(|kind| {
                let mut f = base.clone();
                f.controller.kind = *kind;
                let r = execute_with_collisions(&f, &robot.model, &robot.collisions, |_| {})
                    .map_err(|source| Error::Setup {
                        file: format!("{label} (controller {})", kind.name()),
                        source,
                    });
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    let results: Vec<RunResult> = results.into_iter().collect::<Result<_, _>>()?;
    let summaries: Vec<_> = results.iter().map(|r| r.summary.clone()).collect();
    let table = mrimp::compare::csv(&summaries);
    write_atomic(&out.join("compare.csv"), |w| w.write_all(table.as_bytes()))?;
    write_atomic(&out.join("compare.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &summaries).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    })?;
    let text = std::fs::read_to_string(&args.scenario).unwrap_or_default();
    write_atomic(&out.join("scenario.yaml"), |w| w.write_all(text.as_bytes()))?;
    if !args.no_plots {
        let refs: Vec<(String, &RunResult)> = results
            .iter()
            .map(|r| (r.summary.controller.clone(), r))
            .collect();
        mrimp::plots::write_compare_figures(&refs, &out)
            .map_err(|e| Error::Internal(e.to_string()))?;
    }
    if !args.quiet {
        print!("{}", mrimp::compare::pretty(&summaries));
        say!(
            "errors are x − x_m against the target impedance (t ≥ 1 s); results in {}",
            out.display()
        );
    }
    if args.report {
        crate::commands::report::write_report(&out, args.quiet)?;
    }
    Ok(())
}
