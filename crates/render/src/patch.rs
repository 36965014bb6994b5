//! Patches of opacity: what thin lines leave on a small patch, worked out once and stamped
//! many times (a map's labels: the same few glyphs a thousand times; see [`crate::font`]).
//!
//! Drawing a glyph's strokes costs a Wu line per stroke; stamping its patch is a blend per inked
//! pixel, with no geometry at all. The patch holds the opacity the strokes leave in white over
//! black (as [`crate::wu::lines`] would blend them), so a stamp in any opaque colour is the
//! strokes drawn in that colour, up to the rounding of one blend.

use tiny_skia::Pixmap;

use crate::blend::{Canvas, Packed};
use crate::wu::segments_on;

/// A patch of opacities (0–256) made by [`Patch::of_lines`].
#[derive(Clone)]
pub(crate) struct Patch {
    w: i32,
    opacity: Vec<u16>,
    /// Per row, the inked pixels' span `first..end`.
    spans: Vec<(u16, u16)>,
}

impl Patch {
    /// What thin lines leave on a `w` × `h` patch: each pixel's opacity (0–256) after the
    /// segments are drawn one over another at `alpha`, as [`crate::wu::lines`] would draw them
    /// in an opaque colour. Kept, such a patch is stamped many times by [`Patch::stamp`] (a
    /// label's glyphs: a map draws the same few digits a thousand times). Each row also gives
    /// the span of its inked pixels.
    pub(crate) fn of_lines(
        w: i32,
        h: i32,
        segments: impl Iterator<Item = ((f32, f32), (f32, f32))>,
        alpha: f32,
        width: f32,
    ) -> Patch {
        let (w, h) = (w.max(0), h.max(0));
        let mut data = vec![0u8; (w * h * 4) as usize];
        segments_on(&mut Canvas { data: &mut data, w, h }, segments, [255; 4], alpha, width);
        // White over black: the red channel is 255 × the opacity.
        let opacity: Vec<u16> = data.chunks_exact(4).map(|p| ((u32::from(p[0]) * 256 + 127) / 255) as u16).collect();
        let spans = opacity
            .chunks_exact(w.max(1) as usize)
            .map(|row| match (row.iter().position(|&a| a > 0), row.iter().rposition(|&a| a > 0)) {
                (Some(first), Some(last)) => (first as u16, last as u16 + 1),
                _ => (0, 0),
            })
            .collect();
        Patch { w, opacity, spans }
    }

    /// Blends the opaque `colour` at the patch's opacities onto the pixmap, the patch's top left
    /// corner at pixel `(x, y)`; clipped to the pixmap.
    pub(crate) fn stamp(&self, pixmap: &mut Pixmap, x: i32, y: i32, colour: [u8; 4]) {
        let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
        let src = Packed::of(colour);
        let mut c = Canvas { data: pixmap.data_mut(), w, h };
        for (row, &(first, end)) in self.spans.iter().enumerate() {
            let at = row * self.w as usize;
            if let Some(opacities) = self.opacity.get(at + usize::from(first)..at + usize::from(end)) {
                c.blend_row(x + i32::from(first), y + row as i32, src, opacities);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::canvas;

    #[test]
    fn a_stamped_patch_is_its_lines_drawn_in_place() {
        // At a whole-pixel offset a stamp is the same blend as drawing the lines there.
        let segments = [((2.0, 3.5), (15.0, 9.25)), ((15.0, 9.25), (4.5, 14.0))];
        let patch = Patch::of_lines(20, 18, segments.into_iter(), 0.7, 1.4);
        let colour = [240, 200, 90, 255];
        let mut stamped = canvas(40, 30);
        patch.stamp(&mut stamped, 11, 7, colour);
        let mut direct = canvas(40, 30);
        let moved: Vec<Vec<(f32, f32)>> =
            segments.iter().map(|&((a, b), (c, d))| vec![(a + 11.0, b + 7.0), (c + 11.0, d + 7.0)]).collect();
        crate::wu::lines(&mut direct, &moved, colour, 0.7, 1.4);
        let worst = stamped.data().iter().zip(direct.data()).map(|(a, b)| a.abs_diff(*b)).max();
        assert!(worst.is_some_and(|d| d <= 1), "{worst:?}");
        // Clipped at every edge, never wrapped.
        let mut edge = canvas(10, 10);
        patch.stamp(&mut edge, -8, -5, colour);
        patch.stamp(&mut edge, 7, 8, colour);
        assert!(edge.pixels().iter().any(|p| p.red() > 0));
    }
}
