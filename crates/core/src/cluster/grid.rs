//! The uniform grid behind the order-free clustering methods.
//!
//! Cells are `threshold / √2` wide, so any two points of one cell lie within the threshold of
//! each other (the cell's diagonal is the threshold) and points within the threshold are at most
//! two cells apart (a 5 × 5 block). Bounding boxes of the occupied cells prune far pairs; the box
//! tests use the same rounded arithmetic as the pair test and are monotone in it, so they never
//! disagree with a brute-force comparison.
//!
//! Layout, for speed: the points' coordinates are copied in cell order (`pts`), so every test
//! between two cells streams through contiguous memory instead of jumping through the caller's
//! slice; the occupied cells are one array sorted by key (column, then row), so the cells of a
//! neighbouring column are a contiguous run found by a forward-only walk or a binary search —
//! no hash map. Cells are counting-sorted when their bounding box is small enough (a room's worth
//! of cells: the usual case), else comparison-sorted; both give the same order.
//!
//! Exactness at the edges: cell indices are clamped to ±2³⁰ (clamping is monotone and never
//! moves two points further apart, so "within the threshold ⇒ at most two cells apart" still
//! holds); a clamped cell's points are not provably within the threshold, so the cell is marked
//! not compact and its pairs are tested one by one. Points with a non-finite coordinate are
//! within the (finite) threshold of nothing, not even themselves, and are kept out of the grid.

use crate::geometry::Point;

/// Cell indices are clamped to `±KEY_LIMIT`.
const KEY_LIMIT: f64 = (1u64 << 30) as f64;
/// Added to a clamped index so that it and its neighbours two cells away are positive `u32`s.
const KEY_BIAS: i64 = (1 << 30) + 4;
/// Adding this to a clamped cell coordinate rounds it to an integer and leaves that integer,
/// plus `KEY_BIAS`, in the low 32 bits of the sum: between 2⁵² and 2⁵³ a double's last bit is
/// worth one, and the 2⁵¹ keeps the sum in that range for either sign.
const ROUNDER: f64 = (1u64 << 52) as f64 + (1u64 << 51) as f64 + KEY_BIAS as f64;
/// Cells are at least this wide, so that point pairs whose squared distance underflows to zero
/// (within any threshold) still fall in neighbouring cells.
const MIN_SIDE: f64 = 1e-150;

/// The key of cell `(dx, dy)` away from the cell with key `key` (|dx|, |dy| ≤ 2). Keys pack
/// the biased column in the high half and the biased row in the low, so they sort column-major.
pub(crate) fn offset(key: u64, dx: i64, dy: i64) -> u64 {
    key.wrapping_add((dx as u64) << 32).wrapping_add(dy as u64)
}

/// `v / side` rounded to the nearest integer, clamped to `±KEY_LIMIT` and biased by `KEY_BIAS`,
/// for finite `v`. Monotone in `v`, which is all the grid needs (the cells are centred on
/// multiples of the side instead of starting there): four instructions and no branch, where a
/// floor and a saturating conversion take a dozen.
fn axis(v: f64, per_side: f64) -> u32 {
    ((v * per_side).clamp(-KEY_LIMIT, KEY_LIMIT) + ROUNDER).to_bits() as u32
}

/// One occupied grid cell: a run of the cell-sorted points, and their bounding box.
pub(crate) struct Cell {
    /// Packed `(column, row)`, see [`offset`].
    pub key: u64,
    /// The run `start..end` of [`Grid::order`] and [`Grid::pts`].
    pub start: u32,
    pub end: u32,
    /// Its union-find node: the whole cell when compact, else `node + k` for its `k`-th point.
    pub node: u32,
    /// Every pair of the cell's points is within the threshold (the usual case).
    pub compact: bool,
    pub min: Point,
    pub max: Point,
}

impl Cell {
    /// Its run of positions in cell order.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }

    /// Its number of points.
    pub fn len(&self) -> usize {
        (self.end - self.start) as usize
    }
}

/// Points bucketed by cell.
pub(crate) struct Grid {
    /// Point indices in cell order (points with a finite position only).
    pub order: Vec<u32>,
    /// Their coordinates, in the same order.
    pub pts: Vec<Point>,
    /// The occupied cells, in key order.
    pub cells: Vec<Cell>,
    /// Union-find nodes the cells use: one per compact cell, one per point of the others.
    pub nodes: u32,
    /// Indices of the points with a non-finite coordinate, ascending.
    pub loners: Vec<u32>,
    /// The threshold squared.
    pub t2: f64,
    /// A buffer of `u32`s the grid used while it was built (empty, or with room for a label a
    /// point), for the caller to reuse: fresh memory costs a page fault every 4 kB.
    pub spare: Vec<u32>,
}

