//! The preference setters: each records the user's choice and brings the analysis and the
//! layers in line with it. A choice the data cannot honour is kept, and the value in force
//! reported ([`Session::overrides`]); only an explicit choice of the sweep method where the
//! data needs linkage is refused, with the reason.
//!
//! The clustering parameters can also be recorded without re-clustering ([`Session::choose`])
//! and the analysis brought in line once for all of them ([`Session::refresh`]): the page
//! records every control moved within one animation frame, then re-clusters once.

use sonarmap_core::analysis::AnalysisError;
use sonarmap_core::cluster::{Estimator, Method, Params, ThresholdRule};
use sonarmap_core::decode::DecoderConfig;
use sonarmap_render::Persistence;

use super::{Session, SessionError};
use crate::preferences::{Override, Preferences};
use crate::settings::Settings;

/// One clustering parameter as a control sets it, for [`Session::choose`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Choice {
    /// The threshold, cm.
    Threshold(f64),
    /// The minimum weight.
    MinWeight(u64),
    /// The method.
    Method(Method),
    /// Linkage's density rule.
    MinNeighbours(u64),
    /// Where each cluster's object is placed.
    Estimator(Estimator),
    /// The sweep method's threshold rule.
    Rule(ThresholdRule),
    /// The sweep method's bridge, particles.
    Bridge(u64),
    /// The beam estimate's beam width, degrees.
    BeamWidth(f64),
}

impl Choice {
    /// `params` with this choice made, or why the value is refused.
    fn applied_to(self, params: Params) -> Result<Params, SessionError> {
        Ok(match self {
            Choice::Threshold(t) => params.with_threshold(t)?,
            Choice::MinWeight(w) => params.with_min_weight(w)?,
            Choice::Method(m) => params.with_method(m),
            Choice::MinNeighbours(n) => params.with_min_neighbours(n)?,
            Choice::Estimator(e) => params.with_estimator(e),
            Choice::Rule(r) => params.with_rule(r),
            Choice::Bridge(b) => params.with_bridge(b)?,
            Choice::BeamWidth(w) => params.with_beam_width(w)?,
        })
    }
}

impl Session {
    /// Makes `prefs` the preferences, re-clustering when the parameters in force change (and
    /// so catching up with every [`Self::choose`] since the last [`Self::refresh`]); on an
    /// error nothing changes.
    pub fn set_preferences(&mut self, prefs: Preferences) -> Result<(), SessionError> {
        let before = std::mem::replace(&mut self.prefs, prefs);
        if let Err(e) = self.refresh() {
            self.prefs = before;
            return Err(e);
        }
        if !prefs.beam_cone {
            self.focus.beam = None;
        }
        Ok(())
    }

    /// Records `choice` as the user's without re-clustering: the analysis, and whatever reads
    /// it ([`Self::params`], the rows, the status, the map), stays as it was until the next
    /// [`Self::refresh`] (or any other re-analysis), which makes one re-clustering for every
    /// choice recorded meanwhile. The value is checked now, so a refusal is never late: a value
    /// out of range, or the sweep method where the data needs linkage. On an error nothing
    /// changes.
    pub fn choose(&mut self, choice: Choice) -> Result<(), SessionError> {
        self.prefs = self.chosen(choice)?;
        Ok(())
    }

    /// Brings the analysis in line with the chosen parameters: re-clusters once if any choice
    /// was recorded since it was made ([`Self::choose`]), else does nothing. Returns whether it
    /// re-clustered.
    pub fn refresh(&mut self) -> Result<bool, SessionError> {
        let params = self.effective().params;
        if params == self.analysis.params() {
            return Ok(false);
        }
        self.analysis.recluster(params)?;
        Ok(true)
    }

