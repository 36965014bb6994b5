//! Geometry of the rig: polar readings, Cartesian points and the paper's particle distance.
//!
//! Convention (fixed for the whole crate): the sensor is at the origin, bearings are in degrees,
//! 0° points along +x (to the right), angles grow counter-clockwise, so 90° is +y (straight ahead).
//! Ranges and coordinates are in centimetres.
//!
//! The same bits natively and in the browser: the platform's maths functions differ between
//! glibc (the CLI) and Rust's port of musl's libm (wasm32), so none is called here. Sine and
//! cosine are [`sin_cos_deg`]'s own; `atan2` and `hypot` are the `libm` crate's (portable Rust,
//! the same code on every target); square roots are the CPU's, correctly rounded everywhere.

use serde::Serialize;

/// `(sin, cos)` of an angle in degrees, the same bits on every platform.
///
/// Why not `to_radians().sin_cos()`: sine and cosine come from the platform's maths library
/// (glibc natively, Rust's port of musl's in wasm), and the two differ in the last bit for 42 of
/// the 721 whole degrees from −360 to 360 (and 6 % of other angles), so the page and the CLI
/// would place the same reading a bit apart. Here the angle is reduced in degrees, exactly, to
/// within 45° of a multiple of 90°, and the rest is the Taylor series (to the 17th power, within
/// a fraction of an ulp there) in plain arithmetic, which every platform rounds alike. Multiples
/// of 90° come out exact (`sin 180° = 0`), and the result is within 2 ulp of the correctly
/// rounded value. A servo steps in whole degrees, so nearly every bearing is one of a few
/// hundred values: those are looked up in a table made once.
///
/// Why not the `libm` crate's `sin` and `cos`, as for `atan2` and `hypot` (which would also
/// give the same bits everywhere): the reduction here is exact in degrees, so multiples of 90°
/// come out exact and a servo's whole degrees hit the table, and the digest test below pins
/// these bits; a radian reduction of `deg.to_radians()` would round the angle first.
///
/// ```
/// use sonarmap_core::geometry::sin_cos_deg;
/// assert_eq!(sin_cos_deg(90.0), (1.0, 0.0));
/// assert_eq!(sin_cos_deg(180.0), (0.0, -1.0));
/// assert!((sin_cos_deg(30.0).0 - 0.5).abs() < 1e-15);
/// ```
pub fn sin_cos_deg(deg: f64) -> (f64, f64) {
    static TABLE: std::sync::OnceLock<Vec<(f64, f64)>> = std::sync::OnceLock::new();
    // (−0° is left to the computation: its sine is −0.)
    if deg.fract() == 0.0 && (-360.0..=360.0).contains(&deg) && !(deg == 0.0 && deg.is_sign_negative()) {
        let table = TABLE.get_or_init(|| (-360..=360).map(|d| sin_cos_deg_computed(f64::from(d))).collect());
        if let Some(&sc) = table.get((deg + 360.0) as usize) {
            return sc;
        }
    }
    sin_cos_deg_computed(deg)
}

/// `deg % 360.0`, exactly (the remainder by 360 is always a double), without the `%` operator.
///
/// Why: a float `%` is a call to `fmod`, whose general long division (with a 128-bit divide)
/// is 2 kB of the page's module; with a fixed divisor the exact remainder is a few
/// subtractions: take off the largest `360 · 2^k` that fits, then halve it, down to 360. Each
/// subtraction is exact (the two operands are within a factor of two: Sterbenz's lemma), so the
/// result is `%`'s to the bit, its sign (and a zero's sign) that of `deg`; NaN for NaN and the
/// infinities. An angle below 360° in size, nearly every one, is returned at once.
///
/// ```
/// use sonarmap_core::geometry::rem_360;
/// assert_eq!(rem_360(725.5), 5.5);
/// assert_eq!(rem_360(-370.0), -10.0);
/// assert_eq!(rem_360(1e300).to_bits(), (1e300f64 % 360.0).to_bits());
/// ```
pub fn rem_360(deg: f64) -> f64 {
    if !deg.is_finite() {
        return f64::NAN;
    }
    let mut r = deg.abs();
    if r < 360.0 {
        return deg;
    }
    let mut m = 360.0;
    while m * 2.0 <= r {
        m *= 2.0;
    }
    while r >= 360.0 {
        if r >= m {
            r -= m;
        }
        m *= 0.5;
    }
    if deg < 0.0 {
        -r
    } else {
        r
    }
}

