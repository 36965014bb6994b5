//! Tracking against the truth: the CLEAR MOT measures (the MOT Challenge's) of a tracker's
//! objects, sweep by sweep, against a simulated scene's true objects.
//!
//! Each sweep is a frame. A true object and a track correspond when the track is within
//! [`MATCH_CM`] of the object's outline. A correspondence of the frame before is kept while it
//! holds (so a track is not re-counted each frame); the rest are paired by the optimal
//! assignment on the distances ([`crate::track::assign`]). Then:
//!
//! - a **miss** is a true object with no track, a **false object** a track with no true object
//!   (tracks on walls are not counted either way: walls are not objects to find);
//! - an **identity switch** is a true object matched to a different track than the one it was
//!   last matched to;
//! - **MOTA** = 1 − (misses + false objects + switches) / (true objects summed over frames);
//! - each true object's **position error** is the mean distance of its track from its outline
//!   over the frames it was matched.
//!
//! The truth is given per frame (where each object was when the sweep saw it), so moving
//! objects are judged where they were.

use crate::analysis::Group;
use crate::geometry::{rem_360, Point};
use crate::numfmt::floatfmt::fixed;
use crate::track::assign::assign;
#[cfg(test)]
use crate::track::wire::{push_text, read_text};
use crate::track::wire::{Reader, WireError};
use crate::track::{Clock, ObjectState, TrackedObject};
use crate::truth::TrueObject;

/// A track within this many cm of a true object's outline corresponds to it.
pub const MATCH_CM: f64 = 30.0;

/// A track within this many cm of a wall is not a false object (walls are not objects to find,
/// but the memory remembers a wall's face it hears as it would anything).
pub const WALL_CM: f64 = 20.0;

/// The angle between two bearings, degrees (0–180).
fn apart(a: f64, b: f64) -> f64 {
    let d = rem_360(a - b);
    let d = if d < 0.0 { d + 360.0 } else { d };
    d.min(360.0 - d)
}

/// Each true object (walls aside) where sweep `group` saw it, as a frame's truth: the sweep's
/// reading whose bearing (`angle_deg` of a reading's index, the rig's frame; `clock` its time)
/// came nearest the object's bearing then, from the sweep's pose, and where the object was at
/// that reading's time. An object beyond `reach_cm` or behind the rig then is not in the frame.
/// Its `id` is its index in `objects`. The page (the objects worker's MOT) and the tracking
/// tests judge the tracker with it.
pub fn seen_in_sweep(
    objects: &[TrueObject],
    group: &Group,
    angle_deg: &dyn Fn(usize) -> f64,
    clock: Clock,
    reach_cm: f64,
) -> Vec<TruthAt> {
    let pose = group.pose;
    let origin = Point::new(pose.x, pose.y);
    let mut out = Vec::new();
    for (i, o) in objects.iter().enumerate() {
        if o.is_wall() {
            continue;
        }
        let rel = |r: usize| {
            let c = o.centre_at(clock.at(r));
            (c, Point::new(c.x - origin.x, c.y - origin.y))
        };
        let mut best: Option<(f64, usize)> = None;
        for r in group.first_reading..group.first_reading + group.readings {
            let off = apart(rel(r).1.bearing_deg(), angle_deg(r) + pose.heading_deg);
            if best.map_or(true, |(b, _)| off < b) {
                best = Some((off, r));
            }
        }
        let Some((_, r)) = best else { continue };
        let (centre, rel) = rel(r);
        let behind = apart(rel.bearing_deg(), pose.heading_deg + 90.0) > 90.0;
        if rel.range() > reach_cm || behind {
            continue;
        }
        out.push(TruthAt { id: i as u32, centre, size_cm: o.centre_and_size().1 });
    }
    out
}

/// Appends a frame's truth to a message (`track::wire`): its count, then id, x, y and size each.
pub fn push_frame(out: &mut Vec<f64>, truths: &[TruthAt]) {
    out.push(truths.len() as f64);
    for t in truths {
        out.extend_from_slice(&[f64::from(t.id), t.centre.x, t.centre.y, t.size_cm]);
    }
}

/// Reads a frame's truth written by [`push_frame`].
pub fn read_frame(r: &mut Reader<'_>) -> Result<Vec<TruthAt>, WireError> {
    let n = r.count(4)?;
    (0..n)
        .map(|_| {
            let id = r.u32()?;
            let centre = Point::new(r.f64()?, r.f64()?);
            Ok(TruthAt { id, centre, size_cm: r.f64()? })
        })
        .collect()
}

/// True when `p` is within [`WALL_CM`] of one of `walls`.
pub fn on_wall(walls: &[TrueObject], p: Point) -> bool {
    walls.iter().any(|w| w.is_wall() && w.distance(p) <= WALL_CM)
}

