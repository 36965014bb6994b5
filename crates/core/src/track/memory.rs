//! The objects remembered across sweeps and the rule that updates them after each sweep.
//!
//! After each sweep:
//!
//! 1. Last sweep's `gone` objects are dropped (each is reported `gone` for one sweep).
//! 2. Every known object is predicted to each detection's time — where it was, if it is not
//!    known to move ([`Filter::predict_still`]), else by its velocity; a pair inside the gate
//!    ([`super::gate`]) costs `d² + ln det S` (the negative log-likelihood: the Mahalanobis
//!    distance plus a penalty for an uncertain prediction, so a settled object wins a
//!    detection over a newborn one equally close), and a moving prediction pays
//!    [`BACKGROUND_COST`] more for a **background** detection (one the previous sweep from the
//!    same place heard too: a clutter map). The global assignment ([`super::assign`]) takes
//!    the cheapest matching of the most pairs.
//! 3. A detection left over but inside the gate of the detection an object took this sweep
//!    (`d²` under that detection's covariance) is a second cluster of that object (an arc
//!    cut in two, a person's wide echo in pieces): it joins it instead of making a duplicate.
//!    (Not the object's own gate: a walker's is wide, and would swallow the wall behind it.)
//!    Then the newborn objects left over (seen once) are assigned again, predicted by their
//!    velocity (σ [`super::filter::START_SPEED_SIGMA`]: a second sighting a walk away), to the
//!    **echoes** left: the leftover detections that are not side lobes' ghosts, grouped when
//!    one lies in the other's gate grown by the walk between their times (a walker's echo
//!    comes in pieces heard a moment apart), each at its pieces' weighted mean; background
//!    echoes are not candidates at all. An echo taken goes whole to its newborn. The pieces
//!    rule is applied again for these. (Why: a walker seen once competes with every newborn
//!    piece of the wall behind it, which its shadow cuts anew each sweep; whole echoes, no
//!    ghosts and no background keep the wall's pieces from walking off with the walker's.)
//! 4. Each matched object takes its detections: their particle-weighted mean updates its filter
//!    and its fused position, and their particles add to its **certainty** (the paper's weight,
//!    summed over sweeps and vantage points).
//! 5. Each object not matched is looked for ([`super::evidence`]): a **miss** multiplies its
//!    certainty by [`DECAY`]; after [`MISSES_TO_GONE`] misses it is `gone`. Occlusion or a
//!    sweep that did not look changes nothing. An object seen once (`tentative`) is gone at its
//!    first miss or when the next [`TENTATIVE_SWEEPS`] sweeps do not see it (a stray echo); a
//!    moving object unseen for [`COAST_SWEEPS`] sweeps has walked away ([`TENTATIVE_SWEEPS`]
//!    if it was seen twice only). A moving object is
//!    looked for where its velocity takes it, any other where it was. An object unseen for
//!    [`TENTATIVE_SWEEPS`] sweeps whose place echoed and lies inside the gate of a cluster
//!    another object took is a duplicate of that one: gone.
//!    Two still objects within one detection's gate of each other are then merged, the
//!    younger into the older (an arc cut one way in one sweep and another way in the next).
//! 6. Each detection still left starts a new object with the next id, unless it looks like a
//!    side lobe's ghost of a heavier detection of the sweep ([`LOBE_DEG`]) or lies inside the
//!    gate of the detection an object was born from this sweep (under its covariance):
//!    then it is a piece of that one (an arc cut in two the first time it is seen).
//!
//! An object's shown position is its fused position (the particle-weighted mean of every
//! estimate that was assigned to it) while it stands still, and its filter's once it goes
//! (seen twice, at least [`MOVING_CM_S`]); it is reported **moving** once that speed is also
//! twice its σ, after [`MOVING_AFTER`] sightings.

use super::assign::assign;
use super::evidence::{echoed_at, look, Look};
use super::filter::{Cov2, Filter, START_SPEED_SIGMA};
use super::gate::{distance2, measurement_cov, GATE_CHI2};
use super::{SweepInput, TrackParams};
use crate::geometry::Point;

