//! Issue 19's claims on simulated rigs carried from stop to stop without being told where: each
//! placed stop is within 5 cm and 2° of where it stood, the map fused with the estimated poses is
//! as good as with the true ones, the symmetric room is reported ambiguous, a stop facing a wall
//! with one can is refused, and no stop is ever placed wrongly (the corridor preset included).
//! `pose_table` prints the figures (run with `--nocapture`).

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::{Method, Params};
use sonarmap_core::decode::Dialect;
use sonarmap_core::log::Log;
use sonarmap_core::pose::{Pose, PoseSpan};
use sonarmap_core::register::{estimate_poses, Outcome, Settings, Stop, StopEstimate, StopOutcome};
use sonarmap_core::truth::compare;
use sonarmap_sim::tours::{true_stops, SWEEPS_PER_STOP};
use sonarmap_sim::{log_bytes, Scene};

/// The limits the issue sets.
const POSE_CM: f64 = 5.0;
const POSE_DEG: f64 = 2.0;

fn params() -> Params {
    Params::default().with_min_weight(3).expect("valid")
}

fn heading_error(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(360.0);
    d.min(360.0 - d)
}

fn off(p: &Pose, truth: &Pose) -> (f64, f64) {
    (libm::hypot(p.x - truth.x, p.y - truth.y), heading_error(p.heading_deg, truth.heading_deg))
}

/// A tour's log with `seed`, its stops (from its `#stop` records) and their estimates.
fn run(scene: &Scene, seed: u64) -> (Log, Vec<Stop>, Vec<StopEstimate>) {
    let sweeps = true_stops(scene).len() * SWEEPS_PER_STOP;
    let log = Log::from_bytes(&log_bytes(scene, sweeps, Dialect::Sonarmap, seed).expect("simulates"));
    let split = log.sweeps_from(0);
    let starts: Vec<usize> = split.iter().map(|r| r.start).collect();
    let stops = Stop::from_marks(&log.stops, &starts);
    assert_eq!(stops.len(), true_stops(scene).len(), "{}", scene.name);
    let estimates = estimate_poses(&log, &stops, params(), &Settings::default()).expect("estimates");
    (log, stops, estimates)
}

/// The mean error (cm) of the map of `stops` fused with `poses` (one per stop) by linkage.
fn fused_error(scene: &Scene, log: &Log, stops: &[Stop], poses: &[Pose]) -> f64 {
    let spans: Vec<PoseSpan> =
        stops.iter().zip(poses).map(|(s, &pose)| PoseSpan { first: s.first, last: s.last, pose }).collect();
    let last = stops.last().expect("stops").last;
    let p = params().with_method(Method::Linkage).with_min_neighbours(3).expect("valid");
    let a = Analysis::with_poses(log, Scope::Range { first: 1, last }, p, spans).expect("fuses");
    let shown: Vec<_> = a.groups()[0].clusters.iter().filter(|c| c.shown).map(|c| c.centroid).collect();
    compare(&scene.true_objects(), &shown).mean_error_cm().expect("objects found")
}

#[test]
fn placed_stops_are_within_5_cm_and_2_degrees_and_the_fused_map_holds() {
    for name in ["room-tour", "table-walk"] {
        let scene = Scene::named(name).expect("a tour");
        let truth = true_stops(&scene);
        for seed in 1..=6 {
            let (log, stops, estimates) = run(&scene, seed);
            let mut placed = Vec::new();
            for (k, e) in estimates.iter().enumerate().skip(1) {
                if let StopOutcome::Registered(Outcome::Placed(f)) = &e.outcome {
                    let (cm, deg) = off(&f.pose, &truth[k]);
                    assert!(
                        cm <= POSE_CM && deg <= POSE_DEG,
                        "{name} seed {seed} stop {}: {cm:.1} cm, {deg:.1}°",
                        k + 1
                    );
                    placed.push(k);
                }
            }
            // Every stop but room-tour's last (facing a wall with one can) is placed.
            let expected: Vec<usize> = (1..truth.len()).filter(|&k| !(name == "room-tour" && k == 3)).collect();
            assert_eq!(placed, expected, "{name} seed {seed}");
            // The stops placed, fused with the estimates and with the truth.
            let n = 1 + placed.len();
            let estimated: Vec<Pose> = estimates[..n].iter().map(|e| e.pose().expect("placed")).collect();
            let (with_estimates, with_truth) = (
                fused_error(&scene, &log, &stops[..n], &estimated),
                fused_error(&scene, &log, &stops[..n], &truth[..n]),
            );
            assert!(
                with_estimates <= 1.2 * with_truth + 0.5,
                "{name} seed {seed}: {with_estimates:.2} cm against {with_truth:.2}"
            );
        }
    }
}

