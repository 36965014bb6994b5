//! Command-line parsing: words in, a typed command out, or a usage error that says what to fix.
//!
//! The words are split by [`lexopt`] (long options with `=` or a separate value, short options
//! with the value attached or not, `--` to end the options, `-` as a file); what each option
//! means, its default and its checks are here. Every option's value is taken whole, even when it
//! starts with `-` (`--sweep-step -1`).

use std::ffi::OsString;
use std::fmt;
use std::path::PathBuf;

use lexopt::{Arg, Parser};
use sonarmap_core::calibrate::CalibrationError;
use sonarmap_core::cluster::{Estimator, Method, ParamError, Params, ThresholdRule};
use sonarmap_core::decode::{ConfigError, DecoderConfig, Dialect};
use sonarmap_core::pose::PoseSpan;
use sonarmap_core::register::Stop;

mod calibrate;

mod track;

use calibrate::parse_calibrate;
pub use calibrate::CalibrateArgs;
use track::parse_track;
pub use track::TrackArgs;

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
    /// Print the help of `calibrate`.
    CalibrateHelp,
    /// Fit a range calibration from objects at known distances.
    Calibrate(Box<CalibrateArgs>),
    /// Print the help of `track`.
    TrackHelp,
    /// Follow the objects across sweeps.
    Track(Box<TrackArgs>),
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
    /// Estimate each stop's pose from its sweeps (`--estimate-poses`).
    pub estimate_poses: bool,
    /// The stops, by sweep range (`--stops`); empty: the log's `#stop` records.
    pub stops: Vec<Stop>,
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
    NotANumber {
        /// The option, as `--name`.
        option: &'static str,
        /// What was given.
        value: String,
    },
    /// A parameter out of range.
    Param(ParamError),
    /// `analyze` without a file.
    MissingFile,
    /// More than one file.
    ExtraArgument(String),
    /// A word after `simulate` that is not an option (it reads no file).
    SimulateArgument(String),
    /// An argument that is not valid Unicode (file names are fine; options must be text).
    NotUnicode(String),
    /// A decoder setting that cannot be used.
    Decoder(ConfigError),
    /// A value of the wrong shape.
    Shape {
        /// The option, as `--name`.
        option: &'static str,
        /// What was given.
        value: String,
        /// What it takes, e.g. "a range like 1-12 (1-based)".
        expected: &'static str,
    },
    /// A value given to an option that takes none (`--json=yes`).
    FlagValue {
        /// The option, as `--name`.
        option: String,
        /// The value given.
        value: String,
    },
    /// Anything else the command-line splitter refuses (its own message).
    Unreadable(String),
    /// A calibration target that cannot be used (or none).
    Target(CalibrationError),
    /// A sweep-method option given with `--method linkage`.
    SweepOnly(&'static str),
    /// `--all` or `--sweeps` given to `track`, which follows the sweeps one by one.
    TrackScope(&'static str),
    /// `--stops` that cannot be used (the message says why).
    Stops(String),
}

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UsageError::NoCommand => write!(f, "no command given: try `sonarmap analyze FILE`"),
            UsageError::UnknownCommand(c) => {
                write!(f, "unknown command `{c}`: the commands are `analyze`, `track`, `calibrate` and `simulate`")
            }
            UsageError::UnknownOption(o) => write!(f, "unknown option `{o}`"),
            UsageError::MissingValue(o) => {
                write!(f, "{o} needs a value, e.g. `{o} {}`", example(o))
            }
            UsageError::NotANumber { option, value } => {
                write!(f, "{option} takes a number, not `{value}` (e.g. `{option} {}`)", example(option))
            }
            UsageError::Param(e) => write!(f, "{e}"),
            UsageError::MissingFile => write!(f, "analyze needs a FILE to read (or `-` for standard input)"),
            UsageError::ExtraArgument(a) => {
                write!(f, "unexpected extra argument `{a}`: analyze reads one FILE")
            }
            UsageError::SimulateArgument(a) => {
                write!(f, "unexpected argument `{a}`: simulate reads no FILE (a scene is `--scene {a}`)")
            }
            UsageError::NotUnicode(a) => write!(f, "argument `{a}` is not valid text"),
            UsageError::Decoder(e) => write!(f, "{e}"),
            UsageError::Shape { option, value, expected } => write!(f, "{option} takes {expected}, not `{value}`"),
            UsageError::FlagValue { option, value } => {
                write!(f, "{option} takes no value, not `{value}` (write just `{option}`)")
            }
            UsageError::Unreadable(message) => write!(f, "{message}"),
            UsageError::Target(e) => write!(f, "{e}"),
            UsageError::TrackScope(o) => write!(
                f,
                "{o} clusters sweeps together, but track follows the objects sweep by sweep: drop {o}"
            ),
            UsageError::Stops(why) => write!(f, "--stops: {why}"),
            UsageError::SweepOnly(o) => write!(
                f,
                "{o} is the sweep method's (linkage compares every pair, so it needs neither): drop it or use --method sweep"
            ),
        }
    }
}