/// The certainty kept at each miss.
pub const DECAY: f64 = 0.5;
/// Misses after which an object is gone.
pub const MISSES_TO_GONE: u32 = 3;
/// Sweeps a tentative object may go unseen before it is dropped as a stray echo.
pub const TENTATIVE_SWEEPS: usize = 2;
/// Sweeps a moving object (or one whose velocity says it may be) may go unseen before it is
/// taken to have left.
pub const COAST_SWEEPS: usize = 4;
/// The least speed shown as moving, cm/s: people walk at 30 and more; slower drifts are a
/// long face's clusters shifting along it as something passes in front (a wall's pieces).
pub const MOVING_CM_S: f64 = 15.0;
/// Sightings before an object can be moving (two give a velocity; the third confirms it).
pub const MOVING_AFTER: u32 = 3;
/// Trail points kept per object (the latest).
pub const TRAIL_POINTS: usize = 64;
/// The cost of leaving a detection or an object unmatched: above any gated pair's cost, so the
/// assignment matches all it can.
const UNMATCHED: f64 = 1e6;
/// What a moving prediction pays, on top of its cost, to take a **background** detection: one
/// where the previous sweep from the same place heard an echo at the same range
/// ([`super::evidence::echoed_at`]) — a still thing's (a new cut of the wall behind), which a
/// walker that was elsewhere a sweep ago cannot be. The gate's size: any foreground detection
/// in a walker's gate is preferred to any background one. (A classic radar clutter map; a
/// walker seen twice in quick succession, at the sweep's turn, pays it too, on every
/// candidate alike.) A newborn's walk (pass 2) may not end on the background at all: with no
/// velocity yet, every wall piece's gate holds the walker's echo, and the walker's the wall.
pub const BACKGROUND_COST: f64 = GATE_CHI2;

/// How far off an object's bearing a side lobe hears it, degrees (the HC-SR04's lobes lie
/// 20–30° off its axis).
pub const LOBE_DEG: f64 = 35.0;
/// Side lobes hear only near objects (their sound is weak): beyond this range, cm, no
/// detection is taken for a lobe's ghost.
pub const LOBE_RANGE_CM: f64 = 120.0;
/// How many times lighter than the main arc a side lobe's arc is taken to be, at least.
pub const LOBE_WEIGHT_RATIO: usize = 2;

/// True when detection `j` looks like a side lobe's echo of another detection of the sweep:
/// at the same range (within 3 range σ and 2 cm), within [`LOBE_DEG`] of its bearing, and at
/// most a [`LOBE_WEIGHT_RATIO`]th of its weight. A side lobe hears a near object as the beam
/// passes 20–30° beside it, which draws a light ghost arc at the object's range; sweep after
/// sweep it would become an object of its own. (Two real objects at one range a few tens of
/// degrees apart, one much lighter, are taken the same way: the lighter is not remembered
/// until the heavier is gone or the ranges part.)
fn side_lobe_echo(dets: &[super::Detection], j: usize, origin: Point) -> bool {
    let rel = |p: Point| Point::new(p.x - origin.x, p.y - origin.y);
    let (r, b) = (rel(dets[j].pos).range(), rel(dets[j].pos).bearing_deg());
    if r > LOBE_RANGE_CM {
        return false;
    }
    let tol = 3.0 * (super::gate::RANGE_SIGMA_CM + super::gate::RANGE_SIGMA_FRACTION * r) + 2.0;
    dets.iter().enumerate().any(|(k, d)| {
        let q = rel(d.pos);
        let off = (q.bearing_deg() - b).rem_euclid(360.0);
        k != j
            && d.weight >= LOBE_WEIGHT_RATIO * dets[j].weight
            && (q.range() - r).abs() <= tol
            && off.min(360.0 - off) <= LOBE_DEG
    })
}

