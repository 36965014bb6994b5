//! The map, drawn by the core into a tiny-skia [`Pixmap`].
//!
//! One function, [`Rasterizer::render`] (or [`render`] for a one-off image), draws every map the
//! product shows — the page's canvas, the CLI's images, the render tests — so they cannot drift
//! apart. A frame loop holds a [`Rasterizer`]: it keeps the tables a frame works out (see its
//! doc) for the next frame, so the steady state is fast. It draws, back to front: the polar
//! grid (range rings labelled in cm, bearing spokes every 30°), detection lines from the sensor to
//! each particle (as in the paper's figures), the particles (coloured by their shown cluster,
//! grey when their cluster is below the minimum weight), each shown cluster's centroid as a disc
//! whose area grows with its weight, with the weight written beside it where it falls on no other
//! label (`declutter`), and the sensor.
//!
//! Everything is drawn opaque over an opaque background, so the premultiplied pixmap is also
//! straight alpha; [`to_straight_rgba`] demultiplies anyway, so a future translucent background
//! stays correct on a canvas.
//!
//! The rasteriser's modules, one job each: `blend` (pixel arithmetic, and the one way a row of
//! coverage reaches the pixmap; `lanes`, its wasm SIMD), `wu` (thin lines), `fan` and `dense`
//! (detection lines, one by one or as a density), `disc` and `stamp` (discs, row by row or
//! stamped), `mask` (single discs from kept masks), `patch` (stamped opacity patches, for
//! `font`'s labels), `declutter` (which weight labels are written), `preview` (a whole frame
//! moved to another view), `stroke` (wide strokes and large discs) and `rasterizer` (the caches,
//! and which path draws each mark).

mod blend;
mod declutter;
mod disc;
mod fan;
pub mod font;
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod lanes;
mod mask;
mod patch;
mod preview;
mod rasterizer;
mod stamp;
mod stroke;
pub mod style;
pub mod svg;
#[cfg(test)]
mod testing;
pub mod view;
mod wu;

pub use fan::Ray;
pub use preview::reproject;
pub use rasterizer::Rasterizer;

use tiny_skia::Pixmap;

use font::Anchor;
use sonarmap_core::analysis::{Analysis, Group};
use sonarmap_core::cluster::Seen;
use sonarmap_core::geometry::Point;
pub use view::{View, ViewAdjust};

/// Which sweeps a map shows: the live view's persistence.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "keep", content = "sweeps")]
pub enum Persistence {
    /// Every sweep; the older ones faded.
    #[default]
    All,
    /// The latest `n` sweeps, fading with age.
    Last(u32),
    /// Only the sweep in progress (or the last one).
    Current,
}

impl Persistence {
    /// The opacity of a group `age` sweeps older than the newest, or `None` when it is hidden.
    pub fn opacity(self, age: usize) -> Option<f32> {
        match self {
            _ if age == 0 => Some(1.0),
            Persistence::Current => None,
            Persistence::Last(n) if age >= n as usize => None,
            Persistence::Last(n) => Some((1.0 - age as f32 / n as f32).max(0.2)),
            Persistence::All => Some(0.35),
        }
    }
}

/// Which optional layers to draw.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Layers {
    /// The raw particles.
    pub particles: bool,
    /// The detection lines from the sensor to each particle.
    pub lines: bool,
    /// Which sweeps to show.
    #[serde(default)]
    pub persistence: Persistence,
    /// The live sweep line's bearing, when a rig is streaming.
    #[serde(default)]
    pub sweep_angle: Option<f64>,
    /// The timeline's sweep (0-based group index): later sweeps are hidden and ages count from
    /// it. `None` follows the newest sweep.
    #[serde(default)]
    pub cursor: Option<usize>,
    /// A cluster to highlight (its sweep label and id): its particles are ringed.
    #[serde(skip)]
    pub highlight: Option<(sonarmap_core::analysis::SweepLabel, u32)>,
    /// The raw view ("before"): every particle in one neutral colour, no centroids.
    #[serde(default)]
    pub raw: bool,
    /// Explain mode: the newest shown sweep's clustering (by the sweep method, at the
    /// analysis's threshold) up to this step (see [`sonarmap_core::explain`]): placed particles in
    /// their clusters so far, the rest faint, the compared pair joined by a line; no centroids.
    #[serde(skip)]
    pub explain: Option<usize>,
    /// The beam view: draw the cone of [`Self::beam`], or of the live sweep line.
    #[serde(default)]
    pub beam_cone: bool,
    /// The cone of the particle hovered (drawn when [`Self::beam_cone`] is on).
    #[serde(skip)]
    pub beam: Option<Beam>,
}

