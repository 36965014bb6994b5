//! Numbers as text, both ways: the formatting shared by exports, recordings and map labels, and
//! the one float reader of the decoder, the decoder settings, recordings and the page's controls.
//!
//! The lowest module of the crate: it uses no other, so everything that reads or writes a
//! number may use it.

pub mod floatfmt;

/// A number with up to `decimals` decimals: trailing zeros and a lone `.` dropped, never `-0`.
///
/// ```
/// use sonarmap_core::numfmt::fmt_num;
/// assert_eq!(fmt_num(12.5, 3), "12.5");
/// assert_eq!(fmt_num(3.0, 3), "3");
/// assert_eq!(fmt_num(-0.0004, 3), "0");
/// assert_eq!(fmt_num(1.23456, 3), "1.235");
/// ```
pub fn fmt_num(v: f64, decimals: usize) -> String {
    #[cfg(not(target_arch = "wasm32"))]
    if let Some(s) = fmt_num_quick(v, decimals) {
        return s;
    }
    fmt_num_library(v, decimals)
}

/// [`fmt_num`] by the library's formatting, trimmed (exact for every value; the quick path
/// hands it what it cannot prove).
fn fmt_num_library(v: f64, decimals: usize) -> String {
    let mut s = floatfmt::fixed(v, decimals);
    if s.contains('.') {
        let trimmed = s.trim_end_matches('0').trim_end_matches('.').len();
        s.truncate(trimmed);
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// [`fmt_num`] without the library's exact float formatting, which costs about a microsecond a
/// number (a CLI table of 40,000 clusters spent 3 % of its run there); `None` where it cannot
/// be sure, and the library decides. Why it is exact: `w = v · 10^decimals` is one correctly
/// rounded product (the power is an exact double), within `|w| · 2⁻⁵³` of the exact product, so
/// where `w`'s fraction is further than that from ½ both round to the same integer, which is
/// what the library prints, digit for digit. Near ½ (ties included, whatever their rule), for
/// `|w| ≥ 2⁵²` and for NaN and infinities it gives up. Native only: the page formats few numbers
/// and keeps its module small.
#[cfg(not(target_arch = "wasm32"))]
fn fmt_num_quick(v: f64, decimals: usize) -> Option<String> {
    use std::fmt::Write;
    let w = (v * POW10.get(decimals)?).abs();
    if w.is_nan() || w >= 4_503_599_627_370_496.0 {
        return None;
    }
    let whole = w.floor();
    let fraction = w - whole; // exact below 2⁵²
    if (fraction - 0.5).abs() <= w * f64::EPSILON {
        return None;
    }
    let n = whole as u64 + u64::from(fraction > 0.5);
    if n == 0 {
        // Never `-0`.
        return Some("0".into());
    }
    let unit = 10u64.pow(decimals as u32);
    let (int, mut frac, mut places) = (n / unit, n % unit, decimals);
    let mut s = String::with_capacity(24);
    if v < 0.0 {
        s.push('-');
    }
    // Writing to a String cannot fail.
    let _ = write!(s, "{int}");
    if frac != 0 {
        while frac % 10 == 0 {
            frac /= 10;
            places -= 1;
        }
        let _ = write!(s, ".{frac:0places$}");
    }
    Some(s)
}

/// A decimal number read the way `str::parse::<f64>` reads it: the same strings accepted, the
/// same value (the nearest `f64`) returned. The numbers a rig or a control writes
/// (`-?digits[.digits]`) take a quick path (the digits and a power of ten, one correctly
/// rounded division); the rest go to `str::parse`, or in the page to its host's reader.
///
/// Why a host reader: the standard library's float parser carries a 128-bit power-of-five
/// table and its code, 13 kB of the page's module that compress poorly (about 10 kB of its
/// gzipped weight), while the browser has a correctly rounded parser of its own. With the
/// feature `host-float` on wasm32 (the page's module, crates/web, turns it on and supplies the
/// reader), a string is checked against the standard library's grammar here
/// ([`rust_float_syntax`]) and its value taken from JavaScript's `parseFloat`: both round to
/// nearest, ties to even, so they give the same `f64`, and the page reads every number to the
/// same bits as the CLI (the web crate's browser tests compare the two on halfway cases, range
/// edges and 40,000 generated strings). The core itself stays free of the browser: the reader
/// is a plain Rust function the page's crate links in.
///
/// ```
/// use sonarmap_core::numfmt::parse_f64;
/// assert_eq!(parse_f64("12.5"), Some(12.5));
/// assert_eq!(parse_f64("-.5e1"), Some(-5.0));
/// assert_eq!(parse_f64("1 "), None);
/// ```
pub fn parse_f64(s: &str) -> Option<f64> {
    if let Some(v) = plain_decimal(s) {
        return Some(v);
    }
    #[cfg(not(all(target_arch = "wasm32", feature = "host-float")))]
    {
        s.parse().ok()
    }
    #[cfg(all(target_arch = "wasm32", feature = "host-float"))]
    {
        match rust_float_syntax(s)? {
            // SAFETY: the page's crate defines this function with exactly this signature (see
            // `host::sonarmap_host_parse_decimal` in crates/web); it reads the string and
            // returns a number, with no other effect.
            FloatSyntax::Decimal => Some(unsafe { sonarmap_host_parse_decimal(s) }),
            FloatSyntax::Infinity { negative } => Some(if negative { f64::NEG_INFINITY } else { f64::INFINITY }),
            FloatSyntax::NaN => Some(f64::NAN),
        }
    }
}

#[cfg(all(target_arch = "wasm32", feature = "host-float"))]
extern "Rust" {
    /// The host's decimal reader (JavaScript's `parseFloat` in the page), for a string that
    /// [`rust_float_syntax`] found to be a decimal. Defined by the crate that turns the feature
    /// `host-float` on; linking fails without it.
    fn sonarmap_host_parse_decimal(s: &str) -> f64;
}

/// The number a rig prints (`-?digits[.digits]`, at most 15 digits), read quickly; `None` for
/// anything else, which the library's parser then reads. The digits as an integer and the power
/// of ten are both exact doubles, so their one division is correctly rounded: the same value
/// `str::parse` gives, at a fraction of its cost (it was a fifth of decoding).
pub(crate) fn plain_decimal(s: &str) -> Option<f64> {
    plain_decimal_bytes(s.as_bytes())
}

/// [`plain_decimal`] of bytes (the decoder reads fields straight from the bytes it framed).
#[inline]
pub(crate) fn plain_decimal_bytes(b: &[u8]) -> Option<f64> {
    let (negative, b) = match b {
        [b'-', rest @ ..] => (true, rest),
        b => (false, b),
    };
    if b.is_empty() || b.len() > 16 {
        return None;
    }
    // One test a byte in the usual case: a digit is a byte less than ten above `0`. The
    // point's place gives the decimals; the length gives the digits.
    let (mut m, mut dot) = (0u64, usize::MAX);
    for (i, &c) in b.iter().enumerate() {
        let d = c.wrapping_sub(b'0');
        if d < 10 {
            m = m * 10 + u64::from(d);
        } else if c == b'.' && dot == usize::MAX {
            dot = i;
        } else {
            return None;
        }
    }
    let (digits, decimals) = if dot == usize::MAX { (b.len(), 0) } else { (b.len() - 1, b.len() - 1 - dot) };
    if digits == 0 || digits > 15 {
        return None;
    }
    let v = m as f64 / POW10[decimals];
    Some(if negative { -v } else { v })
}

/// Powers of ten that doubles hold exactly.
const POW10: [f64; 16] = [1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15];

/// What [`rust_float_syntax`] found a string to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloatSyntax {
    /// Digits, with an optional sign, point and exponent: `-1.5e3`, `.5`, `2.`.
    Decimal,
    /// `inf` or `infinity`, in any case, with an optional sign.
    Infinity {
        /// Written with a `-`.
        negative: bool,
    },
    /// `nan`, in any case, with an optional sign.
    NaN,
}

/// Whether `str::parse::<f64>` accepts `s`, and as what: an optional `+` or `-`, then `inf`,
/// `infinity` or `nan` (any case), or digits with an optional `.` (at least one digit on either
/// side of it) and an optional exponent (`e` or `E`, an optional sign, at least one digit).
/// Nothing else: no spaces, no `_`, no hexadecimal. A decimal's grammar is also JavaScript's
/// (`parseFloat` reads such a string whole).
pub fn rust_float_syntax(s: &str) -> Option<FloatSyntax> {
    let b = s.as_bytes();
    let (negative, b) = match b.first() {
        Some(b'-') => (true, &b[1..]),
        Some(b'+') => (false, &b[1..]),
        _ => (false, b),
    };
    if b.eq_ignore_ascii_case(b"inf") || b.eq_ignore_ascii_case(b"infinity") {
        return Some(FloatSyntax::Infinity { negative });
    }
    if b.eq_ignore_ascii_case(b"nan") {
        return Some(FloatSyntax::NaN);
    }
    let digits = |b: &[u8]| b.iter().take_while(|c| c.is_ascii_digit()).count();
    let whole = digits(b);
    let mut i = whole;
    let mut fraction = 0;
    if b.get(i) == Some(&b'.') {
        fraction = digits(&b[i + 1..]);
        i += 1 + fraction;
    }
    if whole + fraction == 0 {
        return None;
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let exponent = digits(&b[i..]);
        if exponent == 0 {
            return None;
        }
        i += exponent;
    }
    (i == b.len()).then_some(FloatSyntax::Decimal)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn the_quick_reader_agrees_with_the_library() {
        for s in ["0", "-0", "12", "123.4", "-5.25", "0.1", ".5", "5.", "-.5", "999999999999999", "0.00000000000001"] {
            assert_eq!(plain_decimal(s).map(f64::to_bits), s.parse::<f64>().ok().map(f64::to_bits), "{s}");
            assert_eq!(parse_f64(s).map(f64::to_bits), s.parse::<f64>().ok().map(f64::to_bits), "{s}");
        }
        for s in ["", "-", ".", "1.2.3", "1e3", "+5", "1 2", "9999999999999999", "١٢"] {
            assert_eq!(plain_decimal(s), None, "{s}");
        }
        for s in ["1e3", "+5", "9999999999999999", "inf", "-NaN", "1 2", ""] {
            assert_eq!(parse_f64(s).map(f64::to_bits), s.parse::<f64>().ok().map(f64::to_bits), "{s}");
        }
    }

    #[test]
    #[cfg(not(target_arch = "wasm32"))]
    fn the_quick_formatting_agrees_with_the_library_at_the_edges() {
        let mut cases = vec![0.0, -0.0, 0.0005, -0.0005, 0.0004999, -0.0006, 1.0005, 2.675, 1e12, -1e15, 4.5e12];
        cases.extend([0.5, 1.5, 2.5, -2.5, 1e-300, f64::MAX, f64::MIN_POSITIVE, f64::NAN, f64::INFINITY]);
        // Halfway decimals and their neighbours, at every scale the exports use.
        for k in [1u64, 7, 125, 99_999, 123_456_789, 4_503_599_627_370_000] {
            for d in [0usize, 1, 3, 6] {
                let half = (k as f64 + 0.5) / 10f64.powi(d as i32);
                cases.extend([half, f64::from_bits(half.to_bits() + 1), f64::from_bits(half.to_bits() - 1), -half]);
            }
        }
        for &v in &cases {
            for d in 0..=8 {
                assert_eq!(fmt_num(v, d), fmt_num_library(v, d), "{v:e} to {d} decimals");
            }
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// The quick formatting prints what the library prints, at any scale and place.
            #[test]
            fn the_quick_formatting_never_disagrees(m in -1e7f64..1e7, e in -12i32..12, d in 0usize..8, bits in any::<u64>()) {
                let v = m * 10f64.powi(e);
                prop_assert_eq!(fmt_num(v, d), fmt_num_library(v, d), "{:e}", v);
                let w = f64::from_bits(bits);
                prop_assert_eq!(fmt_num(w, d), fmt_num_library(w, d), "{:e}", w);
            }
        }

        proptest! {
            /// Any string of digits, points and signs: the quick reader gives the library's
            /// bits, or leaves it to the library.
            #[test]
            fn the_quick_reader_never_disagrees(s in "-?[0-9.]{0,18}") {
                if let Some(v) = plain_decimal(&s) {
                    prop_assert_eq!(Some(v.to_bits()), s.parse::<f64>().ok().map(f64::to_bits), "{}", s);
                }
            }
        }
    }
}

// Native only: proptest is a native dev-dependency.
#[cfg(all(test, not(target_arch = "wasm32")))]
mod properties {
    use super::*;
    use proptest::prelude::*;

    /// The grammar against the standard library's parser, on strings made of the characters a
    /// number is written with (so that most are near misses).
    fn agrees(s: &str) {
        let std = s.parse::<f64>();
        let ours = rust_float_syntax(s);
        assert_eq!(std.is_ok(), ours.is_some(), "{s:?}: std {std:?}, ours {ours:?}");
        if let (Ok(v), Some(kind)) = (std, ours) {
            match kind {
                FloatSyntax::NaN => assert!(v.is_nan(), "{s:?}"),
                FloatSyntax::Infinity { negative } => {
                    assert_eq!(v, if negative { f64::NEG_INFINITY } else { f64::INFINITY })
                }
                FloatSyntax::Decimal => {}
            }
        }
    }

    #[test]
    fn the_grammar_of_std() {
        for s in [
            "",
            "+",
            "-",
            ".",
            "+.",
            "-.",
            "e",
            "e1",
            ".e1",
            "1e",
            "1e+",
            "1e-",
            "1.",
            ".5",
            "1.e5",
            "1.5E-3",
            "+1",
            "-0",
            "00012",
            "1_0",
            " 1",
            "1 ",
            "0x10",
            "inf",
            "-INF",
            "+Infinity",
            "infinit",
            "infinityy",
            "nan",
            "-NaN",
            "+nan",
            "nan1",
            "1e400",
            "1e-400",
            "--1",
            "+-1",
            "1.2.3",
            "1e5.0",
            "١",
        ] {
            agrees(s);
        }
    }

    proptest! {
        #[test]
        fn the_grammar_of_std_on_near_misses(s in "[-+0-9.eE_ xinfaINFAty]{0,8}") {
            agrees(&s);
        }

        #[test]
        fn printed_numbers_read_back(v in any::<f64>()) {
            let s = format!("{v}");
            prop_assert_eq!(rust_float_syntax(&s).is_some(), true);
            let e = format!("{v:e}");
            prop_assert_eq!(rust_float_syntax(&e).is_some(), true);
        }
    }
}
