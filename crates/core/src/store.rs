//! The compact, lossless store of a log's readings and points: 4 or 8 bytes an item.
//!
//! A long session holds millions of readings, and the page and the CLI keep them all (the timeline,
//! re-analysis, exports). A decoded [`Reading`] is 32 bytes (two `f64`s, a line number and a
//! time); stored here it is two `u16`s, or two `i32`s. The trick that keeps it *exact*: what rigs
//! and files print are decimals with a few digits, and a decimal `d / 10ᵏ` read by a correctly
//! rounded float parser is the double nearest to it, which is exactly what `d as f64 / 10ᵏ` (one
//! correctly rounded division) gives back. So a value is kept as the integer `d` when that round
//! trip gives its very bits. While every reading is small (a bearing to a tenth of a degree
//! within ±3276.7°, a range to a hundredth of a centimetre up to 655 cm: every rig we know), a
//! reading takes 4 bytes; the first that is not moves the store to 8 bytes a reading (values to
//! four decimals, within ±214 km); and every value that would not fit even so (more decimals, a
//! huge number, −0) is kept whole in a short side list. Nothing is rounded: a stored reading
//! reads back bit for bit as it was decoded, which is why the page and the CLI still agree bit for
//! bit with every test written before this store. Points (any sign) start at 8 bytes.
//!
//! Line numbers are not stored per item: readings follow their lines one for one almost always, so
//! only where that breaks (a comment, a bad line, a second number on one line) is a run start
//! kept. Arrival times exist only for a live stream (and its recording) and are kept apart, so a
//! file's readings pay nothing for them.

use crate::geometry::Point;
use crate::reading::Reading;

/// Stored values are integers in units of `1 / SCALE`.
const SCALE: f64 = 10_000.0;
/// The stored value of an absent range (no echo).
const NONE: i32 = i32::MIN;
/// The stored value of a number kept whole in the side list.
const WIDE: i32 = i32::MIN + 1;

/// `v` as a stored integer, if it reads back with the very same bits.
fn narrow(v: f64) -> Option<i32> {
    // Within the i32s that are not markers.
    narrow_to(v, SCALE, i64::from(WIDE) + 1, i64::from(i32::MAX)).map(|i| i as i32)
}

/// The number a stored integer stands for.
fn wide_of(i: i32) -> f64 {
    f64::from(i) / SCALE
}

/// Forgets the first `k` items of `v` (at most all), keeping its room: a live window forgets a
/// sweep's worth at a time and fills the room again. (For plain values: smaller code than
/// `Vec::drain`, which the page pays for by the byte; never inlined, for the same reason.)
#[inline(never)]
pub(crate) fn forget_front<T: Copy>(v: &mut Vec<T>, k: usize) {
    let n = v.len().saturating_sub(k);
    for j in 0..n {
        v[j] = v[j + k];
    }
    v.truncate(n);
}

/// Line numbers of a sequence of items, kept as runs of consecutive lines.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
struct LineRuns {
    /// `(first item, its line)`: item `i` of a run is on line `line + (i - first)`.
    starts: Vec<(u32, u64)>,
}

impl LineRuns {
    /// Notes that item `i` (the next one) is on `line`.
    fn push(&mut self, i: u32, line: u64) {
        let predicted = self.starts.last().map(|&(first, l)| l.wrapping_add(u64::from(i - first)));
        if predicted != Some(line) {
            self.starts.push((i, line));
        }
    }

    /// The line of item `i` (which was pushed).
    fn get(&self, i: u32) -> u64 {
        let run = self.starts.partition_point(|&(first, _)| first <= i);
        match run.checked_sub(1).map(|r| self.starts[r]) {
            Some((first, line)) => line.wrapping_add(u64::from(i - first)),
            None => 0,
        }
    }

    /// Forgets items `len..`.
    fn truncate(&mut self, len: u32) {
        let keep = self.starts.partition_point(|&(first, _)| first < len);
        self.starts.truncate(keep);
    }

