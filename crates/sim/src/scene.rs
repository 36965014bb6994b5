//! A 2D scene for the simulated rig: walls, boxes and round objects in cm, and where the rig stands.
//!
//! The frame is the world frame of [`sonarmap_core::pose`]: with the default pose the rig is at the
//! origin facing +y, and bearings follow the crate's convention (0° = +x, 90° = ahead,
//! counter-clockwise). A scene is JSON, each object tagged by `"kind"`:
//!
//! ```json
//! { "name": "my desk",
//!   "objects": [
//!     { "kind": "wall", "a": [-150, 120], "b": [150, 120] },
//!     { "kind": "box", "centre": [0, 100], "width": 50, "depth": 4, "angle_deg": 0, "label": "monitor" },
//!     { "kind": "round", "centre": [-60, 60], "radius": 4, "label": "mug" } ],
//!   "poses": [ { "x": 0, "y": 0, "heading_deg": 0 } ],
//!   "sonar": { "noise_cm": 0.5 } }
//! ```
//!
//! `poses` (optional) is the rig's path, one pose per sweep; `announce` (optional: `"poses"`,
//! the default, `"stops"` or `"nothing"`) is what the rig prints when it is moved along it (see
//! [`Announce`]); `sonar` (optional) overrides
//! [`SonarConfig`] fields. [`Scene::from_json`] refuses what no room holds (see [`LIMIT_CM`]).

use std::fmt;

use serde::Serialize;
use sonarmap_core::json::{self, Json, JsonError, Value};

use crate::sonar_config::{SonarConfig, SonarError};
use crate::walk::Path;
use sonarmap_core::geometry::Point;
use sonarmap_core::pose::Pose;

/// No coordinate or size may lie beyond ±this many cm (100 m: far past the sensor's 4 m).
pub const LIMIT_CM: f64 = 10_000.0;
/// At most this many objects in a scene (each reading casts every ray at every object).
pub const MAX_OBJECTS: usize = 1_000;
/// At most this many poses in a path.
pub const MAX_POSES: usize = 10_000;

/// One thing in the scene.
///
/// Read from the parsed JSON by hand (`Object::from_json_value`, below: core's small reader
/// rather than serde's deserializer, whose copy for each type cost the page's module several kB),
/// with serde's messages (unknown variant, unknown, missing or duplicate field) and the line and
/// column.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Object {
    /// A flat segment from `a` to `b` (cm): a wall, a shelf front. Echoes only near its normal.
    Wall {
        /// One end, `[x, y]` cm.
        a: [f64; 2],
        /// The other end, `[x, y]` cm.
        b: [f64; 2],
        /// A name for the ground truth (optional).
        #[serde(skip_serializing_if = "Option::is_none")]
        label: Option<String>,
    },
    /// A rectangle: `width` along its own x axis, `depth` along its y, turned `angle_deg`
    /// counter-clockwise about `centre`. Its four faces are flat like walls.
    Box {
        /// Centre, `[x, y]` cm.
        centre: [f64; 2],
        /// Size along the box's x axis, cm.
        width: f64,
        /// Size along the box's y axis, cm.
        depth: f64,
        /// Turn of the box, degrees counter-clockwise (0 when a scene leaves it out).
        angle_deg: f64,
        /// A name for the ground truth (optional).
        #[serde(skip_serializing_if = "Option::is_none")]
        label: Option<String>,
    },
    /// A cylinder seen from above: a can (r ≈ 3–4 cm), a table leg (2–3), a person (≈ 20).
    /// Round objects scatter back from any direction.
    Round {
        /// Centre, `[x, y]` cm: where it stands (or, with a path, where it starts).
        centre: [f64; 2],
        /// Radius, cm.
        radius: f64,
        /// A name for the ground truth (optional).
        #[serde(skip_serializing_if = "Option::is_none")]
        label: Option<String>,
        /// A walk from the centre (optional; see [`crate::walk`]).
        #[serde(skip_serializing_if = "Option::is_none")]
        path: Option<Path>,
    },
}

