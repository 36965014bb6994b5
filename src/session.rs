//! What the page shows: one source, its analysis, and the values of the controls.
//!
//! Pure state with no browser types, so every rule of the page (what a slider does, what the
//! status line says, which rows the table lists) is tested natively and shared with the CLI.
//! The web shell only forwards events here and draws what this holds.

use std::fmt;

use tiny_skia::Pixmap;

use crate::analysis::{Analysis, AnalysisError, Scope};
use crate::cluster::{Method, ParamError, Params};
use crate::decode::{BadLine, Format};
use crate::demo;
use crate::export::{rows, ClusterRow};
use crate::log::Log;
use crate::render::{self, Layers, View};

/// Why a session could not be opened or changed.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionError {
    /// A control value out of range.
    Param(ParamError),
    /// A method that does not suit the data.
    Analysis(AnalysisError),
    /// The source held no reading or point.
    Empty { source: String, bad_lines: u64 },
}

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SessionError::Param(e) => e.fmt(f),
            SessionError::Analysis(e) => e.fmt(f),
            SessionError::Empty { source, bad_lines: 0 } => {
                write!(
                    f,
                    "{source} holds no readings (expected lines like `90,42.5`: angle in degrees, distance in cm)"
                )
            }
            SessionError::Empty { source, bad_lines } => write!(
                f,
                "{source} holds no readings: all {bad_lines} data lines were bad \
                 (expected lines like `90,42.5`: angle in degrees, distance in cm)"
            ),
        }
    }
}

impl std::error::Error for SessionError {}

impl From<ParamError> for SessionError {
    fn from(e: ParamError) -> Self {
        SessionError::Param(e)
    }
}

impl From<AnalysisError> for SessionError {
    fn from(e: AnalysisError) -> Self {
        SessionError::Analysis(e)
    }
}

/// The Threshold control's range in the page, cm (the core accepts any positive threshold).
pub const THRESHOLD_CONTROL: (f64, f64) = (1.0, 100.0);
/// The Minimum weight control's range in the page.
pub const MIN_WEIGHT_CONTROL: (u64, u64) = (1, 50);

/// Checks a number typed into the Threshold control.
pub fn threshold_from_control(value: f64) -> Result<f64, String> {
    let (lo, hi) = THRESHOLD_CONTROL;
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(value)
    } else {
        Err(format!("Threshold: enter a distance from {lo} to {hi} cm"))
    }
}

/// Checks a number typed into the Minimum weight control.
pub fn min_weight_from_control(value: f64) -> Result<u64, String> {
    let (lo, hi) = MIN_WEIGHT_CONTROL;
    if value.is_finite() && value.fract() == 0.0 && (lo as f64..=hi as f64).contains(&value) {
        Ok(value as u64)
    } else {
        Err(format!("Minimum weight: enter a whole number from {lo} to {hi}"))
    }
}

/// The page's state. See the module docs.
#[derive(Clone, Debug)]
pub struct Session {
    source: String,
    log: Log,
    analysis: Analysis,
    layers: Layers,
}

impl Session {
    /// The built-in demo sweep with default parameters.
    pub fn demo() -> Self {
        Session::open(demo::DEMO_NAME, demo::DEMO_SWEEP.as_bytes(), Params::default())
            .unwrap_or_else(|_| unreachable!("the embedded demo is tested to decode and cluster"))
    }

    /// Opens `bytes` (named `source`) with `params`. An `x,y` file switches to linkage, the only
    /// method that suits points without a reading order.
    pub fn open(source: &str, bytes: &[u8], params: Params) -> Result<Self, SessionError> {
        let log = Log::from_bytes(bytes);
        if log.is_empty() {
            return Err(SessionError::Empty { source: source.to_string(), bad_lines: log.stats.bad });
        }
        let params = if log.format == Some(Format::Cartesian) { params.with_method(Method::Linkage) } else { params };
        let analysis = Analysis::new(&log, Scope::PerSweep, params)?;
        Ok(Session { source: source.to_string(), log, analysis, layers: Layers::default() })
    }

    /// Sets the threshold (cm) and re-clusters.
    pub fn set_threshold(&mut self, threshold_cm: f64) -> Result<(), SessionError> {
        let p = self.params().with_threshold(threshold_cm)?;
        Ok(self.analysis.recluster(p)?)
    }

    /// Sets the minimum weight and re-flags the clusters.
    pub fn set_min_weight(&mut self, min_weight: u64) -> Result<(), SessionError> {
        let p = self.params().with_min_weight(min_weight)?;
        Ok(self.analysis.recluster(p)?)
    }

    /// Sets the method and re-clusters.
    pub fn set_method(&mut self, method: Method) -> Result<(), SessionError> {
        let p = self.params().with_method(method);
        Ok(self.analysis.recluster(p)?)
    }

