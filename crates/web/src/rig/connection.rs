//! The serial connection: the baud rate, Connect / Reconnect / Disconnect, the read loop, and
//! the warnings when a connected rig falls quiet or sends garbled bytes.
//!
//! A new connection replaces the source through [`Inner::replace_source`] (every preference
//! stays); a reconnect to the same port with the same decoder settings resumes the rig's
//! source instead, its recording getting a restart line.

use wasm_bindgen::{JsCast, JsValue};
use wasm_bindgen_futures::spawn_local;

use super::commands::queue_write;
use super::view::{local_storage, refresh, say, View};
use super::{store, Shared};
use crate::dom::Listener;
use crate::error::ShellError;
use crate::js;
use crate::serial::{self, Ended};
use crate::Inner;
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::recording::Recording;
use sonarmap_state::source::Source;

/// How long without a byte before the page says so, ms.
const QUIET_MS: f64 = 5000.0;
/// Where the baud rate chosen is remembered.
const BAUD_KEY: &str = "sonarmap.baud";

/// Binds the baud rate, Connect, Reconnect and Disconnect, and listens for the rig coming back.
pub(super) fn bind(inner: &Shared, view: &View, l: &mut Vec<Listener>) -> Result<(), ShellError> {
    super::view::fill_select(&view.baud, serial::BAUD_RATES.iter().map(|b| (b.to_string(), b.to_string())))?;
    // The remembered baud rate, or the firmware's.
    let baud = local_storage()
        .and_then(|s| s.get_item(BAUD_KEY).ok().flatten())
        .and_then(|b| b.parse::<u32>().ok())
        .filter(|b| serial::BAUD_RATES.contains(b))
        .unwrap_or(115_200);
    view.baud.set_value(&baud.to_string());
    inner.borrow_mut().rig.baud = baud;
    {
        let (inner, select) = (inner.clone(), view.baud.clone());
        l.push(Listener::new(&view.baud, "change", move |_| {
            if let Ok(b) = select.value().parse::<u32>() {
                inner.borrow_mut().rig.baud = b;
                if let Some(s) = local_storage() {
                    let _ = s.set_item(BAUD_KEY, &b.to_string());
                }
            }
        })?);
    }
    {
        let (inner, view2) = (inner.clone(), view.clone());
        l.push(Listener::new(&view.connect, "click", move |_| {
            let (inner, view) = (inner.clone(), view2.clone());
            let show_all = view.all_ports.checked();
            spawn_local(async move {
                say(&view, None);
                match serial::request_port(show_all).await {
                    Ok(port) => open_and_read(inner, view, port).await,
                    Err(e) => say(&view, Some(&e.to_string())),
                }
            });
        })?);
    }
    {
        let (inner, view2) = (inner.clone(), view.clone());
        l.push(Listener::new(&view.reconnect, "click", move |_| {
            let port = inner.borrow().rig.port.clone();
            if let Some(port) = port {
                spawn_local(open_and_read(inner.clone(), view2.clone(), port));
            }
        })?);
    }
    {
        let (inner, view2) = (inner.clone(), view.clone());
        l.push(Listener::new(&view.disconnect, "click", move |_| disconnect(&inner, &view2))?);
    }
    if let Some(s) = serial::serial() {
        let target: web_sys::EventTarget = s.unchecked_into();
        let (inner, view) = (inner.clone(), view.clone());
        l.push(Listener::new(&target, "connect", move |_| {
            if !inner.borrow().rig.connected && inner.borrow().rig.port.is_some() {
                say(&view, Some("The rig is plugged in again: press Reconnect."));
            }
        })?);
    }
    offer_granted_port(inner, view);
    Ok(())
}

/// Stops reading: the read loop then closes the port.
fn disconnect(inner: &Shared, view: &View) {
    let reader = {
        let mut i = inner.borrow_mut();
        i.rig.closing = true;
        // Nothing more is sent: a write in flight would keep the port from closing.
        i.rig.outbox.clear();
        i.rig.reader.clone()
    };
    match reader {
        Some(r) => spawn_local(async move { serial::cancel(&r).await }),
        None => refresh(inner, view),
    }
}

