//! Browser tests of the web shell (wasm-bindgen-test in headless Chromium):
//! `cargo test --target wasm32-unknown-unknown --test web` (scripts/test runs it).
#![cfg(target_arch = "wasm32")]

use sonarmap_core::cluster::Method;
use sonarmap_web::App;
use wasm_bindgen::JsCast;
use wasm_bindgen_test::*;
use web_sys::{Element, Event, HtmlCanvasElement, HtmlInputElement, HtmlSelectElement};

wasm_bindgen_test_configure!(run_in_browser);

fn document() -> web_sys::Document {
    web_sys::window().and_then(|w| w.document()).expect("a document")
}

fn detached_canvas(width: u32, height: u32) -> HtmlCanvasElement {
    let c: HtmlCanvasElement = document().create_element("canvas").expect("canvas").unchecked_into();
    c.set_width(width);
    c.set_height(height);
    c
}

fn cluster_count(app: &App) -> u32 {
    js_sys::Array::from(&app.clusters().expect("clusters")).length()
}

#[wasm_bindgen_test]
fn app_runs_on_a_detached_canvas_and_the_blit_reads_back_exactly() {
    let canvas = detached_canvas(320, 200);
    let app = App::new(canvas.clone()).expect("app");
    let drawn = app.rendered_pixels();
    let read = app.canvas_pixels().expect("read back");
    assert_eq!(drawn.len(), 320 * 200 * 4);
    assert!(read == drawn, "canvas pixels differ from the core's render");
    // The map is not blank: the sensor (white) sits at the bottom centre.
    let distinct: std::collections::HashSet<&[u8]> = read.chunks(4).collect();
    assert!(distinct.len() > 10, "only {} colours", distinct.len());
    assert!(read.chunks(4).all(|p| p[3] == 255), "opaque, straight alpha");
}

#[wasm_bindgen_test]
fn parameters_change_the_clusters_and_bad_values_are_refused() {
    let app = App::new(detached_canvas(200, 120)).expect("app");
    let at10 = cluster_count(&app);
    assert!(at10 >= 5);
    app.set_threshold(1.0).expect("1 cm");
    assert!(cluster_count(&app) > at10);
    app.set_threshold(100.0).expect("100 cm");
    assert!(cluster_count(&app) < at10);
    let err = app.set_threshold(0.0).expect_err("0 is refused");
    let message: String = wasm_bindgen::JsValue::from(err).unchecked_into::<js_sys::Error>().message().into();
    assert!(message.contains("greater than 0"), "{message}");
    app.set_threshold(10.0).expect("10 cm");
    assert!(app.set_min_weight(0.0).is_err());
    assert!(app.set_min_weight(2.5).is_err());
    app.set_min_weight(20.0).expect("20");
    let rows = js_sys::Array::from(&app.clusters().expect("clusters"));
    for row in rows.iter() {
        let w = js_sys::Reflect::get(&row, &"weight".into()).expect("weight").as_f64().expect("number");
        assert!(w >= 20.0);
    }
    assert!(app.set_method("kmeans").is_err());
    app.set_method("linkage").expect("linkage");
    assert_eq!(app.current_params().method(), Method::Linkage);
    assert!(app.status().contains("below minimum weight 20"), "{}", app.status());
}

#[wasm_bindgen_test]
fn resize_sets_the_backing_store_and_redraws() {
    let canvas = detached_canvas(100, 60);
    let app = App::new(canvas.clone()).expect("app");
    app.resize(640, 400, 2.0).expect("resize");
    assert_eq!((canvas.width(), canvas.height()), (640, 400));
    assert_eq!(app.canvas_pixels().expect("pixels"), app.rendered_pixels());
    // A zero-sized (hidden) canvas is not an error.
    app.resize(0, 0, 1.0).expect("hidden canvas");
}

#[wasm_bindgen_test]
fn opening_bytes_replaces_the_source_or_explains_why_not() {
    let app = App::new(detached_canvas(200, 120)).expect("app");
    app.open_bytes("pts.csv", b"x,y\n0,50\n3,50\n100,100\n").expect("x,y opens");
    assert_eq!(cluster_count(&app), 2);
    assert_eq!(app.current_params().method(), Method::Linkage);
    assert!(app.open_bytes("empty.txt", b"# nothing\n").is_err());
    assert_eq!(cluster_count(&app), 2, "a failed open keeps the current map");
}

/// Opening a file replaces the source and keeps the parameters chosen; an x,y file is
/// clustered by linkage meanwhile, and the chosen method comes back with the next log.
#[wasm_bindgen_test]
fn opening_bytes_keeps_the_chosen_parameters() {
    let app = App::new(detached_canvas(200, 120)).expect("app");
    app.set_threshold(20.0).expect("20 cm");
    app.set_min_weight(2.0).expect("2");
    app.open_bytes("pts.csv", b"x,y\n0,50\n3,50\n100,100\n").expect("x,y opens");
    let p = app.current_params();
    assert_eq!((p.method(), p.threshold_cm(), p.min_weight()), (Method::Linkage, 20.0, 2));
    app.open_bytes("walls.txt", b"10,100\n11,100\n12,100\n80,60\n81,60\n82,60\n").expect("opens");
    let p = app.current_params();
    assert_eq!((p.method(), p.threshold_cm(), p.min_weight()), (Method::Sweep, 20.0, 2));
    assert_eq!(cluster_count(&app), 2);
}

