//! The push decoder: bytes in, records out.
//!
//! Sans-IO by design: it never sees a port, a file or a `JsValue`. The CLI pushes a file's bytes,
//! the page pushes uploads and serial chunks, the tests push arbitrary splits — all get the same
//! records, whatever the chunk boundaries. Time is a parameter ([`Decoder::push_at`]), never read.
//!
//! With [`Dialect::Auto`] the decoder holds the first bytes (at most [`DETECT_LIMIT`]) until one
//! dialect clearly reads them best ([`detect`]), then replays them through it. A record that is
//! not understood becomes a [`Record::Bad`] with its number, the reason and its raw bytes;
//! decoding goes on with the next one, so the good data around it is kept.

pub mod config;
pub mod detect;
pub mod framer;
pub mod text;

use crate::geometry::Point;
use crate::reading::Reading;
pub use config::{AngleConvention, ConfigError, DecoderConfig, Dialect, NoEcho, RangeCalibration, SweepLayout, Units};
pub use detect::DETECT_LIMIT;
pub use framer::{LineFramer, DEFAULT_MAX_LINE};
pub use text::{BadReason, Format};
use text::{Unit, Value};

/// One decoded unit of a stream.
#[derive(Clone, Debug, PartialEq)]
pub enum Record {
    /// A polar reading (angle and maybe an echo).
    Reading(Reading),
    /// A label the rig gave the `readings` readings just before it (a third field, or a
    /// per-sweep row's label); kept beside the readings, which stay small.
    Tag {
        /// The label as sent.
        label: String,
        /// How many of the latest readings it labels.
        readings: usize,
    },
    /// A Cartesian point from an `x,y` file.
    Point {
        /// Position in cm.
        pos: Point,
        /// 1-based source line.
        line: u64,
    },
    /// The rig marked the end of a sweep.
    SweepEnd {
        /// 1-based source line.
        line: u64,
        /// The rig's sweep number, if it gave one.
        number: Option<u64>,
    },
    /// The rig's pose for the sweeps that follow (see [`crate::pose`]).
    Pose {
        /// 1-based source line.
        line: u64,
        /// The pose.
        pose: crate::pose::Pose,
    },
    /// Text that is not data but worth showing: a hello, an acknowledgement, a banner, a comment.
    Meta(Meta),
    /// A record that was not understood.
    Bad(BadLine),
}

/// Kinds of [`Meta`] records.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MetaKind {
    /// Our firmware's hello line.
    Hello,
    /// Our firmware acknowledged a command.
    Ack,
    /// Our firmware refused a command.
    DeviceError,
    /// A banner such as `Radar Start`.
    Banner,
    /// A `#` comment.
    Comment,
    /// The partial record a live port starts with (the rest was sent before we joined).
    PartialStart,
    /// The unterminated record a live stream ended on (cut off by the unplug or close).
    PartialEnd,
}

/// A non-data record and where it was.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Meta {
    /// 1-based line (or record) number.
    pub line: u64,
    /// What it is.
    pub kind: MetaKind,
    /// Its text (escaped for a partial record).
    pub text: String,
}

/// A rejected record: where, why, and its raw bytes (so nothing the rig sent is lost).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct BadLine {
    /// 1-based line (or record, for dialects without line ends) number.
    pub line: u64,
    /// Why it was rejected.
    pub reason: BadReason,
    /// The record's bytes as received (without the terminator; cut at the framer's limit).
    #[serde(skip)]
    pub raw: Vec<u8>,
}

impl BadLine {
    /// The raw bytes as printable ASCII, with `\xNN` for anything else; safe to show anywhere.
    pub fn escaped(&self) -> String {
        escape_bytes(&self.raw)
    }
}

/// Renders bytes as printable ASCII with `\\`, `\t`, `\r`, `\n` and `\xNN` escapes.
pub fn escape_bytes(bytes: &[u8]) -> String {
    let mut s = String::with_capacity(bytes.len());
    for &b in bytes {
        match b {
            b'\\' => s.push_str("\\\\"),
            b'\t' => s.push_str("\\t"),
            b'\r' => s.push_str("\\r"),
            b'\n' => s.push_str("\\n"),
            0x20..=0x7e => s.push(b as char),
            _ => s.push_str(&format!("\\x{b:02x}")),
        }
    }
    s
}

