//! The Rig panel: connecting over Web Serial, the live read loop, commands to the firmware,
//! the recording (download, IndexedDB, restore), uploads and decoder settings.
//!
//! The rules live in the core ([`sonarmap_state::session::Session`]); this file binds buttons to them
//! and runs the asynchronous parts. No `RefCell` borrow is ever held across an `await`.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::{Rc, Weak};

use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_futures::spawn_local;
use web_sys::{Element, HtmlButtonElement, HtmlElement, HtmlInputElement, HtmlSelectElement, IdbDatabase};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::js;
use super::loading::{self, Source};
use super::serial::{self, Ended};
use super::storage;
use super::Inner;
use sonarmap_core::decode::{escape_bytes, unescape_bytes, DecoderConfig, Dialect, Units};
use sonarmap_core::recording::Recording;
use sonarmap_render::Persistence;
use sonarmap_state::session::Session;

/// How long without a byte before the page says so, ms.
const QUIET_MS: f64 = 5000.0;
/// How often stored recording batches are written, ms.
const STORE_EVERY_MS: i32 = 500;
/// Bad records listed when the count is clicked.
const LISTED_BAD: usize = 20;
/// The largest file the page opens. Every reading is kept in memory (a few times the log's
/// size), and the tab's wasm memory is at most 4 GB: past this a load would fail near its end,
/// minutes in, so it is refused at once instead.
pub const MAX_FILE_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// Why a file is refused before it is read, if it is.
fn refuse(name: &str, size: f64) -> Option<String> {
    (size > MAX_FILE_BYTES).then(|| {
        format!(
            "{name} is {:.1} GB: the page opens logs of up to 1 GB (it keeps every reading in memory). \
             Split it into parts (e.g. `split -l 20000000 {name}`) and open them one at a time. \
             What is on show is unchanged.",
            size / 1e9
        )
    })
}

/// The rig's connection state.
#[derive(Default)]
pub struct Rig {
    port: Option<JsValue>,
    reader: Option<JsValue>,
    pub connected: bool,
    closing: bool,
    pub baud: u32,
    t0: f64,
    label: String,
    state_text: &'static str,
    host_byte: Option<Vec<u8>>,
    outbox: VecDeque<Vec<u8>>,
    writing: bool,
    db: Option<IdbDatabase>,
    pending: String,
    batch: u32,
    storing: bool,
    quiet_said: bool,
    /// Decoder settings chosen in the page, for the next connection or file.
    pub config: DecoderConfig,
    /// The bytes of the file on show, to decode again when the settings change.
    file: Option<(String, Source)>,
    /// The Sweeps choice the user made, if any (else: last 3 live, all for files).
    persistence: Option<Persistence>,
    /// A connection is being opened (guards double clicks).
    connecting: bool,
    /// The files opened together (the file list switches between them).
    opened: Vec<(String, Source)>,
}

/// The Sweeps select's value for a persistence.
pub(crate) fn persistence_name(p: Persistence) -> &'static str {
    match p {
        Persistence::Current => "current",
        Persistence::Last(10) => "last10",
        Persistence::Last(_) => "last3",
        Persistence::All => "all",
    }
}

impl Rig {
    /// The Sweeps choice the user made, if any.
    pub fn chosen_persistence(&self) -> Option<Persistence> {
        self.persistence
    }

    /// Remembers the file on show (decoded again when the settings change).
    pub fn set_file(&mut self, name: &str, source: Source) {
        self.file = Some((name.to_string(), source));
    }

    /// The file on show, if the session came from one.
    pub fn file(&self) -> Option<&(String, Source)> {
        self.file.as_ref()
    }

    /// When the current stream began (page time, ms).
    pub fn t0_ms(&self) -> f64 {
        self.t0
    }
}

/// The panel's elements.
#[derive(Clone)]
struct View {
    connect: HtmlButtonElement,
    reconnect: HtmlButtonElement,
    disconnect: HtmlButtonElement,
    download: HtmlButtonElement,
    baud: HtmlSelectElement,
    all_ports: HtmlInputElement,
    status: HtmlElement,
    message: HtmlElement,
    bad: HtmlButtonElement,
    bad_list: HtmlElement,
    host_paced: HtmlInputElement,
    host_byte: HtmlInputElement,
    restore: HtmlElement,
    restore_text: HtmlElement,
}

