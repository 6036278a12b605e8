//! `mrimp compare` end to end and the baselines' physics: with the exact model and no
//! disturbance, the PD with gravity compensation holds the arm still, and the Slotine-Li law
//! tracks the target impedance; the table has every controller and column.

use std::path::{Path, PathBuf};

#[path = "support/cli.rs"]
mod cli;
use cli::{mrimp, root};

fn temp_dir(tag: &str) -> PathBuf {
    cli::empty_dir("compare", tag)
}

fn scenario(dir: &Path, replace: &[(&str, &str)]) -> PathBuf {
    let mut text = std::fs::read_to_string(root().join("scenarios/wall.yaml")).unwrap_or_default();
    for (a, b) in replace {
        assert!(text.contains(a), "{a} not in wall.yaml");
        text = text.replace(a, b);
    }
    let path = dir.join("scenario.yaml");
    let _ = std::fs::write(&path, text);
    path
}

/// compare.json: the summaries, one per controller, in the order asked.
fn summaries(out: &Path) -> Vec<serde_json::Value> {
    let text = std::fs::read_to_string(out.join("compare.json")).unwrap_or_default();
    serde_json::from_str(&text).unwrap_or_default()
}

fn max_of(v: &serde_json::Value) -> f64 {
    v.as_array()
        .map(|a| a.iter().filter_map(|x| x.as_f64()).fold(0.0, f64::max))
        .unwrap_or(f64::NAN)
}

const EXACT: [(&str, &str); 3] = [
    (
        "initial_parameter_scale: 1.1",
        "initial_parameter_scale: 1.0",
    ),
    (
        "- step: { amplitude: 4.0, start: 1.5 }\n  - step: { amplitude: 4.0, start: 1.5 }",
        "- none\n  - none",
    ),
    ("duration: 10.0", "duration: 1.5"),
];

#[test]
fn pd_with_gravity_compensation_holds_the_arm_still() {
    // x_d = x(0): with the exact G(q) and a current loop without steady-state error the arm
    // must not move beyond the few µm it sags while the currents rise (≈ 2T ≈ 0.2 ms).
    let dir = temp_dir("hold");
    let mut replace = EXACT.to_vec();
    replace.push((
        "- cosine_blend: { from: 0.0, to: 1.3, start: 0.0, duration: 3.0 }\n  - constant: { value: 1.3 }",
        "- constant: { value: -0.059 }\n  - constant: { value: 1.259 }",
    ));
    let s = scenario(&dir, &replace);
    let out = dir.join("out");
    let o = mrimp(&[
        "compare",
        "robots/two_link.urdf",
        &s.to_string_lossy(),
        "--controllers",
        "pd_gravity,slotine_li",
        "--out",
        &out.to_string_lossy(),
        "--quiet",
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summaries(&out);
    assert_eq!(s.len(), 2);
    for run in &s {
        let name = run["controller"].as_str().unwrap_or("");
        assert_eq!(run["status"]["finished"], true, "{name}");
        let e = max_of(&run["target_error_max_free_m"]);
        assert!(e < 1e-5, "{name}: max |x − x_d| = {e} m while holding");
    }
}

#[test]
fn every_controller_runs_and_the_table_has_every_column() {
    let dir = temp_dir("all");
    let s = scenario(&dir, &EXACT);
    let out = dir.join("out");
    let o = mrimp(&[
        "compare",
        "robots/two_link.urdf",
        &s.to_string_lossy(),
        "--out",
        &out.to_string_lossy(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let csv = std::fs::read_to_string(out.join("compare.csv")).unwrap_or_default();
    let header = csv.lines().next().unwrap_or("");
    for col in [
        "peak_force [N]",
        "final_force [N]",
        "rms_error_free [mm]",
        "max_error_free [mm]",
        "rms_error_contact [mm]",
        "max_error_contact [mm]",
        "energy_drawn [J]",
        "peak_voltage [V]",
        "time_at_voltage_limit [s]",
    ] {
        assert!(header.contains(col), "{col} not in {header}");
    }
    let s = summaries(&out);
    let names: Vec<&str> = s.iter().filter_map(|r| r["controller"].as_str()).collect();
    assert_eq!(
        names,
        [
            "paper",
            "paper_no_fuzzy",
            "voltage_no_adaptation",
            "slotine_li",
            "pd_gravity"
        ]
    );
    for name in &names {
        assert!(stdout.contains(name), "{name} not printed");
    }
    for run in &s {
        let name = run["controller"].as_str().unwrap_or("");
        assert_eq!(run["status"]["finished"], true, "{name}");
        // the motors lift the arm: energy is drawn, bounded by u_max·I_max·T·n
        let energy = run["motor_energy_drawn_j"].as_f64().unwrap_or(f64::NAN);
        assert!(energy > 0.0 && energy.is_finite(), "{name}: {energy} J");
        assert!(max_of(&run["max_abs_voltage_v"]) <= 40.0 + 1e-9, "{name}");
    }
    // The run loop's target model and the paper law's own reference model are two
    // implementations of eq. (26) fed the same F_e (no noise): the same error to rounding.
    for run in &s[..3] {
        let a = max_of(&run["target_error_max_free_m"]);
        let b = max_of(&run["reference_error_max_abs_m"]);
        assert!((a - b).abs() <= 1e-9 * b.max(1e-3), "{a} vs {b}");
    }
    // The max and RMS columns are of the same quantity ‖x − x_m‖: per tick it lies between
    // the largest axis and the norm of the axes' maxima, and its max bounds its RMS.
    for run in &s {
        let name = run["controller"].as_str().unwrap_or("");
        for part in ["free", "contact"] {
            let axes = |key: &str| -> Vec<f64> {
                run[format!("target_error_{key}_{part}_m")]
                    .as_array()
                    .map(|v| v.iter().filter_map(|x| x.as_f64()).collect())
                    .unwrap_or_default()
            };
            let (max_i, rms_i) = (axes("max"), axes("rms"));
            let norm_max = run[format!("target_error_max_norm_{part}_m")]
                .as_f64()
                .unwrap_or(f64::NAN);
            let largest = max_i.iter().copied().fold(0.0, f64::max);
            let hull = max_i.iter().map(|x| x * x).sum::<f64>().sqrt();
            let rms = rms_i.iter().map(|x| x * x).sum::<f64>().sqrt();
            let eps = 1e-15;
            assert!(
                largest <= norm_max + eps && norm_max <= hull + eps && rms <= norm_max + eps,
                "{name} {part}: axes max {max_i:?}, ‖e‖ max {norm_max}, RMS {rms}"
            );
        }
    }
    // free motion with the exact model: Slotine-Li tracks the target impedance to < 1 mm
    let sl = &s[3];
    let e = max_of(&sl["target_error_max_free_m"]);
    assert!(e < 1e-3, "slotine_li: max |x − x_m| = {e} m");
    assert!(compare_figures(&out));
    // an unknown controller is a usage error naming it and listing the known ones
    let o = mrimp(&[
        "compare",
        "robots/two_link.urdf",
        &dir.join("scenario.yaml").to_string_lossy(),
        "--controllers",
        "paper,lqr",
        "--out",
        &dir.join("bad").to_string_lossy(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("'lqr'") && err.contains("slotine_li"), "{err}");
}

fn compare_figures(out: &Path) -> bool {
    out.join("compare_contact_force.png").is_file() || out.join("compare_position.png").is_file()
}