/// The inverse of [`escape_bytes`]; `None` for a malformed escape.
pub fn unescape_bytes(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len());
    let b = s.as_bytes();
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'\\' {
            out.push(b[i]);
            i += 1;
            continue;
        }
        match b.get(i + 1)? {
            b'\\' => out.push(b'\\'),
            b't' => out.push(b'\t'),
            b'r' => out.push(b'\r'),
            b'n' => out.push(b'\n'),
            b'x' => {
                let hex = s.get(i + 2..i + 4)?;
                out.push(u8::from_str_radix(hex, 16).ok()?);
                i += 2;
            }
            _ => return None,
        }
        i += 2;
    }
    Some(out)
}

/// Counts of what a decoder has seen, for status lines and summaries.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct DecodeStats {
    /// Records (lines) framed so far.
    pub lines: u64,
    /// Blank lines.
    pub blank: u64,
    /// Comments, banners, hellos and acknowledgements.
    pub comments: u64,
    /// Header lines.
    pub headers: u64,
    /// Polar readings (with or without echo).
    pub readings: u64,
    /// Polar readings without an echo.
    pub no_echo: u64,
    /// Cartesian points.
    pub points: u64,
    /// End-of-sweep markers.
    pub sweep_marks: u64,
    /// Rejected records.
    pub bad: u64,
    /// The partial first record of a live port (not counted as bad).
    pub partial_start: u64,
    /// A live stream's unterminated last record when it ended (cut off by the unplug or close).
    pub partial_end: u64,
}

impl DecodeStats {
    /// The counts of two streams together.
    pub fn plus(self, o: DecodeStats) -> DecodeStats {
        DecodeStats {
            lines: self.lines + o.lines,
            blank: self.blank + o.blank,
            comments: self.comments + o.comments,
            headers: self.headers + o.headers,
            readings: self.readings + o.readings,
            no_echo: self.no_echo + o.no_echo,
            points: self.points + o.points,
            sweep_marks: self.sweep_marks + o.sweep_marks,
            bad: self.bad + o.bad,
            partial_start: self.partial_start + o.partial_start,
            partial_end: self.partial_end + o.partial_end,
        }
    }
}

#[derive(Clone, Debug)]
enum State {
    /// Auto-detection: the bytes so far are held until a dialect is chosen.
    Detecting(Box<detect::Detector>),
    /// Decoding in a chosen dialect.
    Decoding { dialect: Dialect, framer: LineFramer },
}

/// Where a [`Decoder`] puts the records it completes: a list of them ([`Vec<Record>`], what
/// every caller but one wants), or their wire form, written as they come
/// ([`crate::batch::Encoder`]: a large file's reader then builds no list to encode and drop).
pub trait Sink {
    /// Takes the next record.
    fn record(&mut self, r: Record);
    /// Takes the next reading (nearly every record of a log).
    #[inline(always)]
    fn reading(&mut self, r: Reading) {
        self.record(Record::Reading(r));
    }
}

// Inlined: no call of its own for every record at the page's opt-level `z`.
impl Sink for Vec<Record> {
    #[inline(always)]
    fn record(&mut self, r: Record) {
        self.push(r);
    }
}

/// Incremental decoder for every dialect. See the module docs.
#[derive(Clone, Debug)]
pub struct Decoder {
    config: DecoderConfig,
    state: State,
    format: Option<Format>,
    stats: DecodeStats,
    saw_firmware: bool,
    first_unit_done: bool,
    data_started: bool,
    hello: Option<String>,
    /// The time of the latest chunk (for records completed at the end of the stream).
    last_t: Option<f64>,
}

impl Default for Decoder {
    fn default() -> Self {
        Self::new(DecoderConfig::default())
    }
}

const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

