//! The syntax of one record in each dialect: a framed unit of text in, what it says out.
//!
//! This module keeps no state and knows nothing of units or angle conventions; the
//! [`Decoder`](super::Decoder) turns what it returns into readings.

use std::fmt;

use super::config::{Dialect, Units};
use crate::numfmt::{parse_f64, plain_decimal_bytes};

/// The shape of the data of a stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// Polar readings: an angle and a distance.
    Polar,
    /// `x,y`: Cartesian points in cm, already in one frame.
    Cartesian,
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Format::Polar => "angle,distance",
            Format::Cartesian => "x,y",
        })
    }
}

/// A distance field: a number, or the explicit no-echo marker `-`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    /// A number as printed (before unit conversion).
    Number(f64),
    /// `-`: the rig says it heard nothing.
    NoEcho,
}

/// What one framed unit of text is.
#[derive(Clone, Debug, PartialEq)]
pub enum Unit {
    /// Nothing but white space.
    Blank,
    /// A `#` comment (shown, not data).
    Comment(String),
    /// Text without data, e.g. `Radar Start` (shown, not data).
    Banner(String),
    /// A header naming the columns.
    Header(Format),
    /// Column names we do not know (e.g. `Type,Distance0,…`): a header before the data.
    Columns(String),
    /// Our firmware's hello line (its whole text).
    Hello(String),
    /// Our firmware's end-of-sweep marker, with its sweep number.
    SweepEnd(Option<u64>),
    /// The rig's pose for the sweeps that follow: x and y (cm) and heading (degrees).
    Pose {
        /// Where the rig stands, cm.
        x: f64,
        /// Where the rig stands, cm.
        y: f64,
        /// The world bearing of the rig's 0° axis, degrees.
        heading_deg: f64,
    },
    /// Our firmware acknowledging a command.
    Ack(String),
    /// Our firmware refusing a command.
    DeviceError(String),
    /// An angle and a distance (or, after an `x,y` header, x and y), maybe with a tag.
    Pair {
        /// The angle (degrees), or x (cm).
        a: f64,
        /// The distance, or y (cm).
        b: Value,
        /// An optional third field, kept as it was written.
        tag: Option<String>,
    },
    /// A labelled reading, with the unit it named, if any.
    Labelled {
        /// The angle, degrees.
        angle: f64,
        /// The distance, in `units` (or the decoder's units when none is named).
        distance: Value,
        /// The unit written after the distance, if any.
        units: Option<Units>,
    },
    /// A per-sweep record: a label and the distances.
    Row {
        /// The record's first field (a sweep number or a name).
        label: String,
        /// The distances, in the sweep layout's angle order.
        values: Vec<Value>,
    },
    /// Not understood.
    Bad(BadReason),
}

impl Unit {
    /// True for records that carry data or firmware metadata: what auto-detection counts.
    pub fn is_data(&self) -> bool {
        matches!(
            self,
            Unit::Pair { .. } | Unit::Labelled { .. } | Unit::Row { .. } | Unit::Hello(_) | Unit::SweepEnd(_)
        )
    }
}

/// Why a record was not accepted. The message tells the user what was expected.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BadReason {
    /// The bytes are not UTF-8 text (binary data, or a wrong baud rate on a serial port).
    NotText,
    /// The record was longer than the decoder keeps; `dropped` bytes were cut off.
    TooLong {
        /// How many bytes were cut off.
        dropped: u64,
    },
    /// The record did not have the fields its dialect has.
    FieldCount {
        /// How many fields the record had.
        found: usize,
        /// The dialect's record, as the message shows it (e.g. `angle,distance`).
        dialect: std::borrow::Cow<'static, str>,
    },
    /// A field was not a finite number.
    NotANumber {
        /// The field's text (shortened when long).
        field: String,
    },
    /// A range below zero.
    NegativeRange {
        /// The range, cm.
        value: f64,
    },
    /// An angle outside −360…360° (after the angle convention).
    AngleOutOfRange {
        /// The angle, degrees.
        value: f64,
    },
    /// A header line that does not match the stream's format (e.g. `x,y` inside an angle log).
    UnexpectedHeader {
        /// The header's format.
        found: Format,
        /// The stream's format.
        expected: Format,
    },
    /// Not the shape of the dialect at all.
    NotARecord {
        /// The dialect's record, as the message shows it.
        dialect: std::borrow::Cow<'static, str>,
    },
}

