//! The benchmark suite and its reproducible inputs, shared by `cargo bench` (native) and the
//! page's `bench.html` (wasm in the browser), so the two sets of figures measure the same work.
//!
//! Inputs are generated from a fixed seed: sonar-like sweeps of a room with walls and objects,
//! range noise and no-echo gaps (as text, for the decoder), and particles accumulated in one
//! world frame from many poses (walls and clutter, for linkage). The suite takes its clock from
//! the caller (the core reads no clock) and returns lines of figures; nothing is asserted — the
//! machine is shared and noisy, so compare ratios within one run.

pub mod clock;
pub mod floors;

use std::hint::black_box;

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::{self, Method, Params};
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::geometry::Point;
use sonarmap_core::log::Log;
use sonarmap_core::reading::Particle;
use sonarmap_render::{self as render, Layers};
use sonarmap_state::session::Session;

/// xorshift64*: small, fast, reproducible.
pub struct Rng(u64);

impl Rng {
    /// A generator; any seed (0 is made odd).
    pub fn new(seed: u64) -> Self {
        Rng(seed | 1)
    }

    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `sweeps` sweeps of 181 readings as `angle,distance` text: a room seen from random poses (the
/// walls' distance changes), four round objects per sweep, 1 cm noise, 5 % no echo.
pub fn sonar_log(sweeps: usize, seed: u64) -> String {
    let mut rng = Rng::new(seed);
    let mut out = String::from("angle,distance\n");
    for s in 0..sweeps {
        let base = 60.0 + 150.0 * rng.unit();
        let objects: Vec<(f64, f64)> = (0..4).map(|_| (180.0 * rng.unit(), 30.0 + 150.0 * rng.unit())).collect();
        for k in 0..=180 {
            let a = if s % 2 == 0 { k } else { 180 - k } as f64;
            // libm: the same inputs natively and in the benchmark page (the platforms differ).
            let mut r = base + 40.0 * libm::sin(a / 30.0);
            for &(oa, or) in &objects {
                if (a - oa).abs() < 8.0 {
                    r = r.min(or);
                }
            }
            r += (rng.unit() - 0.5) * 1.0;
            let d = if rng.unit() < 0.05 { 0.0 } else { (r * 10.0).round() / 10.0 };
            out.push_str(&format!("{a},{d}\n"));
        }
    }
    out
}

/// `n` particles accumulated in one world frame: the walls of a 20 × 20 m area seen from many
/// poses, and clutter, with 0.5 cm noise.
pub fn accumulated(n: usize, seed: u64) -> Vec<Particle> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|i| {
            let t = rng.unit();
            let p = match i % 5 {
                0 => Point::new(t * 2000.0, 0.0),
                1 => Point::new(t * 2000.0, 2000.0),
                2 => Point::new(0.0, t * 2000.0),
                3 => Point::new(2000.0, t * 2000.0),
                _ => Point::new(rng.unit() * 2000.0, rng.unit() * 2000.0),
            };
            let p = Point::new(p.x + (rng.unit() - 0.5), p.y + (rng.unit() - 0.5));
            Particle::new(p, i, 0)
        })
        .collect()
}

/// How much of the suite to run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Size {
    /// Up to 1M particles (the browser's page).
    Standard,
    /// Up to 4M particles (native).
    Full,
}

