//! The mapping between the sensor's frame (cm) and pixels, and the choice of grid spacing.
//!
//! 90° points up the screen. [`View::fit_box`] fits what is shown — the particles' bounding box
//! and the sensor — with a margin (a desk-sized log fills the map, not a sixteenth of it);
//! [`View::fit`] fits the half-disc of a range about a sensor at the bottom centre (a map with
//! nothing on it yet). The range rings' spacing follows the scale (about every 70 px, relabelled
//! when the user zooms: [`ViewAdjust::apply`]).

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
    /// A view of `width` × `height` device pixels that shows the half-disc of ranges up to
    /// `max_range_cm` about the sensor (a map with nothing on it yet).
    pub fn fit(width: u32, height: u32, dpr: f32, max_range_cm: f64) -> View {
        let r = if max_range_cm.is_finite() && max_range_cm > 0.0 { max_range_cm } else { 50.0 };
        View::fit_box(width, height, dpr, Point::new(-r, 0.0), Point::new(r, r), r)
    }

    /// A view of `width` × `height` device pixels that shows the box from `lo` to `hi` (cm,
    /// the sensor's frame; it should hold the sensor) with a margin, its farthest point at most
    /// `reach_cm` from the sensor (the outer ring).
    pub fn fit_box(width: u32, height: u32, dpr: f32, lo: Point, hi: Point, reach_cm: f64) -> View {
        let dpr = if dpr.is_finite() && dpr > 0.0 { dpr } else { 1.0 };
        let (w, h) = (width as f32, height as f32);
        let (side, top, bottom) = (40.0 * dpr, 24.0 * dpr, 28.0 * dpr);
        // At least 20 cm across, and a margin of 6 % of the larger side all round.
        let span = |a: f64, b: f64| if (b - a).is_finite() { (b - a).max(20.0) } else { 20.0 };
        let (bw, bh) = (span(lo.x, hi.x), span(lo.y, hi.y));
        let pad = 0.06 * bw.max(bh);
        let (bw, bh) = ((bw + 2.0 * pad) as f32, (bh + 2.0 * pad) as f32);
        let px_per_cm = ((w - 2.0 * side) / bw).min((h - top - bottom) / bh).max(1e-6);
        let (cx, cy) = (((lo.x + hi.x) / 2.0) as f32, ((lo.y + hi.y) / 2.0) as f32);
        let middle = (w / 2.0, top + (h - top - bottom) / 2.0);
        let origin = (middle.0 - cx * px_per_cm, middle.1 + cy * px_per_cm);
        let (max_range_cm, ring_step_cm) = rings_for(reach_cm, px_per_cm, dpr);
        View { width, height, dpr, px_per_cm, origin, max_range_cm, ring_step_cm }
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
    /// The rings are spaced for the zoomed scale (relabelled), out to the fitted outer ring.
    pub fn apply(&self, base: &View) -> View {
        if *self == ViewAdjust::default() {
            return *base;
        }
        let k = base.px_per_cm * self.zoom as f32;
        let origin = (base.origin.0 - self.pan_cm.0 as f32 * k, base.origin.1 + self.pan_cm.1 as f32 * k);
        let (max_range_cm, ring_step_cm) = rings_for(base.max_range_cm, k, base.dpr);
        View { px_per_cm: k, origin, max_range_cm, ring_step_cm, ..*base }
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

/// The outer ring and the ring spacing for data reaching `reach_cm` drawn at `px_per_cm`: the
/// smallest step of 1, 2, 2.5 or 5 × 10ⁿ cm at least 70 px apart (and at most 40 rings: a map
/// zoomed far in draws no thousand rings), the outer ring the first at or past the reach.
///
/// ```
/// // 100 cm across 500 px: rings every 20 cm (100 px), the outer one at 100 cm.
/// assert_eq!(sonarmap_render::view::rings_for(95.0, 5.0, 1.0), (100.0, 20.0));
/// ```
#[inline(never)]
pub fn rings_for(reach_cm: f64, px_per_cm: f32, dpr: f32) -> (f64, f64) {
    let reach = if reach_cm.is_finite() && reach_cm > 0.0 { reach_cm.min(1e12) } else { 50.0 };
    let k = if px_per_cm.is_finite() && px_per_cm > 0.0 { f64::from(px_per_cm) } else { 1.0 };
    let least = (70.0 * f64::from(dpr.max(0.1)) / k).max(reach / 40.0);
    let mut decade = 0.1;
    loop {
        for m in [1.0, 2.0, 2.5, 5.0] {
            let step = m * decade;
            if step >= least {
                return ((reach / step).ceil().max(1.0) * step, step);
            }
        }
        decade *= 10.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_step_with_the_scale() {
        // 1 px a cm: rings every 100 cm (70 px or more apart); 10 px a cm: every 10 cm.
        assert_eq!(rings_for(250.0, 1.0, 1.0), (300.0, 100.0));
        assert_eq!(rings_for(45.0, 10.0, 1.0), (50.0, 10.0));
        assert_eq!(rings_for(45.0, 10.0, 2.0), (60.0, 20.0), "twice the pixels on a high-DPI screen");
        assert_eq!(rings_for(f64::NAN, 1.0, 1.0), (100.0, 100.0));
        let (r, step) = rings_for(1e300, 1e-290, 1.0);
        assert!(r / step <= 40.0 && r.is_finite());
        let (r, step) = rings_for(1e9, 1e-6, 1.0);
        assert!(r >= 1e9 && r / step <= 40.0);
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

    /// Issue 17: a desk-sized log (every particle within 1 m) fills the map, not the half-disc
    /// of the rig's 400 cm; the rings step with the scale and relabel when zoomed.
    #[test]
    fn a_desk_sized_box_fills_the_map_and_rings_follow_the_scale() {
        let (lo, hi) = (Point::new(-40.0, 0.0), Point::new(60.0, 90.0));
        let v = View::fit_box(800, 500, 1.0, lo, hi, 95.0);
        let (l, t) = v.to_px(Point::new(lo.x, hi.y));
        let (r, b) = v.to_px(Point::new(hi.x, lo.y));
        assert!(l >= 0.0 && t >= 0.0 && r <= 800.0 && b <= 500.0, "inside: {l} {t} {r} {b}");
        // The box takes most of the map's height (the limiting side), with a margin.
        assert!((b - t) > 0.75 * 500.0 && (b - t) < 500.0, "{t}..{b}");
        assert!(v.ring_step_cm * f64::from(v.px_per_cm) >= 70.0);
        assert_eq!(v.max_range_cm % v.ring_step_cm, 0.0);
        assert!(v.max_range_cm >= 95.0 && v.max_range_cm < 95.0 + v.ring_step_cm);
        // Zoomed ten times: finer rings, still about 70 px or more apart.
        let adj = ViewAdjust { zoom: 10.0, pan_cm: (10.0, 40.0) };
        let z = adj.apply(&v);
        assert!(z.ring_step_cm < v.ring_step_cm, "{} vs {}", z.ring_step_cm, v.ring_step_cm);
        assert!(z.ring_step_cm * f64::from(z.px_per_cm) >= 70.0);
        // At most 40 rings however far in.
        let far = ViewAdjust { zoom: 200.0, pan_cm: (0.0, 0.0) }.apply(&View::fit_box(800, 500, 1.0, lo, hi, 5000.0));
        assert!(far.max_range_cm / far.ring_step_cm <= 40.0);
        // A box of one point is still a view.
        let dot = View::fit_box(300, 200, 2.0, Point::new(0.0, 0.0), Point::new(0.0, 0.0), 0.0);
        assert!(dot.px_per_cm.is_finite() && dot.px_per_cm > 0.0);
    }

    #[test]
    fn the_fitted_view_of_a_log_spans_its_particles() {
        use sonarmap_core::analysis::{Analysis, Scope};
        use sonarmap_core::cluster::Params;
        use sonarmap_core::log::Log;
        let mut text = String::new();
        for b in 60..=120 {
            text.push_str(&format!("{b},{}\n", 40 + (b % 7) * 5));
        }
        let a = Analysis::new(&Log::from_bytes(text.as_bytes()), Scope::PerSweep, Params::default()).expect("valid");
        let v = crate::fit_view(&a, 1000, 625, 1.0);
        let px: Vec<(f32, f32)> = a.groups()[0].particles.iter().map(|p| v.to_px(p.pos())).collect();
        let (x0, x1) = px.iter().fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (y0, y1) = px.iter().fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        assert!(x0 >= 0.0 && x1 <= 1000.0 && y0 >= 0.0 && y1 <= 625.0);
        assert!((x1 - x0) > 0.4 * 1000.0 && (y1 - y0) > 0.4 * 625.0, "{x0}..{x1} × {y0}..{y1}");
        // Tighter than the half-disc about the sensor that was fitted before.
        assert!(v.px_per_cm > 1.2 * View::fit(1000, 625, 1.0, crate::needed_range(&a)).px_per_cm);
        // The sensor is on the map too.
        let (sx, sy) = v.to_px(Point::new(0.0, 0.0));
        assert!((0.0..=1000.0).contains(&sx) && (0.0..=625.0).contains(&sy));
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