impl fmt::Display for BadReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BadReason::NotText => write!(f, "not text (binary data, or a wrong baud rate?)"),
            BadReason::TooLong { dropped } => {
                write!(f, "record too long ({dropped} bytes cut off): no record is that long")
            }
            BadReason::FieldCount { found, dialect } => {
                write!(f, "expected {dialect}, found {found} field{}", if *found == 1 { "" } else { "s" })
            }
            BadReason::NotANumber { field } => write!(f, "`{field}` is not a number"),
            BadReason::NegativeRange { value } => {
                write!(f, "range {} cm is negative (0 means no echo)", crate::numfmt::floatfmt::shortest(*value))
            }
            BadReason::AngleOutOfRange { value } => {
                write!(f, "angle {}° is outside -360..360", crate::numfmt::floatfmt::shortest(*value))
            }
            BadReason::UnexpectedHeader { found, expected } => {
                write!(f, "a `{found}` header inside a `{expected}` log")
            }
            BadReason::NotARecord { dialect } => write!(f, "expected {dialect}"),
        }
    }
}

const POLAR_ANGLE_NAMES: &[&str] = &["angle", "angle_deg", "bearing", "theta", "deg", "degrees"];
const POLAR_RANGE_NAMES: &[&str] = &["distance", "distance_cm", "range", "range_cm", "dist", "cm", "r"];

/// The form of a dialect's record, for messages.
pub(crate) fn form(dialect: Dialect) -> &'static str {
    match dialect {
        Dialect::Auto | Dialect::Sonarmap | Dialect::Lines => "two comma-separated numbers (angle,distance or x,y)",
        Dialect::Period => "angle,distance. (a period ends the record)",
        Dialect::Star => "angle*distance#",
        Dialect::Semicolon => "angle,distance;",
        Dialect::Colon => "angle:distance",
        Dialect::Paren => "(angle, distance)",
        Dialect::Labelled => "Angle: A Distance: D",
        Dialect::PerSweep => "label,d0,d1,…,dN",
    }
}

/// Parses one framed unit (without its terminator) in a concrete dialect (not `Auto`).
pub fn parse_unit(dialect: Dialect, text: &str) -> Unit {
    let t = trim(text);
    if t.is_empty() {
        return Unit::Blank;
    }
    if let Some(rest) = t.strip_prefix('#') {
        return metadata(rest);
    }
    let bad = |reason| Unit::Bad(reason);
    let fields_of = |sep: char| -> Vec<&str> { t.split(sep).map(str::trim).collect() };
    match dialect {
        Dialect::Auto | Dialect::Sonarmap | Dialect::Lines => {
            // The hot path, `angle,distance` as two numbers: no field vector, no header checks.
            if let Some((a, b)) = t.split_once(',') {
                if !b.contains(',') {
                    if let (Some(angle), Some(v)) = (number(a), value(trim(b))) {
                        return Unit::Pair { a: angle, b: v, tag: None };
                    }
                }
            }
            let f = fields_of(',');
            if let Some(u) = header_or_banner(t, &f) {
                return u;
            }
            match f.len() {
                2 => pair(f[0], f[1], None),
                3 => pair(f[0], f[1], Some(f[2])),
                n => bad(BadReason::FieldCount { found: n, dialect: form(dialect).into() }),
            }
        }
        Dialect::Period | Dialect::Semicolon => two(dialect, t, &fields_of(',')),
        Dialect::Star => two(dialect, t, &fields_of('*')),
        Dialect::Colon => two(dialect, t, &fields_of(':')),
        Dialect::Paren => match t.strip_prefix('(').and_then(|r| r.strip_suffix(')')) {
            Some(inner) => {
                let f: Vec<&str> = inner.split(',').map(str::trim).collect();
                two(dialect, t, &f)
            }
            None if !t.bytes().any(|b| b.is_ascii_digit()) => Unit::Banner(t.to_string()),
            None => bad(BadReason::NotARecord { dialect: form(dialect).into() }),
        },
        Dialect::Labelled => labelled(t),
        Dialect::PerSweep => {
            let f = fields_of(',');
            if let Some(u) = header_or_banner(t, &f) {
                return u;
            }
            // A sweep has many readings; a record of one or two is some other dialect's.
            if f.len() < 4 {
                return bad(BadReason::FieldCount { found: f.len(), dialect: form(dialect).into() });
            }
            let mut values = Vec::with_capacity(f.len() - 1);
            for field in &f[1..] {
                match value(field) {
                    Some(v) => values.push(v),
                    None => return bad(BadReason::NotANumber { field: clip(field) }),
                }
            }
            Unit::Row { label: f[0].to_string(), values }
        }
    }
}

