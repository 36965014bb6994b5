//! The beam-aware estimate: where an object lies when a nearer one hides part of its arc.
//!
//! The sonar reports the nearest surface anywhere in its beam, placed on the beam's axis, so an
//! object is heard at every servo bearing within half a beam (h) of it: an unhidden object's
//! echoes span its bearing ± h, and the arc estimate's middle bearing is right. When a nearer
//! cluster borders one end of the arc (the reading just beyond that end is a nearer echo of a
//! cluster of two or more), that end was cut by occlusion, not by the beam: the object then lies
//! half a beam inside the **free** end,
//!
//! ```text
//! θ = θ_free − h (the far end cut)    θ = θ_free + h (the near end cut)
//! ```
//!
//! at the members' median range (the arc estimate's). The object may lie beyond the visible part
//! of its arc, behind the nearer one: that is what hid it. An arc free at both
//! ends, or cut at both, is placed as by the arc estimate, and so is a cluster seen from several
//! vantage points.

use super::estimate::{Cluster, Seen};
use crate::geometry::{length, Point};
use crate::reading::Particle;

/// How much nearer (cm) a bordering echo must be to count as hiding the arc's end.
pub const NEARER_BY_CM: f64 = 3.0;

/// Moves each cluster of `clusters` (made from `particles` with `labels`, as
/// [`super::estimate::estimate`] returns them, placed by the arc estimate) to its beam-aware
/// place, for a beam `beam_width_deg` wide.
pub fn place(particles: &[Particle], labels: &[u32], clusters: &mut [Cluster], seen: Seen<'_>, beam_width_deg: f64) {
    let sizes: Vec<usize> = clusters.iter().map(|c| c.weight).collect();
    let all = Labelled { particles, labels, sizes: &sizes };
    for (label, c) in clusters.iter_mut().enumerate() {
        let arc = c.arc(particles, seen);
        let p = beam_estimate(all, &c.members, label as u32, seen, beam_width_deg, arc);
        c.centroid = p;
        c.range_cm = p.range();
        c.bearing_deg = p.bearing_deg();
    }
}

/// What the beam estimate needs to know of the clustering: every particle's label and every
/// label's size.
#[derive(Clone, Copy, Debug)]
pub struct Labelled<'a> {
    /// The particles clustered, in reading order.
    pub particles: &'a [Particle],
    /// Each particle's cluster label.
    pub labels: &'a [u32],
    /// Each label's number of members.
    pub sizes: &'a [usize],
}

/// The beam-aware position of the cluster `members` (ascending indices into
/// `all.particles`, all of label `label`) whose arc estimate is `arc`, for a beam
/// `beam_width_deg` wide.
pub fn beam_estimate(
    all: Labelled<'_>,
    members: &[u32],
    label: u32,
    seen: Seen<'_>,
    beam_width_deg: f64,
    arc: Point,
) -> Point {
    let Some(&first) = members.first() else { return arc };
    let ps = all.particles;
    let v = seen.vantage(&ps[first as usize]);
    if members.iter().any(|&i| seen.vantage(&ps[i as usize]) != v) {
        return arc;
    }
    let o = seen.origin(v);
    let median = length(arc.x - o.x, arc.y - o.y);
    if median == 0.0 {
        return arc;
    }
    let (ux, uy) = ((arc.x - o.x) / median, (arc.y - o.y) / median);
    // Bearing (degrees) of a particle about the arc's middle bearing, counter-clockwise positive.
    let rel = |p: &Particle| {
        let (dx, dy) = (p.pos().x - o.x, p.pos().y - o.y);
        libm::atan2(ux * dy - uy * dx, ux * dx + uy * dy).to_degrees()
    };
    let (mut lo, mut hi) = ((f64::INFINITY, first), (f64::NEG_INFINITY, first));
    for &i in members {
        let b = rel(&ps[i as usize]);
        if b < lo.0 {
            lo = (b, i);
        }
        if b > hi.0 {
            hi = (b, i);
        }
    }
    // Is the end at member `edge` (bearing `b`) bordered, beyond it, by a nearer cluster?
    let hidden = |edge: u32, b: f64, beyond: f64| {
        let e = edge as usize;
        [e.wrapping_sub(1), e + 1].into_iter().filter(|&n| n < ps.len()).any(|n| {
            let q = &ps[n];
            let l = all.labels[n];
            l != label
                && all.sizes.get(l as usize).is_some_and(|&s| s >= 2)
                && seen.vantage(q) == v
                && q.reading.abs_diff(ps[e].reading) == 1
                && length(q.pos().x - o.x, q.pos().y - o.y) < median - NEARER_BY_CM
                && (rel(q) - b) * beyond > 0.0
        })
    };
    let h = beam_width_deg / 2.0;
    let theta = match (hidden(lo.1, lo.0, -1.0), hidden(hi.1, hi.0, 1.0)) {
        (true, false) => hi.0 - h,
        (false, true) => lo.0 + h,
        _ => return arc,
    };
    let (s, c) = crate::geometry::sin_cos_deg(theta);
    Point::new(o.x + median * (ux * c - uy * s), o.y + median * (ux * s + uy * c))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cluster::{cluster, Estimator, Method, Params};

    /// Readings one degree apart from `from` to `to` (descending when `from > to`), each at the
    /// range `range(bearing)`.
    fn sweep(from: i32, to: i32, range: impl Fn(i32) -> f64) -> Vec<Particle> {
        let step = if to >= from { 1 } else { -1 };
        let mut a = from;
        let mut out = Vec::new();
        loop {
            out.push(Particle::new(Point::from_polar(range(a), f64::from(a)), out.len(), 0));
            if a == to {
                break out;
            }
            a += step;
        }
    }

    #[test]
    fn a_half_hidden_arc_is_placed_half_a_beam_inside_its_free_end() {
        // An object at 90°, 120 cm, heard over 82.5–97.5°; a nearer one at 60 cm covers 70–88°.
        let ps = sweep(70, 100, |a| {
            if a <= 88 {
                60.0
            } else if a <= 97 {
                120.0
            } else {
                300.0
            }
        });
        let p = Params::new(10.0, 1, Method::Sweep).expect("valid").with_estimator(Estimator::Beam);
        let c = cluster(&ps, &p);
        assert_eq!(c.len(), 3);
        // 89–97°: the arc's middle is 93°, the beam's 97 − 7.5 = 89.5°.
        assert!((c[1].arc.unwrap().bearing_deg() - 93.0).abs() < 0.01, "{:?}", c[1].arc);
        // Within 1e-5: particles keep their positions as `f32`s.
        assert!((c[1].centroid.bearing_deg() - 89.5).abs() < 1e-5, "{:?}", c[1].centroid);
        assert!((c[1].centroid.range() - 120.0).abs() < 1e-5);
        // The nearer object is unhidden: beam = arc there; the far wall's end at 98° borders a
        // nearer cluster too, but its own far end is the sweep's end: free.
        assert_eq!(Some(c[0].centroid), c[0].arc);
    }

    #[test]
    fn a_stray_echo_or_a_gap_is_no_occlusion() {
        // A lone near echo (a cluster of one) beside the arc does not count.
        let ps = sweep(80, 100, |a| {
            if a == 82 {
                20.0
            } else if a < 82 {
                400.0
            } else {
                120.0
            }
        });
        let p = Params::new(10.0, 1, Method::Sweep).expect("valid").with_estimator(Estimator::Beam);
        let c = cluster(&ps, &p);
        let far = c.iter().find(|c| (c.range_cm - 120.0).abs() < 1.0).expect("the arc");
        assert_eq!(Some(far.centroid), far.arc);
    }
}
