//! Range calibration: fitting `range' = scale · range + offset` from objects at known distances.
//!
//! Hobby rigs read short: the most copied sketches compute `duration * 0.034 / 2` (0.9 % short
//! of 343 m/s) and truncate it to whole centimetres, and `pulseIn` reads a little short again.
//! Given targets (a true distance, and optionally the bearing the object is at), each group's
//! shown cluster nearest each target is found (with a bearing: within 10° of it, the one
//! nearest the target's place; without: the one nearest its range), and its measured range is the interquartile mean of its members'
//! ranges from where they were seen (robust to a stray echo, and unlike a median of whole
//! centimetres it keeps the fractions that many readings' noise dithers in). Then, over every
//! (measured, true) pair, least squares fits
//!
//! ```text
//! one target:   scale = Σ m·t / Σ m²,  offset = 0
//! two or more:  scale = Σ (m − m̄)(t − t̄) / Σ (m − m̄)²,  offset = t̄ − scale · m̄
//! ```
//!
//! The fit is made on ranges as decoded (with the calibration already in force), so the new
//! calibration is the old one followed by the fit ([`RangeCalibration::then`]).

use std::fmt;

use crate::analysis::{Analysis, Group};
use crate::cluster::{Cluster, Seen};
use crate::decode::RangeCalibration;
use crate::geometry::{length, Point};

/// An object at a known distance: `RANGE` or `RANGE@BEARING` (cm, degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// The true distance from the sensor to the object's nearest surface, cm.
    pub range_cm: f64,
    /// The bearing it lies at (our convention: 0° right, 90° ahead), if given.
    pub bearing_deg: Option<f64>,
}

/// How far (degrees) a cluster may be from a target's bearing and still be its object.
pub const BEARING_WINDOW_DEG: f64 = 10.0;

impl Target {
    /// Parses `RANGE` or `RANGE@BEARING`.
    ///
    /// ```
    /// use sonarmap_core::calibrate::Target;
    /// assert_eq!(Target::parse("100@90"), Ok(Target { range_cm: 100.0, bearing_deg: Some(90.0) }));
    /// assert!(Target::parse("-3").is_err());
    /// ```
    pub fn parse(s: &str) -> Result<Target, CalibrationError> {
        let bad = || CalibrationError::BadTarget(s.chars().take(40).collect());
        let (r, b) = match s.split_once('@') {
            Some((r, b)) => (r, Some(b)),
            None => (s, None),
        };
        let num = |v: &str| crate::numfmt::parse_f64(v.trim()).filter(|v| v.is_finite());
        let range_cm = num(r).filter(|&r| r > 0.0 && r <= 10_000.0).ok_or_else(bad)?;
        let bearing_deg = match b {
            Some(b) => Some(num(b).filter(|b| b.abs() <= 360.0).ok_or_else(bad)?),
            None => None,
        };
        Ok(Target { range_cm, bearing_deg })
    }
}

/// One target matched with one cluster.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// Which target (0-based).
    pub target: usize,
    /// The cluster's measured range, cm.
    pub measured_cm: f64,
    /// The target's true range, cm.
    pub true_cm: f64,
}

/// A fitted calibration.
#[derive(Clone, Debug, PartialEq)]
pub struct Calibration {
    /// The calibration to decode with from now on (the one in force, then the fit).
    pub range: RangeCalibration,
    /// The fit alone, on ranges as decoded.
    pub fit: RangeCalibration,
    /// Every pair it was fitted on.
    pub pairs: Vec<Pair>,
    /// The root-mean-square difference between the fitted and the true ranges, cm.
    pub rms_cm: f64,
}

/// Why no calibration could be fitted.
#[derive(Clone, Debug, PartialEq)]
pub enum CalibrationError {
    /// No target given.
    NoTargets,
    /// A target that is not `RANGE` or `RANGE@BEARING`.
    BadTarget(String),
    /// No cluster was found for this target (0-based) in any sweep.
    NotFound(usize),
    /// The measured ranges do not tell a scale apart from an offset (all the same).
    Degenerate,
    /// The fit is beyond what a rig can be off by.
    OutOfRange(RangeCalibration),
}

