//! Web Serial: choosing, opening, reading, writing and closing a rig's port.
//!
//! Bytes are read raw and framed by the core's decoder (lossless; no `TextDecoderStream` and
//! its close choreography). The read loop follows the spec's two loops: an outer one that takes
//! a fresh reader while `port.readable` is not null (non-fatal errors — overrun, break, framing,
//! parity — leave the port open with a new stream) and an inner one that reads until done or an
//! error. Unplugging errors the stream (`NetworkError`) and `readable` becomes null. Closing is
//! `reader.cancel()` → `releaseLock()` → `port.close()`.
//!
//! The browser's objects are reached through the typed bindings below (web-sys has Web Serial
//! only behind an unstable flag): a misspelt method is a compile error, not a runtime
//! `undefined`. The bindings are structural (`port.open(…)`, not `SerialPort.prototype.open`)
//! and values are cast with `unchecked_into`, never checked with `instanceof`: a fake
//! `navigator.serial` injected by a test is not a `SerialPort`, and it drives the same code.
//! The functions rig.rs calls take and give ports and readers as plain `JsValue`s.

use js_sys::{Array, Object, Promise, Uint8Array};
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

use super::js::{self, error_message, error_name};
use sonarmap_core::excerpt::excerpt;

#[wasm_bindgen]
extern "C" {
    /// `navigator.serial`: requests and lists ports, and fires `connect` and `disconnect`.
    #[wasm_bindgen(extends = web_sys::EventTarget, extends = Object)]
    #[derive(Debug, Clone)]
    pub type Serial;

    /// The navigator, seen as one that may have Web Serial.
    #[wasm_bindgen(extends = web_sys::Navigator)]
    type SerialNavigator;

    /// `navigator.serial`; `None` where the browser has no Web Serial.
    #[wasm_bindgen(method, getter)]
    fn serial(this: &SerialNavigator) -> Option<Serial>;

    /// `serial.requestPort(options)`: the chooser (needs a user gesture).
    #[wasm_bindgen(method, catch, js_name = requestPort)]
    fn request_port(this: &Serial, options: &RequestOptions) -> Result<Promise, JsValue>;

    /// `serial.getPorts()`: the ports this site was granted before.
    #[wasm_bindgen(method, catch, js_name = getPorts)]
    fn get_ports(this: &Serial) -> Result<Promise, JsValue>;

    /// A serial port (`SerialPort`).
    #[wasm_bindgen(extends = web_sys::EventTarget, extends = Object)]
    #[derive(Debug, Clone)]
    pub type SerialPort;

    /// `port.open(options)`.
    #[wasm_bindgen(method, catch)]
    fn open(this: &SerialPort, options: &OpenOptions) -> Result<Promise, JsValue>;

    /// `port.close()`.
    #[wasm_bindgen(method, catch)]
    fn close(this: &SerialPort) -> Result<Promise, JsValue>;

    /// `port.getInfo()`: the USB ids, when the port is a USB one.
    #[wasm_bindgen(method, catch, js_name = getInfo)]
    fn get_info(this: &SerialPort) -> Result<SerialPortInfo, JsValue>;

    /// `port.readable`: null while the port is closed, after an unplug, or between the stream
    /// a non-fatal error ended and the next.
    #[wasm_bindgen(method, getter)]
    fn readable(this: &SerialPort) -> Option<PortReadable>;

    /// `port.writable`: null while the port is closed.
    #[wasm_bindgen(method, getter)]
    fn writable(this: &SerialPort) -> Option<PortWritable>;

    /// What `port.getInfo()` gives (`SerialPortInfo`).
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type SerialPortInfo;

    /// The USB vendor id, if the port is a USB one.
    #[wasm_bindgen(method, getter, js_name = usbVendorId)]
    fn usb_vendor_id(this: &SerialPortInfo) -> Option<u16>;

    /// The USB product id, if the port is a USB one.
    #[wasm_bindgen(method, getter, js_name = usbProductId)]
    fn usb_product_id(this: &SerialPortInfo) -> Option<u16>;

    /// The port's readable stream of bytes (a `ReadableStream`).
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type PortReadable;

    /// `readable.getReader()`: locks the stream to one reader.
    #[wasm_bindgen(method, catch, js_name = getReader)]
    fn get_reader(this: &PortReadable) -> Result<PortReader, JsValue>;

    /// A reader of the port's stream (a `ReadableStreamDefaultReader`).
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type PortReader;

    /// `reader.read()`: the next chunk, as a [`ReadResult`].
    #[wasm_bindgen(method, catch)]
    fn read(this: &PortReader) -> Result<Promise, JsValue>;

    /// `reader.cancel()`: ends the read in flight (it resolves done).
    #[wasm_bindgen(method, catch)]
    fn cancel(this: &PortReader) -> Result<Promise, JsValue>;

    /// `reader.releaseLock()`: unlocks the stream.
    #[wasm_bindgen(method, catch, js_name = releaseLock)]
    fn release_lock(this: &PortReader) -> Result<(), JsValue>;

    /// What `reader.read()` resolves to: `{ done, value }`.
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type ReadResult;

    /// True once the stream has ended (or was cancelled).
    #[wasm_bindgen(method, getter)]
    fn done(this: &ReadResult) -> Option<bool>;

    /// The chunk read (a `Uint8Array`), absent when done.
    #[wasm_bindgen(method, getter)]
    fn value(this: &ReadResult) -> JsValue;

    /// The port's writable stream of bytes (a `WritableStream`).
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type PortWritable;

    /// `writable.getWriter()`: locks the stream to one writer.
    #[wasm_bindgen(method, catch, js_name = getWriter)]
    fn get_writer(this: &PortWritable) -> Result<PortWriter, JsValue>;

    /// A writer of the port's stream (a `WritableStreamDefaultWriter`).
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type PortWriter;

    /// `writer.write(chunk)`.
    #[wasm_bindgen(method, catch)]
    fn write(this: &PortWriter, chunk: &Uint8Array) -> Result<Promise, JsValue>;

    /// `writer.releaseLock()`.
    #[wasm_bindgen(method, catch, js_name = releaseLock)]
    fn release_lock(this: &PortWriter) -> Result<(), JsValue>;

    /// The options of `port.open` (a `SerialOptions` dictionary).
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type OpenOptions;

    /// `options.baudRate`.
    #[wasm_bindgen(method, setter = baudRate)]
    fn set_baud_rate(this: &OpenOptions, baud: u32);

    /// `options.bufferSize`: the input buffer, bytes.
    #[wasm_bindgen(method, setter = bufferSize)]
    fn set_buffer_size(this: &OpenOptions, bytes: u32);

    /// The options of `serial.requestPort` (a `SerialPortRequestOptions` dictionary).
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type RequestOptions;

    /// `options.filters`: an array of [`PortFilter`]s; without it the chooser lists every port.
    #[wasm_bindgen(method, setter = filters)]
    fn set_filters(this: &RequestOptions, filters: &Array);

    /// One chooser filter (a `SerialPortFilter` dictionary).
    #[wasm_bindgen(extends = Object)]
    #[derive(Debug, Clone)]
    pub type PortFilter;

    /// `filter.usbVendorId`.
    #[wasm_bindgen(method, setter = usbVendorId)]
    fn set_usb_vendor_id(this: &PortFilter, vendor: u16);
}