/// Adding and subtracting this rounds a double below 2⁵¹ to a whole number (ties to even).
const ROUND_WHOLE: f64 = 6_755_399_441_055_744.0; // 2⁵² + 2⁵¹
/// π / 180, and the remainder the double leaves.
const RADIANS_PER_DEGREE: f64 = 0.017_453_292_519_943_295;
const RADIANS_PER_DEGREE_REST: f64 = 2.948_652_270_870_168_7e-19;

/// [`sin_cos_deg`] without the table.
fn sin_cos_deg_computed(deg: f64) -> (f64, f64) {
    // The remainder by 360 is exact, as is taking the nearest multiple of 90 off it (the two
    // are within a factor of two of each other: Sterbenz's lemma).
    let r = rem_360(deg);
    let k = (r / 90.0 + ROUND_WHOLE) - ROUND_WHOLE;
    let x = r - 90.0 * k;
    let t = x * RADIANS_PER_DEGREE + x * RADIANS_PER_DEGREE_REST;
    let (s, c) = sin_cos_small(t);
    // `0.0 - v` rather than `-v`, so that an exact zero comes out as +0.
    match (k as i64).rem_euclid(4) {
        0 => (s, c),
        1 => (c, 0.0 - s),
        2 => (0.0 - s, -c),
        _ => (-c, s),
    }
}

/// `(sin t, cos t)` for |t| ≤ π/4 (a little more is fine): Taylor series in `t²` by Horner's
/// rule. The first neglected terms, t¹⁹/19! and t¹⁸/18!, are below 10⁻¹⁷ there.
fn sin_cos_small(t: f64) -> (f64, f64) {
    // 1/n! for odd and even n, from the highest power down.
    const SIN: [f64; 8] = [
        1.0 / 355_687_428_096_000.0,
        -1.0 / 1_307_674_368_000.0,
        1.0 / 6_227_020_800.0,
        -1.0 / 39_916_800.0,
        1.0 / 362_880.0,
        -1.0 / 5_040.0,
        1.0 / 120.0,
        -1.0 / 6.0,
    ];
    const COS: [f64; 7] = [
        1.0 / 20_922_789_888_000.0,
        -1.0 / 87_178_291_200.0,
        1.0 / 479_001_600.0,
        -1.0 / 3_628_800.0,
        1.0 / 40_320.0,
        -1.0 / 720.0,
        1.0 / 24.0,
    ];
    let t2 = t * t;
    let horner = |coefficients: &[f64]| coefficients.iter().fold(0.0, |acc, &c| acc * t2 + c);
    // (At ±0 the sum would lose the sign of a zero.)
    let sin = if t == 0.0 { t } else { t + t * t2 * horner(&SIN) };
    // 1 − t²/2 rounded, and what that rounding lost added back with the smaller terms.
    let half = 0.5 * t2;
    let w = 1.0 - half;
    let cos = w + (((1.0 - w) - half) + t2 * t2 * horner(&COS));
    (sin, cos)
}

