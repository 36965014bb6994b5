//! Placing a stop by its walls when its points alone cannot (a corridor), held to the points'
//! standard: never on what chance could line up, never on a direction nothing checks.
//!
//! A seed is one of the stop's walls laid on one of the map's (that fixes the heading) and one of
//! the stop's points off the walls laid on one of the map's (that fixes the shift). A rigid motion
//! keeps a point's distance from a wall, so only a point as far from its wall (within the pair
//! tolerance) as its partner is from the partner's can seed: the lines' counterpart of the pair
//! search's distance check. Each seed is refined ([`fit_mixed`]: points and lines together; at
//! first a point r cm out may lie r·sin [`WALL_TURN_DEG`] beyond the gate, the seed's heading
//! being its wall's) and then believed only when it passes two tests.
//!
//! - **Every direction fixed twice.** Two points fix a motion and a third checks it; with
//!   lines, a placement must still fix its heading and both directions of its shift (each to half
//!   the gate, with a landmark's scatter of [`SCATTER_CM`]) with any one of its landmarks left
//!   out ([`determinate`]). Two parallel walls say nothing along them, so two walls and one
//!   object rest along the walls on that one object, which nothing checks (a person who stepped
//!   would move the stop with him): refused. Two walls and two objects, one wall and two objects,
//!   or two walls at an angle and one object pass. Two points at one range less than a beam
//!   apart may be one object's echoes (a person's two sides) and count as one.
//! - **More than chance.** As for points ([`super::search`]), the agreement beyond the seed's
//!   wall and point must be more than chance would line up among all the seeds tried: each of the
//!   stop's other points lands within ρ (the placement's worst match, at least 2 cm) of one of the
//!   map's m by luck with probability m·πρ²/A; each of its other walls lands within ρ of a map
//!   wall parallel to it (walls in a building are parallel or square, so the direction is no
//!   evidence) with probability (those walls)·2ρ/D, D the spread of the map along its normal
//!   plus a gate each side. The lucky ones are about Poisson with λ the sum; the expected number
//!   of such placements among the S seeds, S·P(X ≥ agreeing − 2), must be at most
//!   [`Settings::chance`].
//!
//! Two believable placements that lay the stop apart are ambiguous, as for points.
//!
//! **The heading from a firm wall.** The search's fits count each reading's error as its own
//! ([`Model::Particles`]), so a far point heard in many readings outweighs a wall's direction;
//! but a jamb's or a person's bearing is pulled round alike in every reading (a nearer thing's
//! shadow, an arc split in two), and a wall heard in [`super::line::FIRM_WALL_ECHOES`] or more gives its
//! direction to about [`FIRM_WALL_DEG`]. A placement found resting on such a wall is refitted
//! with those floors ([`Model::Landmarks`], `refit`); so is a placement by the points alone
//! with the firm walls it lays onto the map's ([`polish_with_walls`]). A heading on one wall
//! must be fixed to [`HEADING_SIGMA_DEG`], a firm wall's direction counted at its floor.

pub use super::firm::polish_with_walls;
use super::firm::{firm, refit};
use super::fit::Pair;
pub use super::line::WALL_TURN_DEG;
use super::line::{across_share, fit_mixed, turn, Line, LinePair, Model, ARM_CM, FIRM_WALL_DEG, TURN_GATE_DEG};
use super::search::{
    associate_by, decide, keep, poisson_tail, spread_area, Fit, Landmark, Outcome, Settings, SCATTER_CM,
};
use crate::geometry::{sin_cos_deg, Point};
use crate::pose::Pose;

/// A stop's or the map's landmarks for [`register_lines`]: its points, the indices of those off
/// the walls, its walls as lines.
pub type Layout<'a> = (&'a [Landmark], &'a [usize], &'a [Line]);

/// Places a stop the points alone could not (see the module docs). Points that are a wall's own
/// echoes move with the rig and are no landmarks: the layouts' indices leave them out.
pub fn register_lines(stop: Layout, map: Layout, s: &Settings) -> Outcome {
    register_lines_within(stop, map, s, &|_| true)
}

