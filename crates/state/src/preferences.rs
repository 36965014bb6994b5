//! What the user chose about viewing data, whatever the data: the clustering parameters, the
//! map's layers, the Sweeps shown, the ground truth drawn or not, the zoom and pan, and the
//! decoder settings for the next file or rig. Replacing the source keeps all of it
//! ([`crate::session::Session::replace_source`]).
//!
//! A choice is kept as the user made it even where the data on show cannot honour it; the
//! session uses the *effective* value and says why ([`Override`]). One rule decides
//! ([`Preferences::effective`]):
//! - points without a reading order (an `x,y` file) and sweeps accumulated together can only be
//!   clustered by linkage: the sweep method chosen is used again for the next source that
//!   suits it (the Method control shows linkage meanwhile, and the source line says why);
//! - a Sweeps choice not yet made is the source's default: the last three sweeps of a live
//!   source, every sweep of a file (the last ten of a very large one).

use sonarmap_core::analysis::Scope;
use sonarmap_core::cluster::{Method, Params};
use sonarmap_core::decode::{DecoderConfig, Format};
use sonarmap_render::{Persistence, ViewAdjust};

/// Everything the user chose. See the module docs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Preferences {
    /// The clustering parameters: method, threshold, minimum weight, linkage's density rule
    /// and the object estimate.
    pub params: Params,
    /// Raw particles drawn.
    pub particles: bool,
    /// Detection lines drawn.
    pub lines: bool,
    /// The beam view: the cone of the particle under the pointer (or of the live sweep line).
    pub beam_cone: bool,
    /// The Sweeps shown; `None` until the user chooses (the source's default applies).
    pub persistence: Option<Persistence>,
    /// A simulated scene's true objects drawn faintly under the map.
    pub show_truth: bool,
    /// The zoom and pan, relative to the view fitted to the data.
    pub view: ViewAdjust,
    /// The decoder settings for the next file opened or rig connected.
    pub decoder: DecoderConfig,
}

impl Default for Preferences {
    fn default() -> Self {
        Preferences {
            params: Params::default(),
            particles: true,
            lines: true,
            beam_cone: false,
            persistence: None,
            show_truth: true,
            view: ViewAdjust::default(),
            decoder: DecoderConfig::default(),
        }
    }
}

/// Where the data overrides a choice, and why.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Override {
    /// `x,y` points have no reading order for the sweep method: linkage clusters them.
    LinkageForPoints,
    /// Sweeps accumulated together are clustered by linkage (the sweep method walks one sweep).
    LinkageForAccumulation,
}

impl Override {
    /// What the page says about it, next to the source's name.
    pub fn describe(self) -> &'static str {
        match self {
            Override::LinkageForPoints => "linkage: x,y points have no sweep order",
            Override::LinkageForAccumulation => "linkage: sweeps accumulated",
        }
    }
}

/// The values in force for a source: the preferences where the data allows them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Effective {
    /// The parameters clustered with.
    pub params: Params,
    /// The Sweeps shown.
    pub persistence: Persistence,
    /// Why the parameters differ from the chosen ones, if they do.
    pub overrides: Option<Override>,
}

impl Preferences {
    /// The values in force for data of `format` analysed over `scope`, whose default Sweeps
    /// are `default_persistence`: the one rule of the module docs.
    pub fn effective(&self, format: Option<Format>, scope: Scope, default_persistence: Persistence) -> Effective {
        let overrides = match self.params.method() {
            Method::Linkage => None,
            Method::Sweep if format == Some(Format::Cartesian) => Some(Override::LinkageForPoints),
            Method::Sweep if scope.needs_linkage() => Some(Override::LinkageForAccumulation),
            Method::Sweep => None,
        };
        let params = if overrides.is_some() { self.params.with_method(Method::Linkage) } else { self.params };
        Effective { params, persistence: self.persistence.unwrap_or(default_persistence), overrides }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_data_overrides_only_the_method_and_says_why() {
        let p = Preferences::default();
        let polar = p.effective(None, Scope::PerSweep, Persistence::Last(3));
        assert_eq!((polar.params, polar.persistence, polar.overrides), (p.params, Persistence::Last(3), None));
        let points = p.effective(Some(Format::Cartesian), Scope::PerSweep, Persistence::All);
        assert_eq!(points.params, p.params.with_method(Method::Linkage));
        assert_eq!(points.overrides, Some(Override::LinkageForPoints));
        let together = p.effective(None, Scope::All, Persistence::All);
        assert_eq!(together.overrides, Some(Override::LinkageForAccumulation));
        let linkage = Preferences { params: p.params.with_method(Method::Linkage), ..p };
        assert_eq!(linkage.effective(Some(Format::Cartesian), Scope::All, Persistence::All).overrides, None);
        let chosen = Preferences { persistence: Some(Persistence::Current), ..p };
        assert_eq!(chosen.effective(None, Scope::PerSweep, Persistence::Last(3)).persistence, Persistence::Current);
    }
}
