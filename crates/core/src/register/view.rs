//! Where a placed stop could have seen a landmark: within its sweep (short of the ends, where
//! arcs are cut) and within its reach.
//!
//! Why it matters: a stop's landmark that no earlier stop could have seen is new, not a
//! disagreement. At the far end of a symmetric room, the wall behind the near end is new under
//! the true placement and "matches" under the placement that says the rig never moved; counted
//! plainly, the liar would win by one. Counting each placement's agreement against only what
//! the map could have shown keeps the two even, and the stop is reported ambiguous.

use crate::geometry::Point;
use crate::pose::Pose;

/// A placed stop's field of view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Where it stood.
    pub pose: Pose,
    /// The rig-frame bearings it swept usefully, degrees (-180 to 180), low to high.
    pub from_deg: f64,
    /// See `from_deg`.
    pub to_deg: f64,
    /// Its farthest echo, cm.
    pub reach_cm: f64,
}

impl View {
    /// True when a landmark at `p` (world frame) lay in this view.
    pub fn sees(&self, p: Point) -> bool {
        let (s, c) = crate::geometry::sin_cos_deg(self.pose.heading_deg);
        let (dx, dy) = (p.x - self.pose.x, p.y - self.pose.y);
        let (x, y) = (c * dx + s * dy, -s * dx + c * dy);
        let bearing = libm::atan2(y, x).to_degrees();
        (self.from_deg..=self.to_deg).contains(&bearing) && crate::geometry::length(x, y) <= self.reach_cm
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sees_ahead_within_reach_only() {
        let v =
            View { pose: Pose { x: 100.0, y: 0.0, heading_deg: 90.0 }, from_deg: 2.0, to_deg: 178.0, reach_cm: 300.0 };
        // Turned a quarter: its 90° points along world 180° (−x).
        assert!(v.sees(Point::new(0.0, 0.0)));
        assert!(!v.sees(Point::new(200.0, 0.0)), "behind it");
        assert!(!v.sees(Point::new(-250.0, 0.0)), "beyond its reach");
        assert!(!v.sees(Point::new(100.0, 50.0)), "at the sweep's end (bearing 0°)");
    }
}