impl fmt::Display for CalibrationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CalibrationError::NoTargets => {
                f.write_str("calibration needs at least one target: --target RANGE[@BEARING], e.g. --target 100@90")
            }
            CalibrationError::BadTarget(t) => write!(
                f,
                "target `{t}` is not RANGE or RANGE@BEARING (cm above 0, degrees), e.g. 100 or 100@90"
            ),
            CalibrationError::NotFound(i) => write!(
                f,
                "no shown cluster was found for target {} (within {}° of its bearing): check the bearing, or lower the minimum weight",
                i + 1,
                crate::numfmt::floatfmt::shortest(BEARING_WINDOW_DEG)
            ),
            CalibrationError::Degenerate => f.write_str(
                "the targets were measured at one range, so a scale and an offset cannot both be fitted: use targets at different distances",
            ),
            CalibrationError::OutOfRange(c) => write!(
                f,
                "the fit (scale {}, offset {} cm) is beyond what a rig is off by: check that each target is the object you meant",
                crate::numfmt::floatfmt::shortest(c.scale),
                crate::numfmt::floatfmt::shortest(c.offset_cm)
            ),
        }
    }
}

impl std::error::Error for CalibrationError {}

/// The interquartile mean of `ranges` (reordered here): the mean of the middle half, found by
/// selection (the arc estimate's, so the page carries no sort for it).
fn middle_mean(ranges: &mut [f64]) -> f64 {
    let n = ranges.len();
    if n == 0 {
        return f64::NAN;
    }
    let (a, b) = (n / 4, (n - n / 4).max(n / 4 + 1));
    ranges.select_nth_unstable_by(a, f64::total_cmp);
    let rest = &mut ranges[a..];
    rest.select_nth_unstable_by(b - a - 1, f64::total_cmp);
    let mid = &ranges[a..b];
    mid.iter().sum::<f64>() / mid.len() as f64
}

/// A cluster's bearing (degrees, of its arc estimate) and measured range (the interquartile
/// mean of its members' ranges, cm), both from where it was seen; `ranges` is scratch.
pub fn measure(g: &Group, c: &Cluster, seen: Seen<'_>, ranges: &mut Vec<f64>) -> Option<(f64, f64)> {
    let o = seen.origin(seen.vantage(&g.particles[*c.members.first()? as usize]));
    ranges.clear();
    ranges.extend(c.members.iter().map(|&i| {
        let p = g.particles[i as usize].pos();
        length(p.x - o.x, p.y - o.y)
    }));
    let arc = c.arc(&g.particles, seen);
    let d = Point::new(arc.x - o.x, arc.y - o.y);
    Some((d.bearing_deg(), middle_mean(ranges)))
}

/// Matches every target with a shown cluster in every group of `analysis`.
pub fn pairs(analysis: &Analysis, targets: &[Target]) -> Result<Vec<Pair>, CalibrationError> {
    let seen = analysis.seen();
    let mut out = Vec::new();
    let mut ranges = Vec::new();
    for g in analysis.groups() {
        // Each shown cluster's bearing and measured range, from where it was seen.
        let measured: Vec<(f64, f64)> =
            g.clusters.iter().filter(|c| c.shown).filter_map(|c| measure(g, c, seen, &mut ranges)).collect();
        for (k, t) in targets.iter().enumerate() {
            let off = |b: f64| {
                // `rem_euclid(360.0)` by the exact remainder without `%` (see `rem_360`).
                let d = crate::geometry::rem_360(b - t.bearing_deg.unwrap_or(b));
                let d = if d < 0.0 { d + 360.0 } else { d };
                d.min(360.0 - d)
            };
            // With a bearing: the cluster nearest the target's place (within the window);
            // without: the one nearest its range.
            let key = |&(b, r): &(f64, f64)| match t.bearing_deg {
                Some(tb) => Point::from_polar(r, b).distance(Point::from_polar(t.range_cm, tb)),
                None => (r - t.range_cm).abs(),
            };
            let best = measured
                .iter()
                .filter(|&&(b, _)| off(b) <= BEARING_WINDOW_DEG)
                .min_by(|x, y| key(x).total_cmp(&key(y)));
            if let Some(&(_, m)) = best {
                out.push(Pair { target: k, measured_cm: m, true_cm: t.range_cm });
            }
        }
    }
    if let Some(missing) = (0..targets.len()).find(|k| !out.iter().any(|p| p.target == *k)) {
        return Err(CalibrationError::NotFound(missing));
    }
    Ok(out)
}