/// The particle-weighted mean position and time of detections `members`.
fn weighted(dets: &[super::Detection], members: &[usize]) -> (Point, f64) {
    let w: usize = members.iter().map(|&j| dets[j].weight.max(1)).sum();
    let (mut x, mut y, mut t) = (0.0, 0.0, 0.0);
    for &j in members {
        let k = dets[j].weight.max(1) as f64 / w.max(1) as f64;
        x += k * dets[j].pos.x;
        y += k * dets[j].pos.y;
        t += k * dets[j].t_s;
    }
    (Point::new(x, y), t)
}

/// The detections `free` (ascending) grouped into echoes: two are pieces of one echo when
/// either lies inside the other's gate (under its covariance), and the relation is closed
/// transitively. Each group ascending, the groups by their first member.
fn pieces_together(dets: &[super::Detection], r_of: &[Cov2], free: &[usize]) -> Vec<Vec<usize>> {
    let mut group: Vec<usize> = (0..free.len()).collect();
    // Pieces of a walker's echo are heard a little apart in time, and it walks in between.
    let near = |a: usize, b: usize| {
        let walk = START_SPEED_SIGMA * (dets[a].t_s - dets[b].t_s);
        let grow = Cov2 { a: walk * walk, b: 0.0, d: walk * walk };
        distance2(dets[a].pos, dets[b].pos, r_of[b].plus(grow)) <= GATE_CHI2
            || distance2(dets[b].pos, dets[a].pos, r_of[a].plus(grow)) <= GATE_CHI2
    };
    // Label propagation to the least index: a few passes over tens of detections.
    let mut changed = true;
    while changed {
        changed = false;
        for a in 0..free.len() {
            for b in (a + 1)..free.len() {
                if near(free[a], free[b]) {
                    let g = group[a].min(group[b]);
                    if group[a] != g || group[b] != g {
                        group[a] = g;
                        group[b] = g;
                        changed = true;
                    }
                }
            }
        }
    }
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut slot = vec![0; free.len()];
    for (a, &j) in free.iter().enumerate() {
        if group[a] == a {
            slot[a] = out.len();
            out.push(Vec::new());
        }
        out[slot[group[a]]].push(j);
    }
    out
}

/// Where an object stands in the memory.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectState {
    /// Seen in one sweep only so far.
    Tentative,
    /// Seen in this sweep (and before).
    Tracked,
    /// Not seen in this sweep, but not missed either (occluded, or not looked at).
    Unseen,
    /// Missed in this sweep: looked at, and nothing there; its certainty decays.
    Missing,
    /// Missed too often (or a stray echo): shown this sweep, dropped at the next.
    Gone,
}

impl ObjectState {
    /// The state's name in exports.
    pub fn name(self) -> &'static str {
        match self {
            ObjectState::Tentative => "tentative",
            ObjectState::Tracked => "tracked",
            ObjectState::Unseen => "unseen",
            ObjectState::Missing => "missing",
            ObjectState::Gone => "gone",
        }
    }
}

/// One remembered object.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackedObject {
    /// Its id: 1, 2, … in order of first sighting, never reused.
    pub id: u32,
    /// Its state after the latest sweep.
    pub state: ObjectState,
    /// The motion filter.
    pub filter: Filter,
    /// The particle-weighted mean of every estimate assigned to it, cm.
    pub fused: Point,
    /// The particles behind `fused` (every one ever assigned; not decayed).
    pub particles: usize,
    /// The certainty: particles summed over the sweeps that saw it, halved at each miss.
    pub certainty: f64,
    /// Sweeps that saw it.
    pub sightings: u32,
    /// The vantage points that saw it, ascending.
    pub vantages: Vec<u32>,
    /// The first and the latest sweep (0-based) that saw it.
    pub first_sweep: usize,
    /// The latest sweep (0-based) that saw it.
    pub last_sweep: usize,
    /// When it was first and last seen, s.
    pub first_t_s: f64,
    /// When it was last seen, s.
    pub last_t_s: f64,
    /// Misses since it was last seen.
    pub misses: u32,
    /// The cluster (id in its sweep) it took in the latest sweep, if it was seen.
    pub cluster: Option<u32>,
    /// Its shown positions at its latest sightings, oldest first.
    pub trail: Vec<Point>,
}

