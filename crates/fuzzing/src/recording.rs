//! The loaders' check: recordings, session files and plain logs, as the CLI and the page open
//! them.
//!
//! Input: byte 0's low bit puts a recording's first line in front of the payload (so most inputs
//! exercise the replay path rather than plain text), bit 1 a session file's opening; byte 1 gives
//! the decoder settings' second byte and byte 2 the dialect; byte 3 how many cuts follow (0–7,
//! two bytes each); the rest is the file.

use super::decode::{config_from, cut_points, split};
use super::{ensure, Input, Violation};
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::loader::Loader;
use sonarmap_core::log::Log;
use sonarmap_core::recording::Recording;
use sonarmap_state::session::Session;
use sonarmap_state::session_file;

const T: &str = "recording";

/// Loads the input every way a file is loaded; see the module docs.
pub fn check_recording(data: &[u8]) -> Result<(), Violation> {
    let mut input = Input::new(data);
    let flags = input.byte();
    let (b, a) = (input.byte(), input.byte());
    let config = config_from(&mut Input::new(&[a, b]));
    let cuts: Vec<u16> = (0..input.byte() % 8).map(|_| input.u16()).collect();
    let mut file = Vec::new();
    if flags & 1 != 0 {
        file.extend_from_slice(b"# sonarmap recording v1\n");
    }
    if flags & 2 != 0 {
        file.extend_from_slice(b"{\"sonarmap_session\": 1, ");
    }
    file.extend_from_slice(input.rest());
    let file = &file[..];

    recording_round_trip(file)?;

    // The streaming loader (the page's worker) gives what the whole-file loader gives.
    let direct = Log::from_source(file, config);
    let loaded = load_in_slices(file, config, &cut_points(&cuts, file.len()))?;
    match (&direct, &loaded) {
        (Ok(a), Ok(b)) => same_log(a, b)?,
        (Err(a), Err(b)) => ensure!(T, a == b, "the loader fails with `{b}`, the whole file with `{a}`"),
        (a, b) => ensure!(T, false, "whole file: {:?}; in slices: {:?}", a.as_ref().err(), b.as_ref().err()),
    }

    // The page's session: opens (or refuses) without panicking, and saves to a session file
    // that reopens to the same rows. A file is never decoded as a live port (the session file
    // reader drops `live` too; a rig's session saves its recording, which keeps its own).
    let config = DecoderConfig { live: false, ..config };
    if let Ok(session) = Session::open_with("fuzz", file, Params::default(), config) {
        let rows = session.rows();
        let saved = session_file::write(&session, file, &config);
        match session_file::read(saved.as_bytes()) {
            Ok(back) => ensure!(T, back.session.rows() == rows, "a saved session reopens to other rows"),
            Err(e) => ensure!(T, false, "a saved session does not reopen: {e}"),
        }
    }
    let _ = session_file::read_parts(file);
    let _ = session_file::read(file);
    Ok(())
}

/// A recording that reads writes back to text that reads to the same recording (times to the
/// millisecond's thousandth, as written); writing is then stable.
fn recording_round_trip(file: &[u8]) -> Result<(), Violation> {
    let Ok(first) = Recording::parse(file) else { return Ok(()) };
    let second = match Recording::parse(first.to_text().as_bytes()) {
        Ok(r) => r,
        Err(e) => return Err(Violation { target: T, what: format!("a written recording does not read back: {e}") }),
    };
    ensure!(T, second.bytes() == first.bytes(), "the bytes change when written and read back");
    ensure!(T, second.config == first.config, "the decoder settings change: {:?} → {:?}", first.config, second.config);
    ensure!(T, second.meta == first.meta, "the metadata change: {:?} → {:?}", first.meta, second.meta);
    ensure!(T, second.chunks.len() == first.chunks.len(), "the chunk count changes");
    let at = |r: &Recording| r.restarts.iter().map(|&(i, _)| i).collect::<Vec<_>>();
    ensure!(T, at(&second) == at(&first), "the restarts move: {:?} → {:?}", first.restarts, second.restarts);
    let third = Recording::parse(second.to_text().as_bytes());
    ensure!(T, third.as_ref() == Ok(&second), "writing is not stable: {second:?} → {third:?}");
    Ok(())
}

/// `file` pushed through a [`Loader`] in slices cut at `points`, its batches absorbed as the
/// page does (encoded and decoded on the way).
fn load_in_slices(
    file: &[u8],
    config: DecoderConfig,
    points: &[usize],
) -> Result<Result<Log, sonarmap_core::recording::RecordingError>, Violation> {
    let mut loader = Loader::new(config);
    let mut log = Log::default();
    for slice in split(file, points) {
        if let Err(e) = loader.push(slice) {
            return Ok(Err(e));
        }
        let batch = loader.take_batch();
        match sonarmap_core::batch::Batch::decode(&batch.encode()) {
            Ok(b) => ensure!(T, b == batch, "a batch changes through its binary form"),
            Err(e) => ensure!(T, false, "a batch does not decode from its own binary form: {e:?}"),
        }
        log.absorb(batch);
    }
    if let Err(e) = loader.finish() {
        return Ok(Err(e));
    }
    log.absorb(loader.take_batch());
    Ok(Ok(log))
}

/// Two logs hold the same records and counts.
fn same_log(a: &Log, b: &Log) -> Result<(), Violation> {
    ensure!(T, a.readings == b.readings, "readings differ");
    ensure!(T, a.points == b.points, "points differ");
    ensure!(T, a.bad_lines == b.bad_lines, "bad lines differ");
    ensure!(T, a.recent_bad == b.recent_bad, "recent bad lines differ");
    ensure!(T, a.stats == b.stats, "stats differ: {:?} against {:?}", a.stats, b.stats);
    ensure!(T, a.format == b.format, "formats differ");
    ensure!(T, a.dialect == b.dialect, "dialects differ: {} against {}", a.dialect, b.dialect);
    ensure!(T, a.sweep_marks == b.sweep_marks, "sweep marks differ");
    ensure!(T, a.metas == b.metas, "metadata records differ");
    ensure!(T, a.hello == b.hello, "hellos differ");
    ensure!(T, a.poses == b.poses, "poses differ: {:?} against {:?}", a.poses, b.poses);
    ensure!(T, a.tags == b.tags, "tags differ");
    Ok(())
}
