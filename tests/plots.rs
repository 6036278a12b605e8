//! The figures of a (shortened) wall run and of a two-run stiffness sweep: every file is
//! written, is a PNG and is not trivially small.
//!
//! Set `MRIMP_PLOTS_KEEP=dir` to write the figures into `dir` (kept) instead of a temporary
//! directory, e.g. to look at them.

use std::path::{Path, PathBuf};

use mrimp::run::{execute, RunResult};
use mrimp::scenario::{self, ScenarioFile, ShapeFile};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The wall scenario, cut to `duration` seconds (contact happens at ≈ 2.8 s).
fn wall(duration: f64) -> ScenarioFile {
    let mut f = scenario::load(&root().join("scenarios/wall.yaml")).expect("wall.yaml loads");
    f.duration = duration;
    f
}

fn with_stiffness(mut f: ScenarioFile, k: f64) -> ScenarioFile {
    for shape in &mut f.environment {
        if let ShapeFile::HalfSpace { stiffness, .. } = shape {
            *stiffness = k;
        }
    }
    f
}

fn run(f: &ScenarioFile) -> RunResult {
    let robot = mrimp_urdf::load_robot(
        &root().join("robots/two_link.urdf"),
        None,
        mrimp_urdf::DriveRequirement::Required,
    )
    .expect("two_link.urdf loads");
    let r = execute(f, &robot.model, |_| {}).expect("the run starts");
    assert!(r.summary.status.finished, "{:?}", r.summary.status);
    r
}

/// A fresh empty directory (under `MRIMP_PLOTS_KEEP` when set, else under the target dir's tmp).
fn fresh_dir(name: &str) -> PathBuf {
    let base = match std::env::var_os("MRIMP_PLOTS_KEEP") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_TARGET_TMPDIR")),
    };
    let dir = base.join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create the figure directory");
    dir
}

fn assert_png(path: &Path) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(
        bytes.get(..8),
        Some(&PNG_SIGNATURE[..]),
        "{} is not a PNG",
        path.display()
    );
    assert!(
        bytes.len() > 10_000,
        "{} has only {} bytes",
        path.display(),
        bytes.len()
    );
}

fn names(paths: &[PathBuf]) -> Vec<String> {
    paths
        .iter()
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect()
}

#[test]
fn every_figure_of_a_wall_run_is_written() {
    let f = wall(3.5);
    let r = run(&f);
    assert!(
        r.summary.contact_onset_s.is_some(),
        "the shortened run reaches the wall"
    );
    let dir = fresh_dir("run-figures");
    let written = mrimp::plots::write_run_figures(&r, &f, &dir).expect("figures are written");
    let expected = [
        "trajectory.png",
        "contact_force.png",
        "voltages.png",
        "reference_errors.png",
        "reference_model.png",
        "fuzzy_parameters.png",
        "eta.png",
        "parameters.png",
        "currents.png",
    ];
    assert_eq!(names(&written), expected);
    for name in expected {
        let path = dir.join(name);
        assert!(written.contains(&path), "{name} is returned");
        assert_png(&path);
    }
    // No temporary files left behind.
    let entries = std::fs::read_dir(&dir)
        .expect("read the figure directory")
        .count();
    assert_eq!(entries, expected.len());
    if std::env::var_os("MRIMP_PLOTS_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn missing_signals_skip_their_figures() {
    let f = wall(0.2);
    let mut r = run(&f);
    // Drop the fuzzy and η̂ columns, as for a controller without them.
    let keep: Vec<usize> = (0..r.record.width())
        .filter(|&c| {
            let n = &r.record.columns[c];
            !(n.starts_with("psi_") || n == "eta_hat")
        })
        .collect();
    let width = r.record.width();
    let data: Vec<f64> = r
        .record
        .data
        .chunks(width)
        .flat_map(|row| keep.iter().map(move |&c| row[c]))
        .collect();
    r.record.columns = keep.iter().map(|&c| r.record.columns[c].clone()).collect();
    r.record.units = keep.iter().map(|&c| r.record.units[c].clone()).collect();
    r.record.data = data;
    let dir = fresh_dir("skipped-figures");
    let written = mrimp::plots::write_run_figures(&r, &f, &dir).expect("figures are written");
    let n = names(&written);
    assert!(!n.contains(&"fuzzy_parameters.png".to_string()), "{n:?}");
    assert!(!n.contains(&"eta.png".to_string()), "{n:?}");
    assert!(n.contains(&"voltages.png".to_string()), "{n:?}");
    for p in &written {
        assert_png(p);
    }
    if std::env::var_os("MRIMP_PLOTS_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn sweep_overlays_are_written() {
    let soft = wall(3.5);
    let stiff = with_stiffness(wall(3.5), 1.4e5);
    let soft = with_stiffness(soft, 2.0e4);
    let (a, b) = (run(&soft), run(&stiff));
    let runs = vec![
        ("environment[0].half_space.stiffness=20000".to_string(), &a),
        ("environment[0].half_space.stiffness=140000".to_string(), &b),
    ];
    let dir = fresh_dir("sweep-figures");
    let written =
        mrimp::plots::write_sweep_figures(&runs, &dir).expect("sweep figures are written");
    assert_eq!(
        names(&written),
        ["sweep_contact_force.png", "sweep_position.png"]
    );
    for p in &written {
        assert_png(p);
    }
    if std::env::var_os("MRIMP_PLOTS_KEEP").is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

#[test]
fn an_unwritable_directory_is_an_error_naming_the_file() {
    let f = wall(0.05);
    let r = run(&f);
    let dir = root().join("target/does-not-exist/figures");
    let e = mrimp::plots::write_run_figures(&r, &f, &dir)
        .err()
        .map(|e| e.to_string());
    let e = e.unwrap_or_default();
    assert!(
        e.contains("trajectory.png") && e.contains("does not exist"),
        "{e}"
    );
}

/// The paper's full Simulation 1 and the four stiffnesses of Simulation 2 (Figs. 4–13), for
/// looking at: `MRIMP_PLOTS_KEEP=out/figures cargo test --release --test plots -- --ignored`.
#[test]
#[ignore = "full 10 s runs; for looking at the figures"]
fn full_paper_figures() {
    let f = wall(10.0);
    let r = run(&f);
    let dir = fresh_dir("paper-run");
    for p in mrimp::plots::write_run_figures(&r, &f, &dir).expect("figures are written") {
        assert_png(&p);
    }
    let results: Vec<(String, RunResult)> = [2.0e4, 6.0e4, 1.0e5, 1.4e5]
        .into_iter()
        .map(|k| {
            (
                format!("environment[0].half_space.stiffness={k}"),
                run(&with_stiffness(wall(10.0), k)),
            )
        })
        .collect();
    let runs: Vec<(String, &RunResult)> = results.iter().map(|(l, r)| (l.clone(), r)).collect();
    let dir = fresh_dir("paper-sweep");
    for p in mrimp::plots::write_sweep_figures(&runs, &dir).expect("sweep figures are written") {
        assert_png(&p);
    }
}
