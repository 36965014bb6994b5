//! Sweep assembly: splitting a stream of readings into passes of the servo.
//!
//! A sweep ends where the angle changes direction (0→180 is one sweep, 180→0 the next). Equal
//! consecutive angles do not change direction. A log whose angle never turns back is one sweep.
//! The reading at a turning point (e.g. 180°) belongs to the sweep it ends. After a turn the new
//! sweep's direction is learnt from its own first step, so a sawtooth servo (0→180, jump back to
//! 0, 0→180 again) gives whole sweeps too.

use std::ops::Range;

use crate::reading::Reading;

/// Splits `readings` into sweeps at the rig's end-of-sweep marks (reading counts, see
/// [`crate::log::Log::sweep_marks`]) and at direction changes within them; returns each sweep's
/// index range into `readings`.
///
/// ```
/// use sonarmap_core::{reading::Reading, sweep::split_sweeps_marked};
/// let r = |a| Reading::new(a, None, 0);
/// let sweeps = split_sweeps_marked(&[r(0.0), r(1.0), r(2.0), r(0.0), r(1.0)], &[3]);
/// assert_eq!(sweeps, vec![0..3, 3..5]);
/// ```
pub fn split_sweeps_marked(readings: &[Reading], marks: &[usize]) -> Vec<Range<usize>> {
    split_sweeps_marked_of(0..readings.len(), &|i| readings[i].angle_deg, marks)
}

/// Like [`split_sweeps_marked`], for the readings `readings` (indices) whose angles `angle(i)`
/// gives (a log's compact [`crate::store::Readings`], without copying them out; a live
/// source's window starts past its first reading); marks are reading indices too, those
/// before the start ignored. One copy of the code for every caller (a `dyn` angle: the call
/// costs less than reading the angle).
pub fn split_sweeps_marked_of(
    readings: Range<usize>,
    angle: &dyn Fn(usize) -> f64,
    marks: &[usize],
) -> Vec<Range<usize>> {
    let (mut start, len) = (readings.start, readings.end);
    let mut out = Vec::new();
    for &m in marks.iter().chain(std::iter::once(&len)) {
        let m = m.min(len);
        if m > start {
            out.extend(
                split_sweeps_of(m - start, |i| angle(start + i)).into_iter().map(|r| r.start + start..r.end + start),
            );
            start = m;
        }
    }
    out
}

/// Splits `readings` into sweeps at direction changes; returns each sweep's index range.
///
/// ```
/// use sonarmap_core::{reading::Reading, sweep::split_sweeps};
/// let r = |a| Reading::new(a, None, 0);
/// let sweeps = split_sweeps(&[r(0.0), r(1.0), r(2.0), r(1.0), r(0.0)]);
/// assert_eq!(sweeps, vec![0..3, 3..5]);
/// ```
pub fn split_sweeps(readings: &[Reading]) -> Vec<Range<usize>> {
    split_sweeps_of(readings.len(), |i| readings[i].angle_deg)
}

/// Like [`split_sweeps`], for `len` readings whose angles `angle(i)` gives.
fn split_sweeps_of(len: usize, angle: impl Fn(usize) -> f64) -> Vec<Range<usize>> {
    let mut sweeps = Vec::new();
    let mut start = 0;
    // +1 rising, -1 falling, 0 not known yet in this sweep.
    let mut direction = 0i8;
    let mut previous = if len > 0 { angle(0) } else { 0.0 };
    for i in 1..len {
        let now = angle(i);
        let delta = now - previous;
        previous = now;
        let step = if delta > 0.0 {
            1
        } else if delta < 0.0 {
            -1
        } else {
            0
        };
        if step == 0 {
            continue;
        }
        if direction != 0 && step != direction {
            sweeps.push(start..i);
            start = i;
            direction = 0;
        } else {
            direction = step;
        }
    }
    if start < len {
        sweeps.push(start..len);
    }
    sweeps
}

#[cfg(test)]
mod tests {
    use super::*;

    fn angles(a: &[f64]) -> Vec<Reading> {
        a.iter().map(|&angle_deg| Reading::new(angle_deg, Some(1.0), 0)).collect()
    }

    #[test]
    fn there_and_back() {
        let mut a: Vec<f64> = (0..=180).map(f64::from).collect();
        a.extend((0..180).rev().map(f64::from));
        a.extend((1..=180).map(f64::from));
        let s = split_sweeps(&angles(&a));
        assert_eq!(s, vec![0..181, 181..361, 361..541]);
    }

    #[test]
    fn repeated_endpoint_stays_in_its_sweep() {
        let s = split_sweeps(&angles(&[0.0, 1.0, 2.0, 2.0, 1.0, 0.0, 0.0, 1.0]));
        assert_eq!(s, vec![0..4, 4..7, 7..8]);
    }

    #[test]
    fn sawtooth_gives_whole_sweeps() {
        let mut a: Vec<f64> = (0..=180).map(f64::from).collect();
        a.extend((0..=180).map(f64::from));
        assert_eq!(split_sweeps(&angles(&a)), vec![0..181, 181..362]);
    }

    #[test]
    fn marks_split_too() {
        let r = angles(&[0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 4.0]);
        assert_eq!(split_sweeps_marked(&r, &[3, 3, 10]), vec![0..3, 3..6, 6..7]);
        assert_eq!(split_sweeps_marked(&r, &[]), vec![0..6, 6..7]);
    }

    #[test]
    fn single_direction_is_one_sweep() {
        assert_eq!(split_sweeps(&angles(&[120.0, 119.0, 118.0, 31.0])), vec![0..4]);
        assert_eq!(split_sweeps(&angles(&[5.0])), vec![0..1]);
        assert!(split_sweeps(&[]).is_empty());
    }
}
