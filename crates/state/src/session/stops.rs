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
use sonarmap_core::log::Log;
use sonarmap_core::numfmt::fmt_num;
use sonarmap_core::pose::{Pose, PoseSpan};
use sonarmap_core::register::Stop;
use sonarmap_render::font::Anchor;
use sonarmap_render::{style, Mark, View};

use super::{Session, SessionError};
use crate::error::{ProposalError, StopsError};

pub mod answer;

/// The estimates of one run of "Estimate poses", with the parameters they were made with.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Estimates {
    /// The clustering parameters in force when they were made (the landmarks depend on them).
    pub params: Option<Params>,
    /// Each stop's estimate, in stop order.
    pub stops: Vec<Proposal>,
}

/// One stop's estimate as the page keeps it: what the worker's answer ([`answer::Answer`])
/// says of it, numbers and words, nothing the page would have to work out again.
#[derive(Clone, Debug, PartialEq)]
pub struct Proposal {
    /// Its sweeps.
    pub stop: Stop,
    /// Its estimated pose (the world stop's, or a placement's); `None` when it was not placed.
    pub pose: Option<Pose>,
    /// The placement's residual, cm (the weighted RMS distance of its landmarks from the map's).
    pub residual_cm: Option<f64>,
    /// It was placed (so its pose can be accepted).
    pub placed: bool,
    /// What became of it, as its row starts (`Stop 2 (sweeps 3–4): placed: …`): while only
    /// proposed, and once a pose for its sweeps is in use.
    pub said: [String; 2],
    /// Its estimated pose, residual and landmarks, as the row ends them (` · at 69.4 cm, 11.6
    /// cm, 11.8° · residual 3.8 cm · 9 (6 matched) landmarks `).
    pub details: String,
}

/// One stop as the page's result list shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct StopRow {
    /// 1-based, in stop order.
    pub stop: usize,
    /// What became of it, in a sentence a student follows, with what to do about it.
    pub said: String,
    /// Its numbers: the estimate's pose, its residual and landmarks (` · at 69.4 cm, 11.6 cm,
    /// 11.8° · residual 3.8 cm · 9 (6 matched) landmarks `); the pose in use is in the list of
    /// poses set by hand.
    pub hint: String,
    /// The placement can be accepted (it is placed and not accepted yet).
    pub acceptable: bool,
    /// The stop's pose is in use for fusing (accepted, nudged or typed).
    pub in_use: bool,
}

/// `x, y, heading` to a tenth (the worker's words).
pub(crate) fn pose_text(p: &Pose) -> String {
    format!("{} cm, {} cm, {}°", fmt_num(p.x, 1), fmt_num(p.y, 1), fmt_num(p.heading_deg, 1))
}

