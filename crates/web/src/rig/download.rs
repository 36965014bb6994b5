//! Download recording: the recording's text handed to the browser in pieces. A school day's
//! recording is about 15 MB of text; made as one string it took twice that of the module's
//! memory at the end of a growing string's doublings, and wasm memory never shrinks, so the tab
//! kept that for good after one click (measured by tests/e2e/soak.test.mjs). A piece at a time,
//! the text never needs more than one piece of the module's memory.

use js_sys::Array;
use wasm_bindgen::{JsCast, JsValue};
use web_sys::{Blob, BlobPropertyBag, HtmlAnchorElement, Url};

use sonarmap_core::recording::Recording;

/// How much text a piece holds before it goes to the browser, bytes.
const PIECE_BYTES: usize = 256 * 1024;
/// How long the download's object URL lives, ms (the browser may still be reading it).
const REVOKE_AFTER_MS: i32 = 60_000;

/// Text gathered into pieces for a Blob.
struct Pieces {
    parts: Array,
    piece: String,
}

impl Pieces {
    fn push(&mut self, line: &str) {
        self.piece.push_str(line);
        if self.piece.len() >= PIECE_BYTES {
            self.parts.push(&JsValue::from_str(&self.piece));
            self.piece.clear();
        }
    }

    fn finish(self) -> Array {
        if !self.piece.is_empty() {
            self.parts.push(&JsValue::from_str(&self.piece));
        }
        self.parts
    }
}

/// The recording's text, exactly as [`Recording::to_text`] writes it, as a Blob's parts.
fn parts(rec: &Recording) -> Array {
    let mut out = Pieces { parts: Array::new(), piece: rec.header_text() };
    let mut restarts = rec.restarts.iter().peekable();
    for (i, (t, bytes)) in rec.chunks.iter().enumerate() {
        while let Some(&(_, rt)) = restarts.next_if(|&&(at, _)| at <= i) {
            out.push(&Recording::restart_line(rt));
        }
        out.push(&Recording::chunk_line(*t, bytes));
    }
    for &(_, rt) in restarts {
        out.push(&Recording::restart_line(rt));
    }
    out.finish()
}

/// Offers `rec` as a text download named `name`.
pub(super) fn offer(name: &str, rec: &Recording) -> Result<(), JsValue> {
    let options = BlobPropertyBag::new();
    options.set_type("text/plain");
    let blob = Blob::new_with_str_sequence_and_options(&parts(rec), &options)?;
    let url = Url::create_object_url_with_blob(&blob)?;
    let document = crate::dom::document().map_err(JsValue::from)?;
    let a: HtmlAnchorElement = document.create_element("a")?.unchecked_into();
    a.set_href(&url);
    a.set_download(name);
    a.set_hidden(true);
    // Some browsers only follow a download link that is in the document.
    match document.body() {
        Some(body) => {
            body.append_child(&a)?;
            a.click();
            a.remove();
        }
        None => a.click(),
    }
    let revoke = wasm_bindgen::closure::Closure::once_into_js(move || {
        let _ = Url::revoke_object_url(&url);
    });
    if let Some(w) = web_sys::window() {
        w.set_timeout_with_callback_and_timeout_and_arguments_0(revoke.unchecked_ref(), REVOKE_AFTER_MS)?;
    }
    Ok(())
}
