//! Scenes where the rig is carried from stop to stop without being told where it stands: it prints
//! `#stop` when it is moved (its first pose sets the world frame), and the poses it stood at are
//! the ground truth that estimated vantage points are measured against (`sonarmap analyze
//! --estimate-poses`, `sonarmap_core::register`).
//!
//! Each stop is [`SWEEPS_PER_STOP`] sweeps. `room-tour` and `table-walk` are built to be placed:
//! compact objects (the landmarks) that each stop sees, some from far off to one side, and the
//! walls around (whose echoes move with the rig and must be outvoted). `symmetric-room` is built
//! to be refused: four cans on the corners of a rectangle seen from its two ends look the same.
//! `room-tour`'s last stop faces a wall with one can in front: too few landmarks to place it.

use super::scene::{Announce, Object, Scene};
use sonarmap_core::pose::Pose;

/// The tours' names.
pub const TOURS: &[&str] = &["room-tour", "table-walk", "symmetric-room"];

/// Sweeps a tour's rig takes at each stop.
pub const SWEEPS_PER_STOP: usize = 2;

/// The four walls from `x0,y0` to `x1,y1`, as one closed outline.
fn room(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<Object> {
    let corners = [[x0, y0], [x1, y0], [x1, y1], [x0, y1]];
    (0..4).map(|k| Object::Wall { a: corners[k], b: corners[(k + 1) % 4], label: None }).collect()
}

fn round(label: &str, x: f64, y: f64, radius: f64) -> Object {
    Object::Round { centre: [x, y], radius, label: Some(label.to_string()), path: None }
}

/// The tour called `name`, if there is one (see [`TOURS`]).
pub fn tour(name: &str) -> Option<Scene> {
    let (objects, stops): (Vec<Object>, Vec<Pose>) = match name {
        // A 4 × 3.3 m room with eight things on the floor; the rig looks in from the near side
        // three times, then is carried to the right wall and faces it.
        "room-tour" => {
            let mut objects = room(-200.0, -40.0, 200.0, 290.0);
            objects.extend([
                round("can 1", -120.0, 90.0, 3.3),
                round("bin", -40.0, 160.0, 12.0),
                round("chair leg", 30.0, 95.0, 2.0),
                round("mug", 110.0, 140.0, 4.0),
                round("can 2", -150.0, 220.0, 3.3),
                round("bottle", 60.0, 235.0, 3.5),
                round("pot", 150.0, 60.0, 7.0),
                round("can 3", 160.0, 250.0, 3.3),
            ]);
            let stops = vec![
                Pose { x: 0.0, y: 0.0, heading_deg: 0.0 },
                Pose { x: 70.0, y: 10.0, heading_deg: 12.0 },
                Pose { x: -60.0, y: 20.0, heading_deg: -10.0 },
                // Facing the right wall (the rig's 90° points along world +x), 30 cm from it,
                // a can 25 cm in front: the room's landmarks are behind the rig.
                Pose { x: 145.0, y: 250.0, heading_deg: -90.0 },
            ];
            (objects, stops)
        }
        // Six things on a classroom floor, walked past: each stop 70 cm on and turned a
        // further 15° towards the right.
        "table-walk" => {
            let mut objects = room(-200.0, -60.0, 320.0, 330.0);
            objects.extend([
                round("mug", 134.0, 234.0, 4.0),
                round("bag", -80.0, 238.0, 9.0),
                round("can", -113.0, 60.0, 3.3),
                round("bottle", 172.0, 128.0, 3.5),
                round("pot", 197.0, 69.0, 7.0),
                round("stool leg", -108.0, 135.0, 2.5),
            ]);
            let stops = vec![
                Pose { x: 0.0, y: 0.0, heading_deg: 0.0 },
                Pose { x: 70.0, y: -10.0, heading_deg: 15.0 },
                Pose { x: 140.0, y: 10.0, heading_deg: 30.0 },
            ];
            (objects, stops)
        }
        // Four cans at the corners of a 120 × 100 cm rectangle in a room as symmetric, seen from
        // one end and then carried round to the other: both views look alike.
        "symmetric-room" => {
            let mut objects = room(-150.0, -50.0, 150.0, 350.0);
            objects.extend([
                round("can 1", -60.0, 100.0, 3.3),
                round("can 2", 60.0, 100.0, 3.3),
                round("can 3", -60.0, 200.0, 3.3),
                round("can 4", 60.0, 200.0, 3.3),
            ]);
            let stops = vec![Pose { x: 0.0, y: 0.0, heading_deg: 0.0 }, Pose { x: 0.0, y: 300.0, heading_deg: 180.0 }];
            (objects, stops)
        }
        _ => return None,
    };
    let poses = stops.iter().flat_map(|&p| [p; SWEEPS_PER_STOP]).collect();
    Some(Scene { poses, announce: Announce::Stops, ..Scene::new(name, objects) })
}

/// The true pose of each stop of a tour scene, in stop order.
pub fn true_stops(scene: &Scene) -> Vec<Pose> {
    scene.poses.iter().step_by(SWEEPS_PER_STOP).copied().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log_bytes;
    use sonarmap_core::decode::Dialect;
    use sonarmap_core::log::Log;

    #[test]
    fn every_tour_is_valid_and_marks_its_stops() {
        for name in TOURS {
            let scene = tour(name).expect("listed tours exist");
            assert_eq!(scene.validate(), Ok(()), "{name}");
            assert_eq!(Scene::from_json(&scene.to_json()).as_ref(), Ok(&scene), "{name}");
            let stops = true_stops(&scene).len();
            let log =
                Log::from_bytes(&log_bytes(&scene, stops * SWEEPS_PER_STOP, Dialect::Sonarmap, 1).expect("simulates"));
            assert_eq!(log.stats.bad, 0, "{name}");
            // One #pose (the world frame), then a #stop at each move.
            assert_eq!(log.poses.len(), 1, "{name}");
            assert_eq!(log.stops.len(), stops - 1, "{name}");
        }
        assert_eq!(tour("demo"), None);
    }
}
