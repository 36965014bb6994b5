//! Fast paths for the marks a big map has by the hundred thousand: thin straight lines (the
//! detection lines, the no-echo ticks) and small filled discs (the particles).
//!
//! tiny-skia builds one path of all of them and fills its stroke outline with coverage
//! accumulated per scanline: exact, but about 120 µs per detection line on a 1200×900 map, so
//! 100,000 particles took 12 s to draw. Here each line is drawn straight into the pixels with
//! Xiaolin Wu's anti-aliased algorithm and each disc is stamped from its distance field, both
//! blended source-over onto the (always opaque) map. Where many lines cross (near the sensor)
//! their alphas add up as they would on paper, where tiny-skia's single path drew their union;
//! everything else looks the same (a test compares the two).

use tiny_skia::Pixmap;

/// Lines up to this width (device px) take the fast path.
pub const MAX_LINE_WIDTH: f32 = 3.0;
/// Discs up to this radius (device px) take the fast path (particles, centroids, rings).
pub const MAX_DISC_RADIUS: f32 = 40.0;

/// The pixels as premultiplied RGBA, with the map's size.
struct Canvas<'a> {
    data: &'a mut [u8],
    w: i32,
    h: i32,
}

impl Canvas<'_> {
    /// Blends `colour` (straight RGB) at opacity `a` (0–1) onto pixel `(x, y)`, if inside.
    #[inline]
    fn blend(&mut self, x: i32, y: i32, colour: [u8; 4], a: f32) {
        if x < 0 || y < 0 || x >= self.w || y >= self.h || a <= 0.0 {
            return;
        }
        // Integer source-over in 1/256ths: exact enough for 8-bit channels, and fast.
        let a = (a.min(1.0) * 256.0) as i32;
        let k = ((y * self.w + x) * 4) as usize;
        if let Some(px) = self.data.get_mut(k..k + 4) {
            for c in 0..3 {
                let d = i32::from(px[c]);
                px[c] = (d + (((i32::from(colour[c]) - d) * a + 128) >> 8)) as u8;
            }
            let d = i32::from(px[3]);
            px[3] = (d + (((255 - d) * a + 128) >> 8)) as u8;
        }
    }
}

/// Draws anti-aliased straight segments of `width` device px (≤ [`MAX_LINE_WIDTH`]).
pub fn lines(pixmap: &mut Pixmap, paths: &[Vec<(f32, f32)>], colour: [u8; 4], alpha: f32, width: f32) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let mut c = Canvas { data: pixmap.data_mut(), w, h };
    // A wider line is drawn as parallel hairlines one pixel apart, sharing the alpha.
    let strands = width.ceil().max(1.0) as i32;
    let each = alpha * (width / strands as f32).min(1.0);
    for path in paths {
        for seg in path.windows(2) {
            let ((x0, y0), (x1, y1)) = (seg[0], seg[1]);
            let (dx, dy) = (x1 - x0, y1 - y0);
            let len = (dx * dx + dy * dy).sqrt();
            let (nx, ny) = if len > 0.0 { (-dy / len, dx / len) } else { (0.0, 0.0) };
            for s in 0..strands {
                let off = s as f32 - (strands - 1) as f32 / 2.0;
                wu(&mut c, x0 + nx * off, y0 + ny * off, x1 + nx * off, y1 + ny * off, colour, each);
            }
        }
    }
}