/// What kind of object a truth belongs to (matching usually ignores walls).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TruthKind {
    /// A wall: not an "object" to find.
    Wall,
    /// A box.
    Box,
    /// A round object.
    Round,
}

/// Where an object really is, to compare cluster estimates with.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Truth {
    /// The centre (round objects and boxes) or the midpoint (walls), world frame, cm.
    pub point: Point,
    /// Half the object's largest extent: the radius, half a box's diagonal, half a wall's length.
    pub size_cm: f64,
    /// The object's label, or its kind.
    pub label: String,
    /// What it is.
    pub kind: TruthKind,
}

/// The kinds of object, as `"kind"` names them.
const KINDS: &[&str] = &["wall", "box", "round"];
/// Every key an object may have (each kind takes some: see [`fields_of`]).
const KEYS: &[&str] = &["kind", "a", "b", "centre", "width", "depth", "angle_deg", "radius", "label", "path"];

/// The fields of the kind `KINDS[kind]`, in the order serde's messages list them.
fn fields_of(kind: usize) -> &'static [&'static str] {
    match kind {
        0 => &["a", "b", "label"],
        1 => &["centre", "width", "depth", "angle_deg", "label"],
        _ => &["centre", "radius", "label", "path"],
    }
}

/// An `[x, y]` pair, with serde's messages for a wrong length.
fn pair(v: &Value<'_>) -> Result<[f64; 2], JsonError> {
    const EXPECTED: &str = "an array of length 2";
    let items = v.array().map_err(|_| v.invalid_type(EXPECTED))?;
    match items {
        [x, y] => Ok([x.f64()?, y.f64()?]),
        [x, y, ..] => {
            x.f64()?;
            y.f64()?;
            Err(JsonError::new(v.at, format!("invalid length {}, expected 2 elements in sequence", items.len())))
        }
        _ => Err(JsonError::new(v.at, format!("invalid length {}, expected {EXPECTED}", items.len()))),
    }
}

