//! A log's stops placed one after another: each stop's landmarks from its own sweeps, laid onto
//! the map the earlier stops built.
//!
//! A stop is a run of sweeps taken without moving the rig: from `#stop` records (each starts a
//! new stop with the next sweep) or from sweep ranges the user gives (`--stops 1-2,3-4`). The
//! first stop is the world frame: its pose is the log's first `#pose` record, or the origin.
//! Each later stop is clustered alone in its own rig frame (linkage when it holds several
//! sweeps, so one object is one landmark), its shown clusters are its landmarks, and
//! [`super::register`] places them on the map (its firm walls then set its heading:
//! [`polish_with_walls`]), or, failing that, [`super::register_lines`] with its walls, either
//! believing only what explains what the stops heard ([`explains`]); a placed stop's
//! landmarks then join the map (matched ones averaged by weight, the rest added), so the map
//! grows with every stop. A stop that cannot be placed is reported and left out of the map: its
//! pose stays what the log says.

use super::free::FreeSpace;
use super::line::{turn, Line, TURN_GATE_DEG};
use super::line_search::{polish_with_walls, register_lines_within};
use super::search::{register_within, Fit, Landmark, Outcome, Settings};
use super::view::View;
use crate::analysis::{Analysis, AnalysisError, Scope};
use crate::cluster::{Method, Params};
use crate::geometry::Point;
use crate::log::Log;
use crate::pose::{Pose, PoseSpan};

/// A stop: sweeps `first..=last`, 1-based as shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Stop {
    /// First sweep, 1-based.
    pub first: usize,
    /// Last sweep, 1-based, inclusive.
    pub last: usize,
}

impl Stop {
    /// Parses `1-2,3-4,5` (the CLI's `--stops`): ranges or single sweeps, in order, none
    /// overlapping an earlier one.
    pub fn parse_list(s: &str) -> Result<Vec<Stop>, String> {
        let mut out: Vec<Stop> = Vec::new();
        for part in s.split(',') {
            let part = part.trim();
            let (a, b) = part.split_once('-').unwrap_or((part, part));
            let stop = match (a.trim().parse::<usize>(), b.trim().parse::<usize>()) {
                (Ok(first), Ok(last)) if first >= 1 && last >= first => Stop { first, last },
                _ => return Err(format!("'{part}' is not a sweep range like 3-4 (sweeps count from 1)")),
            };
            if let Some(o) = out.iter().find(|o| stop.first <= o.last && o.first <= stop.last) {
                return Err(format!("stop {}-{} overlaps stop {}-{}", stop.first, stop.last, o.first, o.last));
            }
            out.push(stop);
        }
        Ok(out)
    }

    /// The stops marked in `log` by `#stop` records: each mark starts a stop at the first sweep
    /// that begins at or after it; the sweeps before the first mark are the first stop. Empty
    /// when the log has no marks (or no sweeps). `sweep_starts` is each sweep's first reading.
    pub fn from_marks(marks: &[usize], sweep_starts: &[usize]) -> Vec<Stop> {
        if marks.is_empty() || sweep_starts.is_empty() {
            return Vec::new();
        }
        let mut firsts: Vec<usize> = vec![0];
        for &m in marks {
            let s = sweep_starts.partition_point(|&start| start < m);
            if s < sweep_starts.len() && firsts.last() != Some(&s) {
                firsts.push(s);
            }
        }
        let ends = firsts.iter().skip(1).copied().chain([sweep_starts.len()]);
        firsts.iter().zip(ends).map(|(&a, b)| Stop { first: a + 1, last: b }).collect()
    }
}

/// What became of one stop.
#[derive(Clone, Debug, PartialEq)]
pub enum StopOutcome {
    /// The first stop: the world frame, at this pose.
    World(Pose),
    /// A later stop, laid onto the map: placed, or why not.
    Registered(Outcome),
}

