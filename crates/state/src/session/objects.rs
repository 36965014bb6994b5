//! The objects that persist across sweeps: the core's object memory
//! ([`sonarmap_core::track`]) fed, as `sonarmap track` feeds it, each finished sweep's shown
//! clusters (after the minimum weight, with the chosen estimate, in the world frame), so the
//! page's objects are the CLI's.
//!
//! The memory follows the analysis by itself: it is brought up to date whenever it is read (and
//! after every live chunk, before the window forgets old sweeps), feeding only the sweeps it has
//! not had — O(clusters of the sweep) per new sweep. A sweep still being swept (the last, while
//! live) waits until it ends. A change of what the sweeps are (threshold, minimum weight,
//! estimate, beam width, method, poses, the source) starts it again from the first sweep kept.
//!
//! The timeline rewinds it deterministically: the memory after each sweep is kept as a
//! checkpoint for the newest sweeps (a live source's whole window) and for every
//! [`CHECKPOINT_EVERY`]th sweep before them, and the memory at the timeline's sweep is the
//! nearest checkpoint at or before it, fed on to it (at most that many sweeps), so a rewound
//! live rig shows the ids it showed then, and the window's sliding changes nothing.

use std::cell::RefCell;

use sonarmap_core::analysis::{Analysis, Scope, SweepLabel};
use sonarmap_core::cluster::Params;
use sonarmap_core::geometry::Point;
use sonarmap_core::pose::PoseSpan;
use sonarmap_core::track::report::{csv_row, ObjectRecord, TrackJson, CSV_HEADER};
use sonarmap_core::track::{sweep_input, vantage_of, Clock, ObjectMemory, TrackParams, TrackedObject};

use super::Session;

/// A checkpoint is kept every this many sweeps beyond the newest ones.
pub const CHECKPOINT_EVERY: usize = 32;

/// The most sweeps a read of the objects ([`Session::objects`]) feeds a memory that has had none
/// yet (a later read feeds nothing): a short file's objects are whole at its first draw, and a
/// dragged slider on a long one (550 sweeps: 10–30 ms natively to feed them all) keeps its
/// frames.
pub const READ_SWEEPS: usize = 8;

/// The most sweeps [`Session::catch_up_objects`] feeds at once: the page calls it in frames that
/// draw nothing until [`Session::objects_behind`] is false, then draws (a 100 MB file's tens of
/// thousands of sweeps over some seconds, without a frozen page). A live stream's new sweeps
/// are always fed whole.
pub const CATCH_UP_SWEEPS: usize = 128;

/// What the memory was fed from: a change of any of it starts the memory again.
#[derive(Clone, Debug, PartialEq)]
struct Key {
    params: Params,
    scope: Scope,
    spans: Vec<PoseSpan>,
    track: TrackParams,
    clock: Clock,
}

/// A fed sweep, to notice the analysis re-made under the memory with the same key.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Fed {
    index: usize,
    first_reading: usize,
    particles: usize,
    clusters: usize,
    origin: Point,
}

/// The memory and what it was fed.
#[derive(Clone, Debug, Default)]
struct Cache {
    key: Option<Key>,
    /// After every sweep before `next`.
    memory: Option<ObjectMemory>,
    /// The next sweep to feed (0-based, the whole stream's).
    next: usize,
    /// The last sweep fed.
    fed: Option<Fed>,
    /// The memory after sweep k, for the timeline, by k (a vector: a map costs the page more).
    checkpoints: Vec<(usize, ObjectMemory)>,
    /// The memory at the timeline's sweep, as last asked for.
    at: Option<(usize, ObjectMemory)>,
    /// Finished sweeps were left to feed at the last sync.
    behind: bool,
}

/// The session's object memory (filled when read: see the module docs).
#[derive(Clone, Debug, Default)]
pub(super) struct Objects(RefCell<Cache>);

/// The groups of `analysis` that are whole sweeps (0-based stream index, group), the one still
/// being swept left out when `live`.
fn finished(analysis: &Analysis, live: bool) -> &[sonarmap_core::analysis::Group] {
    let groups = analysis.groups();
    let n = if live { groups.len().saturating_sub(1) } else { groups.len() };
    &groups[..n]
}

/// The stream index of a group that is a sweep.
fn index_of(g: &sonarmap_core::analysis::Group) -> Option<usize> {
    match g.sweep {
        SweepLabel::Index(i) => Some(i),
        SweepLabel::All | SweepLabel::Range(..) => None,
    }
}

