//! Errors of the web shell: a message a user can act on, with the browser's own words attached.

use std::fmt;

use wasm_bindgen::JsValue;

/// A failure in the browser glue.
#[derive(Debug)]
pub struct ShellError {
    message: String,
}

impl ShellError {
    /// An error with this message.
    pub fn new(message: impl Into<String>) -> Self {
        ShellError { message: message.into() }
    }
}

impl fmt::Display for ShellError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for ShellError {}

/// Wraps a `JsValue` error with what we were doing: `map_err(context("reading the file"))`.
pub fn context(what: &'static str) -> impl Fn(JsValue) -> ShellError {
    move |js| {
        let detail = js
            .as_string()
            .or_else(|| js_sys::Reflect::get(&js, &"message".into()).ok().and_then(|m| m.as_string()))
            .unwrap_or_else(|| format!("{js:?}"));
        ShellError::new(format!("{what}: {detail}"))
    }
}

impl From<ShellError> for JsValue {
    fn from(e: ShellError) -> Self {
        js_sys::Error::new(&e.message).into()
    }
}
