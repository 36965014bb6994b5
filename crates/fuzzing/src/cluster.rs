//! The clustering check: any points (NaN, infinities, huge and negative values included) and any
//! parameters.
//!
//! Input: byte 0 holds the method, the estimator and whether the points are polar; then the
//! threshold, the minimum weight and the minimum neighbours (numbers read to hit edge cases
//! often, see [`Input::number`]), a permutation seed, an arc-estimate origin, then point after
//! point until the data ends.

use super::{ensure, Input, Violation};
use sonarmap_core::analysis::{Analysis, Scope};
use sonarmap_core::cluster::density::{brute_force_density_labels, density_labels};
use sonarmap_core::cluster::linkage::{brute_force_labels, linkage_labels};
use sonarmap_core::cluster::{cluster_seen_from, Cluster, Estimator, Method, Params, Seen};
use sonarmap_core::geometry::Point;
use sonarmap_core::log::Log;
use sonarmap_core::reading::Particle;

const T: &str = "cluster";

/// Most points read from one input (the fuzzer's inputs are short; this only bounds the time).
const MAX_POINTS: usize = 4096;
/// Inputs up to this many points are also compared with the O(n²) references.
const BRUTE_FORCE_POINTS: usize = 256;

/// A whole count from the input: usually small (0–254), sometimes any `u64`.
fn count(input: &mut Input) -> u64 {
    match input.byte() {
        255 => input.u64(),
        b => u64::from(b),
    }
}

/// Clusters the input's points every way; see the module docs.
pub fn check_cluster(data: &[u8]) -> Result<(), Violation> {
    let mut input = Input::new(data);
    let flags = input.byte();
    let method = if flags & 1 != 0 { Method::Linkage } else { Method::Sweep };
    let estimator = if flags & 2 != 0 { Estimator::Arc } else { Estimator::Mean };
    let polar = flags & 4 != 0;
    let (threshold, min_weight, min_neighbours) = (input.number(), count(&mut input), count(&mut input));
    let seed = input.u64();
    let origin = Point::new(input.number(), input.number());
    let mut points = Vec::new();
    while !input.is_empty() && points.len() < MAX_POINTS {
        let (a, b) = (input.number(), input.number());
        points.push(if polar { Point::from_polar(a, b) } else { Point::new(a, b) });
    }

    // Bad parameters are refused, and only bad ones; the rest of the check uses valid ones.
    let params = Params::new(threshold, min_weight, method);
    use sonarmap_core::cluster::params::{MAX_THRESHOLD_CM, MIN_THRESHOLD_CM};
    let valid_t = (MIN_THRESHOLD_CM..=MAX_THRESHOLD_CM).contains(&threshold);
    let valid_w = (1..=u64::from(u32::MAX)).contains(&min_weight);
    ensure!(T, params.is_ok() == (valid_t && valid_w), "Params::new({threshold}, {min_weight}) gave {params:?}");
    let params = params.unwrap_or_else(|_| Params::default().with_method(method)).with_estimator(estimator);
    let with_n = params.with_min_neighbours(min_neighbours);
    ensure!(
        T,
        with_n.is_ok() == (1..=u64::from(u32::MAX)).contains(&min_neighbours),
        "min neighbours {min_neighbours} gave {with_n:?}"
    );
    let params = with_n.unwrap_or(params);
    let t = params.threshold_cm();

    let particles: Vec<Particle> = points.iter().enumerate().map(|(i, &p)| Particle::new(p, i, i / 40)).collect();
    // Sweeps seen from three vantage points in turn, the third with no known origin.
    let by_sweep: Vec<u32> = (0..=points.len() / 40).map(|s| (s % 3) as u32).collect();
    let seen = Seen { by_sweep: &by_sweep, origins: &[Point::new(0.0, 0.0), origin] };
    let clusters = cluster_seen_from(&particles, &params, seen);
    partition(&clusters, particles.len(), params)?;
    if method == Method::Sweep {
        sweep_runs(&clusters, &particles, t)?;
    }

    let n_min = params.min_neighbours();
    if points.len() <= BRUTE_FORCE_POINTS {
        let fast = linkage_labels(&points, t);
        ensure!(T, fast == brute_force_labels(&points, t), "linkage differs from brute force at threshold {t}");
        let dense = density_labels(&points, t, n_min);
        ensure!(
            T,
            dense == brute_force_density_labels(&points, t, n_min),
            "the density rule (min {n_min}) differs from brute force at threshold {t}"
        );
    }
    permutation_only_renames(&points, t, seed)?;

    // The accumulated analysis of points as the page and the CLI run it, and its exports.
    let log = Log::from_points(points.iter().copied());
    let link = params.with_method(Method::Linkage);
    if let Ok(a) = Analysis::new(&log, Scope::All, link) {
        let _ = sonarmap_core::export::clusters_csv(&a);
        let _ = sonarmap_core::export::clusters_json(&a, &log, "fuzz");
    } else {
        ensure!(T, false, "points cannot be clustered with linkage");
    }
    Ok(())
}

