//! The simulated rig: a servo sweeping the sensor back and forth, and the text a rig would send.
//!
//! Like the firmware, the servo starts at 0°, steps up to 180°, reads there, ends the sweep and
//! turns round: 0,1,…,180 `#sweep,1` 179,…,0 `#sweep,2` 1,… Each reading comes one settle time
//! after the last (the time the servo and the echo take), which is what paces the page's live
//! demo. After each full sweep the rig moves to the next pose of the scene's path.

use std::fmt;

use super::rng::Rng;
use super::scene::{Announce, Scene, SceneError};
use super::sonar::Shapes;
use sonarmap_core::decode::Dialect;
use sonarmap_core::numfmt::floatfmt::{fixed, shortest};
use sonarmap_core::pose::Pose;

/// The dialects the simulator can write.
pub const DIALECTS: [Dialect; 8] = [
    Dialect::Sonarmap,
    Dialect::Lines,
    Dialect::Period,
    Dialect::Star,
    Dialect::Semicolon,
    Dialect::Colon,
    Dialect::Paren,
    Dialect::Labelled,
];

/// Default servo step, degrees (the firmware's).
pub const DEFAULT_STEP_DEG: u32 = 1;
/// Default settle time per step, ms: a 181-step sweep takes about 5.4 s.
pub const DEFAULT_SETTLE_MS: f64 = 30.0;

/// One reading of the simulated rig.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// When the reading was taken, ms since the rig started.
    pub t_ms: f64,
    /// The servo angle, degrees (our convention: 0 right, 90 ahead).
    pub angle_deg: f64,
    /// The range heard, cm, or `None` for no echo.
    pub range_cm: Option<f64>,
    /// Where the rig stood.
    pub pose: Pose,
    /// The number (1-based) of the sweep this reading ended, if it ended one.
    pub sweep_end: Option<u64>,
}

/// What the simulator cannot do.
#[derive(Clone, Debug, PartialEq)]
pub enum SimError {
    /// A dialect the simulator does not write.
    Dialect(Dialect),
    /// A scene that does not validate.
    Scene(SceneError),
    /// A servo step outside 1–30° (the firmware's range).
    Step(u32),
    /// A settle time that is not a finite number of ms in 1–10 000.
    Settle(f64),
}

impl fmt::Display for SimError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SimError::Dialect(d) => {
                let names: Vec<&str> = DIALECTS.iter().map(|d| d.name()).collect();
                write!(f, "the simulator cannot write the `{d}` dialect: choose one of {}", names.join(", "))
            }
            SimError::Scene(e) => write!(f, "{e}"),
            SimError::Step(s) => write!(f, "servo step must be 1–30 degrees, not {s}"),
            SimError::Settle(ms) => write!(f, "settle time must be 1–10000 ms, not {}", shortest(*ms)),
        }
    }
}

impl std::error::Error for SimError {}

impl From<SceneError> for SimError {
    fn from(e: SceneError) -> Self {
        SimError::Scene(e)
    }
}

/// A simulated rig in a scene: the servo's state, the clock and the random stream.
#[derive(Clone, Debug)]
pub struct Simulator {
    scene: Scene,
    shapes: Shapes,
    rng: Rng,
    step_deg: u32,
    settle_ms: f64,
    angle: u32,
    rising: bool,
    /// Sweeps finished so far.
    sweeps: u64,
    /// Readings taken so far.
    readings: u64,
    hello_sent: bool,
    pose_sent: Option<Pose>,
}

impl Simulator {
    /// A rig at the start of the scene's path, servo at 0°, with the default step and settle
    /// time. The same scene and seed always give the same readings.
    pub fn new(scene: Scene, seed: u64) -> Self {
        let shapes = Shapes::of(&scene);
        Simulator {
            scene,
            shapes,
            rng: Rng::new(seed),
            step_deg: DEFAULT_STEP_DEG,
            settle_ms: DEFAULT_SETTLE_MS,
            angle: 0,
            rising: true,
            sweeps: 0,
            readings: 0,
            hello_sent: false,
            pose_sent: None,
        }
    }

