//! The page's settings as a short query string: saved across reloads and carried by share links.
//!
//! `threshold=10&min_weight=1&method=sweep&min_neighbours=1&estimate=mean&particles=1&lines=1&sweeps=auto&dialect=auto&units=cm&rule=fixed&bridge=0&beam=15&range_scale=1&range_offset=0`
//! Writing is here; reading ([`Settings::from_query`]) is [`crate::settings_query`]'s, which
//! imports this module (never the other way). Values are percent-encoded ([`crate::percent`]).

use sonarmap_core::cluster::Params;
use sonarmap_core::decode::{DecoderConfig, Dialect, RangeCalibration, Units};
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
    /// Which sweeps are shown; `None` (`sweeps=auto`): the source's default.
    pub persistence: Option<Persistence>,
    /// Decoder dialect.
    pub dialect: Dialect,
    /// Decoder units.
    pub units: Units,
    /// The decoder's range calibration.
    pub range: RangeCalibration,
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
            persistence: None,
            dialect: Dialect::Auto,
            units: Units::Cm,
            range: RangeCalibration::default(),
            scene: None,
        }
    }
}

/// The minimum weight a first visit to the simulated rig starts from: [`Settings::start_classroom`].
pub const CLASSROOM_MIN_WEIGHT: u64 = 3;
/// The bridge a first visit to the simulated rig starts from: one stray echo inside an object's
/// arc does not cut it in three (the demo's six sweeps: 187 clusters at bridge 0, 140 at 1).
pub const CLASSROOM_BRIDGE: u64 = 1;

impl Settings {
    /// Where a first visit to the page's simulated rig starts (issue 17: at the paper's
    /// defaults the demo showed 58 clusters, 18 of them false, for 4 objects): the paper's
    /// threshold, method and Sweeps, with a minimum weight of [`CLASSROOM_MIN_WEIGHT`] — so lone
    /// spurious echoes stay grey specks and what is left is the objects — and a bridge of
    /// [`CLASSROOM_BRIDGE`], unless the page's address (`query`) sets them. The CLI, files and the recorded demo sweep keep the paper's
    /// defaults ([`Settings::default`]).
    pub fn start_classroom(&mut self, query: &str) {
        if !sets(query, "min_weight=") {
            self.params = self.params.with_min_weight(CLASSROOM_MIN_WEIGHT).unwrap_or(self.params);
        }
        if !sets(query, "bridge=") {
            self.params = self.params.with_bridge(CLASSROOM_BRIDGE).unwrap_or(self.params);
        }
    }
}

/// Whether the query string sets `key` (given with its `=`).
fn sets(query: &str, key: &str) -> bool {
    query.split('&').any(|p| p.trim_start_matches('?').starts_with(key))
}

/// The `sweeps=` word for a Sweeps choice (`auto`: none made).
pub fn persistence_word(p: Option<Persistence>) -> String {
    match p {
        None => "auto".into(),
        Some(Persistence::All) => "all".into(),
        Some(Persistence::Current) => "current".into(),
        Some(Persistence::Last(n)) => format!("last{n}"),
    }
}

/// Reads a `sweeps=` word: `auto`, `all`, `current` or `lastN` (N from 1 to 1000).
pub fn parse_persistence(word: &str) -> Result<Option<Persistence>, String> {
    match word {
        "auto" => Ok(None),
        "all" => Ok(Some(Persistence::All)),
        "current" => Ok(Some(Persistence::Current)),
        w => w
            .strip_prefix("last")
            .filter(|n| n.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|n| n.parse::<u32>().ok())
            .filter(|n| (1..=1000).contains(n))
            .map(|n| Some(Persistence::Last(n)))
            .ok_or_else(|| {
                format!(
                    "sweeps `{}`: use auto, all, current or lastN (N from 1 to 1000)",
                    sonarmap_core::excerpt::excerpt(w)
                )
            }),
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
        // Always written, like every other value: a link read over saved settings must not
        // inherit their rule, bridge or calibration.
        let q = format!(
            "{q}&rule={}&bridge={}&beam={}&range_scale={}&range_offset={}",
            p.rule(),
            p.bridge(),
            sonarmap_core::numfmt::fmt_num(p.beam_width_deg(), 3),
            sonarmap_core::numfmt::floatfmt::shortest(self.range.scale),
            sonarmap_core::numfmt::floatfmt::shortest(self.range.offset_cm)
        );
        match &self.scene {
            Some(scene) => format!("{q}&scene={}", crate::percent::encode(scene)),
            None => q,
        }
    }

    /// The decoder settings with this dialect, units and range calibration.
    pub fn decoder(&self, base: DecoderConfig) -> DecoderConfig {
        DecoderConfig { dialect: self.dialect, units: self.units, range: self.range, ..base }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_classroom_start_keeps_what_a_link_sets() {
        let mut s = Settings::default();
        s.start_classroom("");
        assert_eq!(u64::from(s.params.min_weight()), CLASSROOM_MIN_WEIGHT);
        assert_eq!(u64::from(s.params.bridge()), CLASSROOM_BRIDGE);
        assert_eq!(Settings { params: Settings::default().params, ..s }, Settings::default());
        // What the address sets wins (the settings were read from it before).
        let mut linked = Settings::default();
        linked.start_classroom("?threshold=12&min_weight=1&bridge=0");
        assert_eq!(linked, Settings::default());
    }
}