impl From<lexopt::Error> for UsageError {
    fn from(e: lexopt::Error) -> Self {
        match e {
            lexopt::Error::UnexpectedOption(o) => UsageError::UnknownOption(o),
            lexopt::Error::UnexpectedValue { option, value } => {
                UsageError::FlagValue { option, value: value.to_string_lossy().into_owned() }
            }
            lexopt::Error::NonUnicodeValue(v) => UsageError::NotUnicode(v.to_string_lossy().into_owned()),
            other => UsageError::Unreadable(other.to_string()),
        }
    }
}

fn example(option: &str) -> &'static str {
    match option {
        "--threshold" => "10",
        "--min-weight" => "3",
        "--min-neighbours" => "5",
        "--method" => "linkage",
        "--estimate" => "beam",
        "--threshold-rule" => "range",
        "--bridge" => "1",
        "--beam-width" => "15",
        "--target" => "100@90",
        "--reading-ms" => "30",
        "--sweeps" => "4",
        "--stops" => "1-2,3-4",
        "--seed" => "7",
        "--scene" => "three-cans",
        "--dialect" => "sonarmap",
        _ => "VALUE",
    }
}

/// One option of a command: its long name, its one-letter short name if any, and the name it
/// is known by in messages (`--min-neighbors` is `--min-neighbours`).
struct Opt {
    long: &'static str,
    short: Option<char>,
    name: &'static str,
}

const fn opt(long: &'static str, short: Option<char>, name: &'static str) -> Opt {
    Opt { long, short, name }
}

/// `analyze`'s options (besides `-h`, `--help`).
const ANALYZE_OPTIONS: &[Opt] = &[
    opt("threshold", Some('t'), "--threshold"),
    opt("min-weight", Some('w'), "--min-weight"),
    opt("method", Some('m'), "--method"),
    opt("estimate", None, "--estimate"),
    opt("threshold-rule", None, "--threshold-rule"),
    opt("bridge", None, "--bridge"),
    opt("beam-width", None, "--beam-width"),
    opt("target", None, "--target"),
    opt("all", None, "--all"),
    opt("json", None, "--json"),
    opt("sweeps", None, "--sweeps"),
    opt("pose", None, "--pose"),
    opt("estimate-poses", None, "--estimate-poses"),
    opt("stops", None, "--stops"),
    opt("png", None, "--png"),
    opt("svg", None, "--svg"),
    opt("particles", None, "--particles"),
    opt("size", None, "--size"),
    opt("min-neighbours", None, "--min-neighbours"),
    opt("min-neighbors", None, "--min-neighbours"),
    opt("dialect", None, "--dialect"),
    opt("units", None, "--units"),
    opt("no-echo", None, "--no-echo"),
    opt("max-range", None, "--max-range"),
    opt("angle-offset", None, "--angle-offset"),
    opt("angle-direction", None, "--angle-direction"),
    opt("sweep-start", None, "--sweep-start"),
    opt("sweep-step", None, "--sweep-step"),
    opt("range-scale", None, "--range-scale"),
    opt("range-offset", None, "--range-offset"),
    opt("reading-ms", None, "--reading-ms"),
];

/// `simulate`'s options (besides `-h`, `--help`).
const SIMULATE_OPTIONS: &[Opt] = &[
    opt("scene", Some('s'), "--scene"),
    opt("sweeps", Some('n'), "--sweeps"),
    opt("dialect", Some('d'), "--dialect"),
    opt("seed", None, "--seed"),
    opt("output", Some('o'), "--output"),
    opt("print-scene", None, "--print-scene"),
    opt("print-shapes", None, "--print-shapes"),
];