/// One stop's estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct StopEstimate {
    /// Its sweeps.
    pub stop: Stop,
    /// Its landmarks (in its rig frame).
    pub landmarks: Vec<Landmark>,
    /// Its walls seen obliquely, as lines (in its rig frame; see [`super::line`]).
    pub lines: Vec<Line>,
    /// The indices of its landmarks that are no wall's echoes (see [`landmarks`]).
    pub off_walls: Vec<usize>,
    /// Where it was placed, or why not.
    pub outcome: StopOutcome,
}

impl StopEstimate {
    /// The stop's pose, when it has one (the world stop's or a placement's).
    pub fn pose(&self) -> Option<Pose> {
        match &self.outcome {
            StopOutcome::World(p) => Some(*p),
            StopOutcome::Registered(Outcome::Placed(f)) => Some(f.pose),
            _ => None,
        }
    }

    /// The word for its outcome: `world`, `placed`, `not enough landmarks` or `ambiguous`.
    pub fn status(&self) -> &'static str {
        match self.outcome {
            StopOutcome::World(_) => "world",
            StopOutcome::Registered(Outcome::Placed(_)) => "placed",
            StopOutcome::Registered(Outcome::NotEnoughLandmarks { .. }) => "not enough landmarks",
            StopOutcome::Registered(Outcome::Ambiguous { .. }) => "ambiguous",
        }
    }
}

/// One stop in the JSON export's `vantage_points`, when the poses were estimated.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct StopJson {
    /// 1-based, in stop order.
    pub stop: usize,
    /// Its first and last sweep, 1-based.
    pub sweeps: [usize; 2],
    /// `world`, `placed`, `not enough landmarks` or `ambiguous`.
    pub status: &'static str,
    /// Its pose, when it has one.
    pub pose: Option<Pose>,
    /// The placement's residual, cm (the weighted RMS distance of its landmarks from the map's).
    pub residual_cm: Option<f64>,
    /// Its landmarks: the shown clusters of its own sweeps.
    pub landmarks: usize,
    /// The landmarks a placement rests on, placed in the world (cm), with their weights.
    pub rests_on: Vec<[f64; 3]>,
    /// For an ambiguous stop: the two placements that fit as well (neither is used).
    pub candidates: Vec<Pose>,
}

impl StopEstimate {
    /// The stop as the JSON export lists it; `index` is its 0-based place in stop order.
    pub fn to_json(&self, index: usize) -> StopJson {
        let placed = |f: &Fit| -> Vec<[f64; 3]> {
            let placed = f.matches.iter().map(|&(i, _)| (f.pose.to_world(self.landmarks[i].pos), self.landmarks[i]));
            placed.map(|(p, l)| [p.x, p.y, l.weight]).collect()
        };
        let (residual_cm, rests_on, candidates) = match &self.outcome {
            StopOutcome::Registered(Outcome::Placed(f)) => (Some(f.residual_cm), placed(f), Vec::new()),
            StopOutcome::Registered(Outcome::Ambiguous { best, rival }) => {
                (None, Vec::new(), vec![best.pose, rival.pose])
            }
            StopOutcome::World(_) | StopOutcome::Registered(Outcome::NotEnoughLandmarks { .. }) => {
                (None, Vec::new(), Vec::new())
            }
        };
        StopJson {
            stop: index + 1,
            sweeps: [self.stop.first, self.stop.last],
            status: self.status(),
            pose: self.pose(),
            residual_cm,
            landmarks: self.landmarks.len(),
            rests_on,
            candidates,
        }
    }
}

/// The fewest particles a sweep must give a cluster for it to be a landmark: fewer is a stray
/// echo or an object barely heard, whose estimate wanders (a small object in the beam gives one
/// a degree across 15° or more).
pub const LANDMARK_PARTICLES_PER_SWEEP: f64 = 4.0;

/// A cluster reaching within this of either end of the stop's sweep (degrees) is cut by it: no
/// landmark. Its arc is cut short, so its estimate is pulled inwards, and there the side walls
/// echo square on (a wall's echo moves with the rig).
pub const CUT_DEG: f64 = 2.0;

