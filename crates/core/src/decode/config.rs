//! Decoder settings: which dialect, which units, what "no echo" looks like, which way angles run.
//!
//! Every setting has a name used alike by the CLI's options, the page's selectors and the
//! recording header, so a recording says exactly how it was decoded.

use std::fmt;

use crate::excerpt::excerpt;
use crate::numfmt::floatfmt::shortest;

/// The record syntax of a stream.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Dialect {
    /// Decide from the first records.
    #[default]
    Auto,
    /// Our firmware: `angle,distance` lines, `angle,-` for no echo, `#sonarmap-rig,…` hello,
    /// `#sweep,N` at each sweep end, `#ack,…`/`#err,…` answers.
    Sonarmap,
    /// `angle,distance` lines (LF or CRLF), an optional third field kept as a tag; an `x,y`
    /// header switches to Cartesian points.
    Lines,
    /// `angle,distance.` — a period ends each record, no newline (the common hobby radar sketch).
    Period,
    /// `angle*distance#`.
    Star,
    /// `angle,distance;`.
    Semicolon,
    /// `angle:distance` lines.
    Colon,
    /// `(angle, distance)` lines.
    Paren,
    /// Labelled text such as `Angle: 30 Distance: 20 cm` or `Angle: 30°, Distance: 20cm`.
    Labelled,
    /// One record per sweep: `label,d0,d1,…,dN` at a configured start angle and step.
    PerSweep,
}

impl Dialect {
    /// Every dialect, `Auto` first.
    pub const ALL: [Dialect; 10] = [
        Dialect::Auto,
        Dialect::Sonarmap,
        Dialect::Lines,
        Dialect::Period,
        Dialect::Star,
        Dialect::Semicolon,
        Dialect::Colon,
        Dialect::Paren,
        Dialect::Labelled,
        Dialect::PerSweep,
    ];

    /// The name used on the command line, in the page and in recordings.
    pub fn name(self) -> &'static str {
        match self {
            Dialect::Auto => "auto",
            Dialect::Sonarmap => "sonarmap",
            Dialect::Lines => "lines",
            Dialect::Period => "period",
            Dialect::Star => "star",
            Dialect::Semicolon => "semicolon",
            Dialect::Colon => "colon",
            Dialect::Paren => "paren",
            Dialect::Labelled => "labelled",
            Dialect::PerSweep => "per-sweep",
        }
    }

    /// A short description with an example, for help texts and the page.
    pub fn example(self) -> &'static str {
        match self {
            Dialect::Auto => "detect from the first records",
            Dialect::Sonarmap => "sonarmap firmware: 90,123.4 / 90,- / #sweep,1",
            Dialect::Lines => "90,123.4 lines (optional ,tag)",
            Dialect::Period => "90,123. records, no newline",
            Dialect::Star => "90*123#",
            Dialect::Semicolon => "90,123;",
            Dialect::Colon => "90:123 lines",
            Dialect::Paren => "(90, 123) lines",
            Dialect::Labelled => "Angle: 90 Distance: 123 cm",
            Dialect::PerSweep => "label,d0,d1,…,dN per sweep",
        }
    }

    /// Parses a dialect name.
    pub fn parse(s: &str) -> Result<Self, ConfigError> {
        Dialect::ALL.into_iter().find(|d| d.name().eq_ignore_ascii_case(s.trim())).ok_or_else(|| ConfigError::Unknown {
            what: "dialect",
            value: s.to_string(),
            choices: names(Dialect::ALL.map(Dialect::name)),
        })
    }

    /// The bytes that end a record in this dialect (besides LF, which always does).
    pub(crate) fn terminators(self) -> &'static [u8] {
        match self {
            Dialect::Period => b".",
            Dialect::Star => b"#",
            Dialect::Semicolon => b";",
            _ => b"",
        }
    }
}

impl fmt::Display for Dialect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What the distance numbers measure.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Units {
    /// Centimetres.
    #[default]
    Cm,
    /// Millimetres.
    Mm,
    /// Metres.
    M,
    /// Inches.
    Inch,
    /// Echo time in µs, there and back (what `pulseIn` returns).
    Us,
    /// Echo time in µs, one way (some kits halve it before printing).
    UsOneWay,
}

/// Speed of sound at about 20 °C, cm per µs.
pub const SOUND_CM_PER_US: f64 = 0.0343;

impl Units {
    /// Every unit.
    pub const ALL: [Units; 6] = [Units::Cm, Units::Mm, Units::M, Units::Inch, Units::Us, Units::UsOneWay];

