//! Editing a scene: what the page's scene editor does, in the core so it is tested natively.
//!
//! Objects are picked by their outline (the sonar sees surfaces), moved by a drag, resized by
//! a factor (kept within the scene's limits) and added at a point with a sensible default size.

use super::scene::{Object, Scene, LIMIT_CM, MAX_OBJECTS};
use sonarmap_core::geometry::Point;
use sonarmap_core::truth::{Shape, TrueObject};

/// Kinds of object the editor adds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewObject {
    /// A can, radius 3.3 cm.
    Can,
    /// A person-sized cylinder, radius 20 cm.
    Person,
    /// A 30 × 20 cm box.
    Box,
    /// A 100 cm wall, facing the rig.
    Wall,
}

impl NewObject {
    /// Parses the editor's names: `can`, `person`, `box`, `wall`.
    pub fn parse(s: &str) -> Option<NewObject> {
        match s {
            "can" => Some(NewObject::Can),
            "person" => Some(NewObject::Person),
            "box" => Some(NewObject::Box),
            "wall" => Some(NewObject::Wall),
            _ => None,
        }
    }
}

impl Scene {
    /// The scene's objects as ground truth, labelled by their names or "kind N".
    pub fn true_objects(&self) -> Vec<TrueObject> {
        self.objects
            .iter()
            .enumerate()
            .map(|(k, o)| {
                let label = o.truth().label;
                let label = if label == o.kind_name() { format!("{} {}", o.kind_name(), k + 1) } else { label };
                let mut walk = None;
                let shape = match o {
                    Object::Round { centre, radius, path, .. } => {
                        walk = crate::walk::walk_of(path);
                        Shape::Round { centre: Point::new(centre[0], centre[1]), radius: *radius }
                    }
                    Object::Wall { a, b, .. } => Shape::Wall(Point::new(a[0], a[1]), Point::new(b[0], b[1])),
                    Object::Box { .. } => Shape::Polygon(o.segments().into_iter().map(|(a, _)| a).collect()),
                };
                TrueObject { label, shape, walk }
            })
            .collect()
    }

