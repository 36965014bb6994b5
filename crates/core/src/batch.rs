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
//! (u8), the dialect's name, the hello (u8 flag + string), the item count (u64), then each item
//! as a kind byte and its fields: a record, or a *run* of readings on consecutive lines without
//! times whose values are small (see [`crate::store`]), which takes 4 bytes a reading in the
//! store's own form, so the worker writes it and the page appends it with no value read or
//! checked (a reading on its own takes 33 bytes).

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
        let mut e = Encoder::default();
        for r in &self.records {
            e.put(r);
        }
        e.take(self)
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
        Ok(Decoding { header, count: n as usize, left: n as usize, reader: r, run: None })
    }
}

/// A batch being read: its header, then its records as an iterator (or its items, runs of
/// readings whole: [`Decoding::next_item`]). A damaged record ends it with an error;
/// [`Decoding::finish`] checks that nothing follows the last record.
pub struct Decoding<'a> {
    /// The batch's header (its `records` empty).
    pub header: Batch,
    /// How many items (records and runs of readings) it holds.
    pub count: usize,
    left: usize,
    reader: Reader<'a>,
    /// What is left of a run the record iterator is handing out: the next line, the pairs.
    run: Option<(u64, &'a [u8])>,
}

/// One item of a batch.
#[derive(Debug, PartialEq)]
pub enum Item<'a> {
    /// A record.
    Record(Record),
    /// Readings on consecutive lines from `first_line`, without times, as small pairs (4 bytes
    /// each: see [`crate::store::Readings`]).
    Run {
        /// The first reading's line.
        first_line: u64,
        /// The pairs, 4 bytes each.
        pairs: &'a [u8],
    },
}

impl<'a> Decoding<'a> {
    /// The next item, or `None` after the last (or after damage, which it reports once).
    pub fn next_item(&mut self) -> Option<Result<Item<'a>, BatchError>> {
        if self.left == 0 {
            return None;
        }
        self.left -= 1;
        let item = self.reader.item();
        if item.is_err() {
            // Nothing after damage is read.
            self.left = 0;
        }
        Some(item)
    }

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
        loop {
            if let Some((line, pairs)) = self.run.take() {
                if let Some((pair, rest)) = pairs.split_first_chunk::<4>() {
                    let (a, b) = crate::store::small_values([
                        u16::from_le_bytes([pair[0], pair[1]]),
                        u16::from_le_bytes([pair[2], pair[3]]),
                    ]);
                    self.run = Some((line + 1, rest));
                    return Some(Ok(Record::Reading(Reading::new(a, Some(b).filter(|b| !b.is_nan()), line))));
                }
            }
            match self.next_item()? {
                Ok(Item::Record(r)) => return Some(Ok(r)),
                Ok(Item::Run { first_line, pairs }) => self.run = Some((first_line, pairs)),
                Err(e) => return Some(Err(e)),
            }
        }
    }
}

/// The item kind of a run of readings.
const RUN: u8 = 7;

/// A batch's records written in their wire form as they come (a large file's reader decodes
/// straight into one: [`crate::loader::Loader::encoding`]), then the batch's header before them
/// ([`Self::take`]). [`Batch::encode`] goes through it too, so both give the same bytes.
#[derive(Debug, Default)]
pub struct Encoder {
    /// The items so far.
    body: Vec<u8>,
    items: u64,
    /// The run of readings being written, if the last record was one of it.
    run: Option<Run>,
}

/// A run of readings being written: where its count goes, the line its next reading must be on
/// and its length so far.
#[derive(Debug)]
struct Run {
    count_at: usize,
    next_line: u64,
    len: u64,
}

impl Encoder {
    /// Writes `r`: a reading without time whose values are small joins the run of readings on
    /// consecutive lines (4 bytes in the store's own form), anything else is an item of its own.
    pub fn put(&mut self, r: &Record) {
        match r {
            Record::Reading(x) => self.put_reading(x),
            other => {
                self.close_run();
                put_record(&mut self.body, other);
                self.items += 1;
            }
        }
    }

    fn put_reading(&mut self, x: &Reading) {
        let small = if x.t_ms().is_none() { crate::store::small_of(x.angle_deg, x.range_cm()) } else { None };
        let Some([a, b]) = small else {
            self.close_run();
            put_record(&mut self.body, &Record::Reading(*x));
            self.items += 1;
            return;
        };
        if self.run.as_ref().map_or(true, |run| run.next_line != x.line) {
            self.close_run();
            self.body.push(RUN);
            let count_at = self.body.len();
            put_u64(&mut self.body, 0);
            put_u64(&mut self.body, x.line);
            self.items += 1;
            self.run = Some(Run { count_at, next_line: x.line, len: 0 });
        }
        let [a0, a1] = a.to_le_bytes();
        let [b0, b1] = b.to_le_bytes();
        self.body.extend_from_slice(&[a0, a1, b0, b1]);
        if let Some(run) = &mut self.run {
            run.next_line += 1;
            run.len += 1;
        }
    }

