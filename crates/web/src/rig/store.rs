//! The rig's recording: downloaded, kept in IndexedDB as it grows ([`crate::storage`]), and
//! offered back after a reload or a crash. A restored recording opens like a file
//! ([`crate::Inner::open_file`]), so the preferences stay.

use wasm_bindgen_futures::spawn_local;
use web_sys::{Element, HtmlButtonElement};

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
        let inner = inner.clone();
        l.push(Listener::new(&view.download, "click", move |_| {
            let i = inner.borrow();
            if let Some(rec) = i.session.recording() {
                let name = format!("sonarmap-recording-{}.txt", storage::iso_now().replace([':', '.'], "-"));
                let _ = super::download::offer(&name, rec);
            }
        })?);
    }
    let restore_button: HtmlButtonElement = dom::find(root, "restore-button")?;
    {
        let (inner, view) = (inner.clone(), view.clone());
        l.push(Listener::new(&restore_button, "click", move |_| {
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
    let db = inner.borrow().rig.db.clone();
    let Some(db) = db else { return };
    view.restore.set_hidden(true);
    if let Err(e) = storage::start(&db, header, &storage::iso_now()).await {
        say(view, Some(&storage::describe(&e)));
        inner.borrow_mut().rig.db = None;
    }
}

/// Writes the queued recording lines to IndexedDB.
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
            i.rig.db.clone().map(|db| (db, n, lines))
        }
    };
    let Some((db, n, lines)) = job else { return };
    let (inner, view) = (inner.clone(), view.clone());
    spawn_local(async move {
        let result = storage::append(&db, n, &lines).await;
        let mut i = inner.borrow_mut();
        i.rig.storing = false;
        if let Err(e) = result {
            i.rig.db = None;
            i.rig.pending.clear();
            drop(i);
            say(&view, Some(&storage::describe(&e)));
        } else if !i.rig.pending.is_empty() {
            drop(i);
            flush(&inner, &view);
        }
    });
}
