//! Why a walker's track breaks (the diagnostic behind the association rules of
//! `core::track::memory`): per sweep of the `person-crossing` preset, each detection (where,
//! when, weight), where the walker truly was then, each object of the memory before the sweep
//! (its prediction to the detection's time and the gate's d², moving and still) and after it;
//! `ERR` lines: a walker detection's range and bearing error; `SUMMARY` lines: which object took
//! each of the walker's clusters; `IDS`: the objects seen twice or more that took one (one, when
//! one object followed it). Prints only, asserts nothing (run with `--nocapture`; `WHY_SPEED=30,35`
//! cm/s, `WHY_SEEDS=3,7`, `WHY_SETTLE=10` ms; the `IDS` lines go to stderr, with `WHY_QUIET=1` only the seeds not followed by one object):
//!
//!     WHY_SPEED=30 WHY_SEEDS=3 cargo test -p sonarmap-sim --features paths \
//!         --test tracking_why -- --nocapture
#![cfg(feature = "paths")]

use sonarmap_core::analysis::{Analysis, Scope, SweepLabel};
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::{DecoderConfig, Dialect};
use sonarmap_core::geometry::Point;
use sonarmap_core::log::Log;
use sonarmap_core::track::gate::{distance2, measurement_cov};
use sonarmap_core::track::{sweep_input, Clock, ObjectMemory, TrackParams};
use sonarmap_sim::{Scene, Simulator};

fn env_list(name: &str, default: &str) -> Vec<f64> {
    std::env::var(name)
        .unwrap_or_else(|_| default.to_string())
        .split(',')
        .filter_map(|s| s.trim().parse().ok())
        .collect()
}

#[test]
fn why_a_walker_track_breaks() {
    let speeds = env_list("WHY_SPEED", "30");
    let seeds = env_list("WHY_SEEDS", "1");
    let settle = env_list("WHY_SETTLE", "30")[0];
    let quiet = std::env::var("WHY_QUIET").is_ok();
    for &speed in &speeds {
        let mut single = 0;
        for &seed in &seeds {
            let mut ids: std::collections::BTreeSet<u32> = std::collections::BTreeSet::new();
            let mut seen_twice: std::collections::BTreeSet<u32> = std::collections::BTreeSet::new();
            let mut scene = Scene::named("person-crossing").expect("preset");
            if let Some(sonarmap_sim::Object::Round { path: Some(p), .. }) = scene.objects.last_mut() {
                p.speed_cm_s = speed;
            }
            let person = scene.objects.last().expect("person").clone();
            let sweeps = (680.0 / speed / (181.0 * settle / 1000.0)).ceil() as usize + 1;
            let mut sim = Simulator::new(scene.clone(), seed as u64).with_settle_ms(settle).expect("settle");
            let bytes = sim.sweeps_for(Dialect::Sonarmap, sweeps).expect("simulates");
            let log = Log::from_bytes_with(&bytes, DecoderConfig::default());
            let clock = log.hello.as_deref().and_then(Clock::from_hello).expect("clock");
            let params = Params::default().with_min_weight(3).expect("valid");
            let analysis = Analysis::new(&log, Scope::PerSweep, params).expect("clusters");
            let mut memory = ObjectMemory::new(TrackParams::default());
            println!("\n=== {speed} cm/s, seed {seed}, settle {settle} ms");
            for g in analysis.groups() {
                let SweepLabel::Index(k) = g.sweep else { continue };
                let input = sweep_input(g, k, 0, clock);
                println!("sweep {k} (t {:.1} s)", input.t_s);
                for d in &input.detections {
                    let truth = person.centre_at(d.t_s).expect("round");
                    let off = d.pos.distance(truth);
                    let r = measurement_cov(input.origin, d.pos, 15.0);
                    let mark = if off < 45.0 { "  <- person" } else { "" };
                    println!(
                        "  det c{} ({:.0},{:.0}) t {:.2} w {} | person then ({:.0},{:.0}) off {:.0}{mark}",
                        d.cluster, d.pos.x, d.pos.y, d.t_s, d.weight, truth.x, truth.y, off
                    );
                    for o in memory.objects() {
                        let p = o.filter.predict(d.t_s);
                        let s = p.cov.plus(r);
                        let p0 = o.filter.predict_still(d.t_s);
                        let s0 = p0.cov.plus(r);
                        let (d2, d20) = (distance2(d.pos, p.pos, s), distance2(d.pos, p0.pos, s0));
                        if d2 < 50.0 || d20 < 50.0 || off < 45.0 && o.filter.speed() > 10.0 {
                            println!(
                                "      obj {} moving-pred ({:.0},{:.0}) σ {:.0} d² {:.1} | still d² {:.1}",
                                o.id,
                                p.pos.x,
                                p.pos.y,
                                p.cov.a.max(p.cov.d).sqrt(),
                                d2,
                                d20
                            );
                        }
                    }
                }
                memory.update(&input);
                seen_twice.extend(memory.objects().iter().filter(|o| o.sightings >= 2).map(|o| o.id));
                for d in &input.detections {
                    let truth = person.centre_at(d.t_s).expect("round");
                    if d.pos.distance(truth) < 45.0 {
                        let rel_t = Point::new(truth.x - input.origin.x, truth.y - input.origin.y);
                        let rel_d = Point::new(d.pos.x - input.origin.x, d.pos.y - input.origin.y);
                        let mut db = rel_d.bearing_deg() - rel_t.bearing_deg();
                        if db > 180.0 {
                            db -= 360.0
                        } else if db < -180.0 {
                            db += 360.0
                        }
                        println!(
                            "  ERR sweep {k} dir {} range {:.0} dr {:.1} dbearing {:.1} deg w {}",
                            if k % 2 == 0 { "up" } else { "down" },
                            rel_t.range(),
                            rel_d.range() - rel_t.range(),
                            db,
                            d.weight
                        );
                        let by: Vec<u32> =
                            memory.objects().iter().filter(|o| o.cluster == Some(d.cluster)).map(|o| o.id).collect();
                        ids.extend(by.iter().copied());
                        println!(
                            "  SUMMARY sweep {k} person det c{} t {:.2} w {} taken as primary by {by:?}",
                            d.cluster, d.t_s, d.weight
                        );
                    }
                }
                for o in memory.objects() {
                    println!(
                        "  -> obj {} {:?} n{} pos ({:.0},{:.0}) v ({:.0},{:.0}) ±{:.0} t {:.2} misses {} cluster {:?}",
                        o.id,
                        o.state,
                        o.sightings,
                        o.position().x,
                        o.position().y,
                        o.filter.state[2],
                        o.filter.state[3],
                        o.filter.speed_sigma(),
                        o.filter.t_s,
                        o.misses,
                        o.cluster
                    );
                }
            }
            ids.retain(|i| seen_twice.contains(i));
            single += usize::from(ids.len() == 1);
            if !quiet || ids.len() != 1 {
                eprintln!("IDS {speed} seed {seed}: {ids:?}");
            }
        }
        eprintln!(
            "IDS {speed}: one object seen twice or more took the person's detections in {single}/{}",
            seeds.len()
        );
    }
}