/// Median milliseconds of `runs` runs of `f`, timed with `now_ms`.
fn median_ms(now_ms: &dyn Fn() -> f64, runs: usize, mut f: impl FnMut()) -> f64 {
    let mut t: Vec<f64> = (0..runs.max(1))
        .map(|_| {
            let s = now_ms();
            f();
            now_ms() - s
        })
        .collect();
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

/// Runs the suite, timing with `now_ms` (a clock in ms); `say` gets each line of figures as it
/// is measured. The render cases' floor is a copy of the pixmap ([`copy_floor`]).
pub fn run(now_ms: &dyn Fn() -> f64, size: Size, say: &mut dyn FnMut(String)) {
    let mut buffer = Vec::new();
    run_with(now_ms, size, &mut Floor { name: "memcpy", blit: &mut copy_floor(&mut buffer) }, say);
}

/// [`run`] with the render cases' `floor` (the page's: `putImageData`).
pub fn run_with(now_ms: &dyn Fn() -> f64, size: Size, floor: &mut Floor, say: &mut dyn FnMut(String)) {
    let sizes: &[usize] = match size {
        Size::Standard => &[10_000, 100_000, 1_000_000],
        Size::Full => &[10_000, 100_000, 1_000_000, 4_000_000],
    };
    for sweeps in [100, 1000, 10_000] {
        let text = sonar_log(sweeps, 7);
        let t = median_ms(now_ms, 5, || {
            black_box(Log::from_bytes(black_box(text.as_bytes())));
        });
        let least = median_ms(now_ms, 5, || {
            black_box(floors::split_and_parse(black_box(&text)));
        });
        let mb = text.len() as f64 / 1e6;
        say(format!(
            "decode  {sweeps:>5} sweeps  {mb:>6.2} MB  {t:>8.2} ms  {:>7.1} MB/s  (floor, split and parse: {least:.2} ms; {:.2}x)",
            mb / (t / 1e3),
            t / least
        ));
    }

    let log = Log::from_bytes(sonar_log(1000, 9).as_bytes());
    let sweep_params = Params::default();
    if let Ok(analysis) = Analysis::new(&log, Scope::PerSweep, sweep_params) {
        let groups = analysis.groups().len();
        let t = median_ms(now_ms, 5, || {
            for g in analysis.groups() {
                black_box(cluster::cluster(&g.particles, &sweep_params));
            }
        });
        say(format!("sweep method  {groups} sweeps of ~172 particles: {:.2} µs per sweep", t * 1e3 / groups as f64));
    }
    // The sweep method over logs of 10k to 4M particles (each sweep on its own, as the page does).
    for &n in sizes {
        let log = Log::from_bytes(sonar_log(n.div_ceil(172), 21).as_bytes());
        let Ok(analysis) = Analysis::new(&log, Scope::PerSweep, sweep_params) else { continue };
        let particles: usize = analysis.groups().iter().map(|g| g.particles.len()).sum();
        let t = median_ms(now_ms, 3, || {
            for g in analysis.groups() {
                black_box(cluster::cluster(&g.particles, &sweep_params));
            }
        });
        let t_cm = sweep_params.threshold_cm();
        let least = median_ms(now_ms, 3, || {
            for g in analysis.groups() {
                black_box(floors::chain_pass(&g.particles, t_cm));
            }
        });
        say(format!(
            "sweep method  {particles:>9} particles  {:>6} sweeps  {t:>9.2} ms  {:>6.1} ns/particle  (floor, one compare a particle: {least:.2} ms; {:.1}x)",
            analysis.groups().len(),
            t * 1e6 / particles as f64,
            t / least
        ));
    }

    // A live rig with ~100,000 particles already in: each new reading re-clusters its sweep.
    let mut live = Session::live("bench", DecoderConfig::default(), Params::default());
    let history = sonar_log(600, 3);
    live.push_bytes(history.as_bytes(), 0.0);
    let particles = live.log().particle_count();
    let next = sonar_log(10, 4);
    let lines: Vec<&str> = next.lines().skip(1).collect();
    let start = now_ms();
    for (k, line) in lines.iter().enumerate() {
        live.push_bytes(format!("{line}\n").as_bytes(), 1.0 + k as f64);
    }
    let per = (now_ms() - start) * 1e3 / lines.len() as f64;
    let mut decoder = floors::warmed_decoder(history.as_bytes());
    let start = now_ms();
    for line in &lines {
        black_box(floors::decode_line(&mut decoder, format!("{line}\n").as_bytes()));
    }
    let least = (now_ms() - start) * 1e3 / lines.len() as f64;
    say(format!(
        "live   {particles} particles present: {per:.1} µs per new reading (incremental)  (floor, decoding it: {least:.2} µs; {:.0}x)",
        per / least.max(1e-3)
    ));

    for &n in sizes {
        let ps = accumulated(n, 11);
        for threshold in [10.0, 20.0] {
            let Ok(p) = Params::new(threshold, 1, Method::Linkage) else { continue };
            let mut clusters = 0;
            let runs = if n >= 1_000_000 { 3 } else { 5 };
            let t = median_ms(now_ms, runs, || {
                clusters = cluster::cluster(black_box(&ps), &p).len();
            });
            let least = median_ms(now_ms, runs, || {
                black_box(floors::sort_by_cell(black_box(&ps), threshold));
            });
            say(format!(
                "linkage  {n:>9} particles  t={threshold:>4} cm  {t:>9.2} ms  {:>6.1} ns/particle  {clusters} clusters  (floor, cells sorted: {least:.2} ms; {:.1}x)",
                t * 1e6 / n as f64,
                t / least
            ));
        }
    }

    run_register(now_ms, say);
    run_render(now_ms, sizes, floor, say);
}

/// A stop's pose from 20 landmarks against a map of 20 (issue 19's "under 10 ms in wasm"): the
/// same objects seen from a pose turned and shifted, each estimate off by ~1.5 cm. The floor is
/// the least any pair search does: every pair's distance in both sets, once.
pub fn run_register(now_ms: &dyn Fn() -> f64, say: &mut dyn FnMut(String)) {
    use sonarmap_core::pose::Pose;
    use sonarmap_core::register::{register, Landmark, Outcome, Settings};
    let mut rng = Rng::new(19);
    let mut map: Vec<Landmark> = Vec::new();
    while map.len() < 20 {
        let p = Point::new(400.0 * rng.unit() - 200.0, 300.0 * rng.unit() + 40.0);
        if map.iter().all(|l| l.pos.distance(p) >= 30.0) {
            map.push(Landmark { pos: p, weight: 10.0 + 30.0 * rng.unit() });
        }
    }
    let truth = Pose { x: 35.0, y: -20.0, heading_deg: 17.0 };
    let (s, c) = sonarmap_core::geometry::sin_cos_deg(truth.heading_deg);
    let stop: Vec<Landmark> = map
        .iter()
        .map(|l| {
            let (dx, dy) = (l.pos.x - truth.x, l.pos.y - truth.y);
            let jitter = Point::new(3.0 * rng.unit() - 1.5, 3.0 * rng.unit() - 1.5);
            Landmark { pos: Point::new(c * dx + s * dy + jitter.x, -s * dx + c * dy + jitter.y), weight: l.weight }
        })
        .collect();
    let settings = Settings::default();
    let mut outcome = None;
    let t = median_ms(now_ms, 5, || outcome = Some(register(black_box(&stop), black_box(&map), &[], &settings)));
    let least = median_ms(now_ms, 5, || {
        let pairs = |ls: &[Landmark]| -> f64 {
            let mut sum = 0.0;
            for (i, a) in ls.iter().enumerate() {
                for b in &ls[i + 1..] {
                    sum += a.pos.distance(b.pos);
                }
            }
            sum
        };
        black_box(pairs(black_box(&stop)) + pairs(black_box(&map)));
    });
    let placed = match outcome {
        Some(Outcome::Placed(f)) => format!(
            "placed {:.1} cm, {:.2}° off on {} landmarks",
            libm::hypot(f.pose.x - truth.x, f.pose.y - truth.y),
            (f.pose.heading_deg - truth.heading_deg).abs(),
            f.matches.len()
        ),
        other => format!("not placed: {other:?}"),
    };
    say(format!(
        "register  20 landmarks on a map of 20: {t:.3} ms, {placed}  (floor, every pair's distance: {least:.4} ms; {:.0}x)",
        t / least.max(1e-6)
    ));
}

/// The bound below any frame: one blit of a pixmap the frame's size onto the screen, and what
/// it is (the page's `putImageData` of an `ImageData` that size; natively, a `memcpy` of the
/// pixmap, the least a blit does).
pub struct Floor<'a> {
    /// What the blit is, for the printed line.
    pub name: &'a str,
    /// One blit of the pixmap.
    pub blit: &'a mut dyn FnMut(&tiny_skia::Pixmap),
}

