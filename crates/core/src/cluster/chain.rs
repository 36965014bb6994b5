//! The paper's sweep method: one pass over a sweep's particles in reading order.
//!
//! Each particle is compared with the one read just before it by the paper's equation (2);
//! within the threshold it joins that particle's cluster, otherwise it starts a new cluster.
//! Equation (2) is the law of cosines, so it is evaluated as the Cartesian distance (tested equal
//! in `geometry`): the very same rounded test as linkage's, so the two methods can never disagree
//! about a pair at the threshold.
//! No-echo readings are not particles, so they never break a chain by themselves: the distance
//! between the echoes on either side decides.

use crate::reading::Particle;

/// Cluster labels (0, 1, 2, … in reading order) for particles given in reading order.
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
