//! Percentile bands of a sweep with more runs than an overlay can show (Monte Carlo): per
//! recorded time, the median, the 5 % and 95 % quantiles and the extremes of ‖F_e‖ and of the
//! first task coordinate over every run.
//!
//! A sweep keeps only a [`RunTrace`] of each run (at most [`TRACE_SAMPLES`] samples of three
//! signals), so that thousands of runs fit in memory. Runs that stopped early count until their
//! last sample; a run recorded on another time grid (a swept duration or record period) is
//! left out and counted in the figure's title.

use std::path::{Path, PathBuf};

use super::canvas::{palette, Figure, Line, Panel, Stroke, DARK, GREY};
use super::{write_all, PlotError, Run};
use crate::run::RunResult;

/// Samples kept per run and signal.
pub const TRACE_SAMPLES: usize = 1000;

/// The signals of one run that the bands need, decimated.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunTrace {
    /// Index of the run in the sweep (orders the traces).
    pub index: usize,
    /// Name of the first task coordinate (`x`, …).
    pub axis: String,
    /// Rows of the full record the samples were taken from, and their times.
    pub rows: usize,
    #[serde(with = "nan_as_null")]
    pub t: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub force: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub position: Vec<f64>,
    #[serde(with = "nan_as_null")]
    pub reference: Vec<f64>,
}

/// JSON has no NaN: non-finite samples (a run that blew up) are written as `null` and read back
/// as NaN, which the bands skip.
mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.is_finite().then_some(*x)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let v: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(v.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
    }
}

impl RunTrace {
    /// The trace of a finished (or stopped) run; `None` without a time column. `planned_rows`
    /// is the record length the scenario asks for (duration / record period): the stride comes
    /// from it, not from the rows recorded, so that a run that stopped early is sampled at the
    /// same times as the finished runs of its scenario.
    pub fn from_result(index: usize, result: &RunResult, planned_rows: usize) -> Option<Self> {
        let run = Run::new(result)?;
        let axis = run.axis_name(0);
        let position = run
            .col(&format!("tool_{axis}"))
            .or_else(|| run.col("x[0]"))
            .unwrap_or_default();
        let reference = run.col("x_m[0]").unwrap_or_default();
        let force = run.force_norm().unwrap_or_default();
        let stride = trace_stride(planned_rows, run.t.len());
        let pick = |v: &[f64]| -> Vec<f64> { v.iter().step_by(stride).copied().collect() };
        Some(Self {
            index,
            axis,
            rows: run.t.len(),
            t: pick(&run.t),
            force: pick(&force),
            position: pick(&position),
            reference: pick(&reference),
        })
    }
}

/// Every how many recorded rows a trace keeps one: from the planned record length, so that
/// runs of one scenario share their sample times however early they stopped.
fn trace_stride(planned_rows: usize, recorded_rows: usize) -> usize {
    planned_rows
        .max(recorded_rows)
        .div_ceil(TRACE_SAMPLES)
        .max(1)
}

/// The q-quantile (0 ≤ q ≤ 1) of sorted finite values, linear between order statistics.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    match sorted.len() {
        0 => f64::NAN,
        1 => sorted[0],
        n => {
            let x = q.clamp(0.0, 1.0) * (n - 1) as f64;
            let (k, frac) = (x.floor() as usize, x - x.floor());
            let hi = sorted[(k + 1).min(n - 1)];
            sorted[k] + frac * (hi - sorted[k])
        }
    }
}

/// Per time sample: min, 5 %, median, 95 %, max over the runs that have a finite value there.
struct Bands {
    rows: [Vec<f64>; 5],
}

const LEVELS: [f64; 5] = [0.0, 0.05, 0.5, 0.95, 1.0];

fn bands(len: usize, series: &[&[f64]]) -> Bands {
    let mut rows: [Vec<f64>; 5] = Default::default();
    let mut column = Vec::with_capacity(series.len());
    for k in 0..len {
        column.clear();
        column.extend(
            series
                .iter()
                .filter_map(|s| s.get(k).copied())
                .filter(|v| v.is_finite()),
        );
        column.sort_by(f64::total_cmp);
        for (row, q) in rows.iter_mut().zip(LEVELS) {
            row.push(quantile(&column, q));
        }
    }
    Bands { rows }
}

/// Lines of a band figure: extremes dotted grey, 5–95 % dashed, median solid.
fn band_lines(t: &[f64], b: &Bands, name: &str, color_index: usize) -> Vec<Line> {
    let c = palette(color_index);
    vec![
        Line::xy(t, &b.rows[0], GREY)
            .stroke(Stroke::Dotted)
            .label(format!("{name}: min and max")),
        Line::xy(t, &b.rows[4], GREY).stroke(Stroke::Dotted),
        Line::xy(t, &b.rows[1], c)
            .stroke(Stroke::Dashed)
            .label(format!("{name}: 5 % and 95 %")),
        Line::xy(t, &b.rows[3], c).stroke(Stroke::Dashed),
        Line::xy(t, &b.rows[2], c)
            .width(2)
            .label(format!("{name}: median")),
    ]
}

