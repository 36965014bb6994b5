//! Command-line parsing: words in, a typed command out, or a usage error that says what to fix.

use std::ffi::OsString;
use std::fmt;
use std::path::PathBuf;

use sonarmap::cluster::{Method, ParamError, Params};
use sonarmap::decode::{ConfigError, DecoderConfig};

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
    Analyze(AnalyzeArgs),
}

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
}

impl fmt::Display for UsageError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UsageError::NoCommand => write!(f, "no command given: try `sonarmap analyze FILE`"),
            UsageError::UnknownCommand(c) => {
                write!(f, "unknown command `{c}`: the command is `analyze`")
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
        }
    }
}

fn example(option: &str) -> &'static str {
    match option {
        "--threshold" => "10",
        "--min-weight" => "3",
        "--method" => "linkage",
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
        Some(other) if other.starts_with('-') => return Err(UsageError::UnknownOption(other.into())),
        Some(other) => return Err(UsageError::UnknownCommand(other.into())),
        None => return Err(UsageError::NotUnicode(first.to_string_lossy().into())),
    }

    let mut file: Option<PathBuf> = None;
    let (mut threshold, mut min_weight, mut method) = (10.0, 1u64, Method::Sweep);
    let (mut all, mut json) = (false, false);
    let mut decoder = DecoderConfig::default();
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
            "--dialect" | "--units" | "--no-echo" | "--max-range" | "--angle-offset" | "--angle-direction"
            | "--sweep-start" | "--sweep-step" => {
                let key = &name[2..];
                let v = value("--dialect")?;
                decoder.apply(key, &v).map_err(UsageError::Decoder)?;
            }
            "--all" if inline.is_none() => all = true,
            "--json" if inline.is_none() => json = true,
            _ => return Err(UsageError::UnknownOption(text.to_string())),
        }
    }
    let file = file.ok_or(UsageError::MissingFile)?;
    let params = Params::new(threshold, min_weight, method).map_err(UsageError::Param)?;
    Ok(Command::Analyze(AnalyzeArgs { file, params, all, json, decoder }))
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
        assert_eq!(d.dialect, sonarmap::decode::Dialect::PerSweep);
        assert_eq!(d.units, sonarmap::decode::Units::Mm);
        assert_eq!(d.no_echo.sentinel, Some(308.7));
        assert_eq!(d.no_echo.max_range_cm, 300.0);
        assert_eq!((d.angle.offset_deg, d.angle.direction), (90.0, -1.0));
        assert_eq!((d.sweep_layout.start_deg, d.sweep_layout.step_deg), (120.0, -1.0));
    }
}
