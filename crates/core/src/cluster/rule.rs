//! The threshold rule: the paper's fixed number, or a threshold that grows with range.
//!
//! The paper: the threshold "can be defined as fix number or dynamically change along with the
//! maturity of the data". A rotating sonar samples far objects sparsely (1° at 300 cm is 5.2 cm
//! between neighbours), so a fixed threshold small enough to keep near objects apart splits far
//! ones. The range rule is the adaptive breakpoint detector's (Borges and Aldon, 2004): two
//! neighbours seen Δφ apart from the rig, the earlier at range r, are joined within
//!
//! ```text
//! D(r, Δφ) = max(T, r · sin Δφ / sin(λ − Δφ) + 3σ)
//! ```
//!
//! where T is the fixed threshold (the rule never joins less than the paper's), λ = 30° the
//! shallowest incidence at which a surface still counts as one (a surface seen more obliquely is
//! split), and 3σ = 3 cm the noise margin (σ = 1 cm: rigs print whole centimetres). Δφ is the
//! servo's step: the angle between the two particles divided by how many readings apart they
//! are, so no-echo readings between them do not grow the threshold (the distance alone decides
//! across a gap, as with the fixed rule), capped at 10°.

use crate::geometry::Point;

/// λ: the shallowest incidence (degrees) at which a surface still counts as one.
pub const INCIDENCE_DEG: f64 = 30.0;
/// 3σ: the noise margin (cm), σ = 1 cm.
pub const NOISE_MARGIN_CM: f64 = 3.0;
/// The largest angular step (degrees) the rule grows with.
pub const MAX_STEP_DEG: f64 = 10.0;

/// The range rule's numbers for one comparison: what explain mode shows.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeThreshold {
    /// The earlier particle's range from where it was seen, cm.
    pub range_cm: f64,
    /// The servo's step between them seen from there, degrees: their angle over how many
    /// readings apart they are (capped at [`MAX_STEP_DEG`]).
    pub step_deg: f64,
    /// `r · sin Δφ / sin(λ − Δφ) + 3σ`, cm.
    pub grown_cm: f64,
    /// The fixed threshold, the rule's floor, cm.
    pub fixed_cm: f64,
    /// The threshold in force: the larger of `grown_cm` and the fixed threshold, cm.
    pub threshold_cm: f64,
}

/// The range rule's threshold for joining `p` to `q` (read `apart` readings before it, at least
/// 1), both seen from `o`, with the fixed threshold `fixed_cm` as its floor.
///
/// ```
/// use sonarmap_core::{cluster::rule::range_threshold, geometry::Point};
/// let (o, q, p) = (Point::new(0.0, 0.0), Point::from_polar(300.0, 90.0), Point::from_polar(300.0, 91.0));
/// let t = range_threshold(q, p, o, 1, 6.0);
/// // 300 · sin 1° / sin 29° + 3 = 13.8 cm.
/// assert!((t.threshold_cm - 13.80).abs() < 0.01);
/// ```
pub fn range_threshold(q: Point, p: Point, o: Point, apart: u32, fixed_cm: f64) -> RangeThreshold {
    let (qx, qy, px, py) = (q.x - o.x, q.y - o.y, p.x - o.x, p.y - o.y);
    let range_cm = crate::geometry::length(qx, qy);
    let angle = libm::atan2((qx * py - qy * px).abs(), qx * px + qy * py);
    let step_deg = (angle.to_degrees() / f64::from(apart.max(1))).min(MAX_STEP_DEG);
    // The crate's degree sine (the page carries no other).
    let sin = |deg: f64| crate::geometry::sin_cos_deg(deg).0;
    let grown_cm = range_cm * sin(step_deg) / sin(INCIDENCE_DEG - step_deg) + NOISE_MARGIN_CM;
    RangeThreshold { range_cm, step_deg, grown_cm, fixed_cm, threshold_cm: grown_cm.max(fixed_cm) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grows_with_range_and_step_and_never_falls_below_the_fixed_threshold() {
        let o = Point::new(0.0, 0.0);
        let at = |r: f64, a: f64| Point::from_polar(r, a);
        let t =
            |r: f64, step: f64, fixed: f64| range_threshold(at(r, 90.0), at(r, 90.0 + step), o, 1, fixed).threshold_cm;
        assert!((t(100.0, 1.0, 1.0) - (100.0 * 1f64.to_radians().sin() / 29f64.to_radians().sin() + 3.0)).abs() < 1e-9);
        assert!(t(300.0, 1.0, 1.0) > t(200.0, 1.0, 1.0) && t(200.0, 2.0, 1.0) > t(200.0, 1.0, 1.0));
        assert_eq!(t(50.0, 1.0, 10.0), 10.0);
        // Capped at 10°: a long gap does not open the threshold further.
        assert_eq!(t(100.0, 40.0, 1.0), t(100.0, 10.0, 1.0));
        // Across a gap, the step is the servo's: 4° over 4 readings grows it as 1° does.
        let gap = range_threshold(at(100.0, 90.0), at(100.0, 94.0), o, 4, 1.0).threshold_cm;
        assert!((gap - t(100.0, 1.0, 1.0)).abs() < 1e-9);
    }
}