/// `#…` lines: our firmware's metadata, or a comment.
fn metadata(rest: &str) -> Unit {
    let mut parts = rest.splitn(2, ',');
    let head = parts.next().unwrap_or("").trim();
    let tail = parts.next().unwrap_or("").trim();
    match head {
        "sonarmap-rig" => Unit::Hello(format!("#{rest}")),
        "sweep" => Unit::SweepEnd(tail.parse().ok()),
        "pose" => {
            let v: Vec<Option<f64>> = tail.split(',').map(number).collect();
            match v.as_slice() {
                [Some(x), Some(y), Some(h)] => Unit::Pose { x: *x, y: *y, heading_deg: *h },
                _ => Unit::Bad(BadReason::NotARecord { dialect: "#pose,x_cm,y_cm,heading_deg".into() }),
            }
        }
        "ack" => Unit::Ack(tail.to_string()),
        "err" => Unit::DeviceError(tail.to_string()),
        _ => Unit::Comment(rest.trim().to_string()),
    }
}

/// A header (known column names), or a banner (fields with no numbers at all).
fn header_or_banner(t: &str, fields: &[&str]) -> Option<Unit> {
    // Data lines (the hot path) start with a number: no header checks, no allocations.
    if fields.first().is_some_and(|f| looks_numeric(f)) {
        return None;
    }
    if fields.len() == 2 {
        let (a, b) = (fields[0].to_ascii_lowercase(), fields[1].to_ascii_lowercase());
        if POLAR_ANGLE_NAMES.contains(&a.as_str()) && POLAR_RANGE_NAMES.contains(&b.as_str()) {
            return Some(Unit::Header(Format::Polar));
        }
        if matches!(a.as_str(), "x" | "x_cm") && matches!(b.as_str(), "y" | "y_cm") {
            return Some(Unit::Header(Format::Cartesian));
        }
    }
    if fields.iter().all(|f| value(f).is_none()) && fields.iter().all(|f| !looks_numeric(f)) {
        // Column names (`Type,Distance0,…`) or a banner (`Radar Start`).
        return Some(if fields.len() > 1 { Unit::Columns(t.to_string()) } else { Unit::Banner(t.to_string()) });
    }
    None
}

/// A field that starts like a number (so a typo in it is an error, not a banner).
fn looks_numeric(f: &str) -> bool {
    f.trim_start_matches(['-', '+']).starts_with(|c: char| c.is_ascii_digit() || c == '.')
}

