//! Properties across modules that no single module's tests can state (issue 7, "Trust"):
//!
//! - page = CLI: the page's session and `sonarmap analyze` give the same cluster CSV for the
//!   same log and parameters;
//! - recording → upload → identical clusters: a live session's recording, opened as an upload
//!   and by the CLI, clusters exactly as the live map did, however the bytes were chunked;
//! - the full clustering pipeline under linkage is invariant under permutation of its input;
//! - the fuzz targets' checks ([`sonarmap_fuzzing`]) hold on structured inputs too: any bytes in
//!   any dialect split anywhere, generated recordings, generated point clouds.
//!
//! The unit-level properties (decoder chunking, linkage = brute force, the loader = the
//! whole-file loader) live beside their code.
#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

use proptest::prelude::*;
use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::{cluster, Estimator, Method, Params};
use sonarmap_core::decode::{DecoderConfig, Dialect};
use sonarmap_core::export;
use sonarmap_core::geometry::Point;
use sonarmap_core::log::Log;
use sonarmap_core::reading::Particle;
use sonarmap_state::session::Session;

/// A log of `sweeps` back-and-forth sweeps in our firmware's text, with plateaus, gaps, no-echo
/// readings and the odd bad line, from a list of ranges.
fn sweeps_text(ranges: &[u16], step: usize, hello: bool, marks: bool) -> String {
    let mut s = String::new();
    if hello {
        s.push_str("#sonarmap-rig,1.0,step=1\n");
    }
    let per_sweep = 180 / step + 1;
    for (k, chunk) in ranges.chunks(per_sweep).enumerate() {
        for (i, &r) in chunk.iter().enumerate() {
            let a = if k % 2 == 0 { i * step } else { 180 - i * step };
            match r {
                0 => s.push_str(&format!("{a},-\n")),
                1 => s.push_str("oops\n"),
                r => s.push_str(&format!("{a},{}.{}\n", r / 10, r % 10)),
            }
        }
        if marks {
            s.push_str(&format!("#sweep,{}\n", k + 1));
        }
    }
    s
}

fn ranges() -> impl Strategy<Value = Vec<u16>> {
    // Mostly plateaus (objects), some no-echo (0) and bad (1) readings.
    proptest::collection::vec(prop_oneof![4 => 300u16..700, 4 => 1200u16..1300, 1 => 0u16..2, 1 => 20u16..3990], 0..200)
}

fn method() -> impl Strategy<Value = Method> {
    prop_oneof![Just(Method::Sweep), Just(Method::Linkage)]
}

fn estimator() -> impl Strategy<Value = Estimator> {
    prop_oneof![Just(Estimator::Mean), Just(Estimator::Arc)]
}

/// A file of its own in the temporary folder.
fn temp_file(tag: &str, bytes: &[u8]) -> std::path::PathBuf {
    static NEXT: AtomicUsize = AtomicUsize::new(0);
    let n = NEXT.fetch_add(1, Ordering::Relaxed);
    let path = std::env::temp_dir().join(format!("sonarmap-prop-{}-{tag}-{n}", std::process::id()));
    std::fs::write(&path, bytes).expect("temp file");
    path
}

/// `sonarmap analyze` on `bytes`: its standard output, or its exit code and standard error.
fn cli_csv(bytes: &[u8], args: &[String]) -> Result<String, String> {
    let path = temp_file("in", bytes);
    let out = Command::new(env!("CARGO_BIN_EXE_sonarmap"))
        .arg("analyze")
        .arg(&path)
        .args(args)
        .output()
        .expect("the binary runs");
    let _ = std::fs::remove_file(&path);
    if out.status.success() {
        Ok(String::from_utf8_lossy(&out.stdout).into_owned())
    } else {
        Err(format!("exit {:?}: {}", out.status.code(), String::from_utf8_lossy(&out.stderr)))
    }
}

/// The CLI options for these parameters.
fn cli_args(t: f64, w: u64, m: Method, e: Estimator, sweeps: Option<(usize, usize)>) -> Vec<String> {
    let mut a = vec![
        "--threshold".to_string(),
        format!("{t}"),
        "--min-weight".into(),
        w.to_string(),
        "--method".into(),
        m.name().into(),
        "--estimate".into(),
        e.name().into(),
    ];
    if let Some((first, last)) = sweeps {
        a.extend(["--sweeps".to_string(), format!("{first}-{last}")]);
    }
    a
}