#[test]
fn the_symmetric_room_is_ambiguous_and_the_lone_can_not_enough() {
    let scene = Scene::named("symmetric-room").expect("a tour");
    for seed in 1..=6 {
        let (_, _, estimates) = run(&scene, seed);
        assert!(
            matches!(estimates[1].outcome, StopOutcome::Registered(Outcome::Ambiguous { .. })),
            "seed {seed}: {:?}",
            estimates[1].outcome
        );
    }
    let scene = Scene::named("room-tour").expect("a tour");
    for seed in 1..=6 {
        let (_, _, estimates) = run(&scene, seed);
        assert!(
            matches!(estimates[3].outcome, StopOutcome::Registered(Outcome::NotEnoughLandmarks { .. })),
            "seed {seed}: {:?}",
            estimates[3].outcome
        );
    }
}

#[test]
fn the_corridor_is_never_placed_wrongly() {
    // Its sweeps see two walls (lines; one where a doorway faces the other), the far jambs of
    // three doorways, the room's far wall through the first doorway and one person (see
    // `corridor_landmarks`). Each stop ahead of a far jamb hears it at its own range: the second
    // stop rests on two or three jambs, the person and both walls; the third on the jambs of the
    // second and third doorways, the first's and one wall; the fourth, abeam of the first
    // doorway, on the jambs ahead and one wall, a firm one, which sets its heading. A placement,
    // when made, must be the truth. Placed (stop, seeds): the rest are refused (the third stop
    // in seeds 1 and 5 and the fourth in seed 6 rest on three points and one wall, which chance
    // could line up among the seeds tried: in seeds 1 and 5 the map lacks the third doorway's
    // jamb), or follow a refused stop (the fourth in seeds 1 and 5: the map lacks the jamb it
    // saw, and a second try after it would find the same map).
    let placed: [(usize, &[u64]); 3] = [(1, &[1, 2, 3, 4, 5, 6]), (2, &[2, 3, 4, 6]), (3, &[2, 3, 4])];
    for seed in 1..=6 {
        let (scene, estimates) = corridor(seed);
        for (k, e) in estimates.iter().enumerate().skip(1) {
            if let StopOutcome::Registered(Outcome::Placed(f)) = &e.outcome {
                let (cm, deg) = off(&f.pose, &scene.poses[k]);
                assert!(
                    cm <= POSE_CM && deg <= POSE_DEG,
                    "seed {seed} stop {}: placed {cm:.1} cm, {deg:.1}° off",
                    k + 1
                );
            }
            let want = if placed.iter().any(|(at, seeds)| *at == k && seeds.contains(&seed)) {
                "placed"
            } else {
                "not enough landmarks"
            };
            assert_eq!(e.status(), want, "seed {seed} stop {}: {:?}", k + 1, e.outcome);
        }
    }
}

#[test]
fn the_corridor_with_the_person_walking_is_never_placed_wrongly() {
    // The person walks away down the corridor at 2, 5, 10 or 20 cm/s (11 to 108 cm a sweep):
    // an object that moved between stops would carry a stop resting on it along the walls, and
    // the person is often seen as his two sides (one object, not two). Over seeds 1-100 none is
    // placed wrongly. Before the free-space test (`register::free`) three were: at 2 cm/s
    // (a move within the 12 cm gate, taken for scatter) seeds 52 and 69 placed the second stop
    // 4 m off turned half round on two jambs and two walls, its person laid where the first
    // stop's beam had gone past, and seed 52 the fourth after it; at 5 cm/s seed 47 the third
    // 1.6 m off, turned 118°, its beam going through a jamb the first stop heard.
    for speed in [2.0, 5.0, 10.0, 20.0] {
        let mut scene = Scene::named("corridor").expect("preset");
        for o in &mut scene.objects {
            if let sonarmap_sim::scene::Object::Round { path, .. } = o {
                *path = Some(sonarmap_sim::walk::Path { points: vec![[15.0, 600.0]], speed_cm_s: speed });
            }
        }
        let mut placed = 0;
        for seed in 1..=100 {
            let log =
                Log::from_bytes(&log_bytes(&scene, scene.poses.len(), Dialect::Sonarmap, seed).expect("simulates"));
            let stops: Vec<Stop> = (1..=scene.poses.len()).map(|k| Stop { first: k, last: k }).collect();
            let estimates = estimate_poses(&log, &stops, params(), &Settings::default()).expect("estimates");
            for (k, e) in estimates.iter().enumerate().skip(1) {
                if let Some(p) = e.pose() {
                    let (cm, deg) = off(&p, &scene.poses[k]);
                    assert!(
                        cm <= POSE_CM && deg <= POSE_DEG,
                        "{speed} cm/s seed {seed} stop {}: {cm:.1} cm, {deg:.1}°",
                        k + 1
                    );
                    placed += 1;
                }
            }
        }
        // Refusing is allowed; placing nothing at all would test nothing (26, 37 and 20 of the
        // 300 stops are placed at 5, 10 and 20 cm/s; none at 2, whose 3 were all wrong).
        println!("{speed} cm/s: {placed} of 300 stops placed, none wrongly");
        if speed >= 5.0 {
            assert!(placed >= 15, "{speed} cm/s: only {placed} placed");
        }
    }
}

