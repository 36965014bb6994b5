//! Which of a stop's landmarks are which of the map's: a search over pairs of landmarks, then a
//! weighted least-squares fit on every landmark that agrees, then a check.
//!
//! Why pairs: a rigid motion keeps distances, so two of the stop's landmarks d cm apart can
//! only be two of the map's about d cm apart. Each such match (both ways round) fixes one
//! candidate motion; the candidate is scored by how many of the stop's landmarks it lays within
//! the gate of a map landmark (one to one), refined by the fit on those, and re-scored. This is
//! RANSAC with every seed tried instead of random ones: the stop's heaviest landmarks seed it
//! (the most certain objects, and a bounded number of pairs), so the result is the same on
//! every run and in the page and the CLI.
//!
//! The check: landmarks agree by chance too, and a sonar's landmarks include liars (a wall
//! echoes from the foot of the perpendicular from the rig, which moves with the rig). So a
//! placement is believed only when its agreement is more than chance would line up among all
//! the seeds tried ([`Fit::chance`]: a Poisson count of lucky landmarks, from how close its
//! matches are and how densely the map is filled). Two believable placements that lay the
//! landmarks in clearly different places are a symmetric layout: the search says "ambiguous"
//! and gives both, rather than choose.

use super::fit::{fit, residual, Pair};
pub use super::fit::{ACROSS_DEG, SCATTER_CM};
use super::view::View;
use crate::geometry::{sin_cos_deg, Point};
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
    /// The most placements expected by chance for one to be believed (see [`Fit::chance`]).
    pub chance: f64,
}

impl Default for Settings {
    /// Tolerances for an HC-SR04's estimates: ranges good to ~1–2 cm, an object's estimate
    /// within ~3 cm from one stop, so 12 cm gates a match and 8 cm a distance.
    fn default() -> Self {
        Settings { gate_cm: 12.0, pair_tolerance_cm: 8.0, min_separation_cm: 20.0, seeds: 10, chance: 0.05 }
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
    /// How many of the stop's landmarks it puts where a stop on the map could have seen them.
    pub observable: usize,
    /// Its score: each match counts 1 − (d / gate)², d its distance (a close match nearly 1,
    /// one at the gate 0), so a tight fit on four beats a loose one on five.
    pub score: f64,
    /// How many placements resting on as many landmarks as closely the search would expect to
    /// find by chance among all it tried (see the module docs); a placement is believed only below
    /// [`Settings::chance`].
    pub chance: f64,
    /// The lines it rests on (see [`super::register_lines`]): (the stop's index, the map's index).
    pub lines: Vec<(usize, usize)>,
}

impl Fit {
    /// How many landmarks it rests on.
    pub fn support(&self) -> usize {
        self.matches.len()
    }

