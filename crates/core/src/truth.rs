//! Ground truth: how a simulated scene's true objects compare with the clusters found.
//!
//! In simulation we know where the objects are, so a class can watch the paper's trade-off
//! happen: a larger threshold gives fewer clusters but may merge two objects into one; a higher
//! minimum weight hides uncertain clusters, false ones first. The rules, kept simple enough to
//! say aloud:
//!
//! - The sonar sees surfaces, so an estimate's **error** is its distance to the object's
//!   outline (0 inside it).
//! - An estimate is **at** an object when that distance is at most [`MATCH_CM`]; it is assigned
//!   to the nearest object it is at. One at no object but at a wall is a wall's echo (walls are
//!   real, just not objects to find); one at nothing is a **false** cluster.
//! - An object with two or more estimates assigned is **split**; its error is its nearest one's.
//! - An object with none assigned, but at an estimate assigned to another object, was
//!   **merged** into it (its error is that estimate's); with none at all it was **missed**.

use crate::geometry::Point;

/// How far (cm) an estimate may be from an object's outline and still count as that object's.
/// Occlusion puts a half-hidden object's estimate up to ≈ 12 cm off; a side lobe's ghost of an
/// object lies 20–30° off its bearing (≥ 17 cm at 50 cm), so ghosts count as false clusters.
pub const MATCH_CM: f64 = 15.0;

/// A true object's shape, in the world frame (cm).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A round object: a can, a table leg, a person.
    Round {
        /// Its centre.
        centre: Point,
        /// Its radius.
        radius: f64,
    },
    /// A closed polygon (a box's four corners, in order).
    Polygon(Vec<Point>),
    /// A wall: a segment. Not an object to find; estimates on it are not false.
    Wall(Point, Point),
}

/// One true object of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct TrueObject {
    /// What the panel calls it ("can 1").
    pub label: String,
    /// Where it is (a walking object: where it starts).
    pub shape: Shape,
    /// The walk of a round object that moves (issue 18's people), from its centre at time 0.
    pub walk: Option<Walk>,
}

/// A walk from a round object's centre through `points` at a steady `speed_cm_s`, staying at
/// the last: where a simulated person is at each moment. The simulator walks its objects with
/// it (`sonarmap_sim::walk`, whose scene JSON writes it as `"path"`), so the page's ground truth
/// and the simulated echoes agree.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Walk {
    /// The points walked to in turn, `[x, y]` cm.
    pub points: Vec<[f64; 2]>,
    /// The walking speed, cm/s.
    pub speed_cm_s: f64,
}

impl Walk {
    /// Where an object that started at `start` is at `t_s` seconds, and its velocity then
    /// (cm/s; zero once the walk has ended).
    pub fn state(&self, start: [f64; 2], t_s: f64) -> (Point, Point) {
        let mut left = t_s.max(0.0) * self.speed_cm_s;
        let mut from = Point::new(start[0], start[1]);
        for p in &self.points {
            let to = Point::new(p[0], p[1]);
            let len = from.distance(to);
            if left < len {
                let k = left / len;
                let v = Point::new((to.x - from.x) / len * self.speed_cm_s, (to.y - from.y) / len * self.speed_cm_s);
                return (Point::new(from.x + k * (to.x - from.x), from.y + k * (to.y - from.y)), v);
            }
            left -= len;
            from = to;
        }
        (from, Point::new(0.0, 0.0))
    }

    /// Where an object that started at `start` is at `t_s` seconds.
    pub fn at(&self, start: [f64; 2], t_s: f64) -> Point {
        self.state(start, t_s).0
    }

    /// The velocity at `t_s`, cm/s (zero once the walk has ended).
    pub fn velocity(&self, start: [f64; 2], t_s: f64) -> Point {
        self.state(start, t_s).1
    }
}

impl TrueObject {
    /// Distance (cm) from `p` to the object's outline; 0 inside a round object or a polygon.
    pub fn distance(&self, p: Point) -> f64 {
        match &self.shape {
            Shape::Round { centre, radius } => (p.distance(*centre) - radius).max(0.0),
            Shape::Wall(a, b) => segment_distance(p, *a, *b),
            Shape::Polygon(corners) => {
                if corners.len() >= 3 && inside(p, corners) {
                    return 0.0;
                }
                let n = corners.len();
                (0..n).map(|k| segment_distance(p, corners[k], corners[(k + 1) % n])).fold(f64::INFINITY, f64::min)
            }
        }
    }

