//! Replacing the source keeps every preference: each of the ways the page replaces the source
//! (a file opened whole or loaded in batches by the worker, the demo, a simulated scene, a rig
//! connecting, a recording restored from storage), from each kind of source on show, checked
//! preference by preference. Then what the data overrides, and how that is shown.
//!
//! Table-driven so that a new preference cannot go untested: [`chosen`] and
//! [`assert_same_preferences`] name every field of [`Preferences`] without `..`, so a field
//! added there does not compile here until it is given a non-default value and compared.

use sonarmap_core::cluster::{Estimator, Method, Params};
use sonarmap_core::decode::{DecoderConfig, Dialect, NoEcho};
use sonarmap_core::geometry::Point;
use sonarmap_core::loader::Loader;
use sonarmap_core::truth::{Shape, TrueObject};
use sonarmap_render::{Persistence, ViewAdjust};
use sonarmap_state::preferences::{Override, Preferences};
use sonarmap_state::session::{Session, SessionError};
use sonarmap_state::session_file;
use sonarmap_state::source::{Origin, Source};

/// Every preference at a value other than its default.
fn chosen() -> Preferences {
    let params = Params::new(12.5, 3, Method::Linkage)
        .and_then(|p| p.with_min_neighbours(2))
        .map(|p| p.with_estimator(Estimator::Arc))
        .expect("valid");
    Preferences {
        params,
        particles: false,
        lines: false,
        beam_cone: true,
        persistence: Some(Persistence::Current),
        show_truth: false,
        view: ViewAdjust { zoom: 2.5, pan_cm: (12.0, -7.0) },
        decoder: DecoderConfig {
            no_echo: NoEcho { sentinel: Some(999.0), max_range_cm: 350.0 },
            ..DecoderConfig::default()
        },
    }
}

/// Compares two sets of preferences field by field (naming the one that differs), then whole.
fn assert_same_preferences(got: &Preferences, want: &Preferences, context: &str) {
    let Preferences { params, particles, lines, beam_cone, persistence, show_truth, view, decoder } = *got;
    assert_eq!(params.method(), want.params.method(), "{context}: method");
    assert_eq!(params.threshold_cm(), want.params.threshold_cm(), "{context}: threshold");
    assert_eq!(params.min_weight(), want.params.min_weight(), "{context}: minimum weight");
    assert_eq!(params.min_neighbours(), want.params.min_neighbours(), "{context}: minimum neighbours");
    assert_eq!(params.estimator(), want.params.estimator(), "{context}: estimate");
    assert_eq!(particles, want.particles, "{context}: raw particles");
    assert_eq!(lines, want.lines, "{context}: detection lines");
    assert_eq!(beam_cone, want.beam_cone, "{context}: beam cone");
    assert_eq!(persistence, want.persistence, "{context}: Sweeps");
    assert_eq!(show_truth, want.show_truth, "{context}: ground truth drawn");
    assert_eq!(view, want.view, "{context}: zoom and pan");
    assert_eq!(decoder, want.decoder, "{context}: decoder settings");
    assert_eq!(got, want, "{context}");
}

#[test]
fn every_chosen_preference_differs_from_its_default() {
    let d = Preferences::default();
    let Preferences { params, particles, lines, beam_cone, persistence, show_truth, view, decoder } = chosen();
    assert_ne!(params.method(), d.params.method());
    assert_ne!(params.threshold_cm(), d.params.threshold_cm());
    assert_ne!(params.min_weight(), d.params.min_weight());
    assert_ne!(params.min_neighbours(), d.params.min_neighbours());
    assert_ne!(params.estimator(), d.params.estimator());
    assert_ne!(particles, d.particles);
    assert_ne!(lines, d.lines);
    assert_ne!(beam_cone, d.beam_cone);
    assert_ne!(persistence, d.persistence);
    assert_ne!(show_truth, d.show_truth);
    assert_ne!(view.zoom, d.view.zoom);
    assert_ne!(view.pan_cm, d.view.pan_cm);
    assert_ne!(decoder, d.decoder);
}

/// Three sweeps of a polar log: two objects each.
fn polar_log() -> String {
    let mut text = String::from("# three sweeps\n");
    for k in 0..3 {
        let angles: Vec<i32> = if k % 2 == 0 { (0..=90).collect() } else { (0..=90).rev().collect() };
        for a in angles {
            let r = if (20..30).contains(&a) {
                "60"
            } else if (60..70).contains(&a) {
                "90.5"
            } else {
                "0"
            };
            text.push_str(&format!("{a},{r}\n"));
        }
    }
    text
}

