//! Sweeps (`docs/sweeps.md`): the list of runs a `sweep:` block asks for, each run's scenario,
//! and the one-row-per-run table `sweep.csv`.
//!
//! Run i of a sweep with G grid points and R random replicates is grid point `i / R` and
//! replicate `i % R`. The draws of replicate r come from a generator seeded by the sweep's seed
//! and r only, so a run's numbers do not depend on the thread count, on the shard, or on which
//! other runs exist; replicate r draws the same numbers at every grid point (common random
//! numbers make grid points comparable). With `sensor_noise` in the scenario, replicate r also
//! gets its own noise stream (seed mixed with r).

use std::path::Path;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::run::Summary;
use crate::scenario::{self, ScenarioError, ScenarioFile, SweepFile};

/// One run of a sweep: its index and the values it sets.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepPoint {
    pub index: usize,
    pub replicate: usize,
    /// (path, value), grid axes first, then the random draws.
    pub values: Vec<(String, f64)>,
}

impl SweepPoint {
    /// Legend label: `path=value` for one value (the overlays shorten it to `field = value`),
    /// else `run i (field value, …)` with the last path segment of each field.
    pub fn label(&self) -> String {
        match self.values.as_slice() {
            [(p, v)] => format!("{p}={v}"),
            values => {
                let parts: Vec<String> = values
                    .iter()
                    .map(|(p, v)| format!("{} {v:.4}", p.rsplit('.').next().unwrap_or(p)))
                    .collect();
                format!("run {} ({})", self.index, parts.join(", "))
            }
        }
    }
}

