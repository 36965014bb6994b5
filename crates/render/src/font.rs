//! A tiny stroke font for map labels: digits, a few letters and signs, drawn as polylines.
//!
//! tiny-skia draws no text. Labels on the map are short ("50 cm", "90°", "12"), so a hand-made
//! stroke font (glyphs as polylines on a 4 × 6 grid) is enough, costs a few hundred bytes instead
//! of a font file, scales crisply to any pixel ratio, and draws the same in the page, the CLI's
//! images and the render tests. Characters it lacks are drawn as a small open box, so a missing
//! glyph is visible rather than silently dropped.
//!
//! A map draws a thousand labels of the same ten digits, so in thin strokes each glyph is drawn
//! once per size, opacity and quarter-pixel position into a patch of opacities, kept
//! (by the [`Rasterizer`](crate::Rasterizer) that draws the labels), and stamped from then on: a fifth
//! of the time of drawing every stroke of every label.

use tiny_skia::Pixmap;

use crate::patch::Patch;
use crate::stroke::Coverage;
use crate::wu::MAX_LINE_WIDTH;

/// Where the anchor point sits on the text's baseline.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    /// The text starts at the anchor.
    Start,
    /// The text is centred on the anchor.
    Middle,
    /// The text ends at the anchor.
    End,
}

/// Grid units of glyph height; a glyph's cap height is 6 units.
const CAP_UNITS: f32 = 6.0;

/// A glyph's polylines: points on the 4 × 6 grid, x right, y up, baseline at 0.
type Strokes = &'static [&'static [(f32, f32)]];

/// The polylines of a glyph and its advance in units.
fn glyph(c: char) -> Option<(Strokes, f32)> {
    let g: (Strokes, f32) = match c {
        '0' => (&[&[(1., 0.), (3., 0.), (4., 1.), (4., 5.), (3., 6.), (1., 6.), (0., 5.), (0., 1.), (1., 0.)]], 5.),
        '1' => (&[&[(1., 5.), (2., 6.), (2., 0.)], &[(1., 0.), (3., 0.)]], 5.),
        '2' => (&[&[(0., 5.), (1., 6.), (3., 6.), (4., 5.), (4., 4.), (0., 0.), (4., 0.)]], 5.),
        '3' => (
            &[
                &[(0., 5.), (1., 6.), (3., 6.), (4., 5.), (4., 4.), (3., 3.), (1.5, 3.)],
                &[(3., 3.), (4., 2.), (4., 1.), (3., 0.), (1., 0.), (0., 1.)],
            ],
            5.,
        ),
        '4' => (&[&[(3., 0.), (3., 6.), (0., 2.), (4., 2.)]], 5.),
        '5' => (&[&[(4., 6.), (0., 6.), (0., 3.5), (3., 3.5), (4., 2.5), (4., 1.), (3., 0.), (0., 0.)]], 5.),
        '6' => (
            &[&[
                (4., 5.),
                (3., 6.),
                (1., 6.),
                (0., 5.),
                (0., 1.),
                (1., 0.),
                (3., 0.),
                (4., 1.),
                (4., 2.5),
                (3., 3.5),
                (0., 3.5),
            ]],
            5.,
        ),
        '7' => (&[&[(0., 6.), (4., 6.), (1.5, 0.)]], 5.),
        '8' => (
            &[&[
                (1., 3.),
                (0., 4.),
                (0., 5.),
                (1., 6.),
                (3., 6.),
                (4., 5.),
                (4., 4.),
                (3., 3.),
                (1., 3.),
                (0., 2.),
                (0., 1.),
                (1., 0.),
                (3., 0.),
                (4., 1.),
                (4., 2.),
                (3., 3.),
            ]],
            5.,
        ),
        '9' => (
            &[&[
                (0., 1.),
                (1., 0.),
                (3., 0.),
                (4., 1.),
                (4., 5.),
                (3., 6.),
                (1., 6.),
                (0., 5.),
                (0., 3.5),
                (1., 2.5),
                (4., 2.5),
            ]],
            5.,
        ),
        '.' => (&[&[(0.5, 0.), (1., 0.), (1., 0.5), (0.5, 0.5), (0.5, 0.)]], 2.),
        '-' => (&[&[(0.5, 3.), (3.5, 3.)]], 5.),
        '+' => (&[&[(0.5, 3.), (3.5, 3.)], &[(2., 1.5), (2., 4.5)]], 5.),
        '°' => (
            &[&[(0.5, 5.), (1., 4.5), (2., 4.5), (2.5, 5.), (2.5, 5.5), (2., 6.), (1., 6.), (0.5, 5.5), (0.5, 5.)]],
            3.5,
        ),
        'c' => (&[&[(4., 3.5), (3., 4.), (1., 4.), (0., 3.), (0., 1.), (1., 0.), (3., 0.), (4., 0.5)]], 5.),
        'm' => (
            &[
                &[(0., 0.), (0., 4.)],
                &[(0., 3.), (1., 4.), (2., 3.), (2., 0.)],
                &[(2., 3.), (3., 4.), (4., 3.), (4., 0.)],
            ],
            5.,
        ),
        'x' => (&[&[(0., 0.), (4., 4.)], &[(0., 4.), (4., 0.)]], 5.),
        'y' => (&[&[(0., 4.), (2., 1.)], &[(4., 4.), (1., -2.)]], 5.),
        'w' => (&[&[(0., 4.), (1., 0.), (2., 3.), (3., 0.), (4., 4.)]], 5.),
        ' ' => (&[], 3.),
        _ => return None,
    };
    Some(g)
}