/// A word of a command's command line, its option looked up in the command's table.
enum Word {
    /// `-h` or `--help`.
    Help,
    /// An option of the table, by its name in messages.
    Option(&'static str),
    /// A word that is not an option (after `--`, every word is one).
    Value(OsString),
}

/// The next word of a command whose options are `options`; an option not among them is an error.
fn next_word(parser: &mut Parser, options: &[Opt]) -> Result<Option<Word>, UsageError> {
    let found = match parser.next()? {
        None => return Ok(None),
        Some(Arg::Value(v)) => return Ok(Some(Word::Value(v))),
        Some(Arg::Short('h') | Arg::Long("help")) => return Ok(Some(Word::Help)),
        Some(Arg::Short(c)) => options.iter().find(|o| o.short == Some(c)).ok_or(format!("-{c}")),
        Some(Arg::Long(l)) => options.iter().find(|o| o.long == l).ok_or(format!("--{l}")),
    };
    found.map(|o| Some(Word::Option(o.name))).map_err(UsageError::UnknownOption)
}

/// The value of `option`, as text.
fn text(parser: &mut Parser, option: &'static str) -> Result<String, UsageError> {
    let v = parser.value().map_err(|_| UsageError::MissingValue(option))?;
    v.into_string().map_err(|v| UsageError::NotUnicode(v.to_string_lossy().into_owned()))
}

/// The value of `option`, as a path (any bytes the system allows).
fn path(parser: &mut Parser, option: &'static str) -> Result<PathBuf, UsageError> {
    parser.value().map(PathBuf::from).map_err(|_| UsageError::MissingValue(option))
}

/// Refuses a value attached to a flag (`--json=yes`).
fn flag(parser: &mut Parser, option: &'static str) -> Result<bool, UsageError> {
    match parser.optional_value() {
        Some(v) => Err(UsageError::FlagValue { option: option.into(), value: v.to_string_lossy().into_owned() }),
        None => Ok(true),
    }
}

/// A number of the option's type (spaces around it allowed): `u64` for counts, `f64` for cm.
fn number<T: std::str::FromStr>(option: &'static str, v: &str) -> Result<T, UsageError> {
    v.trim().parse().map_err(|_| UsageError::NotANumber { option, value: v.to_string() })
}

/// Parses the arguments after the program name.
pub fn parse(args: &[OsString]) -> Result<Command, UsageError> {
    let mut parser = Parser::from_args(args.iter().cloned());
    match parser.next()?.ok_or(UsageError::NoCommand)? {
        Arg::Short('h') | Arg::Long("help") => Ok(Command::Help),
        Arg::Short('V') | Arg::Long("version") => Ok(Command::Version),
        Arg::Short(c) => Err(UsageError::UnknownOption(format!("-{c}"))),
        Arg::Long(l) => Err(UsageError::UnknownOption(format!("--{l}"))),
        Arg::Value(word) => match word.to_str() {
            Some("help") => Ok(Command::Help),
            Some("analyze" | "analyse") => parse_analyze(&mut parser),
            Some("simulate") => parse_simulate(&mut parser),
            Some("calibrate") => parse_calibrate(&mut parser),
            Some("track") => parse_track(&mut parser),
            Some(other) => Err(UsageError::UnknownCommand(other.into())),
            None => Err(UsageError::NotUnicode(word.to_string_lossy().into())),
        },
    }
}

/// `analyze`'s options as they are read; the clustering ones are checked together at the end.
struct AnalyzeDraft {
    file: Option<PathBuf>,
    threshold: f64,
    min_weight: u64,
    method: Method,
    estimator: Estimator,
    rule: ThresholdRule,
    bridge: u64,
    beam_width: f64,
    min_neighbours: u64,
    all: bool,
    json: bool,
    decoder: DecoderConfig,
    sweeps: Option<(usize, usize)>,
    poses: Vec<PoseSpan>,
    estimate_poses: bool,
    stops: Vec<Stop>,
    png: Option<PathBuf>,
    svg: Option<PathBuf>,
    particles: Option<PathBuf>,
    size: (u32, u32),
}

impl AnalyzeDraft {
    /// The defaults: the core's clustering parameters, a 1200×900 map, no file yet.
    fn new() -> Self {
        let p = Params::default();
        AnalyzeDraft {
            file: None,
            threshold: p.threshold_cm(),
            min_weight: u64::from(p.min_weight()),
            method: p.method(),
            estimator: p.estimator(),
            rule: p.rule(),
            bridge: u64::from(p.bridge()),
            beam_width: p.beam_width_deg(),
            min_neighbours: u64::from(p.min_neighbours()),
            all: false,
            json: false,
            decoder: DecoderConfig::default(),
            sweeps: None,
            poses: Vec::new(),
            estimate_poses: false,
            stops: Vec::new(),
            png: None,
            svg: None,
            particles: None,
            size: (1200, 900),
        }
    }