    /// Forgets items `..k`: item `k` becomes item 0.
    fn forget_front(&mut self, k: u32) {
        if self.starts.is_empty() || k == 0 {
            return;
        }
        let line = self.get(k);
        // The run holding item `k` starts there now; the later ones move down.
        let at = self.starts.partition_point(|&(first, _)| first <= k) - 1;
        self.starts[at] = (k, line);
        forget_front(&mut self.starts, at);
        for run in &mut self.starts {
            run.0 -= k;
        }
    }

    fn heap_bytes(&self) -> usize {
        self.starts.capacity() * std::mem::size_of::<(u32, u64)>()
    }
}

/// A small pair's first number is kept in units of `1 / SMALL_A` (an `i16`: ±3276.7, a bearing
/// to a tenth of a degree), its second in units of `1 / SMALL_B` (a `u16`: 0 to 655.34, an
/// HC-SR04's ranges to a hundredth of a centimetre, which reaches 400).
const SMALL_A: f64 = 10.0;
const SMALL_B: f64 = 100.0;
/// A small pair's absent second number.
const SMALL_NONE: u16 = u16::MAX;

/// `v` in units of `1 / scale`, within `lo..=hi`, if it reads back with the very same bits.
fn narrow_to(v: f64, scale: f64, lo: i64, hi: i64) -> Option<i64> {
    // A whole number (most rigs print whole degrees and centimetres) is exact in any unit
    // that divides it: no division to check it by (two a reading were a large file's
    // worker's largest cost after decoding). Compared by bits, so -0 takes the long way.
    let whole = v as i64;
    if (whole as f64).to_bits() == v.to_bits() {
        return whole.checked_mul(scale as i64).filter(|i| (lo..=hi).contains(i));
    }
    let k = v * scale;
    // To the nearest integer by hand (`round` is a library call on the baseline x86-64, a
    // tenth of decoding): a wrong neighbour in a tie cannot pass the round trip below. The
    // conversion saturates (NaN gives 0), so only the range check is needed.
    let i = if k >= 0.0 { (k + 0.5) as i64 } else { (k - 0.5) as i64 };
    ((lo..=hi).contains(&i) && (i as f64 / scale).to_bits() == v.to_bits()).then_some(i)
}

/// `(a, b)` as a small pair, if both fit exactly.
pub(crate) fn small_of(a: f64, b: Option<f64>) -> Option<[u16; 2]> {
    let a = narrow_to(a, SMALL_A, i64::from(i16::MIN), i64::from(i16::MAX))? as i16;
    let b = match b {
        None => SMALL_NONE,
        Some(b) => narrow_to(b, SMALL_B, 0, i64::from(SMALL_NONE) - 1)? as u16,
    };
    Some([a as u16, b])
}

/// The numbers a small pair stands for (`b` NaN when absent).
pub(crate) fn small_values([a, b]: [u16; 2]) -> (f64, f64) {
    let b = if b == SMALL_NONE { f64::NAN } else { f64::from(b) / SMALL_B };
    (f64::from(a as i16) / SMALL_A, b)
}

/// Pairs of numbers, kept as small as they allow, always exactly: 4 bytes a pair while every
/// pair is small (a rig's bearings to a tenth of a degree and ranges to a hundredth of a cm:
/// nearly every rig), else 8 (decimals to four places), and whole for the rare rest.
#[derive(Clone, Debug, PartialEq)]
struct Pairs {
    /// Every pair so far, while all are small (`small_ok`).
    small: Vec<[u16; 2]>,
    /// Every pair, once one was not small (or from the start, for points).
    cells: Vec<[i32; 2]>,
    /// The pairs kept whole: `(index, first, second)`, by index.
    wide: Vec<(u32, f64, f64)>,
    /// True while the pairs are kept in `small`.
    small_ok: bool,
}