impl TrackedObject {
    /// True when it moves: fast enough, surely, and seen often enough to tell.
    pub fn moving(&self) -> bool {
        let v = self.filter.speed();
        self.sightings >= MOVING_AFTER && v >= MOVING_CM_S && v >= 2.0 * self.filter.speed_sigma()
    }

    /// True when the filter's velocity is worth predicting with: seen twice or more, and at
    /// least [`MOVING_CM_S`] (a looser test than [`Self::moving`]: a walker's third sighting is
    /// looked for where the first two lead).
    fn goes(&self) -> bool {
        self.sightings >= 2 && self.filter.speed() >= MOVING_CM_S
    }

    /// Its shown position: the fused one while still, the filter's once its velocity counts.
    pub fn position(&self) -> Point {
        if self.goes() {
            self.filter.pos()
        } else {
            self.fused
        }
    }

    /// Its speed, cm/s (the filter's; near zero for a still object).
    pub fn speed(&self) -> f64 {
        self.filter.speed()
    }

    /// The heading of its motion, degrees in `[0, 360)`.
    pub fn heading_deg(&self) -> f64 {
        self.filter.heading_deg()
    }
}

/// The objects, fed one sweep at a time.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectMemory {
    params: TrackParams,
    objects: Vec<TrackedObject>,
    next_id: u32,
    /// The latest sweep's vantage point and readings: the clutter map a walker's candidates
    /// are checked against (see [`BACKGROUND_COST`]).
    last_rays: Option<(Point, Vec<super::Ray>)>,
}

/// What an object may take in an assignment: a detection, or a walker's echo in pieces.
struct Candidate {
    /// Where, cm.
    pos: Point,
    /// When, s.
    t_s: f64,
    /// Its covariance.
    r: Cov2,
    /// Heard by the previous sweep from the same place (see [`BACKGROUND_COST`]).
    background: bool,
}

/// A detection's share of an object's update this sweep.
struct Taken {
    /// The detection's index.
    det: usize,
    /// The object's index.
    obj: usize,
}

impl ObjectMemory {
    /// An empty memory.
    pub fn new(params: TrackParams) -> Self {
        ObjectMemory { params, objects: Vec::new(), next_id: 1, last_rays: None }
    }

    /// The objects after the latest sweep, by id (this sweep's `gone` ones included).
    pub fn objects(&self) -> &[TrackedObject] {
        &self.objects
    }

    /// The settings.
    pub fn params(&self) -> TrackParams {
        self.params
    }

    /// The cheapest assignment of the candidates `cands` to the objects `objs`, as pairs of
    /// indices into the memory's objects and `cands`. `still` (pass 1): an object not known to
    /// move is predicted standing still; else (pass 2) every one walks, and background
    /// candidates are not for it.
    fn associate(&self, objs: &[usize], cands: &[Candidate], still: bool) -> Vec<(usize, usize)> {
        let mut costs = vec![None; objs.len() * cands.len()];
        for (a, &i) in objs.iter().enumerate() {
            let o = &self.objects[i];
            let moves = !still || o.goes();
            for (b, c) in cands.iter().enumerate() {
                let pred = if moves { o.filter.predict(c.t_s) } else { o.filter.predict_still(c.t_s) };
                let s = pred.cov.plus(c.r);
                let d2 = distance2(c.pos, pred.pos, s);
                if d2 <= GATE_CHI2 && (still || !c.background) {
                    let clutter = if moves && c.background { BACKGROUND_COST } else { 0.0 };
                    costs[a * cands.len() + b] = Some(d2 + s.det().max(1.0).ln() + clutter);
                }
            }
        }
        let pairs = assign(objs.len(), cands.len(), &costs, UNMATCHED);
        pairs.into_iter().map(|(a, b)| (objs[a], b)).collect()
    }

