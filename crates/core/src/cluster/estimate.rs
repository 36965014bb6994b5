//! From cluster labels to object estimates: the paper's "average location" and certainty.

use super::params::Estimator;
use crate::geometry::{length, Point};
use crate::reading::Particle;

/// Where the particles were seen from: each sweep's vantage point (`by_sweep[p.sweep]`, 0 when
/// missing) and where each vantage point stood (`origins[v]`, the origin when missing).
#[derive(Clone, Copy, Debug, Default)]
pub struct Seen<'a> {
    /// The vantage point of each sweep, by sweep index.
    pub by_sweep: &'a [u32],
    /// Where each vantage point stood, cm.
    pub origins: &'a [Point],
}

impl Seen<'_> {
    /// The vantage point particle `p` was seen from.
    pub fn vantage(&self, p: &Particle) -> u32 {
        self.by_sweep.get(p.sweep as usize).copied().unwrap_or(0)
    }

    /// Where vantage point `v` stood.
    pub fn origin(&self, v: u32) -> Point {
        self.origins.get(v as usize).copied().unwrap_or(Point::new(0.0, 0.0))
    }
}

/// One cluster of particles and the object estimate made from it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Cluster {
    /// 1-based id, in order of the cluster's first particle in reading order; stable whatever the
    /// minimum weight, so hiding clusters never renumbers the others.
    pub id: u32,
    /// The object's estimated position (cm): [`Self::mean`], the arc estimate or the beam
    /// estimate, as chosen.
    pub centroid: Point,
    /// Mean of the members' Cartesian positions (cm): the paper's estimate.
    pub mean: Point,
    /// On the echo arc: the members' median range at their middle bearing (cm); see
    /// [`arc_estimate`]. Worked out while clustering only when the arc or beam estimate is
    /// chosen (`None` with the mean: a median per cluster is a sixth of a large log's run);
    /// [`Cluster::arc`] gives it either way.
    pub arc: Option<Point>,
    /// Range of the centroid from the sensor (cm).
    pub range_cm: f64,
    /// Bearing of the centroid (degrees, `[0, 360)`).
    pub bearing_deg: f64,
    /// Number of particles: the paper's certainty.
    pub weight: usize,
    /// Largest distance of a member from the mean (cm).
    pub spread_cm: f64,
    /// False when `weight` is below the minimum weight: kept, but not shown.
    pub shown: bool,
    /// How many distinct sweeps its particles come from.
    pub sweeps: usize,
    /// How many distinct vantage points (poses) saw it: the certainty rising with more views.
    pub vantage_points: usize,
    /// Indices of the members in the particle slice that was clustered, ascending.
    #[serde(skip)]
    pub members: Vec<u32>,
}

impl Cluster {
    /// The arc estimate: the one worked out while clustering, or else worked out now from the
    /// members (`particles` and `seen` are what the cluster was made from), to the same bits.
    pub fn arc(&self, particles: &[Particle], seen: Seen<'_>) -> Point {
        self.arc.unwrap_or_else(|| arc_estimate(particles, &self.members, seen).unwrap_or(self.mean))
    }
}

/// Builds one [`Cluster`] per label. `labels[i]` is particle `i`'s cluster, numbered from 0 in
/// order of first appearance (as the labelling functions return them). `seen` tells where each
/// particle was seen from (the sensor, for the arc estimate).
///
/// Two passes in reading order, whatever the number of clusters: the first fills every
/// cluster's members (each list allocated once, at its size) and feeds each cluster's sums, arc
/// estimate and counts; the second measures the spread about the means. Each cluster sees its
/// members in ascending order, as a pass over its member list would, so every sum is the same to
/// the last bit.
pub fn estimate(
    particles: &[Particle],
    labels: &[u32],
    min_weight: u32,
    estimator: Estimator,
    seen: Seen<'_>,
) -> Vec<Cluster> {
    debug_assert_eq!(particles.len(), labels.len());
    let count = labels.iter().max().map_or(0, |&m| m as usize + 1);
    let mut acc: Vec<Accumulator> = vec![Accumulator::default(); count];
    for &l in labels {
        acc[l as usize].size += 1;
    }
    for a in &mut acc {
        a.members.reserve_exact(a.size);
    }
    let arcs = estimator != Estimator::Mean;
    for (i, (&l, p)) in labels.iter().zip(particles).enumerate() {
        acc[l as usize].add(i as u32, p, seen, arcs);
    }
    let means: Vec<Point> = acc.iter().map(|a| Point::new(a.sum.0 / a.size as f64, a.sum.1 / a.size as f64)).collect();
    // The largest distance is the root of the largest squared distance (the root is monotone and
    // correctly rounded): one root per cluster, not one per member.
    let mut far = vec![0.0f64; count];
    for (&l, p) in labels.iter().zip(particles) {
        let f = &mut far[l as usize];
        *f = f.max(p.pos().distance_squared(means[l as usize]));
    }
    // The arc estimate's ranges, one cluster at a time.
    let mut ranges = Vec::new();
    acc.into_iter()
        .zip(means)
        .zip(far)
        .enumerate()
        .map(|(label, ((a, mean), far))| {
            let Accumulator { members, arc, sweeps, vantages, .. } = a;
            let arc = arcs.then(|| arc.finish(particles, &members, seen, &mut ranges).unwrap_or(mean));
            // The beam estimate starts from the arc's (`super::beam` moves it when cut).
            let centroid = arc.unwrap_or(mean);
            let sweeps = sweeps.count(|| members.iter().map(|&i| particles[i as usize].sweep as usize).collect());
            let vantage_points =
                vantages.count(|| members.iter().map(|&i| seen.vantage(&particles[i as usize]) as usize).collect());
            Cluster {
                id: label as u32 + 1,
                mean,
                arc,
                sweeps,
                vantage_points,
                centroid,
                range_cm: centroid.range(),
                bearing_deg: centroid.bearing_deg(),
                weight: members.len(),
                spread_cm: far.sqrt(),
                shown: members.len() >= min_weight as usize,
                members,
            }
        })
        .collect()
}

