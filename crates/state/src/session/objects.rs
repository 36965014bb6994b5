//! The objects that persist across sweeps: the core's object memory
//! ([`sonarmap_core::track`]) fed, as `sonarmap track` feeds it, each finished sweep's shown
//! clusters (after the minimum weight, with the chosen estimate, in the world frame), so the
//! page's objects are the CLI's. The memory itself runs in the objects worker
//! ([`crate::tracker`], `www/objects.js`): this half makes each sweep's input and writes the
//! worker's messages ([`Session::take_object_messages`]: the web shell posts them), and keeps
//! the worker's latest answer ([`Session::receive_objects`]) for the map and the table.
//!
//! The memory follows the analysis by itself: whenever the objects are read (and after every
//! live chunk, before the window forgets old sweeps) the sweeps finished since are posted —
//! O(clusters and readings of the sweep) per new sweep. A sweep still being swept (the last,
//! while live) waits until it ends. A change of what the sweeps are (threshold, minimum weight,
//! estimate, beam width, method, poses, the source) starts a new memory (a new number, `gen`:
//! answers about an older one are dropped) from the first sweep kept.
//!
//! The timeline rewinds it deterministically: the worker keeps the memory after the newest
//! sweeps (a live source's whole window) and after every [`CHECKPOINT_EVERY`]th, and a read at
//! an older sweep sends it the sweeps from the checkpoint before it on (at most that many),
//! so a rewound live rig shows the ids it showed then, and the window's sliding changes nothing.
//! The answer comes a moment later (the worker's next turn): until it does, the objects shown
//! are the last answer of the same memory (the sweep they are after says which).

use std::cell::RefCell;

use sonarmap_core::analysis::{Analysis, Scope, SweepLabel};
use sonarmap_core::cluster::Params;
use sonarmap_core::geometry::Point;
use sonarmap_core::mot::{push_frame, seen_in_sweep, TruthAt};
use sonarmap_core::pose::PoseSpan;
use sonarmap_core::track::wire::{push_sweep, read_objects, read_text, ObjectView, Reader, WireError};
use sonarmap_core::track::{unsorted_input, vantage_of, Clock, TrackParams};
use sonarmap_core::truth::{Shape, TrueObject};

use super::Session;
use crate::tracker::{AT, CHECKPOINT_EVERY, FEED, OBJECTS, REPORT, START};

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

/// What the worker was sent, and its latest answer.
#[derive(Clone, Debug, Default)]
struct Cache {
    key: Option<Key>,
    /// The memory's number (`gen` in the worker's messages); 0: none started yet.
    gen: u32,
    /// The message that starts this memory in the worker, until it is posted: it goes with
    /// the first sweeps (a page with nothing to track never starts the worker).
    start: Option<Vec<f64>>,
    /// The next sweep to post (0-based, the whole stream's).
    next: usize,
    /// The last sweep posted.
    fed: Option<Fed>,
    /// Finished sweeps were left to post at the last sync.
    behind: bool,
    /// The sweep the objects were last asked after (this memory's).
    asked: Option<usize>,
    /// The worker's latest answer about this memory: the sweep, and the objects after it.
    shown: Option<(usize, Vec<ObjectView>)>,
    /// With a simulated scene, the tracking's measures against its truth in that answer: the
    /// panel's line, then each true object's cell by its index (`mot::Mot::summary`, `cell`).
    measures: Vec<String>,
    /// Answers taken so far (of any memory): what is shown changes with it.
    answers: u32,
    /// The messages for the worker, oldest first.
    outbox: Vec<Vec<f64>>,
    /// Exports asked for so far (each one's number).
    reports: u32,
}

/// The session's half of the object memory (see the module docs).
#[derive(Clone, Debug, Default)]
pub(super) struct Objects(RefCell<Cache>);