/// [`register_lines`] believing only placements `consistent` accepts (what the stops measured:
/// see [`super::free`]); a placement it rejects is no candidate, nor a rival.
pub fn register_lines_within(stop: Layout, map: Layout, s: &Settings, consistent: &dyn Fn(&Pose) -> bool) -> Outcome {
    // Every seed whose point lies as far from its wall as its partner from its partner's wall;
    // counted first, for the chance test.
    let mut seeds: Vec<(f64, usize, usize)> = Vec::new();
    for a in stop.2 {
        for b in map.2 {
            for &i in stop.1 {
                let p = stop.0[i].pos;
                let from_wall = a.off(p);
                // A point's bearing is loose ([`SIGHT_DEG`]): so is its distance from a wall
                // it is seen square to, here and (seen from about as far) on the map.
                let (sn, cs) = sin_cos_deg(a.normal_deg);
                let square = (cs * -p.y + sn * p.x).abs() * sin_cos_deg(SIGHT_DEG).0;
                let tolerance = s.pair_tolerance_cm + 2.0 * square;
                for &k in map.1 {
                    if (from_wall - b.off(map.0[k].pos)).abs() <= tolerance {
                        seeds.push((turn(b.normal_deg, a.normal_deg), i, k));
                    }
                }
            }
        }
    }
    let tried = seeds.len() as f64;
    let (mut candidates, mut rivals, mut most) = (Vec::new(), Vec::new(), 0);
    for (heading_deg, i, k) in seeds {
        let q = Pose { x: 0.0, y: 0.0, heading_deg }.to_world(stop.0[i].pos);
        let pose = Pose { x: map.0[k].pos.x - q.x, y: map.0[k].pos.y - q.y, heading_deg };
        match refine_lines(pose, stop, map, s) {
            Ok(mut c) => {
                c.chance = tried * chance(&c, stop, map, s);
                // On one wall, the heading rests on that wall's direction (good to a degree or
                // two) and the points' loose bearings: it must be fixed to the 2°.
                let turned = c.lines.len() < 2 && heading_sigma_deg(&c, stop, map) > HEADING_SIGMA_DEG;
                let fixed = determinate(&c, stop) && !turned && consistent(&c.pose);
                if c.chance <= s.chance && fixed {
                    keep(&mut candidates, c, stop.0, s);
                } else {
                    most = most.max(c.support());
                    if fixed && c.chance <= RIVAL_CHANCE {
                        keep(&mut rivals, c, stop.0, s);
                    }
                }
            }
            Err(n) => most = most.max(n),
        }
    }
    match decide(candidates, most, stop.0, s) {
        Outcome::Placed(best) => {
            // A placement elsewhere resting on as many landmarks, only a little likelier by
            // chance, is as good an explanation: a corridor turned end for end looks alike.
            let evidence = |f: &Fit| f.support() + f.lines.len();
            let apart = |f: &Fit| far_apart(&f.pose, &best.pose, stop.0, 2.0 * s.gate_cm);
            let rival = rivals.into_iter().filter(|r| apart(r) && evidence(r) >= evidence(&best)).reduce(|a, b| {
                if b.chance < a.chance {
                    b
                } else {
                    a
                }
            });
            match rival {
                Some(rival) => Outcome::Ambiguous { best, rival },
                // Refitted when a firm wall can set its heading (see [`polish_with_walls`]).
                None if best.lines.iter().any(|&(i, k)| firm(&stop.2[i], &map.2[k])) => {
                    let refitted =
                        refit(&best, (stop.0, stop.2), (map.0, map.2), Model::Landmarks(SIGHT_DEG), s.gate_cm);
                    Outcome::Placed(refitted.unwrap_or(best))
                }
                None => Outcome::Placed(best),
            }
        }
        other => other,
    }
}

/// A placement refused by the chance test alone, but no likelier by chance than this among the
/// seeds tried, still stands as a rival: one placed beside it on no more landmarks is ambiguous.
pub const RIVAL_CHANCE: f64 = 1.0;

/// True when `a` and `b` lay one of `stop`'s points more than `cm` apart.
fn far_apart(a: &Pose, b: &Pose, stop: &[Landmark], cm: f64) -> bool {
    stop.iter().any(|l| a.to_world(l.pos).distance(b.to_world(l.pos)) > cm)
}

/// How far across its line of sight the line search takes a point's estimate to be off, degrees.
/// A corridor's points are jambs and people, seen from metres off, whose arcs the beam widens
/// and nearer things shadow: from one stop to the next their bearings were off by 1–6° (their
/// ranges by at most 3 cm), against a degree for a can in a room.
pub const SIGHT_DEG: f64 = 3.0;

/// The lines placed by `pose` matched one to one to the map's within the turn gate and the gate.
fn associate_lines(pose: &Pose, lines: &[Line], map: &[Line], gate: f64) -> Vec<(usize, usize)> {
    let mut out: Vec<(usize, usize)> = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let p = l.placed(pose);
        let near = |m: &Line| (p.dist_cm - m.dist_cm).abs();
        let best = (0..map.len())
            .filter(|&k| turn(p.normal_deg, map[k].normal_deg).abs() <= TURN_GATE_DEG && near(&map[k]) <= gate)
            .filter(|&k| out.iter().all(|&(_, j)| j != k))
            .min_by(|&a, &b| near(&map[a]).total_cmp(&near(&map[b])));
        out.extend(best.map(|k| (i, k)));
    }
    out
}

