//! What the page shows data from: a file, the built-in demo, a rig's live stream or the
//! simulated rig. A [`Source`] is the data and nothing the user chose about viewing it (that is
//! [`crate::preferences::Preferences`]); the session swaps one source for another through
//! [`crate::session::Session::replace_source`] alone.

use sonarmap_core::analysis::Analysis;
use sonarmap_core::batch::{Batch, BatchError};
use sonarmap_core::decode::{DecoderConfig, Dialect, Format};
use sonarmap_core::demo;
use sonarmap_core::log::Log;
use sonarmap_core::recording::Recording;
use sonarmap_core::truth::TrueObject;
use sonarmap_render::Persistence;

use crate::error::SessionError;
use crate::stream::Stream;

/// Above this many particles a file opens showing its last ten sweeps, not all of them (each
/// particle and its detection line are drawn on every frame).
pub const FILE_ALL_SWEEPS_PARTICLES: usize = 20_000;

/// The Sweeps a live source shows until the user chooses: the last three, a moving picture.
pub const LIVE_PERSISTENCE: Persistence = Persistence::Last(3);

/// The sweeps a live source keeps in memory: its window. A rig streams all day (a school day
/// is about a million readings), and what the page shows of it is recent: the largest Sweeps
/// but "all" is the last 10, and the timeline goes back a few minutes (50 sweeps of the
/// firmware's 181 steps at 28 ms are 4 minutes and a half). Older sweeps' readings,
/// particles and clusters are forgotten, so memory stays flat; they are in the recording, which
/// the page keeps whole in IndexedDB and opens whole on request. A file keeps everything.
pub const LIVE_SWEEPS: usize = 50;

/// Where a source's data comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Origin {
    /// A file (a log in any dialect, a recording, the demo, a restored recording).
    File,
    /// A rig over the serial port, streaming or disconnected (a reconnect resumes it).
    Rig,
    /// The simulated rig, playing a scene.
    Simulator,
}

/// The data on show. See the module docs.
#[derive(Clone, Debug)]
pub struct Source {
    name: String,
    log: Log,
    /// Every byte received (live), or the recording the file was.
    recording: Option<Recording>,
    /// The decoder and rates while bytes stream in.
    stream: Option<Stream>,
    origin: Origin,
    /// A simulated scene's true objects (empty for real data).
    truth: Vec<TrueObject>,
    /// The Sweeps shown when the user chose none.
    default_persistence: Persistence,
    /// An analysis made while the source was filled (a file loaded in batches clusters its
    /// sweeps as they arrive); the session takes it over instead of clustering again.
    pub(crate) prepared: Option<Analysis>,
    /// The sweeps kept in memory (a live source: [`LIVE_SWEEPS`]); `None` keeps every one.
    window: Option<usize>,
}

impl Source {
    fn new(name: &str, log: Log, origin: Origin) -> Self {
        let mut s = Source {
            name: name.to_string(),
            log,
            recording: None,
            stream: None,
            origin,
            truth: Vec::new(),
            default_persistence: Persistence::All,
            prepared: None,
            window: None,
        };
        s.settle_default_persistence();
        s
    }

    /// Opens `bytes` (named `name`): a text log in any dialect read with `config`, or a
    /// sonarmap recording (replayed exactly, with its own decoder settings).
    pub fn open(name: &str, bytes: &[u8], config: DecoderConfig) -> Result<Self, SessionError> {
        let log = Log::from_source(bytes, config).map_err(SessionError::Recording)?;
        if log.is_empty() {
            return Err(SessionError::Empty { source: name.to_string(), bad_lines: log.stats.bad });
        }
        let mut s = Source::new(name, log, Origin::File);
        s.recording = if Recording::is_recording(bytes) { Recording::parse(bytes).ok() } else { None };
        Ok(s)
    }

    /// The built-in demo sweep.
    pub fn demo() -> Self {
        Source::open(demo::DEMO_NAME, demo::DEMO_SWEEP.as_bytes(), DecoderConfig::default())
            .unwrap_or_else(|_| unreachable!("the embedded demo is tested to decode"))
    }

    /// An empty file source, filled in batches read elsewhere (the page's worker): see
    /// [`crate::session::Session::loading`].
    pub fn loading(name: &str) -> Self {
        Source::new(name, Log::default(), Origin::File)
    }

    /// An empty source that a rig's bytes will fill, decoded with `config` and recorded.
    pub fn live(name: &str, config: DecoderConfig) -> Self {
        Self::streaming(name, config, Origin::Rig)
    }

    /// An empty source that the simulated rig fills, with its scene's true objects.
    pub fn simulated(name: &str, config: DecoderConfig, truth: Vec<TrueObject>) -> Self {
        Source { truth, ..Self::streaming(name, config, Origin::Simulator) }
    }

    fn streaming(name: &str, config: DecoderConfig, origin: Origin) -> Self {
        let config = DecoderConfig { live: true, ..config };
        let mut recording = Recording::new(config);
        recording.set_meta("source", name);
        Source {
            recording: Some(recording),
            stream: Some(Stream::new(config, None)),
            default_persistence: LIVE_PERSISTENCE,
            window: Some(LIVE_SWEEPS),
            ..Source::new(name, Log::default(), origin)
        }
    }

    /// The source's name, as the page shows it.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The decoded data.
    pub fn log(&self) -> &Log {
        &self.log
    }

    /// The recording: every byte received, with times (live), or the file's recording.
    pub fn recording(&self) -> Option<&Recording> {
        self.recording.as_ref()
    }

    /// Where the data comes from.
    pub fn origin(&self) -> Origin {
        self.origin
    }

