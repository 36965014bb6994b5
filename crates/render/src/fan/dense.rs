//! A fan of detection lines too many to draw one by one, drawn as its density, and the tables
//! that drawing keeps between frames ([`FanCache`]).
//!
//! Lines sharing an origin are radial segments, so the number crossing a pixel is the number
//! whose bearing falls within the pixel's angular width and whose length reaches its distance.
//! The rays are binned by bearing (one bin is a pixel wide at the farthest corner) and by
//! length; sums over length then over bearing give, per pixel, that count from four table
//! reads. Opacities compound exactly as drawing the lines one over another does: each line
//! contributes its optical depth `−ln(1 − alpha)`. The opacity is sampled every other pixel each
//! way and interpolated between samples, so the time is set by the canvas size, not the number
//! of lines.

use super::{Ray, DENSE_COLOUR};
use crate::blend::{blend_run, greater, lesser, within, Canvas, Packed};

/// Optical depth is summed in these fractions of a unit (integers: the sums are exact).
const DEPTH_UNIT: f32 = 256.0;
/// The table of opacity by optical depth, in steps of 1/[`LUT_STEP`], up to depth 10.
const LUT_STEP: f32 = 256.0;
/// The length of the table of opacity by optical depth.
const LUT_LEN: usize = 2561;
/// The most table cells a density may use (1.2 MB: small enough to stay in a core's cache while
/// a hundred thousand rays land in it at random).
const MAX_CELLS: f32 = 0.3e6;

/// What the density drawing keeps between frames: the view its samples' places are for (canvas
/// size and origin) and those places, and its buffers (the rays in polar form, the table, the
/// opacity by optical depth).
///
/// Every sample's distance and bearing from the fan's origin is the same for every frame of one
/// view, so they are worked out again only when the canvas size or the fan's origin changes
/// (zooming, panning, resizing); a new sweep or a slider reuses them. The other buffers are
/// reused for their memory only (a fresh table is fresh pages to fault in, every frame). What
/// the cache holds never changes the pixels: a fresh one draws the same fan.
///
/// It also keeps the last fan's sampled opacities, with what they were worked out from (the
/// canvas size, the origin, the line width and every ray's end and opacity, but not its colour,
/// which a density does not show): a frame that draws the same fan again (the pointer
/// highlighting a cluster, a slider that re-colours the particles) only blends them.
#[derive(Clone, Default)]
pub(crate) struct FanCache {
    /// Canvas width and height, origin x and y (their bits) of [`Self::places`].
    view: [u32; 4],
    places: Vec<Place>,
    /// Canvas width and height, origin x and y, line width (their bits) of [`Self::samples`].
    drawn_view: Option<[u32; 5]>,
    /// The rays of [`Self::samples`]: their ends' and opacities' bits.
    drawn: Vec<[u32; 3]>,
    /// The last fan's opacities (1/256ths), sample row by sample row.
    samples: Vec<u32>,
    polar: Vec<(f32, f32, u32)>,
    table: Vec<u32>,
    /// Opacity by optical depth (see [`LUT_STEP`]), made once.
    lut: Vec<u32>,
}

impl FanCache {
    /// The canvas size and fan origin the kept sample places are for, if any are kept.
    pub(crate) fn view(&self) -> Option<((u32, u32), (f32, f32))> {
        let [w, h, x, y] = self.view;
        (!self.places.is_empty()).then(|| ((w, h), (f32::from_bits(x), f32::from_bits(y))))
    }
}

/// Where one sample of a dense fan is from the fan's origin: its distance, its bearing (as
/// [`Frame::relative`] measures them) and the half width of its window, radians.
#[derive(Clone, Copy)]
struct Place {
    len: f32,
    bearing: f32,
    half: f32,
}

/// atan(z) for |z| ≤ 1 within 3·10⁻⁵ rad (an odd polynomial fitted by least squares): the
/// density reads a bearing for every pixel, and the library's `atan2` is several times slower.
#[inline]
fn atan_unit(z: f32) -> f32 {
    let z2 = z * z;
    z * (0.999_883_3 + z2 * (-0.330_598_17 + z2 * (0.181_445_18 + z2 * (-0.087_163_45 + z2 * 0.021_861_95))))
}

