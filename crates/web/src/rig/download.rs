//! Download recording: the recording's text handed to the browser in pieces. A school day's
//! recording is about 15 MB of text; made as one string it took twice that of the module's
//! memory at the end of a growing string's doublings, and wasm memory never shrinks, so the tab
//! kept that for good after one click (measured by tests/e2e/soak.test.mjs). A piece at a time,
//! the text never needs more than one piece of the module's memory.

use js_sys::Array;
use wasm_bindgen::JsValue;

use sonarmap_core::recording::Recording;

/// How much text a piece holds before it goes to the browser, bytes.
const PIECE_BYTES: usize = 256 * 1024;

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
    let mut out = Pieces { parts: Array::new(), piece: String::new() };
    rec.write_text(&mut |line| out.push(line));
    out.finish()
}

/// Offers `rec` as a text download named `name`.
pub(super) fn offer(name: &str, rec: &Recording) -> Result<(), JsValue> {
    crate::exports::offer_parts(name, &parts(rec), "text/plain")
}
