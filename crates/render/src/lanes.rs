//! The blends' lanes in wasm's SIMD128 instructions, by hand (compiled only for wasm32 with
//! `simd128`, which `.cargo/config.toml` turns on).
//!
//! LLVM vectorises [`blend_run`](crate::blend::blend_run)'s and the disc stamps' portable
//! loops natively (SSE2) but not for wasm, where the whole module had not one 16-bit multiply
//! and every channel was blended on its own (the main reason particles and the fan took over
//! twice their native time there). The same integer formulas, so the same pixels: a browser
//! test holds these to the portable blends.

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
pub(crate) fn keep_share(px: &mut [u8; 16], keep: &[u16; 16], share: &[u16; 16]) {
    let d = load(px);
    let ((k0, k1), (s0, s1)) = (load_halves(keep), load_halves(share));
    let lo = u16x8_shr(u16x8_add(u16x8_mul(u16x8_extend_low_u8x16(d), k0), s0), 8);
    let hi = u16x8_shr(u16x8_add(u16x8_mul(u16x8_extend_high_u8x16(d), k1), s1), 8);
    // Every lane is at most 255: the saturating narrowing is exact.
    store(px, u8x16_narrow_i16x8(lo, hi));
}

/// [`discs`](crate::disc::discs)' fill and ring opacities of a row's pixels, four at a time, with
/// the same operations in the same order (so the same values): `(x0, cx, py)` are the first
/// pixel's column, the centre's x and the row's offset from it, `(radius, alpha, filled,
/// ring width)` the disc's. Returns how many pixels it did (a multiple of four; the caller
/// does the rest).
#[cfg(test)]
pub(crate) fn disc_row(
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
pub(crate) fn over(px: &mut [u8; 16], s: &[u16; 16], a: &[u16; 4]) {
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

#[cfg(test)]
mod tests {
    use crate::blend::{keep_share_block, over_block};

    /// wasm's hand-written lanes are the portable blends exactly (in the browser only: `cargo
    /// test --target wasm32-unknown-unknown --lib`).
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
            super::over(&mut fast, &src, &a);
            over_block(&mut slow, &src, &a);
            assert_eq!(fast, slow, "over, case {k}");
            let keep: [u16; 16] = std::array::from_fn(|i| 256 - a[i / 4].min(256));
            let share: [u16; 16] = std::array::from_fn(|i| src[i] * a[i / 4].min(256) + 128);
            let (mut fast, mut slow) = (px, px);
            super::keep_share(&mut fast, &keep, &share);
            keep_share_block(&mut slow, &keep, &share);
            assert_eq!(fast, slow, "keep and share, case {k}");
        }
    }
}
