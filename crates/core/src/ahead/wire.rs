//! Sweeps made ahead as bytes, for the hop from the page's worker (`crate::ahead`) to the page.
//!
//! Posted as one transferred buffer beside each batch of readings (no JS object per cluster).
//! A sweep crosses whole, so the page appends it instead of building it again: its particles
//! (the stored `f32`s' bits and reading indices), its no-echo bearings (their stored words), its
//! pose and its clusters (every `f64`'s bits, little-endian), so the page's sweeps equal the
//! worker's bit for bit. Layout: `SMCL`, a version byte, the parameters as words, then each
//! sweep: its index, readings, first reading, pose, particles, bearings and clusters.
//!
//! Compact where a 100 MB load spends its time (the wire was larger than the file: 136 MB
//! for 100 MB, encoded, copied twice and decoded on the way): a sweep's particles come from
//! its own readings in order, so which readings they are is a bitmap over the sweep's readings
//! (a bit a reading, not four bytes a particle), and a cluster's members are runs of
//! consecutive particles (linkage over a sweep's bearings), so they cross as `start, length`
//! pairs. Either falls back to plain `u32` lists when the data does not fit the shape (a flag
//! byte says which), so any sweep round-trips.

use std::fmt;

use crate::analysis::{Group, SweepLabel};
use crate::bearings::Bearings;
use crate::cluster::{Cluster, Params};
use crate::geometry::Point;
use crate::pose::Pose;
use crate::reading::Particle;

const MAGIC: &[u8; 4] = b"SMCL";
const VERSION: u8 = 3;

/// Finished sweeps, each a whole [`Group`] with its clusters (labelled with its log-wide sweep
/// index, its particles' readings log-wide), and the parameters they were clustered with.
#[derive(Clone, Debug, Default)]
pub struct ClusteredSweeps {
    /// What the sweeps were clustered with (the page uses them only if its own are the same).
    pub params: Params,
    /// The sweeps, in order.
    pub sweeps: Vec<Group>,
}

/// Clustered sweeps that could not be read back.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WireError {
    /// Byte offset where reading failed.
    pub at: usize,
    /// What was wrong there.
    pub why: &'static str,
}

impl fmt::Display for WireError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "the file reader sent damaged clusters (byte {}: {}); open the file again", self.at, self.why)
    }
}

impl std::error::Error for WireError {}

impl ClusteredSweeps {
    /// The bytes to post.
    pub fn encode(&self) -> Vec<u8> {
        let size = |g: &Group| {
            64 + g.readings / 8 + g.particles.len() * 8 + g.no_echo_bearings.bytes() + g.clusters.len() * 90
        };
        let mut out = Vec::with_capacity(64 + self.sweeps.iter().map(size).sum::<usize>());
        out.extend_from_slice(MAGIC);
        out.push(VERSION);
        let words = self.params.to_words();
        put_u32(&mut out, words.len() as u32);
        out.extend_from_slice(words.as_bytes());
        put_u32(&mut out, self.sweeps.len() as u32);
        for g in &self.sweeps {
            let SweepLabel::Index(sweep) = g.sweep else { continue };
            put_u32(&mut out, sweep as u32);
            put_u32(&mut out, g.readings as u32);
            out.extend_from_slice(&(g.first_reading as u64).to_le_bytes());
            for v in [g.pose.x, g.pose.y, g.pose.heading_deg] {
                put_f64(&mut out, v);
            }
            put_particles(&mut out, g);
            let words = g.no_echo_bearings.words();
            put_u32(&mut out, words.len() as u32);
            for &w in words {
                put_u32(&mut out, w);
            }
            put_u32(&mut out, g.clusters.len() as u32);
            for c in &g.clusters {
                put_cluster(&mut out, c);
            }
        }
        out
    }

    /// Reads [`Self::encode`]'s bytes.
    pub fn decode(bytes: &[u8]) -> Result<Self, WireError> {
        let mut r = Reader { bytes, at: 0 };
        if r.take(4)? != MAGIC || r.u8()? != VERSION {
            return Err(WireError { at: 0, why: "not clustered sweeps of this version" });
        }
        let len = r.u32()? as usize;
        let at = r.at;
        let words = std::str::from_utf8(r.take(len)?).map_err(|_| WireError { at, why: "parameters not UTF-8" })?;
        let params = Params::from_words(words).map_err(|_| WireError { at, why: "unreadable parameters" })?;
        let n = r.u32()?;
        let mut sweeps = Vec::with_capacity((n as usize).min(bytes.len() / 64));
        for _ in 0..n {
            sweeps.push(r.group()?);
        }
        if r.at != bytes.len() {
            return Err(WireError { at: r.at, why: "bytes after the last sweep" });
        }
        Ok(ClusteredSweeps { params, sweeps })
    }
}

fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}

fn put_f64(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_bits().to_le_bytes());
}

fn put_point(out: &mut Vec<u8>, p: Point) {
    put_f64(out, p.x);
    put_f64(out, p.y);
}

fn put_cluster(out: &mut Vec<u8>, c: &Cluster) {
    put_u32(out, c.id);
    for p in [c.centroid, c.mean] {
        put_point(out, p);
    }
    out.push(u8::from(c.arc.is_some()));
    if let Some(arc) = c.arc {
        put_point(out, arc);
    }
    for v in [c.range_cm, c.bearing_deg, c.spread_cm] {
        put_f64(out, v);
    }
    for v in [c.weight, c.sweeps, c.vantage_points] {
        put_u32(out, v as u32);
    }
    out.push(u8::from(c.shown));
    put_members(out, &c.members);
}

/// A sweep's particles: their count, then (flag 1) a bitmap of which of the sweep's readings
/// made them and each one's `f32` bits, or (flag 0) each one's bits and reading index.
fn put_particles(out: &mut Vec<u8>, g: &Group) {
    let ps = &g.particles;
    put_u32(out, ps.len() as u32);
    let first = g.first_reading;
    let mut last = None;
    let in_order = ps.iter().all(|p| {
        let k = (p.reading as usize).wrapping_sub(first);
        let ok = k < g.readings && last.map_or(true, |l| k > l);
        last = Some(k);
        ok
    });
    out.push(u8::from(in_order));
    if in_order {
        let at = out.len();
        out.resize(at + g.readings.div_ceil(8), 0);
        for p in ps {
            let k = p.reading as usize - first;
            out[at + k / 8] |= 1 << (k % 8);
        }
    }
    // Each particle's bits, and its reading's index unless the bitmap gave it.
    let size = if in_order { 8 } else { 12 };
    let mut b = [0; 12];
    for p in ps {
        let (x, y) = p.xy();
        b[..4].copy_from_slice(&x.to_bits().to_le_bytes());
        b[4..8].copy_from_slice(&y.to_bits().to_le_bytes());
        b[8..].copy_from_slice(&p.reading.to_le_bytes());
        out.extend_from_slice(&b[..size]);
    }
}