    /// The preferences with `choice` made, or why it is refused.
    fn chosen(&self, choice: Choice) -> Result<Preferences, SessionError> {
        let prefs = Preferences { params: choice.applied_to(self.prefs.params)?, ..self.prefs };
        // Kept silently when the source changes; chosen now, the sweep method is refused with
        // the reason where the data needs linkage.
        if let Choice::Method(_) = choice {
            match self.effective_with(&prefs).overrides {
                Some(Override::LinkageForPoints) => return Err(AnalysisError::CartesianNeedsLinkage.into()),
                Some(Override::LinkageForAccumulation) => return Err(AnalysisError::AllNeedsLinkage.into()),
                None => {}
            }
        }
        Ok(prefs)
    }

    /// Makes `choice` and re-clusters at once; on an error nothing changes.
    fn set(&mut self, choice: Choice) -> Result<(), SessionError> {
        self.set_preferences(self.chosen(choice)?)
    }

    /// Sets the threshold (cm) and re-clusters.
    pub fn set_threshold(&mut self, threshold_cm: f64) -> Result<(), SessionError> {
        self.set(Choice::Threshold(threshold_cm))
    }

    /// Sets the minimum weight and re-flags the clusters.
    pub fn set_min_weight(&mut self, min_weight: u64) -> Result<(), SessionError> {
        self.set(Choice::MinWeight(min_weight))
    }

    /// Sets the method and re-clusters. The sweep method is refused, with the reason, where
    /// the data needs linkage (`x,y` points, accumulated sweeps).
    pub fn set_method(&mut self, method: Method) -> Result<(), SessionError> {
        self.set(Choice::Method(method))
    }

    /// Sets linkage's density rule and re-clusters.
    pub fn set_min_neighbours(&mut self, n: u64) -> Result<(), SessionError> {
        self.set(Choice::MinNeighbours(n))
    }

    /// Sets where each cluster's object is placed and re-estimates.
    pub fn set_estimator(&mut self, estimator: Estimator) -> Result<(), SessionError> {
        self.set(Choice::Estimator(estimator))
    }

    /// Chooses the optional layers (particles, lines).
    pub fn set_layers(&mut self, particles: bool, lines: bool) {
        self.prefs.particles = particles;
        self.prefs.lines = lines;
    }

    /// The beam view on or off.
    pub fn set_beam_cone(&mut self, on: bool) {
        self.prefs.beam_cone = on;
        if !on {
            self.focus.beam = None;
        }
    }

    /// Sets which sweeps the map and table show (the user's choice: it outlasts the source).
    pub fn set_persistence(&mut self, persistence: Persistence) {
        self.prefs.persistence = Some(persistence);
    }

    /// The Sweeps choice a file opens with when the user made none: every sweep, unless that
    /// is more particles than a frame draws quickly; then the last ten.
    pub fn file_persistence(&self) -> Persistence {
        self.source.file_persistence()
    }

    /// Draws a simulated scene's true objects faintly, or not.
    pub fn set_show_truth(&mut self, on: bool) {
        self.prefs.show_truth = on;
    }

    /// Sets the decoder settings for the next file opened or rig connected (the source on show
    /// is not decoded again here: the shell reopens a file with them).
    pub fn set_decoder(&mut self, config: DecoderConfig) {
        self.prefs.decoder = DecoderConfig { live: false, ..config };
    }

    /// The page's settings as the user chose them (the scene is the shell's).
    pub fn settings(&self) -> Settings {
        let p = &self.prefs;
        Settings {
            params: p.params,
            particles: p.particles,
            lines: p.lines,
            persistence: p.persistence,
            dialect: p.decoder.dialect,
            units: p.decoder.units,
            range: p.decoder.range,
            scene: None,
        }
    }

    /// Applies settings (a reload's, a link's, a session file's): parameters, layers, Sweeps
    /// and the decoder's dialect, units and range calibration become the preferences.
    pub fn apply_settings(&mut self, s: &Settings) -> Result<(), SessionError> {
        self.set_preferences(Preferences {
            params: s.params,
            particles: s.particles,
            lines: s.lines,
            persistence: s.persistence,
            decoder: s.decoder(self.prefs.decoder),
            ..self.prefs
        })
    }
}