/// One true object in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TruthAt {
    /// Which true object (stable across frames).
    pub id: u32,
    /// Where it was, cm.
    pub centre: Point,
    /// Its radius (half its extent), cm: errors are measured to its outline.
    pub size_cm: f64,
}

/// The tracks a memory's `objects` report, as the measures judge them: every object seen twice
/// or more (a tentative one may be a stray echo) and not yet gone.
pub fn reported(objects: &[TrackedObject]) -> Vec<TrackAt> {
    objects
        .iter()
        .filter(|o| !matches!(o.state, ObjectState::Gone | ObjectState::Tentative))
        .map(|o| TrackAt { id: o.id, pos: o.position() })
        .collect()
}

/// One track in one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackAt {
    /// The tracker's id.
    pub id: u32,
    /// Where the tracker says it is, cm.
    pub pos: Point,
}

/// One true object's record.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TruthRecord {
    /// Frames it was present.
    pub frames: usize,
    /// Frames a track corresponded to it.
    pub matched: usize,
    /// The tracks that did, in order of first correspondence.
    pub tracks: Vec<u32>,
    /// Summed distance of its track from its outline over the matched frames, cm.
    pub error_sum_cm: f64,
    /// Identity switches on it.
    pub switches: usize,
}

impl TruthRecord {
    /// Mean position error over the matched frames, cm.
    pub fn mean_error_cm(&self) -> Option<f64> {
        (self.matched > 0).then(|| self.error_sum_cm / self.matched as f64)
    }
}

/// The measures so far, fed one frame at a time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mot {
    /// True objects summed over frames.
    pub truths: usize,
    /// Misses summed over frames.
    pub misses: usize,
    /// False objects summed over frames.
    pub false_objects: usize,
    /// Identity switches.
    pub switches: usize,
    /// Each true object's record, by its id.
    pub records: Vec<(u32, TruthRecord)>,
    /// The correspondences of the last frame: (true id, track id).
    last: Vec<(u32, u32)>,
    /// The track each true object was last matched to.
    last_track: Vec<(u32, u32)>,
}

fn outline_distance(t: &TruthAt, p: Point) -> f64 {
    (t.centre.distance(p) - t.size_cm).max(0.0)
}

impl Mot {
    /// Nothing measured yet.
    pub fn new() -> Self {
        Mot::default()
    }

    /// One frame: the true objects present, the tracks shown, and `ignored` telling which
    /// tracks to leave out (on a wall).
    pub fn frame(&mut self, truths: &[TruthAt], tracks: &[TrackAt], ignored: &dyn Fn(Point) -> bool) {
        let mut pair: Vec<Option<usize>> = vec![None; truths.len()];
        let mut used = vec![false; tracks.len()];
        // Keep last frame's correspondences that still hold.
        for (i, t) in truths.iter().enumerate() {
            let kept = self.last.iter().find(|(g, _)| *g == t.id).map(|&(_, h)| h);
            let at = kept.and_then(|h| tracks.iter().position(|k| k.id == h));
            if let Some(j) = at.filter(|&j| !used[j] && outline_distance(t, tracks[j].pos) <= MATCH_CM) {
                pair[i] = Some(j);
                used[j] = true;
            }
        }
        let rows: Vec<usize> = (0..truths.len()).filter(|&i| pair[i].is_none()).collect();
        let cols: Vec<usize> = (0..tracks.len()).filter(|&j| !used[j]).collect();
        let costs: Vec<Option<f64>> = rows
            .iter()
            .flat_map(|&i| {
                cols.iter().map(move |&j| {
                    let d = outline_distance(&truths[i], tracks[j].pos);
                    (d <= MATCH_CM).then_some(d)
                })
            })
            .collect();
        for (a, b) in assign(rows.len(), cols.len(), &costs, 1e6) {
            pair[rows[a]] = Some(cols[b]);
            used[cols[b]] = true;
        }
        self.last.clear();
        for (i, t) in truths.iter().enumerate() {
            let at = match self.records.iter().position(|(g, _)| *g == t.id) {
                Some(k) => k,
                None => {
                    self.records.push((t.id, TruthRecord::default()));
                    self.records.len() - 1
                }
            };
            let rec = &mut self.records[at].1;
            rec.frames += 1;
            self.truths += 1;
            let Some(j) = pair[i] else {
                self.misses += 1;
                continue;
            };
            let h = tracks[j].id;
            rec.matched += 1;
            rec.error_sum_cm += outline_distance(t, tracks[j].pos);
            if !rec.tracks.contains(&h) {
                rec.tracks.push(h);
            }
            match self.last_track.iter_mut().find(|(g, _)| *g == t.id) {
                Some((_, before)) if *before != h => {
                    rec.switches += 1;
                    self.switches += 1;
                    *before = h;
                }
                Some(_) => {}
                None => self.last_track.push((t.id, h)),
            }
            self.last.push((t.id, h));
        }
        self.false_objects += tracks.iter().enumerate().filter(|&(j, k)| !used[j] && !ignored(k.pos)).count();
    }