impl Objects {
    /// Forgets the memory (the source was replaced), keeping the numbering: an answer about
    /// the old source's memory is dropped.
    pub(super) fn reset(&mut self) {
        let c = self.0.get_mut();
        *c = Cache { gen: c.gen, reports: c.reports, answers: c.answers + 1, ..Cache::default() };
    }
}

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

/// The first sweep kept (its stream index) of `groups`.
fn first_of(groups: &[sonarmap_core::analysis::Group]) -> usize {
    groups.first().and_then(index_of).unwrap_or(0)
}

/// Appends the inputs of the sweeps of `groups` from `from` to `to` (stream indices, both
/// included) to `msg`, after their count.
fn push_range(
    msg: &mut Vec<f64>,
    analysis: &Analysis,
    groups: &[sonarmap_core::analysis::Group],
    from: usize,
    to: usize,
    clock: Clock,
) {
    let at = msg.len();
    msg.push(0.0);
    let mut n = 0;
    let mut k = from.saturating_sub(first_of(groups));
    while let Some(g) = groups.get(k) {
        match index_of(g) {
            Some(i) if i >= from && i <= to => push_sweep(msg, &unsorted_input(g, i, vantage_of(analysis, g), clock)),
            _ => break,
        }
        n += 1;
        k += 1;
    }
    msg[at] = f64::from(n);
}

/// A simulated scene's truth for the worker's MOT: its objects, and where a sweep saw each.
type Judge<'a> = (&'a [TrueObject], &'a dyn Fn(&sonarmap_core::analysis::Group) -> Vec<TruthAt>);

impl Cache {
    /// Posts the finished sweeps not posted yet; starts a new memory when `key` or a posted
    /// sweep changed. `keep`: the newest sweeps whose memory the worker keeps for the
    /// timeline; `budget`: the most sweeps posted; `judge`: a simulated scene's truth (then
    /// each sweep goes with its frame's truth and the scene's walls, for the MOT).
    fn sync(
        &mut self,
        analysis: &Analysis,
        live: bool,
        key: Key,
        keep: usize,
        budget: usize,
        judge: Option<Judge<'_>>,
    ) {
        let groups = finished(analysis, live);
        let first = first_of(groups);
        let at = |i: usize| i.checked_sub(first).and_then(|k| groups.get(k)).filter(|g| index_of(g) == Some(i));
        let still = self.fed.map_or(true, |f| {
            // The last sweep posted is forgotten (the window slid past it) or unchanged.
            f.index < first || at(f.index).is_some_and(|g| Fed::of(g, f.index) == f)
        });
        if self.key.as_ref() != Some(&key) || !still {
            let gen = self.gen + 1;
            let start = vec![START, f64::from(gen), key.track.beam_width_deg, key.track.max_range_cm, keep as f64];
            *self = Cache {
                key: Some(key),
                gen,
                start: Some(start),
                // What was queued for the old memory is moot (not posted yet: the page posts in
                // its next frame, so a mount's first draws of the demo start no worker).
                reports: self.reports,
                answers: self.answers + 1,
                ..Cache::default()
            };
        }
        let Some(clock) = self.key.as_ref().map(|k| k.clock) else { return };
        // A read posts only to a memory that has had nothing yet (see [`READ_SWEEPS`]).
        let budget = if budget == READ_SWEEPS && self.fed.is_some() { 0 } else { budget };
        // A memory started after the window forgot its first sweeps begins at the first kept.
        self.next = self.next.max(first);
        let end = first + groups.len();
        let mut msg = vec![FEED, f64::from(self.gen), first as f64, end as f64, 0.0];
        let stop = self.next.saturating_add(budget);
        let mut n = 0u32;
        let mut frames = Vec::new();
        while let Some(g) = at(self.next).filter(|_| self.next < stop) {
            push_sweep(&mut msg, &unsorted_input(g, self.next, vantage_of(analysis, g), clock));
            if let Some((_, seen)) = judge {
                push_frame(&mut frames, &seen(g));
            }
            self.fed = Some(Fed::of(g, self.next));
            self.next += 1;
            n += 1;
        }
        if n > 0 {
            msg[4] = f64::from(n);
            if let Some((objects, _)) = judge {
                // The walls (tracks on them are not false objects), then each sweep's truth.
                let at = msg.len();
                msg.push(0.0);
                for o in objects {
                    if let Shape::Wall(a, b) = o.shape {
                        msg.extend_from_slice(&[a.x, a.y, b.x, b.y]);
                        msg[at] += 1.0;
                    }
                }
                msg.extend(frames);
            }
            self.post(msg);
        }
        self.behind = at(self.next).is_some();
    }

