//! Which of a stop's landmarks are which of the map's: a search over pairs of landmarks, then a
//! weighted least-squares fit on every landmark that agrees, then a check.
//!
//! Why pairs: a rigid motion keeps distances, so two of the stop's landmarks d cm apart can
//! only be two of the map's about d cm apart. Each such match (both ways round) fixes one
//! candidate motion; the candidate is scored by how many of the stop's landmarks it lays within
//! the gate of a map landmark (one to one), refined by the fit on those, and re-scored. This is
//! RANSAC with every seed tried instead of random ones: the stop's heaviest landmarks seed it
//! (the most certain objects, and a bounded number of pairs), so the result is the same on
//! every run and in the page and the CLI. Two candidates that lay the landmarks in clearly
//! different places yet agree as well are a symmetric layout: the search says "ambiguous" and
//! gives both, rather than choose.

use super::fit::{fit, residual, Pair};
use crate::geometry::Point;
use crate::pose::Pose;

/// An object estimate used to place a stop: where it is and how certain (its weight).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landmark {
    /// Position, cm (the stop's rig frame, or the world for the map's).
    pub pos: Point,
    /// Certainty: its particles (> 0).
    pub weight: f64,
}

/// The search's tolerances.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// A placed landmark within this of a map landmark agrees with it, cm.
    pub gate_cm: f64,
    /// Two distances this close may be the same pair of objects, cm.
    pub pair_tolerance_cm: f64,
    /// Pairs of landmarks nearer than this give too poor a direction to seed a candidate, cm.
    pub min_separation_cm: f64,
    /// How many of the stop's heaviest landmarks seed candidates.
    pub seeds: usize,
}

impl Default for Settings {
    /// Tolerances for an HC-SR04's estimates: ranges good to ~1–2 cm, an object's estimate
    /// within ~3 cm from one stop, so 12 cm gates a match and 8 cm a distance.
    fn default() -> Self {
        Settings { gate_cm: 12.0, pair_tolerance_cm: 8.0, min_separation_cm: 20.0, seeds: 10 }
    }
}

/// The fewest agreeing landmarks a pose may rest on: two fix a motion exactly, a third checks it.
pub const MIN_LANDMARKS: usize = 3;

/// One candidate placement of a stop.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// The stop's pose in the world.
    pub pose: Pose,
    /// The weighted RMS distance between the placed landmarks and their partners, cm.
    pub residual_cm: f64,
    /// The landmarks it rests on: (the stop's index, the map's index), by the stop's index.
    pub matches: Vec<(usize, usize)>,
}

/// What the search found for one stop.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// One placement, clearly better than any other.
    Placed(Fit),
    /// Fewer than [`MIN_LANDMARKS`] landmarks to rest on: `usable` is the most found.
    NotEnoughLandmarks {
        /// The most landmarks any placement rested on (or the fewer landmarks given).
        usable: usize,
    },
    /// Two placements as good as each other that put the stop in different places (a symmetric
    /// layout): the best and its rival.
    Ambiguous {
        /// The better of the two by its score.
        best: Fit,
        /// The other.
        rival: Fit,
    },
}

/// Places `stop` (landmarks in the stop's rig frame) on `map` (landmarks in the world).
pub fn register(stop: &[Landmark], map: &[Landmark], s: &Settings) -> Outcome {
    let usable = stop.len().min(map.len());
    if usable < MIN_LANDMARKS {
        return Outcome::NotEnoughLandmarks { usable };
    }
    // The map's pairs by distance, for a search by the stop's pairs' distances.
    let mut map_pairs: Vec<(f64, usize, usize)> = Vec::new();
    for k in 0..map.len() {
        for l in k + 1..map.len() {
            let d = map[k].pos.distance(map[l].pos);
            if d + s.pair_tolerance_cm >= s.min_separation_cm {
                map_pairs.push((d, k, l));
            }
        }
    }
    map_pairs.sort_by(|a, b| a.0.total_cmp(&b.0));
    // The seeds: the heaviest landmarks (ties by index, so the order never depends on sorting).
    let mut order: Vec<usize> = (0..stop.len()).collect();
    order.sort_by(|&a, &b| stop[b].weight.total_cmp(&stop[a].weight).then(a.cmp(&b)));
    order.truncate(s.seeds.max(2));

    let mut candidates: Vec<Fit> = Vec::new();
    let mut most = 0;
    for (n, &i) in order.iter().enumerate() {
        for &j in &order[n + 1..] {
            let d = stop[i].pos.distance(stop[j].pos);
            if d < s.min_separation_cm {
                continue;
            }
            let from = map_pairs.partition_point(|m| m.0 < d - s.pair_tolerance_cm);
            for &(dm, k, l) in &map_pairs[from..] {
                if dm > d + s.pair_tolerance_cm {
                    break;
                }
                for (k, l) in [(k, l), (l, k)] {
                    let seed = [
                        Pair { from: stop[i].pos, to: map[k].pos, weight: 1.0 },
                        Pair { from: stop[j].pos, to: map[l].pos, weight: 1.0 },
                    ];
                    match fit(&seed).map(|pose| refine(pose, stop, map, s)) {
                        Some(Ok(c)) => keep(&mut candidates, c, stop, s),
                        Some(Err(agreed)) => most = most.max(agreed),
                        None => {}
                    }
                }
            }
        }
    }
    decide(candidates, most, stop, s)
}

