//! The map: its view (fitted to the data, then the user's zoom and pan), what is under the
//! pointer (a cluster's centroid, a particle's beam), drawing it, the ground truth of a
//! simulated scene, and comparisons of two maps at the same scale.
//!
//! A frame loop draws with a [`Backdrop`]: the marks a frame begins with as the last one did
//! (the grid while the view stays) are drawn once and copied from then on; while only the view
//! moves, it can show the last whole frame moved and scaled ([`Session::render_preview`]).

use tiny_skia::Pixmap;

use sonarmap_core::analysis::{Analysis, SweepLabel};
use sonarmap_core::cluster::{Cluster, Params};
use sonarmap_core::geometry::Point;
use sonarmap_core::truth::{TrueObject, TruthReport};
use sonarmap_render::{self as render, Beam, Layers, Mark, Rasterizer, View};

use super::text::{compare_label, shown_clusters};
use super::{Session, SessionError};

impl Session {
    /// The view for a canvas of this size, with the user's zoom and pan.
    pub fn view(&self, width: u32, height: u32, dpr: f32) -> View {
        self.prefs.view.apply(&render::fit_view(&self.analysis, width, height, dpr))
    }

    /// Zooms by `factor` about the canvas pixel `(x, y)` (a wheel turn or a pinch).
    pub fn zoom_at(&mut self, width: u32, height: u32, dpr: f32, factor: f64, x: f32, y: f32) {
        let base = render::fit_view(&self.analysis, width, height, dpr);
        self.prefs.view.zoom_at(&base, factor, x, y);
    }

    /// Moves the map by a drag of `(dx, dy)` canvas pixels.
    pub fn pan_by(&mut self, width: u32, height: u32, dpr: f32, dx: f32, dy: f32) {
        let base = render::fit_view(&self.analysis, width, height, dpr);
        self.prefs.view.pan_by(&base, dx, dy);
    }

    /// Back to the fitted view.
    pub fn reset_view(&mut self) {
        self.prefs.view = render::ViewAdjust::default();
    }

    /// The current zoom (1 = fitted).
    pub fn zoom(&self) -> f64 {
        self.prefs.view.zoom
    }

    /// The shown cluster whose centroid disc is under the canvas pixel `(x, y)` of `view`, if any
    /// (the nearest, with a few pixels of slack for fingers).
    pub fn hit(&self, view: &View, x: f32, y: f32) -> Option<(SweepLabel, u32)> {
        let mut best: Option<(f32, SweepLabel, u32)> = None;
        for (g, _) in render::visible_groups(&self.analysis, &self.layers()) {
            for c in g.clusters.iter().filter(|c| c.shown) {
                let (cx, cy) = view.to_px(c.centroid);
                let d = ((cx - x).powi(2) + (cy - y).powi(2)).sqrt();
                let reach = render::style::centroid_radius(c.weight) * view.dpr + 6.0 * view.dpr;
                if d <= reach && best.map_or(true, |(bd, _, _)| d < bd) {
                    best = Some((d, g.sweep, c.id));
                }
            }
        }
        best.map(|(_, s, id)| (s, id))
    }

    /// Shows the beam cone a particle near canvas pixel `(x, y)` came from (within 8 px), or
    /// none; returns whether the drawing changed.
    pub fn hover_beam(&mut self, view: &View, x: f32, y: f32) -> bool {
        let before = self.focus.beam;
        self.focus.beam = if self.prefs.beam_cone { self.beam_near(view, x, y) } else { None };
        self.focus.beam != before
    }

    fn beam_near(&self, view: &View, x: f32, y: f32) -> Option<Beam> {
        let mut best: Option<(f32, Beam)> = None;
        let (vantages, seen) = (self.analysis.vantages(), self.analysis.seen());
        for (g, _) in render::visible_groups(&self.analysis, &self.layers()) {
            for p in &g.particles {
                let (px, py) = view.to_px(p.pos());
                let d = ((px - x).powi(2) + (py - y).powi(2)).sqrt();
                if d <= 8.0 * view.dpr && best.map_or(true, |(bd, _)| d < bd) {
                    let pose = vantages.get(seen.vantage(p) as usize).copied().unwrap_or_default();
                    let origin = Point::new(pose.x, pose.y);
                    let bearing_deg = Point::new(p.pos().x - origin.x, p.pos().y - origin.y).bearing_deg();
                    best = Some((d, Beam { origin, bearing_deg, width_deg: render::BEAM_WIDTH_DEG }));
                }
            }
        }
        best.map(|(_, b)| b)
    }

    /// Highlights a cluster (its particles ringed on the map), or none.
    pub fn set_highlight(&mut self, target: Option<(SweepLabel, u32)>) {
        self.focus.highlight = target;
    }