/// USB vendor ids of the common USB-serial chips: Arduino, CH340, FTDI, CP210x.
pub const USB_VENDORS: [(u16, &str); 4] =
    [(0x2341, "Arduino"), (0x1a86, "CH340"), (0x0403, "FTDI"), (0x10c4, "CP210x")];

/// The baud rates the page offers.
pub const BAUD_RATES: [u32; 6] = [9600, 19200, 38400, 57600, 76800, 115200];

/// The input buffer the port is opened with, bytes (the default 255 overruns at 115200 when the
/// tab is busy).
const BUFFER_BYTES: u32 = 4096;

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
                 Monitor or Plotter, another tab). Close it and press Connect again. ({})",
                excerpt(detail)
            ),
            SerialError::Other(detail) => write!(f, "The port could not be used: {}", excerpt(detail)),
        }
    }
}

/// Awaits a promise a binding returned (resolved again, so a fake that returns a plain value
/// works too).
async fn settle(promise: Result<Promise, JsValue>) -> Result<JsValue, JsValue> {
    js::resolve(promise?.into()).await
}

/// `navigator.serial`, if the browser has it.
pub fn serial() -> Option<Serial> {
    web_sys::window()?.navigator().unchecked_into::<SerialNavigator>().serial()
}

/// The chooser's options: filtered to the common chips, or (`show_all`) every port.
fn request_options(show_all: bool) -> RequestOptions {
    let options: RequestOptions = Object::new().unchecked_into();
    if !show_all {
        let filters = Array::new();
        for (vid, _) in USB_VENDORS {
            let filter: PortFilter = Object::new().unchecked_into();
            filter.set_usb_vendor_id(vid);
            filters.push(&filter);
        }
        options.set_filters(&filters);
    }
    options
}