impl Object {
    /// Reads one object (keys in any order, `"kind"` may come last) from parsed JSON.
    fn from_json_value(v: &Value<'_>) -> Result<Object, JsonError> {
        let Json::Object(pairs) = &v.json else {
            return Err(v.invalid_type("an object with a \"kind\" (wall, box or round)"));
        };
        let mut found: [Option<&Value<'_>>; 10] = [None; 10];
        let kind_named = pairs.iter().find(|(k, _)| k == "kind").and_then(|(_, v)| v.str().ok());
        for (key, value) in pairs {
            let Some(i) = KEYS.iter().position(|k| *k == key) else {
                // Named against the kind's fields when the kind is known.
                let fields = kind_named.and_then(|k| KINDS.iter().position(|n| *n == k)).map_or(KEYS, fields_of);
                return Err(json::unknown_field(value.at, key, fields));
            };
            if found[i].replace(value).is_some() {
                return Err(JsonError::new(value.at, format!("duplicate field `{}`", KEYS[i])));
            }
        }
        let [kind, a, b, centre, width, depth, angle_deg, radius, label, path] = found;
        let kind = json::required(v, kind, "kind")?.str()?;
        let k = KINDS.iter().position(|n| *n == kind).ok_or_else(|| {
            JsonError::new(v.at, format!("unknown variant `{kind}`, expected {}", json::one_of(KINDS)))
        })?;
        let fields = fields_of(k);
        let stray = found.iter().enumerate().skip(1).find(|(i, f)| f.is_some() && !fields.contains(&KEYS[*i]));
        if let Some((i, Some(value))) = stray {
            return Err(json::unknown_field(value.at, KEYS[i], fields));
        }
        let label = label.map(Value::opt_string).transpose()?.flatten();
        let need = |value, name| json::required(v, value, name);
        Ok(match k {
            0 => Object::Wall { a: pair(need(a, "a")?)?, b: pair(need(b, "b")?)?, label },
            1 => Object::Box {
                centre: pair(need(centre, "centre")?)?,
                width: need(width, "width")?.f64()?,
                depth: need(depth, "depth")?.f64()?,
                angle_deg: angle_deg.map(Value::f64).transpose()?.unwrap_or(0.0),
                label,
            },
            _ => Object::Round {
                centre: pair(need(centre, "centre")?)?,
                radius: need(radius, "radius")?.f64()?,
                label,
                path: path.map(|p| crate::walk::read(p, pair)).transpose()?,
            },
        })
    }
}

fn pt(p: [f64; 2]) -> Point {
    Point::new(p[0], p[1])
}

impl Object {
    /// The kind's name as in JSON.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Object::Wall { .. } => "wall",
            Object::Box { .. } => "box",
            Object::Round { .. } => "round",
        }
    }

    /// The ground truth of this object.
    pub fn truth(&self) -> Truth {
        let (point, size_cm, kind, label) = match self {
            Object::Wall { a, b, label } => {
                let (a, b) = (pt(*a), pt(*b));
                (Point::new((a.x + b.x) / 2.0, (a.y + b.y) / 2.0), a.distance(b) / 2.0, TruthKind::Wall, label)
            }
            Object::Box { centre, width, depth, label, .. } => {
                (pt(*centre), libm::hypot(*width, *depth) / 2.0, TruthKind::Box, label)
            }
            Object::Round { centre, radius, label, .. } => (pt(*centre), *radius, TruthKind::Round, label),
        };
        Truth { point, size_cm, label: label.clone().unwrap_or_else(|| self.kind_name().to_string()), kind }
    }

    /// Where the object is `t_s` seconds after the rig started (its centre unless it walks).
    pub fn centre_at(&self, t_s: f64) -> Option<Point> {
        match self {
            Object::Round { centre, path: Some(p), .. } => Some(p.at(*centre, t_s)),
            Object::Round { centre, .. } | Object::Box { centre, .. } => Some(pt(*centre)),
            Object::Wall { .. } => None,
        }
    }

    /// True when it walks a path.
    pub fn walks(&self) -> bool {
        matches!(self, Object::Round { path: Some(_), .. })
    }

    /// The ground truth of this object `t_s` seconds after the rig started.
    pub fn truth_at(&self, t_s: f64) -> Truth {
        let mut t = self.truth();
        if let (true, Some(c)) = (self.walks(), self.centre_at(t_s)) {
            t.point = c;
        }
        t
    }

    /// The flat faces of a wall or box as segments (a box's in order around it); none for round.
    pub fn segments(&self) -> Vec<(Point, Point)> {
        match self {
            Object::Wall { a, b, .. } => vec![(pt(*a), pt(*b))],
            Object::Box { centre, width, depth, angle_deg, .. } => {
                let (s, c) = sonarmap_core::geometry::sin_cos_deg(*angle_deg);
                let (hw, hd) = (width / 2.0, depth / 2.0);
                let corner = |u: f64, v: f64| Point::new(centre[0] + c * u - s * v, centre[1] + s * u + c * v);
                let k = [corner(-hw, -hd), corner(hw, -hd), corner(hw, hd), corner(-hw, hd)];
                (0..4).map(|i| (k[i], k[(i + 1) % 4])).collect()
            }
            Object::Round { .. } => Vec::new(),
        }
    }

    /// Checks the numbers of this object; `index` names it in the error.
    fn validate(&self, index: usize) -> Result<(), SceneError> {
        let kind = self.kind_name();
        let err = |problem| Err(SceneError::Object { index, kind, problem });
        let coords: Vec<(&'static str, f64)> = match self {
            Object::Wall { a, b, .. } => vec![("a", a[0]), ("a", a[1]), ("b", b[0]), ("b", b[1])],
            Object::Box { centre, .. } | Object::Round { centre, .. } => {
                vec![("centre", centre[0]), ("centre", centre[1])]
            }
        };
        let sizes: Vec<(&'static str, f64)> = match self {
            Object::Wall { .. } => Vec::new(),
            Object::Box { width, depth, .. } => vec![("width", *width), ("depth", *depth)],
            Object::Round { radius, .. } => vec![("radius", *radius)],
        };
        for &(field, v) in coords.iter().chain(&sizes) {
            if !v.is_finite() {
                return err(Problem::NotFinite { field });
            }
            if v.abs() > LIMIT_CM {
                return err(Problem::TooLarge { field, value: v });
            }
        }
        for &(field, v) in &sizes {
            if v <= 0.0 {
                return err(Problem::NotPositive { field, value: v });
            }
        }
        if let Object::Round { path: Some(p), .. } = self {
            if let Some(why) = crate::walk::problem(p, LIMIT_CM) {
                return err(Problem::Path(why));
            }
        }
        match self {
            Object::Wall { a, b, .. } if a == b => err(Problem::ZeroLength),
            Object::Box { angle_deg, .. } if !angle_deg.is_finite() => err(Problem::NotFinite { field: "angle_deg" }),
            _ => Ok(()),
        }
    }
}

