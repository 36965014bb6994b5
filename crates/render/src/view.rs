//! The mapping between the sensor's frame (cm) and pixels, and the choice of grid spacing.
//!
//! The sensor sits at the bottom centre; 90° points up the screen. The view fits the half-disc
//! of the chosen maximum range into the canvas with margins for labels.

use sonarmap_core::geometry::Point;

/// How centimetres map to pixels for one frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct View {
    /// Canvas width in device pixels.
    pub width: u32,
    /// Canvas height in device pixels.
    pub height: u32,
    /// Device pixels per CSS pixel (sizes of marks and text scale with it).
    pub dpr: f32,
    /// Device pixels per centimetre.
    pub px_per_cm: f32,
    /// The sensor's position in device pixels.
    pub origin: (f32, f32),
    /// Range of the outermost ring, cm.
    pub max_range_cm: f64,
    /// Distance between range rings, cm.
    pub ring_step_cm: f64,
}

impl View {
    /// A view of `width` × `height` device pixels that shows ranges up to `max_range_cm`
    /// (rounded up to a whole number of rings).
    pub fn fit(width: u32, height: u32, dpr: f32, max_range_cm: f64) -> View {
        let dpr = if dpr.is_finite() && dpr > 0.0 { dpr } else { 1.0 };
        let (max_range_cm, ring_step_cm) = nice_range(max_range_cm);
        let side = 40.0 * dpr;
        let top = 24.0 * dpr;
        let bottom = 28.0 * dpr;
        let (w, h) = (width as f32, height as f32);
        let fit_w = (w - 2.0 * side) / (2.0 * max_range_cm as f32);
        let fit_h = (h - top - bottom) / max_range_cm as f32;
        let px_per_cm = fit_w.min(fit_h).max(1e-3);
        View { width, height, dpr, px_per_cm, origin: (w / 2.0, h - bottom), max_range_cm, ring_step_cm }
    }

    /// Where a point of the sensor's frame lands on the canvas.
    pub fn to_px(&self, p: Point) -> (f32, f32) {
        (self.origin.0 + p.x as f32 * self.px_per_cm, self.origin.1 - p.y as f32 * self.px_per_cm)
    }

    /// The point of the sensor's frame under a canvas pixel.
    pub fn to_cm(&self, x: f32, y: f32) -> Point {
        Point::new(f64::from((x - self.origin.0) / self.px_per_cm), f64::from((self.origin.1 - y) / self.px_per_cm))
    }
}

/// The user's zoom and pan on top of the fitted view: the map is scaled by `zoom` about the
/// fitted view's sensor, then moved so that the point `pan_cm` (sensor frame, cm) sits where
/// the sensor would.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ViewAdjust {
    /// Magnification, 1 = fitted.
    pub zoom: f64,
    /// The sensor-frame point shown at the fitted sensor position, cm.
    pub pan_cm: (f64, f64),
}

impl Default for ViewAdjust {
    fn default() -> Self {
        ViewAdjust { zoom: 1.0, pan_cm: (0.0, 0.0) }
    }
}

/// The zoom range offered: from a quarter to 200 times the fitted size.
pub const ZOOM_RANGE: (f64, f64) = (0.25, 200.0);

impl ViewAdjust {
    /// `base` with this zoom and pan applied.
    pub fn apply(&self, base: &View) -> View {
        let k = base.px_per_cm * self.zoom as f32;
        let origin = (base.origin.0 - self.pan_cm.0 as f32 * k, base.origin.1 + self.pan_cm.1 as f32 * k);
        View { px_per_cm: k, origin, ..*base }
    }

    /// Zooms by `factor` keeping the map point under the pixel `(x, y)` in place.
    pub fn zoom_at(&mut self, base: &View, factor: f64, x: f32, y: f32) {
        if !(factor.is_finite() && factor > 0.0) {
            return;
        }
        let before = self.apply(base).to_cm(x, y);
        self.zoom = (self.zoom * factor).clamp(ZOOM_RANGE.0, ZOOM_RANGE.1);
        let after = self.apply(base).to_cm(x, y);
        self.pan_cm.0 += before.x - after.x;
        self.pan_cm.1 += before.y - after.y;
    }

