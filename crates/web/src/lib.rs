//! The browser shell: the only code that touches the DOM, the canvas and browser APIs.
//!
//! JavaScript gets one handle, [`App`]. `App::mount` binds the page's controls, table and canvas;
//! `new App(canvas)` drives a bare canvas (tests, embedding). All the page's state lives in the
//! state crate's [`Session`] (the source on show and the user's preferences); this shell
//! forwards control events to it, draws the core's pixmap onto the canvas and writes the table
//! as text. Every replacement of the source, whoever asks for it (a file, the demo, a scene, a
//! rig, a restore), goes through [`Inner::replace_source`] and so the session's one
//! [`Session::replace_source`]. Every redraw, whoever asks for it, goes through one frame queue
//! ([`frames`]): at most one re-cluster and one draw per animation frame. Listeners and
//! observers are owned by the `App` and detached when it is dropped.
#![cfg(target_arch = "wasm32")]

#[cfg(feature = "bench")]
mod bench;
mod canvas;
mod compare;
mod controls;
mod dom;
mod error;
mod explain;
mod exports;
mod frames;
mod host;
mod inspect;
mod js;
mod keys;
mod loading;
mod objects;
#[cfg(feature = "objects")]
mod objects_worker;
mod panic;
mod rig;
mod serial;
mod sim;
mod stops;
mod storage;
mod table;
mod timeline;
mod tracker;

use std::cell::RefCell;
use std::rc::Rc;

use tiny_skia::Pixmap;
use wasm_bindgen::prelude::*;
use web_sys::{CanvasRenderingContext2d, Document, Element, HtmlCanvasElement};

pub use error::ShellError;
use sonarmap_core::cluster::{Method, Params};
use sonarmap_state::session::{Choice, Session};
use sonarmap_state::source::Source;

/// Where the page keeps its settings between visits.
const SETTINGS_KEY: &str = "sonarmap.settings";

/// What the page's handlers share.
struct Inner {
    session: Session,
    canvas: HtmlCanvasElement,
    ctx: CanvasRenderingContext2d,
    pixmap: Option<Pixmap>,
    /// The map's rasteriser: its scratch buffers and caches (the dense fan's polar table, the
    /// glyph patches) live from one frame to the next.
    raster: sonarmap_render::Rasterizer,
    /// The map's first marks as the last frame drew them (the grid; while a slider moves, often
    /// the whole map): a frame that begins the same way starts from their pixels.
    backdrop: sonarmap_state::session::Backdrop,
    buffer: Vec<u8>,
    dpr: f32,
    document: Option<Document>,
    results: Option<table::ResultsView>,
    rig: rig::Rig,
    /// The second map of before / after and compare mode.
    compare: Option<compare::Compare>,
    /// The settings query last saved to localStorage.
    saved_settings: String,
    /// The page's one frame queue: every redraw goes through it ([`frames`]).
    frames: frames::Frames,
    /// A large file being read by the worker.
    loading: Option<loading::Load>,
    /// The next large file's reader, started while the file is being chosen ([`loading::prewarm`]).
    spare: Option<web_sys::Worker>,
    /// Of the last file the worker read: sweeps it clustered, sweeps the page clustered, and
    /// the worker's wasm memory at the end (bytes).
    load_report: [f64; 3],
    /// The pose search running in its worker ("Estimate poses"), whose answer is wanted.
    poses: Option<web_sys::Worker>,
    /// A stop's vantage point being dragged (Estimate poses): its index and the last pointer
    /// position (cm).
    stop_drag: Option<(usize, sonarmap_core::geometry::Point)>,
    /// How big the map's marks and labels are (1; larger in projector mode).
    ink: f32,
    /// The simulated rig, while it runs.
    sim: Option<sim::SimRig>,
    /// The scene chosen (a preset, a scene's JSON, or `off`), kept in the settings and links.
    scene_choice: String,
    /// The scene editor is on: the map's pointer picks and drags objects.
    editing: bool,
    /// The object picked in the editor.
    selected: Option<usize>,
    /// An object being dragged: its index and the last pointer position (cm).
    dragging: Option<(usize, sonarmap_core::geometry::Point)>,
    /// "Walk to…" was pressed: the object that walks to the map's next click, and its speed (cm/s).
    walk_to: Option<(usize, f64)>,
    /// The bytes of the file on show (its name, and the bytes or the browser's handle to them),
    /// decoded again when the decoder settings change; `None` for the demo, a rig or a scene.
    file: Option<(String, loading::FileData)>,
    /// The objects worker's handle (`tracker`): the object memory runs there.
    objects: Option<tracker::ObjectsWorker>,
}

