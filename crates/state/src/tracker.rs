//! The objects worker's half of the page's object memory (issue 18): the core's
//! [`ObjectMemory`], its checkpoints for the timeline and its exports, driven by the page's
//! messages (`session/objects.rs` writes them; `www/objects.js` runs this in a Web Worker, the
//! web crate's `Objects` binding, built into the worker's module only).
//!
//! Why a worker: the memory's update and its exports are most of the tracking's code, and the
//! page at load stays within its weight budget only without them; off the page's thread, a long
//! file's catch-up does not take its frames either. The page keeps what makes each sweep's input
//! (the shown clusters and the readings: small) and what shows the objects.
//!
//! The messages are flat lists of numbers ([`sonarmap_core::track::wire`]), in the order the
//! page posts them (a worker takes its messages in order):
//!
//! | kind | page → worker | what the worker does |
//! |---|---|---|
//! | [`START`] | `gen, beam width, reach, keep` | a new, empty memory, numbered `gen` |
//! | [`FEED`] | `gen, first, end, sweeps[, walls, truths]` | feeds the sweeps (the next ones, in order); with a simulated scene's truth, measures the tracking against it |
//! | [`AT`] | `gen, first, sweep, sweeps` | answers the memory after `sweep` ([`OBJECTS`]) |
//! | [`REPORT`] | `gen, id, json, first, count, reading_s, sweeps, name` | the export's text |
//!
//! `first` is the first sweep the page keeps (a live window forgets older ones), `end` one past
//! its newest finished sweep, `keep` how many of the newest sweeps keep a checkpoint (a live
//! window's). The memory after each of the newest `keep` sweeps and after every
//! [`CHECKPOINT_EVERY`]th is kept, so a rewind feeds at most that many sweeps: the page sends
//! them with [`AT`], from the last such checkpoint (or the first sweep kept) on, unless the
//! sweep is one of the newest. A message of an older `gen` than the memory's is ignored.
//!
//! With a simulated scene the page sends each fed sweep's truth (where each true object was
//! when the sweep saw it: `mot::seen_in_sweep`) and the scene's walls after the sweeps; the
//! worker then measures the memory's objects shown after each sweep (tracked, unseen or
//! missing: not tentative, not gone) against it ([`Mot`], the CLEAR MOT measures, as the
//! tracking tests do), and its [`OBJECTS`] answers carry the ground-truth panel's texts.

use sonarmap_core::geometry::Point;
use sonarmap_core::mot::{on_wall, read_frame, reported, Mot, TruthAt};
use sonarmap_core::track::report::{csv_row, ObjectRecord, TrackJson, CSV_HEADER};
use sonarmap_core::track::wire::{push_objects, push_text, read_sweep, Reader, WireError};
use sonarmap_core::track::{Clock, ObjectMemory, SweepInput, TrackParams};
use sonarmap_core::truth::{Shape, TrueObject};

/// A new memory: `gen, beam_width_deg, max_range_cm, keep`.
pub const START: f64 = 1.0;
/// The next sweeps: `gen, first, end, count, sweeps…`.
pub const FEED: f64 = 2.0;
/// The memory after a sweep: `gen, first, sweep, count, sweeps…` (answered with [`OBJECTS`]).
pub const AT: f64 = 3.0;
/// An export: `gen, id, json (0 or 1), first, sweep count, reading_s, count, sweeps…, the
/// source's name (its length, then its UTF-16 units)`.
pub const REPORT: f64 = 4.0;
/// The answer to [`AT`]: `gen, sweep, objects…` (`wire::push_objects`), then with a simulated
/// scene's truth the tracking's measures: their count, then the texts (`wire::push_text`): the
/// panel's line, then each true object's cell by its index in the scene.
pub const OBJECTS: f64 = 5.0;

/// A checkpoint is kept every this many sweeps beyond the newest ones.
pub const CHECKPOINT_EVERY: usize = 32;

/// True for the sweeps whose memory is kept for good.
pub fn every(k: usize) -> bool {
    k % CHECKPOINT_EVERY == CHECKPOINT_EVERY - 1
}

/// What the worker answers.
#[derive(Clone, Debug, PartialEq)]
pub enum Reply {
    /// The objects after a sweep ([`OBJECTS`]), for the page.
    Objects(Vec<f64>),
    /// An export's text, for the request numbered `id`.
    Report {
        /// The request's number.
        id: u32,
        /// The CSV or JSON text (`sonarmap track`'s bytes).
        text: String,
    },
}

