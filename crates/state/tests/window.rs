//! A live source's window in the page's state: a rig streaming all day keeps its last
//! [`LIVE_SWEEPS`] sweeps in memory. What the page shows of them (the table's rows for every
//! Sweeps choice, the timeline, the status line, the rig's numbers) is what a source that keeps
//! everything shows; the counts are the whole stream's; the recording counts every byte; a
//! file keeps every sweep.

use sonarmap_core::analysis::SweepLabel;
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::DecoderConfig;
use sonarmap_render::Persistence;
use sonarmap_state::session::Session;
use sonarmap_state::source::{Source, LIVE_SWEEPS};

/// `sweeps` sweeps of 0..=180 and back in steps of 3°: a wall, a box, a person moving, the
/// marks of the firmware.
fn stream(sweeps: usize) -> String {
    let mut text = String::from("#sonarmap-rig,1.0,step=3\n");
    for sweep in 0..sweeps {
        let angles: Vec<usize> =
            if sweep % 2 == 0 { (0..=180).step_by(3).collect() } else { (0..=180).rev().step_by(3).collect() };
        for a in angles {
            let person = 100 + (sweep * 7) % 60;
            match a {
                30..=60 => text.push_str(&format!("{a},150.{}\n", (a + sweep) % 10)),
                90..=99 => text.push_str(&format!("{a},{person}\n")),
                120..=140 => text.push_str(&format!("{a},80\n")),
                _ => text.push_str(&format!("{a},-\n")),
            }
        }
        text.push_str(&format!("#sweep,{}\n", sweep + 1));
    }
    text
}

/// A live session fed `text` in chunks of 17 bytes, 10 ms apart; `window` as the source's.
fn live(text: &str, window: Option<usize>) -> Session {
    let config = DecoderConfig::default();
    let mut s = Session::live("rig", config, Params::default());
    let source = Source::live("rig", DecoderConfig { live: true, ..config }).with_window(window);
    s.replace_source(source).expect("an empty source suits");
    for (k, chunk) in text.as_bytes().chunks(17).enumerate() {
        s.push_bytes(chunk, k as f64 * 10.0);
    }
    s
}

/// The rows of sweeps from `first` (1-based) on.
fn rows_from(s: &Session, first: usize) -> Vec<sonarmap_core::export::ClusterRow> {
    s.rows().into_iter().filter(|r| matches!(r.sweep, SweepLabel::Index(i) if i + 1 >= first)).collect()
}

#[test]
fn a_live_session_keeps_its_window_and_shows_what_a_whole_one_shows() {
    let text = stream(3 * LIVE_SWEEPS + 5);
    let mut kept = live(&text, Some(LIVE_SWEEPS));
    let mut whole = live(&text, None);
    let sweeps = whole.sweep_count();
    assert!(sweeps > 3 * LIVE_SWEEPS, "{sweeps} sweeps");
    assert_eq!(kept.analysis().groups().len(), LIVE_SWEEPS);
    assert_eq!(kept.sweep_count(), sweeps);
    let first = sweeps - LIVE_SWEEPS + 1;
    assert_eq!((kept.first_kept_sweep(), whole.first_kept_sweep()), (first, 1));
    // Every Sweeps choice the page offers but "all" shows the same rows and status line.
    for p in [Persistence::Current, Persistence::Last(3), Persistence::Last(10)] {
        kept.set_persistence(p);
        whole.set_persistence(p);
        assert_eq!(kept.rows(), whole.rows(), "{p:?}");
        assert_eq!(kept.status(), whole.status(), "{p:?}");
    }
    // "All": the sweeps kept, and the status line says how many of the stream's.
    kept.set_persistence(Persistence::All);
    whole.set_persistence(Persistence::All);
    assert_eq!(kept.rows(), rows_from(&whole, first));
    assert!(kept.status().contains(&format!(" in {LIVE_SWEEPS} of {sweeps} sweeps")), "{}", kept.status());
    // The timeline: clamped to the sweeps kept, the same sweep on show as the whole session's.
    kept.set_persistence(Persistence::Current);
    whole.set_persistence(Persistence::Current);
    kept.set_cursor(Some(1));
    assert_eq!(kept.cursor(), Some(first));
    for at in [first, first + 7, sweeps] {
        kept.set_cursor(Some(at));
        whole.set_cursor(Some(at));
        assert_eq!(kept.rows(), whole.rows(), "sweep {at}");
        assert_eq!(kept.sweep_time_ms(at), whole.sweep_time_ms(at));
        assert!(kept.sweep_time_ms(at).is_some());
    }
    // On the oldest sweep kept while more arrive: the timeline stays on a sweep kept.
    kept.set_cursor(Some(first));
    let more = stream(3 * LIVE_SWEEPS + 25);
    for (k, chunk) in more.as_bytes()[text.len()..].chunks(17).enumerate() {
        kept.push_bytes(chunk, 1e6 + k as f64 * 10.0);
    }
    assert_eq!(kept.cursor(), Some(kept.first_kept_sweep()));
    assert!(kept.first_kept_sweep() > first);
    assert_eq!(kept.rig_status(0.0).sweeps, kept.sweep_count());
    // The recording counts every byte, whatever it forgot (stored elsewhere).
    assert_eq!(kept.rig_status(0.0).bytes, more.len());
    kept.forget_recorded(100);
    let rec = kept.recording().expect("a live source records");
    assert_eq!((rec.chunks.first(), rec.byte_count()), (100, more.len()));
    kept.end_live();
    assert_eq!(kept.analysis().groups().len(), LIVE_SWEEPS);
}

#[test]
fn a_file_keeps_every_sweep_and_its_recording() {
    let text = stream(2 * LIVE_SWEEPS);
    let mut live = live(&text, Some(LIVE_SWEEPS));
    let recording = live.recording().expect("a live source records").to_text();
    let opened = Session::open("recording.txt", recording.as_bytes(), Params::default()).expect("opens");
    assert_eq!(opened.on_show().window(), None);
    assert_eq!((opened.first_kept_sweep(), opened.analysis().groups().len()), (1, live.sweep_count()));
    assert_eq!(opened.log().readings.len(), live.log().readings.len());
    // A file's recording is whole, whatever the page says it stored.
    let mut file = opened.clone();
    file.forget_recorded(10);
    assert_eq!(file.recording().map(|r| r.chunks.first()), Some(0));
    live.end_live();
    assert!(live.log().readings.first() > 0);
}

/// Flat: a day's stream holds a window's readings, not the day's.
#[test]
fn memory_for_readings_stays_a_window_however_long_the_stream() {
    let short = live(&stream(LIVE_SWEEPS + 10), Some(LIVE_SWEEPS));
    let long = live(&stream(8 * LIVE_SWEEPS), Some(LIVE_SWEEPS));
    assert!(
        long.log().heap_bytes() <= 2 * short.log().heap_bytes(),
        "{} against {}",
        long.log().heap_bytes(),
        short.log().heap_bytes()
    );
    let particles = |s: &Session| s.analysis().groups().iter().map(|g| g.particles.capacity()).sum::<usize>();
    assert_eq!(particles(&long), particles(&short));
}
