//! The session file: one file holding the data (a recording or the log as uploaded), the decoder
//! settings, the page's settings, the accumulation range, hand-set poses and the timeline's
//! place — everything needed to reopen exactly the same view.
//!
//! JSON, with the data's bytes escaped (lossless for any bytes):
//! `{"sonarmap_session": 1, "source": …, "settings": "threshold=…", "decoder": "dialect=… …",
//!   "accumulate": [1, 12] | null, "poses": [{first, last, pose}], "cursor": 3 | null,
//!   "data": "escaped bytes"}`
//!
//! Opening one in the page ([`open_in`]) replaces the source through the session's one way,
//! [`Session::replace_source`], then restores the saved view: the file's settings and decoder
//! settings become the preferences (the user asked for that view); the preferences it does not
//! hold (beam cone, ground truth, zoom and pan) stay as they were.

use std::fmt;

use crate::session::{Session, SessionError};
use crate::settings::Settings;
use crate::source::Source;
use sonarmap_core::decode::{escape_bytes, unescape_bytes, DecoderConfig};
use sonarmap_core::json::{self, JsonError, Value};
use sonarmap_core::pose::{Pose, PoseSpan};

/// The format version this build writes and reads.
pub const VERSION: u64 = 1;

/// A session file that cannot be opened.
#[derive(Debug, PartialEq)]
pub enum SessionFileError {
    /// Not JSON, or not a session file.
    Malformed(String),
    /// Written by a newer sonarmap.
    Newer(u64),
    /// The data inside it could not be opened.
    Data(String),
}

impl fmt::Display for SessionFileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SessionFileError::Malformed(why) => write!(f, "not a readable sonarmap session file: {why}"),
            SessionFileError::Newer(v) => {
                write!(
                    f,
                    "this session file is format {v}, newer than this sonarmap reads ({VERSION}): update sonarmap"
                )
            }
            SessionFileError::Data(why) => write!(f, "the session's data cannot be opened: {why}"),
        }
    }
}

impl std::error::Error for SessionFileError {}

/// True when `bytes` look like a session file.
pub fn is_session_file(bytes: &[u8]) -> bool {
    let head = &bytes[..bytes.len().min(200)];
    // The head's valid UTF-8 start (whitespace, then `{`), and the ASCII key anywhere in its
    // bytes: what a lossy decoding would give, without its code in the page.
    let valid = match std::str::from_utf8(head) {
        Ok(text) => text,
        Err(e) => std::str::from_utf8(&head[..e.valid_up_to()]).unwrap_or_default(),
    };
    valid.trim_start().starts_with('{') && sonarmap_core::find::find_bytes(head, b"\"sonarmap_session\"").is_some()
}

/// Writes a session file of `session`, whose data is `data` (the uploaded bytes, or the
/// recording's text), decoded with `decoder`. The Sweeps shown are written as chosen, even
/// when they were the source's default: a live session's reopens as a file, whose default
/// differs, and must show the same sweeps.
pub fn write(session: &Session, data: &[u8], decoder: &DecoderConfig) -> String {
    let settings = Settings {
        persistence: Some(session.persistence()),
        dialect: decoder.dialect,
        units: decoder.units,
        range: decoder.range,
        ..session.settings()
    };
    let accumulate = match session.analysis().scope() {
        sonarmap_core::analysis::Scope::Range { first, last } => Some((first, last)),
        sonarmap_core::analysis::Scope::All => Some((1, usize::MAX)),
        sonarmap_core::analysis::Scope::PerSweep => None,
    };
    let doc = Written {
        sonarmap_session: VERSION,
        generator: concat!("sonarmap ", env!("CARGO_PKG_VERSION")),
        source: session.source(),
        settings: settings.to_query(),
        decoder: decoder.to_words(),
        accumulate,
        poses: session.analysis().spans(),
        cursor: session.cursor(),
        data: escape_bytes(data),
    };
    // serde_json's bytes without serde_json in the page (core::pretty).
    sonarmap_core::pretty::to_string_pretty(&doc).unwrap_or_default()
}

/// A session file as written, fields in this order. Plain structs rather than a JSON value
/// built at run time: the page's module then carries no JSON value type.
#[derive(serde::Serialize)]
struct Written<'a> {
    sonarmap_session: u64,
    generator: &'static str,
    source: &'a str,
    settings: String,
    decoder: String,
    accumulate: Option<(usize, usize)>,
    poses: &'a [PoseSpan],
    cursor: Option<usize>,
    data: String,
}

/// The fields a session file may hold (unknown ones, `generator` or a newer build's, are
/// ignored); every one is optional here, so that a missing one is reported by name.
const READ_FIELDS: [&str; 8] =
    ["sonarmap_session", "source", "settings", "decoder", "accumulate", "poses", "cursor", "data"];

