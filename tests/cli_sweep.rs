//! `mrimp sweep` end to end: thread-count independence, shards + merge = the whole sweep,
//! the stiffness sweep's physics, errors that name the field.

use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{mrimp, root};

fn temp_dir(tag: &str) -> PathBuf {
    cli::empty_dir("cli-sweep", tag)
}

/// The wall scenario with `replace` applied and `sweep` appended, written into `dir`.
fn scenario(dir: &Path, replace: &[(&str, &str)], extra: &str) -> PathBuf {
    let mut text = std::fs::read_to_string(root().join("scenarios/wall.yaml")).unwrap_or_default();
    for (a, b) in replace {
        assert!(text.contains(a), "{a} not in wall.yaml");
        text = text.replace(a, b);
    }
    text.push_str(extra);
    let path = dir.join("scenario.yaml");
    let _ = std::fs::write(&path, text);
    path
}

const RANDOM: &str = "
sensor_noise: { q: 1.0e-5, qd: 1.0e-3, current: 1.0e-2, force: 0.5, seed: 3 }
sweep:
  grid:
    - parameter: environment.0.half_space.stiffness
      values: [2.0e4, 1.0e5]
  random:
    runs: 2
    seed: 11
    draws:
      - parameter: controller.initial_parameter_scale
        uniform: [0.8, 1.4]
      - parameter: disturbance[0].step.amplitude
        uniform: [0.5, 1.5]
        relative: true
      - parameter: disturbance[1].step.start
        normal: [0.3, 0.05]
";

