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
    let mut out = Pieces { parts: Array::new(), piece: rec.header_text() };
    match stored {
        Some((batches, queued)) => {
            out.flush();
            out.parts = out.parts.concat(&batches);
            out.push(&queued);
        }
        None => {
            out.piece.clear();
            rec.write_text(&mut |line| out.push(line));
        }
    }
    out.flush();
    out.parts
}

/// What to do with the whole recording ([`read_whole`]): its parts, `None` without one.
pub(crate) type Then = Box<dyn FnOnce(&Shared, Result<Option<Array>, String>)>;

/// Reads the whole recording of the session on show as a Blob's parts (from IndexedDB for a
/// rig's, whose older chunks the session forgot), then calls `then` with them. One reader for
/// every use (the download, the session file, the API).
pub(crate) fn read_whole(inner: &Shared, then: Then) {
    let asked = {
        let i = inner.borrow();
        let stored = i.rig.stored_in.as_ref().filter(|_| i.session.is_rig());
        match (stored, i.session.recording()) {
            (Some(db), Some(_)) => storage::ask_all(db).map(|all| (all, i.rig.pending.clone())),
            (_, rec) => {
                let parts = rec.map(|r| parts(r, None));
                drop(i);
                return then(inner, Ok(parts));
            }
        }
    };
    let inner = inner.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let read = match asked {
            Ok((all, queued)) => storage::batches(&all).await.map(|b| (b, queued)),
            Err(e) => Err(e),
        };
        let result = match read {
            Ok(stored) => Ok(inner.borrow().session.recording().map(|r| parts(r, Some(stored)))),
            Err(e) => Err(storage::describe(&e)),
        };
        then(&inner, result);
    });
}