    /// The track true object `truth` corresponded to in the latest frame, if any.
    pub fn last_match(&self, truth: u32) -> Option<u32> {
        self.last.iter().find(|(g, _)| *g == truth).map(|&(_, h)| h)
    }

    /// The ground-truth panel's line: MOTA and the counts over `frames` sweeps.
    pub fn summary(&self, frames: usize) -> String {
        let plural = |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
        let mota = if self.truths == 0 { "—".to_string() } else { fixed(self.mota(), 2) };
        format!(
            "Tracking, {}: MOTA {mota} · {} · {} · {}",
            plural(frames, "sweep", "sweeps"),
            plural(self.switches, "identity switch", "identity switches"),
            plural(self.misses, "missed", "missed"),
            plural(self.false_objects, "false object", "false objects"),
        )
    }

    /// The panel's cell for true object `id`: the tracks that followed it (`#3`, or `#3 → #5`
    /// after a switch) and their mean position error; `—` if none did.
    pub fn cell(&self, id: u32) -> String {
        let Some((_, r)) = self.records.iter().find(|(g, _)| *g == id) else { return "—".into() };
        let Some(e) = r.mean_error_cm() else { return "—".into() };
        let tracks: Vec<String> = r.tracks.iter().map(|t| format!("#{t}")).collect();
        format!("{}, {} cm", tracks.join(" → "), fixed(e, 1))
    }

    /// MOTA: 1 − (misses + false objects + switches) / true objects (1 with no true objects).
    pub fn mota(&self) -> f64 {
        if self.truths == 0 {
            return 1.0;
        }
        1.0 - (self.misses + self.false_objects + self.switches) as f64 / self.truths as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn t(id: u32, x: f64) -> TruthAt {
        TruthAt { id, centre: Point::new(x, 100.0), size_cm: 3.0 }
    }
    fn k(id: u32, x: f64) -> TrackAt {
        TrackAt { id, pos: Point::new(x, 100.0) }
    }

    #[test]
    fn counts_misses_false_objects_and_switches() {
        let mut m = Mot::new();
        let never = |_: Point| false;
        m.frame(&[t(1, 0.0), t(2, 100.0)], &[k(7, 2.0), k(8, 104.0)], &never);
        m.frame(&[t(1, 0.0), t(2, 100.0)], &[k(7, 1.0)], &never); // 2 missed
        m.frame(&[t(1, 0.0), t(2, 100.0)], &[k(7, 1.0), k(9, 101.0), k(5, 300.0)], &never); // 2 switches to 9, one false
        m.frame(&[t(1, 0.0)], &[k(7, 0.0), k(6, 500.0)], &|p: Point| p.x > 400.0); // on a wall: ignored
        assert_eq!((m.truths, m.misses, m.false_objects, m.switches), (7, 1, 1, 1));
        assert!((m.mota() - (1.0 - 3.0 / 7.0)).abs() < 1e-12);
        let two = &m.records.iter().find(|(g, _)| *g == 2).expect("recorded").1;
        assert_eq!((two.frames, two.matched, two.tracks.clone()), (3, 2, vec![8, 9]));
        assert!((two.mean_error_cm().expect("matched") - 0.5).abs() < 1e-12);
        assert_eq!(m.summary(4), "Tracking, 4 sweeps: MOTA 0.57 · 1 identity switch · 1 missed · 1 false object");
        assert_eq!(m.cell(2), "#8 → #9, 0.5 cm");
        assert_eq!(m.cell(1), "#7, 0.0 cm");
        assert_eq!(m.cell(3), "—");
        let mut wire = Vec::new();
        push_frame(&mut wire, &[t(1, 0.0), t(2, 100.0)]);
        push_text(&mut wire, "MOTA — · #8 → #9");
        let mut r = Reader::new(&wire);
        assert_eq!(read_frame(&mut r), Ok(vec![t(1, 0.0), t(2, 100.0)]));
        assert_eq!(read_text(&mut r).as_deref(), Ok("MOTA — · #8 → #9"));
        assert!(r.done());
        assert_eq!(read_text(&mut Reader::new(&[2.0, 255.0, 0.0])), Err(WireError), "not UTF-8");
        assert_eq!(read_frame(&mut Reader::new(&[3.0, 1.0])), Err(WireError), "cut short");
        assert_eq!(
            Mot::new().summary(1),
            "Tracking, 1 sweep: MOTA — · 0 identity switches · 0 missed · 0 false objects"
        );
    }
}
