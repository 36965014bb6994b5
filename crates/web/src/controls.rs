//! Binding the page's controls to the session: every change re-clusters and redraws at once.
//!
//! Each slider has a number box beside it; both stay in step. A value typed out of range is not
//! applied: the last good value stays and the page says what is allowed.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::closure::Closure;
use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlElement, HtmlInputElement, HtmlSelectElement, ResizeObserver};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::Inner;
use sonarmap_core::cluster::Method;
use sonarmap_state::session::{min_weight_from_control, threshold_from_control, Session};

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

type Apply = fn(&mut Session, f64) -> Result<(), String>;

fn apply_threshold(s: &mut Session, v: f64) -> Result<(), String> {
    let v = threshold_from_control(v)?;
    s.set_threshold(v).map_err(|e| e.to_string())
}

fn apply_min_weight(s: &mut Session, v: f64) -> Result<(), String> {
    let v = min_weight_from_control(v)?;
    s.set_min_weight(v).map_err(|e| e.to_string())
}

impl Wiring {
    /// Binds the controls under `root` to `inner`.
    pub fn bind(root: &Element, inner: &Rc<RefCell<Inner>>) -> Result<Wiring, ShellError> {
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

        let mut listeners = Vec::new();
        for (pair, apply) in [(threshold, apply_threshold as Apply), (weight, apply_min_weight as Apply)] {
            for (source, other) in
                [(pair.slider.clone(), pair.number.clone()), (pair.number.clone(), pair.slider.clone())]
            {
                let (inner, error, src) = (inner.clone(), error.clone(), source.clone());
                listeners.push(Listener::new(&source, "input", move |_| {
                    let v = src.value_as_number();
                    let result = apply(&mut inner.borrow_mut().session, v);
                    if result.is_ok() {
                        other.set_value_as_number(v);
                    }
                    finish(&inner, &error, result);
                })?);
            }
        }
        {
            let (inner, error, select) = (inner.clone(), error.clone(), method.clone());
            listeners.push(Listener::new(&method, "change", move |_| {
                let result = Method::parse(&select.value())
                    .map_err(|e| e.to_string())
                    .and_then(|m| inner.borrow_mut().session.set_method(m).map_err(|e| e.to_string()));
                if result.is_err() {
                    select.set_value(inner.borrow().session.params().method().name());
                }
                finish(&inner, &error, result);
            })?);
        }
        if let Some(estimate) = &estimate {
            let (inner, error, select) = (inner.clone(), error.clone(), estimate.clone());
            listeners.push(Listener::new(estimate, "change", move |_| {
                let result = sonarmap_core::cluster::Estimator::parse(&select.value())
                    .map_err(|e| e.to_string())
                    .and_then(|e| inner.borrow_mut().session.set_estimator(e).map_err(|e| e.to_string()));
                finish(&inner, &error, result);
            })?);
        }
        if let Some(beam) = dom::find_optional::<HtmlInputElement>(root, "show-beam") {
            beam.set_checked(inner.borrow().session.layers().beam_cone);
            let (inner, error, box_) = (inner.clone(), error.clone(), beam.clone());
            listeners.push(Listener::new(&beam, "change", move |_| {
                inner.borrow_mut().session.set_beam_cone(box_.checked());
                finish(&inner, &error, Ok(()));
            })?);
        }
        for target in [particles.clone(), lines.clone()] {
            let (inner, error, particles, lines) = (inner.clone(), error.clone(), particles.clone(), lines.clone());
            listeners.push(Listener::new(&target, "change", move |_| {
                inner.borrow_mut().session.set_layers(particles.checked(), lines.checked());
                finish(&inner, &error, Ok(()));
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
fn finish(inner: &Rc<RefCell<Inner>>, error: &Option<HtmlElement>, result: Result<(), String>) {
    let result = result.and_then(|_| inner.borrow_mut().redraw().map_err(|e| e.to_string()));
    show_error(error, result.err());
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