/// The page's session with the controls set as a user would set them.
fn page(bytes: &[u8], t: f64, w: u64, m: Method, e: Estimator, sweeps: Option<(usize, usize)>) -> Session {
    let mut s = Session::open("log.txt", bytes, Params::default()).expect("the log opens");
    s.set_threshold(t).expect("threshold");
    s.set_min_weight(w).expect("min weight");
    s.set_method(m).expect("method");
    s.set_estimator(e).expect("estimate");
    if sweeps.is_some() {
        s.set_accumulate(sweeps).expect("accumulate");
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// The page (its session, what its table lists and its CSV export) and the CLI give the
    /// same clusters for the same log and parameters, per sweep and accumulated.
    #[test]
    fn page_equals_cli(
        r in ranges(), step in 1usize..8, marks in any::<bool>(), t in 1u32..400, w in 1u64..6,
        m in method(), e in estimator(), accumulate in any::<bool>(),
    ) {
        let text = sweeps_text(&r, step, true, marks);
        let t = f64::from(t) / 8.0; // eighths of a cm: exact in binary and in the CLI's decimal
        let probe = Session::open("log.txt", text.as_bytes(), Params::default());
        let Ok(probe) = probe else {
            // No readings: the CLI refuses it too.
            prop_assert!(cli_csv(text.as_bytes(), &[]).is_err());
            return Ok(());
        };
        let n = probe.sweep_count();
        let sweeps = (accumulate && n >= 1).then(|| (1.max(n / 3), n));
        let m = if sweeps.is_some() { Method::Linkage } else { m };
        let s = page(text.as_bytes(), t, w, m, e, sweeps);
        prop_assert_eq!(s.rows(), export::rows(s.analysis()), "the table lists the exported rows");
        let cli = cli_csv(text.as_bytes(), &cli_args(t, w, m, e, sweeps));
        prop_assert_eq!(cli, Ok(export::clusters_csv(s.analysis())));
    }

    /// A live session's recording, uploaded to the page and given to the CLI, clusters as the
    /// live map did; and the live map equals the stream decoded in one piece.
    #[test]
    fn recording_upload_and_cli_equal_live(
        r in ranges(), hello in any::<bool>(), cuts in proptest::collection::vec(any::<prop::sample::Index>(), 0..12),
        restart in proptest::option::of(any::<prop::sample::Index>()), t in 2u32..40, m in method(),
    ) {
        let text = sweeps_text(&r, 3, hello, true);
        let bytes = text.as_bytes();
        let params = Params::new(f64::from(t), 1, m).expect("valid");
        let config = DecoderConfig::default();
        let mut points: Vec<usize> = cuts.iter().map(|c| c.index(bytes.len() + 1)).collect();
        points.push(bytes.len());
        points.sort_unstable();
        let restart_at = restart.map(|i| points[i.index(points.len())]);
        let mut live = Session::live("rig", config, params);
        let mut at = 0;
        for (k, &p) in points.iter().enumerate() {
            if Some(at) == restart_at && at > 0 {
                live.end_live();
                live.resume_live(k as f64 * 10.25);
            }
            live.push_bytes(&bytes[at..p], k as f64 * 10.25 + 0.0625);
            at = p;
        }
        live.end_live();
        let live_csv = export::clusters_csv(live.analysis());
        if restart_at.is_none() {
            let whole = Log::from_bytes_with(bytes, DecoderConfig { live: true, ..config });
            let whole = Analysis::new(&whole, Scope::PerSweep, params).expect("clusters");
            prop_assert_eq!(&export::clusters_csv(&whole), &live_csv, "chunking changed the live map");
        }
        let recording = live.recording().expect("a live session records").to_text();
        match Session::open("rec.txt", recording.as_bytes(), params) {
            Ok(uploaded) => {
                prop_assert_eq!(uploaded.log().readings.len(), live.log().readings.len());
                prop_assert_eq!(&export::clusters_csv(uploaded.analysis()), &live_csv, "the upload differs");
                let cli = cli_csv(recording.as_bytes(), &cli_args(f64::from(t), 1, m, Estimator::Mean, None));
                prop_assert_eq!(cli.as_ref(), Ok(&live_csv), "the CLI differs");
            }
            Err(_) => prop_assert!(live.log().is_empty(), "a recording of readings does not open"),
        }
    }

    /// Linkage clusters (members, weights, estimates to rounding) do not depend on the order of
    /// the particles: only their ids do.
    #[test]
    fn linkage_pipeline_is_invariant_under_permutation(
        pts in proptest::collection::vec((-400.0f64..400.0, -400.0f64..400.0), 0..150),
        t in 0.5f64..40.0, min_n in 1u64..5, seed in any::<u64>(),
    ) {
        let n = pts.len();
        let mut perm: Vec<usize> = (0..n).collect();
        let mut s = seed | 1;
        for i in (1..n).rev() {
            s ^= s << 13; s ^= s >> 7; s ^= s << 17;
            perm.swap(i, (s % (i as u64 + 1)) as usize);
        }
        let particles = |order: &[usize]| -> Vec<Particle> {
            order.iter().map(|&i| Particle::new(Point::new(pts[i].0, pts[i].1), i, 0)).collect()
        };
        let identity: Vec<usize> = (0..n).collect();
        let params = Params::new(t, 1, Method::Linkage).expect("valid").with_min_neighbours(min_n).expect("valid");
        // Members as original point indices (the `reading` field carries them), sorted.
        let groups = |order: &[usize]| {
            let ps = particles(order);
            let mut g: Vec<(Vec<u32>, f64, f64)> = cluster(&ps, &params)
                .iter()
                .map(|c| {
                    let mut m: Vec<u32> = c.members.iter().map(|&k| ps[k as usize].reading).collect();
                    m.sort_unstable();
                    (m, c.centroid.x, c.centroid.y)
                })
                .collect();
            g.sort_by(|a, b| a.0.cmp(&b.0));
            g
        };
        let (a, b) = (groups(&identity), groups(&perm));
        prop_assert_eq!(a.len(), b.len());
        for (x, y) in a.iter().zip(&b) {
            prop_assert_eq!(&x.0, &y.0);
            prop_assert!((x.1 - y.1).abs() < 1e-9 && (x.2 - y.2).abs() < 1e-9, "centroids {:?} {:?}", x, y);
        }
    }

    /// The decoder's fuzz check (whole = cut = byte by byte = timed; auto = its chosen dialect;
    /// every record counted) on arbitrary bytes under every dialect and setting.
    #[test]
    fn decode_check_holds_on_any_bytes(data in proptest::collection::vec(any::<u8>(), 0..600)) {
        prop_assert_eq!(sonarmap_fuzzing::check_decode(&data), Ok(()));
    }

    /// The same check on text that looks like every dialect, mixed.
    #[test]
    fn decode_check_holds_on_mixed_dialects(
        head in proptest::collection::vec(any::<u8>(), 3..12),
        parts in proptest::collection::vec(prop_oneof![
            "[0-9]{1,3},[0-9]{1,3}(\\.[0-9])?[\\n.;]", "[0-9]{1,3}\\*[0-9]{1,3}#", "\\([0-9]{1,3}, [0-9]{1,3}\\)\\n",
            "Angle: [0-9]{1,3} Distance: [0-9]{1,3} cm\\n", "[0-9]{1,3}:[0-9]{1,3}\\r?\\n", "#sweep,[0-9]\\n",
            "#pose,[0-9-]{1,3},[0-9]{1,3},[0-9]{1,2}\\n", "[a-z]{0,3},[0-9]{1,3},[0-9]{1,3},[0-9]{1,3}\\n", "[ -~]{0,8}\\n",
        ], 0..60),
    ) {
        let mut data = head;
        data[2] %= 8;
        data.truncate(3 + 2 * usize::from(data[2]));
        data.resize(3 + 2 * usize::from(data[2]), 7);
        data.extend(parts.concat().into_bytes());
        prop_assert_eq!(sonarmap_fuzzing::check_decode(&data), Ok(()));
    }
}

/// Found by the property above: a reading at the maximum range in metres, calibrated upwards
/// (scale 1.015, offset 0.5 cm), lies beyond the maximum, which applies to what the rig printed.
#[test]
fn a_calibrated_reading_at_the_maximum_range_passes_the_decode_check() {
    let mut data = vec![47, 174, 0];
    data.extend_from_slice(b"(0, 4)\n");
    assert_eq!(sonarmap_fuzzing::check_decode(&data), Ok(()));
}

/// Recordings written by the page, with restarts, replay identically through the loaders'
/// fuzz check (whole = in slices, written = read back, session files reopen).
#[test]
fn recording_check_holds_on_page_recordings() {
    for (k, dialect) in Dialect::ALL.iter().enumerate() {
        let config = DecoderConfig { dialect: *dialect, ..DecoderConfig::default() };
        let mut live = Session::live("rig", config, Params::default());
        let text = sweeps_text(&[600, 610, 0, 620, 1250, 1251, 1, 1252, 700], 30, k % 2 == 0, true);
        for (i, c) in text.as_bytes().chunks(7 + k).enumerate() {
            if i == 5 {
                live.end_live();
                live.resume_live(i as f64 * 3.0);
            }
            live.push_bytes(c, i as f64 * 3.0 + 0.5);
        }
        let rec = live.recording().expect("recorded").to_text();
        let mut data = vec![0u8, 0, 0, 3, 9, 0, 40, 0, 200, 0];
        data.extend_from_slice(rec.as_bytes());
        assert_eq!(sonarmap_fuzzing::check_recording(&data), Ok(()), "{dialect}");
    }
}
