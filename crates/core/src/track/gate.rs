//! How far a detection may be from an object's predicted place and still be that object: a
//! gate that follows the sonar's uncertainty at that range and bearing.
//!
//! An HC-SR04 measures range well (its σ is a couple of centimetres) but not bearing: the echo
//! comes from anywhere in its beam of width W, so across the beam a detection is uncertain by
//! about `r · σ_θ`, which grows with range. A fixed distance gate would be too tight far away
//! and too loose close by; the Mahalanobis distance under the covariance below is the same test
//! at every range:
//!
//! - range σ_r = [`RANGE_SIGMA_CM`] + [`RANGE_SIGMA_FRACTION`] · r (the sensor's noise and the
//!   arc estimate's spread);
//! - bearing σ_θ = W / √12 (the echo uniform over the beam), cross-range σ_c = r · σ_θ (rad);
//! - the covariance is `diag(σ_r², σ_c²)` turned to the bearing from the vantage point.
//!
//! A detection is inside the gate when `d² = νᵀ S⁻¹ ν ≤` [`GATE_CHI2`], ν the innovation and
//! `S = P + R` the prediction's covariance plus the measurement's (χ² with 2 degrees of freedom
//! at 99 %: a true object is gated out about once in a hundred sweeps).

use super::filter::Cov2;
use crate::geometry::Point;

/// The range σ's fixed part, cm.
pub const RANGE_SIGMA_CM: f64 = 2.0;
/// The range σ's part proportional to range.
pub const RANGE_SIGMA_FRACTION: f64 = 0.01;
/// The gate: χ²₂ at 99 %.
pub const GATE_CHI2: f64 = 9.21;
/// The closest a detection is taken to be, cm (a cross-range σ of zero at the sensor would make
/// the covariance singular).
const MIN_RANGE_CM: f64 = 5.0;

/// The covariance of a detection at `p` seen from `origin` with a beam `beam_width_deg` wide.
pub fn measurement_cov(origin: Point, p: Point, beam_width_deg: f64) -> Cov2 {
    let (dx, dy) = (p.x - origin.x, p.y - origin.y);
    let r = crate::geometry::length(dx, dy).max(MIN_RANGE_CM);
    let (c, s) = (dx / r, dy / r);
    let (c, s) = if c.is_finite() && s.is_finite() && (c != 0.0 || s != 0.0) { (c, s) } else { (1.0, 0.0) };
    let sr = RANGE_SIGMA_CM + RANGE_SIGMA_FRACTION * r;
    let sc = r * beam_width_deg.to_radians() / 12f64.sqrt();
    let (vr, vc) = (sr * sr, sc * sc);
    // R = U diag(vr, vc) Uᵀ with U's columns the radial (c, s) and cross (−s, c) directions.
    Cov2 { a: vr * c * c + vc * s * s, b: (vr - vc) * c * s, d: vr * s * s + vc * c * c }
}

/// The squared Mahalanobis distance of `z` from `mean` under `cov`; infinite for a singular
/// covariance.
pub fn distance2(z: Point, mean: Point, cov: Cov2) -> f64 {
    cov.inverse().map_or(f64::INFINITY, |i| i.quad(z.x - mean.x, z.y - mean.y))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_range_grows_with_range_and_range_does_not() {
        let o = Point::new(0.0, 0.0);
        let near = measurement_cov(o, Point::new(0.0, 100.0), 15.0);
        let far = measurement_cov(o, Point::new(0.0, 300.0), 15.0);
        // Ahead (+y): x is across the beam, y along it.
        assert!((near.a.sqrt() - 100.0 * 15f64.to_radians() / 12f64.sqrt()).abs() < 1e-9);
        assert!((far.a / near.a - 9.0).abs() < 1e-9);
        assert!((near.d.sqrt() - 3.0).abs() < 1e-9 && (far.d.sqrt() - 5.0).abs() < 1e-9);
        // 10 cm across at 100 cm is inside the gate, 10 cm along is not.
        assert!(distance2(Point::new(10.0, 100.0), Point::new(0.0, 100.0), near) < GATE_CHI2);
        assert!(distance2(Point::new(0.0, 110.0), Point::new(0.0, 100.0), near) > GATE_CHI2);
        // The same turned to 45°: the same distances.
        let b = Point::from_polar(100.0, 45.0);
        let turned = measurement_cov(o, b, 15.0);
        let across = Point::new(b.x - 10.0 / 2f64.sqrt(), b.y + 10.0 / 2f64.sqrt());
        let d_turned = distance2(across, b, turned);
        let d_ahead = distance2(Point::new(10.0, 100.0), Point::new(0.0, 100.0), near);
        assert!((d_turned - d_ahead).abs() < 1e-9);
        assert!(measurement_cov(o, o, 15.0).det() > 0.0);
    }
}
