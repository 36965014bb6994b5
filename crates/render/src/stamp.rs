//! Many small discs of one size (a map's particles), stamped from precomputed masks.
//!
//! The coverage of a disc depends only on where its centre falls within its pixel, so it is
//! computed once per sub-pixel position and stamped, in blocks of four pixels: a hundred
//! thousand particles cost a few milliseconds rather than forty. Filled discs without a ring
//! that land on the same pixel at the same sub-pixel position (particles of one wall seen sweep
//! after sweep: dozens per pixel) are found by sorting the discs by place ([`radix_sort`]) and
//! stamped once, at the opacity that many of them compound to, `1 − (1 − a)ⁿ`: what drawing
//! them one over another gives, up to rounding.
//!
//! A frame loop keeps the stamps it made ([`Stamps`], in the [`crate::Rasterizer`]): a map
//! shown sweep by sweep draws its particles as thousands of small marks of a dozen looks (the
//! six cluster colours and grey, at two opacities), and making a look's stamps costs more than
//! stamping a few dozen discs with them.

use crate::blend::{Canvas, Packed, RUN};

/// Without kept stamps, discs are stamped when there are at least this many of one size (the
/// tests' reference, [`crate::disc::discs`]).
#[cfg(test)]
pub(crate) const STAMP_AFTER: usize = 32;
/// With kept stamps ([`Stamps`]), marks of at least this many discs are stamped.
pub(crate) const KEPT_STAMP_AFTER: usize = 2;
/// How many looks' stamps [`Stamps`] keeps (the most recently used).
const KEPT_LOOKS: usize = 24;
/// ... and when they are at most this many pixels from centre to edge (particles, not centroids).
pub(crate) const MAX_STAMP_REACH: i32 = 8;
/// Stamps are computed for this many sub-pixel positions per axis (an eighth of a pixel off at
/// most: invisible).
const SUBPIXEL: usize = 4;

/// Four pixels of a stamp in one paint, laid out for [`blend_block`]: where they are from the
/// disc's pixel (rows, pixels), and per channel the paint's share `src·a + 128` and what is
/// left of the pixel, `256 − a`.
#[derive(Clone)]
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

/// [`crate::blend::mix`] of a [`Block`] onto its four pixels: `(dst·(256 − a) + src·a + 128) / 256` per
/// channel in 16-bit lanes (it never passes 16 bits): a few vector instructions.
#[inline(always)]
fn blend_block(px: &mut [u8; 4 * RUN], b: &Block) {
    #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
    crate::lanes::keep_share(px, &b.keep, &b.share);
    #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
    crate::blend::keep_share_block(px, &b.keep, &b.share);
}

/// A stamp's shape: its blocks' places (row, first pixel) and their pixels' fill and ring
/// opacities (0–1), row by row.
type Shape = Vec<(i32, i32, [f32; RUN], [f32; RUN])>;

/// The discs of one mark: radius, opacity (0–1), filled or not, outline (colour, width), and
/// how many pixels they reach from their centre's pixel.
#[derive(Clone, Copy, PartialEq)]
struct Look {
    radius: f32,
    alpha: f32,
    filled: bool,
    outline: Option<([u8; 4], f32)>,
    reach: i32,
}

/// The shape of a disc of `look` at each sub-pixel position of its centre.
fn shapes(look: &Look) -> Vec<Shape> {
    let Look { radius, alpha: a, filled, outline, reach } = *look;
    let side = 2 * reach + 1;
    (0..SUBPIXEL * SUBPIXEL)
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
        .collect()
}

/// A shape's blocks for `n` discs one over another: a row's fill blocks (in `fill`), then its
/// ring blocks (in `ring`): each pixel gets its fill, then its ring. One disc: its opacities in
/// 1/256ths, as [`crate::disc::discs`] rounds them.
fn blocks(shape: &Shape, n: u32, fill: Packed, ring: Packed) -> Vec<Block> {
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
        for &(dy, dx, f, _) in &shape[k..end] {
            out.extend(Block::new(dy, dx, fill, f.map(quantise)));
        }
        for &(dy, dx, _, r) in &shape[k..end] {
            out.extend(Block::new(dy, dx, ring, r.map(quantise)));
        }
        k = end;
    }
    out
}