/// Least squares over `pairs`: a scale alone when they hold one true range, else a scale and an
/// offset.
pub fn fit(pairs: &[Pair]) -> Result<RangeCalibration, CalibrationError> {
    let n = pairs.len() as f64;
    if pairs.is_empty() {
        return Err(CalibrationError::NoTargets);
    }
    let one_range = pairs.iter().all(|p| p.true_cm == pairs[0].true_cm);
    let c = if one_range {
        let (mt, mm) = pairs
            .iter()
            .fold((0.0, 0.0), |(a, b), p| (a + p.measured_cm * p.true_cm, b + p.measured_cm * p.measured_cm));
        RangeCalibration { scale: mt / mm, offset_cm: 0.0 }
    } else {
        let m_bar = pairs.iter().map(|p| p.measured_cm).sum::<f64>() / n;
        let t_bar = pairs.iter().map(|p| p.true_cm).sum::<f64>() / n;
        let (sxy, sxx) = pairs.iter().fold((0.0, 0.0), |(a, b), p| {
            let (dm, dt) = (p.measured_cm - m_bar, p.true_cm - t_bar);
            (a + dm * dt, b + dm * dm)
        });
        if sxx <= 1e-9 * n {
            return Err(CalibrationError::Degenerate);
        }
        let scale = sxy / sxx;
        RangeCalibration { scale, offset_cm: t_bar - scale * m_bar }
    };
    let max = RangeCalibration::MAX_SCALE;
    let ok = (1.0 / max..=max).contains(&c.scale) && c.offset_cm.abs() <= RangeCalibration::MAX_OFFSET_CM;
    if ok {
        Ok(c)
    } else {
        Err(CalibrationError::OutOfRange(c))
    }
}

/// Fits a calibration for `analysis` (decoded with `current`) from `targets`.
pub fn calibrate(
    analysis: &Analysis,
    targets: &[Target],
    current: RangeCalibration,
) -> Result<Calibration, CalibrationError> {
    if targets.is_empty() {
        return Err(CalibrationError::NoTargets);
    }
    let pairs = pairs(analysis, targets)?;
    let fit = fit(&pairs)?;
    let sq = pairs.iter().map(|p| (fit.scale * p.measured_cm + fit.offset_cm - p.true_cm).powi(2)).sum::<f64>();
    let rms_cm = (sq / pairs.len() as f64).sqrt();
    Ok(Calibration { range: current.then(fit), fit, pairs, rms_cm })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(m: f64, t: f64) -> Pair {
        Pair { target: 0, measured_cm: m, true_cm: t }
    }

    #[test]
    fn fits_a_scale_from_one_range_and_a_line_from_two() {
        let one = fit(&[pair(98.0, 100.0), pair(98.2, 100.0)]).expect("fits");
        assert!((one.scale - 100.0 * 196.2 / (98.0f64.powi(2) + 98.2f64.powi(2))).abs() < 1e-12);
        assert_eq!(one.offset_cm, 0.0);
        let two = fit(&[pair(49.0, 50.0), pair(98.5, 100.0), pair(196.5, 200.0)]).expect("fits");
        assert!((two.scale - 1.016).abs() < 0.01 && two.offset_cm.abs() < 1.0, "{two:?}");
        assert_eq!(
            fit(&[pair(50.0, 60.0), Pair { target: 1, measured_cm: 50.0, true_cm: 80.0 }]),
            Err(CalibrationError::Degenerate)
        );
        assert!(matches!(fit(&[pair(10.0, 1000.0)]), Err(CalibrationError::OutOfRange(_))));
        assert_eq!(fit(&[]), Err(CalibrationError::NoTargets));
    }

    #[test]
    fn a_calibration_composes_with_the_one_in_force() {
        let first = RangeCalibration { scale: 1.01, offset_cm: 0.5 };
        let then = RangeCalibration { scale: 1.005, offset_cm: -0.2 };
        let both = first.then(then);
        let r = 123.0;
        assert!((both.apply(r).unwrap_or(0.0) - then.apply(first.apply(r).unwrap_or(0.0)).unwrap_or(0.0)).abs() < 1e-9);
    }

    #[test]
    fn targets_parse_and_refuse_nonsense() {
        assert_eq!(Target::parse("70"), Ok(Target { range_cm: 70.0, bearing_deg: None }));
        for bad in ["", "0", "abc", "70@", "70@x", "70@400", "inf"] {
            assert!(matches!(Target::parse(bad), Err(CalibrationError::BadTarget(_))), "{bad}");
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// Exact pairs from any calibration are fitted back exactly (to rounding).
            #[test]
            fn exact_pairs_give_their_calibration_back(s in 0.9f64..1.1, o in -5.0f64..5.0, m in proptest::collection::vec(20.0f64..390.0, 2..12)) {
                prop_assume!(m.iter().any(|&x| (x - m[0]).abs() > 1.0));
                let pairs: Vec<Pair> = m.iter().enumerate().map(|(k, &x)| Pair { target: k, measured_cm: x, true_cm: s * x + o }).collect();
                let c = fit(&pairs).expect("fits");
                prop_assert!((c.scale - s).abs() < 1e-9 && (c.offset_cm - o).abs() < 1e-6, "{:?}", c);
            }
        }
    }
}
