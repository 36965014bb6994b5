//! Decoded records in a compact binary form, for crossing from the page's file-reading worker
//! to the page (a `postMessage` with a transferred buffer).
//!
//! A 100 MB log holds millions of readings; structured cloning them as JS objects would cost
//! more than decoding them. A batch is the records one slice of a file produced, in order, plus
//! the decoder's state after it, so the page's [`crate::log::Log`] grows exactly as it would
//! have had it decoded the bytes itself (see [`crate::log::Log::absorb`]). Every length is
//! checked when reading a batch back: a damaged batch is an error, never a panic.
//!
//! Layout (little-endian): `SMB1`, bytes read so far (u64), the stats (11 × u64), the format
//! (u8), the dialect's name, the hello (u8 flag + string), the record count (u64), then each
//! record as a kind byte and its fields. A reading takes 33 bytes.

use std::borrow::Cow;
use std::fmt;

use crate::decode::{BadLine, BadReason, DecodeStats, Dialect, Format, Meta, MetaKind, Record};
use crate::geometry::Point;
use crate::pose::Pose;
use crate::reading::Reading;

const MAGIC: &[u8; 4] = b"SMB1";

/// What one slice of a source decoded to, and the decoder's state after it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Batch {
    /// The records, in the order the decoder gave them.
    pub records: Vec<Record>,
    /// The counts so far (the whole source up to here, every stream of a recording).
    pub stats: DecodeStats,
    /// The data format, once known.
    pub format: Option<Format>,
    /// The dialect being read.
    pub dialect: Dialect,
    /// Our firmware's hello line, once heard.
    pub hello: Option<String>,
    /// Bytes of the source read so far.
    pub bytes_read: u64,
}

/// A batch that could not be read back.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BatchError {
    /// Byte offset where reading failed.
    pub at: usize,
    /// What was wrong there.
    pub why: &'static str,
}

impl fmt::Display for BatchError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "the file reader sent a damaged batch (byte {}: {}); open the file again", self.at, self.why)
    }
}

impl std::error::Error for BatchError {}

impl Batch {
    /// The batch as bytes.
    pub fn encode(&self) -> Vec<u8> {
        let mut w = Vec::with_capacity(64 + self.records.len() * 33);
        w.extend_from_slice(MAGIC);
        put_u64(&mut w, self.bytes_read);
        for v in stats_fields(&self.stats) {
            put_u64(&mut w, v);
        }
        w.push(match self.format {
            None => 0,
            Some(Format::Polar) => 1,
            Some(Format::Cartesian) => 2,
        });
        put_str(&mut w, self.dialect.name());
        put_opt_str(&mut w, self.hello.as_deref());
        put_u64(&mut w, self.records.len() as u64);
        for r in &self.records {
            put_record(&mut w, r);
        }
        w
    }

    /// Reads a batch written by [`Self::encode`].
    pub fn decode(bytes: &[u8]) -> Result<Batch, BatchError> {
        let mut d = Batch::decoding(bytes)?;
        let mut records = Vec::with_capacity(d.count);
        for r in &mut d {
            records.push(r?);
        }
        d.finish()?;
        Ok(Batch { records, ..d.header })
    }

    /// Starts reading the batch `bytes`: its header now, its records one at a time (see
    /// [`Decoding`]), so that a page taking in millions of readings puts them straight into its
    /// log instead of building a vector of records first (that vector was the largest cost of
    /// loading a big file).
    pub fn decoding(bytes: &[u8]) -> Result<Decoding<'_>, BatchError> {
        let mut r = Reader { b: bytes, at: 0 };
        if r.take(4)? != MAGIC {
            return Err(r.fail("not a batch"));
        }
        let bytes_read = r.u64()?;
        let mut s = [0u64; 11];
        for v in &mut s {
            *v = r.u64()?;
        }
        let format = match r.u8()? {
            0 => None,
            1 => Some(Format::Polar),
            2 => Some(Format::Cartesian),
            _ => return Err(r.fail("unknown format")),
        };
        let dialect = Dialect::parse(&r.string()?).map_err(|_| r.fail("unknown dialect"))?;
        let hello = r.opt_string()?;
        let n = r.u64()?;
        // Each record takes at least 2 bytes: a count beyond that is damage, not a reason to
        // reserve gigabytes.
        if n > (bytes.len() as u64) / 2 {
            return Err(r.fail("more records than bytes"));
        }
        let header = Batch { records: Vec::new(), stats: stats_from(s), format, dialect, hello, bytes_read };
        Ok(Decoding { header, count: n as usize, left: n as usize, reader: r })
    }
}

