//! The decoder's check: any bytes, any settings, any chunking.
//!
//! Input: byte 0 picks the dialect (every one, `auto` included) and `live`; byte 1 the units,
//! the angle convention, a no-echo value and the per-sweep layout; byte 2 how many cuts follow
//! (0–7, two bytes each); the rest is the stream.

use super::{ensure, Input, Violation};
use sonarmap_core::decode::{
    escape_bytes, unescape_bytes, AngleConvention, DecodeStats, Decoder, DecoderConfig, Dialect, MetaKind, NoEcho,
    RangeCalibration, Record, SweepLayout, Units,
};
use sonarmap_core::log::Log;

const T: &str = "decode";

/// Streams longer than this are not also fed one byte at a time (that is quadratic nowhere, but
/// slow enough to waste the fuzzer's time on long inputs).
const BYTEWISE_LIMIT: usize = 4096;

/// Decoder settings from two bytes; always valid.
pub(crate) fn config_from(input: &mut Input) -> DecoderConfig {
    let (a, b) = (input.byte(), input.byte());
    DecoderConfig {
        dialect: Dialect::ALL[usize::from(a & 0x7f) % Dialect::ALL.len()],
        live: a & 0x80 != 0,
        range: if b & 0x80 != 0 {
            RangeCalibration { scale: 1.015, offset_cm: 0.5 }
        } else {
            RangeCalibration::default()
        },
        units: Units::ALL[usize::from(b & 0x0f) % Units::ALL.len()],
        angle: if b & 0x10 != 0 {
            AngleConvention { offset_deg: 90.0, direction: -1.0 }
        } else {
            AngleConvention::default()
        },
        no_echo: NoEcho {
            sentinel: (b & 0x20 != 0).then_some(308.7),
            max_range_cm: if b & 0x40 != 0 { 1e6 } else { 400.0 },
        },
        sweep_layout: if b & 0x80 != 0 {
            SweepLayout { start_deg: 180.0, step_deg: -1.5 }
        } else {
            SweepLayout::default()
        },
    }
}

/// Cut positions (sorted, within `len`) from the cut words.
pub(crate) fn cut_points(words: &[u16], len: usize) -> Vec<usize> {
    let mut points: Vec<usize> = words.iter().map(|&w| usize::from(w) % (len + 1)).collect();
    points.sort_unstable();
    points
}

/// `bytes` cut at `points` (sorted).
pub(crate) fn split<'a>(bytes: &'a [u8], points: &[usize]) -> Vec<&'a [u8]> {
    let mut chunks = Vec::with_capacity(points.len() + 1);
    let mut start = 0;
    for &p in points {
        chunks.push(&bytes[start..p]);
        start = p;
    }
    chunks.push(&bytes[start..]);
    chunks
}

/// Decodes `chunks` with `config`, each chunk at time `k × 10 ms` when `timed`.
fn run(config: DecoderConfig, chunks: &[&[u8]], timed: bool) -> (Vec<Record>, Decoder) {
    let mut d = Decoder::new(config);
    let mut out = Vec::new();
    for (k, c) in chunks.iter().enumerate() {
        d.push_at(c, timed.then_some(k as f64 * 10.0), &mut out);
    }
    d.finish(&mut out);
    (out, d)
}

fn untimed(records: &[Record]) -> Vec<Record> {
    records
        .iter()
        .map(|r| match r {
            Record::Reading(x) => Record::Reading(x.at(None)),
            other => other.clone(),
        })
        .collect()
}

/// Decodes the input whole, cut, byte by byte and with times; see the module docs.
pub fn check_decode(data: &[u8]) -> Result<(), Violation> {
    let mut input = Input::new(data);
    let config = config_from(&mut input);
    ensure!(T, config.validate().is_ok(), "the fuzz settings are invalid: {config:?}");
    let cuts: Vec<u16> = (0..input.byte() % 8).map(|_| input.u16()).collect();
    let bytes = input.rest();

    let (whole, decoder) = run(config, &[bytes], false);
    let stats = decoder.stats();
    let chunks = split(bytes, &cut_points(&cuts, bytes.len()));
    let (cut, cut_decoder) = run(config, &chunks, false);
    ensure!(T, cut == whole, "cut at {:?} the records differ from the whole stream's", cut_points(&cuts, bytes.len()));
    ensure!(T, cut_decoder.stats() == stats, "cut: stats {:?} against {stats:?}", cut_decoder.stats());
    ensure!(T, cut_decoder.dialect() == decoder.dialect(), "cut: another dialect");
    ensure!(T, cut_decoder.format() == decoder.format(), "cut: another format");
    if bytes.len() <= BYTEWISE_LIMIT {
        let single: Vec<&[u8]> = bytes.chunks(1).collect();
        let (bytewise, _) = run(config, &single, false);
        ensure!(T, bytewise == whole, "fed one byte at a time the records differ");
    }
    let (timed, _) = run(config, &chunks, true);
    ensure!(T, untimed(&timed) == whole, "with arrival times the records differ (times aside)");

    // Detection chooses a dialect and replays: the same as decoding in it from the start.
    if config.dialect == Dialect::Auto {
        let chosen = match decoder.dialect() {
            Dialect::Sonarmap => Dialect::Lines, // read as lines; reported as ours after the hello
            d => d,
        };
        let (direct, _) = run(DecoderConfig { dialect: chosen, ..config }, &[bytes], false);
        ensure!(T, direct == whole, "auto chose {chosen} but decoding as {chosen} gives other records");
    }

    records_agree_with_stats(&whole, stats, config, decoder.dialect())?;

    // The log on top (also the recording path when the bytes happen to be one) must not panic.
    let _ = Log::from_source(bytes, config);
    Ok(())
}

