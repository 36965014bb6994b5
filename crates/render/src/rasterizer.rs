//! The rasteriser as an object the caller holds: [`Rasterizer`] owns the scratch buffers and
//! caches that make a frame fast, so a frame loop (the page's canvas, a benchmark) keeps them
//! from one frame to the next, and nothing is hidden in thread-local state.
//!
//! Every mark is drawn by one of the fast paths (thin lines, fans, small discs, labels) or the
//! distance-field strokes for what is too big for them; [`Rasterizer::rasterize_one`] picks.

use std::fmt;

use tiny_skia::Pixmap;

use sonarmap_core::analysis::Analysis;

use crate::disc::MAX_DISC_RADIUS;
use crate::fan::dense::FanCache;
use crate::font::{draw_text_with, GlyphPatches};
use crate::wu::MAX_LINE_WIDTH;
use crate::{blend, disc, fan, marks, stroke, style, wu, Layers, Mark, View};

/// Draws marks into a pixmap, keeping what it works out for one frame to reuse in the next.
///
/// It caches:
/// - for a dense fan of detection lines (one drawn as its density): every sample's distance and
///   bearing from the fan's origin, for one canvas size and origin. A change of view (zoom, pan,
///   another pixel ratio, a resize: any change of the canvas size or of where the sensor lands on
///   it) invalidates them, and the next dense fan works them out again; a new sweep, new
///   particles or another layer setting does not. Its other buffers (the rays in polar form, the
///   binned table, the opacity table) are kept for their memory.
/// - the labels' glyph patches: each glyph's opacities at one text size, opacity and
///   quarter-pixel position, drawn once and stamped from then on. They stay valid for ever (a
///   patch depends only on those); the patches of the six sizes and opacities last used are kept.
/// - the buffer in which wide strokes and large discs gather their coverage, refitted when the
///   pixmap's size changes.
/// - small discs' stamps (a particle's coverage at each sub-pixel position, in its paint), for
///   the looks last drawn: valid for ever, like the glyph patches. Because they are kept, a
///   mark of as few as two particles is stamped (a fresh `Rasterizer` stamps it too).
/// - single discs' (centroids') coverage masks at each sub-pixel position, for the radii,
///   opacities and outline widths last drawn (48 of them): valid for ever too; a clone
///   starts without them.
///
/// None of it changes the pixels: a fresh `Rasterizer` draws every frame exactly as a used one
/// does, only slower (the first frame of a view pays for the tables). So a frame loop should
/// hold one `Rasterizer` and draw every frame with it; the free function
/// [`render`](crate::render) uses a fresh one each call, for one-off drawings (an exported
/// image). A clone copies the caches (they are valid for any pixmap); one `Rasterizer`
/// may draw into pixmaps of different sizes, at the cost of recomputing on each switch.
#[derive(Clone, Default)]
pub struct Rasterizer {
    /// The dense fan's sample places and buffers.
    fan: FanCache,
    /// The labels' glyph patches.
    glyphs: GlyphPatches,
    /// Wide strokes' and large discs' coverage buffer.
    stroke: stroke::Coverage,
    /// Small discs' stamps.
    stamps: crate::stamp::Stamps,
    /// Single discs' masks.
    masks: crate::mask::Masks,
}

impl Rasterizer {
    /// A rasteriser with empty caches (the same as [`Rasterizer::default`]).
    pub fn new() -> Rasterizer {
        Rasterizer::default()
    }

    /// Draws `analysis` into `pixmap` with `view` (whose size should match the pixmap's): the
    /// map's [`marks`](crate::marks), over its background.
    pub fn render(&mut self, pixmap: &mut Pixmap, analysis: &Analysis, view: &View, layers: Layers) {
        self.rasterize(pixmap, &marks(analysis, view, layers));
    }

    /// Draws `marks` into `pixmap` over the map's background, back to front.
    pub fn rasterize(&mut self, pixmap: &mut Pixmap, marks: &[Mark]) {
        blend::fill(pixmap, style::BACKGROUND);
        for m in marks {
            self.rasterize_one(pixmap, m);
        }
    }