    /// Draws the map into `pixmap` at pixel ratio `dpr` with the caller's `raster` (which keeps
    /// its scratch buffers and caches from one frame to the next: hold one per canvas).
    pub fn render(&self, raster: &mut Rasterizer, pixmap: &mut Pixmap, dpr: f32) -> View {
        let (view, marks) = self.marks(pixmap, dpr);
        raster.rasterize(pixmap, &marks);
        view
    }

    /// Like [`Self::render`], the same pixels, starting from the `backdrop` the last frames
    /// drew (hold one per canvas, with its `raster`).
    pub fn render_with(&self, raster: &mut Rasterizer, backdrop: &mut Backdrop, pixmap: &mut Pixmap, dpr: f32) -> View {
        let (view, marks) = self.marks(pixmap, dpr);
        backdrop.draw(raster, pixmap, marks);
        backdrop.keep_whole(view, pixmap);
        view
    }

    /// A preview of the map in the current view (zoom and pan), made from the last whole frame
    /// [`Self::render_with`] drew with `backdrop` ([`render::reproject`]: that frame moved and
    /// scaled, nothing drawn), for a caller that knows only the view changed since. `None`, and
    /// nothing drawn, without a whole frame of this canvas's size and pixel ratio.
    pub fn render_preview(&self, backdrop: &Backdrop, pixmap: &mut Pixmap, dpr: f32) -> Option<View> {
        let view = self.view(pixmap.width(), pixmap.height(), dpr);
        let (whole_view, whole) = backdrop.whole.as_ref()?;
        if (whole.width(), whole.height(), whole_view.dpr) != (pixmap.width(), pixmap.height(), view.dpr) {
            return None;
        }
        render::reproject(whole, whole_view, pixmap, &view);
        Some(view)
    }

    /// The view and the map's marks for `pixmap` at pixel ratio `dpr`.
    fn marks(&self, pixmap: &Pixmap, dpr: f32) -> (View, Vec<Mark>) {
        let view = self.view(pixmap.width(), pixmap.height(), dpr);
        // Where the true objects were at the end of the newest sweep on show (walkers move).
        let end =
            render::visible_groups(&self.analysis, &self.layers()).last().map(|(g, _)| g.first_reading + g.readings);
        let truth = self.truth_at(end.unwrap_or(1).saturating_sub(1));
        let underlay = if self.prefs.show_truth { render::truth_marks(&view, &truth) } else { Vec::new() };
        let mut marks = render::marks_over(&self.analysis, &view, self.layers(), underlay);
        // Over the clusters: the objects that persist across sweeps (none: no marks).
        marks.extend(self.with_objects(|_, objects| render::object_marks(&view, objects)));
        // The vantage points estimated from the sweeps, over the map (`stops`).
        marks.extend(self.stop_marks(&view));
        (view, marks)
    }

    /// Replaces a simulated scene's true objects (drawn while [`Self::set_show_truth`] is on).
    pub fn set_truth(&mut self, objects: Vec<TrueObject>) {
        self.source.set_truth(objects);
    }

    /// The true objects, if the data is simulated.
    pub fn truth(&self) -> &[TrueObject] {
        self.source.truth()
    }

    /// The true objects as they were when reading `index` was taken (walkers moved along
    /// their walks, by the rig's clock: `track::Clock`).
    pub fn truth_at(&self, index: usize) -> Vec<TrueObject> {
        let t = self.track_setup().1.at(index);
        self.source.truth().iter().map(|o| o.at(t)).collect()
    }

    /// The clusters on show against the true objects, with the chosen estimate, the mean and
    /// the arc estimate (for the ground-truth panel); `None` without a scene.
    pub fn truth_reports(&self) -> Option<[TruthReport; 3]> {
        let truth = self.source.truth();
        if truth.is_empty() {
            return None;
        }
        let layers = self.layers();
        let visible = render::visible_groups(&self.analysis, &layers);
        // The newest sweep on show: the per-vantage view the panel describes; while a rig
        // streams, the newest complete one (the last is still being swept).
        let following = self.is_live() && self.focus.cursor.is_none() && visible.len() >= 2;
        let (g, _) = if following { visible.get(visible.len() - 2)? } else { visible.last()? };
        let shown: Vec<&Cluster> = g.clusters.iter().filter(|c| c.shown).collect();
        // Walkers where they were in the sweep's middle.
        let truth = self.truth_at(g.first_reading + g.readings.saturating_sub(1) / 2);
        let report = |f: &dyn Fn(&Cluster) -> Point| {
            sonarmap_core::truth::compare(&truth, &shown.iter().map(|c| f(c)).collect::<Vec<_>>())
        };
        let seen = self.analysis.seen();
        Some([report(&|c| c.centroid), report(&|c| c.mean), report(&|c| c.arc(&g.particles, seen))])
    }

