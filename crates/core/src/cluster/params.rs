//! Clustering parameters, validated once so the algorithms never see a bad value.

use std::fmt;

/// How particles are grouped.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// The paper's flow: walk one sweep in reading order; a particle joins the current cluster
    /// when it lies within the threshold of the previous particle, else it starts a new one.
    #[default]
    Sweep,
    /// Single linkage: particles joined by any chain of within-threshold steps share a cluster,
    /// whatever their order — for many sweeps and vantage points at once.
    Linkage,
}

impl Method {
    /// The name used on the command line, in the page and in exports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sweep => "sweep",
            Method::Linkage => "linkage",
        }
    }

    /// Parses `sweep` or `linkage`.
    pub fn parse(s: &str) -> Result<Self, ParamError> {
        match s {
            "sweep" => Ok(Method::Sweep),
            "linkage" => Ok(Method::Linkage),
            other => Err(ParamError::UnknownMethod(other.to_string())),
        }
    }
}

/// Where a cluster's object is placed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Estimator {
    /// The paper's estimate: the mean of the members' positions. A wide beam spreads one
    /// object's echoes on an arc of nearly constant range, and an arc's mean lies inside it,
    /// short of the object.
    #[default]
    Mean,
    /// On the arc: the members' median range (from where they were seen), at their middle
    /// bearing. See [`crate::cluster::estimate`].
    Arc,
    /// Beam-aware: the arc's, except that an arc cut on one side by a nearer cluster puts the
    /// object half a beam inside its free edge. See [`crate::cluster::beam`].
    Beam,
}

impl Estimator {
    /// Both, in the order the page lists them.
    pub const ALL: [Estimator; 3] = [Estimator::Mean, Estimator::Arc, Estimator::Beam];

    /// The name used on the command line, in the page and in exports.
    pub fn name(self) -> &'static str {
        match self {
            Estimator::Mean => "mean",
            Estimator::Arc => "arc",
            Estimator::Beam => "beam",
        }
    }

    /// Parses `mean`, `arc` or `beam`.
    pub fn parse(s: &str) -> Result<Self, ParamError> {
        Estimator::ALL.into_iter().find(|e| e.name() == s).ok_or_else(|| ParamError::UnknownEstimator(s.to_string()))
    }
}

/// Which threshold joins two neighbours.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThresholdRule {
    /// The paper's: the same threshold at every range.
    #[default]
    Fixed,
    /// The threshold grows with range and the angular step ([`crate::cluster::rule::range_threshold`]), never below
    /// the fixed one.
    Range,
}

impl ThresholdRule {
    /// Both, in the order the page lists them.
    pub const ALL: [ThresholdRule; 2] = [ThresholdRule::Fixed, ThresholdRule::Range];

    /// The name used on the command line, in the page and in exports.
    pub fn name(self) -> &'static str {
        match self {
            ThresholdRule::Fixed => "fixed",
            ThresholdRule::Range => "range",
        }
    }

    /// Parses `fixed` or `range`.
    pub fn parse(s: &str) -> Result<Self, ParamError> {
        ThresholdRule::ALL.into_iter().find(|r| r.name() == s).ok_or_else(|| ParamError::UnknownRule(s.to_string()))
    }
}

