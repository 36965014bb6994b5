//! The firmware in the loop: what the real sketch sent from an emulated Uno, checked against the scene.
//!
//! `scripts/firmware-test` compiles `firmware/sonarmap-rig`, runs it in simavr under
//! `firmware/emulator/rig.c` once per plan in `firmware/emulator/plans/` (named after the preset
//! scene it runs in), and leaves in `target/firmware/` (or `$SONARMAP_FIRMWARE_DIR`), per scene:
//! `SCENE.capture`, a sonarmap recording of every byte the rig sent with its simulated time;
//! `SCENE.events`, what the emulated hardware saw (each ping's servo angle, read from the pulse
//! width, and the true range it answered; each command the host sent); and
//! `SCENE.analysis.json`, `sonarmap analyze --json` of the capture.
//!
//! These tests need simavr and avr-gcc, so they are `#[ignore]`d and a plain `cargo test` passes
//! them by; the script runs them with `--ignored`. A missing capture is a failure that says how
//! to make it, never a skip.

#![cfg(not(target_arch = "wasm32"))]

use std::collections::BTreeSet;
use std::fmt;
use std::path::{Path, PathBuf};

use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::Params;
use sonarmap_core::decode::{DecoderConfig, Dialect};
use sonarmap_core::geometry::Point;
use sonarmap_core::log::Log;
use sonarmap_core::recording::Recording;
use sonarmap_core::truth::{compare, TrueObject, MATCH_CM};
use sonarmap_sim::{log_bytes, Scene};

/// How far the firmware's angle may be from the servo's, read from the pulse width (degrees).
/// The sketch rounds the pulse down to whole µs (≤ 0.1°) and interrupts move its edges by a few µs
/// (≈ 0.05°); half a degree is the most a whole-degree report can be off without being wrong.
const ANGLE_TOLERANCE_DEG: f64 = 0.5;
/// The servo is where its pulse asks when it is this close (degrees): a 1° step still under way
/// is ten times farther, the pulse edges' jitter (a few µs, ≈ 0.03°) well inside.
const SERVO_ARRIVED_DEG: f64 = 0.1;
/// How far a reported distance may be from the true range (cm): 0.05 for printing tenths, and
/// `pulseInLong` times the echo with `micros()`, which counts in 4 µs (0.07 cm) steps at each end.
const RANGE_TOLERANCE_CM: f64 = 0.25;
/// A found object's estimate is at most this far from its outline (cm). The emulated sensor has no
/// noise, so what is left is the mean of an arc of echoes falling inside the surface's curve, and
/// for a box the face's middle against the corner the beam first hears.
const FOUND_WITHIN_CM: f64 = 5.0;
/// The emulated rig's estimate of an object and the simulated rig's with an ideal sensor (no
/// noise, no lobes, no dropouts) agree within this (cm): the firmware reports whole degrees while
/// the servo stands up to 0.1° off them, and distances to 0.1 cm, so an arc may gain or lose
/// its edge reading (≈ 1° of an ≈ 20° arc).
const AGREE_IDEAL_CM: f64 = 0.5;
/// The emulated rig's estimate and the simulated rig's as the page runs it agree within this
/// (cm). The simulator's noise (σ ≤ 0.6 cm at 1 m) and 2 % dropouts move a 10–40-echo mean by
/// millimetres; its side lobes move it most: near objects are heard 20–30° off their bearing
/// on 15 % of readings, and those ghosts chain onto the arc and pull its mean along it by up to
/// ≈ 5 cm (three-cans, sweep 2, can 3, seed 1: 5.4 cm).
const AGREE_CM: f64 = 8.0;
/// A command's reply comes within this (ms): the firmware polls between readings (≤ 30 ms) and
/// the reply's bytes take ≈ 2 ms at 115200 baud.
const REPLY_WITHIN_MS: f64 = 100.0;

