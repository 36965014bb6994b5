//! The scene loader's check: any text as a scene file; a scene that validates simulates.
//!
//! Input: byte 0 picks the dialect the rig writes, byte 1 the servo step (1–30°), byte 2 the
//! seed; the rest is the JSON (invalid UTF-8 replaced, so every input is some text).

use super::{ensure, Input, Violation};
use sonarmap_core::decode::{DecoderConfig, Dialect};
use sonarmap_core::log::Log;
use sonarmap_sim::{Scene, Simulator, DIALECTS};

const T: &str = "scene";

/// Ray–shape tests above which a sweep is not simulated: a valid scene may hold 1000 boxes and
/// cast 2400 rays per reading, seconds of work per sweep that would only slow the fuzzer down.
const WORK_LIMIT: f64 = 4e6;

/// Reads the input as a scene; see the module docs.
pub fn check_scene(data: &[u8]) -> Result<(), Violation> {
    let mut input = Input::new(data);
    let dialect = DIALECTS[usize::from(input.byte()) % DIALECTS.len()];
    let step = u32::from(input.byte() % 30) + 1;
    let seed = u64::from(input.byte());
    let text = String::from_utf8_lossy(input.rest());
    let Ok(scene) = Scene::from_json(&text) else { return Ok(()) };

    let again = Scene::from_json(&scene.to_json());
    ensure!(T, again.as_ref() == Ok(&scene), "a scene written as JSON reads back as {again:?}");
    let _ = scene.truths();
    let _ = scene.true_objects();

    let s = &scene.sonar;
    let rays = 2.0 * s.half_width_deg / s.ray_step_deg
        + 2.0 * (s.side_lobe_to_deg - s.side_lobe_from_deg) / s.ray_step_deg
        + 3.0;
    let shapes: usize = scene.objects.iter().map(|o| o.segments().len().max(1)).sum();
    let readings_per_sweep = 180u32.div_ceil(step) + 1;
    let sweeps = if scene.poses.len() > 1 { 2 } else { 1 };
    let work = rays * (shapes as f64 + 1.0) * f64::from(readings_per_sweep) * sweeps as f64;
    if work > WORK_LIMIT {
        return Ok(());
    }
    let sim = Simulator::new(scene.clone(), seed)
        .with_step(step)
        .map_err(|e| Violation { target: T, what: format!("step {step} refused: {e}") })?;
    let bytes = sim
        .clone()
        .sweeps_for(dialect, sweeps)
        .map_err(|e| Violation { target: T, what: format!("a valid scene does not simulate: {e}") })?;
    // The reading at a turn ends one sweep; the next starts one step on.
    let expected = u64::from(readings_per_sweep) + (sweeps as u64 - 1) * u64::from(readings_per_sweep - 1);
    let log = Log::from_bytes_with(&bytes, DecoderConfig { dialect, ..DecoderConfig::default() });
    ensure!(
        T,
        log.stats.bad == 0,
        "the simulated rig wrote {} bad records in {dialect}: {:?}",
        log.stats.bad,
        log.bad_lines.first()
    );
    ensure!(T, log.stats.readings == expected, "{} readings in {dialect}, {expected} simulated", log.stats.readings);
    if dialect == Dialect::Sonarmap {
        ensure!(T, log.sweep_marks.len() == sweeps, "{} sweep marks for {sweeps} sweeps", log.sweep_marks.len());
    }
    let again = sim.clone().sweeps_for(dialect, sweeps);
    ensure!(T, again.as_ref() == Ok(&bytes), "the same scene and seed simulate other bytes");
    Ok(())
}
