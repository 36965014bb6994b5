//! Geometry of the rig: polar readings, Cartesian points and the paper's particle distance.
//!
//! Convention (fixed for the whole crate): the sensor is at the origin, bearings are in degrees,
//! 0° points along +x (to the right), angles grow counter-clockwise, so 90° is +y (straight ahead).
//! Ranges and coordinates are in centimetres.

use serde::Serialize;

/// `(sin, cos)` of an angle in degrees, bit for bit `deg.to_radians().sin_cos()`.
///
/// A servo steps in whole degrees, so nearly every bearing is one of a few hundred values: those
/// are looked up in a table computed once the same way. In wasm, where sine and cosine are
/// software, they were the largest cost of turning a 100 MB log's readings into particles.
pub fn sin_cos_deg(deg: f64) -> (f64, f64) {
    static TABLE: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    // (−0° is left to the computation: its sine is −0.)
    if deg.fract() == 0.0 && (-360.0..=360.0).contains(&deg) && !(deg == 0.0 && deg.is_sign_negative()) {
        let table = TABLE.get_or_init(|| (-360..=360).map(|d| f64::from(d).to_radians().sin_cos()).collect());
        if let Some(&sc) = table.get((deg + 360.0) as usize) {
            return sc;
        }
    }
    deg.to_radians().sin_cos()
}

/// The length of `(dx, dy)`: the root of the sum of squares. A square root is correctly rounded
/// on every platform (unlike `hypot`, whose last bit differs between C libraries and Rust's
/// wasm maths), so the page and the CLI agree to the bit; it is also several times cheaper.
/// `hypot` is kept for the lengths whose squares would overflow or underflow.
///
/// ```
/// assert_eq!(sonarmap::geometry::length(3.0, 4.0), 5.0);
/// // Squares that would overflow still give the length.
/// assert!((sonarmap::geometry::length(3e200, 4e200) / 5e200 - 1.0).abs() < 1e-15);
/// ```
pub fn length(dx: f64, dy: f64) -> f64 {
    let s = dx * dx + dy * dy;
    if s.is_finite() && s > 1e-290 {
        s.sqrt()
    } else {
        dx.hypot(dy)
    }
}

/// A position in the sensor's frame, in centimetres.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Point {
    /// Rightwards from the sensor, cm.
    pub x: f64,
    /// Ahead of the sensor, cm.
    pub y: f64,
}

impl Point {
    /// A point from Cartesian coordinates in cm.
    pub const fn new(x: f64, y: f64) -> Self {
        Point { x, y }
    }

    /// The point at `range` cm along bearing `bearing_deg`.
    ///
    /// ```
    /// let p = sonarmap::geometry::Point::from_polar(10.0, 90.0);
    /// assert!(p.x.abs() < 1e-12 && (p.y - 10.0).abs() < 1e-12);
    /// ```
    pub fn from_polar(range: f64, bearing_deg: f64) -> Self {
        let (s, c) = sin_cos_deg(bearing_deg);
        Point { x: range * c, y: range * s }
    }

    /// Distance from the origin (the sensor), cm.
    pub fn range(self) -> f64 {
        length(self.x, self.y)
    }

    /// Bearing from the sensor in degrees, in `[0, 360)`; 0 for the origin itself.
    pub fn bearing_deg(self) -> f64 {
        let b = self.y.atan2(self.x).to_degrees();
        if b < 0.0 {
            // `b + 360` can round up to exactly 360 for tiny negative angles.
            let wrapped = b + 360.0;
            if wrapped >= 360.0 {
                0.0
            } else {
                wrapped
            }
        } else {
            b
        }
    }

    /// Euclidean distance to `other`, cm.
    pub fn distance(self, other: Point) -> f64 {
        self.distance_squared(other).sqrt()
    }

    /// Squared Euclidean distance to `other`, cm²; cheaper when only comparing.
    pub fn distance_squared(self, other: Point) -> f64 {
        let dx = self.x - other.x;
        let dy = self.y - other.y;
        dx * dx + dy * dy
    }
}