/// The unknown-character box.
const BOX: Strokes = &[&[(0.5, 0.), (3.5, 0.), (3.5, 6.), (0.5, 6.), (0.5, 0.)]];

/// Width in pixels of `text` at cap height `size_px`.
pub fn text_width(text: &str, size_px: f32) -> f32 {
    let unit = size_px / CAP_UNITS;
    let units: f32 = text.chars().map(|c| glyph(c).map_or(5.0, |g| g.1)).sum();
    // The last glyph's trailing gap is not part of the ink.
    (units - 1.0).max(0.0) * unit
}

/// Draws `text` with its baseline at `y` and cap height `size_px`, in the opaque `colour` at
/// opacity `alpha`.
///
/// For a one-off label: it starts with no glyph patches (see [`crate::Rasterizer`], which keeps
/// them from label to label and frame to frame; the pixels are the same either way).
#[allow(clippy::too_many_arguments)]
pub fn draw_text(
    pixmap: &mut Pixmap,
    text: &str,
    x: f32,
    y: f32,
    size_px: f32,
    anchor: Anchor,
    colour: [u8; 4],
    alpha: f32,
) {
    let caches = (&mut GlyphPatches::default(), &mut Coverage::default());
    draw_text_with(pixmap, caches, text, (x, y), size_px, anchor, colour, alpha);
}

/// [`draw_text`] with the glyph patches kept in `patches` and wide strokes' coverage gathered
/// in `cov`, the text's anchor at `(x, y)`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_text_with(
    pixmap: &mut Pixmap,
    (patches, cov): (&mut GlyphPatches, &mut Coverage),
    text: &str,
    (x, y): (f32, f32),
    size_px: f32,
    anchor: Anchor,
    colour: [u8; 4],
    alpha: f32,
) {
    let unit = size_px / CAP_UNITS;
    let width = text_width(text, size_px);
    let mut pen = match anchor {
        Anchor::Start => x,
        Anchor::Middle => x - width / 2.0,
        Anchor::End => x - width,
    };
    let width = (size_px / 7.0).max(1.0);
    if width <= MAX_LINE_WIDTH {
        // Map labels by the thousand, in thin lines: each glyph stamped from its patch of
        // opacities, drawn once per size, opacity and quarter-pixel position (see `GlyphPatches`).
        if !(pen.is_finite() && y.is_finite() && unit.is_finite()) {
            return;
        }
        let set = patches.for_size(size_px, alpha);
        for c in text.chars() {
            let (lines, advance) = glyph(c).unwrap_or((BOX, 5.0));
            let (px, fx) = quarters(pen);
            let (py, fy) = quarters(y);
            let patch = set.get(c, fx, fy, || {
                let origin = (MARGIN as f32 + fx as f32 / 4.0, set_top(unit) as f32 + fy as f32 / 4.0);
                let segments = lines.iter().flat_map(|line| {
                    line.windows(2).map(move |s| {
                        let at = |(gx, gy): (f32, f32)| (origin.0 + gx * unit, origin.1 - gy * unit);
                        (at(s[0]), at(s[1]))
                    })
                });
                let (w, h) = patch_size(unit);
                Patch::of_lines(w, h, segments, alpha, width)
            });
            patch.stamp(pixmap, px - MARGIN, py - set_top(unit), colour);
            pen += advance * unit;
        }
    } else {
        let mut strokes: Vec<Vec<(f32, f32)>> = Vec::new();
        for c in text.chars() {
            let (lines, advance) = glyph(c).unwrap_or((BOX, 5.0));
            for line in lines {
                strokes.push(line.iter().map(|&(gx, gy)| (pen + gx * unit, y - gy * unit)).collect());
            }
            pen += advance * unit;
        }
        crate::stroke::polylines(pixmap, cov, &strokes, colour, alpha, width);
    }
}