/// A batch being read: its header, then its records as an iterator. A damaged record ends it
/// with an error; [`Decoding::finish`] checks that nothing follows the last record.
pub struct Decoding<'a> {
    /// The batch's header (its `records` empty).
    pub header: Batch,
    /// How many records it holds.
    pub count: usize,
    left: usize,
    reader: Reader<'a>,
}

impl Decoding<'_> {
    /// After the last record: an error if bytes are left over or records are missing.
    pub fn finish(&self) -> Result<(), BatchError> {
        if self.left > 0 {
            return Err(self.reader.fail("records missing"));
        }
        if self.reader.at != self.reader.b.len() {
            return Err(self.reader.fail("bytes after the last record"));
        }
        Ok(())
    }
}

impl Iterator for Decoding<'_> {
    type Item = Result<Record, BatchError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        let r = self.reader.record();
        if r.is_err() {
            // Nothing after damage is read.
            self.left = 0;
        }
        Some(r)
    }
}

fn stats_fields(s: &DecodeStats) -> [u64; 11] {
    [
        s.lines,
        s.blank,
        s.comments,
        s.headers,
        s.readings,
        s.no_echo,
        s.points,
        s.sweep_marks,
        s.bad,
        s.partial_start,
        s.partial_end,
    ]
}

fn stats_from(v: [u64; 11]) -> DecodeStats {
    let [lines, blank, comments, headers, readings, no_echo, points, sweep_marks, bad, partial_start, partial_end] = v;
    DecodeStats {
        lines,
        blank,
        comments,
        headers,
        readings,
        no_echo,
        points,
        sweep_marks,
        bad,
        partial_start,
        partial_end,
    }
}

const META_KINDS: [MetaKind; 7] = [
    MetaKind::Hello,
    MetaKind::Ack,
    MetaKind::DeviceError,
    MetaKind::Banner,
    MetaKind::Comment,
    MetaKind::PartialStart,
    MetaKind::PartialEnd,
];

fn put_u64(w: &mut Vec<u8>, v: u64) {
    w.extend_from_slice(&v.to_le_bytes());
}

fn put_f64(w: &mut Vec<u8>, v: f64) {
    w.extend_from_slice(&v.to_le_bytes());
}

fn put_bytes(w: &mut Vec<u8>, b: &[u8]) {
    put_u64(w, b.len() as u64);
    w.extend_from_slice(b);
}

fn put_str(w: &mut Vec<u8>, s: &str) {
    put_bytes(w, s.as_bytes());
}

fn put_opt_str(w: &mut Vec<u8>, s: Option<&str>) {
    match s {
        None => w.push(0),
        Some(s) => {
            w.push(1);
            put_str(w, s);
        }
    }
}

fn put_format(w: &mut Vec<u8>, f: Format) {
    w.push(if f == Format::Polar { 1 } else { 2 });
}

