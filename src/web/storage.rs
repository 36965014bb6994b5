//! Keeping the recording in IndexedDB as it grows, so a reload or a crashed tab loses nothing.
//!
//! Database `sonarmap`, store `recording`: key `header` holds the recording's header text,
//! `started` when it began, and keys `0, 1, 2, …` hold batches of chunk lines in order (see
//! [`crate::recording`]). Joined, they are a complete recording that the page reopens.

use js_sys::{Array, Function, Promise};
use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_futures::JsFuture;
use web_sys::{IdbDatabase, IdbObjectStore, IdbOpenDbRequest, IdbRequest, IdbTransactionMode};

use super::js;

const DB: &str = "sonarmap";
const STORE: &str = "recording";

/// Awaits an IndexedDB request's result.
async fn done(req: &IdbRequest) -> Result<JsValue, JsValue> {
    let req2 = req.clone();
    let promise = Promise::new(&mut |resolve: Function, reject: Function| {
        let r = req2.clone();
        let ok = Closure::once_into_js(move || {
            let _ = resolve.call1(&JsValue::NULL, &r.result().unwrap_or(JsValue::UNDEFINED));
        });
        let r = req2.clone();
        let fail = Closure::once_into_js(move || {
            let e = js::get(&r, "error");
            let e = if js::is_nullish(&e) { JsValue::from_str("IndexedDB request failed") } else { e };
            let _ = reject.call1(&JsValue::NULL, &e);
        });
        req2.set_onsuccess(Some(ok.unchecked_ref()));
        req2.set_onerror(Some(fail.unchecked_ref()));
    });
    JsFuture::from(promise).await
}

/// Opens (creating on first use) the database.
pub async fn open() -> Result<IdbDatabase, JsValue> {
    let window = web_sys::window().ok_or_else(|| JsValue::from_str("no window"))?;
    let factory = window.indexed_db()?.ok_or_else(|| JsValue::from_str("this browser has no IndexedDB"))?;
    let req: IdbOpenDbRequest = factory.open_with_u32(DB, 1)?;
    let upgrade = Closure::once_into_js({
        let req = req.clone();
        move || {
            if let Ok(db) = req.result().and_then(|r| r.dyn_into::<IdbDatabase>()) {
                if !db.object_store_names().contains(STORE) {
                    let _ = db.create_object_store(STORE);
                }
            }
        }
    });
    req.set_onupgradeneeded(Some(upgrade.unchecked_ref()));
    done(&req).await?.dyn_into::<IdbDatabase>()
}

fn store(db: &IdbDatabase) -> Result<IdbObjectStore, JsValue> {
    let names = Array::of1(&JsValue::from_str(STORE));
    db.transaction_with_str_sequence_and_mode(&names, IdbTransactionMode::Readwrite)?.object_store(STORE)
}

/// Starts a new stored recording with this header.
pub async fn start(db: &IdbDatabase, header: &str, started: &str) -> Result<(), JsValue> {
    let s = store(db)?;
    done(&s.clear()?).await?;
    done(&s.put_with_key(&JsValue::from_str(header), &JsValue::from_str("header"))?).await?;
    done(&s.put_with_key(&JsValue::from_str(started), &JsValue::from_str("started"))?).await?;
    Ok(())
}

/// Appends batch number `n` of chunk lines.
pub async fn append(db: &IdbDatabase, n: u32, lines: &str) -> Result<(), JsValue> {
    let s = store(db)?;
    done(&s.put_with_key(&JsValue::from_str(lines), &JsValue::from(n))?).await?;
    Ok(())
}

/// The stored recording, if any: `(started, text, batches)`.
pub async fn load(db: &IdbDatabase) -> Result<Option<(String, String, u32)>, JsValue> {
    let s = store(db)?;
    let header = done(&s.get(&JsValue::from_str("header"))?).await?;
    let Some(header) = header.as_string() else { return Ok(None) };
    let started = done(&s.get(&JsValue::from_str("started"))?).await?.as_string().unwrap_or_default();
    // Numeric keys sort before strings, in order.
    let values = done(&s.get_all()?).await?;
    let mut text = header;
    let mut batches = 0;
    for v in Array::from(&values).iter() {
        if let Some(lines) = v.as_string() {
            if lines.starts_with('@') || lines.starts_with('!') {
                text.push_str(&lines);
                batches += 1;
            }
        }
    }
    Ok(Some((started, text, batches)))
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