    /// True for walls.
    pub fn is_wall(&self) -> bool {
        matches!(self.shape, Shape::Wall(..))
    }

    /// The object as it is `t_s` seconds after the rig started (a walking one moved along its
    /// walk; the rest as they are).
    pub fn at(&self, t_s: f64) -> TrueObject {
        let mut o = self.clone();
        if let (Some(w), Shape::Round { centre, .. }) = (&self.walk, &mut o.shape) {
            *centre = w.at([centre.x, centre.y], t_s);
        }
        o
    }

    /// Its centre `t_s` seconds after the rig started (see [`Self::centre_and_size`]).
    pub fn centre_at(&self, t_s: f64) -> Point {
        match (&self.walk, &self.shape) {
            (Some(w), Shape::Round { centre, .. }) => w.at([centre.x, centre.y], t_s),
            _ => self.centre_and_size().0,
        }
    }

    /// Its centre (a wall's midpoint) and half its largest extent (a radius, half a box's
    /// diagonal, half a wall's length), cm.
    pub fn centre_and_size(&self) -> (Point, f64) {
        match &self.shape {
            Shape::Round { centre, radius } => (*centre, *radius),
            Shape::Wall(a, b) => (Point::new((a.x + b.x) / 2.0, (a.y + b.y) / 2.0), a.distance(*b) / 2.0),
            Shape::Polygon(corners) => {
                let n = corners.len().max(1) as f64;
                let c = Point::new(
                    corners.iter().map(|p| p.x).sum::<f64>() / n,
                    corners.iter().map(|p| p.y).sum::<f64>() / n,
                );
                (c, corners.iter().map(|p| p.distance(c)).fold(0.0, f64::max))
            }
        }
    }
}

fn segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 { (((p.x - a.x) * dx + (p.y - a.y) * dy) / len2).clamp(0.0, 1.0) } else { 0.0 };
    p.distance(Point::new(a.x + t * dx, a.y + t * dy))
}

