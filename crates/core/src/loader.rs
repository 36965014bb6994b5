//! A source decoded as it streams in, slice by slice, into [`Batch`]es.
//!
//! The page reads large files in a Web Worker, a slice at a time, so neither the whole file nor
//! the whole log has to sit in the worker's memory and the page can show progress. The loader
//! gives exactly what [`Log::from_source`](crate::log::Log::from_source) gives for the whole
//! source at once (a test holds it to that on every split): plain text goes through one
//! decoder; a sonarmap recording is replayed line by line, chunk by chunk with its times, and
//! its restarts start a new decoder as live.

use crate::batch::{Batch, Encoder};
use crate::decode::{DecodeStats, Decoder, DecoderConfig, Dialect, Format, Record, Sink};
use crate::recording::{Entry, Recording, RecordingError, MAGIC};

/// The longest recording line read (an escaped chunk of a serial read is far shorter).
pub const MAX_RECORDING_LINE: usize = 16 << 20;

/// Decodes a source pushed in slices; see the module docs. Its records go to `S`: a list
/// ([`Loader::new`], [`Loader::take_batch`]) or their wire form ([`Loader::encoding`],
/// [`Loader::take_encoded`]: what a large file's reader posts).
#[derive(Debug)]
pub struct Loader<S = Vec<Record>> {
    config: DecoderConfig,
    mode: Mode,
    pending: S,
    stats_before: DecodeStats,
    stats: DecodeStats,
    format: Option<Format>,
    dialect: Dialect,
    hello: Option<String>,
    bytes_read: u64,
}

#[derive(Debug)]
enum Mode {
    /// Too few bytes yet to tell a recording from text.
    Start(Vec<u8>),
    Plain(Decoder),
    Recording(Replay),
}

/// A recording being replayed: its header so far, the unfinished line, the decoder once the
/// first chunk came.
#[derive(Debug)]
struct Replay {
    header: Box<Recording>,
    line: Vec<u8>,
    number: usize,
    decoder: Option<Decoder>,
    restart: bool,
}

impl Loader {
    /// A loader for a source decoded with `config` (a recording brings its own settings).
    pub fn new(config: DecoderConfig) -> Self {
        Loader::with_sink(config)
    }

    /// What was decoded since the last batch, with the state after it.
    pub fn take_batch(&mut self) -> Batch {
        let records = std::mem::take(&mut self.pending);
        Batch { records, ..self.state() }
    }
}

impl Loader<Encoder> {
    /// A loader that writes its records in their wire form as it decodes them.
    pub fn encoding(config: DecoderConfig) -> Self {
        Loader::with_sink(config)
    }

    /// The bytes of the batch decoded since the last call: what
    /// `take_batch().encode()` gives, without the list of records.
    pub fn take_encoded(&mut self) -> Vec<u8> {
        let state = self.state();
        self.pending.take(&state)
    }
}

impl<S: Sink + Default> Loader<S> {
    fn with_sink(config: DecoderConfig) -> Self {
        Loader {
            config,
            mode: Mode::Start(Vec::new()),
            pending: S::default(),
            stats_before: DecodeStats::default(),
            stats: DecodeStats::default(),
            format: None,
            dialect: config.dialect,
            hello: None,
            bytes_read: 0,
        }
    }

    /// The decoder's state now, with no records.
    fn state(&self) -> Batch {
        Batch {
            records: Vec::new(),
            stats: self.stats,
            format: self.format,
            dialect: self.dialect,
            hello: self.hello.clone(),
            bytes_read: self.bytes_read,
        }
    }

    /// Decodes the next slice of the source.
    pub fn push(&mut self, bytes: &[u8]) -> Result<(), RecordingError> {
        self.bytes_read += bytes.len() as u64;
        if let Mode::Start(held) = &mut self.mode {
            held.extend_from_slice(bytes);
            let magic = MAGIC.as_bytes();
            if held.len() < magic.len() && magic.starts_with(held) {
                return Ok(());
            }
            let held = std::mem::take(held);
            self.decide(&held);
            return self.feed(&held);
        }
        self.feed(bytes)
    }

    /// Ends the source: decodes what is left (a last line without a line end).
    pub fn finish(&mut self) -> Result<(), RecordingError> {
        if let Mode::Start(held) = &mut self.mode {
            let held = std::mem::take(held);
            self.decide(&held);
            self.feed(&held)?;
        }
        match &mut self.mode {
            Mode::Start(_) => {}
            Mode::Plain(d) => {
                d.finish(&mut self.pending);
                self.seen_plain();
            }
            Mode::Recording(replay) => {
                if !replay.line.is_empty() {
                    let line = std::mem::take(&mut replay.line);
                    self.entry(&line)?;
                }
                // A recording without chunks still ends with its own decoder's state (its
                // dialect), as `Log::from_source` gives it.
                if let Mode::Recording(replay @ Replay { decoder: None, .. }) = &mut self.mode {
                    replay.decoder = Some(Decoder::new(replay.header.config));
                }
                if let Mode::Recording(Replay { decoder: Some(d), .. }) = &mut self.mode {
                    d.finish(&mut self.pending);
                }
                self.seen_recording();
            }
        }
        Ok(())
    }

