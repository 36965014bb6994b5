//! Large files read off the page's thread, with progress and Cancel.
//!
//! A 100 MB log takes seconds to decode; on the page's thread that would freeze it. Instead a
//! module Web Worker (`www/worker.js`) loads this crate built with feature `worker` (its own
//! module, `www/pkg/worker/`: the page at load leaves the reader out) and runs `read_in_worker`: it
//! reads the file a slice at a time with the core's [`Loader`] and encodes each slice's records
//! as a compact [`Batch`] (a transferred buffer, no copying of millions of JS objects). A second
//! worker of its own (the clusterer, [`Ahead`], on the other core) makes and clusters the sweeps
//! each batch finished ([`ClusterAhead`], the same core code), and both go to the page. The page
//! adds each batch to a loading [`Session`] and appends the sweeps whole, particles and
//! clusters, so its own tasks stay short. Its source (with that analysis) replaces
//! the one on show only when the whole file is in, through [`Inner::replace_source`] like any
//! other file, so every preference stays; Cancel stops the workers and leaves the page as it
//! was. The reader waits for the page's acknowledgements, so batches never pile up in memory.

use std::cell::RefCell;
#[cfg(feature = "worker")]
use std::collections::VecDeque;
use std::rc::Rc;

use js_sys::Uint8Array;
use wasm_bindgen::closure::Closure;
#[cfg(feature = "worker")]
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{
    HtmlButtonElement, HtmlElement, MessageChannel, MessageEvent, MessagePort, Worker, WorkerOptions, WorkerType,
};

use super::dom;
use super::error::ShellError;
use super::js;
use super::Inner;
#[cfg(feature = "worker")]
use sonarmap_core::ahead::ClusterAhead;
#[cfg(feature = "worker")]
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::DecoderConfig;
#[cfg(feature = "worker")]
use sonarmap_core::loader::Loader;
use sonarmap_state::session::Session;

/// Files at least this large are read by the worker; smaller ones at once on the page.
pub const LARGE_FILE_BYTES: f64 = 4.0 * 1024.0 * 1024.0;
/// The slice the worker decodes at a time (a batch).
#[cfg(feature = "worker")]
const SLICE_BYTES: f64 = 256.0 * 1024.0;

type Shared = Rc<RefCell<Inner>>;

/// The bytes behind a file on show: in memory, or (a large file) the browser's handle to it.
#[derive(Clone)]
pub enum FileData {
    /// Read whole.
    Bytes(Vec<u8>),
    /// Read by the worker; read again when the settings change or a session is saved.
    Blob(web_sys::File),
}

/// A file the worker is reading. Dropping it stops the worker.
pub struct Load {
    worker: Worker,
    /// The page's end of the channel the worker's clusterer posts the batches and their sweeps
    /// on (straight to the page: the reader, the load's busiest thread, forwards nothing).
    lane: MessagePort,
    _on_message: Closure<dyn FnMut(MessageEvent)>,
    _on_error: Closure<dyn FnMut(web_sys::Event)>,
}

impl Drop for Load {
    fn drop(&mut self) {
        self.worker.set_onmessage(None);
        self.worker.set_onerror(None);
        self.lane.set_onmessage(None);
        self.lane.close();
        self.worker.terminate();
    }
}

/// What the page does when a load ends: `Ok` once the new session is on show, or the message.
pub type Done = Rc<dyn Fn(&Shared, Result<(), String>)>;

/// The progress panel's elements.
#[derive(Clone)]
struct Panel {
    panel: HtmlElement,
    bar: HtmlElement,
    label: HtmlElement,
}

impl Panel {
    fn find() -> Result<Panel, ShellError> {
        let doc = dom::document()?;
        let el = |id: &str| -> Result<HtmlElement, ShellError> {
            doc.get_element_by_id(id)
                .and_then(|e| e.dyn_into().ok())
                .ok_or_else(|| ShellError::new(format!("the page has no #{id}")))
        };
        Ok(Panel { panel: el("load-panel")?, bar: el("load-progress")?, label: el("load-label")? })
    }

    fn show(&self, name: &str, read: f64, size: f64) {
        let _ = self.bar.set_attribute(
            "value",
            &sonarmap_core::numfmt::floatfmt::shortest(if size > 0.0 { read / size } else { 1.0 }),
        );
        let mb = |b: f64| b / 1_048_576.0;
        self.label.set_text_content(Some(&format!(
            "Reading {name}: {} of {} MB",
            sonarmap_core::numfmt::floatfmt::fixed(mb(read), 1),
            sonarmap_core::numfmt::floatfmt::fixed(mb(size), 1)
        )));
        self.panel.set_hidden(false);
    }
}

