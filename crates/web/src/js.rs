//! Small, checked helpers for browser objects that web-sys does not bind (or binds only behind
//! unstable flags) or that fakes in tests replace: property reads, method calls, awaiting
//! promises, and errors' names and messages. Web Serial has typed bindings of its own
//! ([`super::serial`]); what is left here works on plain `JsValue`s.

use js_sys::{Function, Promise, Reflect};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;

#[wasm_bindgen]
extern "C" {
    /// Anything thrown or rejected that has a `name` and a `message`: an `Error`, a
    /// `DOMException`, or a test's fake of either.
    #[wasm_bindgen(extends = js_sys::Object)]
    type Thrown;

    /// `e.name`, e.g. `NotFoundError`.
    #[wasm_bindgen(method, getter)]
    fn name(this: &Thrown) -> Option<String>;

    /// `e.message`.
    #[wasm_bindgen(method, getter)]
    fn message(this: &Thrown) -> Option<String>;
}

/// `obj[key]`, or `undefined`.
pub fn get(obj: &JsValue, key: &str) -> JsValue {
    Reflect::get(obj, &JsValue::from_str(key)).unwrap_or(JsValue::UNDEFINED)
}

/// True for `null` and `undefined`.
pub fn is_nullish(v: &JsValue) -> bool {
    v.is_null() || v.is_undefined()
}

/// Calls `obj.method(...args)`.
pub fn call(obj: &JsValue, method: &str, args: &[JsValue]) -> Result<JsValue, JsValue> {
    let f: Function = get(obj, method)
        .dyn_into()
        .map_err(|_| JsValue::from(js_sys::Error::new(&format!("{method} is not available here"))))?;
    let list = js_sys::Array::new();
    for a in args {
        list.push(a);
    }
    f.apply(obj, &list)
}

/// Awaits a value that may be a promise.
pub async fn resolve(v: JsValue) -> Result<JsValue, JsValue> {
    JsFuture::from(Promise::resolve(&v)).await
}

/// `e` as something with a name and a message, if it is an object (reading a property of
/// `undefined` would throw).
fn thrown(e: &JsValue) -> Option<&Thrown> {
    (e.is_object() || e.is_function()).then(|| e.unchecked_ref())
}

/// A DOMException's or Error's `name` (e.g. `NotFoundError`), or "".
pub fn error_name(e: &JsValue) -> String {
    thrown(e).and_then(Thrown::name).unwrap_or_default()
}

/// An error's message, or its text.
pub fn error_message(e: &JsValue) -> String {
    thrown(e).and_then(Thrown::message).or_else(|| e.as_string()).unwrap_or_else(|| format!("{e:?}"))
}

/// A plain object from key/value pairs.
pub fn object(pairs: &[(&str, JsValue)]) -> JsValue {
    let o = js_sys::Object::new();
    for (k, v) in pairs {
        let _ = Reflect::set(&o, &JsValue::from_str(k), v);
    }
    o.into()
}

/// Milliseconds from the page's time origin (monotonic).
pub fn now_ms() -> f64 {
    web_sys::window().and_then(|w| w.performance()).map_or(0.0, |p| p.now())
}
