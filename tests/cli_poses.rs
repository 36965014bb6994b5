//! `sonarmap analyze --estimate-poses`, run for real: a rig carried round a room with `#stop`
//! lines is placed stop by stop, the JSON lists each stop in `vantage_points`, the refusals are
//! told on standard error, and the options' mistakes have messages a user can act on.
#![cfg(not(target_arch = "wasm32"))]

use std::io::Write;
use std::process::{Command, Output, Stdio};

fn sonarmap(args: &[&str], input: &[u8]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sonarmap"))
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    child.stdin.take().expect("stdin").write_all(input).expect("writes");
    child.wait_with_output().expect("finishes")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn tour(name: &str, sweeps: &str) -> Vec<u8> {
    let out = sonarmap(&["simulate", "--scene", name, "--sweeps", sweeps], b"");
    assert!(out.status.success(), "{}", text(&out.stderr));
    out.stdout
}

#[test]
fn a_carried_rig_is_placed_stop_by_stop() {
    let log = tour("room-tour", "8");
    assert_eq!(text(&log).matches("#stop").count(), 3);
    let out = sonarmap(&["analyze", "-", "--estimate-poses", "--min-weight", "3", "--json"], &log);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let stops = doc["vantage_points"].as_array().expect("a list of stops");
    let status: Vec<&str> = stops.iter().map(|s| s["status"].as_str().expect("status")).collect();
    assert_eq!(status, ["world", "placed", "placed", "not enough landmarks"]);
    // The second stop stood at (70, 10), turned 12°.
    let pose = &stops[1]["pose"];
    let (x, y, h) =
        (pose["x"].as_f64().expect("x"), pose["y"].as_f64().expect("y"), pose["heading_deg"].as_f64().expect("h"));
    assert!((x - 70.0).hypot(y - 10.0) < 5.0 && (h - 12.0).abs() < 2.0, "{pose}");
    assert_eq!(stops[1]["sweeps"], serde_json::json!([3, 4]));
    assert!(stops[1]["residual_cm"].as_f64().expect("residual") < 5.0);
    assert!(stops[1]["rests_on"].as_array().expect("landmarks").len() >= 3);
    assert!(stops[3]["pose"].is_null());
    // Standard error tells each stop's outcome, and what to do about the one refused.
    let err = text(&out.stderr);
    assert!(err.contains("stop 2 (sweeps 3-4") && err.contains("placed at"), "{err}");
    assert!(
        err.contains("stop 4 (sweeps 7-8") && err.contains("not enough landmarks") && err.contains("--pose"),
        "{err}"
    );
}

#[test]
fn the_estimates_move_the_sweeps_into_one_map() {
    let log = tour("room-tour", "6");
    let args = ["analyze", "-", "--min-weight", "3", "--method", "linkage", "--all", "--min-neighbours", "3", "--json"];
    let clusters = |extra: &[&str]| {
        let out = sonarmap(&[&args[..], extra].concat(), &log);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        doc["clusters_shown"].as_u64().expect("count")
    };
    // Unplaced, the three stops' views lie on top of each other at the origin, each object
    // three times over; placed, they fall together.
    let (unplaced, placed) = (clusters(&[]), clusters(&["--estimate-poses"]));
    assert!(placed < unplaced, "{placed} clusters placed, {unplaced} not");
}

#[test]
fn a_symmetric_room_is_ambiguous_and_keeps_the_log_s_pose() {
    let out =
        sonarmap(&["analyze", "-", "--estimate-poses", "--min-weight", "3", "--json"], &tour("symmetric-room", "4"));
    assert!(out.status.success(), "{}", text(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let stop = &doc["vantage_points"][1];
    assert_eq!(stop["status"], "ambiguous");
    assert!(stop["pose"].is_null());
    assert_eq!(stop["candidates"].as_array().expect("two placements").len(), 2);
    assert!(text(&out.stderr).contains("ambiguous"), "{}", text(&out.stderr));
}

#[test]
fn stops_can_be_given_and_mistakes_are_explained() {
    let log = tour("room-tour", "6");
    // Sweep ranges work like #stop records.
    let out = sonarmap(&["analyze", "-", "--estimate-poses", "--stops", "1-2,3-4,5-6", "--min-weight", "3"], &log);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_eq!(text(&out.stderr).matches("placed at").count(), 2, "{}", text(&out.stderr));
    let refused = |args: &[&str], input: &[u8], says: &str| {
        let out = sonarmap(args, input);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", text(&out.stderr));
        assert!(text(&out.stderr).contains(says), "{args:?}: {}", text(&out.stderr));
    };
    refused(&["analyze", "-", "--stops", "1-2"], &log, "--estimate-poses");
    refused(&["analyze", "-", "--estimate-poses", "--stops", "1-3,3-4"], &log, "overlaps");
    refused(&["analyze", "-", "--estimate-poses", "--stops", "1-2,3-9"], &log, "past the log's 6 sweeps");
    refused(&["analyze", "-", "--estimate-poses", "--stops", "x"], &log, "sweep range");
    refused(&["analyze", "-", "--estimate-poses"], b"90,50\n91,50\n", "#stop");
}