/// Smallest squared distance any point of box `a` can have to any point of box `b`, computed
/// with the same rounding as [`Point::distance_squared`] so it is a true lower bound of it.
pub(crate) fn box_gap_squared(a_min: Point, a_max: Point, b_min: Point, b_max: Point) -> f64 {
    let gx = (b_min.x - a_max.x).max(a_min.x - b_max.x).max(0.0);
    let gy = (b_min.y - a_max.y).max(a_min.y - b_max.y).max(0.0);
    gx * gx + gy * gy
}

impl Grid {
    /// Buckets the `n` points `pos(0..n)` for `threshold_cm` (> 0, finite). Reads each point
    /// three times, in index order.
    pub fn new(n: usize, pos: impl Fn(usize) -> Point, threshold_cm: f64) -> Grid {
        let t2 = threshold_cm * threshold_cm;
        let per_side = 1.0 / (threshold_cm / std::f64::consts::SQRT_2).max(MIN_SIDE);
        // The cells' bounding box first, so that the usual case (a room's worth of cells) keeps
        // one `u32` bucket a point, not a `u64` key: half the memory of the sort's input.
        let (mut lo, mut hi) = ((u32::MAX, u32::MAX), (0u32, 0u32));
        let mut finite = 0usize;
        for i in 0..n {
            let p = pos(i);
            if p.x.is_finite() & p.y.is_finite() {
                let (cx, cy) = (axis(p.x, per_side), axis(p.y, per_side));
                lo = (lo.0.min(cx), lo.1.min(cy));
                hi = (hi.0.max(cx), hi.1.max(cy));
                finite += 1;
            }
        }
        let finite_at = |i: usize| {
            let p = pos(i);
            p.x.is_finite() & p.y.is_finite()
        };
        let loners: Vec<u32> =
            if finite < n { (0..n as u32).filter(|&i| !finite_at(i as usize)).collect() } else { Vec::new() };
        let mut grid =
            Grid { order: Vec::new(), pts: Vec::new(), cells: Vec::new(), nodes: 0, loners, t2, spare: Vec::new() };
        if finite == 0 {
            return grid;
        }
        let (width, height) = (u64::from(hi.0 - lo.0) + 1, u64::from(hi.1 - lo.1) + 1);
        let buckets = width * height;
        if buckets <= (2 * n as u64).max(1 << 16) {
            // Counting sort by cell, stable: within a cell, points stay in index order.
            let base = u64::from(lo.0) << 32 | u64::from(lo.1);
            let bucket_of = |p: Point| {
                let (cx, cy) = (axis(p.x, per_side), axis(p.y, per_side));
                (u64::from(cx - lo.0) * height + u64::from(cy - lo.1)) as u32
            };
            let mut next = vec![0u32; buckets as usize + 1];
            let mut keys: Vec<u32> = Vec::with_capacity(n);
            for i in 0..n {
                let p = pos(i);
                let bucket = if p.x.is_finite() & p.y.is_finite() { bucket_of(p) } else { u32::MAX };
                if bucket != u32::MAX {
                    next[bucket as usize + 1] += 1;
                }
                keys.push(bucket);
            }
            let mut occupied = 0;
            for b in 0..buckets as usize {
                occupied += usize::from(next[b + 1] > 0);
                next[b + 1] += next[b];
            }
            grid.order = vec![0; finite];
            grid.pts = vec![Point::new(0.0, 0.0); finite];
            for (i, &bucket) in keys.iter().enumerate() {
                if bucket != u32::MAX {
                    let slot = &mut next[bucket as usize];
                    grid.order[*slot as usize] = i as u32;
                    grid.pts[*slot as usize] = pos(i);
                    *slot += 1;
                }
            }
            // The keys' buffer is a label a point: the linkage reuses it (memory already
            // mapped, not fresh pages).
            grid.spare = keys;
            // `next[b]` is now the end of bucket `b`, and the start of bucket `b + 1`.
            grid.cells.reserve_exact(occupied);
            let mut start = 0;
            for column in 0..width {
                for row in 0..height {
                    let end = next[(column * height + row) as usize];
                    if end > start {
                        grid.push_cell(offset(base, column as i64, 0) + row, start, end);
                        start = end;
                    }
                }
            }
        } else {
            let key_of = |p: Point| u64::from(axis(p.x, per_side)) << 32 | u64::from(axis(p.y, per_side));
            let mut keyed: Vec<(u64, u32)> =
                (0..n).filter(|&i| finite_at(i)).map(|i| (key_of(pos(i)), i as u32)).collect();
            keyed.sort_unstable();
            grid.order = keyed.iter().map(|&(_, i)| i).collect();
            grid.pts = grid.order.iter().map(|&i| pos(i as usize)).collect();
            let mut start = 0;
            for k in 1..=keyed.len() {
                if k == keyed.len() || keyed[k].0 != keyed[start].0 {
                    grid.push_cell(keyed[start].0, start as u32, k as u32);
                    start = k;
                }
            }
        }
        grid
    }

