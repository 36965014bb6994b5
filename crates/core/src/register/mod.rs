//! Where did the rig stand? A stop's pose recovered from its own sweeps, by laying its object
//! estimates (landmarks) onto the map built so far.
//!
//! A hobby robot without wheel encoders, or a rig carried by hand, knows no pose; lidar SLAM
//! finds it by scan matching. A sonar's scan is too coarse to match point by point, but its
//! object estimates are good to a few centimetres: they are the landmarks. [`search`] finds
//! which of the stop's landmarks are which of the map's and the rigid motion between them
//! ([`fit`]: weighted least squares, closed form), and refuses to guess: with fewer than three
//! landmarks to rest on it says so, and a layout that fits two ways (a symmetric room) is
//! reported ambiguous with both placements, never fused silently.
//!
//! Limits: landmarks must be fixed points. A wall's echo comes from the foot of the
//! perpendicular from the rig, which moves with the rig, so a wall's cluster is a landmark that
//! lies; the search outvotes a few such liars (they disagree with the rest). A stop the points
//! cannot place is tried with its walls as lines ([`line`], [`line_search`]), held to the same
//! standard: every direction of its pose fixed with any one landmark left out, and more agreement
//! than chance would line up; a placement resting on a firm wall (heard in 30 echoes or more)
//! takes its heading from it rather than from far points' bearings, which a nearer thing's
//! shadow pulls round alike in every reading. Both searches believe a placement only when it
//! explains what was heard ([`free`]): none of the stop's objects standing clear of the walls
//! where a placed stop's beam went past, none of the map's jambs where the stop's beam did
//! (with the corridor's person walking off, stops turned half round were placed metres off on
//! jambs and walls that agreed). Two parallel walls say nothing along them, so a corridor's stop
//! that sees one object off its walls (a person, who may have stepped) is refused, as is one
//! that sees nothing but walls.

pub mod firm;
pub mod fit;
pub mod free;
pub mod line;
pub mod line_search;
pub mod search;
pub mod stops;
pub mod view;

