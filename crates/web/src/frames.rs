//! The page's one frame queue: every redraw of the map and the table goes through it (a control
//! moved, the pointer hovering, panning or zooming, explain's steps, compare, the timeline, a
//! rig's bytes, a file opened, the simulator), so the page re-clusters and draws at most once per
//! animation frame in all, however many controls change and data arrive within one.
//!
//! A change asks for [`Inner::redraw`]: drawn at once if nothing was drawn at once since the
//! last frame (a typed value, a key press or a click answers straight away, and whatever reads
//! the page next, a screen reader or a test, sees it), else in a later frame. Data that arrives
//! many times a frame asks for [`Inner::redraw_next_frame`]. A frame's callback draws what waits,
//! unless that frame already shows a draw made at once: then it waits one frame more. A
//! control's value is checked and recorded in the session as it changes (`Session::choose`: a
//! refusal is said at once), and the draw re-clusters once for every value recorded meanwhile
//! (`Session::refresh`), leaving the User Timing mark [`RECLUSTER_MARK`]. The JavaScript API,
//! which answers synchronously, and a resized canvas (blank until drawn) use the flush,
//! [`Inner::draw_now`].
//!
//! A draw rewrites the table and the panels only when what they show changed ([`Shown`]): a
//! zoom or a pan redraws the map alone. The table is virtual (`table.rs`: only the rows its scroll
//! box shows are written), so every draw writes it whole.
//!
//! In such a burst, when only the view moves (a zoom or a pan) and a whole frame of the map takes
//! longer than a frame can give it (a hundred thousand particles), a draw shows a preview: the
//! last whole frame moved and scaled (`Session::render_preview`, marked [`PREVIEW_MARK`]), and
//! a whole frame every [`WHOLE_EVERY_MS`]; the second frame in a row with nothing to draw (the
//! gesture rests: a wheel or a pointer often skips a frame and goes on) draws the whole frame,
//! so what stays on screen is always exact.

use std::cell::RefCell;
use std::rc::Rc;

use tiny_skia::Pixmap;
use wasm_bindgen::closure::Closure;
use wasm_bindgen::JsCast;

use super::error::ShellError;
use super::Inner;

/// The User Timing mark left by every re-cluster (for the performance panel and the tests).
pub const RECLUSTER_MARK: &str = "sonarmap:recluster";

/// The User Timing mark left by every preview of the map (for the tests' figures).
pub const PREVIEW_MARK: &str = "sonarmap:preview";

/// A whole frame slower than this (ms) is previewed in a burst that moves only the view: a
/// whole frame and a blit would not fit in a 60 Hz frame.
const PREVIEW_AFTER_MS: f64 = 12.0;

/// In a burst of previews, a whole frame at least this often (ms), so that a long gesture shows
/// what it uncovers.
const WHOLE_EVERY_MS: f64 = 500.0;

/// The object memory catches up with a long file (`Session::catch_up_objects`) only in frames
/// that draw nothing this long (ms) after the last draw: not between a dragged slider's draws.
const CATCH_UP_AFTER_MS: f64 = 150.0;

/// The queue's state, held by [`Inner`].
#[derive(Default)]
pub struct Frames {
    /// Drawn at once since the last frame callback: later changes wait for a frame.
    drawn_at_once: bool,
    /// A draw waits for a frame.
    due: bool,
    /// A draw was made since the last frame that drew nothing: a burst (a drag, a held key).
    busy: bool,
    /// The animation frame requested, if any.
    requested: Option<i32>,
    /// The frame callback ([`attach`] makes it once the shared `Inner` exists).
    callback: Option<Closure<dyn FnMut()>>,
    /// What the table and panels showed when last written.
    shown: Option<Shown>,
    /// The backdrop's last whole frame shows `shown` (but for the view).
    whole_fresh: bool,
    /// How long the last whole frame took to draw, ms, and when it was drawn.
    whole_ms: f64,
    whole_at: f64,
    /// The map shows a preview: the burst's end draws the whole frame.
    previewed: bool,
    /// A frame with nothing to draw passed while a preview is on show: the next one like it
    /// ends the burst.
    paused: bool,
    /// An answer of the objects worker came in a burst: it shows in the burst's next draw, or
    /// is drawn once the burst ends (not a draw of its own between a dragged slider's).
    objects_due: bool,
    /// When the last draw was made (ms, the page's clock): the object memory catches up only
    /// once draws have rested for [`CATCH_UP_AFTER_MS`].
    drawn_at: f64,
}

