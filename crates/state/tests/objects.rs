//! The page's object memory (issue 18): the same as `sonarmap track` on the same log (its
//! checked-in outputs), live as on a file, rewound by the timeline to what it was, started
//! again when a parameter changes, and unharmed by a live source's window.

use sonarmap_core::cluster::{Estimator, Params};
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::track::{replay, ObjectState, TrackedObject};
use sonarmap_state::session::Session;
use sonarmap_state::source::Source;

/// A fixture's input and the CLI's output on it.
fn fixture(case: &str) -> (Vec<u8>, String) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures").join(case);
    let input = std::fs::read(dir.join("input.txt")).expect("fixture input");
    let out = std::fs::read_to_string(dir.join("stdout.csv")).expect("fixture output");
    (input, out)
}

fn arc_params() -> Params {
    let p = Params::default().with_min_weight(3).expect("3 is a weight");
    p.with_estimator(Estimator::Arc).with_beam_width(20.0).expect("20° is a beam")
}

/// A live session fed `bytes` in chunks of 23 bytes, 10 ms apart, with `window`.
fn live(bytes: &[u8], params: Params, window: Option<usize>) -> Session {
    let config = DecoderConfig::default();
    let mut s = Session::live("rig", config, params);
    s.replace_source(Source::live("rig", DecoderConfig { live: true, ..config }).with_window(window))
        .expect("an empty source suits");
    for (k, chunk) in bytes.chunks(23).enumerate() {
        s.push_bytes(chunk, k as f64 * 10.0);
    }
    s
}

/// The ids and states of `objects`.
fn ids(objects: &[TrackedObject]) -> Vec<(u32, ObjectState)> {
    objects.iter().map(|o| (o.id, o.state)).collect()
}

#[test]
fn a_file_gives_what_the_cli_gives() {
    for (case, params) in
        [("i18-track", Params::default()), ("i18-track-pieces", Params::default()), ("i18-track-arc", arc_params())]
    {
        let (input, expected) = fixture(case);
        let s = Session::open(case, &input, params).expect("the fixture opens");
        assert_eq!(s.objects_csv(), expected, "{case}");
        let doc = s.objects_json();
        assert_eq!(doc.rows.len(), expected.lines().count() - 1, "{case}");
        let (sweep, objects) = s.objects();
        assert_eq!(sweep + 1, s.sweep_count(), "{case}: after the last sweep");
        let final_ids: Vec<u32> = doc.objects.iter().map(|o| o.object).collect();
        assert_eq!(final_ids, objects.iter().map(|o| o.id).collect::<Vec<_>>(), "{case}");
        assert!(doc.objects.iter().all(|o| o.trail.is_some()) && doc.rows.iter().all(|o| o.trail.is_none()));
    }
}

#[test]
fn the_json_is_the_clis() {
    let (input, _) = fixture("i18-track");
    let s = Session::open("i18-track", &input, Params::default()).expect("opens");
    let doc = serde_json::to_value(s.objects_json()).expect("plain numbers");
    assert_eq!(doc["sweeps"], 7);
    assert_eq!(doc["reading_ms"], 30.0);
    assert_eq!(doc["beam_width_deg"], 15.0);
    assert_eq!(doc["source"], "i18-track");
}

#[test]
fn the_timeline_rewinds_the_memory_to_what_it_was_after_that_sweep() {
    let (input, _) = fixture("i18-track");
    let mut s = Session::open("i18-track", &input, Params::default()).expect("opens");
    let (track, clock) = s.track_setup();
    let mut after = Vec::new();
    replay(s.analysis(), track, clock, |_, m| after.push(m.objects().to_vec()));
    assert_eq!(after.len(), s.sweep_count());
    // Backwards, forwards and again: each sweep's memory, whatever was asked before.
    for k in (1..=after.len()).rev().chain(1..=after.len()).chain([3, 1, 7, 2]) {
        s.set_cursor(Some(k));
        assert_eq!(s.objects(), (k - 1, after[k - 1].clone()), "sweep {k}");
    }
    s.set_cursor(None);
    assert_eq!(s.objects().1, after[after.len() - 1]);
}

#[test]
fn a_parameter_change_runs_it_again_as_a_fresh_open_would() {
    let (input, expected) = fixture("i18-track-arc");
    let mut s = Session::open("arc", &input, Params::default()).expect("opens");
    let before = s.objects();
    s.set_min_weight(3).expect("a weight");
    s.set_estimator(Estimator::Arc).expect("an estimate");
    s.choose(sonarmap_state::session::Choice::BeamWidth(20.0)).expect("a beam");
    s.refresh().expect("re-clusters");
    assert_eq!(s.objects_csv(), expected);
    assert_ne!(s.objects(), before);
    let fresh = Session::open("arc", &input, arc_params()).expect("opens");
    assert_eq!(s.objects(), fresh.objects());
}

#[test]
fn live_it_follows_the_finished_sweeps_and_ends_as_the_file() {
    let (input, expected) = fixture("i18-track");
    let file = Session::open("rig", &input, Params::default()).expect("opens");
    let (track, clock) = file.track_setup();
    let mut after = Vec::new();
    replay(file.analysis(), track, clock, |_, m| after.push(m.objects().to_vec()));
    let config = DecoderConfig::default();
    let mut s = Session::live("rig", config, Params::default());
    s.replace_source(Source::live("rig", DecoderConfig { live: true, ..config })).expect("suits");
    let mut seen = 0;
    for (k, chunk) in input.chunks(23).enumerate() {
        s.push_bytes(chunk, k as f64 * 10.0);
        let (sweep, objects) = s.objects();
        // The sweep being swept is not in the memory yet; the finished ones are the file's.
        let finished = s.analysis().groups().len().saturating_sub(1);
        if finished > 0 {
            assert_eq!(sweep + 1, finished);
            assert_eq!(ids(&objects), ids(&after[sweep]), "after sweep {}", sweep + 1);
            seen = seen.max(finished);
        } else {
            assert!(objects.is_empty());
        }
    }
    assert_eq!(seen, after.len() - 1);
    s.end_live();
    assert_eq!(s.objects().1, after[after.len() - 1]);
    assert_eq!(s.objects_csv(), expected);
}