/// Bytes as our firmware sends them: a hello, then two sweeps.
fn rig_bytes() -> Vec<u8> {
    let mut text = String::from("#sonarmap-rig,1.0\n");
    for k in 0..2 {
        let angles: Vec<i32> = if k == 0 { (0..=40).collect() } else { (0..=40).rev().collect() };
        for a in angles {
            text.push_str(&format!("{a},{}\n", if (10..20).contains(&a) { "50" } else { "-" }));
        }
        text.push_str(&format!("#sweep,{}\n", k + 1));
    }
    text.into_bytes()
}

fn can() -> TrueObject {
    let centre = Point::from_polar(50.0, 15.0);
    TrueObject { label: "can 1".into(), shape: Shape::Round { centre, radius: 3.3 }, walk: None }
}

/// A way the page replaces the source, done as the shell does it.
type Way = fn(&mut Session) -> Result<(), SessionError>;

fn open_file(s: &mut Session) -> Result<(), SessionError> {
    let source = Source::open("walls.txt", polar_log().as_bytes(), s.preferences().decoder)?;
    s.replace_source(source)
}

/// The worker's path: batches into a loading session, whose source (and analysis) then
/// replaces the one on show.
fn load_in_batches(s: &mut Session) -> Result<(), SessionError> {
    let bytes = polar_log().into_bytes();
    let mut loading = Session::loading("large.txt", s.preferences().params);
    let mut loader = Loader::new(s.preferences().decoder);
    for slice in bytes.chunks(300) {
        loader.push(slice).expect("text");
        loading.absorb_encoded(&loader.take_batch().encode(), bytes.len() as f64).expect("a good batch");
    }
    loader.finish().expect("text");
    loading.absorb(loader.take_batch(), bytes.len() as f64);
    loading.finish_loading()?;
    s.replace_source(loading.into_source())
}

fn demo(s: &mut Session) -> Result<(), SessionError> {
    s.replace_source(Source::demo())
}

fn change_scene(s: &mut Session) -> Result<(), SessionError> {
    let config = DecoderConfig { dialect: Dialect::Sonarmap, ..DecoderConfig::default() };
    s.replace_source(Source::simulated("simulated rig · one can", config, vec![can()]))?;
    s.push_bytes(&rig_bytes(), 0.0);
    Ok(())
}

fn connect_rig(s: &mut Session) -> Result<(), SessionError> {
    s.replace_source(Source::live("rig: fake port, 115200 baud", s.preferences().decoder))?;
    for (k, chunk) in rig_bytes().chunks(7).enumerate() {
        s.push_bytes(chunk, k as f64 * 10.0);
    }
    Ok(())
}

/// The recording a live session left in the browser's storage, reopened after a reload.
fn restore(s: &mut Session) -> Result<(), SessionError> {
    let mut live = Session::live("rig: fake port", DecoderConfig::default(), Params::default());
    live.push_bytes(&rig_bytes(), 5.0);
    let text = live.recording().expect("recorded").to_text();
    s.replace_source(Source::open("restored recording from 2024-05-01", text.as_bytes(), s.preferences().decoder)?)
}

const WAYS: [(&str, Way); 6] = [
    ("open a file", open_file),
    ("load a large file through the worker", load_in_batches),
    ("the demo (scene off)", demo),
    ("change the simulated scene", change_scene),
    ("connect a rig", connect_rig),
    ("restore a live session from storage", restore),
];

/// Each kind of source the page can be showing when another replaces it.
fn starting_points() -> Vec<(&'static str, Session)> {
    let with = |way: Way| {
        let mut s = Session::demo();
        way(&mut s).expect("the start opens");
        s
    };
    vec![
        ("the demo", Session::demo()),
        ("a file", with(open_file)),
        ("a simulated scene", with(change_scene)),
        ("a rig", with(connect_rig)),
    ]
}

