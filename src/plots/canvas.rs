//! A small figure model on top of plotters: panels of lines, markers, vertical marks and
//! half-planes, auto-scaled with a margin, with a legend placed where it covers no data.
//!
//! Everything is drawn with the embedded font (see [`super::ensure_font`]).

use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::text::TextBackend;

/// The family name the embedded font is registered under.
pub(crate) const FONT: &str = "sans-serif";

type Area<'a> = DrawingArea<TextBackend<'a>, Shift>;

/// Tableau-10, the usual qualitative palette.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

pub(crate) fn palette(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

pub(crate) const GREY: RGBColor = RGBColor(110, 110, 110);
pub(crate) const DARK: RGBColor = RGBColor(40, 40, 40);
pub(crate) const LIMIT_RED: RGBColor = RGBColor(200, 30, 30);

/// A colour of the viridis map, `s` in [0, 1] (stops short of the pale yellow end).
pub(crate) fn sequential(s: f64) -> RGBColor {
    const STOPS: [(f64, f64, f64); 5] = [
        (68.0, 1.0, 84.0),
        (59.0, 82.0, 139.0),
        (33.0, 145.0, 140.0),
        (94.0, 201.0, 98.0),
        (190.0, 210.0, 40.0),
    ];
    let s = if s.is_finite() {
        s.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let f = s * (STOPS.len() - 1) as f64;
    let k = (f.floor() as usize).min(STOPS.len() - 2);
    let u = f - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    let mix = |x: f64, y: f64| (x + (y - x) * u).round().clamp(0.0, 255.0) as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// A light version of `c` (blend towards white by `w` in [0, 1]).
pub(crate) fn lighten(c: RGBColor, w: f64) -> RGBColor {
    let mix = |x: u8| {
        (x as f64 + (255.0 - x as f64) * w)
            .round()
            .clamp(0.0, 255.0) as u8
    };
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Stroke {
    Solid,
    Dashed,
    Dotted,
}

/// A polyline; non-finite points split it.
#[derive(Clone, Debug)]
pub(crate) struct Line {
    pub label: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub color: RGBColor,
    pub width: u32,
    pub stroke: Stroke,
}

impl Line {
    pub fn new(points: Vec<(f64, f64)>, color: RGBColor) -> Self {
        Self {
            label: None,
            points,
            color,
            width: 2,
            stroke: Stroke::Solid,
        }
    }

    /// `y` against `x`, pairwise.
    pub fn xy(x: &[f64], y: &[f64], color: RGBColor) -> Self {
        Self::new(x.iter().copied().zip(y.iter().copied()).collect(), color)
    }

    /// A horizontal line at `y` over `x0..x1`.
    pub fn horizontal(y: f64, x0: f64, x1: f64, color: RGBColor) -> Self {
        Self::new(vec![(x0, y), (x1, y)], color)
    }

    pub fn label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    pub fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }

    pub fn stroke(mut self, stroke: Stroke) -> Self {
        self.stroke = stroke;
        self
    }

    /// The finite runs of the polyline.
    fn runs(&self) -> Vec<&[(f64, f64)]> {
        let mut out = Vec::new();
        let mut start = None;
        for (k, p) in self.points.iter().enumerate() {
            let ok = p.0.is_finite() && p.1.is_finite();
            match (ok, start) {
                (true, None) => start = Some(k),
                (false, Some(s)) => {
                    out.push(&self.points[s..k]);
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            out.push(&self.points[s..]);
        }
        out
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Shape {
    Circle,
    Cross,
    Square,
}

#[derive(Clone, Debug)]
pub(crate) struct Marker {
    pub label: Option<String>,
    pub at: (f64, f64),
    pub color: RGBColor,
    pub shape: Shape,
    pub size: u32,
}

impl Marker {
    pub fn new(at: (f64, f64), color: RGBColor, shape: Shape) -> Self {
        Self {
            label: None,
            at,
            color,
            shape,
            size: 6,
        }
    }

    pub fn label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }
}

/// A vertical dashed mark across the whole panel (an event time).
#[derive(Clone, Debug)]
pub(crate) struct VMark {
    pub label: Option<String>,
    pub x: f64,
    pub color: RGBColor,
}

/// The solid side of a boundary line `{p : n·(p − point) = 0}`; `normal` points to the free
/// side. Drawn as a light fill, the boundary line and hatching, clipped to the view.
#[derive(Clone, Debug)]
pub(crate) struct HalfPlane {
    pub label: Option<String>,
    pub point: (f64, f64),
    pub normal: (f64, f64),
    pub color: RGBColor,
    /// Text placed on the free side next to an arrow along the normal.
    pub free_side_note: Option<String>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum LegendMode {
    /// Inside the plot, in the corner with the least data (adding headroom when none is free).
    Auto,
    /// In a column right of the plot.
    Outside,
}

#[derive(Clone, Debug)]
pub(crate) struct Panel {
    pub title: Option<String>,
    pub x_label: String,
    pub y_label: String,
    pub lines: Vec<Line>,
    pub markers: Vec<Marker>,
    pub vmarks: Vec<VMark>,
    pub half_planes: Vec<HalfPlane>,
    /// Extra points the auto-scaled view must contain (not drawn).
    pub include: Vec<(f64, f64)>,
    /// Fixed x range; default: the data's extent (plus `x_margin`).
    pub x_range: Option<(f64, f64)>,
    /// Fraction of the x extent added on both sides (0 for time axes).
    pub x_margin: f64,
    /// Fraction of the y extent added on both sides.
    pub y_margin: f64,
    /// Same scale (m per pixel) on both axes.
    pub equal_aspect: bool,
    pub legend: LegendMode,
}

impl Panel {
    /// A time-series panel: x is time in seconds, tight.
    pub fn time(y_label: impl Into<String>) -> Self {
        Self {
            title: None,
            x_label: "t (s)".into(),
            y_label: y_label.into(),
            lines: Vec::new(),
            markers: Vec::new(),
            vmarks: Vec::new(),
            half_planes: Vec::new(),
            include: Vec::new(),
            x_range: None,
            x_margin: 0.0,
            y_margin: 0.06,
            equal_aspect: false,
            legend: LegendMode::Auto,
        }
    }

    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    pub fn line(mut self, line: Line) -> Self {
        self.lines.push(line);
        self
    }

    pub fn vmark(mut self, x: f64, label: impl Into<String>) -> Self {
        if x.is_finite() {
            self.vmarks.push(VMark {
                label: Some(label.into()),
                x,
                color: GREY,
            });
        }
        self
    }

    fn legend_entries(&self) -> Vec<LegendEntry> {
        let mut out = Vec::new();
        for h in &self.half_planes {
            if let Some(l) = &h.label {
                out.push(LegendEntry {
                    label: l.clone(),
                    sample: Sample::Wall(h.color),
                });
            }
        }
        for l in &self.lines {
            if let Some(label) = &l.label {
                out.push(LegendEntry {
                    label: label.clone(),
                    sample: Sample::Line(l.color, l.width, l.stroke),
                });
            }
        }
        for m in &self.markers {
            if let Some(label) = &m.label {
                out.push(LegendEntry {
                    label: label.clone(),
                    sample: Sample::Marker(m.color, m.shape),
                });
            }
        }
        for v in &self.vmarks {
            if let Some(label) = &v.label {
                out.push(LegendEntry {
                    label: label.clone(),
                    sample: Sample::Line(v.color, 2, Stroke::Dashed),
                });
            }
        }
        out
    }

    /// Extent of the finite data (lines and markers).
    fn extent(&self) -> Option<[f64; 4]> {
        let mut b = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let mut add = |x: f64, y: f64| {
            if x.is_finite() && y.is_finite() {
                b[0] = b[0].min(x);
                b[1] = b[1].max(x);
                b[2] = b[2].min(y);
                b[3] = b[3].max(y);
            }
        };
        for l in &self.lines {
            for &(x, y) in &l.points {
                add(x, y);
            }
        }
        for m in &self.markers {
            add(m.at.0, m.at.1);
        }
        for &(x, y) in &self.include {
            add(x, y);
        }
        (b[0] <= b[1]).then_some(b)
    }
}

/// One figure: a title over a grid of panels.
#[derive(Clone, Debug)]
pub(crate) struct Figure {
    pub title: String,
    pub panels: Vec<Panel>,
    pub cols: usize,
    pub size: (u32, u32),
}

impl Figure {
    /// One panel at 1000×600.
    pub fn single(title: impl Into<String>, panel: Panel) -> Self {
        Self {
            title: title.into(),
            panels: vec![panel],
            cols: 1,
            size: (1000, 600),
        }
    }

    /// Panels stacked in `cols` columns, 1200 px wide, `row_height` px per row.
    pub fn grid(
        title: impl Into<String>,
        panels: Vec<Panel>,
        cols: usize,
        row_height: u32,
    ) -> Self {
        let cols = cols.max(1);
        let rows = panels.len().div_ceil(cols).max(1) as u32;
        Self {
            title: title.into(),
            panels,
            cols,
            size: (1200, 50 + rows * row_height),
        }
    }
}

/// Range with a relative margin; a (nearly) constant range is widened around its value.
pub(crate) fn padded(lo: f64, hi: f64, margin: f64) -> (f64, f64) {
    if !(lo.is_finite() && hi.is_finite()) || lo > hi {
        return (0.0, 1.0);
    }
    let scale = lo.abs().max(hi.abs());
    if hi - lo <= 1e-6 * scale || hi - lo < 1e-12 {
        let c = 0.5 * (lo + hi);
        let d = if scale > 1e-12 { 0.05 * scale } else { 1.0 };
        return (c - d, c + d);
    }
    let m = (hi - lo) * margin;
    (lo - m, hi + m)
}

/// Labels for `n` ticks of `lo..hi`, all with the fewest decimals that show every tick exactly.
fn tick_decimals(lo: f64, hi: f64, n: usize) -> usize {
    let ticks = RangedCoordf64::from(lo..hi).key_points(BoldPoints(n));
    let span = (hi - lo).abs().max(1e-300);
    let mut best = 0;
    for t in ticks {
        let mut d = 0;
        while d < 10 {
            let p = 10f64.powi(d as i32);
            if ((t * p).round() / p - t).abs() <= 1e-6 * span {
                break;
            }
            d += 1;
        }
        best = best.max(d);
    }
    best
}

fn format_tick(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s.replace('-', "\u{2212}")
    }
}

fn font(size: f64) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&DARK)
}

fn err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

#[derive(Clone, Debug)]
enum Sample {
    Line(RGBColor, u32, Stroke),
    Marker(RGBColor, Shape),
    Wall(RGBColor),
}

#[derive(Clone, Debug)]
struct LegendEntry {
    label: String,
    sample: Sample,
}

const LEGEND_FONT: f64 = 15.0;
const LEGEND_ROW: i32 = 22;
const LEGEND_PAD: i32 = 8;
const LEGEND_SAMPLE: i32 = 34;

fn legend_size(area: &Area<'_>, entries: &[LegendEntry]) -> Result<(i32, i32), String> {
    let style = font(LEGEND_FONT);
    let mut w = 0;
    for e in entries {
        let (tw, _) = area.estimate_text_size(&e.label, &style).map_err(err)?;
        w = w.max(tw as i32);
    }
    Ok((
        2 * LEGEND_PAD + LEGEND_SAMPLE + 8 + w,
        2 * LEGEND_PAD + LEGEND_ROW * entries.len() as i32 - 4,
    ))
}

fn draw_stroke(
    area: &Area<'_>,
    pts: &[(i32, i32)],
    color: RGBColor,
    width: u32,
    stroke: Stroke,
) -> Result<(), String> {
    match stroke {
        Stroke::Solid => area
            .draw(&PathElement::new(pts.to_vec(), color.stroke_width(width)))
            .map_err(err),
        Stroke::Dashed | Stroke::Dotted => {
            let (on, off) = if stroke == Stroke::Dashed {
                (9.0, 6.0)
            } else {
                (2.5, 4.0)
            };
            for seg in dash(pts, on, off) {
                area.draw(&PathElement::new(seg, color.stroke_width(width)))
                    .map_err(err)?;
            }
            Ok(())
        }
    }
}

/// Splits a pixel polyline into dashes of `on` px separated by `off` px (pattern continues
/// across vertices).
fn dash(pts: &[(i32, i32)], on: f64, off: f64) -> Vec<Vec<(i32, i32)>> {
    let mut out = Vec::new();
    let mut current: Vec<(i32, i32)> = Vec::new();
    let mut drawing = true;
    let mut left = on;
    for w in pts.windows(2) {
        let (a, b) = (
            (w[0].0 as f64, w[0].1 as f64),
            (w[1].0 as f64, w[1].1 as f64),
        );
        let len = ((b.0 - a.0).powi(2) + (b.1 - a.1).powi(2)).sqrt();
        let mut pos = 0.0;
        while pos < len {
            let step = left.min(len - pos);
            let at = |s: f64| {
                let u = s / len.max(1e-12);
                (
                    (a.0 + (b.0 - a.0) * u).round() as i32,
                    (a.1 + (b.1 - a.1) * u).round() as i32,
                )
            };
            if drawing {
                if current.is_empty() {
                    current.push(at(pos));
                }
                current.push(at(pos + step));
            }
            pos += step;
            left -= step;
            if left <= 1e-9 {
                if drawing && current.len() > 1 {
                    out.push(std::mem::take(&mut current));
                }
                current.clear();
                drawing = !drawing;
                left = if drawing { on } else { off };
            }
        }
    }
    if drawing && current.len() > 1 {
        out.push(current);
    }
    out
}

fn draw_marker(
    area: &Area<'_>,
    at: (i32, i32),
    color: RGBColor,
    shape: Shape,
    size: u32,
) -> Result<(), String> {
    let s = size as i32;
    match shape {
        Shape::Circle => {
            area.draw(&Circle::new(at, size, color.filled()))
                .map_err(err)?;
            area.draw(&Circle::new(at, size, DARK.stroke_width(1)))
                .map_err(err)
        }
        Shape::Square => area
            .draw(&Rectangle::new(
                [(at.0 - s, at.1 - s), (at.0 + s, at.1 + s)],
                color.filled(),
            ))
            .map_err(err),
        Shape::Cross => {
            let st = color.stroke_width(3);
            area.draw(&PathElement::new(
                vec![(at.0 - s, at.1 - s), (at.0 + s, at.1 + s)],
                st,
            ))
            .map_err(err)?;
            area.draw(&PathElement::new(
                vec![(at.0 - s, at.1 + s), (at.0 + s, at.1 - s)],
                st,
            ))
            .map_err(err)
        }
    }
}

/// The sample of a legend entry from x0 to x1 on the row centred at cy.
fn draw_sample(area: &Area<'_>, sample: &Sample, x0: i32, x1: i32, cy: i32) -> Result<(), String> {
    match *sample {
        Sample::Line(c, w, s) => draw_stroke(area, &[(x0, cy), (x1, cy)], c, w.max(2), s),
        Sample::Marker(c, s) => draw_marker(area, ((x0 + x1) / 2, cy), c, s, 5),
        Sample::Wall(c) => {
            area.draw(&Rectangle::new(
                [(x0, cy - 7), (x1, cy + 7)],
                lighten(c, 0.75).filled(),
            ))
            .map_err(err)?;
            area.draw(&PathElement::new(
                vec![(x0, cy - 7), (x1, cy - 7)],
                c.stroke_width(3),
            ))
            .map_err(err)
        }
    }
}

fn draw_legend(
    area: &Area<'_>,
    origin: (i32, i32),
    size: (i32, i32),
    entries: &[LegendEntry],
) -> Result<(), String> {
    let (x, y) = origin;
    area.draw(&Rectangle::new(
        [(x, y), (x + size.0, y + size.1)],
        WHITE.mix(0.92).filled(),
    ))
    .map_err(err)?;
    area.draw(&Rectangle::new(
        [(x, y), (x + size.0, y + size.1)],
        RGBColor(180, 180, 180).stroke_width(1),
    ))
    .map_err(err)?;
    let style = font(LEGEND_FONT).pos(Pos::new(HPos::Left, VPos::Center));
    for (k, e) in entries.iter().enumerate() {
        let cy = y + LEGEND_PAD + LEGEND_ROW * k as i32 + LEGEND_ROW / 2 - 2;
        let x0 = x + LEGEND_PAD;
        let x1 = x0 + LEGEND_SAMPLE;
        draw_sample(area, &e.sample, x0, x1, cy)?;
        area.draw(&Text::new(e.label.clone(), (x1 + 8, cy), style.clone()))
            .map_err(err)?;
    }
    Ok(())
}

/// Data → pixel mapping of a plotting area of `w`×`h` pixels.
#[derive(Clone, Copy, Debug)]
struct Map {
    x: (f64, f64),
    y: (f64, f64),
    w: f64,
    h: f64,
}

impl Map {
    fn fx(&self, x: f64) -> f64 {
        (x - self.x.0) / (self.x.1 - self.x.0) * self.w
    }
    fn fy(&self, y: f64) -> f64 {
        (1.0 - (y - self.y.0) / (self.y.1 - self.y.0)) * self.h
    }
    fn px(&self, p: (f64, f64)) -> (i32, i32) {
        let c = |v: f64| v.clamp(-1e6, 1e6).round() as i32;
        (c(self.fx(p.0)), c(self.fy(p.1)))
    }
}

/// Does segment a–b (pixels) meet the rectangle [x0, x1]×[y0, y1]? (Liang–Barsky)
fn segment_hits(a: (f64, f64), b: (f64, f64), r: [f64; 4]) -> bool {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let mut t0: f64 = 0.0;
    let mut t1: f64 = 1.0;
    for (p, q) in [
        (-dx, a.0 - r[0]),
        (dx, r[1] - a.0),
        (-dy, a.1 - r[2]),
        (dy, r[3] - a.1),
    ] {
        if p.abs() < 1e-12 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// How much of the panel's data the rectangle `r` (pixels) covers.
fn coverage(p: &Panel, map: &Map, r: [f64; 4]) -> usize {
    let mut n = 0;
    let step = |len: usize| (len / 4000).max(1);
    for l in &p.lines {
        for run in l.runs() {
            let s = step(run.len());
            let pts: Vec<(f64, f64)> = run
                .iter()
                .step_by(s)
                .chain(run.last())
                .map(|&(x, y)| (map.fx(x), map.fy(y)))
                .collect();
            if pts.len() == 1 {
                n += usize::from(segment_hits(pts[0], pts[0], r));
            }
            n += pts
                .windows(2)
                .filter(|w| segment_hits(w[0], w[1], r))
                .count();
        }
    }
    for m in &p.markers {
        let c = (map.fx(m.at.0), map.fy(m.at.1));
        n += 5 * usize::from(segment_hits(
            c,
            c,
            [r[0] - 8.0, r[1] + 8.0, r[2] - 8.0, r[3] + 8.0],
        ));
    }
    for v in &p.vmarks {
        let x = map.fx(v.x);
        n += 50 * usize::from(segment_hits((x, 0.0), (x, map.h), r));
    }
    n
}

/// Legend slots inside a `w`×`h` plot for a legend of `lw`×`lh`, in order of preference.
fn slots(w: f64, h: f64, lw: f64, lh: f64) -> Vec<[f64; 4]> {
    let m = 10.0;
    let (l, r) = (m, w - m - lw);
    let c = 0.5 * (w - lw);
    let (t, b) = (m, h - m - lh);
    [(r, t), (l, t), (c, t), (r, b), (l, b), (c, b)]
        .into_iter()
        .map(|(x, y)| [x, x + lw, y, y + lh])
        .collect()
}

/// Renders `fig` to the PNG at `path`.
pub(crate) fn render(
    fig: &Figure,
    path: &std::path::Path,
    face: ab_glyph::FontRef<'static>,
) -> Result<(), String> {
    let root = TextBackend::new(BitMapBackend::new(path, fig.size), face).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let body = root.titled(&fig.title, font(24.0)).map_err(err)?;
    let cols = fig.cols.max(1);
    let rows = fig.panels.len().div_ceil(cols).max(1);
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(&areas) {
        draw_panel(area, panel)?;
    }
    root.present().map_err(err)
}

const LABEL_FONT: f64 = 15.0;
const DESC_FONT: f64 = 17.0;
const N_X_TICKS: usize = 10;
const N_Y_TICKS: usize = 7;

fn y_label_width(area: &Area<'_>, y: (f64, f64)) -> Result<u32, String> {
    let d = tick_decimals(y.0, y.1, N_Y_TICKS);
    let style = font(LABEL_FONT);
    let mut w = 0;
    for t in RangedCoordf64::from(y.0..y.1).key_points(BoldPoints(N_Y_TICKS)) {
        let (tw, _) = area
            .estimate_text_size(&format_tick(t, d), &style)
            .map_err(err)?;
        w = w.max(tw);
    }
    Ok(w + 42)
}

/// Where a panel's legend goes.
enum Placement {
    None,
    /// Top-left corner inside the plotting area (pixels).
    Inside(i32, i32),
    /// Column right of the plot.
    Outside,
    /// Rows above the plot.
    Above,
}

/// Width of each legend entry laid out in a row.
fn entry_widths(area: &Area<'_>, entries: &[LegendEntry]) -> Result<Vec<i32>, String> {
    let style = font(LEGEND_FONT);
    entries
        .iter()
        .map(|e| {
            let (tw, _) = area.estimate_text_size(&e.label, &style).map_err(err)?;
            Ok(LEGEND_SAMPLE + 8 + tw as i32 + 22)
        })
        .collect()
}

/// Rows of entry indices for a legend `width` px wide.
fn flow(widths: &[i32], width: i32) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = 0;
    for (k, &w) in widths.iter().enumerate() {
        match rows.last_mut() {
            Some(row) if used + w <= width => {
                row.push(k);
                used += w;
            }
            _ => {
                rows.push(vec![k]);
                used = w;
            }
        }
    }
    rows
}

fn draw_legend_rows(
    area: &Area<'_>,
    entries: &[LegendEntry],
    widths: &[i32],
    rows: &[Vec<usize>],
) -> Result<(), String> {
    let (aw, _) = area.dim_in_pixel();
    let style = font(LEGEND_FONT).pos(Pos::new(HPos::Left, VPos::Center));
    for (r, row) in rows.iter().enumerate() {
        let total: i32 = row.iter().map(|&k| widths[k]).sum::<i32>() - 22;
        let mut x = ((aw as i32 - total) / 2).max(0);
        let cy = 4 + LEGEND_ROW * r as i32 + LEGEND_ROW / 2;
        for &k in row {
            let e = &entries[k];
            draw_sample(area, &e.sample, x, x + LEGEND_SAMPLE, cy)?;
            area.draw(&Text::new(
                e.label.clone(),
                (x + LEGEND_SAMPLE + 8, cy),
                style.clone(),
            ))
            .map_err(err)?;
            x += widths[k];
        }
    }
    Ok(())
}

fn draw_panel(area: &Area<'_>, p: &Panel) -> Result<(), String> {
    let area = match &p.title {
        Some(t) => area.titled(t, font(18.0)).map_err(err)?,
        None => area.clone(),
    };
    let entries = p.legend_entries();
    let (lw, lh) = if entries.is_empty() {
        (0, 0)
    } else {
        legend_size(&area, &entries)?
    };
    let (aw, ah) = area.dim_in_pixel();

    // Ranges from the data.
    let ext = p.extent();
    let mut x = match (p.x_range, ext) {
        (Some(r), _) => r,
        (None, Some(b)) => padded(b[0], b[1], p.x_margin),
        (None, None) => (0.0, 1.0),
    };
    let mut y = match ext {
        Some(b) => padded(b[2], b[3], p.y_margin),
        None => (0.0, 1.0),
    };

    // Size of the plotting area inside `plot_area` for the y range `y`.
    let x_label_h = 52;
    let margin_top = 12;
    let margin_right = 24;
    let dims = |plot_area: &Area<'_>, y: (f64, f64)| -> Result<(u32, f64, f64), String> {
        let ylw = y_label_width(plot_area, y)?;
        let (pw, ph) = plot_area.dim_in_pixel();
        Ok((
            ylw,
            pw as f64 - ylw as f64 - margin_right as f64,
            ph as f64 - x_label_h as f64 - margin_top as f64,
        ))
    };

    let mut placement = if entries.is_empty() {
        Placement::None
    } else if p.legend == LegendMode::Outside {
        Placement::Outside
    } else {
        Placement::Above
    };
    let mut plot_area = match placement {
        Placement::Outside => {
            area.split_horizontally((aw as i32 - lw - 24).max(aw as i32 / 2))
                .0
        }
        _ => area.clone(),
    };

    if p.equal_aspect {
        let (_, w, h) = dims(&plot_area, y)?;
        let s = ((x.1 - x.0) / w.max(1.0)).max((y.1 - y.0) / h.max(1.0));
        let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
        y = (cy - 0.5 * s * h, cy + 0.5 * s * h);
        // The y-label width depends on the range: once more with the final range.
        let (_, w, h) = dims(&plot_area, y)?;
        let s = ((x.1 - x.0) / w.max(1.0)).max((y.1 - y.0) / h.max(1.0));
        x = (cx - 0.5 * s * w, cx + 0.5 * s * w);
        y = (cy - 0.5 * s * h, cy + 0.5 * s * h);
    }

    // Inside legend: the slot covering no data, or headroom above the data when that costs
    // little of the range; otherwise the legend goes in rows above the plot.
    if matches!(placement, Placement::Above) {
        let (lwf, lhf) = (lw as f64, lh as f64);
        let (_, w, h) = dims(&plot_area, y)?;
        let map = Map { x, y, w, h };
        let free = slots(w, h, lwf, lhf)
            .into_iter()
            .find(|r| coverage(p, &map, *r) == 0);
        if let Some(r) = free {
            placement = Placement::Inside(r[0] as i32, r[2] as i32);
        } else if !p.equal_aspect {
            let band = (lhf + 24.0) / h.max(1.0);
            let top = ext.map_or(y.1, |b| b[3]);
            let frac_top = (top - y.0) / (y.1 - y.0);
            let need = 1.0 - band;
            let grown = if frac_top > need {
                (top - y.0) / need
            } else {
                y.1 - y.0
            };
            if need > 0.0 && grown <= 1.3 * (y.1 - y.0) && lwf < 0.6 * w {
                let y2 = (y.0, y.0 + grown);
                let (_, w2, _) = dims(&plot_area, y2)?;
                let map = Map { x, y: y2, w: w2, h };
                let top_slots: Vec<[f64; 4]> = slots(w2, h, lwf, lhf).into_iter().take(3).collect();
                if let Some(r) = top_slots.into_iter().find(|r| coverage(p, &map, *r) == 0) {
                    y = y2;
                    placement = Placement::Inside(r[0] as i32, r[2] as i32);
                }
            }
        }
    }
    let mut above: Option<(Area<'_>, Vec<i32>, Vec<Vec<usize>>)> = None;
    if matches!(placement, Placement::Above) {
        let widths = entry_widths(&area, &entries)?;
        let rows = flow(&widths, aw as i32 - 40);
        let band = 8 + LEGEND_ROW * rows.len() as i32;
        let (top, rest) = area.split_vertically(band.min(ah as i32 / 2));
        plot_area = rest;
        above = Some((top, widths, rows));
    }

    let (ylw, _, _) = dims(&plot_area, y)?;
    let mut chart = ChartBuilder::on(&plot_area)
        .margin_top(margin_top)
        .margin_right(margin_right)
        .x_label_area_size(x_label_h)
        .y_label_area_size(ylw)
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(err)?;
    let xd = tick_decimals(x.0, x.1, N_X_TICKS);
    let yd = tick_decimals(y.0, y.1, N_Y_TICKS);
    let xf = move |v: &f64| format_tick(*v, xd);
    let yf = move |v: &f64| format_tick(*v, yd);
    chart
        .configure_mesh()
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .x_labels(N_X_TICKS)
        .y_labels(N_Y_TICKS)
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style(font(LABEL_FONT))
        .axis_desc_style(font(DESC_FONT))
        .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
        .light_line_style(RGBColor(240, 240, 240).stroke_width(1))
        .max_light_lines(4)
        .axis_style(RGBColor(90, 90, 90).stroke_width(1))
        .draw()
        .map_err(err)?;

    let plot = chart.plotting_area().strip_coord_spec();
    let (pw, ph) = plot.dim_in_pixel();
    let map = Map {
        x,
        y,
        w: pw.saturating_sub(1) as f64,
        h: ph.saturating_sub(1) as f64,
    };
    for hp in &p.half_planes {
        draw_half_plane(&plot, &map, hp)?;
    }
    for v in &p.vmarks {
        let px = map.fx(v.x).round() as i32;
        draw_stroke(
            &plot,
            &[(px, 0), (px, ph as i32)],
            v.color,
            2,
            Stroke::Dashed,
        )?;
    }
    for l in &p.lines {
        for run in l.runs() {
            let mut pts: Vec<(i32, i32)> = run.iter().map(|&q| map.px(q)).collect();
            pts.dedup();
            if pts.len() == 1 {
                plot.draw(&Circle::new(pts[0], l.width.max(2), l.color.filled()))
                    .map_err(err)?;
            } else {
                draw_stroke(&plot, &pts, l.color, l.width, l.stroke)?;
            }
        }
    }
    for m in &p.markers {
        draw_marker(&plot, map.px(m.at), m.color, m.shape, m.size)?;
    }
    match placement {
        Placement::Inside(lx, ly) => draw_legend(&plot, (lx, ly), (lw, lh), &entries)?,
        Placement::Outside => {
            // In the column right of the plot, level with the top of the plotting area.
            let top = plot.get_base_pixel().1 - area.get_base_pixel().1;
            let left = (plot_area.dim_in_pixel().0 as i32 + 4)
                .min(aw as i32 - lw - 2)
                .max(0);
            let top = top.min(ah as i32 - lh).max(0);
            draw_legend(&area, (left, top), (lw, lh), &entries)?;
        }
        Placement::Above => {
            if let Some((band, widths, rows)) = &above {
                draw_legend_rows(band, &entries, widths, rows)?;
            }
        }
        Placement::None => {}
    }
    Ok(())
}

/// Sutherland–Hodgman: the part of `poly` where n·(p − q) ≤ 0.
fn clip_half_plane(poly: &[(f64, f64)], q: (f64, f64), n: (f64, f64)) -> Vec<(f64, f64)> {
    let side = |p: (f64, f64)| n.0 * (p.0 - q.0) + n.1 * (p.1 - q.1);
    let mut out = Vec::new();
    for k in 0..poly.len() {
        let a = poly[k];
        let b = poly[(k + 1) % poly.len()];
        let (sa, sb) = (side(a), side(b));
        if sa <= 0.0 {
            out.push(a);
        }
        if (sa <= 0.0) != (sb <= 0.0) {
            let u = sa / (sa - sb);
            out.push((a.0 + (b.0 - a.0) * u, a.1 + (b.1 - a.1) * u));
        }
    }
    out
}

fn draw_half_plane(plot: &Area<'_>, map: &Map, hp: &HalfPlane) -> Result<(), String> {
    // Work in pixels so that hatching has the same look whatever the scales.
    let q = (map.fx(hp.point.0), map.fy(hp.point.1));
    // Normal in pixel space: scale by pixels per unit (y flipped).
    let sx = map.w / (map.x.1 - map.x.0);
    let sy = map.h / (map.y.1 - map.y.0);
    let n = (hp.normal.0 / sx, -hp.normal.1 / sy);
    let nn = (n.0 * n.0 + n.1 * n.1).sqrt();
    if !(nn.is_finite() && nn > 0.0) {
        return Ok(());
    }
    let n = (n.0 / nn, n.1 / nn);
    let view = [(0.0, 0.0), (map.w, 0.0), (map.w, map.h), (0.0, map.h)];
    let solid = clip_half_plane(&view, q, n);
    if solid.len() >= 3 {
        let pts: Vec<(i32, i32)> = solid
            .iter()
            .map(|p| (p.0.round() as i32, p.1.round() as i32))
            .collect();
        plot.draw(&Polygon::new(pts, lighten(hp.color, 0.82).filled()))
            .map_err(err)?;
    }
    // The boundary within the view: the solid polygon's points on the line.
    let d = (-n.1, n.0);
    let on_line: Vec<f64> = solid
        .iter()
        .filter(|p| (n.0 * (p.0 - q.0) + n.1 * (p.1 - q.1)).abs() < 1e-6 * (map.w + map.h))
        .map(|p| d.0 * (p.0 - q.0) + d.1 * (p.1 - q.1))
        .collect();
    let (s0, s1) = on_line
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &s| {
            (a.min(s), b.max(s))
        });
    if s0 < s1 {
        let at = |s: f64| (q.0 + d.0 * s, q.1 + d.1 * s);
        let (a, b) = (at(s0), at(s1));
        // Hatching: short strokes into the solid at 45° to the boundary.
        let into = (-n.0, -n.1);
        let hatch = ((into.0 + d.0) * 0.707, (into.1 + d.1) * 0.707);
        let mut s = s0 + 6.0;
        while s < s1 {
            let p0 = at(s);
            let p1 = (p0.0 + hatch.0 * 14.0, p0.1 + hatch.1 * 14.0);
            plot.draw(&PathElement::new(
                vec![
                    (p0.0.round() as i32, p0.1.round() as i32),
                    (p1.0.round() as i32, p1.1.round() as i32),
                ],
                hp.color.stroke_width(1),
            ))
            .map_err(err)?;
            s += 12.0;
        }
        plot.draw(&PathElement::new(
            vec![
                (a.0.round() as i32, a.1.round() as i32),
                (b.0.round() as i32, b.1.round() as i32),
            ],
            hp.color.stroke_width(3),
        ))
        .map_err(err)?;
        if let Some(note) = &hp.free_side_note {
            // An arrow from the boundary into free space, a fifth of the way along the line.
            let base = at(s0 + 0.2 * (s1 - s0));
            let tip = (base.0 + n.0 * 45.0, base.1 + n.1 * 45.0);
            let ip = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
            plot.draw(&PathElement::new(
                vec![ip(base), ip(tip)],
                hp.color.stroke_width(2),
            ))
            .map_err(err)?;
            let head = [
                ip(tip),
                ip((
                    tip.0 - n.0 * 10.0 + d.0 * 5.0,
                    tip.1 - n.1 * 10.0 + d.1 * 5.0,
                )),
                ip((
                    tip.0 - n.0 * 10.0 - d.0 * 5.0,
                    tip.1 - n.1 * 10.0 - d.1 * 5.0,
                )),
            ];
            plot.draw(&Polygon::new(head.to_vec(), hp.color.filled()))
                .map_err(err)?;
            let hpos = if n.0 < -0.3 {
                HPos::Right
            } else if n.0 > 0.3 {
                HPos::Left
            } else {
                HPos::Center
            };
            let vpos = if n.1 < -0.3 {
                VPos::Bottom
            } else if n.1 > 0.3 {
                VPos::Top
            } else {
                VPos::Center
            };
            let text_at = ip((tip.0 + n.0 * 6.0, tip.1 + n.1 * 6.0));
            plot.draw(&Text::new(
                note.clone(),
                text_at,
                font(15.0).pos(Pos::new(hpos, vpos)),
            ))
            .map_err(err)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_ranges_are_widened() {
        assert_eq!(padded(0.0, 0.0, 0.05), (-1.0, 1.0));
        let (lo, hi) = padded(2.0, 2.0, 0.05);
        assert!(lo < 2.0 && hi > 2.0 && (hi - lo - 0.2).abs() < 1e-12);
        let (lo, hi) = padded(0.0, 10.0, 0.1);
        assert!((lo + 1.0).abs() < 1e-12 && (hi - 11.0).abs() < 1e-12);
        assert_eq!(padded(f64::NAN, 1.0, 0.1), (0.0, 1.0));
    }

    #[test]
    fn ticks_get_enough_decimals() {
        assert_eq!(tick_decimals(0.0, 10.0, 10), 0);
        assert!(tick_decimals(0.0, 0.01, 6) >= 3);
        assert_eq!(format_tick(-0.0, 2), "0.00");
        assert_eq!(format_tick(-1.5, 1), "\u{2212}1.5");
    }

    #[test]
    fn dashes_alternate() {
        let d = dash(&[(0, 0), (100, 0)], 10.0, 5.0);
        assert_eq!(d.len(), 7);
        assert!(d.iter().all(|s| s.len() >= 2));
    }

    #[test]
    fn half_plane_clipping_keeps_the_solid_side() {
        let view = [(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)];
        // Solid for x ≥ 8 (normal −x points to free space).
        let solid = clip_half_plane(&view, (8.0, 0.0), (-1.0, 0.0));
        assert!(solid.iter().all(|p| p.0 >= 8.0 - 1e-12));
        assert_eq!(solid.len(), 4);
    }

    #[test]
    fn segments_meet_rectangles() {
        let r = [0.0, 10.0, 0.0, 10.0];
        assert!(segment_hits((-5.0, 5.0), (15.0, 5.0), r));
        assert!(!segment_hits((-5.0, 15.0), (15.0, 15.0), r));
        assert!(segment_hits((5.0, 5.0), (5.0, 5.0), r));
    }
}
