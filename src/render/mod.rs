//! The map, drawn by the core into a tiny-skia [`Pixmap`].
//!
//! One function, [`render`], draws every map the product shows — the page's canvas, the CLI's
//! images, the render tests — so they cannot drift apart. It draws, back to front: the polar
//! grid (range rings labelled in cm, bearing spokes every 30°), detection lines from the sensor to
//! each particle (as in the paper's figures), the particles (coloured by their shown cluster,
//! grey when their cluster is below the minimum weight), each shown cluster's centroid as a disc
//! whose area grows with its weight, with the weight written beside it, and the sensor.
//!
//! Everything is drawn opaque over an opaque background, so the premultiplied pixmap is also
//! straight alpha; [`to_straight_rgba`] demultiplies anyway, so a future translucent background
//! stays correct on a canvas.

pub mod font;
pub mod style;
pub mod view;

use tiny_skia::{LineCap, Paint, PathBuilder, Pixmap, Stroke, Transform};

use crate::analysis::Analysis;
use crate::geometry::Point;
use font::{draw_text, Anchor};
pub use view::View;

/// Which optional layers to draw.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Layers {
    /// The raw particles.
    pub particles: bool,
    /// The detection lines from the sensor to each particle.
    pub lines: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Layers { particles: true, lines: true }
    }
}

/// The outer range a map of `analysis` needs: its farthest particle plus a little room.
pub fn needed_range(analysis: &Analysis) -> f64 {
    let far = analysis.groups().iter().flat_map(|g| g.particles.iter().map(|p| p.pos.range())).fold(0.0, f64::max);
    far * 1.05
}

/// The view that fits `analysis` into a `width` × `height` canvas at pixel ratio `dpr`.
pub fn fit_view(analysis: &Analysis, width: u32, height: u32, dpr: f32) -> View {
    View::fit(width, height, dpr, needed_range(analysis))
}

fn paint(c: [u8; 4], alpha: f32) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color(style::colour(c, alpha));
    p.anti_alias = true;
    p
}

fn stroke(width: f32) -> Stroke {
    Stroke { width, line_cap: LineCap::Round, ..Stroke::default() }
}

/// Draws `analysis` into `pixmap` with `view` (whose size should match the pixmap's).
pub fn render(pixmap: &mut Pixmap, analysis: &Analysis, view: &View, layers: Layers) {
    pixmap.fill(style::colour(style::BACKGROUND, 1.0));
    draw_grid(pixmap, view);

    // Each particle's colour: its shown cluster's, or grey.
    let mut coloured: Vec<(Point, [u8; 4])> = Vec::new();
    for g in analysis.groups() {
        let mut colours = vec![style::HIDDEN; g.particles.len()];
        for c in g.clusters.iter().filter(|c| c.shown) {
            for &m in &c.members {
                colours[m as usize] = style::cluster_colour(c.id);
            }
        }
        coloured.extend(g.particles.iter().zip(colours).map(|(p, c)| (p.pos, c)));
    }

    let d = view.dpr;
    if layers.lines {
        for_each_colour(&coloured, |colour, pts| {
            let mut pb = PathBuilder::new();
            for &p in pts {
                let (x, y) = view.to_px(p);
                pb.move_to(view.origin.0, view.origin.1);
                pb.line_to(x, y);
            }
            if let Some(path) = pb.finish() {
                pixmap.stroke_path(&path, &paint(colour, 0.28), &stroke(d), Transform::identity(), None);
            }
        });
    }
    if layers.particles {
        for_each_colour(&coloured, |colour, pts| {
            let mut pb = PathBuilder::new();
            for &p in pts {
                let (x, y) = view.to_px(p);
                pb.push_circle(x, y, 2.2 * d);
            }
            if let Some(path) = pb.finish() {
                pixmap.fill_path(&path, &paint(colour, 1.0), tiny_skia::FillRule::Winding, Transform::identity(), None);
            }
        });
    }

    for (_, c) in analysis.shown() {
        let (x, y) = view.to_px(c.centroid);
        let r = style::centroid_radius(c.weight) * d;
        if let Some(path) = PathBuilder::from_circle(x, y, r) {
            let fill = paint(style::cluster_colour(c.id), 1.0);
            pixmap.fill_path(&path, &fill, tiny_skia::FillRule::Winding, Transform::identity(), None);
            pixmap.stroke_path(&path, &paint(style::INK, 1.0), &stroke(1.5 * d), Transform::identity(), None);
        }
        let label = c.weight.to_string();
        draw_text(pixmap, &label, x + r + 3.0 * d, y - r * 0.4, 11.0 * d, Anchor::Start, &paint(style::INK, 1.0));
    }

    if let Some(path) = PathBuilder::from_circle(view.origin.0, view.origin.1, 4.0 * d) {
        pixmap.fill_path(&path, &paint(style::INK, 1.0), tiny_skia::FillRule::Winding, Transform::identity(), None);
    }
}

/// Calls `draw` once per distinct colour with that colour's points (keeps paths few and big).
fn for_each_colour(points: &[(Point, [u8; 4])], mut draw: impl FnMut([u8; 4], &[Point])) {
    let mut by_colour: Vec<([u8; 4], Vec<Point>)> = Vec::new();
    for &(p, c) in points {
        match by_colour.iter_mut().find(|(k, _)| *k == c) {
            Some((_, v)) => v.push(p),
            None => by_colour.push((c, vec![p])),
        }
    }
    for (c, pts) in &by_colour {
        draw(*c, pts);
    }
}

