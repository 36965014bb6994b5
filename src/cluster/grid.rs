//! The uniform grid behind the order-free clustering methods.
//!
//! Cells are `threshold / √2` wide, so any two points of one cell lie within the threshold of
//! each other (the cell's diagonal is the threshold) and points within the threshold are at most
//! two cells apart (a 5 × 5 block). Bounding boxes of the occupied cells prune far pairs; the box
//! tests use the same rounded arithmetic as the pair test and are monotone in it, so they never
//! disagree with a brute-force comparison. A cell whose points are not provably all within the
//! threshold (only through rounding at absurd coordinates, where cell indices saturate) is marked
//! not compact, and its pairs are tested one by one.

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use crate::geometry::Point;

/// A fast hasher for cell keys (pairs of integers, not attacker-chosen): one multiply-rotate per
/// word, where the standard SipHash spent a tenth of linkage's time on its 12 lookups per cell.
#[derive(Default)]
pub(crate) struct CellHasher(u64);

impl Hasher for CellHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut word = [0u8; 8];
            word[..chunk.len()].copy_from_slice(chunk);
            self.write_u64(u64::from_le_bytes(word));
        }
    }

    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }

    fn write_i64(&mut self, v: i64) {
        self.write_u64(v as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

type CellMap = HashMap<(i64, i64), usize, BuildHasherDefault<CellHasher>>;

/// One occupied grid cell: a run of the cell-sorted point order, and its points' bounding box.
pub(crate) struct Cell {
    pub key: (i64, i64),
    pub start: usize,
    pub end: usize,
    pub min: Point,
    pub max: Point,
    /// Every pair of the cell's points is within the threshold (the usual case).
    pub compact: bool,
}

/// Points bucketed by cell.
pub(crate) struct Grid {
    /// Point indices sorted by cell.
    pub order: Vec<u32>,
    /// The occupied cells, in key order.
    pub cells: Vec<Cell>,
    index: CellMap,
    /// The threshold squared.
    pub t2: f64,
}

/// Sorts `(cell, index)` pairs, given in index order, by cell then index. Dense data (the
/// usual case: a room's worth of cells) is counting-sorted in linear time; cells spread too
/// thinly for that fall back to a comparison sort. Both give the same order.
fn sort_by_cell(keyed: &mut Vec<((i64, i64), u32)>) {
    let n = keyed.len();
    let Some(&((x0, y0), _)) = keyed.first() else { return };
    let (mut min, mut max) = ((x0, y0), (x0, y0));
    for &((x, y), _) in keyed.iter() {
        min = (min.0.min(x), min.1.min(y));
        max = (max.0.max(x), max.1.max(y));
    }
    let span =
        |lo: i64, hi: i64| hi.checked_sub(lo).and_then(|d| d.checked_add(1)).and_then(|d| usize::try_from(d).ok());
    let buckets = span(min.0, max.0).zip(span(min.1, max.1)).and_then(|(w, h)| w.checked_mul(h).map(|c| (c, h)));
    match buckets {
        Some((count, height)) if count <= (4 * n).max(1 << 16) => {
            let id = |(x, y): (i64, i64)| (x - min.0) as usize * height + (y - min.1) as usize;
            let mut starts = vec![0usize; count + 1];
            for &(key, _) in keyed.iter() {
                starts[id(key) + 1] += 1;
            }
            for c in 0..count {
                starts[c + 1] += starts[c];
            }
            let mut sorted = vec![((0i64, 0i64), 0u32); n];
            for &(key, i) in keyed.iter() {
                let slot = &mut starts[id(key)];
                sorted[*slot] = (key, i);
                *slot += 1;
            }
            *keyed = sorted;
        }
        _ => keyed.sort_unstable(),
    }
}

/// Smallest squared distance any point of box `a` can have to any point of box `b`, computed
/// with the same rounding as [`Point::distance_squared`] so it is a true lower bound of it.
pub(crate) fn box_gap_squared(a_min: Point, a_max: Point, b_min: Point, b_max: Point) -> f64 {
    let gx = (b_min.x - a_max.x).max(a_min.x - b_max.x).max(0.0);
    let gy = (b_min.y - a_max.y).max(a_min.y - b_max.y).max(0.0);
    gx * gx + gy * gy
}

/// Offsets of the cells that may hold a point within the threshold, one cell away first, then
/// two; only the forward half, so each pair of cells is visited once.
pub(crate) const NEAR: [(i64, i64); 4] = [(1, -1), (1, 0), (1, 1), (0, 1)];
pub(crate) const FAR: [(i64, i64); 8] = [(1, -2), (1, 2), (2, -2), (2, -1), (2, 0), (2, 1), (2, 2), (0, 2)];

impl Grid {
    /// Buckets `points` for `threshold_cm` (> 0).
    pub fn new(points: &[Point], threshold_cm: f64) -> Grid {
        let n = points.len();
        let t2 = threshold_cm * threshold_cm;
        let side = threshold_cm / std::f64::consts::SQRT_2;
        // `as` saturates for huge coordinates; such points share a saturated cell that is not
        // compact, so they are compared pair by pair and the answer stays right.
        let mut keyed: Vec<((i64, i64), u32)> = points
            .iter()
            .enumerate()
            .map(|(i, p)| (((p.x / side).floor() as i64, (p.y / side).floor() as i64), i as u32))
            .collect();
        sort_by_cell(&mut keyed);
        let order: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();
        let mut cells: Vec<Cell> = Vec::new();
        let mut start = 0;
        for k in 1..=n {
            if k == n || keyed[k].0 != keyed[start].0 {
                let run = &order[start..k];
                let first = points[run[0] as usize];
                let (mut min, mut max) = (first, first);
                let mut nan = false;
                for &i in run {
                    let p = points[i as usize];
                    min = Point::new(min.x.min(p.x), min.y.min(p.y));
                    max = Point::new(max.x.max(p.x), max.y.max(p.y));
                    nan |= p.x.is_nan() || p.y.is_nan();
                }
                // `min`/`max` skip NaN, so a NaN point (within nothing) can sit outside the box.
                let compact = !nan && min.distance_squared(max) <= t2;
                cells.push(Cell { key: keyed[start].0, start, end: k, min, max, compact });
                start = k;
            }
        }
        let index = cells.iter().enumerate().map(|(c, cell)| (cell.key, c)).collect();
        Grid { order, cells, index, t2 }
    }

    /// The point indices of a cell.
    pub fn run(&self, cell: &Cell) -> &[u32] {
        &self.order[cell.start..cell.end]
    }

    /// The occupied cell at `(dx, dy)` from `cell`, if any (never `cell` itself).
    ///
    /// Past the edge of `i64` there is no cell (keys saturate, so none lies beyond). Adding with
    /// saturation instead would give one cell for several offsets, and [`Self::block`] would
    /// yield it more than once: the density rule counted its points twice or thrice.
    pub fn neighbour(&self, cell: &Cell, dx: i64, dy: i64) -> Option<&Cell> {
        let key = (cell.key.0.checked_add(dx)?, cell.key.1.checked_add(dy)?);
        if key == cell.key {
            return None;
        }
        self.index.get(&key).map(|&c| &self.cells[c])
    }

    /// Every occupied cell of the 5 × 5 block around `cell`, `cell` itself first.
    pub fn block<'a>(&'a self, cell: &'a Cell) -> impl Iterator<Item = &'a Cell> + 'a {
        std::iter::once(cell).chain(
            (-2..=2i64)
                .flat_map(|dx| (-2..=2i64).map(move |dy| (dx, dy)))
                .filter(|&d| d != (0, 0))
                .filter_map(move |(dx, dy)| self.neighbour(cell, dx, dy)),
        )
    }

    /// For each point, the index of its cell.
    pub fn cell_index_of_points(&self, n: usize) -> Vec<u32> {
        let mut of = vec![0u32; n];
        for (c, cell) in self.cells.iter().enumerate() {
            for &i in self.run(cell) {
                of[i as usize] = c as u32;
            }
        }
        of
    }
}
