//! What the page shows: one [`Source`] seen through the user's [`Preferences`], and the
//! analysis of the one made with the other.
//!
//! Pure state with no browser types, so every rule of the page (what a slider does, what the
//! status line says, which rows the table lists) is tested natively and shared with the CLI.
//! The web shell only forwards events here and draws what this holds.
//!
//! The source changes in one way only, [`Session::replace_source`], whatever replaces it: a
//! file opened (whole, or loaded in batches by the page's worker), the demo, a simulated
//! scene, a rig connecting, or a recording restored from the browser's storage. It keeps
//! every preference; see its docs for what goes with the old source.
//!
//! The methods are grouped by concern in the child modules: the preference setters and the
//! choices recorded for one re-clustering later ([`Session::choose`], [`Session::refresh`]) in
//! `choices`, the live stream and loading in batches (`feed`), the timeline and explain mode
//! (`timeline`), the poses estimated from the sweeps (`stops`), the map's view, drawing and
//! comparisons (`map`), the objects that persist across sweeps (`objects`) and the status
//! texts (`text`).

mod calibration;
mod choices;
mod feed;
mod map;
mod objects;
mod stops;
mod text;
mod timeline;

#[cfg(test)]
mod tests;

pub use self::calibration::Pick;
pub use self::choices::Choice;
pub use self::map::Backdrop;
pub use self::objects::{CATCH_UP_SWEEPS, READ_SWEEPS};
pub use self::stops::{answer, find_stops, Estimates, Proposal, StopRow};

use sonarmap_core::analysis::{Analysis, Scope, SweepLabel};
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::{BadLine, DecoderConfig};
use sonarmap_core::export::ClusterRow;
use sonarmap_core::log::Log;
use sonarmap_render::{self as render, Beam, Layers, Persistence};

pub use crate::controls::{min_weight_from_control, threshold_from_control, MIN_WEIGHT_CONTROL, THRESHOLD_CONTROL};
pub use crate::error::{ProposalError, SessionError, StopsError};
use crate::preferences::{Effective, Override, Preferences};
pub use crate::rig_status::RigStatus;
pub use crate::source::FILE_ALL_SWEEPS_PARTICLES;
use crate::source::{Origin, Source};

/// What the user is looking at in this source: it names the source's sweeps and clusters, so
/// it goes with the source.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Focus {
    /// The timeline's sweep (0-based, over the whole stream); `None` follows the newest.
    cursor: Option<usize>,
    /// The cluster ringed on the map (its sweep label and id).
    highlight: Option<(SweepLabel, u32)>,
    /// Explain mode's step.
    explain: Option<usize>,
    /// The beam cone of the particle under the pointer.
    beam: Option<Beam>,
}

/// The page's state. See the module docs.
#[derive(Clone, Debug)]
pub struct Session {
    source: Source,
    prefs: Preferences,
    analysis: Analysis,
    focus: Focus,
    /// Sweeps of a file being loaded whose clusters came from the worker, and those the page
    /// clustered itself (the sweep still open at each batch, or all, when the worker's
    /// parameters were not the page's).
    ahead: (usize, usize),
    /// The objects that persist across sweeps (`objects`).
    objects: objects::Objects,
    /// The poses last estimated from the sweeps (`stops`): they name this source's sweeps.
    estimates: Estimates,
}

/// Analyses `source` sweep by sweep with the parameters `prefs` give for it, taking over the
/// analysis made while it was loaded when there is one.
fn analyse(source: &mut Source, prefs: &Preferences) -> Result<Analysis, SessionError> {
    let scope = Scope::PerSweep;
    let params = prefs.effective(source.log().format, scope, source.default_persistence()).params;
    match source.prepared.take() {
        Some(mut a) if a.scope() == scope && a.spans().is_empty() => {
            if a.params() != params {
                a.recluster(params)?;
            }
            Ok(a)
        }
        _ => Ok(Analysis::new(source.log(), scope, params)?),
    }
}

impl Session {
    /// A session showing `source` with `preferences`.
    pub fn new(mut source: Source, preferences: Preferences) -> Result<Self, SessionError> {
        let analysis = analyse(&mut source, &preferences)?;
        Ok(Session {
            source,
            prefs: preferences,
            analysis,
            focus: Focus::default(),
            ahead: (0, 0),
            objects: objects::Objects::default(),
            estimates: Estimates::default(),
        })
    }

    /// Like [`Self::new`] for a source that suits any parameters (an empty one, the demo).
    fn new_suited(source: Source, params: Params) -> Self {
        Session::new(source, Preferences { params, ..Preferences::default() })
            .unwrap_or_else(|_| unreachable!("an empty log or the demo sweep suits every method"))
    }

    /// The built-in demo sweep with default preferences.
    pub fn demo() -> Self {
        Session::new_suited(Source::demo(), Params::default())
    }

    /// Opens `bytes` (named `source`) with `params`: a text log in any dialect, or a sonarmap
    /// recording (replayed exactly). An `x,y` file is clustered by linkage, the only method
    /// that suits points without a reading order ([`Self::overrides`] says so).
    pub fn open(source: &str, bytes: &[u8], params: Params) -> Result<Self, SessionError> {
        Self::open_with(source, bytes, params, DecoderConfig::default())
    }

