//! `mrimp compare`: the comparison table of several control laws on the same plant.
//!
//! Reference errors are against the *target* impedance x_m (eq. 26) driven by the true contact
//! force, computed by the run loop for every law alike (`Summary::target_error_*`), split into
//! free motion and contact, over t ≥ 1 s; both columns are of the error vector's norm
//! ‖x − x_m‖ over the position axes: RMS = √(mean ‖e‖²) = √Σ rms_i², max = max over time of ‖e‖
//! (so max ≥ RMS always).

use crate::run::Summary;

/// The columns of the table: (name, unit).
pub const COLUMNS: [(&str, &str); 12] = [
    ("controller", ""),
    ("finished", ""),
    ("peak_force", "N"),
    ("final_force", "N"),
    ("rms_error_free", "mm"),
    ("max_error_free", "mm"),
    ("rms_error_contact", "mm"),
    ("max_error_contact", "mm"),
    ("energy_drawn", "J"),
    ("peak_voltage", "V"),
    ("time_at_voltage_limit", "s"),
    ("wall_time", "s"),
];

fn rms_norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

/// The numbers of one row (same order as [`COLUMNS`] after `controller` and `finished`).
pub fn figures(s: &Summary) -> [f64; 10] {
    [
        s.peak_contact_force_n,
        s.final_contact_force_n,
        1e3 * rms_norm(&s.target_error_rms_free_m),
        1e3 * s.target_error_max_norm_free_m,
        1e3 * rms_norm(&s.target_error_rms_contact_m),
        1e3 * s.target_error_max_norm_contact_m,
        s.motor_energy_drawn_j,
        max_of(&s.max_abs_voltage_v),
        max_of(&s.time_at_voltage_limit_s),
        s.wall_time_s,
    ]
}

/// The table as CSV text (header `name [unit]`), full precision.
pub fn csv(summaries: &[Summary]) -> String {
    let header: Vec<String> = COLUMNS
        .iter()
        .map(|(n, u)| {
            if u.is_empty() {
                n.to_string()
            } else {
                format!("{n} [{u}]")
            }
        })
        .collect();
    let mut text = header.join(",");
    text.push('\n');
    let mut buf = zmij::Buffer::new();
    for s in summaries {
        text.push_str(&s.controller);
        text.push(',');
        text.push_str(if s.status.finished { "1" } else { "0" });
        for x in figures(s) {
            text.push(',');
            if x.is_finite() {
                text.push_str(buf.format(x));
            } else {
                text.push_str(&format!("{x}"));
            }
        }
        text.push('\n');
    }
    text
}

/// The table for the terminal, aligned, 2–3 significant decimals.
pub fn pretty(summaries: &[Summary]) -> String {
    let head: Vec<String> = COLUMNS
        .iter()
        .map(|(n, u)| {
            if u.is_empty() {
                n.to_string()
            } else {
                format!("{n} ({u})")
            }
        })
        .collect();
    let mut rows = vec![head];
    for s in summaries {
        let mut r = vec![
            s.controller.clone(),
            if s.status.finished { "yes" } else { "STOPPED" }.to_string(),
        ];
        r.extend(figures(s).iter().map(|x| format!("{x:.3}")));
        rows.push(r);
    }
    let widths: Vec<usize> = (0..COLUMNS.len())
        .map(|c| rows.iter().map(|r| r[c].chars().count()).max().unwrap_or(0))
        .collect();
    let mut text = String::new();
    for r in &rows {
        let cells: Vec<String> = r
            .iter()
            .zip(&widths)
            .enumerate()
            .map(|(c, (cell, w))| {
                if c == 0 {
                    format!("{cell:<w$}")
                } else {
                    format!("{cell:>w$}")
                }
            })
            .collect();
        text.push_str(cells.join("  ").trim_end());
        text.push('\n');
    }
    text
}
