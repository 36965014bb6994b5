//! The objects worker's module (feature `objects`, built into the large-file worker's module
//! `www/pkg/worker/`; `www/objects.js` runs it): the state crate's
//! [`Tracker`](sonarmap_state::tracker::Tracker) behind one exported handle, and the scene
//! reader ([`scene_numbers`]). The page's end is `tracker.rs`.

use wasm_bindgen::prelude::*;

use sonarmap_state::tracker::{Reply, Tracker};

/// Reads a scene's JSON for the page (Load scene, a link's or the settings' scene, the menu's
/// custom scene): the scene as numbers (`sonarmap_sim::wire`), or throws why it cannot be used.
/// The parser and its checks run here, so the page's module at load leaves them out.
#[wasm_bindgen(js_name = sceneNumbers)]
pub fn scene_numbers(text: &str) -> Result<js_sys::Float64Array, JsValue> {
    match sonarmap_sim::Scene::from_json(text) {
        Ok(scene) => Ok(js_sys::Float64Array::from(&sonarmap_sim::wire::to_numbers(&scene)[..])),
        Err(e) => Err(JsValue::from_str(&format!("The scene could not be used: {e}"))),
    }
}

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