/// A hand-set pose span as written: `{"first", "last", "pose": {"x", "y", "heading_deg"}}`.
fn pose_span(v: &Value<'_>) -> Result<PoseSpan, JsonError> {
    let [first, last, pose] = v.fields(&["first", "last", "pose"], "struct PoseSpan", false)?;
    let whole = |value, name| json::required(v, value, name).and_then(Value::u64).map(index);
    let pose = json::required(v, pose, "pose")?;
    let [x, y, h] = pose.fields(&["x", "y", "heading_deg"], "struct Pose", false)?;
    let number = |value, name| json::required(pose, value, name).and_then(Value::f64);
    Ok(PoseSpan {
        first: whole(first, "first")?,
        last: whole(last, "last")?,
        pose: Pose { x: number(x, "x")?, y: number(y, "y")?, heading_deg: number(h, "heading_deg")? },
    })
}

/// A count as written (`all` is written as the range 1..=usize::MAX, which is smaller in a
/// 32-bit page).
fn index(v: u64) -> usize {
    v.min(usize::MAX as u64) as usize
}

/// A string the file must hold, or `no `{key}``.
fn need<'s>(value: Option<&'s str>, key: &str) -> Result<&'s str, SessionFileError> {
    value.ok_or_else(|| SessionFileError::Malformed(format!("no `{key}`")))
}

/// A string field: absent or `null` is `None`.
fn given_str<'v>(value: Option<&'v Value<'_>>) -> Result<Option<&'v str>, JsonError> {
    given(value).map(Value::str).transpose()
}

/// `value`, unless it is absent or `null`.
fn given<'v, 'a>(value: Option<&'v Value<'a>>) -> Option<&'v Value<'a>> {
    value.filter(|v| !v.is_null())
}

/// A session file read back: the session and the settings the page should show.
pub struct Opened {
    /// The session, at the saved view.
    pub session: Session,
    /// The decoder settings it used.
    pub decoder: DecoderConfig,
    /// The page's settings.
    pub settings: Settings,
    /// The data bytes (to keep for re-decoding and saving again).
    pub data: Vec<u8>,
}

/// What a session file holds, before it is opened.
pub struct Parts {
    /// The source's name.
    pub source: String,
    /// The data bytes.
    pub data: Vec<u8>,
    /// Its decoder settings.
    pub decoder: DecoderConfig,
    /// The page's settings.
    pub settings: Settings,
    /// Poses set by hand.
    pub poses: Vec<PoseSpan>,
    /// The accumulated sweep range, if any.
    pub accumulate: Option<(usize, usize)>,
    /// The timeline's sweep, if set.
    pub cursor: Option<usize>,
}

/// Reads a session file's parts (the CLI uses its data, decoder settings and poses).
pub fn read_parts(bytes: &[u8]) -> Result<Parts, SessionFileError> {
    let malformed = SessionFileError::Malformed;
    let json = std::str::from_utf8(bytes).map_err(|e| malformed(e.to_string()))?;
    let located = |e: JsonError| malformed(e.located(json));
    let doc = json::parse(json).map_err(located)?;
    let [version, source, settings, decoder, accumulate, poses, cursor, data] =
        doc.fields(&READ_FIELDS, "struct Read", false).map_err(located)?;
    let version = given(version).map(Value::u64).transpose().map_err(located)?;
    let version = version.ok_or_else(|| malformed("no version".into()))?;
    if version > VERSION {
        return Err(SessionFileError::Newer(version));
    }
    let string = |v| given_str(v).map_err(located);
    let (source, query, words, data) = (string(source)?, string(settings)?, string(decoder)?, string(data)?);
    let accumulate = given(accumulate)
        .map(|v| v.tuple::<2>("a tuple of size 2").and_then(|[a, b]| Ok((index(a.u64()?), index(b.u64()?)))))
        .transpose()
        .map_err(located)?;
    let poses = match poses {
        Some(p) => p.array().and_then(|p| p.iter().map(pose_span).collect()).map_err(located)?,
        None => Vec::new(),
    };
    let cursor = given(cursor).map(Value::u64).transpose().map_err(located)?.map(index);
    let data = unescape_bytes(need(data, "data")?).ok_or_else(|| malformed("bad escapes in `data`".into()))?;
    let mut decoder = DecoderConfig::default();
    for word in need(words, "decoder")?.split_whitespace() {
        let (k, v) = word
            .split_once('=')
            .ok_or_else(|| malformed(format!("decoder word `{}`", sonarmap_core::excerpt::excerpt(word))))?;
        decoder.apply(k, v).map_err(|e| malformed(e.to_string()))?;
    }
    let (settings, problems) = crate::settings_query::from_query(need(query, "settings")?, Settings::default());
    if let Some(p) = problems.first() {
        return Err(malformed(p.clone()));
    }
    Ok(Parts { source: need(source, "source")?.to_string(), data, decoder, settings, poses, accumulate, cursor })
}

impl Parts {
    /// The data as a source, decoded with the file's decoder settings (never as a live port).
    pub fn open_source(&self) -> Result<Source, SessionFileError> {
        Source::open(&self.source, &self.data, DecoderConfig { live: false, ..self.decoder }).map_err(data_error)
    }

