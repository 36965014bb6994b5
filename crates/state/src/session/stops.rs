//! Where did the rig stand? The page's half of estimating the vantage points from the sweeps
//! (issue 19): the stops found, each one's pose estimated by the core's
//! [`sonarmap_core::register::estimate_poses`] (the entry point `sonarmap analyze
//! --estimate-poses` calls, with the parameters in force, so the page and the CLI agree to the
//! bit), what became of each, accepting a placement, nudging or typing a pose, and the
//! estimates drawn on the map with their uncertainty.
//!
//! An estimate is only a proposal: nothing it says is fused until the user accepts it. An
//! accepted stop is a pose set by hand for exactly its sweeps (a [`PoseSpan`], as the pose
//! fieldset sets one), so it is fused, saved in session files, nudged and typed like any other;
//! a stop is accepted exactly when such a span exists. A stop that is ambiguous or has not
//! enough landmarks offers nothing to accept: the user types its pose or drags it on the map.
//! The estimates name this source's sweeps, so they go with the source when another replaces it.

use sonarmap_core::cluster::Params;
use sonarmap_core::decode::Format;
use sonarmap_core::geometry::Point;
use sonarmap_core::numfmt::fmt_num;
use sonarmap_core::pose::{Pose, PoseSpan};
use sonarmap_core::register::stops::StopJson;
use sonarmap_core::register::{estimate_poses, Outcome, Settings, Stop, StopEstimate, StopOutcome};
use sonarmap_render::font::Anchor;
use sonarmap_render::{style, Mark, View};

use super::{Session, SessionError};
use crate::error::StopsError;

/// The estimates of one run of "Estimate poses", with the parameters they were made with.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Estimates {
    /// The clustering parameters in force when they were made (the landmarks depend on them).
    pub params: Option<Params>,
    /// Each stop's estimate, in stop order.
    pub stops: Vec<StopEstimate>,
}

/// One stop as the page's result list shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct StopRow {
    /// 1-based, in stop order.
    pub stop: usize,
    /// Its sweeps, 1-based.
    pub first: usize,
    /// Its last sweep.
    pub last: usize,
    /// What became of it, in a sentence a student follows, with what to do about it.
    pub status: String,
    /// The pose in use (accepted, nudged or typed), else the estimate, as
    /// `x cm, y cm, heading °`; empty when there is none.
    pub pose: String,
    /// The placement's residual (cm, two decimals); empty when there is none.
    pub residual: String,
    /// Landmarks the stop saw, and (placed) how many it rests on: `9 (6 matched)`.
    pub landmarks: String,
    /// The placement can be accepted (it is placed and not accepted yet).
    pub acceptable: bool,
    /// The stop's pose is in use for fusing (accepted, nudged or typed).
    pub in_use: bool,
}

/// `x, y, heading` to a tenth.
fn pose_text(p: &Pose) -> String {
    format!("{} cm, {} cm, {}°", fmt_num(p.x, 1), fmt_num(p.y, 1), fmt_num(p.heading_deg, 1))
}

impl Session {
    /// The stops poses are estimated for: the log's `#stop` records when it has any, else the
    /// ranges of the poses set by hand (in sweep order; any guess will do for a pose).
    pub fn stops(&self) -> Result<Vec<Stop>, StopsError> {
        let log = self.source.log();
        if log.format == Some(Format::Cartesian) {
            return Err(StopsError::NoSweeps);
        }
        if log.first_sweep() > 0 {
            return Err(StopsError::Window);
        }
        let sweeps = log.sweeps_from(0);
        let mut stops = if log.stops.is_empty() {
            let mut spans: Vec<Stop> =
                self.analysis.spans().iter().map(|s| Stop { first: s.first, last: s.last }).collect();
            // A handful: sorted by insertion (a library sort's code would cost the page 2 kB).
            for k in 1..spans.len() {
                let mut j = k;
                while j > 0 && (spans[j].first, spans[j].last) < (spans[j - 1].first, spans[j - 1].last) {
                    spans.swap(j, j - 1);
                    j -= 1;
                }
            }
            spans.dedup();
            spans
        } else {
            let starts: Vec<usize> = sweeps.iter().map(|s| s.start).collect();
            Stop::from_marks(&log.stops, &starts)
        };
        if let Some(s) = stops.iter().find(|s| s.last > sweeps.len()) {
            return Err(StopsError::PastTheEnd { first: s.first, last: s.last, sweeps: sweeps.len() });
        }
        // Overlapping ranges set by hand: the first of them stands.
        let mut end = 0;
        stops.retain(|s| {
            let keep = s.first > end;
            end = end.max(s.last);
            keep
        });
        if stops.is_empty() {
            return Err(StopsError::NoStops);
        }
        Ok(stops)
    }

