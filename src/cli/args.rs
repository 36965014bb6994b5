//! Command-line parsing: words in, a typed command out, or a usage error that says what to fix.

use std::ffi::OsString;
use std::fmt;
use std::path::PathBuf;

use sonarmap_core::cluster::{Estimator, Method, ParamError, Params};
use sonarmap_core::decode::{ConfigError, DecoderConfig, Dialect};
use sonarmap_core::pose::PoseSpan;

/// What the user asked for.
#[derive(Debug, PartialEq)]
pub enum Command {
    /// Print the general help.
    Help,
    /// Print the help of `analyze`.
    AnalyzeHelp,
    /// Print the version.
    Version,
    /// Analyse a file.
    Analyze(Box<AnalyzeArgs>),
    /// Print the help of `simulate`.
    SimulateHelp,
    /// Write a simulated rig's log.
    Simulate(SimulateArgs),
}

/// The options of `sonarmap simulate`.
#[derive(Debug, PartialEq)]
pub struct SimulateArgs {
    /// A preset's name or a scene file (JSON).
    pub scene: String,
    /// How many sweeps to write.
    pub sweeps: usize,
    /// The dialect to write.
    pub dialect: Dialect,
    /// The random seed.
    pub seed: u64,
    /// Write here instead of standard output.
    pub output: Option<PathBuf>,
    /// Print the scene as JSON instead of a log (a start for your own scene file).
    pub print_scene: bool,
    /// Print the scene's surfaces as plain lines instead (what the firmware harness reads).
    pub print_shapes: bool,
}

/// Most sweeps `simulate` writes (about 7 MB of text).
pub const MAX_SWEEPS: usize = 10_000;

/// The options of `sonarmap analyze`.
#[derive(Debug, PartialEq)]
pub struct AnalyzeArgs {
    /// The log to read; `-` reads standard input.
    pub file: PathBuf,
    /// Validated clustering parameters.
    pub params: Params,
    /// Cluster every particle of the file together.
    pub all: bool,
    /// Print JSON instead of CSV.
    pub json: bool,
    /// How to decode the file.
    pub decoder: DecoderConfig,
    /// Cluster sweeps `first..=last` (1-based) together.
    pub sweeps: Option<(usize, usize)>,
    /// Poses set by hand for ranges of sweeps.
    pub poses: Vec<PoseSpan>,
    /// Write the map as PNG here.
    pub png: Option<PathBuf>,
    /// Write the map as SVG here.
    pub svg: Option<PathBuf>,
    /// Write every particle with its cluster id as CSV here.
    pub particles: Option<PathBuf>,
    /// Size of the PNG/SVG map, px.
    pub size: (u32, u32),
}

/// A command line that cannot be run; the message says what to change.
#[derive(Debug, PartialEq)]
pub enum UsageError {
    /// No subcommand.
    NoCommand,
    /// A subcommand we do not have.
    UnknownCommand(String),
    /// An option we do not have.
    UnknownOption(String),
    /// An option given without its value.
    MissingValue(&'static str),
    /// A value that is not a number.
    NotANumber { option: &'static str, value: String },
    /// A parameter out of range.
    Param(ParamError),
    /// `analyze` without a file.
    MissingFile,
    /// More than one file.
    ExtraArgument(String),
    /// An argument that is not valid Unicode (file names are fine; options must be text).
    NotUnicode(String),
    /// A decoder setting that cannot be used.
    Decoder(ConfigError),
    /// A value of the wrong shape.
    Shape { option: &'static str, value: String, expected: &'static str },
}

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UsageError::NoCommand => write!(f, "no command given: try `sonarmap analyze FILE`"),
            UsageError::UnknownCommand(c) => {
                write!(f, "unknown command `{c}`: the commands are `analyze` and `simulate`")
            }
            UsageError::UnknownOption(o) => write!(f, "unknown option `{o}`"),
            UsageError::MissingValue(o) => {
                write!(f, "{o} needs a value, e.g. `{o} {}`", example(o))
            }
            UsageError::NotANumber { option, value } => {
                write!(f, "{option} takes a number, not `{value}` (e.g. `{option} {}`)", example(option))
            }
            UsageError::Param(e) => e.fmt(f),
            UsageError::MissingFile => write!(f, "analyze needs a FILE to read (or `-` for standard input)"),
            UsageError::ExtraArgument(a) => {
                write!(f, "unexpected extra argument `{a}`: analyze reads one FILE")
            }
            UsageError::NotUnicode(a) => write!(f, "argument `{a}` is not valid text"),
            UsageError::Decoder(e) => write!(f, "{e}"),
            UsageError::Shape { option, value, expected } => write!(f, "{option} takes {expected}, not `{value}`"),
        }
    }
}

