//! The optimal assignment of a sweep's detections to the known objects (the Hungarian method,
//! in its shortest-augmenting-path form with potentials, as Jonker and Volgenant refined it).
//!
//! Why not first-come (each detection takes the nearest object): two objects close together
//! would be taken in reading order, and a person walking past a can would steal the can's id
//! whenever its cluster came first. The global assignment minimises the total cost of the
//! sweep's pairs at once; the matrices are small (the objects in the room by the clusters of one
//! sweep), so the exact O(n³) method costs microseconds.
//!
//! A pair outside the gate is forbidden (`None`). Leaving a row or a column unmatched costs
//! `unmatched` each; with it larger than any allowed cost (as [`super::memory`] sets it), the
//! assignment matches as many pairs as the gate allows, and of those matchings the cheapest.
//! Ties are broken by index order, so the result is deterministic (the page replays it).

/// A cost this large is never chosen while a finite alternative exists.
const FORBIDDEN: f64 = 1e12;

/// The pairs `(row, column)` of the cheapest assignment of `costs` (rows × columns, row-major;
/// `None`: forbidden), every unmatched row or column costing `unmatched`. Sorted by row.
pub fn assign(rows: usize, cols: usize, costs: &[Option<f64>], unmatched: f64) -> Vec<(usize, usize)> {
    debug_assert_eq!(costs.len(), rows * cols);
    if rows == 0 || cols == 0 {
        return Vec::new();
    }
    // The square problem of size rows + cols: the real costs top left, each row's "unmatched"
    // column top right (its diagonal), each column's "unmatched" row bottom left, zeros bottom
    // right (two dummies paired cost nothing).
    let n = rows + cols;
    let cost = |i: usize, j: usize| -> f64 {
        match (i < rows, j < cols) {
            (true, true) => costs[i * cols + j].map_or(FORBIDDEN, |c| c.min(FORBIDDEN)),
            (true, false) => {
                if j - cols == i {
                    unmatched
                } else {
                    FORBIDDEN
                }
            }
            (false, true) => {
                if i - rows == j {
                    unmatched
                } else {
                    FORBIDDEN
                }
            }
            (false, false) => 0.0,
        }
    };
    let col_of_row = hungarian(n, &cost);
    (0..rows)
        .filter_map(|i| {
            let j = col_of_row[i];
            (j < cols && costs[i * cols + j].is_some()).then_some((i, j))
        })
        .collect()
}

