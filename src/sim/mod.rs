//! The simulated rig: a scene, a sensor model and a servo that speak a real rig's byte stream.
//!
//! A teacher opens the page with no hardware and the map is alive; students see why the
//! threshold and the minimum weight matter (side-lobe ghosts, dropouts and spurious near returns
//! make the light clusters that the minimum weight hides; two cans 15 cm apart merge or separate
//! as the threshold moves). The simulator writes the bytes of a chosen dialect, which go through
//! the same decoder as a real rig's, so the demo exercises the real path.
//!
//! - [`scene`]: walls, boxes and round objects (JSON), the rig's path, ground truth;
//! - [`presets`]: named scenes for the page and the CLI;
//! - [`sonar`]: the HC-SR04-like sensor model (lobes, specular faces, noise), pure given a seed;
//! - [`rig`]: the servo sweeping back and forth, the clock, and the text of each dialect;
//! - [`rng`]: the seeded random numbers.
//!
//! Pure like the rest of the core: no clock (the settle time is a number the caller paces by),
//! no I/O. Uses [`crate::geometry`], [`crate::pose`] and [`crate::decode`] (for [`Dialect`]) only.
//!
//! ```
//! use sonarmap::decode::{DecoderConfig, Dialect};
//! use sonarmap::sim::{log_bytes, Scene};
//! let scene = Scene::preset("three-cans").expect("a preset");
//! let bytes = log_bytes(&scene, 2, Dialect::Sonarmap, 1).expect("a supported dialect");
//! let log = sonarmap::log::Log::from_bytes_with(&bytes, DecoderConfig::default());
//! assert_eq!((log.stats.bad, log.sweep_marks.len()), (0, 2));
//! ```

pub mod presets;
pub mod rig;
pub mod rng;
pub mod scene;
pub mod sonar;

use crate::decode::Dialect;
pub use presets::PRESETS;
pub use rig::{log_bytes, SimError, Simulator, Step, DIALECTS};
pub use rng::Rng;
pub use scene::{Object, Scene, SceneError, Truth, TruthKind};
pub use sonar::{Shapes, SonarConfig};

/// True when the simulator can write `dialect`.
pub fn writes(dialect: Dialect) -> bool {
    DIALECTS.contains(&dialect)
}