    /// The name used on the command line, in the page and in recordings.
    pub fn name(self) -> &'static str {
        match self {
            Units::Cm => "cm",
            Units::Mm => "mm",
            Units::M => "m",
            Units::Inch => "in",
            Units::Us => "us",
            Units::UsOneWay => "us-one-way",
        }
    }

    /// Parses a unit name (`inch` and `µs` are accepted too).
    pub fn parse(s: &str) -> Result<Self, ConfigError> {
        let t = s.trim().to_ascii_lowercase();
        let t = match t.as_str() {
            "inch" | "inches" => "in",
            "µs" | "usec" => "us",
            other => other,
        };
        Units::ALL.into_iter().find(|u| u.name() == t).ok_or_else(|| ConfigError::Unknown {
            what: "units",
            value: s.to_string(),
            choices: names(Units::ALL.map(Units::name)),
        })
    }

    /// A distance in these units, in centimetres.
    pub fn to_cm(self, v: f64) -> f64 {
        match self {
            Units::Cm => v,
            Units::Mm => v / 10.0,
            Units::M => v * 100.0,
            Units::Inch => v * 2.54,
            Units::Us => v * SOUND_CM_PER_US / 2.0,
            Units::UsOneWay => v * SOUND_CM_PER_US,
        }
    }
}

impl fmt::Display for Units {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// How a rig's angle maps to our bearing: `bearing = offset + direction × angle`.
///
/// Ours (the default) is 0° at the right, counter-clockwise. A rig printing 0° ahead and
/// positive to the right (signed −90…+90, or "0° up, clockwise") is `offset 90, direction -1`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct AngleConvention {
    /// Our bearing of the rig's 0°, degrees.
    pub offset_deg: f64,
    /// +1 when the rig's angle grows counter-clockwise, −1 when clockwise.
    pub direction: f64,
}

impl Default for AngleConvention {
    fn default() -> Self {
        AngleConvention { offset_deg: 0.0, direction: 1.0 }
    }
}

impl AngleConvention {
    /// Our bearing for a rig angle.
    pub fn bearing(&self, angle: f64) -> f64 {
        self.offset_deg + self.direction * angle
    }
}

/// What counts as "no echo" besides 0 and `-`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NoEcho {
    /// A value the rig prints for no echo (compared before unit conversion), e.g. 308.7.
    pub sentinel: Option<f64>,
    /// Ranges beyond this (cm) are no echo: the HC-SR04 reads to about 400 cm, and a missed echo
    /// often prints as 641 or 646.9 from its 38 ms pulse.
    pub max_range_cm: f64,
}

impl Default for NoEcho {
    fn default() -> Self {
        NoEcho { sentinel: None, max_range_cm: 400.0 }
    }
}

/// Where the readings of a per-sweep record point.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepLayout {
    /// The rig angle of the first distance.
    pub start_deg: f64,
    /// Degrees between consecutive distances (negative when the servo runs down).
    pub step_deg: f64,
}

impl Default for SweepLayout {
    fn default() -> Self {
        SweepLayout { start_deg: 0.0, step_deg: 1.0 }
    }
}

/// A rig's range calibration: `range' = scale · range + offset` (cm, after the units), for
/// rigs whose firmware reads short (`duration * 0.034 / 2` truncated to whole cm is 1–2 % low).
/// `sonarmap calibrate` fits it from objects at known distances.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RangeCalibration {
    /// The factor, above 0 (1: none).
    pub scale: f64,
    /// Added after scaling, cm (0: none).
    pub offset_cm: f64,
}

impl Default for RangeCalibration {
    fn default() -> Self {
        RangeCalibration { scale: 1.0, offset_cm: 0.0 }
    }
}

impl RangeCalibration {
    /// The largest scale accepted (and 1 / it the smallest).
    pub const MAX_SCALE: f64 = 10.0;
    /// The largest offset accepted, either way, cm.
    pub const MAX_OFFSET_CM: f64 = 1000.0;

    /// True when it changes nothing.
    pub fn is_identity(&self) -> bool {
        self.scale == 1.0 && self.offset_cm == 0.0
    }

    /// A range, calibrated; `None` when it falls to 0 or below (no echo).
    pub fn apply(&self, range_cm: f64) -> Option<f64> {
        if self.is_identity() {
            return Some(range_cm);
        }
        Some(self.scale * range_cm + self.offset_cm).filter(|&r| r > 0.0)
    }

    /// This calibration followed by `then`: `then(self(r))`.
    pub fn then(&self, then: RangeCalibration) -> RangeCalibration {
        RangeCalibration { scale: then.scale * self.scale, offset_cm: then.scale * self.offset_cm + then.offset_cm }
    }
}

