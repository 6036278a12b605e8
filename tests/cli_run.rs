//! `mrimp run` end to end through the real binary: outputs, exit codes, failures.

use std::path::{Path, PathBuf};
use std::process::Command;

#[path = "support/cli.rs"]
mod cli;
use cli::{mrimp, root, summary};

fn temp_dir(tag: &str) -> PathBuf {
    cli::absent_dir("cli-run", tag)
}

/// `mrimp run URDF SCENARIO --out OUT --no-plots`, which must stop early (exit 4): its stderr.
fn run_that_stops(urdf: &str, scenario: &Path, out: &Path) -> String {
    let o = mrimp(&[
        "run",
        urdf,
        &scenario.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
        "--no-plots",
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(4), "{stderr}");
    stderr
}

/// The wall scenario, shortened so the test stays quick, written next to the temp output.
fn short_wall(dir: &Path, duration: f64, replace: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(root().join("scenarios/wall.yaml")).unwrap_or_default();
    text = text.replace("duration: 10.0", &format!("duration: {duration}"));
    for (a, b) in replace {
        assert!(text.contains(a), "{a} not in wall.yaml");
        text = text.replace(a, b);
    }
    let _ = std::fs::create_dir_all(dir);
    let path = dir.join("scenario.yaml");
    let _ = std::fs::write(&path, text);
    path
}

#[test]
fn run_writes_the_time_series_the_summary_and_the_figures() {
    let dir = temp_dir("ok");
    let scenario = short_wall(&dir, 3.5, &[]);
    let out = dir.join("out");
    let o = mrimp(&[
        "run",
        "robots/two_link.urdf",
        &scenario.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("contact onset") && stdout.contains("peak contact force"),
        "{stdout}"
    );
    let s = summary(&out);
    assert_eq!(s["status"]["finished"], true);
    assert_eq!(s["joints"], serde_json::json!(["shoulder", "elbow"]));
    let onset = s["contact_onset_s"].as_f64().unwrap_or(0.0);
    assert!((2.7..3.0).contains(&onset), "onset {onset}");
    for key in [
        "peak_contact_force_n",
        "peak_contact_time_s",
        "final_contact_force_n",
        "reference_error_max_abs_m",
        "final_xd_minus_xm_m",
        "max_abs_voltage_v",
        "sim_time_s",
        "steps",
        "wall_time_s",
    ] {
        assert!(!s[key].is_null(), "summary lacks {key}");
    }
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap_or_default();
    let header = csv.lines().next().unwrap_or_default();
    for col in [
        "t [s]",
        "q[0] [rad]",
        "current[1] [A]",
        "v_cmd[0] [V]",
        "v[0] [V]",
        "x_m[0] [m]",
        "e[1] [m]",
        "F_e_x [N]",
        "mu_hat[0] [V]",
        "eta_hat",
        "psi_norm[1] [V]",
        "P_hat[5]",
    ] {
        assert!(header.contains(col), "header lacks {col}: {header}");
    }
    // one row per millisecond, t = 0 … 3.499
    assert_eq!(csv.lines().count(), 1 + 3500);
    for fig in [
        "trajectory",
        "contact_force",
        "voltages",
        "reference_errors",
        "reference_model",
        "fuzzy_parameters",
        "eta",
        "parameters",
    ] {
        let png = out.join("figures").join(format!("{fig}.png"));
        assert!(png.exists(), "{} missing", png.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Every ψ̂_i,l goes to timeseries.csv only with `record_fuzzy_rules: true`; the columns both
/// files share hold the same text, and the rule columns' squares add up to ‖ψ̂_i‖².
#[test]
fn fuzzy_rule_columns_are_written_on_request() {
    let dir = temp_dir("rules");
    let csv_of = |name: &str, extra: &[(&str, &str)]| {
        let scenario = short_wall(&dir.join(name), 1.0, extra);
        let out = dir.join(name).join("out");
        let o = mrimp(&[
            "run",
            "robots/two_link.urdf",
            &scenario.to_string_lossy(),
            "--out",
            &out.to_string_lossy(),
            "--no-plots",
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("timeseries.csv")).unwrap_or_default()
    };
    let lean = csv_of("lean", &[]);
    let full = csv_of(
        "full",
        &[(
            "record_period: 1.0e-3",
            "record_period: 1.0e-3\nrecord_fuzzy_rules: true",
        )],
    );
    let split = |text: &str| -> Vec<Vec<String>> {
        text.lines()
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let (lean, full) = (split(&lean), split(&full));
    assert_eq!(lean.len(), full.len());
    assert!(
        !lean[0].iter().any(|c| c.starts_with("psi_0[")),
        "{:?}",
        lean[0]
    );
    let rules: Vec<usize> = (0..full[0].len())
        .filter(|&c| full[0][c].starts_with("psi_1["))
        .collect();
    assert_eq!(rules.len(), 27, "{:?}", full[0]);
    assert_eq!(full[0].len(), lean[0].len() + 54);
    let norm = full[0]
        .iter()
        .position(|c| c == "psi_norm[1] [V]")
        .unwrap_or_else(|| panic!("no psi_norm[1]"));
    for (a, b) in lean.iter().zip(&full) {
        let shared: Vec<&String> = b
            .iter()
            .zip(&full[0])
            .filter(|(_, name)| !name.starts_with("psi_0[") && !name.starts_with("psi_1["))
            .map(|(v, _)| v)
            .collect();
        assert_eq!(a.iter().collect::<Vec<_>>(), shared);
    }
    let last = &full[full.len() - 1];
    let value = |c: usize| last[c].parse::<f64>().unwrap_or(f64::NAN);
    let squares: f64 = rules.iter().map(|&c| value(c).powi(2)).sum();
    assert!(value(norm) > 0.0, "ψ̂_1 did not move");
    assert!((squares.sqrt() - value(norm)).abs() <= 1e-12 * value(norm));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_that_blows_up_stops_names_the_cause_keeps_the_record_and_exits_4() {
    let dir = temp_dir("diverge");
    // a 5 ms step is beyond RK4's stability limit for the armature circuit (L/R = 0.625 ms)
    let scenario = short_wall(
        &dir,
        1.0,
        &[
            ("control_period: 1.0e-4", "control_period: 5.0e-3"),
            ("record_period: 1.0e-3", "record_period: 5.0e-3"),
            ("epsilon: 1.0e-3", "epsilon: 5.0e-3"),
        ],
    );
    let out = dir.join("out");
    let o = mrimp(&[
        "run",
        "robots/two_link.urdf",
        &scenario.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
        "--no-plots",
    ]);
    assert_eq!(
        o.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("stopped early") && stderr.contains("t = "),
        "{stderr}"
    );
    let s = summary(&out);
    assert_eq!(s["status"]["finished"], false);
    let reason = s["status"]["stopped_because"].as_str().unwrap_or_default();
    assert!(
        reason.contains("current") || reason.contains("NaN"),
        "{reason}"
    );
    // The pre-run check names the cause and the step that would do.
    assert!(
        stderr.contains("likely cause") && stderr.contains("the armature needs a substep h <"),
        "{stderr}"
    );
    assert!(out.join("timeseries.csv").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_scenario_exits_3_naming_the_field() {
    let dir = temp_dir("bad");
    let scenario = short_wall(&dir, 1.0, &[("k1: [125.0, 125.0]", "k1: [125.0]")]);
    let o = mrimp(&[
        "run",
        "robots/two_link.urdf",
        &scenario.to_string_lossy(),
        "--out",
        &dir.join("out").to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("controller.k1") && stderr.contains("scenario.yaml"),
        "{stderr}"
    );
    let scenario = short_wall(&dir, 1.0, &[("frame: ee", "frame: hand")]);
    let o = mrimp(&[
        "run",
        "robots/two_link.urdf",
        &scenario.to_string_lossy(),
        "--out",
        &dir.join("out").to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("task.frame") && stderr.contains("hand"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

fn run_ok(args: &[&str]) -> std::process::Output {
    let o = mrimp(args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

/// Names in `dir` that start with '.' (staging leftovers).
fn hidden_entries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.starts_with('.'))
                .collect()
        })
        .unwrap_or_default()
}

#[test]
fn an_existing_output_directory_is_never_replaced_silently() {
    let dir = temp_dir("overwrite");
    let scenario = short_wall(&dir, 0.2, &[]);
    let scenario = scenario.to_string_lossy();
    let out = dir.join("out");
    let out_s = out.to_string_lossy();
    let base = [
        "run",
        "robots/two_link.urdf",
        &scenario,
        "--no-plots",
        "--quiet",
    ];
    run_ok(&[&base[..], &["--out", &out_s]].concat());
    let first = std::fs::read(out.join("timeseries.csv")).unwrap_or_default();
    std::fs::write(out.join("notes.txt"), "mine").unwrap_or_default();
    // Again into the same directory: refused, nothing touched.
    let o = mrimp(&[&base[..], &["--out", &out_s]].concat());
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("--overwrite") && stderr.contains("not empty"),
        "{stderr}"
    );
    assert!(out.join("notes.txt").exists());
    // With --overwrite: replaced whole (the old directory's files are gone).
    run_ok(&[&base[..], &["--out", &out_s, "--overwrite"]].concat());
    assert!(!out.join("notes.txt").exists());
    assert_eq!(
        std::fs::read(out.join("timeseries.csv")).unwrap_or_default(),
        first
    );
    assert_eq!(summary(&out)["status"]["finished"], true);
    assert!(
        hidden_entries(&dir).is_empty(),
        "{:?}",
        hidden_entries(&dir)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn default_output_directories_get_fresh_names() {
    let dir = temp_dir("fresh");
    let scenario = short_wall(&dir, 0.1, &[]);
    let urdf = root().join("robots/two_link.urdf");
    for _ in 0..3 {
        let o = Command::new(env!("CARGO_BIN_EXE_mrimp"))
            .args([
                "run",
                &urdf.to_string_lossy(),
                &scenario.to_string_lossy(),
                "--no-plots",
            ])
            .current_dir(&dir)
            .output();
        let o = o.unwrap_or_else(|e| panic!("{e}"));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    for name in ["wall", "wall-2", "wall-3"] {
        let s = summary(&dir.join("out").join(name));
        assert_eq!(s["status"]["finished"], true, "{name}");
    }
    assert!(hidden_entries(&dir.join("out")).is_empty());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_is_bit_for_bit_deterministic_apart_from_the_wall_time() {
    let dir = temp_dir("determinism");
    let scenario = short_wall(&dir, 0.5, &[]);
    let scenario = scenario.to_string_lossy();
    let mut outputs = Vec::new();
    for k in 0..2 {
        let out = dir.join(format!("out{k}"));
        run_ok(&[
            "run",
            "robots/two_link.urdf",
            &scenario,
            "--no-plots",
            "--quiet",
            "--out",
            &out.to_string_lossy(),
        ]);
        let csv = std::fs::read(out.join("timeseries.csv")).unwrap_or_default();
        let text = std::fs::read_to_string(out.join("summary.json")).unwrap_or_default();
        // wall_time_s is the one field that measures the machine, not the run.
        let without: Vec<&str> = text
            .lines()
            .filter(|l| !l.contains("\"wall_time_s\""))
            .collect();
        assert_eq!(
            text.lines().count(),
            without.len() + 1,
            "wall_time_s on one line"
        );
        outputs.push((csv, without.join("\n")));
    }
    assert!(!outputs[0].0.is_empty());
    assert!(
        outputs[0].0 == outputs[1].0,
        "timeseries.csv differs between two runs"
    );
    assert_eq!(
        outputs[0].1, outputs[1].1,
        "summary.json differs between two runs"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_1e12_wall_with_a_coarse_step_stops_naming_the_contact_stiffness() {
    let dir = temp_dir("stiff");
    let scenario = short_wall(&dir, 3.5, &[("stiffness: 1.0e5", "stiffness: 1.0e12")]);
    let out = dir.join("out");
    let o = mrimp(&[
        "run",
        "robots/two_link.urdf",
        &scenario.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
        "--no-plots",
    ]);
    assert_eq!(
        o.status.code(),
        Some(4),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        stderr.contains("stopped early")
            && stderr.contains("likely cause")
            && stderr.contains("step too coarse for the contact stiffness")
            && stderr.contains("needs a substep h <"),
        "{stderr}"
    );
    // The pre-run check warned before the run started, not only in the final error.
    let warned = stderr.find("mrimp: warning: substep");
    let stopped = stderr.find("stopped early");
    assert!(
        matches!((warned, stopped), (Some(w), Some(s)) if w < s),
        "{stderr}"
    );
    let s = summary(&out);
    assert_eq!(s["status"]["finished"], false);
    let t = s["status"]["last_good_time_s"].as_f64().unwrap_or(0.0);
    assert!((2.5..3.5).contains(&t), "stopped at {t}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_reference_through_a_singularity_without_damping_stops_naming_the_cause() {
    // three_link: the reference pulls the tool along x beyond its reach; with an undamped
    // inverse, q̇_r = J⁻¹ ẋ_r runs away (to ~1e5 rad/s) as J loses rank near t ≈ 0.46 s
    let dir = temp_dir("singular");
    let _ = std::fs::create_dir_all(&dir);
    let mut text =
        std::fs::read_to_string(root().join("scenarios/three_link_free.yaml")).unwrap_or_default();
    for (a, b) in [
        ("duration: 2.00", "duration: 1.00"),
        (
            "{ cosine_blend: { from: 0.7015, to: 0.6215, start: 0.00, duration: 1.50 } }",
            "{ cosine_blend: { from: 0.7015, to: 1.2, start: 0.00, duration: 1.00 } }",
        ),
        (
            "{ cosine_blend: { from: 0.0000, to: 0.1000, start: 0.00, duration: 1.50 } }",
            "{ constant: { value: 0.0 } }",
        ),
        (
            "{ cosine_blend: { from: 0.2218, to: 0.2818, start: 0.00, duration: 1.50 } }",
            "{ constant: { value: 0.2218 } }",
        ),
        ("jacobian_damping: 0.01", "jacobian_damping: 0.0"),
    ] {
        assert!(text.contains(a), "{a} not in three_link_free.yaml");
        text = text.replace(a, b);
    }
    let scenario = dir.join("scenario.yaml");
    let _ = std::fs::write(&scenario, text);
    let out = dir.join("out");
    let stderr = run_that_stops("robots/three_link.urdf", &scenario, &out);
    assert!(
        stderr.contains("stopped early")
            && stderr.contains("controller at t = ")
            && stderr.contains("the reference rate q̇_r of joint 'elbow_pitch'")
            && stderr.contains("near-singular")
            && stderr.contains("likely cause: the arm was driven into a singular configuration")
            && stderr.contains("x_d leaves the workspace"),
        "{stderr}"
    );
    let s = summary(&out);
    assert_eq!(s["status"]["finished"], false);
    let t = s["status"]["last_good_time_s"].as_f64().unwrap_or(0.0);
    assert!((0.3..0.6).contains(&t), "stopped at {t}");
    // the record up to the stop is kept and finite
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap_or_default();
    assert!(csv.lines().count() > 100, "{} lines", csv.lines().count());
    assert!(!csv.contains("NaN"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Link contacts through the binary: the three-link scenario's upper arm is reported in
/// `summary.json` (`link_contacts`) and on the terminal, apart from the tool's F_e.
#[test]
fn link_contacts_are_reported_in_the_summary_and_on_the_terminal() {
    let dir = temp_dir("link-contacts");
    let out = dir.join("out");
    let out_s = out.to_string_lossy();
    let o = run_ok(&[
        "run",
        "robots/three_link.urdf",
        "scenarios/three_link_link_contact.yaml",
        "--no-plots",
        "--out",
        &out_s,
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let line = stdout
        .lines()
        .find(|l| l.contains("link contact"))
        .unwrap_or_else(|| panic!("no link contact line in\n{stdout}"));
    assert!(
        line.contains("upper_arm") && line.contains("not in F_e"),
        "{line}"
    );
    let s = summary(&out);
    let links = s["link_contacts"].as_array().cloned().unwrap_or_default();
    let upper = links
        .iter()
        .find(|l| l["link"] == "upper_arm")
        .unwrap_or_else(|| panic!("no upper_arm in {links:?}"));
    let peak = upper["peak_normal_force_n"].as_f64().unwrap_or(0.0);
    let first = upper["first_contact_s"].as_f64().unwrap_or(-1.0);
    assert!(peak > 1.0 && (0.0..2.0).contains(&first), "{upper}");
    // the time series has the link's normal force: zero before the first contact, and (the
    // force rising slowly to the end) its recorded maximum within 0.1 % of the per-tick peak
    let csv = std::fs::read_to_string(out.join("timeseries.csv")).unwrap_or_default();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| header.iter().position(|h| h.starts_with(name));
    let (Some(ct), Some(cf)) = (col("t "), col("F_link[upper_arm] ")) else {
        panic!("no t or F_link[upper_arm] column in {header:?}");
    };
    let rows: Vec<(f64, f64)> = lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            let v = |c: usize| {
                cells
                    .get(c)
                    .and_then(|x| x.parse().ok())
                    .unwrap_or(f64::NAN)
            };
            (v(ct), v(cf))
        })
        .collect();
    assert!(rows.iter().all(|(t, f)| *t >= first || *f == 0.0));
    let recorded = rows.iter().map(|r| r.1).fold(0.0, f64::max);
    assert!(
        recorded <= peak + 1e-9 && recorded > 0.999 * peak,
        "recorded max {recorded} N vs peak {peak} N"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn absurd_adaptation_gains_stop_the_run_naming_time_quantity_and_cause() {
    // Γ = 1e6 (the paper: 0.01 and 0.1): P̂ races, the arm flails 1.3 m off the reference into
    // the stretched (singular) configuration, and q̇_r runs away there at t ≈ 0.47 s
    let dir = temp_dir("gains");
    let scenario = short_wall(
        &dir,
        2.0,
        &[(
            "gamma: [0.01, 0.01, 0.01, 0.01, 0.01, 0.1]",
            "gamma: [1.0e6, 1.0e6, 1.0e6, 1.0e6, 1.0e6, 1.0e6]",
        )],
    );
    let out = dir.join("out");
    let stderr = run_that_stops("robots/two_link.urdf", &scenario, &out);
    assert!(
        stderr.contains("stopped early")
            && stderr.contains("controller at t = ")
            && stderr.contains("the reference rate q̇_r of joint")
            && stderr.contains("by an unstable loop"),
        "{stderr}"
    );
    // the reported distance from the reference model says which cause it is: over 1 m here
    let e = stderr
        .split("max|x − x_m| = ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|v| v.trim_end_matches(';').parse::<f64>().ok())
        .unwrap_or(f64::NAN);
    assert!(e > 1.0, "max|x − x_m| = {e} in {stderr}");
    let s = summary(&out);
    assert_eq!(s["status"]["finished"], false);
    let t = s["status"]["last_good_time_s"].as_f64().unwrap_or(0.0);
    assert!((0.2..1.0).contains(&t), "stopped at {t}");
    assert!(out.join("timeseries.csv").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

/// `mrimp run … | head -1`: the reader goes away before the summary is printed. The run still
/// finishes, moves its results into place and exits 0 (printing to a closed pipe used to panic
/// and leave the results in the staging directory).
#[test]
fn a_closed_stdout_does_not_lose_the_results() {
    let dir = temp_dir("pipe");
    let scenario = short_wall(&dir, 0.2, &[]);
    let out = dir.join("out");
    let mut child = Command::new(env!("CARGO_BIN_EXE_mrimp"))
        .args([
            "run",
            "robots/two_link.urdf",
            &scenario.to_string_lossy(),
            "--out",
            &out.to_string_lossy(),
            "--no-plots",
        ])
        .current_dir(root())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start mrimp: {e}"));
    drop(child.stdout.take());
    let o = child
        .wait_with_output()
        .unwrap_or_else(|e| panic!("mrimp did not finish: {e}"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(summary(&out)["status"]["finished"], true);
    let _ = std::fs::remove_dir_all(&dir);
}