/// A stop's landmarks: its sweeps clustered together in its own rig frame with `params` (by
/// linkage when it holds more than one sweep), one per shown cluster that is neither faint
/// ([`LANDMARK_PARTICLES_PER_SWEEP`]) nor cut by the sweep's ends ([`CUT_DEG`]), at its estimate;
/// and its lines: the walls behind its clusters that are not faint, cut or not (a cut shortens a
/// wall, it does not move it), pieces of one wall joined.
pub fn landmarks(log: &Log, stop: Stop, params: Params) -> Result<Landmarks, AnalysisError> {
    let half_beam = params.beam_width_deg() / 2.0;
    let params = if stop.first == stop.last {
        params
    } else {
        // Linkage has no bridge (it joins across any gap already).
        let linkage = params.with_method(Method::Linkage);
        linkage.with_bridge(0).unwrap_or(linkage)
    };
    let scope = Scope::Range { first: stop.first, last: stop.last };
    let here = vec![PoseSpan { first: stop.first, last: stop.last, pose: Pose::ORIGIN }];
    let a = Analysis::with_poses(log, scope, params, here)?;
    let sweeps = (stop.last - stop.first + 1) as f64;
    let (mut out, mut lines, mut spans) = (Vec::new(), Vec::new(), Vec::new());
    let heard = a.groups().iter().flat_map(|g| g.particles.iter().map(|p| p.pos()));
    let free = FreeSpace::new(Pose::ORIGIN, heard);
    let mut view = View { pose: Pose::ORIGIN, from_deg: 0.0, to_deg: 0.0, reach_cm: 0.0 };
    for g in a.groups() {
        // Bearings in the rig frame, -180° to 180° (a sweep of 0–180° does not wrap).
        let bearing = |i: u32| {
            let p = g.particles[i as usize].pos();
            libm::atan2(p.y, p.x).to_degrees()
        };
        let span = |it: &mut dyn Iterator<Item = f64>| {
            it.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), b| (lo.min(b), hi.max(b)))
        };
        let (lo, hi) = span(&mut (0..g.particles.len() as u32).map(bearing));
        let reach = g.particles.iter().map(|p| p.pos().range()).fold(0.0, f64::max);
        view = View { pose: Pose::ORIGIN, from_deg: lo + CUT_DEG, to_deg: hi - CUT_DEG, reach_cm: reach };
        for c in g.clusters.iter().filter(|c| c.shown && c.weight as f64 >= LANDMARK_PARTICLES_PER_SWEEP * sweeps) {
            let echoes: Vec<_> = c.members.iter().map(|&i| g.particles[i as usize].pos()).collect();
            let (a, b) = span(&mut c.members.iter().map(|&i| bearing(i)));
            if let Some(l) = Line::from_echoes(&echoes, half_beam) {
                let at = join_line(&mut lines, l, GATE_CM);
                spans.resize(lines.len(), (f64::INFINITY, f64::NEG_INFINITY, 0));
                let (lo, hi, n) = spans[at];
                spans[at] = (lo.min(a), hi.max(b), n + 1);
            }
            if a - lo > CUT_DEG && hi - b > CUT_DEG {
                out.push(Landmark { pos: c.centroid, weight: c.weight as f64 });
            }
        }
    }
    // A wall's line: long, or joined from pieces (one short piece may be a round object's near
    // face). A point on a wall's line, in a direction the wall can echo from ([`WALL_ECHO_DEG`]),
    // is its echo; so is one at its distance in another direction (the wall heard square-on in a
    // side lobe).
    let walls: Vec<&Line> = lines
        .iter()
        .zip(&spans)
        .filter(|(l, &(lo, hi, n))| n > 1 || hi - lo >= LONG_LINE_DEG || l.dist_cm >= FAR_LINE_CM)
        .map(|(l, _)| l)
        .collect();
    let echo =
        |p: Point, l: &Line| wall_echo(Pose::ORIGIN, p, l, half_beam) || (p.range() - l.dist_cm).abs() <= GATE_CM;
    let off_walls = (0..out.len()).filter(|&j| walls.iter().all(|l| !echo(out[j].pos, l))).collect();
    Ok((out, off_walls, lines, view, free))
}