/// Keeps the panel's listeners and timers alive.
pub struct RigWiring {
    _listeners: Vec<Listener>,
    _tick: Closure<dyn FnMut()>,
    tick_id: i32,
    _store: Closure<dyn FnMut()>,
    store_id: i32,
}

impl Drop for RigWiring {
    fn drop(&mut self) {
        if let Some(w) = web_sys::window() {
            w.clear_interval_with_handle(self.tick_id);
            w.clear_interval_with_handle(self.store_id);
        }
    }
}

type Shared = Rc<RefCell<Inner>>;

fn say(view: &View, message: Option<&str>) {
    match message {
        Some(m) => {
            view.message.set_text_content(Some(m));
            view.message.set_hidden(false);
        }
        None => {
            view.message.set_text_content(None);
            view.message.set_hidden(true);
        }
    }
}

fn local_storage() -> Option<web_sys::Storage> {
    web_sys::window()?.local_storage().ok().flatten()
}

impl RigWiring {
    /// Binds the Rig panel under `root`.
    pub fn bind(root: &Element, inner: &Shared) -> Result<RigWiring, ShellError> {
        let view = View {
            connect: dom::find(root, "connect")?,
            reconnect: dom::find(root, "reconnect")?,
            disconnect: dom::find(root, "disconnect")?,
            download: dom::find(root, "download-recording")?,
            baud: dom::find(root, "baud")?,
            all_ports: dom::find(root, "all-ports")?,
            status: dom::find(root, "rig-status")?,
            message: dom::find(root, "rig-message")?,
            bad: dom::find(root, "bad-count")?,
            bad_list: dom::find(root, "bad-records")?,
            host_paced: dom::find(root, "host-paced")?,
            host_byte: dom::find(root, "host-byte")?,
            restore: dom::find(root, "restore")?,
            restore_text: dom::find(root, "restore-text")?,
        };
        let persistence: HtmlSelectElement = dom::find(root, "persistence")?;
        let dialect: HtmlSelectElement = dom::find(root, "dialect")?;
        let units: HtmlSelectElement = dom::find(root, "units")?;
        let open_file: HtmlInputElement = dom::find(root, "open-file")?;

        // The choices come from the core, so the page and the CLI offer the same names.
        fill_select(
            &dialect,
            Dialect::ALL.iter().map(|d| (d.name().to_string(), format!("{} — {}", d.name(), d.example()))),
        )?;
        fill_select(&units, Units::ALL.iter().map(|u| (u.name().to_string(), u.name().to_string())))?;
        fill_select(&view.baud, serial::BAUD_RATES.iter().map(|b| (b.to_string(), b.to_string())))?;
        // Show the settings in force, not what the browser restored into the form.
        {
            let c = inner.borrow().rig.config;
            dialect.set_value(c.dialect.name());
            units.set_value(c.units.name());
            view.host_paced.set_checked(false);
            let values = [
                ("dec-no-echo", c.no_echo.sentinel.map(|v| v.to_string()).unwrap_or_default()),
                ("dec-max-range", c.no_echo.max_range_cm.to_string()),
                ("dec-angle-offset", c.angle.offset_deg.to_string()),
                ("dec-angle-direction", if c.angle.direction < 0.0 { "cw".into() } else { "ccw".into() }),
                ("dec-sweep-start", c.sweep_layout.start_deg.to_string()),
                ("dec-sweep-step", c.sweep_layout.step_deg.to_string()),
            ];
            for (id, v) in values {
                if let Some(el) = dom::find_optional::<HtmlElement>(root, id) {
                    let _ = js_sys::Reflect::set(&el, &"value".into(), &v.into());
                }
            }
        }

        // The remembered baud rate, or the firmware's.
        let baud = local_storage()
            .and_then(|s| s.get_item("sonarmap.baud").ok().flatten())
            .and_then(|b| b.parse::<u32>().ok())
            .filter(|b| serial::BAUD_RATES.contains(b))
            .unwrap_or(115_200);
        view.baud.set_value(&baud.to_string());
        inner.borrow_mut().rig.baud = baud;
        persistence.set_value(persistence_name(inner.borrow().session.layers().persistence));
        view.disconnect.set_disabled(true);
        view.reconnect.set_hidden(true);
        view.bad.set_hidden(true);
        view.bad_list.set_hidden(true);
        view.restore.set_hidden(true);
        refresh(inner, &view);
        if serial::serial().is_none() {
            say(&view, Some(&serial::SerialError::Unsupported.to_string()));
        }

        let mut l = Vec::new();
        let on = |target: &web_sys::EventTarget, kind: &'static str, f: Box<dyn Fn()>| {
            Listener::new(target, kind, move |_| f())
        };