/// Even-odd rule.
fn inside(p: Point, corners: &[Point]) -> bool {
    let mut result = false;
    let n = corners.len();
    for k in 0..n {
        let (a, b) = (corners[k], corners[(k + n - 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            result = !result;
        }
    }
    result
}

/// How one true object fared.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectResult {
    /// Its label.
    pub label: String,
    /// Estimates assigned to it.
    pub estimates: usize,
    /// The estimate of another object it was merged into (index into the estimates).
    pub merged_into: Option<usize>,
    /// Distance (cm) from its nearest estimate (or the one it merged into) to its outline.
    pub error_cm: Option<f64>,
}

impl ObjectResult {
    /// Found on its own (maybe split).
    pub fn found(&self) -> bool {
        self.estimates > 0
    }

    /// Its fate in a word or three, for the ground-truth panel.
    pub fn fate(&self) -> String {
        match (self.estimates, self.merged_into) {
            (n, _) if n >= 2 => format!("split in {n}"),
            (1, _) => "found".into(),
            (_, Some(_)) => "merged".into(),
            _ => "missed".into(),
        }
    }
}

/// The comparison of a scene's objects with a set of estimates.
#[derive(Clone, Debug, PartialEq)]
pub struct TruthReport {
    /// Each non-wall object, in the scene's order.
    pub objects: Vec<ObjectResult>,
    /// Estimates that stand for two or more objects.
    pub merged: usize,
    /// Objects with two or more estimates.
    pub split: usize,
    /// Estimates at no object and no wall.
    pub false_clusters: usize,
    /// Estimates on walls.
    pub wall_clusters: usize,
    /// Objects neither found nor merged.
    pub missed: usize,
}

impl TruthReport {
    /// The panel's summary line: the counts of this report, and the mean errors of the mean and
    /// the arc estimates' reports.
    pub fn summary(&self, mean: &TruthReport, arc: &TruthReport) -> String {
        let plural = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let cm = |e: Option<f64>| e.map_or("—".to_string(), |v| crate::numfmt::floatfmt::fixed(v, 1));
        format!(
            "{} · {} · {} · {} · mean error: mean {} cm, arc {} cm",
            plural(self.objects.len(), "object", "objects"),
            plural(self.merged, "merged cluster", "merged clusters"),
            plural(self.split, "split object", "split objects"),
            plural(self.false_clusters, "false cluster", "false clusters"),
            cm(mean.mean_error_cm()),
            cm(arc.mean_error_cm()),
        )
    }

    /// Mean error (cm) over the objects with an estimate (found or merged), if any.
    pub fn mean_error_cm(&self) -> Option<f64> {
        let errors: Vec<f64> = self.objects.iter().filter_map(|o| o.error_cm).collect();
        (!errors.is_empty()).then(|| errors.iter().sum::<f64>() / errors.len() as f64)
    }
}

/// Compares `objects` (walls included) with `estimates` (world frame, cm); see the module docs.
pub fn compare(objects: &[TrueObject], estimates: &[Point]) -> TruthReport {
    let things: Vec<&TrueObject> = objects.iter().filter(|o| !o.is_wall()).collect();
    let walls: Vec<&TrueObject> = objects.iter().filter(|o| o.is_wall()).collect();
    // Each estimate's object: the nearest it is at.
    let assigned: Vec<Option<usize>> = estimates
        .iter()
        .map(|&e| {
            things
                .iter()
                .enumerate()
                .map(|(k, o)| (k, o.distance(e)))
                .filter(|&(_, d)| d <= MATCH_CM)
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(k, _)| k)
        })
        .collect();
    let mut report =
        TruthReport { objects: Vec::new(), merged: 0, split: 0, false_clusters: 0, wall_clusters: 0, missed: 0 };
    for (e, a) in estimates.iter().zip(&assigned) {
        if a.is_none() {
            if walls.iter().any(|w| w.distance(*e) <= MATCH_CM) {
                report.wall_clusters += 1;
            } else {
                report.false_clusters += 1;
            }
        }
    }
    let mut merged_estimates: Vec<usize> = Vec::new();
    for (k, o) in things.iter().enumerate() {
        let mine: Vec<usize> = (0..estimates.len()).filter(|&i| assigned[i] == Some(k)).collect();
        let nearest = |list: &mut dyn Iterator<Item = usize>| {
            list.map(|i| (i, o.distance(estimates[i]))).min_by(|a, b| a.1.total_cmp(&b.1))
        };
        let mut result =
            ObjectResult { label: o.label.clone(), estimates: mine.len(), merged_into: None, error_cm: None };
        if let Some((_, d)) = nearest(&mut mine.iter().copied()) {
            result.error_cm = Some(d);
        } else if let Some((i, d)) = nearest(
            &mut (0..estimates.len()).filter(|&i| assigned[i].is_some() && o.distance(estimates[i]) <= MATCH_CM),
        ) {
            result.merged_into = Some(i);
            result.error_cm = Some(d);
            if !merged_estimates.contains(&i) {
                merged_estimates.push(i);
            }
        } else {
            report.missed += 1;
        }
        if mine.len() >= 2 {
            report.split += 1;
        }
        report.objects.push(result);
    }
    report.merged = merged_estimates.len();
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    fn can(label: &str, x: f64, y: f64) -> TrueObject {
        TrueObject { label: label.into(), shape: Shape::Round { centre: Point::new(x, y), radius: 3.0 }, walk: None }
    }

    #[test]
    fn distances_to_outlines() {
        assert_eq!(can("c", 0.0, 100.0).distance(Point::new(0.0, 90.0)), 7.0);
        assert_eq!(can("c", 0.0, 100.0).distance(Point::new(0.0, 100.0)), 0.0);
        let wall = TrueObject {
            label: "w".into(),
            shape: Shape::Wall(Point::new(-50.0, 200.0), Point::new(50.0, 200.0)),
            walk: None,
        };
        assert_eq!(wall.distance(Point::new(0.0, 190.0)), 10.0);
        assert_eq!(wall.distance(Point::new(80.0, 200.0)), 30.0);
        let square = [Point::new(0.0, 0.0), Point::new(10.0, 0.0), Point::new(10.0, 10.0), Point::new(0.0, 10.0)];
        let boxed = TrueObject { label: "b".into(), shape: Shape::Polygon(square.to_vec()), walk: None };
        assert_eq!(boxed.distance(Point::new(5.0, 5.0)), 0.0);
        assert_eq!(boxed.distance(Point::new(5.0, -4.0)), 4.0);
    }

    #[test]
    fn found_split_merged_false_and_missed() {
        let wall = TrueObject {
            label: "wall".into(),
            shape: Shape::Wall(Point::new(-100.0, 300.0), Point::new(100.0, 300.0)),
            walk: None,
        };
        let objects = [
            can("a", 0.0, 100.0),
            can("b", 100.0, 0.0),
            can("c", 112.0, 0.0),
            can("d", -100.0, 0.0),
            can("e", 0.0, -150.0),
            wall,
        ];
        let estimates = [
            Point::new(0.0, 95.0),    // a
            Point::new(0.0, 104.0),   // a again: split
            Point::new(106.0, 0.0),   // b (nearer) and c: merged
            Point::new(-96.0, 0.0),   // d
            Point::new(0.0, 290.0),   // the wall
            Point::new(200.0, 200.0), // nothing
        ];
        let r = compare(&objects, &estimates);
        assert_eq!(r.objects.len(), 5, "walls are not objects to find");
        assert_eq!((r.split, r.merged, r.false_clusters, r.wall_clusters, r.missed), (1, 1, 1, 1, 1));
        assert_eq!(r.objects[0].estimates, 2);
        assert_eq!(r.objects[0].error_cm, Some(1.0));
        assert!(r.objects[1].found() && r.objects[1].error_cm == Some(3.0));
        assert_eq!(r.objects[2].merged_into, Some(2));
        assert_eq!(r.objects[2].error_cm, Some(3.0));
        assert_eq!(r.objects[3].error_cm, Some(1.0));
        assert!(!r.objects[4].found() && r.objects[4].error_cm.is_none());
        assert_eq!(r.mean_error_cm(), Some((1.0 + 3.0 + 3.0 + 1.0) / 4.0));
        let fates: Vec<String> = r.objects.iter().map(ObjectResult::fate).collect();
        assert_eq!(fates, ["split in 2", "found", "merged", "found", "missed"]);
        assert_eq!(
            r.summary(&r, &r),
            "5 objects · 1 merged cluster · 1 split object · 1 false cluster · mean error: mean 2.0 cm, arc 2.0 cm"
        );
    }
}

