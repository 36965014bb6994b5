//! Splits a byte stream into lines (or records, for dialects that end them with `.`, `#` or `;`),
//! wherever the chunk boundaries fall.
//!
//! Bytes arrive in arbitrary chunks (a serial port, a file read in blocks); a line may be split
//! anywhere, even between `\r` and `\n`. The framer keeps the partial line between pushes, counts
//! lines from 1, strips one trailing `\r`, and bounds its buffer: a line longer than the limit is
//! cut, flagged as over-long, and framing resumes at the next newline, so garbage without a
//! terminator can never grow memory without bound.

/// A complete line handed out by [`LineFramer`].
#[derive(Debug, PartialEq, Eq)]
pub struct Line<'a> {
    /// 1-based line number in the stream.
    pub number: u64,
    /// The line's bytes without the terminator (at most the framer's limit).
    pub bytes: &'a [u8],
    /// How many bytes past the limit were dropped from this line (0 for a normal line).
    pub dropped: u64,
}

/// The first `\n` in `s` (see [`find_byte`]).
fn find_newline(s: &[u8]) -> Option<usize> {
    find_byte(s, b'\n')
}

/// The first `byte` in `s`, eight bytes at a time: a word XORed with `byte` in every lane has a
/// zero byte where it had `byte`, and `(w - 0x01…) & !w & 0x80…` is non-zero exactly when some
/// byte of `w` is zero (the lowest set bit marks the first). A third of decoding a file went to
/// finding its newlines one byte at a time.
pub(crate) fn find_byte(s: &[u8], byte: u8) -> Option<usize> {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGHS: u64 = 0x8080_8080_8080_8080;
    let mut words = s.chunks_exact(8);
    let mut at = 0;
    for word in &mut words {
        let mut bytes = [0u8; 8];
        bytes.copy_from_slice(word);
        let w = u64::from_le_bytes(bytes) ^ (ONES * u64::from(byte));
        let zero = w.wrapping_sub(ONES) & !w & HIGHS;
        if zero != 0 {
            return Some(at + (zero.trailing_zeros() / 8) as usize);
        }
        at += 8;
    }
    words.remainder().iter().position(|&b| b == byte).map(|k| at + k)
}

/// Incremental line splitter. See the module docs.
#[derive(Clone, Debug)]
pub struct LineFramer {
    buf: Vec<u8>,
    /// Bytes that end a record besides `\n`.
    extra: Vec<u8>,
    max_len: usize,
    dropped: u64,
    next_number: u64,
}

/// The default longest line kept whole, in bytes. Real records are a few dozen bytes.
pub const DEFAULT_MAX_LINE: usize = 4096;

impl Default for LineFramer {
    fn default() -> Self {
        Self::new(DEFAULT_MAX_LINE)
    }
}

impl LineFramer {
    /// A framer that keeps at most `max_len` bytes of any one line (at least 1).
    pub fn new(max_len: usize) -> Self {
        LineFramer { buf: Vec::new(), extra: Vec::new(), max_len: max_len.max(1), dropped: 0, next_number: 1 }
    }

    /// A framer that also ends records at each byte of `extra` (e.g. `b"."`).
    pub fn with_terminators(max_len: usize, extra: &[u8]) -> Self {
        LineFramer { extra: extra.to_vec(), ..Self::new(max_len) }
    }

