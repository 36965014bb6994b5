//! Discs drawn one at a time from kept coverage masks: a map's centroids, thousands of them when
//! every sweep is shown, each a disc of its own colour with an outline.
//!
//! A disc's coverage depends only on its radius, opacity, outline width and where its centre
//! falls within its pixel, not on its colours, so a mask of its fill and ring opacities (row by
//! row, in 1/256ths) is made once per look and sub-pixel position and kept ([`Masks`], in the
//! [`crate::Rasterizer`]); drawing a disc is then two [`Canvas::blend_row`]s a row, in its colours. The
//! centre is taken to the nearest quarter pixel (an eighth of a pixel off at most: invisible),
//! as [`crate::stamp`] does; the opacities are those of [`crate::disc::discs`]'s per-pixel formula
//! for that centre.

use crate::blend::{lesser, Canvas, Packed, RUN};
use crate::stamp::{sort_keys, Keys};

/// Sub-pixel positions per axis.
const SUBPIXEL: usize = 4;
/// How many looks' masks are kept at most (the oldest are dropped past it): a
/// map's centroids have a few dozen radii. A look is 16 masks of at most 2·reach + 1 rows of
/// as many pixels (rounded up to whole blocks), 4 bytes a pixel (fill and ring): for a centroid
/// of 24 px (reach 26), at most 53 × 56 × 4 × 16 B = 190 kB; for one of 8 px, 29 kB.
const KEPT_LOOKS: usize = 48;

/// What a mask depends on: radius, opacity, filled, outline width (their bits), and reach.
type Key = (u32, u32, bool, Option<u32>, i32);

/// One row of a mask: its offset from the centre's pixel (rows, first pixel), and its pixels'
/// fill and ring opacities (0–256).
struct Row {
    dy: i32,
    dx: i32,
    fill: Vec<u16>,
    ring: Vec<u16>,
}

/// The masks of one look, one per sub-pixel position.
struct Look {
    key: Key,
    masks: Vec<Vec<Row>>,
}

/// The discs' masks of the looks last drawn, kept between marks and frames. A mask depends only
/// on its look, so it stays valid for ever: what is kept never changes the pixels.
#[derive(Default)]
pub(crate) struct Masks {
    /// Most recently made last.
    kept: Vec<Look>,
}

impl Clone for Masks {
    /// An empty set: masks are cheap to make again, and a clone draws the same.
    fn clone(&self) -> Masks {
        Masks::default()
    }
}

impl Masks {
    /// How many looks' masks are kept.
    pub(crate) fn kept(&self) -> usize {
        self.kept.len()
    }

    /// The masks of `key`, made if need be.
    fn of(&mut self, key: Key) -> &Look {
        let at = match self.kept.iter().position(|l| l.key == key) {
            Some(at) => at,
            None => {
                if self.kept.len() >= KEPT_LOOKS {
                    self.kept.remove(0);
                }
                self.kept.push(make(key));
                self.kept.len() - 1
            }
        };
        &self.kept[at]
    }
}

/// The masks of a look at each sub-pixel position.
fn make(key: Key) -> Look {
    let (radius, alpha, filled, width, reach) = key;
    let (radius, alpha, width) = (f32::from_bits(radius), f32::from_bits(alpha), width.map(f32::from_bits));
    let quantise = |a: f32| (lesser(a, 1.0) * 256.0) as u16;
    let masks = (0..SUBPIXEL * SUBPIXEL)
        .map(|k| {
            let fx = ((k % SUBPIXEL) as f32 + 0.5) / SUBPIXEL as f32;
            let fy = ((k / SUBPIXEL) as f32 + 0.5) / SUBPIXEL as f32;
            let mut rows = Vec::new();
            for dy in -reach..=reach {
                let py = dy as f32 + 0.5 - fy;
                let cover: Vec<(u16, u16)> = (-reach..=reach)
                    .map(|dx| {
                        let px = dx as f32 + 0.5 - fx;
                        let d = (px * px + py * py).sqrt();
                        let fill = if filled { quantise(alpha * (radius + 0.5 - d).clamp(0.0, 1.0)) } else { 0 };
                        let ring = width.map_or(0, |w| {
                            quantise(alpha * lesser((w / 2.0 + 0.5 - (d - radius).abs()).clamp(0.0, 1.0), w))
                        });
                        (fill, ring)
                    })
                    .collect();
                let inked = |c: &(u16, u16)| *c != (0, 0);
                let (Some(first), Some(last)) = (cover.iter().position(inked), cover.iter().rposition(inked)) else {
                    continue;
                };
                // Whole blocks of pixels (the ones past the ink paint nothing): no pixel-by-pixel
                // tail for `blend_run`.
                let len = (last - first + RUN) / RUN * RUN;
                let span = (first..first + len).map(|i| cover.get(i).copied().unwrap_or((0, 0)));
                rows.push(Row {
                    dy,
                    dx: first as i32 - reach,
                    fill: span.clone().map(|c| c.0).collect(),
                    ring: if width.is_some() { span.map(|c| c.1).collect() } else { Vec::new() },
                });
            }
            rows
        })
        .collect();
    Look { key, masks }
}