/// One look's stamps in one paint: for each sub-pixel position, the blocks of one disc, and of
/// `n` coincident ones for the counts met so far.
#[derive(Clone)]
struct Kept {
    look: Look,
    colour: [u8; 4],
    shapes: Vec<Shape>,
    singles: Vec<Vec<Block>>,
    multiples: Vec<Vec<(u32, Vec<Block>)>>,
}

/// The stamps of the looks last drawn ([`KEPT_LOOKS`] of them), kept between marks and frames.
/// A stamp depends only on its look and paint, so they stay valid for ever: what is kept never
/// changes the pixels.
#[derive(Clone, Default)]
pub(crate) struct Stamps {
    /// Most recently used last.
    kept: Vec<Kept>,
}

impl Stamps {
    /// How many looks' stamps are kept.
    pub(crate) fn kept(&self) -> usize {
        self.kept.len()
    }

    /// The stamps of `look` in `colour`, made if need be (the least recently used dropped).
    fn of(&mut self, look: &Look, colour: [u8; 4]) -> &mut Kept {
        let at = match self.kept.iter().position(|k| k.look == *look && k.colour == colour) {
            Some(at) => {
                let k = self.kept.remove(at);
                self.kept.push(k);
                self.kept.len() - 1
            }
            None => {
                if self.kept.len() >= KEPT_LOOKS {
                    self.kept.remove(0);
                }
                let (fill, ring) = paints(look, colour);
                let shapes = shapes(look);
                let singles = shapes.iter().map(|s| blocks(s, 1, fill, ring)).collect();
                let multiples = shapes.iter().map(|_| Vec::new()).collect();
                self.kept.push(Kept { look: *look, colour, shapes, singles, multiples });
                self.kept.len() - 1
            }
        };
        &mut self.kept[at]
    }
}

/// A look's fill and ring paints.
fn paints(look: &Look, colour: [u8; 4]) -> (Packed, Packed) {
    (Packed::of(colour), Packed::of(look.outline.map_or([0; 4], |(c, _)| c)))
}

/// How a disc's place is packed into one number: its pixel on a grid `gw` wide (the canvas
/// widened by the discs' reach each side), shifted past `sub_bits` bits of sub-pixel position.
#[derive(Clone, Copy)]
pub(crate) struct Keys {
    gw: u32,
    sub_bits: u32,
    reach: i32,
}

impl Keys {
    /// The packing for discs reaching `reach` pixels from their centre's on a canvas `w` wide.
    pub(crate) fn new(w: i32, reach: i32) -> Keys {
        Keys { gw: (w + 2 * reach) as u32, sub_bits: (SUBPIXEL * SUBPIXEL).trailing_zeros(), reach }
    }

    /// The key of each disc that reaches the `w` × `h` canvas (others are dropped).
    pub(crate) fn of(&self, centres: &[(f32, f32)], w: i32, h: i32) -> Vec<u32> {
        let Keys { gw, sub_bits, reach } = *self;
        centres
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
            .collect()
    }

    /// A key's pixel `(x, y)` and sub-pixel position.
    pub(crate) fn split(&self, key: u32) -> ((i32, i32), usize) {
        let (place, sub) = (key >> self.sub_bits, (key & ((1 << self.sub_bits) - 1)) as usize);
        (((place % self.gw) as i32 - self.reach, (place / self.gw) as i32 - self.reach), sub)
    }
}

