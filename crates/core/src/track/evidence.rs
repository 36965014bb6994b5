//! Negative evidence: did this sweep look at an object it did not find, and should it have?
//!
//! A known object that no cluster of the sweep was assigned to is either gone, hidden, or not
//! looked at. The sweep's readings decide (each as a world bearing and a range, or no echo):
//!
//! - **not looked at**: no reading within a quarter beam (W/4) of the object's bearing, or the
//!   object beyond the sensor's reach — nothing is learnt;
//! - **echoed**: some reading within half a beam (W/2) heard something no farther than the
//!   object (its range plus [`ECHO_MARGIN_SIGMAS`] range σ and [`ECHO_MARGIN_CM`]): a nearer
//!   object occluded it, or its own echo made a cluster too light to show — not a miss;
//! - **missed**: it was looked at and every reading of the beam's width went farther or heard
//!   nothing: the sound passed where the object was supposed to be.
//!
//! The readings are sorted by bearing once per sweep, so each look is two binary searches.

use super::gate::{RANGE_SIGMA_CM, RANGE_SIGMA_FRACTION};
use super::Ray;
use crate::geometry::Point;

/// How many range σ beyond an object an echo may be and still be its own (or a nearer one's).
pub const ECHO_MARGIN_SIGMAS: f64 = 3.0;
/// A fixed allowance beyond that, cm: the object's own depth (a person is 40 cm across).
pub const ECHO_MARGIN_CM: f64 = 10.0;

/// What one sweep tells of an object it did not detect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Look {
    /// The sweep did not look at it (or it is out of reach).
    NotLooked,
    /// Something at or before it echoed: occluded, or its cluster too light.
    Echoed,
    /// Looked at, and the sound went past: evidence it is gone.
    Missed,
}

/// The world bearing of `p` from `origin`, degrees `[0, 360)`.
fn bearing(origin: Point, p: Point) -> f64 {
    Point::new(p.x - origin.x, p.y - origin.y).bearing_deg()
}

/// The readings (sorted by bearing) whose bearing is within `half` degrees of `b`.
fn within(rays: &[Ray], b: f64, half: f64) -> impl Iterator<Item = &Ray> {
    let (lo, hi) = (b - half, b + half);
    let span = |from: f64, to: f64| {
        let a = rays.partition_point(|r| r.bearing_deg < from);
        let z = rays.partition_point(|r| r.bearing_deg <= to);
        &rays[a..z.max(a)]
    };
    // The window, and its part wrapped past 0° or 360°.
    let main = span(lo.max(0.0), hi.min(360.0));
    let wrapped = if lo < 0.0 {
        span(lo + 360.0, 360.0)
    } else if hi >= 360.0 {
        span(0.0, hi - 360.0)
    } else {
        &rays[0..0]
    };
    main.iter().chain(wrapped.iter())
}

/// What the sweep whose readings are `rays` (sorted by bearing), read from `origin` with a beam
/// `beam_width_deg` wide and a reach of `max_range_cm`, says of an object expected at `p`.
pub fn look(rays: &[Ray], origin: Point, p: Point, beam_width_deg: f64, max_range_cm: f64) -> Look {
    let r = origin.distance(p);
    let margin = ECHO_MARGIN_SIGMAS * (RANGE_SIGMA_CM + RANGE_SIGMA_FRACTION * r) + ECHO_MARGIN_CM;
    if !r.is_finite() || r + margin > max_range_cm {
        return Look::NotLooked;
    }
    let b = bearing(origin, p);
    if within(rays, b, beam_width_deg / 4.0).next().is_none() {
        return Look::NotLooked;
    }
    if within(rays, b, beam_width_deg / 2.0).any(|ray| ray.range_cm.is_some_and(|got| got <= r + margin)) {
        Look::Echoed
    } else {
        Look::Missed
    }
}

/// True when the readings `rays` (sorted by bearing; a sweep from `origin`) heard an echo at
/// `p`: a reading within a quarter beam of its bearing at its range, within
/// [`ECHO_MARGIN_SIGMAS`] range σ and [`ECHO_MARGIN_CM`]. Asked of the previous sweep from the
/// same place, it says a detection is **background**: something echoed there a sweep ago, so
/// it is a still thing (or a walker that was there then), not a walker that has just arrived.
pub fn echoed_at(rays: &[Ray], origin: Point, p: Point, beam_width_deg: f64) -> bool {
    let r = origin.distance(p);
    let margin = ECHO_MARGIN_SIGMAS * (RANGE_SIGMA_CM + RANGE_SIGMA_FRACTION * r) + ECHO_MARGIN_CM;
    within(rays, bearing(origin, p), beam_width_deg / 4.0)
        .any(|ray| ray.range_cm.is_some_and(|got| (got - r).abs() <= margin))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rays(f: impl Fn(f64) -> Option<f64>) -> Vec<Ray> {
        (0..=180).map(|a| Ray { bearing_deg: f64::from(a), range_cm: f(f64::from(a)) }).collect()
    }

    #[test]
    fn a_beam_that_went_past_is_a_miss_and_a_nearer_echo_is_not() {
        let o = Point::new(0.0, 0.0);
        let can = Point::from_polar(100.0, 90.0);
        // Nothing heard: missed. The wall behind heard: missed.
        assert_eq!(look(&rays(|_| None), o, can, 15.0, 400.0), Look::Missed);
        assert_eq!(look(&rays(|_| Some(250.0)), o, can, 15.0, 400.0), Look::Missed);
        // The can's own echo (a cluster too light to show), or a nearer object: not a miss.
        assert_eq!(look(&rays(|a| (a == 93.0).then_some(100.5)), o, can, 15.0, 400.0), Look::Echoed);
        assert_eq!(look(&rays(|a| (a > 85.0 && a < 95.0).then_some(40.0)), o, can, 15.0, 400.0), Look::Echoed);
        // Not looked at: the sweep stopped short, or the object is out of reach.
        let half: Vec<Ray> = rays(|_| None).into_iter().filter(|r| r.bearing_deg < 60.0).collect();
        assert_eq!(look(&half, o, can, 15.0, 400.0), Look::NotLooked);
        assert_eq!(look(&rays(|_| None), o, Point::from_polar(395.0, 90.0), 15.0, 400.0), Look::NotLooked);
        // Another vantage point: bearings are the world's.
        let from = Point::new(100.0, 0.0);
        assert_eq!(look(&rays(|_| None), from, Point::new(100.0, 100.0), 15.0, 400.0), Look::Missed);
    }

    #[test]
    fn windows_wrap_round_zero() {
        let rs = vec![Ray { bearing_deg: 1.0, range_cm: Some(50.0) }, Ray { bearing_deg: 359.0, range_cm: None }];
        assert_eq!(within(&rs, 0.0, 3.0).count(), 2);
        assert_eq!(within(&rs, 358.0, 3.0).count(), 2);
        assert_eq!(within(&rs, 180.0, 3.0).count(), 0);
    }
}
