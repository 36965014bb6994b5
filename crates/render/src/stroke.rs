//! Wide strokes and large discs, drawn from each pixel's distance to the shape.
//!
//! The fast paths ([`crate::wu`], [`crate::disc`]) draw thin lines and small discs: nearly every mark of a map. What
//! is left is a few marks a frame: the live sweep line and the true outlines on high-density
//! screens, labels at projector sizes, centroid discs when zoomed far in. They used to go
//! through tiny-skia's general path rasteriser, which was a sixth of the page's module for
//! those few marks. Here a pixel's coverage comes from the distance between its centre and the
//! nearest point of the shape: fully covered inside, with a one-pixel ramp across the edge
//! (for a straight edge, the area of the pixel it covers). A mark's segments and circles are
//! combined by taking each pixel's largest coverage, so a path's joins, round caps and
//! self-overlaps are inked once, as a stroked path's are. Only the rows and columns a shape can
//! reach are visited, so the cost follows the ink, not the canvas.

use tiny_skia::Pixmap;

use crate::blend::Canvas;

/// Coverage of one mark, gathered before it is blended once: one buffer the size of the pixmap,
/// reused from mark to mark (and, held by a [`crate::Rasterizer`], from frame to frame). A mark
/// leaves it all zeros; a pixmap of another size refits it.
#[derive(Clone, Default)]
pub(crate) struct Coverage {
    w: i32,
    h: i32,
    /// Per pixel, in 255ths (a byte a pixel: a quarter of the pixmap's size at most).
    cov: Vec<u8>,
    /// Per row, the columns touched (`start..end`; empty when `start >= end`).
    spans: Vec<(i32, i32)>,
}

impl Coverage {
    /// The size of pixmap the buffer is fitted to.
    pub(crate) fn size(&self) -> (i32, i32) {
        (self.w, self.h)
    }

    fn fit(&mut self, w: i32, h: i32) {
        if (self.w, self.h) != (w, h) {
            self.w = w;
            self.h = h;
            self.cov = vec![0; (w.max(0) as usize) * (h.max(0) as usize)];
            self.spans = vec![(i32::MAX, i32::MIN); h.max(0) as usize];
        }
    }

    /// The rows `[y0, y1)` clipped to the canvas, from a shape's extent in y.
    fn rows(&self, top: f32, bottom: f32) -> std::ops::Range<i32> {
        let y0 = (top - 0.5).floor().max(0.0);
        let y1 = (bottom + 0.5).ceil().min(self.h as f32);
        if y0.is_nan() || y1.is_nan() || y0 >= y1 {
            return 0..0;
        }
        y0 as i32..y1 as i32
    }

    /// Raises row `y`'s coverage over the pixels whose centres lie in `[lo, hi]` to `f(x, y)`,
    /// with `x` and `y` the pixel centre.
    fn row(&mut self, y: i32, lo: f32, hi: f32, f: impl Fn(f32, f32) -> f32) {
        let x0 = (lo - 0.5).ceil().max(0.0);
        let x1 = ((hi - 0.5).floor() + 1.0).min(self.w as f32);
        if x0.is_nan() || x1.is_nan() || x0 >= x1 || y < 0 || y >= self.h {
            return;
        }
        let (x0, x1) = (x0 as i32, x1 as i32);
        let base = (y * self.w) as usize;
        let cy = y as f32 + 0.5;
        for x in x0..x1 {
            let c = (f(x as f32 + 0.5, cy).clamp(0.0, 1.0) * 255.0 + 0.5) as u8;
            if let Some(slot) = self.cov.get_mut(base + x as usize) {
                *slot = (*slot).max(c);
            }
        }
        if let Some(span) = self.spans.get_mut(y as usize) {
            *span = (span.0.min(x0), span.1.max(x1));
        }
    }

    /// Blends the gathered coverage in `colour` at opacity `alpha` and clears it.
    fn flush(&mut self, data: &mut [u8], colour: [u8; 4], alpha: f32) {
        let w = self.w.max(0) as usize;
        let mut c = Canvas { data, w: self.w, h: self.h };
        for (y, span) in self.spans.iter_mut().enumerate() {
            let (x0, x1) = std::mem::replace(span, (i32::MAX, i32::MIN));
            if x0 >= x1 {
                continue;
            }
            let Some((line, on)) = c.row(x0, y as i32, (x1 - x0) as usize) else { continue };
            let first = y * w + x0 as usize;
            let Some(row) = self.cov.get_mut(first + on.start..first + on.end) else { continue };
            for (px, slot) in line.chunks_exact_mut(4).zip(row) {
                let c = std::mem::take(slot);
                if c > 0 {
                    over(px, colour, f32::from(c) / 255.0 * alpha);
                }
            }
        }
    }
}