/// Everything the table, the status line, the controls, the timeline and the ground-truth panel
/// show, less the map's zoom and pan: while it stays the same, a draw leaves them as they are.
/// (The timeline's sweep count, scope and poses are not compared on their own: the status
/// counts the sweeps, and changing the scope or a pose re-analyses, which moves the rows.)
#[derive(PartialEq)]
struct Shown {
    rows: Vec<sonarmap_core::export::ClusterRow>,
    status: String,
    source: String,
    layers: sonarmap_render::Layers,
    preferences: sonarmap_state::preferences::Preferences,
    truth: Option<[sonarmap_core::truth::TruthReport; 3]>,
    /// The objects that persist across sweeps (the Objects table): the answers taken from
    /// the objects worker.
    objects: u32,
    /// The poses estimated from the sweeps, as their list shows them.
    stops: (Vec<sonarmap_state::session::StopRow>, bool),
}

impl Shown {
    /// What `session` shows outside the map.
    fn of(session: &sonarmap_state::session::Session) -> Shown {
        let preferences =
            sonarmap_state::preferences::Preferences { view: Default::default(), ..*session.preferences() };
        Shown {
            rows: session.rows(),
            status: session.status(),
            source: session.source_line(),
            layers: session.layers(),
            preferences,
            truth: session.truth_reports(),
            objects: session.objects_version(),
            stops: (session.stop_rows(), session.estimates_stale()),
        }
    }
}

impl Drop for Frames {
    fn drop(&mut self) {
        if let (Some(id), Some(w)) = (self.requested.take(), web_sys::window()) {
            let _ = w.cancel_animation_frame(id);
        }
    }
}

/// Gives `inner`'s queue its frame callback (once, when the app is made).
pub fn attach(inner: &Rc<RefCell<Inner>>) {
    let weak = Rc::downgrade(inner);
    inner.borrow_mut().frames.callback = Some(Closure::new(move || {
        if let Some(inner) = weak.upgrade() {
            inner.borrow_mut().on_frame();
        }
    }));
}

impl Inner {
    /// Draws the map and the table again: at once if nothing was drawn at once since the last
    /// frame, else in a later frame (errors then go to the console).
    pub fn redraw(&mut self) -> Result<(), ShellError> {
        // Always a frame: it ends the window in which later changes wait.
        self.request_frame();
        if std::mem::replace(&mut self.frames.drawn_at_once, true) {
            self.frames.due = true;
            return Ok(());
        }
        self.draw_queued()
    }

    /// Draws again at the next animation frame (serial chunks, the simulator's ticks: many per
    /// frame).
    pub fn redraw_next_frame(&mut self) {
        self.frames.due = true;
        self.request_frame();
    }

    /// Draws again for the objects worker's answer: in the next frame, or, in a burst, with its
    /// next draw or once it ends.
    pub fn redraw_for_objects(&mut self) {
        if self.frames.busy {
            self.frames.objects_due = true;
            self.request_frame();
        } else {
            self.redraw_next_frame();
        }
    }

    /// Draws now, even if something was drawn this frame, taking whatever waits: the queue's
    /// flush, for callers that need the picture before they return (the JavaScript API,
    /// mounting, a resized canvas).
    pub fn draw_now(&mut self) -> Result<(), ShellError> {
        self.draw(false)
    }

    /// Draws for the queue (`busy` in the middle of a burst).
    fn draw_queued(&mut self) -> Result<(), ShellError> {
        let busy = std::mem::replace(&mut self.frames.busy, true);
        self.draw(busy)
    }

    /// Re-clusters if a choice waits, then draws (`busy`: in the middle of a burst).
    fn draw(&mut self, busy: bool) -> Result<(), ShellError> {
        self.frames.due = false;
        if self.session.refresh().map_err(|e| ShellError::new(e.to_string()))? {
            if let Some(p) = web_sys::window().and_then(|w| w.performance()) {
                let _ = p.mark(RECLUSTER_MARK);
            }
        }
        self.paint(busy)?;
        self.frames.drawn_at = super::js::now_ms();
        // What the draw asked of the objects worker (sweeps to feed, the objects to show) is
        // posted in the next frame (`on_frame`): not from a draw of the demo while the page
        // mounts, which the simulated rig then replaces.
        if self.session.has_object_messages() {
            self.request_frame();
        }
        // The object memory catches up with a long file in the next frames (`on_frame`).
        if self.session.objects_behind() {
            self.request_frame();
        }
        Ok(())
    }