/// `sweeps` sweeps of 0..=180 and back in steps of 3°: a wall and a can, still.
fn still_scene(sweeps: usize) -> String {
    let mut text = String::from("#sonarmap-rig,1.0,step=3\n");
    for sweep in 0..sweeps {
        let angles: Vec<usize> =
            if sweep % 2 == 0 { (0..=180).step_by(3).collect() } else { (0..=180).rev().step_by(3).collect() };
        for a in angles {
            match a {
                30..=60 => text.push_str(&format!("{a},150.{}\n", (a + sweep) % 10)),
                120..=135 => text.push_str(&format!("{a},80\n")),
                _ => text.push_str(&format!("{a},-\n")),
            }
        }
        text.push_str(&format!("#sweep,{}\n", sweep + 1));
    }
    text
}

#[test]
fn a_live_window_forgets_sweeps_but_not_the_objects_or_the_timeline() {
    let text = still_scene(40);
    let window = 12;
    let kept = live(text.as_bytes(), Params::default(), Some(window));
    let whole = live(text.as_bytes(), Params::default(), None);
    assert_eq!(kept.analysis().groups().len(), window);
    // The ids and certainties are the whole stream's, not a replay of the window's.
    assert_eq!(kept.objects(), whole.objects());
    let (_, objects) = kept.objects();
    assert_eq!(objects.len(), 2, "{:?}", ids(&objects));
    assert!(objects.iter().all(|o| o.state == ObjectState::Tracked && o.sightings >= 38), "{objects:?}");
    // Rewound to any sweep kept: what the whole session's memory was after it.
    let (mut kept, mut whole) = (kept, whole);
    for at in kept.first_kept_sweep()..=kept.sweep_count() {
        kept.set_cursor(Some(at));
        whole.set_cursor(Some(at));
        assert_eq!(kept.objects(), whole.objects(), "sweep {at}");
    }
    // Its export starts from the memory before the first sweep kept: the same rows.
    let first = kept.first_kept_sweep();
    let rows = |s: &Session| -> Vec<String> {
        s.objects_csv()
            .lines()
            .skip(1)
            .filter(|l| l.split(',').next().and_then(|n| n.parse::<usize>().ok()).is_some_and(|n| n >= first))
            .map(String::from)
            .collect()
    };
    assert_eq!(rows(&kept), rows(&whole));
}

#[test]
fn a_still_scene_keeps_its_ids_and_its_certainty_climbs() {
    let text = still_scene(8);
    let mut s = Session::open("still", text.as_bytes(), Params::default()).expect("opens");
    let mut last: Option<Vec<(u32, f64)>> = None;
    for k in 2..=8 {
        s.set_cursor(Some(k));
        let now: Vec<(u32, f64)> = s.objects().1.iter().map(|o| (o.id, o.certainty)).collect();
        if let Some(before) = &last {
            assert_eq!(now.iter().map(|p| p.0).collect::<Vec<_>>(), before.iter().map(|p| p.0).collect::<Vec<_>>());
            assert!(now.iter().zip(before).all(|(a, b)| a.1 > b.1), "{now:?} after {before:?}");
        }
        last = Some(now);
    }
}

#[test]
fn accumulated_sweeps_have_no_objects_and_per_sweep_brings_them_back() {
    let (input, _) = fixture("i18-track");
    let mut s = Session::open("i18-track", &input, Params::default()).expect("opens");
    let before = s.objects();
    s.set_accumulate(Some((1, 7))).expect("accumulates");
    assert!(s.objects().1.is_empty());
    s.set_accumulate(None).expect("per sweep");
    assert_eq!(s.objects(), before);
}

#[test]
fn a_long_file_catches_up_some_sweeps_at_a_time_and_ends_as_a_replay() {
    use sonarmap_state::session::{CATCH_UP_SWEEPS, READ_SWEEPS};
    let sweeps = CATCH_UP_SWEEPS + READ_SWEEPS + 5;
    let text = still_scene(sweeps);
    let s = Session::open("long", text.as_bytes(), Params::default()).expect("opens");
    let (track, clock) = s.track_setup();
    let mut after = Vec::new();
    replay(s.analysis(), track, clock, |_, m| after.push(m.objects().to_vec()));
    // The first read feeds a few sweeps, later ones none: each shows the memory after the last
    // sweep fed, a replay's after that sweep.
    for read in 1..=3 {
        let (sweep, objects) = s.objects();
        assert_eq!((sweep + 1, &objects), (READ_SWEEPS, &after[sweep]), "read {read}");
        assert!(s.objects_behind());
    }
    assert!(s.catch_up_objects(), "{CATCH_UP_SWEEPS} more");
    assert_eq!(s.objects().0 + 1, READ_SWEEPS + CATCH_UP_SWEEPS);
    assert!(!s.catch_up_objects());
    assert!(!s.objects_behind());
    assert_eq!(s.objects(), (sweeps - 1, after[sweeps - 1].clone()));
    // An export does not wait: it is whole at once.
    let fresh = Session::open("long", text.as_bytes(), Params::default()).expect("opens");
    assert_eq!(fresh.objects_csv(), s.objects_csv());
}
