//! The checks behind the fuzz targets (`fuzz/`), kept in the library so that `cargo test`
//! replays every saved crash and corpus file through exactly the same code
//! (`tests/fuzz_regressions.rs`) without cargo-fuzz, nightly flags or extra dependencies.
//!
//! Each check takes raw bytes — what libFuzzer hands a target and what a regression file holds —
//! and reads its parameters from them with [`Input`] (a few header bytes, then the payload), so a
//! saved input replays bit for bit. A check returns `Err` when an invariant does not hold; a
//! panic inside the core is the other kind of failure, caught by libFuzzer or by the test.
//! Not part of the public API: hidden from the docs, and only the fuzz crate and the tests use it.

mod cluster;
mod decode;
mod input;
mod recording;
mod scene;

use std::fmt;

pub use cluster::check_cluster;
pub use decode::check_decode;
pub use input::Input;
pub use recording::check_recording;
pub use scene::check_scene;

/// The fuzz targets, by name (the names of `fuzz/fuzz_targets/*.rs` and of the corpus folders).
pub const TARGETS: [&str; 4] = ["decode", "recording", "scene", "cluster"];

/// Runs the check of target `name` on `data`; `None` for an unknown target.
pub fn check(name: &str, data: &[u8]) -> Option<Result<(), Violation>> {
    Some(match name {
        "decode" => check_decode(data),
        "recording" => check_recording(data),
        "scene" => check_scene(data),
        "cluster" => check_cluster(data),
        _ => return None,
    })
}

/// An invariant that did not hold: which target's check and what was seen.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// The target whose check failed.
    pub target: &'static str,
    /// What was expected and what was found.
    pub what: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} check failed: {}", self.target, self.what)
    }
}

impl std::error::Error for Violation {}

/// `Err(Violation)` with a formatted message unless `cond` holds.
macro_rules! ensure {
    ($target:expr, $cond:expr, $($msg:tt)+) => {
        if !$cond {
            return Err($crate::Violation { target: $target, what: format!($($msg)+) });
        }
    };
}
pub(crate) use ensure;