/// Draws discs of `radius` (reaching `reach` pixels from their centre's) from the masks of
/// `kept`: filled with `colour` if `filled`, then ringed with `outline`. Discs that land on the
/// same pixel at the same sub-pixel position (a static scene's centroids, sweep after sweep)
/// are drawn once, as many of them compound ([`compound_row`]); the discs are drawn in the
/// order of their places.
#[allow(clippy::too_many_arguments)]
pub(crate) fn mask_discs(
    c: &mut Canvas,
    kept: &mut Masks,
    centres: &[(f32, f32)],
    radius: f32,
    colour: [u8; 4],
    alpha: f32,
    filled: bool,
    outline: Option<([u8; 4], f32)>,
    reach: i32,
) {
    let key = (radius.to_bits(), alpha.to_bits(), filled, outline.map(|(_, w)| w.to_bits()), reach);
    let look = kept.of(key);
    let ring_colour = outline.map_or([0; 4], |(c, _)| c);
    let (fill_src, ring_src) = (Packed::of(colour), Packed::of(ring_colour));
    let keys = Keys::new(c.w, reach);
    let mut sorted = keys.of(centres, c.w, c.h);
    sort_keys(&mut sorted);
    let mut k = 0;
    while k < sorted.len() {
        let place = sorted[k];
        let n = sorted[k..].iter().take_while(|&&q| q == place).count();
        k += n;
        let ((ix, iy), sub) = keys.split(place);
        for row in &look.masks[sub] {
            let (x, y) = (ix + row.dx, iy + row.dy);
            if n > 1 {
                compound_row(c, (x, y), n as i32, (colour, &row.fill), (ring_colour, &row.ring));
                continue;
            }
            if filled {
                c.blend_row(x, y, fill_src, &row.fill);
            }
            if outline.is_some() {
                c.blend_row(x, y, ring_src, &row.ring);
            }
        }
    }
}

