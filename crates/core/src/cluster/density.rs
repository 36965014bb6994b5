//! The density rule for accumulated sweeps: single linkage among "core" particles only.
//!
//! Why: accumulating many sweeps from many vantage points puts the particles of a room's walls
//! so close together that plain single linkage chains the whole room into one cluster (measured
//! in the issue: one cluster holding 99.6 % of 1M points). The rule, DBSCAN's: a particle is
//! *core* when at least `min_neighbours` particles (itself included) lie within the threshold;
//! core particles within the threshold of each other share a cluster; a non-core particle
//! within the threshold of a core one joins the cluster of its nearest core particle (ties to
//! the lower index); the rest stay alone, as weight-1 clusters that the minimum weight hides.
//! With `min_neighbours = 1` every particle is core and this is exactly single linkage. It is
//! order-free and deterministic, and equals [`brute_force_density_labels`].

use super::grid::{box_gap_squared, Grid};
use super::linkage::{canonical_labels, linkage_labels_of};
use crate::geometry::Point;

/// Cluster labels (0, 1, 2, … in order of first appearance) under the density rule.
pub fn density_labels(points: &[Point], threshold_cm: f64, min_neighbours: u32) -> Vec<u32> {
    density_labels_of(points.len(), |i| points[i], threshold_cm, min_neighbours)
}

/// [`density_labels`] of the `n` points `pos(0..n)`.
pub(crate) fn density_labels_of(
    n: usize,
    pos: impl Fn(usize) -> Point,
    threshold_cm: f64,
    min_neighbours: u32,
) -> Vec<u32> {
    if min_neighbours <= 1 || n == 0 {
        return linkage_labels_of(n, pos, threshold_cm);
    }
    let mut grid = Grid::new(n, pos, threshold_cm);
    // Not kept through the core linkage below (it builds a grid of its own).
    grid.spare = Vec::new();
    let t2 = grid.t2;
    let need = min_neighbours as usize;
    let mut block = Vec::new();

    // Neighbour counts, stopping at `need`; `core` is by position in cell order. Points with a
    // non-finite coordinate are in no one's neighbourhood, not even their own: never core.
    let mut core = vec![false; grid.pts.len()];
    for (c, cell) in grid.cells.iter().enumerate() {
        if cell.compact && cell.len() >= need {
            core[cell.range()].fill(true);
            continue;
        }
        grid.block(c, &mut block);
        for k in cell.range() {
            let p = grid.pts[k];
            let mut count = 0usize;
            for &o in &block {
                let other = &grid.cells[o as usize];
                if box_gap_squared(p, p, other.min, other.max) > t2 {
                    continue;
                }
                if other.compact && o as usize == c {
                    count += cell.len();
                } else {
                    let near = grid.pts[other.range()].iter().filter(|&&q| p.distance_squared(q) <= t2);
                    count += near.take(need - count).count();
                }
                if count >= need {
                    break;
                }
            }
            core[k] = count >= need;
        }
    }

    // Core particles: single linkage among themselves.
    let core_at: Vec<u32> = (0..grid.pts.len() as u32).filter(|&k| core[k as usize]).collect();
    let core_labels = linkage_labels_of(core_at.len(), |j| grid.pts[core_at[j] as usize], threshold_cm);
    let mut raw = vec![u32::MAX; n];
    for (&k, &label) in core_at.iter().zip(&core_labels) {
        raw[grid.order[k as usize] as usize] = label;
    }
    // Border particles join their nearest core particle's cluster (ties to the lower index);
    // noise stays alone.
    let mut next = core_labels.iter().max().map_or(0, |m| m + 1);
    for (c, cell) in grid.cells.iter().enumerate() {
        if cell.range().all(|k| core[k]) {
            continue;
        }
        grid.block(c, &mut block);
        for k in cell.range().filter(|&k| !core[k]) {
            let p = grid.pts[k];
            let mut best: Option<(f64, u32)> = None;
            for &o in &block {
                let other = &grid.cells[o as usize];
                if box_gap_squared(p, p, other.min, other.max) > t2 {
                    continue;
                }
                for m in other.range().filter(|&m| core[m]) {
                    let (d, j) = (p.distance_squared(grid.pts[m]), grid.order[m]);
                    if d <= t2 && best.map_or(true, |(bd, bj)| (d, j) < (bd, bj)) {
                        best = Some((d, j));
                    }
                }
            }
            raw[grid.order[k] as usize] = match best {
                Some((_, j)) => raw[j as usize],
                None => {
                    next += 1;
                    next - 1
                }
            };
        }
    }
    for &i in &grid.loners {
        raw[i as usize] = next;
        next += 1;
    }
    canonical_labels(n, |i| raw[i as usize])
}

