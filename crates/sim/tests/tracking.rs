//! Issue 18's claims on simulated rigs, against the simulator's ground truth: on every static
//! preset each true object keeps one id and its certainty rises with each sweep that sees it;
//! a person crossing the room is one track whose speed is within 20 % once seen three times,
//! over seeds 1–20 at 30, 35, 50 and 100 cm/s (one track in 19/20 runs or more; its position
//! within the beam's limit r·tan(W/2)); two people crossing switch identities at most once; a
//! removed can is gone within three sweeps that look at it. `tracking_table` prints the
//! figures (run with `--nocapture`):
//!
//!     cargo test -p sonarmap-sim --test tracking tracking_table -- --nocapture
#![cfg(feature = "paths")]

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::{DecoderConfig, Dialect};
use sonarmap_core::geometry::Point;
use sonarmap_core::log::Log;
use sonarmap_core::mot::{reported, Mot, TruthAt};
use sonarmap_core::track::{replay, Clock, ObjectState, TrackParams};
use sonarmap_core::truth::TrueObject;
use sonarmap_sim::{Scene, Simulator, MOVING_PRESETS, PRESETS};

/// The minimum weight the figures use: single stray echoes (side lobes, spurious returns) are
/// not objects to remember.
const MIN_WEIGHT: u64 = 3;
/// The sensor's reach, cm.
const REACH_CM: f64 = 400.0;

/// What one run of the tracker on a scene measured.
struct Figures {
    name: String,
    sweeps: usize,
    mot: Mot,
    /// Distinct object ids created.
    ids: usize,
    /// The largest relative speed error of a walker's track once it was seen three times (and
    /// each such error), and the true speed.
    speed_errors: Vec<f64>,
    /// For each true object (not a wall), its certainty after each sweep that saw it.
    certainties: Vec<Vec<(usize, f64, ObjectState)>>,
    /// Per sweep, the objects' (id, state).
    states: Vec<Vec<(u32, ObjectState)>>,
    /// Each sweep a walker's track matched it and saw it: its distance from the walker's outline and the
    /// beam's limit there (the beam's half width at the walker's range, r · tan(W/2)), cm.
    walker_errors: Vec<(f64, f64)>,
    /// The objects seen twice or more that took a cluster within 45 cm of a walker (as the
    /// cluster they are named by): one, when a single object followed it.
    walker_takers: std::collections::BTreeSet<u32>,
}

/// The time and world bearing of each reading of the log, by reading index.
fn readings_times(log: &Log, clock: Clock) -> Vec<(f64, f64)> {
    (0..log.readings.len()).map(|i| (clock.at(i), log.readings.angle_deg(i))).collect()
}