impl Inner {
    /// The pixel ratio the map is drawn (and hit-tested) at: the screen's, times the ink.
    fn map_dpr(&self) -> f32 {
        self.dpr * self.ink
    }

    /// The page's settings: the session's and the scene.
    fn settings(&self) -> sonarmap_state::settings::Settings {
        sonarmap_state::settings::Settings { scene: Some(self.scene_choice.clone()), ..self.session.settings() }
    }

    /// A link to this page carrying the current settings.
    fn share_link(&self) -> String {
        let q = self.settings().to_query();
        let base = web_sys::window()
            .and_then(|w| {
                let l = w.location();
                Some(format!("{}{}", l.origin().ok()?, l.pathname().ok()?))
            })
            .unwrap_or_default();
        format!("{base}?{q}")
    }

    /// Saves the settings for the next visit when they changed (mounted pages only).
    fn save_settings(&mut self) {
        let q = self.settings().to_query();
        if q != self.saved_settings {
            if let Some(store) = web_sys::window().and_then(|w| w.local_storage().ok().flatten()) {
                let _ = store.set_item(SETTINGS_KEY, &q);
            }
            self.saved_settings = q;
        }
    }

    /// Applies the saved settings, then the page address's (a shared link wins); returns the
    /// values that could not be used.
    fn restore_settings(&mut self) -> Vec<String> {
        let window = web_sys::window();
        let stored = window
            .as_ref()
            .and_then(|w| w.local_storage().ok().flatten())
            .and_then(|s| s.get_item(SETTINGS_KEY).ok().flatten())
            .unwrap_or_default();
        let query = window.as_ref().and_then(|w| w.location().search().ok()).unwrap_or_default();
        let (saved, _) =
            sonarmap_state::settings_query::from_query(&stored, sonarmap_state::settings::Settings::default());
        let (mut settings, problems) = sonarmap_state::settings_query::from_query(&query, saved);
        // A first visit to the simulated rig starts from the classroom's settings; the CLI, a
        // file and the recorded demo sweep keep the paper's.
        let scene = settings.scene.as_deref().unwrap_or(&self.scene_choice);
        if stored.is_empty() && scene != sim::OFF {
            settings.start_classroom(&query);
        }
        let mut problems: Vec<String> = problems.into_iter().map(|p| format!("Link setting skipped: {p}")).collect();
        if let Err(e) = self.session.apply_settings(&settings) {
            problems.push(e.to_string());
        }
        if let Some(scene) = settings.scene {
            self.scene_choice = scene;
        }
        problems
    }

    /// Puts `source` on show through the session's one replacement, which keeps every
    /// preference; `file` is the file behind it, if any. The simulator stops (a scene restarts
    /// it after). On an error nothing changes.
    fn replace_source(&mut self, source: Source, file: Option<(String, loading::FileData)>) -> Result<(), String> {
        self.session.replace_source(source).map_err(|e| e.to_string())?;
        self.sim = None;
        self.poses = None;
        self.file = file;
        Ok(())
    }

    /// Opens a file's bytes with the preferred decoder settings: a log in any dialect, a
    /// recording (one restored from storage too), or a saved session (its data, then its saved
    /// view). Refused while a rig streams.
    fn open_file(&mut self, name: &str, bytes: Vec<u8>) -> Result<(), String> {
        if self.rig.connected {
            return Err("Disconnect the rig before opening a file.".into());
        }
        let named = |e: &dyn std::fmt::Display| format!("{name}: {e}");
        if sonarmap_state::session_file::is_session_file(&bytes) {
            let parts = sonarmap_state::session_file::read_parts(&bytes).map_err(|e| named(&e))?;
            let source = parts.open_source().map_err(|e| named(&e))?;
            let file = (parts.source.clone(), loading::FileData::Bytes(parts.data.clone()));
            self.replace_source(source, Some(file))?;
            return parts.restore_view(&mut self.session).map_err(|e| named(&e));
        }
        let source = Source::open(name, &bytes, self.session.preferences().decoder).map_err(|e| named(&e))?;
        self.replace_source(source, Some((name.to_string(), loading::FileData::Bytes(bytes))))
    }