    /// The same rig with another servo step (1–30°, as the firmware allows).
    pub fn with_step(self, step_deg: u32) -> Result<Self, SimError> {
        if (1..=30).contains(&step_deg) {
            Ok(Simulator { step_deg, ..self })
        } else {
            Err(SimError::Step(step_deg))
        }
    }

    /// The same rig with another settle time per step (1–10 000 ms).
    pub fn with_settle_ms(self, settle_ms: f64) -> Result<Self, SimError> {
        if settle_ms.is_finite() && (1.0..=10_000.0).contains(&settle_ms) {
            Ok(Simulator { settle_ms, ..self })
        } else {
            Err(SimError::Settle(settle_ms))
        }
    }

    /// The scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// Replaces the scene while the rig runs (an object deleted, moved or added), keeping the
    /// servo, the clock and the random stream: the next reading sees the new scene.
    pub fn set_scene(&mut self, scene: Scene) {
        self.shapes = Shapes::of(&scene);
        self.scene = scene;
    }

    /// The settle time per step, ms: how long the page waits between readings.
    pub fn settle_ms(&self) -> f64 {
        self.settle_ms
    }

    /// Sweeps finished so far.
    pub fn sweeps_done(&self) -> u64 {
        self.sweeps
    }

    /// Where the rig stands now.
    pub fn pose(&self) -> Pose {
        self.scene.pose_for_sweep(self.sweeps as usize)
    }

    /// The hello line our firmware would send (without its line end), naming the scene.
    pub fn hello(&self) -> String {
        let name: String = self
            .scene
            .name
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '-' })
            .take(40)
            .collect();
        format!(
            "#sonarmap-rig,1.0,step={},settle_ms={},max_cm={},baud=115200,sim={}",
            self.step_deg,
            shortest(self.settle_ms),
            shortest(self.scene.sonar.max_range_cm),
            name
        )
    }

    /// Takes the next reading and moves the servo on.
    // Not `Iterator::next`: a rig never runs out of readings, so an `Option` would only be noise.
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> Step {
        let pose = self.pose();
        let angle_deg = f64::from(self.angle);
        if self.scene.moves() {
            // Where the walkers are when this reading is taken (the time it is stamped with).
            self.shapes = Shapes::at(&self.scene, (self.readings + 1) as f64 * self.settle_ms / 1000.0);
        }
        let range_cm = self.scene.sonar.measure(&self.shapes, pose, angle_deg, &mut self.rng);
        self.readings += 1;
        let t_ms = self.readings as f64 * self.settle_ms;
        let at_end = if self.rising { self.angle >= 180 } else { self.angle == 0 };
        let sweep_end = at_end.then(|| {
            self.sweeps += 1;
            self.rising = !self.rising;
            self.sweeps
        });
        self.angle =
            if self.rising { (self.angle + self.step_deg).min(180) } else { self.angle.saturating_sub(self.step_deg) };
        Step { t_ms, angle_deg, range_cm, pose, sweep_end }
    }

    /// The next `steps` readings as the bytes a rig speaking `dialect` would send. Our
    /// firmware's dialect also carries the hello line (first), `#pose` lines (before a sweep
    /// from a new pose; `#stop` lines instead after the first, or nothing, as the scene's
    /// [`crate::Announce`] says) and `#sweep,N` marks; the hobby dialects carry only readings, with no
    /// echo as 0 and whole centimetres where their sketches print integers.
    pub fn bytes_for(&mut self, dialect: Dialect, steps: usize) -> Result<Vec<u8>, SimError> {
        if !DIALECTS.contains(&dialect) {
            return Err(SimError::Dialect(dialect));
        }
        let mut out = String::new();
        let ours = dialect == Dialect::Sonarmap;
        if ours && !self.hello_sent {
            out.push_str(&self.hello());
            out.push('\n');
            self.hello_sent = true;
        }
        for _ in 0..steps {
            if ours && !self.scene.poses.is_empty() && self.pose_sent != Some(self.pose()) {
                let p = self.pose();
                // With stops, the first pose is still given: it sets the world frame the
                // estimated poses are found in.
                match self.scene.announce {
                    Announce::Stops if self.pose_sent.is_some() => out.push_str("#stop\n"),
                    Announce::Poses | Announce::Stops => out.push_str(&format!(
                        "#pose,{},{},{}\n",
                        shortest(p.x),
                        shortest(p.y),
                        shortest(p.heading_deg)
                    )),
                    Announce::Nothing => {}
                }
                self.pose_sent = Some(p);
            }
            let s = self.next();
            write_reading(&mut out, dialect, s.angle_deg, s.range_cm);
            if let (true, Some(n)) = (ours, s.sweep_end) {
                out.push_str(&format!("#sweep,{n}\n"));
            }
        }
        Ok(out.into_bytes())
    }

    /// Readings until `sweeps` more sweeps have ended, as bytes in `dialect`.
    pub fn sweeps_for(&mut self, dialect: Dialect, sweeps: usize) -> Result<Vec<u8>, SimError> {
        let mut out = Vec::new();
        let target = self.sweeps + sweeps as u64;
        while self.sweeps < target {
            // Whatever the step, a sweep is at most 181 readings: take it in one go, then the rest.
            let left = self.readings_to_sweep_end();
            out.extend(self.bytes_for(dialect, left)?);
        }
        if out.is_empty() {
            out = self.bytes_for(dialect, 0)?;
        }
        Ok(out)
    }

    /// Readings until the current sweep ends (the reading at the end included).
    fn readings_to_sweep_end(&self) -> usize {
        let to_go = if self.rising { 180 - self.angle } else { self.angle };
        to_go.div_ceil(self.step_deg) as usize + 1
    }
}

