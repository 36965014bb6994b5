//! The preference setters: each records the user's choice and brings the analysis and the
//! layers in line with it. A choice the data cannot honour is kept, and the value in force
//! reported ([`Session::overrides`]); only an explicit choice of the sweep method where the
//! data needs linkage is refused, with the reason.

use sonarmap_core::analysis::AnalysisError;
use sonarmap_core::cluster::{Estimator, Method, Params};
use sonarmap_core::decode::DecoderConfig;
use sonarmap_render::Persistence;

use super::{Session, SessionError};
use crate::preferences::{Override, Preferences};
use crate::settings::Settings;

impl Session {
    /// Makes `prefs` the preferences, re-clustering when the parameters in force change; on an
    /// error nothing changes.
    pub fn set_preferences(&mut self, prefs: Preferences) -> Result<(), SessionError> {
        let params = self.effective_with(&prefs).params;
        if params != self.analysis.params() {
            self.analysis.recluster(params)?;
        }
        if !prefs.beam_cone {
            self.focus.beam = None;
        }
        self.prefs = prefs;
        Ok(())
    }

    fn set_params(&mut self, params: Params) -> Result<(), SessionError> {
        self.set_preferences(Preferences { params, ..self.prefs })
    }

    /// Sets the threshold (cm) and re-clusters.
    pub fn set_threshold(&mut self, threshold_cm: f64) -> Result<(), SessionError> {
        self.set_params(self.prefs.params.with_threshold(threshold_cm)?)
    }

    /// Sets the minimum weight and re-flags the clusters.
    pub fn set_min_weight(&mut self, min_weight: u64) -> Result<(), SessionError> {
        self.set_params(self.prefs.params.with_min_weight(min_weight)?)
    }

    /// Sets the method and re-clusters. The sweep method is refused, with the reason, where
    /// the data needs linkage (`x,y` points, accumulated sweeps).
    pub fn set_method(&mut self, method: Method) -> Result<(), SessionError> {
        let prefs = Preferences { params: self.prefs.params.with_method(method), ..self.prefs };
        // Kept silently when the source changes; chosen now, it is refused with the reason.
        match self.effective_with(&prefs).overrides {
            Some(Override::LinkageForPoints) => Err(AnalysisError::CartesianNeedsLinkage.into()),
            Some(Override::LinkageForAccumulation) => Err(AnalysisError::AllNeedsLinkage.into()),
            None => self.set_preferences(prefs),
        }
    }

    /// Sets linkage's density rule and re-clusters.
    pub fn set_min_neighbours(&mut self, n: u64) -> Result<(), SessionError> {
        self.set_params(self.prefs.params.with_min_neighbours(n)?)
    }

    /// Sets where each cluster's object is placed and re-estimates.
    pub fn set_estimator(&mut self, estimator: Estimator) -> Result<(), SessionError> {
        self.set_params(self.prefs.params.with_estimator(estimator))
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
            scene: None,
        }
    }

    /// Applies settings (a reload's, a link's, a session file's): parameters, layers, Sweeps
    /// and the decoder's dialect and units become the preferences.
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