    /// The bytes behind the session on show: the file, the rig's recording, or the demo;
    /// `None` for a large file, which only the browser holds (read it from [`Self::file_blob`]).
    fn session_data(&self) -> Option<Vec<u8>> {
        match &self.file {
            Some((_, loading::FileData::Bytes(bytes))) => Some(bytes.clone()),
            Some((_, loading::FileData::Blob(_))) => None,
            None => match self.session.recording() {
                // Forgotten in part (stored in the browser): read back whole by the caller.
                Some(r) if r.chunks.first() > 0 => None,
                Some(r) => Some(r.to_text().into_bytes()),
                None => Some(sonarmap_core::demo::DEMO_SWEEP.as_bytes().to_vec()),
            },
        }
    }

    /// The browser's handle to the large file on show, if it is one.
    fn file_blob(&self) -> Option<web_sys::File> {
        match &self.file {
            Some((_, loading::FileData::Blob(f))) => Some(f.clone()),
            _ => None,
        }
    }

    /// Matches the backing store to the canvas's content box (inside its border) at the
    /// screen's pixel ratio, so one map pixel is one device pixel.
    fn fit_to_css_box(&mut self) -> Result<(), ShellError> {
        let dpr = web_sys::window().map_or(1.0, |w| w.device_pixel_ratio()) as f32;
        let css = |v: i32| v.max(0) as f32;
        let w = (css(self.canvas.client_width()) * dpr).round() as u32;
        let h = (css(self.canvas.client_height()) * dpr).round() as u32;
        let changed = canvas::set_backing_size(&self.canvas, w, h) || dpr != self.dpr;
        self.dpr = dpr;
        if changed {
            // At once: a resized canvas is blank until drawn.
            self.draw_now()?;
        }
        Ok(())
    }
}

/// Saves the session file of a live rig whose recording is partly stored in the browser: the
/// rig panel reads it back whole first (for `exports`, which the rig panel uses).
fn save_whole_session(inner: &Rc<RefCell<Inner>>) {
    rig::read_whole(inner, rig::Want::Session);
}

/// The sonarmap page, or a map on a bare canvas.
#[wasm_bindgen]
pub struct App {
    inner: Rc<RefCell<Inner>>,
    _wiring: Option<controls::Wiring>,
    _rig: Option<rig::RigWiring>,
    _exports: Option<exports::ExportWiring>,
    _timeline: Option<timeline::TimelineWiring>,
    _inspect: Option<inspect::InspectWiring>,
    _compare: Option<compare::CompareWiring>,
    _explain: Option<explain::ExplainWiring>,
    _keys: Option<keys::KeyWiring>,
    _scene: Option<sim::SceneWiring>,
}

fn js(e: impl std::fmt::Display) -> JsError {
    JsError::new(&e.to_string())
}

#[wasm_bindgen]
impl App {
    /// A map of the built-in demo on `canvas`, drawn at the canvas's current size, with no
    /// controls bound. The canvas need not be in the document.
    #[wasm_bindgen(constructor)]
    pub fn new(canvas: HtmlCanvasElement) -> Result<App, JsError> {
        panic::install();
        let ctx = canvas::context_2d(&canvas).map_err(js)?;
        let inner = Inner {
            session: Session::demo(),
            canvas,
            ctx,
            pixmap: None,
            raster: sonarmap_render::Rasterizer::new(),
            backdrop: Default::default(),
            buffer: Vec::new(),
            dpr: 1.0,
            document: None,
            results: None,
            rig: rig::Rig::default(),
            compare: None,
            saved_settings: String::new(),
            frames: frames::Frames::default(),
            loading: None,
            spare: None,
            load_report: [0.0; 3],
            poses: None,
            stop_drag: None,
            ink: 1.0,
            sim: None,
            scene_choice: sim::DEFAULT.into(),
            editing: false,
            selected: None,
            dragging: None,
            walk_to: None,
            file: None,
            objects: None,
        };
        let inner = Rc::new(RefCell::new(inner));
        frames::attach(&inner);
        tracker::attach(&inner);
        let app = App {
            inner,
            _wiring: None,
            _rig: None,
            _exports: None,
            _timeline: None,
            _inspect: None,
            _compare: None,
            _explain: None,
            _keys: None,
            _scene: None,
        };
        app.render()?;
        Ok(app)
    }