/// What cannot be read, with what to do about it.
#[derive(Debug)]
enum LoadError {
    /// A file the script writes is not there.
    Missing(PathBuf),
    /// A file that cannot be read.
    Io(PathBuf, std::io::Error),
    /// A line of the events file that is not one the harness writes.
    BadEvent { path: PathBuf, line: usize, text: String },
    /// The capture is not a recording this sonarmap reads.
    BadCapture(PathBuf, String),
    /// No plans: nothing was run.
    NoPlans(PathBuf),
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LoadError::Missing(p) => write!(
                f,
                "{} is missing: run scripts/firmware-test (it builds the firmware, runs it in simavr and writes it)",
                p.display()
            ),
            LoadError::Io(p, e) => write!(f, "cannot read {}: {e}", p.display()),
            LoadError::BadEvent { path, line, text } => write!(
                f,
                "{}:{line}: not a harness event: `{text}` (rebuild the harness with scripts/firmware-test)",
                path.display()
            ),
            LoadError::BadCapture(p, why) => write!(f, "{} is not a readable recording: {why}", p.display()),
            LoadError::NoPlans(p) => write!(f, "no *.plan files in {}", p.display()),
        }
    }
}

/// One line the rig sent, with the simulated time its last byte arrived.
#[derive(Clone, Debug)]
struct Line {
    /// 1-based line number in the stream (the decoder's numbering).
    number: u64,
    t_ms: f64,
    text: String,
}

/// A reading line: the angle and the distance (`None` for `-`).
#[derive(Clone, Copy, Debug)]
struct Said {
    index: usize,
    angle: i32,
    distance: Option<f64>,
}

/// One ping the emulated HC-SR04 answered.
#[derive(Clone, Copy, Debug)]
struct Ping {
    t_ms: f64,
    servo_deg: f64,
    target_deg: f64,
    range_cm: Option<f64>,
}

/// One emulated run.
struct Run {
    scene_name: String,
    scene: Scene,
    capture: Vec<u8>,
    lines: Vec<Line>,
    pings: Vec<Ping>,
    sends: Vec<(f64, String)>,
    ignored: Vec<String>,
    summary: String,
    analysis: serde_json::Value,
}

fn dir() -> PathBuf {
    std::env::var_os("SONARMAP_FIRMWARE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/firmware"))
}

fn read(path: &Path) -> Result<Vec<u8>, LoadError> {
    std::fs::read(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => LoadError::Missing(path.to_path_buf()),
        _ => LoadError::Io(path.to_path_buf(), e),
    })
}

/// The scenes that have a plan, in name order.
fn scene_names() -> Result<Vec<String>, LoadError> {
    let plans = Path::new(env!("CARGO_MANIFEST_DIR")).join("firmware/emulator/plans");
    let entries = std::fs::read_dir(&plans).map_err(|e| LoadError::Io(plans.clone(), e))?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().to_str().and_then(|n| n.strip_suffix(".plan")).map(str::to_string))
        .collect();
    names.sort();
    if names.is_empty() {
        return Err(LoadError::NoPlans(plans));
    }
    Ok(names)
}

/// The capture's lines with their times (one chunk per line, but any chunking is read).
fn capture_lines(path: &Path, bytes: &[u8]) -> Result<Vec<Line>, LoadError> {
    let rec = Recording::parse(bytes).map_err(|e| LoadError::BadCapture(path.to_path_buf(), e.to_string()))?;
    let mut lines = Vec::new();
    let mut partial = Vec::new();
    for (t, chunk) in rec.chunks.iter() {
        for &b in chunk {
            if b == b'\n' {
                let text = String::from_utf8_lossy(&partial).into_owned();
                lines.push(Line { number: lines.len() as u64 + 1, t_ms: t, text });
                partial.clear();
            } else {
                partial.push(b);
            }
        }
    }
    Ok(lines)
}

/// The events file, read.
#[derive(Default)]
struct Events {
    pings: Vec<Ping>,
    /// When each command was sent, and the command.
    sends: Vec<(f64, String)>,
    /// Triggers the sensor ignored (too short, or while busy).
    ignored: Vec<String>,
    /// The harness's summary line (simulated and wall time, counts).
    summary: String,
}