impl Pairs {
    /// Pairs that start small (readings) or not (points, whose numbers are any sign).
    fn new(small_ok: bool) -> Self {
        Pairs { small: Vec::new(), cells: Vec::new(), wide: Vec::new(), small_ok }
    }

    fn len(&self) -> usize {
        if self.small_ok {
            self.small.len()
        } else {
            self.cells.len()
        }
    }

    /// Adds `(a, b)`; a `b` of `None` is stored as absent.
    fn push(&mut self, a: f64, b: Option<f64>) {
        if self.small_ok {
            if let Some(pair) = small_of(a, b) {
                self.small.push(pair);
                return;
            }
            self.widen();
        }
        let i = self.cells.len() as u32;
        let nb = match b {
            None => Some(NONE),
            Some(b) => narrow(b),
        };
        match (narrow(a), nb) {
            (Some(na), Some(nb)) => self.cells.push([na, nb]),
            _ => {
                self.cells.push([WIDE, WIDE]);
                self.wide.push((i, a, b.unwrap_or(f64::NAN)));
            }
        }
    }

    /// Moves the small pairs to `cells` (exactly: a tenth is 1000 units there, a hundredth
    /// 100, and both read back as the same nearest double).
    fn widen(&mut self) {
        self.cells = Vec::with_capacity(self.small.len() * 2);
        self.cells.extend(
            self.small
                .iter()
                .map(|&[a, b]| [i32::from(a as i16) * 1000, if b == SMALL_NONE { NONE } else { i32::from(b) * 100 }]),
        );
        self.small = Vec::new();
        self.small_ok = false;
    }

    /// Pair `i` (`b` NaN when absent).
    fn get(&self, i: usize) -> (f64, f64) {
        if self.small_ok {
            return small_values(self.small[i]);
        }
        let [a, b] = self.cells[i];
        if a == WIDE {
            return self.wide_at(i);
        }
        (wide_of(a), if b == NONE { f64::NAN } else { wide_of(b) })
    }

    /// True when pair `i` has a second number (fast: no division).
    fn has_second(&self, i: usize) -> bool {
        if self.small_ok {
            return self.small[i][1] != SMALL_NONE;
        }
        let [a, b] = self.cells[i];
        if a == WIDE {
            !self.wide_at(i).1.is_nan()
        } else {
            b != NONE
        }
    }

    fn wide_at(&self, i: usize) -> (f64, f64) {
        let k = self.wide.partition_point(|&(j, ..)| (j as usize) < i);
        self.wide.get(k).map_or((f64::NAN, f64::NAN), |&(_, a, b)| (a, b))
    }

    fn try_reserve(&mut self, additional: usize) -> Result<(), std::collections::TryReserveError> {
        if self.small_ok {
            self.small.try_reserve(additional)
        } else {
            self.cells.try_reserve(additional)
        }
    }

    fn truncate(&mut self, len: usize) {
        self.small.truncate(len);
        self.cells.truncate(len);
        let keep = self.wide.partition_point(|&(j, ..)| (j as usize) < len);
        self.wide.truncate(keep);
    }

    /// Forgets pairs `..k` (at most all): pair `k` becomes pair 0.
    fn forget_front(&mut self, k: usize) {
        let k = k.min(self.len());
        forget_front(&mut self.small, k);
        forget_front(&mut self.cells, k);
        let gone = self.wide.partition_point(|&(j, ..)| (j as usize) < k);
        forget_front(&mut self.wide, gone);
        for w in &mut self.wide {
            w.0 -= k as u32;
        }
    }

    fn heap_bytes(&self) -> usize {
        self.small.capacity() * 4
            + self.cells.capacity() * 8
            + self.wide.capacity() * std::mem::size_of::<(u32, f64, f64)>()
    }
}