    /// Draws one mark over what `pixmap` holds.
    pub fn rasterize_one(&mut self, pixmap: &mut Pixmap, mark: &Mark) {
        match mark {
            Mark::Lines { paths, colour, alpha, width } if *width <= MAX_LINE_WIDTH => {
                wu::lines(pixmap, paths, *colour, *alpha, *width);
            }
            Mark::Fan { origin, rays, width } => fan::fan(pixmap, *origin, rays, *width, &mut self.fan),
            Mark::Discs { centres, radius, colour, alpha, filled, outline } if *radius <= MAX_DISC_RADIUS => {
                let kept = (&mut self.stamps, &mut self.masks);
                disc::discs_kept(pixmap, kept, centres, *radius, *colour, *alpha, *filled, *outline);
            }
            Mark::Lines { paths, colour, alpha, width } => {
                stroke::polylines(pixmap, &mut self.stroke, paths, *colour, *alpha, *width);
            }
            Mark::Discs { centres, radius, colour, alpha, filled, outline } => {
                stroke::discs(pixmap, &mut self.stroke, centres, *radius, *colour, *alpha, *filled, *outline);
            }
            Mark::Text { at, text, size, anchor, colour, alpha } => {
                let caches = (&mut self.glyphs, &mut self.stroke);
                draw_text_with(pixmap, caches, text, *at, *size, *anchor, *colour, *alpha);
            }
        }
    }
}

impl fmt::Debug for Rasterizer {
    /// What is cached, not the caches' contents (a dense fan's table is hundreds of thousands of
    /// numbers).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Rasterizer")
            .field("fan_view", &self.fan.view())
            .field("glyph_sets", &self.glyphs.kept())
            .field("stroke_buffer", &self.stroke.size())
            .field("stamp_looks", &self.stamps.kept())
            .field("mask_looks", &self.masks.kept())
            .finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sonarmap_core::analysis::Scope;
    use sonarmap_core::cluster::{Method, Params};
    use sonarmap_core::geometry::Point;
    use sonarmap_core::log::Log;

    /// A wall of particles seen from one sensor: thousands of detection lines (a dense fan),
    /// centroids with labels.
    fn analysis() -> Analysis {
        let points = (0..6000).map(|k| {
            let t = k as f64 / 6000.0;
            Point::new(-250.0 + 500.0 * t, 180.0 + 20.0 * (t * 40.0).sin())
        });
        let params = Params::new(10.0, 3, Method::Linkage).expect("valid");
        Analysis::new(&Log::from_points(points), Scope::PerSweep, params).expect("valid")
    }

    #[test]
    fn a_held_rasterizer_draws_what_fresh_ones_do() {
        let a = analysis();
        let mut held = Rasterizer::new();
        let base = crate::fit_view(&a, 600, 400, 1.0);
        let zoomed = crate::ViewAdjust { zoom: 2.0, pan_cm: (30.0, 100.0) }.apply(&base);
        let wide = crate::fit_view(&a, 500, 420, 2.5);
        for view in [base, zoomed, base, wide, base] {
            let (w, h) = (view.width, view.height);
            let (mut kept, mut fresh) = (Pixmap::new(w, h).expect("size"), Pixmap::new(w, h).expect("size"));
            let layers = Layers { sweep_angle: Some(60.0), ..Layers::default() };
            held.render(&mut kept, &a, &view, layers);
            crate::render(&mut fresh, &a, &view, layers);
            assert!(kept.data() == fresh.data(), "{view:?}");
        }
        // The fan's places are for the last view; glyph patches and the stroke buffer are kept.
        let debug = format!("{held:?}");
        assert!(debug.contains("fan_view: Some(((600, 400)"), "{debug}");
        assert!(!debug.contains("glyph_sets: 0"), "{debug}");
        // A clone draws the same.
        let mut copy = held.clone();
        let (mut one, mut two) = (Pixmap::new(600, 400).expect("size"), Pixmap::new(600, 400).expect("size"));
        copy.render(&mut one, &a, &base, Layers::default());
        held.render(&mut two, &a, &base, Layers::default());
        assert!(one.data() == two.data());
    }

    #[test]
    fn marks_drawn_one_by_one_are_the_frame() {
        let a = analysis();
        let view = crate::fit_view(&a, 400, 300, 1.0);
        let marks = marks(&a, &view, Layers::default());
        let mut r = Rasterizer::default();
        let (mut whole, mut parts) = (Pixmap::new(400, 300).expect("size"), Pixmap::new(400, 300).expect("size"));
        r.rasterize(&mut whole, &marks);
        blend::fill(&mut parts, style::BACKGROUND);
        for m in &marks {
            r.rasterize_one(&mut parts, m);
        }
        assert!(whole.data() == parts.data());
    }
}