    /// The share of the stop's landmarks the map could have shown (see [`View`]) that agree.
    pub fn agreement(&self) -> f64 {
        self.matches.len() as f64 / self.observable.max(1) as f64
    }
}

/// What the search found for one stop.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// One placement, clearly better than any other.
    Placed(Fit),
    /// Too few landmarks to rest on: fewer than [`MIN_LANDMARKS`], or so few that chance could
    /// line them up ([`Fit::chance`]); `usable` is the most any placement rested on.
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

/// Places `stop` (landmarks in the stop's rig frame) on `map` (landmarks in the world), which the
/// stops seen through `views` built (empty: every landmark could have been seen).
pub fn register(stop: &[Landmark], map: &[Landmark], views: &[View], s: &Settings) -> Outcome {
    register_within(stop, map, views, s, &|_| true)
}

/// [`register`] believing only placements `consistent` accepts (what the stops measured: see
/// [`super::free`]); a placement it rejects is no candidate, nor a rival.
pub fn register_within(
    stop: &[Landmark],
    map: &[Landmark],
    views: &[View],
    s: &Settings,
    consistent: &dyn Fn(&Pose) -> bool,
) -> Outcome {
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
    // Pushed in index order: ties by index keep it (as a stable sort would).
    sort_by_distance(&mut map_pairs);
    // The seeds: the heaviest landmarks (ties by index, so the order never depends on sorting).
    let mut heaviest: Vec<(f64, usize, usize)> = stop.iter().enumerate().map(|(i, l)| (-l.weight, i, 0)).collect();
    sort_by_distance(&mut heaviest);
    let mut order: Vec<usize> = heaviest.into_iter().map(|(_, i, _)| i).collect();
    order.truncate(s.seeds.max(2));

    // Every seed: two of the stop's landmarks and two of the map's about as far apart, both
    // ways round; counted first, for the chance test.
    let mut seeds: Vec<[usize; 4]> = Vec::new();
    for (n, &i) in order.iter().enumerate() {
        for &j in &order[n + 1..] {
            let d = stop[i].pos.distance(stop[j].pos);
            if d < s.min_separation_cm {
                continue;
            }
            let from = map_pairs.partition_point(|m| m.0 < d - s.pair_tolerance_cm);
            for &(_, k, l) in map_pairs[from..].iter().take_while(|m| m.0 <= d + s.pair_tolerance_cm) {
                seeds.extend([[i, j, k, l], [i, j, l, k]]);
            }
        }
    }
    // Only placements more than chance would line up among all those tried are kept.
    let (tried, area) = (seeds.len(), spread_area(map, s.gate_cm));
    let mut candidates: Vec<Fit> = Vec::new();
    let mut most = 0;
    for [i, j, k, l] in seeds {
        let seed = [
            Pair { from: stop[i].pos, to: map[k].pos, weight: 1.0 },
            Pair { from: stop[j].pos, to: map[l].pos, weight: 1.0 },
        ];
        match fit(&seed).map(|pose| refine(pose, stop, map, views, s)) {
            Some(Ok(mut c)) => {
                c.chance = tried as f64 * chance(&c, stop, map, area);
                if c.chance <= s.chance && consistent(&c.pose) {
                    keep(&mut candidates, c, stop, s);
                } else {
                    most = most.max(c.support());
                }
            }
            Some(Err(agreed)) => most = most.max(agreed),
            None => {}
        }
    }
    match decide(candidates, most, stop, s) {
        Outcome::Placed(best) => Outcome::Placed(polish(best, stop, map)),
        other => other,
    }
}

/// The placement refitted on its matches with each point's range and bearing weighed apart
/// ([`super::line::fit_mixed`] on points alone): a landmark's range is good to a centimetre or
/// two at any distance, its bearing only to a degree or so, which the search's round weights
/// (the lesser of the two, see [`pairs`]) spend on the range too.
fn polish(best: Fit, stop: &[Landmark], map: &[Landmark]) -> Fit {
    let plain: Vec<Pair> = best
        .matches
        .iter()
        .map(|&(i, k)| Pair { from: stop[i].pos, to: map[k].pos, weight: stop[i].weight.min(map[k].weight) })
        .collect();
    match super::line::fit_mixed(best.pose, &plain, &[], super::line::Model::Particles(ACROSS_DEG)) {
        Some(pose) => Fit { residual_cm: residual(&pose, &pairs(&best.matches, stop, map)), pose, ..best },
        None => best,
    }
}

/// The area (cm²) the map's landmarks spread over: their bounding box grown by `margin` on
/// every side.
pub(super) fn spread_area(map: &[Landmark], margin: f64) -> f64 {
    let (mut x0, mut y0, mut x1, mut y1) = (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    for l in map {
        (x0, y0, x1, y1) = (x0.min(l.pos.x), y0.min(l.pos.y), x1.max(l.pos.x), y1.max(l.pos.y));
    }
    (x1 - x0 + 2.0 * margin).max(2.0 * margin) * (y1 - y0 + 2.0 * margin).max(2.0 * margin)
}

/// The chance that one tried seed lines up `fit`'s agreement: beyond the seed's two, each of
/// the stop's other landmarks lands within the placement's worst match distance ρ (at least
/// 2 cm: the estimates' own scatter) of one of the map's by luck with probability
/// m·πρ²/area, so the count of lucky ones is about Poisson with mean λ = (n − 2)·m·πρ²/area;
/// the chance is P(X ≥ support − 2).
fn chance(fit: &Fit, stop: &[Landmark], map: &[Landmark], area: f64) -> f64 {
    let worst =
        fit.matches.iter().map(|&(i, k)| fit.pose.to_world(stop[i].pos).distance(map[k].pos)).fold(2.0, f64::max);
    let lambda = (fit.observable.saturating_sub(2) * map.len()) as f64 * std::f64::consts::PI * worst * worst / area;
    poisson_tail(lambda, fit.support().saturating_sub(2))
}

/// P(X ≥ j) for X Poisson with mean `lambda`, summed from j up (no cancellation for small λ).
pub(super) fn poisson_tail(lambda: f64, j: usize) -> f64 {
    if j == 0 {
        return 1.0;
    }
    let mut term = libm::exp(-lambda);
    for i in 1..=j {
        term *= lambda / i as f64;
    }
    let mut sum = 0.0;
    for i in j..j + 60 {
        sum += term;
        term *= lambda / (i + 1) as f64;
    }
    sum.min(1.0)
}

/// The candidate from `pose`: matched, fitted on its matches and matched again until the matches
/// settle (at most four rounds); `Err` with how many agreed when fewer than [`MIN_LANDMARKS`].
fn refine(mut pose: Pose, stop: &[Landmark], map: &[Landmark], views: &[View], s: &Settings) -> Result<Fit, usize> {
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
    // A wrong partner within the gate pulls the fit: drop matches far beyond the rest (three
    // times their median distance, and at least 4 cm: the estimates' own scatter) and fit again.
    let far = |pose: &Pose, &(i, k): &(usize, usize)| pose.to_world(stop[i].pos).distance(map[k].pos);
    let mut d: Vec<(f64, usize, usize)> = matches.iter().map(|m| (far(&pose, m), 0, 0)).collect();
    sort_by_distance(&mut d);
    let limit = (3.0 * d.get(d.len() / 2).map_or(0.0, |m| m.0)).max(TRIM_FLOOR_CM);
    let kept: Vec<(usize, usize)> = matches.iter().copied().filter(|m| far(&pose, m) <= limit).collect();
    if kept.len() < matches.len() && kept.len() >= MIN_LANDMARKS {
        if let Some(p) = fit(&pairs(&kept, stop, map)) {
            (pose, matches) = (p, kept);
        }
    }
    if matches.len() < MIN_LANDMARKS {
        return Err(matches.len());
    }
    let residual_cm = residual(&pose, &pairs(&matches, stop, map));
    // The truncated quadratic (MSAC): each match counts less the farther it lies.
    let score = matches.iter().map(|m| 1.0 - (far(&pose, m) / s.gate_cm).powi(2).min(1.0)).sum();
    let seen = |l: &Landmark| views.is_empty() || views.iter().any(|v| v.sees(pose.to_world(l.pos)));
    let observable = stop.iter().filter(|l| seen(l)).count().max(matches.len());
    Ok(Fit { pose, residual_cm, matches, score, observable, chance: 0.0, lines: Vec::new() })
}

/// The least distance a match is trimmed at, cm.
const TRIM_FLOOR_CM: f64 = 4.0;

/// The fit's pairs for `matches`, each weighted by the lesser certainty of its two landmarks over
/// the stop's landmark's variance, 1 + (r·sin [`ACROSS_DEG`] / [`SCATTER_CM`])² at its range r
/// (in units of the scatter's): a far landmark says less about where the rig stood.
pub(super) fn pairs(matches: &[(usize, usize)], stop: &[Landmark], map: &[Landmark]) -> Vec<Pair> {
    let per_cm = sin_cos_deg(ACROSS_DEG).0 / SCATTER_CM;
    matches
        .iter()
        .map(|&(i, k)| {
            let across = stop[i].pos.range() * per_cm;
            Pair {
                from: stop[i].pos,
                to: map[k].pos,
                weight: stop[i].weight.min(map[k].weight) / (1.0 + across * across),
            }
        })
        .collect()
}

/// One to one, nearest first: each of the stop's landmarks placed by `pose` and the map landmark
/// within `gate` of it, the closest pairs taken first; sorted by the stop's index.
pub(super) fn associate(pose: &Pose, stop: &[Landmark], map: &[Landmark], gate: f64) -> Vec<(usize, usize)> {
    associate_by(pose, stop, map, gate, |p, _, b| p.distance(b))
}

/// [`associate`] with the distance `far(placed, the stop's point in its rig frame, the map's)`.
pub(super) fn associate_by(
    pose: &Pose,
    stop: &[Landmark],
    map: &[Landmark],
    gate: f64,
    far: impl Fn(Point, Point, Point) -> f64,
) -> Vec<(usize, usize)> {
    let mut near: Vec<(f64, usize, usize)> = Vec::new();
    let placer = pose.placer();
    for (i, a) in stop.iter().enumerate() {
        let p = placer.place(a.pos);
        for (k, b) in map.iter().enumerate() {
            let d = far(p, a.pos, b.pos);
            if d <= gate {
                near.push((d, i, k));
            }
        }
    }
    sort_by_distance(&mut near);
    // Each of the stop's landmarks' partner, if any: read out in the stop's order, no sort.
    let (mut partner, mut used_map) = (vec![None; stop.len()], vec![false; map.len()]);
    for (_, i, k) in near {
        if partner[i].is_none() && !used_map[k] {
            partner[i] = Some(k);
            used_map[k] = true;
        }
    }
    partner.into_iter().enumerate().filter_map(|(i, k)| Some((i, k?))).collect()
}

/// Sorts `(distance, i, k)` by distance, then by the indices: a total order, so any sort gives
/// what a stable one would on a list in index order. Every sort here is this one (the seeds by
/// weight too, as its negative), and it is a heap sort written out: the library's sorts cost
/// the page about 3 kB each (measured with twiggy), this one a few hundred bytes, in
/// O(n log n) still (the map's pairs grow with the square of its landmarks).
fn sort_by_distance(v: &mut [(f64, usize, usize)]) {
    let less = |a: &(f64, usize, usize), b: &(f64, usize, usize)| {
        a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)).is_lt()
    };
    // Moves v[root] down the max-heap held in v[..end].
    let sift = |v: &mut [(f64, usize, usize)], mut root: usize, end: usize| loop {
        let mut child = 2 * root + 1;
        if child >= end {
            break;
        }
        if child + 1 < end && less(&v[child], &v[child + 1]) {
            child += 1;
        }
        if !less(&v[root], &v[child]) {
            break;
        }
        v.swap(root, child);
        root = child;
    };
    for root in (0..v.len() / 2).rev() {
        sift(v, root, v.len());
    }
    for end in (1..v.len()).rev() {
        v.swap(0, end);
        sift(v, 0, end);
    }
}

