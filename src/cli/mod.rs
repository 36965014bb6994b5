//! The command-line front end: parse, read the file, run the core's analysis (or the simulated
//! rig), print.
//!
//! Exit codes: 0 success (bad lines are warnings), 1 unreadable input or no readings (or an
//! unreadable scene file), 2 bad usage (including a method that does not suit the data, and an
//! unknown preset).

mod args;
mod calibrate;
mod stops;
mod track;

use std::ffi::OsString;
use std::io::{Read, Write};
use std::process::ExitCode;

use args::{AnalyzeArgs, Command, SimulateArgs};
use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::decode::{Decoder, DecoderConfig};
use sonarmap_core::export;
use sonarmap_core::log::Log;
use sonarmap_core::pose::PoseSpan;
use sonarmap_core::recording::Recording;
use sonarmap_core::register::StopEstimate;

const HELP: &str = "\
sonarmap — turn a rotating sonar's readings into a map of objects

USAGE:
    sonarmap analyze FILE [OPTIONS]
    sonarmap track FILE [OPTIONS] [--json]
    sonarmap calibrate FILE --target RANGE[@BEARING] [--target …] [OPTIONS]
    sonarmap simulate [--scene FILE|PRESET] [--sweeps N] [--dialect D] [--seed S] [-o FILE]
    sonarmap simulate [--scene FILE|PRESET] --print-scene | --print-shapes
    sonarmap --help | --version

COMMANDS:
    analyze    Cluster the readings of FILE and print one row per object estimate
    track      Follow the objects across sweeps: stable ids, certainty, speed
    calibrate  Fit the rig's range calibration from objects at known distances
    simulate   Write the log a simulated rig would send (no hardware needed)

Run `sonarmap analyze --help` for the options and the input formats,
`sonarmap track --help` for object memory, `sonarmap calibrate --help` for calibration, and `sonarmap simulate --help` for the scenes.
";

const SIMULATE_HELP: &str = "\
sonarmap simulate — write the log a simulated rig would send, for `sonarmap analyze`

USAGE:
    sonarmap simulate [--scene FILE|PRESET] [--sweeps N] [--dialect D] [--seed S] [-o FILE]

A simulated HC-SR04 on a servo sweeps 0–180° in 1° steps, back and forth, in a 2D scene, and the
bytes it would send are written: the same bytes `analyze` and the page decode from a real rig.
The same scene, seed and dialect always give the same bytes.

    sonarmap simulate --scene two-close --sweeps 4 | sonarmap analyze - --threshold 20

