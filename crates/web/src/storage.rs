//! Keeping the recording in IndexedDB as it grows, so a reload or a crashed tab loses nothing.
//!
//! Database `sonarmap`, store `recording`: key `header` holds the recording's header text,
//! `started` when it began, and keys `0, 1, 2, …` hold batches of chunk lines in order (see
//! [`sonarmap_core::recording`]). Joined, they are a complete recording that the page reopens.
//! The session forgets the chunks stored; the whole recording is then the stored batches and
//! the lines still queued (see `rig::download`).

use std::cell::RefCell;
use std::rc::Rc;

use js_sys::{Array, Function, Promise};
use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_futures::JsFuture;
use web_sys::{IdbDatabase, IdbObjectStore, IdbOpenDbRequest, IdbRequest, IdbTransaction, IdbTransactionMode};

use super::js;

const DB: &str = "sonarmap";
const STORE: &str = "recording";

/// Handlers kept alive while a request or transaction is pending, dropped after it settles
/// (so nothing leaks, whichever of them fired).
type Handlers = Rc<RefCell<Vec<Closure<dyn FnMut()>>>>;

/// Awaits an IndexedDB request's result.
async fn done(req: &IdbRequest) -> Result<JsValue, JsValue> {
    let handlers: Handlers = Rc::default();
    let (h, r) = (handlers.clone(), req.clone());
    let promise = Promise::new(&mut |resolve: Function, reject: Function| {
        let r1 = r.clone();
        let ok = Closure::<dyn FnMut()>::new(move || {
            let _ = resolve.call1(&JsValue::NULL, &r1.result().unwrap_or(JsValue::UNDEFINED));
        });
        let r2 = r.clone();
        let fail = Closure::<dyn FnMut()>::new(move || {
            let _ = reject.call1(&JsValue::NULL, &error_of(&r2));
        });
        r.set_onsuccess(Some(ok.as_ref().unchecked_ref()));
        r.set_onerror(Some(fail.as_ref().unchecked_ref()));
        h.borrow_mut().extend([ok, fail]);
    });
    let result = JsFuture::from(promise).await;
    req.set_onsuccess(None);
    req.set_onerror(None);
    drop(handlers);
    result
}

/// Awaits a transaction's end: `complete`, or the error that aborted it (e.g. a full quota,
/// which can abort a transaction whose requests all succeeded).
async fn committed(tx: &IdbTransaction) -> Result<(), JsValue> {
    let handlers: Handlers = Rc::default();
    let (h, t) = (handlers.clone(), tx.clone());
    let promise = Promise::new(&mut |resolve: Function, reject: Function| {
        let ok = Closure::<dyn FnMut()>::new(move || {
            let _ = resolve.call0(&JsValue::NULL);
        });
        let (t1, reject2) = (t.clone(), reject.clone());
        let fail = Closure::<dyn FnMut()>::new(move || {
            let _ = reject2.call1(&JsValue::NULL, &error_of(&t1));
        });
        let t2 = t.clone();
        let abort = Closure::<dyn FnMut()>::new(move || {
            let _ = reject.call1(&JsValue::NULL, &error_of(&t2));
        });
        t.set_oncomplete(Some(ok.as_ref().unchecked_ref()));
        t.set_onerror(Some(fail.as_ref().unchecked_ref()));
        t.set_onabort(Some(abort.as_ref().unchecked_ref()));
        h.borrow_mut().extend([ok, fail, abort]);
    });
    let result = JsFuture::from(promise).await.map(|_| ());
    tx.set_oncomplete(None);
    tx.set_onerror(None);
    tx.set_onabort(None);
    drop(handlers);
    result
}

/// The `error` of a request or transaction, or a generic one.
fn error_of(target: &JsValue) -> JsValue {
    let e = js::get(target, "error");
    if js::is_nullish(&e) {
        JsValue::from_str("IndexedDB request failed")
    } else {
        e
    }
}

