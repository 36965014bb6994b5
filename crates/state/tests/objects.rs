//! The page's object memory (issue 18), its two halves together — the session's messages
//! taken by the objects worker's [`Tracker`] and its answers given back, as the page and
//! `www/objects.js` pass them: the same as `sonarmap track` on the same log (its checked-in
//! outputs), live as on a file, rewound by the timeline to what it was, started again when a
//! parameter changes, and unharmed by a live source's window.

use sonarmap_core::cluster::{Estimator, Params};
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::track::wire::ObjectView;
use sonarmap_core::track::{replay, ObjectMemory, ObjectState};
use sonarmap_state::session::Session;
use sonarmap_state::source::Source;
use sonarmap_state::tracker::{Reply, Tracker};

/// The objects worker, run here.
#[derive(Default)]
struct Worker(Tracker);

impl Worker {
    /// Hands the session's messages to the worker and its answers back until none is left;
    /// returns the exports' texts.
    fn pump(&mut self, s: &Session) -> Vec<String> {
        let mut texts = Vec::new();
        loop {
            let messages = s.take_object_messages();
            if messages.is_empty() {
                return texts;
            }
            for m in messages {
                match self.0.handle(&m).expect("the worker reads the page's messages") {
                    Some(Reply::Objects(o)) => {
                        s.receive_objects(&o).expect("the page reads the worker's answer");
                    }
                    Some(Reply::Report { text, .. }) => texts.push(text),
                    None => {}
                }
            }
        }
    }

    /// The objects on show once the worker has answered.
    fn objects(&mut self, s: &Session) -> (usize, Vec<ObjectView>) {
        s.objects();
        self.pump(s);
        let shown = s.objects();
        assert!(s.take_object_messages().is_empty(), "nothing more to ask");
        shown
    }

    /// The objects' export (`json`: the JSON document, else the CSV).
    fn export(&mut self, s: &Session, json: bool) -> String {
        s.request_objects_report(json);
        let mut texts = self.pump(s);
        assert_eq!(texts.len(), 1);
        texts.remove(0)
    }
}

/// What the page shows of a memory's objects.
fn views(m: &ObjectMemory) -> Vec<ObjectView> {
    m.objects().iter().map(ObjectView::of).collect()
}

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

/// A live session fed `bytes` in chunks of 23 bytes, 10 ms apart, with `window`, its objects
/// read after each chunk as the page draws them (`w` answering).
fn live(bytes: &[u8], params: Params, window: Option<usize>, w: &mut Worker) -> Session {
    let config = DecoderConfig::default();
    let mut s = Session::live("rig", config, params);
    s.replace_source(Source::live("rig", DecoderConfig { live: true, ..config }).with_window(window))
        .expect("an empty source suits");
    for (k, chunk) in bytes.chunks(23).enumerate() {
        s.push_bytes(chunk, k as f64 * 10.0);
        w.objects(&s);
    }
    s
}

/// The ids and states of `objects`.
fn ids(objects: &[ObjectView]) -> Vec<(u32, ObjectState)> {
    objects.iter().map(|o| (o.id, o.state)).collect()
}

#[test]
fn a_file_gives_what_the_cli_gives() {
    for (case, params) in
        [("i18-track", Params::default()), ("i18-track-pieces", Params::default()), ("i18-track-arc", arc_params())]
    {
        let (input, expected) = fixture(case);
        let s = Session::open(case, &input, params).expect("the fixture opens");
        let mut w = Worker::default();
        assert_eq!(w.export(&s, false), expected, "{case}");
        let doc: serde_json::Value = serde_json::from_str(&w.export(&s, true)).expect("JSON");
        let (rows, finals) = (doc["rows"].as_array().expect("rows"), doc["objects"].as_array().expect("objects"));
        assert_eq!(rows.len(), expected.lines().count() - 1, "{case}");
        let (sweep, objects) = w.objects(&s);
        assert_eq!(sweep + 1, s.sweep_count(), "{case}: after the last sweep");
        let final_ids: Vec<u64> = finals.iter().map(|o| o["object"].as_u64().expect("an id")).collect();
        assert_eq!(final_ids, objects.iter().map(|o| u64::from(o.id)).collect::<Vec<_>>(), "{case}");
        assert!(finals.iter().all(|o| o["trail"].is_array()) && rows.iter().all(|o| o.get("trail").is_none()));
    }
}