        l.push(on(&view.connect, "click", {
            let (inner, view) = (inner.clone(), view.clone());
            Box::new(move || {
                let (inner, view) = (inner.clone(), view.clone());
                let show_all = view.all_ports.checked();
                spawn_local(async move {
                    say(&view, None);
                    match serial::request_port(show_all).await {
                        Ok(port) => open_and_read(inner, view, port).await,
                        Err(e) => say(&view, Some(&e.to_string())),
                    }
                });
            })
        })?);
        l.push(on(&view.reconnect, "click", {
            let (inner, view) = (inner.clone(), view.clone());
            Box::new(move || {
                let port = inner.borrow().rig.port.clone();
                if let Some(port) = port {
                    spawn_local(open_and_read(inner.clone(), view.clone(), port));
                }
            })
        })?);
        l.push(on(&view.disconnect, "click", {
            let (inner, view) = (inner.clone(), view.clone());
            Box::new(move || {
                let reader = {
                    let mut i = inner.borrow_mut();
                    i.rig.closing = true;
                    // Nothing more is sent: a write in flight would keep the port from closing.
                    i.rig.outbox.clear();
                    i.rig.reader.clone()
                };
                match reader {
                    Some(r) => {
                        spawn_local(async move {
                            let _ = js::call_async(&r, "cancel", &[]).await;
                        });
                    }
                    None => refresh(&inner, &view),
                }
            })
        })?);
        l.push(on(&view.baud, "change", {
            let (inner, select) = (inner.clone(), view.baud.clone());
            Box::new(move || {
                if let Ok(b) = select.value().parse::<u32>() {
                    inner.borrow_mut().rig.baud = b;
                    if let Some(s) = local_storage() {
                        let _ = s.set_item("sonarmap.baud", &b.to_string());
                    }
                }
            })
        })?);
        l.push(on(&view.download, "click", {
            let inner = inner.clone();
            Box::new(move || {
                let text = inner.borrow().session.recording().map(Recording::to_text);
                if let Some(text) = text {
                    let name = format!("sonarmap-recording-{}.txt", storage::iso_now().replace([':', '.'], "-"));
                    let _ = super::exports::offer_text(&name, &text, "text/plain");
                }
            })
        })?);
        for (id, command) in [("cmd-pause", "pause"), ("cmd-resume", "resume"), ("cmd-hello", "hello")] {
            let button: HtmlButtonElement = dom::find(root, id)?;
            let (inner, view) = (inner.clone(), view.clone());
            l.push(on(&button, "click", Box::new(move || send(&inner, &view, format!("{command}\n").into_bytes())))?);
        }
        for (id, input_id, command, lo, hi) in
            [("cmd-step-send", "cmd-step", "step", 1, 30), ("cmd-settle-send", "cmd-settle", "settle", 5, 1000)]
        {
            let button: HtmlButtonElement = dom::find(root, id)?;
            let input: HtmlInputElement = dom::find(root, input_id)?;
            let (inner, view) = (inner.clone(), view.clone());
            l.push(on(
                &button,
                "click",
                Box::new(move || {
                    let v = input.value_as_number();
                    if v.is_finite() && v.fract() == 0.0 && (lo as f64..=hi as f64).contains(&v) {
                        send(&inner, &view, format!("{command} {v}\n").into_bytes());
                    } else {
                        say(&view, Some(&format!("{command}: enter a whole number from {lo} to {hi}")));
                    }
                }),
            )?);
        }
        for target in [view.host_paced.clone(), view.host_byte.clone()] {
            let (inner, view) = (inner.clone(), view.clone());
            l.push(on(
                &target,
                "change",
                Box::new(move || {
                    let byte = view.host_paced.checked().then(|| unescape_bytes(&view.host_byte.value())).flatten();
                    if view.host_paced.checked() && byte.as_ref().map_or(true, |b| b.is_empty()) {
                        say(&view, Some("Host-paced: enter the byte(s) to send after each record, e.g. P or \\n"));
                    }
                    let byte = byte.filter(|b| !b.is_empty());
                    inner.borrow_mut().rig.host_byte = byte.clone();
                    // Ask for the first record: a host-paced rig sends nothing until asked.
                    if let Some(b) = byte {
                        if inner.borrow().rig.connected {
                            queue_write(&inner, b);
                        }
                    }
                }),
            )?);
        }
        l.push(on(&persistence, "change", {
            let (inner, select) = (inner.clone(), persistence.clone());
            Box::new(move || {
                let p = match select.value().as_str() {
                    "current" => Persistence::Current,
                    "last10" => Persistence::Last(10),
                    "all" => Persistence::All,
                    _ => Persistence::Last(3),
                };
                inner.borrow_mut().rig.persistence = Some(p);
                inner.borrow_mut().session.set_persistence(p);
                let _ = inner.borrow_mut().redraw();
            })
        })?);
        for select in [dialect.clone(), units.clone()] {
            let (inner, view, dialect, units) = (inner.clone(), view.clone(), dialect.clone(), units.clone());
            l.push(on(
                &select,
                "change",
                Box::new(move || {
                    let (Ok(d), Ok(u)) = (Dialect::parse(&dialect.value()), Units::parse(&units.value())) else {
                        return;
                    };
                    let file = {
                        let mut i = inner.borrow_mut();
                        i.rig.config.dialect = d;
                        i.rig.config.units = u;
                        i.rig.file.clone()
                    };
                    // A file on show is decoded again at once; a rig uses the settings when it connects.
                    if let Some((name, source)) = file {
                        open_source(&inner, &view, &name, source);
                    }
                }),
            )?);
        }
        for id in [
            "dec-no-echo",
            "dec-max-range",
            "dec-angle-offset",
            "dec-angle-direction",
            "dec-sweep-start",
            "dec-sweep-step",
        ] {
            let el: HtmlElement = dom::find(root, id)?;
            let key = el.get_attribute("data-key").unwrap_or_default();
            let (inner, view, target) = (inner.clone(), view.clone(), el.clone());
            l.push(on(
                &el,
                "change",
                Box::new(move || {
                    let value = crate::js::get(&target, "value").as_string().unwrap_or_default();
                    let result = {
                        let mut i = inner.borrow_mut();
                        if key == "no-echo" && value.trim().is_empty() {
                            i.rig.config.no_echo.sentinel = None;
                            Ok(())
                        } else {
                            i.rig.config.apply(&key, &value)
                        }
                    };
                    match result {
                        Ok(()) => {
                            say(&view, None);
                            let file = inner.borrow().rig.file.clone();
                            if let Some((name, source)) = file {
                                open_source(&inner, &view, &name, source);
                            }
                        }
                        Err(e) => say(&view, Some(&e.to_string())),
                    }
                }),
            )?);
        }
        l.push(loading::bind_cancel(inner, root, loaded(&view))?);
        let file_list: HtmlSelectElement = dom::find(root, "file-list")?;
        l.push(on(&open_file, "change", {
            let (inner, view, input, list) = (inner.clone(), view.clone(), open_file.clone(), file_list.clone());
            Box::new(move || {
                if let Some(files) = input.files() {
                    read_files(&inner, &view, &list, files);
                }
            })
        })?);
        l.push(on(&file_list, "change", {
            let (inner, view, list) = (inner.clone(), view.clone(), file_list.clone());
            Box::new(move || {
                let chosen = list.selected_index();
                let file = usize::try_from(chosen).ok().and_then(|k| inner.borrow().rig.opened.get(k).cloned());
                if let Some((name, source)) = file {
                    open_source(&inner, &view, &name, source);
                }
            })
        })?);
        // Files dropped anywhere on the page open like chosen ones.
        if let Ok(document) = dom::document() {
            let target: web_sys::EventTarget = document.into();
            l.push(Listener::new(&target, "dragover", |e| e.prevent_default())?);
            let (inner, view, list) = (inner.clone(), view.clone(), file_list.clone());
            l.push(Listener::new(&target, "drop", move |e| {
                e.prevent_default();
                let files = e.dyn_ref::<web_sys::DragEvent>().and_then(|d| d.data_transfer()).and_then(|t| t.files());
                if let Some(files) = files {
                    read_files(&inner, &view, &list, files);
                }
            })?);
        }
        l.push(on(&view.bad, "click", {
            let (inner, view) = (inner.clone(), view.clone());
            Box::new(move || {
                if !view.bad_list.hidden() {
                    view.bad_list.set_hidden(true);
                    return;
                }
                let text: String = {
                    let i = inner.borrow();
                    let line =
                        |b: &sonarmap_core::decode::BadLine| format!("#{} {}: {}\n", b.line, b.reason, b.escaped());
                    if i.session.is_rig() {
                        // A live rig: the latest bad records, raw.
                        let bad = &i.session.log().recent_bad;
                        bad.iter().skip(bad.len().saturating_sub(LISTED_BAD)).map(line).collect()
                    } else {
                        // A file: the first bad lines with their numbers (up to the log's 100).
                        let bad = i.session.bad_lines();
                        let more = i.session.log().stats.bad as usize - bad.len();
                        let mut text: String = bad.iter().map(line).collect();
                        if more > 0 {
                            text.push_str(&format!("… and {more} more\n"));
                        }
                        text
                    }
                };
                view.bad_list.set_text_content(Some(&text));
                view.bad_list.set_hidden(false);
            })
        })?);
        let restore_button: HtmlButtonElement = dom::find(root, "restore-button")?;
        let discard_button: HtmlButtonElement = dom::find(root, "restore-discard")?;
        l.push(on(&restore_button, "click", {
            let (inner, view) = (inner.clone(), view.clone());
            Box::new(move || {
                let (inner, view) = (inner.clone(), view.clone());
                spawn_local(async move {
                    let db = inner.borrow().rig.db.clone();
                    let Some(db) = db else { return };
                    if let Ok(Some((started, text, _))) = storage::load(&db).await {
                        open_bytes(&inner, &view, &format!("restored recording from {started}"), text.into_bytes());
                    }
                    view.restore.set_hidden(true);
                });
            })
        })?);
        l.push(on(&discard_button, "click", {
            let (inner, view) = (inner.clone(), view.clone());
            Box::new(move || {
                view.restore.set_hidden(true);
                let db = inner.borrow().rig.db.clone();
                if let Some(db) = db {
                    spawn_local(async move {
                        let _ = storage::clear(&db).await;
                    });
                }
            })
        })?);
        if let Some(s) = serial::serial() {
            let target: web_sys::EventTarget = s.unchecked_into();
            let (inner2, view2) = (inner.clone(), view.clone());
            l.push(Listener::new(&target, "connect", move |_| {
                if !inner2.borrow().rig.connected && inner2.borrow().rig.port.is_some() {
                    say(&view2, Some("The rig is plugged in again: press Reconnect."));
                }
            })?);
        }

