//! Short, escaped quotes of what a user gave — a file's text, a field, a link's value, a
//! device's name — for messages. A wrong file in Load scene used to print its whole 70 KB into
//! the page (issue 17); every message that quotes input goes through [`excerpt`] instead.

/// Most characters an excerpt shows (escapes included), before its `…`: a line of a message.
pub const EXCERPT_CHARS: usize = 80;

/// At most [`EXCERPT_CHARS`] characters of `text`, then `…` if it was cut. Control characters
/// (`\n`, `\t`, `\r`, `\\` as themselves, others as `\u{001b}`) and the bidirectional
/// overrides that could reorder a message are escaped, so an excerpt is one safe line.
///
/// ```
/// use sonarmap_core::excerpt::excerpt;
/// assert_eq!(excerpt("a\tb\u{1b}"), "a\\tb\\u{001b}");
/// assert_eq!(excerpt(&"x".repeat(70_000)).chars().count(), 81);
/// ```
pub fn excerpt(text: &str) -> String {
    excerpt_to(text, EXCERPT_CHARS)
}

/// [`excerpt`] with room for `most` characters: a whole message that quotes input itself (a
/// JSON reader's, which quotes the bad value whole).
pub fn excerpt_to(text: &str, most: usize) -> String {
    let mut out = Excerpt { text: String::new(), room: most };
    for c in text.chars() {
        let bidi = matches!(c, '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}');
        let done = match c {
            '\\' | '\n' | '\t' | '\r' => out.escape(match c {
                '\n' => 'n',
                '\t' => 't',
                '\r' => 'r',
                _ => '\\',
            }),
            c if c.is_control() || bidi => out.hex('u', u32::from(c), 4),
            c => out.push(c),
        };
        if !done {
            break;
        }
    }
    out.text
}

/// [`excerpt`] of raw bytes (a bad record, a file's start), escaped as
/// [`escape_bytes`](crate::decode::escape_bytes) does: printable ASCII, `\xNN` for the rest.
pub fn excerpt_bytes(bytes: &[u8]) -> String {
    let mut out = Excerpt { text: String::new(), room: EXCERPT_CHARS };
    for &b in bytes {
        let done = match b {
            b'\\' => out.escape('\\'),
            b'\n' => out.escape('n'),
            b'\t' => out.escape('t'),
            b'\r' => out.escape('r'),
            0x20..=0x7e => out.push(char::from(b)),
            _ => out.hex('x', u32::from(b), 2),
        };
        if !done {
            break;
        }
    }
    out.text
}

/// An excerpt being written: what fits in `room` more characters, then `…` (an escape is
/// never cut in half).
struct Excerpt {
    text: String,
    room: usize,
}

impl Excerpt {
    /// Takes room for `width` more characters if there is; else writes the `…`, and false.
    fn fits(&mut self, width: usize) -> bool {
        if width > self.room {
            self.text.push('…');
            self.room = 0;
            return false;
        }
        self.room -= width;
        true
    }

    fn push(&mut self, c: char) -> bool {
        self.fits(1) && {
            self.text.push(c);
            true
        }
    }

    fn escape(&mut self, c: char) -> bool {
        self.fits(2) && {
            self.text.push('\\');
            self.text.push(c);
            true
        }
    }

    /// `\x1f` (`kind` x, 2 digits) or `\u{001b}` (`kind` u, 4 digits).
    fn hex(&mut self, kind: char, v: u32, digits: u32) -> bool {
        let braces = kind == 'u';
        if !self.fits(2 + digits as usize + 2 * usize::from(braces)) {
            return false;
        }
        self.text.push('\\');
        self.text.push(kind);
        if braces {
            self.text.push('{');
        }
        for k in (0..digits).rev() {
            self.text.push(char::from(b"0123456789abcdef"[((v >> (4 * k)) & 15) as usize]));
        }
        if braces {
            self.text.push('}');
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpts_are_short_single_lines() {
        assert_eq!(excerpt("demo"), "demo");
        assert_eq!(excerpt(""), "");
        let long = "Type,Distance0,Distance1\n".repeat(3000);
        let e = excerpt(&long);
        assert!(e.starts_with("Type,Distance0,Distance1\\n") && e.ends_with('…'), "{e}");
        assert!(e.chars().count() <= EXCERPT_CHARS + 1 && !e.contains('\n'));
        assert_eq!(excerpt("a\u{1b}[31m\u{202e}b"), "a\\u{001b}[31m\\u{202e}b");
        assert_eq!(excerpt(&"é".repeat(EXCERPT_CHARS)), "é".repeat(EXCERPT_CHARS));
        // An escape is never cut in half.
        let e = excerpt(&format!("{}\n", "x".repeat(EXCERPT_CHARS - 1)));
        assert_eq!(e, format!("{}…", "x".repeat(EXCERPT_CHARS - 1)));
        assert_eq!(excerpt_to(&"z".repeat(500), 200).chars().count(), 201);
        assert_eq!(excerpt_bytes(b"ab\xff\nc"), "ab\\xff\\nc");
        let e = excerpt_bytes(&[b'y'; 100_000]);
        assert!(e.ends_with('…') && e.chars().count() == EXCERPT_CHARS + 1);
    }
}
