//! Fig. 4: the tool path in the plane of the first two task axes, the desired path, the
//! environment's half-spaces and, for a planar arm, the links at a few instants.

use mrimp_dynamics::kinematics::{forward_kinematics, frame_placement};
use mrimp_dynamics::{Data, JointKind, Model};
use plotters::prelude::RGBColor;

use super::canvas::{
    lighten, palette, Figure, HalfPlane, LegendMode, Line, Marker, Panel, Shape, Stroke,
};
use super::{axis_index, Run};
use crate::scenario::{ScenarioFile, ShapeFile};

/// How many arm poses to draw.
const POSES: usize = 5;

pub(crate) fn figure(run: &Run<'_>, scenario: &ScenarioFile) -> Option<Figure> {
    let names = &run.summary().task_axes;
    if names.len() < 2 {
        return None;
    }
    let (a, b) = (axis_index(&names[0])?, axis_index(&names[1])?);
    let (an, bn) = (names[0].as_str(), names[1].as_str());
    let xa = run.col(&format!("tool_{an}"))?;
    let xb = run.col(&format!("tool_{bn}"))?;

    let mut p = Panel::time(format!("{bn} (m)"));
    p.x_label = format!("{an} (m)");
    p.x_margin = 0.06;
    p.y_margin = 0.06;
    p.equal_aspect = true;
    p.legend = LegendMode::Outside;

    // Environment: half-spaces whose boundary crosses the plane.
    for (k, shape) in scenario.environment.iter().enumerate() {
        if let ShapeFile::HalfSpace {
            point,
            normal,
            stiffness,
            ..
        } = shape
        {
            let n2 = (normal[a], normal[b]);
            let norm = (n2.0 * n2.0 + n2.1 * n2.1).sqrt();
            if norm.is_nan() || norm <= 1e-9 {
                continue;
            }
            let along = if n2.1.abs() < 1e-12 {
                format!("{an} = {} m", point[a])
            } else if n2.0.abs() < 1e-12 {
                format!("{bn} = {} m", point[b])
            } else {
                format!("through ({}, {}) m", point[a], point[b])
            };
            p.half_planes.push(HalfPlane {
                label: Some(format!(
                    "wall {along}, K_e = {stiffness} N/m (hatched: solid)"
                )),
                point: (point[a], point[b]),
                normal: (n2.0 / norm, n2.1 / norm),
                color: if k == 0 {
                    RGBColor(90, 90, 90)
                } else {
                    lighten(palette(k + 4), 0.1)
                },
                free_side_note: Some("free side".into()),
            });
        }
    }

    // The arm at a few instants, lightest first.
    let poses = arm_poses(run, a, b, &xa, &xb);
    let count = poses.len();
    for (j, (time, chain)) in poses.into_iter().enumerate() {
        let shade = if count > 1 {
            0.75 - 0.6 * j as f64 / (count - 1) as f64
        } else {
            0.2
        };
        let color = lighten(RGBColor(20, 20, 60), shade);
        for &pt in chain.iter().take(chain.len().saturating_sub(1)) {
            let mut m = Marker::new(pt, color, Shape::Circle);
            m.size = 4;
            p.markers.push(m);
        }
        p.lines.push(
            Line::new(chain, color)
                .width(3)
                .label(format!("arm at t = {time:.2} s")),
        );
    }
    if count > 0 {
        if let Some(base) = p.markers.first().map(|m| m.at) {
            let mut m = Marker::new(base, RGBColor(20, 20, 20), Shape::Square).label("base");
            m.size = 6;
            p.markers.push(m);
        }
    }

    // Desired and actual paths.
    if let (Some(da), Some(db)) = (run.col("x_d[0]"), run.col("x_d[1]")) {
        p.lines.push(
            Line::xy(&da, &db, RGBColor(30, 30, 30))
                .stroke(Stroke::Dashed)
                .label("desired path x_d"),
        );
    }
    p.lines
        .push(Line::xy(&xa, &xb, palette(0)).width(2).label("tool path x"));
    let first = xa
        .iter()
        .zip(&xb)
        .find(|(u, v)| u.is_finite() && v.is_finite());
    if let Some((u, v)) = first {
        p.markers.push(
            Marker::new((*u, *v), palette(2), Shape::Circle)
                .label(format!("start ({u:.3}, {v:.3}) m")),
        );
    }
    let last = xa
        .iter()
        .zip(&xb)
        .rev()
        .find(|(u, v)| u.is_finite() && v.is_finite());
    if let Some((u, v)) = last {
        let tend = run.t_end();
        p.markers.push(
            Marker::new((*u, *v), palette(3), Shape::Cross)
                .label(format!("end ({u:.3}, {v:.3}) m, t = {tend:.1} s")),
        );
    }

    // Keep nearby walls in view (a wall far from the motion is left out).
    let ext = extent(&p);
    if let Some([x0, x1, y0, y1]) = ext {
        let span = (x1 - x0).max(y1 - y0);
        let c = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        for h in &p.half_planes {
            let d = (c.0 - h.point.0) * h.normal.0 + (c.1 - h.point.1) * h.normal.1;
            if d.abs() < span {
                let foot = (c.0 - d * h.normal.0, c.1 - d * h.normal.1);
                // A little of the solid side too.
                let inside = (
                    foot.0 - 0.05 * span * h.normal.0,
                    foot.1 - 0.05 * span * h.normal.1,
                );
                p.include.push(inside);
            }
        }
    }
    Some(Figure::single("Robot manipulator trajectory", p))
}

