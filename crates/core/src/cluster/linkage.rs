//! Single-linkage clustering: the connected components of the "within threshold" graph.
//!
//! Order-free, so it serves many sweeps and vantage points at once. Points are bucketed into the
//! the grid (`grid.rs`): a compact cell is one union-find node, joined at once with no pair
//! tests however dense it is; each cell is then compared with the 12 "forward" cells of its
//! 5 × 5 block (each pair of cells visited once), found by walking the key-sorted cells with one
//! forward-only cursor per neighbouring column. A pair of cells is skipped when both already
//! share a set or their bounding boxes are too far apart; otherwise points are tested until one
//! pair joins them. Neighbours one cell away are visited before those two away, so most far
//! pairs are already joined by then. Near-linear on sonar data, dense accumulations included,
//! and exactly equal to [`brute_force_labels`].

use super::grid::{box_gap_squared, offset, Cell, Grid};
use super::union_find::UnionFind;
use crate::geometry::Point;

/// Component labels (0, 1, 2, … in order of each component's first point) for `points`.
pub fn linkage_labels(points: &[Point], threshold_cm: f64) -> Vec<u32> {
    linkage_labels_of(points.len(), |i| points[i], threshold_cm)
}

/// Forward neighbours one cell away: `(dx, first dy, last dy)`, each a run of one column.
const NEAR: [(i64, i64, i64); 2] = [(0, 1, 1), (1, -1, 1)];
/// Then those two cells away.
const FAR: [(i64, i64, i64); 4] = [(0, 2, 2), (1, -2, -2), (1, 2, 2), (2, -2, 2)];

/// [`linkage_labels`] of the `n` points `pos(0..n)`, read twice in index order (no copy of the
/// caller's records is needed).
pub(crate) fn linkage_labels_of(n: usize, pos: impl Fn(usize) -> Point, threshold_cm: f64) -> Vec<u32> {
    if n == 0 {
        return Vec::new();
    }
    let mut grid = Grid::new(n, pos, threshold_cm);
    let mut sets = UnionFind::new(grid.nodes as usize + grid.loners.len());
    for cell in grid.cells.iter().filter(|c| !c.compact) {
        let run = &grid.pts[cell.range()];
        for (a, &p) in run.iter().enumerate() {
            for (b, &q) in run.iter().enumerate().skip(a + 1) {
                if p.distance_squared(q) <= grid.t2 {
                    sets.union(cell.node + a as u32, cell.node + b as u32);
                }
            }
        }
    }
    for offsets in [&NEAR[..], &FAR[..]] {
        join_forward(&grid, &mut sets, offsets);
    }
    // Every label is written below (each point is in one cell or a loner).
    let mut labels = std::mem::take(&mut grid.spare);
    labels.clear();
    labels.resize(n, 0);
    for cell in &grid.cells {
        let run = &grid.order[cell.range()];
        if cell.compact {
            let root = sets.find(cell.node);
            for &i in run {
                labels[i as usize] = root;
            }
        } else {
            for (k, &i) in run.iter().enumerate() {
                labels[i as usize] = sets.find(cell.node + k as u32);
            }
        }
    }
    for (k, &i) in grid.loners.iter().enumerate() {
        labels[i as usize] = grid.nodes + k as u32;
    }
    renumber_in_place(&mut labels, grid.nodes as usize + grid.loners.len());
    labels
}

/// Compares every cell with its neighbours at `offsets`: one cursor per offset, each only moving
/// forward, since the neighbours' keys grow with the cell's.
fn join_forward(grid: &Grid, sets: &mut UnionFind, offsets: &[(i64, i64, i64)]) {
    let cells = &grid.cells;
    let mut cursors = [0usize; 4];
    for (a, cell) in cells.iter().enumerate() {
        for (&(dx, dy0, dy1), cursor) in offsets.iter().zip(cursors.iter_mut()) {
            let (lo, hi) = (offset(cell.key, dx, dy0), offset(cell.key, dx, dy1));
            while *cursor < cells.len() && cells[*cursor].key < lo {
                *cursor += 1;
            }
            let mut b = (*cursor).max(a + 1);
            while b < cells.len() && cells[b].key <= hi {
                join_cells(grid, sets, cell, &cells[b]);
                b += 1;
            }
        }
    }
}