/// `n` discs' row of a mask, one over another, in one pass: each disc takes a pixel `p` to
/// `p·k + s` per channel (its fill, then its ring: `k = (1 − f)(1 − r)`, `s = F·f·(1 − r) + R·r`
/// for opacities `f`, `r` and colours `F`, `R`), so `n` of them to `p·kⁿ + s·(1 − kⁿ)/(1 − k)`:
/// what drawing them one by one gives, up to rounding.
fn compound_row(c: &mut Canvas, (x, y): (i32, i32), n: i32, fill: ([u8; 4], &[u16]), ring: ([u8; 4], &[u16])) {
    let Some((line, on)) = c.row(x, y, fill.1.len().max(ring.1.len())) else { return };
    for (i, px) in on.zip(line.chunks_exact_mut(4)) {
        let opacity = |(_, a): ([u8; 4], &[u16])| f32::from(a.get(i).copied().unwrap_or(0)) / 256.0;
        let (f, r) = (opacity(fill), opacity(ring));
        let k = (1.0 - f) * (1.0 - r);
        let kn = k.powi(n);
        let spread = if k < 1.0 { (1.0 - kn) / (1.0 - k) } else { 0.0 };
        for ((p, &fc), &rc) in px[..3].iter_mut().zip(&fill.0).zip(&ring.0) {
            let s = f32::from(fc) * f * (1.0 - r) + f32::from(rc) * r;
            *p = (f32::from(*p) * kn + s * spread + 0.5) as u8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::disc::discs;
    use crate::testing::canvas;

    #[test]
    fn masked_discs_are_the_per_pixel_formula_at_quarter_pixel_centres() {
        // At a centre on the quarter-pixel grid the mask is the formula exactly; off it, within
        // an eighth of a pixel's worth of coverage.
        for (centre, radius, alpha, ring) in [
            ((20.375, 17.875), 7.4f32, 0.8f32, Some(1.5f32)),
            ((1.125, 38.625), 12.0, 1.0, Some(2.0)),
            ((30.625, 20.125), 3.0, 0.35, None),
            ((39.875, 0.125), 24.0, 0.6, Some(1.5)),
            ((-11.875, 20.375), 12.0, 1.0, Some(2.0)),
        ] {
            let outline = ring.map(|w| ([200, 0, 0, 255], w));
            let reach = (radius + ring.unwrap_or(0.0f32) / 2.0 + 1.0).ceil() as i32;
            let mut masked = canvas(40, 40);
            let (w, h) = (40, 40);
            let mut c = Canvas { data: masked.data_mut(), w, h };
            mask_discs(&mut c, &mut Masks::default(), &[centre], radius, [255; 4], alpha, true, outline, reach);
            let mut exact = canvas(40, 40);
            discs(&mut exact, &[centre], radius, [255; 4], alpha, true, outline);
            assert!(masked.data() == exact.data(), "disc at {centre:?}, radius {radius}");
        }
    }

    #[test]
    fn coincident_discs_drawn_once_compound_as_drawn_one_over_another() {
        // Faded centroids with outlines, many on a few quarter-pixel places (sweep after sweep),
        // one alone; over black.
        let places = [(12.375f32, 14.625f32), (20.125, 18.875), (26.625, 9.125), (30.875, 20.375)];
        let centres: Vec<(f32, f32)> = (0..40).map(|k| places[if k == 39 { 3 } else { k % 3 }]).collect();
        let (fill, ring) = ([230u8, 120, 40, 255], [240u8, 240, 250, 255]);
        let (radius, width) = (9.0f32, 1.5f32);
        let reach = (radius + width / 2.0 + 1.0).ceil() as i32;
        for alpha in [0.35f32, 1.0, 0.05] {
            let mut merged = canvas(44, 30);
            let mut c = Canvas { data: merged.data_mut(), w: 44, h: 30 };
            mask_discs(&mut c, &mut Masks::default(), &centres, radius, fill, alpha, true, Some((ring, width)), reach);
            // The reference, unrounded: each disc's fill then ring, at their opacities in
            // 1/256ths, one over another in the order of their places (row, then column).
            let mut sorted = centres.clone();
            sorted.sort_by_key(|&(x, y)| (y.floor() as i32, x.floor() as i32));
            let q = |o: f32| f64::from((lesser(alpha * o, 1.0) * 256.0) as u16) / 256.0;
            for y in 0..30u32 {
                for x in 0..44u32 {
                    let mut want = [0.0f64; 3];
                    for &(cx, cy) in &sorted {
                        let (px, py) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                        let d = (px * px + py * py).sqrt();
                        let f = q((radius + 0.5 - d).clamp(0.0, 1.0));
                        let r = q(lesser((width / 2.0 + 0.5 - (d - radius).abs()).clamp(0.0, 1.0), width));
                        for ch in 0..3 {
                            want[ch] = want[ch] * (1.0 - f) + f64::from(fill[ch]) * f;
                            want[ch] = want[ch] * (1.0 - r) + f64::from(ring[ch]) * r;
                        }
                    }
                    let p = merged.pixel(x, y).expect("inside");
                    for (got, want) in [p.red(), p.green(), p.blue()].into_iter().zip(want) {
                        assert!((f64::from(got) - want).abs() <= 1.5, "alpha {alpha} ({x}, {y}): {got} vs {want}");
                    }
                }
            }
        }
    }
}
