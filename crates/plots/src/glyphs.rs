//! A bitmap backend whose text keeps each glyph's side bearings.
//!
//! plotters' `ab_glyph` text draws every glyph's ink flush at the pen
//! position, dropping the glyph's left side bearing: a narrow glyph in a
//! wide advance ("1") then hugs its left neighbour and leaves a gap on its
//! right, so that "120" reads "12 0" and "-150" "-15 0". The font's
//! bearings are not exposed through plotters, so each glyph is drawn alone
//! and centred in its advance, which DejaVu Sans's glyphs are to within a
//! few hundredths of an em (under half a pixel at label sizes).

use plotters::prelude::*;
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform,
};

/// `DB` with its text drawn glyph by glyph.
pub(crate) struct Glyphs<DB>(pub DB);

impl<DB: DrawingBackend> DrawingBackend for Glyphs<DB> {
    type ErrorType = DB::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.0.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        self.0.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        self.0.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        self.0.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        self.0.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        self.0.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        self.0.blit_bitmap(pos, (iw, ih), src)
    }

    /// As plotters' own `draw_text` (anchor, rotation), but each glyph's
    /// ink centred in its advance.
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let font = |e| DrawingErrorKind::FontError(Box::new(e));
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let ((min_x, min_y), (max_x, max_y)) = style.layout_box(text).map_err(font)?;
        let (width, height) = (max_x - min_x, max_y - min_y);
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
        let transform: FontTransform = style.transform();
        let (w, h) = self.get_size();
        // The pen position after each prefix, from the whole prefix's
        // layout (its kerning, one rounding).
        let advance = |prefix: &str| style.layout_box(prefix).map(|((x0, _), (x1, _))| x1 - x0);
        let mut ink = Vec::new();
        for (at, c) in text.char_indices() {
            let end = at + c.len_utf8();
            let (pen, next) = (
                advance(&text[..at]).map_err(font)?,
                advance(&text[..end]).map_err(font)?,
            );
            ink.clear();
            style
                .draw(&text[at..end], (0, 0), |x, y, colour| {
                    ink.push((x, y, colour));
                    Ok::<(), ()>(())
                })
                .map_err(font)?
                .ok();
            let ink_width = ink.iter().map(|p| p.0 + 1).max().unwrap_or(0);
            let offset = pen + (next - pen - ink_width) / 2;
            for &(x, y, colour) in &ink {
                let (x, y) = transform.transform(x + offset + dx - min_x, y + dy - min_y);
                let (x, y) = (pos.0 + x, pos.1 + y);
                if x >= 0 && y >= 0 && x < w as i32 && y < h as i32 {
                    self.0.draw_pixel((x, y), colour)?;
                }
            }
        }
        Ok(())
    }
}