/// A stop's points, the indices of those off the walls, its lines, its view and what it heard
/// as empty.
pub type Landmarks = (Vec<Landmark>, Vec<usize>, Vec<Line>, View, FreeSpace);

/// A flat wall echoes back only from where the beam meets it within about this of its normal
/// (the sound glances off beyond: an HC-SR04 hears a smooth wall up to 35–40° off square, and
/// the beam is 15° wide), degrees. A point on a wall's line seen farther round is no echo of it:
/// a doorway's jamb, an object against the wall, or the wall's far end seen past an opening.
pub const WALL_ECHO_DEG: f64 = 50.0;

/// True when `p` (world) may be the echo of wall `l` (world) heard by a rig at `from` through a
/// beam `half_beam_deg` wide: in a direction it echoes from ([`WALL_ECHO_DEG`]), and on its
/// line or at the range the beam hears it at (within the gate).
pub fn wall_echo(from: Pose, p: Point, l: &Line, half_beam_deg: f64) -> bool {
    let bearing = libm::atan2(p.y - from.y, p.x - from.x).to_degrees();
    let off = turn(bearing, l.normal_deg).abs();
    if off > WALL_ECHO_DEG {
        return false;
    }
    // On the line, or where the beam's model puts the wall's echo at that bearing: seen
    // obliquely, the nearest ray in the beam meets the wall first, so its echo lies short of the
    // wall at the servo's bearing (by a quarter at 70° off square).
    let (s, c) = crate::geometry::sin_cos_deg(l.normal_deg);
    let dist = l.dist_cm - (c * from.x + s * from.y);
    let range = libm::hypot(p.x - from.x, p.y - from.y);
    let model = dist / crate::geometry::sin_cos_deg((off - half_beam_deg).max(0.0)).1;
    l.off(p).abs() <= GATE_CM || (range - model).abs() <= GATE_CM
}

/// A line spanning this many degrees or more (or joined from pieces) is a wall; a shorter one
/// may be a round object's near face (its arc, close up, rises one way).
const LONG_LINE_DEG: f64 = 30.0;

/// A line this far off or farther is a wall whatever its span, cm: a round object's face rises
/// one way only close up (farther off its arc lies at one range), and a wall seen through a
/// doorway spans few degrees.
const FAR_LINE_CM: f64 = 200.0;

/// Lines within this of each other (and [`TURN_GATE_DEG`]) are one wall, cm.
const GATE_CM: f64 = 12.0;

/// Adds `l` to `lines`, or averages it by weight into one it lies on (the same wall); its index.
fn join_line(lines: &mut Vec<Line>, l: Line, gate: f64) -> usize {
    let same =
        |m: &Line| turn(m.normal_deg, l.normal_deg).abs() <= TURN_GATE_DEG && (m.dist_cm - l.dist_cm).abs() <= gate;
    match lines.iter().position(same) {
        Some(at) => {
            let m = &mut lines[at];
            let w = l.weight / (l.weight + m.weight);
            m.normal_deg += w * turn(l.normal_deg, m.normal_deg);
            m.dist_cm += w * (l.dist_cm - m.dist_cm);
            m.weight += l.weight;
            at
        }
        None => {
            lines.push(l);
            lines.len() - 1
        }
    }
}

