//! An analysis's sweeps as the memory's input, and replaying them.
//!
//! The page and the CLI both build each sweep's [`SweepInput`] here from the same
//! [`crate::analysis::Group`] — the shown clusters as detections, every particle and
//! no-echo bearing as a reading — so they feed the memory the same numbers. Replaying from the
//! first sweep is how the page's timeline rewinds: the memory is deterministic.
//!
//! Time: a reading's time is `(index + 1) × reading_s`, the rig's settle time per reading (our
//! firmware says it in its hello line; the simulator's clock is the same). A cluster's time is
//! its members' mean; a moving object is predicted to it.

use super::memory::ObjectMemory;
use super::{Detection, Ray, SweepInput, TrackParams};
use crate::analysis::{Analysis, Group, SweepLabel};
use crate::geometry::{rem_360, Point};

/// The rig's clock: how far apart readings are.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Seconds per reading.
    pub reading_s: f64,
}

impl Clock {
    /// The firmware's and the simulator's default: 30 ms a reading (a 181-reading sweep in 5.4 s).
    pub const DEFAULT: Clock = Clock { reading_s: 0.030 };

    /// The clock our firmware's hello line states (`settle_ms=30`), if it states one.
    pub fn from_hello(hello: &str) -> Option<Clock> {
        let v = hello.split(',').find_map(|f| f.trim().strip_prefix("settle_ms="))?;
        // The core's reader: the page's keeps std's float parser out of its module.
        let ms = crate::numfmt::parse_f64(v.trim())?;
        (ms.is_finite() && ms > 0.0).then_some(Clock { reading_s: ms / 1000.0 })
    }

    /// The time of reading `index` (0-based), s.
    pub fn at(&self, index: usize) -> f64 {
        (index as f64 + 1.0) * self.reading_s
    }
}

/// Sweep `group` (the analysis's `index`-th, seen from vantage point `vantage`) as input.
pub fn sweep_input(group: &Group, index: usize, vantage: u32, clock: Clock) -> SweepInput {
    let mut input = unsorted_input(group, index, vantage, clock);
    input.sort_rays();
    input
}

/// [`sweep_input`] before its rays are sorted: what the page makes and posts to its objects
/// worker (`wire`), which sorts them (the sort stays out of the page's module).
pub fn unsorted_input(group: &Group, index: usize, vantage: u32, clock: Clock) -> SweepInput {
    let origin = Point::new(group.pose.x, group.pose.y);
    // Plain loops: the page's module carries this, and iterator adapters cost it more.
    let mut detections = Vec::new();
    for c in group.clusters.iter().filter(|c| c.shown) {
        let n = c.members.len().max(1) as f64;
        let t = c.members.iter().map(|&k| clock.at(group.particles[k as usize].reading as usize)).sum::<f64>() / n;
        detections.push(Detection { pos: c.centroid, weight: c.weight, t_s: t, cluster: c.id });
    }
    let mut rays = Vec::with_capacity(group.particles.len());
    for p in &group.particles {
        let q = p.pos();
        let rel = Point::new(q.x - origin.x, q.y - origin.y);
        rays.push(Ray { bearing_deg: rel.bearing_deg(), range_cm: Some(rel.range()) });
    }
    for b in group.no_echo_bearings.iter() {
        // `rem_euclid(360.0)` to the bit, by the remainder without a float `%` (see `rem_360`).
        let r = rem_360(f64::from(b));
        rays.push(Ray { bearing_deg: if r < 0.0 { r + 360.0 } else { r }, range_cm: None });
    }
    let mid = group.first_reading + group.readings.saturating_sub(1) / 2;
    SweepInput { index, vantage, origin, t_s: clock.at(mid), detections, rays }
}

impl SweepInput {
    /// Sorts the rays by bearing, as [`super::ObjectMemory::update`] wants them. Unstable: rays
    /// of one bearing are looked at together (`evidence::look`), in any order.
    pub fn sort_rays(&mut self) {
        self.rays.sort_unstable_by(|a, b| a.bearing_deg.total_cmp(&b.bearing_deg));
    }
}

/// The index of the vantage point `group` was seen from, among `analysis`'s distinct poses.
pub fn vantage_of(analysis: &Analysis, group: &Group) -> u32 {
    analysis.vantages().iter().position(|v| *v == group.pose).unwrap_or(0) as u32
}

/// Feeds every sweep of `analysis` (clustered per sweep) to a new memory, calling `each` after
/// each sweep with its index and the memory. Accumulated groups (`--all`, a range) are not
/// sweeps and are skipped.
pub fn replay(
    analysis: &Analysis,
    params: TrackParams,
    clock: Clock,
    mut each: impl FnMut(usize, &ObjectMemory),
) -> ObjectMemory {
    let mut memory = ObjectMemory::new(params);
    for g in analysis.groups() {
        let SweepLabel::Index(index) = g.sweep else { continue };
        memory.update(&sweep_input(g, index, vantage_of(analysis, g), clock));
        each(index, &memory);
    }
    memory
}