impl Decoder {
    /// A decoder with these settings (see [`DecoderConfig::validate`]; bad numbers are the
    /// caller's to check).
    pub fn new(config: DecoderConfig) -> Self {
        let state = match config.dialect {
            Dialect::Auto => State::Detecting(Box::new(detect::Detector::new(&config))),
            d => {
                State::Decoding { dialect: d, framer: LineFramer::with_terminators(DEFAULT_MAX_LINE, d.terminators()) }
            }
        };
        Decoder {
            config,
            state,
            format: None,
            stats: DecodeStats::default(),
            saw_firmware: false,
            first_unit_done: false,
            data_started: false,
            hello: None,
            last_t: None,
        }
    }

    /// The settings.
    pub fn config(&self) -> &DecoderConfig {
        &self.config
    }

    /// The dialect in use: `Auto` while still detecting; `Sonarmap` once our firmware spoke.
    pub fn dialect(&self) -> Dialect {
        match &self.state {
            State::Detecting(_) => Dialect::Auto,
            State::Decoding { dialect: Dialect::Lines, .. } if self.saw_firmware => Dialect::Sonarmap,
            State::Decoding { dialect, .. } => *dialect,
        }
    }

    /// The data format, once a header or the first data record has decided it.
    pub fn format(&self) -> Option<Format> {
        self.format
    }

    /// Our firmware's first hello line, once seen.
    pub fn hello(&self) -> Option<&str> {
        self.hello.as_deref()
    }

    /// What has been decoded so far.
    pub fn stats(&self) -> DecodeStats {
        self.stats
    }

    /// Feeds a chunk of bytes; appends the records it completes to `out`.
    pub fn push(&mut self, bytes: &[u8], out: &mut impl Sink) {
        self.push_at(bytes, None, out);
    }

    /// Feeds a chunk that arrived at `t_ms` (ms since the stream began); readings it completes
    /// carry that time.
    pub fn push_at(&mut self, bytes: &[u8], t_ms: Option<f64>, out: &mut impl Sink) {
        let mut bytes = bytes;
        if t_ms.is_some() {
            self.last_t = t_ms;
        }
        if let State::Detecting(detector) = &mut self.state {
            let Some((dialect, held, used)) = detector.push(bytes, t_ms) else { return };
            self.start(dialect, held, out);
            bytes = &bytes[used..];
        }
        self.feed(bytes, t_ms, out);
    }

    /// Ends the stream: a final record without a terminator is decoded too — except on a live
    /// port, where it was cut off by the unplug or close: it is reported as partial (its bytes
    /// stay in the recording), never as a reading with a truncated value.
    pub fn finish(&mut self, out: &mut impl Sink) {
        if let State::Detecting(detector) = &mut self.state {
            let (dialect, held) = detector.finish();
            self.start(dialect, held, out);
        }
        let mut units = Vec::new();
        if let State::Decoding { framer, .. } = &mut self.state {
            framer.finish(|l| units.push((l.number, l.bytes.to_vec(), l.dropped)));
        }
        for (n, b, dropped) in units {
            if self.config.live {
                self.stats.lines += 1;
                self.stats.partial_end += 1;
                out.record(Record::Meta(Meta { line: n, kind: MetaKind::PartialEnd, text: escape_bytes(&b) }));
            } else {
                self.unit(n, &b, dropped, self.last_t, out);
            }
        }
    }

    /// Switches from detection to `dialect` and replays the held bytes with their times.
    fn start(&mut self, dialect: Dialect, held: detect::Held, out: &mut impl Sink) {
        self.state =
            State::Decoding { dialect, framer: LineFramer::with_terminators(DEFAULT_MAX_LINE, dialect.terminators()) };
        for (k, &(from, t)) in held.times.iter().enumerate() {
            let to = held.times.get(k + 1).map_or(held.bytes.len(), |&(next, _)| next).min(held.bytes.len());
            if from < to {
                self.feed(&held.bytes[from..to], t, out);
            }
        }
    }

    fn feed(&mut self, bytes: &[u8], t_ms: Option<f64>, out: &mut impl Sink) {
        // The framer is taken out for the call so each line is decoded straight from its
        // buffer (no copy per line); `unit` needs the rest of `self`.
        let State::Decoding { framer, .. } = &mut self.state else { return };
        let mut framer = std::mem::take(framer);
        framer.push(bytes, |l| self.unit(l.number, l.bytes, l.dropped, t_ms, out));
        if let State::Decoding { framer: slot, .. } = &mut self.state {
            *slot = framer;
        }
    }

