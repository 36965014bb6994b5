//! Vantage points: where the rig stood, and moving its sweeps into one world frame.
//!
//! A pose is the rig's position (x, y in cm) and heading in the world: the world bearing of the
//! rig's own 0° axis, degrees counter-clockwise. A rig-frame point p lands at
//! `R(heading)·p + (x, y)`. A log can carry poses as `#pose,x,y,heading` records (each applies
//! to the sweeps that start after it), and the page or the CLI can set a pose for a range of
//! sweeps ("the rig stood here for sweeps 1–12"), which wins over the log's.

use crate::geometry::Point;

/// Where the rig stood.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// World x of the sensor, cm.
    pub x: f64,
    /// World y of the sensor, cm.
    pub y: f64,
    /// World bearing of the rig's 0° axis, degrees counter-clockwise.
    pub heading_deg: f64,
}

impl Pose {
    /// The rig at the world origin facing the world's way (the identity).
    pub const ORIGIN: Pose = Pose { x: 0.0, y: 0.0, heading_deg: 0.0 };

    /// A rig-frame point in the world frame.
    pub fn to_world(&self, p: Point) -> Point {
        self.placer().place(p)
    }

    /// The pose's turn worked out once, for placing many points (as [`Self::to_world`] does,
    /// to the same bits).
    pub fn placer(&self) -> Placer {
        let (s, c) = crate::geometry::sin_cos_deg(self.heading_deg);
        Placer { x: self.x, y: self.y, s, c }
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.heading_deg.is_finite()
    }

    /// Parses `x,y,heading` (cm, cm, degrees).
    pub fn parse(s: &str) -> Option<Pose> {
        let v: Vec<f64> =
            s.split(',').map(|f| f.trim().parse::<f64>().ok().filter(|v| v.is_finite())).collect::<Option<_>>()?;
        match v.as_slice() {
            [x, y, h] => Some(Pose { x: *x, y: *y, heading_deg: *h }),
            _ => None,
        }
    }
}

/// A [`Pose`] with its sine and cosine worked out: [`Pose::placer`].
#[derive(Clone, Copy, Debug)]
pub struct Placer {
    x: f64,
    y: f64,
    s: f64,
    c: f64,
}

impl Placer {
    /// A rig-frame point in the world frame.
    pub fn place(&self, p: Point) -> Point {
        Point::new(self.x + self.c * p.x - self.s * p.y, self.y + self.s * p.x + self.c * p.y)
    }
}

/// True for the text of a `#stop` record (`#stop`, or `#stop,` and a note): the rig was moved
/// and the sweeps that follow are a new stop, its pose unknown (see `crate::register`).
pub fn is_stop_mark(comment: &str) -> bool {
    let head = comment.split(',').next().unwrap_or("");
    head.trim() == "stop"
}

/// A pose set by hand for sweeps `first..=last` (1-based, as shown).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PoseSpan {
    /// First sweep, 1-based.
    pub first: usize,
    /// Last sweep, 1-based, inclusive.
    pub last: usize,
    /// The pose.
    pub pose: Pose,
}

impl PoseSpan {
    /// Parses `FIRST-LAST:x,y,heading` or `N:x,y,heading` (the CLI's `--pose`).
    pub fn parse(s: &str) -> Option<PoseSpan> {
        let (range, pose) = s.split_once(':')?;
        let (first, last) = match range.split_once('-') {
            Some((a, b)) => (a.trim().parse().ok()?, b.trim().parse().ok()?),
            None => {
                let n = range.trim().parse().ok()?;
                (n, n)
            }
        };
        (first >= 1 && last >= first).then_some(())?;
        Some(PoseSpan { first, last, pose: Pose::parse(pose)? })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stop_records_are_recognised() {
        assert!(is_stop_mark("stop") && is_stop_mark("stop,by the door") && is_stop_mark(" stop "));
        assert!(!is_stop_mark("stopped") && !is_stop_mark("a stop") && !is_stop_mark(""));
    }

    #[test]
    fn transforms_points_into_the_world() {
        let p = Pose { x: 100.0, y: 50.0, heading_deg: 90.0 };
        let w = p.to_world(Point::new(10.0, 0.0));
        assert!((w.x - 100.0).abs() < 1e-9 && (w.y - 60.0).abs() < 1e-9);
        assert_eq!(Pose::ORIGIN.to_world(Point::new(3.0, 4.0)), Point::new(3.0, 4.0));
    }

    #[test]
    fn parses_spans() {
        assert_eq!(
            PoseSpan::parse("1-12:100,0,90"),
            Some(PoseSpan { first: 1, last: 12, pose: Pose { x: 100.0, y: 0.0, heading_deg: 90.0 } })
        );
        assert_eq!(PoseSpan::parse("3:0,0,0").map(|p| (p.first, p.last)), Some((3, 3)));
        assert_eq!(PoseSpan::parse("5-2:0,0,0"), None);
        assert_eq!(PoseSpan::parse("0:0,0,0"), None);
        assert_eq!(PoseSpan::parse("1:0,0"), None);
        assert_eq!(PoseSpan::parse("1:0,nan,0"), None);
    }
}
