//! Single-linkage clustering: the connected components of the "within threshold" graph.
//!
//! Order-free, so it serves many sweeps and vantage points at once. Points are bucketed into a
//! uniform grid whose cells are one threshold wide: any two points within the threshold lie in
//! the same or adjacent cells, so each point is compared only with its own and four "forward"
//! neighbour cells (each adjacent pair of cells is visited once), and union–find joins the pairs.
//! For evenly spread sonar data that is near-linear. (Very dense accumulations make cells crowded;
//! the scale work will refine the grid there.)

use std::collections::HashMap;

use super::union_find::UnionFind;
use crate::geometry::Point;

/// Component labels (0, 1, 2, … in order of each component's first point) for `points`.
pub fn linkage_labels(points: &[Point], threshold_cm: f64) -> Vec<u32> {
    let n = points.len();
    if n == 0 {
        return Vec::new();
    }
    let t2 = threshold_cm * threshold_cm;
    let cell_of = |p: &Point| -> (i64, i64) {
        // `as` saturates for huge coordinates; far-apart points that share a saturated cell are
        // still compared by their true distance, so the answer stays right.
        (
            (p.x / threshold_cm).floor() as i64,
            (p.y / threshold_cm).floor() as i64,
        )
    };

    // Points sorted by cell, and where each cell's run starts and ends.
    let mut order: Vec<u32> = (0..n as u32).collect();
    let cells: Vec<(i64, i64)> = points.iter().map(cell_of).collect();
    order.sort_unstable_by_key(|&i| cells[i as usize]);
    let mut runs: HashMap<(i64, i64), (usize, usize)> = HashMap::new();
    let mut start = 0;
    for k in 1..=n {
        if k == n || cells[order[k] as usize] != cells[order[start] as usize] {
            runs.insert(cells[order[start] as usize], (start, k));
            start = k;
        }
    }

    let mut sets = UnionFind::new(n);
    const FORWARD: [(i64, i64); 4] = [(1, -1), (1, 0), (1, 1), (0, 1)];
    for (&(cx, cy), &(s, e)) in &runs {
        let run = &order[s..e];
        for (a, &i) in run.iter().enumerate() {
            for &j in &run[a + 1..] {
                join_if_close(&mut sets, points, i, j, t2);
            }
        }
        for (dx, dy) in FORWARD {
            let neighbour = (cx.saturating_add(dx), cy.saturating_add(dy));
            if neighbour == (cx, cy) {
                continue; // saturated at the edge of i64: the same cell, already done.
            }
            if let Some(&(ns, ne)) = runs.get(&neighbour) {
                for &i in run {
                    for &j in &order[ns..ne] {
                        join_if_close(&mut sets, points, i, j, t2);
                    }
                }
            }
        }
    }
    canonical_labels(n, |i| sets.find(i))
}

fn join_if_close(sets: &mut UnionFind, points: &[Point], i: u32, j: u32, t2: f64) {
    if points[i as usize].distance_squared(points[j as usize]) <= t2 {
        sets.union(i, j);
    }
}

/// Renumbers arbitrary set representatives as 0, 1, 2, … in order of first appearance.
pub(crate) fn canonical_labels(n: usize, mut root: impl FnMut(u32) -> u32) -> Vec<u32> {
    let mut renumber: HashMap<u32, u32> = HashMap::new();
    (0..n as u32)
        .map(|i| {
            let next = renumber.len() as u32;
            *renumber.entry(root(i)).or_insert(next)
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
    fn huge_and_negative_coordinates() {
        let pts = [
            Point::new(1e300, 1e300),
            Point::new(-1e300, 5.0),
            Point::new(-5.0, -5.0),
            Point::new(-4.0, -5.0),
        ];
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