/// Source-over of the opaque `colour` at opacity `a` onto a premultiplied RGBA pixel, rounded.
fn over(px: &mut [u8], colour: [u8; 4], a: f32) {
    let a = (a.clamp(0.0, 1.0) * 255.0 + 0.5) as u32;
    let keep = 255 - a;
    for (d, s) in px.iter_mut().zip([colour[0], colour[1], colour[2], 255]) {
        *d = ((u32::from(s) * a + u32::from(*d) * keep + 127) / 255) as u8;
    }
}

/// Runs `draw` on the coverage buffer `cov` fitted to `pixmap`, then blends what it gathered.
fn with_coverage(
    pixmap: &mut Pixmap,
    cov: &mut Coverage,
    colour: [u8; 4],
    alpha: f32,
    draw: impl FnOnce(&mut Coverage),
) {
    cov.fit(pixmap.width() as i32, pixmap.height() as i32);
    draw(cov);
    cov.flush(pixmap.data_mut(), colour, alpha);
}

/// The x extent `[lo, hi]`, on the horizontal line `y`, of the points within `r` of the segment
/// from `a` to `b` (a capsule: convex, so the extent is one interval), or `None`.
fn capsule_row(a: (f32, f32), b: (f32, f32), r: f32, y: f32) -> Option<(f32, f32)> {
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    let mut take = |l: f32, h: f32| {
        if l <= h {
            lo = lo.min(l);
            hi = hi.max(h);
        }
    };
    // The round ends.
    for (cx, cy) in [a, b] {
        let dy = y - cy;
        if dy.abs() <= r {
            let half = (r * r - dy * dy).max(0.0).sqrt();
            take(cx - half, cx + half);
        }
    }
    // The band along the segment: within `r` of its line, and projecting inside it.
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len = (dx * dx + dy * dy).sqrt();
    if len > 0.0 {
        let (ux, uy) = (dx / len, dy / len);
        // Across: |(p - a) × u| <= r, i.e. |(x - ax)·uy − (y − ay)·ux| <= r.
        // Along: 0 <= (x − ax)·ux + (y − ay)·uy <= len.
        let ry = y - a.1;
        let mut band = (f32::NEG_INFINITY, f32::INFINITY);
        let mut clip = |k: f32, c: f32, min: f32, max: f32| {
            // min <= k·(x − ax) + c <= max
            if k.abs() < 1e-12 {
                if c < min || c > max {
                    band = (1.0, 0.0);
                }
            } else {
                let (p, q) = ((min - c) / k, (max - c) / k);
                band = (band.0.max(p.min(q) + a.0), band.1.min(p.max(q) + a.0));
            }
        };
        clip(uy, -ry * ux, -r, r);
        clip(ux, ry * uy, 0.0, len);
        take(band.0, band.1);
    }
    (lo <= hi).then_some((lo, hi))
}

/// The distance from `p` to the segment from `a` to `b`.
fn segment_distance(p: (f32, f32), a: (f32, f32), b: (f32, f32)) -> f32 {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    let (ex, ey) = (p.0 - (a.0 + t * dx), p.1 - (a.1 + t * dy));
    (ex * ex + ey * ey).sqrt()
}

fn finite(p: (f32, f32)) -> bool {
    p.0.is_finite() && p.1.is_finite()
}

/// Strokes polylines `width` px wide with round caps and joins, gathering coverage in `cov`.
pub(crate) fn polylines(
    pixmap: &mut Pixmap,
    cov: &mut Coverage,
    paths: &[Vec<(f32, f32)>],
    colour: [u8; 4],
    alpha: f32,
    width: f32,
) {
    if width.is_nan() || width <= 0.0 || alpha.is_nan() || alpha <= 0.0 {
        return;
    }
    let half = width / 2.0;
    // Pixels whose centres are farther than this from the line get no ink.
    let reach = half + 0.5;
    with_coverage(pixmap, cov, colour, alpha, |cov| {
        for path in paths {
            // A lone point draws nothing, as with thin lines and tiny-skia's paths.
            for pair in path.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                if !finite(a) || !finite(b) {
                    continue;
                }
                for y in cov.rows(a.1.min(b.1) - reach, a.1.max(b.1) + reach) {
                    let cy = y as f32 + 0.5;
                    if let Some((lo, hi)) = capsule_row(a, b, reach, cy) {
                        cov.row(y, lo, hi, |px, py| (reach - segment_distance((px, py), a, b)).clamp(0.0, 1.0));
                    }
                }
            }
        }
    });
}