/// One reading in a dialect's syntax.
fn write_reading(out: &mut String, dialect: Dialect, angle: f64, range: Option<f64>) {
    // Our firmware prints tenths; the hobby sketches print what `pulseIn / 58` gives: integers.
    let tenths = range.map_or("0".to_string(), |r| fixed(r, 1));
    let whole = range.map_or("0".to_string(), |r| shortest(r.round().max(1.0)));
    let angle = shortest(angle);
    let line = match dialect {
        Dialect::Sonarmap => format!("{angle},{}\n", range.map_or("-".to_string(), |r| fixed(r, 1))),
        Dialect::Lines => format!("{angle},{tenths}\n"),
        Dialect::Period => format!("{angle},{whole}."),
        Dialect::Star => format!("{angle}*{whole}#"),
        Dialect::Semicolon => format!("{angle},{whole};"),
        Dialect::Colon => format!("{angle}:{tenths}\n"),
        Dialect::Paren => format!("({angle}, {tenths})\n"),
        Dialect::Labelled => format!("Angle: {angle} Distance: {whole} cm\n"),
        Dialect::Auto | Dialect::PerSweep => String::new(),
    };
    out.push_str(&line);
}

/// A whole log: `sweeps` sweeps of `scene` (validated first) in `dialect` from `seed`.
pub fn log_bytes(scene: &Scene, sweeps: usize, dialect: Dialect, seed: u64) -> Result<Vec<u8>, SimError> {
    scene.validate()?;
    if !DIALECTS.contains(&dialect) {
        return Err(SimError::Dialect(dialect));
    }
    Simulator::new(scene.clone(), seed).sweeps_for(dialect, sweeps)
}