        // Once a second: the status line, and a word when the rig falls quiet or looks garbled.
        let tick = {
            let weak: Weak<RefCell<Inner>> = Rc::downgrade(inner);
            let view = view.clone();
            Closure::<dyn FnMut()>::new(move || {
                if let Some(inner) = weak.upgrade() {
                    watch(&inner, &view);
                    refresh(&inner, &view);
                }
            })
        };
        let window = web_sys::window().ok_or(ShellError::new("no window"))?;
        let tick_id = window
            .set_interval_with_callback_and_timeout_and_arguments_0(tick.as_ref().unchecked_ref(), 1000)
            .map_err(|_| ShellError::new("could not start the status timer"))?;
        let store_tick = {
            let weak: Weak<RefCell<Inner>> = Rc::downgrade(inner);
            let view = view.clone();
            Closure::<dyn FnMut()>::new(move || {
                if let Some(inner) = weak.upgrade() {
                    flush_store(&inner, &view);
                }
            })
        };
        // Leaving the page (reload, close): what is queued is written now.
        l.push(Listener::new(window.as_ref(), "pagehide", {
            let (weak, view) = (Rc::downgrade(inner), view.clone());
            move |_| {
                if let Some(inner) = weak.upgrade() {
                    flush_store(&inner, &view);
                }
            }
        })?);
        let store_id = window
            .set_interval_with_callback_and_timeout_and_arguments_0(store_tick.as_ref().unchecked_ref(), STORE_EVERY_MS)
            .map_err(|_| ShellError::new("could not start the storage timer"))?;