/// Draws discs of `radius` px at `centres`: filled in `colour` when `filled`, and ringed by an
/// `outline` (colour, width) centred on the rim, gathering coverage in `cov`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn discs(
    pixmap: &mut Pixmap,
    cov: &mut Coverage,
    centres: &[(f32, f32)],
    radius: f32,
    colour: [u8; 4],
    alpha: f32,
    filled: bool,
    outline: Option<([u8; 4], f32)>,
) {
    if radius.is_nan() || radius <= 0.0 || alpha.is_nan() || alpha <= 0.0 {
        return;
    }
    let centres: Vec<(f32, f32)> = centres.iter().copied().filter(|&c| finite(c)).collect();
    if filled {
        let reach = radius + 0.5;
        with_coverage(pixmap, cov, colour, alpha, |cov| {
            for &(cx, cy) in &centres {
                for y in cov.rows(cy - reach, cy + reach) {
                    let dy = y as f32 + 0.5 - cy;
                    let half = (reach * reach - dy * dy).max(0.0).sqrt();
                    cov.row(y, cx - half, cx + half, |px, py| {
                        (reach - ((px - cx).powi(2) + (py - cy).powi(2)).sqrt()).clamp(0.0, 1.0)
                    });
                }
            }
        });
    }
    if let Some((ring, w)) = outline.filter(|o| o.1 > 0.0) {
        let half_w = w / 2.0 + 0.5;
        let (outer, inner) = (radius + half_w, radius - half_w);
        with_coverage(pixmap, cov, ring, alpha, |cov| {
            for &(cx, cy) in &centres {
                for y in cov.rows(cy - outer, cy + outer) {
                    let dy = y as f32 + 0.5 - cy;
                    let o = (outer * outer - dy * dy).max(0.0).sqrt();
                    // The hole: pixels nearer the centre than `inner` get no ink, so skip them.
                    let i = if inner > 0.0 && dy.abs() < inner { (inner * inner - dy * dy).sqrt() } else { 0.0 };
                    let ink = |px: f32, py: f32| {
                        let d = ((px - cx).powi(2) + (py - cy).powi(2)).sqrt();
                        (half_w - (d - radius).abs()).clamp(0.0, 1.0)
                    };
                    if i > 0.0 {
                        cov.row(y, cx - o, cx - i, ink);
                        cov.row(y, cx + i, cx + o, ink);
                    } else {
                        cov.row(y, cx - o, cx + o, ink);
                    }
                }
            }
        });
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

    fn red(pm: &Pixmap) -> Vec<i32> {
        pm.pixels().iter().map(|p| i32::from(p.red())).collect()
    }

    /// The same shape through tiny-skia's path rasteriser, the reference these are held to.
    fn reference(w: u32, h: u32, draw: impl FnOnce(&mut Pixmap, &tiny_skia::Paint)) -> Pixmap {
        let mut pm = canvas(w, h);
        let mut paint = tiny_skia::Paint::default();
        paint.set_color_rgba8(255, 0, 0, 255);
        paint.anti_alias = true;
        draw(&mut pm, &paint);
        pm
    }

    /// Largest per-pixel difference, and the difference in total ink as a fraction.
    fn compare(ours: &Pixmap, theirs: &Pixmap) -> (i32, f64) {
        let (a, b) = (red(ours), red(theirs));
        let worst = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).max().unwrap_or(0);
        let (sa, sb) = (a.iter().sum::<i32>() as f64, b.iter().sum::<i32>() as f64);
        (worst, (sa - sb).abs() / sb.max(1.0))
    }

    #[test]
    fn a_wide_polyline_matches_tiny_skias_round_stroke() {
        let path = vec![(10.3, 12.7), (70.2, 40.9), (30.5, 75.1), (88.0, 88.0)];
        let mut ours = canvas(100, 100);
        polylines(&mut ours, &mut Coverage::default(), std::slice::from_ref(&path), [255, 0, 0, 255], 1.0, 6.0);
        let theirs = reference(100, 100, |pm, paint| {
            let mut pb = tiny_skia::PathBuilder::new();
            pb.move_to(path[0].0, path[0].1);
            for p in &path[1..] {
                pb.line_to(p.0, p.1);
            }
            let stroke = tiny_skia::Stroke {
                width: 6.0,
                line_cap: tiny_skia::LineCap::Round,
                line_join: tiny_skia::LineJoin::Round,
                ..tiny_skia::Stroke::default()
            };
            let path = pb.finish().expect("path");
            pm.stroke_path(&path, paint, &stroke, tiny_skia::Transform::identity(), None);
        });
        let (worst, ink) = compare(&ours, &theirs);
        // Edges differ by how each estimates a pixel's coverage; the body is identical.
        assert!(worst <= 64, "worst pixel differs by {worst}");
        assert!(ink < 0.01, "total ink differs by {:.1} %", ink * 100.0);
    }

    #[test]
    fn joins_and_overlaps_are_inked_once() {
        // A path doubling back over itself at half opacity: stacked strokes would darken it.
        let mut pm = canvas(60, 20);
        polylines(
            &mut pm,
            &mut Coverage::default(),
            &[vec![(5.0, 10.0), (55.0, 10.0), (5.0, 10.0)]],
            [255, 0, 0, 255],
            0.5,
            8.0,
        );
        let mid = pm.pixel(30, 10).expect("pixel");
        assert!((i32::from(mid.red()) - 128).abs() <= 1, "{}", mid.red());
    }

    #[test]
    fn a_big_disc_and_ring_match_tiny_skia() {
        let (cx, cy, r) = (60.4, 55.8, 47.3);
        let mut ours = canvas(120, 120);
        discs(&mut ours, &mut Coverage::default(), &[(cx, cy)], r, [255, 0, 0, 255], 1.0, true, None);
        let theirs = reference(120, 120, |pm, paint| {
            let path = tiny_skia::PathBuilder::from_circle(cx, cy, r).expect("circle");
            pm.fill_path(&path, paint, tiny_skia::FillRule::Winding, tiny_skia::Transform::identity(), None);
        });
        let (worst, ink) = compare(&ours, &theirs);
        assert!(worst <= 64, "disc: worst pixel differs by {worst}");
        assert!(ink < 0.005, "disc: total ink differs by {:.2} %", ink * 100.0);

        let mut ours = canvas(120, 120);
        discs(
            &mut ours,
            &mut Coverage::default(),
            &[(cx, cy)],
            r,
            [0, 0, 0, 255],
            1.0,
            false,
            Some(([255, 0, 0, 255], 5.0)),
        );
        let theirs = reference(120, 120, |pm, paint| {
            let path = tiny_skia::PathBuilder::from_circle(cx, cy, r).expect("circle");
            let stroke = tiny_skia::Stroke { width: 5.0, ..tiny_skia::Stroke::default() };
            pm.stroke_path(&path, paint, &stroke, tiny_skia::Transform::identity(), None);
        });
        let (worst, ink) = compare(&ours, &theirs);
        assert!(worst <= 72, "ring: worst pixel differs by {worst}");
        assert!(ink < 0.01, "ring: total ink differs by {:.2} %", ink * 100.0);
        // The hole stays background.
        assert_eq!(ours.pixel(60, 55).expect("pixel").red(), 0);
    }

    #[test]
    fn shapes_off_the_canvas_or_not_finite_are_safe() {
        let mut pm = canvas(40, 30);
        let before = red(&pm);
        polylines(
            &mut pm,
            &mut Coverage::default(),
            &[vec![(-1e9, -1e9), (-1e9 + 1.0, -1e9)]],
            [255, 0, 0, 255],
            1.0,
            8.0,
        );
        polylines(
            &mut pm,
            &mut Coverage::default(),
            &[vec![(f32::NAN, 3.0), (10.0, f32::INFINITY)]],
            [255, 0, 0, 255],
            1.0,
            8.0,
        );
        discs(
            &mut pm,
            &mut Coverage::default(),
            &[(f32::NAN, 1.0), (500.0, 500.0)],
            50.0,
            [255, 0, 0, 255],
            1.0,
            true,
            Some(([255; 4], 3.0)),
        );
        assert_eq!(red(&pm), before);
        // A line crossing the whole canvas from far outside still draws where it passes.
        polylines(&mut pm, &mut Coverage::default(), &[vec![(-1e6, 15.0), (1e6, 15.0)]], [255, 0, 0, 255], 1.0, 6.0);
        assert_eq!(pm.pixel(20, 15).expect("pixel").red(), 255);
        assert_eq!(pm.pixel(20, 2).expect("pixel").red(), 0);
    }
}
