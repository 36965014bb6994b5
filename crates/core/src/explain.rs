//! The sweep method, one comparison at a time, for the page's explain mode.
//!
//! A class steps through one sweep: which two particles are compared, the paper's equation (2)
//! with their numbers filled in, the threshold decision, and the cluster growing. The steps are
//! made by the same join test as [`crate::cluster`] (so the story told is the clustering done;
//! a test holds the final labels to the method's), and the equation's value is shown beside it.

use crate::geometry::polar_distance;
use crate::log::Log;
use crate::numfmt::fmt_num;
use crate::reading::Particle;

/// One step: particle `index` (0-based, reading order) placed.
#[derive(Clone, Debug, PartialEq)]
pub struct Step {
    /// The particle placed.
    pub index: usize,
    /// The particle it was compared with (the one read before it); `None` for the first.
    pub previous: Option<usize>,
    /// Equation (2)'s distance to `previous`, cm.
    pub distance_cm: Option<f64>,
    /// Whether it joined `previous`'s cluster.
    pub joined: bool,
    /// Its cluster (0-based, in reading order).
    pub cluster: u32,
    /// Members of its cluster so far, itself included.
    pub cluster_size: usize,
}

/// Every step of clustering `particles` (one sweep, in reading order) at `threshold_cm`. The
/// distance is the particles' (equation (2)'s, to the rounding: [`describe`] fills the
/// equation in with the readings' own numbers).
pub fn steps(particles: &[Particle], threshold_cm: f64) -> Vec<Step> {
    let t2 = threshold_cm * threshold_cm;
    let mut out: Vec<Step> = Vec::with_capacity(particles.len());
    for (i, p) in particles.iter().enumerate() {
        let step = match out.last() {
            None => Step { index: 0, previous: None, distance_cm: None, joined: false, cluster: 0, cluster_size: 1 },
            Some(last) => {
                let q = &particles[i - 1];
                let joined = crate::cluster::within(p, q, t2);
                Step {
                    index: i,
                    previous: Some(i - 1),
                    distance_cm: Some(p.pos().distance(q.pos())),
                    joined,
                    cluster: if joined { last.cluster } else { last.cluster + 1 },
                    cluster_size: if joined { last.cluster_size + 1 } else { 1 },
                }
            }
        };
        out.push(step);
    }
    out
}

/// The step in words, with equation (2) filled in, for the explain panel.
pub fn describe(step: &Step, log: &Log, particles: &[Particle], threshold_cm: f64) -> String {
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
    let verdict = if step.joined {
        format!(
            "≤ {} cm: it joins cluster {} (now {} particles).",
            n(threshold_cm),
            step.cluster + 1,
            step.cluster_size
        )
    } else {
        format!("> {} cm: it starts cluster {}.", n(threshold_cm), step.cluster + 1)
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
            let labels: Vec<u32> = steps(&ps, t).iter().map(|s| s.cluster).collect();
            assert_eq!(labels, crate::cluster::chain::sweep_labels(&ps, t), "threshold {t}");
        }
    }

    #[test]
    fn a_step_reads_as_the_equation_with_its_numbers() {
        let (log, ps) = particles("90,100\n91,100\n120,100\n");
        let s = steps(&ps, 10.0);
        assert_eq!(s.len(), 3);
        assert!(s[1].joined && s[1].cluster_size == 2);
        assert!(!s[2].joined && s[2].cluster == 1);
        // Two echoes at 100 cm, 1° apart: 2·100·sin(0.5°) = 1.75 cm.
        assert!((s[1].distance_cm.unwrap_or(0.0) - 1.745).abs() < 1e-3);
        let text = describe(&s[1], &log, &ps, 10.0);
        assert!(text.contains("d = √(100² + 100² − 2·100·100·cos(91° − 90°)) = 1.75 cm"), "{text}");
        assert!(text.contains("joins cluster 1 (now 2 particles)"), "{text}");
        assert!(describe(&s[2], &log, &ps, 10.0).contains("> 10 cm: it starts cluster 2"));
        assert!(describe(&s[0], &log, &ps, 10.0).contains("starts cluster 1"));
    }
}