    /// A simulated scene's true objects (empty for real data).
    pub fn truth(&self) -> &[TrueObject] {
        &self.truth
    }

    /// The live stream, while bytes arrive.
    pub fn stream(&self) -> Option<&Stream> {
        self.stream.as_ref()
    }

    /// The dialect the data is read in (`auto` while a stream is still detecting).
    pub fn dialect(&self) -> Dialect {
        self.stream.as_ref().map_or(self.log.dialect, Stream::dialect)
    }

    /// The Sweeps shown when the user chose none: the last three for a live source; for a file
    /// every sweep, unless that is more particles than a frame draws quickly, then the last ten.
    pub fn default_persistence(&self) -> Persistence {
        self.default_persistence
    }

    /// The file rule of [`Self::default_persistence`], for the log as it stands.
    pub fn file_persistence(&self) -> Persistence {
        if self.log.has_more_particles_than(FILE_ALL_SWEEPS_PARTICLES) {
            Persistence::Last(10)
        } else {
            Persistence::All
        }
    }

    /// Works the default out again once a file's log is complete.
    fn settle_default_persistence(&mut self) {
        if self.origin == Origin::File {
            self.default_persistence = self.file_persistence();
        }
    }

    /// Replaces the true objects (a scene edited in place).
    pub(crate) fn set_truth(&mut self, objects: Vec<TrueObject>) {
        self.truth = objects;
    }

    /// Takes a stream's bytes (see [`Stream::push`]); 0 when the source does not stream.
    pub(crate) fn push_bytes(&mut self, bytes: &[u8], t_ms: f64) -> usize {
        match (self.stream.as_mut(), self.recording.as_mut()) {
            (Some(stream), Some(rec)) => stream.push(&mut self.log, rec, bytes, t_ms),
            _ => 0,
        }
    }

    /// The sweeps kept in memory, if the source forgets older ones (see [`LIVE_SWEEPS`]).
    pub fn window(&self) -> Option<usize> {
        self.window
    }

    /// Sets the sweeps kept in memory (`None`: every one): a live source's window, for tests
    /// and for a caller that needs a shorter or longer one.
    pub fn with_window(self, window: Option<usize>) -> Self {
        Source { window, ..self }
    }

    /// Forgets the sweeps older than the window, from `analysis` (sweep by sweep) and the log.
    pub(crate) fn keep_window(&mut self, analysis: &mut Analysis) {
        if let Some((reading, sweep)) = self.window.and_then(|n| analysis.keep_last(n)) {
            self.log.forget_before(reading, sweep);
        }
    }

    /// Forgets the recording's chunks before chunk `chunks`, stored elsewhere for good.
    pub(crate) fn forget_recorded(&mut self, chunks: usize) {
        if let Some(rec) = self.recording.as_mut().filter(|_| self.window.is_some()) {
            rec.chunks.forget_before(chunks);
        }
    }

    /// Ends the stream, keeping everything; returns whether there was one.
    pub(crate) fn end_stream(&mut self) -> bool {
        match self.stream.take() {
            Some(stream) => {
                stream.finish(&mut self.log);
                true
            }
            None => false,
        }
    }

    /// Streams again after [`Self::end_stream`] (a reconnect at `t_ms`): the decoder starts
    /// afresh, as the board resets when the port opens, and the recording goes on.
    pub(crate) fn resume_stream(&mut self, t_ms: f64) {
        let config = self.recording.as_ref().map_or(DecoderConfig { live: true, ..Default::default() }, |r| r.config);
        self.stream = Some(Stream::new(config.continued(self.log.dialect), Some(t_ms)));
        self.log.restart();
        if let Some(rec) = self.recording.as_mut() {
            rec.push_restart(t_ms);
        }
    }

    /// Room for all of a file's readings at once, from the first batch's density (growing a
    /// vector of millions by doubling copies it, a long pause). Only a hint: when that much
    /// memory is not to be had, the vector grows as usual.
    fn reserve(&mut self, records: usize, bytes_read: u64, size_bytes: f64, format: Option<Format>) {
        if self.log.readings.is_empty() && bytes_read > 0 && format != Some(Format::Cartesian) {
            let per_byte = records as f64 / bytes_read as f64;
            let _ = self.log.readings.try_reserve((per_byte * size_bytes * 1.05) as usize);
        }
    }

    /// Adds a batch of a file being loaded; returns the readings or points added.
    pub(crate) fn absorb(&mut self, batch: Batch, size_bytes: f64) -> usize {
        self.reserve(batch.records.len(), batch.bytes_read, size_bytes, batch.format);
        self.log.absorb(batch)
    }

    /// Adds an encoded batch, read straight into the log; returns the readings or points added
    /// and how many bytes of the file are read.
    pub(crate) fn absorb_encoded(&mut self, bytes: &[u8], size_bytes: f64) -> Result<(usize, u64), BatchError> {
        let mut decoding = Batch::decoding(bytes)?;
        let (stats, read, format) = (decoding.header.stats, decoding.header.bytes_read, decoding.header.format);
        // The decoder's counts so far (a batch's items may be runs of many readings).
        self.reserve((stats.readings + stats.points) as usize, read, size_bytes, format);
        Ok((self.log.absorb_encoded(&mut decoding)?, read))
    }

    /// The file being loaded has ended; an empty one is the same error as [`Self::open`] gives.
    pub(crate) fn finish_loading(&mut self) -> Result<(), SessionError> {
        if self.log.is_empty() {
            return Err(SessionError::Empty { source: self.name.clone(), bad_lines: self.log.stats.bad });
        }
        self.settle_default_persistence();
        Ok(())
    }
}
