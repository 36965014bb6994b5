//! The Export buttons: clusters as CSV and JSON, particles as CSV, the map as PNG (the core's
//! renderer at a chosen size; the browser's canvas encodes it) and as SVG.

use std::cell::RefCell;
use std::rc::Rc;

use wasm_bindgen::{Clamped, JsCast, JsValue};
use web_sys::{Element, HtmlButtonElement, HtmlCanvasElement, HtmlSelectElement};

use super::dom::{self, Listener};
use super::error::ShellError;
use super::Inner;
use sonarmap_core::export;
use sonarmap_render as render;

/// Keeps the export buttons' listeners alive.
pub struct ExportWiring {
    _listeners: Vec<Listener>,
}

/// A file name for an export of `source`: its stem, then `kind`.
fn file_name(source: &str, kind: &str) -> String {
    let stem: String = source
        .rsplit(['/', '\\'])
        .next()
        .unwrap_or(source)
        .split('.')
        .next()
        .unwrap_or("map")
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '-' })
        .collect();
    format!("{}-{kind}", if stem.is_empty() { "sonarmap" } else { &stem })
}

/// Offers `href` (an object or data URL) as a download named `name`.
fn offer(href: &str, name: &str) -> Result<(), JsValue> {
    let document = dom::document().map_err(JsValue::from)?;
    let a: web_sys::HtmlAnchorElement = document.create_element("a")?.unchecked_into();
    a.set_href(href);
    a.set_download(name);
    a.set_hidden(true);
    // Some browsers only follow a download link that is in the document.
    if let Some(body) = document.body() {
        body.append_child(&a)?;
        a.click();
        a.remove();
    } else {
        a.click();
    }
    Ok(())
}

/// Offers text as a download.
pub fn offer_text(name: &str, text: &str, mime: &str) -> Result<(), JsValue> {
    offer_parts(name, &js_sys::Array::of1(&JsValue::from_str(text)), mime)
}

/// Offers a text made of `parts` (strings) as a download: a long text need never be one string.
pub fn offer_parts(name: &str, parts: &js_sys::Array, mime: &str) -> Result<(), JsValue> {
    let options = web_sys::BlobPropertyBag::new();
    options.set_type(mime);
    let blob = web_sys::Blob::new_with_str_sequence_and_options(parts, &options)?;
    let url = web_sys::Url::create_object_url_with_blob(&blob)?;
    offer(&url, name)?;
    // Revoke later: the download may still be reading the blob.
    let revoke = wasm_bindgen::closure::Closure::once_into_js(move || {
        let _ = web_sys::Url::revoke_object_url(&url);
    });
    if let Some(w) = web_sys::window() {
        w.set_timeout_with_callback_and_timeout_and_arguments_0(revoke.unchecked_ref(), 60_000)?;
    }
    Ok(())
}

/// The export size chosen, `"WxH"` in px (the map's default size if unreadable).
fn export_size(value: &str) -> (u32, u32) {
    value.split_once('x').and_then(|(w, h)| Some((w.parse().ok()?, h.parse().ok()?))).unwrap_or((1200, 900))
}

fn png(inner: &Rc<RefCell<Inner>>, size: &str) -> Result<(), JsValue> {
    let (w, h) = export_size(size);
    let i = inner.borrow();
    let layers = i.session.layers();
    let pm = render::export_pixmap(i.session.analysis(), w, h, layers)
        .ok_or_else(|| JsValue::from_str("the map cannot be drawn at that size"))?;
    let mut rgba = Vec::new();
    render::to_straight_rgba(&pm, &mut rgba);
    let canvas: HtmlCanvasElement = dom::document().map_err(JsValue::from)?.create_element("canvas")?.unchecked_into();
    canvas.set_width(w);
    canvas.set_height(h);
    let ctx = super::canvas::context_2d(&canvas).map_err(JsValue::from)?;
    let image = web_sys::ImageData::new_with_u8_clamped_array_and_sh(Clamped(&rgba), w, h)?;
    ctx.put_image_data(&image, 0.0, 0.0)?;
    let url = canvas.to_data_url_with_type("image/png")?;
    offer(&url, &format!("{}.png", file_name(i.session.source(), "map")))
}

