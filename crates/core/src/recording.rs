//! The session recording: every byte a rig sent, with its arrival time, independent of parsing.
//!
//! A recording is a line-oriented text file that `sonarmap analyze` and the page's upload read
//! back to exactly the same readings: the decoder settings are in its header, and the bytes are
//! replayed through the decoder chunk by chunk with their times. Format (version 1):
//!
//! ```text
//! # sonarmap recording v1
//! # generator: sonarmap 0.1.0
//! # source: Web Serial, 115200 baud          (any `# key: value` lines: kept as metadata)
//! # decoder: dialect=auto units=cm max-range=400 angle-offset=0 angle-direction=1 …
//! # hello: #sonarmap-rig,1.0,step=1,…        (the rig's hello line, when it sent one)
//! @0 #sonarmap-rig,1.0,step=1\n90,12
//! @41.5 3.4\n91,-\n
//! ```
//!
//! Each `@` line is one chunk as it arrived: the time in ms since the port opened, one space,
//! then the bytes escaped (`\\`, `\t`, `\r`, `\n`, `\xNN`; printable ASCII as is). A chunk line
//! never contains a raw newline, so a recording can be appended to as it grows. A line
//! `!TIME restart` marks a reconnect: the stream starts afresh there (the board resets when the
//! port opens), and replay restarts the decoder.

use std::fmt;

use crate::decode::{escape_bytes, unescape_bytes, DecoderConfig};

/// The first line of every recording.
pub const MAGIC: &str = "# sonarmap recording v";
/// The version this build writes and reads.
pub const VERSION: u32 = 1;

/// A recording in memory.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recording {
    /// `# key: value` metadata lines other than `decoder` (source, started, hello, …), in order.
    pub meta: Vec<(String, String)>,
    /// How the bytes are to be decoded.
    pub config: DecoderConfig,
    /// The chunks: arrival time (ms) and bytes.
    pub chunks: Chunks,
    /// `(chunk index, time)` where the stream restarted (a reconnect): written `!TIME restart`.
    pub restarts: Vec<(usize, f64)>,
}

/// A recording's chunks, their bytes end to end in one buffer: a live day is half a million
/// chunks of a few bytes each, and a buffer of its own per chunk cost four times the bytes.
///
/// A live rig's chunks, once stored elsewhere (the page's IndexedDB), are forgotten here
/// ([`Self::forget_before`]): the rest keep their indices, and the counts stay whole.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Chunks {
    bytes: Vec<u8>,
    /// Each chunk's arrival time (ms).
    times: Vec<f64>,
    /// Where each chunk ends in `bytes`.
    ends: Vec<u32>,
    /// Chunks forgotten at the front, and their bytes.
    first: usize,
    bytes_before: usize,
}

impl Chunks {
    /// How many chunks, forgotten ones included: the index the next one gets.
    pub fn len(&self) -> usize {
        self.first + self.times.len()
    }

    /// True when there is none (and none was forgotten).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Adds a chunk that arrived at `t_ms`.
    pub fn push(&mut self, t_ms: f64, bytes: &[u8]) {
        self.bytes.extend_from_slice(bytes);
        self.times.push(t_ms);
        self.ends.push(self.bytes.len() as u32);
    }

    /// Chunk `i` (at least [`Self::first`]): its time and bytes.
    pub fn get(&self, i: usize) -> (f64, &[u8]) {
        let i = i - self.first;
        let start = i.checked_sub(1).map_or(0, |k| self.ends[k] as usize);
        (self.times[i], &self.bytes[start..self.ends[i] as usize])
    }

    /// Every chunk kept in order, with its time.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (f64, &[u8])> + '_ {
        (self.first..self.len()).map(|i| self.get(i))
    }

    /// Every byte kept, in order.
    pub fn bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// The index of the first chunk kept (0 unless [`Self::forget_before`] forgot some).
    pub fn first(&self) -> usize {
        self.first
    }

    /// Forgets the chunks before index `i` (kept elsewhere); the later ones keep their indices.
    pub fn forget_before(&mut self, i: usize) {
        let k = i.saturating_sub(self.first).min(self.times.len());
        let Some(cut) = k.checked_sub(1).map(|k| self.ends[k]) else { return };
        crate::store::forget_front(&mut self.bytes, cut as usize);
        crate::store::forget_front(&mut self.times, k);
        crate::store::forget_front(&mut self.ends, k);
        for e in &mut self.ends {
            *e -= cut;
        }
        self.first += k;
        self.bytes_before += cut as usize;
    }
}

/// A recording that cannot be read; says where and why.
#[derive(Clone, Debug, PartialEq)]
pub enum RecordingError {
    /// Written by a newer sonarmap.
    NewerVersion(String),
    /// A line that is neither metadata nor a well-formed chunk.
    BadLine {
        /// Its 1-based line number.
        line: usize,
        /// What is wrong with it.
        why: String,
    },
}