/// The candidate from `pose`: matched, fitted on its matches and matched again until the matches
/// settle (at most four rounds); `Err` with how many agreed when fewer than [`MIN_LANDMARKS`].
fn refine(mut pose: Pose, stop: &[Landmark], map: &[Landmark], s: &Settings) -> Result<Fit, usize> {
    let mut matches = associate(&pose, stop, map, s.gate_cm);
    for _ in 0..4 {
        if matches.len() < MIN_LANDMARKS {
            return Err(matches.len());
        }
        pose = fit(&pairs(&matches, stop, map)).ok_or(matches.len())?;
        let next = associate(&pose, stop, map, s.gate_cm);
        if next == matches {
            break;
        }
        matches = next;
    }
    if matches.len() < MIN_LANDMARKS {
        return Err(matches.len());
    }
    let residual_cm = residual(&pose, &pairs(&matches, stop, map));
    Ok(Fit { pose, residual_cm, matches })
}

/// The fit's pairs for `matches`, each weighted by the lesser certainty of its two landmarks.
fn pairs(matches: &[(usize, usize)], stop: &[Landmark], map: &[Landmark]) -> Vec<Pair> {
    matches
        .iter()
        .map(|&(i, k)| Pair { from: stop[i].pos, to: map[k].pos, weight: stop[i].weight.min(map[k].weight) })
        .collect()
}

/// One to one, nearest first: each of the stop's landmarks placed by `pose` and the map landmark
/// within `gate` of it, the closest pairs taken first; sorted by the stop's index.
fn associate(pose: &Pose, stop: &[Landmark], map: &[Landmark], gate: f64) -> Vec<(usize, usize)> {
    let mut near: Vec<(f64, usize, usize)> = Vec::new();
    for (i, a) in stop.iter().enumerate() {
        let p = pose.to_world(a.pos);
        for (k, b) in map.iter().enumerate() {
            let d = p.distance(b.pos);
            if d <= gate {
                near.push((d, i, k));
            }
        }
    }
    near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let (mut used_stop, mut used_map) = (vec![false; stop.len()], vec![false; map.len()]);
    let mut out = Vec::new();
    for (_, i, k) in near {
        if !used_stop[i] && !used_map[k] {
            used_stop[i] = true;
            used_map[k] = true;
            out.push((i, k));
        }
    }
    out.sort_unstable();
    out
}

/// How far apart two poses lay the stop's landmarks: the largest displacement of any, cm.
fn apart(a: &Pose, b: &Pose, stop: &[Landmark]) -> f64 {
    stop.iter().map(|l| a.to_world(l.pos).distance(b.to_world(l.pos))).fold(0.0, f64::max)
}

/// Better first: more landmarks, then the smaller residual.
fn better(a: &Fit, b: &Fit) -> bool {
    (a.matches.len(), -a.residual_cm) > (b.matches.len(), -b.residual_cm)
}

/// Adds `c` to the distinct candidates: one that lays the landmarks where a kept one does
/// (within half the gate) replaces it if better, else is dropped.
fn keep(candidates: &mut Vec<Fit>, c: Fit, stop: &[Landmark], s: &Settings) {
    match candidates.iter().position(|k| apart(&k.pose, &c.pose, stop) <= s.gate_cm / 2.0) {
        Some(at) if better(&c, &candidates[at]) => candidates[at] = c,
        Some(_) => {}
        None => candidates.push(c),
    }
}

/// The outcome from the distinct candidates: the best, unless a rival rests on as many
/// landmarks about as closely (within the larger of twice the best's residual and a quarter of
/// the gate) yet lays them more than a gate away. `most` is the most landmarks a refused
/// candidate agreed on.
fn decide(candidates: Vec<Fit>, most: usize, stop: &[Landmark], s: &Settings) -> Outcome {
    let best = candidates.iter().fold(None, |b: Option<&Fit>, c| match b {
        Some(b) if !better(c, b) => Some(b),
        _ => Some(c),
    });
    let Some(best) = best.cloned() else {
        return Outcome::NotEnoughLandmarks { usable: most };
    };
    let close = (2.0 * best.residual_cm).max(s.gate_cm / 4.0);
    let rival = candidates
        .into_iter()
        .filter(|c| apart(&c.pose, &best.pose, stop) > s.gate_cm)
        .filter(|c| c.matches.len() >= best.matches.len() && c.residual_cm <= close)
        .reduce(|a, b| if better(&b, &a) { b } else { a });
    match rival {
        Some(rival) => Outcome::Ambiguous { best, rival },
        None => Outcome::Placed(best),
    }
}