impl Floor<'_> {
    /// Median ms of five blits of `pm`, after one untimed.
    fn time(&mut self, now_ms: &dyn Fn() -> f64, pm: &tiny_skia::Pixmap) -> f64 {
        (self.blit)(pm);
        median_ms(now_ms, 5, || (self.blit)(pm))
    }
}

/// A copy of the pixmap's bytes into `buffer` (a `memcpy`): the native floor (see [`Floor`]).
pub fn copy_floor(buffer: &mut Vec<u8>) -> impl FnMut(&tiny_skia::Pixmap) + '_ {
    move |pm| {
        buffer.clear();
        buffer.extend_from_slice(black_box(pm.data()));
        black_box(buffer.as_ptr());
    }
}

/// The suite's render cases of maps of `sizes` particles, with and without their lines (the
/// page's `bench.html?render` runs the 100,000 alone: the frame the targets describe), each
/// beside the `floor` (one blit of a pixmap that size) and its ratio to it; then the page's
/// map zoomed and panned ([`run_zoom`]).
pub fn run_render(now_ms: &dyn Fn() -> f64, sizes: &[usize], floor: &mut Floor, say: &mut dyn FnMut(String)) {
    // One rasteriser for every frame, as the page holds one: the steady state keeps its tables.
    let mut raster = render::Rasterizer::new();
    for &n in sizes {
        let ps = accumulated(n, 13);
        let log = Log::from_points(ps.iter().map(|p| p.pos()));
        // Minimum weight 5: at 100,000 particles about 1,000 centroids shown, as in the frame
        // the targets describe.
        let Ok(params) = Params::new(10.0, 5, Method::Linkage) else { return };
        let Ok(a) = Analysis::new(&log, Scope::PerSweep, params) else { return };
        let Some(mut pm) = tiny_skia::Pixmap::new(1200, 900) else { return };
        let view = render::fit_view(&a, 1200, 900, 1.0);
        let blit = floor.time(now_ms, &pm);
        say(format!("render  floor, {}, 1200x900: {blit:.2} ms", floor.name));
        for (name, layers) in [
            ("particles + lines", Layers::default()),
            ("particles", Layers { particles: true, lines: false, ..Layers::default() }),
            ("centroids only", Layers { particles: false, lines: false, ..Layers::default() }),
        ] {
            // Two frames first, untimed: the steady state a user pans in. The first frames of a
            // data set fill the rasteriser's per-view tables, and in the browser they also run
            // the engine's baseline code until the optimising compiler has taken over the hot
            // functions (natively the two figures agree).
            for _ in 0..2 {
                raster.render(&mut pm, &a, &view, layers);
            }
            let t = median_ms(now_ms, 5, || raster.render(&mut pm, &a, &view, layers));
            say(format!(
                "render  1200x900, {n} {name}, {} centroids: {t:.2} ms ({:.1}x the floor)",
                a.counts().shown,
                t / blit
            ));
        }
        if n == 100_000 {
            render_parts(now_ms, &mut raster, &mut pm, (&a, &view, Layers::default()), "100000 particles + lines", say);
        }
    }
    run_zoom(now_ms, floor, say);
}