/// Runs the tracker on `bytes` (a log of `scenes[k]` from sweep `from[k]` on) and measures it.
fn measure(name: &str, bytes: &[u8], scene_of_sweep: &dyn Fn(usize) -> Scene, settle_ms: f64) -> Figures {
    let log = Log::from_bytes_with(bytes, DecoderConfig::default());
    assert_eq!(log.stats.bad, 0, "{name}");
    let clock = log.hello.as_deref().and_then(Clock::from_hello).expect("the simulator's hello gives the clock");
    assert!((clock.reading_s - settle_ms / 1000.0).abs() < 1e-12);
    let params = Params::default().with_min_weight(MIN_WEIGHT).expect("valid");
    let analysis = Analysis::new(&log, Scope::PerSweep, params).expect("clusters");
    let times = readings_times(&log, clock);
    let mut mot = Mot::new();
    let mut ids = std::collections::BTreeSet::new();
    let mut speed_errors = Vec::new();
    let first = scene_of_sweep(0);
    let objects = first.objects.len();
    let mut certainties = vec![Vec::new(); objects];
    let mut states = Vec::new();
    let mut walker_errors = Vec::new();
    let mut takers = Vec::new();
    let mut twice = std::collections::BTreeSet::new();
    let groups = analysis.groups().to_vec();
    replay(&analysis, TrackParams::default(), clock, |k, memory| {
        let scene = scene_of_sweep(k);
        let walls: Vec<TrueObject> = scene.true_objects().into_iter().filter(TrueObject::is_wall).collect();
        let g = &groups[k];
        let pose = g.pose;
        let origin = Point::new(pose.x, pose.y);
        let range = g.first_reading..g.first_reading + g.readings;
        // Each true object present where the beam crossed it in this sweep.
        let mut truths = Vec::new();
        let mut true_speed = Vec::new();
        for (i, o) in scene.objects.iter().enumerate() {
            let Some(_) = o.centre_at(0.0) else { continue };
            let seen = range.clone().min_by(|&a, &b| {
                let off = |r: usize| {
                    let (t, ang) = times[r];
                    let c = o.centre_at(t).unwrap_or(origin);
                    let world = Point::new(c.x - origin.x, c.y - origin.y).bearing_deg();
                    let d = (world - (ang + pose.heading_deg)).rem_euclid(360.0);
                    d.min(360.0 - d)
                };
                off(a).total_cmp(&off(b))
            });
            let Some(r) = seen else { continue };
            let t = times[r].0;
            let c = o.centre_at(t).unwrap_or(origin);
            let rel = Point::new(c.x - origin.x, c.y - origin.y);
            let bearing = (rel.bearing_deg() - pose.heading_deg).rem_euclid(360.0);
            if rel.range() > REACH_CM || bearing > 180.0 {
                continue;
            }
            truths.push(TruthAt { id: i as u32, centre: c, size_cm: o.truth().size_cm });
            if let sonarmap_sim::Object::Round { centre, path: Some(p), .. } = o {
                let v = p.velocity(*centre, t);
                true_speed.push((i as u32, v.range()));
            }
        }
        // What the tracker reports: objects seen twice or more, not yet gone.
        let shown = reported(memory.objects());
        for o in memory.objects() {
            ids.insert(o.id);
        }
        let on_wall = |p: Point| walls.iter().any(|w| w.distance(p) <= 20.0);
        mot.frame(&truths, &shown, &on_wall);
        if std::env::var("MOT_DEBUG").is_ok() {
            eprintln!(
                "{name} sweep {k}: truths {truths:?}\n  tracks {shown:?}\n  idsw {} miss {} fp {}",
                mot.switches, mot.misses, mot.false_objects
            );
        }
        // The walkers' position error, where a track matched them.
        for t in truths.iter().filter(|t| true_speed.iter().any(|&(g, _)| g == t.id)) {
            // Sweeps that saw it (an unseen track still shows where it was last seen), judged
            // where the walker was at the track's own time (its estimate's: its clusters' mean
            // reading time), not when the beam's axis crossed the walker's centre.
            let seen_now = |id: u32| memory.objects().iter().find(|o| o.id == id && o.last_sweep == k);
            let Some(track) = mot.last_match(t.id).and_then(seen_now) else { continue };
            let Some(then) = scene.objects[t.id as usize].centre_at(track.filter.t_s) else { continue };
            let error = (track.position().distance(then) - t.size_cm).max(0.0);
            let limit = origin.distance(then) * (TrackParams::default().beam_width_deg / 2.0).to_radians().tan();
            walker_errors.push((error, limit));
        }
        for o in memory.objects() {
            if o.sightings >= 2 {
                twice.insert(o.id);
            }
            let Some(c) = o.cluster.and_then(|id| g.clusters.iter().find(|c| c.id == id)) else { continue };
            if truths.iter().any(|t| true_speed.iter().any(|&(w, _)| w == t.id) && t.centre.distance(c.centroid) < 45.0)
            {
                takers.push(o.id);
            }
        }
        // The walkers' speed once their track has been seen three times.
        for &(gt, v) in &true_speed {
            let matched = mot.records.iter().find(|(g, _)| *g == gt).and_then(|(_, r)| r.tracks.last().copied());
            let Some(track) = matched.and_then(|id| memory.objects().iter().find(|o| o.id == id)) else { continue };
            if track.sightings >= 3 && track.last_sweep == k && v > 0.0 {
                speed_errors.push((track.speed() - v).abs() / v);
            }
        }
        // Each static true object's track's certainty.
        for (i, row) in certainties.iter_mut().enumerate() {
            let rec = mot.records.iter().find(|(g, _)| *g == i as u32);
            let Some(id) = rec.and_then(|(_, r)| r.tracks.last().copied()) else { continue };
            if let Some(o) = memory.objects().iter().find(|o| o.id == id && o.last_sweep == k) {
                row.push((k, o.certainty, o.state));
            }
        }
        states.push(memory.objects().iter().map(|o| (o.id, o.state)).collect());
    });
    Figures {
        name: name.to_string(),
        sweeps: analysis.sweep_count(),
        mot,
        ids: ids.len(),
        speed_errors,
        certainties,
        states,
        walker_errors,
        walker_takers: takers.into_iter().filter(|id| twice.contains(id)).collect(),
    }
}