/// Offers the session file of `i`'s session with `data`, the bytes behind it.
pub(crate) fn offer_session(i: &Inner, data: &[u8]) -> Result<(), JsValue> {
    let text = sonarmap_state::session_file::write(&i.session, data, &i.session.preferences().decoder);
    offer_text(&format!("{}.json", file_name(i.session.source(), "session")), &text, "application/json")
}

/// Offers the session file; a large file's bytes are read back from the browser first, a live
/// rig's recording from its storage (the session keeps only its newest part).
fn session(inner: &Rc<RefCell<Inner>>) -> Result<(), JsValue> {
    let i = inner.borrow();
    if let Some(data) = i.session_data() {
        return offer_session(&i, &data);
    }
    let Some(file) = i.file_blob() else {
        drop(i);
        super::save_whole_session(inner);
        return Ok(());
    };
    drop(i);
    let inner = inner.clone();
    wasm_bindgen_futures::spawn_local(async move {
        let read = super::js::resolve(file.array_buffer().into()).await;
        let result = read.and_then(|buf| offer_session(&inner.borrow(), &js_sys::Uint8Array::new(&buf).to_vec()));
        if let Err(e) = result {
            web_sys::console::error_1(&e);
        }
    });
    Ok(())
}

impl ExportWiring {
    /// Binds the export buttons under `root`.
    pub fn bind(root: &Element, inner: &Rc<RefCell<Inner>>) -> Result<ExportWiring, ShellError> {
        let size: HtmlSelectElement = dom::find(root, "export-size")?;
        let mut listeners = Vec::new();
        for id in ["export-csv", "export-json", "export-particles", "export-png", "export-svg", "export-session"] {
            let button: HtmlButtonElement = dom::find(root, id)?;
            let (inner, size) = (inner.clone(), size.clone());
            listeners.push(Listener::new(&button, "click", move |_| {
                let result = match id {
                    "export-png" => png(&inner, &size.value()),
                    "export-session" => session(&inner),
                    _ => {
                        let i = inner.borrow();
                        let (a, source) = (i.session.analysis(), i.session.source());
                        match id {
                            "export-csv" => offer_text(
                                &format!("{}.csv", file_name(source, "clusters")),
                                &export::clusters_csv(a),
                                "text/csv",
                            ),
                            "export-json" => {
                                let mut doc = export::clusters_json(a, i.session.log(), source);
                                let range = i.session.preferences().decoder.range;
                                doc.range_calibration = Some(range).filter(|r| !r.is_identity());
                                // Plain structs of numbers and strings: serialising cannot
                                // fail. serde_json's bytes without serde_json (core::pretty).
                                let text = sonarmap_core::pretty::to_string_pretty(&doc).unwrap_or_default();
                                offer_text(
                                    &format!("{}.json", file_name(source, "clusters")),
                                    &text,
                                    "application/json",
                                )
                            }

                            "export-particles" => offer_text(
                                &format!("{}.csv", file_name(source, "particles")),
                                &export::particles_csv(a, i.session.log()),
                                "text/csv",
                            ),
                            _ => {
                                let (w, h) = export_size(&size.value());
                                let svg = render::svg::export(
                                    a,
                                    w,
                                    h,
                                    i.session.layers(),
                                    &format!("sonarmap map of {source}"),
                                    &export::provenance_with(a, source, i.session.preferences().decoder.range),
                                );
                                offer_text(&format!("{}.svg", file_name(source, "map")), &svg, "image/svg+xml")
                            }
                        }
                    }
                };
                if let Err(e) = result {
                    web_sys::console::error_1(&e);
                }
            })?);
        }
        if let (Some(button), Some(field)) = (
            dom::find_optional::<HtmlButtonElement>(root, "share"),
            dom::find_optional::<web_sys::HtmlInputElement>(root, "share-link"),
        ) {
            let inner = inner.clone();
            listeners.push(Listener::new(&button, "click", move |_| {
                field.set_value(&inner.borrow().share_link());
                field.set_hidden(false);
                field.select();
            })?);
        }
        Ok(ExportWiring { _listeners: listeners })
    }
}
