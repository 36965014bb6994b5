//! Thin straight lines (the detection lines, the no-echo ticks, the grid, the labels' strokes)
//! drawn straight into the pixels with Xiaolin Wu's anti-aliased algorithm.
//!
//! tiny-skia builds one path of all of a mark's lines and fills its stroke outline with coverage
//! accumulated per scanline: exact, but about 120 µs per detection line on a 1200×900 map, so
//! 100,000 particles took 12 s to draw. Here each line costs only the pixels it crosses,
//! blended source-over onto the (always opaque) map. Where many lines cross (near the sensor)
//! their alphas add up as they would on paper, where tiny-skia's single path drew their union;
//! everything else looks the same. Wider lines (past [`MAX_LINE_WIDTH`]) go to
//! [`crate::stroke`].

use tiny_skia::Pixmap;

use crate::blend::{greater, lesser, mix, Canvas, Packed};

/// Lines up to this width (device px) take the fast path.
pub(crate) const MAX_LINE_WIDTH: f32 = 3.0;

/// Draws anti-aliased straight segments of `width` device px (≤ [`MAX_LINE_WIDTH`]).
pub(crate) fn lines(pixmap: &mut Pixmap, paths: &[Vec<(f32, f32)>], colour: [u8; 4], alpha: f32, width: f32) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let mut c = Canvas { data: pixmap.data_mut(), w, h };
    let segments = paths.iter().flat_map(|path| path.windows(2).map(|seg| (seg[0], seg[1])));
    segments_on(&mut c, segments, colour, alpha, width);
}

/// [`lines`]' segments, given one by one, onto `c`.
pub(crate) fn segments_on(
    c: &mut Canvas,
    segments: impl Iterator<Item = ((f32, f32), (f32, f32))>,
    colour: [u8; 4],
    alpha: f32,
    width: f32,
) {
    // A wider line is drawn as parallel hairlines one pixel apart, sharing the alpha.
    let strands = width.ceil().max(1.0) as i32;
    let each = alpha * (width / strands as f32).min(1.0);
    for ((x0, y0), (x1, y1)) in segments {
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len = (dx * dx + dy * dy).sqrt();
        let (nx, ny) = if len > 0.0 { (-dy / len, dx / len) } else { (0.0, 0.0) };
        for s in 0..strands {
            let off = s as f32 - (strands - 1) as f32 / 2.0;
            wu(c, x0 + nx * off, y0 + ny * off, x1 + nx * off, y1 + ny * off, colour, each);
        }
    }
}

