//! Speed figures of the core: `cargo bench` prints decode, clustering, live and render figures.
//!
//! The suite and its reproducible inputs live in the core (`sonarmap::bench`) so that the page's
//! `bench.html` measures the same work in the browser. No timing is asserted anywhere.
//! `cargo test --all-targets` also builds this file and runs it without `--bench`: it then only
//! checks that it starts.

use std::time::Instant;

fn main() {
    if !std::env::args().any(|a| a == "--bench") {
        println!("core benchmarks: run them with `cargo bench` (skipped under cargo test)");
        return;
    }
    println!("sonarmap core benchmarks, native (medians; compare ratios within one run)\n");
    let t0 = Instant::now();
    let now_ms = move || t0.elapsed().as_secs_f64() * 1e3;
    sonarmap::bench::run(&now_ms, sonarmap::bench::Size::Full, &mut |line| println!("{line}"));
}