/// How far apart two poses lay the stop's landmarks: the largest displacement of any, cm.
fn apart(a: &Pose, b: &Pose, stop: &[Landmark]) -> f64 {
    let (a, b) = (a.placer(), b.placer());
    stop.iter().map(|l| a.place(l.pos).distance(b.place(l.pos))).fold(0.0, f64::max)
}

/// Better first: the higher score, then the smaller residual.
fn better(a: &Fit, b: &Fit) -> bool {
    (a.score, -a.residual_cm) > (b.score, -b.residual_cm)
}

/// Adds `c` to the distinct candidates: one that lays the landmarks where a kept one does
/// (within half the gate) replaces it if better, else is dropped.
pub(super) fn keep(candidates: &mut Vec<Fit>, c: Fit, stop: &[Landmark], s: &Settings) {
    match candidates.iter().position(|k| apart(&k.pose, &c.pose, stop) <= s.gate_cm / 2.0) {
        Some(at) if better(&c, &candidates[at]) => candidates[at] = c,
        Some(_) => {}
        None => candidates.push(c),
    }
}

/// The outcome from the distinct believable candidates: the best, unless another, with at least
/// two thirds of its agreement ([`Fit::agreement`]: against what the map could have shown, see
/// [`View`]), lays them more than two gates away (nearer, it is the same placement with a wrong
/// partner or two). A rival agreeing on far less is a symmetric part of a larger layout that
/// the best explains whole.
/// `most` is the most landmarks a refused candidate agreed on.
pub(super) fn decide(candidates: Vec<Fit>, most: usize, stop: &[Landmark], s: &Settings) -> Outcome {
    let best = candidates.iter().fold(None, |b: Option<&Fit>, c| match b {
        Some(b) if !better(c, b) => Some(b),
        _ => Some(c),
    });
    let Some(best) = best.cloned() else {
        return Outcome::NotEnoughLandmarks { usable: most };
    };
    let rival = candidates
        .into_iter()
        .filter(|c| apart(&c.pose, &best.pose, stop) > 2.0 * s.gate_cm && 3.0 * c.agreement() >= 2.0 * best.agreement())
        .reduce(|a, b| if better(&b, &a) { b } else { a });
    match rival {
        Some(rival) => Outcome::Ambiguous { best, rival },
        None => Outcome::Placed(best),
    }
}

#[cfg(test)]
mod tests {
    use super::sort_by_distance;

    #[test]
    fn the_heap_sort_sorts_as_a_stable_sort_by_distance_does() {
        let mut seed = 7u64;
        for n in [0, 1, 2, 3, 10, 57, 300] {
            let v: Vec<(f64, usize, usize)> = (0..n)
                .map(|i| {
                    seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
                    // Few distinct distances: many ties, broken by index.
                    (((seed >> 33) % 7) as f64 - 3.0, i, i % 3)
                })
                .collect();
            let mut ours = v.clone();
            sort_by_distance(&mut ours);
            let mut stable = v;
            stable.sort_by(|a, b| a.0.total_cmp(&b.0));
            assert_eq!(ours, stable, "{n}");
        }
    }
}