#[cfg(test)]
mod walk_tests {
    use super::*;

    #[test]
    fn a_walk_goes_segment_by_segment_at_its_speed_and_stops_at_the_end() {
        let w = Walk { points: vec![[100.0, 0.0], [100.0, 50.0]], speed_cm_s: 50.0 };
        assert_eq!(w.at([0.0, 0.0], 0.0), Point::new(0.0, 0.0));
        assert_eq!(w.at([0.0, 0.0], -1.0), Point::new(0.0, 0.0));
        assert_eq!(w.at([0.0, 0.0], 1.0), Point::new(50.0, 0.0));
        assert_eq!(w.at([0.0, 0.0], 2.5), Point::new(100.0, 25.0));
        assert_eq!(w.at([0.0, 0.0], 60.0), Point::new(100.0, 50.0));
        assert_eq!(w.velocity([0.0, 0.0], 2.5), Point::new(0.0, 50.0));
        assert_eq!(w.velocity([0.0, 0.0], 60.0), Point::new(0.0, 0.0));
        // A true object moves with its walk; one without stays.
        let can = TrueObject {
            label: "c".into(),
            shape: Shape::Round { centre: Point::new(0.0, 0.0), radius: 3.0 },
            walk: None,
        };
        let walker = TrueObject { walk: Some(w), ..can.clone() };
        assert_eq!(walker.at(1.0).shape, Shape::Round { centre: Point::new(50.0, 0.0), radius: 3.0 });
        assert_eq!(can.at(1.0), can);
        assert_eq!(walker.at(1.0).centre_and_size(), (Point::new(50.0, 0.0), 3.0));
    }
}
