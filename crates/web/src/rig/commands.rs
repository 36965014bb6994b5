//! Commands to the firmware (pause, resume, hello, step, settle) and the host-paced request
//! byte, all written through one queue: a port's writable has one writer at a time.

use wasm_bindgen_futures::spawn_local;
use web_sys::{Element, HtmlButtonElement, HtmlInputElement};

use super::view::{say, View};
use super::Shared;
use crate::dom::{self, Listener};
use crate::error::ShellError;
use crate::serial;
use sonarmap_core::decode::{escape_bytes, unescape_bytes};

/// Binds the command buttons and the host-paced settings under `root`.
pub(super) fn bind(root: &Element, inner: &Shared, view: &View, l: &mut Vec<Listener>) -> Result<(), ShellError> {
    for (id, command) in [("cmd-pause", "pause"), ("cmd-resume", "resume"), ("cmd-hello", "hello")] {
        let button: HtmlButtonElement = dom::find(root, id)?;
        let (inner, view) = (inner.clone(), view.clone());
        l.push(Listener::new(&button, "click", move |_| send(&inner, &view, format!("{command}\n").into_bytes()))?);
    }
    for (id, input_id, command, lo, hi) in
        [("cmd-step-send", "cmd-step", "step", 1, 30), ("cmd-settle-send", "cmd-settle", "settle", 5, 1000)]
    {
        let button: HtmlButtonElement = dom::find(root, id)?;
        let input: HtmlInputElement = dom::find(root, input_id)?;
        let (inner, view) = (inner.clone(), view.clone());
        l.push(Listener::new(&button, "click", move |_| {
            let v = input.value_as_number();
            if v.is_finite() && v.fract() == 0.0 && (lo as f64..=hi as f64).contains(&v) {
                send(
                    &inner,
                    &view,
                    format!("{command} {}\n", sonarmap_core::numfmt::floatfmt::shortest(v)).into_bytes(),
                );
            } else {
                say(&view, Some(&format!("{command}: enter a whole number from {lo} to {hi}")));
            }
        })?);
    }
    view.host_paced.set_checked(false);
    for target in [view.host_paced.clone(), view.host_byte.clone()] {
        let (inner, view) = (inner.clone(), view.clone());
        l.push(Listener::new(&target, "change", move |_| host_paced_changed(&inner, &view))?);
    }
    Ok(())
}

/// The host-paced box or its byte changed: remember the byte, and ask for the first record (a
/// host-paced rig sends nothing until asked).
fn host_paced_changed(inner: &Shared, view: &View) {
    let on = view.host_paced.checked();
    let byte = on.then(|| unescape_bytes(&view.host_byte.value())).flatten();
    if on && byte.as_ref().map_or(true, |b| b.is_empty()) {
        say(view, Some("Host-paced: enter the byte(s) to send after each record, e.g. P or \\n"));
    }
    let byte = byte.filter(|b| !b.is_empty());
    inner.borrow_mut().rig.host_byte = byte.clone();
    if let Some(b) = byte {
        if inner.borrow().rig.connected {
            queue_write(inner, b);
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

/// Queues `bytes` for the port, starting the writer unless it runs.
pub(super) fn queue_write(inner: &Shared, bytes: Vec<u8>) {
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
