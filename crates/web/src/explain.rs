//! The Explain panel: one sweep's clustering stepped through particle by particle.
//!
//! The steps and their words come from the core ([`sonarmap_core::explain`], via
//! [`sonarmap_state::session::Session::set_explain`]); this binds the panel's buttons and its play timer.
//! Opening the panel starts at step 1; closing it shows the finished clustering again. The map
//! is drawn again through the page's frame queue ([`super::frames`]), at most once per frame.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use wasm_bindgen::closure::Closure;
use wasm_bindgen::JsCast;
use web_sys::{Element, HtmlButtonElement, HtmlElement};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::Inner;

/// Time between steps while playing, ms.
const STEP_MS: i32 = 700;

type Shared = Rc<RefCell<Inner>>;

/// Keeps the panel's listeners and play timer alive.
pub struct ExplainWiring {
    _listeners: Vec<Listener>,
    _tick: Closure<dyn FnMut()>,
    timer: Rc<Cell<Option<i32>>>,
}

impl Drop for ExplainWiring {
    fn drop(&mut self) {
        stop(&self.timer);
    }
}

fn stop(timer: &Cell<Option<i32>>) {
    if let (Some(id), Some(w)) = (timer.take(), web_sys::window()) {
        w.clear_interval_with_handle(id);
    }
}

#[derive(Clone)]
struct View {
    panel: HtmlElement,
    text: HtmlElement,
    count: HtmlElement,
    play: HtmlButtonElement,
}

/// Moves explain mode to `step` (or ends it), redraws and writes the words.
fn show(inner: &Shared, view: &View, step: Option<usize>) -> Option<usize> {
    let shown = {
        let mut i = inner.borrow_mut();
        let shown = i.session.set_explain(step);
        let _ = i.redraw();
        shown
    };
    let words = inner.borrow().session.explain_text();
    let (text, count) = words.unwrap_or_else(|| {
        let idle = if step.is_some() { "This sweep has no particles to explain." } else { "" };
        (idle.to_string(), String::new())
    });
    view.text.set_text_content(Some(&text));
    view.count.set_text_content(Some(&count));
    shown
}

impl ExplainWiring {
    /// Binds the Explain panel under `root`.
    pub fn bind(root: &Element, inner: &Shared) -> Result<ExplainWiring, ShellError> {
        let view = View {
            panel: dom::find(root, "explain-panel")?,
            text: dom::find(root, "explain-text")?,
            count: dom::find(root, "explain-count")?,
            play: dom::find(root, "explain-play")?,
        };
        let timer: Rc<Cell<Option<i32>>> = Rc::new(Cell::new(None));
        let current = move |inner: &Shared| inner.borrow().session.layers().explain;
        let mut l = Vec::new();
        {
            let (inner, view2, timer) = (inner.clone(), view.clone(), timer.clone());
            l.push(Listener::new(&view.panel, "toggle", move |_| {
                // Opened by a step or play button, explain mode is already on: leave it there.
                let open = view2.panel.has_attribute("open");
                if !open {
                    stop(&timer);
                    view2.play.set_text_content(Some("Play"));
                    show(&inner, &view2, None);
                } else if current(&inner).is_none() {
                    show(&inner, &view2, Some(0));
                }
            })?);
        }
        let tick = {
            let (inner, view2, timer) = (inner.clone(), view.clone(), timer.clone());
            Closure::<dyn FnMut()>::new(move || {
                let next = current(&inner).map_or(0, |s| s + 1);
                if show(&inner, &view2, Some(next)) != Some(next) {
                    stop(&timer);
                    view2.play.set_text_content(Some("Play"));
                }
            })
        };
        for (id, delta) in [("explain-step", 1isize), ("explain-back", -1)] {
            let button: HtmlButtonElement = dom::find(root, id)?;
            let (inner, view2) = (inner.clone(), view.clone());
            l.push(Listener::new(&button, "click", move |_| {
                view2.panel.set_attribute("open", "").ok();
                let at = current(&inner).map_or(0, |s| s.saturating_add_signed(delta));
                show(&inner, &view2, Some(at));
            })?);
        }
        {
            let (view2, timer2) = (view.clone(), timer.clone());
            let callback = tick.as_ref().unchecked_ref::<js_sys::Function>().clone();
            l.push(Listener::new(&view.play, "click", move |_| {
                if timer2.get().is_some() {
                    stop(&timer2);
                    view2.play.set_text_content(Some("Play"));
                    return;
                }
                view2.panel.set_attribute("open", "").ok();
                if let Some(w) = web_sys::window() {
                    let id = w.set_interval_with_callback_and_timeout_and_arguments_0(&callback, STEP_MS).ok();
                    timer2.set(id);
                    view2.play.set_text_content(Some("Pause"));
                }
            })?);
        }
        Ok(ExplainWiring { _listeners: l, _tick: tick, timer })
    }
}
