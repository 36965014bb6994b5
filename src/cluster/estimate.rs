//! From cluster labels to object estimates: the paper's "average location" and certainty.

use crate::geometry::Point;
use crate::reading::Particle;

/// One cluster of particles and the object estimate made from it.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Cluster {
    /// 1-based id, in order of the cluster's first particle in reading order; stable whatever the
    /// minimum weight, so hiding clusters never renumbers the others.
    pub id: u32,
    /// Mean of the members' Cartesian positions (cm).
    pub centroid: Point,
    /// Range of the centroid from the sensor (cm).
    pub range_cm: f64,
    /// Bearing of the centroid (degrees, `[0, 360)`).
    pub bearing_deg: f64,
    /// Number of particles: the paper's certainty.
    pub weight: usize,
    /// Largest distance of a member from the centroid (cm).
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

/// Builds one [`Cluster`] per label. `labels[i]` is particle `i`'s cluster, numbered from 0 in
/// order of first appearance (as the labelling functions return them).
pub fn estimate(particles: &[Particle], labels: &[u32], min_weight: u32) -> Vec<Cluster> {
    debug_assert_eq!(particles.len(), labels.len());
    let count = labels.iter().max().map_or(0, |&m| m as usize + 1);
    let mut members: Vec<Vec<u32>> = vec![Vec::new(); count];
    for (i, &l) in labels.iter().enumerate() {
        members[l as usize].push(i as u32);
    }
    members
        .into_iter()
        .enumerate()
        .map(|(label, members)| {
            let n = members.len() as f64;
            let (sx, sy) = members.iter().fold((0.0, 0.0), |(sx, sy), &i| {
                let p = particles[i as usize].pos;
                (sx + p.x, sy + p.y)
            });
            let centroid = Point::new(sx / n, sy / n);
            let spread_cm = members.iter().map(|&i| particles[i as usize].pos.distance(centroid)).fold(0.0, f64::max);
            let distinct = |key: &dyn Fn(&Particle) -> usize| {
                let mut v: Vec<usize> = members.iter().map(|&i| key(&particles[i as usize])).collect();
                v.sort_unstable();
                v.dedup();
                v.len()
            };
            let sweeps = distinct(&|p| p.sweep);
            let vantage_points = distinct(&|p| p.vantage as usize);
            Cluster {
                id: label as u32 + 1,
                sweeps,
                vantage_points,
                centroid,
                range_cm: centroid.range(),
                bearing_deg: centroid.bearing_deg(),
                weight: members.len(),
                spread_cm,
                shown: members.len() >= min_weight as usize,
                members,
            }
        })
        .collect()
}
