//! Objects that walk: a round object (a person) may follow a path of straight segments at a
//! steady speed, so the tracker has something to follow and the ground truth moves with it.
//!
//! In a scene's JSON a round object takes an optional `"path"`:
//!
//! ```json
//! { "kind": "round", "centre": [-250, 150], "radius": 20, "label": "walker",
//!   "path": { "points": [[250, 150]], "speed_cm_s": 50 } }
//! ```
//!
//! The object starts at its `centre` when the rig starts (time 0), walks to each point in turn
//! at `speed_cm_s`, and stays at the last. A scene without paths reads and writes as before.
//! The rig's clock (one settle time per reading) says where the object was when each reading
//! was taken: [`Path::at`] is the ground truth per reading.

use serde::Serialize;
use sonarmap_core::geometry::Point;
#[cfg(feature = "paths")]
use sonarmap_core::json;
use sonarmap_core::json::{JsonError, Value};

/// The fastest a scene object may walk, cm/s (a sprint; people walk at 30–150).
pub const MAX_SPEED_CM_S: f64 = 1_000.0;
/// The most points a path may hold.
pub const MAX_POINTS: usize = 1_000;

#[cfg(not(feature = "paths"))]
pub use standing::Path;

/// A walk from an object's centre through `points` at `speed_cm_s`.
#[cfg(feature = "paths")]
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Path {
    /// The points walked to in turn, `[x, y]` cm.
    pub points: Vec<[f64; 2]>,
    /// The walking speed, cm/s.
    pub speed_cm_s: f64,
}

#[cfg(feature = "paths")]
impl Path {
    /// Reads `{"points": [[x, y], …], "speed_cm_s": v}` (both required).
    pub fn from_json_value(
        v: &Value<'_>,
        pair: fn(&Value<'_>) -> Result<[f64; 2], JsonError>,
    ) -> Result<Path, JsonError> {
        let [points, speed] = v.fields(&["points", "speed_cm_s"], "struct Path", true)?;
        let points = json::required(v, points, "points")?.array()?.iter().map(pair).collect::<Result<_, _>>()?;
        let speed_cm_s = json::required(v, speed, "speed_cm_s")?.f64()?;
        Ok(Path { points, speed_cm_s })
    }

    /// What is wrong with the path, if anything: a speed above 0 and at most
    /// [`MAX_SPEED_CM_S`], at most [`MAX_POINTS`] finite points within `limit_cm`. (Fixed
    /// messages: the page carries this code, and each formatted one costs it bytes.)
    pub fn problem(&self, limit_cm: f64) -> Option<&'static str> {
        if !(self.speed_cm_s.is_finite() && self.speed_cm_s > 0.0 && self.speed_cm_s <= MAX_SPEED_CM_S) {
            return Some("`path.speed_cm_s` must be above 0 and at most 1000 cm/s");
        }
        if self.points.len() > MAX_POINTS {
            return Some("`path.points` holds more than 1000 points");
        }
        let bad = self.points.iter().flatten().any(|v| !v.is_finite() || v.abs() > limit_cm);
        bad.then_some("`path.points` must be finite numbers within ±10000 cm")
    }

    /// Where an object that started at `start` is at `t_s` seconds.
    pub fn at(&self, start: [f64; 2], t_s: f64) -> Point {
        let mut left = (t_s.max(0.0)) * self.speed_cm_s;
        let mut from = Point::new(start[0], start[1]);
        for p in &self.points {
            let to = Point::new(p[0], p[1]);
            let len = from.distance(to);
            if left <= len {
                let k = if len > 0.0 { left / len } else { 0.0 };
                return Point::new(from.x + k * (to.x - from.x), from.y + k * (to.y - from.y));
            }
            left -= len;
            from = to;
        }
        from
    }

    /// The velocity at `t_s`, cm/s (zero once the path has ended).
    pub fn velocity(&self, start: [f64; 2], t_s: f64) -> Point {
        let mut left = (t_s.max(0.0)) * self.speed_cm_s;
        let mut from = Point::new(start[0], start[1]);
        for p in &self.points {
            let to = Point::new(p[0], p[1]);
            let len = from.distance(to);
            if left < len {
                return Point::new((to.x - from.x) / len * self.speed_cm_s, (to.y - from.y) / len * self.speed_cm_s);
            }
            left -= len;
            from = to;
        }
        Point::new(0.0, 0.0)
    }
}

/// Without feature `paths` (the page's build: its menu offers no moving scene yet, and its
/// budget has no room for them) nothing walks: `Path` has no value, so every walking branch is
/// dead code the compiler drops, and a scene with a `"path"` is refused with a message.
#[cfg(not(feature = "paths"))]
mod standing {
    use super::*;

    /// No path: this build does not simulate moving objects.
    #[derive(Clone, Debug, PartialEq, Serialize)]
    pub enum Path {}

    impl Path {
        /// Refuses the path: this build does not move objects.
        pub fn from_json_value(
            v: &Value<'_>,
            _pair: fn(&Value<'_>) -> Result<[f64; 2], JsonError>,
        ) -> Result<Path, JsonError> {
            Err(JsonError::new(v.at, "moving objects (`path`) are simulated by the command line only for now"))
        }

        /// Never called: there is no path.
        pub fn problem(&self, _limit_cm: f64) -> Option<&'static str> {
            match *self {}
        }

        /// Never called: there is no path.
        pub fn at(&self, _start: [f64; 2], _t_s: f64) -> Point {
            match *self {}
        }

        /// Never called: there is no path.
        pub fn velocity(&self, _start: [f64; 2], _t_s: f64) -> Point {
            match *self {}
        }
    }
}

#[cfg(all(test, feature = "paths"))]
mod tests {
    use super::*;

    #[test]
    fn walks_each_segment_at_its_speed_and_stops_at_the_end() {
        let p = Path { points: vec![[100.0, 0.0], [100.0, 50.0]], speed_cm_s: 50.0 };
        assert_eq!(p.at([0.0, 0.0], 0.0), Point::new(0.0, 0.0));
        assert_eq!(p.at([0.0, 0.0], 1.0), Point::new(50.0, 0.0));
        assert_eq!(p.at([0.0, 0.0], 2.5), Point::new(100.0, 25.0));
        assert_eq!(p.at([0.0, 0.0], 60.0), Point::new(100.0, 50.0));
        assert_eq!(p.velocity([0.0, 0.0], 2.5), Point::new(0.0, 50.0));
        assert_eq!(p.velocity([0.0, 0.0], 60.0), Point::new(0.0, 0.0));
        assert!(p.problem(10_000.0).is_none());
        assert!(Path { speed_cm_s: 0.0, ..p.clone() }.problem(10_000.0).is_some());
        assert!(Path { points: vec![[f64::NAN, 0.0]], ..p }.problem(10_000.0).is_some());
    }
}
