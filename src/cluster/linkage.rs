//! Single-linkage clustering: the connected components of the "within threshold" graph.
//!
//! Order-free, so it serves many sweeps and vantage points at once. Points are bucketed into the
//! [`grid`](super::grid): a cell is joined into one set at once, with no pair tests, however dense
//! it is; each cell is then compared with the 12 "forward" cells of its 5 × 5 block (each pair of
//! cells visited once): skipped when both cells already share a set or their bounding boxes are
//! too far apart, otherwise points are tested until one pair joins them. Neighbours one cell away
//! are visited before those two away, so most far pairs are already joined by then. Near-linear
//! on sonar data, dense accumulations included, and exactly equal to [`brute_force_labels`].

use super::grid::{box_gap_squared, Cell, Grid, FAR, NEAR};
use super::union_find::UnionFind;
use crate::geometry::Point;

/// Component labels (0, 1, 2, … in order of each component's first point) for `points`.
pub fn linkage_labels(points: &[Point], threshold_cm: f64) -> Vec<u32> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    let grid = Grid::new(points, threshold_cm);
    let t2 = grid.t2;
    let (order, cells) = (&grid.order, &grid.cells);

    let mut sets = UnionFind::new(n);
    for cell in cells {
        let run = grid.run(cell);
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
        for a in cells {
            for &(dx, dy) in offsets {
                if let Some(b) = grid.neighbour(a, dx, dy) {
                    join_cells(&mut sets, points, order, a, b, t2);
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
