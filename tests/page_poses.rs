//! Page = CLI for the poses estimated from the sweeps (issue 19): the page's state, on the log a
//! rig carried round a room writes, asks the pose search (the worker's half, run here on what
//! the page posts: the log's bytes, its decoder and clustering settings) for what `sonarmap analyze --estimate-poses --json` lists in
//! `vantage_points`, to the bit; the page keeps the answer's poses and residuals as they are, and
//! once its placements are accepted it fuses the CLI's clusters.
#![cfg(not(target_arch = "wasm32"))]

use std::process::Command;

use sonarmap_core::cluster::{Method, Params};
use sonarmap_state::session::{answer, Session};

fn sonarmap(args: &[&str]) -> Vec<u8> {
    let out = Command::new(env!("CARGO_BIN_EXE_sonarmap")).args(args).output().expect("the binary runs");
    assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    out.stdout
}

/// The options the page's accumulated view matches.
const OPTIONS: [&str; 7] = ["--min-weight", "3", "--method", "linkage", "--all", "--min-neighbours", "3"];

fn page(log: &[u8]) -> Session {
    let params =
        Params::default().with_method(Method::Linkage).with_min_weight(3).and_then(|p| p.with_min_neighbours(3));
    let mut s = Session::open("tour.txt", log, params.expect("valid")).expect("opens");
    s.set_accumulate(Some((1, s.sweep_count()))).expect("accumulates");
    s
}

#[test]
fn the_page_estimates_the_cli_s_vantage_points_and_fuses_its_clusters() {
    for (scene, sweeps) in [("room-tour", "8"), ("table-walk", "8"), ("symmetric-room", "4")] {
        let dir = std::env::temp_dir().join(format!("sonarmap-page-poses-{}-{scene}", std::process::id()));
        let log = sonarmap(&["simulate", "--scene", scene, "--sweeps", sweeps]);
        std::fs::write(&dir, &log).expect("writes");
        let path = dir.to_str().expect("a path");
        let cli: serde_json::Value = serde_json::from_slice(&sonarmap(
            &[&["analyze", path, "--estimate-poses", "--json"], &OPTIONS[..]].concat(),
        ))
        .expect("json");
        let mut s = page(&log);
        // What the page posts, what its worker answers, what the page keeps.
        let params = s.analysis().params();
        let decoder = s.preferences().decoder.to_words();
        let a = answer::answer(&log, "tour.txt", &decoder, &params.to_words(), &[]).expect("answers");
        let json: Vec<_> = a.estimates.iter().enumerate().map(|(k, e)| e.to_json(k)).collect();
        // Read back through the same (not correctly rounded) JSON reader as the CLI's text.
        let ours: serde_json::Value =
            serde_json::from_str(&serde_json::to_string(&json).expect("serialises")).expect("json");
        assert_eq!(ours, cli["vantage_points"], "{scene}");
        s.take_estimates(params, &a.numbers(), a.words()).expect("takes");
        let kept: Vec<_> = s.estimates().iter().map(|e| (e.pose, e.residual_cm)).collect();
        let theirs: Vec<_> = json.iter().map(|j| (j.pose, j.residual_cm)).collect();
        assert_eq!(kept, theirs, "{scene}: the page keeps the answer's poses and residuals to the bit");
        // Accepted, the placed stops fuse as the CLI fuses them.
        s.accept_all_stops().expect("accepts");
        let rows = s.rows();
        let theirs = cli["clusters"].as_array().expect("clusters");
        assert_eq!(rows.len(), theirs.len(), "{scene}");
        for (r, t) in rows.iter().zip(theirs) {
            let field = |k: &str| t[k].as_f64().unwrap_or(f64::NAN);
            // To the JSON reader's last bit.
            let near = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(1.0);
            assert!(near(r.x_cm, field("x_cm")) && near(r.y_cm, field("y_cm")), "{scene}: {r:?} {t}");
            assert_eq!(r.weight as f64, field("weight"), "{scene}");
        }
        if scene == "symmetric-room" {
            assert_eq!(a.estimates[1].status(), "ambiguous");
            assert_eq!(s.analysis().spans().len(), 1, "only the world stop is in use");
        }
        let _ = std::fs::remove_file(&dir);
    }
}