/// Opens (creating on first use) the database.
pub async fn open() -> Result<IdbDatabase, JsValue> {
    let window = web_sys::window().ok_or_else(|| JsValue::from_str("no window"))?;
    let factory = window.indexed_db()?.ok_or_else(|| JsValue::from_str("this browser has no IndexedDB"))?;
    let req: IdbOpenDbRequest = factory.open_with_u32(DB, 1)?;
    let upgrade = Closure::<dyn FnMut()>::new({
        let req = req.clone();
        move || {
            if let Ok(db) = req.result().and_then(|r| r.dyn_into::<IdbDatabase>()) {
                if !db.object_store_names().contains(STORE) {
                    let _ = db.create_object_store(STORE);
                }
            }
        }
    });
    req.set_onupgradeneeded(Some(upgrade.as_ref().unchecked_ref()));
    let db = done(&req).await;
    req.set_onupgradeneeded(None);
    drop(upgrade);
    db?.dyn_into::<IdbDatabase>()
}

fn transaction(db: &IdbDatabase) -> Result<(IdbTransaction, IdbObjectStore), JsValue> {
    let names = Array::of1(&JsValue::from_str(STORE));
    let tx = db.transaction_with_str_sequence_and_mode(&names, IdbTransactionMode::Readwrite)?;
    let store = tx.object_store(STORE)?;
    Ok((tx, store))
}

fn store(db: &IdbDatabase) -> Result<IdbObjectStore, JsValue> {
    transaction(db).map(|(_, s)| s)
}

/// Starts a new stored recording with this header.
pub async fn start(db: &IdbDatabase, header: &str, started: &str) -> Result<(), JsValue> {
    let (tx, s) = transaction(db)?;
    s.clear()?;
    s.put_with_key(&JsValue::from_str(header), &JsValue::from_str("header"))?;
    s.put_with_key(&JsValue::from_str(started), &JsValue::from_str("started"))?;
    committed(&tx).await
}

/// Appends batch number `n` of chunk lines; resolves once it is stored for good.
pub async fn append(db: &IdbDatabase, n: u32, lines: &str) -> Result<(), JsValue> {
    let (tx, s) = transaction(db)?;
    s.put_with_key(&JsValue::from_str(lines), &JsValue::from(n))?;
    committed(&tx).await
}

/// Asks for every stored value: the batches (numeric keys sort first), then `header` and
/// `started`. The request is made at once, so it sees every batch whose write began before, and
/// no later one.
pub fn ask_all(db: &IdbDatabase) -> Result<IdbRequest, JsValue> {
    store(db)?.get_all()
}

/// What [`ask_all`] asked for: the stored batches of chunk lines as the browser holds them
/// (never copied into the module: a day's are 14 MB), with the header and when it started;
/// `None` without a stored recording.
pub async fn stored(all: &IdbRequest) -> Result<Option<(Array, String, String)>, JsValue> {
    let values = Array::from(&done(all).await?);
    let Some(n) = values.length().checked_sub(2) else { return Ok(None) };
    let (Some(header), started) = (values.get(n).as_string(), values.get(n + 1).as_string()) else { return Ok(None) };
    Ok(Some((values.slice(0, n), header, started.unwrap_or_default())))
}

/// The stored recording, if any: `(started, text, batches)`.
pub async fn load(db: &IdbDatabase) -> Result<Option<(String, String, u32)>, JsValue> {
    let Some((batches, header, started)) = stored(&ask_all(db)?).await? else { return Ok(None) };
    let text = header + &String::from(batches.join(""));
    Ok(Some((started, text, batches.length())))
}

/// Forgets the stored recording.
pub async fn clear(db: &IdbDatabase) -> Result<(), JsValue> {
    done(&store(db)?.clear()?).await.map(|_| ())
}

/// The current wall-clock time as ISO 8601 (for "started").
pub fn iso_now() -> String {
    js_sys::Date::new_0().to_iso_string().as_string().unwrap_or_default()
}

/// A readable error text for storage failures.
pub fn describe(e: &JsValue) -> String {
    let name = js::error_name(e);
    if name == "QuotaExceededError" {
        "The browser's storage is full: the recording goes on in memory only — download it before closing the tab."
            .into()
    } else {
        format!("The recording could not be saved in the browser ({}); it goes on in memory.", js::error_message(e))
    }
}
