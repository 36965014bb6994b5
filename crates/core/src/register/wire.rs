//! The stops' landmarks as one list of numbers: what the page posts to the worker that places
//! them (the search is the worker's module's alone, so the page's download leaves it out).
//!
//! Why numbers: a `Float64Array` is transferred whole and exactly (every `f64` bit for bit, so
//! the worker places exactly what the CLI would), with no JSON writer or reader on either side.
//! The layout: the world pose (x, y, heading), the number of stops, then each stop's first and
//! last sweep, its view (from, to, reach) and its landmarks (a count, then x, y, weight each).

use std::fmt;

use super::search::Landmark;
use super::stops::{Seen, Stop};
use super::view::View;
use crate::geometry::Point;
use crate::pose::Pose;

/// A list of numbers that is not a pose request this build wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WireError {
    /// It ends before the counts it holds say it should.
    Short,
    /// A count or a sweep number is not a whole number.
    NotACount,
}

impl fmt::Display for WireError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let why = match self {
            WireError::Short => "it ends early",
            WireError::NotACount => "a count in it is not a whole number",
        };
        write!(f, "the stops' landmarks did not reach the pose search whole ({why}): reload the page and try again")
    }
}

impl std::error::Error for WireError {}

/// `seen` with the world frame's pose `world`, as numbers.
pub fn encode(world: Pose, seen: &[Seen]) -> Vec<f64> {
    let mut out = vec![world.x, world.y, world.heading_deg, seen.len() as f64];
    for s in seen {
        out.extend([s.stop.first as f64, s.stop.last as f64, s.view.from_deg, s.view.to_deg, s.view.reach_cm]);
        out.push(s.landmarks.len() as f64);
        for l in &s.landmarks {
            out.extend([l.pos.x, l.pos.y, l.weight]);
        }
    }
    out
}

/// Reads what [`encode`] wrote.
pub fn decode(numbers: &[f64]) -> Result<(Pose, Vec<Seen>), WireError> {
    let mut at = 0;
    let mut take = |n: usize| -> Result<&[f64], WireError> {
        let part = numbers.get(at..at + n).ok_or(WireError::Short)?;
        at += n;
        Ok(part)
    };
    let head = take(4)?;
    let world = Pose { x: head[0], y: head[1], heading_deg: head[2] };
    let stops = count(head[3])?;
    let mut seen = Vec::new();
    for _ in 0..stops {
        let s = take(6)?;
        let stop = Stop { first: count(s[0])?, last: count(s[1])? };
        let view = View { pose: Pose::ORIGIN, from_deg: s[2], to_deg: s[3], reach_cm: s[4] };
        let n = count(s[5])?;
        let flat = take(n.checked_mul(3).ok_or(WireError::Short)?)?;
        let landmarks = flat.chunks_exact(3).map(|l| Landmark { pos: Point::new(l[0], l[1]), weight: l[2] }).collect();
        seen.push(Seen { stop, landmarks, view });
    }
    Ok((world, seen))
}

/// `x` as a count.
fn count(x: f64) -> Result<usize, WireError> {
    if x >= 0.0 && x <= u32::MAX as f64 && x == (x as u32) as f64 {
        Ok(x as usize)
    } else {
        Err(WireError::NotACount)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seen() -> Vec<Seen> {
        let lm = |x: f64, y: f64, w: f64| Landmark { pos: Point::new(x, y), weight: w };
        let view = |a: f64| View { pose: Pose::ORIGIN, from_deg: a, to_deg: 178.0 - a, reach_cm: 301.25 };
        vec![
            Seen {
                stop: Stop { first: 1, last: 2 },
                landmarks: vec![lm(0.1, -3.5, 12.0), lm(1e-9, 7.0, 8.0)],
                view: view(2.5),
            },
            Seen { stop: Stop { first: 3, last: 3 }, landmarks: vec![], view: view(3.0) },
            Seen { stop: Stop { first: 4, last: 9 }, landmarks: vec![lm(-80.0, 150.0, 40.0)], view: view(-1.0) },
        ]
    }

    #[test]
    fn a_request_reads_back_bit_for_bit() {
        let world = Pose { x: 12.5, y: -0.1, heading_deg: 33.3 };
        assert_eq!(decode(&encode(world, &seen())), Ok((world, seen())));
        assert_eq!(decode(&encode(Pose::ORIGIN, &[])), Ok((Pose::ORIGIN, vec![])));
    }

    #[test]
    fn a_cut_or_garbled_request_is_refused() {
        let numbers = encode(Pose::ORIGIN, &seen());
        for n in 0..numbers.len() {
            assert_eq!(decode(&numbers[..n]), Err(WireError::Short), "cut at {n}");
        }
        let mut bad = numbers.clone();
        bad[3] = 2.5;
        assert!(decode(&bad) == Err(WireError::NotACount));
        bad[3] = f64::NAN;
        assert!(decode(&bad) == Err(WireError::NotACount));
        bad[3] = 1e300;
        assert!(decode(&bad).is_err());
        assert!(WireError::Short.to_string().contains("reload the page"));
    }
}