impl fmt::Display for ThresholdRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Display for Estimator {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl fmt::Display for Method {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A parameter value that cannot be used.
#[derive(Clone, Debug, PartialEq)]
pub enum ParamError {
    /// The threshold must be a finite number above zero.
    Threshold(f64),
    /// The minimum weight must be at least 1.
    MinWeight(u64),
    /// Not `sweep` or `linkage`.
    UnknownMethod(String),
    /// The density rule's neighbour count must be at least 1.
    MinNeighbours(u64),
    /// Not `mean`, `arc` or `beam`.
    UnknownEstimator(String),
    /// A parameter word that is not `key=value` with a known key and a readable value.
    Word(String),
    /// Not `fixed` or `range`.
    UnknownRule(String),
    /// The bridge is a whole number of particles, at most [`MAX_BRIDGE`].
    Bridge(u64),
    /// The beam width is a number of degrees above 0 and below 180.
    BeamWidth(f64),
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::Threshold(v) => {
                write!(
                    f,
                    "threshold must be a distance in cm greater than 0 (for example 10), from 1e-150 to 1e150, not {}",
                    crate::numfmt::floatfmt::shortest(*v)
                )
            }
            ParamError::MinWeight(v) => {
                write!(f, "minimum weight must be a whole number of particles, at least 1, not {v}")
            }
            ParamError::UnknownMethod(m) => {
                write!(f, "unknown method `{m}`: use `sweep` or `linkage`")
            }
            ParamError::UnknownEstimator(e) => {
                write!(f, "unknown estimate `{e}`: use `mean` (the members' average), `arc` (on the echo arc) or `beam` (beam-aware)")
            }
            ParamError::UnknownRule(r) => {
                write!(f, "unknown threshold rule `{r}`: use `fixed` (the paper's) or `range` (grows with range)")
            }
            ParamError::Bridge(v) => {
                write!(f, "bridge must be a whole number of particles from 0 (none) to {MAX_BRIDGE}, not {v}")
            }
            ParamError::BeamWidth(v) => {
                write!(
                    f,
                    "beam width must be a number of degrees above 0 and below 180 (HC-SR04: 15), not {}",
                    crate::numfmt::floatfmt::shortest(*v)
                )
            }
            ParamError::MinNeighbours(v) => write!(
                f,
                "minimum neighbours must be a whole number of particles, at least 1 (1 = plain linkage), not {v}"
            ),
            ParamError::Word(w) => write!(f, "unreadable clustering parameter `{w}`"),
        }
    }
}

impl std::error::Error for ParamError {}

/// The largest threshold accepted, cm. Far beyond any room; what matters is that its square is
/// finite: with `t² = ∞` the shared "within" test would join points infinitely far apart.
pub const MAX_THRESHOLD_CM: f64 = 1e150;
/// The smallest threshold accepted, cm: its square must not underflow to 0 either (then distinct
/// points whose `d²` underflows too would be "within" it in one test and not in another).
pub const MIN_THRESHOLD_CM: f64 = 1e-150;
/// The longest bridge: how many particles that break a chain may be skipped.
pub const MAX_BRIDGE: u64 = 10;
/// The HC-SR04's beam, degrees: the beam estimate's default.
pub const DEFAULT_BEAM_DEG: f64 = 15.0;

/// Validated clustering parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Params {
    threshold_cm: f64,
    min_weight: u32,
    method: Method,
    /// Linkage's density rule: particles with fewer neighbours (themselves included) within the
    /// threshold only join a cluster as its border. 1 = plain single linkage.
    min_neighbours: u32,
    /// Where each cluster's object is placed.
    estimator: Estimator,
    /// Which threshold joins two neighbours (the sweep method's).
    rule: ThresholdRule,
    /// How many particles that break a chain the sweep method may skip when the next rejoins.
    bridge: u32,
    /// The sonar's full beam width (degrees), for the beam estimate.
    beam_width_deg: f64,
}

impl Default for Params {
    /// The defaults of the CLI and the page: 10 cm, minimum weight 1, the sweep method.
    fn default() -> Self {
        Params {
            threshold_cm: 10.0,
            min_weight: 1,
            method: Method::Sweep,
            min_neighbours: 1,
            estimator: Estimator::Mean,
            rule: ThresholdRule::Fixed,
            bridge: 0,
            beam_width_deg: DEFAULT_BEAM_DEG,
        }
    }
}