    fn close_run(&mut self) {
        if let Some(run) = self.run.take() {
            self.body[run.count_at..run.count_at + 8].copy_from_slice(&run.len.to_le_bytes());
        }
    }

    /// The batch's bytes: the header of `state` (its records are not read: those written here
    /// are the batch's), then the items written since the last call, which start over.
    pub fn take(&mut self, state: &Batch) -> Vec<u8> {
        self.close_run();
        let mut w = Vec::with_capacity(160 + self.body.len());
        w.extend_from_slice(MAGIC);
        put_u64(&mut w, state.bytes_read);
        for v in stats_fields(&state.stats) {
            put_u64(&mut w, v);
        }
        w.push(match state.format {
            None => 0,
            Some(Format::Polar) => 1,
            Some(Format::Cartesian) => 2,
        });
        put_str(&mut w, state.dialect.name());
        put_opt_str(&mut w, state.hello.as_deref());
        put_u64(&mut w, self.items);
        w.extend_from_slice(&self.body);
        self.body.clear();
        self.items = 0;
        w
    }
}

impl crate::decode::Sink for Encoder {
    fn record(&mut self, r: Record) {
        self.put(&r);
    }

    fn reading(&mut self, r: Reading) {
        self.put_reading(&r);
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

    fn item(&mut self) -> Result<Item<'a>, BatchError> {
        if self.b.get(self.at) != Some(&RUN) {
            return self.record().map(Item::Record);
        }
        self.at += 1;
        let n = self.usize()?;
        let first_line = self.u64()?;
        let len = n.checked_mul(4).ok_or_else(|| self.fail("a count too large"))?;
        Ok(Item::Run { first_line, pairs: self.take(len)? })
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
    fn a_timed_reading_takes_33_bytes_and_a_run_4_a_reading() {
        let size = |records: Vec<Record>| {
            Batch { records, ..Batch::default() }.encode().len() - Batch::default().encode().len()
        };
        assert_eq!(size(vec![Record::Reading(Reading::new(1.0, Some(2.0), 3).at(Some(5.0)))]), 33);
        let run: Vec<Record> = (0..1000u32)
            .map(|i| Record::Reading(Reading::new(f64::from(i % 181), Some(50.25), 3 + u64::from(i))))
            .collect();
        assert_eq!(size(run), 17 + 4 * 1000);
    }

    /// Runs break where a reading has a time, a value that is not small, or a line out of step,
    /// and come back whole, bit for bit, through both readers.
    #[test]
    fn runs_break_where_they_must_and_read_back_exactly() {
        let r = |a: f64, d: Option<f64>, line: u64| Record::Reading(Reading::new(a, d, line));
        let records = vec![
            r(0.0, Some(10.5), 2),
            r(1.0, None, 3),
            r(2.0, Some(12.345), 4),
            r(3.0, Some(13.0), 5),
            Record::SweepEnd { line: 6, number: None },
            r(4.0, Some(14.0), 8),
            Record::Reading(Reading::new(5.0, Some(15.0), 9).at(Some(1.0))),
            r(-6.5, Some(655.34), 10),
            r(7.0, Some(655.35), 11),
        ];
        let b = Batch { records, ..Batch::default() };
        let bytes = b.encode();
        assert_eq!(Batch::decode(&bytes), Ok(b.clone()));
        let mut d = Batch::decoding(&bytes).expect("a batch");
        let mut kinds = Vec::new();
        while let Some(item) = d.next_item() {
            kinds.push(match item.expect("whole") {
                Item::Run { pairs, .. } => pairs.len() / 4,
                Item::Record(_) => 0,
            });
        }
        // [0 1] run, 2 alone (three decimals), [3] run, the mark, [4] run, the timed one,
        // [-6.5 at 655.34] run, 655.35 alone.
        assert_eq!(kinds, [2, 0, 1, 0, 1, 0, 1, 0]);
        let mut log = crate::log::Log::default();
        let mut d = Batch::decoding(&bytes).expect("a batch");
        log.absorb_encoded(&mut d).expect("whole");
        let readings: Vec<Reading> =
            b.records.iter().filter_map(|r| if let Record::Reading(x) = r { Some(*x) } else { None }).collect();
        assert!(log.readings == readings);
        assert_eq!(log.sweep_marks, vec![4]);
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