/// Xiaolin Wu's line from `(x0, y0)` to `(x1, y1)` (pixel centres at integer + 0.5).
fn wu(c: &mut Canvas, x0: f32, y0: f32, x1: f32, y1: f32, colour: [u8; 4], a: f32) {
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
    let mut start = x0.round().max(-1.0);
    let mut end = x1.round().min(major as f32);
    if gradient != 0.0 {
        let (a_, b_) = (x0 + (-1.0 - y0) / gradient, x0 + (minor as f32 - y0) / gradient);
        let (lo, hi) = if a_ < b_ { (a_, b_) } else { (b_, a_) };
        start = start.max(lo.floor());
        end = end.min(hi.ceil());
    } else if !(-1.0..=minor as f32).contains(&y0) {
        return;
    }
    // All inputs are finite here, so the bounds are numbers.
    if start > end {
        return;
    }
    let rgb = [i32::from(colour[0]), i32::from(colour[1]), i32::from(colour[2])];
    let scale = a.min(1.0) * 256.0;
    let (w, h) = (c.w, c.h);
    let data = &mut *c.data;
    let mut put = |major_i: i32, minor_i: i32, v: f32| {
        let (px, py) = if steep { (minor_i, major_i) } else { (major_i, minor_i) };
        if px < 0 || py < 0 || px >= w || py >= h {
            return;
        }
        let alpha = (v * scale) as i32;
        if alpha <= 0 {
            return;
        }
        let k = ((py * w + px) * 4) as usize;
        if let Some(p) = data.get_mut(k..k + 4) {
            for ch in 0..3 {
                let d = i32::from(p[ch]);
                p[ch] = (d + (((rgb[ch] - d) * alpha + 128) >> 8)) as u8;
            }
            let d = i32::from(p[3]);
            p[3] = (d + (((255 - d) * alpha + 128) >> 8)) as u8;
        }
    };
    let mut x = start;
    let mut y = y0 + gradient * (x - x0);
    while x <= end {
        // The ends are cut to the segment's extent (half a pixel at each end).
        let cover = ((x + 0.5).min(x1 + 0.5) - (x - 0.5).max(x0 - 0.5)).min(1.0);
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

/// Stamps anti-aliased discs of `radius` device px (≤ [`MAX_DISC_RADIUS`]): filled with
/// `colour` if `filled`, then ringed with `outline` (colour, width) if given, as tiny-skia
/// strokes an outline: centred on the rim.
pub fn discs(
    pixmap: &mut Pixmap,
    centres: &[(f32, f32)],
    radius: f32,
    colour: [u8; 4],
    alpha: f32,
    filled: bool,
    outline: Option<([u8; 4], f32)>,
) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let mut c = Canvas { data: pixmap.data_mut(), w, h };
    let ring = outline.map_or(0.0, |(_, w)| w / 2.0);
    let reach = (radius + ring + 1.0).ceil() as i32;
    for &(cx, cy) in centres {
        if !(cx.is_finite() && cy.is_finite()) {
            continue;
        }
        let (ix, iy) = (cx.floor() as i32, cy.floor() as i32);
        if ix + reach < 0 || iy + reach < 0 || ix - reach >= w || iy - reach >= h {
            continue;
        }
        for y in iy - reach..=iy + reach {
            for x in ix - reach..=ix + reach {
                let (px, py) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                let d = (px * px + py * py).sqrt();
                if filled {
                    let cover = (radius + 0.5 - d).clamp(0.0, 1.0);
                    if cover > 0.0 {
                        c.blend(x, y, colour, alpha * cover);
                    }
                }
                if let Some((rc, w)) = outline {
                    let cover = (w / 2.0 + 0.5 - (d - radius).abs()).clamp(0.0, 1.0).min(w);
                    if cover > 0.0 {
                        c.blend(x, y, rc, alpha * cover);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn canvas(w: u32, h: u32) -> Pixmap {
        let mut pm = Pixmap::new(w, h).expect("size");
        pm.fill(tiny_skia::Color::from_rgba8(0, 0, 0, 255));
        pm
    }

    fn at(pm: &Pixmap, x: u32, y: u32) -> u8 {
        pm.pixel(x, y).map_or(0, |p| p.red())
    }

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

    #[test]
    fn a_disc_matches_tiny_skia_closely() {
        let mut fast = canvas(30, 30);
        discs(&mut fast, &[(15.0, 15.0)], 4.0, [255, 255, 255, 255], 1.0, true, None);
        let mut exact = canvas(30, 30);
        let mut pb = tiny_skia::PathBuilder::new();
        pb.push_circle(15.0, 15.0, 4.0);
        let mut paint = tiny_skia::Paint::default();
        paint.set_color_rgba8(255, 255, 255, 255);
        paint.anti_alias = true;
        let path = pb.finish().expect("circle");
        exact.fill_path(&path, &paint, tiny_skia::FillRule::Winding, tiny_skia::Transform::identity(), None);
        let (mut sum_fast, mut sum_exact) = (0u32, 0u32);
        for y in 0..30 {
            for x in 0..30 {
                let (a, b) = (at(&fast, x, y), at(&exact, x, y));
                assert!(a.abs_diff(b) <= 90, "({x}, {y}): {a} vs {b}");
                sum_fast += u32::from(a);
                sum_exact += u32::from(b);
            }
        }
        // The same ink overall, within 3 %.
        assert!((f64::from(sum_fast) / f64::from(sum_exact) - 1.0).abs() < 0.03, "{sum_fast} vs {sum_exact}");
    }

    #[test]
    fn a_ring_matches_tiny_skias_stroke_closely() {
        let mut fast = canvas(40, 40);
        discs(&mut fast, &[(20.0, 20.0)], 10.0, [0; 4], 1.0, false, Some(([255, 255, 255, 255], 2.0)));
        let mut exact = canvas(40, 40);
        let mut pb = tiny_skia::PathBuilder::new();
        pb.push_circle(20.0, 20.0, 10.0);
        let mut paint = tiny_skia::Paint::default();
        paint.set_color_rgba8(255, 255, 255, 255);
        paint.anti_alias = true;
        let stroke = tiny_skia::Stroke { width: 2.0, ..tiny_skia::Stroke::default() };
        let path = pb.finish().expect("circle");
        exact.stroke_path(&path, &paint, &stroke, tiny_skia::Transform::identity(), None);
        let ink = |pm: &Pixmap| {
            (0..40).flat_map(|y| (0..40).map(move |x| (x, y))).map(|(x, y)| u32::from(at(pm, x, y))).sum::<u32>()
        };
        let (a, b) = (ink(&fast), ink(&exact));
        assert!((f64::from(a) / f64::from(b) - 1.0).abs() < 0.05, "{a} vs {b}");
        assert_eq!(at(&fast, 20, 20), 0, "hollow");
    }
}
