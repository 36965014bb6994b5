//! The in-browser benchmark page (`www/bench.html`): the core's suite ([`sonarmap_bench`]) run in
//! wasm, timed with `performance.now()`, each line written to the page as it is measured.

use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

/// Runs the suite (up to 1M particles), or only its render case of 100,000 particles if
/// `render_only`, and writes its lines into `out`; returns them too.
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
    if render_only {
        sonarmap_bench::run_render(&now_ms, &[100_000], &mut say);
    } else {
        sonarmap_bench::run(&now_ms, sonarmap_bench::Size::Standard, &mut say);
    }
    let _ = out.unchecked_ref::<web_sys::Element>().set_attribute("data-done", "true");
    all
}