/// A port granted before is offered for one-click reconnect.
fn offer_granted_port(inner: &Shared, view: &View) {
    let (inner, view) = (inner.clone(), view.clone());
    spawn_local(async move {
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

/// Opens `port`, starts (or resumes) the rig's source and reads until closed or unplugged.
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
    let started = start_source(&mut inner.borrow_mut(), &port, &label, baud);
    let header = match started {
        Ok(header) => header,
        Err(e) => {
            say(&view, Some(&e));
            return;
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
        store::start(&inner, &view, &header).await;
    }
    say(&view, None);
    refresh(&inner, &view);
    let ask = inner.borrow().rig.host_byte.clone();
    if let Some(b) = ask {
        queue_write(&inner, b);
    }
    let ended = read(&inner, &view, &port).await;
    closed(&inner, &view, ended);
}

/// The rig's source for a connection to `port`: the same rig with the same decoder settings
/// goes on (the recording gets a restart line); another port, or changed settings, replace the
/// source. Returns the new recording's header, to store.
fn start_source(i: &mut Inner, port: &JsValue, label: &str, baud: u32) -> Result<Option<String>, String> {
    let t0 = js::now_ms();
    let config = i.session.preferences().decoder;
    let live = |c: DecoderConfig| DecoderConfig { live: true, ..c };
    let same_settings = i.session.recording().is_some_and(|r| live(config) == live(r.config));
    let resuming = i.session.is_rig() && same_settings && i.rig.port.as_ref().is_some_and(|p| p == port);
    if resuming {
        let t = round_ms(t0 - i.rig.t0);
        i.session.resume_live(t);
        if i.rig.db.is_some() {
            i.rig.pending.push_str(&Recording::restart_line(t));
        }
        return Ok(None);
    }
    i.replace_source(Source::live(&format!("rig: {label}, {baud} baud"), config), None)?;
    i.rig.t0 = t0;
    i.rig.pending.clear();
    i.rig.batch = 0;
    i.rig.storing = false;
    Ok(i.session.recording().map(Recording::header_text))
}

/// Reads the port until it is closed or lost.
async fn read(inner: &Shared, view: &View, port: &JsValue) -> Ended {
    let (i1, i2, i3) = (inner.clone(), inner.clone(), inner.clone());
    let (v2, v3) = (view.clone(), view.clone());
    serial::read_loop(
        port,
        move |reader| i1.borrow_mut().rig.reader = reader,
        move |bytes| {
            on_bytes(&i2, &bytes);
            // Stored at once (one write in flight; what comes meanwhile goes in the next),
            // so a reload or a crash mid-recording loses nothing that reached the page.
            store::flush(&i2, &v3);
        },
        move |glitch| say(&v2, Some(&format!("The port reported {glitch}: some bytes were lost; reading goes on."))),
        move || i3.borrow().rig.closing,
    )
    .await
}

/// The port closed (`Closed`) or went away (`Lost`): everything received is kept.
fn closed(inner: &Shared, view: &View, ended: Ended) {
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
    store::flush(inner, view);
    match ended {
        Ended::Closed => say(view, None),
        Ended::Lost(why) => say(
            view,
            Some(&format!(
                "The rig was disconnected ({why}). Everything received is kept. Plug it back in and press Reconnect."
            )),
        ),
    }
    refresh(inner, view);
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
        if i.rig.db.is_some() && !bytes.is_empty() {
            // As the recording keeps them (an empty chunk is none): the stored lines and the
            // recording's chunks count alike.
            let line = Recording::chunk_line(t, bytes);
            i.rig.pending.push_str(&line);
        }
        i.rig.quiet_said = false;
        i.redraw_next_frame();
        (added, i.rig.host_byte.clone())
    };
    if let Some(b) = reply {
        let out: Vec<u8> = (0..added).flat_map(|_| b.iter().copied()).collect();
        if !out.is_empty() {
            queue_write(inner, out);
        }
    }
}

/// Warns when a connected rig has been quiet for a while or sends garbled bytes.
pub(super) fn watch(inner: &Shared, view: &View) {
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
