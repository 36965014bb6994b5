//! The Rig panel: connecting over Web Serial, the live read loop, commands to the firmware,
//! the recording (download, IndexedDB, restore), opening files, the decoder settings and the
//! Sweeps choice.
//!
//! The rules live in the state crate ([`sonarmap_state::session::Session`]); these modules bind
//! buttons to them and run the asynchronous parts, one concern each: the panel's elements and
//! status line (`view`), the serial connection and its read loop (`connection`), commands and
//! the host-paced request byte (`commands`), files (`files`), the decoder settings and the bad
//! records list (`decoder`), the stored recording (`store`) and its download in pieces
//! (`download`). No `RefCell` borrow is ever held across an `await`. A rig connecting replaces
//! the source like any other ([`super::Inner::replace_source`]), so the user's preferences stay.

mod calibrate;
mod commands;
mod connection;
mod decoder;
mod download;
mod files;
mod store;
mod view;

use std::cell::RefCell;
use std::collections::VecDeque;
use std::rc::{Rc, Weak};

use wasm_bindgen::closure::Closure;
use wasm_bindgen::{JsCast, JsValue};
use web_sys::{Element, HtmlSelectElement, IdbDatabase};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::loading::FileData;
use super::Inner;
use sonarmap_render::Persistence;
use view::View;

pub(crate) use download::{read_whole, Want};

/// The rig's connection state, and the files opened together.
#[derive(Default)]
pub struct Rig {
    port: Option<JsValue>,
    reader: Option<JsValue>,
    /// A port is open and read.
    pub connected: bool,
    closing: bool,
    /// The baud rate chosen for the next connection.
    pub baud: u32,
    t0: f64,
    label: String,
    state_text: &'static str,
    host_byte: Option<Vec<u8>>,
    outbox: VecDeque<Vec<u8>>,
    writing: bool,
    db: Option<IdbDatabase>,
    /// The recording's lines queued for storing (and kept in memory after a failed write).
    pending: String,
    batch: u32,
    /// A write is under way, or one failed (then nothing more is written).
    storing: bool,
    /// The database holding the rig's recording (its header stored): the session forgets the
    /// chunks stored there.
    stored_in: Option<IdbDatabase>,
    quiet_said: bool,
    /// A connection is being opened (guards double clicks).
    connecting: bool,
    /// The files opened together (the file list switches between them).
    opened: Vec<(String, FileData)>,
}

impl Rig {
    /// When the current stream began (page time, ms).
    pub fn t0_ms(&self) -> f64 {
        self.t0
    }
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

/// The persistence a Sweeps select's value stands for.
fn persistence_of(value: &str) -> Persistence {
    match value {
        "current" => Persistence::Current,
        "last10" => Persistence::Last(10),
        "all" => Persistence::All,
        _ => Persistence::Last(3),
    }
}

type Shared = Rc<RefCell<Inner>>;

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

impl RigWiring {
    /// Binds the Rig panel under `root`.
    pub fn bind(root: &Element, inner: &Shared) -> Result<RigWiring, ShellError> {
        let view = View::find(root)?;
        let mut l = Vec::new();
        decoder::bind(root, inner, &view, &mut l)?;
        calibrate::bind(root, inner, &mut l)?;
        connection::bind(inner, &view, &mut l)?;
        commands::bind(root, inner, &view, &mut l)?;
        files::bind(root, inner, &view, &mut l)?;
        store::bind(root, inner, &view, &mut l)?;
        l.push(bind_sweeps(root, inner)?);
        view.start(inner);
        // Once a second: the status line, and a word when the rig falls quiet or looks garbled.
        let tick = every(inner, &view, |inner, view| {
            connection::watch(inner, view);
            view::refresh(inner, view);
        });
        let store_tick = every(inner, &view, store::flush);
        let window = web_sys::window().ok_or(ShellError::new("no window"))?;
        let interval = |cb: &Closure<dyn FnMut()>, ms: i32, what: &str| {
            window
                .set_interval_with_callback_and_timeout_and_arguments_0(cb.as_ref().unchecked_ref(), ms)
                .map_err(|_| ShellError::new(format!("could not start the {what} timer")))
        };
        let tick_id = interval(&tick, 1000, "status")?;
        let store_id = interval(&store_tick, store::STORE_EVERY_MS, "storage")?;
        Ok(RigWiring { _listeners: l, _tick: tick, tick_id, _store: store_tick, store_id })
    }
}

/// A timer's callback: `f` on the page, while it lives.
fn every(inner: &Shared, view: &View, f: fn(&Shared, &View)) -> Closure<dyn FnMut()> {
    let weak: Weak<RefCell<Inner>> = Rc::downgrade(inner);
    let view = view.clone();
    Closure::<dyn FnMut()>::new(move || {
        if let Some(inner) = weak.upgrade() {
            f(&inner, &view);
        }
    })
}

/// The Sweeps select: the user's choice, which outlasts the source (see the state crate's
/// preferences).
fn bind_sweeps(root: &Element, inner: &Shared) -> Result<Listener, ShellError> {
    let select: HtmlSelectElement = dom::find(root, "persistence")?;
    select.set_value(persistence_name(inner.borrow().session.persistence()));
    let (inner, chosen) = (inner.clone(), select.clone());
    Listener::new(&select, "change", move |_| {
        let mut i = inner.borrow_mut();
        i.session.set_persistence(persistence_of(&chosen.value()));
        let _ = i.redraw();
    })
}