/// The page's map of the zoom test (tests/e2e/zoom.test.mjs): a log of 553 sweeps of 181
/// echoes (100,093 particles), every sweep shown with its detection lines, on the page's canvas
/// (868 × 543 at a 1280 px wide window), zoomed and panned: every frame is of another view, so
/// nothing a view keeps is reused. Medians of 9 frames, beside the floor.
pub fn run_zoom(now_ms: &dyn Fn() -> f64, floor: &mut Floor, say: &mut dyn FnMut(String)) {
    let (w, h) = (868, 543);
    let Ok(mut session) = Session::open("zoom", zoom_log().as_bytes(), Params::default()) else { return };
    session.set_persistence(render::Persistence::All);
    let Some(mut pm) = tiny_skia::Pixmap::new(w, h) else { return };
    let mut raster = render::Rasterizer::new();
    let blit = floor.time(now_ms, &pm);
    let particles = session.log().particle_count();
    for (name, step) in [("zoomed", 0), ("panned", 1)] {
        let mut k = 0;
        let mut frame = || {
            k += 1;
            // In and out by turns about a point above the sensor, or round a circle.
            if step == 0 {
                let factor = if k % 8 < 4 { 1.07 } else { 1.0 / 1.07 };
                session.zoom_at(w, h, 1.0, factor, w as f32 * 0.5, h as f32 * 0.6);
            } else {
                let t = k as f32 * 0.4;
                session.pan_by(w, h, 1.0, 12.0 * t.cos(), 12.0 * t.sin());
            }
            session.render(&mut raster, &mut pm, 1.0);
        };
        for _ in 0..2 {
            frame();
        }
        let t = median_ms(now_ms, 9, &mut frame);
        say(format!(
            "render  {w}x{h}, the page's {particles} particles in {} sweeps + lines, {name}: {t:.2} ms \
             ({:.0} frames/s; floor {blit:.2} ms, {:.1}x)",
            session.sweep_count(),
            1e3 / t,
            t / blit
        ));
    }
    // The parts of the last view's frame (its marks as the session draws them, less a scene's).
    let view = session.view(w, h, 1.0);
    render_parts(now_ms, &mut raster, &mut pm, (session.analysis(), &view, session.layers()), "the page's map", say);
}