/// What one cluster gathers in the first pass.
#[derive(Clone, Default)]
struct Accumulator {
    size: usize,
    members: Vec<u32>,
    sum: (f64, f64),
    arc: ArcSum,
    sweeps: Distinct,
    vantages: Distinct,
}

impl Accumulator {
    fn add(&mut self, i: u32, p: &Particle, seen: Seen<'_>, arc: bool) {
        self.members.push(i);
        self.sum = (self.sum.0 + p.pos().x, self.sum.1 + p.pos().y);
        let v = seen.vantage(p);
        if arc {
            self.arc.add(p, v, seen.origin(v));
        }
        self.sweeps.see(p.sweep as usize);
        self.vantages.see(v as usize);
    }
}

/// Counts distinct values seen in member order. Members come in reading order, so sweeps (and
/// usually poses) never go back: then counting the changes is enough, with no list; otherwise
/// the values are collected and sorted.
#[derive(Clone, Default)]
struct Distinct {
    last: Option<usize>,
    changes: usize,
    unordered: bool,
}

impl Distinct {
    fn see(&mut self, v: usize) {
        match self.last {
            Some(last) if v < last => self.unordered = true,
            Some(last) if v != last => self.changes += 1,
            None => self.changes = 1,
            _ => {}
        }
        self.last = Some(v);
    }

    fn count(self, all: impl FnOnce() -> Vec<usize>) -> usize {
        if !self.unordered {
            return self.changes;
        }
        let mut v = all();
        v.sort_unstable();
        v.dedup();
        v.len()
    }
}

/// The arc estimate of the members `members` of `particles`, or `None` for no members.
///
/// A sonar beam 15–30° wide hears one object at every servo angle the object is inside the
/// beam, always at the range of its nearest surface: the particles lie on an arc about the
/// sensor, and their mean falls inside the arc's chord, nearer than the object (for a 15° beam
/// and a small object at 100 cm, about 0.5 cm; for a 30° arc, 1.1 cm; more for wide objects and
/// side lobes). The echo range itself is the best-measured quantity, so the object is put at
/// the members' **median range** (robust to a stray echo) along their **middle bearing** (the
/// direction of the sum of their unit vectors), both seen from the vantage point each was
/// measured from; with several vantage points, their estimates are averaged, weighted by their
/// member counts.
pub fn arc_estimate(particles: &[Particle], members: &[u32], seen: Seen<'_>) -> Option<Point> {
    let mut arc = ArcSum::default();
    for &i in members {
        let p = &particles[i as usize];
        let v = seen.vantage(p);
        arc.add(p, v, seen.origin(v));
    }
    arc.finish(particles, members, seen, &mut Vec::new())
}

/// The arc estimate's sums, fed one member at a time in member order. The ranges are not kept:
/// [`ArcSum::finish`] gathers them from the members into one reused buffer, so a cluster costs
/// no allocation here (with one vantage point, the usual case).
#[derive(Clone, Default)]
struct ArcSum {
    /// The first vantage point's id, member count and sum of unit vectors.
    first: Option<Vantage>,
    /// Any others, in order of first appearance.
    others: Vec<Vantage>,
}

/// One vantage point's share of a cluster.
#[derive(Clone, Copy)]
struct Vantage {
    id: u32,
    count: usize,
    ux: f64,
    uy: f64,
}

impl ArcSum {
    fn add(&mut self, p: &Particle, vantage: u32, o: Point) {
        let (dx, dy) = (p.pos().x - o.x, p.pos().y - o.y);
        let len = length(dx, dy);
        let fresh = Vantage { id: vantage, count: 0, ux: 0.0, uy: 0.0 };
        let v = match &mut self.first {
            None => self.first.insert(fresh),
            Some(v) if v.id == vantage => v,
            Some(_) => match self.others.iter().position(|v| v.id == vantage) {
                Some(k) => &mut self.others[k],
                None => {
                    self.others.push(fresh);
                    let last = self.others.len() - 1;
                    &mut self.others[last]
                }
            },
        };
        v.count += 1;
        if len > 0.0 {
            v.ux += dx / len;
            v.uy += dy / len;
        }
    }

