//! The pixel arithmetic every fast path shares: the pixmap as a bare canvas, integer
//! source-over blending of an opaque colour (one pixel at a time, and in runs of pixels that the
//! compiler turns into vector instructions), and the background fill.
//!
//! The map is always opaque, so a blend needs no destination alpha: `(src·a + dst·(256 − a) +
//! 128) / 256` per channel, with the opacity `a` in 256ths. One formula here, so every mark
//! rounds alike. In wasm the runs go through `lanes`' SIMD128 instructions instead of
//! the portable loops (the same formulas, so the same pixels).

use tiny_skia::Pixmap;

/// The pixels as premultiplied RGBA, with the map's size.
pub(crate) struct Canvas<'a> {
    pub(crate) data: &'a mut [u8],
    pub(crate) w: i32,
    pub(crate) h: i32,
}

impl Canvas<'_> {
    /// The pixels of row `y` from column `x` on for `len` pixels, clipped to the canvas: their
    /// bytes, and which of the `len` they are; `None` when none is on the canvas. Every mark's
    /// row of coverage reaches the pixmap through here (one copy of it in the page's module: a
    /// call a row costs nothing beside the row's blend).
    #[inline(never)]
    pub(crate) fn row(&mut self, x: i32, y: i32, len: usize) -> Option<(&mut [u8], std::ops::Range<usize>)> {
        if y < 0 || y >= self.h {
            return None;
        }
        let skip = (-i64::from(x)).max(0) as usize;
        let end = (len as i64).min(i64::from(self.w) - i64::from(x));
        if end <= skip as i64 {
            return None;
        }
        let end = end as usize;
        let start = (y as usize * self.w as usize + (i64::from(x) + skip as i64) as usize) * 4;
        let line = self.data.get_mut(start..start + (end - skip) * 4)?;
        Some((line, skip..end))
    }

    /// Blends `src` at the opacities `alphas` (0–256) onto row `y` from column `x` on
    /// ([`blend_run`]), clipped to the canvas.
    pub(crate) fn blend_row(&mut self, x: i32, y: i32, src: Packed, alphas: &[u16]) {
        if let Some((line, on)) = self.row(x, y, alphas.len()) {
            blend_run(line, src, &alphas[on]);
        }
    }
}

/// `a.min(b)` as one comparison (`b` never NaN). wasm has no instruction with `f32::min`'s NaN
/// rule, so that is a call to `fminf`: in a per-pixel loop, a large part of its time.
#[inline(always)]
pub(crate) fn lesser(a: f32, b: f32) -> f32 {
    if a < b {
        a
    } else {
        b
    }
}

/// `a.max(b)` as one comparison (`b` never NaN); see [`lesser`].
#[inline(always)]
pub(crate) fn greater(a: f32, b: f32) -> f32 {
    if a > b {
        a
    } else {
        b
    }
}

/// `v.clamp(lo, hi)` for bounds computed at run time, without its panic: `f32::clamp` asserts
/// `lo <= hi` with a message that formats both floats, and that one message keeps the standard
/// library's float printing (about 5 kB gzipped) in the page's module. Same result as `clamp`
/// wherever `clamp` returns (NaN stays NaN); where it would panic, the upper bound wins.
#[inline(always)]
pub(crate) fn within(v: f32, lo: f32, hi: f32) -> f32 {
    let v = if v < lo { lo } else { v };
    if v > hi {
        hi
    } else {
        v
    }
}

/// An opaque colour laid out for [`mix`]: red and blue in one word, green and alpha in another.
#[derive(Clone, Copy)]
pub(crate) struct Packed {
    pub(crate) rb: u32,
    pub(crate) ga: u32,
}

impl Packed {
    pub(crate) fn of(c: [u8; 4]) -> Packed {
        Packed { rb: u32::from(c[0]) | u32::from(c[2]) << 16, ga: u32::from(c[1]) | 255 << 16 }
    }
}

/// Integer source-over of `src` at opacity `a` (0–256, in 1/256ths) onto the RGBA pixel `px`,
/// two channels per multiply (each product fits its 16-bit lane). Exact enough for 8-bit
/// channels, and the map's most frequent operation.
#[inline(always)]
pub(crate) fn mix(px: &mut [u8], src: Packed, a: u32) {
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
pub(crate) fn fill(pixmap: &mut Pixmap, colour: [u8; 4]) {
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

/// Pixels blended at a time by [`blend_run`]: the width of a 128-bit vector of 16-bit lanes,
/// twice.
pub(crate) const RUN: usize = 4;

/// Source-over of `src` onto a run of pixels at per-pixel opacities `alphas` (0–256), with
/// [`mix`]'s rounding: `(src·a + dst·(256 − a) + 128) / 256` per channel, which never passes
/// 16 bits. Written lane by lane over fixed blocks of pixels so that the compiler blends them
/// with vector instructions (SSE2 natively, SIMD128 in wasm); spans of zero opacity are
/// skipped.
pub(crate) fn blend_run(px: &mut [u8], src: Packed, alphas: &[u16]) {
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
        crate::lanes::over(p, &s, a);
        #[cfg(not(all(target_arch = "wasm32", target_feature = "simd128")))]
        over_block(p, &s, a);
    }
    for (p, &a) in blocks.into_remainder().chunks_exact_mut(4).zip(opacities.remainder()) {
        mix(p, src, u32::from(a));
    }
}

/// `(s·a + d·(256 − a) + 128) >> 8` per channel of four pixels at their opacities `a`, in
/// portable code (vectorised natively; `lanes::over` in wasm).
#[inline(always)]
#[cfg_attr(all(target_arch = "wasm32", target_feature = "simd128"), allow(dead_code))]
pub(crate) fn over_block(px: &mut [u8; 4 * RUN], s: &[u16; 4 * RUN], a: &[u16; RUN]) {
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
/// `lanes::keep_share` in wasm).
#[inline(always)]
#[cfg_attr(all(target_arch = "wasm32", target_feature = "simd128"), allow(dead_code))]
pub(crate) fn keep_share_block(px: &mut [u8; 4 * RUN], keep: &[u16; 4 * RUN], share: &[u16; 4 * RUN]) {
    let d: [u16; 4 * RUN] = std::array::from_fn(|i| u16::from(px[i]));
    let mut out = [0u16; 4 * RUN];
    for i in 0..4 * RUN {
        out[i] = (d[i] * keep[i] + share[i]) >> 8;
    }
    *px = std::array::from_fn(|i| out[i] as u8);
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
