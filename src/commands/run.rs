//! `mrimp run`: one closed-loop simulation (or a one-parameter sweep) from a robot and a
//! scenario, with the time series, the summary and the figures written to an output directory.

use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use mrimp::run::{execute_observed, Recording, RunResult};
use mrimp::scenario::{self, ScenarioFile};
use mrimp_urdf::DriveRequirement;

use crate::cli::RunArgs;
use crate::commands::load;
use crate::error::Error;

/// Runs the command.
pub fn run(args: &RunArgs) -> Result<(), Error> {
    let robot = load(
        &args.urdf,
        args.motors.as_deref(),
        DriveRequirement::Required,
    )?;
    for w in &robot.warnings {
        eprintln!("mrimp: warning: {w}");
    }
    let file = scenario::load(&args.scenario)?;
    let target = match &args.out {
        Some(dir) => {
            check_target(dir, args.overwrite)?;
            dir.clone()
        }
        None => fresh_directory(&Path::new("out").join(&file.name))?,
    };
    let staging = Staging::new(&target, args.out.is_none())?;
    let result = run_into(args, &robot, &file, staging.path(), &target);
    // Partial results of a run that stopped early are kept; a setup error leaves nothing.
    match &result {
        Ok(()) | Err(Error::Diverged(_)) => {
            staging.commit()?;
            if !args.quiet {
                say!("  results in {}", target.display());
            }
        }
        Err(_) => staging.discard(),
    }
    result
}

/// Simulates and writes every output into `out` (the staging directory that becomes
/// `target`).
fn run_into(
    args: &RunArgs,
    robot: &mrimp_urdf::Robot,
    file: &ScenarioFile,
    out: &Path,
    target: &Path,
) -> Result<(), Error> {
    let scenario_label = args.scenario.display().to_string();
    match file.sweep.clone() {
        None => {
            let result = simulate(file, robot, &scenario_label, args.quiet, args.no_plots)?;
            let times = write_outputs(&result, file, out, args.no_plots)?;
            print_summary(&result, &robot.model, &times, args.quiet);
            if args.report {
                let text = std::fs::read_to_string(&args.scenario).unwrap_or_default();
                write_atomic(&out.join("scenario.yaml"), |w| w.write_all(text.as_bytes()))?;
                let title = target.file_name().map(|n| n.to_string_lossy().into_owned());
                crate::commands::report::write_report_titled(out, title.as_deref(), args.quiet)?;
            }
            check_finished(&result)
        }
        Some(sweep) if !sweep.is_single_parameter() => Err(Error::Usage(format!(
            "{}: the sweep block has a grid or random draws: run it with `mrimp sweep`",
            args.scenario.display()
        ))),
        Some(sweep) => {
            let mut results = Vec::new();
            for value in &sweep.values {
                let variant =
                    scenario::with_sweep_value(file, &args.scenario, &sweep.parameter, *value)?;
                let label = format!("{}={}", sweep.parameter, value);
                let dir = out.join(sanitize(&label));
                std::fs::create_dir_all(&dir).map_err(Error::Output)?;
                let result = simulate(&variant, robot, &scenario_label, args.quiet, args.no_plots)?;
                let times = write_outputs(&result, &variant, &dir, args.no_plots)?;
                print_summary(&result, &robot.model, &times, args.quiet);
                if !args.quiet {
                    say!(
                        "  in sub-directory {}",
                        dir.strip_prefix(out).unwrap_or(&dir).display()
                    );
                }
                results.push((label, result));
            }
            let summaries: Vec<_> = results
                .iter()
                .map(|(label, r)| serde_json::json!({ "run": label, "summary": r.summary }))
                .collect();
            write_atomic(&out.join("sweep_summary.json"), |w| {
                serde_json::to_writer_pretty(&mut *w, &summaries).map_err(std::io::Error::other)
            })?;
            if !args.no_plots {
                let refs: Vec<(String, &RunResult)> =
                    results.iter().map(|(l, r)| (l.clone(), r)).collect();
                mrimp::plots::write_sweep_figures(&refs, out)
                    .map_err(|e| Error::Internal(e.to_string()))?;
            }
            for (_, r) in &results {
                check_finished(r)?;
            }
            Ok(())
        }
    }
}

