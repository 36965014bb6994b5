//! A decoded log: everything one source (a file, an upload, the demo) held, ready to analyse.
//!
//! It owns the readings or points in arrival order plus the bad lines, so the clustering and the
//! summaries never have to go back to the bytes. Bad lines are kept up to [`KEPT_BAD_LINES`] with
//! their raw bytes; past that they are still counted.

use crate::decode::{BadLine, DecodeStats, Decoder, DecoderConfig, Dialect, Format, Meta, Record};
use crate::geometry::Point;
use crate::recording::{Recording, RecordingError};
use crate::store::{Points, Readings};

/// How many bad lines a log keeps in full (number, reason, raw bytes). The rest are counted.
pub const KEPT_BAD_LINES: usize = 100;
/// How many metadata records (banners, comments, acknowledgements) a log keeps.
pub const KEPT_METAS: usize = 100;
/// How many of the most recent bad lines a log keeps (for "show the last bad records").
pub const RECENT_BAD_LINES: usize = 20;

/// What a particle was read as (see [`Log::source_of`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ParticleSource {
    /// The range reported, cm.
    pub range_cm: f64,
    /// The bearing reported, degrees, in the rig's frame.
    pub bearing_deg: f64,
    /// The source line (0 when unknown).
    pub line: u64,
}

/// The decoded content of one source.
#[derive(Clone, Debug, Default)]
pub struct Log {
    /// Polar readings in arrival order (empty for a Cartesian source), 8 bytes each.
    pub readings: Readings,
    /// Cartesian points with their source line (empty for a polar source), 8 bytes each.
    pub points: Points,
    /// The first [`KEPT_BAD_LINES`] bad lines.
    pub bad_lines: Vec<BadLine>,
    /// The latest [`RECENT_BAD_LINES`] bad lines, oldest first.
    pub recent_bad: std::collections::VecDeque<BadLine>,
    /// The decoder's counts (its `bad` counts every bad line, kept or not).
    pub stats: DecodeStats,
    /// The data format; `None` when the source held no data line.
    pub format: Option<Format>,
    /// The dialect the source was read in.
    pub dialect: Dialect,
    /// Reading counts at which the rig marked a sweep end (`readings.len()` at the marker).
    pub sweep_marks: Vec<usize>,
    /// The first [`KEPT_METAS`] banners, comments, hellos and acknowledgements.
    pub metas: Vec<Meta>,
    /// Our firmware's hello line, if it spoke.
    pub hello: Option<String>,
    /// Labels the rig gave readings: the range of reading indices, and the label.
    pub tags: Vec<(std::ops::Range<usize>, String)>,
    /// Pose records: the reading count at which each took effect, and the pose.
    pub poses: Vec<(usize, crate::pose::Pose)>,
    /// Reading counts at which a `#stop` record said the rig was moved (see
    /// [`crate::pose::is_stop_mark`]).
    pub stops: Vec<usize>,
    /// Counts of the streams before the last restart (see [`Self::restart`]).
    stats_before: DecodeStats,
    /// The sweep (0-based, over the whole stream) of the first reading kept: 0 unless a live
    /// source's window forgot the older sweeps ([`Self::forget_before`]).
    first_sweep: usize,
}

impl Log {
    /// A log of Cartesian points (cm) already in one frame, e.g. generated ones.
    pub fn from_points(points: impl IntoIterator<Item = Point>) -> Self {
        let points: Points = points.into_iter().map(|p| (p, 0)).collect();
        let stats = DecodeStats { points: points.len() as u64, ..DecodeStats::default() };
        Log { points, stats, format: Some(Format::Cartesian), ..Log::default() }
    }

    /// Decodes a whole source held in memory, detecting its dialect.
    pub fn from_bytes(bytes: &[u8]) -> Self {
        Self::from_bytes_with(bytes, DecoderConfig::default())
    }

    /// Decodes a whole source held in memory with these settings.
    ///
    /// A sonarmap recording is replayed instead, chunk by chunk with its own settings, so it
    /// gives exactly the readings it gave live; an unreadable recording is an error.
    pub fn from_bytes_with(bytes: &[u8], config: DecoderConfig) -> Self {
        match Self::from_source(bytes, config) {
            Ok(log) => log,
            Err(_) => Self::decode(bytes, config),
        }
    }