    /// Step 3: each detection left over but inside the gate of a detection an object took
    /// (under that detection's covariance) joins the nearest such object: a piece of its echo.
    fn join_pieces(
        dets: &[super::Detection],
        r_of: &[Cov2],
        primary: &[Option<usize>],
        obj_of_det: &mut [Option<usize>],
        taken: &mut Vec<Taken>,
    ) {
        for j in 0..dets.len() {
            if obj_of_det[j].is_some() {
                continue;
            }
            let best = primary
                .iter()
                .enumerate()
                .filter_map(|(i, p)| p.map(|p| (i, distance2(dets[j].pos, dets[p].pos, r_of[p]))))
                .filter(|&(_, d2)| d2 <= GATE_CHI2)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((i, _)) = best {
                obj_of_det[j] = Some(i);
                taken.push(Taken { det: j, obj: i });
            }
        }
    }

    /// Two still objects within one detection's gate of each other (under the covariance of a
    /// detection at the older one's place) are one object whose arc was cut differently from
    /// sweep to sweep: the younger joins the older (its particles, certainty and vantage
    /// points; the more sightings of the two, as both may have seen the same sweeps) and is gone.
    fn merge_twins(&mut self, origin: Point) {
        let beam = self.params.beam_width_deg;
        for i in 0..self.objects.len() {
            for j in (i + 1)..self.objects.len() {
                let (a, b) = (&self.objects[i], &self.objects[j]);
                if a.state == ObjectState::Gone || b.state == ObjectState::Gone || a.goes() || b.goes() {
                    continue;
                }
                let r = measurement_cov(origin, a.fused, beam);
                if distance2(b.fused, a.fused, r) > GATE_CHI2 {
                    continue;
                }
                let young = self.objects[j].clone();
                let o = &mut self.objects[i];
                let total = o.particles + young.particles;
                let (ka, kb) = (o.particles as f64 / total as f64, young.particles as f64 / total as f64);
                o.fused = Point::new(ka * o.fused.x + kb * young.fused.x, ka * o.fused.y + kb * young.fused.y);
                o.particles = total;
                o.certainty += young.certainty;
                o.sightings = o.sightings.max(young.sightings);
                for v in young.vantages {
                    if let Err(at) = o.vantages.binary_search(&v) {
                        o.vantages.insert(at, v);
                    }
                }
                o.last_sweep = o.last_sweep.max(young.last_sweep);
                if young.state == ObjectState::Tracked {
                    o.state = ObjectState::Tracked;
                    o.misses = 0;
                    o.cluster = o.cluster.or(young.cluster);
                }
                self.objects[j].state = ObjectState::Gone;
            }
        }
    }

