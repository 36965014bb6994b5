//! Clustering: grouping particles into objects, and estimating each object.
//!
//! Two methods share one output: [`chain`] (the paper's per-sweep flow) and [`linkage`]
//! (order-free single linkage, with the [`density`] rule for accumulations). Both return labels;
//! [`estimate`] turns labels into [`Cluster`]s with centroid, weight, spread and how many sweeps
//! and vantage points saw each. The sweep method's threshold may grow with range ([`rule`]), and
//! [`beam`] places an object whose arc a nearer one cuts.

pub mod beam;
pub mod chain;
pub mod density;
pub mod estimate;
pub(crate) mod grid;
pub mod linkage;
pub mod params;
pub mod rule;
pub mod union_find;

pub use estimate::{Cluster, Seen};
pub use params::{Estimator, Method, ParamError, Params, ThresholdRule};

use crate::reading::Particle;

/// The one test of "these two particles belong together", shared by every method: squared
/// Cartesian distance within the squared threshold.
pub fn within(p: &Particle, q: &Particle, t2: f64) -> bool {
    p.pos().distance_squared(q.pos()) <= t2
}

/// Clusters `particles` (given in reading order) with `params`; one [`Cluster`] per group, in
/// order of each group's first particle.
pub fn cluster(particles: &[Particle], params: &Params) -> Vec<Cluster> {
    cluster_seen_from(particles, params, Seen::default())
}