/// Every decoder setting.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DecoderConfig {
    /// Record syntax (or auto-detection).
    pub dialect: Dialect,
    /// Units of the distance numbers.
    pub units: Units,
    /// No-echo rules.
    pub no_echo: NoEcho,
    /// Angle convention.
    pub angle: AngleConvention,
    /// Angles of per-sweep records.
    pub sweep_layout: SweepLayout,
    /// The range calibration, applied after the units and the no-echo rules.
    #[serde(default)]
    pub range: RangeCalibration,
    /// Drop the first record as partial (a live port joined mid-record), unless it is our
    /// firmware's hello. Counted apart from bad records.
    pub live: bool,
}

impl DecoderConfig {
    /// Checks the numbers: finite, a positive range limit, a direction of ±1, a non-zero step.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let bad = |what: &'static str, v: f64| Err(ConfigError::Value { what, value: v });
        if !(self.no_echo.max_range_cm.is_finite() && self.no_echo.max_range_cm > 0.0) {
            return bad("maximum range (cm)", self.no_echo.max_range_cm);
        }
        if let Some(s) = self.no_echo.sentinel {
            if !s.is_finite() {
                return bad("no-echo value", s);
            }
        }
        if !self.angle.offset_deg.is_finite() {
            return bad("angle offset (degrees)", self.angle.offset_deg);
        }
        if self.angle.direction != 1.0 && self.angle.direction != -1.0 {
            return bad("angle direction (1 or -1)", self.angle.direction);
        }
        if !self.sweep_layout.start_deg.is_finite() {
            return bad("sweep start angle", self.sweep_layout.start_deg);
        }
        if !(self.sweep_layout.step_deg.is_finite() && self.sweep_layout.step_deg != 0.0) {
            return bad("sweep step (degrees, not 0)", self.sweep_layout.step_deg);
        }
        let max = RangeCalibration::MAX_SCALE;
        if !(1.0 / max..=max).contains(&self.range.scale) {
            return bad("range scale (from 0.1 to 10)", self.range.scale);
        }
        if !(-RangeCalibration::MAX_OFFSET_CM..=RangeCalibration::MAX_OFFSET_CM).contains(&self.range.offset_cm) {
            return bad("range offset (cm, from -1000 to 1000)", self.range.offset_cm);
        }
        Ok(())
    }

    /// The settings for a stream that follows one decoded as `previous` (a reconnect): the
    /// dialect found before is kept, so the new stream needs no detection.
    pub fn continued(&self, previous: Dialect) -> DecoderConfig {
        let dialect = if self.dialect == Dialect::Auto && previous != Dialect::Auto { previous } else { self.dialect };
        DecoderConfig { dialect, ..*self }
    }

    /// The settings as `key=value` words, for recording headers (read back by [`Self::apply`]).
    pub fn to_words(&self) -> String {
        let mut s = format!(
            "dialect={} units={} max-range={} angle-offset={} angle-direction={} sweep-start={} sweep-step={}",
            self.dialect,
            self.units,
            shortest(self.no_echo.max_range_cm),
            shortest(self.angle.offset_deg),
            shortest(self.angle.direction),
            shortest(self.sweep_layout.start_deg),
            shortest(self.sweep_layout.step_deg)
        );
        if let Some(v) = self.no_echo.sentinel {
            s.push_str(&format!(" no-echo={}", shortest(v)));
        }
        if !self.range.is_identity() {
            s.push_str(&format!(
                " range-scale={} range-offset={}",
                shortest(self.range.scale),
                shortest(self.range.offset_cm)
            ));
        }
        if self.live {
            s.push_str(" live=true");
        }
        s
    }

    /// Settings from `key=value` words (as [`Self::to_words`] writes them) over the defaults.
    /// Used to hand the page's settings to its file-reading worker.
    pub fn from_words(words: &str) -> Result<DecoderConfig, ConfigError> {
        let mut c = DecoderConfig::default();
        for word in words.split_whitespace() {
            let (k, v) = word.split_once('=').ok_or_else(|| ConfigError::UnknownSetting(word.to_string()))?;
            c.apply(k, v)?;
        }
        Ok(c)
    }

    /// Applies one `key=value` setting (the CLI's option names without `--`). On error nothing
    /// changes.
    pub fn apply(&mut self, key: &str, value: &str) -> Result<(), ConfigError> {
        let num = |what: &'static str| -> Result<f64, ConfigError> {
            crate::numfmt::parse_f64(value.trim())
                .filter(|v| v.is_finite())
                .ok_or_else(|| ConfigError::NotANumber { what, value: value.to_string() })
        };
        let mut next = *self;
        match key {
            "dialect" => next.dialect = Dialect::parse(value)?,
            "units" => next.units = Units::parse(value)?,
            "max-range" => next.no_echo.max_range_cm = num("max-range")?,
            "no-echo" => next.no_echo.sentinel = Some(num("no-echo")?),
            "angle-offset" => next.angle.offset_deg = num("angle-offset")?,
            "angle-direction" => {
                next.angle.direction = match value.trim() {
                    "ccw" | "1" | "+1" => 1.0,
                    "cw" | "-1" => -1.0,
                    _ => {
                        return Err(ConfigError::NotANumber {
                            what: "angle-direction (ccw or cw)",
                            value: value.into(),
                        })
                    }
                }
            }
            "sweep-start" => next.sweep_layout.start_deg = num("sweep-start")?,
            "sweep-step" => next.sweep_layout.step_deg = num("sweep-step")?,
            "range-scale" => next.range.scale = num("range-scale")?,
            "range-offset" => next.range.offset_cm = num("range-offset")?,
            "live" => next.live = value.trim() == "true",
            _ => return Err(ConfigError::UnknownSetting(key.to_string())),
        }
        next.validate()?;
        *self = next;
        Ok(())
    }
}

