//! The suite's register case alone, natively: `cargo run --release -p sonarmap-bench --example
//! register` (a stop's pose from 20 landmarks against a map of 20, issue 19's "under 10 ms in
//! wasm", beside its floor). For comparing builds on a shared machine: timed in this thread's CPU
//! time on 64-bit Linux (wall time counts other jobs' slices too), elsewhere in wall time.

/// This thread's CPU time, ms, since an arbitrary start.
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
fn cpu_ms() -> f64 {
    #[repr(C)]
    struct Timespec {
        sec: i64,
        nsec: i64,
    }
    extern "C" {
        fn clock_gettime(clock: i32, ts: *mut Timespec) -> i32;
    }
    /// Linux's CLOCK_THREAD_CPUTIME_ID.
    const THREAD_CPU_TIME: i32 = 3;
    let mut ts = Timespec { sec: 0, nsec: 0 };
    // SAFETY: clock_gettime writes one timespec through a valid pointer.
    unsafe { clock_gettime(THREAD_CPU_TIME, &mut ts) };
    ts.sec as f64 * 1e3 + ts.nsec as f64 * 1e-6
}

/// Wall time, ms, since the first call.
#[cfg(not(all(target_os = "linux", target_pointer_width = "64")))]
fn cpu_ms() -> f64 {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed().as_secs_f64() * 1e3
}

fn main() {
    sonarmap_bench::run_register(&cpu_ms, &mut |line| println!("{line}"));
}