fn two(dialect: Dialect, t: &str, f: &[&str]) -> Unit {
    if let Some(u) = header_or_banner(t, f) {
        return u;
    }
    if f.len() == 2 {
        return pair(f[0], f[1], None);
    }
    Unit::Bad(BadReason::FieldCount { found: f.len(), dialect: form(dialect).into() })
}

fn pair(a: &str, b: &str, tag: Option<&str>) -> Unit {
    let Some(angle) = number(a) else {
        return Unit::Bad(BadReason::NotANumber { field: clip(a) });
    };
    let Some(v) = value(b) else {
        return Unit::Bad(BadReason::NotANumber { field: clip(b) });
    };
    Unit::Pair { a: angle, b: v, tag: tag.filter(|t| !t.is_empty()).map(str::to_string) }
}

/// `Angle: 30 Distance: 20 cm`, `Angle: 30°, Distance: 20cm`, `angle=30 dist=20mm` …
fn labelled(t: &str) -> Unit {
    let lower = t.to_ascii_lowercase();
    let after = |keys: &[&str]| keys.iter().find_map(|k| crate::find::find(&lower, k).map(|i| i + k.len()));
    let (Some(ai), Some(di)) = (after(&["angle"]), after(&["distance", "dist", "range"])) else {
        return if t.bytes().any(|b| b.is_ascii_digit()) {
            Unit::Bad(BadReason::NotARecord { dialect: form(Dialect::Labelled).into() })
        } else {
            Unit::Banner(t.to_string())
        };
    };
    let Some((angle, _)) = leading_number(&t[ai..]) else {
        return Unit::Bad(BadReason::NotARecord { dialect: form(Dialect::Labelled).into() });
    };
    let rest = &t[di..];
    let rest = rest.trim_start_matches(|c: char| c == ':' || c == '=' || c.is_whitespace());
    if let Some(r) = rest.strip_prefix('-') {
        if !r.starts_with(|c: char| c.is_ascii_digit()) {
            return Unit::Labelled { angle, distance: Value::NoEcho, units: None };
        }
    }
    let Some((d, tail)) = leading_number(rest) else {
        return Unit::Bad(BadReason::NotARecord { dialect: form(Dialect::Labelled).into() });
    };
    let word: String = tail.trim_start().chars().take_while(|c| c.is_ascii_alphabetic()).collect();
    let units = match word.to_ascii_lowercase().as_str() {
        "cm" => Some(Units::Cm),
        "mm" => Some(Units::Mm),
        "m" => Some(Units::M),
        "in" | "inch" | "inches" => Some(Units::Inch),
        "us" => Some(Units::Us),
        _ => None,
    };
    Unit::Labelled { angle, distance: Value::Number(d), units }
}

/// The first number in `s` after separators (`:`, `=`, spaces), and what follows it.
fn leading_number(s: &str) -> Option<(f64, &str)> {
    let s = s.trim_start_matches(|c: char| c == ':' || c == '=' || c.is_whitespace());
    let end = s
        .char_indices()
        .find(|&(i, c)| !(c.is_ascii_digit() || c == '.' || ((c == '-' || c == '+') && i == 0)))
        .map_or(s.len(), |(i, _)| i);
    let v = number(&s[..end])?;
    Some((v, &s[end..]))
}

fn value(s: &str) -> Option<Value> {
    if s == "-" {
        return Some(Value::NoEcho);
    }
    number(s).map(Value::Number)
}

/// A finite decimal number; `inf`, `NaN` and friends are refused.
fn number(s: &str) -> Option<f64> {
    let s = trim(s);
    let v = parse_f64(s)?;
    v.is_finite().then_some(v)
}

/// The commonest record of all, `angle,distance` (two plain numbers, or a number and `-`, with
/// spaces or tabs around them) read straight from the bytes: no UTF-8 check, no trimming, no
/// splitting; its numbers are [`crate::numfmt`]'s quick reader's. `None` for anything else, which [`parse_unit`] then reads; for what it accepts it
/// gives exactly what [`parse_unit`] gives (a property test holds it to that). Half of decoding's
/// time went on the steps it skips.
pub fn quick_pair(dialect: Dialect, bytes: &[u8]) -> Option<Unit> {
    quick_numbers(dialect, bytes).map(|(a, b)| Unit::Pair { a, b, tag: None })
}

