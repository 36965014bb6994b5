//! The command line's parsing, tested word by word: every option, every refusal's message.

use super::*;

fn p(words: &[&str]) -> Result<Command, UsageError> {
    parse(&words.iter().map(OsString::from).collect::<Vec<_>>())
}

#[test]
fn defaults() {
    let Ok(Command::Analyze(a)) = p(&["analyze", "f.txt"]) else { panic!() };
    assert_eq!(a.params, Params::default());
    assert_eq!(a.file, PathBuf::from("f.txt"));
    assert!(!a.all && !a.json);
    assert_eq!(a.size, (1200, 900));
}

#[test]
fn every_option_in_both_spellings() {
    let Ok(Command::Analyze(a)) =
        p(&["analyze", "--threshold=12.5", "--min-weight", "3", "--method", "linkage", "--all", "--json", "f"])
    else {
        panic!()
    };
    assert_eq!(a.params, Params::new(12.5, 3, Method::Linkage).expect("valid"));
    assert!(a.all && a.json);
    // Short options, with the value apart, attached, or after `=`.
    for words in [["-t", "12.5", "-w3", "-m=linkage"], ["-t12.5", "-w", "3", "-mlinkage"]] {
        let mut line = vec!["analyze", "f"];
        line.extend(words);
        let Ok(Command::Analyze(a)) = p(&line) else { panic!("{line:?}") };
        assert_eq!(a.params, Params::new(12.5, 3, Method::Linkage).expect("valid"), "{line:?}");
    }
}

#[test]
fn usage_errors() {
    assert_eq!(p(&[]), Err(UsageError::NoCommand));
    assert_eq!(p(&["frobnicate"]), Err(UsageError::UnknownCommand("frobnicate".into())));
    assert_eq!(p(&["analyze"]), Err(UsageError::MissingFile));
    assert_eq!(p(&["analyze", "a", "b"]), Err(UsageError::ExtraArgument("b".into())));
    assert_eq!(p(&["analyze", "a", "--threshold"]), Err(UsageError::MissingValue("--threshold")));
    assert!(matches!(p(&["analyze", "a", "--threshold", "ten"]), Err(UsageError::NotANumber { .. })));
    assert!(matches!(p(&["analyze", "a", "--threshold", "0"]), Err(UsageError::Param(_))));
    assert!(matches!(p(&["analyze", "a", "--min-weight", "0"]), Err(UsageError::Param(_))));
    assert!(matches!(p(&["analyze", "a", "--min-weight", "-1"]), Err(UsageError::NotANumber { .. })));
    assert!(matches!(p(&["analyze", "a", "--method", "dbscan"]), Err(UsageError::Param(_))));
    assert_eq!(p(&["analyze", "a", "--fast"]), Err(UsageError::UnknownOption("--fast".into())));
    assert_eq!(p(&["analyze", "--help"]), Ok(Command::AnalyzeHelp));
    assert_eq!(p(&["--help"]), Ok(Command::Help));
    assert!(matches!(p(&["analyze", "a", "--dialect", "morse"]), Err(UsageError::Decoder(_))));
    assert!(matches!(p(&["analyze", "a", "--sweep-step", "0"]), Err(UsageError::Decoder(_))));
}

#[test]
fn the_words_lexopt_splits() {
    assert_eq!(p(&["help"]), Ok(Command::Help));
    assert_eq!(p(&["-h"]), Ok(Command::Help));
    assert_eq!(p(&["-V"]), Ok(Command::Version));
    assert_eq!(p(&["--version"]), Ok(Command::Version));
    assert_eq!(p(&["--frobnicate"]), Err(UsageError::UnknownOption("--frobnicate".into())));
    assert_eq!(p(&["analyze", "a", "-x"]), Err(UsageError::UnknownOption("-x".into())));
    assert_eq!(p(&["analyze", "-h", "a"]), Ok(Command::AnalyzeHelp));
    // A flag takes no value; an option's value may start with `-`.
    assert_eq!(
        p(&["analyze", "a", "--json=yes"]),
        Err(UsageError::FlagValue { option: "--json".into(), value: "yes".into() })
    );
    let Ok(Command::Analyze(a)) = p(&["analyze", "a", "--angle-offset", "-90"]) else { panic!() };
    assert_eq!(a.decoder.angle.offset_deg, -90.0);
    // `-` is standard input; after `--` every word is a file.
    let Ok(Command::Analyze(a)) = p(&["analyze", "-"]) else { panic!() };
    assert_eq!(a.file, PathBuf::from("-"));
    let Ok(Command::Analyze(a)) = p(&["analyze", "--json", "--", "--all"]) else { panic!() };
    assert_eq!((a.file, a.json, a.all), (PathBuf::from("--all"), true, false));
    assert_eq!(p(&["analyze", "--", "a", "b"]), Err(UsageError::ExtraArgument("b".into())));
    assert_eq!(p(&["analyze", "--min-neighbors", "3", "a"]).map(|c| matches!(c, Command::Analyze(_))), Ok(true));
    let message = p(&["analyze", "a", "--all=1"]).expect_err("refused").to_string();
    assert_eq!(message, "--all takes no value, not `1` (write just `--all`)");
}

