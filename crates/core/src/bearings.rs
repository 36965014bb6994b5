//! A compact, lossless list of bearings: a group's no-echo readings, drawn as ticks at the rim.
//!
//! A 100 MB log holds ten million readings without an echo, and a rig sweeps in constant steps,
//! so they come in runs (a window with nothing in front of the rig, sweep after sweep). Stored
//! one `f32` each they took 46 MB of the page; stored as runs — a first value, then a marker
//! word holding how many more follow and the step between them — they take a few bytes a sweep.
//!
//! Lossless by construction: a run is only extended by a value whose bits equal what the
//! decoder will compute for it (`first + step · k` in `f32`), so [`Bearings::iter`] gives back
//! exactly the values pushed, in order. Markers are NaN bit patterns; a NaN value (which no
//! decoder produces) is escaped, so any sequence round-trips.

/// Quiet-NaN bits marking a run word; the low 22 bits hold the run's length.
const MARK: u32 = 0x7fc0_0000;
/// The longest run a marker can count (a longer one is split).
const MAX_RUN: u32 = (1 << 22) - 1;
/// A run must hold this many values after its first to pay for its marker and step.
const MIN_RUN: usize = 3;

/// Bearings (degrees, `f32`) in the order they were read, stored as runs where they step evenly.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Bearings {
    /// Literal values' bits, and runs as `first, MARK | more, step`; a NaN literal as `MARK, bits`.
    words: Vec<u32>,
    len: usize,
}

/// The `k`-th value of a run from `first` by `step`: what the decoder yields, so the encoder
/// extends a run only with values this gives back bit for bit.
#[inline]
fn nth(first: f32, step: f32, k: u32) -> f32 {
    first + step * k as f32
}

impl Bearings {
    /// No bearings.
    pub fn new() -> Self {
        Bearings::default()
    }

    /// How many bearings are held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when none are held.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Bytes of storage in use (for memory accounting).
    pub fn bytes(&self) -> usize {
        self.words.len() * 4
    }

    /// Appends `values`, finding runs among them (runs are not joined across calls).
    pub fn extend_from_slice(&mut self, values: &[f32]) {
        let mut i = 0;
        while i < values.len() {
            let first = values[i];
            if first.is_nan() {
                self.words.extend([MARK, first.to_bits()]);
                i += 1;
                self.len += 1;
                continue;
            }
            let more = match values.get(i + 1) {
                Some(&next) if !next.is_nan() => {
                    let step = next - first;
                    let run = values[i + 1..]
                        .iter()
                        .take(MAX_RUN as usize)
                        .enumerate()
                        .take_while(|&(k, v)| nth(first, step, k as u32 + 1).to_bits() == v.to_bits())
                        .count();
                    (run >= MIN_RUN).then_some((run, step))
                }
                _ => None,
            };
            self.words.push(first.to_bits());
            if let Some((run, step)) = more {
                self.words.extend([MARK | run as u32, step.to_bits()]);
                i += 1 + run;
                self.len += 1 + run;
            } else {
                i += 1;
                self.len += 1;
            }
        }
    }

    /// The bearings, in order, exactly as pushed.
    pub fn iter(&self) -> impl Iterator<Item = f32> + '_ {
        Iter { words: &self.words, at: 0, run: None }
    }

    /// The stored words (for the worker's wire, `crate::ahead::wire`).
    pub(crate) fn words(&self) -> &[u32] {
        &self.words
    }

    /// Bearings from [`Self::words`]' words, counted as [`Self::iter`] reads them; `None` for
    /// words it would not read whole (an escape or a run marker without its second word).
    pub(crate) fn from_words(words: Vec<u32>) -> Option<Self> {
        let (mut at, mut len) = (0, 0usize);
        while let Some(&w) = words.get(at) {
            if w == MARK {
                words.get(at + 1)?;
                at += 2;
                len += 1;
                continue;
            }
            at += 1;
            len += 1;
            if let (Some(&m), Some(_)) = (words.get(at), words.get(at + 1)) {
                if m & MARK == MARK && m != MARK {
                    at += 2;
                    len += (m & MAX_RUN) as usize;
                }
            } else if words.get(at).is_some_and(|&m| m & MARK == MARK && m != MARK) {
                return None;
            }
        }
        Some(Bearings { words, len })
    }

    /// Releases spare capacity (a finished group keeps only what it holds).
    pub fn shrink_to_fit(&mut self) {
        self.words.shrink_to_fit();
    }
}