/// Like [`cluster`], with where each particle was seen from (see [`Seen`]), which the arc
/// estimate measures ranges from.
pub fn cluster_seen_from(particles: &[Particle], params: &Params, seen: Seen<'_>) -> Vec<Cluster> {
    let labels = match params.method() {
        Method::Sweep => chain::labels(particles, params, seen),
        Method::Linkage => density::density_labels_of(
            particles.len(),
            |i| particles[i].pos(),
            params.threshold_cm(),
            params.min_neighbours(),
        ),
    };
    let mut clusters = estimate::estimate(particles, &labels, params.min_weight(), params.estimator(), seen);
    if params.estimator() == Estimator::Beam {
        beam::place(particles, &labels, &mut clusters, seen, params.beam_width_deg());
    }
    clusters
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point;

    fn polar(list: &[(f64, f64)]) -> Vec<Particle> {
        list.iter().enumerate().map(|(i, &(r, a))| Particle::new(Point::from_polar(r, a), i, 0)).collect()
    }

    fn params(t: f64, w: u64, m: Method) -> Params {
        Params::new(t, w, m).expect("valid test parameters")
    }

    #[test]
    fn sweep_method_on_a_hand_made_sweep() {
        // Two arcs at 50 cm and 80 cm, and a lone spike at 20 cm between them.
        let ps = polar(&[(50.0, 10.0), (50.5, 11.0), (49.8, 12.0), (20.0, 13.0), (80.0, 14.0), (80.2, 15.0)]);
        let c = cluster(&ps, &params(10.0, 2, Method::Sweep));
        let weights: Vec<usize> = c.iter().map(|c| c.weight).collect();
        assert_eq!(weights, vec![3, 1, 2]);
        assert_eq!(c.iter().map(|c| c.id).collect::<Vec<_>>(), vec![1, 2, 3]);
        assert_eq!(c.iter().map(|c| c.shown).collect::<Vec<_>>(), vec![true, false, true]);
        assert_eq!(c[0].members, vec![0, 1, 2]);
        // Centroid = mean of the three Cartesian positions.
        let mean_x = ps[..3].iter().map(|p| p.pos().x).sum::<f64>() / 3.0;
        let mean_y = ps[..3].iter().map(|p| p.pos().y).sum::<f64>() / 3.0;
        assert!((c[0].centroid.x - mean_x).abs() < 1e-12 && (c[0].centroid.y - mean_y).abs() < 1e-12);
        assert!((c[0].range_cm - c[0].centroid.range()).abs() < 1e-12);
        let far = ps[..3].iter().map(|p| p.pos().distance(c[0].centroid)).fold(0.0, f64::max);
        assert_eq!(c[0].spread_cm, far);
        assert_eq!(c[1].spread_cm, 0.0);
    }

    #[test]
    fn sweep_and_linkage_differ_when_an_object_is_interrupted() {
        // An object at 60 cm, a nearer object in front of part of it, then the first again:
        // the sweep method sees A, B, A' (the chain breaks at B); linkage rejoins A and A'.
        let ps = polar(&[(60.0, 40.0), (60.0, 41.0), (30.0, 42.0), (30.0, 43.0), (60.0, 44.0), (60.0, 45.0)]);
        let sweep = cluster(&ps, &params(5.0, 1, Method::Sweep));
        let link = cluster(&ps, &params(5.0, 1, Method::Linkage));
        assert_eq!(sweep.len(), 3);
        assert_eq!(link.len(), 2);
        assert_eq!(link[0].members, vec![0, 1, 4, 5]);
        assert_eq!(link[1].members, vec![2, 3]);
    }

    #[test]
    fn both_methods_agree_at_exactly_the_threshold() {
        // Same bearing, 10 cm apart: d² rounds to 100.00000000000001 through Cartesian form.
        let ps = polar(&[(50.0, 45.0), (60.0, 45.0)]);
        let s = cluster(&ps, &params(10.0, 1, Method::Sweep)).len();
        let l = cluster(&ps, &params(10.0, 1, Method::Linkage)).len();
        assert_eq!(s, l);
    }

    #[test]
    fn no_echo_gaps_do_not_break_a_chain() {
        // Readings at 10° and 14° with no-echo readings between them are still neighbours in
        // reading order; 50 cm out, 4° apart is ~3.5 cm.
        let ps = polar(&[(50.0, 10.0), (50.0, 14.0)]);
        assert_eq!(cluster(&ps, &params(5.0, 1, Method::Sweep)).len(), 1);
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        fn sweep() -> impl Strategy<Value = Vec<Particle>> {
            proptest::collection::vec((2.0f64..300.0, 0u32..=180), 0..181).prop_map(|mut v| {
                v.sort_by_key(|&(_, a)| a);
                polar(&v.into_iter().map(|(r, a)| (r, f64::from(a))).collect::<Vec<_>>())
            })
        }

        proptest! {
            #[test]
            fn weights_add_up_to_the_particle_count(ps in sweep(), t in 0.5f64..50.0, w in 1u64..10, linkage in any::<bool>()) {
                let m = if linkage { Method::Linkage } else { Method::Sweep };
                let c = cluster(&ps, &params(t, w, m));
                prop_assert_eq!(c.iter().map(|c| c.weight).sum::<usize>(), ps.len());
                let mut all: Vec<u32> = c.iter().flat_map(|c| c.members.iter().copied()).collect();
                all.sort_unstable();
                prop_assert_eq!(all, (0..ps.len() as u32).collect::<Vec<_>>());
                for c in &c {
                    prop_assert_eq!(c.shown, c.weight as u64 >= w);
                }
            }

            /// Every sweep-method cluster is a run of consecutive particles, joined step by step.
            #[test]
            fn sweep_clusters_are_within_threshold_runs(ps in sweep(), t in 0.5f64..50.0) {
                let c = cluster(&ps, &params(t, 1, Method::Sweep));
                for cl in &c {
                    for w in cl.members.windows(2) {
                        prop_assert_eq!(w[1], w[0] + 1);
                        let (p, q) = (&ps[w[0] as usize], &ps[w[1] as usize]);
                        prop_assert!(p.pos().distance(q.pos()) <= t + 1e-9);
                    }
                }
                for pair in c.windows(2) {
                    let (last, first) = (*pair[0].members.last().unwrap(), pair[1].members[0]);
                    prop_assert!(ps[last as usize].pos().distance(ps[first as usize].pos()) > t - 1e-9);
                }
            }

            /// Linkage never splits what the sweep method joins (it only adds links), also on
            /// integer ranges and thresholds, where pairs at exactly the threshold are common.
            #[test]
            fn linkage_is_coarser_than_sweep_on_a_lattice(v in proptest::collection::vec((1u32..200, 0u32..=180), 0..120), t in 1u32..60) {
                let mut v = v;
                v.sort_by_key(|&(_, a)| a);
                let ps = polar(&v.iter().map(|&(r, a)| (f64::from(r), f64::from(a))).collect::<Vec<_>>());
                let t = f64::from(t);
                let s = cluster(&ps, &params(t, 1, Method::Sweep));
                let l = cluster(&ps, &params(t, 1, Method::Linkage));
                for c in &s {
                    let label = l.iter().position(|lc| lc.members.contains(&c.members[0]));
                    prop_assert!(c.members.iter().all(|m| l.iter().position(|lc| lc.members.contains(m)) == label));
                }
            }

            /// Linkage never splits what the sweep method joins (it only adds links).
            #[test]
            fn linkage_is_coarser_than_sweep(ps in sweep(), t in 0.5f64..50.0) {
                let s = cluster(&ps, &params(t, 1, Method::Sweep));
                let l = cluster(&ps, &params(t, 1, Method::Linkage));
                prop_assert!(l.len() <= s.len());
            }
        }
    }
}
