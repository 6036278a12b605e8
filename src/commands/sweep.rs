//! `mrimp sweep`: every run of a scenario's `sweep:` block (or one shard of them) in parallel,
//! one row per run in `sweep.csv`, the overlays of Figs. 12–13, optionally the time series of
//! every run; `--merge` joins the outputs of shards. See `docs/sweeps.md`.

use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};
use mrimp::plots::RunTrace;
use mrimp::run::{execute_with_collisions, RunResult};
use mrimp::scenario::{self, ScenarioFile};
use mrimp::sweep::{self, Row, SweepPoint};
use mrimp_urdf::DriveRequirement;
use rayon::prelude::*;

use crate::cli::SweepArgs;
use crate::commands::load;
use crate::error::Error;

/// Overlay figures are drawn when a sweep (or shard) has at most this many runs: more lines
/// are unreadable, and their records would have to stay in memory.
pub const MAX_OVERLAY_RUNS: usize = 16;

/// Decimated ‖F_e‖ and position of every run (`mrimp::plots::RunTrace`), for merged figures.
pub const TRACES_FILE: &str = "sweep_traces.json";

/// Set by Ctrl-C: no new run starts; runs in progress finish and are kept.
static STOP: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler (once per process): the first Ctrl-C stops starting runs, the
/// second ends the process at once.
pub fn install_interrupt_handler() {
    let _ = ctrlc::set_handler(|| {
        if STOP.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
        eprintln!(
            "\nmrimp: interrupted: finishing the runs in progress and writing the results \
             (Ctrl-C again to quit at once)"
        );
    });
}

pub fn interrupted() -> bool {
    STOP.load(Ordering::SeqCst)
}

/// Writes to a temporary file and renames, so a killed run never leaves a complete-looking file.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), Error> {
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    let tmp = path.with_file_name(format!(".{name}.partial"));
    let file = std::fs::File::create(&tmp).map_err(Error::Output)?;
    let mut w = BufWriter::new(file);
    write(&mut w)
        .and_then(|()| w.flush())
        .map_err(Error::Output)?;
    drop(w);
    std::fs::rename(&tmp, path).map_err(Error::Output)
}

/// A progress bar over `len` items with an ETA (hidden when quiet or not on a terminal).
pub fn progress_bar(len: usize, what: &str, quiet: bool) -> ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(len as u64);
    bar.set_style(
        ProgressStyle::with_template(&format!(
            "{{msg}} [{{bar:40}}] {{pos}}/{{len}} {what} {{elapsed_precise}} (eta {{eta}})"
        ))
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

/// The `sweep.json` of an output directory: what the table covers.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct SweepMeta {
    pub scenario: String,
    pub robot: String,
    pub total_runs: usize,
    /// `K/N`, or `merged`, or `all`.
    pub shard: String,
    pub runs: Vec<usize>,
    pub finished: usize,
    pub interrupted: bool,
}