    /// Moves the map by `(dx, dy)` pixels (a drag).
    pub fn pan_by(&mut self, base: &View, dx: f32, dy: f32) {
        let k = f64::from(base.px_per_cm) * self.zoom;
        if k > 0.0 && dx.is_finite() && dy.is_finite() {
            self.pan_cm.0 -= f64::from(dx) / k;
            self.pan_cm.1 += f64::from(dy) / k;
        }
    }
}

/// Rounds a range up to a "nice" outer ring and picks a ring spacing giving 3–6 rings.
///
/// ```
/// assert_eq!(sonarmap_render::view::nice_range(178.0), (200.0, 50.0));
/// assert_eq!(sonarmap_render::view::nice_range(0.0), (50.0, 10.0));
/// ```
pub fn nice_range(range_cm: f64) -> (f64, f64) {
    let r = if range_cm.is_finite() && range_cm > 0.0 { range_cm.min(1e12) } else { 50.0 };
    // Steps of 1, 2, 2.5 and 5 × 10ⁿ, from 10 cm up, so there are always 3–5 rings however far
    // the points are (a map of x,y points in survey coordinates must not draw a million rings).
    let mut decade = 10.0;
    loop {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * decade;
            let rings = (r / step).ceil().max(3.0);
            if rings <= 5.0 {
                return (rings * step, step);
            }
        }
        decade *= 10.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_ranges() {
        assert_eq!(nice_range(30.0), (30.0, 10.0));
        assert_eq!(nice_range(45.0), (50.0, 10.0));
        assert_eq!(nice_range(90.0), (100.0, 20.0));
        assert_eq!(nice_range(250.0), (250.0, 50.0));
        assert_eq!(nice_range(401.0), (500.0, 100.0));
        assert_eq!(nice_range(f64::NAN), (50.0, 10.0));
        assert_eq!(nice_range(1e9), (1e9, 2e8));
        let (r, step) = nice_range(1e300);
        assert!(r / step <= 5.0 && r.is_finite());
    }

    #[test]
    fn zoom_keeps_the_point_under_the_cursor_and_pan_moves_the_map() {
        let base = View::fit(800, 500, 1.0, 200.0);
        let mut adj = ViewAdjust::default();
        assert_eq!(adj.apply(&base), base);
        let under = base.to_cm(300.0, 200.0);
        adj.zoom_at(&base, 2.0, 300.0, 200.0);
        let v = adj.apply(&base);
        let again = v.to_cm(300.0, 200.0);
        assert!((again.x - under.x).abs() < 1e-3 && (again.y - under.y).abs() < 1e-3);
        assert!((v.px_per_cm - 2.0 * base.px_per_cm).abs() < 1e-4);
        let (x0, y0) = v.to_px(Point::new(10.0, 10.0));
        adj.pan_by(&base, 15.0, -5.0);
        let (x1, y1) = adj.apply(&base).to_px(Point::new(10.0, 10.0));
        assert!((x1 - x0 - 15.0).abs() < 1e-3 && (y1 - y0 + 5.0).abs() < 1e-3);
        adj.zoom_at(&base, 1e9, 0.0, 0.0);
        assert_eq!(adj.zoom, ZOOM_RANGE.1);
    }

    #[test]
    fn round_trip_and_orientation() {
        let v = View::fit(800, 500, 2.0, 200.0);
        let (x, y) = v.to_px(Point::new(0.0, 100.0));
        assert_eq!(x, 400.0);
        assert!(y < v.origin.1);
        let back = v.to_cm(x, y);
        assert!((back.y - 100.0).abs() < 1e-3 && back.x.abs() < 1e-3);
        // The whole half-disc fits.
        let (l, _) = v.to_px(Point::new(-200.0, 0.0));
        let (_, t) = v.to_px(Point::new(0.0, 200.0));
        assert!(l >= 0.0 && t >= 0.0);
    }
}