impl Params {
    /// Checks and builds a parameter set.
    ///
    /// ```
    /// use sonarmap_core::cluster::{Method, Params};
    /// assert!(Params::new(10.0, 1, Method::Sweep).is_ok());
    /// assert!(Params::new(0.0, 1, Method::Sweep).is_err());
    /// assert!(Params::new(f64::NAN, 1, Method::Sweep).is_err());
    /// assert!(Params::new(10.0, 0, Method::Linkage).is_err());
    /// ```
    pub fn new(threshold_cm: f64, min_weight: u64, method: Method) -> Result<Self, ParamError> {
        if !(MIN_THRESHOLD_CM..=MAX_THRESHOLD_CM).contains(&threshold_cm) {
            return Err(ParamError::Threshold(threshold_cm));
        }
        let min_weight = u32::try_from(min_weight).ok().filter(|&w| w >= 1).ok_or(ParamError::MinWeight(min_weight))?;
        Ok(Params { threshold_cm, min_weight, method, ..Params::default() })
    }

    /// The same parameters with another density rule (see [`crate::cluster::density`]).
    pub fn with_min_neighbours(self, n: u64) -> Result<Self, ParamError> {
        let min_neighbours = u32::try_from(n).ok().filter(|&v| v >= 1).ok_or(ParamError::MinNeighbours(n))?;
        Ok(Params { min_neighbours, ..self })
    }

    /// Linkage's density rule (1 = plain single linkage).
    pub fn min_neighbours(&self) -> u32 {
        self.min_neighbours
    }

    /// The same parameters with another threshold.
    pub fn with_threshold(self, threshold_cm: f64) -> Result<Self, ParamError> {
        Ok(Params { threshold_cm: Params::new(threshold_cm, 1, self.method)?.threshold_cm, ..self })
    }

    /// The same parameters with another minimum weight.
    pub fn with_min_weight(self, min_weight: u64) -> Result<Self, ParamError> {
        Ok(Params { min_weight: Params::new(self.threshold_cm, min_weight, self.method)?.min_weight, ..self })
    }

    /// The same parameters with another estimator.
    pub fn with_estimator(self, estimator: Estimator) -> Self {
        Params { estimator, ..self }
    }

    /// Where each cluster's object is placed.
    pub fn estimator(&self) -> Estimator {
        self.estimator
    }

    /// The same parameters with another threshold rule (see [`crate::cluster::rule`]).
    pub fn with_rule(self, rule: ThresholdRule) -> Self {
        Params { rule, ..self }
    }

    /// Which threshold joins two neighbours.
    pub fn rule(&self) -> ThresholdRule {
        self.rule
    }

    /// The same parameters with another bridge (0 to [`MAX_BRIDGE`] particles; see
    /// [`crate::cluster::chain`]).
    pub fn with_bridge(self, bridge: u64) -> Result<Self, ParamError> {
        let bridge =
            u32::try_from(bridge).ok().filter(|&b| u64::from(b) <= MAX_BRIDGE).ok_or(ParamError::Bridge(bridge))?;
        Ok(Params { bridge, ..self })
    }

    /// How many particles that break a chain may be skipped (0: the paper's flow).
    pub fn bridge(&self) -> u32 {
        self.bridge
    }

    /// The same parameters with another beam width (degrees, above 0 and below 180).
    pub fn with_beam_width(self, deg: f64) -> Result<Self, ParamError> {
        if !(deg > 0.0 && deg < 180.0) {
            return Err(ParamError::BeamWidth(deg));
        }
        Ok(Params { beam_width_deg: deg, ..self })
    }

    /// The sonar's full beam width, degrees.
    pub fn beam_width_deg(&self) -> f64 {
        self.beam_width_deg
    }

    /// The same parameters with another method.
    pub fn with_method(self, method: Method) -> Self {
        Params { method, ..self }
    }

    /// Largest distance (cm) at which two particles are joined.
    pub fn threshold_cm(&self) -> f64 {
        self.threshold_cm
    }

    /// Clusters with fewer particles than this are kept but not shown.
    pub fn min_weight(&self) -> u32 {
        self.min_weight
    }

    /// The grouping method.
    pub fn method(&self) -> Method {
        self.method
    }

    /// Every parameter as `key=value` words (the page hands them to its file-reading worker,
    /// which clusters with them): [`Self::from_words`] reads them back to equal parameters.
    pub fn to_words(&self) -> String {
        format!(
            "threshold={} min-weight={} method={} min-neighbours={} estimate={} rule={} bridge={} beam-width={}",
            crate::numfmt::floatfmt::shortest(self.threshold_cm),
            self.min_weight,
            self.method,
            self.min_neighbours,
            self.estimator,
            self.rule,
            self.bridge,
            crate::numfmt::floatfmt::shortest(self.beam_width_deg)
        )
    }

