//! PNG figures of a finished run, like the paper's Figs. 4–13 (Section 6).
//!
//! [`write_run_figures`] draws one run (trajectory, contact force, voltages, reference errors,
//! reference model, fuzzy parameters, η̂, P̂, currents); [`write_sweep_figures`] overlays the
//! contact force and the position along the wall normal of several runs (Figs. 12–13);
//! [`write_sweep_envelopes`] draws percentile bands instead when there are too many runs.
//!
//! A figure whose columns are not in the record (e.g. a controller without fuzzy signals) is
//! skipped. Text uses DejaVu Sans embedded in the binary (`assets/fonts/`), so the figures
//! render on a machine without fonts or font libraries.

mod canvas;
mod envelope;
mod text;
mod trajectory;

use std::fmt;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub use envelope::{write_sweep_envelopes, RunTrace, TRACE_SAMPLES};

use ab_glyph::FontRef;
use canvas::{palette, Figure, Line, Marker, Panel, Shape, Stroke, GREY, LIMIT_RED};
use plotters::prelude::RGBColor;

use crate::record::Record;
use crate::run::{RunResult, Summary};
use crate::scenario::{ScenarioFile, ShapeFile};

/// A figure that could not be written: the file and the reason.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotError {
    pub file: PathBuf,
    pub message: String,
}

impl fmt::Display for PlotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cannot write figure {}: {}",
            self.file.display(),
            self.message
        )
    }
}

impl std::error::Error for PlotError {}

/// DejaVu Sans (Bitstream Vera license, `assets/fonts/LICENSE-DejaVu.txt`).
static FONT_DATA: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/fonts/DejaVuSans.ttf"
));

/// The embedded font, registered with plotters (once per process) for its own text layout.
fn ensure_font() -> Result<FontRef<'static>, String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    let bad = "the embedded font DejaVuSans.ttf could not be parsed";
    REGISTERED
        .get_or_init(|| {
            plotters::style::register_font(
                canvas::FONT,
                plotters::style::FontStyle::Normal,
                FONT_DATA,
            )
            .map_err(|_| bad.to_string())
        })
        .clone()?;
    FontRef::try_from_slice(FONT_DATA).map_err(|_| bad.to_string())
}

/// Renders `fig` to `dir/name` (via a temporary file renamed into place).
fn write_figure(fig: &Figure, dir: &Path, name: &str) -> Result<PathBuf, PlotError> {
    let path = dir.join(name);
    let fail = |message: String| PlotError {
        file: path.clone(),
        message,
    };
    if !dir.is_dir() {
        return Err(fail(format!(
            "the directory {} does not exist",
            dir.display()
        )));
    }
    let font = ensure_font().map_err(&fail)?;
    let tmp = dir.join(format!(".{name}.partial.png"));
    if let Err(e) = canvas::render(fig, &tmp, font) {
        let _ = std::fs::remove_file(&tmp);
        return Err(fail(e));
    }
    std::fs::rename(&tmp, &path)
        .map_err(|e| fail(format!("cannot move the finished image into place: {e}")))?;
    Ok(path)
}

/// Renders the figures on up to as many threads as the machine has cores, each thread taking
/// the next undrawn figure: they are independent, and drawn one after another they would take
/// longer than the simulation they show. The paths come back in the figures' order.
fn write_all(figures: Vec<(&str, Option<Figure>)>, dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let jobs: Vec<(&str, Figure)> = figures
        .into_iter()
        .filter_map(|(name, fig)| fig.map(|f| (name, f)))
        .collect();
    let threads = std::thread::available_parallelism()
        .map_or(1, |n| n.get())
        .min(jobs.len());
    if threads <= 1 {
        return jobs
            .iter()
            .map(|(name, fig)| write_figure(fig, dir, name))
            .collect();
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let mut done: Vec<(usize, Result<PathBuf, PlotError>)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads)
            .map(|_| {
                scope.spawn(|| {
                    let mut mine = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some((name, fig)) = jobs.get(i) else {
                            return mine;
                        };
                        mine.push((i, write_figure(fig, dir, name)));
                    }
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| {
                w.join()
                    .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
            })
            .collect()
    });
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, result)| result).collect()
}