/// Starts reading `file` in the worker with the page's decoder settings; `done` is called
/// when it is on show or has failed. A load already running is stopped first.
pub fn start(inner: &Shared, file: web_sys::File, done: Done) -> Result<(), ShellError> {
    let panel = Panel::find()?;
    let name = file.name();
    let size = file.size();
    let prefs = *inner.borrow().session.preferences();
    let (params, config) = (prefs.params, prefs.decoder);
    inner.borrow_mut().loading = None;
    let spare = inner.borrow_mut().spare.take();
    let worker = match spare {
        Some(w) => w,
        None => reader()
            .map_err(|e| ShellError::new(format!("could not start the file reader: {}", js::error_message(&e))))?,
    };

    let pending = Rc::new(RefCell::new(Some(Session::loading(&name, params))));
    let weak = Rc::downgrade(inner);
    let (w2, name2, file2, done2, panel2) = (worker.clone(), name.clone(), file.clone(), done.clone(), panel.clone());
    let mut acked = 0u32;
    // The progress panel is written at most ten times a second: written for every batch (a
    // hundred a second), its attribute and text took a fifth of the page's thread in a load.
    let mut shown_at = f64::NEG_INFINITY;
    let on_message = Closure::<dyn FnMut(MessageEvent)>::new(move |e: MessageEvent| {
        let Some(inner) = weak.upgrade() else { return };
        let data = e.data();
        let outcome = if let Some(message) = js::get(&data, "error").as_string() {
            Some(Err(format!("{name2}: {message}")))
        } else if let Ok(bytes) = js::get(&data, "batch").dyn_into::<Uint8Array>() {
            let clustered = js::get(&data, "clusters").dyn_into::<Uint8Array>().map(|c| c.to_vec()).unwrap_or_default();
            let absorbed = match pending.borrow_mut().as_mut() {
                Some(s) => s.absorb_encoded_ahead(&bytes.to_vec(), &clustered, size).map(|(_, read)| read),
                None => Ok(0),
            };
            match absorbed {
                Ok(read) => {
                    let now = js_sys::Date::now();
                    if now - shown_at >= 100.0 {
                        panel2.show(&name2, read as f64, size);
                        shown_at = now;
                    }
                    acked += 1;
                    let _ = w2.post_message(&js::object(&[("ack", acked.into())]));
                    None
                }
                Err(e) => Some(Err(format!("{name2}: {e}"))),
            }
        } else if js::get(&data, "end").is_truthy() {
            pending.borrow_mut().take().map(|mut s| {
                s.finish_loading().map_err(|e| e.to_string())?;
                let mut i = inner.borrow_mut();
                let (ahead, here) = s.clustered_ahead();
                i.load_report = [ahead as f64, here as f64, js::get(&data, "memory").as_f64().unwrap_or(0.0)];
                if i.rig.connected {
                    return Err("Disconnect the rig before opening a file.".into());
                }
                i.replace_source(s.into_source(), Some((name2.clone(), FileData::Blob(file2.clone()))))
            })
        } else {
            None
        };
        if let Some(result) = outcome {
            finish(&inner, &panel2);
            done2(&inner, result);
        }
    });
    let weak = Rc::downgrade(inner);
    let (panel3, name3) = (panel.clone(), name.clone());
    let on_error = Closure::<dyn FnMut(web_sys::Event)>::new(move |e: web_sys::Event| {
        let Some(inner) = weak.upgrade() else { return };
        let detail = js::get(&e, "message").as_string().unwrap_or_else(|| "the file reader stopped".into());
        finish(&inner, &panel3);
        done(&inner, Err(format!("{name3}: {detail}")));
    });
    let lane = MessageChannel::new()
        .map_err(|e| ShellError::new(format!("could not start the file reader: {}", js::error_message(&e))))?;
    // Errors and the reader's own messages come from the worker, the batches on the lane.
    worker.set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    lane.port2().set_onmessage(Some(on_message.as_ref().unchecked_ref()));
    worker.set_onerror(Some(on_error.as_ref().unchecked_ref()));
    let words = DecoderConfig { live: false, ..config }.to_words();
    let request = js::object(&[
        ("file", file.clone().into()),
        ("config", words.into()),
        ("params", params.to_words().into()),
        ("lane", lane.port1().into()),
    ]);
    worker
        .post_message_with_transfer(&request, &js_sys::Array::of1(&lane.port1()))
        .map_err(|e| ShellError::new(format!("could not hand the file over: {}", js::error_message(&e))))?;
    panel.show(&name, 0.0, size);
    inner.borrow_mut().loading =
        Some(Load { worker, lane: lane.port2(), _on_message: on_message, _on_error: on_error });
    Ok(())
}