    fn set_file(&mut self, path: PathBuf) -> Result<(), UsageError> {
        if self.file.is_some() {
            return Err(UsageError::ExtraArgument(path.to_string_lossy().into()));
        }
        self.file = Some(path);
        Ok(())
    }

    /// Reads `option`'s value (if it takes one) from `parser` and sets it.
    fn set(&mut self, option: &'static str, parser: &mut Parser) -> Result<(), UsageError> {
        match option {
            "--all" => self.all = flag(parser, option)?,
            "--json" => self.json = flag(parser, option)?,
            "--threshold" => self.threshold = number(option, &text(parser, option)?)?,
            "--min-weight" => self.min_weight = number(option, &text(parser, option)?)?,
            "--min-neighbours" => self.min_neighbours = number(option, &text(parser, option)?)?,
            "--method" => self.method = Method::parse(&text(parser, option)?).map_err(UsageError::Param)?,
            "--estimate" => self.estimator = Estimator::parse(&text(parser, option)?).map_err(UsageError::Param)?,
            "--threshold-rule" => {
                self.rule = ThresholdRule::parse(&text(parser, option)?).map_err(UsageError::Param)?
            }
            "--bridge" => self.bridge = number(option, &text(parser, option)?)?,
            "--beam-width" => self.beam_width = number(option, &text(parser, option)?)?,
            "--sweeps" => self.sweeps = Some(sweep_range(&text(parser, option)?)?),
            "--pose" => {
                let v = text(parser, option)?;
                let span = PoseSpan::parse(&v).ok_or(UsageError::Shape {
                    option,
                    value: v.clone(),
                    expected: "SWEEPS:X,Y,HEADING like 1-12:100,0,90 (cm, cm, degrees)",
                })?;
                self.poses.push(span);
            }
            "--estimate-poses" => self.estimate_poses = flag(parser, option)?,
            "--stops" => self.stops = Stop::parse_list(&text(parser, option)?).map_err(UsageError::Stops)?,
            "--png" => self.png = Some(path(parser, option)?),
            "--svg" => self.svg = Some(path(parser, option)?),
            "--particles" => self.particles = Some(path(parser, option)?),
            "--size" => self.size = map_size(&text(parser, option)?)?,
            // The decoder's settings, by the names `DecoderConfig::apply` takes.
            "--dialect" | "--units" | "--no-echo" | "--max-range" | "--angle-offset" | "--angle-direction"
            | "--sweep-start" | "--sweep-step" | "--range-scale" | "--range-offset" => {
                let v = text(parser, option)?;
                self.decoder.apply(&option[2..], &v).map_err(UsageError::Decoder)?;
            }
            _ => return Err(UsageError::UnknownOption(option.into())),
        }
        Ok(())
    }

