//! The memory's input and its objects as flat lists of `f64` — a `Float64Array` in the browser,
//! where the page and its objects worker (`www/objects.js`) pass them to each other.
//!
//! Why: the memory's update, its checkpoints and its exports are two thirds of issue 18's code,
//! and they run in the worker, so the page at load leaves them out; the page keeps only what
//! makes a sweep's input ([`super::input::unsorted_input`]) and what draws and lists the objects
//! ([`ObjectView`]). Every number goes as its own bits (integers, all below 2⁵³, exactly), so
//! the worker's memory is fed what the CLI's is, and the page shows what the CLI prints.
//!
//! A sweep: `index, vantage, origin x, origin y, t_s, detections (count, then x, y, weight,
//! t_s, cluster each), rays (count, then bearing, range each; NaN for no echo)`. Objects:
//! their count, a record of the fields of [`ObjectView`] each, then their trails.

use super::{Detection, ObjectState, Ray, SweepInput, TrackedObject};
use crate::geometry::Point;

/// A list that is not what its writer wrote (cut short, or a count that cannot be one).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WireError;

impl std::fmt::Display for WireError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("the objects worker's message is cut short or malformed (a page and a worker of two builds? reload the page)")
    }
}

impl std::error::Error for WireError {}

/// Reads a list front to back.
pub struct Reader<'a> {
    data: &'a [f64],
    at: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `data`.
    pub fn new(data: &'a [f64]) -> Self {
        Reader { data, at: 0 }
    }

    /// The next number.
    pub fn f64(&mut self) -> Result<f64, WireError> {
        let v = *self.data.get(self.at).ok_or(WireError)?;
        self.at += 1;
        Ok(v)
    }

    /// The next number as a count or an index: whole, not negative, below 2⁵³.
    pub fn usize(&mut self) -> Result<usize, WireError> {
        let v = self.f64()?;
        if (0.0..9_007_199_254_740_992.0).contains(&v) && v == (v as u64) as f64 {
            Ok(v as usize)
        } else {
            Err(WireError)
        }
    }

    /// The next number as a `u32`.
    pub fn u32(&mut self) -> Result<u32, WireError> {
        u32::try_from(self.usize()?).map_err(|_| WireError)
    }

    /// A count of items of `each` numbers, checked against what is left (a bad count cannot
    /// make a reader allocate more than the list holds).
    pub fn count(&mut self, each: usize) -> Result<usize, WireError> {
        let n = self.usize()?;
        if n.saturating_mul(each) <= self.data.len() - self.at {
            Ok(n)
        } else {
            Err(WireError)
        }
    }

    /// True when every number was read.
    pub fn done(&self) -> bool {
        self.at == self.data.len()
    }
}

/// Appends `text` to a message: its length in bytes, then its UTF-8 bytes, one number each.
pub fn push_text(out: &mut Vec<f64>, text: &str) {
    out.push(text.len() as f64);
    out.extend(text.bytes().map(f64::from));
}

/// Reads a text written by [`push_text`].
pub fn read_text(r: &mut Reader<'_>) -> Result<String, WireError> {
    let n = r.count(1)?;
    let mut bytes = Vec::with_capacity(n);
    for _ in 0..n {
        bytes.push(u8::try_from(r.usize()?).map_err(|_| WireError)?);
    }
    String::from_utf8(bytes).map_err(|_| WireError)
}

/// Appends sweep `s` to `out`.
pub fn push_sweep(out: &mut Vec<f64>, s: &SweepInput) {
    // Slices, not arrays, and plain loops: the page's module carries this (each array length
    // and iterator adapter would be code of its own).
    out.extend_from_slice(&[
        s.index as f64,
        f64::from(s.vantage),
        s.origin.x,
        s.origin.y,
        s.t_s,
        s.detections.len() as f64,
    ]);
    for d in &s.detections {
        out.extend_from_slice(&[d.pos.x, d.pos.y, d.weight as f64, d.t_s, f64::from(d.cluster)]);
    }
    out.push(s.rays.len() as f64);
    for r in &s.rays {
        out.extend_from_slice(&[r.bearing_deg, r.range_cm.unwrap_or(f64::NAN)]);
    }
}