fn extent(p: &Panel) -> Option<[f64; 4]> {
    let mut b = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for &(x, y) in p.lines.iter().flat_map(|l| l.points.iter()) {
        if x.is_finite() && y.is_finite() {
            b = [b[0].min(x), b[1].max(x), b[2].min(y), b[3].max(y)];
        }
    }
    (b[0] <= b[1]).then_some(b)
}

/// Is the arm planar in the (a, b) plane: revolute axes along the third axis, prismatic
/// axes in the plane?
fn planar(model: &Model, data: &Data, a: usize, b: usize) -> bool {
    let c = 3 - a - b;
    model.joints().iter().enumerate().all(|(i, j)| {
        let axis = data.world_x_body[i].rot * j.axis;
        let norm = axis.norm();
        if norm.is_nan() || norm <= 0.0 {
            return false;
        }
        let along = axis[c].abs() / norm;
        match j.kind {
            JointKind::Revolute => along > 1.0 - 1e-6,
            JointKind::Prismatic => along < 1e-6,
        }
    })
}

/// The arm's chain (joint origins, then the tool) at instants evenly spread along the tool
/// path, for a planar arm; empty otherwise.
fn arm_poses(
    run: &Run<'_>,
    a: usize,
    b: usize,
    xa: &[f64],
    xb: &[f64],
) -> Vec<(f64, Vec<(f64, f64)>)> {
    let model = &run.result.model;
    let n = model.nv();
    let Some(q) = run.cols("q", n) else {
        return Vec::new();
    };
    let tool = run.result.tool_frame;
    if tool >= model.frames().len() || n == 0 {
        return Vec::new();
    }
    let rows = run.t.len().min(xa.len()).min(xb.len());
    let q_at = |r: usize| -> Option<Vec<f64>> {
        let v: Vec<f64> = q
            .iter()
            .map(|c| c.get(r).copied().unwrap_or(f64::NAN))
            .collect();
        v.iter().all(|x| x.is_finite()).then_some(v)
    };
    let mut data = Data::new(model);
    let Some(q0) = q_at(0) else { return Vec::new() };
    forward_kinematics(model, &mut data, &q0);
    if !planar(model, &data, a, b) {
        return Vec::new();
    }
    // Cumulative path length of the tool.
    let mut s = vec![0.0; rows];
    for r in 1..rows {
        let d = ((xa[r] - xa[r - 1]).powi(2) + (xb[r] - xb[r - 1]).powi(2)).sqrt();
        s[r] = s[r - 1] + if d.is_finite() { d } else { 0.0 };
    }
    let total = s.last().copied().unwrap_or(0.0);
    let mut picks: Vec<usize> = (0..POSES)
        .map(|j| {
            let target = total * j as f64 / (POSES - 1) as f64;
            s.iter()
                .position(|&v| v >= target - 1e-12)
                .unwrap_or(rows.saturating_sub(1))
        })
        .collect();
    if let Some(last) = picks.last_mut() {
        *last = rows.saturating_sub(1);
    }
    picks.dedup();
    let chain: Vec<usize> = match model.frame(tool).body {
        Some(body) => model.ancestors(body).iter().rev().copied().collect(),
        None => Vec::new(),
    };
    picks
        .into_iter()
        .filter_map(|r| {
            let qr = q_at(r)?;
            forward_kinematics(model, &mut data, &qr);
            let mut pts: Vec<(f64, f64)> = chain
                .iter()
                .map(|&i| {
                    let p = data.world_x_body[i].trans;
                    (p[a], p[b])
                })
                .collect();
            let tip = frame_placement(model, &data, tool).trans;
            pts.push((tip[a], tip[b]));
            pts.dedup_by(|u, v| (u.0 - v.0).abs() < 1e-12 && (u.1 - v.1).abs() < 1e-12);
            Some((run.t.get(r).copied().unwrap_or(f64::NAN), pts))
        })
        .collect()
}