fn run(name: &str, scene: &Scene, sweeps: usize, settle_ms: f64) -> Figures {
    run_seed(name, scene, sweeps, settle_ms, 1)
}

fn run_seed(name: &str, scene: &Scene, sweeps: usize, settle_ms: f64, seed: u64) -> Figures {
    let mut sim = Simulator::new(scene.clone(), seed).with_settle_ms(settle_ms).expect("valid settle time");
    let bytes = sim.sweeps_for(Dialect::Sonarmap, sweeps).expect("simulates");
    measure(name, &bytes, &|_| scene.clone(), settle_ms)
}

/// A straight crossing at `speed` cm/s, 150 cm ahead, with a can.
fn crossing_at(speed: f64) -> Scene {
    let mut s = Scene::named("person-crossing").expect("preset");
    if let Some(sonarmap_sim::Object::Round { path: Some(p), .. }) = s.objects.last_mut() {
        p.speed_cm_s = speed;
    }
    // The preset's walk leaves the sensor's reach after 680 cm.
    s
}

fn print_row(f: &Figures) {
    let m = &f.mot;
    let errors: Vec<String> =
        m.records.iter().map(|(_, r)| r.mean_error_cm().map_or("-".to_string(), |e| format!("{e:.1}"))).collect();
    let speed = if f.speed_errors.is_empty() {
        "-".to_string()
    } else {
        let max = f.speed_errors.iter().copied().fold(0.0, f64::max);
        let mean = f.speed_errors.iter().sum::<f64>() / f.speed_errors.len() as f64;
        format!("{:.0}% / {:.0}% (n={})", 100.0 * mean, 100.0 * max, f.speed_errors.len())
    };
    // With no true object MOTA is undefined: every track is false.
    let mota = if m.truths == 0 { "-".to_string() } else { format!("{:.3}", m.mota()) };
    println!(
        "{:<26} {:>3} {:>4} {:>5} {:>4} {:>4} {:>4} {:>6} {:>22}  {}",
        f.name,
        f.sweeps,
        m.truths,
        f.ids,
        m.switches,
        m.misses,
        m.false_objects,
        mota,
        speed,
        errors.join(" ")
    );
}

fn static_figures() -> Vec<Figures> {
    PRESETS
        .iter()
        .map(|&name| {
            let scene = Scene::named(name).expect("preset");
            let sweeps = if scene.poses.is_empty() { 8 } else { scene.poses.len() };
            run(name, &scene, sweeps, 30.0)
        })
        .collect()
}

#[test]
fn static_presets_keep_one_id_per_object_and_certainty_rises() {
    for f in static_figures() {
        // Round objects (cans, a mug, a leg, a person): one id each. A box's long face (the
        // desk's monitor, 50 cm) is cut into several clusters by the sweep method, each
        // remembered as an object on its face; which of them the truth matches can change.
        let scene = Scene::named(&f.name).expect("preset");
        for (i, rec) in &f.mot.records {
            if !matches!(scene.objects[*i as usize], sonarmap_sim::Object::Round { .. }) {
                continue;
            }
            assert!(rec.tracks.len() <= 1, "{}: object {i} had tracks {:?}", f.name, rec.tracks);
            assert_eq!(rec.switches, 0, "{}: object {i}", f.name);
        }
        for row in &f.certainties {
            for w in row.windows(2) {
                assert!(w[1].1 > w[0].1, "{}: certainty fell {:?}", f.name, row);
            }
        }
    }
}