    /// Draws what waits for a frame now (what the JavaScript API reads is then up to date).
    pub fn flush(&mut self) {
        if self.frames.due {
            if let Err(e) = self.draw_now() {
                web_sys::console::error_1(&e.to_string().into());
            }
        }
    }

    /// The Clusters table's scroll box moved: the rows it now shows are written.
    pub fn table_scrolled(&mut self) {
        if let (Some(doc), Some(results), Some(shown)) = (&self.document, &mut self.results, &self.frames.shown) {
            results.scrolled(doc, &self.session, &shown.rows);
        }
    }

    fn request_frame(&mut self) {
        if self.frames.requested.is_some() {
            return;
        }
        if let (Some(w), Some(cb)) = (web_sys::window(), self.frames.callback.as_ref()) {
            self.frames.requested = w.request_animation_frame(cb.as_ref().unchecked_ref()).ok();
        }
    }

    /// The frame callback: draws what waits, unless this frame shows a draw made at once; a
    /// frame with nothing to draw ends the burst.
    fn on_frame(&mut self) {
        self.frames.requested = None;
        self.post_objects();
        if std::mem::take(&mut self.frames.drawn_at_once) {
            // What waits is drawn in a later frame; without it, that frame ends the burst.
            self.request_frame();
            return;
        }
        // Nothing waits: the burst ends (a preview on show is drawn whole, after a second such
        // frame).
        let rest = !self.frames.due;
        if rest && self.frames.previewed && !std::mem::replace(&mut self.frames.paused, true) {
            self.request_frame();
            return;
        }
        self.frames.paused = false;
        if rest {
            self.frames.busy = false;
        }
        if !rest || self.frames.previewed {
            if let Err(e) = self.draw_queued() {
                web_sys::console::error_1(&e.to_string().into());
            }
        }
        if rest {
            self.frames.busy = false;
            if std::mem::take(&mut self.frames.objects_due) {
                self.redraw_next_frame();
            }
        } else {
            self.request_frame();
        }
        // The object memory catching up with a long file after a change: some sweeps in each
        // frame that draws nothing (not while a slider is dragged), then one draw once it has
        // them all.
        if rest && !self.frames.previewed && self.session.objects_behind() {
            if super::js::now_ms() - self.frames.drawn_at < CATCH_UP_AFTER_MS {
                self.request_frame();
            } else {
                let behind = self.session.catch_up_objects();
                self.post_objects();
                if behind {
                    self.request_frame();
                } else {
                    self.redraw_next_frame();
                }
            }
        }
    }