/// The clusters split the particles: each once, ids in order, members ascending, weights and
/// visibility right.
fn partition(clusters: &[Cluster], n: usize, params: Params) -> Result<(), Violation> {
    let mut seen = vec![false; n];
    let mut last_first = None;
    for (k, c) in clusters.iter().enumerate() {
        ensure!(T, c.id as usize == k + 1, "cluster {k} has id {}", c.id);
        ensure!(T, c.weight == c.members.len() && c.weight > 0, "cluster {} weighs {}", c.id, c.weight);
        ensure!(T, c.shown == (c.weight as u64 >= u64::from(params.min_weight())), "cluster {} shown wrongly", c.id);
        ensure!(T, c.members.windows(2).all(|w| w[0] < w[1]), "cluster {} members unsorted", c.id);
        ensure!(T, last_first < c.members.first().copied(), "clusters out of order of their first particle");
        last_first = c.members.first().copied();
        ensure!(T, c.sweeps >= 1 && c.sweeps <= c.weight, "cluster {}: {} sweeps", c.id, c.sweeps);
        ensure!(
            T,
            c.vantage_points >= 1 && c.vantage_points <= c.weight.min(3),
            "cluster {}: {} vantage points",
            c.id,
            c.vantage_points
        );
        for &m in &c.members {
            let slot = seen.get_mut(m as usize);
            ensure!(T, slot.as_deref() == Some(&false), "particle {m} is in two clusters or out of range");
            if let Some(s) = slot {
                *s = true;
            }
        }
    }
    ensure!(T, seen.iter().all(|&s| s), "a particle is in no cluster");
    Ok(())
}

/// The sweep method: runs of consecutive particles, each step within the threshold, none
/// between runs.
fn sweep_runs(clusters: &[Cluster], ps: &[Particle], t: f64) -> Result<(), Violation> {
    let t2 = t * t;
    for c in clusters {
        for w in c.members.windows(2) {
            ensure!(T, w[1] == w[0] + 1, "sweep cluster {} is not a run", c.id);
            ensure!(T, sonarmap_core::cluster::within(&ps[w[0] as usize], &ps[w[1] as usize], t2), "a step beyond t");
        }
    }
    for pair in clusters.windows(2) {
        if let (Some(&last), Some(&first)) = (pair[0].members.last(), pair[1].members.first()) {
            ensure!(
                T,
                !sonarmap_core::cluster::within(&ps[last as usize], &ps[first as usize], t2),
                "two sweep clusters that touch"
            );
        }
    }
    Ok(())
}

/// Linkage of shuffled points is the same partition, renamed.
fn permutation_only_renames(points: &[Point], t: f64, seed: u64) -> Result<(), Violation> {
    let n = points.len();
    let mut perm: Vec<usize> = (0..n).collect();
    let mut s = seed | 1;
    for i in (1..n).rev() {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        perm.swap(i, (s % (i as u64 + 1)) as usize);
    }
    let shuffled: Vec<Point> = perm.iter().map(|&i| points[i]).collect();
    let (a, b) = (linkage_labels(points, t), linkage_labels(&shuffled, t));
    // Same partition ⇔ the label pairs (a of the original, b of its shuffled place) form a bijection.
    let labels = a.iter().max().map_or(0, |&m| m as usize + 1);
    let (mut a_to_b, mut b_to_a) = (vec![u32::MAX; labels], vec![u32::MAX; n]);
    for (k, &i) in perm.iter().enumerate() {
        let (la, lb) = (a[i] as usize, b[k]);
        ensure!(T, (lb as usize) < n, "label {lb} out of range");
        if a_to_b[la] == u32::MAX && b_to_a[lb as usize] == u32::MAX {
            a_to_b[la] = lb;
            b_to_a[lb as usize] = la as u32;
        }
        ensure!(T, a_to_b[la] == lb && b_to_a[lb as usize] == la as u32, "shuffled points cluster differently");
    }
    Ok(())
}