impl fmt::Display for RecordingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RecordingError::NewerVersion(v) => write!(
                f,
                "this recording is format v{v}, newer than this sonarmap reads (v{VERSION}): update sonarmap to open it"
            ),
            RecordingError::BadLine { line, why } => write!(f, "recording line {line}: {why}"),
        }
    }
}

impl std::error::Error for RecordingError {}

impl Recording {
    /// An empty recording decoded with `config`.
    pub fn new(config: DecoderConfig) -> Self {
        Recording { config, ..Default::default() }
    }

    /// True when `bytes` start like a recording.
    pub fn is_recording(bytes: &[u8]) -> bool {
        bytes.starts_with(MAGIC.as_bytes())
    }

    /// Adds a chunk that arrived at `t_ms`.
    pub fn push(&mut self, t_ms: f64, bytes: &[u8]) {
        if !bytes.is_empty() {
            self.chunks.push(t_ms, bytes);
        }
    }

    /// Notes a reconnect at `t_ms`: the next chunk starts a new stream (the board resets when
    /// the port opens), so replay restarts the decoder there.
    pub fn push_restart(&mut self, t_ms: f64) {
        self.restarts.push((self.chunks.len(), t_ms));
    }

    /// Sets (or replaces) a metadata value.
    pub fn set_meta(&mut self, key: &str, value: &str) {
        let value = value.replace(['\n', '\r'], " ");
        match self.meta.iter_mut().find(|(k, _)| k == key) {
            Some(slot) => slot.1 = value,
            None => self.meta.push((key.to_string(), value)),
        }
    }

    /// A metadata value.
    pub fn meta(&self, key: &str) -> Option<&str> {
        self.meta.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }

    /// Bytes recorded (forgotten ones included).
    pub fn byte_count(&self) -> usize {
        self.chunks.bytes_before + self.chunks.bytes().len()
    }

    /// All the bytes kept, in order.
    pub fn bytes(&self) -> Vec<u8> {
        self.chunks.bytes().to_vec()
    }

    /// The header lines (everything before the first chunk).
    pub fn header_text(&self) -> String {
        let mut s = format!("{MAGIC}{VERSION}\n# generator: sonarmap {}\n", env!("CARGO_PKG_VERSION"));
        for (k, v) in &self.meta {
            s.push_str(&format!("# {k}: {v}\n"));
        }
        s.push_str(&format!("# decoder: {}\n", self.config.to_words()));
        s
    }

    /// One chunk's line (with its newline), for appending to a stored recording.
    pub fn chunk_line(t_ms: f64, bytes: &[u8]) -> String {
        format!("@{} {}\n", crate::numfmt::fmt_num(t_ms, 3), escape_bytes(bytes))
    }

    /// A restart line (with its newline).
    pub fn restart_line(t_ms: f64) -> String {
        format!("!{} restart\n", crate::numfmt::fmt_num(t_ms, 3))
    }

    /// The whole recording as text.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        self.write_text(&mut |line| s.push_str(line));
        s
    }

    /// The recording's text, a line at a time (the header first): for a caller that hands a
    /// long recording on in pieces rather than as one string (the page's download). Of a
    /// recording whose older chunks were forgotten ([`Chunks::forget_before`]: stored
    /// elsewhere), the chunks kept and the restarts among or after them.
    pub fn write_text(&self, out: &mut dyn FnMut(&str)) {
        out(&self.header_text());
        let first = self.chunks.first();
        let mut restarts = self.restarts.iter().filter(|&&(at, _)| at >= first).peekable();
        for (i, (t, b)) in self.chunks.iter().enumerate() {
            while let Some(&(_, rt)) = restarts.next_if(|&&(at, _)| at <= first + i) {
                out(&Self::restart_line(rt));
            }
            out(&Self::chunk_line(t, b));
        }
        for &(_, rt) in restarts {
            out(&Self::restart_line(rt));
        }
    }

    /// Reads a recording.
    pub fn parse(bytes: &[u8]) -> Result<Recording, RecordingError> {
        let text = String::from_utf8_lossy(bytes);
        let mut rec = Recording::default();
        // Split at `\n` only, as the streaming loader does: `Entry::parse` takes one `\r` off
        // (a CRLF line end). `str::lines` would take a second one off first.
        for (i, line) in text.split_terminator('\n').enumerate() {
            let started = !rec.chunks.is_empty();
            match Entry::parse(i + 1, line, &mut rec, started)? {
                Entry::Chunk(t, data) => rec.chunks.push(t, &data),
                Entry::Restart(t) => rec.restarts.push((rec.chunks.len(), t)),
                Entry::Header => {}
            }
        }
        Ok(rec)
    }
}

/// One line of a recording, read on its own so a recording can be replayed as it streams in
/// (the page's worker reads large files in slices).
#[derive(Clone, Debug, PartialEq)]
pub enum Entry {
    /// A chunk of bytes and its arrival time.
    Chunk(f64, Vec<u8>),
    /// The stream restarted (a reconnect) at this time.
    Restart(f64),
    /// A header, metadata, comment or blank line: applied to the recording's settings, if any.
    Header,
}