/// A file reader (`www/worker.js` named `reader`): it loads its modules and starts its clusterer
/// at once, before it is given a file.
fn reader() -> Result<Worker, wasm_bindgen::JsValue> {
    let options = WorkerOptions::new();
    options.set_type(WorkerType::Module);
    options.set_name("reader");
    Worker::new_with_options("worker.js", &options)
}

/// Starts the next large file's reader now, while the file is being chosen (the file input is
/// pressed, or files are dragged over the page: the chooser or the drop takes a second or more).
/// From choosing a 100 MB file to its first batch took 0.23 s on the 2-core machine, most of it
/// the worker's start and its two modules' loading, which a spare reader has done by then
/// (0.13 s). Not at mount: the page's first visit would fetch both modules beside its own
/// (the service worker precaches them afterwards) and compile them while it draws its first map.
pub fn prewarm(inner: &Shared) {
    let mut i = inner.borrow_mut();
    if i.spare.is_none() {
        i.spare = reader().ok();
    }
}

/// Stops the load running, if any; returns whether there was one.
pub fn cancel(inner: &Shared) -> bool {
    let stopped = inner.borrow_mut().loading.take().is_some();
    if let Ok(panel) = Panel::find() {
        panel.panel.set_hidden(true);
    }
    stopped
}

/// Hides the panel and drops the load once the handler that ended it has returned (a closure
/// must not be freed while it runs).
fn finish(inner: &Shared, panel: &Panel) {
    panel.panel.set_hidden(true);
    let load = inner.borrow_mut().loading.take();
    wasm_bindgen_futures::spawn_local(async move { drop(load) });
}

/// Binds the Cancel button.
pub fn bind_cancel(inner: &Shared, root: &web_sys::Element, said: Done) -> Result<dom::Listener, ShellError> {
    let button: HtmlButtonElement = dom::find(root, "load-cancel")?;
    let inner = inner.clone();
    dom::Listener::new(&button.into(), "click", move |_| {
        if cancel(&inner) {
            said(&inner, Err("Loading cancelled; the map shows what it showed before.".into()));
        }
    })
}

/// Runs in the page's worker (`www/worker.js`): reads `file` slice by slice with the decoder
/// settings `config` (`key=value` words) and hands each batch's bytes to `post` with whether it
/// is the last, awaiting what it returns (the worker's wait for the page to keep up). The
/// batches go to the worker's clusterer ([`Ahead`]) and on to the page.
#[cfg(feature = "worker")]
#[wasm_bindgen(js_name = readInWorker)]
pub async fn read_in_worker(file: web_sys::Blob, config: String, post: js_sys::Function) -> Result<(), JsError> {
    let config = DecoderConfig::from_words(&config).map_err(|e| JsError::new(&e.to_string()))?;
    // Decoded straight into the wire form: no list of records to encode and drop.
    let mut loader = Loader::encoding(config);
    let mut slices = Slices::new(file)?;
    while let Some(slice) = slices.next().await? {
        loader.push(&slice).map_err(|e| JsError::new(&e.to_string()))?;
        send(&post, &loader.take_encoded(), false).await?;
    }
    loader.finish().map_err(|e| JsError::new(&e.to_string()))?;
    send(&post, &loader.take_encoded(), true).await
}

/// The worker's clusterer (a worker of its own, `www/worker.js`, beside the decoding one): the
/// sweeps each batch finishes, made and clustered ahead of the page ([`ClusterAhead`]).
#[cfg(feature = "worker")]
#[wasm_bindgen]
pub struct Ahead(ClusterAhead);

#[cfg(feature = "worker")]
#[wasm_bindgen]
impl Ahead {
    /// Clusters with `params`, the [`Params::to_words`] of the page's.
    #[wasm_bindgen(constructor)]
    pub fn new(params: &str) -> Result<Ahead, JsError> {
        let params = Params::from_words(params).map_err(|e| JsError::new(&e.to_string()))?;
        Ok(Ahead(ClusterAhead::new(params)))
    }

    /// Takes a batch's bytes and returns the sweeps it finished (all the rest when `last`), as
    /// the bytes of a `ClusteredSweeps`.
    pub fn absorb(&mut self, batch: &[u8], last: bool) -> Result<Vec<u8>, JsError> {
        self.0.absorb_encoded(batch).map_err(|e| JsError::new(&e.to_string()))?;
        if last {
            self.0.finish();
        }
        Ok(self.0.take().encode())
    }
}

/// A file read in large reads well ahead of the decoder and handed out a slice at a time.
///
/// Reading is the browser's work, off this thread, and it costs per read: a 100 MB file read
/// in 256 KB slices, one ahead, took the browser 0.55-0.9 s on the 2-core machine, in 4 MB
/// reads 0.15-0.2 s (`file.stream()` about the same, in 64 KB chunks). During a load both cores
/// are busy and the browser's reading thread waited its turn, so the decoder waited for the
/// next slice 0.8 s of a 3 s load; with 4 MB reads, three ahead, 0.1 s. The slices stay small
/// for the batches: the page takes each in one short task.
#[cfg(feature = "worker")]
pub(crate) struct Slices {
    file: web_sys::Blob,
    /// Where the next read starts.
    at: f64,
    /// The reads under way, in file order.
    reads: VecDeque<js_sys::Promise>,
    /// The read being handed out, and how far.
    current: Option<(Uint8Array, u32)>,
}