/// atan2(y, x) in (−π, π], from [`atan_unit`].
#[inline]
fn fast_atan2(y: f32, x: f32) -> f32 {
    use std::f32::consts::{FRAC_PI_2, PI};
    let (ax, ay) = (x.abs(), y.abs());
    if ax == 0.0 && ay == 0.0 {
        return 0.0;
    }
    let a = if ax >= ay { atan_unit(ay / ax) } else { FRAC_PI_2 - atan_unit(ax / ay) };
    let a = if x < 0.0 { PI - a } else { a };
    if y < 0.0 {
        -a
    } else {
        a
    }
}

/// The canvas as seen from the fan's origin: how near and far it is, and the bearings it spans.
#[derive(Clone, Copy)]
struct Frame {
    origin: (f32, f32),
    w: i32,
    h: i32,
    /// The nearest canvas point's distance (0 when the origin is on the canvas).
    near: f32,
    /// The farthest corner's distance.
    far: f32,
    /// The bearing of the canvas centre, which [`Frame::relative`] measures from.
    reference: f32,
    /// The bearings the canvas spans, lowest and highest.
    span: (f32, f32),
}

impl Frame {
    /// The frame of `c` from `(ox, oy)`, or `None` when the canvas is within a pixel of it.
    fn new(c: &Canvas, (ox, oy): (f32, f32)) -> Option<Frame> {
        use std::f32::consts::PI;
        let (wf, hf) = (c.w as f32, c.h as f32);
        let corners = [(0.0, 0.0), (wf, 0.0), (0.0, hf), (wf, hf)];
        let dist = |(x, y): (f32, f32)| ((x - ox).powi(2) + (y - oy).powi(2)).sqrt();
        let far = corners.iter().map(|&p| dist(p)).fold(0.0, f32::max);
        let near = dist((within(ox, 0.0, wf), within(oy, 0.0, hf)));
        if far.is_nan() || far <= 1.0 {
            return None;
        }
        // Bearings are measured from the canvas centre's: off the canvas, the canvas spans one
        // interval of them; on it, the seam at ±π points away from the centre (below the sensor,
        // where a sonar sees nothing).
        let reference = fast_atan2(hf / 2.0 - oy, wf / 2.0 - ox);
        let mut frame = Frame { origin: (ox, oy), w: c.w, h: c.h, near, far, reference, span: (-PI, PI) };
        if near != 0.0 {
            frame.span = corners
                .iter()
                .map(|&(x, y)| frame.relative(x - ox, y - oy))
                .fold((PI, -PI), |(l, h), a| (l.min(a), h.max(a)));
        }
        Some(frame)
    }

    /// The bearing of the offset `(dx, dy)` from the origin, relative to the canvas centre's, in
    /// (−π, π].
    #[inline(always)]
    fn relative(&self, dx: f32, dy: f32) -> f32 {
        use std::f32::consts::{PI, TAU};
        let a = fast_atan2(dy, dx) - self.reference;
        if a > PI {
            a - TAU
        } else if a < -PI {
            a + TAU
        } else {
            a
        }
    }
}

/// The density drawing of [`crate::fan::fan`], keeping its tables in `cache`.
pub(crate) fn density(c: &mut Canvas, origin: (f32, f32), rays: &[Ray], width: f32, cache: &mut FanCache) {
    let Some(frame) = Frame::new(c, origin) else { return };
    let columns = (frame.w as usize) / 2 + 2;
    let sample_rows = (frame.h as usize).div_ceil(2) + 1;
    let drawn_view = [frame.w as u32, frame.h as u32, origin.0.to_bits(), origin.1.to_bits(), width.to_bits()];
    let bits = |r: &Ray| [r.end.0.to_bits(), r.end.1.to_bits(), r.alpha.to_bits()];
    let same = cache.drawn_view == Some(drawn_view)
        && cache.drawn.len() == rays.len()
        && cache.drawn.iter().zip(rays).all(|(d, r)| *d == bits(r));
    if !same {
        cache.drawn_view = None;
        let FanCache { view, places, polar, table, lut, samples, .. } = &mut *cache;
        let Some(reach) = to_polar(&frame, rays, width, polar) else { return };
        let bins = fill_table(&frame, polar, reach, table);
        let key = [frame.w as u32, frame.h as u32, origin.0.to_bits(), origin.1.to_bits()];
        if *view != key || places.len() != sample_rows * columns {
            find_places(&frame, columns, sample_rows, places);
            *view = key;
        }
        if lut.len() != LUT_LEN {
            *lut = (0..LUT_LEN).map(|k| ((1.0 - (-(k as f32) / LUT_STEP).exp()) * 256.0).round() as u32).collect();
        }
        sample_density(&frame, &bins, table, places, lut, samples);
        cache.drawn.clear();
        cache.drawn.extend(rays.iter().map(bits));
        cache.drawn_view = Some(drawn_view);
    }
    let samples = &cache.samples;
    blend_samples(c, Packed::of(DENSE_COLOUR), columns, |sy, out| {
        out.clear();
        out.extend_from_slice(&samples[sy * columns..(sy + 1) * columns]);
    });
}

