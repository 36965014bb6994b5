//! The suite's render cases alone, natively: `cargo run --release -p sonarmap-bench --example
//! frames [zoom|drag]` (the 100,000-particle frame in parts, and the page's map zoomed and panned,
//! each beside its floor, a `memcpy` of the pixmap; `zoom`: the page's map alone; `drag`: the Threshold dragged on it). For profiling
//! the frame (`perf record`). Timed in this thread's CPU time on 64-bit Linux (the machine is
//! shared: wall time counts other jobs' slices too), elsewhere in wall time.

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