    /// The object whose outline is nearest `p`, if within `within_cm`.
    pub fn object_at(&self, p: Point, within_cm: f64) -> Option<usize> {
        self.true_objects()
            .iter()
            .enumerate()
            .map(|(k, o)| (k, o.distance(p)))
            .filter(|&(_, d)| d <= within_cm)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(k, _)| k)
    }

    /// Moves object `index` by `(dx, dy)` cm (the move is cut short at the scene's limits).
    pub fn move_object(&mut self, index: usize, dx: f64, dy: f64) {
        let points: Vec<[f64; 2]> = match self.objects.get(index) {
            Some(Object::Wall { a, b, .. }) => vec![*a, *b],
            Some(Object::Box { centre, .. } | Object::Round { centre, .. }) => vec![*centre],
            None => return,
        };
        let allowed = |k: usize, d: f64| {
            let lo = points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let hi = points.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
            if d.is_finite() {
                // Not `f64::clamp`: its panic message (bounds crossed) formats floats, which
                // keeps the standard library's float printing in the page's module.
                (-LIMIT_CM - lo).max(d).min(LIMIT_CM - hi)
            } else {
                0.0
            }
        };
        let (dx, dy) = (allowed(0, dx), allowed(1, dy));
        let shift = |p: &mut [f64; 2]| {
            p[0] += dx;
            p[1] += dy;
        };
        match self.objects.get_mut(index) {
            Some(Object::Wall { a, b, .. }) => {
                shift(a);
                shift(b);
            }
            Some(Object::Box { centre, .. } | Object::Round { centre, .. }) => shift(centre),
            None => {}
        }
    }

    /// Scales object `index` about its centre by `factor` (sizes kept between 0.5 cm and the
    /// limit).
    pub fn scale_object(&mut self, index: usize, factor: f64) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let size = |v: f64| (v * factor).clamp(0.5, LIMIT_CM);
        match self.objects.get_mut(index) {
            Some(Object::Round { radius, .. }) => *radius = size(*radius),
            Some(Object::Box { width, depth, .. }) => {
                *width = size(*width);
                *depth = size(*depth);
            }
            Some(Object::Wall { a, b, .. }) => {
                let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                for p in [a, b] {
                    for k in 0..2 {
                        p[k] = (mid[k] + (p[k] - mid[k]) * factor).clamp(-LIMIT_CM, LIMIT_CM);
                    }
                }
            }
            None => {}
        }
    }

    /// Adds an object at `at`; returns its index, or `None` when the scene is full.
    pub fn add_object(&mut self, kind: NewObject, at: Point) -> Option<usize> {
        if self.objects.len() >= MAX_OBJECTS {
            return None;
        }
        let c = [at.x.clamp(-LIMIT_CM, LIMIT_CM), at.y.clamp(-LIMIT_CM, LIMIT_CM)];
        let object = match kind {
            NewObject::Can => Object::Round { centre: c, radius: 3.3, label: None, path: None },
            NewObject::Person => Object::Round { centre: c, radius: 20.0, label: None, path: None },
            NewObject::Box => Object::Box { centre: c, width: 30.0, depth: 20.0, angle_deg: 0.0, label: None },
            NewObject::Wall => {
                // Square to the line of sight, so it echoes.
                let (sin, cos) = sonarmap_core::geometry::sin_cos_deg(at.bearing_deg());
                let (ux, uy) = (-sin * 50.0, cos * 50.0);
                Object::Wall { a: [c[0] - ux, c[1] - uy], b: [c[0] + ux, c[1] + uy], label: None }
            }
        };
        self.objects.push(object);
        Some(self.objects.len() - 1)
    }

    /// Gives round object `index` a walk from its centre straight to `to` at `speed_cm_s`, or
    /// with `to` `None` none (it stands at its centre). Returns why not: not a round object, a
    /// speed outside 0–1000 cm/s, a point beyond the scene's limits.
    #[cfg(feature = "paths")]
    pub fn set_walk(&mut self, index: usize, to: Option<Point>, speed_cm_s: f64) -> Result<(), &'static str> {
        let Some(Object::Round { path, .. }) = self.objects.get_mut(index) else {
            return Err("Only a round object (a can, a person) can walk: pick one on the map.");
        };
        let Some(to) = to else {
            *path = None;
            return Ok(());
        };
        let walk = crate::walk::Path { points: vec![[to.x, to.y]], speed_cm_s };
        if let Some(why) = crate::walk::problem(&walk, LIMIT_CM) {
            return Err(why);
        }
        *path = Some(walk);
        Ok(())
    }

    /// Removes object `index`, if it exists.
    pub fn remove_object(&mut self, index: usize) {
        if index < self.objects.len() {
            self.objects.remove(index);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pick_move_scale_add_remove() {
        let mut s = Scene::new("t", Vec::new());
        let can = s.add_object(NewObject::Can, Point::new(0.0, 100.0)).expect("room");
        let wall = s.add_object(NewObject::Wall, Point::new(0.0, 200.0)).expect("room");
        assert_eq!(s.object_at(Point::new(0.0, 95.0), 5.0), Some(can));
        assert_eq!(s.object_at(Point::new(30.0, 201.0), 5.0), Some(wall));
        assert_eq!(s.object_at(Point::new(0.0, 150.0), 5.0), None);
        s.move_object(can, 10.0, -20.0);
        assert_eq!(s.object_at(Point::new(10.0, 80.0), 0.1), Some(can));
        s.scale_object(can, 2.0);
        let truth = s.true_objects();
        assert_eq!(truth[can].shape, Shape::Round { centre: Point::new(10.0, 80.0), radius: 6.6 });
        assert_eq!(truth[wall].label, "wall 2");
        // A wall faces the rig: a ray straight at it echoes.
        let sonar = crate::sonar_config::SonarConfig::default();
        assert_eq!(sonar.true_range(&s, sonarmap_core::pose::Pose::ORIGIN, 90.0).map(|r| r.round()), Some(74.0));
        s.remove_object(can);
        assert_eq!(s.objects.len(), 1);
        assert!(s.validate().is_ok());
        s.scale_object(0, f64::NAN);
        s.move_object(0, 1e9, 0.0);
        assert!(s.validate().is_ok(), "edits stay inside the limits");
        #[cfg(feature = "paths")]
        {
            let person = s.add_object(NewObject::Person, Point::new(0.0, 100.0)).expect("room");
            assert!(s.set_walk(0, Some(Point::new(0.0, 0.0)), 30.0).is_err(), "a wall does not walk");
            assert!(s.set_walk(person, Some(Point::new(100.0, 100.0)), 0.0).is_err());
            assert!(s.set_walk(person, Some(Point::new(1e6, 100.0)), 30.0).is_err());
            assert_eq!(s.set_walk(person, Some(Point::new(100.0, 100.0)), 50.0), Ok(()));
            assert!(s.moves() && s.validate().is_ok());
            let truth = &s.true_objects()[person];
            assert_eq!(truth.centre_at(1.0), Point::new(50.0, 100.0));
            assert_eq!(Scene::from_json(&s.to_json()).as_ref(), Ok(&s), "the walk is saved with the scene");
            assert_eq!(s.set_walk(person, None, 50.0), Ok(()));
            assert!(!s.moves());
        }
    }
}