    /// Asks the worker for the memory after sweep `want` (after the last sweep posted if that
    /// is older), unless it was the last asked for.
    fn ask(&mut self, analysis: &Analysis, live: bool, want: usize) {
        let (Some(clock), Some(fed)) = (self.key.as_ref().map(|k| k.clock), self.fed) else { return };
        let last = fed.index;
        let sweep = want.min(last);
        if self.asked == Some(sweep) {
            return;
        }
        self.asked = Some(sweep);
        let groups = finished(analysis, live);
        let first = first_of(groups);
        let mut msg = vec![AT, f64::from(self.gen), first as f64, sweep as f64];
        if sweep < last {
            // From the last checkpoint kept for good before it (or the first sweep kept) on.
            let from = ((sweep + 1) / CHECKPOINT_EVERY * CHECKPOINT_EVERY).max(first);
            push_range(&mut msg, analysis, groups, from, sweep, clock);
        } else {
            msg.push(0.0);
        }
        self.post(msg);
    }

    /// Queues `msg` for the worker, after the message that starts the memory if that is not
    /// posted yet.
    fn post(&mut self, msg: Vec<f64>) {
        self.outbox.extend(self.start.take());
        self.outbox.push(msg);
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

    /// Posts the sweeps finished since the last post (at most `budget`), with a simulated
    /// scene's truth where each sweep saw it (`mot::seen_in_sweep`).
    fn sync_objects_by(&self, budget: usize) {
        let keep = self.source.window().unwrap_or(0) + 1;
        let key = self.objects_key();
        let (truth, log) = (self.source.truth(), self.source.log());
        let (clock, reach) = (key.clock, key.track.max_range_cm);
        let seen =
            |g: &sonarmap_core::analysis::Group| seen_in_sweep(truth, g, &|i| log.readings.angle_deg(i), clock, reach);
        let judge = (!truth.is_empty()).then_some((truth, &seen as &dyn Fn(&_) -> _));
        self.objects.0.borrow_mut().sync(&self.analysis, self.is_live(), key, keep, budget, judge);
    }

    /// Posts every sweep finished since the last post (a live chunk's).
    pub(super) fn sync_objects(&self) {
        self.sync_objects_by(usize::MAX);
    }

    /// True while the worker has not been sent every finished sweep yet (after a change on a
    /// long file): see [`Self::catch_up_objects`].
    pub fn objects_behind(&self) -> bool {
        self.objects.0.borrow().behind
    }

    /// Posts up to [`CATCH_UP_SWEEPS`] of the finished sweeps not posted yet; returns whether
    /// some are still left.
    pub fn catch_up_objects(&self) -> bool {
        self.sync_objects_by(CATCH_UP_SWEEPS);
        self.objects_behind()
    }

    /// The objects on show, and the sweep (0-based) after which they are: the worker's latest
    /// answer about the memory of what is shown, asked after the timeline's sweep, or after the
    /// newest finished sweep when the timeline follows the newest (a live sweep still being
    /// swept is not in them yet). Empty while sweeps are accumulated (they are no longer one
    /// sweep at a time) and until the worker's first answer. A memory that has had nothing yet
    /// is posted [`READ_SWEEPS`] sweeps first: after a change on a long file the objects are
    /// those of an earlier sweep (the number says which) until [`Self::catch_up_objects`] has
    /// posted the rest.
    pub fn objects(&self) -> (usize, Vec<ObjectView>) {
        self.with_objects(|sweep, objects| (sweep, objects.to_vec()))
    }

    /// [`Self::objects`] lent to `f` (the page's draws: no copy).
    pub fn with_objects<R>(&self, f: impl FnOnce(usize, &[ObjectView]) -> R) -> R {
        self.sync_objects_by(READ_SWEEPS);
        let want = self.focus.cursor.unwrap_or(usize::MAX);
        let mut cache = self.objects.0.borrow_mut();
        cache.ask(&self.analysis, self.is_live(), want);
        match &cache.shown {
            Some((sweep, objects)) => f(*sweep, objects),
            None => f(0, &[]),
        }
    }

    /// True when messages for the objects worker wait ([`Self::take_object_messages`]).
    pub fn has_object_messages(&self) -> bool {
        !self.objects.0.borrow().outbox.is_empty()
    }

    /// The messages for the objects worker since the last call, oldest first (the web shell
    /// posts each as a `Float64Array`).
    pub fn take_object_messages(&self) -> Vec<Vec<f64>> {
        std::mem::take(&mut self.objects.0.borrow_mut().outbox)
    }

    /// Takes the worker's answer `message` ([`crate::tracker::OBJECTS`]); returns whether it
    /// was about the memory on show (then the page draws again); an answer about an older
    /// memory is dropped.
    pub fn receive_objects(&self, message: &[f64]) -> Result<bool, WireError> {
        let mut r = Reader::new(message);
        if r.f64()? != OBJECTS {
            return Err(WireError);
        }
        let mut cache = self.objects.0.borrow_mut();
        if r.f64()? != f64::from(cache.gen) {
            return Ok(false);
        }
        let sweep = r.usize()?;
        let objects = read_objects(&mut r)?;
        let mut measures = Vec::new();
        if !r.done() {
            for _ in 0..r.count(1)? {
                measures.push(read_text(&mut r)?);
            }
        }
        cache.shown = Some((sweep, objects));
        cache.measures = measures;
        cache.answers += 1;
        Ok(true)
    }

    /// The tracking's measures against a simulated scene's truth, as of the worker's latest
    /// answer (the CLEAR MOT: `mot::Mot`): the ground-truth panel's line, then true object
    /// `k`'s cell (the tracks that followed it and their position error) at `1 + k`, where `k`
    /// is its index among the scene's objects. Empty without a scene or before an answer.
    pub fn tracking_measures(&self) -> Vec<String> {
        self.objects.0.borrow().measures.clone()
    }

    /// Changes whenever the objects shown may have (a new memory, an answer): the page writes
    /// the Objects table again only then.
    pub fn objects_version(&self) -> u32 {
        self.objects.0.borrow().answers
    }

    /// Asks the worker for the objects' export (`json`: `sonarmap track --json`'s document, else
    /// its CSV: one row per object per sweep), replayed over every finished sweep kept from the
    /// memory before the first one (as the page had it); returns the request's number, which
    /// the worker's answer carries with the text.
    pub fn request_objects_report(&self, json: bool) -> u32 {
        self.sync_objects();
        let (_, clock) = self.track_setup();
        let mut cache = self.objects.0.borrow_mut();
        cache.reports += 1;
        let groups = finished(&self.analysis, self.is_live());
        let first = first_of(groups);
        let mut msg = vec![
            REPORT,
            f64::from(cache.gen),
            f64::from(cache.reports),
            f64::from(u8::from(json)),
            first as f64,
            self.analysis.sweep_count() as f64,
            clock.reading_s,
        ];
        push_range(&mut msg, &self.analysis, groups, first, usize::MAX, clock);
        let name = self.source.name().as_bytes();
        msg.push(name.len() as f64);
        for &b in name {
            msg.push(f64::from(b));
        }
        cache.post(msg);
        cache.reports
    }
}
