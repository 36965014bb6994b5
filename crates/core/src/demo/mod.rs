//! The built-in demo: one recorded-style sweep embedded in the binary, so the page shows a live
//! map on first open with no hardware, no upload and no network.
//!
//! The sweep (`demo-sweep.csv`, in the plain `angle,distance` dialect) was made by a simple
//! ray-cast of a desk scene with a 15° beam, range noise, dropouts and two spurious near
//! returns; its header comments describe the scene. It goes through the same decoder as any file.

use crate::log::Log;

/// The demo log's bytes.
pub const DEMO_SWEEP: &str = include_str!("demo-sweep.csv");

/// The name the demo is shown under.
pub const DEMO_NAME: &str = "built-in demo sweep";

/// The demo, decoded.
pub fn demo_log() -> Log {
    Log::from_bytes(DEMO_SWEEP.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn demo_decodes_cleanly() {
        let log = demo_log();
        assert_eq!(log.stats.bad, 0);
        assert_eq!(log.readings.len(), 181);
        assert!(log.particle_count() > 80);
    }
}