/// Places `stops` in order (the first is the world frame); see the module docs.
pub fn estimate_poses(
    log: &Log,
    stops: &[Stop],
    params: Params,
    settings: &Settings,
) -> Result<Vec<StopEstimate>, AnalysisError> {
    let half_beam = params.beam_width_deg() / 2.0;
    let (mut map, mut map_lines): (Vec<Landmark>, Vec<Line>) = (Vec::new(), Vec::new());
    // The indices of the map's points off the walls.
    let mut map_off: Vec<usize> = Vec::new();
    // Where the stops on the map could see.
    let mut views: Vec<View> = Vec::new();
    // What they heard as empty.
    let mut heard: Vec<FreeSpace> = Vec::new();
    let mut out = Vec::with_capacity(stops.len());
    for (k, &stop) in stops.iter().enumerate() {
        let (landmarks, off_walls, lines, view, free) = landmarks(log, stop, params)?;
        let outcome = if k == 0 {
            let pose = log.poses.first().map_or(Pose::ORIGIN, |&(_, p)| p);
            map = landmarks.iter().map(|l| Landmark { pos: pose.to_world(l.pos), ..*l }).collect();
            map_lines = lines.iter().map(|l| l.placed(&pose)).collect();
            map_off.clone_from(&off_walls);
            views.push(View { pose, ..view });
            heard.push(free.at(pose));
            StopOutcome::World(pose)
        } else {
            // A placement must explain what was heard (see [`explains`]).
            let here = (&landmarks[..], &off_walls[..], &lines[..], &free);
            let consistent = |pose: &Pose| explains(pose, here, (&map, &map_off, &map_lines, &heard), settings.gate_cm);
            let mut outcome = register_within(&landmarks, &map, &views, settings, &consistent);
            if let Outcome::Placed(fit) = outcome {
                // Its heading from its firm walls, where they agree with the map's.
                outcome = Outcome::Placed(polish_with_walls(fit, (&landmarks, &lines), (&map, &map_lines), settings));
            }
            if let Outcome::NotEnoughLandmarks { .. } = outcome {
                // The map's points on a wall, where a placed stop could have heard it, are that
                // wall's echoes, whatever their cluster.
                let echo =
                    |p: Point| map_lines.iter().any(|l| views.iter().any(|v| wall_echo(v.pose, p, l, half_beam)));
                let off: Vec<usize> = map_off.iter().copied().filter(|&k| !echo(map[k].pos)).collect();
                let at = register_lines_within(
                    (&landmarks, &off_walls, &lines),
                    (&map, &off, &map_lines),
                    settings,
                    &consistent,
                );
                if !matches!(at, Outcome::NotEnoughLandmarks { .. }) {
                    outcome = at;
                }
            }
            if let Outcome::Placed(fit) = &outcome {
                let unmatched = (0..landmarks.len()).filter(|i| fit.matches.iter().all(|m| m.0 != *i));
                let new: Vec<usize> = unmatched
                    .enumerate()
                    .map(|(n, i)| (n + map.len(), i))
                    .filter(|(_, i)| off_walls.contains(i))
                    .map(|(n, _)| n)
                    .collect();
                map_off.extend(new);
                join(&mut map, &landmarks, fit);
                for l in &lines {
                    join_line(&mut map_lines, l.placed(&fit.pose), settings.gate_cm);
                }
                views.push(View { pose: fit.pose, ..view });
                heard.push(free.at(fit.pose));
            }
            StopOutcome::Registered(outcome)
        };
        out.push(StopEstimate { stop, landmarks, lines, off_walls, outcome });
    }
    Ok(out)
}

/// A stop's or the map's points, the indices of those off the walls, its lines, and what it
/// heard as empty (the map: each placed stop's).
type Heard<'a, F> = (&'a [Landmark], &'a [usize], &'a [Line], F);

/// True when a stop placed at `pose` explains what was heard ([`super::free`]): none of its
/// points standing clear of the walls lies where a placed stop's beam went past, and none of
/// the map's points on a wall's line (a jamb: the building's) where its own beam did.
///
/// Only those. A point on a wall's line, at a wall's distance (a side lobe hears a wall square
/// on) or at the range of something heard a side lobe's angle round may be an echo that moves
/// with the rig, or a face heard only from square on: another stop's beam goes past it without
/// a sound, and it says nothing against a placement. A map point standing clear of the walls
/// may have moved since it was heard (a person walking off, whose old place this stop's beam
/// goes through); it is not held against the placement (nor is it much of a landmark: the
/// searches' tests see to that).
fn explains(pose: &Pose, stop: Heard<&FreeSpace>, map: Heard<&[FreeSpace]>, gate: f64) -> bool {
    let ((points, off, lines, free), (map_points, map_off, map_lines, heard)) = (stop, map);
    let rig = Point::new(pose.x, pose.y);
    let clear = |p: Point| {
        let w = pose.to_world(p);
        let apart = |off: f64, dist: f64| off.abs() > gate && (p.range() - dist.abs()).abs() > gate;
        !free.side_lobe_echo(p, gate)
            && lines.iter().all(|l| apart(l.off(p), l.dist_cm))
            && map_lines.iter().all(|l| apart(l.off(w), l.off(rig)))
    };
    let mut mine = off.iter().map(|&i| points[i].pos).filter(|&p| clear(p)).map(|p| pose.to_world(p));
    let seen = free.at(*pose);
    let on_wall = |p: &Point| map_lines.iter().any(|l| l.off(*p).abs() <= gate);
    let mut theirs = map_off.iter().map(|&k| map_points[k].pos).filter(on_wall);
    mine.all(|p| heard.iter().all(|f| !f.contradicts(p))) && theirs.all(|p| !seen.contradicts(p))
}