    /// Appends the cell `key`, the points `start..end` of [`Self::pts`] (already in place), with
    /// its bounding box and union-find node.
    fn push_cell(&mut self, key: u64, start: u32, end: u32) {
        let run = &self.pts[start as usize..end as usize];
        let (mut min, mut max) = (run[0], run[0]);
        // Plain comparisons: the grid's points are all finite (no NaN to ignore).
        for p in &run[1..] {
            if p.x < min.x {
                min.x = p.x;
            } else if p.x > max.x {
                max.x = p.x;
            }
            if p.y < min.y {
                min.y = p.y;
            } else if p.y > max.y {
                max.y = p.y;
            }
        }
        let compact = min.distance_squared(max) <= self.t2;
        self.cells.push(Cell { key, start, end, node: self.nodes, compact, min, max });
        self.nodes += if compact { 1 } else { end - start };
    }

    /// The indices of the cells in the 5 × 5 block around cell `c`, `c` itself first, into `out`.
    pub fn block(&self, c: usize, out: &mut Vec<u32>) {
        out.clear();
        out.push(c as u32);
        let key = self.cells[c].key;
        for dx in -2..=2 {
            let (lo, hi) = (offset(key, dx, -2), offset(key, dx, 2));
            let first = self.cells.partition_point(|cell| cell.key < lo);
            for (k, cell) in self.cells[first..].iter().enumerate() {
                if cell.key > hi {
                    break;
                }
                if first + k != c {
                    out.push((first + k) as u32);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_and_sparse_sorts_give_the_same_cells() {
        // The same local pattern, once alone (counting sort) and once with a far outlier that
        // makes the cells' box too big for it (comparison sort); the outlier's cell comes last.
        let near: Vec<Point> = (0..500).map(|i| Point::new((i * 37 % 101) as f64, (i * 53 % 89) as f64)).collect();
        let mut far = near.clone();
        far.push(Point::new(1e9, -1e9));
        let (a, b) = (Grid::new(near.len(), |i| near[i], 3.0), Grid::new(far.len(), |i| far[i], 3.0));
        assert_eq!(b.cells.len(), a.cells.len() + 1);
        for (x, y) in a.cells.iter().zip(&b.cells) {
            assert_eq!((x.key, x.start, x.end, x.compact), (y.key, y.start, y.end, y.compact));
        }
        assert_eq!(a.order[..], b.order[..500]);
    }

    #[test]
    fn axis_rounds_clamps_and_biases() {
        let per_side = 1.0;
        assert_eq!(axis(0.0, per_side), KEY_BIAS as u32);
        assert_eq!(axis(2.4, per_side), KEY_BIAS as u32 + 2);
        assert_eq!(axis(-2.6, per_side), KEY_BIAS as u32 - 3);
        assert_eq!(axis(1e300, per_side), (KEY_BIAS + (1 << 30)) as u32);
        assert_eq!(axis(-1e300, per_side), (KEY_BIAS - (1 << 30)) as u32);
        assert_eq!(axis(f64::MAX, 1e150), (KEY_BIAS + (1 << 30)) as u32);
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            /// What the grid relies on: the cell index never decreases with the coordinate, and
            /// points within the threshold are at most two cells apart, at every scale.
            #[test]
            fn axis_is_monotone_and_near_points_are_two_cells_apart(
                v in -1e12f64..1e12, d in 0.0f64..1.0, t in 1e-3f64..1e3,
            ) {
                let per_side = 1.0 / (t / std::f64::consts::SQRT_2);
                let w = v + d * t;
                let (a, b) = (axis(v, per_side), axis(w, per_side));
                prop_assert!(a <= b);
                prop_assert!(b - a <= 2, "{v} and {w} are {b} - {a} cells apart at t = {t}");
            }
        }
    }

    #[test]
    fn non_finite_points_stay_out() {
        let pts = [Point::new(f64::NAN, 0.0), Point::new(1.0, 1.0), Point::new(f64::INFINITY, 2.0)];
        let g = Grid::new(pts.len(), |i| pts[i], 2.0);
        assert_eq!((g.loners.clone(), g.order.clone(), g.cells.len()), (vec![0, 2], vec![1], 1));
    }
}
