//! Web Serial: choosing, opening, reading, writing and closing a rig's port.
//!
//! Bytes are read raw and framed by the core's decoder (lossless; no `TextDecoderStream` and
//! its close choreography). The read loop follows the spec's two loops: an outer one that takes
//! a fresh reader while `port.readable` is not null (non-fatal errors — overrun, break, framing,
//! parity — leave the port open with a new stream) and an inner one that reads until done or an
//! error. Unplugging errors the stream (`NetworkError`) and `readable` becomes null. Closing is
//! `reader.cancel()` → `releaseLock()` → `port.close()`. All calls go through [`super::js`] so
//! a fake `navigator.serial` injected by a test drives the same code.

use js_sys::Uint8Array;
use wasm_bindgen::JsValue;

use super::js::{self, call, call_async, error_message, error_name, get, is_nullish, object};

/// USB vendor ids of the common USB-serial chips: Arduino, CH340, FTDI, CP210x.
pub const USB_VENDORS: [(u16, &str); 4] =
    [(0x2341, "Arduino"), (0x1a86, "CH340"), (0x0403, "FTDI"), (0x10c4, "CP210x")];

/// The baud rates the page offers.
pub const BAUD_RATES: [u32; 6] = [9600, 19200, 38400, 57600, 76800, 115200];

/// Why a port could not be chosen or opened, in words a user can act on.
#[derive(Debug, PartialEq)]
pub enum SerialError {
    /// The browser has no Web Serial.
    Unsupported,
    /// The chooser was dismissed.
    NoPortChosen,
    /// `requestPort` outside a click.
    NeedsGesture,
    /// Opening failed: usually another program holds the port.
    InUse(String),
    /// Anything else, with the browser's words.
    Other(String),
}

impl std::fmt::Display for SerialError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SerialError::Unsupported => f.write_str(
                "This browser has no Web Serial, so it cannot talk to a rig. Use a desktop Chrome, Edge or Opera \
                 (version 89 or later). The demo, the settings and opening recorded logs still work here.",
            ),
            SerialError::NoPortChosen => f.write_str(
                "No port was chosen. Press Connect again and pick the rig (tick “Show all ports” if it is not listed).",
            ),
            SerialError::NeedsGesture => {
                f.write_str("The browser only opens its port chooser after a click: press Connect.")
            }
            SerialError::InUse(detail) => write!(
                f,
                "The port could not be opened — another program is probably using it (the Arduino IDE's Serial \
                 Monitor or Plotter, another tab). Close it and press Connect again. ({detail})"
            ),
            SerialError::Other(detail) => write!(f, "The port could not be used: {detail}"),
        }
    }
}

/// `navigator.serial`, if the browser has it.
pub fn serial() -> Option<JsValue> {
    let nav = web_sys::window()?.navigator();
    let s = get(&nav, "serial");
    (!is_nullish(&s)).then_some(s)
}

/// Opens the chooser (needs a click) filtered to the common chips, or showing all ports.
pub async fn request_port(show_all: bool) -> Result<JsValue, SerialError> {
    let serial = serial().ok_or(SerialError::Unsupported)?;
    let options = if show_all {
        object(&[])
    } else {
        let filters = js_sys::Array::new();
        for (vid, _) in USB_VENDORS {
            filters.push(&object(&[("usbVendorId", JsValue::from(vid))]));
        }
        object(&[("filters", filters.into())])
    };
    call_async(&serial, "requestPort", &[options]).await.map_err(|e| match error_name(&e).as_str() {
        "NotFoundError" | "AbortError" => SerialError::NoPortChosen,
        "SecurityError" => SerialError::NeedsGesture,
        _ => SerialError::Other(error_message(&e)),
    })
}

/// Ports this site was granted before (no chooser).
pub async fn granted_ports() -> Vec<JsValue> {
    let Some(serial) = serial() else { return Vec::new() };
    match call_async(&serial, "getPorts", &[]).await {
        Ok(list) => js_sys::Array::from(&list).iter().collect(),
        Err(_) => Vec::new(),
    }
}

/// Opens `port` at `baud` with a roomy input buffer (the default 255 bytes overruns at 115200
/// when the tab is busy).
pub async fn open(port: &JsValue, baud: u32) -> Result<(), SerialError> {
    let options = object(&[("baudRate", JsValue::from(baud)), ("bufferSize", JsValue::from(4096))]);
    call_async(port, "open", &[options]).await.map(|_| ()).map_err(|e| match error_name(&e).as_str() {
        "InvalidStateError" | "NetworkError" => SerialError::InUse(error_message(&e)),
        _ => SerialError::Other(error_message(&e)),
    })
}

/// A short label for a port, e.g. "Arduino (2341:0043)".
pub fn port_label(port: &JsValue) -> String {
    let info = call(port, "getInfo", &[]).unwrap_or(JsValue::UNDEFINED);
    let vid = get(&info, "usbVendorId").as_f64().map(|v| v as u16);
    let pid = get(&info, "usbProductId").as_f64().map(|v| v as u16);
    match (vid, pid) {
        (Some(v), Some(p)) => {
            let chip = USB_VENDORS.iter().find(|(id, _)| *id == v).map_or("USB serial", |(_, n)| n);
            format!("{chip} ({v:04x}:{p:04x})")
        }
        _ => "serial port".to_string(),
    }
}

/// Errors after which the port stays open and `readable` gives a new stream.
pub fn is_recoverable(e: &JsValue) -> bool {
    matches!(error_name(e).as_str(), "BufferOverrunError" | "BreakError" | "FramingError" | "ParityError")
}

/// How a read loop ended.
#[derive(Debug, PartialEq)]
pub enum Ended {
    /// We closed it.
    Closed,
    /// The device went away (unplugged) or the stream failed for good.
    Lost(String),
}