#[test]
fn the_json_is_the_clis() {
    let (input, _) = fixture("i18-track");
    let s = Session::open("i18-track", &input, Params::default()).expect("opens");
    let text = Worker::default().export(&s, true);
    assert!(text.ends_with("}\n"), "a newline after the document, as the CLI prints it");
    let doc: serde_json::Value = serde_json::from_str(&text).expect("JSON");
    assert_eq!(doc["sweeps"], 7);
    assert_eq!(doc["reading_ms"], 30.0);
    assert_eq!(doc["beam_width_deg"], 15.0);
    assert_eq!(doc["source"], "i18-track");
}

#[test]
fn the_timeline_rewinds_the_memory_to_what_it_was_after_that_sweep() {
    let (input, _) = fixture("i18-track");
    let mut s = Session::open("i18-track", &input, Params::default()).expect("opens");
    let mut w = Worker::default();
    let (track, clock) = s.track_setup();
    let mut after = Vec::new();
    replay(s.analysis(), track, clock, |_, m| after.push(views(m)));
    assert_eq!(after.len(), s.sweep_count());
    // Backwards, forwards and again: each sweep's memory, whatever was asked before.
    for k in (1..=after.len()).rev().chain(1..=after.len()).chain([3, 1, 7, 2]) {
        s.set_cursor(Some(k));
        assert_eq!(w.objects(&s), (k - 1, after[k - 1].clone()), "sweep {k}");
    }
    s.set_cursor(None);
    assert_eq!(w.objects(&s).1, after[after.len() - 1]);
}

#[test]
fn a_parameter_change_runs_it_again_as_a_fresh_open_would() {
    let (input, expected) = fixture("i18-track-arc");
    let mut s = Session::open("arc", &input, Params::default()).expect("opens");
    let mut w = Worker::default();
    let before = w.objects(&s);
    s.set_min_weight(3).expect("a weight");
    s.set_estimator(Estimator::Arc).expect("an estimate");
    s.choose(sonarmap_state::session::Choice::BeamWidth(20.0)).expect("a beam");
    s.refresh().expect("re-clusters");
    assert_eq!(w.export(&s, false), expected);
    assert_ne!(w.objects(&s), before);
    let fresh = Session::open("arc", &input, arc_params()).expect("opens");
    assert_eq!(w.objects(&s), Worker::default().objects(&fresh));
}

