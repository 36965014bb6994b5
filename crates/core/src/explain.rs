//! The sweep method, one comparison at a time, for the page's explain mode.
//!
//! A class steps through one sweep: which two particles are compared, the paper's equation (2)
//! with their numbers filled in, the threshold decision, and the cluster growing. The steps are
//! made by the same join test as [`crate::cluster`] (so the story told is the clustering done;
//! a test holds the final labels to the method's), and the equation's value is shown beside it.

use crate::cluster::rule::{range_threshold, RangeThreshold};
use crate::cluster::ThresholdRule;
use crate::cluster::{Params, Seen};
use crate::geometry::polar_distance;
use crate::log::Log;
use crate::numfmt::fmt_num;
use crate::reading::Particle;

/// One step: particle `index` (0-based, reading order) placed.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The particle placed.
    pub index: usize,
    /// The particle it was compared with (the chain's last member: the one read before it,
    /// unless the bridge set some aside); `None` for the first.
    pub previous: Option<usize>,
    /// Equation (2)'s distance to `previous`, cm.
    pub distance_cm: Option<f64>,
    /// The threshold in force for the comparison, cm.
    pub threshold_cm: f64,
    /// The range rule's numbers, when it is the rule in force.
    pub range_rule: Option<RangeThreshold>,
    /// Whether it joined `previous`'s cluster.
    pub joined: bool,
    /// Whether it broke the chain and the bridge set it aside (a later particle rejoined).
    pub set_aside: bool,
    /// Its cluster (0-based, in order of first appearance).
    pub cluster: u32,
    /// Members of its cluster so far, itself included.
    pub cluster_size: usize,
}

/// Every step of clustering `particles` (one sweep, in reading order) with the sweep method's
/// `params` (threshold, rule, bridge), seen from `seen`. The decisions are
/// [`crate::cluster::chain::links`]'s, the clustering's own; the distance is the particles'
/// (equation (2)'s, to the rounding: [`describe`] fills the equation in with the readings' own
/// numbers).
pub fn steps(particles: &[Particle], params: &Params, seen: Seen<'_>) -> Vec<Step> {
    let links = crate::cluster::chain::links(particles, params, seen);
    let mut sizes: Vec<usize> = Vec::new();
    links
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let label = l.label as usize;
            if sizes.len() <= label {
                sizes.resize(label + 1, 0);
            }
            sizes[label] += 1;
            let range_rule = l.previous.filter(|_| params.rule() == ThresholdRule::Range).map(|j| {
                let (q, p) = (&particles[j], &particles[i]);
                range_threshold(
                    q.pos(),
                    p.pos(),
                    seen.origin(seen.vantage(q)),
                    p.reading.abs_diff(q.reading),
                    params.threshold_cm(),
                )
            });
            Step {
                index: i,
                previous: l.previous,
                distance_cm: l.previous.map(|j| particles[i].pos().distance(particles[j].pos())),
                threshold_cm: l.threshold_cm,
                range_rule,
                joined: l.joined,
                set_aside: l.set_aside,
                cluster: l.label,
                cluster_size: sizes[label],
            }
        })
        .collect()
}