/// The HC-SR04's beam, full width, degrees (its main lobe; the datasheet's "15 degree").
pub const BEAM_WIDTH_DEG: f64 = 15.0;

/// The sonar's beam at one bearing, drawn as a cone (why one object makes an arc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beam {
    /// The sensor's position, cm.
    pub origin: Point,
    /// The beam axis's world bearing, degrees.
    pub bearing_deg: f64,
    /// The beam's full width, degrees (the HC-SR04's main lobe is about 15°).
    pub width_deg: f64,
}

impl Default for Layers {
    fn default() -> Self {
        Layers {
            particles: true,
            lines: true,
            persistence: Persistence::All,
            sweep_angle: None,
            cursor: None,
            highlight: None,
            raw: false,
            explain: None,
            beam_cone: false,
            beam: None,
        }
    }
}

/// The groups `layers` shows, with their opacity, oldest first.
pub fn visible_groups<'a>(analysis: &'a Analysis, layers: &Layers) -> Vec<(&'a Group, f32)> {
    let groups = analysis.groups();
    let n = layers.cursor.map_or(groups.len(), |c| (c + 1).min(groups.len()));
    groups[..n].iter().enumerate().filter_map(|(i, g)| layers.persistence.opacity(n - 1 - i).map(|o| (g, o))).collect()
}

/// The outer range a map of `analysis` needs: its farthest particle plus a little room.
pub fn needed_range(analysis: &Analysis) -> f64 {
    analysis.reach_cm() * 1.05
}

/// The view that fits `analysis` into a `width` × `height` canvas at pixel ratio `dpr`: its
/// particles and the sensors that saw them, with a margin ([`View::fit_box`]); a map with no
/// particles yet shows the half-disc of 50 cm.
#[inline(never)]
pub fn fit_view(analysis: &Analysis, width: u32, height: u32, dpr: f32) -> View {
    match extent(analysis) {
        Some((lo, hi)) => View::fit_box(width, height, dpr, lo, hi, needed_range(analysis)),
        None => View::fit(width, height, dpr, needed_range(analysis)),
    }
}

/// The box holding every particle of `analysis` and its vantage points (the origin among
/// them), cm; `None` without particles. The particles' box is the analysis's, kept as it grows.
fn extent(analysis: &Analysis) -> Option<(Point, Point)> {
    let mut bx = analysis.bounds()?;
    for v in analysis.vantages() {
        sonarmap_core::geometry::widen_box(&mut bx, Point::new(v.x, v.y));
    }
    Some(bx)
}

/// Draws `analysis` into `pixmap` with `view` (whose size should match the pixmap's).
///
/// For one-off drawings (an exported image): it draws with a fresh [`Rasterizer`], whose caches
/// are dropped after the call. A frame loop should hold a [`Rasterizer`] and call
/// [`Rasterizer::render`] (the same pixels, without recomputing the caches every frame).
pub fn render(pixmap: &mut Pixmap, analysis: &Analysis, view: &View, layers: Layers) {
    Rasterizer::new().render(pixmap, analysis, view, layers);
}