    fn unit<S: Sink>(&mut self, number: u64, raw: &[u8], dropped: u64, t_ms: Option<f64>, out: &mut S) {
        let dialect = match &self.state {
            State::Decoding { dialect, .. } => *dialect,
            State::Detecting(_) => return,
        };
        self.stats.lines += 1;
        // Data lines once the data has started: straight to a record (what the full path below
        // does with a `Unit::Pair` without a tag, without making one).
        if self.data_started && dropped == 0 {
            if let (Some(format), Some((a, b))) = (self.format, text::quick_numbers(dialect, raw)) {
                return self.pair(format, a, b, number, t_ms, raw, out);
            }
        }
        let first = !self.first_unit_done;
        self.first_unit_done = true;
        let bytes = if number == 1 { raw.strip_prefix(UTF8_BOM).unwrap_or(raw) } else { raw };
        let bad = |stats: &mut DecodeStats, out: &mut S, reason| {
            stats.bad += 1;
            out.record(Record::Bad(BadLine { line: number, reason, raw: raw.to_vec() }));
        };
        let parsed = if dropped > 0 {
            None
        } else if let Some(unit) = text::quick_pair(dialect, bytes) {
            Some(unit)
        } else {
            std::str::from_utf8(bytes).ok().map(|t| text::parse_unit(dialect, t))
        };
        if first && self.config.live && !matches!(parsed, Some(Unit::Hello(_))) {
            self.stats.partial_start += 1;
            out.record(Record::Meta(Meta { line: number, kind: MetaKind::PartialStart, text: escape_bytes(raw) }));
            return;
        }
        if dropped > 0 {
            return bad(&mut self.stats, out, BadReason::TooLong { dropped });
        }
        let Some(unit) = parsed else {
            return bad(&mut self.stats, out, BadReason::NotText);
        };
        let meta = |kind, text: String| Record::Meta(Meta { line: number, kind, text });
        // Banners and unknown column names are expected before the data, not inside it.
        let unit = match unit {
            Unit::Banner(_) | Unit::Columns(_) if self.data_started => {
                Unit::Bad(BadReason::NotARecord { dialect: text::form(dialect).into() })
            }
            Unit::Pair { .. } | Unit::Labelled { .. } | Unit::Row { .. } => {
                self.data_started = true;
                unit
            }
            other => other,
        };
        match unit {
            Unit::Blank => self.stats.blank += 1,
            Unit::Comment(t) => {
                self.stats.comments += 1;
                out.record(meta(MetaKind::Comment, t));
            }
            Unit::Banner(t) => {
                self.stats.comments += 1;
                out.record(meta(MetaKind::Banner, t));
            }
            Unit::Hello(t) => {
                self.stats.comments += 1;
                self.saw_firmware = true;
                // The first: a later one (the board reset) must not change what chunking showed.
                self.hello.get_or_insert_with(|| t.clone());
                out.record(meta(MetaKind::Hello, t));
            }
            Unit::Ack(t) => {
                self.stats.comments += 1;
                out.record(meta(MetaKind::Ack, t));
            }
            Unit::DeviceError(t) => {
                self.stats.comments += 1;
                out.record(meta(MetaKind::DeviceError, t));
            }
            Unit::SweepEnd(n) => {
                self.saw_firmware = true;
                self.stats.sweep_marks += 1;
                out.record(Record::SweepEnd { line: number, number: n });
            }
            Unit::Pose { x, y, heading_deg } => {
                self.stats.comments += 1;
                out.record(Record::Pose { line: number, pose: crate::pose::Pose { x, y, heading_deg } });
            }
            Unit::Columns(_) => self.stats.headers += 1,
            Unit::Header(found) => match self.format {
                None => {
                    self.format = Some(found);
                    self.stats.headers += 1;
                }
                Some(expected) if expected == found => self.stats.headers += 1,
                Some(expected) => bad(&mut self.stats, out, BadReason::UnexpectedHeader { found, expected }),
            },
            Unit::Pair { a, b, tag } => {
                let format = *self.format.get_or_insert(Format::Polar);
                let before = self.stats.readings;
                self.pair(format, a, b, number, t_ms, raw, out);
                tag_readings(out, self.stats.readings - before, tag);
            }
            Unit::Labelled { angle, distance, units } => {
                self.format.get_or_insert(Format::Polar);
                self.reading(angle, distance, units.unwrap_or(self.config.units), number, t_ms, raw, out);
            }
            Unit::Row { label, values } => {
                self.format.get_or_insert(Format::Polar);
                let SweepLayout { start_deg, step_deg } = self.config.sweep_layout;
                let tag = Some(label).filter(|l| !l.is_empty());
                let before = self.stats.readings;
                for (k, v) in values.into_iter().enumerate() {
                    let angle = start_deg + step_deg * k as f64;
                    self.reading(angle, v, self.config.units, number, t_ms, raw, out);
                }
                tag_readings(out, self.stats.readings - before, tag);
                self.stats.sweep_marks += 1;
                out.record(Record::SweepEnd { line: number, number: None });
            }
            Unit::Bad(reason) => bad(&mut self.stats, out, reason),
        }
    }

