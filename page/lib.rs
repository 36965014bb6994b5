//! The sonarmap page's WebAssembly module: the web shell of `src/web` compiled over the
//! `sonarmap` core. The shell names the core as `crate::…`, so the core's modules are re-exported
//! here under their own names; the shell itself is the same source the `sonarmap` crate's
//! wasm-bindgen tests compile (its `web` feature). Why a second crate: see the workspace's
//! Cargo.toml (per-crate opt-levels).
#![cfg(target_arch = "wasm32")]

#[cfg(feature = "bench")]
pub use sonarmap::bench;
pub use sonarmap::{
    analysis, batch, cluster, decode, demo, explain, export, geometry, loader, log, numfmt, pose, reading, recording,
    render, session, session_file, settings, sim, sweep, truth,
};

#[path = "../src/web/mod.rs"]
pub mod web;