OPTIONS:
    -s, --scene SCENE       A preset, or a scene file (JSON). Default demo. Presets:
                              demo            three cans and a parcel in a room
                              empty-room      four walls of a 300×250 cm room
                              three-cans      three cans 60–120 cm away
                              two-close       two cans 15 cm apart at 100 cm: one object at
                                              --threshold 20, two at 10
                              cluttered-desk  a monitor, a mug, a pen pot, a can, a table leg, a wall
                              corridor        a corridor walked along in four sweeps, three
                                              doorways, a person at the far end (#pose lines)
                              person-crossing a person walking across the room at 35 cm/s
                                              behind two cans (for `sonarmap track`)
                              two-crossing    two people crossing each other's path at 35 cm/s
    -n, --sweeps N          How many sweeps (1–10000). Default 2.
    -d, --dialect D         sonarmap (default: our firmware's, with the hello line, #sweep,N and
                            #pose lines), lines (no echo as 0), period, star, semicolon, colon,
                            paren, labelled (the hobby radar sketches' dialects: readings only).
        --seed S            The random seed of the sensor's noise (a whole number). Default 1.
    -o, --output FILE       Write the log to FILE instead of standard output.
        --print-scene       Print the scene as JSON instead (a start for your own scene file).
        --print-shapes      Print the scene's surfaces as plain lines instead, one per line: what
                            the firmware test's emulated HC-SR04 listens to (firmware/README.md).
    -h, --help              Print this help.

SCENE FILES:
    JSON in cm, the rig at the origin facing +y (0° = right, 90° = ahead):
      { \"name\": \"desk\", \"objects\": [
          { \"kind\": \"wall\", \"a\": [-150, 120], \"b\": [150, 120] },
          { \"kind\": \"box\", \"centre\": [0, 100], \"width\": 50, \"depth\": 4, \"angle_deg\": 0 },
          { \"kind\": \"round\", \"centre\": [-60, 60], \"radius\": 4, \"label\": \"mug\" },
          { \"kind\": \"round\", \"centre\": [-200, 150], \"radius\": 20, \"label\": \"walker\",
            \"path\": { \"points\": [[200, 150]], \"speed_cm_s\": 40 } } ],
        \"poses\": [ { \"x\": 0, \"y\": 0, \"heading_deg\": 0 } ],
        \"sonar\": { \"noise_cm\": 0.5, \"dropout_probability\": 0.05 } }
    A round object's path (optional) makes it walk from its centre through the points at the
    speed (cm/s), from when the rig starts, then stand at the last point.
    poses (optional) is the rig's path, one pose per sweep; sonar (optional) changes the sensor
    model (see --print-scene for every setting). Coordinates and sizes are limited to ±10000 cm,
    a scene to 1000 objects.

EXIT STATUS:
    0  success    1  unreadable or invalid scene file, or the output cannot be written
    2  bad usage (including an unknown preset)
";

const ANALYZE_HELP: &str = "\
sonarmap analyze — cluster a sonar log and print the object estimates

USAGE:
    sonarmap analyze FILE [--threshold CM] [--min-weight N] [--method sweep|linkage] [--all] [--json]

FILE is a log to read, or `-` for standard input.

OPTIONS:
    -t, --threshold CM      Join two particles when they are at most CM centimetres apart
                            (the paper's equation 2). A number > 0. Default 10.
    -w, --min-weight N      Show only clusters of at least N particles (the certainty). Default 1.
    -m, --method METHOD     sweep (default): the paper's flow — walk each sweep in reading order,
                            a particle joins the current cluster when it is within the threshold
                            of the previous particle, else it starts a new cluster.
                            linkage: order-free single linkage — particles joined by any chain of
                            within-threshold steps share a cluster.
        --estimate EST      mean (default): each object at its cluster's average location (the
                            paper's). arc: on the echo arc — the members' median range at their
                            middle bearing; a wide beam spreads one object on an arc whose mean
                            falls short of it. beam: the arc's, except that an arc whose end
                            borders a nearer cluster (a reading beyond that end is a nearer echo
                            of a cluster of 2 or more) was cut by occlusion: the object is put
                            half a beam inside the free end, θ = θ_free ∓ W/2.
        --beam-width DEG    The sonar's full beam width W for --estimate beam (default 15: the
                            HC-SR04).
        --threshold-rule R  fixed (default): the paper's threshold T at every range. range: the
                            adaptive breakpoint rule, max(T, r·sin Δφ / sin(30° − Δφ) + 3 cm), r
                            the earlier particle's range, Δφ the servo's step between the two
                            (their angle over the readings between them, at most 10°): far
                            objects, sampled sparsely, stay whole (sweep method).
        --bridge N          Up to N particles that break a chain are set aside when one of the
                            next N rejoins the chain's last member (a stray echo inside an arc
                            no longer cuts it in three); the set-aside ones form clusters of their
                            own. Default 0: the paper's flow (sweep method).
        --all               Cluster every particle of the file together instead of sweep by
                            sweep (needs --method linkage); the sweep column then reads `all`.
        --sweeps A-B        Cluster sweeps A to B (1-based) together (two or more need --method
                            linkage; one, e.g. 5-5, either method); the sweep column reads `A-B`.
                            --all is every sweep.
        --pose SWEEPS:X,Y,H Where the rig stood for those sweeps: SWEEPS is N or A-B, X and Y in cm,
                            H the world bearing of the rig's 0° axis in degrees, e.g. 1-12:100,0,90.
                            Wins over `#pose,X,Y,H` records in the log. Sweeps are moved into one
                            world frame; JSON reports how many sweeps and vantage points saw each
                            cluster.
        --estimate-poses    Find where the rig stood at each stop from the sweeps themselves: each
                            stop's objects (its landmarks) are laid onto the map of the stops
                            before (pairs of landmarks matched by their distance, a weighted
                            least-squares fit, a check); the first stop is the world frame (the
                            log's first #pose, or the origin). A stop with fewer than 3 landmarks
                            to rest on, or that fits two ways (a symmetric room), is reported on
                            standard error and keeps the log's pose. --pose wins. JSON lists each
                            stop in vantage_points with its pose, residual and landmarks.
        --stops A-B,C-D     The stops for --estimate-poses, as sweep ranges (default: the log's
                            #stop records, each starting a stop at the next sweep).
        --min-neighbours N  Linkage's density rule (DBSCAN-style): a particle with fewer than N
                            particles (itself included) within the threshold only joins a cluster
                            as its border; it cannot chain two clusters. 1 (default) = plain
                            linkage. Accumulated rooms need it: walls otherwise chain into one.
        --png FILE          Also write the map as PNG (the page's renderer).
        --svg FILE          Also write the map as SVG (the same marks, text as text).
        --size WxH          Size of the PNG/SVG map in px (default 1200x900, at most 8192).
        --particles FILE    Also write every particle with its cluster id as CSV.
        --json              Print JSON (parameters, input counts, clusters, bad lines) instead of CSV.
    -h, --help              Print this help.

DECODER OPTIONS (the page has the same choices):
        --dialect D         auto (default: detected from the first records), sonarmap, lines,
                            period, star, semicolon, colon, paren, labelled, per-sweep
        --units U           cm (default), mm, m, in, us (echo time there and back), us-one-way
        --no-echo V         a value the rig prints for no echo (besides 0 and -), e.g. 308.7
        --max-range CM      ranges beyond this are no echo (default 400: the HC-SR04's limit)
        --angle-offset DEG  our bearing of the rig's 0° (default 0)
        --angle-direction ccw|cw
                            which way the rig's angle grows (default ccw). A rig printing 0° ahead
                            and positive to the right: --angle-offset 90 --angle-direction cw
        --sweep-start DEG, --sweep-step DEG
                            angles of per-sweep records (label,d0,d1,…): the first distance's angle
                            and the step between them (defaults 0 and 1)
        --range-scale S, --range-offset CM
                            the rig's range calibration: range' = S·range + CM, after the units
                            (defaults 1 and 0); `sonarmap calibrate` fits them

INPUT FORMATS (detected from the first records; see --dialect):
    angle,distance   One reading per line: servo angle in degrees (0 = right, 90 = ahead,
                     counter-clockwise) and distance, integer or decimal; 0 or - = no echo; an
                     optional third field is kept as a tag. An optional header line, `#` comment
                     lines, a banner (`Radar Start`), blank lines, LF or CRLF. The log is split into
                     sweeps where the angle turns back, and at the firmware's `#sweep,N` markers.
    other dialects   angle,distance. (no newline) · angle*distance# · angle,distance; ·
                     angle:distance · (angle, distance) · Angle: 30 Distance: 20 cm ·
                     label,d0,d1,…,dN (one sweep per line)
    x,y              A header `x,y` then Cartesian points in cm, already in one frame
                     (one sweep; clustered with --method linkage).
    recording        A sonarmap recording (downloaded from the page): replayed byte for byte
                     with its own decoder settings, giving exactly the readings seen live.
    session file     A session saved by the page: its data, decoder settings and poses are used;
                     the clustering options are this command line's.

OUTPUT:
    CSV on standard output with the header
        sweep,cluster,x_cm,y_cm,range_cm,bearing_deg,weight,spread_cm
    one row per shown cluster (numbers to at most 3 decimals). sweep is 1-based (or `all`),
    cluster is the 1-based id within its sweep, in reading order; x,y is the centroid (the mean
    of the members' positions), weight the particle count, spread the largest distance of a member
    from the centroid.

    Lines that cannot be read are reported on standard error with their line numbers; the rest
    of the file is still analysed.

EXIT STATUS:
    0  success (even with bad lines)    1  unreadable input, or no readings in it
    2  bad usage
";

/// Runs the tool with `args` (without the program name), writing to `out` and `err`.
pub fn run(args: &[OsString], out: &mut dyn Write, err: &mut dyn Write) -> ExitCode {
    let code = match args::parse(args) {
        Ok(Command::Help) => write_all(out, HELP),
        Ok(Command::AnalyzeHelp) => write_all(out, ANALYZE_HELP),
        Ok(Command::Version) => write_all(out, concat!("sonarmap ", env!("CARGO_PKG_VERSION"), "\n")),
        Ok(Command::Analyze(a)) => analyze(&a, out, err),
        Ok(Command::SimulateHelp) => write_all(out, SIMULATE_HELP),
        Ok(Command::Simulate(a)) => simulate(&a, out, err),
        Ok(Command::CalibrateHelp) => write_all(out, calibrate::HELP),
        Ok(Command::Calibrate(a)) => calibrate::run(&a, out, err),
        Ok(Command::TrackHelp) => write_all(out, track::HELP),
        Ok(Command::Track(a)) => track::run(&a, out, err),
        Err(e) => {
            let _ = writeln!(err, "sonarmap: {e}\nRun `sonarmap --help` for usage.");
            2
        }
    };
    ExitCode::from(code)
}

fn write_all(out: &mut dyn Write, text: &str) -> u8 {
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Ok(()) => 0,
        Err(_) => 1,
    }
}

/// `doc` as pretty-printed JSON ending in a newline; when it cannot be written, the message goes
/// to `err` and the exit code is returned.
fn pretty_json(doc: &impl serde::Serialize, err: &mut dyn Write) -> Result<String, u8> {
    serde_json::to_string_pretty(doc).map(|s| s + "\n").map_err(|e| {
        let _ = writeln!(err, "sonarmap: could not format JSON: {e}");
        1
    })
}

fn analyze(a: &AnalyzeArgs, out: &mut dyn Write, err: &mut dyn Write) -> u8 {
    let Prepared { name, log, analysis, stops } = match prepare(a, err) {
        Ok(parts) => parts,
        Err(code) => return code,
    };
    if let Err(message) = write_files(a, &analysis, &log, &name) {
        let _ = writeln!(err, "sonarmap: {message}");
        return 1;
    }
    let text = if a.json {
        let mut doc = export::clusters_json(&analysis, &log, &name);
        doc.range_calibration = Some(a.decoder.range).filter(|r| !r.is_identity());
        let written = match stops {
            // Each stop's estimate in place of the distinct poses.
            Some(stops) => pretty_json(&doc.with_vantage_points(stops::to_json(&stops)), err),
            None => pretty_json(&doc, err),
        };
        match written {
            Ok(s) => s,
            Err(code) => return code,
        }
    } else {
        export::clusters_csv(&analysis)
    };
    write_all(out, &text)
}

/// A file read, decoded and clustered, with its stops' estimates when they were asked for.
struct Prepared {
    name: String,
    log: Log,
    analysis: Analysis,
    stops: Option<Vec<StopEstimate>>,
}

/// Reads, decodes and clusters `a`'s file, reporting bad lines; on failure the message is
/// written to `err` and the exit code returned.
fn prepare(a: &AnalyzeArgs, err: &mut dyn Write) -> Result<Prepared, u8> {
    let name = a.file.display().to_string();
    let input = match read_input(a) {
        Ok(input) => input,
        Err(e) => {
            let _ = writeln!(err, "sonarmap: cannot read {name}: {e}");
            return Err(1);
        }
    };
    let (mut log, mut poses) = match input {
        Input::Decoded(log) => (*log, Vec::new()),
        Input::Whole(bytes) => match decode_whole(&bytes, a.decoder) {
            Ok(parts) => parts,
            Err(e) => {
                let _ = writeln!(err, "sonarmap: cannot read {name}: {e}");
                return Err(1);
            }
        },
    };
    report_bad_lines(&log, &name, err);
    if log.is_empty() {
        let _ = writeln!(
            err,
            "sonarmap: {name} holds no readings (expected lines like `90,42.5`: angle in degrees, distance in cm; \
             or a header `x,y` and points)"
        );
        return Err(1);
    }
    let stops = if a.estimate_poses {
        let estimates = match stops::estimate(a, &log) {
            Ok(e) => e,
            Err((code, message)) => {
                let _ = writeln!(err, "sonarmap: {message}");
                return Err(code);
            }
        };
        stops::report(&estimates, err);
        // The estimates win over the log's pose records; a pose set by hand (a session file's,
        // then --pose) wins over them: later spans win.
        poses.splice(0..0, sonarmap_core::register::stops::spans(&estimates));
        Some(estimates)
    } else {
        None
    };
    poses.extend(a.poses.iter().copied());
    let scope = match (a.all, a.sweeps) {
        (_, Some((first, last))) => Scope::Range { first, last },
        (true, None) => Scope::All,
        (false, None) => Scope::PerSweep,
    };
    let analysis = Analysis::prepared(&log, scope, a.params, poses).and_then(|mut analysis| {
        // Only the particles file looks at the readings again (their lines): otherwise they
        // go before the clustering takes its working memory (a million points: 8 MB).
        if a.particles.is_none() {
            log.forget_data();
        }
        analysis.recluster(a.params).map(|()| analysis)
    });
    let analysis = match analysis {
        Ok(an) => an,
        Err(e) => {
            let _ = writeln!(err, "sonarmap: {e}");
            return Err(2);
        }
    };
    Ok(Prepared { name, log, analysis, stops })
}

/// The scene a `--scene` names: a preset, else a file. Errors carry their exit code.
fn load_scene(name: &str) -> Result<sonarmap_sim::Scene, (u8, String)> {
    use sonarmap_sim::{Scene, MOVING_PRESETS, PRESETS};
    if let Some(scene) = Scene::named(name) {
        return Ok(scene);
    }
    let path = std::path::Path::new(name);
    let looks_like_a_name = !name.contains(['/', '\\', '.']);
    let text = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(_) if looks_like_a_name => {
            let msg = format!(
                "unknown preset `{name}`: choose one of {}, or give a scene file (.json)",
                PRESETS
                    .iter()
                    .chain(MOVING_PRESETS)
                    .chain(sonarmap_sim::tours::TOURS)
                    .copied()
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            return Err((2, msg));
        }
        Err(e) => return Err((1, format!("cannot read scene file {name}: {e}"))),
    };
    let text = String::from_utf8(text).map_err(|_| (1, format!("cannot read scene file {name}: it is not text")))?;
    Scene::from_json(&text).map_err(|e| (1, format!("cannot use scene file {name}: {e}")))
}

fn simulate(a: &SimulateArgs, out: &mut dyn Write, err: &mut dyn Write) -> u8 {
    let scene = match load_scene(&a.scene) {
        Ok(s) => s,
        Err((code, message)) => {
            let _ = writeln!(err, "sonarmap: {message}");
            if code == 2 {
                let _ = writeln!(err, "Run `sonarmap simulate --help` for the presets.");
            }
            return code;
        }
    };
    let bytes = if a.print_scene {
        (scene.to_json() + "\n").into_bytes()
    } else if a.print_shapes {
        sonarmap_sim::plain::plain_text(&scene).into_bytes()
    } else {
        match sonarmap_sim::log_bytes(&scene, a.sweeps, a.dialect, a.seed) {
            Ok(b) => b,
            Err(e) => {
                let _ = writeln!(err, "sonarmap: {e}");
                return 2;
            }
        }
    };
    match &a.output {
        Some(path) => match std::fs::write(path, &bytes) {
            Ok(()) => 0,
            Err(e) => {
                let _ = writeln!(err, "sonarmap: cannot write {}: {e}", path.display());
                1
            }
        },
        None => match out.write_all(&bytes).and_then(|_| out.flush()) {
            Ok(()) => 0,
            Err(_) => 1,
        },
    }
}

/// Writes the requested PNG, SVG and particles files.
fn write_files(a: &AnalyzeArgs, analysis: &Analysis, log: &Log, name: &str) -> Result<(), String> {
    let (w, h) = a.size;
    let layers = sonarmap_render::Layers::default();
    let about = export::provenance_with(analysis, name, a.decoder.range);
    let write = |path: &std::path::Path, bytes: &[u8]| {
        std::fs::write(path, bytes).map_err(|e| format!("cannot write {}: {e}", path.display()))
    };
    if let Some(path) = &a.png {
        let pm = sonarmap_render::export_pixmap(analysis, w, h, layers)
            .ok_or_else(|| format!("cannot draw a {w}x{h} map"))?;
        let png = pm.encode_png().map_err(|e| format!("cannot encode {}: {e}", path.display()))?;
        write(path, &png)?;
    }
    if let Some(path) = &a.svg {
        write(
            path,
            sonarmap_render::export_svg(analysis, w, h, layers, &format!("sonarmap map of {name}"), &about).as_bytes(),
        )?;
    }
    if let Some(path) = &a.particles {
        write(path, export::particles_csv(analysis, log).as_bytes())?;
    }
    Ok(())
}

/// The analysed input: a recording or a page's session file whole (each is parsed as one
/// document), anything else already decoded.
enum Input {
    Whole(Vec<u8>),
    Decoded(Box<Log>),
}

/// How much of the input is read and decoded at a time.
const READ_SLICE: usize = 256 * 1024;

/// Slices read ahead of the decoder: the reader thread fills one while the decoder works on
/// another, and the slices go back and forth instead of being allocated anew.
const SLICES_AHEAD: usize = 2;

/// Reads the input (`-`: standard input). A text log is decoded as it is read, a slice at a
/// time (the decoder gives the same records however its input is cut), so its bytes are never
/// all in memory: a 19 MB file of points no longer costs 19 MB before its points do. The reading
/// (the system's copy of the bytes) runs on a second thread, ahead of the decoding: on a machine
/// with two cores the copy is off the decoder's path (see [`read_ahead`]).
fn read_input(a: &AnalyzeArgs) -> std::io::Result<Input> {
    let mut reader: Box<dyn Read + Send> =
        if a.file.as_os_str() == "-" { Box::new(std::io::stdin()) } else { Box::new(std::fs::File::open(&a.file)?) };
    let mut buf = vec![0u8; READ_SLICE];
    let first = read_slice(&mut reader, &mut buf)?;
    let head = &buf[..first];
    if Recording::is_recording(head) || sonarmap_state::session_file::is_session_file(head) {
        let mut whole = head.to_vec();
        reader.read_to_end(&mut whole)?;
        return Ok(Input::Whole(whole));
    }
    let mut decoder = Decoder::new(a.decoder);
    let mut log = Log::default();
    if first > 0 {
        log.push(&mut decoder, head, None);
    }
    if first == READ_SLICE {
        read_ahead(reader, buf, |slice| {
            log.push(&mut decoder, slice, None);
        })?;
    }
    log.finish(&mut decoder);
    Ok(Input::Decoded(Box::new(log)))
}

/// Reads the rest of `reader` on a second thread, a slice at a time into `SLICES_AHEAD + 1`
/// buffers (`spare` among them) that go back and forth, and hands each slice to `take` here, in
/// order. The first read error ends the input and is returned after the slices read before it.
fn read_ahead(mut reader: Box<dyn Read + Send>, spare: Vec<u8>, mut take: impl FnMut(&[u8])) -> std::io::Result<()> {
    use std::sync::mpsc::sync_channel;
    let (full_tx, full_rx) = sync_channel::<std::io::Result<(Vec<u8>, usize)>>(SLICES_AHEAD);
    let (empty_tx, empty_rx) = sync_channel::<Vec<u8>>(SLICES_AHEAD + 1);
    for _ in 0..SLICES_AHEAD {
        // Cannot fail: the channel has room for every buffer and its receiver is alive.
        let _ = empty_tx.send(vec![0u8; READ_SLICE]);
    }
    let _ = empty_tx.send(spare);
    // Everything moves in, so that however the decoding side ends (a panic included), its
    // channel ends drop and the reader, blocked on them, stops.
    std::thread::scope(move |scope| {
        scope.spawn(move || {
            // Ends when the input does, at an error, or when the decoder side is gone.
            while let Ok(mut buf) = empty_rx.recv() {
                let read = read_slice(&mut reader, &mut buf);
                let last = !matches!(read, Ok(n) if n == READ_SLICE);
                if full_tx.send(read.map(|n| (buf, n))).is_err() || last {
                    break;
                }
            }
        });
        for slice in full_rx {
            let (buf, n) = slice?;
            if n > 0 {
                take(&buf[..n]);
            }
            // The reader may have finished: then the buffer is simply dropped.
            let _ = empty_tx.send(buf);
        }
        Ok(())
    })
}

/// Fills `buf` as far as the input goes (short only at its end); returns the bytes read.
fn read_slice(reader: &mut dyn Read, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match reader.read(&mut buf[filled..]) {
            Ok(0) => break,
            Ok(k) => filled += k,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(e),
        }
    }
    Ok(filled)
}

/// A recording or a session file: its log, and a session file's poses (its decoder settings
/// are its own; the clustering options are this command line's).
fn decode_whole(bytes: &[u8], decoder: DecoderConfig) -> Result<(Log, Vec<PoseSpan>), String> {
    let (data, decoder, poses) = if sonarmap_state::session_file::is_session_file(bytes) {
        let p = sonarmap_state::session_file::read_parts(bytes).map_err(|e| e.to_string())?;
        (std::borrow::Cow::Owned(p.data), DecoderConfig { live: false, ..p.decoder }, p.poses)
    } else {
        (std::borrow::Cow::Borrowed(bytes), decoder, Vec::new())
    };
    let log = Log::from_source(&data, decoder).map_err(|e| e.to_string())?;
    Ok((log, poses))
}

/// How many bad lines are listed on standard error; the count covers all of them.
const LISTED_BAD_LINES: usize = 5;

fn report_bad_lines(log: &Log, name: &str, err: &mut dyn Write) {
    let total = log.stats.bad;
    if total == 0 {
        return;
    }
    let kept = log.readings.len() + log.points.len();
    let _ = writeln!(
        err,
        "sonarmap: warning: {total} bad line{} in {name} (skipped; the other {kept} record{} were analysed)",
        if total == 1 { "" } else { "s" },
        if kept == 1 { "" } else { "s" },
    );
    for b in log.bad_lines.iter().take(LISTED_BAD_LINES) {
        let _ = writeln!(err, "  line {}: {} — `{}`", b.line, b.reason, sonarmap_core::excerpt::excerpt_bytes(&b.raw));
    }
    if total as usize > LISTED_BAD_LINES {
        let _ = writeln!(err, "  … and {} more", total as usize - LISTED_BAD_LINES);
    }
}