    /// A pair of fields in `format`: a reading, or an `x,y` point (whose `-` is a bad line).
    #[allow(clippy::too_many_arguments)]
    fn pair(
        &mut self,
        format: Format,
        a: f64,
        b: Value,
        line: u64,
        t_ms: Option<f64>,
        raw: &[u8],
        out: &mut impl Sink,
    ) {
        match (format, b) {
            (Format::Polar, b) => self.reading(a, b, self.config.units, line, t_ms, raw, out),
            (Format::Cartesian, Value::Number(y)) => {
                self.stats.points += 1;
                out.record(Record::Point { pos: Point::new(a, y), line });
            }
            (Format::Cartesian, Value::NoEcho) => {
                self.stats.bad += 1;
                let reason = BadReason::NotANumber { field: "-".into() };
                out.record(Record::Bad(BadLine { line, reason, raw: raw.to_vec() }));
            }
        }
    }

    /// Applies units, the no-echo rules and the angle convention; emits a reading or a bad record.
    #[allow(clippy::too_many_arguments)]
    fn reading<S: Sink>(
        &mut self,
        raw_angle: f64,
        value: Value,
        units: Units,
        line: u64,
        t_ms: Option<f64>,
        raw: &[u8],
        out: &mut S,
    ) {
        let angle_deg = self.config.angle.bearing(raw_angle);
        let fail = |stats: &mut DecodeStats, out: &mut S, reason| {
            stats.bad += 1;
            out.record(Record::Bad(BadLine { line, reason, raw: raw.to_vec() }));
        };
        if !(-360.0..=360.0).contains(&angle_deg) {
            return fail(&mut self.stats, out, BadReason::AngleOutOfRange { value: angle_deg });
        }
        let range_cm = match value {
            Value::NoEcho => None,
            Value::Number(v) if v < 0.0 => return fail(&mut self.stats, out, BadReason::NegativeRange { value: v }),
            Value::Number(v) if v == 0.0 || self.config.no_echo.sentinel.is_some_and(|s| (s - v).abs() < 1e-9) => None,
            Value::Number(v) => Some(units.to_cm(v))
                .filter(|&cm| cm <= self.config.no_echo.max_range_cm)
                .and_then(|cm| self.config.range.apply(cm)),
        };
        self.stats.readings += 1;
        self.stats.no_echo += u64::from(range_cm.is_none());
        out.reading(Reading::new(angle_deg, range_cm, line).at(t_ms));
    }
}

/// Labels the `readings` readings just pushed with `tag`, if there is one and they exist.
fn tag_readings(out: &mut impl Sink, readings: u64, tag: Option<String>) {
    if let Some(label) = tag.filter(|_| readings > 0) {
        out.record(Record::Tag { label, readings: readings as usize });
    }
}

#[cfg(test)]
mod tests;
