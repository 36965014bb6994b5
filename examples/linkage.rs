//! The bench's linkage case (1,000,000 accumulated particles), timed in parts:
//! `cargo run --release --example linkage [runs] [n]`. Medians of wall time: the labels
//! (grid, joins, labelling) and the estimates made from them; for profiling clustering
//! (`ONLY=1`: the whole clustering call alone, `runs` times, for a profiler).

use std::hint::black_box;
use std::time::Instant;

use sonarmap_core::cluster::{self, estimate, linkage, Estimator, Method, Params};

fn median(mut t: Vec<f64>) -> f64 {
    t.sort_by(f64::total_cmp);
    t[t.len() / 2]
}

fn time(runs: usize, mut f: impl FnMut()) -> f64 {
    median(
        (0..runs)
            .map(|_| {
                let t = Instant::now();
                f();
                t.elapsed().as_secs_f64() * 1e3
            })
            .collect(),
    )
}

fn main() {
    let mut args = std::env::args().skip(1);
    let runs: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(7);
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(1_000_000);
    let ps = sonarmap_bench::accumulated(n, 11);
    let pts: Vec<_> = ps.iter().map(|p| p.pos()).collect();
    if std::env::var_os("ONLY").is_some() {
        // Profiling: the whole clustering call only, `runs` times.
        let Ok(params) = Params::new(10.0, 1, Method::Linkage) else { return };
        for _ in 0..runs {
            black_box(cluster::cluster(black_box(&ps), &params));
        }
        return;
    }
    for threshold in [10.0, 20.0] {
        let Ok(params) = Params::new(threshold, 1, Method::Linkage) else { return };
        let whole = time(runs, || {
            black_box(cluster::cluster(black_box(&ps), &params));
        });
        let labels_t = time(runs, || {
            black_box(linkage::linkage_labels(black_box(&pts), threshold));
        });
        let labels = linkage::linkage_labels(&pts, threshold);
        let est = time(runs, || {
            black_box(estimate::estimate(&ps, &labels, 1, Estimator::Mean, Default::default()));
        });
        println!("t={threshold:>4}: cluster {whole:.1} ms | labels {labels_t:.1} | estimate {est:.1}");
    }
}