/// [`quick_pair`]'s two fields, without making a [`Unit`] of them: the decoder's path for the
/// millions of data lines after the first. Never inlined: one copy serves both paths.
#[inline(never)]
pub fn quick_numbers(dialect: Dialect, bytes: &[u8]) -> Option<(f64, Value)> {
    if !matches!(dialect, Dialect::Auto | Dialect::Sonarmap | Dialect::Lines) {
        return None;
    }
    let comma = super::framer::find_byte(bytes, b',')?;
    let (a, b) = (&bytes[..comma], &bytes[comma + 1..]);
    let blank = |c: &u8| *c == b' ' || *c == b'\t';
    // Nothing to strip, the usual case, is told by the ends alone.
    let strip = |f: &[u8]| -> Option<std::ops::Range<usize>> {
        match (f.first(), f.last()) {
            (Some(first), Some(last)) if !blank(first) && !blank(last) => Some(0..f.len()),
            _ => {
                let start = f.iter().position(|c| !blank(c))?;
                let end = f.iter().rposition(|c| !blank(c))? + 1;
                Some(start..end)
            }
        }
    };
    let (ra, rb) = (strip(a)?, strip(b)?);
    let angle = plain_decimal_bytes(&a[ra])?;
    let b = &b[rb];
    let value = if b == b"-" { Value::NoEcho } else { Value::Number(plain_decimal_bytes(b)?) };
    Some((angle, value))
}

/// `str::trim`, quick on ASCII ends: ASCII whitespace is stripped byte by byte, and only a
/// non-ASCII end (where Unicode whitespace may be) goes to the library's `trim`.
pub(crate) fn trim(s: &str) -> &str {
    let space = |b: &u8| matches!(b, b'\t' | b'\n' | 0x0b | 0x0c | b'\r' | b' ');
    let b = s.as_bytes();
    // The usual case: nothing to strip.
    match (b.first(), b.last()) {
        (Some(f), Some(l)) if f.is_ascii() && l.is_ascii() && !space(f) && !space(l) => return s,
        _ => {}
    }
    let start = b.iter().position(|c| !space(c)).unwrap_or(b.len());
    let end = b.iter().rposition(|c| !space(c)).map_or(start, |k| k + 1);
    // Both ends are at ASCII bytes or at the ends of the string: character boundaries.
    let inner = s.get(start..end.max(start)).unwrap_or("");
    match (inner.as_bytes().first(), inner.as_bytes().last()) {
        (Some(f), Some(l)) if !f.is_ascii() || !l.is_ascii() => inner.trim(),
        _ => inner,
    }
}