fn example(option: &str) -> &'static str {
    match option {
        "--threshold" => "10",
        "--min-weight" => "3",
        "--min-neighbours" => "5",
        "--method" => "linkage",
        "--estimate" => "arc",
        "--sweeps" => "4",
        "--seed" => "7",
        "--scene" => "three-cans",
        "--dialect" => "sonarmap",
        _ => "VALUE",
    }
}

/// Parses the arguments after the program name.
pub fn parse(args: &[OsString]) -> Result<Command, UsageError> {
    let mut words = args.iter();
    let Some(first) = words.next() else {
        return Err(UsageError::NoCommand);
    };
    match first.to_str() {
        Some("-h" | "--help" | "help") => return Ok(Command::Help),
        Some("-V" | "--version") => return Ok(Command::Version),
        Some("analyze" | "analyse") => {}
        Some("simulate") => return parse_simulate(words.cloned().collect()),
        Some(other) if other.starts_with('-') => return Err(UsageError::UnknownOption(other.into())),
        Some(other) => return Err(UsageError::UnknownCommand(other.into())),
        None => return Err(UsageError::NotUnicode(first.to_string_lossy().into())),
    }

    let mut file: Option<PathBuf> = None;
    let (mut threshold, mut min_weight, mut method) = (10.0, 1u64, Method::Sweep);
    let (mut all, mut json) = (false, false);
    let mut decoder = DecoderConfig::default();
    let (mut sweeps, mut poses, mut png, mut svg, mut particles) = (None, Vec::new(), None, None, None);
    let mut size = (1200u32, 900u32);
    let mut min_neighbours = 1u64;
    let mut estimator = Estimator::Mean;
    let mut rest: Vec<OsString> = words.cloned().collect();
    rest.reverse();
    while let Some(word) = rest.pop() {
        let Some(text) = word.to_str() else {
            // Only a file name may be non-Unicode.
            set_file(&mut file, PathBuf::from(word))?;
            continue;
        };
        if text == "-" || !text.starts_with('-') {
            set_file(&mut file, PathBuf::from(text))?;
            continue;
        }
        if text == "--" {
            while let Some(w) = rest.pop() {
                set_file(&mut file, PathBuf::from(w))?;
            }
            break;
        }
        let (name, inline) = match text.split_once('=') {
            Some((n, v)) => (n, Some(v.to_string())),
            None => (text, None),
        };
        let mut value = |option: &'static str| -> Result<String, UsageError> {
            match inline.clone() {
                Some(v) => Ok(v),
                None => rest.pop().map(|v| v.to_string_lossy().into_owned()).ok_or(UsageError::MissingValue(option)),
            }
        };
        match name {
            "-h" | "--help" => return Ok(Command::AnalyzeHelp),
            "--threshold" | "-t" => threshold = number("--threshold", &value("--threshold")?)?,
            "--min-weight" | "-w" => {
                let v = value("--min-weight")?;
                min_weight = v
                    .trim()
                    .parse()
                    .map_err(|_| UsageError::NotANumber { option: "--min-weight", value: v.clone() })?;
            }
            "--method" | "-m" => method = Method::parse(&value("--method")?).map_err(UsageError::Param)?,
            "--estimate" => estimator = Estimator::parse(&value("--estimate")?).map_err(UsageError::Param)?,
            "--dialect" | "--units" | "--no-echo" | "--max-range" | "--angle-offset" | "--angle-direction"
            | "--sweep-start" | "--sweep-step" => {
                let key = &name[2..];
                let option: &'static str = match name {
                    "--dialect" => "--dialect",
                    "--units" => "--units",
                    "--no-echo" => "--no-echo",
                    "--max-range" => "--max-range",
                    "--angle-offset" => "--angle-offset",
                    "--angle-direction" => "--angle-direction",
                    "--sweep-start" => "--sweep-start",
                    _ => "--sweep-step",
                };
                let v = value(option)?;
                decoder.apply(key, &v).map_err(UsageError::Decoder)?;
            }
            "--sweeps" => {
                let v = value("--sweeps")?;
                let bad = || UsageError::Shape {
                    option: "--sweeps",
                    value: v.clone(),
                    expected: "a range like 1-12 (1-based)",
                };
                let (a, b) = v.split_once('-').map_or((v.as_str(), v.as_str()), |(a, b)| (a, b));
                let (a, b): (usize, usize) =
                    (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
                if a == 0 || b < a {
                    return Err(bad());
                }
                sweeps = Some((a, b));
            }
            "--pose" => {
                let v = value("--pose")?;
                poses.push(PoseSpan::parse(&v).ok_or(UsageError::Shape {
                    option: "--pose",
                    value: v.clone(),
                    expected: "SWEEPS:X,Y,HEADING like 1-12:100,0,90 (cm, cm, degrees)",
                })?);
            }
            "--png" => png = Some(PathBuf::from(value("--png")?)),
            "--svg" => svg = Some(PathBuf::from(value("--svg")?)),
            "--particles" => particles = Some(PathBuf::from(value("--particles")?)),
            "--size" => {
                let v = value("--size")?;
                let bad = || UsageError::Shape {
                    option: "--size",
                    value: v.clone(),
                    expected: "WIDTHxHEIGHT in px, like 1600x1200 (at most 8192)",
                };
                let (w, h) = v.split_once(['x', 'X']).ok_or_else(bad)?;
                let (w, h): (u32, u32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
                if w == 0 || h == 0 || w > 8192 || h > 8192 {
                    return Err(bad());
                }
                size = (w, h);
            }
            "--min-neighbours" | "--min-neighbors" => {
                let v = value("--min-neighbours")?;
                min_neighbours = v
                    .trim()
                    .parse()
                    .map_err(|_| UsageError::NotANumber { option: "--min-neighbours", value: v.clone() })?;
            }
            "--all" if inline.is_none() => all = true,
            "--json" if inline.is_none() => json = true,
            _ => return Err(UsageError::UnknownOption(text.to_string())),
        }
    }
    let file = file.ok_or(UsageError::MissingFile)?;
    let params = Params::new(threshold, min_weight, method)
        .and_then(|p| p.with_min_neighbours(min_neighbours))
        .map(|p| p.with_estimator(estimator))
        .map_err(UsageError::Param)?;
    Ok(Command::Analyze(Box::new(AnalyzeArgs {
        file,
        params,
        all,
        json,
        decoder,
        sweeps,
        poses,
        png,
        svg,
        particles,
        size,
    })))
}

