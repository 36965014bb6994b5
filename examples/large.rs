//! The 100 MB load of the e2e test (`tests/e2e/large.test.mjs`), natively and in parts: the
//! reader's share (decoding 256 KB slices into encoded batches), the clusterer's (making and
//! clustering the sweeps each batch finished, ahead of the page, and encoding them) and the
//! page's (absorbing the batches and appending the sweeps into a loading session), beside the
//! floor: decoding the same bytes alone. Each share is timed alone, as this thread's CPU time
//! too (Linux: `/proc/thread-self/stat`), which other work on the machine does not inflate; the
//! page's workers run the reader on one core and the clusterer beside the page on the other, so
//! the load's share is the larger of the reader and the clusterer with the page.
//! `cargo run --release --example large [MB]`.

use std::time::Instant;

use sonarmap_core::ahead::ClusterAhead;
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::loader::Loader;
use sonarmap_state::session::Session;

/// This thread's CPU time so far, seconds (0 where `/proc` does not say).
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/thread-self/stat").unwrap_or_default();
    // After the command's closing parenthesis: state is field 3, utime and stime 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = rest.split_whitespace().filter_map(|v| v.parse().ok()).collect();
    // Clock ticks: 100 a second on Linux. `rest` starts at field 3 (the state, not a number).
    f.get(10).zip(f.get(11)).map_or(0.0, |(u, s)| (u + s) / 100.0)
}

/// Runs `f`, returning what it gave with its wall and CPU seconds.
fn timed<T>(f: impl FnOnce() -> T) -> (T, f64, f64) {
    let (t, c) = (Instant::now(), cpu_s());
    let out = f();
    (out, t.elapsed().as_secs_f64(), cpu_s() - c)
}

fn main() {
    let mb: f64 = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(100.0);
    // Two sweeps (up and down, 1° steps) with two walls and no-echo gaps, then one bad line.
    let mut block = String::new();
    for dir in [1i32, -1] {
        for k in 0..=180 {
            let a = if dir > 0 { k } else { 180 - k };
            let r = if a < 40 {
                120 + a % 3
            } else if a > 100 && a < 140 {
                60 + a % 2
            } else {
                0
            };
            block.push_str(&format!("{a},{r}\n"));
        }
    }
    block.push_str("not a reading\n");
    let text = block.repeat((mb * 1e6 / block.len() as f64).ceil() as usize);
    let size = text.len() as f64;
    let slices = || text.as_bytes().chunks(256 * 1024);

    let (ok, floor, floor_cpu) = timed(|| {
        let mut loader = Loader::new(DecoderConfig::default());
        for slice in slices() {
            loader.push(slice).ok()?;
            drop(loader.take_batch());
        }
        loader.finish().ok()?;
        drop(loader.take_batch());
        Some(())
    });
    if ok.is_none() {
        return;
    }

    let (batches, reader, reader_cpu) = timed(|| {
        let mut loader = Loader::encoding(DecoderConfig::default());
        let mut batches = Vec::new();
        for slice in slices() {
            loader.push(slice).ok()?;
            batches.push(loader.take_encoded());
        }
        loader.finish().ok()?;
        batches.push(loader.take_encoded());
        Some(batches)
    });
    let Some(batches) = batches else { return };

    let (sweeps, clusterer, clusterer_cpu) = timed(|| {
        let mut ahead = ClusterAhead::new(Params::default());
        let mut sweeps = Vec::new();
        for (k, b) in batches.iter().enumerate() {
            ahead.absorb_encoded(b).ok()?;
            if k + 1 == batches.len() {
                ahead.finish();
            }
            sweeps.push(ahead.take().encode());
        }
        Some(sweeps)
    });
    let Some(sweeps) = sweeps else { return };

    let mut session = Session::loading("large.txt", Params::default());
    let mut slowest = 0.0f64;
    let (ok, page, page_cpu) = timed(|| {
        for (b, clustered) in batches.iter().zip(&sweeps) {
            let s = Instant::now();
            session.absorb_encoded_ahead(b, clustered, size).ok()?;
            slowest = slowest.max(s.elapsed().as_secs_f64());
        }
        session.finish_loading().ok()
    });
    if ok.is_none() {
        return;
    }
    let load_cpu = reader_cpu.max(clusterer_cpu + page_cpu);
    println!(
        "{:.1} MB, {} batches: floor (decoding alone) {floor:.2} s | reader {reader:.2} s | clusterer {clusterer:.2} s | page {page:.2} s (slowest batch {:.1} ms) | CPU s: floor {floor_cpu:.2}, reader {reader_cpu:.2}, clusterer {clusterer_cpu:.2}, page {page_cpu:.2}; on two cores max(reader, clusterer + page) = {load_cpu:.2} = {:.2}x the floor | on the wire: batches {:.1} MB, clustered sweeps {:.1} MB | {} readings, sweeps clustered ahead / on the page {:?}",
        size / 1e6,
        batches.len(),
        slowest * 1e3,
        load_cpu / floor_cpu.max(0.01),
        batches.iter().map(Vec::len).sum::<usize>() as f64 / 1e6,
        sweeps.iter().map(Vec::len).sum::<usize>() as f64 / 1e6,
        session.log().readings.len(),
        session.clustered_ahead()
    );
}