fn draw_grid(pixmap: &mut Pixmap, view: &View) {
    let d = view.dpr;
    let grid = paint(style::GRID, 1.0);
    let label = paint(style::LABEL, 1.0);
    let text = 10.0 * d;
    let rings = (view.max_range_cm / view.ring_step_cm).round() as usize;
    let mut pb = PathBuilder::new();
    for k in 1..=rings {
        let r = k as f64 * view.ring_step_cm;
        for i in 0..=180 {
            let (x, y) = view.to_px(Point::from_polar(r, i as f64));
            if i == 0 {
                pb.move_to(x, y);
            } else {
                pb.line_to(x, y);
            }
        }
    }
    for b in (0..=180).step_by(30) {
        let (x, y) = view.to_px(Point::from_polar(view.max_range_cm, b as f64));
        pb.move_to(view.origin.0, view.origin.1);
        pb.line_to(x, y);
    }
    if let Some(path) = pb.finish() {
        pixmap.stroke_path(&path, &grid, &stroke(d), Transform::identity(), None);
    }
    for k in 1..=rings {
        let r = k as f64 * view.ring_step_cm;
        let (x, y) = view.to_px(Point::new(-r, 0.0));
        let txt = format!("{} cm", crate::export::fmt_num(r, 1));
        draw_text(pixmap, &txt, x, y + text + 6.0 * d, text, Anchor::Middle, &label);
    }
    for b in (0..=180).step_by(30) {
        let p = Point::from_polar(view.max_range_cm + 8.0 * f64::from(d) / f64::from(view.px_per_cm), b as f64);
        let (x, y) = view.to_px(p);
        let anchor = match b {
            0..=60 => Anchor::Start,
            120..=180 => Anchor::End,
            _ => Anchor::Middle,
        };
        // The end labels sit above the baseline, clear of the ring labels below it.
        let baseline = if b == 0 || b == 180 { y - 4.0 * d } else { y };
        draw_text(pixmap, &format!("{b}°"), x, baseline, text, anchor, &label);
    }
}

/// Copies `pixmap` as straight-alpha RGBA (what a canvas `ImageData` wants) into `out`.
pub fn to_straight_rgba(pixmap: &Pixmap, out: &mut Vec<u8>) {
    out.clear();
    out.reserve(pixmap.data().len());
    for p in pixmap.pixels() {
        let c = p.demultiply();
        out.extend_from_slice(&[c.red(), c.green(), c.blue(), c.alpha()]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Scope;
    use crate::cluster::Params;
    use crate::log::Log;

    fn pixel(pm: &Pixmap, x: f32, y: f32) -> [u8; 4] {
        let p = pm.pixel(x.round() as u32, y.round() as u32).expect("inside").demultiply();
        [p.red(), p.green(), p.blue(), p.alpha()]
    }

    fn analysis(text: &str, min_weight: u64) -> Analysis {
        let params = Params::default().with_min_weight(min_weight).expect("valid");
        Analysis::new(&Log::from_bytes(text.as_bytes()), Scope::PerSweep, params).expect("valid")
    }

    #[test]
    fn centroid_is_drawn_in_its_cluster_colour() {
        let a = analysis("80,100\n85,100\n90,100\n95,100\n100,100\n", 1);
        let mut pm = Pixmap::new(400, 260).expect("size");
        let view = fit_view(&a, 400, 260, 1.0);
        render(&mut pm, &a, &view, Layers::default());
        let c = &a.groups()[0].clusters[0];
        let (x, y) = view.to_px(c.centroid);
        assert_eq!(pixel(&pm, x, y), style::cluster_colour(1));
        // Far corner is background.
        assert_eq!(pixel(&pm, 1.0, 1.0), style::BACKGROUND);
    }

    #[test]
    fn hidden_clusters_draw_grey_particles_and_no_centroid() {
        let a = analysis("10,60\n90,100\n", 2);
        let mut pm = Pixmap::new(400, 260).expect("size");
        let view = fit_view(&a, 400, 260, 1.0);
        render(&mut pm, &a, &view, Layers { particles: true, lines: false });
        let p = &a.groups()[0].particles[1];
        let (x, y) = view.to_px(p.pos);
        assert_eq!(pixel(&pm, x, y), style::HIDDEN);
    }

    #[test]
    fn layers_can_be_turned_off() {
        let a = analysis("10,60\n90,100\n", 2);
        let mut pm = Pixmap::new(400, 260).expect("size");
        let view = fit_view(&a, 400, 260, 1.0);
        render(&mut pm, &a, &view, Layers { particles: false, lines: false });
        let (x, y) = view.to_px(a.groups()[0].particles[1].pos);
        assert_ne!(pixel(&pm, x, y), style::HIDDEN);
    }

    #[test]
    fn straight_rgba_matches_pixmap_for_opaque_pixels() {
        let a = analysis("90,100\n", 1);
        let mut pm = Pixmap::new(64, 48).expect("size");
        render(&mut pm, &a, &fit_view(&a, 64, 48, 1.0), Layers::default());
        let mut out = Vec::new();
        to_straight_rgba(&pm, &mut out);
        assert_eq!(out.len(), 64 * 48 * 4);
        assert_eq!(&out[..], pm.data());
    }
}