fn parse_events(path: &Path, text: &str) -> Result<Events, LoadError> {
    let mut ev = Events::default();
    for (i, l) in text.lines().enumerate() {
        let bad = || LoadError::BadEvent { path: path.to_path_buf(), line: i + 1, text: l.to_string() };
        let words: Vec<&str> = l.split(' ').collect();
        let num = |k: usize| words.get(k).and_then(|w| w.parse::<f64>().ok()).filter(|v| v.is_finite()).ok_or_else(bad);
        match words[0] {
            "#" | "" => {}
            _ if l.starts_with('#') => {}
            "ping" if words.len() == 7 => ev.pings.push(Ping {
                t_ms: num(1)?,
                servo_deg: num(2)?,
                target_deg: num(3)?,
                range_cm: if words[5] == "-" { None } else { Some(num(5)?) },
            }),
            "send" if words.len() >= 3 => ev.sends.push((num(1)?, words[2..].join(" "))),
            "servo" if words.len() == 4 => {}
            "ignored" => ev.ignored.push(l.to_string()),
            "summary" => ev.summary = l.to_string(),
            _ => return Err(bad()),
        }
    }
    Ok(ev)
}

fn load(name: &str) -> Result<Run, LoadError> {
    let d = dir();
    let capture_path = d.join(format!("{name}.capture"));
    let capture = read(&capture_path)?;
    let lines = capture_lines(&capture_path, &capture)?;
    let events_path = d.join(format!("{name}.events"));
    let events = read(&events_path)?;
    let Events { pings, sends, ignored, summary } = parse_events(&events_path, &String::from_utf8_lossy(&events))?;
    let analysis_path = d.join(format!("{name}.analysis.json"));
    let analysis = serde_json::from_slice(&read(&analysis_path)?)
        .map_err(|e| LoadError::BadCapture(analysis_path.clone(), e.to_string()))?;
    let scene = Scene::named(name).ok_or_else(|| LoadError::Missing(PathBuf::from(format!("the preset {name}"))))?;
    Ok(Run { scene_name: name.to_string(), scene, capture, lines, pings, sends, ignored, summary, analysis })
}

/// Every run, or a panic that says what to do.
fn runs() -> Vec<Run> {
    let names = scene_names().unwrap_or_else(|e| panic!("{e}"));
    names.iter().map(|n| load(n).unwrap_or_else(|e| panic!("{e}"))).collect()
}

impl Run {
    /// The reading lines, in order.
    fn readings(&self) -> Vec<Said> {
        self.lines
            .iter()
            .enumerate()
            .filter_map(|(index, l)| {
                let (a, d) = l.text.split_once(',')?;
                let angle = a.parse().ok()?;
                let distance = if d == "-" { None } else { Some(d.parse().ok()?) };
                Some(Said { index, angle, distance })
            })
            .collect()
    }

    /// The log the page and the CLI decode from the capture.
    fn log(&self) -> Log {
        Log::from_source(&self.capture, DecoderConfig::default()).unwrap_or_else(|e| panic!("{}: {e}", self.scene_name))
    }
}

/// The shown clusters per sweep: centroid and weight (echoes), from an analysis of `log`.
fn clusters_per_sweep(log: &Log) -> Vec<Vec<(Point, usize)>> {
    let a = Analysis::new(log, Scope::PerSweep, Params::default()).expect("the default parameters are valid");
    a.groups().iter().map(|g| g.clusters.iter().filter(|c| c.shown).map(|c| (c.centroid, c.weight)).collect()).collect()
}

/// One object's estimate from a set of clusters: the weighted mean of the clusters that are the
/// object's by the ground-truth rule (within MATCH_CM of its outline, and nearer it than any other
/// object), i.e. the mean of all its echoes however the clustering split them. A flat face is
/// often split by noise in the simulator and never in the noise-free emulation, so comparing
/// single clusters would compare the splits.
fn object_estimate(objects: &[TrueObject], k: usize, clusters: &[(Point, usize)]) -> Option<Point> {
    let mine = clusters.iter().filter(|(p, _)| {
        let d: Vec<f64> = objects.iter().map(|o| o.distance(*p)).collect();
        d[k] <= MATCH_CM && d.iter().all(|&x| x >= d[k])
    });
    let (sx, sy, w) =
        mine.fold((0.0, 0.0, 0usize), |(sx, sy, w), (p, n)| (sx + p.x * *n as f64, sy + p.y * *n as f64, w + n));
    (w > 0).then(|| Point::new(sx / w as f64, sy / w as f64))
}

