//! What the page's module supplies to the crates below it at link time, on wasm32 with the
//! core's `host-float` feature (which this crate's manifest turns on): the decimal reader that
//! `sonarmap_core::numfmt::parse_f64` calls, the browser's `parseFloat`, correctly rounded like
//! the standard library's parser, whose tables then stay out of the module (see that function's
//! docs for the measured reason and the tests that hold the two to the same bits); and the
//! shortest digits of a float for `sonarmap_core::pretty`'s JSON, the browser's `String(v)`.

/// JavaScript's `parseFloat` of a string the core has already checked to be a decimal in Rust's
/// grammar (which is also JavaScript's), so the whole string is read.
#[no_mangle]
pub fn sonarmap_host_parse_decimal(s: &str) -> f64 {
    js_sys::parse_float(s)
}

/// JavaScript's shortest text of a finite positive number (`String(v)`: the digits serde_json
/// writes, the closest of the shortest that read back; see `floatfmt::shortest_parts`).
#[no_mangle]
pub fn sonarmap_host_shortest(v: f64) -> String {
    js_sys::Number::from(v).to_string_with_radix(10).map(String::from).unwrap_or_default()
}