    /// Takes one sweep (see the module docs for the rule).
    pub fn update(&mut self, sweep: &SweepInput) {
        self.objects.retain(|o| o.state != ObjectState::Gone);
        let dets = &sweep.detections;
        let beam = self.params.beam_width_deg;
        let r_of: Vec<Cov2> = dets.iter().map(|d| measurement_cov(sweep.origin, d.pos, beam)).collect();
        let (n, m) = (self.objects.len(), dets.len());
        // Pass 1: every object, where it was unless it is known to move.
        let all: Vec<usize> = (0..n).collect();
        let background = |z: Point| {
            self.last_rays.as_ref().is_some_and(|(o, rays)| *o == sweep.origin && echoed_at(rays, *o, z, beam))
        };
        let every: Vec<Candidate> = dets
            .iter()
            .zip(&r_of)
            .map(|(d, &r)| Candidate { pos: d.pos, t_s: d.t_s, r, background: background(d.pos) })
            .collect();
        let pairs = self.associate(&all, &every, true);
        let mut obj_of_det: Vec<Option<usize>> = vec![None; m];
        let mut primary = vec![None; n];
        for &(i, j) in &pairs {
            obj_of_det[j] = Some(i);
            primary[i] = Some(j);
        }
        let mut taken: Vec<Taken> = pairs.iter().map(|&(i, j)| Taken { det: j, obj: i }).collect();
        // Step 3 for pass 1: the pieces of what the known objects took are theirs, not a
        // newborn's second sighting.
        Self::join_pieces(dets, &r_of, &primary, &mut obj_of_det, &mut taken);
        // Pass 2: a newborn object left over may have walked: the rest, with the filter's
        // velocity σ (an object seen twice already moves by its velocity in pass 1). Its
        // candidates are the echoes left, each its pieces together (a walker's echo is often
        // cut in two or three), side lobes' ghosts left out: otherwise a newborn piece of the
        // wall behind takes one piece of the walker and the walker's own newborn another.
        let newborn: Vec<usize> = (0..n).filter(|&i| primary[i].is_none() && self.objects[i].sightings == 1).collect();
        let free: Vec<usize> =
            (0..m).filter(|&j| obj_of_det[j].is_none() && !side_lobe_echo(dets, j, sweep.origin)).collect();
        let echoes = pieces_together(dets, &r_of, &free);
        let cands: Vec<Candidate> = echoes
            .iter()
            .map(|e| {
                let (z, t) = weighted(dets, e);
                Candidate { pos: z, t_s: t, r: measurement_cov(sweep.origin, z, beam), background: background(z) }
            })
            .collect();
        let walked = self.associate(&newborn, &cands, false);
        for &(i, e) in &walked {
            let members = &echoes[e];
            // The heaviest piece names the cluster taken and gives the measurement's covariance.
            let head =
                members.iter().copied().fold(members[0], |a, b| if dets[b].weight > dets[a].weight { b } else { a });
            primary[i] = Some(head);
            for &j in members {
                obj_of_det[j] = Some(i);
                taken.push(Taken { det: j, obj: i });
            }
        }
        // Step 3 for pass 2.
        Self::join_pieces(dets, &r_of, &primary, &mut obj_of_det, &mut taken);
        let matched: Vec<bool> = primary.iter().map(Option::is_some).collect();
        // Step 4.
        for (i, o) in self.objects.iter_mut().enumerate() {
            let Some(first) = primary[i] else { continue };
            let mine: Vec<usize> = taken.iter().filter(|t| t.obj == i).map(|t| t.det).collect();
            let w: usize = mine.iter().map(|&j| dets[j].weight).sum();
            let wf = w.max(1) as f64;
            let (mut zx, mut zy, mut t) = (0.0, 0.0, 0.0);
            for &j in &mine {
                let k = dets[j].weight.max(1) as f64 / wf;
                zx += k * dets[j].pos.x;
                zy += k * dets[j].pos.y;
                t += k * dets[j].t_s;
            }
            let z = Point::new(zx, zy);
            o.filter.update(z, r_of[first], t);
            let total = o.particles + w;
            let (a, b) = (o.particles as f64 / total.max(1) as f64, w as f64 / total.max(1) as f64);
            o.fused = Point::new(a * o.fused.x + b * z.x, a * o.fused.y + b * z.y);
            o.particles = total;
            o.certainty += w as f64;
            o.sightings += 1;
            if let Err(at) = o.vantages.binary_search(&sweep.vantage) {
                o.vantages.insert(at, sweep.vantage);
            }
            o.last_sweep = sweep.index;
            o.last_t_s = t;
            o.misses = 0;
            o.cluster = Some(dets[first].cluster);
            o.state = ObjectState::Tracked;
            let shown = o.position();
            if o.trail.len() == TRAIL_POINTS {
                o.trail.remove(0);
            }
            o.trail.push(shown);
        }
        // Step 5.
        let took: Vec<(Point, Cov2)> = primary.iter().flatten().map(|&p| (dets[p].pos, r_of[p])).collect();
        for (i, o) in self.objects.iter_mut().enumerate() {
            if matched[i] {
                continue;
            }
            o.cluster = None;
            // Looked for where it is expected: by its velocity only if it surely moves.
            let expected = if o.moving() { o.filter.predict(sweep.t_s).pos } else { o.filter.pos() };
            let seen = look(&sweep.rays, sweep.origin, expected, beam, self.params.max_range_cm);
            let unseen_for = sweep.index.saturating_sub(o.last_sweep);
            if seen == Look::Missed {
                o.misses += 1;
                o.certainty *= DECAY;
                o.state = ObjectState::Missing;
            } else if o.state != ObjectState::Missing {
                o.state = ObjectState::Unseen;
            }
            let stray = o.sightings == 1 && (seen == Look::Missed || unseen_for >= TENTATIVE_SWEEPS);
            // A walker seen twice only may be two stray echoes paired: it coasts less.
            let coast = if o.sightings <= 2 { TENTATIVE_SWEEPS } else { COAST_SWEEPS };
            let left = o.goes() && unseen_for >= coast;
            // Echoed at its place, unseen for a while, and another object took a cluster there:
            // it is a duplicate waiting on the other's echo.
            let own = Cov2 { a: o.filter.p[0][0], b: o.filter.p[0][1], d: o.filter.p[1][1] };
            let duplicate = seen == Look::Echoed
                && unseen_for >= TENTATIVE_SWEEPS
                && took.iter().any(|&(z, r)| distance2(o.position(), z, r.plus(own)) <= GATE_CHI2);
            if o.misses >= MISSES_TO_GONE || stray || left || duplicate {
                o.state = ObjectState::Gone;
            }
        }
        self.merge_twins(sweep.origin);
        self.bear(sweep, &r_of, &obj_of_det);
        self.last_rays = Some((sweep.origin, sweep.rays.clone()));
    }