#[test]
#[ignore = "needs simavr: run scripts/firmware-test"]
fn every_reading_is_the_true_range_at_the_servo_angle() {
    for run in runs() {
        let name = &run.scene_name;
        println!("{name}: {}", run.summary);
        assert!(run.ignored.is_empty(), "{name}: the sensor ignored triggers: {:?}", run.ignored);
        let said = run.readings();
        assert_eq!(said.len(), run.pings.len(), "{name}: one reading per ping");
        let pose = run.scene.pose_for_sweep(0);
        let model = run.scene.sonar.ideal();
        let (mut worst_angle, mut worst_range, mut worst_model) = (0.0f64, 0.0f64, 0.0f64);
        for (s, p) in said.iter().zip(&run.pings) {
            let line = &run.lines[s.index];
            // The servo had reached the angle its pulse asked for before the ping.
            // (Interrupts jitter the pulse edges by a few µs, so the target itself wanders by
            // hundredths of a degree from frame to frame.)
            assert!((p.servo_deg - p.target_deg).abs() < SERVO_ARRIVED_DEG, "{name}: servo still moving at {p:?}");
            let off = (f64::from(s.angle) - p.servo_deg).abs();
            worst_angle = worst_angle.max(off);
            assert!(off <= ANGLE_TOLERANCE_DEG, "{name}: `{}` but the servo was at {:.3}°", line.text, p.servo_deg);
            assert!(line.t_ms > p.t_ms, "{name}: `{}` sent before its ping", line.text);
            match (s.distance, p.range_cm) {
                (None, None) => {}
                (Some(d), Some(r)) => {
                    worst_range = worst_range.max((d - r).abs());
                    assert!((d - r).abs() <= RANGE_TOLERANCE_CM, "{name}: `{}` for a true range of {r:.3}", line.text);
                }
                (d, r) => panic!("{name}: `{}` (line {}) for a true range of {r:?} ({d:?})", line.text, line.number),
            }
            // The harness's ray casting (C) is the simulator's (Rust) on the same scene.
            let rust = model.true_range(&run.scene, pose, p.servo_deg);
            match (rust, p.range_cm) {
                (None, None) => {}
                (Some(a), Some(b)) => worst_model = worst_model.max((a - b).abs()),
                (a, b) => panic!("{name}: at {}° the simulator hears {a:?}, the harness {b:?}", p.servo_deg),
            }
        }
        assert!(worst_model < 1e-6, "{name}: the harness and the simulator differ by {worst_model} cm");
        let echoes = said.iter().filter(|s| s.distance.is_some()).count();
        println!(
            "{name}: {} readings ({echoes} echoes, {} no echo); worst angle {worst_angle:.3}°, worst range \
             {worst_range:.3} cm, harness vs simulator geometry {worst_model:.1e} cm",
            said.len(),
            said.len() - echoes
        );
    }
}

#[test]
#[ignore = "needs simavr: run scripts/firmware-test"]
fn no_echo_never_becomes_a_particle() {
    for run in runs() {
        let name = &run.scene_name;
        let said = run.readings();
        let dashes = said.iter().filter(|s| s.distance.is_none()).count();
        let numbers = said.len() - dashes;
        assert!(dashes > 0, "{name}: no `-` readings, so nothing is tested");
        let log = run.log();
        assert_eq!(log.stats.bad, 0, "{name}: bad lines {:?}", log.bad_lines);
        let analysis = Analysis::new(&log, Scope::PerSweep, Params::default()).expect("valid parameters");
        let mut particles = 0;
        let mut ticks = 0;
        for g in analysis.groups() {
            ticks += g.no_echo_bearings.len();
            for p in &g.particles {
                particles += 1;
                let from = log.source_of(p);
                let line = usize::try_from(from.line).ok().and_then(|n| run.lines.get(n.wrapping_sub(1)));
                let text = line.map_or("", |l| l.text.as_str());
                let distance = text.split_once(',').and_then(|(_, d)| d.parse::<f64>().ok());
                assert_eq!(distance, Some(from.range_cm), "{name}: a particle from line {} `{text}`", from.line);
            }
        }
        assert_eq!((particles, ticks), (numbers, dashes), "{name}: particles and no-echo ticks");
        // And the CLI's analysis, run by the script, counts the same.
        let input = &run.analysis["input"];
        assert_eq!(input["no_echo"].as_u64(), Some(dashes as u64), "{name}: {input}");
        assert_eq!(input["particles"].as_u64(), Some(numbers as u64), "{name}: {input}");
        assert_eq!(input["bad_lines"].as_u64(), Some(0), "{name}: {input}");
        println!("{name}: {numbers} particles from {numbers} echoes; {dashes} no-echo readings, none a particle");
    }
}