/// The rays in polar form (bearing, length, optical depth) into `polar`, and the span they
/// cover: lowest and highest bearing and longest length (the table need only cover that, not
/// the whole canvas: a sonar sees a half circle or less of it). `None` when no ray reaches the
/// canvas.
fn to_polar(frame: &Frame, rays: &[Ray], width: f32, polar: &mut Vec<(f32, f32, u32)>) -> Option<(f32, f32, f32)> {
    let (ox, oy) = frame.origin;
    let (canvas_lo, canvas_hi) = frame.span;
    polar.clear();
    let mut last = (f32::NAN, 0u32);
    let (mut lo, mut hi, mut longest) = (f32::INFINITY, f32::NEG_INFINITY, 0f32);
    for r in rays {
        let (dx, dy) = (r.end.0 - ox, r.end.1 - oy);
        let len = (dx * dx + dy * dy).sqrt();
        if len.is_nan() || len < frame.near || r.alpha <= 0.0 {
            continue;
        }
        let bearing = frame.relative(dx, dy);
        if !(canvas_lo..=canvas_hi).contains(&bearing) {
            continue;
        }
        if r.alpha != last.0 {
            let a = (r.alpha * width.min(1.0)).min(0.99);
            last = (r.alpha, (-(1.0 - a).ln() * DEPTH_UNIT).round() as u32);
        }
        if last.1 == 0 {
            continue;
        }
        (lo, hi, longest) = (lesser(bearing, lo), greater(bearing, hi), greater(len, longest));
        polar.push((bearing, len, last.1));
    }
    (!polar.is_empty()).then_some((lo, hi, longest))
}

/// How the table bins the rays: `bins` bearings from `lo`, `per_bin` of them a radian, and
/// `rows` lengths of `step` px from the frame's nearest distance; a row is `stride` cells. The
/// depths were divided by `scale` to keep the sums within u32.
struct Bins {
    lo: f32,
    bins: usize,
    per_bin: f32,
    rows: usize,
    step: f32,
    stride: usize,
    scale: u64,
}

