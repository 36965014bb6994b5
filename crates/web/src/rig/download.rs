//! Download recording: the recording's text handed to the browser in pieces. A school day's
//! recording is about 15 MB of text; made as one string it took twice that of the module's
//! memory at the end of a growing string's doublings, and wasm memory never shrinks, so the tab
//! kept that for good after one click (measured by tests/e2e/soak.test.mjs). A piece at a time,
//! the text never needs more than one piece of the module's memory.
//!
//! A rig's recording is kept in IndexedDB as it grows, and the session forgets the chunks
//! stored there ([`sonarmap_state::session::Session::forget_recorded`]): the whole recording
//! is then its header, the stored batches (handed on as the browser holds them, never copied
//! into the module) and the lines still queued for storing, taken at the moment the batches
//! are asked for (every batch not queued any more is in a write begun before).

use js_sys::Array;
use wasm_bindgen::JsValue;

use super::view::View;
use super::Shared;
use crate::storage;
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
            self.flush();
        }
    }

    fn flush(&mut self) {
        if !self.piece.is_empty() {
            self.parts.push(&JsValue::from_str(&self.piece));
            self.piece.clear();
        }
    }
}

/// The recording's text, exactly as [`Recording::to_text`] writes it, as a Blob's parts; of a
/// recording stored in the browser, its header, the stored `batches` and the `queued` lines.
fn parts(rec: &Recording, stored: Option<(Array, String)>) -> Array {
    let mut out = Pieces { parts: Array::new(), piece: String::new() };
    match stored {
        Some((batches, queued)) => {
            out.push(&rec.header_text());
            out.flush();
            out.parts = out.parts.concat(&batches);
            out.push(&queued);
        }
        None => rec.write_text(&mut |line| out.push(line)),
    }
    out.flush();
    out.parts
}

/// What the whole recording is wanted for ([`read_whole`]).
pub(crate) enum Want {
    /// Download recording.
    Download(View),
    /// The session file (its data).
    Session,
    /// The API's `recording_text`: resolved with the text, or `undefined` without a recording.
    Text(js_sys::Function),
}

/// Reads the whole recording of the session on show (from IndexedDB for a rig's, whose older
/// chunks the session forgot) and does with it what is wanted.
pub(crate) fn read_whole(inner: &Shared, want: Want) {
    let asked = {
        let i = inner.borrow();
        match (i.rig.stored_in.as_ref().filter(|_| i.session.is_rig()), i.session.recording()) {
            (Some(db), Some(_)) => Some(storage::ask_all(db).map(|all| (all, i.rig.pending.clone()))),
            _ => None,
        }
    };
    let inner = inner.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let read = match asked {
            Some(Ok((all, queued))) => match storage::stored(&all).await {
                Ok(Some((batches, ..))) => Ok(Some((batches, queued))),
                Ok(None) => Err(JsValue::NULL),
                Err(e) => Err(e),
            },
            Some(Err(e)) => Err(e),
            None => Ok(None),
        };
        let i = inner.borrow();
        let whole = read.map(|stored| i.session.recording().map(|r| parts(r, stored)));
        match (want, whole) {
            (Want::Download(view), whole) => {
                let name = format!("sonarmap-recording-{}.txt", storage::iso_now().replace([':', '.'], "-"));
                let offered =
                    whole.and_then(|p| p.map_or(Ok(()), |p| crate::exports::offer_parts(&name, &p, "text/plain")));
                super::view::say(&view, offered.err().map(|e| storage::describe(&e)).as_deref());
            }
            (Want::Session, Ok(Some(p))) => {
                let data = String::from(p.join(""));
                if let Err(e) = crate::exports::offer_session(&i, data.as_bytes()) {
                    web_sys::console::error_1(&e);
                }
            }
            (Want::Text(resolve), whole) => {
                let text = whole.ok().flatten().map_or(JsValue::UNDEFINED, |p| p.join("").into());
                let _ = resolve.call1(&JsValue::NULL, &text);
            }
            (Want::Session, _) => {}
        }
    });
}
