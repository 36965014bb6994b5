//! The objects worker's module (feature `objects`, built into the large-file worker's module
//! `www/pkg/worker/`; `www/objects.js` runs it): the state crate's
//! [`Tracker`](sonarmap_state::tracker::Tracker) behind one exported handle. The page's end is
//! `tracker.rs`.

use wasm_bindgen::prelude::*;

use sonarmap_state::tracker::{Reply, Tracker};

/// The object memory of the page's objects worker.
#[wasm_bindgen]
pub struct Objects(Tracker);

#[wasm_bindgen]
impl Objects {
    /// A worker with no memory yet.
    #[wasm_bindgen(constructor)]
    #[allow(clippy::new_without_default)]
    pub fn new() -> Objects {
        Objects(Tracker::new())
    }

    /// Takes one of the page's messages; returns what to post back: the objects after a sweep
    /// (a `Float64Array`), an export (`{ report, text }`), or `undefined`. Throws on a message
    /// this build cannot read.
    pub fn handle(&mut self, message: &[f64]) -> Result<JsValue, JsValue> {
        match self.0.handle(message) {
            Ok(Some(Reply::Objects(out))) => Ok(js_sys::Float64Array::from(&out[..]).into()),
            Ok(Some(Reply::Report { id, text })) => {
                Ok(super::js::object(&[("report", f64::from(id).into()), ("text", text.into())]))
            }
            Ok(None) => Ok(JsValue::UNDEFINED),
            Err(e) => Err(JsValue::from_str(&e.to_string())),
        }
    }
}
