//! "Estimate poses" in the accumulate panel (issue 19): the button, the result list (one row per
//! stop, with Accept) and Accept all placed; dragging a stop's vantage point on the map is the
//! inspector's (`inspect.rs`: a press on a stop's circle drags it instead of panning). The
//! accepting and nudging are the session's (`state::session::stops`); this binds them and
//! writes the list as text.
//!
//! The estimate runs off the page, in a worker (`www/worker.js` with `poses`, the worker's
//! module, built with feature `poses`: the page's download leaves the stop finding, the
//! per-stop clustering and the search out). The page posts what it opened (the log's bytes, or
//! a large file's handle) with its decoder and clustering settings and the poses set by hand
//! ([`start`]); the worker opens it again, places the stops and answers each one's numbers and
//! words (`answer`, [`estimate_poses`] here), which the session keeps
//! ([`Session::take_estimates`]). While it runs the button says so and takes no second click;
//! an answer that comes after another source replaced the one asked about is dropped
//! (`Inner::replace_source` forgets the run). One listener on the panel serves the three
//! buttons, and the frame queue writes the list whenever its rows change (they are part of
//! what a draw compares, `frames::Shown`).

use std::cell::RefCell;
use std::rc::Rc;

use js_sys::{Array, Float64Array, Promise, Uint8Array};
use wasm_bindgen::JsCast;
use wasm_bindgen_futures::JsFuture;
use web_sys::{Document, Element, HtmlButtonElement, HtmlElement, Worker, WorkerOptions, WorkerType};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::{js, Inner};
#[cfg(feature = "poses")]
use sonarmap_state::session::answer;
use sonarmap_state::session::{ProposalError, Session, StopRow};

type Shared = Rc<RefCell<Inner>>;

/// The page's message line.
type Say = Rc<dyn Fn(Option<String>)>;

/// The rows on show, and whether they were stale.
type Written = Rc<RefCell<Option<(Vec<StopRow>, bool)>>>;

/// The result list, written when its rows change.
#[derive(Clone)]
pub struct StopsView {
    list: HtmlElement,
    all: HtmlElement,
    written: Written,
}

impl StopsView {
    /// Writes the rows the session holds, when they differ from those on show.
    pub fn update(&self, session: &Session) {
        let now = (session.stop_rows(), session.estimates_stale());
        if self.written.borrow().as_ref() == Some(&now) {
            return;
        }
        let Ok(doc) = dom::document() else { return };
        dom::clear(&self.list);
        if now.1 {
            let _ = add(&doc, &self.list, "li", "Made with other clustering settings: press Estimate poses again.");
        }
        for r in &now.0 {
            let _ = row(&doc, &self.list, r);
        }
        self.all.set_hidden(!now.0.iter().any(|r| r.acceptable));
        *self.written.borrow_mut() = Some(now);
    }
}

/// A child `tag` of `parent` holding `text`.
fn add(doc: &Document, parent: &Element, tag: &str, text: &str) -> Result<Element, wasm_bindgen::JsValue> {
    let el = doc.create_element(tag)?;
    el.set_text_content(Some(text));
    parent.append_child(&el)?;
    Ok(el)
}

/// One stop's row: what became of it, its numbers, and Accept when it can be.
fn row(doc: &Document, list: &Element, r: &StopRow) -> Result<(), wasm_bindgen::JsValue> {
    let li = add(doc, list, "li", "")?;
    let k = r.stop.to_string();
    li.set_attribute("data-stop", &k)?;
    add(doc, &li, "span", &r.said)?;
    add(doc, &li, "span", &r.hint)?.set_class_name("hint");
    if r.acceptable {
        let b = add(doc, &li, "button", "Accept")?;
        b.set_attribute("type", "button")?;
        b.set_attribute("data-accept", &k)?;
    }
    Ok(())
}

/// Binds the panel's buttons under `root` (one listener on `#stops`); `say` is the page's
/// message line. Returns the listener and the list's view.
pub fn bind(
    root: &Element,
    inner: &Shared,
    say: impl Fn(Option<String>) + 'static,
) -> Result<(Listener, StopsView), ShellError> {
    let view =
        StopsView { list: dom::find(root, "stop-list")?, all: dom::find(root, "accept-all")?, written: Rc::default() };
    let panel: Element = dom::find(root, "stops")?;
    let (inner, say): (Shared, Say) = (inner.clone(), Rc::new(say));
    let listener = Listener::new(&panel, "click", move |e| {
        let Some(button) = e.target().and_then(|t| t.dyn_into::<HtmlButtonElement>().ok()) else { return };
        let accept = button.get_attribute("data-accept").and_then(|s| s.parse::<usize>().ok());
        let result = match (button.id().as_str(), accept) {
            ("estimate-poses", _) => start(&inner, button, say.clone()),
            ("accept-all", _) => inner.borrow_mut().session.accept_all_stops().map_err(|e| e.to_string()),
            (_, Some(k)) if k >= 1 => inner.borrow_mut().session.accept_stop(k - 1).map_err(|e| e.to_string()),
            _ => return,
        };
        say(result.err());
        let _ = inner.borrow_mut().redraw();
    })?;
    Ok((listener, view))
}

