//! The suite's register case alone, natively: `cargo run --release -p sonarmap-bench --example
//! register` (a stop's pose from 20 landmarks against a map of 20, issue 19's "under 10 ms in
//! wasm", beside its floor). For comparing builds on a shared machine: timed in this thread's CPU
//! time on 64-bit Linux (wall time counts other jobs' slices too), elsewhere in wall time.

use sonarmap_bench::clock::thread_cpu_ms as cpu_ms;

fn main() {
    sonarmap_bench::run_register(&cpu_ms, &mut |line| println!("{line}"));
}
