//! The sensor model: an HC-SR04-like ultrasonic ranger, pure and deterministic given a seed.
//!
//! For a servo bearing θ (world bearing = pose heading + θ) the model
//!
//! 1. casts rays every [`SonarConfig::ray_step_deg`] across the **main lobe**,
//!    θ ± [`SonarConfig::half_width_deg`] (the HC-SR04's ≈ 15° cone), and across the two
//!    **side lobes**, θ ± [`side_lobe_from_deg`](SonarConfig::side_lobe_from_deg) …
//!    [`side_lobe_to_deg`](SonarConfig::side_lobe_to_deg) (the datasheet's weaker lobes near
//!    ±20–30°);
//! 2. intersects each ray with every wall, box face and round object, keeping a hit only if it
//!    passes the **specular test**: a flat face echoes back only when the ray meets it within
//!    [`specular_limit_deg`](SonarConfig::specular_limit_deg) of its normal (beyond that the
//!    sound glances off, as from a mirror); round objects scatter back from any direction;
//! 3. takes the **nearest** valid hit — the sensor times the first echo — among the main lobe's
//!    hits and, on readings where the side lobes are heard (probability
//!    [`side_lobe_probability`](SonarConfig::side_lobe_probability)), the side lobes' hits no
//!    farther than [`side_lobe_range_cm`](SonarConfig::side_lobe_range_cm) (a weak lobe only
//!    hears near things);
//! 4. gives no echo below [`min_range_cm`](SonarConfig::min_range_cm) (the transducer still
//!    rings) or beyond [`max_range_cm`](SonarConfig::max_range_cm);
//! 5. adds Gaussian range noise, σ = [`noise_cm`](SonarConfig::noise_cm) +
//!    [`noise_per_m_cm`](SonarConfig::noise_per_m_cm) × range in metres;
//! 6. drops the echo with probability [`dropout_probability`](SonarConfig::dropout_probability),
//!    and with probability [`spurious_probability`](SonarConfig::spurious_probability) replaces
//!    the reading by a spurious near return, uniform between the minimum range and
//!    [`spurious_max_cm`](SonarConfig::spurious_max_cm) (cross-talk, a cable knock).
//!
//! The settings themselves, and their checks, are [`crate::sonar_config`]'s; this module is
//! what the sensor does with them.
//!
//! Not modelled: multipath (echoes off two walls), corner reflectors, the echo's strength
//! falling with range inside the main lobe, temperature.

use crate::rng::Rng;
use crate::scene::{Object, Scene};
use crate::sonar_config::SonarConfig;
use sonarmap_core::geometry::Point;
use sonarmap_core::pose::Pose;

/// The scene's surfaces in the world frame, ready for ray casting.
#[derive(Clone, Debug, Default)]
pub struct Shapes {
    /// Flat faces: an end, the other end, and the unit normal.
    segments: Vec<(Point, Point, Point)>,
    /// Circles: centre and radius.
    circles: Vec<(Point, f64)>,
}

/// Distances and cross products below this are zero (cm; far below the sensor's resolution).
const EPS: f64 = 1e-9;

impl Shapes {
    /// The surfaces of `scene` (walking objects where they start).
    pub fn of(scene: &Scene) -> Shapes {
        Shapes::at(scene, 0.0)
    }

    /// The surfaces of `scene` `t_s` seconds after the rig started (walking objects where they
    /// are then).
    pub fn at(scene: &Scene, t_s: f64) -> Shapes {
        let mut s = Shapes::default();
        for o in &scene.objects {
            match o {
                Object::Round { radius, .. } => {
                    if let Some(c) = o.centre_at(t_s) {
                        s.circles.push((c, *radius));
                    }
                }
                _ => {
                    for (a, b) in o.segments() {
                        let len = a.distance(b);
                        if len > EPS {
                            s.segments.push((a, b, Point::new(-(b.y - a.y) / len, (b.x - a.x) / len)));
                        }
                    }
                }
            }
        }
        s
    }

    /// The flat faces: an end, the other end, and the unit normal.
    pub fn segments(&self) -> &[(Point, Point, Point)] {
        &self.segments
    }

    /// The round objects: centre and radius.
    pub fn circles(&self) -> &[(Point, f64)] {
        &self.circles
    }

