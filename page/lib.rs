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

// Two core modules no other core module uses, and that the page runs at a walking pace (the
// simulated rig casts some 70 rays per reading at the servo's pace, tens of readings a second;
// session files are read and written on a click): compiled here, for size, instead of taken from
// the core, which is built for speed. They shadow the glob's; their tests run in the sonarmap
// crate (the same source). Saves 25 kB raw, 8 kB gzipped of the module.
#[path = "../src/session_file.rs"]
pub mod session_file;
#[path = "../src/sim/mod.rs"]
pub mod sim;

// Two more that run on a click (the export buttons): the CSV, JSON and SVG writers. The core
// uses `export` only for its row type, which the page's copy does not mix with the core's; the
// SVG writer is taken out of `render` alone (`render::svg`), the rest of `render` is the core's.
// Saves 9.5 kB raw, 3.4 kB gzipped (export) and 1.6 kB raw, 0.5 kB gzipped (svg).
#[path = "../src/export.rs"]
pub mod export;
#[doc(hidden)]
#[path = "../src/render/svg.rs"]
pub mod render_svg;
/// The core's `render`, but for its SVG writer, compiled here (see above).
pub mod render {
    pub use crate::render_svg as svg;
    pub use sonarmap::render::*;
}
// One more that no other core module uses: reading the settings from a query string (on a load
// and a session file's opening). Saves 1.6 kB raw, 1.2 kB gzipped.
#[path = "../src/settings_query.rs"]
pub mod settings_query;
