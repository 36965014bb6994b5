//! Binding the page's controls to the session, with at most one re-cluster and redraw per
//! animation frame.
//!
//! Each slider has a number box beside it; both stay in step. A value typed out of range is not
//! applied: the last good value stays and the page says what is allowed, at once. A good value
//! goes through the control's [`FrameGate`]: a lone change re-clusters and redraws straight away,
//! a burst (a dragged slider, a held arrow key) re-clusters in the animation frame callback with
//! its last value only. Each re-cluster leaves a User Timing mark, [`RECLUSTER_MARK`], for the
//! browser's performance panel and the tests.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::closure::Closure;
use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlElement, HtmlInputElement, HtmlSelectElement, ResizeObserver};

use super::dom::{self, FrameGate, Listener};
use super::error::ShellError;
use super::Inner;
use sonarmap_core::cluster::{Estimator, Method};
use sonarmap_state::session::{min_weight_from_control, threshold_from_control, Session};

/// The User Timing mark left by every re-cluster a control asks for.
pub const RECLUSTER_MARK: &str = "sonarmap:recluster";

type Shared = Rc<RefCell<Inner>>;

/// The listeners and observer that keep the page live; dropping it detaches them.
pub struct Wiring {
    _listeners: Vec<Listener>,
    observer: ResizeObserver,
    _on_resize: Closure<dyn FnMut()>,
}

impl Drop for Wiring {
    fn drop(&mut self) {
        self.observer.disconnect();
    }
}

/// A slider and its number box.
#[derive(Clone)]
struct Pair {
    slider: HtmlInputElement,
    number: HtmlInputElement,
}

/// A clustering parameter a control sets, checked and ready to apply.
#[derive(Clone, Copy)]
enum Change {
    Threshold(f64),
    MinWeight(u64),
    Method(Method),
    Estimator(Estimator),
}

impl Change {
    /// Re-clusters `s` with the change.
    fn apply(self, s: &mut Session) -> Result<(), String> {
        match self {
            Change::Threshold(t) => s.set_threshold(t),
            Change::MinWeight(w) => s.set_min_weight(w),
            Change::Method(m) => s.set_method(m),
            Change::Estimator(e) => s.set_estimator(e),
        }
        .map_err(|e| e.to_string())
    }
}

/// Reads a slider pair's value into a change, or says what is allowed.
type Check = fn(&Session, f64) -> Result<Change, String>;

fn check_threshold(s: &Session, v: f64) -> Result<Change, String> {
    let t = threshold_from_control(v)?;
    s.params().with_threshold(t).map_err(|e| e.to_string())?;
    Ok(Change::Threshold(t))
}

fn check_min_weight(s: &Session, v: f64) -> Result<Change, String> {
    let w = min_weight_from_control(v)?;
    s.params().with_min_weight(w).map_err(|e| e.to_string())?;
    Ok(Change::MinWeight(w))
}

/// Draws the map and the table again, unless the page's frame queue
/// ([`Inner::request_redraw`]) is about to: then the change shows in that frame.
pub fn draw(inner: &Shared) -> Result<(), ShellError> {
    let mut i = inner.borrow_mut();
    if i.raf_pending {
        return Ok(());
    }
    i.redraw()
}

/// A gate for changes that only need the map drawn again (layers, hover, zoom, explain steps):
/// at most one redraw per frame. A failure goes to `error`, if given.
pub fn redraw_gate(inner: &Shared, error: Option<HtmlElement>) -> FrameGate<()> {
    let inner = inner.clone();
    FrameGate::new(move |()| {
        if let Err(e) = draw(&inner) {
            show_error(&error, Some(e.to_string()));
        }
    })
}

/// A gate that re-clusters with each change it lets through and redraws; a refusal puts the
/// method and estimator selects back and is said in `error`.
fn change_gate(
    inner: &Shared,
    error: &Option<HtmlElement>,
    selects: [Option<HtmlSelectElement>; 2],
) -> FrameGate<Change> {
    let (inner, error) = (inner.clone(), error.clone());
    FrameGate::new(move |change: Change| {
        let result = change.apply(&mut inner.borrow_mut().session);
        mark(RECLUSTER_MARK);
        if result.is_err() {
            let p = inner.borrow().session.params();
            let [method, estimate] = &selects;
            if let Some(m) = method {
                m.set_value(p.method().name());
            }
            if let Some(e) = estimate {
                e.set_value(p.estimator().name());
            }
        }
        finish(&inner, &error, result);
    })
}