impl Entry {
    /// Reads line `n` (1-based) of a recording; header lines update `rec`'s settings and
    /// metadata. Decoder settings once replay has `started` (after the first chunk) are refused.
    pub fn parse(n: usize, line: &str, rec: &mut Recording, started: bool) -> Result<Entry, RecordingError> {
        let bad = |why: &str| RecordingError::BadLine { line: n, why: why.to_string() };
        if n == 1 {
            let v = line.strip_prefix(MAGIC).ok_or_else(|| bad("not a sonarmap recording"))?;
            return match v.trim().parse::<u32>() {
                Ok(VERSION) => Ok(Entry::Header),
                Ok(_) => Err(RecordingError::NewerVersion(v.trim().to_string())),
                Err(_) => Err(bad("unreadable version")),
            };
        }
        let line = line.strip_suffix('\r').unwrap_or(line);
        if line.trim().is_empty() {
            return Ok(Entry::Header);
        }
        if let Some(rest) = line.strip_prefix("# ") {
            let Some((key, value)) = crate::find::split_once(rest, ": ") else { return Ok(Entry::Header) };
            if key == "decoder" {
                if started {
                    return Err(bad("decoder settings must come before the first chunk"));
                }
                for word in value.split_whitespace() {
                    let (k, v) = word.split_once('=').ok_or_else(|| bad("decoder settings are key=value words"))?;
                    rec.config.apply(k, v).map_err(|e| bad(&e.to_string()))?;
                }
            } else if key != "generator" {
                rec.meta.push((key.to_string(), value.to_string()));
            }
            return Ok(Entry::Header);
        }
        if line.starts_with('#') {
            return Ok(Entry::Header);
        }
        if let Some(rest) = line.strip_prefix('!') {
            let t = rest.split_whitespace().next().and_then(crate::numfmt::parse_f64).unwrap_or(0.0);
            return Ok(Entry::Restart(t));
        }
        let rest = line.strip_prefix('@').ok_or_else(|| bad("expected `@TIME BYTES` or a `# key: value` line"))?;
        let (t, data) = rest.split_once(' ').unwrap_or((rest, ""));
        let t = crate::numfmt::parse_f64(t).filter(|t| t.is_finite()).ok_or_else(|| bad("the time is not a number"))?;
        let data = unescape_bytes(data).ok_or_else(|| bad("a malformed \\ escape in the bytes"))?;
        Ok(Entry::Chunk(t, data))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::decode::Dialect;

    #[test]
    fn round_trip() {
        let mut config = DecoderConfig { live: true, ..Default::default() };
        config.apply("dialect", "period").expect("ok");
        let mut r = Recording::new(config);
        r.set_meta("source", "Web Serial, 9600 baud");
        r.push(0.0, b"15,30.16,");
        r.push_restart(5.0);
        r.push(12.25, b"31.\x00\xff\\\n");
        let text = r.to_text();
        assert!(text.starts_with("# sonarmap recording v1\n"));
        assert!(text.contains("@12.25 31.\\x00\\xff\\\\\\n\n"), "{text}");
        let back = Recording::parse(text.as_bytes()).expect("parses");
        assert_eq!(back, r);
        assert_eq!(back.config.dialect, Dialect::Period);
        assert!(back.config.live);
        assert_eq!(back.bytes(), b"15,30.16,31.\x00\xff\\\n");
    }

    /// Found by fuzzing (`recording` target, `regressions/recording/stray-carriage-returns`): a
    /// chunk line ending in `\r\r\n` lost both carriage returns here (`str::lines`, then the
    /// CRLF strip) but only one in the streaming loader, so the page and the CLI disagreed on a
    /// bad line's bytes. One `\r` before the `\n` is the line end; any other is a byte.
    #[test]
    fn only_one_carriage_return_ends_a_line() {
        let r = Recording::parse(b"# sonarmap recording v1\r\n@0 1,2\r\r\n@1 3\r\r\r\n@2 4\r\r").expect("parses");
        let chunks: Vec<&[u8]> = r.chunks.iter().map(|(_, b)| b).collect();
        assert_eq!(chunks, [&b"1,2\r"[..], b"3\r\r", b"4\r"]);
        assert_eq!(Recording::parse(b""), Ok(Recording::default()));
        assert_eq!(Recording::parse(b"# sonarmap recording v1\n\n").map(|r| r.chunks.len()), Ok(0));
    }

    #[test]
    fn errors_name_the_line() {
        let e = Recording::parse(b"# sonarmap recording v1\n@x 12\n").unwrap_err();
        assert_eq!(e.to_string(), "recording line 2: the time is not a number");
        let e = Recording::parse(b"# sonarmap recording v9\n").unwrap_err();
        assert!(e.to_string().contains("newer"), "{e}");
        let e = Recording::parse(b"# sonarmap recording v1\n# decoder: dialect=klingon\n").unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
    }
}
