//! Why a session could not be opened or changed: one error type for the session, its sources
//! and the session files that wrap them.

use std::fmt;

use sonarmap_core::analysis::AnalysisError;
use sonarmap_core::cluster::ParamError;
use sonarmap_core::recording::RecordingError;

/// Why a session could not be opened or changed.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionError {
    /// A control value out of range.
    Param(ParamError),
    /// A method that does not suit the data.
    Analysis(AnalysisError),
    /// The source held no reading or point.
    Empty {
        /// The source's name.
        source: String,
        /// How many of its data lines were bad.
        bad_lines: u64,
    },
    /// A sonarmap recording that cannot be read.
    Recording(RecordingError),
}

impl fmt::Display for SessionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const EXPECTED: &str = "expected lines like `90,42.5`: angle in degrees, distance in cm";
        match self {
            SessionError::Param(e) => e.fmt(f),
            SessionError::Analysis(e) => e.fmt(f),
            SessionError::Empty { source, bad_lines: 0 } => write!(f, "{source} holds no readings ({EXPECTED})"),
            SessionError::Empty { source, bad_lines } => {
                write!(f, "{source} holds no readings: all {bad_lines} data lines were bad ({EXPECTED})")
            }
            SessionError::Recording(e) => e.fmt(f),
        }
    }
}

impl std::error::Error for SessionError {}

impl From<ParamError> for SessionError {
    fn from(e: ParamError) -> Self {
        SessionError::Param(e)
    }
}

impl From<AnalysisError> for SessionError {
    fn from(e: AnalysisError) -> Self {
        SessionError::Analysis(e)
    }
}