/// Keeps error messages short when a field is a long run of garbage.
fn clip(s: &str) -> String {
    const MAX: usize = 24;
    if s.chars().count() <= MAX {
        s.to_string()
    } else {
        let head: String = s.chars().take(MAX).collect();
        format!("{head}…")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use Unit::*;

    fn p(a: f64, b: f64) -> Unit {
        Pair { a, b: Value::Number(b), tag: None }
    }

    #[test]
    fn the_quick_trim_agrees_with_the_library() {
        for s in ["", " ", " a ", "\t\x0b12\r\n", "\u{2003}x\u{2003}", " \u{a0}y", "é", " é ", "a\u{85}"] {
            assert_eq!(trim(s), s.trim(), "{s:?}");
        }
    }

    #[test]
    fn lines_table() {
        let d = Dialect::Lines;
        let cases: Vec<(&str, Unit)> = vec![
            ("", Blank),
            ("   \t", Blank),
            ("# a comment", Comment("a comment".into())),
            ("angle,distance", Header(Format::Polar)),
            ("Angle , Range_cm", Header(Format::Polar)),
            ("x,y", Header(Format::Cartesian)),
            ("Radar Start", Banner("Radar Start".into())),
            ("90,12", p(90.0, 12.0)),
            (" 90 , 12.75 ", p(90.0, 12.75)),
            ("90,-", Pair { a: 90.0, b: Value::NoEcho, tag: None }),
            ("90,12,left", Pair { a: 90.0, b: Value::Number(12.0), tag: Some("left".into()) }),
            ("90", Bad(BadReason::FieldCount { found: 1, dialect: form(d).into() })),
            ("90,abc", Bad(BadReason::NotANumber { field: "abc".into() })),
            ("nan,4", Bad(BadReason::NotANumber { field: "nan".into() })),
            ("1,2,3,4", Bad(BadReason::FieldCount { found: 4, dialect: form(d).into() })),
        ];
        for (line, want) in cases {
            assert_eq!(parse_unit(d, line), want, "line {line:?}");
        }
    }

    #[test]
    fn firmware_metadata() {
        let d = Dialect::Sonarmap;
        assert_eq!(parse_unit(d, "#sonarmap-rig,1.0,step=1"), Hello("#sonarmap-rig,1.0,step=1".into()));
        assert_eq!(parse_unit(d, "#sweep,12"), SweepEnd(Some(12)));
        assert_eq!(parse_unit(d, "#ack,step,2"), Ack("step,2".into()));
        assert_eq!(parse_unit(d, "#err,unknown command"), DeviceError("unknown command".into()));
        assert_eq!(parse_unit(d, "#pose,100,-50.5,90"), Pose { x: 100.0, y: -50.5, heading_deg: 90.0 });
        assert!(matches!(parse_unit(d, "#pose,1,2"), Bad(_)));
    }

    #[test]
    fn other_dialects() {
        assert_eq!(parse_unit(Dialect::Period, "15,30"), p(15.0, 30.0));
        assert_eq!(parse_unit(Dialect::Star, "15*30"), p(15.0, 30.0));
        assert_eq!(parse_unit(Dialect::Semicolon, "15,30.5"), p(15.0, 30.5));
        assert_eq!(parse_unit(Dialect::Colon, "15:30"), p(15.0, 30.0));
        assert_eq!(parse_unit(Dialect::Paren, "(15, 30)"), p(15.0, 30.0));
        assert!(matches!(parse_unit(Dialect::Paren, "15, 30"), Bad(_)));
        assert!(matches!(parse_unit(Dialect::Colon, "15:30:1"), Bad(BadReason::FieldCount { found: 3, .. })));
        assert_eq!(
            parse_unit(Dialect::Labelled, "Angle: 30 Distance: 20 cm"),
            Labelled { angle: 30.0, distance: Value::Number(20.0), units: Some(Units::Cm) }
        );
        assert_eq!(
            parse_unit(Dialect::Labelled, "Angle: 30°, Distance: 20.5cm"),
            Labelled { angle: 30.0, distance: Value::Number(20.5), units: Some(Units::Cm) }
        );
        assert_eq!(
            parse_unit(Dialect::Labelled, "angle=-45 dist=125mm"),
            Labelled { angle: -45.0, distance: Value::Number(125.0), units: Some(Units::Mm) }
        );
        assert_eq!(parse_unit(Dialect::Labelled, "Radar Start"), Banner("Radar Start".into()));
        assert_eq!(
            parse_unit(Dialect::PerSweep, "1,86,0,-"),
            Row { label: "1".into(), values: vec![Value::Number(86.0), Value::Number(0.0), Value::NoEcho] }
        );
        assert_eq!(
            parse_unit(Dialect::PerSweep, "Type,Distance0,Distance1"),
            Columns("Type,Distance0,Distance1".into())
        );
    }
}
