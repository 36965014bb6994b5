//! Small DOM helpers: finding the page's elements with typed errors, event listeners that are
//! removed when their owner is dropped, text-only updates (never `innerHTML`), and a gate that
//! lets a control's changes through at most once per animation frame.

use std::cell::{OnceCell, RefCell};
use std::rc::Rc;

use wasm_bindgen::closure::Closure;
use wasm_bindgen::JsCast;
use web_sys::{Document, Element, Event, EventTarget};

use super::error::ShellError;

/// The page's document.
pub fn document() -> Result<Document, ShellError> {
    web_sys::window()
        .and_then(|w| w.document())
        .ok_or(ShellError::new("sonarmap needs a browser window with a document"))
}

/// The element `#id` under `root`, as type `T`.
///
/// Generic only in the final cast: the look-up and its error messages are one function, not one
/// copy per element type (the page finds some 150 elements; the copies cost the module kilobytes).
pub fn find<T: JsCast>(root: &Element, id: &str) -> Result<T, ShellError> {
    find_element(root, id)?
        .dyn_into::<T>()
        .map_err(|_| ShellError::new(format!("#{id} is not the kind of element sonarmap expects")))
}

/// The element `#id` under `root` if the page has it.
pub fn find_optional<T: JsCast>(root: &Element, id: &str) -> Option<T> {
    find_element(root, id).ok().and_then(|e| e.dyn_into::<T>().ok())
}

/// The element `#id` under `root`, of any type (the shared part of [`find`]).
#[inline(never)]
fn find_element(root: &Element, id: &str) -> Result<Element, ShellError> {
    let mut selector = String::with_capacity(id.len() + 1);
    selector.push('#');
    selector.push_str(id);
    root.query_selector(&selector)
        .ok()
        .flatten()
        .ok_or_else(|| ShellError::new(format!("the page has no element #{id}")))
}

/// Removes every child of `node`.
pub fn clear(node: &web_sys::Node) {
    while let Some(child) = node.first_child() {
        // Removing a child we just read cannot fail; ignore the impossible error.
        let _ = node.remove_child(&child);
    }
}

/// An event listener that is detached when dropped.
pub struct Listener {
    target: EventTarget,
    kind: &'static str,
    closure: Closure<dyn FnMut(Event)>,
}

impl Listener {
    /// Listens for `kind` events on `target`.
    pub fn new(
        target: &EventTarget,
        kind: &'static str,
        handler: impl FnMut(Event) + 'static,
    ) -> Result<Self, ShellError> {
        Self::boxed(target, kind, Box::new(handler))
    }

    /// [`Self::new`] once the handler is boxed: one copy for every handler type.
    #[inline(never)]
    fn boxed(target: &EventTarget, kind: &'static str, handler: Box<dyn FnMut(Event)>) -> Result<Self, ShellError> {
        let closure = Closure::wrap(handler);
        target
            .add_event_listener_with_callback(kind, closure.as_ref().unchecked_ref())
            .map_err(|_| ShellError::new(format!("could not listen for {kind} events")))?;
        Ok(Listener { target: target.clone(), kind, closure })
    }
}

impl Drop for Listener {
    fn drop(&mut self) {
        let _ = self.target.remove_event_listener_with_callback(self.kind, self.closure.as_ref().unchecked_ref());
    }
}

/// A control's changes, applied at most once per animation frame.
///
/// The first change since the last frame is applied at once, as a lone change always was: a
/// typed value, a key press or a click answers straight away, and whatever reads the page next
/// (a screen reader, a test) sees the result. The rest of a burst (a dragged slider, a held key)
/// waits for the frame callback, where only the last value is applied; a frame that already
/// shows a change applied at once applies none, so every painted frame carries at most one.
/// Checking a value stays the caller's, before [`FrameGate::push`]: a refusal is never late.
/// Clones share one gate; dropping the last cancels a frame still requested.
pub struct FrameGate<T: 'static>(Rc<GateShared<T>>);

impl<T: 'static> Clone for FrameGate<T> {
    fn clone(&self) -> Self {
        FrameGate(self.0.clone())
    }
}

