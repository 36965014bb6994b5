//! The floors the suite's figures are printed against: for each job, the least any program doing
//! it must do, measured in the same run on the same input, so a figure is read as a ratio that
//! holds from machine to machine (absolute times drift; the shared machines here are 2–2.5×
//! slower than a desk's).
//!
//! - decoding: split the text at newlines and commas and read both fields with the standard
//!   library's float parser, and nothing else (no dialects, no bad-line bookkeeping, no store);
//! - the sweep method: one pass comparing each particle with the one before;
//! - linkage: every point's grid cell key, and the keys sorted (what any grid method does
//!   before it joins a single pair);
//! - a live reading: decoding that one line.

use sonarmap_core::decode::{Decoder, DecoderConfig};
use sonarmap_core::reading::Particle;

/// Decodes `text`'s `angle,distance` lines the minimal way; returns how many numbers it read
/// and their sum (so nothing is optimised away).
pub fn split_and_parse(text: &str) -> (usize, f64) {
    let (mut n, mut sum) = (0usize, 0.0f64);
    for line in text.split('\n') {
        let Some((a, b)) = line.split_once(',') else { continue };
        for field in [a, b] {
            if let Ok(v) = field.trim().parse::<f64>() {
                n += 1;
                sum += v;
            }
        }
    }
    (n, sum)
}

/// One pass over `particles` comparing each with the one before at `threshold_cm`; returns the
/// number of breaks (the sweep method's clusters less one).
pub fn chain_pass(particles: &[Particle], threshold_cm: f64) -> usize {
    let t2 = threshold_cm * threshold_cm;
    particles.windows(2).filter(|w| w[0].pos().distance_squared(w[1].pos()) > t2).count()
}

/// Every particle's grid cell key (cells `threshold / √2` wide), sorted; returns the number of
/// distinct cells.
pub fn sort_by_cell(particles: &[Particle], threshold_cm: f64) -> usize {
    let per_side = std::f64::consts::SQRT_2 / threshold_cm;
    let mut keys: Vec<u64> = particles
        .iter()
        .map(|p| {
            let (cx, cy) = ((p.pos().x * per_side).floor() as i32, (p.pos().y * per_side).floor() as i32);
            u64::from(cx as u32) << 32 | u64::from(cy as u32)
        })
        .collect();
    keys.sort_unstable();
    keys.dedup();
    keys.len()
}

/// Decodes `line` alone with a decoder that has already seen the data start; returns the
/// records it made.
pub fn decode_line(decoder: &mut Decoder, line: &[u8]) -> usize {
    let mut out = Vec::new();
    decoder.push_at(line, Some(0.0), &mut out);
    out.len()
}

/// A decoder that has read `prefix` (the stream so far), ready for [`decode_line`].
pub fn warmed_decoder(prefix: &[u8]) -> Decoder {
    let mut decoder = Decoder::new(DecoderConfig { live: true, ..DecoderConfig::default() });
    let mut out = Vec::new();
    decoder.push_at(prefix, Some(0.0), &mut out);
    decoder
}

#[cfg(test)]
mod tests {
    use super::*;
    use sonarmap_core::geometry::Point;

    #[test]
    fn the_floors_do_their_work() {
        assert_eq!(split_and_parse("90,12.5\nbad\n91, 13\n"), (4, 90.0 + 12.5 + 91.0 + 13.0));
        let ps: Vec<Particle> =
            [0.0, 1.0, 30.0, 31.0].iter().enumerate().map(|(i, &x)| Particle::new(Point::new(x, 0.0), i, 0)).collect();
        assert_eq!(chain_pass(&ps, 5.0), 1);
        assert_eq!(sort_by_cell(&ps, 5.0), 2);
        let prefix: String = (0..40).map(|a| format!("{a},10\n")).collect();
        let mut d = warmed_decoder(prefix.as_bytes());
        assert_eq!(decode_line(&mut d, b"91,11\n"), 1);
    }
}
