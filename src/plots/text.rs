//! A bitmap backend whose text is laid out and rasterised here with ab_glyph and the embedded
//! font.
//!
//! plotters' own ab_glyph text drawing places every glyph at its bounding box instead of its
//! origin (it drops the left side bearing), which gives uneven letter spacing ("en d",
//! "0. 05"). Everything else is delegated to [`BitMapBackend`].

use ab_glyph::{point, Font, FontRef, GlyphId, PxScale, ScaleFont};
use plotters::prelude::{BitMapBackend, DrawingBackend};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
};

pub(crate) struct TextBackend<'a> {
    inner: BitMapBackend<'a>,
    font: FontRef<'static>,
}

/// A line of text laid out on a baseline at y = 0 starting at x = 0.
struct Layout {
    /// Glyph, x of its origin, vertical shift (px, down).
    glyphs: Vec<(GlyphId, f32, f32)>,
    width: f32,
    ascent: f32,
    descent: f32,
}

impl<'a> TextBackend<'a> {
    pub fn new(inner: BitMapBackend<'a>, font: FontRef<'static>) -> Self {
        Self { inner, font }
    }

    fn layout(&self, text: &str, size: f64) -> Layout {
        let scale = PxScale::from(size.max(1.0) as f32);
        let font = self.font.as_scaled(scale);
        // Outline bounds of a glyph placed at the origin (x0, y0, x1, y1; y down).
        let bounds = |id: GlyphId| {
            self.font
                .outline_glyph(id.with_scale_and_position(scale, point(0.0, 0.0)))
                .map(|o| {
                    let b = o.px_bounds();
                    (b.min.x, b.min.y, b.max.x, b.max.y)
                })
        };
        let x_top = bounds(font.glyph_id('x')).map_or(0.0, |b| b.1);
        let mut glyphs = Vec::with_capacity(text.len());
        let mut caret = 0.0f32;
        let mut prev: Option<GlyphId> = None;
        // The last base glyph: its position and bounds.
        let mut base: Option<(f32, (f32, f32, f32, f32))> = None;
        for c in text.chars() {
            let id = font.glyph_id(c);
            if ('\u{0300}'..='\u{036f}').contains(&c) {
                // A combining mark (no shaping here): centre it over the base glyph, raised
                // by the base's height above the x-height (the marks are drawn for lowercase).
                let (dx, dy) = match (base, bounds(id)) {
                    (Some((bx, b)), Some(m)) => {
                        let centre = bx + 0.5 * (b.0 + b.2);
                        (centre - 0.5 * (m.0 + m.2), (b.1 - x_top).min(0.0))
                    }
                    _ => (caret, 0.0),
                };
                glyphs.push((id, dx, dy));
                continue;
            }
            if let Some(p) = prev {
                caret += font.kern(p, id);
            }
            glyphs.push((id, caret, 0.0));
            base = bounds(id).map(|b| (caret, b));
            caret += font.h_advance(id);
            prev = Some(id);
        }
        Layout {
            glyphs,
            width: caret,
            ascent: font.ascent(),
            descent: font.descent(),
        }
    }
}

type Error<'a> = DrawingErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>;

impl<'a> DrawingBackend for TextBackend<'a> {
    type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), Error<'a>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), Error<'a>> {
        self.inner.present()
    }

    fn draw_pixel(&mut self, point: BackendCoord, color: BackendColor) -> Result<(), Error<'a>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), Error<'a>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), Error<'a>> {
        self.inner.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), Error<'a>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), Error<'a>> {
        let color = style.color();
        if color.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        let size = style.size();
        let layout = self.layout(text, size);
        let height = layout.ascent - layout.descent;
        let dx = match style.anchor().h_pos {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * layout.width,
            HPos::Right => -layout.width,
        };
        // Offset of the baseline below the anchor.
        let baseline = match style.anchor().v_pos {
            VPos::Top => layout.ascent,
            VPos::Center => layout.ascent - 0.5 * height,
            VPos::Bottom => layout.ascent - height,
        };
        let scale = PxScale::from(size.max(1.0) as f32);
        let transform = style.transform();
        let (w, h) = self.inner.get_size();
        let mut pixels: Vec<(i32, i32, f32)> = Vec::new();
        for &(id, x, shift) in &layout.glyphs {
            let glyph = id.with_scale_and_position(scale, point(x + dx, baseline + shift));
            if let Some(outline) = self.font.outline_glyph(glyph) {
                let b = outline.px_bounds();
                let (x0, y0) = (b.min.x as i32, b.min.y as i32);
                outline.draw(|gx, gy, c| {
                    if c > 0.004 {
                        pixels.push((x0 + gx as i32, y0 + gy as i32, c));
                    }
                });
            }
        }
        for (x, y, c) in pixels {
            let (tx, ty) = transform.transform(x, y);
            let (px, py) = (pos.0 + tx, pos.1 + ty);
            if px >= 0 && py >= 0 && (px as u32) < w && (py as u32) < h {
                self.inner.draw_pixel(
                    (px, py),
                    BackendColor {
                        alpha: color.alpha * c.min(1.0) as f64,
                        rgb: color.rgb,
                    },
                )?;
            }
        }
        Ok(())
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), Error<'a>> {
        let layout = self.layout(text, style.size());
        Ok((
            layout.width.ceil().max(0.0) as u32,
            (layout.ascent - layout.descent).ceil().max(0.0) as u32,
        ))
    }
}