/// A log's polar readings, in arrival order: 4 bytes each from nearly every rig, 8 from the rest
/// (plus 8 for a live stream's times).
///
/// A live source keeps only its recent readings ([`Self::forget_before`]): the older ones are
/// forgotten, but every reading keeps its index (its place in the whole stream), so what names a
/// reading (a particle, a sweep mark, a pose) means the same before and after.
#[derive(Clone, Debug)]
pub struct Readings {
    pairs: Pairs,
    lines: LineRuns,
    /// Arrival times (ms), one per reading, NaN where unknown; empty until a reading has one.
    times: Vec<f64>,
    /// Readings forgotten at the front: the index of the first one kept.
    base: usize,
}

impl Default for Readings {
    fn default() -> Self {
        Readings { pairs: Pairs::new(true), lines: LineRuns::default(), times: Vec::new(), base: 0 }
    }
}

impl Readings {
    /// How many readings, forgotten ones included: the index the next one gets.
    pub fn len(&self) -> usize {
        self.base + self.pairs.len()
    }

    /// True when there is none (and none was forgotten).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The index of the first reading kept (0 unless [`Self::forget_before`] forgot some).
    pub fn first(&self) -> usize {
        self.base
    }

    /// Forgets the readings before index `i` (a live source's window): their indices stay
    /// taken, so every later reading keeps its index. Reading them is then out of bounds.
    pub fn forget_before(&mut self, i: usize) {
        let k = i.saturating_sub(self.base).min(self.pairs.len());
        self.pairs.forget_front(k);
        self.lines.forget_front(k as u32);
        forget_front(&mut self.times, k);
        self.base += k;
    }

    /// Adds a reading at the end.
    pub fn push(&mut self, r: Reading) {
        // Indices into the kept columns start at the first reading kept.
        let i = self.pairs.len() as u32;
        self.pairs.push(r.angle_deg, r.range_cm());
        self.lines.push(i, r.line);
        match r.t_ms() {
            Some(t) => {
                if self.times.len() < i as usize {
                    self.times.resize(i as usize, f64::NAN);
                }
                self.times.push(t);
            }
            None if !self.times.is_empty() => self.times.push(f64::NAN),
            None => {}
        }
    }

    /// Reading `i`, as it was decoded. Panics past the end or before [`Self::first`], like a
    /// slice.
    pub fn get(&self, i: usize) -> Reading {
        let k = i - self.base;
        let (angle, range) = self.pairs.get(k);
        let range = Some(range).filter(|r| !r.is_nan());
        Reading::new(angle, range, self.lines.get(k as u32)).at(self.times.get(k).copied().filter(|t| !t.is_nan()))
    }

    /// The bearing of reading `i`, degrees.
    pub fn angle_deg(&self, i: usize) -> f64 {
        self.pairs.get(i - self.base).0
    }

    /// The range of reading `i`, cm, if it heard an echo.
    pub fn range_cm(&self, i: usize) -> Option<f64> {
        Some(self.pairs.get(i - self.base).1).filter(|r| !r.is_nan())
    }

    /// True when reading `i` heard an echo (no division: for counting).
    pub fn has_echo(&self, i: usize) -> bool {
        self.pairs.has_second(i - self.base)
    }

    /// The source line of reading `i`.
    pub fn line(&self, i: usize) -> u64 {
        self.lines.get((i - self.base) as u32)
    }

    /// The last reading, if any.
    pub fn last(&self) -> Option<Reading> {
        self.len().checked_sub(1).map(|i| self.get(i))
    }