/// Joins the sets of two cells' points wherever a pair is within the threshold.
fn join_cells(grid: &Grid, sets: &mut UnionFind, a: &Cell, b: &Cell) {
    let t2 = grid.t2;
    if box_gap_squared(a.min, a.max, b.min, b.max) > t2 {
        return;
    }
    let (pa, pb) = (&grid.pts[a.range()], &grid.pts[b.range()]);
    if a.compact && b.compact {
        if sets.find(a.node) != sets.find(b.node) && any_pair_within(pa, pb, b, t2) {
            sets.union(a.node, b.node);
        }
        return;
    }
    for (i, &p) in pa.iter().enumerate() {
        if box_gap_squared(p, p, b.min, b.max) > t2 {
            continue;
        }
        for (j, &q) in pb.iter().enumerate() {
            if p.distance_squared(q) <= t2 {
                let node_a = if a.compact { a.node } else { a.node + i as u32 };
                let node_b = if b.compact { b.node } else { b.node + j as u32 };
                sets.union(node_a, node_b);
            }
        }
    }
}

/// Whether some point of `pa` is within the threshold of some point of `pb` (whose cell is `b`).
fn any_pair_within(pa: &[Point], pb: &[Point], b: &Cell, t2: f64) -> bool {
    pa.iter().any(|&p| box_gap_squared(p, p, b.min, b.max) <= t2 && pb.iter().any(|&q| p.distance_squared(q) <= t2))
}

/// Renumbers labels below `bound` as 0, 1, 2, … in order of first appearance.
fn renumber_in_place(labels: &mut [u32], bound: usize) {
    const UNSEEN: u32 = u32::MAX;
    let mut renumber = vec![UNSEEN; bound];
    let mut next = 0;
    for l in labels {
        let slot = &mut renumber[*l as usize];
        if *slot == UNSEEN {
            *slot = next;
            next += 1;
        }
        *l = *slot;
    }
}

/// Renumbers arbitrary set representatives as 0, 1, 2, … in order of first appearance.
pub(crate) fn canonical_labels(n: usize, mut root: impl FnMut(u32) -> u32) -> Vec<u32> {
    const UNSEEN: u32 = u32::MAX;
    let mut renumber = vec![UNSEEN; n];
    let mut next = 0;
    (0..n as u32)
        .map(|i| {
            let slot = &mut renumber[root(i) as usize];
            if *slot == UNSEEN {
                *slot = next;
                next += 1;
            }
            *slot
        })
        .collect()
}