    /// Draws the two maps of a comparison at the same scale and centre, and says what each is:
    /// the raw particles against the clustered map (the paper's figures 4 and 6), or the clusters
    /// with the current parameters against those with `other`.
    pub fn render_compare(
        &self,
        raster: &mut Rasterizer,
        other: Option<Params>,
        a: &mut Pixmap,
        b: &mut Pixmap,
        dpr: f32,
    ) -> Result<(String, String), SessionError> {
        let view = self.view(a.width(), a.height(), dpr);
        let view_b = View { width: b.width(), height: b.height(), ..view };
        let layers = self.layers();
        let shown = |an: &Analysis| shown_clusters(an, &layers);
        match other {
            None => {
                raster.render(a, &self.analysis, &view, Layers { raw: true, ..layers });
                raster.render(b, &self.analysis, &view_b, layers);
                let particles: usize =
                    render::visible_groups(&self.analysis, &layers).iter().map(|(g, _)| g.particles.len()).sum();
                Ok((
                    format!("Before: {particles} raw particles"),
                    format!("After: {}", compare_label(&self.params(), shown(&self.analysis))),
                ))
            }
            Some(p) => {
                let mut second = self.analysis.clone();
                second.recluster(p)?;
                raster.render(a, &self.analysis, &view, layers);
                raster.render(b, &second, &view_b, layers);
                Ok((
                    format!("A: {}", compare_label(&self.params(), shown(&self.analysis))),
                    format!("B: {}", compare_label(&p, shown(&second))),
                ))
            }
        }
    }
}

/// The first marks of a canvas's frames, drawn once: while a frame begins as the last one did
/// (the same view, so the same grid; while a slider moves, often the same clusters too), it
/// starts from a copy of those marks' pixels and draws only the rest. The pixels are those of
/// drawing every mark, since the marks are drawn one after the other over what the pixmap holds.
///
/// It holds the last frame's marks, the length of the beginning drawn, and those pixels (one
/// pixmap the canvas's size); and the last whole frame with its view, for previews
/// ([`Session::render_preview`]; another pixmap the canvas's size).
#[derive(Default)]
pub struct Backdrop {
    /// The last frame's marks.
    last: Vec<Mark>,
    /// How many of them `pixels` holds, drawn over the map's background.
    kept: usize,
    pixels: Option<Pixmap>,
    /// The last whole frame and its view.
    whole: Option<(View, Pixmap)>,
}

impl Backdrop {
    /// Draws `marks` into `pixmap` with `raster`, from the kept pixels as far as the marks
    /// begin as the last frame's did.
    fn draw(&mut self, raster: &mut Rasterizer, pixmap: &mut Pixmap, marks: Vec<Mark>) {
        let same = marks.iter().zip(&self.last).take_while(|(a, b)| a == b).count();
        let size = (pixmap.width(), pixmap.height());
        if same < self.kept || self.pixels.as_ref().map(|p| (p.width(), p.height())) != Some(size) {
            self.kept = 0;
        }
        if same > self.kept {
            if self.kept == 0 {
                self.pixels = Pixmap::new(size.0, size.1);
            }
            if let Some(pixels) = self.pixels.as_mut() {
                if self.kept == 0 {
                    raster.rasterize(pixels, &[]);
                }
                for m in &marks[self.kept..same] {
                    raster.rasterize_one(pixels, m);
                }
                self.kept = same;
            }
        }
        match self.pixels.as_ref().filter(|_| self.kept > 0) {
            Some(pixels) => {
                pixmap.data_mut().copy_from_slice(pixels.data());
                for m in &marks[self.kept..] {
                    raster.rasterize_one(pixmap, m);
                }
            }
            None => raster.rasterize(pixmap, &marks),
        }
        self.last = marks;
    }
}

impl Backdrop {
    /// Keeps `pixmap`, a whole frame of `view`, for previews.
    fn keep_whole(&mut self, view: View, pixmap: &Pixmap) {
        match self.whole.as_mut() {
            Some((v, pm)) if (pm.width(), pm.height()) == (pixmap.width(), pixmap.height()) => {
                pm.data_mut().copy_from_slice(pixmap.data());
                *v = view;
            }
            _ => self.whole = Some((view, pixmap.clone())),
        }
    }
}

impl std::fmt::Debug for Backdrop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Backdrop").field("kept_marks", &self.kept).finish()
    }
}
