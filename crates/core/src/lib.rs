//! # sonarmap-core
//!
//! Turns a rotating hobby sonar (an HC-SR04 on a servo) into a map of objects. Every reading is a
//! *detection particle* (range, bearing); the particles of a sweep are grouped into clusters when
//! they lie within a threshold of each other (the paper's equation 2), and each cluster's average
//! location is an object estimate whose *weight* (particle count) is its certainty.
//!
//! ## Data flow
//!
//! ```text
//! bytes ─decode─▶ records ─log─▶ readings ─sweep─▶ sweeps ─▶ particles ─cluster─▶ clusters
//!                                                                          │
//!                            export (CSV, JSON) ◀─ analysis ─▶ (sonarmap-render: the map)
//! ```
//!
//! ## Modules, lowest first (a module uses only those above it)
//!
//! | module | holds |
//! |---|---|
//! | [`find`] | substring search by plain comparison (the page's module leaves out core's two-way searcher) |
//! | [`numfmt`] | numbers as text both ways: the formatting of exports, recordings and labels, and the one float reader |
//! | [`pretty`] | any serializable value as pretty JSON, serde_json's bytes without serde_json (the page's JSON documents) |
//! | [`geometry`] | points, polar ↔ Cartesian, the paper's particle distance (eq. 2); maths with the same bits on every platform |
//! | [`reading`] | readings (angle, maybe an echo) and particles |
//! | [`store`] | the compact, lossless store of readings and points (8 bytes each) |
//! | [`pose`] | vantage points: where the rig stood; rig frame → world frame |
//! | [`register`] | where the rig stood, estimated from the sweeps: a stop's landmarks laid onto the map of the stops before it |
//! | [`truth`] | ground truth: a simulated scene's objects against the clusters found |
//! | [`decode`] | the sans-IO push decoder: bytes in, records (or bad lines) out |
//! | [`recording`] | every byte a rig sent with its arrival time; the downloadable session log |
//! | [`batch`] | decoded records in a compact binary form (worker → page) |
//! | [`log`] | a decoded source (text or recording): readings or points, sweep marks, bad lines |
//! | [`loader`] | a source decoded as it streams in, slice by slice, into batches |
//! | [`sweep`] | splitting readings into servo sweeps at direction changes |
//! | [`cluster`] | the sweep and linkage methods, parameters, estimates |
//! | [`demo`] | the built-in demo sweep |
//! | [`analysis`] | a log grouped by sweep and clustered; what the CLI and page share |
//! | [`explain`] | the sweep method one comparison at a time (the page's explain mode) |
//! | [`track`] | object memory across sweeps: stable ids, certainty carried forward, negative evidence, motion |
//! | [`mot`] | the CLEAR MOT measures (MOTA, identity switches) of tracked objects against the truth |
//! | [`export`] | CSV and JSON of an analysis |
//!
//! Inside a module with children the same holds between siblings (`decode::text` uses
//! `decode::config`, never the other way). The layers above this crate are crates of their own
//! (see ARCHITECTURE.md): `sonarmap-render` (the map drawn), `sonarmap-sim` (the simulated rig),
//! `sonarmap-state` (the page's session and settings), `sonarmap-web` (the browser shell).
//!
//! The native command-line tool (`src/main.rs`, `src/cli/`) is a thin user of the same core, so
//! the page and the CLI give identical results. Nothing here reads a clock or does I/O.

pub mod ahead;
pub mod analysis;
pub mod batch;
pub mod bearings;
pub mod calibrate;
pub mod cluster;
pub mod decode;
pub mod demo;
pub mod excerpt;
pub mod explain;
pub mod export;
pub mod find;
pub mod geometry;
pub mod json;
pub mod loader;
pub mod log;
pub mod mot;
pub mod numfmt;
pub mod pose;
pub mod pretty;
pub mod reading;
pub mod recording;
pub mod register;
pub mod store;
pub mod sweep;
pub mod track;
pub mod truth;

// The wasm32 tests (`cargo test --target wasm32-unknown-unknown --lib`) run in a headless
// browser, where the page runs: the bit-for-bit tests compare its results with the native ones.
#[cfg(all(test, target_arch = "wasm32"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);