/// A room, the rig's path through it, and the sensor.
///
/// Read from parsed JSON by hand (serde's messages, a smaller module than serde's deserializer).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scene {
    /// A short name (shown in the rig's hello line and the page).
    pub name: String,
    /// What is in the room.
    pub objects: Vec<Object>,
    /// The rig's path: the pose of sweep 1, 2, …; the last is kept after the path ends. Empty:
    /// the rig stays at the origin facing +y.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub poses: Vec<Pose>,
    /// What the rig says when it is moved along its path (our firmware's dialect only).
    #[serde(skip_serializing_if = "Announce::is_default")]
    pub announce: Announce,
    /// The sensor model.
    pub sonar: SonarConfig,
}

/// What a rig carried to a new pose prints before its next sweep: the pose (a robot that knows
/// where it is), only that it moved (`#stop`: carried by hand, its pose to be estimated from
/// the sweeps), or nothing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Announce {
    /// `#pose,x,y,heading`.
    #[default]
    Poses,
    /// `#stop`.
    Stops,
    /// Nothing.
    Nothing,
}

impl Announce {
    fn is_default(&self) -> bool {
        *self == Announce::Poses
    }

    /// The names, as JSON writes them.
    const NAMES: [&'static str; 3] = ["poses", "stops", "nothing"];

    fn from_json_value(v: &Value<'_>) -> Result<Announce, JsonError> {
        let name = v.str()?;
        let at = Self::NAMES.iter().position(|n| *n == name).ok_or_else(|| {
            JsonError::new(v.at, format!("unknown variant `{name}`, expected {}", json::one_of(&Self::NAMES)))
        })?;
        Ok([Announce::Poses, Announce::Stops, Announce::Nothing][at])
    }
}

/// One pose of a path: `{"x", "y", "heading_deg"}` (other keys ignored, as serde's derive
/// does) or `[x, y, heading_deg]`.
fn pose(v: &Value<'_>) -> Result<Pose, JsonError> {
    const EXPECTED: &str = "struct Pose";
    if let Json::Array(_) = v.json {
        let [x, y, h] = v.tuple::<3>("struct Pose with 3 elements")?;
        return Ok(Pose { x: x.f64()?, y: y.f64()?, heading_deg: h.f64()? });
    }
    let [x, y, h] = v.fields(&["x", "y", "heading_deg"], EXPECTED, false)?;
    let need = |value, name| json::required(v, value, name).and_then(Value::f64);
    Ok(Pose { x: need(x, "x")?, y: need(y, "y")?, heading_deg: need(h, "heading_deg")? })
}

impl Scene {
    /// Reads a scene's keys in any order from parsed JSON; only `objects` is required.
    fn from_json_value(v: &Value<'_>) -> Result<Scene, JsonError> {
        let [name, objects, poses, announce, sonar] =
            v.fields(&["name", "objects", "poses", "announce", "sonar"], "struct Scene", true)?;
        let mut scene = Scene::new("", Vec::new());
        if let Some(name) = name {
            scene.name = name.str()?.to_string();
        }
        scene.objects = json::required(v, objects, "objects")?
            .array()?
            .iter()
            .map(Object::from_json_value)
            .collect::<Result<_, _>>()?;
        if let Some(poses) = poses {
            scene.poses = poses.array()?.iter().map(pose).collect::<Result<_, _>>()?;
        }
        if let Some(announce) = announce {
            scene.announce = Announce::from_json_value(announce)?;
        }
        if let Some(sonar) = sonar {
            scene.sonar = SonarConfig::from_json_value(sonar)?;
        }
        Ok(scene)
    }
}

impl Scene {
    /// A scene with these objects, the rig at the origin and the default sensor.
    pub fn new(name: &str, objects: Vec<Object>) -> Self {
        Scene {
            name: name.to_string(),
            objects,
            poses: Vec::new(),
            announce: Announce::Poses,
            sonar: SonarConfig::default(),
        }
    }