    /// Reads [`Self::to_words`]' words; a missing key keeps its default, an unknown one is an
    /// error (so parameters added later are never silently dropped on the way).
    pub fn from_words(words: &str) -> Result<Self, ParamError> {
        let mut p = Params::default();
        for word in words.split_whitespace() {
            let (key, value) = word.split_once('=').unwrap_or((word, ""));
            // The core's own number reader: `str::parse` would add its tables to the page.
            let number = || crate::numfmt::parse_f64(value).ok_or_else(|| ParamError::Word(word.to_string()));
            let count = || {
                number().and_then(|v| {
                    (v >= 0.0 && v.fract() == 0.0 && v < 1e18)
                        .then_some(v as u64)
                        .ok_or(ParamError::Word(word.to_string()))
                })
            };
            p = match key {
                "threshold" => p.with_threshold(number()?)?,
                "min-weight" => p.with_min_weight(count()?)?,
                "method" => p.with_method(Method::parse(value)?),
                "min-neighbours" => p.with_min_neighbours(count()?)?,
                "estimate" => p.with_estimator(Estimator::parse(value)?),
                "rule" => p.with_rule(ThresholdRule::parse(value)?),
                "bridge" => p.with_bridge(count()?)?,
                "beam-width" => p.with_beam_width(number()?)?,
                _ => return Err(ParamError::Word(word.to_string())),
            };
        }
        Ok(p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_survive_their_words() {
        let base = Params::new(7.25, 3, Method::Linkage).expect("valid");
        for p in [
            Params::default(),
            base,
            base.with_min_neighbours(4).expect("valid"),
            base.with_estimator(Estimator::Arc),
            base.with_threshold(0.1 + 0.2).expect("valid"),
            base.with_rule(ThresholdRule::Range).with_bridge(2).expect("valid"),
            base.with_estimator(Estimator::Beam).with_beam_width(22.5).expect("valid"),
        ] {
            assert_eq!(Params::from_words(&p.to_words()), Ok(p), "{}", p.to_words());
        }
        assert!(matches!(Params::from_words("threshold=x"), Err(ParamError::Word(_))));
        assert!(matches!(Params::from_words("colour=red"), Err(ParamError::Word(_))));
    }

    #[test]
    fn rejects_bad_values_with_actionable_messages() {
        for t in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            let e = Params::new(t, 1, Method::Sweep).unwrap_err();
            assert!(e.to_string().contains("greater than 0"), "{e}");
        }
        // Found by fuzzing (`cluster` target): 4.4e252 squared is ∞, and `d² <= ∞` joined
        // points infinitely far apart in the brute-force test but not in the grid.
        // Likewise 1e-200, whose square underflows to 0.
        for t in [4.443883830038637e252, f64::MAX, 1.0000001e150, 1e-200, 5e-324] {
            assert_eq!(Params::new(t, 1, Method::Linkage), Err(ParamError::Threshold(t)));
        }
        assert!(Params::new(MAX_THRESHOLD_CM, 1, Method::Linkage).is_ok());
        let e = Params::new(1.0, 0, Method::Sweep).unwrap_err();
        assert!(e.to_string().contains("at least 1"));
        assert!(Params::new(1.0, u64::MAX, Method::Sweep).is_err());
        assert_eq!(Method::parse("linkage"), Ok(Method::Linkage));
        assert!(Method::parse("kmeans").unwrap_err().to_string().contains("sweep"));
        assert_eq!(ThresholdRule::parse("range"), Ok(ThresholdRule::Range));
        assert!(ThresholdRule::parse("adaptive").is_err());
        assert_eq!(Params::default().with_bridge(11), Err(ParamError::Bridge(11)));
        assert!(Params::default().with_beam_width(180.0).is_err());
    }
}
