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
//! was taken: [`Path::at`] (the core's `truth::Walk`) is the ground truth per reading.

#[cfg(feature = "paths")]
use sonarmap_core::json;
use sonarmap_core::json::{JsonError, Value};
use sonarmap_core::truth::Walk;

/// The fastest a scene object may walk, cm/s (a sprint; people walk at 30–150).
pub const MAX_SPEED_CM_S: f64 = 1_000.0;
/// The most points a path may hold.
pub const MAX_POINTS: usize = 1_000;

#[cfg(not(feature = "paths"))]
pub use standing::{problem, read, walk_of, Path};

/// A walk from an object's centre through `points` at `speed_cm_s`: the core's
/// [`Walk`](sonarmap_core::truth::Walk), so the ground truth the page and the tests judge by
/// moves as the simulated echoes do.
#[cfg(feature = "paths")]
pub use sonarmap_core::truth::Walk as Path;

/// An object's path as its ground truth's walk.
#[cfg(feature = "paths")]
pub fn walk_of(path: &Option<Path>) -> Option<Walk> {
    path.clone()
}

/// Reads `{"points": [[x, y], …], "speed_cm_s": v}` (both required).
#[cfg(feature = "paths")]
pub fn read(v: &Value<'_>, pair: fn(&Value<'_>) -> Result<[f64; 2], JsonError>) -> Result<Path, JsonError> {
    let [points, speed] = v.fields(&["points", "speed_cm_s"], "struct Path", true)?;
    let points = json::required(v, points, "points")?.array()?.iter().map(pair).collect::<Result<_, _>>()?;
    let speed_cm_s = json::required(v, speed, "speed_cm_s")?.f64()?;
    Ok(Path { points, speed_cm_s })
}

/// What is wrong with path `p`, if anything: a speed above 0 and at most [`MAX_SPEED_CM_S`],
/// at most [`MAX_POINTS`] finite points within `limit_cm`. (Fixed messages: the page carries
/// this code, and each formatted one costs it bytes.)
#[cfg(feature = "paths")]
pub fn problem(p: &Path, limit_cm: f64) -> Option<&'static str> {
    if !(p.speed_cm_s.is_finite() && p.speed_cm_s > 0.0 && p.speed_cm_s <= MAX_SPEED_CM_S) {
        return Some("`path.speed_cm_s` must be above 0 and at most 1000 cm/s");
    }
    if p.points.len() > MAX_POINTS {
        return Some("`path.points` holds more than 1000 points");
    }
    let bad = p.points.iter().flatten().any(|v| !v.is_finite() || v.abs() > limit_cm);
    bad.then_some("`path.points` must be finite numbers within ±10000 cm")
}

/// Without feature `paths` (the page's build: its menu offers no moving scene yet, and its
/// budget has no room for them) nothing walks: `Path` has no value, so every walking branch is
/// dead code the compiler drops, and a scene with a `"path"` is refused with a message.
#[cfg(not(feature = "paths"))]
mod standing {
    use super::*;
    use serde::Serialize;
    use sonarmap_core::geometry::Point;

    /// No path: nothing walks.
    pub fn walk_of(path: &Option<Path>) -> Option<Walk> {
        path.as_ref().map(|p| match *p {})
    }

    /// No path: this build does not simulate moving objects.
    #[derive(Clone, Debug, PartialEq, Serialize)]
    pub enum Path {}

    /// Refuses the path: this build does not move objects.
    pub fn read(v: &Value<'_>, _pair: fn(&Value<'_>) -> Result<[f64; 2], JsonError>) -> Result<Path, JsonError> {
        Err(JsonError::new(v.at, "moving objects (`path`) are simulated by the command line only for now"))
    }

    /// Never called: there is no path.
    pub fn problem(p: &Path, _limit_cm: f64) -> Option<&'static str> {
        match *p {}
    }

    impl Path {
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

    /// The walk itself is the core's (`truth::Walk`, tested there); the scene's limits are here.
    #[test]
    fn a_path_is_checked_against_the_scenes_limits() {
        let p = Path { points: vec![[100.0, 0.0], [100.0, 50.0]], speed_cm_s: 50.0 };
        assert!(problem(&p, 10_000.0).is_none());
        assert!(problem(&Path { speed_cm_s: 0.0, ..p.clone() }, 10_000.0).is_some());
        assert!(problem(&Path { points: vec![[f64::NAN, 0.0]], ..p }, 10_000.0).is_some());
    }
}