    /// "Estimate poses": places each stop ([`Self::stops`]) with the parameters in force, as
    /// `sonarmap analyze --estimate-poses` does. Nothing is fused until accepted
    /// ([`Self::accept_stop`]). On an error the last estimates stay.
    pub fn estimate_poses(&mut self) -> Result<(), SessionError> {
        let stops = self.stops()?;
        let params = self.analysis.params();
        let list = estimate_poses(self.source.log(), &stops, params, &Settings::default())?;
        self.estimates = Estimates { params: Some(params), stops: list };
        Ok(())
    }

    /// The last estimates (empty before "Estimate poses", and after the source changed).
    pub fn estimates(&self) -> &[StopEstimate] {
        &self.estimates.stops
    }

    /// True when the estimates were made with other clustering parameters than those in force
    /// (their landmarks would differ now: estimate again).
    pub fn estimates_stale(&self) -> bool {
        self.estimates.params.is_some_and(|p| p != self.analysis.params())
    }

    /// The estimates as `sonarmap analyze --estimate-poses --json` lists them in
    /// `vantage_points`.
    pub fn estimates_json(&self) -> Vec<StopJson> {
        self.estimates.stops.iter().enumerate().map(|(k, e)| e.to_json(k)).collect()
    }

    /// The pose in use for stop `k` (0-based): the one set by hand for exactly its sweeps
    /// (accepted, nudged or typed), if any.
    pub fn stop_in_use(&self, k: usize) -> Option<Pose> {
        let s = self.estimates.stops.get(k)?.stop;
        self.analysis.spans().iter().rev().find(|p| (p.first, p.last) == (s.first, s.last)).map(|p| p.pose)
    }

    /// Where stop `k` (0-based) is drawn and dragged from: its pose in use, else its estimate.
    fn stop_pose(&self, k: usize) -> Option<Pose> {
        self.stop_in_use(k).or_else(|| self.estimates.stops.get(k)?.pose())
    }

    /// Accepts stop `k`'s placement (0-based; the world stop's pose too): its sweeps are fused
    /// at it from now on.
    pub fn accept_stop(&mut self, k: usize) -> Result<(), SessionError> {
        let e = self.estimates.stops.get(k).ok_or(StopsError::NoSuchStop(k + 1))?;
        let pose = e.pose().ok_or(StopsError::NothingToAccept(k + 1))?;
        let (first, last) = (e.stop.first, e.stop.last);
        self.set_pose(PoseSpan { first, last, pose })
    }

    /// Accepts every stop placed (and the world stop); the others stay as they were.
    pub fn accept_all_stops(&mut self) -> Result<(), SessionError> {
        let spans: Vec<PoseSpan> = self
            .estimates
            .stops
            .iter()
            .filter_map(|e| Some(PoseSpan { first: e.stop.first, last: e.stop.last, pose: e.pose()? }))
            .collect();
        let mut all: Vec<PoseSpan> = self
            .analysis
            .spans()
            .iter()
            .filter(|s| !spans.iter().any(|n| (n.first, n.last) == (s.first, s.last)))
            .copied()
            .collect();
        all.extend(spans);
        self.reanalyse(self.analysis.scope(), all)
    }

    /// Sets stop `k`'s pose (0-based) by hand: nudged on the map or typed. It is in use at once.
    pub fn set_stop_pose(&mut self, k: usize, pose: Pose) -> Result<(), SessionError> {
        let s = self.estimates.stops.get(k).ok_or(StopsError::NoSuchStop(k + 1))?.stop;
        self.set_pose(PoseSpan { first: s.first, last: s.last, pose })
    }

    /// Moves stop `k` (0-based) by `(dx, dy)` cm from where it is drawn (a drag on the map),
    /// keeping its heading; it is in use at once.
    pub fn nudge_stop(&mut self, k: usize, dx: f64, dy: f64) -> Result<(), SessionError> {
        let p = self.stop_pose(k).ok_or(StopsError::NothingToAccept(k + 1))?;
        self.set_stop_pose(k, Pose { x: p.x + dx, y: p.y + dy, ..p })
    }

    /// The stop drawn under canvas pixel `(x, y)` of `view` (within its circle, or 10 px), if
    /// any: the nearest.
    pub fn stop_at(&self, view: &View, x: f32, y: f32) -> Option<usize> {
        let mut best: Option<(f32, usize)> = None;
        for k in 0..self.estimates.stops.len() {
            let Some(p) = self.stop_pose(k) else { continue };
            let (px, py) = view.to_px(Point::new(p.x, p.y));
            let d = ((px - x).powi(2) + (py - y).powi(2)).sqrt();
            if d <= self.stop_radius(view, k).max(10.0 * view.dpr) && best.map_or(true, |(b, _)| d < b) {
                best = Some((d, k));
            }
        }
        best.map(|(_, k)| k)
    }