/// [`crate::disc::discs`] for many small discs (at least [`STAMP_AFTER`], or
/// [`KEPT_STAMP_AFTER`] with `kept`; reaching at most `reach` ≤ [`MAX_STAMP_REACH`] pixels from
/// their centre's): stamped, and merged where they coincide (see the module's doc). The stamps
/// come from `kept` (made there if need be), or are made for this call.
#[allow(clippy::too_many_arguments)]
pub(crate) fn stamp_discs(
    c: &mut Canvas,
    kept: Option<&mut Stamps>,
    centres: &[(f32, f32)],
    radius: f32,
    colour: [u8; 4],
    alpha: f32,
    filled: bool,
    outline: Option<([u8; 4], f32)>,
    reach: i32,
) {
    let look = Look { radius, alpha: alpha.clamp(0.0, 1.0), filled, outline, reach };
    let mut own = Stamps::default();
    let stamps = kept.unwrap_or(&mut own).of(&look, colour);
    let (fill_src, ring_src) = paints(&look, colour);
    let (w, h) = (c.w, c.h);
    // Each disc as its pixel and sub-pixel position, in one number.
    let keys = Keys::new(w, reach);
    let mut sorted = keys.of(centres, w, h);
    // Only discs that compound by their count are merged: filled, no ring.
    let merge = outline.is_none();
    if merge {
        sort_keys(&mut sorted);
    }
    let mut k = 0;
    while k < sorted.len() {
        let key = sorted[k];
        let n = if merge { sorted[k..].iter().take_while(|&&q| q == key).count() } else { 1 };
        k += n;
        let ((ix, iy), sub) = keys.split(key);
        let stamp = match n {
            1 => &stamps.singles[sub],
            _ => {
                // Stamps for n discs at once, made as counts turn up.
                let made = &mut stamps.multiples[sub];
                let at = match made.iter().position(|(m, _)| *m == n as u32) {
                    Some(at) => at,
                    None => {
                        made.push((n as u32, blocks(&stamps.shapes[sub], n as u32, fill_src, ring_src)));
                        made.len() - 1
                    }
                };
                &made[at].1
            }
        };
        stamp_one(c, stamp, (ix, iy), reach);
    }
}

/// Blends `stamp` onto the canvas for a disc on pixel `(ix, iy)`.
#[inline(always)]
fn stamp_one(c: &mut Canvas, stamp: &[Block], (ix, iy): (i32, i32), reach: i32) {
    let (w, h) = (c.w, c.h);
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
        // Cut by the canvas edge: clipped.
        c.blend_row(x, y, b.src, &std::array::from_fn::<u16, RUN, _>(|k| b.alpha(k) as u16));
    }
}

/// Sorts `keys`: by insertion for a few (a sweep's particles of one colour: a radix sort's
/// tables would cost more than the sort), by [`radix_sort`] for many.
pub(crate) fn sort_keys(keys: &mut Vec<u32>) {
    if keys.len() >= 256 {
        return radix_sort(keys);
    }
    for i in 1..keys.len() {
        let k = keys[i];
        let mut j = i;
        while j > 0 && keys[j - 1] > k {
            keys[j] = keys[j - 1];
            j -= 1;
        }
        keys[j] = k;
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
    use crate::disc::discs;
    use crate::testing::{at, canvas, red_ink};

    #[test]
    fn the_keys_are_sorted_few_or_many() {
        for n in [0, 1, 2, 7, 255, 256, 3000] {
            let mut keys: Vec<u32> = (0..n as u32).map(|k| k.wrapping_mul(2_654_435_761) >> 7).collect();
            let mut expected = keys.clone();
            expected.sort_unstable();
            sort_keys(&mut keys);
            assert_eq!(keys, expected, "{n} keys");
        }
    }

    #[test]
    fn the_radix_sort_sorts() {
        let mut s = 7u64;
        let mut keys: Vec<u32> = (0..5000)
            .map(|_| {
                s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                (s >> 32) as u32
            })
            .chain([0, u32::MAX, 1 << 31, 5, 5])
            .collect();
        let mut expected = keys.clone();
        expected.sort_unstable();
        radix_sort(&mut keys);
        assert_eq!(keys, expected);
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
}