fn put_record(w: &mut Vec<u8>, r: &Record) {
    match r {
        Record::Reading(x) => {
            w.push(0);
            put_f64(w, x.angle_deg);
            put_f64(w, x.range_cm().unwrap_or(f64::NAN));
            put_f64(w, x.t_ms().unwrap_or(f64::NAN));
            put_u64(w, x.line);
        }
        Record::Point { pos, line } => {
            w.push(1);
            put_f64(w, pos.x);
            put_f64(w, pos.y);
            put_u64(w, *line);
        }
        Record::Tag { label, readings } => {
            w.push(2);
            put_str(w, label);
            put_u64(w, *readings as u64);
        }
        Record::SweepEnd { line, number } => {
            w.push(3);
            put_u64(w, *line);
            match number {
                None => w.push(0),
                Some(n) => {
                    w.push(1);
                    put_u64(w, *n);
                }
            }
        }
        Record::Pose { line, pose } => {
            w.push(4);
            put_u64(w, *line);
            put_f64(w, pose.x);
            put_f64(w, pose.y);
            put_f64(w, pose.heading_deg);
        }
        Record::Meta(m) => {
            w.push(5);
            put_u64(w, m.line);
            w.push(META_KINDS.iter().position(|k| *k == m.kind).unwrap_or(0) as u8);
            put_str(w, &m.text);
        }
        Record::Bad(b) => {
            w.push(6);
            put_u64(w, b.line);
            put_bytes(w, &b.raw);
            match &b.reason {
                BadReason::NotText => w.push(0),
                BadReason::TooLong { dropped } => {
                    w.push(1);
                    put_u64(w, *dropped);
                }
                BadReason::FieldCount { found, dialect } => {
                    w.push(2);
                    put_u64(w, *found as u64);
                    put_str(w, dialect);
                }
                BadReason::NotANumber { field } => {
                    w.push(3);
                    put_str(w, field);
                }
                BadReason::NegativeRange { value } => {
                    w.push(4);
                    put_f64(w, *value);
                }
                BadReason::AngleOutOfRange { value } => {
                    w.push(5);
                    put_f64(w, *value);
                }
                BadReason::UnexpectedHeader { found, expected } => {
                    w.push(6);
                    put_format(w, *found);
                    put_format(w, *expected);
                }
                BadReason::NotARecord { dialect } => {
                    w.push(7);
                    put_str(w, dialect);
                }
            }
        }
    }
}

