//! The pose search's half of "Estimate poses", run by the page's worker (`www/worker.js`, the
//! worker's module: the page's download leaves all of it out): the log opened from the bytes
//! the page opened, with its decoder settings ([`answer`]), its stops found ([`find_stops`]:
//! its `#stop` records, else the poses set by hand the page sends), each one clustered and
//! placed by the core's [`estimate_poses`] with the page's parameters (what `sonarmap analyze
//! --estimate-poses` runs on the same bytes, so the page and the CLI agree to the bit), and each
//! stop's result in numbers and in the words of the page's list, which the page keeps as they
//! come ([`Session::take_estimates`](super::Session::take_estimates)).
//!
//! Why the bytes and not the stops' landmarks: finding the stops and clustering each one would
//! have cost the page's download 2 kB gzipped more than posting what it already holds; the
//! worker decodes the log again in a few milliseconds a megabyte, off the page's thread.
//!
//! The numbers of a stop ([`NUMBERS`]): its first and last sweep, 1 when it was placed (else
//! 0), its pose (x, y, heading) and the placement's residual (`NaN` where there is none). Its
//! words ([`WORDS`]): what became of it while only proposed and once a pose is in use for its
//! sweeps, each with what to do about it, and its estimated pose, residual and landmarks.

use sonarmap_core::cluster::Params;
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::log::Log;
use sonarmap_core::numfmt::fmt_num;
use sonarmap_core::pose::{Pose, PoseSpan};
use sonarmap_core::register::{estimate_poses, Outcome, Settings, StopEstimate, StopOutcome};

use super::{find_stops, pose_text};
use crate::source::Source;

/// Numbers per stop in an answer.
pub const NUMBERS: usize = 7;
/// Words per stop in an answer.
pub const WORDS: usize = 3;

/// The search's answer: each stop's estimate, in stop order.
#[derive(Clone, Debug, PartialEq)]
pub struct Answer {
    /// What became of each stop.
    pub estimates: Vec<StopEstimate>,
}

/// Numbers per pose set by hand in a request: first and last sweep, x, y, heading.
pub const SPAN_NUMBERS: usize = 5;

/// Opens `bytes` (a file named `name`, or a recording) with the decoder settings `decoder` and
/// estimates its stops' poses ([`estimate`]) with the poses set by hand `spans` ([`SPAN_NUMBERS`]
/// a pose) and the clustering parameters `params` (both as the page's settings write them);
/// the error is a message for the page's message line.
pub fn answer(bytes: &[u8], name: &str, decoder: &str, params: &str, spans: &[f64]) -> Result<Answer, String> {
    let decoder = DecoderConfig::from_words(decoder).map_err(|e| e.to_string())?;
    let params = Params::from_words(params).map_err(|e| e.to_string())?;
    let source = Source::open(name, bytes, decoder).map_err(|e| e.to_string())?;
    let spans: Vec<PoseSpan> = spans
        .chunks_exact(SPAN_NUMBERS)
        .map(|s| PoseSpan {
            first: s[0] as usize,
            last: s[1] as usize,
            pose: Pose { x: s[2], y: s[3], heading_deg: s[4] },
        })
        .collect();
    estimate(source.log(), &spans, params)
}

/// `log`'s stops ([`find_stops`] with `spans`) placed with `params` and the default tolerances.
pub fn estimate(log: &Log, spans: &[PoseSpan], params: Params) -> Result<Answer, String> {
    let stops = find_stops(log, spans).map_err(|e| e.to_string())?;
    let estimates = estimate_poses(log, &stops, params, &Settings::default()).map_err(|e| e.to_string())?;
    Ok(Answer { estimates })
}

impl Answer {
    /// The stops' numbers, [`NUMBERS`] a stop (see the module docs).
    pub fn numbers(&self) -> Vec<f64> {
        let mut out = Vec::with_capacity(NUMBERS * self.estimates.len());
        for e in &self.estimates {
            let p = e.pose().map_or([f64::NAN; 3], |p| [p.x, p.y, p.heading_deg]);
            let (placed, residual) = match &e.outcome {
                StopOutcome::Registered(Outcome::Placed(f)) => (1.0, f.residual_cm),
                _ => (0.0, f64::NAN),
            };
            out.extend([e.stop.first as f64, e.stop.last as f64, placed]);
            out.extend(p.into_iter().chain([residual]));
        }
        out
    }

    /// The stops' words, [`WORDS`] a stop (see the module docs).
    pub fn words(&self) -> Vec<String> {
        self.estimates.iter().enumerate().flat_map(|(k, e)| words(k, e)).collect()
    }
}

/// Stop `k`'s words (0-based).
fn words(k: usize, e: &StopEstimate) -> [String; WORDS] {
    let head = format!("Stop {} (sweeps {}–{}): ", k + 1, e.stop.first, e.stop.last);
    let hand = format!("set its pose above (sweeps {}–{}) or drag it on the map", e.stop.first, e.stop.last);
    let landmarks = e.landmarks.len();
    let (proposed, used, details) = match &e.outcome {
        StopOutcome::World(_) => {
            let world = "the world frame: the map is drawn from here".to_string();
            (world.clone(), world, format!("{landmarks} landmarks"))
        }
        StopOutcome::Registered(Outcome::Placed(f)) => (
            "placed: press Accept to fuse its sweeps here".to_string(),
            "placed, and in use on the map (the pose in use is listed above)".to_string(),
            format!("residual {} cm · {landmarks} ({} matched) landmarks", fmt_num(f.residual_cm, 2), f.support()),
        ),
        StopOutcome::Registered(refused) => {
            let why = match refused {
                Outcome::NotEnoughLandmarks { usable } => format!(
                    "not enough landmarks: only {usable} of its {landmarks} objects line up with the map, and so \
                     few could line up by chance. Not fused: {hand}, or record this stop with more fixed objects \
                     in view that an earlier stop saw too"
                ),
                Outcome::Ambiguous { best, rival } => format!(
                    "ambiguous: it fits as well at {} as at {} (the room looks the same both ways). Not fused: \
                     {hand}, or add an object that breaks the symmetry and record again",
                    pose_text(&best.pose),
                    pose_text(&rival.pose)
                ),
                Outcome::Placed(_) => String::new(),
            };
            let used = format!("{why}. In use: the pose set by hand (listed above)");
            (why, used, format!("{landmarks} landmarks"))
        }
    };
    let at = e.pose().map(|p| format!("at {} · ", pose_text(&p))).unwrap_or_default();
    [head.clone() + &proposed, head + &used, format!(" · {at}{details} ")]
}
