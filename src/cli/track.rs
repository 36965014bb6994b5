//! `sonarmap track`: follow the objects across sweeps (the core's object memory, fed each
//! sweep's shown clusters in turn) and print one row per object per sweep.

use std::io::Write;

use super::args::TrackArgs;
use sonarmap_core::track::report::{csv_row, ObjectRecord, TrackJson, CSV_HEADER};
use sonarmap_core::track::{replay, Clock, ObjectMemory, TrackParams};

/// `sonarmap track --help`.
pub const HELP: &str = "\
sonarmap track — follow the objects across sweeps: stable ids, certainty, motion

USAGE:
    sonarmap track FILE [ANALYZE OPTIONS] [--reading-ms MS] [--json]

Each sweep is clustered as `analyze` clusters it; its shown clusters (after --min-weight) are
then matched to the objects already known, so an object keeps its id from sweep to sweep:

  gate        a cluster may be an object when it lies within the sonar's uncertainty of where
              the object was predicted to be: range σ = 2 cm + 1 % of the range, bearing
              σ = W/√12 (W the --beam-width), so the gate widens across the beam with range
              (Mahalanobis distance, χ² 99 %: d² ≤ 9.21)
  assignment  the cheapest global matching of clusters to objects (the Hungarian method), not
              first come; a second cluster inside the gate of the one an object took joins it
  certainty   the particles of every cluster an object took, summed over the sweeps and
              vantage points that saw it (the paper's weight, carried forward)
  decay       a sweep that looked at an object's bearing (within W/2) and heard only farther
              echoes or none missed it: its certainty halves; after 3 misses it is gone (shown
              `gone` once, then dropped). A nearer echo there (occlusion) is not a miss. An
              object seen only once is dropped at its first miss, or after 2 sweeps unseen.
  motion      a constant-velocity Kalman filter per object (x, y, vx, vy; random acceleration
              σ 0.5 cm/s², velocity σ 40 cm/s at the first sighting); an object is moving when
              its speed is at least 15 cm/s and twice its σ after 3 sightings; its position is
              the filter's once it is seen twice at 15 cm/s or more, else the particle-weighted
              mean of its estimates

    sonarmap simulate --scene person-crossing --sweeps 5 | sonarmap track - --min-weight 3

OPTIONS:
        --reading-ms MS     Time between readings, ms: how the rig's clock is known (speeds are
                            in cm/s). Default: the settle time our firmware's hello line states,
                            else 30 (the firmware's default: a 181-reading sweep in 5.4 s).
        --json              Print JSON instead: the rows, and the final objects with their trails.
    Every option of `analyze` that clusters one sweep (threshold, minimum weight, method,
    estimate, beam width, poses, decoder settings, …) is taken too; not --all or --sweeps.

OUTPUT:
    CSV on standard output with the header
        sweep,object,x_cm,y_cm,certainty,state,speed_cm_s,heading_deg,moving,sightings,
        vantage_points,first_seen,last_seen,cluster
    (one line), one row per remembered object after each sweep, by id. state is tentative
    (seen in one sweep), tracked (seen in this sweep), unseen (not seen, not missed), missing
    (missed in this sweep) or gone; first_seen and last_seen are sweep numbers (1-based);
    cluster is the id (as `analyze` prints it) of the sweep's cluster the object took, empty
    when it took none; heading_deg (the direction of motion, 0 = +x, counter-clockwise) is
    empty unless the object is moving. Numbers to at most 3 decimals.

EXIT STATUS:
    0  success (even with bad lines)    1  unreadable input, or no readings in it
    2  bad usage
";

/// Runs `track`: the rows on standard output, or the reason on standard error.
pub fn run(a: &TrackArgs, out: &mut dyn Write, err: &mut dyn Write) -> u8 {
    let super::Prepared { name, log, analysis, .. } = match super::prepare(&a.analyze, err) {
        Ok(parts) => parts,
        Err(code) => return code,
    };
    if let Err(message) = super::write_files(&a.analyze, &analysis, &log, &name) {
        let _ = writeln!(err, "sonarmap: {message}");
        return 1;
    }
    let clock = match a.reading_ms {
        Some(ms) => Clock { reading_s: ms / 1000.0 },
        None => log.hello.as_deref().and_then(Clock::from_hello).unwrap_or(Clock::DEFAULT),
    };
    let params = TrackParams {
        beam_width_deg: a.analyze.params.beam_width_deg(),
        max_range_cm: a.analyze.decoder.no_echo.max_range_cm,
    };
    let mut csv = format!("{CSV_HEADER}\n");
    let mut doc = TrackJson::new(&name, params, clock, analysis.sweep_count());
    let mut last = 0;
    let memory: ObjectMemory = replay(&analysis, params, clock, |k, memory| {
        last = k;
        for o in memory.objects() {
            if a.analyze.json {
                doc.rows.push(ObjectRecord::of(k, o, false));
            } else {
                csv_row(&mut csv, k, o);
            }
        }
    });
    let text = if a.analyze.json {
        doc.objects = memory.objects().iter().map(|o| ObjectRecord::of(last, o, true)).collect();
        match serde_json::to_string_pretty(&doc) {
            Ok(s) => s + "\n",
            Err(e) => {
                let _ = writeln!(err, "sonarmap: could not format JSON: {e}");
                return 1;
            }
        }
    } else {
        csv
    };
    super::write_all(out, &text)
}