#[test]
fn live_it_follows_the_finished_sweeps_and_ends_as_the_file() {
    let (input, expected) = fixture("i18-track");
    let file = Session::open("rig", &input, Params::default()).expect("opens");
    let (track, clock) = file.track_setup();
    let mut after = Vec::new();
    replay(file.analysis(), track, clock, |_, m| after.push(views(m)));
    let config = DecoderConfig::default();
    let mut s = Session::live("rig", config, Params::default());
    let mut w = Worker::default();
    s.replace_source(Source::live("rig", DecoderConfig { live: true, ..config })).expect("suits");
    let mut seen = 0;
    for (k, chunk) in input.chunks(23).enumerate() {
        s.push_bytes(chunk, k as f64 * 10.0);
        let (sweep, objects) = w.objects(&s);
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
    assert_eq!(w.objects(&s).1, after[after.len() - 1]);
    assert_eq!(w.export(&s, false), expected);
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
    let (mut wk, mut ww) = (Worker::default(), Worker::default());
    let kept = live(text.as_bytes(), Params::default(), Some(window), &mut wk);
    let whole = live(text.as_bytes(), Params::default(), None, &mut ww);
    assert_eq!(kept.analysis().groups().len(), window);
    // The ids and certainties are the whole stream's, not a replay of the window's.
    assert_eq!(wk.objects(&kept), ww.objects(&whole));
    let (_, objects) = wk.objects(&kept);
    assert_eq!(objects.len(), 2, "{:?}", ids(&objects));
    assert!(objects.iter().all(|o| o.state == ObjectState::Tracked && o.sightings >= 38), "{objects:?}");
    // Rewound to any sweep kept: what the whole session's memory was after it.
    let (mut kept, mut whole) = (kept, whole);
    for at in kept.first_kept_sweep()..=kept.sweep_count() {
        kept.set_cursor(Some(at));
        whole.set_cursor(Some(at));
        assert_eq!(wk.objects(&kept), ww.objects(&whole), "sweep {at}");
    }
    // Its export starts from the memory before the first sweep kept: the same rows.
    let first = kept.first_kept_sweep();
    let rows = |s: &Session, w: &mut Worker| -> Vec<String> {
        w.export(s, false)
            .lines()
            .skip(1)
            .filter(|l| l.split(',').next().and_then(|n| n.parse::<usize>().ok()).is_some_and(|n| n >= first))
            .map(String::from)
            .collect()
    };
    assert_eq!(rows(&kept, &mut wk), rows(&whole, &mut ww));
}

#[test]
fn a_still_scene_keeps_its_ids_and_its_certainty_climbs() {
    let text = still_scene(8);
    let mut s = Session::open("still", text.as_bytes(), Params::default()).expect("opens");
    let mut w = Worker::default();
    let mut last: Option<Vec<(u32, f64)>> = None;
    for k in 2..=8 {
        s.set_cursor(Some(k));
        let now: Vec<(u32, f64)> = w.objects(&s).1.iter().map(|o| (o.id, o.certainty)).collect();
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
    let mut w = Worker::default();
    let before = w.objects(&s);
    assert!(!before.1.is_empty());
    s.set_accumulate(Some((1, 7))).expect("accumulates");
    assert!(w.objects(&s).1.is_empty());
    s.set_accumulate(None).expect("per sweep");
    assert_eq!(w.objects(&s), before);
}

#[test]
fn a_long_file_catches_up_some_sweeps_at_a_time_and_ends_as_a_replay() {
    use sonarmap_state::session::{CATCH_UP_SWEEPS, READ_SWEEPS};
    let sweeps = CATCH_UP_SWEEPS + READ_SWEEPS + 5;
    let text = still_scene(sweeps);
    let s = Session::open("long", text.as_bytes(), Params::default()).expect("opens");
    let mut w = Worker::default();
    let (track, clock) = s.track_setup();
    let mut after = Vec::new();
    replay(s.analysis(), track, clock, |_, m| after.push(views(m)));
    // The first read posts a few sweeps, later ones none: each shows the memory after the last
    // sweep posted, a replay's after that sweep.
    for read in 1..=3 {
        let (sweep, objects) = w.objects(&s);
        assert_eq!((sweep + 1, &objects), (READ_SWEEPS, &after[sweep]), "read {read}");
        assert!(s.objects_behind());
    }
    assert!(s.catch_up_objects(), "{CATCH_UP_SWEEPS} more");
    assert_eq!(w.objects(&s).0 + 1, READ_SWEEPS + CATCH_UP_SWEEPS);
    assert!(!s.catch_up_objects());
    assert!(!s.objects_behind());
    assert_eq!(w.objects(&s), (sweeps - 1, after[sweeps - 1].clone()));
    // Rewound past the newest: from the checkpoint before it, with the sweeps the page sends.
    let mut s = s;
    for k in [sweeps - 1, 40, 32, 31, 1, 100, sweeps] {
        s.set_cursor(Some(k));
        assert_eq!(w.objects(&s), (k - 1, after[k - 1].clone()), "sweep {k}");
    }
    // An export does not wait for the catch-up: it is whole at once.
    let fresh = Session::open("long", text.as_bytes(), Params::default()).expect("opens");
    assert_eq!(Worker::default().export(&fresh, false), w.export(&s, false));
}

#[test]
fn an_answer_about_an_older_memory_or_source_is_dropped_and_a_bad_one_is_an_error() {
    let (input, _) = fixture("i18-track");
    let mut s = Session::open("i18-track", &input, Params::default()).expect("opens");
    let mut w = Worker::default();
    w.objects(&s);
    // The question about the memory with minimum weight 1, answered after the change.
    s.set_cursor(Some(3));
    s.objects();
    let asked = s.take_object_messages();
    s.set_min_weight(3).expect("a weight");
    let fresh = w.objects(&s);
    for m in asked {
        if let Some(Reply::Objects(old)) = w.0.handle(&m).expect("reads") {
            assert_eq!(s.receive_objects(&old), Ok(false), "dropped");
        }
    }
    assert_eq!(s.objects(), fresh);
    assert!(s.receive_objects(&[5.0]).is_err());
    assert!(s.receive_objects(&[]).is_err());
    assert!(w.0.handle(&[9.0, 1.0]).is_err(), "an unknown kind");
}
