//! A live source's window: the log and the analysis keep only the last sweeps
//! ([`Analysis::keep_last`], [`Log::forget_before`]), the recording only the chunks not stored
//! elsewhere ([`Chunks::forget_before`]). What is kept must be exactly what a source that keeps
//! everything holds for those sweeps (readings, particles, clusters, sweep labels and ids), and
//! a stored recording followed by the tail in memory must be the whole recording's text.

use sonarmap_core::analysis::{Analysis, Group, Scope};
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::{Decoder, DecoderConfig};
use sonarmap_core::log::Log;
use sonarmap_core::recording::Recording;

/// A rig's stream: `sweeps` sweeps of 0..=180 and back stepping `step` degrees, a mark after
/// some, a pose now and then, a bad line now and then; ranges from a little generator seeded
/// with `seed` (no echo, objects, strays).
fn stream(sweeps: usize, step: usize, seed: u64) -> String {
    let mut s = seed | 1;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    let mut text = String::from("#sonarmap-rig,1.0,step=1\n");
    for sweep in 0..sweeps {
        let angles: Vec<usize> =
            if sweep % 2 == 0 { (0..=180).step_by(step).collect() } else { (0..=180).rev().step_by(step).collect() };
        if rnd() % 7 == 0 {
            text.push_str(&format!("#pose,{},{},{}\n", rnd() % 50, rnd() % 50, rnd() % 90));
        }
        for a in angles {
            match rnd() % 10 {
                0 => text.push_str(&format!("{a},-\n")),
                1 => text.push_str("garbage\n"),
                2 => text.push_str(&format!("{a},{}.{}\n", 20 + rnd() % 300, rnd() % 10)),
                _ => text.push_str(&format!("{a},{}\n", 50 + (a / 30) * 20 + (rnd() % 3) as usize)),
            }
        }
        if rnd() % 3 != 0 {
            text.push_str(&format!("#sweep,{}\n", sweep + 1));
        }
    }
    text
}

/// Feeds `text` in chunks of 1..=`max_chunk` bytes (seeded) to a live log and its analysis,
/// keeping the last `window` sweeps after every chunk when there is a window.
fn live(text: &str, max_chunk: usize, window: Option<usize>) -> (Log, Analysis) {
    let config = DecoderConfig { live: true, ..Default::default() };
    let mut decoder = Decoder::new(config);
    let mut log = Log::default();
    let mut analysis = Analysis::new(&log, Scope::PerSweep, Params::default()).expect("an empty log suits");
    let mut at = 0;
    let mut k = 7u64;
    while at < text.len() {
        k = k.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        let n = 1 + (k >> 33) as usize % max_chunk;
        let end = (at + n).min(text.len());
        log.push(&mut decoder, &text.as_bytes()[at..end], Some(at as f64));
        analysis.refresh(&log);
        if let Some((reading, sweep)) = window.and_then(|w| analysis.keep_last(w)) {
            log.forget_before(reading, sweep);
        }
        at = end;
    }
    log.finish(&mut decoder);
    analysis.refresh(&log);
    if let Some((reading, sweep)) = window.and_then(|w| analysis.keep_last(w)) {
        log.forget_before(reading, sweep);
    }
    (log, analysis)
}

/// Everything a group is, compared field by field.
fn same_group(a: &Group, b: &Group) -> Result<(), String> {
    let what = format!("sweep {}", a.sweep);
    let checks = [
        (a.sweep == b.sweep, "label"),
        (a.readings == b.readings, "readings"),
        (a.particles == b.particles, "particles"),
        (a.no_echo_bearings == b.no_echo_bearings, "no-echo bearings"),
        (a.pose == b.pose, "pose"),
        (a.first_reading == b.first_reading, "first reading"),
        (a.clusters == b.clusters, "clusters"),
    ];
    match checks.iter().find(|(ok, _)| !ok) {
        Some((_, field)) => Err(format!("{what}: the {field} differ")),
        None => Ok(()),
    }
}

/// The windowed source against the whole one: the same last sweeps, the same counts, and what
/// each kept particle was read as.
fn check_window(text: &str, max_chunk: usize, window: usize) -> Result<(), String> {
    let (whole_log, whole) = live(text, max_chunk, None);
    let (log, kept) = live(text, max_chunk, Some(window));
    let n = whole.groups().len();
    let expect = &whole.groups()[n.saturating_sub(window.max(1))..];
    if kept.groups().len() != expect.len() {
        return Err(format!("{} sweeps kept, {} expected", kept.groups().len(), expect.len()));
    }
    for (a, b) in kept.groups().iter().zip(expect) {
        same_group(a, b)?;
    }
    if (kept.sweep_count(), kept.counts().sweeps) != (whole.sweep_count(), whole.counts().sweeps) {
        return Err("the sweep counts differ".into());
    }
    if log.stats != whole_log.stats || log.readings.len() != whole_log.readings.len() {
        return Err("the log's counts differ".into());
    }
    for p in kept.groups().iter().flat_map(|g| &g.particles) {
        if log.source_of(p) != whole_log.source_of(p) {
            return Err(format!("reading {} reads back differently", p.reading));
        }
    }
    let first = log.readings.first();
    if !log.readings.iter().eq(whole_log.readings.range(first..whole_log.readings.len())) {
        return Err("the readings kept differ".into());
    }
    // Made again from the windowed log alone (a re-analysis, the timeline's accumulation):
    // the same sweeps.
    let again = Analysis::new(&log, Scope::PerSweep, Params::default()).map_err(|e| e.to_string())?;
    if again.groups().len() != expect.len() || again.sweep_count() != whole.sweep_count() {
        return Err("the windowed log analysed again has other sweeps".into());
    }
    for (a, b) in again.groups().iter().zip(expect) {
        same_group(a, b).map_err(|e| format!("analysed again: {e}"))?;
    }
    Ok(())
}