/// Every record is counted once in the stats, values are in range, raw bytes survive escaping.
fn records_agree_with_stats(
    records: &[Record],
    s: DecodeStats,
    config: DecoderConfig,
    dialect: Dialect,
) -> Result<(), Violation> {
    let count = |f: &dyn Fn(&Record) -> bool| records.iter().filter(|r| f(r)).count() as u64;
    let readings = count(&|r| matches!(r, Record::Reading(_)));
    ensure!(T, readings == s.readings, "{readings} reading records, {} counted", s.readings);
    let no_echo = count(&|r| matches!(r, Record::Reading(x) if x.range_cm().is_none()));
    ensure!(T, no_echo == s.no_echo, "{no_echo} no-echo records, {} counted", s.no_echo);
    let bad = count(&|r| matches!(r, Record::Bad(_)));
    ensure!(T, bad == s.bad, "{bad} bad records, {} counted", s.bad);
    let points = count(&|r| matches!(r, Record::Point { .. }));
    ensure!(T, points == s.points, "{points} point records, {} counted", s.points);
    let marks = count(&|r| matches!(r, Record::SweepEnd { .. }));
    ensure!(T, marks == s.sweep_marks, "{marks} sweep ends, {} counted", s.sweep_marks);
    let starts = count(&|r| matches!(r, Record::Meta(m) if m.kind == MetaKind::PartialStart));
    ensure!(T, starts == s.partial_start, "{starts} partial starts, {} counted", s.partial_start);
    let ends = count(&|r| matches!(r, Record::Meta(m) if m.kind == MetaKind::PartialEnd));
    ensure!(T, ends == s.partial_end, "{ends} partial ends, {} counted", s.partial_end);
    ensure!(T, s.partial_start <= 1 && s.partial_end <= 1, "more than one partial record: {s:?}");

    // Every framed record is one of these kinds; a per-sweep row is many readings and a mark.
    let kinds = s.blank
        + s.comments
        + s.headers
        + s.readings
        + s.points
        + s.bad
        + s.sweep_marks
        + s.partial_start
        + s.partial_end;
    if dialect == Dialect::PerSweep {
        ensure!(T, kinds >= s.lines, "{} lines but only {kinds} counted: {s:?}", s.lines);
    } else {
        ensure!(T, kinds == s.lines, "{} lines but {kinds} counted: {s:?}", s.lines);
    }

    let mut last_line = 0;
    for r in records {
        let line = match r {
            Record::Reading(x) => {
                ensure!(T, (-360.0..=360.0).contains(&x.angle_deg), "reading at angle {}", x.angle_deg);
                if let Some(cm) = x.range_cm() {
                    // The maximum applies to the range the rig printed, before the range
                    // calibration (a monotone map, so the calibrated maximum bounds the rest).
                    let max = config.range.apply(config.no_echo.max_range_cm).unwrap_or(0.0);
                    ensure!(T, cm.is_finite() && cm >= 0.0 && cm <= max, "reading with range {cm} cm");
                }
                x.line
            }
            Record::Point { pos, line } => {
                ensure!(T, !pos.x.is_nan() && !pos.y.is_nan(), "a NaN point on line {line}");
                *line
            }
            Record::Bad(b) => {
                ensure!(
                    T,
                    unescape_bytes(&escape_bytes(&b.raw)).as_deref() == Some(&b.raw[..]),
                    "escaping loses bytes"
                );
                b.line
            }
            Record::SweepEnd { line, .. } | Record::Pose { line, .. } => *line,
            Record::Meta(m) => m.line,
            Record::Tag { readings, .. } => {
                ensure!(T, *readings > 0, "a tag of no readings");
                last_line
            }
        };
        ensure!(T, line >= last_line && line >= 1 && line <= s.lines, "line {line} after {last_line} of {}", s.lines);
        last_line = line;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_dialect_decodes_a_small_stream_cleanly() {
        for k in 0..Dialect::ALL.len() as u8 {
            for flags in [0u8, 0xff] {
                let mut data = vec![k, flags, 2, 3, 0, 9, 0];
                data.extend_from_slice(b"#sonarmap-rig,1.0\n10,20\n11,-\n#sweep,1\n12*30#13,40.(14, 50)\n");
                assert_eq!(check_decode(&data), Ok(()), "dialect {}", Dialect::ALL[usize::from(k)]);
            }
        }
        assert_eq!(check_decode(&[]), Ok(()));
    }
}
