//! Single-linkage clustering: the connected components of the "within threshold" graph.
//!
//! Order-free, so it serves many sweeps and vantage points at once. Points are bucketed into a
//! uniform grid whose cells are `threshold / √2` wide, so that any two points of one cell lie
//! within the threshold of each other (the cell's diagonal is the threshold): a cell is joined
//! into one set at once, with no pair tests, however dense it is. Points within the threshold lie
//! at most two cells apart, so each cell is then compared with the 12 "forward" cells of its
//! 5 × 5 block (each pair of cells visited once): skipped when both cells already share a set or
//! their bounding boxes are too far apart, otherwise points are tested until one pair joins them.
//! Neighbours one cell away are visited before those two away, so most far pairs are already
//! joined by then. Near-linear on sonar data, dense accumulations included.
//!
//! Exactness: the bounding-box tests use the same rounded arithmetic as the pair test and are
//! monotone in it, so they never disagree with [`brute_force_labels`]. A cell whose points are
//! not provably all within the threshold (only possible through rounding at absurd coordinates,
//! e.g. 1e300 cm, where cell indices saturate) falls back to testing its pairs.

use std::collections::HashMap;

use super::union_find::UnionFind;
use crate::geometry::Point;

/// One occupied grid cell: a run of the cell-sorted point order, and its points' bounding box.
struct Cell {
    key: (i64, i64),
    start: usize,
    end: usize,
    min: Point,
    max: Point,
    /// Every pair of the cell's points is within the threshold (the usual case).
    compact: bool,
}

/// Smallest squared distance any point of box `a` can have to any point of box `b`, computed
/// with the same rounding as [`Point::distance_squared`] so it is a true lower bound of it.
fn box_gap_squared(a_min: Point, a_max: Point, b_min: Point, b_max: Point) -> f64 {
    let gx = (b_min.x - a_max.x).max(a_min.x - b_max.x).max(0.0);
    let gy = (b_min.y - a_max.y).max(a_min.y - b_max.y).max(0.0);
    gx * gx + gy * gy
}

/// Offsets of the cells that may hold a point within the threshold, one cell away first, then
/// two; only the forward half, so each pair of cells is visited once.
const NEAR: [(i64, i64); 4] = [(1, -1), (1, 0), (1, 1), (0, 1)];
const FAR: [(i64, i64); 8] = [(1, -2), (1, 2), (2, -2), (2, -1), (2, 0), (2, 1), (2, 2), (0, 2)];

/// Component labels (0, 1, 2, … in order of each component's first point) for `points`.
pub fn linkage_labels(points: &[Point], threshold_cm: f64) -> Vec<u32> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    let t2 = threshold_cm * threshold_cm;
    let side = threshold_cm / std::f64::consts::SQRT_2;
    // `as` saturates for huge coordinates; such points share a saturated cell and are compared
    // pair by pair, so the answer stays right.
    let mut keyed: Vec<((i64, i64), u32)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| (((p.x / side).floor() as i64, (p.y / side).floor() as i64), i as u32))
        .collect();
    keyed.sort_unstable();
    let order: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();

    let mut cells: Vec<Cell> = Vec::new();
    let mut start = 0;
    for k in 1..=n {
        if k == n || keyed[k].0 != keyed[start].0 {
            let run = &order[start..k];
            let first = points[run[0] as usize];
            let (mut min, mut max) = (first, first);
            for &i in run {
                let p = points[i as usize];
                min = Point::new(min.x.min(p.x), min.y.min(p.y));
                max = Point::new(max.x.max(p.x), max.y.max(p.y));
            }
            let compact = min.distance_squared(max) <= t2;
            cells.push(Cell { key: keyed[start].0, start, end: k, min, max, compact });
            start = k;
        }
    }
    drop(keyed);
    let index: HashMap<(i64, i64), usize> = cells.iter().enumerate().map(|(c, cell)| (cell.key, c)).collect();

    let mut sets = UnionFind::new(n);
    for cell in &cells {
        let run = &order[cell.start..cell.end];
        if cell.compact {
            for &i in &run[1..] {
                sets.union(run[0], i);
            }
        } else {
            for (a, &i) in run.iter().enumerate() {
                for &j in &run[a + 1..] {
                    join_if_close(&mut sets, points, i, j, t2);
                }
            }
        }
    }
    let passes: [&[(i64, i64)]; 2] = [&NEAR, &FAR];
    for offsets in passes {
        for a in &cells {
            for &(dx, dy) in offsets {
                let key = (a.key.0.saturating_add(dx), a.key.1.saturating_add(dy));
                if key == a.key {
                    continue; // saturated at the edge of i64: the same cell, already done.
                }
                if let Some(&b) = index.get(&key) {
                    join_cells(&mut sets, points, &order, a, &cells[b], t2);
                }
            }
        }
    }
    canonical_labels(n, |i| sets.find(i))
}

/// Joins the sets of two cells' points wherever a pair is within the threshold.
fn join_cells(sets: &mut UnionFind, points: &[Point], order: &[u32], a: &Cell, b: &Cell, t2: f64) {
    if box_gap_squared(a.min, a.max, b.min, b.max) > t2 {
        return;
    }
    let (ra, rb) = (&order[a.start..a.end], &order[b.start..b.end]);
    let both_compact = a.compact && b.compact;
    if both_compact && sets.find(ra[0]) == sets.find(rb[0]) {
        return;
    }
    for &i in ra {
        let p = points[i as usize];
        // Points of `a` too far from `b`'s box cannot join anything in it.
        if box_gap_squared(p, p, b.min, b.max) > t2 {
            continue;
        }
        for &j in rb {
            if p.distance_squared(points[j as usize]) <= t2 {
                sets.union(i, j);
                if both_compact {
                    return; // one link joins the two whole cells
                }
            }
        }
    }
}

fn join_if_close(sets: &mut UnionFind, points: &[Point], i: u32, j: u32, t2: f64) {
    if points[i as usize].distance_squared(points[j as usize]) <= t2 {
        sets.union(i, j);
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