/// The view of an exported map `width` × `height` px: marks and text scale with the size
/// (a 1200 px wide map is drawn at pixel ratio 1).
pub fn export_view(analysis: &Analysis, width: u32, height: u32) -> View {
    fit_view(analysis, width, height, (width as f32 / 1200.0).clamp(0.5, 8.0))
}

/// Largest exported map side, px: 8192² RGBA is 256 MiB.
pub const MAX_EXPORT_SIDE: u32 = 8192;

/// The map of `analysis` as a `width` × `height` pixmap (for PNG exports), or `None` for a size
/// that is zero or over [`MAX_EXPORT_SIDE`].
pub fn export_pixmap(analysis: &Analysis, width: u32, height: u32, layers: Layers) -> Option<Pixmap> {
    if width > MAX_EXPORT_SIDE || height > MAX_EXPORT_SIDE {
        return None;
    }
    let mut pm = Pixmap::new(width, height)?;
    render(&mut pm, analysis, &export_view(analysis, width, height), layers);
    Some(pm)
}

/// The map of `analysis` as an SVG document of `width` × `height` px.
pub fn export_svg(
    analysis: &Analysis,
    width: u32,
    height: u32,
    layers: Layers,
    title: &str,
    description: &str,
) -> String {
    svg::export(analysis, width, height, layers, title, description)
}

/// What a map is made of, in device pixels, back to front: the one description that both the
/// raster ([`Rasterizer::rasterize`]) and the vector ([`svg::to_svg`]) back ends draw, so they cannot differ.
#[derive(Clone, Debug, PartialEq)]
pub enum Mark {
    /// Polylines sharing one stroke.
    Lines {
        /// Each polyline's points.
        paths: Vec<Vec<(f32, f32)>>,
        /// Stroke colour.
        colour: [u8; 4],
        /// Opacity.
        alpha: f32,
        /// Stroke width, device px.
        width: f32,
    },
    /// Straight lines from one point (a vantage point's detection lines), each with its colour
    /// and opacity.
    Fan {
        /// Where every line starts.
        origin: (f32, f32),
        /// The lines.
        rays: Vec<Ray>,
        /// Stroke width, device px.
        width: f32,
    },
    /// Filled discs sharing one paint, maybe outlined.
    Discs {
        /// Centres.
        centres: Vec<(f32, f32)>,
        /// Radius, device px.
        radius: f32,
        /// Fill colour.
        colour: [u8; 4],
        /// Opacity of fill and outline.
        alpha: f32,
        /// Filled (false: outline only).
        filled: bool,
        /// Outline colour and width.
        outline: Option<([u8; 4], f32)>,
    },
    /// A label.
    Text {
        /// Anchor point (on the baseline).
        at: (f32, f32),
        /// The text.
        text: String,
        /// Cap height, device px.
        size: f32,
        /// Where the anchor sits.
        anchor: Anchor,
        /// Colour.
        colour: [u8; 4],
        /// Opacity.
        alpha: f32,
    },
}

/// The marks of a map of `analysis` in `view`.
pub fn marks(analysis: &Analysis, view: &View, layers: Layers) -> Vec<Mark> {
    marks_over(analysis, view, layers, Vec::new())
}