/// Opens the chooser (needs a click) filtered to the common chips, or showing all ports.
pub async fn request_port(show_all: bool) -> Result<JsValue, SerialError> {
    let serial = serial().ok_or(SerialError::Unsupported)?;
    settle(serial.request_port(&request_options(show_all))).await.map_err(|e| match error_name(&e).as_str() {
        "NotFoundError" | "AbortError" => SerialError::NoPortChosen,
        "SecurityError" => SerialError::NeedsGesture,
        _ => SerialError::Other(error_message(&e)),
    })
}

/// Ports this site was granted before (no chooser).
pub async fn granted_ports() -> Vec<JsValue> {
    let Some(serial) = serial() else { return Vec::new() };
    match settle(serial.get_ports()).await {
        Ok(list) => Array::from(&list).iter().collect(),
        Err(_) => Vec::new(),
    }
}

/// Opens `port` at `baud` with a roomy input buffer.
pub async fn open(port: &JsValue, baud: u32) -> Result<(), SerialError> {
    let options: OpenOptions = Object::new().unchecked_into();
    options.set_baud_rate(baud);
    options.set_buffer_size(BUFFER_BYTES);
    let port: &SerialPort = port.unchecked_ref();
    settle(port.open(&options)).await.map(|_| ()).map_err(|e| match error_name(&e).as_str() {
        "InvalidStateError" | "NetworkError" => SerialError::InUse(error_message(&e)),
        _ => SerialError::Other(error_message(&e)),
    })
}