/// The Threshold slider dragged on the zoom test's map (tests/e2e/redraw.test.mjs's drag,
/// Sweeps = all): every frame re-clusters at the next of 33 thresholds from 1 to 100 cm and
/// draws through a [`sonarmap_state::session::Backdrop`], as the page does. Medians of the
/// frames (re-cluster and draw), beside the floor; then the parts of the last frame.
pub fn run_drag(now_ms: &dyn Fn() -> f64, floor: &mut Floor, say: &mut dyn FnMut(String)) {
    use sonarmap_state::session::{Backdrop, Choice};
    let (w, h) = (868, 543);
    let Ok(mut session) = Session::open("drag", zoom_log().as_bytes(), Params::default()) else { return };
    session.set_persistence(render::Persistence::All);
    let Some(mut pm) = tiny_skia::Pixmap::new(w, h) else { return };
    let (mut raster, mut backdrop) = (render::Rasterizer::new(), Backdrop::default());
    let blit = floor.time(now_ms, &pm);
    let mut k = 0u32;
    let mut frame = || {
        k += 1;
        let t = 1.0 + f64::from(k * 3 % 100);
        if session.choose(Choice::Threshold(t)).is_ok() && session.refresh().is_ok() {
            session.render_with(&mut raster, &mut backdrop, &mut pm, 1.0);
        }
    };
    for _ in 0..2 {
        frame();
    }
    let t = median_ms(now_ms, 15, &mut frame);
    say(format!(
        "render  {w}x{h}, the page's map, the Threshold dragged (Sweeps: all): {t:.2} ms a frame \
         ({:.0} frames/s; floor {blit:.2} ms, {:.1}x)",
        1e3 / t,
        t / blit
    ));
    let view = session.view(w, h, 1.0);
    render_parts(now_ms, &mut raster, &mut pm, (session.analysis(), &view, session.layers()), "the dragged map", say);
}