/// Mixes a seed and a replicate index (SplitMix64 finaliser) into a new seed.
pub fn mix_seed(seed: u64, replicate: usize) -> u64 {
    let mut z = seed ^ (replicate as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A standard normal sample by Box–Muller (rand's own Normal lives in rand_distr).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Every run of the sweep of `base` (whose block is `sweep`), in index order.
pub fn plan(
    base: &ScenarioFile,
    sweep: &SweepFile,
    path: &Path,
) -> Result<Vec<SweepPoint>, ScenarioError> {
    let axes = sweep.axes();
    let grid_points: usize = axes.iter().map(|a| a.values.len()).product();
    let replicates = sweep.random.as_ref().map_or(1, |r| r.runs);
    let mut points = Vec::with_capacity(grid_points * replicates);
    // draws of each replicate (the same at every grid point)
    let mut draws: Vec<Vec<(String, f64)>> = Vec::with_capacity(replicates);
    for r in 0..replicates {
        let mut set = Vec::new();
        if let Some(random) = &sweep.random {
            let mut rng = ChaCha8Rng::seed_from_u64(mix_seed(random.seed, r));
            for (k, d) in random.draws.iter().enumerate() {
                // A path naming a list of numbers draws each entry independently, in order.
                let targets: Vec<String> = match scenario::list_len_at(base, &d.parameter) {
                    Some(len) => (0..len).map(|i| format!("{}[{i}]", d.parameter)).collect(),
                    None => vec![d.parameter.clone()],
                };
                for target in targets {
                    let x = match (d.uniform, d.normal) {
                        (Some([lo, hi]), _) => lo + (hi - lo) * rng.random::<f64>(),
                        (None, Some([mean, std])) => mean + std * standard_normal(&mut rng),
                        (None, None) => 0.0,
                    };
                    let value = if d.relative {
                        let v0 =
                            scenario::value_at(base, &target).ok_or_else(|| ScenarioError {
                                file: path.to_path_buf(),
                                field: format!("sweep.random.draws[{k}].parameter"),
                                message: format!("'{target}' is not a number of this scenario"),
                            })?;
                        v0 * x
                    } else {
                        x
                    };
                    set.push((target, value));
                }
            }
        }
        draws.push(set);
    }
    for g in 0..grid_points {
        let mut rest = g;
        let mut grid_values = Vec::with_capacity(axes.len());
        // the last axis varies fastest
        for a in axes.iter().rev() {
            let k = rest % a.values.len();
            rest /= a.values.len();
            grid_values.push((a.parameter.clone(), a.values[k]));
        }
        grid_values.reverse();
        for (r, set) in draws.iter().enumerate() {
            let mut values = grid_values.clone();
            values.extend(set.iter().cloned());
            points.push(SweepPoint {
                index: g * replicates + r,
                replicate: r,
                values,
            });
        }
    }
    Ok(points)
}

/// The scenario of one run: `base` with the point's values set, the sweep block removed and,
/// with random draws and sensor noise, the noise seed of its replicate.
pub fn scenario_for(
    base: &ScenarioFile,
    sweep: &SweepFile,
    point: &SweepPoint,
    path: &Path,
) -> Result<ScenarioFile, ScenarioError> {
    let mut f = scenario::with_values(base, path, &point.values)?;
    if sweep.random.is_some() {
        if let Some(noise) = &mut f.sensor_noise {
            noise.seed = mix_seed(noise.seed, point.replicate);
        }
    }
    Ok(f)
}

/// The slice `k/n` (1-based k): runs whose index ≡ k − 1 (mod n), so every shard gets a mix of
/// the grid (similar run times) and the shards are disjoint and cover the sweep.
pub fn shard(points: Vec<SweepPoint>, k: usize, n: usize) -> Vec<SweepPoint> {
    points
        .into_iter()
        .filter(|p| p.index % n == k - 1)
        .collect()
}

/// Parses `K/N` with 1 ≤ K ≤ N.
pub fn parse_shard(text: &str) -> Result<(usize, usize), String> {
    let (k, n) = text
        .split_once('/')
        .ok_or_else(|| format!("'{text}' is not K/N (e.g. 3/8)"))?;
    let k: usize = k
        .trim()
        .parse()
        .map_err(|_| format!("K = '{k}' is not a whole number"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| format!("N = '{n}' is not a whole number"))?;
    if n == 0 || k == 0 || k > n {
        return Err(format!("need 1 ≤ K ≤ N, got {k}/{n}"));
    }
    Ok((k, n))
}

/// Summary fields that are not results (names, timing) and are left out of `sweep.csv`.
const NOT_FIGURES: [&str; 8] = [
    "scenario",
    "robot",
    "joints",
    "task_axes",
    "contact_events",
    "adapted_parameters",
    "warnings",
    "wall_time_s",
];

/// One row of `sweep.csv`: (column, cell), in column order.
pub type Row = Vec<(String, String)>;

fn number(v: f64) -> String {
    if v.is_finite() {
        zmij::Buffer::new().format(v).to_string()
    } else {
        format!("{v}")
    }
}

fn flatten(prefix: &str, value: &serde_json::Value, row: &mut Row) {
    use serde_json::Value;
    match value {
        Value::Null => row.push((prefix.to_string(), String::new())),
        Value::Bool(b) => row.push((prefix.to_string(), u8::from(*b).to_string())),
        Value::Number(x) => row.push((
            prefix.to_string(),
            x.as_f64().map_or_else(|| x.to_string(), number),
        )),
        Value::String(s) => row.push((prefix.to_string(), s.clone())),
        Value::Array(items) => {
            for (k, item) in items.iter().enumerate() {
                flatten(&format!("{prefix}[{k}]"), item, row);
            }
        }
        Value::Object(map) => {
            for (key, item) in map {
                let name = if prefix.is_empty() {
                    key.clone()
                } else {
                    format!("{prefix}.{key}")
                };
                flatten(&name, item, row);
            }
        }
    }
}

/// The row of one run: `run`, `replicate`, the swept values, then every summary figure
/// (vectors as `name[k]`, `status.finished` as 0/1).
pub fn row(point: &SweepPoint, summary: &Summary) -> Row {
    let mut row: Row = vec![
        ("run".into(), point.index.to_string()),
        ("replicate".into(), point.replicate.to_string()),
    ];
    for (p, v) in &point.values {
        row.push((p.clone(), number(*v)));
    }
    let tree = serde_json::to_value(summary).unwrap_or(serde_json::Value::Null);
    if let serde_json::Value::Object(map) = tree {
        for (key, item) in &map {
            if !NOT_FIGURES.contains(&key.as_str()) {
                flatten(key, item, &mut row);
            }
        }
    }
    row
}

/// The row of a run that could not even start (its scenario does not fit the robot).
pub fn failed_row(point: &SweepPoint, message: &str, like: Option<&Row>) -> Row {
    let mut row: Row = vec![
        ("run".into(), point.index.to_string()),
        ("replicate".into(), point.replicate.to_string()),
    ];
    for (p, v) in &point.values {
        row.push((p.clone(), number(*v)));
    }
    if let Some(like) = like {
        for (c, _) in like.iter().skip(row.len()) {
            let cell = match c.as_str() {
                "status.finished" => "0".to_string(),
                "status.stopped_because" => message.to_string(),
                _ => String::new(),
            };
            row.push((c.clone(), cell));
        }
    } else {
        row.push(("status.finished".into(), "0".into()));
        row.push(("status.stopped_because".into(), message.to_string()));
    }
    row
}

fn csv_cell(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

/// Writes rows (all with the columns of the first) as CSV.
pub fn write_csv(rows: &[Row], out: &mut impl std::io::Write) -> std::io::Result<()> {
    let Some(first) = rows.first() else {
        return Ok(());
    };
    let header: Vec<String> = first.iter().map(|(c, _)| csv_cell(c)).collect();
    writeln!(out, "{}", header.join(","))?;
    for r in rows {
        let cells: Vec<String> = first
            .iter()
            .map(|(c, _)| {
                r.iter()
                    .find(|(name, _)| name == c)
                    .map_or(String::new(), |(_, v)| csv_cell(v))
            })
            .collect();
        writeln!(out, "{}", cells.join(","))?;
    }
    Ok(())
}

/// Splits one CSV line into cells (quotes as written by [`write_csv`]).
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => cells.push(std::mem::take(&mut cell)),
            _ => cell.push(c),
        }
    }
    cells.push(cell);
    cells
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::{DrawFile, GridAxisFile, RandomFile};

    fn wall() -> ScenarioFile {
        let text = include_str!("../scenarios/wall.yaml");
        match scenario::parse(text, Path::new("wall.yaml")) {
            Ok(f) => f,
            Err(e) => panic!("{e}"),
        }
    }

    fn sweep() -> SweepFile {
        SweepFile {
            grid: vec![
                GridAxisFile {
                    parameter: "environment.0.half_space.stiffness".into(),
                    values: vec![2e4, 1e5],
                },
                GridAxisFile {
                    parameter: "disturbance[0].step.start".into(),
                    values: vec![1.0, 1.5, 2.0],
                },
            ],
            random: Some(RandomFile {
                runs: 2,
                seed: 9,
                draws: vec![DrawFile {
                    parameter: "controller.initial_parameter_scale".into(),
                    uniform: Some([0.8, 1.2]),
                    normal: None,
                    relative: true,
                }],
            }),
            ..SweepFile::default()
        }
    }

    #[test]
    fn the_plan_is_the_product_of_the_grid_and_the_replicates() {
        let points = plan(&wall(), &sweep(), Path::new("w.yaml")).unwrap();
        assert_eq!(points.len(), 2 * 3 * 2);
        for (i, p) in points.iter().enumerate() {
            assert_eq!(p.index, i);
            assert_eq!(p.replicate, i % 2);
        }
        // last axis fastest
        assert_eq!(points[0].values[1].1, 1.0);
        assert_eq!(points[2].values[1].1, 1.5);
        assert_eq!(points[6].values[0].1, 1e5);
        // the same replicate draws the same numbers at every grid point, within the range
        // of 1.1 × [0.8, 1.2]
        for p in &points {
            let d = p.values[2].1;
            assert_eq!(d, points[p.replicate].values[2].1);
            assert!((0.88..=1.32).contains(&d), "{d}");
        }
        assert_ne!(points[0].values[2].1, points[1].values[2].1);
        let f = scenario_for(&wall(), &sweep(), &points[7], Path::new("w.yaml")).unwrap();
        assert_eq!(f.disturbance.len(), 2);
        assert!(f.sweep.is_none());
        assert_eq!(f.controller.initial_parameter_scale, points[7].values[2].1);
    }

    #[test]
    fn a_draw_on_a_list_draws_each_entry_independently() {
        let mut base = wall();
        base.controller.initial_parameter_scales = Some(vec![1.0; 6]);
        let block = SweepFile {
            random: Some(RandomFile {
                runs: 3,
                seed: 5,
                draws: vec![DrawFile {
                    parameter: "controller.initial_parameter_scales".into(),
                    uniform: Some([0.8, 1.4]),
                    normal: None,
                    relative: true,
                }],
            }),
            ..SweepFile::default()
        };
        let points = plan(&base, &block, Path::new("w.yaml")).unwrap();
        assert_eq!(points.len(), 3);
        for p in &points {
            assert_eq!(p.values.len(), 6);
            for (k, (path, v)) in p.values.iter().enumerate() {
                assert_eq!(path, &format!("controller.initial_parameter_scales[{k}]"));
                assert!((0.8..=1.4).contains(v), "{v}");
            }
            let f = scenario_for(&base, &block, p, Path::new("w.yaml")).unwrap();
            let scales = f.controller.initial_parameter_scales.unwrap_or_default();
            let drawn: Vec<f64> = p.values.iter().map(|(_, v)| *v).collect();
            assert_eq!(scales, drawn);
        }
        // independent entries: no two equal within a run, and runs differ
        let v0: Vec<f64> = points[0].values.iter().map(|(_, v)| *v).collect();
        assert!(v0.windows(2).all(|w| w[0] != w[1]), "{v0:?}");
        assert_ne!(points[0].values, points[1].values);
        // without the list in the scenario the path names no number
        assert!(plan(&wall(), &block, Path::new("w.yaml")).is_err());
    }

    #[test]
    fn shards_are_disjoint_and_cover_the_sweep() {
        let points = plan(&wall(), &sweep(), Path::new("w.yaml")).unwrap();
        let mut seen = vec![0; points.len()];
        for k in 1..=5 {
            for p in shard(points.clone(), k, 5) {
                seen[p.index] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "{seen:?}");
        assert_eq!(parse_shard("2/5"), Ok((2, 5)));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn csv_cells_round_trip() {
        let cells = ["a", "b,c", "say \"hi\"", ""];
        let line: Vec<String> = cells.iter().map(|c| csv_cell(c)).collect();
        assert_eq!(split_csv_line(&line.join(",")), cells);
    }
}
