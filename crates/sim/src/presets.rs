//! Named scenes: what the page's simulator menu and `sonarmap simulate --scene NAME` offer.
//!
//! All in cm, the rig at the origin facing +y unless the scene has a path. Each preset is
//! tested (below) to decode cleanly and to have every round object and box found by the
//! default clustering.

use super::scene::{Object, Scene};
use sonarmap_core::pose::Pose;

/// The presets' names, the first open's demo first. Everything in them stands still.
pub const PRESETS: &[&str] = &["demo", "empty-room", "three-cans", "two-close", "cluttered-desk", "corridor"];

/// The presets where people walk (for the tracker: `sonarmap track`), listed apart so the
/// static presets' claims (every object found in every sweep where it stands) stay theirs.
pub const MOVING_PRESETS: &[&str] = &["person-crossing", "two-crossing"];

/// A walking person's radius, cm (a body seen from above).
#[cfg(feature = "paths")]
const PERSON_R: f64 = 20.0;

/// A person starting at `from` and walking to `to` at `speed_cm_s`.
#[cfg(feature = "paths")]
fn walker(label: &str, from: [f64; 2], to: [f64; 2], speed_cm_s: f64) -> Object {
    let path = Some(crate::walk::Path { points: vec![to], speed_cm_s });
    Object::Round { centre: from, radius: PERSON_R, label: Some(label.to_string()), path }
}

fn wall(a: [f64; 2], b: [f64; 2]) -> Object {
    Object::Wall { a, b, label: None }
}

fn round(label: &str, centre: [f64; 2], radius: f64) -> Object {
    Object::Round { centre, radius, label: Some(label.to_string()), path: None }
}

/// A round object `range` cm out at bearing `bearing_deg` from the origin.
fn round_at(label: &str, bearing_deg: f64, range: f64, radius: f64) -> Object {
    // To the millimetre: the JSON reads well and reads back to the same numbers.
    let p = sonarmap_core::geometry::Point::from_polar(range, bearing_deg);
    round(label, [(p.x * 10.0).round() / 10.0, (p.y * 10.0).round() / 10.0], radius)
}