/// Reads `port` until it is closed or lost, handing every chunk to `on_bytes`, every
/// recoverable error to `on_glitch`, and each new reader to `on_reader` (so it can be
/// cancelled). `closing()` says whether a close was asked for.
pub async fn read_loop(
    port: &JsValue,
    mut on_reader: impl FnMut(Option<JsValue>),
    mut on_bytes: impl FnMut(Vec<u8>),
    mut on_glitch: impl FnMut(String),
    closing: impl Fn() -> bool,
) -> Ended {
    let mut lost = None;
    loop {
        let readable = get(port, "readable");
        if is_nullish(&readable) || closing() {
            break;
        }
        let reader = match call(&readable, "getReader", &[]) {
            Ok(r) => r,
            Err(e) => {
                lost = Some(error_message(&e));
                break;
            }
        };
        on_reader(Some(reader.clone()));
        loop {
            match call_async(&reader, "read", &[]).await {
                Ok(result) => {
                    if get(&result, "done").as_bool() == Some(true) {
                        // Done without our cancel: the stream ended for good.
                        if !closing() {
                            lost = Some("the port's stream ended".into());
                        }
                        break;
                    }
                    let value = get(&result, "value");
                    if !is_nullish(&value) {
                        on_bytes(Uint8Array::new(&value).to_vec());
                    }
                }
                Err(e) if is_recoverable(&e) => {
                    on_glitch(error_name(&e));
                    break;
                }
                Err(e) => {
                    lost = Some(error_message(&e));
                    break;
                }
            }
        }
        let _ = call(&reader, "releaseLock", &[]);
        on_reader(None);
        if lost.is_some() {
            break;
        }
    }
    // Closing fails while a write holds the writable: wait for it a little and try again.
    // (After an unplug the port still needs close() before it can be opened again.)
    let mut closed = Ok(());
    for attempt in 0..10 {
        closed = call_async(port, "close", &[]).await.map(|_| ());
        if closed.is_ok() {
            break;
        }
        let _ = js::resolve(sleep(20 * (attempt + 1)).into()).await;
    }
    if let Err(e) = &closed {
        web_sys::console::warn_1(&format!("sonarmap: the port did not close: {}", error_message(e)).into());
    }
    if closing() {
        return Ended::Closed;
    }
    Ended::Lost(lost.unwrap_or_else(|| "the port stopped giving data".into()))
}

/// A promise that resolves after `ms` milliseconds.
fn sleep(ms: i32) -> js_sys::Promise {
    js_sys::Promise::new(&mut |resolve, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms);
        }
    })
}

/// Writes `bytes` to the port (a command, or the host-paced request byte).
pub async fn write(port: &JsValue, bytes: &[u8]) -> Result<(), String> {
    let writable = get(port, "writable");
    if is_nullish(&writable) {
        return Err("the port is not open for writing".into());
    }
    let writer = call(&writable, "getWriter", &[]).map_err(|e| error_message(&e))?;
    let data = Uint8Array::from(bytes);
    let result = js::call_async(&writer, "write", &[data.into()]).await;
    let _ = call(&writer, "releaseLock", &[]);
    result.map(|_| ()).map_err(|e| error_message(&e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;
    use wasm_bindgen_test::*;

    wasm_bindgen_test_configure!(run_in_browser);

    /// A port whose `readable` is a real browser stream (a `Response` body) and whose `close`
    /// resolves: the read loop must hand over every byte and report the end.
    #[wasm_bindgen_test]
    async fn read_loop_hands_over_every_byte_of_a_real_stream() {
        let mut bytes: Vec<u8> = (0..5000u32).map(|i| (i % 251) as u8).collect();
        let response = web_sys::Response::new_with_opt_u8_array(Some(&mut bytes)).expect("response");
        let body = response.body().expect("a body");
        let port = object(&[("readable", body.into())]);
        let close = js_sys::Function::new_no_args("this.closed = true; return Promise.resolve();");
        let _ = js_sys::Reflect::set(&port, &"close".into(), &close);
        let got = Rc::new(RefCell::new(Vec::new()));
        let readers = Rc::new(RefCell::new(0));
        let (g, r) = (got.clone(), readers.clone());
        let ended = read_loop(
            &port,
            move |reader| *r.borrow_mut() += usize::from(reader.is_some()),
            move |chunk| g.borrow_mut().extend(chunk),
            |_| {},
            || false,
        )
        .await;
        assert_eq!(*got.borrow(), (0..5000u32).map(|i| (i % 251) as u8).collect::<Vec<u8>>());
        assert_eq!(*readers.borrow(), 1);
        assert!(matches!(ended, Ended::Lost(ref why) if why.contains("ended")), "{ended:?}");
        assert_eq!(get(&port, "closed").as_bool(), Some(true), "an ended port is closed so it can reopen");
    }

    #[wasm_bindgen_test]
    fn labels_and_recoverable_errors() {
        let port = object(&[]);
        let info = object(&[("usbVendorId", JsValue::from(0x1a86)), ("usbProductId", JsValue::from(0x7523))]);
        let f = js_sys::Function::new_with_args("i", "return function() { return i; }")
            .call1(&JsValue::NULL, &info)
            .expect("fn");
        let _ = js_sys::Reflect::set(&port, &"getInfo".into(), &f);
        assert_eq!(port_label(&port), "CH340 (1a86:7523)");
        let e: JsValue = js_sys::Error::new("x").into();
        let _ = js_sys::Reflect::set(&e, &"name".into(), &"FramingError".into());
        assert!(is_recoverable(&e));
        let _ = js_sys::Reflect::set(&e, &"name".into(), &"NetworkError".into());
        assert!(!is_recoverable(&e));
    }
}