#[test]
#[ignore = "needs simavr: run scripts/firmware-test"]
fn every_sweep_is_complete_at_the_step_in_force() {
    for run in runs() {
        let name = &run.scene_name;
        // The firmware's sweep, step by step: 0, 1, …, 180, #sweep,1, 179, …, 0, #sweep,2, …; a new
        // step applies from the move after the next reading (the servo moves as soon as a
        // reading is sent, so a command lands during the following settle).
        let (mut angle, mut dir, mut step, mut sweep) = (0i32, 1i32, 1i32, 1u64);
        let mut at_end = false;
        let mut per_sweep: Vec<Vec<i32>> = vec![Vec::new()];
        for l in &run.lines {
            if let Some(n) = l.text.strip_prefix("#ack,step,") {
                step = n.parse().unwrap_or_else(|_| panic!("{name}: `{}`", l.text));
            } else if let Some(n) = l.text.strip_prefix("#sweep,") {
                assert!(at_end, "{name}: `{}` before the sweep reached its end", l.text);
                assert_eq!(n.parse::<u64>().ok(), Some(sweep), "{name}: `{}`", l.text);
                sweep += 1;
                dir = -dir;
                at_end = false;
                angle = (angle + dir * step).clamp(0, 180);
                per_sweep.push(Vec::new());
            } else if let Some((a, _)) = l.text.split_once(',').filter(|_| !l.text.starts_with('#')) {
                assert!(!at_end, "{name}: `{}` after the end of a sweep with no #sweep mark", l.text);
                assert_eq!(a.parse::<i32>().ok(), Some(angle), "{name}: line {} `{}`", l.number, l.text);
                per_sweep.last_mut().expect("one list per sweep").push(angle);
                at_end = (dir > 0 && angle == 180) || (dir < 0 && angle == 0);
                if !at_end {
                    angle = (angle + dir * step).clamp(0, 180);
                }
            }
        }
        // Readings after the last #sweep (a sweep cut off by the end of the run) are not a sweep.
        if per_sweep.last().is_some_and(|v| v.is_empty()) {
            per_sweep.pop();
        }
        let marks = sweep - 1;
        assert!(marks >= 2, "{name}: only {marks} sweeps");
        assert_eq!(per_sweep.len() as u64, marks, "{name}: the run ends at a #sweep mark");
        // With step 1 a sweep holds every angle: 181 for the first, 180 after (the turning angle
        // is not read twice).
        for (k, angles) in per_sweep.iter().enumerate() {
            let mut set: BTreeSet<i32> = angles.iter().copied().collect();
            assert_eq!(set.len(), angles.len(), "{name}: sweep {} repeats an angle", k + 1);
            if k > 0 {
                set.insert(if k % 2 == 1 { 180 } else { 0 });
            }
            assert!(set.contains(&0) && set.contains(&180), "{name}: sweep {} misses an end", k + 1);
            if angles.windows(2).all(|w| (w[1] - w[0]).abs() == 1) {
                assert_eq!(set.len(), 181, "{name}: sweep {}", k + 1);
            }
        }
        let sizes: Vec<usize> = per_sweep.iter().map(Vec::len).collect();
        println!("{name}: {marks} sweeps, readings per sweep {sizes:?}");
        assert_eq!(run.analysis["input"]["sweeps"].as_u64(), Some(marks), "{name}: sonarmap analyze's sweeps");
    }
}

