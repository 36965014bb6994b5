//! The in-browser benchmark page (`www/bench.html`): the core's suite ([`sonarmap_bench`]) run in
//! wasm, timed with `performance.now()`, each line written to the page as it is measured. Its
//! render cases stand beside their floor here: a bare `putImageData` of an `ImageData` of the
//! frame's size (what no frame can beat, since every frame ends with one). A large file's load
//! stands beside its own floor, [`decode_floor`]: the same decoder on the same bytes.

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, ImageData};

/// A canvas and an `ImageData` of one size, for timing bare `putImageData`s.
struct Blitter {
    canvas: HtmlCanvasElement,
    ctx: CanvasRenderingContext2d,
    image: Option<ImageData>,
}

impl Blitter {
    /// A detached canvas, or `None` without a document or a 2D context.
    fn new() -> Option<Blitter> {
        let canvas: HtmlCanvasElement =
            web_sys::window()?.document()?.create_element("canvas").ok()?.dyn_into().ok()?;
        let ctx = super::canvas::context_2d(&canvas).ok()?;
        Some(Blitter { canvas, ctx, image: None })
    }

    /// One `putImageData` of an `ImageData` of `pixmap`'s size (made, with the canvas's size, when
    /// the size changes: the first, untimed blit of a size).
    fn blit(&mut self, pixmap: &tiny_skia::Pixmap) {
        let (w, h) = (pixmap.width(), pixmap.height());
        if self.image.as_ref().map(|i| (i.width(), i.height())) != Some((w, h)) {
            self.canvas.set_width(w);
            self.canvas.set_height(h);
            self.image = ImageData::new_with_sw(w, h).ok();
        }
        if let Some(image) = &self.image {
            let _ = self.ctx.put_image_data(image, 0.0, 0.0);
        }
    }
}

/// Runs the suite (up to 1M particles), or only its render cases (100,000 particles, and the
/// page's map zoomed) if `render_only`, and writes its lines into `out`; returns them too.
#[wasm_bindgen(js_name = runBenchmarks)]
pub fn run_benchmarks(out: &web_sys::HtmlElement, render_only: bool) -> String {
    let performance = web_sys::window().and_then(|w| w.performance());
    let now_ms = move || performance.as_ref().map_or(0.0, |p| p.now());
    let mut all = String::new();
    let mut say = |line: String| {
        all.push_str(&line);
        all.push('\n');
        out.set_text_content(Some(&all));
    };
    // The floor: a bare putImageData, or (no 2D context) the copy before it.
    let mut blitter = Blitter::new();
    let has_canvas = blitter.is_some();
    let mut put = |pm: &tiny_skia::Pixmap| {
        if let Some(b) = blitter.as_mut() {
            b.blit(pm);
        }
    };
    let mut buffer = Vec::new();
    let mut copy = sonarmap_bench::copy_floor(&mut buffer);
    let mut floor = if has_canvas {
        sonarmap_bench::Floor { name: "putImageData", blit: &mut put }
    } else {
        sonarmap_bench::Floor { name: "memcpy", blit: &mut copy }
    };
    if render_only {
        sonarmap_bench::run_render(&now_ms, &[100_000], &mut floor, &mut say);
    } else {
        sonarmap_bench::run_with(&now_ms, sonarmap_bench::Size::Standard, &mut floor, &mut say);
    }
    let _ = out.unchecked_ref::<web_sys::Element>().set_attribute("data-done", "true");
    all
}

/// The floor of a large file's load: reads `file` in the worker's slices and decodes it with
/// the decoder settings `config` (`key=value` words), as the load's worker does, keeping
/// nothing (no batch, no clustering, no page). Returns the milliseconds it took. Run in a
/// worker (`www/worker.js` with `floor: true`), like the load it is the floor of.
#[wasm_bindgen(js_name = decodeFloor)]
pub async fn decode_floor(file: web_sys::Blob, config: String) -> Result<f64, JsError> {
    let config = sonarmap_core::decode::DecoderConfig::from_words(&config).map_err(|e| JsError::new(&e.to_string()))?;
    let t0 = js_sys::Date::now();
    let mut loader = sonarmap_core::loader::Loader::new(config);
    let mut slices = super::loading::Slices::new(file)?;
    while let Some(slice) = slices.next().await? {
        loader.push(&slice).map_err(|e| JsError::new(&e.to_string()))?;
        drop(loader.take_batch());
    }
    loader.finish().map_err(|e| JsError::new(&e.to_string()))?;
    drop(loader.take_batch());
    Ok(js_sys::Date::now() - t0)
}
