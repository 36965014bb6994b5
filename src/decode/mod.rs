//! The push decoder: bytes in, records out.
//!
//! Sans-IO by design: it never sees a port, a file or a `JsValue`. The CLI pushes a file's bytes,
//! the page pushes an upload or (later) serial chunks, the tests push arbitrary splits — all get
//! the same records, whatever the chunk boundaries. A line that is not understood becomes a
//! [`Record::Bad`] carrying its line number, the reason and its raw bytes; decoding goes on with
//! the next line, so the good data around it is kept.

pub mod framer;
pub mod text;

use crate::geometry::Point;
use crate::reading::Reading;
pub use framer::{LineFramer, DEFAULT_MAX_LINE};
use text::LineKind;
pub use text::{BadReason, Format};

/// One decoded unit of a stream.
#[derive(Clone, Debug, PartialEq)]
pub enum Record {
    /// A polar reading (angle and maybe an echo).
    Reading(Reading),
    /// A Cartesian point from an `x,y` file.
    Point {
        /// Position in cm.
        pos: Point,
        /// 1-based source line.
        line: u64,
    },
    /// A line that was not understood.
    Bad(BadLine),
}

/// A rejected line: where, why, and its raw bytes (so nothing the rig sent is lost).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BadLine {
    /// 1-based line number.
    pub line: u64,
    /// Why it was rejected.
    pub reason: BadReason,
    /// The line's bytes as received (without the terminator; cut at the framer's limit).
    #[serde(skip)]
    pub raw: Vec<u8>,
}

impl BadLine {
    /// The raw bytes as printable ASCII, with `\xNN` for anything else; safe to show anywhere.
    pub fn escaped(&self) -> String {
        escape_bytes(&self.raw)
    }
}

/// Renders bytes as printable ASCII with `\\`, `\t`, `\r` and `\xNN` escapes.
pub fn escape_bytes(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len());
    for &b in bytes {
        match b {
            b'\\' => s.push_str("\\\\"),
            b'\t' => s.push_str("\\t"),
            b'\r' => s.push_str("\\r"),
            0x20..=0x7e => s.push(b as char),
            _ => s.push_str(&format!("\\x{b:02x}")),
        }
    }
    s
}

/// Counts of what a decoder has seen, for status lines and summaries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct DecodeStats {
    /// Lines framed so far.
    pub lines: u64,
    /// Blank lines.
    pub blank: u64,
    /// `#` comment lines.
    pub comments: u64,
    /// Header lines.
    pub headers: u64,
    /// Polar readings (with or without echo).
    pub readings: u64,
    /// Polar readings without an echo.
    pub no_echo: u64,
    /// Cartesian points.
    pub points: u64,
    /// Rejected lines.
    pub bad: u64,
}

/// Incremental decoder for the text dialects. See the module docs.
#[derive(Debug, Default)]
pub struct Decoder {
    framer: LineFramer,
    format: Option<Format>,
    stats: DecodeStats,
}

const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

impl Decoder {
    /// A decoder that has seen nothing yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// The data format, once a header or the first data line has decided it.
    pub fn format(&self) -> Option<Format> {
        self.format
    }

    /// What has been decoded so far.
    pub fn stats(&self) -> DecodeStats {
        self.stats
    }

    /// Feeds a chunk of bytes; appends the records it completes to `out`.
    pub fn push(&mut self, bytes: &[u8], out: &mut Vec<Record>) {
        let Decoder {
            framer,
            format,
            stats,
        } = self;
        framer.push(bytes, |line| decode_line(format, stats, line, out));
    }

    /// Ends the stream: a final line without a newline is decoded too.
    pub fn finish(&mut self, out: &mut Vec<Record>) {
        let Decoder {
            framer,
            format,
            stats,
        } = self;
        framer.finish(|line| decode_line(format, stats, line, out));
    }
}