    /// Like [`Self::open`] with decoder settings (ignored for a recording, which has its own);
    /// they become the preferred decoder settings too.
    pub fn open_with(source: &str, bytes: &[u8], params: Params, config: DecoderConfig) -> Result<Self, SessionError> {
        let prefs = Preferences { params, decoder: DecoderConfig { live: false, ..config }, ..Preferences::default() };
        Session::new(Source::open(source, bytes, config)?, prefs)
    }

    /// An empty session for a file that is read elsewhere (the page's worker) and arrives in
    /// batches: see [`Self::absorb`], [`Self::finish_loading`] and [`Self::into_source`]. It
    /// ends up equal to [`Self::open_with`] on the whole file.
    pub fn loading(source: &str, params: Params) -> Self {
        Session::new_suited(Source::loading(source), params)
    }

    /// An empty session that a live rig will fill (see [`Self::push_bytes`]).
    pub fn live(source: &str, config: DecoderConfig, params: Params) -> Self {
        let mut s = Session::new_suited(Source::live(source, config), params);
        s.prefs.decoder = DecoderConfig { live: false, ..config };
        s
    }

    /// Puts `source` on show in place of the current one: the one way the source changes.
    ///
    /// Keeps every preference ([`Self::preferences`]: parameters, layers, beam cone, Sweeps,
    /// ground truth drawn, zoom and pan, decoder settings) and analyses the new source with
    /// them. Where the data cannot honour a choice, the choice stays and the effective value
    /// is used and reported ([`Self::params`], [`Self::layers`], [`Self::overrides`]; the rule
    /// is [`Preferences::effective`]). What named the old source's sweeps and clusters goes
    /// with it: the timeline's place, the accumulated range and hand-set poses, the
    /// highlighted cluster, explain mode's step, the hovered beam and the estimated poses.
    ///
    /// On an error the session is unchanged.
    pub fn replace_source(&mut self, mut source: Source) -> Result<(), SessionError> {
        let analysis = analyse(&mut source, &self.prefs)?;
        self.source = source;
        self.analysis = analysis;
        self.focus = Focus::default();
        self.objects.reset();
        self.estimates = Estimates::default();
        Ok(())
    }

    /// The source on show, with the analysis made of it (for [`Self::replace_source`] of
    /// another session: a file loaded in batches then needs no clustering again).
    pub fn into_source(self) -> Source {
        let mut source = self.source;
        source.prepared = Some(self.analysis);
        source
    }

    /// The source on show.
    pub fn on_show(&self) -> &Source {
        &self.source
    }

    /// What the user chose, as chosen (the values in force may differ: [`Self::overrides`]).
    pub fn preferences(&self) -> &Preferences {
        &self.prefs
    }

    /// The preferences in force for the source on show.
    fn effective(&self) -> Effective {
        self.effective_with(&self.prefs)
    }

    /// What `prefs` would give for the source on show.
    fn effective_with(&self, prefs: &Preferences) -> Effective {
        prefs.effective(self.source.log().format, self.analysis.scope(), self.source.default_persistence())
    }

    /// Where the data on show overrides a preference, and why.
    pub fn overrides(&self) -> Option<Override> {
        self.effective().overrides
    }

    /// Where the source's data comes from.
    pub fn origin(&self) -> Origin {
        self.source.origin()
    }

    /// The current layers: the preferred ones, with the Sweeps in force and this source's
    /// timeline place, highlight, explain step, beam and sweep line.
    pub fn layers(&self) -> Layers {
        Layers {
            particles: self.prefs.particles,
            lines: self.prefs.lines,
            persistence: self.persistence(),
            sweep_angle: self.source.stream().and_then(crate::stream::Stream::sweep_angle),
            // The group index: a live source's window forgot the first sweeps.
            cursor: self.focus.cursor.map(|c| c.saturating_sub(self.source.log().first_sweep())),
            highlight: self.focus.highlight,
            explain: self.focus.explain,
            beam_cone: self.prefs.beam_cone,
            beam: self.focus.beam,
            ..Layers::default()
        }
    }

    /// The Sweeps shown: the user's choice, else the source's default.
    pub fn persistence(&self) -> Persistence {
        self.effective().persistence
    }

    /// The parameters in force (the chosen ones, unless [`Self::overrides`] says otherwise).
    pub fn params(&self) -> Params {
        self.analysis.params()
    }

    /// The source's name.
    pub fn source(&self) -> &str {
        self.source.name()
    }

    /// The analysis behind the map.
    pub fn analysis(&self) -> &Analysis {
        &self.analysis
    }

    /// The decoded source.
    pub fn log(&self) -> &Log {
        self.source.log()
    }

    /// The bad lines kept from the source (up to [`sonarmap_core::log::KEPT_BAD_LINES`]).
    pub fn bad_lines(&self) -> &[BadLine] {
        &self.source.log().bad_lines
    }

    /// The shown clusters of the sweeps on the map, as the table lists them.
    pub fn rows(&self) -> Vec<ClusterRow> {
        let layers = self.layers();
        sonarmap_core::export::rows_of(render::visible_groups(&self.analysis, &layers).into_iter().map(|(g, _)| g))
    }
}