/// The candidate from `pose`, matched and fitted on its points and lines until the matches settle
/// (at most four rounds); `Err` with how many points agreed when no point and line do.
fn refine_lines(mut pose: Pose, stop: Layout, map: Layout, s: &Settings) -> Result<Fit, usize> {
    let pick = |(all, idx, _): Layout| idx.iter().map(|&i| all[i]).collect::<Vec<_>>();
    let (sv, mv) = (pick(stop), pick(map));
    let mut last = (Vec::new(), Vec::new());
    for round in 0..4 {
        // A seed's heading is its wall's, good to [`WALL_TURN_DEG`]: at first a point r cm off
        // may lie r·sin(that) farther from its partner; once fitted on the points too, the gate.
        let points = if round == 0 {
            let slack = |p: Point| p.range() * sin_cos_deg(WALL_TURN_DEG).0;
            let wide = s.gate_cm + sv.iter().map(|l| slack(l.pos)).fold(0.0, f64::max);
            let far = |&(i, k): &(usize, usize)| sight(&pose, sv[i].pos, mv[k].pos);
            let m = associate_by(&pose, &sv, &mv, wide, |p, a, b| sight_at(&pose, p, a, b));
            m.into_iter().filter(|m| far(m) <= s.gate_cm + slack(sv[m.0].pos)).collect()
        } else {
            associate_by(&pose, &sv, &mv, s.gate_cm, |p, a, b| sight_at(&pose, p, a, b))
        };
        let m = (points, associate_lines(&pose, stop.2, map.2, s.gate_cm));
        if m.0.is_empty() || m.1.is_empty() {
            return Err(m.0.len());
        }
        if m == last {
            break;
        }
        let lp: Vec<LinePair> = m.1.iter().map(|&(i, k)| (stop.2[i], map.2[k])).collect();
        // The points keep their plain weights here: they are what corrects the walls'
        // directions, which their echoes give to a degree or two.
        let pp: Vec<Pair> =
            m.0.iter()
                .map(|&(i, k)| Pair { from: sv[i].pos, to: mv[k].pos, weight: sv[i].weight.min(mv[k].weight) })
                .collect();
        pose = fit_mixed(pose, &pp, &lp, Model::Particles(SIGHT_DEG)).ok_or(m.0.len())?;
        last = m;
    }
    let (pts, ls) = last;
    let far = |&(i, k): &(usize, usize)| sight(&pose, sv[i].pos, mv[k].pos);
    let line_off = |&(i, k): &(usize, usize)| (stop.2[i].placed(&pose).dist_cm - map.2[k].dist_cm).abs();
    let msac = |d: f64| 1.0 - (d / s.gate_cm).powi(2).min(1.0);
    let score = pts.iter().map(|m| msac(far(m))).sum::<f64>() + ls.iter().map(|m| msac(line_off(m))).sum::<f64>();
    let sq = pts.iter().map(|m| far(m).powi(2)).sum::<f64>() + ls.iter().map(|m| line_off(m).powi(2)).sum::<f64>();
    let residual_cm = libm::sqrt(sq / (pts.len() + ls.len()) as f64);
    let worst = pts.iter().map(far).chain(ls.iter().map(line_off)).fold(0.0, f64::max);
    let matches = pts.iter().map(|&(i, k)| (stop.1[i], map.1[k])).collect();
    // `chance` holds the worst match distance until the chance test replaces it.
    Ok(Fit { pose, residual_cm, matches, observable: sv.len(), score, chance: worst, lines: ls })
}

/// How far the stop's point `from` (rig frame) placed by `pose` lies from the map's `to`, along
/// its line of sight and across it in the along's units: the across over the square root of
/// its share ([`across_share`]; the beam leaves a far point's bearing loose, its range not).
fn sight(pose: &Pose, from: Point, to: Point) -> f64 {
    sight_at(pose, pose.to_world(from), from, to)
}

/// [`sight`] with `from` already placed at `placed`.
fn sight_at(pose: &Pose, placed: Point, from: Point, to: Point) -> f64 {
    let (ex, ey) = (placed.x - to.x, placed.y - to.y);
    let (ux, uy) = (placed.x - pose.x, placed.y - pose.y);
    let r = libm::hypot(ux, uy).max(1e-9);
    let (along, across) = ((ux * ex + uy * ey) / r, (-uy * ex + ux * ey) / r);
    libm::sqrt(along * along + across * across * across_share(from.range(), SIGHT_DEG))
}

/// The chance that one tried seed lines up `fit`'s agreement beyond its seed's wall and point
/// (see the module docs); `fit.chance` holds its worst match distance.
fn chance(fit: &Fit, stop: Layout, map: Layout, s: &Settings) -> f64 {
    let rho = fit.chance.max(2.0);
    let m: Vec<Landmark> = map.1.iter().map(|&k| map.0[k]).collect();
    // A point agrees within ρ along its line of sight and ρ over √share across it: an ellipse.
    let per_point = m.len() as f64 * std::f64::consts::PI * rho * rho / walled_area(fit, &m, map.2, s.gate_cm);
    let stretch: Vec<f64> =
        stop.1.iter().map(|&i| 1.0 / libm::sqrt(across_share(stop.0[i].pos.range(), SIGHT_DEG))).collect();
    let seed_stretch =
        fit.matches.iter().map(|&(i, _)| 1.0 / libm::sqrt(across_share(stop.0[i].pos.range(), SIGHT_DEG)));
    let mut lambda = (stretch.iter().sum::<f64>() - seed_stretch.fold(0.0, f64::max)).max(0.0) * per_point;
    // Each of the stop's walls: the map's walls parallel to it once placed, over the map's spread
    // along its normal; the seed's wall (the likeliest of those matched, to err on the side of
    // refusing: it leaves λ larger) agreed by construction.
    let per_line: Vec<f64> = stop
        .2
        .iter()
        .map(|l| {
            let p = l.placed(&fit.pose);
            let (sn, cs) = sin_cos_deg(p.normal_deg);
            let along = |q: Point| cs * q.x + sn * q.y;
            let (mut lo, mut hi, mut parallel) = (f64::INFINITY, f64::NEG_INFINITY, 0usize);
            for q in &m {
                (lo, hi) = (lo.min(along(q.pos)), hi.max(along(q.pos)));
            }
            for w in map.2 {
                let t = turn(w.normal_deg, p.normal_deg);
                let at = if t.abs() <= TURN_GATE_DEG {
                    parallel += 1;
                    w.dist_cm
                } else if t.abs() >= 180.0 - TURN_GATE_DEG {
                    -w.dist_cm
                } else {
                    continue;
                };
                (lo, hi) = (lo.min(at), hi.max(at));
            }
            let spread = (hi - lo).max(0.0) + 2.0 * s.gate_cm;
            (parallel as f64 * 2.0 * rho / spread).min(1.0)
        })
        .collect();
    let seed_line = fit.lines.iter().map(|&(i, _)| per_line[i]).fold(0.0, f64::max);
    lambda += per_line.iter().sum::<f64>() - seed_line;
    poisson_tail(lambda, fit.support() + fit.lines.len() - 2)
}