impl Fed {
    fn of(g: &sonarmap_core::analysis::Group, index: usize) -> Fed {
        Fed {
            index,
            first_reading: g.first_reading,
            particles: g.particles.len(),
            clusters: g.clusters.len(),
            origin: Point::new(g.pose.x, g.pose.y),
        }
    }
}

impl Cache {
    /// Feeds the finished sweeps not fed yet; starts again when `key` or a fed sweep changed.
    /// `keep`: the newest sweeps whose memory is kept for the timeline; `budget`: the most
    /// sweeps fed.
    fn sync(&mut self, analysis: &Analysis, live: bool, key: Key, keep: usize, budget: usize) {
        let groups = finished(analysis, live);
        let first = groups.first().and_then(index_of).unwrap_or(0);
        let at = |i: usize| i.checked_sub(first).and_then(|k| groups.get(k)).filter(|g| index_of(g) == Some(i));
        let still = self.fed.map_or(true, |f| {
            // The last sweep fed is forgotten (the window slid past it) or unchanged.
            f.index < first || at(f.index).is_some_and(|g| Fed::of(g, f.index) == f)
        });
        if self.key.as_ref() != Some(&key) || !still {
            *self = Cache { memory: Some(ObjectMemory::new(key.track)), key: Some(key), ..Cache::default() };
        }
        let Some(key) = self.key.clone() else { return };
        // A read feeds only a memory that has had nothing yet (see [`READ_SWEEPS`]).
        let budget = if budget == READ_SWEEPS && self.fed.is_some() { 0 } else { budget };
        // A memory started after the window forgot its first sweeps begins at the first kept.
        self.next = self.next.max(first);
        // One past the newest sweep to feed: only the newest `keep` and every 32nd are copied.
        let end = first + groups.len();
        let every = |k: usize| k % CHECKPOINT_EVERY == CHECKPOINT_EVERY - 1;
        let stop = self.next.saturating_add(budget);
        while let Some(g) = at(self.next).filter(|_| self.next < stop) {
            let memory = self.memory.get_or_insert_with(|| ObjectMemory::new(key.track));
            memory.update(&sweep_input(g, self.next, vantage_of(analysis, g), key.clock));
            if every(self.next) || self.next + keep >= end {
                self.checkpoints.push((self.next, memory.clone()));
            }
            if let Some(old) = self.next.checked_sub(keep).filter(|&k| !every(k)) {
                if let Some(i) = self.checkpoints.iter().rposition(|c| c.0 == old) {
                    self.checkpoints.remove(i);
                }
            }
            self.fed = Some(Fed::of(g, self.next));
            self.next += 1;
        }
        self.behind = at(self.next).is_some();
        // Checkpoints the timeline can no longer reach (their next sweep is forgotten).
        self.checkpoints.retain(|c| c.0 + 1 >= first);
    }

    /// The memory after sweep `sweep` (0-based), or after the last sweep fed if that is older.
    fn memory_at(&mut self, analysis: &Analysis, live: bool, sweep: usize) -> (usize, Vec<TrackedObject>) {
        let Some(key) = self.key.clone() else { return (0, Vec::new()) };
        let Some(last) = self.next.checked_sub(1) else { return (0, Vec::new()) };
        if sweep >= last {
            return (last, self.memory.as_ref().map(|m| m.objects().to_vec()).unwrap_or_default());
        }
        if let Some((s, m)) = &self.at {
            if *s == sweep {
                return (sweep, m.objects().to_vec());
            }
        }
        let groups = finished(analysis, live);
        let first = groups.first().and_then(index_of).unwrap_or(0);
        let start = self.checkpoints.iter().rev().find(|c| c.0 <= sweep);
        let (mut k, mut memory) = match start {
            Some((k, m)) if k + 1 >= first => (k + 1, m.clone()),
            _ => (first, ObjectMemory::new(key.track)),
        };
        while k <= sweep {
            let Some(g) = groups.get(k - first).filter(|g| index_of(g) == Some(k)) else { break };
            memory.update(&sweep_input(g, k, vantage_of(analysis, g), key.clock));
            k += 1;
        }
        let objects = memory.objects().to_vec();
        self.at = Some((sweep, memory));
        (sweep, objects)
    }

    /// The memory before the first sweep kept (a live source's window forgot the older ones):
    /// the checkpoint after the sweep before it, else an empty memory.
    fn before(&self, first: usize, track: TrackParams) -> ObjectMemory {
        first
            .checked_sub(1)
            .and_then(|k| self.checkpoints.iter().find(|c| c.0 == k))
            .map(|c| c.1.clone())
            .unwrap_or_else(|| ObjectMemory::new(track))
    }
}