fn simulate(
    file: &ScenarioFile,
    robot: &mrimp_urdf::Robot,
    label: &str,
    quiet: bool,
    no_plots: bool,
) -> Result<RunResult, Error> {
    let bar = if quiet || !std::io::stderr().is_terminal() {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new(1000);
        bar.set_style(
            ProgressStyle::with_template(
                "{msg} [{bar:40}] {percent:>3}% {elapsed_precise} (eta {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        bar.set_message(format!("{} ({} s simulated)", file.name, file.duration));
        bar
    };
    // Pre-run warnings (a substep too coarse for the stiffest mode) go out before the first tick:
    // the run may take a while and then blow up, and the user should not wait to learn why.
    let (model, collisions) = (&robot.model, &robot.collisions);
    // The figure of ψ̂ (Fig. 9) and `record_fuzzy_rules` read every rule's ψ̂; nothing else does.
    let recording = Recording {
        fuzzy_rules: file.record_fuzzy_rules || !no_plots,
    };
    let result = execute_observed(
        file,
        model,
        collisions,
        recording,
        |w| bar.suspend(|| eprintln!("mrimp: warning: {w}")),
        |fraction| bar.set_position((fraction * 1000.0) as u64),
    )
    .map_err(|source| Error::Setup {
        file: label.to_string(),
        source,
    })?;
    bar.finish_and_clear();
    Ok(result)
}

fn check_finished(result: &RunResult) -> Result<(), Error> {
    match &result.summary.status.stopped_because {
        None => Ok(()),
        Some(reason) => {
            // The pre-run check of the substep against the fast modes usually knows why; else a
            // reference that ran the task Jacobian into a singularity.
            let warnings = &result.summary.warnings;
            let cause = warnings
                .iter()
                .find(|w| w.contains("stability limit"))
                .or_else(|| warnings.iter().find(|w| w.contains("singularity")))
                .filter(|_| !reason.contains("likely cause"))
                .map(|w| format!("; likely cause: {w}"))
                .unwrap_or_default();
            Err(Error::Diverged(format!(
                "simulation of '{}' stopped early: {reason} (results up to t = {} s were \
                 written){cause}",
                result.summary.scenario, result.summary.status.last_good_time_s
            )))
        }
    }
}

/// `base`, or `base-2`, `base-3`, … if it exists already, created (empty) here so that two
/// runs started together cannot pick the same name.
fn fresh_directory(base: &Path) -> Result<PathBuf, Error> {
    if let Some(parent) = base.parent() {
        std::fs::create_dir_all(parent).map_err(Error::Output)?;
    }
    for k in 1..10_000u32 {
        let candidate = if k == 1 {
            base.to_path_buf()
        } else {
            PathBuf::from(format!("{}-{k}", base.display()))
        };
        match std::fs::create_dir(&candidate) {
            Ok(()) => return Ok(candidate),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
            Err(e) => return Err(Error::Output(e)),
        }
    }
    Err(Error::Usage(format!(
        "{0} and {0}-2 … {0}-9999 all exist: clean up out/ or pass --out",
        base.display()
    )))
}

/// An explicitly named output directory may be new or empty; a non-empty one only with
/// `--overwrite`.
fn check_target(dir: &Path, overwrite: bool) -> Result<(), Error> {
    if !dir.exists() {
        return Ok(());
    }
    if !dir.is_dir() {
        return Err(Error::Usage(format!(
            "--out {}: exists and is not a directory",
            dir.display()
        )));
    }
    let empty = std::fs::read_dir(dir)
        .map_err(Error::Output)?
        .next()
        .is_none();
    if empty || overwrite {
        Ok(())
    } else {
        Err(Error::Usage(format!(
            "--out {}: the directory exists and is not empty (an earlier run?); pass \
             --overwrite to replace it, or choose another directory",
            dir.display()
        )))
    }
}

/// The hidden directory `.NAME.partial-PID` next to the target that the outputs are written
/// into; [`Staging::commit`] moves it into place, so the target only ever holds complete
/// outputs (or, with --overwrite, the earlier run's until the new one is complete).
struct Staging {
    dir: PathBuf,
    target: PathBuf,
    /// The target is an empty directory reserved by [`fresh_directory`] for this run.
    reserved: bool,
}

impl Staging {
    fn new(target: &Path, reserved: bool) -> Result<Self, Error> {
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".to_owned());
        let parent = match target.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        std::fs::create_dir_all(&parent).map_err(Error::Output)?;
        let dir = parent.join(format!(".{name}.partial-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir(&dir).map_err(Error::Output)?;
        Ok(Self {
            dir,
            target: target.to_path_buf(),
            reserved,
        })
    }

    fn path(&self) -> &Path {
        &self.dir
    }

    /// Moves the outputs into place. An empty target (a fresh name reserved by
    /// [`fresh_directory`]) is replaced by the rename itself; a non-empty one (--overwrite) is
    /// moved aside first and removed once the new outputs are in place.
    fn commit(self) -> Result<(), Error> {
        let mut old = None;
        if self.target.exists() {
            let empty = std::fs::read_dir(&self.target)
                .map_err(Error::Output)?
                .next()
                .is_none();
            if empty {
                std::fs::remove_dir(&self.target).map_err(Error::Output)?;
            } else {
                let aside = self.dir.with_extension("old");
                std::fs::rename(&self.target, &aside).map_err(Error::Output)?;
                old = Some(aside);
            }
        }
        std::fs::rename(&self.dir, &self.target).map_err(Error::Output)?;
        if let Some(aside) = old {
            std::fs::remove_dir_all(&aside).map_err(Error::Output)?;
        }
        Ok(())
    }

    fn discard(self) {
        let _ = std::fs::remove_dir_all(&self.dir);
        if self.reserved {
            // The fresh name reserved for this run, still empty, is released.
            let _ = std::fs::remove_dir(&self.target);
        }
    }
}

fn sanitize(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.=".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Writes to `path.tmp` and renames, so a killed run never leaves a complete-looking file.
fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), Error> {
    let tmp = path.with_extension("tmp");
    let file = std::fs::File::create(&tmp).map_err(Error::Output)?;
    // 256 KiB rather than the default 8 KiB: the wall run's 7.7 MB `timeseries.csv` in 30
    // writes instead of 940
    let mut w = BufWriter::with_capacity(256 * 1024, file);
    write(&mut w)
        .and_then(|()| w.flush())
        .map_err(Error::Output)?;
    drop(w);
    std::fs::rename(&tmp, path).map_err(Error::Output)
}

/// Wall-clock seconds spent writing a run's outputs, for the terminal summary (the issue's
/// speed bar counts the data files with the simulation and the figures apart).
struct OutputTimes {
    /// `timeseries.csv` and `summary.json`.
    data_s: f64,
    /// The figures and how many were drawn; `None` with `--no-plots`.
    figures: Option<(usize, f64)>,
}

fn write_outputs(
    result: &RunResult,
    file: &ScenarioFile,
    dir: &Path,
    no_plots: bool,
) -> Result<OutputTimes, Error> {
    let started = Instant::now();
    write_atomic(&dir.join("timeseries.csv"), |w| {
        let keep = mrimp::record::csv_column_filter(file.record_fuzzy_rules);
        result.record.write_csv_where(w, keep)
    })?;
    write_atomic(&dir.join("summary.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &result.summary).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    })?;
    let data_s = started.elapsed().as_secs_f64();
    let figures = if no_plots {
        None
    } else {
        let started = Instant::now();
        let figures = dir.join("figures");
        std::fs::create_dir_all(&figures).map_err(Error::Output)?;
        let written = mrimp::plots::write_run_figures(result, file, &figures)
            .map_err(|e| Error::Internal(e.to_string()))?;
        Some((written.len(), started.elapsed().as_secs_f64()))
    };
    Ok(OutputTimes { data_s, figures })
}

fn fmt_opt(x: Option<f64>, unit: &str) -> String {
    x.map_or("none".to_string(), |v| format!("{v:.4} {unit}"))
}

/// Milli-units of a task coordinate for the terminal: mm for positions and prismatic joint
/// rows, mrad for orientation and revolute joint rows.
fn milli_unit(axis: &str, model: &mrimp_dynamics::Model) -> &'static str {
    match axis.strip_prefix("q:") {
        Some(joint) => match model.joint_index(joint).map(|i| model.joint(i).kind) {
            Some(mrimp_dynamics::JointKind::Prismatic) => "mm",
            _ => "mrad",
        },
        None if axis.starts_with('r') => "mrad",
        None => "mm",
    }
}

/// `x 0.123 mm, rx 0.456 mrad`: one entry per task coordinate, in milli-units.
fn per_axis_milli(values: &[f64], axes: &[String], model: &mrimp_dynamics::Model) -> String {
    values
        .iter()
        .zip(axes)
        .map(|(v, a)| format!("{a} {:.3} {}", v * 1e3, milli_unit(a, model)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn print_summary(
    result: &RunResult,
    model: &mrimp_dynamics::Model,
    times: &OutputTimes,
    quiet: bool,
) {
    if quiet {
        return;
    }
    let s = &result.summary;
    let volts: Vec<String> = s
        .max_abs_voltage_v
        .iter()
        .map(|v| format!("{v:.2}"))
        .collect();
    say!(
        "{} on {} ({}): {}",
        s.scenario,
        s.robot,
        s.joints.join(", "),
        if s.status.finished {
            "finished"
        } else {
            "STOPPED EARLY"
        }
    );
    if let Some(reason) = &s.status.stopped_because {
        say!("  stopped: {reason}");
    }
    say!(
        "  simulated {:.3} s in {} steps, wall time {:.3} s",
        s.sim_time_s,
        s.steps,
        s.wall_time_s
    );
    let figures = match times.figures {
        Some((count, seconds)) => format!(", {count} figures {seconds:.3} s"),
        None => String::new(),
    };
    say!(
        "  written in             CSV + JSON {:.3} s{figures}",
        times.data_s
    );
    say!(
        "  contact onset          {}",
        fmt_opt(s.contact_onset_s, "s")
    );
    say!(
        "  peak contact force     {:.2} N at {}",
        s.peak_contact_force_n,
        fmt_opt(s.peak_contact_time_s, "s")
    );
    say!("  final contact force    {:.2} N", s.final_contact_force_n);
    for l in &s.link_contacts {
        say!(
            "  link contact           {}: first at {:.4} s, peak {:.2} N at {:.4} s (not in F_e)",
            l.link,
            l.first_contact_s,
            l.peak_normal_force_n,
            l.peak_time_s
        );
    }
    say!(
        "  max |e| (t ≥ 1 s)      {}",
        per_axis_milli(&s.reference_error_max_abs_m, &s.task_axes, model)
    );
    say!(
        "  final x_d − x_m        {}",
        per_axis_milli(&s.final_xd_minus_xm_m, &s.task_axes, model)
    );
    say!("  max |v|                [{}] V", volts.join(", "));
    if let (Some(w), Some(t)) = (s.min_manipulability, s.min_manipulability_time_s) {
        say!("  min manipulability     {w:.3e} at {t:.4} s");
    }
    for w in &s.warnings {
        say!("  warning: {w}");
    }
}