/// Bins the rays of `polar` (spanning `(lo, hi, longest)`) into `table`, then sums it so that
/// each cell holds the depth of the rays up to its bearing that reach its length.
fn fill_table(
    frame: &Frame,
    polar: &[(f32, f32, u32)],
    (lo, hi, longest): (f32, f32, f32),
    table: &mut Vec<u32>,
) -> Bins {
    let (canvas_lo, canvas_hi) = frame.span;
    let near = frame.near;
    // A margin of a few pixels' width at the far end, for the samples' windows there.
    let far = longest.min(frame.far) + 2.0;
    let (lo, hi) = ((lo - 4.0 / far).max(canvas_lo), (hi + 4.0 / far).min(canvas_hi));
    // One bearing bin is a pixel wide at the farthest line's end; one length bin a pixel
    // long, both coarser if the table would be too big.
    let mut bins = (((hi - lo) * far).ceil() as usize).max(1);
    let mut step = 1.0f32;
    let mut rows = ((far - near) / step).ceil() as usize + 1;
    let cells = bins as f32 * rows as f32;
    if cells > MAX_CELLS {
        let k = (cells / MAX_CELLS).sqrt();
        bins = ((bins as f32 / k) as usize).max(1);
        step *= k;
        rows = ((far - near) / step).ceil() as usize + 1;
    }
    let per_bin = bins as f32 / (hi - lo);
    let stride = bins + 1;
    // table[row][1 + bin]: the depth of the rays ending in that length bin; column 0 stays 0.
    table.clear();
    table.resize(rows * stride, 0);
    let mut total = 0u64;
    for &(bearing, len, depth) in polar {
        let bin = (((bearing - lo) * per_bin) as usize).min(bins - 1);
        let row = (((len - near) / step) as usize).min(rows - 1);
        if let Some(cell) = table.get_mut(row * stride + 1 + bin) {
            *cell = cell.wrapping_add(depth);
        }
        total += u64::from(depth);
    }
    // Sums kept in u32 wrap harmlessly as long as no pixel's sum passes 2³²; past that
    // (many millions of lines), depths are scaled down.
    let scale = total.div_ceil(u64::from(u32::MAX)).max(1);
    if scale > 1 {
        let s = scale as u32;
        table.iter_mut().for_each(|v| *v /= s);
    }
    accumulate(table, rows, stride);
    Bins { lo, bins, per_bin, rows, step, stride, scale }
}

/// Lines reach every length up to their own, and the depth between two bearings is a difference
/// of running sums: each cell becomes the sum over its row up to its bin plus the cell of the
/// next longer row, in one pass from the longest row down.
fn accumulate(table: &mut [u32], rows: usize, stride: usize) {
    for row in (0..rows).rev() {
        let (this, next) = table.split_at_mut((row + 1) * stride);
        let this = &mut this[row * stride..];
        let mut run = 0u32;
        if let Some(next) = next.get(..stride) {
            for (a, b) in this.iter_mut().zip(next) {
                run = run.wrapping_add(*a);
                *a = run.wrapping_add(*b);
            }
        } else {
            for a in this.iter_mut() {
                run = run.wrapping_add(*a);
                *a = run;
            }
        }
    }
}

/// Every sample's place (two pixels apart each way, `columns` × `sample_rows` of them) as seen
/// from the frame's origin, into `places`.
fn find_places(frame: &Frame, columns: usize, sample_rows: usize, places: &mut Vec<Place>) {
    let (ox, oy) = frame.origin;
    let (w, h) = (frame.w, frame.h);
    places.clear();
    for sy in 0..sample_rows {
        let y = (2 * sy as i32).min(h - 1);
        places.extend((0..columns).map(|k| {
            let (dx, dy) = ((2 * k as i32).min(w - 1) as f32 + 0.5 - ox, y as f32 + 0.5 - oy);
            let len = (dx * dx + dy * dy).sqrt();
            // Samples are two pixels apart: each sums a window two pixels wide (a pixel either
            // side), halved, so every line is counted whichever samples it falls between.
            Place { len, bearing: frame.relative(dx, dy), half: 1.0 / len.max(1.0) }
        }));
    }
}

/// Reads each sample's opacity (1/256ths) from the summed `table` into `samples`, sample row by
/// sample row.
fn sample_density(frame: &Frame, bins: &Bins, table: &[u32], places: &[Place], lut: &[u32], samples: &mut Vec<u32>) {
    let &Bins { lo, bins, per_bin, rows, step, stride, scale } = bins;
    let near = frame.near;
    let to_lut = LUT_STEP * scale as f32 / DEPTH_UNIT;
    let top = bins as f32 - 1e-3;
    let rows_f = rows as f32;
    let inv_step = 1.0 / step;
    // The depth at a sample: the rays within its window that reach its distance. A bin's
    // depth is spread evenly over its width, so the sum is smooth.
    let depth_of = |p: &Place| -> f32 {
        let r = (p.len - near) * inv_step;
        if r.is_nan() || r >= rows_f {
            return 0.0;
        }
        let (b, half) = ((p.bearing - lo) * per_bin, p.half * per_bin);
        // Outside the bearings any line takes (a sonar's half circle or less of the canvas).
        if b + half <= 0.0 || b - half >= top {
            return 0.0;
        }
        let (from, to) = (within(b - half, 0.0, top), within(b + half, 0.0, top));
        let start = greater(r, 0.0) as usize * stride;
        let Some(row) = table.get(start..start + stride) else { return 0.0 };
        let (i, j) = (from as usize, to as usize);
        let (fp, fq) = (from - i as f32, to - j as f32);
        let (pi, pj) = (row[i + 1].wrapping_sub(row[i]), row[j + 1].wrapping_sub(row[j]));
        0.5 * (row[j].wrapping_sub(row[i]) as f32 + fq * pj as f32 - fp * pi as f32)
    };
    // Opacity (in 1/256ths) is sampled here, and interpolated between samples when blended.
    samples.clear();
    samples.extend(places.iter().map(|p| {
        let depth = depth_of(p);
        if depth <= 0.5 {
            0
        } else {
            lut[((depth * to_lut + 0.5) as usize).min(LUT_LEN - 1)]
        }
    }));
}

