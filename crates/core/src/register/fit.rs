//! The rigid motion (a turn and a shift, no scale) that best lays points onto their partners in
//! the weighted least-squares sense: the closed form in two dimensions.
//!
//! With weights w, points a (the stop's, in its rig frame) and b (the map's, in the world), the
//! motion minimising Σ w·|R·a + t − b|² turns about the weighted centroids: with a′ = a − ā and
//! b′ = b − b̄, the angle is atan2(Σ w·(a′ × b′), Σ w·(a′ · b′)) and t = b̄ − R·ā. No iteration and
//! no matrix decomposition: in 2D the rotation has one parameter, and this is its exact optimum.

use crate::geometry::Point;
use crate::pose::Pose;

/// A landmark's own scatter near the rig, cm: an HC-SR04 object estimate from one stop is good
/// to about this.
pub const SCATTER_CM: f64 = 2.0;

/// How far across the beam a landmark's estimate may be off, degrees: beyond a metre or so this,
/// at its range, outgrows [`SCATTER_CM`].
pub const ACROSS_DEG: f64 = 1.0;

/// One correspondence: a point of the stop (rig frame), its partner on the map (world frame),
/// and how much it counts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    /// The stop's point, in its rig frame (cm).
    pub from: Point,
    /// Its partner on the map, in the world frame (cm).
    pub to: Point,
    /// Its weight (> 0).
    pub weight: f64,
}

/// The pose (the rig frame's place in the world) that best lays `pairs`' `from`s onto their
/// `to`s; `None` without two pairs of positive total weight, or when every `from` is at one
/// place (the turn is then undetermined).
pub fn fit(pairs: &[Pair]) -> Option<Pose> {
    let total: f64 = pairs.iter().map(|p| p.weight).sum();
    if pairs.len() < 2 || total.is_nan() || total <= 0.0 {
        return None;
    }
    let centroid = |f: &dyn Fn(&Pair) -> Point| {
        let (x, y) = pairs.iter().fold((0.0, 0.0), |(x, y), p| (x + p.weight * f(p).x, y + p.weight * f(p).y));
        Point::new(x / total, y / total)
    };
    let (a0, b0) = (centroid(&|p| p.from), centroid(&|p| p.to));
    let (mut dot, mut cross, mut spread) = (0.0, 0.0, 0.0);
    for p in pairs {
        let (ax, ay) = (p.from.x - a0.x, p.from.y - a0.y);
        let (bx, by) = (p.to.x - b0.x, p.to.y - b0.y);
        dot += p.weight * (ax * bx + ay * by);
        cross += p.weight * (ax * by - ay * bx);
        spread += p.weight * (ax * ax + ay * ay);
    }
    if spread.is_nan() || spread <= 1e-12 {
        return None;
    }
    let heading_deg = libm::atan2(cross, dot).to_degrees();
    // The turn as the pose will place points (`Pose::to_world`: the degree sine and cosine,
    // already in the page, where libm's sine and cosine would cost it 4 kB).
    let (s, c) = crate::geometry::sin_cos_deg(heading_deg);
    let t = Point::new(b0.x - (c * a0.x - s * a0.y), b0.y - (s * a0.x + c * a0.y));
    Some(Pose { x: t.x, y: t.y, heading_deg })
}

/// The weighted root-mean-square distance (cm) between each pair's `to` and its `from` placed
/// by `pose`.
pub fn residual(pose: &Pose, pairs: &[Pair]) -> f64 {
    let total: f64 = pairs.iter().map(|p| p.weight).sum();
    if total.is_nan() || total <= 0.0 {
        return 0.0;
    }
    let sum: f64 = pairs.iter().map(|p| p.weight * pose.to_world(p.from).distance_squared(p.to)).sum();
    (sum / total).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn moved(pose: &Pose, from: &[Point]) -> Vec<Pair> {
        from.iter().map(|&p| Pair { from: p, to: pose.to_world(p), weight: 1.0 }).collect()
    }

    #[test]
    fn recovers_a_turn_and_a_shift_exactly() {
        let truth = Pose { x: 123.0, y: -45.5, heading_deg: 37.0 };
        let pts = [Point::new(0.0, 100.0), Point::new(80.0, 20.0), Point::new(-50.0, 60.0)];
        let pose = fit(&moved(&truth, &pts)).expect("fits");
        assert!((pose.x - truth.x).abs() < 1e-9 && (pose.y - truth.y).abs() < 1e-9, "{pose:?}");
        assert!((pose.heading_deg - truth.heading_deg).abs() < 1e-9, "{pose:?}");
        assert!(residual(&pose, &moved(&truth, &pts)) < 1e-9);
    }

    #[test]
    fn weights_pull_the_fit_towards_the_heavier_pairs() {
        // Two consistent pairs and one displaced by 10 cm: the heavier the consistent ones,
        // the smaller the fit's error on them.
        let truth = Pose::ORIGIN;
        let mut pairs = moved(&truth, &[Point::new(0.0, 100.0), Point::new(100.0, 0.0), Point::new(-100.0, 0.0)]);
        pairs[2].to.y += 10.0;
        let light = fit(&pairs).expect("fits");
        pairs[0].weight = 10.0;
        pairs[1].weight = 10.0;
        let heavy = fit(&pairs).expect("fits");
        let err = |p: &Pose| p.to_world(Point::new(0.0, 100.0)).distance(Point::new(0.0, 100.0));
        assert!(err(&heavy) < err(&light), "{heavy:?} {light:?}");
    }

    #[test]
    fn refuses_too_few_or_coincident_points() {
        let one = [Pair { from: Point::new(1.0, 2.0), to: Point::new(3.0, 4.0), weight: 1.0 }];
        assert_eq!(fit(&one), None);
        let same = [one[0], one[0]];
        assert_eq!(fit(&same), None);
        let weightless = [Pair { weight: 0.0, ..one[0] }, Pair { from: Point::new(5.0, 5.0), weight: 0.0, ..one[0] }];
        assert_eq!(fit(&weightless), None);
    }
}