/// The O(n²) reference of the same rule. For tests only.
pub fn brute_force_density_labels(points: &[Point], threshold_cm: f64, min_neighbours: u32) -> Vec<u32> {
    let n = points.len();
    let t2 = threshold_cm * threshold_cm;
    let near = |i: usize, j: usize| points[i].distance_squared(points[j]) <= t2;
    let core: Vec<bool> = (0..n).map(|i| (0..n).filter(|&j| near(i, j)).count() >= min_neighbours as usize).collect();
    let mut sets = super::union_find::UnionFind::new(n);
    for i in 0..n {
        for j in i + 1..n {
            if core[i] && core[j] && near(i, j) {
                sets.union(i as u32, j as u32);
            }
        }
    }
    let mut root: Vec<u32> = (0..n as u32).map(|i| sets.find(i)).collect();
    for i in 0..n {
        if core[i] {
            continue;
        }
        let best = (0..n).filter(|&j| core[j] && near(i, j)).min_by(|&a, &b| {
            points[i].distance_squared(points[a]).total_cmp(&points[i].distance_squared(points[b])).then(a.cmp(&b))
        });
        if let Some(j) = best {
            root[i] = sets.find(j as u32);
        }
    }
    canonical_labels(n, |i| root[i as usize])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cluster::linkage::{brute_force_labels, linkage_labels};

    #[test]
    fn a_thin_chain_between_two_dense_blobs_is_cut() {
        let mut pts = Vec::new();
        for k in 0..30 {
            pts.push(Point::new((k % 6) as f64 * 0.5, (k / 6) as f64 * 0.5));
            pts.push(Point::new(100.0 + (k % 6) as f64 * 0.5, (k / 6) as f64 * 0.5));
        }
        // A sparse bridge: each step 9 cm, so each bridge point has only 3 neighbours.
        for k in 1..11 {
            pts.push(Point::new(2.5 + k as f64 * 9.0, 1.0));
        }
        let plain = linkage_labels(&pts, 10.0);
        assert_eq!(plain.iter().max(), Some(&0), "single linkage chains everything");
        let dense = density_labels(&pts, 10.0, 5);
        assert_eq!(dense, brute_force_density_labels(&pts, 10.0, 5));
        assert_ne!(dense[0], dense[1], "the two blobs stay apart");
    }

    #[test]
    fn min_neighbours_one_is_single_linkage() {
        let pts: Vec<Point> = (0..50).map(|i| Point::new((i * 7 % 31) as f64, (i * 3 % 17) as f64)).collect();
        assert_eq!(density_labels(&pts, 4.0, 1), linkage_labels(&pts, 4.0));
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
        assert_eq!(density_labels(&pts, 1.0, 2), brute_force_density_labels(&pts, 1.0, 2));
    }

    /// Found by fuzzing (`cluster` target): a NaN point in a grid cell with close points fell
    /// outside the cell's NaN-skipping box, so the cell was joined whole, NaN point included.
    #[test]
    fn nan_points_join_nothing() {
        let nan = f64::NAN;
        let pts = [
            Point::new(0.0, 0.0),
            Point::new(1.5, 2.0),
            Point::new(5.0, 5.0),
            Point::new(5.5, 5.0),
            Point::new(-2.5, -2.5),
            Point::new(5.194783209142682e-299, nan),
            Point::new(nan, 1.0),
        ];
        assert_eq!(linkage_labels(&pts, 5.0), vec![0, 0, 0, 0, 0, 1, 2]);
        assert_eq!(linkage_labels(&pts, 5.0), brute_force_labels(&pts, 5.0));
        for min in 1..4 {
            assert_eq!(density_labels(&pts, 5.0, min), brute_force_density_labels(&pts, 5.0, min), "min {min}");
        }
    }

    /// Found by fuzzing (`cluster` target, `regressions/cluster/saturated-cell-counted-thrice`):
    /// two points at x = 1e300 fall in cells whose x index saturates at `i64::MAX`; with
    /// saturating offsets the 5 × 5 block met the other cell three times, so each point counted
    /// 4 neighbours (not 2) and both became core.
    #[test]
    fn saturated_cells_are_counted_once() {
        let pts = [Point::new(1e300, -3.189956675896514e-248), Point::new(1e300, 0.0)];
        for min in 1..5 {
            assert_eq!(density_labels(&pts, 10.0, min), brute_force_density_labels(&pts, 10.0, min), "min {min}");
        }
        for (x, y) in [(1e300, 0.0), (-1e300, 0.0), (0.0, 1e300), (0.0, -1e300)] {
            let pts = [Point::new(x, y - 1e-300), Point::new(x, y), Point::new(x - 1e-300, y)];
            for min in 1..5 {
                let want = brute_force_density_labels(&pts, 10.0, min);
                assert_eq!(density_labels(&pts, 10.0, min), want, "({x}, {y}) min {min}");
            }
        }
        assert_eq!(density_labels(&pts, 10.0, 3), vec![0, 1]);
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        fn cloud() -> impl Strategy<Value = Vec<Point>> {
            proptest::collection::vec(
                (-30i32..30, -30i32..30, 0.0f64..1.0)
                    .prop_map(|(x, y, j)| Point::new(x as f64 * 1.5 + j, y as f64 * 1.5 - j)),
                0..140,
            )
        }

        proptest! {
            #[test]
            fn equals_brute_force(points in cloud(), t in 0.5f64..12.0, min in 1u32..8) {
                prop_assert_eq!(density_labels(&points, t, min), brute_force_density_labels(&points, t, min));
            }
        }
    }
}
