//! scratch
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
struct Count;
static NOW: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
unsafe impl GlobalAlloc for Count {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 { let n = NOW.fetch_add(l.size(), Relaxed) + l.size(); PEAK.fetch_max(n, Relaxed); System.alloc(l) }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) { NOW.fetch_sub(l.size(), Relaxed); System.dealloc(p, l) }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, s: usize) -> *mut u8 { if s > l.size() { let n = NOW.fetch_add(s - l.size(), Relaxed) + s - l.size(); PEAK.fetch_max(n, Relaxed);} else { NOW.fetch_sub(l.size() - s, Relaxed);} System.realloc(p, l, s) }
}
#[global_allocator]
static A: Count = Count;
fn mb(n: usize) -> String { format!("{:.1} MB", n as f64 / 1e6) }
fn main() {
    let bytes = std::fs::read("/tmp/sonarmap-large-measure.txt").unwrap();
    let base = NOW.load(Relaxed);
    let log = sonarmap_core::log::Log::from_bytes(&bytes);
    println!("log: now {} (readings store {}), peak {}", mb(NOW.load(Relaxed) - base), mb(log.heap_bytes()), mb(PEAK.load(Relaxed) - base));
    let a = sonarmap_core::analysis::Analysis::new(&log, sonarmap_core::analysis::Scope::PerSweep, Default::default()).unwrap();
    let g = a.groups();
    let parts: usize = g.iter().map(|g| g.particles.capacity() * 24).sum();
    let noe: usize = g.iter().map(|g| g.no_echo_bearings.capacity() * 8).sum();
    let cl: usize = g.iter().map(|g| g.clusters.capacity() * std::mem::size_of::<sonarmap_core::cluster::Cluster>()).sum();
    let mem: usize = g.iter().flat_map(|g| g.clusters.iter()).map(|c| c.members.capacity() * 4).sum();
    let ncl: usize = g.iter().map(|g| g.clusters.len()).sum();
    println!("analysis: now {} peak {}; groups {} x {} B; particles {}; no-echo {}; clusters {} ({} x {} B); members {}", mb(NOW.load(Relaxed) - base), mb(PEAK.load(Relaxed) - base), g.len(), std::mem::size_of::<sonarmap_core::analysis::Group>(), mb(parts), mb(noe), mb(cl), ncl, std::mem::size_of::<sonarmap_core::cluster::Cluster>(), mb(mem));
}
