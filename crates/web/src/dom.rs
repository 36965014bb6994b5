//! Small DOM helpers: finding the page's elements with typed errors, event listeners that are
//! removed when their owner is dropped, and text-only updates (never `innerHTML`).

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
