//! The memory's exports: one CSV row per object per sweep, and the JSON document (the rows and
//! the final objects with their trails).
//!
//! `sonarmap track` prints these and the page offers them as downloads, so both write the same
//! bytes for the same sweeps. The JSON is plain structs (no value type built at run time): their
//! fields are in alphabetical order, the order the CLI's first JSON (a map) printed them in.

use super::{Clock, TrackParams, TrackedObject};
use crate::numfmt::fmt_num;

/// The CSV header (one line, no newline).
pub const CSV_HEADER: &str = "sweep,object,x_cm,y_cm,certainty,state,speed_cm_s,heading_deg,moving,sightings,vantage_points,first_seen,last_seen,cluster";

/// Appends object `o`'s row after sweep `sweep` (0-based) to `out`: numbers to at most 3
/// decimals, the heading only for a moving object (a still one's velocity is noise).
pub fn csv_row(out: &mut String, sweep: usize, o: &TrackedObject) {
    let p = o.position();
    let cluster = o.cluster.map(|c| c.to_string()).unwrap_or_default();
    let heading = if o.moving() { fmt_num(o.heading_deg(), 3) } else { String::new() };
    let fields = [
        (sweep + 1).to_string(),
        o.id.to_string(),
        fmt_num(p.x, 3),
        fmt_num(p.y, 3),
        fmt_num(o.certainty, 3),
        o.state.name().to_string(),
        fmt_num(o.speed(), 3),
        heading,
        o.moving().to_string(),
        o.sightings.to_string(),
        o.vantages.len().to_string(),
        (o.first_sweep + 1).to_string(),
        (o.last_sweep + 1).to_string(),
        cluster,
    ];
    out.push_str(&fields.join(","));
    out.push('\n');
}

/// One object after one sweep, as JSON (the CSV's columns, with the times of first and last
/// sighting; the final objects also carry their trail).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ObjectRecord {
    /// The certainty.
    pub certainty: f64,
    /// The sweep's cluster it took (its id), if any.
    pub cluster: Option<u32>,
    /// The first sweep that saw it, 1-based.
    pub first_seen: usize,
    /// When it was first seen, s.
    pub first_seen_s: f64,
    /// Its heading, degrees, if it moves.
    pub heading_deg: Option<f64>,
    /// The latest sweep that saw it, 1-based.
    pub last_seen: usize,
    /// When it was last seen, s.
    pub last_seen_s: f64,
    /// Whether it moves.
    pub moving: bool,
    /// Its id.
    pub object: u32,
    /// Sweeps that saw it.
    pub sightings: u32,
    /// Its speed, cm/s.
    pub speed_cm_s: f64,
    /// Its state.
    pub state: super::ObjectState,
    /// The sweep after which it is reported, 1-based.
    pub sweep: usize,
    /// Its shown positions at its latest sightings (the final objects only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trail: Option<Vec<[f64; 2]>>,
    /// The vantage points that saw it.
    pub vantage_points: usize,
    /// Its position, cm.
    pub x_cm: f64,
    /// Its position, cm.
    pub y_cm: f64,
}

impl ObjectRecord {
    /// Object `o` after sweep `sweep` (0-based); with its trail when `trail`.
    pub fn of(sweep: usize, o: &TrackedObject, trail: bool) -> Self {
        let p = o.position();
        ObjectRecord {
            certainty: o.certainty,
            cluster: o.cluster,
            first_seen: o.first_sweep + 1,
            first_seen_s: o.first_t_s,
            heading_deg: o.moving().then(|| o.heading_deg()),
            last_seen: o.last_sweep + 1,
            last_seen_s: o.last_t_s,
            moving: o.moving(),
            object: o.id,
            sightings: o.sightings,
            speed_cm_s: o.speed(),
            state: o.state,
            sweep: sweep + 1,
            trail: trail.then(|| o.trail.iter().map(|q| [q.x, q.y]).collect()),
            vantage_points: o.vantages.len(),
            x_cm: p.x,
            y_cm: p.y,
        }
    }
}

/// The JSON document of a replay.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TrackJson<'a> {
    /// The gate's beam width, degrees.
    pub beam_width_deg: f64,
    /// The sensor's reach, cm.
    pub max_range_cm: f64,
    /// The objects after the last sweep, with their trails.
    pub objects: Vec<ObjectRecord>,
    /// The clock, ms per reading.
    pub reading_ms: f64,
    /// One record per object per sweep.
    pub rows: Vec<ObjectRecord>,
    /// The source's name.
    pub source: &'a str,
    /// The sweeps the source had.
    pub sweeps: usize,
}

impl<'a> TrackJson<'a> {
    /// An empty document of `source`'s replay with `params` and `clock`.
    pub fn new(source: &'a str, params: TrackParams, clock: Clock, sweeps: usize) -> Self {
        TrackJson {
            beam_width_deg: params.beam_width_deg,
            max_range_cm: params.max_range_cm,
            objects: Vec::new(),
            reading_ms: clock.reading_s * 1000.0,
            rows: Vec::new(),
            source,
            sweeps,
        }
    }
}