/// File names need not be text; option values must be, except paths.
#[cfg(unix)]
#[test]
fn file_names_may_be_any_bytes() {
    use std::os::unix::ffi::OsStringExt;
    let odd = OsString::from_vec(b"log-\xff.txt".to_vec());
    let words = |w: &[OsString]| parse(w);
    let Ok(Command::Analyze(a)) = words(&["analyze".into(), odd.clone(), "--png".into(), odd.clone()]) else {
        panic!()
    };
    assert_eq!((a.file.as_os_str(), a.png.as_deref().map(|p| p.as_os_str())), (odd.as_os_str(), Some(odd.as_os_str())));
    assert!(matches!(
        words(&["analyze".into(), "a".into(), "--method".into(), odd.clone()]),
        Err(UsageError::NotUnicode(_))
    ));
    assert!(matches!(words(&[odd]), Err(UsageError::NotUnicode(_))));
}

#[test]
fn accumulation_poses_and_outputs() {
    let Ok(Command::Analyze(a)) = p(&[
        "analyze",
        "f",
        "--method",
        "linkage",
        "--sweeps",
        "2-5",
        "--pose",
        "1-3:100,0,90",
        "--pose",
        "4:0,0,0",
        "--png",
        "m.png",
        "--svg",
        "m.svg",
        "--particles",
        "p.csv",
        "--size",
        "800x600",
        "--min-neighbours",
        "4",
    ]) else {
        panic!()
    };
    assert_eq!(a.sweeps, Some((2, 5)));
    assert_eq!(a.poses.len(), 2);
    assert_eq!(a.size, (800, 600));
    assert_eq!(a.params.min_neighbours(), 4);
    assert_eq!(a.png, Some(PathBuf::from("m.png")));
    let Ok(Command::Analyze(a)) = p(&["analyze", "f", "--sweeps", "3"]) else { panic!() };
    assert_eq!(a.sweeps, Some((3, 3)));
    for bad in [
        vec!["analyze", "f", "--sweeps", "5-2"],
        vec!["analyze", "f", "--sweeps", "0-2"],
        vec!["analyze", "f", "--pose", "1:1,2"],
        vec!["analyze", "f", "--size", "0x10"],
        vec!["analyze", "f", "--size", "big"],
        vec!["analyze", "f", "--min-neighbours", "0"],
    ] {
        assert!(p(&bad).is_err(), "{bad:?}");
    }
}

#[test]
fn simulate_options() {
    let Ok(Command::Simulate(a)) = p(&["simulate"]) else { panic!() };
    assert_eq!((a.scene.as_str(), a.sweeps, a.dialect, a.seed, a.output), ("demo", 2, Dialect::Sonarmap, 1, None));
    let Ok(Command::Simulate(a)) =
        p(&["simulate", "--scene", "two-close", "--sweeps=5", "--dialect", "period", "--seed", "9", "-o", "x.txt"])
    else {
        panic!()
    };
    assert_eq!((a.scene.as_str(), a.sweeps, a.dialect, a.seed), ("two-close", 5, Dialect::Period, 9));
    assert_eq!(a.output, Some(PathBuf::from("x.txt")));
    let Ok(Command::Simulate(a)) = p(&["simulate", "-s", "corridor", "-n4", "-d", "lines", "--print-shapes"]) else {
        panic!()
    };
    assert_eq!((a.scene.as_str(), a.sweeps, a.dialect, a.print_shapes), ("corridor", 4, Dialect::Lines, true));
    assert_eq!(p(&["simulate", "--help"]), Ok(Command::SimulateHelp));
    for bad in [
        vec!["simulate", "--sweeps", "0"],
        vec!["simulate", "--sweeps", "many"],
        vec!["simulate", "--dialect", "per-sweep"],
        vec!["simulate", "--dialect", "morse"],
        vec!["simulate", "--seed", "-1"],
        vec!["simulate", "--scene"],
        vec!["simulate", "three-cans"],
        vec!["simulate", "--fast"],
        vec!["simulate", "--print-scene=no"],
    ] {
        assert!(p(&bad).is_err(), "{bad:?}");
    }
    let message = p(&["simulate", "three-cans"]).expect_err("refused").to_string();
    assert!(message.contains("--scene three-cans"), "{message}");
}

#[test]
fn decoder_options() {
    let Ok(Command::Analyze(a)) = p(&[
        "analyze",
        "f",
        "--dialect",
        "per-sweep",
        "--units=mm",
        "--no-echo",
        "308.7",
        "--max-range",
        "300",
        "--angle-offset",
        "90",
        "--angle-direction",
        "cw",
        "--sweep-start",
        "120",
        "--sweep-step",
        "-1",
    ]) else {
        panic!()
    };
    let d = a.decoder;
    assert_eq!(d.dialect, sonarmap_core::decode::Dialect::PerSweep);
    assert_eq!(d.units, sonarmap_core::decode::Units::Mm);
    assert_eq!(d.no_echo.sentinel, Some(308.7));
    assert_eq!(d.no_echo.max_range_cm, 300.0);
    assert_eq!((d.angle.offset_deg, d.angle.direction), (90.0, -1.0));
    assert_eq!((d.sweep_layout.start_deg, d.sweep_layout.step_deg), (120.0, -1.0));
}
