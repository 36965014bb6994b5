//! "Estimate poses" in the accumulate panel (issue 19): the button, the result list (one row per
//! stop, with Accept), Accept all placed, and dragging a stop's vantage point on the map. The
//! estimating, accepting and nudging are the session's (`state::session::stops`); this binds
//! them and writes the list as text.
//!
//! The map's pointer listeners here are bound before the inspector's (the timeline panel binds
//! this): a press on a stop's circle starts a drag and stops the event there, so the map does
//! not pan; every other press goes on to the inspector.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use wasm_bindgen::JsCast;
use web_sys::{Document, Element, HtmlButtonElement, HtmlElement, MouseEvent};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::{App, Inner};
use sonarmap_core::geometry::Point;
use sonarmap_state::session::{Session, StopRow};

type Shared = Rc<RefCell<Inner>>;

/// The rows on show, and whether they were stale.
type Written = Rc<RefCell<Option<(Vec<StopRow>, bool)>>>;

/// The result list, written when its rows change.
#[derive(Clone)]
pub struct StopsView {
    list: HtmlElement,
    all: HtmlElement,
    written: Written,
}

impl StopsView {
    /// Writes the rows the session holds, when they differ from those on show.
    pub fn update(&self, session: &Session) {
        let now = (session.stop_rows(), session.estimates_stale());
        if self.written.borrow().as_ref() == Some(&now) {
            return;
        }
        let Ok(doc) = dom::document() else { return };
        dom::clear(&self.list);
        if now.1 {
            let _ = add(&doc, &self.list, "li", "Made with other clustering settings: press Estimate poses again.");
        }
        for r in &now.0 {
            let _ = row(&doc, &self.list, r);
        }
        self.all.set_hidden(!now.0.iter().any(|r| r.acceptable));
        *self.written.borrow_mut() = Some(now);
    }
}

/// A child `tag` of `parent` holding `text`.
fn add(doc: &Document, parent: &Element, tag: &str, text: &str) -> Result<Element, wasm_bindgen::JsValue> {
    let el = doc.create_element(tag)?;
    el.set_text_content(Some(text));
    parent.append_child(&el)?;
    Ok(el)
}

/// One stop's row: what became of it, its numbers, and Accept when it can be.
fn row(doc: &Document, list: &Element, r: &StopRow) -> Result<(), wasm_bindgen::JsValue> {
    let li = add(doc, list, "li", "")?;
    li.set_attribute("data-stop", &r.stop.to_string())?;
    let mut head = format!("Stop {} (sweeps {}–{}): ", r.stop, r.first, r.last);
    head.push_str(&r.status);
    add(doc, &li, "span", &head)?;
    let mut numbers = Vec::new();
    if !r.pose.is_empty() {
        numbers.push(format!("at {}", r.pose));
    }
    if !r.residual.is_empty() {
        numbers.push(format!("residual {}", r.residual));
    }
    numbers.push(format!("{} landmarks", r.landmarks));
    add(doc, &li, "span", &format!(" · {} ", numbers.join(" · ")))?.set_class_name("hint");
    if r.acceptable {
        let b = add(doc, &li, "button", "Accept")?;
        b.set_attribute("type", "button")?;
        b.set_attribute("data-accept", &r.stop.to_string())?;
    }
    Ok(())
}

/// Keeps the listeners alive.
pub struct StopsWiring {
    _listeners: Vec<Listener>,
}

/// Where an event is on the canvas, in device pixels.
fn at(inner: &Inner, e: &MouseEvent) -> (f32, f32) {
    (e.offset_x() as f32 * inner.dpr, e.offset_y() as f32 * inner.dpr)
}

/// Runs `f` on the session, shows its error (or hides the last), writes the list and redraws.
fn act(
    inner: &Shared,
    say: &impl Fn(Option<String>),
    view: &StopsView,
    f: impl FnOnce(&mut Session) -> Result<(), String>,
) {
    let result = f(&mut inner.borrow_mut().session);
    say(result.err());
    view.update(&inner.borrow().session);
    let _ = inner.borrow_mut().redraw();
}