/// The size of one read of the file.
#[cfg(feature = "worker")]
const READ_BYTES: f64 = 4.0 * 1024.0 * 1024.0;
/// Reads under way at once (12 MB ahead of the decoder at most).
#[cfg(feature = "worker")]
const READS_AHEAD: usize = 3;

#[cfg(feature = "worker")]
impl Slices {
    /// Starts reading `file`.
    pub(crate) fn new(file: web_sys::Blob) -> Result<Slices, JsError> {
        let mut s = Slices { file, at: 0.0, reads: VecDeque::new(), current: None };
        s.read_ahead()?;
        Ok(s)
    }

    fn read_ahead(&mut self) -> Result<(), JsError> {
        while self.reads.len() < READS_AHEAD && self.at < self.file.size() {
            let end = (self.at + READ_BYTES).min(self.file.size());
            let part =
                self.file.slice_with_f64_and_f64(self.at, end).map_err(|e| JsError::new(&js::error_message(&e)))?;
            self.reads.push_back(part.array_buffer());
            self.at = end;
        }
        Ok(())
    }

    /// The next slice's bytes (at most [`SLICE_BYTES`]), or `None` at the end.
    pub(crate) async fn next(&mut self) -> Result<Option<Vec<u8>>, JsError> {
        if self.current.as_ref().map_or(true, |(read, from)| *from >= read.length()) {
            let Some(reading) = self.reads.pop_front() else { return Ok(None) };
            self.read_ahead()?;
            let buffer = js::resolve(reading.into())
                .await
                .map_err(|e| JsError::new(&format!("could not read the file: {}", js::error_message(&e))))?;
            self.current = Some((Uint8Array::new(&buffer), 0));
        }
        let Some((read, from)) = &mut self.current else { return Ok(None) };
        let to = from.saturating_add(SLICE_BYTES as u32).min(read.length());
        let slice = read.subarray(*from, to).to_vec();
        *from = to;
        Ok(Some(slice))
    }
}

/// Posts `batch`'s bytes, and whether it is the last, and waits as `post` asks.
#[cfg(feature = "worker")]
async fn send(post: &js_sys::Function, batch: &[u8], last: bool) -> Result<(), JsError> {
    let bytes = Uint8Array::from(batch);
    let waited = post
        .call2(&JsValue::NULL, &bytes, &JsValue::from_bool(last))
        .map_err(|e| JsError::new(&js::error_message(&e)))?;
    if waited.is_instance_of::<js_sys::Promise>() {
        js::resolve(waited).await.map_err(|e| JsError::new(&js::error_message(&e)))?;
    }
    Ok(())
}

#[cfg(all(test, feature = "worker"))]
mod tests {
    use super::*;
    use wasm_bindgen_test::*;

    wasm_bindgen_test_configure!(run_in_browser);

    fn blob(bytes: &[u8]) -> web_sys::Blob {
        let parts = js_sys::Array::of1(&Uint8Array::from(bytes));
        web_sys::Blob::new_with_u8_array_sequence(&parts).expect("a blob")
    }

    async fn all_slices(bytes: &[u8]) -> Vec<Vec<u8>> {
        let mut slices = Slices::new(blob(bytes)).expect("slices");
        let mut out = Vec::new();
        while let Some(s) = slices.next().await.expect("read") {
            out.push(s);
        }
        out
    }

    /// Every byte comes back once, in order, in slices no larger than a batch's, across
    /// reads of the file that do not end on a slice (and more reads than are ever in flight).
    #[wasm_bindgen_test]
    async fn slices_hand_out_the_whole_file_in_order() {
        let len = 4 * READ_BYTES as usize + 3 * SLICE_BYTES as usize + 12_345;
        let bytes: Vec<u8> = (0..len).map(|k| (k * 7 + k / 251) as u8).collect();
        let slices = all_slices(&bytes).await;
        assert!(slices.iter().all(|s| !s.is_empty() && s.len() <= SLICE_BYTES as usize));
        assert_eq!(slices.concat(), bytes);
        assert_eq!(slices.len(), 4 * (READ_BYTES / SLICE_BYTES) as usize + 4);
        assert!(all_slices(&[]).await.is_empty());
        assert_eq!(all_slices(b"12,3\n").await, vec![b"12,3\n".to_vec()]);
    }
}