    /// Like [`Self::from_bytes_with`], but an unreadable recording is reported, not decoded as text.
    pub fn from_source(bytes: &[u8], config: DecoderConfig) -> Result<Self, RecordingError> {
        if !Recording::is_recording(bytes) {
            return Ok(Self::decode(bytes, config));
        }
        let rec = Recording::parse(bytes)?;
        let mut decoder = Decoder::new(rec.config);
        let mut log = Log::default();
        for (i, (t, chunk)) in rec.chunks.iter().enumerate() {
            if rec.restarts.iter().any(|&(at, _)| at == i) && i > 0 {
                // As live: the stream that ended is finished, then a new one starts.
                log.finish(&mut decoder);
                log.restart();
                decoder = Decoder::new(rec.config.continued(decoder.dialect()));
            }
            log.push(&mut decoder, chunk, Some(t));
        }
        log.finish(&mut decoder);
        Ok(log)
    }

    fn decode(bytes: &[u8], config: DecoderConfig) -> Self {
        const DECODE_SLICE: usize = 64 * 1024;
        let mut decoder = Decoder::new(config);
        let mut log = Log::default();
        // A slice at a time (the decoder gives the same records however its input is cut):
        // the records in flight stay few and in cache, where a whole file's took a vector of
        // hundreds of megabytes, grown by copying. Decoding a 16 MB log got 1.7 times faster.
        for slice in bytes.chunks(DECODE_SLICE) {
            log.push(&mut decoder, slice, None);
        }
        log.finish(&mut decoder);
        log
    }

    /// Decodes `bytes` (arrived at `t_ms`) with `decoder` and adds what they complete; returns
    /// how many readings or points were added.
    pub fn push(&mut self, decoder: &mut Decoder, bytes: &[u8], t_ms: Option<f64>) -> usize {
        let mut records = Vec::new();
        decoder.push_at(bytes, t_ms, &mut records);
        self.take(decoder, records)
    }

    /// Ends the source: decodes a last unterminated record.
    pub fn finish(&mut self, decoder: &mut Decoder) -> usize {
        let mut records = Vec::new();
        decoder.finish(&mut records);
        self.take(decoder, records)
    }

    /// A new stream follows (a reconnect): the next decoder's counts add to these.
    pub fn restart(&mut self) {
        self.stats_before = self.stats;
    }

    fn take(&mut self, decoder: &Decoder, records: Vec<Record>) -> usize {
        let before = self.readings.len() + self.points.len();
        self.extend(records);
        self.stats = self.stats_before.plus(decoder.stats());
        self.format = self.format.or(decoder.format());
        self.dialect = decoder.dialect();
        if self.hello.is_none() {
            self.hello = decoder.hello().map(str::to_string);
        }
        self.readings.len() + self.points.len() - before
    }

    /// Adds a batch decoded elsewhere (the page's file-reading worker): its records, then the
    /// decoder's state after them, as [`Self::push`] would have.
    pub fn absorb(&mut self, mut batch: crate::batch::Batch) -> usize {
        let before = self.readings.len() + self.points.len();
        self.extend(std::mem::take(&mut batch.records));
        self.absorb_header(batch);
        self.readings.len() + self.points.len() - before
    }

    /// Adds an encoded batch's records as they are read (no vector of records in between);
    /// returns how many readings or points it added. On a damaged batch, the records before
    /// the damage have been added: the caller drops the log (a batch is the worker's own
    /// output, so damage is a fault, not a file's).
    pub fn absorb_encoded(
        &mut self,
        decoding: &mut crate::batch::Decoding<'_>,
    ) -> Result<usize, crate::batch::BatchError> {
        let before = self.readings.len() + self.points.len();
        while let Some(item) = decoding.next_item() {
            match item? {
                crate::batch::Item::Record(r) => self.extend([r]),
                crate::batch::Item::Run { first_line, pairs } => self.readings.extend_small(first_line, pairs),
            }
        }
        decoding.finish()?;
        self.absorb_header(std::mem::take(&mut decoding.header));
        Ok(self.readings.len() + self.points.len() - before)
    }

