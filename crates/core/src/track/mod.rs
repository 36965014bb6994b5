//! Object memory across sweeps: the same can keeps its name, its certainty climbs with every
//! view, a person walking past is one moving thing with a speed, and what is no longer there
//! fades out.
//!
//! Clustering gives each sweep's objects afresh (cluster 3 of sweep 7 has nothing to do with
//! cluster 3 of sweep 8). [`ObjectMemory`] is fed one sweep at a time — its shown clusters as
//! [`Detection`]s and its readings as [`Ray`]s, in the world frame — and keeps the objects.
//! It is sans-IO and deterministic: the CLI, the page and a replay after the timeline rewinds
//! get the same ids and numbers from the same sweeps. Each update costs the assignment on the
//! small matrix of known objects by the sweep's clusters (cubic in their number, which is the
//! room's objects: tens), one binary search per unmatched object in the sweep's readings, and a
//! pairwise check of the still objects for twins; nothing grows with the sweeps gone by.
//!
//! | module | job |
//! |---|---|
//! | [`assign`] | the optimal (global) assignment of detections to objects |
//! | [`filter`] | the constant-velocity Kalman filter: prediction and update |
//! | [`gate`] | the sonar's uncertainty at a range and bearing; the Mahalanobis gate |
//! | [`evidence`] | negative evidence: a sweep that looked and heard nothing there |
//! | [`memory`] | the objects, their ids, certainty, states and the update rule |
//! | [`input`] | an analysis's sweeps as the memory's input, and replaying them |
//! | [`report`] | the exports: a CSV row per object per sweep, the JSON document |
//! | [`wire`] | the input and the objects as flat lists of numbers (page ↔ objects worker) |

pub mod assign;
pub mod evidence;
pub mod filter;
pub mod gate;
pub mod input;
pub mod memory;
pub mod report;
pub mod wire;

#[cfg(test)]
mod tests;

pub use input::{replay, sweep_input, unsorted_input, vantage_of, Clock};
pub use memory::{ObjectMemory, ObjectState, TrackedObject};

use crate::geometry::Point;

/// One shown cluster of a sweep, as the memory sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Detection {
    /// The cluster's estimate (the chosen estimator's), world frame, cm.
    pub pos: Point,
    /// Its particles: the paper's certainty of this one view.
    pub weight: usize,
    /// When its readings were taken (their mean), s.
    pub t_s: f64,
    /// The cluster's id in its sweep (1-based), to say which cluster each object took.
    pub cluster: u32,
}

/// One reading of a sweep: its world bearing and what it heard.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// World bearing, degrees in `[0, 360)`.
    pub bearing_deg: f64,
    /// The range heard from the vantage point, cm; `None` for no echo.
    pub range_cm: Option<f64>,
}

/// One sweep, ready for [`ObjectMemory::update`].
#[derive(Clone, Debug, PartialEq)]
pub struct SweepInput {
    /// The sweep's index (0-based).
    pub index: usize,
    /// Its vantage point's index (the analysis's).
    pub vantage: u32,
    /// Where the sensor stood, world frame.
    pub origin: Point,
    /// The sweep's middle time, s.
    pub t_s: f64,
    /// The shown clusters.
    pub detections: Vec<Detection>,
    /// Every reading, sorted by bearing.
    pub rays: Vec<Ray>,
}

/// The memory's settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackParams {
    /// The sonar's full beam width, degrees (the clustering's).
    pub beam_width_deg: f64,
    /// The sensor's reach, cm: an object beyond it cannot be missed.
    pub max_range_cm: f64,
}

impl Default for TrackParams {
    fn default() -> Self {
        TrackParams { beam_width_deg: 15.0, max_range_cm: 400.0 }
    }
}
