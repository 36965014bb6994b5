//! The memory's rules on synthetic sweeps: ids kept, certainty rising and decaying, occlusion,
//! a walker's speed, and replays that agree.

use super::memory::{ObjectMemory, ObjectState, DECAY, MISSES_TO_GONE};
use super::{Detection, Ray, SweepInput, TrackParams};
use crate::geometry::Point;

/// A sweep from the origin that sees `things` (position, weight, time offset in the sweep) and
/// whose readings hear each thing within 6° of its bearing, and `behind` cm elsewhere.
fn sweep(index: usize, things: &[(Point, usize)], behind: Option<f64>) -> SweepInput {
    let t0 = index as f64 * 5.4;
    let detections = things
        .iter()
        .enumerate()
        .map(|(k, &(pos, weight))| Detection {
            pos,
            weight,
            t_s: t0 + pos.bearing_deg() / 180.0 * 5.4,
            cluster: k as u32 + 1,
        })
        .collect();
    let rays = (0..=180)
        .map(|a| {
            let b = f64::from(a);
            let hit = things
                .iter()
                .filter(|(p, _)| (p.bearing_deg() - b).abs() <= 6.0)
                .map(|(p, _)| p.range())
                .reduce(f64::min);
            Ray { bearing_deg: b, range_cm: hit.or(behind) }
        })
        .collect();
    SweepInput { index, vantage: 0, origin: Point::new(0.0, 0.0), t_s: t0 + 2.7, detections, rays }
}

fn wobble(k: usize, i: usize) -> Point {
    let s = ((k * 7 + i * 13) % 11) as f64 / 11.0 - 0.5;
    Point::new(2.0 * s, -1.5 * s)
}

fn three_cans(k: usize) -> Vec<(Point, usize)> {
    [Point::from_polar(80.0, 45.0), Point::from_polar(120.0, 100.0), Point::from_polar(60.0, 150.0)]
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let w = wobble(k, i);
            (Point::new(p.x + w.x, p.y + w.y), 12 + (k + i) % 5)
        })
        .collect()
}

#[test]
fn a_static_scene_keeps_its_ids_and_certainty_rises_every_sweep() {
    let mut m = ObjectMemory::new(TrackParams::default());
    let mut last = [0.0; 3];
    for k in 0..12 {
        m.update(&sweep(k, &three_cans(k), None));
        let ids: Vec<u32> = m.objects().iter().map(|o| o.id).collect();
        assert_eq!(ids, vec![1, 2, 3], "sweep {k}");
        for (o, before) in m.objects().iter().zip(last.iter_mut()) {
            assert!(o.certainty > *before, "sweep {k}: {o:?}");
            *before = o.certainty;
            assert_eq!(o.state, if k == 0 { ObjectState::Tentative } else { ObjectState::Tracked });
            assert!(!o.moving(), "sweep {k}: {} cm/s", o.speed());
        }
    }
    let o = &m.objects()[0];
    assert_eq!((o.sightings, o.first_sweep, o.last_sweep), (12, 0, 11));
    assert!(o.position().distance(Point::from_polar(80.0, 45.0)) < 1.5);
}

#[test]
fn a_removed_object_decays_and_is_gone_after_three_misses_and_occlusion_is_not_a_miss() {
    let mut m = ObjectMemory::new(TrackParams::default());
    for k in 0..3 {
        m.update(&sweep(k, &three_cans(k), Some(300.0)));
    }
    let before = m.objects()[1].certainty;
    // Can 2 taken away: the wall behind it answers.
    for k in 3..3 + MISSES_TO_GONE as usize {
        let mut cans = three_cans(k);
        cans.remove(1);
        m.update(&sweep(k, &cans, Some(300.0)));
        let o = m.objects().iter().find(|o| o.id == 2).expect("still remembered");
        let misses = (k - 2) as i32;
        assert!((o.certainty - before * DECAY.powi(misses)).abs() < 1e-9);
        let want = if misses == MISSES_TO_GONE as i32 { ObjectState::Gone } else { ObjectState::Missing };
        assert_eq!(o.state, want);
    }
    m.update(&sweep(9, &three_cans(9), Some(300.0)));
    let ids: Vec<u32> = m.objects().iter().map(|o| o.id).collect();
    assert_eq!(ids, vec![1, 3, 4], "dropped, and a can put back is a new object");

    // A person in front of can 1 hides it: its bearing echoes nearer, no miss.
    let mut m = ObjectMemory::new(TrackParams::default());
    for k in 0..3 {
        m.update(&sweep(k, &three_cans(k), Some(300.0)));
    }
    let person = (Point::from_polar(40.0, 46.0), 20);
    for k in 3..8 {
        let mut things = three_cans(k);
        things[0] = person;
        m.update(&sweep(k, &things, Some(300.0)));
        let can = m.objects().iter().find(|o| o.id == 1).expect("kept");
        assert_eq!((can.state, can.misses), (ObjectState::Unseen, 0), "sweep {k}");
    }
}

