//! What a rig reports: readings (an angle and maybe an echo) and the particles made from them.

use crate::geometry::Point;
use serde::{Serialize, Serializer};

/// One measurement at one servo angle.
///
/// A log of a long session holds millions of these, so a reading is kept in 32 bytes: the
/// absent range and time are NaN inside (a real range or time is never NaN: the decoder
/// refuses non-finite numbers), and the accessors give them back as `Option`s.
#[derive(Clone, Copy)]
pub struct Reading {
    /// Bearing in degrees in our convention (0° = right, 90° = ahead, counter-clockwise).
    pub angle_deg: f64,
    range: f64,
    t: f64,
    /// 1-based line (or record) of the source this reading came from (0 when generated).
    pub line: u64,
}

impl Reading {
    /// A reading with no time.
    pub fn new(angle_deg: f64, range_cm: Option<f64>, line: u64) -> Self {
        Reading { angle_deg, range: range_cm.unwrap_or(f64::NAN), t: f64::NAN, line }
    }

    /// The same reading, arrived at `t_ms` (ms since the stream began), if known.
    pub fn at(self, t_ms: Option<f64>) -> Self {
        Reading { t: t_ms.unwrap_or(f64::NAN), ..self }
    }

    /// Range to the echo in cm, or `None` when the sensor heard no echo.
    pub fn range_cm(&self) -> Option<f64> {
        Some(self.range).filter(|r| !r.is_nan())
    }

    /// When it arrived, ms since the stream began, if known.
    pub fn t_ms(&self) -> Option<f64> {
        Some(self.t).filter(|t| !t.is_nan())
    }

    /// Where this reading's echo lies in the sensor's frame, if it heard one.
    pub fn echo_position(&self) -> Option<Point> {
        self.range_cm().map(|r| Point::from_polar(r, self.angle_deg))
    }
}

impl PartialEq for Reading {
    fn eq(&self, o: &Self) -> bool {
        self.angle_deg == o.angle_deg
            && self.range_cm() == o.range_cm()
            && self.t_ms() == o.t_ms()
            && self.line == o.line
    }
}

impl std::fmt::Debug for Reading {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Reading")
            .field("angle_deg", &self.angle_deg)
            .field("range_cm", &self.range_cm())
            .field("line", &self.line)
            .field("t_ms", &self.t_ms())
            .finish()
    }
}

impl Serialize for Reading {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Reading", 4)?;
        st.serialize_field("angle_deg", &self.angle_deg)?;
        st.serialize_field("range_cm", &self.range_cm())?;
        st.serialize_field("line", &self.line)?;
        st.serialize_field("t_ms", &self.t_ms())?;
        st.end()
    }
}

/// A detection particle: a reading with an echo, placed in the world frame.
///
/// 16 bytes, because an accumulated map holds millions (a 100 MB log, seven million): its
/// position is kept as two `f32`s (within 0.00013 cm of the `f64` it was computed as anywhere
/// within 20 m of the origin, far below the sensor's 0.3 cm), and every use of it — clustering,
/// estimates, drawing, exports — reads the same `f32`s, so the page, the CLI and every replay
/// still agree bit for bit. What it was read as (range, bearing, line, time) is its reading's,
/// found by [`Self::reading`] in the log ([`crate::log::Log::source_of`]), exactly; where the
/// rig stood is its sweep's pose ([`crate::analysis::Analysis::vantage_of`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Particle {
    x: f32,
    y: f32,
    /// 0-based index of its reading in the log's readings (of its point, for Cartesian input).
    pub reading: u32,
    /// 0-based index of the sweep it belongs to.
    pub sweep: u32,
}

impl Serialize for Particle {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut st = s.serialize_struct("Particle", 3)?;
        st.serialize_field("pos", &self.pos())?;
        st.serialize_field("reading", &self.reading)?;
        st.serialize_field("sweep", &self.sweep)?;
        st.end()
    }
}

impl Particle {
    /// A particle at `pos` made from reading (or point) `reading` of sweep `sweep`.
    pub fn new(pos: Point, reading: usize, sweep: usize) -> Self {
        Particle { x: pos.x as f32, y: pos.y as f32, reading: reading as u32, sweep: sweep as u32 }
    }

    /// Cartesian position in the world frame, cm (the stored `f32`s, widened exactly).
    #[inline]
    pub fn pos(&self) -> Point {
        Point::new(f64::from(self.x), f64::from(self.y))
    }

    /// The stored position, `(x, y)` (for the worker's wire, `crate::ahead::wire`).
    pub(crate) fn xy(&self) -> (f32, f32) {
        (self.x, self.y)
    }

    /// A particle from its stored parts (the wire's inverse of [`Self::xy`]).
    pub(crate) fn from_xy(x: f32, y: f32, reading: u32, sweep: u32) -> Self {
        Particle { x, y, reading, sweep }
    }

    /// Moves the particle to `pos` (rounded to the stored `f32`s).
    pub fn set_pos(&mut self, pos: Point) {
        (self.x, self.y) = (pos.x as f32, pos.y as f32);
    }
}