    /// Reads and checks a scene from JSON (see the module docs).
    pub fn from_json(text: &str) -> Result<Scene, SceneError> {
        let located = |e: JsonError| SceneError::Json(e.located(text));
        let scene = json::parse(text).and_then(|v| Scene::from_json_value(&v)).map_err(located)?;
        scene.validate()?;
        Ok(scene)
    }

    /// The scene as pretty JSON (what [`Self::from_json`] reads back).
    pub fn to_json(&self) -> String {
        // A scene is plain numbers, strings and lists: serialising it cannot fail.
        // serde_json's bytes without serde_json in the page (core::pretty).
        sonarmap_core::pretty::to_string_pretty(self).unwrap_or_default()
    }

    /// Checks every number: finite, within [`LIMIT_CM`], sizes above zero, at most
    /// [`MAX_OBJECTS`] objects; the sensor's settings in range.
    pub fn validate(&self) -> Result<(), SceneError> {
        if self.objects.len() > MAX_OBJECTS {
            return Err(SceneError::TooManyObjects(self.objects.len()));
        }
        if self.poses.len() > MAX_POSES {
            return Err(SceneError::TooManyPoses(self.poses.len()));
        }
        for (i, o) in self.objects.iter().enumerate() {
            o.validate(i)?;
        }
        for (index, p) in self.poses.iter().enumerate() {
            for (field, v) in [("x", p.x), ("y", p.y), ("heading_deg", p.heading_deg)] {
                if !v.is_finite() {
                    return Err(SceneError::Pose { index, problem: Problem::NotFinite { field } });
                }
                if v.abs() > LIMIT_CM {
                    return Err(SceneError::Pose { index, problem: Problem::TooLarge { field, value: v } });
                }
            }
        }
        self.sonar.validate().map_err(SceneError::Sonar)
    }

    /// The ground truth of every object, in order.
    pub fn truths(&self) -> Vec<Truth> {
        self.objects.iter().map(Object::truth).collect()
    }

    /// The ground truth of every object `t_s` seconds after the rig started: where each
    /// walking object was then (the rig's clock gives each reading's time).
    pub fn truths_at(&self, t_s: f64) -> Vec<Truth> {
        self.objects.iter().map(|o| o.truth_at(t_s)).collect()
    }

    /// True when some object walks.
    pub fn moves(&self) -> bool {
        self.objects.iter().any(Object::walks)
    }

