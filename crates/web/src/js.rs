//! Small, checked helpers for calling browser APIs that web-sys binds only behind unstable flags
//! (Web Serial) or that fakes in tests replace: property reads, method calls, awaiting promises,
//! and error names. A fake `navigator.serial` is not an `instanceof SerialPort`, so everything
//! here works on plain `JsValue`s.

use js_sys::{Function, Promise, Reflect};
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_futures::JsFuture;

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

/// Calls `obj.method(...args)` and awaits its promise.
pub async fn call_async(obj: &JsValue, method: &str, args: &[JsValue]) -> Result<JsValue, JsValue> {
    resolve(call(obj, method, args)?).await
}

/// A DOMException's or Error's `name` (e.g. `NotFoundError`), or "".
pub fn error_name(e: &JsValue) -> String {
    get(e, "name").as_string().unwrap_or_default()
}

/// An error's message, or its text.
pub fn error_message(e: &JsValue) -> String {
    get(e, "message").as_string().or_else(|| e.as_string()).unwrap_or_else(|| format!("{e:?}"))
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