fn names<const N: usize>(list: [&'static str; N]) -> String {
    list.join(", ")
}

/// A decoder setting that cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub enum ConfigError {
    /// A name not among the choices.
    Unknown {
        /// The setting, e.g. "dialect".
        what: &'static str,
        /// The name given.
        value: String,
        /// The names it may be, comma-separated.
        choices: String,
    },
    /// Not a number.
    NotANumber {
        /// The setting, e.g. "max-range".
        what: &'static str,
        /// The text given.
        value: String,
    },
    /// A number out of range.
    Value {
        /// The setting, e.g. "sweep-step".
        what: &'static str,
        /// The number given.
        value: f64,
    },
    /// A setting we do not have.
    UnknownSetting(String),
}

impl fmt::Display for ConfigError {
    // The values quoted come from users (links, session files, recordings): excerpts only.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ConfigError::Unknown { what, value, choices } => {
                write!(f, "unknown {what} `{}`: choose one of {choices}", excerpt(value))
            }
            ConfigError::NotANumber { what, value } => write!(f, "{what} takes a number, not `{}`", excerpt(value)),
            ConfigError::Value { what, value } => write!(f, "{what} cannot be {}", shortest(*value)),
            ConfigError::UnknownSetting(k) => write!(f, "unknown decoder setting `{}`", excerpt(k)),
        }
    }
}

impl std::error::Error for ConfigError {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for d in Dialect::ALL {
            assert_eq!(Dialect::parse(d.name()), Ok(d));
        }
        for u in Units::ALL {
            assert_eq!(Units::parse(u.name()), Ok(u));
        }
        assert_eq!(Units::parse("Inches"), Ok(Units::Inch));
        assert!(Dialect::parse("morse").unwrap_err().to_string().contains("period"));
    }

    #[test]
    fn unit_conversions() {
        assert_eq!(Units::Mm.to_cm(125.0), 12.5);
        assert_eq!(Units::M.to_cm(1.5), 150.0);
        assert!((Units::Inch.to_cm(10.0) - 25.4).abs() < 1e-12);
        // 5831 µs round trip ≈ 100 cm.
        assert!((Units::Us.to_cm(5831.0) - 100.0).abs() < 0.01);
        assert!((Units::UsOneWay.to_cm(2915.5) - 100.0).abs() < 0.01);
    }

    #[test]
    fn words_round_trip() {
        let mut c = DecoderConfig::default();
        c.apply("dialect", "period").expect("ok");
        c.apply("units", "mm").expect("ok");
        c.apply("no-echo", "308.7").expect("ok");
        c.apply("angle-offset", "90").expect("ok");
        c.apply("angle-direction", "cw").expect("ok");
        c.apply("sweep-step", "-1").expect("ok");
        assert_eq!(DecoderConfig::from_words(&c.to_words()), Ok(c));
        assert!(DecoderConfig::from_words("dialect").is_err());
        assert!(c.apply("sweep-step", "0").is_err());
        assert!(c.apply("max-range", "-3").is_err());
        assert!(c.apply("colour", "red").is_err());
    }

    #[test]
    fn conventions() {
        let signed = AngleConvention { offset_deg: 90.0, direction: -1.0 };
        assert_eq!(signed.bearing(0.0), 90.0);
        assert_eq!(signed.bearing(90.0), 0.0);
        assert_eq!(signed.bearing(-90.0), 180.0);
    }
}