struct GateShared<T> {
    apply: Box<dyn Fn(T)>,
    state: RefCell<GateState<T>>,
    on_frame: OnceCell<Closure<dyn FnMut()>>,
}

struct GateState<T> {
    /// A change was applied at once since the last frame callback.
    applied_at_once: bool,
    /// The last value of the burst, for the next frame.
    pending: Option<T>,
    /// The animation frame requested, if any.
    frame: Option<i32>,
}

impl<T: 'static> FrameGate<T> {
    /// A gate that hands each value it lets through to `apply`.
    pub fn new(apply: impl Fn(T) + 'static) -> Self {
        let shared = Rc::new(GateShared {
            apply: Box::new(apply),
            state: RefCell::new(GateState { applied_at_once: false, pending: None, frame: None }),
            on_frame: OnceCell::new(),
        });
        let weak = Rc::downgrade(&shared);
        let _ = shared.on_frame.set(Closure::new(move || {
            if let Some(gate) = weak.upgrade() {
                gate.frame();
            }
        }));
        FrameGate(shared)
    }

    /// Applies `value` now if nothing was applied since the last frame, else keeps it (the last
    /// one wins) for the next frame.
    pub fn push(&self, value: T) {
        let now = {
            let mut s = self.0.state.borrow_mut();
            if s.applied_at_once {
                s.pending = Some(value);
                None
            } else {
                s.applied_at_once = true;
                s.pending = None;
                Some(value)
            }
        };
        // Always a frame: it ends the window in which later changes wait.
        self.0.request();
        if let Some(value) = now {
            (self.0.apply)(value);
        }
    }
}

impl<T> GateShared<T> {
    /// Requests the next animation frame unless one is requested.
    fn request(&self) {
        let mut s = self.state.borrow_mut();
        if s.frame.is_some() {
            return;
        }
        if let (Some(w), Some(cb)) = (web_sys::window(), self.on_frame.get()) {
            s.frame = w.request_animation_frame(cb.as_ref().unchecked_ref()).ok();
        }
    }

    /// The frame callback: applies the burst's last value, unless this frame already shows a
    /// change applied at once (then it waits one frame more).
    fn frame(&self) {
        let due = {
            let mut s = self.state.borrow_mut();
            s.frame = None;
            if std::mem::take(&mut s.applied_at_once) {
                None
            } else {
                s.pending.take()
            }
        };
        match due {
            Some(value) => (self.apply)(value),
            None if self.state.borrow().pending.is_some() => self.request(),
            None => {}
        }
    }
}

impl<T> Drop for GateShared<T> {
    fn drop(&mut self) {
        if let (Some(id), Some(w)) = (self.state.get_mut().frame.take(), web_sys::window()) {
            let _ = w.cancel_animation_frame(id);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::*;

    wasm_bindgen_test_configure!(run_in_browser);

    /// Resolves in the next animation frame's callbacks (after those requested before it).
    async fn next_frame() {
        let frame = js_sys::Promise::new(&mut |resolve, _| {
            let _ = web_sys::window().expect("a window").request_animation_frame(&resolve);
        });
        let _ = wasm_bindgen_futures::JsFuture::from(frame).await;
    }

    #[wasm_bindgen_test]
    async fn a_burst_applies_its_first_value_at_once_and_its_last_in_a_later_frame() {
        let seen = Rc::new(RefCell::new(Vec::new()));
        let s = seen.clone();
        let gate = FrameGate::new(move |v: u32| s.borrow_mut().push(v));
        for v in 1..=5 {
            gate.push(v);
        }
        assert_eq!(*seen.borrow(), [1], "the first value at once, the rest wait");
        next_frame().await;
        assert_eq!(*seen.borrow(), [1], "the frame that shows 1 applies nothing more");
        next_frame().await;
        assert_eq!(*seen.borrow(), [1, 5], "the next frame applies the burst's last value only");
        gate.push(6);
        assert_eq!(*seen.borrow(), [1, 5, 6], "after a frame, a lone change applies at once");
        gate.push(7);
        drop(gate);
        next_frame().await;
        next_frame().await;
        assert_eq!(*seen.borrow(), [1, 5, 6], "a dropped gate applies nothing later");
    }
}