/// Pixels of room a glyph's patch keeps around its strokes (their width and anti-aliasing).
const MARGIN: i32 = 3;

/// `v` to the nearest quarter pixel, as its whole pixel and its quarter (0–3). `floor` rather
/// than `round` (a call in wasm).
fn quarters(v: f32) -> (i32, usize) {
    // Far off any canvas, a glyph is only clipped: kept where the pixel arithmetic cannot wrap.
    let q = (v.clamp(-1e8, 1e8) * 4.0 + 0.5).floor();
    let whole = (q / 4.0).floor();
    (whole as i32, (q - whole * 4.0) as usize & 3)
}

/// The patch row of the baseline, for glyph units of `unit` px: room for the cap height above.
fn set_top(unit: f32) -> i32 {
    MARGIN + (CAP_UNITS * unit).ceil() as i32
}

/// A glyph patch's size: a glyph spans 4.5 units across and 2 below the baseline at most.
fn patch_size(unit: f32) -> (i32, i32) {
    (2 * MARGIN + (4.5 * unit).ceil() as i32 + 2, set_top(unit) + (2.0 * unit).ceil() as i32 + MARGIN + 2)
}

/// The glyph patches of one label size and opacity, by character and quarter-pixel position.
#[derive(Clone)]
struct PatchSet {
    size: u32,
    alpha: u32,
    /// `[slot * 16 + fy * 4 + fx]`, made when first needed.
    patches: Vec<Option<Patch>>,
}

/// Characters with glyphs, each a slot of [`PatchSet::patches`]; the last slot is the box that
/// every other character is drawn as.
const SLOTS: &str = "0123456789.-+° cmxyw";

impl PatchSet {
    fn get(&mut self, c: char, fx: usize, fy: usize, make: impl FnOnce() -> Patch) -> &Patch {
        let slot = SLOTS.chars().position(|s| s == c).unwrap_or(SLOTS.chars().count());
        let at = slot * 16 + fy * 4 + fx;
        self.patches[at].get_or_insert_with(make)
    }
}

/// The glyph patches of the label sizes and opacities last used, newest last: a map draws its
/// labels at one or two sizes and a few opacities (fading older sweeps). A patch is a pure
/// function of its glyph, size, opacity and quarter-pixel position, so what is kept never
/// changes the pixels; past [`GlyphPatches::KEPT`] sizes and opacities the oldest is dropped.
#[derive(Clone, Default)]
pub(crate) struct GlyphPatches {
    sets: Vec<PatchSet>,
}

impl GlyphPatches {
    /// Sets kept; the oldest is dropped past this.
    const KEPT: usize = 6;

    /// How many label sizes and opacities have patches kept.
    pub(crate) fn kept(&self) -> usize {
        self.sets.len()
    }

