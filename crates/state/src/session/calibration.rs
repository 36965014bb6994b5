//! Calibrate…'s picks and fit: the page's way to `sonarmap calibrate` (the same core functions,
//! so a fit made in the page is the one the CLI prints for the same targets).

use sonarmap_core::calibrate::{calibrate, measure, Calibration, CalibrationError, Target};

use super::Session;

/// A cluster picked on the map for calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pick {
    /// Its id within its sweep.
    pub cluster: u32,
    /// Its bearing from where it was seen, degrees: the target's bearing.
    pub bearing_deg: f64,
    /// Its measured range, cm (as calibration measures it).
    pub measured_cm: f64,
}

impl Session {
    /// The highlighted cluster (the one under the pointer), as a calibration pick.
    pub fn calibration_pick(&self) -> Option<Pick> {
        let (label, id) = self.focus.highlight?;
        let g = self.analysis.groups().iter().find(|g| g.sweep == label)?;
        let c = g.clusters.iter().find(|c| c.id == id)?;
        let (bearing_deg, measured_cm) = measure(g, c, self.analysis.seen(), &mut Vec::new())?;
        Some(Pick { cluster: id, bearing_deg, measured_cm })
    }

    /// Fits a range calibration from `targets` over every sweep of the analysis on show,
    /// composed with the calibration the source was decoded with.
    pub fn fit_calibration(&self, targets: &[Target]) -> Result<Calibration, CalibrationError> {
        calibrate(&self.analysis, targets, self.prefs.decoder.range)
    }
}
