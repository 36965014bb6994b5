//! The bench's render case (1200×900, 100,000 particles, their lines, ~1,000 centroids), timed
//! in parts: `cargo run --release --example frame [runs]`. Medians of this thread's CPU time
//! (Linux); for profiling the frame. One `Rasterizer` draws every frame, as the page holds one,
//! and two untimed frames come first: the steady state (`FRESH=1`: the full frame through the
//! free `render`, a fresh one each frame).

/// A point in this thread's CPU time (`sonarmap_bench::clock`: the machine is shared, and wall
/// time counts other jobs' slices too).
#[derive(Clone, Copy)]
struct Instant(f64);

impl Instant {
    fn now() -> Instant {
        Instant(sonarmap_bench::clock::thread_cpu_ms())
    }

    fn elapsed(self) -> std::time::Duration {
        std::time::Duration::from_secs_f64(((Instant::now().0 - self.0) / 1e3).max(0.0))
    }
}

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::{Method, Params};
use sonarmap_core::log::Log;
use sonarmap_render::{self as render, Layers, Mark};

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn main() {
    let runs: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(15);
    let ps = sonarmap_bench::accumulated(100_000, 13);
    let log = Log::from_points(ps.iter().map(|p| p.pos()));
    let (Ok(params), Some(mut pm)) = (Params::new(10.0, 5, Method::Linkage), tiny_skia::Pixmap::new(1200, 900)) else {
        return;
    };
    let Ok(a) = Analysis::new(&log, Scope::PerSweep, params) else { return };
    let view = render::fit_view(&a, 1200, 900, 1.0);
    let mut raster = render::Rasterizer::new();
    // FRESH=1: the full frame through the free `render`, a fresh Rasterizer each frame (what a
    // caller that holds none pays).
    let fresh = std::env::var_os("FRESH").is_some();
    for (name, layers) in [
        ("particles + lines", Layers::default()),
        ("particles", Layers { particles: true, lines: false, ..Layers::default() }),
    ] {
        for _ in 0..2 {
            raster.render(&mut pm, &a, &view, layers);
        }
        let full = median(
            (0..runs)
                .map(|_| {
                    let t = Instant::now();
                    if fresh {
                        render::render(&mut pm, &a, &view, layers);
                    } else {
                        raster.render(&mut pm, &a, &view, layers);
                    }
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect(),
        );
        let build = median(
            (0..runs)
                .map(|_| {
                    let t = Instant::now();
                    std::hint::black_box(render::marks(&a, &view, layers));
                    t.elapsed().as_secs_f64() * 1e3
                })
                .collect(),
        );
        let marks = render::marks(&a, &view, layers);
        // Per kind: fan, many small discs, single discs, text, lines.
        let kind = |m: &Mark| match m {
            Mark::Fan { .. } => 0,
            Mark::Discs { centres, .. } if centres.len() > 1 => 1,
            Mark::Discs { .. } => 2,
            Mark::Text { .. } => 3,
            Mark::Lines { .. } => 4,
        };
        if let Some(n) = std::env::var("ONLY").ok().and_then(|k| k.parse::<usize>().ok()) {
            // Profiling one kind of mark: draw only those, many times.
            for _ in 0..runs * 10 {
                for m in marks.iter().filter(|m| kind(m) == n) {
                    raster.rasterize_one(&mut pm, m);
                }
            }
            return;
        }
        if std::env::var_os("SUMMARY").is_some() {
            summary(&marks);
        }
        let mut parts = [Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new()];
        for _ in 0..runs {
            let mut sums = [0.0; 6];
            let t = Instant::now();
            pm.fill(tiny_skia::Color::BLACK);
            sums[5] = t.elapsed().as_secs_f64() * 1e3;
            for m in &marks {
                let t = Instant::now();
                raster.rasterize_one(&mut pm, m);
                sums[kind(m)] += t.elapsed().as_secs_f64() * 1e3;
            }
            for (p, s) in parts.iter_mut().zip(sums) {
                p.push(s);
            }
        }
        let [fan, many, single, text, lines, fill] = parts.map(median);
        println!(
            "{name}: frame {full:.2} ms | marks {build:.2} | fill {fill:.2} fan {fan:.2} particles {many:.2} \
             centroids {single:.2} text {text:.2} lines {lines:.2}"
        );
    }
}

#[allow(dead_code)]
fn summary(marks: &[Mark]) {
    for m in marks {
        match m {
            Mark::Fan { origin, rays, width } => println!("fan {origin:?} {} rays w {width}", rays.len()),
            Mark::Discs { centres, radius, .. } if centres.len() > 1 => println!("discs {} r {radius}", centres.len()),
            Mark::Lines { paths, width, .. } => println!("lines {} w {width}", paths.len()),
            _ => {}
        }
    }
}