    /// Chooses the optional layers.
    pub fn set_layers(&mut self, layers: Layers) {
        self.layers = layers;
    }

    /// The current layers.
    pub fn layers(&self) -> Layers {
        self.layers
    }

    /// The current parameters.
    pub fn params(&self) -> Params {
        self.analysis.params()
    }

    /// The source's name.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The analysis behind the map.
    pub fn analysis(&self) -> &Analysis {
        &self.analysis
    }

    /// The decoded source.
    pub fn log(&self) -> &Log {
        &self.log
    }

    /// The bad lines kept from the source (up to [`crate::log::KEPT_BAD_LINES`]).
    pub fn bad_lines(&self) -> &[BadLine] {
        &self.log.bad_lines
    }

    /// The shown clusters, as the table lists them.
    pub fn rows(&self) -> Vec<ClusterRow> {
        rows(&self.analysis)
    }

    /// The view for a canvas of this size.
    pub fn view(&self, width: u32, height: u32, dpr: f32) -> View {
        render::fit_view(&self.analysis, width, height, dpr)
    }

    /// Draws the map into `pixmap` at pixel ratio `dpr`.
    pub fn render(&self, pixmap: &mut Pixmap, dpr: f32) -> View {
        let view = self.view(pixmap.width(), pixmap.height(), dpr);
        render::render(pixmap, &self.analysis, &view, self.layers);
        view
    }

    /// The one-line summary for the status line, e.g.
    /// "100 particles in 1 sweep · 7 clusters shown (of 9; 2 below minimum weight 3)".
    pub fn status(&self) -> String {
        let c = self.analysis.counts();
        let plural = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let mut s = format!(
            "{} in {} · {} shown",
            plural(c.particles, "particle", "particles"),
            plural(c.sweeps, "sweep", "sweeps"),
            plural(c.shown, "cluster", "clusters"),
        );
        let hidden = c.clusters - c.shown;
        if hidden > 0 {
            s.push_str(&format!(" (of {}; {hidden} below minimum weight {})", c.clusters, self.params().min_weight()));
        }
        if self.log.stats.bad > 0 {
            s.push_str(&format!(" · {}", plural(self.log.stats.bad as usize, "bad line", "bad lines")));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_opens_with_defaults_and_clusters() {
        let s = Session::demo();
        assert_eq!(s.params(), Params::default());
        assert!(s.rows().len() >= 5, "{:?}", s.rows());
        assert!(s.status().starts_with(&format!("{} particles in 1 sweep", s.log().particle_count())));
    }

    #[test]
    fn controls_change_the_clusters() {
        let mut s = Session::demo();
        let at10 = s.rows().len();
        s.set_threshold(1.0).expect("valid");
        let at1 = s.rows().len();
        s.set_threshold(100.0).expect("valid");
        let at100 = s.rows().len();
        assert!(at1 > at10 && at10 > at100, "{at1} {at10} {at100}");
        s.set_min_weight(50).expect("valid");
        assert!(s.rows().iter().all(|r| r.weight >= 50));
        assert!(s.status().contains("below minimum weight 50"), "{}", s.status());
        assert!(s.set_threshold(0.0).is_err());
        assert_eq!(s.params().threshold_cm(), 100.0);
        s.set_method(Method::Linkage).expect("valid");
        assert_eq!(s.params().method(), Method::Linkage);
    }

    #[test]
    fn xy_files_open_with_linkage() {
        let s = Session::open("pts.csv", b"x,y\n0,0\n1,0\n", Params::default()).expect("opens");
        assert_eq!(s.params().method(), Method::Linkage);
        assert_eq!(s.rows().len(), 1);
    }

    #[test]
    fn empty_and_all_bad_sources_explain_themselves() {
        let e = Session::open("a.txt", b"", Params::default()).unwrap_err();
        assert!(e.to_string().contains("holds no readings"));
        let e = Session::open("b.txt", b"90,x\n91,y\n", Params::default()).unwrap_err();
        assert!(e.to_string().contains("all 2 data lines were bad"), "{e}");
    }

    #[test]
    fn control_ranges() {
        assert_eq!(threshold_from_control(12.5), Ok(12.5));
        for bad in [0.5, 101.0, f64::NAN] {
            assert!(threshold_from_control(bad).unwrap_err().contains("from 1 to 100 cm"));
        }
        assert_eq!(min_weight_from_control(3.0), Ok(3));
        for bad in [0.0, 2.5, 51.0, f64::NAN] {
            assert!(min_weight_from_control(bad).is_err());
        }
    }

    #[test]
    fn render_fills_the_pixmap() {
        let s = Session::demo();
        let mut pm = Pixmap::new(300, 200).expect("size");
        let v = s.render(&mut pm, 1.0);
        assert_eq!(v.max_range_cm, 200.0);
        assert!(pm.pixels().iter().all(|p| p.alpha() == 255));
    }
}
