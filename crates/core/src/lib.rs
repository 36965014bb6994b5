//! # sonarmap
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
//!                            export (CSV, JSON) ◀─ analysis ─▶ render (tiny-skia Pixmap)
//! ```
//!
//! ## Modules, lowest first (a module uses only those above it)
//!
//! | module | holds |
//! |---|---|
//! | [`numfmt`] | number formatting shared by exports, recordings and labels |
//! | [`geometry`] | points, polar ↔ Cartesian, the paper's particle distance (eq. 2) |
//! | [`reading`] | readings (angle, maybe an echo) and particles |
//! | [`decode`] | the sans-IO push decoder: bytes in, records (or bad lines) out |
//! | [`recording`] | every byte a rig sent with its arrival time; the downloadable session log |
//! | [`batch`] | decoded records in a compact binary form (worker → page) |
//! | [`loader`] | a source decoded as it streams in, slice by slice, into batches |
//! | [`log`] | a decoded source (text or recording): readings or points, sweep marks, bad lines |
//! | [`sweep`] | splitting readings into servo sweeps at direction changes |
//! | [`pose`] | vantage points: where the rig stood; rig frame → world frame |
//! | [`cluster`] | the sweep and linkage methods, parameters, estimates |
//! | [`analysis`] | a log grouped by sweep and clustered; what the CLI and page share |
//! | [`explain`] | the sweep method one comparison at a time (the page's explain mode) |
//! | [`export`] | CSV and JSON of an analysis |
//! | [`render`] | the map drawn into a tiny-skia pixmap (grid, particles, lines, centroids, labels) |
//! | [`truth`] | ground truth: a simulated scene's objects against the clusters found |
//! | [`bench`](mod@bench) | the benchmark suite and its reproducible inputs (native and in the browser) |
//! | [`demo`] | the built-in demo sweep |
//! | [`sim`] | the simulated rig: a scene, an HC-SR04-like sensor model, a servo writing a dialect's bytes |
//! | [`session`] | what the page shows: a source, its analysis, the controls' values |
//! | [`settings`] | the page's settings as a query string (reloads, share links) |
//! | [`settings_query`] | reading them from a query string (its own module: see page/lib.rs) |
//! | [`session_file`] | data + settings + poses in one file that reopens to the same view |
//! | `fuzzing` (hidden) | the invariant checks of the fuzz targets (`fuzz/`), replayed by `cargo test` |
//! | `web` (wasm32 only) | the browser shell: the only code that touches the DOM and canvas (the page's module builds it in `page/`) |
//!
//! The native command-line tool (`src/main.rs`, `src/cli/`) is a thin user of the same core, so
//! the page and the CLI give identical results. Nothing here reads a clock or does I/O.

pub mod analysis;
pub mod batch;
pub mod cluster;
pub mod decode;
pub mod demo;
pub mod explain;
pub mod export;
pub mod geometry;
pub mod loader;
pub mod log;
pub mod numfmt;
pub mod pose;
pub mod reading;
pub mod recording;
pub mod sweep;
pub mod truth;