/// The reply the firmware owes `command` given the settings before it, and the settings after.
fn expected_reply(command: &str, step: &mut u32, settle: &mut u32) -> String {
    let words: Vec<&str> = command.split_whitespace().collect();
    let n = words.get(1).and_then(|w| w.parse::<u32>().ok());
    match (words[0], n) {
        ("pause", None) => "#ack,pause".into(),
        ("resume", None) => "#ack,resume".into(),
        ("hello", None) => format!("#sonarmap-rig,1.0,step={step},settle_ms={settle},max_cm=400,baud=115200"),
        ("step", Some(v)) if (1..=30).contains(&v) => {
            *step = v;
            format!("#ack,step,{v}")
        }
        ("step", _) => "#err,step must be 1-30".into(),
        ("settle", Some(v)) if (5..=1000).contains(&v) => {
            *settle = v;
            format!("#ack,settle,{v}")
        }
        ("settle", _) => "#err,settle must be 5-1000".into(),
        _ => "#err,unknown command".into(),
    }
}

#[test]
#[ignore = "needs simavr: run scripts/firmware-test"]
fn commands_are_obeyed_and_acknowledged() {
    let mut kinds = BTreeSet::new();
    for run in runs() {
        let name = &run.scene_name;
        let (mut step, mut settle) = (1, 40);
        let reading = |l: &Line| !l.text.starts_with('#');
        for (t, command) in &run.sends {
            let expected = expected_reply(command, &mut step, &mut settle);
            let kind = if expected.starts_with("#err") { "refused" } else { command.split(' ').next().unwrap_or("") };
            kinds.insert(kind.to_string());
            let reply = run.lines.iter().find(|l| l.t_ms > *t && !reading(l)).map(|l| (l.t_ms - t, l.text.as_str()));
            assert!(
                reply.is_some_and(|(dt, text)| text == expected && dt <= REPLY_WITHIN_MS),
                "{name}: `{command}` at {t} ms: expected `{expected}`, got {reply:?}"
            );
            println!("{name}: `{command}` → `{expected}` after {:.1} ms", reply.map_or(0.0, |r| r.0));
        }
        // Paused: nothing but replies between the two acknowledgements, and no reading was lost:
        // the sweep model of every_sweep_is_complete_at_the_step_in_force runs straight through.
        let at = |text: &str| run.lines.iter().position(|l| l.text == text);
        if let (Some(p), Some(r)) = (at("#ack,pause"), at("#ack,resume")) {
            assert!(run.lines[p + 1..r].iter().all(|l| !reading(l)), "{name}: readings while paused");
            let quiet = run.lines[r].t_ms - run.lines[p].t_ms;
            assert!(quiet >= 900.0, "{name}: paused for only {quiet} ms");
            let next = run.lines[r..].iter().find(|l| reading(l)).map(|l| l.t_ms - run.lines[r].t_ms);
            let next = next.map_or("none".to_string(), |n| format!("{n:.1} ms"));
            println!("{name}: paused {quiet:.0} ms with no readings; the next reading {next} after the resume");
        }
        // Step 2: after the reading that was already on its way, readings advance by 2°, except
        // the shortened last step of a sweep and the turn.
        if let Some(k) = at("#ack,step,2") {
            let angles: Vec<i32> = run.lines[k..]
                .iter()
                .take_while(|l| !l.text.starts_with("#sweep"))
                .filter(|l| reading(l))
                .filter_map(|l| l.text.split_once(',').and_then(|(a, _)| a.parse().ok()))
                .collect();
            let steps: Vec<i32> = angles.windows(2).skip(1).map(|w| w[1] - w[0]).collect();
            assert!(steps.len() > 40, "{name}: {angles:?}");
            let (last, rest) = steps.split_last().expect("steps");
            assert!(rest.iter().all(|&s| s == 2) && (1..=2).contains(last), "{name}: steps {steps:?}");
        }
        // Settle 60: readings at least 60 ms apart from the one after the ack on (before: 45 ms).
        if let Some(k) = at("#ack,settle,60") {
            let gaps = |ls: &[Line]| -> Vec<f64> {
                let t: Vec<f64> = ls.iter().filter(|l| reading(l)).map(|l| l.t_ms).collect();
                t.windows(2).map(|w| w[1] - w[0]).collect()
            };
            let after = gaps(&run.lines[k..]);
            let before = gaps(&run.lines[..k]);
            let min = |g: &[f64]| g.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(after.len() > 40 && min(&after[1..]) >= 60.0, "{name}: gaps after settle 60: {after:?}");
            assert!(min(&before) < 60.0, "{name}: the default settle already spaced readings 60 ms");
            println!(
                "{name}: readings ≥ {:.1} ms apart before settle 60, ≥ {:.1} ms after",
                min(&before),
                min(&after[1..])
            );
        }
    }
    for kind in ["pause", "resume", "step", "settle", "hello", "refused"] {
        assert!(kinds.contains(kind), "no plan sends a `{kind}` command: {kinds:?}");
    }
}