fn decode_line(
    format: &mut Option<Format>,
    stats: &mut DecodeStats,
    line: framer::Line<'_>,
    out: &mut Vec<Record>,
) {
    stats.lines += 1;
    let mut bytes = line.bytes;
    if line.number == 1 {
        bytes = bytes.strip_prefix(UTF8_BOM).unwrap_or(bytes);
    }
    let bad = |stats: &mut DecodeStats, out: &mut Vec<Record>, reason| {
        stats.bad += 1;
        out.push(Record::Bad(BadLine {
            line: line.number,
            reason,
            raw: line.bytes.to_vec(),
        }));
    };
    if line.dropped > 0 {
        return bad(
            stats,
            out,
            BadReason::TooLong {
                dropped: line.dropped,
            },
        );
    }
    let Ok(text) = std::str::from_utf8(bytes) else {
        return bad(stats, out, BadReason::NotText);
    };
    match text::classify(text) {
        LineKind::Blank => stats.blank += 1,
        LineKind::Comment => stats.comments += 1,
        LineKind::Header(found) => match *format {
            None => {
                *format = Some(found);
                stats.headers += 1;
            }
            Some(expected) if expected == found => stats.headers += 1,
            Some(expected) => bad(stats, out, BadReason::UnexpectedHeader { found, expected }),
        },
        LineKind::Pair(a, b) => match *format.get_or_insert(Format::Polar) {
            Format::Polar => match text::polar_reading(a, b) {
                Ok((angle_deg, range_cm)) => {
                    stats.readings += 1;
                    stats.no_echo += u64::from(range_cm.is_none());
                    out.push(Record::Reading(Reading {
                        angle_deg,
                        range_cm,
                        line: line.number,
                    }));
                }
                Err(reason) => bad(stats, out, reason),
            },
            Format::Cartesian => {
                stats.points += 1;
                out.push(Record::Point {
                    pos: Point::new(a, b),
                    line: line.number,
                });
            }
        },
        LineKind::Bad(reason) => bad(stats, out, reason),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode_all(chunks: &[&[u8]]) -> (Vec<Record>, Decoder) {
        let mut d = Decoder::new();
        let mut out = Vec::new();
        for c in chunks {
            d.push(c, &mut out);
        }
        d.finish(&mut out);
        (out, d)
    }

    fn reading(angle_deg: f64, range_cm: Option<f64>, line: u64) -> Record {
        Record::Reading(Reading {
            angle_deg,
            range_cm,
            line,
        })
    }

    #[test]
    fn polar_with_header_comments_crlf_and_no_echo() {
        let (out, d) =
            decode_all(&[b"\xEF\xBB\xBFangle,distance\r\n# rig v1\r\n0,12.5\r\n1,0\r\n\r\n2,13"]);
        assert_eq!(
            out,
            vec![
                reading(0.0, Some(12.5), 3),
                reading(1.0, None, 4),
                reading(2.0, Some(13.0), 6)
            ]
        );
        assert_eq!(d.format(), Some(Format::Polar));
        let s = d.stats();
        assert_eq!(
            (s.lines, s.headers, s.comments, s.blank, s.readings, s.no_echo, s.bad),
            (6, 1, 1, 1, 3, 1, 0)
        );
    }

    #[test]
    fn headerless_is_polar() {
        let (out, d) = decode_all(&[b"10,20\n"]);
        assert_eq!(out, vec![reading(10.0, Some(20.0), 1)]);
        assert_eq!(d.format(), Some(Format::Polar));
    }

    #[test]
    fn cartesian_needs_its_header() {
        let (out, d) = decode_all(&[b"x,y\n1.5,-2\n"]);
        assert_eq!(
            out,
            vec![Record::Point {
                pos: Point::new(1.5, -2.0),
                line: 2
            }]
        );
        assert_eq!(d.format(), Some(Format::Cartesian));
        assert_eq!(d.stats().points, 1);
    }

    #[test]
    fn bad_lines_are_reported_and_the_rest_kept() {
        let (out, d) =
            decode_all(&[b"angle,distance\n0,10\ngarbage\n\xff\xfe,1\n2,-4\nx,y\n3,11\n"]);
        let bad: Vec<(u64, String)> = out
            .iter()
            .filter_map(|r| match r {
                Record::Bad(b) => Some((b.line, b.escaped())),
                _ => None,
            })
            .collect();
        assert_eq!(
            bad,
            vec![
                (3, "garbage".into()),
                (4, "\\xff\\xfe,1".into()),
                (5, "2,-4".into()),
                (6, "x,y".into())
            ]
        );
        assert_eq!(d.stats().readings, 2);
        assert_eq!(d.stats().bad, 4);
    }

    #[test]
    fn overlong_line_is_one_bad_record() {
        let mut big = vec![b'7'; DEFAULT_MAX_LINE + 100];
        big.extend_from_slice(b"\n5,6\n");
        let (out, _) = decode_all(&[&big]);
        assert!(
            matches!(&out[0], Record::Bad(b) if b.reason == BadReason::TooLong { dropped: 100 } && b.raw.len() == DEFAULT_MAX_LINE)
        );
        assert_eq!(out[1], reading(5.0, Some(6.0), 2));
    }

    #[test]
    fn escape_is_printable() {
        assert_eq!(escape_bytes(b"a\\b\t\r\x00\x7f"), "a\\\\b\\t\\r\\x00\\x7f");
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        fn sample_log() -> impl Strategy<Value = Vec<u8>> {
            let line = prop_oneof![
                (0u32..=180, 0u32..4000).prop_map(|(a, d)| format!("{a},{}.{}", d / 10, d % 10)),
                Just("# comment".to_string()),
                Just(String::new()),
                Just("angle,distance".to_string()),
                "[ -~]{0,12}",
            ];
            (proptest::collection::vec(line, 0..40), any::<bool>())
                .prop_map(|(lines, crlf)| lines.join(if crlf { "\r\n" } else { "\n" }).into_bytes())
        }

        proptest! {
            /// Wherever the chunk boundaries fall, the records are the same.
            #[test]
            fn chunk_split_invariance(bytes in sample_log(), cuts in proptest::collection::vec(any::<prop::sample::Index>(), 0..8)) {
                let (whole, _) = decode_all(&[&bytes]);
                let mut points: Vec<usize> = cuts.iter().map(|i| i.index(bytes.len() + 1)).collect();
                points.sort_unstable();
                let mut chunks: Vec<&[u8]> = Vec::new();
                let mut start = 0;
                for p in points {
                    chunks.push(&bytes[start..p]);
                    start = p;
                }
                chunks.push(&bytes[start..]);
                let (split, _) = decode_all(&chunks);
                prop_assert_eq!(whole, split);
            }

            /// Every line is accounted for: blank, comment, header, reading or bad.
            #[test]
            fn every_line_is_counted(bytes in sample_log()) {
                let (_, d) = decode_all(&[&bytes]);
                let s = d.stats();
                prop_assert_eq!(s.lines, s.blank + s.comments + s.headers + s.readings + s.points + s.bad);
            }
        }
    }
}
