//! A log's stops placed one after another: each stop's landmarks from its own sweeps, laid onto
//! the map the earlier stops built.
//!
//! A stop is a run of sweeps taken without moving the rig: from `#stop` records (each starts a
//! new stop with the next sweep) or from sweep ranges the user gives (`--stops 1-2,3-4`). The
//! first stop is the world frame: its pose is the log's first `#pose` record, or the origin.
//! Each later stop is clustered alone in its own rig frame (linkage when it holds several
//! sweeps, so one object is one landmark), its shown clusters are its landmarks, and
//! [`super::register`] places them on the map; a placed stop's landmarks then join the map
//! (matched ones averaged by weight, the rest added), so the map grows with every stop. A stop
//! that cannot be placed is reported and left out of the map: its pose stays what the log says.

use super::search::{register, Fit, Landmark, Outcome, Settings};
use crate::analysis::{Analysis, AnalysisError, Scope};
use crate::cluster::{Method, Params};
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
    /// Placed on the map.
    Placed(Fit),
    /// Too few landmarks to rest on ([`Outcome::NotEnoughLandmarks`]).
    NotEnoughLandmarks {
        /// The most landmarks a placement rested on.
        usable: usize,
    },
    /// Two placements fit as well ([`Outcome::Ambiguous`]).
    Ambiguous {
        /// The better by its score.
        best: Fit,
        /// The other.
        rival: Fit,
    },
}

/// One stop's estimate.
#[derive(Clone, Debug, PartialEq)]
pub struct StopEstimate {
    /// Its sweeps.
    pub stop: Stop,
    /// Its landmarks (in its rig frame).
    pub landmarks: Vec<Landmark>,
    /// Where it was placed, or why not.
    pub outcome: StopOutcome,
}

impl StopEstimate {
    /// The stop's pose, when it has one (the world stop's or a placement's).
    pub fn pose(&self) -> Option<Pose> {
        match &self.outcome {
            StopOutcome::World(p) => Some(*p),
            StopOutcome::Placed(f) => Some(f.pose),
            _ => None,
        }
    }

    /// The word for its outcome: `world`, `placed`, `not enough landmarks` or `ambiguous`.
    pub fn status(&self) -> &'static str {
        match self.outcome {
            StopOutcome::World(_) => "world",
            StopOutcome::Placed(_) => "placed",
            StopOutcome::NotEnoughLandmarks { .. } => "not enough landmarks",
            StopOutcome::Ambiguous { .. } => "ambiguous",
        }
    }
}

/// A stop's landmarks: its sweeps clustered together in its own rig frame with `params` (by
/// linkage when it holds more than one sweep), one per shown cluster, at its estimate.
pub fn landmarks(log: &Log, stop: Stop, params: Params) -> Result<Vec<Landmark>, AnalysisError> {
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
    let shown = a.groups().iter().flat_map(|g| g.clusters.iter().filter(|c| c.shown));
    Ok(shown.map(|c| Landmark { pos: c.centroid, weight: c.weight as f64 }).collect())
}

/// Places `stops` in order (the first is the world frame); see the module docs.
pub fn estimate_poses(
    log: &Log,
    stops: &[Stop],
    params: Params,
    settings: &Settings,
) -> Result<Vec<StopEstimate>, AnalysisError> {
    let mut map: Vec<Landmark> = Vec::new();
    let mut out = Vec::with_capacity(stops.len());
    for (k, &stop) in stops.iter().enumerate() {
        let landmarks = landmarks(log, stop, params)?;
        let outcome = if k == 0 {
            let pose = log.poses.first().map_or(Pose::ORIGIN, |&(_, p)| p);
            map = landmarks.iter().map(|l| Landmark { pos: pose.to_world(l.pos), ..*l }).collect();
            StopOutcome::World(pose)
        } else {
            match register(&landmarks, &map, settings) {
                Outcome::Placed(fit) => {
                    join(&mut map, &landmarks, &fit);
                    StopOutcome::Placed(fit)
                }
                Outcome::NotEnoughLandmarks { usable } => StopOutcome::NotEnoughLandmarks { usable },
                Outcome::Ambiguous { best, rival } => StopOutcome::Ambiguous { best, rival },
            }
        };
        out.push(StopEstimate { stop, landmarks, outcome });
    }
    Ok(out)
}

/// The estimated poses as spans for the analysis: one per stop that has a pose.
pub fn spans(estimates: &[StopEstimate]) -> Vec<PoseSpan> {
    estimates.iter().filter_map(|e| Some(PoseSpan { first: e.stop.first, last: e.stop.last, pose: e.pose()? })).collect()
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
        assert_eq!(Stop::from_marks(&[0, 20, 20], &starts), vec![Stop { first: 1, last: 2 }, Stop { first: 3, last: 6 }]);
        // A mark after the last sweep began starts no stop.
        assert_eq!(Stop::from_marks(&[55], &starts), vec![Stop { first: 1, last: 6 }]);
    }
}