    /// Every reading kept, in order.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = Reading> + ExactSizeIterator + '_ {
        (self.base..self.len()).map(|i| self.get(i))
    }

    /// The readings `range`, in order.
    pub fn range(&self, range: std::ops::Range<usize>) -> impl DoubleEndedIterator<Item = Reading> + '_ {
        range.map(|i| self.get(i))
    }

    /// Readings kept with an echo (counted without decoding them).
    pub fn echoes(&self) -> usize {
        (0..self.pairs.len()).filter(|&k| self.pairs.has_second(k)).count()
    }

    /// Appends readings given as small pairs (4 bytes each, little-endian `u16`s, as a batch
    /// carries them) on consecutive lines from `first_line`, without time: straight into the
    /// store while it is small (no value is read or checked: every small pair is a reading).
    pub(crate) fn extend_small(&mut self, first_line: u64, pairs: &[u8]) {
        let first = self.pairs.len();
        let pair = |c: &[u8]| [u16::from_le_bytes([c[0], c[1]]), u16::from_le_bytes([c[2], c[3]])];
        if self.pairs.small_ok {
            self.pairs.small.extend(pairs.chunks_exact(4).map(pair));
        } else {
            for c in pairs.chunks_exact(4) {
                let (a, b) = small_values(pair(c));
                self.pairs.push(a, Some(b).filter(|b| !b.is_nan()));
            }
        }
        if self.pairs.len() > first {
            self.lines.push(first as u32, first_line);
        }
        if !self.times.is_empty() {
            self.times.resize(self.pairs.len(), f64::NAN);
        }
    }

    /// Makes room for `additional` more readings at once, if that much memory is to be had.
    pub fn try_reserve(&mut self, additional: usize) -> Result<(), std::collections::TryReserveError> {
        self.pairs.try_reserve(additional)
    }

    /// Forgets readings `len..`.
    pub fn truncate(&mut self, len: usize) {
        let len = len.saturating_sub(self.base);
        self.pairs.truncate(len);
        self.lines.truncate(len as u32);
        self.times.truncate(len);
    }

    /// The heap this store holds, bytes (its capacity, not just its length).
    pub fn heap_bytes(&self) -> usize {
        self.pairs.heap_bytes() + self.lines.heap_bytes() + self.times.capacity() * 8
    }
}

impl PartialEq for Readings {
    fn eq(&self, o: &Self) -> bool {
        (self.base, self.len()) == (o.base, o.len()) && self.iter().eq(o.iter())
    }
}

impl PartialEq<[Reading]> for Readings {
    fn eq(&self, o: &[Reading]) -> bool {
        self.len() == o.len() && self.iter().eq(o.iter().copied())
    }
}

impl<const N: usize> PartialEq<[Reading; N]> for Readings {
    fn eq(&self, o: &[Reading; N]) -> bool {
        *self == o[..]
    }
}

impl PartialEq<Vec<Reading>> for Readings {
    fn eq(&self, o: &Vec<Reading>) -> bool {
        *self == o[..]
    }
}

impl FromIterator<Reading> for Readings {
    fn from_iter<I: IntoIterator<Item = Reading>>(iter: I) -> Self {
        let mut s = Readings::default();
        for r in iter {
            s.push(r);
        }
        s
    }
}

impl serde::Serialize for Readings {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(self.iter())
    }
}

/// A log's Cartesian points (cm) with their source lines, 8 bytes each.
#[derive(Clone, Debug, PartialEq)]
pub struct Points {
    pairs: Pairs,
    lines: LineRuns,
}

impl Default for Points {
    fn default() -> Self {
        Points { pairs: Pairs::new(false), lines: LineRuns::default() }
    }
}

impl Points {
    /// How many points.
    pub fn len(&self) -> usize {
        self.pairs.len()
    }

    /// True when there is none.
    pub fn is_empty(&self) -> bool {
        self.pairs.len() == 0
    }

    /// Adds a point read on `line`.
    pub fn push(&mut self, pos: Point, line: u64) {
        let i = self.pairs.len() as u32;
        self.pairs.push(pos.x, Some(pos.y));
        self.lines.push(i, line);
    }

    /// Point `i`. Panics past the end, like a slice.
    pub fn get(&self, i: usize) -> Point {
        let (x, y) = self.pairs.get(i);
        Point::new(x, y)
    }

    /// The source line of point `i`.
    pub fn line(&self, i: usize) -> u64 {
        self.lines.get(i as u32)
    }

