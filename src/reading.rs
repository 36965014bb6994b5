//! What a rig reports: readings (an angle and maybe an echo) and the particles made from them.

use crate::geometry::Point;
use serde::Serialize;

/// One measurement at one servo angle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Reading {
    /// Bearing in degrees in our convention (0° = right, 90° = ahead, counter-clockwise).
    pub angle_deg: f64,
    /// Range to the echo in cm, or `None` when the sensor heard no echo.
    pub range_cm: Option<f64>,
    /// 1-based line (or record) of the source this reading came from (0 when generated).
    pub line: u64,
    /// A tag the rig attached (an optional third field, a per-sweep record's label).
    pub tag: Option<String>,
    /// When it arrived, ms since the stream began, if known.
    pub t_ms: Option<f64>,
}

impl Reading {
    /// A reading with no tag and no time.
    pub fn new(angle_deg: f64, range_cm: Option<f64>, line: u64) -> Self {
        Reading { angle_deg, range_cm, line, tag: None, t_ms: None }
    }

    /// The particle this reading makes, if it heard an echo.
    pub fn particle(&self, sweep: usize, seq: usize) -> Option<Particle> {
        self.range_cm.map(|r| Particle {
            pos: Point::from_polar(r, self.angle_deg),
            range_cm: r,
            bearing_deg: self.angle_deg,
            sweep,
            seq,
            line: self.line,
            vantage: 0,
        })
    }
}

/// A detection particle: a reading with an echo, placed in the sensor's frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Particle {
    /// Cartesian position, cm.
    pub pos: Point,
    /// Range as reported (cm). For Cartesian input, the range of `pos`.
    pub range_cm: f64,
    /// Bearing as reported (degrees). For Cartesian input, the bearing of `pos`.
    pub bearing_deg: f64,
    /// 0-based index of the sweep it belongs to.
    pub sweep: usize,
    /// 0-based position among all particles of the source, in reading order.
    pub seq: usize,
    /// 1-based source line (0 when unknown).
    pub line: u64,
    /// Which distinct pose (vantage point) it was seen from, numbered from 0.
    pub vantage: u32,
}

impl Particle {
    /// A particle from a point already in the sensor's frame (Cartesian input).
    pub fn from_point(pos: Point, sweep: usize, seq: usize, line: u64) -> Self {
        Particle { pos, range_cm: pos.range(), bearing_deg: pos.bearing_deg(), sweep, seq, line, vantage: 0 }
    }
}
