//! Opening files: chosen, dropped anywhere on the page, or switched between in the file list;
//! small ones read at once, large ones by the worker ([`crate::loading`]). Every file replaces
//! the source through [`crate::Inner::open_file`] or the worker's load, so the preferences stay.

use std::rc::Rc;

use wasm_bindgen::JsCast;
use wasm_bindgen_futures::spawn_local;
use web_sys::{Element, HtmlInputElement, HtmlSelectElement};

use super::view::{fill_select, refresh, say, View};
use super::Shared;
use crate::dom::{self, Listener};
use crate::error::ShellError;
use crate::js;
use crate::loading::{self, FileData};
use sonarmap_core::excerpt::excerpt;

/// The largest file the page opens. Every reading is kept in memory (a few times the log's
/// size), and the tab's wasm memory is at most 4 GB: past this a load would fail near its end,
/// minutes in, so it is refused at once instead.
pub const MAX_FILE_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// Why a file is refused before it is read, if it is.
fn refuse(name: &str, size: f64) -> Option<String> {
    (size > MAX_FILE_BYTES).then(|| {
        let name = excerpt(name);
        format!(
            "{name} is {} GB: the page opens logs of up to 1 GB (it keeps every reading in memory). \
             Split it into parts (e.g. `split -l 20000000 {name}`) and open them one at a time. \
             What is on show is unchanged.",
            sonarmap_core::numfmt::floatfmt::fixed(size / 1e9, 1)
        )
    })
}

/// Binds the file input, the file list, dropping files on the page and the load's Cancel.
pub(super) fn bind(root: &Element, inner: &Shared, view: &View, l: &mut Vec<Listener>) -> Result<(), ShellError> {
    let open_file: HtmlInputElement = dom::find(root, "open-file")?;
    let file_list: HtmlSelectElement = dom::find(root, "file-list")?;
    l.push(loading::bind_cancel(inner, root, loaded(view))?);
    {
        let (inner, view, input, list) = (inner.clone(), view.clone(), open_file.clone(), file_list.clone());
        l.push(Listener::new(&open_file, "change", move |_| {
            if let Some(files) = input.files() {
                read_files(&inner, &view, &list, files);
            }
        })?);
    }
    {
        let (inner, view, list) = (inner.clone(), view.clone(), file_list.clone());
        l.push(Listener::new(&file_list, "change", move |_| {
            let chosen = usize::try_from(list.selected_index()).ok();
            let file = chosen.and_then(|k| inner.borrow().rig.opened.get(k).cloned());
            if let Some((name, data)) = file {
                open_source(&inner, &view, &name, data);
            }
        })?);
    }
    // The reader of a large file starts while the file is being chosen or dragged in.
    {
        let inner = inner.clone();
        l.push(Listener::new(&open_file, "click", move |_| loading::prewarm(&inner))?);
    }
    // Files dropped anywhere on the page open like chosen ones.
    if let Ok(document) = dom::document() {
        let target: web_sys::EventTarget = document.into();
        l.push(Listener::new(&target, "dragover", |e| e.prevent_default())?);
        let warm = inner.clone();
        l.push(Listener::new(&target, "dragenter", move |e| {
            let transfer = e.dyn_ref::<web_sys::DragEvent>().and_then(|d| d.data_transfer());
            if transfer.is_some_and(|t| t.types().includes(&"Files".into(), 0)) {
                loading::prewarm(&warm);
            }
        })?);
        let (inner, view, list) = (inner.clone(), view.clone(), file_list.clone());
        l.push(Listener::new(&target, "drop", move |e| {
            e.prevent_default();
            let files = e.dyn_ref::<web_sys::DragEvent>().and_then(|d| d.data_transfer()).and_then(|t| t.files());
            if let Some(files) = files {
                read_files(&inner, &view, &list, files);
            }
        })?);
    }
    Ok(())
}

