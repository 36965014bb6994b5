//! The native examples' clock. The machine they compare builds on is shared, and wall time
//! counts other jobs' slices too, so on 64-bit Linux they read this thread's CPU time; elsewhere,
//! wall time. (The suite itself takes its clock from the caller: `performance.now` in the page.)

/// This thread's CPU time, ms, since an arbitrary start.
#[cfg(all(target_os = "linux", target_pointer_width = "64"))]
pub fn thread_cpu_ms() -> f64 {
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
pub fn thread_cpu_ms() -> f64 {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed().as_secs_f64() * 1e3
}