#[test]
fn pose_table() {
    println!("| scene | stop | outcome (6 seeds) | pose error cm, mean / worst | heading error °, mean / worst |");
    println!("|---|---|---|---|---|");
    for name in ["room-tour", "table-walk", "symmetric-room"] {
        let scene = Scene::named(name).expect("a tour");
        let truth = true_stops(&scene);
        let runs: Vec<Vec<StopEstimate>> = (1..=6).map(|seed| run(&scene, seed).2).collect();
        for k in 1..truth.len() {
            let outcomes: Vec<&str> = runs.iter().map(|r| r[k].status()).collect();
            let errors: Vec<(f64, f64)> = runs.iter().filter_map(|r| r[k].pose()).map(|p| off(&p, &truth[k])).collect();
            let stat = |f: &dyn Fn(&(f64, f64)) -> f64| {
                if errors.is_empty() {
                    return "—".to_string();
                }
                let v: Vec<f64> = errors.iter().map(f).collect();
                format!("{:.2} / {:.2}", v.iter().sum::<f64>() / v.len() as f64, v.iter().copied().fold(0.0, f64::max))
            };
            let mut kinds = outcomes.clone();
            kinds.dedup();
            println!("| {name} | {} | {} | {} | {} |", k + 1, kinds.join(", "), stat(&|e| e.0), stat(&|e| e.1));
        }
    }
    let runs: Vec<(Scene, Vec<StopEstimate>)> = (1..=6).map(corridor).collect();
    for k in 1..runs[0].0.poses.len() {
        let errors: Vec<(f64, f64)> = runs.iter().filter_map(|(s, r)| Some(off(&r[k].pose()?, &s.poses[k]))).collect();
        let placed = errors.len();
        let stat = |f: &dyn Fn(&(f64, f64)) -> f64| {
            if errors.is_empty() {
                return "—".to_string();
            }
            let v: Vec<f64> = errors.iter().map(f).collect();
            format!("{:.2} / {:.2}", v.iter().sum::<f64>() / v.len() as f64, v.iter().copied().fold(0.0, f64::max))
        };
        println!(
            "| corridor | {} | placed {placed} of 6, else not enough landmarks | {} | {} |",
            k + 1,
            stat(&|e| e.0),
            stat(&|e| e.1)
        );
    }
    // Per seed: each stop's error (cm, °), or why it was refused.
    println!();
    println!("| scene | stop | seed 1 | seed 2 | seed 3 | seed 4 | seed 5 | seed 6 |");
    println!("|---|---|---|---|---|---|---|---|");
    let mut scenes: Vec<(String, Vec<Pose>, Vec<Vec<StopEstimate>>)> = ["room-tour", "table-walk", "symmetric-room"]
        .iter()
        .map(|name| {
            let scene = Scene::named(name).expect("a tour");
            (name.to_string(), true_stops(&scene), (1..=6).map(|seed| run(&scene, seed).2).collect())
        })
        .collect();
    let corridor_poses = Scene::named("corridor").expect("preset").poses;
    scenes.push(("corridor".into(), corridor_poses, (1..=6).map(|seed| corridor(seed).1).collect()));
    for (name, truth, runs) in &scenes {
        for k in 1..truth.len() {
            let cells: Vec<String> = runs
                .iter()
                .map(|r| match r[k].pose() {
                    Some(p) => {
                        let (cm, deg) = off(&p, &truth[k]);
                        format!("{cm:.2} cm, {deg:.2}°")
                    }
                    None => r[k].status().to_string(),
                })
                .collect();
            println!("| {name} | {} | {} |", k + 1, cells.join(" | "));
        }
    }
    println!();
    println!("| scene | fused map error cm, true / estimated poses, seeds 1–6 | mean | ratio |");
    println!("|---|---|---|---|");
    for name in ["room-tour", "table-walk", "corridor"] {
        let (mut t, mut e, mut cells) = (0.0, 0.0, Vec::new());
        for seed in 1..=6 {
            let (scene, log, stops, estimates) = if name == "corridor" {
                corridor_run(seed)
            } else {
                let scene = Scene::named(name).expect("a tour");
                let (log, stops, estimates) = run(&scene, seed);
                (scene, log, stops, estimates)
            };
            let truth = if name == "corridor" { scene.poses.clone() } else { true_stops(&scene) };
            // The stops with a pose (the world stop and those placed), fused both ways.
            let with: Vec<usize> = (0..estimates.len()).filter(|&k| estimates[k].pose().is_some()).collect();
            let pick = |k: &usize| stops[*k];
            let these: Vec<Stop> = with.iter().map(pick).collect();
            let estimated: Vec<Pose> = with.iter().filter_map(|&k| estimates[k].pose()).collect();
            let true_poses: Vec<Pose> = with.iter().map(|&k| truth[k]).collect();
            let (a, b) =
                (fused_error(&scene, &log, &these, &true_poses), fused_error(&scene, &log, &these, &estimated));
            cells.push(format!("{a:.2} / {b:.2}"));
            (t, e) = (t + a / 6.0, e + b / 6.0);
        }
        println!("| {name} | {} | {t:.2} / {e:.2} | {:.2} |", cells.join(", "), e / t);
    }
}

