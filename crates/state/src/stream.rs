//! A live stream's state: the decoder between chunks, when bytes arrived (for the reading rate
//! and the "no data" warning), and the sweep line's bearing. A [`crate::source::Source`] that
//! streams holds one; it is dropped when the port closes and made afresh on a reconnect.

use std::collections::VecDeque;

use sonarmap_core::decode::{Decoder, DecoderConfig};
use sonarmap_core::log::Log;
use sonarmap_core::recording::Recording;

/// How long the reading rate looks back, ms.
pub const RATE_WINDOW_MS: f64 = 3000.0;

/// A live rig's stream: the decoder's state and arrival times for rates.
#[derive(Clone, Debug)]
pub struct Stream {
    decoder: Decoder,
    /// Arrival times (ms) of the readings of the last few seconds.
    recent: VecDeque<f64>,
    /// When the last byte arrived (ms).
    last_byte_ms: Option<f64>,
    /// The bearing of the newest reading: where the live sweep line is drawn.
    sweep_angle: Option<f64>,
}

impl Stream {
    /// A stream decoding with `config`; `started_ms` when it began (a reconnect), if known.
    pub fn new(config: DecoderConfig, started_ms: Option<f64>) -> Self {
        Stream { decoder: Decoder::new(config), recent: VecDeque::new(), last_byte_ms: started_ms, sweep_angle: None }
    }

    /// Decodes `bytes` that arrived at `t_ms` into `log` and records them in `recording`;
    /// returns how many readings they completed.
    pub fn push(&mut self, log: &mut Log, recording: &mut Recording, bytes: &[u8], t_ms: f64) -> usize {
        recording.push(t_ms, bytes);
        self.last_byte_ms = Some(t_ms);
        let added = log.push(&mut self.decoder, bytes, Some(t_ms));
        for _ in 0..added {
            self.recent.push_back(t_ms);
        }
        while self.recent.front().is_some_and(|&t| t < t_ms - RATE_WINDOW_MS) {
            self.recent.pop_front();
        }
        if let Some(hello) = &log.hello {
            recording.set_meta("hello", hello);
        }
        if added > 0 {
            self.sweep_angle = log.readings.last().map(|r| r.angle_deg);
        }
        added
    }

    /// Ends the stream: the decoder is finished as replay finishes it, so `log` equals the
    /// recording's replay.
    pub fn finish(mut self, log: &mut Log) {
        log.finish(&mut self.decoder);
    }

    /// The dialect being decoded (`auto` while still detecting).
    pub fn dialect(&self) -> sonarmap_core::decode::Dialect {
        self.decoder.dialect()
    }

    /// Readings per second over the last [`RATE_WINDOW_MS`] before `now_ms`.
    pub fn readings_per_s(&self, now_ms: f64) -> f64 {
        let recent = self.recent.iter().filter(|&&t| t >= now_ms - RATE_WINDOW_MS).count();
        recent as f64 / (RATE_WINDOW_MS / 1000.0)
    }

    /// Milliseconds since the last byte arrived, at `now_ms`.
    pub fn quiet_for_ms(&self, now_ms: f64) -> f64 {
        now_ms - self.last_byte_ms.unwrap_or(0.0)
    }

    /// The live sweep line's bearing, once a reading arrived.
    pub fn sweep_angle(&self) -> Option<f64> {
        self.sweep_angle
    }
}

/// A hint when a rig's bytes look like a wrong baud rate: many bytes, no readings, mostly
/// unprintable or rejected. Names the likely rates, the other common one first.
pub fn baud_hint(recording: &Recording, log: &Log, baud: u32) -> Option<String> {
    let bytes = recording.byte_count();
    if bytes < 64 || log.stats.readings > 0 {
        return None;
    }
    let kept = recording.chunks.bytes();
    let sample = &kept[..kept.len().min(4096)];
    let printable = |b: u8| b == b'\n' || b == b'\r' || b == b'\t' || (0x20..0x7f).contains(&b);
    let odd = sample.iter().filter(|&&b| !printable(b)).count();
    if odd * 5 < sample.len() && log.stats.bad < 3 {
        return None;
    }
    let rates = if baud == 115_200 {
        "9600 (the common radar sketch) or 115200"
    } else {
        "115200 (sonarmap firmware) or 9600 (the common radar sketch)"
    };
    Some(format!(
        "The rig sends bytes, but they look garbled at {baud} baud: the rig probably uses another rate. Try {rates}."
    ))
}