    /// The estimate, from the sums and the members' ranges (gathered into `ranges`, a scratch
    /// buffer the caller reuses across clusters). Never inlined: the estimate and the truth
    /// panel share one copy (2.7 kB of the page's module).
    #[inline(never)]
    fn finish(self, particles: &[Particle], members: &[u32], seen: Seen<'_>, ranges: &mut Vec<f64>) -> Option<Point> {
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        let several = !self.others.is_empty();
        for v in self.first.into_iter().chain(self.others) {
            let o = seen.origin(v.id);
            ranges.clear();
            // The range of each member from where it was seen (its reading's range, to the
            // rounding of placing it in the world frame).
            let range = |p: &Particle| length(p.pos().x - o.x, p.pos().y - o.y);
            let of_v = members.iter().map(|&i| &particles[i as usize]);
            if several {
                ranges.extend(of_v.filter(|p| seen.vantage(p) == v.id).map(range));
            } else {
                ranges.extend(of_v.map(range));
            }
            let m = ranges.len();
            if m == 0 {
                continue;
            }
            // The median by selection, not a full sort (a cluster may hold a million members).
            let (_, &mut upper, _) = ranges.select_nth_unstable_by(m / 2, f64::total_cmp);
            let median = if m % 2 == 1 {
                upper
            } else {
                let lower = ranges[..m / 2].iter().copied().fold(f64::NEG_INFINITY, f64::max);
                (lower + upper) / 2.0
            };
            let len = length(v.ux, v.uy);
            if len == 0.0 {
                return None;
            }
            sx += m as f64 * (o.x + median * v.ux / len);
            sy += m as f64 * (o.y + median * v.uy / len);
            n += m as f64;
        }
        (n > 0.0).then(|| Point::new(sx / n, sy / n))
    }
}

#[cfg(test)]
mod arc_tests {
    use super::*;

    /// Particles on an arc of radius `r` about `o`, bearings `from..=to` every degree, seen in
    /// sweep `sweep`.
    fn arc(o: Point, r: f64, from: i32, to: i32, sweep: u32) -> Vec<Particle> {
        (from..=to)
            .map(|a| {
                let rel = Point::from_polar(r, a as f64);
                Particle::new(Point::new(o.x + rel.x, o.y + rel.y), 0, sweep as usize)
            })
            .collect()
    }

    #[test]
    fn the_arc_estimate_sits_on_the_arc_where_the_mean_falls_short() {
        let ps = arc(Point::new(0.0, 0.0), 100.0, 60, 120, 0);
        let labels = vec![0; ps.len()];
        let mean = &estimate(&ps, &labels, 1, Estimator::Mean, Seen::default())[0];
        let on_arc = &estimate(&ps, &labels, 1, Estimator::Arc, Seen::default())[0];
        // A 60° arc's mean, 61 particles: r·mean(sin a) = 95.34 cm, 4.7 cm short.
        let expected = (60..=120).map(|a| 100.0 * libm::sin((a as f64).to_radians())).sum::<f64>() / 61.0;
        // Within 1e-5 cm: particles keep their positions as `f32`s (see `Particle`).
        assert!((mean.centroid.y - expected).abs() < 1e-5 && expected < 95.4, "{:?}", mean.centroid);
        assert!(on_arc.centroid.distance(Point::new(0.0, 100.0)) < 1e-5, "{:?}", on_arc.centroid);
        // The mean estimate leaves the arc to be asked for, and then gives the same bits.
        assert_eq!((mean.mean, mean.arc), (on_arc.mean, None));
        assert_eq!(Some(mean.arc(&ps, Seen::default())), on_arc.arc);
        assert_eq!(on_arc.spread_cm, mean.spread_cm);
    }

    #[test]
    fn a_stray_echo_does_not_move_the_arc_estimate() {
        let mut ps = arc(Point::new(0.0, 0.0), 100.0, 80, 100, 0);
        ps[3].set_pos(Point::from_polar(140.0, 83.0));
        let labels = vec![0; ps.len()];
        let c = &estimate(&ps, &labels, 1, Estimator::Arc, Seen::default())[0];
        assert!((c.centroid.range() - 100.0).abs() < 1e-5);
        assert!((c.centroid.bearing_deg() - 90.0).abs() < 0.2);
    }

    #[test]
    fn vantage_points_are_measured_from_where_they_stood() {
        // One object at (0, 100) seen from the origin and from (100, 0) (at 135°, range √2·100).
        let far = 100.0 * 2f64.sqrt();
        let mut ps = arc(Point::new(0.0, 0.0), 100.0, 80, 100, 0);
        ps.extend(arc(Point::new(100.0, 0.0), far, 125, 145, 1));
        let labels = vec![0; ps.len()];
        let origins = [Point::new(0.0, 0.0), Point::new(100.0, 0.0)];
        let seen = Seen { by_sweep: &[0, 1], origins: &origins };
        let c = &estimate(&ps, &labels, 1, Estimator::Arc, seen)[0];
        assert!(c.centroid.distance(Point::new(0.0, 100.0)) < 1e-6, "{:?}", c.centroid);
        assert!(c.mean.distance(Point::new(0.0, 100.0)) > 0.2);
    }
}