/// Reads a sweep written by [`push_sweep`], its rays as they were written (unsorted).
pub fn read_sweep(r: &mut Reader<'_>) -> Result<SweepInput, WireError> {
    let index = r.usize()?;
    let vantage = r.u32()?;
    let origin = Point::new(r.f64()?, r.f64()?);
    let t_s = r.f64()?;
    let n = r.count(5)?;
    let mut detections = Vec::with_capacity(n);
    for _ in 0..n {
        let pos = Point::new(r.f64()?, r.f64()?);
        detections.push(Detection { pos, weight: r.usize()?, t_s: r.f64()?, cluster: r.u32()? });
    }
    let n = r.count(2)?;
    let mut rays = Vec::with_capacity(n);
    for _ in 0..n {
        let bearing_deg = r.f64()?;
        let range = r.f64()?;
        rays.push(Ray { bearing_deg, range_cm: (!range.is_nan()).then_some(range) });
    }
    Ok(SweepInput { index, vantage, origin, t_s, detections, rays })
}

/// What the page draws and lists of an object: the table's columns, its ring and id, its trail
/// and heading.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectView {
    /// Its id.
    pub id: u32,
    /// Its state.
    pub state: ObjectState,
    /// Its certainty.
    pub certainty: f64,
    /// Its shown position, cm.
    pub pos: Point,
    /// Its filter's velocity, cm/s (where a second takes it: the heading drawn).
    pub velocity: Point,
    /// Its speed, cm/s.
    pub speed: f64,
    /// Whether it moves.
    pub moving: bool,
    /// Sweeps that saw it.
    pub sightings: u32,
    /// The vantage points that saw it.
    pub vantages: usize,
    /// The first sweep that saw it (0-based).
    pub first_sweep: usize,
    /// The latest sweep that saw it (0-based).
    pub last_sweep: usize,
    /// Its shown positions at its latest sightings, oldest first.
    pub trail: Vec<Point>,
}

impl ObjectView {
    /// Object `o` as the page shows it.
    pub fn of(o: &TrackedObject) -> Self {
        ObjectView {
            id: o.id,
            state: o.state,
            certainty: o.certainty,
            pos: o.position(),
            velocity: Point::new(o.filter.state[2], o.filter.state[3]),
            speed: o.speed(),
            moving: o.moving(),
            sightings: o.sightings,
            vantages: o.vantages.len(),
            first_sweep: o.first_sweep,
            last_sweep: o.last_sweep,
            trail: o.trail.clone(),
        }
    }
}

/// The states in the order they are numbered.
const STATES: [ObjectState; 5] =
    [ObjectState::Tentative, ObjectState::Tracked, ObjectState::Unseen, ObjectState::Missing, ObjectState::Gone];

/// The numbers of an object's record, its trail aside.
const RECORD: usize = 13;

/// Appends `objects` to `out`: their count, a record of [`RECORD`] numbers each, then each
/// one's trail (its count, then x, y each).
pub fn push_objects(out: &mut Vec<f64>, objects: &[TrackedObject]) {
    out.push(objects.len() as f64);
    let views: Vec<ObjectView> = objects.iter().map(ObjectView::of).collect();
    for v in &views {
        let state = STATES.iter().position(|s| *s == v.state).unwrap_or(0);
        out.extend([
            f64::from(v.id),
            state as f64,
            v.certainty,
            v.pos.x,
            v.pos.y,
            v.velocity.x,
            v.velocity.y,
            v.speed,
            f64::from(u8::from(v.moving)),
            f64::from(v.sightings),
            v.vantages as f64,
            v.first_sweep as f64,
            v.last_sweep as f64,
        ]);
    }
    for v in &views {
        out.push(v.trail.len() as f64);
        for p in &v.trail {
            out.extend([p.x, p.y]);
        }
    }
}