    /// Takes a batch's counts and decoder state (its records already added).
    fn absorb_header(&mut self, batch: crate::batch::Batch) {
        self.stats = batch.stats;
        self.format = self.format.or(batch.format);
        self.dialect = batch.dialect;
        if self.hello.is_none() {
            self.hello = batch.hello;
        }
    }

    /// Adds decoded records (the caller keeps `stats`/`format` current; see [`Self::push`]).
    pub fn extend(&mut self, records: impl IntoIterator<Item = Record>) {
        for r in records {
            match r {
                Record::Reading(reading) => self.readings.push(reading),
                Record::Point { pos, line } => self.points.push(pos, line),
                Record::Tag { label, readings } => {
                    let end = self.readings.len();
                    self.tags.push((end.saturating_sub(readings)..end, label));
                }
                Record::Bad(bad) => {
                    if self.recent_bad.len() == RECENT_BAD_LINES {
                        self.recent_bad.pop_front();
                    }
                    self.recent_bad.push_back(bad.clone());
                    if self.bad_lines.len() < KEPT_BAD_LINES {
                        self.bad_lines.push(bad);
                    }
                }
                Record::SweepEnd { .. } => {
                    if self.sweep_marks.last() != Some(&self.readings.len()) {
                        self.sweep_marks.push(self.readings.len());
                    }
                }
                Record::Pose { pose, .. } => self.poses.push((self.readings.len(), pose)),
                Record::Meta(m) => {
                    if m.kind == crate::decode::MetaKind::Comment && crate::pose::is_stop_mark(&m.text) {
                        self.stops.push(self.readings.len());
                    }
                    if self.metas.len() < KEPT_METAS {
                        self.metas.push(m);
                    }
                }
            }
        }
    }

    /// What particle `p` of this log was read as: its range (cm) and bearing (degrees) as the
    /// rig reported them (in its own frame), and its source line. For a Cartesian point, the
    /// range and bearing of the point.
    pub fn source_of(&self, p: &crate::reading::Particle) -> ParticleSource {
        let i = p.reading as usize;
        if self.format == Some(Format::Cartesian) || !(self.readings.first()..self.readings.len()).contains(&i) {
            let pos = if i < self.points.len() { self.points.get(i) } else { p.pos() };
            let line = if i < self.points.len() { self.points.line(i) } else { 0 };
            return ParticleSource { range_cm: pos.range(), bearing_deg: pos.bearing_deg(), line };
        }
        ParticleSource {
            range_cm: self.readings.range_cm(i).unwrap_or(f64::NAN),
            bearing_deg: self.readings.angle_deg(i),
            line: self.readings.line(i),
        }
    }

    /// Forgets the readings and points, keeping everything else (counts, bad lines, marks,
    /// metadata): for a caller that has made its analysis (whose groups hold their own
    /// particles) and will not look at a reading again. What a particle was read as is then
    /// its position's range and bearing, on no known line.
    pub fn forget_data(&mut self) {
        self.readings = Readings::default();
        self.points = Points::default();
    }

    /// Forgets the readings before `reading`, the first reading of sweep `sweep` (0-based, over
    /// the whole stream), with the sweep marks only they needed: a live source's window
    /// ([`crate::analysis::Analysis::keep_last`]). The counts, bad lines (bounded), metadata
    /// (bounded), poses and tags (the rig's, rare) stay, and every reading kept keeps its index.
    pub fn forget_before(&mut self, reading: usize, sweep: usize) {
        self.readings.forget_before(reading);
        self.first_sweep = sweep;
        let marks = self.sweep_marks.partition_point(|&m| m <= reading);
        crate::store::forget_front(&mut self.sweep_marks, marks);
        let stops = self.stops.partition_point(|&m| m <= reading);
        crate::store::forget_front(&mut self.stops, stops);
    }

    /// The sweep (0-based, over the whole stream) of the first reading kept.
    pub fn first_sweep(&self) -> usize {
        self.first_sweep
    }

