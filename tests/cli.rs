//! The `sonarmap` binary, run for real on the fixture folders and on hand-made command lines.
#![cfg(not(target_arch = "wasm32"))]

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn sonarmap(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sonarmap")).args(args).output().expect("the binary runs")
}

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

#[test]
fn every_fixture_case() {
    let mut cases: Vec<PathBuf> = fs::read_dir(fixtures())
        .expect("fixtures folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    cases.sort();
    assert!(cases.len() >= 8, "fixture cases found: {cases:?}");
    let mut failures = Vec::new();
    for case in &cases {
        let name = case.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let args_text = fs::read_to_string(case.join("args")).unwrap_or_default();
        let input = case.join("input.txt");
        let command = fs::read_to_string(case.join("command")).map_or("analyze".to_string(), |c| c.trim().to_string());
        let mut args = vec![command.as_str(), input.to_str().expect("utf-8 path")];
        args.extend(args_text.split_whitespace());
        let out = sonarmap(&args);
        let want_exit: i32 = fs::read_to_string(case.join("exit")).map_or(0, |s| s.trim().parse().expect("exit file"));
        let (stdout, stderr) = (text(&out.stdout), text(&out.stderr));
        if out.status.code() != Some(want_exit) {
            failures.push(format!("{name}: exit {:?}, want {want_exit}; stderr: {stderr}", out.status.code()));
        }
        if let Ok(want) = fs::read_to_string(case.join("stdout.csv")) {
            if stdout != want {
                failures.push(format!("{name}: stdout differs\n--- got\n{stdout}--- want\n{want}"));
            }
        }
        match fs::read_to_string(case.join("stderr")) {
            Ok(lines) => {
                for line in lines.lines().filter(|l| !l.is_empty()) {
                    if !stderr.contains(line) {
                        failures.push(format!("{name}: stderr lacks `{line}`; got:\n{stderr}"));
                    }
                }
            }
            Err(_) if !stderr.is_empty() => failures.push(format!("{name}: unexpected stderr: {stderr}")),
            Err(_) => {}
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

#[test]
fn json_carries_parameters_counts_and_the_same_clusters_as_csv() {
    let input = fixtures().join("there-and-back/input.txt");
    let path = input.to_str().expect("utf-8 path");
    let out = sonarmap(&["analyze", path, "--json", "--threshold", "10"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    assert_eq!(doc["parameters"]["threshold_cm"], 10.0);
    assert_eq!(doc["parameters"]["min_weight"], 1);
    assert_eq!(doc["parameters"]["method"], "sweep");
    assert_eq!(doc["input"]["sweeps"], 2);
    assert_eq!(doc["input"]["readings"], 23);
    assert_eq!(doc["input"]["particles"], 14);
    assert!(doc["source"].as_str().is_some_and(|s| s.ends_with("input.txt")));
    let csv = text(&sonarmap(&["analyze", path]).stdout);
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    let clusters = doc["clusters"].as_array().expect("clusters array");
    assert_eq!(clusters.len(), rows.len());
    for (c, row) in clusters.iter().zip(rows) {
        let cols: Vec<&str> = row.split(',').collect();
        assert_eq!(c["sweep"].to_string(), cols[0]);
        assert_eq!(c["cluster"].to_string(), cols[1]);
        let x = c["x_cm"].as_f64().expect("x");
        assert!((x - cols[2].parse::<f64>().expect("csv x")).abs() <= 0.0005);
        assert_eq!(c["weight"].to_string(), cols[6]);
    }
}

#[test]
fn all_reports_the_sweep_as_all_in_json_too() {
    let input = fixtures().join("linkage-all/input.txt");
    let out = sonarmap(&["analyze", input.to_str().expect("utf-8"), "--method", "linkage", "--all", "--json"]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
    assert_eq!(doc["parameters"]["scope"], "all");
    assert!(doc["clusters"].as_array().expect("array").iter().all(|c| c["sweep"] == "all"));
}

#[test]
fn reads_standard_input() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_sonarmap"))
        .args(["analyze", "-"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn");
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().expect("stdin");
        stdin.write_all(b"90,50\n91,50\n").expect("write");
    }
    let out = child.wait_with_output().expect("wait");
    assert!(out.status.success());
    assert_eq!(text(&out.stdout).lines().count(), 2);
}

#[test]
fn usage_errors_exit_2_with_a_hint() {
    for args in [
        vec![],
        vec!["frobnicate"],
        vec!["analyze"],
        vec!["analyze", "x.txt", "--threshold", "0"],
        vec!["analyze", "x.txt", "--threshold", "-5"],
        vec!["analyze", "x.txt", "--threshold", "nan"],
        vec!["analyze", "x.txt", "--min-weight", "0"],
        vec!["analyze", "x.txt", "--method", "kmeans"],
        vec!["analyze", "x.txt", "--estimate", "median"],
        vec!["analyze", "x.txt", "--bogus"],
    ] {
        let out = sonarmap(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.starts_with("sonarmap: ") && err.contains("--help"), "{args:?}: {err}");
        assert!(out.stdout.is_empty());
    }
    let err = text(&sonarmap(&["analyze", "x.txt", "--threshold", "0"]).stderr);
    assert!(err.contains("greater than 0"), "{err}");
}

/// The arc estimate puts each object on its echo arc: the same clusters, at the arcs' ranges.
#[test]
fn the_arc_estimate_moves_objects_out_to_their_echo_arcs() {
    // One object seen across a 30° beam at 100 cm (a constant-range arc), one at 50 cm.
    let dir = std::env::temp_dir().join(format!("sonarmap-arc-{}", std::process::id()));
    fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("arc.txt");
    let log: String = (0..=180)
        .map(|a| match a {
            45..=75 => format!("{a},100\n"),
            120..=130 => format!("{a},50\n"),
            _ => format!("{a},0\n"),
        })
        .collect();
    fs::write(&file, log).expect("write");
    let input = file.to_str().expect("utf-8");
    let rows = |est: &str| -> Vec<Vec<String>> {
        let out = sonarmap(&["analyze", input, "--estimate", est, "--json"]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        assert_eq!(doc["parameters"]["estimate"], est);
        let out = sonarmap(&["analyze", input, "--estimate", est]);
        text(&out.stdout).lines().skip(1).map(|l| l.split(',').map(str::to_string).collect()).collect()
    };
    let (mean, arc) = (rows("mean"), rows("arc"));
    let cells = |rows: &[Vec<String>], k: usize| -> Vec<String> { rows.iter().map(|r| r[k].clone()).collect() };
    assert_eq!(cells(&mean, 6), ["31", "11"], "same clusters, same weights");
    assert_eq!(cells(&arc, 6), ["31", "11"]);
    assert_eq!(cells(&arc, 4), ["100", "50"], "on the arcs");
    assert_eq!(cells(&arc, 5), ["60", "125"], "at their middle bearings");
    let short: Vec<f64> = cells(&mean, 4).iter().map(|r| r.parse().expect("a range")).collect();
    assert!(short[0] < 99.0 && short[1] < 50.0, "the means fall inside the arcs: {short:?}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn unreadable_input_exits_1() {
    let out = sonarmap(&["analyze", "/definitely/not/here.txt"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read /definitely/not/here.txt"));
}

#[test]
fn binary_garbage_is_reported_not_a_crash() {
    let dir = std::env::temp_dir().join(format!("sonarmap-cli-{}", std::process::id()));
    fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("garbage.bin");
    let mut bytes: Vec<u8> = (0..=255u8).cycle().take(10_000).collect();
    bytes.extend_from_slice(b"\n90,50\n91,50.5\n");
    fs::write(&file, &bytes).expect("write");
    let out = sonarmap(&["analyze", file.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("bad line"));
    assert_eq!(text(&out.stdout).lines().count(), 2, "the good lines after the garbage are kept");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn help_documents_every_option() {
    let out = sonarmap(&["--help"]);
    assert!(out.status.success());
    let help = text(&sonarmap(&["analyze", "--help"]).stdout);
    for word in ["--threshold", "--min-weight", "--method", "--all", "--json", "x,y", "angle,distance", "EXIT STATUS"] {
        assert!(help.contains(word), "help lacks {word}");
    }
    assert!(text(&sonarmap(&["--version"]).stdout).starts_with("sonarmap "));
}

/// The real recorded sweeps in ../shared/data/real (not part of the repository): skipped with a
/// message where absent. Each of its lines is one sweep of 90 readings from 120° down to 31°.
#[test]
fn real_recorded_sweeps_keep_plateaus_weighty() {
    let real = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/real/door-detection-sweeps.csv");
    let Ok(csv) = fs::read_to_string(&real) else {
        eprintln!("skipped: {} is absent (it lives in the shared folder beside the project)", real.display());
        return;
    };
    // Convert to our angle,distance dialect: alternate directions so each line is its own sweep.
    let mut log = String::from("angle,distance\n");
    for (i, line) in csv.lines().skip(1).take(40).enumerate() {
        let mut readings: Vec<(i32, &str)> =
            line.split(',').skip(1).enumerate().map(|(k, d)| (120 - k as i32, d)).collect();
        if i % 2 == 1 {
            readings.reverse();
        }
        for (a, d) in readings {
            log.push_str(&format!("{a},{d}\n"));
        }
    }
    let dir = std::env::temp_dir().join(format!("sonarmap-real-{}", std::process::id()));
    fs::create_dir_all(&dir).expect("temp dir");
    let file = dir.join("real.csv");
    fs::write(&file, log).expect("write");
    let out = sonarmap(&["analyze", file.to_str().expect("utf-8"), "--json", "--min-weight", "5"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(doc["input"]["sweeps"], 40);
    let shown = doc["clusters"].as_array().expect("array");
    let total = doc["clusters_total"].as_u64().expect("total");
    // Clutter (single spikes, 5–9 cm ringing) breaks the chains into many light clusters that
    // the minimum weight hides; the wall plateaus survive as a few heavy ones in most sweeps.
    assert!(shown.len() >= 20, "plateaus found: {}", shown.len());
    assert!((shown.len() as u64) * 10 < total, "{} shown of {total}: clutter is hidden", shown.len());
    let heavy = shown.iter().filter(|c| c["weight"].as_u64().is_some_and(|w| w >= 10)).count();
    assert!(heavy >= 5, "long plateaus of at least 10 readings: {heavy}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn reads_the_page_s_session_files_with_their_decoder_settings_and_poses() {
    use sonarmap_core::cluster::Params;
    use sonarmap_core::decode::DecoderConfig;
    use sonarmap_core::pose::{Pose, PoseSpan};
    use sonarmap_state::session::Session;
    // Millimetres, so the session's decoder settings matter.
    let data = b"10,1000\n11,1005\n12,1000\n";
    let mut config = DecoderConfig::default();
    config.apply("units", "mm").expect("valid");
    let mut s = Session::open_with("mm.txt", data, Params::default(), config).expect("opens");
    s.set_pose(PoseSpan { first: 1, last: 1, pose: Pose { x: 500.0, y: 0.0, heading_deg: 0.0 } }).expect("ok");
    let file = std::env::temp_dir().join(format!("sonarmap-session-{}.json", std::process::id()));
    fs::write(&file, sonarmap_state::session_file::write(&s, data, &config)).expect("write");
    let out = sonarmap(&["analyze", file.to_str().expect("utf-8"), "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let c = &doc["clusters"][0];
    assert_eq!(c["weight"], 3);
    // 100 cm out at ~11°, moved 500 cm along x by the pose.
    assert!((c["x_cm"].as_f64().expect("x") - 598.1).abs() < 0.5, "{c}");
    let _ = fs::remove_file(&file);
}

/// A temporary folder of its own for one test.
fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sonarmap-{tag}-{}", std::process::id()));
    fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn every_preset_simulates_into_a_log_that_analyze_reads() {
    let dir = temp_dir("simulate");
    let presets = ["demo", "empty-room", "three-cans", "two-close", "cluttered-desk", "corridor"];
    for (preset, dialect) in presets.iter().zip(["sonarmap", "lines", "period", "sonarmap", "labelled", "sonarmap"]) {
        let file = dir.join(format!("{preset}.txt"));
        let path = file.to_str().expect("utf-8");
        let out = sonarmap(&["simulate", "--scene", preset, "--sweeps", "3", "--dialect", dialect, "-o", path]);
        assert!(out.status.success() && out.stdout.is_empty(), "{preset}: {}", text(&out.stderr));
        // Detected, not told: the same path as a log from a real rig.
        let out = sonarmap(&["analyze", path, "--json", "--min-weight", "3"]);
        assert!(out.status.success(), "{preset}: {}", text(&out.stderr));
        assert!(out.stderr.is_empty(), "{preset}: no bad lines expected: {}", text(&out.stderr));
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        assert_eq!(doc["input"]["sweeps"], 3, "{preset}");
        let clusters = doc["clusters"].as_array().expect("array").len();
        assert!(clusters >= 3, "{preset} ({dialect}): {clusters} clusters");
    }
    // Standard output by default, and the same bytes for the same seed.
    let a = sonarmap(&["simulate", "--scene", "three-cans", "--seed", "4"]);
    let b = sonarmap(&["simulate", "--scene", "three-cans", "--seed", "4"]);
    assert!(a.status.success() && !a.stdout.is_empty());
    assert_eq!(a.stdout, b.stdout);
    assert!(text(&a.stdout).starts_with("#sonarmap-rig,1.0,"));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn two_close_cans_are_one_object_at_20_cm_and_two_at_10() {
    let dir = temp_dir("two-close");
    let file = dir.join("two.txt");
    let path = file.to_str().expect("utf-8");
    assert!(sonarmap(&["simulate", "--scene", "two-close", "--sweeps", "1", "-o", path]).status.success());
    // The cans' estimates: (near can's, far can's) counts, by range — the near can's echoes lie
    // at 95–100 cm, the far one's at 110–114; a merged cluster's centroid sits near the first.
    let estimates = |threshold: &str| {
        let out = sonarmap(&["analyze", path, "--json", "--threshold", threshold, "--min-weight", "2"]);
        let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
        let ranges: Vec<f64> =
            doc["clusters"].as_array().expect("array").iter().filter_map(|c| c["range_cm"].as_f64()).collect();
        let count = |lo: f64, hi: f64| ranges.iter().filter(|r| (lo..hi).contains(*r)).count();
        (count(90.0, 105.0), count(105.0, 120.0))
    };
    let (near, far) = estimates("10");
    assert!(near >= 1 && far == 1, "10 cm: the far can on its own: {near} near, {far} far");
    let (near, far) = estimates("20");
    assert!(near >= 1 && far == 0, "20 cm: the far can joined the near one: {near} near, {far} far");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn simulate_reports_unknown_presets_and_bad_scene_files() {
    let out = sonarmap(&["simulate", "--scene", "moon-base"]);
    assert_eq!(out.status.code(), Some(2));
    let err = text(&out.stderr);
    assert!(
        err.contains("unknown preset `moon-base`") && err.contains("three-cans") && err.contains("--help"),
        "{err}"
    );
    assert!(out.stdout.is_empty());

    let out = sonarmap(&["simulate", "--scene", "/definitely/not/here.json"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("cannot read scene file /definitely/not/here.json"));

    let dir = temp_dir("bad-scene");
    let file = dir.join("bad.json");
    fs::write(
        &file,
        r#"{"objects":[{"kind":"round","centre":[0,50],"radius":3},{"kind":"round","centre":[0,90],"radius":0}]}"#,
    )
    .expect("write");
    let out = sonarmap(&["simulate", "--scene", file.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("objects[1] (round)") && err.contains("radius"), "{err}");
    fs::write(&file, "{ not json").expect("write");
    let out = sonarmap(&["simulate", "--scene", file.to_str().expect("utf-8")]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("not a scene"), "{}", text(&out.stderr));

    // A scene printed by --print-scene is a scene file.
    let printed = sonarmap(&["simulate", "--scene", "cluttered-desk", "--print-scene"]);
    fs::write(&file, &printed.stdout).expect("write");
    let a = sonarmap(&["simulate", "--scene", file.to_str().expect("utf-8")]);
    let b = sonarmap(&["simulate", "--scene", "cluttered-desk"]);
    assert!(a.status.success(), "{}", text(&a.stderr));
    assert_eq!(a.stdout, b.stdout.clone(), "the same scene gives the same log");
    let _ = fs::remove_dir_all(&dir);

    for args in [
        vec!["simulate", "--dialect", "per-sweep"],
        vec!["simulate", "--sweeps", "0"],
        vec!["simulate", "--seed", "x"],
        vec!["simulate", "--bogus"],
    ] {
        let out = sonarmap(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(text(&out.stderr).starts_with("sonarmap: "), "{args:?}");
    }
    let help = text(&sonarmap(&["simulate", "--help"]).stdout);
    for word in ["--scene", "--sweeps", "--dialect", "--seed", "--output", "two-close", "EXIT STATUS"] {
        assert!(help.contains(word), "simulate help lacks {word}");
    }
    assert!(text(&sonarmap(&["--help"]).stdout).contains("simulate"));
}

#[test]
fn simulate_prints_a_presets_surfaces_for_the_firmware_harness() {
    let out = sonarmap(&["simulate", "--scene", "cluttered-desk", "--print-shapes"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let printed = text(&out.stdout);
    let lines: Vec<&str> = printed.lines().collect();
    assert_eq!(lines[..2], ["# sonarmap shapes v1", "name cluttered-desk"]);
    assert!(lines.contains(&"pose 0 0 0") && lines.contains(&"beam 7.5 0.5") && lines.contains(&"range 2 400"));
    // Four round things; the wall and the monitor's four faces.
    assert_eq!(lines.iter().filter(|l| l.starts_with("circle ")).count(), 4, "{printed}");
    assert_eq!(lines.iter().filter(|l| l.starts_with("segment ")).count(), 5, "{printed}");
    assert!(text(&sonarmap(&["simulate", "--help"]).stdout).contains("--print-shapes"));
}

/// The command line as the parser splits it: values attached or apart, short options, `--`,
/// and the messages for a value given to a flag and a scene given without `--scene`.
#[test]
fn options_are_read_in_every_spelling() {
    let input = fixtures().join("min-weight/input.txt");
    let path = input.to_str().expect("utf-8 path");
    let want = sonarmap(&["analyze", path, "--threshold", "1", "--min-weight", "2"]);
    assert!(want.status.success(), "{}", text(&want.stderr));
    for args in [
        vec!["analyze", "--threshold=1", "--min-weight=2", path],
        vec!["analyze", path, "-t", "1", "-w2"],
        vec!["analyze", "-t=1", "-w", "2", "--", path],
    ] {
        let out = sonarmap(&args);
        assert_eq!(out.stdout, want.stdout, "{args:?}: {}", text(&out.stderr));
    }
    for (args, says) in [
        (vec!["analyze", path, "--json=yes"], "--json takes no value"),
        (vec!["analyze", path, "-q"], "unknown option `-q`"),
        (vec!["simulate", "three-cans"], "--scene three-cans"),
        (vec!["simulate", "--print-scene=1"], "--print-scene takes no value"),
    ] {
        let out = sonarmap(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = text(&out.stderr);
        assert!(err.starts_with("sonarmap: ") && err.contains(says) && err.contains("--help"), "{args:?}: {err}");
    }
}

#[test]
fn one_sweep_range_is_clustered_by_the_sweep_method() {
    // Issue 17: `--sweeps 2-2` (one sweep) with the sweep method was refused as "several sweeps".
    let input = fixtures().join("there-and-back/input.txt");
    let path = input.to_str().expect("utf-8 path");
    let one = sonarmap(&["analyze", path, "--sweeps", "2-2"]);
    assert!(one.status.success(), "{}", text(&one.stderr));
    let each = text(&sonarmap(&["analyze", path]).stdout);
    let want: Vec<String> =
        each.lines().skip(1).filter(|l| l.starts_with("2,")).map(|l| l.replacen("2,", "2-2,", 1)).collect();
    let got: Vec<String> = text(&one.stdout).lines().skip(1).map(str::to_string).collect();
    assert!(!want.is_empty());
    assert_eq!(got, want);
    let several = sonarmap(&["analyze", path, "--sweeps", "1-2"]);
    assert_eq!(several.status.code(), Some(2), "{}", text(&several.stderr));
    assert!(text(&several.stderr).contains("several sweeps"));
}

#[test]
fn csv_outputs_start_with_their_header() {
    // Issue 17: a `#` provenance line first was read as the header by pandas and csv.DictReader.
    let input = fixtures().join("there-and-back/input.txt");
    let dir = std::env::temp_dir().join(format!("sonarmap-csv-{}", std::process::id()));
    fs::create_dir_all(&dir).expect("temp dir");
    let particles = dir.join("particles.csv");
    let out = sonarmap(&[
        "analyze",
        input.to_str().expect("utf-8 path"),
        "--particles",
        particles.to_str().expect("utf-8 path"),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let written = fs::read_to_string(&particles).expect("particles file");
    for (csv, header) in [
        (text(&out.stdout), "sweep,cluster,x_cm,y_cm,range_cm,bearing_deg,weight,spread_cm"),
        (written, "sweep,particle,x_cm,y_cm,range_cm,bearing_deg,line,vantage,cluster,shown"),
    ] {
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], header);
        let columns = header.split(',').count();
        assert!(lines.len() > 1 && lines.iter().all(|l| l.split(',').count() == columns), "{csv}");
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn issue_17s_options_are_checked_with_messages_that_say_what_to_do() {
    let input = fixtures().join("there-and-back/input.txt");
    let input = input.to_str().expect("utf-8 path");
    for (args, want) in [
        (vec!["analyze", input, "--bridge", "11"], "bridge must be a whole number of particles from 0 (none) to 10"),
        (vec!["analyze", input, "--method", "linkage", "--bridge", "1"], "--bridge is the sweep method's"),
        (
            vec!["analyze", input, "--method", "linkage", "--threshold-rule", "range"],
            "--threshold-rule range is the sweep method's",
        ),
        (vec!["analyze", input, "--threshold-rule", "adaptive"], "use `fixed` (the paper's) or `range`"),
        (vec!["analyze", input, "--beam-width", "0"], "beam width must be a number of degrees above 0"),
        (vec!["analyze", input, "--estimate", "centre"], "`beam` (beam-aware)"),
        (vec!["analyze", input, "--range-scale", "0"], "range scale (from 0.1 to 10) cannot be 0"),
        (vec!["analyze", input, "--target", "5"], "unknown option `--target`"),
        (vec!["calibrate", input], "calibration needs at least one target"),
        (vec!["calibrate", input, "--target", "abc"], "target `abc` is not RANGE or RANGE@BEARING"),
    ] {
        let out = sonarmap(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(text(&out.stderr).contains(want), "{args:?}: {}", text(&out.stderr));
    }
    // A fit that cannot be made is exit 1, with the reason.
    let out = sonarmap(&["calibrate", input, "--target", "40@131", "--target", "80@131"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(text(&out.stderr).contains("sonarmap: "), "{}", text(&out.stderr));
    let help = text(&sonarmap(&["calibrate", "--help"]).stdout);
    assert!(help.contains("S = Σ m·t / Σ m²") && help.contains("--target RANGE[@BEARING]"));
    let help = text(&sonarmap(&["analyze", "--help"]).stdout);
    for option in ["--threshold-rule", "--bridge", "--beam-width", "--range-scale", "estimate beam"] {
        assert!(help.contains(option.trim_start_matches("estimate ")), "{option}");
    }
}

#[test]
fn the_calibration_and_the_new_parameters_reach_the_json_export() {
    let input = fixtures().join("i17-range-calibration/input.txt");
    let input = input.to_str().expect("utf-8 path");
    let out =
        sonarmap(&["analyze", input, "--json", "--bridge", "2", "--range-scale", "1.015", "--threshold-rule", "range"]);
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(doc["parameters"]["bridge"], 2);
    assert_eq!(doc["parameters"]["threshold_rule"], "range");
    assert_eq!(doc["parameters"]["beam_width_deg"], 15.0);
    assert_eq!(doc["range_calibration"]["scale"], 1.015);
    let plain = sonarmap(&["analyze", input, "--json"]);
    let doc: serde_json::Value = serde_json::from_slice(&plain.stdout).expect("JSON");
    assert!(doc.get("range_calibration").is_none());
}