    /// Brings `session`, showing this file's source, to the saved view: the file's settings
    /// and decoder settings become the preferences, and its poses, accumulated range and
    /// timeline place are set.
    pub fn restore_view(&self, session: &mut Session) -> Result<(), SessionFileError> {
        session.set_decoder(self.decoder);
        session.apply_settings(&self.settings).map_err(data_error)?;
        for span in &self.poses {
            session.set_pose(*span).map_err(data_error)?;
        }
        if let Some(range) = self.accumulate {
            session.set_accumulate(Some(range)).map_err(data_error)?;
        }
        session.set_cursor(self.cursor);
        Ok(())
    }
}

fn data_error(e: SessionError) -> SessionFileError {
    SessionFileError::Data(e.to_string())
}

/// Opens a session file in `session`: its data replaces the source on show (keeping the
/// preferences, see the module docs), then the saved view is restored. Returns what the file
/// held. Nothing changes if the file or its data cannot be read.
pub fn open_in(session: &mut Session, bytes: &[u8]) -> Result<Parts, SessionFileError> {
    let parts = read_parts(bytes)?;
    session.replace_source(parts.open_source()?).map_err(data_error)?;
    parts.restore_view(session)?;
    Ok(parts)
}

/// Reads a session file and rebuilds its view in a session of its own.
pub fn read(bytes: &[u8]) -> Result<Opened, SessionFileError> {
    let mut session = Session::demo();
    let Parts { decoder, settings, data, .. } = open_in(&mut session, bytes)?;
    Ok(Opened { session, decoder, settings, data })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sonarmap_core::cluster::{Method, Params};
    use sonarmap_core::pose::Pose;

    #[test]
    fn a_session_reopens_to_the_same_view() {
        let mut text = String::from("9junk\u{1}\n");
        for k in 0..3 {
            let angles: Vec<i32> = if k % 2 == 0 { (0..=20).collect() } else { (0..=20).rev().collect() };
            for a in angles {
                text.push_str(&format!("{a},{}\n", if a < 10 { 50 } else { 0 }));
            }
        }
        let mut s = Session::open("three.txt", text.as_bytes(), Params::default()).expect("opens");
        s.set_pose(PoseSpan { first: 2, last: 2, pose: Pose { x: 10.0, y: 5.0, heading_deg: 3.0 } }).expect("ok");
        s.set_accumulate(Some((1, 3))).expect("ok");
        s.set_min_neighbours(2).expect("ok");
        let file = write(&s, text.as_bytes(), &DecoderConfig::default());
        assert!(is_session_file(file.as_bytes()));
        let back = read(file.as_bytes()).expect("reads");
        assert_eq!(back.session.rows(), s.rows());
        assert_eq!(back.session.params(), s.params());
        assert_eq!(back.session.params().method(), Method::Linkage);
        assert_eq!(back.data, text.as_bytes());
        assert_eq!(back.session.log().stats.bad, 1, "bad lines come back too");
        let newer = file.replace("\"sonarmap_session\": 1", "\"sonarmap_session\": 7");
        assert_eq!(read(newer.as_bytes()).err(), Some(SessionFileError::Newer(7)));
        assert!(matches!(read(b"{\"sonarmap_session\": 1"), Err(SessionFileError::Malformed(_))));
        let missing = read(b"{\"sonarmap_session\": 1, \"source\": \"x\"}").err();
        assert_eq!(missing, Some(SessionFileError::Malformed("no `data`".into())));
        // Hand-set poses are never dropped silently: a damaged list is an error.
        let damaged = file.replacen("\"first\": 2", "\"first\": \"two\"", 1);
        assert_ne!(damaged, file);
        assert!(matches!(read(damaged.as_bytes()), Err(SessionFileError::Malformed(m)) if m.contains("invalid type")));
        // Accumulating every sweep is written as 1..=usize::MAX and read back as such.
        s.set_accumulate(Some((1, usize::MAX))).expect("ok");
        let all = read(write(&s, text.as_bytes(), &DecoderConfig::default()).as_bytes()).expect("reads");
        assert_eq!(all.session.analysis().scope(), s.analysis().scope());
    }

    #[test]
    fn a_head_is_read_as_its_lossy_text_would_be() {
        let lossy = |b: &[u8]| {
            let t = String::from_utf8_lossy(&b[..b.len().min(200)]);
            t.trim_start().starts_with('{') && t.contains("\"sonarmap_session\"")
        };
        let key = "\"sonarmap_session\"";
        let long = "x".repeat(180);
        for head in [
            format!(" \u{a0}\n{{{key}: 1"),
            format!("\u{feff}{{{key}"),
            format!("{{\u{e9}{key}"),
            format!("{{{long}{key}"),
            format!("x{{{key}"),
            String::new(),
        ] {
            for bad in [&b""[..], b"\xff", b"\xc3", b"\xe2\x80"] {
                for at in [0, 1, head.len()] {
                    let mut b = head.as_bytes().to_vec();
                    let at = at.min(b.len());
                    b.splice(at..at, bad.iter().copied());
                    assert_eq!(is_session_file(&b), lossy(&b), "{b:?}");
                }
            }
        }
        assert!(is_session_file(format!("\n {{{key}: 1}}").as_bytes()));
    }
}
