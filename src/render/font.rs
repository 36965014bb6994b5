//! A tiny stroke font for map labels: digits, a few letters and signs, drawn as polylines.
//!
//! tiny-skia draws no text. Labels on the map are short ("50 cm", "90°", "12"), so a hand-made
//! stroke font (glyphs as polylines on a 4 × 6 grid) is enough, costs a few hundred bytes instead
//! of a font file, scales crisply to any pixel ratio, and draws the same in the page, the CLI's
//! images and the render tests. Characters it lacks are drawn as a small open box, so a missing
//! glyph is visible rather than silently dropped.

use tiny_skia::Pixmap;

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
    let unit = size_px / CAP_UNITS;
    let width = text_width(text, size_px);
    let mut pen = match anchor {
        Anchor::Start => x,
        Anchor::Middle => x - width / 2.0,
        Anchor::End => x - width,
    };
    let mut strokes: Vec<Vec<(f32, f32)>> = Vec::new();
    for c in text.chars() {
        let (lines, advance) = glyph(c).unwrap_or((BOX, 5.0));
        for line in lines {
            strokes.push(line.iter().map(|&(gx, gy)| (pen + gx * unit, y - gy * unit)).collect());
        }
        pen += advance * unit;
    }
    let width = (size_px / 7.0).max(1.0);
    if width <= super::splat::MAX_LINE_WIDTH {
        // Map labels by the thousand: drawn as thin lines straight into the pixels.
        super::splat::lines(pixmap, &strokes, colour, alpha, width);
    } else {
        super::stroke::polylines(pixmap, &strokes, colour, alpha, width);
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