    /// Step 6: each detection no object took starts a new one, unless it is a side lobe's
    /// ghost or a piece of a detection an object was just born from.
    fn bear(&mut self, sweep: &SweepInput, r_of: &[Cov2], obj_of_det: &[Option<usize>]) {
        let dets = &sweep.detections;
        // Step 6; a leftover inside the gate of an object born this sweep is a piece of it.
        let mut born: Vec<(usize, usize)> = Vec::new();
        for (j, d) in dets.iter().enumerate() {
            if obj_of_det[j].is_some() || side_lobe_echo(dets, j, sweep.origin) {
                continue;
            }
            let twin = born.iter().find(|&&(_, k)| distance2(d.pos, dets[k].pos, r_of[k]) <= GATE_CHI2);
            if let Some(&(i, k)) = twin {
                let o = &mut self.objects[i];
                let total = o.particles + d.weight;
                let (a, b) = (o.particles as f64 / total as f64, d.weight as f64 / total as f64);
                o.fused = Point::new(a * o.fused.x + b * d.pos.x, a * o.fused.y + b * d.pos.y);
                let t = a * o.filter.t_s + b * d.t_s;
                o.filter = Filter::start(o.fused, r_of[k], t);
                o.particles = total;
                o.certainty += d.weight as f64;
                o.first_t_s = t;
                o.last_t_s = t;
                o.trail = vec![o.fused];
                continue;
            }
            born.push((self.objects.len(), j));
            let id = self.next_id;
            self.next_id += 1;
            self.objects.push(TrackedObject {
                id,
                state: ObjectState::Tentative,
                filter: Filter::start(d.pos, r_of[j], d.t_s),
                fused: d.pos,
                particles: d.weight,
                certainty: d.weight as f64,
                sightings: 1,
                vantages: vec![sweep.vantage],
                first_sweep: sweep.index,
                last_sweep: sweep.index,
                first_t_s: d.t_s,
                last_t_s: d.t_s,
                misses: 0,
                cluster: Some(d.cluster),
                trail: vec![d.pos],
            });
        }
    }
}
