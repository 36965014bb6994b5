//! What a stop heard as empty: a placement must not put a fixed thing where a stop's beam went
//! past it.
//!
//! Why: the searches check that a placement's landmarks agree, not that it explains what the
//! stops measured. A sonar reading of r cm at bearing b says the beam met nothing nearer than r
//! (the sensor times the first echo, and a face met too steeply still hides what is behind it).
//! So a fixed object that a placement puts well inside a stop's readings, in the middle of its
//! beam, is a contradiction: either the object was not there then (it moved: a person walking
//! off) or the placement is wrong. The two cannot be told apart from the one placement, and a
//! placement that needs either is a guess: it is refused. With the corridor's person walking,
//! a stop turned half round on two jambs and two walls laid its other points where the first
//! stop had looked straight past (seeds 52 and 69 at 2 cm/s; seed 47 at 5 cm/s on points).
//!
//! Conservative by construction: an object is only contradicted when every reading of the
//! stop within [`WINDOW_DEG`] of its bearing (at least [`MIN_READINGS`]) read beyond it by more
//! than [`MARGIN_CM`]; a reading with no echo says nothing (a dropout, or a face glancing the
//! sound away), and one reading short (the object, or anything nearer) clears it. Not modelled:
//! multipath, which a real rig hears as a long reading past a wall met steeply.

use crate::geometry::Point;
use crate::pose::Pose;

/// A stop's readings with an echo, as rig-frame bearings and ranges, where it stood.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct FreeSpace {
    /// Where the stop stood (the rig frame's place in the world).
    pub pose: Pose,
    /// (bearing in degrees, −180 to 180; range in cm), by bearing.
    rays: Vec<(f64, f64)>,
}

/// An object at most this far off a reading's bearing lies well inside its beam (the HC-SR04's
/// is about 15° wide: half of it, less a landmark's bearing error of a few degrees), degrees.
pub const WINDOW_DEG: f64 = 3.0;

/// The fewest readings in the window that must all read beyond an object to contradict it.
pub const MIN_READINGS: usize = 2;

/// How far beyond an object every reading in the window must read to contradict it, cm: the
/// search's gate (an estimate good to a few centimetres, a round object's near face).
pub const MARGIN_CM: f64 = 12.0;

impl FreeSpace {
    /// The free space of echoes `echoes` (rig frame) heard from `pose`.
    pub fn new(pose: Pose, echoes: impl Iterator<Item = Point>) -> FreeSpace {
        let mut rays: Vec<(f64, f64)> = echoes.map(|p| (libm::atan2(p.y, p.x).to_degrees(), p.range())).collect();
        rays.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        FreeSpace { pose, rays }
    }

    /// The same readings heard from `pose`.
    pub fn at(&self, pose: Pose) -> FreeSpace {
        FreeSpace { pose, rays: self.rays.clone() }
    }

    /// True when a fixed object at `p` (world) contradicts these readings: every one within
    /// [`WINDOW_DEG`] of its bearing, at least [`MIN_READINGS`], read beyond it by more than
    /// [`MARGIN_CM`] (see the module docs).
    pub fn contradicts(&self, p: Point) -> bool {
        let (s, c) = crate::geometry::sin_cos_deg(self.pose.heading_deg);
        let (dx, dy) = (p.x - self.pose.x, p.y - self.pose.y);
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        let (bearing, range) = (libm::atan2(y, x).to_degrees(), crate::geometry::length(x, y));
        let from = self.rays.partition_point(|r| r.0 < bearing - WINDOW_DEG);
        let window = self.rays[from..].iter().take_while(|r| r.0 <= bearing + WINDOW_DEG);
        let (mut n, mut beyond) = (0, true);
        for &(_, r) in window {
            n += 1;
            beyond &= r > range + MARGIN_CM;
        }
        n >= MIN_READINGS && beyond
    }
}

impl FreeSpace {
    /// True when the stop may have heard `p` (its own rig frame) in a side lobe: it heard
    /// something at that range (within `gate` cm) a side lobe's angle round
    /// ([`SIDE_LOBE_FROM_DEG`] to [`SIDE_LOBE_TO_DEG`]), which a reading there would have put on
    /// the servo's bearing, where `p` is. Such a point is no evidence against a placement.
    pub fn side_lobe_echo(&self, p: Point, gate: f64) -> bool {
        let (bearing, range) = (libm::atan2(p.y, p.x).to_degrees(), p.range());
        self.rays.iter().any(|&(b, r)| {
            let off = super::line::turn(b, bearing).abs();
            (SIDE_LOBE_FROM_DEG..=SIDE_LOBE_TO_DEG).contains(&off) && (r - range).abs() <= gate
        })
    }
}

/// Where an HC-SR04's side lobes hear, degrees off its axis: its weaker lobes near ±20–30°,
/// widened by half the beam.
pub const SIDE_LOBE_FROM_DEG: f64 = 15.0;

/// See [`SIDE_LOBE_FROM_DEG`].
pub const SIDE_LOBE_TO_DEG: f64 = 37.5;

#[cfg(test)]
mod tests {
    use super::*;

    fn ray(bearing_deg: f64, range: f64) -> Point {
        let (s, c) = crate::geometry::sin_cos_deg(bearing_deg);
        Point::new(c * range, s * range)
    }

    #[test]
    fn an_object_inside_every_reading_near_its_bearing_is_contradicted() {
        // A sweep straight ahead reading 300 cm every degree, one dropout's worth of nothing.
        let free = FreeSpace::new(Pose::ORIGIN, (80..=100).map(|b| ray(b as f64, 300.0)));
        assert!(free.contradicts(Point::new(0.0, 200.0)), "100 cm inside the readings");
        assert!(!free.contradicts(Point::new(0.0, 295.0)), "where they echoed");
        assert!(!free.contradicts(Point::new(0.0, 350.0)), "beyond them: hidden");
        assert!(!free.contradicts(Point::new(200.0, 0.0)), "nothing read that way");
        // Turned a quarter and moved: the same readings point along world −x.
        let moved = free.at(Pose { x: 100.0, y: 0.0, heading_deg: 90.0 });
        assert!(moved.contradicts(Point::new(-100.0, 0.0)));
        assert!(!moved.contradicts(Point::new(100.0, 200.0)));
    }

    #[test]
    fn one_short_reading_in_the_window_clears_it() {
        // An object heard in one reading only (its arc, or anything nearer) is not contradicted.
        let mut echoes: Vec<Point> = (80..=100).map(|b| ray(b as f64, 300.0)).collect();
        echoes.push(ray(91.0, 198.0));
        let free = FreeSpace::new(Pose::ORIGIN, echoes.into_iter());
        assert!(!free.contradicts(Point::new(0.0, 200.0)));
        // A single long reading is not enough to say the beam went past.
        let lone = FreeSpace::new(Pose::ORIGIN, [ray(90.0, 300.0)].into_iter());
        assert!(!lone.contradicts(Point::new(0.0, 200.0)));
    }
}