/// The length of `(dx, dy)`: the root of the sum of squares. A square root is correctly rounded
/// on every platform (unlike `hypot`, whose last bit differs between C libraries and Rust's
/// wasm maths), so the page and the CLI agree to the bit; it is also several times cheaper.
/// The `libm` crate's `hypot` (portable: the same bits on every platform) is kept for the
/// lengths whose squares would overflow or underflow.
///
/// ```
/// assert_eq!(sonarmap_core::geometry::length(3.0, 4.0), 5.0);
/// // Squares that would overflow still give the length.
/// assert!((sonarmap_core::geometry::length(3e200, 4e200) / 5e200 - 1.0).abs() < 1e-15);
/// ```
pub fn length(dx: f64, dy: f64) -> f64 {
    let s = dx * dx + dy * dy;
    if s.is_finite() && s > 1e-290 {
        s.sqrt()
    } else {
        libm::hypot(dx, dy)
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
    /// let p = sonarmap_core::geometry::Point::from_polar(10.0, 90.0);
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

    /// Bearing from the sensor in degrees, in `[0, 360)`; 0 for the origin itself. The
    /// arctangent is the `libm` crate's, so a point's bearing has the same bits natively and in
    /// the browser (the platforms' own `atan2`s differ in the last bit).
    pub fn bearing_deg(self) -> f64 {
        let b = libm::atan2(self.y, self.x).to_degrees();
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

/// Widens the box `(lo, hi)` to hold `p`: a plain comparison per side, so a NaN never widens it.
pub fn widen_box(bx: &mut (Point, Point), p: Point) {
    let (lo, hi) = bx;
    if p.x < lo.x {
        lo.x = p.x;
    }
    if p.x > hi.x {
        hi.x = p.x;
    }
    if p.y < lo.y {
        lo.y = p.y;
    }
    if p.y > hi.y {
        hi.y = p.y;
    }
}

/// The paper's equation (2): the distance between two detections given in polar form,
/// `d = sqrt(rp² + rq² − 2·rp·rq·cos(θp − θq))`.
///
/// It equals the Cartesian distance between the two points (the law of cosines); tiny negative
/// values of the radicand caused by rounding are clamped to zero.
///
/// ```
/// use sonarmap_core::geometry::polar_distance;
/// // Two detections 3 cm and 4 cm away, at right angles: 5 cm apart.
/// assert!((polar_distance(3.0, 0.0, 4.0, 90.0) - 5.0).abs() < 1e-12);
/// ```
pub fn polar_distance(rp: f64, theta_p_deg: f64, rq: f64, theta_q_deg: f64) -> f64 {
    let cos = sin_cos_deg(theta_p_deg - theta_q_deg).1;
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
            let (a, b) = (sin_cos_deg(d), sin_cos_deg_computed(d));
            assert_eq!((a.0.to_bits(), a.1.to_bits()), (b.0.to_bits(), b.1.to_bits()), "{d}");
        }
        assert!(sin_cos_deg(f64::NAN).0.is_nan() && sin_cos_deg(f64::INFINITY).1.is_nan());
        assert_eq!(sin_cos_deg(-0.0).0.to_bits(), (-0.0f64).to_bits());
    }

    /// The page and the CLI place readings alike: this digest of 200,001 angles' sines and
    /// cosines, bit for bit, is the same natively and in the browser (run there by
    /// `cargo test --target wasm32-unknown-unknown --lib`).
    #[test]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn the_same_bits_on_every_platform() {
        let mut digest = 0xcbf2_9ce4_8422_2325u64; // FNV-1a
        for k in -100_000i32..=100_000 {
            let (s, c) = sin_cos_deg(f64::from(k) * 0.0137 + 0.1);
            for v in [s.to_bits(), c.to_bits()] {
                digest = (digest ^ v).wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        assert_eq!(digest, 0x44a9_6d16_1a0f_f066, "digest {digest:#x}");
    }

    /// The functions taken from the `libm` crate give these bits natively and in the browser
    /// (where the platforms' own differ): bearings of points (every Cartesian particle's and
    /// every cluster's), the overflow-safe length, and the simulator's logarithm.
    #[test]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn the_portable_maths_gives_the_same_bits_everywhere() {
        let points = [
            Point::new(3.0, 4.0),
            Point::new(-12.5, 7.25),
            Point::new(100.0, -0.001),
            Point::new(-1e-3, -250.0),
            Point::new(57.3, 57.3),
            // glibc's atan2 gives this one's arctangent an ulp away from the libm crate's.
            Point::new(-387.91, -218.9),
        ];
        let bits: Vec<u64> = points.iter().map(|p| p.bearing_deg().to_bits()).collect();
        let want = [
            0x404a_90a7_31a6_1dc4u64, // 53.13010235415598°
            0x4062_bc5c_4c4b_81e7,
            0x4076_7ffd_a735_d021,
            0x4070_dfff_0faf_200d,
            0x4046_8000_0000_0000, // 45° exactly
            0x406a_2df6_3510_69c6,
        ];
        assert_eq!(bits, want, "bearings {bits:x?}");
        let mut digest = 0xcbf2_9ce4_8422_2325u64; // FNV-1a
        for k in 1..=20_000i32 {
            let v = f64::from(k) * 0.0371;
            let p = Point::from_polar(v * 3.0, v * 17.0);
            for b in [Point::new(p.x, p.y + 0.5).bearing_deg(), length(3e200 * v, 4e200), libm::log(v)] {
                digest = (digest ^ b.to_bits()).wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        assert_eq!(digest, 0xd26c_cbc6_3a6a_b987, "digest {digest:#x}");
    }

    #[test]
    fn right_angles_are_exact() {
        for k in -12i32..=12 {
            let (s, c) = sin_cos_deg(f64::from(k) * 90.0);
            let expected = [(0.0, 1.0), (1.0, 0.0), (0.0, -1.0), (-1.0, 0.0)][k.rem_euclid(4) as usize];
            assert_eq!((s, c), expected, "{}°", k * 90);
        }
        // Far out, the exact remainder by 360 keeps them exact.
        assert_eq!(sin_cos_deg(360.0 * 1e12 + 90.0), (1.0, 0.0));
        assert_eq!(sin_cos_deg(-1e300), sin_cos_deg_computed((-1e300f64) % 360.0));
    }

    /// The series within 2 ulp of the platform's sine and cosine (natively glibc's, within an
    /// ulp of the true value) where they are used, |t| ≤ π/4, and the quadrants exactly
    /// the series turned by right angles.
    #[test]
    fn close_to_the_platform_maths() {
        let ulps = |a: f64, b: f64| (a - b).abs() / (f64::EPSILON * b.abs().max(f64::MIN_POSITIVE));
        let mut worst = 0.0f64;
        for k in -100_000..=100_000 {
            let t = std::f64::consts::FRAC_PI_4 * f64::from(k) / 100_000.0;
            let (s, c) = sin_cos_small(t);
            let (rs, rc) = t.sin_cos();
            worst = worst.max(ulps(s, rs)).max(ulps(c, rc));
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
        for k in -4_500..=4_500 {
            let d = f64::from(k) / 100.0 + 1e-9;
            let (s, c) = sin_cos_deg(d);
            let (rs, rc) = d.to_radians().sin_cos();
            assert!(ulps(c, rc) <= 2.0 && (s - rs).abs() <= 2.0 * f64::EPSILON * rs.abs().max(1e-300), "{d}°");
            // The other quadrants, from the same series (`d ± 90k` is not always exact; whole
            // and half degrees are). At ±45° itself the series taken is either one's.
            let d = f64::from(k / 50) / 2.0;
            if d.abs() == 45.0 {
                continue;
            }
            let (s, c) = sin_cos_deg(d);
            let zero = |v: f64| if v == 0.0 { 0.0 } else { v };
            assert_eq!(sin_cos_deg(d + 90.0), (c, zero(-s)), "{d}° + 90°");
            assert_eq!(sin_cos_deg(d + 180.0), (zero(-s), -c), "{d}° + 180°");
            assert_eq!(sin_cos_deg(d - 90.0), (-c, s), "{d}° − 90°");
            assert_eq!(sin_cos_deg(d + 720.0), sin_cos_deg(d), "{d}° + 720°");
        }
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
            /// The remainder by 360 is `%`'s to the bit, at every scale and sign.
            #[test]
            fn rem_360_is_the_operators(m in -1.0f64..1.0, e in -1074i32..1024, bits in any::<u64>()) {
                for v in [m * 2f64.powi(e), f64::from_bits(bits), (m * 1e6).round(), m * 720.0] {
                    let (ours, theirs) = (rem_360(v), v % 360.0);
                    prop_assert!(ours.to_bits() == theirs.to_bits() || (ours.is_nan() && theirs.is_nan()), "{}", v);
                }
            }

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