/// Reads every file of `files`, lists them (the choice of which to view) and opens the first.
/// Large files stay with the browser, to be read by the worker (see [`loading`]).
fn read_files(inner: &Shared, view: &View, list: &HtmlSelectElement, files: web_sys::FileList) {
    let files: Vec<web_sys::File> = (0..files.length()).filter_map(|k| files.get(k)).collect();
    if files.is_empty() {
        return;
    }
    let (inner, view, list) = (inner.clone(), view.clone(), list.clone());
    spawn_local(async move {
        let mut read = Vec::new();
        for file in files {
            let (name, size) = (file.name(), file.size());
            if let Some(why) = refuse(&name, size) {
                say(&view, Some(&why));
                continue;
            }
            if size >= loading::LARGE_FILE_BYTES && !is_session_file(&file).await {
                read.push((name, size, FileData::Blob(file)));
                continue;
            }
            match js::resolve(file.array_buffer().into()).await {
                Ok(buf) => read.push((name, size, FileData::Bytes(js_sys::Uint8Array::new(&buf).to_vec()))),
                Err(e) => {
                    let why = excerpt(&js::error_message(&e));
                    say(&view, Some(&format!("Could not read {}: {why}", excerpt(&name))));
                }
            }
        }
        // A file's size is a whole number of bytes, below 1 GB here: as an integer it prints as
        // the float did, without the float's formatting code.
        let names: Vec<(String, String)> = read
            .iter()
            .enumerate()
            .map(|(k, (n, size, _))| (k.to_string(), format!("{n} ({} bytes)", *size as u64)))
            .collect();
        let read: Vec<(String, FileData)> = read.into_iter().map(|(n, _, d)| (n, d)).collect();
        let Some(first) = read.first().cloned() else { return };
        inner.borrow_mut().rig.opened = read;
        let _ = fill_select(&list, names.into_iter());
        list.set_hidden(inner.borrow().rig.opened.len() < 2);
        open_source(&inner, &view, &first.0, first.1);
    });
}

/// True when a file starts like a saved session (read whole: it is JSON, not a log).
async fn is_session_file(file: &web_sys::File) -> bool {
    let Ok(head) = file.slice_with_f64_and_f64(0.0, 256.0) else { return false };
    match js::resolve(head.array_buffer().into()).await {
        Ok(buf) => sonarmap_state::session_file::is_session_file(&js_sys::Uint8Array::new(&buf).to_vec()),
        Err(_) => false,
    }
}

/// Opens a file: at once from its bytes, or (a large one) through the worker.
pub(super) fn open_source(inner: &Shared, view: &View, name: &str, data: FileData) {
    loading::cancel(inner);
    match data {
        FileData::Bytes(bytes) => open_bytes(inner, view, name, bytes),
        FileData::Blob(file) => {
            if inner.borrow().rig.connected {
                say(view, Some("Disconnect the rig before opening a file."));
                return;
            }
            if let Err(e) = loading::start(inner, file, loaded(view)) {
                say(view, Some(&e.to_string()));
            }
        }
    }
}

/// What the page does when a worker's load ends (or is cancelled).
fn loaded(view: &View) -> loading::Done {
    let view = view.clone();
    Rc::new(move |inner: &Shared, result: Result<(), String>| {
        let drawn = result.and_then(|()| inner.borrow_mut().redraw().map_err(|e| e.to_string()));
        say(&view, drawn.err().as_deref());
        refresh(inner, &view);
    })
}

/// Opens a file's bytes (a log, a recording, a saved session) with the preferred decoder
/// settings.
pub(super) fn open_bytes(inner: &Shared, view: &View, name: &str, bytes: Vec<u8>) {
    let result = {
        let mut i = inner.borrow_mut();
        i.open_file(name, bytes).and_then(|_| i.redraw().map_err(|e| e.to_string()))
    };
    say(view, result.err().as_deref());
    refresh(inner, view);
}
