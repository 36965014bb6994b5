//! Auto-detection: which dialect reads the first bytes of a stream best.
//!
//! Every candidate dialect frames and parses the bytes as they come, one byte at a time; its
//! score is the data records it reads minus the ones it rejects (banners and comments count
//! neither way). A dialect is chosen at the first byte after which one candidate has read
//! [`CONFIDENT`] records and leads, at a line end (where all line-framed dialects have seen the
//! same lines; ties go to the earlier candidate), or elsewhere by [`MARGIN`] points (so a dialect
//! whose records end sooner, like `.`-terminated ones inside decimals, cannot win on timing), or
//! when [`DETECT_LIMIT`]
//! bytes are held, or when the stream ends. Because the decision is tied to a byte position and
//! not to how the bytes were chunked, every chunking of a stream decodes the same. In live mode
//! the first record is left out of the scores (it may be the tail of one sent before we joined),
//! just as the decoder will drop it.

use super::config::{DecoderConfig, Dialect};
use super::framer::DEFAULT_MAX_LINE;
use super::text::{parse_unit, Unit};

/// Bytes held at most before a dialect is chosen.
pub const DETECT_LIMIT: usize = 4096;
/// Data records after which a leading dialect is trusted.
pub const CONFIDENT: i64 = 4;
/// How far the leader must be ahead of the runner-up to be chosen before the limit.
pub const MARGIN: i64 = 2;

/// Candidates in order of preference when they score the same.
const CANDIDATES: [Dialect; 8] = [
    Dialect::Lines,
    Dialect::Period,
    Dialect::Semicolon,
    Dialect::Star,
    Dialect::Colon,
    Dialect::Paren,
    Dialect::Labelled,
    Dialect::PerSweep,
];

#[derive(Clone, Debug)]
struct Trial {
    dialect: Dialect,
    unit: Vec<u8>,
    units: u64,
    score: i64,
    good: i64,
}

impl Trial {
    fn end_unit(&mut self, live: bool) {
        let unit = std::mem::take(&mut self.unit);
        self.units += 1;
        let Ok(text) = std::str::from_utf8(&unit) else {
            self.score -= 1;
            return;
        };
        let parsed = parse_unit(self.dialect, text);
        if self.units == 1 && live && !matches!(parsed, Unit::Hello(_)) {
            return;
        }
        match parsed {
            // A whole sweep in one record is worth several readings.
            Unit::Row { ref values, .. } if values.len() >= 10 => {
                self.score += CONFIDENT;
                self.good += CONFIDENT;
            }
            u if u.is_data() => {
                self.score += 1;
                self.good += 1;
            }
            Unit::Bad(_) => self.score -= 1,
            _ => {}
        }
    }
}

/// Watches the first bytes of a stream and picks its dialect.
#[derive(Clone, Debug)]
pub struct Detector {
    trials: Vec<Trial>,
    held: Vec<u8>,
    /// Where each pushed chunk starts in `held`, and when it arrived.
    times: Vec<(usize, Option<f64>)>,
    live: bool,
}

/// Bytes held during detection, with the arrival time of each chunk.
#[derive(Clone, Debug, Default)]
pub struct Held {
    /// The bytes.
    pub bytes: Vec<u8>,
    /// `(offset into bytes, arrival time)` of each chunk, ascending.
    pub times: Vec<(usize, Option<f64>)>,
}

impl Detector {
    /// A detector for a stream decoded with `config` (only `live` matters here).
    pub fn new(config: &DecoderConfig) -> Self {
        let trials = CANDIDATES
            .iter()
            .map(|&dialect| Trial { dialect, unit: Vec::new(), units: 0, score: 0, good: 0 })
            .collect();
        Detector { trials, held: Vec::new(), times: Vec::new(), live: config.live }
    }

    /// Takes `bytes` (arrived at `t_ms`); once a dialect is chosen returns it with the bytes
    /// held so far (to be replayed) and how many of `bytes` those include.
    pub fn push(&mut self, bytes: &[u8], t_ms: Option<f64>) -> Option<(Dialect, Held, usize)> {
        self.times.push((self.held.len(), t_ms));
        for (i, &b) in bytes.iter().enumerate() {
            self.held.push(b);
            let mut ended = false;
            for t in &mut self.trials {
                if b == b'\n' || t.dialect.terminators().contains(&b) {
                    t.end_unit(self.live);
                    ended = true;
                } else if t.unit.len() < DEFAULT_MAX_LINE {
                    t.unit.push(b);
                }
            }
            let decided = if self.held.len() >= DETECT_LIMIT {
                Some(self.best())
            } else if ended {
                self.confident(b == b'\n')
            } else {
                None
            };
            if let Some(d) = decided {
                return Some((d, self.take_held(), i + 1));
            }
        }
        None
    }

    /// The stream ended: picks a dialect from everything seen; returns it and the held bytes.
    pub fn finish(&mut self) -> (Dialect, Held) {
        for t in &mut self.trials {
            if !t.unit.is_empty() {
                t.end_unit(self.live);
            }
        }
        (self.best(), self.take_held())
    }

    fn take_held(&mut self) -> Held {
        Held { bytes: std::mem::take(&mut self.held), times: std::mem::take(&mut self.times) }
    }

    /// The leader, if it has enough records and a clear lead. At a line end every line-framed
    /// dialect has seen the same lines, so being first (ties to the preferred) is enough there.
    fn confident(&self, at_line_end: bool) -> Option<Dialect> {
        let (d, good) = self.leader();
        let lead = self.trials.iter().find(|t| t.dialect == d).map_or(0, |t| t.score);
        let runner_up = self.trials.iter().filter(|t| t.dialect != d).map(|t| t.score).max().unwrap_or(i64::MIN);
        (good >= CONFIDENT && (at_line_end || lead - runner_up >= MARGIN)).then_some(d)
    }

    fn leader(&self) -> (Dialect, i64) {
        let mut best = &self.trials[0];
        for t in &self.trials[1..] {
            if t.score > best.score {
                best = t;
            }
        }
        (best.dialect, best.good)
    }

    fn best(&self) -> Dialect {
        match self.leader() {
            (d, good) if good > 0 => d,
            _ => Dialect::Lines,
        }
    }
}
