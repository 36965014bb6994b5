//! The paper's sweep method: one pass over a sweep's particles in reading order.
//!
//! Each particle is compared with the one read just before it by the paper's equation (2);
//! within the threshold it joins that particle's cluster, otherwise it starts a new cluster.
//! Equation (2) is the law of cosines, so it is evaluated as the Cartesian distance (tested equal
//! in `geometry`): the very same rounded test as linkage's, so the two methods can never disagree
//! about a pair at the threshold.
//! No-echo readings are not particles, so they never break a chain by themselves: the distance
//! between the echoes on either side decides.
//!
//! Two choices extend the paper's flow (both off by default): the threshold may grow with range
//! ([`super::rule`]), and a **bridge** of up to N particles lets a chain survive a stray echo: a
//! particle that breaks the chain is set aside when one of the next N particles rejoins the
//! chain's last member; the set-aside particles form clusters of their own (chained among
//! themselves) and the chain goes on. With a bridge of 0 this is the paper's flow exactly.

use super::estimate::Seen;
use super::params::Params;
use super::params::ThresholdRule;
use super::rule::range_threshold;
use crate::reading::Particle;

/// Cluster labels (0, 1, 2, … in reading order) for particles given in reading order, with
/// the fixed threshold and no bridge: the paper's flow.
pub fn sweep_labels(particles: &[Particle], threshold_cm: f64) -> Vec<u32> {
    let mut labels = Vec::with_capacity(particles.len());
    let mut current = 0u32;
    let t2 = threshold_cm * threshold_cm;
    for (i, p) in particles.iter().enumerate() {
        if i > 0 && !super::within(p, &particles[i - 1], t2) {
            current += 1;
        }
        labels.push(current);
    }
    labels
}

/// One particle's place in the chain, as the sweep method decided it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// The particle it was compared with (the chain's last member); `None` for the first.
    pub previous: Option<usize>,
    /// The threshold in force for that comparison, cm.
    pub threshold_cm: f64,
    /// Whether it joined `previous`'s cluster.
    pub joined: bool,
    /// Whether it broke the chain and was set aside by the bridge (a later particle rejoined).
    pub set_aside: bool,
    /// Its cluster label (0-based, in order of first appearance).
    pub label: u32,
}

/// Cluster labels for particles in reading order with every sweep-method parameter (the
/// threshold rule, the bridge); `seen` says where each particle was seen from (the range rule's
/// ranges). The same as [`sweep_labels`] with the fixed rule and no bridge.
pub fn labels(particles: &[Particle], params: &Params, seen: Seen<'_>) -> Vec<u32> {
    if params.rule() == ThresholdRule::Fixed && params.bridge() == 0 {
        return sweep_labels(particles, params.threshold_cm());
    }
    links(particles, params, seen).into_iter().map(|l| l.label).collect()
}

/// The threshold for joining `p` to `q` (read before it) under `params`.
pub fn threshold(q: &Particle, p: &Particle, params: &Params, seen: Seen<'_>) -> f64 {
    match params.rule() {
        ThresholdRule::Fixed => params.threshold_cm(),
        ThresholdRule::Range => {
            let o = seen.origin(seen.vantage(q));
            range_threshold(q.pos(), p.pos(), o, p.reading.abs_diff(q.reading), params.threshold_cm()).threshold_cm
        }
    }
}