    /// Stop `k`'s circle on the map, device px: its residual, at least 6 px.
    fn stop_radius(&self, view: &View, k: usize) -> f32 {
        let residual = match self.estimates.stops.get(k).map(|e| &e.outcome) {
            Some(StopOutcome::Registered(Outcome::Placed(f))) => f.residual_cm as f32,
            _ => 0.0,
        };
        (residual * view.px_per_cm).max(6.0 * view.dpr)
    }

    /// The estimated vantage points as marks over the map: at each stop's pose (in use, else
    /// the estimate), a circle of the estimate's residual's radius (the weighted RMS distance of
    /// its landmarks from the map's: the placement is good to about that; at least 6 px), a
    /// tick along the rig's 90° (its heading), and the stop's number; blue while proposed,
    /// white once in use. A nudged or typed stop's circle moves with it.
    pub fn stop_marks(&self, view: &View) -> Vec<Mark> {
        let d = view.dpr;
        let mut out = Vec::new();
        for k in 0..self.estimates.stops.len() {
            let Some(p) = self.stop_pose(k) else { continue };
            let colour = if self.stop_in_use(k).is_some() { style::INK } else { style::SWEEP };
            let c = view.to_px(Point::new(p.x, p.y));
            let radius = self.stop_radius(view, k);
            out.push(Mark::Discs {
                centres: vec![c],
                radius,
                colour,
                alpha: 1.0,
                filled: false,
                outline: Some((colour, 1.5 * d)),
            });
            let ahead = Point::from_polar(f64::from(radius + 10.0 * d), p.heading_deg + 90.0);
            let tip = (c.0 + ahead.x as f32, c.1 - ahead.y as f32);
            out.push(Mark::Lines { paths: vec![vec![c, tip]], colour, alpha: 1.0, width: 2.0 * d });
            out.push(Mark::Text {
                at: (c.0 + radius + 3.0 * d, c.1 - radius),
                text: format!("stop {}", k + 1),
                size: 9.0 * d,
                anchor: Anchor::Start,
                colour,
                alpha: 1.0,
            });
        }
        out
    }

    /// The result list's rows, one per stop.
    pub fn stop_rows(&self) -> Vec<StopRow> {
        self.estimates.stops.iter().enumerate().map(|(k, e)| self.stop_row(k, e)).collect()
    }

    fn stop_row(&self, k: usize, e: &StopEstimate) -> StopRow {
        let used = self.stop_in_use(k);
        let hand = format!("set its pose above (sweeps {}–{}) or drag it on the map", e.stop.first, e.stop.last);
        let (status, residual, matched) = match &e.outcome {
            StopOutcome::World(_) => ("the world frame: the map is drawn from here".to_string(), None, None),
            StopOutcome::Registered(Outcome::Placed(f)) => (
                if used.is_some() {
                    "placed, and in use on the map".to_string()
                } else {
                    "placed: press Accept to fuse its sweeps here".to_string()
                },
                Some(f.residual_cm),
                Some(f.matches.len()),
            ),
            StopOutcome::Registered(Outcome::NotEnoughLandmarks { usable }) => (
                format!(
                    "not enough landmarks: only {usable} of its {} objects line up with the map, and so few \
                     could line up by chance. Not fused: {hand}, or record this stop with more fixed objects in \
                     view that an earlier stop saw too",
                    e.landmarks.len()
                ),
                None,
                None,
            ),
            StopOutcome::Registered(Outcome::Ambiguous { best, rival }) => (
                format!(
                    "ambiguous: it fits as well at {} as at {} (the room looks the same both ways). Not fused: \
                     {hand}, or add an object that breaks the symmetry and record again",
                    pose_text(&best.pose),
                    pose_text(&rival.pose)
                ),
                None,
                None,
            ),
        };
        let status = match (used, &e.outcome) {
            (Some(_), StopOutcome::Registered(Outcome::NotEnoughLandmarks { .. } | Outcome::Ambiguous { .. })) => {
                format!("{status}. In use: the pose set by hand")
            }
            _ => status,
        };
        StopRow {
            stop: k + 1,
            first: e.stop.first,
            last: e.stop.last,
            status,
            pose: used.or_else(|| e.pose()).map(|p| pose_text(&p)).unwrap_or_default(),
            residual: residual.map(|r| format!("{} cm", fmt_num(r, 2))).unwrap_or_default(),
            landmarks: match matched {
                Some(m) => format!("{} ({m} matched)", e.landmarks.len()),
                None => e.landmarks.len().to_string(),
            },
            acceptable: matches!(e.outcome, StopOutcome::Registered(Outcome::Placed(_))) && used.is_none(),
            in_use: used.is_some(),
        }
    }
}

#[cfg(test)]
mod tests;
