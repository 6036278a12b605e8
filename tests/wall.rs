//! The paper's wall task end to end: numerical convergence of the headline figures, and the
//! long robust run against the reference model's analytic steady state.

use std::path::Path;

use mrimp::run::{execute, RunResult};
use mrimp::scenario::{self, ScenarioFile};

fn robot() -> mrimp_dynamics::Model {
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/two_link.urdf");
    match mrimp_urdf::load_robot(&urdf, None, mrimp_urdf::DriveRequirement::Required) {
        Ok(r) => r.model,
        Err(e) => panic!("{e}"),
    }
}

fn scenario(name: &str) -> ScenarioFile {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios")
        .join(name);
    match scenario::load(&path) {
        Ok(f) => f,
        Err(e) => panic!("{e}"),
    }
}

fn run(f: &ScenarioFile) -> RunResult {
    match execute(f, &robot(), |_| {}) {
        Ok(r) => {
            assert!(r.summary.status.finished, "{:?}", r.summary.status);
            r
        }
        Err(e) => panic!("{e}"),
    }
}

/// Reference model in steady contact with a wall of stiffness K_e at x_e, x ≈ x_m:
/// K_R (x_d − x_m) = F_e = K_e (x_m − x_e)  ⇒  F_e = K_R K_e (x_d − x_e) / (K_R + K_e).
fn analytic_force(k_r: f64, k_e: f64, x_d: f64, x_e: f64) -> f64 {
    k_r * k_e * (x_d - x_e) / (k_r + k_e)
}

#[test]
fn halving_the_step_changes_the_headline_figures_by_less_than_half_a_percent() {
    let coarse_file = scenario("wall.yaml");
    let mut fine_file = coarse_file.clone();
    fine_file.control_period /= 2.0; // the plant step halves with it (substeps per tick fixed)
    let (coarse, fine) = (run(&coarse_file), run(&fine_file));
    let (a, b) = (&coarse.summary, &fine.summary);
    let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
    let onset = |s: &mrimp::run::Summary| s.contact_onset_s.unwrap_or(f64::NAN);
    let figures = [
        ("contact onset", onset(a), onset(b)),
        ("peak force", a.peak_contact_force_n, b.peak_contact_force_n),
        (
            "final force",
            a.final_contact_force_n,
            b.final_contact_force_n,
        ),
        (
            "max |e_x|",
            a.reference_error_max_abs_m[0],
            b.reference_error_max_abs_m[0],
        ),
        (
            "max |e_y|",
            a.reference_error_max_abs_m[1],
            b.reference_error_max_abs_m[1],
        ),
        (
            "x_d − x_m",
            a.final_xd_minus_xm_m[0],
            b.final_xd_minus_xm_m[0],
        ),
    ];
    for (name, x, y) in figures {
        assert!(rel(x, y) < 0.005, "{name}: {x} at T vs {y} at T/2");
    }
}

#[test]
fn robust_variant_holds_the_analytic_contact_force_for_a_minute() {
    let f = scenario("wall_robust.yaml");
    assert!(f.duration >= 60.0);
    let r = run(&f);
    let target = analytic_force(500.0, 1.0e5, 1.3, 1.29);
    let t = r.record.column("t").unwrap_or_default();
    let fx = r.record.column("F_e_x").unwrap_or_default();
    let contact = r.record.column("in_contact").unwrap_or_default();
    let mut checked = 0;
    for k in 0..t.len() {
        if t[k] >= 10.0 {
            assert!(contact[k] > 0.5, "contact lost at t = {}", t[k]);
            let err = (fx[k] - target).abs() / target;
            assert!(
                err < 0.10,
                "t = {}: F_e = {} N, analytic {target} N",
                t[k],
                fx[k]
            );
            checked += 1;
        }
    }
    assert!(checked > 50_000 - 10, "{checked} samples checked");
    // every estimate bounded: P̂ within its projection box, ψ̂ and η̂ finite and moderate
    let s = &r.summary;
    for (p, p0) in s
        .final_parameter_estimates
        .iter()
        .zip(&s.initial_parameter_estimates)
    {
        assert!(
            *p >= 0.5 * p0 - 1e-12 && *p <= 2.0 * p0 + 1e-12,
            "P̂ = {p} left [0.5, 2]·{p0}"
        );
    }
    assert!(
        s.final_eta_hat.is_finite() && s.final_eta_hat < 10.0,
        "η̂ = {}",
        s.final_eta_hat
    );
    for name in r.record.vector_columns("psi_norm") {
        let psi = r.record.column(&name).unwrap_or_default();
        let max = psi.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(max.is_finite() && max < 50.0, "{name} reached {max}");
    }
}

/// A run recording without the fuzzy rule parameters ψ̂_i,l (`Recording { fuzzy_rules: false
/// }`, as `mrimp run --no-plots` does) holds every other column with the same values to the
/// bit, and none of the 27 n rule columns; the same run with them holds them all.
#[test]
fn recording_without_fuzzy_rules_drops_only_their_columns() {
    use mrimp::record::is_fuzzy_rule_column;
    use mrimp::run::{execute_observed, Recording};
    let mut f = scenario("wall.yaml");
    f.duration = 0.05;
    let robot = robot();
    let with = |fuzzy_rules: bool| match execute_observed(
        &f,
        &robot,
        &[],
        Recording { fuzzy_rules },
        |_| {},
        |_| {},
    ) {
        Ok(r) => r.record,
        Err(e) => panic!("{e}"),
    };
    let (all, lean) = (with(true), with(false));
    let rules = all
        .columns
        .iter()
        .filter(|c| is_fuzzy_rule_column(c))
        .count();
    assert_eq!(rules, 2 * 27);
    assert_eq!(lean.width(), all.width() - rules);
    assert!(!lean.columns.iter().any(|c| is_fuzzy_rule_column(c)));
    assert_eq!(lean.rows(), all.rows());
    assert!(lean.rows() > 40);
    for (c, name) in lean.columns.iter().enumerate() {
        assert_eq!(
            lean.units[c],
            all.units[all.column_index(name).unwrap_or(usize::MAX)]
        );
        let (a, b) = (lean.column(name), all.column(name));
        let bits =
            |v: Option<Vec<f64>>| v.map(|v| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>());
        assert_eq!(bits(a), bits(b), "{name}");
    }
}
