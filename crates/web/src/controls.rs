//! Binding the page's controls to the session.
//!
//! Each slider has a number box beside it; both stay in step. A value typed out of range is not
//! applied: the last good value stays and the page says what is allowed, at once. A good value
//! is recorded in the session (`Session::choose`) and the map drawn again through the page's one
//! frame queue ([`super::frames`]): a lone change re-clusters and redraws straight away; the rest
//! of a burst (a dragged slider, a held arrow key, several controls moved at once) re-clusters
//! once, in a later animation frame, with every control's last value.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::closure::Closure;
use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlElement, HtmlInputElement, HtmlSelectElement, ResizeObserver};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::Inner;
use sonarmap_core::cluster::{Estimator, Method, ThresholdRule};
use sonarmap_state::session::{min_weight_from_control, threshold_from_control, Choice};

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

/// Reads a slider pair's value into a choice, or says what is allowed.
type Check = fn(f64) -> Result<Choice, String>;

fn check_threshold(v: f64) -> Result<Choice, String> {
    threshold_from_control(v).map(Choice::Threshold)
}

fn check_min_weight(v: f64) -> Result<Choice, String> {
    min_weight_from_control(v).map(Choice::MinWeight)
}

/// Draws the map and the table again through the frame queue; a failure goes to `error`.
pub fn redraw(inner: &Shared, error: &Option<HtmlElement>) {
    let drawn = inner.borrow_mut().redraw();
    if let Err(e) = drawn {
        show_error(error, Some(e.to_string()));
    }
}

/// Records `choice` and redraws; a refusal puts the method select back and is said in `error`,
/// at once. Returns whether the choice was taken.
fn choose(inner: &Shared, error: &Option<HtmlElement>, method: &HtmlSelectElement, choice: Choice) -> bool {
    let mut i = inner.borrow_mut();
    let result = i.session.choose(choice).map_err(|e| e.to_string());
    let taken = result.is_ok();
    if !taken {
        method.set_value(i.session.params().method().name());
    }
    let result = result.and_then(|()| i.redraw().map_err(|e| e.to_string()));
    drop(i);
    show_error(error, result.err());
    taken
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
        let rule: Option<HtmlSelectElement> = dom::find_optional(root, "threshold-rule");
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
            if let Some(r) = &rule {
                r.set_value(p.rule().name());
            }
            let l = inner.borrow().session.layers();
            particles.set_checked(l.particles);
            lines.set_checked(l.lines);
        }

        let mut listeners = Vec::new();
        for (pair, check) in [(threshold, check_threshold as Check), (weight, check_min_weight as Check)] {
            for (source, other) in
                [(pair.slider.clone(), pair.number.clone()), (pair.number.clone(), pair.slider.clone())]
            {
                let (inner, error, src, method) = (inner.clone(), error.clone(), source.clone(), method.clone());
                listeners.push(Listener::new(&source, "input", move |_| {
                    let v = src.value_as_number();
                    match check(v) {
                        Ok(choice) => {
                            if choose(&inner, &error, &method, choice) {
                                other.set_value_as_number(v);
                            }
                        }
                        Err(m) => show_error(&error, Some(m)),
                    }
                })?);
            }
        }
        {
            let (inner, error, select) = (inner.clone(), error.clone(), method.clone());
            listeners.push(Listener::new(&method, "change", move |_| match Method::parse(&select.value()) {
                Ok(m) => {
                    choose(&inner, &error, &select, Choice::Method(m));
                }
                Err(e) => show_error(&error, Some(e.to_string())),
            })?);
        }
        if let Some(estimate) = &estimate {
            let (inner, error, select, method) = (inner.clone(), error.clone(), estimate.clone(), method.clone());
            listeners.push(Listener::new(estimate, "change", move |_| match Estimator::parse(&select.value()) {
                Ok(e) => {
                    choose(&inner, &error, &method, Choice::Estimator(e));
                }
                Err(e) => show_error(&error, Some(e.to_string())),
            })?);
        }
        if let Some(rule) = &rule {
            let (inner, error, select, method) = (inner.clone(), error.clone(), rule.clone(), method.clone());
            listeners.push(Listener::new(rule, "change", move |_| match ThresholdRule::parse(&select.value()) {
                Ok(r) => {
                    choose(&inner, &error, &method, Choice::Rule(r));
                }
                Err(e) => show_error(&error, Some(e.to_string())),
            })?);
        }
        // The bridge and the beam width: number boxes, checked by the core's parameters.
        for (id, make) in
            [("bridge", (|v: f64| Choice::Bridge(v as u64)) as fn(f64) -> Choice), ("beam-width", Choice::BeamWidth)]
        {
            let Some(input) = dom::find_optional::<HtmlInputElement>(root, id) else { continue };
            let (inner, error, src, method) = (inner.clone(), error.clone(), input.clone(), method.clone());
            listeners.push(Listener::new(&input, "change", move |_| {
                let v = src.value_as_number();
                if id == "bridge" && !(v >= 0.0 && v.fract() == 0.0) {
                    show_error(&error, Some("Bridge: a whole number of particles from 0 (none) to 10".into()));
                    return;
                }
                choose(&inner, &error, &method, make(v));
            })?);
        }
        if let Some(beam) = dom::find_optional::<HtmlInputElement>(root, "show-beam") {
            beam.set_checked(inner.borrow().session.layers().beam_cone);
            let (inner, error, box_) = (inner.clone(), error.clone(), beam.clone());
            listeners.push(Listener::new(&beam, "change", move |_| {
                inner.borrow_mut().session.set_beam_cone(box_.checked());
                show_error(&error, None);
                redraw(&inner, &error);
            })?);
        }
        for target in [particles.clone(), lines.clone()] {
            let (inner, error, particles, lines) = (inner.clone(), error.clone(), particles.clone(), lines.clone());
            listeners.push(Listener::new(&target, "change", move |_| {
                inner.borrow_mut().session.set_layers(particles.checked(), lines.checked());
                show_error(&error, None);
                redraw(&inner, &error);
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

/// Shows `message` on the error line, or clears and hides it.
pub fn show_error(error: &Option<HtmlElement>, message: Option<String>) {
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