#[test]
#[ignore = "needs simavr: run scripts/firmware-test"]
fn the_clusters_are_the_scenes_objects() {
    for run in runs() {
        let name = &run.scene_name;
        let truth = run.scene.true_objects();
        let clusters = run.analysis["clusters"].as_array().cloned().unwrap_or_default();
        let sweeps = run.analysis["input"]["sweeps"].as_u64().unwrap_or(0);
        assert!(sweeps >= 2, "{name}: {}", run.analysis["input"]);
        for sweep in 1..=sweeps {
            let estimates: Vec<Point> = clusters
                .iter()
                .filter(|c| c["sweep"].as_u64() == Some(sweep))
                .filter_map(|c| Some(Point::new(c["x_cm"].as_f64()?, c["y_cm"].as_f64()?)))
                .collect();
            let report = compare(&truth, &estimates);
            assert_eq!(report.false_clusters, 0, "{name}, sweep {sweep}: clusters at nothing: {report:?}");
            let mut errors = Vec::new();
            for o in &report.objects {
                let e = o.error_cm.filter(|_| o.estimates == 1);
                assert!(
                    e.is_some_and(|e| e <= FOUND_WITHIN_CM),
                    "{name}, sweep {sweep}: {} is {}: {o:?}",
                    o.label,
                    o.fate()
                );
                errors.push(format!("{} {:.2} cm", o.label, e.unwrap_or(f64::NAN)));
            }
            println!("{name}, sweep {sweep}: {} clusters; {}", estimates.len(), errors.join(", "));
        }
    }
}

#[test]
#[ignore = "needs simavr: run scripts/firmware-test"]
fn the_emulated_and_the_simulated_rig_agree() {
    for run in runs() {
        let name = &run.scene_name;
        let truth: Vec<TrueObject> = run.scene.true_objects().into_iter().filter(|o| !o.is_wall()).collect();
        let emulated = clusters_per_sweep(&run.log());
        // The simulator's rig on the same scene for the first two sweeps (both at step 1): with
        // its sensor made ideal (the geometry alone, as the emulated HC-SR04 hears it), and as the
        // page runs it (noise, dropouts, side lobes, spurious returns; seed 1).
        let ideal = Scene { sonar: run.scene.sonar.ideal(), ..run.scene.clone() };
        for (model, scene, bound) in [("ideal", &ideal, AGREE_IDEAL_CM), ("noisy", &run.scene, AGREE_CM)] {
            let bytes = log_bytes(scene, 2, Dialect::Sonarmap, 1).expect("the simulator writes our dialect");
            let simulated = clusters_per_sweep(&Log::from_bytes(&bytes));
            let mut worst = 0.0f64;
            for sweep in 0..2 {
                for (k, o) in truth.iter().enumerate() {
                    let e = object_estimate(&truth, k, &emulated[sweep]);
                    let s = object_estimate(&truth, k, &simulated[sweep]);
                    let (Some(pe), Some(ps)) = (e, s) else {
                        panic!("{name}, sweep {}: {} emulated {e:?}, simulated ({model}) {s:?}", sweep + 1, o.label);
                    };
                    let apart = pe.distance(ps);
                    worst = worst.max(apart);
                    println!(
                        "{name}, sweep {}, {model} simulator: {:<10} error to the outline: emulated {:5.2} cm, \
                         simulated {:5.2} cm; {apart:5.2} cm apart",
                        sweep + 1,
                        o.label,
                        o.distance(pe),
                        o.distance(ps)
                    );
                    assert!(
                        apart <= bound,
                        "{name}, sweep {}: {}'s estimates {apart:.2} cm apart (emulated {pe:?}, {model} simulator {ps:?})",
                        sweep + 1,
                        o.label
                    );
                }
            }
            println!(
                "{name}: the emulated rig and the {model} simulated rig agree within {worst:.2} cm (bound {bound} cm)"
            );
        }
    }
}