impl Session {
    /// The memory's settings and clock for the source on show, as `sonarmap track` takes them:
    /// the clustering's beam width, the decoder's reach, the settle time the firmware's hello
    /// line states (else the firmware's and the simulator's 30 ms).
    pub fn track_setup(&self) -> (TrackParams, Clock) {
        let params = TrackParams {
            beam_width_deg: self.analysis.params().beam_width_deg(),
            max_range_cm: self.prefs.decoder.no_echo.max_range_cm,
        };
        let clock = self.source.log().hello.as_deref().and_then(Clock::from_hello).unwrap_or(Clock::DEFAULT);
        (params, clock)
    }

    fn objects_key(&self) -> Key {
        let (track, clock) = self.track_setup();
        Key {
            params: self.analysis.params(),
            scope: self.analysis.scope(),
            spans: self.analysis.spans().to_vec(),
            track,
            clock,
        }
    }

    /// Feeds the memory the sweeps finished since it was last fed (at most `budget`).
    fn sync_objects_by(&self, budget: usize) {
        let keep = self.source.window().unwrap_or(0) + 1;
        self.objects.0.borrow_mut().sync(&self.analysis, self.is_live(), self.objects_key(), keep, budget);
    }

    /// Feeds the memory every sweep finished since it was last fed (a live chunk's).
    pub(super) fn sync_objects(&self) {
        self.sync_objects_by(usize::MAX);
    }

    /// True while the memory has not had every finished sweep yet (after a change on a long
    /// file): see [`Self::catch_up_objects`].
    pub fn objects_behind(&self) -> bool {
        self.objects.0.borrow().behind
    }

    /// Feeds the memory up to [`CATCH_UP_SWEEPS`] of the finished sweeps it has not had;
    /// returns whether some are still left.
    pub fn catch_up_objects(&self) -> bool {
        self.sync_objects_by(CATCH_UP_SWEEPS);
        self.objects_behind()
    }

    /// The objects on show, and the sweep (0-based) after which they are: after the timeline's
    /// sweep, or after the newest finished sweep when the timeline follows the newest (a live
    /// sweep still being swept is not in them yet). Empty while sweeps are accumulated (they
    /// are no longer one sweep at a time). A memory that has had nothing yet is fed
    /// [`READ_SWEEPS`] sweeps first: after a change on a long file the objects are those of an
    /// earlier sweep (the number says which) until [`Self::catch_up_objects`] has fed the rest.
    pub fn objects(&self) -> (usize, Vec<TrackedObject>) {
        self.sync_objects_by(READ_SWEEPS);
        let sweep = self.focus.cursor.unwrap_or(usize::MAX);
        self.objects.0.borrow_mut().memory_at(&self.analysis, self.is_live(), sweep)
    }

    /// Replays the finished sweeps kept into the memory (from the memory before the first one,
    /// as the page had it), calling `each` after each sweep; returns the memory after the last.
    fn replay_objects(&self, mut each: impl FnMut(usize, &ObjectMemory)) -> (usize, ObjectMemory) {
        self.sync_objects();
        let cache = self.objects.0.borrow();
        let (track, clock) = self.track_setup();
        let groups = finished(&self.analysis, self.is_live());
        let first = groups.first().and_then(index_of).unwrap_or(0);
        let mut memory = cache.before(first, track);
        let mut last = 0;
        for g in groups {
            let Some(k) = index_of(g) else { continue };
            memory.update(&sweep_input(g, k, vantage_of(&self.analysis, g), clock));
            each(k, &memory);
            last = k;
        }
        (last, memory)
    }

    /// The objects after every finished sweep kept, as `sonarmap track` prints them (its CSV:
    /// one row per object per sweep).
    pub fn objects_csv(&self) -> String {
        let mut csv = format!("{CSV_HEADER}\n");
        self.replay_objects(|k, m| {
            for o in m.objects() {
                csv_row(&mut csv, k, o);
            }
        });
        csv
    }

    /// The same as `sonarmap track --json`: the rows, and the final objects with their trails.
    pub fn objects_json(&self) -> TrackJson<'_> {
        let (track, clock) = self.track_setup();
        let mut doc = TrackJson::new(self.source.name(), track, clock, self.analysis.sweep_count());
        let (last, memory) =
            self.replay_objects(|k, m| doc.rows.extend(m.objects().iter().map(|o| ObjectRecord::of(k, o, false))));
        doc.objects = memory.objects().iter().map(|o| ObjectRecord::of(last, o, true)).collect();
        doc
    }
}