#[test]
fn every_way_of_replacing_the_source_keeps_every_preference() {
    for (from, start) in starting_points() {
        for (way, replace) in WAYS {
            let context = format!("{way}, from {from}");
            let mut s = start.clone();
            s.set_preferences(chosen()).expect("the chosen preferences suit every source");
            s.set_cursor(Some(1));
            assert_eq!(s.cursor(), Some(1));
            replace(&mut s).unwrap_or_else(|e| panic!("{context}: {e}"));
            assert_same_preferences(s.preferences(), &chosen(), &context);
            // And in force: nothing in these sources overrides them.
            let layers = s.layers();
            assert_eq!(s.overrides(), None, "{context}");
            assert_eq!(s.params(), chosen().params, "{context}");
            assert_eq!(
                (layers.particles, layers.lines, layers.beam_cone, layers.persistence),
                (false, false, true, Persistence::Current),
                "{context}"
            );
            assert_eq!(s.zoom(), 2.5, "{context}");
            assert_eq!(s.settings().params, chosen().params, "{context}: what a reload saves");
            // What named the old source's sweeps goes with it.
            assert_eq!(s.cursor(), None, "{context}: the timeline follows the new source");
        }
    }
}

/// The same through the controls' own setters, one by one, rather than all at once.
#[test]
fn preferences_set_by_the_controls_survive_every_way() {
    for (way, replace) in WAYS {
        let mut s = Session::demo();
        let want = chosen();
        s.set_threshold(want.params.threshold_cm()).expect("ok");
        s.set_min_weight(u64::from(want.params.min_weight())).expect("ok");
        s.set_method(want.params.method()).expect("ok");
        s.set_min_neighbours(u64::from(want.params.min_neighbours())).expect("ok");
        s.set_estimator(want.params.estimator()).expect("ok");
        s.set_layers(want.particles, want.lines);
        s.set_beam_cone(want.beam_cone);
        s.set_persistence(Persistence::Current);
        s.set_show_truth(want.show_truth);
        s.set_decoder(want.decoder);
        s.zoom_at(800, 500, 1.0, 2.0, 300.0, 200.0);
        s.pan_by(800, 500, 1.0, 15.0, -4.0);
        let view = s.preferences().view;
        assert_ne!(view, ViewAdjust::default());
        let want = Preferences { view, ..want };
        assert_same_preferences(s.preferences(), &want, "set by the controls");
        replace(&mut s).expect(way);
        assert_same_preferences(s.preferences(), &want, way);
    }
}

#[test]
fn the_truth_toggle_lives_in_the_preferences_and_the_objects_in_the_source() {
    let mut s = Session::demo();
    change_scene(&mut s).expect("scene");
    assert_eq!((s.origin(), s.truth().len()), (Origin::Simulator, 1));
    assert!(s.truth_reports().is_some());
    s.set_show_truth(false);
    change_scene(&mut s).expect("another scene");
    assert!(!s.preferences().show_truth, "hidden stays hidden on the next scene");
    open_file(&mut s).expect("a file");
    assert!(s.truth().is_empty() && s.truth_reports().is_none(), "real data has no truth");
    assert!(!s.preferences().show_truth);
}

/// Points without a reading order are clustered by linkage; the sweep method chosen is kept
/// and comes back with the next log, and the source line says why meanwhile.
#[test]
fn an_xy_file_overrides_the_method_and_says_so() {
    for (way, replace) in WAYS {
        let mut s = Session::demo();
        s.set_threshold(20.0).expect("ok");
        s.replace_source(Source::open("pts.csv", b"x,y\n0,0\n1,0\n50,50\n", s.preferences().decoder).expect("opens"))
            .expect("replaced");
        assert_eq!(s.params().method(), Method::Linkage, "in force");
        assert_eq!(s.preferences().params.method(), Method::Sweep, "as chosen");
        assert_eq!(s.params().threshold_cm(), 20.0, "the rest of the choice applies");
        assert_eq!(s.overrides(), Some(Override::LinkageForPoints));
        assert!(s.source_line().starts_with("pts.csv · 3 readings · linkage: x,y points"), "{}", s.source_line());
        // Choosing the sweep method now is refused with the reason; linkage is a real choice.
        let e = s.set_method(Method::Sweep).unwrap_err();
        assert!(e.to_string().contains("x,y points"), "{e}");
        assert_eq!(s.settings().params.method(), Method::Sweep, "a reload keeps the user's method");
        replace(&mut s).expect(way);
        assert_eq!((s.params().method(), s.overrides()), (Method::Sweep, None), "{way}");
        assert_eq!(s.source_line(), format!("{} · {} readings", s.source(), s.log().stats.readings), "{way}");
    }
}