/// Runs the command.
pub fn run(args: &SweepArgs) -> Result<(), Error> {
    if !args.merge.is_empty() {
        return merge(
            &args.merge,
            args.out.as_deref().unwrap_or(Path::new("out/merged")),
        );
    }
    let (Some(urdf), Some(scenario_path)) = (&args.urdf, &args.scenario) else {
        return Err(Error::Usage(
            "sweep needs ROBOT.urdf and SCENARIO.yaml (or --merge DIRS...)".into(),
        ));
    };
    let robot = load(urdf, args.motors.as_deref(), DriveRequirement::Required)?;
    for w in &robot.warnings {
        eprintln!("mrimp: warning: {w}");
    }
    let base = scenario::load(scenario_path)?;
    let Some(block) = base.sweep.clone() else {
        return Err(Error::Scenario(scenario::ScenarioError {
            file: scenario_path.clone(),
            field: "sweep".into(),
            message: "is missing: `mrimp sweep` needs a sweep block (docs/sweeps.md)".into(),
        }));
    };
    let all = sweep::plan(&base, &block, scenario_path)?;
    let total = all.len();
    let (shard_label, points) = match &args.shard {
        Some(text) => {
            let (k, n) =
                sweep::parse_shard(text).map_err(|e| Error::Usage(format!("--shard: {e}")))?;
            (format!("{k}/{n}"), sweep::shard(all, k, n))
        }
        None => ("all".to_string(), all),
    };
    // Every run's scenario first: a bad path or value is an input error before any simulation.
    let scenarios: Vec<(SweepPoint, ScenarioFile)> = points
        .into_iter()
        .map(|p| sweep::scenario_for(&base, &block, &p, scenario_path).map(|f| (p, f)))
        .collect::<Result<_, _>>()?;
    let out = match &args.out {
        Some(dir) => dir.clone(),
        None => fresh_directory(&Path::new("out").join(format!("{}-sweep", base.name))),
    };
    std::fs::create_dir_all(&out).map_err(Error::Output)?;
    let keep_records = !args.no_plots && scenarios.len() <= MAX_OVERLAY_RUNS;
    // A decimated trace of each run, for the bands beyond the overlay limit and for the figures
    // of a merge of shards (`sweep_traces.json`).
    let keep_traces = !args.no_plots;
    let threads = args.threads.map_or(0, usize::from);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Internal(format!("cannot start the worker threads: {e}")))?;
    install_interrupt_handler();
    let bar = progress_bar(scenarios.len(), "runs", args.quiet);
    bar.set_message(format!(
        "{} ({} runs of {total})",
        base.name,
        scenarios.len()
    ));
    let kept: Mutex<Vec<(usize, String, RunResult)>> = Mutex::new(Vec::new());
    let traces: Mutex<Vec<RunTrace>> = Mutex::new(Vec::new());
    let label = scenario_path.display().to_string();
    let results: Vec<Option<Result<Row, Error>>> = pool.install(|| {
        scenarios
            .par_iter()
            .map(|(point, file)| {
                if interrupted() {
                    return None;
                }
                let outcome = one_run(point, file, &robot, &out, args.timeseries, &label);
                bar.inc(1);
                Some(outcome.map(|(row, result)| {
                    if keep_traces {
                        if let (Some(trace), Ok(mut k)) = (
                            RunTrace::from_result(point.index, &result, planned_rows(file)),
                            traces.lock(),
                        ) {
                            k.push(trace);
                        }
                    }
                    if keep_records {
                        if let Ok(mut k) = kept.lock() {
                            k.push((point.index, point.label(), result));
                        }
                    }
                    row
                }))
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut rows: Vec<Row> = Vec::new();
    let mut failures: Vec<(usize, String)> = Vec::new();
    let mut done = Vec::new();
    for ((point, _), r) in scenarios.iter().zip(results) {
        match r {
            None => {}
            Some(Ok(row)) => {
                done.push(point.index);
                rows.push(row);
            }
            Some(Err(e)) => {
                done.push(point.index);
                failures.push((point.index, e.to_string()));
                let like = rows.first().cloned();
                rows.push(sweep::failed_row(point, &e.to_string(), like.as_ref()));
            }
        }
    }
    // Failed rows written before a good one lack its columns: redo them against it.
    if let Some(good) = rows
        .iter()
        .find(|r| r.iter().any(|(c, v)| c == "status.finished" && v == "1"))
        .cloned()
    {
        for (index, message) in &failures {
            if let Some((point, _)) = scenarios.iter().find(|(p, _)| p.index == *index) {
                if let Some(slot) = rows.iter_mut().find(|r| r[0].1 == index.to_string()) {
                    *slot = sweep::failed_row(point, message, Some(&good));
                }
            }
        }
    }
    write_atomic(&out.join("sweep.csv"), |w| sweep::write_csv(&rows, w))?;
    let finished = rows
        .iter()
        .filter(|r| r.iter().any(|(c, v)| c == "status.finished" && v == "1"))
        .count();
    let meta = SweepMeta {
        scenario: base.name.clone(),
        robot: robot.model.name().to_string(),
        total_runs: total,
        shard: shard_label,
        runs: done.clone(),
        finished,
        interrupted: interrupted(),
    };
    write_atomic(&out.join("sweep.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &meta).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    })?;
    let text = std::fs::read_to_string(scenario_path).unwrap_or_default();
    write_atomic(&out.join("scenario.yaml"), |w| w.write_all(text.as_bytes()))?;
    let mut kept = kept.into_inner().unwrap_or_default();
    kept.sort_by_key(|(i, _, _)| *i);
    if keep_records && !kept.is_empty() {
        let refs: Vec<(String, &RunResult)> = kept.iter().map(|(_, l, r)| (l.clone(), r)).collect();
        mrimp::plots::write_sweep_figures(&refs, &out)
            .map_err(|e| Error::Internal(e.to_string()))?;
    }
    let mut traces = traces.into_inner().unwrap_or_default();
    traces.sort_by_key(|t| t.index);
    if keep_traces {
        write_atomic(&out.join(TRACES_FILE), |w| {
            serde_json::to_writer(&mut *w, &traces).map_err(std::io::Error::other)
        })?;
        if !keep_records && !traces.is_empty() {
            mrimp::plots::write_sweep_envelopes(&traces, &out)
                .map_err(|e| Error::Internal(e.to_string()))?;
        }
    }
    if !args.quiet {
        say!(
            "{}: {} of {} runs done ({finished} finished), table in {}",
            base.name,
            done.len(),
            scenarios.len(),
            out.join("sweep.csv").display()
        );
        if keep_traces && !keep_records {
            say!(
                "  more than {MAX_OVERLAY_RUNS} runs: the figures show the median, 5–95 % and \
                 min–max bands instead of one line per run"
            );
        }
    }
    if args.report {
        crate::commands::report::write_report(&out, args.quiet)?;
    }
    if interrupted() {
        return Err(Error::Interrupted(format!(
            "sweep interrupted: {} of {} runs were finished and written to {}",
            done.len(),
            scenarios.len(),
            out.display()
        )));
    }
    if let Some((index, message)) = failures.first() {
        return Err(Error::Diverged(format!(
            "{} of {} runs failed, e.g. run {index}: {message}",
            failures.len(),
            scenarios.len()
        )));
    }
    let stopped = rows.len() - finished;
    if stopped > 0 {
        return Err(Error::Diverged(format!(
            "{stopped} of {} runs stopped early (status.stopped_because in sweep.csv)",
            rows.len()
        )));
    }
    Ok(())
}

/// One run: simulate, optionally write its time series, return its row.
fn one_run(
    point: &SweepPoint,
    file: &ScenarioFile,
    robot: &mrimp_urdf::Robot,
    out: &Path,
    timeseries: bool,
    label: &str,
) -> Result<(Row, RunResult), Error> {
    let result = execute_with_collisions(file, &robot.model, &robot.collisions, |_| {}).map_err(
        |source| Error::Setup {
            file: format!("{label} (run {}: {})", point.index, point.label()),
            source,
        },
    )?;
    if timeseries {
        let dir = out.join("runs").join(format!("{:05}", point.index));
        std::fs::create_dir_all(&dir).map_err(Error::Output)?;
        write_atomic(&dir.join("timeseries.csv"), |w| {
            let keep = mrimp::record::csv_column_filter(file.record_fuzzy_rules);
            result.record.write_csv_where(w, keep)
        })?;
        write_atomic(&dir.join("summary.json"), |w| {
            serde_json::to_writer_pretty(&mut *w, &result.summary)
                .map_err(std::io::Error::other)?;
            w.write_all(b"\n")
        })?;
        write_atomic(&dir.join("scenario.json"), |w| {
            serde_json::to_writer_pretty(&mut *w, file).map_err(std::io::Error::other)?;
            w.write_all(b"\n")
        })?;
    }
    Ok((sweep::row(point, &result.summary), result))
}

/// Rows of the record a scenario asks for (the time grid of its band traces).
fn planned_rows(file: &ScenarioFile) -> usize {
    (file.duration / file.record_period).round() as usize + 1
}

/// `base`, or `base-2`, `base-3`, … if it exists already.
pub fn fresh_directory(base: &Path) -> PathBuf {
    if !base.exists() {
        return base.to_path_buf();
    }
    (2..)
        .map(|k| PathBuf::from(format!("{}-{k}", base.display())))
        .find(|p| !p.exists())
        .unwrap_or_else(|| base.to_path_buf())
}

fn read_text(path: &Path) -> Result<String, Error> {
    std::fs::read_to_string(path)
        .map_err(|e| Error::Usage(format!("{}: cannot read: {e}", path.display())))
}

/// `--merge`: joins the `sweep.csv` of shard directories into `out/sweep.csv`, sorted by run.
fn merge(dirs: &[PathBuf], out: &Path) -> Result<(), Error> {
    let mut header: Option<(PathBuf, String)> = None;
    let mut lines: Vec<(usize, String)> = Vec::new();
    let mut meta: Option<SweepMeta> = None;
    let mut interrupted_any = false;
    for dir in dirs {
        let csv = dir.join("sweep.csv");
        let text = read_text(&csv)?;
        let mut it = text.lines();
        let Some(h) = it.next() else {
            continue; // a shard without runs writes an empty table
        };
        match &header {
            None => header = Some((csv.clone(), h.to_string())),
            Some((first, h0)) if h0 != h => {
                return Err(Error::Usage(format!(
                    "{}: its columns differ from those of {} (not shards of one sweep?)",
                    csv.display(),
                    first.display()
                )))
            }
            _ => {}
        }
        for (k, line) in it.enumerate() {
            if line.is_empty() {
                continue;
            }
            let run: usize = sweep::split_csv_line(line)
                .first()
                .and_then(|c| c.parse().ok())
                .ok_or_else(|| {
                    Error::Usage(format!(
                        "{}: line {}: the first cell is not a run index",
                        csv.display(),
                        k + 2
                    ))
                })?;
            lines.push((run, line.to_string()));
        }
        let m: SweepMeta = serde_json::from_str(&read_text(&dir.join("sweep.json"))?)
            .map_err(|e| Error::Usage(format!("{}: {e}", dir.join("sweep.json").display())))?;
        interrupted_any |= m.interrupted;
        if let Some(first) = &meta {
            if first.scenario != m.scenario || first.total_runs != m.total_runs {
                return Err(Error::Usage(format!(
                    "{}: sweep '{}' of {} runs, but the first directory holds '{}' of {} runs",
                    dir.display(),
                    m.scenario,
                    m.total_runs,
                    first.scenario,
                    first.total_runs
                )));
            }
        } else {
            meta = Some(m);
        }
    }
    let Some(meta) = meta else {
        return Err(Error::Usage("--merge: no directories given".into()));
    };
    lines.sort_by_key(|(run, _)| *run);
    if let Some(w) = lines.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(Error::Usage(format!(
            "--merge: run {} appears twice (the same shard given twice?)",
            w[0].0
        )));
    }
    std::fs::create_dir_all(out).map_err(Error::Output)?;
    write_atomic(&out.join("sweep.csv"), |w| {
        if let Some((_, h)) = &header {
            writeln!(w, "{h}")?;
        }
        for (_, line) in &lines {
            writeln!(w, "{line}")?;
        }
        Ok(())
    })?;
    let finished_col = header.as_ref().and_then(|(_, h)| {
        sweep::split_csv_line(h)
            .iter()
            .position(|c| c == "status.finished")
    });
    let finished = lines
        .iter()
        .filter(|(_, l)| {
            finished_col
                .is_some_and(|c| sweep::split_csv_line(l).get(c).map(String::as_str) == Some("1"))
        })
        .count();
    let merged = SweepMeta {
        scenario: meta.scenario.clone(),
        robot: meta.robot.clone(),
        total_runs: meta.total_runs,
        shard: "merged".into(),
        runs: lines.iter().map(|(r, _)| *r).collect(),
        finished,
        interrupted: interrupted_any,
    };
    write_atomic(&out.join("sweep.json"), |w| {
        serde_json::to_writer_pretty(&mut *w, &merged).map_err(std::io::Error::other)?;
        w.write_all(b"\n")
    })?;
    // Figures: the bands over the traces of every shard that kept them.
    let mut traces: Vec<RunTrace> = Vec::new();
    let mut without_traces = 0usize;
    for dir in dirs {
        let path = dir.join(TRACES_FILE);
        if !path.exists() {
            without_traces += 1;
            continue;
        }
        let shard: Vec<RunTrace> = serde_json::from_str(&read_text(&path)?)
            .map_err(|e| Error::Usage(format!("{}: {e}", path.display())))?;
        traces.extend(shard);
    }
    if !traces.is_empty() {
        traces.sort_by_key(|t| t.index);
        write_atomic(&out.join(TRACES_FILE), |w| {
            serde_json::to_writer(&mut *w, &traces).map_err(std::io::Error::other)
        })?;
        mrimp::plots::write_sweep_envelopes(&traces, out)
            .map_err(|e| Error::Internal(e.to_string()))?;
    }
    if without_traces > 0 {
        eprintln!(
            "mrimp: warning: {without_traces} of {} directories have no {TRACES_FILE} (run with \
             --no-plots?): their runs are not in the merged figures",
            dirs.len()
        );
    }
    let missing = meta.total_runs - lines.len().min(meta.total_runs);
    say!(
        "merged {} runs of {} from {} directories into {}",
        lines.len(),
        meta.total_runs,
        dirs.len(),
        out.join("sweep.csv").display()
    );
    if missing > 0 {
        eprintln!("mrimp: warning: {missing} runs of the sweep are in none of the directories");
    }
    Ok(())
}