#[test]
fn a_person_crossing_is_one_track_with_its_speed() {
    for speed in [30.0, 35.0, 50.0] {
        let scene = crossing_at(speed);
        // Long enough to cross: 680 cm.
        let sweeps = (680.0 / speed / 5.43).ceil() as usize + 1;
        let f = run(&format!("crossing {speed}"), &scene, sweeps, 30.0);
        let person = scene.objects.len() as u32 - 1;
        let rec = &f.mot.records.iter().find(|(g, _)| *g == person).expect("seen").1;
        assert_eq!(rec.tracks.len(), 1, "{speed} cm/s: tracks {:?}", rec.tracks);
        assert!(f.speed_errors.iter().all(|&e| e <= 0.2), "{speed} cm/s: {:?}", f.speed_errors);
    }
}

#[test]
fn two_people_crossing_switch_at_most_once() {
    let scene = Scene::named("two-crossing").expect("preset");
    let f = run("two-crossing", &scene, 5, 30.0);
    assert!(f.mot.switches <= 1, "{}", f.mot.switches);
}

#[test]
fn a_removed_can_is_gone_within_three_sweeps_that_look_at_it() {
    let scene = Scene::named("three-cans").expect("preset");
    let mut without = scene.clone();
    without.remove_object(1);
    let mut sim = Simulator::new(scene.clone(), 1);
    let mut bytes = sim.sweeps_for(Dialect::Sonarmap, 3).expect("simulates");
    sim.set_scene(without.clone());
    bytes.extend(sim.sweeps_for(Dialect::Sonarmap, 4).expect("simulates"));
    let f = measure("removed", &bytes, &|k| if k < 3 { scene.clone() } else { without.clone() }, 30.0);
    // Can 2's track: the object id matched to true object 1 before the removal.
    let id = f.mot.records.iter().find(|(g, _)| *g == 1).and_then(|(_, r)| r.tracks.first().copied()).expect("tracked");
    let gone_at = f.states.iter().position(|s| s.iter().any(|&(i, st)| i == id && st == ObjectState::Gone));
    assert!(gone_at.is_some_and(|k| k <= 3 + 2), "gone at {gone_at:?}: {:?}", f.states);
}

/// The crossings measured over seeds: speed (cm/s) and settle time (ms). At 100 cm/s with the
/// firmware's 30 ms a sweep takes 5.4 s and the person is in reach for 6.8 s: seen twice at most,
/// so it is measured with a 10 ms settle (a sweep in 1.8 s).
const CROSSINGS: [(f64, f64); 4] = [(30.0, 30.0), (35.0, 30.0), (50.0, 30.0), (100.0, 10.0)];

/// The person crossing at one speed over seeds 1–20.
struct SeedRow {
    /// Runs where one shown track followed the person for the whole crossing (MOT).
    one_track: usize,
    /// Runs where one object (seen twice or more) took every cluster of the person's.
    one_object: usize,
    /// Speed errors within 20 %, of how many (once the track was seen three times).
    speed_within: usize,
    speed_n: usize,
    /// The position error (cm, to the outline) over every matched sweep of every run.
    error_mean: f64,
    error_max: f64,
    /// The beam's limit at the person's ranges (r · tan(W/2)), least and most, cm.
    limit_min: f64,
    limit_max: f64,
    /// Sweeps where the error exceeded the beam's limit there.
    beyond_limit: usize,
    /// The seeds whose person had other than one track.
    broken: Vec<u64>,
}

