//! The page's settings as a short query string: saved across reloads and carried by share links.
//!
//! `threshold=10&min_weight=1&method=sweep&min_neighbours=1&estimate=mean&particles=1&lines=1&sweeps=all&dialect=auto&units=cm`
//! Unknown keys are ignored (links from newer versions still open); a bad value is skipped and
//! reported, the others still apply.

use sonarmap_core::cluster::Params;
use sonarmap_core::decode::{DecoderConfig, Dialect, Units};
use sonarmap_render::Persistence;

/// Everything a shared link or a reload restores.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    /// Clustering parameters.
    pub params: Params,
    /// Raw particles shown.
    pub particles: bool,
    /// Detection lines shown.
    pub lines: bool,
    /// Which sweeps are shown.
    pub persistence: Persistence,
    /// Decoder dialect.
    pub dialect: Dialect,
    /// Decoder units.
    pub units: Units,
    /// The simulated rig's scene: a preset's name, a scene's JSON, or `off` (the recorded demo
    /// sweep); `None` leaves the page's default.
    pub scene: Option<String>,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            params: Params::default(),
            particles: true,
            lines: true,
            persistence: Persistence::All,
            dialect: Dialect::Auto,
            units: Units::Cm,
            scene: None,
        }
    }
}

/// Percent-encodes everything but unreserved characters (for a scene's JSON in a link).
pub fn percent_encode(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for b in s.bytes() {
        if b.is_ascii_alphanumeric() || b"-_.~".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Undoes [`percent_encode`] (and any `%XX`); `None` for a malformed escape or bytes that are
/// not UTF-8.
pub fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut k = 0;
    while k < b.len() {
        if b[k] == b'%' {
            let hex = s.get(k + 1..k + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            k += 3;
        } else {
            out.push(b[k]);
            k += 1;
        }
    }
    String::from_utf8(out).ok()
}

fn persistence_word(p: Persistence) -> String {
    match p {
        Persistence::All => "all".into(),
        Persistence::Current => "current".into(),
        Persistence::Last(n) => format!("last{n}"),
    }
}

impl Settings {
    /// The settings as a query string (without `?`).
    pub fn to_query(&self) -> String {
        let p = &self.params;
        let q = format!(
            "threshold={}&min_weight={}&method={}&min_neighbours={}&estimate={}&particles={}&lines={}&sweeps={}&dialect={}&units={}",
            sonarmap_core::numfmt::fmt_num(p.threshold_cm(), 3),
            p.min_weight(),
            p.method(),
            p.min_neighbours(),
            p.estimator(),
            u8::from(self.particles),
            u8::from(self.lines),
            persistence_word(self.persistence),
            self.dialect,
            self.units
        );
        match &self.scene {
            Some(scene) => format!("{q}&scene={}", percent_encode(scene)),
            None => q,
        }
    }

    /// Reads a query string (with or without `?`) over `base`; returns the result and a message
    /// for each value that could not be used. (The reading is [`crate::settings_query`]'s.)
    pub fn from_query(query: &str, base: Settings) -> (Settings, Vec<String>) {
        crate::settings_query::from_query(query, base)
    }

    /// The decoder settings with this dialect and units.
    pub fn decoder(&self, base: DecoderConfig) -> DecoderConfig {
        DecoderConfig { dialect: self.dialect, units: self.units, ..base }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sonarmap_core::cluster::Method;

    #[test]
    fn a_scene_travels_in_a_link() {
        let json = r#"{"name":"my desk & co","objects":[{"kind":"round","centre":[0,100],"radius":3.3}]}"#;
        let s = Settings { scene: Some(json.into()), ..Settings::default() };
        let q = s.to_query();
        assert!(!q.contains('{') && !q.contains('"') && !q.contains(' ') && q.contains("&scene=%7B"), "{q}");
        assert_eq!(Settings::from_query(&q, Settings::default()), (s, vec![]));
        let (t, problems) = Settings::from_query("scene=%zz", Settings::default());
        assert_eq!(t.scene, None);
        assert!(problems[0].contains("scene"));
        assert_eq!(percent_decode("caf%C3%A9"), Some("café".into()));
    }

    #[test]
    fn round_trip_and_bad_values() {
        let s = Settings {
            params: Params::new(12.5, 3, Method::Linkage).and_then(|p| p.with_min_neighbours(4)).expect("valid"),
            lines: false,
            persistence: Persistence::Last(10),
            dialect: Dialect::Period,
            units: Units::Mm,
            ..Settings::default()
        };
        let q = s.to_query();
        assert_eq!(Settings::from_query(&format!("?{q}"), Settings::default()), (s, vec![]));
        let (t, problems) =
            Settings::from_query("threshold=0&min_weight=abc&method=sweep&future=1&sweeps=last0", Settings::default());
        assert_eq!(problems.len(), 3, "{problems:?}");
        assert_eq!(t.params.threshold_cm(), 10.0);
        assert_eq!(t.params.method(), Method::Sweep);
    }
}