/// FNV-1a digests of `sonarmap simulate --scene NAME --sweeps 4` on the moving presets (seed 1,
/// our dialect): the page's simulated rig writes the same bytes (the tests hold both to them).
pub const MOVING_DIGESTS: [(&str, u64); 2] =
    [("person-crossing", 0x41e5_7ef1_ee69_b9b7), ("two-crossing", 0xef96_7818_a3ea_2dde)];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Object;
    use sonarmap_core::decode::DecoderConfig;
    use sonarmap_core::log::Log;
    use sonarmap_core::sweep::split_sweeps_marked_of;

    fn three_cans() -> Scene {
        Scene::preset("three-cans").expect("preset")
    }

    #[test]
    fn the_servo_sweeps_back_and_forth_like_the_firmware() {
        let mut sim = Simulator::new(three_cans(), 1);
        let steps: Vec<Step> = (0..400).map(|_| sim.next()).collect();
        let angles: Vec<f64> = steps.iter().map(|s| s.angle_deg).collect();
        assert_eq!(&angles[..3], &[0.0, 1.0, 2.0]);
        assert_eq!((angles[180], angles[181], angles[360], angles[361]), (180.0, 179.0, 0.0, 1.0));
        let ends: Vec<(usize, u64)> =
            steps.iter().enumerate().filter_map(|(i, s)| s.sweep_end.map(|n| (i, n))).collect();
        assert_eq!(ends, vec![(180, 1), (360, 2)]);
        // The clock advances one settle time per reading.
        assert_eq!((steps[0].t_ms, steps[9].t_ms), (DEFAULT_SETTLE_MS, 10.0 * DEFAULT_SETTLE_MS));
        assert_eq!(sim.sweeps_done(), 2);
        // A coarser step still ends every sweep exactly at 0 and 180.
        let mut sim = Simulator::new(three_cans(), 1).with_step(7).expect("valid step");
        let a: Vec<f64> = (0..30).map(|_| sim.next().angle_deg).collect();
        assert_eq!((a[25], a[26], a[27]), (175.0, 180.0, 173.0));
        assert!(Simulator::new(three_cans(), 1).with_step(0).is_err());
        assert!(Simulator::new(three_cans(), 1).with_settle_ms(f64::NAN).is_err());
    }

    #[test]
    fn the_same_seed_gives_the_same_bytes() {
        for d in DIALECTS {
            let a = log_bytes(&three_cans(), 2, d, 1).expect("supported");
            assert_eq!(a, log_bytes(&three_cans(), 2, d, 1).expect("supported"), "{d}");
            assert_ne!(a, log_bytes(&three_cans(), 2, d, 2).expect("supported"), "{d}");
        }
        // Bytes asked for in pieces are the bytes of one go.
        let mut sim = Simulator::new(three_cans(), 9);
        let mut pieces = sim.bytes_for(Dialect::Sonarmap, 100).expect("ok");
        pieces.extend(sim.bytes_for(Dialect::Sonarmap, 261).expect("ok"));
        assert_eq!(pieces, log_bytes(&three_cans(), 2, Dialect::Sonarmap, 9).expect("ok"));
    }

    /// FNV-1a of `bytes`.
    pub(crate) fn digest(bytes: &[u8]) -> u64 {
        bytes.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3))
    }

    /// The page = CLI rule on the moving presets: the page's menu's scene (`Scene::offered`),
    /// simulated as the page's rig does it (seed 1, a first sweep at once, then the timer's
    /// pieces), gives these bytes natively and in the browser (`cargo test -p sonarmap-sim
    /// --target wasm32-unknown-unknown --lib`); `sonarmap simulate --scene NAME --sweeps 4`
    /// prints the same (tests/cli_track.rs holds it to these digests).
    #[test]
    #[cfg(feature = "paths")]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn the_moving_presets_give_the_same_bytes_in_the_page_and_the_cli() {
        for (name, want) in MOVING_DIGESTS {
            let mut sim = Simulator::new(Scene::offered(name).expect("offered in the page's menu"), 1);
            let mut bytes = sim.bytes_for(Dialect::Sonarmap, 181).expect("ok");
            // The rest of four sweeps (181 readings, then 180 each) as the page's ticks may ask.
            for due in [7, 400, 3, 130] {
                bytes.extend(sim.bytes_for(Dialect::Sonarmap, due).expect("ok"));
            }
            assert_eq!(digest(&bytes), want, "{name}: {:#x}", digest(&bytes));
            let cli = log_bytes(&Scene::named(name).expect("named"), 4, Dialect::Sonarmap, 1).expect("ok");
            assert!(bytes == cli, "{name}: the page's pieces are the CLI's bytes");
        }
    }

    #[test]
    fn every_dialect_decodes_cleanly_to_the_same_readings() {
        let scene = Scene::default_demo();
        let mut want = Simulator::new(scene.clone(), 5);
        let steps: Vec<Step> = (0..361).map(|_| want.next()).collect();
        for d in DIALECTS {
            let bytes = log_bytes(&scene, 2, d, 5).expect("supported");
            let log = Log::from_bytes_with(&bytes, DecoderConfig { dialect: d, ..Default::default() });
            assert_eq!(log.stats.bad, 0, "{d}: {:?}", log.bad_lines.first());
            assert_eq!(log.readings.len(), 361, "{d}");
            assert_eq!(
                split_sweeps_marked_of(0..log.readings.len(), &|i| log.readings.angle_deg(i), &log.sweep_marks).len(),
                2,
                "{d}"
            );
            // Integers in the hobby dialects, tenths in the others.
            let tol = if matches!(d, Dialect::Period | Dialect::Star | Dialect::Semicolon | Dialect::Labelled) {
                0.5
            } else {
                0.05
            };
            for (r, s) in log.readings.iter().zip(&steps) {
                assert_eq!(r.angle_deg, s.angle_deg, "{d}");
                match (r.range_cm(), s.range_cm) {
                    (Some(a), Some(b)) => assert!((a - b).abs() <= tol + 1e-9, "{d}: {a} vs {b}"),
                    (a, b) => assert_eq!(a, b, "{d} at {}", s.angle_deg),
                }
            }
            // Auto-detection reads them too.
            let auto = Log::from_bytes(&bytes);
            assert_eq!((auto.stats.bad, auto.readings.len()), (0, 361), "{d} detected as {}", auto.dialect);
        }
        let ours = Log::from_bytes(&log_bytes(&scene, 2, Dialect::Sonarmap, 5).expect("ok"));
        assert_eq!(ours.dialect, Dialect::Sonarmap);
        assert!(ours
            .hello
            .as_deref()
            .is_some_and(|h| h.starts_with("#sonarmap-rig,1.0,step=1,") && h.ends_with("sim=demo")));
        assert_eq!(ours.sweep_marks, vec![181, 361]);
    }

    #[test]
    fn poses_are_sent_before_the_sweeps_they_apply_to() {
        let scene = Scene::preset("corridor").expect("preset");
        let bytes = log_bytes(&scene, 5, Dialect::Sonarmap, 1).expect("ok");
        let log = Log::from_bytes(&bytes);
        assert_eq!(log.stats.bad, 0);
        let at: Vec<(usize, f64)> = log.poses.iter().map(|(i, p)| (*i, p.y)).collect();
        // Four poses; the fifth sweep stays at the last one.
        assert_eq!(at, vec![(0, 0.0), (181, 80.0), (361, 160.0), (541, 240.0)]);
        // The hobby dialects cannot say where the rig stood.
        let lines = String::from_utf8(log_bytes(&scene, 2, Dialect::Lines, 1).expect("ok")).expect("text");
        assert!(!lines.contains('#'));
    }

    #[test]
    fn unsupported_dialects_and_bad_scenes_are_errors() {
        for d in [Dialect::Auto, Dialect::PerSweep] {
            let e = log_bytes(&three_cans(), 1, d, 1).expect_err("unsupported");
            assert_eq!(e, SimError::Dialect(d));
            assert!(e.to_string().contains("choose one of sonarmap, lines, period"), "{e}");
            assert!(Simulator::new(three_cans(), 1).bytes_for(d, 3).is_err());
        }
        let bad = Scene::new("bad", vec![Object::Round { centre: [0.0, 50.0], radius: 0.0, label: None, path: None }]);
        assert!(matches!(log_bytes(&bad, 1, Dialect::Lines, 1), Err(SimError::Scene(_))));
    }
}
