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
            .ok_or_else(|| format!("sweeps `{w}`: use auto, all, current or lastN (N from 1 to 1000)")),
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
            self.range.scale,
            self.range.offset_cm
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