    /// The pose of sweep `sweep` (0-based): the path's, the last one after it ends, or the origin.
    pub fn pose_for_sweep(&self, sweep: usize) -> Pose {
        self.poses.get(sweep).or(self.poses.last()).copied().unwrap_or(Pose::ORIGIN)
    }
}

/// What is wrong with one number of a scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Problem {
    /// Not a finite number.
    NotFinite {
        /// The field.
        field: &'static str,
    },
    /// Beyond ±[`LIMIT_CM`].
    TooLarge {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A size of zero or less.
    NotPositive {
        /// The field.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// A wall whose two ends are the same point.
    ZeroLength,
    /// A path that cannot be walked (the message says why).
    Path(&'static str),
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::NotFinite { field } => write!(f, "`{field}` must be a finite number"),
            Problem::TooLarge { field, value } => {
                write!(
                    f,
                    "`{field}` is {} cm, beyond ±{} cm (scenes are in centimetres)",
                    sonarmap_core::numfmt::floatfmt::shortest(*value),
                    sonarmap_core::numfmt::floatfmt::shortest(LIMIT_CM)
                )
            }
            Problem::NotPositive { field, value } => {
                write!(
                    f,
                    "`{field}` must be greater than 0 cm, not {}",
                    sonarmap_core::numfmt::floatfmt::shortest(*value)
                )
            }
            Problem::ZeroLength => write!(f, "its ends `a` and `b` are the same point"),
            Problem::Path(why) => f.write_str(why),
        }
    }
}

/// A scene that cannot be used; the message says what to change.
#[derive(Clone, Debug, PartialEq)]
pub enum SceneError {
    /// Not JSON of a scene (serde's message, with line and column).
    Json(String),
    /// More than [`MAX_OBJECTS`] objects.
    TooManyObjects(usize),
    /// More than [`MAX_POSES`] poses.
    TooManyPoses(usize),
    /// An object with a bad number; `index` is its 0-based place in `objects`.
    Object {
        /// 0-based index in `objects`.
        index: usize,
        /// Its kind.
        kind: &'static str,
        /// What is wrong.
        problem: Problem,
    },
    /// A pose with a bad number; `index` is its 0-based place in `poses`.
    Pose {
        /// 0-based index in `poses`.
        index: usize,
        /// What is wrong.
        problem: Problem,
    },
    /// A sensor setting out of range.
    Sonar(SonarError),
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            // The JSON reader quotes a bad value whole (a 70 KB string): bounded here.
            SceneError::Json(m) => write!(f, "not a scene: {}", sonarmap_core::excerpt::excerpt_to(m, 200)),
            SceneError::TooManyObjects(n) => write!(f, "{n} objects is too many: a scene holds at most {MAX_OBJECTS}"),
            SceneError::TooManyPoses(n) => write!(f, "{n} poses is too many: a path holds at most {MAX_POSES}"),
            SceneError::Object { index, kind, problem } => write!(f, "objects[{index}] ({kind}): {problem}"),
            SceneError::Pose { index, problem } => write!(f, "poses[{index}]: {problem}"),
            SceneError::Sonar(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SceneError {}

#[cfg(test)]
mod tests {
    use super::*;

    fn round(x: f64, y: f64, r: f64) -> Object {
        Object::Round { centre: [x, y], radius: r, label: None, path: None }
    }

    #[test]
    fn the_json_is_serde_jsons() {
        // The page writes scenes with core::pretty; it must be serde_json's bytes.
        let names = crate::presets::PRESETS.iter().chain(crate::presets::MOVING_PRESETS).chain(crate::tours::TOURS);
        let scenes: Vec<Scene> = names.filter_map(|name| Scene::named(name)).collect();
        assert!(scenes.len() >= crate::presets::PRESETS.len());
        for scene in scenes {
            assert_eq!(scene.to_json(), serde_json::to_string_pretty(&scene).expect("serializes"), "{}", scene.name);
        }
    }

    #[test]
    fn json_round_trip_with_defaults() {
        let text = r#"{ "name": "t", "objects": [
            { "kind": "wall", "a": [-100, 100], "b": [100, 100] },
            { "kind": "box", "centre": [0, 50], "width": 20, "depth": 10, "label": "crate" },
            { "kind": "round", "centre": [30, 40], "radius": 3.5 } ] }"#;
        let s = Scene::from_json(text).expect("valid scene");
        assert_eq!(s.objects.len(), 3);
        assert_eq!(s.sonar, SonarConfig::default());
        assert!(s.poses.is_empty());
        assert_eq!(Scene::from_json(&s.to_json()), Ok(s.clone()));
        let t = s.truths();
        assert_eq!((t[0].point, t[0].size_cm, t[0].kind), (Point::new(0.0, 100.0), 100.0, TruthKind::Wall));
        assert_eq!((t[1].label.as_str(), t[1].kind), ("crate", TruthKind::Box));
        assert!((t[1].size_cm - 125f64.sqrt()).abs() < 1e-12);
        assert_eq!((t[2].point, t[2].size_cm, t[2].label.as_str()), (Point::new(30.0, 40.0), 3.5, "round"));
    }