    /// Every point with its line, in order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = (Point, u64)> + '_ {
        (0..self.len()).map(|i| (self.get(i), self.line(i)))
    }

    /// The heap this store holds, bytes.
    pub fn heap_bytes(&self) -> usize {
        self.pairs.heap_bytes() + self.lines.heap_bytes()
    }
}

impl FromIterator<(Point, u64)> for Points {
    fn from_iter<I: IntoIterator<Item = (Point, u64)>>(iter: I) -> Self {
        let mut s = Points::default();
        for (p, line) in iter {
            s.push(p, line);
        }
        s
    }
}

impl PartialEq<Vec<(Point, u64)>> for Points {
    fn eq(&self, o: &Vec<(Point, u64)>) -> bool {
        self.len() == o.len() && self.iter().eq(o.iter().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_read_back_bit_for_bit() {
        for text in ["0", "1", "42.5", "123.45", "3490.0736", "-17.0001", "0.0001", "214748.3647", "179.9"] {
            let v: f64 = text.parse().expect("a number");
            assert_eq!(narrow(v).map(wide_of).map(f64::to_bits), Some(v.to_bits()), "{text}");
        }
        for v in [-0.0, 1e-9, 12.345678, 1e12, f64::NAN, f64::INFINITY, 214748.3648, 0.1 + 0.2] {
            assert_eq!(narrow(v), None, "{v}");
        }
    }

    #[test]
    fn whole_numbers_take_the_short_way_and_still_read_back_exactly() {
        for (a, b) in
            [(0.0, Some(0.0)), (180.0, Some(655.0)), (-3276.0, None), (3276.0, Some(12.0)), (90.5, Some(42.25))]
        {
            let small = small_of(a, b).expect("small");
            let (ra, rb) = small_values(small);
            assert_eq!((ra.to_bits(), rb.to_bits()), (a.to_bits(), b.unwrap_or(f64::NAN).to_bits()), "{a} {b:?}");
        }
        // Out of the small range, or a sign the store cannot keep: not small.
        for (a, b) in [(3277.0, Some(1.0)), (1.0, Some(656.0)), (-0.0, Some(1.0)), (1.0, Some(-0.0)), (1.0, Some(-1.0))]
        {
            assert_eq!(small_of(a, b), None, "{a} {b:?}");
        }
    }

    #[test]
    fn readings_keep_every_field() {
        let rs = [
            Reading::new(90.0, Some(42.5), 3),
            Reading::new(91.0, None, 4),
            Reading::new(92.0, Some(12.345678), 5).at(Some(1.5)),
            Reading::new(-0.0, Some(1e12), 9),
            Reading::new(93.25, Some(0.0), 9).at(Some(7.0)),
            Reading::new(94.0, Some(-0.0), 10),
        ];
        let store: Readings = rs.iter().copied().collect();
        assert!(store == rs);
        assert_eq!(store.get(5).range_cm().map(f64::to_bits), Some((-0.0f64).to_bits()));
        assert_eq!(store.get(0).t_ms(), None);
        assert_eq!(store.get(2).t_ms(), Some(1.5));
        assert_eq!((store.echoes(), store.has_echo(1), store.has_echo(3)), (5, false, true));
        assert_eq!(store.lines.starts, vec![(0, 3), (3, 9), (4, 9)]);
        let mut short = store.clone();
        short.truncate(3);
        assert!(short == rs[..3]);
        assert_eq!(short.pairs.wide.len(), 1);
    }

    #[test]
    fn a_rig_costs_four_bytes_a_reading() {
        let store: Readings =
            (0..100_000u32).map(|i| Reading::new(f64::from(i % 181), Some(50.25), u64::from(i) + 2)).collect();
        assert_eq!(store.lines.starts.len(), 1);
        assert!(store.pairs.small_ok);
        assert!(store.heap_bytes() <= 4 * 131_072 + 64, "{}", store.heap_bytes());
    }

    #[test]
    fn the_first_reading_that_is_not_small_widens_the_store_exactly() {
        // Decimals as a parser reads them (not `i * 0.1`, whose sums are not decimals).
        let number = |t: String| t.parse::<f64>().unwrap_or(0.0);
        let mut rs: Vec<Reading> = (0..50)
            .map(|i| Reading::new(number(format!("{}e-1", i - 20)), Some(number(format!("{}e-2", i * 37))), 1))
            .collect();
        rs.push(Reading::new(90.0, None, 1));
        rs.push(Reading::new(-3276.9, Some(12.5), 1));
        rs.push(Reading::new(45.0, Some(700.0), 1));
        let mut store = Readings::default();
        for (k, r) in rs.iter().enumerate() {
            store.push(*r);
            assert_eq!(store.pairs.small_ok, k < 51, "{k}");
            assert!(store == rs[..=k], "{k}");
        }
        let bits = |r: Reading| (r.angle_deg.to_bits(), r.range_cm().map(f64::to_bits));
        assert_eq!(store.iter().map(bits).collect::<Vec<_>>(), rs.iter().copied().map(bits).collect::<Vec<_>>());
    }

    /// A live window forgets the front: every reading kept reads back with its index, line,
    /// time and exact values (small, widened and whole ones), and the kept columns shrink.
    #[test]
    fn forgetting_the_front_keeps_every_later_reading_as_it_was() {
        let mut rs: Vec<Reading> = (0..300u32)
            .map(|i| {
                let range = if i % 7 == 0 { None } else { Some(f64::from(i % 400) + 0.25) };
                // A gap in the lines now and then (a comment, a bad line).
                Reading::new(f64::from(i % 181), range, u64::from(i + i / 50)).at(Some(f64::from(i) * 28.0))
            })
            .collect();
        rs[200] = Reading::new(1.0 / 3.0, Some(900.123_456), 250).at(Some(5.5));
        let mut store: Readings = rs.iter().copied().collect();
        for cut in [0, 1, 49, 50, 120, 199, 201, 300] {
            store.forget_before(cut);
            assert_eq!((store.first(), store.len()), (cut, 300));
            assert!(store.iter().eq(rs[cut..].iter().copied()), "cut at {cut}");
            assert_eq!(store.echoes(), rs[cut..].iter().filter(|r| r.range_cm().is_some()).count());
        }
        assert_eq!(store.times.len() + store.pairs.len(), 0);
        store.push(rs[5]);
        assert_eq!((store.first(), store.len(), store.get(300)), (300, 301, rs[5]));
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// Whatever the numbers (decimals of any length, as a parser reads them), a stored
            /// reading reads back with the same bits.
            #[test]
            fn every_reading_reads_back_bit_for_bit(
                v in proptest::collection::vec(
                    (-4000i64..4000, 0u32..5, proptest::option::of((0i64..900_000, 0u32..6))),
                    1..200,
                ),
            ) {
                let number = |d: i64, places: u32| format!("{d}e-{places}").parse::<f64>().unwrap_or(0.0);
                let rs: Vec<Reading> =
                    v.iter().map(|&(a, da, r)| Reading::new(number(a, da), r.map(|(r, dr)| number(r, dr)), 1)).collect();
                let store: Readings = rs.iter().copied().collect();
                for (k, r) in rs.iter().enumerate() {
                    let s = store.get(k);
                    prop_assert_eq!(s.angle_deg.to_bits(), r.angle_deg.to_bits());
                    prop_assert_eq!(s.range_cm().map(f64::to_bits), r.range_cm().map(f64::to_bits));
                }
            }
        }
    }

    #[test]
    fn points_keep_their_lines() {
        let pts: Points =
            [(Point::new(1.5, -2.25), 2), (Point::new(1e-9, 3.0), 3), (Point::new(0.0, 0.0), 7)].into_iter().collect();
        assert_eq!(pts.get(1).x, 1e-9);
        assert_eq!(pts.iter().map(|(_, l)| l).collect::<Vec<_>>(), vec![2, 3, 7]);
    }
}