/// Xiaolin Wu's line from `(x0, y0)` to `(x1, y1)` (pixel centres at integer + 0.5).
pub(crate) fn wu(c: &mut Canvas, x0: f32, y0: f32, x1: f32, y1: f32, colour: [u8; 4], a: f32) {
    if !(x0.is_finite() && y0.is_finite() && x1.is_finite() && y1.is_finite()) {
        return;
    }
    // Pixel (i, j) covers [i, i+1) × [j, j+1); Wu works with centres on the integers.
    let (mut x0, mut y0, mut x1, mut y1) = (x0 - 0.5, y0 - 0.5, x1 - 0.5, y1 - 0.5);
    let steep = (y1 - y0).abs() > (x1 - x0).abs();
    if steep {
        std::mem::swap(&mut x0, &mut y0);
        std::mem::swap(&mut x1, &mut y1);
    }
    if x0 > x1 {
        std::mem::swap(&mut x0, &mut x1);
        std::mem::swap(&mut y0, &mut y1);
    }
    let gradient = if x1 - x0 == 0.0 { 1.0 } else { (y1 - y0) / (x1 - x0) };
    // Clip the run to the canvas: along the major axis, and to where the minor coordinate is
    // on the canvas (a detection line from an off-screen sensor costs nothing off-screen).
    let (major, minor) = if steep { (c.h, c.w) } else { (c.w, c.h) };
    // Nearest pixels, ties up (`round` is a call in wasm; ties differ from it only below zero,
    // off the canvas).
    let mut start = greater((x0 + 0.5).floor(), -1.0);
    let mut end = lesser((x1 + 0.5).floor(), major as f32);
    // A segment whose ends are both a pixel inside the canvas across the run (a label, most
    // grid lines) reaches the edges at least a pixel past its own ends (|gradient| ≤ 1), where
    // the bounds above already are: the two divisions are skipped, the run is the same.
    let within = |y: f32| (0.0..=minor as f32 - 1.0).contains(&y);
    if gradient != 0.0 && !(within(y0) && within(y1)) {
        let (a_, b_) = (x0 + (-1.0 - y0) / gradient, x0 + (minor as f32 - y0) / gradient);
        let (lo, hi) = if a_ < b_ { (a_, b_) } else { (b_, a_) };
        start = start.max(lo.floor());
        end = end.min(hi.ceil());
    } else if gradient == 0.0 && !(-1.0..=minor as f32).contains(&y0) {
        return;
    }
    // All inputs are finite here, so the bounds are numbers.
    if start > end {
        return;
    }
    let src = Packed::of(colour);
    let scale = a.min(1.0) * 256.0;
    let (w, h) = (c.w, c.h);
    let data = &mut *c.data;
    let mut put = |major_i: i32, minor_i: i32, v: f32| {
        let (px, py) = if steep { (minor_i, major_i) } else { (major_i, minor_i) };
        if px < 0 || py < 0 || px >= w || py >= h {
            return;
        }
        let alpha = (v * scale + 0.5) as u32;
        if alpha == 0 {
            return;
        }
        let k = ((py * w + px) * 4) as usize;
        if let Some(p) = data.get_mut(k..) {
            mix(p, src, alpha);
        }
    };
    let mut x = start;
    let mut y = y0 + gradient * (x - x0);
    while x <= end {
        // The ends are cut to the segment's extent (half a pixel at each end).
        let cover = lesser(lesser(x + 0.5, x1 + 0.5) - greater(x - 0.5, x0 - 0.5), 1.0);
        if cover > 0.0 {
            let base = y.floor();
            let f = y - base;
            put(x as i32, base as i32, (1.0 - f) * cover);
            put(x as i32, base as i32 + 1, f * cover);
        }
        x += 1.0;
        y += gradient;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testing::{at, canvas};

    #[test]
    fn a_line_covers_its_pixels_and_no_others() {
        let mut pm = canvas(40, 20);
        lines(&mut pm, &[vec![(5.0, 10.5), (35.0, 10.5)]], [255, 255, 255, 255], 1.0, 1.0);
        for x in 6..35 {
            assert_eq!(at(&pm, x, 10), 255, "x {x}");
            assert_eq!(at(&pm, x, 9), 0);
            assert_eq!(at(&pm, x, 11), 0);
        }
        assert_eq!(at(&pm, 2, 10), 0);
        assert_eq!(at(&pm, 38, 10), 0);
        // Half a pixel off: split between two rows.
        let mut pm = canvas(40, 20);
        lines(&mut pm, &[vec![(5.0, 10.0), (35.0, 10.0)]], [255, 255, 255, 255], 1.0, 1.0);
        assert!((120..=135).contains(&at(&pm, 20, 9)) && (120..=135).contains(&at(&pm, 20, 10)));
    }

    #[test]
    fn a_steep_line_and_off_canvas_lines_are_safe() {
        let mut pm = canvas(20, 40);
        lines(&mut pm, &[vec![(10.5, 2.0), (10.5, 38.0)]], [255, 0, 0, 255], 0.5, 1.0);
        assert!((120..=135).contains(&at(&pm, 10, 20)));
        lines(
            &mut pm,
            &[vec![(-1e6, -5.0), (1e6, 1e6)], vec![(f32::NAN, 0.0), (3.0, 3.0)]],
            [255, 0, 0, 255],
            1.0,
            2.5,
        );
    }
}