/// Like [`marks`], with `underlay` drawn over the grid and under everything else (a simulated
/// scene's true objects).
pub fn marks_over(analysis: &Analysis, view: &View, layers: Layers, underlay: Vec<Mark>) -> Vec<Mark> {
    let mut out = grid_marks(view);
    out.extend(underlay);
    let d = view.dpr;
    let visible = visible_groups(analysis, &layers);

    // No-echo readings: faint ticks at the rim, never particles.
    let ticks: Vec<Vec<(f32, f32)>> = visible
        .iter()
        .flat_map(|(g, _)| g.no_echo_bearings.iter().map(f64::from))
        .map(|b| {
            vec![
                view.to_px(Point::from_polar(view.max_range_cm * 0.97, b)),
                view.to_px(Point::from_polar(view.max_range_cm, b)),
            ]
        })
        .collect();
    if !ticks.is_empty() {
        out.push(Mark::Lines { paths: ticks, colour: style::HIDDEN, alpha: 0.6, width: d });
    }

    let origins: Vec<(f32, f32)> = analysis.vantages().iter().map(|v| view.to_px(Point::new(v.x, v.y))).collect();
    let t = analysis.params();
    let explained = layers.explain.and_then(|step| visible.last().map(|(g, _)| (*g, step, t)));
    let live_beam =
        layers.sweep_angle.map(|b| Beam { origin: Point::new(0.0, 0.0), bearing_deg: b, width_deg: BEAM_WIDTH_DEG });
    if let Some(beam) = layers.beam.or(live_beam).filter(|_| layers.beam_cone) {
        out.push(beam_mark(view, &beam));
    }
    let coloured_groups = colour_particles(view, analysis.seen(), &visible, explained, layers.raw);
    // The detection lines, one fan per vantage point (the last: the view's sensor), under all
    // the particles.
    if layers.lines {
        out.extend(detection_fans(view, &origins, &coloured_groups));
    }
    if layers.particles {
        // One mark per colour of each run of sweeps at one opacity (every old sweep with Sweeps =
        // all): coincident particles of the run, a wall seen sweep after sweep, are stamped once
        // by their count. Within such a run the particles are drawn colour by colour, not sweep by
        // sweep: the sweeps are alike faded, none is meant to be on top.
        for run in coloured_groups.chunk_by(|a, b| a.opacity == b.opacity) {
            for (colour, centres) in by_colour(run) {
                out.push(Mark::Discs {
                    centres,
                    radius: 2.2 * d,
                    colour,
                    alpha: run[0].opacity,
                    filled: true,
                    outline: None,
                });
            }
        }
    }

    if let Some((g, step, params)) = explained {
        // The particle placed, ringed, and the one it was compared with: the chain's last
        // member (not the one read before it when the bridge set some aside).
        if let Some(p) = g.particles.get(step) {
            let here = view.to_px(p.pos());
            let steps = sonarmap_core::explain::steps(&g.particles, &params, analysis.seen());
            if let Some(q) = steps.get(step).and_then(|s| s.previous).and_then(|k| g.particles.get(k)) {
                let paths = vec![vec![view.to_px(q.pos()), here]];
                out.push(Mark::Lines { paths, colour: style::SWEEP, alpha: 1.0, width: 2.0 * d });
            }
            out.push(Mark::Discs {
                centres: vec![here],
                radius: 6.0 * d,
                colour: style::SWEEP,
                alpha: 1.0,
                filled: false,
                outline: Some((style::SWEEP, 2.0 * d)),
            });
        }
    }
    let clustered = explained.is_none() && !layers.raw;
    if clustered {
        out.extend(centroid_marks(view, &visible));
    }
    // The weights over every centroid, where they do not fall on each other (declutter.rs).
    if clustered {
        declutter::label_marks(view, &visible, &mut out);
    }

    // The highlighted cluster: its members ringed, its centroid outlined boldly.
    if let Some((label, id)) = layers.highlight.filter(|_| !layers.raw) {
        out.extend(highlight_marks(view, &visible, label, id));
    }

    if let Some(b) = layers.sweep_angle {
        let end = view.to_px(Point::from_polar(view.max_range_cm, b));
        out.push(Mark::Lines { paths: vec![vec![view.origin, end]], colour: style::SWEEP, alpha: 0.8, width: 2.0 * d });
    }

    // The sensor at each vantage point; away from the origin, with a tick along its 90° (ahead).
    let posed = analysis.vantages().iter().any(|v| *v != sonarmap_core::pose::Pose::ORIGIN);
    if posed {
        let paths = analysis
            .vantages()
            .iter()
            .zip(&origins)
            .map(|(v, &(x, y))| {
                let ahead = Point::from_polar(12.0 * f64::from(d), v.heading_deg + 90.0);
                vec![(x, y), (x + ahead.x as f32, y - ahead.y as f32)]
            })
            .collect();
        out.push(Mark::Lines { paths, colour: style::INK, alpha: 1.0, width: 1.5 * d });
    }
    let centres = if origins.is_empty() { vec![view.origin] } else { origins };
    out.push(Mark::Discs { centres, radius: 4.0 * d, colour: style::INK, alpha: 1.0, filled: true, outline: None });
    out
}