/// The O(n²) reference: compare every pair. For tests and benchmarks only.
pub fn brute_force_labels(points: &[Point], threshold_cm: f64) -> Vec<u32> {
    let n = points.len();
    let t2 = threshold_cm * threshold_cm;
    let mut sets = UnionFind::new(n);
    for i in 0..n {
        for j in i + 1..n {
            if points[i].distance_squared(points[j]) <= t2 {
                sets.union(i as u32, j as u32);
            }
        }
    }
    canonical_labels(n, |i| sets.find(i))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chain_of_close_points_is_one_cluster() {
        let pts: Vec<Point> = (0..10).map(|i| Point::new(i as f64 * 9.0, 0.0)).collect();
        assert_eq!(linkage_labels(&pts, 10.0), vec![0; 10]);
        assert_eq!(linkage_labels(&pts, 8.0), (0..10).collect::<Vec<u32>>());
    }

    #[test]
    fn boundary_distance_joins() {
        let pts = [Point::new(0.0, 0.0), Point::new(3.0, 4.0)];
        assert_eq!(linkage_labels(&pts, 5.0), vec![0, 0]);
        assert_eq!(linkage_labels(&pts, 4.999), vec![0, 1]);
    }

    #[test]
    fn dense_cells_and_far_neighbours() {
        // 2,000 points in a 1 cm square, and one point exactly 2 cells (t/√2 each) away.
        let mut pts: Vec<Point> =
            (0..2000).map(|i| Point::new((i % 40) as f64 * 0.025, (i / 40) as f64 * 0.02)).collect();
        pts.push(Point::new(0.975 + 9.999, 0.5));
        pts.push(Point::new(1.0 + 30.0, 0.5));
        let labels = linkage_labels(&pts, 10.0);
        assert!(labels[..2001].iter().all(|&l| l == 0));
        assert_eq!(labels[2001], 1);
        assert_eq!(labels, brute_force_labels(&pts, 10.0));
    }

    #[test]
    fn huge_and_negative_coordinates() {
        let pts = [Point::new(1e300, 1e300), Point::new(-1e300, 5.0), Point::new(-5.0, -5.0), Point::new(-4.0, -5.0)];
        assert_eq!(linkage_labels(&pts, 2.0), vec![0, 1, 2, 2]);
    }

    #[test]
    fn non_finite_points_join_nothing() {
        let pts = [
            Point::new(0.0, 0.0),
            Point::new(f64::NAN, 0.0),
            Point::new(0.5, 0.0),
            Point::new(f64::INFINITY, 0.0),
            Point::new(f64::INFINITY, 0.0),
            Point::new(0.0, f64::NEG_INFINITY),
        ];
        assert_eq!(linkage_labels(&pts, 1.0), brute_force_labels(&pts, 1.0));
        assert_eq!(linkage_labels(&pts, 1.0), vec![0, 1, 0, 2, 3, 4]);
    }

    #[test]
    fn clamped_cells_far_out_are_tested_pair_by_pair() {
        // Beyond 2³⁰ cells from the origin all points share clamped cells, not compact.
        let pts: Vec<Point> =
            (0..40).map(|i| Point::new(1e13 + (i % 8) as f64 * 3.0, -1e13 + (i / 8) as f64 * 7.0)).collect();
        assert_eq!(linkage_labels(&pts, 4.0), brute_force_labels(&pts, 4.0));
        assert_eq!(linkage_labels(&pts, 7.5), brute_force_labels(&pts, 7.5));
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        fn cloud() -> impl Strategy<Value = Vec<Point>> {
            // Coordinates on a coarse lattice with jitter make exact ties and near-ties common.
            proptest::collection::vec(
                (-40i32..40, -40i32..40, 0.0f64..1.0)
                    .prop_map(|(x, y, j)| Point::new(x as f64 * 2.5 + j, y as f64 * 2.5 - j)),
                0..160,
            )
        }

        proptest! {
            #[test]
            fn equals_brute_force(points in cloud(), t in 0.5f64..30.0) {
                prop_assert_eq!(linkage_labels(&points, t), brute_force_labels(&points, t));
            }

            #[test]
            fn larger_threshold_never_adds_clusters(points in cloud(), t in 0.5f64..20.0, extra in 0.0f64..20.0) {
                let count = |labels: Vec<u32>| labels.iter().max().map_or(0, |m| m + 1);
                prop_assert!(count(linkage_labels(&points, t + extra)) <= count(linkage_labels(&points, t)));
            }

            #[test]
            fn permutation_only_renames(points in cloud(), t in 0.5f64..20.0, seed in any::<u64>()) {
                let mut perm: Vec<usize> = (0..points.len()).collect();
                let mut s = seed | 1;
                for i in (1..perm.len()).rev() {
                    s ^= s << 13; s ^= s >> 7; s ^= s << 17;
                    perm.swap(i, (s % (i as u64 + 1)) as usize);
                }
                let shuffled: Vec<Point> = perm.iter().map(|&i| points[i]).collect();
                let a = linkage_labels(&points, t);
                let b = linkage_labels(&shuffled, t);
                for x in 0..points.len() {
                    for y in 0..points.len() {
                        prop_assert_eq!(a[perm[x]] == a[perm[y]], b[x] == b[y]);
                    }
                }
            }
        }
    }
}