/// Reads the fields back, refusing anything out of bounds.
struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn fail(&self, why: &'static str) -> BatchError {
        BatchError { at: self.at, why }
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], BatchError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.b.len()).ok_or_else(|| self.fail("cut short"))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u8(&mut self) -> Result<u8, BatchError> {
        Ok(self.take(1)?[0])
    }

    fn u64(&mut self) -> Result<u64, BatchError> {
        let mut a = [0u8; 8];
        a.copy_from_slice(self.take(8)?);
        Ok(u64::from_le_bytes(a))
    }

    fn f64(&mut self) -> Result<f64, BatchError> {
        Ok(f64::from_bits(self.u64()?))
    }

    fn usize(&mut self) -> Result<usize, BatchError> {
        usize::try_from(self.u64()?).map_err(|_| self.fail("a count too large"))
    }

    fn bytes(&mut self) -> Result<Vec<u8>, BatchError> {
        let n = self.usize()?;
        Ok(self.take(n)?.to_vec())
    }

    fn string(&mut self) -> Result<String, BatchError> {
        String::from_utf8(self.bytes()?).map_err(|_| self.fail("text that is not UTF-8"))
    }

    fn opt_string(&mut self) -> Result<Option<String>, BatchError> {
        match self.u8()? {
            0 => Ok(None),
            1 => Ok(Some(self.string()?)),
            _ => Err(self.fail("a bad flag")),
        }
    }

    fn format(&mut self) -> Result<Format, BatchError> {
        match self.u8()? {
            1 => Ok(Format::Polar),
            2 => Ok(Format::Cartesian),
            _ => Err(self.fail("unknown format")),
        }
    }

    fn record(&mut self) -> Result<Record, BatchError> {
        Ok(match self.u8()? {
            0 => {
                let (angle, range, t, line) = (self.f64()?, self.f64()?, self.f64()?, self.u64()?);
                let some = |v: f64| Some(v).filter(|v| !v.is_nan());
                Record::Reading(Reading::new(angle, some(range), line).at(some(t)))
            }
            1 => Record::Point { pos: Point::new(self.f64()?, self.f64()?), line: self.u64()? },
            2 => Record::Tag { label: self.string()?, readings: self.usize()? },
            3 => {
                let line = self.u64()?;
                let number = match self.u8()? {
                    0 => None,
                    1 => Some(self.u64()?),
                    _ => return Err(self.fail("a bad flag")),
                };
                Record::SweepEnd { line, number }
            }
            4 => {
                let line = self.u64()?;
                Record::Pose { line, pose: Pose { x: self.f64()?, y: self.f64()?, heading_deg: self.f64()? } }
            }
            5 => {
                let line = self.u64()?;
                let kind = *META_KINDS.get(self.u8()? as usize).ok_or_else(|| self.fail("unknown kind of note"))?;
                Record::Meta(Meta { line, kind, text: self.string()? })
            }
            6 => {
                let (line, raw) = (self.u64()?, self.bytes()?);
                let reason = match self.u8()? {
                    0 => BadReason::NotText,
                    1 => BadReason::TooLong { dropped: self.u64()? },
                    2 => BadReason::FieldCount { found: self.usize()?, dialect: Cow::Owned(self.string()?) },
                    3 => BadReason::NotANumber { field: self.string()? },
                    4 => BadReason::NegativeRange { value: self.f64()? },
                    5 => BadReason::AngleOutOfRange { value: self.f64()? },
                    6 => BadReason::UnexpectedHeader { found: self.format()?, expected: self.format()? },
                    7 => BadReason::NotARecord { dialect: Cow::Owned(self.string()?) },
                    _ => return Err(self.fail("unknown reason")),
                };
                Record::Bad(BadLine { line, reason, raw })
            }
            _ => return Err(self.fail("unknown kind of record")),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn every_kind() -> Batch {
        let reasons = [
            BadReason::NotText,
            BadReason::TooLong { dropped: 7 },
            BadReason::FieldCount { found: 3, dialect: "angle,distance".into() },
            BadReason::NotANumber { field: "x".into() },
            BadReason::NegativeRange { value: -2.5 },
            BadReason::AngleOutOfRange { value: 400.0 },
            BadReason::UnexpectedHeader { found: Format::Cartesian, expected: Format::Polar },
            BadReason::NotARecord { dialect: "#pose".into() },
        ];
        let mut records = vec![
            Record::Reading(Reading::new(90.0, Some(12.5), 3).at(Some(41.5))),
            Record::Reading(Reading::new(91.0, None, 4)),
            Record::Point { pos: Point::new(-1.0, 2.0), line: 5 },
            Record::Tag { label: "left ✓".into(), readings: 2 },
            Record::SweepEnd { line: 6, number: Some(12) },
            Record::SweepEnd { line: 7, number: None },
            Record::Pose { line: 8, pose: Pose { x: 1.0, y: 2.0, heading_deg: 30.0 } },
        ];
        for (k, kind) in META_KINDS.into_iter().enumerate() {
            records.push(Record::Meta(Meta { line: 9 + k as u64, kind, text: format!("note {k}") }));
        }
        for (k, reason) in reasons.into_iter().enumerate() {
            records.push(Record::Bad(BadLine { line: 20 + k as u64, reason, raw: vec![0, 0xff, b'\n', k as u8] }));
        }
        Batch {
            records,
            stats: stats_from([1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11]),
            format: Some(Format::Cartesian),
            dialect: Dialect::Sonarmap,
            hello: Some("#sonarmap-rig,1.0".into()),
            bytes_read: 123_456,
        }
    }

    #[test]
    fn every_record_kind_round_trips() {
        let b = every_kind();
        assert_eq!(Batch::decode(&b.encode()), Ok(b));
        let empty = Batch::default();
        assert_eq!(Batch::decode(&empty.encode()), Ok(empty));
    }

    #[test]
    fn a_reading_takes_33_bytes() {
        let one = Batch { records: vec![Record::Reading(Reading::new(1.0, Some(2.0), 3))], ..Batch::default() };
        assert_eq!(one.encode().len() - Batch::default().encode().len(), 33);
    }

    #[test]
    fn damaged_batches_are_errors_not_panics() {
        let bytes = every_kind().encode();
        for cut in 0..bytes.len() {
            assert!(Batch::decode(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        let mut flipped = bytes.clone();
        for k in 0..bytes.len() {
            flipped[k] ^= 0xff;
            let _ = Batch::decode(&flipped);
            flipped[k] ^= 0xff;
        }
        let mut longer = bytes;
        longer.push(0);
        let e = Batch::decode(&longer).unwrap_err();
        assert!(e.to_string().contains("after the last record"), "{e}");
    }
}