/// Reads objects written by [`push_objects`] (the records are read whole: the page's module
/// keeps this small).
pub fn read_objects(r: &mut Reader<'_>) -> Result<Vec<ObjectView>, WireError> {
    let n = r.count(RECORD)?;
    let records = &r.data[r.at..r.at + n * RECORD];
    r.at += n * RECORD;
    let mut out = Vec::with_capacity(n);
    for rec in records.chunks_exact(RECORD) {
        let Ok(&[id, state, certainty, x, y, vx, vy, speed, moving, sightings, vantages, first, last]) =
            <&[f64; RECORD]>::try_from(rec)
        else {
            return Err(WireError);
        };
        let k = r.count(2)?;
        let mut trail = Vec::with_capacity(k);
        for _ in 0..k {
            trail.push(Point::new(r.data[r.at], r.data[r.at + 1]));
            r.at += 2;
        }
        out.push(ObjectView {
            id: id as u32,
            state: *STATES.get(state as usize).ok_or(WireError)?,
            certainty,
            pos: Point::new(x, y),
            velocity: Point::new(vx, vy),
            speed,
            moving: moving != 0.0,
            sightings: sightings as u32,
            vantages: vantages as usize,
            first_sweep: first as usize,
            last_sweep: last as usize,
            trail,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::track::{ObjectMemory, TrackParams};

    fn sweep(k: usize) -> SweepInput {
        SweepInput {
            index: k,
            vantage: 1,
            origin: Point::new(0.5, -0.25),
            t_s: 5.4 * k as f64 + 0.1,
            detections: vec![Detection {
                pos: Point::new(50.0 + 30.0 * k as f64, 100.1),
                weight: 9,
                t_s: 5.4 * k as f64,
                cluster: 1,
            }],
            rays: vec![
                Ray { bearing_deg: 63.4, range_cm: Some(111.8) },
                Ray { bearing_deg: 0.1 + f64::EPSILON, range_cm: None },
            ],
        }
    }

    #[test]
    fn a_sweep_and_objects_read_back_bit_for_bit() {
        let mut out = Vec::new();
        let mut m = ObjectMemory::new(TrackParams::default());
        for k in 0..4 {
            push_sweep(&mut out, &sweep(k));
            m.update(&sweep(k));
        }
        let mut r = Reader::new(&out);
        for k in 0..4 {
            assert_eq!(read_sweep(&mut r), Ok(sweep(k)));
        }
        assert!(r.done());
        let mut out = Vec::new();
        push_objects(&mut out, m.objects());
        let back = read_objects(&mut Reader::new(&out)).expect("reads");
        assert_eq!(back, m.objects().iter().map(ObjectView::of).collect::<Vec<_>>());
        assert!(!back.is_empty() && !back[0].trail.is_empty(), "{back:?}");
    }

    #[test]
    fn a_cut_or_bad_list_is_an_error_not_a_panic() {
        let mut out = Vec::new();
        push_sweep(&mut out, &sweep(2));
        for n in 0..out.len() {
            assert_eq!(read_sweep(&mut Reader::new(&out[..n])), Err(WireError), "cut at {n}");
        }
        for bad in [f64::NAN, -1.0, 0.5, 1e300] {
            assert_eq!(read_objects(&mut Reader::new(&[bad])), Err(WireError));
        }
        let mut out = Vec::new();
        let mut m = ObjectMemory::new(TrackParams::default());
        m.update(&sweep(0));
        push_objects(&mut out, m.objects());
        for n in 0..out.len() {
            assert_eq!(read_objects(&mut Reader::new(&out[..n])), Err(WireError), "cut at {n}");
        }
        assert_eq!(read_objects(&mut Reader::new(&[1e9, 0.0])), Err(WireError), "a count beyond the list");
    }
}