/// The corridor's stops (one sweep each) with `seed`, and their estimates.
fn corridor(seed: u64) -> (Scene, Vec<StopEstimate>) {
    let (scene, _, _, estimates) = corridor_run(seed);
    (scene, estimates)
}

/// The corridor's scene, log, stops and estimates with `seed`.
fn corridor_run(seed: u64) -> (Scene, Log, Vec<Stop>, Vec<StopEstimate>) {
    let scene = Scene::named("corridor").expect("preset");
    let log = Log::from_bytes(&log_bytes(&scene, scene.poses.len(), Dialect::Sonarmap, seed).expect("simulates"));
    let stops: Vec<Stop> = (1..=scene.poses.len()).map(|k| Stop { first: k, last: k }).collect();
    let estimates = estimate_poses(&log, &stops, params(), &Settings::default()).expect("estimates");
    (scene, log, stops, estimates)
}

/// What each corridor stop rests on: its points (those off the walls marked *) and its lines
/// (normal °, distance cm, weight), seeds 1–6 (run with `--nocapture`).
#[test]
fn corridor_landmarks() {
    for seed in 1..=6 {
        let (scene, estimates) = corridor(seed);
        for (k, e) in estimates.iter().enumerate() {
            let pts: Vec<String> = (e.landmarks.iter().enumerate())
                .map(|(i, l)| {
                    let mark = if e.off_walls.contains(&i) { "*" } else { "" };
                    format!("{mark}({:.0}, {:.0}) w{}", l.pos.x, l.pos.y, l.weight)
                })
                .collect();
            let lines: Vec<String> =
                e.lines.iter().map(|l| format!("{:.1}° {:.1} w{}", l.normal_deg, l.dist_cm, l.weight)).collect();
            let error = e.pose().map(|p| off(&p, &scene.poses[k]));
            let error = error.map_or(String::new(), |(cm, deg)| format!(" ({cm:.2} cm, {deg:.2}°)"));
            println!(
                "seed {seed} stop {}: {}{error}; points {}; lines {}",
                k + 1,
                e.status(),
                pts.join(" "),
                lines.join(", ")
            );
        }
    }
}

#[test]
fn no_stop_is_placed_wrongly_on_24_more_seeds() {
    // Seeds 7–30, which no figure above was read from: every placement within the limits,
    // the symmetric room ambiguous in each (the corridor's fourth stop, resting on one wall and
    // three points, came out 2.2–2.9° off in 6 of them before `HEADING_SIGMA_DEG`, while its
    // heading rested on its points' bearings as much as on its wall; placed in 13 now, refitted
    // on its firm wall, within 2.6 cm and 1.5°).
    let within = |p: &Pose, truth: &Pose, what: &str| {
        let (cm, deg) = off(p, truth);
        assert!(cm <= POSE_CM && deg <= POSE_DEG, "{what}: {cm:.2} cm, {deg:.2}°");
    };
    for seed in 7..=30 {
        let (scene, estimates) = corridor(seed);
        for (k, e) in estimates.iter().enumerate().skip(1) {
            if let Some(p) = e.pose() {
                within(&p, &scene.poses[k], &format!("corridor seed {seed} stop {}", k + 1));
            }
        }
        for name in ["room-tour", "table-walk", "symmetric-room"] {
            let scene = Scene::named(name).expect("a tour");
            let truth = true_stops(&scene);
            let (_, _, estimates) = run(&scene, seed);
            for (k, e) in estimates.iter().enumerate().skip(1) {
                if let Some(p) = e.pose() {
                    within(&p, &truth[k], &format!("{name} seed {seed} stop {}", k + 1));
                }
                if name == "symmetric-room" {
                    assert_eq!(e.status(), "ambiguous", "seed {seed} stop {}", k + 1);
                }
            }
        }
    }
}