/// Ascending member indices: their count, then (flag 1) runs of consecutive indices as
/// `start, length`, or (flag 0) the indices, whichever is shorter.
fn put_members(out: &mut Vec<u8>, members: &[u32]) {
    put_u32(out, members.len() as u32);
    let runs = 1 + members.windows(2).filter(|w| w[1] != w[0].wrapping_add(1)).count();
    let ascending = members.windows(2).all(|w| w[1] > w[0]);
    if ascending && !members.is_empty() && runs * 2 < members.len() {
        out.push(1);
        put_u32(out, runs as u32);
        let mut start = 0;
        for k in 1..=members.len() {
            if k == members.len() || members[k] != members[k - 1] + 1 {
                put_u32(out, members[start]);
                put_u32(out, (k - start) as u32);
                start = k;
            }
        }
    } else {
        out.push(0);
        for &m in members {
            put_u32(out, m);
        }
    }
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], WireError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.bytes.len());
        let end = end.ok_or(WireError { at: self.at, why: "cut short" })?;
        let s = &self.bytes[self.at..end];
        self.at = end;
        Ok(s)
    }

    fn u8(&mut self) -> Result<u8, WireError> {
        Ok(self.take(1)?[0])
    }

    fn u32(&mut self) -> Result<u32, WireError> {
        let mut b = [0; 4];
        b.copy_from_slice(self.take(4)?);
        Ok(u32::from_le_bytes(b))
    }

    fn f64(&mut self) -> Result<f64, WireError> {
        let mut b = [0; 8];
        b.copy_from_slice(self.take(8)?);
        Ok(f64::from_bits(u64::from_le_bytes(b)))
    }

    fn flag(&mut self) -> Result<bool, WireError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(WireError { at: self.at - 1, why: "a flag that is neither 0 nor 1" }),
        }
    }

    fn point(&mut self) -> Result<Point, WireError> {
        Ok(Point::new(self.f64()?, self.f64()?))
    }

    /// `n` items of `size` bytes each, checked against what is left before anything is reserved.
    fn items(&mut self, size: usize) -> Result<&'a [u8], WireError> {
        let n = self.u32()? as usize;
        self.take(n.checked_mul(size).ok_or(WireError { at: self.at, why: "too many items" })?)
    }

    /// [`put_particles`]'s bytes, the particles of sweep `sweep` whose readings start at `first`.
    fn particles(&mut self, sweep: u32, first: usize, readings: usize) -> Result<Vec<Particle>, WireError> {
        let n = self.u32()? as usize;
        let word = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        let xy = |p: &[u8]| (f32::from_bits(word(p)), f32::from_bits(word(&p[4..])));
        if !self.flag()? {
            let raw = self.take(n.checked_mul(12).ok_or(WireError { at: self.at, why: "too many particles" })?)?;
            return Ok(raw
                .chunks_exact(12)
                .map(|p| {
                    let (x, y) = xy(p);
                    Particle::from_xy(x, y, word(&p[8..]), sweep)
                })
                .collect());
        }
        let at = self.at;
        let bitmap = self.take(readings.div_ceil(8))?;
        let raw = self.take(n.checked_mul(8).ok_or(WireError { at, why: "too many particles" })?)?;
        let bad = WireError { at, why: "a particle map that does not match its particles" };
        if bitmap.iter().map(|b| b.count_ones() as usize).sum::<usize>() != n {
            return Err(bad);
        }
        let mut out = Vec::with_capacity(n);
        let mut xys = raw.chunks_exact(8);
        for (i, &byte) in bitmap.iter().enumerate() {
            let mut bits = byte;
            while bits != 0 {
                let k = i * 8 + bits.trailing_zeros() as usize;
                bits &= bits - 1;
                let reading = u32::try_from(first + k).map_err(|_| bad.clone())?;
                let (x, y) = xy(xys.next().ok_or(bad.clone())?);
                out.push(Particle::from_xy(x, y, reading, sweep));
            }
        }
        if out.last().is_some_and(|p| p.reading as usize >= first + readings) {
            return Err(bad);
        }
        Ok(out)
    }

    /// [`put_members`]'s bytes, members of a sweep of `particles` particles.
    fn members(&mut self, particles: usize) -> Result<Vec<u32>, WireError> {
        let n = self.u32()? as usize;
        if !self.flag()? {
            let raw = self.take(n.checked_mul(4).ok_or(WireError { at: self.at, why: "too many members" })?)?;
            let members: Vec<u32> = raw.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
            if members.iter().any(|&m| m as usize >= particles) {
                return Err(WireError { at: self.at, why: "a member beyond its sweep's particles" });
            }
            return Ok(members);
        }
        let at = self.at;
        let bad = WireError { at, why: "member runs that do not add up" };
        let runs = self.u32()? as usize;
        if runs.checked_mul(8).map_or(true, |b| b > self.bytes.len() - self.at) {
            return Err(WireError { at, why: "cut short" });
        }
        if n > particles {
            return Err(bad);
        }
        let mut out: Vec<u32> = Vec::with_capacity(n);
        for _ in 0..runs {
            let (start, len) = (self.u32()?, self.u32()?);
            let end = start.checked_add(len).filter(|_| len > 0).ok_or(bad.clone())?;
            if out.last().is_some_and(|&l| start <= l) || out.len() + len as usize > n {
                return Err(bad);
            }
            if end as usize > particles {
                return Err(bad);
            }
            out.extend(start..end);
        }
        if out.len() != n {
            return Err(bad);
        }
        Ok(out)
    }

    fn group(&mut self) -> Result<Group, WireError> {
        let sweep = self.u32()?;
        let readings = self.u32()? as usize;
        let mut b = [0; 8];
        b.copy_from_slice(self.take(8)?);
        let first_reading = usize::try_from(u64::from_le_bytes(b))
            .map_err(|_| WireError { at: self.at - 8, why: "a reading beyond this machine's reach" })?;
        let pose = Pose { x: self.f64()?, y: self.f64()?, heading_deg: self.f64()? };
        let particles = self.particles(sweep, first_reading, readings)?;
        let word = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        let at = self.at;
        let words = self.items(4)?.chunks_exact(4).map(word).collect();
        let no_echo_bearings = Bearings::from_words(words).ok_or(WireError { at, why: "damaged bearings" })?;
        let count = self.u32()? as usize;
        let mut clusters = Vec::with_capacity(count.min(self.bytes.len() / 64));
        for _ in 0..count {
            clusters.push(self.cluster(particles.len())?);
        }
        Ok(Group {
            sweep: SweepLabel::Index(sweep as usize),
            readings,
            particles,
            no_echo_bearings,
            pose,
            first_reading,
            clusters,
        })
    }

    fn cluster(&mut self, particles: usize) -> Result<Cluster, WireError> {
        let id = self.u32()?;
        let (centroid, mean) = (self.point()?, self.point()?);
        let arc = if self.flag()? { Some(self.point()?) } else { None };
        let (range_cm, bearing_deg, spread_cm) = (self.f64()?, self.f64()?, self.f64()?);
        let (weight, sweeps, vantage_points) = (self.u32()? as usize, self.u32()? as usize, self.u32()? as usize);
        let shown = self.flag()?;
        let members = self.members(particles)?;
        Ok(Cluster {
            id,
            centroid,
            mean,
            arc,
            range_cm,
            bearing_deg,
            weight,
            spread_cm,
            shown,
            sweeps,
            vantage_points,
            members,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{Analysis, Scope};
    use crate::log::Log;

    fn sample() -> ClusteredSweeps {
        let text =
            "#pose,10,-5,30\n10,50\n11,50.5\n12,0\n13,51\n40,120\n41,121\n100,33.3\n101,0\n102,0\n103,0\n104,0\n\
                    90,0\n80,40\n";
        let params = Params::default().with_min_weight(2).expect("valid");
        let a = Analysis::new(&Log::from_bytes(text.as_bytes()), Scope::PerSweep, params).expect("clusters");
        ClusteredSweeps { params, sweeps: a.into_groups() }
    }

    fn same(a: &ClusteredSweeps, b: &ClusteredSweeps) {
        assert_eq!(a.params, b.params);
        assert_eq!(a.sweeps.len(), b.sweeps.len());
        for (g, h) in a.sweeps.iter().zip(&b.sweeps) {
            assert_eq!((g.sweep, g.readings, g.first_reading, g.pose), (h.sweep, h.readings, h.first_reading, h.pose));
            assert_eq!(
                (&g.particles, &g.no_echo_bearings, &g.clusters),
                (&h.particles, &h.no_echo_bearings, &h.clusters)
            );
        }
    }

    #[test]
    fn sweeps_cross_bit_for_bit() {
        let s = sample();
        assert_eq!(s.sweeps.len(), 2);
        assert_eq!(s.sweeps[0].clusters.len(), 3);
        assert_eq!(s.sweeps[0].no_echo_bearings.len(), 5);
        same(&ClusteredSweeps::decode(&s.encode()).expect("own bytes"), &s);
    }

    #[test]
    fn sweeps_of_any_shape_cross_bit_for_bit() {
        // Particles out of their readings' order and members that are not runs take the plain
        // lists; the compact forms are what the sample's sweeps take.
        let mut s = sample();
        let plain = s.encode().len();
        s.sweeps[0].particles.reverse();
        let n = s.sweeps[0].particles.len() as u32;
        s.sweeps[0].clusters[0].members = (0..n).step_by(2).collect();
        let bytes = s.encode();
        assert!(bytes.len() > plain, "the plain lists are longer: {} against {plain}", bytes.len());
        same(&ClusteredSweeps::decode(&bytes).expect("own bytes"), &s);
        s.sweeps[0].clusters[0].members = vec![0, 1, 2, 4, 5];
        same(&ClusteredSweeps::decode(&s.encode()).expect("own bytes"), &s);
    }

    #[test]
    fn members_beyond_the_sweep_are_refused() {
        let mut s = sample();
        let n = s.sweeps[0].particles.len() as u32;
        for members in [vec![n], vec![n - 3, n - 2, n - 1, n, n + 1]] {
            s.sweeps[0].clusters[0].members = members;
            assert!(ClusteredSweeps::decode(&s.encode()).is_err());
        }
    }

    #[test]
    fn damage_is_an_error_at_every_cut() {
        let bytes = sample().encode();
        for cut in 0..bytes.len() {
            assert!(ClusteredSweeps::decode(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        let mut extra = bytes.clone();
        extra.push(0);
        assert!(ClusteredSweeps::decode(&extra).is_err());
    }
}