/// The four walls of a room from `x0,y0` to `x1,y1`.
fn room(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Object> {
    vec![wall([x0, y1], [x1, y1]), wall([x1, y0], [x1, y1]), wall([x0, y0], [x0, y1]), wall([x0, y0], [x1, y0])]
}

/// A drinks can: 66 mm across.
const CAN_R: f64 = 3.3;

impl Scene {
    /// Any scene with a name: a preset, a moving preset ([`MOVING_PRESETS`]) or a tour
    /// ([`crate::tours::TOURS`]). The CLI's `--scene` and the tests; the page's menu offers the
    /// presets and the moving ones ([`Self::offered`]), so its module carries no tour.
    pub fn named(name: &str) -> Option<Scene> {
        Self::offered(name).or_else(|| crate::tours::tour(name.trim()))
    }

    /// What the page's Scene menu offers: a preset ([`PRESETS`]) or a moving one
    /// ([`MOVING_PRESETS`]; none without feature `paths`).
    pub fn offered(name: &str) -> Option<Scene> {
        Self::preset(name).or_else(|| moving(name.trim()))
    }

    /// The preset called `name` (see [`PRESETS`]), if there is one.
    pub fn preset(name: &str) -> Option<Scene> {
        let objects = match name.trim() {
            "demo" => return Some(Scene::default_demo()),
            // A 300 × 250 cm room, the rig 50 cm from the wall behind it: only the walls'
            // square-on parts echo (ahead, and the side walls near 0° and 180°).
            "empty-room" => room(-150.0, -50.0, 150.0, 200.0),
            "three-cans" => vec![
                round_at("can 1", 45.0, 80.0, CAN_R),
                round_at("can 2", 100.0, 120.0, CAN_R),
                round_at("can 3", 150.0, 60.0, CAN_R),
            ],
            // 15.1 cm apart, the far one 3° beside and 14 cm behind the near one, so the beam
            // hears the near can, then (once it leaves the beam) the far one: a ~12 cm jump in
            // range. Side by side at one range the 15° beam would smear them into one arc at any
            // threshold; exactly behind, the near can would hide the far one.
            "two-close" => vec![round_at("near can", 80.25, 100.0, CAN_R), round_at("far can", 83.25, 114.0, CAN_R)],
            // A desk against a wall, a monitor on it, and small things around.
            "cluttered-desk" => vec![
                wall([-150.0, 120.0], [150.0, 120.0]),
                Object::Box {
                    centre: [0.0, 100.0],
                    width: 50.0,
                    depth: 4.0,
                    angle_deg: 0.0,
                    label: Some("monitor".into()),
                },
                round("mug", [-60.0, 60.0], 4.0),
                round("pen pot", [45.0, 40.0], 3.5),
                round("can", [95.0, 35.0], CAN_R),
                round("table leg", [-100.0, 20.0], 2.5),
            ],
            "corridor" => return Some(corridor()),
            _ => return None,
        };
        Some(Scene::new(name.trim(), objects))
    }

    /// The first page open's scene: three cans and a parcel in a room.
    pub fn default_demo() -> Scene {
        let mut objects = room(-180.0, -40.0, 180.0, 230.0);
        objects.extend([
            round_at("can 1", 45.0, 80.0, CAN_R),
            round_at("can 2", 100.0, 120.0, CAN_R),
            round_at("can 3", 150.0, 60.0, CAN_R),
            // Turned to face the rig, so its front face echoes (see the specular test).
            Object::Box {
                centre: [60.0, 150.0],
                width: 30.0,
                depth: 20.0,
                angle_deg: -15.0,
                label: Some("parcel".into()),
            },
        ]);
        Scene::new("demo", objects)
    }
}

/// The moving preset called `name` (see [`MOVING_PRESETS`]), if there is one (none without
/// feature `paths`).
#[cfg(not(feature = "paths"))]
fn moving(_name: &str) -> Option<Scene> {
    None
}

/// The moving preset called `name` (see [`MOVING_PRESETS`]), if there is one.
#[cfg(feature = "paths")]
fn moving(name: &str) -> Option<Scene> {
    let objects = match name {
        // A person crossing the room at 35 cm/s, 150 cm ahead, behind two cans, in front of
        // the back wall, and out of the sensor's reach: 19 s in reach, three and a half
        // sweeps.
        "person-crossing" => vec![
            wall([-400.0, 330.0], [400.0, 330.0]),
            round("can 1", [-70.0, 60.0], CAN_R),
            round("can 2", [90.0, 80.0], CAN_R),
            walker("person", [-340.0, 150.0], [500.0, 150.0], 35.0),
        ],
        // Two people crossing each other's path at 35 cm/s: they meet 160 cm ahead, then
        // walk out of reach.
        "two-crossing" => vec![
            wall([-400.0, 330.0], [400.0, 330.0]),
            round("can", [90.0, 70.0], CAN_R),
            walker("person A", [-330.0, 110.0], [495.0, 235.0], 35.0),
            walker("person B", [330.0, 110.0], [-495.0, 235.0], 35.0),
        ],
        _ => return None,
    };
    Some(Scene::new(name, objects))
}

/// A corridor 120 cm wide with three open doorways (on the left into a room, on the right, and
/// on the left again; their jambs the wall's 12 cm), walked along in four sweeps, and a person
/// standing at the far end.
///
/// Why three: walls say nothing along a corridor, so a stop is placed along it only by fixed
/// things ahead of it, twice over (the person may walk off). A doorway's far jamb is such a
/// thing: a flat face across the corridor, heard from down it at its own range. With the first
/// doorway alone, the stop abeam of it saw nothing fixed ahead, only the person.
fn corridor() -> Scene {
    let objects = vec![
        wall([60.0, -50.0], [60.0, 250.0]),
        wall([60.0, 330.0], [60.0, 450.0]),
        wall([-60.0, -50.0], [-60.0, 150.0]),
        wall([-60.0, 240.0], [-60.0, 350.0]),
        wall([-60.0, 430.0], [-60.0, 450.0]),
        // The doorways' jambs: the wall is 12 cm thick (flat faces the rig hears from down the
        // corridor, the far jamb of each doorway from before it).
        wall([-60.0, 150.0], [-72.0, 150.0]),
        wall([-72.0, 240.0], [-60.0, 240.0]),
        wall([60.0, 250.0], [72.0, 250.0]),
        wall([72.0, 330.0], [60.0, 330.0]),
        wall([-60.0, 350.0], [-72.0, 350.0]),
        wall([-72.0, 430.0], [-60.0, 430.0]),
        // The room beyond the first doorway: its far wall, seen through the gap.
        wall([-250.0, 100.0], [-250.0, 300.0]),
        round("person", [15.0, 380.0], 20.0),
    ];
    let poses = [0.0, 80.0, 160.0, 240.0].map(|y| Pose { x: 0.0, y, heading_deg: 0.0 }).to_vec();
    Scene { poses, ..Scene::new("corridor", objects) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{log_bytes, TruthKind};
    use sonarmap_core::analysis::{Analysis, Scope};
    use sonarmap_core::cluster::{Cluster, Method, Params};
    use sonarmap_core::decode::Dialect;
    use sonarmap_core::geometry::Point;
    use sonarmap_core::log::Log;

    fn clusters_per_sweep(scene: &Scene, sweeps: usize, params: Params) -> Vec<Vec<Cluster>> {
        let bytes = log_bytes(scene, sweeps, Dialect::Sonarmap, 1).expect("simulates");
        let log = Log::from_bytes(&bytes);
        assert_eq!(log.stats.bad, 0);
        let a = Analysis::new(&log, Scope::PerSweep, params).expect("analyses");
        assert_eq!(a.sweep_count(), sweeps);
        a.groups().iter().map(|g| g.clusters.iter().filter(|c| c.shown).cloned().collect()).collect()
    }

    /// The shown cluster whose centroid is nearest `p`, and how far it is.
    fn nearest(clusters: &[Cluster], p: Point) -> Option<(u32, f64)> {
        clusters.iter().map(|c| (c.id, c.centroid.distance(p))).min_by(|a, b| a.1.total_cmp(&b.1))
    }

    #[test]
    fn every_preset_is_valid_and_round_trips() {
        for name in PRESETS {
            let s = Scene::preset(name).expect("listed presets exist");
            assert_eq!(s.validate(), Ok(()), "{name}");
            assert_eq!(Scene::from_json(&s.to_json()).as_ref(), Ok(&s), "{name}");
            assert!(s.name == *name || *name == "demo", "{name}");
        }
        assert_eq!(Scene::preset("moon-base"), None);
    }

    #[test]
    fn on_every_preset_every_object_is_found_in_every_sweep() {
        for name in PRESETS {
            let scene = Scene::preset(name).expect("preset");
            // One sweep per pose of the path (the corridor's four), and at least two.
            let sweeps = scene.poses.len().max(2);
            let per_sweep = clusters_per_sweep(&scene, sweeps, Params::default());
            for t in scene.truths().iter().filter(|t| t.kind != TruthKind::Wall) {
                // A round object's echoes lie on its near surface, `r` from the centre, spread
                // along an arc whose centroid falls at most ~2 cm short of the arc (±11° at 4 m);
                // a box echoes from one face, anywhere within half its diagonal. 15 cm on top
                // covers that, range noise (σ ≤ 1.5 cm) and an arc cut short by a neighbour,
                // while staying below the distance between any two objects of the presets.
                let bound = t.size_cm + 15.0;
                for (k, clusters) in per_sweep.iter().enumerate() {
                    let found = nearest(clusters, t.point);
                    assert!(
                        found.is_some_and(|(_, d)| d <= bound),
                        "{name}: {} at {:?} not found in sweep {} (nearest {found:?}, bound {bound})",
                        t.label,
                        t.point,
                        k + 1
                    );
                }
            }
        }
    }

    #[test]
    fn two_close_cans_merge_at_20_cm_and_separate_at_10() {
        let scene = Scene::preset("two-close").expect("preset");
        let t = scene.truths();
        let (a, b) = (t[0].point, t[1].point);
        assert!((a.distance(b) - 15.0).abs() < 0.5, "{}", a.distance(b));
        assert!((a.range() - 100.0).abs() < 1.0);
        let log = Log::from_bytes(&log_bytes(&scene, 6, Dialect::Sonarmap, 1).expect("simulates"));
        // Which can an echo came from, by its range: the near can's lie within 4 cm of its
        // surface, the far one's likewise (their surfaces are 14 cm apart in range); others
        // (spurious returns) belong to neither.
        let of = |range: f64| {
            let near = |p: Point, r: f64| range >= p.range() - r - 2.0 && range <= p.range() + 2.0;
            (near(a, CAN_R), near(b, CAN_R))
        };
        for threshold in [10.0, 20.0] {
            let params = Params::new(threshold, 1, Method::Sweep).expect("valid");
            let analysis = Analysis::new(&log, Scope::PerSweep, params).expect("analyses");
            for g in analysis.groups() {
                let holds = |c: &Cluster| {
                    let m = c.members.iter().map(|&i| of(log.source_of(&g.particles[i as usize]).range_cm));
                    m.fold((false, false), |(x, y), (p, q)| (x || p, y || q))
                };
                let both = g.clusters.iter().filter(|c| holds(c) == (true, true)).count();
                let shown: Vec<Cluster> = g.clusters.iter().filter(|c| c.shown).cloned().collect();
                let (na, nb) = (nearest(&shown, a), nearest(&shown, b));
                let within = |n: Option<(u32, f64)>| n.is_some_and(|(_, d)| d <= CAN_R + 15.0);
                if threshold == 10.0 {
                    // No cluster holds echoes of both cans, and each can has its own estimate.
                    assert!(within(na) && within(nb), "10 cm, sweep {}: {na:?} {nb:?}", g.sweep);
                    assert_eq!(both, 0, "10 cm, sweep {}", g.sweep);
                    assert_ne!(na.map(|n| n.0), nb.map(|n| n.0), "10 cm, sweep {}", g.sweep);
                } else {
                    // One cluster holds both; its centroid, dominated by the near can's many
                    // echoes, is that can's estimate (the far can's ~3 echoes pull it only a little).
                    assert!(both >= 1, "20 cm, sweep {}: no cluster holds both cans", g.sweep);
                    assert!(within(na), "20 cm, sweep {}: {na:?}", g.sweep);
                }
            }
        }
    }
}