    /// The command, once every word is read: a file is needed, and the parameters must hold.
    fn finish(self) -> Result<Command, UsageError> {
        let file = self.file.ok_or(UsageError::MissingFile)?;
        let params = Params::new(self.threshold, self.min_weight, self.method)
            .and_then(|p| p.with_min_neighbours(self.min_neighbours))
            .and_then(|p| p.with_bridge(self.bridge))
            .and_then(|p| p.with_beam_width(self.beam_width))
            .map(|p| p.with_estimator(self.estimator).with_rule(self.rule))
            .map_err(UsageError::Param)?;
        if params.method() == Method::Linkage {
            if params.bridge() > 0 {
                return Err(UsageError::SweepOnly("--bridge"));
            }
            if params.rule() == ThresholdRule::Range {
                return Err(UsageError::SweepOnly("--threshold-rule range"));
            }
        }
        if !self.stops.is_empty() && !self.estimate_poses {
            return Err(UsageError::Stops(
                "--stops says where the rig stood still for --estimate-poses; add it".into(),
            ));
        }
        Ok(Command::Analyze(Box::new(AnalyzeArgs {
            file,
            params,
            all: self.all,
            json: self.json,
            decoder: self.decoder,
            sweeps: self.sweeps,
            poses: self.poses,
            estimate_poses: self.estimate_poses,
            stops: self.stops,
            png: self.png,
            svg: self.svg,
            particles: self.particles,
            size: self.size,
        })))
    }
}

/// Parses the words after `analyze`.
fn parse_analyze(parser: &mut Parser) -> Result<Command, UsageError> {
    let mut draft = AnalyzeDraft::new();
    while let Some(word) = next_word(parser, ANALYZE_OPTIONS)? {
        match word {
            Word::Help => return Ok(Command::AnalyzeHelp),
            // Any bytes make a file name (`-` is standard input).
            Word::Value(v) => draft.set_file(PathBuf::from(v))?,
            Word::Option(option) => draft.set(option, parser)?,
        }
    }
    draft.finish()
}

/// `--sweeps A-B` (or `N`) of `analyze`: 1-based, A ≤ B.
fn sweep_range(v: &str) -> Result<(usize, usize), UsageError> {
    let bad =
        || UsageError::Shape { option: "--sweeps", value: v.to_string(), expected: "a range like 1-12 (1-based)" };
    let (a, b) = v.split_once('-').unwrap_or((v, v));
    let (a, b): (usize, usize) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if a == 0 || b < a {
        return Err(bad());
    }
    Ok((a, b))
}

/// `--size WxH`: each side 1 to 8192 px.
fn map_size(v: &str) -> Result<(u32, u32), UsageError> {
    let bad = || UsageError::Shape {
        option: "--size",
        value: v.to_string(),
        expected: "WIDTHxHEIGHT in px, like 1600x1200 (at most 8192)",
    };
    let (w, h) = v.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    if w == 0 || h == 0 || w > 8192 || h > 8192 {
        return Err(bad());
    }
    Ok((w, h))
}

/// Parses the words after `simulate`.
fn parse_simulate(parser: &mut Parser) -> Result<Command, UsageError> {
    let mut a = SimulateArgs {
        scene: "demo".into(),
        sweeps: 2,
        dialect: Dialect::Sonarmap,
        seed: 1,
        output: None,
        print_scene: false,
        print_shapes: false,
    };
    while let Some(word) = next_word(parser, SIMULATE_OPTIONS)? {
        let option = match word {
            Word::Help => return Ok(Command::SimulateHelp),
            Word::Value(v) => return Err(UsageError::SimulateArgument(v.to_string_lossy().into())),
            Word::Option(option) => option,
        };
        match option {
            "--scene" => a.scene = text(parser, option)?,
            "--sweeps" => {
                let v = text(parser, option)?;
                a.sweeps = number(option, &v)?;
                if a.sweeps == 0 || a.sweeps > MAX_SWEEPS {
                    return Err(UsageError::Shape {
                        option,
                        value: v,
                        expected: "a whole number of sweeps from 1 to 10000",
                    });
                }
            }
            "--dialect" => {
                let v = text(parser, option)?;
                a.dialect = Dialect::parse(&v).map_err(UsageError::Decoder)?;
                if !sonarmap_sim::writes(a.dialect) {
                    return Err(UsageError::Shape {
                        option,
                        value: v,
                        expected: "a dialect the simulator writes: sonarmap, lines, period, star, semicolon, colon, \
                                   paren or labelled",
                    });
                }
            }
            "--seed" => a.seed = number(option, &text(parser, option)?)?,
            "--output" => a.output = Some(path(parser, option)?),
            "--print-scene" => a.print_scene = flag(parser, option)?,
            "--print-shapes" => a.print_shapes = flag(parser, option)?,
            _ => return Err(UsageError::UnknownOption(option.into())),
        }
    }
    Ok(Command::Simulate(a))
}

#[cfg(test)]
mod tests;