        // Storage, a recording left behind, and a port granted before.
        {
            let (inner, view) = (inner.clone(), view.clone());
            spawn_local(async move {
                if let Ok(db) = storage::open().await {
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
                }
                if let Some(port) = serial::granted_ports().await.into_iter().next() {
                    let mut i = inner.borrow_mut();
                    if i.rig.port.is_none() {
                        i.rig.label = serial::port_label(&port);
                        i.rig.port = Some(port);
                    }
                    drop(i);
                    refresh(&inner, &view);
                }
            });
        }

        Ok(RigWiring { _listeners: l, _tick: tick, tick_id, _store: store_tick, store_id })
    }
}

/// Replaces a select's options with `(value, label)` pairs.
fn fill_select(select: &HtmlSelectElement, options: impl Iterator<Item = (String, String)>) -> Result<(), ShellError> {
    let document = dom::document()?;
    dom::clear(select);
    for (value, label) in options {
        let o = document.create_element("option").map_err(|_| ShellError::new("could not make an option"))?;
        o.set_attribute("value", &value).map_err(|_| ShellError::new("could not set an option"))?;
        o.set_text_content(Some(&label));
        select.append_child(&o).map_err(|_| ShellError::new("could not add an option"))?;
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
                read.push((name, size, Source::Blob(file)));
                continue;
            }
            match js::resolve(file.array_buffer().into()).await {
                Ok(buf) => read.push((name, size, Source::Bytes(js_sys::Uint8Array::new(&buf).to_vec()))),
                Err(e) => say(&view, Some(&format!("Could not read {name}: {}", js::error_message(&e)))),
            }
        }
        let names: Vec<(String, String)> =
            read.iter().enumerate().map(|(k, (n, size, _))| (k.to_string(), format!("{n} ({size} bytes)"))).collect();
        let read: Vec<(String, Source)> = read.into_iter().map(|(n, _, s)| (n, s)).collect();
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
fn open_source(inner: &Shared, view: &View, name: &str, source: Source) {
    loading::cancel(inner);
    match source {
        Source::Bytes(bytes) => open_bytes(inner, view, name, bytes),
        Source::Blob(file) => {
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

/// Opens a file's bytes (or a recording) with the page's decoder settings.
fn open_bytes(inner: &Shared, view: &View, name: &str, bytes: Vec<u8>) {
    let result = {
        let mut i = inner.borrow_mut();
        i.open_file(name, bytes).and_then(|_| i.redraw().map_err(|e| e.to_string()))
    };
    say(view, result.err().as_deref());
    refresh(inner, view);
}

/// Opens `port`, starts (or resumes) the live session and reads until closed or unplugged.
async fn open_and_read(inner: Shared, view: View, port: JsValue) {
    let baud = inner.borrow().rig.baud;
    {
        let mut i = inner.borrow_mut();
        if i.rig.connected || i.rig.connecting {
            return;
        }
        i.rig.connecting = true;
    }
    let opened = serial::open(&port, baud).await;
    inner.borrow_mut().rig.connecting = false;
    if let Err(e) = opened {
        say(&view, Some(&e.to_string()));
        return;
    }
    let label = serial::port_label(&port);
    let t0 = js::now_ms();
    let header = {
        let mut i = inner.borrow_mut();
        // The same rig, with the same decoder settings: its session goes on (the recording
        // gets a restart line). Another port, or changed settings: a new session.
        let same_settings = i
            .session
            .recording()
            .is_some_and(|r| DecoderConfig { live: true, ..i.rig.config } == DecoderConfig { live: true, ..r.config });
        let resuming = i.session.is_rig() && same_settings && i.rig.port.as_ref().is_some_and(|p| p == &port);
        if resuming {
            let t = round_ms(t0 - i.rig.t0);
            i.session.resume_live(t);
            if i.rig.db.is_some() {
                i.rig.pending.push_str(&Recording::restart_line(t));
            }
            None
        } else {
            let source = format!("rig: {label}, {baud} baud");
            let params = i.session.params();
            let mut s = Session::live(&source, i.rig.config, params);
            s.set_persistence(i.rig.persistence.unwrap_or(Persistence::Last(3)));
            s.set_layers(i.session.layers().particles, i.session.layers().lines);
            i.session = s;
            i.sim = None;
            i.rig.t0 = t0;
            i.rig.pending.clear();
            i.rig.batch = 0;
            i.rig.file = None;
            i.session.recording().map(|r| r.header_text())
        }
    };
    {
        let mut i = inner.borrow_mut();
        i.rig.port = Some(port.clone());
        i.rig.label = label;
        i.rig.connected = true;
        i.rig.closing = false;
        i.rig.quiet_said = false;
        i.rig.state_text = "connected";
        let _ = i.redraw();
    }
    if let Some(header) = header {
        let db = inner.borrow().rig.db.clone();
        if let Some(db) = db {
            view.restore.set_hidden(true);
            if let Err(e) = storage::start(&db, &header, &storage::iso_now()).await {
                say(&view, Some(&storage::describe(&e)));
                inner.borrow_mut().rig.db = None;
            }
        }
    }
    say(&view, None);
    refresh(&inner, &view);
    let ask = inner.borrow().rig.host_byte.clone();
    if let Some(b) = ask {
        queue_write(&inner, b);
    }

    let ended = {
        let (i1, i2, i3) = (inner.clone(), inner.clone(), inner.clone());
        let (v2, v3) = (view.clone(), view.clone());
        serial::read_loop(
            &port,
            move |reader| i1.borrow_mut().rig.reader = reader,
            move |bytes| {
                on_bytes(&i2, &bytes);
                // Stored at once (one write in flight; what comes meanwhile goes in the next),
                // so a reload or a crash mid-recording loses nothing that reached the page.
                flush_store(&i2, &v3);
            },
            move |glitch| {
                say(&v2, Some(&format!("The port reported {glitch}: some bytes were lost; reading goes on.")))
            },
            move || i3.borrow().rig.closing,
        )
        .await
    };
    {
        let mut i = inner.borrow_mut();
        i.rig.reader = None;
        i.rig.connected = false;
        i.session.end_live();
        i.rig.state_text = match ended {
            Ended::Closed => "disconnected",
            Ended::Lost(_) => "unplugged",
        };
        let _ = i.redraw();
    }
    flush_store(&inner, &view);
    match ended {
        Ended::Closed => say(&view, None),
        Ended::Lost(why) => say(
            &view,
            Some(&format!(
                "The rig was disconnected ({why}). Everything received is kept. Plug it back in and press Reconnect."
            )),
        ),
    }
    refresh(&inner, &view);
}

/// Milliseconds rounded to the recording's precision (3 decimals).
fn round_ms(t: f64) -> f64 {
    (t * 1000.0).round() / 1000.0
}

/// A chunk from the rig: into the session (and so the recording and the map), the store queue,
/// and — host-paced — one request byte back per record.
fn on_bytes(inner: &Shared, bytes: &[u8]) {
    let (added, reply) = {
        let mut i = inner.borrow_mut();
        // Times as the recording writes them (µs precision), so live and replay agree exactly.
        let t = round_ms(js::now_ms() - i.rig.t0);
        let records_before = i.session.log().stats.lines;
        i.session.push_bytes(bytes, t);
        // Host-paced rigs are asked again after every framed record, whatever it was.
        let added = (i.session.log().stats.lines - records_before) as usize;
        if i.rig.db.is_some() {
            let line = Recording::chunk_line(t, bytes);
            i.rig.pending.push_str(&line);
        }
        i.rig.quiet_said = false;
        (added, i.rig.host_byte.clone())
    };
    Inner::request_redraw(inner);
    if let Some(b) = reply {
        let out: Vec<u8> = (0..added).flat_map(|_| b.iter().copied()).collect();
        if !out.is_empty() {
            queue_write(inner, out);
        }
    }
}

/// Sends a command to the firmware.
fn send(inner: &Shared, view: &View, bytes: Vec<u8>) {
    if !inner.borrow().rig.connected {
        say(view, Some("Connect a rig first: commands go to the firmware over the serial port."));
        return;
    }
    queue_write(inner, bytes);
}

/// Writes are queued: a port's writable can have one writer at a time.
fn queue_write(inner: &Shared, bytes: Vec<u8>) {
    let start = {
        let mut i = inner.borrow_mut();
        i.rig.outbox.push_back(bytes);
        !std::mem::replace(&mut i.rig.writing, true)
    };
    if !start {
        return;
    }
    let inner = inner.clone();
    spawn_local(async move {
        loop {
            let next = {
                let mut i = inner.borrow_mut();
                match (i.rig.outbox.pop_front(), i.rig.port.clone()) {
                    (Some(b), Some(p)) if i.rig.connected => Some((b, p)),
                    _ => {
                        i.rig.outbox.clear();
                        i.rig.writing = false;
                        None
                    }
                }
            };
            let Some((bytes, port)) = next else { break };
            if let Err(e) = serial::write(&port, &bytes).await {
                web_sys::console::warn_1(&format!("sonarmap: could not send {}: {e}", escape_bytes(&bytes)).into());
            }
        }
    });
}

/// Writes the queued recording lines to IndexedDB.
fn flush_store(inner: &Shared, view: &View) {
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
            flush_store(&inner, &view);
        }
    });
}

