//! The rig's recording: downloaded, kept in IndexedDB as it grows ([`crate::storage`]), and
//! offered back after a reload or a crash. A restored recording opens like a file
//! ([`crate::Inner::open_file`]), so the preferences stay; so does the whole recording when
//! the timeline offers it (a live source keeps only its last sweeps in memory).
//!
//! Once a batch is stored for good, the session forgets its chunks: the memory holds only what
//! is not stored yet (the queue, and the chunks of the batch being written), and the download
//! reads the rest back (`download`).

use wasm_bindgen_futures::spawn_local;
use web_sys::{Element, HtmlButtonElement};

use super::download::{read_whole, Want};
use super::files::open_bytes;
use super::view::{say, View};
use super::Shared;
use crate::dom::{self, Listener};
use crate::error::ShellError;
use crate::storage;
use sonarmap_core::recording::Recording;

/// How often stored recording batches are written, ms.
pub(super) const STORE_EVERY_MS: i32 = 500;

/// Binds Download recording, the restore offer's buttons and the page leaving; opens the
/// storage and offers a recording left behind.
pub(super) fn bind(root: &Element, inner: &Shared, view: &View, l: &mut Vec<Listener>) -> Result<(), ShellError> {
    {
        let (inner, view) = (inner.clone(), view.clone());
        l.push(Listener::new(&view.download.clone(), "click", move |_| {
            read_whole(&inner, Want::Download(view.clone()))
        })?);
    }
    // The restore offer, and the timeline's Open the whole recording (a live rig keeps only its
    // last sweeps in memory): the recording stored in the browser opens like a file.
    for id in ["restore-button", "timeline-whole"] {
        let button: HtmlButtonElement = dom::find(root, id)?;
        let (inner, view) = (inner.clone(), view.clone());
        l.push(Listener::new(&button, "click", move |_| {
            // What is queued goes first (the read comes after it).
            flush(&inner, &view);
            let (inner, view) = (inner.clone(), view.clone());
            spawn_local(async move {
                let db = inner.borrow().rig.db.clone();
                let Some(db) = db else { return };
                if let Ok(Some((started, text, _))) = storage::load(&db).await {
                    open_bytes(&inner, &view, &format!("restored recording from {started}"), text.into_bytes());
                }
                view.restore.set_hidden(true);
            });
        })?);
    }
    let discard_button: HtmlButtonElement = dom::find(root, "restore-discard")?;
    {
        let (inner, view) = (inner.clone(), view.clone());
        l.push(Listener::new(&discard_button, "click", move |_| {
            view.restore.set_hidden(true);
            let db = inner.borrow().rig.db.clone();
            if let Some(db) = db {
                spawn_local(async move {
                    let _ = storage::clear(&db).await;
                });
            }
        })?);
    }
    // Leaving the page (reload, close): what is queued is written now.
    let window = web_sys::window().ok_or(ShellError::new("no window"))?;
    {
        let (weak, view) = (std::rc::Rc::downgrade(inner), view.clone());
        l.push(Listener::new(window.as_ref(), "pagehide", move |_| {
            if let Some(inner) = weak.upgrade() {
                flush(&inner, &view);
            }
        })?);
    }
    open_and_offer(inner, view);
    Ok(())
}

/// Opens the storage, and offers a recording left when the page last closed.
fn open_and_offer(inner: &Shared, view: &View) {
    let (inner, view) = (inner.clone(), view.clone());
    spawn_local(async move {
        let Ok(db) = storage::open().await else { return };
        if let Ok(Some((started, text, batches))) = storage::load(&db).await {
            if batches > 0 {
                view.restore_text.set_text_content(Some(&format!(
                    "A recording from {started} ({} bytes) was left when the page closed.",
                    Recording::parse(text.as_bytes()).map_or(0, |r| r.byte_count())
                )));
                view.restore.set_hidden(false);
            }
        }
        inner.borrow_mut().rig.db = Some(db);
    });
}

/// Starts storing a new recording with `header` (the offer of an old one goes).
pub(super) async fn start(inner: &Shared, view: &View, header: &str) {
    // Until the new recording's header is stored, nothing is forgotten (a batch of the last
    // recording may still be on its way).
    let db = {
        let mut i = inner.borrow_mut();
        i.rig.stored_in = None;
        i.rig.db.clone()
    };
    let Some(db) = db else { return };
    view.restore.set_hidden(true);
    let started = storage::start(&db, header, &storage::iso_now()).await;
    let mut i = inner.borrow_mut();
    match started {
        Ok(()) => i.rig.stored_in = Some(db),
        Err(e) => {
            i.rig.db = None;
            drop(i);
            say(view, Some(&storage::describe(&e)));
        }
    }
}

/// Writes the queued recording lines to IndexedDB. Once a batch is stored for good, the
/// session forgets its chunks. Should a write fail, nothing more is written (`storing` stays
/// set) and what is queued stays in memory from then on, the failed batch first: the stored
/// batches and the queue still make the whole recording.
pub(super) fn flush(inner: &Shared, view: &View) {
    let job = {
        let mut i = inner.borrow_mut();
        if i.rig.storing || i.rig.pending.is_empty() || i.rig.db.is_none() {
            None
        } else {
            i.rig.storing = true;
            let lines = std::mem::take(&mut i.rig.pending);
            let n = i.rig.batch;
            i.rig.batch += 1;
            // The lines queued are those of every chunk recorded so far.
            let chunks = i.session.recording().map_or(0, |r| r.chunks.len());
            i.rig.db.clone().map(|db| (db, n, lines, chunks))
        }
    };
    let Some((db, n, lines, chunks)) = job else { return };
    let (inner, view) = (inner.clone(), view.clone());
    spawn_local(async move {
        let result = storage::append(&db, n, &lines).await;
        let mut i = inner.borrow_mut();
        match result {
            Err(e) => {
                i.rig.pending.insert_str(0, &lines);
                drop(i);
                say(&view, Some(&storage::describe(&e)));
            }
            Ok(()) => {
                i.rig.storing = false;
                if i.rig.stored_in.is_some() {
                    i.session.forget_recorded(chunks);
                }
                if !i.rig.pending.is_empty() {
                    drop(i);
                    flush(&inner, &view);
                }
            }
        }
    });
}
