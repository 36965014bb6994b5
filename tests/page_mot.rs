//! Page = tests for the tracking's measures against a simulated scene's truth (issue 18): the
//! page's state on the simulated rig's bytes of a moving preset (its simulator's seed, fed live
//! as the page's timer feeds it), its objects worker's half ([`Tracker`], run here on what the
//! page posts) answering, gives the ground-truth panel the CLEAR MOT measures that core's
//! [`Mot`] gives when fed sweep by sweep as the tracking tests feed it (`crates/sim/tests/tracking.rs`:
//! where each true object was when the sweep saw it, `mot::seen_in_sweep`), with the settings of
//! a first visit to the page's simulated rig and with the CLI's defaults. Prints the figures
//! (and the walkers' speed errors):
//!
//!     cargo test --test page_mot -- --nocapture
#![cfg(not(target_arch = "wasm32"))]

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::{DecoderConfig, Dialect};
use sonarmap_core::log::Log;
use sonarmap_core::mot::{on_wall, reported, seen_in_sweep, Mot};
use sonarmap_core::track::replay;
use sonarmap_core::truth::Shape;
use sonarmap_sim::{Scene, Simulator, MOVING_PRESETS};
use sonarmap_state::session::Session;
use sonarmap_state::settings::Settings;
use sonarmap_state::source::Source;
use sonarmap_state::tracker::{Reply, Tracker};

/// The page's simulated rig on `scene` (seed 1, as the page's), `sweeps` sweeps fed in chunks as
/// its timer does, the objects worker answering after each; returns the panel's texts and how
/// many sweeps were finished (a live source's last one is still being swept).
fn page(scene: &Scene, bytes: &[u8], params: Params) -> (Vec<String>, Session) {
    let config = DecoderConfig { dialect: Dialect::Sonarmap, ..DecoderConfig::default() };
    let mut s = Session::live("simulated rig", config, params);
    s.replace_source(Source::simulated("simulated rig", DecoderConfig { live: true, ..config }, scene.true_objects()))
        .expect("an empty source suits");
    let mut worker = Tracker::new();
    for (k, chunk) in bytes.chunks(400).enumerate() {
        s.push_bytes(chunk, k as f64 * 50.0);
        s.objects();
        loop {
            let messages = s.take_object_messages();
            if messages.is_empty() {
                break;
            }
            for m in messages {
                if let Some(Reply::Objects(o)) = worker.handle(&m).expect("the worker reads the page's messages") {
                    s.receive_objects(&o).expect("the page reads the worker's answer");
                }
            }
            s.objects();
        }
    }
    (s.tracking_measures(), s)
}

/// The settings a first visit to the page's simulated rig clusters with (issue 17's classroom
/// start: minimum weight 3, bridge 1), and the CLI's defaults.
fn settings() -> [(&'static str, Params); 2] {
    let mut first_visit = Settings::default();
    first_visit.start_classroom("");
    [("the page's first visit", first_visit.params), ("the CLI's defaults", Params::default())]
}

/// Sweeps simulated: the whole crossing (a walker is in reach for about 19 s of the 24 s it
/// walks; 5 finished sweeps are 27 s).
const SWEEPS: usize = 6;

#[test]
fn the_panel_shows_the_mot_of_the_tracking_tests_on_the_moving_presets() {
    let load = std::fs::read_to_string("/proc/loadavg").unwrap_or_default();
    println!("\nthe page's ground-truth panel (seed 1, {} finished sweeps; load {})", SWEEPS - 1, load.trim());
    for (settings, params) in settings() {
        println!("with {settings} (minimum weight {}, bridge {}):", params.min_weight(), params.bridge());
        for name in MOVING_PRESETS {
            panel_on(name, params);
        }
    }
}

/// Checks the panel's texts on the moving preset `name` against [`Mot`] fed as the tracking tests
/// feed it, and prints them with the walkers' speed errors (once a track was seen three times).
fn panel_on(name: &str, params: Params) {
    let scene = Scene::named(name).expect("a moving preset");
    let bytes = Simulator::new(scene.clone(), 1).sweeps_for(Dialect::Sonarmap, SWEEPS).expect("simulates");
    let (measures, session) = page(&scene, &bytes, params);
    // The same sweeps measured directly (the last is still being swept on the page).
    let log = Log::from_bytes_with(&bytes, DecoderConfig::default());
    let analysis = Analysis::new(&log, Scope::PerSweep, params).expect("clusters");
    let (track, clock) = session.track_setup();
    let truth = scene.true_objects();
    let walls: Vec<_> = truth.iter().filter(|o| o.is_wall()).cloned().collect();
    let finished = analysis.groups().len() - 1;
    let mut mot = Mot::new();
    let mut speed_errors = Vec::new();
    replay(&analysis, track, clock, |k, memory| {
        if k >= finished {
            return;
        }
        let g = &analysis.groups()[k];
        let truths = seen_in_sweep(&truth, g, &|i| log.readings.angle_deg(i), clock, track.max_range_cm);
        let shown = reported(memory.objects());
        mot.frame(&truths, &shown, &|p| on_wall(&walls, p));
        // A walker's track seen in this sweep, three times or more: its speed against the
        // walker's at the track's own time.
        for t in &truths {
            let o = &truth[t.id as usize];
            let (Some(walk), Shape::Round { centre, .. }) = (&o.walk, &o.shape) else { continue };
            let seen = |id: u32| memory.objects().iter().find(|m| m.id == id && m.last_sweep == k && m.sightings >= 3);
            let Some(m) = mot.last_match(t.id).and_then(seen) else { continue };
            let v = walk.velocity([centre.x, centre.y], m.filter.t_s).range();
            if v > 0.0 {
                speed_errors.push((m.speed() - v).abs() / v);
            }
        }
    });
    assert!(mot.truths > 0, "{name}: the walkers and the cans are in reach");
    assert_eq!(measures.first(), Some(&mot.summary(finished)), "{name}");
    for (k, o) in truth.iter().enumerate() {
        let cell = measures.get(1 + k).map_or("—", String::as_str);
        assert_eq!(cell, mot.cell(k as u32), "{name}: {}", o.label);
    }
    let speeds = if speed_errors.is_empty() {
        "no walker's track seen three times".to_string()
    } else {
        let max = speed_errors.iter().copied().fold(0.0, f64::max);
        let mean = speed_errors.iter().sum::<f64>() / speed_errors.len() as f64;
        format!("walkers' speed error {:.0} % mean, {:.0} % max (n={})", 100.0 * mean, 100.0 * max, speed_errors.len())
    };
    println!("  {name}: {}; {speeds}", measures[0]);
    for (k, o) in truth.iter().enumerate().filter(|(_, o)| !o.is_wall()) {
        println!("    {:<9} {}", o.label, mot.cell(k as u32));
    }
}
