//! What the page's module supplies to the crates below it at link time: the decimal reader that
//! `sonarmap_core::numfmt::parse_f64` calls on wasm32 with the core's `host-float` feature
//! (which this crate's manifest turns on). It is the browser's `parseFloat`, correctly rounded
//! like the standard library's parser, whose tables then stay out of the module (see that
//! function's docs for the measured reason and the tests that hold the two to the same bits).

/// JavaScript's `parseFloat` of a string the core has already checked to be a decimal in Rust's
/// grammar (which is also JavaScript's), so the whole string is read.
#[no_mangle]
pub fn sonarmap_host_parse_decimal(s: &str) -> f64 {
    js_sys::parse_float(s)
}