fn over_seeds(speed: f64, settle: f64) -> SeedRow {
    let sweeps = (680.0 / speed / (181.0 * settle / 1000.0)).ceil() as usize + 1;
    let scene = crossing_at(speed);
    let person = scene.objects.len() as u32 - 1;
    let mut row = SeedRow {
        one_track: 0,
        one_object: 0,
        speed_within: 0,
        speed_n: 0,
        error_mean: 0.0,
        error_max: 0.0,
        limit_min: f64::INFINITY,
        limit_max: 0.0,
        beyond_limit: 0,
        broken: Vec::new(),
    };
    let mut errors = Vec::new();
    for seed in 1..=20 {
        let f = run_seed("seed", &scene, sweeps, settle, seed);
        let tracks = f.mot.records.iter().find(|(g, _)| *g == person).map_or(0, |(_, r)| r.tracks.len());
        if tracks == 1 {
            row.one_track += 1;
        } else {
            row.broken.push(seed);
        }
        row.one_object += usize::from(f.walker_takers.len() == 1);
        row.speed_within += f.speed_errors.iter().filter(|&&e| e <= 0.2).count();
        row.speed_n += f.speed_errors.len();
        for &(e, limit) in &f.walker_errors {
            errors.push(e);
            row.error_max = row.error_max.max(e);
            row.limit_min = row.limit_min.min(limit);
            row.limit_max = row.limit_max.max(limit);
            row.beyond_limit += usize::from(e > limit);
        }
    }
    row.error_mean = errors.iter().sum::<f64>() / errors.len().max(1) as f64;
    row
}

#[test]
fn a_person_crossing_over_twenty_seeds() {
    for (speed, settle) in CROSSINGS {
        let row = over_seeds(speed, settle);
        let at = format!("{speed} cm/s, {settle} ms");
        assert!(row.one_track >= 19, "{at}: one track in {}/20 (seeds {:?})", row.one_track, row.broken);
        assert_eq!(row.speed_within, row.speed_n, "{at}: speed within 20 % in {}/{}", row.speed_within, row.speed_n);
        assert!(row.speed_n > 0, "{at}: never seen three times");
        assert_eq!(row.beyond_limit, 0, "{at}: position error beyond the beam's limit (max {:.1} cm)", row.error_max);
    }
    let two = Scene::named("two-crossing").expect("preset");
    for seed in 1..=20 {
        let switches = run_seed("seed", &two, 5, 30.0, seed).mot.switches;
        assert!(switches <= 1, "two-crossing, seed {seed}: {switches} identity switches");
    }
}

#[test]
fn tracking_table() {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("\ntracking figures (min weight {MIN_WEIGHT}, seed 1; load {})", load.trim());
    println!(
        "{:<26} {:>3} {:>4} {:>5} {:>4} {:>4} {:>4} {:>6} {:>22}  position error per true object (cm)",
        "scene", "sw", "gt", "ids", "idsw", "miss", "fp", "MOTA", "speed err mean / max"
    );
    for f in static_figures() {
        print_row(&f);
    }
    for &name in MOVING_PRESETS {
        let scene = Scene::named(name).expect("preset");
        print_row(&run(name, &scene, 5, 30.0));
    }
    for (speed, settle) in [(30.0f64, 30.0f64), (50.0, 30.0), (100.0, 30.0), (100.0, 10.0)] {
        let sweeps_s = 181.0 * settle / 1000.0;
        let sweeps = (680.0 / speed / sweeps_s).ceil() as usize + 1;
        print_row(&run(&format!("crossing {speed} cm/s, {settle} ms"), &crossing_at(speed), sweeps, settle));
    }
    // Over seeds 1–20 (the sensor's noise, lobes and dropouts differ).
    println!("\nthe person crossing, over seeds 1-20 (load {}):", load.trim());
    println!(
        "{:<18} {:>9} {:>11} {:>12} {:>16} {:>16}  seeds with other than one track",
        "speed, settle", "one track", "one object", "speed ±20 %", "error mean/max", "beam limit"
    );
    for (speed, settle) in CROSSINGS {
        let row = over_seeds(speed, settle);
        println!(
            "{:<18} {:>6}/20 {:>8}/20 {:>8}/{:<3} {:>7.1} / {:<6.1} {:>7.0}–{:<6.0}  {:?}",
            format!("{speed} cm/s, {settle} ms"),
            row.one_track,
            row.one_object,
            row.speed_within,
            row.speed_n,
            row.error_mean,
            row.error_max,
            row.limit_min,
            row.limit_max,
            row.broken
        );
    }
    let two = Scene::named("two-crossing").expect("preset");
    let switches: Vec<usize> = (1..=20).map(|seed| run_seed("seed", &two, 5, 30.0, seed).mot.switches).collect();
    println!(
        "  two-crossing: identity switches per run {:?} (at most one in {}/20)",
        switches,
        switches.iter().filter(|&&n| n <= 1).count()
    );
}