/// The column of each row in the cheapest perfect assignment of the `n × n` matrix `cost`:
/// rows are added one at a time, each by the shortest augmenting path (Dijkstra on reduced
/// costs, kept non-negative by the potentials `u`, `v`).
fn hungarian(n: usize, cost: &dyn Fn(usize, usize) -> f64) -> Vec<usize> {
    // 1-based, column 0 a sentinel: `row_of[j]` is the row matched to column j (0: none).
    let mut u = vec![0.0; n + 1];
    let mut v = vec![0.0; n + 1];
    let mut row_of = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        row_of[0] = i;
        let mut j0 = 0;
        let mut min_to = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = row_of[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=n {
                if used[j] {
                    continue;
                }
                let reduced = cost(i0 - 1, j - 1) - u[i0] - v[j];
                if reduced < min_to[j] {
                    min_to[j] = reduced;
                    way[j] = j0;
                }
                if min_to[j] < delta {
                    delta = min_to[j];
                    j1 = j;
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[row_of[j]] += delta;
                    v[j] -= delta;
                } else {
                    min_to[j] -= delta;
                }
            }
            j0 = j1;
            if row_of[j0] == 0 {
                break;
            }
        }
        // Flip the path's pairs back to the root.
        loop {
            let j1 = way[j0];
            row_of[j0] = row_of[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut col_of_row = vec![0usize; n];
    for j in 1..=n {
        if row_of[j] > 0 {
            col_of_row[row_of[j] - 1] = j - 1;
        }
    }
    col_of_row
}

/// The total cost of `pairs` under [`assign`]'s rule (matched costs plus `unmatched` for each
/// row and column left out).
pub fn total_cost(rows: usize, cols: usize, costs: &[Option<f64>], unmatched: f64, pairs: &[(usize, usize)]) -> f64 {
    let matched: f64 = pairs.iter().map(|&(i, j)| costs[i * cols + j].unwrap_or(FORBIDDEN)).sum();
    matched + unmatched * (rows + cols - 2 * pairs.len()) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cheapest total by trying every partial matching (rows in order, each taking a free
    /// allowed column or none): each match costs its cell and saves two unmatched ends.
    pub(super) fn brute(rows: usize, cols: usize, costs: &[Option<f64>], unmatched: f64) -> f64 {
        fn go(i: usize, rows: usize, cols: usize, costs: &[Option<f64>], used: &mut [bool], lam: f64) -> f64 {
            if i == rows {
                return 0.0;
            }
            let mut best = go(i + 1, rows, cols, costs, used, lam);
            for j in 0..cols {
                if let (false, Some(c)) = (used[j], costs[i * cols + j]) {
                    used[j] = true;
                    best = best.min(c - 2.0 * lam + go(i + 1, rows, cols, costs, used, lam));
                    used[j] = false;
                }
            }
            best
        }
        let mut used = vec![false; cols];
        go(0, rows, cols, costs, &mut used, unmatched) + unmatched * (rows + cols) as f64
    }

    #[test]
    fn a_crossing_is_solved_globally_not_first_come() {
        // Row 0 is nearest column 0, but taking it leaves row 1 only a dear pair.
        let costs = [Some(1.0), Some(2.0), Some(1.5), Some(9.0)];
        let pairs = assign(2, 2, &costs, 100.0);
        assert_eq!(pairs, vec![(0, 1), (1, 0)]);
        // A forbidden pair is never taken; an unmatched row is fine.
        let costs = [None, Some(3.0), None, Some(1.0)];
        assert_eq!(assign(2, 2, &costs, 100.0), vec![(1, 1)]);
        assert!(assign(0, 3, &[], 1.0).is_empty());
        // Cheap to leave unmatched: a dear pair is declined.
        assert!(assign(1, 1, &[Some(5.0)], 1.0).is_empty());
    }

    #[test]
    fn equals_brute_force_on_small_matrices() {
        let mut seed = 0x2545_f491_u64;
        let mut next = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        for _ in 0..2000 {
            let rows = (next() % 5) as usize;
            let cols = (next() % 5) as usize;
            let costs: Vec<Option<f64>> = (0..rows * cols)
                .map(|_| if next() % 4 == 0 { None } else { Some((next() % 1000) as f64 / 37.0) })
                .collect();
            let lam = [3.0, 20.0, 1e4][(next() % 3) as usize];
            let pairs = assign(rows, cols, &costs, lam);
            let got = total_cost(rows, cols, &costs, lam, &pairs);
            let want = brute(rows, cols, &costs, lam);
            assert!((got - want).abs() < 1e-6, "{rows}x{cols} {costs:?} λ={lam}: {got} vs {want}");
            let mut seen_cols: Vec<usize> = pairs.iter().map(|p| p.1).collect();
            seen_cols.sort_unstable();
            seen_cols.dedup();
            assert_eq!(seen_cols.len(), pairs.len(), "a column taken twice");
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod props {
        use super::super::*;
        use proptest::prelude::*;

        proptest! {
            /// Optimal against brute force, whatever the shape, gate and costs.
            #[test]
            fn optimal(rows in 0usize..5, cols in 0usize..5, cells in proptest::collection::vec(proptest::option::weighted(0.7, 0.0f64..50.0), 25), lam in 0.5f64..100.0) {
                let costs: Vec<Option<f64>> = cells[..rows * cols].to_vec();
                let pairs = assign(rows, cols, &costs, lam);
                let got = total_cost(rows, cols, &costs, lam, &pairs);
                let want = super::brute(rows, cols, &costs, lam);
                prop_assert!((got - want).abs() < 1e-6, "{} vs {}", got, want);
            }
        }
    }
}