fn page_fixture() -> Element {
    let root = document().create_element("div").expect("div");
    // The same ids as www/index.html.
    root.set_inner_html(
        r#"<p id="source"></p>
        <canvas id="map" style="width:400px;height:250px"></canvas>
        <p id="status" role="status"></p><p id="error" hidden></p>
        <input type="range" id="threshold" min="1" max="100" step="0.5">
        <input type="number" id="threshold-number" min="1" max="100" step="0.5">
        <input type="range" id="min-weight" min="1" max="50"><input type="number" id="min-weight-number">
        <select id="method"><option value="sweep">sweep</option><option value="linkage">linkage</option></select>
        <input type="checkbox" id="show-particles"><input type="checkbox" id="show-lines">
        <table><tbody id="clusters-body"></tbody></table>"#,
    );
    document().body().expect("body").append_child(&root).expect("attach");
    root
}

fn input(root: &Element, id: &str) -> HtmlInputElement {
    root.query_selector(&format!("#{id}")).expect("query").expect(id).unchecked_into()
}

fn rows(root: &Element) -> u32 {
    root.query_selector("#clusters-body").expect("q").expect("tbody").child_element_count()
}

fn fire(target: &web_sys::EventTarget, kind: &str) {
    target.dispatch_event(&Event::new(kind).expect("event")).expect("dispatch");
}

#[wasm_bindgen_test]
fn mount_binds_controls_table_and_status() {
    let root = page_fixture();
    let app = App::mount(root.clone()).expect("mount");
    let canvas: HtmlCanvasElement = root.query_selector("#map").expect("q").expect("map").unchecked_into();
    assert_eq!(canvas.width(), (400.0 * web_sys::window().expect("w").device_pixel_ratio()).round() as u32);
    assert_eq!(input(&root, "threshold").value(), "10", "controls start at the session's values");
    assert!(input(&root, "show-lines").checked());
    let start = rows(&root);
    assert_eq!(start, cluster_count(&app));
    let status = root.query_selector("#status").expect("q").expect("status").text_content().unwrap_or_default();
    assert!(status.contains("clusters shown"), "{status}");

    let slider = input(&root, "threshold");
    slider.set_value("1");
    fire(&slider, "input");
    // The table follows at once (the classroom start's minimum weight of 3 hides most of the
    // smaller clusters a 1 cm threshold makes, so the count changes either way).
    assert_ne!(rows(&root), start);
    assert_eq!(rows(&root), cluster_count(&app));
    assert_eq!(input(&root, "threshold-number").value(), "1");

    let number = input(&root, "min-weight-number");
    number.set_value("999");
    fire(&number, "input");
    let error: web_sys::HtmlElement = root.query_selector("#error").expect("q").expect("error").unchecked_into();
    assert!(!error.hidden());
    assert!(error.text_content().unwrap_or_default().contains("from 1 to 50"));
    number.set_value("3");
    fire(&number, "input");
    assert!(error.hidden());
    assert_eq!(input(&root, "min-weight").value(), "3");

    let method: HtmlSelectElement = root.query_selector("#method").expect("q").expect("m").unchecked_into();
    method.set_value("linkage");
    fire(&method, "change");
    assert_eq!(app.current_params().method(), Method::Linkage);

    let before = app.rendered_pixels();
    let lines = input(&root, "show-lines");
    lines.set_checked(false);
    fire(&lines, "change");
    assert!(app.rendered_pixels() != before, "hiding lines redraws");
    drop(app);
    root.remove();
}

/// Resolves in the next animation frame's callbacks, where the page draws what waits.
async fn next_frame() {
    let frame = js_sys::Promise::new(&mut |resolve, _| {
        let _ = web_sys::window().expect("a window").request_animation_frame(&resolve);
    });
    let _ = wasm_bindgen_futures::JsFuture::from(frame).await;
}

/// Moves the threshold slider to `value` and lets the frames that follow draw.
async fn redraw_with_threshold(slider: &HtmlInputElement, value: &str) {
    slider.set_value(value);
    fire(slider, "input");
    next_frame().await;
    next_frame().await;
}