    /// The distance along one ray from `origin` at world bearing `bearing_deg` to the nearest
    /// surface, if that surface echoes the ray back: a flat face only when the ray meets it
    /// within `specular_limit_deg` of its normal. A face met more steeply reflects the sound away
    /// and still hides what is behind it, so the ray hears nothing.
    pub fn ray(&self, origin: Point, bearing_deg: f64, specular_limit_deg: f64) -> Option<f64> {
        let d = Point::from_polar(1.0, bearing_deg);
        let cos_limit = sonarmap_core::geometry::sin_cos_deg(specular_limit_deg).1;
        let cross = |u: Point, v: Point| u.x * v.y - u.y * v.x;
        // The nearest surface so far, and whether it echoes.
        let mut best: Option<(f64, bool)> = None;
        let mut keep = |t: f64, echoes: bool| {
            if t > EPS && !matches!(best, Some((b, _)) if b <= t) {
                best = Some((t, echoes));
            }
        };
        for &(a, b, n) in &self.segments {
            let e = Point::new(b.x - a.x, b.y - a.y);
            let denom = cross(d, e);
            if denom.abs() < EPS {
                continue; // parallel: the ray runs along the face
            }
            let ao = Point::new(a.x - origin.x, a.y - origin.y);
            let (t, s) = (cross(ao, e) / denom, cross(ao, d) / denom);
            if (0.0..=1.0).contains(&s) {
                keep(t, (d.x * n.x + d.y * n.y).abs() >= cos_limit);
            }
        }
        for &(c, r) in &self.circles {
            let f = Point::new(origin.x - c.x, origin.y - c.y);
            let b = f.x * d.x + f.y * d.y;
            let disc = b * b - (f.x * f.x + f.y * f.y - r * r);
            if disc >= 0.0 {
                let root = disc.sqrt();
                // The near side, or the far side when the rig stands inside the circle.
                keep(if -b - root > EPS { -b - root } else { -b + root }, true);
            }
        }
        best.filter(|&(_, echoes)| echoes).map(|(t, _)| t)
    }
}

