//! `sonarmap track` run for real: its help, its JSON, its usage errors, and a simulated person
//! crossing the room followed as one moving object. (Its CSV is checked byte for byte against
//! the independent reference by the `i18-*` fixture cases, in `cli.rs`.)
#![cfg(not(target_arch = "wasm32"))]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn sonarmap(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sonarmap")).args(args).output().expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn fixture(case: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(case).join("input.txt")
}

#[test]
fn help_names_the_rules() {
    let out = sonarmap(&["track", "--help"]);
    assert!(out.status.success());
    let help = text(&out.stdout);
    for word in
        ["gate", "assignment", "certainty", "decay", "motion", "--reading-ms", "sweep,object,x_cm,y_cm,certainty,state"]
    {
        assert!(help.contains(word), "{word}");
    }
    assert!(text(&sonarmap(&["--help"]).stdout).contains("sonarmap track FILE"));
}

#[test]
fn json_holds_the_rows_and_the_final_objects_with_their_trails() {
    let input = fixture("i18-track");
    let path = input.to_str().expect("utf-8");
    let csv = text(&sonarmap(&["track", path]).stdout);
    let out = sonarmap(&["track", path, "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let rows = doc["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), csv.lines().count() - 1, "one row per CSV line");
    assert_eq!(doc["sweeps"], 7);
    assert_eq!(doc["reading_ms"], 30.0);
    let objects = doc["objects"].as_array().expect("objects");
    let last: Vec<u64> = csv
        .lines()
        .filter(|l| l.starts_with("7,"))
        .map(|l| l.split(',').nth(1).unwrap_or("").parse().unwrap_or(0))
        .collect();
    let ids: Vec<u64> = objects.iter().map(|o| o["object"].as_u64().unwrap_or(0)).collect();
    assert_eq!(ids, last);
    let can = objects.iter().find(|o| o["state"] == "tracked").expect("the can that stays");
    assert_eq!(can["trail"].as_array().map(Vec::len), can["sightings"].as_u64().map(|n| n as usize));
}

#[test]
fn usage_errors_say_what_to_change() {
    let input = fixture("i18-track");
    let path = input.to_str().expect("utf-8");
    for (args, says) in [
        (vec!["track", path, "--all"], "track follows the objects sweep by sweep"),
        (vec!["track", path, "--sweeps", "1-3"], "drop --sweeps"),
        (vec!["track", path, "--reading-ms", "0"], "above 0"),
        (vec!["track", path, "--reading-ms", "soon"], "takes a number"),
        (vec!["track"], "needs a FILE"),
    ] {
        let out = sonarmap(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(text(&out.stderr).contains(says), "{args:?}: {}", text(&out.stderr));
    }
    assert!(text(&sonarmap(&["analyze", path, "--reading-ms", "30"]).stderr).contains("unknown option"));
}

#[test]
fn a_simulated_person_crossing_is_one_moving_object() {
    let dir = std::env::temp_dir().join(format!("sonarmap-track-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let log = dir.join("crossing.txt");
    let log = log.to_str().expect("utf-8");
    let out = sonarmap(&["simulate", "--scene", "person-crossing", "--sweeps", "4", "-o", log]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = sonarmap(&["track", log, "--min-weight", "3"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = text(&out.stdout);
    let moving: std::collections::BTreeSet<&str> = csv
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(8) == Some("true"))
        .filter_map(|l| l.split(',').nth(1))
        .collect();
    assert_eq!(moving.len(), 1, "{csv}");
    // Its speed: the walk is 35 cm/s; the clock came from the simulator's hello line.
    let speed: f64 = csv
        .lines()
        .rfind(|l| l.split(',').nth(8) == Some("true"))
        .and_then(|l| l.split(',').nth(6))
        .and_then(|v| v.parse().ok())
        .expect("a speed");
    assert!((speed - 35.0).abs() <= 7.0, "{speed}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Page = CLI on the moving presets: `sonarmap simulate --scene NAME --sweeps 4` prints the bytes
/// whose digests the simulator's test holds the page's rig to (natively and in the browser:
/// `rig::tests::the_moving_presets_give_the_same_bytes_in_the_page_and_the_cli`).
#[test]
fn the_moving_presets_simulate_the_pages_bytes() {
    for (name, want) in sonarmap_sim::rig::MOVING_DIGESTS {
        let out = sonarmap(&["simulate", "--scene", name, "--sweeps", "4"]);
        assert!(out.status.success(), "{name}: {}", text(&out.stderr));
        let digest = out
            .stdout
            .iter()
            .fold(0xcbf2_9ce4_8422_2325u64, |h, &b| (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3));
        assert_eq!(digest, want, "{name}: {digest:#x}");
    }
}