/// The step in words, with equation (2) filled in (and the range rule's threshold, when it is
/// in force), for the explain panel.
pub fn describe(step: &Step, log: &Log, particles: &[Particle]) -> String {
    let p = log.source_of(&particles[step.index]);
    let n = |v: f64| fmt_num(v, 1);
    let Some(j) = step.previous else {
        return format!(
            "Particle 1 (r = {} cm, θ = {}°) starts cluster 1: there is nothing before it to compare with.",
            n(p.range_cm),
            n(p.bearing_deg)
        );
    };
    let q = log.source_of(&particles[j]);
    let d = polar_distance(p.range_cm, p.bearing_deg, q.range_cm, q.bearing_deg);
    let t = match &step.range_rule {
        Some(r) => format!(
            "{} cm (the range rule: {}·sin {}°/sin({}° − {}°) + {} = {} cm, at least the fixed {} cm)",
            n(step.threshold_cm),
            n(r.range_cm),
            fmt_num(r.step_deg, 2),
            fmt_num(crate::cluster::rule::INCIDENCE_DEG, 0),
            fmt_num(r.step_deg, 2),
            fmt_num(crate::cluster::rule::NOISE_MARGIN_CM, 0),
            n(r.grown_cm),
            n(r.fixed_cm)
        ),
        None => format!("{} cm", n(step.threshold_cm)),
    };
    let verdict = if step.set_aside {
        format!(
            "> {t}: it breaks the chain, but a particle within the bridge rejoins it, so it is set aside (cluster {}).",
            step.cluster + 1
        )
    } else if step.joined {
        format!("≤ {t}: it joins cluster {} (now {} particles).", step.cluster + 1, step.cluster_size)
    } else {
        format!("> {t}: it starts cluster {}.", step.cluster + 1)
    };
    format!(
        "Particle {} (r = {} cm, θ = {}°) against particle {} (r = {} cm, θ = {}°): \
         d = √({}² + {}² − 2·{}·{}·cos({}° − {}°)) = {} cm {}",
        step.index + 1,
        n(p.range_cm),
        n(p.bearing_deg),
        j + 1,
        n(q.range_cm),
        n(q.bearing_deg),
        n(p.range_cm),
        n(q.range_cm),
        n(p.range_cm),
        n(q.range_cm),
        n(p.bearing_deg),
        n(q.bearing_deg),
        fmt_num(d, 2),
        verdict
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn particles(text: &str) -> (Log, Vec<Particle>) {
        let log = Log::from_bytes(text.as_bytes());
        let ps = log
            .readings
            .iter()
            .enumerate()
            .filter_map(|(k, r)| Some(Particle::new(r.echo_position()?, k, 0)))
            .collect();
        (log, ps)
    }

    #[test]
    fn the_steps_tell_the_clustering_that_is_done() {
        let (_, ps) = particles(crate::demo::DEMO_SWEEP);
        for t in [2.0, 5.0, 10.0, 20.0, 50.0] {
            for (rule, bridge) in [(ThresholdRule::Fixed, 0), (ThresholdRule::Range, 0), (ThresholdRule::Fixed, 2)] {
                let p = fixed(t).with_rule(rule).with_bridge(bridge).expect("valid");
                let labels: Vec<u32> = steps(&ps, &p, Seen::default()).iter().map(|s| s.cluster).collect();
                assert_eq!(labels, crate::cluster::chain::labels(&ps, &p, Seen::default()), "threshold {t}");
            }
        }
    }

    fn fixed(t: f64) -> Params {
        Params::new(t, 1, crate::cluster::Method::Sweep).expect("valid")
    }

    #[test]
    fn the_range_rule_and_the_bridge_are_told_with_their_numbers() {
        let (log, ps) = particles("90,300\n91,303\n92,7\n93,300\n");
        let p = fixed(6.0).with_rule(ThresholdRule::Range).with_bridge(1).expect("valid");
        let s = steps(&ps, &p, Seen::default());
        let text = describe(&s[1], &log, &ps);
        // 300 · sin 1° / sin 29° + 3 = 13.8 cm.
        assert!(
            text.contains(
                "≤ 13.8 cm (the range rule: 300·sin 1°/sin(30° − 1°) + 3 = 13.8 cm, at least the fixed 6 cm)"
            ),
            "{text}"
        );
        assert!(s[2].set_aside && describe(&s[2], &log, &ps).contains("set aside"), "{:?}", s[2]);
        assert!(s[3].joined && s[3].previous == Some(1) && s[3].cluster == 0 && s[3].cluster_size == 3);
    }

    #[test]
    fn a_step_reads_as_the_equation_with_its_numbers() {
        let (log, ps) = particles("90,100\n91,100\n120,100\n");
        let s = steps(&ps, &fixed(10.0), Seen::default());
        assert_eq!(s.len(), 3);
        assert!(s[1].joined && s[1].cluster_size == 2);
        assert!(!s[2].joined && s[2].cluster == 1);
        // Two echoes at 100 cm, 1° apart: 2·100·sin(0.5°) = 1.75 cm.
        assert!((s[1].distance_cm.unwrap_or(0.0) - 1.745).abs() < 1e-3);
        let text = describe(&s[1], &log, &ps);
        assert!(text.contains("d = √(100² + 100² − 2·100·100·cos(91° − 90°)) = 1.75 cm"), "{text}");
        assert!(text.contains("joins cluster 1 (now 2 particles)"), "{text}");
        assert!(describe(&s[2], &log, &ps).contains("> 10 cm: it starts cluster 2"));
        assert!(describe(&s[0], &log, &ps).contains("starts cluster 1"));
    }
}