/// Run indices in a directory's `sweep_traces.json`, each with samples of ‖F_e‖.
fn traces(dir: &Path) -> Vec<u64> {
    let v: serde_json::Value =
        serde_json::from_str(&read(&dir.join("sweep_traces.json"))).unwrap_or_default();
    let runs = v.as_array().cloned().unwrap_or_default();
    for r in &runs {
        let force = r["force"].as_array().map_or(0, Vec::len);
        assert!(force > 100, "{} force samples", force);
    }
    runs.iter().filter_map(|r| r["index"].as_u64()).collect()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let c = header
        .iter()
        .position(|h| *h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines
        .map(|l| {
            l.split(',')
                .nth(c)
                .unwrap_or("")
                .parse()
                .unwrap_or(f64::NAN)
        })
        .collect()
}

#[test]
fn results_do_not_depend_on_threads_or_shards() {
    let dir = temp_dir("threads");
    let s = scenario(&dir, &[("duration: 10.0", "duration: 0.6")], RANDOM);
    let s = s.to_string_lossy().to_string();
    let out = |name: &str| dir.join(name).to_string_lossy().to_string();
    let run = |extra: &[&str]| {
        let mut args = vec!["sweep", "robots/two_link.urdf", &s, "--quiet"];
        args.extend_from_slice(extra);
        let o = mrimp(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&["--threads", "1", "--out", &out("t1")]);
    run(&["--threads", "2", "--out", &out("t2"), "--no-plots"]);
    let one = read(&dir.join("t1/sweep.csv"));
    assert_eq!(one, read(&dir.join("t2/sweep.csv")), "1 vs 2 threads");
    assert_eq!(one.lines().count(), 1 + 4, "{one}");
    // the draws: replicate 0 and 1 differ, each the same at both stiffnesses, within range
    let scale = column(&one, "controller.initial_parameter_scale");
    assert_eq!(scale[0], scale[2]);
    assert_eq!(scale[1], scale[3]);
    assert_ne!(scale[0], scale[1]);
    assert!(scale.iter().all(|x| (0.8..=1.4).contains(x)), "{scale:?}");
    let amp = column(&one, "disturbance[0].step.amplitude");
    assert!(amp.iter().all(|x| (2.0..=6.0).contains(x)), "{amp:?}");
    assert_eq!(column(&one, "status.finished"), vec![1.0; 4]);
    // the estimates start where the draw put them: P̂(0) = scale·P
    let p0 = column(&one, "initial_parameter_estimates[5]");
    assert!(((p0[0] / p0[1]) - scale[0] / scale[1]).abs() < 1e-12);
    assert!(dir.join("t1/sweep_contact_force.png").is_file());
    assert_eq!(traces(&dir.join("t1")), vec![0, 1, 2, 3]);
    // shards 1/3, 2/3, 3/3 merged = the whole sweep; the third without figures or traces
    for k in 1..=3 {
        let shard = format!("{k}/3");
        let target = out(&format!("s{k}"));
        let mut args = vec!["--shard", shard.as_str(), "--out", target.as_str()];
        if k == 3 {
            args.push("--no-plots");
        }
        run(&args);
    }
    let o = mrimp(&[
        "sweep",
        "--merge",
        &out("s1"),
        &out("s2"),
        &out("s3"),
        "--out",
        &out("merged"),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(read(&dir.join("merged/sweep.csv")), one, "merged shards");
    // the merged figures are drawn from the traces of shards 1 (runs 0, 3) and 2 (run 1)
    assert_eq!(traces(&dir.join("merged")), vec![0, 1, 3]);
    assert!(dir.join("merged/sweep_contact_force.png").is_file());
    assert!(dir.join("merged/sweep_position.png").is_file());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("1 of 3 directories have no sweep_traces.json"),
        "{stderr}"
    );
    // the same shard twice is refused
    let o = mrimp(&[
        "sweep",
        "--merge",
        &out("s1"),
        &out("s1"),
        "--out",
        &out("bad"),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("twice"));
}

#[test]
fn the_stiffness_sweep_shows_the_stiffer_wall_pushing_back_harder() {
    // The paper's wall (x_e = 1.29 m) run past the impact: contact at ≈ 2.81 s, peaks by 2.9 s.
    let dir = temp_dir("stiffness");
    let s = scenario(
        &dir,
        &[("duration: 10.0", "duration: 3.5")],
        "sweep:\n  parameter: environment[0].half_space.stiffness\n  values: [2.0e4, 1.4e5]\n",
    );
    let out = dir.join("out");
    let o = mrimp(&[
        "sweep",
        "robots/two_link.urdf",
        &s.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
        "--quiet",
        "--timeseries",
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = read(&out.join("sweep.csv"));
    assert_eq!(column(&csv, "status.finished"), vec![1.0, 1.0]);
    // Onset is geometry: the same approach reaches the same wall at the same time.
    let onset = column(&csv, "contact_onset_s");
    assert!(
        (2.7..2.9).contains(&onset[0]) && (onset[0] - onset[1]).abs() < 1e-3,
        "{onset:?}"
    );
    // Fig. 12: against the stiffer wall the impact peak is higher and comes sooner. (Its size
    // has no closed form here: the voltage limit and the controller shape the impact; the
    // analytic steady state is checked in tests/wall.rs.)
    let peak = column(&csv, "peak_contact_force_n");
    let peak_time = column(&csv, "peak_contact_time_s");
    assert!(peak[1] > peak[0], "peaks {peak:?}");
    assert!(
        peak_time[1] - onset[1] < peak_time[0] - onset[0],
        "onset {onset:?}, peak times {peak_time:?}"
    );
    // per-run time series were kept
    assert!(out.join("runs/00001/timeseries.csv").is_file());
    assert!(out.join("runs/00000/summary.json").is_file());
}

#[test]
fn a_bad_path_is_an_input_error_naming_it() {
    let dir = temp_dir("bad");
    let s = scenario(
        &dir,
        &[("duration: 10.0", "duration: 0.2")],
        "sweep:\n  grid:\n    - parameter: environment[0].half_space.stifness\n      values: [1.0]\n",
    );
    let o = mrimp(&[
        "sweep",
        "robots/two_link.urdf",
        &s.to_string_lossy(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("stifness") && err.contains("sweep.parameter"),
        "{err}"
    );
    // mrimp run refuses a grid sweep instead of silently running nothing
    let run_out = dir.join("run");
    let o = mrimp(&[
        "run",
        "robots/two_link.urdf",
        &s.to_string_lossy(),
        "--quiet",
        "--out",
        &run_out.to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let o = mrimp(&[
        "sweep",
        "robots/two_link.urdf",
        "scenarios/wall.yaml",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(3));
    assert!(String::from_utf8_lossy(&o.stderr).contains("sweep"));
}

#[test]
fn monte_carlo_draws_every_entry_of_p_hat_0_on_its_own() {
    // Appendix A's P of the wall scenario, in the generator's order (docs/reproduction.md).
    const P: [f64; 6] = [0.061538, 0.430769, 1.815385, 0.369231, 1.661538, 13.307692];
    let dir = temp_dir("p0");
    let s = scenario(
        &dir,
        &[
            ("duration: 10.0", "duration: 0.05"),
            (
                "initial_parameter_scale: 1.1",
                "initial_parameter_scale: 1.1\n  initial_parameter_scales: [1, 1, 1, 1, 1, 1]",
            ),
        ],
        "sweep:\n  random:\n    runs: 3\n    seed: 4\n    draws:\n      - parameter: controller.initial_parameter_scales\n        uniform: [0.7, 1.5]\n",
    );
    let out = dir.join("out");
    let o = mrimp(&[
        "sweep",
        "robots/two_link.urdf",
        &s.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
        "--quiet",
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = read(&out.join("sweep.csv"));
    for (k, p) in P.iter().enumerate() {
        let drawn = column(&csv, &format!("controller.initial_parameter_scales[{k}]"));
        let p0 = column(&csv, &format!("initial_parameter_estimates[{k}]"));
        assert_eq!(drawn.len(), 3);
        for r in 0..3 {
            assert!((0.7..=1.5).contains(&drawn[r]), "{drawn:?}");
            // P̂_k(0) = s_k·P_k: against the paper's P (given to 6 decimals) …
            assert!(
                (p0[r] / (drawn[r] * p) - 1.0).abs() < 1e-5,
                "P̂_{k}(0) = {} for s = {} and P = {p}",
                p0[r],
                drawn[r]
            );
            // … and exactly between runs
            let ratio = (p0[r] / p0[0]) / (drawn[r] / drawn[0]);
            assert!((ratio - 1.0).abs() < 1e-12, "{ratio}");
        }
    }
    // the entries are independent draws
    let row0: Vec<f64> = (0..6)
        .map(|k| column(&csv, &format!("controller.initial_parameter_scales[{k}]"))[0])
        .collect();
    assert!(row0.windows(2).all(|w| w[0] != w[1]), "{row0:?}");
    // a list of the wrong length names the field and the adapted parameters
    let bad = scenario(
        &dir,
        &[(
            "initial_parameter_scale: 1.1",
            "initial_parameter_scale: 1.1\n  initial_parameter_scales: [1, 1]",
        )],
        "",
    );
    let o = mrimp(&[
        "run",
        "robots/two_link.urdf",
        &bad.to_string_lossy(),
        "--out",
        &dir.join("bad").to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("controller.initial_parameter_scales")
            && err.contains("has 2 entries, but 6 parameters are adapted"),
        "{err}"
    );
}
