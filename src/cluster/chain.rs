//! The paper's sweep method: one pass over a sweep's particles in reading order.
//!
//! Each particle is compared with the one read just before it using the paper's equation (2);
//! within the threshold it joins that particle's cluster, otherwise it starts a new cluster.
//! No-echo readings are not particles, so they never break a chain by themselves: the distance
//! between the echoes on either side decides.

use crate::geometry::polar_distance;
use crate::reading::Particle;

/// Cluster labels (0, 1, 2, … in reading order) for particles given in reading order.
pub fn sweep_labels(particles: &[Particle], threshold_cm: f64) -> Vec<u32> {
    let mut labels = Vec::with_capacity(particles.len());
    let mut current = 0u32;
    for (i, p) in particles.iter().enumerate() {
        if i > 0 {
            let q = &particles[i - 1];
            let d = polar_distance(p.range_cm, p.bearing_deg, q.range_cm, q.bearing_deg);
            if d > threshold_cm {
                current += 1;
            }
        }
        labels.push(current);
    }
    labels
}