/// The paper's equation (2): the distance between two detections given in polar form,
/// `d = sqrt(rp² + rq² − 2·rp·rq·cos(θp − θq))`.
///
/// It equals the Cartesian distance between the two points (the law of cosines); tiny negative
/// values of the radicand caused by rounding are clamped to zero.
///
/// ```
/// use sonarmap::geometry::polar_distance;
/// // Two detections 3 cm and 4 cm away, at right angles: 5 cm apart.
/// assert!((polar_distance(3.0, 0.0, 4.0, 90.0) - 5.0).abs() < 1e-12);
/// ```
pub fn polar_distance(rp: f64, theta_p_deg: f64, rq: f64, theta_q_deg: f64) -> f64 {
    let cos = (theta_p_deg - theta_q_deg).to_radians().cos();
    let radicand = rp * rp + rq * rq - 2.0 * rp * rq * cos;
    radicand.max(0.0).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bearing_table_gives_the_computed_bits() {
        for k in -800..=800 {
            let d = f64::from(k) / 2.0;
            let (a, b) = (sin_cos_deg(d), d.to_radians().sin_cos());
            assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()), "{d}");
        }
        assert!(sin_cos_deg(f64::NAN).0.is_nan());
        assert_eq!(sin_cos_deg(-0.0).0.to_bits(), (-0.0f64).to_radians().sin().to_bits());
    }

    #[test]
    fn polar_round_trip() {
        for &(r, b) in &[(1.0, 0.0), (50.0, 45.0), (123.4, 179.0), (7.0, 271.5)] {
            let p = Point::from_polar(r, b);
            assert!((p.range() - r).abs() < 1e-9);
            assert!((p.bearing_deg() - b).abs() < 1e-9, "{b} -> {}", p.bearing_deg());
        }
    }

    #[test]
    fn bearing_is_in_range() {
        assert_eq!(Point::new(0.0, 0.0).bearing_deg(), 0.0);
        assert_eq!(Point::new(1.0, -1e-300).bearing_deg(), 0.0);
        assert!((Point::new(0.0, -1.0).bearing_deg() - 270.0).abs() < 1e-12);
    }

    #[test]
    fn same_bearing_distance_is_range_difference() {
        assert!((polar_distance(30.0, 60.0, 42.5, 60.0) - 12.5).abs() < 1e-9);
        assert_eq!(polar_distance(10.0, 5.0, 10.0, 5.0), 0.0);
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::super::*;
        use proptest::prelude::*;

        proptest! {
            /// Equation (2) is the law of cosines: it must equal the Cartesian distance.
            #[test]
            fn equation_two_is_cartesian_distance(
                rp in 0.0f64..500.0, tp in -360.0f64..360.0,
                rq in 0.0f64..500.0, tq in -360.0f64..360.0,
            ) {
                let d2 = polar_distance(rp, tp, rq, tq);
                let dc = Point::from_polar(rp, tp).distance(Point::from_polar(rq, tq));
                // Cancellation in the radicand costs up to ~sqrt(ulp · r²) ≈ 2e-5 cm for nearly
                // equal points 500 cm out; 1e-4 cm is a thousandth of the sensor's resolution.
                prop_assert!((d2 - dc).abs() < 1e-4, "eq2 {} vs cartesian {}", d2, dc);
            }

            /// The length is hypot's to within an ulp or two, at every scale, and never NaN for
            /// finite input.
            #[test]
            fn length_is_hypot(mx in -1.0f64..1.0, my in -1.0f64..1.0, ex in -300i32..300, ey in -300i32..300) {
                let (x, y) = (mx * 10f64.powi(ex), my * 10f64.powi(ey));
                let (ours, reference) = (length(x, y), x.hypot(y));
                prop_assert!((ours - reference).abs() <= 4.0 * f64::EPSILON * reference, "{x} {y}: {ours} vs {reference}");
            }
        }
    }
}
