//! Speed figures of the core: `cargo bench` prints decode, clustering and render throughput.
//!
//! No timing is asserted anywhere; these are figures to record and compare within one run (the
//! machine is shared and noisy). Inputs are generated here, reproducibly (a fixed seed): sonar-like
//! sweeps of a room with walls and objects, range noise and no-echo gaps.
//! `cargo test --all-targets` also builds this file and runs it without `--bench`: it then only
//! checks that it starts.

use std::hint::black_box;
use std::time::{Duration, Instant};

use sonarmap::analysis::{Analysis, Scope};
use sonarmap::cluster::{self, Method, Params};
use sonarmap::geometry::Point;
use sonarmap::log::Log;
use sonarmap::reading::Particle;
use sonarmap::render::{self, Layers};

/// xorshift64*: small, fast, reproducible.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `sweeps` sweeps of 181 readings as `angle,distance` text: a room 400 × 300 cm seen from
/// random poses (the sensor frame moves), a few round objects, noise, 5 % no echo.
fn sonar_log(sweeps: usize, seed: u64) -> String {
    let mut rng = Rng(seed | 1);
    let mut out = String::from("angle,distance\n");
    for s in 0..sweeps {
        let base = 60.0 + 150.0 * rng.unit();
        let objects: Vec<(f64, f64)> = (0..4).map(|_| (180.0 * rng.unit(), 30.0 + 150.0 * rng.unit())).collect();
        for k in 0..=180 {
            let a = if s % 2 == 0 { k } else { 180 - k } as f64;
            let mut r = base + 40.0 * ((a / 30.0).sin());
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

/// `n` particles accumulated in one world frame: many sweeps from many poses.
fn accumulated(n: usize, seed: u64) -> Vec<Particle> {
    let mut rng = Rng(seed | 1);
    (0..n)
        .map(|i| {
            // Walls of a 2000 × 2000 cm area and clutter, 0.5 cm noise.
            let t = rng.unit();
            let p = match i % 5 {
                0 => Point::new(t * 2000.0, 0.0),
                1 => Point::new(t * 2000.0, 2000.0),
                2 => Point::new(0.0, t * 2000.0),
                3 => Point::new(2000.0, t * 2000.0),
                _ => Point::new(rng.unit() * 2000.0, rng.unit() * 2000.0),
            };
            let p = Point::new(p.x + (rng.unit() - 0.5), p.y + (rng.unit() - 0.5));
            Particle::from_point(p, 0, i, 0)
        })
        .collect()
}

/// Median of `runs` timings of `f`.
fn median(runs: usize, mut f: impl FnMut()) -> Duration {
    let mut t: Vec<Duration> = (0..runs)
        .map(|_| {
            let s = Instant::now();
            f();
            s.elapsed()
        })
        .collect();
    t.sort();
    t[t.len() / 2]
}

fn main() {
    if !std::env::args().any(|a| a == "--bench") {
        println!("core benchmarks: run them with `cargo bench` (skipped under cargo test)");
        return;
    }
    println!("sonarmap core benchmarks (medians; compare ratios within one run)\n");

    for sweeps in [100, 1000] {
        let text = sonar_log(sweeps, 7);
        let t = median(5, || {
            black_box(Log::from_bytes(black_box(text.as_bytes())));
        });
        let mb = text.len() as f64 / 1e6;
        println!("decode  {sweeps:>5} sweeps  {mb:>6.2} MB  {:>8.2} ms  {:>7.1} MB/s", ms(t), mb / t.as_secs_f64());
    }

    let log = Log::from_bytes(sonar_log(1000, 9).as_bytes());
    let sweep_params = Params::default();
    let analysis = Analysis::new(&log, Scope::PerSweep, sweep_params).expect("valid");
    let groups = analysis.groups().len();
    let t = median(5, || {
        for g in analysis.groups() {
            black_box(cluster::cluster(&g.particles, &sweep_params));
        }
    });
    println!(
        "sweep method  {groups} sweeps of ~172 particles: {:.2} µs per sweep",
        t.as_secs_f64() * 1e6 / groups as f64
    );

    for n in [10_000, 100_000, 1_000_000] {
        let ps = accumulated(n, 11);
        for threshold in [10.0, 20.0] {
            let p = Params::new(threshold, 1, Method::Linkage).expect("valid");
            let mut clusters = 0;
            let t = median(if n >= 1_000_000 { 3 } else { 5 }, || {
                clusters = cluster::cluster(black_box(&ps), &p).len();
            });
            println!(
                "linkage  {n:>9} particles  t={threshold:>4} cm  {:>9.2} ms  {:>6.1} ns/particle  {clusters} clusters",
                ms(t),
                t.as_secs_f64() * 1e9 / n as f64
            );
        }
    }

    let ps = accumulated(100_000, 13);
    let log = Log::from_points(ps.iter().map(|p| p.pos));
    let a = Analysis::new(&log, Scope::PerSweep, Params::new(10.0, 1, Method::Linkage).expect("valid")).expect("valid");
    let mut pm = tiny_skia::Pixmap::new(1200, 900).expect("size");
    let view = render::fit_view(&a, 1200, 900, 1.0);
    for (name, layers) in [
        ("particles + lines", Layers::default()),
        ("particles", Layers { particles: true, lines: false, ..Layers::default() }),
        ("centroids only", Layers { particles: false, lines: false, ..Layers::default() }),
    ] {
        let t = median(3, || render::render(&mut pm, &a, &view, layers));
        println!("render  1200x900, 100000 {name}, {} centroids: {:.2} ms", a.counts().shown, ms(t));
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}