/// Every particle's [`Link`]: the labels with the decisions that made them (explain mode tells
/// them one by one).
pub fn links(particles: &[Particle], params: &Params, seen: Seen<'_>) -> Vec<Link> {
    let joins = |q: usize, p: usize| {
        let t = threshold(&particles[q], &particles[p], params, seen);
        (super::within(&particles[p], &particles[q], t * t), t)
    };
    let bridge = params.bridge() as usize;
    let mut out: Vec<Link> = Vec::with_capacity(particles.len());
    let mut next_label = 0u32;
    let mut last = 0usize; // the chain's last member
    let mut i = 0;
    while i < particles.len() {
        if i == 0 {
            out.push(Link {
                previous: None,
                threshold_cm: params.threshold_cm(),
                joined: false,
                set_aside: false,
                label: 0,
            });
            next_label = 1;
            i += 1;
            continue;
        }
        let (joined, t) = joins(last, i);
        if joined {
            out.push(Link { previous: Some(last), threshold_cm: t, joined, set_aside: false, label: out[last].label });
            last = i;
            i += 1;
            continue;
        }
        // Does one of the next `bridge` particles rejoin the chain?
        let rejoin = (1..=bridge).map(|k| i + k).take_while(|&j| j < particles.len()).find(|&j| joins(last, j).0);
        let Some(j) = rejoin else {
            out.push(Link {
                previous: Some(last),
                threshold_cm: t,
                joined: false,
                set_aside: false,
                label: next_label,
            });
            next_label += 1;
            last = i;
            i += 1;
            continue;
        };
        // i..j are set aside, chained among themselves; j rejoins.
        for k in i..j {
            let with_run = k > i && joins(k - 1, k).0;
            let label = if with_run {
                out[k - 1].label
            } else {
                next_label += 1;
                next_label - 1
            };
            out.push(Link { previous: Some(last), threshold_cm: t, joined: false, set_aside: true, label });
        }
        let (_, tj) = joins(last, j);
        out.push(Link {
            previous: Some(last),
            threshold_cm: tj,
            joined: true,
            set_aside: false,
            label: out[last].label,
        });
        last = j;
        i = j + 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cluster::Method;
    use crate::geometry::Point;

    fn polar(list: &[(f64, f64)]) -> Vec<Particle> {
        list.iter().enumerate().map(|(i, &(r, a))| Particle::new(Point::from_polar(r, a), i, 0)).collect()
    }

    fn params(t: f64, bridge: u64, rule: ThresholdRule) -> Params {
        Params::new(t, 1, Method::Sweep).and_then(|p| p.with_bridge(bridge)).expect("valid").with_rule(rule)
    }

    #[test]
    fn a_single_stray_echo_does_not_split_an_arc_with_a_bridge() {
        // A wall at 70 cm read as the real rig reads it: 70, 69, 7 (a stray), 70, 69.
        let ps = polar(&[(70.0, 90.0), (69.0, 89.0), (7.0, 88.0), (70.0, 87.0), (69.0, 86.0)]);
        let plain = labels(&ps, &params(10.0, 0, ThresholdRule::Fixed), Seen::default());
        assert_eq!(plain, vec![0, 0, 1, 2, 2]);
        let bridged = labels(&ps, &params(10.0, 1, ThresholdRule::Fixed), Seen::default());
        assert_eq!(bridged, vec![0, 0, 1, 0, 0]);
        let l = links(&ps, &params(10.0, 1, ThresholdRule::Fixed), Seen::default());
        assert!(l[2].set_aside && l[3].joined && l[3].previous == Some(1));
        // Two strays in a row need a bridge of 2; they form one cluster of their own.
        let ps = polar(&[(70.0, 90.0), (69.0, 89.0), (7.0, 88.0), (9.0, 87.0), (70.0, 86.0)]);
        assert_eq!(labels(&ps, &params(10.0, 1, ThresholdRule::Fixed), Seen::default()), vec![0, 0, 1, 1, 2]);
        assert_eq!(labels(&ps, &params(10.0, 2, ThresholdRule::Fixed), Seen::default()), vec![0, 0, 1, 1, 0]);
    }

    #[test]
    fn the_range_rule_joins_a_far_arc_that_a_fixed_threshold_splits() {
        // 300 cm out, 1° apart (5.2 cm) with 3–4 cm of range wobble: 6 cm splits, the rule joins.
        let ps = polar(&[(300.0, 80.0), (303.0, 81.0), (299.0, 82.0), (302.0, 83.0)]);
        assert_eq!(labels(&ps, &params(6.0, 0, ThresholdRule::Fixed), Seen::default()), vec![0, 1, 2, 3]);
        assert_eq!(labels(&ps, &params(6.0, 0, ThresholdRule::Range), Seen::default()), vec![0, 0, 0, 0]);
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        fn sweep() -> impl Strategy<Value = Vec<Particle>> {
            proptest::collection::vec((2.0f64..300.0, 0u32..=180), 0..120).prop_map(|mut v| {
                v.sort_by_key(|&(_, a)| a);
                polar(&v.into_iter().map(|(r, a)| (r, f64::from(a))).collect::<Vec<_>>())
            })
        }

        proptest! {
            /// The general walk is the paper's flow with the fixed rule and no bridge.
            #[test]
            fn the_walk_is_the_papers_flow_by_default(ps in sweep(), t in 0.5f64..50.0) {
                let general: Vec<u32> = links(&ps, &params(t, 0, ThresholdRule::Fixed), Seen::default()).iter().map(|l| l.label).collect();
                prop_assert_eq!(general, sweep_labels(&ps, t));
            }

            /// Labels are numbered in order of first appearance; the range rule only merges
            /// (its threshold is never below the fixed one).
            #[test]
            fn the_range_rule_only_merges(ps in sweep(), t in 0.5f64..50.0) {
                let l = labels(&ps, &params(t, 0, ThresholdRule::Range), Seen::default());
                let plain = sweep_labels(&ps, t);
                for w in 1..ps.len() {
                    prop_assert!(l[w] <= l[w - 1] + 1);
                    if plain[w] == plain[w - 1] {
                        prop_assert_eq!(l[w], l[w - 1]);
                    }
                }
            }

            /// With a bridge: labels in order of first appearance; a particle joins exactly when
            /// it lies within the threshold of the chain's last member; set-aside runs are at
            /// most the bridge long and are followed by a particle that rejoins.
            #[test]
            fn a_bridge_sets_aside_at_most_its_length(ps in sweep(), t in 0.5f64..50.0, b in 0u64..4) {
                let p = params(t, b, ThresholdRule::Fixed);
                let l = links(&ps, &p, Seen::default());
                let mut max = 0u32;
                let mut run = 0u64;
                for (i, link) in l.iter().enumerate() {
                    prop_assert!(link.label <= max + 1);
                    max = max.max(link.label);
                    if let Some(q) = link.previous {
                        let within = ps[i].pos().distance_squared(ps[q].pos()) <= t * t;
                        prop_assert_eq!(link.joined, within);
                        prop_assert!(!link.joined || link.label == l[q].label);
                    }
                    run = if link.set_aside { run + 1 } else { 0 };
                    prop_assert!(run <= b);
                    if link.set_aside {
                        prop_assert!(l[i + 1..].iter().find(|x| !x.set_aside).is_some_and(|x| x.joined));
                    }
                }
            }
        }
    }
}
