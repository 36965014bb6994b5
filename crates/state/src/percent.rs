//! Percent-encoding of the values in the page's query string (a scene's JSON travels in a
//! share link). Decoding is the `percent-encoding` crate's (behind a strict check); encoding is
//! the few lines below, because the crate's encoder carries a 768-byte table of `%XX` strings
//! and its formatting machinery into the page (0.4 kB of its gzipped weight, which is held to a
//! budget), and the tests hold the two to each other.
//!
//! Encoding escapes everything but the unreserved characters `A–Z a–z 0–9 - _ . ~`. Decoding
//! is strict where the crate is lenient: every `%` must start a two-hex-digit escape and the
//! result must be UTF-8, or the value is refused. A link whose escapes are damaged (cut short
//! by a chat program, `%zz`, a stray `%`) then says so, rather than handing a garbled scene to
//! the JSON reader or a number to the wrong control.

use std::fmt;

use percent_encoding::percent_decode_str;

/// Whether [`encode`] keeps a byte as it is: the unreserved characters of RFC 3986.
fn unreserved(b: u8) -> bool {
    b.is_ascii_alphanumeric() || matches!(b, b'-' | b'_' | b'.' | b'~')
}

/// Why a value could not be decoded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PercentError {
    /// A `%` not followed by two hexadecimal digits: what follows it (up to two characters).
    BadEscape(String),
    /// The escapes decode to bytes that are not UTF-8 text.
    NotUtf8,
}

impl fmt::Display for PercentError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PercentError::BadEscape(rest) => write!(f, "`%{rest}` is not a % escape (two hex digits)"),
            PercentError::NotUtf8 => f.write_str("its % escapes are not UTF-8 text"),
        }
    }
}

impl std::error::Error for PercentError {}

/// Percent-encodes everything but unreserved characters (uppercase hex, as browsers write).
pub fn encode(s: &str) -> String {
    const HEX: &[u8; 16] = b"0123456789ABCDEF";
    let mut out = String::with_capacity(s.len());
    for &b in s.as_bytes() {
        if unreserved(b) {
            out.push(char::from(b));
        } else {
            out.extend(['%', char::from(HEX[usize::from(b >> 4)]), char::from(HEX[usize::from(b & 15)])]);
        }
    }
    out
}

/// Undoes [`encode`] (and any well-formed `%XX`); refuses a malformed escape or bytes that are
/// not UTF-8.
pub fn decode(s: &str) -> Result<String, PercentError> {
    let b = s.as_bytes();
    for (k, _) in b.iter().enumerate().filter(|(_, &c)| c == b'%') {
        let hex = b.get(k + 1..k + 3).filter(|h| h.iter().all(u8::is_ascii_hexdigit));
        if hex.is_none() {
            // Up to two characters after the `%`, cut on a character boundary.
            let mut end = (k + 3).min(s.len());
            while !s.is_char_boundary(end) {
                end -= 1;
            }
            return Err(PercentError::BadEscape(s[k + 1..end].to_string()));
        }
    }
    percent_decode_str(s).decode_utf8().map(|c| c.into_owned()).map_err(|_| PercentError::NotUtf8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn malformed_escapes_are_refused_and_say_which() {
        for (bad, rest) in [("%+5", "+5"), ("%", ""), ("%4", "4"), ("%zz", "zz"), ("a%4g", "4g"), ("100%", "")] {
            assert_eq!(decode(bad), Err(PercentError::BadEscape(rest.into())), "{bad}");
        }
        // A `%` before a multi-byte character is cut on a character boundary, not a byte.
        assert_eq!(decode("%é"), Err(PercentError::BadEscape("é".into())));
        assert_eq!(decode("%C3"), Err(PercentError::NotUtf8), "half of é");
        assert_eq!(decode("%FF%FE"), Err(PercentError::NotUtf8));
    }

    #[test]
    fn escapes_decode_and_everything_round_trips() {
        assert_eq!(decode("caf%C3%A9"), Ok("café".into()));
        assert_eq!(decode("caf%c3%a9"), Ok("café".into()), "lowercase hex too");
        assert_eq!(decode("plain-text_1.0~"), Ok("plain-text_1.0~".into()));
        assert_eq!(encode("a b&c=d%e+f/é"), "a%20b%26c%3Dd%25e%2Bf%2F%C3%A9");
        for s in ["", "%", "%+5", "%4", "%zz", "100 %", "{\"name\":\"desk & co\"}", "a+b", "é€😀", "\u{0}\n\t"] {
            let e = encode(s);
            assert!(e.bytes().all(|c| c.is_ascii_alphanumeric() || b"-_.~%".contains(&c)), "{e}");
            assert_eq!(decode(&e).as_deref(), Ok(s), "{s:?} → {e}");
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    proptest::proptest! {
        /// Any text survives; any input decodes or is refused, never panics, and what decodes
        /// encodes back to something that decodes the same.
        #[test]
        fn any_text_round_trips(s in ".*", raw in "[%0-9a-fA-Fz+ é]{0,12}") {
            // The encoder writes what the crate's would, byte for byte.
            use percent_encoding::{utf8_percent_encode, AsciiSet, NON_ALPHANUMERIC};
            const ESCAPED: &AsciiSet = &NON_ALPHANUMERIC.remove(b'-').remove(b'_').remove(b'.').remove(b'~');
            proptest::prop_assert_eq!(encode(&s), utf8_percent_encode(&s, ESCAPED).to_string());
            proptest::prop_assert_eq!(decode(&encode(&s)), Ok(s));
            if let Ok(d) = decode(&raw) {
                proptest::prop_assert_eq!(decode(&encode(&d)), Ok(d));
            }
        }
    }
}