    /// Feeds `bytes`, calling `on_line` for every line they complete.
    pub fn push(&mut self, bytes: &[u8], mut on_line: impl FnMut(Line<'_>)) {
        let mut rest = bytes;
        let extra = std::mem::take(&mut self.extra);
        let end_of_line = |s: &[u8]| {
            if extra.is_empty() {
                find_newline(s)
            } else {
                s.iter().position(|&b| b == b'\n' || extra.contains(&b))
            }
        };
        while let Some(pos) = end_of_line(rest) {
            if self.buf.is_empty() && self.dropped == 0 && pos <= self.max_len {
                // The whole line is in this chunk: handed out where it lies, not copied.
                let line = &rest[..pos];
                let line = line.strip_suffix(b"\r").unwrap_or(line);
                on_line(Line { number: self.next_number, bytes: line, dropped: 0 });
                self.next_number += 1;
            } else {
                self.take(&rest[..pos]);
                self.emit(&mut on_line);
            }
            rest = &rest[pos + 1..];
        }
        self.take(rest);
        self.extra = extra;
    }

    /// Ends the stream: a last line without a terminator is handed out too.
    pub fn finish(&mut self, mut on_line: impl FnMut(Line<'_>)) {
        if !self.buf.is_empty() || self.dropped > 0 {
            self.emit(&mut on_line);
        }
    }

    /// Bytes held for the line in progress.
    pub fn pending(&self) -> usize {
        self.buf.len()
    }

    /// The number the next completed line will get.
    pub fn next_line_number(&self) -> u64 {
        self.next_number
    }

    fn take(&mut self, part: &[u8]) {
        let room = self.max_len.saturating_sub(self.buf.len());
        let kept = part.len().min(room);
        self.buf.extend_from_slice(&part[..kept]);
        self.dropped += (part.len() - kept) as u64;
    }

    fn emit(&mut self, on_line: &mut impl FnMut(Line<'_>)) {
        let mut end = self.buf.len();
        // A CR right before the LF is part of the terminator (only when nothing was cut off,
        // otherwise the CR we hold is not the line's last byte).
        if self.dropped == 0 && end > 0 && self.buf[end - 1] == b'\r' {
            end -= 1;
        }
        on_line(Line { number: self.next_number, bytes: &self.buf[..end], dropped: self.dropped });
        self.next_number += 1;
        self.buf.clear();
        self.dropped = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn newlines_are_found_wherever_they_are() {
        for len in 0..40 {
            for nl in 0..=len {
                let mut s: Vec<u8> = (0..len).map(|i| b"ab\x0b\t,9\xff\x8a"[i % 8]).collect();
                if nl < len {
                    s[nl] = b'\n';
                }
                let want = s.iter().position(|&b| b == b'\n');
                assert_eq!(find_newline(&s), want, "{s:?}");
            }
        }
        assert_eq!(find_newline(b"\x0b\x0b\x0b\x0b\x0b\x0b\x0b\n"), Some(7));
    }

    fn lines(framer: &mut LineFramer, chunks: &[&[u8]]) -> Vec<(u64, String, u64)> {
        let mut out = Vec::new();
        for c in chunks {
            framer.push(c, |l| out.push((l.number, String::from_utf8_lossy(l.bytes).into(), l.dropped)));
        }
        framer.finish(|l| out.push((l.number, String::from_utf8_lossy(l.bytes).into(), l.dropped)));
        out
    }

    #[test]
    fn splits_lf_and_crlf_across_chunks() {
        let mut f = LineFramer::default();
        let got = lines(&mut f, &[b"ab", b"c\r", b"\nde\n", b"\r\n", b"last"]);
        assert_eq!(got, vec![(1, "abc".into(), 0), (2, "de".into(), 0), (3, "".into(), 0), (4, "last".into(), 0)]);
    }

    #[test]
    fn no_trailing_empty_line_after_final_newline() {
        let mut f = LineFramer::default();
        assert_eq!(lines(&mut f, &[b"a\n"]), vec![(1, "a".into(), 0)]);
    }

    #[test]
    fn extra_terminators() {
        let mut f = LineFramer::with_terminators(64, b".");
        let got = lines(&mut f, &[b"15,30.1", b"6,31.\n17,3", b"2."]);
        let texts: Vec<String> = got.into_iter().map(|(_, t, _)| t).collect();
        assert_eq!(texts, vec!["15,30", "16,31", "", "17,32"]);
    }

    #[test]
    fn overlong_line_is_cut_and_framing_resumes() {
        let mut f = LineFramer::new(4);
        let got = lines(&mut f, &[b"123", b"4567", b"89\nok\n"]);
        assert_eq!(got, vec![(1, "1234".into(), 5), (2, "ok".into(), 0)]);
        assert_eq!(f.pending(), 0);
    }
}