    /// Binds the page under `root`: the `#map` canvas, the controls, the Clusters table and the
    /// status line (see `www/index.html`), sizes the canvas to its box and keeps it sized.
    pub fn mount(root: Element) -> Result<App, JsError> {
        panic::install();
        let canvas: HtmlCanvasElement = dom::find(&root, "map").map_err(js)?;
        let mut app = App::new(canvas)?;
        let document = dom::document().map_err(js)?;
        {
            let mut inner = app.inner.borrow_mut();
            inner.results = Some(table::ResultsView {
                body: dom::find(&root, "clusters-body").map_err(js)?,
                scroller: match ["clusters-box", "clusters-above", "clusters-below"]
                    .map(|id| dom::find_optional(&root, id))
                {
                    [Some(a), Some(b), Some(c)] => Some((a, b, c)),
                    _ => None,
                },
                status: dom::find(&root, "status").map_err(js)?,
                announce: dom::find_optional(&root, "announce"),
                source: dom::find_optional(&root, "source"),
                method: dom::find_optional(&root, "method"),
                timeline: None,
                persistence: dom::find_optional(&root, "persistence"),
                numbers: [
                    ("threshold", (|s: &Session| s.params().threshold_cm()) as fn(&Session) -> f64),
                    ("threshold-number", |s: &Session| s.params().threshold_cm()),
                    ("min-weight", |s: &Session| f64::from(s.params().min_weight())),
                    ("min-weight-number", |s: &Session| f64::from(s.params().min_weight())),
                    ("min-neighbours", |s: &Session| f64::from(s.params().min_neighbours())),
                    ("bridge", |s: &Session| f64::from(s.params().bridge())),
                    ("beam-width", |s: &Session| s.params().beam_width_deg()),
                ]
                .into_iter()
                .filter_map(|(id, f)| dom::find_optional(&root, id).map(|e| (e, f)))
                .collect(),
                checks: [
                    ("show-particles", (|s: &Session| s.layers().particles) as fn(&Session) -> bool),
                    ("show-lines", |s: &Session| s.layers().lines),
                    ("show-beam", |s: &Session| s.layers().beam_cone),
                    ("show-truth", |s: &Session| s.preferences().show_truth),
                ]
                .into_iter()
                .filter_map(|(id, f)| dom::find_optional(&root, id).map(|e| (e, f)))
                .collect(),
                written: table::Written::default(),
                objects: dom::find_optional(&root, "objects-body").map(objects::ObjectsView::new),
            });
            inner.document = Some(document);
            let problems = inner.restore_settings();
            if let (false, Some(el)) = (problems.is_empty(), dom::find_optional::<web_sys::HtmlElement>(&root, "error"))
            {
                el.set_text_content(Some(&problems.join(" · ")));
                el.set_hidden(false);
            }
            inner.fit_to_css_box().map_err(js)?;
            inner.draw_now().map_err(js)?;
        }
        app._wiring = Some(controls::Wiring::bind(&root, &app.inner).map_err(js)?);
        // The Rig panel is optional: an embedding may show only the map and its controls.
        if dom::find_optional::<web_sys::Element>(&root, "connect").is_some() {
            app._rig = Some(rig::RigWiring::bind(&root, &app.inner).map_err(js)?);
        }
        if dom::find_optional::<web_sys::Element>(&root, "timeline").is_some() {
            let (wiring, view) = timeline::TimelineWiring::bind(&root, &app.inner).map_err(js)?;
            app._timeline = Some(wiring);
            let mut i = app.inner.borrow_mut();
            if let Some(r) = i.results.as_mut() {
                r.timeline = Some(view);
            }
            i.draw_now().map_err(js)?;
        }
        if dom::find_optional::<web_sys::Element>(&root, "map-b").is_some() {
            app._compare = Some(compare::CompareWiring::bind(&root, &app.inner).map_err(js)?);
        }
        if dom::find_optional::<web_sys::Element>(&root, "card").is_some() {
            app._inspect = Some(inspect::InspectWiring::bind(&root, &app.inner).map_err(js)?);
        }
        if dom::find_optional::<web_sys::Element>(&root, "export-csv").is_some() {
            app._exports = Some(exports::ExportWiring::bind(&root, &app.inner).map_err(js)?);
        }
        if dom::find_optional::<web_sys::Element>(&root, "explain-panel").is_some() {
            app._explain = Some(explain::ExplainWiring::bind(&root, &app.inner).map_err(js)?);
        }
        if dom::find_optional::<web_sys::Element>(&root, "help").is_some() {
            app._keys = Some(keys::KeyWiring::bind(&root, &app.inner).map_err(js)?);
        }
        if dom::find_optional::<web_sys::Element>(&root, "scene-preset").is_some() {
            app._scene = Some(sim::SceneWiring::bind(&root, &app.inner).map_err(js)?);
            // The simulated rig runs from the first open (unless the settings say `off`).
            let choice = app.inner.borrow().scene_choice.clone();
            if choice != sim::OFF {
                // A scene's JSON starts once the objects worker has read it (sim::scene_read).
                let started = sim::choose(&app.inner, &choice, true);
                if let (Err(e), Some(el)) = (started, dom::find_optional::<web_sys::HtmlElement>(&root, "error")) {
                    el.set_text_content(Some(&format!("Link setting skipped: {e}")));
                    el.set_hidden(false);
                    app.inner.borrow_mut().scene_choice = sim::OFF.into();
                }
            }
            let choice = app.inner.borrow().scene_choice.clone();
            sim::fill_presets(&root, &choice).map_err(js)?;
        }
        Ok(app)
    }