#[test]
fn a_walker_is_one_object_with_its_speed() {
    // 50 cm/s along +x at y = 150, seen once a sweep, among still cans.
    let mut m = ObjectMemory::new(TrackParams::default());
    let speed = 50.0;
    for k in 0..7 {
        let t_guess = k as f64 * 5.4 + 2.7;
        let walker = Point::new(-160.0 + speed * t_guess, 150.0);
        let mut things = three_cans(k);
        things.push((walker, 25));
        // The detection's time is its bearing's in the sweep: recompute the walker there.
        let mut s = sweep(k, &things, None);
        let d = s.detections.last_mut().expect("walker");
        d.pos = Point::new(-160.0 + speed * d.t_s, 150.0);
        m.update(&s);
    }
    let walkers: Vec<_> = m.objects().iter().filter(|o| o.moving()).collect();
    assert_eq!(walkers.len(), 1, "{:?}", m.objects().iter().map(|o| (o.id, o.speed())).collect::<Vec<_>>());
    let w = walkers[0];
    assert_eq!((w.id, w.sightings), (4, 7));
    assert!((w.speed() - speed).abs() < 0.2 * speed, "{}", w.speed());
    assert!(w.heading_deg() < 10.0 || w.heading_deg() > 350.0, "{}", w.heading_deg());
    assert_eq!(m.objects().len(), 4, "no duplicates");
}

#[test]
fn the_same_sweeps_give_the_same_memory() {
    let run = || {
        let mut m = ObjectMemory::new(TrackParams::default());
        for k in 0..6 {
            m.update(&sweep(k, &three_cans(k), Some(250.0)));
        }
        m
    };
    assert_eq!(run(), run());
}

#[cfg(not(target_arch = "wasm32"))]
mod props {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// However still objects are placed (at least 40 cm apart, and farther apart than the
        /// 15° beam is wide at their range: nearer, the sonar itself hears one), every sweep
        /// keeps one id each.
        #[test]
        fn still_objects_never_switch_ids(places in proptest::collection::vec((40.0f64..300.0, 10.0f64..170.0), 1..5), sweeps in 2usize..8) {
            let pts: Vec<Point> = places.iter().map(|&(r, b)| Point::from_polar(r, b)).collect();
            for i in 0..pts.len() {
                for j in 0..i {
                    let wide = pts[i].range().max(pts[j].range()) * 15f64.to_radians();
                    prop_assume!(pts[i].distance(pts[j]) >= wide.max(40.0));
                }
            }
            let mut m = ObjectMemory::new(TrackParams::default());
            for k in 0..sweeps {
                let things: Vec<(Point, usize)> = pts.iter().enumerate().map(|(i, p)| {
                    let w = wobble(k, i);
                    (Point::new(p.x + w.x, p.y + w.y), 10)
                }).collect();
                m.update(&sweep(k, &things, None));
                prop_assert_eq!(m.objects().len(), pts.len());
                for (i, o) in m.objects().iter().enumerate() {
                    prop_assert_eq!(o.id as usize, i + 1);
                    prop_assert_eq!(o.sightings as usize, k + 1);
                }
            }
        }
    }
}

#[test]
fn a_walker_in_front_of_a_wall_keeps_its_id_and_the_walls_pieces_do_not_walk() {
    // A wall 300 cm out (every reading that hears nothing nearer hears it), cut into a
    // different piece each sweep, and a walker at about 29 cm/s, 150 cm ahead, its echo in two
    // pieces in sweep 1. Sweep times follow the bearings (see `sweep`).
    let wall = [Point::from_polar(300.0, 40.0), Point::from_polar(300.0, 100.0), Point::from_polar(300.0, 130.0)];
    let walker = [
        vec![(Point::new(-100.0, 150.0), 6)],
        vec![(Point::new(10.0, 150.0), 5), (Point::new(32.0, 152.0), 7)],
        vec![(Point::new(140.0, 150.0), 9)],
    ];
    let mut m = ObjectMemory::new(TrackParams::default());
    let mut walker_ids = Vec::new();
    for k in 0..3 {
        let mut things = vec![(wall[k], 10)];
        things.extend(walker[k].iter().copied());
        m.update(&sweep(k, &things, Some(300.0)));
        let near = |o: &&super::TrackedObject| o.cluster.is_some() && o.position().range() < 250.0;
        walker_ids.extend(m.objects().iter().filter(near).map(|o| o.id));
        // Nothing on the wall walks.
        for o in m.objects().iter().filter(|o| o.position().range() >= 250.0) {
            assert!(o.sightings == 1 || o.speed() < 15.0, "sweep {k}: a wall piece walks: {o:?}");
        }
    }
    walker_ids.dedup();
    assert_eq!(walker_ids.len(), 1, "the walker's ids: {walker_ids:?}");
    let o = m.objects().iter().find(|o| o.id == walker_ids[0]).expect("the walker");
    assert_eq!(o.sightings, 3);
    assert!((o.speed() - 29.0).abs() < 6.0, "{} cm/s", o.speed());
}