/// A short label for a port, e.g. "Arduino (2341:0043)".
pub fn port_label(port: &JsValue) -> String {
    let info = port.unchecked_ref::<SerialPort>().get_info().ok().filter(|i| i.is_object());
    let ids = info.map(|i| (i.usb_vendor_id(), i.usb_product_id()));
    match ids {
        Some((Some(v), Some(p))) => {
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

/// Cancels a reader [`read_loop`] handed out (a close asked for): its read resolves done, and
/// the loop releases it and closes the port.
pub async fn cancel(reader: &JsValue) {
    let _ = settle(reader.unchecked_ref::<PortReader>().cancel()).await;
}

/// How a read loop ended.
#[derive(Debug, PartialEq)]
pub enum Ended {
    /// We closed it.
    Closed,
    /// The device went away (unplugged) or the stream failed for good.
    Lost(String),
}

/// How one reader's reads ended.
enum ReaderEnd {
    /// The stream ended: cancelled by us, or (if not closing) for good.
    Done,
    /// A non-fatal error: the port gives a new stream.
    Glitch,
    /// A fatal error, with its words.
    Failed(String),
}

/// Reads `reader` until its stream ends or errors, handing every chunk to `on_bytes` and a
/// recoverable error's name to `on_glitch`.
async fn read_chunks(
    reader: &PortReader,
    on_bytes: &mut impl FnMut(Vec<u8>),
    on_glitch: &mut impl FnMut(String),
) -> ReaderEnd {
    loop {
        match settle(reader.read()).await {
            Ok(result) => {
                let result: ReadResult = result.unchecked_into();
                if result.done() == Some(true) {
                    return ReaderEnd::Done;
                }
                let value = result.value();
                if !js::is_nullish(&value) {
                    let bytes = match value.dyn_into::<Uint8Array>() {
                        Ok(chunk) => chunk.to_vec(),
                        Err(other) => Uint8Array::new(&other).to_vec(),
                    };
                    on_bytes(bytes);
                }
            }
            Err(e) if is_recoverable(&e) => {
                on_glitch(error_name(&e));
                return ReaderEnd::Glitch;
            }
            Err(e) => return ReaderEnd::Failed(error_message(&e)),
        }
    }
}

/// Reads `port` until it is closed or lost, handing every chunk to `on_bytes`, every
/// recoverable error to `on_glitch`, and each new reader to `on_reader` (so it can be
/// cancelled with [`cancel`]). `closing()` says whether a close was asked for.
pub async fn read_loop(
    port: &JsValue,
    mut on_reader: impl FnMut(Option<JsValue>),
    mut on_bytes: impl FnMut(Vec<u8>),
    mut on_glitch: impl FnMut(String),
    closing: impl Fn() -> bool,
) -> Ended {
    let port: &SerialPort = port.unchecked_ref();
    let mut lost = None;
    loop {
        let Some(readable) = port.readable() else { break };
        if closing() {
            break;
        }
        let reader = match readable.get_reader() {
            Ok(r) => r,
            Err(e) => {
                lost = Some(error_message(&e));
                break;
            }
        };
        on_reader(Some(reader.clone().into()));
        match read_chunks(&reader, &mut on_bytes, &mut on_glitch).await {
            // Done without our cancel: the stream ended for good.
            ReaderEnd::Done if !closing() => lost = Some("the port's stream ended".into()),
            ReaderEnd::Done | ReaderEnd::Glitch => {}
            ReaderEnd::Failed(why) => lost = Some(why),
        }
        let _ = reader.release_lock();
        on_reader(None);
        if lost.is_some() {
            break;
        }
    }
    close(port).await;
    if closing() {
        return Ended::Closed;
    }
    Ended::Lost(lost.unwrap_or_else(|| "the port stopped giving data".into()))
}

/// Closes `port`. Closing fails while a write holds the writable: wait for it a little and try
/// again. (After an unplug the port still needs close() before it can be opened again.)
async fn close(port: &SerialPort) {
    let mut closed = Ok(());
    for attempt in 0..10 {
        closed = settle(port.close()).await.map(|_| ());
        if closed.is_ok() {
            break;
        }
        let _ = js::resolve(sleep(20 * (attempt + 1)).into()).await;
    }
    if let Err(e) = &closed {
        web_sys::console::warn_1(&format!("sonarmap: the port did not close: {}", error_message(e)).into());
    }
}

/// A promise that resolves after `ms` milliseconds.
fn sleep(ms: i32) -> Promise {
    Promise::new(&mut |resolve, _| {
        if let Some(w) = web_sys::window() {
            let _ = w.set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms);
        }
    })
}

/// Writes `bytes` to the port (a command, or the host-paced request byte).
pub async fn write(port: &JsValue, bytes: &[u8]) -> Result<(), String> {
    let writable =
        port.unchecked_ref::<SerialPort>().writable().ok_or_else(|| "the port is not open for writing".to_string())?;
    let writer = writable.get_writer().map_err(|e| error_message(&e))?;
    let result = settle(writer.write(&Uint8Array::from(bytes))).await;
    let _ = writer.release_lock();
    result.map(|_| ()).map_err(|e| error_message(&e))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::cell::RefCell;
    use std::rc::Rc;
    use wasm_bindgen_test::*;

    wasm_bindgen_test_configure!(run_in_browser);

    /// A plain object with `key` set to `value`.
    fn with(target: &JsValue, key: &str, value: &JsValue) {
        let _ = js_sys::Reflect::set(target, &key.into(), value);
    }

    /// A port whose `readable` is a real browser stream (a `Response` body) and whose `close`
    /// resolves: the read loop must hand over every byte and report the end.
    #[wasm_bindgen_test]
    async fn read_loop_hands_over_every_byte_of_a_real_stream() {
        let mut bytes: Vec<u8> = (0..5000u32).map(|i| (i % 251) as u8).collect();
        let response = web_sys::Response::new_with_opt_u8_array(Some(&mut bytes)).expect("response");
        let body = response.body().expect("a body");
        let port: JsValue = Object::new().into();
        with(&port, "readable", &body);
        with(&port, "close", &js_sys::Function::new_no_args("this.closed = true; return Promise.resolve();"));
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
        assert_eq!(js::get(&port, "closed").as_bool(), Some(true), "an ended port is closed so it can reopen");
    }

    #[wasm_bindgen_test]
    fn labels_and_recoverable_errors() {
        let port: JsValue = Object::new().into();
        assert_eq!(port_label(&port), "serial port", "a port without getInfo");
        let info = js::object(&[("usbVendorId", JsValue::from(0x1a86)), ("usbProductId", JsValue::from(0x7523))]);
        let f = js_sys::Function::new_with_args("i", "return function() { return i; }")
            .call1(&JsValue::NULL, &info)
            .expect("fn");
        with(&port, "getInfo", &f);
        assert_eq!(port_label(&port), "CH340 (1a86:7523)");
        let e: JsValue = js_sys::Error::new("x").into();
        with(&e, "name", &"FramingError".into());
        assert!(is_recoverable(&e));
        with(&e, "name", &"NetworkError".into());
        assert!(!is_recoverable(&e));
        assert!(!is_recoverable(&JsValue::UNDEFINED), "a bare rejection is not a glitch");
    }

    #[wasm_bindgen_test]
    fn the_options_are_the_dictionaries_web_serial_reads() {
        let filtered = request_options(false);
        let filters = Array::from(&js::get(&filtered, "filters"));
        assert_eq!(filters.length(), 4);
        assert_eq!(js::get(&filters.get(1), "usbVendorId").as_f64(), Some(f64::from(0x1a86)));
        assert!(js::get(&request_options(true), "filters").is_undefined(), "every port: no filters");
    }
}