    /// Sets the clustering threshold in cm (> 0) and redraws.
    pub fn set_threshold(&self, cm: f64) -> Result<(), JsError> {
        self.change(|s| s.choose(Choice::Threshold(cm)).map_err(|e| e.to_string()))
    }

    /// Sets the minimum weight (a whole number ≥ 1) and redraws.
    pub fn set_min_weight(&self, weight: f64) -> Result<(), JsError> {
        if !(weight.is_finite() && weight.fract() == 0.0 && weight >= 0.0) {
            return Err(JsError::new(&format!(
                "minimum weight must be a whole number, at least 1, not {}",
                sonarmap_core::numfmt::floatfmt::shortest(weight)
            )));
        }
        self.change(|s| s.choose(Choice::MinWeight(weight as u64)).map_err(|e| e.to_string()))
    }

    /// Sets the method, `sweep` or `linkage`, and redraws.
    pub fn set_method(&self, name: &str) -> Result<(), JsError> {
        self.change(|s| {
            let m = Method::parse(name).map_err(|e| e.to_string())?;
            s.choose(Choice::Method(m)).map_err(|e| e.to_string())
        })
    }

    /// Shows or hides the raw particles and the detection lines, and redraws.
    pub fn set_layers(&self, particles: bool, lines: bool) -> Result<(), JsError> {
        self.change(|s| {
            s.set_layers(particles, lines);
            Ok(())
        })
    }

    /// Opens a log from its bytes (a file's contents), with the current parameters and the
    /// page's decoder settings, as the Open a log control does. Refused while a rig streams.
    pub fn open_bytes(&self, name: &str, bytes: &[u8]) -> Result<(), JsError> {
        let mut inner = self.inner.borrow_mut();
        inner.open_file(name, bytes.to_vec()).map_err(|e| JsError::new(&e))?;
        inner.draw_now().map_err(js)
    }

    /// Resizes the canvas's backing store to `width` × `height` device pixels at pixel ratio
    /// `dpr`, and redraws.
    pub fn resize(&self, width: u32, height: u32, dpr: f32) -> Result<(), JsError> {
        let mut inner = self.inner.borrow_mut();
        canvas::set_backing_size(&inner.canvas, width, height);
        inner.dpr = if dpr.is_finite() && dpr > 0.0 { dpr } else { 1.0 };
        inner.draw_now().map_err(js)
    }