    /// The sweeps of the readings `from..` (`from` a sweep's first reading, or the first kept):
    /// each one's readings, by index, split at the rig's marks and at direction changes.
    pub fn sweeps_from(&self, from: usize) -> Vec<std::ops::Range<usize>> {
        let store = &self.readings;
        let from = from.clamp(store.first(), store.len());
        crate::sweep::split_sweeps_marked_of(from..store.len(), &|i| store.angle_deg(i), &self.sweep_marks)
    }

    /// The heap the readings and points hold, bytes.
    pub fn heap_bytes(&self) -> usize {
        self.readings.heap_bytes() + self.points.heap_bytes()
    }

    /// True when the source held no reading and no point.
    pub fn is_empty(&self) -> bool {
        self.readings.is_empty() && self.points.is_empty()
    }

    /// Number of particles (readings with an echo, or points).
    pub fn particle_count(&self) -> usize {
        self.points.len() + self.readings.echoes()
    }

    /// True when the log holds more than `n` particles: it stops counting there (a 100 MB log's
    /// 16 million readings took a long frame to count in full).
    pub fn has_more_particles_than(&self, n: usize) -> bool {
        let enough = n.saturating_add(1);
        let points = self.points.len().min(enough);
        let readings = self.readings.first()..self.readings.len();
        points + readings.filter(|&i| self.readings.has_echo(i)).take(enough - points).count() > n
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_first_bad_lines_and_counts_all() {
        let mut text = String::from("0,10\n");
        for _ in 0..(KEPT_BAD_LINES + 5) {
            text.push_str("oops\n");
        }
        text.push_str("1,0\n");
        let log = Log::from_bytes(text.as_bytes());
        assert_eq!(log.readings.len(), 2);
        assert_eq!(log.bad_lines.len(), KEPT_BAD_LINES);
        assert_eq!(log.stats.bad as usize, KEPT_BAD_LINES + 5);
        assert_eq!(log.bad_lines[0].line, 2);
        assert_eq!(log.recent_bad.len(), RECENT_BAD_LINES);
        assert_eq!(log.recent_bad.back().map(|b| b.line), Some(KEPT_BAD_LINES as u64 + 6));
        assert_eq!(log.particle_count(), 1);
        assert!(log.has_more_particles_than(0) && !log.has_more_particles_than(1));
        assert!(!log.is_empty());
    }

    #[test]
    fn a_recording_replays_to_the_same_readings() {
        let live = DecoderConfig { live: true, ..Default::default() };
        let chunks: [&[u8]; 4] = [b"2.5\n90,50", b".5\n91,-\n92,5", b"1\n#sweep,1\n93,5", b"2\n"];
        let mut decoder = Decoder::new(live);
        let mut direct = Log::default();
        let mut rec = Recording::new(live);
        for (i, c) in chunks.iter().enumerate() {
            direct.push(&mut decoder, c, Some(i as f64 * 10.0));
            rec.push(i as f64 * 10.0, c);
        }
        direct.finish(&mut decoder);
        let replayed = Log::from_source(rec.to_text().as_bytes(), DecoderConfig::default()).expect("valid");
        assert_eq!(replayed.readings, direct.readings);
        assert_eq!(replayed.sweep_marks, vec![3]);
        assert_eq!(replayed.stats.partial_start, 1);
        assert_eq!(replayed.readings.get(0).t_ms(), Some(10.0));
    }

    #[test]
    fn tags_are_kept_beside_small_readings() {
        assert_eq!(std::mem::size_of::<crate::reading::Reading>(), 32);
        let log = Log::from_bytes(b"90,12,left\n91,-\n92,oops,x\n93,14,right\n");
        assert_eq!(log.readings.len(), 3);
        assert_eq!(log.tags, [(0..1, "left".to_string()), (2..3, "right".to_string())]);
        assert_eq!(log.stats.bad, 1);
    }

    #[test]
    fn empty_source() {
        let log = Log::from_bytes(b"# nothing here\n");
        assert!(log.is_empty());
        assert_eq!(log.format, None);
    }
}