impl FromIterator<f32> for Bearings {
    fn from_iter<I: IntoIterator<Item = f32>>(values: I) -> Self {
        let mut b = Bearings::new();
        let mut chunk = Vec::with_capacity(1024);
        for v in values {
            chunk.push(v);
            if chunk.len() == chunk.capacity() {
                b.extend_from_slice(&chunk);
                chunk.clear();
            }
        }
        b.extend_from_slice(&chunk);
        b
    }
}

/// Walks the words, expanding runs.
struct Iter<'a> {
    words: &'a [u32],
    at: usize,
    /// The run being expanded: (first, step, next k, last k).
    run: Option<(f32, f32, u32, u32)>,
}

impl Iterator for Iter<'_> {
    type Item = f32;

    fn next(&mut self) -> Option<f32> {
        if let Some((first, step, k, last)) = self.run {
            self.run = (k < last).then_some((first, step, k + 1, last));
            return Some(nth(first, step, k));
        }
        let w = *self.words.get(self.at)?;
        if w == MARK {
            // An escaped NaN literal.
            let bits = *self.words.get(self.at + 1)?;
            self.at += 2;
            return Some(f32::from_bits(bits));
        }
        self.at += 1;
        let first = f32::from_bits(w);
        if let (Some(&m), Some(&step)) = (self.words.get(self.at), self.words.get(self.at + 1)) {
            if m & MARK == MARK && m != MARK {
                self.at += 2;
                self.run = Some((first, f32::from_bits(step), 1, m & MAX_RUN));
            }
        }
        Some(first)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip(values: &[f32]) -> Bearings {
        let b: Bearings = values.iter().copied().collect();
        let back: Vec<u32> = b.iter().map(f32::to_bits).collect();
        let want: Vec<u32> = values.iter().map(|v| v.to_bits()).collect();
        assert_eq!(back, want);
        assert_eq!(b.len(), values.len());
        b
    }

    #[test]
    fn a_sweeps_empty_window_is_one_run() {
        let values: Vec<f32> = (40..100).map(|a| a as f32 + 12.5).collect();
        let b = round_trip(&values);
        assert_eq!(b.bytes(), 12, "first, marker, step");
    }

    #[test]
    fn tenths_and_uneven_values_round_trip() {
        let tenths: Vec<f32> = (0..1800).map(|k| (f64::from(k) * 0.1 + 33.3) as f32).collect();
        round_trip(&tenths);
        round_trip(&[1.0, 2.0, 4.0, 8.0, 9.0, 10.0, 11.0, 12.0, 12.0, 12.0, 12.0, -0.0, 0.0]);
        round_trip(&[]);
        round_trip(&[f32::NAN, 1.0, 2.0, 3.0, 4.0, f32::from_bits(MARK | 5), 6.0, 7.0, 8.0, 9.0]);
    }

    #[test]
    fn scattered_values_cost_no_more_than_plain_f32s() {
        let values = [3.0, 17.5, 4.25, 99.0, 180.0];
        assert_eq!(round_trip(&values).bytes(), values.len() * 4);
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use proptest::prelude::*;

        proptest! {
            #[test]
            fn any_sequence_round_trips(values in proptest::collection::vec(
                prop_oneof![any::<f32>(), (0u16..3600).prop_map(|t| f32::from(t) / 10.0), Just(90.0f32)], 0..300)) {
                super::round_trip(&values);
            }
        }
    }
}
