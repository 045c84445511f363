//! Text for the PNG backend, set glyph by glyph with each glyph's own side bearing.
//!
//! plotters 0.3.7 rasterizes `ab_glyph` text by placing every glyph's bounding box at the pen
//! position, dropping its left side bearing: letters sit unevenly ("ah ead") and combining
//! dots land beside their letter instead of over it. This wrapper keeps every drawing
//! operation of the inner backend and replaces only `draw_text`, with the same advance
//! widths, kerning and layout box as plotters' own estimate, so the layout of a figure does
//! not change — only where the ink of each glyph lands.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, BackendTextStyle};
use plotters_backend::{DrawingBackend, DrawingErrorKind};

/// A backend that draws text itself and everything else through `inner`.
pub(crate) struct Typeset<DB> {
    inner: DB,
    font: FontRef<'static>,
    /// Distance from the top of plotters' layout box to the baseline, as a fraction of the
    /// nominal text size: the box is `size / 1.24` high and the capitals-to-descenders span
    /// is centred in it.
    baseline_frac: f32,
}

impl<DB: DrawingBackend> Typeset<DB> {
    /// Wraps `inner`, setting text in `font`; `None` if the font cannot be read.
    pub(crate) fn new(inner: DB, font_ttf: &'static [u8]) -> Option<Typeset<DB>> {
        let font = FontRef::try_from_slice(font_ttf).ok()?;
        // In units of the px scale (ascent − descent = 1).
        let scaled = font.as_scaled(PxScale::from(1.0));
        let cap = font
            .outline_glyph(font.glyph_id('H').with_scale(1.0))
            .map(|g| -g.px_bounds().min.y)
            .unwrap_or_else(|| scaled.ascent());
        let descent = -scaled.descent();
        let box_h = 1.0 / 1.24;
        Some(Typeset {
            inner,
            font,
            baseline_frac: box_h / 2.0 + (cap - descent) / 2.0,
        })
    }
}

impl<DB: DrawingBackend> DrawingBackend for Typeset<DB> {
    type ErrorType = DB::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let size = style.size() as f32;
        let font = self.font.as_scaled(PxScale::from(size));
        // Pen positions exactly as plotters' layout estimate advances them.
        let mut glyphs = Vec::with_capacity(text.len());
        let mut pen = 0.0_f32;
        let mut prev = None;
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                pen += font.kern(p, id);
            }
            glyphs.push((c, id, pen));
            pen += font.h_advance(id);
            prev = Some(id);
        }
        let width = pen as i32;
        let height = (f64::from(size) / 1.24) as i32;
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let baseline = self.baseline_frac * size;
        let trans = style.transform();
        let (w, h) = self.get_size();
        // Top of a lower-case letter: combining marks are drawn for letters this tall.
        let x_top = self
            .font
            .outline_glyph(
                font.glyph_id('x')
                    .with_scale_and_position(size, point(0.0, baseline)),
            )
            .map_or(baseline, |g| g.px_bounds().min.y);
        let gap = 0.04 * size;
        let mut pixels = Vec::new();
        let mut base: Option<ab_glyph::Rect> = None;
        for (c, id, x) in glyphs {
            let glyph = id.with_scale_and_position(size, point(x, baseline));
            let Some(outline) = self.font.outline_glyph(glyph) else {
                continue;
            };
            let b = outline.px_bounds();
            // Without the font's mark-positioning table, centre a combining mark over its
            // letter and lift it above letters taller than an `x` (θ, not φ).
            let (sx, sy) = match (is_combining_mark(c), base) {
                (true, Some(letter)) => (
                    (letter.min.x + letter.max.x - b.min.x - b.max.x) / 2.0,
                    (letter.min.y - x_top - gap).min(0.0),
                ),
                _ => {
                    base = Some(b);
                    (0.0, 0.0)
                }
            };
            let (ox, oy) = ((b.min.x + sx).round() as i32, (b.min.y + sy).round() as i32);
            outline.draw(|gx, gy, coverage| {
                let lx = ox + gx as i32 + dx;
                let ly = oy + gy as i32 + dy;
                pixels.push((trans.transform(lx, ly), coverage));
            });
        }
        for ((x, y), coverage) in pixels {
            let (x, y) = (pos.0 + x, pos.1 + y);
            if coverage > 0.0 && x >= 0 && y >= 0 && (x as u32) < w && (y as u32) < h {
                self.inner.draw_pixel(
                    (x, y),
                    BackendColor {
                        alpha: color.alpha * f64::from(coverage.min(1.0)),
                        rgb: color.rgb,
                    },
                )?;
            }
        }
        Ok(())
    }
}

/// Combining diacritical marks (U+0300–U+036F), such as the dots of `θ̇` and `θ̈`.
fn is_combining_mark(c: char) -> bool {
    ('\u{300}'..='\u{36f}').contains(&c)
}