/// Blends `src` over the canvas at the opacities sampled every other pixel each way by
/// `sample_row(k, out)` (sample row k is pixel row 2k), interpolated between samples.
///
/// The opacities of a pixel row are spread out first, then the row is blended by [`blend_run`]
/// in one straight pass: a million pixels a frame, the fan's largest cost.
fn blend_samples(c: &mut Canvas, src: Packed, columns: usize, sample_row: impl Fn(usize, &mut Vec<u32>)) {
    let (w, h) = (c.w, c.h);
    let (mut above, mut below) = (Vec::with_capacity(columns), Vec::with_capacity(columns));
    sample_row(0, &mut above);
    let mut mixed = vec![0u32; columns];
    let mut alphas = vec![0u16; w as usize];
    for y in (0..h).step_by(2) {
        sample_row(y as usize / 2 + 1, &mut below);
        for (m, (a, b)) in mixed.iter_mut().zip(above.iter().zip(&below)) {
            *m = (a + b) / 2;
        }
        for (yy, samples) in [(y, &above), (y + 1, &mixed)] {
            if yy >= h {
                break;
            }
            // Only the span of the row that some line crosses (often half of it or less).
            let (Some(first), Some(last)) = (samples.iter().position(|&s| s > 0), samples.iter().rposition(|&s| s > 0))
            else {
                continue;
            };
            let (x0, x1) = ((2 * first).saturating_sub(1).min(w as usize), (2 * last + 2).min(w as usize));
            // Two pixels per sample: on it, and halfway to the next.
            for (pair, s) in alphas.chunks_mut(2).zip(samples.windows(2)).skip(x0 / 2).take(x1.div_ceil(2) - x0 / 2) {
                pair[0] = s[0].min(256) as u16;
                if let Some(b) = pair.get_mut(1) {
                    *b = ((s[0] + s[1]) / 2).min(256) as u16;
                }
            }
            let line = &mut c.data[(yy * w * 4) as usize..((yy + 1) * w * 4) as usize];
            blend_run(&mut line[x0 * 4..x1 * 4], src, &alphas[x0..x1]);
        }
        std::mem::swap(&mut above, &mut below);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fan::fan;
    use crate::testing::{at, canvas, rays};

    #[test]
    fn the_fast_bearing_is_within_a_tenth_of_a_pixel_at_a_thousand() {
        let mut worst = 0f32;
        for i in 0..3600 {
            let t = (i as f32 / 10.0).to_radians();
            for r in [0.5f32, 7.0, 1000.0] {
                let (y, x) = (r * t.sin(), r * t.cos());
                let d = (fast_atan2(y, x) - y.atan2(x)).abs();
                worst = worst.max(d.min(std::f32::consts::TAU - d));
            }
        }
        assert!(worst < 1e-4, "{worst}");
        assert_eq!(fast_atan2(0.0, 0.0), 0.0);
    }

    #[test]
    fn a_dense_fan_shows_how_many_lines_cross_each_pixel() {
        let (w, h) = (160u32, 120u32);
        let origin = (80.0, 115.0);
        let many = rays(2000, w as f32, h as f32, DENSE_COLOUR);
        // 2,000 lines of ~70 px are more than two canvases of pixels: the density path.
        let mut dense = canvas(w, h);
        fan(&mut dense, origin, &many, 1.0, &mut FanCache::default());
        // The reference, by brute force: the lines passing within half a pixel of a pixel's
        // centre, compounded as drawing them one over another would.
        let expected = |x: u32, y: u32| -> f64 {
            let (dx, dy) = (x as f32 + 0.5 - origin.0, y as f32 + 0.5 - origin.1);
            let (rho, bearing) = ((dx * dx + dy * dy).sqrt(), dy.atan2(dx));
            let crossing = many
                .iter()
                .filter(|r| {
                    let (ex, ey) = (r.end.0 - origin.0, r.end.1 - origin.1);
                    (ex * ex + ey * ey).sqrt() >= rho && ((ey.atan2(ex) - bearing) * rho).abs() < 0.5
                })
                .count();
            f64::from(DENSE_COLOUR[0]) * (1.0 - 0.95f64.powi(crossing as i32))
        };
        let (mut ink, mut ink_expected) = (0.0, 0.0);
        // Averaged over 4 × 4 blocks (the density is smoothed over about two pixels), within
        // an eighth of the colour's range.
        for by in 0..h / 4 {
            for bx in 0..w / 4 {
                let (mut p, mut q) = (0.0, 0.0);
                for k in 0..16 {
                    let (x, y) = (bx * 4 + k % 4, by * 4 + k / 4);
                    p += f64::from(at(&dense, x, y)) / 16.0;
                    q += expected(x, y) / 16.0;
                }
                assert!((p - q).abs() < 12.5, "block ({bx}, {by}): {p} vs {q}");
                (ink, ink_expected) = (ink + p, ink_expected + q);
            }
        }
        assert!((ink / ink_expected - 1.0).abs() < 0.05, "ink {ink} vs {ink_expected}");
        // Nothing is drawn below the sensor, where no line goes.
        assert_eq!(at(&dense, 80, 119), 0);
    }

    #[test]
    fn a_dense_fan_is_the_same_whatever_was_drawn_before() {
        // The samples' places are kept between frames of one view: another view must not
        // reuse them, and a fresh cache draws what a used one does.
        let many = rays(3000, 160.0, 120.0, DENSE_COLOUR);
        let mut cache = FanCache::default();
        let draw = |w: u32, origin: (f32, f32), cache: &mut FanCache| {
            let mut pm = canvas(w, 120);
            fan(&mut pm, origin, &many, 1.0, cache);
            pm
        };
        let first = draw(160, (80.0, 115.0), &mut cache);
        assert_eq!(cache.view(), Some(((160, 120), (80.0, 115.0))));
        let moved = draw(160, (60.0, 110.0), &mut cache);
        assert_eq!(cache.view(), Some(((160, 120), (60.0, 110.0))));
        let _wider = draw(170, (80.0, 115.0), &mut cache);
        assert!(first.data() != moved.data());
        assert!(draw(160, (80.0, 115.0), &mut cache).data() == first.data());
        assert!(draw(160, (60.0, 110.0), &mut cache).data() == moved.data());
        assert!(draw(160, (60.0, 110.0), &mut FanCache::default()).data() == moved.data());
        // A clone carries the kept places and draws the same.
        let mut copy = cache.clone();
        assert!(draw(160, (60.0, 110.0), &mut copy).data() == moved.data());
        // Other rays in the same view are drawn anew, not from the last fan's samples; the same
        // rays in other colours are the same density.
        let mut other = many.clone();
        other[7].end.0 += 3.0;
        other[9].alpha = 0.2;
        let mut pm = canvas(160, 120);
        fan(&mut pm, (60.0, 110.0), &other, 1.0, &mut cache);
        let mut fresh = canvas(160, 120);
        fan(&mut fresh, (60.0, 110.0), &other, 1.0, &mut FanCache::default());
        assert!(pm.data() == fresh.data() && pm.data() != moved.data());
        let recoloured: Vec<Ray> = many.iter().map(|r| Ray { colour: [9, 9, 9, 255], ..*r }).collect();
        let mut pm = canvas(160, 120);
        fan(&mut pm, (60.0, 110.0), &recoloured, 1.0, &mut cache);
        assert!(pm.data() == moved.data());
    }
}