/// The stops poses are estimated for in `log`: its `#stop` records when it has any, else the
/// ranges of the poses set by hand, `spans` (in sweep order; any guess will do for a pose).
pub fn find_stops(log: &Log, spans: &[PoseSpan]) -> Result<Vec<Stop>, StopsError> {
    if log.format == Some(Format::Cartesian) {
        return Err(StopsError::NoSweeps);
    }
    if log.first_sweep() > 0 {
        return Err(StopsError::Window);
    }
    let sweeps = log.sweeps_from(0);
    let mut stops = if log.stops.is_empty() {
        let mut spans: Vec<Stop> = spans.iter().map(|s| Stop { first: s.first, last: s.last }).collect();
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

impl Session {
    /// The stops poses are estimated for ([`find_stops`] on the log and the poses set by hand).
    pub fn stops(&self) -> Result<Vec<Stop>, StopsError> {
        find_stops(self.source.log(), self.analysis.spans())
    }

    /// Keeps the search's answer ([`answer::answer`]) for the parameters `params`: `numbers`
    /// and `words` as [`answer::Answer`] writes them. Nothing is fused until accepted
    /// ([`Self::accept_stop`]). On an error the last estimates stay.
    pub fn take_estimates(&mut self, params: Params, numbers: &[f64], words: Vec<String>) -> Result<(), ProposalError> {
        let n = numbers.len() / answer::NUMBERS;
        if numbers.len() % answer::NUMBERS != 0 || words.len() != answer::WORDS * n {
            return Err(ProposalError::Garbled);
        }
        let mut words = words.into_iter();
        let mut word = || words.next().unwrap_or_default();
        let stops = numbers
            .chunks_exact(answer::NUMBERS)
            .map(|v| Proposal {
                stop: Stop { first: v[0] as usize, last: v[1] as usize },
                placed: v[2] == 1.0,
                pose: (!v[3].is_nan()).then_some(Pose { x: v[3], y: v[4], heading_deg: v[5] }),
                residual_cm: (!v[6].is_nan()).then_some(v[6]),
                said: [word(), word()],
                details: word(),
            })
            .collect();
        self.estimates = Estimates { params: Some(params), stops };
        Ok(())
    }

    /// "Estimate poses" at once, on this thread: the search ([`answer::estimate`]) on this
    /// log with the poses set by hand and the parameters in force, and
    /// [`Self::take_estimates`], as the page does with its worker in between.
    pub fn estimate_poses(&mut self) -> Result<(), String> {
        let params = self.analysis.params();
        let a = answer::estimate(self.source.log(), self.analysis.spans(), params)?;
        self.take_estimates(params, &a.numbers(), a.words()).map_err(|e| e.to_string())
    }

    /// The last estimates (empty before "Estimate poses", and after the source changed).
    pub fn estimates(&self) -> &[Proposal] {
        &self.estimates.stops
    }

    /// True when the estimates were made with other clustering parameters than those in force
    /// (their landmarks would differ now: estimate again).
    pub fn estimates_stale(&self) -> bool {
        self.estimates.params.is_some_and(|p| p != self.analysis.params())
    }

    /// The pose in use for stop `k` (0-based): the one set by hand for exactly its sweeps
    /// (accepted, nudged or typed), if any.
    pub fn stop_in_use(&self, k: usize) -> Option<Pose> {
        let s = self.estimates.stops.get(k)?.stop;
        self.analysis.spans().iter().rev().find(|p| (p.first, p.last) == (s.first, s.last)).map(|p| p.pose)
    }

    /// Where stop `k` (0-based) is drawn and dragged from: its pose in use, else its estimate.
    fn stop_pose(&self, k: usize) -> Option<Pose> {
        self.stop_in_use(k).or_else(|| self.estimates.stops.get(k)?.pose)
    }

    /// Accepts stop `k`'s placement (0-based; the world stop's pose too): its sweeps are fused
    /// at it from now on.
    pub fn accept_stop(&mut self, k: usize) -> Result<(), SessionError> {
        let e = self.estimates.stops.get(k).ok_or(ProposalError::NoSuchStop(k + 1))?;
        let pose = e.pose.ok_or(ProposalError::NothingToAccept(k + 1))?;
        let (first, last) = (e.stop.first, e.stop.last);
        self.set_pose(PoseSpan { first, last, pose })
    }

    /// Accepts every stop placed (and the world stop); the others stay as they were.
    pub fn accept_all_stops(&mut self) -> Result<(), SessionError> {
        let mut all = self.analysis.spans().to_vec();
        for e in &self.estimates.stops {
            if let Some(pose) = e.pose {
                let (first, last) = (e.stop.first, e.stop.last);
                all.retain(|s| (s.first, s.last) != (first, last));
                all.push(PoseSpan { first, last, pose });
            }
        }
        self.reanalyse(self.analysis.scope(), all)
    }

    /// Sets stop `k`'s pose (0-based) by hand: nudged on the map or typed. It is in use at once.
    pub fn set_stop_pose(&mut self, k: usize, pose: Pose) -> Result<(), SessionError> {
        let s = self.estimates.stops.get(k).ok_or(ProposalError::NoSuchStop(k + 1))?.stop;
        self.set_pose(PoseSpan { first: s.first, last: s.last, pose })
    }

    /// Moves stop `k` (0-based) by `(dx, dy)` cm from where it is drawn (a drag on the map),
    /// keeping its heading; it is in use at once.
    pub fn nudge_stop(&mut self, k: usize, dx: f64, dy: f64) -> Result<(), SessionError> {
        let p = self.stop_pose(k).ok_or(ProposalError::NothingToAccept(k + 1))?;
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
        let residual = self.estimates.stops.get(k).and_then(|e| e.residual_cm).unwrap_or(0.0) as f32;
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
        let mut out = Vec::new();
        for (k, e) in self.estimates.stops.iter().enumerate() {
            let used = self.stop_in_use(k).is_some();
            out.push(StopRow {
                stop: k + 1,
                said: e.said[usize::from(used)].clone(),
                hint: e.details.clone(),
                acceptable: e.placed && !used,
                in_use: used,
            });
        }
        out
    }
}

#[cfg(test)]
mod tests;