    #[test]
    fn box_faces_go_round_the_rectangle() {
        let b = Object::Box { centre: [0.0, 0.0], width: 4.0, depth: 2.0, angle_deg: 90.0, label: None };
        let s = b.segments();
        assert_eq!(s.len(), 4);
        // Turned a quarter: the 4 cm side now runs along y.
        assert!((s[0].0.x - 1.0).abs() < 1e-12 && (s[0].0.y + 2.0).abs() < 1e-12, "{:?}", s[0]);
        for i in 0..4 {
            assert_eq!(s[i].1, s[(i + 1) % 4].0);
        }
    }

    #[test]
    fn refuses_absurd_scenes_naming_the_object() {
        let msg = |text: &str| Scene::from_json(text).expect_err("refused").to_string();
        let m = msg(
            r#"{"objects":[{"kind":"round","centre":[0,50],"radius":3},{"kind":"round","centre":[0,50],"radius":-2}]}"#,
        );
        assert!(m.contains("objects[1] (round)") && m.contains("radius") && m.contains("greater than 0"), "{m}");
        let m = msg(r#"{"objects":[{"kind":"wall","a":[0,0],"b":[20000,0]}]}"#);
        assert!(m.contains("objects[0] (wall)") && m.contains("10000"), "{m}");
        let m = msg(r#"{"objects":[{"kind":"box","centre":[0,50],"width":0,"depth":3}]}"#);
        assert!(m.contains("width"), "{m}");
        let m = msg(r#"{"objects":[{"kind":"wall","a":[5,5],"b":[5,5]}]}"#);
        assert!(m.contains("same point"), "{m}");
        let m = msg(r#"{"objects":[{"kind":"round","centre":[0,50],"radius":1e400}]}"#);
        assert!(m.contains("not a scene") || m.contains("finite"), "{m}");
        let m = msg(r#"{"objects":[{"kind":"blob","centre":[0,50]}]}"#);
        assert!(m.contains("blob") && m.contains("line"), "{m}");
        let m = msg(r#"{"objects":[{"kind":"round","centre":[0,50],"radious":3}]}"#);
        assert!(m.contains("radious"), "{m}");
        let m = msg(r#"{"objects":[], "poses":[{"x":0,"y":0,"heading_deg":1e9}]}"#);
        assert!(m.contains("poses[0]") && m.contains("heading_deg"), "{m}");
        let m = msg(r#"{"objects":[], "sonar":{"max_range_cm":-1}}"#);
        assert!(m.contains("sonar.max_range_cm"), "{m}");
        let many = Scene::new("many", (0..=MAX_OBJECTS).map(|i| round(i as f64, 100.0, 1.0)).collect());
        assert_eq!(many.validate(), Err(SceneError::TooManyObjects(MAX_OBJECTS + 1)));
        assert!(Scene::from_json(&many.to_json()).expect_err("too many").to_string().contains("at most 1000"));
    }

    #[test]
    fn objects_read_in_any_key_order_with_serdes_messages() {
        let s = Scene::from_json(r#"{"objects":[{"a":[0,50],"b":[1,2],"label":null,"kind":"wall"}]}"#);
        assert_eq!(s.map(|s| s.objects), Ok(vec![Object::Wall { a: [0.0, 50.0], b: [1.0, 2.0], label: None }]));
        let msg = |text: &str| Scene::from_json(text).expect_err("refused").to_string();
        for (text, says) in [
            (r#"{"objects":[{"centre":[0,50],"radius":3}]}"#, "missing field `kind`"),
            (r#"{"objects":[{"kind":"round","centre":[0,50]}]}"#, "missing field `radius`"),
            (
                r#"{"objects":[{"kind":"wall","a":[0,5],"b":[1,2],"radius":3}]}"#,
                "unknown field `radius`, expected one of `a`, `b`, `label`",
            ),
            (r#"{"objects":[{"kind":"wall","a":[0,5],"a":[1,2]}]}"#, "duplicate field `a`"),
            (r#"{"objects":[{"kind":"wall","a":[0,5,3],"b":[1,2]}]}"#, "invalid length 3, expected 2 elements"),
            (r#"{"objects":[{"kind":"box","centre":"x","width":1,"depth":2}]}"#, "expected an array of length 2"),
            (r#"{"name":"no objects"}"#, "missing field `objects`"),
            (r#"{"objects":[],"object":[]}"#, "unknown field `object`, expected one of `name`, `objects`"),
            (r#"{"objects":[],"objects":[]}"#, "duplicate field `objects`"),
        ] {
            let m = msg(text);
            assert!(m.contains(says) && m.contains("line 1 column"), "{m}");
        }
    }

    #[test]
    fn a_walking_object_reads_writes_and_moves() {
        let text = r#"{"objects":[{"kind":"round","centre":[-100,150],"radius":20,
            "path":{"points":[[100,150]],"speed_cm_s":50}}]}"#;
        let s = Scene::from_json(text).expect("a walker");
        assert!(s.moves());
        assert_eq!(Scene::from_json(&s.to_json()), Ok(s.clone()));
        assert_eq!(s.truths_at(2.0)[0].point, Point::new(0.0, 150.0));
        assert_eq!(s.truths()[0].point, Point::new(-100.0, 150.0));
        // Scenes without paths write as before.
        assert!(!Scene::new("still", vec![round(0.0, 50.0, 3.0)]).to_json().contains("path"));
        let msg = |text: &str| Scene::from_json(text).expect_err("refused").to_string();
        let m = msg(r#"{"objects":[{"kind":"round","centre":[0,50],"radius":3,"path":{"points":[],"speed_cm_s":0}}]}"#);
        assert!(m.contains("objects[0] (round)") && m.contains("speed_cm_s"), "{m}");
        let m = msg(r#"{"objects":[{"kind":"round","centre":[0,50],"radius":3,"path":{"points":[[1,2]]}}]}"#);
        assert!(m.contains("missing field `speed_cm_s`"), "{m}");
        let m = msg(r#"{"objects":[{"kind":"wall","a":[0,5],"b":[1,2],"path":{}}]}"#);
        assert!(m.contains("unknown field `path`"), "{m}");
    }

    #[test]
    fn the_path_holds_its_last_pose() {
        let mut s = Scene::new("p", vec![round(0.0, 50.0, 3.0)]);
        assert_eq!(s.pose_for_sweep(5), Pose::ORIGIN);
        let p = |y| Pose { x: 0.0, y, heading_deg: 0.0 };
        s.poses = vec![p(0.0), p(10.0)];
        assert_eq!((s.pose_for_sweep(1), s.pose_for_sweep(9)), (p(10.0), p(10.0)));
    }
}