/// The estimated poses as spans for the analysis: one per stop that has a pose.
pub fn spans(estimates: &[StopEstimate]) -> Vec<PoseSpan> {
    estimates
        .iter()
        .filter_map(|e| Some(PoseSpan { first: e.stop.first, last: e.stop.last, pose: e.pose()? }))
        .collect()
}

/// Adds a placed stop's landmarks to the map: a matched one moves its partner to their
/// weighted mean and adds its weight; the others are new landmarks.
fn join(map: &mut Vec<Landmark>, landmarks: &[Landmark], fit: &Fit) {
    let mut matched = vec![false; landmarks.len()];
    for &(i, k) in &fit.matches {
        matched[i] = true;
        let (a, b) = (fit.pose.to_world(landmarks[i].pos), map[k]);
        // The new estimate's share of the pair: its weight against the landmark's.
        let w = landmarks[i].weight / (landmarks[i].weight + b.weight);
        map[k].pos = crate::geometry::Point::new(b.pos.x + w * (a.x - b.pos.x), b.pos.y + w * (a.y - b.pos.y));
        map[k].weight += landmarks[i].weight;
    }
    for (l, _) in landmarks.iter().zip(&matched).filter(|(_, &m)| !m) {
        map.push(Landmark { pos: fit.pose.to_world(l.pos), weight: l.weight });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stop_lists_parse_and_refuse_overlaps() {
        assert_eq!(
            Stop::parse_list("1-2, 3-4,5"),
            Ok(vec![Stop { first: 1, last: 2 }, Stop { first: 3, last: 4 }, Stop { first: 5, last: 5 }])
        );
        assert!(Stop::parse_list("1-2,2-3").unwrap_err().contains("overlaps"));
        assert!(Stop::parse_list("0-1").unwrap_err().contains("count from 1"));
        assert!(Stop::parse_list("3-1").is_err());
        assert!(Stop::parse_list("a").is_err());
    }

    #[test]
    fn stop_records_are_kept_in_the_log() {
        let log = Log::from_bytes(b"0,10\n1,10\n#stop\n2,10\n#stop,by the door\n# stopped\n3,10\n");
        assert_eq!(log.stops, vec![2, 3]);
        assert_eq!(log.stats.bad, 0);
    }

    #[test]
    fn stop_marks_start_stops_at_the_next_sweep() {
        // Six sweeps of 10 readings; marks after sweep 2 (at reading 20) and inside sweep 4.
        let starts = [0, 10, 20, 30, 40, 50];
        assert_eq!(
            Stop::from_marks(&[20, 35], &starts),
            vec![Stop { first: 1, last: 2 }, Stop { first: 3, last: 4 }, Stop { first: 5, last: 6 }]
        );
        assert_eq!(Stop::from_marks(&[], &starts), vec![]);
        // A mark before any reading, or two marks between the same sweeps, start nothing new.
        assert_eq!(
            Stop::from_marks(&[0, 20, 20], &starts),
            vec![Stop { first: 1, last: 2 }, Stop { first: 3, last: 6 }]
        );
        // A mark after the last sweep began starts no stop.
        assert_eq!(Stop::from_marks(&[55], &starts), vec![Stop { first: 1, last: 6 }]);
    }
}