/// The zoom test's log: 553 sweeps up and down in 1° steps, walls at steps of the angle that
/// wobble from sweep to sweep (tests/e2e/redraw.test.mjs's).
pub fn zoom_log() -> String {
    let mut out = String::new();
    for s in 0..553u32 {
        for k in 0..=180u32 {
            let a = if s % 2 == 0 { k } else { 180 - k };
            let r = 60.0 + 25.0 * f64::from(a / 15) + f64::from((a * 7 + s * 3) % 11) * 0.8;
            out.push_str(&format!("{a},{r:.1}\n"));
        }
    }
    out
}

/// A frame's parts: building its marks, drawing them all, and each kind of mark on its own
/// (medians of 5), with `raster` (held across the frames, after two untimed ones); `what` names
/// the frame.
fn render_parts(
    now_ms: &dyn Fn() -> f64,
    raster: &mut render::Rasterizer,
    pm: &mut tiny_skia::Pixmap,
    (a, view, layers): (&Analysis, &render::View, Layers),
    what: &str,
    say: &mut dyn FnMut(String),
) {
    use render::Mark;
    let build = median_ms(now_ms, 5, || {
        black_box(render::marks(a, view, layers));
    });
    let marks = render::marks(a, view, layers);
    type Kind = (&'static str, fn(&Mark) -> bool);
    let kinds: [Kind; 5] = [
        ("fan", |m| matches!(m, Mark::Fan { .. })),
        ("particles", |m| matches!(m, Mark::Discs { outline: None, .. })),
        ("centroids", |m| matches!(m, Mark::Discs { outline: Some(_), .. })),
        ("labels", |m| matches!(m, Mark::Text { .. })),
        ("lines", |m| matches!(m, Mark::Lines { .. })),
    ];
    for _ in 0..2 {
        raster.rasterize(pm, &marks);
    }
    let all = median_ms(now_ms, 5, || raster.rasterize(pm, &marks));
    if std::env::var_os("INORDER").is_some() {
        let mut acc = [0.0f64; 5];
        for _ in 0..5 {
            for m in &marks {
                let s = now_ms();
                raster.rasterize_one(pm, m);
                let d = now_ms() - s;
                if let Some(i) = kinds.iter().position(|(_, is)| is(m)) {
                    acc[i] += d / 5.0;
                }
            }
        }
        say(format!("in order: {acc:.2?}"));
    }
    let mut line = format!("render parts  {what}: marks {build:.2} ms, rasterize {all:.2} (");
    for (name, is) in kinds {
        let t = median_ms(now_ms, 5, || {
            for m in marks.iter().filter(|m| is(m)) {
                raster.rasterize_one(pm, m);
            }
        });
        line.push_str(&format!("{}{name} {t:.2}", if name == "fan" { "" } else { ", " }));
    }
    say(line + ")");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_register_case_places_its_stop() {
        let t = std::cell::Cell::new(0.0);
        let clock = || {
            t.set(t.get() + 1.0);
            t.get()
        };
        let mut lines = Vec::new();
        run_register(&clock, &mut |l| lines.push(l));
        assert_eq!(lines.len(), 1);
        assert!(lines[0].contains("placed") && lines[0].contains("on 20 landmarks"), "{}", lines[0]);
    }

    #[test]
    fn the_inputs_are_reproducible_and_sonar_like() {
        assert_eq!(sonar_log(3, 5), sonar_log(3, 5));
        let log = Log::from_bytes(sonar_log(4, 5).as_bytes());
        assert_eq!((log.readings.len(), log.stats.bad), (4 * 181, 0));
        let a = Analysis::new(&log, Scope::PerSweep, Params::default()).expect("clusters");
        assert_eq!(a.groups().len(), 4);
        let ps = accumulated(1000, 2);
        assert_eq!(ps.len(), 1000);
        assert!(ps.iter().all(|p| (-1.0..=2001.0).contains(&p.pos().x) && (-1.0..=2001.0).contains(&p.pos().y)));
    }
}