    fn for_size(&mut self, size_px: f32, alpha: f32) -> &mut PatchSet {
        let key = (size_px.to_bits(), alpha.to_bits());
        let found = self.sets.iter().position(|s| (s.size, s.alpha) == key);
        let at = match found {
            Some(at) => at,
            None => {
                if self.sets.len() == Self::KEPT {
                    self.sets.remove(0);
                }
                let slots = SLOTS.chars().count() + 1;
                self.sets.push(PatchSet {
                    size: key.0,
                    alpha: key.1,
                    patches: (0..slots * 16).map(|_| None).collect(),
                });
                self.sets.len() - 1
            }
        };
        &mut self.sets[at]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_label_character_has_a_glyph() {
        for c in "0123456789.-+° cmxyw".chars() {
            assert!(glyph(c).is_some(), "{c:?}");
        }
        assert!(glyph('Q').is_none());
        // The glyph patches' slots are exactly the characters with glyphs: any other shares the
        // box's slot, so a glyph missing from SLOTS would be stamped as the box.
        for c in (0..0x3000).filter_map(char::from_u32) {
            assert_eq!(glyph(c).is_some(), SLOTS.contains(c), "{c:?}");
        }
    }

    /// The labels' patches against the strokes drawn straight in (as before the patches): the
    /// same ink to within 3 %, and no pixel off by more than a quarter-pixel shift can make.
    #[test]
    fn stamped_glyphs_look_like_the_strokes_drawn_directly() {
        let background = [20u8, 30, 40, 255];
        for (k, &(size, alpha)) in
            [(11.0f32, 1.0f32), (11.0, 0.45), (16.5, 1.0), (8.0, 0.8), (20.0, 1.0)].iter().enumerate()
        {
            let (x, y) = (3.3 + k as f32 * 0.37, 25.6 - k as f32 * 0.21);
            let text = "0123456789 .-+° cmxyw Q";
            let (mut stamped, mut direct) = (Pixmap::new(400, 40).expect("size"), Pixmap::new(400, 40).expect("size"));
            for pm in [&mut stamped, &mut direct] {
                pm.fill(tiny_skia::Color::from_rgba8(background[0], background[1], background[2], 255));
            }
            draw_text(&mut stamped, text, x, y, size, Anchor::Start, [240, 200, 90, 255], alpha);
            let unit = size / CAP_UNITS;
            let mut pen = x;
            let mut strokes: Vec<Vec<(f32, f32)>> = Vec::new();
            for c in text.chars() {
                let (lines, advance) = glyph(c).unwrap_or((BOX, 5.0));
                strokes
                    .extend(lines.iter().map(|l| l.iter().map(|&(gx, gy)| (pen + gx * unit, y - gy * unit)).collect()));
                pen += advance * unit;
            }
            crate::wu::lines(&mut direct, &strokes, [240, 200, 90, 255], alpha, (size / 7.0).max(1.0));
            let ink = |pm: &Pixmap| -> f64 {
                pm.data()
                    .chunks_exact(4)
                    .map(|p| (0..3).map(|i| f64::from(p[i].abs_diff(background[i]))).sum::<f64>())
                    .sum()
            };
            let (a, b) = (ink(&stamped), ink(&direct));
            assert!((a - b).abs() <= 0.01 * b, "size {size}, alpha {alpha}: ink {a} against {b}");
            // Pixel by pixel a quarter-pixel shift moves a line's edge (up to half a level range
            // where a strand's edge crosses a pixel); over 3 × 3 pixels it all but evens out.
            let blurred = |pm: &Pixmap, x: usize, y: usize| -> i32 {
                let mut sum = 0;
                for (dx, dy) in (0..9).map(|k| (k % 3, k / 3)) {
                    let i = ((y + dy) * 400 + x + dx) * 4;
                    sum += (0..3).map(|c| i32::from(pm.data()[i + c])).sum::<i32>();
                }
                sum
            };
            let worst = (0..38 * 398)
                .map(|k| (blurred(&stamped, k % 398, k / 398) - blurred(&direct, k % 398, k / 398)).abs())
                .max()
                .unwrap_or(0);
            assert!(worst <= 9 * 3 * 255 / 10, "size {size}, alpha {alpha}: 3 × 3 pixels off by {worst}");
        }
    }

    #[test]
    fn labels_far_off_the_canvas_are_only_clipped() {
        let mut pm = Pixmap::new(30, 30).expect("size");
        for (x, y) in [(-1e30, 5.0), (5.0, 1e30), (f32::NAN, 5.0), (-20.0, -20.0), (29.5, 29.5), (f32::INFINITY, 0.0)] {
            draw_text(&mut pm, "123", x, y, 11.0, Anchor::End, [255; 4], 1.0);
        }
        draw_text(&mut pm, "123", 10.0, 15.0, 11.0, Anchor::Middle, [255; 4], 1.0);
        assert!(pm.pixels().iter().any(|p| p.alpha() > 0));
    }

    #[test]
    fn width_grows_with_text_and_size() {
        assert_eq!(text_width("", 12.0), 0.0);
        assert!(text_width("100", 12.0) > text_width("10", 12.0));
        assert!((text_width("10", 24.0) - 2.0 * text_width("10", 12.0)).abs() < 1e-4);
    }

    #[test]
    fn text_leaves_ink() {
        let mut pm = Pixmap::new(60, 20).expect("size");
        draw_text(&mut pm, "90°", 2.0, 16.0, 12.0, Anchor::Start, [255; 4], 1.0);
        assert!(pm.pixels().iter().any(|p| p.alpha() > 0));
        // Unknown characters draw a box, not nothing.
        let mut pm2 = Pixmap::new(20, 20).expect("size");
        draw_text(&mut pm2, "Q", 2.0, 16.0, 12.0, Anchor::Start, [255; 4], 1.0);
        assert!(pm2.pixels().iter().any(|p| p.alpha() > 0));
    }
}
