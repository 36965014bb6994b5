//! Download recording: the recording's text handed to the browser in pieces. A school day's
//! recording is about 15 MB of text; made as one string it took twice that of the module's
//! memory at the end of a growing string's doublings, and wasm memory never shrinks, so the tab
//! kept that for good after one click (measured by tests/e2e/soak.test.mjs). A piece at a time,
//! the text never needs more than one piece of the module's memory.
//!
//! A rig's recording is kept in IndexedDB as it grows, and the session forgets the chunks
//! stored there ([`sonarmap_state::session::Session::forget_recorded`]): the whole recording
//! is then its header, the stored batches (handed on as the browser holds them, never copied
//! into the module) and the chunks still in memory after them. While it is read back, nothing
//! more is forgotten, so what the batches end with is still in memory.

use js_sys::Array;
use wasm_bindgen::JsValue;

use super::Shared;
use crate::storage;
use sonarmap_core::recording::Recording;

/// Why the whole recording could not be made.
const UNREAD: &str = "The older part of the recording could not be read back from the browser's storage.";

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

/// The recording's text, exactly as [`Recording::to_text`] writes it, as a Blob's parts: the
/// header, the `stored` batches with the chunks and restarts they hold, then the lines after.
fn parts(rec: &Recording, stored: Option<(Array, usize, usize)>) -> Array {
    let mut out = Pieces { parts: Array::new(), piece: rec.header_text() };
    let (chunk, restart) = match stored {
        Some((batches, chunks, restarts)) => {
            out.flush();
            out.parts = out.parts.concat(&batches);
            (chunks, restarts)
        }
        None => (0, 0),
    };
    rec.write_tail(chunk, restart, &mut |line| out.push(line));
    out.flush();
    out.parts
}

/// What to do with the whole recording ([`read_whole`]): its parts, `None` without one.
pub(crate) type Then = Box<dyn FnOnce(&Shared, Result<Option<Array>, String>)>;

/// Reads the whole recording of the session on show as a Blob's parts (from IndexedDB where
/// the session forgot its older chunks), then calls `then` with them. One reader for every
/// use (the download, opening it whole, the session file, the API).
pub(crate) fn read_whole(inner: &Shared, then: Then) {
    let db = {
        let mut i = inner.borrow_mut();
        let rec = i.session.recording();
        if rec.map_or(true, |r| r.chunks.first() == 0) {
            let parts = rec.map(|r| parts(r, None));
            drop(i);
            return then(inner, Ok(parts));
        }
        i.rig.reading += 1;
        i.rig.stored_in.clone()
    };
    let inner = inner.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let read = match db {
            Some(db) => storage::stored_lines(&db).await.ok(),
            None => None,
        };
        let result = {
            let mut i = inner.borrow_mut();
            i.rig.reading -= 1;
            let stored = i.rig.stored;
            if i.rig.reading == 0 {
                i.session.forget_recorded(stored);
            }
            let rec = i.session.recording();
            let (batches, end) = read.unzip();
            let mut end = end.as_deref().unwrap_or("").split(' ').map(|n| n.parse::<usize>().ok());
            match (rec, batches, end.next().flatten(), end.next().flatten()) {
                (Some(rec), Some(batches), Some(chunks), Some(restarts)) if chunks >= rec.chunks.first() => {
                    Ok(Some(parts(rec, Some((batches, chunks, restarts)))))
                }
                _ => Err(UNREAD.to_string()),
            }
        };
        then(&inner, result);
    });
}
