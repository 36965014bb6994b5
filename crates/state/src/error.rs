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
    /// Poses could not be estimated from the sweeps, or a stop's not accepted.
    Stops(ProposalError),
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
            SessionError::Stops(e) => e.fmt(f),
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

/// Why poses could not be estimated.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum StopsError {
    /// An `x,y` file: there are no sweeps to place.
    NoSweeps,
    /// The log has no `#stop` records and no poses were set for ranges of sweeps.
    NoStops,
    /// A live source keeps only its last sweeps: the stops' first sweeps are gone.
    Window,
    /// A stop (a pose set by hand) reaches past the log's sweeps.
    PastTheEnd {
        /// The stop's first sweep, 1-based.
        first: usize,
        /// The stop's last sweep, 1-based.
        last: usize,
        /// The log's sweeps.
        sweeps: usize,
    },
}

/// Why a stop's estimate could not be used (in the page: the stop-finding errors,
/// [`StopsError`], are the pose search's, in its worker).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ProposalError {
    /// No stop with that number.
    NoSuchStop(usize),
    /// That stop has no placement to accept (ambiguous, or not enough landmarks).
    NothingToAccept(usize),
    /// The pose search's answer is not one this build writes (a page and a worker's module
    /// from different builds).
    Garbled,
}

impl fmt::Display for StopsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StopsError::NoSweeps => {
                f.write_str("Estimate poses needs sweeps (angle,distance readings); this file holds x,y points")
            }
            StopsError::NoStops => f.write_str(
                "Estimate poses needs to know where the rig stood still: put a #stop line in the log each time \
                 the rig is moved, or set a pose (any guess) for each stop's sweeps below",
            ),
            StopsError::Window => f.write_str(
                "Estimate poses needs every sweep: this live source kept only its last ones; \
                 download the recording and open it",
            ),
            StopsError::PastTheEnd { first, last, sweeps } => {
                write!(f, "the pose for sweeps {first}–{last} goes past the log's {sweeps} sweeps")
            }
        }
    }
}

impl std::error::Error for StopsError {}

impl fmt::Display for ProposalError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ProposalError::NoSuchStop(k) => write!(f, "there is no stop {k}: press Estimate poses first"),
            ProposalError::NothingToAccept(k) => {
                write!(f, "stop {k} was not placed, so there is no pose to accept: type one or drag it on the map")
            }
            ProposalError::Garbled => {
                f.write_str("the pose search's answer did not arrive whole: reload the page and try again")
            }
        }
    }
}

impl std::error::Error for ProposalError {}

impl From<ProposalError> for SessionError {
    fn from(e: ProposalError) -> Self {
        SessionError::Stops(e)
    }
}
