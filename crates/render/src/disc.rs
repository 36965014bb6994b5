//! Discs: the particles (by the hundred thousand), the centroids and the rings that mark a
//! highlight, anti-aliased from each pixel's distance to the centre and blended source-over.
//!
//! Discs up to [`MAX_DISC_RADIUS`] are drawn here: marks of small ones stamped
//! ([`crate::stamp`]), single ones from coverage masks ([`crate::mask`]), both kept by the
//! [`crate::Rasterizer`]; the per-pixel formula row by row ([`discs`], tests only) is the
//! reference they are tested against. Bigger ones (a centroid when zoomed far in) go to
//! [`crate::stroke`].

use tiny_skia::Pixmap;

use crate::blend::Canvas;
#[cfg(test)]
use crate::blend::{lesser, Packed};
use crate::mask::{mask_discs, Masks};
#[cfg(test)]
use crate::stamp::STAMP_AFTER;
use crate::stamp::{stamp_discs, Stamps, KEPT_STAMP_AFTER, MAX_STAMP_REACH};

/// Discs up to this radius (device px) take the fast path (particles, centroids, rings).
pub(crate) const MAX_DISC_RADIUS: f32 = 40.0;

/// Anti-aliased discs of `radius` device px (≤ [`MAX_DISC_RADIUS`]): filled with `colour` if
/// `filled`, then ringed with `outline` (colour, width) if given, as tiny-skia strokes an
/// outline: centred on the rim. Marks of a few small discs (particles) are stamped, the others
/// (centroids, rings) drawn from masks, both kept in `kept` (making a look's stamps or masks is
/// paid once, not per mark).
#[allow(clippy::too_many_arguments)]
pub(crate) fn discs_kept(
    pixmap: &mut Pixmap,
    (stamps, masks): (&mut Stamps, &mut Masks),
    centres: &[(f32, f32)],
    radius: f32,
    colour: [u8; 4],
    alpha: f32,
    filled: bool,
    outline: Option<([u8; 4], f32)>,
) {
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let mut c = Canvas { data: pixmap.data_mut(), w, h };
    let reach = reach(radius, outline);
    if centres.len() >= KEPT_STAMP_AFTER && reach <= MAX_STAMP_REACH {
        stamp_discs(&mut c, Some(stamps), centres, radius, colour, alpha, filled, outline, reach);
    } else {
        mask_discs(&mut c, masks, centres, radius, colour, alpha, filled, outline, reach);
    }
}

/// How many pixels a disc reaches from its centre's.
fn reach(radius: f32, outline: Option<([u8; 4], f32)>) -> i32 {
    (radius + outline.map_or(0.0, |(_, w)| w / 2.0) + 1.0).ceil() as i32
}

/// The discs of [`discs_kept`] without kept stamps or masks, by the per-pixel formula row by
/// row (many small ones stamped): the reference the kept paths are tested against.
#[cfg(test)]
pub(crate) fn discs(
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
    let reach = reach(radius, outline);
    if centres.len() >= STAMP_AFTER && reach <= MAX_STAMP_REACH {
        return stamp_discs(&mut c, None, centres, radius, colour, alpha, filled, outline, reach);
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
            // The pixels either side of the interior (all of them if it is empty), in one loop: one
            // copy of its body in the module.
            for (x0, x1) in [(x0, i0 - 1), (i1 + 1, x1)] {
                if x0 > x1 {
                    continue;
                }
                let n = (x1 - x0 + 1) as usize;
                // In wasm, four pixels at a time by hand (the loops below stay scalar there).
                #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
                let done = crate::lanes::disc_row(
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
                if filled {
                    c.blend_row(x0, y, fill_src, &fills[..n]);
                }
                if outline.is_some() {
                    c.blend_row(x0, y, ring_src, &rings[..n]);
                }
            }
            if i0 > i1 {
                continue;
            }
            let n = (i1 - i0 + 1) as usize;
            if solid >= 256 {
                // `mix` at full opacity is the colour itself (the map is opaque).
                let Some((line, _)) = c.row(i0, y, n) else { continue };
                for px in line.chunks_exact_mut(4) {
                    px.copy_from_slice(&[opaque.0, opaque.1, opaque.2, 255]);
                }
            } else {
                fills[..n].fill(solid);
                c.blend_row(i0, y, fill_src, &fills[..n]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::mix;
    use crate::testing::{at, canvas};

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