/// Each shown cluster's centroid (their weights are written over them all: `declutter`): one
/// mark per colour and size of each run of sweeps at one opacity, as the particles, so that
/// the centroids of a run that coincide (a still scene's objects, found sweep after sweep: at
/// 100,000 particles in 553 sweeps, 6,913 centroids on 177 places) are drawn once by their count
/// (`mask`). Within such a run they are drawn colour by colour and size by size, not sweep by
/// sweep (the sweeps are alike faded, none is meant to be on top).
fn centroid_marks(view: &View, visible: &[(&Group, f32)]) -> Vec<Mark> {
    let d = view.dpr;
    let mut out = Vec::new();
    for run in visible.chunk_by(|a, b| a.1 == b.1) {
        let start = out.len();
        for &(g, opacity) in run {
            for c in g.clusters.iter().filter(|c| c.shown) {
                let (radius, colour) = (style::centroid_radius(c.weight) * d, style::cluster_colour(c.id));
                let at = view.to_px(c.centroid);
                let same = |m: &&mut Mark| matches!(m, Mark::Discs { radius: r, colour: k, .. } if *r == radius && *k == colour);
                match out[start..].iter_mut().rev().find(same) {
                    Some(Mark::Discs { centres, .. }) => centres.push(at),
                    _ => out.push(Mark::Discs {
                        centres: vec![at],
                        radius,
                        colour,
                        alpha: opacity,
                        filled: true,
                        outline: Some((style::INK, 1.5 * d)),
                    }),
                }
            }
        }
    }
    out
}

/// A visible group's particles where they land on the canvas, with their colours and vantage
/// points (each particle read once a frame: a hundred thousand of them are megabytes), and the
/// group's opacity.
struct Coloured {
    px: Vec<(f32, f32)>,
    colours: Vec<[u8; 4]>,
    vantages: Vec<u32>,
    opacity: f32,
}

/// Every visible particle's place and colour, group by group: its shown cluster's colour, or
/// grey (`raw`: all in the label colour); in the group `explained` (its clustering shown up to a
/// step, at a threshold), the clusters made so far.
fn colour_particles(
    view: &View,
    seen: Seen<'_>,
    visible: &[(&Group, f32)],
    explained: Option<(&Group, usize, sonarmap_core::cluster::Params)>,
    raw: bool,
) -> Vec<Coloured> {
    let mut coloured_groups = Vec::with_capacity(visible.len());
    for &(g, opacity) in visible {
        // Each particle's colour: its shown cluster's, or grey.
        let base = if raw { style::LABEL } else { style::HIDDEN };
        let mut colours = vec![base; g.particles.len()];
        match explained {
            Some((eg, step, params)) if std::ptr::eq(eg, g) => {
                for s in sonarmap_core::explain::steps(&g.particles, &params, seen).iter().take(step + 1) {
                    colours[s.index] = style::cluster_colour(s.cluster + 1);
                }
            }
            _ => {
                for c in g.clusters.iter().filter(|c| c.shown && !raw) {
                    for &m in &c.members {
                        if let Some(slot) = colours.get_mut(m as usize) {
                            *slot = style::cluster_colour(c.id);
                        }
                    }
                }
            }
        }
        let px = g.particles.iter().map(|p| view.to_px(p.pos())).collect();
        let vantages = g.particles.iter().map(|p| seen.vantage(p)).collect();
        coloured_groups.push(Coloured { px, colours, vantages, opacity });
    }
    coloured_groups
}

