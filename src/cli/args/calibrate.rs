//! `calibrate`'s command line: `analyze`'s options and the targets (a child of [`super`], whose
//! draft of `analyze`'s options it fills).

use std::path::PathBuf;

use lexopt::Parser;
use sonarmap_core::calibrate::{CalibrationError, Target};

use super::{next_word, text, AnalyzeArgs, AnalyzeDraft, Command, UsageError, Word, ANALYZE_OPTIONS};

/// The options of `sonarmap calibrate`: `analyze`'s, and the targets.
#[derive(Debug, PartialEq)]
pub struct CalibrateArgs {
    /// The file and how to decode and cluster it.
    pub analyze: AnalyzeArgs,
    /// The objects at known distances.
    pub targets: Vec<Target>,
}

/// Parses the words after `calibrate`: `analyze`'s, and one or more `--target RANGE[@BEARING]`.
pub(super) fn parse_calibrate(parser: &mut Parser) -> Result<Command, UsageError> {
    let mut draft = AnalyzeDraft::new();
    let mut targets = Vec::new();
    while let Some(word) = next_word(parser, ANALYZE_OPTIONS)? {
        match word {
            Word::Help => return Ok(Command::CalibrateHelp),
            Word::Value(v) => draft.set_file(PathBuf::from(v))?,
            Word::Option("--target") => {
                targets.push(Target::parse(&text(parser, "--target")?).map_err(UsageError::Target)?);
            }
            Word::Option(option) => draft.set(option, parser)?,
        }
    }
    if targets.is_empty() {
        return Err(UsageError::Target(CalibrationError::NoTargets));
    }
    match draft.finish()? {
        Command::Analyze(analyze) => Ok(Command::Calibrate(Box::new(CalibrateArgs { analyze: *analyze, targets }))),
        other => Ok(other),
    }
}