/// Warns when a connected rig has been quiet for a while or sends garbled bytes.
fn watch(inner: &Shared, view: &View) {
    let (quiet, hint, said) = {
        let i = inner.borrow();
        if !i.rig.connected {
            return;
        }
        let now = js::now_ms() - i.rig.t0;
        (i.session.quiet_for_ms(now), i.session.baud_hint(i.rig.baud), i.rig.quiet_said)
    };
    // A host-paced rig that went quiet may have missed a request: ask again.
    let ask = inner.borrow().rig.host_byte.clone().filter(|_| quiet.is_some_and(|q| q >= 1000.0));
    if let Some(b) = ask {
        queue_write(inner, b);
    }
    if let Some(h) = hint {
        say(view, Some(&h));
    } else if quiet.is_some_and(|q| q >= QUIET_MS) && !said {
        inner.borrow_mut().rig.quiet_said = true;
        say(
            view,
            Some(
                "No data for 5 s. Is the rig powered and running its sketch, at the baud rate chosen here? \
                 (An Uno restarts when the port opens and is silent for about 2 s.)",
            ),
        );
    }
}

/// The status line, the bad-record count and which buttons can be pressed.
fn refresh(inner: &Shared, view: &View) {
    let i = inner.borrow();
    let r = &i.rig;
    let live_source = i.session.is_rig();
    let text = if i.sim.is_some() {
        let now = js::now_ms() - r.t0;
        let s = i.session.rig_status(now);
        format!(
            "No rig connected: the simulated rig is playing ({} readings, {} sweeps). Connect a real one any time.",
            s.readings, s.sweeps
        )
    } else if r.connected || live_source {
        let now = js::now_ms() - r.t0;
        i.session.rig_status(now).summary(&r.label, r.baud, if r.connected { "connected" } else { r.state_text })
    } else if r.port.is_some() {
        format!("Not connected. {} was used before: Reconnect opens it without the chooser.", r.label)
    } else {
        "Not connected. Press Connect to choose the rig's port.".to_string()
    };
    view.status.set_text_content(Some(&text));
    view.connect.set_disabled(r.connected);
    view.disconnect.set_disabled(!r.connected);
    view.reconnect.set_hidden(r.connected || r.port.is_none());
    view.download.set_disabled(i.session.recording().is_none());
    let bad = i.session.log().stats.bad;
    view.bad.set_hidden(bad == 0);
    view.bad.set_text_content(Some(&format!("{bad} bad record{}", if bad == 1 { "" } else { "s" })));
}