    /// Draws the map again.
    pub fn render(&self) -> Result<(), JsError> {
        self.inner.borrow_mut().draw_now().map_err(js)
    }

    /// The shown clusters as an array of objects with the CSV's column names.
    pub fn clusters(&self) -> Result<JsValue, JsError> {
        serde_wasm_bindgen::to_value(&self.flushed().session.rows()).map_err(js)
    }

    /// A promise of the recording of the current session as text (what Download recording
    /// saves, read back from the browser's storage where the session forgot it), or of
    /// `undefined` without one.
    pub fn recording_text(&self) -> js_sys::Promise {
        js_sys::Promise::new(&mut |resolve, _| rig::read_whole(&self.inner, rig::Want::Text(resolve)))
    }

    /// The rig's numbers (dialect, readings, readings/s, sweeps, bad, bytes, hello).
    pub fn rig_status(&self) -> Result<JsValue, JsError> {
        let i = self.inner.borrow();
        let now = js::now_ms() - i.rig.t0_ms();
        serde_wasm_bindgen::to_value(&i.session.rig_status(now)).map_err(js)
    }

    /// A link to this page with the current settings, to share a setup.
    pub fn share_link(&self) -> String {
        self.inner.borrow().share_link()
    }

    /// Where the sensor-frame point `(x_cm, y_cm)` is drawn, in CSS pixels from the canvas's
    /// top-left corner (for tests and for pointing at things).
    pub fn css_px_of(&self, x_cm: f64, y_cm: f64) -> Vec<f32> {
        let i = self.inner.borrow();
        let view = i.session.view(i.canvas.width(), i.canvas.height(), i.map_dpr());
        let (x, y) = view.to_px(sonarmap_core::geometry::Point::new(x_cm, y_cm));
        vec![x / i.dpr, y / i.dpr]
    }

    /// The current zoom (1 = fitted).
    pub fn zoom(&self) -> f64 {
        self.inner.borrow().session.zoom()
    }

    /// The status line's text.
    pub fn status(&self) -> String {
        self.flushed().session.status()
    }

    /// The current parameters as `{ threshold_cm, min_weight, method }`.
    pub fn params(&self) -> Result<JsValue, JsError> {
        serde_wasm_bindgen::to_value(&self.flushed().session.params()).map_err(js)
    }

    /// The page module's memory in bytes (its wasm linear memory, which only grows): with the
    /// JS heap, what the page holds (for the memory benchmarks and the curious).
    pub fn memory_bytes(&self) -> f64 {
        (core::arch::wasm32::memory_size(0) * 65_536) as f64
    }

    /// Of the last large file read by the worker: `[sweeps the worker clustered, sweep
    /// clusterings the page did, the worker's wasm memory in bytes]` (for the load tests and
    /// benchmarks; the second counts the sweep still open at each batch).
    pub fn load_report(&self) -> Vec<f64> {
        self.inner.borrow().load_report.to_vec()
    }

    /// The canvas's pixels as RGBA bytes, read back from the canvas (for tests and diagnostics).
    pub fn canvas_pixels(&self) -> Result<Vec<u8>, JsError> {
        let inner = self.flushed();
        canvas::read_back(&inner.ctx, inner.canvas.width(), inner.canvas.height())
            .map_err(|e| js(error::context("could not read the canvas")(e)))
    }
}

impl App {
    /// The pixels last drawn by the core (straight RGBA), to compare with the canvas.
    pub fn rendered_pixels(&self) -> Vec<u8> {
        self.flushed().buffer.clone()
    }

    /// The current parameters.
    pub fn current_params(&self) -> Params {
        self.flushed().session.params()
    }

    /// The shared state with every change made so far drawn: a redraw the frame queue holds
    /// is done first, so what the API reads matches what was asked of the page.
    fn flushed(&self) -> std::cell::Ref<'_, Inner> {
        self.inner.borrow_mut().flush();
        self.inner.borrow()
    }

    fn change(&self, f: impl FnOnce(&mut Session) -> Result<(), String>) -> Result<(), JsError> {
        let mut inner = self.inner.borrow_mut();
        f(&mut inner.session).map_err(|e| JsError::new(&e))?;
        inner.draw_now().map_err(js)
    }
}