/// Accumulating sweeps needs linkage while it lasts; sweep by sweep, the chosen method is back.
#[test]
fn accumulating_overrides_the_method_while_it_lasts() {
    let mut s = Session::demo();
    open_file(&mut s).expect("opens");
    s.set_accumulate(Some((1, 3))).expect("ok");
    assert_eq!((s.params().method(), s.overrides()), (Method::Linkage, Some(Override::LinkageForAccumulation)));
    assert!(s.set_method(Method::Sweep).is_err());
    s.set_accumulate(None).expect("ok");
    assert_eq!((s.params().method(), s.overrides()), (Method::Sweep, None));
    // A new source starts sweep by sweep, with the chosen method.
    s.set_accumulate(Some((1, 3))).expect("ok");
    open_file(&mut s).expect("opens");
    assert_eq!((s.analysis().scope(), s.params().method()), (sonarmap_core::analysis::Scope::PerSweep, Method::Sweep));
}

/// No Sweeps choice: each source's default (live: the last three; a file: all). A choice
/// outlasts every source.
#[test]
fn the_sweeps_default_is_the_sources_until_the_user_chooses() {
    let expected = [
        ("open a file", Persistence::All),
        ("load a large file through the worker", Persistence::All),
        ("the demo (scene off)", Persistence::All),
        ("change the simulated scene", Persistence::Last(3)),
        ("connect a rig", Persistence::Last(3)),
        ("restore a live session from storage", Persistence::All),
    ];
    for ((way, replace), (named, default)) in WAYS.into_iter().zip(expected) {
        assert_eq!(way, named);
        let mut s = Session::demo();
        replace(&mut s).expect(way);
        assert_eq!((s.preferences().persistence, s.persistence()), (None, default), "{way}");
        assert_eq!(s.settings().persistence, None, "{way}: a reload saves no choice");
        s.set_persistence(Persistence::Last(10));
        for (again, replace) in WAYS {
            replace(&mut s).expect(again);
            assert_eq!(s.persistence(), Persistence::Last(10), "{way}, then {again}");
        }
    }
    // A very large file's default is its last ten sweeps.
    let mut text = String::new();
    for k in 0..30 {
        let angles: Vec<i32> = if k % 2 == 0 { (0..=180).collect() } else { (0..=180).rev().collect() };
        for a in angles {
            for _ in 0..4 {
                text.push_str(&format!("{a},{}\n", 50 + k));
            }
        }
    }
    let mut s = Session::demo();
    s.replace_source(Source::open("big.txt", text.as_bytes(), DecoderConfig::default()).expect("opens")).expect("ok");
    assert_eq!(s.persistence(), Persistence::Last(10));
}

/// A session file is a saved view: its settings win (the user asked for them); what it does
/// not hold (beam cone, ground truth, zoom and pan) stays as chosen.
#[test]
fn a_session_file_restores_its_view_and_keeps_the_rest() {
    let mut saved = Session::open("three.txt", polar_log().as_bytes(), Params::default()).expect("opens");
    saved.set_threshold(4.0).expect("ok");
    saved.set_layers(true, false);
    saved.set_accumulate(Some((1, 2))).expect("ok");
    let file = session_file::write(&saved, polar_log().as_bytes(), &DecoderConfig::default());
    let mut s = Session::demo();
    s.set_preferences(chosen()).expect("ok");
    session_file::open_in(&mut s, file.as_bytes()).expect("opens");
    assert_eq!(s.source(), "three.txt");
    assert_eq!(s.rows(), saved.rows());
    let p = s.preferences();
    assert_eq!((p.params, p.particles, p.lines), (saved.preferences().params, true, false));
    assert_eq!((p.persistence, p.decoder), (Some(Persistence::All), DecoderConfig::default()));
    assert_eq!((p.beam_cone, p.show_truth, p.view), (true, false, chosen().view), "not in the file: kept");
    // A damaged file changes nothing.
    let before = s.preferences().to_owned();
    assert!(session_file::open_in(&mut s, b"{\"sonarmap_session\": 1}").is_err());
    assert_eq!((s.source(), s.preferences()), ("three.txt", &before));
}

#[test]
fn a_failed_replacement_changes_nothing() {
    let mut s = Session::demo();
    s.set_preferences(chosen()).expect("ok");
    let rows = s.rows();
    assert!(Source::open("empty.txt", b"# nothing\n", s.preferences().decoder).is_err());
    let mut empty = Session::loading("empty.txt", Params::default());
    assert!(empty.finish_loading().is_err());
    assert_eq!((s.source(), s.rows()), (sonarmap_core::demo::DEMO_NAME, rows));
    assert_same_preferences(s.preferences(), &chosen(), "after a failed open");
}
