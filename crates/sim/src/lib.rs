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
//! - [`sonar_config`]: the sensor's settings, their defaults, JSON form and checks;
//! - [`sonar`]: the HC-SR04-like sensor model (lobes, specular faces, noise), pure given a seed;
//! - [`rig`]: the servo sweeping back and forth, the clock, and the text of each dialect;
//! - [`plain`]: a scene's surfaces as plain lines, for the firmware-in-the-loop harness (C);
//! - [`rng`]: the seeded random numbers;
//! - [`walk`]: objects walking a path at a speed (the ground truth per reading);
//! - [`wire`]: a scene as flat numbers (the page's objects worker reads its JSON for the page).
//!
//! Pure like the rest of the core: no clock (the settle time is a number the caller paces by),
//! no I/O. Uses [`sonarmap_core::geometry`], [`sonarmap_core::pose`], [`sonarmap_core::truth`] (the
//! scene's true objects) and [`sonarmap_core::decode`] (for [`Dialect`]) only, and the `libm`
//! crate for its logarithm (the noise) and `hypot` (a box's size), so that a seed gives the same bytes natively and in
//! the browser.
//!
//! ```
//! use sonarmap_core::decode::{DecoderConfig, Dialect};
//! use sonarmap_sim::{log_bytes, Scene};
//! let scene = Scene::preset("three-cans").expect("a preset");
//! let bytes = log_bytes(&scene, 2, Dialect::Sonarmap, 1).expect("a supported dialect");
//! let log = sonarmap_core::log::Log::from_bytes_with(&bytes, DecoderConfig::default());
//! assert_eq!((log.stats.bad, log.sweep_marks.len()), (0, 2));
//! ```

pub mod edit;
pub mod plain;
pub mod presets;
pub mod rig;
pub mod rng;
pub mod scene;
pub mod sonar;
pub mod sonar_config;
pub mod tours;
pub mod walk;
pub mod wire;

// The wasm32 tests (`cargo test --target wasm32-unknown-unknown --lib`) run in a headless
// browser, where the page runs: the bit-for-bit tests compare its results with the native ones.
#[cfg(all(test, target_arch = "wasm32"))]
wasm_bindgen_test::wasm_bindgen_test_configure!(run_in_browser);

pub use edit::NewObject;
pub use presets::{MOVING_PRESETS, PRESETS};
pub use rig::{log_bytes, SimError, Simulator, Step, DIALECTS};
pub use rng::Rng;
pub use scene::{Announce, Object, Scene, SceneError, Truth, TruthKind};
pub use sonar::Shapes;
pub use sonar_config::{SonarConfig, SonarError};
use sonarmap_core::decode::Dialect;
pub use tours::TOURS;

/// True when the simulator can write `dialect`.
pub fn writes(dialect: Dialect) -> bool {
    DIALECTS.contains(&dialect)
}

/// The ground truth and the estimators on every preset (the classroom's claims, checked).
#[cfg(test)]
mod estimate_tests {
    use super::*;
    use sonarmap_core::analysis::{Analysis, Scope};
    use sonarmap_core::cluster::{Estimator, Params};
    use sonarmap_core::decode::{DecoderConfig, Dialect};
    use sonarmap_core::log::Log;

    /// Bound on the error of a found object's best estimate, cm. Errors are measured to the
    /// outline, so an object's size does not count; the sonar's σ is ≤ 1.5 cm at 4 m and the
    /// mean falls ≈ 2 cm inside its arc. The bound is set by occlusion: an object half hidden
    /// behind another shows only the end of its arc, whose middle is off the object's bearing
    /// (two-close's far can, at 114 cm, shows 89–92.5° of its 74–92.5° arc: 12 cm off).
    const FOUND_WITHIN_CM: f64 = 15.0;

    #[test]
    fn every_object_is_found_and_the_arc_estimate_beats_the_mean() {
        for &name in PRESETS {
            let scene = Scene::preset(name).expect("a preset");
            let sweeps = if scene.poses.is_empty() { 3 } else { scene.poses.len() };
            let bytes = log_bytes(&scene, sweeps, Dialect::Sonarmap, 1).expect("simulates");
            let log = Log::from_bytes_with(&bytes, DecoderConfig::default());
            let truth = scene.true_objects();
            let (mut mean_sum, mut arc_sum, mut n) = (0.0, 0.0, 0);
            for est in [Estimator::Mean, Estimator::Arc] {
                let params = Params::default().with_estimator(est);
                let a = Analysis::new(&log, Scope::PerSweep, params).expect("clusters");
                for g in a.groups() {
                    let shown: Vec<sonarmap_core::geometry::Point> =
                        g.clusters.iter().filter(|c| c.shown).map(|c| c.centroid).collect();
                    let r = sonarmap_core::truth::compare(&truth, &shown);
                    for o in &r.objects {
                        // Objects hidden behind others from this pose may be missed, and an
                        // object merged into a neighbour's cluster is that cluster's error.
                        if let Some(e) = o.error_cm.filter(|_| o.found()) {
                            assert!(e <= FOUND_WITHIN_CM, "{name}: {} off by {e:.1} cm with {est}", o.label);
                            if est == Estimator::Mean {
                                mean_sum += e;
                                n += 1;
                            } else {
                                arc_sum += e;
                            }
                        }
                    }
                    if !scene.poses.is_empty() {
                        continue;
                    }
                    assert_eq!(r.missed, 0, "{name}: every object is seen from the origin: {r:?}");
                }
            }
            if truth.iter().all(|o| o.is_wall()) {
                continue; // an empty room: nothing to find
            }
            assert!(n > 0, "{name}");
            let (mean_err, arc_err) = (mean_sum / n as f64, arc_sum / n as f64);
            assert!(arc_err < mean_err, "{name}: arc {arc_err:.2} cm against mean {mean_err:.2} cm");
        }
    }
}