/// The detection lines of the coloured particles, one fan per vantage point at `origins` (the
/// last: the view's sensor, for particles of no known vantage point).
fn detection_fans(view: &View, origins: &[(f32, f32)], coloured_groups: &[Coloured]) -> Vec<Mark> {
    // Each fan's size first: a hundred thousand rays pushed one by one would be copied
    // over and over as their vector grows.
    let mut sizes = vec![0usize; origins.len() + 1];
    for g in coloured_groups {
        for &v in &g.vantages {
            sizes[(v as usize).min(origins.len())] += 1;
        }
    }
    let mut fans: Vec<Vec<Ray>> = sizes.into_iter().map(Vec::with_capacity).collect();
    for g in coloured_groups {
        let alpha = 0.28 * g.opacity;
        for ((&end, &colour), &v) in g.px.iter().zip(&g.colours).zip(&g.vantages) {
            let k = (v as usize).min(origins.len());
            fans[k].push(Ray { end, colour, alpha });
        }
    }
    let width = view.dpr;
    let fans = fans.into_iter().enumerate().filter(|(_, rays)| !rays.is_empty());
    fans.map(|(k, rays)| Mark::Fan { origin: origins.get(k).copied().unwrap_or(view.origin), rays, width }).collect()
}

/// The cluster `id` of the visible sweep `label`, highlighted: its members ringed, its centroid
/// outlined boldly (nothing if it is not shown).
fn highlight_marks(
    view: &View,
    visible: &[(&Group, f32)],
    label: sonarmap_core::analysis::SweepLabel,
    id: u32,
) -> Vec<Mark> {
    let d = view.dpr;
    let Some((g, c)) = visible
        .iter()
        .find(|(g, _)| g.sweep == label)
        .and_then(|(g, _)| g.clusters.iter().find(|c| c.id == id).map(|c| (g, c)))
    else {
        return Vec::new();
    };
    let centres = c.members.iter().map(|&m| view.to_px(g.particles[m as usize].pos())).collect();
    let r = style::centroid_radius(c.weight) * d + 4.0 * d;
    vec![
        Mark::Discs {
            centres,
            radius: 4.0 * d,
            colour: style::INK,
            alpha: 1.0,
            filled: false,
            outline: Some((style::INK, 1.5 * d)),
        },
        Mark::Discs {
            centres: vec![view.to_px(c.centroid)],
            radius: r,
            colour: style::INK,
            alpha: 1.0,
            filled: false,
            outline: Some((style::SWEEP, 2.5 * d)),
        },
    ]
}

/// A simulated scene's true objects, drawn faintly: round objects as circles, boxes and walls
/// as their outlines.
pub fn truth_marks(view: &View, objects: &[sonarmap_core::truth::TrueObject]) -> Vec<Mark> {
    use sonarmap_core::truth::Shape;
    let d = view.dpr;
    let mut lines = Vec::new();
    let mut out = Vec::new();
    for o in objects {
        match &o.shape {
            Shape::Round { centre, radius } => {
                let (x, y) = view.to_px(*centre);
                let (ex, _) = view.to_px(Point::new(centre.x + radius, centre.y));
                out.push(Mark::Discs {
                    centres: vec![(x, y)],
                    radius: (ex - x).abs().max(1.5 * d),
                    colour: style::TRUTH,
                    alpha: 0.4,
                    filled: false,
                    outline: Some((style::TRUTH, 2.0 * d)),
                });
            }
            Shape::Polygon(corners) => {
                let mut path: Vec<(f32, f32)> = corners.iter().map(|c| view.to_px(*c)).collect();
                if let Some(&first) = path.first() {
                    path.push(first);
                }
                lines.push(path);
            }
            Shape::Wall(a, b) => lines.push(vec![view.to_px(*a), view.to_px(*b)]),
        }
    }
    if !lines.is_empty() {
        out.insert(0, Mark::Lines { paths: lines, colour: style::TRUTH, alpha: 0.3, width: 3.0 * d });
    }
    out
}

