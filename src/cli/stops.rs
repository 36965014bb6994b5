//! `analyze --estimate-poses`: the stops found (given or marked), each one's pose estimated by the
//! core, the outcome told on standard error and listed in the JSON export.

use std::io::Write;

use super::args::AnalyzeArgs;
use sonarmap_core::decode::Format;
use sonarmap_core::log::Log;
use sonarmap_core::numfmt::fmt_num;
use sonarmap_core::register::stops::StopJson;
use sonarmap_core::register::{estimate_poses, Outcome, Settings, Stop, StopEstimate, StopOutcome};

/// The stops of `a`'s log placed one after another; on failure, the exit code and the message.
pub fn estimate(a: &AnalyzeArgs, log: &Log) -> Result<Vec<StopEstimate>, (u8, String)> {
    if log.format == Some(Format::Cartesian) {
        return Err((2, "--estimate-poses needs sweeps (angle,distance readings); this file holds x,y points".into()));
    }
    let sweeps = log.sweeps_from(0);
    let stops = if a.stops.is_empty() {
        let starts: Vec<usize> = sweeps.iter().map(|s| s.start).collect();
        Stop::from_marks(&log.stops, &starts)
    } else {
        a.stops.clone()
    };
    if stops.is_empty() {
        return Err((
            2,
            "--estimate-poses needs to know where the rig stood still: give the stops as sweep ranges \
             (--stops 1-2,3-4) or put a #stop line in the log each time the rig is moved"
                .into(),
        ));
    }
    if let Some(s) = stops.iter().find(|s| s.last > sweeps.len()) {
        return Err((2, format!("--stops: stop {}-{} goes past the log's {} sweeps", s.first, s.last, sweeps.len())));
    }
    estimate_poses(log, &stops, a.params, &Settings::default()).map_err(|e| (2, e.to_string()))
}

/// One line on `err` for each stop: where it was placed, or why not.
pub fn report(estimates: &[StopEstimate], err: &mut dyn Write) {
    let pose = |p: &sonarmap_core::pose::Pose| {
        format!("{},{},{}", fmt_num(p.x, 1), fmt_num(p.y, 1), fmt_num(p.heading_deg, 1))
    };
    for (k, e) in estimates.iter().enumerate() {
        let at = format!("stop {} (sweeps {}-{}, {} landmarks)", k + 1, e.stop.first, e.stop.last, e.landmarks.len());
        let line = match &e.outcome {
            StopOutcome::World(p) => format!("{at}: the world frame, at {}", pose(p)),
            StopOutcome::Registered(Outcome::Placed(f)) => format!(
                "{at}: placed at {} (x,y cm, heading °) on {} landmarks, residual {} cm",
                pose(&f.pose),
                f.matches.len(),
                fmt_num(f.residual_cm, 2)
            ),
            StopOutcome::Registered(Outcome::NotEnoughLandmarks { usable }) => format!(
                "{at}: not enough landmarks (at most {usable} agree with the map: too few to tell from \
                 a chance alignment); it keeps the log's pose: set one with --pose"
            ),
            StopOutcome::Registered(Outcome::Ambiguous { best, rival }) => format!(
                "{at}: ambiguous: it fits at {} and at {} as well (a symmetric layout); \
                 it keeps the log's pose: set one with --pose",
                pose(&best.pose),
                pose(&rival.pose)
            ),
        };
        let _ = writeln!(err, "sonarmap: {line}");
    }
}

/// The stops as the JSON export's `vantage_points`.
pub fn to_json(estimates: &[StopEstimate]) -> Vec<StopJson> {
    estimates.iter().enumerate().map(|(k, e)| e.to_json(k)).collect()
}
