//! The 100 MB load of the e2e test (`tests/e2e/large.test.mjs`), natively and in parts: the
//! worker's share (decoding 256 KB slices into encoded batches, and clustering the sweeps each
//! finished ahead of the page) and the page's (absorbing the batches and the clustered sweeps
//! into a loading session, which clusters only the sweep open at each batch), beside the floor:
//! decoding the same bytes alone. `cargo run --release --example large [MB]`.

use std::time::Instant;

use sonarmap_core::ahead::ClusterAhead;
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::DecoderConfig;
use sonarmap_core::loader::Loader;
use sonarmap_state::session::Session;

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

    let t = Instant::now();
    let mut loader = Loader::new(DecoderConfig::default());
    for slice in text.as_bytes().chunks(256 * 1024) {
        if loader.push(slice).is_err() {
            return;
        }
        drop(loader.take_batch());
    }
    if loader.finish().is_err() {
        return;
    }
    drop(loader.take_batch());
    let floor = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let mut loader = Loader::new(DecoderConfig::default());
    let mut ahead = ClusterAhead::new(Params::default());
    let mut batches = Vec::new();
    let mut send = |batch: sonarmap_core::batch::Batch, ahead: &mut ClusterAhead, last: bool| {
        let bytes = batch.encode();
        if ahead.absorb_encoded(&bytes).is_err() {
            return;
        }
        if last {
            ahead.finish();
        }
        batches.push((bytes, ahead.take().encode()));
    };
    for slice in text.as_bytes().chunks(256 * 1024) {
        if loader.push(slice).is_err() {
            return;
        }
        send(loader.take_batch(), &mut ahead, false);
    }
    if loader.finish().is_err() {
        return;
    }
    send(loader.take_batch(), &mut ahead, true);
    let worker = t.elapsed().as_secs_f64();

    let t = Instant::now();
    let mut session = Session::loading("large.txt", Params::default());
    let mut slowest = 0.0f64;
    for (b, clustered) in &batches {
        let s = Instant::now();
        if session.absorb_encoded_ahead(b, clustered, size).is_err() {
            return;
        }
        slowest = slowest.max(s.elapsed().as_secs_f64());
    }
    let s = Instant::now();
    if session.finish_loading().is_err() {
        return;
    }
    let finish = s.elapsed().as_secs_f64();
    let page = t.elapsed().as_secs_f64();
    println!(
        "{:.1} MB, {} batches: floor (decoding alone) {:.2} s | worker {:.2} s | page {:.2} s (slowest batch {:.1} ms, finish {:.1} ms) | {} readings, sweeps clustered ahead / on the page {:?}",
        size / 1e6,
        batches.len(),
        floor,
        worker,
        page,
        slowest * 1e3,
        finish * 1e3,
        session.log().readings.len(),
        session.clustered_ahead()
    );
}