    fn decide(&mut self, first: &[u8]) {
        self.mode = if Recording::is_recording(first) {
            Mode::Recording(Replay {
                header: Box::default(),
                line: Vec::new(),
                number: 0,
                decoder: None,
                restart: false,
            })
        } else {
            Mode::Plain(Decoder::new(self.config))
        };
    }

    fn feed(&mut self, bytes: &[u8]) -> Result<(), RecordingError> {
        match &mut self.mode {
            Mode::Start(_) => Ok(()),
            Mode::Plain(d) => {
                d.push_at(bytes, None, &mut self.pending);
                self.seen_plain();
                Ok(())
            }
            Mode::Recording(_) => {
                let mut rest = bytes;
                while let Some(end) = rest.iter().position(|&b| b == b'\n') {
                    let line = {
                        let Mode::Recording(replay) = &mut self.mode else { unreachable!("mode is Recording") };
                        replay.line.extend_from_slice(&rest[..end]);
                        std::mem::take(&mut replay.line)
                    };
                    self.entry(&line)?;
                    rest = &rest[end + 1..];
                }
                let Mode::Recording(replay) = &mut self.mode else { unreachable!("mode is Recording") };
                replay.line.extend_from_slice(rest);
                if replay.line.len() > MAX_RECORDING_LINE {
                    return Err(RecordingError::BadLine {
                        line: replay.number + 1,
                        why: format!("longer than {} MB: this is not a sonarmap recording", MAX_RECORDING_LINE >> 20),
                    });
                }
                self.seen_recording();
                Ok(())
            }
        }
    }

    /// One whole line of a recording.
    fn entry(&mut self, line: &[u8]) -> Result<(), RecordingError> {
        let Mode::Recording(replay) = &mut self.mode else { return Ok(()) };
        replay.number += 1;
        let text = String::from_utf8_lossy(line);
        let started = replay.decoder.is_some();
        match Entry::parse(replay.number, &text, &mut replay.header, started)? {
            Entry::Header => {}
            Entry::Restart(_) => replay.restart = started,
            Entry::Chunk(t, data) => {
                let config = replay.header.config;
                let decoder = match replay.decoder.take() {
                    None => Decoder::new(config),
                    Some(mut old) if replay.restart => {
                        // As live: the stream that ended is finished, then a new one starts.
                        old.finish(&mut self.pending);
                        note(&old, &mut self.stats, self.stats_before, &mut self.format, &mut self.hello);
                        self.stats_before = self.stats;
                        Decoder::new(config.continued(old.dialect()))
                    }
                    Some(d) => d,
                };
                replay.restart = false;
                let d = replay.decoder.insert(decoder);
                d.push_at(&data, Some(t), &mut self.pending);
            }
        }
        Ok(())
    }

    fn seen_plain(&mut self) {
        if let Mode::Plain(d) = &self.mode {
            note(d, &mut self.stats, self.stats_before, &mut self.format, &mut self.hello);
            self.dialect = d.dialect();
        }
    }

    fn seen_recording(&mut self) {
        if let Mode::Recording(Replay { decoder: Some(d), .. }) = &self.mode {
            note(d, &mut self.stats, self.stats_before, &mut self.format, &mut self.hello);
            self.dialect = d.dialect();
        }
    }
}