pub use free::FreeSpace;
pub use line::Line;
pub use line_search::{register_lines, register_lines_within};
pub use search::{register, register_within, Fit, Landmark, Outcome, Settings, MIN_LANDMARKS};
pub use stops::{estimate_poses, Stop, StopEstimate, StopOutcome};
pub use view::View;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point;
    use crate::pose::Pose;

    /// A small deterministic generator (the tests' numbers are the same on every run).
    pub(super) struct Lcg(pub(super) u64);

    impl Lcg {
        pub(super) fn unit(&mut self) -> f64 {
            self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }

        /// Roughly normal, mean 0, standard deviation 1 (a sum of twelve uniforms).
        pub(super) fn normal(&mut self) -> f64 {
            (0..12).map(|_| self.unit()).sum::<f64>() - 6.0
        }
    }

    /// The map's landmarks as seen from `pose`: each world point in the rig's frame.
    fn seen_from(pose: &Pose, world: &[Landmark]) -> Vec<Landmark> {
        let (s, c) = crate::geometry::sin_cos_deg(pose.heading_deg);
        world
            .iter()
            .map(|l| {
                let (dx, dy) = (l.pos.x - pose.x, l.pos.y - pose.y);
                Landmark { pos: Point::new(c * dx + s * dy, -s * dx + c * dy), weight: l.weight }
            })
            .collect()
    }

    fn lm(x: f64, y: f64) -> Landmark {
        Landmark { pos: Point::new(x, y), weight: 10.0 }
    }

    /// Ten objects scattered about a 4 × 3 m room, no two alike in their distances.
    fn room() -> Vec<Landmark> {
        [(-150.0, 40.0), (-90.0, 210.0), (-20.0, 120.0), (35.0, 260.0), (80.0, 60.0)]
            .into_iter()
            .chain([(140.0, 180.0), (170.0, 20.0), (-170.0, 250.0), (10.0, 20.0), (110.0, 280.0)])
            .map(|(x, y)| lm(x, y))
            .collect()
    }

    fn placed(o: Outcome) -> Fit {
        match o {
            Outcome::Placed(f) => f,
            other => panic!("not placed: {other:?}"),
        }
    }

    fn heading_error(a: f64, b: f64) -> f64 {
        let d = (a - b).rem_euclid(360.0);
        d.min(360.0 - d)
    }

    #[test]
    fn recovers_a_stop_from_exact_landmarks() {
        let map = room();
        let truth = Pose { x: 55.0, y: -30.0, heading_deg: 63.0 };
        let fit = placed(register(&seen_from(&truth, &map), &map, &[], &Settings::default()));
        assert!((fit.pose.x - truth.x).abs() < 1e-6 && (fit.pose.y - truth.y).abs() < 1e-6, "{:?}", fit.pose);
        assert!(heading_error(fit.pose.heading_deg, truth.heading_deg) < 1e-6);
        assert_eq!(fit.matches, (0..map.len()).map(|i| (i, i)).collect::<Vec<_>>());
    }

    #[test]
    fn noisy_landmarks_place_the_stop_within_5_cm_and_2_degrees() {
        let mut g = Lcg(19);
        let map = room();
        for trial in 0..50 {
            let truth = Pose { x: 200.0 * g.unit() - 100.0, y: 100.0 * g.unit(), heading_deg: 360.0 * g.unit() };
            let mut stop = seen_from(&truth, &map);
            for l in &mut stop {
                l.pos = Point::new(l.pos.x + 2.0 * g.normal(), l.pos.y + 2.0 * g.normal());
            }
            let fit = placed(register(&stop, &map, &[], &Settings::default()));
            let off = Point::new(fit.pose.x, fit.pose.y).distance(Point::new(truth.x, truth.y));
            assert!(off < 5.0, "trial {trial}: {off} cm off ({:?} against {truth:?})", fit.pose);
            assert!(heading_error(fit.pose.heading_deg, truth.heading_deg) < 2.0, "trial {trial}");
        }
    }

    #[test]
    fn landmarks_the_map_lacks_and_the_map_s_unseen_ones_do_not_mislead_it() {
        let map = room();
        let truth = Pose { x: -40.0, y: 60.0, heading_deg: -20.0 };
        // The stop sees six of the ten, and two things the map lacks (a wall's moving echo).
        let mut stop = seen_from(&truth, &map[2..8]);
        stop.push(lm(0.0, 75.0));
        stop.push(lm(-60.0, 5.0));
        let fit = placed(register(&stop, &map, &[], &Settings::default()));
        assert!(Point::new(fit.pose.x, fit.pose.y).distance(Point::new(truth.x, truth.y)) < 1e-6, "{:?}", fit.pose);
        assert_eq!(fit.matches.len(), 6);
        assert!(fit.matches.iter().all(|&(i, k)| k == i + 2), "{:?}", fit.matches);
    }

    #[test]
    fn a_symmetric_layout_is_ambiguous() {
        // Four cans at the corners of a 160 × 100 cm rectangle: turned half round, it fits as well.
        let map = vec![lm(-80.0, 50.0), lm(80.0, 50.0), lm(80.0, 150.0), lm(-80.0, 150.0)];
        let truth = Pose { x: 0.0, y: -20.0, heading_deg: 10.0 };
        match register(&seen_from(&truth, &map), &map, &[], &Settings::default()) {
            Outcome::Ambiguous { best, rival } => {
                assert_eq!(best.matches.len(), 4);
                assert_eq!(rival.matches.len(), 4);
                assert!(heading_error(best.pose.heading_deg, rival.pose.heading_deg) > 90.0, "{best:?} {rival:?}");
            }
            other => panic!("not ambiguous: {other:?}"),
        }
    }

    #[test]
    fn too_few_landmarks_are_refused() {
        let map = room();
        let truth = Pose { x: 10.0, y: 10.0, heading_deg: 5.0 };
        for n in 0..3 {
            let stop = seen_from(&truth, &map[..n]);
            assert_eq!(register(&stop, &map, &[], &Settings::default()), Outcome::NotEnoughLandmarks { usable: n });
        }
        // Three landmarks, but only two of them on the map: two agree, and two are not enough.
        let mut stop = seen_from(&truth, &map[..2]);
        stop.push(lm(300.0, 300.0));
        assert_eq!(register(&stop, &map, &[], &Settings::default()), Outcome::NotEnoughLandmarks { usable: 2 });
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// Any landmark layout moved by any rigid motion is recovered to 1e-6 without noise,
            /// when its landmarks are at least 30 cm apart and not symmetric (random layouts
            /// almost never are; one that is may be reported ambiguous, never placed wrongly);
            /// three may be refused, never placed wrongly.
            #[test]
            fn any_rigid_motion_is_recovered(
                pts in proptest::collection::vec((-300.0f64..300.0, -300.0f64..300.0), 3..20),
                x in -500.0f64..500.0, y in -500.0f64..500.0, heading in -180.0f64..180.0,
            ) {
                let map: Vec<Landmark> = pts.iter().map(|&(x, y)| lm(x, y)).collect();
                for (i, a) in map.iter().enumerate() {
                    for b in &map[i + 1..] {
                        prop_assume!(a.pos.distance(b.pos) >= 30.0);
                    }
                }
                let truth = Pose { x, y, heading_deg: heading };
                match register(&seen_from(&truth, &map), &map, &[], &Settings::default()) {
                    Outcome::Placed(fit) => {
                        prop_assert!((fit.pose.x - x).abs() < 1e-6 && (fit.pose.y - y).abs() < 1e-6, "{:?}", fit.pose);
                        prop_assert!(heading_error(fit.pose.heading_deg, heading) < 1e-6);
                        prop_assert_eq!(fit.matches.len(), map.len());
                    }
                    Outcome::Ambiguous { best, rival } => {
                        let near = |f: &Fit| (f.pose.x - x).abs() < 1e-6 && (f.pose.y - y).abs() < 1e-6;
                        prop_assert!(near(&best) || near(&rival), "neither {best:?} nor {rival:?}");
                    }
                    // Three landmarks close together are one check of one seed: chance could
                    // line that up (the chance test's floor of 2 cm stands for the estimates'
                    // scatter), so refusing is right; with four or more, never.
                    Outcome::NotEnoughLandmarks { .. } if map.len() == 3 => {}
                    other => prop_assert!(false, "refused: {other:?}"),
                }
            }
        }
    }
}
