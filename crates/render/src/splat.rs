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

/// `a.min(b)` as one comparison (`b` never NaN). wasm has no instruction with `f32::min`'s NaN
/// rule, so that is a call to `fminf`: in a per-pixel loop, a large part of its time.
#[inline(always)]
fn lesser(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// `a.max(b)` as one comparison (`b` never NaN); see [`lesser`].
#[inline(always)]
fn greater(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// An opaque colour laid out for [`mix`]: red and blue in one word, green and alpha in another.
#[derive(Clone, Copy)]
struct Packed {
    rb: u32,
    ga: u32,
}

impl Packed {
    fn of(c: [u8; 4]) -> Packed {
        Packed { rb: u32::from(c[0]) | u32::from(c[2]) << 16, ga: u32::from(c[1]) | 255 << 16 }
    }
}

/// Integer source-over of `src` at opacity `a` (0–256, in 1/256ths) onto the RGBA pixel `px`,
/// two channels per multiply (each product fits its 16-bit lane). Exact enough for 8-bit
/// channels, and the map's most frequent operation.
#[inline(always)]
fn mix(px: &mut [u8], src: Packed, a: u32) {
    if let Some(p) = px.first_chunk_mut::<4>() {
        let d = u32::from_le_bytes(*p);
        let (a, na) = (a.min(256), 256 - a.min(256));
        // Rounded, not truncated: faint marks (a few 1/256ths) would lose a fifth of their ink.
        let rb = ((src.rb * a + (d & 0x00ff_00ff) * na + 0x0080_0080) >> 8) & 0x00ff_00ff;
        let ga = ((src.ga * a + ((d >> 8) & 0x00ff_00ff) * na + 0x0080_0080) >> 8) & 0x00ff_00ff;
        *p = (rb | ga << 8).to_le_bytes();
    }
}

/// Fills the whole map with the opaque `colour`: one pixel, then copies of what is filled so far
/// (doubling: a few large copies), where tiny-skia's fill paints pixel by pixel, a millisecond
/// a frame in wasm.
pub fn fill(pixmap: &mut Pixmap, colour: [u8; 4]) {
    let data = pixmap.data_mut();
    let Some(first) = data.first_chunk_mut::<4>() else { return };
    *first = [colour[0], colour[1], colour[2], 255];
    let mut done = 4;
    while done < data.len() {
        let n = done.min(data.len() - done);
        data.copy_within(..n, done);
        done += n;
    }
}

/// Draws anti-aliased straight segments of `width` device px (≤ [`MAX_LINE_WIDTH`]).
pub fn lines(pixmap: &mut Pixmap, paths: &[Vec<(f32, f32)>], colour: [u8; 4], alpha: f32, width: f32) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let mut c = Canvas { data: pixmap.data_mut(), w, h };
    let segments = paths.iter().flat_map(|path| path.windows(2).map(|seg| (seg[0], seg[1])));
    segments_on(&mut c, segments, colour, alpha, width);
}

/// [`lines`]' segments, given one by one, onto `c`.
fn segments_on(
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

/// What thin lines leave on a `w` × `h` patch: each pixel's opacity (0–256) after the segments
/// are drawn one over another at `alpha`, as [`lines`] would draw them in an opaque colour.
/// Kept, such a patch is stamped many times by [`stamp_coverage`] (a label's glyphs: a map
/// draws the same few digits a thousand times). Each row also gives the span of its inked
/// pixels.
pub(crate) fn coverage(
    w: i32,
    h: i32,
    segments: impl Iterator<Item = ((f32, f32), (f32, f32))>,
    alpha: f32,
    width: f32,
) -> Coverage {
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
    Coverage { w, opacity, spans }
}

/// A patch of opacities made by [`coverage`].
pub(crate) struct Coverage {
    w: i32,
    opacity: Vec<u16>,
    /// Per row, the inked pixels' span `first..end`.
    spans: Vec<(u16, u16)>,
}

/// Blends the opaque `colour` at `patch`'s opacities onto the pixmap, the patch's top left
/// corner at pixel `(x, y)`; clipped to the pixmap.
pub(crate) fn stamp_coverage(pixmap: &mut Pixmap, patch: &Coverage, x: i32, y: i32, colour: [u8; 4]) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let src = Packed::of(colour);
    let data = pixmap.data_mut();
    for (row, &(first, end)) in patch.spans.iter().enumerate() {
        let py = y + row as i32;
        if py < 0 || py >= h || first >= end {
            continue;
        }
        // The span, cut to the pixmap's columns.
        let from = i32::from(first).max(-x);
        let to = i32::from(end).min(w - x);
        if from >= to {
            continue;
        }
        let opacities = &patch.opacity[(row as i32 * patch.w + from) as usize..(row as i32 * patch.w + to) as usize];
        let start = ((py * w + x + from) * 4) as usize;
        let Some(pixels) = data.get_mut(start..start + opacities.len() * 4) else { continue };
        for (px, &a) in pixels.chunks_exact_mut(4).zip(opacities) {
            if a > 0 {
                mix(px, src, u32::from(a));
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

/// One detection line of a [`Mark::Fan`](super::Mark::Fan): from the fan's origin to `end`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Where the line ends (the particle), device px.
    pub end: (f32, f32),
    /// Its colour.
    pub colour: [u8; 4],
    /// Its opacity.
    pub alpha: f32,
}

/// The colour of detection lines drawn as a density (see [`fan`]).
pub const DENSE_COLOUR: [u8; 4] = super::style::HIDDEN;

/// Draws lines from `origin` to each ray's end, `width` device px wide.
///
/// While the lines' total length is within a few canvases' worth of pixels they are drawn one by
/// one ([`wu`]), each in its colour. Past that (a hundred thousand lines from one sensor) one by
/// one would cost most of a second, and what it shows is a haze whose every pixel many lines
/// cross. Then the fan is drawn as its density instead, in [`DENSE_COLOUR`], in time set by the
/// canvas size rather than the line count: lines sharing an origin are radial segments, so the
/// number crossing a pixel is the number whose bearing falls within the pixel's angular width
/// and whose length reaches its distance. The rays are binned by bearing (one bin is a pixel
/// wide at the farthest corner) and by length; sums over length then over bearing give, per
/// pixel, that count from four table reads. Opacities compound exactly as drawing the lines one
/// over another does: each line contributes its optical depth `−ln(1 − alpha)`.
pub fn fan(pixmap: &mut Pixmap, origin: (f32, f32), rays: &[Ray], width: f32) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let mut c = Canvas { data: pixmap.data_mut(), w, h };
    let (ox, oy) = origin;
    if !(ox.is_finite() && oy.is_finite()) || rays.is_empty() {
        return;
    }
    let strands = width.ceil().max(1.0) as i32;
    // The lines' total length, counted only until it passes the limit (a few thousand of a
    // hundred thousand lines).
    let limit = DENSE_AFTER_CANVASES * f64::from(w) * f64::from(h) / f64::from(strands);
    let mut length = 0.0;
    for r in rays {
        length += f64::from(lesser(((r.end.0 - ox).powi(2) + (r.end.1 - oy).powi(2)).sqrt(), (w + h) as f32));
        if length > limit {
            break;
        }
    }
    if length <= limit {
        let each = (width / strands as f32).min(1.0);
        for r in rays {
            let (dx, dy) = (r.end.0 - ox, r.end.1 - oy);
            let len = (dx * dx + dy * dy).sqrt();
            let (nx, ny) = if len > 0.0 { (-dy / len, dx / len) } else { (0.0, 0.0) };
            for s in 0..strands {
                let off = s as f32 - (strands - 1) as f32 / 2.0;
                let (ax, ay) = (nx * off, ny * off);
                wu(&mut c, ox + ax, oy + ay, r.end.0 + ax, r.end.1 + ay, r.colour, r.alpha * each);
            }
        }
        return;
    }
    density(&mut c, origin, rays, width.max(1.0));
}

/// A fan whose lines add up to more than this many canvases of pixels is drawn as a density.
const DENSE_AFTER_CANVASES: f64 = 2.0;
/// Optical depth is summed in these fractions of a unit (integers: the sums are exact).
const DEPTH_UNIT: f32 = 256.0;
/// The table of opacity by optical depth, in steps of 1/[`LUT_STEP`], up to depth 10.
const LUT_STEP: f32 = 256.0;
const LUT_LEN: usize = 2561;
/// The most table cells a density may use (1.2 MB: small enough to stay in a core's cache while
/// a hundred thousand rays land in it at random).
const MAX_CELLS: f32 = 0.3e6;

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

/// The density drawing of [`fan`].
fn density(c: &mut Canvas, (ox, oy): (f32, f32), rays: &[Ray], width: f32) {
    use std::f32::consts::{PI, TAU};
    let (wf, hf) = (c.w as f32, c.h as f32);
    let corners = [(0.0, 0.0), (wf, 0.0), (0.0, hf), (wf, hf)];
    let dist = |(x, y): (f32, f32)| ((x - ox).powi(2) + (y - oy).powi(2)).sqrt();
    let far = corners.iter().map(|&p| dist(p)).fold(0.0, f32::max);
    // The nearest canvas point: 0 when the origin is on the canvas.
    let near = dist((ox.clamp(0.0, wf), oy.clamp(0.0, hf)));
    if far.is_nan() || far <= 1.0 {
        return;
    }
    // Bearings are measured from the canvas centre's: off the canvas, the canvas spans one
    // interval of them; on it, the seam at ±π points away from the centre (below the sensor,
    // where a sonar sees nothing).
    let inside = near == 0.0;
    let reference = fast_atan2(hf / 2.0 - oy, wf / 2.0 - ox);
    let relative = |dx: f32, dy: f32| {
        let a = fast_atan2(dy, dx) - reference;
        if a > PI {
            a - TAU
        } else if a < -PI {
            a + TAU
        } else {
            a
        }
    };
    let (canvas_lo, canvas_hi) = if inside {
        (-PI, PI)
    } else {
        corners.iter().map(|&(x, y)| relative(x - ox, y - oy)).fold((PI, -PI), |(l, h), a| (l.min(a), h.max(a)))
    };
    let (w, h) = (c.w, c.h);
    let columns = (w as usize) / 2 + 2;
    let sample_rows = (h as usize).div_ceil(2) + 1;
    let view = [w as u32, h as u32, ox.to_bits(), oy.to_bits()];
    DENSE.with(|scratch| {
        let mut scratch = scratch.borrow_mut();
        let Dense { view: cached, places, polar, table, lut } = &mut *scratch;
        // The rays in polar form (bearing, length, optical depth), and the span they cover:
        // the table need only cover that, not the whole canvas (a sonar sees a half circle or
        // less of it).
        polar.clear();
        let mut last = (f32::NAN, 0u32);
        let (mut lo, mut hi, mut longest) = (f32::INFINITY, f32::NEG_INFINITY, 0f32);
        for r in rays {
            let (dx, dy) = (r.end.0 - ox, r.end.1 - oy);
            let len = (dx * dx + dy * dy).sqrt();
            if len.is_nan() || len < near || r.alpha <= 0.0 {
                continue;
            }
            let bearing = relative(dx, dy);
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
        if polar.is_empty() {
            return;
        }
        // A margin of a few pixels' width at the far end, for the samples' windows there.
        let far = longest.min(far) + 2.0;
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
        // table[row][1 + bin]: the depth of the rays ending in that length bin; column 0 stays
        // 0. Kept between frames: a fresh table is fresh pages to fault in, every frame.
        table.clear();
        table.resize(rows * stride, 0);
        let mut total = 0u64;
        for &(bearing, len, depth) in polar.iter() {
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
        // Lines reach every length up to their own, and the depth between two bearings is a
        // difference of running sums: each cell becomes the sum over its row up to its bin plus
        // the cell of the next longer row, in one pass from the longest row down.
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
        // Every sample's distance and bearing is the same for every frame of one view, so they
        // are kept between frames: zooming or panning recomputes them, a new sweep or a slider
        // does not.
        if *cached != view || places.len() != sample_rows * columns {
            places.clear();
            for sy in 0..sample_rows {
                let y = (2 * sy as i32).min(h - 1);
                places.extend((0..columns).map(|k| {
                    let (dx, dy) = ((2 * k as i32).min(w - 1) as f32 + 0.5 - ox, y as f32 + 0.5 - oy);
                    let len = (dx * dx + dy * dy).sqrt();
                    // Samples are two pixels apart: each sums a window two pixels wide (a pixel
                    // either side), halved, so every line is counted whichever samples it falls
                    // between.
                    Place { len, bearing: relative(dx, dy), half: 1.0 / len.max(1.0) }
                }));
            }
            *cached = view;
        }
        if lut.len() != LUT_LEN {
            *lut = (0..LUT_LEN).map(|k| ((1.0 - (-(k as f32) / LUT_STEP).exp()) * 256.0).round() as u32).collect();
        }
        let lut = &lut[..];
        let to_lut = LUT_STEP * scale as f32 / DEPTH_UNIT;
        let top = bins as f32 - 1e-3;
        let rows_f = rows as f32;
        let inv_step = 1.0 / step;
        let table = &table[..];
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
            let (from, to) = ((b - half).clamp(0.0, top), (b + half).clamp(0.0, top));
            let start = greater(r, 0.0) as usize * stride;
            let Some(row) = table.get(start..start + stride) else { return 0.0 };
            let (i, j) = (from as usize, to as usize);
            let (fp, fq) = (from - i as f32, to - j as f32);
            let (pi, pj) = (row[i + 1].wrapping_sub(row[i]), row[j + 1].wrapping_sub(row[j]));
            0.5 * (row[j].wrapping_sub(row[i]) as f32 + fq * pj as f32 - fp * pi as f32)
        };
        let places = &places[..];
        // Opacity (in 1/256ths) is sampled, and interpolated between samples.
        let sample_row = |sy: usize, out: &mut Vec<u32>| {
            out.clear();
            out.extend(places[sy * columns..(sy + 1) * columns].iter().map(|p| {
                let depth = depth_of(p);
                if depth <= 0.5 {
                    0
                } else {
                    lut[((depth * to_lut + 0.5) as usize).min(LUT_LEN - 1)]
                }
            }));
        };
        blend_samples(c, Packed::of(DENSE_COLOUR), columns, sample_row);
    });
}

/// Where one sample of a dense fan is from the fan's origin: its distance, its bearing (as
/// [`density`] measures them) and the half width of its window, radians.
#[derive(Clone, Copy)]
struct Place {
    len: f32,
    bearing: f32,
    half: f32,
}

/// What [`density`] keeps between frames: the view its samples' places are for (canvas size and
/// origin) and those places, and its buffers (the rays in polar form, the table, the opacities).
#[derive(Default)]
struct Dense {
    view: [u32; 4],
    places: Vec<Place>,
    polar: Vec<(f32, f32, u32)>,
    table: Vec<u32>,
    /// Opacity by optical depth (see [`LUT_STEP`]), made once.
    lut: Vec<u32>,
}

thread_local! {
    static DENSE: std::cell::RefCell<Dense> = std::cell::RefCell::default();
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

/// Pixels blended at a time by [`blend_run`]: the width of a 128-bit vector of 16-bit lanes,
/// twice.
const RUN: usize = 4;

/// Source-over of `src` onto a run of pixels at per-pixel opacities `alphas` (0–256), with
/// [`mix`]'s rounding: `(src·a + dst·(256 − a) + 128) / 256` per channel, which never passes
/// 16 bits. Written lane by lane over fixed blocks of pixels so that the compiler blends them
/// with vector instructions (SSE2 natively, SIMD128 in wasm); spans of zero opacity are
/// skipped.
fn blend_run(px: &mut [u8], src: Packed, alphas: &[u16]) {
    let colour = [src.rb as u16, src.ga as u16, (src.rb >> 16) as u16, 255];
    let s: [u16; 4 * RUN] = std::array::from_fn(|i| colour[i % 4]);
    let mut blocks = px.chunks_exact_mut(4 * RUN);
    let mut opacities = alphas.chunks_exact(RUN);
    for (p, a) in (&mut blocks).zip(&mut opacities) {
        let (Some(p), Some(a)) = (p.first_chunk_mut::<{ 4 * RUN }>(), a.first_chunk::<RUN>()) else { continue };
        if a.iter().all(|&a| a == 0) {
            continue;
        }
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        lanes::over(p, &s, a);
        #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
        over_block(p, &s, a);
    }
    for (p, &a) in blocks.into_remainder().chunks_exact_mut(4).zip(opacities.remainder()) {
        mix(p, src, u32::from(a));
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
    if centres.len() >= STAMP_AFTER && reach <= MAX_STAMP_REACH {
        stamp_discs(&mut c, centres, radius, colour, alpha, filled, outline, reach);
        return;
    }
    // Row by row: the opacities of the row's pixels the disc reaches, then the fill and the
    // ring blended over them (each pixel gets its fill, then its ring, as one by one would).
    let (fill_src, ring_src) = (Packed::of(colour), Packed::of(outline.map_or([0; 4], |(c, _)| c)));
    let outer = radius + ring + 0.5;
    // Pixels whose centres are within `inner` are wholly filled and untouched by the ring: a
    // centroid's interior, most of a big one, takes no distance and no coverage, only its fill
    // (a plain copy when opaque). The bound is a thousandth of a pixel inside the exact one, so
    // rounding never puts an edge pixel in it: the pixels are those of the per-pixel formula.
    let inner = radius - ring - 0.5 - 1e-3;
    let span = (2 * reach + 1).max(0) as usize;
    let (mut fills, mut rings, mut dists) = (vec![0u16; span], vec![0u16; span], vec![0f32; span]);
    let quantise = |a: f32| (lesser(a, 1.0) * 256.0) as u16;
    let solid = quantise(alpha);
    let opaque = (colour[0], colour[1], colour[2]);
    for &(cx, cy) in centres {
        if !(cx.is_finite() && cy.is_finite()) {
            continue;
        }
        let (ix, iy) = (cx.floor() as i32, cy.floor() as i32);
        if ix + reach < 0 || iy + reach < 0 || ix - reach >= w || iy - reach >= h {
            continue;
        }
        for y in (iy - reach).max(0)..=(iy + reach).min(h - 1) {
            let py = y as f32 + 0.5 - cy;
            if py.abs() >= outer {
                continue;
            }
            // The pixels whose centres are within the outer edge, and no others.
            let half = (outer * outer - py * py).sqrt();
            let x0 = ((cx - half - 0.5).floor() as i32).max(ix - reach).max(0);
            let x1 = ((cx + half - 0.5).ceil() as i32).min(ix + reach).min(w - 1);
            if x0 > x1 {
                continue;
            }
            // The interior's pixels [i0, i1] (empty if i0 > i1), within [x0, x1].
            let (mut i0, mut i1) = (x1 + 1, x1);
            if filled && inner > 0.0 && py.abs() < inner {
                let ihalf = (inner * inner - py * py).sqrt();
                let (a, b) = ((cx - ihalf - 0.5).ceil() as i32, (cx + ihalf - 0.5).floor() as i32);
                // (An interior wholly off the canvas leaves the row all edge.)
                if a.max(x0) <= b.min(x1) {
                    (i0, i1) = (a.max(x0), b.min(x1));
                }
            }
            let row = (y * w) as usize * 4;
            // The pixels either side of the interior (all of them if it is empty), in one loop: one
            // copy of its body in the module.
            for (x0, x1) in [(x0, i0 - 1), (i1 + 1, x1)] {
                if x0 > x1 {
                    continue;
                }
                let n = (x1 - x0 + 1) as usize;
                // In wasm, four pixels at a time by hand (the loops below stay scalar there).
                #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
                let done = lanes::disc_row(
                    &mut fills[..n],
                    &mut rings[..n],
                    (x0 as f32, cx, py),
                    (radius, alpha, filled, outline.map(|(_, w)| w)),
                );
                #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
                let done = 0;
                // Distances first, then each coverage in a straight loop (vector instructions).
                for (k, d) in dists[done..n].iter_mut().enumerate() {
                    let px = (x0 + (done + k) as i32) as f32 + 0.5 - cx;
                    *d = (px * px + py * py).sqrt();
                }
                if filled {
                    for (f, &d) in fills[done..n].iter_mut().zip(&dists[done..n]) {
                        *f = quantise(alpha * (radius + 0.5 - d).clamp(0.0, 1.0));
                    }
                }
                if let Some((_, w)) = outline {
                    for (r, &d) in rings[done..n].iter_mut().zip(&dists[done..n]) {
                        *r = quantise(alpha * lesser((w / 2.0 + 0.5 - (d - radius).abs()).clamp(0.0, 1.0), w));
                    }
                }
                let start = row + x0 as usize * 4;
                let Some(line) = c.data.get_mut(start..start + 4 * n) else { continue };
                if filled {
                    blend_run(line, fill_src, &fills[..n]);
                }
                if outline.is_some() {
                    blend_run(line, ring_src, &rings[..n]);
                }
            }
            if i0 > i1 {
                continue;
            }
            let n = (i1 - i0 + 1) as usize;
            let start = row + i0 as usize * 4;
            let Some(line) = c.data.get_mut(start..start + 4 * n) else { continue };
            if solid >= 256 {
                // `mix` at full opacity is the colour itself (the map is opaque).
                for px in line.chunks_exact_mut(4) {
                    px.copy_from_slice(&[opaque.0, opaque.1, opaque.2, 255]);
                }
            } else {
                fills[..n].fill(solid);
                blend_run(line, fill_src, &fills[..n]);
            }
        }
    }
}

/// Discs are stamped from precomputed masks when there are at least this many of one size.
const STAMP_AFTER: usize = 32;
/// ... and when they are at most this many pixels from centre to edge (particles, not centroids).
const MAX_STAMP_REACH: i32 = 8;
/// Stamps are computed for this many sub-pixel positions per axis (an eighth of a pixel off at
/// most: invisible).
const SUBPIXEL: usize = 4;

/// Four pixels of a stamp in one paint, laid out for [`blend_block`]: where they are from the
/// disc's pixel (rows, pixels), and per channel the paint's share `src·a + 128` and what is
/// left of the pixel, `256 − a`.
struct Block {
    dy: i32,
    dx: i32,
    src: Packed,
    share: [u16; 4 * RUN],
    keep: [u16; 4 * RUN],
}

impl Block {
    /// The block of `colour` at the opacities `alphas` (1/256ths), or `None` where it paints
    /// nothing.
    fn new(dy: i32, dx: i32, colour: Packed, alphas: [u16; RUN]) -> Option<Block> {
        if alphas.iter().all(|&a| a == 0) {
            return None;
        }
        let c = [colour.rb as u16, colour.ga as u16, (colour.rb >> 16) as u16, 255];
        let share = std::array::from_fn(|i| c[i % 4] * alphas[i / 4].min(256) + 128);
        let keep = std::array::from_fn(|i| 256 - alphas[i / 4].min(256));
        Some(Block { dy, dx, src: colour, share, keep })
    }

    /// The opacity of pixel `k` of the block.
    fn alpha(&self, k: usize) -> u32 {
        256 - u32::from(self.keep[4 * k])
    }
}

/// [`mix`] of a [`Block`] onto its four pixels: `(dst·(256 − a) + src·a + 128) / 256` per
/// channel in 16-bit lanes (it never passes 16 bits): a few vector instructions.
#[inline(always)]
fn blend_block(px: &mut [u8; 4 * RUN], b: &Block) {
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    lanes::keep_share(px, &b.keep, &b.share);
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    keep_share_block(px, &b.keep, &b.share);
}

/// `(s·a + d·(256 − a) + 128) >> 8` per channel of four pixels at their opacities `a`, in
/// portable code (vectorised natively; [`lanes::over`] in wasm).
#[inline(always)]
#[cfg_attr(all(target_arch = "wasm32", target_feature = "simd128"), allow(dead_code))]
fn over_block(px: &mut [u8; 4 * RUN], s: &[u16; 4 * RUN], a: &[u16; RUN]) {
    // Whole arrays in and out (a loop over the bytes in place stays scalar).
    let d: [u16; 4 * RUN] = std::array::from_fn(|i| u16::from(px[i]));
    let a: [u16; 4 * RUN] = std::array::from_fn(|i| a[i / 4].min(256));
    let mut out = [0u16; 4 * RUN];
    for i in 0..4 * RUN {
        out[i] = (s[i] * a[i] + d[i] * (256 - a[i]) + 128) >> 8;
    }
    *px = std::array::from_fn(|i| out[i] as u8);
}

/// `(d·keep + share) >> 8` per channel of four pixels, in portable code (vectorised natively;
/// [`lanes::keep_share`] in wasm).
#[inline(always)]
#[cfg_attr(all(target_arch = "wasm32", target_feature = "simd128"), allow(dead_code))]
fn keep_share_block(px: &mut [u8; 4 * RUN], keep: &[u16; 4 * RUN], share: &[u16; 4 * RUN]) {
    let d: [u16; 4 * RUN] = std::array::from_fn(|i| u16::from(px[i]));
    let mut out = [0u16; 4 * RUN];
    for i in 0..4 * RUN {
        out[i] = (d[i] * keep[i] + share[i]) >> 8;
    }
    *px = std::array::from_fn(|i| out[i] as u8);
}

/// [`blend_run`]'s and [`blend_block`]'s lanes in wasm's SIMD128 instructions, by hand: LLVM
/// vectorises their portable loops natively (SSE2) but not for wasm, where the whole module had
/// not one 16-bit multiply and every channel was blended on its own (the main reason particles
/// and the fan took over twice their native time there). The same integer formulas, so the same
/// pixels.
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod lanes {
    use core::arch::wasm32::*;

    #[inline(always)]
    fn load(b: &[u8; 16]) -> v128 {
        // SAFETY: `b` is 16 readable bytes, and v128.load needs no alignment.
        unsafe { v128_load(b.as_ptr().cast()) }
    }

    #[inline(always)]
    fn load_halves(b: &[u16; 16]) -> (v128, v128) {
        let (lo, hi) = b.split_at(8);
        // SAFETY: each half is 8 readable u16s (16 bytes), and v128.load needs no alignment.
        unsafe { (v128_load(lo.as_ptr().cast()), v128_load(hi.as_ptr().cast())) }
    }

    #[inline(always)]
    fn store(b: &mut [u8; 16], v: v128) {
        // SAFETY: `b` is 16 writable bytes, and v128.store needs no alignment.
        unsafe { v128_store(b.as_mut_ptr().cast(), v) }
    }

    /// `(d·keep + share) >> 8` per channel of four pixels.
    #[inline(always)]
    pub fn keep_share(px: &mut [u8; 16], keep: &[u16; 16], share: &[u16; 16]) {
        let d = load(px);
        let ((k0, k1), (s0, s1)) = (load_halves(keep), load_halves(share));
        let lo = u16x8_shr(u16x8_add(u16x8_mul(u16x8_extend_low_u8x16(d), k0), s0), 8);
        let hi = u16x8_shr(u16x8_add(u16x8_mul(u16x8_extend_high_u8x16(d), k1), s1), 8);
        // Every lane is at most 255: the saturating narrowing is exact.
        store(px, u8x16_narrow_i16x8(lo, hi));
    }

    /// [`discs`](super::discs)' fill and ring opacities of a row's pixels, four at a time, with
    /// the same operations in the same order (so the same values): `(x0, cx, py)` are the first
    /// pixel's column, the centre's x and the row's offset from it, `(radius, alpha, filled,
    /// ring width)` the disc's. Returns how many pixels it did (a multiple of four; the caller
    /// does the rest).
    pub fn disc_row(
        fills: &mut [u16],
        rings: &mut [u16],
        (x0, cx, py): (f32, f32, f32),
        (radius, alpha, filled, ring): (f32, f32, bool, Option<f32>),
    ) -> usize {
        let (zero, one, q) = (f32x4_splat(0.0), f32x4_splat(1.0), f32x4_splat(256.0));
        let clamp = |v: v128| f32x4_pmin(f32x4_pmax(v, zero), one);
        // `(lesser(a, 1) · 256) as u16`: the values are 0–256, so the truncation saturates
        // as the scalar cast does.
        let quantise = |a: v128, out: &mut [u16]| {
            let v = i32x4_trunc_sat_f32x4(f32x4_mul(f32x4_pmin(a, one), q));
            out[0] = i32x4_extract_lane::<0>(v) as u16;
            out[1] = i32x4_extract_lane::<1>(v) as u16;
            out[2] = i32x4_extract_lane::<2>(v) as u16;
            out[3] = i32x4_extract_lane::<3>(v) as u16;
        };
        let (a, py2, half) = (f32x4_splat(alpha), f32x4_splat(py * py), f32x4_splat(0.5));
        let (centre, rim) = (f32x4_splat(cx), f32x4_splat(radius + 0.5));
        let n = fills.len().min(rings.len()) / 4 * 4;
        for k in (0..n).step_by(4) {
            let x = f32x4_add(f32x4(x0, x0 + 1.0, x0 + 2.0, x0 + 3.0), f32x4_splat(k as f32));
            let px = f32x4_sub(f32x4_add(x, half), centre);
            let d = f32x4_sqrt(f32x4_add(f32x4_mul(px, px), py2));
            if filled {
                quantise(f32x4_mul(a, clamp(f32x4_sub(rim, d))), &mut fills[k..k + 4]);
            }
            if let Some(w) = ring {
                let edge = f32x4_sub(f32x4_splat(w / 2.0 + 0.5), f32x4_abs(f32x4_sub(d, f32x4_splat(radius))));
                quantise(f32x4_mul(a, f32x4_pmin(clamp(edge), f32x4_splat(w))), &mut rings[k..k + 4]);
            }
        }
        n
    }

    /// `(s·a + d·(256 − a) + 128) >> 8` per channel of four pixels, at their opacities `a`.
    #[inline(always)]
    pub fn over(px: &mut [u8; 16], s: &[u16; 16], a: &[u16; 4]) {
        let packed = a.iter().rev().fold(0u64, |v, &x| v << 16 | u64::from(x));
        let a = u16x8_min(u64x2(packed, 0), u16x8_splat(256));
        // Each pixel's opacity in its four channels' lanes.
        let a0 = i8x16_shuffle::<0, 1, 0, 1, 0, 1, 0, 1, 2, 3, 2, 3, 2, 3, 2, 3>(a, a);
        let a1 = i8x16_shuffle::<4, 5, 4, 5, 4, 5, 4, 5, 6, 7, 6, 7, 6, 7, 6, 7>(a, a);
        let (s0, s1) = load_halves(s);
        let (full, half) = (u16x8_splat(256), u16x8_splat(128));
        let d = load(px);
        let blend = |s: v128, d: v128, a: v128| {
            u16x8_shr(u16x8_add(u16x8_add(u16x8_mul(s, a), u16x8_mul(d, u16x8_sub(full, a))), half), 8)
        };
        let lo = blend(s0, u16x8_extend_low_u8x16(d), a0);
        let hi = blend(s1, u16x8_extend_high_u8x16(d), a1);
        store(px, u8x16_narrow_i16x8(lo, hi));
    }
}

/// [`discs`] for many small discs: the coverage of a disc depends only on where its centre falls
/// within its pixel, so it is computed once per sub-pixel position and stamped, in blocks of
/// four pixels: a hundred thousand particles cost a few milliseconds rather than forty.
///
/// Filled discs without a ring that land on the same pixel at the same sub-pixel position
/// (particles of one wall seen sweep after sweep: dozens per pixel) are stamped once, at the
/// opacity that many of them compound to, `1 − (1 − a)ⁿ`: what drawing them one over another
/// gives, up to rounding.
#[allow(clippy::too_many_arguments)]
fn stamp_discs(
    c: &mut Canvas,
    centres: &[(f32, f32)],
    radius: f32,
    colour: [u8; 4],
    alpha: f32,
    filled: bool,
    outline: Option<([u8; 4], f32)>,
    reach: i32,
) {
    let a = alpha.clamp(0.0, 1.0);
    let side = 2 * reach + 1;
    let fill_src = Packed::of(colour);
    let ring_src = Packed::of(outline.map_or([0; 4], |(c, _)| c));
    // Each stamp's shape: its blocks' places and their pixels' fill and ring opacities (0–1),
    // row by row.
    type Shape = Vec<(i32, i32, [f32; RUN], [f32; RUN])>;
    let shapes: Vec<Shape> = (0..SUBPIXEL * SUBPIXEL)
        .map(|k| {
            let fx = ((k % SUBPIXEL) as f32 + 0.5) / SUBPIXEL as f32;
            let fy = ((k / SUBPIXEL) as f32 + 0.5) / SUBPIXEL as f32;
            let cover = |x: i32, y: i32| {
                let (px, py) = (x as f32 + 0.5 - fx, y as f32 + 0.5 - fy);
                let d = (px * px + py * py).sqrt();
                let fill = if filled { (radius + 0.5 - d).clamp(0.0, 1.0) } else { 0.0 };
                let ring = outline.map_or(0.0, |(_, w)| (w / 2.0 + 0.5 - (d - radius).abs()).clamp(0.0, 1.0).min(w));
                (fill * a, ring * a)
            };
            let mut shape = Shape::new();
            for y in -reach..=reach {
                let inked: Vec<i32> = (-reach..=reach).filter(|&x| cover(x, y) != (0.0, 0.0)).collect();
                let (Some(&first), Some(&last)) = (inked.first(), inked.last()) else { continue };
                // Whole blocks, kept within the disc's box where they fit (ending at its right
                // edge if need be); the pixels past the ink are zeros, which leave a pixel as is.
                let len = (last - first + RUN as i32) / RUN as i32 * RUN as i32;
                let start = if len <= side { first.min(reach + 1 - len) } else { first };
                for dx in (start..start + len).step_by(RUN) {
                    let (fill, ring) = (
                        std::array::from_fn(|i| cover(dx + i as i32, y).0),
                        std::array::from_fn(|i| cover(dx + i as i32, y).1),
                    );
                    shape.push((y, dx, fill, ring));
                }
            }
            shape
        })
        .collect();
    // A shape's blocks for `n` discs one over another: a row's fill blocks, then its ring blocks
    // (each pixel gets its fill, then its ring). One disc: its opacities in 1/256ths, as
    // [`discs`] rounds them.
    let blocks = |shape: &Shape, n: u32| -> Vec<Block> {
        let quantise = |o: f32| {
            if n == 1 {
                return (o * 256.0) as u16;
            }
            // What is left of the pixel after n discs, each at its own rounded opacity.
            let one = 1.0 - f32::from((o * 256.0) as u16) / 256.0;
            let mut left = 1.0f32;
            for _ in 0..n {
                left *= one;
            }
            ((1.0 - left) * 256.0 + 0.5) as u16
        };
        let mut out = Vec::new();
        let mut k = 0;
        while k < shape.len() {
            let row = shape[k].0;
            let end = shape[k..].iter().position(|b| b.0 != row).map_or(shape.len(), |e| k + e);
            for &(dy, dx, fill, _) in &shape[k..end] {
                out.extend(Block::new(dy, dx, fill_src, fill.map(quantise)));
            }
            for &(dy, dx, _, ring) in &shape[k..end] {
                out.extend(Block::new(dy, dx, ring_src, ring.map(quantise)));
            }
            k = end;
        }
        out
    };
    let (w, h) = (c.w, c.h);
    // Each disc as its pixel and sub-pixel position, in one number.
    let (gw, sub_bits) = ((w + 2 * reach) as u32, (SUBPIXEL * SUBPIXEL).trailing_zeros());
    let mut keys: Vec<u32> = centres
        .iter()
        .filter_map(|&(cx, cy)| {
            if !(cx.is_finite() && cy.is_finite()) {
                return None;
            }
            let (fx, fy) = (cx.floor(), cy.floor());
            let (ix, iy) = (fx as i32, fy as i32);
            if ix + reach < 0 || iy + reach < 0 || ix - reach >= w || iy - reach >= h {
                return None;
            }
            let sx = (((cx - fx) * SUBPIXEL as f32) as usize).min(SUBPIXEL - 1);
            let sy = (((cy - fy) * SUBPIXEL as f32) as usize).min(SUBPIXEL - 1);
            let place = (iy + reach) as u32 * gw + (ix + reach) as u32;
            Some(place << sub_bits | (sy * SUBPIXEL + sx) as u32)
        })
        .collect();
    // Only discs that compound by their count are merged: filled, no ring.
    let merge = outline.is_none();
    if merge {
        radix_sort(&mut keys);
    }
    let singles: Vec<Vec<Block>> = shapes.iter().map(|s| blocks(s, 1)).collect();
    // Stamps for n discs at once, made as counts turn up: (shape, n) → blocks.
    let mut multiples: Vec<Vec<(u32, Vec<Block>)>> = shapes.iter().map(|_| Vec::new()).collect();
    let mut k = 0;
    while k < keys.len() {
        let key = keys[k];
        let n = if merge { keys[k..].iter().take_while(|&&q| q == key).count() } else { 1 };
        k += n;
        let (place, sub) = (key >> sub_bits, (key & ((1 << sub_bits) - 1)) as usize);
        let (ix, iy) = ((place % gw) as i32 - reach, (place / gw) as i32 - reach);
        let stamp = match n {
            1 => &singles[sub],
            _ => {
                let made = &mut multiples[sub];
                let at = match made.iter().position(|(m, _)| *m == n as u32) {
                    Some(at) => at,
                    None => {
                        made.push((n as u32, blocks(&shapes[sub], n as u32)));
                        made.len() - 1
                    }
                };
                &made[at].1
            }
        };
        // The blocks stay within the disc's box but for rows wider than it can hold in whole
        // blocks (a box narrower than a block): those discs are clipped pixel by pixel.
        let whole = ix - reach >= 0 && iy - reach >= 0 && ix + reach + RUN as i32 <= w && iy + reach < h;
        for b in stamp {
            let (x, y) = (ix + b.dx, iy + b.dy);
            if whole {
                let start = ((y * w + x) * 4) as usize;
                if let Some(px) = c.data.get_mut(start..).and_then(|p| p.first_chunk_mut::<{ 4 * RUN }>()) {
                    blend_block(px, b);
                }
                continue;
            }
            // Cut by the canvas edge: pixel by pixel, clipped.
            if y < 0 || y >= h {
                continue;
            }
            for k in 0..RUN {
                let x = x + k as i32;
                if x < 0 || x >= w {
                    continue;
                }
                if let Some(px) = c.data.get_mut(((y * w + x) * 4) as usize..) {
                    mix(px, b.src, b.alpha(k));
                }
            }
        }
    }
}

/// Sorts `keys` by their 33 low bits (all of a u32): three passes of an 11-bit counting sort,
/// a fraction of a comparison sort's time for a hundred thousand.
fn radix_sort(keys: &mut Vec<u32>) {
    const DIGIT: u32 = 11;
    let mut spare = vec![0u32; keys.len()];
    for pass in 0..3 {
        let shift = pass * DIGIT;
        let digit = |k: u32| ((k >> shift) & ((1 << DIGIT) - 1)) as usize;
        let mut starts = vec![0usize; (1 << DIGIT) + 1];
        for &k in keys.iter() {
            starts[digit(k) + 1] += 1;
        }
        for i in 1..starts.len() {
            starts[i] += starts[i - 1];
        }
        for &k in keys.iter() {
            let d = digit(k);
            spare[starts[d]] = k;
            starts[d] += 1;
        }
        std::mem::swap(keys, &mut spare);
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
    fn the_fill_is_tiny_skias() {
        for (w, h) in [(1, 1), (3, 7), (64, 48), (1200, 900)] {
            let mut fast = Pixmap::new(w, h).expect("size");
            fill(&mut fast, crate::style::BACKGROUND);
            let mut exact = Pixmap::new(w, h).expect("size");
            exact.fill(crate::style::colour(crate::style::BACKGROUND, 1.0));
            assert!(fast.data() == exact.data(), "{w} x {h}");
        }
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

    fn red_ink(pm: &Pixmap) -> u64 {
        pm.pixels().iter().map(|p| u64::from(p.red())).sum()
    }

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

    /// Rays from near the bottom centre to pseudo-random points.
    fn rays(n: usize, w: f32, h: f32, colour: [u8; 4]) -> Vec<Ray> {
        let mut s = 12345u64;
        let mut next = move || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (s >> 40) as f32 / (1u64 << 24) as f32
        };
        (0..n).map(|_| Ray { end: (next() * w, next() * h * 0.9), colour, alpha: 0.05 }).collect()
    }

    #[test]
    fn a_dense_fan_shows_how_many_lines_cross_each_pixel() {
        let (w, h) = (160u32, 120u32);
        let origin = (80.0, 115.0);
        let many = rays(2000, w as f32, h as f32, DENSE_COLOUR);
        // 2,000 lines of ~70 px are more than two canvases of pixels: the density path.
        let mut dense = canvas(w, h);
        fan(&mut dense, origin, &many, 1.0);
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
        // reuse them.
        let many = rays(3000, 160.0, 120.0, DENSE_COLOUR);
        let draw = |w: u32, origin: (f32, f32)| {
            let mut pm = canvas(w, 120);
            fan(&mut pm, origin, &many, 1.0);
            pm
        };
        let first = draw(160, (80.0, 115.0));
        let moved = draw(160, (60.0, 110.0));
        let _wider = draw(170, (80.0, 115.0));
        assert!(first.data() != moved.data());
        assert!(draw(160, (80.0, 115.0)).data() == first.data());
        assert!(draw(160, (60.0, 110.0)).data() == moved.data());
    }

    #[test]
    fn a_sparse_fan_draws_each_line_in_its_colour() {
        let mut pm = canvas(100, 100);
        let few = [
            Ray { end: (90.5, 50.5), colour: [255, 0, 0, 255], alpha: 1.0 },
            Ray { end: (10.5, 50.5), colour: [0, 255, 0, 255], alpha: 1.0 },
        ];
        fan(&mut pm, (50.5, 50.5), &few, 1.0);
        let px = |x, y| pm.pixel(x, y).map(|p| [p.red(), p.green()]);
        assert_eq!(px(80, 50), Some([255, 0]));
        assert_eq!(px(20, 50), Some([0, 255]));
        // Off-canvas and degenerate fans are safe.
        fan(&mut pm, (f32::NAN, 0.0), &few, 1.0);
        fan(&mut pm, (-1e7, 1e7), &rays(5000, 100.0, 100.0, DENSE_COLOUR), 2.0);
        fan(&mut pm, (50.0, 50.0), &[], 1.0);
    }

    #[test]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn stamped_discs_match_discs_drawn_one_by_one() {
        let centres: Vec<(f32, f32)> =
            (0..STAMP_AFTER * 2).map(|k| (5.0 + (k % 8) as f32 * 9.37, 5.0 + (k / 8) as f32 * 8.71)).collect();
        let mut stamped = canvas(90, 90);
        discs(&mut stamped, &centres, 2.2, [255, 255, 255, 255], 0.8, true, Some(([200, 0, 0, 255], 1.0)));
        let mut exact = canvas(90, 90);
        for &c in &centres {
            discs(&mut exact, &[c], 2.2, [255, 255, 255, 255], 0.8, true, Some(([200, 0, 0, 255], 1.0)));
        }
        let (a, b) = (red_ink(&stamped) as f64, red_ink(&exact) as f64);
        assert!((a / b - 1.0).abs() < 0.02, "ink {a} vs {b}");
        for y in 0..90 {
            for x in 0..90 {
                assert!(at(&stamped, x, y).abs_diff(at(&exact, x, y)) <= 48, "({x}, {y})");
            }
        }
        // Discs cut by the canvas edge are clipped, not wrapped to the other side.
        let mut edge = canvas(20, 20);
        discs(&mut edge, &[(0.0, 10.0); STAMP_AFTER], 2.2, [255, 255, 255, 255], 1.0, true, None);
        assert_eq!(at(&edge, 19, 9), 0);
        assert!(at(&edge, 0, 10) > 200);
    }

    #[test]
    fn coincident_discs_stamped_once_compound_as_drawn_one_over_another() {
        // Discs on the same few places (a wall's particles), faint and opaque: merged by count.
        // The places are sub-pixel centres, where a stamp is exact, so that only the merging
        // differs from drawing them one by one.
        let centres: Vec<(f32, f32)> =
            (0..STAMP_AFTER * 8).map(|k| (10.375 + (k % 5) as f32 * 3.25, 12.625 + (k % 3) as f32 * 0.25)).collect();
        let colour = [255u8, 200, 100, 255];
        for alpha in [0.05f32, 0.3, 1.0] {
            let mut stamped = canvas(40, 30);
            discs(&mut stamped, &centres, 2.2, colour, alpha, true, None);
            // The reference, unrounded: over black, a channel is its colour times one minus
            // the product of what each disc (at its opacity in 1/256ths) leaves.
            for y in 0..30 {
                for x in 0..40 {
                    let left: f64 = centres
                        .iter()
                        .map(|&(cx, cy)| {
                            let (px, py) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                            let cover = (2.2 + 0.5 - (px * px + py * py).sqrt()).clamp(0.0, 1.0);
                            1.0 - f64::from((cover * alpha * 256.0) as u16) / 256.0
                        })
                        .product();
                    let px = stamped.pixel(x, y).expect("inside");
                    for (got, want) in [px.red(), px.green(), px.blue()].into_iter().zip(colour) {
                        let want = f64::from(want) * (1.0 - left);
                        assert!((f64::from(got) - want).abs() <= 1.5, "alpha {alpha} ({x}, {y}): {got} vs {want}");
                    }
                }
            }
        }
    }

    #[test]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn discs_drawn_row_by_row_are_the_per_pixel_formula_exactly() {
        // The reference: every pixel of the disc's box, its distance to the centre, the fill
        // then the ring blended over it.
        let reference = |pm: &mut Pixmap, (cx, cy): (f32, f32), radius: f32, alpha: f32, ring: Option<f32>| {
            let (w, h) = (pm.width() as i32, pm.height() as i32);
            let reach = (radius + ring.unwrap_or(0.0) / 2.0 + 1.0).ceil() as i32;
            let data = pm.data_mut();
            for y in (cy.floor() as i32 - reach).max(0)..=(cy.floor() as i32 + reach).min(h - 1) {
                for x in (cx.floor() as i32 - reach).max(0)..=(cx.floor() as i32 + reach).min(w - 1) {
                    let (px, py) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                    let d = (px * px + py * py).sqrt();
                    let k = ((y * w + x) * 4) as usize;
                    let fill = (radius + 0.5 - d).clamp(0.0, 1.0);
                    mix(&mut data[k..], Packed::of([255, 255, 255, 255]), ((alpha * fill).min(1.0) * 256.0) as u32);
                    if let Some(rw) = ring {
                        let cover = (rw / 2.0 + 0.5 - (d - radius).abs()).clamp(0.0, 1.0).min(rw);
                        mix(&mut data[k..], Packed::of([200, 0, 0, 255]), ((alpha * cover).min(1.0) * 256.0) as u32);
                    }
                }
            }
        };
        for (centre, radius, alpha, ring) in [
            ((20.3, 17.8), 7.4, 0.8, Some(1.5)),
            ((1.2, 38.5), 12.0, 1.0, Some(2.0)),
            ((30.0, 20.0), 3.0, 0.35, None),
            ((39.9, 0.1), 24.0, 0.6, Some(1.5)),
            // Only the rim on the canvas, the interior wholly off it.
            ((-12.0, 20.0), 12.0, 1.0, Some(2.0)),
        ] {
            let mut fast = canvas(40, 40);
            let outline = ring.map(|w| ([200, 0, 0, 255], w));
            discs(&mut fast, &[centre], radius, [255, 255, 255, 255], alpha, true, outline);
            let mut exact = canvas(40, 40);
            reference(&mut exact, centre, radius, alpha, ring);
            assert!(fast.data() == exact.data(), "disc at {centre:?}, radius {radius}");
        }
    }

    /// wasm's hand-written lanes are the portable blends exactly (the other tests run natively
    /// only; this one runs in the browser: `cargo test --target wasm32-unknown-unknown --lib`).
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    #[wasm_bindgen_test::wasm_bindgen_test]
    fn the_wasm_lanes_are_the_portable_blends() {
        let mut s = 99u32;
        let mut next = move || {
            s = s.wrapping_mul(1_103_515_245).wrapping_add(12345);
            (s >> 8) as u16
        };
        for k in 0..20_000 {
            let px: [u8; 16] = std::array::from_fn(|_| next() as u8);
            let colour = [next() as u8, next() as u8, next() as u8, 255];
            let src: [u16; 16] = std::array::from_fn(|i| u16::from(colour[i % 4]));
            // Opacities 0–256 and past it (clamped), the ends often.
            let a: [u16; 4] = std::array::from_fn(|_| match next() % 4 {
                0 => 0,
                1 => 256 + next() % 300,
                _ => next() % 257,
            });
            let (mut fast, mut slow) = (px, px);
            lanes::over(&mut fast, &src, &a);
            over_block(&mut slow, &src, &a);
            assert_eq!(fast, slow, "over, case {k}");
            let keep: [u16; 16] = std::array::from_fn(|i| 256 - a[i / 4].min(256));
            let share: [u16; 16] = std::array::from_fn(|i| src[i] * a[i / 4].min(256) + 128);
            let (mut fast, mut slow) = (px, px);
            lanes::keep_share(&mut fast, &keep, &share);
            keep_share_block(&mut slow, &keep, &share);
            assert_eq!(fast, slow, "keep and share, case {k}");
        }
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
