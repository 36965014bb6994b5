//! The suite's render cases alone, natively: `cargo run --release -p sonarmap-bench --example
//! frames [zoom|drag]` (the 100,000-particle frame in parts, and the page's map zoomed and panned,
//! each beside its floor, a `memcpy` of the pixmap; `zoom`: the page's map alone; `drag`: the Threshold dragged on it). For profiling
//! the frame (`perf record`). Timed in this thread's CPU time on 64-bit Linux (the machine is
//! shared: wall time counts other jobs' slices too), elsewhere in wall time.

use sonarmap_bench::clock::thread_cpu_ms as cpu_ms;

fn main() {
    let mut buffer = Vec::new();
    let mut floor = sonarmap_bench::Floor { name: "memcpy", blit: &mut sonarmap_bench::copy_floor(&mut buffer) };
    let zoom_only = std::env::args().any(|a| a == "zoom");
    let mut say = |line: String| println!("{line}");
    if std::env::args().any(|a| a == "drag") {
        sonarmap_bench::run_drag(&cpu_ms, &mut floor, &mut say);
    } else if zoom_only {
        sonarmap_bench::run_zoom(&cpu_ms, &mut floor, &mut say);
    } else {
        sonarmap_bench::run_render(&cpu_ms, &[100_000], &mut floor, &mut say);
    }
}