/// Writes `sweep_contact_force.png` and `sweep_position.png` as percentile bands over `traces`
/// (any order) into `dir`. The time grid is that of the run with the lowest index among the
/// longest records.
pub fn write_sweep_envelopes(traces: &[RunTrace], dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut sorted: Vec<&RunTrace> = traces.iter().collect();
    sorted.sort_by_key(|r| r.index);
    let Some(grid) = sorted
        .iter()
        .copied()
        .reduce(|best, r| if r.t.len() > best.t.len() { r } else { best })
    else {
        return Ok(Vec::new());
    };
    // A run on the same grid has the same times wherever both have samples.
    let same_grid = |r: &RunTrace| {
        r.t.iter()
            .zip(&grid.t)
            .all(|(a, b)| (a - b).abs() <= 1e-9 * b.abs().max(1.0))
            && r.t.len() <= grid.t.len()
            && (r.rows == grid.rows || r.t.len() < grid.t.len())
    };
    let used: Vec<&RunTrace> = sorted.iter().copied().filter(|r| same_grid(r)).collect();
    let left_out = sorted.len() - used.len();
    let note = if left_out > 0 {
        format!(", {left_out} on another time grid left out")
    } else {
        String::new()
    };
    let t = &grid.t;
    let n = t.len();
    let force = bands(
        n,
        &used.iter().map(|r| r.force.as_slice()).collect::<Vec<_>>(),
    );
    let position = bands(
        n,
        &used
            .iter()
            .map(|r| r.position.as_slice())
            .collect::<Vec<_>>(),
    );
    let reference = bands(
        n,
        &used
            .iter()
            .map(|r| r.reference.as_slice())
            .collect::<Vec<_>>(),
    );
    let runs = used.len();
    let mut fp = Panel::time("‖F_e‖ (N)");
    fp.lines = band_lines(t, &force, "‖F_e‖", 0);
    let axis = &grid.axis;
    let mut pp = Panel::time(format!("{axis} (m)"));
    pp.lines = band_lines(t, &position, &format!("{axis} (tool)"), 0);
    if reference.rows[2].iter().any(|v| v.is_finite()) {
        pp.lines.push(
            Line::xy(t, &reference.rows[2], DARK)
                .stroke(Stroke::Dashed)
                .label(format!("x_m,{axis} (reference model): median")),
        );
    }
    let figures = vec![
        (
            "sweep_contact_force.png",
            Some(Figure::single(
                format!("Contact force over {runs} runs{note}"),
                fp,
            )),
        ),
        (
            "sweep_position.png",
            Some(Figure::single(
                format!("Position along {axis} over {runs} runs{note}"),
                pp,
            )),
        ),
    ];
    write_all(figures, dir)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_that_stopped_early_keeps_the_sample_times_of_the_finished_ones() {
        // 10 s at 1 ms: 10 001 rows planned; one run stopped after 4 000
        let (full, stopped) = (trace_stride(10_001, 10_001), trace_stride(10_001, 4_000));
        assert_eq!(full, 11);
        assert_eq!(stopped, full);
        assert!(10_001usize.div_ceil(full) <= TRACE_SAMPLES);
        // a record longer than planned (rounding) still fits the sample budget
        assert!(10_500usize.div_ceil(trace_stride(10_001, 10_500)) <= TRACE_SAMPLES);
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        assert_eq!(quantile(&v, 0.0), 1.0);
        assert_eq!(quantile(&v, 1.0), 5.0);
        assert_eq!(quantile(&v, 0.5), 3.0);
        // 0.05·4 = 0.2 of the way from 1 to 2
        assert!((quantile(&v, 0.05) - 1.2).abs() < 1e-15);
        assert!(quantile(&[], 0.5).is_nan());
        assert_eq!(quantile(&[7.0], 0.95), 7.0);
    }

    #[test]
    fn bands_skip_runs_that_ended_and_non_finite_samples() {
        let a = [0.0, 1.0, 2.0];
        let b = [10.0, f64::NAN];
        let c = [5.0];
        let s = bands(3, &[&a, &b, &c]);
        // sample 0: {0, 5, 10}; sample 1: {1}; sample 2: {2}
        assert_eq!(s.rows[0], vec![0.0, 1.0, 2.0]);
        assert_eq!(s.rows[2], vec![5.0, 1.0, 2.0]);
        assert_eq!(s.rows[4], vec![10.0, 1.0, 2.0]);
    }

    #[test]
    fn traces_round_trip_through_json_with_nan() {
        let t = RunTrace {
            index: 3,
            axis: "x".into(),
            rows: 2,
            t: vec![0.0, 1e-3],
            force: vec![1.5, f64::NAN],
            position: vec![0.25, f64::INFINITY],
            reference: vec![],
        };
        let text = serde_json::to_string(&t).unwrap_or_default();
        let back: RunTrace = match serde_json::from_str(&text) {
            Ok(b) => b,
            Err(e) => panic!("{e}: {text}"),
        };
        assert_eq!(back.index, 3);
        assert_eq!(back.t, t.t);
        assert_eq!(back.force[0], 1.5);
        assert!(back.force[1].is_nan() && back.position[1].is_nan());
    }
}