/// The worker's memory and its checkpoints.
#[derive(Clone, Debug)]
pub struct Tracker {
    gen: f64,
    track: TrackParams,
    keep: usize,
    memory: ObjectMemory,
    /// The last sweep fed (0-based), if any.
    last: Option<usize>,
    /// The memory after sweep k, for the timeline, by k.
    checkpoints: Vec<(usize, ObjectMemory)>,
    /// The memory at the timeline's sweep, as last asked for.
    at: Option<(usize, ObjectMemory)>,
    /// The tracking measured against a simulated scene's truth, and over how many sweeps.
    mot: Mot,
    frames: usize,
}

impl Default for Tracker {
    fn default() -> Self {
        let track = TrackParams::default();
        Tracker {
            gen: -1.0,
            track,
            keep: 1,
            memory: ObjectMemory::new(track),
            last: None,
            checkpoints: Vec::new(),
            at: None,
            mot: Mot::new(),
            frames: 0,
        }
    }
}

/// `n` sweeps from `r`, their rays sorted as the memory wants them.
fn sweeps(r: &mut Reader<'_>) -> Result<Vec<SweepInput>, WireError> {
    let n = r.count(7)?;
    (0..n)
        .map(|_| {
            let mut s = read_sweep(r)?;
            s.sort_rays();
            Ok(s)
        })
        .collect()
}

/// A scene's walls (`count, ax, ay, bx, by` each) and `n` sweeps' truths (`mot::push_frame`).
fn truths(r: &mut Reader<'_>, n: usize) -> Result<(Vec<TrueObject>, Vec<Vec<TruthAt>>), WireError> {
    let walls = (0..r.count(4)?)
        .map(|_| {
            let a = Point::new(r.f64()?, r.f64()?);
            let b = Point::new(r.f64()?, r.f64()?);
            Ok(TrueObject { label: String::new(), shape: Shape::Wall(a, b), walk: None })
        })
        .collect::<Result<_, _>>()?;
    let frames = (0..n).map(|_| read_frame(r)).collect::<Result<_, _>>()?;
    Ok((walls, frames))
}

impl Tracker {
    /// A worker with no memory yet.
    pub fn new() -> Self {
        Tracker::default()
    }

    /// Takes one message; returns the answer, if it asks for one.
    pub fn handle(&mut self, message: &[f64]) -> Result<Option<Reply>, WireError> {
        let mut r = Reader::new(message);
        let kind = r.f64()?;
        let gen = r.f64()?;
        if ![START, FEED, AT, REPORT].contains(&kind) {
            return Err(WireError);
        }
        if kind == START {
            let track = TrackParams { beam_width_deg: r.f64()?, max_range_cm: r.f64()? };
            let keep = r.usize()?;
            *self = Tracker { gen, track, keep, memory: ObjectMemory::new(track), ..Tracker::default() };
            return Ok(None);
        }
        if gen != self.gen {
            return Ok(None);
        }
        if kind == FEED {
            let (first, end) = (r.usize()?, r.usize()?);
            let inputs = sweeps(&mut r)?;
            let (walls, truths) = if r.done() { (Vec::new(), Vec::new()) } else { truths(&mut r, inputs.len())? };
            for (k, s) in inputs.iter().enumerate() {
                self.feed(s, end);
                if let Some(frame) = truths.get(k) {
                    self.judge(frame, &walls);
                }
            }
            self.checkpoints.retain(|c| c.0 + 1 >= first);
            Ok(None)
        } else if kind == AT {
            let (first, sweep) = (r.usize()?, r.usize()?);
            self.checkpoints.retain(|c| c.0 + 1 >= first);
            let inputs = sweeps(&mut r)?;
            let (sweep, objects) = self.memory_at(first, sweep, &inputs)?;
            let mut out = vec![OBJECTS, gen, sweep as f64];
            push_objects(&mut out, objects);
            self.push_measures(&mut out);
            Ok(Some(Reply::Objects(out)))
        } else if kind == REPORT {
            let id = r.u32()?;
            let json = r.f64()? != 0.0;
            let (first, count, reading_s) = (r.usize()?, r.usize()?, r.f64()?);
            let inputs = sweeps(&mut r)?;
            let n = r.count(1)?;
            let bytes: Vec<u8> = (0..n).map(|_| r.f64().map(|u| u as u8)).collect::<Result<_, _>>()?;
            let name = String::from_utf8_lossy(&bytes);
            let text = self.report(first, &inputs, json, &name, count, Clock { reading_s });
            Ok(Some(Reply::Report { id, text }))
        } else {
            Ok(None)
        }
    }

