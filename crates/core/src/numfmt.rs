//! Number formatting shared by exports, recordings and map labels.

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
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        let trimmed = s.trim_end_matches('0').trim_end_matches('.').len();
        s.truncate(trimmed);
    }
    if s == "-0" {
        s = "0".into();
    }
    s
}

/// A decimal number read the way `str::parse::<f64>` reads it: the same strings accepted, the
/// same value (the nearest `f64`) returned.
///
/// Why not `parse` itself: in the page it is the only caller of the standard library's float
/// parser, whose code and tables (some 14 kB of the module) the page need not carry, since the
/// browser has a correctly rounded parser of its own. So on wasm32 the text is checked against
/// the standard library's grammar here ([`rust_float_syntax`]) and its value taken from
/// JavaScript's `parseFloat`: both round to nearest, ties to even, so they give the same `f64`
/// (and the CLI, which uses `parse`, the same results as the page).
///
/// ```
/// use sonarmap_core::numfmt::parse_f64;
/// assert_eq!(parse_f64("12.5"), Some(12.5));
/// assert_eq!(parse_f64("-.5e1"), Some(-5.0));
/// assert_eq!(parse_f64("1 "), None);
/// ```
pub fn parse_f64(s: &str) -> Option<f64> {
    // The numbers a rig or a control writes, read here without a call out.
    if let Some(v) = crate::decode::text::plain_decimal(s) {
        return Some(v);
    }
    s.parse().ok()
}

/// What [`rust_float_syntax`] found a string to be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FloatSyntax {
    /// Digits, with an optional sign, point and exponent: `-1.5e3`, `.5`, `2.`.
    Decimal,
    /// `inf` or `infinity`, in any case, with an optional sign.
    Infinity { negative: bool },
    /// `nan`, in any case, with an optional sign.
    NaN,
}

/// Whether `str::parse::<f64>` accepts `s`, and as what: an optional `+` or `-`, then `inf`,
/// `infinity` or `nan` (any case), or digits with an optional `.` (at least one digit on either
/// side of it) and an optional exponent (`e` or `E`, an optional sign, at least one digit).
/// Nothing else: no spaces, no `_`, no hexadecimal. A decimal's grammar is also JavaScript's
/// (`parseFloat` reads such a string whole), which [`parse_f64`] relies on.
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

// Native only: proptest is a native dev-dependency (the page's reader is checked against std in
// the browser by tests/web.rs).
#[cfg(all(test, not(target_arch = "wasm32")))]
mod tests {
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
