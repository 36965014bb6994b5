//! The sonarmap page's WebAssembly module: the web shell of `src/web` compiled over the
//! `sonarmap` core. The shell names the core as `crate::…`, so the core's modules are re-exported
//! here under their own names; the shell itself is the same source the `sonarmap` crate's
//! wasm-bindgen tests compile (its `web` feature, off here). Why a second crate: see the
//! workspace's Cargo.toml (per-crate opt-levels).
#![cfg(target_arch = "wasm32")]

// Every public module of the core (`bench` too when the feature is on), as `crate::session`, …
pub use sonarmap::*;

#[path = "../src/web/mod.rs"]
pub mod web;