    /// Measures the memory's shown objects after a sweep against the sweep's `truths`.
    fn judge(&mut self, truths: &[TruthAt], walls: &[TrueObject]) {
        let shown = reported(self.memory.objects());
        self.mot.frame(truths, &shown, &|p| on_wall(walls, p));
        self.frames += 1;
    }

    /// Appends the measures' texts to an answer, if the sweeps came with a truth.
    fn push_measures(&self, out: &mut Vec<f64>) {
        if self.frames == 0 {
            return;
        }
        let ids = self.mot.records.iter().map(|(g, _)| *g as usize + 1).max().unwrap_or(0);
        out.push((1 + ids) as f64);
        push_text(out, &self.mot.summary(self.frames));
        for id in 0..ids {
            push_text(out, &self.mot.cell(id as u32));
        }
    }

    /// Feeds sweep `s`; `end`: one past the page's newest finished sweep (the newest `keep`
    /// keep their memory).
    fn feed(&mut self, s: &SweepInput, end: usize) {
        let k = s.index;
        self.memory.update(s);
        if every(k) || k + self.keep >= end {
            self.checkpoints.push((k, self.memory.clone()));
        }
        if let Some(old) = k.checked_sub(self.keep).filter(|&o| !every(o)) {
            if let Some(i) = self.checkpoints.iter().rposition(|c| c.0 == old) {
                self.checkpoints.remove(i);
            }
        }
        self.last = Some(k);
        self.at = None;
    }

    /// The memory after sweep `sweep` (or after the last sweep fed, if that is older): from the
    /// nearest checkpoint at or before it, fed on with `inputs`.
    fn memory_at(
        &mut self,
        first: usize,
        sweep: usize,
        inputs: &[SweepInput],
    ) -> Result<(usize, &[sonarmap_core::track::TrackedObject]), WireError> {
        let Some(last) = self.last else { return Ok((0, &[])) };
        if sweep >= last {
            return Ok((last, self.memory.objects()));
        }
        if !matches!(&self.at, Some(a) if a.0 == sweep) {
            let start = self.checkpoints.iter().rev().find(|c| c.0 <= sweep);
            let (mut k, mut memory) = match start {
                Some((k, m)) if k + 1 >= first => (k + 1, m.clone()),
                _ => (first, ObjectMemory::new(self.track)),
            };
            let from = k;
            for s in inputs.iter().filter(|s| s.index >= from && s.index <= sweep) {
                if s.index != k {
                    return Err(WireError);
                }
                memory.update(s);
                k += 1;
            }
            if k != sweep + 1 {
                return Err(WireError);
            }
            self.at = Some((sweep, memory));
        }
        Ok((sweep, self.at.as_ref().map_or(&[], |a| a.1.objects())))
    }

    /// The export of the sweeps `inputs` (every finished sweep the page keeps, from `first`),
    /// replayed from the memory before `first`: `sonarmap track`'s CSV, or with `json` its
    /// `--json` document.
    fn report(
        &self,
        first: usize,
        inputs: &[SweepInput],
        json: bool,
        name: &str,
        count: usize,
        clock: Clock,
    ) -> String {
        let mut memory = first
            .checked_sub(1)
            .and_then(|k| self.checkpoints.iter().find(|c| c.0 == k))
            .map(|c| c.1.clone())
            .unwrap_or_else(|| ObjectMemory::new(self.track));
        let mut csv = format!("{CSV_HEADER}\n");
        let mut doc = TrackJson::new(name, self.track, clock, count);
        let mut last = 0;
        for s in inputs {
            memory.update(s);
            last = s.index;
            for o in memory.objects() {
                if json {
                    doc.rows.push(ObjectRecord::of(s.index, o, false));
                } else {
                    csv_row(&mut csv, s.index, o);
                }
            }
        }
        if !json {
            return csv;
        }
        doc.objects = memory.objects().iter().map(|o| ObjectRecord::of(last, o, true)).collect();
        // Plain structs: writing them cannot fail.
        sonarmap_core::pretty::to_string_pretty(&doc).unwrap_or_default() + "\n"
    }
}