impl StopsWiring {
    /// Binds the button, the list and the map's drags under `root`; `say` is the page's
    /// message line.
    pub fn bind(
        root: &Element,
        inner: &Shared,
        say: impl Fn(Option<String>) + Clone + 'static,
    ) -> Result<(StopsWiring, StopsView), ShellError> {
        let view = StopsView {
            list: dom::find(root, "stop-list")?,
            all: dom::find(root, "accept-all")?,
            written: Rc::default(),
        };
        let estimate: HtmlButtonElement = dom::find(root, "estimate-poses")?;
        let mut l = Vec::new();
        {
            let (inner, view2, say) = (inner.clone(), view.clone(), say.clone());
            l.push(Listener::new(&estimate, "click", move |_| {
                act(&inner, &say, &view2, |s| s.estimate_poses().map_err(|e| e.to_string()));
            })?);
        }
        {
            let (inner, view2, say) = (inner.clone(), view.clone(), say.clone());
            l.push(Listener::new(&view.all, "click", move |_| {
                act(&inner, &say, &view2, |s| s.accept_all_stops().map_err(|e| e.to_string()));
            })?);
        }
        {
            let (inner, view2, say) = (inner.clone(), view.clone(), say.clone());
            l.push(Listener::new(&view.list, "click", move |e| {
                let k = e
                    .target()
                    .and_then(|t| t.dyn_into::<Element>().ok())
                    .and_then(|el| el.get_attribute("data-accept"))
                    .and_then(|s| s.parse::<usize>().ok());
                if let Some(k) = k.filter(|&k| k >= 1) {
                    act(&inner, &say, &view2, |s| s.accept_stop(k - 1).map_err(|e| e.to_string()));
                }
            })?);
        }
        bind_drag(root, inner, &view, say, &mut l)?;
        Ok((StopsWiring { _listeners: l }, view))
    }
}

/// A press on a stop's circle drags it: each move nudges its pose by the pointer's travel (cm),
/// and the map re-fuses at once.
fn bind_drag(
    root: &Element,
    inner: &Shared,
    view: &StopsView,
    say: impl Fn(Option<String>) + Clone + 'static,
    l: &mut Vec<Listener>,
) -> Result<(), ShellError> {
    let canvas: HtmlElement = dom::find(root, "map")?;
    // The stop dragged, its pointer, and the pointer's last place (cm).
    let dragging: Rc<Cell<Option<(usize, i32, Point)>>> = Rc::default();
    {
        let (inner, dragging, canvas2) = (inner.clone(), dragging.clone(), canvas.clone());
        l.push(Listener::new(&canvas, "pointerdown", move |e| {
            let Some(e) = e.dyn_ref::<web_sys::PointerEvent>() else { return };
            let i = inner.borrow();
            if i.editing || i.session.estimates().is_empty() {
                return;
            }
            let p = at(&i, e);
            let map = i.session.view(i.canvas.width(), i.canvas.height(), i.map_dpr());
            if let Some(k) = i.session.stop_at(&map, p.0, p.1) {
                dragging.set(Some((k, e.pointer_id(), map.to_cm(p.0, p.1))));
                let _ = canvas2.set_pointer_capture(e.pointer_id());
                e.stop_immediate_propagation();
            }
        })?);
    }
    {
        let (inner, dragging, view, say) = (inner.clone(), dragging.clone(), view.clone(), say.clone());
        l.push(Listener::new(&canvas, "pointermove", move |e| {
            let Some(e) = e.dyn_ref::<web_sys::PointerEvent>() else { return };
            let Some((k, id, last)) = dragging.get().filter(|d| d.1 == e.pointer_id()) else { return };
            e.stop_immediate_propagation();
            let cm = {
                let i = inner.borrow();
                let p = at(&i, e);
                i.session.view(i.canvas.width(), i.canvas.height(), i.map_dpr()).to_cm(p.0, p.1)
            };
            dragging.set(Some((k, id, cm)));
            act(&inner, &say, &view, |s| s.nudge_stop(k, cm.x - last.x, cm.y - last.y).map_err(|e| e.to_string()));
        })?);
    }
    for kind in ["pointerup", "pointercancel"] {
        let dragging = dragging.clone();
        l.push(Listener::new(&canvas, kind, move |_| dragging.set(None))?);
    }
    Ok(())
}

#[wasm_bindgen::prelude::wasm_bindgen]
impl App {
    /// The poses last estimated from the sweeps, four numbers a stop in stop order: x, y,
    /// heading and residual (`NaN` where there is none), as `sonarmap analyze --estimate-poses
    /// --json` lists them in `vantage_points` (for tests: page = CLI).
    pub fn vantage_points(&self) -> Vec<f64> {
        use sonarmap_core::register::{Outcome, StopOutcome};
        let i = self.flushed();
        let mut out = Vec::new();
        for e in i.session.estimates() {
            let p = e.pose().map_or([f64::NAN; 3], |p| [p.x, p.y, p.heading_deg]);
            let residual = match &e.outcome {
                StopOutcome::Registered(Outcome::Placed(f)) => f.residual_cm,
                _ => f64::NAN,
            };
            out.extend(p.into_iter().chain([residual]));
        }
        out
    }
}