/// The area (cm²) a placed point may fall in by chance: the map's points' spread in the frame of
/// the wall the placement rests on (the first it matched), across it out to the map's walls
/// parallel to it, grown by `margin` on every side. A placed point lies between the walls its
/// stop's walls were laid on, anywhere across the corridor, however close together the map's few
/// points are; a map without walls in that frame is its points' spread ([`spread_area`]).
fn walled_area(fit: &Fit, m: &[Landmark], walls: &[Line], margin: f64) -> f64 {
    let Some(&(_, k)) = fit.lines.first() else { return spread_area(m, margin) };
    let normal = walls[k].normal_deg;
    let (sn, cs) = sin_cos_deg(normal);
    let (mut a0, mut a1, mut n0, mut n1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for l in m {
        let (along, across) = (-sn * l.pos.x + cs * l.pos.y, cs * l.pos.x + sn * l.pos.y);
        (a0, a1, n0, n1) = (a0.min(along), a1.max(along), n0.min(across), n1.max(across));
    }
    for w in walls {
        let t = turn(w.normal_deg, normal);
        let at = if t.abs() <= TURN_GATE_DEG {
            w.dist_cm
        } else if t.abs() >= 180.0 - TURN_GATE_DEG {
            -w.dist_cm
        } else {
            continue;
        };
        (n0, n1) = (n0.min(at), n1.max(at));
    }
    if !(a0.is_finite() && n0.is_finite()) {
        return spread_area(m, margin);
    }
    (a1 - a0 + 2.0 * margin).max(2.0 * margin) * (n1 - n0 + 2.0 * margin).max(2.0 * margin)
}

/// Two of a stop's points at one range (within this, cm) and less than a beam apart (see
/// [`SAME_OBJECT_DEG`]) may be one object's echoes, split: a person's two sides, a long face's ends.
const SAME_RANGE_CM: f64 = 12.0;

/// An HC-SR04's beam, degrees: a wide object, or one whose arc a dropout cuts, gives clusters up
/// to this far apart at one range, and more by the object's own width (see [`same_object_deg`]).
pub const SAME_OBJECT_DEG: f64 = 15.0;

/// The widest object a stop may hear as two clusters at one range, cm: a person's half width.
pub const WIDE_OBJECT_CM: f64 = 25.0;

/// How far apart (degrees) two clusters at `range_cm` may be and still be one object's echoes:
/// a beam and the widest object's width as seen from there (a person 120 cm off, 40 cm wide, was
/// heard as his two sides 17° apart).
pub fn same_object_deg(range_cm: f64) -> f64 {
    SAME_OBJECT_DEG + 2.0 * libm::asin((WIDE_OBJECT_CM / range_cm.max(WIDE_OBJECT_CM)).min(1.0)).to_degrees()
}

/// The most the heading of a line placement resting on one wall may be uncertain, degrees (its
/// standard error by [`heading_sigma_deg`]; two walls average their directions). Set from the
/// corridor's seeds 1–30, between what placed well and what did not, with every wall's
/// direction counted at the arm: its fourth stop, on one wall and three points (1.47°: the
/// points' bearings loose, and the person's pulled round by a jamb's shadow), came out 2.2–2.9°
/// off in 6 of 12, past the 2°, its fit letting the points outweigh the wall; the second
/// stop on one wall and three points (1.42°) or the third on one wall and four points or more
/// (1.22–1.35°) all came out within 1.7°. On a firm wall, refitted (`refit`), the fourth stop's
/// is 0.6° and it came out within 1.5° in 13 of seeds 7–30; on a short one it is refused still.
pub const HEADING_SIGMA_DEG: f64 = 1.45;

/// The standard error of `fit`'s heading, degrees: from the fit's information with each
/// landmark counted once (its readings' errors are not independent: a shadow turns every
/// reading of an arc alike), each point good to [`SCATTER_CM`] along its line of sight and at its
/// share across it ([`SIGHT_DEG`]), each line's offset to the scatter and its direction to the
/// scatter at [`ARM_CM`] (2.3°), or to [`FIRM_WALL_DEG`] for a firm wall ([`super::line::FIRM_WALL_ECHOES`]
/// on both sides of the pair); infinite when undetermined.
pub fn heading_sigma_deg(fit: &Fit, stop: Layout, map: Layout) -> f64 {
    let (s, c) = sin_cos_deg(fit.pose.heading_deg);
    let mut h = [[0.0f64; 3]; 3];
    let mut add = |r: [f64; 3], w: f64| {
        for a in 0..3 {
            for b in 0..3 {
                h[a][b] += w * r[a] * r[b];
            }
        }
    };
    for &(i, _) in &fit.matches {
        let p = stop.0[i].pos;
        let (qx, qy) = (c * p.x - s * p.y, s * p.x + c * p.y);
        let r = p.range().max(1e-9);
        let (ux, uy, k) = (qx / r, qy / r, libm::sqrt(across_share(r, SIGHT_DEG)));
        add([ux, uy, 0.0], 1.0);
        add([-uy * k, ux * k, r * k / ARM_CM], 1.0);
    }
    // A firm wall's direction against the scatter at the arm: (2.3° / 0.5°)² as many.
    let firm_count = ((SCATTER_CM / ARM_CM).to_degrees() / FIRM_WALL_DEG).powi(2);
    for &(i, k) in &fit.lines {
        let (sn, cs) = sin_cos_deg(stop.2[i].normal_deg + fit.pose.heading_deg);
        add([cs, sn, 0.0], 1.0);
        add([0.0, 0.0, 1.0], if firm(&stop.2[i], &map.2[k]) { firm_count } else { 1.0 });
    }
    let det = h[0][0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1]) - h[0][1] * (h[1][0] * h[2][2] - h[1][2] * h[2][0])
        + h[0][2] * (h[1][0] * h[2][1] - h[1][1] * h[2][0]);
    let minor = h[0][0] * h[1][1] - h[0][1] * h[1][0];
    if det.is_nan() || det <= 1e-12 {
        return f64::INFINITY;
    }
    libm::sqrt(minor / det) * (SCATTER_CM / ARM_CM).to_degrees()
}