/// Takes in a decoder's state as [`crate::log::Log`] does after each push.
fn note(
    d: &Decoder,
    stats: &mut DecodeStats,
    before: DecodeStats,
    format: &mut Option<Format>,
    hello: &mut Option<String>,
) {
    *stats = before.plus(d.stats());
    *format = format.or(d.format());
    if hello.is_none() {
        *hello = d.hello().map(str::to_string);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::Log;

    fn sources() -> Vec<Vec<u8>> {
        let live = DecoderConfig { live: true, ..Default::default() };
        let mut rec = Recording::new(live);
        rec.set_meta("source", "test");
        rec.push(0.0, b"2.5\n#sonarmap-rig,1.0,step=1\n90,50");
        rec.push(10.0, b".5\n91,-\n92,oops\n#sweep,1\n#pose,10,0,90\n93,5");
        rec.push_restart(20.0);
        rec.push(25.0, b"1\n94,60,left\n\xff\xfe\n");
        rec.push(30.0, b"95,61\n#sweep,2\n96,6");
        vec![
            b"angle,distance\n0,10\n1,11\r\n2,-\nbad\n3,13,tag\n4,400\n".to_vec(),
            b"x,y\n1,2\n3,4\nnope\n5,6".to_vec(),
            b"Type,Distance0,Distance1,Distance2\n1,86,0,85\n0,70,71,72\n".to_vec(),
            b"Angle: 10 Distance: 20 cm\nAngle: 11 Distance: 21 cm\n".to_vec(),
            rec.to_text().into_bytes(),
            b"# sonarmap recording v1\n# decoder: dialect=lines\n@0 1,2\\n\n!5 restart\n@6 3,4\\n".to_vec(),
            b"# sonarmap rec".to_vec(),
            Vec::new(),
        ]
    }

    /// The log `bytes` loads to, cut at `cuts`; a loader writing the wire form as it decodes
    /// (the large-file reader's) is held to give the very bytes of each batch encoded.
    fn loaded(bytes: &[u8], cuts: &[usize]) -> Result<Log, RecordingError> {
        let mut loader = Loader::new(DecoderConfig::default());
        let mut encoding = Loader::encoding(DecoderConfig::default());
        let mut log = Log::default();
        let mut at = 0;
        let mut points: Vec<usize> = cuts.iter().map(|c| c % (bytes.len() + 1)).collect();
        points.sort_unstable();
        for p in points.into_iter().chain([bytes.len()]) {
            let pushed = loader.push(&bytes[at..p]);
            assert_eq!(encoding.push(&bytes[at..p]).is_err(), pushed.is_err());
            pushed?;
            at = p;
            // A batch round trip too, as the page receives it.
            let encoded = loader.take_batch().encode();
            assert_eq!(encoding.take_encoded(), encoded, "the wire form written as decoded");
            log.absorb(Batch::decode(&encoded).expect("own batch"));
        }
        let finished = loader.finish();
        assert_eq!(encoding.finish().is_err(), finished.is_err());
        finished?;
        let last = loader.take_batch();
        assert_eq!(encoding.take_encoded(), last.encode(), "the wire form written as decoded");
        log.absorb(last);
        Ok(log)
    }

    fn same(a: &Log, b: &Log) {
        assert_eq!(a.readings, b.readings);
        assert_eq!(a.points, b.points);
        assert_eq!(a.bad_lines, b.bad_lines);
        assert_eq!(a.recent_bad, b.recent_bad);
        assert_eq!(a.stats, b.stats);
        assert_eq!(a.format, b.format);
        assert_eq!(a.dialect, b.dialect);
        assert_eq!(a.sweep_marks, b.sweep_marks);
        assert_eq!(a.metas, b.metas);
        assert_eq!(a.hello, b.hello);
        assert_eq!(a.poses, b.poses);
        assert_eq!(a.tags, b.tags);
    }

    #[test]
    fn whole_sources_load_as_from_source() {
        for s in sources() {
            let direct = Log::from_source(&s, DecoderConfig::default()).expect("valid");
            same(&loaded(&s, &[]).expect("valid"), &direct);
        }
    }

    /// Found by fuzzing (`recording` target): a recording with no chunk loaded as `auto`, the
    /// caller's dialect, where the whole-file loader said `lines`.
    #[test]
    fn a_recording_without_chunks_loads_as_from_source() {
        for bytes in [&b"# sonarmap recording v1\n"[..], b"# sonarmap recording v1\n# decoder: dialect=star\n"] {
            let direct = Log::from_source(bytes, DecoderConfig::default()).expect("valid");
            same(&loaded(bytes, &[]).expect("valid"), &direct);
        }
    }

    /// Found by fuzzing (`recording` target, `regressions/recording/stray-carriage-returns`):
    /// carriage returns before a chunk line's end were stripped twice by the whole-file reader.
    #[test]
    fn stray_carriage_returns_load_as_from_source() {
        let bytes = b"# sonarmap recording v1\n@0 1,2\\nx,5\r\r\r\n@1 y\\n3,4\r\r\n!2 restart\r\r\r\n@3 z,\r\r";
        let direct = Log::from_source(bytes, DecoderConfig::default()).expect("valid");
        assert!(direct.stats.bad > 0, "{direct:?}");
        for cuts in [&[][..], &[30], &[27, 28, 29, 50]] {
            same(&loaded(bytes, cuts).expect("valid"), &direct);
        }
    }

    #[test]
    fn bad_recordings_are_errors_as_from_source() {
        for bad in [&b"# sonarmap recording v1\n@x 12\n"[..], b"# sonarmap recording v9\n@0 1\n"] {
            let e = loaded(bad, &[3, 30]).unwrap_err();
            assert_eq!(Some(e), Log::from_source(bad, DecoderConfig::default()).err());
        }
        let mut long = b"# sonarmap recording v1\n@0 ".to_vec();
        long.resize(MAX_RECORDING_LINE + 100, b'1');
        assert!(loaded(&long, &[]).unwrap_err().to_string().contains("longer than"));
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            #[test]
            fn any_split_loads_as_from_source(which in 0usize..8, cuts in proptest::collection::vec(0usize..400, 0..12)) {
                let s = &sources()[which];
                let direct = Log::from_source(s, DecoderConfig::default()).expect("valid");
                same(&loaded(s, &cuts).expect("valid"), &direct);
            }
        }
    }
}