/// Parses the words after `simulate`.
fn parse_simulate(words: Vec<OsString>) -> Result<Command, UsageError> {
    let mut a = SimulateArgs {
        scene: "demo".into(),
        sweeps: 2,
        dialect: Dialect::Sonarmap,
        seed: 1,
        output: None,
        print_scene: false,
        print_shapes: false,
    };
    let mut rest = words;
    rest.reverse();
    while let Some(word) = rest.pop() {
        let text = word.to_str().ok_or_else(|| UsageError::NotUnicode(word.to_string_lossy().into()))?;
        let (name, inline) = match text.split_once('=') {
            Some((n, v)) if n.starts_with("--") => (n, Some(v.to_string())),
            _ => (text, None),
        };
        let mut value = |option: &'static str| -> Result<String, UsageError> {
            match inline.clone() {
                Some(v) => Ok(v),
                None => rest.pop().map(|v| v.to_string_lossy().into_owned()).ok_or(UsageError::MissingValue(option)),
            }
        };
        match name {
            "-h" | "--help" => return Ok(Command::SimulateHelp),
            "--scene" | "-s" => a.scene = value("--scene")?,
            "--sweeps" | "-n" => {
                let v = value("--sweeps")?;
                a.sweeps =
                    v.trim().parse().map_err(|_| UsageError::NotANumber { option: "--sweeps", value: v.clone() })?;
                if a.sweeps == 0 || a.sweeps > MAX_SWEEPS {
                    return Err(UsageError::Shape {
                        option: "--sweeps",
                        value: v,
                        expected: "a whole number of sweeps from 1 to 10000",
                    });
                }
            }
            "--dialect" | "-d" => {
                let v = value("--dialect")?;
                a.dialect = Dialect::parse(&v).map_err(UsageError::Decoder)?;
                if !sonarmap_sim::writes(a.dialect) {
                    return Err(UsageError::Shape {
                        option: "--dialect",
                        value: v,
                        expected: "a dialect the simulator writes: sonarmap, lines, period, star, semicolon, colon, \
                                   paren or labelled",
                    });
                }
            }
            "--seed" => {
                let v = value("--seed")?;
                a.seed = v.trim().parse().map_err(|_| UsageError::NotANumber { option: "--seed", value: v.clone() })?;
            }
            "--output" | "-o" => a.output = Some(PathBuf::from(value("--output")?)),
            "--print-scene" if inline.is_none() => a.print_scene = true,
            "--print-shapes" if inline.is_none() => a.print_shapes = true,
            _ if !text.starts_with('-') => return Err(UsageError::ExtraArgument(text.to_string())),
            _ => return Err(UsageError::UnknownOption(text.to_string())),
        }
    }
    Ok(Command::Simulate(a))
}

fn set_file(slot: &mut Option<PathBuf>, path: PathBuf) -> Result<(), UsageError> {
    if slot.is_some() {
        return Err(UsageError::ExtraArgument(path.to_string_lossy().into()));
    }
    *slot = Some(path);
    Ok(())
}

fn number(option: &'static str, v: &str) -> Result<f64, UsageError> {
    v.trim().parse().map_err(|_| UsageError::NotANumber { option, value: v.to_string() })
}

#[cfg(test)]
mod tests {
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
        ] {
            assert!(p(&bad).is_err(), "{bad:?}");
        }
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
}