/// Writes the figures of one run into `dir` (which must exist) and returns their paths:
/// `trajectory.png` (Fig. 4), `contact_force.png` (Fig. 5), `voltages.png` (Fig. 6),
/// `reference_errors.png` (Fig. 7), `reference_model.png` (Fig. 8), `fuzzy_parameters.png`
/// (Fig. 9), `eta.png` (Fig. 10), `parameters.png` (Fig. 11) and `currents.png`. A figure whose
/// signals were not recorded is skipped.
pub fn write_run_figures(
    result: &RunResult,
    scenario: &ScenarioFile,
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let run = Run::new(result);
    let figures = match &run {
        None => Vec::new(),
        Some(run) => vec![
            ("trajectory.png", trajectory::figure(run, scenario)),
            ("contact_force.png", contact_force(run)),
            ("voltages.png", voltages(run)),
            ("reference_errors.png", reference_errors(run)),
            ("reference_model.png", reference_model(run, scenario)),
            ("fuzzy_parameters.png", fuzzy_parameters(run)),
            ("eta.png", eta(run)),
            ("parameters.png", parameters(run, scenario)),
            ("currents.png", currents(run)),
        ],
    };
    write_all(figures, dir)
}

/// Writes the overlays of several runs (label, result) into `dir`: `sweep_contact_force.png`
/// (Fig. 12) and `sweep_position.png` (Fig. 13: the first task coordinate and x_m of every run).
pub fn write_sweep_figures(
    runs: &[(String, &RunResult)],
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let labels = short_labels(runs.iter().map(|(l, _)| l.as_str()).collect());
    let loaded: Vec<(String, Run<'_>)> = runs
        .iter()
        .zip(labels)
        .filter_map(|((_, r), l)| Run::new(r).map(|run| (l, run)))
        .collect();
    // Figs. 12–13 are a stiffness sweep; other sweeps get a neutral title.
    let stiffness = runs.iter().all(|(l, _)| {
        l.split_once('=')
            .is_some_and(|(p, _)| p.trim().ends_with("stiffness"))
    });
    let what = if stiffness && runs.len() > 1 {
        "for environments of different stiffness"
    } else {
        "of every run"
    };
    let figures = vec![
        (
            "sweep_contact_force.png",
            sweep_contact_force(&loaded, what),
        ),
        ("sweep_position.png", sweep_position(&loaded, what)),
    ];
    write_all(figures, dir)
}

/// Writes the overlays of several controllers on one scenario (label = controller) into
/// `dir`: `compare_contact_force.png` and `compare_position.png`.
pub fn write_compare_figures(
    runs: &[(String, &RunResult)],
    dir: &Path,
) -> Result<Vec<PathBuf>, PlotError> {
    let loaded: Vec<(String, Run<'_>)> = runs
        .iter()
        .filter_map(|(l, r)| Run::new(r).map(|run| (l.clone(), run)))
        .collect();
    let what = "under each controller";
    let figures = vec![
        (
            "compare_contact_force.png",
            sweep_contact_force(&loaded, what),
        ),
        ("compare_position.png", sweep_position(&loaded, what)),
    ];
    write_all(figures, dir)
}

/// A run with its time column.
pub(crate) struct Run<'a> {
    pub result: &'a RunResult,
    pub t: Vec<f64>,
}

impl<'a> Run<'a> {
    fn new(result: &'a RunResult) -> Option<Self> {
        let t = result.record.column("t")?;
        (!t.is_empty()).then_some(Self { result, t })
    }

    fn record(&self) -> &Record {
        &self.result.record
    }

    fn summary(&self) -> &Summary {
        &self.result.summary
    }

    fn col(&self, name: &str) -> Option<Vec<f64>> {
        self.record().column(name)
    }

    /// Columns `prefix[0..n]`, all of them or none.
    fn cols(&self, prefix: &str, n: usize) -> Option<Vec<Vec<f64>>> {
        (0..n)
            .map(|k| self.col(&format!("{prefix}[{k}]")))
            .collect()
    }

    fn joints(&self) -> usize {
        self.summary().joints.len()
    }

    fn axes(&self) -> usize {
        self.summary().task_axes.len()
    }

    fn axis_name(&self, k: usize) -> String {
        self.summary()
            .task_axes
            .get(k)
            .cloned()
            .unwrap_or_else(|| format!("{}", k + 1))
    }

    fn joint_title(&self, i: usize) -> String {
        match self.summary().joints.get(i) {
            Some(name) => format!("joint {} ({name})", i + 1),
            None => format!("joint {}", i + 1),
        }
    }

    /// ‖F_e‖ per row.
    fn force_norm(&self) -> Option<Vec<f64>> {
        let (fx, fy, fz) = (self.col("F_e_x")?, self.col("F_e_y")?, self.col("F_e_z")?);
        Some(
            fx.iter()
                .zip(&fy)
                .zip(&fz)
                .map(|((x, y), z)| (x * x + y * y + z * z).sqrt())
                .collect(),
        )
    }

    fn onset(&self) -> Option<f64> {
        self.summary().contact_onset_s.filter(|t| t.is_finite())
    }

    /// First time the disturbance φ departs from its initial value.
    fn disturbance_onset(&self) -> Option<f64> {
        let phi = self.cols("phi", self.joints())?;
        let first = phi
            .iter()
            .filter_map(|p| {
                let p0 = *p.first()?;
                p.iter().position(|v| (v - p0).abs() > 1e-12)
            })
            .min()?;
        self.t.get(first).copied()
    }

    /// The samples with t ≥ `from`.
    fn after(&self, from: f64, y: &[f64]) -> Vec<(f64, f64)> {
        self.t
            .iter()
            .copied()
            .zip(y.iter().copied())
            .filter(|(t, _)| *t >= from)
            .collect()
    }

    fn t_end(&self) -> f64 {
        self.t
            .iter()
            .copied()
            .filter(|t| t.is_finite())
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// A time panel over the whole run.
    fn panel(&self, y_label: impl Into<String>) -> Panel {
        let mut p = Panel::time(y_label);
        let t0 = self.t.first().copied().unwrap_or(0.0);
        let t1 = self.t_end();
        if t1 > t0 {
            p.x_range = Some((t0, t1));
        }
        p
    }

    /// The panel with the contact-onset mark.
    fn with_onset(&self, p: Panel) -> Panel {
        match self.onset() {
            Some(t) => p.vmark(t, format!("contact onset (t = {t:.2} s)")),
            None => p,
        }
    }
}

fn scaled(v: &[f64], s: f64) -> Vec<f64> {
    v.iter().map(|x| x * s).collect()
}

/// Fig. 5: ‖F_e‖ with the onset and the peak; a second panel zooms on the force after the
/// impact when it is much smaller than the peak.
fn contact_force(run: &Run<'_>) -> Option<Figure> {
    let f = run.force_norm()?;
    let s = run.summary();
    let final_f = f
        .iter()
        .rev()
        .copied()
        .find(|v| v.is_finite())
        .unwrap_or(0.0);
    let label = match run.onset() {
        Some(_) => format!("‖F_e‖ (final {final_f:.1} N)"),
        None => "‖F_e‖ (no contact)".to_string(),
    };
    let mut main = run.with_onset(
        run.panel("‖F_e‖ (N)")
            .line(Line::xy(&run.t, &f, palette(0)).label(label)),
    );
    if let Some(tp) = s
        .peak_contact_time_s
        .filter(|t| t.is_finite() && s.peak_contact_force_n > 0.0)
    {
        main.markers.push(
            Marker::new((tp, s.peak_contact_force_n), palette(3), Shape::Circle).label(format!(
                "peak {:.1} N at t = {tp:.2} s",
                s.peak_contact_force_n
            )),
        );
    }
    let mut panels = vec![main];
    if let Some(tp) = s.peak_contact_time_s.filter(|t| t.is_finite()) {
        let from = tp + 0.3;
        let late = run.after(from, &f);
        let late_max = late.iter().map(|p| p.1).fold(0.0, f64::max);
        if late.len() > 10 && late_max < 0.3 * s.peak_contact_force_n {
            let mut zoom =
                Panel::time("‖F_e‖ (N)").title(format!("after the impact (t ≥ {from:.2} s)"));
            zoom.lines.push(Line::new(late, palette(0)).label("‖F_e‖"));
            panels[0].title = Some("whole run".into());
            panels.push(zoom);
        }
    }
    let title = "Contact force between the end-effector and the environment";
    Some(if panels.len() == 1 {
        Figure::single(title, panels.remove(0))
    } else {
        Figure::grid(title, panels, 1, 380)
    })
}

/// Fig. 6: applied (and, when it differs, commanded) voltage per joint with ±u_max.
fn voltages(run: &Run<'_>) -> Option<Figure> {
    let n = run.joints();
    let v = run.cols("v", n)?;
    let v_cmd = run.cols("v_cmd", n);
    let drives = run.result.model.drives();
    let (t0, t1) = (run.t.first().copied().unwrap_or(0.0), run.t_end());
    let disturbance = run.disturbance_onset();
    let panels: Vec<Panel> = (0..n)
        .map(|i| {
            let mut p = run
                .panel(format!("v_{} (V)", i + 1))
                .title(run.joint_title(i));
            if let Some(c) = v_cmd.as_ref().map(|c| &c[i]) {
                let differs = c.iter().zip(&v[i]).any(|(a, b)| (a - b).abs() > 1e-6);
                if differs {
                    p.lines.push(
                        Line::xy(&run.t, c, palette(1))
                            .stroke(Stroke::Dashed)
                            .label("commanded v_cmd"),
                    );
                }
            }
            p.lines
                .push(Line::xy(&run.t, &v[i], palette(0)).label("applied v"));
            if let Some(u) = drives
                .get(i)
                .map(|d| d.voltage_limit)
                .filter(|u| u.is_finite() && *u > 0.0)
            {
                p.lines.push(
                    Line::horizontal(u, t0, t1, LIMIT_RED)
                        .stroke(Stroke::Dashed)
                        .label(format!("±u_max = ±{u:.0} V")),
                );
                p.lines
                    .push(Line::horizontal(-u, t0, t1, LIMIT_RED).stroke(Stroke::Dashed));
            }
            let mut p = run.with_onset(p);
            if let Some(td) = disturbance {
                p.vmarks.push(canvas::VMark {
                    label: Some(format!("disturbance φ on (t = {td:.2} s)")),
                    x: td,
                    color: RGBColor(148, 103, 189),
                });
            }
            p
        })
        .collect();
    Some(Figure::grid(
        "Control efforts: motor voltages",
        panels,
        1,
        330,
    ))
}

/// Fig. 7: reference errors e = x − x_m (eq. 34) in mm, the whole run and from t = 1 s.
fn reference_errors(run: &Run<'_>) -> Option<Figure> {
    let m = run.axes();
    let e = run.cols("e", m)?;
    let e_mm: Vec<Vec<f64>> = e.iter().map(|e| scaled(e, 1e3)).collect();
    let mut full = run.with_onset(run.panel("e (mm)"));
    for (k, ek) in e_mm.iter().enumerate() {
        full.lines
            .push(Line::xy(&run.t, ek, palette(k)).label(format!("e_{}", run.axis_name(k))));
    }
    let mut panels = vec![full];
    let (t0, t1) = (run.t.first().copied().unwrap_or(0.0), run.t_end());
    let from = t0 + 1.0;
    if t1 > from + 0.5 {
        let mut zoom =
            Panel::time("e (mm)").title(format!("t ≥ {from:.0} s (after the initial transient)"));
        for (k, ek) in e_mm.iter().enumerate() {
            zoom.lines.push(
                Line::new(run.after(from, ek), palette(k)).label(format!("e_{}", run.axis_name(k))),
            );
        }
        if let Some(t) = run.onset().filter(|t| *t >= from) {
            zoom = zoom.vmark(t, format!("contact onset (t = {t:.2} s)"));
        }
        panels[0].title = Some("whole run".into());
        panels.push(zoom);
    }
    Some(Figure::grid(
        "Reference errors e = x − x_m (eq. 34)",
        panels,
        1,
        360,
    ))
}

/// The coordinate of a half-space boundary along task axis `axis` when its normal is that
/// axis (a wall perpendicular to it).
fn wall_along(scenario: &ScenarioFile, axis: usize) -> Vec<f64> {
    scenario
        .environment
        .iter()
        .filter_map(|s| match s {
            ShapeFile::HalfSpace { point, normal, .. } => {
                let norm = normal.iter().map(|x| x * x).sum::<f64>().sqrt();
                (norm > 0.0 && (normal[axis].abs() / norm) > 1.0 - 1e-9).then_some(point[axis])
            }
            _ => None,
        })
        .collect()
}

fn axis_index(name: &str) -> Option<usize> {
    match name {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => None,
    }
}

/// Fig. 8: x_d and x_m per task axis (left) and their difference in mm (right).
fn reference_model(run: &Run<'_>, scenario: &ScenarioFile) -> Option<Figure> {
    let m = run.axes();
    let xd = run.cols("x_d", m)?;
    let xm = run.cols("x_m", m)?;
    let (t0, t1) = (run.t.first().copied().unwrap_or(0.0), run.t_end());
    let mut panels = Vec::new();
    for k in 0..m {
        let a = run.axis_name(k);
        let mut p = run
            .panel(format!("{a} (m)"))
            .title(format!("axis {a}: desired x_d and reference model x_m"));
        p.lines
            .push(Line::xy(&run.t, &xd[k], RGBColor(30, 30, 30)).label(format!("x_d,{a}")));
        p.lines.push(
            Line::xy(&run.t, &xm[k], palette(0))
                .stroke(Stroke::Dashed)
                .width(3)
                .label(format!("x_m,{a}")),
        );
        if let Some(ax) = axis_index(&a) {
            for w in wall_along(scenario, ax) {
                p.lines.push(
                    Line::horizontal(w, t0, t1, LIMIT_RED)
                        .stroke(Stroke::Dotted)
                        .label(format!("wall {a}_e = {w} m")),
                );
            }
        }
        panels.push(run.with_onset(p));
        let diff: Vec<f64> = xd[k]
            .iter()
            .zip(&xm[k])
            .map(|(d, m)| (d - m) * 1e3)
            .collect();
        let last = diff
            .iter()
            .rev()
            .copied()
            .find(|v| v.is_finite())
            .unwrap_or(0.0);
        let q = run
            .panel("x_d − x_m (mm)")
            .title(format!("axis {a}: deviation of the reference model"))
            .line(
                Line::xy(&run.t, &diff, palette(2))
                    .label(format!("x_d,{a} − x_m,{a} (final {last:.2} mm)")),
            );
        panels.push(run.with_onset(q));
    }
    Some(Figure::grid(
        "Tracking performance of the reference model",
        panels,
        2,
        330,
    ))
}

/// Fig. 9: every fuzzy parameter ψ̂ of each joint, coloured by rule index.
fn fuzzy_parameters(run: &Run<'_>) -> Option<Figure> {
    let n = run.joints();
    let mut panels = Vec::new();
    for i in 0..n {
        let names = run.record().vector_columns(&format!("psi_{i}"));
        if names.is_empty() {
            return None;
        }
        let rules = names.len();
        let mut p = run.panel(format!("ψ̂_{} (V)", i + 1)).title(format!(
            "{}: {rules} rules, colour = rule index",
            run.joint_title(i)
        ));
        for (l, name) in names.iter().enumerate() {
            let y = run.col(name)?;
            let s = if rules > 1 {
                l as f64 / (rules - 1) as f64
            } else {
                0.0
            };
            let mut line = Line::xy(&run.t, &y, canvas::sequential(s)).width(2);
            if l == 0 || l + 1 == rules || l == rules / 2 {
                line = line.label(format!("rule {}", l + 1));
            }
            p.lines.push(line);
        }
        panels.push(p);
    }
    if panels.is_empty() {
        return None;
    }
    Some(Figure::grid(
        "Adaptation of the fuzzy uncertainty parameters ψ̂ (eq. 64)",
        panels,
        1,
        330,
    ))
}

/// Fig. 10: η̂.
fn eta(run: &Run<'_>) -> Option<Figure> {
    let eta = run.col("eta_hat")?;
    let p = run.with_onset(
        run.panel("η̂")
            .line(Line::xy(&run.t, &eta, palette(0)).label("η̂")),
    );
    Some(Figure::single("Adaptation of the parameter η̂ (eq. 65)", p))
}

/// Fig. 11: P̂ per adapted parameter, with the nominal value P = P̂(0)/scale.
fn parameters(run: &Run<'_>, scenario: &ScenarioFile) -> Option<Figure> {
    let names = run.record().vector_columns("P_hat");
    if names.is_empty() {
        return None;
    }
    let common = scenario.controller.initial_parameter_scale;
    let scales = scenario.controller.initial_parameter_scales.as_deref();
    let (t0, t1) = (run.t.first().copied().unwrap_or(0.0), run.t_end());
    let mut panels = Vec::new();
    for (k, col) in names.iter().enumerate() {
        let scale = scales.and_then(|s| s.get(k)).copied().unwrap_or(common);
        let y = run.col(col)?;
        let unit = run
            .record()
            .column_index(col)
            .and_then(|c| run.record().units.get(c))
            .filter(|u| !u.is_empty() && u.as_str() != "1")
            .map(|u| format!(" ({u})"))
            .unwrap_or_default();
        let name = run
            .summary()
            .adapted_parameters
            .get(k)
            .cloned()
            .unwrap_or_else(|| col.clone());
        let mut p = run
            .panel(format!("P̂_{}{unit}", k + 1))
            .title(format!("P̂_{}: {name}", k + 1));
        let initial = run
            .summary()
            .initial_parameter_estimates
            .get(k)
            .copied()
            .or_else(|| y.first().copied());
        if let Some(p0) = initial.filter(|p| p.is_finite()) {
            if scale.is_finite() && scale > 0.0 && (scale - 1.0).abs() > 1e-12 {
                p.lines.push(
                    Line::horizontal(p0 / scale, t0, t1, GREY)
                        .stroke(Stroke::Dashed)
                        .label(format!("nominal P = P̂(0)/{scale}")),
                );
            }
        }
        p.lines
            .push(Line::xy(&run.t, &y, palette(k)).label(format!("P̂_{}", k + 1)));
        panels.push(p);
    }
    let cols = if panels.len() > 4 { 2 } else { 1 };
    let row_height = if cols == 2 { 300 } else { 330 };
    Some(Figure::grid(
        "Adaptation of the parameter estimates P̂ (eq. 63)",
        panels,
        cols,
        row_height,
    ))
}

/// Armature currents I_a per joint.
fn currents(run: &Run<'_>) -> Option<Figure> {
    let n = run.joints();
    let i_a = run.cols("current", n)?;
    let mut p = run.with_onset(run.panel("I_a (A)"));
    for (i, c) in i_a.iter().enumerate() {
        let name = run
            .summary()
            .joints
            .get(i)
            .map(|s| format!(" ({s})"))
            .unwrap_or_default();
        p.lines
            .push(Line::xy(&run.t, c, palette(i)).label(format!("I_a,{}{name}", i + 1)));
    }
    Some(Figure::single("Armature currents", p))
}

/// Legend labels for a sweep: `path.to.field=value` labels sharing the path become
/// `field = value`.
fn short_labels(labels: Vec<&str>) -> Vec<String> {
    let split: Vec<Option<(&str, &str)>> = labels.iter().map(|l| l.split_once('=')).collect();
    let first = split.first().copied().flatten().map(|(p, _)| p);
    let common = first.filter(|p| split.iter().all(|s| s.map(|(q, _)| q) == Some(*p)));
    match common {
        Some(path) if labels.len() > 1 => {
            let field = path.rsplit('.').next().unwrap_or(path).trim();
            // Units of the usual sweep targets (environment shapes).
            let unit = match (path.trim_start().starts_with("environment"), field) {
                (true, "stiffness") => " N/m",
                (true, "damping") => " N·s/m",
                _ => "",
            };
            split
                .iter()
                .map(|s| {
                    s.map_or(String::new(), |(_, v)| {
                        format!("{field} = {}{unit}", v.trim())
                    })
                })
                .collect()
        }
        _ => labels.iter().map(|l| l.to_string()).collect(),
    }
}

/// Fig. 12: ‖F_e‖ of every run.
fn sweep_contact_force(runs: &[(String, Run<'_>)], what: &str) -> Option<Figure> {
    let mut p = Panel::time("‖F_e‖ (N)");
    let mut zoom = Panel::time("‖F_e‖ (N)");
    let first_onset = runs
        .iter()
        .filter_map(|(_, r)| r.onset())
        .fold(f64::INFINITY, f64::min);
    let last_peak = runs
        .iter()
        .filter_map(|(_, r)| r.summary().peak_contact_time_s)
        .fold(f64::NEG_INFINITY, f64::max);
    for (k, (label, run)) in runs.iter().enumerate() {
        let Some(f) = run.force_norm() else { continue };
        let peak = run.summary().peak_contact_force_n;
        let final_f = f
            .iter()
            .rev()
            .copied()
            .find(|v| v.is_finite())
            .unwrap_or(0.0);
        p.lines.push(
            Line::xy(&run.t, &f, palette(k))
                .label(format!("{label} (peak {peak:.1} N, final {final_f:.1} N)")),
        );
        if first_onset.is_finite() && last_peak.is_finite() {
            let (a, b) = (first_onset - 0.05, last_peak + 0.25);
            let pts: Vec<(f64, f64)> = run
                .t
                .iter()
                .copied()
                .zip(f.iter().copied())
                .filter(|(t, _)| *t >= a && *t <= b)
                .collect();
            zoom.lines
                .push(Line::new(pts, palette(k)).label(label.clone()));
        }
    }
    if p.lines.is_empty() {
        return None;
    }
    let title = format!("Contact force {what}");
    if zoom.lines.iter().any(|l| l.points.len() > 2) {
        p.title = Some("whole run".into());
        zoom.title = Some("around the impact".into());
        Some(Figure::grid(title, vec![p, zoom], 1, 380))
    } else {
        Some(Figure::single(title, p))
    }
}

/// Fig. 13: the first task coordinate of the tool (along the wall normal) and x_m of every run.
fn sweep_position(runs: &[(String, Run<'_>)], what: &str) -> Option<Figure> {
    let axis = runs
        .first()
        .map(|(_, r)| r.axis_name(0))
        .unwrap_or_else(|| "x".into());
    let mut p = Panel::time(format!("{axis} (m)"));
    let mut zoom = Panel::time(format!("{axis} (m)"));
    let first_onset = runs
        .iter()
        .filter_map(|(_, r)| r.onset())
        .fold(f64::INFINITY, f64::min);
    for (k, (label, run)) in runs.iter().enumerate() {
        let tool = run
            .col(&format!("tool_{}", run.axis_name(0)))
            .or_else(|| run.col("x[0]"));
        let Some(x) = tool else { continue };
        p.lines
            .push(Line::xy(&run.t, &x, palette(k)).label(label.clone()));
        let xm = run.col("x_m[0]");
        if let Some(xm) = &xm {
            p.lines
                .push(Line::xy(&run.t, xm, palette(k)).stroke(Stroke::Dashed));
        }
        if first_onset.is_finite() {
            let from = first_onset;
            zoom.lines
                .push(Line::new(run.after(from, &x), palette(k)).label(label.clone()));
            if let Some(xm) = &xm {
                zoom.lines
                    .push(Line::new(run.after(from, xm), palette(k)).stroke(Stroke::Dashed));
            }
        }
    }
    if p.lines.is_empty() {
        return None;
    }
    // Style key: solid = the tool, dashed = the reference model.
    for panel in [&mut p, &mut zoom] {
        panel.lines.push(
            Line::new(Vec::new(), RGBColor(30, 30, 30)).label(format!("{axis} (tool), solid")),
        );
        panel.lines.push(
            Line::new(Vec::new(), RGBColor(30, 30, 30))
                .stroke(Stroke::Dashed)
                .label(format!("x_m,{axis} (reference model), dashed")),
        );
    }
    let title = format!("Position along {axis} {what}");
    if zoom.lines.iter().any(|l| l.points.len() > 2) {
        p.title = Some("whole run".into());
        zoom.title = Some(format!(
            "in contact: from the first onset, t = {first_onset:.2} s"
        ));
        Some(Figure::grid(title, vec![p, zoom], 1, 380))
    } else {
        Some(Figure::single(title, p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_labels_are_shortened() {
        let l = short_labels(vec![
            "environment[0].half_space.stiffness=20000",
            "environment[0].half_space.stiffness=60000",
        ]);
        assert_eq!(l, vec!["stiffness = 20000 N/m", "stiffness = 60000 N/m"]);
        let l = short_labels(vec!["soft", "hard"]);
        assert_eq!(l, vec!["soft", "hard"]);
    }

    #[test]
    fn errors_name_the_file() {
        let e = PlotError {
            file: PathBuf::from("out/x.png"),
            message: "disk full".into(),
        };
        let s = e.to_string();
        assert!(s.contains("out/x.png") && s.contains("disk full"), "{s}");
    }

    #[test]
    fn the_embedded_font_registers() {
        assert!(ensure_font().is_ok());
    }
}