/// Posts the log's bytes (or the large file's handle), its decoder and clustering settings and
/// the poses set by hand to the pose search's worker; its answer (or why there is none) goes to
/// the session and `say` when it comes. Nothing starts while a run is going.
fn start(inner: &Shared, button: HtmlButtonElement, say: Say) -> Result<(), String> {
    let i = inner.borrow();
    if i.poses.is_some() {
        return Ok(());
    }
    let data: wasm_bindgen::JsValue = match (i.session_data(), i.file_blob()) {
        (Some(bytes), _) => Uint8Array::from(bytes.as_slice()).into(),
        (None, Some(file)) => file.into(),
        _ => return Err("Estimate poses needs the whole log: download the recording and open it".into()),
    };
    let params = i.session.analysis().params();
    let mut spans = Vec::new();
    for s in i.session.analysis().spans() {
        spans.extend([s.first as f64, s.last as f64, s.pose.x, s.pose.y, s.pose.heading_deg]);
    }
    let decoder = sonarmap_core::decode::DecoderConfig { live: false, ..i.session.preferences().decoder };
    let message = js::object(&[
        ("poses", data),
        ("name", i.session.source().into()),
        ("decoder", decoder.to_words().into()),
        ("params", params.to_words().into()),
        ("spans", Float64Array::from(spans.as_slice()).into()),
    ]);
    drop(i);
    let failed = |e: wasm_bindgen::JsValue| format!("could not start the pose search: {}", js::error_message(&e));
    let options = WorkerOptions::new();
    options.set_type(WorkerType::Module);
    let worker = Worker::new_with_options("worker.js", &options).map_err(failed)?;
    // The worker's first message (its answer, or why it has none), or its error event.
    let answered = Promise::new(&mut |resolve, reject| {
        worker.set_onmessage(Some(&resolve));
        worker.set_onerror(Some(&reject));
    });
    worker.post_message(&message).map_err(failed)?;
    let label = button.text_content();
    button.set_disabled(true);
    button.set_text_content(Some("Estimating poses…"));
    inner.borrow_mut().poses = Some(worker.clone());
    let weak = Rc::downgrade(inner);
    wasm_bindgen_futures::spawn_local(async move {
        let reply = JsFuture::from(answered).await;
        worker.terminate();
        button.set_disabled(false);
        button.set_text_content(label.as_deref());
        let Some(inner) = weak.upgrade() else { return };
        let mut i = inner.borrow_mut();
        // Asked about the source on show (another one forgets the run).
        if i.poses.take_if(|w| *w == worker).is_none() {
            return;
        }
        let data = reply.map(|e| js::get(&e, "data"));
        let result = match data.as_ref().map(|d| (js::get(d, "error").as_string(), d)) {
            Err(e) => {
                let why = js::get(e, "message").as_string().unwrap_or_else(|| "its worker stopped".into());
                Err(format!("Estimate poses failed: {why}"))
            }
            // The search's own message (no stops, a log it cannot read) says what to do.
            Ok((Some(why), _)) => Err(why),
            Ok((None, d)) => {
                let numbers = js::get(d, "numbers").dyn_into::<Float64Array>().map(|a| a.to_vec());
                let words = js::get(d, "words").dyn_into::<Array>();
                let taken = match (numbers, words) {
                    (Ok(n), Ok(w)) => {
                        i.session.take_estimates(params, &n, w.iter().filter_map(|w| w.as_string()).collect())
                    }
                    _ => Err(ProposalError::Garbled),
                };
                taken.map_err(|e| format!("Estimate poses failed: {e}"))
            }
        };
        say(result.err());
        let _ = i.redraw();
    });
    Ok(())
}

/// Runs in the pose search's worker (`www/worker.js`, the worker's module): estimates the poses
/// of the log in `bytes` (named `name`) with the page's decoder settings, clustering parameters
/// and poses set by hand ([`start`] posts them) and answers `{numbers, words}`
/// (`answer::Answer`).
#[cfg(feature = "poses")]
#[wasm_bindgen::prelude::wasm_bindgen(js_name = estimatePoses)]
pub fn estimate_poses(
    bytes: &[u8],
    name: &str,
    decoder: &str,
    params: &str,
    spans: &[f64],
) -> Result<wasm_bindgen::JsValue, wasm_bindgen::JsError> {
    let a = answer::answer(bytes, name, decoder, params, spans).map_err(|e| wasm_bindgen::JsError::new(&e))?;
    let words: Array = a.words().into_iter().map(wasm_bindgen::JsValue::from).collect();
    Ok(js::object(&[("numbers", Float64Array::from(a.numbers().as_slice()).into()), ("words", words.into())]))
}
