//! `track`'s command line: `analyze`'s options and the rig's clock (a child of [`super`], whose
//! draft of `analyze`'s options it fills).

use std::path::PathBuf;

use lexopt::Parser;

use super::{next_word, number, text, AnalyzeArgs, AnalyzeDraft, Command, UsageError, Word, ANALYZE_OPTIONS};

/// The options of `sonarmap track`: `analyze`'s, and the time between readings.
#[derive(Debug, PartialEq)]
pub struct TrackArgs {
    /// The file and how to decode and cluster it.
    pub analyze: AnalyzeArgs,
    /// Milliseconds between readings, if given (else the hello line's, else 30).
    pub reading_ms: Option<f64>,
}

/// Parses the words after `track`: `analyze`'s, and `--reading-ms MS`.
pub(super) fn parse_track(parser: &mut Parser) -> Result<Command, UsageError> {
    let mut draft = AnalyzeDraft::new();
    let mut reading_ms = None;
    while let Some(word) = next_word(parser, ANALYZE_OPTIONS)? {
        match word {
            Word::Help => return Ok(Command::TrackHelp),
            Word::Value(v) => draft.set_file(PathBuf::from(v))?,
            Word::Option("--reading-ms") => {
                let ms: f64 = number("--reading-ms", &text(parser, "--reading-ms")?)?;
                if !(ms.is_finite() && ms > 0.0 && ms <= 60_000.0) {
                    return Err(UsageError::Shape {
                        option: "--reading-ms",
                        value: ms.to_string(),
                        expected: "a time between readings above 0 and at most 60000 ms",
                    });
                }
                reading_ms = Some(ms);
            }
            Word::Option(option @ ("--all" | "--sweeps")) => return Err(UsageError::TrackScope(option)),
            Word::Option(option) => draft.set(option, parser)?,
        }
    }
    match draft.finish()? {
        Command::Analyze(analyze) => Ok(Command::Track(Box::new(TrackArgs { analyze: *analyze, reading_ms }))),
        other => Ok(other),
    }
}