#[wasm_bindgen_test]
async fn a_box_keeps_what_is_typed_into_it_until_it_is_committed() {
    let root = page_fixture();
    let extra = document().create_element("div").expect("div");
    extra.set_inner_html(r#"<input type="number" id="bridge" min="0" max="10" step="1">"#);
    root.append_child(&extra).expect("attach");
    let app = App::mount(root.clone()).expect("mount");
    let (bridge, slider) = (input(&root, "bridge"), input(&root, "threshold"));
    let start = app.current_params().bridge();
    assert_eq!(bridge.value(), start.to_string(), "the box starts at the session's bridge");
    let typed = (start + 1) % 10;
    // Typed, not yet committed (change fires on Enter or leaving the box); then a redraw.
    bridge.focus().expect("focus");
    assert!(bridge.matches(":focus").expect("matches"), "the test page can hold the focus");
    bridge.set_value(&typed.to_string());
    redraw_with_threshold(&slider, "12").await;
    assert_eq!(app.current_params().threshold_cm(), 12.0);
    assert_eq!(bridge.value(), typed.to_string(), "a redraw leaves the box being typed into alone");
    fire(&bridge, "change");
    assert_eq!(app.current_params().bridge(), typed);
    // Out of focus, a box that disagrees with the session is put back by the next redraw.
    bridge.blur().expect("blur");
    bridge.set_value(&((typed + 1) % 10).to_string());
    redraw_with_threshold(&slider, "13").await;
    assert_eq!(bridge.value(), typed.to_string());
    // A focused box showing its committed value takes a value that comes from elsewhere (a
    // session file, a link, the JavaScript API).
    let number = input(&root, "threshold-number");
    number.focus().expect("focus");
    assert_eq!(number.value(), "13");
    app.set_threshold(20.0).expect("a threshold");
    next_frame().await;
    next_frame().await;
    assert_eq!(number.value(), "20");
    drop(app);
    root.remove();
}

/// In the page, floats are read by the browser's `parseFloat` behind the standard library's
/// grammar (`numfmt::parse_f64`); the CLI uses `str::parse`. Both must give the same bits, here
/// on the strings where correctly rounded parsers and sloppy ones part: halfway cases, long
/// digit strings, the edges of the exponent range, and many generated values.
#[wasm_bindgen_test]
fn the_pages_float_reader_gives_the_standard_librarys_bits() {
    let mut cases: Vec<String> = [
        "0",
        "-0",
        "1",
        "0.1",
        "2.5",
        "1e23",
        "8.988465674311579e307",
        "1.7976931348623157e308",
        "1.7976931348623158e308",
        "1.7976931348623159e308",
        "2e308",
        "4.9406564584124654e-324",
        "2.4703282292062327e-324",
        "2.4703282292062328e-324",
        "2.2250738585072011e-308",
        "2.2250738585072012e-308",
        "9007199254740993",
        "9007199254740992.5",
        "0.30000000000000004",
        "123456789012345678901234567890",
        "1.00000000000000011102230246251565404236316680908203125",
        "1.00000000000000011102230246251565404236316680908203124",
        ".5",
        "5.",
        "+7e-3",
        "1E5",
        "inf",
        "-Infinity",
        "NaN",
        "1e",
        "e5",
        ".",
        "1.2.3",
        " 1",
        "0x10",
        "1_000",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    // Generated: mantissas of up to 25 digits at exponents across the whole range.
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        seed
    };
    for _ in 0..20_000 {
        let digits = 1 + (next() % 25) as usize;
        let mantissa: String = (0..digits).map(|_| char::from(b'0' + (next() % 10) as u8)).collect();
        let exponent = (next() % 680) as i64 - 340;
        cases.push(format!("{mantissa}e{exponent}"));
        let cut = (next() as usize) % (digits + 1);
        cases.push(format!("{}.{}", &mantissa[..cut], &mantissa[cut..]));
    }
    for s in &cases {
        let ours = sonarmap_core::numfmt::parse_f64(s).map(f64::to_bits);
        let std = s.parse::<f64>().ok().map(f64::to_bits);
        // NaN's bits may differ; NaN for NaN is agreement.
        let both_nan =
            ours.map(f64::from_bits).is_some_and(f64::is_nan) && std.map(f64::from_bits).is_some_and(f64::is_nan);
        assert!(both_nan || ours == std, "{s:?}: page {ours:?}, std {std:?}");
    }
}

/// In the page, `core::pretty` writes a float with the browser's shortest digits
/// (`String(v)`); the CLI writes them with serde_json. The same text: here the format's edges,
/// a tie between two shortest candidates (serde_json and JavaScript take the even one; Rust's
/// `{}` would not) and the extremes.
#[wasm_bindgen_test]
fn the_pages_json_floats_are_serde_jsons() {
    let cases: [(f64, &str); 14] = [
        (0.0, "0.0"),
        (-0.0, "-0.0"),
        (100.0, "100.0"),
        (0.1, "0.1"),
        (-2.5, "-2.5"),
        (1e-5, "0.00001"),
        (1.5e-7, "1.5e-7"),
        (1e15, "1000000000000000.0"),
        (1e16, "1e+16"),
        (1e21, "1e+21"),
        (1_793_064_517_074_147.2, "1793064517074147.2"),
        (f64::MAX, "1.7976931348623157e+308"),
        (5e-324, "5e-324"),
        (f64::NAN, "null"),
    ];
    for (v, want) in cases {
        assert_eq!(sonarmap_core::pretty::to_string_pretty(&v).as_deref(), Some(want), "{v}");
    }
}