impl Wiring {
    /// Binds the controls under `root` to `inner`.
    pub fn bind(root: &Element, inner: &Shared) -> Result<Wiring, ShellError> {
        let error: Option<HtmlElement> = dom::find_optional(root, "error");
        let threshold = Pair { slider: dom::find(root, "threshold")?, number: dom::find(root, "threshold-number")? };
        let weight = Pair { slider: dom::find(root, "min-weight")?, number: dom::find(root, "min-weight-number")? };
        let method: HtmlSelectElement = dom::find(root, "method")?;
        // Optional: an embedding may offer only the paper's controls.
        let estimate: Option<HtmlSelectElement> = dom::find_optional(root, "estimate");
        let particles: HtmlInputElement = dom::find(root, "show-particles")?;
        let lines: HtmlInputElement = dom::find(root, "show-lines")?;

        // Start from the session's values, not whatever the browser restored into the form.
        {
            let p = inner.borrow().session.params();
            set_pair(&threshold, p.threshold_cm());
            set_pair(&weight, f64::from(p.min_weight()));
            method.set_value(p.method().name());
            if let Some(e) = &estimate {
                e.set_value(p.estimator().name());
            }
            let l = inner.borrow().session.layers();
            particles.set_checked(l.particles);
            lines.set_checked(l.lines);
        }

        let selects = [Some(method.clone()), estimate.clone()];
        let mut listeners = Vec::new();
        for (pair, check) in [(threshold, check_threshold as Check), (weight, check_min_weight as Check)] {
            // One gate per pair: the slider and its box are one control.
            let gate = change_gate(inner, &error, selects.clone());
            for (source, other) in
                [(pair.slider.clone(), pair.number.clone()), (pair.number.clone(), pair.slider.clone())]
            {
                let (inner, error, src, gate) = (inner.clone(), error.clone(), source.clone(), gate.clone());
                listeners.push(Listener::new(&source, "input", move |_| {
                    let v = src.value_as_number();
                    let checked = check(&inner.borrow().session, v);
                    match checked {
                        Ok(change) => {
                            other.set_value_as_number(v);
                            show_error(&error, None);
                            gate.push(change);
                        }
                        Err(m) => show_error(&error, Some(m)),
                    }
                })?);
            }
        }
        {
            let (gate, error, select) = (change_gate(inner, &error, selects.clone()), error.clone(), method.clone());
            listeners.push(Listener::new(&method, "change", move |_| match Method::parse(&select.value()) {
                Ok(m) => gate.push(Change::Method(m)),
                Err(e) => show_error(&error, Some(e.to_string())),
            })?);
        }
        if let Some(estimate) = &estimate {
            let (gate, error, select) = (change_gate(inner, &error, selects.clone()), error.clone(), estimate.clone());
            listeners.push(Listener::new(estimate, "change", move |_| match Estimator::parse(&select.value()) {
                Ok(e) => gate.push(Change::Estimator(e)),
                Err(e) => show_error(&error, Some(e.to_string())),
            })?);
        }
        let redraw = redraw_gate(inner, error.clone());
        if let Some(beam) = dom::find_optional::<HtmlInputElement>(root, "show-beam") {
            beam.set_checked(inner.borrow().session.layers().beam_cone);
            let (inner, error, box_, redraw) = (inner.clone(), error.clone(), beam.clone(), redraw.clone());
            listeners.push(Listener::new(&beam, "change", move |_| {
                inner.borrow_mut().session.set_beam_cone(box_.checked());
                show_error(&error, None);
                redraw.push(());
            })?);
        }
        for target in [particles.clone(), lines.clone()] {
            let (inner, error, particles, lines, redraw) =
                (inner.clone(), error.clone(), particles.clone(), lines.clone(), redraw.clone());
            listeners.push(Listener::new(&target, "change", move |_| {
                inner.borrow_mut().session.set_layers(particles.checked(), lines.checked());
                show_error(&error, None);
                redraw.push(());
            })?);
        }

        let on_resize = {
            let (inner, error) = (inner.clone(), error.clone());
            Closure::<dyn FnMut()>::new(move || {
                // Only a failure is worth a word; a resize must not clear another message.
                if let Err(e) = inner.borrow_mut().fit_to_css_box() {
                    show_error(&error, Some(e.to_string()));
                }
            })
        };
        let observer = ResizeObserver::new(on_resize.as_ref().unchecked_ref())
            .map_err(|_| ShellError::new("this browser cannot watch the map's size (no ResizeObserver)"))?;
        observer.observe(&inner.borrow().canvas);
        Ok(Wiring { _listeners: listeners, observer, _on_resize: on_resize })
    }
}

fn set_pair(pair: &Pair, v: f64) {
    pair.slider.set_value_as_number(v);
    pair.number.set_value_as_number(v);
}

/// Redraws after a successful change and shows or clears the error line.
fn finish(inner: &Shared, error: &Option<HtmlElement>, result: Result<(), String>) {
    let result = result.and_then(|_| draw(inner).map_err(|e| e.to_string()));
    show_error(error, result.err());
}

/// Leaves a User Timing mark named `name` (for the performance panel and the tests).
fn mark(name: &str) {
    if let Some(p) = web_sys::window().and_then(|w| w.performance()) {
        let _ = p.mark(name);
    }
}

fn show_error(error: &Option<HtmlElement>, message: Option<String>) {
    let Some(el) = error else { return };
    match message {
        Some(m) => {
            el.set_text_content(Some(&m));
            el.set_hidden(false);
        }
        None => {
            el.set_text_content(None);
            el.set_hidden(true);
        }
    }
}
