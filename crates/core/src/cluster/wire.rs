//! Clustered sweeps as bytes, for the hop from the page's worker (`crate::ahead`) to the page.
//!
//! Posted as one transferred buffer beside each batch of readings (no JS object per cluster).
//! Every number is written whole (`f64` bits, little-endian), so the page's clusters equal the
//! worker's bit for bit. Layout: `SMCL`, a version byte, the parameters as words, then each
//! sweep's index and clusters; a cluster's members as a count and `u32` indices.

use std::fmt;

use crate::cluster::{Cluster, Params};
use crate::geometry::Point;

const MAGIC: &[u8; 4] = b"SMCL";
const VERSION: u8 = 2;

/// Finished sweeps' clusters, by sweep index (0-based, log-wide), and the parameters used.
#[derive(Clone, Debug, PartialEq)]
pub struct ClusteredSweeps {
    /// What the sweeps were clustered with (the page uses them only if its own are the same).
    pub params: Params,
    /// `(sweep, clusters)`, in sweep order.
    pub sweeps: Vec<(u32, Vec<Cluster>)>,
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
        let mut out = Vec::with_capacity(64 + self.sweeps.iter().map(|(_, c)| c.len() * 120).sum::<usize>());
        out.extend_from_slice(MAGIC);
        out.push(VERSION);
        let words = self.params.to_words();
        put_u32(&mut out, words.len() as u32);
        out.extend_from_slice(words.as_bytes());
        put_u32(&mut out, self.sweeps.len() as u32);
        for (sweep, clusters) in &self.sweeps {
            put_u32(&mut out, *sweep);
            put_u32(&mut out, clusters.len() as u32);
            for c in clusters {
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
        let mut sweeps = Vec::with_capacity((n as usize).min(bytes.len() / 8));
        for _ in 0..n {
            let sweep = r.u32()?;
            let count = r.u32()? as usize;
            let mut clusters = Vec::with_capacity(count.min(bytes.len() / 64));
            for _ in 0..count {
                clusters.push(r.cluster()?);
            }
            sweeps.push((sweep, clusters));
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
    put_u32(out, c.members.len() as u32);
    for &m in &c.members {
        put_u32(out, m);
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

    fn cluster(&mut self) -> Result<Cluster, WireError> {
        let id = self.u32()?;
        let (centroid, mean) = (self.point()?, self.point()?);
        let arc = if self.flag()? { Some(self.point()?) } else { None };
        let (range_cm, bearing_deg, spread_cm) = (self.f64()?, self.f64()?, self.f64()?);
        let (weight, sweeps, vantage_points) = (self.u32()? as usize, self.u32()? as usize, self.u32()? as usize);
        let shown = self.flag()?;
        let n = self.u32()? as usize;
        let raw = self.take(n.checked_mul(4).ok_or(WireError { at: self.at, why: "too many members" })?)?;
        let members = raw.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])).collect();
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
    use crate::reading::Particle;

    fn sample() -> ClusteredSweeps {
        let readings = [(10.0, 50.0), (11.0, 50.5), (12.0, 51.0), (40.0, 120.0), (41.0, 121.0), (100.0, 33.3)];
        let particles: Vec<Particle> =
            readings.iter().enumerate().map(|(i, &(a, r))| Particle::new(Point::from_polar(r, a), i, 0)).collect();
        let params = Params::default().with_min_weight(2).expect("valid");
        ClusteredSweeps { params, sweeps: vec![(0, crate::cluster::cluster(&particles, &params)), (7, Vec::new())] }
    }

    #[test]
    fn clusters_cross_bit_for_bit() {
        let s = sample();
        assert_eq!(s.sweeps[0].1.len(), 3);
        assert_eq!(ClusteredSweeps::decode(&s.encode()), Ok(s));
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