#[test]
fn a_windowed_live_source_keeps_exactly_the_last_sweeps() {
    // Found by the property below: a windowed log analysed again took the vantage points by
    // sweep from 0, so the arc estimates were made from the wrong sensor.
    let text = stream(14, 17, 6195585520505623690);
    check_window(&text, 1, 3).unwrap_or_else(|e| panic!("{e}"));
    let text = stream(40, 1, 16);
    for (max_chunk, window) in [(1, 3), (24, 10), (300, 1), (24, 50), (5000, 7)] {
        check_window(&text, max_chunk, window).unwrap_or_else(|e| panic!("chunks ≤ {max_chunk}, window {window}: {e}"));
    }
    let (log, kept) = live(&text, 24, Some(10));
    assert_eq!((kept.groups().len(), log.first_sweep()), (10, kept.sweep_count() - 10));
    assert_eq!(kept.first_sweep(), log.first_sweep());
}

/// Memory stays flat: a day's stream through a window of 10 sweeps holds no more readings'
/// bytes than a few windows' worth, however long it runs.
#[test]
fn a_windowed_log_holds_a_window_of_readings() {
    let (short, _) = live(&stream(30, 1, 3), 24, Some(10));
    let (long, analysis) = live(&stream(300, 1, 3), 24, Some(10));
    let window_bytes = 11 * 181 * (4 + 8);
    assert!(long.heap_bytes() <= 3 * window_bytes, "{} bytes for a window of {window_bytes}", long.heap_bytes());
    assert!(long.heap_bytes() <= 2 * short.heap_bytes().max(window_bytes));
    assert!(long.sweep_marks.len() <= 11);
    assert_eq!(analysis.groups().len(), 10);
}

/// A recording whose stored chunks are forgotten counts every byte and chunk still; its text
/// is then the chunks kept: the stored lines followed by it (its header aside) are the whole
/// recording's text.
#[test]
fn a_recording_forgets_the_chunks_stored_elsewhere() {
    let config = DecoderConfig { live: true, ..Default::default() };
    let mut whole = Recording::new(config);
    for i in 0..40 {
        if i % 13 == 5 {
            whole.push_restart(i as f64);
        }
        whole.push(i as f64 * 1.5, format!("{i},{}\n", i * 3).as_bytes());
    }
    let text = whole.to_text();
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let header = whole.header_text().lines().count();
    for cut in [0, 1, 5, 6, 17, 39, 40] {
        let mut kept = whole.clone();
        kept.chunks.forget_before(cut);
        assert_eq!((kept.chunks.first(), kept.chunks.len(), kept.byte_count()), (cut, 40, whole.byte_count()));
        assert_eq!(kept.bytes(), &whole.bytes()[whole.bytes().len() - kept.bytes().len()..]);
        // The lines of the chunks stored (with the restarts before them), then the rest.
        let stored = lines.iter().skip(header).filter(|l| l.starts_with('@')).take(cut).count();
        let at = lines.iter().enumerate().skip(header).filter(|(_, l)| l.starts_with('@')).nth(stored);
        let split = at.map_or(lines.len(), |(k, _)| k);
        let before_restarts = whole.restarts.iter().filter(|(at, _)| *at < cut).count();
        let split = split - (whole.restarts.iter().filter(|(at, _)| *at == cut).count().min(1) * usize::from(cut < 40));
        let mut joined: String = lines[..split].concat();
        let tail = kept.to_text();
        joined.push_str(&tail[kept.header_text().len()..]);
        assert_eq!(joined, text, "cut at chunk {cut} ({before_restarts} restarts before)");
    }
}

#[cfg(not(target_arch = "wasm32"))]
mod properties {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Whatever the stream, its cutting into chunks and the window: the sweeps kept are the
        /// whole source's last ones, bit for bit.
        #[test]
        fn the_window_keeps_the_whole_sources_last_sweeps(
            sweeps in 1usize..24, step in 1usize..40, seed in any::<u64>(), max_chunk in 1usize..200, window in 1usize..12,
        ) {
            let text = stream(sweeps, step, seed);
            prop_assert_eq!(check_window(&text, max_chunk, window), Ok(()));
        }
    }
}