    /// Draws the session at the canvas's backing size and refreshes the table (`busy`: in the
    /// middle of a burst; only the queue calls this).
    fn paint(&mut self, busy: bool) -> Result<(), ShellError> {
        let (w, h) = (self.canvas.width(), self.canvas.height());
        if self.pixmap.as_ref().map(|p| (p.width(), p.height())) != Some((w, h)) {
            self.pixmap = Pixmap::new(w, h); // None for a zero-sized (hidden) canvas
        }
        let dpr = self.map_dpr();
        let shown = Some(Shown::of(&self.session));
        let same = shown == self.frames.shown;
        let performance = web_sys::window().and_then(|w| w.performance());
        let now = || performance.as_ref().map_or(0.0, |p| p.now());
        let mut whole = false;
        if let Some(pixmap) = self.pixmap.as_mut() {
            let f = &mut self.frames;
            // In a burst that moved only the view, a slow map is previewed from its last whole
            // frame (moved and scaled), now and then drawn whole; the burst's end draws it whole.
            let preview =
                busy && same && f.whole_fresh && f.whole_ms > PREVIEW_AFTER_MS && now() - f.whole_at < WHOLE_EVERY_MS;
            let compared = match self.compare.as_mut() {
                Some(c) => c.draw(&self.session, &mut self.raster, pixmap, dpr)?,
                None => false,
            };
            if compared {
                f.whole_fresh = false;
            } else if preview && self.session.render_preview(&self.backdrop, pixmap, dpr).is_some() {
                f.previewed = true;
                if let Some(p) = performance.as_ref() {
                    let _ = p.mark(PREVIEW_MARK);
                }
            } else {
                let began = now();
                self.session.render_with(&mut self.raster, &mut self.backdrop, pixmap, dpr);
                (f.whole_at, f.previewed, whole) = (now(), false, true);
                f.whole_ms = f.whole_at - began;
            }
            super::canvas::blit(&self.ctx, pixmap, &mut self.buffer)?;
        }
        if same {
            // Only the view moved: the table and panels are as they were.
            self.frames.whole_fresh |= whole;
            return Ok(());
        }
        self.frames.whole_fresh = false;
        if let (Some(doc), Some(results)) = (&self.document, &mut self.results) {
            // Noted as shown only once written (a draw before the page's panels are wired
            // must not keep them from their first writing).
            self.frames.whole_fresh = whole;
            if let Some(shown) = &shown {
                results.update(doc, &self.session, &shown.rows);
            }
            self.frames.shown = shown;
            if let Some(root) = doc.document_element() {
                super::sim::update_truth(&root, &self.session);
            }
            self.save_settings();
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use wasm_bindgen_test::*;

    wasm_bindgen_test_configure!(run_in_browser);

    /// Resolves in the next animation frame's callbacks (after those requested before it).
    async fn next_frame() {
        let frame = js_sys::Promise::new(&mut |resolve, _| {
            let _ = web_sys::window().expect("a window").request_animation_frame(&resolve);
        });
        let _ = wasm_bindgen_futures::JsFuture::from(frame).await;
    }

    fn reclusters() -> u32 {
        let p = web_sys::window().and_then(|w| w.performance()).expect("performance");
        p.get_entries_by_name(super::RECLUSTER_MARK).length()
    }

    fn set(root: &web_sys::Element, id: &str, value: &str) {
        let el: web_sys::HtmlInputElement = super::super::dom::find(root, id).expect(id);
        el.set_value(value);
        el.dispatch_event(&web_sys::Event::new("input").expect("event")).expect("dispatch");
    }

    fn text(root: &web_sys::Element, id: &str) -> String {
        super::super::dom::find::<web_sys::Element>(root, id).expect(id).text_content().unwrap_or_default()
    }

    #[wasm_bindgen_test]
    async fn two_controls_changed_in_one_burst_cost_one_recluster() {
        let document = super::super::dom::document().expect("document");
        let root = document.create_element("div").expect("div");
        root.set_inner_html(
            r#"<canvas id="map" style="width:300px;height:200px"></canvas>
            <p id="status"></p><p id="error" hidden></p>
            <input type="range" id="threshold" min="1" max="100" step="0.5">
            <input type="number" id="threshold-number" min="1" max="100" step="0.5">
            <input type="range" id="min-weight" min="1" max="50"><input type="number" id="min-weight-number">
            <select id="method"><option value="sweep">sweep</option><option value="linkage">linkage</option></select>
            <input type="checkbox" id="show-particles"><input type="checkbox" id="show-lines">
            <table><tbody id="clusters-body"></tbody></table>"#,
        );
        document.body().expect("body").append_child(&root).expect("attach");
        let app = super::super::App::mount(root.clone()).expect("mount");
        next_frame().await;
        let start = reclusters();

        // The first change is drawn at once; in the same task the rest of the burst moves two
        // controls, which wait and are applied together.
        let shown = |app: &super::super::App| {
            let i = app.inner.borrow();
            let p = i.session.params();
            assert_eq!(text(&root, "status"), i.session.status(), "the status line shows the session");
            (p.threshold_cm(), p.min_weight())
        };
        let (_, weight) = shown(&app);
        set(&root, "threshold", "2");
        assert_eq!(reclusters(), start + 1, "a lone change re-clusters at once");
        assert_eq!(shown(&app), (2.0, weight), "and is drawn at once");
        for (t, w) in [("3", "2"), ("4", "3"), ("5", "4")] {
            set(&root, "threshold-number", t);
            set(&root, "min-weight", w);
        }
        assert_eq!(reclusters(), start + 1, "the rest waits for a frame");
        assert_eq!(shown(&app), (2.0, weight));
        for _ in 0..3 {
            next_frame().await;
        }
        assert_eq!(reclusters(), start + 2, "both controls' last values in one re-cluster");
        assert_eq!(shown(&app), (5.0, 4));
        drop(app);
        root.remove();
    }
}