/// The beam cone: its two edges out to the map's rim and the arc between them.
fn beam_mark(view: &View, beam: &Beam) -> Mark {
    let at = |r: f64, b: f64| {
        let rel = Point::from_polar(r, b);
        view.to_px(Point::new(beam.origin.x + rel.x, beam.origin.y + rel.y))
    };
    let (half, r) = (beam.width_deg / 2.0, view.max_range_cm);
    let mut outline = vec![at(0.0, 0.0)];
    let n = 24;
    for k in 0..=n {
        outline.push(at(r, beam.bearing_deg - half + beam.width_deg * k as f64 / n as f64));
    }
    outline.push(at(0.0, 0.0));
    Mark::Lines { paths: vec![outline], colour: style::SWEEP, alpha: 0.7, width: 1.5 * view.dpr }
}

/// Particle centres in one colour.
type Painted = ([u8; 4], Vec<(f32, f32)>);

/// Some groups' particle centres by colour, in the order the colours first appear (keeps marks
/// few and big).
fn by_colour(groups: &[Coloured]) -> Vec<Painted> {
    let mut out: Vec<Painted> = Vec::new();
    // The last colour's place: a sweep's particles come cluster by cluster, in runs of a colour.
    let mut last = 0;
    for group in groups {
        for (&at, &c) in group.px.iter().zip(&group.colours) {
            if out.get(last).map(|(k, _)| *k) != Some(c) {
                last = match out.iter().position(|(k, _)| *k == c) {
                    Some(i) => i,
                    None => {
                        out.push((c, Vec::new()));
                        out.len() - 1
                    }
                };
            }
            out[last].1.push(at);
        }
    }
    out
}

/// The polar grid: range rings labelled in cm and bearing spokes every 30°.
fn grid_marks(view: &View) -> Vec<Mark> {
    let d = view.dpr;
    let text = 10.0 * d;
    let rings = (view.max_range_cm / view.ring_step_cm).round() as usize;
    let mut paths: Vec<Vec<(f32, f32)>> = (1..=rings)
        .map(|k| (0..=180).map(|i| view.to_px(Point::from_polar(k as f64 * view.ring_step_cm, i as f64))).collect())
        .collect();
    for b in (0..=180).step_by(30) {
        paths.push(vec![view.origin, view.to_px(Point::from_polar(view.max_range_cm, b as f64))]);
    }
    let mut out = vec![Mark::Lines { paths, colour: style::GRID, alpha: 1.0, width: d }];
    let label = |at, text_s: String, anchor| Mark::Text {
        at,
        text: text_s,
        size: text,
        anchor,
        colour: style::LABEL,
        alpha: 1.0,
    };
    // On the side of the sensor with more of the map (a fitted view may put it off centre).
    let side = if view.origin.0 * 2.0 < view.width as f32 { 1.0 } else { -1.0 };
    // The rings are at least 70 px apart (view::rings_for): every one is labelled.
    for k in 1..=rings {
        let r = k as f64 * view.ring_step_cm;
        let (x, y) = view.to_px(Point::new(side * r, 0.0));
        let t = format!("{} cm", sonarmap_core::numfmt::fmt_num(r, 1));
        // A ring whose label would be cut by the canvas's edge goes unlabelled.
        let half = font::text_width(&t, text) / 2.0;
        if x >= half && x + half <= view.width as f32 {
            out.push(label((x, y + text + 6.0 * d), t, Anchor::Middle));
        }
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
        // Kept on the canvas: a view fitted to the data may end inside the outer ring.
        let t = format!("{b}°");
        let (w, h) = (view.width as f32, view.height as f32);
        let half = font::text_width(&t, text) / 2.0;
        let x = match anchor {
            Anchor::Start => x.min(w - 2.0 * half - 2.0 * d),
            Anchor::End => x.max(2.0 * half + 2.0 * d),
            Anchor::Middle => blend::within(x, half + 2.0 * d, (w - half - 2.0 * d).max(half + 2.0 * d)),
        };
        out.push(label((x, blend::within(baseline, text + 2.0 * d, (h - 2.0 * d).max(text + 2.0 * d))), t, anchor));
    }
    out
}