/// The model: what the sensor hears with these settings.
impl SonarConfig {
    /// Offsets (degrees off the axis) of the rays cast from `from` to `to` on both sides.
    fn offsets(&self, from: f64, to: f64) -> impl Iterator<Item = f64> + '_ {
        let step = self.ray_step_deg;
        let n = ((to - from) / step + 1e-9).floor().max(0.0) as usize;
        (0..=n).flat_map(move |k| {
            let o = from + k as f64 * step;
            // The axis itself once; every other offset on both sides.
            if o == 0.0 {
                vec![0.0]
            } else {
                vec![o, -o]
            }
        })
    }

    /// The nearest valid main-lobe hit at servo bearing `bearing_deg`, before noise.
    fn main_lobe(&self, shapes: &Shapes, pose: Pose, bearing_deg: f64) -> Option<f64> {
        let world = pose.heading_deg + bearing_deg;
        let origin = Point::new(pose.x, pose.y);
        self.offsets(0.0, self.half_width_deg)
            .filter_map(|o| shapes.ray(origin, world + o, self.specular_limit_deg))
            .fold(None, |best: Option<f64>, t| Some(best.map_or(t, |b| b.min(t))))
    }

    /// The nearest valid side-lobe hit within the side lobes' range, before noise.
    fn side_lobes(&self, shapes: &Shapes, pose: Pose, bearing_deg: f64) -> Option<f64> {
        let world = pose.heading_deg + bearing_deg;
        let origin = Point::new(pose.x, pose.y);
        self.offsets(self.side_lobe_from_deg, self.side_lobe_to_deg)
            .filter(|o| *o != 0.0)
            .filter_map(|o| shapes.ray(origin, world + o, self.specular_limit_deg))
            .filter(|&t| t <= self.side_lobe_range_cm)
            .fold(None, |best: Option<f64>, t| Some(best.map_or(t, |b| b.min(t))))
    }

    fn in_range(&self, t: f64) -> Option<f64> {
        (self.min_range_cm..=self.max_range_cm).contains(&t).then_some(t)
    }

    /// The noise-free range at servo bearing `bearing_deg` from `pose`: the nearest valid
    /// main-lobe hit within the sensor's range (no side lobes: they are heard at random).
    pub fn true_range(&self, scene: &Scene, pose: Pose, bearing_deg: f64) -> Option<f64> {
        self.true_range_in(&Shapes::of(scene), pose, bearing_deg)
    }

    /// [`Self::true_range`] for surfaces already prepared.
    pub fn true_range_in(&self, shapes: &Shapes, pose: Pose, bearing_deg: f64) -> Option<f64> {
        self.main_lobe(shapes, pose, bearing_deg).and_then(|t| self.in_range(t))
    }

    /// One reading at servo bearing `bearing_deg` from `pose`: the range in cm, or `None` for
    /// no echo. Draws the same count of random numbers every time, so one reading's outcome
    /// never shifts the next one's.
    pub fn measure(&self, shapes: &Shapes, pose: Pose, bearing_deg: f64, rng: &mut Rng) -> Option<f64> {
        let (u_drop, u_spur, u_spur_range, u_side, gauss) =
            (rng.uniform(), rng.uniform(), rng.uniform(), rng.uniform(), rng.normal());
        if u_spur < self.spurious_probability {
            return Some(self.min_range_cm + u_spur_range * (self.spurious_max_cm - self.min_range_cm));
        }
        if u_drop < self.dropout_probability {
            return None;
        }
        let main = self.main_lobe(shapes, pose, bearing_deg);
        let side = if u_side < self.side_lobe_probability { self.side_lobes(shapes, pose, bearing_deg) } else { None };
        let nearest = match (main, side) {
            (Some(m), Some(s)) => m.min(s),
            (m, s) => m.or(s)?,
        };
        let t = self.in_range(nearest)?;
        let sigma = self.noise_cm + self.noise_per_m_cm * t / 100.0;
        self.in_range((t + sigma * gauss).max(self.min_range_cm))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wall(a: [f64; 2], b: [f64; 2]) -> Object {
        Object::Wall { a, b, label: None }
    }

    fn round(x: f64, y: f64, r: f64) -> Object {
        Object::Round { centre: [x, y], radius: r, label: None, path: None }
    }

    fn scene(objects: Vec<Object>) -> Scene {
        Scene::new("test", objects)
    }

    const ORIGIN: Pose = Pose::ORIGIN;

    fn close(got: Option<f64>, want: f64, tol: f64) -> bool {
        got.is_some_and(|g| (g - want).abs() <= tol)
    }

    #[test]
    fn a_wall_straight_ahead_is_its_distance() {
        let s = scene(vec![wall([-200.0, 100.0], [200.0, 100.0])]);
        let sonar = SonarConfig::default();
        // The ray along the axis meets the wall square on at 100 cm; every other ray is longer.
        assert!(close(sonar.true_range(&s, ORIGIN, 90.0), 100.0, 1e-9));
        // 30° off the normal: the lobe's nearest ray is 22.5° off, at 100 / cos 22.5°.
        assert!(close(sonar.true_range(&s, ORIGIN, 120.0), 100.0 / libm::cos(22.5f64.to_radians()), 1e-9));
    }

    #[test]
    fn a_wall_met_steeply_gives_no_echo() {
        let s = scene(vec![wall([-400.0, 100.0], [400.0, 100.0])]);
        let sonar = SonarConfig::default();
        // At 40° the lobe's rays run 32.5°–47.5°; the wall's normal is at 90°, so the best ray is
        // 42.5° off it: past the 37.5° limit, the sound glances off.
        assert_eq!(sonar.true_range(&s, ORIGIN, 40.0), None);
        // At 50° the lobe's edge is 32.5° off the normal: within the limit.
        assert!(close(sonar.true_range(&s, ORIGIN, 50.0), 100.0 / libm::cos(32.5f64.to_radians()), 1e-9));
    }

    #[test]
    fn a_face_met_steeply_still_hides_what_is_behind_it() {
        // A wall at 60° to the x axis (its normal 60° off the beam) crossing the beam at y ≈ 34,
        // a can behind it: the sound glances off the wall and never reaches the can.
        let wall = Object::Wall { a: [-50.0, -52.9], b: [50.0, 120.3], label: None };
        let s = scene(vec![wall, round(0.0, 100.0, 3.0)]);
        assert_eq!(SonarConfig::default().ideal().true_range(&s, ORIGIN, 90.0), None);
        assert!(SonarConfig::default().true_range(&scene(vec![round(0.0, 100.0, 3.0)]), ORIGIN, 90.0).is_some());
    }

    #[test]
    fn a_round_object_ahead_is_its_distance_less_its_radius() {
        for (d, r) in [(100.0, 3.5), (250.0, 20.0), (40.0, 2.5)] {
            let s = scene(vec![round(0.0, d, r)]);
            assert!(close(SonarConfig::default().true_range(&s, ORIGIN, 90.0), d - r, 1e-9), "d {d} r {r}");
        }
    }

    #[test]
    fn nothing_in_range_is_no_echo() {
        let sonar = SonarConfig::default();
        assert_eq!(sonar.true_range(&scene(vec![]), ORIGIN, 90.0), None);
        // Too far, just within, and too near (the transducer still rings).
        assert_eq!(sonar.true_range(&scene(vec![round(0.0, 410.0, 5.0)]), ORIGIN, 90.0), None);
        assert!(close(sonar.true_range(&scene(vec![round(0.0, 404.0, 5.0)]), ORIGIN, 90.0), 399.0, 1e-9));
        assert_eq!(sonar.true_range(&scene(vec![wall([-50.0, 1.0], [50.0, 1.0])]), ORIGIN, 90.0), None);
        let mut rng = Rng::new(1);
        let shapes = Shapes::of(&scene(vec![round(0.0, 395.0, 3.0)]));
        for _ in 0..500 {
            if let Some(r) = sonar.measure(&shapes, ORIGIN, 90.0, &mut rng) {
                assert!((sonar.min_range_cm..=sonar.max_range_cm).contains(&r), "{r}");
            }
        }
    }

    #[test]
    fn the_main_lobe_sees_5_degrees_off_axis_but_not_20() {
        let s = scene(vec![round(0.0, 100.0, 3.0)]); // at bearing 90°
        let sonar = SonarConfig::default().ideal();
        assert!(sonar.true_range(&s, ORIGIN, 85.0).is_some());
        assert!(sonar.true_range(&s, ORIGIN, 95.0).is_some());
        assert_eq!(sonar.true_range(&s, ORIGIN, 70.0), None);
        assert_eq!(sonar.true_range(&s, ORIGIN, 110.0), None);
        let mut rng = Rng::new(3);
        let shapes = Shapes::of(&s);
        assert!((0..100).all(|_| sonar.measure(&shapes, ORIGIN, 110.0, &mut rng).is_none()));
        // With side lobes always heard, 20–30° off and near: a ghost at the object's range.
        let lobes = SonarConfig { side_lobe_probability: 1.0, ..sonar };
        assert!(close(lobes.measure(&shapes, ORIGIN, 115.0, &mut rng), 97.0, 0.1));
    }

    #[test]
    fn the_pose_moves_and_turns_the_sensor() {
        let s = scene(vec![round(100.0, 200.0, 5.0)]);
        let pose = Pose { x: 100.0, y: 50.0, heading_deg: -90.0 };
        // The rig's 180° now points along world +y, where the can is 150 cm away.
        assert!(close(SonarConfig::default().true_range(&s, pose, 180.0), 145.0, 1e-9));
    }

    #[test]
    fn noise_dropouts_and_spurious_returns_stay_in_bounds() {
        let s = scene(vec![wall([-200.0, 100.0], [200.0, 100.0])]);
        let shapes = Shapes::of(&s);
        let sonar = SonarConfig::default();
        let mut rng = Rng::new(42);
        let n = 4000;
        let got: Vec<Option<f64>> = (0..n).map(|_| sonar.measure(&shapes, ORIGIN, 90.0, &mut rng)).collect();
        let none = got.iter().filter(|r| r.is_none()).count();
        let near = got.iter().flatten().filter(|&&r| r <= sonar.spurious_max_cm).count();
        let good: Vec<f64> = got.iter().flatten().copied().filter(|&r| r > sonar.spurious_max_cm).collect();
        // 2% dropouts and 1% spurious returns: expect 80 and 40 of 4000, far from 0 and 4 × that.
        assert!((20..320).contains(&none), "dropouts {none}");
        assert!((10..160).contains(&near), "spurious {near}");
        // σ = 0.3 + 0.3 × 1 m = 0.6 cm: every good reading within 5σ, the mean within 0.1 cm.
        assert!(good.iter().all(|r| (r - 100.0).abs() < 3.0));
        let mean = good.iter().sum::<f64>() / good.len() as f64;
        assert!((mean - 100.0).abs() < 0.1, "mean {mean}");
    }
}
