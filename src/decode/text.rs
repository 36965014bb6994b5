//! The plain-text dialects: `angle,distance` lines (polar, cm) and `x,y` CSV (Cartesian, cm).
//!
//! This module turns one framed line into what it means; it keeps no state. Which dialect a
//! stream speaks is decided by the [`Decoder`](super::Decoder) from the first meaningful line.

use std::fmt;

/// The shape of the data lines of a stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Format {
    /// `angle,distance`: a servo angle in degrees and a range in cm (0 = no echo).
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

/// What one line of text is.
#[derive(Clone, Debug, PartialEq)]
pub enum LineKind {
    /// Nothing but white space.
    Blank,
    /// A `#` comment.
    Comment,
    /// A header line naming the columns of `Format`.
    Header(Format),
    /// Two numbers: `(angle, distance)` or `(x, y)`, depending on the stream's format.
    Pair(f64, f64),
    /// Not understood.
    Bad(BadReason),
}

/// Why a line was not accepted. The message tells the user what was expected.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BadReason {
    /// The bytes are not UTF-8 text (binary data, or a wrong baud rate on a serial port).
    NotText,
    /// The line was longer than the decoder keeps; `dropped` bytes were cut off.
    TooLong { dropped: u64 },
    /// The line did not have exactly two comma-separated fields.
    FieldCount { found: usize },
    /// A field was not a finite number.
    NotANumber { field: String },
    /// A range below zero.
    NegativeRange { value: f64 },
    /// An angle outside −360…360°.
    AngleOutOfRange { value: f64 },
    /// A header line that does not match the stream's format (e.g. `x,y` inside an angle log).
    UnexpectedHeader { found: Format, expected: Format },
}

impl fmt::Display for BadReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BadReason::NotText => write!(f, "not text (binary data, or a wrong baud rate?)"),
            BadReason::TooLong { dropped } => {
                write!(f, "line too long ({dropped} bytes cut off): no record is that long")
            }
            BadReason::FieldCount { found } => write!(
                f,
                "expected two comma-separated numbers (angle,distance or x,y), found {found} field{}",
                if *found == 1 { "" } else { "s" }
            ),
            BadReason::NotANumber { field } => write!(f, "`{field}` is not a number"),
            BadReason::NegativeRange { value } => {
                write!(f, "range {value} cm is negative (0 means no echo)")
            }
            BadReason::AngleOutOfRange { value } => {
                write!(f, "angle {value}° is outside -360..360")
            }
            BadReason::UnexpectedHeader { found, expected } => {
                write!(f, "a `{found}` header inside a `{expected}` log")
            }
        }
    }
}

const POLAR_ANGLE_NAMES: &[&str] = &["angle", "angle_deg", "bearing", "theta", "deg", "degrees"];
const POLAR_RANGE_NAMES: &[&str] = &[
    "distance",
    "distance_cm",
    "range",
    "range_cm",
    "dist",
    "cm",
    "r",
];

/// Classifies one line (without its terminator).
pub fn classify(text: &str) -> LineKind {
    let t = text.trim();
    if t.is_empty() {
        return LineKind::Blank;
    }
    if t.starts_with('#') {
        return LineKind::Comment;
    }
    let fields: Vec<&str> = t.split(',').map(str::trim).collect();
    if fields.len() != 2 {
        return LineKind::Bad(BadReason::FieldCount {
            found: fields.len(),
        });
    }
    if let Some(format) = header_format(fields[0], fields[1]) {
        return LineKind::Header(format);
    }
    match (number(fields[0]), number(fields[1])) {
        (Some(a), Some(b)) => LineKind::Pair(a, b),
        (None, _) => LineKind::Bad(BadReason::NotANumber {
            field: clip(fields[0]),
        }),
        (_, None) => LineKind::Bad(BadReason::NotANumber {
            field: clip(fields[1]),
        }),
    }
}

/// Checks a polar pair: a finite angle within ±360° and a non-negative range.
/// Returns the range as `None` for "no echo" (0).
pub fn polar_reading(angle: f64, distance: f64) -> Result<(f64, Option<f64>), BadReason> {
    if !(-360.0..=360.0).contains(&angle) {
        return Err(BadReason::AngleOutOfRange { value: angle });
    }
    if distance < 0.0 {
        return Err(BadReason::NegativeRange { value: distance });
    }
    Ok((
        angle,
        if distance == 0.0 {
            None
        } else {
            Some(distance)
        },
    ))
}

fn header_format(a: &str, b: &str) -> Option<Format> {
    let (a, b) = (a.to_ascii_lowercase(), b.to_ascii_lowercase());
    if POLAR_ANGLE_NAMES.contains(&a.as_str()) && POLAR_RANGE_NAMES.contains(&b.as_str()) {
        Some(Format::Polar)
    } else if matches!(a.as_str(), "x" | "x_cm") && matches!(b.as_str(), "y" | "y_cm") {
        Some(Format::Cartesian)
    } else {
        None
    }
}

/// A finite decimal number; `inf`, `NaN` and friends are refused.
fn number(s: &str) -> Option<f64> {
    // Rust's parser accepts "inf"/"nan"; a rig never means those.
    let v: f64 = s.parse().ok()?;
    v.is_finite().then_some(v)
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

    #[test]
    fn table() {
        use LineKind::*;
        let cases: &[(&str, LineKind)] = &[
            ("", Blank),
            ("   \t", Blank),
            ("# a comment", Comment),
            ("  #x,y", Comment),
            ("angle,distance", Header(Format::Polar)),
            ("Angle , Range_cm", Header(Format::Polar)),
            ("x,y", Header(Format::Cartesian)),
            ("X_cm,Y_cm", Header(Format::Cartesian)),
            ("90,12", Pair(90.0, 12.0)),
            (" 90 , 12.75 ", Pair(90.0, 12.75)),
            ("-3.5,1e2", Pair(-3.5, 100.0)),
            ("90", Bad(BadReason::FieldCount { found: 1 })),
            ("1,2,3", Bad(BadReason::FieldCount { found: 3 })),
            (
                "90,abc",
                Bad(BadReason::NotANumber {
                    field: "abc".into(),
                }),
            ),
            (
                "nan,4",
                Bad(BadReason::NotANumber {
                    field: "nan".into(),
                }),
            ),
            (
                "4,inf",
                Bad(BadReason::NotANumber {
                    field: "inf".into(),
                }),
            ),
            (
                "angle,x",
                Bad(BadReason::NotANumber {
                    field: "angle".into(),
                }),
            ),
        ];
        for (line, want) in cases {
            assert_eq!(&classify(line), want, "line {line:?}");
        }
    }

    #[test]
    fn polar_checks() {
        assert_eq!(polar_reading(90.0, 0.0), Ok((90.0, None)));
        assert_eq!(polar_reading(90.0, 12.0), Ok((90.0, Some(12.0))));
        assert_eq!(
            polar_reading(90.0, -1.0),
            Err(BadReason::NegativeRange { value: -1.0 })
        );
        assert_eq!(
            polar_reading(400.0, 1.0),
            Err(BadReason::AngleOutOfRange { value: 400.0 })
        );
    }

    #[test]
    fn messages_say_what_was_expected() {
        let m = BadReason::FieldCount { found: 1 }.to_string();
        assert!(m.contains("angle,distance"), "{m}");
        let long = classify(&format!("1,{}", "z".repeat(100)));
        match long {
            LineKind::Bad(BadReason::NotANumber { field }) => assert!(field.chars().count() <= 25),
            other => panic!("{other:?}"),
        }
    }
}