/// True when `fit`'s pose stays fixed with any one of its landmarks (point or line) left out:
/// every direction of the shift and the heading (at [`ARM_CM`]) to half the gate or better with a
/// landmark's scatter of [`SCATTER_CM`] (the smallest eigenvalue of the information, in units of
/// one scatter, at least (scatter / 6 cm)²). Points that may be one object's echoes (at one
/// range, less than [`SAME_OBJECT_DEG`] apart) are left out together: one object that moved
/// (a person walking off, seen as his two sides) must not place a stop alone.
pub fn determinate(fit: &Fit, stop: Layout) -> bool {
    let (s, c) = sin_cos_deg(fit.pose.heading_deg);
    let mut rows: Vec<Vec<[f64; 3]>> = Vec::new();
    // Each point joins the first earlier one it may be the same object as (and its object).
    let mut object: Vec<usize> = Vec::new();
    for (n, &(i, _)) in fit.matches.iter().enumerate() {
        // Turned about the rig (the heading in cm at the arm): a shift moves a point as itself.
        let p = stop.0[i].pos;
        let (qx, qy) = (c * p.x - s * p.y, s * p.x + c * p.y);
        // Along its line of sight, and across it at its share ([`across_share`]).
        let r = p.range().max(1e-9);
        let (ux, uy, k) = (qx / r, qy / r, libm::sqrt(across_share(r, SIGHT_DEG)));
        let sight_rows = [[ux, uy, 0.0], [-uy * k, ux * k, r * k / ARM_CM]];
        let bearing = |p: Point| libm::atan2(p.y, p.x).to_degrees();
        let same = |m: &(usize, usize)| {
            let q = stop.0[m.0].pos;
            (q.range() - p.range()).abs() <= SAME_RANGE_CM
                && turn(bearing(q), bearing(p)).abs() < same_object_deg(p.range().min(q.range()))
        };
        match fit.matches[..n].iter().position(same) {
            Some(at) => {
                object.push(object[at]);
                rows[object[at]].extend(sight_rows);
            }
            None => {
                object.push(rows.len());
                rows.push(sight_rows.to_vec());
            }
        }
    }
    for &(i, _) in &fit.lines {
        let (sn, cs) = sin_cos_deg(stop.2[i].normal_deg + fit.pose.heading_deg);
        rows.push(vec![[cs, sn, 0.0], [0.0, 0.0, 1.0]]);
    }
    let floor = (SCATTER_CM / 6.0).powi(2);
    (0..rows.len()).all(|out| {
        let mut h = [[0.0f64; 3]; 3];
        for r in rows.iter().enumerate().filter(|(k, _)| *k != out).flat_map(|(_, r)| r) {
            for a in 0..3 {
                for b in 0..3 {
                    h[a][b] += r[a] * r[b];
                }
            }
        }
        // h − floor·I positive definite: its leading principal minors all positive.
        for (a, row) in h.iter_mut().enumerate() {
            row[a] -= floor;
        }
        let m2 = h[0][0] * h[1][1] - h[0][1] * h[1][0];
        let m3 = h[0][0] * (h[1][1] * h[2][2] - h[1][2] * h[2][1]) - h[0][1] * (h[1][0] * h[2][2] - h[1][2] * h[2][0])
            + h[0][2] * (h[1][0] * h[2][1] - h[1][1] * h[2][0]);
        h[0][0] > 0.0 && m2 > 0.0 && m3 > 0.0
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // The register tests' deterministic generator.
    use crate::register::tests::Lcg;

    fn lm(x: f64, y: f64) -> Landmark {
        Landmark { pos: Point::new(x, y), weight: 20.0 }
    }

    fn wall(normal_deg: f64, dist_cm: f64) -> Line {
        Line { normal_deg, dist_cm, weight: 40.0 }
    }

    /// A stop's view (rig frame) laid into the world by `pose`: the map it would build.
    fn world_of(pose: &Pose, points: &[Landmark], lines: &[Line]) -> (Vec<Landmark>, Vec<Line>) {
        let pts = points.iter().map(|l| Landmark { pos: pose.to_world(l.pos), ..*l }).collect();
        (pts, lines.iter().map(|l| l.placed(pose)).collect())
    }

    /// `register_lines` with every point off the walls.
    fn place(stop: (&[Landmark], &[Line]), map: (&[Landmark], &[Line])) -> Outcome {
        let (si, mi): (Vec<usize>, Vec<usize>) = ((0..stop.0.len()).collect(), (0..map.0.len()).collect());
        register_lines((stop.0, &si, stop.1), (map.0, &mi, map.1), &Settings::default())
    }

    fn near(p: &Pose, truth: &Pose, cm: f64, deg: f64) -> bool {
        libm::hypot(p.x - truth.x, p.y - truth.y) <= cm && turn(p.heading_deg, truth.heading_deg).abs() <= deg
    }

    /// A corridor 120 cm wide seen from its middle: the right wall, the left wall.
    fn corridor() -> Vec<Line> {
        vec![wall(0.0, 60.0), wall(180.0, 60.0)]
    }

    #[test]
    fn a_corridor_with_two_objects_is_placed_within_5_cm_and_2_degrees() {
        // Stop 1 at the origin; stop 2 carried 80 cm on and turned 3°, its landmarks noisy.
        let mut g = Lcg(7);
        let objects = [lm(15.0, 360.0), lm(-40.0, 200.0)];
        let map = (objects.to_vec(), corridor());
        let truth = Pose { x: 2.0, y: 80.0, heading_deg: 3.0 };
        for trial in 0..30 {
            let pts: Vec<Landmark> = objects
                .iter()
                .map(|l| {
                    let p = seen_from(&truth, l.pos);
                    lm(p.x + 2.0 * g.normal(), p.y + 2.0 * g.normal())
                })
                .collect();
            let lines: Vec<Line> = map
                .1
                .iter()
                .map(|w| {
                    let at = rig_line(w, &truth);
                    Line { normal_deg: at.normal_deg + g.normal(), dist_cm: at.dist_cm + g.normal(), ..at }
                })
                .collect();
            match place((&pts, &lines), (&map.0, &map.1)) {
                Outcome::Placed(f) => assert!(near(&f.pose, &truth, 5.0, 2.0), "trial {trial}: {:?}", f.pose),
                other => panic!("trial {trial}: {other:?}"),
            }
        }
    }

    /// The world point `p` in the rig frame of `pose`.
    fn seen_from(pose: &Pose, p: Point) -> Point {
        let (s, c) = sin_cos_deg(pose.heading_deg);
        let (dx, dy) = (p.x - pose.x, p.y - pose.y);
        Point::new(c * dx + s * dy, -s * dx + c * dy)
    }

    /// The wall `w` (world) as the rig at `pose` sees it.
    fn rig_line(w: &Line, pose: &Pose) -> Line {
        let (s, c) = sin_cos_deg(w.normal_deg);
        Line { normal_deg: w.normal_deg - pose.heading_deg, dist_cm: w.dist_cm - c * pose.x - s * pose.y, ..*w }
    }

    #[test]
    fn two_parallel_walls_and_one_object_are_not_enough() {
        // The along rests on the one object: if it is a person who stepped 40 cm, nothing would
        // tell, so the stop is refused whether or not it moved.
        let truth = Pose { x: 0.0, y: 80.0, heading_deg: 0.0 };
        let lines: Vec<Line> = corridor().iter().map(|w| rig_line(w, &truth)).collect();
        for stepped in [0.0, 40.0] {
            let map = [lm(15.0, 360.0 + stepped)];
            let stop = [lm(15.0, 280.0)];
            assert_eq!(place((&stop, &lines), (&map, &corridor())), Outcome::NotEnoughLandmarks { usable: 1 });
        }
        // Two parallel walls only: nothing at all along them.
        assert_eq!(place((&[], &lines), (&[], &corridor())), Outcome::NotEnoughLandmarks { usable: 0 });
    }

    #[test]
    fn one_wall_is_not_enough() {
        let truth = Pose { x: 5.0, y: 80.0, heading_deg: 2.0 };
        let map_lines = [wall(0.0, 60.0)];
        let lines = [rig_line(&map_lines[0], &truth)];
        let (mp, _) = world_of(&Pose::ORIGIN, &[lm(15.0, 360.0)], &[]);
        let stop_pts: Vec<Landmark> = mp.iter().map(|l| Landmark { pos: seen_from(&truth, l.pos), ..*l }).collect();
        // A wall and one object: four constraints for three unknowns, each one indispensable.
        assert!(matches!(place((&stop_pts, &lines), (&mp, &map_lines)), Outcome::NotEnoughLandmarks { .. }));
        assert_eq!(place((&[], &lines), (&[], &map_lines)), Outcome::NotEnoughLandmarks { usable: 0 });
    }

    #[test]
    fn like_objects_evenly_spaced_along_a_corridor_are_ambiguous() {
        // Bins every 100 cm: a stop that sees two of them may stand in front of either pair.
        let map: Vec<Landmark> = (1..=3).map(|k| lm(-30.0, 100.0 * k as f64)).collect();
        let stop = [lm(-30.0, 100.0), lm(-30.0, 200.0)];
        match place((&stop, &corridor()), (&map, &corridor())) {
            Outcome::Ambiguous { best, rival } => {
                let ys = [best.pose.y.round(), rival.pose.y.round()];
                assert!(ys.contains(&0.0) && ys.contains(&100.0), "{best:?} {rival:?}");
            }
            other => panic!("not ambiguous: {other:?}"),
        }
    }

    #[test]
    fn every_direction_must_be_fixed_twice() {
        let fit = |matches: Vec<(usize, usize)>, lines: Vec<(usize, usize)>| Fit {
            pose: Pose::ORIGIN,
            residual_cm: 0.0,
            matches,
            observable: 2,
            score: 0.0,
            chance: 0.0,
            lines,
        };
        let pts = [lm(15.0, 280.0), lm(-35.0, 170.0), lm(-35.0, 60.0), lm(40.0, 50.0)];
        let idx = [0, 1, 2, 3];
        let walls = [wall(0.0, 60.0), wall(180.0, 60.0), wall(90.0, 300.0), wall(3.0, 60.0)];
        let stop = (&pts[..], &idx[..], &walls[..]);
        // Two parallel walls and one object: the object is indispensable.
        assert!(!determinate(&fit(vec![(0, 0)], vec![(0, 0), (1, 1)]), stop));
        // Two walls and two objects; one wall and two near objects; two square walls and one
        // object.
        assert!(determinate(&fit(vec![(0, 0), (1, 1)], vec![(0, 0), (1, 1)]), stop));
        assert!(determinate(&fit(vec![(2, 2), (3, 3)], vec![(0, 0)]), stop));
        // One wall and two objects far off: without the wall, the across and the heading rest on
        // their bearings, loose to a degree (5 cm at 280 cm).
        assert!(!determinate(&fit(vec![(0, 0), (1, 1)], vec![(0, 0)]), stop));
        assert!(determinate(&fit(vec![(2, 2)], vec![(0, 0), (2, 2)]), stop));
        // But not with the object 280 cm off: without the side wall, the across rests on the
        // end wall's direction (a degree is 5 cm there).
        assert!(!determinate(&fit(vec![(0, 0)], vec![(0, 0), (2, 2)]), stop));
        // Two walls 3° apart and one object: their crossing is metres away, the along unfixed.
        assert!(!determinate(&fit(vec![(0, 0)], vec![(0, 0), (3, 3)]), stop));
        // Two walls and a person's two sides (one range, 10° apart): one object, refused.
        let sides = [lm(-8.0, 320.0), lm(50.0, 319.0)];
        assert!(!determinate(&fit(vec![(0, 0), (1, 1)], vec![(0, 0), (1, 1)]), (&sides[..], &idx[..2], &walls[..])));
    }

    #[test]
    fn a_heading_on_one_wall_must_be_fixed_to_the_target() {
        let fit = |n: usize, lines: Vec<(usize, usize)>| Fit {
            pose: Pose::ORIGIN,
            residual_cm: 0.0,
            matches: (0..n).map(|i| (i, i)).collect(),
            observable: n,
            score: 0.0,
            chance: 0.0,
            lines,
        };
        // The corridor's fourth stop: its left wall, the far jambs of the third and second
        // doorways and the person (their bearings loose, the same in every reading).
        let fourth = [lm(-66.0, 188.0), lm(13.0, 120.0), lm(64.0, 88.0)];
        let idx = [0, 1, 2, 3];
        let sigma = |walls: &[Line], n: usize, pts: &[Landmark]| {
            heading_sigma_deg(&fit(n, vec![(0, 0)]), (pts, &idx[..n], walls), (pts, &idx[..n], walls))
        };
        // A wall heard in fewer than 30 echoes may be off by a degree or two (up to 9.6° in the
        // corridor's seeds 1-30): with three far points the heading rests on their loose
        // bearings as much as on it, looser than the target allows.
        let short = [Line { weight: 20.0, ..wall(180.0, 60.0) }];
        let s = sigma(&short, 3, &fourth);
        assert!(s > HEADING_SIGMA_DEG, "{s}");
        // The third: one short wall and four points, among them a jamb 82 cm ahead, fix it.
        let third = [lm(48.0, 173.0), lm(5.0, 200.0), lm(-57.0, 82.0), lm(-74.0, 266.0)];
        let s = sigma(&[Line { weight: 20.0, ..wall(0.0, 60.0) }], 4, &third);
        assert!(s < HEADING_SIGMA_DEG, "{s}");
        // A firm wall (40 echoes: its direction good to half a degree) fixes it, with three
        // points or two, once the placement's final fit lets it (see `refit`: the fourth stop's
        // placements came out 2.2-2.9° off in 6 of seeds 7-30 while its points' bearings
        // outweighed its firm wall).
        let firm = [wall(180.0, 60.0)];
        for n in [2, 3] {
            let s = sigma(&firm, n, &fourth);
            assert!(s < 0.6, "{n} points: {s}");
        }
        // Nothing at all: undetermined.
        assert_eq!(heading_sigma_deg(&fit(0, vec![]), (&[], &[], &firm), (&[], &[], &firm)), f64::INFINITY);
    }

    #[test]
    fn a_firm_wall_sets_a_line_placement_s_heading() {
        // The corridor's fourth stop: its left wall and three points whose bearings are all
        // pulled 3° round. The search finds it by them; its final fit turns it back.
        let truth = Pose { x: 0.0, y: 240.0, heading_deg: 0.0 };
        let map_points = [lm(-66.0, 428.0), lm(13.0, 360.0), lm(64.0, 328.0), lm(-64.0, 150.0)];
        let map_lines = [wall(180.0, 60.0), wall(0.0, 60.0)];
        let turned = Pose { x: 0.0, y: 0.0, heading_deg: 3.0 };
        let points: Vec<Landmark> =
            map_points[..3].iter().map(|l| Landmark { pos: turned.to_world(seen_from(&truth, l.pos)), ..*l }).collect();
        let lines = [rig_line(&map_lines[0], &truth)];
        match place((&points, &lines), (&map_points, &map_lines)) {
            Outcome::Placed(f) => assert!(near(&f.pose, &truth, 1.0, 0.5), "{:?}", f.pose),
            other => panic!("{other:?}"),
        }
        // A short wall (20 echoes) fixes the heading no better than the points: refused.
        let short = [Line { weight: 20.0, ..lines[0] }];
        assert!(matches!(place((&points, &short), (&map_points, &map_lines)), Outcome::NotEnoughLandmarks { .. }));
    }

    #[test]
    fn a_firm_wall_sets_a_points_placement_s_heading() {
        // Three points whose bearings are all pulled 3° round (shadowed alike in every reading)
        // place a stop 3° turned; its firm wall, laid onto the map's, turns it back within the
        // target.
        let truth = Pose { x: 0.0, y: 240.0, heading_deg: 0.0 };
        let map_points = [lm(-66.0, 428.0), lm(13.0, 360.0), lm(64.0, 328.0)];
        let map_lines = [wall(180.0, 60.0)];
        let points: Vec<Landmark> = map_points
            .iter()
            .map(|l| {
                let p = seen_from(&truth, l.pos);
                Landmark { pos: Pose { x: 0.0, y: 0.0, heading_deg: 3.0 }.to_world(p), ..*l }
            })
            .collect();
        let lines = [rig_line(&map_lines[0], &truth)];
        let pairs: Vec<Pair> =
            points.iter().zip(&map_points).map(|(a, b)| Pair { from: a.pos, to: b.pos, weight: 20.0 }).collect();
        let by_points = crate::register::fit::fit(&pairs).expect("fits");
        assert!(turn(by_points.heading_deg, -3.0).abs() < 0.5, "{by_points:?}");
        let fit = Fit {
            pose: by_points,
            residual_cm: 0.0,
            matches: vec![(0, 0), (1, 1), (2, 2)],
            observable: 3,
            score: 3.0,
            chance: 0.0,
            lines: Vec::new(),
        };
        let s = Settings::default();
        // Each point's bearing counts as off by a degree whatever its particles, the wall's
        // direction by half a degree and its echoes: about even, the heading is halved.
        let polished = polish_with_walls(fit.clone(), (&points, &lines), (&map_points, &map_lines), &s);
        assert!(turn(polished.pose.heading_deg, truth.heading_deg).abs() < 1.7, "{:?}", polished.pose);
        assert_eq!(polished.lines, vec![(0, 0)]);
        // A short wall (20 echoes) is no firmer than the points: the placement stands.
        let short = [Line { weight: 20.0, ..lines[0] }];
        assert_eq!(polish_with_walls(fit.clone(), (&points, &short), (&map_points, &map_lines), &s), fit);
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// A room's walls and objects, seen from anywhere and moved by any rigid motion, are
            /// recovered to 1e-6 without noise (or, for a layout that happens to fit two ways,
            /// reported ambiguous with the truth one of the two); never placed wrongly.
            #[test]
            fn walls_and_objects_moved_by_any_rigid_motion_are_recovered(
                right in 40.0f64..200.0, left in 40.0f64..200.0, ahead in 150.0f64..400.0,
                pts in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0), 2..5),
                x in -500.0f64..500.0, y in -500.0f64..500.0, heading in -180.0f64..180.0,
                walls in 2usize..4,
            ) {
                // The rig-frame scene: walls to the right, to the left and ahead (the first
                // `walls`), objects inside, at least 20 cm from every wall, 30 cm apart and no
                // two like one object's echoes.
                let lines = [wall(0.0, right), wall(180.0, left), wall(90.0, ahead)];
                let lines = &lines[..walls];
                let stop: Vec<Landmark> = pts
                    .iter()
                    .map(|&(u, v)| lm(-left + 20.0 + u * (left + right - 40.0), 20.0 + v * (ahead - 40.0)))
                    .collect();
                let bearing = |p: Point| libm::atan2(p.y, p.x).to_degrees();
                // Each within 60° of straight ahead: a point's bearing is loose (`SIGHT_DEG`), so
                // one seen abeam says little along the walls, and a stop resting along them on
                // its bearing is refused, rightly.
                prop_assume!(stop.iter().all(|l| (30.0..=150.0).contains(&bearing(l.pos))));
                for (i, a) in stop.iter().enumerate() {
                    for b in &stop[i + 1..] {
                        prop_assume!(a.pos.distance(b.pos) >= 30.0);
                        // Not one object's two echoes (see `determinate`).
                        let one = (a.pos.range() - b.pos.range()).abs() <= SAME_RANGE_CM
                            && turn(bearing(a.pos), bearing(b.pos)).abs()
                                < same_object_deg(a.pos.range().min(b.pos.range()));
                        prop_assume!(!one);
                    }
                }
                let truth = Pose { x, y, heading_deg: heading };
                let (mp, ml) = world_of(&truth, &stop, lines);
                match place((&stop, lines), (&mp, &ml)) {
                    Outcome::Placed(f) => prop_assert!(near(&f.pose, &truth, 1e-6, 1e-6), "{:?}", f.pose),
                    Outcome::Ambiguous { best, rival } => {
                        prop_assert!(near(&best.pose, &truth, 1e-6, 1e-6) || near(&rival.pose, &truth, 1e-6, 1e-6))
                    }
                    other => prop_assert!(false, "refused: {other:?}"),
                }
            }
        }
    }
}