/// Copies `pixmap` as straight-alpha RGBA (what a canvas `ImageData` wants) into `out`.
pub fn to_straight_rgba(pixmap: &Pixmap, out: &mut Vec<u8>) {
    out.clear();
    // The map is opaque, and an opaque pixel is the same premultiplied or not: copy, then
    // demultiply only what is translucent.
    out.extend_from_slice(pixmap.data());
    for (px, p) in out.chunks_exact_mut(4).zip(pixmap.pixels()) {
        if p.alpha() != 255 {
            let c = p.demultiply();
            px.copy_from_slice(&[c.red(), c.green(), c.blue(), c.alpha()]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sonarmap_core::analysis::Scope;
    use sonarmap_core::cluster::Params;
    use sonarmap_core::log::Log;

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
        render(&mut pm, &a, &view, Layers { particles: true, lines: false, ..Layers::default() });
        let p = &a.groups()[0].particles[1];
        let (x, y) = view.to_px(p.pos());
        assert_eq!(pixel(&pm, x, y), style::HIDDEN);
    }

    #[test]
    fn layers_can_be_turned_off() {
        let a = analysis("10,60\n90,100\n", 2);
        let mut pm = Pixmap::new(400, 260).expect("size");
        let view = fit_view(&a, 400, 260, 1.0);
        render(&mut pm, &a, &view, Layers { particles: false, lines: false, ..Layers::default() });
        let (x, y) = view.to_px(a.groups()[0].particles[1].pos());
        assert_ne!(pixel(&pm, x, y), style::HIDDEN);
    }

    #[test]
    fn persistence_fades_and_hides_old_sweeps() {
        assert_eq!(Persistence::Current.opacity(0), Some(1.0));
        assert_eq!(Persistence::Current.opacity(1), None);
        assert_eq!(Persistence::Last(4).opacity(2), Some(0.5));
        assert_eq!(Persistence::Last(4).opacity(4), None);
        assert_eq!(Persistence::All.opacity(100), Some(0.35));
        // Two sweeps: with Current, the first sweep's particle is not drawn.
        let a = analysis("10,100\n20,100\n10,60\n", 1);
        assert_eq!(a.groups().len(), 2);
        let layers = Layers { lines: false, persistence: Persistence::Current, ..Layers::default() };
        assert_eq!(visible_groups(&a, &layers).len(), 1);
        let mut pm = Pixmap::new(400, 260).expect("size");
        let view = fit_view(&a, 400, 260, 1.0);
        render(&mut pm, &a, &view, layers);
        let (x, y) = view.to_px(a.groups()[0].particles[1].pos());
        assert_ne!(pixel(&pm, x, y), style::cluster_colour(2));
    }

    #[test]
    fn no_echo_ticks_and_the_sweep_line_are_drawn() {
        let a = analysis("80,0\n90,50\n", 1);
        let mut pm = Pixmap::new(400, 260).expect("size");
        let view = fit_view(&a, 400, 260, 1.0);
        render(&mut pm, &a, &view, Layers { sweep_angle: Some(45.0), ..Layers::default() });
        let (x, y) = view.to_px(Point::from_polar(view.max_range_cm * 0.985, 80.0));
        assert_ne!(pixel(&pm, x, y), style::BACKGROUND, "tick at the rim");
        let (x, y) = view.to_px(Point::from_polar(view.max_range_cm * 0.5, 45.0));
        assert_ne!(pixel(&pm, x, y), style::BACKGROUND, "sweep line");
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
